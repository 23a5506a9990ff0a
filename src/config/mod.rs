//! The run configuration: one TOML schema for every hydro command.
//!
//! Design: plain serde structs with defaults equal to the paper's fiducial disc
//! (docs/physics.md), `deny_unknown_fields` so a typo is an error, then one `validate`
//! pass that names the field, the value and the allowed range. Overrides
//! (`--set key=value`) edit the TOML tree before deserialisation, so an override
//! goes through exactly the same parsing and checks as a file. Planets are
//! addressed by name (`planet.B.e`).

mod overrides;
mod presets;
mod validate;

pub use overrides::{
    apply_override, apply_shorthands, dotted_parts, put, set_value, split_set, table_at,
    vary_values, Kind, SetArg, Shorthands,
};
pub use presets::{preset_description, preset_names, preset_text};
pub use validate::{MIN_NR, NPHI_BLOCK};

use crate::error::{Error, Result};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// One orbit at r0 in code time (G = M = r0 = 1).
pub const ORBIT: f64 = 2.0 * std::f64::consts::PI;

#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Config {
    pub grid: Grid,
    pub disc: Disc,
    pub damping: Damping,
    pub numerics: Numerics,
    #[serde(rename = "planet")]
    pub planets: Vec<Planet>,
    #[serde(rename = "passive")]
    pub passives: Vec<Passive>,
    pub run: Run,
    pub output: Output,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Grid {
    pub nr: u32,
    pub nphi: u32,
    pub r_min: f64,
    pub r_max: f64,
}

/// Deserialised through [`DiscToml`]: naming only `nu` unsets the default `alpha`, so
/// "exactly one of `alpha` and `nu`" holds for a file that gives either.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(from = "DiscToml")]
pub struct Disc {
    /// h0 = H/r at r0.
    pub aspect_ratio: f64,
    /// f in h = h0 (r/r0)^f.
    pub flaring_index: f64,
    /// Σ0 at r0 (code units M/r0²).
    pub sigma0: f64,
    /// s in Σ = Σ0 (r/r0)^-s.
    pub sigma_slope: f64,
    /// α of ν = α c_s H; exactly one of `alpha` and `nu` is used.
    pub alpha: Option<f64>,
    /// Constant kinematic viscosity (code units), instead of α.
    pub nu: Option<f64>,
}

/// The `[disc]` table as written: `alpha` defaults to 0.01 only when `nu` is absent too.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct DiscToml {
    #[serde(default = "default_aspect_ratio")]
    aspect_ratio: f64,
    #[serde(default)]
    flaring_index: f64,
    #[serde(default = "default_sigma0")]
    sigma0: f64,
    #[serde(default = "default_sigma_slope")]
    sigma_slope: f64,
    #[serde(default)]
    alpha: Option<f64>,
    #[serde(default)]
    nu: Option<f64>,
}

fn default_aspect_ratio() -> f64 {
    Disc::default().aspect_ratio
}
fn default_sigma0() -> f64 {
    Disc::default().sigma0
}
fn default_sigma_slope() -> f64 {
    Disc::default().sigma_slope
}

