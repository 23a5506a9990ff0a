//! Physics tests of the hydro engine (`lindblad::hydro`): equilibrium, conservation,
//! orbital advection, viscous spreading, the GPU torque reduction, batch independence,
//! determinism and the torque on a planet against FARGO3D and linear theory.
//!
//! Every tolerance is stated and justified next to its assertion (resolution, round-off
//! or time). Every measured number is printed: `cargo test --release --test
//! hydro_physics -- --nocapture` shows them.
//!
//! The adapter: tests share one `Gpu::shared()` and take `common::gpu_lock`, so that test
//! threads never fight over the (software) adapter. No GPU test skips: without an
//! adapter it fails with the adapter's message. Grids and durations are small because
//! lavapipe on 2 CPU cores updates ~3e6 cells per second.

mod common;

use common::measured::{self, FARGO3D};
use common::{gpu, gpu_lock, preset, rel};
use lindblad::config::{Boundary, Config, Planet, Precision, ORBIT};
use lindblad::hydro::profiles::{Disc, Radii};
use lindblad::hydro::{torque, Ensemble, IntervalReport};
use std::f64::consts::{PI, TAU};
use std::time::Instant;

/// The paper's disc (schema defaults) on a small grid, no planet.
fn paper_disc(nr: u32, nphi: u32) -> Config {
    let mut c = Config::default();
    c.grid.nr = nr;
    c.grid.nphi = nphi;
    c
}

fn planet(name: &str, mass: f64, a: f64, e: f64) -> Planet {
    Planet {
        name: name.into(),
        mass,
        a: Some(a),
        e,
        ..Default::default()
    }
}

fn checked(c: Config) -> Config {
    c.validate()
        .unwrap_or_else(|e| panic!("test config invalid: {e}"));
    c
}

fn ensemble(cfgs: Vec<Config>) -> Ensemble {
    let cfgs = cfgs.into_iter().map(checked).collect();
    Ensemble::new(gpu(), cfgs).unwrap_or_else(|e| panic!("ensemble: {e}"))
}

fn advance(e: &mut Ensemble, intervals: u64) -> Vec<IntervalReport> {
    let mut out = Vec::new();
    e.advance(intervals, &mut |r| {
        out.push(r.clone());
        Ok(())
    })
    .unwrap_or_else(|err| panic!("advance: {err}"));
    out
}

/// Intervals in `orbits` orbits.
fn intervals(c: &Config, orbits: f64) -> u64 {
    (orbits * c.run.torque_samples_per_orbit as f64).round() as u64
}

/// Σ of member b, (j*nphi + i).
fn sigma_of(e: &Ensemble, b: usize) -> Vec<f64> {
    let cons = e.download_cons();
    let n = e.radii.nr * e.radii.nphi;
    cons[b * n..(b + 1) * n].to_vec()
}

/// Total mass Σ_j Σ_i Σ r_j Δr Δφ of member b, in f64.
fn mass(sig: &[f64], g: &Radii) -> f64 {
    let mut m = 0.0;
    for j in 0..g.nr {
        let row: f64 = sig[j * g.nphi..(j + 1) * g.nphi].iter().sum();
        m += row * g.centre(j as i64) * g.dr * g.dphi;
    }
    m
}

/// Rows strictly between the damping zones, `margin` cells away from them.
fn free_rows(c: &Config, g: &Radii, margin: usize) -> std::ops::Range<usize> {
    let r_in = c.grid.r_min * c.damping.zone.powf(2.0 / 3.0);
    let r_out = c.grid.r_max * c.damping.zone.powf(-2.0 / 3.0);
    let j0 = (0..g.nr).find(|&j| g.centre(j as i64) > r_in).unwrap() + margin;
    let j1 = (0..g.nr)
        .rev()
        .find(|&j| g.centre(j as i64) < r_out)
        .unwrap()
        + 1
        - margin;
    j0..j1
}

// ---------------------------------------------------------------------------------
// 1. Equilibrium
// ---------------------------------------------------------------------------------

