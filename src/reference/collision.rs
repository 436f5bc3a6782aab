//! The head-on collision of two bodies through a linear Kelvin-Voigt contact.

use crate::error::{ParameterError, positive, within};
use crate::geometry::Kinematics;
use crate::law::KelvinVoigt;
use core::f64::consts::PI;

/// Head-on collision of two bodies through a linear Kelvin-Voigt contact, from first touch
/// (`u = 0`) at approach velocity `v0`: the damped oscillator `m* u'' + c u' + k u = 0`,
/// `u(0) = 0`, `u'(0) = v0`, `c = 2 xi sqrt(m* k)`, `0 <= xi < 1`, whose solution is
///
/// ```text
/// u(t) = (v0/w) exp(-xi w0 t) sin(w t),   w0 = sqrt(k/m*),   w = w0 sqrt(1 - xi^2).
/// ```
///
/// Units: `k` in N/m, `m*` in kg, `v0` in m/s, `u` in m, `t` in s. The overlap `u` is positive
/// in contact and `u' > 0` while the bodies approach; the restitution coefficient is
/// `e = -u'(end)/v0`, the ratio of the separation speed to the approach speed.
///
/// **Unclipped** law (`F = k u + c u'` while `u > 0`, tension allowed): the contact ends when
/// the overlap returns to zero, at `t_c = pi/w`, with `e = -u'(t_c)/v0 =
/// exp(-pi xi/sqrt(1 - xi^2))`.
///
/// **Clipped** law (`F = max(0, k u + c u')`, the no-tension default of the model): the contact
/// ends when the force returns to zero, which happens before the overlap does. Derivation
/// (after Schwager and Poeschel, Granular Matter 9, 2007, 465-469), with `theta = w t`:
///
/// ```text
/// u'(t)      = v0 exp(-xi w0 t) [cos(theta) - (xi/sqrt(1 - xi^2)) sin(theta)]
/// k u + c u' = m* v0 exp(-xi w0 t) [w0^2 (1 - 2 xi^2)/w sin(theta) + 2 xi w0 cos(theta)]
///            ∝ (1 - 2 xi^2) sin(theta) + 2 xi sqrt(1 - xi^2) cos(theta)      (times w/w0^2)
/// ```
///
/// Put `xi = sin(beta)`, `beta in [0, pi/2)`: then `1 - 2 xi^2 = cos(2 beta)` and
/// `2 xi sqrt(1 - xi^2) = sin(2 beta)`, so the force is proportional to `sin(theta + 2 beta)`.
/// It starts positive (`2 xi w0 m* v0` at `t = 0`) and first vanishes at
/// `theta* = pi - 2 beta`:
///
/// ```text
/// t* = (pi - 2 asin(xi)) / (w0 sqrt(1 - xi^2))          (< pi/w: the overlap is still > 0)
/// ```
///
/// At `theta*`, `cos(theta*) = -cos(2 beta)`, `sin(theta*) = sin(2 beta)` and
/// `xi/sqrt(1 - xi^2) = tan(beta)`, so the bracket of `u'` is
/// `-cos(2 beta) - tan(beta) sin(2 beta) = -(cos(2 beta) + 2 sin^2(beta)) = -1`, hence
///
/// ```text
/// e_clipped = -u'(t*)/v0 = exp(-xi w0 t*) = exp(-xi (pi - 2 asin(xi)) / sqrt(1 - xi^2)).
/// ```
///
/// After `t*` the bodies fly apart at `u' = -e v0` and `k u + c u'` only decreases
/// (`= k u'(t*) (t - t*) < 0`), so the contact does not reload. Since `pi - 2 asin(xi) < pi`,
/// `e_clipped > e_unclipped` for every `xi > 0`: the clip removes the dashpot's pull at the end
/// of the contact.
///
/// ```
/// use sinterdem::reference::KelvinVoigtCollision;
///
/// let c = KelvinVoigtCollision {
///     stiffness: 1e4,
///     effective_mass: 1e-3,
///     damping_ratio: 0.5,
///     approach_velocity: 0.1,
/// };
/// c.validate()?;
/// // Unclipped: e = exp(-pi xi/sqrt(1 - xi^2)), t_c = pi/w.
/// assert!((c.restitution(false) - (-std::f64::consts::PI / 3f64.sqrt()).exp()).abs() < 1e-15);
/// // Clipped: asin(1/2) = pi/6, so t* = (2 pi/3)/w and e = exp(-(2 pi/3)/sqrt(3)).
/// assert!((c.contact_time(true) / c.contact_time(false) - 2.0 / 3.0).abs() < 1e-15);
/// assert!(c.restitution(true) > c.restitution(false));
/// # Ok::<(), sinterdem::ParameterError>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KelvinVoigtCollision {
    /// Spring `k` in N/m (finite, > 0).
    pub stiffness: f64,
    /// Effective mass `m* = m_i m_j/(m_i + m_j)` in kg (finite, > 0).
    pub effective_mass: f64,
    /// Damping ratio `xi` in `[0, 1)`.
    pub damping_ratio: f64,
    /// Approach velocity `v0` in m/s at first touch (finite, > 0).
    pub approach_velocity: f64,
}

