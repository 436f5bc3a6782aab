//! The scene options of the quasi-static model, the wall law and the data-file packing: every
//! key and every bad value, and the wall law in the dynamic solver (a die does not sinter to
//! the powder).
#![cfg(feature = "serde")]

use glam::DVec3;
use sinterdem::neighbour::Domain;
use sinterdem::solver::{Particles, Solver, SolverError, SolverParams, TimeStep, Wall, WallMotion};
use sinterdem::spec::{Law, Model, PackingSource, Scene, SceneSpec, SpecError, WallLaw};
use sinterdem::{KelvinVoigt, KelvinVoigtParams, Sintering, SinteringParams};
use std::path::Path;

/// A scene periodic in x and y with walls on z, the law and extra tables `rest`.
fn text(rest: &str) -> String {
    format!(
        "[packing]\ncount = 30\nradius = 1e-5\nfraction = 0.4\nseed = 3\n[box]\nperiodic = [true, true, false]\n\
         {rest}\n[process]\nend_time = 1e-3\ntemperature = 1673.0\n"
    )
}

const SINTERING: &str = "[law]\nkind = \"sintering\"\n[law.sintering]\nstiffness = 2e5\n";
const BLEND: &str = "[law]\nkind = \"blend\"\n[law.kelvin_voigt]\nstiffness = 3e5\ndamping_ratio = 0.5\n\
                     [law.blend]\nstart = 2e-4\nwidth = 1e-4\n";

fn build_in(text: &str, base: &Path) -> Result<Scene, String> {
    let spec: SceneSpec = toml::from_str(text).map_err(|e| format!("serde: {e}"))?;
    spec.build_in("s", base).map_err(|e| e.to_string())
}

fn build(text: &str) -> Result<Scene, String> {
    build_in(text, Path::new(""))
}

#[track_caller]
fn error(text: &str) -> String {
    match build(text) {
        Ok(_) => panic!("accepted:\n{text}"),
        Err(e) => e,
    }
}

#[track_caller]
fn assert_error(text: &str, expected: &str) {
    let e = error(text);
    assert!(e.contains(expected), "{e:?} does not contain {expected:?}");
}

// ---------------------------------------------------------------------------------------------
// [walls] law

#[test]
fn the_default_wall_law_is_kelvin_voigt_from_the_scene_law() {
    // A compaction scene: its walls are its own Kelvin-Voigt law, parameter for parameter.
    let kv = build(&text(
        "[law]\nkind = \"kelvin-voigt\"\n[law.kelvin_voigt]\nstiffness = 3e5\n",
    ))
    .unwrap();
    let Law::KelvinVoigt(law) = kv.law else { panic!() };
    assert_eq!(kv.wall_law, WallLaw::KelvinVoigt(law));
    // A blend: the walls take its Kelvin-Voigt table.
    let blend = build(&text(BLEND)).unwrap();
    let Law::Blend(b) = &blend.law else { panic!() };
    assert_eq!(blend.wall_law, WallLaw::KelvinVoigt(*b.first()));
    // Sintering: its stiffness and the default damping ratio, no tension.
    let s = build(&text(SINTERING)).unwrap();
    let p = KelvinVoigtParams {
        stiffness: sinterdem::material::Stiffness::Constant(2e5),
        no_tension: true,
        ..KelvinVoigtParams::default()
    };
    assert_eq!(s.wall_law, WallLaw::KelvinVoigt(KelvinVoigt::new(p).unwrap()));
    // Keys of [walls.kelvin_voigt] override; the damping keys replace the scene's both.
    let own = build(&text(&format!(
        "{BLEND}[walls]\nlaw = \"kelvin-voigt\"\n[walls.kelvin_voigt]\nstiffness = 7e4\ndamping_rate = 100.0\n"
    )))
    .unwrap();
    let p = KelvinVoigtParams {
        stiffness: sinterdem::material::Stiffness::Constant(7e4),
        damping: sinterdem::material::Damping::PerUnitMass(100.0),
        no_tension: true,
    };
    assert_eq!(own.wall_law, WallLaw::KelvinVoigt(KelvinVoigt::new(p).unwrap()));
    let scene = build(&text(&format!("{SINTERING}[walls]\nlaw = \"scene\"\n"))).unwrap();
    assert_eq!(scene.wall_law, WallLaw::Scene);
}

