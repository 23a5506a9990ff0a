//! `lindblad scan`: points, their ensemble batches, and the outputs assembled from
//! the batches' results.
//!
//! Layout of a scan folder:
//! - `config.toml` (the first point's pair), `provenance.json`, `scan.json` (the
//!   points, their batches, the adapter flags);
//! - `batches/NNN/`, one per ensemble batch, self-contained: `members/MM.toml` (pair
//!   then B alone, per point), `command` (the line that runs it), and while it runs
//!   `checkpoint/`; when it is done `result.json` (every number as IEEE bits).
//! - `scan.csv`, `summary.json`, `tau_int.png`: written by `collect` from the
//!   results, summary last.
//!
//! A local scan and a Slurm scan are the same three steps (prepare, run every
//! batch, collect) with the batches run in this process or as array tasks, so they
//! give the same numbers on the same adapter: the batches are fixed at prepare time
//! (members of one ensemble share dt, so the batching is part of the result).

use super::cli::ScanArgs;
use super::comparison::{compare, rename_keys, Comparison};
use super::resume::{has_checkpoint, progress_printer, run_checkpointed, Outcome, StopAfter};
use super::*;
use crate::output::atomic::{create_dir_atomic, write_atomic, write_json_atomic};
use crate::output::lock::lock_folder;
use crate::output::plot::{save_panels, Panel, Series};
use crate::pair::roles;
use crate::run::checkpoint::{read_checked_json, write_checked_json};
use crate::run::folder::{self, finished, mkdir, record_failure, Kind};
use crate::run::provenance;
use crate::slurm;
use clap::ValueEnum;
use serde::{Deserialize, Serialize};
use serde_json::{json, Value};
use std::path::{Path, PathBuf};

pub const PLAN: &str = "scan.json";
const PLAN_VERSION: u32 = 1;
const RESULT: &str = "result.json";

/// One scan point: its label, the varied value (or Q), and the pair configuration.
struct Point {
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
    fn in_batch(&self, k: usize) -> Vec<usize> {
        (0..self.points.len())
            .filter(|&i| self.points[i].batch == k)
            .collect()
    }
}

/// A finished batch: per point (in batch order) the comparison's six numbers as bits.
#[derive(Debug, Clone, Serialize, Deserialize)]
struct BatchResult {
    version: u32,
    batch: usize,
    points: Vec<usize>,
    comparisons: Vec<[u64; 6]>,
    adapter: String,
    steps: u64,
    wall_seconds: f64,
}

fn to_bits(c: &Comparison) -> [u64; 6] {
    [
        c.torque_b_pair,
        c.torque_b_single,
        c.power_b_pair,
        c.power_b_single,
        c.torque_a_pair,
        c.power_a_pair,
    ]
    .map(f64::to_bits)
}

fn from_bits(b: &[u64; 6]) -> Comparison {
    let f = b.map(f64::from_bits);
    Comparison {
        torque_b_pair: f[0],
        torque_b_single: f[1],
        power_b_pair: f[2],
        power_b_single: f[3],
        torque_a_pair: f[4],
        power_a_pair: f[5],
    }
}

pub fn batch_dir(dir: &Path, k: usize) -> PathBuf {
    dir.join("batches").join(format!("{k:03}"))
}

fn member_file(k: usize) -> String {
    format!("{k:02}.toml")
}

fn parse_values(spec: &str) -> Result<Vec<String>> {
    let parts: Vec<&str> = spec.split(':').collect();
    if parts.len() == 3 {
        let bad = || {
            Error::Input(format!(
                "--vary …={spec}: FROM:TO:N needs two numbers and N ≥ 2"
            ))
        };
        let a: f64 = parts[0].trim().parse().map_err(|_| bad())?;
        let b: f64 = parts[1].trim().parse().map_err(|_| bad())?;
        let n: usize = parts[2].trim().parse().map_err(|_| bad())?;
        if n < 2 {
            return Err(bad());
        }
        return Ok((0..n)
            .map(|k| format!("{}", a + (b - a) * k as f64 / (n - 1) as f64))
            .collect());
    }
    let v: Vec<String> = spec.split(',').map(|s| s.trim().to_string()).collect();
    if v.iter().any(|s| s.is_empty()) {
        return Err(Error::Input(format!("--vary: empty value in `{spec}`")));
    }
    Ok(v)
}

