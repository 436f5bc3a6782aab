#![warn(missing_docs)]
//! # sinterdem
//!
//! Discrete-element (DEM) normal contact laws for powder compaction and sintering, after the
//! viscoelastic model of Nosewicz, Rojek et al.:
//!
//! - compaction: [`KelvinVoigt`], a spring parallel to a dashpot, without tension;
//! - sintering: [`Sintering`], a Maxwell element (spring in series with a dashpot) in parallel
//!   with the sintering driving force, its viscosity from grain-boundary diffusion;
//! - the transition: [`Blend`], one law faded into the other along a smooth ramp.
//!
//! Every law implements [`ContactModel`]: one call per contact per step advances the contact's
//! own state (kept by the caller) and returns the normal force decomposed into its parts.
//! Tangential forces are not part of the model.
//!
//! ## Quick start
//!
//! ```
//! use sinterdem::{ContactModel, KelvinVoigt, KelvinVoigtParams, Step};
//! use sinterdem::geometry::{sphere_sphere, Sphere};
//! use glam::DVec3;
//!
//! let law = KelvinVoigt::new(KelvinVoigtParams::default())?; // k_n = 1e4 N/m, xi = 0.7
//! let r = 1e-3;
//! let m = 2500.0 * 4.0 / 3.0 * std::f64::consts::PI * r * r * r;
//! let i = Sphere { position: DVec3::ZERO, velocity: DVec3::new(0.05, 0.0, 0.0), radius: r, mass: m };
//! let j = Sphere { position: DVec3::new(2.0 * r - 1e-6, 0.0, 0.0), velocity: DVec3::ZERO, radius: r, mass: m };
//!
//! let contact = sphere_sphere(&i, &j);
//! let step = Step::new(1e-6, 0.0, 293.0)?;
//! let f = law.evaluate(&contact.kinematics, &mut (), &step);
//! let force_on_j = f.total * contact.normal; // and -f.total * normal on i
//! assert!(force_on_j.x > 0.0);
//! # Ok::<(), sinterdem::ParameterError>(())
//! ```
//!
//! The equations, units and sign conventions are in each law's documentation and in
//! `docs/model.md`. [`reference`](mod@reference) holds the exact solutions the laws are tested
//! against (a Kelvin-Voigt collision, the Maxwell element's relaxation and creep), the model's
//! illustrative parameter set and [`reference::check_contract`], the conformance suite a new
//! law runs in its own tests. With the `serde` feature, the `spec` module reads laws, scenes
//! and two-particle studies from files (the keys are in `docs/scenes.md` and `docs/pair.md`).

pub mod error;
pub mod geometry;
pub mod integrate;
pub mod law;
mod ledger;
pub mod material;
pub mod neighbour;
pub mod network;
pub mod pair;
pub mod reference;
pub mod schedule;
pub mod solver;
#[cfg(feature = "serde")]
pub mod spec;
pub mod stability;
pub mod step_control;

pub use error::ParameterError;
pub use geometry::Kinematics;
pub use law::{
    Blend, BlendState, ContactForce, ContactModel, KelvinVoigt, Maxwell, MaxwellScheme, MaxwellState, Ramp,
    Sintering, Step, smoothstep,
};
pub use material::{KelvinVoigtParams, MaxwellParams, SinteringParams};
