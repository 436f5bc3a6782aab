//! The quasi-static packing solver against exact solutions: two spheres against
//! `pair::exact` (free, under a servo wall's load, unequal radii, a temperature ramp), the
//! periodic FCC lattice, the box's stress, determinism over thread counts, the
//! regularisation's size, and the errors of bad settings.

use glam::DVec3;
use sinterdem::material::{Damping, MaxwellParams, Stiffness};
use sinterdem::neighbour::Domain;
use sinterdem::network::{NetworkError, NetworkParams, NetworkSolver};
use sinterdem::pair::exact::ExactNeck;
use sinterdem::schedule::{Schedule, ScheduleSpec};
use sinterdem::solver::{Particles, Wall, WallMotion};
use sinterdem::{
    ContactModel, KelvinVoigt, KelvinVoigtParams, Kinematics, Maxwell, MaxwellScheme, Sintering,
    SinteringParams,
};

const R: f64 = 10e-6;

/// The illustrative material with a stiff Maxwell spring (`k_n = 1e9` N/m), so that the
/// elastic part of the overlap, `F/k_n`, is below `1e-6` of the overlaps compared.
fn sintering() -> Sintering {
    Sintering::new(SinteringParams {
        stiffness: Stiffness::Constant(1e9),
        ..SinteringParams::default()
    })
    .unwrap()
}

fn wall_law() -> KelvinVoigt {
    KelvinVoigt::new(KelvinVoigtParams::default()).unwrap()
}

/// Two spheres of radii `r1`, `r2` overlapping by `u0` along x, free in an unbounded domain.
fn pair(r1: f64, r2: f64, u0: f64, params: NetworkParams) -> NetworkSolver<Sintering, KelvinVoigt> {
    let x = vec![DVec3::ZERO, DVec3::new(r1 + r2 - u0, 0.0, 0.0)];
    let p = Particles::new(x, vec![DVec3::ZERO; 2], vec![r1, r2], 5900.0, 1.0).unwrap();
    NetworkSolver::new(sintering(), wall_law(), p, Domain::unbounded(), vec![], params).unwrap()
}

/// The overlap of particles 0 and 1.
fn overlap<W: ContactModel>(net: &NetworkSolver<Sintering, W>) -> f64 {
    let p = net.particles();
    p.radius[0] + p.radius[1] - (p.position[1] - p.position[0]).length()
}

fn pair_params(tolerance: f64, temperature: Schedule) -> NetworkParams {
    let mut params = NetworkParams::default();
    params.tolerance = tolerance;
    params.skin = 0.2 * R;
    params.temperature = temperature;
    params
}

/// A ramp from 1473 K to 1673 K over the first 2 h, then constant.
fn ramp() -> Schedule {
    Schedule::temperature(ScheduleSpec::Table(vec![(0.0, 1473.0), (7200.0, 1673.0)])).unwrap()
}

/// Runs `net` (whose particles 0 and 1 form the pair, loaded by `load` N) from the neck
/// `0.01 R_s` until the exact neck reaches `0.9 a_eq`, and returns the largest
/// `|a/a_exact - 1|` over the accepted steps whose exact neck is in `[0.1 R_s, 0.9 a_eq]`,
/// with the number of steps.
fn against_exact<W: ContactModel>(mut net: NetworkSolver<Sintering, W>, load: f64) -> (f64, u64) {
    let law = sintering();
    let p = net.particles();
    let (r1, r2) = (p.radius[0], p.radius[1]);
    let temperature = net.params().temperature.clone();
    let kin = |u: f64| Kinematics::new(u, 0.0, r1, r2, 1.0, 1.0);
    let exact = ExactNeck::new(&law, &kin(overlap(&net)), load).unwrap();
    let r_s = law.sintering_radius(&kin(0.0));
    let (lo, hi) = (0.1 * r_s, 0.9 * exact.equilibrium_neck());
    let end = exact.time_at_neck(hi, &temperature);
    let (mut worst, mut samples) = (0.0f64, 0);
    while net.time() < end {
        net.step().unwrap();
        let want = exact.neck_at(net.time(), &temperature);
        if want >= lo && want <= hi * (1.0 + 1e-12) {
            let a = law.neck_radius(&kin(overlap(&net)));
            worst = worst.max((a / want - 1.0).abs());
            samples += 1;
        }
        assert!(net.report().residual <= 1e-8, "balance {}", net.report().residual);
    }
    assert!(samples > 0);
    (worst, net.steps())
}

/// The pair at the start of the window: neck `0.01 R_s`.
fn start_overlap(r1: f64, r2: f64) -> f64 {
    let law = sintering();
    let kin = Kinematics::new(1.0, 0.0, r1, r2, 1.0, 1.0);
    let a0 = 0.01 * law.sintering_radius(&kin);
    a0 * a0 / law.neck_kappa(&kin)
}

fn free_pair(r1: f64, r2: f64, temperature: Schedule, tolerance: f64, extrapolate: bool) -> (f64, u64) {
    let mut params = pair_params(tolerance, temperature);
    params.extrapolate = extrapolate;
    let net = pair(r1, r2, start_overlap(r1, r2), params);
    against_exact(net, 0.0)
}

#[test]
fn two_equal_spheres_follow_the_exact_neck() {
    let (err, steps) = free_pair(R, R, Schedule::temperature(1673.0).unwrap(), 2e-5, true);
    println!("free, equal: max |a/a_exact - 1| = {err:.3e} in {steps} steps");
    assert!(err < 1e-5, "error {err:e}");
}

#[test]
fn two_unequal_spheres_follow_the_exact_neck() {
    let (err, steps) = free_pair(R, 2.5 * R, Schedule::temperature(1673.0).unwrap(), 2e-5, true);
    println!("free, unequal: max |a/a_exact - 1| = {err:.3e} in {steps} steps");
    assert!(err < 1e-5, "error {err:e}");
}

