//! The library probed as a hostile but realistic user would (`docs/reliability.md`): each
//! probe is an input that once gave a wrong result, a misleading message, a hang or an abort,
//! and now gives a typed error naming the cause or a run that does what was asked.

use glam::DVec3;
use sinterdem::neighbour::Domain;
use sinterdem::solver::{
    DataError, FREE_FLIGHT_FRACTION, MAX_PARTICLES, Particles, Solver, SolverError, SolverParams, TimeStep,
    read_lammps_data, read_lammps_data_file,
};
#[cfg(feature = "serde")]
use sinterdem::spec::SceneSpec;
use sinterdem::stability::{Instability, Symptom};
use sinterdem::{KelvinVoigt, KelvinVoigtParams, Kinematics};

const R: f64 = 1e-4;

fn law() -> KelvinVoigt {
    KelvinVoigt::new(KelvinVoigtParams::default()).unwrap()
}

fn auto(max: f64, skin: f64) -> SolverParams {
    let mut p = SolverParams::default();
    p.time_step = TimeStep::Auto { safety: 0.5, max };
    p.skin = skin;
    p
}

fn periodic_box(side: f64) -> Domain {
    Domain::new(DVec3::ZERO, DVec3::splat(side), [true; 3]).unwrap()
}

fn spheres(x: &[DVec3], v: &[DVec3]) -> Particles {
    Particles::new(x.to_vec(), v.to_vec(), vec![R; x.len()], 2500.0, 1.0).unwrap()
}

// ------------------------------------------------------------------------------------------
// No step without a bound
// ------------------------------------------------------------------------------------------

#[test]
fn a_sparse_packing_without_contacts_steps_no_farther_than_the_free_flight_bound() {
    // Two spheres far apart, one moving at 1 m/s: no contact limits the step, which was the
    // automatic maximum of 1 s (a flight of a metre in a millimetre box).
    let x = [DVec3::splat(1e-3), DVec3::splat(3e-3)];
    let v = [DVec3::new(1.0, 0.0, 0.0), DVec3::ZERO];
    let skin = 2e-5;
    let mut solver = Solver::new(
        law(),
        spheres(&x, &v),
        periodic_box(4e-3),
        vec![],
        auto(1.0, skin),
    )
    .unwrap();
    let bound = FREE_FLIGHT_FRACTION * skin / 1.0;
    for _ in 0..10 {
        assert!(solver.dt() <= bound * (1.0 + 1e-12), "dt = {}", solver.dt());
        assert!(solver.dt() > 0.5 * bound);
        solver.step().unwrap();
    }
}

#[test]
fn a_falling_sphere_is_bounded_by_its_acceleration_from_rest() {
    let x = [DVec3::splat(2e-3)];
    let mut p = auto(1.0, 2e-5);
    p.gravity = DVec3::new(0.0, 0.0, -9.81);
    let domain = Domain::new(DVec3::ZERO, DVec3::splat(1.0), [false; 3]).unwrap();
    let solver = Solver::new(law(), spheres(&x, &[DVec3::ZERO]), domain, vec![], p).unwrap();
    // From rest: g dt^2 / 2 = L.
    let l = FREE_FLIGHT_FRACTION * 2e-5;
    let expected = (2.0 * l / 9.81).sqrt();
    assert!(
        (solver.dt() / expected - 1.0).abs() < 1e-9,
        "{} vs {expected}",
        solver.dt()
    );
}

#[test]
fn step_until_lands_on_the_end_time() {
    let x = [DVec3::splat(1e-3)];
    let mut solver = Solver::new(
        law(),
        spheres(&x, &[DVec3::ZERO]),
        periodic_box(2e-3),
        vec![],
        auto(1.0, 2e-5),
    )
    .unwrap();
    let end = 2.5e-3;
    let mut steps = 0;
    while solver.time() < end {
        assert!(solver.step_until(end).unwrap() > 0.0);
        steps += 1;
        assert!(steps < 10, "no progress");
    }
    assert_eq!(solver.time(), end);
    assert_eq!(solver.step_until(end).unwrap(), 0.0, "nothing past the end");
}

