//! The Maxwell element (MODEL.md §3) against its closed forms: constant-velocity loading,
//! relaxation at a fixed overlap, creep under a constant force, the exactness of the
//! exponential scheme, the measured convergence orders of the other three schemes, and the
//! spring (`eta -> infinity`) and dashpot (`k_n -> infinity`) limits.
//!
//! All runs go through the public law ([`sinterdem::Maxwell`] and `ContactModel::evaluate`),
//! not through the scheme function alone.

mod common;

use approx::assert_relative_eq;
use common::{assert_follows, creep, drive, kin, max_force_error, maxwell, step};
use sinterdem::reference::{
    MaxwellCreep, MaxwellLoading, MaxwellRelaxation, MaxwellSinusoid, MaxwellSolution, convergence_order,
};
use sinterdem::{ContactModel, MaxwellScheme, MaxwellState};

/// Spring k_n in N/m.
const K: f64 = 1e4;
/// Dashpot eta in N s/m: tau = 1e-2 s.
const ETA: f64 = 1e2;
/// tau = eta/k in s.
const TAU: f64 = ETA / K;

const LOADING: MaxwellLoading = MaxwellLoading {
    stiffness: K,
    viscosity: ETA,
    velocity: 1e-6,
    initial_overlap: 1e-9,
};
const RELAXATION: MaxwellRelaxation = MaxwellRelaxation {
    stiffness: K,
    viscosity: ETA,
    initial_force: 1e-3,
    overlap: 2e-7, // 2 F_0/k, so u_v starts at F_0/k > 0
};
/// One period of the path is 4 tau.
const SINUSOID: MaxwellSinusoid = MaxwellSinusoid {
    stiffness: K,
    viscosity: ETA,
    mean_overlap: 2e-7,
    amplitude: 1e-7,
    angular_frequency: core::f64::consts::PI / (2.0 * TAU),
};

/// The state that carries `F_0` at the fixed overlap of [`RELAXATION`].
fn relaxation_start() -> MaxwellState {
    MaxwellState {
        force: RELAXATION.initial_force,
        viscous_displacement: RELAXATION.viscous_displacement(0.0),
    }
}

/// Exponential scheme, constant coefficients: exact to 1e-12 relative at every step, for
/// steps from tau/100 to 5 tau (far beyond every explicit limit), for the force and the viscous
/// displacement, in loading from rest and in relaxation.
#[test]
fn exponential_scheme_is_exact_for_constant_coefficients() {
    let law = maxwell(K, ETA, MaxwellScheme::Exponential);
    for r in [0.01, 0.1, 0.3, 1.0, 5.0] {
        let dt = r * TAU;
        let steps = (10.0 / r).round() as usize; // up to t = 10 tau
        let mut s = MaxwellState::default();
        let history = drive(&law, &mut s, &LOADING, dt, steps);
        assert_follows(&history, &LOADING, 1e-12);
        for x in history {
            assert_relative_eq!(x.force.viscous, LOADING.force(x.t), max_relative = 1e-12);
        }

        let mut s = relaxation_start();
        assert_follows(&drive(&law, &mut s, &RELAXATION, dt, steps), &RELAXATION, 1e-12);
    }
}

/// One step of each scheme has the amplification factor of MODEL.md §3 (relaxation, r = dt/tau
/// from 0.05 to 10; 1e-14 relative), and the reported relaxation time is eta/k (1e-15).
#[test]
fn schemes_have_the_documented_amplification() {
    let amplification = |scheme: MaxwellScheme, r: f64| match scheme {
        MaxwellScheme::ForwardEuler => 1.0 - r,
        MaxwellScheme::Trapezoidal => (1.0 - 0.5 * r) / (1.0 + 0.5 * r),
        MaxwellScheme::BackwardEuler => 1.0 / (1.0 + r),
        MaxwellScheme::Exponential => (-r).exp(),
    };
    for scheme in MaxwellScheme::ALL {
        let law = maxwell(K, ETA, scheme);
        for r in [0.05, 0.5, 1.5, 10.0] {
            let mut s = relaxation_start();
            let f = law.evaluate(&kin(RELAXATION.overlap, 0.0), &mut s, &step(r * TAU, r * TAU));
            let expected = RELAXATION.initial_force * amplification(scheme, r);
            assert_relative_eq!(f.total, expected, max_relative = 1e-14);
            assert_relative_eq!(f.relaxation_time, TAU, max_relative = 1e-15);
        }
    }
}

