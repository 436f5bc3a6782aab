//! The schema in the library (`sinterdem::spec`): every law kind builds the law its keys
//! describe, the visitor hands it to generic code unchanged, errors name the key path, value
//! and range, and the defaults are the library's.

#![cfg(feature = "serde")]

use glam::DVec3;
use sinterdem::material::{Damping, KelvinVoigtParams, MaxwellParams, NeckLaw, SinteringParams, Stiffness};
use sinterdem::pair::{DynamicOptions, QuasiStaticOptions};
use sinterdem::solver::{Solver, SolverParams, TimeStep};
use sinterdem::spec::{
    KelvinVoigtTable, Law, LawKind, LawSpec, LawVisitor, NumericsTable, PairSpec, SceneSpec, SinteringTable,
    SpecError,
};
use sinterdem::{
    Blend, ContactForce, ContactModel, KelvinVoigt, Kinematics, Maxwell, MaxwellScheme, Ramp, Sintering, Step,
};

/// A scene around the `[law]` tables `law`: 30 spheres between two walls in z.
fn scene_text(law: &str) -> String {
    format!(
        "[packing]\ncount = 30\nradius = 1e-5\nfraction = 0.4\nseed = 3\n[box]\nperiodic = [true, true, false]\n\
         {law}\n[process]\nend_time = 1e-3\ntemperature = 1673.0\n"
    )
}

/// The law of the `[law]` tables `text` (a whole TOML document of them).
fn law_of(text: &str) -> Result<Law, String> {
    #[derive(serde::Deserialize)]
    #[serde(deny_unknown_fields)]
    struct File {
        law: LawSpec,
    }
    let file: File = toml::from_str(text).map_err(|e| format!("law.toml: {e}"))?;
    file.law.build().map_err(|e| format!("law.toml: {e}"))
}

fn law_error(text: &str) -> String {
    match law_of(text) {
        Ok(law) => panic!("accepted as {}:\n{text}", law.name()),
        Err(e) => e,
    }
}

// ---------------------------------------------------------------------------------------------
// The visitor.

/// Radius (m) and mass (kg) of the two spheres of [`history`].
const R: f64 = 1e-5;
const M: f64 = 2.47e-11;

/// Forces along a loading and unloading path at 1673 K through t = 0.5 s, whatever the law:
/// generic code of the kind a solver is.
fn history<L: ContactModel>(law: &L) -> Vec<ContactForce> {
    let mut law = law.clone();
    let mut state = L::State::default();
    let dt = 1e-3;
    (1..=500)
        .map(|n| {
            let t = n as f64 * dt;
            // Up to 50 nm by 0.25 s, back to 10 nm at 0.5 s.
            let (u, v) = if t <= 0.25 {
                (2e-7 * t, 2e-7)
            } else {
                (5e-8 - 1.6e-7 * (t - 0.25), -1.6e-7)
            };
            let step = Step::new(dt, t, 1673.0).unwrap();
            law.prepare(&step);
            law.evaluate(&Kinematics::new(u, v, R, R, M, M), &mut state, &step)
        })
        .collect()
}

struct History;

