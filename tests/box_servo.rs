//! The stress-controlled periodic box ([`BoxServo`]): the mean stress it measures, the target
//! it drives that stress to, free sintering in a box that shrinks, the energy the box puts
//! in, determinism over thread counts, and the configurations it refuses.

#[path = "common/lattice.rs"]
mod lattice;
use glam::DVec3;
use sinterdem::integrate::Integrator;
use sinterdem::material::{Damping, Stiffness};
use sinterdem::neighbour::Domain;
use sinterdem::schedule::Schedule;
use sinterdem::solver::{BoxServo, Particles, Solver, SolverError, SolverParams, TimeStep, Wall, WallMotion};
use sinterdem::{KelvinVoigt, KelvinVoigtParams, Sintering, SinteringParams};
use std::f64::consts::PI;

/// The clipped (no-tension) Kelvin-Voigt law with spring `k` (N/m) and damping ratio `xi`.
fn kv(k: f64, xi: f64) -> KelvinVoigt {
    KelvinVoigt::new(KelvinVoigtParams {
        stiffness: Stiffness::Constant(k),
        damping: Damping::Ratio(xi),
        no_tension: true,
    })
    .unwrap()
}

/// A simple-cubic lattice of `n^3` sites at `spacing` (m), jittered by up to `jitter` (m)
/// per axis, in its periodic box `[0, n spacing)^3`.
fn periodic_simple_cubic(n: usize, spacing: f64, jitter: f64, seed: u64) -> (Vec<DVec3>, Domain) {
    let x = lattice::simple_cubic([n; 3], spacing, jitter, seed);
    let domain = Domain::periodic_box(DVec3::ZERO, DVec3::splat(n as f64 * spacing)).unwrap();
    (x, domain)
}

/// A face-centred-cubic lattice of `n^3` conventional cells of edge `a` (m), jittered by up
/// to `jitter` (m), in its periodic box.
fn face_centred(n: usize, a: f64, jitter: f64, seed: u64) -> (Vec<DVec3>, Domain) {
    let x = lattice::face_centred([n; 3], a, 0.25 * a, jitter, seed);
    let domain = Domain::periodic_box(DVec3::ZERO, DVec3::splat(n as f64 * a)).unwrap();
    (x, domain)
}

fn params(dt: f64, skin: f64, servo: Option<BoxServo>) -> SolverParams {
    let mut p = SolverParams::default();
    p.integrator = Integrator::PredictedVerlet;
    p.time_step = TimeStep::Fixed(dt);
    p.skin = skin;
    p.temperature = Schedule::constant(1673.0).unwrap();
    p.box_control = servo;
    p
}

fn servo(stress: f64, gain: f64) -> BoxServo {
    BoxServo {
        stress: Schedule::constant(stress).unwrap(),
        gain,
        max_strain_per_step: 1e-5,
    }
}

/// Periodic box side, m.
fn side<L: sinterdem::ContactModel>(s: &Solver<L>) -> f64 {
    s.domain().period().x
}

/// The mean stress of a compressed simple-cubic lattice is the virial `sum F d / (3V)`: on
/// an unjittered lattice at rest every contact carries `k u` at distance `2r - u`, three
/// contacts per particle, so `sigma = k u (2r - u) / spacing^3` exactly (to round-off, 1e-12
/// relative).
#[test]
fn mean_stress_is_the_contact_virial() {
    let (r, k) = (1e-3, 1e4);
    let spacing = 0.99 * 2.0 * r;
    let (x, domain) = periodic_simple_cubic(4, spacing, 0.0, 1);
    let n = x.len();
    let particles = Particles::new(x, vec![DVec3::ZERO; n], vec![r; n], 2500.0, 1.0).unwrap();
    let s = Solver::new(
        kv(k, 0.0),
        particles,
        domain,
        Vec::new(),
        params(1e-6, 0.1 * r, None),
    )
    .unwrap();
    let u = 2.0 * r - spacing;
    let expected = k * u * spacing / spacing.powi(3);
    assert!(
        (s.mean_stress() / expected - 1.0).abs() < 1e-12,
        "{} against {expected}",
        s.mean_stress()
    );
    assert_eq!(s.stats().contacts, 3 * n);
}

