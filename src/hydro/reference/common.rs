//! What `shaders/common.wgsl` holds, on the reference's side: one member's grid and
//! disc with the ghost rows' rules, and the limiters the remaps share.

use crate::config::{Boundary, Config};
use crate::hydro::profiles::{Disc, Radii};

/// The grid and disc of one member, and the ghost rows' rules.
pub(super) struct Mesh<'a> {
    pub(super) cfg: &'a Config,
    pub(super) g: Radii,
    pub(super) disc: Disc,
    /// Σ of the ghost row inside r_min over Σ of row 0, and outside r_max over row nr − 1.
    pub(super) ghost: (f64, f64),
}

impl<'a> Mesh<'a> {
    pub(super) fn new(cfg: &'a Config) -> Mesh<'a> {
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
    pub(super) fn nr(&self) -> i64 {
        self.g.nr as i64
    }
    pub(super) fn at(&self, j: i64, i: i64) -> usize {
        let n = self.g.nphi as i64;
        (j * n + i.rem_euclid(n)) as usize
    }
    pub(super) fn rc(&self, j: i64) -> f64 {
        self.g.centre(j)
    }
    pub(super) fn rf(&self, j: i64) -> f64 {
        self.g.face(j)
    }
    pub(super) fn omega0(&self, r: f64) -> f64 {
        self.disc.vphi(r) / r
    }
}

/// van Leer's harmonic slope from the three values around a cell.
pub(super) fn van_leer(qm: f64, q: f64, qp: f64) -> f64 {
    let (a, b) = (q - qm, qp - q);
    if a * b <= 0.0 {
        0.0
    } else {
        2.0 * a * b / (a + b)
    }
}

/// Colella & Woodward (1984): the monotonised slope (Eq. 1.8).
pub(super) fn ppm_slope(qm: f64, q: f64, qp: f64) -> f64 {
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
pub(super) fn ppm_mean(q: f64, mut al: f64, mut ar: f64, c: f64) -> f64 {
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