impl LawVisitor for History {
    type Output = (&'static str, Vec<ContactForce>);
    fn visit<L: ContactModel>(self, law: L) -> Self::Output {
        (law.name(), history(&law))
    }
}

const LAWS: &str = r#"
[law.kelvin_voigt]
stiffness = 2e4
damping_ratio = 0.3

[law.sintering]
stiffness = 3e4
elastic_damping_ratio = 0.2
scheme = "trapezoidal"
surface_energy = 1.5
dihedral_angle = 120.0
atomic_volume = 1.1e-29
boundary_diffusion = 5e-15
activation_energy = 1.8e5
time_scale = 1e10
neck_law = "geometric"
sintering_radius = "smaller"
"#;

fn kelvin_voigt() -> KelvinVoigt {
    KelvinVoigt::new(KelvinVoigtParams {
        stiffness: Stiffness::Constant(2e4),
        damping: Damping::Ratio(0.3),
        no_tension: true,
    })
    .unwrap()
}

fn sintering() -> Sintering {
    Sintering::new(SinteringParams {
        stiffness: Stiffness::Constant(3e4),
        scheme: MaxwellScheme::Trapezoidal,
        elastic_damping: Damping::Ratio(0.2),
        surface_energy: 1.5,
        dihedral_angle: 120.0,
        sintering_radius: sinterdem::material::SinteringRadius::Smaller,
        neck_law: NeckLaw::Geometric,
        atomic_volume: 1.1e-29,
        boundary_diffusion: 5e-15,
        activation_energy: 1.8e5,
        time_scale: 1e10,
    })
    .unwrap()
}

#[test]
fn every_kind_builds_its_law_and_the_visitor_runs_it_unchanged() {
    let maxwell = Maxwell::new(MaxwellParams {
        stiffness: Stiffness::Constant(5e3),
        viscosity: 40.0,
        scheme: MaxwellScheme::BackwardEuler,
        elastic_damping: Damping::Ratio(0.1),
    })
    .unwrap();
    let blend = Blend::new(
        kelvin_voigt(),
        sintering(),
        Ramp::Time {
            start: 0.1,
            duration: 0.2,
        },
    )
    .unwrap();
    let cases = [
        (
            format!(
                "[law]\nkind = \"kelvin-voigt\"\n{}",
                &LAWS[..LAWS.find("[law.sintering]").unwrap()]
            ),
            "kelvin-voigt",
            history(&kelvin_voigt()),
        ),
        (
            "[law]\nkind = \"maxwell\"\n[law.maxwell]\nstiffness = 5e3\nviscosity = 40.0\n\
             scheme = \"backward-euler\"\nelastic_damping_ratio = 0.1\n"
                .to_owned(),
            "maxwell",
            history(&maxwell),
        ),
        (
            format!(
                "[law]\nkind = \"sintering\"\n{}",
                &LAWS[LAWS.find("[law.sintering]").unwrap()..]
            ),
            "sintering",
            history(&sintering()),
        ),
        (
            format!("[law]\nkind = \"blend\"\n{LAWS}\n[law.blend]\nstart = 0.1\nwidth = 0.2\n"),
            "blend",
            history(&blend),
        ),
    ];
    for (text, name, direct) in cases {
        let law = law_of(&text).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(law.name(), name);
        let (visited_name, visited) = law.visit(History);
        assert_eq!(visited_name, name);
        // Bit for bit: the same parameters, the same monomorphised code.
        assert_eq!(visited, direct, "{name}");
        assert!(visited.iter().any(|f| f.total != 0.0), "{name}: a force at all");
    }
    // The laws differ from each other, so the comparison above could fail.
    let kv = law_of(&format!(
        "[law]\nkind = \"kelvin-voigt\"\n{}",
        &LAWS[..LAWS.find("[law.sintering]").unwrap()]
    ));
    assert_ne!(kv.unwrap().visit(History).1, history(&sintering()));
}

/// Runs a scene's solver for 40 steps and returns the positions, by the particles' ids.
struct Run<'a> {
    scene: &'a sinterdem::spec::Scene,
}

impl LawVisitor for Run<'_> {
    type Output = Vec<DVec3>;
    fn visit<L: ContactModel>(self, law: L) -> Vec<DVec3> {
        run(self.scene, law)
    }
}

fn run<L: ContactModel>(scene: &sinterdem::spec::Scene, law: L) -> Vec<DVec3> {
    let packing = scene.packing.generate().unwrap();
    let walls = scene
        .walls
        .iter()
        .map(|(face, motion)| packing.face_wall(*face, motion.clone()).unwrap())
        .collect();
    let particles = packing.particles(scene.density, scene.mass_scaling).unwrap();
    let mut solver = Solver::new(
        law,
        particles,
        packing.domain().unwrap(),
        walls,
        scene.solver_params(),
    )
    .unwrap();
    for _ in 0..40 {
        solver.step().unwrap();
    }
    let p = solver.particles();
    let mut by_id: Vec<(u32, DVec3)> = p.id.iter().copied().zip(p.position.iter().copied()).collect();
    by_id.sort_by_key(|(id, _)| *id);
    by_id.into_iter().map(|(_, x)| x).collect()
}

#[test]
fn a_scene_runs_the_same_through_the_visitor_as_with_the_law_itself() {
    let text = scene_text(&format!(
        "[law]\nkind = \"blend\"\n{LAWS}\n[law.blend]\nstart = 0.0\nwidth = 1e-6\n\
         [walls.z_max]\nmotion = \"velocity\"\nspeed = 0.5\n"
    ));
    let scene = toml::from_str::<SceneSpec>(&text)
        .unwrap()
        .build("visit")
        .unwrap();
    let blend = Blend::new(
        kelvin_voigt(),
        sintering(),
        Ramp::Time {
            start: 0.0,
            duration: 1e-6,
        },
    )
    .unwrap();
    assert_eq!(scene.law, Law::Blend(blend));
    let visited = scene.law.visit(Run { scene: &scene });
    assert_eq!(visited, run(&scene, blend));
    // The punch moved the spheres, so equal positions mean equal runs.
    let still = scene.packing.generate().unwrap();
    assert_ne!(visited, still.positions);
}

