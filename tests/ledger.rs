//! The energy ledger checked against the motion: over a whole damped collision the books
//! (`kinetic + elastic + dissipated - wall_work`) must hold to second order in `omega dt`
//! under every integrator (`docs/model.md`, *Time integration*, the energy ledger).
//!
//! Each case runs one collision to its end at several steps, with the contact onset at the
//! same phase of a step, and fits the order of the balance's drift (end minus start, over the
//! energy scale of the run) with `convergence_order`.

#[allow(dead_code, reason = "the shared lattices; this file uses one")]
#[path = "common/lattice.rs"]
mod lattice;

use glam::DVec3;
use sinterdem::integrate::Integrator;
use sinterdem::material::{Damping, Stiffness};
use sinterdem::neighbour::Domain;
use sinterdem::pair::{DynamicOptions, PairSetup, dynamic};
use sinterdem::reference::convergence_order;
use sinterdem::schedule::{Schedule, Sign};
use sinterdem::solver::{BoxServo, Particles, Solver, SolverError, SolverParams, TimeStep, Wall, WallMotion};
use sinterdem::stability::{DriftMonitor, oscillator_critical_step};
use sinterdem::{KelvinVoigt, KelvinVoigtParams};
use std::f64::consts::PI;

const RADIUS: f64 = 1e-3;
const DENSITY: f64 = 2500.0;
const STIFFNESS: f64 = 1e4;
/// Steps per `1/omega` of the swept steps: `omega dt` from 0.04 down to 0.005.
const OMEGA_DT: [f64; 4] = [0.04, 0.02, 0.01, 0.005];

fn mass() -> f64 {
    DENSITY * 4.0 / 3.0 * PI * RADIUS.powi(3)
}

fn law(ratio: f64, no_tension: bool) -> KelvinVoigt {
    KelvinVoigt::new(KelvinVoigtParams {
        stiffness: Stiffness::Constant(STIFFNESS),
        damping: Damping::Ratio(ratio),
        no_tension,
    })
    .expect("valid Kelvin-Voigt parameters")
}

fn params(integrator: Integrator, dt: f64) -> SolverParams {
    let mut p = SolverParams::default();
    p.integrator = integrator;
    p.time_step = TimeStep::Fixed(dt);
    p.skin = 0.2 * RADIUS;
    p
}

/// The cases: two spheres meeting head on, one sphere on a fixed wall, a wall driven into a
/// sphere at rest (the wall's work in the books).
#[derive(Debug, Clone, Copy, PartialEq)]
enum Case {
    Pair,
    FixedWall,
    MovingWall,
}

