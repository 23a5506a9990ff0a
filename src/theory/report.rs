//! The results of `lindblad theory` and the files made of them: [`compute`] gathers
//! the Sec. 2 predictions for the pair of a configuration into [`Results`];
//! [`theory_json`] is theory.json, [`write_csv`] torque_density.csv and
//! [`write_plots`] the PNG plots.

use super::quad::C64;
use super::softened::{softened_torque, Softened};
use super::source_terms::{gamma_ilr, psi_a_mm, psi_b_outer_paper, psi_b_outer_psislm};
use super::torques::{
    keplerian_beta_over_alpha, t_b_co, t_b_out, tau0_q0, vertical_average, VerticalAverage,
};
use super::w_integral::{w_limit_no_self_gravity_first_order, w_limit_self_gravity_with_saddle};
use super::ward::{f0_small_xi, f2_small_xi};
use super::{system_from_config, System};
use crate::config::{Config, ORBIT};
use crate::error::{Error, Result};
use crate::output::plot::{save_panels, Panel, Series};
use crate::planets::wrap_angle;
use serde_json::{json, Value};
use std::f64::consts::PI;

/// A complex number as `{"re", "im"}`.
fn cjson(z: C64) -> Value {
    json!({"re": z.re, "im": z.im})
}

/// A torque Z as its amplitude |Z|, phase arg Z ∈ (−π, π] and `re`, `im`.
fn torque_json(z: C64) -> Value {
    json!({"amplitude": z.abs(), "phase": wrap_angle(z.arg()), "re": z.re, "im": z.im})
}

/// Adds the fields of the JSON object `v` to `map` (anything else adds nothing).
fn merge(map: &mut serde_json::Map<String, Value>, v: Value) {
    if let Value::Object(o) = v {
        map.extend(o);
    }
}

/// T(Q) = Re[z e^{−iQ}]: the torque of Z = `z` at the angle `q`.
fn at_q(z: C64, q: f64) -> f64 {
    (z * C64::from_polar(1.0, -q)).re
}

/// Every prediction the command reports, for one pair.
pub struct Results {
    /// The pair and its disc.
    pub sys: System,
    /// The names of the inner planet B and the outer planet A.
    pub names: [String; 2],
    /// Q of the configuration's planets.
    pub q_config: f64,
    /// Eq. (bin), the vertically averaged scheme.
    pub va: VerticalAverage,
    /// Eq. (bin) with the sign of F_2 flipped.
    pub va_flip: VerticalAverage,
    /// Eq. (tb2), the softened scheme, with its samples.
    pub soft: Softened,
    /// T_B,out: (Z, r_O, Ψ_A(r_O), Ψ_B(r_O)), as `t_b_out` returns it.
    pub t_out: (C64, f64, f64, f64),
    /// T_B,co.
    pub t_co: C64,
}

/// The predictions for the pair of `cfg`, m from `m` or else from the pair's period
/// ratio (`system_from_config`); an error if a torque is not finite.
pub fn compute(cfg: &Config, m: Option<u32>) -> Result<Results> {
    let (sys, names, q_config) = system_from_config(cfg, m)?;
    let va = vertical_average(&sys, 1.0);
    let va_flip = vertical_average(&sys, -1.0);
    let soft = softened_torque(&sys, super::softened::SAMPLES);
    let all = [va.t_in, soft.t_b];
    if all.iter().any(|z| !z.re.is_finite() || !z.im.is_finite()) {
        return Err(Error::Run("theory: a torque is not finite".into()));
    }
    Ok(Results {
        t_out: t_b_out(&sys),
        t_co: t_b_co(&sys),
        sys,
        names,
        q_config,
        va,
        va_flip,
        soft,
    })
}

