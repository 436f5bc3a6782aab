//! The library as a downstream DEM code meets it: its own pair loop over its own
//! array-of-structs storage, its own laws (a nonlinear spring, a plastic one) in the bundled
//! solver, the caller's particle order, a reference for a blended law and a thinned observer.

use glam::DVec3;
use sinterdem::integrate::Integrator;
use sinterdem::law::SinteringPart;
use sinterdem::neighbour::{Domain, VerletList};
use sinterdem::pair::exact::ExactNeck;
use sinterdem::pair::{DynamicOptions, PairError, PairSetup, Sample, dynamic};
use sinterdem::schedule::{Schedule, Sign};
use sinterdem::solver::{Particles, Solver, SolverError, SolverParams, TimeStep};
use sinterdem::stability::contact_critical_step;
use sinterdem::{
    Blend, ContactForce, ContactModel, KelvinVoigt, KelvinVoigtParams, Kinematics, Ramp, Sintering,
    SinteringParams, Step,
};

// ------------------------------------------------------------------------------------------
// A downstream pair loop over its own particle structs
// ------------------------------------------------------------------------------------------

/// One particle as a downstream code stores it.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Grain {
    x: DVec3,
    v: DVec3,
    f: DVec3,
    v_force: DVec3,
    radius: f64,
    mass: f64,
    inv_mass: f64,
}

/// A row of `n` grains along x, 1 % of a radius apart, alternately approaching and receding
/// with a little sideways motion, so contacts open and close and the list is rebuilt.
fn row(n: usize) -> Vec<Grain> {
    (0..n)
        .map(|i| {
            let radius = 1e-3 * (1.0 + 0.05 * (i % 3) as f64);
            let mass = 2500.0 * 4.0 / 3.0 * std::f64::consts::PI * radius.powi(3);
            let sign = if i % 2 == 0 { 1.0 } else { -1.0 };
            Grain {
                x: DVec3::new(2.2e-3 * i as f64, 1e-5 * sign, 0.0),
                v: DVec3::new(0.05 * sign, 0.002 * i as f64, 0.0),
                f: DVec3::ZERO,
                v_force: DVec3::ZERO,
                radius,
                mass,
                inv_mass: 1.0 / mass,
            }
        })
        .collect()
}

/// The force on `b` (on `a` it is minus that) of a Kelvin-Voigt contact, if touching.
fn pair_force(
    law: &KelvinVoigt,
    step: &Step,
    x: [DVec3; 2],
    v: [DVec3; 2],
    r: [f64; 2],
    m: [f64; 2],
) -> DVec3 {
    let d = x[1] - x[0];
    let dist = d.length();
    let u = r[0] + r[1] - dist;
    if u <= 0.0 {
        return DVec3::ZERO;
    }
    let n = d / dist;
    let kin = Kinematics::new(u, -(v[1] - v[0]).dot(n), r[0], r[1], m[0], m[1]);
    law.evaluate(&kin, &mut (), step).total * n
}

