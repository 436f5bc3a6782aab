//! A two-particle sintering study in a few library calls: two 10 um spheres of the illustrative
//! material (docs/model.md) sintering freely at 1673 K from a neck a/R = 0.1, solved by the
//! quasi-static pair model beside the exact neck growth.
//!
//! `cargo run --example two_particle` (the full study with a load, a compaction stage, a CSV
//! and a chart is `cargo sinterdem pair`).

use sinterdem::pair::exact::ExactNeck;
use sinterdem::pair::{self, PairSetup, QuasiStaticOptions};
use sinterdem::reference::illustrative_pair;
use sinterdem::schedule::{Schedule, Sign};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let illustrative = illustrative_pair();
    let r = illustrative.radius;
    let law = illustrative.law()?;
    let temperature = Schedule::temperature(illustrative.temperature)?;
    let mut setup = PairSetup {
        radii: [r, r],
        density: illustrative.density,
        initial_overlap: 0.0,
        temperature: temperature.clone(),
        external_force: Schedule::new("external_force", 0.0, Sign::NonNegative)?,
    };
    // The overlap of a neck a0 = 0.1 R (a^2 = kappa u), and the exact solution from there.
    let kappa = law.neck_kappa(&setup.kinematics(0.0, 0.0, [1.0, 1.0]));
    setup.initial_overlap = (0.1 * r).powi(2) / kappa;
    let exact = ExactNeck::new(
        &law,
        &setup.kinematics(setup.initial_overlap, 0.0, [1.0, 1.0]),
        0.0,
    )?;
    let end_time = exact.time_at_neck(0.4 * r, &temperature);

    let mut rows = Vec::new();
    let summary = pair::quasi_static(&setup, &law, &QuasiStaticOptions::default(), end_time, |s| {
        rows.push((s.time, s.neck_radius));
    })?;
    println!("     time [s]  a/R simulated  a/R exact");
    for &(t, a) in rows.iter().step_by(rows.len().div_ceil(8)).chain(rows.last()) {
        println!(
            "{t:13.4e}  {:13.6}  {:9.6}",
            a / r,
            exact.neck_at(t, &temperature) / r
        );
    }
    println!(
        "{} steps ({} rejected) to t = {end_time:.4e} s",
        summary.steps, summary.rejected
    );
    Ok(())
}
