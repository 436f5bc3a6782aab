//! Verification of the bundled solver, every check with its stated
//! tolerance:
//!
//! 1. a two-sphere contact run through [`Solver`] equals [`sinterdem::pair::dynamic`] (same
//!    law, integrator, fixed step, radii, density) to round-off, step by step;
//! 2. the energy ledger (kinetic + elastic + dissipated - wall work) stays at its initial value
//!    within 1e-6 relative over 1e5 steps of a relaxing, overlapping packing, with fixed and
//!    with moving walls;
//! 3. positions, velocities, states and energies are bit-identical on 1, 2 and 3 rayon threads
//!    for a packing of several force-loop chunks;
//! 4. die compaction: the punch pressure rises with relative density; hot pressing: under a
//!    servo punch at constant pressure the density grows with time, faster at a higher
//!    temperature, at the rate ratio of `D_eff`;
//! 5. a separating pair has its state reset, and a contact state is carried across a
//!    neighbour-list rebuild unchanged (bit-identical to a run without the rebuild).

#[path = "common/lattice.rs"]
mod lattice;
use glam::DVec3;
use lattice::{face_centred, simple_cubic};
use sinterdem::integrate::Integrator;
use sinterdem::material::{Damping, Stiffness};
use sinterdem::neighbour::Domain;
use sinterdem::pair::{DynamicOptions, PairSetup, Sample, dynamic};
use sinterdem::schedule::{Schedule, Sign};
use sinterdem::solver::{Particles, Solver, SolverParams, TimeStep, Wall, WallMotion};
use sinterdem::{
    Blend, ContactModel, KelvinVoigt, KelvinVoigtParams, MaxwellState, Ramp, Sintering, SinteringParams,
};
use std::f64::consts::PI;

// ------------------------------------------------------------------------------------------
// Helpers
// ------------------------------------------------------------------------------------------

/// The clipped (no-tension) Kelvin-Voigt law with a constant spring `k` (N/m).
fn kv(k: f64, damping: Damping) -> KelvinVoigt {
    kv_with(Stiffness::Constant(k), damping)
}

/// The clipped Kelvin-Voigt law with any stiffness.
fn kv_with(stiffness: Stiffness, damping: Damping) -> KelvinVoigt {
    KelvinVoigt::new(KelvinVoigtParams {
        stiffness,
        damping,
        no_tension: true,
    })
    .expect("valid Kelvin-Voigt parameters")
}

/// Solver settings: a fixed step `dt` (s), the given skin (m), no gravity, 293 K.
fn params(integrator: Integrator, dt: f64, skin: f64) -> SolverParams {
    let mut p = SolverParams::default();
    p.integrator = integrator;
    p.time_step = TimeStep::Fixed(dt);
    p.skin = skin;
    p.temperature = Schedule::temperature(293.0).expect("valid temperature");
    p
}

/// Mass in kg of a sphere of radius `r` (m) and density `rho` (kg/m^3), as the crate computes
/// it.
fn sphere_mass(r: f64, rho: f64) -> f64 {
    rho * 4.0 / 3.0 * PI * r * r * r
}

/// The step in s at `omega dt = omega_dt` for a spring `k` (N/m) between two spheres of mass
/// `m` (kg): `omega = sqrt(k/m*)`, `m* = m/2`.
fn step_at(omega_dt: f64, k: f64, m: f64) -> f64 {
    omega_dt / (k / (0.5 * m)).sqrt()
}

/// Spheres of radius `r` (m) and density `rho` (kg/m^3) times `scaling`, at rest at `x`.
fn at_rest(x: Vec<DVec3>, r: f64, rho: f64, scaling: f64) -> Particles {
    let n = x.len();
    Particles::new(x, vec![DVec3::ZERO; n], vec![r; n], rho, scaling).expect("valid particles")
}

/// A die: periodic in x and y over `side` (m), a fixed bottom wall at height `bottom` (m) and
/// a punch at `top` (m) moving as `punch`, both measuring pressure over `side^2`.
fn die(side: f64, bottom: f64, top: f64, punch: WallMotion) -> (Domain, Vec<Wall>) {
    let area = side * side;
    let domain =
        Domain::new(DVec3::ZERO, DVec3::new(side, side, top), [true, true, false]).expect("valid die");
    let walls = vec![
        Wall::new(DVec3::Z * bottom, DVec3::Z, WallMotion::Fixed, area).expect("valid wall"),
        Wall::new(DVec3::Z * top, -DVec3::Z, punch, area).expect("valid punch"),
    ];
    (domain, walls)
}

/// A face-centred die filling for spheres of radius `r` (m): `cells` cells of edge
/// `a = 2 sqrt(2) r gap` (nearest neighbours `2 r gap` apart), the lowest layer at height `r`,
/// sites moved by up to `jitter` (m). Returns the sites, the die's side `2 a` and the height
/// of the top layer plus `r`, m.
fn fcc_die(cells: [usize; 3], r: f64, gap: f64, jitter: f64) -> (Vec<DVec3>, f64, f64) {
    let a = 2.0 * 2f64.sqrt() * r * gap;
    let x = face_centred(cells, a, r, jitter, 3);
    (x, 2.0 * a, (cells[2] as f64 - 0.5) * a + 2.0 * r)
}

/// The bit patterns of a slice of vectors, for bit-for-bit comparisons (`==` on floats would
/// let `0.0 == -0.0` pass).
fn bits(v: &[DVec3]) -> Vec<[u64; 3]> {
    v.iter()
        .map(|p| [p.x.to_bits(), p.y.to_bits(), p.z.to_bits()])
        .collect()
}

/// The solver's index of the particle given as number `id`.
fn index_of<L: ContactModel>(solver: &Solver<L>, id: u32) -> usize {
    solver
        .particles()
        .id
        .iter()
        .position(|&q| q == id)
        .expect("every input particle is in the solver")
}

// ------------------------------------------------------------------------------------------
// 1. The solver against the two-particle dynamic model
// ------------------------------------------------------------------------------------------

/// Round-off tolerance of the solver/pair comparison, in units of `f64::EPSILON` times the
/// round-off scale of the compared quantity.
const PAIR_TOLERANCE: f64 = 4.0;

