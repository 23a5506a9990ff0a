//! What a finished `lindblad interference` writes besides its checkpoint: the summary
//! (the comparison of the four members), torques.csv, the torque profile, the plots and
//! the face-on frames.

use super::comparison::*;
use super::*;
use crate::output::frames::{frame_range, side_by_side, write_frames, Frame, Marker};
use crate::output::plot::{save_panels, Panel, Series};
use crate::run::folder::mkdir;
use crate::run::outputs::{in_window, member_body_names, perturbation_of, write_torques};
use serde_json::{json, Value};
use std::path::Path;

/// Where each body of the comparison is in its member's body list.
pub(super) struct Bodies {
    /// B in the pair and alone, A in the pair and alone.
    pub(super) b_pair: usize,
    pub(super) a_pair: usize,
    pub(super) b_alone: usize,
    pub(super) a_alone: usize,
    /// The passive particle on B's orbit with A alone, and in the empty disc.
    pub(super) passive: usize,
    pub(super) passive_empty: usize,
}

impl Bodies {
    pub(super) fn of(ens: &Ensemble, r: &Roles) -> Result<Bodies> {
        let pname = passive_name(r);
        Ok(Bodies {
            b_pair: body_index(ens, PAIR, &r.b)?,
            a_pair: body_index(ens, PAIR, &r.a)?,
            b_alone: body_index(ens, B_ALONE, &r.b)?,
            a_alone: body_index(ens, A_ALONE, &r.a)?,
            passive: body_index(ens, A_ALONE, &pname)?,
            passive_empty: body_index(ens, DISC_ALONE, &pname)?,
        })
    }
}

/// The interference torque on B in sample `s`, (instantaneous, interval mean): B's
/// torque in the pair (body `kb`) minus B's alone (body `kbs`).
fn pair_minus_single(s: &Sample, kb: usize, kbs: usize) -> (f64, f64) {
    let (p, a) = (s.bodies[PAIR][kb], s.bodies[B_ALONE][kbs]);
    (p[0] - a[0], p[2] - a[2])
}

/// The torque of A's waves on the passive particle in sample `s`, (instantaneous,
/// interval mean): the passive's torque with A alone (body `kp`) minus its torque in
/// the empty disc (body `kd`).
fn passive_minus_empty(s: &Sample, kp: usize, kd: usize) -> (f64, f64) {
    let (v, d) = (s.bodies[A_ALONE][kp], s.bodies[DISC_ALONE][kd]);
    (v[0] - d[0], v[2] - d[2])
}

