//! `lindblad run`: flags, the output folder, the time loop.

use super::checkpoint::{self, RunState};
use super::folder::{self, Kind};
use super::outputs::{self, TorqueLog, WindowSums};
use super::provenance;
use super::summary::{summary, Progress};
use crate::config::{ConfigArgs, ORBIT};
use crate::error::{Error, Result};
use crate::gpu::{Gpu, GpuArgs};
use crate::hydro::Ensemble;
use crate::output::atomic::{create_dir_atomic, write_atomic, write_json_atomic};
use indicatif::{ProgressBar, ProgressStyle};
use std::io::IsTerminal;
use std::path::PathBuf;
use std::sync::Arc;
use std::time::Instant;

/// Smallest face-on frame `write_frames` draws.
const MIN_FRAME_SIZE: u32 = 200;

#[derive(Debug, Clone, clap::Args)]
pub struct RunArgs {
    #[command(flatten)]
    pub config: ConfigArgs,
    #[command(flatten)]
    pub gpu: GpuArgs,
    /// Output folder (created; must be new or empty unless --resume).
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// Continue the run in --out from its last checkpoint (config from DIR/config.toml).
    #[arg(long)]
    pub resume: bool,
    /// With --resume: continue even if the binary or the adapter differs from the one
    /// that started the run (the result is then not bit-identical).
    #[arg(long, requires = "resume")]
    pub force: bool,
    /// No progress bar or log lines.
    #[arg(long)]
    pub quiet: bool,
    /// Stop cleanly after N outputs (this invocation), as if killed after the
    /// N-th checkpoint; `--resume` continues. For tests of resuming.
    #[arg(long, value_name = "N")]
    pub stop_after_outputs: Option<u64>,
}

