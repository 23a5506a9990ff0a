//! The bodies as the kernels see them at each step: positions and velocities in the
//! grid's frame, which has turned by Ω_f t, with their softening and indirect term.

use super::kernels::OBJECT_REALS;
use super::profiles::Disc;
use crate::planets::{Orbit, State};
use glam::{DMat2, DVec2};

/// One body at the start of a step as the kernels see it, in the grid's frame: where
/// its potential kicks the gas and where the disc's pull on it is measured.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BodyStep {
    pub pos: DVec2,
    pub vel: DVec2,
    /// μ = M_p / M: 0 for passive particles.
    pub mu: f64,
    /// Softening length squared.
    pub eps2: f64,
    /// μ / |r_p|³, the indirect term's coefficient.
    pub ind: f64,
}

impl BodyStep {
    /// The kernels' `Object`, in the order of `OBJECT_FIELDS`.
    pub(super) fn gpu(&self) -> [f64; OBJECT_REALS] {
        let (p, v) = (self.pos, self.vel);
        [p.x, p.y, v.x, v.y, self.mu, self.eps2, self.ind, 1.0]
    }
}

/// A body's inertial state seen in the grid frame, which has turned by Ω_f t.
pub fn to_grid_frame(s: State, omega_f: f64, t: f64) -> State {
    let turn = DMat2::from_angle(-omega_f * t);
    // Inertial velocity, rotated with the position: torque and power are unchanged.
    State {
        pos: turn * s.pos,
        vel: turn * s.vel,
    }
}

/// One body at time t, the start of a step. Its potential kicks the gas from where it
/// is then: the kick is followed by the transport, which carries it with the gas, so
/// the split step's error depends only on the gas's motion relative to the planet,
/// not on how the planet moves over the grid (a kick from mid-step would lag the gas
/// by its own motion over the grid instead).
pub fn body_at(o: &Orbit, disc: &Disc, omega_f: f64, t: f64) -> BodyStep {
    let s = to_grid_frame(o.state(t), omega_f, t);
    let r = s.pos.length();
    // ε = softening · h(r_p) · r_p at the body's current distance (docs/physics.md).
    let eps = o.softening * disc.aspect(r) * r;
    BodyStep {
        pos: s.pos,
        vel: s.vel,
        mu: o.mu,
        eps2: eps * eps,
        ind: o.mu / (r * r * r),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::hydro::kernels::OBJECT_FIELDS;

    #[test]
    fn a_body_reaches_the_kernels_in_the_order_of_object_fields() {
        let b = BodyStep {
            pos: DVec2::new(1.0, 2.0),
            vel: DVec2::new(3.0, 4.0),
            mu: 5.0,
            eps2: 6.0,
            ind: 7.0,
        };
        let g = b.gpu();
        let at = |name: &str| g[OBJECT_FIELDS.iter().position(|&f| f == name).unwrap()];
        assert_eq!(
            [
                at("x"),
                at("y"),
                at("vx"),
                at("vy"),
                at("mu"),
                at("eps2"),
                at("ind"),
                at("present")
            ],
            [1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 1.0]
        );
    }

    #[test]
    fn the_grid_frame_turns_back_by_the_frame_angle() {
        // A body on the x axis of a grid that has turned by +90° sits on −y of the grid.
        let s = State {
            pos: DVec2::new(1.0, 0.0),
            vel: DVec2::new(0.0, 1.0),
        };
        let g = to_grid_frame(s, 0.5, std::f64::consts::PI);
        assert!((g.pos - DVec2::new(0.0, -1.0)).length() < 1e-15);
        assert!((g.vel - DVec2::new(1.0, 0.0)).length() < 1e-15);
    }
}
