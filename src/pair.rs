//! The pair of a two-planet configuration, as the interference experiments and the
//! linear theory both read it: which planet is the inner B and which the outer A (by
//! semi-major axis, not by name), their period ratio and nearest first-order m:(m−1)
//! commensurability, the resonant angle Q (docs/physics.md) and A's inner Lindblad
//! resonance.

use crate::config::{Config, Planet};
use crate::error::{Error, Result};
use crate::planets::{mean_motion, wrap_angle};

/// |P_A/P_B − m/(m−1)| / (m/(m−1)) below which a pair counts as resonant.
pub const RESONANCE_TOL: f64 = 0.02;

/// Who is who in a pair configuration.
#[derive(Debug, Clone)]
pub struct Roles {
    /// Indices into `cfg.planets` of the inner ("B") and outer ("A") planet.
    pub inner: usize,
    pub outer: usize,
    /// Names of B and A as in the configuration.
    pub b: String,
    pub a: String,
    pub a_b: f64,
    pub a_a: f64,
    /// n_B / n_A.
    pub period_ratio: f64,
    /// The nearest first-order m:(m−1) commensurability (m ≥ 2).
    pub m: u32,
    pub near_resonance: bool,
    /// Q = m λ_A − (m−1) λ_B − ϖ_B at t = 0 (docs/physics.md), wrapped to (−π, π].
    pub q: f64,
    /// A's inner Lindblad resonance for a Keplerian disc: a_A ((m−1)/m)^{2/3}.
    pub ilr_a: f64,
    /// Width of that resonance, (h²/(3(m−1)))^{1/3} r_ILR (h at r_ILR).
    pub resonance_width: f64,
}

/// |ratio / (m/(m−1)) − 1|: how far a period ratio is from the m:(m−1)
/// commensurability, relative to it.
pub fn offset_from(ratio: f64, m: u32) -> f64 {
    let mf = m as f64;
    (ratio / (mf / (mf - 1.0)) - 1.0).abs()
}

/// The resonant angle Q = m λ_A − (m−1) λ_B − ϖ_B at t = 0 (docs/physics.md) of
/// inner planet B and outer planet A, not wrapped.
pub fn resonant_angle(b: &Planet, a: &Planet, m: u32) -> f64 {
    let mf = m as f64;
    mf * a.lambda0 - (mf - 1.0) * b.lambda0 - b.varpi
}

/// The roles of a configuration with exactly two planets.
pub fn roles(cfg: &Config) -> Result<Roles> {
    if cfg.planets.len() != 2 {
        return Err(Error::field(
            "planet",
            format!("{} planets", cfg.planets.len()),
            "exactly two [[planet]] entries (the pair)",
        ));
    }
    let axes = cfg.planet_semi_major_axes()?;
    if axes[0] == axes[1] {
        return Err(Error::field(
            "planet.a",
            axes[0],
            "the two planets need different semi-major axes",
        ));
    }
    let (inner, outer) = if axes[0] < axes[1] { (0, 1) } else { (1, 0) };
    let (pb, pa) = (&cfg.planets[inner], &cfg.planets[outer]);
    let (a_b, a_a) = (axes[inner], axes[outer]);
    let ratio = mean_motion(pb.mass, a_b) / mean_motion(pa.mass, a_a);
    let m = (ratio / (ratio - 1.0)).round().max(2.0) as u32;
    let mf = m as f64;
    let near = offset_from(ratio, m) < RESONANCE_TOL;
    let q = wrap_angle(resonant_angle(pb, pa, m));
    let ilr = a_a * ((mf - 1.0) / mf).powf(2.0 / 3.0);
    let h = cfg.disc.aspect_ratio * ilr.powf(cfg.disc.flaring_index);
    let width = (h * h / (3.0 * (mf - 1.0))).cbrt() * ilr;
    Ok(Roles {
        inner,
        outer,
        b: pb.name.clone(),
        a: pa.name.clone(),
        a_b,
        a_a,
        period_ratio: ratio,
        m,
        near_resonance: near,
        q,
        ilr_a: ilr,
        resonance_width: width,
    })
}
