//! The law behind a `sinterdem_law *`: the checked law file, the step it was prepared for, and
//! the generic evaluation each law kind runs monomorphised.

use crate::law_file::LawText;
use crate::state::StateDoubles;
use crate::status::{Failure, Status};
use sinterdem::integrate::Integrator;
use sinterdem::spec::Law;
use sinterdem::stability::contact_critical_step;
use sinterdem::{ContactForce, ContactModel, Kinematics, Step};

/// Runs `$body` with `$l` bound to the concrete law inside `$law` (a `Law`, `&Law` or
/// `&mut Law`), so the body is compiled once per law type.
macro_rules! with_law {
    ($law:expr, $l:ident => $body:expr) => {
        match $law {
            Law::KelvinVoigt($l) => $body,
            Law::Maxwell($l) => $body,
            Law::Sintering($l) => $body,
            Law::Blend($l) => $body,
        }
    };
}

/// The temperature of a host that gives none, K: the scenes' default
/// (`SolverParams::default().temperature`).
pub const DEFAULT_TEMPERATURE: f64 = 293.15;

/// A law as a host holds it.
#[derive(Debug, Clone)]
pub struct Handle {
    /// The law file, the law prepared for [`step`](Self::step).
    text: LawText,
    /// The step of the last successful prepare.
    step: Option<Step>,
}

/// `sinterdem_force`: a [`ContactForce`] with the diagnostics a host reads.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Force {
    /// [`ContactForce::total`], N.
    pub total: f64,
    /// [`ContactForce::elastic`], N.
    pub elastic: f64,
    /// [`ContactForce::viscous`], N.
    pub viscous: f64,
    /// [`ContactForce::damping`], N.
    pub damping: f64,
    /// [`ContactForce::driving`], N.
    pub driving: f64,
    /// [`ContactForce::stiffness`], N/m.
    pub stiffness: f64,
    /// [`ContactForce::damping_coefficient`], N s/m.
    pub damping_coefficient: f64,
    /// [`ContactForce::relaxation_time`], s.
    pub relaxation_time: f64,
    /// [`contact_critical_step`] under velocity Verlet, s.
    pub critical_step: f64,
    /// [`ContactModel::neck_radius`], m.
    pub neck_radius: f64,
    /// [`ContactModel::viscous_displacement`], m.
    pub viscous_displacement: f64,
    /// [`ContactModel::stored_energy`], J.
    pub stored_energy: f64,
    /// [`ContactForce::dissipation`], W.
    pub dissipation: f64,
    /// [`ContactForce::dissipated_work`], J.
    pub dissipated_work: f64,
}

/// One contact's inputs as the host gives them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Contact {
    /// Overlap, m.
    pub overlap: f64,
    /// Normal relative velocity, m/s.
    pub normal_velocity: f64,
    /// Radius of particle i, m.
    pub radius_i: f64,
    /// Radius of particle j (infinite: a wall), m.
    pub radius_j: f64,
    /// Mass of particle i, kg.
    pub mass_i: f64,
    /// Mass of particle j (infinite: a wall), kg.
    pub mass_j: f64,
}

impl Contact {
    /// The library's kinematics of the contact, after checking every input.
    ///
    /// # Errors
    /// A [`Status::Argument`] failure naming the input, its value and its range.
    #[inline]
    pub fn kinematics(&self) -> Result<Kinematics, Failure> {
        let c = self;
        let finite_positive = |x: f64| x > 0.0 && x < f64::INFINITY;
        // One branch on the hot path: `&` does not short-circuit.
        let valid = c.overlap.is_finite()
            & c.normal_velocity.is_finite()
            & finite_positive(c.radius_i)
            & finite_positive(c.mass_i)
            & (c.radius_j > 0.0)
            & (c.mass_j > 0.0);
        if !valid {
            return Err(self.refusal());
        }
        Ok(Kinematics::new(
            c.overlap,
            c.normal_velocity,
            c.radius_i,
            c.radius_j,
            c.mass_i,
            c.mass_j,
        ))
    }