#[test]
fn a_pair_under_a_temperature_ramp_follows_the_exact_neck() {
    let (err, steps) = free_pair(R, R, ramp(), 2e-5, true);
    println!("free, ramped T: max |a/a_exact - 1| = {err:.3e} in {steps} steps");
    assert!(err < 1e-5, "error {err:e}");
}

/// The pair stacked along z between a fixed floor and a servo punch pressing with `load`:
/// the punch is an unknown of each step, so the pair carries the load exactly. The walls'
/// law is a stiff Maxwell spring (`eta` far beyond the run), which can carry the force the
/// local extrapolation hands it (a Kelvin-Voigt contact's force is fixed by its overlap).
#[test]
fn a_pair_under_a_servo_wall_follows_the_exact_loaded_neck() {
    let load = 1e-4;
    let u0 = start_overlap(R, R);
    let touch = 1e-3 * u0;
    let x = vec![
        DVec3::new(0.0, 0.0, R - touch),
        DVec3::new(0.0, 0.0, 3.0 * R - touch - u0),
    ];
    let p = Particles::new(x, vec![DVec3::ZERO; 2], vec![R; 2], 5900.0, 1.0).unwrap();
    let area = 4.0 * R * R;
    let servo = WallMotion::Servo {
        pressure: Schedule::new("pressure", load / area, sinterdem::schedule::Sign::NonNegative).unwrap(),
        gain: 1.0,
        max_speed: 1.0,
    };
    let walls = vec![
        Wall::new(DVec3::ZERO, DVec3::Z, WallMotion::Fixed, area).unwrap(),
        Wall::new(
            DVec3::new(0.0, 0.0, 4.0 * R - 2.0 * touch - u0),
            -DVec3::Z,
            servo,
            area,
        )
        .unwrap(),
    ];
    let params = pair_params(2e-5, Schedule::temperature(1673.0).unwrap());
    let spring = Maxwell::new(MaxwellParams {
        stiffness: Stiffness::Constant(1e6),
        viscosity: 1e30,
        scheme: MaxwellScheme::Exponential,
        elastic_damping: Damping::None,
    })
    .unwrap();
    let net = NetworkSolver::new(sintering(), spring, p, Domain::unbounded(), walls, params).unwrap();
    let (err, steps) = against_exact(net, load);
    println!("servo load {load:e} N: max |a/a_exact - 1| = {err:.3e} in {steps} steps");
    assert!(err < 1e-5, "error {err:e}");
}

/// A periodic FCC lattice of `cells^3` unit cells, spheres of radius `R` overlapping their 12
/// neighbours by `u0`.
fn fcc(cells: usize, u0: f64) -> (Particles, Domain) {
    let d = 2.0 * R - u0;
    let a = d * 2f64.sqrt();
    let basis = [
        DVec3::new(0.25, 0.25, 0.25),
        DVec3::new(0.75, 0.75, 0.25),
        DVec3::new(0.75, 0.25, 0.75),
        DVec3::new(0.25, 0.75, 0.75),
    ];
    let mut x = Vec::new();
    for i in 0..cells {
        for j in 0..cells {
            for k in 0..cells {
                for b in basis {
                    x.push((DVec3::new(i as f64, j as f64, k as f64) + b) * a);
                }
            }
        }
    }
    let n = x.len();
    let p = Particles::new(x, vec![DVec3::ZERO; n], vec![R; n], 5900.0, 1.0).unwrap();
    let domain = Domain::periodic_box(DVec3::ZERO, DVec3::splat(cells as f64 * a)).unwrap();
    (p, domain)
}

/// The neck `a` of every touching pair of the solver, from its overlap.
fn necks(net: &NetworkSolver<Sintering, KelvinVoigt>) -> Vec<f64> {
    let law = sintering();
    let p = net.particles();
    let mut a = Vec::new();
    for pair in net.neighbour_list().pairs().iter() {
        let (i, j) = (pair.i as usize, pair.j as usize);
        let d = p.position[j] + net.domain().shift(pair.image) - p.position[i];
        let u = 2.0 * R - d.length();
        if u > 0.0 {
            a.push(law.neck_radius(&Kinematics::new(u, 0.0, R, R, 1.0, 1.0)));
        }
    }
    a
}

/// At 0 Pa every contact of the lattice is the free pair: each neck follows `pair::exact`
/// over `a/R` in `[0.15, 0.4]`, and the box's mean stress stays at 0 to `1e-8` Pa.
#[test]
fn fcc_lattice_at_zero_stress_sinters_as_the_free_pair() {
    let law = sintering();
    let a0 = 0.1 * R;
    let u0 = a0 * a0 / (2.0 * R);
    let (p, domain) = fcc(2, u0);
    let mut params = pair_params(1e-4, Schedule::temperature(1673.0).unwrap());
    params.box_stress = Some(Schedule::new("box_stress", 0.0, sinterdem::schedule::Sign::Any).unwrap());
    let mut net = NetworkSolver::new(law, wall_law(), p, domain, vec![], params).unwrap();
    let kin = Kinematics::new(u0, 0.0, R, R, 1.0, 1.0);
    let exact = ExactNeck::new(&law, &kin, 0.0).unwrap();
    let temperature = Schedule::temperature(1673.0).unwrap();
    let end = exact.time_at_neck(0.4 * R, &temperature);
    let (mut worst, mut worst_stress, mut samples) = (0.0f64, 0.0f64, 0);
    while net.time() < end {
        net.step().unwrap();
        worst_stress = worst_stress.max(net.mean_stress().abs());
        let want = exact.neck_at(net.time(), &temperature);
        if (0.15 * R..=0.4 * R).contains(&want) {
            let a = necks(&net);
            assert_eq!(
                a.len(),
                6 * net.particles().len(),
                "every particle keeps its 12 contacts"
            );
            for ak in a {
                worst = worst.max((ak / want - 1.0).abs());
            }
            samples += 1;
        }
    }
    println!(
        "FCC at 0 Pa: max |a/a_exact - 1| = {worst:.3e} over {samples} steps ({} steps), max |stress| = {worst_stress:.3e} Pa",
        net.steps()
    );
    assert!(samples > 10);
    assert!(worst < 1e-4, "neck error {worst:e}");
    assert!(worst_stress <= 1e-8, "stress {worst_stress:e} Pa");
}

