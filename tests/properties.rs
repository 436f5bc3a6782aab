//! Property-based checks of the contact-law contract.
//!
//! The contract every law promises (finite forces, parts that add up, zero force and an
//! untouched state out of contact, symmetry in the pair, ...) is
//! [`sinterdem::reference::check_contract`]; each law of the crate runs it here, once with its
//! documented parameters on many cases and once for every law drawn by proptest from the
//! strategies below, with physically bounded ranges (radii 1 um to 1 mm, densities 1000 to
//! 20000 kg/m^3, overlaps up to 10 % of the smaller radius, speeds up to 1 m/s, stiffnesses
//! 1e2 to 1e9 N/m, temperatures 300 to 2500 K, ...). A new law joins with one test calling
//! `check_contract`. The properties of one law or of the geometry alone (dissipation over
//! closed cycles, the Maxwell limits, the growth of the driving force, the pair and wall
//! kinematics) are checked by their own property tests.

use glam::DVec3;
use proptest::prelude::*;
use sinterdem::geometry::{Sphere, sphere_sphere, sphere_wall};
use sinterdem::material::{Damping, NeckLaw, SinteringRadius, Stiffness};
use sinterdem::reference::{
    ContractOptions, SplitMix64, check_contract, check_contract_with, illustrative_pair,
};
use sinterdem::{
    Blend, BlendState, ContactModel, KelvinVoigt, KelvinVoigtParams, Kinematics, Maxwell, MaxwellParams,
    MaxwellScheme, MaxwellState, Ramp, Sintering, SinteringParams, Step,
};

// ------------------------------------------------------------------------------------------
// Strategies
// ------------------------------------------------------------------------------------------

/// `lo..hi` uniformly in the logarithm (both > 0).
fn log_uniform(lo: f64, hi: f64) -> impl Strategy<Value = f64> {
    (lo.ln()..hi.ln()).prop_map(f64::exp)
}

/// A sphere: radius 1 um..1 mm, density 1000..20000 kg/m^3, position within 1 mm of the
/// origin, each velocity component within 1 m/s.
fn sphere() -> impl Strategy<Value = Sphere> {
    (
        log_uniform(1e-6, 1e-3),
        1000.0..20000.0f64,
        prop::array::uniform3(-1e-3..1e-3f64),
        prop::array::uniform3(-1.0..1.0f64),
    )
        .prop_map(|(radius, density, x, v)| Sphere {
            position: DVec3::from_array(x),
            velocity: DVec3::from_array(v),
            radius,
            mass: density * 4.0 / 3.0 * core::f64::consts::PI * radius.powi(3),
        })
}

/// Two spheres in any direction of each other, from 20 % of the smaller radius apart to 20 %
/// overlapping.
fn sphere_pair() -> impl Strategy<Value = (Sphere, Sphere)> {
    (
        sphere(),
        sphere(),
        prop::array::uniform3(-1.0..1.0f64)
            .prop_filter("a direction", |d| DVec3::from_array(*d).length() > 0.1),
        -0.2..0.2f64,
    )
        .prop_map(|(i, mut j, d, overlap)| {
            let gap = i.radius + j.radius - overlap * i.radius.min(j.radius);
            j.position = i.position + DVec3::from_array(d).normalize() * gap;
            (i, j)
        })
}

/// A plane wall: a point within 1 mm of the origin, a unit outward normal in any direction and
/// a velocity within 1 m/s per component.
fn wall() -> impl Strategy<Value = (DVec3, DVec3, DVec3)> {
    (
        prop::array::uniform3(-1e-3..1e-3f64),
        prop::array::uniform3(-1.0..1.0f64)
            .prop_filter("a direction", |d| DVec3::from_array(*d).length() > 0.1),
        prop::array::uniform3(-1.0..1.0f64),
    )
        .prop_map(|(p, n, v)| {
            (
                DVec3::from_array(p),
                DVec3::from_array(n).normalize(),
                DVec3::from_array(v),
            )
        })
}

/// Kinematics of two spheres (radius 1 um..1 mm, density 1000..20000 kg/m^3) in contact
/// (overlap in (0, 10 %] of the smaller radius, log-uniform from 1e-9 of it), approaching or
/// separating at up to 1 m/s (0 included).
fn kinematics() -> impl Strategy<Value = Kinematics> {
    (
        sphere(),
        sphere(),
        log_uniform(1e-9, 0.1),
        prop_oneof![Just(0.0), -1.0..1.0f64],
    )
        .prop_map(|(i, j, u, v)| {
            Kinematics::new(u * i.radius.min(j.radius), v, i.radius, j.radius, i.mass, j.mass)
        })
}

