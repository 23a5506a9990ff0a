//! `lindblad evolve-map`'s library: the grid of parameters (`--vary`), a validated
//! configuration per point, the worker pool that runs them, and map.csv, map.json
//! and map.png.

use super::params::{self, from_tree, to_tree, ModelConfig};
use super::report::{self, run_one};
use crate::error::{Error, Result};
use crate::output::plot::{save_panels, Panel, Series};
use serde_json::json;
use std::path::Path;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

/// One axis of a map: key and values.
#[derive(Debug, Clone)]
pub struct Axis {
    pub key: String,
    pub values: Vec<toml::Value>,
}

/// One `--vary` spec (`config::vary_values`: `KEY=FROM:TO:N` or `KEY=V1,V2,…`), each
/// value as `--set` parses it (`params::parse_value`).
pub fn parse_vary(spec: &str) -> Result<Axis> {
    let (key, texts) = crate::config::vary_values(spec)?;
    let values = texts.iter().map(|v| params::parse_value(&key, v)).collect();
    Ok(Axis { key, values })
}

/// A number's value as f64 (integers too); `None` for anything else.
fn value_f64(v: &toml::Value) -> Option<f64> {
    match v {
        toml::Value::Float(f) => Some(*f),
        toml::Value::Integer(i) => Some(*i as f64),
        _ => None,
    }
}

/// A value as text: strings bare, ±∞ as `inf` and `-inf`, anything else as TOML writes it.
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

/// The end state of one map point: its axis values and its summary (the fields of
/// summary.json).
pub struct MapRow {
    values: Vec<toml::Value>,
    summary: serde_json::Value,
}

/// The configuration of each of the `total` points of the map over `axes` (the first
/// axis varying fastest), with its axis values; every one validated.
pub fn map_points(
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
            params::set_key(&mut tree, &ax.key, Some(v.clone()))?;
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

/// Runs every point on `threads` workers, each taking the next point not yet taken,
/// and calls `on_done` with the number finished so far after each run. The rows come
/// back in the points' order; every point runs, and the first one that failed (in
/// that order) is the error.
pub fn run_map_points(
    points: &[(Vec<toml::Value>, ModelConfig)],
    threads: usize,
    on_done: &(dyn Fn(usize) + Sync),
) -> Result<Vec<MapRow>> {
    let total = points.len();
    let next = AtomicUsize::new(0);
    let done = AtomicUsize::new(0);
    let results: Mutex<Vec<Option<Result<MapRow>>>> =
        Mutex::new((0..total).map(|_| None).collect());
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
                on_done(done.fetch_add(1, Ordering::Relaxed) + 1);
            });
        }
    });
    results
        .into_inner()
        .expect("lock")
        .into_iter()
        .map(|r| r.expect("every point ran"))
        .collect()
}

/// The end-state fields of summary.json that map.csv and map.json tabulate, in order.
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

/// map.csv, map.json and map.png of an evolve-map run, in `out` (created if need be).
/// `wall` (seconds) and `threads` go into map.json.
pub fn write_map(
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
