//! The dynamics configuration: its own TOML schema (one file per run or preset).
//!
//! Keys for `--set`/`--vary` are the dotted TOML paths below (`tau_n_over_tau_e`,
//! `initial.e`, `run.t_end`, …). Rates that a figure states as ratios can be given
//! as ratios; each such group is exclusive, and setting one member from the
//! command line removes the others, so `--set tau_e=500` on a preset that used
//! `tau_n_over_tau_e` does what it says. `inf` (a TOML float) switches a
//! time-scale off. Overrides edit the TOML tree before deserialisation, so they go
//! through the same parsing and validation as a file, and through the hydro
//! configuration's `--set` machinery (`config::split_set`, `set_value`, `table_at`,
//! `put`); only the key check differs, as this schema is serde's alone.

use crate::config::{self, Kind};
use crate::error::{Error, Result};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

fn inf() -> f64 {
    f64::INFINITY
}
fn two() -> u32 {
    2
}
fn three() -> f64 {
    3.0
}
fn one() -> f64 {
    1.0
}

/// Mutually exclusive keys (same table): the ways of giving one time-scale.
pub const GROUPS: &[&[&str]] = &[
    &["tau_e", "tau_n_over_tau_e"],
    &["tau_0", "tau_0_over_tau_n", "tau0_beta0_mu_n"],
    &["tau_eb", "tau_eb_over_tau_na"],
    &["tau_ea", "tau_ea_over_tau_na"],
    &["tau_0", "tau_0_over_tau_na"],
];

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunConfig {
    /// End time in the model's time unit.
    #[serde(default = "default_t_end")]
    pub t_end: f64,
    /// Rows of the CSV time series (uniform in t).
    #[serde(default = "default_samples")]
    pub samples: usize,
    /// Fraction of the run, at its end, over which means and the state are taken.
    #[serde(default = "default_average_last")]
    pub average_last: f64,
    /// Uniform samples inside that window for means and classification.
    #[serde(default = "default_stat_samples")]
    pub stat_samples: usize,
    #[serde(default = "default_rtol")]
    pub rtol: f64,
    #[serde(default = "default_atol")]
    pub atol: f64,
    /// `escaped` when the fitted period-ratio drift across the window exceeds this.
    #[serde(default = "default_escape_drift")]
    pub escape_drift: f64,
    /// `fixed-point` when the range of Q (rad) in the window is below this…
    #[serde(default = "default_fixed_q_range")]
    pub fixed_q_range: f64,
    /// …and (e_max − e_min)/e_mean is below this.
    #[serde(default = "default_fixed_e_rel_range")]
    pub fixed_e_rel_range: f64,
}
fn default_t_end() -> f64 {
    5e4
}
fn default_samples() -> usize {
    4000
}
fn default_average_last() -> f64 {
    0.2
}
fn default_stat_samples() -> usize {
    20000
}
fn default_rtol() -> f64 {
    1e-10
}
fn default_atol() -> f64 {
    1e-13
}
fn default_escape_drift() -> f64 {
    2e-3
}
fn default_fixed_q_range() -> f64 {
    0.1
}
fn default_fixed_e_rel_range() -> f64 {
    0.1
}
impl Default for RunConfig {
    fn default() -> Self {
        toml::from_str("").expect("defaults")
    }
}

/// Initial state of the single-planet model.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SingleInitial {
    /// n/n' = P'/P (outer over inner period).
    pub period_ratio: f64,
    pub e: f64,
    /// Resonant angle Q = mλ' − (m−1)λ − ϖ (rad).
    pub q: f64,
    /// ϖ of the inner planet (rad).
    pub varpi: f64,
}