/// A pair released from an initial overlap `u0` at rest (the pair model's initial condition;
/// the second half of a head-on collision) until well after the clipped contact has ended.
/// Both codes use the same law, integrator, step, radii and density; the solver's pair lies
/// on the x axis of an unbounded domain. 24 cases: a constant spring and Hertz (through R*),
/// radii (1, 0.7) and (1, 0.8) mm, a given dashpot and a damping ratio (through m*), the
/// three integrators. Compared at every step, each in units of its round-off: the overlap in
/// `eps (r_1 + r_2)` (it is computed from positions of that size, so one ulp of a position is
/// about one unit; `u0` itself is 800 times smaller), the force on each particle in
/// `eps k u0`, and the kinetic energy (from the solver's velocities with the pair model's
/// formula) in `eps k u0^2 / 2`. Tolerance 4 units each.
///
/// Measured: 0 (bit-identical) in every case except Hertz with radii (1, 0.8) mm: up to 0.5
/// in overlap (one position ulp), 1.2 in force and 2.9 in kinetic energy there. The cause is
/// the solver's `R* = r_i r_j/(r_i + r_j)`, which differs in the last bit from
/// `Kinematics::new`'s `1/(1/r_i + 1/r_j)` for these radii; computing it as
/// `geometry::effective` does makes all 24 cases bit-identical (checked). Before the pair
/// model evaluated its first force at the overlap its positions hold (instead of the nominal
/// `initial_overlap`), the two differed by 20 units in kinetic energy.
#[test]
fn two_sphere_contact_matches_the_pair_model_to_round_off() {
    let density = 2500.0;
    // A constant spring, and Hertz linearised at 1 um (k about 1e4 N/m, through R*).
    let springs = [
        Stiffness::Constant(1e4),
        Stiffness::Hertz {
            youngs_modulus: 4.4e8,
            poisson_ratio: 0.3,
            reference_overlap: 1e-6,
        },
    ];
    // Not a dyadic number: `cd - (cd - u0)` is not `u0`, so the test sees whether both codes
    // start from the overlap the positions hold.
    let u0 = 1.234e-6;
    let steps = 400;
    let mut report = Vec::new();
    let mut cases = Vec::new();
    for spring in springs {
        for radii in [[1e-3, 0.7e-3], [1e-3, 0.8e-3]] {
            for damping in [Damping::Coefficient(0.02), Damping::Ratio(0.3)] {
                for integrator in Integrator::ALL {
                    cases.push((spring, radii, damping, integrator));
                }
            }
        }
    }
    assert_eq!(cases.len(), 24);
    for (spring, radii, damping, integrator) in cases {
        let law = kv_with(spring, damping);
        let setup = PairSetup {
            radii,
            density,
            initial_overlap: u0,
            temperature: Schedule::temperature(293.0).unwrap(),
            external_force: Schedule::new("external_force", 0.0, Sign::NonNegative).unwrap(),
        };
        let m = setup.masses(1.0);
        let k = law.coefficients(&setup.kinematics(u0, 0.0, m)).0;
        let omega = (k / (1.0 / (1.0 / m[0] + 1.0 / m[1]))).sqrt();
        // omega dt = 0.02: the contact lasts about 150 steps, the rest is free flight.
        let dt = 0.02 / omega;
        let options = DynamicOptions {
            integrator,
            time_step: Some(dt),
            safety_factor: 0.5,
            mass_scaling: 1.0,
            ..DynamicOptions::default()
        };
        let mut samples: Vec<Sample> = Vec::with_capacity(steps + 2);
        dynamic(&setup, &law, &options, (steps as f64 + 0.5) * dt, |s| {
            samples.push(*s);
        })
        .unwrap();
        assert!(samples.len() > steps);

        let cd = radii[0] + radii[1];
        let particles = Particles::new(
            vec![DVec3::ZERO, DVec3::new(cd - u0, 0.0, 0.0)],
            vec![DVec3::ZERO; 2],
            radii.to_vec(),
            density,
            1.0,
        )
        .unwrap();
        let mut solver = Solver::new(
            law,
            particles,
            Domain::unbounded(),
            Vec::new(),
            params(integrator, dt, 0.5 * radii[1]),
        )
        .unwrap();
        // The solver may reorder its particles; `id` maps back to the input order.
        let (a, b) = (index_of(&solver, 0), index_of(&solver, 1));
        let (u_scale, f_scale, e_scale) = (cd, k * u0, 0.5 * k * u0 * u0);
        let mut worst = [0.0f64; 3];
        for (n, s) in samples.iter().enumerate().take(steps + 1).skip(1) {
            solver.step().unwrap();
            assert_eq!(solver.time().to_bits(), s.time.to_bits(), "time at step {n}");
            let p = solver.particles();
            let u = cd - (p.position[b] - p.position[a]).length();
            let v = [p.velocity[a].x, p.velocity[b].x];
            let kinetic = 0.5 * (m[0] * v[0] * v[0] + m[1] * v[1] * v[1]);
            let f = s.force.total;
            worst[0] = worst[0].max((u - s.overlap).abs() / u_scale);
            worst[1] = worst[1]
                .max((p.force[b].x - f).abs() / f_scale)
                .max((p.force[a].x + f).abs() / f_scale);
            worst[2] = worst[2].max((kinetic - s.kinetic_energy).abs() / e_scale);
            // Still a head-on problem: nothing off the axis.
            assert_eq!(p.position[b].y, 0.0);
            assert_eq!(p.velocity[b].z, 0.0);
        }
        // The contact has ended and the particles fly apart.
        let last = &samples[steps];
        assert!(last.overlap < 0.0 && last.force.total == 0.0);
        assert_eq!(solver.stats().contacts, 0);
        let units = worst.map(|w| w / f64::EPSILON);
        report.push(format!(
            "{spring:?} radii {radii:?} {damping:?} {}: overlap {:.1}, force {:.1}, kinetic {:.1} units",
            integrator.name(),
            units[0],
            units[1],
            units[2]
        ));
        assert!(
            units.iter().all(|&w| w <= PAIR_TOLERANCE),
            "solver and pair model differ beyond {PAIR_TOLERANCE} units: {}",
            report.last().unwrap()
        );
    }
    println!(
        "solver vs pair model, largest differences:\n  {}",
        report.join("\n  ")
    );
}

// ------------------------------------------------------------------------------------------
// 2. Energy balance
// ------------------------------------------------------------------------------------------

/// Largest relative drift of the energy balance allowed over the run.
const ENERGY_TOLERANCE: f64 = 1e-6;

/// What an energy run measured.
struct EnergyRun {
    /// Largest `|balance(t) - balance(0)| / balance(0)` over all steps.
    worst: f64,
    /// The ledger at the start and at the end.
    start: sinterdem::solver::Energy,
    end: sinterdem::solver::Energy,
    /// Neighbour-list builds.
    builds: u64,
    /// `|ledger elastic - elastic recomputed from the positions| / balance(0)` at the end.
    elastic_check: f64,
}

