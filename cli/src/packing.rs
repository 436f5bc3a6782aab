//! `sinterdem packing`: the side-by-side run of the LAMMPS `in.packing` deck: a dense periodic
//! packing relaxing under a frictionless, clipped linear spring-dashpot (k_n = 1e4 N/m,
//! c_n = m* 2e4 1/s), dt = 1e-6 s, skin 2e-4 m.
//!
//! Prints one line with the fields of the LAMMPS run's summary:
//! `sinterdem N=... steps=... threads=... loop_s=... particle_steps_per_s=... ke_end=...
//! contacts_per_particle_end=...`. Exit status 2 on a bad option or data file (one that cannot
//! be read, malformed, or whose spheres cannot start a run), 1 when the run fails (a blow-up,
//! a non-finite kinetic energy at the end).

use crate::failure::{Failure, input};
use anyhow::Context as _;
use sinterdem::integrate::Integrator;
use sinterdem::material::{Damping, Stiffness};
use sinterdem::neighbour::Domain;
use sinterdem::schedule::Schedule;
use sinterdem::solver::{Particles, Solver, SolverParams, TimeStep, read_lammps_data_file};
use sinterdem::{KelvinVoigt, KelvinVoigtParams};
use std::path::PathBuf;
use std::time::Instant;

/// `%.Ne` as C and Python print it: at least two exponent digits, with a sign (`inf`, `nan`
/// as C prints them).
fn sci(x: f64, digits: usize) -> String {
    let s = format!("{x:.digits$e}");
    let Some((mantissa, exponent)) = s.split_once('e') else {
        return s;
    };
    let e: i32 = exponent.parse().unwrap_or(0);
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
    let line = pool.install(|| run(args))??;
    println!("{line}");
    Ok(())
}

/// The run: `Err` for bad input (exit status 2), `Ok(Err)` for a run that failed (1).
fn run(args: &Args) -> Result<Result<String, Failure>, Failure> {
    let path = args.data.display();
    let data = read_lammps_data_file(&args.data).map_err(input)?;
    let n = data.position.len();
    let domain = Domain::periodic_box(data.lo, data.hi)
        .with_context(|| format!("{path}: the box"))
        .map_err(input)?;
    // Image flags unwrap the positions out of the box; wrapping them back is what the solver
    // did itself before it refused positions outside a periodic box (the same bits).
    let position = data.position.iter().map(|x| domain.wrap(*x)).collect();
    let particles = Particles::with_masses(position, data.velocity, data.radius, data.mass)
        .with_context(|| format!("{path}: the atoms"))
        .map_err(input)?;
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
    let mut solver = Solver::new(law, particles, domain, Vec::new(), params)
        .with_context(|| format!("{path}: the packing cannot start a run"))
        .map_err(input)?;
    let start = Instant::now();
    for _ in 0..args.steps {
        if let Err(e) = solver.step() {
            return Ok(Err(anyhow::Error::new(e)
                .context(format!("the run failed after {} steps", solver.steps()))
                .into()));
        }
    }
    let loop_s = start.elapsed().as_secs_f64();
    let kinetic = solver.energy().kinetic;
    if !kinetic.is_finite() {
        return Ok(Err(anyhow::anyhow!(
            "the kinetic energy after {} steps is {kinetic}: the data file's velocities or the run overflowed",
            args.steps
        )
        .into()));
    }
    Ok(Ok(format!(
        "sinterdem N={n} steps={} threads={} loop_s={loop_s:.3} particle_steps_per_s={} ke_end={} contacts_per_particle_end={:.4}",
        args.steps,
        args.threads,
        sci(n as f64 * args.steps as f64 / loop_s, 4),
        sci(kinetic, 8),
        solver.coordination(),
    )))
}
