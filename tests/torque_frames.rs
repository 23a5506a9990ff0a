//! The torque on a planet does not depend on how the grid turns, nor (where FARGO3D's
//! own torque does not either) on the timestep: the planets and disc of
//! `../shared/reference/fargo3d-moving-planets.md` (192×320, paper's disc, one planet
//! on a fixed circular orbit, mean torque over orbits [3, 6] of a 6-orbit run), each
//! compared with FARGO3D's values from that file.
//!
//! - A: μ = 3e-5 at a = 1.5874 (Ω_p = 0.5), the paper's outer planet;
//! - P: μ = 1e-5 at a = 1 (Ω_p = 1), the `circular-planet` preset.
//!
//! Runs take 20 s (CFL 0.44) to 80 s (CFL 0.11) each at 192×320 on lavapipe with two
//! cores, 1 to 4 minutes at 384×640; the tests share them (sixteen runs in all).
//! `cargo test --release --test torque_frames -- --nocapture` prints the torques.

use lindblad::config::{preset_text, Config, SubcellRemap, ORBIT};
use lindblad::gpu::Gpu;
use lindblad::hydro::Ensemble;
use std::collections::HashMap;
use std::sync::{Mutex, MutexGuard};

static GPU_LOCK: Mutex<()> = Mutex::new(());

fn gpu_lock() -> MutexGuard<'static, ()> {
    GPU_LOCK.lock().unwrap_or_else(|p| p.into_inner())
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
enum Body {
    A,
    P,
}

/// The numerics beyond frame and CFL number: the sub-cell remap and the planet's
/// softening (in H at the planet).
#[derive(Clone, Copy, Debug, PartialEq)]
struct Setup {
    remap: SubcellRemap,
    softening: f64,
    /// 384×640 for 3 orbits, the mean over orbits [1, 3] (the reference file's finer
    /// runs), instead of 192×320 for 6, [3, 6].
    fine: bool,
}

/// The preset's: PPM, softening 0.6 (1.5 cells).
const PRESET: Setup = Setup {
    remap: SubcellRemap::Ppm,
    softening: 0.6,
    fine: false,
};

/// `offset`: the planet's start λ0 in cells of Δφ (0: on a cell face).
fn config(body: Body, omega_f: f64, cfl: f64, offset: f64, setup: Setup) -> Config {
    let mut c = Config::from_toml_str(preset_text("circular-planet").unwrap(), "circular-planet")
        .unwrap_or_else(|e| panic!("{e}"));
    if let Body::A = body {
        c.planets[0].mass = 3e-5;
        c.planets[0].a = Some(1.5874116344655045);
    }
    c.numerics.frame_rotation = omega_f;
    c.numerics.cfl = cfl;
    c.numerics.subcell_remap = setup.remap;
    c.planets[0].softening = setup.softening;
    if setup.fine {
        c.grid.nr = 384;
        c.grid.nphi = 640;
    }
    c.planets[0].lambda0 = offset * std::f64::consts::TAU / c.grid.nphi as f64;
    c.validate().unwrap_or_else(|e| panic!("{e}"));
    c
}

/// A run: the planet, the bits of Ω_f, of the CFL number, of the offset and of the
/// softening, the remap and the grid.
type Case = (Body, u64, u64, u64, u64, SubcellRemap, bool);

/// Runs already made by another test of this file (the tests share cases).
static DONE: Mutex<Option<HashMap<Case, f64>>> = Mutex::new(None);

/// Mean torque per unit planet mass over orbits [3, 6] of a 6-orbit run, the planet
/// starting on a cell face.
fn torque(body: Body, omega_f: f64, cfl: f64) -> f64 {
    torque_with(body, omega_f, cfl, 0.0, PRESET)
}

/// The same, the planet starting `offset` cells from a face.
fn torque_at(body: Body, omega_f: f64, cfl: f64, offset: f64) -> f64 {
    torque_with(body, omega_f, cfl, offset, PRESET)
}

