//! `lindblad evolve`, `lindblad evolve-map`, `lindblad figures`.

use super::params::{self, from_tree, split_kv, to_tree, ModelConfig};
use super::presets;
use super::report::{self, run_one, sanitize, write_all};
use crate::error::{Error, Result};
use crate::output::plot::{save_panels, Panel, Series};
use indicatif::{ProgressBar, ProgressStyle};
use serde_json::json;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

/// Integrate one model (and the preset's extra cases) and write CSV, summary.json, plots.
#[derive(clap::Args, Debug, Clone)]
pub struct EvolveArgs {
    /// `single` (Eq. dne) or `pair` (Eqs. both + theta); implied by a preset.
    #[arg(long)]
    pub model: Option<String>,
    /// A dynamics preset (fig-phase1, fig-array, fig-array2-100, fig-pr2-30, …).
    #[arg(long)]
    pub preset: Option<String>,
    /// A TOML file in the dynamics schema instead of a preset.
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// Override a key (dotted TOML path), e.g. `tau_n_over_tau_e=150`, `initial.e=0.01`.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    #[arg(long)]
    pub out: PathBuf,
    /// Skip the PNG plots.
    #[arg(long)]
    pub no_plots: bool,
}

/// Many evolutions in parallel over a grid of parameters; end-state table + plot.
#[derive(clap::Args, Debug, Clone)]
pub struct EvolveMapArgs {
    #[arg(long)]
    pub model: Option<String>,
    #[arg(long)]
    pub preset: Option<String>,
    #[arg(long)]
    pub config: Option<PathBuf>,
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    /// `KEY=FROM:TO:N` (N points, ends included) or `KEY=V1,V2,…`; repeatable
    /// (Cartesian product). Default: the preset's `[map] vary`.
    #[arg(long, value_name = "SPEC")]
    pub vary: Vec<String>,
    #[arg(long)]
    pub out: PathBuf,
    /// Worker threads (default: all cores).
    #[arg(long)]
    pub threads: Option<usize>,
}

/// Regenerate every dynamics figure of Secs. 4–5 (one folder per preset).
#[derive(clap::Args, Debug, Clone)]
pub struct FiguresArgs {
    #[arg(long)]
    pub out: PathBuf,
    /// Only these presets (default: all).
    #[arg(long)]
    pub only: Vec<String>,
}

fn default_preset(model: &str) -> Result<&'static str> {
    match model {
        "single" => Ok("fig-array2-100"),
        "pair" => Ok("fig-pr1"),
        m => Err(Error::field("--model", m, "single or pair")),
    }
}

/// The configuration text and its preset name, from --config, --preset or --model.
fn source(
    model: &Option<String>,
    preset: &Option<String>,
    config: &Option<PathBuf>,
) -> Result<(String, Option<String>)> {
    if let Some(m) = model {
        default_preset(m)?;
    }
    if let (Some(_), Some(_)) = (preset, config) {
        return Err(Error::field(
            "--config",
            "(with --preset)",
            "give one of --preset and --config",
        ));
    }
    if let Some(path) = config {
        let text = std::fs::read_to_string(path).map_err(|e| {
            Error::field(
                "--config",
                path.display(),
                &format!("a readable TOML file ({e})"),
            )
        })?;
        return Ok((text, None));
    }
    let name = match (preset, model) {
        (Some(p), _) => p.clone(),
        (None, Some(m)) => default_preset(m)?.to_string(),
        (None, None) => {
            return Err(Error::field(
                "--model",
                "(none)",
                "give --model single|pair or --preset",
            ))
        }
    };
    let text = presets::text(&name).ok_or_else(|| {
        Error::field(
            "--preset",
            &name,
            &format!("one of {}", presets::names().join(", ")),
        )
    })?;
    Ok((text.to_string(), Some(name)))
}

fn load(
    model: &Option<String>,
    preset: &Option<String>,
    config: &Option<PathBuf>,
    set: &[String],
) -> Result<(ModelConfig, Option<String>)> {
    let (text, name) = source(model, preset, config)?;
    let sets = set
        .iter()
        .map(|s| split_kv(s))
        .collect::<Result<Vec<_>>>()?;
    let cfg = params::load(&text, &sets)?;
    if let Some(m) = model {
        if m != cfg.name() {
            return Err(Error::field(
                "--model",
                m,
                &format!("{} (the model of this configuration)", cfg.name()),
            ));
        }
    }
    Ok((cfg, name))
}

fn bar(len: u64, what: &str) -> ProgressBar {
    if std::io::stderr().is_terminal() {
        let b = ProgressBar::new(len);
        b.set_style(
            ProgressStyle::with_template("{msg} [{bar:40}] {percent:>3}% {elapsed}/{eta}")
                .expect("template")
                .progress_chars("=> "),
        );
        b.set_message(what.to_string());
        b
    } else {
        ProgressBar::hidden()
    }
}

