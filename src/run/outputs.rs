//! What a run writes as it goes: torques.csv lines, the averaging-window sums,
//! snapshots, frames and the torque profile.

use crate::config::ORBIT;
use crate::error::{Error, Result};
use crate::hydro::profiles::Radii;
use crate::hydro::{Ensemble, IntervalReport};
use crate::output::append::AppendLog;
use crate::output::atomic::write_atomic;
use crate::output::frames::{frame_range, write_frames, Frame, Marker};
use crate::output::npy::write_npy_f32;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Names of every body of member 0: planets then passives, in config order.
pub fn body_names(ens: &Ensemble) -> Vec<String> {
    member_body_names(ens, 0)
}

/// Names of every body of member `b`: planets then passives, in config order.
pub fn member_body_names(ens: &Ensemble, b: usize) -> Vec<String> {
    ens.members[b]
        .orbits
        .iter()
        .map(|o| o.name.clone())
        .collect()
}

/// The torques.csv header line (with its newline).
pub fn torques_header(names: &[String]) -> String {
    let mut h = String::from("t,orbit");
    for n in names {
        h.push_str(&format!(
            ",{n}_torque,{n}_power,{n}_torque_mean,{n}_power_mean"
        ));
    }
    h.push('\n');
    h
}

/// Per body of member `b` in the interval `r`: the instantaneous torque and power at
/// the interval's start and their means over the interval (∫ dt / Δt).
pub fn interval_values(r: &IntervalReport, b: usize) -> Vec<[f64; 4]> {
    let span = r.t_end - r.t_start;
    r.bodies[b]
        .iter()
        .map(|f| [f.torque, f.power, f.torque_dt / span, f.power_dt / span])
        .collect()
}

/// One torques.csv line: the interval's start time and orbit, then per body its
/// `interval_values`. Floats in Rust's shortest round-trip form, so the bytes depend
/// only on the values.
pub fn torques_row<'a>(t_start: f64, values: impl IntoIterator<Item = &'a [f64; 4]>) -> String {
    let mut s = format!("{},{}", t_start, t_start / ORBIT);
    for v in values {
        s.push_str(&format!(",{:e},{:e},{:e},{:e}", v[0], v[1], v[2], v[3]));
    }
    s.push('\n');
    s
}

/// One torques.csv line for member 0 of the interval `r` (`torques_row`).
pub fn torques_line(r: &IntervalReport) -> String {
    torques_row(r.t_start, &interval_values(r, 0))
}

/// A whole torques.csv: the header for the bodies `names`, then a line per row of
/// `rows`, each the interval's start time and its bodies' values in `names`' order.
pub fn write_torques<'a, R, V>(path: &Path, names: &[String], rows: R) -> Result<()>
where
    R: IntoIterator<Item = (f64, V)>,
    V: IntoIterator<Item = &'a [f64; 4]>,
{
    let mut s = torques_header(names);
    for (t_start, values) in rows {
        s.push_str(&torques_row(t_start, values));
    }
    write_atomic(path, s.as_bytes())
}

/// torques.csv for appending: a new file with `header`, or with `keep` (a
/// checkpoint's length of it) the file cut back to that length; its length after each
/// flush is what a checkpoint records.
pub fn open_torque_log(path: &Path, header: &str, keep: Option<u64>) -> Result<AppendLog> {
    let Some(len) = keep else {
        return AppendLog::create(path, header.as_bytes());
    };
    let have = std::fs::metadata(path)
        .map_err(|e| Error::Run(format!("{}: {e}", path.display())))?
        .len();
    if have < len {
        return Err(Error::Run(format!(
            "{} holds {have} bytes but the checkpoint recorded {len}",
            path.display()
        )));
    }
    AppendLog::cut_to(path, len)
}

/// Whether the sample interval from `t_start` to `t_end` (code time) counts towards
/// `window` (orbits): its midpoint lies in the window, ends included.
pub fn in_window(t_start: f64, t_end: f64, window: [f64; 2]) -> bool {
    let mid = 0.5 * (t_start + t_end) / ORBIT;
    mid >= window[0] && mid <= window[1]
}

