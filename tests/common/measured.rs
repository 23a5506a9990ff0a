//! The numbers the tests measure against, in one place: FARGO3D's torques from
//! `../shared/reference/`, and the torques lindblad measured on each test's runs.
//! `docs/validation.md` quotes them; `tests/docs.rs` fails when a number here is not
//! quoted there, so the manual and the tests cannot drift apart.
//!
//! A test that measures a recorded torque checks it with [`check`]: within 0.5% of what
//! is recorded here. That bound is far above the adapter's rounding (f32 and f64 runs
//! of these cases agree to four digits, `../shared/reference/fargo3d-moving-planets.md`)
//! and far below every physical tolerance, so it fails only when the numerics changed.
//! Then re-measure: `LINDBLAD_RECORD=1 cargo test --release -- --include-ignored
//! --nocapture` prints a `recorded` line for every run instead of failing on it; paste
//! them below and update docs/validation.md where the docs test says.

/// FARGO3D (f359328, double precision) on the configurations of
/// `../shared/reference/fargo3d-moving-planets.md`: torque by the disc per unit planet
/// mass, mean over orbits [3, 6] of 6 at 192×320 ([1, 3] of 3 at 384×640).
pub struct Fargo3d {
    /// A corotating (Ω_f = 0.5), CFL 0.44.
    pub a_corotating: f64,
    /// A drifting backwards (Ω_f = 1), CFL 0.44.
    pub a_drifting: f64,
    /// P corotating (Ω_f = 1), CFL 0.44.
    pub p_corotating: f64,
    /// P drifting forwards (Ω_f = 0), CFL 0.44.
    pub p_drifting: f64,
    /// A drifting at 384×640, CFL 0.44.
    pub a_drifting_fine: f64,
    /// A corotating at 384×640, CFL 0.44.
    pub a_corotating_fine: f64,
    /// P in the `circular-planet` preset, settled: orbits [15, 25] of 25
    /// (`../shared/reference/fargo3d-circular-planet.md`).
    pub p_circular_settled: f64,
}

pub const FARGO3D: Fargo3d = Fargo3d {
    a_corotating: -8.053e-7,
    a_drifting: -7.486e-7,
    p_corotating: -2.555e-7,
    p_drifting: -2.178e-7,
    a_drifting_fine: -9.142e-7,
    a_corotating_fine: -9.350e-7,
    p_circular_settled: -2.496e-7,
};

impl Fargo3d {
    pub fn all(&self) -> [f64; 7] {
        [
            self.a_corotating,
            self.a_drifting,
            self.p_corotating,
            self.p_drifting,
            self.a_drifting_fine,
            self.a_corotating_fine,
            self.p_circular_settled,
        ]
    }
}

