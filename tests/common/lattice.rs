//! A jittered simple-cubic lattice for the solver tests, drawn with the crate's
//! [`SplitMix64`].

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