#[test]
fn bad_wall_law_keys_name_key_value_and_range() {
    assert_error(
        &text(&format!("{SINTERING}[walls]\nlaw = \"glue\"\n")),
        "unknown variant `glue`, expected `kelvin-voigt` or `scene`",
    );
    assert_error(
        &text(&format!(
            "{SINTERING}[walls]\nlaw = \"scene\"\n[walls.kelvin_voigt]\nstiffness = 1e5\n"
        )),
        "[walls.kelvin_voigt] is not used with law = \"scene\": remove it",
    );
    assert_error(
        &text(&format!("{SINTERING}[walls.kelvin_voigt]\nstiffness = -1.0\n")),
        "[walls.kelvin_voigt] stiffness = -1 is out of range",
    );
    assert_error(
        &text(&format!(
            "{SINTERING}[walls.kelvin_voigt]\ndamping_ratio = 0.5\ndamping_rate = 3.0\n"
        )),
        "[walls.kelvin_voigt] damping_ratio = 0.5 and damping_rate = 3 are both given",
    );
    assert_error(
        &text(&format!(
            "{SINTERING}[walls.kelvin_voigt]\ndamping_ratio = -0.5\n"
        )),
        "[walls.kelvin_voigt] damping_ratio = -0.5 is out of range",
    );
    assert_error(
        &text(&format!("{SINTERING}[walls.kelvin_voigt]\nfriction = 0.3\n")),
        "unknown field `friction`",
    );
    // No walls: nothing for the law to act on.
    let periodic = text(&format!("{SINTERING}[walls]\nlaw = \"scene\"\n"))
        .replace("periodic = [true, true, false]", "periodic = [true, true, true]");
    assert_error(&periodic, "[walls] law is not used without walls: remove it");
}

/// One sphere of 10 um overlapping a wall at z = 0 by 0.1 um, sintering at 1673 K.
fn sphere_on_a_wall() -> (Particles, Domain, Vec<Wall>, SolverParams) {
    let r = 1e-5;
    let x = vec![DVec3::new(5e-5, 5e-5, r - 1e-7)];
    let p = Particles::new(x, vec![DVec3::ZERO], vec![r], 5900.0, 1e5).unwrap();
    let domain = Domain::new(DVec3::ZERO, DVec3::new(1e-4, 1e-4, 1e-4), [true, true, false]).unwrap();
    let wall = Wall::new(DVec3::ZERO, DVec3::Z, WallMotion::Fixed, 1e-8).unwrap();
    let mut params = SolverParams::default();
    params.time_step = TimeStep::Fixed(2e-7);
    params.skin = 2e-6;
    params.temperature = sinterdem::schedule::Schedule::temperature(1673.0).unwrap();
    (p, domain, vec![wall], params)
}

fn sintering_law() -> Sintering {
    Sintering::new(SinteringParams {
        stiffness: sinterdem::material::Stiffness::Constant(1e5),
        time_scale: 3e5,
        ..SinteringParams::default()
    })
    .unwrap()
}

/// The push of the sphere on the wall (compression positive) over `steps` steps.
fn wall_forces<L: sinterdem::ContactModel, W: sinterdem::ContactModel>(
    s: &mut Solver<L, W>,
    steps: usize,
) -> Vec<f64> {
    (0..steps)
        .map(|_| {
            s.step().unwrap();
            -s.walls()[0].force().z
        })
        .collect()
}

#[test]
fn a_kelvin_voigt_wall_never_pulls_where_a_sintering_wall_does() {
    let kv = build(&text(SINTERING)).unwrap();
    let WallLaw::KelvinVoigt(wall_law) = kv.wall_law else {
        panic!()
    };
    let (p, d, w, params) = sphere_on_a_wall();
    let mut die = Solver::with_wall_law(sintering_law(), wall_law, p, d, w, params).unwrap();
    let die_forces = wall_forces(&mut die, 4000);
    let (p, d, w, params) = sphere_on_a_wall();
    let mut glued = Solver::new(sintering_law(), p, d, w, params).unwrap();
    let glued_forces = wall_forces(&mut glued, 4000);
    // The sintering wall pulls the sphere in (tensile: the sintering force of a neck) ...
    let least = glued_forces.iter().fold(f64::INFINITY, |m, f| m.min(*f));
    assert!(
        least < -1e-4,
        "the sintering wall never pulled: least force {least:e} N"
    );
    // ... the Kelvin-Voigt wall only pushes, and lets go.
    assert!(
        die_forces.iter().all(|f| *f >= 0.0),
        "tensile: {:e}",
        die_forces.iter().fold(0.0, |m: f64, f| m.min(*f))
    );
    assert!(
        die_forces[0] > 0.0 && *die_forces.last().unwrap() == 0.0,
        "{:e} .. {:e}",
        die_forces[0],
        die_forces.last().unwrap()
    );
}

