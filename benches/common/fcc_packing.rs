//! The solver benchmark's packing and laws, shared by `benches/solver_step.rs` and
//! `examples/law_packing.rs` (through `#[path]`), so both step the same packing.
//!
//! The packing: `4 k^3` monodisperse spheres (d = 2 mm, density 2500 kg/m^3) on an fcc
//! lattice whose nearest neighbours are exactly `d` apart, each site jittered by up to 1 % of
//! `d` per axis (a seeded generator), so that about half of the 12 nearest neighbours touch
//! (coordination about 6, as the peer packings' 6.7); random velocities up to 0.05 m/s. The
//! settings of `sinterdem packing`: `dt = 1e-6 s`, skin `2e-4 m`, velocity Verlet.

#![allow(dead_code)] // each user takes the part it needs

use glam::DVec3;
use sinterdem::integrate::Integrator;
use sinterdem::material::{Damping, Stiffness};
use sinterdem::neighbour::Domain;
use sinterdem::reference::SplitMix64;
use sinterdem::schedule::Schedule;
use sinterdem::solver::{Particles, SolverParams, TimeStep};
use sinterdem::{Blend, KelvinVoigt, KelvinVoigtParams, Ramp, Sintering, SinteringParams};

/// Sphere diameter, m.
pub const D: f64 = 2e-3;

/// The packing of `4 k^3` spheres and its periodic box.
pub fn packing(k: usize) -> (Particles, Domain) {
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
    (particles, domain)
}

/// The solver settings of `sinterdem packing`, with the energy books on or off.
pub fn params(books: bool) -> SolverParams {
    let mut params = SolverParams::default();
    params.integrator = Integrator::VelocityVerlet;
    params.time_step = TimeStep::Fixed(1.0e-6);
    params.skin = 2.0e-4;
    if !books {
        params.energy_books = false;
        params.energy_drift_limit = None;
    }
    params
}

/// The settings of [`params`] at the sintering temperature of the illustrative pair
/// (1673 K), for the sintering law and the blend.
pub fn sintering_params(books: bool) -> SolverParams {
    let mut params = params(books);
    params.temperature = Schedule::temperature(1673.0).expect("a valid temperature");
    params
}

/// The law of `sinterdem packing` (and LAMMPS's deck): clipped linear spring-dashpot,
/// `k_n = 1e4 N/m`, `c_n = m* 2e4 1/s`.
pub fn kelvin_voigt() -> KelvinVoigt {
    KelvinVoigt::new(KelvinVoigtParams {
        stiffness: Stiffness::Constant(1.0e4),
        damping: Damping::PerUnitMass(2.0e4),
        no_tension: true,
    })
    .expect("valid law")
}

/// The sintering law with the illustrative parameters (`k_n = 1e4 N/m`, the exponential
/// scheme, `R_s = 2 R*`, the Coble neck).
pub fn sintering() -> Sintering {
    Sintering::new(SinteringParams::default()).expect("valid law")
}

/// [`sintering`] with its diffusivity scaled by `time_scale` (the model's time scaling):
/// `1e14` puts this packing's `r = dt/tau` around 0.01 at the start (median 0.015, a tenth of
/// the contacts below 2.6e-3, a tenth above 0.44: `law_packing r`), where the exponential
/// update changes its path.
pub fn sintering_scaled(time_scale: f64) -> Sintering {
    Sintering::new(SinteringParams {
        time_scale,
        ..SinteringParams::default()
    })
    .expect("valid law")
}

/// [`kelvin_voigt`] blended into [`sintering`]: `after = false` half-way through a ramp of
/// 1 s for the whole run (`w` = 1/2 at `t = 0`, both laws evaluated), `after = true` past
/// its end (the sintering law alone, through the blend).
pub fn blend(after: bool) -> Blend<KelvinVoigt, Sintering> {
    let start = if after { -2.0 } else { -0.5 };
    let ramp = Ramp::Time { start, duration: 1.0 };
    Blend::new(kelvin_voigt(), sintering(), ramp).expect("valid ramp")
}