/// 27 spheres (r = 1 mm, 2500 kg/m^3) on a jittered simple-cubic lattice 1 % closer than
/// touching, so every neighbour pair overlaps by about 20 um; clipped Kelvin-Voigt with
/// `k = 1e4 N/m`, damping ratio 0.3, predicted Verlet with `omega dt = 5e-4`
/// (`omega = sqrt(k/m*)`, `m* = m/2`), 1e5 steps. The lattice is unstable without friction:
/// it collapses into a dense granular gas whose contacts open and close, which the ledger
/// must follow. Either fully periodic, or periodic in x and y between two z walls, the top one
/// moving inwards at constant speed (0.1 r over the run) and doing work.
fn energy_run(moving_wall: bool) -> EnergyRun {
    let (r, rho, k) = (1e-3, 2500.0, 1e4);
    let dt = step_at(5e-4, k, sphere_mass(r, rho));
    let steps = 100_000;
    let spacing = 0.99 * 2.0 * r;
    let x = simple_cubic([3, 3, 3], spacing, 0.01 * r, 7);
    let side = 3.0 * spacing;
    let (domain, walls) = if moving_wall {
        let speed = 0.1 * r / (steps as f64 * dt);
        die(side, 0.005 * r, side - 0.005 * r, WallMotion::Velocity(speed))
    } else {
        (
            Domain::periodic_box(DVec3::ZERO, DVec3::splat(side)).unwrap(),
            Vec::new(),
        )
    };
    let n = x.len();
    let mut solver = Solver::new(
        kv(k, Damping::Ratio(0.3)),
        at_rest(x, r, rho, 1.0),
        domain,
        walls,
        params(Integrator::PredictedVerlet, dt, 0.1 * r),
    )
    .unwrap();
    let start = solver.energy();
    let reference = start.balance();
    let mut worst = 0.0f64;
    for _ in 0..steps {
        solver.step().unwrap();
        worst = worst.max((solver.energy().balance() - reference).abs() / reference);
    }
    // The ledger's elastic energy against 1/2 k u^2 summed over every contact found afresh.
    let p = solver.particles();
    let mut elastic = 0.0;
    for i in 0..n {
        for j in i + 1..n {
            let (d, _) = solver
                .domain()
                .minimum_image(p.position[i], p.position[j])
                .unwrap();
            let u = 2.0 * r - d.length();
            if u > 0.0 {
                elastic += 0.5 * k * u * u;
            }
        }
        for w in solver.walls() {
            let u = r - (p.position[i] - w.point).dot(w.normal);
            if u > 0.0 {
                elastic += 0.5 * k * u * u;
            }
        }
    }
    let end = solver.energy();
    EnergyRun {
        worst,
        start,
        end,
        builds: solver.neighbour_list().builds(),
        elastic_check: (end.elastic - elastic).abs() / reference,
    }
}

fn check_energy_run(run: &EnergyRun, label: &str) {
    let e0 = run.start.balance();
    println!(
        "energy balance, {label}: worst drift {:.3e} (tolerance {ENERGY_TOLERANCE:.0e}); at the \
         end kinetic {:.3}, elastic {:.2e}, dissipated {:.3}, wall work {:.3} of E0; {} list \
         builds; elastic recomputed {:.1e}",
        run.worst,
        run.end.kinetic / e0,
        run.end.elastic / e0,
        run.end.dissipated / e0,
        run.end.wall_work / e0,
        run.builds,
        run.elastic_check
    );
    // The start is all elastic: the packing starts at rest.
    assert_eq!(run.start.kinetic, 0.0);
    assert_eq!(run.start.elastic, e0);
    // The ledger terms that must balance are not trivial: most of the energy went into the
    // dashpots, contacts opened and closed (the gas needed list rebuilds).
    assert!(
        run.end.dissipated > 0.5 * e0,
        "dissipated {:e}",
        run.end.dissipated
    );
    assert!(run.builds > 5, "only {} list builds", run.builds);
    assert!(
        run.elastic_check < 1e-12,
        "elastic energy off by {:e}",
        run.elastic_check
    );
    assert!(
        run.worst < ENERGY_TOLERANCE,
        "{label}: energy balance drifted by {:e} relative",
        run.worst
    );
}

/// Fully periodic relaxation: kinetic + elastic + dissipated stays at the initial elastic
/// energy. Measured drift 8.7e-8 at `omega dt = 5e-4`; it scales as `(omega dt)^2` (8.1e-6,
/// 2.0e-6, 4.6e-7 at 4e-3, 2e-3, 1e-3 over 1e5 steps): integrator error, not a ledger term
/// missing. The trapezoidal dissipation sum matches the half kicks of the Verlet schemes, so
/// contact onsets inside a step (the dashpot force jumps) do not add a first-order error.
#[test]
fn energy_balance_of_a_periodic_relaxation() {
    let run = energy_run(false);
    assert_eq!(run.end.wall_work, 0.0);
    check_energy_run(&run, "periodic box");
}

/// With a punch moving at constant speed: kinetic + elastic + dissipated - wall work stays at
/// the initial value; the wall work is a sizeable part of the ledger.
#[test]
fn energy_balance_with_a_moving_wall() {
    let run = energy_run(true);
    let e0 = run.start.balance();
    assert!(run.end.wall_work > 0.05 * e0, "wall work {:e}", run.end.wall_work);
    check_energy_run(&run, "moving wall");
}

// ------------------------------------------------------------------------------------------
// 3. Thread-count independence
// ------------------------------------------------------------------------------------------

/// Everything a run leaves behind, as bits.
#[cfg(feature = "parallel")]
#[derive(Debug, PartialEq)]
struct Fingerprint {
    position: Vec<[u64; 3]>,
    velocity: Vec<[u64; 3]>,
    force: Vec<[u64; 3]>,
    energy: [u64; 5],
    dt: u64,
    time: u64,
    contacts: usize,
    builds: u64,
}

#[cfg(feature = "parallel")]
fn fingerprint<L: ContactModel>(s: &Solver<L>) -> Fingerprint {
    let e = s.energy();
    Fingerprint {
        position: bits(&s.particles().position),
        velocity: bits(&s.particles().velocity),
        force: bits(&s.particles().force),
        energy: [e.kinetic, e.elastic, e.potential, e.dissipated, e.wall_work].map(f64::to_bits),
        dt: s.dt().to_bits(),
        time: s.time().to_bits(),
        contacts: s.stats().contacts,
        builds: s.neighbour_list().builds(),
    }
}

/// The Kelvin-Voigt-to-sintering blend of the thread-count tests: clipped Kelvin-Voigt at
/// `k_n = 1e4` N/m and damping ratio 0.3 into the sintering law at `time_scale = 1e12`, over a
/// time ramp from `10 dt` to `30 dt`.
#[cfg(feature = "parallel")]
fn fast_blend(dt: f64) -> Blend<KelvinVoigt, Sintering> {
    Blend::new(
        kv(1e4, Damping::Ratio(0.3)),
        Sintering::new(SinteringParams {
            time_scale: 1e12,
            ..SinteringParams::default()
        })
        .unwrap(),
        Ramp::Time {
            start: 10.0 * dt,
            duration: 20.0 * dt,
        },
    )
    .unwrap()
}