    /// The failure naming the first bad input of a contact that [`kinematics`](Self::kinematics)
    /// refused.
    #[cold]
    #[inline(never)]
    fn refusal(&self) -> Failure {
        let c = self;
        let finite = "a finite value";
        let checks = [
            (
                "overlap",
                c.overlap,
                c.overlap.is_finite(),
                format!("{finite} in m"),
            ),
            (
                "normal_velocity",
                c.normal_velocity,
                c.normal_velocity.is_finite(),
                format!("{finite} in m/s"),
            ),
            (
                "radius_i",
                c.radius_i,
                c.radius_i.is_finite() && c.radius_i > 0.0,
                format!("{finite} > 0 m"),
            ),
            (
                "mass_i",
                c.mass_i,
                c.mass_i.is_finite() && c.mass_i > 0.0,
                format!("{finite} > 0 kg"),
            ),
            (
                "radius_j",
                c.radius_j,
                c.radius_j > 0.0,
                "a value > 0 m (INFINITY for a wall)".to_owned(),
            ),
            (
                "mass_j",
                c.mass_j,
                c.mass_j > 0.0,
                "a value > 0 kg (INFINITY for a wall)".to_owned(),
            ),
        ];
        let (name, value, _, range) = checks
            .into_iter()
            .find(|check| !check.2)
            .expect("a refused contact has a bad input");
        Failure::new(
            Status::Argument,
            format!("{name} = {value:e} is out of range: expected {range}"),
        )
    }
}

/// Advances one contact whose state is `s` over `step`.
#[inline]
fn advance<L: ContactModel>(law: &L, step: &Step, kin: &Kinematics, s: &mut [f64]) -> (ContactForce, L::State)
where
    L::State: StateDoubles,
{
    let mut state = L::State::read(s);
    let force = law.evaluate(kin, &mut state, step);
    state.write(s);
    (force, state)
}

/// Writes `state` into the host's doubles `s` (a separate function so that the macro arms name
/// the state's type through inference).
#[inline]
fn write_state<S: StateDoubles>(state: &S, s: &mut [f64]) {
    state.write(s);
}

/// Where a single-contact call puts the force: all of it ([`Force`]) or the total (`f64`).
pub trait Sink {
    /// Puts the force `f` of the contact `kin` with (new) state `state` under `law`.
    fn put<L: ContactModel>(self, law: &L, kin: &Kinematics, state: &L::State, f: &ContactForce);
}

impl Sink for &mut Force {
    #[inline]
    fn put<L: ContactModel>(self, law: &L, kin: &Kinematics, state: &L::State, f: &ContactForce) {
        *self = detail(law, kin, state, f);
    }
}

impl Sink for &mut f64 {
    #[inline]
    fn put<L: ContactModel>(self, _: &L, _: &Kinematics, _: &L::State, f: &ContactForce) {
        *self = f.total;
    }
}

/// The force with every diagnostic of the contact.
#[inline]
fn detail<L: ContactModel>(law: &L, kin: &Kinematics, state: &L::State, f: &ContactForce) -> Force {
    Force {
        total: f.total,
        elastic: f.elastic,
        viscous: f.viscous,
        damping: f.damping,
        driving: f.driving,
        stiffness: f.stiffness,
        damping_coefficient: f.damping_coefficient,
        relaxation_time: f.relaxation_time,
        // LAMMPS's fix nve/sphere and most host codes integrate with velocity Verlet.
        critical_step: contact_critical_step(law, Integrator::VelocityVerlet, kin, f),
        neck_radius: law.neck_radius(kin, state),
        viscous_displacement: law.viscous_displacement(state),
        stored_energy: law.stored_energy(kin, state, f),
        dissipation: f.dissipation,
        dissipated_work: f.dissipated_work,
    }
}