/// The same, with other numerics.
fn torque_with(body: Body, omega_f: f64, cfl: f64, offset: f64, setup: Setup) -> f64 {
    let _g = gpu_lock();
    let key = (
        body,
        omega_f.to_bits(),
        cfl.to_bits(),
        offset.to_bits(),
        setup.softening.to_bits(),
        setup.remap,
        setup.fine,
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
    let (orbits, from) = if setup.fine { (3, 1.0) } else { (6, 3.0) };
    let t = mean_torque(&c, orbits, from);
    println!("{body:?} Ω_f = {omega_f} CFL {cfl} offset {offset} {setup:?}: torque {t:.4e}");
    DONE.lock()
        .unwrap()
        .get_or_insert_with(HashMap::new)
        .insert(key, t);
    t
}

/// A run of `c` for `orbits` orbits: the first planet's mean torque per unit mass
/// over [from, orbits].
fn mean_torque(c: &Config, orbits: u64, from: f64) -> f64 {
    let gpu = Gpu::shared().unwrap_or_else(|e| panic!("GPU tests need an adapter: {e}"));
    let mut e = Ensemble::new(gpu, vec![c.clone()]).unwrap_or_else(|err| panic!("{err}"));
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

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// FARGO3D at CFL 0.44 with the planet corotating with its grid (the reference file):
/// A −8.053e-7, P −2.555e-7. Tolerance 5%: the codes differ in their sub-cell remap's
/// variables, f32/f64 arithmetic and details of the boundary rows; measured 1.0% and
/// 0.3%.
#[test]
fn corotating_torques_match_fargo3d() {
    let a = torque(Body::A, 0.5, 0.44);
    let p = torque(Body::P, 1.0, 0.44);
    println!(
        "corotating: A {:.2}% and P {:.2}% from FARGO3D",
        100.0 * rel(a, -8.053e-7),
        100.0 * rel(p, -2.555e-7)
    );
    assert!(rel(a, -8.053e-7) < 0.05, "A corotating: {a:.4e}");
    assert!(rel(p, -2.555e-7) < 0.05, "P corotating: {p:.4e}");
}

/// The same planet in two frames at CFL 0.44, and against FARGO3D in the drifting
/// frame (−7.486e-7 for A at Ω_f = 1, −2.178e-7 for P at Ω_f = 0). The two frames'
/// torques differ through the sub-cell part of the orbital advection only (a structure
/// H = 2.5 cells wide carried a fraction of a cell per step); FARGO3D's differ by 7%
/// (A) and 15% (P). Tolerance: 15% between frames (measured 2.9% and 12.6%); against
/// FARGO3D in the drifting frame, where FARGO3D carries its own frame error, 10%
/// (measured 5.6% and 2.2%).
#[test]
fn torque_is_the_same_in_two_frames() {
    let (a1, a05) = (torque(Body::A, 1.0, 0.44), torque(Body::A, 0.5, 0.44));
    let (p0, p1) = (torque(Body::P, 0.0, 0.44), torque(Body::P, 1.0, 0.44));
    println!(
        "frames: A {:.1}% apart, P {:.1}% apart; drifting vs FARGO3D: A {:.1}%, P {:.1}%",
        100.0 * rel(a1, a05),
        100.0 * rel(p0, p1),
        100.0 * rel(a1, -7.486e-7),
        100.0 * rel(p0, -2.178e-7)
    );
    assert!(
        rel(a1, a05) < 0.15,
        "A: Ω_f = 1 {a1:.4e}, Ω_f = 0.5 {a05:.4e}"
    );
    assert!(rel(p0, p1) < 0.15, "P: Ω_f = 0 {p0:.4e}, Ω_f = 1 {p1:.4e}");
    assert!(rel(a1, -7.486e-7) < 0.10, "A drifting: {a1:.4e}");
    assert!(rel(p0, -2.178e-7) < 0.10, "P drifting: {p0:.4e}");
}

/// CFL 0.44 against 0.11. Corotating, nothing in the step depends on the frame:
/// within 3% (measured 0.05%). Drifting, the sub-cell remap's error accumulates with
/// the number of steps: P forwards within 8% (measured 5.9%), A backwards at Ω_f = 1
/// within 14% (measured 11.1%; FARGO3D's own torque moves 13% between these CFL
/// numbers). Those two bounds guard the level, they are not the goal (3%).
#[test]
fn torque_converges_with_the_timestep() {
    let a05 = (torque(Body::A, 0.5, 0.44), torque(Body::A, 0.5, 0.11));
    let p0 = (torque(Body::P, 0.0, 0.44), torque(Body::P, 0.0, 0.11));
    let a1 = (torque(Body::A, 1.0, 0.44), torque(Body::A, 1.0, 0.11));
    println!(
        "CFL 0.44 vs 0.11: A corotating {:.1}%, P drifting {:.1}%, A drifting {:.1}%",
        100.0 * rel(a05.0, a05.1),
        100.0 * rel(p0.0, p0.1),
        100.0 * rel(a1.0, a1.1)
    );
    assert!(rel(a05.0, a05.1) < 0.03, "A corotating: {a05:?}");
    assert!(rel(p0.0, p0.1) < 0.08, "P drifting: {p0:?}");
    assert!(rel(a1.0, a1.1) < 0.14, "A drifting: {a1:?}");
}

/// A corotating planet sits at one place within its cell for the whole run, and at
/// H = 2.5 cells (softening 1.5 cells) where it sits moves its torque: A's, started
/// at 0, ¼, ½ and ¾ of a cell from a face, measured −8.14, −7.79, −8.35, −8.58 (×1e-7),
/// ±5% about the mean. A planet drifting over the grid takes every place in turn, so
/// its torque is to be compared with that mean, not with one placement: within 5%
/// at CFL 0.44 (measured 3.8%; what is left is the sub-cell remap's damping of the wake
/// within H of the planet, carried over the grid at 25 cells per unit time). And the
/// placements themselves stay within ±8% of their mean, the spread a finer grid
/// narrows.
#[test]
fn drifting_planet_sees_the_mean_over_placements() {
    let placed: Vec<f64> = [0.0, 0.25, 0.5, 0.75]
        .iter()
        .map(|&o| torque_at(Body::A, 0.5, 0.44, o))
        .collect();
    let mean = placed.iter().sum::<f64>() / placed.len() as f64;
    let drifting = torque(Body::A, 1.0, 0.44);
    let spread = placed.iter().map(|t| rel(*t, mean)).fold(0.0, f64::max);
    println!(
        "A corotating by placement {placed:?}: mean {mean:.4e}, spread ±{:.1}%; \
         drifting {drifting:.4e}, {:.1}% from the mean",
        100.0 * spread,
        100.0 * rel(drifting, mean)
    );
    assert!(spread < 0.08, "placements {placed:?}");
    assert!(
        rel(drifting, mean) < 0.05,
        "drifting {drifting:.4e} vs mean {mean:.4e}"
    );
}

/// Where the planet's potential spans a few cells, the WENO remap of the sub-cell
/// fraction takes the timestep out of the torque on a planet drifting over the grid:
/// A with softening 1.2 (3 cells at 192×320) at Ω_f = 1, CFL 0.44 against 0.11 within
/// 3% (measured 1.9%; PPM on the same runs: 7.3%), and within 10% of the same planet
/// corotating (measured 6.6% and 8.3%; PPM 9.6% and 18%). At the preset's 1.5 cells
/// neither remap gets there (docs/validation.md): the remaining error is that of the
/// under-resolved flow within a cell or two of the planet.
#[test]
fn weno_takes_the_timestep_out_of_a_resolved_planet() {
    let weno = Setup {
        remap: SubcellRemap::Weno,
        softening: 1.2,
        fine: false,
    };
    let fast = torque_with(Body::A, 1.0, 0.44, 0.0, weno);
    let small = torque_with(Body::A, 1.0, 0.11, 0.0, weno);
    let corotating = torque_with(Body::A, 0.5, 0.44, 0.0, weno);
    println!(
        "WENO, softening 1.2: A drifting CFL 0.44 {fast:.4e}, 0.11 {small:.4e} ({:.1}%), \
         corotating {corotating:.4e}",
        100.0 * rel(fast, small)
    );
    assert!(
        rel(fast, small) < 0.03,
        "CFL 0.44 {fast:.4e}, 0.11 {small:.4e}"
    );
    assert!(
        rel(fast, corotating) < 0.10,
        "drifting {fast:.4e}, corotating {corotating:.4e}"
    );
    assert!(
        rel(small, corotating) < 0.10,
        "drifting {small:.4e}, corotating {corotating:.4e}"
    );
}

/// At 384×640 (H = 5 cells, the preset's softening 3 cells) with the WENO remap, A's
/// torque is the same in both frames and at both CFL numbers, within 3% (measured:
/// drifting −9.181e-7 at CFL 0.44 and −9.025e-7 at 0.11, 1.7% apart; corotating
/// −9.367e-7, 2.0% and 3.7% from them: the frames at CFL 0.11 are held to 5%),
/// and each within 3% of FARGO3D's (−9.142e-7 drifting, −9.350e-7 corotating, CFL 0.44;
/// measured 0.4% and 0.2%). PPM on the same grid moves by 15% between the CFL numbers.
#[test]
fn weno_at_384x640_matches_in_frames_timesteps_and_fargo3d() {
    let weno = Setup {
        remap: SubcellRemap::Weno,
        softening: 0.6,
        fine: true,
    };
    let drift = torque_with(Body::A, 1.0, 0.44, 0.0, weno);
    let drift_small = torque_with(Body::A, 1.0, 0.11, 0.0, weno);
    let corot = torque_with(Body::A, 0.5, 0.44, 0.0, weno);
    println!(
        "WENO 384×640: A drifting {drift:.4e} (CFL 0.11 {drift_small:.4e}), corotating {corot:.4e}: \
         CFL {:.1}%, frames {:.1}%",
        100.0 * rel(drift, drift_small),
        100.0 * rel(drift, corot)
    );
    assert!(
        rel(drift, drift_small) < 0.03,
        "CFL: {drift:.4e} vs {drift_small:.4e}"
    );
    assert!(
        rel(drift, corot) < 0.03,
        "frames: {drift:.4e} vs {corot:.4e}"
    );
    assert!(
        rel(drift_small, corot) < 0.05,
        "frames at CFL 0.11: {drift_small:.4e} vs {corot:.4e}"
    );
    assert!(
        rel(drift, -9.142e-7) < 0.03,
        "drifting vs FARGO3D: {drift:.4e}"
    );
    assert!(
        rel(corot, -9.350e-7) < 0.03,
        "corotating vs FARGO3D: {corot:.4e}"
    );
}

/// The spectral shift (`subcell_remap = "spectral"`) at the preset's 192×320 and
/// softening (1.5 cells): A's torque is the same in both frames and at both CFL
/// numbers, and P's in both frames. Measured: A drifting at Ω_f = 1 −8.035e-7 at CFL
/// 0.44 and −8.038e-7 at 0.11 (0.04% apart; PPM 11%, FARGO3D 13%), corotating
/// −8.040e-7 (0.07%; PPM 2.9%); P drifting at Ω_f = 0 −2.645e-7, corotating
/// −2.636e-7 (0.35%; PPM 12.6%, FARGO3D 15%). Shifts of a trigonometric interpolant compose exactly, so the steps a planet
/// takes over the grid leave no trace; what is left is the rest of the step, whose
/// corotating torque moves by 0.05% with the CFL number. Tolerances: 1% between CFL
/// numbers and between frames (twenty times what is measured, a tenth of PPM's), and
/// 5% from FARGO3D's corotating torques (A −8.053e-7, measured 0.2%; P −2.555e-7,
/// measured 3.1%), as `corotating_torques_match_fargo3d`.
#[test]
fn spectral_shift_takes_out_frame_and_timestep() {
    let spectral = Setup {
        remap: SubcellRemap::Spectral,
        softening: 0.6,
        fine: false,
    };
    let a1 = torque_with(Body::A, 1.0, 0.44, 0.0, spectral);
    let a1_small = torque_with(Body::A, 1.0, 0.11, 0.0, spectral);
    let a05 = torque_with(Body::A, 0.5, 0.44, 0.0, spectral);
    let p0 = torque_with(Body::P, 0.0, 0.44, 0.0, spectral);
    let p1 = torque_with(Body::P, 1.0, 0.44, 0.0, spectral);
    println!(
        "spectral: A drifting {a1:.4e} (CFL 0.11 {a1_small:.4e}, {:.2}%), corotating {a05:.4e} \
         ({:.2}%); P drifting {p0:.4e}, corotating {p1:.4e} ({:.2}%)",
        100.0 * rel(a1, a1_small),
        100.0 * rel(a1, a05),
        100.0 * rel(p0, p1)
    );
    assert!(
        rel(a1, a1_small) < 0.01,
        "A CFL: {a1:.4e} vs {a1_small:.4e}"
    );
    assert!(rel(a1, a05) < 0.01, "A frames: {a1:.4e} vs {a05:.4e}");
    assert!(
        rel(a1_small, a05) < 0.01,
        "A frames at CFL 0.11: {a1_small:.4e} vs {a05:.4e}"
    );
    assert!(rel(p0, p1) < 0.01, "P frames: {p0:.4e} vs {p1:.4e}");
    assert!(
        rel(a05, -8.053e-7) < 0.05,
        "A corotating vs FARGO3D: {a05:.4e}"
    );
    assert!(
        rel(p1, -2.555e-7) < 0.05,
        "P corotating vs FARGO3D: {p1:.4e}"
    );
}

/// An eccentric planet is at rest in no frame: B alone (`paper-single-inner`, e = 0.1,
/// 192×320, CFL 0.44) in the grid that turns with its mean motion (Ω_f = 1) and in the
/// inertial grid (Ω_f = 0), mean torque over orbits [3, 6]. Its epicycle carries it
/// ±10 cells over the grid each orbit; PPM's torque over [5, 10] of 10 orbits moves by
/// 29% between these frames (2.204e-7 and 1.561e-7), the spectral shift's by 0.06%
/// (2.421e-7 and 2.419e-7); here, over [3, 6], measured 2.4758e-7 and 2.4755e-7
/// (0.01%). Tolerance 1%, as for the circular planets.
#[test]
fn spectral_shift_keeps_an_eccentric_planet_in_any_frame() {
    let torque_b = |omega_f: f64| {
        let _g = gpu_lock();
        let mut c = Config::from_toml_str(
            preset_text("paper-single-inner").unwrap(),
            "paper-single-inner",
        )
        .unwrap_or_else(|e| panic!("{e}"));
        c.grid.nr = 192;
        c.grid.nphi = 320;
        c.numerics.frame_rotation = omega_f;
        c.numerics.subcell_remap = SubcellRemap::Spectral;
        c.run.torque_samples_per_orbit = 20;
        c.validate().unwrap_or_else(|e| panic!("{e}"));
        mean_torque(&c, 6, 3.0)
    };
    let (turning, inertial) = (torque_b(1.0), torque_b(0.0));
    println!(
        "spectral, B (e = 0.1): Ω_f = 1 {turning:.4e}, Ω_f = 0 {inertial:.4e} ({:.2}%)",
        100.0 * rel(turning, inertial)
    );
    assert!(
        rel(turning, inertial) < 0.01,
        "B: Ω_f = 1 {turning:.4e}, Ω_f = 0 {inertial:.4e}"
    );
}
