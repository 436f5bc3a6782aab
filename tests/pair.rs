//! Verification of the two-particle studies: the quasi-static and the dynamic pair
//! models against the exact quasi-static neck growth (`pair::exact`, docs/model.md §6), the
//! early-stage exponents, the blend from compaction into sintering, and the `sinter_pair`
//! configuration errors. Every tolerance is stated at its assertion; the measured values are
//! printed (`cargo test --test pair -- --nocapture`).
//!
//! **What is compared.** The sintering law computes the neck from the *total* overlap,
//! `a^2 = kappa u`, and the pair models start the Maxwell branch in equilibrium
//! ([`ContactModel::activate`](sinterdem::ContactModel::activate)), so `u` carries the elastic
//! offset `u_e = F_M/k_n = (F_s + P)/k_n` on top of the viscous displacement `u_v`. The exact
//! reference has a rigid spring (`u = u_v`) and starts from the same total overlap `u0`. Along
//! a quasi-static path `du/dt = du_v/dt + du_e/dt` with `du_v/dt = (F_s + P)/eta(a(u))`, the
//! reference's equation in `u`, and `du_e/dt = (pi gamma_s B/k_n) da/dt`: the total-overlap
//! neck obeys the reference's equation up to the rate factor
//! `1/(1 - eps)`, `eps = kappa pi gamma_s sin(psi/2)/(2 a k_n)` (6e-6 at `a = 0.1 R`,
//! `k_n = 1e7 N/m`), whereas `sqrt(kappa u_v)` differs from it by the whole offset
//! `u_e/(2u)` (1.2e-3 at `a = 0.1 R` for equal spheres under 1 mN). So the tests compare
//! [`Sample::neck_radius`] (from the total overlap, what the law uses) with the reference.

#![cfg(feature = "serde")]

use sinterdem::integrate::Integrator;
use sinterdem::material::{Damping, SinteringRadius, Stiffness};
use sinterdem::pair::exact::ExactNeck;
use sinterdem::pair::{DynamicOptions, PairSetup, QuasiStaticOptions, Sample, dynamic, quasi_static};
use sinterdem::reference::convergence_order;
use sinterdem::schedule::{Schedule, Sign};
use sinterdem::spec::{PairSpec, PairStudy};
use sinterdem::{Blend, KelvinVoigt, KelvinVoigtParams, Kinematics, Ramp, Sintering, SinteringParams};
use std::path::PathBuf;

/// Radius of the particles, m (docs/model.md §7); the unequal pairs take `[R, 2.5 R]`.
const RADIUS: f64 = 10e-6;
/// Density, kg/m^3 (docs/model.md §7).
const DENSITY: f64 = 5900.0;
/// Temperature of the constant-temperature runs, K (docs/model.md §7).
const TEMPERATURE: f64 = 1673.0;
/// The stiff spring of the quasi-static comparisons, N/m.
const STIFF: f64 = 1e7;
/// The constant compressive load of the loaded runs, N (`P/pi` is 5.4 times `gamma_s A`).
const LOAD: f64 = 1e-3;
/// Step tolerance of the quasi-static model in the tight comparisons with the exact solution
/// (the default is 1e-5). The model is third order (local Richardson extrapolation of implicit
/// Euler steps) and its error estimate second order: the global error is proportional to the
/// tolerance and below it (see `quasi_static_error_follows_the_tolerance`).
const QS_TOLERANCE: f64 = 1e-7;

/// docs/model.md §7 with the spring `k` (N/m).
fn law(k: f64) -> Sintering {
    Sintering::new(SinteringParams {
        stiffness: Stiffness::Constant(k),
        ..SinteringParams::default()
    })
    .expect("valid sintering parameters")
}

fn constant_temperature() -> Schedule {
    Schedule::temperature(TEMPERATURE).expect("valid temperature")
}

/// A piecewise-linear heating: 1273 K at t = 0, 1473 K at 1e3 s, 1673 K from 2e5 s on
/// (D_eff rises 70-fold). Every comparison window opens inside the first segment (at 110 to
/// 890 s) and closes in the constant part (after 8.8e5 s).
fn ramped_temperature() -> Schedule {
    Schedule::temperature(vec![(0.0, 1273.0), (1e3, 1473.0), (2e5, 1673.0)]).expect("valid table")
}

fn setup(radii: [f64; 2], initial_overlap: f64, temperature: &Schedule, load: f64) -> PairSetup {
    PairSetup {
        radii,
        density: DENSITY,
        initial_overlap,
        temperature: temperature.clone(),
        external_force: Schedule::new("external_force", load, Sign::NonNegative).expect("valid load"),
    }
}

/// Kinematics at rest at overlap `u` (m); the exact reference uses only radii and overlap.
fn contact(radii: [f64; 2], u: f64) -> Kinematics {
    Kinematics::new(u, 0.0, radii[0], radii[1], 1.0, 1.0)
}

/// `(R_s, a_eq, kappa)` of the contact, m.
fn geometry(law: &Sintering, radii: [f64; 2]) -> (f64, f64, f64) {
    let kin = contact(radii, 0.0);
    (
        law.sintering_radius(&kin),
        law.equilibrium_neck(&kin),
        law.neck_kappa(&kin),
    )
}

