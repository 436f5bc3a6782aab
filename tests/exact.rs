//! The exact two-particle reference (`pair::exact`) and the schedules it integrates over
//! (`schedule`), against independent quadratures and tabulated values. Every tolerance is stated
//! at its assertion.

use core::f64::consts::PI;
use sinterdem::material::{NeckLaw, SinteringRadius};
use sinterdem::pair::exact::{
    ExactNeck, SERIES_SWITCH, reduced_time, reduced_time_closed, reduced_time_series,
};
use sinterdem::reference::convergence_order;
use sinterdem::schedule::{Schedule, ScheduleSpec};
use sinterdem::{Kinematics, Sintering, SinteringParams};

/// Relative deviation of `value` from `reference`.
fn rel(value: f64, reference: f64) -> f64 {
    ((value - reference) / reference).abs()
}

/// Composite Simpson rule with `n` (even) intervals.
fn simpson(f: impl Fn(f64) -> f64, a: f64, b: f64, n: usize) -> f64 {
    assert!(n % 2 == 0);
    let h = (b - a) / n as f64;
    let inner: f64 = (1..n)
        .map(|i| {
            let w = if i % 2 == 1 { 4.0 } else { 2.0 };
            w * f(a + i as f64 * h)
        })
        .sum();
    (f(a) + f(b) + inner) * h / 3.0
}

fn law() -> Sintering {
    Sintering::new(SinteringParams::default()).unwrap()
}

/// A contact of radii `r1`, `r2` (m) at overlap `u0` (m); masses do not matter here.
fn contact(r1: f64, r2: f64, u0: f64) -> Kinematics {
    Kinematics::new(u0, 0.0, r1, r2, 1e-11, 1e-11)
}

/// References covering the branches: free and loaded, equal and unequal radii, point contact
/// and a finite initial neck, both neck laws, both sintering radii, a small dihedral angle
/// (large `G a/C`) and a large load (small `G a/C`).
fn cases() -> Vec<(&'static str, ExactNeck)> {
    let r = 10e-6;
    let default = law();
    let geometric = Sintering::new(SinteringParams {
        neck_law: NeckLaw::Geometric,
        sintering_radius: SinteringRadius::Smaller,
        ..SinteringParams::default()
    })
    .unwrap();
    let shallow = Sintering::new(SinteringParams {
        dihedral_angle: 20.0,
        ..SinteringParams::default()
    })
    .unwrap();
    vec![
        (
            "free, equal",
            ExactNeck::new(&default, &contact(r, r, 0.0), 0.0).unwrap(),
        ),
        (
            "1 mN, equal",
            ExactNeck::new(&default, &contact(r, r, 0.0), 1e-3).unwrap(),
        ),
        (
            "free, unequal, a0 > 0",
            ExactNeck::new(&default, &contact(r, 2.5 * r, 1e-9), 0.0).unwrap(),
        ),
        (
            "0.1 N, unequal",
            ExactNeck::new(&default, &contact(0.5 * r, r, 0.0), 0.1).unwrap(),
        ),
        (
            "geometric, smaller R_s",
            ExactNeck::new(&geometric, &contact(r, 3.0 * r, 2e-9), 1e-4).unwrap(),
        ),
        (
            "psi = 20 deg",
            ExactNeck::new(&shallow, &contact(r, r, 0.0), 0.0).unwrap(),
        ),
        (
            "explicit radii",
            ExactNeck::from_radii(&default, 0.5 * r, r, 2e-4, 0.01 * r).unwrap(),
        ),
    ]
}

/// `phi(x)` from 50-digit arithmetic (mpmath, closed form), rounded to the nearest f64.
const PHI_TABLE: [(f64, f64); 8] = [
    (1e-3, 0.166_523_934_412_798_34),
    (0.1, 0.153_529_008_473_289_37),
    (0.5, 0.116_899_747_744_146_22),
    (1.0, 0.090_186_152_773_388_03),
    (1.5, 0.073_466_931_632_447_29),
    (2.0, 0.062_000_849_656_227_45),
    (10.0, 0.017_790_935_438_060_537),
    (1000.0, 0.000_199_750_332_834_326_43),
];

