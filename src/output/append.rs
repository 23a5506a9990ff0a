//! A file that grows by appends between checkpoints and, when a run resumes, is cut
//! back to the length its last checkpoint recorded: what a killed process appended
//! after that checkpoint goes, so the resumed run appends the same bytes again.

use crate::error::{Error, Result};
use std::io::Write;
use std::path::{Path, PathBuf};

/// An append-only file and its length in bytes.
pub struct AppendLog {
    path: PathBuf,
    out: std::io::BufWriter<std::fs::File>,
    len: u64,
}

impl AppendLog {
    fn io(path: &Path) -> impl Fn(std::io::Error) -> Error + '_ {
        move |e| Error::Run(format!("{}: {e}", path.display()))
    }

    /// A new file holding `head` (a header, or nothing).
    pub fn create(path: &Path, head: &[u8]) -> Result<AppendLog> {
        let mut f = std::fs::File::create(path).map_err(Self::io(path))?;
        f.write_all(head).map_err(Self::io(path))?;
        Ok(AppendLog {
            path: path.to_path_buf(),
            out: std::io::BufWriter::new(f),
            len: head.len() as u64,
        })
    }

    /// The existing file cut to its first `len` bytes, appends going after them. The
    /// caller has checked that the file holds `len` bytes at least (and what they are).
    pub fn cut_to(path: &Path, len: u64) -> Result<AppendLog> {
        let f = std::fs::OpenOptions::new()
            .write(true)
            .open(path)
            .map_err(Self::io(path))?;
        f.set_len(len).map_err(Self::io(path))?;
        drop(f);
        let f = std::fs::OpenOptions::new()
            .append(true)
            .open(path)
            .map_err(Self::io(path))?;
        Ok(AppendLog {
            path: path.to_path_buf(),
            out: std::io::BufWriter::new(f),
            len,
        })
    }

    pub fn append(&mut self, bytes: &[u8]) -> Result<()> {
        self.out.write_all(bytes).map_err(Self::io(&self.path))?;
        self.len += bytes.len() as u64;
        Ok(())
    }

    /// Everything appended written to the file; its length, which a checkpoint records.
    pub fn flush(&mut self) -> Result<u64> {
        self.out.flush().map_err(Self::io(&self.path))?;
        Ok(self.len)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::output::atomic::test_dir;

    #[test]
    fn a_cut_drops_what_followed_the_recorded_length() {
        let dir = test_dir("append");
        let p = dir.join("log");
        let mut log = AppendLog::create(&p, b"head\n").unwrap();
        log.append(b"one\n").unwrap();
        let mark = log.flush().unwrap();
        log.append(b"lost\n").unwrap();
        assert_eq!(log.flush().unwrap(), std::fs::metadata(&p).unwrap().len());
        drop(log);
        let mut log = AppendLog::cut_to(&p, mark).unwrap();
        log.append(b"two\n").unwrap();
        assert_eq!(log.flush().unwrap(), 13);
        assert_eq!(std::fs::read(&p).unwrap(), b"head\none\ntwo\n");
        std::fs::remove_dir_all(&dir).ok();
    }
}
