//! [`check_contract`]: the [`ContactModel`] contract, checked on many deterministic cases.
//!
//! Any law, in this crate or downstream, can run it in its own tests:
//!
//! ```
//! use sinterdem::reference::{ContractOptions, check_contract};
//! use sinterdem::{KelvinVoigt, KelvinVoigtParams};
//!
//! let law = KelvinVoigt::new(KelvinVoigtParams::default())?; // the no-tension clip is on
//! let options = ContractOptions { no_tension: true, dissipative: true, ..ContractOptions::default() };
//! check_contract(&law, &options).unwrap(); // panics with the property, inputs and values
//! # Ok::<(), sinterdem::ParameterError>(())
//! ```
//!
//! Each case draws a contact of two spheres over physically bounded ranges (radii 1 um to
//! 1 mm, densities 1000 to 20000 kg/m^3, overlaps 1e-9 to 10 % of the smaller radius,
//! normal velocities up to 1 m/s of either sign and exactly 0, time steps 1e-9 to 1e-2 s,
//! times 0 to 1e4 s, temperatures in [`ContractOptions::temperature`]), a starting state, and
//! a history of up to [`ContractOptions::history`] steps in contact that brings the state
//! somewhere a run would bring it (each history step shortened to the law's own
//! [`state_step_limit`](ContactModel::state_step_limit), so that a conditionally stable
//! scheme is not driven into a legitimate blow-up). Every evaluation, the history's included,
//! must satisfy:
//!
//! - **finite force**: every part of the [`ContactForce`] is finite, and the relaxation time
//!   is > 0 (infinity allowed);
//! - **parts add up**: `total = elastic + viscous + damping - driving` to 1e-12 of the sum of
//!   the parts' magnitudes;
//! - **non-negative coefficients**: `stiffness >= 0`, `damping_coefficient >= 0`,
//!   `driving >= 0`;
//! - **positive critical step**: the law's state-step limit and
//!   [`contact_critical_step`] for every [`Integrator`] are > 0 (infinity allowed);
//! - **finite state**: the state equals itself (a NaN anywhere in it does not),
//!   [`viscous_displacement`](ContactModel::viscous_displacement) is finite and
//!   [`neck_radius`](ContactModel::neck_radius) finite and >= 0;
//! - **no tension**, if [`ContractOptions::no_tension`]: `total >= 0`;
//! - **dissipative**, if [`ContractOptions::dissipative`]: `dissipation >= 0`.
//!
//! And, at the end of the history, from its state:
//!
//! - **deterministic**: a second evaluation from a copy of the state gives the same force and
//!   state, bit for bit;
//! - **symmetric in the pair**: the kinematics built with `i` and `j` exchanged (which carry
//!   no order, so a law cannot tell them apart) give the same force and state, bit for bit;
//! - **prepare changes nothing**: a copy of the law given [`prepare`](ContactModel::prepare)
//!   for the step gives the same force and state, bit for bit;
//! - **zero out of contact**: at an overlap `<= 0` (exactly 0 in a quarter of the cases) the
//!   force is [`ContactForce::ZERO`] and the state is untouched;
//! - **activation**: [`activate`](ContactModel::activate) with the force just returned gives a
//!   force and a state that satisfy the per-evaluation properties.
//!
//! The cases depend on the options alone: a failure is reproduced by running the same check
//! again, and its message names the property, the case, the inputs and the values.

use super::rng::SplitMix64;
use crate::geometry::Kinematics;
use crate::integrate::Integrator;
use crate::law::{ContactForce, ContactModel, Step};
use crate::stability::contact_critical_step;
use thiserror::Error;