// ------------------------------------------------------------------------------------------
// 1. Quasi-static against exact
// ------------------------------------------------------------------------------------------

/// What a comparison with the exact reference measured.
#[derive(Debug)]
struct Deviation {
    /// Largest `|a/a_exact - 1|` over the window.
    worst: f64,
    /// `a_exact/R_s` where it occurred.
    at: f64,
    /// Largest `|sqrt(kappa u_v)/a_exact - 1|` (the neck of the viscous displacement alone).
    worst_viscous: f64,
    /// Samples compared.
    samples: usize,
    /// Smallest and largest `a_exact/R_s` compared.
    range: (f64, f64),
    /// Accepted and rejected steps of the run.
    steps: (u64, u64),
}

/// Runs the pair quasi-statically from the neck `a0 = 0.01 R_s` until the exact neck reaches
/// `0.9 a_eq`, comparing every sample whose exact neck lies in `[0.1 R_s, 0.9 a_eq]`.
fn quasi_static_against_exact(
    law: &Sintering,
    radii: [f64; 2],
    load: f64,
    temperature: &Schedule,
    tolerance: f64,
) -> Deviation {
    let (r_s, a_eq, kappa) = geometry(law, radii);
    let a0 = 0.01 * r_s;
    let u0 = a0 * a0 / kappa;
    let pair = setup(radii, u0, temperature, load);
    let exact = ExactNeck::new(law, &contact(radii, u0), load).expect("valid reference");
    let (lo, hi) = (0.1 * r_s, 0.9 * a_eq);
    let end = exact.time_at_neck(hi, temperature);
    let mut d = Deviation {
        worst: 0.0,
        at: f64::NAN,
        worst_viscous: 0.0,
        samples: 0,
        range: (f64::INFINITY, 0.0),
        steps: (0, 0),
    };
    let options = QuasiStaticOptions {
        tolerance,
        initial_step: None,
    };
    let summary = quasi_static(&pair, law, &options, end, |s: &Sample| {
        let a = exact.neck_at(s.time, temperature);
        if a < lo || a > hi * (1.0 + 1e-12) {
            return;
        }
        let e = (s.neck_radius / a - 1.0).abs();
        if e > d.worst {
            d.worst = e;
            d.at = a / r_s;
        }
        let viscous = (kappa * s.viscous_displacement).sqrt();
        d.worst_viscous = d.worst_viscous.max((viscous / a - 1.0).abs());
        d.samples += 1;
        d.range = (d.range.0.min(a / r_s), d.range.1.max(a / r_s));
    })
    .expect("quasi-static run");
    d.steps = (summary.steps, summary.rejected);
    // The window was covered from end to end: the first sample within a step of its start
    // (the default tolerance takes steps of up to 10 % of the time), the last at its end.
    assert!(
        d.range.0 < 0.11 && d.range.1 > 0.9 * a_eq / r_s * (1.0 - 1e-9),
        "{d:?}"
    );
    assert!(d.samples >= 10, "{d:?}");
    d
}

/// Both temperature histories for one pair and load: within the default tolerance (1e-5)
/// relative at it, and within 1e-5 at [`QS_TOLERANCE`], where the elastic part of the overlap
/// dominates.
fn check_quasi_static(name: &str, law: &Sintering, radii: [f64; 2], load: f64) {
    let default = QuasiStaticOptions::default().tolerance;
    for (history, temperature) in [
        ("constant", constant_temperature()),
        ("ramped", ramped_temperature()),
    ] {
        for (tolerance, bound) in [(default, default), (QS_TOLERANCE, 1e-5)] {
            let d = quasi_static_against_exact(law, radii, load, &temperature, tolerance);
            println!(
                "quasi-static {name}, {history} T, tolerance {tolerance:.0e}: max |a/a_exact - 1| = \
                 {:.3e} at a/R_s = {:.3} ({} samples over a/R_s in [{:.3}, {:.3}], {} steps, {} \
                 rejected); neck of u_v alone: {:.3e}",
                d.worst, d.at, d.samples, d.range.0, d.range.1, d.steps.0, d.steps.1, d.worst_viscous
            );
            // Over a/R_s in [0.1, 0.9 a_eq/R_s], k_n = 1e7 N/m: the aim was 1e-4; the default
            // tolerance gives below it (measured at most 2.0e-6); at the tight one the elastic
            // part of the overlap bounds what can be asked (`eps` of the module documentation
            // is 6e-6 at a = 0.1 R; measured at most 1.7e-6).
            assert!(
                d.worst <= bound,
                "{name}, {history}, tolerance {tolerance:e}: {d:?}"
            );
        }
    }
}

#[test]
fn quasi_static_free_equal_matches_exact() {
    check_quasi_static("free, equal", &law(STIFF), [RADIUS, RADIUS], 0.0);
}

#[test]
fn quasi_static_free_unequal_matches_exact() {
    check_quasi_static("free, unequal", &law(STIFF), [RADIUS, 2.5 * RADIUS], 0.0);
}