/// Relative drift of the ledger over one collision run at `omega dt` and the run's energy
/// scale: `|balance(end) - balance(0)| / max(kinetic + elastic + |wall_work|)`.
fn solver_drift(case: Case, integrator: Integrator, omega_dt: f64, ratio: f64, no_tension: bool) -> f64 {
    let m = mass();
    let v0 = 0.1;
    let (m_eff, speed) = match case {
        Case::Pair => (0.5 * m, 2.0 * v0),
        Case::FixedWall | Case::MovingWall => (m, v0),
    };
    let omega = (STIFFNESS / m_eff).sqrt();
    let dt = omega_dt / omega;
    // Onset at 0.37 of a step at every dt, so the sweep compares like with like.
    let gap = 0.37 * speed * dt;
    let (particles, walls) = match case {
        Case::Pair => (
            Particles::new(
                vec![DVec3::ZERO, DVec3::new(2.0 * RADIUS + gap, 0.0, 0.0)],
                vec![DVec3::new(v0, 0.0, 0.0), DVec3::new(-v0, 0.0, 0.0)],
                vec![RADIUS; 2],
                DENSITY,
                1.0,
            ),
            Vec::new(),
        ),
        Case::FixedWall | Case::MovingWall => {
            let (v, motion) = if case == Case::FixedWall {
                (-v0, WallMotion::Fixed)
            } else {
                (0.0, WallMotion::Velocity(v0))
            };
            (
                Particles::new(
                    vec![DVec3::new(RADIUS + gap, 0.0, 0.0)],
                    vec![DVec3::new(v, 0.0, 0.0)],
                    vec![RADIUS],
                    DENSITY,
                    1.0,
                ),
                vec![Wall::new(DVec3::ZERO, DVec3::X, motion, 1e-6).unwrap()],
            )
        }
    };
    let mut solver = Solver::new(
        law(ratio, no_tension),
        particles.unwrap(),
        Domain::unbounded(),
        walls,
        params(integrator, dt),
    )
    .unwrap();
    let start = solver.energy().balance();
    let mut scale: f64 = 0.0;
    // Three contact times (pi/omega each) cover approach, contact and separation.
    let steps = (3.0 * PI / omega / dt).ceil() as u64;
    for _ in 0..steps {
        solver.step().unwrap();
        let e = solver.energy();
        scale = scale.max(e.kinetic + e.elastic + e.wall_work.abs());
    }
    assert_eq!(
        solver.stats().contacts + solver.stats().wall_contacts,
        0,
        "{case:?}: still in contact"
    );
    (solver.energy().balance() - start).abs() / scale
}

/// The same for the dynamic two-particle model: a pair released from twice its equilibrium
/// overlap under a constant load, the load's work `P (u - u0)` in the books; the drift over
/// the largest kinetic plus elastic energy seen.
fn pair_drift(integrator: Integrator, omega_dt: f64, ratio: f64) -> f64 {
    let m_eff = 0.5 * mass();
    let omega = (STIFFNESS / m_eff).sqrt();
    let dt = omega_dt / omega;
    let load = 0.05;
    let u0 = 2.0 * load / STIFFNESS;
    let setup = PairSetup {
        radii: [RADIUS; 2],
        density: DENSITY,
        initial_overlap: u0,
        temperature: Schedule::temperature(293.0).unwrap(),
        external_force: Schedule::new("external_force", load, Sign::NonNegative).unwrap(),
    };
    let options = DynamicOptions {
        integrator,
        time_step: Some(dt),
        ..Default::default()
    };
    let balance = |s: &sinterdem::pair::Sample| {
        s.kinetic_energy + 0.5 * STIFFNESS * s.overlap * s.overlap + s.dissipated - load * (s.overlap - u0)
    };
    let (mut first, mut last, mut scale) = (None, 0.0, 0.0f64);
    // Ten periods: the oscillation has died out (by exp(-xi omega t) ~ 1e-8), so the end
    // holds no integrator's bounded energy error (symplectic Euler's `dt/2 k u v` of a
    // contact still moving), only the drift. A whole number of steps, so every dt ends on a
    // step of its own.
    let steps = (20.0 * PI / omega / dt).ceil();
    dynamic(&setup, &law(ratio, false), &options, steps * dt, |s| {
        let b = balance(s);
        first.get_or_insert(b);
        last = b;
        scale = scale.max(s.kinetic_energy + 0.5 * STIFFNESS * s.overlap * s.overlap);
    })
    .unwrap();
    (last - first.unwrap()).abs() / scale
}

fn show(drifts: &[f64]) -> String {
    drifts
        .iter()
        .map(|d| format!("{d:.3e}"))
        .collect::<Vec<_>>()
        .join(", ")
}

fn order_of(f: impl Fn(f64) -> f64) -> (f64, Vec<f64>) {
    let drifts: Vec<f64> = OMEGA_DT.iter().map(|&w| f(w)).collect();
    let points: Vec<(f64, f64)> = OMEGA_DT.iter().copied().zip(drifts.iter().copied()).collect();
    (convergence_order(&points), drifts)
}

