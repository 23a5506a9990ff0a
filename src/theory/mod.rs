//! Linear theory of the interference torque (paper Sec. 2).
//!
//! The paper's analytic predictions, computable for any pair the
//! simulator runs, so that each measured torque has its prediction beside it.
//! Pure Rust on the CPU, no GPU and no external numerics crate: the special
//! functions (Laplace coefficients, K_ν) and the quadratures are written here and
//! tested against independent values.
//!
//! Rooms, one source of truth per formula:
//! - `quad`: adaptive Gauss–Legendre, tanh-sinh, a small complex type.
//! - `laplace`: b^m_s(γ) and its γ-derivatives.
//! - `ward`: K_0, K_1, K_2; Ward (1988) F_0, F_2; Eq. (psibin) Ψ_d, Ψ_c.
//! - `w_integral`: the GT79 response integral G(x; α, β), W(α, β) and its limits.
//! - `source_terms`: Ψ_{A,m,m}, φ_{B,m−1,m}, Ψ_{B,m−1,m} at the outer resonance, Eq. (psislm).
//! - `torques`: resonance locations, 𝒟, α, β; T_B,in (Eqs. bin, bin2, bin3), T_B,out,
//!   T_B,co; τ_0 and Q_0 (Eq. dtau0).
//! - `softened`: the Plummer-softened scheme of Sec. 2.1.3 (Eqs. potential, psislm, ua, tb2).
//! - this file: the disc, the bodies and the pair's `System`, from a configuration
//!   (`system_from_config`).
//! - `report`: the command's results (`compute`) and its files: theory.json,
//!   torque_density.csv, the PNG plots.
//! - `cli`: `lindblad theory`: its flags, the driver and the terminal table.
//!
//! Conventions (one throughout): every torque is T(Q) = Re[Z e^{−iQ}] with Z complex,
//! reported as amplitude |Z| ≥ 0 and phase arg Z ∈ (−π, π], so T = |Z| cos(Q − arg Z).
//! Torques are on planet B (the inner one), in code units (G = M = r0 = 1); "per mass"
//! divides by μ_B. The disc is Keplerian (Ω = κ = r^{-3/2}) as in the paper's Sec. 2.2;
//! the resonance frequency is ω = m n_A with n = √((1+μ)/a³), the simulator's mean motion.

pub mod cli;
pub mod laplace;
pub mod quad;
pub mod report;
pub mod softened;
pub mod source_terms;
pub mod torques;
pub mod w_integral;
pub mod ward;

use crate::config::Config;
use crate::error::{Error, Result};
use crate::pair;

/// The disc of the paper's Sec. 3 (and of the config): Σ = Σ0 r^{-s}, h = h0 r^f.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Disc {
    pub h0: f64,
    pub flaring: f64,
    pub sigma0: f64,
    pub sigma_slope: f64,
}

impl Disc {
    pub fn sigma(&self, r: f64) -> f64 {
        self.sigma0 * r.powf(-self.sigma_slope)
    }
    pub fn aspect(&self, r: f64) -> f64 {
        self.h0 * r.powf(self.flaring)
    }
    /// Keplerian angular velocity of the gas (the paper's Sec. 2.2 assumption).
    pub fn omega(&self, r: f64) -> f64 {
        r.powf(-1.5)
    }
    /// Sound speed c = h r Ω (locally isothermal, as the simulator).
    pub fn sound_speed(&self, r: f64) -> f64 {
        self.aspect(r) * r * self.omega(r)
    }
}

/// One planet's orbit: μ = M_p/M, a, e, and its softening in units of h r_p.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Body {
    pub mu: f64,
    pub a: f64,
    pub e: f64,
    pub softening: f64,
}

impl Body {
    /// Mean motion n = √(G M (1 + μ)/a³) (docs/physics.md).
    pub fn n(&self) -> f64 {
        ((1.0 + self.mu) / self.a.powi(3)).sqrt()
    }
}

/// A pair near the m:(m−1) commensurability: B inner (eccentric), A outer.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct System {
    pub disc: Disc,
    pub b: Body,
    pub a: Body,
    pub m: u32,
}

