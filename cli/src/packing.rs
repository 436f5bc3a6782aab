//! `sinterdem packing`: the side-by-side run of the LAMMPS `in.packing` deck: a dense periodic
//! packing relaxing under a frictionless, clipped linear spring-dashpot (k_n = 1e4 N/m,
//! c_n = m* 2e4 1/s), dt = 1e-6 s, skin 2e-4 m.
//!
//! Prints one line with the fields of the LAMMPS run's summary:
//! `sinterdem N=... steps=... threads=... loop_s=... particle_steps_per_s=... ke_end=...
//! contacts_per_particle_end=...`. Exit status 2 on a bad option, 1 when the data file or the
//! run fails.

use crate::failure::{Failure, input};
use anyhow::Context as _;
use sinterdem::integrate::Integrator;
use sinterdem::material::{Damping, Stiffness};
use sinterdem::neighbour::Domain;
use sinterdem::schedule::Schedule;
use sinterdem::solver::{Particles, Solver, SolverParams, TimeStep, read_lammps_data};
use sinterdem::{KelvinVoigt, KelvinVoigtParams};
use std::path::PathBuf;
use std::time::Instant;

/// `%.Ne` as C and Python print it: at least two exponent digits, with a sign.
fn sci(x: f64, digits: usize) -> String {
    let s = format!("{x:.digits$e}");
    let (mantissa, exponent) = s.split_once('e').expect("exponent");
    let e: i32 = exponent.parse().expect("integer exponent");
    format!("{mantissa}e{}{:02}", if e < 0 { '-' } else { '+' }, e.abs())
}

/// Options of `sinterdem packing`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The packing as a LAMMPS data file (atom style sphere, with velocities).
    #[arg(long, value_name = "FILE")]
    data: PathBuf,
    /// Steps to run (at least 1).
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u64).range(1..))]
    steps: u64,
    /// Threads of the force loop (at least 1; the results do not depend on it).
    #[arg(long, value_name = "T", default_value_t = 1, value_parser = at_least_one)]
    threads: usize,
    /// The particle integrator.
    #[arg(long, value_name = "NAME", default_value = "velocity-verlet", value_parser = parse_integrator)]
    integrator: Integrator,
}

fn at_least_one(v: &str) -> Result<usize, String> {
    v.parse()
        .ok()
        .filter(|t| *t >= 1)
        .ok_or_else(|| format!("expected a whole number >= 1, not {v:?}"))
}

fn parse_integrator(v: &str) -> Result<Integrator, String> {
    Integrator::from_name(v).ok_or_else(|| {
        let names: Vec<_> = Integrator::ALL.iter().map(|i| i.name()).collect();
        format!("expected one of {}, not {v:?}", names.join(", "))
    })
}

/// Runs the deck on a pool of `--threads` threads and prints its summary line.
pub fn main(args: &Args) -> Result<(), Failure> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(args.threads)
        .build()
        .with_context(|| format!("cannot start {} threads", args.threads))
        .map_err(input)?;
    let line = pool.install(|| run(args))?;
    println!("{line}");
    Ok(())
}

fn run(args: &Args) -> anyhow::Result<String> {
    let path = args.data.display();
    let file = std::fs::File::open(&args.data).with_context(|| format!("cannot open {path}"))?;
    let data =
        read_lammps_data(std::io::BufReader::new(file)).with_context(|| format!("cannot read {path}"))?;
    let n = data.position.len();
    let particles = Particles::with_masses(data.position, data.velocity, data.radius, data.mass)?;
    let law = KelvinVoigt::new(KelvinVoigtParams {
        stiffness: Stiffness::Constant(1.0e4),
        damping: Damping::PerUnitMass(2.0e4),
        no_tension: true,
    })?;
    let mut params = SolverParams::default();
    params.integrator = args.integrator;
    params.time_step = TimeStep::Fixed(1.0e-6);
    params.skin = 2.0e-4;
    params.temperature = Schedule::temperature(293.0)?;
    let domain = Domain::periodic_box(data.lo, data.hi)?;
    let mut solver = Solver::new(law, particles, domain, Vec::new(), params)?;
    let start = Instant::now();
    for _ in 0..args.steps {
        solver.step()?;
    }
    let loop_s = start.elapsed().as_secs_f64();
    Ok(format!(
        "sinterdem N={n} steps={} threads={} loop_s={loop_s:.3} particle_steps_per_s={} ke_end={} contacts_per_particle_end={:.4}",
        args.steps,
        args.threads,
        sci(n as f64 * args.steps as f64 / loop_s, 4),
        sci(solver.energy().kinetic, 8),
        solver.coordination(),
    ))
}
