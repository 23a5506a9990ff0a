//! `lindblad interference` and `lindblad scan`: their flags, and the driver of
//! `interference` (what it writes is `outputs.rs`, the scan's driver `scan/`, the
//! members and their comparison `comparison.rs`; docs/interference.md).

use super::comparison::*;
use super::*;
use crate::config::ConfigArgs;
use crate::gpu::GpuArgs;
use crate::output::atomic::{create_dir_atomic, write_atomic, write_json_atomic};
use crate::output::lock::lock_folder;
use crate::run::folder::{self, finished, mkdir, record_failure, Kind, ResumeArgs};
use crate::run::outputs::write_profile_columns;
use crate::run::provenance;
use outputs::{
    cumulative_plot, interference_frames, passive_plot, profile_columns, summary_json,
    write_torques_csv, Bodies,
};
use resume::{progress_printer, run_checkpointed, Outcome, StopAfter};
use serde_json::json;
use std::path::PathBuf;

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
    write_profile_columns(&dir.join("torque_profile.csv"), &run.ens.radii, &cols, true)?;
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
    a.resume.check(false)?;
    let cfg = folder::input_config(dir, Kind::Interference, &a.config, a.resume.resume, a.quiet)?;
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
