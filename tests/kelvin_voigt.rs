//! Kelvin-Voigt compaction law against the closed forms of a two-body head-on collision
//! (docs/model.md §2). Each test says which variant it checks: **unclipped** (tension allowed while
//! `u > 0`, the contact ends when the overlap returns to zero) or **clipped** (no tension, the
//! default, the contact ends when the force returns to zero). The clipped closed form is
//! derived in the docs of [`sinterdem::reference::KelvinVoigtCollision`].

mod common;

use approx::assert_relative_eq;
use common::{collide, touching_pair};
use sinterdem::geometry::{Sphere, sphere_sphere};
use sinterdem::integrate::Integrator;
use sinterdem::material::{Damping, Stiffness};
use sinterdem::reference::KelvinVoigtCollision;
use sinterdem::{ContactModel, KelvinVoigt, KelvinVoigtParams, Kinematics, Step};

/// Damping ratios swept by the collision tests.
const DAMPING_RATIOS: [f64; 5] = [0.05, 0.2, 0.5, 0.7, 0.9];
/// Spring of the collision tests, N/m.
const K: f64 = 1e4;
/// Approach velocity, m/s.
const V0: f64 = 0.1;
/// Bulk steps per (undamped) `1/w0`: `w0 dt = 1e-4`. The predicted Verlet scheme is second
/// order with dashpots, so its error is of order `(w0 dt)^2 = 1e-8`, well inside 1e-6.
const STEPS_PER_RADIAN: f64 = 1e4;
/// Relative tolerance on contact time and restitution.
const TOL: f64 = 1e-6;

fn law(xi: f64, no_tension: bool) -> KelvinVoigt {
    KelvinVoigt::new(KelvinVoigtParams {
        stiffness: Stiffness::Constant(K),
        damping: Damping::Ratio(xi),
        no_tension,
    })
    .expect("valid Kelvin-Voigt parameters")
}

/// The closed-form model of the pair from [`touching_pair`].
fn model(pair: &[Sphere; 2], xi: f64) -> KelvinVoigtCollision {
    KelvinVoigtCollision {
        stiffness: K,
        effective_mass: sphere_sphere(&pair[0], &pair[1]).kinematics.effective_mass,
        damping_ratio: xi,
        approach_velocity: V0,
    }
}

/// Integrates the collision of [`touching_pair`] through the law of damping ratio `xi`,
/// unclipped or clipped, with the predicted Verlet integrator at `w0 dt = 1/STEPS_PER_RADIAN`,
/// and returns what it measured with the closed-form model. The contact ends, unclipped, when
/// the overlap returns to zero and, clipped, when the force does.
fn measure(xi: f64, no_tension: bool) -> (common::CollisionOutcome, KelvinVoigtCollision) {
    let pair = touching_pair(V0);
    let m = model(&pair, xi);
    let dt = 1.0 / (m.omega0() * STEPS_PER_RADIAN);
    let out = collide(
        &law(xi, no_tension),
        Integrator::PredictedVerlet,
        pair,
        dt,
        |g, f| {
            if no_tension {
                f.total <= 0.0
            } else {
                !g.kinematics.in_contact()
            }
        },
    );
    (out, m)
}

/// UNCLIPPED: e = exp(-pi xi/sqrt(1 - xi^2)) and t_c = pi/(w0 sqrt(1 - xi^2)) to 1e-6
/// relative, the contact ending when the overlap returns to zero.
#[test]
fn unclipped_collision_matches_closed_forms() {
    for xi in DAMPING_RATIOS {
        let (out, m) = measure(xi, false);
        assert_relative_eq!(out.contact_time, m.contact_time_unclipped(), max_relative = TOL);
        assert_relative_eq!(out.restitution, m.restitution_unclipped(), max_relative = TOL);
    }
}

/// CLIPPED (the default law): e = exp(-xi (pi - 2 asin xi)/sqrt(1 - xi^2)) and
/// t* = (pi - 2 asin xi)/(w0 sqrt(1 - xi^2)) to 1e-6 relative, the contact ending when the
/// force k u + c v returns to zero (while the overlap is still positive).
#[test]
fn clipped_collision_matches_derived_closed_forms() {
    assert!(
        KelvinVoigtParams::default().no_tension,
        "the default variant is the clipped one"
    );
    for xi in DAMPING_RATIOS {
        let (out, m) = measure(xi, true);
        assert_relative_eq!(out.contact_time, m.contact_time_clipped(), max_relative = TOL);
        assert_relative_eq!(out.restitution, m.restitution_clipped(), max_relative = TOL);
        // The clip ends the contact early with a larger restitution (docs/model.md §2): the
        // difference is far above the 1e-6 tolerance for every xi swept.
        assert!(m.restitution_clipped() > m.restitution_unclipped() * (1.0 + 1e-3));
        assert!(m.contact_time_clipped() < m.contact_time_unclipped() * (1.0 - 1e-3));
    }
}