/// The downstream code: per-particle integrator calls on the structs, the rebuild check read
/// straight from them; and the same run on parallel arrays through the slice forms. Both must
/// agree to the bit, step by step.
#[test]
fn array_of_structs_pair_loop_matches_the_slice_forms_bit_for_bit() {
    let law = KelvinVoigt::new(KelvinVoigtParams::default()).unwrap();
    let domain = Domain::unbounded();
    for integrator in Integrator::ALL {
        let dt = 2e-6;
        let mut grains = row(7);
        let (mut x, mut v): (Vec<DVec3>, Vec<DVec3>) = grains.iter().map(|g| (g.x, g.v)).unzip();
        let r: Vec<f64> = grains.iter().map(|g| g.radius).collect();
        let m: Vec<f64> = grains.iter().map(|g| g.mass).collect();
        let inv_m: Vec<f64> = grains.iter().map(|g| g.inv_mass).collect();
        let (mut f, mut vf) = (vec![DVec3::ZERO; x.len()], v.clone());
        let mut list_aos = VerletList::new(2e-4).unwrap();
        let mut list_soa = VerletList::new(2e-4).unwrap();
        let (mut rebuilds, mut touching) = (0, 0);
        for n in 1..=2000 {
            let step = Step::new(dt, n as f64 * dt, 293.0).unwrap();
            // Downstream: one particle at a time.
            for g in &mut grains {
                g.v_force = integrator.begin_particle(dt, &mut g.x, &mut g.v, g.f, g.inv_mass);
            }
            let due = list_aos.needs_rebuild_iter(&domain, grains.iter().map(|g| g.x));
            if due {
                let xs: Vec<DVec3> = grains.iter().map(|g| g.x).collect();
                list_aos.build(&domain, &xs, &r).unwrap();
                rebuilds += 1;
            }
            for g in &mut grains {
                g.f = DVec3::ZERO;
            }
            for p in list_aos.pairs().iter() {
                let (a, b) = (p.i as usize, p.j as usize);
                let (ga, gb) = (grains[a], grains[b]);
                let fb = pair_force(
                    &law,
                    &step,
                    [ga.x, gb.x],
                    [ga.v_force, gb.v_force],
                    [ga.radius, gb.radius],
                    [ga.mass, gb.mass],
                );
                touching += usize::from(fb != DVec3::ZERO);
                grains[b].f += fb;
                grains[a].f -= fb;
            }
            for g in &mut grains {
                integrator.end_particle(dt, &mut g.v, g.f, g.inv_mass);
            }
            // The same on parallel arrays.
            integrator.begin_step(dt, &mut x, &mut v, &f, &inv_m, &mut vf);
            assert_eq!(list_soa.needs_rebuild(&domain, &x), due, "step {n}");
            if due {
                list_soa.build(&domain, &x, &r).unwrap();
            }
            f.fill(DVec3::ZERO);
            for p in list_soa.pairs().iter() {
                let (a, b) = (p.i as usize, p.j as usize);
                let fb = pair_force(
                    &law,
                    &step,
                    [x[a], x[b]],
                    [vf[a], vf[b]],
                    [r[a], r[b]],
                    [m[a], m[b]],
                );
                f[b] += fb;
                f[a] -= fb;
            }
            integrator.end_step(dt, &mut v, &f, &inv_m);
            for (k, g) in grains.iter().enumerate() {
                assert_eq!(
                    (g.x.to_array().map(f64::to_bits), g.v.to_array().map(f64::to_bits)),
                    (
                        x[k].to_array().map(f64::to_bits),
                        v[k].to_array().map(f64::to_bits)
                    ),
                    "{}: particle {k} at step {n}",
                    integrator.name()
                );
            }
        }
        // The run exercised what it claims to: contacts and rebuilds.
        assert!(
            rebuilds > 2 && touching > 50,
            "{rebuilds} rebuilds, {touching} contact evaluations"
        );
    }
}

// ------------------------------------------------------------------------------------------
// Own laws in the bundled solver: the energy ledger
// ------------------------------------------------------------------------------------------

/// A Hertz-like spring `F = k u^(3/2)`; with `exact_energy` it reports `int F du = 2 F u/5`,
/// without it the default (linear-spring) energy `F u/3`.
#[derive(Debug, Clone)]
struct Hertz {
    k: f64,
    exact_energy: bool,
}

impl ContactModel for Hertz {
    type State = ();

    fn name(&self) -> &'static str {
        "hertz"
    }

    fn evaluate(&self, kin: &Kinematics, _: &mut (), _: &Step) -> ContactForce {
        if !kin.in_contact() {
            return ContactForce::ZERO;
        }
        let f = self.k * kin.overlap.powf(1.5);
        ContactForce {
            total: f,
            elastic: f,
            stiffness: 1.5 * self.k * kin.overlap.sqrt(),
            ..Default::default()
        }
    }

    fn stored_energy(&self, kin: &Kinematics, state: &(), force: &ContactForce) -> f64 {
        if self.exact_energy {
            0.4 * force.total * kin.overlap.max(0.0)
        } else {
            let _ = state;
            force.linear_spring_energy()
        }
    }
}

/// A plastic spring (Walton and Braun): loading along `k1 u`, unloading along the stiffer
/// `k2 (u - u_p)` from the largest overlap reached (the state). The work of the plastic set
/// is reported per step in `dissipated_work`, the recoverable energy `F^2/(2 k2)` as stored.
#[derive(Debug, Clone)]
struct Plastic {
    k1: f64,
    k2: f64,
}

impl ContactModel for Plastic {
    /// Largest overlap of the contact so far, m.
    type State = f64;