/// Eq. (dne): one planet (B, inner) near the m:(m−1) resonance with a fixed
/// outer companion of mass μ' and mean motion n'. Time unit 1/n' unless n' ≠ 1.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SingleConfig {
    pub model: String,
    #[serde(default)]
    pub description: String,
    #[serde(default = "two")]
    pub m: u32,
    pub mu_prime: f64,
    /// Default 0.8 (m − 1).
    pub beta0: Option<f64>,
    #[serde(default = "three")]
    pub p: f64,
    #[serde(default = "one")]
    pub n_prime: f64,
    #[serde(default = "inf")]
    pub tau_n: f64,
    pub tau_e: Option<f64>,
    pub tau_n_over_tau_e: Option<f64>,
    pub tau_0: Option<f64>,
    pub tau_0_over_tau_n: Option<f64>,
    /// τ0 β0 μ' n' (Fig. array's ±20).
    pub tau0_beta0_mu_n: Option<f64>,
    pub initial: SingleInitial,
    #[serde(default)]
    pub run: RunConfig,
    #[serde(default)]
    pub map: Option<MapConfig>,
    #[serde(default, rename = "case")]
    pub cases: Vec<Case>,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PairInitial {
    /// n_B/n_A = P_A/P_B.
    pub period_ratio: f64,
    /// n_A in rad per time unit.
    pub n_a: f64,
    pub e_b: f64,
    pub e_a: f64,
    /// φ_B = ϑ − ϖ_B (rad).
    pub q_b: f64,
    pub varpi_b: f64,
    pub varpi_a: f64,
}

/// Eqs. (both) and (theta): the 2:1 pair, both planets evolving.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PairConfig {
    pub model: String,
    #[serde(default)]
    pub description: String,
    #[serde(default = "default_pair_unit")]
    pub time_unit: String,
    pub mu_a: f64,
    #[serde(default)]
    pub mu_b: f64,
    #[serde(default = "inf")]
    pub tau_na: f64,
    #[serde(default = "inf")]
    pub tau_nb: f64,
    pub tau_ea: Option<f64>,
    pub tau_ea_over_tau_na: Option<f64>,
    pub tau_eb: Option<f64>,
    pub tau_eb_over_tau_na: Option<f64>,
    pub tau_0: Option<f64>,
    pub tau_0_over_tau_na: Option<f64>,
    pub initial: PairInitial,
    #[serde(default)]
    pub run: RunConfig,
    #[serde(default)]
    pub map: Option<MapConfig>,
    #[serde(default, rename = "case")]
    pub cases: Vec<Case>,
}
fn default_pair_unit() -> String {
    "yr".into()
}

/// Default `--vary` list for `evolve-map` (Fig. array4).
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MapConfig {
    pub vary: Vec<String>,
}

/// One more trajectory of the same figure: overrides on top of the file.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Case {
    pub label: String,
    #[serde(default)]
    pub set: BTreeMap<String, toml::Value>,
}

/// Resolved single-model parameters; inverse times, 0 = term off.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct SingleParams {
    pub m: u32,
    pub mu_prime: f64,
    pub beta0: f64,
    pub p: f64,
    pub n_prime: f64,
    pub inv_tau_n: f64,
    pub inv_tau_e: f64,
    pub inv_tau_0: f64,
}

#[derive(Debug, Clone, Copy, Serialize)]
pub struct PairParams {
    pub mu_a: f64,
    pub mu_b: f64,
    pub inv_tau_na: f64,
    pub inv_tau_nb: f64,
    pub inv_tau_ea: f64,
    pub inv_tau_eb: f64,
    pub inv_tau_0: f64,
}

/// A validated configuration of either model.
#[derive(Debug, Clone)]
pub enum ModelConfig {
    Single(SingleConfig),
    Pair(PairConfig),
}

impl ModelConfig {
    pub fn name(&self) -> &'static str {
        match self {
            ModelConfig::Single(_) => "single",
            ModelConfig::Pair(_) => "pair",
        }
    }
    pub fn run(&self) -> &RunConfig {
        match self {
            ModelConfig::Single(c) => &c.run,
            ModelConfig::Pair(c) => &c.run,
        }
    }
    pub fn description(&self) -> &str {
        match self {
            ModelConfig::Single(c) => &c.description,
            ModelConfig::Pair(c) => &c.description,
        }
    }
    pub fn map(&self) -> Option<&MapConfig> {
        match self {
            ModelConfig::Single(c) => c.map.as_ref(),
            ModelConfig::Pair(c) => c.map.as_ref(),
        }
    }
    pub fn cases(&self) -> &[Case] {
        match self {
            ModelConfig::Single(c) => &c.cases,
            ModelConfig::Pair(c) => &c.cases,
        }
    }
    /// Commensurability m/(m−1) of the period ratio.
    pub fn resonance(&self) -> f64 {
        match self {
            ModelConfig::Single(c) => c.m as f64 / (c.m as f64 - 1.0),
            ModelConfig::Pair(_) => 2.0,
        }
    }
    pub fn time_unit(&self) -> String {
        match self {
            ModelConfig::Single(c) => {
                if c.n_prime == 1.0 {
                    "1/n' (n' = 1)".into()
                } else {
                    format!("model unit, n' = {}", c.n_prime)
                }
            }
            ModelConfig::Pair(c) => c.time_unit.clone(),
        }
    }
}

