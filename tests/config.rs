//! The configuration layer: presets, overrides, shorthands, validation, round trip.
mod common;

use common::preset;
use lindblad::config::{
    apply_override, apply_shorthands, preset_names, preset_text, Config, ConfigArgs, Precision,
    Shorthands, Viscosity,
};

fn args(preset: &str, set: &[&str]) -> ConfigArgs {
    ConfigArgs {
        preset: Some(preset.into()),
        set: set.iter().map(|s| s.to_string()).collect(),
        ..ConfigArgs::default()
    }
}

/// The error message of resolving `preset` with `set`.
fn err(preset: &str, set: &[&str]) -> String {
    match args(preset, set).resolve() {
        Ok(_) => panic!("{set:?} was accepted"),
        Err(e) => {
            assert_eq!(e.exit_code(), 2, "{e}");
            e.to_string()
        }
    }
}

fn a_pair() -> f64 {
    2f64.powf(2.0 / 3.0) * ((1.0 + 3e-5) / (1.0 + 1e-5f64)).cbrt()
}

#[test]
fn every_preset_parses_and_validates() {
    let names = preset_names();
    assert!(names.len() >= 20, "{names:?}");
    for n in names {
        let c = preset(n);
        assert!(!c.planets.is_empty(), "{n}");
        assert!(c.run.window.is_some(), "{n}: explicit window");
    }
}

#[test]
fn expected_presets_exist() {
    for base in [
        "paper-2to1",
        "paper-2to1-apocentre",
        "paper-2to1-e003",
        "paper-2to1-mA6e-5",
        "paper-3to2",
        "paper-3to2-e003",
        "paper-nonres",
        "paper-single-inner",
        "paper-single-outer",
    ] {
        preset(base);
        preset(&format!("{base}-small"));
    }
    preset("circular-planet");
    preset("demo");
}

#[test]
fn demo_integers_deserialize_as_floats() {
    let c = preset("demo");
    assert_eq!(c.run.orbits, 20.0);
    assert_eq!(c.run.window, Some([10.0, 20.0]));
}

#[test]
fn paper_2to1_contents() {
    let c = preset("paper-2to1");
    assert_eq!((c.grid.nr, c.grid.nphi), (384, 640));
    assert_eq!((c.grid.r_min, c.grid.r_max), (0.2, 4.0));
    assert_eq!(c.disc.aspect_ratio, 0.05);
    assert_eq!(c.disc.sigma0, 3e-5);
    assert_eq!(c.disc.sigma_slope, 0.5);
    assert_eq!(c.viscosity(), Viscosity::Alpha(0.01));
    let names: Vec<&str> = c.planets.iter().map(|p| p.name.as_str()).collect();
    assert_eq!(names, ["B", "A"]);
    let (b, a) = (&c.planets[0], &c.planets[1]);
    assert_eq!(
        (b.mass, b.a, b.e, b.varpi, b.lambda0),
        (1e-5, Some(1.0), 0.1, 0.0, 0.0)
    );
    assert_eq!((a.mass, a.e, a.period_ratio), (3e-5, 0.001, Some(2.0)));
    assert_eq!(a.relative_to.as_deref(), Some("B"));
    assert_eq!(c.run.orbits, 1050.0);
    assert_eq!(c.run.output_every, 10.0);
    assert_eq!(c.run.window, Some([950.0, 1050.0]));
    let axes = c.planet_semi_major_axes().unwrap();
    assert_eq!(axes[0], 1.0);
    assert!((axes[1] - a_pair()).abs() < 1e-14, "{}", axes[1]);
    // n_B = 2 n_A exactly.
    let n = |mu: f64, a: f64| ((1.0 + mu) / a.powi(3)).sqrt();
    assert!((n(1e-5, axes[0]) / n(3e-5, axes[1]) - 2.0).abs() < 1e-14);
}

