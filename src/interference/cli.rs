//! `lindblad interference` and `lindblad scan`: flags, the drivers and their outputs (the
//! members and the comparison are `comparison.rs`; docs/interference.md).

use super::comparison::*;
use super::*;
use crate::config::ConfigArgs;
use crate::gpu::GpuArgs;
use crate::output::atomic::{create_dir_atomic, write_atomic, write_json_atomic};
use crate::output::frames::{frame_range, side_by_side, write_frames, Frame, Marker};
use crate::output::lock::lock_folder;
use crate::output::plot::{save_panels, Panel, Series};
use crate::run::folder::{self, finished, mkdir, record_failure, Kind};
use crate::run::outputs::perturbation_of;
use crate::run::provenance;
use resume::{progress_printer, run_checkpointed, Outcome, StopAfter};
use serde_json::{json, Value};
use std::path::{Path, PathBuf};

#[derive(Debug, Clone, clap::Args)]
pub struct InterferenceArgs {
    #[command(flatten)]
    pub config: ConfigArgs,
    #[command(flatten)]
    pub gpu: GpuArgs,
    /// Output folder (created; must be new or empty unless --resume).
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    #[command(flatten)]
    pub resume: ResumeArgs,
    /// No progress lines.
    #[arg(long)]
    pub quiet: bool,
}

/// Continuing a long command after it was killed.
#[derive(Debug, Clone, Default, clap::Args)]
pub struct ResumeArgs {
    /// Continue the run in --out from its last checkpoint (configuration from DIR).
    #[arg(long)]
    pub resume: bool,
    /// With --resume (or scan --task): continue even if the binary or the adapter
    /// differs from the one that started the run (the result is then not bit-identical).
    #[arg(long)]
    pub force: bool,
    /// Stop cleanly after N checkpoints (this invocation), as if killed after the
    /// N-th; `--resume` continues. For tests of resuming.
    #[arg(long, value_name = "N")]
    pub stop_after_outputs: Option<u64>,
}

#[derive(Debug, Clone, clap::Args)]
pub struct ScanArgs {
    #[command(flatten)]
    pub config: ConfigArgs,
    #[command(flatten)]
    pub gpu: GpuArgs,
    /// Scan one config field: KEY=V1,V2,… or KEY=FROM:TO:N (N values, ends included).
    #[arg(long, value_name = "KEY=VALUES", conflicts_with = "q_points")]
    pub vary: Option<String>,
    /// N resonant angles Q_k = 2πk/N (A unchanged, ϖ_B = λ0_B = −Q/m).
    #[arg(long, value_name = "N")]
    pub q_points: Option<usize>,
    /// Most members per ensemble (each scan point is two: pair and B alone).
    #[arg(long, default_value_t = 8)]
    pub batch: usize,
    /// Output folder (created; must be new or empty unless --resume or --task).
    #[arg(long, value_name = "DIR", required_unless_present = "collect")]
    pub out: Option<PathBuf>,
    #[command(flatten)]
    pub resume: ResumeArgs,
    /// Prepare the scan in --out as a Slurm job array (one task per ensemble batch)
    /// plus a collect job that runs when every task succeeded, and submit both.
    #[arg(long, conflicts_with_all = ["resume", "task", "collect"])]
    pub slurm: bool,
    /// With --slurm: at most M array tasks at once (`--array=0-N%M`).
    #[arg(long, value_name = "M", requires = "slurm")]
    pub array_max: Option<usize>,
    /// With --slurm: one more `#SBATCH` option for both jobs (repeat:
    /// --sbatch-arg=--partition=gpu --sbatch-arg=--gres=gpu:1).
    #[arg(
        long,
        value_name = "ARG",
        requires = "slurm",
        allow_hyphen_values = true
    )]
    pub sbatch_arg: Vec<String>,
    /// With --slurm: write the point folders and job scripts and print the sbatch
    /// commands instead of running them.
    #[arg(long, requires = "slurm")]
    pub dry_run: bool,
    /// Run batch K of the scan prepared in --out (what array task K runs): resumes
    /// from its checkpoint, or does nothing when it is done.
    #[arg(long, value_name = "K", conflicts_with_all = ["resume", "collect"])]
    pub task: Option<usize>,
    /// Assemble the outputs of the scan in DIR from its finished batches (what the
    /// collect job runs); names the points that are missing.
    #[arg(long, value_name = "DIR", conflicts_with = "out")]
    pub collect: Option<PathBuf>,
    /// No progress lines.
    #[arg(long)]
    pub quiet: bool,
}

impl ResumeArgs {
    /// Flags that make no sense on their own, before anything is opened.
    pub fn check(&self) -> Result<()> {
        if self.stop_after_outputs == Some(0) {
            return Err(Error::field(
                "--stop-after-outputs",
                0,
                "at least 1 (checkpoints before this invocation stops)",
            ));
        }
        Ok(())
    }
}

