//! Which rows may take a longer step: each row's level L_j (dt_j = 2^{L_j} dt0) for
//! the multirate step (docs/physics.md, "Multirate stepping"; the step itself is
//! `reference::multirate_step`, and in the kernels the schedule of `Bands`). A row's
//! level is the largest the CFL limit allows, capped where a planet's potential
//! passes it too quickly to be sampled as the single-rate step samples it
//! (`forcing_cap`), the same for every row near a planet (`planet_neighbourhoods`)
//! and between an eccentric planet's resonances (`eccentric_spans`), then graded so
//! that the levels rise by at most one per `MIN_BAND_ROWS` rows. Deterministic: a
//! function of the limits, the orbits and dt0 only.

use super::profiles::Radii;
use super::timestep::{initial_row_inverse, shear_limit};
use super::Member;
use crate::config::MULTIRATE_MAX;
use crate::error::{Error, Result};

/// How far a step reads across rows: `transport` reads the sourced rows j − 2..j + 3
/// and `source` a row's neighbours j − 2..j + 2, so a row's step, and what crosses its
/// faces, depends on the rows within 5 of it; 6 leaves room. The rows of a coarser
/// level this near a level's rows are its ghost rows (interpolated in time).
pub const GHOST_ROWS: usize = 6;

/// The most faces between rows of different levels (band faces) a grid may have: each
/// holds a register of what crossed it per column (`crossed`).
pub const MAX_BAND_FACES: usize = 64;

/// `bands`' word for a face that is no band face.
pub const NO_SLOT: u32 = u32::MAX;

/// Row lists per level in `bands` (`Bands::row_lists`): ghost, held, restored.
pub const ROW_LISTS: usize = 3;

/// One dispatch group of the multirate step, in the order they run
/// (`reference::multirate_step`'s recursion, flattened).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Op {
    /// The rows of part `part` of `level` (`Bands::parts`) one step of 2^level dt0
    /// from t0 + substep·dt0 (the level's ghost rows blended before its first part,
    /// its held rows kept after its last); `entry` is its step uniform's index within
    /// the multirate step.
    Step {
        level: u32,
        substep: u32,
        part: u32,
        entry: u32,
    },
    /// The refluxing of the band faces whose coarse side is `level`, with the uniform
    /// of that level's step.
    Reflux { level: u32, entry: u32 },
}

/// Each row's level and what the kernels need of them: one multirate step's schedule.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Bands {
    pub levels: Vec<u32>,
    /// The highest level: a multirate step is 2^top dt0.
    pub top: u32,
    /// The band faces (face jf between rows jf − 1 and jf), in order: face of slot s.
    pub faces: Vec<u32>,
    /// Per level, the runs of its rows [lo, hi) that step as one dispatch: runs
    /// closer than `PART_GAP` rows are one part (the rows between are computed and
    /// not kept), farther ones each their own, so that a level's rows on both sides
    /// of a planet do not cost the rows between them.
    pub parts: Vec<Vec<(usize, usize)>>,
    pub schedule: Vec<Op>,
    /// Per level 0..=MULTIRATE_MAX, its row lists (`row_lists`).
    lists: Vec<[Vec<u32>; ROW_LISTS]>,
}

/// Rows of other levels between two runs of a level's rows below which the runs
/// step as one part: each part's `source` reads `GHOST_ROWS` beyond it, so two parts
/// this far apart never read each other's rows, which the first has already moved on.
pub const PART_GAP: usize = 2 * GHOST_ROWS + 2;

impl Bands {
    /// Every row at level 0: the single-rate step.
    pub fn single(nr: usize) -> Bands {
        Bands::of_levels(vec![0; nr]).expect("one level is always a schedule")
    }

