//! Compaction: the Kelvin-Voigt contact, a spring parallel to a dashpot (`docs/model.md`,
//! *Compaction: Kelvin-Voigt*).

use super::{ContactForce, ContactModel, Step};
use crate::error::ParameterError;
use crate::geometry::Kinematics;
use crate::material::KelvinVoigtParams;

/// Kelvin-Voigt normal contact: spring `k_n` parallel to dashpot `c_n`.
///
/// ```text
/// F = k_n u + c_n v               while u > 0          (no_tension = false)
/// F = max(0, k_n u + c_n v)       while u > 0          (no_tension = true, the default)
/// ```
///
/// `u` overlap (m), `v = du/dt` (m/s, approach positive), `k_n` in N/m, `c_n` in N s/m, `F` in N,
/// compression-positive. The clip is reported as a limit on the dashpot,
/// `damping = max(c_n v, -k_n u)`, so that `total = elastic + damping` always holds. The law has
/// no state.
///
/// ```
/// use sinterdem::{ContactModel, Kinematics, KelvinVoigt, KelvinVoigtParams, Step};
/// use sinterdem::material::{Damping, Stiffness};
/// let law = KelvinVoigt::new(KelvinVoigtParams {
///     stiffness: Stiffness::Constant(1e4),
///     damping: Damping::Coefficient(0.1),
///     no_tension: true,
/// })?;
/// let step = Step::new(1e-6, 0.0, 300.0)?;
/// // 1 um overlap, separating at 1 m/s: the dashpot would pull (-0.1 N) but is clipped.
/// let kin = Kinematics::new(1e-6, -1.0, 1e-3, 1e-3, 1e-5, 1e-5);
/// let f = law.evaluate(&kin, &mut (), &step);
/// assert_eq!(f.elastic, 1e-2);
/// assert_eq!(f.damping, -1e-2);
/// assert_eq!(f.total, 0.0);
/// # Ok::<(), sinterdem::ParameterError>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(try_from = "KelvinVoigtParams", into = "KelvinVoigtParams")
)]
pub struct KelvinVoigt {
    params: KelvinVoigtParams,
    /// The parameters' form, matched once per contact instead of the stiffness and the
    /// damping in turn.
    form: Form,
}

/// The coefficients of [`KelvinVoigt`] as its parameters fix them: a constant stiffness with
/// each kind of dashpot resolved at construction, the Hertz-linearised one computed per
/// contact from the parameters (the same expressions as [`KelvinVoigt::coefficients`]).
#[derive(Debug, Clone, Copy, PartialEq)]
enum Form {
    /// `k_n` constant, `c_n = m* gamma_n`.
    PerUnitMass { k: f64, gamma: f64 },
    /// `k_n` constant, `c_n` constant (also no dashpot: `c_n = 0`).
    Coefficient { k: f64, c: f64 },
    /// `k_n` constant, `c_n = 2 xi sqrt(m* k_n)`: `two_xi = 2 xi`.
    Ratio { k: f64, two_xi: f64 },
    /// The stiffness depends on the contact.
    General,
}

impl Form {
    fn of(params: &KelvinVoigtParams) -> Self {
        use crate::material::{Damping, Stiffness};
        match (params.stiffness, params.damping) {
            (Stiffness::Constant(k), Damping::PerUnitMass(gamma)) => Self::PerUnitMass { k, gamma },
            (Stiffness::Constant(k), Damping::Coefficient(c)) => Self::Coefficient { k, c },
            (Stiffness::Constant(k), Damping::None) => Self::Coefficient { k, c: 0.0 },
            // `2.0 * xi * s` is `(2.0 * xi) * s`: the product taken once here is the same.
            (Stiffness::Constant(k), Damping::Ratio(xi)) => Self::Ratio { k, two_xi: 2.0 * xi },
            (Stiffness::Hertz { .. }, _) => Self::General,
        }
    }
}

impl KelvinVoigt {
    /// Validates `params` into the law.
    ///
    /// # Errors
    /// A [`ParameterError`] for the first parameter out of range.
    pub fn new(params: KelvinVoigtParams) -> Result<Self, ParameterError> {
        params.stiffness.validate()?;
        params.damping.validate()?;
        Ok(Self {
            params,
            form: Form::of(&params),
        })
    }

    /// The validated parameters.
    #[must_use]
    pub fn params(&self) -> &KelvinVoigtParams {
        &self.params
    }

