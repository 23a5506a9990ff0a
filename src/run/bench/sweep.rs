//! `lindblad bench --sweep`: the single benchmark over grids × member counts, each
//! case timed for a fixed wall budget, printed as an aligned table (or JSON).
//!
//! Design:
//! - Every input is checked before the GPU is touched: lists, member counts, the
//!   budget, and each grid's configuration, so a bad flag exits 2 at once.
//! - A case times whole sample intervals for about `--seconds` (at least one, after
//!   one warm-up interval), then profiles `--profile-steps` steps kernel by kernel.
//!   Where the preset's sample interval would be longer than `--interval-steps`
//!   steps (estimated from the CFL limit of the initial state, as the engine plans
//!   interval 0), the case samples more often, so a big grid costs a few short
//!   intervals, not minutes per interval; the table says how many steps ran.
//! - A case that fails (the device cannot hold it, the run blows up) is a row with
//!   the reason; the sweep goes on. The device's limits are checked before anything
//!   is built (`hydro::limits`), so a case too large for it costs nothing.

use super::super::summary::precision_name;
use crate::config::{Config, ConfigArgs, ORBIT};
use crate::error::{Error, Result};
use crate::gpu::Gpu;
use crate::hydro::kernels::STEP_KERNEL_NAMES;
use crate::hydro::profiles::Radii;
use crate::hydro::timestep::CflHistory;
use crate::hydro::{Ensemble, Member};
use serde_json::json;
use std::io::Write;
use std::sync::Arc;
use std::time::Instant;

/// The default sweep's grids (NR, NPHI).
pub const DEFAULT_GRIDS: [(usize, usize); 6] = [
    (96, 160),
    (192, 320),
    (384, 640),
    (768, 1280),
    (1536, 3072),
    (2048, 4096),
];
/// The default sweep's member counts.
pub const DEFAULT_MEMBERS: [usize; 3] = [1, 2, 4];

/// What a sweep runs; built from the flags by [`SweepPlan::parse`].
#[derive(Debug, Clone, PartialEq)]
pub struct SweepPlan {
    pub grids: Vec<(usize, usize)>,
    /// Increasing, without repeats.
    pub members: Vec<usize>,
    pub seconds: f64,
    /// At most this many steps per sample interval (0: the preset's interval).
    pub interval_steps: u32,
    pub profile_steps: u32,
    pub preset: String,
}

const GRIDS_ALLOWED: &str =
    "a comma-separated list of NRxNPHI with positive integers, e.g. 96x160,384x640";
const MEMBERS_ALLOWED: &str =
    "a comma-separated list of member counts, each at least 1, e.g. 1,2,4";

/// `96x160,384x640` → [(96, 160), (384, 640)]; repeats kept once, order kept.
pub fn parse_grids(s: &str) -> Result<Vec<(usize, usize)>> {
    let bad = || Error::field("--grids", format!("{s:?}"), GRIDS_ALLOWED);
    let mut out = Vec::new();
    for item in s.split(',') {
        let item = item.trim();
        let (a, b) = item
            .split_once(['x', 'X', '×'])
            .ok_or_else(|| Error::field("--grids", format!("{item:?}"), GRIDS_ALLOWED))?;
        let n = |t: &str| match t.trim().parse::<usize>() {
            Ok(v) if v > 0 => Ok(v),
            _ => Err(Error::field("--grids", format!("{item:?}"), GRIDS_ALLOWED)),
        };
        let g = (n(a)?, n(b)?);
        if !out.contains(&g) {
            out.push(g);
        }
    }
    if out.is_empty() {
        return Err(bad());
    }
    Ok(out)
}

/// `4,1,2` → [1, 2, 4].
pub fn parse_members(s: &str) -> Result<Vec<usize>> {
    let mut out = Vec::new();
    for item in s.split(',') {
        let item = item.trim();
        match item.parse::<usize>() {
            Ok(v) if v > 0 => out.push(v),
            _ => {
                return Err(Error::field(
                    "--member-counts",
                    format!("{item:?}"),
                    MEMBERS_ALLOWED,
                ))
            }
        }
    }
    out.sort_unstable();
    out.dedup();
    Ok(out)
}