/// f64 sums over the sample intervals whose midpoint lies in the window (`in_window`).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct WindowSums {
    /// Window asked for, in orbits.
    pub requested: [f64; 2],
    /// Start of the first and end of the last interval taken (code time).
    pub t0: Option<f64>,
    pub t1: Option<f64>,
    pub intervals: u64,
    /// Σ Δt of the intervals taken.
    pub duration: f64,
    /// Per body: Σ ∫τ dt, Σ ∫P dt.
    pub torque_dt: Vec<f64>,
    pub power_dt: Vec<f64>,
    /// Per body, per row: Σ ∫τ_row dt.
    pub rows: Vec<Vec<f64>>,
}

impl WindowSums {
    pub fn new(requested: [f64; 2], nbody: usize, nr: usize) -> WindowSums {
        WindowSums {
            requested,
            t0: None,
            t1: None,
            intervals: 0,
            duration: 0.0,
            torque_dt: vec![0.0; nbody],
            power_dt: vec![0.0; nbody],
            rows: vec![vec![0.0; nr]; nbody],
        }
    }

    /// Add member 0's interval if its midpoint is inside the window.
    pub fn add(&mut self, r: &IntervalReport) {
        self.add_member(r, 0)
    }

    /// Add member `b`'s interval if its midpoint is inside the window (ensembles
    /// whose members are compared: pair vs single runs).
    pub fn add_member(&mut self, r: &IntervalReport, b: usize) {
        if !in_window(r.t_start, r.t_end, self.requested) {
            return;
        }
        if self.t0.is_none() {
            self.t0 = Some(r.t_start);
        }
        self.t1 = Some(r.t_end);
        self.intervals += 1;
        self.duration += r.t_end - r.t_start;
        for (k, b) in r.bodies[b].iter().enumerate() {
            self.torque_dt[k] += b.torque_dt;
            self.power_dt[k] += b.power_dt;
            for (acc, v) in self.rows[k].iter_mut().zip(&b.torque_dt_rows) {
                *acc += v;
            }
        }
    }

    /// Mean torque and power of body k over the window, once it has begun.
    pub fn means(&self, k: usize) -> Option<(f64, f64)> {
        (self.duration > 0.0).then(|| {
            (
                self.torque_dt[k] / self.duration,
                self.power_dt[k] / self.duration,
            )
        })
    }

    /// The window actually used, in orbits.
    pub fn used_orbits(&self) -> Option<[f64; 2]> {
        Some([self.t0? / ORBIT, self.t1? / ORBIT])
    }

    /// Exact serialisation: every float as its IEEE bits.
    pub fn to_bits(&self) -> WindowBits {
        WindowBits {
            requested: self.requested.map(f64::to_bits),
            t0: self.t0.map(f64::to_bits),
            t1: self.t1.map(f64::to_bits),
            intervals: self.intervals,
            duration: self.duration.to_bits(),
            torque_dt: bits(&self.torque_dt),
            power_dt: bits(&self.power_dt),
            rows: self.rows.iter().map(|r| bits(r)).collect(),
        }
    }

    pub fn from_bits(w: &WindowBits) -> WindowSums {
        WindowSums {
            requested: w.requested.map(f64::from_bits),
            t0: w.t0.map(f64::from_bits),
            t1: w.t1.map(f64::from_bits),
            intervals: w.intervals,
            duration: f64::from_bits(w.duration),
            torque_dt: floats(&w.torque_dt),
            power_dt: floats(&w.power_dt),
            rows: w.rows.iter().map(|r| floats(r)).collect(),
        }
    }
}

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct WindowBits {
    pub requested: [u64; 2],
    pub t0: Option<u64>,
    pub t1: Option<u64>,
    pub intervals: u64,
    pub duration: u64,
    pub torque_dt: Vec<u64>,
    pub power_dt: Vec<u64>,
    pub rows: Vec<Vec<u64>>,
}

pub fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

pub fn floats(v: &[u64]) -> Vec<f64> {
    v.iter().map(|&x| f64::from_bits(x)).collect()
}

/// A run's torque_profile.csv: `write_profile_columns` with member 0's bodies'
/// window-mean row torques; only the header before the window begins.
pub fn write_torque_profile(path: &Path, ens: &Ensemble, w: &WindowSums) -> Result<()> {
    let begun = w.duration > 0.0;
    let cols: Vec<(String, Vec<f64>)> = body_names(ens)
        .into_iter()
        .zip(&w.rows)
        .map(|(n, rows)| match begun {
            true => (n, rows.iter().map(|x| x / w.duration).collect()),
            false => (n, Vec::new()),
        })
        .collect();
    write_profile_columns(path, &ens.radii, &cols, begun)
}

