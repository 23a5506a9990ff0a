//! One evolution: integrate a model, sample it uniformly for the CSV and, more
//! densely, over the averaging window for the means and the end-state rules.

use super::classify::{classify, window_stats, State, WindowStats};
use super::integrator::{integrate, Stats, Tolerances};
use super::params::RunConfig;
use super::{Model, Obs};
use crate::error::{Error, Result};
use crate::planets::wrap_angle;

/// One CSV row.
#[derive(Debug, Clone, Copy)]
pub struct Row {
    pub t: f64,
    pub n_inner: f64,
    pub n_outer: f64,
    pub e: f64,
    /// Q (single) or φ_B (pair), wrapped to (−π, π].
    pub q: f64,
    pub varpi: f64,
    pub period_ratio: f64,
    pub e_outer: f64,
    pub q_outer: f64,
    pub varpi_outer: f64,
}

impl Row {
    fn from_obs(t: f64, o: &Obs) -> Row {
        let q = o.y.atan2(o.x);
        let qa = o.ya.atan2(o.xa);
        Row {
            t,
            n_inner: o.n_in,
            n_outer: o.n_out,
            e: o.x.hypot(o.y),
            q: wrap_angle(q),
            varpi: wrap_angle(o.theta - q),
            period_ratio: o.n_in / o.n_out,
            e_outer: o.xa.hypot(o.ya),
            q_outer: wrap_angle(qa),
            varpi_outer: wrap_angle(o.theta - qa),
        }
    }
}

pub struct Evolution {
    pub rows: Vec<Row>,
    pub window: WindowStats,
    pub state: State,
    pub stats: Stats,
    pub final_state: Vec<f64>,
}

/// Integrate `model` over `run`; `progress(t)` is called every accepted step.
pub fn evolve<const N: usize, M: Model<N>>(
    model: &M,
    run: &RunConfig,
    progress: &mut dyn FnMut(f64),
) -> Result<Evolution> {
    let t_end = run.t_end;
    let t_from = t_end * (1.0 - run.average_last);
    let n_out = run.samples;
    let n_win = run.stat_samples;
    let out_t = |k: usize| t_end * k as f64 / (n_out - 1) as f64;
    let win_t = |k: usize| t_from + (t_end - t_from) * k as f64 / (n_win - 1) as f64;
    let mut rows = Vec::with_capacity(n_out);
    let mut win: Vec<[f64; 7]> = Vec::with_capacity(n_win);
    let y0 = model.initial();
    rows.push(Row::from_obs(0.0, &model.observe(&y0)));
    let (mut ko, mut kw) = (1usize, 0usize);
    let push_win = |win: &mut Vec<[f64; 7]>, t: f64, y: &[f64; N]| {
        let r = Row::from_obs(t, &model.observe(y));
        win.push([t, r.period_ratio, r.e, r.q, r.n_inner, r.n_outer, r.e_outer]);
    };
    if t_from <= 0.0 {
        push_win(&mut win, 0.0, &y0);
        kw = 1;
    }
    let tol = Tolerances {
        rtol: run.rtol,
        atol: run.atol,
        h_max: 0.0,
        ..Default::default()
    };
    let (yend, stats) = integrate(
        |_t, y| model.rhs(y),
        0.0,
        y0,
        t_end,
        &tol,
        |d| {
            let t1 = d.t1();
            while ko < n_out && out_t(ko) <= t1 {
                let t = out_t(ko);
                rows.push(Row::from_obs(t, &model.observe(&d.eval(t))));
                ko += 1;
            }
            while kw < n_win && win_t(kw) <= t1 {
                let t = win_t(kw);
                push_win(&mut win, t, &d.eval(t));
                kw += 1;
            }
            progress(t1);
            true
        },
    )
    .map_err(|e| Error::Run(format!("integration: {e}")))?;
    // The last samples sit exactly at t_end (rounding can leave them out).
    while ko < n_out {
        rows.push(Row::from_obs(out_t(ko), &model.observe(&yend)));
        ko += 1;
    }
    while kw < n_win {
        push_win(&mut win, win_t(kw), &yend);
        kw += 1;
    }
    let window = window_stats(&win);
    let state = classify(&window, run);
    Ok(Evolution {
        rows,
        window,
        state,
        stats,
        final_state: yend.to_vec(),
    })
}