impl From<DiscToml> for Disc {
    fn from(d: DiscToml) -> Disc {
        let alpha = match (d.alpha, d.nu) {
            (None, None) => Disc::default().alpha,
            (a, _) => a,
        };
        Disc {
            aspect_ratio: d.aspect_ratio,
            flaring_index: d.flaring_index,
            sigma0: d.sigma0,
            sigma_slope: d.sigma_slope,
            alpha,
            nu: d.nu,
        }
    }
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Damping {
    pub enabled: bool,
    /// Zone width as a period ratio (FARGO3D's DampingZone).
    pub zone: f64,
    /// Damping time in units of 1/Ω_K at the zone's edge (FARGO3D's TauDamp).
    pub tau: f64,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Precision {
    F32,
    F64,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Boundary {
    /// FARGO3D's fargo setup: Σ power law extrapolated, v_φ initial profile, v_r reflecting.
    Fargo,
    /// Walls with zero mass flux and frozen ghost values: mass is conserved exactly.
    Closed,
}

/// How the orbital advection moves the row-uniform fraction of a cell.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum SubcellRemap {
    /// The piecewise parabolic method (Colella & Woodward 1984), as FARGO3D's PPA.
    Ppm,
    /// Fifth-order semi-Lagrangian WENO (Qiu & Christlieb 2010; WENO-Z weights):
    /// its error per cell moved hardly depends on the fraction, so the torque on a
    /// planet moving over the grid does not depend on dt once the planet's potential
    /// spans a few cells (docs/validation.md).
    Weno,
    /// The row's trigonometric interpolant shifted by the row-uniform fraction, in
    /// Fourier space: shifts compose exactly, so a planet's torque does not depend on
    /// how it moves over the grid or on dt. A row whose exact shift would take a cell
    /// below half its donor-cell value, or ring a velocity next to a jump in Σ (a gap
    /// edge, a grid-scale spike), is moved with PPM for that step, so Σ stays positive
    /// next to planets of any mass. Any `grid.nphi`.
    Spectral,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Numerics {
    pub cfl: f64,
    /// von Neumann–Richtmyer coefficient (FARGO3D's CVNR); 0 turns it off.
    pub artificial_viscosity: f64,
    pub orbital_advection: bool,
    /// Angular speed Ω_f of the grid (code units): the azimuthal index follows
    /// φ − Ω_f t, as FARGO3D's rotating frame (OMEGAFRAME). The physics is the same
    /// for any Ω_f; the numerical diffusion is least where the gas corotates with the
    /// grid, so put it at the planet whose corotation region matters (1 = r0).
    pub frame_rotation: f64,
    /// The remap of the row-uniform fraction of a cell in the orbital advection.
    pub subcell_remap: SubcellRemap,
    /// With `subcell_remap = "spectral"`: the rows that take the spectral shift, as a
    /// distance from the nearest body's radial excursion [a(1 − e), a(1 + e)] in units
    /// of its scale height h(a)·a; PPM moves the rows beyond. A planet's torque comes
    /// from within a few H of it (docs/physics.md); a planet of a thermal mass (μ ≥ h³)
    /// or a reach wider than the grid puts every row in.
    pub spectral_reach: f64,
    pub precision: Precision,
    pub boundary: Boundary,
    /// Fixed timestep in code time (tests); `None` = CFL timestep.
    pub fixed_dt: Option<f64>,
    /// The star's acceleration by the disc as an indirect term in the gas's potential
    /// (FARGO3D's GASINDIRECTTERM build option). Off, as in FARGO3D's fargo setup,
    /// which the paper ran; only `false` is implemented. The planets' share of the
    /// indirect term (the star's reflex to the planets, FARGO3D's INDIRECTTERM) is
    /// always in the potential.
    pub disc_indirect_term: bool,
    /// Multirate stepping: rows step at 2^L of the shortest step, L up to this (0: one
    /// step for every row), their levels from each row's CFL limit, graded, the rows
    /// near each planet at one level (`hydro::multirate`, docs/physics.md).
    pub multirate: u32,
}

/// The highest `numerics.multirate` level: 64× the shortest step.
pub const MULTIRATE_MAX: u32 = 6;

/// The default `numerics.spectral_reach`, in scale heights: the rows beyond carry
/// about 1% of a planet's Lindblad torque ((1.3/6)³, `hydro::spectral_rows`).
pub const SPECTRAL_REACH: f64 = 6.0;

impl Numerics {
    /// The spectral shift runs as its own kernel: `subcell_remap = "spectral"` with a
    /// row-uniform motion to shift (orbital advection on).
    pub fn spectral_shift(&self) -> bool {
        self.subcell_remap == SubcellRemap::Spectral && self.orbital_advection
    }

    /// The multirate step's kernels and buffers exist: `multirate` > 0.
    pub fn multirate_step(&self) -> bool {
        self.multirate > 0
    }
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Planet {
    pub name: String,
    /// μ = M_p / M.
    pub mass: f64,
    /// Semi-major axis; or give `period_ratio` and `relative_to` instead.
    pub a: Option<f64>,
    /// P / P_ref against the planet named in `relative_to` (2.0 puts it at 2:1 outside).
    pub period_ratio: Option<f64>,
    pub relative_to: Option<String>,
    pub e: f64,
    /// Longitude of pericentre ϖ (rad).
    pub varpi: f64,
    /// Mean longitude at t = 0, λ0 (rad).
    pub lambda0: f64,
    /// ε = softening · h(r_p) · r_p.
    pub softening: f64,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Passive {
    pub name: String,
    /// Copy this planet's elements and mean motion exactly (docs/physics.md).
    pub shadow: Option<String>,
    /// Free orbit (ignored when `shadow` is set): n = sqrt(G M (1 + mu) / a³).
    pub a: Option<f64>,
    pub e: f64,
    pub varpi: f64,
    pub lambda0: f64,
    /// ε in units of h r at the particle; `None` = that of the shadowed planet, else 0.6.
    pub softening: Option<f64>,
    /// Mass ratio used ONLY for the mean motion n = sqrt(G M (1 + mu) / a³) of a free
    /// passive (no `shadow`); the particle stays massless. `None` = 0. Lets a passive
    /// move exactly like a planet that is absent from the run (paper-single-outer).
    pub mu: Option<f64>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Run {
    /// Duration in orbits.
    pub orbits: f64,
    /// Snapshot, checkpoint and torque-flush cadence in orbits.
    pub output_every: f64,
    /// Averaging window [t0, t1] in orbits; `None` = the last half of the run.
    pub window: Option<[f64; 2]>,
    /// Torque samples per orbit written to torques.csv.
    pub torque_samples_per_orbit: u32,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Output {
    pub snapshots: bool,
    pub frames: bool,
    /// Colour scale limit for Σ/Σ_init − 1 (symmetric); `None` = from the data.
    pub frame_range: Option<f64>,
    /// Side of the face-on frame in pixels.
    pub frame_size: u32,
}

impl Default for Grid {
    fn default() -> Self {
        Grid {
            nr: 384,
            nphi: 640,
            r_min: 0.2,
            r_max: 4.0,
        }
    }
}

impl Default for Disc {
    fn default() -> Self {
        Disc {
            aspect_ratio: 0.05,
            flaring_index: 0.0,
            sigma0: 3.0e-5,
            sigma_slope: 0.5,
            alpha: Some(0.01),
            nu: None,
        }
    }
}

impl Default for Damping {
    fn default() -> Self {
        Damping {
            enabled: true,
            zone: 1.15,
            tau: 0.3,
        }
    }
}

impl Default for Numerics {
    fn default() -> Self {
        Numerics {
            cfl: 0.44,
            artificial_viscosity: 1.41,
            orbital_advection: true,
            frame_rotation: 1.0,
            precision: Precision::F32,
            boundary: Boundary::Fargo,
            subcell_remap: SubcellRemap::Spectral,
            spectral_reach: SPECTRAL_REACH,
            fixed_dt: None,
            disc_indirect_term: false,
            multirate: 0,
        }
    }
}

impl Default for Planet {
    fn default() -> Self {
        Planet {
            name: String::new(),
            mass: 1.0e-5,
            a: None,
            period_ratio: None,
            relative_to: None,
            e: 0.0,
            varpi: 0.0,
            lambda0: 0.0,
            softening: 0.6,
        }
    }
}

impl Default for Passive {
    fn default() -> Self {
        Passive {
            name: String::new(),
            shadow: None,
            a: None,
            e: 0.0,
            varpi: 0.0,
            lambda0: 0.0,
            softening: None,
            mu: None,
        }
    }
}

impl Default for Run {
    fn default() -> Self {
        Run {
            orbits: 10.0,
            output_every: 1.0,
            window: None,
            torque_samples_per_orbit: 20,
        }
    }
}

impl Default for Output {
    fn default() -> Self {
        Output {
            snapshots: true,
            frames: true,
            frame_range: None,
            frame_size: 512,
        }
    }
}

impl Config {
    /// Sample intervals of the whole run and of one output segment (whole intervals of
    /// `1/torque_samples_per_orbit` orbits; at least one, and a segment no longer than
    /// the run).
    pub fn sample_intervals(&self) -> (u64, u64) {
        let spo = self.run.torque_samples_per_orbit as f64;
        let total = ((self.run.orbits * spo).round() as u64).max(1);
        let per = ((self.run.output_every * spo).round() as u64).clamp(1, total);
        (total, per)
    }

    /// Parse TOML text, then validate. `origin` names the source in messages.
    pub fn from_toml_str(text: &str, origin: &str) -> Result<Config> {
        let value: toml::Value = toml::from_str(text)
            .map_err(|e| Error::Input(format!("{origin}: not valid TOML: {e}")))?;
        Config::from_value(value, origin)
    }

    /// Deserialise a TOML tree (after overrides), then validate.
    /// Unknown keys are named by their full dotted path, integers written for float
    /// fields (`orbits = 20`) are taken as floats, and a value of the wrong type is
    /// named with its key.
    pub fn from_value(mut value: toml::Value, origin: &str) -> Result<Config> {
        let in_origin = |e: Error| match e {
            Error::Input(m) => Error::Input(format!("{origin}: {m}")),
            e => e,
        };
        overrides::check_and_normalise(&mut value).map_err(in_origin)?;
        let cfg: Config = value.clone().try_into().map_err(|e: toml::de::Error| {
            in_origin(
                overrides::locate_type_error(&value)
                    .unwrap_or_else(|| Error::Input(e.message().to_string())),
            )
        })?;
        cfg.validate()?;
        Ok(cfg)
    }

    pub fn from_file(path: &Path) -> Result<Config> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| Error::Input(format!("cannot read config `{}`: {e}", path.display())))?;
        Config::from_toml_str(&text, &path.display().to_string())
    }

    pub fn to_toml_string(&self) -> String {
        toml::to_string_pretty(self).expect("a validated config serialises")
    }

    /// The averaging window in orbits: the configured one, or the last half of the run.
    pub fn window_orbits(&self) -> [f64; 2] {
        self.run
            .window
            .unwrap_or([0.5 * self.run.orbits, self.run.orbits])
    }

    /// The radii `[zone_in, zone_out]` where the wave-killing zones begin (FARGO3D's
    /// DampingZone as a period ratio: r_min·zone^(2/3), r_max·zone^(−2/3)); `None`
    /// when damping is off.
    pub fn damping_zone_edges(&self) -> Option<[f64; 2]> {
        let d = &self.damping;
        d.enabled.then(|| {
            [
                self.grid.r_min * d.zone.powf(2.0 / 3.0),
                self.grid.r_max * d.zone.powf(-2.0 / 3.0),
            ]
        })
    }

    /// The kinematic-viscosity prescription.
    pub fn viscosity(&self) -> Viscosity {
        match (self.disc.nu, self.disc.alpha) {
            (Some(nu), _) => Viscosity::Constant(nu),
            (None, Some(a)) => Viscosity::Alpha(a),
            (None, None) => Viscosity::Constant(0.0),
        }
    }

    /// Semi-major axis of every planet, resolving `period_ratio`/`relative_to`:
    /// a = a_ref · ratio^(2/3) · ((1+μ)/(1+μ_ref))^(1/3), so that n_ref / n = ratio exactly.
    pub fn planet_semi_major_axes(&self) -> Result<Vec<f64>> {
        let mut out: Vec<Option<f64>> = self.planets.iter().map(|p| p.a).collect();
        for _ in 0..self.planets.len() {
            for (k, p) in self.planets.iter().enumerate() {
                if out[k].is_some() {
                    continue;
                }
                let (Some(ratio), Some(rel)) = (p.period_ratio, p.relative_to.as_ref()) else {
                    continue;
                };
                if let Some(r) = self.planets.iter().position(|q| &q.name == rel) {
                    if let Some(a_ref) = out[r] {
                        let mu_ref = self.planets[r].mass;
                        out[k] = Some(
                            a_ref
                                * ratio.powf(2.0 / 3.0)
                                * ((1.0 + p.mass) / (1.0 + mu_ref)).cbrt(),
                        );
                    }
                }
            }
        }
        out.iter()
            .zip(&self.planets)
            .map(|(a, p)| {
                a.ok_or_else(|| {
                    Error::field(
                        &format!("planet.{}.a", p.name),
                        "unset",
                        "give `a`, or `period_ratio` with `relative_to` naming a planet whose `a` is known",
                    )
                })
            })
            .collect()
    }
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Viscosity {
    Alpha(f64),
    Constant(f64),
}

/// Where a configuration comes from on the command line.
#[derive(Debug, Clone, Default, clap::Args)]
pub struct ConfigArgs {
    /// Built-in preset (see `lindblad presets`).
    #[arg(long, conflicts_with = "config")]
    pub preset: Option<String>,
    /// TOML configuration file.
    #[arg(long)]
    pub config: Option<std::path::PathBuf>,
    /// Override any field: dotted path, planets and passives by name or index
    /// (planet.B.e=0.03, planet.0.e=0.03); a bare word is a string (numerics.precision=f64);
    /// an empty value removes the key (disc.alpha= with disc.nu=1e-5).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    /// Grid shorthand NRxNPHI (grid.nr, grid.nphi).
    #[arg(long, value_name = "NRxNPHI")]
    pub grid: Option<String>,
    /// Run duration in orbits (run.orbits).
    #[arg(long)]
    pub orbits: Option<f64>,
    /// Averaging window T0:T1 in orbits (run.window).
    #[arg(long, value_name = "T0:T1")]
    pub window: Option<String>,
}

impl ConfigArgs {
    /// The TOML tree before overrides: preset, file, or the `demo` preset.
    pub fn base_value(&self) -> Result<(toml::Value, String)> {
        let (text, origin) = match (&self.preset, &self.config) {
            (Some(p), _) => (preset_text(p)?.to_string(), format!("preset `{p}`")),
            (None, Some(path)) => (
                std::fs::read_to_string(path).map_err(|e| {
                    Error::Input(format!("cannot read config `{}`: {e}", path.display()))
                })?,
                path.display().to_string(),
            ),
            (None, None) => (preset_text("demo")?.to_string(), "preset `demo`".into()),
        };
        let value: toml::Value = toml::from_str(&text)
            .map_err(|e| Error::Input(format!("{origin}: not valid TOML: {e}")))?;
        Ok((value, origin))
    }

    /// Whether any flag that builds a configuration was given: a command that takes
    /// its configuration from a folder (`--resume`, `--task`, `--collect`) refuses them.
    pub fn any_given(&self) -> bool {
        self.preset.is_some()
            || self.config.is_some()
            || !self.set.is_empty()
            || self.grid.is_some()
            || self.orbits.is_some()
            || self.window.is_some()
    }

    /// Resolve to a validated configuration: base, then shorthands, then `--set` in order.
    /// Silent: what `--orbits` changed on its own is in [`ConfigArgs::resolve_with_notes`].
    pub fn resolve(&self) -> Result<Config> {
        Ok(self.resolve_with_notes()?.0)
    }

    /// As [`ConfigArgs::resolve`], and what `--orbits` changed on its own said in one
    /// line on stderr, unless `quiet`: a command's own words, which `--quiet` silences.
    pub fn resolve_telling(&self, quiet: bool) -> Result<Config> {
        let (cfg, notes) = self.resolve_with_notes()?;
        if !quiet {
            for n in notes {
                eprintln!("lindblad: {n}");
            }
        }
        Ok(cfg)
    }

    /// As [`ConfigArgs::resolve`], and the lines that say what `--orbits N` adjusted:
    /// a run shortened (or lengthened) by `--orbits` alone keeps the base's window if it
    /// fits in [0, N] and otherwise averages over the last half of the run; an output
    /// cadence longer than the run becomes one output at its end. Neither happens
    /// where the user gave the key (`--window`, `--set run.window=…`,
    /// `--set run.output_every=…`): what the user typed is checked, never changed.
    pub fn resolve_with_notes(&self) -> Result<(Config, Vec<String>)> {
        let (mut value, origin) = self.base_value()?;
        apply_shorthands(
            &mut value,
            &Shorthands {
                grid: self.grid.clone(),
                orbits: self.orbits,
                window: self.window.clone(),
            },
        )?;
        for s in &self.set {
            apply_override(&mut value, s)?;
        }
        let orbits = self.orbits.or_else(|| {
            self.set.iter().rev().find_map(|s| {
                let (k, v) = s.split_once('=')?;
                (k.trim() == "run.orbits").then(|| v.trim().parse::<f64>().ok())?
            })
        });
        let notes = match orbits {
            Some(n) => fit_to_orbits(&mut value, n, self.window.is_some(), &self.set),
            None => Vec::new(),
        };
        let edited = !self.set.is_empty()
            || self.grid.is_some()
            || self.orbits.is_some()
            || self.window.is_some();
        let origin = if edited {
            format!("{origin} with the command-line overrides")
        } else {
            origin
        };
        Ok((Config::from_value(value, &origin)?, notes))
    }
}

/// The `--orbits N` (or `--set run.orbits=N`) adjustments of
/// [`ConfigArgs::resolve_with_notes`] on the TOML tree.
fn fit_to_orbits(
    value: &mut toml::Value,
    n: f64,
    window_flag: bool,
    set: &[String],
) -> Vec<String> {
    let user_set = |key: &str| {
        set.iter()
            .any(|s| s.split_once('=').map(|(k, _)| k.trim()) == Some(key))
    };
    let Some(run) = value.get_mut("run").and_then(toml::Value::as_table_mut) else {
        return Vec::new();
    };
    let as_f64 = |v: &toml::Value| v.as_float().or_else(|| v.as_integer().map(|i| i as f64));
    let mut parts = Vec::new();
    if !window_flag && !user_set("run.window") && n.is_finite() && n > 0.0 {
        let window = run
            .get("window")
            .and_then(toml::Value::as_array)
            .and_then(|w| Some([as_f64(w.first()?)?, as_f64(w.get(1)?)?]));
        if let Some([t0, t1]) = window {
            if t1 > n {
                run.remove("window");
                parts.push(format!(
                    "the window [{t0}, {t1}] does not fit, averaging over the last half [{}, {n}]",
                    0.5 * n
                ));
            }
        }
    }
    if !user_set("run.output_every") && n.is_finite() && n > 0.0 {
        let every = run
            .get("output_every")
            .and_then(as_f64)
            .unwrap_or(Run::default().output_every);
        if every > n {
            run.insert("output_every".into(), toml::Value::Float(n));
            parts.push(format!(
                "output_every {every} is longer than the run, one output at its end (output_every = {n})"
            ));
        }
    }
    if parts.is_empty() {
        Vec::new()
    } else {
        vec![format!("--orbits {n}: {}", parts.join("; "))]
    }
}
