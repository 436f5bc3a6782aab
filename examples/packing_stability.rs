//! The packing stability map: the blow-up step of compressed periodic lattices at three
//! coordination numbers (simple cubic Z = 6, body-centred cubic Z = 8, face-centred cubic
//! Z = 12) under each integrator and two damping ratios, found by bisection on a fixed step,
//! against the automatic step's packing bound (`Solver::packing_bound`), the Gershgorin bound
//! and the two-body critical step. Writes `packing_stability.csv` and `packing_stability.svg`
//! into the directory given (default `docs/charts`).
//!
//! ```text
//! cargo run --release --example packing_stability -- docs/charts
//! ```
//!
//! A run lasts 1000 packing-bound steps of simulated time; it counts as unstable when the
//! solver reports an instability or the kinetic energy grows 1000-fold over its value after
//! the first step (an unstable mode grows until the contacts it shakes open, which bounds it
//! without an error).

use glam::DVec3;
use sinterdem::integrate::Integrator;
use sinterdem::material::{Damping, Stiffness};
use sinterdem::neighbour::Domain;
use sinterdem::reference::SplitMix64;
use sinterdem::solver::{Particles, Solver, SolverParams, TimeStep};
use sinterdem::stability::{linear_system_critical_step, oscillator_critical_step};
use sinterdem::{KelvinVoigt, KelvinVoigtParams};
use std::fmt::Write as _;

const RADIUS: f64 = 0.5e-3;
const STIFFNESS: f64 = 1e4;
const DURATION: f64 = 1000.0;

#[derive(Clone, Copy)]
struct Lattice {
    name: &'static str,
    coordination: u32,
    /// Sites of the conventional cell, in units of its edge.
    basis: &'static [[f64; 3]],
    /// Nearest-neighbour distance in units of the cell edge.
    neighbour: f64,
    /// Closed-form top of `M^-1 K` in units of `k/m`.
    exact: f64,
    cells: usize,
}

const LATTICES: [Lattice; 3] = [
    Lattice {
        name: "simple cubic",
        coordination: 6,
        basis: &[[0.25, 0.25, 0.25]],
        neighbour: 1.0,
        exact: 4.0,
        cells: 6,
    },
    Lattice {
        name: "body-centred cubic",
        coordination: 8,
        basis: &[[0.25, 0.25, 0.25], [0.75, 0.75, 0.75]],
        neighbour: 0.866_025_403_784_438_6,
        exact: 16.0 / 3.0,
        cells: 4,
    },
    Lattice {
        name: "face-centred cubic",
        coordination: 12,
        basis: &[
            [0.25, 0.25, 0.0],
            [0.75, 0.75, 0.0],
            [0.75, 0.25, 0.5],
            [0.25, 0.75, 0.5],
        ],
        neighbour: core::f64::consts::FRAC_1_SQRT_2,
        exact: 8.0,
        cells: 3,
    },
];

fn solver(l: &Lattice, integrator: Integrator, xi: f64, time_step: TimeStep) -> Solver<KelvinVoigt> {
    // Neighbours pressed 1e-6 of their distance into one another: the compressed contacts
    // of the simple-cubic lattice buckle (a negative transverse stiffness F/d), slowly
    // enough at this load to stay far from the 1000-fold growth within a run.
    let a = 2.0 * RADIUS * (1.0 - 1e-6) / l.neighbour;
    let mut x = Vec::new();
    for k in 0..l.cells {
        for j in 0..l.cells {
            for i in 0..l.cells {
                for b in l.basis {
                    x.push((DVec3::new(i as f64, j as f64, k as f64) + DVec3::from_array(*b)) * a);
                }
            }
        }
    }
    let mut rng = SplitMix64::new(5);
    // Small enough that the floppy (zero-frequency) modes of the lattices drift far less than
    // the overlap in a run.
    let v: Vec<DVec3> = x.iter().map(|_| rng.vector() * 1e-9).collect();
    let n = x.len();
    let particles = Particles::new(x, v, vec![RADIUS; n], 2500.0, 1.0).expect("particles");
    let domain = Domain::new(DVec3::ZERO, DVec3::splat(l.cells as f64 * a), [true; 3]).expect("domain");
    let law = KelvinVoigt::new(KelvinVoigtParams {
        stiffness: Stiffness::Constant(STIFFNESS),
        damping: Damping::Ratio(xi),
        no_tension: false,
    })
    .expect("law");
    let mut params = SolverParams::default();
    params.integrator = integrator;
    params.time_step = time_step;
    params.skin = 0.1 * RADIUS;
    params.energy_drift_limit = None;
    Solver::new(law, particles, domain, vec![], params).expect("solver")
}

