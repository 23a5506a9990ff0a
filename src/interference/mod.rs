//! Interference experiments of the paper's Sec. 3: a pair and its single-planet
//! runs as members of one ensemble (one clock, one dt sequence), and scans of them.
//!
//! Design:
//! - One pair configuration is the input. The roles are set by semi-major axis
//!   (inner = "B", outer = "A", whatever the names), m from the period ratio.
//! - The runs compared are built by editing `Config` structs: the pair as given;
//!   B alone (the outer planet removed); A alone with a massless passive particle
//!   on B's orbit whose mean motion uses B's mass (`Passive.mu`), so it moves
//!   exactly like the removed planet. Semi-major axes are resolved first, so a
//!   planet given by `period_ratio` keeps its orbit when its reference is removed.
//! - Every member's window sums use `run`'s `WindowSums` (intervals whose midpoint
//!   lies in the window); all members share the clock, so their windows coincide
//!   and the difference pair − single holds no time-discretisation noise.
//! - `lindblad interference` and the flags of both commands are in `cli`; the scan's
//!   points, batch folders, tasks and collect in `scan`; `resume` runs an ensemble
//!   with checkpoints, so both commands continue bit for bit after a kill; `members`
//!   writes each member as a run folder of its own.

pub mod cli;
pub mod comparison;
pub mod members;
mod outputs;
pub mod resume;
pub mod scan;

use crate::config::{Config, Passive, Planet, ORBIT};
use crate::error::{Error, Result};
use crate::gpu::Gpu;
use crate::hydro::Ensemble;
use crate::pair::Roles;
use crate::planets::wrap_angle;
use crate::run::outputs::{in_window, interval_values, WindowSums};
use std::f64::consts::PI;
use std::sync::Arc;

/// A planet with its semi-major axis resolved (no `period_ratio`/`relative_to`).
fn resolved(p: &Planet, a: f64) -> Planet {
    Planet {
        a: Some(a),
        period_ratio: None,
        relative_to: None,
        ..p.clone()
    }
}

/// Validate a constructed configuration exactly as a file would be.
fn checked(cfg: Config) -> Result<Config> {
    Config::from_toml_str(&cfg.to_toml_string(), "constructed member")
}

/// B alone: the pair's configuration with the outer planet (and any passive) removed.
pub fn single_inner(cfg: &Config, r: &Roles) -> Result<Config> {
    let mut c = cfg.clone();
    c.planets = vec![resolved(&cfg.planets[r.inner], r.a_b)];
    c.passives.clear();
    checked(c)
}

/// Name of the passive particle that shadows B in the A-alone run.
pub fn passive_name(r: &Roles) -> String {
    format!("{}_passive", r.b)
}

/// A alone plus a massless passive particle with B's elements and mean motion.
pub fn single_outer(cfg: &Config, r: &Roles) -> Result<Config> {
    let pb = &cfg.planets[r.inner];
    let mut c = cfg.clone();
    c.planets = vec![resolved(&cfg.planets[r.outer], r.a_a)];
    c.passives = vec![Passive {
        name: passive_name(r),
        shadow: None,
        a: Some(r.a_b),
        e: pb.e,
        varpi: pb.varpi,
        lambda0: pb.lambda0,
        softening: Some(pb.softening),
        mu: Some(pb.mass),
    }];
    checked(c)
}

/// The pair rotated to resonant angle Q (docs/physics.md): A unchanged, λ0_B = ϖ_B =
/// (m λ0_A − Q)/m, which is the convention's ϖ_B = −Q/m for the paper's λ0_A = 0 and
/// gives Q = m λ_A − (m−1) λ_B − ϖ_B = Q exactly at t = 0 for any λ0_A.
pub fn at_q(cfg: &Config, r: &Roles, q: f64) -> Result<Config> {
    let mut c = cfg.clone();
    let axes = cfg.planet_semi_major_axes()?;
    // Resolve both axes so that moving B cannot move A (a period_ratio reference).
    for (k, p) in c.planets.iter_mut().enumerate() {
        *p = resolved(p, axes[k]);
    }
    let mf = r.m as f64;
    let vb = (mf * cfg.planets[r.outer].lambda0 - q) / mf;
    c.planets[r.inner].varpi = vb;
    c.planets[r.inner].lambda0 = vb;
    checked(c)
}

/// The unperturbed disc with the same passive particle: what the passive feels
/// from the axisymmetric disc on a discrete grid (large and fluctuating where the
/// softening length is not well above the cell size, zero on average). Subtracting
/// it from the A-alone passive torque leaves A's waves alone, exactly (the torque is
/// linear in Σ and the particle's positions are identical).
pub fn empty_disc(cfg: &Config, r: &Roles) -> Result<Config> {
    let mut c = single_outer(cfg, r)?;
    c.planets.clear();
    checked(c)
}

/// One sample interval of one member: start and end time, and per body the
/// instantaneous torque and power at the start and their means over the interval.
#[derive(Debug, Clone)]
pub struct Sample {
    pub t_start: f64,
    pub t_end: f64,
    /// [member][body] = (torque, power, torque_mean, power_mean)
    pub bodies: Vec<Vec<[f64; 4]>>,
}

impl Sample {
    /// The sample of one interval the ensemble reported.
    pub fn of(r: &crate::hydro::IntervalReport) -> Sample {
        Sample {
            t_start: r.t_start,
            t_end: r.t_end,
            bodies: (0..r.bodies.len()).map(|b| interval_values(r, b)).collect(),
        }
    }
}