impl KelvinVoigtCollision {
    /// The collision that `law` gives a contact like `kin`: its spring and dashpot
    /// ([`KelvinVoigt::coefficients`]), `m*` and, as `v0`, the approach velocity of `kin`.
    /// The clip is not part of the problem: ask [`restitution`](Self::restitution) and
    /// [`contact_time`](Self::contact_time) for the law's `no_tension`.
    ///
    /// # Errors
    /// A [`ParameterError`] from [`validate`](Self::validate), for example an overdamped
    /// contact (`xi >= 1`, no rebound) or a `kin` that is not approaching.
    pub fn for_contact(law: &KelvinVoigt, kin: &Kinematics) -> Result<Self, ParameterError> {
        let (k, c) = law.coefficients(kin);
        let collision = Self {
            stiffness: k,
            effective_mass: kin.effective_mass,
            damping_ratio: c / (2.0 * (kin.effective_mass * k).sqrt()),
            approach_velocity: kin.normal_velocity,
        };
        collision.validate()?;
        Ok(collision)
    }

    /// Checks every field.
    ///
    /// # Errors
    /// A [`ParameterError`] for the first field out of range.
    pub fn validate(&self) -> Result<(), ParameterError> {
        positive("stiffness", self.stiffness, "a finite value > 0 N/m")?;
        positive("effective_mass", self.effective_mass, "a finite value > 0 kg")?;
        within(
            "damping_ratio",
            self.damping_ratio,
            0.0,
            1.0 - f64::EPSILON,
            "a value in [0, 1) (an overdamped contact does not rebound)",
        )?;
        positive(
            "approach_velocity",
            self.approach_velocity,
            "a finite value > 0 m/s",
        )
        .map(drop)
    }

    /// Undamped angular frequency `w0 = sqrt(k/m*)` in 1/s.
    #[must_use]
    pub fn omega0(&self) -> f64 {
        (self.stiffness / self.effective_mass).sqrt()
    }

    /// Damped angular frequency `w = w0 sqrt(1 - xi^2)` in 1/s.
    #[must_use]
    pub fn omega(&self) -> f64 {
        self.omega0() * (1.0 - self.damping_ratio.powi(2)).sqrt()
    }

    /// Dashpot `c = 2 xi sqrt(m* k)` in N s/m.
    #[must_use]
    pub fn damping_coefficient(&self) -> f64 {
        2.0 * self.damping_ratio * (self.effective_mass * self.stiffness).sqrt()
    }

    /// Overlap `u(t)` in m while in contact.
    #[must_use]
    pub fn overlap(&self, t: f64) -> f64 {
        let decay = (-self.damping_ratio * self.omega0() * t).exp();
        self.approach_velocity / self.omega() * decay * (self.omega() * t).sin()
    }

    /// Overlap rate `u'(t)` in m/s while in contact (> 0 approaching).
    #[must_use]
    pub fn velocity(&self, t: f64) -> f64 {
        let xi = self.damping_ratio;
        let decay = (-xi * self.omega0() * t).exp();
        let th = self.omega() * t;
        self.approach_velocity * decay * (th.cos() - xi / (1.0 - xi * xi).sqrt() * th.sin())
    }