#[test]
fn paper_variants() {
    let ap = preset("paper-2to1-apocentre");
    for p in &ap.planets {
        assert_eq!(
            (p.varpi, p.lambda0),
            (std::f64::consts::PI, 0.0),
            "{}",
            p.name
        );
    }
    assert_eq!(preset("paper-2to1-e003").planets[0].e, 0.03);
    assert_eq!(preset("paper-2to1-mA6e-5").planets[1].mass, 6e-5);
    let c = preset("paper-3to2");
    assert_eq!(c.planets[1].period_ratio, Some(1.5));
    assert_eq!(c.planets[0].e, 0.1);
    assert_eq!(preset("paper-3to2-e003").planets[0].e, 0.03);
    let nr = preset("paper-nonres");
    assert_eq!(nr.planets[1].a, Some(1.7));
    assert_eq!(nr.run.window, Some([950.0, 1050.0]));
    let si = preset("paper-single-inner");
    assert_eq!(si.planets.len(), 1);
    assert_eq!((si.planets[0].name.as_str(), si.planets[0].e), ("B", 0.1));
}

#[test]
fn single_outer_matches_the_pair() {
    let c = preset("paper-single-outer");
    assert_eq!(c.planets.len(), 1);
    let a = &c.planets[0];
    assert_eq!(a.name, "A");
    assert!((a.a.unwrap() - a_pair()).abs() < 1e-14);
    // ... and equal to what the pair resolves, bit for bit.
    let pair = preset("paper-2to1").planet_semi_major_axes().unwrap()[1];
    assert_eq!(a.a.unwrap(), pair);
    let p = &c.passives[0];
    assert_eq!(p.name, "B_passive");
    assert_eq!(p.shadow, None);
    assert_eq!(
        (p.a, p.e, p.varpi, p.lambda0, p.mu),
        (Some(1.0), 0.1, 0.0, 0.0, Some(1e-5))
    );
}

#[test]
fn small_variants_and_whole_common_periods() {
    for n in preset_names() {
        let c = preset(n);
        let [t0, t1] = c.run.window.unwrap();
        if n.ends_with("-small") {
            assert_eq!((c.grid.nr, c.grid.nphi), (96, 160), "{n}");
            assert_eq!((c.run.orbits, c.run.output_every), (26.0, 2.0), "{n}");
            assert_eq!(t1, 26.0, "{n}");
        }
        if n.starts_with("paper-3to2") {
            assert_eq!((t1 - t0) % 3.0, 0.0, "{n}: window {t0}..{t1}");
        } else if n.starts_with("paper-2to1") {
            assert_eq!((t1 - t0) % 2.0, 0.0, "{n}: window {t0}..{t1}");
        }
    }
    assert_eq!(preset("paper-3to2-small").run.window, Some([14.0, 26.0]));
    assert_eq!(preset("paper-2to1-small").run.window, Some([12.0, 26.0]));
}

#[test]
fn circular_planet_reference_case() {
    let c = preset("circular-planet");
    assert_eq!(
        (c.grid.nr, c.grid.nphi, c.grid.r_min, c.grid.r_max),
        (192, 320, 0.2, 4.0)
    );
    assert_eq!(c.planets.len(), 1);
    let p = &c.planets[0];
    assert_eq!((p.mass, p.a, p.e, p.softening), (1e-5, Some(1.0), 0.0, 0.6));
    assert_eq!((c.run.orbits, c.run.output_every), (25.0, 5.0));
    assert_eq!(c.run.window, Some([15.0, 25.0]));
    assert_eq!(c.run.torque_samples_per_orbit, 20);
    assert_eq!(
        (c.numerics.cfl, c.numerics.artificial_viscosity),
        (0.44, 1.41)
    );
    assert!(c.numerics.orbital_advection && c.damping.enabled);
    assert_eq!((c.damping.zone, c.damping.tau), (1.15, 0.3));
}

#[test]
fn default_without_preset_or_file_is_demo() {
    assert_eq!(ConfigArgs::default().resolve().unwrap(), preset("demo"));
}

#[test]
fn unknown_preset_lists_names() {
    let e = err("nope", &[]);
    assert!(
        e.contains("`--preset` = nope") && e.contains("paper-2to1"),
        "{e}"
    );
}

// ---- overrides ----