#[test]
fn solver_ledger_is_second_order_under_every_integrator() {
    let mut failed = Vec::new();
    for case in [Case::Pair, Case::FixedWall, Case::MovingWall] {
        for no_tension in [false, true] {
            for integrator in Integrator::ALL {
                let (order, drifts) = order_of(|w| solver_drift(case, integrator, w, 0.3, no_tension));
                eprintln!(
                    "{case:?} no_tension {no_tension} {}: order {order:.3}, drifts {}",
                    integrator.name(),
                    show(&drifts)
                );
                if order.is_nan() || order < 1.9 {
                    failed.push(format!(
                        "{case:?} (no_tension {no_tension}) under {}: order {order:.3}",
                        integrator.name()
                    ));
                }
            }
        }
    }
    assert!(failed.is_empty(), "{failed:#?}");
}

#[test]
fn pair_dynamic_ledger_is_second_order_under_every_integrator() {
    let mut failed = Vec::new();
    for integrator in Integrator::ALL {
        let (order, drifts) = order_of(|w| pair_drift(integrator, w, 0.3));
        eprintln!(
            "pair::dynamic {}: order {order:.3}, drifts {}",
            integrator.name(),
            show(&drifts)
        );
        // Symplectic Euler's books of a linear spring-dashpot are exact (round-off) once the
        // motion has died out; the Verlet schemes keep their second-order offset.
        if (order.is_nan() || order < 1.9) && !drifts.iter().all(|d| *d < 1e-12) {
            failed.push(format!(
                "pair::dynamic under {}: order {order:.3}",
                integrator.name()
            ));
        }
    }
    assert!(failed.is_empty(), "{failed:#?}");
}

#[test]
fn undamped_collision_books_balance_to_round_off_scale() {
    // Without a dashpot nothing is dissipated: the drift is the integrator's energy error,
    // second order too, and the books hold no dissipation.
    for integrator in Integrator::ALL {
        let (order, drifts) = order_of(|w| solver_drift(Case::Pair, integrator, w, 0.0, true));
        assert!(
            order >= 1.9 || drifts.iter().all(|d| *d < 1e-12),
            "{}: {order} {drifts:?}",
            integrator.name()
        );
    }
}

/// A spring with an anti-dashpot, `F = k u - c v`, that books no dissipation: energy comes
/// from nowhere, by `exp(2 xi omega t)`, far too slowly for the force monitor (a factor 1000
/// within four steps) to see.
#[derive(Debug, Clone)]
struct Pump {
    k: f64,
    c: f64,
}

impl sinterdem::ContactModel for Pump {
    type State = ();

    fn name(&self) -> &'static str {
        "pump"
    }

    fn evaluate(
        &self,
        kin: &sinterdem::Kinematics,
        _: &mut (),
        _: &sinterdem::law::Step,
    ) -> sinterdem::law::ContactForce {
        if !kin.in_contact() {
            return sinterdem::law::ContactForce::ZERO;
        }
        let elastic = self.k * kin.overlap;
        sinterdem::law::ContactForce {
            total: elastic - self.c * kin.normal_velocity,
            elastic,
            stiffness: self.k,
            ..Default::default()
        }
    }
}

/// The pump between a sphere and a wall, starting at rest in an overlap; `limit` the drift
/// limit. Returns the error that stopped it, if any, and the steps taken.
fn pumped(limit: Option<f64>) -> (Option<SolverError>, u64) {
    let m = mass();
    let omega = (STIFFNESS / m).sqrt();
    let dt = 0.01 / omega;
    let law = Pump {
        k: STIFFNESS,
        c: 2.0 * 1.5 * (STIFFNESS * m).sqrt(),
    };
    let particles = Particles::new(
        vec![DVec3::new(RADIUS - 1e-6, 0.0, 0.0)],
        vec![DVec3::ZERO],
        vec![RADIUS],
        DENSITY,
        1.0,
    )
    .unwrap();
    let wall = Wall::new(DVec3::ZERO, DVec3::X, WallMotion::Fixed, 1e-6).unwrap();
    let mut p = params(Integrator::PredictedVerlet, dt);
    p.energy_drift_limit = limit;
    let mut solver = Solver::new(law, particles, Domain::unbounded(), vec![wall], p).unwrap();
    // Half a period: the anti-dashpot (1.5 times critical) throws the sphere off the wall
    // with some hundred times the energy it was given.
    for _ in 0..(PI / omega / dt) as u64 {
        if let Err(e) = solver.step() {
            return (Some(e), solver.steps());
        }
    }
    (None, solver.steps())
}

