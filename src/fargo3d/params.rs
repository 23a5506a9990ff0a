//! lindblad's configuration in FARGO3D's parameter names, both ways.
//!
//! lindblad implements FARGO3D's `fargo` setup (2D cylindrical, locally isothermal,
//! Stockholm damping, planets on fixed orbits; docs/physics.md), so a FARGO3D parameter
//! file of that kind maps onto one configuration. Every parameter is either mapped,
//! harmless to lindblad (display and output controls, 3D-only or other-setup values
//! that the fargo setup never reads), or accepted only at the value lindblad
//! implements; anything else is listed and the import refused, never dropped.
//! Absent parameters take FARGO3D's defaults (`std/stdpar.par`), as FARGO3D does.

use super::parfile::{ParFile, PlanetLine, Value};
use crate::config::{Config, Damping, Disc, Planet, Run, ORBIT};
use crate::error::{Error, Result};
use std::f64::consts::PI;

/// Parameters a lindblad run never reads: display and output controls of FARGO3D,
/// and values that only other set-ups, 3D meshes or the build read.
const HARMLESS: &[&str] = &[
    "OUTPUTDIR",
    "PLOTLOG",
    "FIELD",
    "CMAP",
    "COLORBAR",
    "AUTOCOLOR",
    "ASPECT",
    "VMIN",
    "VMAX",
    "PLOTLINE",
    "VTK",
    "REALTYPE",
    "FUNCARCHFILE",
    "NSNAP",
    "ZMIN",
    "ZMAX",
    "XMA",
    "XMB",
    "XMC",
    "YMA",
    "YMB",
    "YMC",
    "YMY0",
    "OORTA",
    "RESONANCE",
    "KILLINGBCCOLATITUDE",
    "GAMMA",
    "CS",
    "PERIODICZ",
    "PERIODICY",
    "WRITEDENSITY",
    "WRITEENERGY",
    "WRITEBX",
    "WRITEBY",
    "WRITEBZ",
    "WRITEVX",
    "WRITEVY",
    "WRITEVZ",
    "WRITEDIVERGENCE",
    "WRITEENERGYRAD",
    "WRITETAU",
];

