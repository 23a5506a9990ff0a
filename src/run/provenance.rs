//! What made a run folder: lindblad version, git commit, adapter, command line.
//! Written as `provenance.json` when a run starts; a resume checks the binary and
//! the adapter against it, because a different one would not continue the same
//! bits (a new kernel, another driver's rounding), and records itself there.

use crate::error::{Error, Result};
use crate::gpu::Gpu;
use crate::output::atomic::write_json_atomic;
use serde::{Deserialize, Serialize};
use std::path::Path;

pub const FILE: &str = "provenance.json";

/// The binary and the adapter: what must match for a resume to continue the bits.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Identity {
    pub lindblad_version: String,
    /// `None` when the binary was built without git.
    pub git_commit: Option<String>,
    pub adapter: String,
    pub backend: String,
    pub driver: String,
}

impl Identity {
    pub fn of(gpu: &Gpu) -> Identity {
        Identity {
            lindblad_version: env!("CARGO_PKG_VERSION").to_string(),
            git_commit: option_env!("LINDBLAD_GIT_COMMIT").map(str::to_string),
            adapter: gpu.info.name.clone(),
            backend: format!("{:?}", gpu.info.backend),
            driver: format!("{} {}", gpu.info.driver, gpu.info.driver_info)
                .trim()
                .to_string(),
        }
    }

    fn binary(&self) -> String {
        format!(
            "lindblad {} (commit {})",
            self.lindblad_version,
            self.git_commit.as_deref().unwrap_or("unknown")
        )
    }

    fn device(&self) -> String {
        format!(
            "{} ({}, driver {})",
            self.adapter, self.backend, self.driver
        )
    }
}

/// One later invocation that continued the run.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Resume {
    #[serde(flatten)]
    pub identity: Identity,
    pub command_line: Vec<String>,
    /// True when `--force` overrode a different binary or adapter.
    pub forced: bool,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Provenance {
    #[serde(flatten)]
    pub identity: Identity,
    pub command_line: Vec<String>,
    /// The configuration is `config.toml` beside this file.
    pub configuration: String,
    #[serde(default)]
    pub resumed: Vec<Resume>,
}

pub fn command_line() -> Vec<String> {
    std::env::args().collect()
}

/// Record a new run in `dir`.
pub fn write_new(dir: &Path, gpu: &Gpu) -> Result<()> {
    let p = Provenance {
        identity: Identity::of(gpu),
        command_line: command_line(),
        configuration: "config.toml".into(),
        resumed: Vec::new(),
    };
    write(dir, &p)
}

fn write(dir: &Path, p: &Provenance) -> Result<()> {
    let v = serde_json::to_value(p).map_err(|e| Error::Run(format!("{FILE}: {e}")))?;
    write_json_atomic(&dir.join(FILE), &v)
}

pub fn read(dir: &Path) -> Result<Option<Provenance>> {
    let path = dir.join(FILE);
    if !path.exists() {
        return Ok(None);
    }
    let text = std::fs::read_to_string(&path)
        .map_err(|e| Error::Input(format!("{}: {e}", path.display())))?;
    serde_json::from_str(&text).map(Some).map_err(|e| {
        Error::Input(format!(
            "{}: not a lindblad provenance file: {e}",
            path.display()
        ))
    })
}

/// What a resume must share with the run it continues.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Same {
    BinaryAndAdapter,
    /// A Slurm scan is prepared where it is submitted, often not on the nodes that
    /// run it: its batches check the adapter against their own record instead.
    Binary,
}

/// Refuse to continue `dir` with another binary or adapter unless `force`.
/// A folder without provenance (written before it was recorded) is continued.
pub fn check(dir: &Path, gpu: &Gpu, force: bool) -> Result<()> {
    check_only(dir, gpu, force, Same::BinaryAndAdapter)
}

pub fn check_only(dir: &Path, gpu: &Gpu, force: bool, same: Same) -> Result<()> {
    let Some(p) = read(dir)? else {
        return Ok(());
    };
    let now = Identity::of(gpu);
    let mut diffs = Vec::new();
    if p.identity.binary() != now.binary() {
        diffs.push(format!(
            "it was started by {} and this is {}",
            p.identity.binary(),
            now.binary()
        ));
    }
    if same == Same::BinaryAndAdapter && p.identity.device() != now.device() {
        diffs.push(format!(
            "it was started on {} and this is {}",
            p.identity.device(),
            now.device()
        ));
    }
    if !diffs.is_empty() && !force {
        return Err(Error::Input(format!(
            "{} cannot be resumed as it is: {}. A resumed run is bit-identical to an \
             uninterrupted one only with the same binary and adapter; use the original ones \
             (`--adapter`, the build from that commit), or pass --force to continue anyway \
             (recorded in {FILE})",
            dir.display(),
            diffs.join("; ")
        )));
    }
    Ok(())
}

/// Append this invocation to `dir`'s provenance (after `check` passed).
pub fn record_resume(dir: &Path, gpu: &Gpu) -> Result<()> {
    let Some(mut p) = read(dir)? else {
        // Killed before it was written: from now on the folder has one.
        return write_new(dir, gpu);
    };
    let identity = Identity::of(gpu);
    let forced = identity != p.identity;
    p.resumed.push(Resume {
        identity,
        command_line: command_line(),
        forced,
    });
    write(dir, &p)
}