fn positive_time(field: &str, v: f64) -> Result<f64> {
    // Inverse time; +inf → 0 (off).
    if v.is_nan() || v <= 0.0 {
        return Err(Error::field(
            field,
            v,
            "a time > 0 (inf switches the term off)",
        ));
    }
    Ok(1.0 / v)
}

fn signed_time(field: &str, v: f64) -> Result<f64> {
    if v.is_nan() || v == 0.0 {
        return Err(Error::field(
            field,
            v,
            "a non-zero time of either sign (±inf switches the term off)",
        ));
    }
    Ok(1.0 / v)
}

/// Which member of an exclusive group is set (index, value); more than one is an error.
fn one_of(fields: &[(&str, Option<f64>)]) -> Result<Option<(usize, f64)>> {
    let set: Vec<_> = fields
        .iter()
        .enumerate()
        .filter_map(|(i, f)| f.1.map(|v| (i, v)))
        .collect();
    if set.len() > 1 {
        let names: Vec<_> = fields.iter().map(|f| f.0).collect();
        return Err(Error::field(
            fields[set[1].0].0,
            set[1].1,
            &format!("give only one of {}", names.join(", ")),
        ));
    }
    Ok(set.first().copied())
}

fn check_range(field: &str, v: f64, lo: f64, hi: f64, allowed: &str) -> Result<()> {
    if !(v.is_finite() && v >= lo && v <= hi) {
        return Err(Error::field(field, v, allowed));
    }
    Ok(())
}

fn check_angle(field: &str, v: f64) -> Result<()> {
    check_range(field, v, -1e3, 1e3, "a finite angle in radians")
}

impl RunConfig {
    pub fn validate(&self) -> Result<()> {
        check_range("run.t_end", self.t_end, 1e-6, 1e10, "0 < t_end ≤ 1e10")?;
        if !(10..=1_000_000).contains(&self.samples) {
            return Err(Error::field("run.samples", self.samples, "10 … 1e6"));
        }
        if !(100..=10_000_000).contains(&self.stat_samples) {
            return Err(Error::field(
                "run.stat_samples",
                self.stat_samples,
                "100 … 1e7",
            ));
        }
        if !(self.average_last > 0.0 && self.average_last <= 1.0) {
            return Err(Error::field(
                "run.average_last",
                self.average_last,
                "0 < f ≤ 1",
            ));
        }
        check_range("run.rtol", self.rtol, 1e-14, 1e-3, "1e-14 ≤ rtol ≤ 1e-3")?;
        check_range("run.atol", self.atol, 1e-300, 1e-3, "0 < atol ≤ 1e-3")?;
        check_range("run.escape_drift", self.escape_drift, 0.0, 10.0, "0 … 10")?;
        check_range(
            "run.fixed_q_range",
            self.fixed_q_range,
            0.0,
            7.0,
            "0 … 7 rad",
        )?;
        check_range(
            "run.fixed_e_rel_range",
            self.fixed_e_rel_range,
            0.0,
            10.0,
            "0 … 10",
        )?;
        Ok(())
    }
}