/// The packing of the thread-count tests: 4913 spheres of radius `r = 1e-3` m on a jittered
/// simple-cubic lattice 0.5 % closer than touching in a periodic box, random velocities of up
/// to 0.5 m/s so that the list is rebuilt during a run. Returns `r`, the particles, the box.
#[cfg(feature = "parallel")]
fn moving_packing() -> (f64, Particles, Domain) {
    let (r, rho) = (1e-3, 2500.0);
    let n = [17, 17, 17];
    let spacing = 0.995 * 2.0 * r;
    let x = simple_cubic(n, spacing, 0.01 * r, 11);
    let mut rng = sinterdem::reference::SplitMix64::new(5);
    let v: Vec<DVec3> = x.iter().map(|_| rng.vector() * 0.5).collect();
    let side = DVec3::new(n[0] as f64, n[1] as f64, n[2] as f64) * spacing;
    let domain = Domain::periodic_box(DVec3::ZERO, side).unwrap();
    let radii = vec![r; x.len()];
    let particles = Particles::new(x, v, radii, rho, 1.0).unwrap();
    (r, particles, domain)
}

/// 4913 spheres on a jittered simple-cubic lattice 0.5 % closer than touching in a periodic
/// box (14739 listed pairs; five blocks of `CHUNK` = 1024 particles, so that many pairs cross
/// from one block to the next), random velocities of up to
/// 0.5 m/s so that the list is rebuilt during the run. Run 60 steps on rayon pools of 1, 2 and
/// 3 threads: with clipped Kelvin-Voigt and the automatic time step (the minimum over the
/// contacts, reduced across chunks), and with the Kelvin-Voigt-to-sintering blend (per-contact
/// states). Tolerance: none, every bit of positions, velocities, forces, energies, time step
/// and states must agree.
#[cfg(feature = "parallel")]
#[test]
fn results_do_not_depend_on_the_thread_count() {
    use sinterdem::solver::CHUNK;
    let (r, particles, domain) = moving_packing();
    let steps = 60;

    let compaction = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let mut p = params(Integrator::PredictedVerlet, 1.0, 0.1 * r);
            p.time_step = TimeStep::Auto {
                safety: 0.2,
                max: 1.0,
            };
            let law = kv(1e4, Damping::Ratio(0.3));
            let mut s = Solver::new(law, particles.clone(), domain, Vec::new(), p).unwrap();
            let pairs = s.neighbour_list().pairs().len();
            for _ in 0..steps {
                s.step().unwrap();
            }
            (fingerprint(&s), pairs)
        })
    };
    let sintering = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let dt = 5e-6;
            let mut p = params(Integrator::PredictedVerlet, dt, 0.1 * r);
            p.temperature = Schedule::temperature(1673.0).unwrap();
            let law = fast_blend(dt);
            let mut s = Solver::new(law, particles.clone(), domain, Vec::new(), p).unwrap();
            for _ in 0..steps {
                s.step().unwrap();
            }
            let states: Vec<_> = s.states().to_vec();
            (fingerprint(&s), states)
        })
    };

    let (one, pairs) = compaction(1);
    assert!(
        particles.len() > 3 * CHUNK,
        "{} particles: want more than three blocks",
        particles.len()
    );
    assert!(
        one.builds >= 2,
        "the run must rebuild the list ({} builds)",
        one.builds
    );
    assert!(one.contacts > 3 * CHUNK, "{} contacts", one.contacts);
    for threads in [2, 3] {
        assert!(
            one == compaction(threads).0,
            "Kelvin-Voigt run differs on {threads} threads"
        );
    }
    let (one, states) = sintering(1);
    assert!(one.builds >= 2);
    assert!(
        states.iter().filter(|s| s.active).count() > 3 * CHUNK,
        "the sintering law must be active on most contacts"
    );
    for threads in [2, 3] {
        let (f, s) = sintering(threads);
        assert!(one == f, "blend run differs on {threads} threads");
        // Each state field bit for bit.
        let key = |s: &[sinterdem::BlendState<(), MaxwellState>]| -> Vec<(u64, u64, bool)> {
            s.iter()
                .map(|s| {
                    (
                        s.second.force.to_bits(),
                        s.second.viscous_displacement.to_bits(),
                        s.active,
                    )
                })
                .collect()
        };
        assert!(
            key(&states) == key(&s),
            "blend states differ on {threads} threads"
        );
    }
    println!(
        "thread count: {} particles ({} blocks of {CHUNK}), {} pairs, 1/2/3 threads \
         bit-identical",
        particles.len(),
        particles.len().div_ceil(CHUNK),
        pairs
    );
}

/// `energy_books = false` changes nothing but the books: the 4913-sphere packing of the
/// thread-count test, 60 steps with rebuilds, with clipped Kelvin-Voigt and the automatic
/// step (the critical step is still reduced) and with the Kelvin-Voigt-to-sintering blend
/// (states, driving forces), on 1 and 2 threads: positions, velocities, forces, time step,
/// contact count and builds bit for bit as with the books, the kinetic energy too; the books
/// not kept read NaN. Tolerance: none.
#[cfg(feature = "parallel")]
#[test]
fn a_run_without_the_books_follows_the_same_bits() {
    let (r, particles, domain) = moving_packing();
    fn run<L: ContactModel>(
        law: L,
        p: SolverParams,
        particles: Particles,
        domain: Domain,
        threads: usize,
    ) -> Solver<L> {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let mut s = Solver::new(law, particles, domain, Vec::new(), p).unwrap();
            for _ in 0..60 {
                s.step().unwrap();
            }
            s
        })
    }
    let same = |a: &Fingerprint, b: &Fingerprint| {
        (
            &a.position,
            &a.velocity,
            &a.force,
            a.dt,
            a.time,
            a.contacts,
            a.builds,
            a.energy[0],
        ) == (
            &b.position,
            &b.velocity,
            &b.force,
            b.dt,
            b.time,
            b.contacts,
            b.builds,
            b.energy[0],
        )
    };
    let mut auto = params(Integrator::PredictedVerlet, 1.0, 0.1 * r);
    auto.time_step = TimeStep::Auto {
        safety: 0.2,
        max: 1.0,
    };
    let dt = 5e-6;
    let mut hot = params(Integrator::PredictedVerlet, dt, 0.1 * r);
    hot.temperature = Schedule::temperature(1673.0).unwrap();
    let blend = fast_blend(dt);
    let without = |mut p: SolverParams| {
        p.energy_books = false;
        p.energy_drift_limit = None;
        p
    };
    let kv_law = kv(1e4, Damping::Ratio(0.3));
    let with = run(kv_law, auto.clone(), particles.clone(), domain, 1);
    let reference = fingerprint(&with);
    assert!(reference.builds >= 2 && with.stats().elastic > 0.0);
    for threads in [1, 2] {
        let s = run(kv_law, without(auto.clone()), particles.clone(), domain, threads);
        assert!(
            same(&reference, &fingerprint(&s)),
            "Kelvin-Voigt without books, {threads} threads"
        );
        let e = s.energy();
        assert!(e.elastic.is_nan() && e.dissipated.is_nan() && e.wall_work.is_nan());
        assert!(s.stats().virial.is_nan() && s.mean_stress().is_nan());
    }
    let with = run(blend, hot.clone(), particles.clone(), domain, 1);
    let reference = fingerprint(&with);
    for threads in [1, 2] {
        let s = run(blend, without(hot.clone()), particles.clone(), domain, threads);
        assert!(
            same(&reference, &fingerprint(&s)),
            "blend without books, {threads} threads"
        );
        assert!(
            with.states() == s.states(),
            "blend states without books, {threads} threads"
        );
        assert!(s.energy().driving_work.is_nan() && s.mean_neck_radius().is_nan());
    }
}

