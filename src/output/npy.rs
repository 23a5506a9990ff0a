//! NumPy `.npy` arrays (format version 1.0, little-endian, C order), so snapshots
//! load with a bare `numpy.load` and no custom reader.
//!
//! Layout: magic `\x93NUMPY`, version bytes `1 0`, a little-endian `u16` header
//! length, then an ASCII dict `{'descr': '<f4', 'fortran_order': False, 'shape': (..), }`
//! padded with spaces and ended by `\n` so that the data starts at a multiple of 64
//! bytes; then the raw values.

use super::atomic::write_atomic;
use crate::error::{Error, Result};
use std::path::Path;

const MAGIC: &[u8; 6] = b"\x93NUMPY";

fn shape_tuple(shape: &[usize]) -> String {
    match shape {
        [] => "()".into(),
        [n] => format!("({n},)"),
        _ => {
            let parts: Vec<String> = shape.iter().map(|n| n.to_string()).collect();
            format!("({})", parts.join(", "))
        }
    }
}

/// The full preamble (magic, version, length, padded header); its length is a
/// multiple of 64.
fn preamble(descr: &str, shape: &[usize]) -> Result<Vec<u8>> {
    let mut dict = format!(
        "{{'descr': '{descr}', 'fortran_order': False, 'shape': {}, }}",
        shape_tuple(shape)
    );
    let fixed = MAGIC.len() + 2 + 2;
    let unpadded = fixed + dict.len() + 1;
    let total = unpadded.div_ceil(64) * 64;
    dict.extend(std::iter::repeat_n(' ', total - unpadded));
    dict.push('\n');
    let len = u16::try_from(dict.len())
        .map_err(|_| Error::Run(format!("npy header too long for shape {shape:?}")))?;
    let mut out = Vec::with_capacity(total);
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(&[1, 0]);
    out.extend_from_slice(&len.to_le_bytes());
    out.extend_from_slice(dict.as_bytes());
    debug_assert_eq!(out.len() % 64, 0);
    Ok(out)
}

fn check_len(path: &Path, shape: &[usize], n: usize) -> Result<()> {
    let want: usize = shape.iter().product();
    if want != n {
        return Err(Error::Run(format!(
            "write {}: shape {shape:?} holds {want} values but {n} were given",
            path.display()
        )));
    }
    Ok(())
}

/// Write `data` (C order, `shape`) as a `<f4` array, atomically.
pub fn write_npy_f32(path: &Path, shape: &[usize], data: &[f32]) -> Result<()> {
    check_len(path, shape, data.len())?;
    let mut out = preamble("<f4", shape)?;
    out.reserve(4 * data.len());
    for v in data {
        out.extend_from_slice(&v.to_le_bytes());
    }
    write_atomic(path, &out)
}

/// Write `data` (C order, `shape`) as a `<f8` array, atomically.
pub fn write_npy_f64(path: &Path, shape: &[usize], data: &[f64]) -> Result<()> {
    check_len(path, shape, data.len())?;
    let mut out = preamble("<f8", shape)?;
    out.reserve(8 * data.len());
    for v in data {
        out.extend_from_slice(&v.to_le_bytes());
    }
    write_atomic(path, &out)
}

/// Split a `.npy` file into (descr, shape, data bytes), checking it is C order.
/// Reads versions 1.0 (u16 header length) and 2.0/3.0 (u32).
fn parse(path: &Path, bytes: &[u8]) -> Result<(String, Vec<usize>, usize)> {
    let bad = |why: &str| {
        Error::Run(format!(
            "read {}: not a usable .npy file: {why}",
            path.display()
        ))
    };
    if bytes.len() < 10 || &bytes[..6] != MAGIC {
        return Err(bad("no NUMPY magic"));
    }
    let (hlen, start) = match bytes[6] {
        1 => (u16::from_le_bytes([bytes[8], bytes[9]]) as usize, 10),
        2 | 3 => {
            if bytes.len() < 12 {
                return Err(bad("truncated preamble"));
            }
            (
                u32::from_le_bytes([bytes[8], bytes[9], bytes[10], bytes[11]]) as usize,
                12,
            )
        }
        v => return Err(bad(&format!("format version {v}"))),
    };
    let header = bytes
        .get(start..start + hlen)
        .ok_or_else(|| bad("truncated header"))?;
    let header = std::str::from_utf8(header).map_err(|_| bad("header is not text"))?;
    let value_of = |key: &str| -> Result<&str> {
        let k = format!("'{key}':");
        let at = header.find(&k).ok_or_else(|| bad(&format!("no '{key}'")))?;
        Ok(header[at + k.len()..].trim_start())
    };
    let descr = value_of("descr")?;
    let descr = descr
        .strip_prefix('\'')
        .and_then(|s| s.split('\'').next())
        .ok_or_else(|| bad("descr"))?
        .to_string();
    if !value_of("fortran_order")?.starts_with("False") {
        return Err(bad("Fortran order is not supported"));
    }
    let shape = value_of("shape")?;
    let inner = shape
        .strip_prefix('(')
        .and_then(|s| s.split(')').next())
        .ok_or_else(|| bad("shape"))?;
    let shape = inner
        .split(',')
        .map(str::trim)
        .filter(|s| !s.is_empty())
        .map(|s| s.parse::<usize>().map_err(|_| bad("shape")))
        .collect::<Result<Vec<usize>>>()?;
    Ok((descr, shape, start + hlen))
}