pub fn run_interference(a: &InterferenceArgs) -> Result<()> {
    let dir = a.out.clone();
    let Some((cfg, r, members, gpu)) = prepare(a)? else {
        return Ok(());
    };
    let names = member_names(&r);
    let _lock = lock_folder(&dir)?;
    let mut stop = StopAfter(a.resume.stop_after_outputs);
    let outcome = run_checkpointed(
        gpu,
        members.clone(),
        &dir.join("checkpoint"),
        &mut stop,
        &mut progress_printer("interference", a.quiet),
    )
    .inspect_err(|e| record_failure(&dir, e))?;
    let (run, wall) = match outcome {
        Outcome::Finished(run, wall) => (run, wall),
        Outcome::Stopped => {
            write_json_atomic(&dir.join("summary.json"), &json!({"status": "stopped"}))?;
            if !a.quiet {
                eprintln!(
                    "lindblad interference: stopped as asked; continue with \
                     `lindblad interference --resume --out {}`",
                    dir.display()
                );
            }
            return Ok(());
        }
    };
    let k = Bodies::of(&run.ens, &r)?;
    let c = compare(&run, PAIR, B_ALONE, &r)?;
    let (summary, passive) = summary_json(&run, &cfg, &r, &c, &k, &names, &members, wall);
    write_torques_csv(&dir.join("torques.csv"), &run, &names)?;
    super::members::write_member_runs(&dir.join("members"), &run, &names)?;
    let cols = profile_columns(&run, &r, &k);
    write_profile_csv(&dir.join("torque_profile.csv"), &run.ens, &cols)?;
    let win = cfg.window_orbits();
    cumulative_plot(&dir.join("cumulative_torque.png"), &run.ens, &cols, &r, win)?;
    passive_plot(
        &dir.join("passive_torque.png"),
        &run,
        &r,
        [k.b_pair, k.b_alone, k.passive, k.passive_empty],
        win,
    )?;
    interference_frames(&dir.join("frames"), &run.ens, &cfg, &r)?;
    // Last: a summary saying "finished" means every other output is complete.
    write_json_atomic(&dir.join("summary.json"), &summary)?;
    if !a.quiet {
        eprintln!(
            "lindblad interference: τ_{b}(pair) {:.4e}  τ_{b}(single) {:.4e}  τ_int {:.4e}  passive {:.4e}  ({wall:.1} s)",
            c.torque_b_pair,
            c.torque_b_single,
            c.interference_b(),
            passive,
            b = r.b
        );
    }
    Ok(())
}

/// The members' names, in member order.
fn member_names(r: &Roles) -> [String; 4] {
    [
        "pair".to_string(),
        format!("{}_alone", r.b),
        format!("{}_alone", r.a),
        "disc_alone".to_string(),
    ]
}

/// What `prepare` hands the run: its configuration, the pair's roles, the four
/// members (`member_names`) and the GPU.
type Prepared = (Config, Roles, Vec<Config>, Arc<Gpu>);

/// The input of an interference run, checked before anything is written, then the
/// folder of a new run created whole (or a resumed one's provenance recorded): the
/// configuration, the pair's roles, the four members and the GPU. None when a
/// resumed run is already finished.
fn prepare(a: &InterferenceArgs) -> Result<Option<Prepared>> {
    let dir = &a.out;
    a.resume.check()?;
    if a.resume.force && !a.resume.resume {
        return Err(Error::Input(
            "--force only applies to --resume (continuing a run with another binary or adapter)"
                .into(),
        ));
    }
    let cfg = if a.resume.resume {
        folder::resume_config(dir, Kind::Interference, &a.config)?
    } else {
        let cfg = a.config.resolve_telling(a.quiet)?;
        folder::expect_new(dir, Kind::Interference)?;
        cfg
    };
    // Both a new and a resumed run build their members from config.toml's text.
    let cfg = Config::from_toml_str(&cfg.to_toml_string(), "config.toml")?;
    let (r, members) = interference_members(&cfg)?;
    let gpu = Arc::new(Gpu::new(a.gpu)?);
    // Before the folder: an ensemble the device cannot hold writes nothing.
    crate::hydro::limits::check_ensemble(&gpu, &members)?;
    if a.resume.resume {
        if finished(dir) {
            if !a.quiet {
                eprintln!(
                    "lindblad interference: {} is already finished",
                    dir.display()
                );
            }
            return Ok(None);
        }
        provenance::check(dir, &gpu, a.resume.force)?;
        provenance::record_resume(dir, &gpu)?;
    } else {
        let names = member_names(&r);
        create_dir_atomic(dir, |d| {
            mkdir(&d.join("members"))?;
            write_atomic(&d.join("config.toml"), cfg.to_toml_string().as_bytes())?;
            for (n, c) in names.iter().zip(&members) {
                write_atomic(
                    &d.join("members").join(format!("{n}.toml")),
                    c.to_toml_string().as_bytes(),
                )?;
            }
            provenance::write_new(d, &gpu)
        })?;
    }
    Ok(Some((cfg, r, members, gpu)))
}

/// Where each body of the comparison is in its member's body list.
struct Bodies {
    /// B in the pair and alone, A in the pair and alone.
    b_pair: usize,
    a_pair: usize,
    b_alone: usize,
    a_alone: usize,
    /// The passive particle on B's orbit with A alone, and in the empty disc.
    passive: usize,
    passive_empty: usize,
}

