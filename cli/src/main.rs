//! The `sinterdem` command: the two-particle study, solver scenes, the work-precision charts and
//! the packing benchmark, on the `sinterdem` library.
//!
//! ```sh
//! cargo sinterdem pair                 # the main job (alias of cargo run --release -p sinterdem-cli --)
//! cargo sinterdem scene examples/scenes/die_compaction.toml
//! cargo sinterdem precision --quick
//! cargo sinterdem packing --data /tmp/packing_10k.data --steps 2000
//! ```

mod chart;
mod failure;
mod input;
mod packing;
mod pair;
mod paths;
mod precision;
mod progress;
mod scene;

use clap::{Parser, Subcommand};
use std::process::ExitCode;

/// Discrete-element contact laws for powder compaction and sintering: studies and scenes.
///
/// Exit status: 0 on success, 2 on bad input (options, files, keys or values; nothing is
/// written), 1 when a run or an output fails.
#[derive(Debug, Parser)]
#[command(name = "sinterdem", version, propagate_version = true)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Two particles from compaction into sintering, beside the exact neck growth; writes a
    /// CSV, an SVG chart and a summary.
    Pair(pair::Args),
    /// Runs a scene of the bundled solver from a TOML file (keys: docs/scenes.md); writes
    /// series.csv, VTU snapshots and chart.svg under the scene's output directory.
    Scene(scene::Args),
    /// Speed against accuracy of the integrators and update schemes: CSV tables and SVG charts
    /// (docs/accuracy.md).
    Precision(precision::Args),
    /// The dense periodic packing of the LAMMPS in.packing deck, timed; prints one summary line.
    Packing(packing::Args),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let (name, result) = match &cli.command {
        Command::Pair(args) => ("pair", pair::main(args)),
        Command::Scene(args) => ("scene", scene::main(args)),
        Command::Precision(args) => ("precision", precision::main(args)),
        Command::Packing(args) => ("packing", packing::main(args)),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(failure) => {
            // The chain of causes without a backtrace, whatever RUST_BACKTRACE says: the reader
            // is a user with a bad file, not a developer.
            eprintln!("sinterdem {name}: error: {}", failure.error);
            for cause in failure.error.chain().skip(1) {
                eprintln!("  caused by: {cause}");
            }
            ExitCode::from(failure.status)
        }
    }
}