/// A spring: a constant 1e2..1e9 N/m, or Hertz linearised with E = 1e8..5e11 Pa,
/// nu = 0..0.49 and u_ref = 1e-9..1e-5 m.
fn stiffness() -> impl Strategy<Value = Stiffness> {
    prop_oneof![
        log_uniform(1e2, 1e9).prop_map(Stiffness::Constant),
        (log_uniform(1e8, 5e11), 0.0..0.49f64, log_uniform(1e-9, 1e-5)).prop_map(|(e, nu, u)| {
            Stiffness::Hertz {
                youngs_modulus: e,
                poisson_ratio: nu,
                reference_overlap: u,
            }
        }),
    ]
}

/// A dashpot: none, a ratio 0..2, a coefficient 0..10 N s/m or 0..1e6 1/s per unit mass.
fn damping() -> impl Strategy<Value = Damping> {
    prop_oneof![
        Just(Damping::None),
        (0.0..2.0f64).prop_map(Damping::Ratio),
        (0.0..10.0f64).prop_map(Damping::Coefficient),
        (0.0..1e6f64).prop_map(Damping::PerUnitMass),
    ]
}

fn kelvin_voigt_params() -> impl Strategy<Value = KelvinVoigtParams> {
    (stiffness(), damping(), any::<bool>()).prop_map(|(stiffness, damping, no_tension)| KelvinVoigtParams {
        stiffness,
        damping,
        no_tension,
    })
}

fn scheme() -> impl Strategy<Value = MaxwellScheme> {
    prop::sample::select(MaxwellScheme::ALL.to_vec())
}

/// Maxwell element: viscosity 1e-3..1e9 N s/m or infinite.
fn maxwell_params() -> impl Strategy<Value = MaxwellParams> {
    (
        stiffness(),
        prop_oneof![4 => log_uniform(1e-3, 1e9), 1 => Just(f64::INFINITY)],
        scheme(),
        damping(),
    )
        .prop_map(|(stiffness, viscosity, scheme, elastic_damping)| MaxwellParams {
            stiffness,
            viscosity,
            scheme,
            elastic_damping,
        })
}

/// Sintering: gamma_s 0.1..5 J/m^2, psi 60..180 deg, Omega 1e-30..1e-28 m^3,
/// delta_b D_0b 1e-20..1e-12 m^3/s, Q 0..6e5 J/mol, time scale 1..1e6.
fn sintering_params() -> impl Strategy<Value = SinteringParams> {
    (
        (stiffness(), scheme(), damping()),
        (0.1..5.0f64, 60.0..=180.0f64),
        (
            prop_oneof![
                Just(SinteringRadius::TwiceEffective),
                Just(SinteringRadius::Smaller)
            ],
            prop_oneof![Just(NeckLaw::Coble), Just(NeckLaw::Geometric)],
        ),
        (
            log_uniform(1e-30, 1e-28),
            log_uniform(1e-20, 1e-12),
            0.0..6e5f64,
            log_uniform(1.0, 1e6),
        ),
    )
        .prop_map(
            |((stiffness, scheme, elastic_damping), (g, psi), (rs, neck), (om, dd, q, ts))| SinteringParams {
                stiffness,
                scheme,
                elastic_damping,
                surface_energy: g,
                dihedral_angle: psi,
                sintering_radius: rs,
                neck_law: neck,
                atomic_volume: om,
                boundary_diffusion: dd,
                activation_energy: q,
                time_scale: ts,
            },
        )
}

/// A step: dt 1e-9..1e-2 s, time 0..1e4 s, temperature 300..2500 K.
fn step() -> impl Strategy<Value = Step> {
    (log_uniform(1e-9, 1e-2), 0.0..1e4f64, 300.0..2500.0f64)
        .prop_map(|(dt, t, temp)| Step::new(dt, t, temp).expect("valid step"))
}

