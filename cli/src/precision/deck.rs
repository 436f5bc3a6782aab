//! The two-sphere head-on collision of the LAMMPS deck `in.collision`:
//! its parameters (the closed-form restitution and contact time are
//! `sinterdem::reference::KelvinVoigtCollision`'s), the collision integrated by the crate's integrators, and the same deck run in LAMMPS.

use sinterdem::integrate::{Integrator, ResolvedSpringDashpot};
use sinterdem::material::{Damping, Stiffness};
use sinterdem::reference::KelvinVoigtCollision;
use sinterdem::{ContactModel, KelvinVoigt, KelvinVoigtParams, Kinematics, Step};
use std::f64::consts::PI;
use std::path::Path;
use std::process::Command;

/// The collision of `in.collision`: two equal spheres, linear spring-dashpot.
#[derive(Debug, Clone, Copy)]
pub struct Deck {
    /// Radius of both spheres, m.
    pub radius: f64,
    /// Density, kg/m^3.
    pub density: f64,
    /// Relative approach velocity, m/s (each sphere moves at half of it).
    pub v0: f64,
    /// Spring k_n, N/m.
    pub k: f64,
    /// Damping per unit effective mass gamma_n, 1/s (c_n = m* gamma_n).
    pub gamma_n: f64,
}

impl Deck {
    /// The parameters of `in.collision`.
    pub const PEER: Self = Self {
        radius: 1.0e-3,
        density: 2500.0,
        v0: 0.1,
        k: 1.0e4,
        gamma_n: 2.0e4,
    };

    pub fn mass(&self) -> f64 {
        self.density * 4.0 / 3.0 * PI * self.radius.powi(3)
    }
    pub fn m_eff(&self) -> f64 {
        0.5 * self.mass()
    }
    pub fn c_n(&self) -> f64 {
        self.m_eff() * self.gamma_n
    }
    /// The closed forms of the deck's collision: restitution and contact time, unclipped and
    /// clipped.
    pub fn collision(&self) -> KelvinVoigtCollision {
        KelvinVoigtCollision {
            stiffness: self.k,
            effective_mass: self.m_eff(),
            damping_ratio: self.gamma_n / (2.0 * (self.k / self.m_eff()).sqrt()),
            approach_velocity: self.v0,
        }
    }
    /// Exact restitution and contact time of the clipped or unclipped law.
    pub fn reference(&self, clipped: bool) -> (f64, f64) {
        let c = self.collision();
        (c.restitution(clipped), c.contact_time(clipped))
    }
    /// Unclipped contact time, s.
    pub fn tc_unclipped(&self) -> f64 {
        self.collision().contact_time_unclipped()
    }

    /// The crate's law for the deck.
    pub fn law(&self, clipped: bool) -> KelvinVoigt {
        KelvinVoigt::new(KelvinVoigtParams {
            stiffness: Stiffness::Constant(self.k),
            damping: Damping::PerUnitMass(self.gamma_n),
            no_tension: clipped,
        })
        .expect("valid deck parameters")
    }

    /// Initial surface gap for an onset at fraction `phase` of a step: `(2 + phase) v0 dt`.
    pub fn gap(&self, dt: f64, phase: f64) -> f64 {
        (2.0 + phase) * self.v0 * dt
    }

    /// Restitution and contact time measured from the straight lines of the incoming and
    /// outgoing free flight: onset where the incoming line reaches `u = 0` (exactly
    /// `gap/v0`), end where the outgoing line `u(t) = u_N + v_N (t - t_N)` reaches `u = 0`
    /// (unclipped) or `k u + c v = 0` (clipped: where the force of the clipped law ceased).
    pub fn measure(&self, clipped: bool, gap: f64, t_n: f64, u_n: f64, v_n: f64) -> Outcome {
        let shift = if clipped { self.c_n() * v_n / self.k } else { 0.0 };
        let t_end = t_n - (u_n + shift) / v_n;
        Outcome {
            restitution: -v_n / self.v0,
            contact_time: t_end - gap / self.v0,
        }
    }
}