/// The paper's disc with no planet stays as it started. Σ ∝ r^-1/2 with ν ∝ r^1/2
/// (α, flat h) is a steady accretion disc, but the initial v_r = 0 differs from its
/// v_r = −3ν/(2r) (|v_r|/c_s = 1.5 α h ≈ 7.5e-4), so a transient of relative amplitude
/// ~1e-3 is launched everywhere. The edges add their own: at 64 rows the inner damping
/// zone (r < 0.2196) is a third of a cell, so no cell centre is damped there; the
/// reflecting inner wall stops the accretion flow (pile-up ~ 1.5ν t/(r Δr) ≈ 2.5% in
/// the first row after 3 orbits) and launches a sound wave with H/Δr < 1 there, i.e. at
/// grid scale. That wave travels ∫dr/c_s = t: after 3 orbits it has reached
/// r_s = (1.5 h t + r_min^1.5)^(2/3) = 1.31; the outer wall's wave has reached 3.51.
/// Tolerances on max |⟨Σ⟩_φ/Σ0 − 1|:
///   - between the two wave fronts (0.3 margin each side): 3e-3, three times the
///     expected 1e-3 of the v_r transient;
///   - the whole free disc (3 cells inside the zones): 1e-2, the inner wall's wave.
///
/// Axisymmetry: nothing breaks it, so each row must stay uniform to f32 round-off,
/// (max_i Σ − min_i Σ)/Σ < 1e-5 (≈ 100 ulp; every column sees the same operations).
#[test]
fn equilibrium_disc_stays_put_and_axisymmetric() {
    let _g = gpu_lock();
    let t0 = Instant::now();
    let c = paper_disc(64, 128);
    let mut e = ensemble(vec![c.clone()]);
    let init = sigma_of(&e, 0);
    let orbits = 3.0;
    advance(&mut e, intervals(&c, orbits));
    let sig = sigma_of(&e, 0);
    let g = e.radii.clone();
    let h = c.disc.aspect_ratio;
    let t = orbits * ORBIT;
    let r_in_front = (1.5 * h * t + c.grid.r_min.powf(1.5)).powf(2.0 / 3.0);
    let r_out_front = (c.grid.r_max.powf(1.5) - 1.5 * h * t).powf(2.0 / 3.0);
    let (mut dev_quiet, mut dev_free, mut dev_all, mut asym) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    let rows = free_rows(&c, &g, 3);
    for j in 0..g.nr {
        let row = &sig[j * g.nphi..(j + 1) * g.nphi];
        let (lo, hi) = row
            .iter()
            .fold((f64::MAX, f64::MIN), |(a, b), &x| (a.min(x), b.max(x)));
        let mean = row.iter().sum::<f64>() / g.nphi as f64;
        asym = asym.max((hi - lo) / mean);
        let d = (mean / init[j * g.nphi] - 1.0).abs();
        let r = g.centre(j as i64);
        dev_all = dev_all.max(d);
        if rows.contains(&j) {
            dev_free = dev_free.max(d);
        }
        if r > r_in_front + 0.3 && r < r_out_front - 0.3 {
            dev_quiet = dev_quiet.max(d);
        }
        if std::env::var_os("HP_PROFILE").is_some() {
            println!(
                "  j={j} r={r:.3} <Σ>/Σ0−1={:+.3e}",
                mean / init[j * g.nphi] - 1.0
            );
        }
    }
    println!(
        "equilibrium 64x128, {orbits} orbits, {} steps: max|Σ/Σ0−1| for r in [{:.2}, {:.2}] = \
         {dev_quiet:.3e} (tol 3e-3); free disc = {dev_free:.3e} (tol 1e-2); whole grid = \
         {dev_all:.3e}; max row (maxΣ−minΣ)/Σ = {asym:.3e} (tol 1e-5); {:.1} s",
        e.steps,
        r_in_front + 0.3,
        r_out_front - 0.3,
        t0.elapsed().as_secs_f64()
    );
    assert!(
        dev_quiet < 3e-3,
        "Σ drifted by {dev_quiet:.3e} away from the edges' waves"
    );
    assert!(
        dev_free < 1e-2,
        "Σ drifted by {dev_free:.3e} in the free disc"
    );
    assert!(asym < 1e-5, "axisymmetry broken: {asym:.3e}");
}

// ---------------------------------------------------------------------------------
// 2. Mass conservation
// ---------------------------------------------------------------------------------

/// Closed walls, no damping, a planet stirring the disc: the transport is conservative
/// (fluxes through shared faces cancel, the orbital-advection shift moves whole cells),
/// so the total mass changes only by round-off. f32: every step rounds each cell's
/// update to 6e-8 relative; these errors are unbiased and mostly average out over the
/// 8192 cells, so the drift over ~2000 steps should stay ≲ 1e-6; tolerance 2e-6.
/// f64: the same argument with 1.1e-16 ulps gives ≲ 1e-13; tolerance 1e-12.
/// The f64 run takes an odd number of rows, so the source kernel's last thread has
/// one row instead of two: a row it skipped or wrote twice would break the balance.
fn mass_conservation(precision: Precision, tol: f64, nr: u32) {
    let t0 = Instant::now();
    let mut c = paper_disc(nr, 128);
    c.numerics.boundary = Boundary::Closed;
    c.numerics.precision = precision;
    c.damping.enabled = false;
    c.planets.push(planet("P", 1e-4, 1.0, 0.05));
    let mut e = ensemble(vec![c.clone()]);
    let m0 = mass(&sigma_of(&e, 0), &e.radii);
    let mut worst: f64 = 0.0;
    for _ in 0..3 {
        advance(&mut e, intervals(&c, 1.0));
        let m = mass(&sigma_of(&e, 0), &e.radii);
        worst = worst.max(rel(m, m0));
    }
    let sig = sigma_of(&e, 0);
    let m1 = mass(&sig, &e.radii);
    // The planet must have done something, or the test shows nothing.
    let g = &e.radii;
    let j = (0..g.nr).find(|&j| g.centre(j as i64) > 1.2).unwrap();
    let row = &sig[j * g.nphi..(j + 1) * g.nphi];
    let stir = row.iter().cloned().fold(f64::MIN, f64::max)
        / row.iter().cloned().fold(f64::MAX, f64::min)
        - 1.0;
    println!(
        "mass conservation {precision:?}, closed, 3 orbits, {} steps: |M/M0−1| final = {:.3e}, \
         worst = {worst:.3e} (tol {tol:.0e}); wake contrast at r=1.2: {stir:.3e}; {:.1} s",
        e.steps,
        rel(m1, m0),
        t0.elapsed().as_secs_f64()
    );
    assert!(
        stir > 1e-3,
        "the planet did not perturb the disc ({stir:.3e})"
    );
    assert!(worst < tol, "mass changed by {worst:.3e}");
}

