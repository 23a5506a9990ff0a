//! scan.csv, summary.json and tau_int.png, assembled from the batches' results.

use super::super::comparison::{rename_keys, Comparison};
use super::super::*;
use super::batch::{from_bits, read_result, RESULT};
use super::plan::{batch_dir, read_members, read_plan, Plan, PLAN};
use crate::output::atomic::{write_atomic, write_json_atomic};
use crate::output::plot::{save_panels, Panel, Series};
use crate::pair::roles;
use crate::run::folder::{self, Kind};
use serde_json::{json, Value};
use std::path::Path;

/// What `collect` assembled: the number of points, the batches' wall seconds summed,
/// and the adapters they ran on (more than one: points differ at round-off).
pub struct CollectReport {
    pub points: usize,
    pub wall: f64,
    pub adapters: Vec<String>,
}

/// Assemble scan.csv, summary.json and tau_int.png from the batches' results.
pub fn collect(dir: &Path) -> Result<CollectReport> {
    folder::expect(dir, Kind::Scan, "--collect")?;
    let plan = read_plan(dir)?;
    let first = Config::from_file(&dir.join("config.toml"))?;
    let r0 = roles(&first)?;
    let got = read_results(dir, &plan)?;
    write_atomic(&dir.join("scan.csv"), scan_csv(&plan, &got.rows).as_bytes())?;
    let mut summary = summary_json(&plan, &first, &r0, &got);
    let mut panels = Vec::new();
    if plan.q_scan {
        let (fields, panel) = q_projection(&plan, &got.rows, &first, &r0);
        if let Value::Object(m) = &mut summary {
            m.extend(fields);
        }
        panels.push(panel);
    } else {
        panels.extend(vary_panel(&plan, &got.rows, &r0));
    }
    let summary = rename_keys_deep(summary, &r0);
    if !panels.is_empty() {
        save_panels(&dir.join("tau_int.png"), &panels, 1, (900, 600))?;
    }
    // Last: a summary saying "finished" means every other output is complete.
    write_json_atomic(&dir.join("summary.json"), &summary)?;
    Ok(CollectReport {
        points: got.rows.len(),
        wall: got.wall,
        adapters: got.adapters,
    })
}

/// summary.json before its keys are named after the planets (`rename_keys_deep`) and
/// before a Q scan's projection is added: one document, every field in one place.
fn summary_json(plan: &Plan, first: &Config, r0: &Roles, got: &Collected) -> Value {
    let (rows, pts) = (&got.rows, &plan.points);
    let (adapters, members, wall) = (&got.adapters, got.members, got.wall);
    let key = &plan.vary;
    json!({
        "status": "finished",
        "adapter": adapters.join(", "),
        "vary": key,
        "points": rows.iter().map(|(i, r, c)| {
            let mut p = c.json_fields();
            p.insert("label".into(), json!(pts[*i].label));
            p.insert("value".into(), pts[*i].value.clone());
            p.insert("resonant_angle_Q".into(), json!(r.q));
            Value::Object(p)
        }).collect::<Vec<_>>(),
        "names": {"B": r0.b, "A": r0.a},
        "m": r0.m,
        "ilr_A_radius": r0.ilr_a,
        "grid": [first.grid.nr, first.grid.nphi],
        "window_requested": first.window_orbits(),
        "points_per_batch": plan.points_per_batch,
        "batches": plan.batches,
        "members": members,
        "wall_seconds": wall,
        "units": "torque and power per unit planet mass, by the disc, code units; Q in rad",
    })
}

/// τ_int against the varied field's value, where every point's value is a number.
fn vary_panel(plan: &Plan, rows: &[(usize, Roles, Comparison)], r0: &Roles) -> Option<Panel> {
    let xs: Option<Vec<f64>> = rows
        .iter()
        .map(|x| plan.points[x.0].value.as_f64())
        .collect();
    let tau = rows.iter().map(|x| x.2.interference_b());
    Some(Panel {
        title: format!("interference torque on {}", r0.b),
        x_label: plan.vary.clone().unwrap_or_default(),
        y_label: "τ_int per unit mass".into(),
        series: vec![Series::points("τ_int", xs?.into_iter().zip(tau).collect())],
        hlines: vec![(0.0, String::new())],
        ..Default::default()
    })
}

