//! `sinterdem precision`: speed against accuracy, and where the methods fail.
//!
//! Writes CSV tables and SVG charts into `docs/charts/` (or `--out DIR`):
//!
//! 1. `collision.{csv,svg}`, `collision_cost.svg`: the Kelvin-Voigt two-sphere collision of the
//!    LAMMPS `in.collision` deck: restitution and contact-time errors against the time step and
//!    against the wall time per collision, for each crate integrator and the resolved contact,
//!    clipped and unclipped, averaged over `--phases N` phases of the contact onset within a
//!    step (32 by default; the means converge slowly in N, see `docs/accuracy.md`); with
//!    LAMMPS (`gran/hooke`, with and without `limit_damping`) at the same steps where `lmp` is
//!    installed and `--lammps-deck` names the deck.
//! 2. `maxwell.{csv,svg}`: the Maxwell element under constant and sinusoidal velocity, error
//!    against cost for the four update schemes.
//! 3. `sintering.{csv,svg}`: two-particle free sintering to `a/R = 0.5`, error in the time to
//!    reach it against wall time, dynamic model (several steps and mass scalings) and
//!    quasi-static model (several tolerances), against `pair::exact`.
//! 4. `stability_map.{csv,svg}`: measured stable and unstable points in the plane
//!    (`omega dt`, `dt/tau`) for every particle integrator and Maxwell scheme, with the
//!    predicted boundaries.
//!
//! Timings are medians of repeated runs with the results passed through `black_box`. Any
//! failure exits with status 1.

mod collision;
mod deck;
mod map;
mod maxwell;
mod measure;
mod sintering;

use crate::failure::Failure;
use anyhow::Context as _;
use std::path::PathBuf;
use std::time::Instant;

/// The four studies, by the name `--only` takes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Study {
    /// The two-sphere collision.
    Collision,
    /// The Maxwell element under prescribed velocity.
    Maxwell,
    /// Two-particle free sintering to a/R = 0.5.
    Sintering,
    /// The stability map.
    Map,
}

/// Options of `sinterdem precision`.
#[derive(Debug, clap::Args)]
pub struct Options {
    /// Fewer points and repetitions: a smoke run whose charts are not for committing.
    #[arg(long)]
    quick: bool,
    /// The folder of the CSV tables and SVG charts.
    #[arg(long, value_name = "DIR", default_value = concat!(env!("CARGO_MANIFEST_DIR"), "/../docs/charts"))]
    out: PathBuf,
    /// Runs one study only.
    #[arg(long, value_enum, value_name = "STUDY")]
    only: Option<Study>,
    /// The LAMMPS `in.collision` deck: with `lmp` installed, the collision study runs it at
    /// the same steps and phases.
    #[arg(long, value_name = "FILE")]
    lammps_deck: Option<PathBuf>,
    /// Onset phases per step of the collision study (the means converge slowly in the
    /// number of phases: the error is a sawtooth in the phase). Timings use at most 32 of
    /// them. Default 32, 8 with `--quick`.
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..=65536))]
    phases: Option<u32>,
}

/// The options are the subcommand's arguments.
pub use Options as Args;

/// Runs the studies asked for, one after the other.
pub fn main(options: &Options) -> Result<(), Failure> {
    type Run = fn(&Options) -> anyhow::Result<()>;
    let studies: [(Study, &str, Run, &[&str]); 4] = [
        (
            Study::Collision,
            "collision",
            collision::collision_study,
            &["collision.csv", "collision.svg", "collision_cost.svg"],
        ),
        (
            Study::Maxwell,
            "maxwell",
            maxwell::maxwell_study,
            &["maxwell.csv", "maxwell.svg"],
        ),
        (
            Study::Sintering,
            "sintering",
            sintering::sintering_study,
            &["sintering.csv", "sintering.svg"],
        ),
        (
            Study::Map,
            "map",
            map::stability_map,
            &["stability_map.csv", "stability_map.svg"],
        ),
    ];
    let files: Vec<&str> = studies
        .iter()
        .filter(|s| options.only.is_none_or(|o| o == s.0))
        .flat_map(|s| s.3.iter().copied())
        .collect();
    let inputs: Vec<(&str, &std::path::Path)> = options
        .lammps_deck
        .iter()
        .map(|d| ("--lammps-deck", d.as_path()))
        .collect();
    crate::paths::check_output_dir("--out", &options.out, &files, &inputs).map_err(crate::failure::input)?;
    if let Some(deck) = options.lammps_deck.as_ref().filter(|d| !d.is_file()) {
        return Err(crate::failure::input(anyhow::anyhow!(
            "--lammps-deck {} is not a readable file",
            deck.display()
        )));
    }
    std::fs::create_dir_all(&options.out)
        .with_context(|| format!("cannot create {}", options.out.display()))?;
    let start = Instant::now();
    for (study, name, run, _) in studies {
        if options.only.is_none_or(|o| o == study) {
            run(options).with_context(|| format!("the {name} study failed"))?;
            eprintln!("[{:.1} s] {name} done", start.elapsed().as_secs_f64());
        }
    }
    Ok(())
}
