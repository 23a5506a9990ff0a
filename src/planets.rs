//! Planets and passive particles on fixed Kepler orbits (host side, f64).
//!
//! The paper holds every orbit fixed (no disc or mutual forces), so a body's position
//! at any time follows from its elements: mean longitude λ = λ0 + n t, mean anomaly
//! M = λ − ϖ, Kepler's equation M = E − e sin E (Newton, to round-off), then the
//! ellipse rotated by ϖ. n = sqrt(G M (1 + μ) / a³) (docs/physics.md). A passive particle
//! shadowing a planet copies its elements and n exactly.

use crate::config::Config;
use crate::error::{Error, Result};
use glam::{DMat2, DVec2};
use std::f64::consts::{PI, TAU};

#[derive(Debug, Clone, PartialEq)]
pub struct Orbit {
    pub name: String,
    /// μ of the gravitating body; 0 for a passive particle.
    pub mu: f64,
    pub a: f64,
    pub e: f64,
    pub varpi: f64,
    pub lambda0: f64,
    /// Mean motion (rad per code time).
    pub n: f64,
    /// Softening in units of h(r) r at the body's current distance.
    pub softening: f64,
    pub passive: bool,
}

/// Position and velocity in a plane frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct State {
    pub pos: DVec2,
    pub vel: DVec2,
}

impl Orbit {
    pub fn new(
        name: &str,
        mu: f64,
        a: f64,
        e: f64,
        varpi: f64,
        lambda0: f64,
        softening: f64,
    ) -> Orbit {
        Orbit {
            name: name.to_string(),
            mu,
            a,
            e,
            varpi,
            lambda0,
            n: mean_motion(mu, a),
            softening,
            passive: false,
        }
    }

    /// Eccentric anomaly for mean anomaly `m` (Newton from E = M + e sin M).
    pub fn eccentric_anomaly(&self, m: f64) -> f64 {
        let e = self.e;
        let m = m.rem_euclid(std::f64::consts::TAU);
        let mut big_e = if e < 0.8 { m } else { std::f64::consts::PI };
        for _ in 0..50 {
            let f = big_e - e * big_e.sin() - m;
            let d = f / (1.0 - e * big_e.cos());
            big_e -= d;
            if d.abs() < 1e-15 {
                break;
            }
        }
        big_e
    }

    /// Position and velocity at code time `t`.
    pub fn state(&self, t: f64) -> State {
        let m = self.lambda0 + self.n * t - self.varpi;
        let big_e = self.eccentric_anomaly(m);
        let (se, ce) = big_e.sin_cos();
        let b = self.a * (1.0 - self.e * self.e).sqrt();
        let edot = self.n / (1.0 - self.e * ce);
        // In the orbit's frame (pericentre on +x), then turned by ϖ.
        let pos = DVec2::new(self.a * (ce - self.e), b * se);
        let vel = DVec2::new(-self.a * se, b * ce) * edot;
        let turn = DMat2::from_angle(self.varpi);
        State {
            pos: turn * pos,
            vel: turn * vel,
        }
    }

    /// Specific orbital angular momentum h = sqrt(G M (1+μ) a (1 − e²)).
    pub fn angular_momentum(&self) -> f64 {
        self.n * self.a * self.a * (1.0 - self.e * self.e).sqrt()
    }

    /// ȧ and ė from the disc's mean torque τ and power P per unit mass:
    /// E = −G M_t/(2a) ⇒ ȧ = 2a² P/(G M_t); h² = G M_t a (1−e²) ⇒ ė from ḣ = τ and ȧ.
    /// ė is `None` for a circular orbit (undefined there).
    pub fn adot_edot(&self, torque: f64, power: f64) -> (f64, Option<f64>) {
        let gm = self.n * self.n * self.a.powi(3);
        let adot = 2.0 * self.a * self.a * power / gm;
        let h = self.angular_momentum();
        if self.e <= 0.0 {
            return (adot, None);
        }
        // e² = 1 − h²/(G M_t a)  ⇒  2 e ė = −2 h τ/(G M_t a) + h² ȧ/(G M_t a²)
        let edot = (-2.0 * h * torque / (gm * self.a) + h * h * adot / (gm * self.a * self.a))
            / (2.0 * self.e);
        (adot, Some(edot))
    }
}

