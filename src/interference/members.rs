//! Each member of an ensemble run written in the layout `lindblad run` writes —
//! `members/<name>/torques.csv` and `snapshots/` with the state at the end, next to
//! its configuration `members/<name>.toml` — so that the tools that read a run
//! (`lindblad export`, users' scripts) read a member of `lindblad interference` the
//! same way. The folder holds no `config.toml`: it is not a run that `lindblad run
//! --resume` could continue (it would start the member over on its own clock).

use super::EnsembleRun;
use crate::error::Result;
use crate::output::npy::write_npy_f32;
use crate::run::outputs::{member_body_names, write_times, write_torques};
use std::path::Path;

/// `dir/<name>/` for every member: its torques.csv (columns as `run`'s) and
/// `snapshots/snap_0000.npy` (Σ, v_r, v_φ at the end of the run); the member's
/// configuration is `dir/<name>.toml`, written by the caller.
pub fn write_member_runs(dir: &Path, run: &EnsembleRun, names: &[String]) -> Result<()> {
    let ens = &run.ens;
    let g = &ens.radii;
    let n = g.nr * g.nphi;
    let (sig, vr, vphi) = ens.primitive_fields();
    for (b, name) in names.iter().enumerate() {
        let d = dir.join(name);
        let snaps = d.join("snapshots");
        crate::run::folder::mkdir(&snaps)?;
        let rows = run.samples.iter().map(|x| (x.t_start, &x.bodies[b]));
        write_torques(&d.join("torques.csv"), &member_body_names(ens, b), rows)?;
        let mut data = Vec::with_capacity(3 * n);
        for f in [&sig, &vr, &vphi] {
            data.extend(f[b * n..(b + 1) * n].iter().map(|&x| x as f32));
        }
        write_npy_f32(&snaps.join("snap_0000.npy"), &[3, g.nr, g.nphi], &data)?;
        write_times(&snaps, &[ens.t])?;
    }
    Ok(())
}
