//! Host side of `shaders/spectral_shift.wgsl`: with `subcell_remap = "spectral"`,
//! each row's uniform fraction as an exact shift of its trigonometric interpolant (or
//! with PPM where that shift would ring), then its whole cells; one invocation per
//! row.

use super::buffers::Buf;
use super::kernels::{Access::*, Groups, Kernel, Variant};
use super::profiles::{Disc, Radii};
use crate::config::{Config, Numerics};
use crate::planets::orbits_of;
use std::fmt::Write;

/// The row-uniform shift of the orbital advection, in Fourier space.
pub const SPECTRAL_SHIFT: Kernel = Kernel {
    name: "spectral_shift",
    file: "spectral_shift.wgsl",
    wgsl: include_str!("../../shaders/spectral_shift.wgsl"),
    bindings: &[
        (Buf::Grid, Uniform),
        (Buf::Profiles, Read),
        (Buf::Bands, Read),
        (Buf::Rowsum, Read),
        (Buf::Angles, Read),
        (Buf::Cons, ReadWrite),
        (Buf::ConsL, ReadWrite),
        (Buf::Spectrum, ReadWrite),
        (Buf::SpectrumL, ReadWrite),
        (Buf::Status, ReadWrite),
    ],
    generated: Some(fft_schedule),
    runs: Numerics::spectral_shift,
    groups: Groups::Rows,
};

/// Which rows take the spectral shift (the `P_SPECTRAL` plane): those within
/// `numerics.spectral_reach` scale heights H = h(a)·a of some body's radial excursion
/// [a(1 − e), a(1 + e)], planets and passive particles alike (a passive's torque is
/// measured too). The torque on a planet below the thermal mass (μ < h³) comes from
/// the gas within a few H of it: its Lindblad torque density falls as |r − a|⁻⁴
/// beyond ~H (Goldreich & Tremaine 1980; Ward 1997), so the rows beyond 6 H carry
/// about (1.3/6)³ of it, and there PPM's remap error on the wake, tens of per cent,
/// weighs on the torque by that fraction (docs/physics.md). A planet of a thermal mass
/// or more shocks its wake within about H (Goodman & Rafikov 2001) and carves the
/// disc far out, so with one every row is taken; so too without any body, or if the
/// orbits cannot be made (the configuration's check names the field).
pub fn spectral_rows(cfg: &Config) -> Vec<bool> {
    let g = Radii::of(cfg);
    let disc = Disc::of(cfg);
    let reach = cfg.numerics.spectral_reach;
    let orbits = orbits_of(cfg).unwrap_or_default();
    let thermal = orbits.iter().any(|o| o.mu >= disc.aspect(o.a).powi(3));
    if thermal || orbits.is_empty() {
        return vec![true; g.nr];
    }
    let bands: Vec<(f64, f64)> = orbits
        .iter()
        .map(|o| {
            let room = reach * disc.aspect(o.a) * o.a;
            (o.a * (1.0 - o.e) - room, o.a * (1.0 + o.e) + room)
        })
        .collect();
    (0..g.nr as i64)
        .map(|j| {
            let r = g.centre(j);
            bands.iter().any(|&(lo, hi)| r >= lo && r <= hi)
        })
        .collect()
}

/// How many rows of a member take the spectral shift: `spectral_rows`' count, or 0
/// where the numerics run no spectral shift (summary.json's `spectral_rows`).
pub fn spectral_row_count(cfg: &Config) -> usize {
    if cfg.numerics.spectral_shift() {
        spectral_rows(cfg).iter().filter(|&&on| on).count()
    } else {
        0
    }
}

/// The row lengths of the four-step transform of a row of n cells (Bailey 1990):
/// n = n1 · n2, n1 the largest divisor of n not above √n.
pub fn four_step(n: u32) -> (u32, u32) {
    let n1 = (1..=n)
        .take_while(|d| d * d <= n)
        .filter(|d| n.is_multiple_of(*d))
        .max()
        .unwrap_or(1);
    (n1, n / n1)
}

/// The complex values a generated DFT works on, by the prefix of their WGSL helpers
/// (`zadd`, `ladd`, `aadd`, …): `Z3`, every field of a cell; `l`, Σ alone
/// (`vec2<real>`); `a`, the momenta alone (`vec4<real>`, two complex values).
#[derive(Clone, Copy)]
enum Signal {
    Z3,
    Sigma,
    Momenta,
}

