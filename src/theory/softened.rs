//! The softened-potential scheme of Sec. 2.1.3: the harmonics of the Plummer
//! potential of Eq. (potential), ε = softening · h(r_p) · r_p at the planet's current
//! distance (as the simulator), taken numerically over the orbit; Ψ from Eq. (psislm);
//! the near-resonance response of Eq. (ua); and the torque of Eq. (tb2) with its
//! density in r (Fig. torque_21) and τ_int(Q) (Fig. torque_com).
//!
//! Harmonic of azimuthal number m and index ℓ (Eq. phis, ϖ = 0, λ = mean anomaly M):
//!   φ_{ℓ,m}(r) = 1/(2π²) ∫_0^{2π} dM cos(m f(M) − ℓ M) C_m(r; r_p(M), ε(M)),
//!   C_m = ∫_0^{2π} Φ(r, ψ) cos mψ dψ,  Φ = −G M_p/√(r² + r_p² − 2 r r_p cos ψ + ε²),
//! f the true anomaly. Both integrals are periodic and analytic, so the trapezoidal
//! rule converges geometrically (the ψ-strip half-width is acosh((r² + r_p² + ε²)/(2 r r_p))
//! ≥ ~ε/r). The indirect term μ Ω_p² r_p·r is a pure m = 1 harmonic and drops out for
//! m ≥ 2.
//!
//! Window function (Eq. tb2): a flat top with cosine tapers,
//!   f(x) = 1 for |x| ≤ w/2, ½[1 + cos(π(|x| − w/2)/(w/2))] for w/2 < |x| < w, 0 beyond,
//! with w = min(0.3, ½ x_C), x_C = r_C/r_L − 1 the distance to A's corotation (where
//! 2mΩ/(mΩ − ω) has its pole). For the paper's pairs, w = 0.29 (2:1) and 0.15 (3:2),
//! both wider than the response's Airy scale β^{-1/3} (0.094 and 0.075).

use super::quad::C64;
use super::source_terms::psislm;
use super::torques::LocalResonance;
use super::w_integral::response;
use super::{Body, Disc, System};
use std::f64::consts::PI;

/// Solve Kepler's equation; returns (r_p/a, true anomaly).
fn kepler(e: f64, mean_anomaly: f64) -> (f64, f64) {
    let mut ecc = mean_anomaly + e * mean_anomaly.sin();
    for _ in 0..50 {
        let d = (ecc - e * ecc.sin() - mean_anomaly) / (1.0 - e * ecc.cos());
        ecc -= d;
        if d.abs() < 1e-15 {
            break;
        }
    }
    let f =
        2.0 * ((1.0 + e).sqrt() * (0.5 * ecc).sin()).atan2((1.0 - e).sqrt() * (0.5 * ecc).cos());
    (1.0 - e * ecc.cos(), f)
}

/// The orbit of one planet sampled in mean anomaly, ready for any r.
pub struct SoftenedHarmonic {
    mu: f64,
    m: u32,
    /// (r_p, ε², cos(m f − ℓ M)) at each M sample.
    samples: Vec<(f64, f64, f64)>,
    cos_psi: Vec<f64>,
    cos_m_psi: Vec<f64>,
}

impl SoftenedHarmonic {
    pub fn new(body: &Body, disc: &Disc, l: i32, m: u32) -> Self {
        let n_m = 256;
        let mut samples = Vec::with_capacity(n_m);
        let mut eps_min = f64::INFINITY;
        for k in 0..n_m {
            let mm = 2.0 * PI * k as f64 / n_m as f64;
            let (rho, f) = kepler(body.e, mm);
            let rp = body.a * rho;
            let eps = body.softening * disc.aspect(rp) * rp;
            eps_min = eps_min.min(eps / rp);
            samples.push((rp, eps * eps, (m as f64 * f - l as f64 * mm).cos()));
        }
        // Half-period points for ~e^{-40} accuracy at the narrowest strip (≈ ε/r_p).
        let n_psi = ((22.0 / eps_min.max(1e-4)).ceil() as usize + 8 * m as usize + 64).min(1 << 20);
        let h = PI / n_psi as f64;
        let cos_psi = (0..=n_psi).map(|k| (k as f64 * h).cos()).collect();
        let cos_m_psi = (0..=n_psi)
            .map(|k| (m as f64 * k as f64 * h).cos())
            .collect();
        SoftenedHarmonic {
            mu: body.mu,
            m,
            samples,
            cos_psi,
            cos_m_psi,
        }
    }