/// A ramp in time (start 0..1e4 s, length 0..1e3 s) or in temperature (start 300..2500 K,
/// span 0..500 K); length 0 (the sharp switch) drawn on its own as well.
fn ramp() -> impl Strategy<Value = Ramp> {
    prop_oneof![
        (0.0..1e4f64, prop_oneof![Just(0.0), 0.0..1e3f64])
            .prop_map(|(start, duration)| Ramp::Time { start, duration }),
        (300.0..2500.0f64, prop_oneof![Just(0.0), 0.0..500.0f64])
            .prop_map(|(start, span)| Ramp::Temperature { start, span }),
    ]
}

/// A Maxwell state: force within 1 N, viscous displacement within 10 um.
fn maxwell_state() -> impl Strategy<Value = MaxwellState> {
    (-1.0..1.0f64, -1e-5..1e-5f64).prop_map(|(force, viscous_displacement)| MaxwellState {
        force,
        viscous_displacement,
    })
}

/// Every law of the crate, built from valid parameters.
struct Laws {
    kv: KelvinVoigt,
    maxwell: Maxwell,
    sintering: Sintering,
    blend: Blend<KelvinVoigt, Sintering>,
}

fn laws() -> impl Strategy<Value = Laws> {
    (
        kelvin_voigt_params(),
        maxwell_params(),
        sintering_params(),
        ramp(),
    )
        .prop_map(|(kv, mx, si, ramp)| {
            let kv = KelvinVoigt::new(kv).expect("valid Kelvin-Voigt");
            let sintering = Sintering::new(si).expect("valid sintering");
            Laws {
                kv,
                maxwell: Maxwell::new(mx).expect("valid Maxwell"),
                sintering,
                blend: Blend::new(kv, sintering, ramp).expect("valid ramp"),
            }
        })
}

impl core::fmt::Debug for Laws {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("Laws")
            .field("kv", self.kv.params())
            .field("maxwell", self.maxwell.params())
            .field("sintering", self.sintering.params())
            .field("ramp", self.blend.ramp())
            .finish()
    }
}

// ------------------------------------------------------------------------------------------
// The contract
// ------------------------------------------------------------------------------------------

/// A Maxwell state a run can carry: force within 1 N, viscous displacement within 10 um.
fn draw_maxwell_state(rng: &mut SplitMix64) -> MaxwellState {
    MaxwellState {
        force: rng.range(-1.0, 1.0),
        viscous_displacement: rng.range(-1e-5, 1e-5),
    }
}

/// A blend state of Kelvin-Voigt into a Maxwell-type law, before or after activation.
fn draw_blend_state(rng: &mut SplitMix64) -> BlendState<(), MaxwellState> {
    BlendState {
        first: (),
        second: draw_maxwell_state(rng),
        active: rng.chance(0.5),
    }
}

/// The default Kelvin-Voigt law (no tension) and the same without the clip.
fn kelvin_voigt(no_tension: bool) -> KelvinVoigt {
    KelvinVoigt::new(KelvinVoigtParams {
        no_tension,
        ..KelvinVoigtParams::default()
    })
    .expect("valid Kelvin-Voigt")
}

/// The sintering law of the illustrative pair.
fn sintering() -> Sintering {
    illustrative_pair().law().expect("valid sintering")
}

/// Kelvin-Voigt into sintering, switched half-way through the times the contract draws
/// (0..1e4 s) over 1e3 s, so that the cases see both laws and the ramp.
fn blend_law() -> Blend<KelvinVoigt, Sintering> {
    let ramp = Ramp::Time {
        start: 5e3,
        duration: 1e3,
    };
    Blend::new(kelvin_voigt(true), sintering(), ramp).expect("valid ramp")
}

/// Options for the laws of the crate at their documented parameters: 4096 cases each.
fn many() -> ContractOptions {
    ContractOptions {
        cases: 4096,
        ..ContractOptions::default()
    }
}

/// The Kelvin-Voigt default declares no tension and dissipation only.
fn clipped() -> ContractOptions {
    ContractOptions {
        no_tension: true,
        dissipative: true,
        ..many()
    }
}

/// A Maxwell element of every scheme, tau = 1e-2 s, with an elastic-rate dashpot.
fn maxwell_law(scheme: MaxwellScheme) -> Maxwell {
    Maxwell::new(MaxwellParams {
        stiffness: Stiffness::Constant(1e4),
        viscosity: 1e2,
        scheme,
        elastic_damping: Damping::Ratio(0.1),
    })
    .expect("valid Maxwell")
}

#[test]
fn kelvin_voigt_contract() {
    check_contract(&kelvin_voigt(true), &clipped()).unwrap();
}

