//! A law chosen at run time ([`Law`]) handed to generic code ([`LawVisitor`]) without giving
//! up monomorphisation.
//!
//! A solver or a pair model is generic over its law: `Solver<L: ContactModel>` keeps `L::State`
//! per contact and inlines `L::evaluate` into its pair loop. A law read from a file is only
//! known at run time. [`Law::visit`] bridges the two: it matches once, outside every loop, and
//! calls the visitor's generic [`LawVisitor::visit`] with the concrete law, so each arm runs
//! its own monomorphised copy of the generic code.
//!
//! ```
//! use sinterdem::law::{Law, LawVisitor};
//! use sinterdem::{ContactModel, KelvinVoigt, KelvinVoigtParams, Kinematics, Step};
//!
//! /// The force of one contact at rest at overlap `u`, from a fresh state.
//! struct ForceAt(f64);
//! impl LawVisitor for ForceAt {
//!     type Output = f64;
//!     fn visit<L: ContactModel>(self, law: L) -> f64 {
//!         let kin = Kinematics::new(self.0, 0.0, 1e-5, 1e-5, 1e-11, 1e-11);
//!         let step = Step::new(1e-9, 0.0, 293.0).unwrap();
//!         law.activate(&kin, &step, 0.0).1.total
//!     }
//! }
//!
//! let law = Law::from(KelvinVoigt::new(KelvinVoigtParams::default())?);
//! assert_eq!(law.name(), "kelvin-voigt");
//! assert_eq!(law.visit(ForceAt(1e-8)), 1e4 * 1e-8); // k_n u
//! # Ok::<(), sinterdem::ParameterError>(())
//! ```

use super::{Blend, ContactModel, KelvinVoigt, Maxwell, Sintering};

/// One of the crate's laws, chosen at run time (a scene's `[law] kind`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Law {
    /// Compaction: spring and dashpot in parallel.
    KelvinVoigt(KelvinVoigt),
    /// A constant-viscosity Maxwell element.
    Maxwell(Maxwell),
    /// Sintering: a Maxwell element with diffusion viscosity and the driving force.
    Sintering(Sintering),
    /// Compaction blended into sintering along a ramp.
    Blend(Blend<KelvinVoigt, Sintering>),
}

/// Generic code that runs with whichever law a [`Law`] holds: see [`Law::visit`].
pub trait LawVisitor {
    /// What the visit returns.
    type Output;

    /// Runs with the concrete law; monomorphised once per law type.
    fn visit<L: ContactModel>(self, law: L) -> Self::Output;
}

impl Law {
    /// Hands the law, as its own type, to `visitor`.
    pub fn visit<V: LawVisitor>(self, visitor: V) -> V::Output {
        match self {
            Self::KelvinVoigt(law) => visitor.visit(law),
            Self::Maxwell(law) => visitor.visit(law),
            Self::Sintering(law) => visitor.visit(law),
            Self::Blend(law) => visitor.visit(law),
        }
    }

    /// The law as the quasi-static solver runs it, [`ContactModel::quasi_static`]: the
    /// Maxwell, sintering and blend laws without their elastic-rate dashpot.
    #[must_use]
    pub fn quasi_static(&self) -> Self {
        match self {
            Self::KelvinVoigt(law) => Self::KelvinVoigt(law.quasi_static()),
            Self::Maxwell(law) => Self::Maxwell(law.quasi_static()),
            Self::Sintering(law) => Self::Sintering(law.quasi_static()),
            Self::Blend(law) => Self::Blend(law.quasi_static()),
        }
    }

    /// The law's name, [`ContactModel::name`]: `"kelvin-voigt"`, `"maxwell"`, `"sintering"`
    /// or `"blend"`, as a scene's `[law] kind` spells it.
    #[must_use]
    pub fn name(&self) -> &'static str {
        match self {
            Self::KelvinVoigt(law) => law.name(),
            Self::Maxwell(law) => law.name(),
            Self::Sintering(law) => law.name(),
            Self::Blend(law) => law.name(),
        }
    }
}

impl From<KelvinVoigt> for Law {
    fn from(law: KelvinVoigt) -> Self {
        Self::KelvinVoigt(law)
    }
}

impl From<Maxwell> for Law {
    fn from(law: Maxwell) -> Self {
        Self::Maxwell(law)
    }
}

impl From<Sintering> for Law {
    fn from(law: Sintering) -> Self {
        Self::Sintering(law)
    }
}

impl From<Blend<KelvinVoigt, Sintering>> for Law {
    fn from(law: Blend<KelvinVoigt, Sintering>) -> Self {
        Self::Blend(law)
    }
}
