//! `lindblad interference` and `lindblad scan`: the paper's Sec. 3 checks at
//! affordable resolution on the software adapter.
//!
//! GPU tests take `common::gpu_lock` (one at a time on the shared adapter) and never
//! skip: without an adapter they fail with its message.
mod common;

use common::{fresh_dir, gpu_lock, lindblad, num, ok, summary};
use lindblad::config::{ConfigArgs, ORBIT};
use lindblad::interference::comparison::{
    interference_members, A_ALONE, B_ALONE, DISC_ALONE, PAIR,
};
use lindblad::interference::{at_q, project_n1, q_points, run_ensemble};
use lindblad::pair::roles;
use serde_json::Value;
use std::path::PathBuf;

/// The 2:1 pair at 96×160 (the `-small` presets' grid) for one orbit, averaged over
/// its second half: the quick case the output and linearity checks share. At 32×64,
/// where the softening is a quarter of a cell, the limiters of the transport make
/// the two wakes' sum depart from superposition by 40% and more.
const QUICK_2TO1: [&str; 10] = [
    "--preset",
    "paper-2to1-small",
    "--grid",
    "96x160",
    "--orbits",
    "1",
    "--window",
    "0.5:1",
    "--set",
    "run.output_every=0.5",
];

fn run_interference(tag: &str, args: &[&str]) -> (PathBuf, Value) {
    let dir = fresh_dir(tag);
    let mut a = vec!["interference"];
    a.extend_from_slice(args);
    a.extend(["--set", "output.frame_size=200", "--quiet", "--out"]);
    a.push(dir.to_str().unwrap());
    ok(&lindblad(&a));
    let s = summary(&dir);
    (dir, s)
}

fn args(preset: &str, grid: &str, orbits: f64, window: &str, every: f64) -> ConfigArgs {
    ConfigArgs {
        preset: Some(preset.into()),
        grid: Some(grid.into()),
        orbits: Some(orbits),
        window: Some(window.into()),
        set: vec![format!("run.output_every={every}")],
        ..Default::default()
    }
}