#[test]
fn override_by_name_and_index() {
    let c = args("paper-2to1", &["planet.B.e=0.03", "planet.1.mass=6e-5"])
        .resolve()
        .unwrap();
    assert_eq!(c.planets[0].e, 0.03);
    assert_eq!(c.planets[1].mass, 6e-5);
    let c = args(
        "paper-single-outer",
        &["passive.B_passive.e=0.05", "passive.0.mu=2e-5"],
    )
    .resolve()
    .unwrap();
    assert_eq!((c.passives[0].e, c.passives[0].mu), (0.05, Some(2e-5)));
}

#[test]
fn override_int_float_coercion() {
    let c = args(
        "demo",
        &[
            "run.orbits=5",
            "disc.sigma0=3e-5",
            "grid.nr=384",
            "run.output_every=1",
            "run.window=[2,5]",
        ],
    )
    .resolve()
    .unwrap();
    assert_eq!(c.run.orbits, 5.0);
    assert_eq!(c.disc.sigma0, 3e-5);
    assert_eq!(c.grid.nr, 384);
    assert_eq!(c.run.window, Some([2.0, 5.0]));
    let c = args("demo", &["grid.nr=128.0"]).resolve().unwrap();
    assert_eq!(c.grid.nr, 128);
    // A field absent from the tree.
    let c = args("demo", &["numerics.fixed_dt=1"]).resolve().unwrap();
    assert_eq!(c.numerics.fixed_dt, Some(1.0));
}

#[test]
fn override_strings_and_bools() {
    let c = args(
        "demo",
        &[
            "numerics.precision=f64",
            "numerics.boundary=\"closed\"",
            "output.frames=false",
        ],
    )
    .resolve()
    .unwrap();
    assert_eq!(c.numerics.precision, Precision::F64);
    assert_eq!(c.numerics.boundary, lindblad::config::Boundary::Closed);
    assert!(!c.output.frames);
    let c = args("demo", &["planet.B.name=C", "planet.A.relative_to=C"])
        .resolve()
        .unwrap();
    assert_eq!(c.planets[0].name, "C");
}

#[test]
fn override_nu_instead_of_alpha() {
    // The demo has no [disc] table: naming nu alone unsets the default alpha.
    let c = args("demo", &["disc.nu=1e-5"]).resolve().unwrap();
    assert_eq!(c.viscosity(), Viscosity::Constant(1e-5));
    assert_eq!(c.disc.alpha, None);
    // Setting one replaces the other, in the order given.
    let c = args("paper-2to1", &["disc.alpha=0.02", "disc.nu=1e-5"])
        .resolve()
        .unwrap();
    assert_eq!((c.disc.alpha, c.disc.nu), (None, Some(1e-5)));
    let c = args("demo", &["disc.nu=1e-5", "disc.alpha=0.003"])
        .resolve()
        .unwrap();
    assert_eq!((c.disc.alpha, c.disc.nu), (Some(0.003), None));
    // A file that gives both is an error naming both.
    let e = Config::from_toml_str("[disc]\nalpha = 0.01\nnu = 1e-5\n", "file").unwrap_err();
    let e = e.to_string();
    assert!(e.contains("`disc.nu`") && e.contains("disc.alpha"), "{e}");
}