#[test]
fn series_and_closed_form_agree_at_the_switch_to_1e_13() {
    for factor in [1.0, 1.0 - 1e-9, 1.0 + 1e-9, 0.9, 1.1, 1.3] {
        let x = SERIES_SWITCH * factor;
        let (s, c) = (reduced_time_series(x), reduced_time_closed(x));
        assert!(rel(s, c) < 1e-13, "x = {x}: series {s}, closed {c}");
    }
    // The dispatch is continuous across the switch to the same tolerance.
    let below = reduced_time(SERIES_SWITCH);
    let above = reduced_time(SERIES_SWITCH * (1.0 + f64::EPSILON));
    assert!(rel(above, below) < 1e-13);
}

#[test]
fn reduced_time_matches_tabulated_values_to_1e_14() {
    assert_eq!(reduced_time(0.0), 1.0 / 6.0);
    for (x, phi) in PHI_TABLE {
        assert!(rel(reduced_time(x), phi) < 1e-14, "x = {x}");
        if x <= 10.0 {
            // The positive-term series is accurate beyond the switch too (only slower).
            assert!(rel(reduced_time_series(x), phi) < 1e-14, "series at x = {x}");
        }
        if x > SERIES_SWITCH {
            assert!(rel(reduced_time_closed(x), phi) < 1e-14, "closed at x = {x}");
        }
    }
    assert!(reduced_time(-1.0).is_nan() && reduced_time(f64::NAN).is_nan());
}

#[test]
fn theta_of_neck_matches_composite_simpson_of_the_law_to_1e_10() {
    let temperature = 1673.0;
    for (name, exact) in cases() {
        let law = exact.law();
        let r_s = exact.equilibrium_neck() / law.driving_coefficients(1.0).1;
        let kappa = exact.kappa();
        let p = exact.load();
        // d theta/da from the law's own equations: du/dt = (F_s + P)/eta, u = a^2/kappa.
        let dtheta_da = |a: f64| {
            let eta_d = law.viscosity(a, temperature) * law.diffusivity(temperature);
            (2.0 * a / kappa) * eta_d / (law.driving_force(a, r_s) + p)
        };
        let a0 = exact.initial_neck();
        // beyond 1 the plain integral past a_eq, where G a/C > SERIES_SWITCH (closed form)
        for fraction in [1e-3, 0.05, 0.3, 0.7, 1.0, 4.0, 30.0] {
            let a = a0 + fraction * (exact.equilibrium_neck() - a0);
            let reference = simpson(dtheta_da, a0, a, 4000);
            let theta = exact.theta_of_neck(a);
            assert!(
                rel(theta, reference) < 1e-10,
                "{name}, a = {a}: {theta} vs {reference}"
            );
            // and the derivative itself, to rounding
            assert!(rel(exact.theta_derivative(a), dtheta_da(a)) < 1e-13, "{name}");
        }
    }
}

#[test]
fn neck_of_theta_inverts_theta_of_neck_to_1e_13() {
    for (name, exact) in cases() {
        let (a0, a_eq) = (exact.initial_neck(), exact.equilibrium_neck());
        for i in 1..=400 {
            let s = f64::from(i) / 400.0;
            // dense near a0, where the neck grows fastest in relative terms
            let a = a0 + (a_eq - a0) * s.powi(4);
            let back = exact.neck_of_theta(exact.theta_of_neck(a));
            assert!(rel(back, a) < 1e-13, "{name}, a = {a}: {back}");
        }
    }
}