/// Trapezoidal for dt > 2 tau: A-stable (|amplification| < 1) but the relaxing force changes
/// sign every step (MODEL.md §3); backward Euler and the exponential scheme stay positive and
/// monotone. r = 10, 20 steps; signs are exact, the decay checked as |F_{n+1}| < |F_n|.
#[test]
fn trapezoidal_oscillates_in_sign_beyond_two_tau() {
    let dt = 10.0 * TAU;
    let mut s = relaxation_start();
    let trap = drive(
        &maxwell(K, ETA, MaxwellScheme::Trapezoidal),
        &mut s,
        &RELAXATION,
        dt,
        20,
    );
    let mut previous = RELAXATION.initial_force;
    for x in trap {
        let f = x.force.total;
        assert!(f * previous < 0.0, "no sign change: {f} after {previous}");
        assert!(f.abs() < previous.abs());
        previous = f;
    }
    for scheme in [MaxwellScheme::BackwardEuler, MaxwellScheme::Exponential] {
        let mut s = relaxation_start();
        let mut previous = RELAXATION.initial_force;
        for x in drive(&maxwell(K, ETA, scheme), &mut s, &RELAXATION, dt, 20) {
            let f = x.force.total;
            assert!(f > 0.0 && f < previous, "{}: {f}", scheme.name());
            previous = f;
        }
    }
}

/// Step counts per tau for the convergence studies: tau/10 to tau/1280, over two decades of dt.
const REFINEMENTS: [usize; 8] = [10, 20, 40, 80, 160, 320, 640, 1280];

/// Measured order of `scheme` on `path`: the largest force error over `0 < t <= t_end`
/// (an integer number of tau) for each step of [`REFINEMENTS`], and the least-squares slope of
/// ln(error) against ln(dt).
fn measured_order(
    scheme: MaxwellScheme,
    path: &impl MaxwellSolution,
    start: MaxwellState,
    exact: impl Fn(f64) -> f64,
    taus: usize,
) -> f64 {
    let law = maxwell(K, ETA, scheme);
    let points: Vec<(f64, f64)> = REFINEMENTS
        .iter()
        .map(|&n| {
            let dt = TAU / n as f64;
            let mut s = start;
            let history = drive(&law, &mut s, path, dt, n * taus);
            (dt, max_force_error(&history, &exact))
        })
        .collect();
    assert!(
        points.iter().all(|(_, e)| *e > 0.0),
        "{}: zero error",
        scheme.name()
    );
    convergence_order(&points)
}

/// Measured convergence orders, within 0.1 of the nominal ones (issue 2): forward and
/// backward Euler 1, trapezoidal 2, on constant-velocity loading from rest and on relaxation
/// (both over 2 tau).
#[test]
fn convergence_orders_on_the_closed_forms() {
    for (scheme, nominal) in [
        (MaxwellScheme::ForwardEuler, 1.0),
        (MaxwellScheme::BackwardEuler, 1.0),
        (MaxwellScheme::Trapezoidal, 2.0),
    ] {
        let loading = measured_order(scheme, &LOADING, MaxwellState::default(), |t| LOADING.force(t), 2);
        let relaxation = measured_order(
            scheme,
            &RELAXATION,
            relaxation_start(),
            |t| RELAXATION.force(t),
            2,
        );
        println!(
            "{}: loading order {loading:.4}, relaxation order {relaxation:.4}",
            scheme.name()
        );
        assert!(
            (loading - nominal).abs() <= 0.1,
            "{}: loading order {loading}",
            scheme.name()
        );
        assert!(
            (relaxation - nominal).abs() <= 0.1,
            "{}: relaxation order {relaxation}",
            scheme.name()
        );
    }
}

/// On a path with a varying velocity (harmonic overlap, one period = 4 tau, step-mean
/// velocity as a Verlet code passes it) the orders hold too: forward and backward Euler 1,
/// trapezoidal 2 (within 0.1), and the exponential scheme, exact only for constant
/// coefficients, is second order here (within 0.1).
#[test]
fn convergence_orders_on_a_varying_velocity_path() {
    for (scheme, nominal) in [
        (MaxwellScheme::ForwardEuler, 1.0),
        (MaxwellScheme::BackwardEuler, 1.0),
        (MaxwellScheme::Trapezoidal, 2.0),
        (MaxwellScheme::Exponential, 2.0),
    ] {
        let order = measured_order(
            scheme,
            &SINUSOID,
            MaxwellState::default(),
            |t| SINUSOID.force(t),
            4,
        );
        println!("{}: harmonic-path order {order:.4}", scheme.name());
        assert!((order - nominal).abs() <= 0.1, "{}: order {order}", scheme.name());
    }
}