/// torque_profile.csv (a run's and an interference run's): r, then per column of
/// window-mean row torques `<name>_dtau_dr` (row torque / Δr) and `<name>_tau_cumulative`
/// (τ(<r) from r_min); a line per row when `with_rows`, else the header alone.
pub fn write_profile_columns(
    path: &Path,
    g: &Radii,
    cols: &[(String, Vec<f64>)],
    with_rows: bool,
) -> Result<()> {
    let mut s = String::from("r");
    for (n, _) in cols {
        s.push_str(&format!(",{n}_dtau_dr,{n}_tau_cumulative"));
    }
    s.push('\n');
    let mut cum = vec![0.0; cols.len()];
    let rows = if with_rows { g.nr } else { 0 };
    for j in 0..rows {
        s.push_str(&format!("{}", g.centre(j as i64)));
        for (c, (_, v)) in cum.iter_mut().zip(cols) {
            *c += v[j];
            s.push_str(&format!(",{:e},{:e}", v[j] / g.dr, *c));
        }
        s.push('\n');
    }
    write_atomic(path, s.as_bytes())
}

/// Σ/Σ_init − 1 of member 0 (Σ_init = Σ0 r^-s at each row), f32, j*nphi + i.
pub fn perturbation(ens: &Ensemble, sigma: &[f64]) -> Vec<f32> {
    perturbation_of(ens, 0, sigma)
}

/// Σ/Σ_init − 1 of member `b`, from that member's Σ (nr·nphi values).
pub fn perturbation_of(ens: &Ensemble, b: usize, sigma: &[f64]) -> Vec<f32> {
    let g = &ens.radii;
    let disc = &ens.members[b].disc;
    let mut out = Vec::with_capacity(g.nr * g.nphi);
    for j in 0..g.nr {
        let s0 = disc.sigma(g.centre(j as i64));
        for i in 0..g.nphi {
            out.push((sigma[j * g.nphi + i] / s0 - 1.0) as f32);
        }
    }
    out
}

/// snapshots/snap_NNNN.npy: float32 (3, nr, nphi) = Σ, v_r, v_φ of member 0.
/// Returns Σ (f64) for the frames.
pub fn write_snapshot(dir: &Path, index: usize, ens: &Ensemble, write: bool) -> Result<Vec<f64>> {
    let (sig, vr, vphi) = ens.primitive_fields();
    let g = &ens.radii;
    let n = g.nr * g.nphi;
    if write {
        let mut data = Vec::with_capacity(3 * n);
        for f in [&sig, &vr, &vphi] {
            data.extend(f[..n].iter().map(|&x| x as f32));
        }
        write_npy_f32(
            &dir.join(format!("snap_{index:04}.npy")),
            &[3, g.nr, g.nphi],
            &data,
        )?;
    }
    Ok(sig[..n].to_vec())
}

/// snapshots/times.csv: index, t, orbit of every snapshot so far.
pub fn write_times(dir: &Path, times: &[f64]) -> Result<()> {
    let mut s = String::from("index,t,orbit\n");
    for (k, t) in times.iter().enumerate() {
        s.push_str(&format!("{k},{t},{}\n", t / ORBIT));
    }
    write_atomic(&dir.join("times.csv"), s.as_bytes())
}

/// frames/frame_NNNN_{polar,disc}.png of Σ/Σ_init − 1 with every body marked.
/// `range`: the run's fixed colour range; set from the first frame's cells outside the
/// damping zones when `None`.
pub fn write_frame(
    dir: &Path,
    index: usize,
    ens: &Ensemble,
    sigma: &[f64],
    range: &mut Option<f64>,
    size: u32,
) -> Result<()> {
    let field = perturbation(ens, sigma);
    let g = &ens.radii;
    let r = *range.get_or_insert_with(|| {
        let zones = ens.members[0].cfg.damping_zone_edges();
        frame_range(&field, g.nr, g.nphi, g.r_min, g.r_max, zones)
    });
    let markers: Vec<Marker> = ens
        .body_positions(0)
        .into_iter()
        .map(|(name, x, y)| Marker { name, x, y })
        .collect();
    let frame = Frame {
        nr: g.nr,
        nphi: g.nphi,
        r_min: g.r_min,
        r_max: g.r_max,
        field: &field,
        markers: &markers,
        title: format!("orbit {:.2}  (t = {:.3})", ens.t / ORBIT, ens.t),
        range: Some(r),
    };
    write_frames(dir, &format!("frame_{index:04}"), &frame, size)?;
    Ok(())
}