/// What [`check_contract`] draws and what it demands beyond the contract every law meets.
#[derive(Debug, Clone, PartialEq)]
pub struct ContractOptions {
    /// Number of cases (each a contact, a history and the checks at its end). Default 256.
    pub cases: usize,
    /// Seed of the case generator. Default `0x5eed`.
    pub seed: u64,
    /// Longest history in steps before the checks at its end (each case draws 0 to this
    /// many). Default 8.
    pub history: usize,
    /// Range `[lo, hi)` of the temperatures drawn, K (finite, `0 < lo <= hi`). Default
    /// `[300, 2500]`.
    pub temperature: [f64; 2],
    /// The law declares that it never pulls: demand `total >= 0`. Default `false`.
    pub no_tension: bool,
    /// The law declares that it only dissipates: demand `dissipation >= 0`. Default `false`
    /// (a Maxwell branch's per-step dissipation may be slightly negative, see
    /// [`ContactForce::dissipation`]).
    pub dissipative: bool,
}

impl Default for ContractOptions {
    fn default() -> Self {
        Self {
            cases: 256,
            seed: 0x5eed,
            history: 8,
            temperature: [300.0, 2500.0],
            no_tension: false,
            dissipative: false,
        }
    }
}

/// A case in which a law broke its contract.
#[derive(Debug, Clone, PartialEq, Error)]
#[error("{law} breaks \"{property}\" in case {case} of seed {seed:#x}: {detail}")]
pub struct ContractViolation {
    /// The law's [`name`](ContactModel::name).
    pub law: &'static str,
    /// The property broken, as listed in the [module documentation](self).
    pub property: &'static str,
    /// Index of the case, from 0.
    pub case: usize,
    /// [`ContractOptions::seed`] of the run.
    pub seed: u64,
    /// The inputs (kinematics, step, state) and the values that broke it.
    pub detail: String,
}

/// Checks the [`ContactModel`] contract of `law` on `options.cases` cases, each starting from
/// the default state. See the [module documentation](self) for the properties.
///
/// # Errors
/// The first [`ContractViolation`] found; also one (property "options") when the options
/// cannot give a valid [`Step`].
pub fn check_contract<L: ContactModel>(law: &L, options: &ContractOptions) -> Result<(), ContractViolation> {
    check_contract_with(law, options, |_| L::State::default())
}

/// [`check_contract`] with each case's history starting from `draw_state(rng)`: for states a
/// history from the default does not reach (a Maxwell branch already carrying a force, a blend
/// already switched). The state must be one the law can meet in a run.
///
/// # Errors
/// As [`check_contract`].
pub fn check_contract_with<L: ContactModel>(
    law: &L,
    options: &ContractOptions,
    mut draw_state: impl FnMut(&mut SplitMix64) -> L::State,
) -> Result<(), ContractViolation> {
    let mut rng = SplitMix64::new(options.seed);
    for case in 0..options.cases {
        let fail = |property: &'static str, detail: String| ContractViolation {
            law: law.name(),
            property,
            case,
            seed: options.seed,
            detail,
        };
        let c = Case::draw(&mut rng, options).map_err(|detail| fail("options", detail))?;
        let mut state = draw_state(&mut rng);
        let steps = (rng.uniform() * (options.history + 1) as f64) as usize;
        for n in (1..=steps).rev() {
            let kin = Kinematics {
                overlap: c.contact_overlap(&mut rng),
                normal_velocity: velocity(&mut rng),
                ..c.kin
            };
            let time = c.step.time() - n as f64 * c.step.dt();
            let step = |dt: f64| {
                Step::new(dt, time, c.step.temperature()).map_err(|e| fail("options", e.to_string()))
            };
            let full = step(c.step.dt())?;
            let trial = law.evaluate(&kin, &mut { state }, &full);
            let limit = law.state_step_limit(&trial);
            if !is_positive(limit) {
                let values = format!("state step limit {limit:e} for {trial:?}");
                return Err(fail(
                    "positive critical step",
                    inputs(&kin, &full, &state, values),
                ));
            }
            let step = step(c.step.dt().min(0.9 * limit))?;
            let before = state;
            let f = law.evaluate(&kin, &mut state, &step);
            check_evaluation(law, options, &kin, &f, &state)
                .map_err(|(p, v)| fail(p, inputs(&kin, &step, &before, v)))?;
        }
        check_end(law, options, &c, state).map_err(|(p, v)| fail(p, v))?;
    }
    Ok(())
}

/// The contact of one case and the step of its checks.
struct Case {
    kin: Kinematics,
    swapped: Kinematics,
    step: Step,
    out_of_contact: f64,
}