#[test]
fn override_a_replaces_period_ratio_and_back() {
    // paper-2to1 places A by period_ratio = 2 relative to B.
    let c = args("paper-2to1", &["planet.A.a=1.3104"])
        .resolve()
        .unwrap();
    let a = &c.planets[1];
    assert_eq!(
        (a.a, a.period_ratio, a.relative_to.as_deref()),
        (Some(1.3104), None, None)
    );
    assert_eq!(c.planet_semi_major_axes().unwrap()[1], 1.3104);
    // And back: a period ratio replaces a given `a`.
    let c = args(
        "paper-2to1",
        &[
            "planet.A.a=1.3104",
            "planet.A.period_ratio=1.5",
            "planet.A.relative_to=B",
        ],
    )
    .resolve()
    .unwrap();
    assert_eq!(c.planets[1].a, None);
    let want = 1.5f64.powf(2.0 / 3.0) * ((1.0 + 3e-5) / (1.0 + 1e-5f64)).cbrt();
    assert!((c.planet_semi_major_axes().unwrap()[1] - want).abs() < 1e-15);
    // B is placed by `a`: a period ratio relative to A replaces it.
    let c = args(
        "paper-2to1",
        &[
            "planet.B.period_ratio=0.5",
            "planet.A.a=1.6",
            "planet.B.relative_to=A",
        ],
    )
    .resolve()
    .unwrap();
    assert_eq!(c.planets[0].a, None);
    let want = 1.6 * 0.5f64.powf(2.0 / 3.0) * ((1.0 + 1e-5) / (1.0 + 3e-5f64)).cbrt();
    assert!((c.planet_semi_major_axes().unwrap()[0] - want).abs() < 1e-15);
    // A file that gives both is still an error.
    let text = preset_text("paper-2to1")
        .unwrap()
        .replace("period_ratio = 2.0", "period_ratio = 2.0\na = 1.6");
    assert!(text.contains("a = 1.6"));
    let e = Config::from_toml_str(&text, "file")
        .unwrap_err()
        .to_string();
    assert!(e.contains("planet.A") && e.contains("not both"), "{e}");
}

#[test]
fn override_errors() {
    let e = err("paper-2to1", &["planet.C.e=0.1"]);
    assert!(e.contains("`C`") && e.contains("B, A"), "{e}");
    let e = err("paper-2to1", &["planet.7.e=0.1"]);
    assert!(e.contains("`7`") && e.contains("B, A"), "{e}");
    let e = err("paper-2to1", &["gird.nr=8"]);
    assert!(e.contains("`gird`") && e.contains("grid, disc"), "{e}");
    let e = err("paper-2to1", &["grid.nx=8"]);
    assert!(e.contains("`grid.nx`"), "{e}");
    let e = err("paper-2to1", &["planet.B.eccentricity=0.1"]);
    assert!(e.contains("`planet.B.eccentricity`"), "{e}");
    let e = err("paper-2to1", &["grid.nr"]);
    assert!(
        e.contains("`--set` = grid.nr") && e.contains("KEY=VALUE"),
        "{e}"
    );
    let e = err("paper-2to1", &["planet.B=1"]);
    assert!(e.contains("planet.NAME.FIELD"), "{e}");
    let e = err("paper-2to1", &["passive.X.e=0.1"]);
    assert!(e.contains("`X`") && e.contains("[[passive]]"), "{e}");
    // Wrong type: named by key and value.
    let e = err("paper-2to1", &["grid.nr=abc"]);
    assert!(e.contains("`grid.nr` = \"abc\""), "{e}");
    let e = err("paper-2to1", &["planet.A.e=high"]);
    assert!(e.contains("`planet.A.e` = \"high\""), "{e}");
    let e = err("paper-2to1", &["numerics.precision=f16"]);
    assert!(e.contains("`numerics.precision` = \"f16\""), "{e}");
}

#[test]
fn overrides_apply_in_order() {
    let c = args("demo", &["planet.B.e=0.2", "planet.B.e=0.05"])
        .resolve()
        .unwrap();
    assert_eq!(c.planets[0].e, 0.05);
}

#[test]
fn apply_override_on_a_bare_tree() {
    let mut v: toml::Value = toml::from_str("").unwrap();
    apply_override(&mut v, "grid.nr = 64").unwrap();
    assert_eq!(v["grid"]["nr"].as_integer(), Some(64));
}

// ---- shorthands ----

#[test]
fn shorthands() {
    let a = ConfigArgs {
        preset: Some("paper-2to1".into()),
        grid: Some("96x160".into()),
        orbits: Some(30.0),
        window: Some("20:30".into()),
        ..ConfigArgs::default()
    };
    let c = a.resolve().unwrap();
    assert_eq!((c.grid.nr, c.grid.nphi), (96, 160));
    assert_eq!(c.run.orbits, 30.0);
    assert_eq!(c.run.window, Some([20.0, 30.0]));
    // --set comes after the shorthands.
    let a = ConfigArgs {
        set: vec!["grid.nr=128".into()],
        ..a
    };
    assert_eq!(a.resolve().unwrap().grid.nr, 128);
}