/// What an ensemble run leaves: the ensemble (final state), window sums per member,
/// and every sample interval.
pub struct EnsembleRun {
    pub ens: Ensemble,
    pub windows: Vec<WindowSums>,
    pub samples: Vec<Sample>,
}

/// The `[run]` every member shares (one ensemble is one clock): member 0's, once each
/// member is checked against it.
pub fn shared_clock(configs: &[Config]) -> Result<Config> {
    let cfg0 = configs
        .first()
        .ok_or_else(|| Error::Input("an ensemble needs at least one member".into()))?
        .clone();
    for (k, c) in configs.iter().enumerate() {
        if c.run != cfg0.run {
            return Err(Error::Input(format!(
                "ensemble member {k}: [run] differs from member 0 (members share one clock)"
            )));
        }
    }
    Ok(cfg0)
}

/// Run `configs` as one ensemble for `configs[0].run.orbits`; `progress` sees
/// (intervals done, total).
pub fn run_ensemble(
    gpu: Arc<Gpu>,
    configs: Vec<Config>,
    progress: &mut dyn FnMut(u64, u64),
) -> Result<EnsembleRun> {
    let cfg0 = shared_clock(&configs)?;
    let mut ens = Ensemble::new(gpu, configs)?;
    let nr = ens.radii.nr;
    let mut windows: Vec<WindowSums> = ens
        .members
        .iter()
        .map(|m| WindowSums::new(cfg0.window_orbits(), m.orbits.len(), nr))
        .collect();
    let mut samples = Vec::new();
    let (total, per) = cfg0.sample_intervals();
    while ens.interval < total {
        let count = per.min(total - ens.interval);
        ens.advance(count, &mut |r| {
            for (b, w) in windows.iter_mut().enumerate() {
                w.add_member(r, b);
            }
            samples.push(Sample::of(r));
            Ok(())
        })?;
        progress(ens.interval, total);
    }
    Ok(EnsembleRun {
        ens,
        windows,
        samples,
    })
}

/// Index of body `name` in member `b`.
pub fn body_index(ens: &Ensemble, b: usize, name: &str) -> Result<usize> {
    ens.members[b]
        .orbits
        .iter()
        .position(|o| o.name == name)
        .ok_or_else(|| Error::Run(format!("member {b} has no body `{name}`")))
}

/// Statistics of one body's torque over the window's intervals.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct WindowStats {
    /// Window mean (∫τ dt / Δt, the same as the window sums give).
    pub mean: f64,
    /// rms of the instantaneous torque sampled at the intervals' starts.
    pub rms: f64,
    /// Standard error of the mean from the scatter of the interval means,
    /// sd / sqrt(N) (treats intervals as independent: conservative for a periodic
    /// signal averaged over whole periods).
    pub stderr: f64,
    pub intervals: usize,
}

/// Window statistics of one torque: `value` picks it out of each sample as
/// (instantaneous, interval mean), e.g. pair minus single; the samples whose midpoint
/// lies in `window` (orbits) count.
pub fn window_stats(
    samples: &[Sample],
    window: [f64; 2],
    value: &dyn Fn(&Sample) -> (f64, f64),
) -> WindowStats {
    let mut inst2 = 0.0;
    let mut means = Vec::new();
    let mut weighted = 0.0;
    let mut dur = 0.0;
    for s in samples {
        if !in_window(s.t_start, s.t_end, window) {
            continue;
        }
        let (inst, mean) = value(s);
        inst2 += inst * inst;
        means.push(mean);
        weighted += mean * (s.t_end - s.t_start);
        dur += s.t_end - s.t_start;
    }
    let n = means.len();
    if n == 0 {
        return WindowStats::default();
    }
    let avg = means.iter().sum::<f64>() / n as f64;
    let var = if n > 1 {
        means.iter().map(|x| (x - avg).powi(2)).sum::<f64>() / (n - 1) as f64
    } else {
        0.0
    };
    WindowStats {
        mean: weighted / dur,
        rms: (inst2 / n as f64).sqrt(),
        stderr: (var / n as f64).sqrt(),
        intervals: n,
    }
}

/// n = 1 projection of τ(Q) sampled at N equally spaced Q_k = 2πk/N:
/// A = (1/π)∫τ sin Q dQ, B = (1/π)∫τ cos Q dQ by the rectangle rule (exact for
/// harmonics below N/2). Returns (A, B, amplitude, phase) with
/// τ ≈ A sin Q + B cos Q = amplitude cos(Q − phase).
pub fn project_n1(q: &[f64], tau: &[f64]) -> (f64, f64, f64, f64) {
    let n = q.len().max(1) as f64;
    let (mut a, mut b) = (0.0, 0.0);
    for (&qk, &t) in q.iter().zip(tau) {
        a += t * qk.sin();
        b += t * qk.cos();
    }
    a *= 2.0 / n;
    b *= 2.0 / n;
    (a, b, a.hypot(b), wrap_angle(a.atan2(b)))
}

/// The equally spaced resonant angles of a `--q-points N` scan.
pub fn q_points(n: usize) -> Vec<f64> {
    (0..n).map(|k| 2.0 * PI * k as f64 / n as f64).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn projection_recovers_a_first_harmonic() {
        let q = q_points(8);
        let (amp, ph) = (2.5e-8, 0.7);
        let tau: Vec<f64> = q
            .iter()
            .map(|&x| amp * (x - ph).cos() + 1e-8 + 3e-9 * (2.0 * x).sin())
            .collect();
        let (_, _, a, p) = project_n1(&q, &tau);
        assert!((a / amp - 1.0).abs() < 1e-12, "{a}");
        assert!((p - ph).abs() < 1e-12, "{p}");
    }
}