#[test]
fn quasi_static_loaded_equal_matches_exact() {
    check_quasi_static("1 mN, equal", &law(STIFF), [RADIUS, RADIUS], LOAD);
}

#[test]
fn quasi_static_loaded_unequal_matches_exact() {
    check_quasi_static("1 mN, unequal", &law(STIFF), [RADIUS, 2.5 * RADIUS], LOAD);
}

/// With the default `R_s = 2 R*` and the Coble neck (`kappa = 2 R_s`) an unequal pair is the
/// equal pair of radius `2 R*` on another time scale; `R_s = min(r_i, r_j)` breaks that
/// similarity (`kappa = 4 R*` is then 2.86 R_s).
#[test]
fn quasi_static_unequal_smaller_sintering_radius_matches_exact() {
    let law = Sintering::new(SinteringParams {
        stiffness: Stiffness::Constant(STIFF),
        sintering_radius: SinteringRadius::Smaller,
        ..SinteringParams::default()
    })
    .expect("valid sintering parameters");
    check_quasi_static("free, unequal, R_s = min r", &law, [RADIUS, 2.5 * RADIUS], 0.0);
    check_quasi_static("1 mN, unequal, R_s = min r", &law, [RADIUS, 2.5 * RADIUS], LOAD);
}

/// What the tolerance means: on a pair whose spring is stiff enough that the model's own
/// error dominates (k_n = 1e9 N/m, free, equal radii), the worst neck error over the window is
/// below the tolerance and falls with the step count at second order or better.
#[test]
fn quasi_static_error_follows_the_tolerance() {
    let (radii, temperature) = ([RADIUS, RADIUS], constant_temperature());
    let mut points = Vec::new();
    for tolerance in [1e-4, 1e-5, 1e-6, 1e-7] {
        let d = quasi_static_against_exact(&law(100.0 * STIFF), radii, 0.0, &temperature, tolerance);
        println!(
            "quasi-static free, equal, k_n = 1e9 N/m, tolerance {tolerance:.0e}: {} steps ({} \
             rejected), max |a/a_exact - 1| = {:.3e} at a/R_s = {:.3} (error/tolerance {:.2})",
            d.steps.0,
            d.steps.1,
            d.worst,
            d.at,
            d.worst / tolerance
        );
        // The global error stays below the (per-step) tolerance.
        assert!(d.worst <= tolerance, "tolerance {tolerance:e}: {d:?}");
        points.push((1.0 / d.steps.0 as f64, d.worst));
    }
    let order = convergence_order(&points);
    println!("order of the worst error in the step count: {order:.3}");
    assert!(order >= 1.9, "{points:?}: order {order}");
}

// ------------------------------------------------------------------------------------------
// 1b. The main job's pair (`sinterdem pair` without options)
// ------------------------------------------------------------------------------------------

/// What a quasi-static run of the main job's study measured.
#[derive(Debug)]
struct MainJobRun {
    steps: u64,
    rejected: u64,
    /// Final neck, m.
    neck: f64,
    /// Final `a/a_exact - 1`, the exact neck started (as `sinterdem pair` starts it) at the last
    /// step before the end of the blend, from the model's overlap there.
    deviation: f64,
}

/// The main job's study (`PairSpec::default()`, the `sinterdem pair` default), with the spring
/// `stiffness` (N/m) if given, solved quasi-statically at `tolerance`.
fn main_job(stiffness: Option<f64>, tolerance: f64) -> MainJobRun {
    let mut spec = PairSpec::default();
    if let Some(k) = stiffness {
        spec.contact.stiffness = k;
    }
    let study = spec.build().expect("the built-in study");
    let (kv, sintering, ramp) = study.laws();
    let blend = Blend::new(kv, sintering, ramp.expect("the built-in study blends")).expect("valid ramp");
    let t0 = study.sintering_start() + study.transition_time();
    let mut options = study.quasi_static_options();
    options.tolerance = tolerance;
    let mut start = None;
    let summary = quasi_static(
        &study.setup(),
        &blend,
        &options,
        study.end_time(),
        |s: &Sample| {
            if s.time <= t0 {
                start = Some(*s);
            }
        },
    )
    .expect("quasi-static run");
    let start: Sample = start.expect("a step before the end of the blend");
    let load = study.constant_load().expect("a constant load");
    let exact = ExactNeck::new(&sintering, &contact(study.setup().radii, start.overlap), load)
        .and_then(|e| e.with_start_time(start.time))
        .expect("valid reference");
    let a = exact.neck_at(study.end_time(), &study.temperature());
    MainJobRun {
        steps: summary.steps,
        rejected: summary.rejected,
        neck: summary.last.neck_radius,
        deviation: summary.last.neck_radius / a - 1.0,
    }
}

