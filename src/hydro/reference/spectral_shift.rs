//! The spectral shift (`shaders/spectral_shift.wgsl`): a row's fraction as an exact
//! Fourier shift, or PPM for the row where that would take a cell below its floor.

use super::transport::{uniform, Cell};
use crate::config::SubcellRemap;
use crate::hydro::kernels::{RING_ROOM, SHIFT_FLOOR, STEEP_RATIO};

/// Stage 2 with `subcell_remap = "spectral"` on one row: the exact shift by the
/// fraction c (`fft_shift`), unless the row `needs_fallback`; then PPM (`ppm_row`).
/// Input and output are (Σ, Σq) per cell; also returns the faces moved by the
/// fallback (the row's, or none).
pub(super) fn spectral_shift(cons: &[Cell], c: f64) -> (Vec<Cell>, usize) {
    let shifted = fft_shift(cons, c);
    if needs_fallback(cons, &shifted, c) {
        (ppm_row(cons, c), cons.len())
    } else {
        (shifted, 0)
    }
}

/// Whether the exact shift `shifted` of the row `cons` by c takes a cell below
/// `SHIFT_FLOOR` of its donor-cell value or, next to a jump in Σ (`STEEP_RATIO`), a
/// velocity out of its neighbours' range by more than that range (`RING_ROOM`):
/// spectral_shift.wgsl's `needs_fallback`, where the reasons are.
fn needs_fallback(cons: &[Cell], shifted: &[Cell], c: f64) -> bool {
    let n = cons.len();
    let at = |i: i64| &cons[i.rem_euclid(n as i64) as usize];
    let spec = |e: &Cell| e.q.map(|x| x / e.s);
    let low = |f: i64| c * at(if c > 0.0 { f - 1 } else { f }).s;
    let m_low = |i: i64| at(i).s - low(i + 1) + low(i);
    (0..n as i64).any(|i| {
        let q = &shifted[i as usize];
        let nb = [at(i - 1), at(i), at(i + 1)];
        let steep = nb.iter().map(|e| e.s).fold(0.0, f64::max)
            > STEEP_RATIO * nb.iter().map(|e| e.s).fold(f64::MAX, f64::min);
        let v = q.q.map(|x| x / q.s.max(SHIFT_FLOOR * m_low(i)));
        let out = (0..4).any(|k| {
            let vs = nb.map(|e| spec(e)[k]);
            let lo = vs.iter().cloned().fold(f64::MAX, f64::min);
            let hi = vs.iter().cloned().fold(f64::MIN, f64::max);
            let room = (hi - lo) + RING_ROOM * lo.abs().max(hi.abs());
            v[k] < lo - room || v[k] > hi + room
        });
        q.s < SHIFT_FLOOR * m_low(i) || steep && out
    })
}

/// The row moved by the fraction c with PPM, where the exact shift is not to be
/// trusted: the remap `transport` uses with `subcell_remap = "ppm"`.
fn ppm_row(cons: &[Cell], c: f64) -> Vec<Cell> {
    uniform(cons, c, SubcellRemap::Ppm)
}