// ---------------------------------------------------------------------------------------------
// Errors.

#[test]
fn maxwell_kind_checks_its_table() {
    // A missing or bad key, a table the kind does not read, and a maxwell table with another
    // kind.
    for (text, expected) in [
        (
            "[law]\nkind = \"maxwell\"\n",
            "law.toml: [law.maxwell] viscosity is missing: it is required with kind = \"maxwell\"",
        ),
        (
            "[law]\nkind = \"maxwell\"\n[law.maxwell]\nviscosity = -1.0\n",
            "law.toml: [law.maxwell] viscosity = -1 is out of range: expected a value > 0 N s/m (infinity allowed)",
        ),
        (
            "[law]\nkind = \"maxwell\"\n[law.maxwell]\nviscosity = 1.0\nelastic_damping_ratio = -0.5\n",
            "law.toml: [law.maxwell] elastic_damping_ratio = -0.5 is out of range: expected a finite value >= 0",
        ),
        (
            "[law]\nkind = \"maxwell\"\n[law.maxwell]\nviscosity = 1.0\n[law.sintering]\n",
            "law.toml: [law.sintering] is not used with kind = \"maxwell\": remove it",
        ),
        (
            "[law]\nkind = \"blend\"\n[law.maxwell]\nviscosity = 1.0\n[law.blend]\nstart = 0.0\n",
            "law.toml: [law.maxwell] is not used with kind = \"blend\": remove it",
        ),
    ] {
        assert_eq!(law_error(text), expected, "{text}");
    }
    // A spring: infinite viscosity.
    let spring =
        law_of("[law]\nkind = \"maxwell\"\n[law.maxwell]\nviscosity = inf\nstiffness = 7e3\n").unwrap();
    let Law::Maxwell(m) = spring else {
        panic!("{}", spring.name())
    };
    assert_eq!(m.params().stiffness, Stiffness::Constant(7e3));
    assert_eq!(m.params().viscosity, f64::INFINITY);
}

#[test]
fn a_damping_rate_is_the_dashpot_per_unit_mass() {
    let params = |text: &str| match law_of(text).unwrap() {
        Law::KelvinVoigt(law) => law.params().damping,
        Law::Maxwell(law) => law.params().elastic_damping,
        Law::Sintering(law) => law.params().elastic_damping,
        Law::Blend(law) => law.second().params().elastic_damping,
    };
    let kv = "[law]\nkind = \"kelvin-voigt\"\n[law.kelvin_voigt]\n";
    assert_eq!(
        params(&format!("{kv}damping_rate = 2e4\n")),
        Damping::PerUnitMass(2e4)
    );
    assert_eq!(params(&format!("{kv}damping_ratio = 0.3\n")), Damping::Ratio(0.3));
    assert_eq!(
        params(kv),
        Damping::Ratio(sinterdem::material::DEFAULT_DAMPING_RATIO)
    );
    let maxwell = "[law]\nkind = \"maxwell\"\n[law.maxwell]\nviscosity = 1.0\n";
    assert_eq!(
        params(&format!("{maxwell}elastic_damping_rate = 50.0\n")),
        Damping::PerUnitMass(50.0)
    );
    assert_eq!(params(maxwell), Damping::Ratio(0.0));
    let sintering = "[law]\nkind = \"sintering\"\n[law.sintering]\n";
    assert_eq!(
        params(&format!("{sintering}elastic_damping_rate = 0.0\n")),
        Damping::PerUnitMass(0.0)
    );
    let blend = "[law]\nkind = \"blend\"\n[law.blend]\nstart = 0.0\n[law.sintering]\n";
    assert_eq!(
        params(&format!("{blend}elastic_damping_rate = 7.0\n")),
        Damping::PerUnitMass(7.0)
    );

    // c_n = m* gamma_n: the force of a contact at rest is k u, approaching adds m* gamma_n v.
    let Law::KelvinVoigt(law) = law_of(&format!("{kv}damping_rate = 2e4\n")).unwrap() else {
        unreachable!()
    };
    let kin = Kinematics::new(1e-6, 0.01, 1e-3, 1e-3, 2e-5, 2e-5);
    let step = Step::new(1e-6, 0.0, 293.0).unwrap();
    let f = law.evaluate(&kin, &mut (), &step);
    assert_eq!(f.damping_coefficient, 1e-5 * 2e4);
    assert!(
        (f.total - (1e4 * 1e-6 + 1e-5 * 2e4 * 0.01)).abs() < 1e-18,
        "{f:?}"
    );

    // Both keys, or a negative rate: named.
    for (text, message) in [
        (
            format!("{kv}damping_ratio = 0.3\ndamping_rate = 2e4\n"),
            "[law.kelvin_voigt] damping_ratio = 0.3 and damping_rate = 20000 are both given: give \
             one of them",
        ),
        (
            format!("{kv}damping_rate = -1.0\n"),
            "[law.kelvin_voigt] damping_rate = -1 is out of range: expected a finite value >= 0 1/s",
        ),
        (
            format!("{maxwell}elastic_damping_ratio = 0.1\nelastic_damping_rate = 5.0\n"),
            "[law.maxwell] elastic_damping_ratio = 0.1 and elastic_damping_rate = 5 are both \
             given: give one of them",
        ),
        (
            format!("{sintering}elastic_damping_rate = inf\n"),
            "[law.sintering] elastic_damping_rate = inf is out of range: expected a finite value \
             >= 0 1/s",
        ),
        (
            format!("{sintering}elastic_damping_ratio = 0.1\nelastic_damping_rate = 5.0\n"),
            "[law.sintering] elastic_damping_ratio = 0.1 and elastic_damping_rate = 5 are both \
             given: give one of them",
        ),
    ] {
        assert_eq!(law_error(&text), format!("law.toml: {message}"));
    }
}