/// The aims on the main job's pair: within 1e-4 of `pair::exact` in at most 300 steps (at
/// the default tolerance), and within 1e-6 in at most 3000.
///
/// With the study's spring (1e6 N/m) the converged model itself differs from the rigid-spring
/// `pair::exact` by the elastic part of the overlap, measured +2.47e-6 at the end: there the
/// second aim is checked against the converged model (tolerance 1e-8), and against
/// `pair::exact` on the same study with a spring of 1e9 N/m, where that part is 1000 times
/// smaller.
#[test]
fn main_job_meets_the_step_aims() {
    let default = QuasiStaticOptions::default().tolerance;
    let run = main_job(None, default);
    println!(
        "main job, default tolerance {default:.0e}: {} steps ({} rejected), a/a_exact - 1 = {:+.3e}",
        run.steps, run.rejected, run.deviation
    );
    assert!(run.steps <= 300 && run.deviation.abs() <= 1e-4, "{run:?}");

    let converged = main_job(None, 1e-8);
    let tight = main_job(None, 1e-6);
    let own = tight.neck / converged.neck - 1.0;
    println!(
        "main job, tolerance 1e-6: {} steps, a/a_converged - 1 = {own:+.3e}; converged \
         (tolerance 1e-8, {} steps) against pair::exact: {:+.3e}",
        tight.steps, converged.steps, converged.deviation
    );
    assert!(
        tight.steps <= 3000 && own.abs() <= 1e-6,
        "{tight:?} {converged:?}"
    );
    // The floor is the elastic part: 1e-6 to 5e-6 with the study's spring ...
    assert!((1e-6..5e-6).contains(&converged.deviation), "{converged:?}");

    let stiff = main_job(Some(1e9), 1e-6);
    println!(
        "main job with k_n = 1e9 N/m, tolerance 1e-6: {} steps ({} rejected), a/a_exact - 1 = {:+.3e}",
        stiff.steps, stiff.rejected, stiff.deviation
    );
    // ... and with a stiff spring the model meets pair::exact itself.
    assert!(stiff.steps <= 3000 && stiff.deviation.abs() <= 1e-6, "{stiff:?}");
}

/// The convergence order measured by a tolerance sweep on the main job's pair: the final
/// neck's error against the converged model falls with the step count at second order or
/// better, and stays below the tolerance.
#[test]
fn main_job_converges_at_second_order_or_better() {
    let converged = main_job(None, 1e-9);
    let mut points = Vec::new();
    for tolerance in [1e-4, 1e-5, 1e-6, 1e-7] {
        let run = main_job(None, tolerance);
        let error = run.neck / converged.neck - 1.0;
        println!(
            "main job, tolerance {tolerance:.0e}: {} steps, a/a_converged - 1 = {error:+.3e} \
             (error/tolerance {:.2})",
            run.steps,
            error.abs() / tolerance
        );
        assert!(error.abs() <= tolerance, "tolerance {tolerance:e}: {run:?}");
        points.push((1.0 / run.steps as f64, error));
    }
    let order = convergence_order(&points);
    println!("order of the final error in the step count: {order:.3}");
    assert!(order >= 1.9, "{points:?}: order {order}");
}

// ------------------------------------------------------------------------------------------
// 2. Dynamic against exact
// ------------------------------------------------------------------------------------------

/// Time scale `s_t` on `D_eff` of the dynamic runs: one simulated second is 1e6 s of
/// sintering (about 11.6 days), so the free run to `0.9 a_eq` takes 4.1 simulated seconds.
const TIME_SCALE: f64 = 1e6;
/// Spring of the dynamic runs, N/m: `eps` (module documentation) is below 2.5e-5 over the
/// window, and `F/k_n` at most 0.4 % of the overlap.
const DYNAMIC_STIFFNESS: f64 = 1e6;
/// Automatic time steps in the exact time `t_lo` at which the window opens: the mass scaling
/// is chosen so that `dt = t_lo/STEPS_TO_WINDOW` (`dt = 1/omega` with the default safety 0.5).
const STEPS_TO_WINDOW: f64 = 1000.0;

/// What a dynamic comparison measured.
#[derive(Debug)]
struct DynamicDeviation {
    worst: f64,
    at: f64,
    samples: usize,
    /// Largest `|F - P|/F_s = m* |d^2u/dt^2|/F_s` over the window.
    inertia: f64,
    /// [`Summary::max_kinetic_ratio`](sinterdem::pair::Summary).
    kinetic_ratio: f64,
    mass_scaling: f64,
    dt: f64,
    tau: (f64, f64),
    steps: u64,
    end: f64,
}