#[test]
fn shorthand_errors() {
    let mut v: toml::Value = toml::from_str("").unwrap();
    for g in ["96", "96x", "x160", "96*160", "a x b", "-1x160"] {
        let e = apply_shorthands(
            &mut v,
            &Shorthands {
                grid: Some(g.into()),
                orbits: None,
                window: None,
            },
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("`--grid`") && e.contains("NRxNPHI"), "{g}: {e}");
    }
    for w in ["950", "950-1050", "a:b", "1:"] {
        let e = apply_shorthands(
            &mut v,
            &Shorthands {
                grid: None,
                orbits: None,
                window: Some(w.into()),
            },
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("`--window`") && e.contains("T0:T1"), "{w}: {e}");
    }
}

// ---- files ----

#[test]
fn file_integers_for_float_fields() {
    let text = "[run]\norbits = 20\noutput_every = 2\nwindow = [10, 20]\n\
                [disc]\nsigma0 = 1\n[[planet]]\nname = \"P\"\na = 1\nmass = 0\n";
    let c = Config::from_toml_str(text, "t.toml").unwrap();
    assert_eq!(
        (c.run.orbits, c.disc.sigma0, c.planets[0].a),
        (20.0, 1.0, Some(1.0))
    );
}

#[test]
fn file_unknown_keys_named_in_full() {
    let e = Config::from_toml_str("[[planet]]\nname = \"B\"\na = 1\nmas = 1e-5\n", "t.toml")
        .unwrap_err()
        .to_string();
    assert!(e.contains("t.toml") && e.contains("`planet.B.mas`"), "{e}");
    let e = Config::from_toml_str("[disk]\nh = 1\n", "t.toml")
        .unwrap_err()
        .to_string();
    assert!(e.contains("`disk`"), "{e}");
    let e = Config::from_toml_str("[grid]\nnr = \"many\"\n", "t.toml")
        .unwrap_err()
        .to_string();
    assert!(e.contains("`grid.nr` = \"many\""), "{e}");
    let e = Config::from_toml_str("[grid\n", "t.toml")
        .unwrap_err()
        .to_string();
    assert!(e.contains("not valid TOML"), "{e}");
}

#[test]
fn round_trip() {
    for n in preset_names() {
        let c = preset(n);
        let back = Config::from_toml_str(&c.to_toml_string(), "round trip").unwrap();
        assert_eq!(back, c, "{n}");
    }
    let c = args(
        "demo",
        &[
            "disc.nu=1e-5",
            "numerics.fixed_dt=0.01",
            "output.frame_range=0.5",
        ],
    )
    .resolve()
    .unwrap();
    let back = Config::from_toml_str(&c.to_toml_string(), "round trip").unwrap();
    assert_eq!(back, c);
}

// ---- validation: each rule rejects a bad value, naming the field and the value ----

