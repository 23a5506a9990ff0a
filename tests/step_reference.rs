//! One GPU step against `hydro::reference::step`, the plain per-cell loops in f64 that
//! specify the kernels, from a random perturbed state with two eccentric planets, in
//! a grid turned away from the inertial frame. Every field of the conservative state
//! is compared, for each term alone (so a failure names the term) and for all terms
//! together, with the rows stored in φ order and run-interleaved
//! (`hydro::layout`). `cargo test --release --test step_reference -- --nocapture` prints the
//! measured differences.
//!
//! Tolerances, as max |GPU − CPU| over max |field| per plane:
//! - f64: 1e-12. Both evaluate the same formulas in f64; they differ by the order of
//!   operations (the kernels multiply by reciprocals, take profiles from tables and
//!   dt as an f32 pair good to 4e-15): a few ulps of the largest terms of a step.
//! - f32: 2e-6. Each stored value is the sum of at most about ten terms, none larger
//!   than the plane's maximum, each rounded to f32 (half an ulp, 6e-8), on inputs
//!   that are themselves f32: at most ~10 × 6e-8 = 6e-7; 2e-6 leaves a factor 3.
//!   The cancellations inside a term (curvature against the star's pull) act on the
//!   change a step makes, dt·a, which is ~1e-3 of the stored momenta, so they stay
//!   below that.
//!
//! A term is compared only if it changed the state by more than 20 tolerances.

mod common;

use common::{gpu, gpu_lock};
use lindblad::config::{Config, Planet, Precision, SubcellRemap, ORBIT};
use lindblad::hydro::layout::Layout;
use lindblad::hydro::reference;
use lindblad::hydro::spectral_rows;
use lindblad::hydro::terms::Terms;
use lindblad::hydro::{body_at, Ensemble};

/// A small grid of the paper's disc with two eccentric planets, a fixed step, one
/// step per sample interval.
fn config(precision: Precision) -> Config {
    let mut c = Config::default();
    c.grid.nr = 24;
    c.grid.nphi = 48;
    c.grid.r_min = 0.4;
    c.grid.r_max = 2.2;
    c.numerics.precision = precision;
    c.numerics.frame_rotation = 0.7;
    c.run.torque_samples_per_orbit = 1000;
    c.numerics.fixed_dt = Some(ORBIT / 1000.0);
    c.planets = vec![
        Planet {
            name: "B".into(),
            mass: 1e-4,
            a: Some(1.0),
            e: 0.1,
            varpi: 0.4,
            lambda0: 1.0,
            ..Default::default()
        },
        Planet {
            name: "A".into(),
            mass: 3e-5,
            a: Some(1.6),
            e: 0.05,
            varpi: -1.0,
            lambda0: 3.0,
            ..Default::default()
        },
    ];
    c.validate().unwrap_or_else(|e| panic!("{e}"));
    c
}

/// A deterministic pseudo-random number in [−1, 1) (xorshift).
struct Noise(u64);

impl Noise {
    fn next(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    }
}

/// The initial disc with Σ perturbed by ±20 %, v_r and δv by ±2 % of v_K per face;
/// with `notches`, one cell in eight (at random) a thousand times emptier, so that the
/// spectral shift falls back to PPM in some rows.
fn perturbed_state(e: &Ensemble, notches: bool) -> Vec<f64> {
    let g = &e.radii;
    let disc = &e.members[0].disc;
    let n = g.nr * g.nphi;
    let mut rng = Noise(0x2545_f491_4f6c_dd1d);
    let mut cons = vec![0.0; 5 * n];
    for j in 0..g.nr {
        let r = g.centre(j as i64);
        let vk = r.powf(-0.5);
        for i in 0..g.nphi {
            let c = j * g.nphi + i;
            let mut s = disc.sigma(r) * (1.0 + 0.2 * rng.next());
            if notches && rng.next() > 0.75 {
                s *= 1e-3;
            }
            cons[c] = s;
            for plane in 1..5 {
                // v_r on the cell's two faces, then r δv on them
                let scale = if plane < 3 { vk } else { r * vk };
                cons[c + plane * n] = s * 0.02 * scale * rng.next();
            }
        }
    }
    cons
}

/// max |a − b| / max |b| over each of the five planes.
fn plane_errors(gpu: &[f64], cpu: &[f64]) -> [f64; 5] {
    let n = cpu.len() / 5;
    let mut out = [0.0; 5];
    for (p, o) in out.iter_mut().enumerate() {
        let (a, b) = (&gpu[p * n..(p + 1) * n], &cpu[p * n..(p + 1) * n]);
        let scale = b.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        let d = a
            .iter()
            .zip(b)
            .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
        *o = d / scale;
    }
    out
}

