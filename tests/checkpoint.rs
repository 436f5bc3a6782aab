//! `Solver::checkpoint` / `Solver::restore`: a run saved mid-way and restored goes on bit for
//! bit as the run that did not stop, for every law, with walls, servos and a box servo.

#![cfg(feature = "serde")]

use sinterdem::ContactModel;
use sinterdem::law::Law;
use sinterdem::solver::Solver;
use sinterdem::spec::{LawVisitor, Scene, SceneSpec};

fn scene(text: &str) -> Scene {
    toml::from_str::<SceneSpec>(text)
        .expect("a valid scene file")
        .build("checkpoint")
        .expect("a valid scene")
}

/// Runs `before` steps, checkpoints, runs `after` more; restores the checkpoint into a new
/// solver and runs it `after` steps; returns both final states (Debug text: every f64 in its
/// shortest round-trip form, so equal text is equal bits up to NaN payloads).
struct Continue<'a> {
    scene: &'a Scene,
    before: usize,
    after: usize,
}

fn toml_round_trip<T: serde::Serialize + serde::de::DeserializeOwned + PartialEq + std::fmt::Debug>(
    law: &T,
) -> T {
    let text = toml::to_string(law).unwrap();
    let back: T = toml::from_str(&text).unwrap();
    assert_eq!(&back, law, "{text}");
    back
}

impl LawVisitor for Continue<'_> {
    type Output = (String, String, u64);

    fn visit<L: ContactModel>(self, law: L) -> Self::Output {
        let s = self.scene;
        let packing = s.packing.generate().unwrap();
        let walls = s
            .walls
            .iter()
            .map(|(face, motion)| packing.face_wall(*face, motion.clone()).unwrap())
            .collect();
        let particles = packing.particles(s.density, s.mass_scaling).unwrap();
        let mut solver = Solver::new(
            law.clone(),
            particles,
            packing.domain().unwrap(),
            walls,
            s.solver_params(),
        )
        .unwrap();
        for _ in 0..self.before {
            solver.step().unwrap();
        }
        let saved = solver.checkpoint();
        assert_eq!(saved.steps(), self.before as u64);
        for _ in 0..self.after {
            solver.step().unwrap();
        }
        let mut resumed = Solver::restore(law, saved).unwrap();
        for _ in 0..self.after {
            resumed.step().unwrap();
        }
        let rebuilds = solver.neighbour_list().builds();
        assert_eq!(resumed.neighbour_list().builds(), rebuilds);
        (
            format!("{:?} {:?}", solver.checkpoint(), solver.energy()),
            format!("{:?} {:?}", resumed.checkpoint(), resumed.energy()),
            solver.stats().contacts as u64,
        )
    }
}

#[track_caller]
fn check(text: &str, before: usize, after: usize) {
    let s = scene(text);
    // The law goes through serde as its parameters (here TOML) and comes back equal.
    match s.law {
        Law::KelvinVoigt(l) => {
            toml_round_trip(&l);
        }
        Law::Maxwell(l) => {
            toml_round_trip(&l);
        }
        Law::Sintering(l) => {
            toml_round_trip(&l);
        }
        Law::Blend(l) => {
            toml_round_trip(&l);
        }
    }
    let (straight, resumed, contacts) = s.law.visit(Continue {
        scene: &s,
        before,
        after,
    });
    assert!(contacts > 0, "the test needs contacts to carry states");
    assert!(
        straight == resumed,
        "resumed run differs:\n{straight}\n---\n{resumed}"
    );
}

const PACKING: &str = "[packing]\ncount = 40\nsizes = \"uniform\"\nmin_radius = 8e-6\n\
    max_radius = 12e-6\nfraction = 0.5\nseed = 5\n[material]\ndensity = 5900.0\n";

#[test]
fn kelvin_voigt_die_with_a_servo_punch_continues_bit_for_bit() {
    let text = format!(
        "{}[box]\nperiodic = [false, false, false]\n\
         [walls.z_max]\nmotion = \"servo\"\npressure = 1e6\ngain = 1e-9\nmax_speed = 0.05\n\
         [walls.x_min]\nmotion = \"velocity\"\nspeed = 0.01\n\
         [law]\nkind = \"kelvin-voigt\"\n[law.kelvin_voigt]\nstiffness = 1e4\ndamping_ratio = 0.7\n\
         [process]\nend_time = 1e-3\n",
        PACKING.replace("fraction = 0.5", "fraction = 0.4")
    );
    check(&text, 300, 300);
}

#[test]
fn maxwell_in_a_periodic_box_under_gravity_continues_bit_for_bit() {
    let text = format!(
        "{PACKING}[box]\nperiodic = [true, true, false]\ngravity = [0.0, 0.0, -9.81]\n\
         [law]\nkind = \"maxwell\"\n[law.maxwell]\nstiffness = 1e4\nviscosity = 1e-3\n\
         [process]\nend_time = 1e-3\n[numerics]\nintegrator = \"velocity-verlet\"\n"
    );
    check(&text, 300, 300);
}

