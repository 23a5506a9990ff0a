//! Field-by-field validation of a deserialised configuration: every field, with the
//! full dotted name (`planet.B.e`), the value and the allowed range
//! (`Error::field`). The first violation found is returned.
use super::{Config, Passive, Planet};
use crate::error::{Error, Result};
use std::fmt::Display;

/// At most this many planets and passives each (fixed-size GPU uniform arrays).
pub const MAX_BODIES: usize = 8;
/// The fewest radial rows a grid may have.
pub const MIN_NR: u32 = 8;
/// φ is tiled in blocks of this many cells: NPHI is a multiple of it.
pub const NPHI_BLOCK: u32 = 16;

fn check(ok: bool, field: &str, value: impl Display, allowed: &str) -> Result<()> {
    if ok {
        Ok(())
    } else {
        Err(Error::field(field, value, allowed))
    }
}

fn finite(field: &str, x: f64) -> Result<()> {
    check(x.is_finite(), field, x, "a finite number")
}

fn positive(field: &str, x: f64) -> Result<()> {
    check(x.is_finite() && x > 0.0, field, x, "a finite number > 0")
}

fn non_negative(field: &str, x: f64) -> Result<()> {
    check(x.is_finite() && x >= 0.0, field, x, "a finite number ≥ 0")
}

fn eccentricity(field: &str, e: f64) -> Result<()> {
    check((0.0..1.0).contains(&e), field, e, "0 ≤ e < 1")
}

fn quoted(s: &str) -> String {
    format!("{s:?}")
}

/// Names appear in `--set planet.NAME.field` and in CSV headers.
fn name_ok(name: &str) -> bool {
    !name.is_empty()
        && name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
}

impl Config {
    pub fn validate(&self) -> Result<()> {
        self.validate_grid()?;
        self.validate_disc()?;
        self.validate_damping()?;
        self.validate_numerics()?;
        self.validate_names()?;
        self.validate_planets()?;
        self.validate_passives()?;
        self.validate_run()?;
        self.validate_output()
    }

    fn validate_grid(&self) -> Result<()> {
        let g = &self.grid;
        check(
            g.nr >= MIN_NR,
            "grid.nr",
            g.nr,
            &format!("an integer ≥ {MIN_NR}"),
        )?;
        check(
            g.nphi >= NPHI_BLOCK && g.nphi.is_multiple_of(NPHI_BLOCK),
            "grid.nphi",
            g.nphi,
            &format!(
                "an integer ≥ {NPHI_BLOCK} and a multiple of {NPHI_BLOCK} (the GPU kernels tile φ in blocks of {NPHI_BLOCK})"
            ),
        )?;
        positive("grid.r_min", g.r_min)?;
        check(
            g.r_max.is_finite() && g.r_max > g.r_min,
            "grid.r_max",
            g.r_max,
            &format!("a finite number > grid.r_min = {}", g.r_min),
        )
    }

    fn validate_disc(&self) -> Result<()> {
        let d = &self.disc;
        check(
            d.aspect_ratio > 0.0 && d.aspect_ratio <= 0.5,
            "disc.aspect_ratio",
            d.aspect_ratio,
            "0 < h ≤ 0.5",
        )?;
        finite("disc.flaring_index", d.flaring_index)?;
        positive("disc.sigma0", d.sigma0)?;
        finite("disc.sigma_slope", d.sigma_slope)?;
        match (d.alpha, d.nu) {
            (Some(_), Some(nu)) => {
                return Err(Error::field(
                    "disc.nu",
                    nu,
                    "exactly one of `disc.alpha` and `disc.nu`: remove `disc.alpha` \
                     (--set disc.alpha=) to use a constant ν",
                ))
            }
            (None, None) => {
                return Err(Error::field(
                    "disc.alpha",
                    "unset",
                    "exactly one of `disc.alpha` and `disc.nu`",
                ))
            }
            (Some(a), None) => non_negative("disc.alpha", a)?,
            (None, Some(nu)) => non_negative("disc.nu", nu)?,
        }
        Ok(())
    }

    fn validate_damping(&self) -> Result<()> {
        let d = &self.damping;
        check(
            d.zone.is_finite() && d.zone > 1.0,
            "damping.zone",
            d.zone,
            "a period ratio > 1",
        )?;
        positive("damping.tau", d.tau)?;
        if d.enabled {
            // Zones: r < r_min·zone^(2/3) and r > r_max·zone^(−2/3); they must not meet.
            let inner = self.grid.r_min * d.zone.powf(2.0 / 3.0);
            let outer = self.grid.r_max * d.zone.powf(-2.0 / 3.0);
            check(
                inner < outer,
                "damping.zone",
                d.zone,
                &format!(
                    "zones that leave a free disc: r_min·zone^(2/3) = {inner} must be below \
                     r_max·zone^(−2/3) = {outer}"
                ),
            )?;
        }
        Ok(())
    }