impl SingleConfig {
    pub fn params(&self) -> Result<SingleParams> {
        if self.model != "single" {
            return Err(Error::field("model", &self.model, "\"single\""));
        }
        if !(2..=20).contains(&self.m) {
            return Err(Error::field(
                "m",
                self.m,
                "an integer 2 … 20 (m:(m−1) resonance)",
            ));
        }
        check_range("mu_prime", self.mu_prime, 1e-12, 0.1, "1e-12 ≤ μ' ≤ 0.1")?;
        let beta0 = self.beta0.unwrap_or(0.8 * (self.m as f64 - 1.0));
        check_range("beta0", beta0, 1e-6, 1e3, "0 < β0 ≤ 1e3")?;
        check_range("p", self.p, -1e3, 1e3, "a finite number")?;
        check_range("n_prime", self.n_prime, 1e-12, 1e12, "n' > 0")?;
        let inv_tau_n = positive_time("tau_n", self.tau_n)?;
        let inv_tau_e = match one_of(&[
            ("tau_e", self.tau_e),
            ("tau_n_over_tau_e", self.tau_n_over_tau_e),
        ])? {
            None => 0.0,
            Some((0, v)) => positive_time("tau_e", v)?,
            Some((_, r)) => {
                check_range("tau_n_over_tau_e", r, 1e-9, 1e12, "a finite ratio > 0")?;
                r * inv_tau_n
            }
        };
        let inv_tau_0 = match one_of(&[
            ("tau_0", self.tau_0),
            ("tau_0_over_tau_n", self.tau_0_over_tau_n),
            ("tau0_beta0_mu_n", self.tau0_beta0_mu_n),
        ])? {
            None => 0.0,
            Some((0, v)) => signed_time("tau_0", v)?,
            Some((1, r)) => signed_time("tau_0_over_tau_n", r)? * inv_tau_n,
            Some((_, x)) => {
                signed_time("tau0_beta0_mu_n", x)? * beta0 * self.mu_prime * self.n_prime
            }
        };
        let i = &self.initial;
        check_range(
            "initial.period_ratio",
            i.period_ratio,
            1.0 + 1e-6,
            10.0,
            "1 < n/n' ≤ 10",
        )?;
        check_range("initial.e", i.e, 0.0, 0.9, "0 ≤ e ≤ 0.9")?;
        check_angle("initial.q", i.q)?;
        check_angle("initial.varpi", i.varpi)?;
        self.run.validate()?;
        Ok(SingleParams {
            m: self.m,
            mu_prime: self.mu_prime,
            beta0,
            p: self.p,
            n_prime: self.n_prime,
            inv_tau_n,
            inv_tau_e,
            inv_tau_0,
        })
    }
}

impl PairConfig {
    pub fn params(&self) -> Result<PairParams> {
        if self.model != "pair" {
            return Err(Error::field("model", &self.model, "\"pair\""));
        }
        check_range("mu_a", self.mu_a, 0.0, 0.1, "0 ≤ μ_A ≤ 0.1")?;
        check_range("mu_b", self.mu_b, 0.0, 0.1, "0 ≤ μ_B ≤ 0.1")?;
        if self.time_unit.is_empty() || self.time_unit.len() > 40 {
            return Err(Error::field("time_unit", &self.time_unit, "a short label"));
        }
        let inv_tau_na = positive_time("tau_na", self.tau_na)?;
        let inv_tau_nb = positive_time("tau_nb", self.tau_nb)?;
        let by_ratio = |name: &str, r: f64| -> Result<f64> {
            check_range(name, r, 1e-12, 1e12, "a finite ratio > 0")?;
            Ok(inv_tau_na / r)
        };
        let inv_tau_eb = match one_of(&[
            ("tau_eb", self.tau_eb),
            ("tau_eb_over_tau_na", self.tau_eb_over_tau_na),
        ])? {
            None => 0.0,
            Some((0, v)) => positive_time("tau_eb", v)?,
            Some((_, r)) => by_ratio("tau_eb_over_tau_na", r)?,
        };
        let inv_tau_ea = match one_of(&[
            ("tau_ea", self.tau_ea),
            ("tau_ea_over_tau_na", self.tau_ea_over_tau_na),
        ])? {
            None => 0.0,
            Some((0, v)) => positive_time("tau_ea", v)?,
            Some((_, r)) => by_ratio("tau_ea_over_tau_na", r)?,
        };
        let inv_tau_0 = match one_of(&[
            ("tau_0", self.tau_0),
            ("tau_0_over_tau_na", self.tau_0_over_tau_na),
        ])? {
            None => 0.0,
            Some((0, v)) => signed_time("tau_0", v)?,
            Some((_, r)) => signed_time("tau_0_over_tau_na", r)? * inv_tau_na,
        };
        let i = &self.initial;
        check_range(
            "initial.period_ratio",
            i.period_ratio,
            1.0 + 1e-6,
            10.0,
            "1 < n_B/n_A ≤ 10",
        )?;
        check_range("initial.n_a", i.n_a, 1e-12, 1e12, "n_A > 0")?;
        check_range("initial.e_b", i.e_b, 0.0, 0.9, "0 ≤ e_B ≤ 0.9")?;
        check_range("initial.e_a", i.e_a, 0.0, 0.9, "0 ≤ e_A ≤ 0.9")?;
        check_angle("initial.q_b", i.q_b)?;
        check_angle("initial.varpi_b", i.varpi_b)?;
        check_angle("initial.varpi_a", i.varpi_a)?;
        self.run.validate()?;
        Ok(PairParams {
            mu_a: self.mu_a,
            mu_b: self.mu_b,
            inv_tau_na,
            inv_tau_nb,
            inv_tau_ea,
            inv_tau_eb,
            inv_tau_0,
        })
    }
}