/// Under an isostatic stress `sigma` every contact carries `sigma d^2/(2 sqrt 2)`, and the
/// box's mean stress equals `sigma` to `1e-8` relative at every step.
#[test]
fn fcc_lattice_under_box_stress_carries_the_isostatic_force() {
    let law = sintering();
    let a0 = 0.15 * R;
    let u0 = a0 * a0 / (2.0 * R);
    let (p, domain) = fcc(2, u0);
    let sigma = 5e6;
    let mut params = pair_params(1e-4, Schedule::temperature(1673.0).unwrap());
    params.box_stress = Some(Schedule::new("box_stress", sigma, sinterdem::schedule::Sign::Any).unwrap());
    let mut net = NetworkSolver::new(law, wall_law(), p, domain, vec![], params).unwrap();
    let (mut worst_force, mut worst_stress) = (0.0f64, 0.0f64);
    while net.time() < 3600.0 {
        net.step().unwrap();
        worst_stress = worst_stress.max((net.mean_stress() / sigma - 1.0).abs());
        let p = net.particles();
        for (k, pair) in net.neighbour_list().pairs().iter().enumerate() {
            let (i, j) = (pair.i as usize, pair.j as usize);
            let d = (p.position[j] + net.domain().shift(pair.image) - p.position[i]).length();
            if d < 2.0 * R {
                let want = sigma * d * d / (2.0 * 2f64.sqrt());
                worst_force = worst_force.max((net.pair_forces()[k] / want - 1.0).abs());
            }
        }
    }
    let a = necks(&net)[0];
    println!(
        "FCC at {sigma:e} Pa: max |F/F_iso - 1| = {worst_force:.3e}, max |stress/target - 1| = {worst_stress:.3e}          ({} steps, t = {:.3e} s, a/R = {:.3})",
        net.steps(),
        net.time(),
        a / R
    );
    assert!(a > 0.2 * R, "the lattice densified");
    assert!(worst_force < 1e-4, "force error {worst_force:e}");
    assert!(worst_stress <= 1e-8, "stress error {worst_stress:e}");
}

#[test]
fn bad_settings_are_typed_errors_naming_the_setting() {
    type Spoil = fn(&mut NetworkParams);
    let cases: [(&str, Spoil); 7] = [
        ("tolerance", |p| p.tolerance = 0.0),
        ("tolerance", |p| p.tolerance = f64::NAN),
        ("newton_tolerance", |p| p.newton_tolerance = 1.0),
        ("drag_ratio", |p| p.drag_ratio = 0.0),
        ("smallest_overlap", |p| p.smallest_overlap = -1.0),
        ("initial_step", |p| p.initial_step = Some(-1.0)),
        ("skin", |p| p.skin = 0.0),
    ];
    for (name, spoil) in cases {
        let mut params = pair_params(1e-4, Schedule::temperature(1673.0).unwrap());
        spoil(&mut params);
        let x = vec![DVec3::ZERO, DVec3::new(2.0 * R - 1e-9, 0.0, 0.0)];
        let p = Particles::new(x, vec![DVec3::ZERO; 2], vec![R; 2], 5900.0, 1.0).unwrap();
        match NetworkSolver::new(sintering(), wall_law(), p, Domain::unbounded(), vec![], params) {
            Err(NetworkError::Parameter(e)) => {
                assert_eq!(e.parameter, name);
                let text = e.to_string();
                assert!(text.contains(name) && text.contains("expected"), "{text}");
            }
            other => panic!("{name}: expected a parameter error, got {other:?}"),
        }
    }
    // A box stress needs a periodic box.
    let mut params = pair_params(1e-4, Schedule::temperature(1673.0).unwrap());
    params.box_stress = Some(Schedule::temperature(1.0).unwrap());
    let x = vec![DVec3::ZERO, DVec3::new(2.0 * R - 1e-9, 0.0, 0.0)];
    let p = Particles::new(x, vec![DVec3::ZERO; 2], vec![R; 2], 5900.0, 1.0).unwrap();
    let e = NetworkSolver::new(sintering(), wall_law(), p, Domain::unbounded(), vec![], params).unwrap_err();
    assert!(e.to_string().contains("box_stress periodic axes"), "{e}");
    // A non-finite end time.
    let mut net = pair(
        R,
        R,
        1e-9,
        pair_params(1e-4, Schedule::temperature(1673.0).unwrap()),
    );
    assert!(matches!(
        net.step_until(f64::NAN),
        Err(NetworkError::Parameter(_))
    ));
}

/// The FCC lattice with every sphere moved by up to `jitter` (m) at random: a disordered
/// network, all contacts kept.
fn jittered_fcc(cells: usize, u0: f64, jitter: f64, seed: u64) -> (Particles, Domain) {
    let (p, domain) = fcc(cells, u0);
    let mut rng = sinterdem::reference::SplitMix64::new(seed);
    let x: Vec<DVec3> = p.position.iter().map(|x| *x + rng.vector() * jitter).collect();
    let n = x.len();
    (
        Particles::new(x, vec![DVec3::ZERO; n], vec![R; n], 5900.0, 1.0).unwrap(),
        domain,
    )
}

fn box_params(tolerance: f64, sigma: f64) -> NetworkParams {
    let mut params = pair_params(tolerance, Schedule::temperature(1673.0).unwrap());
    params.box_stress = Some(Schedule::new("box_stress", sigma, sinterdem::schedule::Sign::Any).unwrap());
    params
}