/// `run_steps` fuses each step's closing kick with the next step's opening kick and drift
/// (without the books, at a fixed step): the 4913-sphere packing of the thread-count test
/// (five blocks, rebuilds during the run), 60 steps of clipped Kelvin-Voigt under predicted
/// and velocity Verlet and of the Kelvin-Voigt-to-sintering blend, on 1 and 2 threads, ends
/// with every bit of positions, velocities, forces, time, contacts, builds and states as 60
/// calls of `step`. Tolerance: none.
#[cfg(feature = "parallel")]
#[test]
fn run_steps_fuses_the_kicks_and_keeps_the_bits() {
    let (r, particles, domain) = moving_packing();
    let dt = 5e-6;
    let steps = 60;
    fn both<L: ContactModel + Clone>(
        law: L,
        p: SolverParams,
        particles: &Particles,
        domain: Domain,
        threads: usize,
        steps: u64,
    ) -> (Solver<L>, Solver<L>) {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let mut fused =
                Solver::new(law.clone(), particles.clone(), domain, Vec::new(), p.clone()).unwrap();
            let mut stepped = Solver::new(law, particles.clone(), domain, Vec::new(), p).unwrap();
            fused.run_steps(steps).unwrap();
            for _ in 0..steps {
                stepped.step().unwrap();
            }
            (fused, stepped)
        })
    }
    let without = |integrator: Integrator| {
        let mut p = params(integrator, dt, 0.1 * r);
        p.energy_books = false;
        p.energy_drift_limit = None;
        p.temperature = Schedule::temperature(1673.0).unwrap();
        p
    };
    let blend = fast_blend(dt);
    for threads in [1, 2] {
        for integrator in [Integrator::PredictedVerlet, Integrator::VelocityVerlet] {
            let law = kv(1e4, Damping::Ratio(0.3));
            let (fused, stepped) = both(law, without(integrator), &particles, domain, threads, steps);
            let f = fingerprint(&stepped);
            assert!(
                f.builds >= 2 && f.contacts > 1000,
                "{} builds, {} contacts",
                f.builds,
                f.contacts
            );
            assert!(
                fingerprint(&fused) == f,
                "Kelvin-Voigt, {integrator:?}, {threads} threads"
            );
        }
        let (fused, stepped) = both(
            blend,
            without(Integrator::PredictedVerlet),
            &particles,
            domain,
            threads,
            steps,
        );
        assert!(
            fingerprint(&fused) == fingerprint(&stepped),
            "blend, {threads} threads"
        );
        assert!(
            fused.states() == stepped.states(),
            "blend states, {threads} threads"
        );
        assert!(fused.states().iter().filter(|s| s.active).count() > 1000);
    }
}

/// The books cannot be switched off under a drift check or a box servo, which read them.
#[test]
fn the_books_are_refused_off_where_they_are_read() {
    let r = 1e-3;
    let x = vec![DVec3::ZERO, DVec3::new(2.1 * r, 0.0, 0.0)];
    let particles = Particles::new(x, vec![DVec3::ZERO; 2], vec![r; 2], 2500.0, 1.0).unwrap();
    let domain = Domain::periodic_box(DVec3::splat(-4.0 * r), DVec3::splat(4.0 * r)).unwrap();
    let mut p = params(Integrator::VelocityVerlet, 1e-6, 1e-4);
    p.energy_books = false;
    let refused =
        |p: SolverParams| match Solver::new(kv(1e4, Damping::None), particles.clone(), domain, Vec::new(), p)
        {
            Err(sinterdem::solver::SolverError::Parameter(e)) => e.parameter,
            other => panic!("expected a parameter error, got {other:?}"),
        };
    // The default drift check is on.
    assert_eq!(refused(p.clone()), "energy_books");
    p.energy_drift_limit = None;
    let mut servo = p.clone();
    servo.box_control = Some(sinterdem::solver::BoxServo {
        stress: Schedule::new("stress", 1e3, sinterdem::schedule::Sign::Any).unwrap(),
        gain: 1e-3,
        max_strain_per_step: 1e-5,
    });
    assert_eq!(refused(servo), "energy_books");
    assert!(Solver::new(kv(1e4, Damping::None), particles.clone(), domain, Vec::new(), p).is_ok());
}

// ------------------------------------------------------------------------------------------
// 4. Die compaction and hot pressing
// ------------------------------------------------------------------------------------------