impl Case {
    fn draw(rng: &mut SplitMix64, options: &ContractOptions) -> Result<Self, String> {
        let mut sphere = || {
            let r = rng.log_uniform(1e-6, 1e-3);
            (
                r,
                rng.range(1000.0, 20000.0) * 4.0 / 3.0 * core::f64::consts::PI * r.powi(3),
            )
        };
        let ((ri, mi), (rj, mj)) = (sphere(), sphere());
        let overlap = rng.log_uniform(1e-9, 0.1) * ri.min(rj);
        let velocity = velocity(rng);
        let [lo, hi] = options.temperature;
        let step = Step::new(
            rng.log_uniform(1e-9, 1e-2),
            rng.range(0.0, 1e4),
            rng.range(lo, hi),
        )
        .map_err(|e| e.to_string())?;
        let out_of_contact = if rng.chance(0.25) {
            0.0
        } else {
            -rng.range(0.0, 0.1) * ri.min(rj)
        };
        Ok(Self {
            kin: Kinematics::new(overlap, velocity, ri, rj, mi, mj),
            swapped: Kinematics::new(overlap, velocity, rj, ri, mj, mi),
            step,
            out_of_contact,
        })
    }

    /// An overlap in contact for this pair: 1e-9 to 10 % of the smaller radius.
    fn contact_overlap(&self, rng: &mut SplitMix64) -> f64 {
        rng.log_uniform(1e-9, 0.1) * self.kin.min_radius
    }
}

/// A normal velocity: exactly 0 in one case of eight, else uniform in `[-1, 1)` m/s.
fn velocity(rng: &mut SplitMix64) -> f64 {
    if rng.chance(0.125) {
        0.0
    } else {
        rng.range(-1.0, 1.0)
    }
}