/// theory.json: one document, every field of it in one place, which is why this one
/// function is long.
pub fn theory_json(res: &Results) -> Value {
    let s = &res.sys;
    let va = &res.va;
    let l = &va.local;
    let mu_b = s.b.mu;
    let (tau0, q0) = tau0_q0(s, va.t_in);
    let (tau0_s, q0_s) = tau0_q0(s, res.soft.t_b);
    let (t_out, r_o, psi_a_o, psi_b_o) = res.t_out;
    let xi = va.bin.xi;
    let sp = PI.sqrt();
    let psi_b_paper = psi_b_outer_paper(s.m);
    let psi_b_gt = psi_b_outer_psislm(s.m);
    let ebmb = s.b.e * s.b.mu / s.b.a;
    let mut map = serde_json::Map::new();
    merge(
        &mut map,
        json!({
            "units": "code units G = M_star = r0 = 1; torques on the inner planet B (z-component, by the disc); *_per_mass divided by mu_B (compare with the simulator's torques); tau_0 in code time (tau_0_orbits in orbits at r0)",
            "convention": "T(Q) = amplitude cos(Q - phase) = Re[(re + i im) e^{-iQ}], amplitude >= 0, phase in (-pi, pi] rad, Q = m lambda_A - (m-1) lambda_B - varpi_B",
            "m": s.m,
            "period_ratio": s.b.n() / s.a.n(),
            "inner_B": {"name": res.names[0], "mu": s.b.mu, "a": s.b.a, "e": s.b.e, "softening": s.b.softening},
            "outer_A": {"name": res.names[1], "mu": s.a.mu, "a": s.a.a, "e": s.a.e, "softening": s.a.softening},
            "Q_config": wrap_angle(res.q_config),
            "r_inner_lindblad_A": l.r_l,
            "r_outer_lindblad_A": r_o,
            "r_corotation_A": s.r_corotation(),
            "sigma_rL": l.sigma,
            "D_cal": l.d_cal,
        }),
    );
    merge(
        &mut map,
        json!({
            "alpha": l.alpha,
            "beta": l.beta,
            "beta_over_alpha": l.beta / l.alpha,
            "beta_over_alpha_keplerian_aB": keplerian_beta_over_alpha(s.m, s.disc.sigma(s.b.a), s.b.a),
            "gamma_psi_A": gamma_ilr(s.m),
            "psi_A_mm": psi_a_mm(s.m, gamma_ilr(s.m)),
            "psi_A_mm_code": va.psi_a,
            "psi_B_outer": psi_b_paper * ebmb,
            "psi_B_outer_per_eB_GMB_over_aB": psi_b_paper,
            "psi_B_outer_from_psislm": psi_b_gt * ebmb,
            "psi_B_outer_from_psislm_per_eB_GMB_over_aB": psi_b_gt,
            "xi": xi,
        }),
    );
    merge(
        &mut map,
        json!({
            "F0": va.bin.f0,
            "F0_small_xi": f0_small_xi(xi),
            "F2": va.bin.f2,
            "F2_small_xi_from_definition": f2_small_xi(xi),
            "F2_paper_asymptote": 2.0 / (sp * xi),
            "psi_d": va.bin.psi_d,
            "psi_c": va.bin.psi_c,
            "psi_d_F2_sign_flipped": res.va_flip.bin.psi_d,
            "W": {
                "numerical": cjson(va.w),
                "limit_self_gravity": cjson(va.w_self_gravity),
                "limit_no_self_gravity": cjson(va.w_no_self_gravity),
                "limit_self_gravity_with_saddle": cjson(w_limit_self_gravity_with_saddle(l.alpha, l.beta)),
                "limit_no_self_gravity_first_order": cjson(w_limit_no_self_gravity_first_order(l.alpha, l.beta)),
                "beta_cbrt": l.beta.cbrt(),
                "sqrt_beta_over_alpha": (l.beta / l.alpha).sqrt(),
            },
            "T_B_in_vertical_average": torque_json(va.t_in),
            "T_B_in_vertical_average_per_mass": torque_json(va.t_in / mu_b),
            "T_B_in_bin2": torque_json(va.t_in_bin2),
        }),
    );
    merge(
        &mut map,
        json!({
            "T_B_in_bin3": torque_json(va.t_in_bin3),
            "T_Bd": torque_json(va.t_bd),
            "T_B_in_vertical_average_F2_sign_flipped": torque_json(res.va_flip.t_in),
            "T_B_in_vertical_average_F2_sign_flipped_per_mass": torque_json(res.va_flip.t_in / mu_b),
            "T_B_out": torque_json(t_out),
            "T_B_out_detail": {"psi_A_olr_code": psi_a_o, "psi_B_olr_code": psi_b_o},
            "T_B_co": torque_json(res.t_co),
            "T_B_softened": torque_json(res.soft.t_b),
            "T_B_softened_per_mass": torque_json(res.soft.t_b / mu_b),
            "T_B_softened_detail": {
                "psi_A_mm_rL_code": res.soft.psi_a,
                "window": "f(x) = 1 for |x| <= w/2, (1 + cos(pi (|x| - w/2)/(w/2)))/2 for w/2 < |x| < w, 0 beyond; x = r/r_L - 1",
                "window_w": res.soft.window_width,
                "softening": "Plummer, eps = softening * h(r_p) * r_p at the planet's current distance",
            },
            "tau_int_per_mass_at_Q_config": {
                "vertical_average": at_q(va.t_in, res.q_config) / mu_b,
                "softened": at_q(res.soft.t_b, res.q_config) / mu_b,
            },
            "tau_0": tau0,
        }),
    );
    merge(
        &mut map,
        json!({
            "tau_0_orbits": tau0 / ORBIT,
            "Q_0": wrap_angle(q0),
            "tau_0_softened": tau0_s,
            "Q_0_softened": wrap_angle(q0_s),
            "n_dot_over_n_coefficient": 3.0 * s.m as f64 * s.b.e / tau0,
        }),
    );
    Value::Object(map)
}