    /// The bands of given levels (neighbouring rows at most one level apart).
    pub fn of_levels(levels: Vec<u32>) -> Result<Bands> {
        if let Some(w) = levels.windows(2).find(|w| w[0].abs_diff(w[1]) > 1) {
            return Err(Error::Input(format!(
                "multirate levels: neighbouring rows at {} and {}, at most one level apart",
                w[0], w[1]
            )));
        }
        let top = levels.iter().copied().max().unwrap_or(0);
        let faces: Vec<u32> = (1..levels.len())
            .filter(|&jf| levels[jf - 1] != levels[jf])
            .map(|jf| jf as u32)
            .collect();
        if faces.len() > MAX_BAND_FACES {
            return Err(Error::Input(format!(
                "multirate levels: {} band faces, at most {MAX_BAND_FACES}",
                faces.len()
            )));
        }
        let parts: Vec<Vec<(usize, usize)>> = (0..=top).map(|l| parts_of(&levels, l)).collect();
        let mut schedule = Vec::new();
        let counts: Vec<u32> = parts.iter().map(|p| p.len() as u32).collect();
        schedule_level(top, 0, &counts, &mut schedule);
        let lists = (0..=MULTIRATE_MAX)
            .map(|l| row_lists_of(&levels, l))
            .collect();
        Ok(Bands {
            levels,
            top,
            faces,
            parts,
            schedule,
            lists,
        })
    }

    /// The planner's levels for an ensemble (the lowest of its members' per row),
    /// from the initial state's limits and the shortest of them as dt0, at most
    /// `max_level`.
    pub fn plan(members: &[Member], g: &Radii, max_level: u32) -> Result<Bands> {
        let mut lv = vec![max_level; g.nr];
        for m in members {
            let limits = row_limits(m, g, &initial_row_inverse(m, g));
            let dt0 = limits.iter().cloned().fold(f64::INFINITY, f64::min);
            let caps = forcing_cap(m, g);
            let mut together = planet_neighbourhoods(m, g, NEIGHBOURHOOD_H);
            together.extend(eccentric_spans(m, g, NEIGHBOURHOOD_H));
            for (l, x) in lv.iter_mut().zip(levels(
                &limits,
                &caps,
                &together,
                dt0,
                max_level,
                MIN_BAND_ROWS,
            )) {
                *l = (*l).min(x);
            }
        }
        Bands::of_levels(lv)
    }

    /// Step uniforms per multirate step.
    pub fn entries(&self) -> usize {
        self.schedule
            .iter()
            .filter(|op| matches!(op, Op::Step { .. }))
            .count()
    }

    /// Whether rows step at more than one rate.
    pub fn multirate(&self) -> bool {
        self.top > 0
    }

    /// The rows the kernels of part `part` of `level`'s step cover: `source` (every
    /// row that what the part's rows and band faces need reads) and `transport` (the
    /// part's rows, and the row pairs holding its band faces), each from an even row,
    /// as the single-rate step pairs them.
    pub fn dispatch_rows(&self, level: u32, part: u32) -> ([u32; 2], [u32; 2]) {
        let nr = self.levels.len();
        let (lo, hi) = self.parts[level as usize][part as usize];
        let range = |reach: usize| {
            let a = lo.saturating_sub(reach) & !1;
            [a as u32, (hi + reach).min(nr) as u32]
        };
        (range(GHOST_ROWS), range(2))
    }

    /// The `bands` buffer: per row its level; per face 0..=nr its slot (`NO_SLOT` if
    /// none); per slot its face (`MAX_BAND_FACES` words); per level 0..=MULTIRATE_MAX
    /// where its ghost rows, its held rows and its restored rows start in the list
    /// and how many of each (`ROW_LISTS` pairs); the list (common.wgsl's
    /// `listed_row`).
    pub fn words(&self) -> Vec<u32> {
        let nr = self.levels.len();
        let mut slot = vec![NO_SLOT; nr + 1];
        for (s, &f) in self.faces.iter().enumerate() {
            slot[f as usize] = s as u32;
        }
        let mut w = self.levels.clone();
        w.extend(slot);
        let mut faces = self.faces.clone();
        faces.resize(MAX_BAND_FACES, NO_SLOT);
        w.extend(faces);
        let mut list: Vec<u32> = Vec::new();
        for level in 0..=MULTIRATE_MAX {
            for rows in self.row_lists(level) {
                w.extend([list.len() as u32, rows.len() as u32]);
                list.extend(rows.iter().copied());
            }
        }
        w.extend(list);
        w
    }

    /// A level's row lists in `words`' order (`row_lists_of`): ghost, held,
    /// restored.
    pub fn row_lists(&self, level: u32) -> &[Vec<u32>; ROW_LISTS] {
        &self.lists[level as usize]
    }

    /// Words of the `bands` buffer for `nr` rows at most: each list holds each row
    /// at most once per level.
    pub fn words_for(nr: usize) -> usize {
        let levels = MULTIRATE_MAX as usize + 1;
        2 * nr + 1 + MAX_BAND_FACES + 2 * ROW_LISTS * levels + ROW_LISTS * levels * nr
    }

