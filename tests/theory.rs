//! Command-level tests of `lindblad theory`: the built binary on temporary configs of
//! the paper's pairs (Sec. 3), checking theory.json against the paper and exit codes.

mod common;

use common::{bin, fresh_dir, json};
use std::path::PathBuf;

/// A new, empty folder for `name`'s files.
fn tmp(name: &str) -> PathBuf {
    let d = fresh_dir(name);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// The paper's Sec. 3 configuration: B inner (μ = 1e-5, a = 1), A outer at `ratio`.
fn paper_config(dir: &std::path::Path, e_b: f64, ratio: f64) -> PathBuf {
    let text = format!(
        r#"
[disc]
aspect_ratio = 0.05
flaring_index = 0.0
sigma0 = 3.0e-5
sigma_slope = 0.5
alpha = 0.01

[[planet]]
name = "A"
mass = 3.0e-5
period_ratio = {ratio}
relative_to = "B"
e = 0.001

[[planet]]
name = "B"
mass = 1.0e-5
a = 1.0
e = {e_b}
"#
    );
    let p = dir.join("pair.toml");
    std::fs::write(&p, text).unwrap();
    p
}

fn run(args: &[&str]) -> (i32, String) {
    let out = bin().args(args).output().expect("binary runs");
    let text =
        String::from_utf8_lossy(&out.stdout).to_string() + &String::from_utf8_lossy(&out.stderr);
    (out.status.code().unwrap_or(-1), text)
}

fn theory(cfg: &std::path::Path, out: &std::path::Path, extra: &[&str]) -> serde_json::Value {
    let mut args = vec![
        "theory",
        "--config",
        cfg.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    let (code, text) = run(&args);
    assert_eq!(code, 0, "{text}");
    json(&out.join("theory.json"))
}

#[test]
fn two_to_one_pair_gives_the_papers_numbers() {
    let d = tmp("21");
    let cfg = paper_config(&d, 0.1, 2.0);
    let out = d.join("out");
    let j = theory(&cfg, &out, &[]);
    // m inferred from the period ratio 2 (and A, listed first, found as the outer one).
    assert_eq!(j["m"], 2);
    assert_eq!(j["outer_A"]["name"], "A");
    // Ψ_{A,2,2} = −2.4 G M_A/r_A (paper, 2 digits).
    let psi = j["psi_A_mm"].as_f64().unwrap();
    assert!((psi + 2.4).abs() < 0.05, "{psi}");
    // ξ = m h = 0.1.
    assert!((j["xi"].as_f64().unwrap() - 0.1).abs() < 1e-12);
    // β/α = 3(m−1)/(2πσ a_B²) = 15915 for σ = 3e-5 (Sec. 2.2), to O(μ, r_L − a_B).
    let ba = j["beta_over_alpha"].as_f64().unwrap();
    assert!((ba / 15915.5 - 1.0).abs() < 1e-3, "{ba}");
    // The disc is non-self-gravitating here (β^{1/3} = 10.6 ≪ √(β/α) = 126), so W is
    // within 1% of its no-self-gravity limit (the α/2 correction is 0.3%).
    let w = &j["W"];
    let (wr, wi) = (
        w["numerical"]["re"].as_f64().unwrap(),
        w["numerical"]["im"].as_f64().unwrap(),
    );
    let (lr, li) = (
        w["limit_no_self_gravity"]["re"].as_f64().unwrap(),
        w["limit_no_self_gravity"]["im"].as_f64().unwrap(),
    );
    assert!(((wr - lr).hypot(wi - li)) < 0.01 * lr.hypot(li));
    // Every torque block follows the one convention.
    for k in [
        "T_B_in_vertical_average",
        "T_B_softened",
        "T_B_in_vertical_average_per_mass",
        "T_B_softened_per_mass",
    ] {
        let a = j[k]["amplitude"].as_f64().unwrap();
        let p = j[k]["phase"].as_f64().unwrap();
        assert!(
            a > 0.0 && p > -std::f64::consts::PI && p <= std::f64::consts::PI,
            "{k}"
        );
    }
    // Per mass = total / μ_B.
    let a = j["T_B_softened"]["amplitude"].as_f64().unwrap();
    let am = j["T_B_softened_per_mass"]["amplitude"].as_f64().unwrap();
    assert!((am * 1e-5 / a - 1.0).abs() < 1e-12);
    // The paper's simulation gives |τ_int| ≈ 2.9e-8 per unit mass (Sec. 3); linear
    // theory is not expected to match it closely, but must be within 2 orders.
    assert!(
        am > 2.9e-10 && am < 2.9e-6,
        "softened per-mass amplitude {am}"
    );
    assert!(j["tau_0"].as_f64().unwrap() > 0.0);
    for f in [
        "torque_density.csv",
        "theory_torque_density.png",
        "theory_tau_int_Q.png",
    ] {
        assert!(out.join(f).is_file(), "{f}");
    }
}

#[test]
fn three_to_two_pair_and_explicit_m() {
    let d = tmp("32");
    let cfg = paper_config(&d, 0.1, 1.5);
    let j = theory(&cfg, &d.join("out"), &["--m", "3"]);
    assert_eq!(j["m"], 3);
    // ξ = 3h.
    assert!((j["xi"].as_f64().unwrap() - 0.15).abs() < 1e-12);
    // β/α = 3·2/(2πσ) = 31831.
    let ba = j["beta_over_alpha"].as_f64().unwrap();
    assert!((ba / 31831.0 - 1.0).abs() < 1e-3, "{ba}");
}

#[test]
fn inconsistent_m_is_an_input_error_and_writes_nothing() {
    let d = tmp("badm");
    let cfg = paper_config(&d, 0.1, 2.0);
    let out = d.join("out");
    let (code, text) = run(&[
        "theory",
        "--config",
        cfg.to_str().unwrap(),
        "--m",
        "3",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 2, "{text}");
    assert!(text.contains("--m"), "{text}");
    assert!(!out.exists(), "nothing may be written on bad input");
    // Off resonance (a_A = 1.7, the paper's null test) there is no m to infer.
    let cfg = paper_config(&d, 0.1, 1.7f64.powf(1.5));
    let (code, _) = run(&[
        "theory",
        "--config",
        cfg.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 2);
    assert!(!out.exists());
}

#[test]
fn a_single_planet_is_not_a_pair() {
    let d = tmp("single");
    let p = d.join("one.toml");
    std::fs::write(
        &p,
        "[[planet]]\nname = \"B\"\nmass = 1e-5\na = 1.0\ne = 0.1\n",
    )
    .unwrap();
    let out = d.join("out");
    let (code, text) = run(&[
        "theory",
        "--config",
        p.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 2, "{text}");
    assert!(!out.exists());
}