#[test]
fn mass_is_conserved_with_closed_walls_f32() {
    let _g = gpu_lock();
    mass_conservation(Precision::F32, 2e-6, 64);
}

#[test]
fn mass_is_conserved_with_closed_walls_f64() {
    let _g = gpu_lock();
    assert!(
        gpu().has_f64(),
        "adapter `{}` has no SHADER_F64: the f64 build cannot be tested",
        gpu().info.name
    );
    mass_conservation(Precision::F64, 1e-12, 65);
}

// ---------------------------------------------------------------------------------
// 3. Orbital advection on vs off
// ---------------------------------------------------------------------------------

/// A blob of gas at rest relative to the rotation curve, on a cold (h = 0.01) inviscid
/// disc, is carried by the flow for half an orbit with orbital advection on and off.
/// OA off runs at fixed dt = 0.005 (half its Keplerian CFL limit at r = 0.6). OA on
/// runs at its own CFL dt (shear-limited, ≈ 0.1): at OA-off's dt the whole-cell shift
/// v_φ0 dt/(rΔφ) < 0.5 rounds to 0 in every row, so OA on would be the same run bit
/// for bit and test nothing (measured: identical fields).
/// Both schemes solve the same equations, so the fields must agree up to the schemes'
/// truncation errors, which differ: without OA the whole Keplerian motion (~45 cells
/// in φ) goes through the van Leer upwind transport, with OA only the residual does.
/// Tolerance: L1 difference of the two Σ fields < 10% of the blob's own L1 mass (a
/// 6-cell-wide Gaussian advected 45 cells by second-order van Leer loses ~5–15% of its
/// peak). The blob's azimuthal centroid must move by ⟨Ω⟩ t (⟨⟩ over the blob's mass,
/// Ω the initial rotation) in both runs: to 0.02 rad (0.4 cell; shear and the blob's
/// weak pressure, c_s²/w ≈ 2e-3 of gravity, move the centroid by much less), and the
/// two runs to 0.01 rad.
#[test]
fn orbital_advection_on_and_off_agree() {
    let _g = gpu_lock();
    let t0 = Instant::now();
    let mut c = paper_disc(64, 128);
    c.grid.r_min = 0.6;
    c.grid.r_max = 1.6;
    c.disc.aspect_ratio = 0.01;
    c.disc.alpha = None;
    c.disc.nu = Some(0.0);
    c.damping.enabled = false;
    c.numerics.fixed_dt = Some(0.005);
    // A grid at rest (inertial), so that the blob's expected drift is Ω t in both runs.
    c.numerics.frame_rotation = 0.0;
    let (rb, phib, sr, sp, amp) = (1.1, 0.5 * PI, 0.06, 0.3, 0.3);
    let orbits = 0.5;
    let mut fields = Vec::new();
    let mut blob_mass = 0.0;
    let mut expected_shift = 0.0;
    let mut bg = Vec::new();
    for oa in [true, false] {
        let mut c = c.clone();
        c.numerics.orbital_advection = oa;
        if oa {
            c.numerics.fixed_dt = None;
        }
        let mut e = ensemble(vec![c.clone()]);
        let g = e.radii.clone();
        let disc = e.members[0].disc.clone();
        let mut cons = e.download_cons();
        bg = cons[..g.nr * g.nphi].to_vec();
        let (m, mw) = add_blob(&mut cons, &g, &disc, (rb, phib, sr, sp, amp));
        blob_mass = m * g.dr * g.dphi;
        expected_shift = mw / m * orbits * ORBIT;
        e.upload_cons(&cons);
        advance(&mut e, intervals(&c, orbits));
        println!(
            "  OA {oa}: {} steps (dt {:.4e}), t = {:.4} ({:.3} orbits)",
            e.steps,
            e.t / e.steps as f64,
            e.t,
            e.t / ORBIT
        );
        fields.push((sigma_of(&e, 0), e.radii.clone()));
    }
    let g = &fields[0].1;
    let centroid = |s: &[f64]| excess_centroid(s, &bg, g);
    let wrap = |x: f64| x - TAU * (x / TAU).round();
    let l1 = l1_difference(&fields[0].0, &fields[1].0, g) * g.dr * g.dphi / blob_mass;
    let want = wrap(phib + expected_shift);
    let (c_on, c_off) = (centroid(&fields[0].0), centroid(&fields[1].0));
    let peak = |s: &[f64]| {
        (0..s.len())
            .map(|k| (s[k] - bg[k]) / bg[k])
            .fold(f64::MIN, f64::max)
    };
    println!(
        "orbital advection: L1(Σ_on − Σ_off)/blob mass = {l1:.3e} (tol 0.1); centroid on \
         {c_on:.4}, off {c_off:.4}, expected {want:.4} (tol 0.02; on−off tol 0.01); peak δΣ/Σ \
         on {:.3}, off {:.3} (initial {amp}); {:.1} s",
        peak(&fields[0].0),
        peak(&fields[1].0),
        t0.elapsed().as_secs_f64()
    );
    assert!(l1 < 0.1, "OA on and off differ by {l1:.3e} of the blob");
    assert!(
        wrap(c_on - want).abs() < 0.02,
        "OA on: centroid {c_on} vs {want}"
    );
    assert!(
        wrap(c_off - want).abs() < 0.02,
        "OA off: centroid {c_off} vs {want}"
    );
    assert!(wrap(c_on - c_off).abs() < 0.01);
}