/// lindblad's torques (per unit planet mass, lavapipe, f32), each under the name its
/// test gives the run: planet, frame Ω_f, CFL number, start offset in cells, sub-cell
/// remap, softening, grid.
pub const LINDBLAD: &[(&str, f64)] = &[
    // The fast tier: 96×160, 2 orbits, mean over [1, 2] (tests/torque_frames.rs).
    (
        "P Ω_f 0 CFL 0.44 offset 0 Spectral reach 6 softening 0.6 Small",
        -3.489e-7,
    ),
    (
        "P Ω_f 2 CFL 0.44 offset 0 Spectral reach 6 softening 0.6 Small",
        -3.489e-7,
    ),
    (
        "A Ω_f 1 CFL 0.44 offset 0 Spectral reach 6 softening 0.6 Small",
        -1.069e-6,
    ),
    (
        "A Ω_f 1 CFL 0.11 offset 0 Spectral reach 6 softening 0.6 Small",
        -1.069e-6,
    ),
    (
        "B Ω_f 0 CFL 0.44 offset 0 Spectral reach 6 softening 0.6 Small",
        4.799e-7,
    ),
    (
        "B Ω_f 0.5 CFL 0.44 offset 0 Spectral reach 6 softening 0.6 Small",
        4.799e-7,
    ),
    (
        "A Ω_f 0.5 CFL 0.44 offset 0 Ppm softening 0.6 Small",
        -1.042e-6,
    ),
    (
        "A Ω_f 0.5 CFL 0.11 offset 0 Ppm softening 0.6 Small",
        -1.043e-6,
    ),
    (
        "P Ω_f 1 CFL 0.44 offset 0 Ppm softening 0.6 Small",
        -3.145e-7,
    ),
    (
        "P Ω_f 0 CFL 0.44 offset 0 Ppm softening 0.6 Small",
        -1.760e-7,
    ),
    // The validation tier: 192×320, 6 orbits, [3, 6] (tests/torque_frames.rs).
    (
        "A Ω_f 0.5 CFL 0.44 offset 0 Ppm softening 0.6 Reference",
        -8.137e-7,
    ),
    (
        "A Ω_f 0.5 CFL 0.44 offset 0.25 Ppm softening 0.6 Reference",
        -7.793e-7,
    ),
    (
        "A Ω_f 0.5 CFL 0.44 offset 0.5 Ppm softening 0.6 Reference",
        -8.356e-7,
    ),
    (
        "A Ω_f 0.5 CFL 0.44 offset 0.75 Ppm softening 0.6 Reference",
        -8.582e-7,
    ),
    (
        "A Ω_f 0.5 CFL 0.11 offset 0 Ppm softening 0.6 Reference",
        -8.133e-7,
    ),
    (
        "A Ω_f 1 CFL 0.44 offset 0 Ppm softening 0.6 Reference",
        -7.902e-7,
    ),
    (
        "A Ω_f 1 CFL 0.11 offset 0 Ppm softening 0.6 Reference",
        -7.112e-7,
    ),
    (
        "P Ω_f 1 CFL 0.44 offset 0 Ppm softening 0.6 Reference",
        -2.550e-7,
    ),
    (
        "P Ω_f 0 CFL 0.44 offset 0 Ppm softening 0.6 Reference",
        -2.227e-7,
    ),
    (
        "P Ω_f 0 CFL 0.11 offset 0 Ppm softening 0.6 Reference",
        -2.104e-7,
    ),
    (
        "A Ω_f 1 CFL 0.44 offset 0 Weno softening 1.2 Reference",
        -3.683e-7,
    ),
    (
        "A Ω_f 1 CFL 0.11 offset 0 Weno softening 1.2 Reference",
        -3.613e-7,
    ),
    (
        "A Ω_f 0.5 CFL 0.44 offset 0 Weno softening 1.2 Reference",
        -3.941e-7,
    ),
    (
        "A Ω_f 1 CFL 0.44 offset 0 Spectral reach all softening 0.6 Reference",
        -8.036e-7,
    ),
    (
        "A Ω_f 1 CFL 0.11 offset 0 Spectral reach all softening 0.6 Reference",
        -8.038e-7,
    ),
    (
        "A Ω_f 0.5 CFL 0.44 offset 0 Spectral reach all softening 0.6 Reference",
        -8.038e-7,
    ),
    (
        "P Ω_f 0 CFL 0.44 offset 0 Spectral reach all softening 0.6 Reference",
        -2.644e-7,
    ),
    (
        "A Ω_f 0.5 CFL 0.44 offset 0.25 Spectral reach all softening 0.6 Reference",
        -7.446e-7,
    ),
    (
        "A Ω_f 0.5 CFL 0.44 offset 0.5 Spectral reach all softening 0.6 Reference",
        -8.034e-7,
    ),
    (
        "A Ω_f 0.5 CFL 0.44 offset 0.75 Spectral reach all softening 0.6 Reference",
        -8.615e-7,
    ),
    (
        "B Ω_f 0 CFL 0.44 offset 0 Spectral reach all softening 0.6 Reference",
        2.477e-7,
    ),
    (
        "A Ω_f 1 CFL 0.44 offset 0 Spectral reach 6 softening 0.6 Reference",
        -8.035e-7,
    ),
    (
        "A Ω_f 0.5 CFL 0.44 offset 0 Spectral reach 6 softening 0.6 Reference",
        -8.040e-7,
    ),
    (
        "P Ω_f 0 CFL 0.44 offset 0 Spectral reach 6 softening 0.6 Reference",
        -2.641e-7,
    ),
    (
        "P Ω_f 1 CFL 0.44 offset 0 Spectral reach 6 softening 0.6 Reference",
        -2.632e-7,
    ),
    (
        "B Ω_f 1 CFL 0.44 offset 0 Spectral reach 6 softening 0.6 Reference",
        2.479e-7,
    ),
    (
        "B Ω_f 0 CFL 0.44 offset 0 Spectral reach 6 softening 0.6 Reference",
        2.478e-7,
    ),
    // The validation tier: 384×640, 3 orbits, [1, 3] (tests/torque_frames.rs).
    (
        "A Ω_f 1 CFL 0.44 offset 0 Weno softening 0.6 Fine",
        -9.181e-7,
    ),
    (
        "A Ω_f 1 CFL 0.11 offset 0 Weno softening 0.6 Fine",
        -9.025e-7,
    ),
    (
        "A Ω_f 0.5 CFL 0.44 offset 0 Weno softening 0.6 Fine",
        -9.367e-7,
    ),
    (
        "A Ω_f 1 CFL 0.44 offset 0 Spectral reach all softening 0.6 Fine",
        -9.366e-7,
    ),
    (
        "A Ω_f 1 CFL 0.11 offset 0 Spectral reach all softening 0.6 Fine",
        -9.369e-7,
    ),
    (
        "A Ω_f 0.5 CFL 0.44 offset 0 Spectral reach all softening 0.6 Fine",
        -9.371e-7,
    ),
    (
        "A Ω_f 0.5 CFL 0.44 offset 0.25 Spectral reach all softening 0.6 Fine",
        -9.367e-7,
    ),
    (
        "A Ω_f 0.5 CFL 0.44 offset 0.5 Spectral reach all softening 0.6 Fine",
        -9.365e-7,
    ),
    (
        "A Ω_f 0.5 CFL 0.44 offset 0.75 Spectral reach all softening 0.6 Fine",
        -9.365e-7,
    ),
    // The validation tier: `circular-planet`, 4 orbits (tests/hydro_physics.rs).
    ("P circular-planet 192x320, orbits [2, 4]", -2.560e-7),
];

