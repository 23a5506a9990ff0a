//! What an interference ensemble measures, as a library: its members (the pair, B
//! alone, A alone with a passive on B's orbit, the empty disc), the pair/single
//! comparison of window means, and the JSON the summaries are made of (the keys named
//! after the planets). `cli.rs` and `scan.rs` both build on it.

use super::*;
use crate::pair::{roles, Roles};
use serde_json::{json, Value};

/// Window mean torque and power of (member, body).
pub(crate) fn means(w: &[WindowSums], b: usize, k: usize) -> (f64, f64) {
    w[b].means(k).unwrap_or((f64::NAN, f64::NAN))
}

/// Member indices of `lindblad interference`.
pub const PAIR: usize = 0;
pub const B_ALONE: usize = 1;
pub const A_ALONE: usize = 2;
pub const DISC_ALONE: usize = 3;

/// The numbers of one pair/single comparison, window means (NaN before the window).
#[derive(Debug, Clone, Copy, Default)]
pub struct Comparison {
    pub torque_b_pair: f64,
    pub torque_b_single: f64,
    pub power_b_pair: f64,
    pub power_b_single: f64,
    pub torque_a_pair: f64,
    pub power_a_pair: f64,
}

impl Comparison {
    pub fn interference_b(&self) -> f64 {
        self.torque_b_pair - self.torque_b_single
    }

    /// The six measured numbers, in the order a scan batch stores them (as bits).
    pub fn measured(&self) -> [f64; 6] {
        [
            self.torque_b_pair,
            self.torque_b_single,
            self.power_b_pair,
            self.power_b_single,
            self.torque_a_pair,
            self.power_a_pair,
        ]
    }

    /// The comparison of the numbers `measured` gave.
    pub fn from_measured(f: [f64; 6]) -> Comparison {
        Comparison {
            torque_b_pair: f[0],
            torque_b_single: f[1],
            power_b_pair: f[2],
            power_b_single: f[3],
            torque_a_pair: f[4],
            power_a_pair: f[5],
        }
    }

    /// Every number summaries and scan.csv give, the differences included, by the
    /// name they give it (B and A become the planets' names in JSON, `rename_keys`),
    /// in scan.csv's column order.
    pub fn named(&self) -> [(&'static str, f64); 8] {
        [
            ("torque_B_pair", self.torque_b_pair),
            ("torque_B_single", self.torque_b_single),
            ("interference_B", self.interference_b()),
            ("torque_A_pair", self.torque_a_pair),
            ("power_B_pair", self.power_b_pair),
            ("power_B_single", self.power_b_single),
            (
                "power_interference_B",
                self.power_b_pair - self.power_b_single,
            ),
            ("power_A_pair", self.power_a_pair),
        ]
    }

    /// `named` as JSON fields.
    pub fn json_fields(&self) -> serde_json::Map<String, Value> {
        self.named()
            .into_iter()
            .map(|(k, v)| (k.to_string(), json!(v)))
            .collect()
    }
}

pub(crate) fn compare(
    run: &EnsembleRun,
    pair: usize,
    single: usize,
    r: &Roles,
) -> Result<Comparison> {
    let kb = body_index(&run.ens, pair, &r.b)?;
    let ka = body_index(&run.ens, pair, &r.a)?;
    let kbs = body_index(&run.ens, single, &r.b)?;
    let (tbp, pbp) = means(&run.windows, pair, kb);
    let (tbs, pbs) = means(&run.windows, single, kbs);
    let (tap, pap) = means(&run.windows, pair, ka);
    Ok(Comparison {
        torque_b_pair: tbp,
        torque_b_single: tbs,
        power_b_pair: pbp,
        power_b_single: pbs,
        torque_a_pair: tap,
        power_a_pair: pap,
    })
}

pub(crate) fn member_json(name: &str, c: &Config) -> Value {
    let axes = c.planet_semi_major_axes().unwrap_or_default();
    json!({
        "name": name,
        "planets": c.planets.iter().zip(&axes).map(|(p, a)| json!({
            "name": p.name, "mass": p.mass, "a": a, "e": p.e,
            "varpi": p.varpi, "lambda0": p.lambda0,
        })).collect::<Vec<_>>(),
        "passives": c.passives.iter().map(|p| json!({
            "name": p.name, "a": p.a, "e": p.e, "varpi": p.varpi,
            "lambda0": p.lambda0, "mu_for_mean_motion": p.mu,
        })).collect::<Vec<_>>(),
    })
}

pub(crate) fn roles_json(r: &Roles) -> Value {
    json!({
        "inner_B": r.b, "outer_A": r.a, "a_B": r.a_b, "a_A": r.a_a,
        "period_ratio": r.period_ratio, "m": r.m, "near_resonance": r.near_resonance,
        "resonant_angle_Q": r.q,
        "ilr_A_radius": r.ilr_a,
        "ilr_A_note": "Keplerian: a_A ((m-1)/m)^(2/3)",
        "resonance_width": r.resonance_width,
    })
}

/// The four members of `lindblad interference` for a pair configuration: the pair, B
/// alone, A alone and the empty disc (the passive particles' reference).
pub fn interference_members(cfg: &Config) -> Result<(Roles, Vec<Config>)> {
    let r = roles(cfg)?;
    let members = vec![
        cfg.clone(),
        single_inner(cfg, &r)?,
        single_outer(cfg, &r)?,
        empty_disc(cfg, &r)?,
    ];
    Ok((r, members))
}

/// A window's statistics as summary.json writes them.
pub(crate) fn stats_json(s: &WindowStats) -> Value {
    json!({"mean": s.mean, "rms_instantaneous": s.rms, "stderr": s.stderr, "intervals": s.intervals})
}

/// Keys written with the placeholders B and A get the planets' names.
pub(crate) fn rename_keys(v: Value, r: &Roles) -> Value {
    let Value::Object(m) = v else { return v };
    let mut out = serde_json::Map::new();
    for (k, x) in m {
        let parts: Vec<String> = k
            .split('_')
            .map(|p| match p {
                "B" => r.b.clone(),
                "A" => r.a.clone(),
                p => p.to_string(),
            })
            .collect();
        let key = if k.starts_with("torque_")
            || k.starts_with("power_")
            || k.starts_with("interference_")
            || k.starts_with("passive_")
        {
            parts.join("_")
        } else {
            k
        };
        out.insert(key, x);
    }
    Value::Object(out)
}