impl Signal {
    fn ty(self) -> &'static str {
        match self {
            Signal::Z3 => "Z3",
            Signal::Sigma => "vec2<real>",
            Signal::Momenta => "vec4<real>",
        }
    }

    fn prefix(self) -> &'static str {
        match self {
            Signal::Z3 => "z",
            Signal::Sigma => "l",
            Signal::Momenta => "a",
        }
    }
}

/// `fft_shift` for rows of `v.nphi` cells as WGSL: the exact shift of a row by the
/// fraction c as a four-step transform (`four_step`), whose column transforms are
/// written out here, every index a constant, so that a software adapter keeps their
/// values in registers (an indexed private array costs it a load per lane). Step 1
/// (`twiddled_columns`): for each n2 < len2, the DFT over n1 of the cells
/// n2 + len2·n1, twiddled by ω^{n2 k1} (ω = e^{−2πi/N}); step 2 (`shifted_rows`): for
/// each k1 < len1, the DFT over n2 (modes k1 + len1·k2), the modes' factors, the
/// inverse; step 3, step 1's adjoint, for Σ alone (`untwiddled_sigma`), so that the
/// fallback's check can read the shifted Σ before the momenta are written; then, in
/// `untwiddled_momenta`, for the momenta, straight into the row at its whole-cell
/// offset (a pass over memory fewer), or into `spectrum` (`kept`) for a row the
/// check has to read or replace. Steps 1 and 2 run in place in `spectrum` and
/// `spectrum_l`.
fn fft_schedule(v: Variant) -> String {
    let n = v.nphi.max(1);
    let (n1, n2) = four_step(n);
    let mut s = format!("const N1: u32 = {n1}u;\nconst N2: u32 = {n2}u;\n");
    for (name, sig, len, inverse) in [
        ("dft_1", Signal::Z3, n1, false),
        ("dft_2", Signal::Z3, n2, false),
        ("idft_2", Signal::Z3, n2, true),
        ("idft_1_l", Signal::Sigma, n1, true),
        ("idft_1_a", Signal::Momenta, n1, true),
    ] {
        let mut e = Emit::new(sig);
        let x: Vec<String> = (0..len).map(|i| format!("x[{i}]")).collect();
        let out = e.dft(&x, inverse);
        let ty = sig.ty();
        let _ = writeln!(
            s,
            "fn {name}(x: array<{ty}, {len}>) -> array<{ty}, {len}> {{\n{}    return array<{ty}, {len}>({});\n}}",
            e.s,
            out.join(", ")
        );
    }
    // The loops' lengths from the uniform or an argument, not the constants, so that
    // the compiler keeps them loops: unrolled, their bodies would make the kernel take
    // minutes to compile on a software adapter.
    let _ = writeln!(s, "fn fft_shift(b: u32, j: u32, c: real) {{");
    let _ = writeln!(
        s,
        "    let len2 = grid.nphi / N1;\n    let len1 = grid.nphi / N2;"
    );
    twiddled_columns(&mut s, n1, n2);
    shifted_rows(&mut s, n1, n2);
    untwiddled_sigma(&mut s, n1, n2);
    let _ = writeln!(s, "}}");
    untwiddled_momenta(&mut s, n1, n2);
    s
}

/// `f(0), f(1), …, f(len − 1)`: the elements of a WGSL array constructor.
fn list(f: &dyn Fn(u32) -> String, len: u32) -> String {
    (0..len).map(f).collect::<Vec<_>>().join(", ")
}

/// Step 1 of `fft_schedule`: each column's DFT over n1, twiddled.
fn twiddled_columns(s: &mut String, n1: u32, n2: u32) {
    let _ = writeln!(s, "    for (var n2 = 0u; n2 < len2; n2++) {{");
    let _ = writeln!(
        s,
        "        let y = dft_1(array<Z3, {n1}>({}));",
        list(&|k| format!("row_z(b, j, n2 + {}u)", k * n2), n1)
    );
    for k in 0..n1 {
        let val = if k == 0 {
            "y[0]".to_string()
        } else {
            format!("zmul(y[{k}], root(n2 * {k}u))")
        };
        let _ = writeln!(s, "        z_store(b, j, n2 + {}u, {val});", k * n2);
    }
    let _ = writeln!(s, "    }}");
}

/// Step 2 of `fft_schedule`: each row's DFT over n2, the modes' factors, the inverse.
fn shifted_rows(s: &mut String, n1: u32, n2: u32) {
    let _ = writeln!(s, "    for (var k1 = 0u; k1 < len1; k1++) {{");
    let _ = writeln!(s, "        let o = k1 * N2;");
    let _ = writeln!(
        s,
        "        let y = dft_2(array<Z3, {n2}>({}));",
        list(&|k| format!("z_load(b, j, o + {k}u)"), n2)
    );
    let _ = writeln!(
        s,
        "        let w = idft_2(array<Z3, {n2}>({}));",
        list(
            &|k| format!("zmul(y[{k}], mode_factor(k1 + {}u, c))", k * n1),
            n2
        )
    );
    for k in 0..n2 {
        let _ = writeln!(s, "        z_store(b, j, o + {k}u, w[{k}]);");
    }
    let _ = writeln!(s, "    }}");
}

