//! summary.json: what the run is, where it stands, and the window-mean torques.

use super::outputs::WindowSums;
use crate::config::{Precision, ORBIT};
use crate::hydro::Ensemble;
use serde_json::{json, Value};

pub fn precision_name(p: Precision) -> &'static str {
    match p {
        Precision::F32 => "f32",
        Precision::F64 => "f64",
    }
}

/// Status: "running", "stopped" (by --stop-after-outputs), "finished", "failed".
pub struct Progress<'a> {
    pub status: &'a str,
    pub error: Option<String>,
    pub wall_seconds: f64,
    pub outputs: u64,
}

pub fn summary(ens: &Ensemble, w: &WindowSums, p: &Progress) -> Value {
    let g = &ens.radii;
    let cfg = &ens.members[0].cfg;
    let cups = if p.wall_seconds > 0.0 {
        ens.cell_updates_per_step() * ens.steps as f64 / p.wall_seconds
    } else {
        0.0
    };
    let bodies = |passive: bool| -> Vec<Value> {
        ens.members[0]
            .orbits
            .iter()
            .enumerate()
            .filter(|(_, o)| o.passive == passive)
            .map(|(k, o)| {
                let means = w.means(k);
                let (adot, edot) = match means {
                    Some((tq, pw)) => {
                        let (a, e) = o.adot_edot(tq, pw);
                        (Some(a), e)
                    }
                    None => (None, None),
                };
                json!({
                    "name": o.name,
                    "passive": o.passive,
                    "mass": o.mu,
                    "a": o.a,
                    "e": o.e,
                    "varpi": o.varpi,
                    "lambda0": o.lambda0,
                    "torque_mean": means.map(|m| m.0),
                    "power_mean": means.map(|m| m.1),
                    "adot": adot,
                    "edot": edot,
                    "window": w.used_orbits(),
                })
            })
            .collect()
    };
    let mut planets = bodies(false);
    planets.extend(bodies(true));
    json!({
        "status": p.status,
        "error": p.error,
        "adapter": ens.gpu.info.name,
        "backend": ens.gpu.backend_name(),
        "grid": [g.nr, g.nphi],
        "r_range": [g.r_min, g.r_max],
        "members": ens.members.len(),
        "precision": precision_name(ens.precision),
        "kernels_per_step": ens.kernels_per_step(),
        "steps": ens.steps,
        "intervals": ens.interval,
        "t": ens.t,
        "orbits": ens.t / ORBIT,
        "orbits_requested": cfg.run.orbits,
        "outputs": p.outputs,
        "wall_seconds": p.wall_seconds,
        "cell_updates_per_second": cups,
        // Faces the spectral shift moved with its PPM fallback, and as a fraction of
        // every face of every step (one face per cell and step).
        "fallback_faces": ens.fallback[0],
        "fallback_fraction": ens.fallback_fraction(0),
        // Rows moved by the spectral shift (those near a body); PPM moves the rest.
        "spectral_rows": crate::hydro::spectral_row_count(cfg),
        "window_requested": w.requested,
        "window": w.used_orbits(),
        "window_intervals": w.intervals,
        "planets": planets,
    })
}
