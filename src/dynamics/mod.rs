//! Resonant dynamics with the interference torque (paper Secs. 4–5).
//!
//! Design: pure Rust on the CPU, independent of the hydro engine.
//! - `integrator`: our own Dormand–Prince 5(4) with dense output, const-generic
//!   state (no allocation in the loop).
//! - `single` (Eq. dne + ϖ̇_B + Q̇, any m) and `pair` (Eqs. both + theta): right-hand
//!   sides in regular variables z = e·exp(iQ), so e → 0 is harmless; both
//!   implement [`Model`].
//! - `hamiltonian` (Sec. 4.1: H, k, k_crit, fixed points, the exact integrals),
//!   `predictions` (Secs. 4.2–5 formulas), `classify` (end-state rules).
//! - `params` (the TOML schema, overrides, validation), `presets` (TOML files in
//!   `assets/presets/dynamics/`), `evolve` (one run: sampling and window
//!   statistics), `report` (CSV, summary.json, plots), `map` (evolve-map: the grid
//!   of points, the worker pool, map.csv, map.json, map.png), `cli` (the three
//!   commands' flags and drivers).
//!
//! One source of truth per formula: the CLI, the tests and the predictions all call
//! the same functions.

pub mod classify;
pub mod cli;
pub mod evolve;
pub mod hamiltonian;
pub mod integrator;
pub mod map;
pub mod pair;
pub mod params;
pub mod predictions;
pub mod presets;
pub mod report;
pub mod single;

/// What the driver needs from a model: its state, its right-hand side
/// (autonomous), and the observables of the inner planet (and the outer one).
pub trait Model<const N: usize>: Sync {
    fn initial(&self) -> [f64; N];
    fn rhs(&self, y: &[f64; N]) -> [f64; N];
    fn observe(&self, y: &[f64; N]) -> Obs;
    /// μ'^{1/3}: the scale of the phase-space plot.
    fn phase_scale(&self) -> f64;
}

/// Observables in regular form: z = x + i y = e e^{iQ} of the inner planet,
/// θ = mλ' − (m−1)λ (ϑ for the pair), and z_A of the outer planet (0 if fixed).
#[derive(Debug, Clone, Copy)]
pub struct Obs {
    pub n_in: f64,
    pub n_out: f64,
    pub x: f64,
    pub y: f64,
    pub theta: f64,
    pub xa: f64,
    pub ya: f64,
}
