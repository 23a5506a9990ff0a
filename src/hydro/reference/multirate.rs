//! The multirate step as plain loops: each row steps with its own dt_j = 2^{L_j} dt0,
//! the levels L_j given (`levels`, neighbouring rows at most one level apart), and the
//! whole grid arrives at t + 2^{max L} dt0 (docs/physics.md, "Multirate stepping").
//!
//! Berger & Colella (1989), recursively from the coarsest level down, on the
//! operator-split step of `step` (source, then transport):
//! 1. the rows of level L take one step of dt_L from t, the finer rows (all at t) as
//!    they are, each coarser row at t interpolated linearly between its own step's
//!    start and end (`at_time`) along its uniform motion s_j, as
//!    (1 − w)·T(w s_j) U_start plus w·T((w − 1) s_j) U_end, w the fraction of its
//!    step gone, T the shift of a row by a number of cells (`shift_row`: whole cells
//!    re-indexed, the fraction by sixth-order Lagrange interpolation): exact to that
//!    order for a row that only moves with its uniform motion, and otherwise second
//!    order in time; blending the two ends where they stand would smear what the
//!    orbital advection carries by a fraction of the coarse step's motion;
//! 2. the rows of level L − 1 take two steps of dt_L/2, the same way;
//! 3. refluxing (`reflux`): at each face between a row of level L and a finer row,
//!    the coarse row gets what crossed the face in the finer row's two steps less what
//!    crossed it in its own, so what left one side is what the other received, to
//!    round-off. The radial stage is the only one that crosses a radial face; the
//!    azimuthal stages have since moved the coarse row by s_j, so the correction is
//!    moved by T(s_j) too (it conserves: T's weights sum to one, so it keeps the
//!    row's sum).
//!
//! Each level's step is `source` and `transport` over the whole grid, of which only
//! that level's rows are kept: the same arithmetic as the single-rate step row by row,
//! which is what makes one level everywhere the single-rate step, bit for bit.

use super::common::Mesh;
use super::source::source;
use super::transport::{transported, Cell, Crossed};
use crate::config::Config;
use crate::hydro::terms::Terms;
use crate::hydro::BodyStep;

use crate::hydro::multirate::GHOST_ROWS;

/// One multirate step of the whole grid from t: 2^{max L} steps of dt0 for the rows
/// of level 0, one of 2^{max L} dt0 for those of the highest. `bodies(t)` are the
/// bodies at t in the grid's frame, as `step` takes them.
pub fn multirate_step(
    cfg: &Config,
    cons: &[f64],
    bodies: &dyn Fn(f64) -> Vec<BodyStep>,
    t: f64,
    dt0: f64,
    levels: &[u32],
    terms: Terms,
) -> Vec<f64> {
    Multirate::new(cfg, cons, bodies, dt0, levels, terms, true).run(t)
}

/// The step's state between its levels.
struct Multirate<'a> {
    cfg: &'a Config,
    m: Mesh<'a>,
    bodies: &'a dyn Fn(f64) -> Vec<BodyStep>,
    dt0: f64,
    levels: &'a [u32],
    terms: Terms,
    /// Every row at the end of its latest step (the five planes).
    now: Vec<f64>,
    /// Every row at the start of its latest step.
    before: Vec<f64>,
    /// When each row's latest step started.
    started: Vec<f64>,
    /// Each row's uniform motion in its latest step, in cells.
    motion: Vec<f64>,
    /// Per face and column: what crossed it in the coarse row's step, and what has
    /// crossed it so far in the finer row's steps.
    coarse: Vec<Crossed>,
    fine: Vec<Crossed>,
    /// Off only to measure what refluxing mends.
    reflux: bool,
}

