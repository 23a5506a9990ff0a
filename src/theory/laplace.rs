//! Laplace coefficients b^m_s(γ) and their first two γ-derivatives
//! (Murray & Dermott 1999, Eq. 6.67: b^m_s(γ) = (1/π)∫_0^{2π} cos mφ (1 − 2γ cos φ + γ²)^{-s} dφ).
//!
//! Method: the trapezoidal rule on the full period. The integrand is periodic and
//! analytic in the strip |Im φ| < |ln γ| (the zeros of 1 − 2γ cos φ + γ² sit at
//! φ = ±i ln γ), so the error falls like γ^{2N}: N ≈ 20/|ln γ| points give 1e-16.
//! The derivatives are the same rule applied to the analytic γ-derivatives of the
//! integrand. For γ > 1 the usual identity b^m_s(γ) = γ^{-2s} b^m_s(1/γ) is used
//! (with its chain rule), so that the expansion of 1/|r − r'| is valid on both sides
//! of r = r'. γ = 1 is the (log-)singular point and is refused (NaN).

/// b, db/dγ, d²b/dγ².
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Laplace {
    pub b: f64,
    pub db: f64,
    pub d2b: f64,
}

/// b^m_s(γ) with derivatives, for 0 ≤ γ, γ ≠ 1 (NaN at γ = 1).
pub fn laplace(m: u32, s: f64, gamma: f64) -> Laplace {
    if gamma > 1.0 {
        // b(γ) = γ^{-2s} b(u), u = 1/γ; differentiate twice (chain rule).
        let u = 1.0 / gamma;
        let l = laplace_inside(m, s, u);
        let g = gamma;
        let b = g.powf(-2.0 * s) * l.b;
        let db = -2.0 * s * g.powf(-2.0 * s - 1.0) * l.b - g.powf(-2.0 * s - 2.0) * l.db;
        let d2b = 2.0 * s * (2.0 * s + 1.0) * g.powf(-2.0 * s - 2.0) * l.b
            + (4.0 * s + 2.0) * g.powf(-2.0 * s - 3.0) * l.db
            + g.powf(-2.0 * s - 4.0) * l.d2b;
        return Laplace { b, db, d2b };
    }
    laplace_inside(m, s, gamma)
}

/// The trapezoidal rule for 0 ≤ γ < 1 (also valid for γ > 1, used by the tests to
/// check the identity independently).
pub fn laplace_trapezoid(m: u32, s: f64, gamma: f64) -> Laplace {
    if gamma == 1.0 || !gamma.is_finite() {
        return Laplace {
            b: f64::NAN,
            db: f64::NAN,
            d2b: f64::NAN,
        };
    }
    let width = gamma.ln().abs().max(1e-12);
    // Points on the half period [0, π] (the integrand is even): error ~ e^{-2 N width}.
    let n = ((22.0 / width).ceil() as usize + 4 * m as usize + 16).min(1 << 24);
    let h = std::f64::consts::PI / n as f64;
    let (mut b, mut db, mut d2b) = (0.0, 0.0, 0.0);
    for k in 0..=n {
        let phi = k as f64 * h;
        let c = phi.cos();
        let q = 1.0 - 2.0 * gamma * c + gamma * gamma;
        let dq = 2.0 * (gamma - c);
        let w = if k == 0 || k == n { 0.5 } else { 1.0 } * (m as f64 * phi).cos();
        let qs = q.powf(-s);
        b += w * qs;
        db += w * (-s * dq * qs / q);
        d2b += w * (-2.0 * s * qs / q + s * (s + 1.0) * dq * dq * qs / (q * q));
    }
    let f = 2.0 * h / std::f64::consts::PI;
    Laplace {
        b: b * f,
        db: db * f,
        d2b: d2b * f,
    }
}

fn laplace_inside(m: u32, s: f64, gamma: f64) -> Laplace {
    laplace_trapezoid(m, s, gamma)
}