/// How a recorded number is written in docs/validation.md: four digits, the minus
/// sign as the manual types it.
pub fn quoted(v: f64) -> String {
    format!("{v:.3e}")
        .replace('-', "\u{2212}")
        .replace("e\u{2212}", "e-")
}

/// The recorded value named `name`.
pub fn recorded(name: &str) -> Option<f64> {
    LINDBLAD.iter().find(|(n, _)| *n == name).map(|(_, v)| *v)
}

/// `measured` against the value recorded under `name`, within 0.5% (see the module's
/// documentation). With `LINDBLAD_RECORD=1` it prints the line to record instead.
pub fn check(name: &str, measured: f64) {
    let line = format!("    (\"{name}\", {measured:.3e}),");
    if std::env::var_os("LINDBLAD_RECORD").is_some() {
        println!("recorded{line}");
        return;
    }
    let Some(want) = recorded(name) else {
        panic!(
            "no recorded torque for `{name}` (measured {measured:.4e}): add\n{line}\nto \
             LINDBLAD in tests/common/measured.rs and quote it in docs/validation.md"
        );
    };
    assert!(
        ((measured - want) / want).abs() < 5e-3,
        "`{name}`: measured {measured:.4e}, recorded {want:.4e}: the numerics changed. If \
         that is meant, record\n{line}\nin tests/common/measured.rs and update \
         docs/validation.md"
    );
}