/// 500 spheres (3000 contacts: two chunks of the contact passes) of a disordered lattice, 12
/// steps on 1, 2 and 3 rayon threads: the same bits in positions, velocities, forces, the box
/// and the pair forces.
#[cfg(feature = "parallel")]
#[test]
fn results_do_not_depend_on_the_thread_count() {
    let a0 = 0.1 * R;
    let (p, domain) = jittered_fcc(5, a0 * a0 / (2.0 * R), 0.02 * a0 * a0 / (2.0 * R), 3);
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let mut net = NetworkSolver::new(
                sintering(),
                wall_law(),
                p.clone(),
                domain,
                vec![],
                box_params(1e-3, 0.0),
            )
            .unwrap();
            for _ in 0..12 {
                net.step().unwrap();
            }
            let bits =
                |v: &[DVec3]| -> Vec<[u64; 3]> { v.iter().map(|p| p.to_array().map(f64::to_bits)).collect() };
            (
                bits(&net.particles().position),
                bits(&net.particles().velocity),
                bits(&net.particles().force),
                net.domain().hi().to_array().map(f64::to_bits),
                net.pair_forces().iter().map(|f| f.to_bits()).collect::<Vec<_>>(),
                net.time().to_bits(),
                net.report().linear_iterations,
            )
        })
    };
    let one = run(1);
    assert!(
        one.4.len() > 2048,
        "more than one chunk of contacts: {}",
        one.4.len()
    );
    assert_eq!(one, run(2));
    assert_eq!(one, run(3));
}

/// The regularisations change the results by less than 1e-4: a disordered lattice (32 sites)
/// with a rattler (a sphere of `0.3 R` in an octahedral hole, touching nothing) and one sphere
/// taken out (its 12 neighbours under-coordinated), sintered at 0 Pa until the free pair's
/// neck grows from `0.1 R` to `0.2 R`, with the default drag and smallest overlap, then with
/// each 100 times larger. The rattler stays where it is.
#[test]
fn the_regularisation_changes_results_by_less_than_1e_4() {
    let law = sintering();
    let a0 = 0.1 * R;
    let u0 = a0 * a0 / (2.0 * R);
    let (p, domain) = jittered_fcc(2, u0, 0.02 * u0, 7);
    let d = 2.0 * R - u0;
    let mut x: Vec<DVec3> = p
        .position
        .iter()
        .copied()
        .enumerate()
        .filter(|(k, _)| *k != 5)
        .map(|(_, x)| x)
        .collect();
    let mut r = vec![R; x.len()];
    // An octahedral hole: half a lattice constant from the site at (0.25, 0.25, 0.25) a.
    let hole = DVec3::splat(0.75 * d * 2f64.sqrt());
    x.push(hole);
    r.push(0.3 * R);
    let n = x.len();
    let p = Particles::new(x, vec![DVec3::ZERO; n], r, 5900.0, 1.0).unwrap();
    let kin = Kinematics::new(u0, 0.0, R, R, 1.0, 1.0);
    let exact = ExactNeck::new(&law, &kin, 0.0).unwrap();
    let end = exact.time_at_neck(0.2 * R, &Schedule::temperature(1673.0).unwrap());
    let run = |drag: f64, smallest: f64| {
        let mut params = box_params(1e-4, 0.0);
        params.drag_ratio = drag;
        params.smallest_overlap = smallest;
        let mut net = NetworkSolver::new(sintering(), wall_law(), p.clone(), domain, vec![], params).unwrap();
        net.step_until(end).unwrap();
        // The rattler's place as a fraction of the box (positions scale with the box).
        let rattler = (net.particles().position[n - 1] - net.domain().lo()) / net.domain().period();
        println!(
            "drag {drag:e}, smallest overlap {smallest:e}: {} steps, density {:.6}, mean neck {:.6e} m",
            net.steps(),
            net.relative_density(),
            net.mean_neck_radius()
        );
        (
            net.relative_density(),
            net.mean_neck_radius(),
            rattler,
            net.coordination(),
        )
    };
    let base = run(
        sinterdem::network::DEFAULT_DRAG_RATIO,
        sinterdem::network::DEFAULT_SMALLEST_NECK,
    );
    let dragged = run(
        100.0 * sinterdem::network::DEFAULT_DRAG_RATIO,
        sinterdem::network::DEFAULT_SMALLEST_NECK,
    );
    let floored = run(
        sinterdem::network::DEFAULT_DRAG_RATIO,
        100.0 * sinterdem::network::DEFAULT_SMALLEST_NECK,
    );
    for (name, other) in [("drag x100", dragged), ("smallest overlap x100", floored)] {
        let density = (other.0 / base.0 - 1.0).abs();
        let neck = (other.1 / base.1 - 1.0).abs();
        println!("{name}: relative density changed by {density:.3e}, mean neck by {neck:.3e}");
        assert!(density < 1e-4 && neck < 1e-4, "{name}: {density:e}, {neck:e}");
    }
    let start_density = p.volume() / domain.period().element_product();
    let moved = (base.2 - (hole - domain.lo()) / domain.period()).length();
    println!(
        "densified from {start_density:.4} to {:.4} (coordination {:.3}); the rattler moved {moved:.3e} of the box",
        base.0, base.3
    );
    assert!(base.0 > start_density * 1.01, "it sintered");
    assert!(moved < 1e-12, "the rattler moved {moved:e} of the box");
    assert!(base.3 > 10.0, "coordination {}", base.3);
}

