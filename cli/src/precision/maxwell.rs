//! The Maxwell element under prescribed velocity: error against cost for the four update
//! schemes.

use super::Options;
use super::measure::{Csv, e, median_time};
use crate::chart::{self, COLORS, Panel, Series, Style};
use sinterdem::material::{Damping, MaxwellParams, Stiffness};
use sinterdem::reference::{MaxwellLoading, MaxwellSinusoid, MaxwellSolution, convergence_order};
use sinterdem::{ContactModel, Kinematics, Maxwell, MaxwellScheme, MaxwellState, Step};

/// A prescribed overlap history of the Maxwell element (`k = eta = 1`, so `tau = 1`), its
/// exact force from `sinterdem::reference`.
#[derive(Clone, Copy)]
enum Loading {
    /// `v = 1` from `F_M = 0`, run to `5 tau`.
    Constant,
    /// `u = sin(w t)`, `w = 1/tau`, run over two periods.
    Sinusoid,
}

/// The element of the study.
const K: f64 = 1.0;
const ETA: f64 = 1.0;

impl Loading {
    fn name(self) -> &'static str {
        match self {
            Self::Constant => "constant velocity",
            Self::Sinusoid => "sinusoidal velocity",
        }
    }
    fn end(self) -> f64 {
        match self {
            Self::Constant => 5.0,
            Self::Sinusoid => 4.0 * std::f64::consts::PI,
        }
    }
    fn solution(self) -> &'static dyn MaxwellSolution {
        match self {
            Self::Constant => &MaxwellLoading {
                stiffness: K,
                viscosity: ETA,
                velocity: 1.0,
                initial_overlap: 0.0,
            },
            Self::Sinusoid => &MaxwellSinusoid {
                stiffness: K,
                viscosity: ETA,
                mean_overlap: 0.0,
                amplitude: 1.0,
                angular_frequency: K / ETA,
            },
        }
    }
}

/// Drives the element through `loading` with step `dt` (the law sees the step-mean velocity
/// `(u_{n+1} - u_n)/dt`, as a Verlet code has it) and returns the largest error of `F_M`
/// relative to the force scale `eta v_max = 1`.
fn drive_maxwell(law: &Maxwell, loading: Loading, dt: f64) -> f64 {
    let n = (loading.end() / dt).round() as usize;
    let exact = loading.solution();
    let mut state = MaxwellState::default();
    let mut worst: f64 = 0.0;
    let mut u_prev = exact.overlap(0.0);
    for i in 1..=n {
        let t = i as f64 * dt;
        let u = exact.overlap(t);
        let kin = Kinematics::new(10.0 + u, (u - u_prev) / dt, 1.0, 1.0, 1.0, 1.0);
        let step = Step::new(dt, t, 293.0).expect("valid step");
        let f = law.evaluate(&kin, &mut state, &step);
        worst = worst.max((f.viscous - exact.force(t)).abs());
        u_prev = u;
    }
    worst
}

pub fn maxwell_study(options: &Options) -> anyhow::Result<()> {
    let ratios: &[f64] = if options.quick {
        &[1.0, 0.1, 0.01]
    } else {
        &[1.9, 1.0, 0.5, 0.2, 0.1, 0.05, 0.02, 0.01, 0.005, 0.002, 0.001]
    };
    let reps = if options.quick { 3 } else { 15 };
    let mut csv = Csv::new("loading,scheme,dt_over_tau,max_error,wall_s");
    let mut panels = Vec::new();
    println!("\n## Maxwell element: observed orders (dt/tau <= 0.1)");
    println!("| loading | scheme | order | error at dt = 0.1 tau | error at dt = 0.01 tau |");
    println!("|---|---|---|---|---|");
    for loading in [Loading::Constant, Loading::Sinusoid] {
        let mut series = Vec::new();
        for (i, scheme) in MaxwellScheme::ALL.into_iter().enumerate() {
            let law = Maxwell::new(MaxwellParams {
                stiffness: Stiffness::Constant(K),
                viscosity: ETA,
                scheme,
                elastic_damping: Damping::None,
            })?;
            let mut pts = Vec::new();
            for &r in ratios {
                let err = drive_maxwell(&law, loading, r);
                let wall = median_time(reps, || drive_maxwell(&law, loading, r));
                csv.row(&[loading.name().into(), scheme.name().into(), e(r), e(err), e(wall)]);
                pts.push((r, err, wall));
            }
            let fit: Vec<(f64, f64)> = pts.iter().filter(|p| p.0 <= 0.1).map(|p| (p.0, p.1)).collect();
            let at = |x: f64| {
                pts.iter()
                    .find(|p| (p.0 - x).abs() < 1e-12)
                    .map_or(f64::NAN, |p| p.1)
            };
            println!(
                "| {} | {} | {:.2} | {:.3e} | {:.3e} |",
                loading.name(),
                scheme.name(),
                convergence_order(&fit),
                at(0.1),
                at(0.01)
            );
            // Errors at round-off are drawn at 1e-16 so that the exact scheme stays on the chart.
            let points = pts.iter().map(|p| (p.2, p.1.max(1e-16))).collect();
            series.push(Series::new(scheme.name(), points, Style::LineMarkers, COLORS[i]));
        }
        panels.push(Panel {
            title: format!("Maxwell element, {}", loading.name()),
            x_label: "wall time per run (s)".into(),
            y_label: "max |F_M - exact| / (eta v_max)".into(),
            log_x: true,
            log_y: true,
            series,
        });
    }
    csv.write(&options.out.join("maxwell.csv"))?;
    crate::paths::write_atomic(
        &options.out.join("maxwell.svg"),
        chart::render(&panels).as_bytes(),
    )?;
    Ok(())
}
