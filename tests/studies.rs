//! The studies: the torque claims at CFL 0.11 on the reference file's grid, 192×320
//! (the spectral shift's freedom from the timestep, PPM's corotating and drifting
//! torques), the same claims on its finer grid, 384×640 for 3 orbits (mean over
//! [1, 3]), and the WENO remap, for the planets A and P of `common::torques`.
//! Each run is held to its record like the other tiers'.
//!
//! Not run by `cargo test`: this target has `test = false` in Cargo.toml, and runs by
//! name, `cargo test --release --test studies -- --nocapture`. On lavapipe with two
//! cores a 384×640 run takes 2 to 8 minutes at CFL 0.44 on a quiet machine and four
//! times that at CFL 0.11, about an hour in all, four times as long on a slow day: too
//! long for CI's 90 minutes with the other tiers. On a GPU they take minutes. The
//! validation tier (`tests/torque_frames.rs`) holds the default's claims at 192×320;
//! the fast tier checks the WENO kernel against its reference (`tests/step_reference.rs`).

mod common;

use common::measured::FARGO3D;
use common::rel;
use common::torques::{torque, torque_with, Body, Grid, Setup, DEFAULT_REACH, EVERY_ROW, PRESET};
use lindblad::config::SubcellRemap;

/// The spectral shift at 192×320 and CFL 0.44 against 0.11: A drifting at Ω_f = 1
/// moves by 0.02% (PPM 11%, FARGO3D 13%), and stays 0.02% from A corotating at CFL
/// 0.11 too. What is left is the rest of the step, whose corotating torque moves by
/// 0.05% with the CFL number. Tolerance 1%, as between frames
/// (`tests/torque_frames.rs`).
/// Grid and length: the FARGO3D runs' (192×320, [3, 6]); the fast tier holds the claim
/// at 96×160.
/// Measured with the shift on every row (`EVERY_ROW`); the default's rows within 6 H
/// of A give A's torque within 0.006% of that (`rows_near_the_planet_keep_the_spectral_torque`
/// in `tests/torque_frames.rs`, docs/validation.md).
#[test]
fn spectral_shift_takes_out_the_timestep() {
    let spectral = PRESET.with(SubcellRemap::Spectral).reach(EVERY_ROW);
    let a1 = torque_with(Body::A, 1.0, 0.44, 0.0, spectral);
    let a1_small = torque_with(Body::A, 1.0, 0.11, 0.0, spectral);
    let a05 = torque_with(Body::A, 0.5, 0.44, 0.0, spectral);
    println!(
        "spectral: A drifting CFL 0.44 {a1:.4e}, 0.11 {a1_small:.4e} ({:.2}%); corotating \
         {a05:.4e} ({:.2}%)",
        100.0 * rel(a1, a1_small),
        100.0 * rel(a1_small, a05)
    );
    assert!(
        rel(a1, a1_small) < 0.01,
        "A CFL: {a1:.4e} vs {a1_small:.4e}"
    );
    assert!(
        rel(a1_small, a05) < 0.01,
        "A frames at CFL 0.11: {a1_small:.4e} vs {a05:.4e}"
    );
}

/// CFL 0.44 against 0.11 with the planet corotating: nothing in the step depends on
/// the frame there, and the torque on A moves by 0.05% (tolerance 3%). Drifting, PPM's
/// error grows with the number of steps (`tests/studies.rs`).
/// Grid and length: those of the CFL 0.44 run it compares with, which FARGO3D's set
/// (192×320, [3, 6]).
#[test]
fn corotating_torque_is_free_of_the_timestep() {
    let (fast, small) = (torque(Body::A, 0.5, 0.44), torque(Body::A, 0.5, 0.11));
    println!(
        "PPM, A corotating: CFL 0.44 {fast:.4e}, 0.11 {small:.4e} ({:.2}%)",
        100.0 * rel(fast, small)
    );
    assert!(
        rel(fast, small) < 0.03,
        "A corotating: {fast:.4e} vs {small:.4e}"
    );
}

/// Drifting over the grid, PPM's sub-cell remap error accumulates with the number of
/// steps: CFL 0.44 against 0.11 at 192×320, P drifting forwards (Ω_f = 0) within 8%
/// (measured 5.9%), A backwards at Ω_f = 1 within 14% (measured 11.1%; FARGO3D's own
/// torque moves 13% between these CFL numbers). The bounds guard PPM's level, FARGO3D's;
/// the spectral shift's, the default, is 0.02% (`tests/torque_frames.rs`).
/// Grid and length: the reference runs' (192×320, [3, 6]); the drifting gaps grow with
/// time over the first orbits, so a shorter run would measure another gap.
#[test]
fn ppm_drifting_torque_moves_with_the_timestep() {
    let p0 = (torque(Body::P, 0.0, 0.44), torque(Body::P, 0.0, 0.11));
    let a1 = (torque(Body::A, 1.0, 0.44), torque(Body::A, 1.0, 0.11));
    println!(
        "PPM, CFL 0.44 vs 0.11: P drifting {:.1}%, A drifting {:.1}%",
        100.0 * rel(p0.0, p0.1),
        100.0 * rel(a1.0, a1.1)
    );
    assert!(rel(p0.0, p0.1) < 0.08, "P drifting: {p0:?}");
    assert!(rel(a1.0, a1.1) < 0.14, "A drifting: {a1:?}");
}