/// Kelvin-Voigt run of a box servo: 108 spheres (r = 1 mm, 2500 kg/m^3, k = 1e4 N/m, damping
/// ratio 0.7) on a face-centred-cubic lattice (3^3 cells) 1 % closer than touching, jittered
/// by 0.002 r, at rest; `dt = 2e-6 s` (`omega dt = 0.06`). (A simple-cubic lattice is no good
/// here: frictionless, it buckles as soon as the box lets go and the stress collapses.)
///
/// The lattice's bulk stiffness is about `Z k phi / (2 pi r) = 1.4e7 Pa`; gain 2e-4
/// 1/(Pa s) gives a response time `1/(gain K)` of about 3.5e-4 s (175 steps).
///
/// 1. Target half the initial stress: after 4000 steps the mean stress is within 1 % of the
///    target (measured 1.2e-9), the box has expanded.
/// 2. Target 0 Pa: the box expands until the contacts let go; after 4000 steps the mean
///    stress is below 1e-4 of the initial one (measured 1.1e-8) and the nearest-neighbour
///    spacing at least the contact distance less 0.004 r (measured: the contact distance to
///    seven digits).
/// 3. The energy ledger, with the box's work booked as wall work, stays within 1e-3 of the
///    initial elastic energy (measured 5.2e-5 and 5.4e-5).
#[test]
fn kelvin_voigt_box_expands_to_its_target_stress() {
    let (r, k) = (1e-3, 1e4);
    let a = 0.99 * 2.0 * r * 2f64.sqrt();
    let cells = 3;
    let (x, domain) = face_centred(cells, a, 0.002 * r, 7);
    let n = x.len();
    let particles = Particles::new(x, vec![DVec3::ZERO; n], vec![r; n], 2500.0, 1.0).unwrap();
    let run = |target: Option<f64>| {
        let probe = Solver::new(
            kv(k, 0.7),
            particles.clone(),
            domain,
            Vec::new(),
            params(2e-6, 0.1 * r, None),
        )
        .unwrap();
        let sigma0 = probe.mean_stress();
        let target = target.unwrap_or(0.5 * sigma0);
        let mut s = Solver::new(
            kv(k, 0.7),
            particles.clone(),
            domain,
            Vec::new(),
            params(2e-6, 0.1 * r, Some(servo(target, 2e-4))),
        )
        .unwrap();
        let e0 = s.energy().balance();
        for _ in 0..4000 {
            s.step().unwrap();
        }
        let drift = (s.energy().balance() - e0).abs() / e0;
        (s, sigma0, target, drift)
    };
    let (half, sigma0, target, drift_half) = run(None);
    let error = (half.mean_stress() / target - 1.0).abs();
    println!(
        "box servo, Kelvin-Voigt: sigma0 = {sigma0:.4e} Pa, target {target:.4e} Pa reached within \
         {error:.2e}, side {:.6e} -> {:.6e} m, energy drift {drift_half:.2e}",
        domain.period().x,
        side(&half)
    );
    assert!(sigma0 > 0.0);
    assert!(error < 1e-2, "{error}");
    assert!(side(&half) > domain.period().x);

    let (free, _, _, drift_free) = run(Some(0.0));
    let final_spacing = side(&free) / cells as f64 / 2f64.sqrt();
    println!(
        "box servo, Kelvin-Voigt at 0 Pa: mean stress {:.3e} Pa ({:.2e} of sigma0), spacing \
         {:.6e} m for a contact distance {:.6e} m, {} contacts, energy drift {drift_free:.2e}",
        free.mean_stress(),
        free.mean_stress() / sigma0,
        final_spacing,
        2.0 * r,
        free.stats().contacts
    );
    assert!(free.mean_stress().abs() < 1e-4 * sigma0);
    assert!(final_spacing > 2.0 * r - 0.004 * r);
    assert!(
        drift_half < 1e-3 && drift_free < 1e-3,
        "{drift_half} {drift_free}"
    );
}

