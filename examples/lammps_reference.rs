//! The references `lammps/test.sh` holds the LAMMPS pair style `sinterdem` against, from the
//! same law file (a `[law]` table and an optional `[process] temperature`, as the pair style
//! reads it):
//!
//! ```text
//! cargo run --release --example lammps_reference -- neck LAW.toml RADIUS A0 T0 < times
//! cargo run --release --example lammps_reference -- packing LAW.toml DATA DT STEPS EVERY GAIN
//! ```
//!
//! `neck`: the exact neck growth of two equal spheres of `RADIUS` (m), free sintering from the
//! neck `A0` (m) at time `T0` (s) (`pair::exact::ExactNeck`). Prints `a_eq R_s kappa`, then
//! `t a(t)` for every time read from standard input.
//!
//! `packing`: the bundled solver on a LAMMPS data file (periodic box, `atom_style sphere`)
//! under the law, velocity Verlet at the fixed step `DT` (s) for `STEPS` steps, the box servo
//! at 0 Pa with `GAIN` (1/(Pa s)). Prints `step time relative_density` every `EVERY` steps.
//!
//! An example rather than a `sinterdem` subcommand: it is a test's reference, not a tool.

use serde::Deserialize;
use sinterdem::integrate::Integrator;
use sinterdem::neighbour::Domain;
use sinterdem::pair::exact::ExactNeck;
use sinterdem::schedule::{Schedule, ScheduleSpec, Sign};
use sinterdem::solver::{BoxServo, Particles, Solver, SolverParams, TimeStep, read_lammps_data};
use sinterdem::spec::{Law, LawSpec, LawVisitor};
use sinterdem::{ContactModel, Kinematics};
use std::io::BufRead;

/// The law file: the `[law]` table and the optional `[process] temperature`.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct LawFile {
    law: LawSpec,
    process: Option<Process>,
}

/// `[process]`: the temperature, K, constant or `[[t, T], ...]`.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Process {
    temperature: ScheduleSpec,
}

/// The temperature without a `[process]` table (the C ABI's and the scenes' default), K.
const DEFAULT_TEMPERATURE: f64 = 293.15;

type Error = Box<dyn std::error::Error>;

fn read_law(path: &str) -> Result<(Law, Schedule), Error> {
    let file: LawFile = toml::from_str(&std::fs::read_to_string(path)?)?;
    let temperature = Schedule::temperature(
        file.process
            .map_or(ScheduleSpec::Constant(DEFAULT_TEMPERATURE), |p| p.temperature),
    )?;
    Ok((file.law.build()?, temperature))
}

fn neck(args: &[String]) -> Result<(), Error> {
    let [path, radius, a0, t0] = args else {
        return Err("usage: lammps_reference neck LAW.toml RADIUS A0 T0 < times".into());
    };
    let (law, temperature) = read_law(path)?;
    let sintering = match law {
        Law::Sintering(s) => s,
        Law::Blend(b) => *b.second(),
        other => return Err(format!("{path}: kind {:?} has no neck", other.name()).into()),
    };
    let (radius, a0, t0): (f64, f64, f64) = (radius.parse()?, a0.parse()?, t0.parse()?);
    // Equal spheres: the law's own R_s, kappa and a_eq for this contact.
    let kin = Kinematics::new(0.0, 0.0, radius, radius, 1.0, 1.0);
    let r_s = sintering.sintering_radius(&kin);
    let exact = ExactNeck::from_radii(&sintering, kin.effective_radius, r_s, 0.0, a0)?.with_start_time(t0)?;
    println!(
        "{:.17e} {r_s:.17e} {:.17e}",
        exact.equilibrium_neck(),
        exact.kappa()
    );
    for line in std::io::stdin().lock().lines() {
        let line = line?;
        if line.trim().is_empty() {
            continue;
        }
        let t: f64 = line.trim().parse()?;
        println!("{t:.17e} {:.17e}", exact.neck_at(t, &temperature));
    }
    Ok(())
}

/// The `packing` run, generic over the law the file names.
struct PackingRun {
    particles: Particles,
    domain: Domain,
    params: SolverParams,
    steps: u64,
    every: u64,
}

impl LawVisitor for PackingRun {
    type Output = Result<(), Error>;

    fn visit<L: ContactModel>(self, law: L) -> Self::Output {
        let mut solver = Solver::new(law, self.particles, self.domain, Vec::new(), self.params)?;
        println!("0 0 {:.10e}", solver.relative_density());
        for step in 1..=self.steps {
            solver.step()?;
            if step % self.every == 0 {
                println!("{step} {:.10e} {:.10e}", solver.time(), solver.relative_density());
            }
        }
        Ok(())
    }
}

fn packing(args: &[String]) -> Result<(), Error> {
    let [path, data, dt, steps, every, gain] = args else {
        return Err("usage: lammps_reference packing LAW.toml DATA DT STEPS EVERY GAIN".into());
    };
    let (law, temperature) = read_law(path)?;
    let data = read_lammps_data(std::io::BufReader::new(std::fs::File::open(data)?))?;
    let mut params = SolverParams::default();
    // LAMMPS's fix nve/sphere.
    params.integrator = Integrator::VelocityVerlet;
    params.time_step = TimeStep::Fixed(dt.parse()?);
    params.skin = 2.0e-4;
    params.temperature = temperature;
    params.box_control = Some(BoxServo {
        stress: Schedule::new("stress", 0.0, Sign::Any)?,
        gain: gain.parse()?,
        max_strain_per_step: 0.01,
    });
    law.visit(PackingRun {
        particles: Particles::with_masses(data.position, data.velocity, data.radius, data.mass)?,
        domain: Domain::periodic_box(data.lo, data.hi)?,
        params,
        steps: steps.parse()?,
        every: every.parse()?,
    })
}

fn main() -> Result<(), Error> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match args.split_first() {
        Some((mode, rest)) if mode == "neck" => neck(rest),
        Some((mode, rest)) if mode == "packing" => packing(rest),
        _ => Err("usage: lammps_reference neck|packing ... (see the file's documentation)".into()),
    }
}