#[test]
fn neck_of_theta_is_clamped_to_the_initial_and_equilibrium_necks() {
    let law = law();
    let exact = ExactNeck::new(&law, &contact(10e-6, 10e-6, 1e-9), 0.0).unwrap();
    let (a0, a_eq, theta_eq) = (
        exact.initial_neck(),
        exact.equilibrium_neck(),
        exact.equilibrium_theta(),
    );
    assert_eq!(exact.neck_of_theta(0.0), a0);
    assert_eq!(exact.neck_of_theta(-1.0), a0);
    assert_eq!(exact.neck_of_theta(theta_eq), a_eq);
    assert_eq!(exact.neck_of_theta(10.0 * theta_eq), a_eq);
    assert_eq!(exact.neck_of_theta(f64::INFINITY), a_eq);
    assert!(exact.neck_of_theta(f64::NAN).is_nan());
    assert!(exact.neck_of_theta(0.999_999 * theta_eq) < a_eq);
    // Starting beyond the equilibrium neck: frozen from the start.
    let past = ExactNeck::from_radii(&law, 5e-6, 10e-6, 0.0, 1.2 * a_eq).unwrap();
    assert_eq!(past.equilibrium_theta(), 0.0);
    assert_eq!(past.neck_of_theta(1e-20), 1.2 * a_eq);
    assert_eq!(
        exact.time_at_neck(1.01 * a_eq, &Schedule::temperature(1673.0).unwrap()),
        f64::INFINITY
    );
}

#[test]
fn early_stage_exponents_are_one_sixth_and_one_third_within_1_percent() {
    let law = law();
    let r = 10e-6;
    let temperature = Schedule::temperature(1673.0).unwrap();
    for load in [0.0, 1e-3] {
        let exact = ExactNeck::new(&law, &contact(r, r, 0.0), load).unwrap();
        // t from 1 ns to 1 ms: six decades, a/R from ~2e-3 to ~2e-2 (free)
        let times: Vec<f64> = (0..=60).map(|i| 1e-9 * 10f64.powf(f64::from(i) / 10.0)).collect();
        let order =
            |f: &dyn Fn(f64) -> f64| convergence_order(&times.iter().map(|&t| (t, f(t))).collect::<Vec<_>>());
        let n_a = order(&|t| exact.neck_at(t, &temperature));
        let n_u = order(&|t| exact.overlap_at(t, &temperature));
        assert!(rel(n_a, 1.0 / 6.0) < 0.01, "load {load}: a ~ t^{n_a}");
        assert!(rel(n_u, 1.0 / 3.0) < 0.01, "load {load}: u ~ t^{n_u}");
        // The prefactor: the exact neck tends to (24 kappa C theta)^(1/6), error ~ x/7.
        let d = law.diffusivity(1673.0);
        for t in [1e-12, 1e-9] {
            let x = exact.driving_slope() * exact.neck_at(t, &temperature) / exact.driving_constant();
            assert!(rel(exact.neck_at(t, &temperature), exact.early_stage_neck(d * t)) < x / 6.0);
            assert!(
                rel(
                    exact.overlap_at(t, &temperature),
                    exact.early_stage_overlap(d * t)
                ) < x / 3.0
            );
        }
    }
    // Equal spheres, Coble neck, no load: a^6 = 192 gamma_s R^2 (1 - cos(psi/2)) D_eff t.
    let exact = ExactNeck::new(&law, &contact(r, r, 0.0), 0.0).unwrap();
    let p = law.params();
    let theta = 1e-40;
    let a6 = 192.0 * p.surface_energy * r * r * (1.0 - (0.5 * p.dihedral_angle.to_radians()).cos()) * theta;
    assert!(rel(exact.early_stage_neck(theta), a6.powf(1.0 / 6.0)) < 1e-14);
}