/// Adds to the Σ plane of `cons` a Gaussian blob `amp` Σ(r) exp(−Δr²/2sr² − Δφ²/2sp²)
/// about (rb, phib), at rest relative to the rotation curve; returns Σ_cells d·r and
/// Σ_cells d·r·Ω(r) (the blob's mass and its mass-weighted rotation, without the
/// cell area).
fn add_blob(
    cons: &mut [f64],
    g: &Radii,
    disc: &Disc,
    (rb, phib, sr, sp, amp): (f64, f64, f64, f64, f64),
) -> (f64, f64) {
    let (mut m, mut mw) = (0.0, 0.0);
    for j in 0..g.nr {
        let r = g.centre(j as i64);
        for i in 0..g.nphi {
            let mut dphi = g.phi(i) - phib;
            dphi -= TAU * (dphi / TAU).round();
            let d = amp
                * disc.sigma(r)
                * (-(r - rb).powi(2) / (2.0 * sr * sr) - dphi * dphi / (2.0 * sp * sp)).exp();
            // At rest relative to the rotation curve: δℓ = 0 and v_r = 0, so the
            // momentum planes stay 0 and only Σ changes.
            cons[j * g.nphi + i] += d;
            m += d * r;
            mw += d * r * disc.vphi(r) / r;
        }
    }
    (m, mw)
}

/// The azimuth of the centroid of Σ − `bg` on the grid `g`.
fn excess_centroid(s: &[f64], bg: &[f64], g: &Radii) -> f64 {
    let (mut cx, mut cy) = (0.0, 0.0);
    for j in 0..g.nr {
        for i in 0..g.nphi {
            let d = s[j * g.nphi + i] - bg[j * g.nphi + i];
            cx += d * g.centre(j as i64) * g.phi(i).cos();
            cy += d * g.centre(j as i64) * g.phi(i).sin();
        }
    }
    cy.atan2(cx)
}

/// Σ_cells |a − b|·r on the grid `g` (an L1 distance without the cell area).
fn l1_difference(a: &[f64], b: &[f64], g: &Radii) -> f64 {
    let mut l1 = 0.0;
    for j in 0..g.nr {
        for i in 0..g.nphi {
            let k = j * g.nphi + i;
            l1 += (a[k] - b[k]).abs() * g.centre(j as i64);
        }
    }
    l1
}

// ---------------------------------------------------------------------------------
// 4. Viscous ring (Lynden-Bell & Pringle 1974)
// ---------------------------------------------------------------------------------

/// e^{-z} I_ν(z), for ν ≥ 0 and z > 0; `gamma_nu1` = Γ(ν + 1).
/// Series Σ_k (z/2)^{2k+ν}/(k! Γ(k+ν+1)) (all terms positive, no cancellation) for
/// z ≤ 30; above, the asymptotic expansion e^z/sqrt(2πz) Σ_k (−1)^k a_k(ν)/z^k with
/// a_k = Π_{m=1..k} (4ν² − (2m−1)²)/(k! 8^k), whose terms at z > 30 fall below 1e-16
/// within a dozen terms (Abramowitz & Stegun 9.6.10, 9.7.1).
fn bessel_i_scaled(nu: f64, gamma_nu1: f64, z: f64) -> f64 {
    if z <= 30.0 {
        bessel_i_series_scaled(nu, gamma_nu1, z)
    } else {
        bessel_i_asymptotic_scaled(nu, z)
    }
}

fn bessel_i_series_scaled(nu: f64, gamma_nu1: f64, z: f64) -> f64 {
    let q = 0.25 * z * z;
    let (mut term, mut sum) = (1.0, 1.0);
    for k in 0..500 {
        term *= q / ((k as f64 + 1.0) * (k as f64 + 1.0 + nu));
        sum += term;
        if term < 1e-17 * sum {
            break;
        }
    }
    (0.5 * z).powf(nu) / gamma_nu1 * sum * (-z).exp()
}

fn bessel_i_asymptotic_scaled(nu: f64, z: f64) -> f64 {
    let mu = 4.0 * nu * nu;
    let (mut term, mut sum) = (1.0, 1.0);
    for k in 1..30 {
        let kk = k as f64;
        term *= -(mu - (2.0 * kk - 1.0).powi(2)) / (kk * 8.0 * z);
        sum += term;
        if term.abs() < 1e-17 {
            break;
        }
    }
    sum / (2.0 * PI * z).sqrt()
}

/// Γ(5/4).
const GAMMA_5_4: f64 = 0.906_402_477_055_477;