    /// Per row, its step over the multirate step's, 2^{L_j − top}: the CFL measure of
    /// a row times this limits the multirate step.
    pub fn row_scale(&self) -> Vec<f64> {
        self.levels
            .iter()
            .map(|&l| 0.5f64.powi((self.top - l) as i32))
            .collect()
    }
}

/// The row lists of `level` at `levels`, in order:
/// - its ghost rows: the rows of a coarser level within `GHOST_ROWS` of one of its
///   rows;
/// - its held rows: those of its rows that are a finer level's ghost rows, kept in
///   `held` after each of the level's steps (`hold_ghosts`);
/// - its restored rows: the rows a finer level's steps may have left blended once
///   the level's finer steps are done, every ghost row of the levels below it, put
///   back from `held` by `reflux` before it mends the level's rows.
fn row_lists_of(levels: &[u32], level: u32) -> [Vec<u32>; ROW_LISTS] {
    let nr = levels.len();
    let ghosts = |l: u32| {
        (0..nr).filter(move |&j| {
            let (a, b) = (j.saturating_sub(GHOST_ROWS), (j + GHOST_ROWS + 1).min(nr));
            levels[j] > l && levels[a..b].contains(&l)
        })
    };
    let mut restored: Vec<usize> = (0..level).flat_map(ghosts).collect();
    restored.sort_unstable();
    restored.dedup();
    let held: Vec<usize> = restored
        .iter()
        .copied()
        .filter(|&j| levels[j] == level)
        .collect();
    let rows = |v: Vec<usize>| v.into_iter().map(|j| j as u32).collect::<Vec<u32>>();
    [rows(ghosts(level).collect()), rows(held), rows(restored)]
}

/// The runs of `level`'s rows, those closer than `PART_GAP` joined.
fn parts_of(levels: &[u32], level: u32) -> Vec<(usize, usize)> {
    let mut parts: Vec<(usize, usize)> = Vec::new();
    for (j, _) in levels.iter().enumerate().filter(|(_, &l)| l == level) {
        match parts.last_mut() {
            Some(p) if j - p.1 < PART_GAP => p.1 = j + 1,
            _ => parts.push((j, j + 1)),
        }
    }
    parts
}

/// The schedule of `level`'s steps from substep `at` (in dt0): its step (one op per
/// part, `parts` of them), then each finer level's two, then its refluxing; levels no
/// row holds pass through.
fn schedule_level(level: u32, at: u32, parts: &[u32], out: &mut Vec<Op>) {
    let entry = out
        .iter()
        .filter(|op| matches!(op, Op::Step { .. }))
        .count() as u32;
    let here = parts[level as usize] > 0;
    for part in 0..parts[level as usize] {
        out.push(Op::Step {
            level,
            substep: at,
            part,
            entry: entry + part,
        });
    }
    if level > 0 {
        let half = 1 << (level - 1);
        schedule_level(level - 1, at, parts, out);
        schedule_level(level - 1, at + half, parts, out);
        if here {
            out.push(Op::Reflux { level, entry });
        }
    }
}

/// Each row's longest step: the CFL limits the `source` kernel measures (`inverse`,
/// per row, the largest inverse timestep over the row's cells; `timestep.rs` applies
/// its safety factor) and the shear limit between the row and each neighbour.
pub fn row_limits(m: &Member, g: &Radii, inverse: &[f64]) -> Vec<f64> {
    (0..g.nr)
        .map(|j| {
            let mut dt = if inverse[j] > 0.0 {
                super::timestep::SAFETY / inverse[j]
            } else {
                f64::INFINITY
            };
            if j > 0 {
                dt = dt.min(shear_limit(m, g, j - 1));
            }
            if j + 1 < g.nr {
                dt = dt.min(shear_limit(m, g, j));
            }
            dt
        })
        .collect()
}

