//! Reference problems with their exact solutions, and a conformance suite for contact laws.
//!
//! In the manner of a solver library that ships its test models with their analytic solutions,
//! this module holds what the crate's own tests, benchmarks and precision study check the laws
//! against, so that a downstream code (or a new law) can check itself the same way:
//!
//! - [`KelvinVoigtCollision`]: the head-on collision of two bodies through a linear
//!   Kelvin-Voigt contact, with the restitution coefficient and contact time of the unclipped
//!   law (tension allowed while the bodies overlap) and of the no-tension law (the default of
//!   the model), the latter derived in its documentation;
//! - the Maxwell element (spring in series with a dashpot) along four exactly solvable paths,
//!   each a [`MaxwellSolution`]: [`MaxwellLoading`] (constant velocity from rest),
//!   [`MaxwellRelaxation`] (held overlap), [`MaxwellCreep`] (held force) and
//!   [`MaxwellSinusoid`] (harmonic overlap);
//! - [`illustrative_pair`]: the illustrative two-particle parameter set of the model (radius
//!   10 um, 1673 K, the sintering material constants of `docs/model.md`), not a calibrated
//!   material;
//! - [`check_contract`]: every property the [`ContactModel`](crate::ContactModel) documentation
//!   promises, checked on many deterministic, physically bounded cases;
//! - the helpers those need: [`SplitMix64`], a small deterministic generator, and
//!   [`convergence_order`], the least-squares order of a convergence study (on
//!   [`least_squares_slope`]).
//!
//! Forces are compression-positive and overlaps positive in contact, as everywhere in the
//! crate; all quantities are in SI units.

pub mod collision;
pub mod contract;
pub mod convergence;
pub mod illustrative;
pub mod maxwell;
pub mod rng;

pub use collision::KelvinVoigtCollision;
pub use contract::{ContractOptions, ContractViolation, check_contract, check_contract_with};
pub use convergence::{convergence_order, least_squares_slope};
pub use illustrative::{IllustrativePair, illustrative_pair};
pub use maxwell::{MaxwellCreep, MaxwellLoading, MaxwellRelaxation, MaxwellSinusoid, MaxwellSolution};
pub use rng::SplitMix64;
