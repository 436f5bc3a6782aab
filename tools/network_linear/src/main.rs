//! The sparse direct solve against the PCG on the network solver's Newton systems.
//!
//! For each packing (`fcc:N`, a disordered FCC lattice of about `N` spheres, or `data:PATH`,
//! a LAMMPS packing pressed as in `examples/network_cost.rs`): take a few steps (so the
//! contacts carry their forces and the predictor is the last step's velocities), assemble the
//! first Newton update of the next step, and solve it with the crate's PCG (operator assembly
//! and solve, at the solver's `linear_tolerance`) and with faer's sparse Cholesky (matrix
//! from triplets, symbolic analysis with its fill-reducing ordering, numeric factorisation,
//! solve). Prints the times, the residual `|A x - b| / |b|` of each, and the resident memory
//! the factorisation added.
//!
//! `cargo run --release -- [--steps K] fcc:1000 fcc:10000 fcc:100000 data:/tmp/packing_10k.data`
//!
//! Run with `RAYON_NUM_THREADS=1` for one-thread figures (faer is built without threads).
#[path = "../../../examples/network_support/packing.rs"]
mod packing;

use faer::prelude::*;
use faer::sparse::linalg::solvers::SymbolicLlt;
use faer::sparse::{SparseColMat, Triplet};
use faer::{Col, Side};
use packing::{R, fcc, packing};
use sinterdem::network::{NetworkParams, NetworkSolver};
use sinterdem::schedule::{Schedule, Sign};
use sinterdem::{Sintering, SinteringParams};
use std::time::Instant;

fn rss() -> f64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("VmRSS:"))
                .and_then(|l| l.split_whitespace().nth(1).and_then(|v| v.parse::<f64>().ok()))
        })
        .map_or(0.0, |kb| kb * 1024.0)
}

/// `|A x - b| / |b|` with `A` given by its lower triangle.
fn residual(dim: usize, lower: &[(usize, usize, f64)], x: &[f64], b: &[f64]) -> f64 {
    let mut ax = vec![0.0; dim];
    for &(r, c, v) in lower {
        ax[r] += v * x[c];
        if r != c {
            ax[c] += v * x[r];
        }
    }
    let num: f64 = ax.iter().zip(b).map(|(a, b)| (a - b) * (a - b)).sum();
    let den: f64 = b.iter().map(|b| b * b).sum();
    (num / den).sqrt()
}

fn main() {
    let law = Sintering::new(SinteringParams::default()).unwrap();
    let mut steps = 5usize;
    let mut args = std::env::args().skip(1);
    while let Some(arg) = args.next() {
        if arg == "--steps" {
            steps = args.next().and_then(|s| s.parse().ok()).expect("--steps K");
            continue;
        }
        let (p, domain) = if let Some(path) = arg.strip_prefix("data:") {
            packing(path, 0.0025)
        } else {
            fcc(arg.strip_prefix("fcc:").unwrap_or(&arg).parse().expect("fcc:N"))
        };
        let n = p.len();
        let mut params = NetworkParams::default();
        params.skin = 0.2 * R;
        params.box_stress = Some(Schedule::new("box_stress", 0.0, Sign::Any).unwrap());
        let mut net = NetworkSolver::new(law, law, p, domain, vec![], params).unwrap();
        for _ in 0..steps {
            net.step().unwrap();
        }
        let sys = net.linear_system(net.dt()).unwrap();
        let dim = sys.dimension;
        let pcg_res = residual(dim, &sys.lower, &sys.pcg_solution, &sys.rhs);

        let rss0 = rss();
        let clock = Instant::now();
        let triplets: Vec<Triplet<usize, usize, f64>> = sys
            .lower
            .iter()
            .map(|&(row, col, val)| Triplet::new(row, col, val))
            .collect();
        let a = SparseColMat::<usize, f64>::try_new_from_triplets(dim, dim, &triplets).unwrap();
        let t_matrix = clock.elapsed().as_secs_f64();
        let clock = Instant::now();
        let symbolic = SymbolicLlt::try_new(a.symbolic(), Side::Lower).unwrap();
        let t_symbolic = clock.elapsed().as_secs_f64();
        let clock = Instant::now();
        let llt = faer::sparse::linalg::solvers::Llt::try_new_with_symbolic(symbolic, a.as_ref(), Side::Lower)
            .unwrap();
        let t_numeric = clock.elapsed().as_secs_f64();
        let rss1 = rss();
        let b = Col::<f64>::from_fn(dim, |i| sys.rhs[i]);
        let clock = Instant::now();
        let x = llt.solve(&b);
        let t_solve = clock.elapsed().as_secs_f64();
        let xs: Vec<f64> = (0..dim).map(|i| x[i]).collect();
        let direct_res = residual(dim, &sys.lower, &xs, &sys.rhs);
        let direct = t_matrix + t_symbolic + t_numeric + t_solve;
        println!(
            "{arg}: {n} spheres, {dim} unknowns, {} stored entries of A: PCG {} iterations {:.4} s (residual {pcg_res:.1e}); \
             sparse Cholesky {direct:.4} s = matrix {t_matrix:.4} + symbolic {t_symbolic:.4} + numeric {t_numeric:.4} + \
             solve {t_solve:.4} s (residual {direct_res:.1e}), factor memory {:.0} bytes per sphere; direct/PCG {:.1}x, \
             refactorisation only (numeric + solve) {:.1}x",
            sys.lower.len(),
            sys.pcg_iterations,
            sys.pcg_seconds,
            (rss1 - rss0) / n as f64,
            direct / sys.pcg_seconds,
            (t_numeric + t_solve) / sys.pcg_seconds,
        );
    }
}