fn read_with<T>(
    path: &Path,
    descr_want: &str,
    width: usize,
    conv: impl Fn(&[u8]) -> T,
) -> Result<(Vec<usize>, Vec<T>)> {
    let bytes =
        std::fs::read(path).map_err(|e| Error::Run(format!("read {}: {e}", path.display())))?;
    let (descr, shape, off) = parse(path, &bytes)?;
    if descr != descr_want {
        return Err(Error::Run(format!(
            "read {}: dtype '{descr}', expected '{descr_want}'",
            path.display()
        )));
    }
    let n: usize = shape.iter().product();
    let body = &bytes[off..];
    if body.len() != n * width {
        return Err(Error::Run(format!(
            "read {}: shape {shape:?} needs {} data bytes, file has {}",
            path.display(),
            n * width,
            body.len()
        )));
    }
    Ok((shape, body.chunks_exact(width).map(conv).collect()))
}

/// Read a `<f4` C-order array: (shape, values).
pub fn read_npy_f32(path: &Path) -> Result<(Vec<usize>, Vec<f32>)> {
    read_with(path, "<f4", 4, |c| {
        f32::from_le_bytes([c[0], c[1], c[2], c[3]])
    })
}

/// Read a `<f8` C-order array: (shape, values).
pub fn read_npy_f64(path: &Path) -> Result<(Vec<usize>, Vec<f64>)> {
    read_with(path, "<f8", 8, |c| {
        f64::from_le_bytes([c[0], c[1], c[2], c[3], c[4], c[5], c[6], c[7]])
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::output::atomic::test_dir;

    #[test]
    fn header_is_padded_to_64_and_ends_in_newline() {
        for shape in [&[][..], &[7][..], &[96, 160][..], &[3, 1000000, 12345][..]] {
            let p = preamble("<f4", shape).unwrap();
            assert_eq!(p.len() % 64, 0, "{shape:?}");
            assert_eq!(*p.last().unwrap(), b'\n');
            let hlen = u16::from_le_bytes([p[8], p[9]]) as usize;
            assert_eq!(hlen + 10, p.len());
            assert_eq!(&p[..8], b"\x93NUMPY\x01\x00");
        }
        let p = preamble("<f4", &[96, 160]).unwrap();
        let text = std::str::from_utf8(&p[10..]).unwrap();
        assert!(text.starts_with("{'descr': '<f4', 'fortran_order': False, 'shape': (96, 160), }"));
        let p = preamble("<f8", &[5]).unwrap();
        assert!(std::str::from_utf8(&p[10..])
            .unwrap()
            .contains("'shape': (5,)"));
    }

    #[test]
    fn f32_and_f64_round_trip() {
        let dir = test_dir("npy");
        let data: Vec<f32> = (0..96 * 16)
            .map(|k| (k as f32 * 0.37).sin() - 0.5)
            .collect();
        let p = dir.join("a.npy");
        write_npy_f32(&p, &[96, 16], &data).unwrap();
        let bytes = std::fs::read(&p).unwrap();
        assert_eq!(bytes.len(), 128 + 4 * data.len());
        let (shape, back) = read_npy_f32(&p).unwrap();
        assert_eq!(shape, vec![96, 16]);
        assert_eq!(back, data);

        let d64: Vec<f64> = vec![1.0, -2.5, f64::MAX, 1e-300, 0.0, std::f64::consts::PI];
        let q = dir.join("b.npy");
        write_npy_f64(&q, &[6], &d64).unwrap();
        let (shape, back) = read_npy_f64(&q).unwrap();
        assert_eq!(shape, vec![6]);
        assert_eq!(back, d64);
        // Wrong dtype is refused rather than reinterpreted.
        assert!(read_npy_f32(&q).is_err());
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn mismatched_shape_is_refused_and_writes_nothing() {
        let dir = test_dir("npy-bad");
        let p = dir.join("bad.npy");
        assert!(write_npy_f32(&p, &[3, 3], &[0.0; 8]).is_err());
        assert!(!p.exists());
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn truncated_file_is_an_error() {
        let dir = test_dir("npy-trunc");
        let p = dir.join("t.npy");
        write_npy_f32(&p, &[10], &[1.0; 10]).unwrap();
        let bytes = std::fs::read(&p).unwrap();
        std::fs::write(&p, &bytes[..bytes.len() - 3]).unwrap();
        assert!(read_npy_f32(&p).is_err());
        std::fs::remove_dir_all(&dir).ok();
    }

    /// NumPy's own files (tests/data/numpy/README.md says how they were made): the
    /// writer gives their bytes exactly and the reader reads their values.
    #[test]
    fn the_files_numpy_writes_are_the_ones_written_and_read_here() {
        let dir = test_dir("npy-numpy");
        let f32_ref = include_bytes!("../../tests/data/numpy/f32_3x4.npy");
        let f64_ref = include_bytes!("../../tests/data/numpy/f64_6.npy");
        let data: Vec<f32> = (0..12).map(|k| k as f32 * 0.5).collect();
        let d64 = [1.0, -2.5, f64::MAX, 1e-300, 0.0, std::f64::consts::PI];
        let (p, q) = (dir.join("a.npy"), dir.join("b.npy"));
        write_npy_f32(&p, &[3, 4], &data).unwrap();
        write_npy_f64(&q, &[6], &d64).unwrap();
        assert_eq!(std::fs::read(&p).unwrap(), f32_ref);
        assert_eq!(std::fs::read(&q).unwrap(), f64_ref);
        std::fs::write(&p, f32_ref).unwrap();
        std::fs::write(&q, f64_ref).unwrap();
        assert_eq!(read_npy_f32(&p).unwrap(), (vec![3, 4], data));
        assert_eq!(read_npy_f64(&q).unwrap(), (vec![6], d64.to_vec()));
        std::fs::remove_dir_all(&dir).ok();
    }
}