#[test]
fn an_unknown_key_is_named_by_serde() {
    for (text, key) in [
        (
            "[law]\nkind = \"maxwell\"\n[law.maxwell]\nviscosity = 1.0\nrelaxation_time = 2.0\n",
            "relaxation_time",
        ),
        (
            "[law]\nkind = \"sintering\"\n[law.sintering]\nviscosity = 1.0\n",
            "viscosity",
        ),
        (
            "[law]\nkind = \"blend\"\n[law.blend]\nstart = 0.0\nduration = 1.0\n",
            "duration",
        ),
        ("[law]\nkind = \"sintering\"\n[law.hertz]\n", "hertz"),
    ] {
        let e = law_error(text);
        assert!(e.starts_with("law.toml: "), "{e}");
        assert!(e.contains(&format!("unknown field `{key}`")), "{key}: {e}");
    }
    let e = law_error("[law]\nkind = \"hertz\"\n");
    assert!(
        e.contains("unknown variant `hertz`") && e.contains("`maxwell`"),
        "{e}"
    );
    let e = toml::from_str::<PairSpec>("[contact]\nviscosity = 1.0\n")
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("unknown field `viscosity`") && e.contains("`surface_energy`"),
        "{e}"
    );
}

#[test]
fn a_bad_value_names_key_path_value_and_range() {
    // (tables, message after the file name), each message whole: key path, value, range.
    let cases = [
        (
            "[law]\nkind = \"sintering\"\n[law.sintering]\nstiffness = -1.0\n",
            "[law.sintering] stiffness = -1 is out of range: expected a finite value > 0 N/m",
        ),
        (
            "[law]\nkind = \"sintering\"\n[law.sintering]\nelastic_damping_ratio = -0.5\n",
            "[law.sintering] elastic_damping_ratio = -0.5 is out of range: expected a finite value >= 0",
        ),
        (
            "[law]\nkind = \"sintering\"\n[law.sintering]\ndihedral_angle = 200.0\n",
            "[law.sintering] dihedral_angle = 200 is out of range: expected a value in (0, 180] degrees",
        ),
        (
            "[law]\nkind = \"kelvin-voigt\"\n[law.kelvin_voigt]\ndamping_ratio = -0.1\n",
            "[law.kelvin_voigt] damping_ratio = -0.1 is out of range: expected a finite value >= 0",
        ),
        (
            "[law]\nkind = \"blend\"\n[law.blend]\nstart = 0.0\nwidth = -1.0\n",
            "[law.blend] width = -1 is out of range: expected a finite value >= 0",
        ),
        (
            "[law]\nkind = \"blend\"\n[law.blend]\nramp = \"temperature\"\nstart = 1273.0\nwidth = -5.0\n",
            "[law.blend] width = -5 is out of range: expected a finite value >= 0",
        ),
        (
            "[law]\nkind = \"blend\"\n[law.blend]\nstart = nan\n",
            "[law.blend] start = NaN is out of range: expected a finite value",
        ),
    ];
    for (text, message) in cases {
        assert_eq!(law_error(text), format!("law.toml: {message}"));
    }
    // The typed error carries the parts.
    let spec: SceneSpec = toml::from_str(&scene_text(
        "[law]\nkind = \"kelvin-voigt\"\n[law.kelvin_voigt]\nstiffness = 0.0\n",
    ))
    .unwrap();
    match spec.build("x").unwrap_err() {
        SpecError::OutOfRange {
            table,
            key,
            value,
            expected,
        } => {
            assert_eq!(
                (table.as_str(), key.as_str(), value.as_str()),
                ("law.kelvin_voigt", "stiffness", "0")
            );
            assert_eq!(expected, "a finite value > 0 N/m");
        }
        other => panic!("{other}"),
    }
    // The pair study's shared dashpot is its `damping_ratio`.
    let spec: PairSpec = toml::from_str("[contact]\ndamping_ratio = -2.0\n").unwrap();
    assert_eq!(
        spec.build().unwrap_err().to_string(),
        "[contact] damping_ratio = -2 is out of range: expected a finite value >= 0"
    );
}