#[test]
#[cfg(feature = "serde")]
fn scene_intervals_that_would_take_too_many_steps_or_files_are_refused_with_the_figure() {
    let base = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/examples/scenes/die_compaction.toml"
    ))
    .unwrap();
    let cases = [
        (
            "[numerics]",
            "[numerics]\ntime_step = 1e-20",
            "time_step",
            "steps",
        ),
        (
            "series_interval = 1e-5",
            "series_interval = 1e-30",
            "series_interval",
            "rows",
        ),
        (
            "snapshot_interval = 2.5e-4",
            "snapshot_interval = 1e-12",
            "snapshot_interval",
            "snapshot files",
        ),
        (
            "[numerics]",
            "[numerics]\ntime_step = 1.0",
            "time_step",
            "overshoot",
        ),
        ("count = 500", "count = 1000000000", "count", "bytes"),
        (
            "seed = 1",
            "seed = 1\nmax_sweeps = 100000000",
            "max_sweeps",
            "sphere-sweeps",
        ),
    ];
    for (from, to, key, figure) in cases {
        let text = base.replacen(from, to, 1);
        assert_ne!(text, base, "{from}");
        let spec: SceneSpec = toml::from_str(&text).unwrap();
        let e = spec.build("probe").unwrap_err().to_string();
        assert!(e.contains(key) && e.contains(figure), "{key}: {e}");
    }
    // The automatic step of a scene never spans an output interval.
    let scene = toml::from_str::<SceneSpec>(&base)
        .unwrap()
        .build("probe")
        .unwrap();
    match scene.solver_params().time_step {
        TimeStep::Auto { max, .. } => assert!(max <= scene.series_interval),
        TimeStep::Fixed(_) => panic!("the shipped scene uses the automatic step"),
    }
}

// ------------------------------------------------------------------------------------------
// Errors that name the cause
// ------------------------------------------------------------------------------------------

#[test]
fn coincident_and_deeply_overlapping_spheres_are_an_input_error() {
    for d in [0.0, 0.5 * R] {
        let x = [DVec3::splat(1e-3), DVec3::splat(1e-3) + DVec3::X * d];
        let e = Solver::new(
            law(),
            spheres(&x, &[DVec3::ZERO; 2]),
            periodic_box(2e-3),
            vec![],
            auto(1.0, 2e-5),
        )
        .unwrap_err();
        assert!(matches!(e, SolverError::Overlapping { i: 0, j: 1, .. }), "{e}");
        assert!(!e.to_string().contains("time step"), "{e}");
    }
    // Through the periodic boundary as well.
    let x = [DVec3::new(1e-6, 1e-3, 1e-3), DVec3::new(2e-3 - 1e-6, 1e-3, 1e-3)];
    let e = Solver::new(
        law(),
        spheres(&x, &[DVec3::ZERO; 2]),
        periodic_box(2e-3),
        vec![],
        auto(1.0, 2e-5),
    )
    .unwrap_err();
    assert!(matches!(e, SolverError::Overlapping { .. }), "{e}");
    // A shallow overlap is a normal start.
    let x = [DVec3::splat(1e-3), DVec3::splat(1e-3) + DVec3::X * 1.9 * R];
    assert!(
        Solver::new(
            law(),
            spheres(&x, &[DVec3::ZERO; 2]),
            periodic_box(2e-3),
            vec![],
            auto(1.0, 2e-5)
        )
        .is_ok()
    );
}

#[test]
fn positions_outside_a_periodic_box_and_spheres_wider_than_it_are_refused() {
    let x = [DVec3::new(5e-3, 1e-3, 1e-3)];
    let e = Solver::new(
        law(),
        spheres(&x, &[DVec3::ZERO]),
        periodic_box(2e-3),
        vec![],
        auto(1.0, 2e-5),
    )
    .unwrap_err();
    assert!(
        matches!(
            e,
            SolverError::OutsideBox {
                particle: 0,
                axis: 0,
                ..
            }
        ),
        "{e}"
    );
    let x = [DVec3::splat(1e-4)];
    let e = Solver::new(
        law(),
        spheres(&x, &[DVec3::ZERO]),
        periodic_box(1.5e-4),
        vec![],
        auto(1.0, 2e-5),
    )
    .unwrap_err();
    assert!(matches!(e, SolverError::LargerThanBox { .. }), "{e}");
}

#[test]
fn a_non_finite_velocity_reaching_a_contact_is_reported_not_zero_force() {
    let x = [DVec3::splat(1e-3), DVec3::splat(1e-3) + DVec3::X * 1.9 * R];
    let mut p = SolverParams::default();
    p.time_step = TimeStep::Fixed(1e-9);
    p.skin = 2e-5;
    let mut solver = Solver::new(
        law(),
        spheres(&x, &[DVec3::ZERO; 2]),
        periodic_box(2e-3),
        vec![],
        p,
    )
    .unwrap();
    solver.particles_mut().velocity[0] = DVec3::new(0.0, f64::NAN, 0.0);
    let e = solver.step().unwrap_err();
    assert!(
        e.to_string().contains("non-finite") || e.to_string().contains("not finite"),
        "{e}"
    );
    let k = Kinematics::new(1e-9, f64::NAN, R, R, 1.0, 1.0);
    assert!(!k.is_finite());
    assert!(Kinematics::new(1e-9, 0.0, R, R, 1.0, 1.0).is_finite());
}