/// Runs `DURATION` packing-bound steps' worth of time at `dt`: the same physical time at every
/// step, so that the slow buckling of the compressed simple-cubic contacts grows alike.
fn stable(l: &Lattice, integrator: Integrator, xi: f64, dt: f64, bound: f64) -> bool {
    let mut s = solver(l, integrator, xi, TimeStep::Fixed(dt));
    if s.step().is_err() {
        return false;
    }
    let first = s.energy().kinetic;
    let steps = (DURATION * bound / dt).ceil() as usize;
    for _ in 1..steps {
        if s.step().is_err() || s.energy().kinetic > 1e3 * first {
            return false;
        }
    }
    true
}

fn main() -> std::io::Result<()> {
    let out = std::path::PathBuf::from(std::env::args().nth(1).unwrap_or_else(|| "docs/charts".into()));
    std::fs::create_dir_all(&out)?;
    let mut csv = String::from(
        "lattice,coordination,integrator,damping_ratio,blow_up_dt,bound_dt,exact_dt,gershgorin_dt,two_body_dt,blow_up_over_bound,two_body_over_bound\n",
    );
    let mut points = Vec::new();
    for l in &LATTICES {
        for integrator in Integrator::ALL {
            for xi in [0.0, 0.3] {
                let s = solver(
                    l,
                    integrator,
                    xi,
                    TimeStep::Auto {
                        safety: 1.0,
                        max: 1.0,
                    },
                );
                let b = *s.packing_bound();
                let m = s.particles().mass[0];
                let c = 2.0 * xi * (0.5 * m * STIFFNESS).sqrt();
                let two_body = oscillator_critical_step(integrator, STIFFNESS, c, 0.5 * m);
                let gershgorin =
                    linear_system_critical_step(integrator, false, b.rates.stiffness, b.rates.damping);
                let (ke, ce) = (l.exact * STIFFNESS / m, l.exact * c / m);
                let exact = linear_system_critical_step(integrator, false, ke, ce);
                // Bisection between a stable and an unstable step, to 0.5 %.
                let (mut lo, mut hi) = (0.5 * b.dt, 3.0 * b.dt);
                let (slo, shi) = (
                    stable(l, integrator, xi, lo, b.dt),
                    stable(l, integrator, xi, hi, b.dt),
                );
                if !slo || shi {
                    println!(
                        "{} {} xi {xi}: bracket not found (0.5: {slo}, 3: {shi}), {b:?}",
                        l.name,
                        integrator.name()
                    );
                    continue;
                }
                while hi / lo > 1.005 {
                    let mid = (lo * hi).sqrt();
                    if stable(l, integrator, xi, mid, b.dt) {
                        lo = mid;
                    } else {
                        hi = mid;
                    }
                }
                let blow_up = (lo * hi).sqrt();
                writeln!(
                    csv,
                    "{},{},{},{xi},{blow_up:.6e},{:.6e},{exact:.6e},{gershgorin:.6e},{two_body:.6e},{:.4},{:.4}",
                    l.name,
                    l.coordination,
                    integrator.name(),
                    b.dt,
                    blow_up / b.dt,
                    two_body / b.dt
                )
                .expect("write to a string");
                println!(
                    "{:<20} Z={:<2} {:<17} xi={xi}: blow-up {:.4} of the bound, exact {:.4}, Gershgorin {:.4}, two-body {:.4}",
                    l.name,
                    l.coordination,
                    integrator.name(),
                    blow_up / b.dt,
                    exact / b.dt,
                    gershgorin / b.dt,
                    two_body / b.dt
                );
                points.push((
                    l.coordination,
                    integrator,
                    xi,
                    blow_up / b.dt,
                    gershgorin / b.dt,
                    two_body / b.dt,
                ));
            }
        }
    }
    std::fs::write(out.join("packing_stability.csv"), csv)?;
    std::fs::write(out.join("packing_stability.svg"), svg(&points))?;
    println!("wrote {}", out.join("packing_stability.{csv,svg}").display());
    Ok(())
}

type Point = (u32, Integrator, f64, f64, f64, f64);