/// Die compaction with Kelvin-Voigt (k = 1e4 N/m, damping ratio 0.7, r = 1 mm): 80 spheres
/// on a jittered face-centred-cubic lattice (2 x 2 x 5 cells, 0.5 % wider than touching,
/// jitter 0.02 r), periodic in x and y, between a fixed bottom wall and a punch moving down at
/// constant speed (3 % of the height in 6000 steps, `omega dt = 0.3`).
///
/// Sampling: the punch pressure of every step is averaged over relative-density bins of
/// width 0.0025 (about 700 steps, some 30 contact periods, each). From the first bin whose
/// mean exceeds 5 % of the largest bin mean (the packing carries load; before it, isolated
/// jitter contacts give a few spikes), every following complete bin must have a larger mean
/// than the one before, with no margin (measured increments 1.4-1.5 in units of
/// `k (0.01 r) / (2 r)^2` per bin, against bin means of 1-8 such units), and the bottom wall
/// must carry the same mean pressure within 1 % (force balance, quasi-static).
///
/// A frictionless random packing of this size does not pass this check: measured from a
/// 4 x 4 x 8 jittered simple-cubic start (which buckles into a disordered packing), after
/// jamming rearrangements drop the bin pressure by up to a factor 6 in two of four seeds, so
/// the monotonic law is checked on a crystal that does not rearrange at these strains.
#[test]
fn die_compaction_pressure_rises_with_density() {
    let (r, rho, k) = (1e-3, 2500.0, 1e4);
    let dt = step_at(0.3, k, sphere_mass(r, rho));
    let steps = 6000;
    let (x, side, height) = fcc_die([2, 2, 5], r, 1.005, 0.02 * r);
    let speed = 0.03 * height / (steps as f64 * dt);
    let (domain, walls) = die(side, 0.0, height, WallMotion::Velocity(speed));
    let mut solver = Solver::new(
        kv(k, Damping::Ratio(0.7)),
        at_rest(x, r, rho, 1.0),
        domain,
        walls,
        params(Integrator::PredictedVerlet, dt, 0.2 * r),
    )
    .unwrap();
    let unit = k * 0.01 * r / (4.0 * r * r);
    let width = 0.0025;
    // (bin index, sum of punch pressures, sum of bottom pressures, samples)
    let mut bins: Vec<(i64, f64, f64, usize)> = Vec::new();
    let mut density = solver.relative_density();
    for _ in 0..steps {
        solver.step().unwrap();
        let now = solver.relative_density();
        assert!(now > density, "the punch must compact at every step");
        density = now;
        let b = (now / width).floor() as i64;
        if bins.last().is_none_or(|l| l.0 != b) {
            bins.push((b, 0.0, 0.0, 0));
        }
        let last = bins.last_mut().unwrap();
        last.1 += solver.walls()[1].pressure() / unit;
        last.2 += solver.walls()[0].pressure() / unit;
        last.3 += 1;
    }
    // The first and the last bin are partial.
    let means: Vec<(f64, f64, f64)> = bins[1..bins.len() - 1]
        .iter()
        .map(|&(b, top, bottom, count)| (b as f64 * width, top / count as f64, bottom / count as f64))
        .collect();
    let largest = means.iter().map(|m| m.1).fold(0.0, f64::max);
    let onset = means
        .iter()
        .position(|m| m.1 > 0.05 * largest)
        .expect("the punch must load the packing");
    let loaded = &means[onset..];
    println!(
        "die compaction, punch pressure in k (0.01 r)/(2r)^2 against relative density: {}",
        loaded
            .iter()
            .map(|m| format!("{:.4}: {:.3}", m.0, m.1))
            .collect::<Vec<_>>()
            .join(", ")
    );
    assert!(loaded.len() >= 5, "only {} loaded bins", loaded.len());
    for w in loaded.windows(2) {
        assert!(
            w[1].1 > w[0].1,
            "pressure fell from {:.4} to {:.4} between densities {:.4} and {:.4}",
            w[0].1,
            w[1].1,
            w[0].0,
            w[1].0
        );
    }
    for m in loaded {
        assert!(
            (m.1 - m.2).abs() <= 0.01 * m.1,
            "punch {:.4} and bottom {:.4} disagree at density {:.4}",
            m.1,
            m.2,
            m.0
        );
    }
}

/// What a hot-pressing run measured.
struct HotPress {
    /// `(time s, relative density)` after every step.
    series: Vec<(f64, f64)>,
    /// Time the sintering ramp ends, s.
    ramp_end: f64,
    /// Largest `|P_punch/P_target - 1|` and kinetic/elastic ratio from `ramp_end + 600 dt` on.
    pressure_error: f64,
    kinetic_ratio: f64,
    /// `D_eff` at the run's temperature.
    diffusivity: f64,
}

/// Hot pressing with `Blend<KelvinVoigt, Sintering>`: 64 spheres (r = 10 um, 5900 kg/m^3,
/// mass scaling 1e6) on a jittered face-centred-cubic lattice (2 x 2 x 4 cells, just apart),
/// periodic in x and y, between a fixed bottom wall and a servo punch holding 5 MPa. Both laws
/// with `k_n = 1e5 N/m`; Kelvin-Voigt damping ratio 0.3, sintering with docs/model.md §7 values,
/// an elastic-rate damping ratio 0.05 and `time_scale = 1e3`. The punch first compacts with
/// Kelvin-Voigt alone; the ramp into sintering runs from step 1200 to step 1800; 6000 steps
/// of `omega dt = 0.2`.
///
/// The servo gain is `0.5 A/(N c_n)`, N the punch contacts, `c_n` the Kelvin-Voigt dashpot:
/// the massless servo reads a pressure that contains the dashpot force, which follows the
/// servo's own speed. Measured: at `1.0 A/(N c_n)` the punch pressure alternates between 0
/// and twice the target every step during the Kelvin-Voigt stage (the bottom wall sees the
/// mean); at 0.5 it settles.
fn hot_press(temperature: f64) -> HotPress {
    let (r, rho, scaling, k) = (10e-6, 5900.0, 1e6, 1e5);
    let m = scaling * sphere_mass(r, rho);
    let dt = step_at(0.2, k, m);
    let steps = 6000;
    let cells = [2, 2, 4];
    let (x, side, height) = fcc_die(cells, r, 1.0002, 0.01 * r);
    let area = side * side;
    let target = 5e6;
    let xi_kv = 0.3;
    let sintering = Sintering::new(SinteringParams {
        stiffness: Stiffness::Constant(k),
        elastic_damping: Damping::Ratio(0.05),
        time_scale: 1e3,
        ..SinteringParams::default()
    })
    .unwrap();
    let diffusivity = sintering.diffusivity(temperature);
    let ramp_start = 1200.0 * dt;
    let ramp_end = 1800.0 * dt;
    let law = Blend::new(
        kv(k, Damping::Ratio(xi_kv)),
        sintering,
        Ramp::Time {
            start: ramp_start,
            duration: ramp_end - ramp_start,
        },
    )
    .unwrap();
    let punch_contacts = 2.0 * (cells[0] * cells[1]) as f64;
    let c_wall = 2.0 * xi_kv * (m * k).sqrt();
    let gain = 0.5 * area / (punch_contacts * c_wall);
    let servo = WallMotion::Servo {
        pressure: Schedule::new("pressure", target, Sign::Any).unwrap(),
        gain,
        max_speed: 1e-3 * r / dt,
    };
    let (domain, walls) = die(side, 0.0, height, servo);
    let mut p = params(Integrator::PredictedVerlet, dt, 0.05 * r);
    p.temperature = Schedule::temperature(temperature).unwrap();
    let mut solver = Solver::new(law, at_rest(x, r, rho, scaling), domain, walls, p).unwrap();
    let mut series = Vec::with_capacity(steps);
    let (mut pressure_error, mut kinetic_ratio) = (0.0f64, 0.0f64);
    for _ in 0..steps {
        solver.step().unwrap();
        series.push((solver.time(), solver.relative_density()));
        if solver.time() > ramp_end + 600.0 * dt {
            let e = solver.energy();
            pressure_error = pressure_error.max((solver.walls()[1].pressure() / target - 1.0).abs());
            kinetic_ratio = kinetic_ratio.max(e.kinetic / e.elastic);
        }
    }
    assert!(
        solver.states().iter().filter(|s| s.active).count() >= solver.stats().contacts,
        "every contact must have gone over to sintering"
    );
    HotPress {
        series,
        ramp_end,
        pressure_error,
        kinetic_ratio,
        diffusivity,
    }
}

