//! The exact two-particle reference: quasi-static, purely viscous neck growth (`docs/model.md`,
//! *The two-particle reference*).
//!
//! # The problem
//!
//! Two massless particles under a constant compressive load `P >= 0` (N), the Maxwell spring
//! rigid (`k_n -> infinity`, so the overlap is all viscous and `dF_M/dt = 0`): the dashpot
//! carries the driving force plus the load,
//!
//! ```text
//! eta(a) du/dt = F_s(a) + P,   eta = pi a^4/(8 D_eff),   F_s = pi gamma_s (A + B a),   a^2 = kappa u
//! ```
//!
//! with `A = 4 R_s (1 - cos(psi/2))` (m), `B = sin(psi/2)`, `kappa` (m) from the neck law and
//! `D_eff(T)` (m^5/(N s)) from [`Sintering`]. The coefficients come from the law itself
//! ([`Sintering::driving_coefficients`], [`Sintering::neck_kappa`],
//! [`Sintering::sintering_radius`], [`Sintering::diffusivity`]), so this module holds no
//! physics of its own.
//!
//! # Derivation
//!
//! Dividing by `eta`,
//!
//! ```text
//! du/dt = 8 D_eff (C + G a)/a^4,   C = gamma_s A + P/pi  (N),   G = gamma_s B  (N/m).
//! ```
//!
//! With `u = a^2/kappa`, `du/dt = (2a/kappa) da/dt`, so `da/dt = 4 kappa D_eff (C + G a)/a^5`.
//! Time enters only through `D_eff dt`; with the *diffusion time*
//! `theta(t) = int_{t0}^{t} D_eff(T(t')) dt'` (m^5/N) the equation separates:
//!
//! ```text
//! theta(a) = int_{a0}^{a} s^5/(4 kappa (C + G s)) ds = Theta(a) - Theta(a0),
//! Theta(a) = a^6 phi(x)/(4 kappa C),   x = G a/C,
//! phi(x)   = x^-6 int_0^x s^5/(1 + s) ds              (phi(0) = 1/6).
//! ```
//!
//! **Closed form.** `s^5/(1 + s) = s^4 - s^3 + s^2 - s + 1 - 1/(1 + s)`, hence
//!
//! ```text
//! phi(x) = [x^5/5 - x^4/4 + x^3/3 - x^2/2 + x - ln(1 + x)]/x^6          (reduced_time_closed)
//! ```
//!
//! The bracket is `x^6/6 + O(x^7)` assembled from terms of size `x`: it loses about
//! `5 log10(1/x)` digits (measured: 1e-13 relative at `x = 0.5`, 1e-12 at `x = 0.3`).
//!
//! **Series.** Expanding `ln(1 + x)` gives the Taylor series
//! `phi(x) = sum_k (-x)^k/(k + 6)`, which converges only for `x < 1` and slowly near it, where
//! the closed form is not yet accurate. So the series used is its Euler (Pfaff) transform:
//! `phi(x) = 2F1(1, 6; 7; -x)/6 = 2F1(1, 1; 7; y)/(6 (1 + x))` with `y = x/(1 + x)`,
//!
//! ```text
//! phi(x) = 1/(6 (1 + x)) sum_{k>=0} y^k / binom(k + 6, 6)                (reduced_time_series)
//! ```
//!
//! a series in `G a/C` through `y`, of positive terms (no cancellation) that converges for
//! every `x >= 0`. Its first terms reproduce the Taylor series, `phi = 1/6 - x/7 + x^2/8 - ...`.
//!
//! **Switch.** [`reduced_time`] uses the series for `x <= SERIES_SWITCH = 1.5` (`y <= 0.6`, at
//! most 44 terms, truncated when a term falls below 1e-17 of the sum) and the closed form
//! above it. Measured against 40-digit values at 2000 points of `x` in `[1e-4, 1e4]`: the
//! series is within 9e-16 relative on `[0, 1.5]`, the closed form within 1.5e-15 on
//! `[1.1, 1.5]` and 4e-16 above 1.5 (but 6e-15 at `x = 1`, 1e-13 at 0.5), so `reduced_time`
//! is within ~1e-15 everywhere and the two branches agree to ~1e-15 at the switch
//! (`tests/exact.rs` checks 1e-13 there and 1e-14 against values from 50-digit arithmetic).
//!
//! Note that up to the equilibrium neck `x <= G a_eq/C <= sin^2(psi/2)/(4 (1 - cos(psi/2)))
//! = (1 + cos(psi/2))/4 <= 1/2` (free sintering; a load only lowers it): the reference itself
//! always runs on the series, exactly where the closed form would lose 1e-13 or more. The
//! closed form serves [`ExactNeck::theta_of_neck`] beyond `a_eq` and the large-`x` end of
//! [`reduced_time`].
//!
//! **Early stage** (`a0 = 0`, `x << 1`): `Theta ~ a^6/(24 kappa C)`, so
//!
//! ```text
//! a = (24 kappa C theta)^(1/6),   u = a^2/kappa = (24 C theta/kappa^2)^(1/3),
//! ```
//!
//! `a ~ t^(1/6)`, `u ~ t^(1/3)` at constant temperature (`theta = D_eff t`); for equal spheres
//! with the Coble neck (`kappa = 2R`, `R_s = R`) and no load, `a^6 = 192 gamma_s R^2
//! (1 - cos(psi/2)) D_eff t`. The first correction is the factor `1 - 6x/7` in `Theta` (so
//! `a` is `1 + x/7` times the early-stage neck), and the local exponent at constant
//! temperature is `d ln a/d ln t = (1 + x) phi(x) = 1/6 + x/42 + O(x^2)`. Late (`x >> 1`):
//! `Theta ~ a^5/(20 kappa G)`.
//!
//! # Validity
//!
//! - The load `P` is **constant**: `C` contains it, so a varying load does not separate in
//!   `theta`. A temperature history is fine; it only changes `theta(t)`.
//! - Only while `a < a_eq = R_s sin(psi/2)`: there the law switches the driving force off and
//!   freezes the dashpot, so the neck stays at `a_eq` for good. [`ExactNeck::neck_of_theta`]
//!   returns `a_eq` past [`ExactNeck::equilibrium_theta`] (and `a0` throughout when
//!   `a0 >= a_eq`); [`ExactNeck::theta_of_neck`] is the plain integral, whatever `a`.
//! - It is the limit of the full model as the spring stiffens and inertia vanishes: the
//!   quasi-static model's overlap also holds the elastic part `(F_s + P)/k_n`.

