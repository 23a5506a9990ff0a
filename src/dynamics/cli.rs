//! `lindblad evolve`, `lindblad evolve-map`, `lindblad figures`: their flags, the
//! progress shown on the terminal and the drivers; the library they call is in
//! `report` (one evolution) and `map` (evolve-map).

use super::map::{self, parse_vary};
use super::params::{self, split_kv, ModelConfig};
use super::presets;
use super::report::{self, sanitize, write_all};
use crate::error::{Error, Result};
use indicatif::{ProgressBar, ProgressStyle};
use std::io::IsTerminal;
use std::path::{Path, PathBuf};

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

/// The preset that `--model single|pair` stands for (when neither --preset nor --config
/// is given); an error for any other model.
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

/// The configuration (with the `--set` overrides) and its preset name; an error if
/// `--model` names another model than the configuration's.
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

/// A progress bar of `len` steps labelled `what` on a terminal, else a hidden one.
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
    /// A reporter over [0, `total`], labelled `what`.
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
    /// Shows `done` out of the total: moves the bar, or logs a line on passing the next
    /// quarter.
    fn set(&mut self, done: f64) {
        let f = (done / self.total).clamp(0.0, 1.0);
        self.bar.set_position((f * 1000.0) as u64);
        if self.log && f >= self.next_log {
            eprintln!("lindblad: {}: {:.0}%", self.what, 100.0 * f);
            self.next_log += 0.25;
        }
    }
    /// Clears the bar.
    fn finish(&self) {
        self.bar.finish_and_clear();
    }
}

/// Runs `cfg` and its cases with progress, writes their files into `out` and prints
/// the base run's end state.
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

/// `lindblad evolve`.
pub fn run_evolve(a: &EvolveArgs) -> Result<()> {
    let (cfg, name) = load(&a.model, &a.preset, &a.config, &a.set)?;
    evolve_into(&cfg, name.as_deref(), &a.out, !a.no_plots)
}

/// `lindblad evolve-map`: checks the flags and builds every point before anything
/// runs or is written, runs the points (`map::run_map_points`) with a progress bar
/// on a terminal, else a log line per quarter, then writes the map (`map::write_map`).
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
    let points = map::map_points(&cfg, &axes, total)?;
    let threads = a
        .threads
        .unwrap_or_else(|| {
            std::thread::available_parallelism()
                .map(|n| n.get())
                .unwrap_or(1)
        })
        .min(total);
    let started = std::time::Instant::now();
    let what = format!(
        "evolve-map {} ({total} runs, {threads} threads)",
        name.as_deref().unwrap_or(cfg.name())
    );
    let pb = bar(total as u64, &what);
    let log = pb.is_hidden();
    let rows = map::run_map_points(&points, threads, &|d| {
        pb.set_position(d as u64);
        if log && (d * 4 / total) > ((d - 1) * 4 / total) {
            eprintln!("lindblad: {what}: {d}/{total}");
        }
    });
    pb.finish_and_clear();
    let rows = rows?;
    let wall = started.elapsed().as_secs_f64();
    map::write_map(&a.out, &axes, &rows, name.as_deref(), wall, threads)?;
    eprintln!("lindblad: {what}: {wall:.1} s → {}", a.out.display());
    Ok(())
}

/// `lindblad figures`: `evolve` for each preset (all, or those of `--only`) into its own
/// folder, and `evolve-map` into its `map/` for each preset with a `[map]`.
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