/// The highest level each row's step may take for the planets' forcing to stay
/// sampled (docs/physics.md): the potential of a planet varies along a row over
/// δφ = max(d, H)/a (d from the row to the planet's radial excursion [a(1 − e),
/// a(1 + e)], H = h(a) a) and passes the row at |Ω(r) − Ω_p| (Ω_p over the orbit,
/// from apoapsis to periapsis), so a step of Δt lags it by ω Δt, ω = |Ω − Ω_p|/δφ.
/// A row may lag it as much as the single-rate step already lags it somewhere in
/// the grid, max_j ω_j dt0 (at the inner edge, where the gas passes fastest):
///   2^L ω_j ≤ max_j ω_j.
/// Passive particles feel no torque that the gas exerts and impose no cap.
pub fn forcing_cap(m: &Member, g: &Radii) -> Vec<u32> {
    let mut cap = vec![u32::MAX; g.nr];
    for o in m.orbits.iter().filter(|o| o.mu > 0.0) {
        let omega: Vec<f64> = (0..g.nr)
            .map(|j| passing_rate(m, o, g.centre(j as i64)))
            .collect();
        let budget = omega.iter().cloned().fold(0.0, f64::max);
        for (c, w) in cap.iter_mut().zip(&omega) {
            *c = (*c).min(level_of(budget / w));
        }
    }
    cap
}

/// ω at radius r for the body `o`: how fast its potential's structure passes.
fn passing_rate(m: &Member, o: &crate::planets::Orbit, r: f64) -> f64 {
    let disc = &m.disc;
    let gas = disc.vphi(r) / r;
    let h = disc.aspect(o.a) * o.a;
    let (lo, hi) = (o.a * (1.0 - o.e), o.a * (1.0 + o.e));
    let d = (lo - r).max(r - hi).max(0.0);
    // angular speed at apoapsis and periapsis: n (1 ∓ e)² / (1 − e²)^{3/2}
    let k = (1.0 - o.e * o.e).powf(-1.5);
    let (slow, fast) = (o.n * (1.0 - o.e).powi(2) * k, o.n * (1.0 + o.e).powi(2) * k);
    (gas - slow).abs().max((gas - fast).abs()) / (d.max(h) / o.a)
}

/// How far from a planet's radial excursion, in its scale heights, no band face may
/// be, inside and outside it. On the reference (μ = 1e-4 at r = 1, 96×256) the torque
/// moved by 3.9% with a face 0.8 H from the planet, 1.2% at 2.6 H, 0.05% at 4.6 H.
/// On the GPU (the eccentric B alone, 192×320, mean over orbits 5–10): a face 4 H
/// outside moved it 0.03%, 4 H inside 0.8% and 8 H inside 0.3%; the inner wake
/// carries the torque farther.
pub const NEIGHBOURHOOD_H: [f64; 2] = [8.0, 6.0];

/// The eccentricity from which a planet's neighbourhood spans its first-order
/// eccentric Lindblad resonances (`planet_neighbourhoods`). The potential of a planet
/// on an eccentric orbit has, to first order in e, components of pattern speed
/// n(m ± 1)/m, whose Lindblad resonances lie at a((m ∓ 1)/(m ± 1))^{2/3} (Goldreich &
/// Tremaine 1980): for m = 2 at 0.48 a and 2.08 a, far outside the excursion. At
/// 384×640 the paper's B (e = 0.1) moved by about 2% with only the rows at r =
/// 0.36–0.5 at twice the step; those components scale with e, so below 0.01 their
/// rows carry a fifth as much or less.
pub const ECCENTRIC_RESONANCES_E: f64 = 0.01;

/// The first-order eccentric Lindblad resonances a neighbourhood spans, in units of a:
/// m = 2's, the farthest (m → 1 has no inner one, and higher m lie nearer).
pub const ECCENTRIC_RESONANCES: [f64; 2] = [0.480_749_856_769_136_1, 2.080_083_823_051_904];

/// The rows around each planet that step together, at one level: those within
/// `reach` scale heights (inside, outside) of its radial excursion
/// (`NEIGHBOURHOOD_H`).
pub fn planet_neighbourhoods(
    m: &Member,
    g: &Radii,
    reach: [f64; 2],
) -> Vec<std::ops::Range<usize>> {
    m.orbits
        .iter()
        .filter(|o| o.mu > 0.0)
        .map(|o| span_rows(m, g, o, [o.a * (1.0 - o.e), o.a * (1.0 + o.e)], reach))
        .collect()
}

/// The rows from each eccentric planet's (`ECCENTRIC_RESONANCES_E`) inner to its
/// outer first-order eccentric Lindblad resonance, `reach` scale heights beyond,
/// which step together too.
pub fn eccentric_spans(m: &Member, g: &Radii, reach: [f64; 2]) -> Vec<std::ops::Range<usize>> {
    m.orbits
        .iter()
        .filter(|o| o.mu > 0.0 && o.e >= ECCENTRIC_RESONANCES_E)
        .map(|o| span_rows(m, g, o, ECCENTRIC_RESONANCES.map(|x| x * o.a), reach))
        .collect()
}