/// The spreading ring of Lynden-Bell & Pringle (1974) for constant ν:
/// Σ(x, τ) = m/(π r0²) τ^-1 x^-1/4 exp(−(1+x²)/τ) I_1/4(2x/τ), x = r/r0, τ = 12νt/r0².
fn ring_sigma(m: f64, r0: f64, r: f64, tau: f64) -> f64 {
    let x = r / r0;
    let z = 2.0 * x / tau;
    // exp(−(1+x²)/τ) I(z) = exp(−(1−x)²/τ) e^{-z} I(z).
    m / (PI * r0 * r0) / tau
        * x.powf(-0.25)
        * (-(1.0 - x).powi(2) / tau).exp()
        * bessel_i_scaled(0.25, GAMMA_5_4, z)
}

#[test]
fn bessel_i_matches_the_closed_form_for_half_order() {
    // I_1/2(z) = sqrt(2/(πz)) sinh z; Γ(3/2) = √π/2. Both branches and their junction.
    for &z in &[0.01, 0.5, 3.0, 12.0, 29.9, 30.1, 60.0, 400.0] {
        let want = (2.0 / (PI * z)).sqrt() * 0.5 * (1.0 - (-2.0 * z).exp());
        let got = bessel_i_scaled(0.5, 0.5 * PI.sqrt(), z);
        println!("I_1/2 scaled z = {z}: {got:.16e} vs {want:.16e}");
        assert!(rel(got, want) < 1e-12, "z = {z}: {got} vs {want}");
    }
    // ν = 1/4: the two branches agree at the junction.
    let (a, b) = (
        bessel_i_series_scaled(0.25, GAMMA_5_4, 30.0),
        bessel_i_asymptotic_scaled(0.25, 30.0),
    );
    println!("I_1/4 scaled at the junction: {a:.16e} vs {b:.16e}");
    assert!(rel(a, b) < 1e-12, "{a} vs {b}");
}

/// A cold (h = 0.005) thin ring with constant ν, closed walls, no damping, no planet,
/// axisymmetric (256×16), started from the analytic solution at τ0 = 0.016 (with its
/// analytic v_r = −(3ν/(Σ√r)) ∂(Σ√r)/∂r, so no start-up lag) plus a floor 1e-6 of the
/// peak, evolved for one orbit to τ1 = 0.064 (ν = 0.048 r0²/(12·2π) = 6.4e-4).
/// Pressure is negligible: c_s²/(width) ≈ 3e-4 of gravity. The ring's width at τ0,
/// r0 sqrt(τ0/2) = 0.09, is 13 cells, so a second-order scheme errs by ≲ 1%.
/// Tolerance: L1 relative error < 3% (and the run must really have spread the ring:
/// the initial state is ≳ 30% away from the τ1 solution in the same norm).
#[test]
fn viscous_ring_spreads_as_lynden_bell_pringle() {
    let _g = gpu_lock();
    let t0 = Instant::now();
    let (r0, m, tau0, tau1) = (1.0, 1.0, 0.016, 0.064);
    let nu = (tau1 - tau0) * r0 * r0 / (12.0 * ORBIT);
    let mut c = Config::default();
    c.grid.nr = 256;
    c.grid.nphi = 16;
    c.grid.r_min = 0.2;
    c.grid.r_max = 2.0;
    c.disc.aspect_ratio = 0.005;
    c.disc.alpha = None;
    c.disc.nu = Some(nu);
    c.damping.enabled = false;
    c.numerics.boundary = Boundary::Closed;
    let mut e = ensemble(vec![c.clone()]);
    let g = e.radii.clone();
    let floor = 1e-6 * ring_sigma(m, r0, r0, tau0);
    let sig0 = |r: f64| ring_sigma(m, r0, r, tau0) + floor;
    // Mass flux of the analytic solution, F = −(3ν/√r) ∂(Σ√r)/∂r.
    let flux = |r: f64| {
        let d = 1e-5;
        let f = |r: f64| ring_sigma(m, r0, r, tau0) * r.sqrt();
        -3.0 * nu / r.sqrt() * (f(r + d) - f(r - d)) / (2.0 * d)
    };
    let n = g.nr * g.nphi;
    let mut cons = vec![0.0; 5 * n];
    for j in 0..g.nr {
        let (rc, rin, rout) = (g.centre(j as i64), g.face(j as i64), g.face(j as i64 + 1));
        let s = sig0(rc);
        for i in 0..g.nphi {
            let k = j * g.nphi + i;
            cons[k] = s;
            // Σ_c v_r at the inner and outer face: the face velocity the kernel forms
            // (mass-weighted mean of the two cells' face momenta) is then v_r(face).
            cons[n + k] = s * flux(rin) / sig0(rin);
            cons[2 * n + k] = s * flux(rout) / sig0(rout);
        }
    }
    e.upload_cons(&cons);
    advance(&mut e, intervals(&c, 1.0));
    let tau = tau0 + 12.0 * nu * e.t / (r0 * r0);
    let sig = sigma_of(&e, 0);
    let (mut err, mut err0, mut norm) = (0.0, 0.0, 0.0);
    let (mut peak_num, mut peak_an) = ((0.0, 0.0), (0.0, 0.0));
    for j in 0..g.nr {
        let r = g.centre(j as i64);
        let row = sig[j * g.nphi..(j + 1) * g.nphi].iter().sum::<f64>() / g.nphi as f64;
        let an = ring_sigma(m, r0, r, tau) + floor;
        err += (row - an).abs() * r;
        err0 += (sig0(r) - an).abs() * r;
        norm += an * r;
        if row > peak_num.1 {
            peak_num = (r, row);
        }
        if an > peak_an.1 {
            peak_an = (r, an);
        }
    }
    let (err, err0) = (err / norm, err0 / norm);
    println!(
        "viscous ring 256x16, ν = {nu:.4e}, τ {tau0} → {tau:.5}, {} steps: L1 rel error = \
         {err:.3e} (tol 3e-2); initial vs final analytic = {err0:.3e}; peak num ({:.4}, {:.4}) \
         vs analytic ({:.4}, {:.4}); {:.1} s",
        e.steps,
        peak_num.0,
        peak_num.1,
        peak_an.0,
        peak_an.1,
        t0.elapsed().as_secs_f64()
    );
    assert!((tau - tau1).abs() < 1e-6, "ran to τ = {tau}");
    assert!(err0 > 0.3, "the ring barely spread: {err0:.3e}");
    assert!(err < 3e-2, "L1 error {err:.3e}");
}