/// The value of a `--set KEY=TEXT` (numbers, `inf`, booleans, strings in quotes, a bare
/// word as a string), parsed as the hydro configuration's are (`config::set_value`):
/// the keys in `INTEGER_KEYS` are integers, every other number a float.
pub fn parse_value(key: &str, text: &str) -> toml::Value {
    config::set_value(text, kind_of(key))
}

fn kind_of(key: &str) -> Kind {
    if INTEGER_KEYS.contains(&key) {
        Kind::Int
    } else {
        Kind::Float
    }
}

/// Set the dotted `key` in the tree as the hydro configuration's `--set` does
/// (`config::table_at`, `config::put`): the other members of its `GROUPS` removed,
/// an integer for a float key widened (a `[[case]]`'s values arrive parsed), `None`
/// removing the key. There is no schema to check the key against here: serde's
/// `deny_unknown_fields` names a misspelt one when the tree is read (`from_tree`).
pub fn set_key(tree: &mut toml::Table, key: &str, value: Option<toml::Value>) -> Result<()> {
    let Some(parts) = config::dotted_parts(key) else {
        return Err(Error::field(
            "--set",
            key,
            "a dotted key such as `initial.e`",
        ));
    };
    let (leaf, path) = parts.split_last().expect("split gives one part at least");
    let table = config::table_at(tree, path, key)?;
    let value = value.map(|v| match v {
        toml::Value::Integer(i) if kind_of(key) == Kind::Float => toml::Value::Float(i as f64),
        v => v,
    });
    let replaced: Vec<&str> = GROUPS
        .iter()
        .filter(|g| g.contains(leaf))
        .flat_map(|g| g.iter().copied().filter(|o| o != leaf))
        .collect();
    config::put(table, leaf, value, &replaced);
    Ok(())
}

const INTEGER_KEYS: &[&str] = &["m", "run.samples", "run.stat_samples"];

/// One `--set KEY=VALUE` (`config::split_set`): the key and its value
/// (`parse_value`), `None` for an empty value, which removes the key.
pub fn split_kv(kv: &str) -> Result<(String, Option<toml::Value>)> {
    let set = config::split_set(kv, "initial.e=0.05 or tau_e=500")?;
    let value = (!set.text.is_empty()).then(|| parse_value(set.key, set.text));
    Ok((set.key.to_string(), value))
}

/// Build a model configuration from TOML text plus overrides, validated.
pub fn load(text: &str, sets: &[(String, Option<toml::Value>)]) -> Result<ModelConfig> {
    let mut tree: toml::Table = toml::from_str(text)
        .map_err(|e| Error::field("config", "(toml)", &e.to_string().replace('\n', " ")))?;
    for (k, v) in sets {
        set_key(&mut tree, k, v.clone())?;
    }
    from_tree(tree)
}

