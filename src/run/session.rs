//! One `lindblad run` in its folder: what it has written so far (torques.csv, the
//! window sums, the snapshot times, the frame colour range, the outputs done) and the
//! steps of the run that write: opening a new or resumed folder, one output
//! (snapshot, frames, checkpoint) and the summary.

use super::checkpoint::{self, RunState};
use super::folder::mkdir;
use super::outputs::{self, WindowSums};
use super::provenance;
use super::summary::{summary, Progress};
use crate::config::Config;
use crate::error::{Error, Result};
use crate::gpu::Gpu;
use crate::hydro::{Ensemble, IntervalReport};
use crate::output::append::AppendLog;
use crate::output::atomic::{create_dir_atomic, write_atomic, write_json_atomic};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// The folder of a run and what the run has written to it.
pub struct Session {
    pub dir: PathBuf,
    pub window: WindowSums,
    log: AppendLog,
    frame_range: Option<f64>,
    times: Vec<f64>,
    /// Outputs written, this invocation's and earlier ones'.
    pub done: u64,
    /// Wall seconds of the invocations before this one.
    pub wall0: f64,
    /// Held while the run writes (`output::lock`).
    _lock: std::fs::File,
}

impl Session {
    /// Create the folder of a new run (whole or not at all: a kill before it is
    /// complete leaves no folder, so the same command can be run again), or open a
    /// resumed one and restore `ens` from its checkpoint `resumed`; then lock it.
    pub fn open(
        dir: &Path,
        cfg: &Config,
        gpu: &Gpu,
        ens: &mut Ensemble,
        resumed: Option<&RunState>,
    ) -> Result<Session> {
        if resumed.is_none() {
            create_dir_atomic(dir, |d| {
                for s in ["snapshots", "frames", "checkpoint"] {
                    mkdir(&d.join(s))?;
                }
                write_atomic(&d.join("config.toml"), cfg.to_toml_string().as_bytes())?;
                provenance::write_new(d, gpu)
            })?;
        }
        for s in ["", "snapshots", "frames", "checkpoint"] {
            mkdir(&dir.join(s))?;
        }
        let lock = crate::output::lock::lock_folder(dir)?;
        let names = outputs::body_names(ens);
        let header = outputs::torques_header(&names);
        let torques = dir.join("torques.csv");
        let session = match resumed {
            Some(st) => {
                checkpoint::restore(&dir.join("checkpoint"), ens, st)?;
                let s = Session {
                    dir: dir.to_path_buf(),
                    window: WindowSums::from_bits(&st.window),
                    log: outputs::open_torque_log(&torques, &header, Some(st.torques_len))?,
                    frame_range: st.frame_range_bits.map(f64::from_bits),
                    times: outputs::floats(&st.snapshot_times_bits),
                    done: st.outputs,
                    wall0: st.wall_seconds,
                    _lock: lock,
                };
                provenance::record_resume(dir, gpu)?;
                s
            }
            None => Session {
                dir: dir.to_path_buf(),
                window: WindowSums::new(cfg.window_orbits(), names.len(), ens.radii.nr),
                log: outputs::open_torque_log(&torques, &header, None)?,
                frame_range: cfg.output.frame_range,
                times: Vec::new(),
                done: 0,
                wall0: 0.0,
                _lock: lock,
            },
        };
        Ok(session)
    }

    /// One sample interval's line of torques.csv and its share of the window sums.
    pub fn record(&mut self, r: &IntervalReport) -> Result<()> {
        self.log.append(outputs::torques_line(r).as_bytes())?;
        self.window.add(r);
        Ok(())
    }

    /// `summary.json` and `torque_profile.csv` with what is known so far.
    pub fn write_summary(&self, ens: &Ensemble, p: &Progress) -> Result<()> {
        write_json_atomic(
            &self.dir.join("summary.json"),
            &summary(ens, &self.window, p),
        )?;
        outputs::write_torque_profile(&self.dir.join("torque_profile.csv"), ens, &self.window)
    }

