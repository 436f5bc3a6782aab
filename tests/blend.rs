//! The compaction-to-sintering transition (docs/model.md §4): the smoothstep weight, the ramp in time
//! and in temperature, the sharp switch, and the continuity of the blended force.
//!
//! The blend under test is Kelvin-Voigt (clipped, k_n = 1e4 N/m, xi = 0.7) into the sintering
//! law of docs/model.md §7 on a contact of two 10 um particles compacted at a constant rate. Next to
//! the blend, the test runs the two laws on their own ("shadows"): the Kelvin-Voigt law on the
//! same kinematics, and a sintering law activated at the same step from the Kelvin-Voigt force.

mod common;

use approx::assert_relative_eq;
use common::kin;
use sinterdem::{
    Blend, BlendState, ContactForce, ContactModel, KelvinVoigt, KelvinVoigtParams, MaxwellState, Ramp,
    Sintering, SinteringParams, Step, smoothstep,
};

/// Initial overlap (m) and compaction rate (m/s) of the contact.
const U0: f64 = 1e-8;
const V: f64 = 1e-10;

fn blend(ramp: Ramp) -> Blend<KelvinVoigt, Sintering> {
    Blend::new(
        KelvinVoigt::new(KelvinVoigtParams::default()).expect("valid Kelvin-Voigt"),
        Sintering::new(SinteringParams::default()).expect("valid sintering"),
        ramp,
    )
    .expect("valid ramp")
}

/// One step of a blend run and of its shadows.
#[derive(Debug, Clone, Copy)]
struct Row {
    /// Weight of the sintering law, computed here from the ramp's definition.
    w: f64,
    blend: ContactForce,
    /// Kelvin-Voigt alone.
    first: ContactForce,
    /// Sintering alone, from the step the blend activates it; before that, the Kelvin-Voigt
    /// force it will start from (so that the bound below holds uniformly).
    second: ContactForce,
}

/// Runs the blend for `steps` steps of `dt` from t = 0 at the constant compaction rate, the
/// temperature given by `temperature(t)`, with `weight(step)` the expected ramp weight.
fn run(
    law: &Blend<KelvinVoigt, Sintering>,
    dt: f64,
    steps: usize,
    temperature: impl Fn(f64) -> f64,
    weight: impl Fn(&Step) -> f64,
) -> Vec<Row> {
    let mut state = BlendState::default();
    let mut shadow: Option<MaxwellState> = None;
    (1..=steps)
        .map(|n| {
            let t = n as f64 * dt;
            let step = Step::new(dt, t, temperature(t)).expect("valid step");
            let k = kin(U0 + V * t, V);
            let blend = law.evaluate(&k, &mut state, &step);
            let first = law.first().evaluate(&k, &mut (), &step);
            let second = match shadow.as_mut() {
                Some(s) => law.second().evaluate(&k, s, &step),
                None if law.ramp().started(&step) => {
                    let (s, f) = law.second().activate(&k, &step, first.total);
                    shadow = Some(s);
                    f
                }
                None => first,
            };
            if let Some(s) = shadow {
                // The blend integrates the sintering state on every step from activation on,
                // also while w is near 0: it is the shadow's state, exactly.
                assert_eq!(state.second, s, "t = {t}");
                assert!(state.active);
            }
            Row {
                w: weight(&step),
                blend,
                first,
                second,
            }
        })
        .collect()
}

/// Checks a run:
/// - the blend is the mix `(1 - w) F_A + w F_B` of its shadows, 1e-12 relative to the force
///   scale (the largest |F_A|, |F_B| of the run);
/// - the step bound: `F = (1 - w) A + w B` gives exactly
///   `F_{n+1} - F_n = (w_{n+1} - w_n)(B_{n+1} - A_{n+1}) + (1 - w_n)(A_{n+1} - A_n) + w_n (B_{n+1} - B_n)`,
///   so `|dF| <= |dw| |F_A - F_B| + (1 - w) |dF_A| + w |dF_B|`, which is tested with a slack of
///   1e-12 of the force scale. No jump beyond what the continuous weight and the laws' own
///   changes allow.
///
/// Returns the largest step change of the blended force.
fn check_continuity(rows: &[Row]) -> f64 {
    let scale = rows
        .iter()
        .map(|r| r.first.total.abs().max(r.second.total.abs()))
        .fold(0.0, f64::max);
    for r in rows {
        let mixed = (1.0 - r.w) * r.first.total + r.w * r.second.total;
        assert!((r.blend.total - mixed).abs() <= 1e-12 * scale, "{r:?}");
    }
    let mut largest = 0.0f64;
    for p in rows.windows(2) {
        let (a, b) = (&p[0], &p[1]);
        let jump = (b.blend.total - a.blend.total).abs();
        let bound = (b.w - a.w).abs() * (b.first.total - b.second.total).abs()
            + (1.0 - a.w) * (b.first.total - a.first.total).abs()
            + a.w * (b.second.total - a.second.total).abs();
        assert!(
            jump <= bound + 1e-12 * scale,
            "jump {jump} > bound {bound} at {b:?}"
        );
        largest = largest.max(jump);
    }
    largest
}