impl System {
    /// Pattern frequency of both harmonics, ω = m Ω_A.
    pub fn omega_pattern(&self) -> f64 {
        self.m as f64 * self.a.n()
    }
    /// Radius where the Keplerian gas has angular velocity `w`.
    pub fn radius_of_omega(w: f64) -> f64 {
        w.powf(-2.0 / 3.0)
    }
    /// A's inner Lindblad resonance, Eq. (lind): m(Ω − Ω_A) = κ = Ω.
    pub fn r_ilr(&self) -> f64 {
        let m = self.m as f64;
        Self::radius_of_omega(m * self.a.n() / (m - 1.0))
    }
    /// A's outer Lindblad resonance: m(Ω − Ω_A) = −κ.
    pub fn r_olr(&self) -> f64 {
        let m = self.m as f64;
        Self::radius_of_omega(m * self.a.n() / (m + 1.0))
    }
    /// Corotation, Ω = Ω_A.
    pub fn r_corotation(&self) -> f64 {
        Self::radius_of_omega(self.a.n())
    }
}

/// The pair of a configuration (`pair::roles`: exactly two massive planets, inner = B,
/// outer = A by semi-major axis, not by name), and m from the period ratio or `--m`.
pub fn system_from_config(cfg: &Config, m_flag: Option<u32>) -> Result<(System, [String; 2], f64)> {
    let roles = pair::roles(cfg)?;
    let (pb, pa) = (&cfg.planets[roles.inner], &cfg.planets[roles.outer]);
    let body = |p: &crate::config::Planet, a: f64| Body {
        mu: p.mass,
        a,
        e: p.e,
        softening: p.softening,
    };
    let b = body(pb, roles.a_b);
    let a = body(pa, roles.a_a);
    for (p, bd) in [(pb, &b), (pa, &a)] {
        if bd.mu.is_nan() || bd.mu <= 0.0 {
            return Err(Error::field(
                &format!("planet.{}.mass", p.name),
                bd.mu,
                "> 0 for the theory",
            ));
        }
        if bd.softening.is_nan() || bd.softening <= 0.0 {
            return Err(Error::field(
                &format!("planet.{}.softening", p.name),
                bd.softening,
                "> 0 (the softened scheme needs a Plummer length)",
            ));
        }
        if !(0.0..1.0).contains(&bd.e) {
            return Err(Error::field(
                &format!("planet.{}.e", p.name),
                bd.e,
                "0 ≤ e < 1",
            ));
        }
    }
    if b.e.is_nan() || b.e <= 0.0 {
        return Err(Error::field(
            &format!("planet.{}.e", pb.name),
            b.e,
            "> 0: the interference torque is first order in the inner planet's eccentricity",
        ));
    }
    let ratio = roles.period_ratio;
    let tol = 100.0 * pair::RESONANCE_TOL;
    let m = match m_flag {
        Some(m) if m < 2 || pair::offset_from(ratio, m) >= pair::RESONANCE_TOL => {
            return Err(Error::field(
                "--m",
                m,
                &format!(
                    "an integer ≥ 2 with m/(m−1) within {tol:.0}% of the pair's period ratio {ratio:.5}"
                ),
            ));
        }
        Some(m) => m,
        None if !roles.near_resonance => {
            return Err(Error::field(
                "planet (period ratio)",
                format!("{ratio:.5}"),
                &format!("within {tol:.0}% of a first-order m:(m−1) commensurability"),
            ));
        }
        None => roles.m,
    };
    let disc = Disc {
        h0: cfg.disc.aspect_ratio,
        flaring: cfg.disc.flaring_index,
        sigma0: cfg.disc.sigma0,
        sigma_slope: cfg.disc.sigma_slope,
    };
    if !(disc.h0 > 0.0 && disc.sigma0 > 0.0) {
        return Err(Error::field("disc", "aspect_ratio/sigma0", "both > 0"));
    }
    let q = pair::resonant_angle(pb, pa, m);
    Ok((
        System { disc, b, a, m },
        [pb.name.clone(), pa.name.clone()],
        q,
    ))
}