use crate::error::{ParameterError, non_negative, positive};
use crate::geometry::Kinematics;
use crate::law::{Sintering, SinteringPart};
use crate::schedule::{Schedule, Tolerance, bracketed_newton};
use core::f64::consts::PI;

/// `x = G a/C` below which (inclusive) [`reduced_time`] uses the series, above which the
/// closed form.
pub const SERIES_SWITCH: f64 = 1.5;

/// Most terms [`reduced_time_series`] sums (reached only for `x` far above the switch).
const SERIES_MAX_TERMS: usize = 100_000;
/// Relative size of the first term [`reduced_time_series`] drops.
const SERIES_TOLERANCE: f64 = 1e-17;

/// The reduced time `phi(x) = x^-6 int_0^x s^5/(1 + s) ds` (dimensionless; `phi(0) = 1/6`) for
/// `x >= 0`, accurate to ~1e-15 relative everywhere: [`reduced_time_series`] for
/// `x <= SERIES_SWITCH`, [`reduced_time_closed`] above. NaN for negative or NaN `x`.
///
/// ```
/// use sinterdem::pair::exact::reduced_time;
/// assert_eq!(reduced_time(0.0), 1.0 / 6.0);
/// // phi(1) = 47/60 - ln 2
/// assert!((reduced_time(1.0) / (47.0 / 60.0 - 2f64.ln()) - 1.0).abs() < 1e-14);
/// ```
#[must_use]
pub fn reduced_time(x: f64) -> f64 {
    if x <= SERIES_SWITCH {
        reduced_time_series(x)
    } else {
        reduced_time_closed(x)
    }
}

