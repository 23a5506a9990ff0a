//! Which command's output a folder holds, told from the files only that command
//! writes, so that `--resume` and `--collect` refuse a folder of another kind instead
//! of continuing, or calling finished, something they did not start.
//!
//! - `run`: `config.toml` with `torques.csv` or `checkpoint/`, and no `members/`;
//! - `interference`: `config.toml` with `members/` (its four members' configurations);
//! - `scan`: `config.toml` with `scan.json` (the plan; its batches hold `members/`
//!   one level down, without a `config.toml`).
//!
//! Every folder appears whole (`output::atomic::create_dir_atomic`), so these files are
//! there from the moment the folder is. Also a folder's status as its summary.json says
//! it (`finished`, `record_failure`).

use crate::config::{Config, ConfigArgs};
use crate::error::{Error, Result};
use std::fmt;
use std::path::Path;

/// The flags that continue a long command's folder after it was killed (`run`,
/// `interference`, `scan`).
#[derive(Debug, Clone, Default, clap::Args)]
pub struct ResumeArgs {
    /// Continue the run in --out from its last checkpoint (configuration from
    /// DIR/config.toml).
    #[arg(long)]
    pub resume: bool,
    /// With --resume (or scan --task): continue even if the binary or the adapter
    /// differs from the one that started the run (the result is then not bit-identical).
    #[arg(long)]
    pub force: bool,
    /// Stop cleanly after N checkpoints (this invocation), as if killed after the
    /// N-th; `--resume` continues. For tests of resuming.
    #[arg(long, value_name = "N")]
    pub stop_after_outputs: Option<u64>,
}

impl ResumeArgs {
    /// The flags that make no sense as given, before anything is opened; `task` when
    /// the command continues a scan's task, which `--force` applies to as well.
    pub fn check(&self, task: bool) -> Result<()> {
        if self.stop_after_outputs == Some(0) {
            return Err(Error::field(
                "--stop-after-outputs",
                0,
                "at least 1 (checkpoints before this invocation stops)",
            ));
        }
        if self.force && !self.resume && !task {
            return Err(Error::Input(
                "--force only applies to --resume (or scan's --task): continuing with another \
                 binary or adapter"
                    .into(),
            ));
        }
        Ok(())
    }
}

/// The command whose output a folder holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    Run,
    Interference,
    Scan,
}

impl Kind {
    /// The subcommand's name.
    pub fn command(self) -> &'static str {
        match self {
            Kind::Run => "run",
            Kind::Interference => "interference",
            Kind::Scan => "scan",
        }
    }

    /// The command line that continues a folder of this kind.
    fn continue_with(self, dir: &Path) -> String {
        match self {
            Kind::Scan => format!(
                "`lindblad scan --resume --out {0}` (or `lindblad scan --collect {0}`)",
                dir.display()
            ),
            k => format!(
                "`lindblad {} --resume --out {}`",
                k.command(),
                dir.display()
            ),
        }
    }
}

impl fmt::Display for Kind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.command())
    }
}

/// What marks a lindblad folder: its configuration, and a scan's plan, an
/// interference's member folders, or a run's torques or checkpoint (`kind`).
pub const CONFIG: &str = "config.toml";
pub const SCAN_PLAN: &str = "scan.json";
pub const MEMBERS: &str = "members";
pub const TORQUES: &str = "torques.csv";
pub const CHECKPOINT: &str = "checkpoint";

/// The kind of lindblad folder `dir` is, or `None` when it is none (absent, empty,
/// or someone else's files).
pub fn kind(dir: &Path) -> Option<Kind> {
    if !dir.join(CONFIG).is_file() {
        return None;
    }
    if dir.join(SCAN_PLAN).is_file() {
        Some(Kind::Scan)
    } else if dir.join(MEMBERS).is_dir() {
        Some(Kind::Interference)
    } else if dir.join(TORQUES).is_file() || dir.join(CHECKPOINT).is_dir() {
        Some(Kind::Run)
    } else {
        None
    }
}

/// `dir` must hold the output of `want` for `flag` (`--resume`, `--collect`) to act
/// on it: otherwise an input error that says what the folder does hold and the
/// command that continues it.
pub fn expect(dir: &Path, want: Kind, flag: &str) -> Result<()> {
    match kind(dir) {
        Some(k) if k == want => Ok(()),
        Some(k) => Err(Error::Input(format!(
            "{flag} {}: holds a lindblad `{k}`, not a lindblad `{want}`; continue it with {}",
            dir.display(),
            k.continue_with(dir)
        ))),
        None => Err(Error::Input(format!(
            "{flag} {}: holds no lindblad {want} (no config.toml with {}); if one was started \
             there and stopped before it wrote anything, start it again with the command that \
             started it",
            dir.display(),
            match want {
                Kind::Run => "torques.csv or checkpoint/",
                Kind::Interference => "members/",
                Kind::Scan => SCAN_PLAN,
            }
        ))),
    }
}