/// summary.json of a finished run (keys named after the planets), and the passive
/// particle's net torque: one document, every field of it in one place.
#[allow(clippy::too_many_arguments)]
pub(super) fn summary_json(
    run: &EnsembleRun,
    cfg: &Config,
    r: &Roles,
    c: &Comparison,
    k: &Bodies,
    names: &[String; 4],
    members: &[Config],
    wall: f64,
) -> (Value, f64) {
    let ens = &run.ens;
    let pname = passive_name(r);
    let (kb, kbs, kas, kp, kd) = (k.b_pair, k.b_alone, k.a_alone, k.passive, k.passive_empty);
    let (tas, pas) = means(&run.windows, A_ALONE, kas);
    let (tp_raw, pp_raw) = means(&run.windows, A_ALONE, kp);
    let (tp_disc, pp_disc) = means(&run.windows, DISC_ALONE, kd);
    let (tp, pp) = (tp_raw - tp_disc, pp_raw - pp_disc);
    let win = cfg.window_orbits();
    let passive_stats = window_stats(&run.samples, win, &|s| passive_minus_empty(s, kp, kd));
    let passive_raw_stats = window_stats(&run.samples, win, &|s| {
        let v = s.bodies[A_ALONE][kp];
        (v[0], v[2])
    });
    let int_stats = window_stats(&run.samples, win, &|s| pair_minus_single(s, kb, kbs));
    let g = &ens.radii;
    let mut summary = json!({
        "status": "finished",
        "adapter": ens.gpu.info.name,
        "passive_B": tp,
        "torque_A_single": tas,
        "interference_A": c.torque_a_pair - tas,
        "power_passive_B": pp,
        "power_A_single": pas,
        "power_interference_A": c.power_a_pair - pas,
        "passive_B_raw": tp_raw,
        "passive_B_empty_disc": tp_disc,
        "power_passive_B_raw": pp_raw,
        "power_passive_B_empty_disc": pp_disc,
        "passive_B_stats": stats_json(&passive_stats),
        "passive_B_raw_stats": stats_json(&passive_raw_stats),
        "interference_B_stats": stats_json(&int_stats),
        "window_requested": win,
        "window": run.windows[PAIR].used_orbits(),
        "window_intervals": run.windows[PAIR].intervals,
        "grid": [g.nr, g.nphi],
        // Each member with the faces the spectral shift moved with its PPM fallback, also
        // as a fraction of every face of every step (as `run`'s summary.json).
        "members": names.iter().zip(members).enumerate().map(|(b, (n, c))| {
            let mut m = member_json(n, c);
            m["fallback_faces"] = json!(ens.fallback[b]);
            m["fallback_fraction"] = json!(ens.fallback_fraction(b));
            m["spectral_rows"] = json!(crate::hydro::spectral_row_count(c));
            m
        }).collect::<Vec<_>>(),
        "wall_seconds": wall,
        "steps": ens.steps,
        "orbits": ens.t / ORBIT,
        "units": "torque and power per unit planet mass, by the disc on the body, code units (G = M = r0 = 1); window in orbits",
        "names": {"B": r.b, "A": r.a, "passive": pname},
    });
    if let (Value::Object(m), Value::Object(x)) = (&mut summary, roles_json(r)) {
        m.extend(x);
        m.extend(c.json_fields());
    }
    // Rename the generic keys to the planets' names (torque_B_pair → torque_<B>_pair).
    let summary = rename_keys(summary, r);
    (summary, tp)
}

/// torque_profile.csv's columns: the window's mean torque per row on B and A in the
/// pair and alone, their differences, and the passive particle's net.
pub(super) fn profile_columns(run: &EnsembleRun, r: &Roles, k: &Bodies) -> Vec<(String, Vec<f64>)> {
    let (kb, ka, kbs, kas, kp, kd) = (
        k.b_pair,
        k.a_pair,
        k.b_alone,
        k.a_alone,
        k.passive,
        k.passive_empty,
    );
    let rows = |b: usize, k: usize| -> Vec<f64> {
        let w = &run.windows[b];
        w.rows[k]
            .iter()
            .map(|x| {
                if w.duration > 0.0 {
                    x / w.duration
                } else {
                    0.0
                }
            })
            .collect()
    };
    {
        let bp = rows(PAIR, kb);
        let bs = rows(B_ALONE, kbs);
        let ap = rows(PAIR, ka);
        let as_ = rows(A_ALONE, kas);
        let diff = |x: &[f64], y: &[f64]| x.iter().zip(y).map(|(a, b)| a - b).collect::<Vec<_>>();
        vec![
            (format!("{}_pair", r.b), bp.clone()),
            (format!("{}_single", r.b), bs.clone()),
            (format!("interference_{}", r.b), diff(&bp, &bs)),
            (
                format!("passive_{}", r.b),
                diff(&rows(A_ALONE, kp), &rows(DISC_ALONE, kd)),
            ),
            (format!("{}_pair", r.a), ap.clone()),
            (format!("{}_single", r.a), as_.clone()),
            (format!("interference_{}", r.a), diff(&ap, &as_)),
        ]
    }
}