/// `phi(x)` from the Euler-transformed series
/// `1/(6 (1 + x)) sum_{k>=0} y^k/binom(k + 6, 6)`, `y = x/(1 + x)`, summed until a term falls
/// below 1e-17 of the sum (35 terms at `x = 1`, 44 at 1.5, 158 at 10). Positive terms: accurate to
/// a few ulps for every `x >= 0`, but slow for large `x`. NaN for negative or NaN `x`.
#[must_use]
pub fn reduced_time_series(x: f64) -> f64 {
    if x.is_nan() || x < 0.0 {
        return f64::NAN;
    }
    if x.is_infinite() {
        return 0.0;
    }
    let y = x / (1.0 + x);
    let mut sum = 0.0;
    let mut term = 1.0;
    for k in 0..SERIES_MAX_TERMS {
        sum += term;
        let kf = k as f64;
        term *= y * (kf + 1.0) / (kf + 7.0);
        if term <= SERIES_TOLERANCE * sum {
            break;
        }
    }
    sum / (6.0 * (1.0 + x))
}

/// `phi(x)` from the closed form `[x^5/5 - x^4/4 + x^3/3 - x^2/2 + x - ln(1 + x)]/x^6`,
/// evaluated in powers of `1/x` (no overflow). Accurate to ~1e-15 relative for `x >= 1.1`;
/// below, it cancels (6e-15 at `x = 1`, 1e-13 at 0.5, 1e-12 at 0.3, NaN at 0). NaN for negative or NaN `x`.
#[must_use]
pub fn reduced_time_closed(x: f64) -> f64 {
    if x.is_nan() || x < 0.0 {
        return f64::NAN;
    }
    let w = 1.0 / x;
    let w3 = w * w * w;
    w * (0.2 + w * (-0.25 + w * (1.0 / 3.0 + w * (-0.5 + w)))) - x.ln_1p() * (w3 * w3)
}

/// The exact neck growth `a(theta)` of a pair in the quasi-static, purely viscous limit at a
/// constant load (see the [module documentation](self) for the equations and their validity).
///
/// Units: neck radii in m, overlaps in m, the load in N, the diffusion time
/// `theta = int D_eff dt` in m^5/N, times in s, temperatures in K.
///
/// ```
/// use sinterdem::{Kinematics, Sintering, SinteringParams};
/// use sinterdem::pair::exact::ExactNeck;
/// use sinterdem::schedule::Schedule;
///
/// let law = Sintering::new(SinteringParams::default())?; // the illustrative parameter set
/// let r = 10e-6; // two equal spheres, R = 10 um, starting at a point contact
/// let kin = Kinematics::new(0.0, 0.0, r, r, 1e-11, 1e-11);
/// let exact = ExactNeck::new(&law, &kin, 0.0)?; // free sintering
/// let temperature = Schedule::temperature(1673.0)?;
///
/// let a = exact.neck_at(3600.0, &temperature); // m, after one hour
/// let theta = law.diffusivity(1673.0) * 3600.0; // m^5/N
/// assert!((exact.theta_of_neck(a) / theta - 1.0).abs() < 1e-13);
/// assert!(a < exact.equilibrium_neck());
/// // early on, a^6 = 24 kappa C theta
/// let early = exact.neck_at(1e-9, &temperature);
/// assert!((early / exact.early_stage_neck(law.diffusivity(1673.0) * 1e-9) - 1.0).abs() < 1e-3);
/// # Ok::<(), sinterdem::ParameterError>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ExactNeck {
    law: Sintering,
    /// `kappa` in m, `a^2 = kappa u`.
    kappa: f64,
    /// `C = gamma_s A + P/pi` in N.
    constant: f64,
    /// `G = gamma_s B` in N/m.
    slope: f64,
    /// `P` in N.
    load: f64,
    /// `a0` in m.
    initial_neck: f64,
    /// `a_eq` in m.
    equilibrium_neck: f64,
    /// Time in s at which `theta = 0`, `a = a0`.
    start_time: f64,
    /// `Theta(a0)` in m^5/N.
    theta_initial: f64,
    /// `Theta(a_eq)` in m^5/N.
    theta_equilibrium: f64,
}

