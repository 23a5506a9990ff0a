//! `--set key=value` and the shorthand flags, applied to the TOML tree; and the
//! key check that names a misspelt key by its full dotted path before serde sees it.
//!
//! The tree is edited, not the `Config`, so an override goes through the same
//! parsing and validation as a file. Planets and passives (TOML arrays of tables
//! `planet` and `passive`) are addressed by `name` (`planet.B.e`) or by index
//! (`planet.0.e`).
use crate::error::{Error, Result};
use toml::Value;

/// The flags `--grid NRxNPHI`, `--orbits N`, `--window T0:T1`.
pub struct Shorthands {
    pub grid: Option<String>,
    pub orbits: Option<f64>,
    pub window: Option<String>,
}

/// What a field holds, for int↔float coercion and bare-word strings.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub enum Kind {
    Int,
    Float,
    /// `[f64; 2]`.
    FloatPair,
    Bool,
    /// Strings and enums: a bare word is taken as the string itself.
    Str,
}

use Kind::*;

/// Every section and its fields. Kept in step with the structs by a unit test.
pub(super) const SCHEMA: &[(&str, &[(&str, Kind)])] = &[
    (
        "grid",
        &[
            ("nr", Int),
            ("nphi", Int),
            ("r_min", Float),
            ("r_max", Float),
        ],
    ),
    (
        "disc",
        &[
            ("aspect_ratio", Float),
            ("flaring_index", Float),
            ("sigma0", Float),
            ("sigma_slope", Float),
            ("alpha", Float),
            ("nu", Float),
        ],
    ),
    (
        "damping",
        &[("enabled", Bool), ("zone", Float), ("tau", Float)],
    ),
    (
        "numerics",
        &[
            ("cfl", Float),
            ("artificial_viscosity", Float),
            ("orbital_advection", Bool),
            ("frame_rotation", Float),
            ("precision", Str),
            ("boundary", Str),
            ("subcell_remap", Str),
            ("spectral_reach", Float),
            ("fixed_dt", Float),
            ("disc_indirect_term", Bool),
            ("multirate", Int),
        ],
    ),
    (
        "planet",
        &[
            ("name", Str),
            ("mass", Float),
            ("a", Float),
            ("period_ratio", Float),
            ("relative_to", Str),
            ("e", Float),
            ("varpi", Float),
            ("lambda0", Float),
            ("softening", Float),
        ],
    ),
    (
        "passive",
        &[
            ("name", Str),
            ("shadow", Str),
            ("a", Float),
            ("e", Float),
            ("varpi", Float),
            ("lambda0", Float),
            ("softening", Float),
            ("mu", Float),
        ],
    ),
    (
        "run",
        &[
            ("orbits", Float),
            ("output_every", Float),
            ("window", FloatPair),
            ("torque_samples_per_orbit", Int),
        ],
    ),
    (
        "output",
        &[
            ("snapshots", Bool),
            ("frames", Bool),
            ("frame_range", Float),
            ("frame_size", Int),
        ],
    ),
];

/// The sections that are arrays of tables addressed by name.
const ARRAYS: &[&str] = &["planet", "passive"];

fn section_names() -> String {
    SCHEMA
        .iter()
        .map(|(s, _)| *s)
        .collect::<Vec<_>>()
        .join(", ")
}

fn fields_of(section: &str) -> Option<&'static [(&'static str, Kind)]> {
    SCHEMA.iter().find(|(s, _)| *s == section).map(|(_, f)| *f)
}

fn field_kind(section: &str, field: &str, key: &str) -> Result<Kind> {
    let fields = fields_of(section).ok_or_else(|| unknown_section(section))?;
    fields
        .iter()
        .find(|(f, _)| *f == field)
        .map(|(_, k)| *k)
        .ok_or_else(|| {
            let names: Vec<&str> = fields.iter().map(|(f, _)| *f).collect();
            Error::Input(format!(
                "unknown key `{key}`: `{section}` has the fields {}",
                names.join(", ")
            ))
        })
}

fn unknown_section(section: &str) -> Error {
    Error::Input(format!(
        "unknown section `{section}`: the sections are {}",
        section_names()
    ))
}

