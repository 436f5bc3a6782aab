//! Calling a sinterdem law from a downstream DEM code's own pair loop.
//!
//! The "downstream code" here is a hand-rolled handful of particles in plain `Vec<DVec3>`s, a
//! contact list of index pairs, and a `Vec` of per-contact states parallel to it. sinterdem
//! provides only three things: the kinematics of a pair (`geometry::sphere_sphere`), the law
//! (`ContactModel::evaluate`) and the particle update (`integrate::Integrator`). The pair loop is
//! one generic function, monomorphised for each law (static dispatch, no allocation in the loop).
//!
//! The scene: a row of four 10 um particles (docs/model.md §7 material) pressed together by an
//! external force `P` on the two end particles. Run first with the compaction law alone
//! (Kelvin-Voigt: the row settles at `u = P/k_n` per contact), then with the blend of
//! Kelvin-Voigt into the sintering law (time-scaled so the neck grows within the few
//! microseconds simulated): the driving force and the viscous flow make the contacts grow.
//!
//! `cargo run --release --example custom_pair_loop`

use glam::DVec3;
use sinterdem::geometry::{Sphere, sphere_sphere};
use sinterdem::integrate::Integrator;
use sinterdem::material::{Damping, Stiffness};
use sinterdem::{
    Blend, ContactForce, ContactModel, KelvinVoigt, KelvinVoigtParams, ParameterError, Ramp, Sintering,
    SinteringParams, Step,
};

/// The downstream code's own particle storage: structure of arrays, nothing from sinterdem.
struct Particles {
    position: Vec<DVec3>,
    velocity: Vec<DVec3>,
    /// Velocity the force evaluation must see (written by `Integrator::begin_step`).
    velocity_for_force: Vec<DVec3>,
    force: Vec<DVec3>,
    radius: Vec<f64>,
    mass: Vec<f64>,
    inv_mass: Vec<f64>,
}

impl Particles {
    /// `n` equal spheres of radius `r` (m) and density `rho` (kg/m^3) on the x axis, each
    /// contact starting at overlap `u0` (m).
    fn row(n: usize, r: f64, rho: f64, u0: f64) -> Self {
        let m = rho * 4.0 / 3.0 * std::f64::consts::PI * r.powi(3);
        Self {
            position: (0..n)
                .map(|i| DVec3::new(i as f64 * (2.0 * r - u0), 0.0, 0.0))
                .collect(),
            velocity: vec![DVec3::ZERO; n],
            velocity_for_force: vec![DVec3::ZERO; n],
            force: vec![DVec3::ZERO; n],
            radius: vec![r; n],
            mass: vec![m; n],
            inv_mass: vec![1.0 / m; n],
        }
    }

    fn sphere(&self, i: usize) -> Sphere {
        Sphere {
            position: self.position[i],
            velocity: self.velocity_for_force[i],
            radius: self.radius[i],
            mass: self.mass[i],
        }
    }
}

/// The pair loop: contact forces of every pair in `pairs` into `p.force`, the per-contact state
/// in `states` (parallel to `pairs`, owned by the caller). Returns the last contact force of
/// each pair, for printing.
///
/// Generic over the law, so each law gets its own monomorphised loop.
fn pair_forces<L: ContactModel>(
    law: &L,
    p: &mut Particles,
    pairs: &[(usize, usize)],
    states: &mut [L::State],
    step: &Step,
    out: &mut [ContactForce],
) {
    p.force.iter_mut().for_each(|f| *f = DVec3::ZERO);
    for ((&(i, j), state), out) in pairs.iter().zip(states.iter_mut()).zip(out.iter_mut()) {
        let contact = sphere_sphere(&p.sphere(i), &p.sphere(j));
        if !contact.kinematics.in_contact() {
            // The law leaves the state untouched out of contact; this code decides that a
            // contact that opens loses its history (a broken neck does not heal).
            *state = L::State::default();
            *out = ContactForce::ZERO;
            continue;
        }
        let f = law.evaluate(&contact.kinematics, state, step);
        // Compression-positive: +F n on j, -F n on i.
        p.force[j] += f.total * contact.normal;
        p.force[i] -= f.total * contact.normal;
        *out = f;
    }
}

