//! End-state rules, applied to the last `run.average_last` of the run.
//!
//! In order:
//! 1. `escaped`: the least-squares drift of the period ratio across the window,
//!    |slope|·(window length), exceeds `run.escape_drift` (default 2e-3). This is
//!    tested first because Q can stay bounded while the period ratio drifts away
//!    (Fig. array2, top row: mn' − (m−1)n is cancelled by ϖ̇_B).
//! 2. `circulation`: Q (unwrapped) makes at least one net turn, or its range
//!    reaches 2π: z = e e^{iQ} encircles e = 0. Note that the overstable
//!    finite-amplitude cycles about the resonant fixed point (Fig. array2 middle
//!    row, Fig. pr1) grow until they enclose e = 0, so by this rule they are
//!    `circulation` although e and the period ratio oscillate about stationary
//!    means as in a libration (the paper calls them librations; see
//!    docs/dynamics.md). `centre_offset` (|⟨z⟩|/⟨|z − ⟨z⟩|⟩) is reported to help
//!    tell the two apart by eye but does not separate them cleanly (0.45 for
//!    array2-100 vs 0.55 for array3-neg-200), so it is not used.
//! 3. `fixed-point`: range of Q < `run.fixed_q_range` (0.1 rad) and
//!    (e_max − e_min)/e_mean < `run.fixed_e_rel_range` (0.1).
//! 4. `libration`: otherwise (bounded Q, finite amplitude).

use super::params::RunConfig;
use serde::Serialize;

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum State {
    FixedPoint,
    Libration,
    Circulation,
    Escaped,
}

impl State {
    pub fn as_str(&self) -> &'static str {
        match self {
            State::FixedPoint => "fixed-point",
            State::Libration => "libration",
            State::Circulation => "circulation",
            State::Escaped => "escaped",
        }
    }
}

/// What the rules look at, measured over the window.
#[derive(Debug, Clone, Copy, Default, Serialize)]
pub struct WindowStats {
    pub t_from: f64,
    pub t_to: f64,
    pub samples: usize,
    pub e_mean: f64,
    pub e_min: f64,
    pub e_max: f64,
    pub e_final: f64,
    pub period_ratio_mean: f64,
    pub period_ratio_min: f64,
    pub period_ratio_max: f64,
    pub period_ratio_final: f64,
    /// Fitted slope × window length.
    pub period_ratio_drift: f64,
    pub q_min: f64,
    pub q_max: f64,
    pub q_range: f64,
    /// Net turns of Q (signed).
    pub q_wraps: f64,
    /// Circular mean of Q (rad).
    pub q_mean: f64,
    pub n_inner_mean: f64,
    pub n_outer_mean: f64,
    pub e_outer_mean: f64,
    /// |⟨z⟩| / ⟨|z − ⟨z⟩|⟩ for z = e e^{iQ}: ≪ 1 for a rotation about the origin.
    pub centre_offset: f64,
}

pub fn classify(w: &WindowStats, run: &RunConfig) -> State {
    if w.period_ratio_drift.abs() > run.escape_drift {
        State::Escaped
    } else if w.q_wraps.abs() >= 1.0 || w.q_range >= std::f64::consts::TAU {
        State::Circulation
    } else if w.q_range < run.fixed_q_range
        && (w.e_max - w.e_min) < run.fixed_e_rel_range * w.e_mean.max(1e-300)
    {
        State::FixedPoint
    } else {
        State::Libration
    }
}

/// Window statistics from uniform samples (t, period ratio, e, Q wrapped,
/// n_in, n_out, e_outer). Q is unwrapped by continuity, which needs the samples
/// to be dense compared with the rotation of Q (|ΔQ| < π per sample).
pub fn window_stats(rows: &[[f64; 7]]) -> WindowStats {
    let n = rows.len();
    if n == 0 {
        return WindowStats::default();
    }
    let mut w = WindowStats {
        t_from: rows[0][0],
        t_to: rows[n - 1][0],
        samples: n,
        e_min: f64::INFINITY,
        e_max: f64::NEG_INFINITY,
        period_ratio_min: f64::INFINITY,
        period_ratio_max: f64::NEG_INFINITY,
        ..Default::default()
    };
    for r in rows {
        w.e_mean += r[2];
        w.e_min = w.e_min.min(r[2]);
        w.e_max = w.e_max.max(r[2]);
        w.period_ratio_mean += r[1];
        w.period_ratio_min = w.period_ratio_min.min(r[1]);
        w.period_ratio_max = w.period_ratio_max.max(r[1]);
        w.n_inner_mean += r[4];
        w.n_outer_mean += r[5];
        w.e_outer_mean += r[6];
    }
    let nf = n as f64;
    w.e_mean /= nf;
    w.period_ratio_mean /= nf;
    w.n_inner_mean /= nf;
    w.n_outer_mean /= nf;
    w.e_outer_mean /= nf;
    w.e_final = rows[n - 1][2];
    w.period_ratio_final = rows[n - 1][1];
    w.centre_offset = centre_offset(rows);
    w.period_ratio_drift = period_ratio_slope(rows) * (w.t_to - w.t_from);
    (w.q_min, w.q_max, w.q_wraps) = unwrapped_q(rows);
    w.q_range = w.q_max - w.q_min;
    w.q_mean = circular_mean_q(rows);
    w
}