    /// `(k_n, c_n)` of the contact `kin`.
    #[must_use]
    #[inline]
    pub fn coefficients(&self, kin: &Kinematics) -> (f64, f64) {
        // The packing run's form first (LLVM merges the test into the match's jump table
        // all the same; kept as measured).
        if let Form::PerUnitMass { k, gamma } = self.form {
            return (k, gamma * kin.effective_mass);
        }
        match self.form {
            Form::PerUnitMass { k, gamma } => (k, gamma * kin.effective_mass),
            Form::Coefficient { k, c } => (k, c),
            Form::Ratio { k, two_xi } => (k, two_xi * (kin.effective_mass * k).sqrt()),
            Form::General => {
                let k = self.params.stiffness.at(kin);
                (k, self.params.damping.coefficient(k, kin.effective_mass))
            }
        }
    }
}

impl ContactModel for KelvinVoigt {
    type State = ();

    fn name(&self) -> &'static str {
        "kelvin-voigt"
    }

    /// The law without a dashpot set by the mass (`Damping::Ratio`, `Damping::PerUnitMass`):
    /// a model without inertia has no `m*` to set it by, and at a contact on the no-tension
    /// clip such a dashpot's tangent `c_n/dt` makes the clip a kink of slope growing without
    /// bound as the step shrinks (`docs/network.md`, *The laws it runs*). A given coefficient
    /// (`Damping::Coefficient`) is a property of the contact and is kept.
    ///
    /// ```
    /// use sinterdem::material::Damping;
    /// use sinterdem::{ContactModel, KelvinVoigt, KelvinVoigtParams};
    /// let law = KelvinVoigt::new(KelvinVoigtParams::default())?; // Damping::Ratio
    /// assert_eq!(law.quasi_static().params().damping, Damping::None);
    /// let given = KelvinVoigt::new(KelvinVoigtParams {
    ///     damping: Damping::Coefficient(0.1),
    ///     ..KelvinVoigtParams::default()
    /// })?;
    /// assert_eq!(given.quasi_static().params().damping, Damping::Coefficient(0.1));
    /// # Ok::<(), sinterdem::ParameterError>(())
    /// ```
    fn quasi_static(&self) -> Self {
        use crate::material::Damping;
        match self.params.damping {
            Damping::Ratio(_) | Damping::PerUnitMass(_) => {
                let params = KelvinVoigtParams {
                    damping: Damping::None,
                    ..self.params
                };
                Self {
                    params,
                    form: Form::of(&params),
                }
            }
            Damping::None | Damping::Coefficient(_) => *self,
        }
    }

    /// No driving force.
    fn has_driving(&self) -> bool {
        false
    }

    /// Only the Hertz-linearised stiffness reads the effective radius.
    fn reads_effective_radius(&self) -> bool {
        matches!(self.params.stiffness, crate::material::Stiffness::Hertz { .. })
    }

    #[inline]
    fn evaluate(&self, kin: &Kinematics, _state: &mut (), _step: &Step) -> ContactForce {
        if !kin.in_contact() {
            return ContactForce::ZERO;
        }
        let (k, c) = self.coefficients(kin);
        let elastic = k * kin.overlap;
        let mut damping = c * kin.normal_velocity;
        if self.params.no_tension {
            // The spring never pulls while u > 0, so only the dashpot can make the sum negative.
            damping = clip(damping, elastic);
        }
        ContactForce {
            total: elastic + damping,
            elastic,
            viscous: 0.0,
            damping,
            driving: 0.0,
            stiffness: k,
            damping_coefficient: c,
            relaxation_time: f64::INFINITY,
            dissipation: damping * kin.normal_velocity,
            dissipated_work: 0.0,
        }
    }

    /// `k_n + c_n/dt` in contact, 0 where the no-tension clip holds the force at 0.
    fn tangent(&self, kin: &Kinematics, _state: &(), step: &Step) -> f64 {
        if !kin.in_contact() {
            return 0.0;
        }
        let (k, c) = self.coefficients(kin);
        if self.params.no_tension && c * kin.normal_velocity < -k * kin.overlap {
            return 0.0;
        }
        k + c / step.dt()
    }
}

/// `damping.max(-elastic)` as the compiled `max` has it (`-elastic` where `damping` is NaN,
/// `damping` where only `elastic` is, `damping` of two equal zeros), with one comparison on
/// the usual path instead of `max`'s NaN blend.
#[inline(always)]
fn clip(damping: f64, elastic: f64) -> f64 {
    if damping >= -elastic || (elastic.is_nan() && !damping.is_nan()) {
        damping
    } else {
        -elastic
    }
}

/// With serde a law reads and writes as its parameters, validated on reading (what it
/// derives from them, and caches, is rebuilt by the same expressions).
#[cfg(feature = "serde")]
impl TryFrom<KelvinVoigtParams> for KelvinVoigt {
    type Error = ParameterError;

    fn try_from(params: KelvinVoigtParams) -> Result<Self, ParameterError> {
        Self::new(params)
    }
}

#[cfg(feature = "serde")]
impl From<KelvinVoigt> for KelvinVoigtParams {
    fn from(law: KelvinVoigt) -> Self {
        law.params
    }
}
