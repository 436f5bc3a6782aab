//! Tests at the failure boundary: each method just inside and just outside its
//! predicted limit, the predicted limits against the blow-up thresholds found by bisection on
//! the time step, and the model's own failure (a forward-Euler Maxwell branch at the DEM time
//! step of an early sintering neck) next to the exponential scheme that survives it.
//!
//! Every test runs the crate's own code paths: the laws through `ContactModel::evaluate`, the
//! particles through `Integrator::begin_step`/`end_step`, the pair through `pair::dynamic`.

use sinterdem::integrate::{Integrator, ResolvedSpringDashpot};
use sinterdem::material::{Damping, MaxwellParams, Stiffness};
use sinterdem::pair::exact::ExactNeck;
use sinterdem::pair::{self, DynamicOptions, PairError, PairSetup};
use sinterdem::schedule::{Schedule, Sign};
use sinterdem::stability::{Symptom, oscillator_critical_step, resolved_critical_step};
use sinterdem::{
    ContactModel, KelvinVoigt, KelvinVoigtParams, Kinematics, Maxwell, MaxwellScheme, Sintering,
    SinteringParams, Step,
};

/// Relative distance allowed between a predicted limit and the bisected threshold.
const LIMIT_TOLERANCE: f64 = 0.02;

/// Bisection on a step (or step ratio) between a stable `lo` and an unstable `hi`: the
/// threshold to a relative width of 1e-4.
fn bisect(mut lo: f64, mut hi: f64, stable: impl Fn(f64) -> bool) -> f64 {
    assert!(stable(lo), "lower bracket {lo:e} is not stable");
    assert!(!stable(hi), "upper bracket {hi:e} is not unstable");
    while hi / lo - 1.0 > 1e-4 {
        let mid = 0.5 * (lo + hi);
        if stable(mid) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

// ------------------------------------------------------------------------------------------
// Maxwell element: the four update schemes at and around 2 tau
// ------------------------------------------------------------------------------------------

/// Spring (N/m) and relaxation time (s) of the Maxwell tests.
const MAXWELL_K: f64 = 1.0e4;
const MAXWELL_TAU: f64 = 1.0e-3;

fn maxwell(scheme: MaxwellScheme) -> Maxwell {
    Maxwell::new(MaxwellParams {
        stiffness: Stiffness::Constant(MAXWELL_K),
        viscosity: MAXWELL_K * MAXWELL_TAU,
        scheme,
        elastic_damping: Damping::None,
    })
    .expect("valid Maxwell parameters")
}

/// The force history of a Maxwell contact under approach velocity `v` (m/s) for `n` steps of
/// `dt = ratio tau`, starting from `f0` (N) carried at a fixed overlap.
fn maxwell_history(scheme: MaxwellScheme, ratio: f64, f0: f64, v: f64, n: usize) -> Vec<f64> {
    let law = maxwell(scheme);
    let dt = ratio * MAXWELL_TAU;
    let r = 10e-6;
    let kin = Kinematics::new(1e-7, v, r, r, 1e-11, 1e-11);
    let step0 = Step::new(dt, 0.0, 1673.0).expect("valid step");
    let (mut state, _) = law.activate(&kin, &step0, f0);
    (1..=n)
        .map(|i| {
            let step = Step::new(dt, i as f64 * dt, 1673.0).expect("valid step");
            law.evaluate(&kin, &mut state, &step).viscous
        })
        .collect()
}

/// Relaxation from 1 N at a fixed overlap stays bounded by its start over 2000 steps.
fn relaxation_bounded(scheme: MaxwellScheme, ratio: f64) -> bool {
    maxwell_history(scheme, ratio, 1.0, 0.0, 2000)
        .iter()
        .all(|f| f.is_finite() && f.abs() <= 1.0)
}

/// Whether consecutive forces of the relaxation change sign.
fn changes_sign(history: &[f64]) -> bool {
    history.windows(2).any(|w| w[0] * w[1] < 0.0)
}

fn is_monotone(history: &[f64], increasing: bool) -> bool {
    history
        .windows(2)
        .all(|w| if increasing { w[1] >= w[0] } else { w[1] <= w[0] })
}

#[test]
fn forward_euler_maxwell_is_bounded_below_two_tau_and_divergent_above() {
    assert_eq!(
        maxwell(MaxwellScheme::ForwardEuler)
            .params()
            .scheme
            .step_limit(MAXWELL_TAU),
        2.0 * MAXWELL_TAU
    );
    let below = maxwell_history(MaxwellScheme::ForwardEuler, 0.98 * 2.0, 1.0, 0.0, 2000);
    assert!(below.iter().all(|f| f.abs() <= 1.0), "bounded at 0.98 x 2 tau");
    assert!(below.last().unwrap().abs() < 1e-10, "and decaying");
    let above = maxwell_history(MaxwellScheme::ForwardEuler, 1.02 * 2.0, 1.0, 0.0, 2000);
    // |1 - r| = 1.04 per step: 1.04^2000 ~ 1e34.
    assert!(
        above.last().unwrap().abs() > 1e30,
        "divergent at 1.02 x 2 tau: {:e}",
        above.last().unwrap()
    );
    // Under a constant velocity too: the loaded element diverges the same way.
    let loaded = maxwell_history(MaxwellScheme::ForwardEuler, 1.02 * 2.0, 0.0, 1e-6, 2000);
    assert!(loaded.last().unwrap().abs() > 1e20 * MAXWELL_K * MAXWELL_TAU * 1e-6);
}

#[test]
fn trapezoidal_maxwell_oscillates_in_sign_beyond_two_tau_only() {
    let scheme = MaxwellScheme::Trapezoidal;
    assert_eq!(scheme.oscillation_limit(MAXWELL_TAU), 2.0 * MAXWELL_TAU);
    let below = maxwell_history(scheme, 0.98 * 2.0, 1.0, 0.0, 2000);
    assert!(!changes_sign(&below), "no sign change at 0.98 x 2 tau");
    assert!(is_monotone(&below, false));
    let above = maxwell_history(scheme, 1.02 * 2.0, 1.0, 0.0, 2000);
    // Amplification -0.0099: a sign change every step until the force underflows.
    assert!(
        above[..50].windows(2).all(|w| w[0] * w[1] < 0.0),
        "a sign change every step at 1.02 x 2 tau"
    );
    // ... yet A-stable: bounded, and decaying in magnitude.
    assert!(above.iter().all(|f| f.abs() <= 1.0));
    assert!(above.last().unwrap().abs() < 1e-6);
    // Far beyond, the alternation barely decays: |(1 - r/2)/(1 + r/2)| -> 1.
    let far = maxwell_history(scheme, 1000.0, 1.0, 0.0, 100);
    assert!(changes_sign(&far) && far.iter().all(|f| f.abs() <= 1.0));
    assert!(far.last().unwrap().abs() > 0.5);
}

#[test]
fn backward_euler_and_exponential_are_bounded_and_monotone_at_a_thousand_tau() {
    for scheme in [MaxwellScheme::BackwardEuler, MaxwellScheme::Exponential] {
        assert_eq!(scheme.step_limit(MAXWELL_TAU), f64::INFINITY);
        assert_eq!(scheme.oscillation_limit(MAXWELL_TAU), f64::INFINITY);
        let relax = maxwell_history(scheme, 1000.0, 1.0, 0.0, 200);
        assert!(
            relax.iter().all(|f| (0.0..=1.0).contains(f)),
            "{scheme:?} relaxation bounded in [0, F0]"
        );
        assert!(is_monotone(&relax, false), "{scheme:?} relaxation monotone");
        // Loading at constant velocity from zero: monotone towards eta v, never beyond it.
        let v = 1e-6;
        let eta_v = MAXWELL_K * MAXWELL_TAU * v;
        let load = maxwell_history(scheme, 1000.0, 0.0, v, 200);
        assert!(is_monotone(&load, true), "{scheme:?} loading monotone");
        assert!(
            load.iter().all(|f| *f >= 0.0 && *f <= eta_v * (1.0 + 1e-12)),
            "{scheme:?} loading bounded by eta v"
        );
        assert!((load.last().unwrap() / eta_v - 1.0).abs() < 1e-2);
    }
}

#[test]
fn maxwell_limits_match_the_bisected_thresholds() {
    // Forward Euler: the step ratio at which relaxation stops being bounded.
    let fe = bisect(1.0, 3.0, |r| relaxation_bounded(MaxwellScheme::ForwardEuler, r));
    let predicted = MaxwellScheme::ForwardEuler.step_limit(MAXWELL_TAU) / MAXWELL_TAU;
    eprintln!("forward-Euler Maxwell: dt/tau bisected {fe:.5}, predicted {predicted}");
    assert!(
        (fe / predicted - 1.0).abs() < LIMIT_TOLERANCE,
        "forward Euler: bisected {fe}, predicted {predicted}"
    );
    // Trapezoidal: the step ratio at which the relaxation starts to alternate in sign.
    let tr = bisect(1.0, 3.0, |r| {
        !changes_sign(&maxwell_history(MaxwellScheme::Trapezoidal, r, 1.0, 0.0, 50))
    });
    let predicted = MaxwellScheme::Trapezoidal.oscillation_limit(MAXWELL_TAU) / MAXWELL_TAU;
    eprintln!("trapezoidal Maxwell, sign oscillation: dt/tau bisected {tr:.5}, predicted {predicted}");
    assert!(
        (tr / predicted - 1.0).abs() < LIMIT_TOLERANCE,
        "trapezoidal: bisected {tr}, predicted {predicted}"
    );
}

// ------------------------------------------------------------------------------------------
// Two-particle Kelvin-Voigt under each integrator
// ------------------------------------------------------------------------------------------

/// The pair of the LAMMPS peer deck: R = 1 mm, rho = 2500 kg/m^3, k_n = 1e4 N/m.
const R: f64 = 1.0e-3;
const K: f64 = 1.0e4;
/// Constant load (N) pressing the spheres together: the spring carries it at u = P/k = 0.1 R,
/// and the oscillation about it (1e-6 of that) stays in contact, so the law stays linear
/// (the unclipped law: the clip never acts on such a small oscillation either, but the
/// unclipped one keeps the test linear by construction).
const LOAD: f64 = 1.0;
const DAMPING_RATIOS: [f64; 3] = [0.0, 0.2, 0.7];

fn mass() -> f64 {
    2500.0 * 4.0 / 3.0 * std::f64::consts::PI * R * R * R
}

fn kelvin_voigt(xi: f64) -> KelvinVoigt {
    KelvinVoigt::new(KelvinVoigtParams {
        stiffness: Stiffness::Constant(K),
        damping: Damping::Ratio(xi),
        no_tension: false,
    })
    .expect("valid Kelvin-Voigt parameters")
}

/// A particle integrator as the tests sweep it: a crate integrator with the law evaluated as
/// it stands, or predicted Verlet with the resolved spring-dashpot.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Scheme {
    Plain(Integrator),
    Resolved,
}

const SCHEMES: [Scheme; 4] = [
    Scheme::Plain(Integrator::SymplecticEuler),
    Scheme::Plain(Integrator::VelocityVerlet),
    Scheme::Plain(Integrator::PredictedVerlet),
    Scheme::Resolved,
];

/// The predicted critical step of `scheme` on the pair at damping ratio `xi`.
fn predicted_step(scheme: Scheme, xi: f64) -> f64 {
    let m_eff = 0.5 * mass();
    match scheme {
        Scheme::Plain(i) => oscillator_critical_step(i, K, 2.0 * xi * (K * m_eff).sqrt(), m_eff),
        Scheme::Resolved => resolved_critical_step(K, m_eff),
    }
}

/// Growth (1000) at which a run counts as divergent and stops: the oscillation is then 1e-3 of
/// the equilibrium overlap, still in contact and linear.
const DIVERGED: f64 = 1e3;
/// Steps of each run.
const STEPS: usize = 4000;

/// Integrates the loaded pair for `n` steps of `dt` from rest at 1e-6 above the equilibrium
/// overlap and returns the growth of the oscillation: the largest deviation from equilibrium
/// over the initial one, stopping once it exceeds [`DIVERGED`] (infinite for a non-finite
/// state).
fn kelvin_voigt_growth(scheme: Scheme, xi: f64, dt: f64, n: usize) -> f64 {
    let law = kelvin_voigt(xi);
    let m = mass();
    let inv_mass = [1.0 / m; 2];
    let u_eq = LOAD / K;
    let mut x = [0.0, 2.0 * R - u_eq * (1.0 + 1e-6)];
    let initial = (2.0 * R - (x[1] - x[0]) - u_eq).abs();
    let (mut v, mut v_force) = ([0.0; 2], [0.0; 2]);
    let step = Step::new(dt, 0.0, 293.0).expect("valid step");
    let integrator = match scheme {
        Scheme::Plain(i) => i,
        Scheme::Resolved => Integrator::PredictedVerlet,
    };
    let evaluate = |x: &[f64; 2], vf: &[f64; 2], previous: f64| -> f64 {
        let u = 2.0 * R - (x[1] - x[0]);
        let kin = Kinematics::new(u, vf[0] - vf[1], R, R, m, m);
        match scheme {
            Scheme::Plain(_) => law.evaluate(&kin, &mut (), &step).total,
            Scheme::Resolved => {
                ResolvedSpringDashpot::new(&law, &kin).force(u, kin.normal_velocity, previous, dt)
            }
        }
    };
    // The contact exists at the start: its force then is the law's point value (at rest).
    let kin = Kinematics::new(2.0 * R - (x[1] - x[0]), 0.0, R, R, m, m);
    let mut force = law.evaluate(&kin, &mut (), &step).total;
    let mut f = [LOAD - force, force - LOAD];
    let mut growth: f64 = 1.0;
    for _ in 0..n {
        integrator.begin_step(dt, &mut x, &mut v, &f, &inv_mass, &mut v_force);
        force = evaluate(&x, &v_force, force);
        f = [LOAD - force, force - LOAD];
        integrator.end_step(dt, &mut v, &f, &inv_mass);
        let deviation = (2.0 * R - (x[1] - x[0]) - u_eq).abs() / initial;
        if !deviation.is_finite() {
            return f64::INFINITY;
        }
        growth = growth.max(deviation);
        if growth > DIVERGED {
            break;
        }
    }
    growth
}

#[test]
fn kelvin_voigt_pair_is_bounded_just_below_the_critical_step_and_divergent_just_above() {
    for scheme in SCHEMES {
        for xi in DAMPING_RATIOS {
            let dt_cr = predicted_step(scheme, xi);
            let below = kelvin_voigt_growth(scheme, xi, 0.98 * dt_cr, STEPS);
            let above = kelvin_voigt_growth(scheme, xi, 1.02 * dt_cr, STEPS);
            // Bounded: never beyond the transient of a non-normal amplification matrix (a
            // factor 1/sqrt(1 - (omega dt/2)^2) ~ 5 undamped at 0.98 dt_cr).
            assert!(below < 10.0, "{scheme:?} xi {xi}: grew by {below} at 0.98 dt_cr");
            assert!(
                above > DIVERGED,
                "{scheme:?} xi {xi}: grew only by {above} at 1.02 dt_cr"
            );
        }
    }
}

#[test]
fn kelvin_voigt_limits_match_the_bisected_thresholds() {
    for scheme in SCHEMES {
        for xi in DAMPING_RATIOS {
            let dt_cr = predicted_step(scheme, xi);
            let found = bisect(0.5 * dt_cr, 1.5 * dt_cr, |dt| {
                kelvin_voigt_growth(scheme, xi, dt, STEPS) <= DIVERGED
            });
            eprintln!(
                "Kelvin-Voigt pair, {scheme:?}, xi {xi}: bisected {found:.5e} s, predicted {dt_cr:.5e} s ({:+.3} %)",
                100.0 * (found / dt_cr - 1.0)
            );
            assert!(
                (found / dt_cr - 1.0).abs() < LIMIT_TOLERANCE,
                "{scheme:?} xi {xi}: bisected {found:e} s, predicted {dt_cr:e} s"
            );
        }
    }
}

#[test]
fn damping_shrinks_the_explicit_limits_but_not_the_resolved_one() {
    let undamped = predicted_step(Scheme::Plain(Integrator::VelocityVerlet), 0.0);
    for xi in [0.2, 0.7] {
        assert!(predicted_step(Scheme::Plain(Integrator::VelocityVerlet), xi) < undamped);
        assert!(
            predicted_step(Scheme::Plain(Integrator::PredictedVerlet), xi)
                < predicted_step(Scheme::Plain(Integrator::VelocityVerlet), xi)
        );
        assert_eq!(predicted_step(Scheme::Resolved, xi), undamped);
    }
}

// ------------------------------------------------------------------------------------------
// The model's own failure: an early sintering neck at the DEM time step
// ------------------------------------------------------------------------------------------

/// Particle radius (m) and initial neck of the sintering pair.
const SINTER_R: f64 = 10e-6;
const EARLY_NECK: f64 = 0.01;
/// A stiff Maxwell spring (N/m), so that the elastic part of the overlap, F_s/k ~ 2e-15 m, is
/// 4e-6 of the initial overlap and the rigid-spring exact solution applies.
const SINTER_K: f64 = 1.0e11;
/// Mass scaling: sets the elastic (DEM) time step to ten relaxation times of the early neck.
const SINTER_MASS_SCALING: f64 = 1.45e4;
/// Run length in s: the neck grows from 0.01 R to about 0.0135 R.
const SINTER_END: f64 = 6.0e-5;

fn sintering(scheme: MaxwellScheme) -> Sintering {
    Sintering::new(SinteringParams {
        stiffness: Stiffness::Constant(SINTER_K),
        scheme,
        ..SinteringParams::default()
    })
    .expect("valid sintering parameters")
}

fn sinter_setup(law: &Sintering) -> PairSetup {
    let kappa = law.neck_kappa(&Kinematics::new(0.0, 0.0, SINTER_R, SINTER_R, 1.0, 1.0));
    PairSetup {
        radii: [SINTER_R, SINTER_R],
        density: 5900.0,
        initial_overlap: (EARLY_NECK * SINTER_R).powi(2) / kappa,
        temperature: Schedule::temperature(1673.0).expect("valid schedule"),
        external_force: Schedule::new("external_force", 0.0, Sign::NonNegative).expect("valid schedule"),
    }
}

/// The DEM time step of the pair: half the elastic critical step of the predicted Verlet
/// integrator on the Maxwell spring with the scaled masses.
fn dem_step(setup: &PairSetup) -> f64 {
    let m = setup.masses(SINTER_MASS_SCALING);
    0.5 * oscillator_critical_step(
        Integrator::PredictedVerlet,
        SINTER_K,
        0.0,
        m[0] * m[1] / (m[0] + m[1]),
    )
}

/// Relaxation time tau = eta/k of the early neck, s.
fn early_tau(law: &Sintering, setup: &PairSetup) -> f64 {
    let kin = setup.kinematics(setup.initial_overlap, 0.0, setup.masses(SINTER_MASS_SCALING));
    let step = Step::new(1e-12, 0.0, 1673.0).expect("valid step");
    law.activate(&kin, &step, 0.0).1.relaxation_time
}

fn options(dt: f64) -> DynamicOptions {
    DynamicOptions {
        integrator: Integrator::PredictedVerlet,
        time_step: Some(dt),
        safety_factor: 0.5,
        mass_scaling: SINTER_MASS_SCALING,
        ..DynamicOptions::default()
    }
}

#[test]
fn forward_euler_sintering_fails_at_the_dem_step_where_the_exponential_scheme_follows_the_exact_neck() {
    let explicit = sintering(MaxwellScheme::ForwardEuler);
    let setup = sinter_setup(&explicit);
    let dt = dem_step(&setup);
    let tau = early_tau(&explicit, &setup);
    assert!(
        tau < 0.2 * dt,
        "tau = {tau:e} s is far below the DEM step {dt:e} s"
    );

    // Forward Euler at the DEM step: |1 - dt/tau| ~ 9 per step, caught within a few steps.
    let mut observed = 0usize;
    let err = pair::dynamic(&setup, &explicit, &options(dt), SINTER_END, |_| observed += 1)
        .expect_err("forward Euler at dt ~ 10 tau must blow up");
    let PairError::Unstable(e) = err else {
        panic!("expected PairError::Unstable, got {err:?}");
    };
    assert_eq!(e.contact, 0);
    assert_eq!(e.law, "sintering");
    assert_eq!(e.dt, dt);
    assert!(
        e.time > 0.0 && e.time <= 10.0 * dt,
        "caught early: t = {:e} s",
        e.time
    );
    assert!(matches!(
        e.symptom,
        Symptom::ForceGrowth | Symptom::NonFinite | Symptom::Overlap
    ));
    assert!(
        e.stable_dt < dt,
        "stable_dt {:e} s must be below dt {dt:e} s",
        e.stable_dt
    );
    // The stable step it names is the forward-Euler limit 2 tau of the early neck.
    assert!(
        (e.stable_dt / (2.0 * tau) - 1.0).abs() < 1e-2,
        "stable_dt {:e} s vs 2 tau {:e} s",
        e.stable_dt,
        2.0 * tau
    );
    assert!(observed >= 1, "the samples before the failure were observed");
    assert!(e.to_string().contains("sintering"));

    // The exponential scheme at the same step follows the exact neck growth.
    let exponential = sintering(MaxwellScheme::Exponential);
    let mut necks = Vec::new();
    let summary = pair::dynamic(&setup, &exponential, &options(dt), SINTER_END, |s| {
        necks.push((s.time, s.neck_radius))
    })
    .expect("the exponential scheme is stable at any dt/tau");
    let kin0 = setup.kinematics(setup.initial_overlap, 0.0, setup.masses(1.0));
    let exact = ExactNeck::new(&exponential, &kin0, 0.0).expect("valid reference");
    let temperature = Schedule::temperature(1673.0).expect("valid schedule");
    let a0 = exact.initial_neck();
    let a_end = summary.last.neck_radius;
    eprintln!(
        "early neck: tau = {tau:.4e} s, DEM step {dt:.4e} s (dt/tau = {:.2}); forward Euler: {e}",
        dt / tau
    );
    assert!(a_end > 1.3 * a0, "the neck grew: {:e} -> {a_end:e}", a0);
    // Growth a - a0 within 0.5 % of the exact growth at every tenth of the run (the inertia of
    // the scaled masses makes the dynamic neck lag by about m*/eta ~ 1e-8 s, the elastic part
    // of the overlap adds 4e-6).
    let mut worst: f64 = 0.0;
    for (t, a) in necks.iter().skip(necks.len() / 10).step_by(necks.len() / 10) {
        let a_exact = exact.neck_at(*t, &temperature);
        let rel = (a - a0) / (a_exact - a0) - 1.0;
        worst = worst.max(rel.abs());
        assert!(rel.abs() < 5e-3, "t = {t:e} s: neck growth off by {rel:e}");
    }
    eprintln!(
        "exponential scheme at the same step: a/R {:.4} -> {:.5}, largest error of the growth a - a0 {worst:.2e}",
        a0 / SINTER_R,
        a_end / SINTER_R
    );
}

#[test]
fn forward_euler_sintering_limit_matches_the_bisected_threshold() {
    let explicit = sintering(MaxwellScheme::ForwardEuler);
    let setup = sinter_setup(&explicit);
    let tau = early_tau(&explicit, &setup);
    // Runs of 400 steps (the neck, and tau, change by 0.1 % in them) from the equilibrium
    // force F_M = F_s at rest: the first update throws F_M to F_s (1 - dt/tau), which then
    // relaxes (|1 - dt/tau| < 1) or grows. Unstable when |F_M| exceeded 10 F_s, the contact
    // opened, or the run failed.
    let stable = |dt: f64| -> bool {
        let (mut first, mut worst, mut open) = (None, 0.0_f64, false);
        let run = pair::dynamic(&setup, &explicit, &options(dt), 400.0 * dt, |s| {
            first.get_or_insert(s.force.viscous);
            worst = worst.max(s.force.viscous.abs());
            open |= s.overlap <= 0.0;
        });
        let scale = first.expect("the initial state is observed");
        run.is_ok() && !open && worst <= 10.0 * scale
    };
    let found = bisect(tau, 4.0 * tau, stable);
    eprintln!(
        "forward-Euler sintering pair (a/R = {EARLY_NECK}): bisected {found:.5e} s, predicted 2 tau = {:.5e} s ({:+.3} %)",
        2.0 * tau,
        100.0 * (found / (2.0 * tau) - 1.0)
    );
    assert!(
        (found / (2.0 * tau) - 1.0).abs() < LIMIT_TOLERANCE,
        "bisected {found:e} s, predicted 2 tau = {:e} s",
        2.0 * tau
    );
}