/// CLIPPED: after the force has returned to zero the bodies fly apart and the law never
/// pushes again, although the overlap is still positive for a while. Checked by continuing a
/// free flight at the separation velocity: the force stays exactly 0 (clip) at every sampled
/// point up to the overlap reaching zero.
#[test]
fn clipped_contact_does_not_reload_after_separation() {
    for xi in DAMPING_RATIOS {
        let m = model(&touching_pair(V0), xi);
        let kv = law(xi, true);
        let t_star = m.contact_time_clipped();
        let (u_star, v_star) = (m.overlap(t_star), m.velocity(t_star));
        assert!(u_star > 0.0 && v_star < 0.0);
        let flight = u_star / -v_star;
        let step = Step::new(1e-6, 0.0, 293.0).expect("step");
        for i in 1..100 {
            let u = u_star + v_star * flight * f64::from(i) / 100.0;
            let kin = Kinematics::new(u, v_star, 1e-3, 1e-3, 1e-3, 3e-3);
            // Exact: the clip returns max(c v, -k u) + k u, which is 0 when c v < -k u.
            assert_eq!(kv.evaluate(&kin, &mut (), &step).total, 0.0);
        }
    }
}

/// The derived clipped closed forms agree with the analytic oscillator they come from:
/// `k u(t*) + c u'(t*) = 0` (to 1e-12 of the initial force `c v0`), the force is positive
/// before `t*` (sampled, exact sign), and `-u'(t*)/v0 = e_clipped` (1e-12 relative).
#[test]
fn clipped_closed_forms_solve_the_oscillator() {
    for xi in DAMPING_RATIOS {
        let m = model(&touching_pair(V0), xi);
        let c = m.damping_coefficient();
        let force = |t: f64| K * m.overlap(t) + c * m.velocity(t);
        let t_star = m.contact_time_clipped();
        assert!(
            force(t_star).abs() <= 1e-12 * c * V0,
            "xi = {xi}: F(t*) = {}",
            force(t_star)
        );
        for i in 0..1000 {
            let t = t_star * f64::from(i) / 1000.0;
            assert!(force(t) > 0.0, "xi = {xi}: force not positive at t = {t}");
        }
        assert_relative_eq!(
            -m.velocity(t_star) / V0,
            m.restitution_clipped(),
            max_relative = 1e-12
        );
        // And the unclipped pair: u(t_c) = 0 (1e-12 of v0/w) and -u'(t_c)/v0 = e (1e-12).
        let t_c = m.contact_time_unclipped();
        assert!(m.overlap(t_c).abs() <= 1e-12 * V0 / m.omega());
        assert_relative_eq!(
            -m.velocity(t_c) / V0,
            m.restitution_unclipped(),
            max_relative = 1e-12
        );
    }
}

/// The undamped contact (xi = 0) is the same for both variants: e = 1 and t_c = pi/w0, to
/// 1e-6 relative.
#[test]
fn undamped_collision_is_elastic_for_both_variants() {
    for no_tension in [false, true] {
        let (out, m) = measure(0.0, no_tension);
        assert_relative_eq!(out.restitution, 1.0, max_relative = TOL);
        assert_relative_eq!(
            out.contact_time,
            core::f64::consts::PI / m.omega0(),
            max_relative = TOL
        );
    }
}