// ---------------------------------------------------------------------------------------------
// Defaults.

#[test]
fn defaults_are_the_library_defaults() {
    assert_eq!(
        *KelvinVoigtTable::default().build().unwrap().params(),
        KelvinVoigtParams::default()
    );
    // The spec's elastic dashpot off is a zero ratio, the library's `Damping::None`.
    assert_eq!(
        *SinteringTable::default().build().unwrap().params(),
        SinteringParams {
            elastic_damping: Damping::Ratio(0.0),
            ..SinteringParams::default()
        }
    );
    // An empty table is its defaults, and a kind alone is `LawSpec::new`.
    for kind in [LawKind::KelvinVoigt, LawKind::Sintering] {
        let text = format!("[law]\nkind = \"{}\"\n", kind.name());
        assert_eq!(law_of(&text).unwrap(), LawSpec::new(kind).build().unwrap());
    }
    let empty: PairSpec = toml::from_str("").unwrap();
    assert_eq!(empty, PairSpec::default());
    let study = empty.build().unwrap();
    let (kv, sintering, _) = study.laws();
    let library = SinteringParams::default();
    let p = sintering.params();
    // The material of the pair study is the library's; the spring and dashpot its own.
    assert_eq!(
        *p,
        SinteringParams {
            stiffness: Stiffness::Constant(sinterdem::spec::PAIR_STIFFNESS),
            elastic_damping: KelvinVoigtParams::default().damping,
            ..library
        }
    );
    assert_eq!(kv.params().damping, KelvinVoigtParams::default().damping);
    assert_eq!(study.quasi_static_options(), QuasiStaticOptions::default());
    assert_eq!(study.dynamic_options(), DynamicOptions::default());
    // A scene's numerics default to the solver's.
    let solver = SolverParams::default();
    let TimeStep::Auto { safety, max } = solver.time_step else {
        panic!("the solver's default step is automatic")
    };
    assert_eq!(NumericsTable::default().safety_factor, None);
    let scene = toml::from_str::<SceneSpec>(&scene_text("[law]\nkind = \"sintering\"\n")).unwrap();
    let scene = scene.build("defaults").unwrap();
    assert_eq!(scene.integrator, solver.integrator);
    assert_eq!(scene.mass_scaling, 1.0);
    // The library's automatic step, its `max` bounded by the run and its output intervals.
    let cap = [scene.end_time, scene.series_interval, scene.snapshot_interval]
        .into_iter()
        .fold(max, f64::min);
    assert!(cap < max);
    assert_eq!(
        scene.solver_params().time_step,
        TimeStep::Auto { safety, max: cap }
    );
    assert_eq!(
        scene.law,
        Law::Sintering(SinteringTable::default().build().unwrap())
    );
}

#[test]
fn scene_specs_round_trip_through_toml() {
    for name in ["die_compaction", "hot_pressing", "free_sintering"] {
        let path =
            std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("examples/scenes/{name}.toml"));
        let spec: SceneSpec = toml::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
        let text = toml::to_string(&spec).unwrap();
        let again: SceneSpec = toml::from_str(&text).unwrap_or_else(|e| panic!("{name}: {e}\n{text}"));
        assert_eq!(again, spec, "{name}");
    }
}