/// Where the planet's potential spans a few cells, the WENO remap of the sub-cell
/// fraction takes the timestep out of the torque on a planet drifting over the grid:
/// A with softening 1.2 (3 cells at 192×320) at Ω_f = 1, CFL 0.44 against 0.11 within
/// 3% (measured 1.9%; PPM on the same runs: 7.3%), and within 10% of the same planet
/// corotating (measured 6.6% and 8.3%; PPM 9.6% and 18%). At the preset's 1.5 cells
/// neither remap gets there (docs/validation.md): the remaining error is that of the
/// under-resolved flow within a cell or two of the planet.
/// Grid and length: 192×320, [3, 6], the softening doubled to resolve the planet's
/// potential on the reference grid; the claim is about that resolution.
#[test]
fn weno_takes_the_timestep_out_of_a_resolved_planet() {
    let weno = Setup {
        remap: SubcellRemap::Weno,
        reach: DEFAULT_REACH,
        softening: 1.2,
        grid: Grid::Reference,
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
/// drifting at CFL 0.44 and 0.11 1.7% apart; corotating 2.0% and 3.7% from them: the
/// frames at CFL 0.11 are held to 5%), and each within 3% of FARGO3D's (drifting and
/// corotating, CFL 0.44; measured 0.4% and 0.2%). PPM on the same grid moves by 15% between the CFL numbers.
/// Grid and length: 384×640 for 3 orbits, [1, 3], FARGO3D's finer runs.
#[test]
fn weno_at_384x640_matches_in_frames_timesteps_and_fargo3d() {
    let weno = PRESET.with(SubcellRemap::Weno).on(Grid::Fine);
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
        rel(drift, FARGO3D.a_drifting_fine) < 0.03,
        "drifting vs FARGO3D: {drift:.4e}"
    );
    assert!(
        rel(corot, FARGO3D.a_corotating_fine) < 0.03,
        "corotating vs FARGO3D: {corot:.4e}"
    );
}

/// The spectral shift (with its PPM fallback) at 384×640 (H = 5 cells, the
/// softening 3): A drifting at Ω_f = 1 at CFL 0.44 and 0.11, against A corotating
/// (Ω_f = 0.5), and A corotating started 0, ¼, ½ and ¾ of a cell from a face, every
/// pair within 1% (PPM on this grid: 18% between the CFL numbers). At 192×320 the
/// placements are printed too, held to ±8% as PPM's: there the planet's potential
/// spans 1.5 cells and where it sits within one moves its torque whatever the remap
/// (docs/validation.md). No row falls back on these planets (μ ≤ 3e-5), so these are
/// the exact shift's torques.
/// Grid and length: 384×640 for 3 orbits, [1, 3], FARGO3D's finer runs; 192×320 for
/// 6, [3, 6], for the placements at the coarser grid. The shift on every row, as
/// `spectral_shift_takes_out_the_timestep`.
#[test]
fn spectral_shift_at_384x640_is_free_of_frame_timestep_and_placement() {
    let every_row = PRESET.with(SubcellRemap::Spectral).reach(EVERY_ROW);
    let fine = every_row.on(Grid::Fine);
    let a1 = torque_with(Body::A, 1.0, 0.44, 0.0, fine);
    let a1_small = torque_with(Body::A, 1.0, 0.11, 0.0, fine);
    let placed: Vec<f64> = [0.0, 0.25, 0.5, 0.75]
        .iter()
        .map(|&o| torque_with(Body::A, 0.5, 0.44, o, fine))
        .collect();
    let coarse: Vec<f64> = [0.0, 0.25, 0.5, 0.75]
        .iter()
        .map(|&o| torque_with(Body::A, 0.5, 0.44, o, every_row))
        .collect();
    let spread = |v: &[f64]| {
        let mean = v.iter().sum::<f64>() / v.len() as f64;
        v.iter().map(|t| rel(*t, mean)).fold(0.0, f64::max)
    };
    println!(
        "spectral 384×640: A drifting {a1:.4e} (CFL 0.11 {a1_small:.4e}, {:.2}%), corotating \
         {:.4e} ({:.2}%); placements {placed:?} ±{:.2}%; at 192×320 {coarse:?} ±{:.2}%",
        100.0 * rel(a1, a1_small),
        placed[0],
        100.0 * rel(a1, placed[0]),
        100.0 * spread(&placed),
        100.0 * spread(&coarse)
    );
    assert!(
        rel(a1, a1_small) < 0.01,
        "A CFL: {a1:.4e} vs {a1_small:.4e}"
    );
    assert!(
        rel(a1, placed[0]) < 0.01,
        "A frames: {a1:.4e} vs {:.4e}",
        placed[0]
    );
    assert!(
        rel(a1_small, placed[0]) < 0.01,
        "A frames at CFL 0.11: {a1_small:.4e}"
    );
    assert!(spread(&placed) < 0.01, "placements at 384×640: {placed:?}");
    assert!(spread(&coarse) < 0.08, "placements at 192×320: {coarse:?}");
}