#[test]
fn neck_grows_monotonically_to_the_equilibrium_neck_and_stays() {
    // a ramp 1273 -> 1673 K over 2 h, then a hold
    let temperature = Schedule::temperature(vec![(0.0, 1273.0), (7200.0, 1673.0)]).unwrap();
    for (_, exact) in cases() {
        let exact = exact.with_start_time(100.0).unwrap();
        let t_eq = exact.equilibrium_time(&temperature);
        assert!(t_eq.is_finite() && t_eq > 100.0);
        assert_eq!(exact.neck_at(50.0, &temperature), exact.initial_neck());
        let mut previous = exact.initial_neck();
        for i in 0..=2000 {
            let t = 100.0 + (t_eq - 100.0) * 1.2 * f64::from(i) / 2000.0;
            let a = exact.neck_at(t, &temperature);
            assert!(a >= previous, "a({t}) = {a} < {previous}");
            assert!(a <= exact.equilibrium_neck());
            previous = a;
        }
        assert_eq!(previous, exact.equilibrium_neck());
        let just_before = exact.neck_at(t_eq * (1.0 - 1e-6), &temperature);
        assert!(just_before < exact.equilibrium_neck());
        assert!(rel(exact.neck_at(t_eq, &temperature), exact.equilibrium_neck()) < 1e-12);
    }
}

#[test]
fn time_at_neck_inverts_neck_at() {
    let temperature = Schedule::temperature(vec![(0.0, 1273.0), (1800.0, 1573.0), (3600.0, 1673.0)]).unwrap();
    for (name, exact) in cases() {
        let t_eq = exact.equilibrium_time(&temperature);
        for fraction in [1e-4, 0.01, 0.2, 0.5, 0.9] {
            let t = fraction * t_eq;
            let a = exact.neck_at(t, &temperature);
            let back = exact.time_at_neck(a, &temperature);
            // the neck is flat in time (a ~ t^(1/6)), so a round trip through a costs ~6x
            assert!(rel(back, t) < 1e-12, "{name}: t = {t}, back {back}");
        }
    }
}

#[test]
fn constant_temperature_integral_is_d_eff_times_t_to_1e_13() {
    let law = law();
    for temp in [293.0, 1273.0, 1673.0] {
        let d = law.diffusivity(temp);
        for schedule in [
            Schedule::temperature(temp).unwrap(),
            Schedule::temperature(vec![(30.0, temp)]).unwrap(),
        ] {
            for (t0, t1) in [(0.0, 1.0), (0.0, 3600.0), (-20.0, 1e5), (1e-9, 2e-9)] {
                let theta = schedule.diffusivity_integral(&law, t0, t1);
                assert!(rel(theta, d * (t1 - t0)) < 1e-13, "T = {temp}, [{t0}, {t1}]");
                let back = schedule.time_of_diffusivity_integral(&law, t0, theta);
                assert!(rel(back - t0, t1 - t0) < 1e-13);
            }
        }
    }
}

#[test]
fn ramp_integral_matches_composite_simpson_to_1e_10() {
    let law = law();
    for (v0, v1, duration) in [
        (1273.0, 1573.0, 1800.0),
        (293.0, 1673.0, 600.0),
        (1673.0, 1273.0, 10.0),
    ] {
        let schedule = Schedule::temperature(vec![(0.0, v0), (duration, v1)]).unwrap();
        let ramp = |t: f64| law.diffusivity(v0 + (v1 - v0) * t / duration);
        for (a, b) in [
            (0.0, duration),
            (0.1 * duration, 0.7 * duration),
            (0.5 * duration, duration),
        ] {
            let reference = simpson(ramp, a, b, 200_000);
            let theta = schedule.diffusivity_integral(&law, a, b);
            assert!(rel(theta, reference) < 1e-10, "{v0} -> {v1}: [{a}, {b}]");
            assert!(rel(schedule.diffusivity_integral(&law, b, a), -reference) < 1e-10);
        }
        // Across the ends: constant parts are exact, the pieces add up.
        let whole = schedule.diffusivity_integral(&law, -50.0, duration + 70.0);
        let parts = 50.0 * law.diffusivity(v0)
            + schedule.diffusivity_integral(&law, 0.0, duration)
            + 70.0 * law.diffusivity(v1);
        assert!(rel(whole, parts) < 1e-14);
    }
}