impl<'a> Multirate<'a> {
    fn new(
        cfg: &'a Config,
        cons: &[f64],
        bodies: &'a dyn Fn(f64) -> Vec<BodyStep>,
        dt0: f64,
        levels: &'a [u32],
        terms: Terms,
        reflux: bool,
    ) -> Multirate<'a> {
        let m = Mesh::new(cfg);
        let (nr, nphi) = (m.g.nr, m.g.nphi);
        assert_eq!(levels.len(), nr, "one level per row");
        assert!(
            levels.windows(2).all(|w| w[0].abs_diff(w[1]) <= 1),
            "neighbouring rows at most one level apart: {levels:?}"
        );
        Multirate {
            cfg,
            m,
            bodies,
            dt0,
            levels,
            terms,
            now: cons.to_vec(),
            before: cons.to_vec(),
            started: vec![0.0; nr],
            motion: vec![0.0; nr],
            coarse: vec![[0.0; 5]; nr * nphi],
            fine: vec![[0.0; 5]; nr * nphi],
            reflux,
        }
    }

    fn run(mut self, t: f64) -> Vec<f64> {
        self.step(t);
        self.now
    }

    /// One multirate step from t, in place.
    fn step(&mut self, t: f64) {
        let top = self.levels.iter().copied().max().unwrap_or(0);
        self.advance(top, t);
    }

    fn dt(&self, level: u32) -> f64 {
        self.dt0 * (1u64 << level) as f64
    }

    /// The rows of `level` one step on from t, then the finer levels' two steps each,
    /// then the refluxing of this level's rows.
    fn advance(&mut self, level: u32, t: f64) {
        let dt = self.dt(level);
        let input = self.at_time(level, t);
        let sourced = source(self.cfg, &input, &(self.bodies)(t), dt, self.terms);
        let out = transported(self.cfg, &sourced, dt, self.terms);
        let (nr, nphi) = (self.m.g.nr, self.m.g.nphi);
        let n = nr * nphi;
        for j in (0..nr).filter(|&j| self.levels[j] == level) {
            for p in 0..5 {
                let row = p * n + j * nphi..p * n + (j + 1) * nphi;
                self.before[row.clone()].copy_from_slice(&self.now[row.clone()]);
                self.now[row.clone()].copy_from_slice(&out.planes[row]);
            }
            self.started[j] = t;
            self.motion[j] = out.motion[j];
        }
        for jf in 1..nr {
            let (lo, hi) = (self.levels[jf - 1], self.levels[jf]);
            if lo == hi || (lo.max(hi) != level && lo.min(hi) != level) {
                continue;
            }
            for i in 0..nphi {
                let f = jf * nphi + i;
                let crossed = with_stress(
                    out.crossed[f],
                    &sourced.stressed[jf * nphi..(jf + 1) * nphi],
                    i,
                );
                if lo.max(hi) == level {
                    self.coarse[f] = crossed;
                } else {
                    for (k, c) in crossed.iter().enumerate() {
                        self.fine[f][k] += c;
                    }
                }
            }
        }
        if level > 0 {
            self.advance(level - 1, t);
            self.advance(level - 1, t + dt / 2.0);
        }
        if self.reflux {
            self.reflux(level);
        }
    }

    /// The grid as level `level` sees it at t: the rows of a coarser level, mid-step,
    /// interpolated between their step's start and end along their motion; every
    /// other row as it is.
    fn at_time(&self, level: u32, t: f64) -> Vec<f64> {
        let (nr, nphi) = (self.m.g.nr, self.m.g.nphi);
        let mut x = self.now.clone();
        // a row farther than GHOST_ROWS from every row of this level does not reach
        // them, or the faces they share with other rows, in a step: it stays as it is
        // (and is not kept)
        let near = |j: usize| {
            let lo = j.saturating_sub(GHOST_ROWS);
            let hi = (j + GHOST_ROWS + 1).min(nr);
            (lo..hi).any(|k| self.levels[k] == level)
        };
        for j in (0..nr).filter(|&j| self.levels[j] > level && near(j)) {
            let w = (t - self.started[j]) / self.dt(self.levels[j]);
            if w == 0.0 {
                put_row(&mut x, j, &row(&self.before, j, nphi));
                continue;
            }
            let s = self.motion[j];
            // each end moved to where the row's uniform motion has it at t
            let ends = [
                (shift_row(&row(&self.before, j, nphi), w * s), 1.0 - w),
                (shift_row(&row(&self.now, j, nphi), (w - 1.0) * s), w),
            ];
            let blend: Vec<Cell> = (0..nphi)
                .map(|i| Cell {
                    s: ends.iter().map(|(e, l)| l * e[i].s).sum(),
                    q: std::array::from_fn(|k| ends.iter().map(|(e, l)| l * e[i].q[k]).sum()),
                })
                .collect();
            put_row(&mut x, j, &blend);
        }
        x
    }

    /// At each face between a row of `level` and a finer row: the coarse row gets
    /// what crossed in the finer steps less what crossed in its own, moved as the
    /// row was after its radial stage.
    fn reflux(&mut self, level: u32) {
        let (nr, nphi) = (self.m.g.nr, self.m.g.nphi);
        let dr = self.m.g.dr;
        for jf in 1..nr {
            let (lo, hi) = (self.levels[jf - 1], self.levels[jf]);
            if lo == hi || lo.max(hi) != level {
                continue;
            }
            // the coarse row, and the sign of what crosses the face into it
            let (c, sign) = if hi > lo { (jf, 1.0) } else { (jf - 1, -1.0) };
            let r = self.m.rc(c as i64);
            let l0 = self.m.disc.ell0(r);
            let scale = sign / (r * dr);
            let mend: Vec<Cell> = (0..nphi)
                .map(|i| {
                    let f = jf * nphi + i;
                    let d: [f64; 5] = std::array::from_fn(|k| self.fine[f][k] - self.coarse[f][k]);
                    self.fine[f] = [0.0; 5];
                    Cell {
                        s: scale * d[0],
                        q: std::array::from_fn(|k| {
                            let ell0 = if k >= 2 { l0 * d[0] } else { 0.0 };
                            scale * (d[k + 1] - ell0)
                        }),
                    }
                })
                .collect();
            let moved = shift_row(&mend, self.motion[c]);
            let mut mended = row(&self.now, c, nphi);
            for (e, d) in mended.iter_mut().zip(&moved) {
                e.s += d.s;
                for k in 0..4 {
                    e.q[k] += d.q[k];
                }
            }
            put_row(&mut self.now, c, &mended);
        }
    }
}

