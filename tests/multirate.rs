//! The multirate step on the GPU (`numerics.multirate`): what it keeps exactly and
//! what it changes. `step_reference.rs` checks it cell by cell against the reference
//! step; here, over many steps:
//! - in a closed inviscid disc (walls, no wave-killing zones, no planet), the mass and
//!   the angular momentum are kept to round-off, as the single-rate step keeps them;
//! - the same bits from the same input, run after run;
//! - validation tier: each planet's torque and the pair's τ_int against single rate,
//!   and what the forcing cap keeps.

mod common;

use common::{gpu, gpu_lock};
use lindblad::config::{Boundary, Config, Precision, ORBIT};
use lindblad::hydro::profiles::{Disc, Radii};
use lindblad::hydro::Ensemble;

/// The paper's disc on 48×96 from r = 0.4 to 2.2, closed, undamped and inviscid, in
/// f64, with no planet: mass and angular momentum change only through round-off (a
/// viscous disc's walls would torque it).
fn closed_disc() -> Config {
    let mut c = Config::default();
    c.grid.nr = 48;
    c.grid.nphi = 96;
    c.grid.r_min = 0.4;
    c.grid.r_max = 2.2;
    c.numerics.precision = Precision::F64;
    c.numerics.boundary = Boundary::Closed;
    c.damping.enabled = false;
    // no viscous stress at the walls: only radial forces act there
    c.disc.alpha = Some(0.0);
    c.disc.nu = None;
    c.numerics.artificial_viscosity = 0.0;
    c.planets.clear();
    c.run.torque_samples_per_orbit = 50;
    c.validate().unwrap_or_else(|e| panic!("{e}"));
    c
}

/// Levels 0 to 2 over the 48 rows, four band faces, bands of at least 6 rows.
const LEVELS: [u32; 48] = [
    0, 0, 0, 0, 0, 0, 0, 0, 1, 1, 1, 1, 1, 1, 1, 2, 2, 2, 2, 2, 2, 2, 2, 2, 2, 2, 2, 1, 1, 1, 1, 1,
    1, 1, 0, 0, 0, 0, 0, 0, 1, 1, 1, 1, 1, 1, 1, 1,
];

/// Mass and angular momentum of the state `cons` (five planes: Σ, Σv_r⁻, Σv_r⁺,
/// Σδℓ⁻, Σδℓ⁺), ℓ = ℓ0(r) + δℓ with δℓ the mean of its two faces'.
fn mass_and_momentum(cons: &[f64], g: &Radii, disc: &Disc) -> (f64, f64) {
    let n = g.nr * g.nphi;
    let (mut m, mut l) = (0.0, 0.0);
    for j in 0..g.nr {
        let r = g.centre(j as i64);
        let area = r * g.dr * g.dphi;
        for i in 0..g.nphi {
            let c = j * g.nphi + i;
            m += cons[c] * area;
            l += (disc.ell0(r) * cons[c] + 0.5 * (cons[c + 3 * n] + cons[c + 4 * n])) * area;
        }
    }
    (m, l)
}

/// The state after one orbit from a rippled disc (Σ ±20%, v_r ±2% of v_K, so that
/// mass crosses every face), single rate or at `levels`.
fn run(levels: Option<&[u32]>) -> (Vec<f64>, Vec<f64>, Radii, Disc) {
    let mut cfg = closed_disc();
    if let Some(l) = levels {
        cfg.numerics.multirate = l.iter().copied().max().unwrap();
    }
    let mut e = Ensemble::new(gpu(), vec![cfg.clone()]).unwrap_or_else(|err| panic!("{err}"));
    if let Some(l) = levels {
        e.set_levels(l.to_vec()).unwrap();
    }
    let g = e.radii.clone();
    let disc = e.members[0].disc.clone();
    let n = g.nr * g.nphi;
    let mut x = e.download_cons();
    for j in 0..g.nr {
        let r = g.centre(j as i64);
        for i in 0..g.nphi {
            let phi = g.phi(i);
            let c = j * g.nphi + i;
            let s = disc.sigma(r) * (1.0 + 0.2 * (3.0 * phi + 7.0 * r).sin());
            x[c] = s;
            let wall = |k: usize| k > 0 && k < g.nr;
            // v_r on face k, the same seen from either cell
            let vr = |k: usize| {
                let rf = g.r_min + k as f64 * g.dr;
                0.02 * rf.powf(-0.5) * (2.0 * phi - 5.0 * rf).cos()
            };
            x[c + n] = if wall(j) { s * vr(j) } else { 0.0 };
            x[c + 2 * n] = if wall(j + 1) { s * vr(j + 1) } else { 0.0 };
        }
    }
    e.upload_cons(&x);
    let start = e.download_cons();
    e.advance(cfg.run.torque_samples_per_orbit as u64, &mut |_| Ok(()))
        .unwrap();
    assert!(e.t > 0.99 * ORBIT);
    (start, e.download_cons(), g, disc)
}