#[test]
fn integral_is_additive_and_inverts_across_breakpoints() {
    let schedule = Schedule::positive("scale", vec![(0.0, 1.0), (1.0, 3.0), (4.0, 3.0), (5.0, 0.5)]).unwrap();
    let f = |v: f64| v * v;
    // piecewise integrals of a quadratic in t are exact for the Gauss rule
    let exact = (1.0 + 3.0 + 9.0) / 3.0 + 9.0 * 3.0 + (9.0 + 1.5 + 0.25) / 3.0 + 0.25 * 2.0;
    let total = schedule.integral(0.0, 7.0, f);
    assert!(rel(total, exact) < 1e-14);
    let split =
        schedule.integral(0.0, 2.5, f) + schedule.integral(2.5, 4.5, f) + schedule.integral(4.5, 7.0, f);
    assert!(rel(split, total) < 1e-14);
    for target in [0.1, 1.0, 4.0, 20.0, 35.0, exact, 100.0] {
        let t = schedule.time_of_integral(0.0, target, f);
        assert!(
            rel(schedule.integral(0.0, t, f), target) < 1e-13,
            "target {target}: t = {t}"
        );
    }
    assert_eq!(schedule.time_of_integral(2.0, 0.0, f), 2.0);
    assert_eq!(schedule.time_of_integral(2.0, 1.0, |_| 0.0), f64::INFINITY);
}

#[test]
fn schedule_value_is_linear_between_points_and_constant_outside() {
    let s = Schedule::temperature(vec![(10.0, 1000.0), (20.0, 1500.0), (40.0, 1100.0)]).unwrap();
    assert_eq!(s.value(-1e9), 1000.0);
    assert_eq!(s.value(10.0), 1000.0);
    assert_eq!(s.value(15.0), 1250.0);
    assert_eq!(s.value(20.0), 1500.0);
    assert_eq!(s.value(30.0), 1300.0);
    assert_eq!(s.value(40.0), 1100.0);
    assert_eq!(s.value(1e9), 1100.0);
    assert!(s.value(f64::NAN).is_nan());
    assert_eq!(s.breakpoints(), &[(10.0, 1000.0), (20.0, 1500.0), (40.0, 1100.0)]);
    assert!(!s.is_constant());
    let c = Schedule::temperature(1673.0).unwrap();
    assert!(c.is_constant() && c.breakpoints().is_empty());
    assert_eq!(c.value(-3.0), 1673.0);
    assert_eq!(c.spec(), &ScheduleSpec::Constant(1673.0));
}

#[test]
fn schedule_validation_errors_name_the_parameter() {
    let cases: Vec<(Result<Schedule, _>, &str, f64)> = vec![
        (Schedule::temperature(-5.0), "temperature", -5.0),
        (Schedule::temperature(0.0), "temperature", 0.0),
        (Schedule::temperature(f64::INFINITY), "temperature", f64::INFINITY),
        (
            Schedule::temperature(vec![(0.0, 1273.0), (10.0, -1.0)]),
            "temperature",
            -1.0,
        ),
        (
            Schedule::new("external_force", Vec::<(f64, f64)>::new()),
            "external_force",
            0.0,
        ),
        (
            Schedule::new("external_force", vec![(0.0, 1.0), (0.0, 2.0)]),
            "external_force",
            0.0,
        ),
        (
            Schedule::new("external_force", vec![(5.0, 1.0), (4.0, 2.0)]),
            "external_force",
            4.0,
        ),
        (
            Schedule::new("external_force", vec![(f64::INFINITY, 1.0)]),
            "external_force",
            f64::INFINITY,
        ),
        (
            Schedule::non_negative("external_force", vec![(0.0, 0.0), (1.0, -1e-3)]),
            "external_force",
            -1e-3,
        ),
    ];
    for (result, parameter, value) in cases {
        let err = result.unwrap_err();
        assert_eq!(err.parameter, parameter);
        assert_eq!(err.value, value, "{err}");
        assert!(err.to_string().starts_with(parameter), "{err}");
    }
    let err = Schedule::new("temperature", vec![(0.0, f64::NAN)]).unwrap_err();
    assert!(err.parameter == "temperature" && err.value.is_nan());
    let err = Schedule::new("temperature", vec![(f64::NAN, 1.0)]).unwrap_err();
    assert!(err.parameter == "temperature" && err.value.is_nan());
    // Accepted: zero load, negative times, a single point.
    assert!(Schedule::non_negative("external_force", 0.0).is_ok());
    assert!(Schedule::new("external_force", vec![(-10.0, -1.0), (0.0, 1.0)]).is_ok());
    assert!(Schedule::temperature(vec![(3.0, 1673.0)]).is_ok());
}