impl SweepPlan {
    pub fn parse(
        grids: Option<&str>,
        members: Option<&str>,
        seconds: f64,
        interval_steps: u32,
        profile_steps: u32,
        preset: &str,
    ) -> Result<SweepPlan> {
        if !(seconds.is_finite() && seconds > 0.0) {
            return Err(Error::field(
                "--seconds",
                seconds,
                "a positive number of seconds per case",
            ));
        }
        if profile_steps == 0 || profile_steps > 64 {
            return Err(Error::field("--profile-steps", profile_steps, "1 to 64"));
        }
        Ok(SweepPlan {
            grids: match grids {
                Some(s) => parse_grids(s)?,
                None => DEFAULT_GRIDS.to_vec(),
            },
            members: match members {
                Some(s) => parse_members(s)?,
                None => DEFAULT_MEMBERS.to_vec(),
            },
            seconds,
            interval_steps,
            profile_steps,
            preset: preset.to_string(),
        })
    }
}

/// One grid's configuration, its sample interval shortened to `interval_steps` steps
/// where the preset's is longer. Returns the config and the planned steps per interval.
fn case_config(plan: &SweepPlan, (nr, nphi): (usize, usize)) -> Result<(Config, u32)> {
    let mut cfg = ConfigArgs {
        preset: Some(plan.preset.clone()),
        grid: Some(format!("{nr}x{nphi}")),
        ..ConfigArgs::default()
    }
    .resolve()?;
    let steps = |cfg: &Config| -> Result<u32> {
        let member = Member::new(cfg.clone())?;
        let len = ORBIT / cfg.run.torque_samples_per_orbit as f64;
        let (_, n) = CflHistory::new(1).plan(0, len, &[member], &Radii::of(cfg), &[])?;
        Ok(n)
    };
    let mut n = steps(&cfg)?;
    if plan.interval_steps > 0 && n > plan.interval_steps {
        let k = n.div_ceil(plan.interval_steps);
        cfg.run.torque_samples_per_orbit = cfg.run.torque_samples_per_orbit.saturating_mul(k);
        n = steps(&cfg)?;
    }
    Ok((cfg, n))
}