/// Parameters accepted only at the value lindblad implements: (name, FARGO3D's
/// default, does a value match, what lindblad does instead).
type Fixed = (&'static str, &'static str, fn(&str) -> bool, &'static str);

fn zero(v: &str) -> bool {
    v.parse::<f64>() == Ok(0.0)
}
fn no(v: &str) -> bool {
    matches!(v.to_ascii_lowercase().as_str(), "no" | "0" | "false")
}
fn yes(v: &str) -> bool {
    matches!(v.to_ascii_lowercase().as_str(), "yes" | "1" | "true")
}
fn one(v: &str) -> bool {
    v.parse::<f64>() == Ok(1.0)
}

const FIXED: &[Fixed] = &[
    ("NZ", "1", one, "lindblad is 2D: Nz must be 1"),
    (
        "INDIRECTTERM",
        "no",
        yes,
        "lindblad always includes the star's reflex (indirect) term: IndirectTerm must be yes",
    ),
    (
        "EXCLUDEHILL",
        "no",
        no,
        "every cell counts in the torque: ExcludeHill must be no",
    ),
    (
        "ROCHESMOOTHING",
        "0",
        zero,
        "the softening is ThicknessSmoothing × H: RocheSmoothing must be 0",
    ),
    (
        "MASSTAPER",
        "0",
        zero,
        "planet masses are never tapered: MassTaper must be 0",
    ),
    (
        "INCLINATION",
        "0",
        zero,
        "orbits are in the disc plane: Inclination must be 0",
    ),
    (
        "NOISE",
        "0",
        zero,
        "the initial disc is unperturbed: Noise must be 0",
    ),
    (
        "VERTICALDAMPING",
        "0",
        zero,
        "2D: VerticalDamping must be 0",
    ),
    (
        "BETA",
        "0",
        zero,
        "locally isothermal, no cooling: Beta must be 0",
    ),
    ("OHMICDIFFUSIONCOEFF", "0", zero, "no MHD: must be 0"),
    ("HALLEFFECTCOEFF", "0", zero, "no MHD: must be 0"),
    ("AMBIPOLARDIFFUSIONCOEFF", "0", zero, "no MHD: must be 0"),
    (
        "RELEASEDATE",
        "0",
        zero,
        "planets are present from t = 0: ReleaseDate must be 0",
    ),
    (
        "RELEASERADIUS",
        "0",
        zero,
        "planets are present from t = 0: ReleaseRadius must be 0",
    ),
    (
        "SPACING",
        "Lin",
        // FARGO3D's LowTasks.c: `Lo…` is logarithmic, `F` from domain files,
        // `N` non-uniform; anything else is uniform.
        |v| {
            let u = v.to_ascii_uppercase();
            !(u.starts_with("LO") || u.starts_with('F') || u.starts_with('N'))
        },
        "lindblad's radial cells are uniform: Spacing must be Lin",
    ),
    (
        "COORDINATES",
        "cylindrical",
        |v| v.eq_ignore_ascii_case("cylindrical") || v.eq_ignore_ascii_case("standard"),
        "lindblad is 2D cylindrical",
    ),
    (
        "SETUP",
        "fargo",
        |v| v.eq_ignore_ascii_case("fargo"),
        "lindblad implements FARGO3D's fargo setup (locally isothermal disc, Stockholm damping)",
    ),
];

/// Parameters mapped onto the configuration.
const MAPPED: &[&str] = &[
    "ASPECTRATIO",
    "SIGMA0",
    "SIGMASLOPE",
    "FLARINGINDEX",
    "NU",
    "ALPHA",
    "DAMPINGZONE",
    "TAUDAMP",
    "THICKNESSSMOOTHING",
    "ECCENTRICITY",
    "SEMIMAJORAXIS",
    "ORBITALRADIUS",
    "PLANETMASS",
    "PLANETCONFIG",
    "NX",
    "NY",
    "XMIN",
    "XMAX",
    "YMIN",
    "YMAX",
    "OMEGAFRAME",
    "FRAME",
    "CFL",
    "DT",
    "NINTERM",
    "NTOT",
];

/// Whether an import keeps a parameter: for the list the refusal prints.
fn classify(p: &super::parfile::Param) -> Option<String> {
    let name = p.name.as_str();
    if MAPPED.contains(&name) || HARMLESS.contains(&name) {
        return None;
    }
    if let Some((_, _, ok, why)) = FIXED.iter().find(|f| f.0 == name) {
        return (!ok(&p.value))
            .then(|| format!("{} = {} (line {}): {why}", p.name, p.value, p.line));
    }
    Some(format!(
        "{} = {} (line {}): not a parameter of FARGO3D's fargo setup that lindblad knows",
        p.name, p.value, p.line
    ))
}

/// A FARGO3D parameter file and its planets as a lindblad configuration, or the
/// list of every parameter lindblad does not support (exit 2).
pub fn config_from_fargo3d(
    par: &ParFile,
    planets: &[PlanetLine],
    planets_origin: &str,
) -> Result<Config> {
    let mut refused: Vec<String> = par.params.iter().filter_map(classify).collect();
    refuse_absent_defaults(par, &mut refused);
    let n = Numbers::read(par, &mut refused);
    let (nr, nphi) = grid_cells(&n, &mut refused);
    let samples = samples_per_orbit(n.dt, &mut refused);
    let ninterm = whole("Ninterm", n.ninterm, &mut refused);
    let ntot = whole("Ntot", n.ntot, &mut refused);
    check_planets(par, planets, planets_origin, n.smoothing, &mut refused);
    let planets = placed_planets(planets, &n);
    let frame_rotation = frame_rotation(par, &planets, &n, &mut refused);
    if !refused.is_empty() {
        return Err(Error::Input(format!(
            "{}: {} parameter(s) lindblad does not support (nothing written):\n  {}",
            par.origin,
            refused.len(),
            refused.join("\n  ")
        )));
    }
    let mut cfg = Config::default();
    cfg.grid.nr = nr;
    cfg.grid.nphi = nphi;
    cfg.grid.r_min = n.ymin;
    cfg.grid.r_max = n.ymax;
    cfg.disc = disc(&n);
    cfg.damping = damping(&n);
    cfg.numerics.cfl = n.cfl;
    cfg.numerics.frame_rotation = frame_rotation;
    cfg.planets = lindblad_planets(&planets, &n);
    cfg.run = Run {
        orbits: ntot / samples,
        output_every: ninterm / samples,
        window: None,
        torque_samples_per_orbit: samples as u32,
    };
    cfg.validate().map_err(|e| match e {
        Error::Input(m) => Error::Input(format!("{} as a lindblad configuration: {m}", par.origin)),
        e => e,
    })?;
    Ok(cfg)
}

/// Refuse each parameter whose FARGO3D default lindblad cannot run, when it is absent
/// from `par` (so FARGO3D would run with that default).
fn refuse_absent_defaults(par: &ParFile, refused: &mut Vec<String>) {
    for (name, default, ok, why) in FIXED {
        if par.get(name).is_none() && !ok(default) {
            refused.push(format!(
                "{name} absent (FARGO3D's default {default}): {why}"
            ));
        }
    }
}

/// The disc: FARGO3D's alpha viscosity where Alpha > 0, else its constant Nu.
fn disc(n: &Numbers) -> Disc {
    Disc {
        aspect_ratio: n.aspect,
        flaring_index: n.flaring,
        sigma0: n.sigma0,
        sigma_slope: n.slope,
        alpha: (n.alpha > 0.0).then_some(n.alpha),
        nu: (n.alpha <= 0.0).then_some(n.nu),
    }
}

/// The wave-damping zones: FARGO3D's "values smaller than one prevent damping", so
/// a DampingZone of at most 1 turns damping off (and lindblad's default zone is kept).
fn damping(n: &Numbers) -> Damping {
    Damping {
        enabled: n.zone > 1.0,
        zone: if n.zone > 1.0 {
            n.zone
        } else {
            Damping::default().zone
        },
        tau: n.tau,
    }
}

/// The planets as lindblad's: the file's one Eccentricity and ThicknessSmoothing for
/// all of them, each starting as FARGO3D starts it.
fn lindblad_planets(planets: &[PlanetLine], n: &Numbers) -> Vec<Planet> {
    planets
        .iter()
        .map(|p| Planet {
            name: p.name.clone(),
            mass: p.mass,
            a: Some(p.distance),
            period_ratio: None,
            relative_to: None,
            e: n.ecc,
            // FARGO3D starts every planet at apocentre on +x: ϖ = π, λ0 = 0.
            varpi: if n.ecc != 0.0 { PI } else { 0.0 },
            lambda0: 0.0,
            softening: n.smoothing,
        })
        .collect()
}

/// The numeric parameters lindblad reads, with FARGO3D's defaults where absent; one
/// that is not a finite number is refused and takes its default.
struct Numbers {
    aspect: f64,
    sigma0: f64,
    slope: f64,
    flaring: f64,
    nu: f64,
    alpha: f64,
    zone: f64,
    tau: f64,
    smoothing: f64,
    ecc: f64,
    semi: f64,
    orbital_radius: f64,
    planet_mass: f64,
    nx: f64,
    ny: f64,
    xmin: f64,
    xmax: f64,
    ymin: f64,
    ymax: f64,
    omega_frame: f64,
    cfl: f64,
    dt: f64,
    ninterm: f64,
    ntot: f64,
}

impl Numbers {
    fn read(par: &ParFile, refused: &mut Vec<String>) -> Numbers {
        let mut real = |name: &str, default: f64| -> f64 {
            match par.get(name) {
                None => default,
                Some(p) => match p.value.parse::<f64>() {
                    Ok(x) if x.is_finite() => x,
                    _ => {
                        refused.push(format!(
                            "{} = {} (line {}): not a number",
                            p.name, p.value, p.line
                        ));
                        default
                    }
                },
            }
        };
        let n = Numbers {
            aspect: real("ASPECTRATIO", 0.05),
            sigma0: real("SIGMA0", 1.0),
            slope: real("SIGMASLOPE", 0.0),
            flaring: real("FLARINGINDEX", 0.0),
            nu: real("NU", 0.0),
            alpha: real("ALPHA", 0.0),
            zone: real("DAMPINGZONE", 1.15),
            tau: real("TAUDAMP", 0.3),
            smoothing: real("THICKNESSSMOOTHING", 0.0),
            ecc: real("ECCENTRICITY", 0.0),
            semi: real("SEMIMAJORAXIS", 0.0),
            orbital_radius: real("ORBITALRADIUS", 0.0),
            planet_mass: real("PLANETMASS", 0.0),
            nx: real("NX", 1.0),
            ny: real("NY", 1.0),
            xmin: real("XMIN", 0.0),
            xmax: real("XMAX", 1.0),
            ymin: real("YMIN", 0.0),
            ymax: real("YMAX", 1.0),
            omega_frame: real("OMEGAFRAME", 0.0),
            cfl: real("CFL", 0.44),
            dt: real("DT", 0.314159265359),
            ninterm: real("NINTERM", f64::NAN),
            ntot: real("NTOT", f64::NAN),
        };
        let (xmin, xmax) = (n.xmin, n.xmax);
        if n.nu > 0.0 && n.alpha > 0.0 {
            refused.push(format!(
                "Nu = {} and Alpha = {}: which one acts depends on FARGO3D's build \
                 (VISCOSITY or ALPHAVISCOSITY); give one of them",
                n.nu, n.alpha
            ));
        }
        if (xmin + PI).abs() > 1e-9 || (xmax - PI).abs() > 1e-9 {
            refused.push(format!(
                "Xmin = {xmin}, Xmax = {xmax}: lindblad's grid is the whole disc, Xmin = −π, Xmax = π"
            ));
        }
        n
    }
}

/// (nr, nphi) from Ny and Nx.
fn grid_cells(n: &Numbers, refused: &mut Vec<String>) -> (u32, u32) {
    let mut int = |name: &str, x: f64| -> u32 {
        if x.fract() == 0.0 && (1.0..4.0e9).contains(&x) {
            x as u32
        } else {
            refused.push(format!("{name} = {x}: a whole number ≥ 1"));
            1
        }
    };
    let nphi = int("Nx", n.nx);
    let nr = int("Ny", n.ny);
    (nr, nphi)
}

/// Torque samples per orbit: lindblad samples the torques every DT, so DT must divide
/// an orbit.
fn samples_per_orbit(dt: f64, refused: &mut Vec<String>) -> f64 {
    let samples = (ORBIT / dt).round();
    if !(dt > 0.0 && samples >= 1.0 && ((ORBIT / dt) - samples).abs() < 1e-6 * samples) {
        refused.push(format!(
            "DT = {dt}: lindblad samples torques in whole fractions of an orbit; DT must be 2π/N \
             (e.g. 0.314159265359 for N = 20)"
        ));
    }
    samples.max(1.0)
}

/// Ninterm or Ntot, which lindblad needs to know the run's length and cadence.
fn whole(name: &str, x: f64, refused: &mut Vec<String>) -> f64 {
    if x.is_nan() {
        refused.push(format!(
            "{name} absent: lindblad needs the run's length and cadence"
        ));
        1.0
    } else if x.fract() != 0.0 || x < 1.0 {
        refused.push(format!("{name} = {x}: a whole number ≥ 1"));
        1.0
    } else {
        x
    }
}

/// What lindblad's fixed, softened orbits need of the planets.
fn check_planets(
    par: &ParFile,
    planets: &[PlanetLine],
    planets_origin: &str,
    smoothing: f64,
    refused: &mut Vec<String>,
) {
    if !planets.is_empty() && smoothing <= 0.0 {
        let given = par
            .get("THICKNESSSMOOTHING")
            .map_or("absent (FARGO3D's default 0)".to_string(), |p| {
                format!("= {} (line {})", p.value, p.line)
            });
        refused.push(format!(
            "THICKNESSSMOOTHING {given}: lindblad softens each planet's potential over \
             ThicknessSmoothing × H, which must be > 0 (the fargo setup uses 0.6)"
        ));
    }
    if planets.iter().any(|p| p.feels_disk || p.feels_others) {
        refused.push(format!(
            "{planets_origin}: FeelsDisk / FeelsOthers = YES: lindblad keeps every orbit fixed (the paper's set-up); set both to NO"
        ));
    }
    for p in planets.iter().filter(|p| p.accretion != 0.0) {
        refused.push(format!(
            "{planets_origin}: planet {} has Accretion = {}: lindblad does not accrete; set it to 0",
            p.name, p.accretion
        ));
    }
}

/// The planets where FARGO3D puts them (its InitPlanetarySystem): SemiMajorAxis and
/// PlanetMass replace the first planet's values; OrbitalRadius scales every distance.
fn placed_planets(planets: &[PlanetLine], n: &Numbers) -> Vec<PlanetLine> {
    let mut planets: Vec<PlanetLine> = planets.to_vec();
    if let Some(p0) = planets.first_mut() {
        if n.semi > 0.0 {
            p0.distance = n.semi;
        }
        if n.planet_mass > 1e-18 {
            p0.mass = n.planet_mass;
        }
    }
    if n.orbital_radius > 1e-30 {
        for p in &mut planets {
            p.distance *= n.orbital_radius;
        }
    }
    planets
}

/// The grid's rotation rate from Frame: F turns at OmegaFrame; G (and C on a circular
/// orbit) with planet 0's guiding centre, its mean motion, constant on lindblad's fixed
/// orbit.
fn frame_rotation(
    par: &ParFile,
    planets: &[PlanetLine],
    n: &Numbers,
    refused: &mut Vec<String>,
) -> f64 {
    let frame = par
        .get("FRAME")
        .map_or("fixed".to_string(), |p| p.value.clone());
    match frame.to_ascii_lowercase().chars().next() {
        Some('f') => n.omega_frame,
        Some('g') | Some('c') if !planets.is_empty() => {
            if frame.to_ascii_lowercase().starts_with('c') && n.ecc != 0.0 {
                refused.push(format!(
                    "Frame = {frame} with Eccentricity = {}: the frame would follow the planet's varying \
                     angular speed; lindblad's grid turns at a constant rate (use Frame G or F)",
                    n.ecc
                ));
            }
            let p = &planets[0];
            ((1.0 + p.mass) / p.distance.powi(3)).sqrt()
        }
        _ => {
            refused.push(format!(
                "Frame = {frame}: lindblad's grid turns at a constant rate: Frame F (OmegaFrame), or G/C with a planet"
            ));
            n.omega_frame
        }
    }
}

/// The planets of a configuration as a FARGO3D planet configuration (fixed orbits:
/// no accretion, feeling neither disc nor each other). Passive particles are not
/// planets and are left out.
pub fn planet_lines(cfg: &Config) -> Result<Vec<PlanetLine>> {
    let axes = cfg.planet_semi_major_axes()?;
    Ok(cfg
        .planets
        .iter()
        .zip(axes)
        .map(|(p, a)| PlanetLine {
            name: p.name.clone(),
            distance: a,
            mass: p.mass,
            accretion: 0.0,
            feels_disk: false,
            feels_others: false,
        })
        .collect())
}

/// What a configuration cannot say in FARGO3D's parameters (each planet's own
/// elements, a softening per planet, lindblad-only numerics): one line each. An
/// export still writes every file; `lindblad.toml` next to them holds the whole truth.
pub fn not_expressible(cfg: &Config) -> Vec<String> {
    let mut out = Vec::new();
    if let Some(p0) = cfg.planets.first() {
        let apocentre = |p: &Planet| p.e == 0.0 || (p.varpi - PI).abs() < 1e-12 && p.lambda0 == 0.0;
        let start = |p: &Planet| p.e == 0.0 && p.lambda0 == 0.0 || apocentre(p) && p.e != 0.0;
        if cfg.planets.iter().any(|p| p.e != p0.e) {
            out.push("planets with different eccentricities (FARGO3D has one Eccentricity)".into());
        }
        if cfg.planets.iter().any(|p| !start(p)) {
            out.push("a planet that does not start at apocentre on +x (FARGO3D's start)".into());
        }
        if cfg.planets.iter().any(|p| p.softening != p0.softening) {
            out.push(
                "planets with different softenings (FARGO3D has one ThicknessSmoothing)".into(),
            );
        }
    }
    if !cfg.passives.is_empty() {
        out.push("passive particles (in the planet and torque files after the planets, not in planets.cfg)".into());
    }
    let n = &cfg.numerics;
    if n.artificial_viscosity != 1.41 {
        out.push(format!(
            "artificial_viscosity = {} (FARGO3D's CVNR is 1.41, a build constant)",
            n.artificial_viscosity
        ));
    }
    if !n.orbital_advection {
        out.push("orbital_advection = false (FARGO3D's -DSTANDARD build option)".into());
    }
    if n.boundary != crate::config::Boundary::Fargo {
        out.push("boundary = closed (the fargo setup's boundaries are the other choice)".into());
    }
    if n.subcell_remap != crate::config::SubcellRemap::Ppm {
        use crate::config::SubcellRemap;
        let name = match n.subcell_remap {
            SubcellRemap::Ppm => "ppm",
            SubcellRemap::Weno => "weno",
            SubcellRemap::Spectral => "spectral",
        };
        out.push(format!(
            "subcell_remap = {name} (FARGO3D moves the sub-cell fraction with PPA, which is \
             lindblad's subcell_remap = \"ppm\")"
        ));
    }
    if n.fixed_dt.is_some() {
        out.push("fixed_dt (FARGO3D's timestep is always the CFL one)".into());
    }
    out
}

/// The configuration in FARGO3D's parameter names, as `variables.par` holds them.
pub fn variables(cfg: &Config, output_dir: &str) -> Vec<(&'static str, Value)> {
    let spo = cfg.run.torque_samples_per_orbit as f64;
    let (total, per) = cfg.sample_intervals();
    let p0 = cfg.planets.first();
    let d = &cfg.disc;
    vec![
        ("Setup", Value::Str("fargo".into())),
        ("AspectRatio", Value::Real(d.aspect_ratio)),
        ("Sigma0", Value::Real(d.sigma0)),
        ("SigmaSlope", Value::Real(d.sigma_slope)),
        ("FlaringIndex", Value::Real(d.flaring_index)),
        ("Nu", Value::Real(d.nu.unwrap_or(0.0))),
        ("Alpha", Value::Real(d.alpha.unwrap_or(0.0))),
        (
            "DampingZone",
            Value::Real(if cfg.damping.enabled {
                cfg.damping.zone
            } else {
                1.0
            }),
        ),
        ("TauDamp", Value::Real(cfg.damping.tau)),
        ("PlanetConfig", Value::Str("planets.cfg".into())),
        (
            "ThicknessSmoothing",
            Value::Real(p0.map_or(0.6, |p| p.softening)),
        ),
        ("RocheSmoothing", Value::Real(0.0)),
        ("Eccentricity", Value::Real(p0.map_or(0.0, |p| p.e))),
        ("ExcludeHill", Value::Bool(false)),
        ("IndirectTerm", Value::Bool(true)),
        ("Nx", Value::Int(cfg.grid.nphi as i64)),
        ("Ny", Value::Int(cfg.grid.nr as i64)),
        ("Nz", Value::Int(1)),
        ("Xmin", Value::Real(-PI)),
        ("Xmax", Value::Real(PI)),
        ("Ymin", Value::Real(cfg.grid.r_min)),
        ("Ymax", Value::Real(cfg.grid.r_max)),
        ("Spacing", Value::Str("Lin".into())),
        ("Coordinates", Value::Str("cylindrical".into())),
        ("OmegaFrame", Value::Real(cfg.numerics.frame_rotation)),
        ("Frame", Value::Str("F".into())),
        ("CFL", Value::Real(cfg.numerics.cfl)),
        ("DT", Value::Real(ORBIT / spo)),
        ("Ninterm", Value::Int(per as i64)),
        ("Ntot", Value::Int(total as i64)),
        ("OutputDir", Value::Str(output_dir.into())),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every parameter of FARGO3D's std/stdpar.par (its defaults for every set-up)
    /// and of setups/fargo/fargo.par.
    const STDPAR: &[&str] = &[
        "NX",
        "NY",
        "NZ",
        "XMIN",
        "XMAX",
        "YMIN",
        "YMAX",
        "ZMIN",
        "ZMAX",
        "XMA",
        "XMB",
        "XMC",
        "YMA",
        "YMB",
        "YMC",
        "YMY0",
        "OORTA",
        "SIGMASLOPE",
        "ECCENTRICITY",
        "INCLINATION",
        "THICKNESSSMOOTHING",
        "ROCHESMOOTHING",
        "ASPECTRATIO",
        "SIGMA0",
        "FLARINGINDEX",
        "NU",
        "CS",
        "FRAME",
        "OMEGAFRAME",
        "INDIRECTTERM",
        "EXCLUDEHILL",
        "MASSTAPER",
        "NOISE",
        "VERTICALDAMPING",
        "SPACING",
        "COORDINATES",
        "GAMMA",
        "ALPHA",
        "PLANETCONFIG",
        "PERIODICZ",
        "PERIODICY",
        "OHMICDIFFUSIONCOEFF",
        "HALLEFFECTCOEFF",
        "AMBIPOLARDIFFUSIONCOEFF",
        "RESONANCE",
        "DAMPINGZONE",
        "TAUDAMP",
        "KILLINGBCCOLATITUDE",
        "BETA",
        "CFL",
        "VTK",
        "REALTYPE",
        "PLANETMASS",
        "FIELD",
        "CMAP",
        "PLOTLOG",
        "COLORBAR",
        "AUTOCOLOR",
        "ASPECT",
        "VMIN",
        "VMAX",
        "PLOTLINE",
        "ORBITALRADIUS",
        "RELEASEDATE",
        "RELEASERADIUS",
        "SEMIMAJORAXIS",
        "FUNCARCHFILE",
        "SETUP",
        "NSNAP",
        "WRITEDENSITY",
        "WRITEENERGY",
        "WRITEBX",
        "WRITEBY",
        "WRITEBZ",
        "WRITEVX",
        "WRITEVY",
        "WRITEVZ",
        "WRITEDIVERGENCE",
        "WRITEENERGYRAD",
        "WRITETAU",
        "DT",
        "NINTERM",
        "NTOT",
        "OUTPUTDIR",
    ];

    /// Every parameter of STDPAR is known: mapped, harmless or checked.
    #[test]
    fn every_standard_fargo3d_parameter_is_known() {
        let fixed: Vec<&str> = FIXED.iter().map(|f| f.0).collect();
        for name in STDPAR {
            assert!(
                MAPPED.contains(name) || HARMLESS.contains(name) || fixed.contains(name),
                "{name} is not classified"
            );
        }
        // The checked ones at their lindblad values pass, at others they are listed.
        let par = ParFile::parse("Spacing Lin\nNz 1\nIndirectTerm yes\n", "t").unwrap();
        assert!(par.params.iter().all(|p| classify(p).is_none()));
        let par = ParFile::parse("Spacing Log\nNz 8\nIndirectTerm no\n", "t").unwrap();
        assert!(par.params.iter().all(|p| classify(p).is_some()));
    }

    #[test]
    fn a_planet_needs_a_softening() {
        let text = "Nx 32\nNy 16\nXmin -3.14159265358979323844\nXmax 3.14159265358979323844\n\
                    Ymin 0.4\nYmax 2.5\nIndirectTerm yes\nNinterm 3\nNtot 6\n";
        let planet = PlanetLine {
            name: "J".into(),
            distance: 1.0,
            mass: 1e-3,
            accretion: 0.0,
            feels_disk: false,
            feels_others: false,
        };
        let par = ParFile::parse(text, "t.par").unwrap();
        let e = config_from_fargo3d(&par, std::slice::from_ref(&planet), "j.cfg")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("THICKNESSSMOOTHING absent") && e.contains("> 0"),
            "{e}"
        );
        let par = ParFile::parse(&format!("{text}ThicknessSmoothing 0.6\n"), "t.par").unwrap();
        let c = config_from_fargo3d(&par, &[planet], "j.cfg").unwrap();
        assert_eq!(c.planets[0].softening, 0.6);
        // Without planets a softening is not needed.
        let par = ParFile::parse(text, "t.par").unwrap();
        assert!(config_from_fargo3d(&par, &[], "none")
            .unwrap()
            .planets
            .is_empty());
    }
}