/// Runs the row for `steps` steps of `dt` under end loads `load` (N), printing the state of the
/// first contact `prints` times. Returns the overlaps of all contacts at the end.
fn run<L: ContactModel>(
    law: &L,
    dt: f64,
    steps: usize,
    load: f64,
    prints: usize,
) -> Result<Vec<f64>, ParameterError> {
    const T: f64 = 1673.0;
    let n = 4;
    let mut p = Particles::row(n, 10e-6, 5900.0, 1e-9);
    // Every neighbouring pair; a real code would fill this from its neighbour search and carry
    // the states across rebuilds, keyed by the pair.
    let pairs: Vec<(usize, usize)> = (0..n - 1).map(|i| (i, i + 1)).collect();
    let mut states = vec![L::State::default(); pairs.len()];
    let mut forces = vec![ContactForce::ZERO; pairs.len()];
    let integrator = Integrator::PredictedVerlet;
    let external = |p: &mut Particles| {
        p.force[0] += DVec3::new(load, 0.0, 0.0);
        p.force[n - 1] -= DVec3::new(load, 0.0, 0.0);
    };

    // Forces at t = 0 for the first half kick.
    pair_forces(
        law,
        &mut p,
        &pairs,
        &mut states,
        &Step::new(dt, 0.0, T)?,
        &mut forces,
    );
    external(&mut p);

    println!(
        "  {:>9} {:>12} {:>12} {:>12} {:>12} {:>12}",
        "t (us)", "u_01 (nm)", "F (uN)", "viscous", "damping", "driving"
    );
    for s in 1..=steps {
        let t = s as f64 * dt;
        integrator.begin_step(
            dt,
            &mut p.position,
            &mut p.velocity,
            &p.force,
            &p.inv_mass,
            &mut p.velocity_for_force,
        );
        pair_forces(
            law,
            &mut p,
            &pairs,
            &mut states,
            &Step::new(dt, t, T)?,
            &mut forces,
        );
        external(&mut p);
        integrator.end_step(dt, &mut p.velocity, &p.force, &p.inv_mass);

        if s % (steps / prints) == 0 {
            let u = sphere_sphere(&p.sphere(0), &p.sphere(1)).kinematics.overlap;
            let f = &forces[0];
            println!(
                "  {:>9.2} {:>12.3} {:>12.3} {:>12.3} {:>12.3} {:>12.3}",
                t * 1e6,
                u * 1e9,
                f.total * 1e6,
                f.viscous * 1e6,
                f.damping * 1e6,
                f.driving * 1e6
            );
        }
    }
    Ok(pairs
        .iter()
        .map(|&(i, j)| sphere_sphere(&p.sphere(i), &p.sphere(j)).kinematics.overlap)
        .collect())
}

fn main() -> Result<(), ParameterError> {
    let load = 1e-4; // N on each end particle
    let k_n = 1e4; // N/m
    let kv = KelvinVoigt::new(KelvinVoigtParams {
        stiffness: Stiffness::Constant(k_n),
        damping: Damping::Ratio(0.7),
        no_tension: true,
    })?;
    // m* of two 10 um particles ~1.2e-11 kg: the damped elastic step limit is a few 1e-8 s.
    let dt = 2e-9;
    let steps = 10_000;

    println!("Kelvin-Voigt (state type (): nothing stored per contact), P = {load:e} N:");
    let u = run(&kv, dt, steps, load, 5)?;
    println!(
        "  final overlaps (nm): {:.3?}; P/k_n = {:.3} nm\n",
        u.iter().map(|u| u * 1e9).collect::<Vec<_>>(),
        load / k_n * 1e9
    );

    // D_eff scaled by 1e8 (docs/model.md §5, time scaling) so that the necks grow visibly within the
    // 20 us simulated; a dashpot on the elastic rate damps the oscillations of the Maxwell spring.
    let sintering = Sintering::new(SinteringParams {
        stiffness: Stiffness::Constant(k_n),
        elastic_damping: Damping::Ratio(0.7),
        time_scale: 1e8,
        ..SinteringParams::default()
    })?;
    let blend = Blend::new(
        kv,
        sintering,
        Ramp::Time {
            start: 4e-6,
            duration: 4e-6,
        },
    )?;
    println!("Blend Kelvin-Voigt -> sintering over t = 4..8 us (state type BlendState<(), MaxwellState>):");
    let u = run(&blend, dt, steps, load, 10)?;
    println!(
        "  final overlaps (nm): {:.3?}",
        u.iter().map(|u| u * 1e9).collect::<Vec<_>>()
    );
    Ok(())
}