impl ExactNeck {
    /// The reference for the contact `kin` under `law` at the constant compressive load `load`
    /// (N, `>= 0`), starting at time 0 from the neck of the contact's overlap,
    /// `a0 = sqrt(kappa u0)` (`u0 = kin.overlap`, m, `>= 0`). `kappa`, `R_s` and `a_eq` are the
    /// law's for this contact; velocity and masses are not used. `law` is a [`Sintering`] or
    /// any law with a sintering part ([`SinteringPart`]: a [`Blend`](crate::Blend) into one),
    /// whose sintering law is used.
    ///
    /// ```
    /// use sinterdem::{Blend, KelvinVoigt, KelvinVoigtParams, Kinematics, Ramp, Sintering, SinteringParams};
    /// use sinterdem::pair::exact::ExactNeck;
    /// let sintering = Sintering::new(SinteringParams::default())?;
    /// let ramp = Ramp::Time { start: 0.0, duration: 0.0 };
    /// let blend = Blend::new(KelvinVoigt::new(KelvinVoigtParams::default())?, sintering, ramp)?;
    /// let kin = Kinematics::new(1e-9, 0.0, 10e-6, 8e-6, 1e-11, 1e-11);
    /// assert_eq!(ExactNeck::new(&blend, &kin, 0.0)?, ExactNeck::new(&sintering, &kin, 0.0)?);
    /// # Ok::<(), sinterdem::ParameterError>(())
    /// ```
    ///
    /// # Errors
    /// A [`ParameterError`] for `load`, `initial_overlap` (negative or not finite),
    /// `effective_radius` or `sintering_radius` (not finite and > 0).
    pub fn new(law: &impl SinteringPart, kin: &Kinematics, load: f64) -> Result<Self, ParameterError> {
        let law = law.sintering();
        positive("effective_radius", kin.effective_radius, "a finite value > 0 m")?;
        non_negative("initial_overlap", kin.overlap, "a finite value >= 0 m")?;
        let r_s = positive(
            "sintering_radius",
            law.sintering_radius(kin),
            "a finite value > 0 m",
        )?;
        let kappa = law.neck_kappa(kin);
        Self::build(
            law,
            kappa,
            r_s,
            load,
            law.neck_radius(kin),
            law.equilibrium_neck(kin),
        )
    }

    /// The reference for explicit radii: effective radius `R*` (m, gives `kappa` through the
    /// law's neck law), sintering radius `R_s` (m), the constant compressive load `load` (N,
    /// `>= 0`) and the initial neck radius `a0` (m, `>= 0`), starting at time 0. `law` as for
    /// [`ExactNeck::new`].
    ///
    /// ```
    /// use sinterdem::{Sintering, SinteringParams};
    /// use sinterdem::pair::exact::ExactNeck;
    /// let law = Sintering::new(SinteringParams::default())?;
    /// let r = 10e-6;
    /// let exact = ExactNeck::from_radii(&law, r / 2.0, r, 1e-3, 0.05 * r)?; // 1 mN
    /// assert_eq!(exact.neck_of_theta(0.0), 0.05 * r);
    /// assert_eq!(exact.kappa(), 2.0 * r); // Coble: kappa = 4 R*
    /// # Ok::<(), sinterdem::ParameterError>(())
    /// ```
    ///
    /// # Errors
    /// A [`ParameterError`] for `effective_radius`, `sintering_radius`, `load` or
    /// `initial_neck`.
    pub fn from_radii(
        law: &impl SinteringPart,
        effective_radius: f64,
        sintering_radius: f64,
        load: f64,
        initial_neck: f64,
    ) -> Result<Self, ParameterError> {
        let law = law.sintering();
        positive("effective_radius", effective_radius, "a finite value > 0 m")?;
        positive("sintering_radius", sintering_radius, "a finite value > 0 m")?;
        non_negative("initial_neck", initial_neck, "a finite value >= 0 m")?;
        let kappa = law.params().neck_law.kappa(effective_radius);
        let (_, b) = law.driving_coefficients(sintering_radius);
        Self::build(
            law,
            kappa,
            sintering_radius,
            load,
            initial_neck,
            sintering_radius * b,
        )
    }