#[test]
fn sintering_under_a_box_servo_continues_bit_for_bit() {
    let text = format!(
        "{PACKING}[box]\nperiodic = [true, true, true]\nstress = [[0.0, 1e6], [0.001, 0.0]]\n\
         gain = 1e-5\nmax_strain_per_step = 1e-5\n\
         [law]\nkind = \"sintering\"\n[law.sintering]\nstiffness = 1e5\nelastic_damping_ratio = 0.7\n\
         time_scale = 3e5\n[process]\nend_time = 1e-2\ntemperature = [[0.0, 1473.0], [1e-2, 1673.0]]\n\
         [numerics]\nmass_scaling = 1e5\nsafety_factor = 0.25\n"
    );
    check(&text, 200, 200);
}

#[test]
fn blend_across_its_ramp_continues_bit_for_bit() {
    let text = format!(
        "{PACKING}[box]\nperiodic = [true, true, false]\n\
         [walls.z_max]\nmotion = \"servo\"\npressure = [[0.0, 1e6], [1e-3, 2e6]]\ngain = 1e-10\n\
         max_speed = 1e-3\n\
         [law]\nkind = \"blend\"\n[law.kelvin_voigt]\nstiffness = 1e5\ndamping_ratio = 0.7\n\
         [law.sintering]\nstiffness = 1e5\nelastic_damping_ratio = 0.7\ntime_scale = 1.2e4\n\
         [law.blend]\nramp = \"time\"\nstart = 0.0\nwidth = 1e-3\n\
         [process]\nend_time = 1e-2\ntemperature = 1673.0\n\
         [numerics]\nmass_scaling = 1e5\nsafety_factor = 0.25\n"
    );
    check(&text, 200, 200);
}

#[test]
fn checkpoint_interval_defaults_to_a_twentieth_of_the_run_and_is_validated() {
    let base = format!("{PACKING}[law]\nkind = \"kelvin-voigt\"\n[process]\nend_time = 2e-3\n[output]\n");
    assert_eq!(scene(&base).checkpoint_interval, 1e-4);
    assert_eq!(
        scene(&format!("{base}checkpoint_interval = 0.0\n")).checkpoint_interval,
        0.0
    );
    for bad in ["-1e-3", "nan", "inf"] {
        let err = toml::from_str::<SceneSpec>(&format!("{base}checkpoint_interval = {bad}\n"))
            .unwrap()
            .build("checkpoint")
            .unwrap_err()
            .to_string();
        assert!(err.contains("checkpoint_interval"), "{err}");
        assert!(err.contains(">= 0 s"), "{err}");
    }
}

/// Two touching spheres under a sintering law, a few steps in.
fn sintering_pair() -> Solver<sinterdem::Sintering> {
    use glam::DVec3;
    use sinterdem::neighbour::Domain;
    use sinterdem::solver::{Particles, SolverParams, TimeStep};
    let r = 10e-6;
    let x = vec![DVec3::ZERO, DVec3::new(2.0 * r - 1e-8, 0.0, 0.0)];
    let particles = Particles::new(x, vec![DVec3::ZERO; 2], vec![r; 2], 5900.0, 1.0).unwrap();
    let mut params = SolverParams::default();
    params.time_step = TimeStep::Fixed(1e-9);
    params.skin = 1e-6;
    let law = sinterdem::Sintering::new(sinterdem::SinteringParams::default()).unwrap();
    let mut solver = Solver::new(law, particles, Domain::unbounded(), Vec::new(), params).unwrap();
    for _ in 0..5 {
        solver.step().unwrap();
    }
    solver
}

#[test]
fn a_checkpoint_of_another_law_or_layout_is_refused_naming_it() {
    use sinterdem::solver::SolverError;
    let saved = sintering_pair().checkpoint();
    // Maxwell keeps the same state type as the sintering law: only the name tells them apart.
    let maxwell = sinterdem::Maxwell::new(sinterdem::MaxwellParams {
        stiffness: sinterdem::material::Stiffness::Constant(1e4),
        viscosity: 1.0,
        scheme: sinterdem::MaxwellScheme::Exponential,
        elastic_damping: sinterdem::material::Damping::None,
    })
    .unwrap();
    let Err(err) = Solver::restore(maxwell, saved.clone()) else {
        panic!("a checkpoint of another law was accepted");
    };
    assert!(
        matches!(err, SolverError::Checkpoint { what: "law", .. }),
        "{err}"
    );
    assert_eq!(
        err.to_string(),
        "the checkpoint does not fit: law is \"sintering\", expected \"maxwell\", the law given to restore"
    );
    let mut other = saved;
    other.layout += 1;
    let law = sinterdem::Sintering::new(sinterdem::SinteringParams::default()).unwrap();
    let Err(err) = Solver::restore(law, other) else {
        panic!("a checkpoint of another layout was accepted");
    };
    assert!(
        matches!(
            err,
            SolverError::Checkpoint {
                what: "checkpoint layout",
                ..
            }
        ),
        "{err}"
    );
}