/// The inverse DFT over n1 of column n2 untwiddled (step 1's adjoint), of the signal
/// `load(k)` loads at the column's k-th cell.
fn untwiddled(load: &dyn Fn(u32) -> String, sig: Signal, n1: u32) -> String {
    let p = sig.prefix();
    let args = list(
        &|k| {
            if k == 0 {
                load(0)
            } else {
                format!("{p}mul({}, root_conj(n2 * {k}u))", load(k))
            }
        },
        n1,
    );
    format!("idft_1_{p}(array<{}, {n1}>({args}))", sig.ty())
}

/// Step 3 of `fft_schedule` for Σ: the shifted row's Σ, the real part, into
/// `spectrum_l`.
fn untwiddled_sigma(s: &mut String, n1: u32, n2: u32) {
    let _ = writeln!(s, "    for (var n2 = 0u; n2 < len2; n2++) {{");
    let load = |k: u32| format!("spectrum_l[slot(b, j, n2 + {}u)]", k * n2);
    let _ = writeln!(
        s,
        "        let y = {};",
        untwiddled(&load, Signal::Sigma, n1)
    );
    for k in 0..n1 {
        let _ = writeln!(
            s,
            "        spectrum_l[slot(b, j, n2 + {}u)].x = y[{k}].x;",
            k * n2
        );
    }
    let _ = writeln!(s, "    }}");
}

/// Step 3 of `fft_schedule` for the momenta, over the first `cols` columns:
/// `untwiddled_momenta` writes the shifted cells (Σ from `untwiddled_sigma`) into the
/// row n whole cells on (`shifted_to_row`); `untwiddled_momenta_kept` into `spectrum`.
fn untwiddled_momenta(s: &mut String, n1: u32, n2: u32) {
    let mut emit = |name: &str, args: &str, sink: &dyn Fn(u32, u32) -> String| {
        let load = |k: u32| format!("spectrum[slot(b, j, n2 + {}u)]", k * n2);
        let _ = writeln!(s, "fn {name}(b: u32, j: u32, {args}cols: u32) {{");
        let _ = writeln!(s, "    for (var n2 = 0u; n2 < cols; n2++) {{");
        let _ = writeln!(
            s,
            "        let y = {};",
            untwiddled(&load, Signal::Momenta, n1)
        );
        for k in 0..n1 {
            let _ = writeln!(s, "        {};", sink(k * n2, k));
        }
        let _ = writeln!(s, "    }}\n}}");
    };
    emit("untwiddled_momenta", "n: u32, ", &|at, k| {
        format!(
            "shifted_to_row(b, j, n2 + {at}u, n, Q5(spectrum_l[slot(b, j, n2 + {at}u)].x, y[{k}]))"
        )
    });
    emit("untwiddled_momenta_kept", "", &|at, k| {
        format!("spectrum[slot(b, j, n2 + {at}u)] = y[{k}]")
    });
}

/// Straight-line WGSL of a DFT over one kind of `Signal`: `let` temporaries in `s`.
struct Emit {
    s: String,
    next: usize,
    p: &'static str,
}

impl Emit {
    fn new(sig: Signal) -> Self {
        Emit {
            s: String::new(),
            next: 0,
            p: sig.prefix(),
        }
    }

    fn bind(&mut self, expr: String) -> String {
        let name = format!("t{}", self.next);
        self.next += 1;
        let _ = writeln!(self.s, "    let {name} = {expr};");
        name
    }

    /// `{p}{op}(args)`: the helper of this signal's kind.
    fn op(&mut self, op: &str, args: &str) -> String {
        let p = self.p;
        self.bind(format!("{p}{op}({args})"))
    }

    /// The helpers of the forward transform's −i and +i turns (swapped for the
    /// inverse): `mi` multiplies by −i, `pi` by +i.
    fn quarter_turns(inverse: bool) -> (&'static str, &'static str) {
        if inverse {
            ("pi", "mi")
        } else {
            ("mi", "pi")
        }
    }