#[test]
fn exact_neck_validation_errors_name_the_parameter() {
    let law = law();
    let r = 10e-6;
    let name = |e: sinterdem::ParameterError| e.parameter;
    assert_eq!(
        name(ExactNeck::new(&law, &contact(r, r, 0.0), -1.0).unwrap_err()),
        "load"
    );
    assert_eq!(
        name(ExactNeck::new(&law, &contact(r, r, -1e-9), 0.0).unwrap_err()),
        "initial_overlap"
    );
    assert_eq!(
        name(ExactNeck::new(&law, &contact(0.0, r, 0.0), 0.0).unwrap_err()),
        "effective_radius"
    );
    assert_eq!(
        name(ExactNeck::from_radii(&law, r, -r, 0.0, 0.0).unwrap_err()),
        "sintering_radius"
    );
    assert_eq!(
        name(ExactNeck::from_radii(&law, r, r, f64::NAN, 0.0).unwrap_err()),
        "load"
    );
    assert_eq!(
        name(ExactNeck::from_radii(&law, r, r, 0.0, -1e-9).unwrap_err()),
        "initial_neck"
    );
    let ok = ExactNeck::from_radii(&law, r, r, 0.0, 0.0).unwrap();
    assert_eq!(name(ok.with_start_time(f64::NAN).unwrap_err()), "start_time");
}

#[test]
fn coefficients_come_from_the_law() {
    let law = law();
    let r = 10e-6;
    let p = 2e-3;
    let kin = contact(r, 3.0 * r, 4e-9);
    let exact = ExactNeck::new(&law, &kin, p).unwrap();
    let r_s = law.sintering_radius(&kin);
    let gamma = law.params().surface_energy;
    let (a, b) = law.driving_coefficients(r_s);
    assert_eq!(exact.kappa(), law.neck_kappa(&kin));
    assert_eq!(exact.initial_neck(), law.neck_radius(&kin));
    assert_eq!(exact.equilibrium_neck(), law.equilibrium_neck(&kin));
    assert!(rel(exact.driving_constant(), gamma * a + p / PI) < 1e-15);
    assert!(rel(exact.driving_slope(), gamma * b) < 1e-15);
    // F_s + P = pi (C + G a)
    let neck = 0.3 * exact.equilibrium_neck();
    let f = PI * (exact.driving_constant() + exact.driving_slope() * neck);
    assert!(rel(f, law.driving_force(neck, r_s) + p) < 1e-14);
    assert!(rel(exact.overlap_of_neck(exact.initial_neck()), kin.overlap) < 1e-15);
}

#[cfg(feature = "serde")]
#[test]
fn schedule_reads_as_a_number_or_a_table_and_validates() {
    use serde::Deserialize;
    use serde::de::IntoDeserializer;
    use serde::de::value::Error;

    let constant = Schedule::deserialize(IntoDeserializer::<Error>::into_deserializer(1573.0)).unwrap();
    assert_eq!(constant.value(5.0), 1573.0);
    let table = vec![vec![0.0, 1273.0], vec![1800.0, 1573.0]];
    let ramp = Schedule::deserialize(IntoDeserializer::<Error>::into_deserializer(table)).unwrap();
    assert_eq!(ramp.value(900.0), 1423.0);
    let bad = vec![vec![10.0, 1273.0], vec![0.0, 1573.0]];
    let err = Schedule::deserialize(IntoDeserializer::<Error>::into_deserializer(bad)).unwrap_err();
    assert!(err.to_string().contains("schedule"), "{err}");
}