    /// (φ_{ℓ,m}(r), dφ_{ℓ,m}/dr) in code units.
    pub fn eval(&self, r: f64) -> (f64, f64) {
        let n = self.cos_psi.len() - 1;
        let h = PI / n as f64;
        let (mut phi, mut dphi) = (0.0, 0.0);
        for &(rp, eps2, wt) in &self.samples {
            let base = r * r + rp * rp + eps2;
            let (mut c, mut dc) = (0.0, 0.0);
            for k in 0..=n {
                let q = base - 2.0 * r * rp * self.cos_psi[k];
                let inv = 1.0 / q.sqrt();
                let w = if k == 0 || k == n { 0.5 } else { 1.0 } * self.cos_m_psi[k];
                c += w * inv;
                dc += w * (r - rp * self.cos_psi[k]) * inv / q;
            }
            // C_m = −μ·2h·Σ (full period from the even half), ∂C_m/∂r = +μ·2h·Σ(...).
            phi += wt * (-self.mu * 2.0 * h * c);
            dphi += wt * (self.mu * 2.0 * h * dc);
        }
        let dm = 2.0 * PI / self.samples.len() as f64;
        let norm = dm / (2.0 * PI * PI);
        let _ = self.m;
        (phi * norm, dphi * norm)
    }
}

/// The window f(x) of Eq. (tb2) (module note).
pub fn window(x: f64, w: f64) -> f64 {
    let a = x.abs();
    if a <= 0.5 * w {
        1.0
    } else if a < w {
        0.5 * (1.0 + (PI * (a - 0.5 * w) / (0.5 * w)).cos())
    } else {
        0.0
    }
}

pub fn window_width(sys: &System) -> f64 {
    let x_c = sys.r_corotation() / sys.r_ilr() - 1.0;
    0.3f64.min(0.5 * x_c)
}

/// One sample of the torque density.
#[derive(Debug, Clone, Copy)]
pub struct DensitySample {
    pub x: f64,
    pub r: f64,
    pub psi_b: f64,
    pub g: C64,
    pub window: f64,
    /// Complex torque density dZ/dr (T density = Re[dZ/dr e^{−iQ}]), code units.
    pub dz_dr: C64,
}

pub struct Softened {
    pub local: LocalResonance,
    /// Ψ_{A,m,m}(r_L) of the softened potential, code units.
    pub psi_a: f64,
    pub window_width: f64,
    pub samples: Vec<DensitySample>,
    /// Eq. (tb2): Z of T = Re[Z e^{−iQ}].
    pub t_b: C64,
}

/// Samples `theory` and a scan's theory curve take (`softened_torque`'s `n_x`): past
/// converged, as from 401 to 801 samples the torque already moves by under 1e-3
/// (`simpson_sum_is_converged`).
pub const SAMPLES: usize = 1201;