/// The quasi-static solver runs a law without its elastic-rate dashpot
/// (`ContactModel::quasi_static`): a free pair whose sintering law has one
/// (`elastic_damping` a ratio of 0.7, set by the mass) takes the same steps over 10 minutes
/// of sintering to the same positions, bit for bit, as the same law without it.
#[test]
fn the_elastic_rate_dashpot_does_not_enter_the_quasi_static_model() {
    let damped = Sintering::new(SinteringParams {
        elastic_damping: Damping::Ratio(0.7),
        ..*sintering().params()
    })
    .unwrap();
    assert_eq!(damped.quasi_static(), sintering());
    let run = |law: Sintering| {
        let u0 = start_overlap(R, R);
        let x = vec![DVec3::ZERO, DVec3::new(2.0 * R - u0, 0.0, 0.0)];
        let p = Particles::new(x, vec![DVec3::ZERO; 2], vec![R; 2], 5900.0, 1.0).unwrap();
        let params = pair_params(1e-4, Schedule::temperature(1673.0).unwrap());
        let mut net = NetworkSolver::new(law, wall_law(), p, Domain::unbounded(), vec![], params).unwrap();
        net.step_until(600.0).unwrap();
        assert_eq!(net.law().params().elastic_damping, Damping::None);
        (net.time(), net.particles().position.clone(), overlap(&net))
    };
    let (with, without) = (run(damped), run(sintering()));
    assert_eq!(with, without);
    // The neck grew (the runs are not trivially equal).
    assert!(with.2 > 1.5 * start_overlap(R, R), "overlap {:e}", with.2);
}

/// A sphere pushed onto another closes inside a step: the pair enters that step's contact
/// set (`docs/network.md`, *Contacts that close*). Along z: sphere A on a fixed floor, sphere B
/// 1 nm above it, pushed at `v` by a wall moving down; both walls are stiff springs (a
/// Maxwell law of `eta` far beyond the run) that start carrying no force. In the step in which
/// the gap closes the new neck already carries its force, the sintering force pulling the
/// spheres together (about `-F_s(0)`), held by the two wall springs in tension: the pair's
/// force equals the force of the moving wall on B and of the floor on A. (Before this rule
/// the pair carried nothing in the step it closed.)
#[test]
fn a_pair_that_closes_inside_a_step_carries_its_force_in_it() {
    let (u_wall, gap, v) = (1e-9, 1e-9, 1e-9);
    let x = vec![
        DVec3::new(0.0, 0.0, R - u_wall),
        DVec3::new(0.0, 0.0, 3.0 * R - u_wall + gap),
    ];
    let p = Particles::new(x, vec![DVec3::ZERO; 2], vec![R; 2], 5900.0, 1.0).unwrap();
    let area = 4.0 * R * R;
    let walls = vec![
        Wall::new(DVec3::ZERO, DVec3::Z, WallMotion::Fixed, area).unwrap(),
        Wall::new(
            DVec3::new(0.0, 0.0, 4.0 * R - 2.0 * u_wall + gap),
            -DVec3::Z,
            WallMotion::Velocity(v),
            area,
        )
        .unwrap(),
    ];
    let spring = Maxwell::new(MaxwellParams {
        stiffness: Stiffness::Constant(1e6),
        viscosity: 1e30,
        scheme: MaxwellScheme::Exponential,
        elastic_damping: Damping::None,
    })
    .unwrap();
    let mut params = pair_params(1e-4, Schedule::temperature(1673.0).unwrap());
    params.max_step = Some(0.05);
    let mut net = NetworkSolver::new(sintering(), spring, p, Domain::unbounded(), walls, params).unwrap();
    let f_s = {
        let law = sintering();
        law.driving_force(
            0.0,
            law.sintering_radius(&Kinematics::new(0.0, 0.0, R, R, 1.0, 1.0)),
        )
    };
    while overlap(&net) <= 0.0 {
        assert!(net.pair_forces()[0] == 0.0);
        net.step().unwrap();
        assert!(net.time() < 10.0, "the gap did not close");
    }
    let report = |net: &NetworkSolver<Sintering, Maxwell>| {
        let (f, walls) = (net.pair_forces()[0], net.walls());
        println!(
            "t = {:e} s: overlap {:e} m, pair {f:e} N, walls {:e} {:e} N, F_s(0) {f_s:e} N",
            net.time(),
            overlap(net),
            walls[0].force().z,
            walls[1].force().z
        );
        (f, walls[0].force().z, walls[1].force().z)
    };
    // The step in which it closed: the neck carries its force already (the walls' force on
    // the spheres, `-(force on the wall)`, is the pair's: the floor's along -z, the punch's
    // along +z).
    let (f, floor, punch) = report(&net);
    assert!(f < -0.5 * f_s, "pair force {f:e} N");
    assert!((floor / f + 1.0).abs() < 1e-6 && (punch / f - 1.0).abs() < 1e-6);
    for _ in 0..20 {
        net.step().unwrap();
        let (f, floor, punch) = report(&net);
        assert!((floor / f + 1.0).abs() < 1e-6 && (punch / f - 1.0).abs() < 1e-6);
        assert!(net.report().residual < 1e-8);
    }
}

