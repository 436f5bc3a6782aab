//! The automatic step's cost on the 10k packing of `sinterdem packing`: the same run with a
//! fixed step and with the automatic step capped at that step (so both take the same steps
//! when the packing allows it), side by side, three times each, medians printed.
//!
//! ```text
//! # /tmp/packing_10k.data: the 10k packing of the `sinterdem packing` benchmark (LAMMPS data)
//! RAYON_NUM_THREADS=1 cargo run --release --example step_bound_cost -- /tmp/packing_10k.data 1000
//! ```

use sinterdem::material::{Damping, Stiffness};
use sinterdem::neighbour::Domain;
use sinterdem::schedule::Schedule;
use sinterdem::solver::{Particles, Solver, SolverParams, TimeStep, read_lammps_data_file};
use sinterdem::{KelvinVoigt, KelvinVoigtParams};
use std::time::Instant;

fn solver(path: &str, time_step: TimeStep) -> Result<Solver<KelvinVoigt>, Box<dyn std::error::Error>> {
    let data = read_lammps_data_file(std::path::Path::new(path))?;
    let domain = Domain::periodic_box(data.lo, data.hi)?;
    let position = data.position.iter().map(|x| domain.wrap(*x)).collect();
    let particles = Particles::with_masses(position, data.velocity, data.radius, data.mass)?;
    let law = KelvinVoigt::new(KelvinVoigtParams {
        stiffness: Stiffness::Constant(1.0e4),
        damping: Damping::PerUnitMass(2.0e4),
        no_tension: true,
    })?;
    let mut params = SolverParams::default();
    params.time_step = time_step;
    params.skin = 2.0e-4;
    params.temperature = Schedule::temperature(293.0)?;
    params.energy_drift_limit = None;
    Ok(Solver::new(law, particles, domain, Vec::new(), params)?)
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let path = args.next().unwrap_or_else(|| "/tmp/packing_10k.data".into());
    let steps: usize = args.next().map_or(Ok(1000), |s| s.parse())?;
    let (mut fixed, mut auto) = (Vec::new(), Vec::new());
    for _ in 0..3 {
        for (kind, times) in [(0, &mut fixed), (1, &mut auto)] {
            let step = if kind == 0 {
                TimeStep::Fixed(1e-6)
            } else {
                TimeStep::Auto {
                    safety: 1.0,
                    max: 1e-6,
                }
            };
            let mut s = solver(&path, step)?;
            let start = Instant::now();
            for _ in 0..steps {
                s.step()?;
            }
            times.push(start.elapsed().as_secs_f64());
            if kind == 1 {
                println!("automatic: last dt {:.4e} s", s.dt());
            }
        }
    }
    let median = |v: &mut Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    let (f, a) = (median(&mut fixed), median(&mut auto));
    println!(
        "fixed {f:.3} s, automatic {a:.3} s, ratio {:.4} ({steps} steps, medians of 3)",
        a / f
    );
    pass_cost(&path, f / steps as f64)
}

/// Times the packing bound's pass on its own, as the solver makes it: one law evaluation per
/// touching pair on a copy of its state, the Gershgorin rows and the power iterations.
fn pass_cost(path: &str, step_s: f64) -> Result<(), Box<dyn std::error::Error>> {
    use sinterdem::ContactModel;
    use sinterdem::stability::{GershgorinScratch, PackingContact};
    let s = solver(path, TimeStep::Fixed(1e-6))?;
    let p = s.particles();
    let pairs = s.neighbour_list().pairs();
    let law = *s.law();
    let step = sinterdem::Step::new(1e-6, 0.0, 293.0)?;
    let start: Vec<glam::DVec3> = (0..p.len())
        .map(|k| glam::DVec3::new(1.0, -0.5 + (k % 7) as f64 / 7.0, 0.3))
        .collect();
    let mut scratch = GershgorinScratch::default();
    let mut contacts = Vec::new();
    let mut times = Vec::new();
    for _ in 0..21 {
        let t = Instant::now();
        contacts.clear();
        for pair in pairs.iter() {
            let (a, b) = (pair.i as usize, pair.j as usize);
            let d = p.position[b] + s.domain().shift(pair.image) - p.position[a];
            let dist = d.length();
            if dist >= p.radius[a] + p.radius[b] {
                continue;
            }
            let n = d / dist;
            let kin = sinterdem::Kinematics::new(
                p.radius[a] + p.radius[b] - dist,
                0.0,
                p.radius[a],
                p.radius[b],
                p.mass[a],
                p.mass[b],
            );
            // A copy of the contact's state, as the solver's pass takes (the Kelvin-Voigt state
            // is `()`).
            let f = law.evaluate(&kin, &mut (), &step);
            contacts.push(PackingContact {
                i: pair.i,
                j: pair.j,
                normal: n,
                stiffness: f.stiffness,
                damping: f.damping_coefficient,
            });
        }
        let rates = scratch.rates(&contacts, &p.inv_mass);
        let estimate = scratch.power(
            &contacts,
            &p.inv_mass,
            &start,
            sinterdem::solver::POWER_ITERATIONS,
        );
        std::hint::black_box((rates, estimate));
        times.push(t.elapsed().as_secs_f64());
    }
    times.sort_by(f64::total_cmp);
    let pass = times[times.len() / 2];
    let interval = sinterdem::solver::STEP_BOUND_INTERVAL as f64;
    println!(
        "bound pass {:.3} ms ({} contacts) = {:.2} fixed steps; every {interval} steps: {:.2} % of a step",
        1e3 * pass,
        contacts.len(),
        pass / step_s,
        100.0 * pass / step_s / interval
    );
    Ok(())
}
