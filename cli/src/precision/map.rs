//! The stability map of particle integrator x Maxwell scheme: measured stable and unstable
//! points in (omega dt, dt/tau) with the predicted boundaries.

use super::Options;
use super::measure::{self, Csv, e};
use crate::chart::{self, COLORS, Panel, Series, Style};
use sinterdem::integrate::Integrator;
use sinterdem::material::{Damping, MaxwellParams, Stiffness};
use sinterdem::stability::rate_spring_critical_step;
use sinterdem::{ContactModel, Kinematics, Maxwell, MaxwellScheme, MaxwellState, Step};

/// Runs the oscillator `m u'' = -F_M` of one mass on a Maxwell contact (`omega dt = w` with
/// `omega = sqrt(k/m)`, `dt/tau = r`) for `n` steps from `u' = 1`, `F_M = 0`; true when it stays
/// bounded: finite, never beyond 1e6 times its starting scale, and no larger over the last
/// tenth of the run than 10 times over the first tenth.
fn maxwell_oscillator_stable(
    integrator: Integrator,
    scheme: MaxwellScheme,
    w: f64,
    r: f64,
    n: usize,
) -> bool {
    let (k, m): (f64, f64) = (1.0, 1.0);
    let dt = w / (k / m).sqrt();
    let law = Maxwell::new(MaxwellParams {
        stiffness: Stiffness::Constant(k),
        viscosity: k * dt / r,
        scheme,
        elastic_damping: Damping::None,
    })
    .expect("valid Maxwell parameters");
    let (mut x, mut v, mut f, mut vf) = ([0.0], [1.0], [0.0], [1.0]);
    let mut state = MaxwellState::default();
    let step = Step::new(dt, 0.0, 293.0).expect("valid step");
    let (mut early, mut late): (f64, f64) = (0.0, 0.0);
    // Force and momentum scales of the start: the spring's k v0/omega, the dashpot's eta v0.
    let scale = (k * m).sqrt().max(k * dt / r);
    for i in 0..n {
        integrator.begin_step(dt, &mut x, &mut v, &f, &[1.0 / m], &mut vf);
        // The contact never opens (a fixed positive overlap: the law's stiffness is constant),
        // so a blow-up cannot end itself by separating the particles.
        let kin = Kinematics {
            overlap: 1.0,
            normal_velocity: vf[0],
            effective_radius: 1.0,
            effective_mass: m,
            min_radius: 1.0,
        };
        let force = law.evaluate(&kin, &mut state, &step).total;
        f = [-force];
        integrator.end_step(dt, &mut v, &f, &[1.0 / m]);
        if !force.is_finite() || !x[0].is_finite() {
            return false;
        }
        let size = force.abs() + v[0].abs() * (k * m).sqrt();
        if size > 1e6 * scale {
            return false;
        }
        if i < n / 10 {
            early = early.max(size);
        } else if i >= n - n / 10 {
            late = late.max(size);
        }
    }
    late <= 10.0 * early
}

pub fn stability_map(options: &Options) -> anyhow::Result<()> {
    let (nw, nr, n) = if options.quick {
        (7, 7, 1000)
    } else {
        (13, 16, 3000)
    };
    let ws: Vec<f64> = (0..nw)
        .map(|i| 10f64.powf(-1.0 + 2.0 * i as f64 / (nw - 1) as f64))
        .collect();
    let rs: Vec<f64> = (0..nr)
        .map(|i| 10f64.powf(-2.0 + 5.0 * i as f64 / (nr - 1) as f64))
        .collect();
    let mut csv = Csv::new("integrator,scheme,omega_dt,dt_over_tau,stable");
    let mut rows = Vec::new();
    for integrator in Integrator::ALL {
        let mut panels = Vec::new();
        for scheme in MaxwellScheme::ALL {
            let (mut stable, mut unstable) = (Vec::new(), Vec::new());
            for &w in &ws {
                for &r in &rs {
                    let ok = maxwell_oscillator_stable(integrator, scheme, w, r, n);
                    csv.row(&[
                        integrator.name().into(),
                        scheme.name().into(),
                        e(w),
                        e(r),
                        (ok as u8).to_string(),
                    ]);
                    if ok { &mut stable } else { &mut unstable }.push((w, r));
                }
            }
            let (w_lo, w_hi, r_lo, r_hi) = (ws[0], ws[nw - 1], rs[0], rs[nr - 1]);
            // Elastic limit for tau >> dt: the integrator on the rate-form spring, omega dt = 2
            // (sqrt(2) for predicted Verlet, whose predicted velocity feeds the spring).
            let w_el = rate_spring_critical_step(integrator, 1.0, 1.0);
            let mut series = vec![
                Series::new("stable", stable, Style::Markers, COLORS[2]),
                Series::new("unstable", unstable, Style::Markers, COLORS[1]),
                Series::new(
                    format!("omega dt = {w_el:.3} (rate-form spring)"),
                    vec![(w_el, r_lo), (w_el, r_hi)],
                    Style::Dashed,
                    "#000000",
                ),
            ];
            // Viscous limit for dt >> tau (a dashpot eta = k tau seen with the integrator's
            // velocity): gamma dt = W^2/r < 2 (lagging velocity) or < 1 (predicted).
            let c = if integrator == Integrator::PredictedVerlet {
                1.0
            } else {
                2.0
            };
            let visc: Vec<(f64, f64)> = rs
                .iter()
                .map(|&r| ((c * r).sqrt(), r))
                .filter(|&(w, r)| w >= w_el && w <= w_hi && r >= 1.0)
                .collect();
            if matches!(scheme, MaxwellScheme::BackwardEuler | MaxwellScheme::Exponential) && visc.len() > 1 {
                series.push(Series::new(
                    format!("(omega dt)^2 = {c} dt/tau (dashpot)"),
                    visc,
                    Style::Dashed,
                    COLORS[4],
                ));
            }
            if scheme == MaxwellScheme::ForwardEuler {
                series.push(Series::new(
                    "dt/tau = 2 (forward Euler)",
                    vec![(w_lo, 2.0), (w_hi, 2.0)],
                    Style::Dashed,
                    COLORS[0],
                ));
            }
            panels.push(Panel {
                title: format!("{} + {}", integrator.name(), scheme.name()),
                x_label: "omega dt".into(),
                y_label: "dt / tau".into(),
                log_x: true,
                log_y: true,
                series,
            });
        }
        rows.push(chart::render(&panels));
    }
    csv.write(&options.out.join("stability_map.csv"))?;
    crate::paths::write_atomic(
        &options.out.join("stability_map.svg"),
        measure::stack(&rows).as_bytes(),
    )?;
    Ok(())
}