#[test]
fn a_slow_blow_up_stops_the_run_with_the_drift_and_a_smaller_step() {
    let (error, steps) = pumped(Some(DriftMonitor::DEFAULT_LIMIT));
    let Some(SolverError::Drift(d)) = error else {
        panic!("no drift error after {steps} steps: {error:?}");
    };
    assert!(
        d.drift > d.limit && d.limit == DriftMonitor::DEFAULT_LIMIT,
        "{d:?}"
    );
    assert!(d.hold_dt < d.dt && d.hold_dt > 0.0, "{d:?}");
    let message = d.to_string();
    assert!(
        message.contains("drifted by") && message.contains(&format!("{:.6e}", d.hold_dt)),
        "{message}"
    );
    // Switched off, the same run goes on to its end.
    let (error, _) = pumped(None);
    assert!(error.is_none(), "{error:?}");
}

#[test]
fn sound_collisions_stay_below_the_default_limit() {
    // Every integrator at the automatic step (half its critical step on this contact): the
    // books drift (second order, about 0.1 of the collision's energy there) but the monitor
    // does not stop the run (solver_drift unwraps every step).
    let (m, xi) = (0.5 * mass(), 0.3);
    let c = 2.0 * xi * (STIFFNESS * m).sqrt();
    for integrator in Integrator::ALL {
        let omega_dt = 0.5 * oscillator_critical_step(integrator, STIFFNESS, c, m) * (STIFFNESS / m).sqrt();
        for case in [Case::Pair, Case::FixedWall, Case::MovingWall] {
            let d = solver_drift(case, integrator, omega_dt, xi, true);
            eprintln!(
                "{case:?} {} at omega dt = {omega_dt:.3}: drift {d:.3e}",
                integrator.name()
            );
            assert!(
                d < 0.5 * DriftMonitor::DEFAULT_LIMIT,
                "{case:?} {}: {d}",
                integrator.name()
            );
        }
    }
}

#[test]
fn a_slow_blow_up_stops_the_pair_model() {
    let setup = PairSetup {
        radii: [RADIUS; 2],
        density: DENSITY,
        initial_overlap: 2e-6,
        temperature: Schedule::temperature(293.0).unwrap(),
        external_force: Schedule::new("external_force", 0.01, Sign::NonNegative).unwrap(),
    };
    let m_eff = 0.5 * mass();
    let omega = (STIFFNESS / m_eff).sqrt();
    let law = Pump {
        k: STIFFNESS,
        c: 2.0 * 0.05 * (STIFFNESS * m_eff).sqrt(),
    };
    let options = DynamicOptions {
        time_step: Some(0.01 / omega),
        ..Default::default()
    };
    let result = dynamic(&setup, &law, &options, 200.0 / omega, |_| {});
    assert!(
        matches!(result, Err(sinterdem::pair::PairError::Drift(_))),
        "{result:?}"
    );
}

