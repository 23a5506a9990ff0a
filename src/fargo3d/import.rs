//! A FARGO3D parameter file and its planet configuration, read from disc.

use super::params::config_from_fargo3d;
use super::parfile::{parse_planets, ParFile};
use crate::config::Config;
use crate::error::{Error, Result};
use std::path::{Path, PathBuf};

/// Read `par` and its planets (`planets`, else the file's PlanetConfig) as a
/// configuration; also say where the planets came from.
pub fn import_files(par: &Path, planets: Option<&Path>) -> Result<(Config, String)> {
    let file = ParFile::read(par)?;
    let cfg_path: Option<PathBuf> = match planets {
        Some(p) => Some(p.to_path_buf()),
        None => match file.get("PLANETCONFIG") {
            None => None,
            Some(p) if p.value.eq_ignore_ascii_case("none") => None,
            Some(p) => {
                // FARGO3D opens PlanetConfig relative to where it runs (its source
                // tree); try that, then the parameter file's own folder.
                let here = PathBuf::from(&p.value);
                let beside = par.parent().map(|d| d.join(&p.value));
                let found = std::iter::once(here.clone())
                    .chain(beside.clone())
                    .find(|c| c.is_file());
                Some(found.ok_or_else(|| {
                    Error::field(
                        "PlanetConfig",
                        &p.value,
                        &format!(
                            "a planet configuration file; neither `{}` nor `{}` exists \
                             (give it with --planets FILE.cfg)",
                            here.display(),
                            beside.map_or(String::new(), |b| b.display().to_string())
                        ),
                    )
                })?)
            }
        },
    };
    let (lines, origin) = match &cfg_path {
        Some(p) => {
            let text = std::fs::read_to_string(p).map_err(|e| {
                Error::Input(format!(
                    "cannot read planet configuration `{}`: {e}",
                    p.display()
                ))
            })?;
            (
                parse_planets(&text, &p.display().to_string())?,
                p.display().to_string(),
            )
        }
        None => (Vec::new(), "none".to_string()),
    };
    let cfg = config_from_fargo3d(&file, &lines, &origin)?;
    Ok((cfg, origin))
}