/// (preset, --set overrides, the field named, its value as reported): each one a
/// configuration that breaks one rule.
const VALIDATION_CASES: &[(&str, &[&str], &str, &str)] = &[
    ("paper-2to1", &["grid.nr=4"], "grid.nr", "4"),
    ("paper-2to1", &["grid.nphi=8"], "grid.nphi", "8"),
    ("paper-2to1", &["grid.nphi=100"], "grid.nphi", "100"),
    ("paper-2to1", &["grid.r_min=0"], "grid.r_min", "0"),
    ("paper-2to1", &["grid.r_min=-1"], "grid.r_min", "-1"),
    ("paper-2to1", &["grid.r_max=0.1"], "grid.r_max", "0.1"),
    (
        "paper-2to1",
        &["disc.aspect_ratio=0"],
        "disc.aspect_ratio",
        "0",
    ),
    (
        "paper-2to1",
        &["disc.aspect_ratio=0.6"],
        "disc.aspect_ratio",
        "0.6",
    ),
    (
        "paper-2to1",
        &["disc.flaring_index=nan"],
        "disc.flaring_index",
        "NaN",
    ),
    ("paper-2to1", &["disc.sigma0=0"], "disc.sigma0", "0"),
    (
        "paper-2to1",
        &["disc.sigma0=-3e-5"],
        "disc.sigma0",
        "-0.00003",
    ),
    (
        "paper-2to1",
        &["disc.sigma_slope=inf"],
        "disc.sigma_slope",
        "inf",
    ),
    ("paper-2to1", &["disc.alpha=-0.01"], "disc.alpha", "-0.01"),
    ("demo", &["disc.nu=-1"], "disc.nu", "-1"),
    ("paper-2to1", &["damping.zone=1"], "damping.zone", "1"),
    ("paper-2to1", &["damping.zone=10"], "damping.zone", "10"),
    ("paper-2to1", &["damping.tau=0"], "damping.tau", "0"),
    ("paper-2to1", &["numerics.cfl=0"], "numerics.cfl", "0"),
    ("paper-2to1", &["numerics.cfl=1.5"], "numerics.cfl", "1.5"),
    (
        "paper-2to1",
        &["numerics.disc_indirect_term=true"],
        "numerics.disc_indirect_term",
        "true",
    ),
    (
        "paper-2to1",
        &["numerics.artificial_viscosity=-1"],
        "numerics.artificial_viscosity",
        "-1",
    ),
    (
        "paper-2to1",
        &["numerics.spectral_reach=-1"],
        "numerics.spectral_reach",
        "-1",
    ),
    (
        "paper-2to1",
        &["numerics.spectral_reach=inf"],
        "numerics.spectral_reach",
        "inf",
    ),
    (
        "paper-2to1",
        &["numerics.fixed_dt=0"],
        "numerics.fixed_dt",
        "0",
    ),
    (
        "paper-2to1",
        &["numerics.frame_rotation=1e9"],
        "numerics.frame_rotation",
        "1000000000",
    ),
    (
        "paper-2to1",
        &["planet.B.mass=-1e-5"],
        "planet.B.mass",
        "-0.00001",
    ),
    ("paper-2to1", &["planet.B.mass=0.1"], "planet.B.mass", "0.1"),
    ("paper-2to1", &["planet.B.e=1"], "planet.B.e", "1"),
    ("paper-2to1", &["planet.B.e=-0.1"], "planet.B.e", "-0.1"),
    (
        "paper-2to1",
        &["planet.B.varpi=inf"],
        "planet.B.varpi",
        "inf",
    ),
    (
        "paper-2to1",
        &["planet.A.lambda0=nan"],
        "planet.A.lambda0",
        "NaN",
    ),
    (
        "paper-2to1",
        &["planet.B.softening=0"],
        "planet.B.softening",
        "0",
    ),
    ("paper-2to1", &["planet.B.a=-1"], "planet.B.a", "-1"),
    ("paper-2to1", &["planet.B.a="], "planet.B.a", "unset"),
    (
        "paper-2to1",
        &["planet.A.period_ratio="],
        "planet.A.period_ratio",
        "unset",
    ),
    (
        "paper-2to1",
        &["planet.A.relative_to="],
        "planet.A.relative_to",
        "unset",
    ),
    (
        "paper-2to1",
        &["planet.A.period_ratio=-2"],
        "planet.A.period_ratio",
        "-2",
    ),
    (
        "paper-2to1",
        &["planet.A.relative_to=Z"],
        "planet.A.relative_to",
        "\"Z\"",
    ),
    (
        "paper-2to1",
        &["planet.A.relative_to=A"],
        "planet.A.relative_to",
        "\"A\"",
    ),
    (
        "paper-2to1",
        &[
            "planet.B.a=",
            "planet.B.period_ratio=0.5",
            "planet.B.relative_to=A",
        ],
        "planet.B.relative_to",
        "\"A\"",
    ),
    ("paper-2to1", &["planet.B.a=0.21"], "planet.B.a", "0.21"),
    (
        "paper-2to1",
        &["planet.A.period_ratio=8"],
        "planet.A.a",
        "4.00002",
    ),
    ("paper-2to1", &["planet.B.name=A"], "planet.1.name", "\"A\""),
    (
        "paper-2to1",
        &["planet.B.name=\"\""],
        "planet.0.name",
        "\"\"",
    ),
    (
        "paper-2to1",
        &["planet.B.name=\"B.1\""],
        "planet.0.name",
        "\"B.1\"",
    ),
    (
        "paper-single-outer",
        &["passive.0.name=A"],
        "passive.0.name",
        "\"A\"",
    ),
    (
        "paper-single-outer",
        &["passive.0.a="],
        "passive.B_passive.a",
        "unset",
    ),
    (
        "paper-single-outer",
        &["passive.0.a=0"],
        "passive.B_passive.a",
        "0",
    ),
    (
        "paper-single-outer",
        &["passive.0.a=3.9"],
        "passive.B_passive.a",
        "3.9",
    ),
    (
        "paper-single-outer",
        &["passive.0.e=1"],
        "passive.B_passive.e",
        "1",
    ),
    (
        "paper-single-outer",
        &["passive.0.varpi=nan"],
        "passive.B_passive.varpi",
        "NaN",
    ),
    (
        "paper-single-outer",
        &["passive.0.softening=0"],
        "passive.B_passive.softening",
        "0",
    ),
    (
        "paper-single-outer",
        &["passive.0.mu=-1"],
        "passive.B_passive.mu",
        "-1",
    ),
    (
        "paper-single-outer",
        &["passive.0.a=", "passive.0.mu=", "passive.0.shadow=B"],
        "passive.B_passive.shadow",
        "\"B\"",
    ),
    (
        "paper-single-outer",
        &["passive.0.mu=", "passive.0.shadow=A"],
        "passive.B_passive.a",
        "1",
    ),
    (
        "paper-single-outer",
        &["passive.0.a=", "passive.0.shadow=A"],
        "passive.B_passive.mu",
        "0.00001",
    ),
    ("paper-2to1", &["run.orbits=0"], "run.orbits", "0"),
    (
        "paper-2to1",
        &["run.output_every=0"],
        "run.output_every",
        "0",
    ),
    (
        "paper-2to1",
        &["run.output_every=2000"],
        "run.output_every",
        "2000",
    ),
    (
        "paper-2to1",
        &["run.window=[1050, 950]"],
        "run.window",
        "[1050, 950]",
    ),
    (
        "paper-2to1",
        &["run.window=[-1, 950]"],
        "run.window",
        "[-1, 950]",
    ),
    (
        "paper-2to1",
        &["run.window=[950, 1100]"],
        "run.window",
        "[950, 1100]",
    ),
    (
        "paper-2to1",
        &["run.torque_samples_per_orbit=0"],
        "run.torque_samples_per_orbit",
        "0",
    ),
    (
        "paper-2to1",
        &["output.frame_size=32"],
        "output.frame_size",
        "32",
    ),
    (
        "paper-2to1",
        &["output.frame_size=8192"],
        "output.frame_size",
        "8192",
    ),
    (
        "paper-2to1",
        &["output.frame_range=0"],
        "output.frame_range",
        "0",
    ),
    (
        "paper-2to1",
        &["numerics.subcell_remap=fourier"],
        "numerics.subcell_remap",
        "\"fourier\": unknown variant `fourier`, expected one of `ppm`, `weno`, `spectral`",
    ),
];