fn points(a: &ScanArgs) -> Result<(Vec<Point>, Option<String>)> {
    match (&a.vary, a.q_points) {
        (Some(spec), None) => {
            let (key, vals) = spec.split_once('=').ok_or_else(|| {
                Error::Input(format!(
                    "--vary `{spec}`: expected KEY=V1,V2,… or KEY=FROM:TO:N"
                ))
            })?;
            let mut out = Vec::new();
            for (i, v) in parse_values(vals)?.into_iter().enumerate() {
                let mut c = a.config.clone();
                c.set.push(format!("{key}={v}"));
                // What `--orbits` adjusted is the same at every point: said once.
                let pair = c.resolve_telling(a.quiet || i > 0)?;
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
            Ok((out, Some(key.to_string())))
        }
        (None, Some(n)) => {
            if n < 3 {
                return Err(Error::field(
                    "--q-points",
                    n,
                    "at least 3 (the n = 1 projection needs three angles)",
                ));
            }
            let base = a.config.resolve_telling(a.quiet)?;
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

fn gpu_flags(g: &crate::gpu::GpuArgs) -> Vec<String> {
    let name = |v: Option<clap::builder::PossibleValue>| {
        v.map(|p| p.get_name().to_string()).unwrap_or_default()
    };
    vec![
        "--adapter".into(),
        name(g.adapter.to_possible_value()),
        "--backend".into(),
        name(g.backend.to_possible_value()),
    ]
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

/// Write the scan folder: configuration, plan, provenance, one folder per batch.
fn prepare(
    dir: &Path,
    a: &ScanArgs,
    pts: &[Point],
    key: Option<String>,
    gpu: &Gpu,
) -> Result<Plan> {
    let per = points_per_batch(gpu, &pts[0], a.batch)?;
    let plan = Plan {
        version: PLAN_VERSION,
        vary: key,
        q_scan: a.q_points.is_some(),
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
        gpu_flags: gpu_flags(&a.gpu),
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

fn read_members(b: &Path, n: usize) -> Result<Vec<Config>> {
    (0..2 * n)
        .map(|m| Config::from_file(&b.join("members").join(member_file(m))))
        .collect()
}

fn read_result(dir: &Path, k: usize) -> Result<Option<BatchResult>> {
    read_checked_json(&batch_dir(dir, k).join(RESULT))
}

/// What running one batch came to.
pub enum TaskOutcome {
    Done,
    AlreadyDone,
    Stopped,
}

/// Run batch `k`: nothing if it has a result, from its checkpoint if it has one.
fn run_batch(
    dir: &Path,
    plan: &Plan,
    k: usize,
    gpu: &Arc<Gpu>,
    stop: &mut StopAfter,
    force: bool,
    quiet: bool,
) -> Result<TaskOutcome> {
    if read_result(dir, k)?.is_some() {
        return Ok(TaskOutcome::AlreadyDone);
    }
    let b = batch_dir(dir, k);
    let idx = plan.in_batch(k);
    let members = read_members(&b, idx.len())?;
    let rs = idx
        .iter()
        .map(|&i| roles(&members[2 * (i - idx[0])]))
        .collect::<Result<Vec<_>>>()?;
    let _lock = lock_folder(&b)?;
    if read_result(dir, k)?.is_some() {
        // Finished by another process while this one waited to start.
        return Ok(TaskOutcome::AlreadyDone);
    }
    let ckpt = b.join("checkpoint");
    // The batch's own record: its checkpoint continues only on the adapter it began on.
    if has_checkpoint(&ckpt) {
        provenance::check(&b, gpu, force)?;
        provenance::record_resume(&b, gpu)?;
    } else {
        provenance::write_new(&b, gpu)?;
    }
    if !quiet {
        eprintln!(
            "lindblad scan: batch {}/{}: {} members{}",
            k + 1,
            plan.batches,
            members.len(),
            if has_checkpoint(&ckpt) {
                ", from its checkpoint"
            } else {
                ""
            }
        );
    }
    let outcome = run_checkpointed(
        gpu.clone(),
        members,
        &ckpt,
        stop,
        &mut progress_printer("scan", quiet),
    )
    .inspect_err(|e| record_failure(&b, e))?;
    let (run, wall) = match outcome {
        Outcome::Finished(run, wall) => (run, wall),
        Outcome::Stopped => return Ok(TaskOutcome::Stopped),
    };
    let comparisons = rs
        .iter()
        .enumerate()
        .map(|(j, r)| compare(&run, 2 * j, 2 * j + 1, r).map(|c| to_bits(&c)))
        .collect::<Result<Vec<_>>>()?;
    let res = BatchResult {
        version: PLAN_VERSION,
        batch: k,
        points: idx,
        comparisons,
        adapter: gpu.info.name.clone(),
        steps: run.ens.steps,
        wall_seconds: wall,
    };
    write_checked_json(&b.join(RESULT), &res)?;
    // The result holds everything collect needs; the GPU state is large. A failure
    // recorded by an earlier attempt no longer holds.
    let _ = std::fs::remove_dir_all(&ckpt);
    let _ = std::fs::remove_file(b.join("summary.json"));
    Ok(TaskOutcome::Done)
}

/// `lindblad scan`: new, resumed, one task, Slurm, or collect. One branch per mode,
/// each checking its flags and calling its function, so the function is the list of
/// modes.
pub fn run(a: &ScanArgs) -> Result<()> {
    if let Some(d) = &a.collect {
        if a.config.any_given() || a.resume.resume {
            return Err(Error::Input(
                "--collect DIR reads everything from DIR; drop the other flags".into(),
            ));
        }
        return collect(d, a.quiet);
    }
    let dir = a
        .out
        .clone()
        .ok_or_else(|| Error::Input("scan: give --out DIR (or --collect DIR)".into()))?;
    a.resume.check()?;
    if a.resume.force && !a.resume.resume && a.task.is_none() {
        return Err(Error::Input(
            "--force only applies to --resume and --task (continuing with another binary or \
             adapter)"
                .into(),
        ));
    }
    if let Some(k) = a.task {
        if a.config.any_given() {
            return Err(Error::Input(
                "--task K takes the configuration from the batch folder; drop --preset, \
                 --config, --set, --grid, --orbits and --window"
                    .into(),
            ));
        }
        return task(&dir, k, a);
    }
    if a.resume.resume {
        folder::resume_config(&dir, Kind::Scan, &a.config)?;
        let plan = read_plan(&dir)?;
        if finished(&dir) {
            if !a.quiet {
                eprintln!("lindblad scan: {} is already finished", dir.display());
            }
            return Ok(());
        }
        let gpu = Arc::new(Gpu::new(a.gpu)?);
        provenance::check(&dir, &gpu, a.resume.force)?;
        provenance::record_resume(&dir, &gpu)?;
        return run_local(&dir, &plan, &gpu, a);
    }
    if a.batch < 2 {
        return Err(Error::field(
            "--batch",
            a.batch,
            "at least 2 (a pair and its single run share an ensemble)",
        ));
    }
    if a.array_max == Some(0) {
        return Err(Error::field("--array-max", 0, "at least 1 task at once"));
    }
    let (pts, key) = points(a)?;
    folder::expect_new(&dir, Kind::Scan)?;
    if a.slurm && !a.dry_run {
        slurm::require_sbatch()?;
    }
    let gpu = Arc::new(Gpu::new(a.gpu)?);
    let plan = prepare(&dir, a, &pts, key, &gpu)?;
    if a.slurm {
        let dir = dir
            .canonicalize()
            .map_err(|e| Error::Run(format!("{}: {e}", dir.display())))?;
        let exe = std::env::current_exe()
            .map_err(|e| Error::Run(format!("where is this lindblad binary: {e}")))?;
        let job = slurm::Job {
            dir: &dir,
            tasks: plan.batches,
            array_max: a.array_max,
            sbatch_args: &a.sbatch_arg,
            task_command: task_command(&exe, &dir, "$SLURM_ARRAY_TASK_ID", &plan),
            collect_command: vec![
                exe.display().to_string(),
                "scan".into(),
                "--collect".into(),
                dir.display().to_string(),
            ],
        };
        return slurm::submit(&job, a.dry_run);
    }
    run_local(&dir, &plan, &gpu, a)
}

fn run_local(dir: &Path, plan: &Plan, gpu: &Arc<Gpu>, a: &ScanArgs) -> Result<()> {
    let mut stop = StopAfter(a.resume.stop_after_outputs);
    for k in 0..plan.batches {
        let stopped = stop.exhausted() && read_result(dir, k)?.is_none()
            || matches!(
                run_batch(dir, plan, k, gpu, &mut stop, a.resume.force, a.quiet)?,
                TaskOutcome::Stopped
            );
        if stopped {
            if !a.quiet {
                eprintln!(
                    "lindblad scan: stopped as asked; continue with `lindblad scan --resume --out {}`",
                    dir.display()
                );
            }
            return Ok(());
        }
    }
    collect(dir, a.quiet)
}

/// `--task K`: one batch, as an array task runs it.
fn task(dir: &Path, k: usize, a: &ScanArgs) -> Result<()> {
    folder::expect(dir, Kind::Scan, "--task")?;
    let plan = read_plan(dir)?;
    if k >= plan.batches {
        return Err(Error::field(
            "--task",
            k,
            &format!("a batch of {}: 0 to {}", dir.display(), plan.batches - 1),
        ));
    }
    let gpu = Arc::new(Gpu::new(a.gpu)?);
    provenance::check_only(dir, &gpu, a.resume.force, provenance::Same::Binary)?;
    let mut stop = StopAfter(a.resume.stop_after_outputs);
    match run_batch(dir, &plan, k, &gpu, &mut stop, a.resume.force, a.quiet)? {
        TaskOutcome::AlreadyDone if !a.quiet => {
            eprintln!("lindblad scan: batch {k} is already done")
        }
        TaskOutcome::Stopped if !a.quiet => {
            eprintln!("lindblad scan: batch {k} stopped as asked; run the same command to continue")
        }
        _ => {}
    }
    Ok(())
}

/// Assemble scan.csv, summary.json and tau_int.png from the batches' results.
pub fn collect(dir: &Path, quiet: bool) -> Result<()> {
    folder::expect(dir, Kind::Scan, "--collect")?;
    let plan = read_plan(dir)?;
    let first = Config::from_file(&dir.join("config.toml"))?;
    let r0 = roles(&first)?;
    let got = read_results(dir, &plan, quiet)?;
    let rows = &got.rows;
    write_atomic(&dir.join("scan.csv"), scan_csv(&plan, rows).as_bytes())?;
    let pts = &plan.points;
    let tau: Vec<f64> = rows.iter().map(|x| x.2.interference_b()).collect();
    let key = plan.vary.clone();
    let (adapters, members, wall) = (&got.adapters, got.members, got.wall);
    let mut summary = json!({
        "status": "finished",
        "adapter": adapters.join(", "),
        "vary": key,
        "points": rows.iter().map(|(i, r, c)| json!({
            "label": pts[*i].label,
            "value": pts[*i].value,
            "resonant_angle_Q": r.q,
            "torque_B_pair": c.torque_b_pair,
            "torque_B_single": c.torque_b_single,
            "interference_B": c.interference_b(),
            "torque_A_pair": c.torque_a_pair,
            "power_B_pair": c.power_b_pair,
            "power_B_single": c.power_b_single,
            "power_interference_B": c.power_b_pair - c.power_b_single,
            "power_A_pair": c.power_a_pair,
        })).collect::<Vec<_>>(),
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
    });
    let mut panels = Vec::new();
    if plan.q_scan {
        let (fields, panel) = q_projection(&plan, rows, &first, &r0);
        if let Value::Object(m) = &mut summary {
            m.extend(fields);
        }
        panels.push(panel);
    } else {
        let xs: Vec<Option<f64>> = rows.iter().map(|x| pts[x.0].value.as_f64()).collect();
        if xs.iter().all(|x| x.is_some()) {
            panels.push(Panel {
                title: format!("interference torque on {}", r0.b),
                x_label: key.clone().unwrap_or_default(),
                y_label: "τ_int per unit mass".into(),
                series: vec![Series::points(
                    "τ_int",
                    xs.iter()
                        .flatten()
                        .cloned()
                        .zip(tau.iter().cloned())
                        .collect(),
                )],
                hlines: vec![(0.0, String::new())],
                ..Default::default()
            });
        }
    }
    let summary = rename_keys_deep(summary, &r0);
    if !panels.is_empty() {
        save_panels(&dir.join("tau_int.png"), &panels, 1, (900, 600))?;
    }
    // Last: a summary saying "finished" means every other output is complete.
    write_json_atomic(&dir.join("summary.json"), &summary)?;
    if !quiet {
        eprintln!(
            "lindblad scan: {} points in {wall:.1} s of batch time; outputs in {}",
            rows.len(),
            dir.display()
        );
    }
    Ok(())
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
fn read_results(dir: &Path, plan: &Plan, quiet: bool) -> Result<Collected> {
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
    if adapters.len() > 1 && !quiet {
        eprintln!(
            "lindblad scan: note: the batches ran on different adapters ({}); points from \
             different adapters differ at round-off",
            adapters.join(", ")
        );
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

/// scan.csv: a line per point.
fn scan_csv(plan: &Plan, rows: &[(usize, Roles, Comparison)]) -> String {
    let pts = &plan.points;
    let q_of = |i: usize| f64::from_bits(pts[i].q_bits);
    let mut s = String::from(
        "label,value,Q,torque_B_pair,torque_B_single,interference_B,torque_A_pair,power_B_pair,power_B_single,power_interference_B,power_A_pair\n",
    );
    for (i, _, c) in rows {
        let p = &pts[*i];
        s.push_str(&format!(
            "{},{},{},{:e},{:e},{:e},{:e},{:e},{:e},{:e},{:e}\n",
            p.label,
            p.value,
            q_of(*i),
            c.torque_b_pair,
            c.torque_b_single,
            c.interference_b(),
            c.torque_a_pair,
            c.power_b_pair,
            c.power_b_single,
            c.power_b_pair - c.power_b_single,
            c.power_a_pair
        ));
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
    let (sys, _, _) = crate::theory::cli::system_from_config(cfg, Some(m)).ok()?;
    let z = crate::theory::softened::softened_torque(&sys, 1201).t_b;
    let z = z.scale(1.0 / sys.b.mu);
    let amp = (z.re * z.re + z.im * z.im).sqrt();
    amp.is_finite().then(|| (amp, wrap_angle(z.im.atan2(z.re))))
}