/// Mass and angular momentum to round-off, 1e-13 of them (measured 9e-15 and 1e-14,
/// single rate 9e-15 for both): a few ulps per cell and step over 48·96 cells, the
/// refluxing's correction moved by a sum-keeping shift. Without the refluxing both
/// drift by about 1e-4 in the orbit.
#[test]
fn multirate_keeps_mass_and_angular_momentum() {
    let _g = gpu_lock();
    let drift = |levels: Option<&[u32]>| {
        let (start, end, g, disc) = run(levels);
        let (m0, l0) = mass_and_momentum(&start, &g, &disc);
        let (m1, l1) = mass_and_momentum(&end, &g, &disc);
        ((m1 / m0 - 1.0).abs(), (l1 / l0 - 1.0).abs())
    };
    let (ms, ls) = drift(None);
    let (mm, lm) = drift(Some(&LEVELS));
    println!("single rate: mass {ms:.1e}, angular momentum {ls:.1e}");
    println!("multirate:   mass {mm:.1e}, angular momentum {lm:.1e}");
    assert!(
        ms < 1e-13 && mm < 1e-13,
        "mass: {ms:e} single, {mm:e} multirate"
    );
    assert!(
        ls < 1e-13 && lm < 1e-13,
        "angular momentum: {ls:e} single, {lm:e} multirate"
    );
}

/// Same input, same adapter, same bits: two multirate runs agree exactly.
#[test]
fn multirate_runs_give_the_same_bits() {
    let _g = gpu_lock();
    let (_, a, _, _) = run(Some(&LEVELS));
    let (_, b, _, _) = run(Some(&LEVELS));
    assert!(a == b, "two multirate runs differ");
}

/// `preset` at 192×320 with `multirate` levels at most (0: single rate), or at
/// `levels`: each planet's mean torque over orbits 5–10.
fn mean_torques(preset: &str, multirate: u32, levels: Option<Vec<u32>>) -> Vec<f64> {
    let mut cfg = lindblad::config::ConfigArgs {
        preset: Some(preset.into()),
        grid: Some("192x320".into()),
        ..Default::default()
    }
    .resolve()
    .unwrap_or_else(|e| panic!("{e}"));
    cfg.numerics.multirate = multirate;
    let mut e = Ensemble::new(gpu(), vec![cfg.clone()]).unwrap_or_else(|err| panic!("{err}"));
    if let Some(l) = levels {
        e.set_levels(l).unwrap();
    }
    let nb = e.members[0].orbits.len();
    let (mut sum, mut span) = (vec![0.0; nb], 0.0);
    let per_orbit = cfg.run.torque_samples_per_orbit as u64;
    e.advance(10 * per_orbit, &mut |r| {
        if r.t_start >= 5.0 * ORBIT - 1e-9 {
            for (s, b) in sum.iter_mut().zip(&r.bodies[0]) {
                *s += b.torque_dt;
            }
            span += r.t_end - r.t_start;
        }
        Ok(())
    })
    .unwrap();
    sum.iter().map(|s| s / span).collect()
}

/// Validation tier (about 4 minutes). The planner's levels (`numerics.multirate = 3`,
/// rows at up to 8 dt0) against single rate, 192×320, mean torque over orbits 5–10:
/// the eccentric B alone (e = 0.1), a circular planet (μ = 1e-5 at r = 1), the
/// paper's 2:1 pair and its non-resonant pair (A at 1.7), each planet within 0.5%
/// (the bound multirate stepping is held to). The eccentric B's (e = 0.1) rows out
/// to its eccentric resonances step at dt0 (`multirate::eccentric_spans`). With
/// bands of 6 rows instead of `MIN_BAND_ROWS`, the non-resonant pair's A was 1.18%
/// apart; the test prints each.
#[test]
#[ignore = "validation tier: cargo test --release -- --ignored"]
fn multirate_keeps_the_torques() {
    let _g = gpu_lock();
    let mut worst = 0.0f64;
    for preset in [
        "paper-single-inner",
        "circular-planet",
        "paper-2to1",
        "paper-nonres",
    ] {
        let single = mean_torques(preset, 0, None);
        let multi = mean_torques(preset, 3, None);
        for (k, (s, m)) in single.iter().zip(&multi).enumerate() {
            let apart = (m / s - 1.0).abs();
            println!(
                "{preset} body {k}: single {s:.6e}, multirate {m:.6e}, {:.3}% apart",
                100.0 * apart
            );
            worst = worst.max(apart);
        }
    }
    assert!(worst < 5e-3, "a torque {:.2}% apart", 100.0 * worst);
}