/// How an entry of `planet`/`passive` is named in messages: by name, else by index.
pub(super) fn entry_label(entry: &Value, index: usize) -> String {
    match entry.get("name").and_then(Value::as_str) {
        Some(n) if !n.is_empty() => n.to_string(),
        _ => index.to_string(),
    }
}

/// One `--set KEY=VALUE` as both configurations (hydro and dynamics) read it: the
/// trimmed key, its dot-separated parts (none empty) and the trimmed value text. An
/// empty text (`KEY=`) removes the key (`put` with `None`).
#[derive(Debug, Clone, PartialEq)]
pub struct SetArg<'a> {
    pub key: &'a str,
    pub parts: Vec<&'a str>,
    pub text: &'a str,
}

/// Split one `--set KEY=VALUE`; `example` is the form the message offers when there is
/// no `=` or a part of the key is empty (e.g. `planet.B.e=0.03`).
pub fn split_set<'a>(kv: &'a str, example: &str) -> Result<SetArg<'a>> {
    let bad = || Error::field("--set", kv, &format!("expected KEY=VALUE, e.g. {example}"));
    let (key, text) = kv.split_once('=').ok_or_else(bad)?;
    let key = key.trim();
    let parts = dotted_parts(key).ok_or_else(|| {
        Error::field(
            "--set",
            kv,
            &format!("expected a dotted key before `=`, e.g. {example}"),
        )
    })?;
    Ok(SetArg {
        key,
        parts,
        text: text.trim(),
    })
}

/// A dotted key's parts, `None` where one is empty (`initial..e`, `.e`, ``): the
/// check every `--set` key goes through.
pub fn dotted_parts(key: &str) -> Option<Vec<&str>> {
    let parts: Vec<&str> = key.split('.').collect();
    (!parts.iter().any(|p| p.is_empty())).then_some(parts)
}

/// The table at `path` below `root`, each missing table on the way created; an error
/// naming `key` where a step is something else than a table.
pub fn table_at<'a>(
    root: &'a mut toml::Table,
    path: &[&str],
    key: &str,
) -> Result<&'a mut toml::Table> {
    let mut table = root;
    for p in path {
        let entry = table
            .entry(p.to_string())
            .or_insert_with(|| Value::Table(toml::Table::new()));
        table = entry
            .as_table_mut()
            .ok_or_else(|| Error::Input(format!("`{key}`: `{p}` must be a table ([{p}])")))?;
    }
    Ok(table)
}

/// The edit every `--set` ends in: the fields `replaced` (the alternatives to `field`,
/// which the user's choice overrides) removed, then `field` set to `value`, or
/// removed with `None` so that it takes its default.
pub fn put(table: &mut toml::Table, field: &str, value: Option<Value>, replaced: &[&str]) {
    match value {
        None => {
            table.remove(field);
        }
        Some(v) => {
            for other in replaced {
                table.remove(*other);
            }
            table.insert(field.to_string(), v);
        }
    }
}

/// Most values one `--vary KEY=FROM:TO:N` makes.
pub const VARY_MAX: usize = 100_000;

/// One `--vary` spec of the scans (`scan`, `evolve-map`): `KEY=FROM:TO:N`, N evenly
/// spaced numbers with both ends (FROM and TO finite, 1 ≤ N ≤ `VARY_MAX`), or
/// `KEY=V1,V2,…`. Returns the trimmed key and each value's text, as a `--set` of the
/// key would take it (a range's numbers in Rust's shortest form that reads back the
/// same f64).
pub fn vary_values(spec: &str) -> Result<(String, Vec<String>)> {
    let form = "KEY=FROM:TO:N or KEY=V1,V2,…";
    let (key, rest) = spec
        .split_once('=')
        .ok_or_else(|| Error::field("--vary", spec, form))?;
    let key = key.trim();
    if key.is_empty() {
        return Err(Error::field("--vary", spec, form));
    }
    let parts: Vec<&str> = rest.split(':').collect();
    let values = match parts[..] {
        [from, to, n] => {
            let num = |s: &str| s.trim().parse::<f64>().ok().filter(|v| v.is_finite());
            let (Some(a), Some(b)) = (num(from), num(to)) else {
                return Err(Error::field("--vary", spec, "FROM and TO finite numbers"));
            };
            let n = n
                .trim()
                .parse::<usize>()
                .ok()
                .filter(|n| (1..=VARY_MAX).contains(n))
                .ok_or_else(|| {
                    Error::field("--vary", spec, &format!("N an integer 1 … {VARY_MAX}"))
                })?;
            (0..n)
                .map(|k| match n {
                    1 => format!("{a}"),
                    _ => format!("{}", a + (b - a) * k as f64 / (n - 1) as f64),
                })
                .collect()
        }
        [list] => {
            let v: Vec<String> = list.split(',').map(|s| s.trim().to_string()).collect();
            if v.iter().any(|s| s.is_empty()) {
                return Err(Error::field("--vary", spec, "no empty value in V1,V2,…"));
            }
            v
        }
        _ => return Err(Error::field("--vary", spec, form)),
    };
    Ok((key.to_string(), values))
}

