//! Dormand–Prince 5(4) with Hairer's 4th-order dense output (DOPRI5).
//!
//! Why our own: the models are tiny (4 or 7 unknowns) and the callers need the
//! continuous extension on every accepted step (uniform CSV samples, time means,
//! unwrapping Q). A const-generic state keeps the inner loop allocation free,
//! which is what lets `evolve-map` run a hundred evolutions in seconds.

/// Error control: a step is accepted when the RMS of err_i / (atol + rtol·|y_i|) ≤ 1.
#[derive(Debug, Clone, Copy)]
pub struct Tolerances {
    pub rtol: f64,
    pub atol: f64,
    /// Upper bound on the step (0 = none); keeps the dense samples meaningful.
    pub h_max: f64,
    pub max_steps: u64,
}

impl Default for Tolerances {
    fn default() -> Self {
        Tolerances {
            rtol: 1e-10,
            atol: 1e-13,
            h_max: 0.0,
            max_steps: 50_000_000,
        }
    }
}

#[derive(Debug, Clone, Copy, Default)]
pub struct Stats {
    pub accepted: u64,
    pub rejected: u64,
    pub evaluations: u64,
}

/// The interpolant of one accepted step, valid on [t0, t0 + h].
pub struct Dense<const N: usize> {
    pub t0: f64,
    pub h: f64,
    r: [[f64; N]; 5],
}

impl<const N: usize> Dense<N> {
    pub fn t1(&self) -> f64 {
        self.t0 + self.h
    }
    /// y(t) for t in the step (4th order, continuous across steps).
    pub fn eval(&self, t: f64) -> [f64; N] {
        let s = (t - self.t0) / self.h;
        let s1 = 1.0 - s;
        let mut y = [0.0; N];
        for i in 0..N {
            let r = &self.r;
            y[i] = r[0][i] + s * (r[1][i] + s1 * (r[2][i] + s * (r[3][i] + s1 * r[4][i])));
        }
        y
    }
}

// Butcher tableau of Dormand & Prince (1980).
const C2: f64 = 1.0 / 5.0;
const C3: f64 = 3.0 / 10.0;
const C4: f64 = 4.0 / 5.0;
const C5: f64 = 8.0 / 9.0;
const A21: f64 = 1.0 / 5.0;
const A31: f64 = 3.0 / 40.0;
const A32: f64 = 9.0 / 40.0;
const A41: f64 = 44.0 / 45.0;
const A42: f64 = -56.0 / 15.0;
const A43: f64 = 32.0 / 9.0;
const A51: f64 = 19372.0 / 6561.0;
const A52: f64 = -25360.0 / 2187.0;
const A53: f64 = 64448.0 / 6561.0;
const A54: f64 = -212.0 / 729.0;
const A61: f64 = 9017.0 / 3168.0;
const A62: f64 = -355.0 / 33.0;
const A63: f64 = 46732.0 / 5247.0;
const A64: f64 = 49.0 / 176.0;
const A65: f64 = -5103.0 / 18656.0;
const A71: f64 = 35.0 / 384.0;
const A73: f64 = 500.0 / 1113.0;
const A74: f64 = 125.0 / 192.0;
const A75: f64 = -2187.0 / 6784.0;
const A76: f64 = 11.0 / 84.0;
// y5 − y4 weights.
const E1: f64 = 71.0 / 57600.0;
const E3: f64 = -71.0 / 16695.0;
const E4: f64 = 71.0 / 1920.0;
const E5: f64 = -17253.0 / 339200.0;
const E6: f64 = 22.0 / 525.0;
const E7: f64 = -1.0 / 40.0;
// Dense-output weights (Hairer, Nørsett & Wanner, DOPRI5 `contd5`).
const D1: f64 = -12715105075.0 / 11282082432.0;
const D3: f64 = 87487479700.0 / 32700410799.0;
const D4: f64 = -10690763975.0 / 1880347072.0;
const D5: f64 = 701980252875.0 / 199316789632.0;
const D6: f64 = -1453857185.0 / 822651844.0;
const D7: f64 = 69997945.0 / 29380423.0;