/// Validation tier (about 1 minute). The forcing cap (`multirate::forcing_cap`) is
/// what keeps an eccentric planet's own rows at the shortest step. With the planets'
/// neighbourhoods alone (not the eccentric resonances' spans, which also reach the
/// inner edge here), planned without the cap, B's neighbourhood steps at 4 dt0 and
/// its torque moves by more than 1% (B's torque at 192×320 itself moves by +0.8%
/// from CFL 0.44 to 0.88: the eccentric planet's potential sweeps its rows, and a
/// longer step samples that less well); with the cap, within 0.5%. Measured (bands
/// of 12 rows): 2.87% and 0.18%.
#[test]
#[ignore = "validation tier: cargo test --release -- --ignored"]
fn the_forcing_cap_keeps_an_eccentric_planets_torque() {
    use lindblad::hydro::multirate::{
        forcing_cap, levels, planet_neighbourhoods, row_limits, MIN_BAND_ROWS, NEIGHBOURHOOD_H,
    };
    use lindblad::hydro::timestep::initial_row_inverse;
    use lindblad::hydro::Member;
    let _g = gpu_lock();
    let preset = "paper-single-inner";
    let cfg = lindblad::config::ConfigArgs {
        preset: Some(preset.into()),
        grid: Some("192x320".into()),
        ..Default::default()
    }
    .resolve()
    .unwrap();
    let m = Member::new(cfg).unwrap();
    let g = Radii::of(&m.cfg);
    let limits = row_limits(&m, &g, &initial_row_inverse(&m, &g));
    let dt0 = limits.iter().cloned().fold(f64::INFINITY, f64::min);
    let together = planet_neighbourhoods(&m, &g, NEIGHBOURHOOD_H);
    let plan = |caps: &[u32]| levels(&limits, caps, &together, dt0, 3, MIN_BAND_ROWS);
    let capped = plan(&forcing_cap(&m, &g));
    let uncapped = plan(&vec![u32::MAX; g.nr]);
    let b = together[0].start + together[0].len() / 2;
    assert!(
        capped[b] == 0 && uncapped[b] >= 2,
        "B's rows at level {} with the cap, {} without",
        capped[b],
        uncapped[b]
    );
    let single = mean_torques(preset, 0, None)[0];
    let with = (mean_torques(preset, 3, Some(capped))[0] / single - 1.0).abs();
    let without = (mean_torques(preset, 3, Some(uncapped))[0] / single - 1.0).abs();
    println!(
        "B alone: {:.3}% apart with the cap, {:.3}% without",
        100.0 * with,
        100.0 * without
    );
    assert!(
        with < 5e-3 && without > 1e-2,
        "{with:e} with the cap, {without:e} without"
    );
}

/// Validation tier (about 5 minutes). The paper's interference torque on B, τ_int =
/// τ_B(pair) − τ_B(B alone), of the 2:1 pair at Q = 0 and at Q = π, at 192×320, over
/// the window of orbits 6–12, as `lindblad interference` measures it (`run_ensemble`,
/// `window_stats`): with `numerics.multirate = 3` within 0.5% of single rate at each
/// Q. Its standard error (from the scatter of the interval means) is printed: the
/// window's time scatter, common to both runs, which the comparison does not see (the
/// members of one ensemble share its steps, so the difference holds no noise of its
/// own).
#[test]
#[ignore = "validation tier: cargo test --release -- --ignored"]
fn multirate_keeps_the_interference_torque() {
    use lindblad::interference::{at_q, body_index, run_ensemble, single_inner, window_stats};
    let _g = gpu_lock();
    let cfg = lindblad::config::ConfigArgs {
        preset: Some("paper-2to1".into()),
        grid: Some("192x320".into()),
        orbits: Some(12.0),
        window: Some("6:12".into()),
        ..Default::default()
    }
    .resolve()
    .unwrap_or_else(|e| panic!("{e}"));
    let r = lindblad::pair::roles(&cfg).unwrap();
    let members = [
        at_q(&cfg, &r, 0.0).unwrap(),
        at_q(&cfg, &r, std::f64::consts::PI).unwrap(),
        single_inner(&cfg, &r).unwrap(),
    ];
    let tau_int = |multirate: u32| -> Vec<(f64, f64)> {
        let configs: Vec<Config> = members
            .iter()
            .cloned()
            .map(|mut c| {
                c.numerics.multirate = multirate;
                c
            })
            .collect();
        let run = run_ensemble(gpu(), configs, &mut |_, _| {}).unwrap_or_else(|e| panic!("{e}"));
        let at: Vec<usize> = (0..members.len())
            .map(|m| body_index(&run.ens, m, &r.b).unwrap())
            .collect();
        (0..2)
            .map(|q| {
                let w = window_stats(&run.samples, cfg.window_orbits(), &|s| {
                    let (p, a) = (s.bodies[q][at[q]], s.bodies[2][at[2]]);
                    (p[0] - a[0], p[2] - a[2])
                });
                (w.mean, w.stderr)
            })
            .collect()
    };
    let single = tau_int(0);
    let multi = tau_int(3);
    let mut worst = 0.0f64;
    for (q, ((s, err), (m, _))) in ["0", "π"].iter().zip(single.iter().zip(&multi)) {
        let apart = (m / s - 1.0).abs();
        println!(
            "Q = {q}: τ_int single {s:.4e} (standard error {err:.2e}), multirate {m:.4e}, {:.3}% apart",
            100.0 * apart
        );
        worst = worst.max(apart);
    }
    assert!(worst < 5e-3, "τ_int {:.2}% apart", 100.0 * worst);
}
