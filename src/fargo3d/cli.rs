//! `lindblad export` and `lindblad import-fargo3d`: flags and the report.

use super::export::{export, ExportSource};
use super::import::import_files;
use crate::error::{Error, Result};
use crate::output::atomic::write_atomic;
use std::path::PathBuf;

#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Format {
    /// A FARGO3D output folder (gasdens{N}.dat, domain_*.dat, variables.par, planet files).
    Fargo3d,
}

#[derive(Debug, Clone, clap::Args)]
pub struct ExportArgs {
    /// The lindblad run folder (what `lindblad run --out DIR` wrote), or an
    /// `interference` member (its OUT/members/NAME).
    #[arg(value_name = "DIR")]
    pub dir: PathBuf,
    /// The format to write.
    #[arg(long, value_enum)]
    pub format: Format,
    /// Output folder (created; must be new or empty).
    #[arg(long, value_name = "OUT")]
    pub out: PathBuf,
}

pub fn run_export(a: &ExportArgs) -> Result<()> {
    let run = ExportSource::read(&a.dir)?;
    let done = match a.format {
        Format::Fargo3d => export(&run, &a.out)?,
    };
    eprintln!(
        "lindblad export: {} outputs (0 = the initial state) of {} written to {} as a FARGO3D output folder",
        done.outputs,
        a.dir.display(),
        a.out.display()
    );
    for n in done.notes {
        eprintln!("lindblad export: not in FARGO3D's parameters (kept in lindblad.toml): {n}");
    }
    Ok(())
}

#[derive(Debug, Clone, clap::Args)]
pub struct ImportArgs {
    /// A FARGO3D parameter file (2D cylindrical, the fargo setup), e.g. setups/fargo/fargo.par.
    #[arg(value_name = "FILE.par")]
    pub par: PathBuf,
    /// The planet configuration; default: the file's PlanetConfig, relative to the
    /// current folder as FARGO3D reads it, else to the parameter file's folder.
    #[arg(long, value_name = "FILE.cfg")]
    pub planets: Option<PathBuf>,
    /// The lindblad configuration to write (must not exist).
    #[arg(long, value_name = "CONFIG.toml")]
    pub out: PathBuf,
}

pub fn run_import(a: &ImportArgs) -> Result<()> {
    if a.out.exists() {
        return Err(Error::Input(format!(
            "--out {}: exists; choose a new file name",
            a.out.display()
        )));
    }
    let (cfg, planets_from) = import_files(&a.par, a.planets.as_deref())?;
    let text = format!(
        "# Imported by `lindblad import-fargo3d` from {} (planets: {}).\n# {PPA_NOTE}.\n{}",
        a.par.display(),
        planets_from,
        cfg.to_toml_string()
    );
    if let Some(parent) = a.out.parent().filter(|p| !p.as_os_str().is_empty()) {
        std::fs::create_dir_all(parent)
            .map_err(|e| Error::Run(format!("create {}: {e}", parent.display())))?;
    }
    write_atomic(&a.out, text.as_bytes())?;
    eprintln!(
        "lindblad import-fargo3d: {} planet(s), {}×{} cells, {} orbits; run it with `lindblad run --config {} --out DIR`",
        cfg.planets.len(),
        cfg.grid.nr,
        cfg.grid.nphi,
        cfg.run.orbits,
        a.out.display()
    );
    eprintln!("lindblad import-fargo3d: {PPA_NOTE}");
    Ok(())
}

/// Which of lindblad's remaps is FARGO3D's, said by every import.
const PPA_NOTE: &str = "FARGO3D moves the sub-cell fraction with PPA, which is lindblad's \
    numerics.subcell_remap = \"ppm\"; this configuration keeps lindblad's default, \"spectral\" \
    (free of the frame and the timestep); --set numerics.subcell_remap=ppm runs FARGO3D's scheme";