#[test]
fn a_stable_step_is_suggested_only_when_smaller_and_finite() {
    let at = |dt: f64, stable_dt: f64| Instability {
        contact: 3,
        wall: Some(1),
        law: "kelvin-voigt",
        time: 1e-3,
        dt,
        stable_dt,
        symptom: Symptom::Overlap,
    };
    let larger = at(8.5e-9, 3.96e-8);
    assert_eq!(larger.suggested_step(), None);
    assert!(
        !larger.to_string().contains("a stable time step for it is"),
        "{larger}"
    );
    assert!(larger.to_string().contains("check the inputs"), "{larger}");
    let infinite = at(8.5e-9, f64::INFINITY);
    assert!(!infinite.to_string().contains("is inf s"), "{infinite}");
    let smaller = at(1e-7, 3.96e-8);
    assert_eq!(smaller.suggested_step(), Some(3.96e-8));
    assert!(
        smaller
            .to_string()
            .contains("a stable time step for it is 3.960000e-8 s"),
        "{smaller}"
    );
}

// ------------------------------------------------------------------------------------------
// LAMMPS data files
// ------------------------------------------------------------------------------------------

const HEADER: &str = "probe\n\n2 atoms\n0 1 xlo xhi\n0 1 ylo yhi\n0 1 zlo zhi\n\nAtoms # sphere\n\n";
const ATOMS: &str = "1 1 0.2 1000 0.3 0.5 0.5\n2 1 0.2 1000 0.7 0.5 0.5\n";

fn data_error(text: &str) -> DataError {
    read_lammps_data(text.as_bytes()).expect_err(text)
}

#[test]
fn a_header_promising_more_atoms_than_fit_in_memory_is_refused_before_allocating() {
    let e = data_error(&format!(
        "{}{ATOMS}",
        HEADER.replace("2 atoms", "1000000000000 atoms")
    ));
    assert_eq!(e.line, 3);
    assert!(e.message.contains("bytes"), "{e}");
    let e = data_error(&HEADER.replace("2 atoms", &format!("{} atoms", MAX_PARTICLES + 1)));
    assert_eq!(e.line, 3, "{e}");
}

#[test]
fn every_data_file_error_names_a_line() {
    let cases = [
        (format!("{HEADER}{}", ATOMS.replace("0.3", "nan")), 10),
        (format!("{HEADER}{}", ATOMS.replace("0.3", "inf")), 10),
        (format!("{HEADER}{}", ATOMS.replace("1000", "-1")), 10),
        (format!("{HEADER}1 1 0.2 1000 0.3 0.5 0.5\n"), 8),
        (format!("{HEADER}{ATOMS}1 1 0.2 1000 0.3 0.5 0.5\n"), 12),
        (HEADER.replace("0 1 ylo", "1 0 ylo"), 5),
        (HEADER.replace("0 1 zlo zhi\n", ""), 7),
        ("probe\n\n2 atoms\n".to_owned(), 3),
        (format!("{HEADER}{ATOMS}\nAtoms\n\n{ATOMS}"), 13),
        (
            format!("{HEADER}1 1 0.2 1000 0.3 0.5 0.5 0.5 0 0\n{}", &ATOMS[25..]),
            10,
        ),
    ];
    for (text, line) in cases {
        let e = data_error(&text);
        assert_eq!(e.line, line, "{e}\n{text}");
    }
    assert_eq!(data_error("").line, 0);
}

#[test]
fn a_data_file_error_names_the_file() {
    let dir = std::env::temp_dir().join(format!("sinterdem-probes-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("bad.data");
    std::fs::write(&path, HEADER).unwrap();
    let e = read_lammps_data_file(&path).unwrap_err();
    assert!(
        e.to_string().contains("bad.data") && e.to_string().contains("line"),
        "{e}"
    );
    let e = read_lammps_data_file(&dir).unwrap_err();
    assert!(e.to_string().contains(dir.to_str().unwrap()), "{e}");
    let _ = std::fs::remove_dir_all(&dir);
}
