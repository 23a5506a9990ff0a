//! The transport step (`shaders/transport.wgsl`): radial, then azimuthal in three
//! stages (the residual with van Leer, the row-uniform fraction with PPM or WENO, the
//! whole-cell shift).

use super::common::{ppm_mean, ppm_slope, van_leer, Mesh};
use super::source::Sourced;
use super::spectral_shift::spectral_shift;
use crate::config::{Config, SubcellRemap};
use crate::hydro::kernels::WENO_EPS;
use crate::hydro::profiles::ell0_slope;
use crate::hydro::spectral_shift::spectral_rows;
use crate::hydro::terms::Terms;

/// Σ and the four specific quantities carried with it: v_r at the inner and outer
/// face, δℓ = r δv at the left and right face.
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct Cell {
    pub(super) s: f64,
    pub(super) q: [f64; 4],
}

impl Cell {
    pub(super) fn momenta(&self) -> [f64; 4] {
        self.q.map(|q| q * self.s)
    }
}

/// What crosses radial face jf of column i in a step (`Crossed`, at `jf·nφ + i`; face 0
/// and the walls carry nothing), per unit Δφ: the mass v Σ_f Δt r_f, and that times
/// each carried quantity, v_r⁻, v_r⁺ and the whole ℓ = ℓ0 + δℓ at the left and right
/// face (not δℓ: ℓ0 is the same on both sides of the face, ℓ0(r_j) is not). Row j
/// gains ±crossed/(r_j Δr) of it, with ℓ0(r_j) taken off the angular momenta.
pub(super) type Crossed = [f64; 5];

/// The radial step: Σ and Σq through the inner and outer faces with van Leer's
/// upwind, time-centred face values (zero slopes next to the walls); ℓ0 = r v_φ0 is
/// interpolated exactly, so only δℓ is reconstructed (`radial_face`, `radial_row`).
/// Also returns what crossed each face (`Crossed`).
fn radial(m: &Mesh, sourced: &Sourced, dt: f64) -> (Vec<Cell>, Vec<Crossed>) {
    let (nr, nphi) = (m.nr(), m.g.nphi as i64);
    let dr = m.g.dr;
    let vr = |j: i64, i: i64| {
        if j <= 0 || j >= nr {
            0.0
        } else {
            sourced.vr[m.at(j, i)]
        }
    };
    let cell = |j: i64, i: i64| Cell {
        s: sourced.sigma[m.at(j, i)],
        q: [
            vr(j, i),
            vr(j + 1, i),
            m.rc(j) * sourced.dv[m.at(j, i)],
            m.rc(j) * sourced.dv[m.at(j, i + 1)],
        ],
    };
    let slopes = |j: i64, i: i64| -> Cell {
        if j <= 0 || j >= nr - 1 {
            return Cell::default();
        }
        let (a, b, c) = (cell(j - 1, i), cell(j, i), cell(j + 1, i));
        Cell {
            s: van_leer(a.s, b.s, c.s),
            q: [0, 1, 2, 3].map(|k| van_leer(a.q[k], b.q[k], c.q[k])),
        }
    };
    let ell0 = |j: i64| m.disc.ell0(m.rc(j));
    let mut out = Vec::with_capacity((nr * nphi) as usize);
    let mut crossed = vec![[0.0; 5]; (nr * nphi) as usize];
    for j in 0..nr {
        let r = m.rc(j);
        for i in 0..nphi {
            let here = cell(j, i);
            let mut mass = here.s;
            let mut mq = here.momenta();
            // face jf between rows jf − 1 and jf, carrying `sign` × its flux into row j
            let mut face = |jf: i64, sign: f64| {
                let v = vr(jf, i);
                let pos = v > 0.0;
                let up = if pos { jf - 1 } else { jf };
                let frac = if pos {
                    0.5 * (1.0 - v * dt / dr)
                } else {
                    -0.5 * (1.0 + v * dt / dr)
                };
                let (cu, su) = (cell(up, i), slopes(up, i));
                // ℓ0 at the face relative to ℓ0 of row j
                let l0 = frac * dr * ell0_slope(&m.disc, m.rc(up)) + ell0(up) - ell0(j);
                let sf = cu.s + frac * su.s;
                let mut qf = [0, 1, 2, 3].map(|k| cu.q[k] + frac * su.q[k]);
                qf[2] += l0;
                qf[3] += l0;
                let amount = v * sf * dt * m.rf(jf);
                let flux = sign * amount / (r * dr);
                mass += flux;
                for k in 0..4 {
                    mq[k] += flux * qf[k];
                }
                if sign > 0.0 {
                    let l = ell0(j);
                    crossed[m.at(jf, i)] = [
                        amount,
                        amount * qf[0],
                        amount * qf[1],
                        amount * (qf[2] + l),
                        amount * (qf[3] + l),
                    ];
                }
            };
            if j > 0 {
                face(j, 1.0);
            }
            if j + 1 < nr {
                face(j + 1, -1.0);
            }
            out.push(Cell {
                s: mass,
                q: mq.map(|x| x / mass),
            });
        }
    }
    (out, crossed)
}