// ---------------------------------------------------------------------------------
// 5. GPU torque reduction vs the CPU reference
// ---------------------------------------------------------------------------------

/// The demo pair (B eccentric, A outside) on 64×128, from an uploaded non-axisymmetric
/// Σ = Σ0 (1 + 0.1 cos(2φ − 3r)) (so the torques are large, no cancellation): the
/// instantaneous torque, power and torque rows of the first interval (at t = 0, before
/// any step changes Σ) against `torque::cpu_reference` on the same Σ bits.
/// Tolerance, relative to the largest of |τ| and the rows' scale: f32, the GPU sums
/// 8192 f32 cell terms (each rounded at 6e-8, the positions and softening too):
/// 2e-5 on the total, 1e-4 on each row relative to max |row|. f64: the brief's 1e-10.
/// Measured: f32 5.8e-6 (total), 8.7e-6 (rows); f64 1.3e-14, 3.8e-14 — the kernels take
/// the bodies, Δr, Δφ and dt in the kernels' precision, so the f64 sum is exact to
/// round-off.
fn torque_reduction(precision: Precision, tol_total: f64, tol_rows: f64) {
    let t0 = Instant::now();
    let mut c = preset("demo");
    c.grid.nr = 64;
    c.grid.nphi = 128;
    c.numerics.precision = precision;
    let mut e = ensemble(vec![c.clone()]);
    // Away from t = 0, where the grid frame (turning at Ω_f) and the inertial frame
    // no longer coincide.
    advance(&mut e, 7);
    assert!(e.t > 0.3 && c.numerics.frame_rotation != 0.0);
    let g = e.radii.clone();
    let disc = e.members[0].disc.clone();
    let n = g.nr * g.nphi;
    let mut cons = vec![0.0; 5 * n];
    for j in 0..g.nr {
        let r = g.centre(j as i64);
        for i in 0..g.nphi {
            cons[j * g.nphi + i] = disc.sigma(r) * (1.0 + 0.1 * (2.0 * g.phi(i) - 3.0 * r).cos());
        }
    }
    e.upload_cons(&cons);
    let sig = sigma_of(&e, 0);
    let reps = advance(&mut e, 1);
    let mut worst = (0.0f64, 0.0f64);
    for (k, o) in e.members[0].orbits.iter().enumerate() {
        let omega_f = c.numerics.frame_rotation;
        let (tq, pw, rows) =
            torque::cpu_reference(&sig, &g, o, |r| disc.aspect(r), omega_f, reps[0].t_start);
        let b = &reps[0].bodies[0][k];
        let scale = rows.iter().fold(0.0f64, |a, &x| a.max(x.abs()));
        let drow = b
            .torque_rows
            .iter()
            .zip(&rows)
            .fold(0.0f64, |a, (x, y)| a.max((x - y).abs()))
            / scale;
        let dt = rel(b.torque, tq);
        let dp = rel(b.power, pw);
        println!(
            "torque {precision:?} body {}: GPU τ = {:.10e}, CPU τ = {tq:.10e} (rel {dt:.2e}); \
             P GPU {:.10e} CPU {pw:.10e} (rel {dp:.2e}); rows max|Δ|/max|row| = {drow:.2e}",
            o.name, b.torque, b.power
        );
        worst = (worst.0.max(dt).max(dp), worst.1.max(drow));
    }
    println!(
        "torque reduction {precision:?}: worst total {:.2e} (tol {tol_total:.0e}), rows {:.2e} \
         (tol {tol_rows:.0e}); {:.1} s",
        worst.0,
        worst.1,
        t0.elapsed().as_secs_f64()
    );
    assert!(
        worst.0 < tol_total,
        "total torque/power off by {:.2e}",
        worst.0
    );
    assert!(worst.1 < tol_rows, "torque rows off by {:.2e}", worst.1);
}

#[test]
fn gpu_torque_matches_cpu_reference_f32() {
    let _g = gpu_lock();
    torque_reduction(Precision::F32, 2e-5, 1e-4);
}

