//! `lindblad bench`: cell updates per second of the production loop, plus where
//! a step's GPU time goes (timestamps, when the adapter has them). A benchmark,
//! not a test: it prints JSON and checks nothing. With `--sweep`, the same over
//! grids × member counts, a table (`sweep`).

pub mod sweep;

use super::summary::precision_name;
use crate::config::{ConfigArgs, ORBIT};
use crate::error::{Error, Result};
use crate::gpu::{Gpu, GpuArgs};
use crate::hydro::Ensemble;
use serde_json::json;
use std::sync::Arc;
use std::time::Instant;

#[derive(Debug, Clone, clap::Args)]
pub struct BenchArgs {
    /// Grid NRxNPHI (default: the preset's).
    #[arg(long, value_name = "NRxNPHI", conflicts_with = "sweep")]
    pub grid: Option<String>,
    /// Time at least this many steps (whole sample intervals).
    #[arg(long, default_value_t = 200, conflicts_with = "sweep")]
    pub steps: u64,
    /// Ensemble members (copies of the preset on one clock).
    #[arg(long, default_value_t = 1, conflicts_with = "sweep")]
    pub members: usize,
    /// Sweep grids × member counts and print a table (docs/run.md#sweep).
    #[arg(long)]
    pub sweep: bool,
    /// With --sweep: the grids [default: 96x160,192x320,384x640,768x1280,1536x3072,2048x4096].
    #[arg(long, value_name = "NRxNPHI,...", requires = "sweep")]
    pub grids: Option<String>,
    /// With --sweep: the member counts [default: 1,2,4].
    #[arg(long, value_name = "B,...", requires = "sweep")]
    pub member_counts: Option<String>,
    /// With --sweep: wall seconds to time per case (whole sample intervals, at least
    /// one, after one warm-up interval).
    #[arg(
        long,
        default_value_t = 2.0,
        requires = "sweep",
        allow_negative_numbers = true
    )]
    pub seconds: f64,
    /// With --sweep: at most this many steps per sample interval; a case whose
    /// preset interval is longer samples more often (0: the preset's interval).
    #[arg(long, value_name = "N", default_value_t = 32, requires = "sweep")]
    pub interval_steps: u32,
    /// With --sweep: print JSON instead of the table (the rows then go to stderr).
    #[arg(long, requires = "sweep")]
    pub json: bool,
    /// Preset to build the members from.
    #[arg(long, default_value = "paper-2to1")]
    pub preset: String,
    /// Override a field of the preset, as `run --set` (numerics.subcell_remap=weno).
    #[arg(long = "set", value_name = "KEY=VALUE", conflicts_with = "sweep")]
    pub set: Vec<String>,
    /// Steps of the per-kernel timestamp profile (at most 64).
    #[arg(long, default_value_t = 16)]
    pub profile_steps: u32,
    #[command(flatten)]
    pub gpu: GpuArgs,
}

pub fn run_bench(a: &BenchArgs) -> Result<()> {
    if a.sweep {
        let plan = sweep::SweepPlan::parse(
            a.grids.as_deref(),
            a.member_counts.as_deref(),
            a.seconds,
            a.interval_steps,
            a.profile_steps,
            &a.preset,
        )?;
        return sweep::run(a.gpu, &plan, a.json);
    }
    if a.members == 0 {
        return Err(Error::field("--members", 0, "at least 1"));
    }
    if a.steps == 0 {
        return Err(Error::field("--steps", 0, "at least 1"));
    }
    let cfg = ConfigArgs {
        preset: Some(a.preset.clone()),
        grid: a.grid.clone(),
        set: a.set.clone(),
        ..ConfigArgs::default()
    }
    .resolve()?;
    let gpu = Arc::new(Gpu::new(a.gpu)?);
    let mut ens = Ensemble::new(gpu, vec![cfg; a.members])?;
    // Warm-up: pipelines, buffers sized for an interval, first readbacks.
    let mut per_interval = 1u64;
    ens.advance(1, &mut |r| {
        per_interval = r.steps.max(1) as u64;
        Ok(())
    })?;
    let count = a.steps.div_ceil(per_interval);
    let (steps0, time0) = (ens.steps, ens.t);
    let t0 = Instant::now();
    ens.advance(count, &mut |_| Ok(()))?;
    let wall = t0.elapsed().as_secs_f64();
    let steps = ens.steps - steps0;
    let orbits = (ens.t - time0) / ORBIT;
    let (nr, nphi) = (ens.radii.nr, ens.radii.nphi);
    // With multirate stepping a step is the multirate step: each row steps 2^{top − L}
    // times in it, against 2^top times at the shortest step for every row.
    let bands = ens.bands.clone();
    let updates = ens.cell_updates_per_step() * steps as f64;
    let single_rate = (nr * nphi * a.members) as f64 * (1u64 << bands.top) as f64 * steps as f64;
    let profile = ens.profile_kernels(a.profile_steps)?;
    let (per_step, fraction) = match &profile {
        Some(secs) => {
            let total: f64 = secs.iter().map(|(_, v)| v).sum();
            let mut s = serde_json::Map::new();
            let mut f = serde_json::Map::new();
            for (name, v) in secs {
                s.insert(name.to_string(), json!(v));
                f.insert(
                    name.to_string(),
                    json!(if total > 0.0 { v / total } else { 0.0 }),
                );
            }
            (serde_json::Value::Object(s), serde_json::Value::Object(f))
        }
        None => (serde_json::Value::Null, serde_json::Value::Null),
    };
    let out = json!({
        "cell_updates_per_second": updates / wall,
        "single_rate_cell_updates_per_second": single_rate / wall,
        "seconds_per_orbit": wall / orbits,
        "multirate_levels": bands.top,
        "rows_per_level": (0..=bands.top)
            .map(|l| bands.levels.iter().filter(|&&x| x == l).count())
            .collect::<Vec<_>>(),
        "steps": steps,
        "intervals": count,
        "wall_seconds": wall,
        "seconds_per_step": wall / steps as f64,
        "grid": [nr, nphi],
        "members": a.members,
        "preset": a.preset,
        "adapter": ens.gpu.info.name,
        "backend": ens.gpu.backend_name(),
        "precision": precision_name(ens.precision),
        "kernels_per_step": ens.kernels_per_step(),
        "kernel_seconds_per_step": per_step,
        "kernel_fraction": fraction,
    });
    println!(
        "{}",
        serde_json::to_string_pretty(&out).expect("JSON serialises")
    );
    Ok(())
}