/// A measured case.
#[derive(Debug, Clone)]
pub struct Measured {
    pub steps: u64,
    pub intervals: u64,
    pub wall_seconds: f64,
    pub cell_updates_per_second: f64,
    /// GPU seconds per step of each kernel the step runs, by name in step order;
    /// `None` without timestamps.
    pub kernel_seconds: Option<Vec<(&'static str, f64)>>,
}

impl Measured {
    pub fn seconds_per_step(&self) -> f64 {
        self.wall_seconds / self.steps as f64
    }
    pub fn kernel_fraction(&self) -> Option<Vec<(&'static str, f64)>> {
        self.kernel_seconds.as_ref().map(|s| {
            let total: f64 = s.iter().map(|(_, v)| v).sum();
            s.iter()
                .map(|&(k, v)| (k, if total > 0.0 { v / total } else { 0.0 }))
                .collect()
        })
    }
}

/// One row of the sweep.
#[derive(Debug, Clone)]
pub struct Case {
    pub grid: (usize, usize),
    pub members: usize,
    pub samples_per_orbit: u32,
    /// Planned steps per sample interval (from interval 0's CFL limit).
    pub steps_per_interval: u32,
    /// The measurement, or why there is none.
    pub outcome: std::result::Result<Measured, String>,
    /// Throughput ÷ the 1-member throughput at the same grid (when both exist).
    pub efficiency: Option<f64>,
}

/// Why the device cannot hold the case, if it cannot (the limit, the largest grid
/// and the members that fit: `hydro::limits`).
fn exceeds_limits(gpu: &Gpu, cfg: &Config, members: usize) -> Option<String> {
    crate::hydro::limits::check_ensemble(gpu, &vec![cfg.clone(); members])
        .err()
        .map(|e| {
            // The limit and what was asked; the largest grids that fit follow the ';'.
            let e = e.to_string();
            format!("skipped: {}", e.split(';').next().unwrap_or(&e))
        })
}

fn time_case(gpu: &Arc<Gpu>, plan: &SweepPlan, cfg: &Config, members: usize) -> Result<Measured> {
    let mut ens = Ensemble::new(gpu.clone(), vec![cfg.clone(); members])?;
    // Warm-up: pipelines, buffers sized for an interval, first readbacks.
    ens.advance(1, &mut |_| Ok(()))?;
    let steps0 = ens.steps;
    let t0 = Instant::now();
    let mut intervals = 0u64;
    loop {
        let elapsed = t0.elapsed().as_secs_f64();
        if intervals > 0 && elapsed >= plan.seconds {
            break;
        }
        // First one interval, then as many as the budget's rest holds at the rate so
        // far (in one call, so consecutive intervals overlap as in a run).
        let n = if intervals == 0 {
            1
        } else {
            let per = elapsed / intervals as f64;
            (((plan.seconds - elapsed) / per).ceil() as u64).max(1)
        };
        ens.advance(n, &mut |_| Ok(()))?;
        intervals += n;
    }
    let wall = t0.elapsed().as_secs_f64();
    let steps = ens.steps - steps0;
    let cells = (ens.radii.nr * ens.radii.nphi * members) as f64;
    let kernel_seconds = ens.profile_kernels(plan.profile_steps)?;
    Ok(Measured {
        steps,
        intervals,
        wall_seconds: wall,
        cell_updates_per_second: cells * steps as f64 / wall,
        kernel_seconds,
    })
}

/// The sweep's header facts.
#[derive(Debug, Clone)]
pub struct Header {
    pub adapter: String,
    pub backend: String,
    pub precision: String,
    pub timestamps: bool,
    /// The device's largest storage buffer binding (bytes).
    pub max_storage_buffer: u64,
}

/// Each grid's configuration and planned steps per interval, in the plan's order:
/// every input error (a grid the configuration refuses) before any case runs.
pub fn prepare(plan: &SweepPlan) -> Result<Vec<(Config, u32)>> {
    plan.grids.iter().map(|&g| case_config(plan, g)).collect()
}

/// Runs every case in order (grids as given, member counts increasing), calling
/// `on_case` after each (for a table printed as it goes).
pub fn run_sweep(
    gpu: Arc<Gpu>,
    plan: &SweepPlan,
    configs: &[(Config, u32)],
    on_case: &mut dyn FnMut(&Case),
) -> Result<Vec<Case>> {
    let mut cases = Vec::new();
    for (&grid, (cfg, steps_per_interval)) in plan.grids.iter().zip(configs) {
        let mut one_member_rate = None;
        for &members in &plan.members {
            let outcome = match exceeds_limits(&gpu, cfg, members) {
                Some(reason) => Err(reason),
                None => time_case(&gpu, plan, cfg, members).map_err(|e| e.to_string()),
            };
            let rate = outcome.as_ref().ok().map(|m| m.cell_updates_per_second);
            if members == 1 {
                one_member_rate = rate;
            }
            let efficiency = match (rate, one_member_rate) {
                (Some(r), Some(r1)) if r1 > 0.0 => Some(r / r1),
                _ => None,
            };
            let case = Case {
                grid,
                members,
                samples_per_orbit: cfg.run.torque_samples_per_orbit,
                steps_per_interval: *steps_per_interval,
                outcome,
                efficiency,
            };
            on_case(&case);
            cases.push(case);
        }
    }
    Ok(cases)
}

/// The table's leading columns: (title, width). A column per step kernel follows
/// (`columns`), then `note`, left-aligned and free.
const LEAD: [(&str, usize); 8] = [
    ("grid", 10),
    ("members", 7),
    ("steps", 6),
    ("intervals", 9),
    ("wall s", 7),
    ("s/step", 9),
    ("cell upd/s", 10),
    ("efficiency", 10),
];

/// Every column: `LEAD`, each step kernel's share of the GPU time (as wide as its
/// name), `note`.
fn columns() -> Vec<(&'static str, usize)> {
    let kernels = STEP_KERNEL_NAMES.map(|k| (k, k.chars().count()));
    LEAD.into_iter()
        .chain(kernels)
        .chain([("note", 0)])
        .collect()
}

fn row(cells: &[String]) -> String {
    let mut s = String::new();
    let columns = columns();
    for (i, (c, (_, w))) in cells.iter().zip(columns.iter()).enumerate() {
        if i > 0 {
            s.push_str("  ");
        }
        let pad = w.saturating_sub(c.chars().count());
        if i == 0 || i == columns.len() - 1 {
            s.push_str(c);
            if i == 0 {
                s.push_str(&" ".repeat(pad));
            }
        } else {
            s.push_str(&" ".repeat(pad));
            s.push_str(c);
        }
    }
    s.trim_end().to_string()
}

/// The header line and the column titles.
pub fn table_head(h: &Header, plan: &SweepPlan) -> String {
    let titles: Vec<String> = columns().iter().map(|(t, _)| t.to_string()).collect();
    format!(
        "adapter: {}  backend: {}  precision: {}  preset: {}  budget: {} s per case{}\n{}",
        h.adapter,
        h.backend,
        h.precision,
        plan.preset,
        plan.seconds,
        if h.timestamps {
            ""
        } else {
            "  (no timestamps: kernel shares –)"
        },
        row(&titles)
    )
}

const NONE: &str = "–";

/// One table line for a case.
pub fn table_row(c: &Case) -> String {
    let mut cells = vec![format!("{}x{}", c.grid.0, c.grid.1), c.members.to_string()];
    match &c.outcome {
        Ok(m) => {
            let shares = m.kernel_fraction();
            cells.extend([
                m.steps.to_string(),
                m.intervals.to_string(),
                format!("{:.2}", m.wall_seconds),
                format!("{:.3e}", m.seconds_per_step()),
                format!("{:.3e}", m.cell_updates_per_second),
                c.efficiency.map_or(NONE.to_string(), |e| format!("{e:.2}")),
            ]);
            for name in STEP_KERNEL_NAMES {
                cells.push(
                    shares
                        .as_ref()
                        .and_then(|f| f.iter().find(|(k, _)| *k == name))
                        .map_or(NONE.to_string(), |(_, f)| format!("{:.0}%", 100.0 * f)),
                );
            }
            cells.push(format!("{} steps/interval", c.steps_per_interval));
        }
        Err(reason) => {
            // Every column but the grid, the members and the note.
            cells.extend(std::iter::repeat_n(NONE.to_string(), columns().len() - 3));
            cells.push(reason.clone());
        }
    }
    row(&cells)
}

/// The whole sweep as JSON: the header facts and one object per case.
pub fn to_json(h: &Header, plan: &SweepPlan, cases: &[Case]) -> serde_json::Value {
    let per_kernel = |v: Option<Vec<(&str, f64)>>| match v {
        Some(v) => serde_json::Value::Object(
            v.into_iter()
                .map(|(k, x)| (k.to_string(), json!(x)))
                .collect(),
        ),
        None => serde_json::Value::Null,
    };
    let rows: Vec<_> = cases
        .iter()
        .map(|c| {
            let mut o = json!({
                "grid": [c.grid.0, c.grid.1],
                "members": c.members,
                "samples_per_orbit": c.samples_per_orbit,
                "steps_per_interval": c.steps_per_interval,
                "ensemble_efficiency": c.efficiency,
            });
            let m = o.as_object_mut().expect("an object");
            match &c.outcome {
                Ok(r) => {
                    m.insert("steps".into(), json!(r.steps));
                    m.insert("intervals".into(), json!(r.intervals));
                    m.insert("wall_seconds".into(), json!(r.wall_seconds));
                    m.insert("seconds_per_step".into(), json!(r.seconds_per_step()));
                    m.insert(
                        "cell_updates_per_second".into(),
                        json!(r.cell_updates_per_second),
                    );
                    m.insert(
                        "kernel_seconds_per_step".into(),
                        per_kernel(r.kernel_seconds.clone()),
                    );
                    m.insert("kernel_fraction".into(), per_kernel(r.kernel_fraction()));
                    m.insert("error".into(), serde_json::Value::Null);
                }
                Err(e) => {
                    m.insert("error".into(), json!(e));
                }
            }
            o
        })
        .collect();
    json!({
        "adapter": h.adapter,
        "backend": h.backend,
        "precision": h.precision,
        "preset": plan.preset,
        "seconds_per_case": plan.seconds,
        "interval_steps": plan.interval_steps,
        "profile_steps": plan.profile_steps,
        "kernels": STEP_KERNEL_NAMES,
        "timestamps": h.timestamps,
        "max_storage_buffer_binding_size": h.max_storage_buffer,
        "cases": rows,
    })
}

/// `lindblad bench --sweep`: the table as it goes (or JSON at the end).
/// Input is checked before the GPU is opened.
pub fn run(gpu_args: crate::gpu::GpuArgs, plan: &SweepPlan, as_json: bool) -> Result<()> {
    let configs = prepare(plan)?;
    let gpu = Arc::new(Gpu::new(gpu_args)?);
    let header = Header {
        adapter: gpu.info.name.clone(),
        backend: gpu.backend_name(),
        precision: precision_name(configs[0].0.numerics.precision).to_string(),
        timestamps: gpu.features.contains(wgpu::Features::TIMESTAMP_QUERY),
        max_storage_buffer: gpu.device.limits().max_storage_buffer_binding_size,
    };
    let mut stdout = std::io::stdout();
    if !as_json {
        println!("{}", table_head(&header, plan));
    }
    let cases = run_sweep(gpu, plan, &configs, &mut |c| {
        if as_json {
            eprintln!("{}", table_row(c));
        } else {
            println!("{}", table_row(c));
            let _ = stdout.flush();
        }
    })?;
    if as_json {
        println!(
            "{}",
            serde_json::to_string_pretty(&to_json(&header, plan, &cases)).expect("JSON serialises")
        );
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A skipped case's line fills every column, one per step kernel included, so its
    /// note sits under the head's `note`.
    #[test]
    fn a_skipped_case_fills_every_column_of_the_head() {
        let c = Case {
            grid: (96, 160),
            members: 2,
            samples_per_orbit: 20,
            steps_per_interval: 0,
            outcome: Err("skipped: why".into()),
            efficiency: None,
        };
        let line = table_row(&c);
        let head = row(&columns()
            .iter()
            .map(|(t, _)| t.to_string())
            .collect::<Vec<_>>());
        // Columns count characters ("–" is three bytes).
        let at = |s: &str, w: &str| s.find(w).map(|b| s[..b].chars().count());
        assert_eq!(at(&line, "skipped"), at(&head, "note"), "\n{head}\n{line}");
        for name in STEP_KERNEL_NAMES {
            assert!(head.contains(name), "no column for kernel {name}");
        }
    }

    #[test]
    fn grids_and_member_counts_parse_or_name_the_flag() {
        assert_eq!(
            parse_grids("96x160, 384X640,96x160").unwrap(),
            vec![(96, 160), (384, 640)]
        );
        assert_eq!(parse_members("4,1,2,2").unwrap(), vec![1, 2, 4]);
        for bad in ["", "96", "96x", "x160", "0x160", "96x160,", "96x-1", "ax b"] {
            let e = parse_grids(bad).unwrap_err();
            assert_eq!(e.exit_code(), 2);
            assert!(e.to_string().contains("`--grids`"), "{e}");
        }
        for bad in ["", "0", "1,,2", "-1", "two"] {
            let e = parse_members(bad).unwrap_err();
            assert!(e.to_string().contains("`--member-counts`"), "{e}");
        }
        let e = SweepPlan::parse(None, None, f64::NAN, 32, 16, "demo").unwrap_err();
        assert!(e.to_string().contains("`--seconds`"), "{e}");
        let p = SweepPlan::parse(None, None, 2.0, 32, 16, "demo").unwrap();
        assert_eq!(p.grids, DEFAULT_GRIDS.to_vec());
        assert_eq!(p.members, DEFAULT_MEMBERS.to_vec());
    }

    #[test]
    fn a_long_interval_is_cut_to_the_step_cap() {
        let plan = SweepPlan::parse(Some("384x640"), Some("1"), 1.0, 8, 16, "paper-2to1").unwrap();
        let (cfg, n) = case_config(&plan, (384, 640)).unwrap();
        assert!(n <= 8, "{n} steps per interval");
        assert!(cfg.run.torque_samples_per_orbit > 20);
        let keep = SweepPlan {
            interval_steps: 0,
            ..plan
        };
        let (cfg, n) = case_config(&keep, (384, 640)).unwrap();
        assert_eq!(cfg.run.torque_samples_per_orbit, 20);
        assert!(n > 8);
    }

    #[test]
    fn the_table_has_a_dash_for_what_was_not_measured() {
        let c = Case {
            grid: (2048, 4096),
            members: 4,
            samples_per_orbit: 20,
            steps_per_interval: 32,
            outcome: Err("exceeds device limits".into()),
            efficiency: None,
        };
        let r = table_row(&c);
        assert!(r.starts_with("2048x4096"), "{r}");
        assert!(r.ends_with("exceeds device limits"), "{r}");
        assert_eq!(r.matches('–').count(), 9, "{r}");
    }
}