/// |⟨z⟩| / ⟨|z − ⟨z⟩|⟩ for z = e e^{iQ} over the samples: how far the centre of the
/// path in the (e cos Q, e sin Q) plane lies from the origin, in units of the path's
/// mean distance from that centre (infinite when every sample is at the centre).
fn centre_offset(rows: &[[f64; 7]]) -> f64 {
    let nf = rows.len() as f64;
    let (mut zx, mut zy) = (0.0, 0.0);
    for r in rows {
        zx += r[2] * r[3].cos();
        zy += r[2] * r[3].sin();
    }
    let (zx, zy) = (zx / nf, zy / nf);
    let mut radius = 0.0;
    for r in rows {
        radius += (r[2] * r[3].cos() - zx).hypot(r[2] * r[3].sin() - zy);
    }
    radius /= nf;
    if radius > 0.0 {
        zx.hypot(zy) / radius
    } else {
        f64::INFINITY
    }
}

/// The least-squares slope of the period ratio against time (0 when all samples
/// share one time).
fn period_ratio_slope(rows: &[[f64; 7]]) -> f64 {
    let t0 = rows[0][0];
    let (mut st, mut sp, mut stt, mut stp) = (0.0, 0.0, 0.0, 0.0);
    for r in rows {
        let t = r[0] - t0;
        st += t;
        sp += r[1];
        stt += t * t;
        stp += t * r[1];
    }
    let nf = rows.len() as f64;
    let denom = nf * stt - st * st;
    if denom > 0.0 {
        (nf * stp - st * sp) / denom
    } else {
        0.0
    }
}

/// Q unwrapped by continuity (each step taken as the one of least size modulo 2π):
/// its minimum, its maximum and its net turns over the window.
fn unwrapped_q(rows: &[[f64; 7]]) -> (f64, f64, f64) {
    let mut q = rows[0][3];
    let (mut qmin, mut qmax) = (q, q);
    for (k, r) in rows.iter().enumerate() {
        if k > 0 {
            let mut d = r[3] - rows[k - 1][3];
            d -= std::f64::consts::TAU * (d / std::f64::consts::TAU).round();
            q += d;
        }
        qmin = qmin.min(q);
        qmax = qmax.max(q);
    }
    (qmin, qmax, (q - rows[0][3]) / std::f64::consts::TAU)
}

/// The direction of the mean of the unit vectors at Q: the mean of an angle.
fn circular_mean_q(rows: &[[f64; 7]]) -> f64 {
    let (mut cs, mut sn) = (0.0, 0.0);
    for r in rows {
        cs += r[3].cos();
        sn += r[3].sin();
    }
    sn.atan2(cs)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rows(f: impl Fn(f64) -> (f64, f64, f64)) -> Vec<[f64; 7]> {
        (0..2000)
            .map(|k| {
                let t = k as f64;
                let (pr, e, q) = f(t);
                let qw = (q + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU)
                    - std::f64::consts::PI;
                [t, pr, e, qw, 0.0, 0.0, 0.0]
            })
            .collect()
    }

    /// Synthetic windows with known character land in the right class.
    #[test]
    fn rules_on_synthetic_windows() {
        let run = RunConfig::default();
        let fixed = window_stats(&rows(|_| (2.005, 0.03, 0.37)));
        assert_eq!(classify(&fixed, &run), State::FixedPoint);
        let lib = window_stats(&rows(|t| {
            (
                2.005,
                0.03 + 0.01 * (0.05 * t).sin(),
                0.8 * (0.05 * t).cos(),
            )
        }));
        assert_eq!(classify(&lib, &run), State::Libration);
        assert!((lib.q_range - 1.6).abs() < 0.01);
        let circ = window_stats(&rows(|t| (2.03, 0.01, 0.03 * t)));
        assert_eq!(classify(&circ, &run), State::Circulation);
        assert!(circ.centre_offset < 0.05);
        assert!((circ.q_wraps - 0.03 * 1999.0 / std::f64::consts::TAU).abs() < 1e-9);
        // Bounded Q with a drifting period ratio is an escape (Fig. array2 top).
        let esc = window_stats(&rows(|t| (2.0 - 1e-5 * t, 0.01, 0.1)));
        assert_eq!(classify(&esc, &run), State::Escaped);
    }
}