    fn name(&self) -> &'static str {
        "plastic"
    }

    fn evaluate(&self, kin: &Kinematics, u_max: &mut f64, _: &Step) -> ContactForce {
        if !kin.in_contact() {
            return ContactForce::ZERO;
        }
        let u = kin.overlap;
        let (k1, k2) = (self.k1, self.k2);
        if u >= *u_max {
            // On the loading line the plastic work is (1 - k1/k2) k1 u^2/2, exactly.
            let work = (1.0 - k1 / k2) * 0.5 * k1 * (u * u - *u_max * *u_max);
            *u_max = u;
            let f = k1 * u;
            return ContactForce {
                total: f,
                elastic: f,
                stiffness: k1,
                dissipated_work: work,
                ..ContactForce::ZERO
            };
        }
        let f = (k2 * (u - *u_max * (1.0 - k1 / k2))).max(0.0);
        ContactForce {
            total: f,
            elastic: f,
            stiffness: k2,
            ..ContactForce::ZERO
        }
    }

    fn stored_energy(&self, _: &Kinematics, _: &f64, force: &ContactForce) -> f64 {
        0.5 * force.total * force.total / self.k2
    }
}

/// Two spheres of 1 mm in an open domain, 1 um apart and closing at 0.2 m/s; the solver with a
/// fixed step `dt` (s).
fn head_on<L: ContactModel>(law: L, dt: f64) -> Solver<L> {
    let r = 1e-3;
    let x = vec![DVec3::ZERO, DVec3::new(2.0 * r + 1e-6, 0.0, 0.0)];
    let v = vec![DVec3::new(0.1, 0.0, 0.0), DVec3::new(-0.1, 0.0, 0.0)];
    let particles = Particles::new(x, v, vec![r; 2], 2500.0, 1.0).unwrap();
    Solver::new(law, particles, Domain::unbounded(), Vec::new(), params(dt)).unwrap()
}

fn params(dt: f64) -> SolverParams {
    SolverParams {
        integrator: Integrator::PredictedVerlet,
        time_step: TimeStep::Fixed(dt),
        skin: 1e-5,
        gravity: DVec3::ZERO,
        temperature: Schedule::temperature(293.0).unwrap(),
        box_control: None,
    }
}

/// Runs `steps` and returns the largest `|balance - balance(0)| / balance(0)` and the largest
/// stored energy over `balance(0)`.
fn ledger_drift<L: ContactModel>(solver: &mut Solver<L>, steps: usize) -> (f64, f64) {
    let e0 = solver.energy().balance();
    let (mut drift, mut stored) = (0.0_f64, 0.0_f64);
    for _ in 0..steps {
        solver.step().unwrap();
        let e = solver.energy();
        drift = drift.max((e.balance() - e0).abs() / e0);
        stored = stored.max(e.elastic / e0);
    }
    (drift, stored)
}

#[test]
fn ledger_balances_for_a_nonlinear_law_that_reports_its_energy() {
    // k = 4/3 E* sqrt(R*), E* = 100 MPa: peak overlap ~6 um, contact ~1.5e-4 s.
    let k = 4.0 / 3.0 * 1e8 * 5e-4_f64.sqrt();
    let dt = 1e-7;
    let (drift, stored) = ledger_drift(
        &mut head_on(
            Hertz {
                k,
                exact_energy: true,
            },
            dt,
        ),
        4000,
    );
    // The collision happened: at the deepest point nearly all the energy is in the contact.
    assert!(stored > 0.99, "peak stored energy {stored} of the total");
    assert!(
        drift < 1e-5,
        "energy balance drifted by {drift:e} with the Hertz energy"
    );
    // The same law with the linear-spring default: F u/3 instead of 2 F u/5, a sixth of the
    // stored energy missing at the deepest point. The ledger shows it.
    let (drift, _) = ledger_drift(
        &mut head_on(
            Hertz {
                k,
                exact_energy: false,
            },
            dt,
        ),
        4000,
    );
    assert!(
        drift > 0.15,
        "the default energy should miss ~1/6 of it, drifted {drift}"
    );
}