/// What one collision measured.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Outcome {
    pub restitution: f64,
    pub contact_time: f64,
}

/// How the collision is integrated.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Method {
    /// A crate integrator with the Kelvin-Voigt law evaluated as it stands.
    Plain(Integrator),
    /// Predicted Verlet with `ResolvedSpringDashpot` (onset/end inside a step, own dashpot
    /// implicit).
    Resolved,
}

impl Method {
    pub const ALL: [Self; 4] = [
        Self::Plain(Integrator::SymplecticEuler),
        Self::Plain(Integrator::VelocityVerlet),
        Self::Plain(Integrator::PredictedVerlet),
        Self::Resolved,
    ];
    pub fn name(self) -> &'static str {
        match self {
            Self::Plain(i) => i.name(),
            Self::Resolved => "predicted-verlet+resolved",
        }
    }
    pub fn integrator(self) -> Integrator {
        match self {
            Self::Plain(i) => i,
            Self::Resolved => Integrator::PredictedVerlet,
        }
    }
}

/// Integrates one collision with onset at fraction `phase` of a step; returns what it measured
/// and the number of steps taken.
pub fn collide(deck: &Deck, law: &KelvinVoigt, method: Method, dt: f64, phase: f64) -> (Outcome, u64) {
    let r = deck.radius;
    let m = deck.mass();
    let gap = deck.gap(dt, phase);
    let mut x = [-(r + 0.5 * gap), r + 0.5 * gap];
    let mut v = [0.5 * deck.v0, -0.5 * deck.v0];
    let mut v_force = v;
    let mut f = [0.0; 2];
    let inv_mass = [1.0 / m; 2];
    let integrator = method.integrator();
    let step = Step::new(dt, 0.0, 293.0).expect("valid step");
    let (mut previous, mut started, mut n) = (0.0, false, 0u64);
    // The resolved contact's k_n, c_n and m* do not change along the collision: prepared once
    // (the forces are those of `ResolvedSpringDashpot::force` to the bit).
    let resolved = ResolvedSpringDashpot::new(law, &Kinematics::new(0.0, 0.0, r, r, m, m)).prepare(dt);
    let limit = (1000.0 * deck.tc_unclipped() / dt) as u64 + 1000;
    loop {
        integrator.begin_step(dt, &mut x, &mut v, &f, &inv_mass, &mut v_force);
        n += 1;
        let u = 2.0 * r - (x[1] - x[0]);
        let kin = Kinematics::new(u, v_force[0] - v_force[1], r, r, m, m);
        let force = match method {
            Method::Plain(_) => law.evaluate(&kin, &mut (), &step).total,
            Method::Resolved => resolved.force(u, kin.normal_velocity, previous),
        };
        previous = force;
        f = [-force, force];
        integrator.end_step(dt, &mut v, &f, &inv_mass);
        if force != 0.0 {
            started = true;
        } else if started && v[0] - v[1] < 0.0 {
            break;
        }
        assert!(n < limit, "collision did not end");
    }
    let u = 2.0 * r - (x[1] - x[0]);
    let out = deck.measure(law.params().no_tension, gap, n as f64 * dt, u, v[0] - v[1]);
    (out, n)
}

/// The LAMMPS pair style of the deck for the clipped or unclipped law.
pub fn lammps_style(clipped: bool) -> &'static str {
    if clipped { "granhooke_limit" } else { "granhooke" }
}

/// Whether `lmp` runs.
pub fn lammps_available() -> bool {
    Command::new("lmp")
        .arg("-h")
        .output()
        .map(|o| o.status.success())
        .unwrap_or(false)
}