/// w(0) = 0, w(1) = 1, w(1/2) = 1/2 (exact), clamped outside [0, 1] (exact), monotone on a
/// grid of 1001 points.
#[test]
fn smoothstep_end_values() {
    assert_eq!(smoothstep(0.0), 0.0);
    assert_eq!(smoothstep(1.0), 1.0);
    assert_eq!(smoothstep(0.5), 0.5);
    assert_eq!(smoothstep(-3.0), 0.0);
    assert_eq!(smoothstep(7.0), 1.0);
    let grid: Vec<f64> = (0..=1000).map(|i| smoothstep(f64::from(i) / 1000.0)).collect();
    assert!(grid.windows(2).all(|p| p[1] >= p[0]));
}

/// C^1: the one-sided difference quotients at both ends vanish like h (w(h) = 3h^2 - 2h^3, so
/// |w(h) - w(0)|/h <= 3h, with 1e-6 relative for the rounding of w next to 1; from outside
/// they are exactly 0), and the central difference
/// quotient with h = 1e-5 matches w'(s) = 6 s (1 - s) inside and 0 outside to 2h over
/// s in [-0.5, 1.5] (at the joins the quotient is 1.5 h; a jump of w' would show as O(1)).
#[test]
fn smoothstep_is_c1() {
    for h in [1e-2, 1e-3, 1e-4] {
        assert!((smoothstep(h) - smoothstep(0.0)) / h <= 3.0 * h * (1.0 + 1e-6));
        assert!((smoothstep(1.0) - smoothstep(1.0 - h)) / h <= 3.0 * h * (1.0 + 1e-6));
        assert_eq!(smoothstep(-h) - smoothstep(0.0), 0.0);
        assert_eq!(smoothstep(1.0 + h) - smoothstep(1.0), 0.0);
    }
    let h = 1e-5;
    for i in 0..=2000 {
        let s = -0.5 + f64::from(i) / 1000.0;
        let numeric = (smoothstep(s + h) - smoothstep(s - h)) / (2.0 * h);
        let exact = if (0.0..=1.0).contains(&s) {
            6.0 * s * (1.0 - s)
        } else {
            0.0
        };
        assert!(
            (numeric - exact).abs() <= 2.0 * h,
            "s = {s}: {numeric} vs {exact}"
        );
    }
}

/// Asserts `ramp.weight` at `(time, temperature, expected weight)` points to 1e-15 absolute.
fn assert_weights(ramp: &Ramp, points: &[(f64, f64, f64)]) {
    for &(time, temperature, w) in points {
        let step = Step::new(1e-3, time, temperature).expect("valid step");
        let got = ramp.weight(&step);
        assert!(
            (got - w).abs() <= 1e-15,
            "{ramp:?} at t = {time}, T = {temperature}: {got}"
        );
    }
}

/// The ramp in time, s = (t - t_0)/t_tr: 0 before t_0, smoothstep inside, 1 after t_0 + t_tr;
/// in temperature the same with (T - T_0)/span, whatever the time; zero width is the sharp
/// switch, 0 before the start and 1 from it on. All to 1e-15 absolute.
#[test]
fn ramp_in_time_and_in_temperature() {
    let q = smoothstep(0.25);
    let time = Ramp::Time {
        start: 2.0,
        duration: 4.0,
    };
    assert_weights(
        &time,
        &[
            (0.0, 300.0, 0.0),
            (2.0, 300.0, 0.0),
            (3.0, 300.0, q),
            (4.0, 900.0, 0.5),
            (6.0, 300.0, 1.0),
            (9.0, 300.0, 1.0),
        ],
    );
    for t in [0.0, 1.999, 2.0, 7.0] {
        assert_eq!(time.started(&Step::new(1e-3, t, 300.0).expect("step")), t >= 2.0);
    }
    let temperature = Ramp::Temperature {
        start: 1000.0,
        span: 200.0,
    };
    assert_weights(
        &temperature,
        &[
            (0.0, 300.0, 0.0),
            (1e4, 1000.0, 0.0),
            (0.0, 1050.0, q),
            (1e4, 1050.0, q),
            (5.0, 1100.0, 0.5),
            (0.0, 1300.0, 1.0),
        ],
    );
    let sharp = Ramp::Time {
        start: 2.0,
        duration: 0.0,
    };
    assert_weights(&sharp, &[(2.0 - 1e-9, 300.0, 0.0), (2.0, 300.0, 1.0)]);
}

