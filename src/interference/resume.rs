//! An ensemble run that survives being killed at any moment.
//!
//! The run is cut into the same output segments as `lindblad run` (`run.output_every`
//! orbits). Every sample interval appends one fixed-size record of f64 (t_start,
//! t_end, then (torque, power, torque mean, power mean) per member and body) to
//! `checkpoint/samples.f64`; at the end of a segment the log is flushed and a
//! checkpoint written: GPU state (atomic), then `ensemble.json` (atomic) with the
//! clock, every member's window sums as bits, and the log's length and CRC-32. A
//! resume truncates the log to that length (what a killed process appended after
//! its last checkpoint goes) and continues; a log or state file that does not match
//! its recorded CRC is reported as corrupt. The result is the `EnsembleRun` an
//! uninterrupted `run_ensemble` returns, bit for bit.

use super::{EnsembleRun, Sample};
use crate::config::Config;
use crate::error::{Error, Result};
use crate::gpu::Gpu;
use crate::hydro::Ensemble;
use crate::output::append::AppendLog;
use crate::run::checkpoint::{self, Clock, StateFile};
use crate::run::outputs::{WindowBits, WindowSums};
use serde::{Deserialize, Serialize};
use std::path::Path;
use std::sync::Arc;
use std::time::Instant;

/// The progress line of a long command, one per sample interval (none with `quiet`).
pub(crate) fn progress_printer(tag: &'static str, quiet: bool) -> impl FnMut(u64, u64) {
    let start = Instant::now();
    move |done, total| {
        if !quiet {
            eprintln!(
                "lindblad {tag}: interval {done}/{total}  wall {:.1} s",
                start.elapsed().as_secs_f64()
            );
        }
    }
}

pub const VERSION: u32 = 1;
const STATE_JSON: &str = "ensemble.json";
const SAMPLES: &str = "samples.f64";

/// The sample log's extent at a checkpoint.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
struct LogMark {
    bytes: u64,
    crc32: u32,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
struct EnsembleState {
    version: u32,
    members: usize,
    state: StateFile,
    /// Code time, for reading; `clock.t_bits` is restored.
    t: f64,
    clock: Clock,
    windows: Vec<WindowBits>,
    samples: LogMark,
    outputs: u64,
    wall_seconds: f64,
}

/// How many checkpoints this invocation may still write (`--stop-after-outputs`).
#[derive(Debug, Clone, Copy)]
pub struct StopAfter(pub Option<u64>);

impl StopAfter {
    /// Count one checkpoint; true when that was the last one allowed.
    fn spend(&mut self) -> bool {
        match &mut self.0 {
            Some(n) => {
                *n = n.saturating_sub(1);
                *n == 0
            }
            None => false,
        }
    }

    pub fn exhausted(&self) -> bool {
        self.0 == Some(0)
    }
}

pub enum Outcome {
    /// The run reached its end; wall seconds over all invocations.
    Finished(Box<EnsembleRun>, f64),
    /// Stopped after the checkpoints `StopAfter` allowed.
    Stopped,
}

/// f64 per sample record.
fn record_len(ens: &Ensemble) -> usize {
    2 + 4 * ens.members.iter().map(|m| m.orbits.len()).sum::<usize>()
}

fn encode(s: &Sample, out: &mut Vec<u8>) {
    out.extend_from_slice(&s.t_start.to_le_bytes());
    out.extend_from_slice(&s.t_end.to_le_bytes());
    for m in &s.bodies {
        for b in m {
            for v in b {
                out.extend_from_slice(&v.to_le_bytes());
            }
        }
    }
}

fn decode(ens: &Ensemble, bytes: &[u8]) -> Vec<Sample> {
    let n = record_len(ens) * 8;
    let f = |c: &[u8]| f64::from_le_bytes(c.try_into().expect("8 bytes"));
    bytes
        .chunks_exact(n)
        .map(|rec| {
            let v: Vec<f64> = rec.chunks_exact(8).map(f).collect();
            let mut at = 2;
            let bodies = ens
                .members
                .iter()
                .map(|m| {
                    m.orbits
                        .iter()
                        .map(|_| {
                            let x = [v[at], v[at + 1], v[at + 2], v[at + 3]];
                            at += 4;
                            x
                        })
                        .collect()
                })
                .collect();
            Sample {
                t_start: v[0],
                t_end: v[1],
                bodies,
            }
        })
        .collect()
}

/// The append-only sample log and its running CRC.
struct Log {
    file: AppendLog,
    crc: crc32fast::Hasher,
}

impl Log {
    fn create(path: &Path) -> Result<Log> {
        Ok(Log {
            file: AppendLog::create(path, &[])?,
            crc: crc32fast::Hasher::new(),
        })
    }

    /// Open at `mark`: check the recorded prefix, drop what follows it, return it.
    fn reopen(path: &Path, mark: &LogMark) -> Result<(Log, Vec<u8>)> {
        let corrupt = |why: String| {
            Error::Input(format!(
                "checkpoint {} is corrupt ({why}); it was not resumed from. Restore the \
                 file, or start again in a new folder",
                path.display()
            ))
        };
        let mut bytes = std::fs::read(path)
            .map_err(|e| corrupt(format!("{e}; the checkpoint records {} bytes", mark.bytes)))?;
        if (bytes.len() as u64) < mark.bytes {
            return Err(corrupt(format!(
                "{} bytes, but the checkpoint recorded {}: truncated",
                bytes.len(),
                mark.bytes
            )));
        }
        bytes.truncate(mark.bytes as usize);
        let mut crc = crc32fast::Hasher::new();
        crc.update(&bytes);
        let got = crc.clone().finalize();
        if got != mark.crc32 {
            return Err(corrupt(format!(
                "CRC-32 {got:08x} of its first {} bytes, but the checkpoint recorded {:08x}: bits changed",
                mark.bytes, mark.crc32
            )));
        }
        let file = AppendLog::cut_to(path, mark.bytes)?;
        Ok((Log { file, crc }, bytes))
    }