pub fn from_tree(tree: toml::Table) -> Result<ModelConfig> {
    let model = tree
        .get("model")
        .and_then(|v| v.as_str())
        .unwrap_or("")
        .to_string();
    let de_err = |e: toml::de::Error| {
        Error::field("config", "(key)", &e.to_string().trim().replace('\n', " "))
    };
    let cfg = match model.as_str() {
        "single" => {
            let c: SingleConfig = toml::Value::Table(tree).try_into().map_err(de_err)?;
            c.params()?;
            ModelConfig::Single(c)
        }
        "pair" => {
            let c: PairConfig = toml::Value::Table(tree).try_into().map_err(de_err)?;
            c.params()?;
            ModelConfig::Pair(c)
        }
        other => return Err(Error::field("model", other, "\"single\" or \"pair\"")),
    };
    // Every case must be valid too, before anything is written.
    for case in cfg.cases() {
        case_config(&cfg, case)?;
    }
    Ok(cfg)
}

/// The configuration of one `[[case]]`: the base with the case's overrides, no cases.
pub fn case_config(base: &ModelConfig, case: &Case) -> Result<ModelConfig> {
    let mut tree = to_tree(base);
    tree.remove("case");
    for (k, v) in &case.set {
        set_key(&mut tree, k, Some(v.clone()))?;
    }
    from_tree(tree)
}

pub fn to_tree(cfg: &ModelConfig) -> toml::Table {
    let v = match cfg {
        ModelConfig::Single(c) => toml::Value::try_from(c),
        ModelConfig::Pair(c) => toml::Value::try_from(c),
    };
    match v.expect("serialisable") {
        toml::Value::Table(t) => t,
        _ => unreachable!(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const BASE: &str = r#"
model = "single"
mu_prime = 1e-4
tau_n = 1e5
tau_n_over_tau_e = 100
[initial]
period_ratio = 2.03
e = 0.001
q = 0.0
varpi = 0.0
"#;

    #[test]
    fn ratio_and_group_override() {
        let c = load(BASE, &[]).unwrap();
        let ModelConfig::Single(s) = &c else { panic!() };
        let p = s.params().unwrap();
        assert!((p.inv_tau_e - 1e-3).abs() < 1e-15);
        // Setting tau_e clears tau_n_over_tau_e instead of clashing.
        let c = load(BASE, &[split_kv("tau_e=500").unwrap()]).unwrap();
        let ModelConfig::Single(s) = &c else { panic!() };
        assert!((s.params().unwrap().inv_tau_e - 2e-3).abs() < 1e-15);
        let c = load(BASE, &[split_kv("tau_0_over_tau_n=inf").unwrap()]).unwrap();
        let ModelConfig::Single(s) = &c else { panic!() };
        assert_eq!(s.params().unwrap().inv_tau_0, 0.0);
    }

    #[test]
    fn an_empty_value_removes_the_key_as_for_the_hydro_configuration() {
        // BASE damps e through tau_n_over_tau_e; `KEY=` removes it, so no time-scale
        // of the group is left and e is not damped (1/τ_e = 0).
        let c = load(BASE, &[split_kv("tau_n_over_tau_e=").unwrap()]).unwrap();
        let ModelConfig::Single(s) = &c else { panic!() };
        assert_eq!(s.tau_n_over_tau_e, None);
        assert_eq!(s.params().unwrap().inv_tau_e, 0.0);
        // A key with an empty part is refused, from the command line and from a case.
        let e = split_kv("initial..e=1").unwrap_err();
        assert!(e.to_string().contains("initial..e"), "{e}");
        let mut tree = to_tree(&c);
        let e = set_key(&mut tree, "initial..e", Some(toml::Value::Float(1.0))).unwrap_err();
        assert!(e.to_string().contains("initial..e"), "{e}");
    }

    #[test]
    fn bad_input_names_the_field() {
        let e = load(BASE, &[split_kv("initial.e=2").unwrap()]).unwrap_err();
        assert!(e.to_string().contains("initial.e"), "{e}");
        assert_eq!(e.exit_code(), 2);
        let e = load(BASE, &[split_kv("tau_nn=3").unwrap()]).unwrap_err();
        assert!(e.to_string().contains("tau_nn"), "{e}");
        let e = load(BASE, &[split_kv("tau_n=-1").unwrap()]).unwrap_err();
        assert!(e.to_string().contains("tau_n"), "{e}");
    }
}