/// A neck pulled apart opens and the pair leaves cleanly (`docs/network.md`, *Contacts that
/// open*). Sphere A on a fixed floor, sphere B under a wall that moves away at `v`; both walls
/// are stiff springs that carry tension (a Maxwell law of `eta` far beyond the run, started
/// carrying no force). The wall's pull grows until the neck, whose viscosity goes as `a^4`,
/// stretches open in finite time at an ever faster rate: the run gets past that opening,
/// then the spheres are apart, carry no force, and the walls carry only the drag.
#[test]
fn a_neck_pulled_apart_opens_and_the_pair_leaves() {
    let (u_wall, v) = (1e-7, 1e-8);
    let u0 = 4.0 * start_overlap(R, R);
    let x = vec![
        DVec3::new(0.0, 0.0, R - u_wall),
        DVec3::new(0.0, 0.0, 3.0 * R - u_wall - u0),
    ];
    let p = Particles::new(x, vec![DVec3::ZERO; 2], vec![R; 2], 5900.0, 1.0).unwrap();
    let area = 4.0 * R * R;
    let walls = vec![
        Wall::new(DVec3::ZERO, DVec3::Z, WallMotion::Fixed, area).unwrap(),
        Wall::new(
            DVec3::new(0.0, 0.0, 4.0 * R - 2.0 * u_wall - u0),
            -DVec3::Z,
            WallMotion::Velocity(-v),
            area,
        )
        .unwrap(),
    ];
    let spring = Maxwell::new(MaxwellParams {
        stiffness: Stiffness::Constant(1e6),
        viscosity: 1e30,
        scheme: MaxwellScheme::Exponential,
        elastic_damping: Damping::None,
    })
    .unwrap();
    let mut params = pair_params(1e-4, Schedule::temperature(1673.0).unwrap());
    params.max_step = Some(0.5);
    let mut net = NetworkSolver::new(sintering(), spring, p, Domain::unbounded(), walls, params).unwrap();
    let mut most_tension = 0.0f64;
    while overlap(&net) > 0.0 {
        net.step().unwrap();
        most_tension = most_tension.min(net.pair_forces()[0]);
        assert!(
            net.steps() < 2000,
            "still touching at t = {:e} s, overlap {:e}",
            net.time(),
            overlap(&net)
        );
    }
    let (t_open, steps) = (net.time(), net.steps());
    println!("opened at t = {t_open:e} s after {steps} steps, most tension {most_tension:e} N");
    // No cascade of short steps at the opening (54 steps measured).
    assert!(steps < 200, "{steps} steps");
    for _ in 0..5 {
        net.step().unwrap();
    }
    assert!(overlap(&net) < 0.0);
    assert_eq!(net.pair_forces()[0], 0.0);
    // What is left on the walls is the drag that moves B with its wall (`drag_ratio` 1e-9 of
    // the contacts' coefficients): 1.3e-8 of the largest tension, measured.
    for w in net.walls() {
        assert!(
            w.force().length() <= 1e-6 * most_tension.abs(),
            "wall force {:?}",
            w.force()
        );
    }
    assert!(most_tension < 0.0);
}

// Step control: the error norm of a packing's step doubling, measured where a contact closes.

/// Three equal spheres, 1 and 2 each sintered to 0 (necks of `0.1 R`) at an angle `theta` at
/// 0, free in an unbounded domain: the growing necks draw 1 and 2 towards 0, and at an angle
/// just above 60 degrees into touch with each other.
fn triangle(theta: f64, tolerance: f64) -> NetworkSolver<Sintering, KelvinVoigt> {
    let a0 = 0.1 * R;
    let d = 2.0 * R - a0 * a0 / (2.0 * R);
    let (c, s) = ((0.5 * theta).cos(), (0.5 * theta).sin());
    let x = vec![
        DVec3::ZERO,
        DVec3::new(d * c, d * s, 0.0),
        DVec3::new(d * c, -d * s, 0.0),
    ];
    let p = Particles::new(x, vec![DVec3::ZERO; 3], vec![R; 3], 5900.0, 1.0).unwrap();
    let params = pair_params(tolerance, Schedule::temperature(1673.0).unwrap());
    NetworkSolver::new(sintering(), wall_law(), p, Domain::unbounded(), vec![], params).unwrap()
}

/// The overlap of spheres 1 and 2 of [`triangle`].
fn closing_overlap(net: &NetworkSolver<Sintering, KelvinVoigt>) -> f64 {
    let p = net.particles();
    2.0 * R - (p.position[2] - p.position[1]).length()
}

/// Runs a [`triangle`] until the free pair's neck reaches `0.4 R`; returns the steps, the
/// step at which 1 and 2 first touch (0 if never), their overlap at the end and the largest
/// residual of the accepted steps.
fn run_triangle(theta: f64, tolerance: f64) -> (u64, u64, f64, f64) {
    let law = sintering();
    let a0 = 0.1 * R;
    let kin = Kinematics::new(a0 * a0 / (2.0 * R), 0.0, R, R, 1.0, 1.0);
    let temperature = Schedule::temperature(1673.0).unwrap();
    let end = ExactNeck::new(&law, &kin, 0.0)
        .unwrap()
        .time_at_neck(0.4 * R, &temperature);
    let mut net = triangle(theta, tolerance);
    let (mut touch, mut residual) = (0, 0.0f64);
    while net.time() < end {
        net.step_toward(end).unwrap();
        if touch == 0 && closing_overlap(&net) > 0.0 {
            touch = net.steps();
        }
        residual = residual.max(net.report().residual);
    }
    (net.steps(), touch, closing_overlap(&net), residual)
}

/// A contact that closes inside a packing costs tens of steps, not hundreds: the error
/// estimate holds a contact's overlap to the tolerance relative to at least the mean overlap
/// (not a hundredth of it), in a root mean square over the contacts. The triangle whose
/// third pair closes takes at most 120 steps more than the one whose third pair stays apart
/// (measured at tolerance `1e-4`: 88 more; 263 more under the largest contact's error with the
/// floor at a hundredth of the mean overlap). The closed neck's overlap at the end is printed
/// against a run at `1e-6`: they differ by some 15 % (under either error norm; not traced:
/// likely a first-order error in the touch, a contact closing inside a step being loaded over
/// the whole step).
#[test]
fn a_contact_closing_in_a_packing_costs_tens_of_steps() {
    // Touch when the free necks' overlap reaches 0.03 R.
    let closing = 2.0 * (1.0f64 / (2.0 - 0.03)).asin();
    let (open_steps, open_touch, open_gap, _) = run_triangle(0.5 * std::f64::consts::PI, 1e-4);
    assert_eq!(open_touch, 0);
    assert!(open_gap < 0.0);
    let (steps, touch, u, residual) = run_triangle(closing, 1e-4);
    let (tight_steps, _, u_tight, _) = run_triangle(closing, 1e-6);
    println!(
        "triangle: {open_steps} steps with the third pair apart, {steps} with it closing at step {touch}; \
         its overlap at the end {u:e} m (tolerance 1e-6: {u_tight:e} m, {tight_steps} steps); \
         largest residual {residual:e}"
    );
    assert!(residual <= 1e-8, "balance {residual:e}");
    assert!(touch > 0 && u > 0.0);
    assert!(steps <= open_steps + 120, "{steps} steps against {open_steps}");
}

// --- Contacts that close by creep, and walls under a servo (the hot-pressing run's stalls) ---