/// The box servo's work in the books: 108 spheres on a jittered face-centred-cubic lattice 1 %
/// closer than touching, at rest, in a periodic box that a servo lets expand to half the
/// initial stress; the drift of the balance over 4 ms (over the initial elastic energy) at
/// several steps, each integrator. Second order under the Verlet schemes; first order under
/// symplectic Euler, whose modified energy `dt/2 k u (v - V)` moves with the boundary's
/// velocity `V` each time the servo changes it (measured: 2.0e-4 of the elastic energy at
/// 1e-6 s, `omega dt = 0.03`, so the monitor's default limit is far).
#[test]
fn box_servo_work_is_booked_to_second_order() {
    let (r, k) = (1e-3, 1e4);
    let a = 0.99 * 2.0 * r * 2f64.sqrt();
    let x = lattice::face_centred([3; 3], a, 0.25 * a, 0.002 * r, 7);
    let domain = Domain::periodic_box(DVec3::ZERO, DVec3::splat(3.0 * a)).unwrap();
    let n = x.len();
    let particles = Particles::new(x, vec![DVec3::ZERO; n], vec![r; n], DENSITY, 1.0).unwrap();
    let kv = KelvinVoigt::new(KelvinVoigtParams {
        stiffness: Stiffness::Constant(k),
        damping: Damping::Ratio(0.7),
        no_tension: true,
    })
    .unwrap();
    let sigma0 = Solver::new(
        kv,
        particles.clone(),
        domain,
        Vec::new(),
        params(Integrator::PredictedVerlet, 1e-6),
    )
    .unwrap()
    .mean_stress();
    let mut failed = Vec::new();
    for integrator in [
        Integrator::VelocityVerlet,
        Integrator::PredictedVerlet,
        Integrator::SymplecticEuler,
    ] {
        let drift = |dt: f64| {
            let mut p = params(integrator, dt);
            p.box_control = Some(BoxServo {
                stress: Schedule::new("stress", 0.5 * sigma0, Sign::Any).unwrap(),
                gain: 2e-4,
                max_strain_per_step: 1e-5 * dt / 2e-6,
            });
            let mut s = Solver::new(kv, particles.clone(), domain, Vec::new(), p).unwrap();
            let e0 = s.energy().balance();
            for _ in 0..(4e-3 / dt).round() as u64 {
                s.step().unwrap();
            }
            (s.energy().balance() - e0).abs() / e0
        };
        let points: Vec<(f64, f64)> = [2e-6, 1e-6, 5e-7].iter().map(|&dt| (dt, drift(dt))).collect();
        let order = convergence_order(&points);
        eprintln!(
            "box servo {}: order {order:.3}, drifts {}",
            integrator.name(),
            show(&points.iter().map(|p| p.1).collect::<Vec<_>>())
        );
        let expected = if integrator == Integrator::SymplecticEuler {
            0.95
        } else {
            1.9
        };
        if order.is_nan() || order < expected || points[1].1 > 1e-3 {
            failed.push(format!("box servo under {}: order {order:.3}", integrator.name()));
        }
    }
    assert!(failed.is_empty(), "{failed:#?}");
}

#[test]
#[cfg(feature = "serde")]
fn the_scene_key_sets_or_switches_off_the_drift_limit() {
    use sinterdem::spec::SceneSpec;
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/examples/scenes/die_compaction.toml"
    ))
    .unwrap();
    let with = |line: &str| {
        let t = text.replace("[numerics]", &format!("[numerics]\n{line}"));
        assert_ne!(t, text, "the scene has a [numerics] table");
        toml::from_str::<SceneSpec>(&t).unwrap().build("s")
    };
    let limit = |s: sinterdem::spec::Scene| s.solver_params().energy_drift_limit;
    assert_eq!(limit(with("").unwrap()), Some(DriftMonitor::DEFAULT_LIMIT));
    assert_eq!(limit(with("energy_drift_limit = 0.05").unwrap()), Some(0.05));
    assert_eq!(limit(with("energy_drift_limit = 0.0").unwrap()), None);
    let error = with("energy_drift_limit = -1.0").unwrap_err().to_string();
    assert!(
        error.contains("energy_drift_limit") && error.contains("-1"),
        "{error}"
    );
}