/// n = sqrt(G M (1 + μ) / a³) in code units (G = M = 1).
pub fn mean_motion(mu: f64, a: f64) -> f64 {
    ((1.0 + mu) / (a * a * a)).sqrt()
}

/// An angle wrapped to (−π, π].
pub fn wrap_angle(p: f64) -> f64 {
    let mut p = p.rem_euclid(TAU);
    if p > PI {
        p -= TAU;
    }
    p
}

/// Every planet of a configuration, then every passive particle, in config order.
pub fn orbits_of(cfg: &Config) -> Result<Vec<Orbit>> {
    let axes = cfg.planet_semi_major_axes()?;
    let mut out: Vec<Orbit> = cfg
        .planets
        .iter()
        .zip(&axes)
        .map(|(p, &a)| Orbit::new(&p.name, p.mass, a, p.e, p.varpi, p.lambda0, p.softening))
        .collect();
    for q in &cfg.passives {
        let orbit = if let Some(shadow) = &q.shadow {
            let p = out
                .iter()
                .find(|o| !o.passive && &o.name == shadow)
                .ok_or_else(|| {
                    Error::field(
                        &format!("passive.{}.shadow", q.name),
                        shadow,
                        "the name of a planet",
                    )
                })?;
            Orbit {
                name: q.name.clone(),
                mu: 0.0,
                softening: q.softening.unwrap_or(p.softening),
                passive: true,
                ..p.clone()
            }
        } else {
            let a = q.a.ok_or_else(|| {
                Error::field(
                    &format!("passive.{}.a", q.name),
                    "unset",
                    "give `a` or `shadow`",
                )
            })?;
            Orbit {
                name: q.name.clone(),
                mu: 0.0,
                a,
                e: q.e,
                varpi: q.varpi,
                lambda0: q.lambda0,
                n: mean_motion(q.mu.unwrap_or(0.0), a),
                softening: q.softening.unwrap_or(0.6),
                passive: true,
            }
        };
        out.push(orbit);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn circular_orbit_is_uniform_rotation() {
        let o = Orbit::new("B", 1e-5, 1.0, 0.0, 0.0, 0.3, 0.6);
        for &t in &[0.0, 1.0, 17.5, 6283.0] {
            let s = o.state(t);
            let l = 0.3 + o.n * t;
            assert!((s.pos.x - l.cos()).abs() < 1e-12 && (s.pos.y - l.sin()).abs() < 1e-12);
            assert!((s.vel.x + o.n * l.sin()).abs() < 1e-12);
        }
    }

    #[test]
    fn eccentric_orbit_conserves_energy_and_angular_momentum() {
        // Vis-viva and h = x v_y − y v_x hold at every phase to round-off.
        let o = Orbit::new("B", 1e-5, 1.0, 0.3, 0.7, 0.2, 0.6);
        let gm = 1.0 + 1e-5;
        for k in 0..100 {
            let s = o.state(k as f64 * 0.37);
            let r = s.pos.length();
            let v2 = s.vel.length_squared();
            assert!((v2 - gm * (2.0 / r - 1.0 / o.a)).abs() < 1e-12);
            let h = s.pos.perp_dot(s.vel);
            assert!((h - o.angular_momentum()).abs() < 1e-12);
        }
        // Pericentre at λ = ϖ lies at distance a(1 − e) in direction ϖ.
        let o2 = Orbit::new("B", 0.0, 2.0, 0.1, 1.0, 1.0, 0.6);
        let s = o2.state(0.0);
        assert!(
            (s.pos.x - 1.8 * 1.0f64.cos()).abs() < 1e-12
                && (s.pos.y - 1.8 * 1.0f64.sin()).abs() < 1e-12
        );
    }
}