/// The row-uniform part of row j's azimuthal motion (Masset 2000, FARGO3D's
/// ComputeResidual): u_j = v_φ0 − Ω_f r + ⟨δv*⟩_j as n_j whole cells and a fraction c_j,
/// and the residual offset vres added to δv* on each face.
fn row_motion(m: &Mesh, sourced: &Sourced, j: i64, dt: f64) -> (i64, f64, f64) {
    let nphi = m.g.nphi;
    let r = m.rc(j);
    let v0 = m.disc.vphi(r) - m.cfg.numerics.frame_rotation * r;
    let mean = (0..nphi as i64)
        .map(|i| sourced.dv[m.at(j, i)])
        .sum::<f64>()
        / nphi as f64;
    let u = if m.cfg.numerics.orbital_advection {
        v0 + mean
    } else {
        0.0
    };
    let nt = u * dt / (r * m.g.dphi);
    let n = (nt + 0.5).floor();
    (n as i64, nt - n, v0 - u)
}

/// Stage 1 of the azimuthal step on one row: the residual velocity (δv* on each face
/// plus `vres`) with van Leer, as the radial step (`residual_face`). Returns (Σ, Σq)
/// per cell.
fn residual(cells: &[Cell], dv: &[f64], vres: f64, dt_rdphi: f64) -> Vec<Cell> {
    let n = cells.len() as i64;
    let at = |i: i64| cells[i.rem_euclid(n) as usize];
    let slope = |i: i64| {
        let (a, b, c) = (at(i - 1), at(i), at(i + 1));
        Cell {
            s: van_leer(a.s, b.s, c.s),
            q: [0, 1, 2, 3].map(|k| van_leer(a.q[k], b.q[k], c.q[k])),
        }
    };
    // flux through the left face of cell i
    let flux = |i: i64| -> (f64, [f64; 4]) {
        let cour = (dv[i.rem_euclid(n) as usize] + vres) * dt_rdphi;
        let pos = cour > 0.0;
        let up = if pos { i - 1 } else { i };
        let frac = if pos {
            0.5 * (1.0 - cour)
        } else {
            -0.5 * (1.0 + cour)
        };
        let (c, s) = (at(up), slope(up));
        let fm = cour * (c.s + frac * s.s);
        (fm, [0, 1, 2, 3].map(|k| fm * (c.q[k] + frac * s.q[k])))
    };
    (0..n)
        .map(|i| {
            let (fl, gl) = flux(i);
            let (fr, gr) = flux(i + 1);
            let c = at(i);
            let mq = c.momenta();
            Cell {
                s: c.s + fl - fr,
                q: [0, 1, 2, 3].map(|k| mq[k] + gl[k] - gr[k]),
            }
        })
        .collect()
}