/// The value of a `--set` for a field of this kind: a TOML value, or else a bare word
/// as a string; numbers made the type the field wants (`coerce`).
pub fn set_value(text: &str, kind: Kind) -> Value {
    coerce(parse_value(text, kind), kind)
}

/// Parse the right-hand side of `--set`: a TOML value, or else a bare word as a string.
fn parse_value(text: &str, kind: Kind) -> Value {
    let parsed = toml::from_str::<toml::Table>(&format!("v = {text}"))
        .ok()
        .filter(|t| t.len() == 1)
        .and_then(|mut t| t.remove("v"));
    match (parsed, kind) {
        // A string field takes the text itself unless it was quoted (`name=1` is "1").
        (Some(v @ Value::String(_)), _) => v,
        (_, Str) => Value::String(text.to_string()),
        (Some(v), _) => v,
        // Rust's float syntax is wider than TOML's (`.5`, `1.`).
        (None, Float) => text
            .parse::<f64>()
            .map(Value::Float)
            .unwrap_or_else(|_| Value::String(text.to_string())),
        (None, _) => Value::String(text.to_string()),
    }
}

/// Make a number the type the field wants: 5 → 5.0 for floats, 384.0 → 384 for integers.
pub(super) fn coerce(v: Value, kind: Kind) -> Value {
    match (kind, v) {
        (Float, Value::Integer(i)) => Value::Float(i as f64),
        (Int, Value::Float(x)) if x.fract() == 0.0 && x.abs() < 9.0e15 => Value::Integer(x as i64),
        (FloatPair, Value::Array(a)) => {
            Value::Array(a.into_iter().map(|x| coerce(x, Float)).collect())
        }
        (_, v) => v,
    }
}

fn root_table(value: &mut Value) -> Result<&mut toml::Table> {
    value
        .as_table_mut()
        .ok_or_else(|| Error::Input("the configuration is not a TOML table".into()))
}

/// The table of `planet.NAME` / `planet.INDEX`.
fn array_entry<'a>(
    root: &'a mut toml::Table,
    section: &str,
    which: &str,
    key: &str,
) -> Result<&'a mut toml::Table> {
    let entries: &mut Vec<Value> = match root.get_mut(section) {
        Some(Value::Array(a)) => a,
        Some(_) => {
            return Err(Error::Input(format!(
                "`{section}` must be an array of tables ([[{section}]])"
            )))
        }
        None => {
            return Err(Error::Input(format!(
                "unknown {section} `{which}` in `{key}`: the configuration has no [[{section}]]"
            )))
        }
    };
    let labels: Vec<String> = entries
        .iter()
        .enumerate()
        .map(|(k, e)| entry_label(e, k))
        .collect();
    let by_name = entries
        .iter()
        .position(|e| e.get("name").and_then(Value::as_str) == Some(which));
    let index = by_name.or_else(|| which.parse::<usize>().ok().filter(|&k| k < entries.len()));
    let Some(k) = index else {
        return Err(Error::Input(format!(
            "unknown {section} `{which}` in `{key}`: the {section}s are {} (or an index 0..{})",
            labels.join(", "),
            entries.len()
        )));
    };
    entries[k]
        .as_table_mut()
        .ok_or_else(|| Error::Input(format!("`{section}` entry {k} is not a table")))
}

