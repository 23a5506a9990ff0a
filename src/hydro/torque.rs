//! The disc's torque and power on every body: the host's half of the reduction.
//!
//! The `source` kernel sums each thread's run of cells in index order and writes
//! one partial per (member, body, row, run); here the runs of a row and then the
//! rows are added in f64, in index order, so the result has the same bits for the
//! same input. `cpu_reference` is the same sum straight from the definition
//! (docs/physics.md: τ = x_p F_y − y_p F_x, F the softened pull of every cell, per unit
//! body mass), used by the tests to check the GPU reduction.

use super::profiles::Radii;
use super::{BodyForces, Member};
use crate::planets::Orbit;
use glam::DVec2;

indices! { TORQUE_PLANES:
    /// Instantaneous τ at the interval's first step.
    TQ_TORQUE = 0;
    /// Instantaneous P.
    TQ_POWER = 1;
    /// ∫τ dt over the interval.
    TQ_TORQUE_DT = 2;
    /// ∫P dt.
    TQ_POWER_DT = 3;
    /// Kahan compensation of ∫τ dt.
    TQ_TORQUE_C = 4;
    /// Kahan compensation of ∫P dt.
    TQ_POWER_C = 5;
}

/// From the torque buffer's values to per-member, per-body forces.
pub fn reduce(
    values: &[f64],
    nm: usize,
    nobj: usize,
    nr: usize,
    nchunk: usize,
    members: &[Member],
) -> Vec<Vec<BodyForces>> {
    let plane = nm * nobj * nr * nchunk;
    let row_sum = |p: usize, b: usize, k: usize, j: usize| -> f64 {
        let base = p * plane + ((b * nobj + k) * nr + j) * nchunk;
        values[base..base + nchunk].iter().sum()
    };
    (0..nm)
        .map(|b| {
            (0..members[b].orbits.len())
                .map(|k| {
                    let torque_rows: Vec<f64> =
                        (0..nr).map(|j| row_sum(TQ_TORQUE, b, k, j)).collect();
                    let torque_dt_rows: Vec<f64> =
                        (0..nr).map(|j| row_sum(TQ_TORQUE_DT, b, k, j)).collect();
                    BodyForces {
                        torque: torque_rows.iter().sum(),
                        power: (0..nr).map(|j| row_sum(TQ_POWER, b, k, j)).sum(),
                        torque_dt: torque_dt_rows.iter().sum(),
                        power_dt: (0..nr).map(|j| row_sum(TQ_POWER_DT, b, k, j)).sum(),
                        torque_dt_rows,
                        torque_rows,
                    }
                })
                .collect()
        })
        .collect()
}

/// Torque and power per unit mass of `o` at time t from the field Σ (one member,
/// j*nphi + i, in the grid frame, which has turned by Ω_f t), straight from the
/// definition, with the kernels' softening.
pub fn cpu_reference(
    sigma: &[f64],
    g: &Radii,
    o: &Orbit,
    aspect: impl Fn(f64) -> f64,
    omega_f: f64,
    t: f64,
) -> (f64, f64, Vec<f64>) {
    let s = super::to_grid_frame(o.state(t), omega_f, t);
    let rp = s.pos.length();
    let eps = o.softening * aspect(rp) * rp;
    let mut rows = vec![0.0; g.nr];
    let mut f_tot = DVec2::ZERO;
    for (j, row) in rows.iter_mut().enumerate() {
        let r = g.centre(j as i64);
        for i in 0..g.nphi {
            let m = sigma[j * g.nphi + i] * r * g.dr * g.dphi;
            let d = r * DVec2::from_angle(g.phi(i)) - s.pos;
            let d2 = d.length_squared() + eps * eps;
            let f = m * d / (d2 * d2.sqrt());
            *row += s.pos.perp_dot(f);
            f_tot += f;
        }
    }
    let torque = s.pos.perp_dot(f_tot);
    let power = s.vel.dot(f_tot);
    (torque, power, rows)
}
