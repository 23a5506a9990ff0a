//! What the integration test files share: the one-process-at-a-time lock on the
//! adapter, the binary, the checks of its exit and output, fresh folders, JSON, and the
//! services the validation tier needs. Each file uses a part of it.
//!
//! GPU tests take [`gpu_lock`], so that the test threads of one file never share the
//! (software) adapter, and never skip: without an adapter they fail with its message.
#![allow(dead_code)]

pub mod measured;
pub mod torques;

use lindblad::config::{preset_text, Config};
use lindblad::gpu::Gpu;
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::{Arc, Mutex, MutexGuard};

static GPU_LOCK: Mutex<()> = Mutex::new(());

/// One test of this file on the adapter at a time (a test that panicked still
/// releases it).
pub fn gpu_lock() -> MutexGuard<'static, ()> {
    GPU_LOCK.lock().unwrap_or_else(|p| p.into_inner())
}

/// The process's shared adapter; a test fails, never skips, without one.
pub fn gpu() -> Arc<Gpu> {
    Gpu::shared().unwrap_or_else(|e| panic!("GPU tests need an adapter: {e}"))
}

/// The built `lindblad` binary, to add arguments to.
pub fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_lindblad"))
}

/// `lindblad ARGS`, its exit code and output.
pub fn lindblad(args: &[&str]) -> Output {
    bin().args(args).output().expect("the lindblad binary runs")
}

pub fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

/// Exit 0, or a failure that shows the exit code and both streams.
pub fn ok(out: &Output) {
    assert!(
        out.status.success(),
        "exit {:?}\nstdout:\n{}\nstderr:\n{}",
        out.status.code(),
        text(&out.stdout),
        text(&out.stderr)
    );
}

/// Exit code 2 (bad input), every one of `words` in the message and no panic; the
/// message.
pub fn input_error(out: &Output, words: &[&str]) -> String {
    let err = text(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "stderr:\n{err}");
    for w in words {
        assert!(err.contains(w), "no `{w}` in:\n{err}");
    }
    assert!(!err.contains("panicked"), "{err}");
    err
}

/// A path under the system's temporary folder for this test file, this process and
/// `tag`, with nothing there (a folder or file left by an earlier run is removed).
pub fn fresh_dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!(
        "lindblad-{}-{tag}-{}",
        env!("CARGO_CRATE_NAME"),
        std::process::id()
    ));
    let _ = std::fs::remove_dir_all(&d);
    let _ = std::fs::remove_file(&d);
    d
}

pub fn s(p: &Path) -> &str {
    p.to_str().expect("test paths are UTF-8")
}

pub fn json(p: &Path) -> Value {
    let t = std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
    serde_json::from_str(&t).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

pub fn summary(dir: &Path) -> Value {
    json(&dir.join("summary.json"))
}

/// summary.json without what no rerun reproduces (the wall-clock seconds).
pub fn summary_numbers(dir: &Path) -> Value {
    let mut v = summary(dir);
    v.as_object_mut()
        .expect("summary.json is an object")
        .remove("wall_seconds");
    v
}

/// A number of a JSON object, or a failure that names the key.
pub fn num(v: &Value, k: &str) -> f64 {
    v[k].as_f64()
        .unwrap_or_else(|| panic!("no number `{k}` in {v}"))
}

/// A built-in preset, parsed and validated.
pub fn preset(name: &str) -> Config {
    Config::from_toml_str(preset_text(name).unwrap(), name).unwrap_or_else(|e| panic!("{e}"))
}

/// |a − b| / |b|.
pub fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// Why no Slurm cluster answers here, or `None` when one does. A validation test that
/// needs one fails with this and the commands that start one; it never passes
/// without it.
pub fn no_slurm_cluster() -> Option<String> {
    let why = match Command::new("sinfo").args(["-h", "-o", "%t"]).output() {
        Err(e) => format!("no `sinfo` ({e})"),
        Ok(o) if !o.status.success() => format!("`sinfo` failed: {}", text(&o.stderr).trim()),
        Ok(o) if text(&o.stdout).trim().is_empty() => "the cluster has no nodes".into(),
        Ok(_) => return None,
    };
    Some(format!(
        "no Slurm cluster: {why}. Install Slurm with `apt-get install -y slurm-wlm munge` \
         (or `.ci/slurm install` as root), start a single-node cluster with \
         `eval \"$(.ci/slurm up)\"` and run the validation tier again in that shell \
         (`.ci/slurm down` stops it)"
    ))
}