/// The fifth-order semi-Lagrangian WENO mean (Qiu & Christlieb 2010) of the upwind
/// cell v[2] over the fraction y = |c| at the face it shares with v[3]: the three
/// quadratics through v[0..3], v[1..4], v[2..5], each integrated over the fraction,
/// blended with WENO-Z weights around the linear weights γ_k(y) that make the blend
/// the fraction's mean of the quartic through all five.
fn weno_mean(v: [f64; 5], y: f64) -> f64 {
    let gamma = [
        (1.0 + y) * (2.0 + y) / 20.0,
        (3.0 - y) * (2.0 + y) / 10.0,
        (2.0 - y) * (3.0 - y) / 20.0,
    ];
    // Each quadratic as v[2] + b ξ + d (ξ² − 1/12), ξ ∈ [−½, ½] across the cell.
    let quad = |u: [f64; 3], k: usize| -> (f64, f64) {
        let [a, m, z] = u;
        let d = 0.5 * (a - 2.0 * m + z);
        let b = match k {
            0 => 0.5 * (a - 4.0 * m + 3.0 * z),
            1 => 0.5 * (z - a),
            _ => 0.5 * (4.0 * m - 3.0 * a - z),
        };
        (b, d)
    };
    let bd = [
        quad([v[0], v[1], v[2]], 0),
        quad([v[1], v[2], v[3]], 1),
        quad([v[2], v[3], v[4]], 2),
    ];
    // Jiang & Shu's smoothness indicator of each.
    let beta = bd.map(|(b, d)| b * b + 13.0 / 3.0 * d * d);
    let tau = (beta[0] - beta[2]).abs();
    let alpha = [0, 1, 2].map(|k| gamma[k] * (1.0 + tau / (beta[k] + f64::from(WENO_EPS))));
    let total: f64 = alpha.iter().sum();
    let omega = alpha.map(|a| a / total);
    // Over ξ ∈ [½ − y, ½]: the mean of ξ and of ξ² − 1/12.
    let (p1, p2) = (0.5 * (1.0 - y), 1.0 / 6.0 - 0.5 * y + y * y / 3.0);
    v[2] + (0..3)
        .map(|k| omega[k] * (bd[k].0 * p1 + bd[k].1 * p2))
        .sum::<f64>()
}

/// Stage 2 on one row: the row-uniform fraction c with the configured remap, of Σ and
/// of each momentum Σq alike (`uniform_face`, and PPM's inline in `transport_row`).
/// Input and output are (Σ, Σq) per cell.
pub(super) fn uniform(cons: &[Cell], c: f64, remap: SubcellRemap) -> Vec<Cell> {
    let n = cons.len() as i64;
    // component k = 0 is Σ, 1..=4 the momenta
    let val = |i: i64, k: usize| {
        let e = cons[i.rem_euclid(n) as usize];
        if k == 0 {
            e.s
        } else {
            e.q[k - 1]
        }
    };
    let slope = |i: i64, k: usize| ppm_slope(val(i - 1, k), val(i, k), val(i + 1, k));
    let iface = |i: i64, k: usize| {
        0.5 * (val(i, k) + val(i + 1, k)) - (slope(i + 1, k) - slope(i, k)) / 6.0
    };
    // The upwind cell's mean over the fraction at the right face of cell i: PPM's
    // parabola, or WENO's reconstruction from its neighbours numbered from the face
    // inwards.
    let upwind_mean = |i: i64, k: usize| match remap {
        SubcellRemap::Ppm => {
            let up = if c > 0.0 { i } else { i + 1 };
            ppm_mean(val(up, k), iface(up - 1, k), iface(up, k), c)
        }
        SubcellRemap::Weno => {
            let (up, dir) = if c > 0.0 { (i, 1) } else { (i + 1, -1) };
            weno_mean([-2, -1, 0, 1, 2].map(|o| val(up + dir * o, k)), c.abs())
        }
        SubcellRemap::Spectral => unreachable!("the spectral remap is `spectral_shift`"),
    };
    let flux = |i: i64| -> [f64; 5] { [0, 1, 2, 3, 4].map(|k| c * upwind_mean(i, k)) };
    (0..n)
        .map(|i| {
            let (fl, fr) = (flux(i - 1), flux(i));
            let e = cons[i as usize];
            Cell {
                s: e.s - fr[0] + fl[0],
                q: [0, 1, 2, 3].map(|k| e.q[k] - fr[k + 1] + fl[k + 1]),
            }
        })
        .collect()
}