/// Runs the deck in LAMMPS at step `dt` with initial gap `gap` and returns what it measured
/// from the trajectory `step x1 x2 v1 v2 f1` (its last row is the outgoing free flight).
pub fn run_lammps(
    deck_file: &Path,
    deck: &Deck,
    clipped: bool,
    dt: f64,
    gap: f64,
    scratch: &Path,
) -> Result<Outcome, String> {
    let out = scratch.join(format!("traj_{}_{dt:e}_{gap:e}.txt", lammps_style(clipped)));
    let status = Command::new("lmp")
        .args(["-in", &deck_file.to_string_lossy()])
        .args(["-var", "dt", &format!("{dt:e}")])
        .args(["-var", "style", lammps_style(clipped)])
        .args(["-var", "gap", &format!("{gap:.17e}")])
        .args(["-var", "out", &out.to_string_lossy()])
        .args(["-log", "none", "-screen", "none"])
        .current_dir(scratch)
        .status()
        .map_err(|e| format!("lmp: {e}"))?;
    if !status.success() {
        return Err(format!("lmp exited with {status}"));
    }
    let text = std::fs::read_to_string(&out).map_err(|e| format!("{}: {e}", out.display()))?;
    let _ = std::fs::remove_file(&out);
    let last = text
        .lines()
        .rev()
        .find(|l| !l.starts_with('#') && !l.trim().is_empty())
        .ok_or("empty trajectory")?;
    let cols: Vec<f64> = last
        .split_whitespace()
        .map(|s| s.parse::<f64>().map_err(|e| format!("{s:?}: {e}")))
        .collect::<Result<_, _>>()?;
    if cols.len() < 6 {
        return Err(format!("short row {last:?}"));
    }
    let (step, x1, x2, v1, v2) = (cols[0], cols[1], cols[2], cols[3], cols[4]);
    let u = 2.0 * deck.radius - (x2 - x1);
    if u > 0.0 {
        return Err("the spheres still touch at the end of the LAMMPS run".into());
    }
    Ok(deck.measure(clipped, gap, step * dt, u, v1 - v2))
}

/// Integrates `phases.len()` collisions side by side (one pair of particles each, in shared
/// arrays, as a DEM code holds a packing) for `steps` steps and returns a checksum: the cost
/// of a pair loop that is limited by throughput rather than by one pair's chain of dependent
/// operations.
pub fn collide_batch(
    deck: &Deck,
    law: &KelvinVoigt,
    method: Method,
    dt: f64,
    phases: &[f64],
    steps: u64,
) -> f64 {
    let r = deck.radius;
    let m = deck.mass();
    let n = phases.len();
    let mut x = Vec::with_capacity(2 * n);
    let mut v = Vec::with_capacity(2 * n);
    for (i, &p) in phases.iter().enumerate() {
        let gap = deck.gap(dt, p);
        let centre = 10.0 * r * i as f64;
        x.extend([centre - (r + 0.5 * gap), centre + r + 0.5 * gap]);
        v.extend([0.5 * deck.v0, -0.5 * deck.v0]);
    }
    let mut v_force = v.clone();
    let mut f = vec![0.0; 2 * n];
    let inv_mass = vec![1.0 / m; 2 * n];
    let mut previous = vec![0.0; n];
    // One prepared resolved contact per pair, as a DEM code would keep it with the contact's
    // previous force (every pair has the same coefficients here, but each reads its own).
    let resolved =
        vec![ResolvedSpringDashpot::new(law, &Kinematics::new(0.0, 0.0, r, r, m, m)).prepare(dt); n];
    let integrator = method.integrator();
    let step = Step::new(dt, 0.0, 293.0).expect("valid step");
    for _ in 0..steps {
        integrator.begin_step(dt, &mut x, &mut v, &f, &inv_mass, &mut v_force);
        for (i, (previous, resolved)) in previous.iter_mut().zip(&resolved).enumerate() {
            let (a, b) = (2 * i, 2 * i + 1);
            let u = 2.0 * r - (x[b] - x[a]);
            let kin = Kinematics::new(u, v_force[a] - v_force[b], r, r, m, m);
            let force = match method {
                Method::Plain(_) => law.evaluate(&kin, &mut (), &step).total,
                Method::Resolved => {
                    let f = resolved.force(u, kin.normal_velocity, *previous);
                    *previous = f;
                    f
                }
            };
            f[a] = -force;
            f[b] = force;
        }
        integrator.end_step(dt, &mut v, &f, &inv_mass);
    }
    v.iter().sum()
}