    fn build(
        law: &Sintering,
        kappa: f64,
        r_s: f64,
        load: f64,
        initial_neck: f64,
        equilibrium_neck: f64,
    ) -> Result<Self, ParameterError> {
        non_negative("load", load, "a finite compressive value >= 0 N")?;
        let gamma = law.params().surface_energy;
        let (a_coef, b_coef) = law.driving_coefficients(r_s);
        let mut exact = Self {
            law: *law,
            kappa,
            constant: gamma * a_coef + load / PI,
            slope: gamma * b_coef,
            load,
            initial_neck,
            equilibrium_neck,
            start_time: 0.0,
            theta_initial: 0.0,
            theta_equilibrium: 0.0,
        };
        exact.theta_initial = exact.theta_from_zero(initial_neck);
        exact.theta_equilibrium = exact.theta_from_zero(equilibrium_neck);
        Ok(exact)
    }

    /// The same reference starting (`a = a0`, `theta = 0`) at time `start_time` (s) instead of 0.
    ///
    /// # Errors
    /// A [`ParameterError`] for a non-finite `start_time`.
    pub fn with_start_time(mut self, start_time: f64) -> Result<Self, ParameterError> {
        if !start_time.is_finite() {
            return Err(ParameterError::new(
                "start_time",
                start_time,
                "a finite value in s",
            ));
        }
        self.start_time = start_time;
        Ok(self)
    }

    /// The sintering law the reference was built from.
    #[must_use]
    pub fn law(&self) -> &Sintering {
        &self.law
    }

    /// `kappa` in m of the neck law `a^2 = kappa u`.
    #[must_use]
    pub fn kappa(&self) -> f64 {
        self.kappa
    }

    /// `C = gamma_s A + P/pi` in N: the driving force plus the load at zero neck, over `pi`.
    #[must_use]
    pub fn driving_constant(&self) -> f64 {
        self.constant
    }

    /// `G = gamma_s B = gamma_s sin(psi/2)` in N/m: the growth of the driving force with the
    /// neck, over `pi`.
    #[must_use]
    pub fn driving_slope(&self) -> f64 {
        self.slope
    }

    /// The constant compressive load `P` in N.
    #[must_use]
    pub fn load(&self) -> f64 {
        self.load
    }

    /// The initial neck radius `a0` in m.
    #[must_use]
    pub fn initial_neck(&self) -> f64 {
        self.initial_neck
    }

    /// The equilibrium neck `a_eq = R_s sin(psi/2)` in m, where the law ends sintering.
    #[must_use]
    pub fn equilibrium_neck(&self) -> f64 {
        self.equilibrium_neck
    }

    /// The time in s at which the reference starts (`a = a0`), 0 unless set by
    /// [`ExactNeck::with_start_time`].
    #[must_use]
    pub fn start_time(&self) -> f64 {
        self.start_time
    }