/// The transport step: radial, then azimuthal in three stages (residual with van
/// Leer, uniform fraction with PPM or semi-Lagrangian WENO, whole-cell shift).
/// Returns the five conservative planes.
pub fn transport(cfg: &Config, sourced: &Sourced, dt: f64, terms: Terms) -> Vec<f64> {
    transported(cfg, sourced, dt, terms).planes
}

/// A transport step's result, and what the multirate step needs of it.
pub(super) struct Transported {
    /// The five conservative planes.
    pub(super) planes: Vec<f64>,
    /// What crossed each radial face (`Crossed`).
    pub(super) crossed: Vec<Crossed>,
    /// Each row's uniform motion s_j = n_j + c_j in cells: what was at column i after
    /// the radial stage is at about i + s_j.
    pub(super) motion: Vec<f64>,
}

/// `transport`, keeping what crossed the radial faces and each row's motion.
pub(super) fn transported(cfg: &Config, sourced: &Sourced, dt: f64, terms: Terms) -> Transported {
    let m = Mesh::new(cfg);
    let (nr, nphi) = (m.g.nr, m.g.nphi);
    let (cells, crossed) = if terms.has(Terms::RADIAL) {
        radial(&m, sourced, dt)
    } else {
        radial(&m, sourced, 0.0)
    };
    let n = nr * nphi;
    let mut out = vec![0.0; 5 * n];
    let mut motion = vec![0.0; nr];
    let spectral = spectral_rows(cfg);
    for j in 0..nr {
        let row = &cells[j * nphi..(j + 1) * nphi];
        let dv = &sourced.dv[j * nphi..(j + 1) * nphi];
        let (shift, c, vres) = if terms.has(Terms::AZIMUTHAL) {
            row_motion(&m, sourced, j as i64, dt)
        } else {
            (0, 0.0, 0.0)
        };
        let dt_az = if terms.has(Terms::AZIMUTHAL) { dt } else { 0.0 };
        let stage1 = residual(row, dv, vres, dt_az / (m.rc(j as i64) * m.g.dphi));
        let numerics = &m.cfg.numerics;
        let (stage2, shift) = match numerics.subcell_remap {
            SubcellRemap::Spectral if !spectral[j] => {
                (uniform(&stage1, c, SubcellRemap::Ppm), shift)
            }
            SubcellRemap::Spectral if numerics.spectral_shift() => {
                (spectral_shift(&stage1, c).0, shift)
            }
            SubcellRemap::Spectral => (stage1, 0),
            remap => (uniform(&stage1, c, remap), shift),
        };
        // (without orbital advection the row's motion is 0: n_j = c_j = 0)
        motion[j] = shift as f64 + c;
        for (i, e) in stage2.iter().enumerate() {
            let dest = j * nphi + (i as i64 + shift).rem_euclid(nphi as i64) as usize;
            out[dest] = e.s;
            for k in 0..4 {
                out[dest + (k + 1) * n] = e.q[k];
            }
        }
    }
    Transported {
        planes: out,
        crossed,
        motion,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A wave of `len` cells (amplitude 0.1 on 1) carried `dist` cells by `n` remaps of
    /// the fraction dist/n: the amplitude kept, from the wave's Fourier coefficient.
    fn kept(remap: SubcellRemap, len: f64, dist: f64, c: f64) -> f64 {
        let n = 200;
        let k = std::f64::consts::TAU / len;
        let mut row: Vec<Cell> = (0..n)
            .map(|i| {
                // the cell mean of 1 + 0.1 sin(k x) over [i, i + 1]
                let x = i as f64;
                let s = 1.0 + 0.1 * ((k * x).cos() - (k * (x + 1.0)).cos()) / k;
                Cell { s, q: [s; 4] }
            })
            .collect();
        for _ in 0..(dist / c).round() as usize {
            row = uniform(&row, c, remap);
        }
        let (mut re, mut im) = (0.0, 0.0);
        for (i, e) in row.iter().enumerate() {
            let x = i as f64 + 0.5 - dist;
            re += (e.s - 1.0) * (k * x).sin();
            im += (e.s - 1.0) * (k * x).cos();
        }
        // a cell mean of sin has the amplitude sinc(k/2) of the point value
        let sinc = (k / 2.0).sin() / (k / 2.0);
        (re * re + im * im).sqrt() / (0.1 * sinc * n as f64 / 2.0)
    }

    /// The remaps on a smooth wave of 10 cells (a planet's wake at H = 2.5 cells)
    /// carried 50 cells in fractions of 0.167 and 0.042 (CFL 0.44 and 0.11 for planet
    /// A drifting at Ω_f = 1, 192×320): PPM keeps 62% and 57% (its limiter clips
    /// every extremum in every remap, so more remaps lose more); WENO keeps 95%
    /// whatever the fraction, within 0.5%.
    #[test]
    fn weno_remap_keeps_a_wave_whatever_the_fraction() {
        let ppm = [0.167, 0.042].map(|c| kept(SubcellRemap::Ppm, 10.0, 50.0, c));
        let weno = [0.167, 0.042].map(|c| kept(SubcellRemap::Weno, 10.0, 50.0, c));
        println!("PPM {ppm:?} WENO {weno:?}");
        assert!(weno.iter().all(|&a| a > 0.93 && a < 1.0), "WENO {weno:?}");
        assert!((weno[0] - weno[1]).abs() < 0.005, "WENO {weno:?}");
        assert!(ppm.iter().all(|&a| a < 0.65), "PPM {ppm:?}");
        assert!(ppm[0] - ppm[1] > 0.03, "PPM {ppm:?}");
    }

    /// Both remaps conserve each row's mass to round-off and move a uniform row not at
    /// all, for either sign of the fraction.
    #[test]
    fn remaps_conserve_and_keep_a_uniform_row() {
        for remap in [SubcellRemap::Ppm, SubcellRemap::Weno] {
            for c in [0.3, -0.45] {
                let row: Vec<Cell> = (0..64)
                    .map(|i| {
                        let s = 1.0 + (-((i as f64 - 20.0) / 2.0).powi(2)).exp();
                        Cell {
                            s,
                            q: [s * 0.25; 4],
                        }
                    })
                    .collect();
                let out = uniform(&row, c, remap);
                let (m0, m1): (f64, f64) =
                    (row.iter().map(|e| e.s).sum(), out.iter().map(|e| e.s).sum());
                assert!(
                    (m1 - m0).abs() < 1e-13 * m0,
                    "{remap:?} c = {c}: mass {m0} → {m1}"
                );
                // q uniform (0.25): the momenta stay 0.25 Σ
                for e in &out {
                    assert!((e.q[0] - 0.25 * e.s).abs() < 1e-14, "{remap:?} c = {c}");
                }
                let flat = uniform(
                    &vec![
                        Cell {
                            s: 2.0,
                            q: [1.0; 4]
                        };
                        16
                    ],
                    c,
                    remap,
                );
                assert!(
                    flat.iter().all(|e| (e.s - 2.0).abs() < 1e-15),
                    "{remap:?} c = {c}"
                );
            }
        }
    }
}