/// What crossed a radial face at column i in a step with what the viscous stress
/// carried across it (`Sourced::stressed`, the face's row of it): the angular
/// momentum of the corner on the cell's left face is the cell's Σδℓ⁻ and its left
/// neighbour's Σδℓ⁺ (each cell holds a copy of both its faces' δℓ, and the angular
/// momentum counts their mean), so the corner at i − 1/2 goes to this column's Σδℓ⁻
/// and the corner at i + 1/2 to its Σδℓ⁺.
fn with_stress(mut crossed: Crossed, stressed: &[f64], i: usize) -> Crossed {
    crossed[3] += stressed[i];
    crossed[4] += stressed[(i + 1) % stressed.len()];
    crossed
}

/// The cells of a periodic row moved on by s cells (any sign): cell i takes the row's
/// value at i − s, whole cells re-indexed and the fraction f = s − ⌊s⌋ interpolated
/// through the six cells around it (`shift_weights`). The kernels' `shift_row` does
/// the same arithmetic.
pub(super) fn shift_row(cells: &[Cell], s: f64) -> Vec<Cell> {
    let n = cells.len() as i64;
    let whole = s.floor();
    let w = shift_weights(s - whole);
    (0..n)
        .map(|i| {
            let mut out = Cell::default();
            for (k, wk) in w.iter().enumerate() {
                let e = &cells[(i - whole as i64 + k as i64 - 3).rem_euclid(n) as usize];
                out.s += wk * e.s;
                for q in 0..4 {
                    out.q[q] += wk * e.q[q];
                }
            }
            out
        })
        .collect()
}

/// The weights of cells i − n − 3 … i − n + 2 in the value at i − n − f, f ∈ [0, 1):
/// Lagrange's through six points, w_m = Π_{p ≠ m} (x − p)/(m − p), x = −f, m, p ∈
/// −3..2, as products of the differences d = x − p from the left and from the right
/// over the denominators (−120, 24, −12, 12, −24, 120), in the kernels' order. They
/// sum to one, and at f = 0 are exactly (0, 0, 0, 1, 0, 0).
pub(crate) fn shift_weights(f: f64) -> [f64; 6] {
    let x = -f;
    let d = [x + 3.0, x + 2.0, x + 1.0, x, x - 1.0, x - 2.0];
    let (l1, r4) = (d[0], d[5]);
    let (l2, r3) = (l1 * d[1], d[4] * r4);
    let (l3, r2) = (l2 * d[2], d[3] * r3);
    let (l4, r1) = (l3 * d[3], d[2] * r2);
    let (l5, r0) = (l4 * d[4], d[1] * r1);
    [
        r0 / -120.0,
        l1 * r1 / 24.0,
        l2 * r2 / -12.0,
        l3 * r3 / 12.0,
        l4 * r4 / -24.0,
        l5 / 120.0,
    ]
}

