//! `lindblad run`, `lindblad bench` and `lindblad adapters`: the hydro engine as a
//! command.
//!
//! Design:
//! - Input first: the configuration is resolved and validated, the output folder
//!   checked, the GPU and the ensemble built, all before anything is written, so
//!   every input error exits 2 with no folder created.
//! - The run is cut into output segments of `run.output_every` orbits (whole
//!   sample intervals; the last one shorter so the run ends at `run.orbits`).
//!   During a segment every sample interval appends one line to `torques.csv` and,
//!   when its midpoint lies in the averaging window, adds its ∫τ dt, ∫P dt, length
//!   and per-row ∫τ dt to f64 window sums (`outputs`). At each output: snapshot,
//!   frames, checkpoint, then `summary.json` and `torque_profile.csv` are rewritten
//!   with what is known so far (`summary`).
//! - A checkpoint (`checkpoint`) is the complete GPU state in f64 plus every host
//!   quantity that decides what comes next (t, steps, interval, CFL history, window
//!   sums, frame colour range, torques.csv length). Floats that must survive exactly
//!   are stored as their IEEE bits, so a resumed run is bit-identical to an
//!   uninterrupted one. The state file is named by its interval and run.json,
//!   written last, points at it: a crash between the two leaves the previous pair.
//! - Failures keep what was written and leave `summary.json` with `"status": "failed"`.

pub mod adapters;
pub mod bench;
pub mod checkpoint;
pub mod cli;
pub mod folder;
pub mod outputs;
pub mod provenance;
pub mod session;
pub mod summary;
