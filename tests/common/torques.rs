//! The torque runs that `tests/torque_frames.rs` and `tests/studies.rs` share: the
//! planets and disc of `../shared/reference/fargo3d-moving-planets.md` (the paper's
//! disc, one planet on a fixed orbit), a run's configuration from its planet, frame,
//! CFL number, start within a cell and numerics, and the mean torque over a grid's
//! window, each run made once per test binary and held to its record
//! (`measured::LINDBLAD`).
//!
//! - A: μ = 3e-5 at a = 1.5874 (Ω_p = 0.5), the paper's outer planet;
//! - P: μ = 1e-5 at a = 1 (Ω_p = 1), the `circular-planet` preset;
//! - B: μ = 1e-5 at a = 1, e = 0.1, the `paper-single-inner` preset.

use super::measured;
use super::{gpu, gpu_lock, preset};
use lindblad::config::{Config, SubcellRemap, ORBIT};
use lindblad::hydro::Ensemble;
use std::collections::HashMap;
use std::sync::Mutex;

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Body {
    A,
    P,
    /// The eccentric inner planet alone (`paper-single-inner`).
    B,
}

/// The numerics beyond frame and CFL number: the sub-cell remap, the planet's
/// softening (in H at the planet) and the grid with its run length.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Setup {
    pub remap: SubcellRemap,
    /// `numerics.spectral_reach` (read with the spectral shift).
    pub reach: f64,
    pub softening: f64,
    pub grid: Grid,
}

/// A grid and how long it runs: `orbits`, the mean taken over [`from`, `orbits`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Grid {
    /// 96×160 for 2 orbits, [1, 2]: the fast tier.
    Small,
    /// 192×320 for 6 orbits, [3, 6]: the reference file's runs.
    Reference,
    /// 384×640 for 3 orbits, [1, 3]: the reference file's finer runs.
    Fine,
}

impl Grid {
    pub fn cells(self) -> (u32, u32) {
        match self {
            Grid::Small => (96, 160),
            Grid::Reference => (192, 320),
            Grid::Fine => (384, 640),
        }
    }

    pub fn orbits(self) -> (u64, f64) {
        match self {
            Grid::Small => (2, 1.0),
            Grid::Reference => (6, 3.0),
            Grid::Fine => (3, 1.0),
        }
    }
}

/// FARGO3D's scheme, PPM, with the presets' softening 0.6 (1.5 cells at 192×320): the
/// studies of the remap's error and the comparisons with FARGO3D like for like. The
/// default, the spectral shift, is `PRESET.with(SubcellRemap::Spectral)`.
pub const PRESET: Setup = Setup {
    remap: SubcellRemap::Ppm,
    reach: DEFAULT_REACH,
    softening: 0.6,
    grid: Grid::Reference,
};

/// The configuration's default `numerics.spectral_reach`.
pub const DEFAULT_REACH: f64 = lindblad::config::SPECTRAL_REACH;

/// A reach wider than any grid of these runs: the spectral shift on every row.
pub const EVERY_ROW: f64 = 1000.0;

impl Setup {
    pub fn with(self, remap: SubcellRemap) -> Setup {
        Setup { remap, ..self }
    }

    pub fn reach(self, reach: f64) -> Setup {
        Setup { reach, ..self }
    }

    pub fn on(self, grid: Grid) -> Setup {
        Setup { grid, ..self }
    }
}

/// `offset`: the planet's start λ0 in cells of Δφ (0: on a cell face).
pub fn config(body: Body, omega_f: f64, cfl: f64, offset: f64, setup: Setup) -> Config {
    let mut c = match body {
        Body::B => {
            let mut c = preset("paper-single-inner");
            c.run.torque_samples_per_orbit = 20;
            c
        }
        Body::A | Body::P => preset("circular-planet"),
    };
    if let Body::A = body {
        c.planets[0].mass = 3e-5;
        c.planets[0].a = Some(1.5874116344655045);
    }
    c.numerics.frame_rotation = omega_f;
    c.numerics.cfl = cfl;
    c.numerics.subcell_remap = setup.remap;
    c.numerics.spectral_reach = setup.reach;
    c.planets[0].softening = setup.softening;
    (c.grid.nr, c.grid.nphi) = setup.grid.cells();
    c.planets[0].lambda0 += offset * std::f64::consts::TAU / c.grid.nphi as f64;
    c.validate().unwrap_or_else(|e| panic!("{e}"));
    c
}

/// A run: the planet, the bits of Ω_f, of the CFL number, of the offset, of the
/// softening and of the reach, the remap and the grid.
type Case = (Body, u64, u64, u64, u64, u64, SubcellRemap, Grid);

/// Runs already made by another test of this file (the tests share cases).
static DONE: Mutex<Option<HashMap<Case, f64>>> = Mutex::new(None);

/// Mean torque per unit planet mass over the reference window of a reference run,
/// the planet starting on a cell face.
pub fn torque(body: Body, omega_f: f64, cfl: f64) -> f64 {
    torque_with(body, omega_f, cfl, 0.0, PRESET)
}

/// The same, the planet starting `offset` cells from a face.
pub fn torque_at(body: Body, omega_f: f64, cfl: f64, offset: f64) -> f64 {
    torque_with(body, omega_f, cfl, offset, PRESET)
}

/// The same, with other numerics.
pub fn torque_with(body: Body, omega_f: f64, cfl: f64, offset: f64, setup: Setup) -> f64 {
    let _g = gpu_lock();
    let key = (
        body,
        omega_f.to_bits(),
        cfl.to_bits(),
        offset.to_bits(),
        setup.softening.to_bits(),
        setup.reach.to_bits(),
        setup.remap,
        setup.grid,
    );
    if let Some(t) = DONE
        .lock()
        .unwrap()
        .get_or_insert_with(HashMap::new)
        .get(&key)
    {
        return *t;
    }
    let c = config(body, omega_f, cfl, offset, setup);
    let (orbits, from) = setup.grid.orbits();
    let t0 = std::time::Instant::now();
    let t = mean_torque(&c, orbits, from);
    // The reach names a spectral run's rows: `reach all` where every row is shifted.
    let remap = match setup.remap {
        SubcellRemap::Spectral if setup.reach >= EVERY_ROW => "Spectral reach all".to_string(),
        SubcellRemap::Spectral => format!("Spectral reach {}", setup.reach),
        other => format!("{other:?}"),
    };
    let name = format!(
        "{body:?} Ω_f {omega_f} CFL {cfl} offset {offset} {remap} softening {} {:?}",
        setup.softening, setup.grid
    );
    println!(
        "{name}: torque {t:.4e} ({:.0} s)",
        t0.elapsed().as_secs_f64()
    );
    measured::check(&name, t);
    DONE.lock()
        .unwrap()
        .get_or_insert_with(HashMap::new)
        .insert(key, t);
    t
}

/// A run of `c` for `orbits` orbits: the first planet's mean torque per unit mass
/// over [from, orbits].
pub fn mean_torque(c: &Config, orbits: u64, from: f64) -> f64 {
    let mut e = Ensemble::new(gpu(), vec![c.clone()]).unwrap_or_else(|err| panic!("{err}"));
    let per_orbit = c.run.torque_samples_per_orbit as u64;
    let (mut sum, mut time) = (0.0, 0.0);
    e.advance(orbits * per_orbit, &mut |r| {
        if r.t_start >= from * ORBIT - 1e-9 {
            sum += r.bodies[0][0].torque_dt;
            time += r.t_end - r.t_start;
        }
        Ok(())
    })
    .unwrap_or_else(|err| panic!("{err}"));
    sum / time
}