/// One interference run checked for its summary, its files and the superposition of
/// its members, because each run (four members at 96×160 for an orbit) costs about
/// half a minute on a software adapter.
#[test]
fn interference_writes_its_outputs_and_the_passive_particle_agrees_with_pair_minus_single() {
    let _g = gpu_lock();
    let (dir, s) = run_interference("files", &QUICK_2TO1);
    for k in [
        "torque_B_pair",
        "torque_B_single",
        "interference_B",
        "passive_B",
        "torque_A_pair",
        "torque_A_single",
        "interference_A",
        "power_B_pair",
        "power_B_single",
        "power_interference_B",
        "power_passive_B",
        "power_A_pair",
        "power_A_single",
        "power_interference_A",
        "wall_seconds",
        "resonant_angle_Q",
        "ilr_A_radius",
    ] {
        num(&s, k);
    }
    assert_eq!(s["grid"], serde_json::json!([96, 160]));
    assert_eq!(s["members"].as_array().unwrap().len(), 4);
    // The paper's planets (μ ≤ 3e-5) never need the spectral shift's fallback: every
    // member's every row is the exact shift.
    for m in s["members"].as_array().unwrap() {
        assert_eq!(m["fallback_faces"], 0, "{m}");
        assert_eq!(m["fallback_fraction"], 0.0, "{m}");
    }
    assert_eq!(s["m"], 2);
    assert!(num(&s, "resonant_angle_Q").abs() < 1e-12);
    // Keplerian ILR of A: a_A (1/2)^(2/3) = a_B ((1+μ_A)/(1+μ_B))^(1/3).
    let ilr = num(&s, "ilr_A_radius");
    assert!((ilr - (1.00003f64 / 1.00001).cbrt()).abs() < 1e-12, "{ilr}");
    // τ_int is the difference of the two window means (to round-off: the summary
    // forms it from the window sums).
    let d = num(&s, "torque_B_pair") - num(&s, "torque_B_single");
    assert!(
        (d - num(&s, "interference_B")).abs() <= 1e-12 * d.abs(),
        "{d:e}"
    );
    // Superposition: A's waves on B's orbit (passive in A alone − empty disc) carry
    // τ_int up to the disc's nonlinear response (B: μ/h³ = 0.08) and up to how the
    // transport's limiters treat one wake and two on a coarse grid: measured over
    // [0.5, 1] orbit with the grid corotating with B, +3.1% at 96×160 with the default
    // spectral shift on the rows near a body (−1.4% on every row, −7.7% with PPM;
    // +7.6% at 128×256, +27% at 64×128), so the same sign and within 25%.
    let (ti, tp) = (num(&s, "interference_B"), num(&s, "passive_B"));
    eprintln!(
        "superposition: τ_int {ti:e}, passive {tp:e}: {:+.1}%",
        100.0 * (tp / ti - 1.0)
    );
    assert!(
        ti != 0.0 && (tp / ti - 1.0).abs() < 0.25,
        "τ_int {ti:e}, passive {tp:e}"
    );
    // (Whether the resonant passive torque stands out of its own fluctuations needs
    // a window of many orbits; at half an orbit it is 1.3 standard errors. The null
    // test below checks the other side: off resonance its mean is consistent with 0.)
    let st = &s["passive_B_stats"];
    assert!(num(st, "intervals") >= 10.0, "{st}");
    for f in [
        "config.toml",
        "members/pair.toml",
        "members/B_alone.toml",
        "members/A_alone.toml",
        "members/disc_alone.toml",
        "torques.csv",
        "torque_profile.csv",
        "cumulative_torque.png",
        "passive_torque.png",
        "frames/pair_disc.png",
        "frames/A_alone_disc.png",
        "frames/B_alone_disc.png",
        "frames/pair_minus_singles_disc.png",
        "frames/overview_disc.png",
        "members/pair/torques.csv",
        "members/pair/snapshots/snap_0000.npy",
        "members/disc_alone/snapshots/times.csv",
    ] {
        assert!(dir.join(f).is_file(), "missing {f}");
    }
    // The overview is the four face-on images side by side.
    let one = image::image_dimensions(dir.join("frames/pair_disc.png")).unwrap();
    let all = image::image_dimensions(dir.join("frames/overview_disc.png")).unwrap();
    assert_eq!(all, (4 * one.0, one.1));
    // The profile's cumulative interference column ends at the window mean.
    let prof = std::fs::read_to_string(dir.join("torque_profile.csv")).unwrap();
    let head: Vec<&str> = prof.lines().next().unwrap().split(',').collect();
    let col = head
        .iter()
        .position(|h| *h == "interference_B_tau_cumulative")
        .unwrap();
    let last: f64 = prof
        .lines()
        .last()
        .unwrap()
        .split(',')
        .nth(col)
        .unwrap()
        .parse()
        .unwrap();
    assert!((last / ti - 1.0).abs() < 1e-9, "{last} vs {ti}");
    // One line per sample interval, 20 per orbit: 1 orbit.
    let n = std::fs::read_to_string(dir.join("torques.csv"))
        .unwrap()
        .lines()
        .count();
    assert_eq!(n, 1 + 20);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn off_resonance_the_passive_torque_averages_to_zero_while_its_instantaneous_value_does_not() {
    // paper-nonres (a_A = 1.7): window [0.356, 4] = 2 synodic periods (1.822 orbits).
    let _g = gpu_lock();
    let (dir, s) = run_interference(
        "nonres",
        &[
            "--preset",
            "paper-nonres-small",
            "--grid",
            "48x96",
            "--orbits",
            "4",
            "--window",
            "0.356:4",
            "--set",
            "run.output_every=1",
        ],
    );
    assert_eq!(s["near_resonance"], false);
    let st = &s["passive_B_stats"];
    let (mean, rms, se) = (
        num(st, "mean"),
        num(st, "rms_instantaneous"),
        num(st, "stderr"),
    );
    eprintln!("off resonance: passive mean {mean:e}, rms {rms:e}, stderr {se:e}");
    // Consistent with zero: within 3 standard errors, and small against its own rms.
    assert!(mean.abs() < 3.0 * se, "mean {mean:e} vs stderr {se:e}");
    assert!(mean.abs() < 0.25 * rms, "mean {mean:e} vs rms {rms:e}");
    // The instantaneous torque is not small: well above the mean's uncertainty.
    assert!(rms > 5.0 * se, "rms {rms:e} vs stderr {se:e}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn interference_torque_is_linear_in_the_outer_planets_mass() {
    // scan --vary planet.A.mass=1.5e-5,3e-5: both pairs and both B-alone runs in one
    // ensemble. τ_int ∝ μ_A in linear theory; the corrections are the disc's
    // nonlinear response, of order μ_A/h³ (0.12 and 0.24 thermal masses). Measured
    // (f32): ratio 2.05 at 96×160, 2.03 at 64×128; 10% allowed. At 32×64 it is 1.69:
    // there the limiters, not the disc, decide.
    let _g = gpu_lock();
    let dir = fresh_dir("mass");
    let mut a = vec!["scan"];
    a.extend_from_slice(&QUICK_2TO1);
    a.extend(["--vary", "planet.A.mass=1.5e-5,3e-5", "--quiet", "--out"]);
    a.push(dir.to_str().unwrap());
    ok(&lindblad(&a));
    let s = summary(&dir);
    let p = s["points"].as_array().unwrap();
    assert_eq!(p.len(), 2);
    assert_eq!(s["members"], 4);
    assert_eq!(s["points_per_batch"], 4);
    let t1 = num(&p[0], "interference_B");
    let t2 = num(&p[1], "interference_B");
    // B alone does not know about A: identical in both points, bit for bit.
    assert_eq!(num(&p[0], "torque_B_single"), num(&p[1], "torque_B_single"));
    eprintln!(
        "τ_int(1.5e-5) {t1:e}, τ_int(3e-5) {t2:e}, ratio {}",
        t2 / t1
    );
    assert!((t2 / t1 - 2.0).abs() < 0.2, "ratio {}", t2 / t1);
    assert!(dir.join("scan.csv").is_file() && dir.join("tau_int.png").is_file());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn an_ensemble_gives_the_same_numbers_as_its_members_run_one_by_one() {
    // With numerics.fixed_dt every run sees the same dt sequence; the members of an
    // ensemble are then independent, and the window sums must agree bit for bit.
    let _g = gpu_lock();
    let mut a = args("paper-2to1-small", "24x48", 0.2, "0.1:0.2", 0.1);
    a.set.push("numerics.fixed_dt=0.004".into());
    let cfg = a.resolve().unwrap();
    let (_, members) = interference_members(&cfg).unwrap();
    let gpu = common::gpu();
    let together = run_ensemble(gpu.clone(), members.clone(), &mut |_, _| {}).unwrap();
    for (b, m) in members.iter().enumerate() {
        let alone = run_ensemble(gpu.clone(), vec![m.clone()], &mut |_, _| {}).unwrap();
        assert_eq!(alone.ens.steps, together.ens.steps);
        let (w1, w2) = (&together.windows[b], &alone.windows[0]);
        assert!(w1.duration > 0.0);
        assert_eq!(w1.to_bits().torque_dt, w2.to_bits().torque_dt, "member {b}");
        assert_eq!(w1.to_bits().power_dt, w2.to_bits().power_dt, "member {b}");
        assert_eq!(w1.to_bits().rows, w2.to_bits().rows, "member {b}");
    }
    let _ = (PAIR, B_ALONE, A_ALONE, DISC_ALONE);
}

#[test]
fn members_are_built_from_the_pair_by_semi_major_axis_not_by_name() {
    // Outer planet listed first: roles still follow a, not the order or the name.
    let cfg = args("paper-2to1", "24x48", 1.0, "0.5:1", 0.5)
        .resolve()
        .unwrap();
    let mut swapped = cfg.clone();
    swapped.planets.reverse();
    let r = roles(&swapped).unwrap();
    assert_eq!((r.b.as_str(), r.a.as_str(), r.m), ("B", "A", 2));
    let (_, m) = interference_members(&swapped).unwrap();
    // B alone: only B; A alone: A plus a massless passive moving exactly like B.
    assert_eq!(m[B_ALONE].planets.len(), 1);
    assert_eq!(m[B_ALONE].planets[0].name, "B");
    assert_eq!(m[A_ALONE].planets[0].name, "A");
    assert!(m[A_ALONE].planets[0].relative_to.is_none());
    let pair = lindblad::planets::orbits_of(&swapped).unwrap();
    let alone = lindblad::planets::orbits_of(&m[A_ALONE]).unwrap();
    let b = pair.iter().find(|o| o.name == "B").unwrap();
    let a_pair = pair.iter().find(|o| o.name == "A").unwrap();
    let p = alone.iter().find(|o| o.passive).unwrap();
    assert_eq!((p.mu, p.n, p.a, p.e), (0.0, b.n, b.a, b.e));
    assert_eq!(alone[0].n, a_pair.n);
    assert_eq!(alone[0].a, a_pair.a);
    for t in [0.0, 1.0, 123.4, 1000.0 * ORBIT] {
        let (s1, s2) = (b.state(t), p.state(t));
        assert_eq!(s1.pos, s2.pos);
    }
    assert!(m[DISC_ALONE].planets.is_empty() && m[DISC_ALONE].passives.len() == 1);
}

#[test]
fn q_scan_members_have_the_asked_resonant_angle_and_the_projection_recovers_a_harmonic() {
    let cfg = args("paper-2to1", "24x48", 1.0, "0.5:1", 0.5)
        .resolve()
        .unwrap();
    let r = roles(&cfg).unwrap();
    let qs = q_points(8);
    for &q in &qs {
        let c = at_q(&cfg, &r, q).unwrap();
        let rq = roles(&c).unwrap();
        let d = (rq.q - q).rem_euclid(2.0 * std::f64::consts::PI);
        assert!(
            d < 1e-12 || (2.0 * std::f64::consts::PI - d) < 1e-12,
            "{q} → {}",
            rq.q
        );
        assert_eq!(rq.a_a, r.a_a, "A unchanged");
        let b = &c.planets[r.inner];
        assert_eq!(b.varpi, b.lambda0);
        assert!((b.varpi + q / 2.0).abs() < 1e-15, "ϖ_B = −Q/m");
    }
    // Synthetic τ(Q) = a cos(Q − φ) + offset + second harmonic: (a, φ) back exactly.
    let (amp, ph) = (2.9e-8, -0.4);
    let tau: Vec<f64> = qs
        .iter()
        .map(|&q| amp * (q - ph).cos() + 5e-9 + 4e-9 * (2.0 * q + 0.3).cos())
        .collect();
    let (sa, cb, a, p) = project_n1(&qs, &tau);
    assert!(
        (a / amp - 1.0).abs() < 1e-12 && (p - ph).abs() < 1e-12,
        "{a} {p}"
    );
    assert!((sa - amp * ph.sin()).abs() < 1e-20 && (cb - amp * ph.cos()).abs() < 1e-20);
}

#[test]
fn the_cumulative_interference_torque_jumps_at_the_inner_lindblad_resonance_of_a() {
    // 2:1, e_B = 0.1, Q = 0 at 64×128 for 3 orbits (window [1, 3]). Resonance width
    // w = (h²/(3(m−1)))^{1/3} r_ILR = 0.094 (1.6 radial cells here).
    let _g = gpu_lock();
    let (dir, s) = run_interference(
        "ilr",
        &[
            "--preset",
            "paper-2to1-small",
            "--grid",
            "64x128",
            "--orbits",
            "3",
            "--window",
            "1:3",
            "--set",
            "run.output_every=1",
        ],
    );
    let (ilr, w) = (num(&s, "ilr_A_radius"), num(&s, "resonance_width"));
    let prof = std::fs::read_to_string(dir.join("torque_profile.csv")).unwrap();
    let mut lines = prof.lines();
    let head: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = head
        .iter()
        .position(|h| *h == "interference_B_tau_cumulative")
        .unwrap();
    let pts: Vec<(f64, f64)> = lines
        .map(|l| {
            let v: Vec<f64> = l.split(',').map(|x| x.parse().unwrap()).collect();
            (v[0], v[col])
        })
        .collect();
    let total = pts.last().unwrap().1;
    assert!(
        total < 0.0,
        "τ_int at Q = 0 is negative (paper: −2.9e-8): {total:e}"
    );
    // Where the cumulative torque first reaches half its total (linear between rows).
    let half = pts
        .windows(2)
        .find(|p| (p[0].1 - 0.5 * total) * (p[1].1 - 0.5 * total) <= 0.0)
        .map(|p| p[0].0 + (p[1].0 - p[0].0) * (0.5 * total - p[0].1) / (p[1].1 - p[0].1))
        .unwrap();
    eprintln!("half of τ_int {total:e} reached at r = {half:.4} (ILR {ilr:.4}, w {w:.4})");
    assert!(
        (half - ilr).abs() < w,
        "half at r = {half}, ILR {ilr}, width {w}"
    );
    // Inside r_ILR − 3w: less than 10% of the total.
    for &(r, c) in pts.iter().filter(|p| p.0 < ilr - 3.0 * w) {
        assert!(c.abs() < 0.1 * total.abs(), "r = {r}: {c:e} of {total:e}");
    }
    let outside = pts
        .iter()
        .filter(|p| p.0 > ilr + 3.0 * w)
        .map(|p| (p.1 - total).abs() / total.abs())
        .fold(0.0, f64::max);
    eprintln!(
        "outside r_ILR + 3w: up to {:.1}% from the total",
        100.0 * outside
    );
    // Outside r_ILR + 3w the curve still moves by up to 11% (measured) at this
    // resolution and time: A's own unsettled wake (a_A = 1.59) contributes there. 25%
    // allowed.
    for &(r, c) in pts.iter().filter(|p| p.0 > ilr + 3.0 * w) {
        assert!(
            (c - total).abs() < 0.25 * total.abs(),
            "r = {r}: {c:e} vs total {total:e}"
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}