/// Densification rate `d rho/dt` (1/s) where the run first reaches `density`, by a centred
/// difference over +-100 steps.
fn rate_at(run: &HotPress, density: f64) -> f64 {
    let i = run
        .series
        .iter()
        .position(|p| p.1 >= density)
        .expect("the run reaches the density");
    let (a, b) = (run.series[i - 100], run.series[i + 100]);
    (b.1 - a.1) / (b.0 - a.0)
}

/// Hot pressing at 1673 K and 1773 K. Checked, after the ramp into sintering:
/// - from 600 steps after the ramp on, the servo holds the punch at 5 MPa within 15 %
///   (measured: at most 8.6 % low at 1673 K, 11.7 % at 1773 K, right after the ramp, the lag
///   shrinking as the creep slows: a proportional servo lags a creeping packing), and the run
///   is quasi-static (kinetic/elastic below 0.01, measured at most 0.002 and 0.004);
/// - the relative density grows with time: sampled every 300 steps, strictly increasing;
/// - the hotter run is denser at every sample, and at equal densities (0.7085 and 0.7090) its
///   densification rate is `D_eff(1773 K)/D_eff(1673 K)` = 2.12 within 10 % (measured 2.08):
///   in the quasi-static limit time enters only through `D_eff t` (docs/model.md §5).
#[test]
fn hot_pressing_densifies_faster_when_hotter() {
    let cold = hot_press(1673.0);
    let hot = hot_press(1773.0);
    for (run, label) in [(&cold, "1673 K"), (&hot, "1773 K")] {
        assert!(
            run.pressure_error < 0.15,
            "{label}: punch pressure off target by {:.3}",
            run.pressure_error
        );
        assert!(
            run.kinetic_ratio < 0.01,
            "{label}: kinetic/elastic {:.3}",
            run.kinetic_ratio
        );
        let from = run.series.iter().position(|p| p.0 > run.ramp_end).unwrap();
        let samples: Vec<f64> = run.series[from..].iter().step_by(300).map(|p| p.1).collect();
        assert!(samples.len() >= 10);
        for w in samples.windows(2) {
            assert!(w[1] > w[0], "{label}: density fell from {} to {}", w[0], w[1]);
        }
    }
    let from = cold.series.iter().position(|p| p.0 > cold.ramp_end).unwrap();
    for (i, (c, h)) in cold.series.iter().zip(&hot.series).enumerate().skip(from) {
        assert!(h.1 > c.1, "step {i}: hot {} not denser than cold {}", h.1, c.1);
    }
    let expected = hot.diffusivity / cold.diffusivity;
    let mut measured = Vec::new();
    for density in [0.7085, 0.7090] {
        let ratio = rate_at(&hot, density) / rate_at(&cold, density);
        measured.push(ratio);
        assert!(
            (ratio / expected - 1.0).abs() < 0.1,
            "rate ratio {ratio:.3} at density {density} against D_eff ratio {expected:.3}"
        );
    }
    let end = |run: &HotPress| run.series.last().unwrap().1;
    println!(
        "hot pressing: density at the end {:.5} (1673 K), {:.5} (1773 K); rate ratio at equal \
         density {:.3?} against D_eff ratio {expected:.3}; pressure within {:.3}/{:.3}, \
         kinetic/elastic below {:.3}/{:.3}",
        end(&cold),
        end(&hot),
        measured,
        cold.pressure_error,
        hot.pressure_error,
        cold.kinetic_ratio,
        hot.kinetic_ratio
    );
}

// ------------------------------------------------------------------------------------------
// 5. Separation and neighbour-list rebuilds
// ------------------------------------------------------------------------------------------

/// The sintering law on two spheres of docs/model.md §7 (r = 10 um, 5900 kg/m^3), `k_n = 1e4 N/m`,
/// 1673 K, with a time step of `omega dt = 0.1`.
fn sintering_pair_law() -> (Sintering, f64, f64) {
    let r = 10e-6;
    let law = Sintering::new(SinteringParams {
        time_scale: 1e6,
        ..SinteringParams::default()
    })
    .unwrap();
    let dt = step_at(0.1, 1e4, sphere_mass(r, 5900.0));
    (law, r, dt)
}

/// A sintering contact pulled apart: two spheres overlapping by 50 nm separate at 2 m/s. While
/// they overlap the contact carries a Maxwell state; on the first step with the centres at
/// least `r_i + r_j` apart (the pair still in the neighbour list) the state is exactly
/// `MaxwellState::default()` and no force acts. Tolerance: exact.
#[test]
fn a_separating_pair_has_its_state_reset() {
    let (law, r, dt) = sintering_pair_law();
    let u0 = 50e-9;
    let particles = Particles::new(
        vec![DVec3::ZERO, DVec3::new(2.0 * r - u0, 0.0, 0.0)],
        vec![DVec3::new(-1.0, 0.0, 0.0), DVec3::new(1.0, 0.0, 0.0)],
        vec![r; 2],
        5900.0,
        1.0,
    )
    .unwrap();
    let mut p = params(Integrator::PredictedVerlet, dt, 0.2 * r);
    p.temperature = Schedule::temperature(1673.0).unwrap();
    let mut solver = Solver::new(law, particles, Domain::unbounded(), Vec::new(), p).unwrap();
    assert_ne!(solver.states()[0], MaxwellState::default());
    let mut in_contact_steps = 0;
    let mut separated_at = None;
    for step in 1..=40 {
        solver.step().unwrap();
        assert_eq!(solver.neighbour_list().pairs().len(), 1, "the pair stays listed");
        let x = &solver.particles().position;
        let apart = (x[1] - x[0]).length() >= 2.0 * r;
        let state = solver.states()[0];
        if apart {
            separated_at.get_or_insert(step);
            assert_eq!(state, MaxwellState::default(), "step {step}: state not reset");
            assert_eq!(solver.particles().force[1], DVec3::ZERO);
            assert_eq!(solver.stats().contacts, 0);
        } else {
            assert!(separated_at.is_none(), "the pair touched again");
            assert_ne!(state, MaxwellState::default());
            assert!(state.force < 0.0, "a separating Maxwell branch is in tension");
            in_contact_steps += 1;
        }
    }
    assert!(in_contact_steps >= 3, "only {in_contact_steps} steps in contact");
    assert!(separated_at.is_some(), "the pair never separated");
}