#[test]
fn a_solver_with_its_own_wall_law_resumes_bit_for_bit() {
    let kv = KelvinVoigt::new(KelvinVoigtParams::default()).unwrap();
    let (p, d, w, params) = sphere_on_a_wall();
    let mut a = Solver::with_wall_law(sintering_law(), kv, p, d, w, params).unwrap();
    wall_forces(&mut a, 50);
    let saved = a.checkpoint();
    assert_eq!(saved.wall_law, "kelvin-voigt");
    let later = wall_forces(&mut a, 50);
    let mut b = Solver::restore_with_wall_law(sintering_law(), kv, saved.clone()).unwrap();
    assert_eq!(wall_forces(&mut b, 50), later);
    assert_eq!(a.particles(), b.particles());
    // Another wall law is refused, naming it.
    let other = Solver::restore_with_wall_law(sintering_law(), sintering_law(), {
        // A checkpoint of the same shape, but of a solver whose walls sinter.
        let (p, d, w, params) = sphere_on_a_wall();
        let mut glued = Solver::new(sintering_law(), p, d, w, params).unwrap();
        wall_forces(&mut glued, 5);
        let mut c = glued.checkpoint();
        c.wall_law = "kelvin-voigt".into();
        c
    });
    match other {
        Err(SolverError::Checkpoint { what: "wall law", .. }) => {}
        other => panic!("{other:?}"),
    }
}

// ---------------------------------------------------------------------------------------------
// [packing] data