    fn validate_numerics(&self) -> Result<()> {
        let n = &self.numerics;
        check(
            n.cfl > 0.0 && n.cfl <= 1.0,
            "numerics.cfl",
            n.cfl,
            "0 < cfl ≤ 1",
        )?;
        non_negative("numerics.artificial_viscosity", n.artificial_viscosity)?;
        non_negative("numerics.spectral_reach", n.spectral_reach)?;
        check(
            n.frame_rotation.is_finite() && n.frame_rotation.abs() <= 100.0,
            "numerics.frame_rotation",
            n.frame_rotation,
            "a finite angular speed with |Ω_f| ≤ 100",
        )?;
        if let Some(dt) = n.fixed_dt {
            positive("numerics.fixed_dt", dt)?;
        }
        check(
            n.multirate <= super::MULTIRATE_MAX,
            "numerics.multirate",
            n.multirate,
            &format!(
                "a level from 0 (one step for every row) to {} (rows step at up to 2^{} of the shortest step)",
                super::MULTIRATE_MAX,
                super::MULTIRATE_MAX
            ),
        )?;
        check(
            !n.disc_indirect_term,
            "numerics.disc_indirect_term",
            n.disc_indirect_term,
            "false (the disc's pull on the star is left out of the gas's potential, as in \
             FARGO3D's fargo setup, built without GASINDIRECTTERM; the planets' indirect \
             term is always in)",
        )?;
        Ok(())
    }

    /// Names: well formed, unique across planets and passives; counts within the GPU limit.
    fn validate_names(&self) -> Result<()> {
        check(
            self.planets.len() <= MAX_BODIES,
            "planet",
            format!("{} entries", self.planets.len()),
            &format!("at most {MAX_BODIES} planets"),
        )?;
        check(
            self.passives.len() <= MAX_BODIES,
            "passive",
            format!("{} entries", self.passives.len()),
            &format!("at most {MAX_BODIES} passives"),
        )?;
        let names = self
            .planets
            .iter()
            .enumerate()
            .map(|(k, p)| ("planet", k, p.name.as_str()))
            .chain(
                self.passives
                    .iter()
                    .enumerate()
                    .map(|(k, p)| ("passive", k, p.name.as_str())),
            );
        let mut seen: Vec<&str> = Vec::new();
        for (section, k, name) in names {
            check(
                name_ok(name),
                &format!("{section}.{k}.name"),
                quoted(name),
                "a non-empty name of letters, digits, `_` and `-`",
            )?;
            check(
                !seen.contains(&name),
                &format!("{section}.{k}.name"),
                quoted(name),
                "a name not used by another planet or passive",
            )?;
            seen.push(name);
        }
        Ok(())
    }

    fn planet_names(&self) -> String {
        let n: Vec<String> = self.planets.iter().map(|p| quoted(&p.name)).collect();
        if n.is_empty() {
            "no planets are defined".into()
        } else {
            format!("the planets are {}", n.join(", "))
        }
    }

    fn validate_planets(&self) -> Result<()> {
        for p in &self.planets {
            self.validate_planet(p)?;
        }
        self.validate_chains()?;
        let axes = self.planet_semi_major_axes()?;
        for (p, &a) in self.planets.iter().zip(&axes) {
            self.orbit_inside(&format!("planet.{}.a", p.name), a, p.e)?;
        }
        Ok(())
    }

    fn validate_planet(&self, p: &Planet) -> Result<()> {
        let f = |x: &str| format!("planet.{}.{x}", p.name);
        check(
            p.mass.is_finite() && (0.0..0.1).contains(&p.mass),
            &f("mass"),
            p.mass,
            "0 ≤ μ < 0.1",
        )?;
        eccentricity(&f("e"), p.e)?;
        finite(&f("varpi"), p.varpi)?;
        finite(&f("lambda0"), p.lambda0)?;
        positive(&f("softening"), p.softening)?;
        match (p.a, p.period_ratio, &p.relative_to) {
            (Some(a), None, None) => positive(&f("a"), a),
            (Some(_), Some(r), _) => Err(Error::field(
                &f("period_ratio"),
                r,
                "give either `a` or `period_ratio` with `relative_to`, not both",
            )),
            (Some(_), None, Some(rel)) => Err(Error::field(
                &f("relative_to"),
                quoted(rel),
                "give either `a` or `period_ratio` with `relative_to`, not both",
            )),
            (None, None, None) => Err(Error::field(
                &f("a"),
                "unset",
                "give `a`, or `period_ratio` with `relative_to`",
            )),
            (None, None, Some(_)) => Err(Error::field(
                &f("period_ratio"),
                "unset",
                "`relative_to` needs `period_ratio` (P / P_ref)",
            )),
            (None, Some(_), None) => Err(Error::field(
                &f("relative_to"),
                "unset",
                "`period_ratio` needs `relative_to` naming another planet",
            )),
            (None, Some(r), Some(rel)) => {
                positive(&f("period_ratio"), r)?;
                check(
                    rel != &p.name && self.planets.iter().any(|q| &q.name == rel),
                    &f("relative_to"),
                    quoted(rel),
                    &format!("the name of another planet ({})", self.planet_names()),
                )
            }
        }
    }