/// The dynamic pair (equal radii, exponential Maxwell scheme, no damping, predicted Verlet)
/// from rest at the neck `0.2 R`, compared with the exact neck for `a_exact/R` in
/// `[0.25, 0.9 a_eq/R]`, in scaled time.
///
/// The run starts at rest (`v = 0`) in force balance, while the quasi-static solution already
/// moves: the dashpot unloads the spring within a few `tau` and the masses take up the creep
/// rate, an elastic start-up transient with out-of-balance forces of order `F_s`. The window
/// opens once the neck has grown from `0.2 R` to `0.25 R`, after that transient. Over the
/// window the inertia error of the neck is first order in `m*` (measured: it scales with the
/// mass scaling), and the cost goes as `sqrt(1/m*)`: the time step is constant (constant
/// `k_n`, no damping), and the run spans about 2000 times the window's opening time.
fn dynamic_against_exact(load: f64) -> DynamicDeviation {
    let law = Sintering::new(SinteringParams {
        stiffness: Stiffness::Constant(DYNAMIC_STIFFNESS),
        time_scale: TIME_SCALE,
        elastic_damping: Damping::None,
        ..SinteringParams::default()
    })
    .expect("valid sintering parameters");
    let radii = [RADIUS, RADIUS];
    let temperature = constant_temperature();
    let (r_s, a_eq, kappa) = geometry(&law, radii);
    let a0 = 0.2 * r_s;
    let u0 = a0 * a0 / kappa;
    let pair = setup(radii, u0, &temperature, load);
    // The law's D_eff contains the time scale, so the reference runs in scaled time too.
    let exact = ExactNeck::new(&law, &contact(radii, u0), load).expect("valid reference");
    let (lo, hi) = (0.25 * r_s, 0.9 * a_eq);
    let t_lo = exact.time_at_neck(lo, &temperature);
    let end = exact.time_at_neck(hi, &temperature);
    // dt = sqrt(M m*/k_n) = t_lo/STEPS_TO_WINDOW.
    let m_star = pair.masses(1.0)[0] / 2.0;
    let dt = t_lo / STEPS_TO_WINDOW;
    let mass_scaling = dt * dt * DYNAMIC_STIFFNESS / m_star;
    let options = DynamicOptions {
        integrator: Integrator::PredictedVerlet,
        time_step: None,
        safety_factor: 0.5,
        mass_scaling,
        ..DynamicOptions::default()
    };
    let mut d = DynamicDeviation {
        worst: 0.0,
        at: f64::NAN,
        samples: 0,
        inertia: 0.0,
        kinetic_ratio: 0.0,
        mass_scaling,
        dt: 0.0,
        tau: (f64::INFINITY, 0.0),
        steps: 0,
        end,
    };
    // The exact neck costs a Newton iteration: it is evaluated at samples 0.2 % apart in time
    // (about 2500 of them), the inertia at every sample.
    let mut next = t_lo;
    let summary = dynamic(&pair, &law, &options, end, |s: &Sample| {
        if s.time < t_lo {
            return;
        }
        d.inertia = d
            .inertia
            .max((s.force.total - s.external_force).abs() / s.force.driving);
        let tau = s.viscosity / DYNAMIC_STIFFNESS;
        d.tau = (d.tau.0.min(tau), d.tau.1.max(tau));
        if s.time >= next || s.time >= end {
            next = s.time * 1.002;
            let a = exact.neck_at(s.time, &temperature);
            let e = (s.neck_radius / a - 1.0).abs();
            if e > d.worst {
                d.worst = e;
                d.at = a / r_s;
            }
            d.samples += 1;
        }
    })
    .expect("dynamic run");
    d.kinetic_ratio = summary.max_kinetic_ratio;
    d.dt = summary.step_range.1;
    d.steps = summary.steps;
    d
}

fn check_dynamic(name: &str, load: f64) {
    let d = dynamic_against_exact(load);
    println!(
        "dynamic {name}: max |a/a_exact - 1| = {:.3e} at a/R = {:.3} ({} samples); mass scaling \
         {:.3e} (time scale {TIME_SCALE:e}; {:.3e} in physical time), dt = {:.3e} s scaled, \
         tau in [{:.3e}, {:.3e}] s, {} steps to t = {:.3} s; max |F - P|/F_s = {:.3e}, \
         max kinetic/elastic = {:.3e}",
        d.worst,
        d.at,
        d.samples,
        d.mass_scaling,
        d.mass_scaling * TIME_SCALE * TIME_SCALE,
        d.dt,
        d.tau.0,
        d.tau.1,
        d.steps,
        d.end,
        d.inertia,
        d.kinetic_ratio
    );
    assert!(d.samples > 1000, "{d:?}");
    // Aim: within 1e-3 of the exact neck.
    assert!(d.worst <= 1e-3, "{name}: {d:?}");
    // Inertia negligible over the window: the out-of-balance force m* d^2u/dt^2 = P - F is at
    // most 1e-3 of the driving force (it changes the dashpot's rate by that fraction).
    assert!(d.inertia <= 1e-3, "{name}: {d:?}");
    // And the kinetic energy (after the first tenth of the run) at most 1e-3 of the elastic.
    assert!(d.kinetic_ratio <= 1e-3, "{name}: {d:?}");
}

#[test]
fn dynamic_free_matches_exact() {
    check_dynamic("free, equal", 0.0);
}

#[test]
fn dynamic_loaded_matches_exact() {
    check_dynamic("1 mN, equal", LOAD);
}

// ------------------------------------------------------------------------------------------
// 3. Early-stage exponents
// ------------------------------------------------------------------------------------------

