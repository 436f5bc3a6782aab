//! Jittered simple-cubic and face-centred-cubic lattices for the solver tests, drawn with the
//! crate's [`SplitMix64`].

use glam::DVec3;
use sinterdem::reference::SplitMix64;

/// A simple-cubic lattice of `n` sites at `spacing` (m), the first site at `spacing/2` from
/// the origin, every site moved by up to `jitter` (m) per axis.
pub fn simple_cubic(n: [usize; 3], spacing: f64, jitter: f64, seed: u64) -> Vec<DVec3> {
    let mut rng = SplitMix64::new(seed);
    let mut x = Vec::with_capacity(n[0] * n[1] * n[2]);
    for k in 0..n[2] {
        for j in 0..n[1] {
            for i in 0..n[0] {
                let site = DVec3::new(i as f64 + 0.5, j as f64 + 0.5, k as f64 + 0.5) * spacing;
                x.push(site + rng.vector() * jitter);
            }
        }
    }
    x
}

/// A face-centred cubic lattice of `cells` conventional cells of edge `a` (m), the lowest
/// layer at height `z0` (m), every site moved by up to `jitter` (m) per axis. Layers are
/// `a/2` apart along z; nearest neighbours `a/sqrt(2)` apart.
pub fn face_centred(cells: [usize; 3], a: f64, z0: f64, jitter: f64, seed: u64) -> Vec<DVec3> {
    let basis = [
        DVec3::new(0.25, 0.25, 0.0),
        DVec3::new(0.75, 0.75, 0.0),
        DVec3::new(0.75, 0.25, 0.5),
        DVec3::new(0.25, 0.75, 0.5),
    ];
    let mut rng = SplitMix64::new(seed);
    let mut x = Vec::with_capacity(4 * cells[0] * cells[1] * cells[2]);
    for k in 0..cells[2] {
        for j in 0..cells[1] {
            for i in 0..cells[0] {
                for b in basis {
                    let site = (DVec3::new(i as f64, j as f64, k as f64) + b) * a + DVec3::Z * z0;
                    x.push(site + rng.vector() * jitter);
                }
            }
        }
    }
    x
}