const PLANES: [&str; 5] = ["Σ", "Σv_r⁻", "Σv_r⁺", "Σδℓ⁻", "Σδℓ⁺"];

fn compare(precision: Precision, layout: Layout, remap: SubcellRemap, tol: f64) {
    compare_at(48, precision, layout, remap, tol, false);
}

/// `compare` on a grid of `nphi` columns, from the notched state if `notches`.
/// Returns the faces the spectral shift moved with its PPM fallback in the all-terms
/// step.
fn compare_at(
    nphi: u32,
    precision: Precision,
    layout: Layout,
    remap: SubcellRemap,
    tol: f64,
    notches: bool,
) -> u32 {
    let _g = gpu_lock();
    let (mut e, cfg, start) = ensemble_at_start(nphi, precision, layout, remap, notches);
    let label = format!("{precision:?} {layout:?} {remap:?}");
    let mut fallback = 0;
    every_term(&label, "step", tol, |terms, name| {
        let (worst, moved) = step_error(&mut e, &cfg, &start, terms, name, tol, &label);
        fallback = moved;
        worst
    });
    fallback
}

/// `error(terms, name)` for each term alone and for all terms together, then a
/// failure naming every case whose error is not below `tol`.
fn every_term(label: &str, what: &str, tol: f64, mut error: impl FnMut(Terms, &str) -> f64) {
    let mut cases: Vec<(Terms, &str)> = Terms::EACH.iter().map(|&(t, n, _)| (t, n)).collect();
    cases.push((Terms::ALL, "all terms"));
    let mut failures = Vec::new();
    for (terms, name) in cases {
        let worst = error(terms, name);
        if worst.is_nan() || worst >= tol {
            failures.push(format!("{name} ({worst:.2e})"));
        }
    }
    assert!(
        failures.is_empty(),
        "{label}: GPU {what} differs from the reference beyond {tol:.0e} in: {}",
        failures.join(", ")
    );
}

/// `config(precision)` on `nphi` columns as an ensemble in `layout` with `remap`,
/// advanced away from t = 0, holding the perturbed (notched if `notches`) state;
/// returns it, its configuration and that state as the kernels hold it.
fn ensemble_at_start(
    nphi: u32,
    precision: Precision,
    layout: Layout,
    remap: SubcellRemap,
    notches: bool,
) -> (Ensemble, Config, Vec<f64>) {
    let gpu = gpu();
    if precision == Precision::F64 {
        assert!(gpu.has_f64(), "adapter has no SHADER_F64");
    }
    let mut cfg = config(precision);
    cfg.grid.nphi = nphi;
    cfg.numerics.subcell_remap = remap;
    let mut e = Ensemble::new(gpu, vec![cfg.clone()]).unwrap_or_else(|err| panic!("{err}"));
    // Runs of 16 cells, three per row: the run boundaries and the wrap in φ fall
    // inside the grid in both layouts.
    e.set_runs(16, layout).unwrap();
    // Away from t = 0: the grid has turned by Ω_f t and the planets have moved.
    e.advance(37, &mut |_| Ok(())).unwrap();
    let state = perturbed_state(&e, notches);
    // The state as the kernels hold it (rounded to f32 in an f32 build).
    e.upload_cons(&state);
    let start = e.download_cons();
    (e, cfg, start)
}

/// One GPU step with `terms` from `start` against the reference's, printed per plane
/// after `label`: the worst plane's error, and the faces the spectral shift's PPM
/// fallback moved. Panics if the terms changed the state too little for the
/// comparison at `tol` to mean anything.
fn step_error(
    e: &mut Ensemble,
    cfg: &Config,
    start: &[f64],
    terms: Terms,
    name: &str,
    tol: f64,
    label: &str,
) -> (f64, u32) {
    e.set_terms(terms);
    e.upload_cons(start);
    let mut step = None;
    let mut fallback = 0;
    e.advance(1, &mut |r| {
        step = Some((r.t_start, r.dt, r.steps));
        fallback = r.fallback[0];
        Ok(())
    })
    .unwrap();
    let (t, dt, steps) = step.unwrap();
    assert_eq!(steps, 1, "one step per interval");
    let m = &e.members[0];
    let bodies: Vec<_> = m
        .orbits
        .iter()
        .map(|o| body_at(o, &m.disc, cfg.numerics.frame_rotation, t))
        .collect();
    let want = reference::step(cfg, start, &bodies, dt, terms);
    let none = reference::step(cfg, start, &bodies, dt, Terms(0));
    let worst = judge(&e.download_cons(), &want, &none, tol, label, name);
    (worst, fallback)
}