/// Eq. (tb2) with the softened Ψ's: T_B = π m σ Ψ_A/𝒟 ∫ dx f Ψ_B Re[G(x) e^{−iQ}]
/// (Eq. tb2 with Eq. ua substituted; σ, 𝒟 at r_L). `n_x` samples over [−w, w] (Simpson).
pub fn softened_torque(sys: &System, n_x: usize) -> Softened {
    let local = LocalResonance::inner_lindblad(sys);
    let m = sys.m;
    let om_p = sys.omega_pattern();
    let ha = SoftenedHarmonic::new(&sys.a, &sys.disc, m as i32, m);
    let hb = SoftenedHarmonic::new(&sys.b, &sys.disc, m as i32 - 1, m);
    let psi_at = |h: &SoftenedHarmonic, r: f64| {
        let (phi, dphi) = h.eval(r);
        psislm(r, phi, dphi, sys.disc.omega(r), m, om_p)
    };
    let psi_a = psi_at(&ha, local.r_l);
    let w = window_width(sys);
    let n = n_x.max(3) | 1; // odd for Simpson
    let pref = PI * m as f64 * local.sigma * psi_a / local.d_cal;
    let samples: Vec<DensitySample> = (0..n)
        .map(|k| {
            let x = -w + 2.0 * w * k as f64 / (n - 1) as f64;
            let r = local.r_l * (1.0 + x);
            let psi_b = psi_at(&hb, r);
            let g = response(x, local.alpha, local.beta);
            let fw = window(x, w);
            DensitySample {
                x,
                r,
                psi_b,
                g,
                window: fw,
                dz_dr: g.scale(pref * fw * psi_b / local.r_l),
            }
        })
        .collect();
    let dx = 2.0 * w / (n - 1) as f64;
    let mut z = C64::default();
    for (k, s) in samples.iter().enumerate() {
        let c = if k == 0 || k == n - 1 {
            1.0
        } else if k % 2 == 1 {
            4.0
        } else {
            2.0
        };
        // dZ = dZ/dr · r_L dx.
        z += s.dz_dr.scale(c * dx / 3.0 * local.r_l);
    }
    Softened {
        local,
        psi_a,
        window_width: w,
        samples,
        t_b: z,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::theory::laplace::laplace;
    use crate::theory::source_terms::{phi_a_mm, phi_b_em};

    fn pair() -> System {
        crate::theory::torques::tests_support::paper_pair(2, 0.1)
    }

    #[test]
    fn unsoftened_limit_reproduces_laplace_harmonics() {
        // Far from the planet (|r − a| ≫ ε, e) the softened harmonic must reduce to the
        // point-mass expressions: φ_{m,m} = −(GM/a) b^m(γ) for A and the first-order
        // φ_{B,m−1,m} = −e G M/(2a)[γ b' + (1−2m) b] for B (errors O(ε²), O(e²)).
        let s = pair();
        let ha = SoftenedHarmonic::new(&s.a, &s.disc, 2, 2);
        let r = 1.0;
        let (phi, _) = ha.eval(r);
        let expect = phi_a_mm(2, r / s.a.a) * s.a.mu / s.a.a;
        assert!((phi / expect - 1.0).abs() < 5e-3, "{phi} vs {expect}");
        let mut b = s.b;
        b.e = 0.01;
        let hb = SoftenedHarmonic::new(&b, &s.disc, 1, 2);
        for &r in &[0.6, 1.6] {
            let (phi, _) = hb.eval(r);
            let expect = phi_b_em(2, r / b.a) * b.e * b.mu / b.a;
            assert!(
                (phi / expect - 1.0).abs() < 0.03,
                "r={r}: {phi} vs {expect}"
            );
        }
        let _ = laplace(2, 0.5, 0.5);
    }

    #[test]
    fn softened_torque_density_peaks_at_the_inner_lindblad_resonance() {
        // Fig. torque_21: the density is centred on A's ILR (≈ a_B). The peak of
        // |dT/dr| must lie within e_B a_B of r_L, where B's eccentric forcing lives.
        let s = pair();
        let soft = softened_torque(&s, 801);
        let peak = soft
            .samples
            .iter()
            .max_by(|a, b| a.dz_dr.re.abs().partial_cmp(&b.dz_dr.re.abs()).unwrap())
            .unwrap();
        assert!(
            (peak.r - soft.local.r_l).abs() < s.b.e * s.b.a,
            "peak at r = {}",
            peak.r
        );
    }

    #[test]
    fn simpson_sum_is_converged() {
        // Halving the x step changes the torque by < 1e-3 relative.
        let s = pair();
        let a = softened_torque(&s, 401).t_b;
        let b = softened_torque(&s, 801).t_b;
        assert!((a - b).abs() < 1e-3 * b.abs(), "{a:?} vs {b:?}");
    }
}