    /// `Theta(a) = int_0^a s^5/(4 kappa (C + G s)) ds` in m^5/N.
    #[inline]
    fn theta_from_zero(&self, a: f64) -> f64 {
        let a2 = a * a;
        let a6 = a2 * a2 * a2;
        a6 * reduced_time(self.slope * a / self.constant) / (4.0 * self.kappa * self.constant)
    }

    /// The diffusion time `theta = int_{a0}^{a} s^5/(4 kappa (C + G s)) ds` (m^5/N) the neck
    /// takes from `a0` to `a` (m): the plain integral, without the equilibrium cut-off (the
    /// reference's neck reaches `a` only for `a <= a_eq`), negative for `a < a0`.
    ///
    /// Computed as `Theta(a) - Theta(a0)` with [`reduced_time`]: relative accuracy ~1e-15 of
    /// `Theta(a)`, so lower for `a` very close to `a0`.
    #[must_use]
    pub fn theta_of_neck(&self, a: f64) -> f64 {
        self.theta_from_zero(a) - self.theta_initial
    }

    /// `d theta/d a = a^5/(4 kappa (C + G a))` in m^4/N at neck `a` (m), without the
    /// equilibrium cut-off; `da/dt = D_eff/(d theta/d a)`.
    #[must_use]
    pub fn theta_derivative(&self, a: f64) -> f64 {
        let a2 = a * a;
        a2 * a2 * a / (4.0 * self.kappa * (self.constant + self.slope * a))
    }

    /// The diffusion time `theta` (m^5/N) at which the neck reaches `a_eq`; 0 when
    /// `a0 >= a_eq`.
    #[must_use]
    pub fn equilibrium_theta(&self) -> f64 {
        (self.theta_equilibrium - self.theta_initial).max(0.0)
    }

    /// The neck radius `a` (m) after the diffusion time `theta` (m^5/N): the inverse of
    /// [`ExactNeck::theta_of_neck`] on `[a0, a_eq]`.
    ///
    /// `a0` for `theta <= 0` (and for every `theta` when `a0 >= a_eq`); `a_eq` for
    /// `theta >= equilibrium_theta()` (the law freezes the neck there); NaN for NaN. Inside,
    /// a Newton iteration on `ln Theta(a) = ln(Theta(a0) + theta)` with multiplicative steps,
    /// kept inside the bracket `a^6 <= 24 kappa C Theta`, `a^5 <= 20 kappa G Theta` (lower) and
    /// `a^6 <= 48 kappa C Theta` or `a^5 <= 48 kappa G Theta` (upper) and `[a0, a_eq]` by
    /// bisection; it stops when the step falls below 1e-15 relative (a few ulps: the round trip
    /// `neck_of_theta(theta_of_neck(a)) = a` measured within 9e-16 relative).
    ///
    /// ```
    /// use sinterdem::{Sintering, SinteringParams};
    /// use sinterdem::pair::exact::ExactNeck;
    /// let law = Sintering::new(SinteringParams::default())?;
    /// let exact = ExactNeck::from_radii(&law, 5e-6, 10e-6, 0.0, 0.0)?;
    /// let a = 2e-6;
    /// assert!((exact.neck_of_theta(exact.theta_of_neck(a)) / a - 1.0).abs() < 1e-14);
    /// assert_eq!(exact.neck_of_theta(f64::INFINITY), exact.equilibrium_neck());
    /// # Ok::<(), sinterdem::ParameterError>(())
    /// ```
    #[must_use]
    pub fn neck_of_theta(&self, theta: f64) -> f64 {
        if theta.is_nan() {
            return f64::NAN;
        }
        let (a0, a_eq) = (self.initial_neck, self.equilibrium_neck);
        if a0 >= a_eq || theta <= 0.0 {
            return a0;
        }
        if theta >= self.theta_equilibrium - self.theta_initial {
            return a_eq;
        }
        let target = self.theta_initial + theta;
        let (kc, kg) = (self.kappa * self.constant, self.kappa * self.slope);
        let lo = (24.0 * kc * target)
            .powf(1.0 / 6.0)
            .max((20.0 * kg * target).powf(0.2))
            .max(a0);
        let hi = (48.0 * kc * target)
            .powf(1.0 / 6.0)
            .max((48.0 * kg * target).powf(0.2))
            .min(a_eq);
        if lo.is_nan() || lo >= hi {
            return lo.min(a_eq);
        }
        let tolerance = Tolerance {
            relative: 1e-15,
            floor: 0.0,
        };
        bracketed_newton(lo, hi, lo, tolerance, |a| {
            let x = self.slope * a / self.constant;
            let phi = reduced_time(x);
            let a2 = a * a;
            let residual = (a2 * a2 * a2 * phi / (4.0 * kc) / target).ln();
            // d ln Theta/d ln a = 1/((1 + x) phi), between 5 and 6: a multiplicative step.
            (residual, a * (-residual * (1.0 + x) * phi).exp())
        })
    }