/// Row j of the five planes `x` (rows of `nphi` cells) as cells: Σ, and the momenta
/// in `q`.
fn row(x: &[f64], j: usize, nphi: usize) -> Vec<Cell> {
    let n = x.len() / 5;
    (0..nphi)
        .map(|i| {
            let c = j * nphi + i;
            Cell {
                s: x[c],
                q: std::array::from_fn(|k| x[c + (k + 1) * n]),
            }
        })
        .collect()
}

/// `row`'s inverse: the cells into row j of the five planes `x`.
fn put_row(x: &mut [f64], j: usize, cells: &[Cell]) {
    let (n, nphi) = (x.len() / 5, cells.len());
    for (i, e) in cells.iter().enumerate() {
        let c = j * nphi + i;
        x[c] = e.s;
        for k in 0..4 {
            x[c + (k + 1) * n] = e.q[k];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::{Boundary, Planet};
    use crate::hydro::profiles::Disc;
    use crate::hydro::reference::step;

    /// The paper's disc on a small grid, closed walls and no wave-killing zones (so
    /// that the mass in the grid can change only through what crosses a face), with
    /// one planet whose wake crosses the bands.
    fn config(nr: u32, nphi: u32) -> Config {
        let mut c = Config::default();
        c.grid.nr = nr;
        c.grid.nphi = nphi;
        c.grid.r_min = 0.5;
        c.grid.r_max = 1.8;
        c.numerics.boundary = Boundary::Closed;
        c.planets = vec![Planet {
            name: "B".into(),
            mass: 1e-4,
            a: Some(1.0),
            ..Default::default()
        }];
        c.validate().unwrap_or_else(|e| panic!("{e}"));
        c
    }

    fn terms() -> Terms {
        Terms(Terms::ALL.0 & !Terms::DAMPING.0)
    }

    /// The initial disc, Σ perturbed by a smooth bump and v_r and δv by ripples, so
    /// that mass crosses every face; each face's velocity the same from both sides.
    fn state(cfg: &Config) -> Vec<f64> {
        let m = Mesh::new(cfg);
        let (nr, nphi) = (m.g.nr, m.g.nphi);
        let n = nr * nphi;
        let (dr, dphi) = (m.g.dr, m.g.dphi);
        let vr = |r: f64, phi: f64| 0.01 * (9.0 * r + phi).sin();
        let dv = |r: f64, phi: f64| 0.002 * (phi + 3.0 * r).sin();
        let mut x = vec![0.0; 5 * n];
        for j in 0..nr {
            let (r, rin) = (m.rc(j as i64), m.rf(j as i64));
            for i in 0..nphi {
                let phi = m.g.phi(i);
                let bump = (2.0 * phi).cos() * (-((r - 1.1) / 0.15).powi(2)).exp();
                let s = Disc::of(cfg).sigma(r) * (1.0 + 0.2 * bump);
                let c = j * nphi + i;
                let wall = |k: usize| k > 0 && k < nr;
                x[c] = s;
                x[c + n] = if wall(j) { s * vr(rin, phi) } else { 0.0 };
                x[c + 2 * n] = if wall(j + 1) {
                    s * vr(rin + dr, phi)
                } else {
                    0.0
                };
                x[c + 3 * n] = s * r * dv(r, phi - 0.5 * dphi);
                x[c + 4 * n] = s * r * dv(r, phi + 0.5 * dphi);
            }
        }
        x
    }

    fn bodies(cfg: &Config) -> impl Fn(f64) -> Vec<BodyStep> + '_ {
        let m = crate::hydro::Member::new(cfg.clone()).unwrap();
        move |t| {
            m.orbits
                .iter()
                .map(|o| crate::hydro::body_at(o, &m.disc, cfg.numerics.frame_rotation, t))
                .collect()
        }
    }

    fn mass(cfg: &Config, x: &[f64]) -> f64 {
        let m = Mesh::new(cfg);
        let nphi = m.g.nphi;
        (0..m.g.nr)
            .map(|j| m.rc(j as i64) * x[j * nphi..(j + 1) * nphi].iter().sum::<f64>())
            .sum()
    }

    fn max_diff(a: &[f64], b: &[f64]) -> f64 {
        a.iter()
            .zip(b)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max)
    }

    /// Steps of the single-rate reference from t = 0.
    fn single(cfg: &Config, x: &[f64], dt: f64, steps: usize) -> Vec<f64> {
        let b = bodies(cfg);
        (0..steps).fold(x.to_vec(), |x, s| {
            step(cfg, &x, &b(s as f64 * dt), dt, terms())
        })
    }

    /// Multirate steps from t = 0, each 2^{max L} dt0.
    fn multi(cfg: &Config, x: &[f64], dt0: f64, levels: &[u32], steps: usize) -> Vec<f64> {
        let b = bodies(cfg);
        let long = dt0 * (1u64 << levels.iter().max().unwrap()) as f64;
        let mut mr = Multirate::new(cfg, x, &b, dt0, levels, terms(), true);
        for s in 0..steps {
            mr.step(s as f64 * long);
        }
        mr.now
    }

    /// The row shift keeps the row's sum (to round-off: its weights sum to one), is the
    /// identity at whole cells, and moves a wave of 8 cells per wavelength and amplitude
    /// 0.1 by any fraction of a cell within 2e-4: the interpolation's error is at most
    /// 0.1 · (kΔφ)^6 · (0.5 · 1.5 · 2.5)² / 6! = 1.1e-4, at half a cell.
    #[test]
    fn the_row_shift_conserves_and_moves_a_wave() {
        let n = 64;
        let k = 2.0 * std::f64::consts::PI / 8.0;
        let wave = |x: f64| 1.0 + 0.1 * (k * x).sin();
        let row: Vec<Cell> = (0..n)
            .map(|i| Cell {
                s: wave(i as f64),
                q: [0.0; 4],
            })
            .collect();
        assert_eq!(shift_weights(0.0), [0.0, 0.0, 0.0, 1.0, 0.0, 0.0]);
        let whole = shift_row(&row, -3.0);
        assert!((0..n).all(|i| whole[i].s == row[(i + 3) % n].s));
        for s in [0.3, -2.7, 5.5] {
            let moved = shift_row(&row, s);
            let sum = |r: &[Cell]| r.iter().map(|c| c.s).sum::<f64>();
            assert!((sum(&moved) - sum(&row)).abs() < 1e-13 * sum(&row), "{s}");
            let err = (0..n)
                .map(|i| (moved[i].s - wave(i as f64 - s)).abs())
                .fold(0.0, f64::max);
            assert!(err < 2e-4, "shift {s}: {err:e}");
        }
    }

    const DT0: f64 = 0.02;

    /// One level everywhere is the single-rate step of that level's dt, bit for bit.
    #[test]
    fn one_level_everywhere_is_the_single_rate_step() {
        let cfg = config(24, 48);
        let x = state(&cfg);
        for level in [0, 1, 2] {
            let dt = DT0 * (1 << level) as f64;
            let want = single(&cfg, &x, dt, 1);
            let got = multi(&cfg, &x, DT0, &[level; 24], 1);
            assert_eq!(got, want, "level {level} everywhere");
        }
    }

    /// Bands of three levels: the mass in the closed grid is kept to round-off, as the
    /// single-rate step keeps it (1e-14 of it: 24×48 cells of a few ulps each), and
    /// without refluxing it is not.
    #[test]
    fn refluxing_keeps_the_mass_across_band_faces() {
        let cfg = config(24, 48);
        let x = state(&cfg);
        let levels: Vec<u32> = (0..24).map(|j| [0, 1, 2, 1][j / 6]).collect();
        let m0 = mass(&cfg, &x);
        let single_rate = mass(&cfg, &single(&cfg, &x, DT0, 8));
        let b = bodies(&cfg);
        let mut with = x.clone();
        let mut without = x.clone();
        for s in 0..2 {
            let t = s as f64 * 4.0 * DT0;
            with = multirate_step(&cfg, &with, &b, t, DT0, &levels, terms());
            without = Multirate::new(&cfg, &without, &b, DT0, &levels, terms(), false).run(t);
        }
        let [e_single, e_with, e_without] =
            [single_rate, mass(&cfg, &with), mass(&cfg, &without)].map(|m| (m - m0).abs() / m0);
        println!("mass error: single rate {e_single:.1e}, multirate {e_with:.1e}, without refluxing {e_without:.1e}");
        assert!(
            e_single < 1e-14 && e_with < 1e-14,
            "{e_single:e} {e_with:e}"
        );
        assert!(
            e_without > 1e-9,
            "refluxing mends nothing here: {e_without:e}"
        );
    }

    /// The angular momentum of the grid, Σ_cells (ℓ0 Σ + ½(Σδℓ⁻ + Σδℓ⁺)) r Δr Δφ.
    fn angular_momentum(cfg: &Config, x: &[f64]) -> f64 {
        let m = Mesh::new(cfg);
        let (nr, nphi) = (m.g.nr, m.g.nphi);
        let n = nr * nphi;
        (0..nr)
            .map(|j| {
                let r = m.rc(j as i64);
                let l0 = m.disc.ell0(r);
                let row = j * nphi..(j + 1) * nphi;
                let l: f64 = row
                    .map(|c| l0 * x[c] + 0.5 * (x[c + 3 * n] + x[c + 4 * n]))
                    .sum();
                l * r * m.g.dr * m.g.dphi
            })
            .sum()
    }

    /// A viscous disc (α = 0.01), no planet: the angular momentum changes only through
    /// the walls' viscous stress, at single rate and in the multirate step alike, once
    /// what the stress carried across each band face is refluxed with the rest. The
    /// wall rows are at the top level, so that the stress on each wall acts once per
    /// multirate step, from its start (`Sourced::stressed` of faces 0 and nr). Kept to
    /// 1e-14 of the grid's angular momentum (the closed inviscid disc's round-off);
    /// with the stress's share left out of the refluxing, 7e-11 (3e-16 with it).
    #[test]
    fn refluxing_keeps_the_angular_momentum_of_a_viscous_disc() {
        let mut cfg = config(30, 48);
        cfg.planets.clear();
        cfg.disc.alpha = Some(0.01);
        cfg.validate().unwrap();
        let x = state(&cfg);
        let terms = Terms(terms().0 & !Terms::PLANETS.0);
        let levels: Vec<u32> = (0..30).map(|j| [2, 1, 0, 1, 2][j / 6]).collect();
        let long = 4.0 * DT0;
        let nphi = cfg.grid.nphi as usize;
        let nr = cfg.grid.nr as usize;
        let none = |_: f64| Vec::new();
        let dphi = Mesh::new(&cfg).g.dphi;
        let l0 = angular_momentum(&cfg, &x);
        let mut now = x.clone();
        let mut walls = 0.0;
        for s in 0..3 {
            let t = s as f64 * long;
            let st = source(&cfg, &now, &[], long, terms).stressed;
            let inner: f64 = st[..nphi].iter().sum();
            let outer: f64 = st[nr * nphi..].iter().sum();
            walls += (inner - outer) * dphi;
            now = multirate_step(&cfg, &now, &none, t, DT0, &levels, terms);
        }
        let l1 = angular_momentum(&cfg, &now);
        let off = (l1 - l0 - walls).abs() / l0.abs();
        println!(
            "angular momentum {l0:.6e}: walls moved {:.3e} of it, the rest {off:.1e}",
            walls / l0
        );
        assert!(
            walls.abs() > 1e-9 * l0.abs(),
            "the walls do nothing: {walls:e}"
        );
        assert!(
            off < 1e-14,
            "{off:e} of the angular momentum unaccounted for"
        );
    }

    /// Half the rows at 2 dt0: the multirate result is closer to the single-rate one
    /// at dt0 than the single-rate one at 2 dt0 is (the fine half is the fine step's
    /// but for what crosses from the interface; the coarse half the coarse step's).
    #[test]
    fn a_coarse_band_errs_no_more_than_the_coarse_step() {
        let cfg = config(24, 48);
        let x = state(&cfg);
        let levels: Vec<u32> = (0..24).map(|j| u32::from(j >= 12)).collect();
        let fine = single(&cfg, &x, DT0, 8);
        let coarse = single(&cfg, &x, 2.0 * DT0, 4);
        let got = multi(&cfg, &x, DT0, &levels, 4);
        let (e_mr, e_c) = (max_diff(&got, &fine), max_diff(&coarse, &fine));
        println!("max |multirate − fine| {e_mr:.3e}, |coarse − fine| {e_c:.3e}");
        assert!(e_mr > 0.0 && e_mr < 0.8 * e_c, "{e_mr:e} against {e_c:e}");
    }

    /// A sound pulse (Σ up by 1e-4 of Σ0 in a Gaussian of `width` cells, v_r = c_s
    /// δΣ/Σ0: a simple wave moving outwards) sent from r = 0.85 across a band face at
    /// r = 1 into rows of twice the step (Courant number 0.4 there): the largest
    /// departure in the fine rows, over the amplitude, once the pulse has crossed
    /// (t = 5, the pulse then at r ≈ 1.1). Measured against the single-rate run, less
    /// the same departure without the pulse (what the band face does to the
    /// background disc is not a reflection).
    fn reflected(width: f64) -> f64 {
        let mut cfg = config(160, 16);
        cfg.grid.r_min = 0.6;
        cfg.grid.r_max = 1.4;
        cfg.planets.clear();
        cfg.validate().unwrap_or_else(|e| panic!("{e}"));
        let m = Mesh::new(&cfg);
        let (nr, nphi) = (160, 16);
        let n = nr * nphi;
        let (dt0, steps) = (0.02, 125);
        let levels: Vec<u32> = (0..nr).map(|j| u32::from(m.rc(j as i64) > 1.0)).collect();
        let amp = 1e-4;
        let disc = Disc::of(&cfg);
        let pulse = |r: f64| amp * (-((r - 0.85) / (width * m.g.dr)).powi(2)).exp();
        let mut calm = vec![0.0; 5 * n];
        let mut wave = vec![0.0; 5 * n];
        for j in 0..nr {
            let (r, rin) = (m.rc(j as i64), m.rf(j as i64));
            let s0 = disc.sigma(r);
            let s = s0 * (1.0 + pulse(r));
            let v = |rf: f64| disc.cs2(rf).sqrt() * pulse(rf);
            for i in 0..nphi {
                let c = j * nphi + i;
                calm[c] = s0;
                wave[c] = s;
                if j > 0 {
                    wave[c + n] = s * v(rin);
                }
                if j + 1 < nr {
                    wave[c + 2 * n] = s * v(rin + m.g.dr);
                }
            }
        }
        let depart = |x: &[f64]| {
            let (mr, sr) = (
                multi(&cfg, x, dt0, &levels, steps),
                single(&cfg, x, dt0, 2 * steps),
            );
            (0..n).map(|c| mr[c] - sr[c]).collect::<Vec<f64>>()
        };
        let (dw, dc) = (depart(&wave), depart(&calm));
        // the fine rows the pulse has left (its tail there under 1e-16 of it)
        (0..nr)
            .filter(|&j| m.rc(j as i64) < 0.97)
            .flat_map(|j| (0..nphi).map(move |i| j * nphi + i))
            .map(|c| (dw[c] - dc[c]).abs() / disc.sigma(m.rc((c / nphi) as i64)) / amp)
            .fold(0.0, f64::max)
    }

    /// What comes back from the band face: for a pulse of 6 cells (a wake at 2.5
    /// cells per H, 192×320, is sharper; at 384×640, 5), 1.6e-3 of its amplitude,
    /// with the bands' states blended linearly in time (a quadratic blend through the
    /// step before gave 1.7e-3: the blend is not what reflects). It is the coarse
    /// rows' own time error, seen from the fine rows as a change of the medium. The
    /// bound leaves a factor 1.6 over the measurement; 1e-3 is not yet met.
    #[test]
    fn a_pulse_crosses_a_band_face_reflecting_little() {
        let back = reflected(6.0);
        println!("reflected: {back:.2e} of a pulse of 6 cells");
        assert!(back < 2.5e-3, "{back:e}");
    }

    /// The torque on a planet from the state, as `torque::cpu_reference` has it.
    fn torque(cfg: &Config, x: &[f64], t: f64) -> f64 {
        let m = crate::hydro::Member::new(cfg.clone()).unwrap();
        let g = crate::hydro::profiles::Radii::of(cfg);
        let n = g.nr * g.nphi;
        let disc = &m.disc;
        crate::hydro::torque::cpu_reference(
            &x[..n],
            &g,
            &m.orbits[0],
            |r| disc.aspect(r),
            cfg.numerics.frame_rotation,
            t,
        )
        .0
    }

    /// The paper's disc from r = 0.2 (96×256), a planet of μ = 1e-4 at r = 1 where
    /// the CFL limit allows 8× the inner edge's step: the torque over the second half
    /// of its first orbit with the planner's levels (`hydro::multirate`), with no band
    /// face within `NEIGHBOURHOOD_H` of the planet and with the faces where the
    /// forcing cap alone puts them (the nearest 0.8 H from it), against the
    /// single-rate run. Measured: 4.9e-4 and 3.9e-2 (2.6 H away: 1.2e-2). The bound
    /// 0.5% is the issue's; the other, 1%, is what a face among the torque's rows
    /// costs at least. 2–3 minutes: the validation tier.
    #[test]
    #[ignore = "validation tier: cargo test --release -- --ignored"]
    fn no_band_face_near_a_planet_keeps_its_torque() {
        use crate::hydro::multirate::{forcing_cap, levels, planet_neighbourhoods, row_limits};
        use crate::hydro::timestep::initial_row_inverse;
        let (nr, nphi) = (96usize, 256usize);
        let mut cfg = config(nr as u32, nphi as u32);
        cfg.grid.r_min = 0.2;
        cfg.grid.r_max = 2.0;
        cfg.numerics.subcell_remap = crate::config::SubcellRemap::Ppm;
        cfg.validate().unwrap_or_else(|e| panic!("{e}"));
        let member = crate::hydro::Member::new(cfg.clone()).unwrap();
        let g = crate::hydro::profiles::Radii::of(&cfg);
        let limits = row_limits(&member, &g, &initial_row_inverse(&member, &g));
        let dt0 = limits.iter().cloned().fold(f64::INFINITY, f64::min);
        let caps = forcing_cap(&member, &g);
        let reaches = [crate::hydro::multirate::NEIGHBOURHOOD_H, [0.0; 2]];
        let plans: Vec<Vec<u32>> = reaches
            .iter()
            .map(|&k| {
                levels(
                    &limits,
                    &caps,
                    &planet_neighbourhoods(&member, &g, k),
                    dt0,
                    3,
                    crate::hydro::multirate::MIN_BAND_ROWS,
                )
            })
            .collect();
        let m = Mesh::new(&cfg);
        let n = nr * nphi;
        let mut x = vec![0.0; 5 * n];
        for j in 0..nr {
            for i in 0..nphi {
                x[j * nphi + i] = m.disc.sigma(m.rc(j as i64));
            }
        }
        let all = Terms::ALL;
        let b = bodies(&cfg);
        let long = 8.0 * dt0;
        let coarse_steps = (std::f64::consts::TAU / long).round() as usize;
        let half = coarse_steps / 2;
        let mut sr = x.clone();
        let mut mean_sr = 0.0;
        for s in 0..coarse_steps * 8 {
            let t = s as f64 * dt0;
            if s % 8 == 0 && s / 8 >= half {
                mean_sr += torque(&cfg, &sr, t);
            }
            sr = step(&cfg, &sr, &b(t), dt0, all);
        }
        let run = |lv: &[u32]| {
            let mut mr = Multirate::new(&cfg, &x, &b, dt0, lv, all, true);
            let mut mean = 0.0;
            for s in 0..coarse_steps {
                let t = s as f64 * long;
                if s >= half {
                    mean += torque(&cfg, &mr.now, t);
                }
                mr.step(t);
            }
            mean
        };
        let rel = |v: f64| (v - mean_sr).abs() / mean_sr.abs();
        let [kept, near] = [0, 1].map(|k| rel(run(&plans[k])));
        println!("torque {mean_sr:.4e}; multirate apart by {kept:.2e} (faces away), {near:.2e} (a face near)");
        assert!(kept < 5e-3 && near > 1e-2, "{kept:e} {near:e}");
    }
}
