//! The bridge to FARGO3D (Benítez-Llambay & Masset 2016): a lindblad run written as
//! a FARGO3D output folder (`export`), and a FARGO3D parameter file read as a
//! lindblad configuration (`import`), through one table of parameter names
//! (`params`) and FARGO3D's text formats (`parfile`).

pub mod cli;
pub mod export;
pub mod import;
pub mod params;
pub mod parfile;