/// `a ~ t^(1/6)` and `u ~ t^(1/3)` from the quasi-static model (free, equal, k_n = 1e7 N/m,
/// constant temperature), started from the tiny neck `a0 = 1e-4 R` (`u0 = 5e-14 m`) and
/// fitted in log-log over the four decades of time in which the exact neck grows from
/// `0.01 R` to `0.05 R`. There `(a0/a)^6 <= 1e-12`, so the start does not bias the fit; the
/// overlap is fitted as the shrinkage `u - u0`. The exact local exponent is
/// `1/6 + x/42 + O(x^2)`, `x = G a/C <= 0.016`: at most 0.23 % above 1/6.
#[test]
fn early_stage_exponents() {
    let law = law(STIFF);
    let radii = [RADIUS, RADIUS];
    let temperature = constant_temperature();
    let (r_s, _, kappa) = geometry(&law, radii);
    let a0 = 1e-4 * r_s;
    let u0 = a0 * a0 / kappa;
    let pair = setup(radii, u0, &temperature, 0.0);
    let exact = ExactNeck::new(&law, &contact(radii, u0), 0.0).expect("valid reference");
    let (t1, t2) = (
        exact.time_at_neck(0.01 * r_s, &temperature),
        exact.time_at_neck(0.05 * r_s, &temperature),
    );
    let (mut t, mut a, mut u, mut uv, mut a_exact) = (vec![], vec![], vec![], vec![], vec![]);
    let mut viscous0 = f64::NAN;
    quasi_static(&pair, &law, &QuasiStaticOptions::default(), t2, |s: &Sample| {
        if s.time == 0.0 {
            viscous0 = s.viscous_displacement;
        }
        if s.time >= t1 {
            t.push(s.time);
            a.push(s.neck_radius);
            u.push(s.overlap - u0);
            uv.push(s.viscous_displacement - viscous0);
            a_exact.push(exact.neck_at(s.time, &temperature));
        }
    })
    .expect("quasi-static run");
    // Least-squares slopes in log-log.
    let slope = |y: &[f64]| convergence_order(&t.iter().copied().zip(y.iter().copied()).collect::<Vec<_>>());
    let (n_a, n_u, n_uv, n_exact) = (slope(&a), slope(&u), slope(&uv), slope(&a_exact));
    println!(
        "early stage over t in [{t1:.3e}, {t2:.3e}] s ({} samples): a ~ t^{n_a:.6} \
         ({:+.3e} relative to 1/6), u - u0 ~ t^{n_u:.6} ({:+.3e} relative to 1/3), \
         u_v - u_v(0) ~ t^{n_uv:.6}; the exact neck at the same samples ~ t^{n_exact:.6}",
        t.len(),
        6.0 * n_a - 1.0,
        3.0 * n_u - 1.0
    );
    assert!(t.len() > 100);
    assert!(t[t.len() - 1] / t[0] > 1e4); // four decades
    // Aim: n = 1/6 within 1 %, and u ~ t^(1/3) within 1 %.
    assert!((6.0 * n_a - 1.0).abs() <= 0.01, "n_a = {n_a}");
    assert!((3.0 * n_u - 1.0).abs() <= 0.01, "n_u = {n_u}");
    assert!((3.0 * n_uv - 1.0).abs() <= 0.01, "n_uv = {n_uv}");
}

// ------------------------------------------------------------------------------------------
// 4. The blend from compaction into sintering
// ------------------------------------------------------------------------------------------

/// Start of the transition, s.
const SWITCH: f64 = 1.0;
/// End of the blend runs, s.
const BLEND_END: f64 = 1e4;

/// What a blend run measured.
#[derive(Debug)]
struct BlendRun {
    /// Largest `|F - P|/P` over all samples.
    imbalance: f64,
    /// Neck at the last sample before the transition starts, at its end and at the end of the run, m.
    neck_before: f64,
    neck_after_ramp: f64,
    neck_end: f64,
    /// Largest relative decrease of the neck between successive samples after the switch.
    shrink: f64,
    /// Largest `|a/a_exact - 1|` after the transition, against the exact neck started at the
    /// switch from the overlap there, for `a_exact >= 0.1 R`.
    worst: f64,
    steps: u64,
}

