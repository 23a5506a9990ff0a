//! lindblad: planets embedded in gas discs on the GPU (wgpu/WGSL), with the linear
//! theory and resonant dynamics of Yang & Li, "Mean-Motion Resonances With
//! Interfering Density Waves".
//!
//! Rooms: `config` (the TOML schema, presets, `--set`, validation), `gpu` (adapter and
//! device), `hydro` (the WGSL time loop: one `kernels::Kernel` per shader, listed in
//! `STEP_KERNELS`, and its reference), `planets` (orbits), `pair` (the two planets'
//! roles), `run` (the `run` command's session, folders, checkpoints, provenance,
//! bench), `interference` (pair against single, scans), `slurm` (job arrays),
//! `output` (atomic writes, CSV, .npy, frames, plots), `theory` (Sec. 2), `dynamics`
//! (Secs. 4–5), `fargo3d` (export to FARGO3D's output format, import of its parameter
//! files), `error` (the error kinds and their exit codes).

pub mod config;
pub mod dynamics;
pub mod error;
pub mod fargo3d;
pub mod gpu;
pub mod hydro;
pub mod interference;
pub mod output;
pub mod pair;
pub mod planets;
pub mod run;
pub mod slurm;
pub mod theory;
