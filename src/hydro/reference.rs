//! One whole hydro step as the textbook per-cell loops, in f64: the specification of
//! the `source` and `transport` kernels (`shaders/source.wgsl`,
//! `shaders/transport.wgsl`), written to be read, not to be fast — no marching, no
//! packing, no rows sharing work. Each physical term is one function, switched on or
//! off by [`Terms`] as the kernels' are, so that a test comparing one GPU step with
//! this one names the term that differs.
//!
//! Layout (docs/physics.md): one member, cell `j*nphi + i`; Σ at cell centres, v_r on the
//! inner radial face of its cell, δv = v_φ − v_φ0(r_j) on the left azimuthal face; the
//! state between steps is conservative, five planes Σ, Σv_r⁻, Σv_r⁺, Σδℓ⁻, Σδℓ⁺ (the
//! momenta at a cell's two faces, δℓ = r δv), as FARGO3D's.

use super::kernels::{SHIFT_FLOOR, WENO_EPS};
use super::profiles::{damping_rate, ell0_slope, Disc, Radii};
use super::terms::Terms;
use super::BodyStep;
use crate::config::{Boundary, Config, SubcellRemap};
use glam::DVec2;

/// The fields after the source step: Σ*, v_r* (inner faces), δv* (left faces).
#[derive(Debug, Clone)]
pub struct Sourced {
    pub sigma: Vec<f64>,
    pub vr: Vec<f64>,
    pub dv: Vec<f64>,
}

/// The grid and disc of one member, and the ghost rows' rules.
struct Mesh<'a> {
    cfg: &'a Config,
    g: Radii,
    disc: Disc,
    /// Σ of the ghost row inside r_min over Σ of row 0, and outside r_max over row nr − 1.
    ghost: (f64, f64),
}