#[test]
fn kelvin_voigt_unclipped_contract() {
    check_contract(
        &kelvin_voigt(false),
        &ContractOptions {
            no_tension: false,
            ..clipped()
        },
    )
    .unwrap();
}

#[test]
fn maxwell_contract() {
    for scheme in MaxwellScheme::ALL {
        check_contract_with(&maxwell_law(scheme), &many(), draw_maxwell_state).unwrap();
    }
}

#[test]
fn sintering_contract() {
    check_contract_with(&sintering(), &many(), draw_maxwell_state).unwrap();
}

#[test]
fn blend_contract() {
    check_contract_with(&blend_law(), &many(), draw_blend_state).unwrap();
}

/// A check of the contract as a proptest failure (with the case, inputs and values).
fn verdict(result: Result<(), sinterdem::reference::ContractViolation>) -> Result<(), TestCaseError> {
    result.map_err(|e| TestCaseError::fail(e.to_string()))
}

// ------------------------------------------------------------------------------------------
// Properties
// ------------------------------------------------------------------------------------------

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    /// Every law drawn from the strategies (each Kelvin-Voigt, Maxwell, sintering and blend
    /// parameter over its range) meets the contract on 8 cases of its own seed, from drawn
    /// Maxwell and blend states.
    #[test]
    fn drawn_laws_meet_the_contract(laws in laws(), seed in any::<u64>()) {
        let options = ContractOptions { cases: 8, seed, ..ContractOptions::default() };
        let kv = ContractOptions {
            no_tension: laws.kv.params().no_tension,
            dissipative: true,
            ..options.clone()
        };
        verdict(check_contract(&laws.kv, &kv))?;
        verdict(check_contract_with(&laws.maxwell, &options, draw_maxwell_state))?;
        verdict(check_contract_with(&laws.sintering, &options, draw_maxwell_state))?;
        verdict(check_contract_with(&laws.blend, &options, draw_blend_state))?;
    }

    /// Swapping i and j: `sphere_sphere` gives the same kinematics (exact: the computation is
    /// symmetric in the two spheres) and the opposite normal (exact). A law sees the pair only
    /// through its kinematics (the contract's "symmetric in the pair"), so every drawn law,
    /// from the same drawn state, gives the same force and state in both orders (exact), and
    /// the forces the caller applies to each particle are the same whichever order the pair
    /// comes in (glam abs_diff_eq, 1e-15 of |F|) and equal and opposite (sum within 1e-15
    /// of |F|).
    #[test]
    fn swapping_the_pair_changes_nothing(
        (i, j) in sphere_pair(),
        laws in laws(),
        state in maxwell_state(),
        step in step(),
    ) {
        let (gij, gji) = (sphere_sphere(&i, &j), sphere_sphere(&j, &i));
        prop_assert_eq!(gij.kinematics, gji.kinematics);
        prop_assert_eq!(gij.normal, -gji.normal);
        let blend = BlendState { first: (), second: state, active: true };
        let forces = |kin: &Kinematics| {
            let (mut m, mut s, mut b) = (state, state, blend);
            [
                (laws.kv.evaluate(kin, &mut (), &step), state),
                (laws.maxwell.evaluate(kin, &mut m, &step), m),
                (laws.sintering.evaluate(kin, &mut s, &step), s),
                (laws.blend.evaluate(kin, &mut b, &step), b.second),
            ]
        };
        let (ij, ji) = (forces(&gij.kinematics), forces(&gji.kinematics));
        prop_assert_eq!(ij, ji);
        for ((a, _), (b, _)) in ij.iter().zip(&ji) {
            let (fa, fb) = (a.total, b.total);
            let tol = 1e-15 * fa.abs();
            // Ordering (i, j): +F n_ij on j, -F n_ij on i. Ordering (j, i): +F n_ji on i, -F n_ji on j.
            let (on_j, on_i) = (fa * gij.normal, -fa * gij.normal);
            prop_assert!(on_j.abs_diff_eq(-fb * gji.normal, tol));
            prop_assert!(on_i.abs_diff_eq(fb * gji.normal, tol));
            prop_assert!((on_i + on_j).abs_diff_eq(DVec3::ZERO, tol));
        }
    }

    /// A wall is the limit of an infinite partner: `sphere_wall` gives the kinematics that
    /// `Kinematics::new` gives with `r_j = m_j = infinity` for the same overlap and velocity
    /// (effective radius and mass to 1 ulp, 2.3e-16 relative: `1/(1/a)` is not always `a`
    /// in floating point; smaller radius exact), and its normal points from the sphere into the
    /// wall (exact).
    #[test]
    fn wall_is_the_infinite_partner_limit(s in sphere(), (point, n, w) in wall()) {
        let g = sphere_wall(&s, point, n, w);
        prop_assert_eq!(g.normal, -n);
        let limit = Kinematics::new(
            g.kinematics.overlap,
            g.kinematics.normal_velocity,
            s.radius,
            f64::INFINITY,
            s.mass,
            f64::INFINITY,
        );
        prop_assert!((limit.effective_radius - g.kinematics.effective_radius).abs() <= 2.3e-16 * s.radius);
        prop_assert!((limit.effective_mass - g.kinematics.effective_mass).abs() <= 2.3e-16 * s.mass);
        prop_assert_eq!(limit.min_radius, g.kinematics.min_radius);
        // The overlap and approach velocity of the wall contact, from their definitions.
        let gap = (s.position - point).dot(n);
        prop_assert!((g.kinematics.overlap - (s.radius - gap)).abs() <= 1e-15 * (s.radius + gap.abs()));
        let v = (s.velocity - w).dot(-n);
        prop_assert!((g.kinematics.normal_velocity - v).abs() <= 1e-15 * (s.velocity - w).length());
    }

    /// Kelvin-Voigt dissipates: the work `W = ∮ F du` done on the contact over a closed path of
    /// the overlap is >= 0, clipped or not, in and out of contact.
    ///
    /// The path is a closed polygon in u (nodes from -30 % to 100 % of 1e-3 of the smaller
    /// radius, segment durations 1e-7..1e-1 s, so the velocity is constant on each segment).
    /// Along a segment the law is piecewise linear in u, with breaks only at u = 0 and at
    /// k u + c v = 0 (its documented equation; k, c from `coefficients`), so the midpoint rule
    /// on the pieces between those breaks, evaluating the law itself, integrates it exactly.
    /// Tolerance: -1e-12 of the gross work `∑ |F| |du|` (rounding). Unclipped and wholly in
    /// contact, W also equals the dashpot's `∑ c v^2 dt` (1e-10 of the gross work). The power
    /// the law reports as dissipated, `damping v`, is >= 0 at every point (exact: clipped or
    /// not, the dashpot part has the sign of v).
    #[test]
    fn kelvin_voigt_dissipates_over_closed_cycles(
        params in kelvin_voigt_params(),
        kin in kinematics(),
        nodes in prop::collection::vec((-0.3..1.0f64, log_uniform(1e-7, 1e-1)), 2..8),
    ) {
        let law = KelvinVoigt::new(params).expect("valid Kelvin-Voigt");
        let (k, c) = law.coefficients(&kin);
        let step = Step::new(1e-6, 0.0, 293.0).expect("valid step");
        let scale = 1e-3 * kin.min_radius;
        let (mut work, mut gross, mut dashpot) = (0.0, 0.0, 0.0);
        for (n, &(frac, duration)) in nodes.iter().enumerate() {
            let (ua, ub) = (frac * scale, nodes[(n + 1) % nodes.len()].0 * scale);
            let v = (ub - ua) / duration;
            dashpot += c * v * v * duration;
            let mut breaks = vec![ua, ub];
            for b in [0.0, -c * v / k] {
                if (b - ua) * (b - ub) < 0.0 {
                    breaks.push(b);
                }
            }
            breaks.sort_by(f64::total_cmp);
            if ub < ua {
                breaks.reverse();
            }
            for p in breaks.windows(2) {
                let mid = Kinematics { overlap: 0.5 * (p[0] + p[1]), normal_velocity: v, ..kin };
                let force = law.evaluate(&mid, &mut (), &step);
                prop_assert!(force.dissipation >= 0.0, "{:?}", force);
                let f = force.total;
                work += f * (p[1] - p[0]);
                gross += (f * (p[1] - p[0])).abs();
            }
        }
        prop_assert!(work >= -1e-12 * gross, "W = {} of gross {}", work, gross);
        let in_contact = nodes.iter().all(|(frac, _)| *frac > 0.0);
        if !params.no_tension && in_contact {
            prop_assert!((work - dashpot).abs() <= 1e-10 * gross, "W = {}, dashpot {}", work, dashpot);
        }
    }

    /// Maxwell limits, along a random velocity history of 1..20 steps from a random state:
    /// - eta = infinity is a spring on the accumulated overlap, F = F_0 + k sum(v dt), for
    ///   every scheme (1e-12 of |F_0| + k sum|v dt|), with u_v unchanged up to the rounding of
