//! Command-level tests of `lindblad evolve`, `evolve-map`: the paper's stated
//! outcomes of Secs. 4–5, each with the tolerance justified next to it. Where
//! the equations disagree with the paper's words, the assertion is on what the
//! equations give and the comment quotes both (see docs/dynamics.md).

mod common;

use common::{bin, fresh_dir, input_error, json, lindblad, num, ok, s};
use serde_json::Value;

fn evolve(preset: &str, sets: &[&str]) -> Value {
    let out = fresh_dir(preset);
    let mut c = bin();
    c.args(["evolve", "--preset", preset, "--no-plots", "--out"])
        .arg(&out);
    for s in sets {
        c.args(["--set", s]);
    }
    let o = c.output().unwrap();
    ok(&o);
    let s = json(&out.join("summary.json"));
    assert!(out.join("timeseries.csv").exists());
    let _ = std::fs::remove_dir_all(&out);
    s
}

/// Fig. array2, τ_e = τ_n/200. Paper: fixed point, e ≈ 0.03, period ratio offset
/// ≈ 0.005. Equations: e = sqrt(τ_e/(6τ_n)) = 0.02887 and n/n' = 2.00518 (the
/// closed form of Sec. 4.2). Tolerance 2e-4 on each: residual oscillations decay
/// as exp(−t/τ_e) and are < 1e-6 after 25 τ_e, so the bound is the paper's
/// rounding (0.005 ± 0.0005, 0.03 ± 0.002 would also pass).
#[test]
fn array2_200_fixed_point() {
    let s = evolve("fig-array2-200", &[]);
    assert_eq!(s["state"], "fixed-point");
    assert!(
        (num(&s, "e_mean") - 0.028868).abs() < 2e-4,
        "{}",
        s["e_mean"]
    );
    assert!((num(&s, "period_ratio_mean") - 2.00518).abs() < 2e-4);
    assert!((num(&s, "period_ratio_offset") - 0.005).abs() < 5e-4);
    let fp = &s["predictions"]["fixed_point"];
    assert!((fp["e"].as_f64().unwrap() - num(&s, "e_final")).abs() < 1e-5);
}

/// Fig. array2, τ_e = τ_n/50. Paper: leaves the resonance within ∼τ_e and the
/// period ratio then changes monotonically. Equations: escaped; at n't = 5e4 the
/// period ratio is far below 2 (migration at τ_n alone gives 2·e^{-0.4}… ≈ 1.4).
#[test]
fn array2_50_escapes() {
    let s = evolve("fig-array2-50", &[]);
    assert_eq!(s["state"], "escaped");
    assert!(num(&s, "period_ratio_final") < 1.9);
    assert!(num(&s, "period_ratio_drift") < -0.01);
}

/// Fig. array2, τ_e = τ_n/100. Paper: finite-amplitude libration, e and the
/// period ratio oscillate about fixed values. Equations: the same oscillation
/// (no drift: |drift| < 2e-3 = the escape threshold; amplitude: e_max − e_min >
/// e_mean), but the cycle encloses e = 0 so Q wraps: state `circulation` by our
/// rules. Mean period ratio 2.0044 ± 1e-3 (the window covers > 10 cycles).
#[test]
fn array2_100_finite_amplitude_cycle() {
    let s = evolve("fig-array2-100", &[]);
    assert_eq!(s["state"], "circulation");
    assert!(num(&s, "period_ratio_drift").abs() < 2e-3);
    assert!(num(&s, "e_max") - num(&s, "e_min") > num(&s, "e_mean"));
    assert!((num(&s, "period_ratio_mean") - 2.0044).abs() < 1e-3);
}

/// Fig. pr1 (no τ0): paper ≈ 0.3% relative offset. Equations: 0.22%; the
/// assertion keeps 0.22% ± 0.03% (window of 1.8e4 yr ≫ the cycle, changing the
/// unstated initial state or t_end moves it by < 0.01%), and checks the paper's
/// point: far below the 1–2% of Kepler pairs.
#[test]
fn pr1_small_offset() {
    let s = evolve("fig-pr1", &[]);
    let x = num(&s, "period_ratio_offset_relative");
    assert!((x - 0.0022).abs() < 3e-4, "{x}");
    assert!(x < 0.005);
    assert!(num(&s, "period_ratio_drift").abs() < 1e-3);
}

/// Fig. pr2, τ0 = −τ_nA/30: paper ≈ 1.5% relative offset (e_B ∼ 0.03).
/// Equations: 1.46%, e_B = 0.031. Tolerance ±0.1% (the paper's two significant
/// digits). The Sec. 5 formula with the measured e_B agrees to 15% (it drops
/// O(δe/e) terms). τ0 = −τ_nA/20 gives a smaller offset (1.0%), as in the figure.
#[test]
fn pr2_offsets() {
    let s = evolve("fig-pr2-30", &[]);
    let x = num(&s, "period_ratio_offset_relative");
    assert!((x - 0.015).abs() < 1e-3, "{x}");
    assert!((num(&s, "e_mean") - 0.03).abs() < 0.005);
    let pred = s["predictions"]["sec5_offset_formula"]["period_ratio_offset_relative"]
        .as_f64()
        .unwrap();
    assert!((pred / x - 1.0).abs() < 0.15, "formula {pred} vs run {x}");
    let s20 = evolve("fig-pr2-20", &[]);
    let x20 = num(&s20, "period_ratio_offset_relative");
    assert!(x20 < x && x20 > 0.005, "{x20}");
}