type Breach = (&'static str, String);

/// `x > 0`, infinity included; false for NaN.
fn is_positive(x: f64) -> bool {
    x > 0.0
}

fn inputs<S: core::fmt::Debug>(kin: &Kinematics, step: &Step, state: &S, values: String) -> String {
    format!("{values}; inputs: {kin:?}, {step:?}, state before {state:?}")
}

/// The properties of one evaluation that returned `f` and left `state`.
fn check_evaluation<L: ContactModel>(
    law: &L,
    options: &ContractOptions,
    kin: &Kinematics,
    f: &ContactForce,
    state: &L::State,
) -> Result<(), Breach> {
    let parts = [
        f.total,
        f.elastic,
        f.viscous,
        f.damping,
        f.driving,
        f.stiffness,
        f.damping_coefficient,
        f.dissipation,
    ];
    if !(parts.iter().all(|x| x.is_finite()) && is_positive(f.relaxation_time)) {
        return Err(("finite force", format!("{f:?}")));
    }
    let sum = f.elastic + f.viscous + f.damping - f.driving;
    let scale = f.elastic.abs() + f.viscous.abs() + f.damping.abs() + f.driving.abs();
    if (f.total - sum).abs() > 1e-12 * scale {
        return Err((
            "parts add up",
            format!(
                "total = {:e} but elastic + viscous + damping - driving = {sum:e}",
                f.total
            ),
        ));
    }
    if f.stiffness < 0.0 || f.damping_coefficient < 0.0 || f.driving < 0.0 {
        return Err(("non-negative coefficients", format!("{f:?}")));
    }
    let limits = Integrator::ALL.map(|i| contact_critical_step(law, i, kin, f));
    let own = law.state_step_limit(f);
    if !(is_positive(own) && limits.iter().all(|dt| is_positive(*dt))) {
        return Err((
            "positive critical step",
            format!("state step limit {own:e}, critical steps {limits:?} for {f:?}"),
        ));
    }
    let (u_v, neck) = (law.viscous_displacement(state), law.neck_radius(kin, state));
    #[allow(clippy::eq_op)] // a state holding a NaN is not equal to itself
    let equal_to_itself = state == state;
    if !(equal_to_itself && u_v.is_finite() && neck.is_finite() && neck >= 0.0) {
        return Err((
            "finite state",
            format!("state after {state:?}, viscous displacement {u_v:e}, neck radius {neck:e}"),
        ));
    }
    if options.no_tension && f.total < 0.0 {
        return Err(("no tension", format!("total = {:e}", f.total)));
    }
    if options.dissipative && f.dissipation < 0.0 {
        return Err(("dissipative", format!("dissipation = {:e} W", f.dissipation)));
    }
    Ok(())
}

/// The checks at the end of a case's history, from `state`.
fn check_end<L: ContactModel>(
    law: &L,
    options: &ContractOptions,
    c: &Case,
    state: L::State,
) -> Result<(), Breach> {
    let (kin, step) = (&c.kin, &c.step);
    let with = |values: String| inputs(kin, step, &state, values);
    let run = |law: &L, kin: &Kinematics| {
        let mut s = state;
        (law.evaluate(kin, &mut s, step), s)
    };
    let (f, after) = run(law, kin);
    check_evaluation(law, options, kin, &f, &after).map_err(|(p, v)| (p, with(v)))?;

    let again = run(law, kin);
    if again != (f, after) {
        return Err(("deterministic", with(format!("{:?} then {again:?}", (f, after)))));
    }
    let swapped = run(law, &c.swapped);
    if swapped != (f, after) {
        return Err((
            "symmetric in the pair",
            with(format!(
                "{:?} but with i and j exchanged {swapped:?} ({:?})",
                (f, after),
                c.swapped
            )),
        ));
    }
    let mut prepared = law.clone();
    prepared.prepare(step);
    let after_prepare = run(&prepared, kin);
    if after_prepare != (f, after) {
        return Err((
            "prepare changes nothing",
            with(format!("{:?} but after prepare {after_prepare:?}", (f, after))),
        ));
    }
    let apart = Kinematics {
        overlap: c.out_of_contact,
        ..*kin
    };
    let out = run(law, &apart);
    if out != (ContactForce::ZERO, state) {
        return Err((
            "zero out of contact",
            with(format!(
                "at overlap {:e} m the force and state are {out:?}",
                apart.overlap
            )),
        ));
    }
    let (activated, fa) = law.activate(kin, step, f.total);
    check_evaluation(law, options, kin, &fa, &activated)
        .map_err(|(p, v)| (p, with(format!("activate with {:e} N: {v}", f.total))))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{KelvinVoigt, KelvinVoigtParams};

    /// A law that pulls and forgets its parts: the check names the property and the values.
    #[derive(Clone)]
    struct Broken;

    impl ContactModel for Broken {
        type State = ();
        fn name(&self) -> &'static str {
            "broken"
        }
        fn evaluate(&self, kin: &Kinematics, _: &mut (), _: &Step) -> ContactForce {
            ContactForce {
                total: -kin.overlap,
                ..ContactForce::ZERO
            }
        }
    }

    #[test]
    fn a_broken_law_is_caught_with_its_values() {
        let err = check_contract(&Broken, &ContractOptions::default()).unwrap_err();
        assert_eq!((err.law, err.property), ("broken", "parts add up"));
        assert!(err.to_string().contains("total = -"), "{err}");
        assert!(err.detail.contains("Kinematics"), "{err}");
    }

    #[test]
    fn the_clip_is_checked_when_declared() {
        let law = KelvinVoigt::new(KelvinVoigtParams {
            no_tension: false,
            ..KelvinVoigtParams::default()
        })
        .unwrap();
        let options = ContractOptions {
            no_tension: true,
            ..ContractOptions::default()
        };
        assert_eq!(check_contract(&law, &options).unwrap_err().property, "no tension");
        assert!(check_contract(&law, &ContractOptions::default()).is_ok());
    }

    #[test]
    fn bad_options_are_an_error() {
        let options = ContractOptions {
            temperature: [-1.0, -1.0],
            ..ContractOptions::default()
        };
        let law = KelvinVoigt::new(KelvinVoigtParams::default()).unwrap();
        assert_eq!(check_contract(&law, &options).unwrap_err().property, "options");
    }
}
