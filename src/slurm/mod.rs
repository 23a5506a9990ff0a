//! Slurm job arrays: the scripts of a scan's array and collect jobs, and their
//! submission with `sbatch` (the collect job depends on the array with
//! `--dependency=afterok`, so it runs once every task succeeded).
//!
//! The scripts are written into the scan folder (`slurm/array.sh`,
//! `slurm/collect.sh`) so a user can read them and resubmit by hand; logs go to
//! `slurm/logs/`. Array task K runs batch K (`SLURM_ARRAY_TASK_ID`).

use crate::error::{Error, Result};
use crate::output::atomic::{write_atomic, write_json_atomic};
use serde_json::json;
use std::path::{Path, PathBuf};
use std::process::Command;

pub const INSTALL_HINT: &str = "install Slurm (Debian/Ubuntu: `apt-get install slurm-wlm munge`; \
for a single-node cluster on this machine: `eval \"$(.ci/slurm up)\"` from the lindblad checkout)";

/// What to submit.
pub struct Job<'a> {
    /// The scan folder (absolute).
    pub dir: &'a Path,
    /// Array tasks 0..tasks.
    pub tasks: usize,
    /// Most tasks at once (`%M`).
    pub array_max: Option<usize>,
    /// Extra `#SBATCH` options for both jobs.
    pub sbatch_args: &'a [String],
    /// One task's command; `$SLURM_ARRAY_TASK_ID` is expanded by the shell.
    pub task_command: Vec<String>,
    pub collect_command: Vec<String>,
}

/// A word for a POSIX shell: as is when it is plain, else single-quoted; a lone
/// `$NAME` is left to the shell to expand (in double quotes).
pub fn shell_word(w: &str) -> String {
    let var = w.len() > 1
        && w.starts_with('$')
        && w[1..]
            .chars()
            .all(|c| c.is_ascii_uppercase() || c.is_ascii_digit() || c == '_');
    if var {
        return format!("\"{w}\"");
    }
    let plain = !w.is_empty()
        && w.chars()
            .all(|c| c.is_ascii_alphanumeric() || "-_./=:,+%@".contains(c));
    if plain {
        w.to_string()
    } else {
        format!("'{}'", w.replace('\'', "'\\''"))
    }
}

pub fn shell_line(words: &[String]) -> String {
    words
        .iter()
        .map(|w| shell_word(w))
        .collect::<Vec<_>>()
        .join(" ")
}

fn find_on_path(name: &str) -> Option<PathBuf> {
    let path = std::env::var_os("PATH")?;
    std::env::split_paths(&path)
        .map(|d| d.join(name))
        .find(|p| p.is_file())
}

/// `--slurm` without `--dry-run` needs sbatch: checked before anything is written.
pub fn require_sbatch() -> Result<PathBuf> {
    find_on_path("sbatch").ok_or_else(|| {
        Error::Input(format!(
            "--slurm: no `sbatch` on PATH; {INSTALL_HINT}, or add --dry-run to write the job \
             scripts without submitting them"
        ))
    })
}

fn header(name: &str, dir: &Path, log: &str, extra: &[String]) -> String {
    let mut s = String::from("#!/bin/bash\n");
    s.push_str(&format!("#SBATCH --job-name={name}\n"));
    s.push_str(&format!("#SBATCH --chdir={}\n", dir.display()));
    s.push_str(&format!(
        "#SBATCH --output={}\n",
        dir.join("slurm").join("logs").join(log).display()
    ));
    s.push_str("#SBATCH --open-mode=append\n");
    for a in extra {
        s.push_str(&format!("#SBATCH {a}\n"));
    }
    s
}

/// The job-array script: task K runs batch K; a repeated task resumes or does nothing.
pub fn array_script(job: &Job) -> String {
    let mut s = header("lindblad-scan", job.dir, "batch_%a.out", job.sbatch_args);
    let range = match job.array_max {
        Some(m) => format!("0-{}%{m}", job.tasks.saturating_sub(1)),
        None => format!("0-{}", job.tasks.saturating_sub(1)),
    };
    // After the other #SBATCH lines: sbatch stops reading them at the first command.
    s.insert_str(
        s.find("#SBATCH --chdir").expect("header has --chdir"),
        &format!("#SBATCH --array={range}\n"),
    );
    s.push_str(
        "# One ensemble batch of the scan; idempotent (resumes, or does nothing when done).\n",
    );
    s.push_str("set -euo pipefail\n");
    s.push_str(&format!("exec {}\n", shell_line(&job.task_command)));
    s
}

/// The collect job's script: assembles the scan's outputs from the batches.
pub fn collect_script(job: &Job) -> String {
    let mut s = header("lindblad-collect", job.dir, "collect.out", job.sbatch_args);
    s.push_str("set -euo pipefail\n");
    s.push_str(&format!("exec {}\n", shell_line(&job.collect_command)));
    s
}

fn write_script(path: &Path, text: &str) -> Result<()> {
    write_atomic(path, text.as_bytes())?;
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        std::fs::set_permissions(path, std::fs::Permissions::from_mode(0o755))
            .map_err(|e| Error::Run(format!("chmod {}: {e}", path.display())))?;
    }
    Ok(())
}

/// The job id `sbatch --parsable` prints (`ID` or `ID;cluster`).
pub fn parse_job_id(stdout: &str) -> Option<String> {
    let id = stdout.trim().split(';').next()?.trim();
    (!id.is_empty() && id.chars().all(|c| c.is_ascii_digit())).then(|| id.to_string())
}

