//! Checkpoints: the GPU state in f64 plus every host quantity that decides what
//! comes next, so a resumed run is bit-identical to an uninterrupted one.
//!
//! Files: `checkpoint/state_<interval>.npy` (the `download_cons` vector, f64, shape
//! (5, members, nr, nphi)) and `checkpoint/run.json`, which names that state file.
//! Order: state (atomic), run.json (atomic), then older state files are deleted; a
//! crash anywhere leaves a run.json whose state file exists. Floats whose bits
//! matter are stored as IEEE bits (u64): JSON text is not trusted to round-trip.
//!
//! Integrity: run.json records the state file's length and CRC-32, and carries a
//! CRC-32 of itself (`checksum`, over its compact JSON without that key). A
//! truncated or bit-flipped file is an input error naming the file, never resumed
//! from: the atomic writes mean a kill cannot produce one, so it is damage from
//! outside (disk, copy, hand edit) and the user must decide.

use super::outputs::{bits, floats, WindowBits};
use crate::error::{Error, Result};
use crate::hydro::timestep::CflHistory;
use crate::hydro::Ensemble;
use crate::output::atomic::write_json_atomic;
use crate::output::npy::{read_npy_f64, write_npy_f64};
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};
use serde_json::Value;
use std::path::Path;

pub const VERSION: u32 = 2;

/// The key of a checked JSON file's own checksum.
const CHECKSUM_KEY: &str = "checksum";

pub fn crc32(bytes: &[u8]) -> u32 {
    crc32fast::hash(bytes)
}

/// A state file inside `checkpoint/`: its name, length and CRC-32.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct StateFile {
    pub name: String,
    pub bytes: u64,
    pub crc32: u32,
}

/// The ensemble's clock: what `restore` puts back besides the fields.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Clock {
    pub t_bits: u64,
    pub steps: u64,
    pub interval: u64,
    /// CFL measurements: (interval, per-member inverse timestep bits).
    pub cfl: Vec<(u64, Vec<u64>)>,
    /// Per member: the faces moved by the spectral shift's fallback so far
    /// (`Ensemble::fallback`).
    #[serde(default)]
    pub fallback: Vec<u64>,
}

impl Clock {
    pub fn of(ens: &Ensemble) -> Clock {
        Clock {
            t_bits: ens.t.to_bits(),
            steps: ens.steps,
            interval: ens.interval,
            cfl: cfl_bits(&ens.cfl),
            fallback: ens.fallback.clone(),
        }
    }
}

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct RunState {
    pub version: u32,
    pub state: StateFile,
    /// Code time, for reading; `clock.t_bits` is what is restored.
    pub t: f64,
    pub clock: Clock,
    pub window: WindowBits,
    pub frame_range_bits: Option<u64>,
    /// Bytes of torques.csv that belong to the run up to here.
    pub torques_len: u64,
    /// Outputs done (snapshots and frames numbered 0..outputs).
    pub outputs: u64,
    pub snapshot_times_bits: Vec<u64>,
    pub wall_seconds: f64,
}

pub fn cfl_bits(c: &CflHistory) -> Vec<(u64, Vec<u64>)> {
    c.measured.iter().map(|(k, v)| (*k, bits(v))).collect()
}

fn cfl_history(c: &[(u64, Vec<u64>)]) -> CflHistory {
    CflHistory {
        measured: c.iter().map(|(k, v)| (*k, floats(v))).collect(),
    }
}

/// Write the GPU state as `state_<interval>.npy` in `dir` (atomically) and return
/// its identity, the CRC-32 taken from the bytes as they lie on disk.
pub fn write_state(dir: &Path, ens: &Ensemble) -> Result<StateFile> {
    super::folder::mkdir(dir)?;
    let g = &ens.radii;
    let name = format!("state_{:010}.npy", ens.interval);
    let path = dir.join(&name);
    let cons = ens.download_cons();
    write_npy_f64(&path, &[5, ens.members.len(), g.nr, g.nphi], &cons)?;
    let bytes =
        std::fs::read(&path).map_err(|e| Error::Run(format!("read {}: {e}", path.display())))?;
    Ok(StateFile {
        name,
        bytes: bytes.len() as u64,
        crc32: crc32(&bytes),
    })
}