    /// v · e^{∓2πi num/den} (− forward, + inverse), the quarter turns without a product.
    fn turn(&mut self, v: &str, num: u32, den: u32, inverse: bool) -> String {
        let num = num % den;
        let (minus_i, plus_i) = Self::quarter_turns(inverse);
        match () {
            _ if num == 0 => v.to_string(),
            _ if 2 * num == den => self.op("neg", v),
            _ if 4 * num == den => self.op(minus_i, v),
            _ if 4 * num == 3 * den => self.op(plus_i, v),
            _ => {
                let sign = if inverse { 1.0 } else { -1.0 };
                let a = sign * std::f64::consts::TAU * num as f64 / den as f64;
                self.op(
                    "mul",
                    &format!("{v}, vec2<real>({:?}, {:?})", a.cos(), a.sin()),
                )
            }
        }
    }

    /// The DFT of `x` (or its inverse without the 1/n), decimation in time: radix 4
    /// while it divides, then 2, then the smallest prime factor, written out directly.
    fn dft(&mut self, x: &[String], inverse: bool) -> Vec<String> {
        let n = x.len() as u32;
        if n == 1 {
            return x.to_vec();
        }
        let p = [4, 2]
            .into_iter()
            .find(|p| n.is_multiple_of(*p))
            .unwrap_or_else(|| (3..=n).find(|p| n.is_multiple_of(*p)).unwrap_or(n));
        let m = n / p;
        let subs: Vec<Vec<String>> = (0..p as usize)
            .map(|r| {
                let sub: Vec<String> = x.iter().skip(r).step_by(p as usize).cloned().collect();
                self.dft(&sub, inverse)
            })
            .collect();
        let mut out = vec![String::new(); n as usize];
        for k in 0..m {
            let v: Vec<String> = (0..p)
                .map(|r| self.turn(&subs[r as usize][k as usize], r * k, n, inverse))
                .collect();
            for (q, y) in self.butterfly(&v, inverse).into_iter().enumerate() {
                out[k as usize + m as usize * q] = y;
            }
        }
        out
    }

    /// k·v for a real constant k.
    fn scale(&mut self, v: &str, k: f64) -> String {
        self.op("scale", &format!("{v}, real({k:?})"))
    }

    /// The p-point DFT of v for an odd p from the pairs r, p − r: with
    /// s_r = v_r + v_{p−r} and d_r = v_r − v_{p−r} (r = 1..(p−1)/2), y_0 = v_0 + Σ s_r
    /// and, for q = 1..(p−1)/2, a_q = v_0 + Σ_r cos(2π rq/p) s_r and
    /// b_q = Σ_r sin(2π rq/p) d_r give y_q = a_q ∓ i b_q and y_{p−q} = a_q ± i b_q (−
    /// forward). Half the products of the direct sum, each real times complex.
    fn odd_butterfly(&mut self, v: &[String], inverse: bool) -> Vec<String> {
        let p = v.len();
        let h = (p - 1) / 2;
        let mut s = Vec::with_capacity(h);
        let mut d = Vec::with_capacity(h);
        for r in 1..=h {
            s.push(self.op("add", &format!("{}, {}", v[r], v[p - r])));
            d.push(self.op("sub", &format!("{}, {}", v[r], v[p - r])));
        }
        let mut out = vec![String::new(); p];
        let mut y0 = v[0].clone();
        for sr in &s {
            y0 = self.op("add", &format!("{y0}, {sr}"));
        }
        out[0] = y0;
        let (minus_i, plus_i) = Self::quarter_turns(inverse);
        for q in 1..=h {
            let mut a = v[0].clone();
            let mut b = String::new();
            for r in 1..=h {
                let angle = std::f64::consts::TAU * ((r * q) % p) as f64 / p as f64;
                let cs = self.scale(&s[r - 1], angle.cos());
                a = self.op("add", &format!("{a}, {cs}"));
                let sn = self.scale(&d[r - 1], angle.sin());
                b = if r == 1 {
                    sn
                } else {
                    self.op("add", &format!("{b}, {sn}"))
                };
            }
            let turned = format!("{}{minus_i}({b})", self.p);
            out[q] = self.op("add", &format!("{a}, {turned}"));
            let turned = format!("{}{plus_i}({b})", self.p);
            out[p - q] = self.op("add", &format!("{a}, {turned}"));
        }
        out
    }