#[test]
fn validation_rules() {
    for (p, set, field, value) in VALIDATION_CASES {
        let e = err(p, set);
        let want = format!("invalid `{field}` = {value}");
        assert!(e.contains(&want), "{set:?}: expected `{want}` in: {e}");
    }
}

#[test]
fn validation_cycle_and_counts() {
    let text = "[[planet]]\nname = \"X\"\nperiod_ratio = 2.0\nrelative_to = \"Y\"\n\
                [[planet]]\nname = \"Y\"\nperiod_ratio = 0.5\nrelative_to = \"X\"\n";
    let e = Config::from_toml_str(text, "t").unwrap_err().to_string();
    assert!(
        e.contains("`planet.X.relative_to`") && e.contains("cycle"),
        "{e}"
    );

    let mut text = String::new();
    for k in 0..9 {
        text += &format!("[[planet]]\nname = \"P{k}\"\na = 1.0\n");
    }
    let e = Config::from_toml_str(&text, "t").unwrap_err().to_string();
    assert!(
        e.contains("`planet` = 9 entries") && e.contains("at most 8"),
        "{e}"
    );
    let mut text = String::from("[[planet]]\nname = \"B\"\na = 1.0\n");
    for k in 0..9 {
        text += &format!("[[passive]]\nname = \"p{k}\"\nshadow = \"B\"\n");
    }
    let e = Config::from_toml_str(&text, "t").unwrap_err().to_string();
    assert!(e.contains("`passive` = 9 entries"), "{e}");
}

