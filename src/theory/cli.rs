//! `lindblad theory`: the Sec. 2 predictions for the pair in a configuration.
//! Everything is computed and validated before the output directory is created, so
//! bad input writes nothing (exit 2). This file holds the flags, the driver and the
//! terminal table; the predictions and the files come from `report`.

use super::quad::C64;
use super::report::{compute, theory_json, write_csv, write_plots, Results};
use crate::config::ConfigArgs;
use crate::error::{Error, Result};
use crate::planets::wrap_angle;
use serde_json::Value;
use std::path::PathBuf;

#[derive(Debug, Clone, clap::Args)]
pub struct TheoryArgs {
    #[command(flatten)]
    pub config: ConfigArgs,
    /// Azimuthal number m of the m:(m−1) resonance; default: from the pair's period ratio.
    #[arg(long)]
    pub m: Option<u32>,
    /// Output directory (theory.json, torque_density.csv, PNG plots).
    #[arg(long)]
    pub out: PathBuf,
}

/// The table printed to the terminal: the resonance, the main numbers of theory.json
/// and the amplitude and phase of each torque.
fn print_table(res: &Results, json: &Value) {
    let mu_b = res.sys.b.mu;
    let f = |k: &str| json[k].as_f64().unwrap_or(f64::NAN);
    println!(
        "lindblad theory: m = {} ({}:{}), B = {} (inner), A = {} (outer)",
        res.sys.m,
        res.sys.m,
        res.sys.m - 1,
        res.names[0],
        res.names[1]
    );
    println!(
        "  r_ILR(A)                 {:>14.6}",
        f("r_inner_lindblad_A")
    );
    println!("  Psi_A,m,m  [G M_A/r_A]   {:>14.6}", f("psi_A_mm"));
    println!(
        "  Psi_B,outer [code]       {:>14.6e}   (Eq. psislm: {:.6e})",
        f("psi_B_outer"),
        f("psi_B_outer_from_psislm")
    );
    println!(
        "  xi, F0, F2               {:>10.4} {:>12.6} {:>12.6}",
        f("xi"),
        f("F0"),
        f("F2")
    );
    println!(
        "  alpha, beta              {:>12.6} {:>12.4}",
        f("alpha"),
        f("beta")
    );
    println!(
        "  W (numerical)            {:>12.6} {:+.6}i",
        res.va.w.re, res.va.w.im
    );
    let row = |name: &str, z: C64| {
        println!(
            "  {name:<26} amp {:>11.4e}  phase {:>8.4} rad   per mass {:>11.4e}",
            z.abs(),
            wrap_angle(z.arg()),
            z.abs() / mu_b
        )
    };
    row("T_B,in (vertical avg)", res.va.t_in);
    row("T_B,in (F2 sign flipped)", res.va_flip.t_in);
    row("T_B (softened)", res.soft.t_b);
    row("T_B,out", res.t_out.0);
    row("T_B,co", res.t_co);
    println!(
        "  tau_0 [orbits], Q_0      {:>14.6e} {:>8.4}",
        f("tau_0_orbits"),
        f("Q_0")
    );
}

/// `lindblad theory`: compute, then write theory.json, torque_density.csv and the
/// plots into `--out`, then print the table.
pub fn run(args: &TheoryArgs) -> Result<()> {
    let cfg = args.config.resolve_telling(false)?;
    let res = compute(&cfg, args.m)?;
    let json = theory_json(&res);
    std::fs::create_dir_all(&args.out)?;
    let text = serde_json::to_string_pretty(&json).map_err(|e| Error::Run(format!("json: {e}")))?;
    std::fs::write(args.out.join("theory.json"), text + "\n")?;
    write_csv(&args.out.join("torque_density.csv"), &res)?;
    write_plots(&args.out, &res)?;
    print_table(&res, &json);
    Ok(())
}
