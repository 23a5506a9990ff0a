//! Which rows may take a longer step: each row's level L_j (dt_j = 2^{L_j} dt0) for
//! the multirate step (docs/physics.md, "Multirate stepping"; the step itself is
//! `reference::multirate_step`). A row's level is the largest the CFL limit allows,
//! capped where a planet's potential passes it too quickly to be sampled as the
//! single-rate step samples it (`forcing_cap`), the same for every row near a planet
//! (`planet_neighbourhoods`), then graded so that neighbouring rows are at most one
//! level apart. Deterministic: a function of the limits, the orbits and dt0 only.

use super::profiles::Radii;
use super::timestep::shear_limit;
use super::Member;

/// Each row's longest step: the CFL limits the `source` kernel measures (`inverse`,
/// per row, the largest inverse timestep over the row's cells; `timestep.rs` applies
/// its safety factor) and the shear limit between the row and each neighbour.
pub fn row_limits(m: &Member, g: &Radii, inverse: &[f64]) -> Vec<f64> {
    (0..g.nr)
        .map(|j| {
            let mut dt = if inverse[j] > 0.0 {
                super::timestep::SAFETY / inverse[j]
            } else {
                f64::INFINITY
            };
            if j > 0 {
                dt = dt.min(shear_limit(m, g, j - 1));
            }
            if j + 1 < g.nr {
                dt = dt.min(shear_limit(m, g, j));
            }
            dt
        })
        .collect()
}

/// The highest level each row's step may take for the planets' forcing to stay
/// sampled (docs/physics.md): the potential of a planet varies along a row over
/// δφ = max(d, H)/a (d from the row to the planet's radial excursion [a(1 − e),
/// a(1 + e)], H = h(a) a) and passes the row at |Ω(r) − Ω_p| (Ω_p over the orbit,
/// from apoapsis to periapsis), so a step of Δt lags it by ω Δt, ω = |Ω − Ω_p|/δφ.
/// A row may lag it as much as the single-rate step already lags it somewhere in
/// the grid, max_j ω_j dt0 (at the inner edge, where the gas passes fastest):
///   2^L ω_j ≤ max_j ω_j.
/// Passive particles feel no torque that the gas exerts and impose no cap.
pub fn forcing_cap(m: &Member, g: &Radii) -> Vec<u32> {
    let mut cap = vec![u32::MAX; g.nr];
    for o in m.orbits.iter().filter(|o| o.mu > 0.0) {
        let omega: Vec<f64> = (0..g.nr)
            .map(|j| passing_rate(m, o, g.centre(j as i64)))
            .collect();
        let budget = omega.iter().cloned().fold(0.0, f64::max);
        for (c, w) in cap.iter_mut().zip(&omega) {
            *c = (*c).min(level_of(budget / w));
        }
    }
    cap
}

/// ω at radius r for the body `o`: how fast its potential's structure passes.
fn passing_rate(m: &Member, o: &crate::planets::Orbit, r: f64) -> f64 {
    let disc = &m.disc;
    let gas = disc.vphi(r) / r;
    let h = disc.aspect(o.a) * o.a;
    let (lo, hi) = (o.a * (1.0 - o.e), o.a * (1.0 + o.e));
    let d = (lo - r).max(r - hi).max(0.0);
    // angular speed at apoapsis and periapsis: n (1 ∓ e)² / (1 − e²)^{3/2}
    let k = (1.0 - o.e * o.e).powf(-1.5);
    let (slow, fast) = (o.n * (1.0 - o.e).powi(2) * k, o.n * (1.0 + o.e).powi(2) * k);
    (gas - slow).abs().max((gas - fast).abs()) / (d.max(h) / o.a)
}

/// How far from a planet's radial excursion, in its scale heights, no band face may
/// be: the torque on a planet of μ = 1e-4 (96×256, `reference::multirate`) moved by
/// 3.9% with a band face 0.8 H from it, 1.2% at 2.6 H, 0.05% at 4.6 H, and 0.07%
/// with the planet's rows at 8 dt0 and the nearest face 6 H away: the longer step
/// costs the torque little, a face among the rows that carry it much.
pub const NEIGHBOURHOOD_H: f64 = 4.0;

/// The rows around each planet that step together, at one level: those within
/// `reach` scale heights of its radial excursion (`NEIGHBOURHOOD_H`).
pub fn planet_neighbourhoods(m: &Member, g: &Radii, reach: f64) -> Vec<std::ops::Range<usize>> {
    m.orbits
        .iter()
        .filter(|o| o.mu > 0.0)
        .map(|o| {
            let h = m.disc.aspect(o.a) * o.a;
            let lo = o.a * (1.0 - o.e) - reach * h;
            let hi = o.a * (1.0 + o.e) + reach * h;
            let row = |r: f64| (((r - g.r_min) / g.dr).floor().max(0.0) as usize).min(g.nr);
            row(lo)..(row(hi) + 1).min(g.nr)
        })
        .collect()
}

