//! Steps the solver benchmark's packing (`benches/common/fcc_packing.rs`) with one law, for
//! counting instructions per contact of a packing step with callgrind (independent of the
//! machine's load): the difference of two step counts over the steps between them, divided by
//! the contacts per step the program prints.
//!
//! ```sh
//! cargo build --release --example law_packing
//! for steps in 20 60; do
//!   valgrind --tool=callgrind --callgrind-out-file=/dev/null \
//!     target/release/examples/law_packing sintering $steps
//! done   # instructions per step: (I(60) - I(20)) / 40, per contact: over the mean contacts
//! ```
//!
//! Laws: `kelvin-voigt` (the law of `sinterdem packing`), `sintering` (the illustrative
//! parameters at 1673 K: `r = dt/tau` below 2e-7 on every contact, median 1.5e-16),
//! `sintering/scaled` (its diffusivity scaled by 1e14: `r` from 6e-4 to 1.7e7, a tenth of the
//! contacts below 2.6e-3, median 0.015, a tenth above 0.44), `blend` (Kelvin-Voigt into
//! sintering half-way through its ramp, both laws evaluated), `blend/after` (past the ramp). The packing is the 10 976 spheres of
//! `benches/solver_step.rs` (`--size K` for `4 K^3`), 1 thread, the energy books off as in
//! `sinterdem packing` (`--books` for on). `law_packing r` prints the quantiles of
//! `r = dt/tau` over the contacts at the start for `sintering` and `sintering/scaled`.

use sinterdem::solver::{Solver, SolverParams};
use sinterdem::{ContactModel, Kinematics, MaxwellState, Sintering, Step};

#[path = "../benches/common/fcc_packing.rs"]
mod fcc_packing;

/// Steps `law` `steps` times on the packing of `4 k^3` spheres; returns the contact count of
/// the first force evaluation and the mean over the steps.
fn run<L: ContactModel>(law: L, k: usize, params: SolverParams, steps: usize) -> (usize, f64) {
    let (particles, domain) = fcc_packing::packing(k);
    let mut solver = Solver::new(law, particles, domain, Vec::new(), params).expect("the packing starts");
    let first = solver.stats().contacts;
    let mut sum = 0usize;
    for _ in 0..steps {
        solver.step().expect("a stable step");
        sum += solver.stats().contacts;
    }
    (first, sum as f64 / steps.max(1) as f64)
}

/// Quantiles of `r = dt/tau` over the packing's contacts at the start for the sintering
/// `law` (all pairs tested, the minimum image by the box's length; `tau` the relaxation time
/// the law returns from a fresh state).
fn r_quantiles(law: &Sintering, k: usize, dt: f64) -> Vec<f64> {
    let (particles, _) = fcc_packing::packing(k);
    let side = fcc_packing::D * std::f64::consts::SQRT_2 * k as f64;
    let (x, radius, mass) = (&particles.position, &particles.radius, &particles.mass);
    let step = Step::new(dt, 0.0, 1673.0).expect("a valid step");
    let mut r = Vec::new();
    for i in 0..x.len() {
        for j in i + 1..x.len() {
            let d = x[j] - x[i];
            let d = d - (d / side).round() * side;
            let u = radius[i] + radius[j] - d.length();
            if u > 0.0 {
                let kin = Kinematics::new(u, 0.0, radius[i], radius[j], mass[i], mass[j]);
                let f = law.evaluate(&kin, &mut MaxwellState::default(), &step);
                r.push(dt / f.relaxation_time);
            }
        }
    }
    r.sort_by(f64::total_cmp);
    [0.0, 0.1, 0.5, 0.9, 1.0]
        .iter()
        .map(|q| r[((r.len() - 1) as f64 * q) as usize])
        .collect()
}

fn main() {
    let mut args = std::env::args().skip(1);
    let (mut name, mut steps, mut k, mut books) = (None, None, 14, false);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--books" => books = true,
            "--size" => k = args.next().and_then(|s| s.parse().ok()).expect("--size K"),
            _ if name.is_none() => name = Some(a),
            _ => steps = Some(a.parse::<usize>().expect("a number of steps")),
        }
    }
    let name = name.unwrap_or_else(|| "sintering".into());
    if name == "r" {
        for (label, law) in [
            ("sintering", fcc_packing::sintering()),
            ("sintering/scaled", fcc_packing::sintering_scaled(1e14)),
        ] {
            let q = r_quantiles(&law, k, 1e-6);
            let q: Vec<String> = q.iter().map(|r| format!("{r:.3e}")).collect();
            println!(
                "{label}: r = dt/tau at the start, min/10%/50%/90%/max: {}",
                q.join(" ")
            );
        }
        return;
    }
    let steps = steps.unwrap_or(20);
    let (first, mean) = match name.as_str() {
        "kelvin-voigt" => run(fcc_packing::kelvin_voigt(), k, fcc_packing::params(books), steps),
        "sintering" => run(
            fcc_packing::sintering(),
            k,
            fcc_packing::sintering_params(books),
            steps,
        ),
        "sintering/scaled" => run(
            fcc_packing::sintering_scaled(1e14),
            k,
            fcc_packing::sintering_params(books),
            steps,
        ),
        "blend" => run(
            fcc_packing::blend(false),
            k,
            fcc_packing::sintering_params(books),
            steps,
        ),
        "blend/after" => run(
            fcc_packing::blend(true),
            k,
            fcc_packing::sintering_params(books),
            steps,
        ),
        other => {
            eprintln!("unknown law {other}: kelvin-voigt, sintering, sintering/scaled, blend, blend/after");
            std::process::exit(2);
        }
    };
    println!(
        "{name}: {} spheres, {steps} steps, books {books}: contacts first {first}, mean over the steps {mean:.1}",
        4 * k * k * k
    );
}