/// cumulative_torque.png: the cumulative torque on B and on A, pair against single,
/// and the interference alone on its own scale.
pub(super) fn cumulative_plot(
    path: &Path,
    ens: &Ensemble,
    cols: &[(String, Vec<f64>)],
    r: &Roles,
    win: [f64; 2],
) -> Result<()> {
    let g = &ens.radii;
    let radii: Vec<f64> = (0..g.nr).map(|j| g.centre(j as i64)).collect();
    let cum = |v: &[f64]| -> Vec<(f64, f64)> {
        let mut s = 0.0;
        radii
            .iter()
            .zip(v)
            .map(|(&r, &x)| {
                s += x;
                (r, s)
            })
            .collect()
    };
    let mut plots = Vec::new();
    for (who, base, a_orbit, extra) in [(&r.b, 0usize, r.a_b, true), (&r.a, 4usize, r.a_a, false)] {
        let mut series = vec![
            Series::line(format!("{who}, pair"), cum(&cols[base].1)),
            Series::line(format!("{who}, single"), cum(&cols[base + 1].1)),
            Series::dashed("pair − single (interference)", cum(&cols[base + 2].1)),
        ];
        if extra {
            series.push(Series::dashed(
                format!("passive on {who}'s orbit ({} alone)", r.a),
                cum(&cols[3].1),
            ));
        }
        plots.push(Panel {
            title: format!(
                "cumulative torque on {who}, window {:.1}–{:.1} orbits",
                win[0], win[1]
            ),
            x_label: "r".into(),
            y_label: "τ(<r) per unit mass".into(),
            series,
            vlines: vec![
                (a_orbit, format!("a_{who}")),
                (r.ilr_a, format!("ILR of {}", r.a)),
            ],
            ..Default::default()
        });
    }
    // The interference alone, on its own scale (it is a few % of B's torque).
    plots.insert(
        1,
        Panel {
            title: format!(
                "interference torque on {b}: τ_{b}(pair) − τ_{b}(single), and the passive particle",
                b = r.b
            ),
            x_label: "r".into(),
            y_label: "τ_int(<r) per unit mass".into(),
            series: vec![
                Series::line("pair − single", cum(&cols[2].1)).with_color(2),
                Series::dashed(
                    format!("passive on {}'s orbit: {} alone − disc alone", r.b, r.a),
                    cum(&cols[3].1),
                )
                .with_color(3),
            ],
            vlines: vec![
                (r.a_b, format!("a_{}", r.b)),
                (r.ilr_a, format!("ILR of {}", r.a)),
                (r.ilr_a - r.resonance_width, String::new()),
                (r.ilr_a + r.resonance_width, String::new()),
            ],
            hlines: vec![(0.0, String::new())],
            ..Default::default()
        },
    );
    save_panels(path, &plots, 1, (900, 480))
}

/// torques.csv: per sample interval, per member and body (columns named
/// `<member>_<body>`), the instantaneous torque and power at the interval's start and
/// their interval means.
pub(super) fn write_torques_csv(path: &Path, run: &EnsembleRun, names: &[String]) -> Result<()> {
    let columns: Vec<String> = (0..run.ens.members.len())
        .flat_map(|b| {
            member_body_names(&run.ens, b)
                .into_iter()
                .map(move |o| format!("{}_{o}", names[b]))
        })
        .collect();
    let rows = run
        .samples
        .iter()
        .map(|x| (x.t_start, x.bodies.iter().flatten()));
    write_torques(path, &columns, rows)
}