/// A scratch folder of its own for one test.
fn scratch(test: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("sinterdem-options-{}-{test}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Four spheres of radius 10 um in a box of 100 um, one across the periodic x boundary (image
/// flag 1), the second with a velocity, densities 5000 and 6000.
const DATA: &str = "four spheres\n\n4 atoms\n1 atom types\n\n0 1e-4 xlo xhi\n0 1e-4 ylo yhi\n0 1e-4 zlo zhi\n\n\
Atoms # sphere\n\n1 1 2e-5 5000 5e-5 5e-5 5e-5\n2 1 2e-5 6000 7e-5 5e-5 5e-5\n3 1 2e-5 5000 2e-5 2e-5 2e-5\n\
4 1 2e-5 5000 1.05e-4 8e-5 8e-5 0 0 0\n\nVelocities\n\n2 0.1 0 0 0 0 0\n";

#[test]
fn a_scene_starts_from_a_data_file_relative_to_its_own_folder() {
    let dir = scratch("data");
    std::fs::write(dir.join("four.data"), DATA).unwrap();
    let t = format!(
        "[packing]\ndata = \"four.data\"\n[box]\nperiodic = [true, true, false]\n{SINTERING}\n\
         [process]\nend_time = 1e-3\n[numerics]\nmass_scaling = 10.0\n"
    );
    let scene = build_in(&t, &dir).unwrap();
    let PackingSource::Data(d) = &scene.packing else {
        panic!()
    };
    assert_eq!(d.path, dir.join("four.data"));
    assert_eq!(scene.packing.count(), 4);
    assert!(scene.packing.spec().is_none());
    assert_eq!(scene.skin, 0.2 * 1e-5);
    let packing = scene.packing.generate().unwrap();
    // The centre across the periodic boundary is wrapped back into the box.
    assert!(
        (packing.positions[3].x - 0.5e-5).abs() < 1e-18,
        "{}",
        packing.positions[3].x
    );
    assert_eq!((packing.lo, packing.hi), (DVec3::ZERO, DVec3::splat(1e-4)));
    let particles = scene
        .packing
        .particles(&packing, scene.density, scene.mass_scaling)
        .unwrap();
    let m = |rho: f64| 10.0 * rho * 4.0 / 3.0 * std::f64::consts::PI * 1e-15;
    assert!((particles.mass[1] / m(6000.0) - 1.0).abs() < 1e-14);
    assert!((particles.mass[0] / m(5000.0) - 1.0).abs() < 1e-14);
    assert_eq!(particles.velocity[1], DVec3::new(0.1, 0.0, 0.0));
    // Relative to the working directory, the file is not there.
    let e = build_in(&t, Path::new("")).unwrap_err();
    assert!(
        e.starts_with("[packing] data = \"four.data\": four.data: LAMMPS data line 0: cannot open"),
        "{e}"
    );
}

#[test]
fn bad_data_packings_name_the_key_the_file_and_what_is_wrong() {
    let dir = scratch("bad-data");
    let scene = |packing: &str, rest: &str| {
        format!(
            "[packing]\n{packing}\n[box]\nperiodic = [true, true, false]\n{rest}{SINTERING}\n[process]\nend_time = 1e-3\n"
        )
    };
    std::fs::write(dir.join("four.data"), DATA).unwrap();
    let err = |t: &str| build_in(t, &dir).unwrap_err();
    for key in [
        "count = 30",
        "fraction = 0.4",
        "sizes = \"uniform\"",
        "radius = 1e-5",
        "seed = 2",
        "tolerance = 1e-3",
    ] {
        let e = err(&scene(&format!("data = \"four.data\"\n{key}"), ""));
        let name = key.split(' ').next().unwrap();
        assert_eq!(
            e,
            format!(
                "[packing] {name} is not used with data (the file gives the spheres and the box): remove it"
            )
        );
    }
    assert_eq!(
        err(&scene("data = \"four.data\"", "[material]\ndensity = 5000.0\n")),
        "[material] density is not used with [packing] data (the file gives the densities): remove it"
    );
    // An atom outside the box on the walled axis.
    std::fs::write(
        dir.join("out.data"),
        DATA.replace("2e-5 2e-5 2e-5", "2e-5 2e-5 1.2e-4"),
    )
    .unwrap();
    let e = err(&scene("data = \"out.data\"", ""));
    assert!(
        e.contains("[packing] data = \"out.data\": ")
            && e.contains("atom 3 has z = 1.2e-4 m, outside the box"),
        "{e}"
    );
    // A malformed file: the line.
    std::fs::write(dir.join("bad.data"), DATA.replace("6000", "-6000")).unwrap();
    let e = err(&scene("data = \"bad.data\"", ""));
    assert!(
        e.contains("[packing] data = \"bad.data\": ") && e.contains("line 13"),
        "{e}"
    );
    // Without data, count and fraction are required.
    let e = err(&scene("radius = 1e-5\nfraction = 0.4", ""));
    assert_eq!(e, "[packing] count is missing: it is required without data");
}

// ---------------------------------------------------------------------------------------------
// [numerics] model

#[test]
fn quasi_static_scenes_take_the_solver_defaults_and_the_scene_settings() {
    let t = text(&format!(
        "{SINTERING}[walls.z_max]\nmotion = \"servo\"\npressure = 2e7\n[numerics]\nmodel = \"quasi-static\"\n\
         tolerance = 1e-5\nmax_step = 1e-4\n"
    ));
    let scene = build(&t).unwrap();
    let Model::QuasiStatic(q) = &scene.model else {
        panic!()
    };
    assert_eq!(q.from, 0.0);
    let d = sinterdem::network::NetworkParams::default();
    assert_eq!(q.params.tolerance, 1e-5);
    assert_eq!(q.params.max_step, Some(1e-4));
    assert_eq!(q.params.newton_tolerance, d.newton_tolerance);
    assert_eq!(q.params.max_newton_iterations, d.max_newton_iterations);
    assert_eq!(q.params.skin, scene.skin);
    assert_eq!(q.params.temperature.value(0.0), 1673.0);
    // Checkpoints as in a dynamic scene: every end_time / 20 by default.
    assert_eq!(scene.checkpoint_interval, scene.end_time / 20.0);
    assert!(matches!(scene.walls[1].1, WallMotion::Servo { .. }));
    // A stress-controlled box needs only its stress.
    let periodic = text(&format!("{SINTERING}[numerics]\nmodel = \"quasi-static\"\n")).replace(
        "periodic = [true, true, false]",
        "periodic = [true, true, true]\nstress = 0.0",
    );
    let boxed = build(&periodic).unwrap();
    let Model::QuasiStatic(q) = &boxed.model else {
        panic!()
    };
    assert_eq!(q.params.box_stress.as_ref().map(|s| s.value(1.0)), Some(0.0));
    assert!(boxed.box_control.is_none());
    // A blend runs dynamically to the end of its ramp, with the dynamic keys and a servo's gain.
    let blend = build(&text(&format!(
        "{BLEND}[walls.z_max]\nmotion = \"servo\"\npressure = 2e7\ngain = 1e-10\nmax_speed = 1e-3\n\
         [numerics]\nmodel = \"quasi-static\"\nmass_scaling = 1e5\nsafety_factor = 0.25\n"
    )))
    .unwrap();
    let Model::QuasiStatic(q) = &blend.model else {
        panic!()
    };
    assert!((q.from - 3e-4).abs() < 1e-18, "{}", q.from);
    assert_eq!(blend.mass_scaling, 1e5);
    // A temperature ramp ends where the temperature reaches start + width.
    let ramp = BLEND.replace(
        "start = 2e-4\nwidth = 1e-4",
        "ramp = \"temperature\"\nstart = 1000.0\nwidth = 200.0",
    );
    let heated = text(&format!("{ramp}[numerics]\nmodel = \"quasi-static\"\n")).replace(
        "temperature = 1673.0",
        "temperature = [[0.0, 300.0], [1e-3, 1500.0]]",
    );
    let Model::QuasiStatic(q) = build(&heated).unwrap().model else {
        panic!()
    };
    assert!((q.from - 0.75e-3).abs() < 1e-15, "{}", q.from);
    assert_eq!(build(&text(SINTERING)).unwrap().model, Model::Dynamic);
}

#[test]
fn bad_numerics_keys_name_key_value_and_range() {
    let qs = |keys: &str| {
        text(&format!(
            "{SINTERING}[numerics]\nmodel = \"quasi-static\"\n{keys}"
        ))
    };
    let cases: &[(&str, &str)] = &[
        (
            "tolerance = 0.5",
            "[numerics] tolerance = 0.5 is out of range: expected a value in (0, 0.1]",
        ),
        (
            "tolerance = -1e-4",
            "[numerics] tolerance = -0.0001 is out of range",
        ),
        (
            "newton_tolerance = 0.1",
            "[numerics] newton_tolerance = 0.1 is out of range: expected a value in (0, 1e-3]",
        ),
        (
            "max_newton_iterations = 0",
            "[numerics] max_newton_iterations = 0 is out of range: expected an integer >= 1",
        ),
        (
            "linear_tolerance = 0.0",
            "[numerics] linear_tolerance = 0 is out of range",
        ),
        (
            "max_linear_iterations = 0",
            "[numerics] max_linear_iterations = 0 is out of range",
        ),
        (
            "drag_ratio = 0.1",
            "[numerics] drag_ratio = 0.1 is out of range: expected a value in (0, 1e-3]",
        ),
        (
            "smallest_overlap = 0.5",
            "[numerics] smallest_overlap = 0.5 is out of range: expected a value in [0, 1e-2]",
        ),
        (
            "initial_step = 1.0",
            "[numerics] initial_step = 1 is out of range: expected a value in (0, end_time = 0.001] s",
        ),
        ("max_step = 0.0", "[numerics] max_step = 0 is out of range"),
        (
            "initial_step = 1e-4\nmax_step = 1e-5",
            "[numerics] initial_step = 0.0001 is out of range: expected a value <= max_step = 0.00001 s",
        ),
        (
            "mass_scaling = 1e5",
            "[numerics] mass_scaling is not used with model = \"quasi-static\" from the start",
        ),
        (
            "safety_factor = 0.5",
            "[numerics] safety_factor is not used with model = \"quasi-static\"",
        ),
        (
            "integrator = \"velocity-verlet\"",
            "[numerics] integrator is not used",
        ),
        ("time_step = 1e-7", "[numerics] time_step is not used"),
        (
            "energy_drift_limit = 0.5",
            "[numerics] energy_drift_limit is not used",
        ),
        (
            "model = \"implicit\"",
            "unknown variant `implicit`, expected `dynamic` or `quasi-static`",
        ),
    ];
    for (keys, expected) in cases {
        let t = if keys.starts_with("model") {
            text(&format!("{SINTERING}[numerics]\n{keys}"))
        } else {
            qs(keys)
        };
        assert_error(&t, expected);
    }
    // Quasi-static keys under the dynamic model.
    assert_error(
        &text(&format!("{SINTERING}[numerics]\ntolerance = 1e-5\n")),
        "[numerics] tolerance is not used with model = \"dynamic\": remove it",
    );
    // A servo's gain and a box's gain have no use in a quasi-static scene from the start.
    assert_error(
        &text(&format!(
            "{SINTERING}[walls.z_max]\nmotion = \"servo\"\npressure = 2e7\ngain = 1e-10\n[numerics]\nmodel = \"quasi-static\"\n"
        )),
        "[walls.z_max] gain is not used with motion = \"servo\" under [numerics] model = \"quasi-static\"",
    );
    assert_error(
        &text(&format!(
            "{SINTERING}[walls.z_max]\nmotion = \"servo\"\npressure = 2e7\nmax_speed = 1e-3\n[numerics]\nmodel = \"quasi-static\"\n"
        )),
        "[walls.z_max] max_speed is not used",
    );
    let periodic = |extra: &str| {
        qs("").replace(
            "periodic = [true, true, false]",
            &format!("periodic = [true, true, true]\nstress = 0.0\n{extra}"),
        )
    };
    assert_error(
        &periodic("gain = 1e-5"),
        "[box] gain is not used with [numerics] model = \"quasi-static\"",
    );
    assert_error(
        &periodic("max_strain_per_step = 1e-5"),
        "[box] max_strain_per_step is not used",
    );
    // The dynamic model still needs the servo's gain.
    assert_error(
        &text(&format!(
            "{SINTERING}[walls.z_max]\nmotion = \"servo\"\npressure = 2e7\n"
        )),
        "[walls.z_max] gain is missing",
    );
    // The quasi-static solver writes checkpoints as the dynamic one does.
    let every = build(&text(&format!(
        "{SINTERING}[numerics]\nmodel = \"quasi-static\"\n[output]\ncheckpoint_interval = 1e-4\n"
    )))
    .unwrap();
    assert_eq!(every.checkpoint_interval, 1e-4);
    // A blend whose ramp does not end before end_time.
    assert_error(
        &text(&BLEND.replace("start = 2e-4", "start = 2e-3"))
            .replace("[process]", "[numerics]\nmodel = \"quasi-static\"\n[process]"),
        "[numerics] model = \"quasi-static\" takes over from a blend law at the end of its ramp, which is at t = 0.0021 s, not before end_time = 0.001 s",
    );
    // Every error here is a SpecError naming its table.
    let spec: SceneSpec = toml::from_str(&qs("tolerance = 0.5")).unwrap();
    let e: SpecError = spec.build("s").unwrap_err();
    assert_eq!((e.table(), e.key()), ("numerics", Some("tolerance")));
}

#[test]
fn the_shipped_die_compaction_runs_bit_for_bit_as_with_the_scene_law_on_its_walls() {
    let file = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/scenes/die_compaction.toml");
    let spec: SceneSpec = toml::from_str(&std::fs::read_to_string(file).unwrap()).unwrap();
    let scene = spec.build("die_compaction").unwrap();
    let (Law::KelvinVoigt(law), WallLaw::KelvinVoigt(wall_law)) = (&scene.law, &scene.wall_law) else {
        panic!("{:?}", scene.wall_law)
    };
    let packing = scene.packing.generate().unwrap();
    let parts = || {
        let p = scene
            .packing
            .particles(&packing, scene.density, scene.mass_scaling)
            .unwrap();
        let walls = scene
            .walls
            .iter()
            .map(|(f, m)| packing.face_wall(*f, m.clone()).unwrap())
            .collect::<Vec<_>>();
        (p, packing.domain().unwrap(), walls)
    };
    let (p, d, w) = parts();
    let mut before = Solver::new(*law, p, d, w, scene.solver_params()).unwrap();
    let (p, d, w) = parts();
    let mut now = Solver::with_wall_law(*law, *wall_law, p, d, w, scene.solver_params()).unwrap();
    for _ in 0..300 {
        before.step().unwrap();
        now.step().unwrap();
    }
    assert!(
        before.walls().iter().any(|w| w.force() != DVec3::ZERO),
        "no wall contact yet"
    );
    assert_eq!(before.particles(), now.particles());
    assert_eq!(before.walls(), now.walls());
    assert_eq!(before.energy(), now.energy());
}
