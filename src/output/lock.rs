//! One process at a time per run folder: two processes continuing the same
//! checkpoint (a resubmitted array task while the first still runs, a second
//! `--resume` in another terminal) would interleave their writes. The lock is an
//! advisory lock on `DIR/.lock`, held while the returned file is open; the
//! kernel drops it when the process dies, kill -9 included, so it never goes stale.

use crate::error::{Error, Result};
use std::fs::{File, TryLockError};
use std::path::Path;

pub const FILE: &str = ".lock";

/// Lock `dir` for this process, or say that another one holds it.
pub fn lock_folder(dir: &Path) -> Result<File> {
    let p = dir.join(FILE);
    let f = File::options()
        .create(true)
        .truncate(false)
        .write(true)
        .open(&p)
        .map_err(|e| Error::Run(format!("create {}: {e}", p.display())))?;
    match f.try_lock() {
        Ok(()) => Ok(f),
        Err(TryLockError::WouldBlock) => Err(Error::Run(format!(
            "{} is being run by another lindblad process right now; wait for it to end \
             (or stop it) before running this one",
            dir.display()
        ))),
        Err(TryLockError::Error(e)) => Err(Error::Run(format!("lock {}: {e}", p.display()))),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::output::atomic::test_dir;

    #[test]
    fn a_second_lock_on_a_folder_is_refused_until_the_first_is_dropped() {
        let d = test_dir("lock");
        let first = lock_folder(&d).unwrap();
        match lock_folder(&d) {
            Err(Error::Run(m)) => assert!(m.contains("another lindblad process"), "{m}"),
            other => panic!("expected a refusal, got {other:?}"),
        }
        drop(first);
        assert!(lock_folder(&d).is_ok());
        std::fs::remove_dir_all(&d).ok();
    }
}