/// Delete every state file in `dir` but `keep`.
pub fn drop_older_states(dir: &Path, keep: &str) -> Result<()> {
    for e in std::fs::read_dir(dir)?.flatten() {
        let f = e.file_name().to_string_lossy().into_owned();
        if f.starts_with("state_") && f.ends_with(".npy") && f != keep {
            let _ = std::fs::remove_file(e.path());
        }
    }
    Ok(())
}

fn corrupt(path: &Path, why: &str) -> Error {
    Error::Input(format!(
        "checkpoint {} is corrupt ({why}); it was not resumed from. Restore the file, \
         or start the run again in a new folder",
        path.display()
    ))
}

/// Check `sf` against its file and put its state and `clock` back into `ens`.
pub fn restore_state(dir: &Path, sf: &StateFile, clock: &Clock, ens: &mut Ensemble) -> Result<()> {
    let p = dir.join(&sf.name);
    let bytes = std::fs::read(&p).map_err(|e| {
        Error::Input(format!(
            "checkpoint {}: {e}; the checkpoint is incomplete",
            p.display()
        ))
    })?;
    if bytes.len() as u64 != sf.bytes {
        return Err(corrupt(
            &p,
            &format!(
                "{} bytes, but run.json recorded {}: truncated or overwritten",
                bytes.len(),
                sf.bytes
            ),
        ));
    }
    let got = crc32(&bytes);
    if got != sf.crc32 {
        return Err(corrupt(
            &p,
            &format!(
                "CRC-32 {got:08x}, but run.json recorded {:08x}: bits changed on disk",
                sf.crc32
            ),
        ));
    }
    let (shape, cons) = read_npy_f64(&p)?;
    let g = &ens.radii;
    let want = [5, ens.members.len(), g.nr, g.nphi];
    if shape != want {
        return Err(Error::Input(format!(
            "{}: shape {shape:?}, but the configuration gives {want:?}",
            p.display()
        )));
    }
    ens.upload_cons(&cons);
    ens.t = f64::from_bits(clock.t_bits);
    ens.steps = clock.steps;
    ens.interval = clock.interval;
    ens.cfl = cfl_history(&clock.cfl);
    if clock.fallback.len() == ens.members.len() {
        ens.fallback = clock.fallback.clone();
    }
    Ok(())
}

fn body_crc(v: &Value) -> Result<u32> {
    let mut v = v.clone();
    if let Value::Object(m) = &mut v {
        m.remove(CHECKSUM_KEY);
    }
    let text = serde_json::to_string(&v).map_err(|e| Error::Run(format!("checkpoint: {e}")))?;
    Ok(crc32(text.as_bytes()))
}

/// Write `x` as pretty JSON with a `checksum` key over the rest (atomically).
pub fn write_checked_json<T: Serialize>(path: &Path, x: &T) -> Result<()> {
    let mut v = serde_json::to_value(x).map_err(|e| Error::Run(format!("checkpoint: {e}")))?;
    let crc = body_crc(&v)?;
    match &mut v {
        Value::Object(m) => {
            m.insert(CHECKSUM_KEY.into(), Value::from(crc));
        }
        _ => return Err(Error::Run("checkpoint: not a JSON object".into())),
    }
    write_json_atomic(path, &v)
}

/// Read a file `write_checked_json` wrote; `None` if it does not exist. A file that
/// does not parse or whose checksum disagrees is reported as corrupt.
pub fn read_checked_json<T: DeserializeOwned>(path: &Path) -> Result<Option<T>> {
    if !path.exists() {
        return Ok(None);
    }
    let text = std::fs::read_to_string(path)
        .map_err(|_| corrupt(path, "not readable as text: bits changed on disk"))?;
    let v: Value = serde_json::from_str(&text)
        .map_err(|e| corrupt(path, &format!("not valid JSON ({e}): truncated or changed")))?;
    let stored = v
        .get(CHECKSUM_KEY)
        .and_then(Value::as_u64)
        .ok_or_else(|| corrupt(path, "no checksum: not written by this lindblad"))?;
    let got = body_crc(&v)? as u64;
    if got != stored {
        return Err(corrupt(
            path,
            &format!("CRC-32 {got:08x}, but the file records {stored:08x}: bits changed"),
        ));
    }
    let x = serde_json::from_value(v).map_err(|e| {
        Error::Input(format!(
            "{}: not a checkpoint this lindblad reads: {e}",
            path.display()
        ))
    })?;
    Ok(Some(x))
}