/// Hypergeometric series (Murray & Dermott Eq. 6.68), for tests: b = 2 (s)_m/m! γ^m
/// Σ_k (s)_k (s+m)_k / (k! (m+1)_k) γ^{2k}. Slow near γ → 1; fine for γ ≤ 0.9.
pub fn laplace_series(m: u32, s: f64, gamma: f64) -> f64 {
    let mut pref = 2.0;
    for j in 0..m {
        pref *= (s + j as f64) / (j as f64 + 1.0);
    }
    pref *= gamma.powi(m as i32);
    let g2 = gamma * gamma;
    let (mut term, mut sum) = (1.0, 1.0);
    for k in 0..100_000 {
        let kf = k as f64;
        term *= (s + kf) * (s + m as f64 + kf) / ((kf + 1.0) * (m as f64 + 1.0 + kf)) * g2;
        sum += term;
        if term.abs() < 1e-18 * sum.abs() {
            break;
        }
    }
    pref * sum
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Complete elliptic integrals K(k), E(k) by the arithmetic–geometric mean
    /// (Abramowitz & Stegun 17.6), an independent route to b^0 and b^1 at s = 1/2.
    fn ellip_ke(k: f64) -> (f64, f64) {
        let (mut a, mut g) = (1.0, (1.0 - k * k).sqrt());
        let mut c = k;
        let mut sum = 0.5 * c * c;
        let mut p = 0.5;
        for _ in 0..40 {
            let an = 0.5 * (a + g);
            c = 0.5 * (a - g);
            g = (a * g).sqrt();
            a = an;
            p *= 2.0;
            sum += p * c * c;
            if c.abs() < 1e-17 {
                break;
            }
        }
        let kk = std::f64::consts::PI / (2.0 * a);
        (kk, kk * (1.0 - sum))
    }

    #[test]
    fn matches_the_hypergeometric_series_to_1e12() {
        // Two independent evaluations of Eq. 6.67/6.68 (M&D) must agree to the
        // 1e-12 relative.
        for &s in &[0.5, 1.5, 2.5] {
            for m in 0..6 {
                for &g in &[0.01, 0.2, 0.5, 0.63, 0.8, 0.9] {
                    let a = laplace(m, s, g).b;
                    let b = laplace_series(m, s, g);
                    assert!(
                        (a - b).abs() <= 1e-12 * b.abs().max(1e-3),
                        "m={m} s={s} g={g}: {a} vs {b}"
                    );
                }
            }
        }
    }

    #[test]
    fn b_half_identities_with_elliptic_integrals() {
        // b^0_{1/2} = (4/π) K(γ), b^1_{1/2} = (4/(πγ)) [K(γ) − E(γ)].
        for &g in &[0.1, 0.5, 0.63, 0.9, 0.99] {
            let (k, e) = ellip_ke(g);
            let b0 = laplace(0, 0.5, g).b;
            let b1 = laplace(1, 0.5, g).b;
            let pi = std::f64::consts::PI;
            assert!((b0 - 4.0 * k / pi).abs() < 1e-12 * b0, "g={g}");
            assert!((b1 - 4.0 * (k - e) / (pi * g)).abs() < 1e-12 * b1, "g={g}");
        }
    }

    #[test]
    fn recurrences_hold() {
        // M&D Eq. 6.69: b^j_s = [(j−1)(γ+1/γ) b^{j−1}_s − (j+s−2) b^{j−2}_s]/(j−s);
        // M&D Eq. 6.70: Db^j_s = s [b^{j−1}_{s+1} − 2γ b^j_{s+1} + b^{j+1}_{s+1}],
        // and the second derivative by differentiating 6.70 once more.
        for &g in &[0.3, 0.63, 0.85] {
            for j in 2..6u32 {
                let s = 0.5;
                let lhs = laplace(j, s, g).b;
                let rhs = ((j as f64 - 1.0) * (g + 1.0 / g) * laplace(j - 1, s, g).b
                    - (j as f64 + s - 2.0) * laplace(j - 2, s, g).b)
                    / (j as f64 - s);
                assert!((lhs - rhs).abs() < 1e-11 * lhs.abs(), "6.69 j={j} g={g}");
                let d = laplace(j, s, g).db;
                let dr = s
                    * (laplace(j - 1, s + 1.0, g).b - 2.0 * g * laplace(j, s + 1.0, g).b
                        + laplace(j + 1, s + 1.0, g).b);
                assert!((d - dr).abs() < 1e-11 * d.abs(), "6.70 j={j} g={g}");
                let d2 = laplace(j, s, g).d2b;
                let d2r = s
                    * (laplace(j - 1, s + 1.0, g).db
                        - 2.0 * laplace(j, s + 1.0, g).b
                        - 2.0 * g * laplace(j, s + 1.0, g).db
                        + laplace(j + 1, s + 1.0, g).db);
                assert!((d2 - d2r).abs() < 1e-10 * d2.abs(), "D² j={j} g={g}");
            }
        }
    }

    #[test]
    fn outside_identity_agrees_with_direct_quadrature() {
        // The trapezoid is equally valid for γ > 1, so it checks the identity
        // γ^{-2s} b(1/γ) and its chain-rule derivatives independently.
        for &g in &[1.2, 1.587, 2.08, 3.0] {
            for m in 1..5 {
                let a = laplace(m, 0.5, g);
                let d = laplace_trapezoid(m, 0.5, g);
                assert!((a.b - d.b).abs() < 1e-12 * d.b.abs(), "b g={g}");
                assert!((a.db - d.db).abs() < 1e-12 * d.db.abs(), "db g={g}");
                assert!((a.d2b - d.d2b).abs() < 1e-11 * d.d2b.abs(), "d2b g={g}");
            }
        }
    }
}
