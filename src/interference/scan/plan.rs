//! The scan's plan: its points, their batches, and scan.json, fixed at prepare time
//! (members of one ensemble share dt, so the batching is part of the result).

use super::super::*;
use crate::config::ConfigArgs;
use crate::output::atomic::{create_dir_atomic, write_atomic, write_json_atomic};
use crate::pair::roles;
use crate::run::folder::mkdir;
use crate::run::provenance;
use crate::slurm;
use serde::{Deserialize, Serialize};
use serde_json::Value;
use std::path::{Path, PathBuf};

pub const PLAN: &str = crate::run::folder::SCAN_PLAN;
pub const PLAN_VERSION: u32 = 1;

/// One scan point: its label, the varied value (or Q), and the pair configuration.
pub struct Point {
    label: String,
    value: Value,
    q: f64,
    pair: Config,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct PlanPoint {
    pub label: String,
    pub value: Value,
    pub q_bits: u64,
    pub batch: usize,
}

/// scan.json: what every later step (tasks, collect, resume) reads.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Plan {
    pub version: u32,
    pub vary: Option<String>,
    pub q_scan: bool,
    pub points_per_batch: usize,
    pub batches: usize,
    pub points: Vec<PlanPoint>,
    /// The flags that pick the adapter, for the tasks' command lines.
    pub gpu_flags: Vec<String>,
}

impl Plan {
    pub fn in_batch(&self, k: usize) -> Vec<usize> {
        (0..self.points.len())
            .filter(|&i| self.points[i].batch == k)
            .collect()
    }
}

pub fn batch_dir(dir: &Path, k: usize) -> PathBuf {
    dir.join("batches").join(format!("{k:03}"))
}

pub fn member_file(k: usize) -> String {
    format!("{k:02}.toml")
}

/// The points of a scan: one per value of `vary` (KEY=VALUES), or `angles` resonant
/// angles (`--q-points`); and the varied key (none for a Q scan). Each point's pair is
/// the configuration of `config` with its change.
pub fn points(
    config: &ConfigArgs,
    vary: Option<&str>,
    angles: Option<usize>,
    quiet: bool,
) -> Result<(Vec<Point>, Option<String>)> {
    match (vary, angles) {
        (Some(spec), None) => {
            let (key, vals) = crate::config::vary_values(spec)?;
            let mut out = Vec::new();
            for (i, v) in vals.into_iter().enumerate() {
                let mut c = config.clone();
                c.set.push(format!("{key}={v}"));
                // What `--orbits` adjusted is the same at every point: said once.
                let pair = c.resolve_telling(quiet || i > 0)?;
                let q = roles(&pair)?.q;
                let value = v
                    .parse::<f64>()
                    .map(Value::from)
                    .unwrap_or_else(|_| Value::from(v.clone()));
                out.push(Point {
                    label: format!("{key}={v}"),
                    value,
                    q,
                    pair,
                });
            }
            Ok((out, Some(key)))
        }
        (None, Some(n)) => {
            if n < 3 {
                return Err(Error::field(
                    "--q-points",
                    n,
                    "at least 3 (the n = 1 projection needs three angles)",
                ));
            }
            let base = config.resolve_telling(quiet)?;
            let r = roles(&base)?;
            let mut out = Vec::new();
            for q in q_points(n) {
                out.push(Point {
                    label: format!("Q={q:.6}"),
                    value: Value::from(q),
                    q,
                    pair: at_q(&base, &r, q)?,
                });
            }
            Ok((out, None))
        }
        _ => Err(Error::Input(
            "scan: give exactly one of --vary KEY=… and --q-points N".into(),
        )),
    }
}

/// Points per ensemble: `--batch` members, and what the device holds (a point is a
/// pair and its single run). Refused before the folder exists when not even one
/// point fits.
fn points_per_batch(gpu: &Gpu, first: &Point, batch: usize) -> Result<usize> {
    let r = roles(&first.pair)?;
    let point = [first.pair.clone(), single_inner(&first.pair, &r)?];
    let fit = crate::hydro::limits::members_on(gpu, &point)? as usize;
    if fit < point.len() {
        crate::hydro::limits::check_ensemble(gpu, &point)?;
    }
    Ok((batch.min(fit) / 2).max(1))
}

