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
        let bad = |name: &str, value: f64, range: &str| {
            Err(Failure::new(
                Status::Argument,
                format!("{name} = {value:e} is out of range: expected {range}"),
            ))
        };
        let c = self;
        if !c.overlap.is_finite() {
            return bad("overlap", c.overlap, "a finite value in m");
        }
        if !c.normal_velocity.is_finite() {
            return bad("normal_velocity", c.normal_velocity, "a finite value in m/s");
        }
        for (name, value, unit) in [("radius_i", c.radius_i, "m"), ("mass_i", c.mass_i, "kg")] {
            if !(value.is_finite() && value > 0.0) {
                return bad(name, value, &format!("a finite value > 0 {unit}"));
            }
        }
        for (name, value, unit) in [("radius_j", c.radius_j, "m"), ("mass_j", c.mass_j, "kg")] {
            if value.is_nan() || value <= 0.0 {
                return bad(name, value, &format!("a value > 0 {unit} (INFINITY for a wall)"));
            }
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

impl Batch<'_> {
    /// The inputs of contact `c`.
    #[inline]
    fn contact(&self, c: usize) -> Contact {
        Contact {
            overlap: self.overlap[c],
            normal_velocity: self.normal_velocity[c],
            radius_i: self.radius_i[c],
            radius_j: self.radius_j[c],
            mass_i: self.mass_i[c],
            mass_j: self.mass_j[c],
        }
    }
}

/// Evaluates every contact of `b` with `law`, stopping at the first bad one.
fn run_batch<L: ContactModel>(law: &L, step: &Step, b: &mut Batch<'_>) -> Result<(), Failure>
where
    L::State: StateDoubles,
{
    let n = L::State::LEN;
    // A stateless law reads no doubles, whatever the stride.
    let stride = if n == 0 { 0 } else { b.stride };
    for c in 0..b.overlap.len() {
        let kin = b
            .contact(c)
            .kinematics()
            .map_err(|f| Failure::new(f.status, format!("contact {c}: {}", f.message)))?;
        let s = &mut b.state[c * stride..c * stride + n];
        let (force, state) = advance(law, step, &kin, s);
        b.force[c] = force.total;
        if let Some(detail) = b.detail.as_deref_mut() {
            detail[c] = self::detail(law, &kin, &state, &force);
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

    /// Advances one contact with state `s` (at least [`state_size`](Self::state_size) long).
    ///
    /// # Errors
    /// An unprepared law, a bad input or a short state; the state is then unchanged.
    pub fn evaluate(&self, contact: &Contact, s: &mut [f64]) -> Result<Force, Failure> {
        let step = self.step()?;
        self.check_state(s.len(), "state_len")?;
        let kin = contact.kinematics()?;
        Ok(with_law!(&self.text.law, l => {
            let (force, state) = advance(l, &step, &kin, s);
            detail(l, &kin, &state, &force)
        }))
    }

    /// Starts the law on a contact carrying `force` (N): the state into `s`, the force now.
    ///
    /// # Errors
    /// As [`evaluate`](Self::evaluate), and a force that is not finite.
    pub fn activate(&self, contact: &Contact, force: f64, s: &mut [f64]) -> Result<Force, Failure> {
        let step = self.step()?;
        self.check_state(s.len(), "state_len")?;
        let kin = contact.kinematics()?;
        if !force.is_finite() {
            return Err(Failure::new(
                Status::Argument,
                format!("force = {force} is out of range: expected a finite value in N"),
            ));
        }
        fn start<L: ContactModel>(law: &L, step: &Step, kin: &Kinematics, force: f64, s: &mut [f64]) -> Force
        where
            L::State: StateDoubles,
        {
            let (state, f) = law.activate(kin, step, force);
            state.write(s);
            detail(law, kin, &state, &f)
        }
        Ok(with_law!(&self.text.law, l => start(l, &step, &kin, force, s)))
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