/// A progress reporter over [0, total]: a bar on a terminal, else a log line per quarter.
struct Progress {
    bar: ProgressBar,
    total: f64,
    what: String,
    next_log: f64,
    log: bool,
}

impl Progress {
    fn new(total: f64, what: &str) -> Self {
        let bar = bar(1000, what);
        let log = bar.is_hidden();
        Progress {
            bar,
            total,
            what: what.to_string(),
            next_log: 0.25,
            log,
        }
    }
    fn set(&mut self, done: f64) {
        let f = (done / self.total).clamp(0.0, 1.0);
        self.bar.set_position((f * 1000.0) as u64);
        if self.log && f >= self.next_log {
            eprintln!("lindblad: {}: {:.0}%", self.what, 100.0 * f);
            self.next_log += 0.25;
        }
    }
    fn finish(&self) {
        self.bar.finish_and_clear();
    }
}

fn evolve_into(cfg: &ModelConfig, preset: Option<&str>, out: &Path, plots: bool) -> Result<()> {
    let ncases = 1 + cfg.cases().len();
    let t_end = cfg.run().t_end;
    let what = format!("evolve {}", preset.unwrap_or(cfg.name()));
    let mut prog = Progress::new(t_end * ncases as f64, &what);
    let trajs = report::run_all(cfg, &mut |k, t| prog.set(k as f64 * t_end + t))?;
    prog.finish();
    write_all(out, &trajs, preset, plots)?;
    let s = &trajs[0];
    eprintln!(
        "lindblad: {what}: state {}, e_mean {:.5}, period ratio {:.6} (offset {:+.3e}) → {}",
        s.evo.state.as_str(),
        s.evo.window.e_mean,
        s.evo.window.period_ratio_mean,
        s.evo.window.period_ratio_mean - s.cfg.resonance(),
        out.display()
    );
    Ok(())
}

pub fn run_evolve(a: &EvolveArgs) -> Result<()> {
    let (cfg, name) = load(&a.model, &a.preset, &a.config, &a.set)?;
    evolve_into(&cfg, name.as_deref(), &a.out, !a.no_plots)
}

/// One axis of a map: key and values.
#[derive(Debug, Clone)]
pub struct Axis {
    pub key: String,
    pub values: Vec<toml::Value>,
}

pub fn parse_vary(spec: &str) -> Result<Axis> {
    let (key, rest) = spec
        .split_once('=')
        .ok_or_else(|| Error::field("--vary", spec, "KEY=FROM:TO:N or KEY=V1,V2,…"))?;
    let key = key.trim().to_string();
    let parts: Vec<&str> = rest.split(':').collect();
    let values = if parts.len() == 3 {
        let num = |s: &str| -> Result<f64> {
            s.trim()
                .parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| Error::field("--vary", spec, "FROM and TO finite numbers"))
        };
        let (a, b) = (num(parts[0])?, num(parts[1])?);
        let n: usize = parts[2]
            .trim()
            .parse()
            .ok()
            .filter(|n| (1..=100_000).contains(n))
            .ok_or_else(|| Error::field("--vary", spec, "N an integer 1 … 100000"))?;
        (0..n)
            .map(|k| {
                let v = if n == 1 {
                    a
                } else {
                    a + (b - a) * k as f64 / (n - 1) as f64
                };
                toml::Value::Float(v)
            })
            .collect()
    } else if parts.len() == 1 {
        rest.split(',')
            .map(|v| params::parse_value(&key, v.trim()))
            .collect()
    } else {
        return Err(Error::field("--vary", spec, "KEY=FROM:TO:N or KEY=V1,V2,…"));
    };
    Ok(Axis { key, values })
}

fn value_f64(v: &toml::Value) -> Option<f64> {
    match v {
        toml::Value::Float(f) => Some(*f),
        toml::Value::Integer(i) => Some(*i as f64),
        _ => None,
    }
}

fn value_str(v: &toml::Value) -> String {
    match v {
        toml::Value::String(s) => s.clone(),
        toml::Value::Float(f) if f.is_infinite() => {
            if *f > 0.0 {
                "inf".into()
            } else {
                "-inf".into()
            }
        }
        other => other.to_string(),
    }
}

/// The end state of one map point.
struct MapRow {
    values: Vec<toml::Value>,
    summary: serde_json::Value,
}