    /// Overlap `u = a^2/kappa` in m of the neck radius `a` (m): the viscous overlap of the
    /// reference.
    #[must_use]
    pub fn overlap_of_neck(&self, a: f64) -> f64 {
        a * a / self.kappa
    }

    /// The neck radius (m) at time `t` (s) under the temperature history `temperature` (K):
    /// [`ExactNeck::neck_of_theta`] of `theta = int_{start}^{t} D_eff(T) dt`
    /// ([`Schedule::diffusivity_integral`]); `a0` before the start.
    #[must_use]
    pub fn neck_at(&self, t: f64, temperature: &Schedule) -> f64 {
        self.neck_of_theta(temperature.diffusivity_integral(&self.law, self.start_time, t))
    }

    /// The overlap `u = a^2/kappa` (m) at time `t` (s) under the temperature history
    /// `temperature` (K).
    #[must_use]
    pub fn overlap_at(&self, t: f64, temperature: &Schedule) -> f64 {
        self.overlap_of_neck(self.neck_at(t, temperature))
    }

    /// The time (s) at which the neck reaches `a` (m) under `temperature` (K): the start time
    /// for `a <= a0`, `f64::INFINITY` for `a > a_eq` (never reached), NaN for NaN.
    #[must_use]
    pub fn time_at_neck(&self, a: f64, temperature: &Schedule) -> f64 {
        if a.is_nan() {
            return f64::NAN;
        }
        if a <= self.initial_neck {
            return self.start_time;
        }
        if a > self.equilibrium_neck {
            return f64::INFINITY;
        }
        temperature.time_of_diffusivity_integral(&self.law, self.start_time, self.theta_of_neck(a))
    }

    /// The time (s) at which the neck reaches `a_eq` under `temperature` (K), where sintering
    /// of the pair ends; the start time when `a0 >= a_eq`.
    #[must_use]
    pub fn equilibrium_time(&self, temperature: &Schedule) -> f64 {
        temperature.time_of_diffusivity_integral(&self.law, self.start_time, self.equilibrium_theta())
    }

    /// The early-stage neck `a = (24 kappa C theta)^(1/6)` (m) after the diffusion time `theta`
    /// (m^5/N): the leading term for `a0 = 0` and `G a << C` (relative error `~ x/7`,
    /// `x = G a/C`), whatever `a0` is. 0 for `theta <= 0`.
    #[must_use]
    pub fn early_stage_neck(&self, theta: f64) -> f64 {
        (24.0 * self.kappa * self.constant * theta.max(0.0)).powf(1.0 / 6.0)
    }

    /// The early-stage overlap `u = (24 C theta/kappa^2)^(1/3)` (m) after the diffusion time
    /// `theta` (m^5/N), the overlap of [`ExactNeck::early_stage_neck`]. 0 for `theta <= 0`.
    #[must_use]
    pub fn early_stage_overlap(&self, theta: f64) -> f64 {
        (24.0 * self.constant * theta.max(0.0) / (self.kappa * self.kappa)).cbrt()
    }
}