/// The configuration of a `kind` folder to resume: its config.toml, once the folder
/// holds that kind's output and no flag asks for another configuration.
pub fn resume_config(dir: &Path, kind: Kind, c: &ConfigArgs) -> Result<Config> {
    if c.any_given() {
        return Err(Error::Input(format!(
            "{kind} --resume takes the configuration from DIR/config.toml; drop --preset, \
             --config, --set, --grid, --orbits and --window"
        )));
    }
    expect(dir, kind, "--resume")?;
    Config::from_file(&dir.join(CONFIG))
}

/// The configuration of a command's folder `dir`: from its config.toml when `resume`
/// (`resume_config`), else from the flags, once `dir` may take a new `kind` output
/// (`expect_new`). Every command that writes a folder starts here.
pub fn input_config(
    dir: &Path,
    kind: Kind,
    c: &ConfigArgs,
    resume: bool,
    quiet: bool,
) -> Result<Config> {
    if resume {
        resume_config(dir, kind, c)
    } else {
        let cfg = c.resolve_telling(quiet)?;
        expect_new(dir, kind)?;
        Ok(cfg)
    }
}

/// A new `want` output may go to `dir` only where nothing is, or into an empty folder:
/// otherwise an input error that names what is there (with `--resume` where it is a
/// folder of `want`'s own kind).
pub fn expect_new(dir: &Path, want: Kind) -> Result<()> {
    if let Some(k) = kind(dir) {
        return Err(Error::Input(format!(
            "--out {} already holds a lindblad `{k}`; choose another folder{}",
            dir.display(),
            if k == want {
                ", or continue it with --resume"
            } else {
                ""
            }
        )));
    }
    expect_empty(dir)
}

/// `--out` must be absent or an empty folder: every command writes its output folder
/// whole, never into someone else's files.
pub fn expect_empty(dir: &Path) -> Result<()> {
    if !dir.exists() {
        return Ok(());
    }
    let empty = dir.is_dir()
        && std::fs::read_dir(dir)
            .map_err(|e| Error::Input(format!("--out {}: {e}", dir.display())))?
            .next()
            .is_none();
    if !empty {
        return Err(Error::Input(format!(
            "--out {}: exists and is not an empty folder; choose a new or empty folder",
            dir.display()
        )));
    }
    Ok(())
}

/// A finished run's summary says so; it is written last.
pub(crate) fn finished(dir: &Path) -> bool {
    std::fs::read_to_string(dir.join("summary.json"))
        .ok()
        .and_then(|t| serde_json::from_str::<serde_json::Value>(&t).ok())
        .is_some_and(|v| v["status"] == "finished")
}

/// A run that failed (not bad input: that writes nothing) says so in its summary;
/// its folder and last checkpoint are kept.
pub(crate) fn record_failure(dir: &Path, e: &Error) {
    if let Error::Run(m) = e {
        let _ = crate::output::atomic::write_json_atomic(
            &dir.join("summary.json"),
            &serde_json::json!({"status": "failed", "error": m}),
        );
    }
}

/// A folder and its parents, or a run error naming it.
pub(crate) fn mkdir(d: &Path) -> Result<()> {
    std::fs::create_dir_all(d).map_err(|e| Error::Run(format!("create {}: {e}", d.display())))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn folder(tag: &str, files: &[&str], dirs: &[&str]) -> std::path::PathBuf {
        let d = std::env::temp_dir().join(format!("lindblad-folder-{tag}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        for f in files {
            std::fs::write(d.join(f), "").unwrap();
        }
        for s in dirs {
            std::fs::create_dir_all(d.join(s)).unwrap();
        }
        d
    }

    #[test]
    fn each_command_s_folder_is_told_apart() {
        let run = folder("run", &["config.toml", "torques.csv"], &["checkpoint"]);
        let int = folder(
            "int",
            &["config.toml", "torques.csv"],
            &["members", "checkpoint"],
        );
        let scan = folder(
            "scan",
            &["config.toml", "scan.json"],
            &["batches/000/members"],
        );
        let other = folder("other", &["notes.txt"], &["checkpoint"]);
        assert_eq!(kind(&run), Some(Kind::Run));
        assert_eq!(kind(&int), Some(Kind::Interference));
        assert_eq!(kind(&scan), Some(Kind::Scan));
        assert_eq!(kind(&scan.join("batches/000")), None);
        assert_eq!(kind(&other), None);
        assert!(expect(&run, Kind::Run, "--resume").is_ok());
        let e = expect(&run, Kind::Interference, "--resume").unwrap_err();
        assert_eq!(e.exit_code(), 2);
        let m = e.to_string();
        assert!(
            m.contains("holds a lindblad `run`, not a lindblad `interference`"),
            "{m}"
        );
        assert!(m.contains("lindblad run --resume --out"), "{m}");
        let m = expect(&int, Kind::Scan, "--collect")
            .unwrap_err()
            .to_string();
        assert!(m.contains("`interference`, not a lindblad `scan`"), "{m}");
        let m = expect(&other, Kind::Run, "--resume")
            .unwrap_err()
            .to_string();
        assert!(m.contains("holds no lindblad run"), "{m}");
        for d in [run, int, scan, other] {
            let _ = std::fs::remove_dir_all(d);
        }
    }
}