/// The rows from `radii[0]` less `reach[0]` of `o`'s scale heights to `radii[1]`
/// plus `reach[1]` of them.
fn span_rows(
    m: &Member,
    g: &Radii,
    o: &crate::planets::Orbit,
    radii: [f64; 2],
    reach: [f64; 2],
) -> std::ops::Range<usize> {
    let h = m.disc.aspect(o.a) * o.a;
    let lo = radii[0] - reach[0] * h;
    let hi = radii[1] + reach[1] * h;
    let row = |r: f64| (((r - g.r_min) / g.dr).floor().max(0.0) as usize).min(g.nr);
    row(lo)..(row(hi) + 1).min(g.nr)
}

/// The largest L with 2^L ≤ ratio (0 below 2).
fn level_of(ratio: f64) -> u32 {
    if ratio.is_finite() {
        ratio.max(1.0).log2().floor().min(31.0) as u32
    } else {
        u32::MAX
    }
}

/// Each row's level: the largest its limit allows over dt0, at most its cap and
/// `max_level`; each of `together` at the lowest of its rows; then lowered until the
/// levels rise by at most one per `width` rows (`graded`: the planner's width is
/// `MIN_BAND_ROWS`).
pub fn levels(
    limits: &[f64],
    caps: &[u32],
    together: &[std::ops::Range<usize>],
    dt0: f64,
    max_level: u32,
    width: usize,
) -> Vec<u32> {
    let mut l: Vec<u32> = limits
        .iter()
        .zip(caps)
        .map(|(&lim, &cap)| level_of(lim / dt0).min(cap).min(max_level))
        .collect();
    for rows in together {
        if let Some(low) = l[rows.clone()].iter().copied().min() {
            l[rows.clone()].fill(low);
        }
    }
    graded(&l, width)
}

/// The fewest rows a band between a finer and a coarser one may have: twice the rows
/// a step reads across (`GHOST_ROWS`), so that the ghost rows a finer level reads in
/// the band (interpolated from the band's own steps) lie clear of the band's rows
/// that read the next coarser level's ghosts in turn. A narrower band hands the
/// interpolation's error on from face to face. Measured against single rate (192×320,
/// mean torque per orbit): the eccentric B alone (orbits 5–10) moved 1.9% with bands
/// of 1 and 3 rows between levels 0 and 3, 0.1% with 6; A of `paper-nonres` (a =
/// 1.7), its band faces 8 and 9.6 H outside it, drifted from 0.05% at orbit 6 to 2.7%
/// in orbit 10 with 6-row bands, while with bands of 12 rows it stayed within 0.01%.
pub const MIN_BAND_ROWS: usize = 2 * GHOST_ROWS;

/// Each level lowered until it rises by at most one per `width` rows from any row:
/// L_j = min_k (L_k + ⌈|j − k| / width⌉), so neighbouring rows are at most one level
/// apart and a band between two others is at least `width` rows wide.
fn graded(l: &[u32], width: usize) -> Vec<u32> {
    let n = l.len();
    let mut out = l.to_vec();
    for (j, o) in out.iter_mut().enumerate() {
        for (k, &lk) in l.iter().enumerate() {
            let rise = j.abs_diff(k).div_ceil(width) as u32;
            *o = (*o).min(lk.saturating_add(rise));
        }
    }
    debug_assert!(n < 2 || out.windows(2).all(|w| w[0].abs_diff(w[1]) <= 1));
    out
}