pub(super) fn passive_plot(
    path: &Path,
    run: &EnsembleRun,
    r: &Roles,
    [kb, kbs, kp, kd]: [usize; 4],
    win: [f64; 2],
) -> Result<()> {
    let mut panels = Vec::new();
    for (title, f) in [
        (
            format!(
                "torque on a passive particle on {}'s orbit: {} alone − disc alone",
                r.b, r.a
            ),
            Box::new(|s: &Sample| passive_minus_empty(s, kp, kd))
                as Box<dyn Fn(&Sample) -> (f64, f64)>,
        ),
        (
            format!("τ_{b}(pair) − τ_{b}(single)", b = r.b),
            Box::new(|s: &Sample| pair_minus_single(s, kb, kbs)),
        ),
    ] {
        let inst: Vec<(f64, f64)> = run
            .samples
            .iter()
            .map(|s| (s.t_start / ORBIT, f(s).0))
            .collect();
        // Running mean from the window's start: ∫τ dt / (t − t0).
        let mut acc = 0.0;
        let mut dur = 0.0;
        let mut running = Vec::new();
        for s in &run.samples {
            if !in_window(s.t_start, s.t_end, win) {
                continue;
            }
            acc += f(s).1 * (s.t_end - s.t_start);
            dur += s.t_end - s.t_start;
            running.push((s.t_end / ORBIT, acc / dur));
        }
        panels.push(Panel {
            title,
            x_label: "orbit".into(),
            y_label: "torque per unit mass".into(),
            series: vec![
                Series::line("instantaneous", inst),
                Series::line("running mean over the window", running),
            ],
            vlines: vec![(win[0], "window".into())],
            hlines: vec![(0.0, String::new())],
            ..Default::default()
        });
    }
    save_panels(path, &panels, 1, (900, 420))
}

/// Face-on images at the end of the run, each relative to Σ_init: pair, A alone and
/// B alone on the pair's colour scale, and pair − (A alone + B alone) on its own.
pub(super) fn interference_frames(
    dir: &Path,
    ens: &Ensemble,
    cfg: &Config,
    r: &Roles,
) -> Result<()> {
    mkdir(dir)?;
    let (sig, _, _) = ens.primitive_fields();
    let g = &ens.radii;
    let n = g.nr * g.nphi;
    let member = |b: usize| &sig[b * n..(b + 1) * n];
    let pair = perturbation_of(ens, PAIR, member(PAIR));
    let b_alone = perturbation_of(ens, B_ALONE, member(B_ALONE));
    let a_alone = perturbation_of(ens, A_ALONE, member(A_ALONE));
    // (Σ_p − Σ_A − Σ_B + Σ0)/Σ0 = δ_p − δ_A − δ_B.
    let diff: Vec<f32> = (0..n).map(|c| pair[c] - a_alone[c] - b_alone[c]).collect();
    // Colour scales from the cells outside the damping zones: the pair's for the three
    // runs, and the difference its own (it is 10–100× weaker than the waves).
    let zones = cfg.damping_zone_edges();
    let range_of = |f: &[f32]| frame_range(f, g.nr, g.nphi, g.r_min, g.r_max, zones);
    let range = cfg.output.frame_range.unwrap_or_else(|| range_of(&pair));
    let diff_range = range_of(&diff);
    let size = cfg.output.frame_size;
    let markers = |b: usize| -> Vec<Marker> {
        ens.body_positions(b)
            .into_iter()
            .map(|(name, x, y)| Marker { name, x, y })
            .collect()
    };
    let mut discs = Vec::new();
    for (stem, field, b, title, range) in [
        ("pair", &pair, PAIR, "pair".to_string(), range),
        (
            "A_alone",
            &a_alone,
            A_ALONE,
            format!("{} alone", r.a),
            range,
        ),
        (
            "B_alone",
            &b_alone,
            B_ALONE,
            format!("{} alone", r.b),
            range,
        ),
        (
            "pair_minus_singles",
            &diff,
            PAIR,
            format!("pair − ({} alone + {} alone), own scale", r.a, r.b),
            diff_range,
        ),
    ] {
        let mk = markers(b);
        let frame = Frame {
            nr: g.nr,
            nphi: g.nphi,
            r_min: g.r_min,
            r_max: g.r_max,
            field,
            markers: &mk,
            title: format!("{title}, orbit {:.2}, Σ/Σ_init − 1", ens.t / ORBIT),
            range: Some(range),
        };
        let [_, disc] = write_frames(dir, stem, &frame, size)?;
        discs.push(disc);
    }
    side_by_side(&discs, &dir.join("overview_disc.png"))
}
