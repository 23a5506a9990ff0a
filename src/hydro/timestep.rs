//! The timestep, decided on the host without waiting for the GPU.
//!
//! dt of sample interval k = min over members of
//!   - the shear limit CFL·Δφ/|Ω0(r_j) − Ω0(r_j+1)| (known in advance, docs/physics.md),
//!   - the cell-wise CFL limit of FARGO3D (sound speed, residual velocities, artificial
//!     and physical viscosity in quadrature) as measured by the `source` kernel during
//!     interval k − 2 (read back one interval late; before any measurement: the same
//!     terms for the initial state, computed here), times a safety factor for the lag,
//!   - without orbital advection, the Keplerian crossing time of a cell.
//!
//! The interval is then cut into n = ceil(Δ/dt) equal steps, as FARGO3D does within
//! each DT, so sample times fall on the interval boundaries. The lag is fixed in
//! interval count, never in wall time, so the dt sequence is deterministic, and a
//! resumed run picks up the same two measurements from its checkpoint.

use super::profiles::Radii;
use super::Member;
use crate::error::{Error, Result};
use serde::{Deserialize, Serialize};

/// Measurements older than this many intervals decide dt.
pub const LAG: u64 = 2;
/// Margin for the velocities' change over the lag.
pub const SAFETY: f64 = 0.9;
/// More steps than this in one interval means the run has gone wrong.
pub const MAX_STEPS_PER_INTERVAL: u32 = 1 << 16;

#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct CflHistory {
    /// (interval index, per-member largest inverse timestep).
    pub measured: Vec<(u64, Vec<f64>)>,
}

impl CflHistory {
    pub fn new(_members: usize) -> CflHistory {
        CflHistory {
            measured: Vec::new(),
        }
    }

    /// Keep interval k's measurement (row maxima of the inverse timestep).
    pub fn record(&mut self, k: u64, row_max: &[f32], per_member: usize) {
        let v: Vec<f64> = row_max
            .chunks(per_member)
            .map(|c| c.iter().fold(0.0f32, |a, &b| a.max(b)) as f64)
            .collect();
        self.measured.push((k, v));
        // Only the last LAG + 1 are ever needed.
        let keep = (LAG + 1) as usize;
        if self.measured.len() > keep {
            self.measured.drain(..self.measured.len() - keep);
        }
    }

    /// dt and the number of steps of interval k. With multirate stepping, dt is the
    /// multirate step's and `scale` holds each row's step over it (`Bands::row_scale`;
    /// empty: every row at dt); the kernels' measure is already scaled so.
    pub fn plan(
        &self,
        k: u64,
        len: f64,
        members: &[Member],
        g: &Radii,
        scale: &[f64],
    ) -> Result<(f64, u32)> {
        let mut dt = f64::INFINITY;
        let measured = k
            .checked_sub(LAG)
            .and_then(|want| self.measured.iter().find(|(i, _)| *i == want));
        for (b, m) in members.iter().enumerate() {
            if let Some(fixed) = m.cfg.numerics.fixed_dt {
                dt = dt.min(fixed);
                continue;
            }
            dt = dt.min(static_limit(m, g, scale));
            let inv = match measured {
                Some((_, v)) => v[b],
                None => initial_inverse(m, g, scale),
            };
            if inv > 0.0 {
                dt = dt.min(SAFETY / inv);
            }
        }
        if !dt.is_finite() || dt <= 0.0 {
            return Err(Error::Run(format!("timestep {dt} in interval {k}")));
        }
        let n = (len / dt).ceil().max(1.0);
        if n > MAX_STEPS_PER_INTERVAL as f64 {
            return Err(Error::Run(format!(
                "timestep collapsed to {dt:.3e} in interval {k} (velocities blowing up?)"
            )));
        }
        Ok((len / n, n as u32))
    }
}

/// Row j's step over the planned one (`CflHistory::plan`'s `scale`).
fn row_scale(scale: &[f64], j: usize) -> f64 {
    scale.get(j).copied().unwrap_or(1.0)
}

/// Limits known before the run: shear, and (without orbital advection) the
/// Keplerian crossing time; of each row's step, over `scale`.
pub fn static_limit(m: &Member, g: &Radii, scale: &[f64]) -> f64 {
    let cfl = m.cfg.numerics.cfl;
    let mut dt = f64::INFINITY;
    for j in 0..g.nr.saturating_sub(1) {
        let s = row_scale(scale, j).max(row_scale(scale, j + 1));
        dt = dt.min(shear_limit(m, g, j) / s);
    }
    if !m.cfg.numerics.orbital_advection {
        for j in 0..g.nr {
            let r = g.centre(j as i64);
            let v = (m.disc.vphi(r) - m.cfg.numerics.frame_rotation * r).abs();
            if v > 0.0 {
                dt = dt.min(cfl * r * g.dphi / v / row_scale(scale, j));
            }
        }
    }
    dt
}

/// The shear limit between rows j and j + 1: CFL·Δφ/|Ω0(r_j) − Ω0(r_j+1)|.
pub fn shear_limit(m: &Member, g: &Radii, j: usize) -> f64 {
    let omega = |j: usize| m.disc.vphi(g.centre(j as i64)) / g.centre(j as i64);
    let d = (omega(j) - omega(j + 1)).abs();
    if d > 0.0 {
        m.cfg.numerics.cfl * g.dphi / d
    } else {
        f64::INFINITY
    }
}

/// The `source` kernel's inverse timestep for the initial state (no velocities):
/// sound speed and viscosity in quadrature, divided by CFL; each row's times `scale`.
pub fn initial_inverse(m: &Member, g: &Radii, scale: &[f64]) -> f64 {
    initial_row_inverse(m, g)
        .into_iter()
        .enumerate()
        .map(|(j, inv)| inv * row_scale(scale, j))
        .fold(0.0, f64::max)
}

/// `initial_inverse` of each row.
pub fn initial_row_inverse(m: &Member, g: &Radii) -> Vec<f64> {
    let cfl = m.cfg.numerics.cfl;
    (0..g.nr)
        .map(|j| {
            let r = g.centre(j as i64);
            let dx = g.dr.min(r * g.dphi);
            let c1 = m.disc.cs2(r).sqrt() / dx;
            let c7 = 4.0 * m.disc.nu(r) / (dx * dx);
            (c1 * c1 + c7 * c7).sqrt() / cfl
        })
        .collect()
}