/// Kelvin-Voigt (k_n = 1e7 N/m, xi = 0.7, no tension) blended into sintering (k_n = 1e7 N/m)
/// from `t = 1 s` over `duration`, under 1 mN at 1673 K, quasi-statically. The run starts at
/// the overlap `P/k_n`, where the compaction spring carries the load.
fn blend_run(duration: f64) -> BlendRun {
    let kv = KelvinVoigt::new(KelvinVoigtParams {
        stiffness: Stiffness::Constant(STIFF),
        ..KelvinVoigtParams::default()
    })
    .expect("valid Kelvin-Voigt parameters");
    let sintering = law(STIFF);
    let blend = Blend::new(
        kv,
        sintering,
        Ramp::Time {
            start: SWITCH,
            duration,
        },
    )
    .expect("valid ramp");
    let radii = [RADIUS, RADIUS];
    let temperature = constant_temperature();
    let pair = setup(radii, LOAD / STIFF, &temperature, LOAD);
    let options = QuasiStaticOptions {
        tolerance: QS_TOLERANCE,
        initial_step: None,
    };
    let mut samples = Vec::new();
    let summary = quasi_static(&pair, &blend, &options, BLEND_END, |s: &Sample| samples.push(*s))
        .expect("quasi-static run");
    let ramp_end = SWITCH + duration;
    let before = samples
        .iter()
        .rev()
        .find(|s| s.time < SWITCH)
        .expect("samples before");
    let after = samples
        .iter()
        .find(|s| s.time >= ramp_end)
        .expect("samples after");
    let exact = ExactNeck::new(&sintering, &contact(radii, after.overlap), LOAD)
        .and_then(|e| e.with_start_time(after.time))
        .expect("valid reference");
    let (r_s, _, _) = geometry(&sintering, radii);
    let mut run = BlendRun {
        imbalance: 0.0,
        neck_before: before.neck_radius,
        neck_after_ramp: after.neck_radius,
        neck_end: summary.last.neck_radius,
        shrink: 0.0,
        worst: 0.0,
        steps: summary.steps,
    };
    for (i, s) in samples.iter().enumerate() {
        run.imbalance = run.imbalance.max((s.force.total - s.external_force).abs() / LOAD);
        if s.time >= SWITCH && i > 0 {
            run.shrink = run.shrink.max(1.0 - s.neck_radius / samples[i - 1].neck_radius);
        }
        if s.time > after.time {
            let a = exact.neck_at(s.time, &temperature);
            if a >= 0.1 * r_s {
                run.worst = run.worst.max((s.neck_radius / a - 1.0).abs());
            }
        }
    }
    run
}

#[test]
fn blend_balances_the_load_and_the_neck_grows() {
    for (name, duration) in [("sharp switch", 0.0), ("10 s ramp", 10.0)] {
        let run = blend_run(duration);
        println!(
            "blend, {name}: max |F - P|/P = {:.3e}; neck {:.4e} m before, {:.4e} m after the \
             transition, {:.4e} m at {BLEND_END:e} s (largest step-to-step decrease {:.1e}); \
             against the exact neck from the end of the transition: {:.3e} ({} steps)",
            run.imbalance,
            run.neck_before,
            run.neck_after_ramp,
            run.neck_end,
            run.shrink,
            run.worst,
            run.steps
        );
        // The force equals the load at every sample within 1e-9 of P: the balance is solved to
        // a few ulps of the overlap, which is k_n u eps ~ 2e-12 P here (k_n u reaches 9 N).
        assert!(run.imbalance <= 1e-9, "{name}: {run:?}");
        // The neck never shrinks after the switch (rounding aside) ...
        assert!(run.shrink <= 1e-12, "{name}: {run:?}");
        // ... and grows: tenfold by the end of the run, from 0.0045 R at the switch.
        assert!(run.neck_end > 10.0 * run.neck_before, "{name}: {run:?}");
        assert!(run.neck_after_ramp >= run.neck_before, "{name}: {run:?}");
        // After the transition the pair is the exact problem started there (quasi-static
        // tolerance 1e-7 as in the comparisons above, 1e-4 relative for a >= 0.1 R).
        assert!(run.worst <= 1e-4, "{name}: {run:?}");
    }
}

/// The sharp switch is the limit of the ramp: the neck at the end of the run converges to the
/// sharp switch's as the ramp shortens (first order in the ramp length: the Maxwell branch is
/// loaded by a weight that grows from 0 over the ramp).
#[test]
fn blend_ramp_converges_to_the_sharp_switch() {
    let sharp = blend_run(0.0).neck_end;
    let gaps: Vec<f64> = [10.0, 1.0, 0.1]
        .iter()
        .map(|&duration| (blend_run(duration).neck_end / sharp - 1.0).abs())
        .collect();
    println!(
        "blend: final neck of 10 s, 1 s, 0.1 s ramps against the sharp switch: {:.3e}, {:.3e}, {:.3e}",
        gaps[0], gaps[1], gaps[2]
    );
    assert!(gaps[1] < 0.5 * gaps[0] && gaps[2] < 0.5 * gaps[1], "{gaps:?}");
}

// ------------------------------------------------------------------------------------------
// 5. The sinter_pair configuration
// ------------------------------------------------------------------------------------------

/// Writes `text` to a file of its own in the temporary directory and returns its path.
fn config_file(name: &str, text: &str) -> PathBuf {
    let path = std::env::temp_dir().join(format!("sinterdem-pair-{}-{name}.toml", std::process::id()));
    std::fs::write(&path, text).expect("writable temporary directory");
    path
}

/// What a program reading the study at `path` does (the built-in default without one): TOML,
/// then the library's checks, every message prefixed by the file.
fn load_study(path: Option<&std::path::Path>) -> Result<PairStudy, String> {
    let Some(path) = path else {
        return PairSpec::default()
            .build()
            .map_err(|e| format!("built-in default: {e}"));
    };
    let source = path.display();
    let text = std::fs::read_to_string(path).map_err(|e| format!("{source}: cannot read the config: {e}"))?;
    let spec: PairSpec = toml::from_str(&text).map_err(|e| format!("{source}: {e}"))?;
    spec.build().map_err(|e| format!("{source}: {e}"))
}