/// What the finished batches of a scan hold: per point (in order) its roles and
/// comparison, the adapters they ran on, their wall seconds and member count.
struct Collected {
    rows: Vec<(usize, Roles, Comparison)>,
    adapters: Vec<String>,
    wall: f64,
    members: usize,
}

/// Every batch's result, or an error naming the batches that have none yet and how to
/// run them.
fn read_results(dir: &Path, plan: &Plan) -> Result<Collected> {
    let mut rows: Vec<Option<(Roles, Comparison)>> = vec![None; plan.points.len()];
    let mut adapters: Vec<String> = Vec::new();
    let mut wall = 0.0;
    let mut members = 0;
    let mut missing = Vec::new();
    for k in 0..plan.batches {
        let Some(res) = read_result(dir, k)? else {
            missing.push(k);
            continue;
        };
        let idx = plan.in_batch(k);
        if res.points != idx || res.comparisons.len() != idx.len() {
            return Err(Error::Input(format!(
                "{}: holds points {:?}, but {PLAN} puts {idx:?} in batch {k}",
                batch_dir(dir, k).join(RESULT).display(),
                res.points
            )));
        }
        let cfgs = read_members(&batch_dir(dir, k), idx.len())?;
        for (j, &i) in idx.iter().enumerate() {
            rows[i] = Some((roles(&cfgs[2 * j])?, from_bits(&res.comparisons[j])));
        }
        if !adapters.contains(&res.adapter) {
            adapters.push(res.adapter.clone());
        }
        wall += res.wall_seconds;
        members += 2 * idx.len();
    }
    if !missing.is_empty() {
        let names: Vec<String> = missing
            .iter()
            .map(|&k| {
                let labels: Vec<&str> = plan
                    .in_batch(k)
                    .iter()
                    .map(|&i| plan.points[i].label.as_str())
                    .collect();
                format!("batch {k} ({})", labels.join(", "))
            })
            .collect();
        return Err(Error::Run(format!(
            "scan {}: {} of {} batches have no result yet: {}. Run each with \
             `lindblad scan --task K --out {}` (or resubmit the array), then collect again",
            dir.display(),
            missing.len(),
            plan.batches,
            names.join("; "),
            dir.display()
        )));
    }
    let rows: Vec<(usize, Roles, Comparison)> = rows
        .into_iter()
        .enumerate()
        .map(|(i, x)| {
            let (r, c) = x.expect("every batch has a result");
            (i, r, c)
        })
        .collect();
    Ok(Collected {
        rows,
        adapters,
        wall,
        members,
    })
}

/// scan.csv: a line per point, its label, value and Q, then `Comparison::named`.
fn scan_csv(plan: &Plan, rows: &[(usize, Roles, Comparison)]) -> String {
    let pts = &plan.points;
    let mut s = String::from("label,value,Q");
    for (name, _) in Comparison::default().named() {
        s.push_str(&format!(",{name}"));
    }
    s.push('\n');
    for (i, _, c) in rows {
        let p = &pts[*i];
        s.push_str(&format!(
            "{},{},{}",
            p.label,
            p.value,
            f64::from_bits(p.q_bits)
        ));
        for (_, v) in c.named() {
            s.push_str(&format!(",{v:e}"));
        }
        s.push('\n');
    }
    s
}

