//! FARGO3D's two text formats for a run's set-up, read and written: the parameter
//! file (`NAME value [comment]` per line, `#` comments, names case-insensitive;
//! FARGO3D's own `variables.par` is the same with upper-case names and one tab) and
//! the planet configuration (`Name Distance Mass Accretion FeelsDisk FeelsOthers`,
//! a planet on every line that starts with a letter), as `src/param.c` and
//! `src/psys.c` of FARGO3D read them.

use crate::error::{Error, Result};
use std::path::Path;

/// One `NAME value` line of a parameter file.
#[derive(Debug, Clone, PartialEq)]
pub struct Param {
    /// Upper case, as FARGO3D names its variables.
    pub name: String,
    /// As written: the first token after the name.
    pub value: String,
    /// Line number (1-based) in the file.
    pub line: usize,
}

/// A parameter file: its parameters in file order (a later line wins over an earlier).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ParFile {
    pub origin: String,
    pub params: Vec<Param>,
}

impl ParFile {
    pub fn parse(text: &str, origin: &str) -> Result<ParFile> {
        let mut params: Vec<Param> = Vec::new();
        for (k, raw) in text.lines().enumerate() {
            let line = raw.trim();
            if line.is_empty() || line.starts_with('#') {
                continue;
            }
            let mut tokens = line.split_whitespace();
            let name = tokens.next().unwrap_or_default().to_ascii_uppercase();
            let Some(value) = tokens.next() else {
                return Err(Error::Input(format!(
                    "{origin}, line {}: parameter `{name}` has no value (expected `NAME value`)",
                    k + 1
                )));
            };
            params.retain(|p| p.name != name);
            params.push(Param {
                name,
                value: value.to_string(),
                line: k + 1,
            });
        }
        Ok(ParFile {
            origin: origin.to_string(),
            params,
        })
    }

    pub fn read(path: &Path) -> Result<ParFile> {
        let text = std::fs::read_to_string(path).map_err(|e| {
            Error::Input(format!(
                "cannot read parameter file `{}`: {e}",
                path.display()
            ))
        })?;
        ParFile::parse(&text, &path.display().to_string())
    }

    pub fn get(&self, name: &str) -> Option<&Param> {
        self.params.iter().find(|p| p.name == name)
    }
}

/// One planet line of a FARGO3D planet configuration.
#[derive(Debug, Clone, PartialEq)]
pub struct PlanetLine {
    pub name: String,
    /// Initial orbital radius (the semi-major axis; FARGO3D starts at apocentre).
    pub distance: f64,
    /// M_p / M_star.
    pub mass: f64,
    pub accretion: f64,
    pub feels_disk: bool,
    pub feels_others: bool,
}

/// Parse a planet configuration (`planets/*.cfg`).
pub fn parse_planets(text: &str, origin: &str) -> Result<Vec<PlanetLine>> {
    let mut out = Vec::new();
    for (k, raw) in text.lines().enumerate() {
        if !raw.starts_with(|c: char| c.is_ascii_alphabetic()) {
            continue;
        }
        let t: Vec<&str> = raw.split_whitespace().collect();
        let bad = |what: &str| {
            Error::Input(format!(
                "{origin}, line {}: {what}; a planet line is `Name Distance Mass Accretion FeelsDisk FeelsOthers`",
                k + 1
            ))
        };
        if t.len() < 6 {
            return Err(bad(&format!("{} fields, expected 6", t.len())));
        }
        let num = |i: usize, what: &str| -> Result<f64> {
            t[i].parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .ok_or_else(|| bad(&format!("{what} `{}` is not a number", t[i])))
        };
        let yes_no = |i: usize, what: &str| -> Result<bool> {
            match t[i].to_ascii_lowercase().chars().next() {
                Some('y') => Ok(true),
                Some('n') => Ok(false),
                _ => Err(bad(&format!("{what} `{}` is not YES or NO", t[i]))),
            }
        };
        out.push(PlanetLine {
            name: t[0].to_string(),
            distance: num(1, "Distance")?,
            mass: num(2, "Mass")?,
            accretion: num(3, "Accretion")?,
            feels_disk: yes_no(4, "FeelsDisk")?,
            feels_others: yes_no(5, "FeelsOthers")?,
        });
    }
    Ok(out)
}

