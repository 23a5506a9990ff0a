//! One batch of a scan: its ensemble run from its member files, resumed from its
//! checkpoint, and its result.json (every number as IEEE bits).

use super::super::comparison::{compare, Comparison};
use super::super::resume::{
    has_checkpoint, progress_printer, run_checkpointed, Outcome, StopAfter,
};
use super::super::*;
use super::plan::{batch_dir, read_members, Plan, PLAN_VERSION};
use crate::output::lock::lock_folder;
use crate::pair::roles;
use crate::run::checkpoint::{read_checked_json, write_checked_json};
use crate::run::folder::record_failure;
use crate::run::provenance;
use serde::{Deserialize, Serialize};
use std::path::Path;

pub const RESULT: &str = "result.json";

/// A finished batch: per point (in batch order) the comparison's six numbers as bits.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct BatchResult {
    pub version: u32,
    pub batch: usize,
    pub points: Vec<usize>,
    pub comparisons: Vec<[u64; 6]>,
    pub adapter: String,
    pub steps: u64,
    pub wall_seconds: f64,
}

fn to_bits(c: &Comparison) -> [u64; 6] {
    c.measured().map(f64::to_bits)
}

pub fn from_bits(b: &[u64; 6]) -> Comparison {
    Comparison::from_measured(b.map(f64::from_bits))
}

pub fn read_result(dir: &Path, k: usize) -> Result<Option<BatchResult>> {
    read_checked_json(&batch_dir(dir, k).join(RESULT))
}

/// What running one batch came to.
pub enum TaskOutcome {
    Done,
    AlreadyDone,
    Stopped,
}

/// Run batch `k`: nothing if it has a result, from its checkpoint if it has one.
pub fn run_batch(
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