impl Bodies {
    fn of(ens: &Ensemble, r: &Roles) -> Result<Bodies> {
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

/// summary.json of a finished run (keys named after the planets), and the passive
/// particle's net torque: one document, every field of it in one place.
#[allow(clippy::too_many_arguments)]
fn summary_json(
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
    let passive_net = |s: &Sample| {
        let (v, d) = (s.bodies[A_ALONE][kp], s.bodies[DISC_ALONE][kd]);
        (v[0] - d[0], v[2] - d[2])
    };
    let passive_stats = window_stats(&run.samples, win, &passive_net);
    let passive_raw_stats = window_stats(&run.samples, win, &|s| {
        let v = s.bodies[A_ALONE][kp];
        (v[0], v[2])
    });
    let int_stats = window_stats(&run.samples, win, &|s| {
        (
            s.bodies[PAIR][kb][0] - s.bodies[B_ALONE][kbs][0],
            s.bodies[PAIR][kb][2] - s.bodies[B_ALONE][kbs][2],
        )
    });
    let g = &ens.radii;
    let mut summary = json!({
        "status": "finished",
        "adapter": ens.gpu.info.name,
        "torque_B_pair": c.torque_b_pair,
        "torque_B_single": c.torque_b_single,
        "interference_B": c.interference_b(),
        "passive_B": tp,
        "torque_A_pair": c.torque_a_pair,
        "torque_A_single": tas,
        "interference_A": c.torque_a_pair - tas,
        "power_B_pair": c.power_b_pair,
        "power_B_single": c.power_b_single,
        "power_interference_B": c.power_b_pair - c.power_b_single,
        "power_passive_B": pp,
        "power_A_pair": c.power_a_pair,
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
    }
    // Rename the generic keys to the planets' names (torque_B_pair → torque_<B>_pair).
    let summary = rename_keys(summary, r);
    (summary, tp)
}

/// torque_profile.csv's columns: the window's mean torque per row on B and A in the
/// pair and alone, their differences, and the passive particle's net.
fn profile_columns(run: &EnsembleRun, r: &Roles, k: &Bodies) -> Vec<(String, Vec<f64>)> {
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
fn cumulative_plot(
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

/// torques.csv: per sample interval, per member and body, the instantaneous torque
/// and power at the interval's start and their interval means.
fn write_torques_csv(path: &Path, run: &EnsembleRun, names: &[String]) -> Result<()> {
    let mut s = String::from("t,orbit");
    for (b, m) in run.ens.members.iter().enumerate() {
        for o in &m.orbits {
            let n = format!("{}_{}", names[b], o.name);
            s.push_str(&format!(
                ",{n}_torque,{n}_power,{n}_torque_mean,{n}_power_mean"
            ));
        }
    }
    s.push('\n');
    for x in &run.samples {
        s.push_str(&format!("{},{}", x.t_start, x.t_start / ORBIT));
        for m in &x.bodies {
            for v in m {
                s.push_str(&format!(",{:e},{:e},{:e},{:e}", v[0], v[1], v[2], v[3]));
            }
        }
        s.push('\n');
    }
    write_atomic(path, s.as_bytes())
}

/// torque_profile.csv: r, then per column the window-mean dτ/dr and τ(<r).
fn write_profile_csv(path: &Path, ens: &Ensemble, cols: &[(String, Vec<f64>)]) -> Result<()> {
    let g = &ens.radii;
    let mut s = String::from("r");
    for (n, _) in cols {
        s.push_str(&format!(",{n}_dtau_dr,{n}_tau_cumulative"));
    }
    s.push('\n');
    let mut cum = vec![0.0; cols.len()];
    for j in 0..g.nr {
        s.push_str(&format!("{}", g.centre(j as i64)));
        for (k, (_, v)) in cols.iter().enumerate() {
            cum[k] += v[j];
            s.push_str(&format!(",{:e},{:e}", v[j] / g.dr, cum[k]));
        }
        s.push('\n');
    }
    write_atomic(path, s.as_bytes())
}

fn passive_plot(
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
            Box::new(|s: &Sample| {
                let (v, d) = (s.bodies[A_ALONE][kp], s.bodies[DISC_ALONE][kd]);
                (v[0] - d[0], v[2] - d[2])
            }) as Box<dyn Fn(&Sample) -> (f64, f64)>,
        ),
        (
            format!("τ_{b}(pair) − τ_{b}(single)", b = r.b),
            Box::new(|s: &Sample| {
                (
                    s.bodies[PAIR][kb][0] - s.bodies[B_ALONE][kbs][0],
                    s.bodies[PAIR][kb][2] - s.bodies[B_ALONE][kbs][2],
                )
            }),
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
            let mid = 0.5 * (s.t_start + s.t_end) / ORBIT;
            if mid < win[0] || mid > win[1] {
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
fn interference_frames(dir: &Path, ens: &Ensemble, cfg: &Config, r: &Roles) -> Result<()> {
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
    let size = cfg.output.frame_size.max(200);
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