/// The largest L with 2^L ≤ ratio (0 below 2).
fn level_of(ratio: f64) -> u32 {
    if ratio.is_finite() {
        ratio.max(1.0).log2().floor().min(31.0) as u32
    } else {
        u32::MAX
    }
}

/// Each row's level: the largest its limit allows over dt0, at most its cap and
/// `max_level`; each of `together` at the lowest of its rows; then lowered until
/// neighbouring rows are at most one level apart.
pub fn levels(
    limits: &[f64],
    caps: &[u32],
    together: &[std::ops::Range<usize>],
    dt0: f64,
    max_level: u32,
) -> Vec<u32> {
    let mut l: Vec<u32> = limits
        .iter()
        .zip(caps)
        .map(|(&lim, &cap)| level_of(lim / dt0).min(cap).min(max_level))
        .collect();
    for rows in together {
        if let Some(low) = l[rows.clone()].iter().copied().min() {
            l[rows.clone()].fill(low);
        }
    }
    for j in 1..l.len() {
        l[j] = l[j].min(l[j - 1] + 1);
    }
    for j in (0..l.len().saturating_sub(1)).rev() {
        l[j] = l[j].min(l[j + 1] + 1);
    }
    l
}

/// The cell updates of one step of 2^{max L} dt0 over those of single-rate steps of
/// dt0 for the same time.
pub fn work_fraction(levels: &[u32]) -> f64 {
    let n = levels.len().max(1) as f64;
    levels.iter().map(|&l| 0.5f64.powi(l as i32)).sum::<f64>() / n
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::{preset_text, Config};
    use crate::hydro::timestep::initial_row_inverse;

    #[test]
    fn levels_are_capped_and_graded() {
        let limits = [1.0, 8.0, 64.0, 64.0, 64.0, 2.0, 64.0];
        let caps = [9, 9, 9, 1, 9, 9, 9];
        assert_eq!(
            levels(&limits, &caps, &[], 1.0, 4),
            vec![0, 1, 2, 1, 2, 1, 2]
        );
        assert_eq!(
            levels(&limits, &[9; 7], &[], 1.0, 4),
            vec![0, 1, 2, 3, 2, 1, 2]
        );
        let around = [2..6, 6..6];
        assert_eq!(
            levels(&limits, &[9; 7], &around, 1.0, 4),
            vec![0, 1, 1, 1, 1, 1, 2]
        );
        assert_eq!(
            work_fraction(&[0, 1, 2, 2]),
            (1.0 + 0.5 + 0.25 + 0.25) / 4.0
        );
    }

    /// The paper's pair at 384×640 from the initial state (the CFL limit of sound and
    /// viscosity, and the shear): the work of a multirate step against single-rate
    /// steps, up to 8× and 16× dt0, with the forcing cap and the planets'
    /// neighbourhoods at one level, and without either.
    #[test]
    fn the_paper_pair_needs_a_fraction_of_the_updates() {
        let cfg = Config::from_toml_str(preset_text("paper-2to1").unwrap(), "paper-2to1").unwrap();
        let m = Member::new(cfg).unwrap();
        let g = Radii::of(&m.cfg);
        let limits = row_limits(&m, &g, &initial_row_inverse(&m, &g));
        let dt0 = limits.iter().cloned().fold(f64::INFINITY, f64::min);
        let caps = forcing_cap(&m, &g);
        let together = planet_neighbourhoods(&m, &g, NEIGHBOURHOOD_H);
        let free = vec![u32::MAX; g.nr];
        for max_level in [3, 4, 6] {
            let both = work_fraction(&levels(&limits, &caps, &together, dt0, max_level));
            let capped = work_fraction(&levels(&limits, &caps, &[], dt0, max_level));
            let none = work_fraction(&levels(&limits, &free, &[], dt0, max_level));
            println!(
                "up to {}× dt0: {:.2}× fewer updates (cap and neighbourhoods), {:.2}× (cap), {:.2}× (neither)",
                1 << max_level,
                1.0 / both,
                1.0 / capped,
                1.0 / none
            );
            assert!(
                both >= capped && capped >= none && 1.0 / both > 2.0,
                "{both} {capped} {none}"
            );
        }
    }
}