/// Coefficients: `c_n = 2 xi sqrt(m* k_n)` and the linearised Hertz
/// `k_n = 2 E* sqrt(R* u_ref)`, `1/E* = 2 (1 - nu^2)/E`, against hand-computed values
/// (1e-14 relative).
#[test]
fn coefficients_match_hand_computed_values() {
    // Unequal spheres: R* = 1e-3 * 3e-3/4e-3 = 7.5e-4 m, m* = 2e-6 * 6e-6/8e-6 = 1.5e-6 kg.
    let kin = Kinematics::new(1e-7, 0.0, 1e-3, 3e-3, 2e-6, 6e-6);
    let (k, c) = law(0.3, true).coefficients(&kin);
    assert_relative_eq!(k, 1e4, max_relative = 1e-14);
    assert_relative_eq!(c, 2.0 * 0.3 * (1.5e-6f64 * 1e4).sqrt(), max_relative = 1e-14);

    let hertz = KelvinVoigt::new(KelvinVoigtParams {
        stiffness: Stiffness::Hertz {
            youngs_modulus: 200e9,
            poisson_ratio: 0.3,
            reference_overlap: 1e-8,
        },
        damping: Damping::None,
        no_tension: true,
    })
    .expect("valid Hertz parameters");
    // E* = 200e9/(2 * 0.91) = 1.0989011e11 Pa; sqrt(7.5e-4 * 1e-8) = 2.7386128e-6 m.
    let e_star = 200e9 / (2.0 * 0.91);
    let (k, c) = hertz.coefficients(&kin);
    assert_relative_eq!(k, 2.0 * e_star * 2.738_612_787_525_830_6e-6, max_relative = 1e-14);
    assert_eq!(c, 0.0); // exact: no dashpot
}

/// UNCLIPPED vs CLIPPED at one point: a separating contact whose dashpot outweighs the
/// spring pulls (`k u + c v < 0`) only when unclipped; clipped, the dashpot part is limited to
/// `-k u` and the total is 0. Exact values (binary-exact inputs).
#[test]
fn clip_limits_only_the_dashpot() {
    let kin = Kinematics::new(1.0 / 1024.0, -1.0, 1.0, 1.0, 1.0, 1.0);
    let params = |no_tension| KelvinVoigtParams {
        stiffness: Stiffness::Constant(1024.0),
        damping: Damping::Coefficient(4.0),
        no_tension,
    };
    let step = Step::new(1e-3, 0.0, 293.0).expect("step");
    let free = KelvinVoigt::new(params(false))
        .expect("valid")
        .evaluate(&kin, &mut (), &step);
    assert_eq!((free.elastic, free.damping, free.total), (1.0, -4.0, -3.0));
    let clipped = KelvinVoigt::new(params(true))
        .expect("valid")
        .evaluate(&kin, &mut (), &step);
    assert_eq!(
        (clipped.elastic, clipped.damping, clipped.total),
        (1.0, -1.0, 0.0)
    );
}

/// The solver leaves the effective radius NaN for a law that says it does not read it: for
/// every damping variant of the constant stiffness the force is the same bits either way, and
/// the Hertz stiffness says it reads it.
#[test]
fn constant_stiffness_does_not_read_the_effective_radius() {
    let step = Step::new(1e-6, 0.0, 300.0).unwrap();
    for damping in [
        Damping::None,
        Damping::Ratio(0.3),
        Damping::Coefficient(0.05),
        Damping::PerUnitMass(2e4),
    ] {
        for no_tension in [true, false] {
            let law = KelvinVoigt::new(KelvinVoigtParams {
                stiffness: Stiffness::Constant(1e4),
                damping,
                no_tension,
            })
            .unwrap();
            assert!(!law.reads_effective_radius() && !law.has_driving());
            for v in [-1.0, -1e-3, 0.0, 2e-2] {
                let kin = Kinematics::new(1e-6, v, 1e-3, 2e-3, 1e-5, 3e-5);
                let blind = Kinematics {
                    effective_radius: f64::NAN,
                    ..kin
                };
                let (a, b) = (
                    law.evaluate(&kin, &mut (), &step),
                    law.evaluate(&blind, &mut (), &step),
                );
                assert_eq!(a.total.to_bits(), b.total.to_bits());
                assert_eq!(a.damping.to_bits(), b.damping.to_bits());
                assert_eq!(a.dissipation.to_bits(), b.dissipation.to_bits());
                assert_eq!(
                    law.stored_energy(&kin, &(), &a).to_bits(),
                    law.stored_energy(&blind, &(), &b).to_bits()
                );
            }
        }
    }
    let hertz = KelvinVoigt::new(KelvinVoigtParams {
        stiffness: Stiffness::Hertz {
            youngs_modulus: 1e9,
            poisson_ratio: 0.3,
            reference_overlap: 1e-7,
        },
        ..KelvinVoigtParams::default()
    })
    .unwrap();
    assert!(hertz.reads_effective_radius());
}
