//! Cost of the neighbour search on dense packings like the peer benchmark's.
//!
//! The packings imitate `../shared/peers/data/packing_*.data`: monodisperse spheres of
//! d = 2 mm at packing fraction 0.65 in a periodic cube, skin 2e-4 m. Positions are an fcc
//! lattice scaled to that packing fraction (nearest neighbours 1.044 d apart, 12 of them
//! within the cutoff d + skin = 1.1 d), each site jittered by up to 4 % of d per axis with a
//! seeded LCG, so the benchmark needs no data file and no extra dependency.
//!
//! Groups:
//! - `build`: one full Verlet-list build (cell binning and pair search into reused buffers),
//!   for ~10k particles in lattice order (neighbours close in memory, as after a solver has
//!   sorted its particles by cell) and shuffled (the worst case: a data file in random
//!   order), and for ~100k shuffled;
//! - `needs_rebuild`: the per-step displacement check at ~100k when nothing moved far (the
//!   full pass);
//! - `carry_over`: merging per-pair states from one ~10k list into an equal one.
//!
//! Throughput is per particle. Run with `cargo bench --bench neighbour`; `cargo test
//! --all-targets` runs each one once.

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use glam::DVec3;
use sinterdem::neighbour::{Domain, VerletList, carry_over};
use sinterdem::reference::SplitMix64;
use std::hint::black_box;

/// Sphere diameter of the peer packings, m.
const D: f64 = 2e-3;
/// Neighbour skin of the peer deck, m.
const SKIN: f64 = 2e-4;
/// Packing fraction of the peer packings.
const PHI: f64 = 0.65;

/// A jittered fcc packing of `4 k^3` spheres at packing fraction [`PHI`], optionally in
/// shuffled order: the domain, positions and radii.
fn packing(k: usize, shuffled: bool) -> (Domain, Vec<DVec3>, Vec<f64>) {
    let a = D * (4.0 * std::f64::consts::PI / (6.0 * PHI)).cbrt(); // fcc cell edge
    let l = a * k as f64;
    let basis = [
        DVec3::ZERO,
        DVec3::new(0.5, 0.5, 0.0),
        DVec3::new(0.5, 0.0, 0.5),
        DVec3::new(0.0, 0.5, 0.5),
    ];
    let mut rng = SplitMix64::new(0x5eed_0000_0000_0001);
    let mut x = Vec::with_capacity(4 * k * k * k);
    for cz in 0..k {
        for cy in 0..k {
            for cx in 0..k {
                for b in basis {
                    let site = (DVec3::new(cx as f64, cy as f64, cz as f64) + b) * a;
                    let jitter = rng.vector();
                    x.push(site + jitter * (0.04 * D));
                }
            }
        }
    }
    if shuffled {
        for i in (1..x.len()).rev() {
            let j = (rng.uniform() * (i + 1) as f64) as usize;
            x.swap(i, j.min(i));
        }
    }
    let domain = Domain::periodic_box(DVec3::ZERO, DVec3::splat(l)).expect("valid box");
    let n = x.len();
    (domain, x, vec![0.5 * D; n])
}

fn build(c: &mut Criterion) {
    let mut group = c.benchmark_group("build");
    group.sample_size(20);
    for (name, k, shuffled) in [
        ("10k_sorted", 14, false),
        ("10k_shuffled", 14, true),
        ("100k_shuffled", 29, true),
    ] {
        let (domain, x, r) = packing(k, shuffled);
        let mut list = VerletList::new(SKIN).expect("valid skin");
        list.build(&domain, &x, &r).expect("valid packing"); // grow the buffers once
        group.throughput(Throughput::Elements(x.len() as u64));
        group.bench_with_input(BenchmarkId::from_parameter(name), &(), |b, ()| {
            b.iter(|| {
                list.build(black_box(&domain), black_box(&x), black_box(&r))
                    .expect("valid packing");
                black_box(list.pairs().len())
            });
        });
    }
    group.finish();
}

fn needs_rebuild(c: &mut Criterion) {
    let (domain, x, r) = packing(29, true);
    let mut list = VerletList::new(SKIN).expect("valid skin");
    list.build(&domain, &x, &r).expect("valid packing");
    let moved: Vec<DVec3> = x.iter().map(|p| *p + DVec3::splat(0.2 * SKIN)).collect();
    let mut group = c.benchmark_group("needs_rebuild");
    group.throughput(Throughput::Elements(x.len() as u64));
    group.bench_function("100k", |b| {
        b.iter(|| list.needs_rebuild(black_box(&domain), black_box(&moved)))
    });
    group.finish();
}

fn carry(c: &mut Criterion) {
    let (domain, x, r) = packing(14, true);
    let mut list = VerletList::new(SKIN).expect("valid skin");
    list.build(&domain, &x, &r).expect("valid packing");
    list.build(&domain, &x, &r).expect("valid packing");
    let old: Vec<u64> = (0..list.previous().len() as u64).collect();
    let mut new = Vec::with_capacity(old.len());
    let mut group = c.benchmark_group("carry_over");
    group.throughput(Throughput::Elements(x.len() as u64));
    group.bench_function("10k", |b| {
        b.iter(|| {
            carry_over(list.previous(), black_box(&old), list.pairs(), &mut new, u64::MAX).expect("lengths")
        })
    });
    group.finish();
}

criterion_group!(benches, build, needs_rebuild, carry);
criterion_main!(benches);