#[test]
fn chained_period_ratios_resolve() {
    let text = "[[planet]]\nname = \"C\"\nperiod_ratio = 1.5\nrelative_to = \"A\"\n\
                [[planet]]\nname = \"B\"\na = 1.0\n\
                [[planet]]\nname = \"A\"\nperiod_ratio = 2.0\nrelative_to = \"B\"\n";
    let c = Config::from_toml_str(text, "t").unwrap();
    let axes = c.planet_semi_major_axes().unwrap();
    assert!((axes[0] - 3f64.powf(2.0 / 3.0)).abs() < 1e-12);
}

fn orbits(preset: &str, n: f64, window: Option<&str>, set: &[&str]) -> (Config, Vec<String>) {
    ConfigArgs {
        preset: Some(preset.into()),
        orbits: Some(n),
        window: window.map(str::to_string),
        set: set.iter().map(|s| s.to_string()).collect(),
        ..ConfigArgs::default()
    }
    .resolve_with_notes()
    .unwrap()
}

#[test]
fn orbits_alone_keeps_a_window_that_fits_else_takes_the_last_half() {
    // demo: 20 orbits, window [10, 20], an output every 2 orbits.
    let (c, notes) = orbits("demo", 30.0, None, &[]);
    assert_eq!(
        (c.run.window, c.run.output_every),
        (Some([10.0, 20.0]), 2.0)
    );
    assert!(notes.is_empty(), "{notes:?}");

    let (c, notes) = orbits("demo", 15.0, None, &[]);
    assert_eq!(c.run.window, None);
    assert_eq!(c.window_orbits(), [7.5, 15.0]);
    assert_eq!(c.run.output_every, 2.0);
    assert_eq!(notes.len(), 1, "{notes:?}");
    assert!(
        notes[0].contains("[10, 20]") && notes[0].contains("[7.5, 15]"),
        "{notes:?}"
    );

    // Shorter than the cadence too: one output at the end, said on the same line.
    let (c, notes) = orbits("paper-2to1", 1.0, None, &[]);
    assert_eq!(c.window_orbits(), [0.5, 1.0]);
    assert_eq!(c.run.output_every, 1.0);
    assert_eq!(notes.len(), 1, "{notes:?}");
    assert!(notes[0].contains("output_every 10"), "{notes:?}");

    // What the user gave is never changed: --window, --set run.window, run.output_every.
    let (c, notes) = orbits("demo", 2.0, Some("0.5:2"), &["run.output_every=0.5"]);
    assert_eq!((c.run.window, c.run.output_every), (Some([0.5, 2.0]), 0.5));
    assert!(notes.is_empty(), "{notes:?}");
    let r = ConfigArgs {
        preset: Some("demo".into()),
        orbits: Some(2.0),
        set: vec!["run.window=[10, 20]".into()],
        ..ConfigArgs::default()
    }
    .resolve();
    assert!(r.unwrap_err().to_string().contains("run.window"));

    // `--set run.orbits=N` is the same request as `--orbits N`.
    let c = args("demo", &["run.orbits=1"]).resolve().unwrap();
    assert_eq!((c.window_orbits(), c.run.output_every), ([0.5, 1.0], 1.0));
}