fn comb<const N: usize>(y: &[f64; N], h: f64, ks: &[(&[f64; N], f64)]) -> [f64; N] {
    let mut out = *y;
    for (k, a) in ks {
        for i in 0..N {
            out[i] += h * a * k[i];
        }
    }
    out
}

/// Integrate y' = f(t, y) from t0 to t_end, calling `on_step` with the dense
/// interpolant of every accepted step; `on_step` returning false stops early.
/// Errors: a non-finite state or a step size that underflows (stiffness or a
/// singular right-hand side), or more than `max_steps` steps. One Dormand–Prince step
/// with its error control and dense output is one algorithm, kept in one piece.
pub fn integrate<const N: usize, F, C>(
    mut f: F,
    t0: f64,
    y0: [f64; N],
    t_end: f64,
    tol: &Tolerances,
    mut on_step: C,
) -> Result<([f64; N], Stats), String>
where
    F: FnMut(f64, &[f64; N]) -> [f64; N],
    C: FnMut(&Dense<N>) -> bool,
{
    let mut st = Stats::default();
    let span = t_end - t0;
    if span <= 0.0 {
        return Ok((y0, st));
    }
    let h_max = if tol.h_max > 0.0 { tol.h_max } else { span };
    let sc = |a: f64, b: f64| tol.atol + tol.rtol * a.abs().max(b.abs());
    let mut t = t0;
    let mut y = y0;
    let mut k1 = f(t, &y);
    st.evaluations += 1;
    // Initial step (Hairer's `hinit`, first-order estimate).
    let mut h = {
        let (mut d0, mut d1) = (0.0, 0.0);
        for i in 0..N {
            let s = sc(y[i], y[i]);
            d0 += (y[i] / s).powi(2);
            d1 += (k1[i] / s).powi(2);
        }
        let (d0, d1) = ((d0 / N as f64).sqrt(), (d1 / N as f64).sqrt());
        let h0 = if d0 < 1e-5 || d1 < 1e-5 {
            1e-6
        } else {
            0.01 * d0 / d1
        };
        h0.min(h_max).min(span)
    };
    let mut err_old: f64 = 1e-4;
    let mut last_rejected = false;
    loop {
        if st.accepted + st.rejected >= tol.max_steps {
            return Err(format!(
                "more than {} steps before t = {t_end}",
                tol.max_steps
            ));
        }
        let last = t + h >= t_end;
        if last {
            h = t_end - t;
        }
        let k2 = f(t + C2 * h, &comb(&y, h, &[(&k1, A21)]));
        let k3 = f(t + C3 * h, &comb(&y, h, &[(&k1, A31), (&k2, A32)]));
        let k4 = f(
            t + C4 * h,
            &comb(&y, h, &[(&k1, A41), (&k2, A42), (&k3, A43)]),
        );
        let k5 = f(
            t + C5 * h,
            &comb(&y, h, &[(&k1, A51), (&k2, A52), (&k3, A53), (&k4, A54)]),
        );
        let k6 = f(
            t + h,
            &comb(
                &y,
                h,
                &[(&k1, A61), (&k2, A62), (&k3, A63), (&k4, A64), (&k5, A65)],
            ),
        );
        let y1 = comb(
            &y,
            h,
            &[(&k1, A71), (&k3, A73), (&k4, A74), (&k5, A75), (&k6, A76)],
        );
        let k7 = f(t + h, &y1);
        st.evaluations += 6;
        let mut err = 0.0;
        for i in 0..N {
            let e =
                h * (E1 * k1[i] + E3 * k3[i] + E4 * k4[i] + E5 * k5[i] + E6 * k6[i] + E7 * k7[i]);
            err += (e / sc(y[i], y1[i])).powi(2);
        }
        let err = (err / N as f64).sqrt();
        if !err.is_finite() || y1.iter().any(|v| !v.is_finite()) {
            if h.abs() < 1e-14 * t.abs().max(1.0) {
                return Err(format!("non-finite state at t = {t}"));
            }
            h *= 0.2;
            st.rejected += 1;
            last_rejected = true;
            continue;
        }
        if err <= 1.0 {
            // Accepted: build the interpolant before moving on.
            let mut r = [[0.0; N]; 5];
            for i in 0..N {
                let dy = y1[i] - y[i];
                let bspl = h * k1[i] - dy;
                r[0][i] = y[i];
                r[1][i] = dy;
                r[2][i] = bspl;
                r[3][i] = dy - h * k7[i] - bspl;
                r[4][i] = h
                    * (D1 * k1[i] + D3 * k3[i] + D4 * k4[i] + D5 * k5[i] + D6 * k6[i] + D7 * k7[i]);
            }
            let dense = Dense { t0: t, h, r };
            st.accepted += 1;
            t = if last { t_end } else { t + h };
            y = y1;
            k1 = k7; // FSAL
            if !on_step(&dense) || last {
                return Ok((y, st));
            }
            // PI controller (Hairer's β = 0.04) keeps the step sequence smooth.
            let mut fac = 0.9 * err.max(1e-10).powf(-0.17) * err_old.powf(0.04);
            fac = fac.clamp(0.2, 10.0);
            if last_rejected {
                fac = fac.min(1.0);
            }
            err_old = err.max(1e-4);
            h = (h * fac).min(h_max);
            last_rejected = false;
        } else {
            st.rejected += 1;
            last_rejected = true;
            h *= (0.9 * err.powf(-0.2)).max(0.2);
        }
        if h.abs() < 1e-14 * t.abs().max(1.0) {
            return Err(format!("step size underflow at t = {t}"));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Harmonic oscillator over 20 periods: the global error of the endpoint and
    /// of the dense output stays within a small multiple of the requested
    /// tolerance (error per step is controlled; 20 periods accumulate ≲ 10² steps'
    /// worth, so 1e3·rtol is a safe but meaningful bound).
    #[test]
    fn meets_tolerance_on_harmonic_oscillator() {
        let w = 1.3_f64;
        let f = |_t: f64, y: &[f64; 2]| [y[1], -w * w * y[0]];
        let t_end = 20.0 * std::f64::consts::TAU / w;
        for &rtol in &[1e-6, 1e-9, 1e-12] {
            let tol = Tolerances {
                rtol,
                atol: rtol * 1e-3,
                ..Default::default()
            };
            let mut worst_dense: f64 = 0.0;
            let (y, st) = integrate(f, 0.0, [1.0, 0.0], t_end, &tol, |d| {
                for k in 1..4 {
                    let t = d.t0 + d.h * k as f64 / 4.0;
                    let y = d.eval(t);
                    worst_dense = worst_dense.max((y[0] - (w * t).cos()).abs());
                }
                true
            })
            .unwrap();
            let err = (y[0] - (w * t_end).cos()).abs() + (y[1] + w * (w * t_end).sin()).abs() / w;
            assert!(err < 1e3 * rtol, "rtol {rtol}: endpoint error {err}");
            // The interpolant is 4th order: allow it 10× the endpoint bound.
            assert!(
                worst_dense < 1e4 * rtol,
                "rtol {rtol}: dense error {worst_dense}"
            );
            assert!(st.accepted > 10);
        }
    }

    /// Exponential decay y' = -y: relative error at t = 10 within 100·rtol, and
    /// tightening rtol by 10^3 reduces the error by at least 10^2 (the method
    /// converges; a bug in the tableau would give order ≤ 1).
    #[test]
    fn converges_on_exponential() {
        let run = |rtol: f64| {
            let tol = Tolerances {
                rtol,
                atol: 1e-300,
                ..Default::default()
            };
            let (y, _) =
                integrate(|_t, y: &[f64; 1]| [-y[0]], 0.0, [1.0], 10.0, &tol, |_| true).unwrap();
            (y[0] / (-10.0f64).exp() - 1.0).abs()
        };
        let (e1, e2) = (run(1e-6), run(1e-9));
        assert!(e1 < 1e-4 && e2 < 1e-7, "{e1} {e2}");
        assert!(e2 < e1 / 100.0, "{e1} {e2}");
    }
}
