//! The law benchmark's contacts, shared by `benches/laws.rs` and
//! `examples/law_instructions.rs` (through `#[path]`), so both measure the same inputs.

use sinterdem::Kinematics;
use sinterdem::reference::{IllustrativePair, SplitMix64, illustrative_pair};

/// Contacts per batch: enough to average over varied inputs, small enough for L1/L2.
pub const N: usize = 1024;

/// `N` distinct contacts of particles like the illustrative pair of `docs/model.md`: radii
/// 8-12 um, its density (5900 kg/m^3), overlaps log-uniform in 1e-9..1e-6 m (all below the equilibrium neck, so the sintering law
/// takes its full path), velocities of either sign, 1e-4..1e-2 m/s in magnitude (so the
/// Kelvin-Voigt clip is active on part of them).
pub fn contacts() -> Vec<Kinematics> {
    let mut rng = SplitMix64::new(0x5eed_5eed_5eed_5eed);
    let mass = |radius: f64| {
        IllustrativePair {
            radius,
            ..illustrative_pair()
        }
        .mass()
    };
    (0..N)
        .map(|_| {
            let (ri, rj) = (rng.range(8e-6, 12e-6), rng.range(8e-6, 12e-6));
            let u = rng.log_uniform(1e-9, 1e-6);
            let speed = rng.log_uniform(1e-4, 1e-2);
            let v = if rng.chance(0.5) { speed } else { -speed };
            Kinematics::new(u, v, ri, rj, mass(ri), mass(rj))
        })
        .collect()
}