/// The overlap of particles `a` and `b` (negative: the gap).
fn overlap_of<W: ContactModel>(net: &NetworkSolver<Sintering, W>, a: usize, b: usize) -> f64 {
    let p = net.particles();
    p.radius[a] + p.radius[b] - (p.position[b] - p.position[a]).length()
}

/// Three equal spheres: A touching B and C with the neck `0.01 R_s`, B and C apart by `gap`.
/// As the two necks grow, B and C creep towards A and towards each other.
fn vee(gap: f64) -> NetworkSolver<Sintering, KelvinVoigt> {
    let u0 = start_overlap(R, R);
    let d = 2.0 * R - u0;
    let half = ((2.0 * R + gap) / (2.0 * d)).asin();
    let x = vec![
        DVec3::ZERO,
        DVec3::new(d * half.cos(), d * half.sin(), 0.0),
        DVec3::new(d * half.cos(), -d * half.sin(), 0.0),
    ];
    let p = Particles::new(x, vec![DVec3::ZERO; 3], vec![R; 3], 5900.0, 1.0).unwrap();
    let params = pair_params(1e-4, Schedule::temperature(1673.0).unwrap());
    NetworkSolver::new(sintering(), wall_law(), p, Domain::unbounded(), vec![], params).unwrap()
}

/// A pair that creeps shut is brought into touch and closes (`docs/network.md`, *Contacts
/// that close*). Its neck grows from the touch as `(t - t_touch)^(1/3)`, so a step across the
/// touch carries an error that falls only as `dt^(1/3)` and is refused, while the shorter
/// retry ends before the touch: without `close_touching` the gap shrank with the steps
/// without end (the hot-pressing run stalled so at 0.0619174 s, steps of 1e-12 s).
#[test]
fn a_pair_that_creeps_shut_closes_and_the_run_goes_on() {
    let u0 = start_overlap(R, R);
    let mut net = vee(0.5 * u0);
    // The driving force of a neck at its touch, `F_s(0)`: the force scale of the run (the
    // cluster carries no load, so its necks' total forces are 0 in balance).
    let f_s = {
        let law = sintering();
        law.driving_force(
            0.0,
            law.sintering_radius(&Kinematics::new(0.0, 0.0, R, R, 1.0, 1.0)),
        )
    };
    // The largest force left on a sphere (the contacts' sum) over `F_s(0)`.
    let imbalance = |net: &NetworkSolver<Sintering, KelvinVoigt>| {
        let left = net
            .particles()
            .force
            .iter()
            .fold(0.0f64, |m, f| m.max(f.length()));
        left / f_s
    };
    let mut worst = 0.0f64;
    while overlap_of(&net, 1, 2) <= 0.0 {
        net.step().unwrap();
        worst = worst.max(imbalance(&net));
        assert!(
            net.steps() < 3000,
            "B and C still apart by {:e} m at t = {:e} s (step {:e} s)",
            -overlap_of(&net, 1, 2),
            net.time(),
            net.dt()
        );
    }
    let (t_touch, steps_touch, u_touch) = (net.time(), net.steps(), overlap_of(&net, 1, 2));
    while net.time() < 2.0 * t_touch {
        net.step().unwrap();
        worst = worst.max(imbalance(&net));
        assert!(
            net.steps() < steps_touch + 3000,
            "stuck at t = {:e} s",
            net.time()
        );
    }
    println!(
        "touch at t = {t_touch:e} s after {steps_touch} steps; t = {:e} s after {} steps; largest imbalance {worst:e}",
        net.time(),
        net.steps()
    );
    assert!(worst <= 1e-6, "imbalance {worst:e}");
    // The new neck grew: its overlap at twice the touch time against the one at its touch.
    let u_end = overlap_of(&net, 1, 2);
    println!("B-C overlap {u_touch:e} m at the touch, {u_end:e} m at the end");
    assert!(u_end > 10.0 * u_touch.max(0.0) && u_end > 0.0);
}

/// A sphere pressed on a fixed Kelvin-Voigt floor by a servo punch whose pressure ramps up,
/// then held: the quasi-static model has no mass to set the walls' dashpot by, so both wall
/// contacts are springs, and at the end of every step each carries the target pressure times
/// the area, `k_n u = P(t) A`, as the hot-pressing die's walls do.
#[test]
fn a_sphere_pressed_on_a_kelvin_voigt_wall_by_a_servo_carries_the_target_load() {
    let area = 4.0 * R * R;
    let pressure = Schedule::new(
        "pressure",
        ScheduleSpec::Table(vec![(0.0, 1e6), (1e-3, 2e6)]),
        sinterdem::schedule::Sign::NonNegative,
    )
    .unwrap();
    let touch = 1e-9;
    let p = Particles::new(
        vec![DVec3::new(0.0, 0.0, R - touch)],
        vec![DVec3::ZERO],
        vec![R],
        5900.0,
        1.0,
    )
    .unwrap();
    let servo = WallMotion::Servo {
        pressure: pressure.clone(),
        gain: 1e-10,
        max_speed: 1e-3,
    };
    let walls = vec![
        Wall::new(DVec3::ZERO, DVec3::Z, WallMotion::Fixed, area).unwrap(),
        Wall::new(
            DVec3::new(0.0, 0.0, 2.0 * R - 2.0 * touch),
            -DVec3::Z,
            servo,
            area,
        )
        .unwrap(),
    ];
    let params = pair_params(1e-4, Schedule::temperature(1673.0).unwrap());
    let mut net = NetworkSolver::new(sintering(), wall_law(), p, Domain::unbounded(), walls, params).unwrap();
    let mut worst = 0.0f64;
    while net.time() < 2e-3 {
        net.step_until(2e-3).unwrap();
        let target = pressure.value(net.time()) * area;
        for w in net.walls() {
            worst = worst.max((w.force().length() / target - 1.0).abs());
        }
        assert!(
            net.steps() < 200,
            "{} steps to t = {:e} s",
            net.steps(),
            net.time()
        );
    }
    // The floor's overlap is the spring's: `P A / k_n` with the held pressure.
    let k = match wall_law().params().stiffness {
        Stiffness::Constant(k) => k,
        _ => unreachable!("the default stiffness is constant"),
    };
    let u = R - net.particles().position[0].z;
    let want = 2e6 * area / k;
    println!(
        "{} steps, wall forces against P A: {worst:e}; floor overlap {u:e} m against {want:e} m",
        net.steps()
    );
    assert!(worst <= 1e-9, "wall force off P A by {worst:e}");
    assert!(
        (u / want - 1.0).abs() <= 1e-6,
        "overlap {u:e} m, P A / k_n {want:e} m"
    );
}