pub fn run_run(a: &RunArgs) -> Result<()> {
    let dir = a.out.clone();
    // 1. Input: config, folder, GPU, ensemble — nothing written yet.
    let (cfg, resume_state) = if a.resume {
        let cfg = folder::resume_config(&dir, Kind::Run, &a.config)?;
        let st = checkpoint::load(&dir.join("checkpoint"))?;
        (cfg, st)
    } else {
        let cfg = a.config.resolve_telling(a.quiet)?;
        folder::expect_new(&dir, Kind::Run)?;
        (cfg, None)
    };
    if cfg.output.frames && cfg.output.frame_size < MIN_FRAME_SIZE {
        return Err(Error::field(
            "output.frame_size",
            cfg.output.frame_size,
            &format!("at least {MIN_FRAME_SIZE} pixels when output.frames = true"),
        ));
    }
    let gpu = Arc::new(Gpu::new(a.gpu)?);
    if a.resume {
        provenance::check(&dir, &gpu, a.force)?;
    }
    let mut ens = Ensemble::new(gpu.clone(), vec![cfg.clone()])?;

    // 2. The folder. A new one appears whole (a kill before it is complete leaves no
    // folder, so the same command can be run again).
    let snaps = dir.join("snapshots");
    let frames = dir.join("frames");
    let ckpt = dir.join("checkpoint");
    if !a.resume {
        create_dir_atomic(&dir, |d| {
            for s in ["snapshots", "frames", "checkpoint"] {
                std::fs::create_dir_all(d.join(s))
                    .map_err(|e| Error::Run(format!("create {}: {e}", d.join(s).display())))?;
            }
            write_atomic(&d.join("config.toml"), cfg.to_toml_string().as_bytes())?;
            provenance::write_new(d, &gpu)
        })?;
    }
    for d in [&dir, &snaps, &frames, &ckpt] {
        std::fs::create_dir_all(d)
            .map_err(|e| Error::Run(format!("create {}: {e}", d.display())))?;
    }
    let _lock = crate::output::lock::lock_folder(&dir)?;
    let names = outputs::body_names(&ens);
    let header = outputs::torques_header(&names);
    let nr = ens.radii.nr;
    let (mut window, mut frame_range, mut times, mut done, wall0, mut log) = match &resume_state {
        Some(st) => {
            checkpoint::restore(&ckpt, &mut ens, st)?;
            (
                WindowSums::from_bits(&st.window),
                st.frame_range_bits.map(f64::from_bits),
                outputs::floats(&st.snapshot_times_bits),
                st.outputs,
                st.wall_seconds,
                TorqueLog::open(&dir.join("torques.csv"), &header, Some(st.torques_len))?,
            )
        }
        None => (
            WindowSums::new(cfg.window_orbits(), names.len(), nr),
            cfg.output.frame_range,
            Vec::new(),
            0,
            0.0,
            TorqueLog::open(&dir.join("torques.csv"), &header, None)?,
        ),
    };
    if a.resume {
        provenance::record_resume(&dir, &gpu)?;
    }

    // 3. The time loop.
    let (total, per) = cfg.sample_intervals();
    let n_out = total.div_ceil(per);
    let quiet = a.quiet;
    let bar = if !quiet && std::io::stderr().is_terminal() {
        let b = ProgressBar::new(total);
        b.set_style(
            ProgressStyle::with_template(
                "{bar:40} {pos}/{len} intervals  {msg}  [{elapsed_precise} < {eta_precise}]",
            )
            .expect("a valid template"),
        );
        b.set_position(ens.interval);
        Some(b)
    } else {
        None
    };
    let start = Instant::now();
    let wall = |s: &Instant| wall0 + s.elapsed().as_secs_f64();
    let write_summary = |ens: &Ensemble, w: &WindowSums, p: &Progress| -> Result<()> {
        write_json_atomic(&dir.join("summary.json"), &summary(ens, w, p))?;
        outputs::write_torque_profile(&dir.join("torque_profile.csv"), ens, w)
    };
    write_summary(
        &ens,
        &window,
        &Progress {
            status: if ens.interval >= total {
                "finished"
            } else {
                "running"
            },
            error: None,
            wall_seconds: wall0,
            outputs: done,
        },
    )?;
    let mut outputs_this_call = 0u64;
    while ens.interval < total {
        let end = ((ens.interval / per + 1) * per).min(total);
        let count = end - ens.interval;
        let result = ens.advance(count, &mut |r| {
            log.append(&outputs::torques_line(r))?;
            window.add(r);
            if let Some(b) = &bar {
                b.set_position(r.index + 1);
                b.set_message(format!("orbit {:.2}", r.t_end / ORBIT));
            }
            Ok(())
        });
        if let Err(e) = result {
            let _ = log.flush();
            if let Some(b) = &bar {
                b.abandon();
            }
            write_summary(
                &ens,
                &window,
                &Progress {
                    status: "failed",
                    error: Some(e.to_string()),
                    wall_seconds: wall(&start),
                    outputs: done,
                },
            )?;
            return Err(e);
        }
        // Output: snapshot, frames, checkpoint, then summary and profile.
        let index = done as usize;
        let sigma = outputs::write_snapshot(&snaps, index, &ens, cfg.output.snapshots)?;
        times.push(ens.t);
        if cfg.output.snapshots {
            outputs::write_times(&snaps, &times)?;
        }
        if cfg.output.frames {
            outputs::write_frame(
                &frames,
                index,
                &ens,
                &sigma,
                &mut frame_range,
                cfg.output.frame_size,
            )?;
        }
        done += 1;
        outputs_this_call += 1;
        let torques_len = log.flush()?;
        let secs = wall(&start);
        checkpoint::save(
            &ckpt,
            &ens,
            RunState {
                version: checkpoint::VERSION,
                state: Default::default(),
                t: ens.t,
                clock: checkpoint::Clock::of(&ens),
                window: window.to_bits(),
                frame_range_bits: frame_range.map(f64::to_bits),
                torques_len,
                outputs: done,
                snapshot_times_bits: outputs::bits(&times),
                wall_seconds: secs,
            },
        )?;
        let finished = ens.interval >= total;
        let stop = !finished && a.stop_after_outputs == Some(outputs_this_call);
        let status = if finished {
            "finished"
        } else if stop {
            "stopped"
        } else {
            "running"
        };
        write_summary(
            &ens,
            &window,
            &Progress {
                status,
                error: None,
                wall_seconds: secs,
                outputs: done,
            },
        )?;
        if bar.is_none() && !quiet {
            eprintln!(
                "lindblad run: output {done}/{n_out}  orbit {:.3}  steps {}  wall {secs:.1} s",
                ens.t / ORBIT,
                ens.steps
            );
        }
        if stop {
            if !quiet {
                eprintln!(
                    "lindblad run: stopped after {outputs_this_call} outputs as asked; \
                     continue with `lindblad run --resume --out {}`",
                    dir.display()
                );
            }
            break;
        }
    }
    if let Some(b) = &bar {
        b.finish();
    }
    if ens.interval >= total && outputs_this_call == 0 && !quiet {
        eprintln!("lindblad run: {} is already finished", dir.display());
    }
    Ok(())
}
