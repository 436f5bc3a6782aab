//! One step of the bundled solver on a dense periodic packing like the LAMMPS comparison's
//! (`docs/performance.md`), so that a regression of the pair loop, the force sums or the
//! integrator shows up.
//!
//! The packing: 10 976 monodisperse spheres (d = 2 mm, density 2500 kg/m^3) on an fcc
//! lattice whose nearest neighbours are exactly `d` apart, each site jittered by up to 1 % of
//! `d` per axis (a seeded generator), so that about half of the 12 nearest neighbours touch
//! (coordination about 6, as the peer packings' 6.7); random velocities up to 0.05 m/s. The
//! law and settings of `sinterdem packing`: clipped linear spring-dashpot, `k_n = 1e4 N/m`,
//! `c_n = m* 2e4 1/s`, `dt = 1e-6 s`, skin `2e-4 m`, velocity Verlet, the energy books and
//! drift monitor on (the defaults).
//!
//! Groups: `solver_step/10k/threads=T` for T = 1 and 2 (rayon pools of that size). Throughput
//! is per particle. `cargo bench --bench solver_step`; `cargo test --all-targets` runs each
//! once.

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use glam::DVec3;
use sinterdem::integrate::Integrator;
use sinterdem::material::{Damping, Stiffness};
use sinterdem::neighbour::Domain;
use sinterdem::reference::SplitMix64;
use sinterdem::solver::{Particles, Solver, SolverParams, TimeStep};
use sinterdem::{KelvinVoigt, KelvinVoigtParams};

/// Sphere diameter, m.
const D: f64 = 2e-3;

/// The packing's solver: `4 k^3` spheres.
fn solver(k: usize) -> Solver<KelvinVoigt> {
    let a = D * std::f64::consts::SQRT_2; // fcc cell edge: nearest neighbours `d` apart
    let basis = [
        DVec3::ZERO,
        DVec3::new(0.5, 0.5, 0.0),
        DVec3::new(0.5, 0.0, 0.5),
        DVec3::new(0.0, 0.5, 0.5),
    ];
    let mut rng = SplitMix64::new(0x5eed_0000_0000_0002);
    let (mut x, mut v) = (Vec::new(), Vec::new());
    for cz in 0..k {
        for cy in 0..k {
            for cx in 0..k {
                for b in basis {
                    let site = (DVec3::new(cx as f64, cy as f64, cz as f64) + b) * a;
                    x.push(site + DVec3::splat(0.01 * D) + rng.vector() * (0.01 * D));
                    v.push(rng.vector() * 0.05);
                }
            }
        }
    }
    let n = x.len();
    let domain = Domain::periodic_box(DVec3::ZERO, DVec3::splat(a * k as f64)).expect("valid box");
    let particles = Particles::new(x, v, vec![0.5 * D; n], 2500.0, 1.0).expect("valid particles");
    let law = KelvinVoigt::new(KelvinVoigtParams {
        stiffness: Stiffness::Constant(1.0e4),
        damping: Damping::PerUnitMass(2.0e4),
        no_tension: true,
    })
    .expect("valid law");
    let mut params = SolverParams::default();
    params.integrator = Integrator::VelocityVerlet;
    params.time_step = TimeStep::Fixed(1.0e-6);
    params.skin = 2.0e-4;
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
        let mut s = solver(14);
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

criterion_group!(benches, step);
criterion_main!(benches);