    fn append(&mut self, rec: &[u8]) -> Result<()> {
        self.file.append(rec)?;
        self.crc.update(rec);
        Ok(())
    }

    fn mark(&mut self) -> Result<LogMark> {
        Ok(LogMark {
            bytes: self.file.flush()?,
            crc32: self.crc.clone().finalize(),
        })
    }
}

/// Whether `ckpt` holds a checkpoint of an ensemble run.
pub fn has_checkpoint(ckpt: &Path) -> bool {
    ckpt.join(STATE_JSON).is_file()
}

fn load(ckpt: &Path) -> Result<Option<EnsembleState>> {
    let p = ckpt.join(STATE_JSON);
    let st: Option<EnsembleState> = checkpoint::read_checked_json(&p)?;
    if let Some(s) = &st {
        if s.version != VERSION {
            return Err(Error::Input(format!(
                "{}: checkpoint version {} (this lindblad reads {VERSION})",
                p.display(),
                s.version
            )));
        }
    }
    Ok(st)
}

/// Run `configs` as one ensemble, checkpointing in `ckpt` at every output segment;
/// continues from the checkpoint there if there is one.
pub fn run_checkpointed(
    gpu: Arc<Gpu>,
    configs: Vec<Config>,
    ckpt: &Path,
    stop: &mut StopAfter,
    progress: &mut dyn FnMut(u64, u64),
) -> Result<Outcome> {
    let cfg0 = super::shared_clock(&configs)?;
    let mut ens = Ensemble::new(gpu, configs)?;
    crate::run::folder::mkdir(ckpt)?;
    let (mut windows, mut samples, mut log, mut outputs, wall0) =
        open_or_start(ckpt, &mut ens, &cfg0)?;
    let start = Instant::now();
    let (total, per) = cfg0.sample_intervals();
    let mut rec = Vec::with_capacity(8 * record_len(&ens));
    while ens.interval < total {
        let end = ((ens.interval / per + 1) * per).min(total);
        let count = end - ens.interval;
        ens.advance(count, &mut |r| {
            for (b, w) in windows.iter_mut().enumerate() {
                w.add_member(r, b);
            }
            let s = Sample::of(r);
            rec.clear();
            encode(&s, &mut rec);
            log.append(&rec)?;
            samples.push(s);
            Ok(())
        })?;
        outputs += 1;
        let st = EnsembleState {
            version: VERSION,
            members: ens.members.len(),
            state: checkpoint::write_state(ckpt, &ens)?,
            t: ens.t,
            clock: Clock::of(&ens),
            windows: windows.iter().map(WindowSums::to_bits).collect(),
            samples: log.mark()?,
            outputs,
            wall_seconds: wall0 + start.elapsed().as_secs_f64(),
        };
        checkpoint::write_checked_json(&ckpt.join(STATE_JSON), &st)?;
        checkpoint::drop_older_states(ckpt, &st.state.name)?;
        progress(ens.interval, total);
        if stop.spend() && ens.interval < total {
            return Ok(Outcome::Stopped);
        }
    }
    let wall = wall0 + start.elapsed().as_secs_f64();
    Ok(Outcome::Finished(
        Box::new(EnsembleRun {
            ens,
            windows,
            samples,
        }),
        wall,
    ))
}

/// What a checkpointed run has done so far: its window sums, samples, sample log,
/// outputs and wall seconds.
type Done = (Vec<WindowSums>, Vec<Sample>, Log, u64, f64);

/// Resume from the checkpoint in `ckpt` (restoring `ens` and reopening the sample log
/// at its mark), or start one there.
fn open_or_start(ckpt: &Path, ens: &mut Ensemble, cfg0: &Config) -> Result<Done> {
    let log_path = ckpt.join(SAMPLES);
    let nr = ens.radii.nr;
    Ok(match load(ckpt)? {
        Some(st) => {
            if st.members != ens.members.len() || st.windows.len() != st.members {
                return Err(Error::Input(format!(
                    "{}: a checkpoint of {} members, but the configuration has {}",
                    ckpt.join(STATE_JSON).display(),
                    st.members,
                    ens.members.len()
                )));
            }
            checkpoint::restore_state(ckpt, &st.state, &st.clock, ens)?;
            let (log, bytes) = Log::reopen(&log_path, &st.samples)?;
            let samples = decode(ens, &bytes);
            if samples.len() as u64 != ens.interval {
                return Err(Error::Input(format!(
                    "{}: {} samples, but the checkpoint is at interval {}",
                    log_path.display(),
                    samples.len(),
                    ens.interval
                )));
            }
            let windows: Vec<WindowSums> = st.windows.iter().map(WindowSums::from_bits).collect();
            (windows, samples, log, st.outputs, st.wall_seconds)
        }
        None => {
            let windows = ens
                .members
                .iter()
                .map(|m| WindowSums::new(cfg0.window_orbits(), m.orbits.len(), nr))
                .collect();
            (windows, Vec::new(), Log::create(&log_path)?, 0, 0.0)
        }
    })
}