/// The configuration of each of the `total` points of the map over `axes` (the first
/// axis varying fastest), with its axis values; every one validated.
fn map_points(
    cfg: &ModelConfig,
    axes: &[Axis],
    total: usize,
) -> Result<Vec<(Vec<toml::Value>, ModelConfig)>> {
    let mut base = to_tree(cfg);
    base.remove("case");
    base.remove("map");
    let mut points = Vec::with_capacity(total);
    for idx in 0..total {
        let mut rem = idx;
        let mut tree = base.clone();
        let mut values = Vec::new();
        for ax in axes {
            let v = ax.values[rem % ax.values.len()].clone();
            rem /= ax.values.len();
            params::set_key(&mut tree, &ax.key, v.clone())?;
            values.push(v);
        }
        let c = from_tree(tree).map_err(|e| match e {
            Error::Input(m) => Error::Input(format!("map point {idx}: {m}")),
            e => e,
        })?;
        points.push((values, c));
    }
    Ok(points)
}

pub fn run_evolve_map(a: &EvolveMapArgs) -> Result<()> {
    let (cfg, name) = load(&a.model, &a.preset, &a.config, &a.set)?;
    let specs: Vec<String> = if a.vary.is_empty() {
        cfg.map().map(|m| m.vary.clone()).ok_or_else(|| {
            Error::field(
                "--vary",
                "(none)",
                "at least one --vary (this preset has no [map])",
            )
        })?
    } else {
        a.vary.clone()
    };
    let axes = specs
        .iter()
        .map(|s| parse_vary(s))
        .collect::<Result<Vec<_>>>()?;
    let total: usize = axes.iter().map(|x| x.values.len()).product();
    if total == 0 || total > 1_000_000 {
        return Err(Error::field("--vary", total, "1 … 1e6 points in all"));
    }
    if let Some(t) = a.threads {
        if t == 0 || t > 1024 {
            return Err(Error::field("--threads", t, "1 … 1024"));
        }
    }
    // Every point is built and validated before anything runs or is written.
    let points = map_points(&cfg, &axes, total)?;
    let threads = a
        .threads
        .unwrap_or_else(|| {
            std::thread::available_parallelism()
                .map(|n| n.get())
                .unwrap_or(1)
        })
        .min(total);
    let started = std::time::Instant::now();
    let next = AtomicUsize::new(0);
    let done = AtomicUsize::new(0);
    let results: Mutex<Vec<Option<Result<MapRow>>>> =
        Mutex::new((0..total).map(|_| None).collect());
    let what = format!(
        "evolve-map {} ({total} runs, {threads} threads)",
        name.as_deref().unwrap_or(cfg.name())
    );
    let pb = bar(total as u64, &what);
    let log = pb.is_hidden();
    std::thread::scope(|s| {
        for _ in 0..threads {
            s.spawn(|| loop {
                let i = next.fetch_add(1, Ordering::Relaxed);
                if i >= total {
                    break;
                }
                let (values, c) = &points[i];
                let r = run_one(c, &mut |_| {}).map(|(evo, phase_scale)| MapRow {
                    values: values.clone(),
                    summary: report::summary(&report::Trajectory {
                        label: format!("{i}"),
                        cfg: c.clone(),
                        evo,
                        phase_scale,
                    }),
                });
                results.lock().expect("lock")[i] = Some(r);
                let d = done.fetch_add(1, Ordering::Relaxed) + 1;
                pb.set_position(d as u64);
                if log && (d * 4 / total) > ((d - 1) * 4 / total) {
                    eprintln!("lindblad: {what}: {d}/{total}");
                }
            });
        }
    });
    pb.finish_and_clear();
    let rows: Vec<MapRow> = results
        .into_inner()
        .expect("lock")
        .into_iter()
        .map(|r| r.expect("every point ran"))
        .collect::<Result<Vec<_>>>()?;
    let wall = started.elapsed().as_secs_f64();
    write_map(&a.out, &axes, &rows, name.as_deref(), wall, threads)?;
    eprintln!("lindblad: {what}: {wall:.1} s → {}", a.out.display());
    Ok(())
}

const MAP_COLUMNS: &[&str] = &[
    "state",
    "e_final",
    "e_mean",
    "period_ratio_final",
    "period_ratio_mean",
    "period_ratio_min",
    "period_ratio_max",
    "period_ratio_offset",
    "period_ratio_offset_relative",
    "period_ratio_drift",
    "q_range",
    "q_wraps",
];

/// map.csv, map.json and map.png of an evolve-map run.
fn write_map(
    out: &Path,
    axes: &[Axis],
    rows: &[MapRow],
    preset: Option<&str>,
    wall: f64,
    threads: usize,
) -> Result<()> {
    std::fs::create_dir_all(out)?;
    std::fs::write(out.join("map.csv"), map_csv(axes, rows))?;
    let meta = map_json(axes, rows, preset, wall, threads);
    std::fs::write(
        out.join("map.json"),
        serde_json::to_string_pretty(&meta).expect("json"),
    )?;
    let panels = map_panels(axes, rows);
    let cols = if panels.len() > 1 { 2 } else { 1 };
    save_panels(&out.join("map.png"), &panels, cols, (800, 520))?;
    Ok(())
}