/// Free sintering: 108 spheres (r = 10 um, 5900 kg/m^3, mass scaling 1e6) on a face-centred
/// cubic lattice 0.1 % closer than touching, jittered by 0.002 r, the sintering law alone
/// (MODEL.md §7 values, k = 1e5 N/m, elastic damping ratio 0.3, time_scale 1e5) at 1673 K in
/// a box servo at 0 Pa (gain 1e-6 1/(Pa s): a response time of about 7e-5 s for a bulk
/// stiffness of 1.4e10 Pa, one contact period; `gain K dt = 0.03`), 6000 steps of
/// `omega dt = 0.2`.
///
/// The sintering force pulls the necks together; the contacts go into tension and the servo
/// shrinks the box. Checked: the relative density, sampled every 200 steps, increases
/// strictly from the first sample on; the mean stress at the end is a tension below a quarter
/// of the largest one (the servo's lag `strain rate / gain` behind the creep; measured
/// -1.8e5 Pa against -1.1e6 Pa at first touch, when the Maxwell springs carry nothing yet);
/// kinetic over elastic energy stays below 0.1 after the first 1000 steps (measured 3.5e-2:
/// the Maxwell springs carry little, and the same ratio at a fifth of the gain is 4.1e-2, so
/// it is the sintering transient rather than the servo).
#[test]
fn sintering_box_shrinks_and_densifies_monotonically() {
    let (r, rho, scaling, k): (f64, f64, f64, f64) = (10e-6, 5900.0, 1e6, 1e5);
    let m = scaling * rho * 4.0 / 3.0 * PI * r.powi(3);
    let omega = (k / (0.5 * m)).sqrt();
    let dt = 0.2 / omega;
    let a = 2.0 * 2f64.sqrt() * r * 0.999;
    let (x, domain) = face_centred(3, a, 0.002 * r, 5);
    let n = x.len();
    let particles = Particles::new(x, vec![DVec3::ZERO; n], vec![r; n], rho, scaling).unwrap();
    let law = Sintering::new(SinteringParams {
        stiffness: Stiffness::Constant(k),
        elastic_damping: Damping::Ratio(0.3),
        time_scale: 1e5,
        ..SinteringParams::default()
    })
    .unwrap();
    let mut s = Solver::new(
        law,
        particles,
        domain,
        Vec::new(),
        params(dt, 0.1 * r, Some(servo(0.0, 1e-6))),
    )
    .unwrap();
    let mut samples = vec![s.relative_density()];
    let mut most_tensile = 0.0f64;
    let mut kinetic_ratio = 0.0f64;
    for step in 1..=6000 {
        s.step().unwrap();
        most_tensile = most_tensile.min(s.mean_stress());
        if step > 1000 {
            let e = s.energy();
            kinetic_ratio = kinetic_ratio.max(e.kinetic / e.elastic);
        }
        if step % 200 == 0 {
            samples.push(s.relative_density());
        }
    }
    println!(
        "box servo, free sintering: relative density {:.5} -> {:.5} in {} samples, side {:.6e} -> \
         {:.6e} m, mean stress at the end {:.3e} Pa (most tensile {most_tensile:.3e} Pa), {} \
         neighbour builds, kinetic/elastic at most {kinetic_ratio:.2e} after step 1000",
        samples[0],
        samples.last().unwrap(),
        samples.len(),
        domain.period().x,
        side(&s),
        s.mean_stress(),
        s.neighbour_list().builds()
    );
    for (k, w) in samples.windows(2).enumerate() {
        assert!(
            w[1] > w[0],
            "density fell between samples {k} and {}: {w:?}",
            k + 1
        );
    }
    assert!(side(&s) < domain.period().x);
    assert!(s.mean_stress() < 0.0 && s.mean_stress() > 0.25 * most_tensile);
    assert!(kinetic_ratio < 0.1, "{kinetic_ratio}");
}