/// Runs `law` at `dt` and at `dt/2` over the same time and checks both runs with
/// `check_continuity`; halving dt must halve the largest step change (ratio <= 0.55): the force
/// is continuous, a jump would not shrink with dt.
fn assert_continuous_under_refinement(
    law: &Blend<KelvinVoigt, Sintering>,
    dt: f64,
    steps: usize,
    temperature: impl Fn(f64) -> f64 + Copy,
    weight: impl Fn(&Step) -> f64 + Copy,
) {
    let coarse = check_continuity(&run(law, dt, steps, temperature, weight));
    let fine = check_continuity(&run(law, 0.5 * dt, 2 * steps, temperature, weight));
    assert!(
        fine <= 0.55 * coarse,
        "largest step change {fine} at dt/2 vs {coarse} at dt"
    );
}

/// Ramp in time (t_0 = 0.5 s, t_tr = 1 s) over 2 s, dt = 10 ms: the blend is the mix of its
/// shadows and obeys the step bound (see `check_continuity`). Halving dt halves the largest
/// step change (ratio <= 0.55): the force is continuous, a jump would not shrink with dt.
#[test]
fn time_ramp_force_is_continuous() {
    let ramp = Ramp::Time {
        start: 0.5,
        duration: 1.0,
    };
    let law = blend(ramp);
    let weight = |s: &Step| smoothstep((s.time() - 0.5) / 1.0);
    assert_continuous_under_refinement(&law, 1e-2, 200, |_| 1673.0, weight);
}

/// Ramp in temperature (T_0 = 1573 K, span 100 K) while heating at 100 K/s from 1473 K, over
/// 3 s, dt = 10 ms: mix of the shadows and step bound as above; halving dt halves the largest
/// step change (ratio <= 0.55).
#[test]
fn temperature_ramp_force_is_continuous() {
    let ramp = Ramp::Temperature {
        start: 1573.0,
        span: 100.0,
    };
    let law = blend(ramp);
    let heating = |t: f64| 1473.0 + 100.0 * t;
    let weight = |s: &Step| smoothstep((s.temperature() - 1573.0) / 100.0);
    assert_continuous_under_refinement(&law, 1e-2, 300, heating, weight);
}

/// Sharp switch (t_tr = 0) at t_0 = 0.5 s, dt = 1 ms. At the activation step the blended force
/// is the Kelvin-Voigt force (1e-12 relative): the sintering state starts from the compaction
/// force. The step bound holds throughout (after activation it reduces to the sintering law's
/// own change). A switch to a sintering state started from rest would instead jump by about
/// F_KV + F_s: that jump is checked to exceed the largest step change of the run 100 times, so
/// the bound does tell a jump apart.
#[test]
fn sharp_switch_is_continuous_at_activation() {
    let law = blend(Ramp::Time {
        start: 0.5,
        duration: 0.0,
    });
    let weight = |s: &Step| if s.time() >= 0.5 { 1.0 } else { 0.0 };
    let dt = 1e-3;
    let rows = run(&law, dt, 1000, |_| 1673.0, weight);
    let largest = check_continuity(&rows);
    let n = rows.iter().position(|r| r.w == 1.0).expect("the switch happens");
    assert_relative_eq!(rows[n].blend.total, rows[n].first.total, max_relative = 1e-12);
    assert!(rows[n].blend.driving > 0.0); // the sintering law is the one acting now

    let step = Step::new(dt, (n + 1) as f64 * dt, 1673.0).expect("valid step");
    let k = kin(U0 + V * step.time(), V);
    let from_rest = law.second().evaluate(&k, &mut MaxwellState::default(), &step);
    let naive_jump = (from_rest.total - rows[n - 1].blend.total).abs();
    assert!(
        naive_jump > 100.0 * largest,
        "naive jump {naive_jump}, largest step {largest}"
    );
}

/// Out-of-range ramps and steps give a ParameterError naming the field (exact).
#[test]
fn ramp_and_step_errors_name_the_parameter() {
    let kv = KelvinVoigt::new(KelvinVoigtParams::default()).expect("valid");
    let sint = Sintering::new(SinteringParams::default()).expect("valid");
    for (ramp, name) in [
        (
            Ramp::Time {
                start: 0.0,
                duration: -1.0,
            },
            "duration",
        ),
        (
            Ramp::Time {
                start: f64::NAN,
                duration: 1.0,
            },
            "start",
        ),
        (
            Ramp::Temperature {
                start: 1000.0,
                span: f64::NAN,
            },
            "span",
        ),
        (
            Ramp::Temperature {
                start: f64::INFINITY,
                span: 1.0,
            },
            "start",
        ),
    ] {
        let err = Blend::new(kv, sint, ramp).expect_err(name);
        assert_eq!(err.parameter, name);
        assert!(err.to_string().contains(name));
    }
    for (result, name) in [
        (Step::new(0.0, 0.0, 300.0), "dt"),
        (Step::new(-1e-3, 0.0, 300.0), "dt"),
        (Step::new(1e-3, f64::NAN, 300.0), "time"),
        (Step::new(1e-3, 0.0, 0.0), "temperature"),
        (Step::new(1e-3, 0.0, f64::INFINITY), "temperature"),
    ] {
        assert_eq!(result.expect_err(name).parameter, name);
    }
}