/// A sintering contact across a neighbour-list rebuild. Particles 1 and 2 sinter (overlap
/// 20 nm, at rest, the driving force pulls them together); particle 0 sits far away. In run A
/// particle 0 is moved next to particle 1 (inside the cutoff, not touching) before step 21: it
/// has moved more than half the skin, so the list is rebuilt with a new pair, and the
/// sintering pair moves to another list index, its state carried over by `carry_over`. Run B
/// is the same without the move. The sintering pair's state, the forces on particles 1 and 2
/// and their positions and velocities must be bit-identical in both runs at every step: the
/// carried state is the state, and the force is continuous across the rebuild. Tolerance:
/// exact.
#[test]
fn a_contact_state_survives_a_rebuild_unchanged() {
    let (law, r, dt) = sintering_pair_law();
    let skin = 0.2 * r;
    // Particle 0 below the pair in y, so that the solver's cell order numbers it first and
    // its new pair is listed before the sintering pair.
    let positions = vec![
        DVec3::new(0.0, -20.0 * r, 0.0),
        DVec3::ZERO,
        DVec3::new(2.0 * r - 20e-9, 0.0, 0.0),
    ];
    let make = || {
        let particles = at_rest(positions.clone(), r, 5900.0, 1.0);
        let mut p = params(Integrator::PredictedVerlet, dt, skin);
        p.temperature = Schedule::temperature(1673.0).unwrap();
        Solver::new(law, particles, Domain::unbounded(), Vec::new(), p).unwrap()
    };
    let (mut a, mut b) = (make(), make());
    let [q0, q1, q2] = [0, 1, 2].map(|id| index_of(&a, id));
    assert_eq!([q0, q1, q2], [0, 1, 2].map(|id| index_of(&b, id)));
    let pair = (q1.min(q2) as u32, q1.max(q2) as u32);
    let mut before_rebuild = None;
    let mut moved_in_list = false;
    for step in 1..=60 {
        if step == 21 {
            // Next to particle 1, on the far side from particle 2: 2r + skin/2 apart.
            a.particles_mut().position[q0] = DVec3::new(-2.0 * r - 0.5 * skin, 0.0, 0.0);
        }
        a.step().unwrap();
        b.step().unwrap();
        let ka = a.neighbour_list().pairs().find(pair.0, pair.1).unwrap();
        let kb = b.neighbour_list().pairs().find(pair.0, pair.1).unwrap();
        if step == 20 {
            before_rebuild = Some(a.states()[ka]);
        }
        if step == 21 {
            assert_eq!(a.neighbour_list().builds(), 2, "the move must force a rebuild");
            assert_eq!(a.neighbour_list().pairs().len(), 2, "particle 0 is listed now");
            assert_ne!(a.states()[ka], before_rebuild.unwrap(), "the state was advanced");
        }
        moved_in_list |= ka != kb;
        let (sa, sb) = (a.states()[ka], b.states()[kb]);
        assert_eq!(
            sa.force.to_bits(),
            sb.force.to_bits(),
            "step {step}: Maxwell force"
        );
        assert_eq!(
            sa.viscous_displacement.to_bits(),
            sb.viscous_displacement.to_bits(),
            "step {step}: viscous displacement"
        );
        let (pa, pb) = (a.particles(), b.particles());
        for q in [q1, q2] {
            assert_eq!(bits(&[pa.force[q]]), bits(&[pb.force[q]]), "step {step}: force");
            assert_eq!(bits(&[pa.position[q]]), bits(&[pb.position[q]]), "step {step}");
            assert_eq!(bits(&[pa.velocity[q]]), bits(&[pb.velocity[q]]), "step {step}");
        }
        assert_ne!(
            sa,
            MaxwellState::default(),
            "step {step}: the contact is sintering"
        );
    }
    assert!(
        moved_in_list,
        "premise: the rebuild must move the sintering pair to another list index"
    );
    assert_eq!(b.neighbour_list().builds(), 1);
    assert_eq!(a.stats().contacts, 1, "particle 0 must not touch");
}

/// A dashpot so strong that its critical step underflows: the automatic step would stand still
/// at `dt = 0`, so the solver stops with an error naming the step and the time instead.
#[test]
fn an_automatic_step_lost_in_round_off_is_an_error() {
    let r = 10e-6;
    let x = vec![DVec3::ZERO, DVec3::new(2.0 * r - 1e-8, 0.0, 0.0)];
    let mut p = params(Integrator::default(), 1.0, 2e-6);
    p.time_step = TimeStep::Auto {
        safety: 0.8,
        max: 1.0,
    };
    let law = kv(1e5, Damping::Ratio(1e300));
    let result = Solver::new(
        law,
        at_rest(x, r, 5900.0, 1.0),
        Domain::unbounded(),
        Vec::new(),
        p,
    );
    let err = result.expect_err("a step of zero must not start a run");
    assert!(
        matches!(err, sinterdem::solver::SolverError::StepUnderflow { dt, .. } if dt == 0.0),
        "{err}"
    );
    assert!(err.to_string().contains("round-off"), "{err}");
}

/// Two spheres side by side, within the skin, drifting together until the list is rebuilt
/// (they never touch): a stateless law keeps no previous
/// list after the rebuild (nothing to carry over), a law with a state (the sintering law's
/// Maxwell branch) keeps it for the carry-over.
#[test]
fn only_laws_with_a_state_keep_the_previous_pair_list() {
    fn closing() -> Particles {
        let r = 1e-3;
        let x = vec![DVec3::ZERO, DVec3::new(0.0, 2.0 * r + 1e-4, 0.0)];
        let v = vec![DVec3::new(0.1, 0.0, 0.0); 2];
        Particles::new(x, v, vec![r; 2], 2500.0, 1.0).expect("valid particles")
    }
    fn run<L: ContactModel>(law: L) -> (u64, usize, usize) {
        let mut p = params(Integrator::VelocityVerlet, 1e-5, 2e-4);
        p.energy_drift_limit = None;
        let mut s = Solver::new(law, closing(), Domain::unbounded(), Vec::new(), p).expect("solver");
        for _ in 0..150 {
            s.step().expect("step");
        }
        let list = s.neighbour_list();
        (list.builds(), list.previous().len(), s.states().len())
    }
    let (builds, previous, states) = run(kv(1e4, Damping::Ratio(0.1)));
    assert!(builds >= 2, "{builds} builds");
    assert_eq!((previous, states), (0, 1));
    let (builds, previous, _) = run(Sintering::new(SinteringParams::default()).expect("valid"));
    assert!(builds >= 2, "{builds} builds");
    assert_eq!(previous, 1);
}