#[test]
fn ledger_books_the_plastic_work_a_law_reports() {
    let law = Plastic { k1: 1e4, k2: 4e4 };
    let mut solver = head_on(law, 5e-8);
    let e0 = solver.energy().kinetic;
    let (drift, stored) = ledger_drift(&mut solver, 3000);
    assert!(stored > 0.2, "peak stored energy {stored} of the total");
    assert_eq!(solver.stats().contacts, 0, "the spheres separated");
    // Walton-Braun: restitution e^2 = k1/k2, so three quarters are dissipated, all of it as
    // reported plastic work.
    let e = solver.energy();
    assert!(
        (e.kinetic / e0 - 0.25).abs() < 1e-5,
        "kinetic energy kept {}",
        e.kinetic / e0
    );
    assert!(
        (e.dissipated / e0 - 0.75).abs() < 1e-5,
        "dissipated {}",
        e.dissipated / e0
    );
    assert!(drift < 1e-5, "energy balance drifted by {drift:e}");
}

#[test]
fn a_law_written_with_default_is_not_taken_for_a_maxwell_branch() {
    assert_eq!(ContactForce::default(), ContactForce::ZERO);
    let law = Hertz {
        k: 1e6,
        exact_energy: true,
    };
    let kin = Kinematics::new(1e-6, 0.1, 1e-3, 1e-3, 1e-5, 1e-5);
    let f = law.evaluate(&kin, &mut (), &Step::new(1e-7, 0.0, 293.0).unwrap());
    assert_eq!(f.relaxation_time, f64::INFINITY);
    // The step control sees a plain spring: the same limit as a spring written field by field.
    let spring = ContactForce {
        total: f.total,
        elastic: f.elastic,
        viscous: 0.0,
        damping: 0.0,
        driving: 0.0,
        stiffness: f.stiffness,
        damping_coefficient: 0.0,
        relaxation_time: f64::INFINITY,
        dissipation: 0.0,
        dissipated_work: 0.0,
    };
    for integrator in Integrator::ALL {
        let by_default = contact_critical_step(&law, integrator, &kin, &f);
        assert_eq!(by_default, contact_critical_step(&law, integrator, &kin, &spring));
    }
    // A finite relaxation time (what the old default held) adds the rate-spring limit, which
    // under the default integrator is below the spring's own.
    let maxwell_like = ContactForce {
        relaxation_time: 0.0,
        ..f
    };
    let integrator = Integrator::PredictedVerlet;
    assert!(
        contact_critical_step(&law, integrator, &kin, &maxwell_like)
            < contact_critical_step(&law, integrator, &kin, &f)
    );
}

// ------------------------------------------------------------------------------------------
// The caller's particle order
// ------------------------------------------------------------------------------------------

#[test]
fn particles_keep_the_callers_order_as_ids() {
    // 27 spheres of distinct radii on a shuffled cubic lattice in a periodic box.
    let (n, a) = (3usize, 1e-3);
    let mut sites: Vec<DVec3> = (0..n * n * n)
        .map(|k| DVec3::new((k % n) as f64, ((k / n) % n) as f64, (k / (n * n)) as f64) * a + 0.5 * a)
        .collect();
    let count = sites.len();
    for k in 0..count {
        sites.swap(k, (k * 17 + 5) % count);
    }
    let radii: Vec<f64> = (0..sites.len()).map(|k| 0.4e-3 + 1e-6 * k as f64).collect();
    let particles = Particles::new(
        sites.clone(),
        vec![DVec3::ZERO; count],
        radii.clone(),
        2500.0,
        1.0,
    )
    .unwrap();
    let domain = Domain::new(DVec3::ZERO, DVec3::splat(n as f64 * a), [true; 3]).unwrap();
    let law = KelvinVoigt::new(KelvinVoigtParams::default()).unwrap();
    let mut solver = Solver::new(law, particles, domain, Vec::new(), params(1e-7)).unwrap();
    let ids = solver.particle_ids().to_vec();
    assert_ne!(
        ids,
        (0..count as u32).collect::<Vec<_>>(),
        "the solver reordered the particles"
    );
    let mut sorted = ids.clone();
    sorted.sort_unstable();
    assert_eq!(
        sorted,
        (0..count as u32).collect::<Vec<_>>(),
        "the ids are a permutation"
    );
    for _ in 0..10 {
        solver.step().unwrap();
    }
    let p = solver.particles();
    assert_eq!(p.in_caller_order(&p.radius).unwrap(), radii);
    assert_eq!(
        p.in_caller_order(&p.position).unwrap(),
        sites,
        "at rest, apart: nothing moved"
    );
    for (id, r) in radii.iter().enumerate() {
        let k = solver.index_of(id as u32).unwrap();
        assert_eq!(p.id[k], id as u32);
        assert_eq!(p.radius[k], *r);
    }
    assert_eq!(solver.index_of(count as u32), None);
    let (z, _) = solver.per_particle_contacts();
    assert_eq!(p.in_caller_order(&z).unwrap().len(), count);
    let err = p.in_caller_order(&[1.0]).unwrap_err();
    assert_eq!(err.parameter, "values count");
    // Ids set by hand must still be 0..n, each once.
    let mut twice = Particles::new(sites, vec![DVec3::ZERO; count], radii, 2500.0, 1.0).unwrap();
    twice.id[3] = 4;
    let law = KelvinVoigt::new(KelvinVoigtParams::default()).unwrap();
    match Solver::new(law, twice, domain, Vec::new(), params(1e-7)) {
        Err(SolverError::Parameter(e)) => assert_eq!((e.parameter, e.value), ("particle id", 4.0)),
        other => panic!("duplicate ids accepted: {:?}", other.map(|_| ())),
    }
}

