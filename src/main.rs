use clap::{Parser, Subcommand};

#[derive(Parser)]
#[command(
    name = "lindblad",
    version,
    about = "Planets in gas discs on the GPU: hydro, theory and resonant dynamics of interfering density waves"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// List the built-in presets (docs/configuration.md).
    Presets,
    /// Resonant dynamics of Secs. 4–5: one evolution (CSV, summary.json, plots) (docs/dynamics.md).
    Evolve(lindblad::dynamics::cli::EvolveArgs),
    /// Many evolutions in parallel over a parameter grid (end-state table, plot) (docs/dynamics.md).
    EvolveMap(lindblad::dynamics::cli::EvolveMapArgs),
    /// Regenerate every dynamics figure of Secs. 4–5 (docs/dynamics.md).
    Figures(lindblad::dynamics::cli::FiguresArgs),
    /// Hydro run: torques, torque profile, snapshots, frames, checkpoints (docs/run.md).
    Run(lindblad::run::cli::RunArgs),
    /// Throughput of the hydro loop (JSON: cell updates per second, kernel fractions;
    /// --sweep: a table over grids and member counts) (docs/run.md).
    Bench(lindblad::run::bench::BenchArgs),
    /// The GPU adapters wgpu sees (docs/run.md).
    Adapters(lindblad::run::adapters::AdaptersArgs),
    /// Pair, B alone and A alone (+ passive on B's orbit) on one clock: τ_int (docs/interference.md).
    Interference(lindblad::interference::cli::InterferenceArgs),
    /// τ_int over a scan (--vary KEY=… or --q-points N), as batched ensembles; resumable,
    /// or as a Slurm job array with --slurm (docs/long-runs.md).
    Scan(lindblad::interference::cli::ScanArgs),
    /// Linear-theory predictions of the interference torque (paper Sec. 2) (docs/theory.md).
    Theory(lindblad::theory::cli::TheoryArgs),
    /// A run folder in another code's format: FARGO3D's output folder (docs/fargo3d.md).
    Export(lindblad::fargo3d::cli::ExportArgs),
    /// A FARGO3D parameter file (+ planet .cfg) as a lindblad configuration (docs/fargo3d.md).
    ImportFargo3d(lindblad::fargo3d::cli::ImportArgs),
}

fn main() {
    let cli = Cli::parse();
    let result: lindblad::error::Result<()> = match cli.command {
        Command::Presets => {
            let names = lindblad::config::preset_names();
            let width = names.iter().map(|n| n.len()).max().unwrap_or(0);
            for p in names {
                println!("{p:width$}  {}", lindblad::config::preset_description(p));
            }
            Ok(())
        }
        Command::Evolve(a) => lindblad::dynamics::cli::run_evolve(&a),
        Command::EvolveMap(a) => lindblad::dynamics::cli::run_evolve_map(&a),
        Command::Figures(a) => lindblad::dynamics::cli::run_figures(&a),
        Command::Run(a) => lindblad::run::cli::run_run(&a),
        Command::Bench(a) => lindblad::run::bench::run_bench(&a),
        Command::Adapters(a) => lindblad::run::adapters::run_adapters(&a),
        Command::Interference(a) => lindblad::interference::cli::run_interference(&a),
        Command::Scan(a) => lindblad::interference::scan::run(&a),
        Command::Theory(args) => lindblad::theory::cli::run(&args),
        Command::Export(a) => lindblad::fargo3d::cli::run_export(&a),
        Command::ImportFargo3d(a) => lindblad::fargo3d::cli::run_import(&a),
    };
    if let Err(e) = result {
        eprintln!("lindblad: {e}");
        std::process::exit(e.exit_code());
    }
}