/// Apply one `--set key=value` to a hydro configuration's tree: the key checked
/// against the schema (`SCHEMA`), a planet or passive found by name or index, then
/// `put`. An empty value (`key=`) removes the key, so the field takes its default (or
/// is unset: `--set disc.alpha= --set disc.nu=1e-5`).
pub fn apply_override(value: &mut Value, kv: &str) -> Result<()> {
    let SetArg { key, parts, text } = split_set(kv, "planet.B.e=0.03 or grid.nr=384")?;
    let section = parts[0];
    if fields_of(section).is_none() {
        return Err(unknown_section(section));
    }
    let root = root_table(value)?;
    let (table, field, kind) = if ARRAYS.contains(&section) {
        if parts.len() != 3 {
            return Err(Error::field(
                "--set",
                kv,
                &format!("expected {section}.NAME.FIELD (or {section}.INDEX.FIELD)"),
            ));
        }
        let kind = field_kind(section, parts[2], key)?;
        (array_entry(root, section, parts[1], key)?, parts[2], kind)
    } else {
        if parts.len() != 2 {
            return Err(Error::field(
                "--set",
                kv,
                &format!("expected {section}.FIELD"),
            ));
        }
        let kind = field_kind(section, parts[1], key)?;
        (table_at(root, &[section], key)?, parts[1], kind)
    };
    let v = (!text.is_empty()).then(|| set_value(text, kind));
    put(table, field, v, replaced_by(section, field));
    Ok(())
}

/// Fields that are alternatives to each other: a file must give one side only, and a
/// `--set` of one side replaces the other, so that what the user typed wins over what
/// a preset or file had (`--set planet.A.a=1.31` on a preset that places A by
/// `period_ratio`).
const ALTERNATIVES: &[(&str, &[&str], &[&str])] = &[
    ("planet", &["a"], &["period_ratio", "relative_to"]),
    ("disc", &["alpha"], &["nu"]),
];

/// The fields that setting `section.field` removes.
fn replaced_by(section: &str, field: &str) -> &'static [&'static str] {
    for (s, one, other) in ALTERNATIVES {
        if *s != section {
            continue;
        }
        if one.contains(&field) {
            return other;
        }
        if other.contains(&field) {
            return one;
        }
    }
    &[]
}

/// A shorthand flag's edit: `section.field` set as `--set` would (`put`).
fn set(value: &mut Value, section: &str, field: &str, v: Value) -> Result<()> {
    let key = format!("{section}.{field}");
    let table = table_at(root_table(value)?, &[section], &key)?;
    put(table, field, Some(v), replaced_by(section, field));
    Ok(())
}

/// `--grid NRxNPHI`, `--orbits N`, `--window T0:T1`, applied before any `--set`.
pub fn apply_shorthands(value: &mut Value, s: &Shorthands) -> Result<()> {
    if let Some(g) = &s.grid {
        let bad = || Error::field("--grid", g, "expected NRxNPHI, two integers, e.g. 384x640");
        let (nr, nphi) = g.trim().split_once(['x', 'X']).ok_or_else(bad)?;
        let nr: u32 = nr.trim().parse().map_err(|_| bad())?;
        let nphi: u32 = nphi.trim().parse().map_err(|_| bad())?;
        set(value, "grid", "nr", Value::Integer(nr.into()))?;
        set(value, "grid", "nphi", Value::Integer(nphi.into()))?;
    }
    if let Some(n) = s.orbits {
        set(value, "run", "orbits", Value::Float(n))?;
    }
    if let Some(w) = &s.window {
        let bad = || Error::field("--window", w, "expected T0:T1 in orbits, e.g. 950:1050");
        let (t0, t1) = w.trim().split_once(':').ok_or_else(bad)?;
        let t0: f64 = t0.trim().parse().map_err(|_| bad())?;
        let t1: f64 = t1.trim().parse().map_err(|_| bad())?;
        set(
            value,
            "run",
            "window",
            Value::Array(vec![Value::Float(t0), Value::Float(t1)]),
        )?;
    }
    Ok(())
}

