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

mod batch;
mod collect;
mod plan;

pub use collect::{collect, theory_curve, CollectReport};
pub use plan::{batch_dir, read_plan, task_command, Plan, PlanPoint, PLAN};

use super::cli::ScanArgs;
use super::resume::StopAfter;
use super::*;
use crate::run::folder::{self, finished, Kind};
use crate::run::provenance;
use crate::slurm;
use batch::{read_result, run_batch, TaskOutcome};
use clap::ValueEnum;
use plan::{points, prepare};
use std::path::Path;

/// The lines that say what `collect` did (none with `quiet`).
fn tell_collected(r: &CollectReport, dir: &Path, quiet: bool) {
    if quiet {
        return;
    }
    if r.adapters.len() > 1 {
        eprintln!(
            "lindblad scan: note: the batches ran on different adapters ({}); points from \
             different adapters differ at round-off",
            r.adapters.join(", ")
        );
    }
    eprintln!(
        "lindblad scan: {} points in {:.1} s of batch time; outputs in {}",
        r.points,
        r.wall,
        dir.display()
    );
}

/// The flags that pick this scan's adapter, for its tasks' command lines.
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
        return collect(d).map(|r| tell_collected(&r, d, a.quiet));
    }
    let dir = a
        .out
        .clone()
        .ok_or_else(|| Error::Input("scan: give --out DIR (or --collect DIR)".into()))?;
    a.resume.check(a.task.is_some())?;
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
        return resume(&dir, a);
    }
    start(&dir, a)
}

/// `--resume`: the batches without a result, from their checkpoints, then collect.
fn resume(dir: &Path, a: &ScanArgs) -> Result<()> {
    folder::resume_config(dir, Kind::Scan, &a.config)?;
    let plan = read_plan(dir)?;
    if finished(dir) {
        if !a.quiet {
            eprintln!("lindblad scan: {} is already finished", dir.display());
        }
        return Ok(());
    }
    let gpu = Arc::new(Gpu::new(a.gpu)?);
    provenance::check(dir, &gpu, a.resume.force)?;
    provenance::record_resume(dir, &gpu)?;
    run_local(dir, &plan, &gpu, a)
}

/// A new scan: its points, its folder and plan, then its batches here or as a Slurm
/// array.
fn start(dir: &Path, a: &ScanArgs) -> Result<()> {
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
    let (pts, key) = points(&a.config, a.vary.as_deref(), a.q_points, a.quiet)?;
    folder::expect_new(dir, Kind::Scan)?;
    if a.slurm && !a.dry_run {
        slurm::require_sbatch()?;
    }
    let gpu = Arc::new(Gpu::new(a.gpu)?);
    let plan = prepare(dir, &pts, key, a.batch, gpu_flags(&a.gpu), &gpu)?;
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
    run_local(dir, &plan, &gpu, a)
}

/// Every batch in turn in this process, then collect; stops where `--stop-after-outputs`
/// says.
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
    collect(dir).map(|r| tell_collected(&r, dir, a.quiet))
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