/// The row-uniform motion of one row by s cells with `subcell_remap = "spectral"`:
/// each Fourier mode k of the row's cells (|k| < N/2) times e^{−2πi k s/N}, the
/// Nyquist mode k = N/2 removed; Σ and each momentum Σq alike. The textbook discrete
/// Fourier transform, O(N²), its roots e^{−2πi m/N} from one table.
pub(super) fn fft_shift(cons: &[Cell], s: f64) -> Vec<Cell> {
    use std::f64::consts::TAU;
    let n = cons.len();
    let roots: Vec<(f64, f64)> = (0..n)
        .map(|m| {
            let a = -TAU * m as f64 / n as f64;
            (a.cos(), a.sin())
        })
        .collect();
    let val = |i: usize, k: usize| if k == 0 { cons[i].s } else { cons[i].q[k - 1] };
    let mut out = vec![
        Cell {
            s: 0.0,
            q: [0.0; 4]
        };
        n
    ];
    for k in 0..5 {
        let spectrum: Vec<(f64, f64)> = (0..n)
            .map(|f| {
                (0..n).fold((0.0, 0.0), |(re, im), i| {
                    let (c, si) = roots[(f * i) % n];
                    (re + val(i, k) * c, im + val(i, k) * si)
                })
            })
            .collect();
        // each mode's phase after the shift, e^{2πi f (i − s)/N} = e^{2πi f i/N} e^{−2πi f s/N}
        let turned: Vec<(usize, f64, f64)> = spectrum
            .iter()
            .enumerate()
            .filter(|(f, _)| 2 * f != n)
            .map(|(f, &(re, im))| {
                let signed = if 2 * f > n {
                    f as f64 - n as f64
                } else {
                    f as f64
                };
                let a = -TAU * signed * s / n as f64;
                let (c, si) = (a.cos(), a.sin());
                (f, re * c - im * si, re * si + im * c)
            })
            .collect();
        for (i, cell) in out.iter_mut().enumerate() {
            let mut y = 0.0;
            for &(f, re, im) in &turned {
                // e^{+2πi f i/N} is the conjugate of the table's root
                let (c, si) = roots[(f * i) % n];
                y += re * c + im * si;
            }
            let y = y / n as f64;
            if k == 0 {
                cell.s = y;
            } else {
                cell.q[k - 1] = y;
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The fallback leaves a resolved row to the exact shift, bit for bit, and keeps a
    /// gap edge positive: a row with a step of 10⁴ between two plateaus (a deep gap's
    /// edge, 1 cell wide) shifted by 0.37 of a cell 50 times. The exact shift rings
    /// below zero there (Gibbs); with the fallback every cell stays above zero, the
    /// mass and each momentum are held to 1e-12, and a uniform q stays uniform.
    #[test]
    fn spectral_shift_is_exact_where_resolved_and_positive_at_a_gap_edge() {
        let n = 64;
        let smooth: Vec<Cell> = (0..n)
            .map(|i| {
                let s = 1.0 + 0.3 * (std::f64::consts::TAU * i as f64 / 16.0).sin();
                Cell {
                    s,
                    q: [0.25 * s, -0.5 * s, 0.1 * s, 0.3 * s],
                }
            })
            .collect();
        let (kept, faces) = spectral_shift(&smooth, 0.37);
        assert_eq!(faces, 0);
        let exact = fft_shift(&smooth, 0.37);
        for (a, b) in kept.iter().zip(&exact) {
            assert_eq!(
                (a.s, a.q),
                (b.s, b.q),
                "a resolved row is the exact shift's"
            );
        }
        let gap: Vec<Cell> = (0..n)
            .map(|i| {
                let s = if (16..48).contains(&i) { 1e-4 } else { 1.0 };
                Cell {
                    s,
                    q: [0.25 * s, -0.5 * s, 0.1 * s, 0.3 * s],
                }
            })
            .collect();
        let (mut row, mut raw) = (gap.clone(), gap.clone());
        let mut acted = 0;
        for _ in 0..50 {
            let (r, f) = spectral_shift(&row, 0.37);
            row = r;
            acted += f;
            raw = fft_shift(&raw, 0.37);
        }
        let raw_min = raw.iter().map(|e| e.s).fold(f64::MAX, f64::min);
        let min = row.iter().map(|e| e.s).fold(f64::MAX, f64::min);
        println!(
            "gap edge: exact shift min Σ {raw_min:.2e}, with the fallback {min:.2e}, {acted} faces moved by it"
        );
        assert!(
            raw_min < 0.0,
            "the exact shift should ring below zero: {raw_min:e}"
        );
        assert!(min > 0.0, "the shift with its fallback went to {min:e}");
        assert!(acted > 0);
        let total = |r: &[Cell], k: usize| -> f64 {
            r.iter()
                .map(|e| if k == 0 { e.s } else { e.q[k - 1] })
                .sum()
        };
        for k in 0..5 {
            let (a, b) = (total(&gap, k), total(&row, k));
            assert!((a - b).abs() < 1e-12 * a.abs(), "field {k}: {a} → {b}");
        }
        for e in &row {
            assert!(
                (e.q[0] - 0.25 * e.s).abs() < 1e-12 * e.s.max(1e-4),
                "q not uniform"
            );
        }
    }

    /// The spectral shift is a group: a row moved by a, then by b, is the row moved by
    /// a + b (to 1e-12: each O(N²) transform rounds), whatever the fractions, so the
    /// steps a planet takes over the grid leave no trace. It conserves each row's
    /// mass, keeps a uniform q uniform, moves a whole cell exactly, and carries the
    /// 10-cell wave of `weno_remap_keeps_a_wave_whatever_the_fraction` 20 cells in
    /// fractions of 0.167 or 0.042 to where it should be, to 1e-10 (PPM and WENO lose
    /// part of it on the way).
    #[test]
    fn spectral_shifts_compose_conserve_and_keep_a_wave() {
        let n = 64;
        let row: Vec<Cell> = (0..n)
            .map(|i| {
                let s = 1.0 + (-((i as f64 - 20.0) / 1.5).powi(2)).exp();
                Cell {
                    s,
                    q: [0.25 * s, -0.5 * s, 0.1 * s, 0.3 * s],
                }
            })
            .collect();
        let max_diff = |x: &[Cell], y: &[Cell]| {
            x.iter()
                .zip(y)
                .map(|(a, b)| (a.s - b.s).abs().max((a.q[3] - b.q[3]).abs()))
                .fold(0.0, f64::max)
        };
        let once = fft_shift(&row, 0.7 + 0.45);
        let twice = fft_shift(&fft_shift(&row, 0.7), 0.45);
        assert!(
            max_diff(&once, &twice) < 1e-12,
            "{}",
            max_diff(&once, &twice)
        );
        let (m0, m1): (f64, f64) = (
            row.iter().map(|e| e.s).sum(),
            once.iter().map(|e| e.s).sum(),
        );
        assert!((m1 - m0).abs() < 1e-12 * m0, "mass {m0} → {m1}");
        for e in &once {
            assert!((e.q[0] - 0.25 * e.s).abs() < 1e-12, "q not uniform");
        }
        // a whole cell: the row re-indexed, less its Nyquist mode a (−1)^i
        let one = fft_shift(&row, 1.0);
        let alt = |i: usize| if i.is_multiple_of(2) { 1.0 } else { -1.0 };
        let a = |k: usize| {
            (0..n)
                .map(|i| alt(i) * if k == 0 { row[i].s } else { row[i].q[k - 1] })
                .sum::<f64>()
                / n as f64
        };
        let (a0, a4) = (a(0), a(4));
        let moved: Vec<Cell> = (0..n)
            .map(|i| {
                let e = row[(i + n - 1) % n];
                let mut q = e.q;
                q[3] += a4 * alt(i);
                Cell {
                    s: e.s + a0 * alt(i),
                    q,
                }
            })
            .collect();
        assert!(max_diff(&one, &moved) < 1e-12, "{}", max_diff(&one, &moved));
        let kept = |c: f64| {
            let (len, dist, m) = (10.0, 20.0, 60);
            let k = std::f64::consts::TAU / len;
            let wave = |x: f64| 0.1 * ((k * x).cos() - (k * (x + 1.0)).cos()) / k;
            let mut r: Vec<Cell> = (0..m)
                .map(|i| {
                    let s = 1.0 + wave(i as f64);
                    Cell { s, q: [s; 4] }
                })
                .collect();
            let steps = (dist / c).round() as usize;
            for _ in 0..steps {
                r = fft_shift(&r, c);
            }
            let moved = steps as f64 * c;
            (0..m)
                .map(|i| (r[i].s - 1.0 - wave(i as f64 - moved)).abs())
                .fold(0.0, f64::max)
        };
        for c in [0.167, 0.042] {
            assert!(kept(c) < 1e-10, "c = {c}: off by {}", kept(c));
        }
    }
}