/// The cell updates of one step of 2^{max L} dt0 over those of single-rate steps of
/// dt0 for the same time.
pub fn work_fraction(levels: &[u32]) -> f64 {
    let n = levels.len().max(1) as f64;
    levels.iter().map(|&l| 0.5f64.powi(l as i32)).sum::<f64>() / n
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::{preset_text, Config};
    use crate::hydro::timestep::initial_row_inverse;

    /// The schedule of rows at levels 0, 1 and 2 is the reference's recursion: the
    /// coarsest first, each finer level twice per coarser step, each refluxing after
    /// its finer steps.
    #[test]
    fn the_schedule_is_the_recursion_coarse_first() {
        let b = Bands::of_levels(vec![0, 0, 1, 1, 2, 2, 2, 1]).unwrap();
        assert_eq!(b.faces, vec![2, 4, 7]);
        let s = |level, substep, entry| Op::Step {
            level,
            substep,
            part: 0,
            entry,
        };
        let r = |level, entry| Op::Reflux { level, entry };
        assert_eq!(
            b.schedule,
            vec![
                s(2, 0, 0),
                s(1, 0, 1),
                s(0, 0, 2),
                s(0, 1, 3),
                r(1, 1),
                s(1, 2, 4),
                s(0, 2, 5),
                s(0, 3, 6),
                r(1, 4),
                r(2, 0),
            ]
        );
        assert_eq!(b.entries(), 7);
        assert!(Bands::of_levels(vec![0, 2]).is_err());
        assert_eq!(Bands::single(5).schedule, vec![s(0, 0, 0)]);
    }

    /// m = 2's first-order eccentric Lindblad resonances, of the components of
    /// pattern speed 3n/2 and n/2: 2(Ω − 3n/2) = κ and 2(Ω − n/2) = −κ, with
    /// κ = Ω = r^{−3/2} (a = n = 1).
    #[test]
    fn the_eccentric_resonances_are_m_2s() {
        let [inner, outer] = ECCENTRIC_RESONANCES;
        assert!((inner.powf(-1.5) - 3.0).abs() < 1e-12);
        assert!((outer.powf(-1.5) - 1.0 / 3.0).abs() < 1e-12);
    }

    #[test]
    fn levels_are_capped_and_graded() {
        let limits = [1.0, 8.0, 64.0, 64.0, 64.0, 2.0, 64.0];
        let caps = [9, 9, 9, 1, 9, 9, 9];
        assert_eq!(
            levels(&limits, &caps, &[], 1.0, 4, 1),
            vec![0, 1, 2, 1, 2, 1, 2]
        );
        assert_eq!(
            levels(&limits, &[9; 7], &[], 1.0, 4, 1),
            vec![0, 1, 2, 3, 2, 1, 2]
        );
        let around = [2..6, 6..6];
        assert_eq!(
            levels(&limits, &[9; 7], &around, 1.0, 4, 1),
            vec![0, 1, 1, 1, 1, 1, 2]
        );
        // bands of at least two rows between a finer and a coarser band
        assert_eq!(
            levels(&limits, &[9; 7], &[], 1.0, 4, 2),
            vec![0, 1, 1, 2, 2, 1, 2]
        );
        assert_eq!(
            work_fraction(&[0, 1, 2, 2]),
            (1.0 + 0.5 + 0.25 + 0.25) / 4.0
        );
    }

    /// The paper's pair at 384×640 from the initial state (the CFL limit of sound and
    /// viscosity, and the shear): the work of a multirate step against single-rate
    /// steps, up to 8× and 16× dt0, with the forcing cap and the planets'
    /// neighbourhoods at one level, and without either.
    #[test]
    fn the_paper_pair_needs_a_fraction_of_the_updates() {
        let cfg = Config::from_toml_str(preset_text("paper-2to1").unwrap(), "paper-2to1").unwrap();
        let m = Member::new(cfg).unwrap();
        let g = Radii::of(&m.cfg);
        let limits = row_limits(&m, &g, &initial_row_inverse(&m, &g));
        let dt0 = limits.iter().cloned().fold(f64::INFINITY, f64::min);
        let caps = forcing_cap(&m, &g);
        let mut together = planet_neighbourhoods(&m, &g, NEIGHBOURHOOD_H);
        together.extend(eccentric_spans(&m, &g, NEIGHBOURHOOD_H));
        let free = vec![u32::MAX; g.nr];
        for max_level in [3, 4, 6] {
            let w = MIN_BAND_ROWS;
            let both = work_fraction(&levels(&limits, &caps, &together, dt0, max_level, w));
            let capped = work_fraction(&levels(&limits, &caps, &[], dt0, max_level, w));
            let none = work_fraction(&levels(&limits, &free, &[], dt0, max_level, w));
            println!(
                "up to {}× dt0: {:.2}× fewer updates (cap and neighbourhoods), {:.2}× (cap), {:.2}× (neither)",
                1 << max_level,
                1.0 / both,
                1.0 / capped,
                1.0 / none
            );
            assert!(
                both >= capped && capped >= none && 1.0 / both > 1.5,
                "{both} {capped} {none}"
            );
        }
    }
}