/// The command that runs batch `k` of the scan in `dir`.
pub fn task_command(exe: &Path, dir: &Path, k: &str, plan: &Plan) -> Vec<String> {
    let mut v = vec![
        exe.display().to_string(),
        "scan".into(),
        "--task".into(),
        k.into(),
        "--out".into(),
        dir.display().to_string(),
    ];
    v.extend(plan.gpu_flags.iter().cloned());
    v
}

pub fn read_plan(dir: &Path) -> Result<Plan> {
    let p = dir.join(PLAN);
    let text = std::fs::read_to_string(&p).map_err(|e| {
        Error::Input(format!(
            "{}: {e}; {} holds no prepared lindblad scan",
            p.display(),
            dir.display()
        ))
    })?;
    let plan: Plan = serde_json::from_str(&text)
        .map_err(|e| Error::Input(format!("{}: not a lindblad scan plan: {e}", p.display())))?;
    if plan.version != PLAN_VERSION {
        return Err(Error::Input(format!(
            "{}: scan plan version {} (this lindblad reads {PLAN_VERSION})",
            p.display(),
            plan.version
        )));
    }
    Ok(plan)
}

/// Write the scan folder: configuration, plan, provenance, one folder per batch of at
/// most `batch` members; `gpu_flags` go on the tasks' command lines.
pub fn prepare(
    dir: &Path,
    pts: &[Point],
    key: Option<String>,
    batch: usize,
    gpu_flags: Vec<String>,
    gpu: &Gpu,
) -> Result<Plan> {
    let per = points_per_batch(gpu, &pts[0], batch)?;
    let plan = Plan {
        version: PLAN_VERSION,
        q_scan: key.is_none(),
        vary: key,
        points_per_batch: per,
        batches: pts.len().div_ceil(per),
        points: pts
            .iter()
            .enumerate()
            .map(|(i, p)| PlanPoint {
                label: p.label.clone(),
                value: p.value.clone(),
                q_bits: p.q.to_bits(),
                batch: i / per,
            })
            .collect(),
        gpu_flags,
    };
    let exe = std::env::current_exe()
        .map_err(|e| Error::Run(format!("where is this lindblad binary: {e}")))?;
    let abs = std::path::absolute(dir)
        .map_err(|e| Error::Run(format!("--out {}: {e}", dir.display())))?;
    create_dir_atomic(dir, |d| {
        write_atomic(
            &d.join("config.toml"),
            pts[0].pair.to_toml_string().as_bytes(),
        )?;
        for k in 0..plan.batches {
            let b = batch_dir(d, k);
            mkdir(&b.join("members"))?;
            for (j, &i) in plan.in_batch(k).iter().enumerate() {
                let r = roles(&pts[i].pair)?;
                let single = single_inner(&pts[i].pair, &r)?;
                for (m, c) in [(2 * j, &pts[i].pair), (2 * j + 1, &single)] {
                    write_atomic(
                        &b.join("members").join(member_file(m)),
                        c.to_toml_string().as_bytes(),
                    )?;
                }
            }
            // The command names the scan's own folder, not this temporary one.
            let cmd = slurm::shell_line(&task_command(&exe, &abs, &k.to_string(), &plan));
            write_atomic(&b.join("command"), format!("{cmd}\n").as_bytes())?;
        }
        let v = serde_json::to_value(&plan).map_err(|e| Error::Run(format!("{PLAN}: {e}")))?;
        write_json_atomic(&d.join(PLAN), &v)?;
        provenance::write_new(d, gpu)
    })?;
    Ok(plan)
}

pub fn read_members(b: &Path, n: usize) -> Result<Vec<Config>> {
    (0..2 * n)
        .map(|m| Config::from_file(&b.join("members").join(member_file(m))))
        .collect()
}