/// Fig. array4 without τ0: escape below τ_n/τ_e ≈ 70, fixed point above ≈ 180
/// (paper). Equations: boundaries at 65–70 and 175–180. Points straddling each
/// boundary by ±5 must land on the right side; τ0 = +τ_n/10 locks everything.
#[test]
fn array4_boundaries_via_map() {
    let out = fresh_dir("map");
    let o = bin()
        .args([
            "evolve-map",
            "--preset",
            "fig-array4",
            "--vary",
            "tau_n_over_tau_e=60,75,170,185",
            "--vary",
            "tau_0_over_tau_n=inf,0.1",
            "--out",
        ])
        .arg(&out)
        .output()
        .unwrap();
    ok(&o);
    let m = json(&out.join("map.json"));
    let t = m["table"].as_array().unwrap();
    let states: Vec<&str> = t.iter().map(|r| r["state"].as_str().unwrap()).collect();
    assert_eq!(states[0], "escaped");
    assert!(states[1] != "escaped" && states[1] != "fixed-point");
    assert!(states[2] != "escaped" && states[2] != "fixed-point");
    assert_eq!(states[3], "fixed-point");
    assert!(
        states[4..].iter().all(|s| *s == "fixed-point"),
        "{states:?}"
    );
    assert!(out.join("map.png").exists() && out.join("map.csv").exists());
    let _ = std::fs::remove_dir_all(&out);
}

/// The budget: 100 evolutions (n't = 5e4 each) in under a minute on
/// 2 cores; we demand 30 s to leave room for a loaded machine.
#[test]
fn evolve_map_100_points_is_fast() {
    let out = fresh_dir("map100");
    let t = std::time::Instant::now();
    let o = bin()
        .args([
            "evolve-map",
            "--preset",
            "fig-array4",
            "--vary",
            "tau_n_over_tau_e=20:300:100",
            "--out",
        ])
        .arg(&out)
        .output()
        .unwrap();
    ok(&o);
    let wall = t.elapsed().as_secs_f64();
    assert!(wall < 30.0, "{wall} s");
    let csv = std::fs::read_to_string(out.join("map.csv")).unwrap();
    assert_eq!(csv.lines().count(), 101);
    let _ = std::fs::remove_dir_all(&out);
}

/// Bad input exits with code 2, names the field, and writes nothing.
#[test]
fn bad_input_exit_2_nothing_written() {
    for args in [
        vec![
            "evolve",
            "--preset",
            "fig-array2-100",
            "--set",
            "initial.e=-1",
        ],
        vec!["evolve", "--preset", "nope"],
        vec!["evolve", "--model", "single", "--set", "tau_n_over_tau_e=0"],
        vec!["evolve", "--model", "pair", "--preset", "fig-array2-50"],
        vec![
            "evolve-map",
            "--preset",
            "fig-array4",
            "--vary",
            "tau_n_over_tau_e=1:2",
        ],
        vec![
            "evolve-map",
            "--preset",
            "fig-array4",
            "--vary",
            "tau_n_over_tau_e=-5,10",
        ],
    ] {
        let out = fresh_dir("bad");
        let o = bin().args(&args).arg("--out").arg(&out).output().unwrap();
        assert_eq!(
            o.status.code(),
            Some(2),
            "{args:?}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        assert!(!out.exists(), "{args:?} wrote output");
    }
}

/// `evolve` writes the CSV columns, the plots and the summary keys the issue lists.
#[test]
fn evolve_writes_everything() {
    let out = fresh_dir("full");
    let o = bin()
        .args([
            "evolve",
            "--model",
            "pair",
            "--set",
            "run.t_end=2e4",
            "--out",
        ])
        .arg(&out)
        .output()
        .unwrap();
    ok(&o);
    for f in [
        "timeseries.csv",
        "summary.json",
        "e.png",
        "period_ratio.png",
        "q.png",
        "phase.png",
    ] {
        assert!(out.join(f).exists(), "{f}");
    }
    let head = std::fs::read_to_string(out.join("timeseries.csv")).unwrap();
    assert!(head.starts_with("t,n_a,n_b,e_a,e_b,phi_a,phi_b,varpi_a,varpi_b,period_ratio"));
    let s = json(&out.join("summary.json"));
    for k in [
        "e_final",
        "e_mean",
        "period_ratio_mean",
        "period_ratio_offset",
        "period_ratio_offset_relative",
        "averaged_over",
        "state",
        "time_unit",
    ] {
        assert!(!s[k].is_null(), "{k}");
    }
    let _ = std::fs::remove_dir_all(&out);
}

/// `figures --only P` writes preset P's evolution (series, summary, plots) into its own
/// folder; an unknown preset exits 2 naming the allowed ones and writes nothing.
#[test]
fn figures_writes_each_preset_and_refuses_an_unknown_one() {
    let out = fresh_dir("figures");
    ok(&lindblad(&[
        "figures",
        "--only",
        "fig-array2-200",
        "--out",
        s(&out),
    ]));
    let d = out.join("fig-array2-200");
    for f in [
        "summary.json",
        "timeseries.csv",
        "e.png",
        "period_ratio.png",
    ] {
        assert!(d.join(f).is_file(), "no {f} in {}", d.display());
    }
    assert_eq!(json(&d.join("summary.json"))["state"], "fixed-point");
    let bad = fresh_dir("figures-bad");
    input_error(
        &lindblad(&["figures", "--only", "fig-nope", "--out", s(&bad)]),
        &["--only", "fig-nope", "fig-array2-200"],
    );
    assert!(!bad.exists());
    let _ = std::fs::remove_dir_all(&out);
}