/// The error message of loading `text` as a config file.
fn config_error(name: &str, text: &str) -> (PathBuf, String) {
    let path = config_file(name, text);
    let message = match load_study(Some(&path)) {
        Ok(_) => panic!("{name}: the config was accepted:\n{text}"),
        Err(m) => m,
    };
    std::fs::remove_file(&path).ok();
    (path, message)
}

fn assert_names(message: &str, parts: &[&str]) {
    for part in parts {
        assert!(
            message.contains(part),
            "{part:?} missing from the message:\n{message}"
        );
    }
}

#[test]
fn config_default_and_issue_example_load() {
    let default = load_study(None).expect("built-in default");
    let (_, _, ramp) = default.laws();
    assert_eq!(
        ramp,
        Some(Ramp::Time {
            start: 1.0,
            duration: 10.0
        })
    );
    // A config that sets every key.
    let text = r#"
[particles]
radii = [5.0e-6, 5.0e-6]
density = 5900.0
initial_overlap = 2.0e-9

[contact]
stiffness = 1.0e4
damping_ratio = 0.7
surface_energy = 1.5
dihedral_angle = 120.0
atomic_volume = 1.1e-29
boundary_diffusion = 5.0e-15
activation_energy = 1.8e5
neck_law = "coble"

[process]
temperature = [[0.0, 1273.0], [1800.0, 1573.0]]
external_force = 0.0
end_time = 3600.0
sintering_start = 0.0
transition_time = 0.0

[numerics]
model = "quasi-static"
maxwell_scheme = "exponential"
time_step = 0.0
mass_scaling = 1.0
tolerance = 1.0e-6
"#;
    let path = config_file("issue", text);
    let cfg = load_study(Some(&path));
    std::fs::remove_file(&path).ok();
    let cfg = cfg.expect("the issue's example config");
    assert_eq!(cfg.setup().radii, [5.0e-6, 5.0e-6]);
    assert_eq!(cfg.temperature().value(900.0), 1423.0);
    assert_eq!(cfg.constant_load(), Some(0.0));
    assert_eq!(cfg.model(), sinterdem::pair::Model::QuasiStatic);
    // No sintering start and no transition: the sintering law from the start.
    assert!(cfg.laws().2.is_none());
    assert_eq!(cfg.law().name(), "sintering");
}

#[test]
fn config_unknown_key_names_file_key_and_valid_keys() {
    let (path, message) = config_error("unknown", "[particles]\ndensity = 5900.0\nradius = 1.0e-5\n");
    println!("unknown key:\n{message}");
    // File, key, the value as written, and the keys that are valid there.
    assert_names(
        &message,
        &[
            &path.display().to_string(),
            "radius",
            "1.0e-5",
            "radii",
            "density",
            "initial_overlap",
        ],
    );
    let (path, message) = config_error("section", "[numerics]\ntolerance = 1e-6\n[solver]\nx = 1\n");
    assert_names(
        &message,
        &[&path.display().to_string(), "solver", "particles", "numerics"],
    );
}

#[test]
fn config_missing_file_names_the_file() {
    let path = std::env::temp_dir().join(format!("sinterdem-pair-{}-absent.toml", std::process::id()));
    let message = match load_study(Some(&path)) {
        Ok(_) => panic!("a missing file was accepted"),
        Err(m) => m,
    };
    println!("missing file:\n{message}");
    assert_names(&message, &[&path.display().to_string(), "cannot read"]);
}

#[test]
fn config_out_of_range_names_file_key_value_and_range() {
    // (section, key as written, value as written, key and value as the message shows them,
    // valid range)
    let cases = [
        ("process", "end_time", "-5.0", "end_time = -5 ", "> 0 s"),
        ("numerics", "tolerance", "0.5", "tolerance = 0.5 ", "(0, 0.1]"),
        ("numerics", "mass_scaling", "0.0", "mass_scaling = 0 ", "> 0"),
        (
            "contact",
            "surface_energy",
            "-1.5",
            "surface_energy = -1.5 ",
            "> 0 J/m^2",
        ),
        (
            "contact",
            "dihedral_angle",
            "200.0",
            "dihedral_angle = 200 ",
            "(0, 180] degrees",
        ),
        (
            "particles",
            "initial_overlap",
            "2.0e-5",
            "initial_overlap = 0.00002 ",
            "(0, min radius) m",
        ),
        (
            "particles",
            "radii",
            "[-1.0e-5, 1.0e-5]",
            "radii[0] = -0.00001 ",
            "> 0 m",
        ),
        (
            "process",
            "temperature",
            "[[0.0, 1273.0], [60.0, -10.0]]",
            "temperature = -10 ",
            "> 0 at every point",
        ),
    ];
    for (section, key, value, shown, range) in cases {
        let (path, message) = config_error(key, &format!("[{section}]\n{key} = {value}\n"));
        println!("{key}: {message}");
        assert_names(
            &message,
            &[
                &path.display().to_string(),
                &format!("[{section}] {shown}"),
                range,
            ],
        );
    }
}