///   `v dt - dF/k`, a few ulp of |F|/k per step (1e-14 of |F_0|/k + sum|v dt| over <= 20 steps);
    /// - k_n -> infinity (r = dt/tau = 1e12) is the dashpot F = eta v after each step for the
    ///   L-stable schemes, backward Euler and exponential (1e-9 of |F_0| + eta max|v|).
    #[test]
    fn maxwell_limits(
        kin in kinematics(),
        k in log_uniform(1e2, 1e9),
        eta in log_uniform(1e-3, 1e9),
        scheme in scheme(),
        state in maxwell_state(),
        step in step(),
        velocities in prop::collection::vec(-1.0..1.0f64, 1..20),
    ) {
        let build = |k: f64, eta: f64, scheme| Maxwell::new(MaxwellParams {
            stiffness: Stiffness::Constant(k),
            viscosity: eta,
            scheme,
            elastic_damping: Damping::None,
        }).expect("valid Maxwell");
        let dt = step.dt();

        let spring = build(k, f64::INFINITY, scheme);
        let mut s = state;
        let (mut travel, mut path) = (0.0, 0.0);
        for &v in &velocities {
            let f = spring.evaluate(&Kinematics { normal_velocity: v, ..kin }, &mut s, &step);
            travel += v * dt;
            path += (v * dt).abs();
            let expected = state.force + k * travel;
            prop_assert!((f.total - expected).abs() <= 1e-12 * (state.force.abs() + k * path));
        }
        let drift = (s.viscous_displacement - state.viscous_displacement).abs();
        prop_assert!(drift <= 1e-14 * (state.force.abs() / k + path), "u_v drifted by {}", drift);

        for scheme in [MaxwellScheme::BackwardEuler, MaxwellScheme::Exponential] {
            let dashpot = build(1e12 * eta / dt, eta, scheme);
            let mut s = state;
            let v_max = velocities.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            for &v in &velocities {
                let f = dashpot.evaluate(&Kinematics { normal_velocity: v, ..kin }, &mut s, &step);
                let tol = 1e-9 * (state.force.abs() + eta * v_max);
                prop_assert!((f.total - eta * v).abs() <= tol, "{}: {} vs {}", scheme.name(), f.total, eta * v);
            }
        }
    }

    /// F_s grows with the neck: for 0 < a1 < a2 < a_eq with a2 - a1 >= 1e-3 a_eq,
    /// F_s(a2) - F_s(a1) = pi gamma_s sin(psi/2) (a2 - a1) > 0 (1e-9 relative); through the law,
    /// a larger overlap below the equilibrium neck gives a strictly larger driving force.
    #[test]
    fn driving_force_grows_with_the_neck(
        params in sintering_params(),
        kin in kinematics(),
        x1 in 1e-6..0.9f64,
        t in 0.01..1.0f64,
        step in step(),
    ) {
        let law = Sintering::new(params).expect("valid sintering");
        let (r_s, a_eq) = (law.sintering_radius(&kin), law.equilibrium_neck(&kin));
        // a2 - a1 = (0.999 - x1) t a_eq >= 0.099 * 0.01 a_eq, and a2 <= 0.999 a_eq.
        let (a1, a2) = (x1 * a_eq, (x1 + (0.999 - x1) * t) * a_eq);
        let growth = law.driving_force(a2, r_s) - law.driving_force(a1, r_s);
        let b = (0.5 * params.dihedral_angle.to_radians()).sin();
        let expected = core::f64::consts::PI * params.surface_energy * b * (a2 - a1);
        prop_assert!(growth > 0.0);
        prop_assert!((growth - expected).abs() <= 1e-9 * expected, "{} vs {}", growth, expected);

        // Through the law: overlaps whose necks are a1 and a2 (a = sqrt(kappa u)).
        let kappa = law.neck_kappa(&kin);
        let f = |a: f64| {
            let k = Kinematics { overlap: a * a / kappa, ..kin };
            law.evaluate(&k, &mut MaxwellState::default(), &step).driving
        };
        prop_assert!(f(a2) > f(a1), "{} <= {}", f(a2), f(a1));
    }
}