/// The GPU's state `got` against the reference's `want`, printed per plane after
/// `label` and `name`: the worst plane's error. Panics if the terms changed the state
/// too little for the comparison at `tol` to mean anything.
fn judge(got: &[f64], want: &[f64], none: &[f64], tol: f64, label: &str, name: &str) -> f64 {
    let err = plane_errors(got, want);
    let worst = err.iter().fold(0.0f64, |a, &b| a.max(b));
    // What the terms did in this step (against a step with none, which only
    // re-forms each face's momenta from the two cells sharing it), on the same
    // scale: agreement below the tolerance means something only if the terms
    // changed the state well above it.
    let change = plane_errors(none, want)
        .iter()
        .fold(0.0f64, |a, &b| a.max(b));
    assert!(
        change > 20.0 * tol,
        "{name}: the step changed the state by only {change:.1e} (tolerance {tol:.0e})"
    );
    println!(
        "{label} {name:>22} (changed {change:.1e}): {}",
        PLANES
            .iter()
            .zip(err)
            .map(|(p, x)| format!("{p} {x:.1e}"))
            .collect::<Vec<_>>()
            .join(", ")
    );
    worst
}

/// One remap in every precision and layout: f64 and f32, rows in φ order and
/// run-interleaved.
fn compare_every_variant(remap: SubcellRemap) {
    for layout in [Layout::Natural, Layout::Interleaved] {
        compare(Precision::F64, layout, remap, 1e-12);
        compare(Precision::F32, layout, remap, 2e-6);
    }
}

/// The presets' PPM remap of the sub-cell fraction.
#[test]
fn gpu_step_matches_the_reference_ppm() {
    compare_every_variant(SubcellRemap::Ppm);
}

/// The WENO remap of the sub-cell fraction.
#[test]
fn gpu_step_matches_the_reference_weno() {
    compare_every_variant(SubcellRemap::Weno);
}

/// The spectral shift of each row's uniform fraction (a four-step FFT on the GPU, the
/// textbook DFT here), on rows of 48 = 6·8 cells in every precision and layout, and of
/// 64 = 8·8, 80 = 8·10, 96 = 8·12, 112 = 8·14 and 176 = 11·16 in f64: column and row
/// DFTs with factors 2, 3, 4, 5, 7 and 11 (odd primes from their symmetric pairs). And
/// from a state with one cell in eight a thousand times emptier than its neighbours,
/// where some rows fall back to PPM (the count is the kernel's) and the GPU still
/// follows the reference cell by cell.
/// f32: the FFT's round-off, per stored value about ε·log₂N·|row| for the forward and
/// inverse transforms together (Higham 2002, §24.1): with N = 48 and ε = 6e-8, about
/// 2 × 6 × 6e-8 = 7e-7 on top of the other terms' 6e-7, within 2e-6.
#[test]
fn gpu_step_matches_the_reference_spectral() {
    // The grid holds rows of both kinds: the spectral shift's near the planets, PPM's
    // beyond `numerics.spectral_reach` (below r = 0.6 and above r = 2.16).
    let rows = spectral_rows(&config(Precision::F64));
    assert!(
        rows.contains(&true) && rows.contains(&false),
        "every row of one kind: {rows:?}"
    );
    for nphi in [64, 80, 96, 112, 176] {
        compare_at(
            nphi,
            Precision::F64,
            Layout::Natural,
            SubcellRemap::Spectral,
            1e-12,
            false,
        );
    }
    compare_every_variant(SubcellRemap::Spectral);
    // The notched state in f64 only: whether a row falls back is a comparison with
    // its floor, and f32's rounding may take a row within a few ulps of the floor to
    // the other side of it (measured: 2.4e-5 apart in f32); f64 decides every row as
    // the reference does.
    let fallback = compare_at(
        48,
        Precision::F64,
        Layout::Natural,
        SubcellRemap::Spectral,
        1e-12,
        true,
    );
    println!("notched: the fallback moved {fallback} faces");
    assert!(
        fallback > 0,
        "the fallback never acted on the notched state"
    );
}