/// Check every key of a tree against the schema, naming an unknown one by its full
/// dotted path (`planet.B.eccentricity`), and coerce integers written for float
/// fields (`orbits = 20`) to floats.
pub(super) fn check_and_normalise(value: &mut Value) -> Result<()> {
    let root = root_table(value)?;
    for (section, v) in root.iter_mut() {
        if fields_of(section).is_none() {
            return Err(unknown_section(section));
        }
        if ARRAYS.contains(&section.as_str()) {
            let Value::Array(entries) = v else {
                return Err(Error::Input(format!(
                    "`{section}` must be an array of tables ([[{section}]])"
                )));
            };
            for (k, e) in entries.iter_mut().enumerate() {
                let label = entry_label(e, k);
                let Value::Table(t) = e else {
                    return Err(Error::Input(format!(
                        "`{section}` entry {k} must be a table ([[{section}]])"
                    )));
                };
                normalise_table(section, &format!("{section}.{label}"), t)?;
            }
        } else {
            let Value::Table(t) = v else {
                return Err(Error::Input(format!(
                    "`{section}` must be a table ([{section}])"
                )));
            };
            normalise_table(section, section, t)?;
        }
    }
    Ok(())
}

fn normalise_table(section: &str, prefix: &str, t: &mut toml::Table) -> Result<()> {
    for (field, v) in t.iter_mut() {
        let kind = field_kind(section, field, &format!("{prefix}.{field}"))?;
        *v = coerce(std::mem::replace(v, Value::Boolean(false)), kind);
    }
    Ok(())
}

/// After serde rejected the tree, find the first leaf it rejects on its own, so the
/// message names the key and the value.
pub(super) fn locate_type_error(value: &Value) -> Option<Error> {
    let root = value.as_table()?;
    for (section, v) in root {
        let mut probes: Vec<(String, Value)> = Vec::new();
        match v {
            Value::Array(entries) if ARRAYS.contains(&section.as_str()) => {
                for (k, e) in entries.iter().enumerate() {
                    let label = entry_label(e, k);
                    for (field, x) in e.as_table()? {
                        let mut t = toml::Table::new();
                        t.insert(field.clone(), x.clone());
                        let mut r = toml::Table::new();
                        r.insert(section.clone(), Value::Array(vec![Value::Table(t)]));
                        probes.push((format!("{section}.{label}.{field}"), Value::Table(r)));
                    }
                }
            }
            Value::Table(fields) => {
                for (field, x) in fields {
                    let mut t = toml::Table::new();
                    t.insert(field.clone(), x.clone());
                    let mut r = toml::Table::new();
                    r.insert(section.clone(), Value::Table(t));
                    probes.push((format!("{section}.{field}"), Value::Table(r)));
                }
            }
            _ => {}
        }
        for (key, probe) in probes {
            if let Err(e) = probe.try_into::<super::Config>() {
                let leaf = leaf_of(value, &key)
                    .map(|v| v.to_string())
                    .unwrap_or_default();
                return Some(Error::field(&key, leaf, e.message()));
            }
        }
    }
    None
}