/// A plain SVG chart: step over the packing bound against the coordination number; the
/// measured blow-up (filled), the Gershgorin step (open squares), the two-body step (crosses).
fn svg(points: &[Point]) -> String {
    let (w, h, left, bottom, top, right) = (720.0, 420.0, 70.0, 50.0, 40.0, 200.0);
    let (x0, x1, y0, y1) = (4.0, 14.0, 0.0, 2.6);
    let px = |x: f64| left + (x - x0) / (x1 - x0) * (w - left - right);
    let py = |y: f64| h - bottom - (y - y0) / (y1 - y0) * (h - bottom - top);
    let colors = ["#1f77b4", "#d62728", "#2ca02c"];
    let mut s = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{h}\" font-family=\"sans-serif\" font-size=\"12\">\n\
         <rect width=\"{w}\" height=\"{h}\" fill=\"white\"/>\n\
         <text x=\"{}\" y=\"20\" text-anchor=\"middle\" font-size=\"14\">Packing stability: step over the packing bound</text>\n",
        (left + w - right) / 2.0
    );
    let _ = writeln!(
        s,
        "<line x1=\"{left}\" y1=\"{}\" x2=\"{}\" y2=\"{}\" stroke=\"black\"/>",
        py(y0),
        px(x1),
        py(y0)
    );
    let _ = writeln!(
        s,
        "<line x1=\"{left}\" y1=\"{}\" x2=\"{left}\" y2=\"{}\" stroke=\"black\"/>",
        py(y0),
        py(y1)
    );
    for z in [6.0, 8.0, 12.0] {
        let _ = writeln!(
            s,
            "<text x=\"{}\" y=\"{}\" text-anchor=\"middle\">{z}</text>",
            px(z),
            py(y0) + 18.0
        );
    }
    for k in 0..=13 {
        let y = 0.2 * f64::from(k);
        let _ = writeln!(
            s,
            "<text x=\"{}\" y=\"{}\" text-anchor=\"end\">{y:.1}</text>",
            left - 6.0,
            py(y) + 4.0
        );
        let _ = writeln!(
            s,
            "<line x1=\"{left}\" y1=\"{0}\" x2=\"{1}\" y2=\"{0}\" stroke=\"#eeeeee\"/>",
            py(y),
            px(x1)
        );
    }
    let _ = writeln!(
        s,
        "<line x1=\"{left}\" y1=\"{0}\" x2=\"{1}\" y2=\"{0}\" stroke=\"black\" stroke-dasharray=\"4 3\"/>",
        py(1.0),
        px(x1)
    );
    let _ = writeln!(
        s,
        "<line x1=\"{left}\" y1=\"{0}\" x2=\"{1}\" y2=\"{0}\" stroke=\"#888888\" stroke-dasharray=\"2 3\"/>",
        py(0.8),
        px(x1)
    );
    let _ = writeln!(
        s,
        "<text x=\"{}\" y=\"{}\" text-anchor=\"middle\">coordination number Z</text>",
        (left + w - right) / 2.0,
        h - 12.0
    );
    let _ = writeln!(
        s,
        "<text x=\"16\" y=\"{0}\" transform=\"rotate(-90 16 {0})\" text-anchor=\"middle\">dt / packing bound</text>",
        (top + h - bottom) / 2.0
    );
    for &(z, integrator, xi, blow, gersh, two) in points {
        let k = Integrator::ALL.iter().position(|&i| i == integrator).unwrap_or(0);
        let dx = (k as f64 - 1.0) * 0.35 + if xi > 0.0 { 0.12 } else { -0.12 };
        let x = px(f64::from(z) + dx);
        let c = colors[k];
        let _ = writeln!(s, "<circle cx=\"{x}\" cy=\"{}\" r=\"4\" fill=\"{c}\"/>", py(blow));
        let _ = writeln!(
            s,
            "<rect x=\"{}\" y=\"{}\" width=\"7\" height=\"7\" fill=\"none\" stroke=\"{c}\"/>",
            x - 3.5,
            py(gersh) - 3.5
        );
        let yt = py(two.min(y1));
        let _ = writeln!(
            s,
            "<path d=\"M{} {} l7 7 m0 -7 l-7 7\" stroke=\"{c}\"/>",
            x - 3.5,
            yt - 3.5
        );
    }
    let lx = w - right + 15.0;
    for (k, integrator) in Integrator::ALL.iter().enumerate() {
        let y = top + 20.0 + 18.0 * k as f64;
        let _ = writeln!(
            s,
            "<circle cx=\"{lx}\" cy=\"{y}\" r=\"4\" fill=\"{}\"/><text x=\"{}\" y=\"{}\">{}</text>",
            colors[k],
            lx + 10.0,
            y + 4.0,
            integrator.name()
        );
    }
    let notes = [
        "filled: measured blow-up",
        "square: Gershgorin step",
        "cross: two-body step",
        "dashed: the bound; dotted: 0.8",
        "left of each pair: xi = 0,",
        "right: xi = 0.3",
    ];
    for (k, t) in notes.iter().enumerate() {
        let _ = writeln!(
            s,
            "<text x=\"{lx}\" y=\"{}\">{t}</text>",
            top + 90.0 + 16.0 * k as f64
        );
    }
    s.push_str("</svg>\n");
    s
}