/// map.csv: the varied keys, then `MAP_COLUMNS`, a line per point.
fn map_csv(axes: &[Axis], rows: &[MapRow]) -> String {
    let mut csv = String::new();
    let keys: Vec<&str> = axes.iter().map(|a| a.key.as_str()).collect();
    csv += &keys.join(",");
    csv += ",";
    csv += &MAP_COLUMNS.join(",");
    csv += "\n";
    for r in rows {
        let mut f: Vec<String> = r.values.iter().map(value_str).collect();
        for c in MAP_COLUMNS {
            f.push(match &r.summary[*c] {
                serde_json::Value::String(s) => s.clone(),
                v => v.to_string(),
            });
        }
        csv += &f.join(",");
        csv += "\n";
    }
    csv
}

/// map.json: the run's description and the table of every point.
fn map_json(
    axes: &[Axis],
    rows: &[MapRow],
    preset: Option<&str>,
    wall: f64,
    threads: usize,
) -> serde_json::Value {
    let keys: Vec<&str> = axes.iter().map(|a| a.key.as_str()).collect();
    let table: Vec<_> = rows
        .iter()
        .map(|r| {
            let mut o = serde_json::Map::new();
            for (k, v) in keys.iter().zip(&r.values) {
                o.insert(
                    k.to_string(),
                    value_f64(v)
                        .map(|x| {
                            if x.is_finite() {
                                json!(x)
                            } else {
                                json!(value_str(v))
                            }
                        })
                        .unwrap_or(json!(value_str(v))),
                );
            }
            for c in MAP_COLUMNS {
                o.insert(c.to_string(), r.summary[*c].clone());
            }
            serde_json::Value::Object(o)
        })
        .collect();
    json!({
        "preset": preset,
        "vary": keys,
        "points": rows.len(),
        "threads": threads,
        "wall_seconds": wall,
        "time_unit": rows.first().map(|r| r.summary["time_unit"].clone()),
        "t_end": rows.first().map(|r| r.summary["t_end"].clone()),
        "table": table,
    })
}

/// One panel per combination of the other axes; x = the first axis.
fn map_panels(axes: &[Axis], rows: &[MapRow]) -> Vec<Panel> {
    let n0 = axes[0].values.len();
    let groups = rows.len() / n0;
    let mut panels = Vec::new();
    for g in 0..groups {
        let chunk = &rows[g * n0..(g + 1) * n0];
        let x = |k: usize, r: &MapRow| value_f64(&r.values[0]).unwrap_or(k as f64);
        let pick = |c: &str| -> Vec<(f64, f64)> {
            chunk
                .iter()
                .enumerate()
                .filter_map(|(k, r)| r.summary[c].as_f64().map(|y| (x(k, r), y)))
                .collect()
        };
        let title: Vec<String> = axes[1..]
            .iter()
            .zip(&chunk[0].values[1..])
            .map(|(a, v)| format!("{} = {}", a.key, value_str(v)))
            .collect();
        panels.push(Panel {
            title: if title.is_empty() {
                "end state".into()
            } else {
                title.join(", ")
            },
            x_label: axes[0].key.clone(),
            y_label: "period ratio".into(),
            series: vec![
                Series::points("at t_end", pick("period_ratio_final")).with_color(0),
                Series::dashed("window min", pick("period_ratio_min")).with_color(7),
                Series::dashed("window max", pick("period_ratio_max")).with_color(3),
            ],
            ..Default::default()
        });
    }
    panels
}

pub fn run_figures(a: &FiguresArgs) -> Result<()> {
    let names: Vec<String> = if a.only.is_empty() {
        presets::names().iter().map(|s| s.to_string()).collect()
    } else {
        for n in &a.only {
            if presets::text(n).is_none() {
                return Err(Error::field(
                    "--only",
                    n,
                    &format!("one of {}", presets::names().join(", ")),
                ));
            }
        }
        a.only.clone()
    };
    for n in &names {
        let out = a.out.join(sanitize(n));
        run_evolve(&EvolveArgs {
            model: None,
            preset: Some(n.clone()),
            config: None,
            set: vec![],
            out: out.clone(),
            no_plots: false,
        })?;
        let (cfg, _) = load(&None, &Some(n.clone()), &None, &[])?;
        if cfg.map().is_some() {
            run_evolve_map(&EvolveMapArgs {
                model: None,
                preset: Some(n.clone()),
                config: None,
                set: vec![],
                vary: vec![],
                out: out.join("map"),
                threads: None,
            })?;
        }
    }
    Ok(())
}