fn leaf_of<'a>(value: &'a Value, key: &str) -> Option<&'a Value> {
    let parts: Vec<&str> = key.split('.').collect();
    let sec = value.get(parts[0])?;
    match parts.len() {
        2 => sec.get(parts[1]),
        3 => {
            let entries = sec.as_array()?;
            entries
                .iter()
                .enumerate()
                .find(|(k, e)| entry_label(e, *k) == parts[1])
                .and_then(|(_, e)| e.get(parts[2]))
        }
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::{Config, Passive, Planet};

    /// Both forms of `--vary`, and every malformed spec
    /// refused with the spec and what is allowed.
    #[test]
    fn vary_makes_ranges_and_lists_or_says_what_is_wrong() {
        let (k, v) = vary_values(" planet.A.mass = 1:2:5").unwrap();
        assert_eq!(k, "planet.A.mass");
        assert_eq!(v, ["1", "1.25", "1.5", "1.75", "2"]);
        assert_eq!(vary_values("x=2:9:1").unwrap().1, ["2"]);
        assert_eq!(
            vary_values("tau=inf, -0.1,name").unwrap().1,
            ["inf", "-0.1", "name"]
        );
        for (bad, says) in [
            ("x", "KEY=FROM:TO:N"),
            ("=1,2", "KEY=FROM:TO:N"),
            ("x=1:2", "KEY=FROM:TO:N"),
            ("x=1:inf:3", "finite"),
            ("x=1:2:0", "N an integer 1"),
            ("x=1:2:100001", "N an integer 1"),
            ("x=1,,2", "no empty value"),
        ] {
            let e = vary_values(bad).unwrap_err().to_string();
            assert!(e.contains(bad) && e.contains(says), "{bad}: {e}");
        }
    }

    fn tree(text: &str) -> Value {
        toml::from_str(text).unwrap()
    }

    /// The schema table lists exactly the fields the structs serialise.
    #[test]
    fn schema_matches_structs() {
        let mut c = Config::default();
        c.disc.nu = Some(1e-5);
        c.numerics.fixed_dt = Some(1e-3);
        c.run.window = Some([1.0, 2.0]);
        c.output.frame_range = Some(0.1);
        c.planets.push(Planet {
            name: "B".into(),
            a: Some(1.0),
            period_ratio: Some(2.0),
            relative_to: Some("B".into()),
            ..Planet::default()
        });
        c.passives.push(Passive {
            name: "p".into(),
            shadow: Some("B".into()),
            a: Some(1.0),
            softening: Some(0.6),
            mu: Some(1e-5),
            ..Passive::default()
        });
        let v = Value::try_from(&c).unwrap();
        let root = v.as_table().unwrap();
        let mut sections: Vec<&str> = root.keys().map(String::as_str).collect();
        let mut expected: Vec<&str> = SCHEMA.iter().map(|(s, _)| *s).collect();
        sections.sort();
        expected.sort();
        assert_eq!(sections, expected);
        for (section, fields) in SCHEMA {
            let t = match &root[*section] {
                Value::Array(a) => a[0].as_table().unwrap(),
                x => x.as_table().unwrap(),
            };
            let mut got: Vec<&str> = t.keys().map(String::as_str).collect();
            let mut want: Vec<&str> = fields.iter().map(|(f, _)| *f).collect();
            got.sort();
            want.sort();
            assert_eq!(got, want, "section {section}");
            for (f, kind) in *fields {
                let ok = matches!(
                    (kind, &t[*f]),
                    (Int, Value::Integer(_))
                        | (Float, Value::Float(_))
                        | (FloatPair, Value::Array(_))
                        | (Bool, Value::Boolean(_))
                        | (Str, Value::String(_))
                );
                assert!(ok, "{section}.{f}: {kind:?} vs {}", t[*f]);
            }
        }
    }

    #[test]
    fn bare_word_and_quoted_strings() {
        let mut v = tree("[[planet]]\nname = \"B\"\n");
        apply_override(&mut v, "numerics.precision=f64").unwrap();
        apply_override(&mut v, "planet.B.name=\"1\"").unwrap();
        assert_eq!(v["numerics"]["precision"].as_str(), Some("f64"));
        assert_eq!(v["planet"][0]["name"].as_str(), Some("1"));
        apply_override(&mut v, "planet.0.name=7").unwrap();
        assert_eq!(v["planet"][0]["name"].as_str(), Some("7"));
    }

    #[test]
    fn empty_value_removes_key() {
        let mut v = tree("[disc]\nalpha = 0.01\n");
        apply_override(&mut v, "disc.alpha=").unwrap();
        assert!(v["disc"].get("alpha").is_none());
    }

    #[test]
    fn coercion() {
        let mut v = tree("");
        apply_override(&mut v, "grid.nr=384.0").unwrap();
        apply_override(&mut v, "run.orbits=5").unwrap();
        apply_override(&mut v, "disc.sigma0=.5").unwrap();
        apply_override(&mut v, "run.window=[1, 2.5]").unwrap();
        assert_eq!(v["grid"]["nr"], Value::Integer(384));
        assert_eq!(v["run"]["orbits"], Value::Float(5.0));
        assert_eq!(v["disc"]["sigma0"], Value::Float(0.5));
        assert_eq!(
            v["run"]["window"],
            Value::Array(vec![Value::Float(1.0), Value::Float(2.5)])
        );
    }
}
