//! One step of the bundled solver on a dense periodic packing like the LAMMPS comparison's
//! (`docs/performance.md`), so that a regression of the pair loop, the force sums, the
//! integrator or a law's evaluation in the loop shows up.
//!
//! The packing (`benches/common/fcc_packing.rs`): 10 976 monodisperse spheres (d = 2 mm,
//! density 2500 kg/m^3) on an fcc lattice whose nearest neighbours are exactly `d` apart, each
//! site jittered by up to 1 % of `d` per axis (a seeded generator), so that about half of the
//! 12 nearest neighbours touch (coordination about 6, as the peer packings' 6.7); random
//! velocities up to 0.05 m/s. The settings of `sinterdem packing`: `dt = 1e-6 s`, skin
//! `2e-4 m`, velocity Verlet.
//!
//! Groups:
//! - `solver_step/10k/threads=T` for T = 1 and 2 (rayon pools of that size): the law of
//!   `sinterdem packing` (clipped linear spring-dashpot, `k_n = 1e4 N/m`, `c_n = m* 2e4 1/s`),
//!   the energy books and drift monitor on (the defaults);
//! - `solver_step_law/L`, 1 thread, the energy books off (as `sinterdem packing` runs): the
//!   same packing and step with law `L` = `kelvin-voigt` (that law), `sintering` (the
//!   illustrative parameters at 1673 K), `blend` (Kelvin-Voigt into sintering half-way
//!   through its ramp, both laws evaluated) and `blend-after` (past the ramp), so that the
//!   laws' cost per contact in a packing step compares side by side.
//!
//! Throughput is per particle. `cargo bench --bench solver_step`; `cargo test --all-targets`
//! runs each once.

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use sinterdem::ContactModel;
use sinterdem::solver::{Solver, SolverParams};

#[path = "common/fcc_packing.rs"]
mod fcc_packing;

/// The packing's solver with `law`: `4 k^3` spheres.
fn solver<L: ContactModel>(law: L, k: usize, params: SolverParams) -> Solver<L> {
    let (particles, domain) = fcc_packing::packing(k);
    Solver::new(law, particles, domain, Vec::new(), params).expect("the packing starts")
}

fn step(c: &mut Criterion) {
    let mut group = c.benchmark_group("solver_step");
    group.sample_size(20);
    for threads in [1, 2] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .expect("a thread pool");
        let mut s = solver(fcc_packing::kelvin_voigt(), 14, fcc_packing::params(true));
        group.throughput(Throughput::Elements(s.particles().len() as u64));
        group.bench_with_input(
            BenchmarkId::new("10k", format!("threads={threads}")),
            &(),
            |b, ()| {
                pool.install(|| b.iter(|| s.step().expect("a stable step")));
            },
        );
    }
    group.finish();
}

/// One law's step in the `solver_step_law` group, on one thread.
fn law_step<L: ContactModel>(c: &mut Criterion, name: &str, law: L, params: SolverParams) {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .expect("a thread pool");
    let mut s = solver(law, 14, params);
    let mut group = c.benchmark_group("solver_step_law");
    group.sample_size(20);
    group.throughput(Throughput::Elements(s.particles().len() as u64));
    group.bench_function(name, |b| {
        pool.install(|| b.iter(|| s.step().expect("a stable step")));
    });
    group.finish();
}

fn laws(c: &mut Criterion) {
    law_step(
        c,
        "kelvin-voigt",
        fcc_packing::kelvin_voigt(),
        fcc_packing::params(false),
    );
    law_step(
        c,
        "sintering",
        fcc_packing::sintering(),
        fcc_packing::sintering_params(false),
    );
    law_step(
        c,
        "blend",
        fcc_packing::blend(false),
        fcc_packing::sintering_params(false),
    );
    law_step(
        c,
        "blend-after",
        fcc_packing::blend(true),
        fcc_packing::sintering_params(false),
    );
}

criterion_group!(benches, step, laws);
criterion_main!(benches);