impl<'a> Mesh<'a> {
    fn new(cfg: &'a Config) -> Mesh<'a> {
        let g = Radii::of(cfg);
        let disc = Disc::of(cfg);
        let nr = g.nr as i64;
        let ghost = match cfg.numerics.boundary {
            // the initial power law, extrapolated (FARGO3D's fargo setup)
            Boundary::Fargo => (
                disc.sigma(g.centre(-1)) / disc.sigma(g.centre(0)),
                disc.sigma(g.centre(nr)) / disc.sigma(g.centre(nr - 1)),
            ),
            Boundary::Closed => (1.0, 1.0),
        };
        Mesh {
            cfg,
            g,
            disc,
            ghost,
        }
    }
    fn nr(&self) -> i64 {
        self.g.nr as i64
    }
    fn at(&self, j: i64, i: i64) -> usize {
        let n = self.g.nphi as i64;
        (j * n + i.rem_euclid(n)) as usize
    }
    fn rc(&self, j: i64) -> f64 {
        self.g.centre(j)
    }
    fn rf(&self, j: i64) -> f64 {
        self.g.face(j)
    }
    fn omega0(&self, r: f64) -> f64 {
        self.disc.vphi(r) / r
    }
}

/// The primitive fields at the start of the step, with the ghost rows' values.
struct Prim<'m, 'a> {
    m: &'m Mesh<'a>,
    sigma: Vec<f64>,
    vr: Vec<f64>,
    dv: Vec<f64>,
}

impl Prim<'_, '_> {
    /// Σ, with the ghost rows j = −1 and j = nr.
    fn s(&self, j: i64, i: i64) -> f64 {
        let nr = self.m.nr();
        if j < 0 {
            self.sigma[self.m.at(0, i)] * self.m.ghost.0
        } else if j >= nr {
            self.sigma[self.m.at(nr - 1, i)] * self.m.ghost.1
        } else {
            self.sigma[self.m.at(j, i)]
        }
    }
    /// v_r on the inner face of row j: 0 on the walls (reflecting).
    fn vr(&self, j: i64, i: i64) -> f64 {
        if j <= 0 || j >= self.m.nr() {
            0.0
        } else {
            self.vr[self.m.at(j, i)]
        }
    }
    /// δv on the left face of cell (j, i): 0 in the ghost rows (the initial rotation).
    fn dv(&self, j: i64, i: i64) -> f64 {
        if j < 0 || j >= self.m.nr() {
            0.0
        } else {
            self.dv[self.m.at(j, i)]
        }
    }
}

/// Face velocities from the momenta: the mass-weighted mean of the two cells that
/// share a face (Benítez-Llambay & Masset 2016 §3.4).
fn face_velocities<'m, 'a>(m: &'m Mesh<'a>, cons: &[f64]) -> Prim<'m, 'a> {
    let n = m.g.nr * m.g.nphi;
    let (s, vrm, vrp, lm, lp) = (
        &cons[..n],
        &cons[n..2 * n],
        &cons[2 * n..3 * n],
        &cons[3 * n..4 * n],
        &cons[4 * n..],
    );
    let mut vr = vec![0.0; n];
    let mut dv = vec![0.0; n];
    for j in 0..m.nr() {
        for i in 0..m.g.nphi as i64 {
            let c = m.at(j, i);
            if j > 0 {
                let b = m.at(j - 1, i);
                vr[c] = (vrp[b] + vrm[c]) / (s[b] + s[c]);
            }
            let l = m.at(j, i - 1);
            dv[c] = (lp[l] + lm[c]) / (m.rc(j) * (s[l] + s[c]));
        }
    }
    Prim {
        m,
        sigma: s.to_vec(),
        vr,
        dv,
    }
}

/// Centre stresses of cell (j, i): (τ_rr, τ_φφ) of the viscous stress tensor
/// (FARGO3D's visctensor_cyl) and the artificial pressures (q_r, q_φ) of von
/// Neumann–Richtmyer, q = C² Σ (Δv)² where the flow converges.
fn centre_stress(p: &Prim, j: i64, i: i64) -> [f64; 4] {
    let m = p.m;
    let (dr, dphi) = (m.g.dr, m.g.dphi);
    let rc = m.rc(j);
    let (rin, rout) = (rc - 0.5 * dr, rc + 0.5 * dr);
    let s = p.s(j, i);
    let nu = m.disc.nu(rc);
    let (vin, vout) = (p.vr(j, i), p.vr(j + 1, i));
    let (dvi, dvo) = (p.dv(j, i), p.dv(j, i + 1));
    let dvr = vout - vin;
    let dvp = dvo - dvi;
    let div = (rout * vout - rin * vin) / (rc * dr) + dvp / (rc * dphi);
    let trr = 2.0 * s * nu * (dvr / dr - div / 3.0);
    let tpp = 2.0 * s * nu * (dvp / (rc * dphi) + 0.5 * (vin + vout) / rc - div / 3.0);
    let c2 = m.cfg.numerics.artificial_viscosity.powi(2);
    let qr = c2 * s * dvr.min(0.0).powi(2);
    let qp = c2 * s * dvp.min(0.0).powi(2);
    [trr, tpp, qr, qp]
}

/// τ_rφ at the corner (r_{J−1/2}, φ_{i−1/2}): ν Σ̄ (r ∂(v_φ/r)/∂r + ∂v_r/(r ∂φ)), Σ̄
/// the mean of the four cells around it.
fn corner_stress(p: &Prim, jf: i64, i: i64) -> f64 {
    let m = p.m;
    let (dr, dphi) = (m.g.dr, m.g.dphi);
    let rf = m.rf(jf);
    let (rup, rdn) = (m.rc(jf), m.rc(jf - 1));
    let s4 = p.s(jf, i) + p.s(jf - 1, i) + p.s(jf, i - 1) + p.s(jf - 1, i - 1);
    let shear0 = rf * (m.omega0(rup) - m.omega0(rdn)) / dr;
    let shear = shear0 + rf * (p.dv(jf, i) / rup - p.dv(jf - 1, i) / rdn) / dr;
    m.disc.nu(rf) * 0.25 * s4 * (shear + (p.vr(jf, i) - p.vr(jf, i - 1)) / (rf * dphi))
}

/// The planets' acceleration on the v_r face and on the δv face of cell (j, i):
/// finite differences of their softened potentials at cell centres (as FARGO3D), with
/// each body where it is at the step's start, plus the indirect term μ (r·r_p)/|r_p|³.
fn planets(p: &Prim, bodies: &[BodyStep], j: i64, i: i64) -> (f64, f64) {
    let m = p.m;
    let (dr, dphi) = (m.g.dr, m.g.dphi);
    let phi_c = m.g.phi(i.rem_euclid(m.g.nphi as i64) as usize);
    let phi_f = phi_c - 0.5 * dphi;
    let pot = |b: &BodyStep, jj: i64, ii: i64| {
        let (r, f) = (m.rc(jj), (ii as f64 + 0.5) * dphi);
        let d = r * DVec2::from_angle(f) - b.pos;
        -b.mu / (d.length_squared() + b.eps2).sqrt()
    };
    let (mut ar, mut ap) = (0.0, 0.0);
    for b in bodies.iter().filter(|b| b.mu > 0.0) {
        let here = pot(b, j, i);
        if j > 0 {
            ar -= (here - pot(b, j - 1, i)) / dr;
        }
        ap -= (here - pot(b, j, i - 1)) / (m.rc(j) * dphi);
        // a uniform acceleration −μ r_p/|r_p|³ on the radial and azimuthal unit vectors
        let g = -b.ind * b.pos;
        ar += g.dot(DVec2::from_angle(phi_c));
        ap += g.dot(DVec2::from_angle(phi_f).perp());
    }
    (ar, ap)
}

/// Curvature and the star's pull on the v_r face of cell (j, i): (v̄_φ0 + δv̄)²/r_f
/// − (Φ_*(r_j) − Φ_*(r_{j−1}))/Δr, δv̄ the mean of the four δv around the face.
fn rotation(p: &Prim, j: i64, i: i64) -> f64 {
    let m = p.m;
    let (rf, r, rm) = (m.rf(j), m.rc(j), m.rc(j - 1));
    let vbar0 = 0.5 * (m.disc.vphi(rm) + m.disc.vphi(r));
    let dbar = 0.25 * (p.dv(j, i) + p.dv(j, i + 1) + p.dv(j - 1, i) + p.dv(j - 1, i + 1));
    let star = -1.0 / (rm * r);
    vbar0 * vbar0 / rf + star + (2.0 * vbar0 * dbar + dbar * dbar) / rf
}

/// −∂P/∂r / Σ_f and −∂P/(r ∂φ) / Σ_f on the two faces of cell (j, i), P = c_s² Σ.
fn pressure(p: &Prim, j: i64, i: i64) -> (f64, f64) {
    let m = p.m;
    let (r, rm) = (m.rc(j), m.rc(j - 1));
    let (s, sjm, sim) = (p.s(j, i), p.s(j - 1, i), p.s(j, i - 1));
    let ar = -(m.disc.cs2(r) * s - m.disc.cs2(rm) * sjm) / m.g.dr * 2.0 / (s + sjm);
    let ap = -m.disc.cs2(r) * (s - sim) / (r * m.g.dphi) * 2.0 / (s + sim);
    (ar, ap)
}

/// The viscous stress's divergence on the two faces of cell (j, i), per unit face
/// density.
fn viscosity(p: &Prim, j: i64, i: i64) -> (f64, f64) {
    let m = p.m;
    let (dr, dphi) = (m.g.dr, m.g.dphi);
    let (rf, r, rm) = (m.rf(j), m.rc(j), m.rc(j - 1));
    let rout = r + 0.5 * dr;
    let (c, cm, cl) = (
        centre_stress(p, j, i),
        centre_stress(p, j - 1, i),
        centre_stress(p, j, i - 1),
    );
    let (s, sjm, sim) = (p.s(j, i), p.s(j - 1, i), p.s(j, i - 1));
    let ar = ((r * c[0] - rm * cm[0]) / (rf * dr)
        + (corner_stress(p, j, i + 1) - corner_stress(p, j, i)) / (rf * dphi)
        - 0.5 * (c[1] + cm[1]) / rf)
        * 2.0
        / (s + sjm);
    let ap = ((rout * rout * corner_stress(p, j + 1, i) - rf * rf * corner_stress(p, j, i))
        / (r * r * dr)
        + (c[1] - cl[1]) / (r * dphi))
        * 2.0
        / (s + sim);
    (ar, ap)
}

/// The artificial pressure's gradient on the two faces of cell (j, i).
fn artificial(p: &Prim, j: i64, i: i64) -> (f64, f64) {
    let m = p.m;
    let (c, cm, cl) = (
        centre_stress(p, j, i),
        centre_stress(p, j - 1, i),
        centre_stress(p, j, i - 1),
    );
    let (s, sjm, sim) = (p.s(j, i), p.s(j - 1, i), p.s(j, i - 1));
    let ar = -(c[2] - cm[2]) / m.g.dr * 2.0 / (s + sjm);
    let ap = -(c[3] - cl[3]) / (m.rc(j) * m.g.dphi) * 2.0 / (s + sim);
    (ar, ap)
}

/// The source step: every force on the velocities from the state at the start of the
/// step (unsplit), then the wave-killing zones' relaxation of Σ, v_r, δv toward
/// Σ0, 0, 0 with q ← q + (q0 − q) k/(1 + k), k = Δt/τ (de Val-Borro et al. 2006).
pub fn source(cfg: &Config, cons: &[f64], bodies: &[BodyStep], dt: f64, terms: Terms) -> Sourced {
    let m = Mesh::new(cfg);
    let p = face_velocities(&m, cons);
    let n = m.g.nr * m.g.nphi;
    let mut out = Sourced {
        sigma: vec![0.0; n],
        vr: vec![0.0; n],
        dv: vec![0.0; n],
    };
    for j in 0..m.nr() {
        let r = m.rc(j);
        let kd = dt * damping_rate(cfg, r) * terms.on(Terms::DAMPING);
        let damp = kd / (1.0 + kd);
        for i in 0..m.g.nphi as i64 {
            let c = m.at(j, i);
            let (pr, pp) = pressure(&p, j, i);
            let (gr, gp) = planets(&p, bodies, j, i);
            let (vr_, vp_) = viscosity(&p, j, i);
            let (qr, qp) = artificial(&p, j, i);
            let t = |x: Terms| terms.on(x);
            if j > 0 {
                let a = t(Terms::ROTATION) * rotation(&p, j, i)
                    + t(Terms::PRESSURE) * pr
                    + t(Terms::VISCOSITY) * vr_
                    + t(Terms::ARTIFICIAL) * qr
                    + t(Terms::PLANETS) * gr;
                let v = p.vr(j, i) + dt * a;
                out.vr[c] = v - v * damp;
            }
            let a = t(Terms::PRESSURE) * pp
                + t(Terms::VISCOSITY) * vp_
                + t(Terms::ARTIFICIAL) * qp
                + t(Terms::PLANETS) * gp;
            let v = p.dv(j, i) + dt * a;
            out.dv[c] = v - v * damp;
            let s = p.s(j, i);
            out.sigma[c] = s + (m.disc.sigma(r) - s) * damp;
        }
    }
    out
}

/// van Leer's harmonic slope from the three values around a cell.
fn van_leer(qm: f64, q: f64, qp: f64) -> f64 {
    let (a, b) = (q - qm, qp - q);
    if a * b <= 0.0 {
        0.0
    } else {
        2.0 * a * b / (a + b)
    }
}

/// Σ and the four specific quantities carried with it: v_r at the inner and outer
/// face, δℓ = r δv at the left and right face.
#[derive(Debug, Clone, Copy, Default)]
struct Cell {
    s: f64,
    q: [f64; 4],
}

impl Cell {
    fn momenta(&self) -> [f64; 4] {
        self.q.map(|q| q * self.s)
    }
}

/// The radial step: Σ and Σq through the inner and outer faces with van Leer's
/// upwind, time-centred face values (zero slopes next to the walls); ℓ0 = r v_φ0 is
/// interpolated exactly, so only δℓ is reconstructed.
fn radial(m: &Mesh, sourced: &Sourced, dt: f64) -> Vec<Cell> {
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
                let flux = sign * v * sf * dt * m.rf(jf) / (r * dr);
                mass += flux;
                for k in 0..4 {
                    mq[k] += flux * qf[k];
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
    out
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
/// plus `vres`) with van Leer, as the radial step. Returns (Σ, Σq) per cell.
fn residual(cells: &[Cell], w: &[f64], vres: f64, dt_rdphi: f64) -> Vec<Cell> {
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
        let cour = (w[i.rem_euclid(n) as usize] + vres) * dt_rdphi;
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

/// Colella & Woodward (1984): the monotonised slope (Eq. 1.8).
fn ppm_slope(qm: f64, q: f64, qp: f64) -> f64 {
    let (dl, dr) = (q - qm, qp - q);
    if dl * dr <= 0.0 {
        return 0.0;
    }
    let d = (0.5 * (qp - qm))
        .abs()
        .min(2.0 * dl.abs())
        .min(2.0 * dr.abs());
    d * (qp - qm).signum()
}

/// The limited parabola of a cell (mean q, interface values al, ar; Eq. 1.10) averaged
/// over the fraction |c| of the cell at its right edge (c > 0) or left edge (c < 0).
fn ppm_mean(q: f64, mut al: f64, mut ar: f64, c: f64) -> f64 {
    if (ar - q) * (q - al) <= 0.0 {
        al = q;
        ar = q;
    } else {
        let (da, mid) = (ar - al, q - 0.5 * (al + ar));
        if da * mid > da * da / 6.0 {
            al = 3.0 * q - 2.0 * ar;
        } else if -da * da / 6.0 > da * mid {
            ar = 3.0 * q - 2.0 * al;
        }
    }
    let (da, a6) = (ar - al, 6.0 * (q - 0.5 * (al + ar)));
    let y = c.abs();
    let k = 1.0 - 2.0 * y / 3.0;
    if c > 0.0 {
        ar - 0.5 * y * (da - k * a6)
    } else {
        al + 0.5 * y * (da + k * a6)
    }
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
/// of each momentum Σq alike. Input and output are (Σ, Σq) per cell.
fn uniform(cons: &[Cell], c: f64, remap: SubcellRemap) -> Vec<Cell> {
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

/// Stage 2 with `subcell_remap = "spectral"` on one row: the exact shift by the
/// fraction c (`spectral_shift`), unless that takes a cell below `SHIFT_FLOOR` of its
/// donor-cell value or, next to a jump in Σ, a velocity out of its neighbours' range;
/// then PPM (`uniform`) for this row (`needs_fallback` in spectral_shift.wgsl, where
/// the reasons are). Input and output are (Σ, Σq) per cell; also returns the faces
/// moved by the fallback (the row's, or none).
fn shift_or_fallback(cons: &[Cell], c: f64) -> (Vec<Cell>, usize) {
    let n = cons.len();
    let shifted = spectral_shift(cons, c);
    let at = |i: i64| &cons[i.rem_euclid(n as i64) as usize];
    let spec = |e: &Cell| e.q.map(|x| x / e.s);
    let low = |f: i64| c * at(if c > 0.0 { f - 1 } else { f }).s;
    let m_low = |i: i64| at(i).s - low(i + 1) + low(i);
    let needs = (0..n as i64).any(|i| {
        let q = &shifted[i as usize];
        let nb = [at(i - 1), at(i), at(i + 1)];
        let steep = nb.iter().map(|e| e.s).fold(0.0, f64::max)
            > 2.0 * nb.iter().map(|e| e.s).fold(f64::MAX, f64::min);
        let v = q.q.map(|x| x / q.s.max(SHIFT_FLOOR * m_low(i)));
        let out = (0..4).any(|k| {
            let vs = nb.map(|e| spec(e)[k]);
            let lo = vs.iter().cloned().fold(f64::MAX, f64::min);
            let hi = vs.iter().cloned().fold(f64::MIN, f64::max);
            let room = (hi - lo) + 1e-3 * lo.abs().max(hi.abs());
            v[k] < lo - room || v[k] > hi + room
        });
        q.s < SHIFT_FLOOR * m_low(i) || steep && out
    });
    if needs {
        (uniform(cons, c, SubcellRemap::Ppm), n)
    } else {
        (shifted, 0)
    }
}

/// The row-uniform motion of one row by s cells with `subcell_remap = "spectral"`:
/// each Fourier mode k of the row's cells (|k| < N/2) times e^{−2πi k s/N}, the
/// Nyquist mode k = N/2 removed; Σ and each momentum Σq alike. The textbook discrete
/// Fourier transform, O(N²).
fn spectral_shift(cons: &[Cell], s: f64) -> Vec<Cell> {
    use std::f64::consts::TAU;
    let n = cons.len();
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
                    let a = -TAU * (f * i) as f64 / n as f64;
                    (re + val(i, k) * a.cos(), im + val(i, k) * a.sin())
                })
            })
            .collect();
        for (i, cell) in out.iter_mut().enumerate() {
            let mut y = 0.0;
            for (f, &(re, im)) in spectrum.iter().enumerate() {
                if 2 * f == n {
                    continue;
                }
                let signed = if 2 * f > n {
                    f as f64 - n as f64
                } else {
                    f as f64
                };
                // the mode's value at cell i after the shift: X_f e^{2πi f (i − s)/N}
                let a = TAU * signed * (i as f64 - s) / n as f64;
                y += re * a.cos() - im * a.sin();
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

/// The transport step: radial, then azimuthal in three stages (residual with van
/// Leer, uniform fraction with PPM or semi-Lagrangian WENO, whole-cell shift).
/// Returns the five conservative planes.
pub fn transport(cfg: &Config, sourced: &Sourced, dt: f64, terms: Terms) -> Vec<f64> {
    let m = Mesh::new(cfg);
    let (nr, nphi) = (m.g.nr, m.g.nphi);
    let cells = if terms.has(Terms::RADIAL) {
        radial(&m, sourced, dt)
    } else {
        radial(&m, sourced, 0.0)
    };
    let n = nr * nphi;
    let mut out = vec![0.0; 5 * n];
    for j in 0..nr {
        let row = &cells[j * nphi..(j + 1) * nphi];
        let w = &sourced.dv[j * nphi..(j + 1) * nphi];
        let (shift, c, vres) = if terms.has(Terms::AZIMUTHAL) {
            row_motion(&m, sourced, j as i64, dt)
        } else {
            (0, 0.0, 0.0)
        };
        let dt_az = if terms.has(Terms::AZIMUTHAL) { dt } else { 0.0 };
        let stage1 = residual(row, w, vres, dt_az / (m.rc(j as i64) * m.g.dphi));
        let numerics = &m.cfg.numerics;
        let (stage2, shift) = match numerics.subcell_remap {
            SubcellRemap::Spectral if numerics.spectral_shift() => {
                (shift_or_fallback(&stage1, c).0, shift)
            }
            SubcellRemap::Spectral => (stage1, 0),
            remap => (uniform(&stage1, c, remap), shift),
        };
        for (i, e) in stage2.iter().enumerate() {
            let dest = j * nphi + (i as i64 + shift).rem_euclid(nphi as i64) as usize;
            out[dest] = e.s;
            for k in 0..4 {
                out[dest + (k + 1) * n] = e.q[k];
            }
        }
    }
    out
}

/// One whole step: source, then transport.
pub fn step(cfg: &Config, cons: &[f64], bodies: &[BodyStep], dt: f64, terms: Terms) -> Vec<f64> {
    let sourced = source(cfg, cons, bodies, dt, terms);
    transport(cfg, &sourced, dt, terms)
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

    /// The spectral shift is a group: a row moved by a, then by b, is the row moved by
    /// a + b (to 1e-12: each O(N²) transform rounds), whatever the fractions, so the
    /// steps a planet takes over the grid leave no trace. It conserves each row's
    /// mass, keeps a uniform q uniform, moves a whole cell exactly, and carries the
    /// 10-cell wave of `weno_remap_keeps_a_wave_whatever_the_fraction` 20 cells in
    /// fractions of 0.167 or 0.042 to where it should be, to 1e-10 (PPM and WENO lose
    /// part of it on the way).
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
        let (kept, faces) = shift_or_fallback(&smooth, 0.37);
        assert_eq!(faces, 0);
        let exact = spectral_shift(&smooth, 0.37);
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
            let (r, f) = shift_or_fallback(&row, 0.37);
            row = r;
            acted += f;
            raw = spectral_shift(&raw, 0.37);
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
        let once = spectral_shift(&row, 0.7 + 0.45);
        let twice = spectral_shift(&spectral_shift(&row, 0.7), 0.45);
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
        let one = spectral_shift(&row, 1.0);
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
                r = spectral_shift(&r, c);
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
