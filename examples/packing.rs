//! The side-by-side run of `../shared/peers/lammps/in.packing`: a dense periodic packing
//! relaxing under a frictionless, clipped linear spring-dashpot (k_n = 1e4 N/m,
//! c_n = m* 2e4 1/s), dt = 1e-6 s, skin 2e-4 m.
//!
//! ```sh
//! xz -dc ../shared/peers/data/packing_10k.data.xz > /tmp/packing_10k.data
//! cargo run --release --example packing -- --data /tmp/packing_10k.data --steps 2000 \
//!     [--threads T] [--integrator velocity-verlet|predicted-verlet|symplectic-euler]
//! ```
//!
//! Prints one line with the fields of `../shared/peers/run_lammps_packing.sh`.

use glam::DVec3;
use sinterdem::integrate::Integrator;
use sinterdem::material::{Damping, Stiffness};
use sinterdem::neighbour::Domain;
use sinterdem::schedule::Schedule;
use sinterdem::solver::{Particles, Solver, SolverParams, TimeStep, read_lammps_data};
use sinterdem::{KelvinVoigt, KelvinVoigtParams};
use std::process::ExitCode;
use std::time::Instant;

/// `%.Ne` as C and Python print it: at least two exponent digits, with a sign.
fn sci(x: f64, digits: usize) -> String {
    let s = format!("{x:.digits$e}");
    let (mantissa, exponent) = s.split_once('e').expect("exponent");
    let e: i32 = exponent.parse().expect("integer exponent");
    format!("{mantissa}e{}{:02}", if e < 0 { '-' } else { '+' }, e.abs())
}

struct Args {
    data: String,
    steps: u64,
    threads: usize,
    integrator: Integrator,
}

fn parse() -> Result<Args, String> {
    let (mut data, mut steps, mut threads, mut integrator) = (None, None, 1, Integrator::VelocityVerlet);
    let mut it = std::env::args().skip(1);
    while let Some(a) = it.next() {
        let mut value = || it.next().ok_or_else(|| format!("{a} needs a value"));
        match a.as_str() {
            "--data" => data = Some(value()?),
            "--steps" => {
                let v = value()?;
                steps = Some(
                    v.parse()
                        .map_err(|_| format!("--steps = {v:?}: expected a whole number >= 1"))?,
                );
            }
            "--threads" => {
                let v = value()?;
                threads = v
                    .parse()
                    .ok()
                    .filter(|t| *t >= 1)
                    .ok_or(format!("--threads = {v:?}: expected a whole number >= 1"))?;
            }
            "--integrator" => {
                let v = value()?;
                integrator = Integrator::from_name(&v).ok_or_else(|| {
                    let names: Vec<_> = Integrator::ALL.iter().map(|i| i.name()).collect();
                    format!("--integrator = {v:?}: expected one of {}", names.join(", "))
                })?;
            }
            _ => {
                return Err(format!(
                    "unknown argument {a:?}; usage: packing --data FILE --steps N [--threads T] [--integrator NAME]"
                ));
            }
        }
    }
    Ok(Args {
        data: data.ok_or("--data FILE is required")?,
        steps: steps.filter(|s| *s >= 1).ok_or("--steps N (>= 1) is required")?,
        threads,
        integrator,
    })
}

fn run(args: &Args) -> Result<String, Box<dyn std::error::Error + Send + Sync>> {
    let file = std::fs::File::open(&args.data).map_err(|e| format!("{}: {e}", args.data))?;
    let data = read_lammps_data(std::io::BufReader::new(file)).map_err(|e| format!("{}: {e}", args.data))?;
    let n = data.position.len();
    let particles = Particles::with_masses(data.position, data.velocity, data.radius, data.mass)?;
    let law = KelvinVoigt::new(KelvinVoigtParams {
        stiffness: Stiffness::Constant(1.0e4),
        damping: Damping::PerUnitMass(2.0e4),
        no_tension: true,
    })?;
    let params = SolverParams {
        integrator: args.integrator,
        time_step: TimeStep::Fixed(1.0e-6),
        skin: 2.0e-4,
        gravity: DVec3::ZERO,
        temperature: Schedule::temperature(293.0)?,
        box_control: None,
    };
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

fn main() -> ExitCode {
    let args = match parse() {
        Ok(a) => a,
        Err(e) => {
            eprintln!("packing: {e}");
            return ExitCode::from(2);
        }
    };
    let pool = match rayon::ThreadPoolBuilder::new().num_threads(args.threads).build() {
        Ok(p) => p,
        Err(e) => {
            eprintln!("packing: cannot start {} threads: {e}", args.threads);
            return ExitCode::from(2);
        }
    };
    match pool.install(|| run(&args)) {
        Ok(line) => {
            println!("{line}");
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("packing: {e}");
            ExitCode::from(1)
        }
    }
}