/// A Q scan's n = 1 projection of τ_int(Q), the noise floor from B alone and the linear
/// theory, as summary fields and a panel.
fn q_projection(
    plan: &Plan,
    rows: &[(usize, Roles, Comparison)],
    first: &Config,
    r0: &Roles,
) -> (serde_json::Map<String, Value>, Panel) {
    let pts = &plan.points;
    let q_of = |i: usize| f64::from_bits(pts[i].q_bits);
    let tau: Vec<f64> = rows.iter().map(|x| x.2.interference_b()).collect();
    let single: Vec<f64> = rows.iter().map(|x| x.2.torque_b_single).collect();
    let qs: Vec<f64> = rows.iter().map(|x| q_of(x.0)).collect();
    let (pa, pb, amp, ph) = project_n1(&qs, &tau);
    let mean_s = single.iter().sum::<f64>() / single.len() as f64;
    let sd = (single.iter().map(|x| (x - mean_s).powi(2)).sum::<f64>()
        / (single.len() - 1).max(1) as f64)
        .sqrt();
    let spread = single.iter().cloned().fold(f64::MIN, f64::max)
        - single.iter().cloned().fold(f64::MAX, f64::min);
    let theory = theory_curve(first, r0.m);
    let mut m = serde_json::Map::new();
    m.insert(
        "projection_n1".into(),
        json!({"A_sin": pa, "B_cos": pb, "amplitude": amp, "phase": ph,
                       "convention": "tau_int(Q) ~ A sin Q + B cos Q = amplitude cos(Q - phase)"}),
    );
    m.insert(
                "noise_floor".into(),
                json!({"single_B_sd": sd, "single_B_spread": spread, "single_B_mean": mean_s,
                       "note": "B alone at different Q is the same physics rotated: its spread is the noise floor of tau_int"}),
            );
    m.insert(
        "theory_softened_per_mass".into(),
        match theory {
            Some((amp, ph)) => json!({"amplitude": amp, "phase": ph}),
            None => Value::Null,
        },
    );
    let fine: Vec<f64> = (0..=200).map(|k| 2.0 * PI * k as f64 / 200.0).collect();
    let mut series = vec![
        Series::points(
            "τ_int simulated",
            qs.iter().cloned().zip(tau.iter().cloned()).collect(),
        ),
        Series::dashed(
            "n = 1 projection",
            fine.iter().map(|&q| (q, amp * (q - ph).cos())).collect(),
        ),
    ];
    if let Some((ta, tp)) = theory {
        series.push(Series::line(
            "linear theory (softened, per unit mass)",
            fine.iter().map(|&q| (q, ta * (q - tp).cos())).collect(),
        ));
    }
    let panel = Panel {
        title: format!(
            "interference torque on {} vs Q (noise floor sd {:.2e})",
            r0.b, sd
        ),
        x_label: "Q (rad)".into(),
        y_label: "τ_int per unit mass".into(),
        series,
        hlines: vec![(0.0, String::new())],
        ..Default::default()
    };
    (m, panel)
}

fn rename_keys_deep(v: Value, r: &Roles) -> Value {
    match v {
        Value::Object(_) => {
            let Value::Object(m) = rename_keys(v, r) else {
                unreachable!()
            };
            Value::Object(
                m.into_iter()
                    .map(|(k, x)| (k, rename_keys_deep(x, r)))
                    .collect(),
            )
        }
        Value::Array(a) => Value::Array(a.into_iter().map(|x| rename_keys_deep(x, r)).collect()),
        v => v,
    }
}

/// The softened-scheme linear theory τ_int(Q) per unit mass of B: (amplitude, phase)
/// of T = amplitude cos(Q − phase); `None` where the theory does not apply.
pub fn theory_curve(cfg: &Config, m: u32) -> Option<(f64, f64)> {
    let (sys, _, _) = crate::theory::system_from_config(cfg, Some(m)).ok()?;
    let z = crate::theory::softened::softened_torque(&sys, crate::theory::softened::SAMPLES).t_b;
    let z = z.scale(1.0 / sys.b.mu);
    let amp = (z.re * z.re + z.im * z.im).sqrt();
    amp.is_finite().then(|| (amp, wrap_angle(z.im.atan2(z.re))))
}