#[test]
fn gpu_torque_matches_cpu_reference_f64() {
    let _g = gpu_lock();
    assert!(gpu().has_f64(), "adapter has no SHADER_F64");
    torque_reduction(Precision::F64, 1e-10, 1e-10);
}

// ---------------------------------------------------------------------------------
// 6. Batch independence, 7. determinism
// ---------------------------------------------------------------------------------

fn small(name: &str) -> Config {
    let mut c = preset(name);
    c.grid.nr = 48;
    c.grid.nphi = 80;
    c.numerics.fixed_dt = Some(0.005);
    c
}

/// Everything a run reports and ends with, as bits.
fn fingerprint(reps: &[IntervalReport], e: &Ensemble, b: usize) -> (Vec<u64>, Vec<u64>) {
    let mut t = Vec::new();
    for r in reps {
        t.push(r.t_start.to_bits());
        t.push(r.dt.to_bits());
        for f in &r.bodies[b] {
            for x in [f.torque, f.power, f.torque_dt, f.power_dt] {
                t.push(x.to_bits());
            }
            t.extend(
                f.torque_rows
                    .iter()
                    .chain(&f.torque_dt_rows)
                    .map(|x| x.to_bits()),
            );
        }
    }
    let cons = e.download_cons();
    let nm = e.members.len();
    let plane = cons.len() / 5;
    let per = plane / nm;
    let mut s = Vec::new();
    for p in 0..5 {
        s.extend(
            cons[p * plane + b * per..p * plane + (b + 1) * per]
                .iter()
                .map(|x| x.to_bits()),
        );
    }
    (t, s)
}

/// Members [pair, B alone, A alone + passive] in one ensemble (fixed dt) vs each alone
/// with the same dt: members share nothing but the clock, so every member's torque
/// series and final state must be identical bit for bit (tolerance 0: the kernels sum
/// in a fixed order that does not depend on the number of members or bodies).
#[test]
fn ensemble_members_are_independent() {
    let _g = gpu_lock();
    let t0 = Instant::now();
    let names = [
        "paper-2to1-small",
        "paper-single-inner-small",
        "paper-single-outer-small",
    ];
    let cfgs: Vec<Config> = names.iter().map(|n| small(n)).collect();
    let n = intervals(&cfgs[0], 1.0);
    let mut batch = ensemble(cfgs.clone());
    let reps = advance(&mut batch, n);
    for (b, c) in cfgs.iter().enumerate() {
        let mut alone = ensemble(vec![c.clone()]);
        let reps1 = advance(&mut alone, n);
        let (ta, sa) = fingerprint(&reps, &batch, b);
        let (tb, sb) = fingerprint(&reps1, &alone, 0);
        let dt = ta.iter().zip(&tb).filter(|(x, y)| x != y).count();
        let ds = sa.iter().zip(&sb).filter(|(x, y)| x != y).count();
        let dmax = reps
            .iter()
            .zip(&reps1)
            .flat_map(|(r, q)| {
                r.bodies[b]
                    .iter()
                    .zip(&q.bodies[0])
                    .map(|(x, y)| rel(x.torque_dt, y.torque_dt))
            })
            .fold(0.0f64, f64::max);
        println!(
            "batch independence {}: {} torque values, {dt} differ (max rel Δ∫τdt {dmax:.2e}); \
             {} state values, {ds} differ (tol 0)",
            names[b],
            ta.len(),
            sa.len()
        );
        assert_eq!(ta.len(), tb.len());
        assert_eq!(
            (dt, ds),
            (0, 0),
            "member {} differs from its run alone",
            names[b]
        );
    }
    println!("batch independence: {:.1} s", t0.elapsed().as_secs_f64());
}

/// The same run twice (CFL timestep, so the lagged dt control is exercised too):
/// identical bits in every reported number and in the final state (tolerance 0).
#[test]
fn runs_are_deterministic() {
    let _g = gpu_lock();
    let t0 = Instant::now();
    let mut c = small("demo");
    c.numerics.fixed_dt = None;
    let n = intervals(&c, 1.0);
    let mut prints = Vec::new();
    for _ in 0..2 {
        let mut e = ensemble(vec![c.clone()]);
        let reps = advance(&mut e, n);
        prints.push((fingerprint(&reps, &e, 0), e.steps));
    }
    let same_t = prints[0].0 .0 == prints[1].0 .0;
    let same_s = prints[0].0 .1 == prints[1].0 .1;
    println!(
        "determinism: {} steps; torques identical: {same_t}, state identical: {same_s}; {:.1} s",
        prints[0].1,
        t0.elapsed().as_secs_f64()
    );
    assert!(same_t && same_s && prints[0].1 == prints[1].1);
}

// ---------------------------------------------------------------------------------
// 8. The torque on a planet: FARGO3D and linear theory
// ---------------------------------------------------------------------------------