/// The arrays of a batch of contacts, each `count` long (`state`: see [`Handle::batch`]).
#[derive(Debug)]
pub struct Batch<'a> {
    /// Overlaps, m.
    pub overlap: &'a [f64],
    /// Normal velocities, m/s.
    pub normal_velocity: &'a [f64],
    /// Radii of the particles i, m.
    pub radius_i: &'a [f64],
    /// Radii of the particles j, m.
    pub radius_j: &'a [f64],
    /// Masses of the particles i, kg.
    pub mass_i: &'a [f64],
    /// Masses of the particles j, kg.
    pub mass_j: &'a [f64],
    /// The states, contact `c` at `c * stride`.
    pub state: &'a mut [f64],
    /// Doubles from one contact's state to the next.
    pub stride: usize,
    /// The total forces, out.
    pub force: &'a mut [f64],
    /// Every part of the forces, out, if wanted.
    pub detail: Option<&'a mut [Force]>,
}

/// Evaluates every contact of `b` with `law`, stopping at the first bad one.
fn run_batch<L: ContactModel>(law: &L, step: &Step, b: &mut Batch<'_>) -> Result<(), Failure>
where
    L::State: StateDoubles,
{
    let n = L::State::LEN;
    let count = b.overlap.len();
    // Slices of exactly `count`, so that the indexing below needs no bounds checks.
    let (u, v) = (&b.overlap[..count], &b.normal_velocity[..count]);
    let (ri, rj, mi, mj) = (
        &b.radius_i[..count],
        &b.radius_j[..count],
        &b.mass_i[..count],
        &b.mass_j[..count],
    );
    let force = &mut b.force[..count];
    for c in 0..count {
        let contact = Contact {
            overlap: u[c],
            normal_velocity: v[c],
            radius_i: ri[c],
            radius_j: rj[c],
            mass_i: mi[c],
            mass_j: mj[c],
        };
        let kin = contact
            .kinematics()
            .map_err(|f| Failure::new(f.status, format!("contact {c}: {}", f.message)))?;
        // A stateless law reads no doubles, whatever the stride.
        let s = if n == 0 {
            &mut [][..]
        } else {
            &mut b.state[c * b.stride..c * b.stride + n]
        };
        let (f, state) = advance(law, step, &kin, s);
        force[c] = f.total;
        if let Some(detail) = b.detail.as_deref_mut() {
            detail[c] = self::detail(law, &kin, &state, &f);
        }
    }
    Ok(())
}

impl Handle {
    /// The law of the checked law file `text`, not yet prepared.
    #[must_use]
    pub fn new(text: LawText) -> Self {
        Self { text, step: None }
    }

    /// The law's kind, NUL-terminated.
    #[must_use]
    pub fn kind(&self) -> &'static str {
        match self.text.law {
            Law::KelvinVoigt(_) => "kelvin-voigt\0",
            Law::Maxwell(_) => "maxwell\0",
            Law::Sintering(_) => "sintering\0",
            Law::Blend(_) => "blend\0",
        }
    }

    /// The law, as prepared.
    #[must_use]
    pub fn law(&self) -> &Law {
        &self.text.law
    }

    /// Doubles per contact state.
    #[must_use]
    pub fn state_size(&self) -> usize {
        fn len<L: ContactModel>(_: &L) -> usize
        where
            L::State: StateDoubles,
        {
            L::State::LEN
        }
        with_law!(&self.text.law, l => len(l))
    }

    /// Whether the file gave a `[process] temperature`.
    #[must_use]
    pub fn has_temperature(&self) -> bool {
        self.text.temperature.is_some()
    }

    /// The file's temperature at `time`, or [`DEFAULT_TEMPERATURE`].
    ///
    /// # Errors
    /// A [`Status::Argument`] failure for a time that is not finite.
    pub fn temperature_at(&self, time: f64) -> Result<f64, Failure> {
        if !time.is_finite() {
            return Err(Failure::new(
                Status::Argument,
                format!("time = {time} is out of range: expected a finite value in s"),
            ));
        }
        Ok(self
            .text
            .temperature
            .as_ref()
            .map_or(DEFAULT_TEMPERATURE, |t| t.value(time)))
    }

    /// Prepares the law for the step `dt`, `time`, `temperature`.
    ///
    /// # Errors
    /// A [`Status::Argument`] failure naming the value [`Step::new`] refuses.
    pub fn prepare(&mut self, dt: f64, time: f64, temperature: f64) -> Result<(), Failure> {
        let step =
            Step::new(dt, time, temperature).map_err(|e| Failure::new(Status::Argument, e.to_string()))?;
        with_law!(&mut self.text.law, l => l.prepare(&step));
        self.step = Some(step);
        Ok(())
    }

    /// The prepared step.
    fn step(&self) -> Result<Step, Failure> {
        self.step.ok_or_else(|| {
            Failure::new(
                Status::NotPrepared,
                "the law is not prepared: call sinterdem_law_prepare (or _prepare_scheduled) once per step before evaluating",
            )
        })
    }

    /// Checks that `len` state doubles hold this law's state.
    ///
    /// # Errors
    /// A [`Status::StateSize`] failure.
    pub fn check_state(&self, len: usize, what: &str) -> Result<(), Failure> {
        let n = self.state_size();
        if len < n {
            return Err(Failure::new(
                Status::StateSize,
                format!(
                    "{what} = {len} is too small: the {} law keeps {n} doubles per contact",
                    self.kind().trim_end_matches('\0')
                ),
            ));
        }
        Ok(())
    }

    /// Advances one contact with state `s` (at least [`state_size`](Self::state_size) long)
    /// and puts its force into `out`.
    ///
    /// # Errors
    /// An unprepared law, a bad input or a short state; the state and `out` are then
    /// unchanged.
    #[inline]
    pub fn evaluate(&self, contact: &Contact, s: &mut [f64], out: impl Sink) -> Result<(), Failure> {
        let step = self.step()?;
        self.check_state(s.len(), "state_len")?;
        let kin = contact.kinematics()?;
        with_law!(&self.text.law, l => {
            let (force, state) = advance(l, &step, &kin, s);
            out.put(l, &kin, &state, &force);
        });
        Ok(())
    }

    /// Starts the law on a contact carrying `force` (N): the state into `s`, the force now
    /// into `out`.
    ///
    /// # Errors
    /// As [`evaluate`](Self::evaluate), and a force that is not finite.
    pub fn activate(
        &self,
        contact: &Contact,
        force: f64,
        s: &mut [f64],
        out: impl Sink,
    ) -> Result<(), Failure> {
        let step = self.step()?;
        self.check_state(s.len(), "state_len")?;
        let kin = contact.kinematics()?;
        if !force.is_finite() {
            return Err(Failure::new(
                Status::Argument,
                format!("force = {force} is out of range: expected a finite value in N"),
            ));
        }
        with_law!(&self.text.law, l => {
            let (state, f) = l.activate(&kin, &step, force);
            write_state(&state, s);
            out.put(l, &kin, &state, &f);
        });
        Ok(())
    }

    /// Evaluates a batch: contact `c` of `count = batch.overlap.len()` has its state at
    /// `batch.state[c * stride..]`, which must hold `(count - 1) * stride + state_size`
    /// doubles.
    ///
    /// # Errors
    /// An unprepared law, a stride below the state size, or a bad contact (named by index:
    /// those before it are evaluated, it and those after it untouched).
    pub fn batch(&self, batch: &mut Batch<'_>) -> Result<(), Failure> {
        let step = self.step()?;
        self.check_state(batch.stride, "state_stride")?;
        with_law!(&self.text.law, l => run_batch(l, &step, batch))
    }
}
