//! `lindblad run`: its flags, the input checks, and the time loop over the run's
//! folder (`session`).

use super::checkpoint::{self, RunState};
use super::folder::{self, Kind, ResumeArgs};
use super::provenance;
use super::session::{RunEnd, Session};
use crate::config::{Config, ConfigArgs, ORBIT};
use crate::error::Result;
use crate::gpu::{Gpu, GpuArgs};
use crate::hydro::Ensemble;
use indicatif::{ProgressBar, ProgressStyle};
use std::io::IsTerminal;
use std::path::PathBuf;
use std::sync::Arc;

#[derive(Debug, Clone, clap::Args)]
pub struct RunArgs {
    #[command(flatten)]
    pub config: ConfigArgs,
    #[command(flatten)]
    pub gpu: GpuArgs,
    /// Output folder (created; must be new or empty unless --resume).
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    #[command(flatten)]
    pub resume: ResumeArgs,
    /// No progress bar or log lines.
    #[arg(long)]
    pub quiet: bool,
}

/// `lindblad run`: the input checked, the folder opened, then the session's time loop
/// with a progress bar or a line per output.
pub fn run_run(a: &RunArgs) -> Result<()> {
    // Input first: config, folder, GPU, ensemble — nothing written yet.
    let (cfg, resumed, gpu, mut ens) = prepare(a)?;
    let mut run = Session::open(&a.out, &cfg, &gpu, &mut ens, resumed.as_ref())?;
    let (total, per) = cfg.sample_intervals();
    let n_out = total.div_ceil(per);
    let bar = progress_bar(a.quiet, total, ens.interval);
    let ended = run.run(
        &mut ens,
        &cfg,
        a.resume.stop_after_outputs,
        &mut |r| {
            if let Some(b) = &bar {
                b.set_position(r.index + 1);
                b.set_message(format!("orbit {:.2}", r.t_end / ORBIT));
            }
        },
        &mut |run, ens, secs| {
            if bar.is_none() && !a.quiet {
                eprintln!(
                    "lindblad run: output {}/{n_out}  orbit {:.3}  steps {}  wall {secs:.1} s",
                    run.done,
                    ens.t / ORBIT,
                    ens.steps
                );
            }
        },
    );
    match (&bar, &ended) {
        (Some(b), Err(_)) => b.abandon(),
        (Some(b), Ok(_)) => b.finish(),
        (None, _) => {}
    }
    if a.quiet {
        return ended.map(|_| ());
    }
    match ended? {
        RunEnd::Stopped => eprintln!(
            "lindblad run: stopped after {} outputs as asked; continue with `lindblad run \
             --resume --out {}`",
            a.resume.stop_after_outputs.unwrap_or(0),
            a.out.display()
        ),
        RunEnd::AlreadyFinished => {
            eprintln!("lindblad run: {} is already finished", a.out.display())
        }
        RunEnd::Finished => {}
    }
    Ok(())
}

/// The input of a run, checked before anything is written: the configuration (from
/// the flags, or from the folder and its checkpoint with `--resume`), the GPU and the
/// ensemble.
fn prepare(a: &RunArgs) -> Result<(Config, Option<RunState>, Arc<Gpu>, Ensemble)> {
    let dir = &a.out;
    a.resume.check(false)?;
    let cfg = folder::input_config(dir, Kind::Run, &a.config, a.resume.resume, a.quiet)?;
    let resumed = match a.resume.resume {
        true => checkpoint::load(&dir.join("checkpoint"))?,
        false => None,
    };
    let gpu = Arc::new(Gpu::new(a.gpu)?);
    if a.resume.resume {
        provenance::check(dir, &gpu, a.resume.force)?;
    }
    let ens = Ensemble::new(gpu.clone(), vec![cfg.clone()])?;
    Ok((cfg, resumed, gpu, ens))
}

/// The progress bar on a terminal (none with `--quiet` or when stderr is a file).
fn progress_bar(quiet: bool, total: u64, at: u64) -> Option<ProgressBar> {
    if quiet || !std::io::stderr().is_terminal() {
        return None;
    }
    let b = ProgressBar::new(total);
    b.set_style(
        ProgressStyle::with_template(
            "{bar:40} {pos}/{len} intervals  {msg}  [{elapsed_precise} < {eta_precise}]",
        )
        .expect("a valid template"),
    );
    b.set_position(at);
    Some(b)
}
