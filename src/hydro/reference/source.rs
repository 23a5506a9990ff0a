//! The source step (`shaders/source.wgsl`): each term one function of the same name,
//! switched on or off by [`Terms`].

use super::common::Mesh;
use crate::config::Config;
use crate::hydro::profiles::damping_rate;
use crate::hydro::terms::Terms;
use crate::hydro::BodyStep;
use glam::DVec2;

/// The fields after the source step: Σ*, v_r* (inner faces), δv* (left faces).
#[derive(Debug, Clone)]
pub struct Sourced {
    pub sigma: Vec<f64>,
    pub vr: Vec<f64>,
    pub dv: Vec<f64>,
    /// Per radial face jf and column i (at `jf·nφ + i`, face 0 the inner wall): the
    /// angular momentum the viscous stress carried up across the face at the corner
    /// (r_jf−1/2, φ_i−1/2) in the step, −Δt r_f² τ_rφ per unit Δφ (`viscosity`'s
    /// r_f² τ_rφ difference, the only term that moves angular momentum between rows).
    pub stressed: Vec<f64>,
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
/// share a face (Benítez-Llambay & Masset 2016 §3.4); for the whole grid at once,
/// where source.wgsl's `col_pair` does it per column of a thread's two rows.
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

/// Wave-killing zones: q relaxes towards q0 at the rate 1/τ, implicitly, with
/// `damp` = k/(1 + k), k = Δt/τ (de Val-Borro et al. 2006).
fn damping(q: f64, q0: f64, damp: f64) -> f64 {
    q + (q0 - q) * damp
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
        stressed: vec![0.0; n + m.g.nphi],
    };
    let on = terms.on(Terms::VISCOSITY);
    for jf in 0..=m.nr() {
        let rf = m.rf(jf);
        for i in 0..m.g.nphi as i64 {
            out.stressed[jf as usize * m.g.nphi + i as usize] =
                -dt * rf * rf * on * corner_stress(&p, jf, i);
        }
    }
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
                out.vr[c] = damping(v, 0.0, damp);
            }
            let a = t(Terms::PRESSURE) * pp
                + t(Terms::VISCOSITY) * vp_
                + t(Terms::ARTIFICIAL) * qp
                + t(Terms::PLANETS) * gp;
            let v = p.dv(j, i) + dt * a;
            out.dv[c] = damping(v, 0.0, damp);
            let s = p.s(j, i);
            out.sigma[c] = damping(s, m.disc.sigma(r), damp);
        }
    }
    out
}