/// The layout moves cells in memory, not the arithmetic: a run of many steps (the
/// paper's pair on a 48×96 grid, an eighth of an orbit) gives the same bits in
/// either layout, fields and torques alike.
#[test]
fn both_layouts_give_the_same_bits_over_many_steps() {
    let _g = gpu_lock();
    let mut cfg = lindblad::config::ConfigArgs {
        preset: Some("paper-2to1".into()),
        grid: Some("48x96".into()),
        ..Default::default()
    }
    .resolve()
    .unwrap_or_else(|e| panic!("{e}"));
    cfg.run.torque_samples_per_orbit = 80;
    let run = |layout: Layout| {
        let mut e = Ensemble::new(gpu(), vec![cfg.clone()]).unwrap_or_else(|err| panic!("{err}"));
        e.set_runs(16, layout).unwrap();
        let mut torques = Vec::new();
        e.advance(10, &mut |r| {
            torques.extend(r.bodies[0].iter().map(|b| b.torque_dt));
            Ok(())
        })
        .unwrap();
        assert!(e.steps > 50, "{} steps", e.steps);
        (e.download_cons(), torques)
    };
    let (a, ta) = run(Layout::Natural);
    let (b, tb) = run(Layout::Interleaved);
    assert!(ta.iter().all(|t| *t != 0.0));
    assert_eq!(ta, tb, "torques differ between layouts");
    assert!(a == b, "fields differ between layouts");
}

/// Levels for the 24 rows of `config`: three bands of each level 0, 1, 2 with four
/// band faces, one of them between the planets (B at r = 1 is in row 8, A at 1.6 in
/// row 16), one coarse row between two finer ones (row 21), at least `GHOST_ROWS`
/// apart nowhere, so that ghost rows of two levels overlap.
const LEVELS: [u32; 24] = [
    0, 0, 0, 0, 1, 1, 1, 1, 2, 2, 2, 2, 2, 2, 1, 1, 1, 0, 0, 0, 1, 0, 0, 0,
];

/// Levels whose level-1 rows lie at both ends, 16 rows apart: two parts of one level
/// (`Bands::parts`), each its own dispatch, within one step of the level.
const PARTS: [u32; 24] = [
    1, 1, 1, 1, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 1, 1, 1, 1,
];

/// One multirate step on the GPU (levels `LEVELS`, rows stepping 1, 2 and 4 times)
/// against `reference::multirate_step`, the same recursion as plain loops: ghost rows
/// blended along their motion, band faces refluxed. Every field, for each term alone
/// and all together, in f64 and f32 and both layouts, PPM and the spectral shift;
/// tolerances as the single step's (the multirate step is the same arithmetic row by
/// row, plus a blend and a refluxing of a few terms each).
#[test]
fn gpu_multirate_step_matches_the_reference() {
    for remap in [SubcellRemap::Ppm, SubcellRemap::Spectral] {
        for layout in [Layout::Natural, Layout::Interleaved] {
            compare_multirate(&LEVELS, Precision::F64, layout, remap, 1e-12);
            compare_multirate(&LEVELS, Precision::F32, layout, remap, 2e-6);
        }
    }
    compare_multirate(
        &PARTS,
        Precision::F64,
        Layout::Natural,
        SubcellRemap::Spectral,
        1e-12,
    );
}

fn compare_multirate(
    levels: &[u32],
    precision: Precision,
    layout: Layout,
    remap: SubcellRemap,
    tol: f64,
) {
    let _g = gpu_lock();
    let gpu = gpu();
    let mut cfg = config(precision);
    cfg.numerics.subcell_remap = remap;
    let top = levels.iter().copied().max().unwrap();
    cfg.numerics.multirate = top;
    // one multirate step of 2^top dt0 per interval
    let long = (1u32 << top) as f64;
    cfg.numerics.fixed_dt = Some(long * ORBIT / 1000.0);
    cfg.run.torque_samples_per_orbit = 1000 >> top;
    let mut e = Ensemble::new(gpu, vec![cfg.clone()]).unwrap_or_else(|err| panic!("{err}"));
    e.set_runs(16, layout).unwrap();
    e.set_levels(levels.to_vec()).unwrap();
    e.advance(9, &mut |_| Ok(())).unwrap();
    let state = perturbed_state(&e, false);
    e.upload_cons(&state);
    let start = e.download_cons();
    let label = format!("multirate {levels:?} {precision:?} {layout:?} {remap:?}");
    every_term(&label, "multirate step", tol, |terms, name| {
        e.set_terms(terms);
        e.upload_cons(&start);
        let mut step = None;
        e.advance(1, &mut |r| {
            step = Some((r.t_start, r.dt, r.steps));
            Ok(())
        })
        .unwrap();
        let (t, dt, steps) = step.unwrap();
        assert_eq!(steps, 1, "one multirate step per interval");
        let m = &e.members[0];
        let bodies = |t: f64| -> Vec<_> {
            m.orbits
                .iter()
                .map(|o| body_at(o, &m.disc, cfg.numerics.frame_rotation, t))
                .collect()
        };
        let dt0 = dt / long;
        let want = reference::multirate_step(&cfg, &start, &bodies, t, dt0, levels, terms);
        let none = reference::multirate_step(&cfg, &start, &bodies, t, dt0, levels, Terms(0));
        judge(&e.download_cons(), &want, &none, tol, &label, name)
    });
}