/// The `version` of a checked JSON file, read before the rest so that an older
/// layout gets a message about versions, not about a missing field.
fn check_version(path: &Path, want: u32) -> Result<()> {
    let text = match std::fs::read_to_string(path) {
        Ok(t) => t,
        Err(_) => return Ok(()),
    };
    if let Ok(v) = serde_json::from_str::<Value>(&text) {
        if let Some(have) = v.get("version").and_then(Value::as_u64) {
            if have != want as u64 {
                return Err(Error::Input(format!(
                    "{}: checkpoint version {have} (this lindblad reads {want}); finish it \
                     with the lindblad that wrote it, or start again in a new folder",
                    path.display()
                )));
            }
        }
    }
    Ok(())
}

/// Write the GPU state, then run.json pointing at it, then drop older states.
pub fn save(dir: &Path, ens: &Ensemble, mut st: RunState) -> Result<()> {
    st.state = write_state(dir, ens)?;
    write_checked_json(&dir.join("run.json"), &st)?;
    drop_older_states(dir, &st.state.name)
}

/// run.json, if the folder has one.
pub fn load(dir: &Path) -> Result<Option<RunState>> {
    let p = dir.join("run.json");
    check_version(&p, VERSION)?;
    read_checked_json(&p)
}

/// Put the checkpoint's state and clock back into `ens`.
pub fn restore(dir: &Path, ens: &mut Ensemble, st: &RunState) -> Result<()> {
    restore_state(dir, &st.state, &st.clock, ens)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::output::atomic::test_dir;

    #[derive(Debug, PartialEq, Serialize, Deserialize)]
    struct X {
        a: f64,
        b: Vec<u64>,
        s: String,
    }

    fn sample() -> X {
        X {
            a: 0.1 + 0.2,
            b: vec![u64::MAX, 7],
            s: "π".into(),
        }
    }

    #[test]
    fn checked_json_round_trips_every_bit() {
        let d = test_dir("ckjson");
        let p = d.join("x.json");
        // Floats whose shortest text is long: a lossy float parser would break the sum.
        for a in [0.1 + 0.2, 1.0 / 3.0, 2.0f64.sqrt() * 1e-300, 1e-310] {
            let x = X { a, ..sample() };
            write_checked_json(&p, &x).unwrap();
            let y: X = read_checked_json(&p).unwrap().unwrap();
            assert_eq!(x.a.to_bits(), y.a.to_bits());
            assert_eq!(x, y);
        }
        std::fs::remove_dir_all(&d).ok();
    }

    #[test]
    fn a_changed_or_truncated_checked_json_is_an_input_error() {
        let d = test_dir("ckjson-bad");
        let p = d.join("x.json");
        write_checked_json(&p, &sample()).unwrap();
        let good = std::fs::read_to_string(&p).unwrap();
        // A digit changed: still valid JSON, so only the checksum can tell.
        let changed = good.replacen("18446744073709551615", "18446744073709551614", 1);
        assert_ne!(changed, good);
        std::fs::write(&p, changed).unwrap();
        match read_checked_json::<X>(&p) {
            Err(Error::Input(m)) => assert!(m.contains("corrupt") && m.contains("x.json"), "{m}"),
            other => panic!("expected a corrupt-checkpoint error, got {other:?}"),
        }
        std::fs::write(&p, &good[..good.len() / 2]).unwrap();
        match read_checked_json::<X>(&p) {
            Err(Error::Input(m)) => assert!(m.contains("corrupt"), "{m}"),
            other => panic!("expected a corrupt-checkpoint error, got {other:?}"),
        }
        assert!(read_checked_json::<X>(&d.join("absent.json"))
            .unwrap()
            .is_none());
        std::fs::remove_dir_all(&d).ok();
    }

    #[test]
    fn crc32_is_the_standard_one() {
        // The check value of CRC-32/ISO-HDLC.
        assert_eq!(crc32(b"123456789"), 0xcbf4_3926);
    }
}