/// A pair apart by less than what the error control resolves counts as touching: at a step's
/// start it is brought into touch (both spheres moved by half the gap) and its neck starts.
/// Three spheres in a row: A and B sinter (B moves towards A, away from C), and C, a rattler,
/// sits `0.5e-3 tolerance` of the error control's floor (a hundredth of the mean overlap)
/// from B. Without the rule C is never touched (the gap only grows); with it the pair B-C
/// closes at the first step and its neck grows from its touch as a free neck does,
/// `u^3 ~ t` (C is held by that neck alone: its viscous force `eta du/dt`, `eta ~ a^4 ~ u^2`,
/// carries the driving force).
#[test]
fn a_pair_apart_by_less_than_the_resolution_is_brought_into_touch() {
    let u0 = start_overlap(R, R);
    let tolerance = 1e-4;
    let gap = 0.5e-3 * tolerance * 0.01 * u0;
    let x = vec![
        DVec3::ZERO,
        DVec3::new(2.0 * R - u0, 0.0, 0.0),
        DVec3::new(4.0 * R - u0 + gap, 0.0, 0.0),
    ];
    let p = Particles::new(x, vec![DVec3::ZERO; 3], vec![R; 3], 5900.0, 1.0).unwrap();
    let params = pair_params(tolerance, Schedule::temperature(1673.0).unwrap());
    let mut net =
        NetworkSolver::new(sintering(), wall_law(), p, Domain::unbounded(), vec![], params).unwrap();
    let start_gap = -overlap_of(&net, 1, 2);
    assert!(
        start_gap > 0.0 && start_gap < 1e-3 * tolerance * 0.01 * u0,
        "gap {start_gap:e}"
    );
    net.step().unwrap();
    let (u1, t1) = (overlap_of(&net, 1, 2), net.time());
    for _ in 0..20 {
        net.step().unwrap();
    }
    let (u21, t21) = (overlap_of(&net, 1, 2), net.time());
    let free = (t21 / t1).cbrt();
    println!(
        "gap {start_gap:e} m; B-C overlap {u1:e} m after 1 step (t = {t1:e} s), {u21:e} m after 21 \
         (t = {t21:e} s): grown {:.3} times, the free neck's (t21/t1)^(1/3) {free:.3}",
        u21 / u1
    );
    assert!(u1 > 0.0, "B-C overlap {u1:e} m after the first step");
    // Measured: 1.66 against 1.42 (t from 1.0e-7 s to 2.9e-7 s). Before fresh necks limited
    // the Newton update, the first step was refused down to 3.6e-21 s and 21 steps reached
    // 6e-13 s.
    assert!(
        u21 / u1 > free / 1.25 && u21 / u1 < free * 1.25,
        "the neck grew {} times, not as u^3 ~ t ({free})",
        u21 / u1
    );
    assert!(t21 > 1e-7, "21 steps reached t = {t21:e} s");
}

/// A sphere that no contact holds across the neck it closes: B and C of the vee creep shut
/// within steps of at most `1e-9` s, and B can swing about A (a chain of two necks is floppy
/// across them), so along the fresh B-C neck only the drag holds it. That neck starts at its
/// touch carrying the driving force `-F_s(0)` with a tangent of 0 (its viscosity vanishes with
/// the neck), and its force reaches 0 within an overlap that shrinks with the step (where the
/// neck's relaxation time `eta/k_n` reaches the step): the Newton update, set by the drag alone
/// (`F_s(0)/(c_d/dt)`, metres), is limited to where that force reaches 0
/// (`docs/network.md`, *Fresh necks in the Newton update*). Without the limit each try that
/// closed the pair was refused and the step shrank to let it creep: closed at step 14, 28
/// refused tries in 20 steps, the neck at `1.5e-14` m after them (with the limit: step 7, 3
/// refused, `2.1e-11` m).
#[test]
fn a_fresh_neck_on_a_floppy_sphere_closes_within_a_step() {
    let u0 = start_overlap(R, R);
    let mut net = {
        let mut net = vee(1e-4 * u0);
        let mut params = net.params().clone();
        params.initial_step = Some(1e-9);
        params.max_step = Some(1e-9);
        let p = net.particles().clone();
        net = NetworkSolver::new(sintering(), wall_law(), p, Domain::unbounded(), vec![], params).unwrap();
        net
    };
    let mut refused = 0u64;
    let mut closed_at = None;
    for s in 0..20 {
        net.step().unwrap();
        refused += u64::from(net.report().rejected);
        if closed_at.is_none() && overlap_of(&net, 1, 2) > 0.0 {
            closed_at = Some(s);
        }
    }
    let u_bc = overlap_of(&net, 1, 2);
    println!(
        "B-C closed at step {closed_at:?}; overlap {u_bc:e} m after 20 steps, t = {:e} s, {refused} refused",
        net.time()
    );
    assert!(
        closed_at.is_some_and(|s| s <= 8),
        "B-C closed at step {closed_at:?}"
    );
    assert!(refused <= 5, "{refused} refused tries in 20 steps");
    // The neck grew from its touch (measured: 2.1e-11 m; 1.5e-14 m without the limit).
    assert!(u_bc > 1e-12, "B-C overlap {u_bc:e} m");
}
