//! One whole hydro step as the textbook per-cell loops, in f64: the specification of
//! the `source`, `transport` and `spectral_shift` kernels, written to be read, not to be fast — no marching, no
//! packing, no rows sharing work. Each physical term is one function, switched on or
//! off by [`Terms`] as the kernels' are, so that a test comparing one GPU step with
//! this one names the term that differs.
//!
//! Layout (docs/physics.md): one member, cell `j*nphi + i`; Σ at cell centres, v_r on the
//! inner radial face of its cell, δv = v_φ − v_φ0(r_j) on the left azimuthal face; the
//! state between steps is conservative, five planes Σ, Σv_r⁻, Σv_r⁺, Σδℓ⁻, Σδℓ⁺ (the
//! momenta at a cell's two faces, δℓ = r δv), as FARGO3D's.
//!
//! One file per kernel file, of the same name: `common.rs` (the grid, the ghost rows
//! and the limiters `common.wgsl` holds), `source.rs`, `transport.rs` and
//! `spectral_shift.rs`, each physical term, stage and remap one function named as in
//! its shader (where the shader splits a stage into a face and a row, the doc comment
//! names both). A kernel and its reference change together, checked by
//! `tests/step_reference.rs`.

mod common;
mod multirate;
mod source;
mod spectral_shift;
mod transport;

pub use multirate::multirate_step;
pub use source::{source, Sourced};
pub use transport::transport;

use super::terms::Terms;
use super::BodyStep;
use crate::config::Config;

/// One whole step: source, then transport.
pub fn step(cfg: &Config, cons: &[f64], bodies: &[BodyStep], dt: f64, terms: Terms) -> Vec<f64> {
    let sourced = source(cfg, cons, bodies, dt, terms);
    transport(cfg, &sourced, dt, terms)
}