    /// The p-point DFT of v: 2 and 4 by sums, an odd p by its pairs (`odd_butterfly`).
    fn butterfly(&mut self, v: &[String], inverse: bool) -> Vec<String> {
        let p = v.len() as u32;
        match p {
            2 => vec![
                self.op("add", &format!("{}, {}", v[0], v[1])),
                self.op("sub", &format!("{}, {}", v[0], v[1])),
            ],
            4 => {
                let s0 = self.op("add", &format!("{}, {}", v[0], v[2]));
                let s1 = self.op("sub", &format!("{}, {}", v[0], v[2]));
                let t0 = self.op("add", &format!("{}, {}", v[1], v[3]));
                let d = self.op("sub", &format!("{}, {}", v[1], v[3]));
                let t1 = self.turn(&d, 1, 4, inverse);
                vec![
                    self.op("add", &format!("{s0}, {t0}")),
                    self.op("add", &format!("{s1}, {t1}")),
                    self.op("sub", &format!("{s0}, {t0}")),
                    self.op("sub", &format!("{s1}, {t1}")),
                ]
            }
            _ => self.odd_butterfly(v, inverse),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::{preset_text, Passive, SPECTRAL_REACH};

    fn preset(name: &str) -> Config {
        Config::from_toml_str(preset_text(name).unwrap(), name).unwrap()
    }

    /// The radii of the rows taken, as (first, last) of each contiguous run.
    fn runs(cfg: &Config) -> Vec<(f64, f64)> {
        let g = Radii::of(cfg);
        let rows = spectral_rows(cfg);
        let mut out: Vec<(f64, f64)> = Vec::new();
        for (j, &on) in rows.iter().enumerate() {
            let r = g.centre(j as i64);
            match (on, j > 0 && rows[j - 1]) {
                (true, true) => out.last_mut().unwrap().1 = r,
                (true, false) => out.push((r, r)),
                _ => {}
            }
        }
        out
    }

    /// The paper's pair: B (a = 1, e = 0.1) and A (a = 2^{2/3}, e = 0.001) on the
    /// paper's disc (h = 0.05): one run of rows from a(1 − e) − 6H of B,
    /// 0.9 − 0.3 = 0.6, to a(1 + e) + 6H of A, 1.5890 + 0.4762 = 2.065: the first
    /// and last row centres inside, within a row (Δr = 0.0099) of those radii; the
    /// rest of the grid takes PPM.
    #[test]
    fn rows_within_the_reach_of_the_pair() {
        let cfg = preset("paper-2to1");
        assert_eq!(cfg.numerics.spectral_reach, SPECTRAL_REACH);
        let dr = Radii::of(&cfg).dr;
        let a = 2f64.powf(2.0 / 3.0);
        let (lo, hi) = (0.9 - 6.0 * 0.05, a * 1.001 + 6.0 * 0.05 * a);
        let got = runs(&cfg);
        assert_eq!(got.len(), 1, "{got:?}");
        assert!(got[0].0 >= lo && got[0].0 < lo + dr, "{got:?} vs {lo}");
        assert!(got[0].1 <= hi && got[0].1 > hi - dr, "{got:?} vs {hi}");
    }

    /// A planet of a thermal mass (μ ≥ h³ = 1.25e-4 on this disc) takes every row;
    /// just below it, the rows within 6 H; at μ = 1e-5, the rows up to 1 + 6 H = 1.3.
    #[test]
    fn a_planet_of_a_thermal_mass_takes_every_row() {
        let mut cfg = preset("circular-planet");
        let dr = Radii::of(&cfg).dr;
        let last = runs(&cfg).last().unwrap().1;
        assert!(last <= 1.3 && last > 1.3 - dr, "{:?}", runs(&cfg));
        cfg.planets[0].mass = 1.2e-4;
        assert_eq!(runs(&cfg).len(), 1);
        assert!(!spectral_rows(&cfg).iter().all(|&on| on));
        cfg.planets[0].mass = 1.26e-4;
        assert!(spectral_rows(&cfg).iter().all(|&on| on));
    }

    /// A passive particle's rows are taken as a planet's (its torque is measured);
    /// without any body every row is; a reach over the grid takes every row.
    #[test]
    fn passives_and_no_body_and_a_wide_reach() {
        let mut cfg = preset("circular-planet");
        cfg.passives.push(Passive {
            name: "Q".into(),
            a: Some(3.0),
            ..Default::default()
        });
        let got = runs(&cfg);
        assert_eq!(got.len(), 2, "{got:?}");
        assert!(got[1].0 < 3.0 - 0.8 && got[1].1 > 3.0 + 0.8, "{got:?}");
        let mut wide = cfg.clone();
        wide.numerics.spectral_reach = 1000.0;
        assert!(spectral_rows(&wide).iter().all(|&on| on));
        cfg.planets.clear();
        cfg.passives.clear();
        assert!(spectral_rows(&cfg).iter().all(|&on| on));
    }
}