    /// The summary of a run stopped by `error` after `wall_seconds`; torques.csv keeps
    /// every line written before it.
    pub fn write_failure(
        &mut self,
        ens: &Ensemble,
        error: &Error,
        wall_seconds: f64,
    ) -> Result<()> {
        let _ = self.log.flush();
        self.write_summary(
            ens,
            &Progress {
                status: "failed",
                error: Some(error.to_string()),
                wall_seconds,
                outputs: self.done,
            },
        )
    }

    /// One output: the snapshot, the frames, then the checkpoint of everything so far
    /// (`wall_seconds` of the whole run).
    pub fn write_output(&mut self, ens: &Ensemble, cfg: &Config, wall_seconds: f64) -> Result<()> {
        let index = self.done as usize;
        let snaps = self.dir.join("snapshots");
        let sigma = outputs::write_snapshot(&snaps, index, ens, cfg.output.snapshots)?;
        self.times.push(ens.t);
        if cfg.output.snapshots {
            outputs::write_times(&snaps, &self.times)?;
        }
        if cfg.output.frames {
            outputs::write_frame(
                &self.dir.join("frames"),
                index,
                ens,
                &sigma,
                &mut self.frame_range,
                cfg.output.frame_size,
            )?;
        }
        self.done += 1;
        let torques_len = self.log.flush()?;
        checkpoint::save(
            &self.dir.join("checkpoint"),
            ens,
            RunState {
                version: checkpoint::VERSION,
                state: Default::default(),
                t: ens.t,
                clock: checkpoint::Clock::of(ens),
                window: self.window.to_bits(),
                frame_range_bits: self.frame_range.map(f64::to_bits),
                torques_len,
                outputs: self.done,
                snapshot_times_bits: outputs::bits(&self.times),
                wall_seconds,
            },
        )
    }
}

/// How a call of `Session::run` ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RunEnd {
    /// The run reached its last interval in this call.
    Finished,
    /// It was finished before this call: nothing was run.
    AlreadyFinished,
    /// It stopped after the outputs asked for; `--resume` continues it.
    Stopped,
}

impl Session {
    /// The run's time loop from where `ens` stands: each output segment's sample
    /// intervals, recorded as they come back, then the segment's output and the
    /// summary, until the run is finished or this call has written `stop_after`
    /// outputs. `on_interval` sees each interval's report, `on_output` the session
    /// after each output with the wall seconds so far. A failure is written to the
    /// summary, with where and when, and returned; what was written stays.
    pub fn run(
        &mut self,
        ens: &mut Ensemble,
        cfg: &Config,
        stop_after: Option<u64>,
        on_interval: &mut dyn FnMut(&IntervalReport),
        on_output: &mut dyn FnMut(&Session, &Ensemble, f64),
    ) -> Result<RunEnd> {
        let (total, per) = cfg.sample_intervals();
        let start = Instant::now();
        let wall0 = self.wall0;
        let wall = move || wall0 + start.elapsed().as_secs_f64();
        let progress = |status, done, wall_seconds| Progress {
            status,
            error: None,
            wall_seconds,
            outputs: done,
        };
        if ens.interval >= total {
            self.write_summary(ens, &progress("finished", self.done, wall0))?;
            return Ok(RunEnd::AlreadyFinished);
        }
        self.write_summary(ens, &progress("running", self.done, wall0))?;
        let mut outputs = 0u64;
        while ens.interval < total {
            // One output segment: its sample intervals, then the output.
            let end = ((ens.interval / per + 1) * per).min(total);
            let result = ens.advance(end - ens.interval, &mut |r| {
                self.record(r)?;
                on_interval(r);
                Ok(())
            });
            if let Err(e) = result {
                self.write_failure(ens, &e, wall())?;
                return Err(e);
            }
            let secs = wall();
            self.write_output(ens, cfg, secs)?;
            outputs += 1;
            let finished = ens.interval >= total;
            let stop = !finished && stop_after == Some(outputs);
            let status = match (finished, stop) {
                (true, _) => "finished",
                (_, true) => "stopped",
                _ => "running",
            };
            self.write_summary(ens, &progress(status, self.done, secs))?;
            on_output(self, ens, secs);
            if stop {
                return Ok(RunEnd::Stopped);
            }
        }
        Ok(RunEnd::Finished)
    }
}