    /// Every `relative_to` chain must end at a planet with `a`.
    fn validate_chains(&self) -> Result<()> {
        for p in &self.planets {
            let mut chain = vec![p.name.as_str()];
            let mut q = p;
            while q.a.is_none() {
                let Some(rel) = q.relative_to.as_deref() else {
                    break;
                };
                let Some(next) = self.planets.iter().find(|x| x.name == rel) else {
                    break;
                };
                if chain.contains(&rel) {
                    chain.push(rel);
                    return Err(Error::field(
                        &format!("planet.{}.relative_to", p.name),
                        quoted(p.relative_to.as_deref().unwrap_or("")),
                        &format!(
                            "a chain of `relative_to` ending at a planet with `a`, not a \
                             cycle ({})",
                            chain.join(" → ")
                        ),
                    ));
                }
                chain.push(rel);
                q = next;
            }
        }
        Ok(())
    }

    /// Pericentre and apocentre strictly inside (r_min, r_max).
    fn orbit_inside(&self, field: &str, a: f64, e: f64) -> Result<()> {
        let (peri, apo) = (a * (1.0 - e), a * (1.0 + e));
        let (r0, r1) = (self.grid.r_min, self.grid.r_max);
        check(
            peri > r0 && apo < r1,
            field,
            a,
            &format!(
                "an orbit inside the grid: pericentre a(1−e) = {peri} and apocentre \
                 a(1+e) = {apo} must lie in (grid.r_min, grid.r_max) = ({r0}, {r1})"
            ),
        )
    }

    fn validate_passives(&self) -> Result<()> {
        for p in &self.passives {
            self.validate_passive(p)?;
        }
        Ok(())
    }

    fn validate_passive(&self, p: &Passive) -> Result<()> {
        let f = |x: &str| format!("passive.{}.{x}", p.name);
        if let Some(s) = p.softening {
            positive(&f("softening"), s)?;
        }
        if let Some(mu) = p.mu {
            check(
                mu.is_finite() && (0.0..0.1).contains(&mu),
                &f("mu"),
                mu,
                "0 ≤ mu < 0.1",
            )?;
        }
        match &p.shadow {
            Some(s) => {
                check(
                    self.planets.iter().any(|q| &q.name == s),
                    &f("shadow"),
                    quoted(s),
                    &format!("the name of a planet ({})", self.planet_names()),
                )?;
                if let Some(a) = p.a {
                    return Err(Error::field(
                        &f("a"),
                        a,
                        "unset: a shadowing passive takes its orbit from the planet",
                    ));
                }
                if let Some(mu) = p.mu {
                    return Err(Error::field(
                        &f("mu"),
                        mu,
                        "unset: a shadowing passive takes its mean motion from the planet",
                    ));
                }
                Ok(())
            }
            None => {
                let Some(a) = p.a else {
                    return Err(Error::field(
                        &f("a"),
                        "unset",
                        "`a` for a free orbit, or `shadow` naming a planet",
                    ));
                };
                positive(&f("a"), a)?;
                eccentricity(&f("e"), p.e)?;
                finite(&f("varpi"), p.varpi)?;
                finite(&f("lambda0"), p.lambda0)?;
                self.orbit_inside(&f("a"), a, p.e)
            }
        }
    }

    fn validate_run(&self) -> Result<()> {
        let r = &self.run;
        positive("run.orbits", r.orbits)?;
        check(
            r.output_every.is_finite() && r.output_every > 0.0 && r.output_every <= r.orbits,
            "run.output_every",
            r.output_every,
            &format!("0 < output_every ≤ run.orbits = {}", r.orbits),
        )?;
        if let Some([t0, t1]) = r.window {
            check(
                t0.is_finite() && t1.is_finite() && 0.0 <= t0 && t0 < t1 && t1 <= r.orbits,
                "run.window",
                format!("[{t0}, {t1}]"),
                &format!(
                    "[t0, t1] in orbits with 0 ≤ t0 < t1 ≤ run.orbits = {}",
                    r.orbits
                ),
            )?;
        }
        check(
            r.torque_samples_per_orbit >= 1,
            "run.torque_samples_per_orbit",
            r.torque_samples_per_orbit,
            "an integer ≥ 1",
        )
    }

    fn validate_output(&self) -> Result<()> {
        let o = &self.output;
        let sizes = crate::output::frames::FRAME_SIZES;
        check(
            sizes.contains(&o.frame_size),
            "output.frame_size",
            o.frame_size,
            &format!(
                "an integer in [{}, {}] (pixels of the face-on frame)",
                sizes.start(),
                sizes.end()
            ),
        )?;
        if let Some(x) = o.frame_range {
            positive("output.frame_range", x)?;
        }
        Ok(())
    }
}