/// torque_density.csv: a line per sample of the softened scheme, with the cumulative
/// torque at Q = 0 (trapezoid rule).
pub fn write_csv(path: &std::path::Path, res: &Results) -> Result<()> {
    use std::fmt::Write;
    let mu_b = res.sys.b.mu;
    let mut out = String::from(
        "r,x,window,psi_B,G_re,G_im,dZ_dr_re,dZ_dr_im,dT_dr_Q0,dT_dr_Q0_per_mass,T_cumulative_Q0\n",
    );
    let mut cum = 0.0;
    for (k, s) in res.soft.samples.iter().enumerate() {
        if k > 0 {
            let p = &res.soft.samples[k - 1];
            cum += 0.5 * (p.dz_dr.re + s.dz_dr.re) * (s.r - p.r);
        }
        let _ =
            writeln!(
            out,
            "{:.10},{:.10},{:.6},{:.10e},{:.10e},{:.10e},{:.10e},{:.10e},{:.10e},{:.10e},{:.10e}",
            s.r, s.x, s.window, s.psi_b, s.g.re, s.g.im, s.dz_dr.re, s.dz_dr.im, s.dz_dr.re,
            s.dz_dr.re / mu_b, cum
        );
    }
    std::fs::write(path, out)?;
    Ok(())
}

/// Fig. torque_21 (density and cumulative torque at Q = 0) and Fig. torque_com.
pub fn write_plots(dir: &std::path::Path, res: &Results) -> Result<()> {
    let mu_b = res.sys.b.mu;
    let s = &res.soft;
    let dens: Vec<(f64, f64)> = s.samples.iter().map(|d| (d.r, d.dz_dr.re / mu_b)).collect();
    let mut cum = vec![(s.samples[0].r, 0.0)];
    for k in 1..s.samples.len() {
        let (p, q) = (&s.samples[k - 1], &s.samples[k]);
        let c = cum[k - 1].1 + 0.5 * (p.dz_dr.re + q.dz_dr.re) / mu_b * (q.r - p.r);
        cum.push((q.r, c));
    }
    let r_l = s.local.r_l;
    let vl = vec![
        (r_l, "ILR of A".to_string()),
        (res.sys.b.a * (1.0 - res.sys.b.e), "a_B(1−e_B)".to_string()),
        (res.sys.b.a * (1.0 + res.sys.b.e), "a_B(1+e_B)".to_string()),
    ];
    let p1 = Panel {
        title: format!(
            "Softened scheme: torque density on B, Q = 0 (m = {})",
            res.sys.m
        ),
        x_label: "r".into(),
        y_label: "dτ/dr per unit mass of B".into(),
        series: vec![Series::line("dτ/dr", dens)],
        vlines: vl.clone(),
        hlines: vec![(0.0, String::new())],
        ..Default::default()
    };
    let p2 = Panel {
        title: "Cumulative interference torque τ(<r), Q = 0".into(),
        x_label: "r".into(),
        y_label: "τ(<r) per unit mass of B".into(),
        series: vec![Series::line("τ(<r)", cum)],
        vlines: vl,
        hlines: vec![(0.0, String::new())],
        ..Default::default()
    };
    save_panels(
        &dir.join("theory_torque_density.png"),
        &[p1, p2],
        1,
        (900, 450),
    )?;
    let qs: Vec<f64> = (0..=200).map(|k| 2.0 * PI * k as f64 / 200.0).collect();
    let curve = |z: C64| {
        qs.iter()
            .map(|&q| (q, at_q(z, q) / mu_b))
            .collect::<Vec<_>>()
    };
    let p3 = Panel {
        title: format!("τ_int(Q), two smoothing schemes (m = {})", res.sys.m),
        x_label: "Q (rad)".into(),
        y_label: "τ_int per unit mass of B".into(),
        series: vec![
            Series::line("softened potential, Eq. (tb2)", curve(res.soft.t_b)),
            Series::line("vertical average, Eq. (bin)", curve(res.va.t_in)),
            Series::dashed(
                "vertical average, F_2 sign flipped",
                curve(res.va_flip.t_in),
            ),
        ],
        hlines: vec![(0.0, String::new())],
        ..Default::default()
    };
    save_panels(&dir.join("theory_tau_int_Q.png"), &[p3], 1, (900, 600))?;
    Ok(())
}