/// A value as FARGO3D's `variables.par` holds it.
#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    Real(f64),
    Int(i64),
    /// Booleans are written 1 / 0, as FARGO3D's ListVariables does.
    Bool(bool),
    Str(String),
}

impl std::fmt::Display for Value {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            // Shortest text that reads back to the same double (`{:?}` always has a
            // `.` or an exponent, so Python's float() and C's strtod take it).
            Value::Real(x) => write!(f, "{x:?}"),
            Value::Int(i) => write!(f, "{i}"),
            Value::Bool(b) => write!(f, "{}", *b as i32),
            Value::Str(s) => write!(f, "{s}"),
        }
    }
}

/// `variables.par`: one `NAME<TAB>value` line per parameter, names upper case.
pub fn write_variables(params: &[(&str, Value)]) -> String {
    let mut s = String::new();
    for (name, v) in params {
        s.push_str(&format!("{}\t{v}\n", name.to_ascii_uppercase()));
    }
    s
}

/// A planet configuration FARGO3D reads (`Name Distance Mass Accretion FeelsDisk FeelsOthers`).
pub fn write_planets(planets: &[PlanetLine]) -> String {
    let mut s = String::from(
        "# Planet configuration written by lindblad (FARGO3D's planets/*.cfg format).\n\
         # Planet Name\tDistance\tMass\tAccretion\tFeels Disk\tFeels Others\n",
    );
    let yn = |b: bool| if b { "YES" } else { "NO" };
    for p in planets {
        s.push_str(&format!(
            "{}\t{:?}\t{:?}\t{:?}\t{}\t{}\n",
            p.name,
            p.distance,
            p.mass,
            p.accretion,
            yn(p.feels_disk),
            yn(p.feels_others)
        ));
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parameter_lines_comments_and_case() {
        let text =
            "Setup\t\tfargo\n### Disk\n\nAspectRatio     \t0.05            Thickness over Radius\n\
                    aspectratio 0.06\nNx 384 Azimuthal number of zones\n";
        let p = ParFile::parse(text, "t.par").unwrap();
        assert_eq!(p.get("SETUP").unwrap().value, "fargo");
        assert_eq!(p.get("ASPECTRATIO").unwrap().value, "0.06");
        assert_eq!(p.get("ASPECTRATIO").unwrap().line, 5);
        assert_eq!(p.get("NX").unwrap().value, "384");
        assert_eq!(p.params.len(), 3);
        let e = ParFile::parse("Nx\n", "t.par").unwrap_err().to_string();
        assert!(e.contains("line 1") && e.contains("`NX`"), "{e}");
    }

    #[test]
    fn planet_lines_read_back() {
        let text = "# Planet Name Distance Mass Accretion Feels Disk Feels Others\n\
                    Jupiter\t\t1.0\t\t0.001\t 0.0\t  \tNO\t\tNO\n";
        let p = parse_planets(text, "j.cfg").unwrap();
        assert_eq!(p.len(), 1);
        assert_eq!(
            (p[0].name.as_str(), p[0].distance, p[0].mass),
            ("Jupiter", 1.0, 0.001)
        );
        assert!(!p[0].feels_disk && !p[0].feels_others);
        let again = parse_planets(&write_planets(&p), "w.cfg").unwrap();
        assert_eq!(again, p);
        let e = parse_planets("J 1.0 x 0 NO NO\n", "j.cfg")
            .unwrap_err()
            .to_string();
        assert!(e.contains("Mass `x`"), "{e}");
    }

    #[test]
    fn variables_are_tab_separated_and_read_back_exactly() {
        let text = write_variables(&[
            ("Sigma0", Value::Real(3e-5)),
            ("Nx", Value::Int(640)),
            ("IndirectTerm", Value::Bool(true)),
            ("Frame", Value::Str("F".into())),
            ("Ymin", Value::Real(0.1 + 0.2)),
        ]);
        assert_eq!(text.lines().next(), Some("SIGMA0\t3e-5"));
        let p = ParFile::parse(&text, "variables.par").unwrap();
        assert_eq!(p.get("NX").unwrap().value, "640");
        assert_eq!(p.get("INDIRECTTERM").unwrap().value, "1");
        let y: f64 = p.get("YMIN").unwrap().value.parse().unwrap();
        assert_eq!(y, 0.1 + 0.2);
        for l in text.lines() {
            assert_eq!(l.split_whitespace().count(), 2, "{l}");
        }
    }
}