// ------------------------------------------------------------------------------------------
// The exact neck of a blended law
// ------------------------------------------------------------------------------------------

#[test]
fn exact_neck_takes_a_blend_as_the_by_hand_path_did() {
    let sintering = Sintering::new(SinteringParams::default()).unwrap();
    let kv = KelvinVoigt::new(KelvinVoigtParams::default()).unwrap();
    let blend = Blend::new(
        kv,
        sintering,
        Ramp::Time {
            start: 1.0,
            duration: 2.0,
        },
    )
    .unwrap();
    let (r1, r2) = (10e-6, 7e-6);
    let kin = Kinematics::new(2e-9, 0.0, r1, r2, 1e-11, 8e-12);
    let temperature = Schedule::temperature(vec![(0.0, 1273.0), (600.0, 1673.0)]).unwrap();
    for load in [0.0, 1e-4] {
        // By hand: the blend's second law and R* = r1 r2/(r1 + r2).
        let by_hand = ExactNeck::new(blend.second(), &kin, load).unwrap();
        let direct = ExactNeck::new(&blend, &kin, load).unwrap();
        assert_eq!(direct, by_hand);
        assert_eq!(
            direct.neck_at(3600.0, &temperature),
            by_hand.neck_at(3600.0, &temperature)
        );
        let r_star = r1 * r2 / (r1 + r2);
        let r_s = sintering.sintering_radius(&kin);
        let by_hand = ExactNeck::from_radii(blend.second(), r_star, r_s, load, 1e-7).unwrap();
        assert_eq!(
            ExactNeck::from_radii(&blend, r_star, r_s, load, 1e-7).unwrap(),
            by_hand
        );
    }
    assert_eq!(blend.sintering(), &sintering);
}

// ------------------------------------------------------------------------------------------
// A thinned observer
// ------------------------------------------------------------------------------------------

#[test]
fn dynamic_observer_thinning_keeps_every_nth_step_the_start_and_the_end() {
    let setup = PairSetup {
        radii: [1e-3, 1e-3],
        density: 2500.0,
        initial_overlap: 1e-6,
        temperature: Schedule::temperature(293.0).unwrap(),
        external_force: Schedule::new("external_force", 0.1, Sign::NonNegative).unwrap(),
    };
    let law = KelvinVoigt::new(KelvinVoigtParams::default()).unwrap();
    let dt = 1e-6;
    let end = 1234.5 * dt; // 1235 steps, the last a half step
    let run = |every: u64| -> Result<(Vec<Sample>, Sample), PairError> {
        let options = DynamicOptions {
            time_step: Some(dt),
            observe_every: every,
            ..DynamicOptions::default()
        };
        let mut seen = Vec::new();
        let summary = dynamic(&setup, &law, &options, end, |s| seen.push(*s))?;
        Ok((seen, summary.last))
    };
    let (all, last_all) = run(1).unwrap();
    assert_eq!(all.len(), 1 + 1235);
    let (thinned, last) = run(100).unwrap();
    // The initial state, steps 100, 200, ..., 1200, and the last step.
    assert_eq!(thinned.len(), 1 + 12 + 1);
    assert_eq!(last, last_all);
    assert_eq!(thinned.last(), Some(&last));
    for (k, s) in thinned.iter().enumerate().take(13) {
        assert_eq!(*s, all[100 * k], "sample {k}");
    }
    let err = run(0).unwrap_err();
    assert!(
        matches!(err, PairError::Parameter(ref e) if e.parameter == "observe_every"),
        "{err}"
    );
}