/// 4913 spheres on a jittered simple-cubic lattice 0.5 % closer than touching (14739 pairs,
/// four force-loop chunks), random velocities of up to 0.5 m/s (the list is rebuilt during
/// the run), the box servo at 0 Pa with its strain clamped at 1e-5 per step: 60 steps on 1 and
/// 2 rayon threads give the same bits in positions, velocities, forces, the box and the
/// energies.
#[cfg(feature = "parallel")]
#[test]
fn box_servo_results_do_not_depend_on_the_thread_count() {
    let r = 1e-3;
    let (x, domain) = periodic_simple_cubic(17, 0.995 * 2.0 * r, 0.01 * r, 11);
    let mut rng = sinterdem::reference::SplitMix64::new(5);
    let v: Vec<DVec3> = x.iter().map(|_| rng.vector() * 0.5).collect();
    let particles = Particles::new(x.clone(), v, vec![r; x.len()], 2500.0, 1.0).unwrap();
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let mut s = Solver::new(
                kv(1e4, 0.3),
                particles.clone(),
                domain,
                Vec::new(),
                params(5e-6, 0.1 * r, Some(servo(0.0, 1e-3))),
            )
            .unwrap();
            for _ in 0..60 {
                s.step().unwrap();
            }
            let bits =
                |v: &[DVec3]| -> Vec<[u64; 3]> { v.iter().map(|p| p.to_array().map(f64::to_bits)).collect() };
            let e = s.energy();
            (
                bits(&s.particles().position),
                bits(&s.particles().velocity),
                bits(&s.particles().force),
                s.domain().hi().to_array().map(f64::to_bits),
                [e.kinetic, e.elastic, e.dissipated, e.wall_work, s.mean_stress()].map(f64::to_bits),
                s.neighbour_list().builds(),
                s.strain_rate(),
            )
        })
    };
    let one = run(1);
    assert!(
        one.5 >= 2,
        "the list must be rebuilt during the run ({} builds)",
        one.5
    );
    assert!(one.6 > 0.0, "the box must be expanding");
    assert!(one == run(2), "box servo run differs on 2 threads");
}

/// A box servo needs every axis periodic and no walls; a gain of 0 or a strain limit outside
/// (0, 0.01] is refused.
#[test]
fn box_servo_refuses_walls_and_open_axes() {
    let r = 1e-3;
    let (x, domain) = periodic_simple_cubic(3, 2.2 * r, 0.0, 1);
    let n = x.len();
    let particles = Particles::new(x, vec![DVec3::ZERO; n], vec![r; n], 2500.0, 1.0).unwrap();
    let try_new = |domain: Domain, walls: Vec<Wall>, b: BoxServo| {
        Solver::new(
            kv(1e4, 0.3),
            particles.clone(),
            domain,
            walls,
            params(1e-6, 0.1 * r, Some(b)),
        )
    };
    let is_parameter = |e: Result<Solver<KelvinVoigt>, SolverError>, name: &str| match e {
        Err(SolverError::Parameter(p)) => assert!(p.parameter.contains(name), "{p}"),
        other => panic!("expected a parameter error naming {name}, got {other:?}"),
    };
    let l = domain.period();
    let open = Domain::new(DVec3::ZERO, l, [true, true, false]).unwrap();
    is_parameter(try_new(open, Vec::new(), servo(0.0, 1e-3)), "periodic");
    let wall = Wall::new(DVec3::ZERO, DVec3::Z, WallMotion::Fixed, l.x * l.y).unwrap();
    is_parameter(try_new(domain, vec![wall], servo(0.0, 1e-3)), "walls");
    is_parameter(try_new(domain, Vec::new(), servo(0.0, 0.0)), "gain");
    let mut b = servo(0.0, 1e-3);
    b.max_strain_per_step = 0.02;
    is_parameter(try_new(domain, Vec::new(), b), "max_strain_per_step");
    assert!(try_new(domain, Vec::new(), servo(0.0, 1e-3)).is_ok());
}