/// The 2D linear torque on a low-mass planet on a circular orbit in a locally isothermal
/// disc, Σ ∝ r^-α, T ∝ r^-β, softening b = ε/H, in units of Γ0 = (q/h)² Σ_p r_p⁴ Ω_p²:
/// Paardekooper, Baruteau, Crida & Kley (2010, MNRAS 401, 1950), Lindblad torque
/// (their fit to linear calculations) −(2.5 + 1.7β − 0.1α)(0.4/b)^0.71 plus the linear
/// corotation torque 0.7(3/2 − α)(0.4/b)^1.26 + ξ[2.2(0.4/b)^0.71 − 1.4(0.4/b)^1.26]/γ
/// with γ = 1 and ξ = β for a locally isothermal disc; in total
///   Γ/Γ0 = −(2.5 − 0.5β − 0.1α)(0.4/b)^0.71 + [0.7(3/2 − α) − 1.4β](0.4/b)^1.26.
/// NOTE: the search tool returned only the paper's abstract, not its equations; the
/// coefficients here are from the literature as recalled (the same fits appear in
/// Paardekooper, Baruteau & Kley 2011, eqs. 3, 5, 7, at b = 0.4), not checked against
/// the paper's text in this session.
fn paardekooper2010_linear_torque(alpha: f64, beta: f64, b: f64) -> f64 {
    let s = 0.4 / b;
    -(2.5 - 0.5 * beta - 0.1 * alpha) * s.powf(0.71)
        + (0.7 * (1.5 - alpha) - 1.4 * beta) * s.powf(1.26)
}

/// Validation tier: the `circular-planet` preset (FARGO3D's reference case, 192×320,
/// the grid corotating with P) for `HP_ORBITS` (default 4) orbits, the mean over the
/// last 2 against FARGO3D's settled torque (−2.496e-7 over orbits [15, 25]) within 10%
/// and against the linear torque of PBCK10 within 20%. Four orbits suffice: the
/// per-orbit torque (`HP_ORBITS=12`, the default spectral shift: −2.34, −2.29, −2.50,
/// −2.63, −2.65, −2.62, −2.60, −2.61, −2.60, −2.60, −2.59, −2.59 e-7; with PPM
/// −2.22, −2.19, −2.36, −2.46, −2.48, −2.47, −2.46, −2.45, −2.44, −2.42, −2.43,
/// −2.42 e-7) is within 3% of its settled value from orbit 3 on, and the 25 orbits of
/// the reference run would take about eight minutes here (12 took 219 s). Linear
/// theory: PBCK10 for α = 0.5, β = 1 (flat h: T ∝ r^-1), b = 0.6 gives Γ/Γ0 = −1.88,
/// i.e. −2.26e-7 per unit planet mass; FARGO3D itself is 10% from it. Tolerance 20%: the fit's own accuracy (~5–10%
/// against linear calculations), the horseshoe region this grid does not resolve (the
/// corotation part, 22% of the total) and the short time.
#[test]
#[ignore = "validation tier: cargo test --release -- --ignored"]
fn planet_torque_matches_fargo3d_and_linear_theory() {
    let _g = gpu_lock();
    let t0 = Instant::now();
    let c = preset("circular-planet");
    let orbits: f64 = std::env::var("HP_ORBITS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(4.0);
    let mut e = ensemble(vec![c.clone()]);
    let spo = c.run.torque_samples_per_orbit as usize;
    let reps = advance(&mut e, intervals(&c, orbits));
    let wall = t0.elapsed().as_secs_f64();
    for (o, chunk) in reps.chunks(spo).enumerate() {
        let num: f64 = chunk.iter().map(|r| r.bodies[0][0].torque_dt).sum();
        let den: f64 = chunk.iter().map(|r| r.t_end - r.t_start).sum();
        println!("  orbit {o}–{}: mean torque {:.4e}", o + 1, num / den);
    }
    let last = &reps[reps.len() - 2 * spo..];
    let mean = last.iter().map(|r| r.bodies[0][0].torque_dt).sum::<f64>()
        / last.iter().map(|r| r.t_end - r.t_start).sum::<f64>();
    let fargo = FARGO3D.p_circular_settled;
    measured::check(
        &format!(
            "P circular-planet 192x320, orbits [{}, {orbits}]",
            orbits - 2.0
        ),
        mean,
    );
    let disc = &e.members[0].disc;
    let (q, h, a) = (c.planets[0].mass, disc.aspect(1.0), 1.0f64);
    let gamma0 = (q / h).powi(2) * disc.sigma(a) * a.powi(4) * Disc::omega_k(a).powi(2) / q;
    let lin = paardekooper2010_linear_torque(
        disc.slope,
        1.0 - 2.0 * disc.flaring,
        c.planets[0].softening,
    ) * gamma0;
    println!(
        "planet torque 192x320, {orbits} orbits, {} steps ({:.0} per orbit), {wall:.0} s: mean over \
         the last 2 orbits = {mean:.4e} = {:.3} Γ0; FARGO3D {fargo:.4e}: ratio {:.3} (tol ±10%); \
         PBCK10 linear {lin:.4e} ({:.3} Γ0): ratio {:.3} (tol ±20%)",
        e.steps,
        e.steps as f64 / orbits,
        mean / gamma0,
        mean / fargo,
        lin / gamma0,
        mean / lin
    );
    assert!(
        (mean / fargo - 1.0).abs() < 0.10,
        "torque {mean:.4e} vs FARGO3D {fargo:.4e}"
    );
    assert!(
        (mean / lin - 1.0).abs() < 0.20,
        "torque {mean:.4e} vs PBCK10 {lin:.4e}"
    );
}
