//! Two-particle free sintering to a/R = 0.5: error in the time to reach it against wall time,
//! dynamic and quasi-static models, against `pair::exact`.

use super::Options;
use super::measure::{Csv, e, median_time};
use crate::chart::{self, COLORS, Panel, Series, Style};
use sinterdem::integrate::Integrator;
use sinterdem::material::Stiffness;
use sinterdem::pair::exact::ExactNeck;
use sinterdem::pair::{self, DynamicOptions, PairError, PairSetup, QuasiStaticOptions, Sample, Summary};
use sinterdem::schedule::{Schedule, Sign};
use sinterdem::stability::oscillator_critical_step;
use sinterdem::{Kinematics, Sintering, SinteringParams};

/// Radius of both particles, m (docs/model.md §7).
const SINTER_RADIUS: f64 = 10e-6;
/// Initial neck `a0/R` and target `a/R`.
const NECK_START: f64 = 0.1;
const NECK_TARGET: f64 = 0.5;
/// Maxwell spring of the sintering study, N/m: stiff, so that the elastic part `F_s/k` of the
/// overlap (which the rigid-spring reference does not have) is 1.5e-5 of it at `a/R = 0.5`.
const SINTER_STIFFNESS: f64 = 1.0e7;

/// First time in s at which the observed neck reaches `target` (m), interpolated between
/// samples; NaN when it never does. The time is the cubic through the four samples around the
/// crossing, as a function of the neck, where those increase (a run of long steps, such as
/// the quasi-static model's, would otherwise measure the linear interpolation's error, 1e-3
/// at steps of 10 % of the time); linear between the two samples otherwise.
fn crossing(samples: &[(f64, f64)], target: f64) -> f64 {
    let Some(i) = samples
        .windows(2)
        .position(|w| w[0].1 < target && w[1].1 >= target)
    else {
        return f64::NAN;
    };
    let (w0, w1) = (samples[i], samples[i + 1]);
    let linear = w0.0 + (target - w0.1) / (w1.1 - w0.1) * (w1.0 - w0.0);
    let Some(points) = i.checked_sub(1).and_then(|j| samples.get(j..j + 4)) else {
        return linear;
    };
    if !points.windows(2).all(|w| w[1].1 > w[0].1) {
        return linear;
    }
    // Lagrange's form of the cubic t(a) through the four points, at a = target.
    points
        .iter()
        .enumerate()
        .map(|(j, &(t, a))| {
            let weight: f64 = points
                .iter()
                .enumerate()
                .filter(|&(k, _)| k != j)
                .map(|(_, &(_, b))| (target - b) / (a - b))
                .product();
            weight * t
        })
        .sum()
}

/// Runs `model` (a two-particle run reporting its samples to the observer it is handed) once
/// for its result and `reps` times for its median wall time; returns the summary, the relative
/// error of the time at which the neck reaches `target` (m) against `t_ref` (s; NaN when it
/// never does) and the wall time in s.
fn neck_run(
    reps: usize,
    target: f64,
    t_ref: f64,
    model: impl Fn(&mut dyn FnMut(&Sample)) -> Result<Summary, PairError>,
) -> Result<(Summary, f64, f64), PairError> {
    let run = || {
        let mut samples = Vec::new();
        let summary = model(&mut |x: &Sample| samples.push((x.time, x.neck_radius)));
        (summary, crossing(&samples, target))
    };
    let (summary, t_hit) = run();
    let summary = summary?;
    let wall = median_time(reps, run);
    Ok((summary, t_hit / t_ref - 1.0, wall))
}