    /// Unclipped contact time `t_c = pi/(w0 sqrt(1 - xi^2))` in s.
    #[must_use]
    pub fn contact_time_unclipped(&self) -> f64 {
        PI / self.omega()
    }

    /// Unclipped restitution `e = exp(-pi xi/sqrt(1 - xi^2))`.
    #[must_use]
    pub fn restitution_unclipped(&self) -> f64 {
        let xi = self.damping_ratio;
        (-PI * xi / (1.0 - xi * xi).sqrt()).exp()
    }

    /// Clipped (no-tension) contact time `t* = (pi - 2 asin(xi))/(w0 sqrt(1 - xi^2))` in s.
    #[must_use]
    pub fn contact_time_clipped(&self) -> f64 {
        (PI - 2.0 * self.damping_ratio.asin()) / self.omega()
    }

    /// Clipped (no-tension) restitution `e = exp(-xi (pi - 2 asin(xi))/sqrt(1 - xi^2))`.
    #[must_use]
    pub fn restitution_clipped(&self) -> f64 {
        (-self.damping_ratio * self.omega0() * self.contact_time_clipped()).exp()
    }

    /// Contact time in s of the law with (`no_tension`) or without the clip.
    #[must_use]
    pub fn contact_time(&self, no_tension: bool) -> f64 {
        if no_tension {
            self.contact_time_clipped()
        } else {
            self.contact_time_unclipped()
        }
    }

    /// Restitution coefficient of the law with (`no_tension`) or without the clip.
    #[must_use]
    pub fn restitution(&self, no_tension: bool) -> f64 {
        if no_tension {
            self.restitution_clipped()
        } else {
            self.restitution_unclipped()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::KelvinVoigtParams;
    use crate::material::{Damping, Stiffness};

    /// The clipped end is where `k u + c u'` vanishes and the clipped restitution is
    /// `-u'(t*)/v0` (1e-12); the unclipped end is where `u` returns to 0 with `-u'(t_c)/v0 = e`.
    #[test]
    fn closed_forms_agree_with_the_trajectory() {
        for xi in [0.0, 0.05, 0.5, 0.9] {
            let c = KelvinVoigtCollision {
                stiffness: 1e4,
                effective_mass: 7.5e-4,
                damping_ratio: xi,
                approach_velocity: 0.1,
            };
            let (ts, tc) = (c.contact_time_clipped(), c.contact_time_unclipped());
            let force = c.stiffness * c.overlap(ts) + c.damping_coefficient() * c.velocity(ts);
            assert!(force.abs() <= 1e-12 * c.stiffness * c.approach_velocity / c.omega0());
            assert!((-c.velocity(ts) / 0.1 - c.restitution_clipped()).abs() <= 1e-12);
            assert!(c.overlap(tc).abs() <= 1e-12 * 0.1 / c.omega0());
            assert!((-c.velocity(tc) / 0.1 - c.restitution_unclipped()).abs() <= 1e-12);
        }
    }

    #[test]
    fn for_contact_reads_the_law() {
        let law = KelvinVoigt::new(KelvinVoigtParams {
            stiffness: Stiffness::Constant(1e4),
            damping: Damping::Ratio(0.3),
            no_tension: true,
        })
        .unwrap();
        let kin = Kinematics::new(0.0, 0.1, 1e-3, 1e-3, 2e-3, 2e-3);
        let c = KelvinVoigtCollision::for_contact(&law, &kin).unwrap();
        assert_eq!(
            (c.stiffness, c.effective_mass, c.approach_velocity),
            (1e4, 1e-3, 0.1)
        );
        assert!((c.damping_ratio - 0.3).abs() < 1e-15);
        let receding = Kinematics {
            normal_velocity: -0.1,
            ..kin
        };
        let err = KelvinVoigtCollision::for_contact(&law, &receding).unwrap_err();
        assert_eq!(err.parameter, "approach_velocity");
    }
}
