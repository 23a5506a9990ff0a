//! Files that appear whole or not at all.
//!
//! Every output is first written to a temporary file in the same directory and then
//! renamed over the destination: a run killed mid-write leaves the previous file (or
//! none) plus at most a stray `*.tmp`, never a truncated PNG/NPY/JSON. No fsync: the
//! guarantee is against the process dying, not against the machine losing power.

use crate::error::{Error, Result};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

static COUNTER: AtomicU64 = AtomicU64::new(0);

/// A temporary name next to `path`, unique per process and call (two threads writing
/// the same file must not share a temporary).
fn tmp_path(path: &Path) -> Result<PathBuf> {
    let name = path
        .file_name()
        .ok_or_else(|| Error::Run(format!("write {}: not a file path", path.display())))?;
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    let tmp = format!(
        ".{}.{}-{}.tmp",
        name.to_string_lossy(),
        std::process::id(),
        n
    );
    Ok(path.with_file_name(tmp))
}

/// Write `bytes` to `path` atomically (temporary in the same directory + rename).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    let tmp = tmp_path(path)?;
    let err = |what: &str, e: std::io::Error| Error::Run(format!("{what} {}: {e}", path.display()));
    if let Err(e) = std::fs::write(&tmp, bytes) {
        let _ = std::fs::remove_file(&tmp);
        return Err(err("write", e));
    }
    if let Err(e) = std::fs::rename(&tmp, path) {
        let _ = std::fs::remove_file(&tmp);
        return Err(err("rename into", e));
    }
    Ok(())
}

/// Pretty-printed JSON (with a trailing newline), written atomically.
pub fn write_json_atomic(path: &Path, value: &serde_json::Value) -> Result<()> {
    let mut s = serde_json::to_string_pretty(value)
        .map_err(|e| Error::Run(format!("serialise {}: {e}", path.display())))?;
    s.push('\n');
    write_atomic(path, s.as_bytes())
}

/// Create the folder `dir` whole or not at all: `fill` writes into a temporary
/// sibling, which is then renamed to `dir` (absent or empty). A process killed
/// while filling leaves no `dir`, only a stray `.NAME.new-PID-N` beside it, so
/// the command that was starting can simply be run again.
pub fn create_dir_atomic(dir: &Path, fill: impl FnOnce(&Path) -> Result<()>) -> Result<()> {
    let tmp = tmp_path(dir)?.with_extension("new");
    let _ = std::fs::remove_dir_all(&tmp);
    std::fs::create_dir_all(&tmp)
        .map_err(|e| Error::Run(format!("create {}: {e}", tmp.display())))?;
    if let Err(e) = fill(&tmp) {
        let _ = std::fs::remove_dir_all(&tmp);
        return Err(e);
    }
    if let Err(e) = std::fs::rename(&tmp, dir) {
        let _ = std::fs::remove_dir_all(&tmp);
        return Err(Error::Run(format!("rename into {}: {e}", dir.display())));
    }
    Ok(())
}

#[cfg(test)]
pub(crate) fn test_dir(tag: &str) -> PathBuf {
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    let d = std::env::temp_dir().join(format!("lindblad-{tag}-{}-{n}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[cfg(test)]
mod tests {
    use super::*;

    fn entries(dir: &Path) -> Vec<String> {
        let mut v: Vec<String> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    }

    #[test]
    fn replaces_whole_file_and_leaves_no_temporary() {
        let dir = test_dir("atomic");
        let p = dir.join("a.bin");
        write_atomic(&p, b"first version, longer").unwrap();
        write_atomic(&p, b"second").unwrap();
        assert_eq!(std::fs::read(&p).unwrap(), b"second");
        assert_eq!(entries(&dir), vec!["a.bin".to_string()]);
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn json_round_trips() {
        let dir = test_dir("atomic-json");
        let p = dir.join("m.json");
        let v = serde_json::json!({"t": 1.5, "name": "B", "list": [1, 2, 3]});
        write_json_atomic(&p, &v).unwrap();
        let back: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(&p).unwrap()).unwrap();
        assert_eq!(back, v);
        assert_eq!(entries(&dir), vec!["m.json".to_string()]);
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn a_folder_appears_filled_or_not_at_all() {
        let root = test_dir("atomic-dir");
        let d = root.join("run");
        create_dir_atomic(&d, |t| write_atomic(&t.join("a.txt"), b"x")).unwrap();
        assert_eq!(std::fs::read(d.join("a.txt")).unwrap(), b"x");
        // Into an empty folder too; a failing fill leaves nothing.
        let e = root.join("empty");
        std::fs::create_dir(&e).unwrap();
        create_dir_atomic(&e, |t| write_atomic(&t.join("b.txt"), b"y")).unwrap();
        assert!(e.join("b.txt").is_file());
        let f = root.join("failed");
        let r = create_dir_atomic(&f, |t| {
            write_atomic(&t.join("c.txt"), b"z")?;
            Err(Error::Run("no".into()))
        });
        assert!(r.is_err() && !f.exists());
        assert_eq!(entries(&root), vec!["empty".to_string(), "run".to_string()]);
        std::fs::remove_dir_all(&root).ok();
    }

    #[test]
    fn missing_directory_is_a_run_error_and_names_the_path() {
        let p = std::env::temp_dir()
            .join(format!("lindblad-no-such-dir-{}", std::process::id()))
            .join("x.bin");
        match write_atomic(&p, b"x") {
            Err(Error::Run(m)) => assert!(m.contains("x.bin"), "{m}"),
            other => panic!("expected Run error, got {other:?}"),
        }
    }
}