pub fn sintering_study(options: &Options) -> anyhow::Result<()> {
    let temperature = Schedule::temperature(1673.0)?;
    let physical = Sintering::new(SinteringParams {
        stiffness: Stiffness::Constant(SINTER_STIFFNESS),
        ..SinteringParams::default()
    })?;
    let r = SINTER_RADIUS;
    let u0 = (NECK_START * r).powi(2) / physical.neck_kappa(&Kinematics::new(0.0, 0.0, r, r, 1.0, 1.0));
    let kin0 = Kinematics::new(u0, 0.0, r, r, 1.0, 1.0);
    // Time scaling (exact for this problem): one second of model time to the target neck.
    let t_physical = ExactNeck::new(&physical, &kin0, 0.0)?.time_at_neck(NECK_TARGET * r, &temperature);
    let law = Sintering::new(SinteringParams {
        time_scale: t_physical,
        ..*physical.params()
    })?;
    let exact = ExactNeck::new(&law, &kin0, 0.0)?;
    let t_ref = exact.time_at_neck(NECK_TARGET * r, &temperature);
    eprintln!(
        "sintering: a0/R = {NECK_START}, target a/R = {NECK_TARGET}, physical time {t_physical:.4e} s, \
         time scale {t_physical:.4e} -> reference time {t_ref:.6} s"
    );
    let setup = PairSetup {
        radii: [r, r],
        density: 5900.0,
        initial_overlap: u0,
        temperature: temperature.clone(),
        external_force: Schedule::new("external_force", 0.0, Sign::NonNegative)?,
    };
    let end = 1.2 * t_ref;
    let target = NECK_TARGET * r;
    let reps = if options.quick { 1 } else { 5 };
    let mut csv = Csv::new("model,mass_scaling,dt_s_or_tolerance,steps,time_error,wall_s,max_kinetic_ratio");
    let mut series = Vec::new();
    println!(
        "\n## Two-particle free sintering, a/R = {NECK_START} -> {NECK_TARGET} (reference t = {t_ref:.6} s)"
    );
    println!("| model | mass scaling | dt (s) or tolerance | steps | time error | wall (s) |");
    println!("|---|---|---|---|---|---|");
    let scalings: &[f64] = if options.quick {
        &[1e10]
    } else {
        &[1e8, 1e9, 1e10, 1e11]
    };
    // Safety factors on the elastic step 2/omega, below 1/sqrt(2): predicted Verlet on a
    // rate-form Maxwell spring is stable only to omega dt = sqrt(2) (see the stability map).
    let safeties: &[f64] = if options.quick { &[0.5] } else { &[0.6, 0.3, 0.15] };
    let mut report = |model: &str, scaling: f64, knob: f64, summary: &Summary, err: f64, wall: f64| {
        println!(
            "| {model} | {scaling:.0e} | {knob:.3e} | {} | {err:+.3e} | {wall:.3e} |",
            summary.steps
        );
        csv.row(&[
            model.into(),
            e(scaling),
            e(knob),
            summary.steps.to_string(),
            e(err),
            e(wall),
            e(summary.max_kinetic_ratio),
        ]);
    };
    for (i, &scaling) in scalings.iter().enumerate() {
        let mut pts = Vec::new();
        for &safety in safeties {
            let m = setup.masses(scaling)[0];
            let dt = safety
                * oscillator_critical_step(Integrator::PredictedVerlet, SINTER_STIFFNESS, 0.0, 0.5 * m);
            let opts = DynamicOptions {
                integrator: Integrator::PredictedVerlet,
                time_step: Some(dt),
                safety_factor: 0.5,
                mass_scaling: scaling,
                ..DynamicOptions::default()
            };
            let (summary, err, wall) = neck_run(reps, target, t_ref, |obs| {
                pair::dynamic(&setup, &law, &opts, end, obs)
            })?;
            if err.is_nan() {
                eprintln!(
                    "dynamic, mass x {scaling:.0e}, dt {dt:.3e} s: a/R = {NECK_TARGET} not reached by {end:.2} s \
                     (final overlap {:.3e} m, neck {:.3e} m, kinetic/elastic {:.3e})",
                    summary.last.overlap, summary.last.neck_radius, summary.max_kinetic_ratio
                );
            }
            report("dynamic", scaling, dt, &summary, err, wall);
            pts.push((wall, err.abs()));
        }
        series.push(Series::new(
            format!("dynamic, mass x {scaling:.0e}"),
            pts,
            Style::LineMarkers,
            COLORS[i],
        ));
    }
    let tolerances: &[f64] = if options.quick {
        &[1e-3]
    } else {
        &[1e-2, 1e-3, 1e-4, 1e-5, 1e-6, 1e-7]
    };
    let mut pts = Vec::new();
    for &tol in tolerances {
        let opts = QuasiStaticOptions {
            tolerance: tol,
            initial_step: None,
        };
        let (summary, err, wall) = neck_run(reps, target, t_ref, |obs| {
            pair::quasi_static(&setup, &law, &opts, end, obs)
        })?;
        report("quasi-static", 1.0, tol, &summary, err, wall);
        pts.push((wall, err.abs()));
    }
    series.push(Series::new(
        "quasi-static (tolerances)",
        pts,
        Style::LineMarkers,
        COLORS[3],
    ));
    csv.write(&options.out.join("sintering.csv"))?;
    let panel = Panel {
        title: format!("free sintering to a/R = {NECK_TARGET}"),
        x_label: "wall time (s)".into(),
        y_label: "|relative error of the time to reach it|".into(),
        log_x: true,
        log_y: true,
        series,
    };
    crate::paths::write_atomic(
        &options.out.join("sintering.svg"),
        chart::render(&[panel]).as_bytes(),
    )?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::crossing;

    /// A neck growing as `a = t^(1/6)` sampled at steps of 25 % of the time: the cubic finds
    /// the crossing to 1e-4, the linear interpolation is 1e-3 off.
    #[test]
    fn crossing_is_the_cubic_through_four_samples() {
        let samples: Vec<(f64, f64)> = (0..12)
            .map(|i| {
                let t = 0.2 * 1.25_f64.powi(i);
                (t, t.powf(1.0 / 6.0))
            })
            .collect();
        let target = 0.9_f64; // reached at t = 0.9^6
        let t = crossing(&samples, target);
        assert!((t / target.powi(6) - 1.0).abs() < 1e-4, "{t}");
        // With only the two samples around the crossing, the linear interpolation.
        let i = samples.iter().position(|s| s.1 >= target).expect("crossed");
        let linear = crossing(&samples[i - 1..=i], target);
        assert!((linear / target.powi(6) - 1.0).abs() > 1e-3, "{linear}");
        // A neck that does not increase over the four samples falls back to it too.
        let mut wobbly = samples.clone();
        wobbly[i - 2].1 = wobbly[i - 1].1 + 1e-9;
        assert_eq!(crossing(&wobbly, target), linear);
        assert!(crossing(&samples, 10.0).is_nan());
    }
}