fn sbatch(args: &[String]) -> Result<String> {
    let out = Command::new("sbatch")
        .args(args)
        .output()
        .map_err(|e| Error::Run(format!("sbatch {}: {e}; {INSTALL_HINT}", shell_line(args))))?;
    let stdout = String::from_utf8_lossy(&out.stdout);
    if !out.status.success() {
        return Err(Error::Run(format!(
            "sbatch {} failed ({}): {}",
            shell_line(args),
            out.status,
            String::from_utf8_lossy(&out.stderr).trim()
        )));
    }
    parse_job_id(&stdout).ok_or_else(|| {
        Error::Run(format!(
            "sbatch {}: expected a job id, got `{}`",
            shell_line(args),
            stdout.trim()
        ))
    })
}

/// An error's text without its kind (it is wrapped into another of the same kind).
fn message(e: Error) -> String {
    match e {
        Error::Run(m) | Error::Input(m) | Error::NoAdapter(m) => m,
    }
}

/// Write both scripts and submit them (or, with `dry_run`, print the array script
/// and the two sbatch commands).
pub fn submit(job: &Job, dry_run: bool) -> Result<()> {
    let sdir = job.dir.join("slurm");
    std::fs::create_dir_all(sdir.join("logs"))
        .map_err(|e| Error::Run(format!("create {}: {e}", sdir.display())))?;
    let array = sdir.join("array.sh");
    let collect = sdir.join("collect.sh");
    write_script(&array, &array_script(job))?;
    write_script(&collect, &collect_script(job))?;
    let array_cmd = vec!["--parsable".to_string(), array.display().to_string()];
    let collect_cmd = |id: &str| {
        vec![
            "--parsable".to_string(),
            format!("--dependency=afterok:{id}"),
            collect.display().to_string(),
        ]
    };
    if dry_run {
        print!("{}", array_script(job));
        println!("# submit with:");
        println!("#   ID=$(sbatch {})", shell_line(&array_cmd));
        println!(
            "#   sbatch --parsable --dependency=afterok:\"$ID\" {}",
            shell_word(&collect.display().to_string())
        );
        return Ok(());
    }
    let id = sbatch(&array_cmd).map_err(|e| {
        Error::Run(format!(
            "{}. The scan is prepared in {dir}: submit it by hand with `ID=$(sbatch --parsable \
             {array}) && sbatch --dependency=afterok:$ID {collect}`, or run it on this machine \
             with `lindblad scan --resume --out {dir}`",
            message(e),
            dir = job.dir.display(),
            array = array.display(),
            collect = collect.display()
        ))
    })?;
    let cid = sbatch(&collect_cmd(&id)).map_err(|e| {
        Error::Run(format!(
            "{}. The array job {id} is submitted; submit the collect job by hand: sbatch \
             --dependency=afterok:{id} {}",
            message(e),
            collect.display()
        ))
    })?;
    write_json_atomic(
        &sdir.join("jobs.json"),
        &json!({"array_job": id, "tasks": job.tasks, "collect_job": cid}),
    )?;
    println!("{id} {cid}");
    eprintln!(
        "lindblad scan: submitted array job {id} ({} tasks) and collect job {cid} (runs when \
         every task succeeded); watch with `squeue -j {id},{cid}`; outputs in {} when done, \
         logs in {}",
        job.tasks,
        job.dir.display(),
        sdir.join("logs").display()
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn job<'a>(dir: &'a Path, args: &'a [String]) -> Job<'a> {
        Job {
            dir,
            tasks: 3,
            array_max: Some(2),
            sbatch_args: args,
            task_command: vec![
                "/x/lindblad".into(),
                "scan".into(),
                "--task".into(),
                "$SLURM_ARRAY_TASK_ID".into(),
                "--out".into(),
                "/s/my scan".into(),
            ],
            collect_command: vec!["/x/lindblad".into(), "scan".into()],
        }
    }

    #[test]
    fn words_are_quoted_only_when_needed_and_the_task_id_expands() {
        assert_eq!(shell_word("--out"), "--out");
        assert_eq!(shell_word("/a b/c"), "'/a b/c'");
        assert_eq!(shell_word("it's"), "'it'\\''s'");
        assert_eq!(shell_word(""), "''");
        assert_eq!(
            shell_word("$SLURM_ARRAY_TASK_ID"),
            "\"$SLURM_ARRAY_TASK_ID\""
        );
        assert_eq!(shell_word("$(rm -rf /)"), "'$(rm -rf /)'");
    }

    #[test]
    fn the_array_script_has_its_range_and_options_before_the_first_command() {
        let args = vec!["--partition=gpu".to_string(), "--gres=gpu:1".to_string()];
        let d = Path::new("/s/scan");
        let s = array_script(&job(d, &args));
        assert!(s.starts_with("#!/bin/bash\n"), "{s}");
        let first_cmd = s.find("set -euo").unwrap();
        for want in [
            "#SBATCH --array=0-2%2\n",
            "#SBATCH --partition=gpu\n",
            "#SBATCH --gres=gpu:1\n",
            "#SBATCH --output=/s/scan/slurm/logs/batch_%a.out\n",
        ] {
            let at = s
                .find(want)
                .unwrap_or_else(|| panic!("no {want:?} in\n{s}"));
            assert!(at < first_cmd, "{want:?} after the first command");
        }
        assert!(s.contains(
            "exec /x/lindblad scan --task \"$SLURM_ARRAY_TASK_ID\" --out '/s/my scan'\n"
        ));
    }

    #[test]
    fn job_ids_are_read_with_or_without_a_cluster_name() {
        assert_eq!(parse_job_id("123\n").as_deref(), Some("123"));
        assert_eq!(parse_job_id("77;cluster\n").as_deref(), Some("77"));
        assert_eq!(parse_job_id("Submitted batch job 5"), None);
        assert_eq!(parse_job_id(""), None);
    }
}
