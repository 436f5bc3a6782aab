//! `sinterdem packing`: the side-by-side run of the LAMMPS `in.packing` deck: a dense periodic
//! packing relaxing under a frictionless, clipped linear spring-dashpot (k_n = 1e4 N/m,
//! c_n = m* 2e4 1/s), dt = 1e-6 s, skin 2e-4 m.
//!
//! The solver keeps no energy books unless `--books` is given (the printed figures do not
//! read them).
//!
//! Prints one line with the fields of the LAMMPS run's summary:
//! `sinterdem N=... steps=... threads=... loop_s=... particle_steps_per_s=... ke_end=...
//! contacts_per_particle_end=...`. Exit status 2 on a bad option or data file (one that cannot
//! be read, malformed, or whose spheres cannot start a run), 1 when the run fails (a blow-up,
//! a non-finite kinetic energy at the end).

use crate::failure::{Failure, input};
use anyhow::Context as _;
use glam::DVec3;
use sinterdem::integrate::Integrator;
use sinterdem::material::{Damping, Stiffness};
use sinterdem::neighbour::Domain;
use sinterdem::schedule::Schedule;
use sinterdem::solver::{
    LammpsData, MAX_PARTICLES, Particles, Solver, SolverParams, TimeStep, read_lammps_data_file,
};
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
    /// Copies of the packing along x, y and z (each at least 1), placed as LAMMPS's
    /// `replicate NX NY NZ` places them: copy `(ix, iy, iz)` shifted by `ix Lx, iy Ly, iz Lz`
    /// in a box `NX Lx` by `NY Ly` by `NZ Lz` from the same lower corner, velocities copied.
    #[arg(long, num_args = 3, value_names = ["NX", "NY", "NZ"], value_parser = at_least_one)]
    replicate: Option<Vec<usize>>,
    /// Keep the solver's energy books and the drift check (the trajectory and the printed
    /// figures are the same; off by default, as the LAMMPS deck keeps no books either).
    #[arg(long)]
    books: bool,
}

/// The packing `data` copied `counts` times along the axes, as LAMMPS's `replicate` does:
/// the copies in the order `iz`, `iy`, `ix` (`ix` fastest), each shifted by the box lengths
/// (from the positions wrapped into the original box), the box grown from its lower corner.
fn replicate(data: LammpsData, domain: &Domain, counts: [usize; 3]) -> LammpsData {
    let period = data.hi - data.lo;
    let copies = counts.iter().product::<usize>();
    let n = data.position.len();
    let mut out = LammpsData {
        lo: data.lo,
        hi: data.lo + period * DVec3::new(counts[0] as f64, counts[1] as f64, counts[2] as f64),
        position: Vec::with_capacity(n * copies),
        velocity: Vec::with_capacity(n * copies),
        radius: Vec::with_capacity(n * copies),
        mass: Vec::with_capacity(n * copies),
    };
    for iz in 0..counts[2] {
        for iy in 0..counts[1] {
            for ix in 0..counts[0] {
                let shift = period * DVec3::new(ix as f64, iy as f64, iz as f64);
                out.position
                    .extend(data.position.iter().map(|x| domain.wrap(*x) + shift));
                out.velocity.extend_from_slice(&data.velocity);
                out.radius.extend_from_slice(&data.radius);
                out.mass.extend_from_slice(&data.mass);
            }
        }
    }
    out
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
    let mut data = read_lammps_data_file(&args.data).map_err(input)?;
    let mut domain = Domain::periodic_box(data.lo, data.hi)
        .with_context(|| format!("{path}: the box"))
        .map_err(input)?;
    if let Some(counts) = &args.replicate {
        let counts = [counts[0], counts[1], counts[2]];
        let total = counts
            .iter()
            .try_fold(data.position.len(), |n, &c| n.checked_mul(c))
            .filter(|&n| n <= MAX_PARTICLES)
            .ok_or_else(|| {
                anyhow::anyhow!(
                    "--replicate {} {} {}: {} particles copied that often exceed the limit of {MAX_PARTICLES}",
                    counts[0],
                    counts[1],
                    counts[2],
                    data.position.len()
                )
            })
            .map_err(input)?;
        data = replicate(data, &domain, counts);
        debug_assert_eq!(data.position.len(), total);
        domain = Domain::periodic_box(data.lo, data.hi)
            .with_context(|| format!("{path}: the replicated box"))
            .map_err(input)?;
    }
    let n = data.position.len();
    // Image flags unwrap the positions out of the box; wrapping them back is what the solver
    // did itself before it refused positions outside a periodic box (the same bits).
    // In place: the data's arrays become the particles' (no second copy held for the run).
    let mut position = data.position;
    for x in &mut position {
        *x = domain.wrap(*x);
    }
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
    // The line printed reads the kinetic energy and the contact count only.
    params.energy_books = args.books;
    if !args.books {
        params.energy_drift_limit = None;
    }
    let mut solver = Solver::new(law, particles, domain, Vec::new(), params)
        .with_context(|| format!("{path}: the packing cannot start a run"))
        .map_err(input)?;
    let start = Instant::now();
    if let Err(e) = solver.run_steps(args.steps) {
        return Ok(Err(anyhow::Error::new(e)
            .context(format!("the run failed after {} steps", solver.steps()))
            .into()));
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