/// Creep under a constant force F, force-controlled: from the state that carries F at
/// u = F/k with u_v = 0 (the instantaneous elastic response), each step takes the velocity for
/// which the law returns F (see [`common::creep`]). Then u(t) = F/k + F t/eta and
/// u_v(t) = F t/eta (1e-12 relative) and the force stays F (1e-12 relative).
///
/// What this checks: the law's bookkeeping of force, velocity and viscous displacement under
/// force control. It does not measure a discretisation error: every scheme's update is affine
/// in v, so holding F exactly gives v = F/eta in each step for all four, and the closed form is
/// reproduced by each.
#[test]
fn creep_under_constant_force() {
    let model = MaxwellCreep {
        stiffness: K,
        viscosity: ETA,
        force: 1e-3,
    };
    for scheme in MaxwellScheme::ALL {
        let law = maxwell(K, ETA, scheme);
        let u0 = model.overlap(0.0);
        let (mut s, f0) = law.activate(&kin(u0, 0.0), &step(TAU, 0.0), model.force);
        assert_relative_eq!(f0.total, model.force, max_relative = 1e-15);
        assert_eq!(s.viscous_displacement, 0.0); // exact: u0 - F/k with u0 = F/k
        let history = creep(&law, &mut s, u0, model.force, 0.1 * TAU, 100);
        assert_follows(&history, &model, 1e-12);
        for x in history {
            assert_relative_eq!(x.u, model.overlap(x.t), max_relative = 1e-12);
        }
    }
}

/// Spring limit, `eta = INFINITY`: every scheme gives F_M = k (u - u_0) from rest along the
/// harmonic path (1e-12 of k U), u_v stays 0 (to 1e-12 U, the rounding of
/// `v dt - dF/k`) and the relaxation time is infinite.
#[test]
fn infinite_viscosity_gives_a_spring() {
    for scheme in MaxwellScheme::ALL {
        let law = maxwell(K, f64::INFINITY, scheme);
        let mut s = MaxwellState::default();
        let dt = TAU / 7.0;
        for x in drive(&law, &mut s, &SINUSOID, dt, 100) {
            let spring = K * (x.u - SINUSOID.overlap(0.0));
            let f = x.force.total;
            assert!(
                (f - spring).abs() <= 1e-12 * K * SINUSOID.amplitude,
                "{}: {f} vs {spring}",
                scheme.name()
            );
            assert_eq!(x.force.relaxation_time, f64::INFINITY);
            assert!(x.state.viscous_displacement.abs() <= 1e-12 * SINUSOID.amplitude);
        }
    }
}

/// Approach to the spring limit: at constant velocity the Maxwell force falls short of the
/// spring k v t by k v t^2/(2 tau) to first order, so the gap shrinks like 1/eta. Exponential
/// scheme (exact); for eta = 1e4..1e8 (t/tau <= 1e-3) the measured gap agrees with
/// k v t^2/(2 tau) to 1e-3 relative (the next term is t/(3 tau) <= 3.4e-4 of it).
#[test]
fn large_viscosity_approaches_the_spring() {
    let t = 1e-3;
    for eta in [1e4, 1e6, 1e8] {
        let path = MaxwellLoading {
            viscosity: eta,
            ..LOADING
        };
        let mut s = MaxwellState::default();
        let history = drive(
            &maxwell(K, eta, MaxwellScheme::Exponential),
            &mut s,
            &path,
            t / 10.0,
            10,
        );
        let f = history.last().expect("ten steps").force.total;
        let gap = K * path.velocity * t - f;
        assert_relative_eq!(
            gap,
            K * path.velocity * t * t / (2.0 * eta / K),
            max_relative = 1e-3
        );
    }
}

/// Dashpot limit, `k_n -> infinity` (tau -> 0): F = eta v.
/// - L-stable schemes (backward Euler, exponential) with steps far longer than tau
///   (r = dt/tau = 1e8): F = eta v_step at every step along the harmonic path, to 1e-6 of
///   eta max|v| (the lag of the element is of order 1/r).
/// - Every scheme that resolves tau (dt = tau/20) at constant velocity: F = eta v once
///   t = 40 tau, to 1e-12 relative (the transient is below e^-39).
#[test]
fn stiff_spring_gives_a_dashpot() {
    let dt = TAU / 20.0;
    let v_max = SINUSOID.amplitude * SINUSOID.angular_frequency;
    for scheme in [MaxwellScheme::BackwardEuler, MaxwellScheme::Exponential] {
        let k = 1e8 * ETA / dt;
        let law = maxwell(k, ETA, scheme);
        let mut s = MaxwellState::default();
        for x in drive(&law, &mut s, &SINUSOID, dt, 80) {
            let v = SINUSOID.step_velocity(x.t - dt, x.t);
            let f = x.force.total;
            assert!(
                (f - ETA * v).abs() <= 1e-6 * ETA * v_max,
                "{}: {f} vs eta v = {}",
                scheme.name(),
                ETA * v
            );
        }
    }
    for scheme in MaxwellScheme::ALL {
        for k in [1e4, 1e8, 1e12] {
            let tau = ETA / k;
            let path = MaxwellLoading {
                stiffness: k,
                ..LOADING
            };
            let mut s = MaxwellState::default();
            let history = drive(&maxwell(k, ETA, scheme), &mut s, &path, tau / 20.0, 800);
            let f = history.last().expect("800 steps").force.total;
            assert_relative_eq!(f, ETA * LOADING.velocity, max_relative = 1e-12);
        }
    }
}
