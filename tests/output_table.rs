//! The outputs of `solver::output` byte for byte: the CSV series (header, column order, number
//! formatting) and the VTU snapshots are compared with files written by the writers before
//! they were driven by one column table (`tests/golden/`, captured from that code, not written
//! by hand); the unit table is checked against the columns it labels, and the column list of
//! `docs/scenes.md` against the table.

use glam::DVec3;
use sinterdem::material::{Damping, Stiffness};
use sinterdem::neighbour::Domain;
use sinterdem::schedule::Schedule;
use sinterdem::solver::output::{
    Frame, NETWORK_SERIES, NetworkRecord, SERIES, SeriesRecord, SeriesWriter, WALL_SERIES, WallRecord,
    column_unit, columns, network_columns, write_vtu, write_vtu_frame,
};
use sinterdem::solver::{Particles, Solver, SolverParams, TimeStep, Wall, WallMotion};
use sinterdem::{KelvinVoigt, KelvinVoigtParams};

/// A record with awkward values for every format: negative, zero, subnormal-near, huge, NaN,
/// infinities, -0, and values that round at the last printed digit.
fn record(k: f64) -> SeriesRecord {
    SeriesRecord {
        time: 1.234_567_890_123_456e-3 * k,
        step: 42 + k as u64,
        dt: 2.5e-7 / k,
        kinetic_energy: -1.0 / 3.0 * k,
        elastic_energy: 0.0,
        potential_energy: -9.81e-300 * k,
        dissipated_energy: 1e300 * k,
        wall_work: f64::NAN,
        coordination: 5.123_456_5 * k,
        relative_density: 0.987_654_321_5 / k,
        mean_neck_radius: 1.5e-5 * k,
        mean_overlap: f64::INFINITY,
        temperature: 1_673.000_000_5 * k,
        mean_stress: -2.0e6 * k,
        walls: vec![
            WallRecord {
                force: 3.0 * k,
                pressure: -4.5e6 / k,
                position: 1.0 / 7.0 * k,
            },
            WallRecord {
                force: f64::NEG_INFINITY,
                pressure: 0.0,
                position: -0.0,
            },
        ],
    }
}

/// Three particles (two touching), a fixed floor, a punch moving down and an oblique wall in
/// a box periodic in x and y, under gravity; linear undamped Kelvin-Voigt.
fn run() -> Solver<KelvinVoigt> {
    let r = 1e-3;
    let x = vec![
        DVec3::new(0.0, 0.0, r * 0.999),
        DVec3::new(0.3 * r, 0.2 * r, 2.9 * r),
        DVec3::new(2.5 * r, 0.0, r),
    ];
    let v = vec![
        DVec3::new(0.01, 0.0, -0.02),
        DVec3::new(0.0, 0.0, -0.05),
        DVec3::ZERO,
    ];
    let particles = Particles::new(x, v, vec![r; 3], 2500.0, 1.0).unwrap();
    let mut params = SolverParams::default();
    params.time_step = TimeStep::Fixed(1e-6);
    params.skin = 1e-4;
    params.gravity = DVec3::new(0.0, 0.0, -9.81);
    params.temperature = Schedule::temperature(293.0).unwrap();
    let law = KelvinVoigt::new(KelvinVoigtParams {
        stiffness: Stiffness::Constant(1e4),
        damping: Damping::Ratio(0.0),
        no_tension: true,
    })
    .unwrap();
    let side = 10.0 * r;
    let domain = Domain::new(
        DVec3::new(-side / 2.0, -side / 2.0, 0.0),
        DVec3::new(side / 2.0, side / 2.0, 1.0),
        [true, true, false],
    )
    .unwrap();
    let walls = vec![
        Wall::new(DVec3::ZERO, DVec3::Z, WallMotion::Fixed, side * side).unwrap(),
        Wall::new(
            DVec3::new(0.0, 0.0, 4.0 * r),
            -DVec3::Z,
            WallMotion::Velocity(0.1),
            side * side,
        )
        .unwrap(),
        Wall::new(
            DVec3::new(4.8 * r, 0.0, 0.0),
            DVec3::new(-1.0, 0.0, -1.0).normalize(),
            WallMotion::Fixed,
            1e-5,
        )
        .unwrap(),
    ];
    Solver::new(law, particles, domain, walls, params).unwrap()
}

/// Compares `got` with the golden file `name` (in `tests/golden/`), line by line first for a
/// readable failure. After a change meant to alter an output, `SINTERDEM_BLESS=1 cargo test
/// --test output_table` rewrites the files instead (review the diff before committing it).
#[track_caller]
fn same(got: &[u8], name: &str, golden: &str) {
    let got = String::from_utf8(got.to_vec()).unwrap();
    if std::env::var_os("SINTERDEM_BLESS").is_some() {
        let path = format!("{}/tests/golden/{name}", env!("CARGO_MANIFEST_DIR"));
        std::fs::write(path, &got).unwrap();
        return;
    }
    for (k, (g, w)) in got.lines().zip(golden.lines()).enumerate() {
        assert_eq!(g, w, "line {}", k + 1);
    }
    assert_eq!(got, golden);
}

#[test]
fn series_rows_are_formatted_as_before() {
    let mut w = SeriesWriter::with_wall_names(Vec::new(), &["punch", "die"]).unwrap();
    for k in [1.0, 3.0, 0.1] {
        w.write(&record(k)).unwrap();
    }
    same(
        &w.into_inner(),
        "series_records.csv",
        include_str!("golden/series_records.csv"),
    );
}

#[test]
fn a_solver_run_writes_the_same_series_and_snapshot_as_before() {
    let mut solver = run();
    let mut series = SeriesWriter::new(Vec::new(), &solver).unwrap();
    series.record(&solver).unwrap();
    for k in 0..200 {
        solver.step().unwrap();
        if k % 40 == 39 {
            series.record(&solver).unwrap();
        }
    }
    assert!(
        solver.stats().contacts > 0,
        "the run must have a particle contact"
    );
    same(
        &series.into_inner(),
        "series_run.csv",
        include_str!("golden/series_run.csv"),
    );
    let mut vtu = Vec::new();
    write_vtu(&mut vtu, &solver).unwrap();
    same(&vtu, "run.vtu", include_str!("golden/run.vtu"));
}

#[test]
fn a_frame_with_optional_arrays_left_out_is_written_as_before() {
    let pos: Vec<DVec3> = (0..9)
        .map(|k| DVec3::new(1.0, -2.5e-3, 1e-20) * k as f64 + DVec3::new(0.1, 0.2, 0.3))
        .collect();
    let frame = Frame {
        time: 0.5,
        positions: &pos,
        radii: &[1e-3, 2e-3, 3e-3, 4e-3, 5e-3, 6e-3, 7e-3, 8e-3, 9e-3],
        velocities: &pos,
        forces: &[],
        coordination: &[3, 0, 1, 2, 3, 4, 5, 6, 7],
        neck_radius: &[],
        id: &[8, 7, 6, 5, 4, 3, 2, 1, 0],
    };
    let mut vtu = Vec::new();
    write_vtu_frame(&mut vtu, &frame).unwrap();
    same(&vtu, "frame.vtu", include_str!("golden/frame.vtu"));
}

#[test]
fn column_names_and_values_as_before() {
    let names = columns(&["a", "b_c"]);
    let golden = "time step dt kinetic_energy elastic_energy potential_energy dissipated_energy \
                  wall_work coordination relative_density mean_neck_radius mean_overlap \
                  temperature mean_stress a_force a_pressure a_position b_c_force b_c_pressure \
                  b_c_position";
    assert_eq!(names.join(" "), golden);
    let r = record(3.0);
    let walls = ["a".to_owned(), "b_c".to_owned()];
    assert_eq!(r.value("step", &walls), Some(45.0));
    assert_eq!(r.value("mean_stress", &walls), Some(-6e6));
    assert_eq!(r.value("a_pressure", &walls), Some(-1.5e6));
    assert_eq!(r.value("b_c_force", &walls), Some(f64::NEG_INFINITY));
    assert_eq!(r.value("c_force", &walls), None);
    assert_eq!(r.value("a_stress", &walls), None);
}

#[test]
fn every_column_has_its_si_unit() {
    let expected = [
        ("time", "s"),
        ("step", ""),
        ("dt", "s"),
        ("kinetic_energy", "J"),
        ("elastic_energy", "J"),
        ("potential_energy", "J"),
        ("dissipated_energy", "J"),
        ("wall_work", "J"),
        ("coordination", ""),
        ("relative_density", ""),
        ("mean_neck_radius", "m"),
        ("mean_overlap", "m"),
        ("temperature", "K"),
        ("mean_stress", "Pa"),
        ("punch_force", "N"),
        ("punch_pressure", "Pa"),
        ("punch_position", "m"),
    ];
    let walls = ["punch"];
    let names = columns(&walls);
    assert_eq!(names.len(), expected.len());
    for ((name, u), column) in expected.iter().zip(&names) {
        assert_eq!(name, column);
        assert_eq!(column_unit(name, &walls), Some(*u), "{name}");
    }
    assert_eq!(
        column_unit("die_force", &walls),
        None,
        "not a wall of this series"
    );
    assert_eq!(column_unit("velocity", &walls), None);
}

/// The column table of `docs/scenes.md` ("The series columns") lists the same columns with the
/// same units, in order, as [`SERIES`] and [`WALL_SERIES`].
#[test]
fn the_documented_columns_are_the_table() {
    let doc = include_str!("../docs/scenes.md");
    let section = doc
        .split("## The series columns")
        .nth(1)
        .expect("docs/scenes.md has a section 'The series columns'");
    let rows: Vec<(String, String)> = section
        .lines()
        .skip_while(|l| !l.starts_with('|'))
        .take_while(|l| l.starts_with('|'))
        .skip(2) // header and rule
        .map(|l| {
            let cells: Vec<&str> = l.split('|').map(str::trim).collect();
            (cells[1].trim_matches('`').to_owned(), cells[2].to_owned())
        })
        .collect();
    let table: Vec<(String, String)> = SERIES
        .iter()
        .map(|c| (c.name.to_owned(), c.unit.to_owned()))
        .chain(
            WALL_SERIES
                .iter()
                .map(|c| (format!("<face>_{}", c.name), c.unit.to_owned())),
        )
        .collect();
    assert_eq!(rows, table);
}

/// The quasi-static columns' table of `docs/scenes.md` (the second table of "The series
/// columns") lists the same columns with the same units, in order, as [`NETWORK_SERIES`].
#[test]
fn the_documented_quasi_static_columns_are_the_table() {
    let doc = include_str!("../docs/scenes.md");
    let section = doc
        .split("## The series columns")
        .nth(1)
        .expect("docs/scenes.md has a section 'The series columns'");
    let after_first = section
        .lines()
        .skip_while(|l| !l.starts_with('|'))
        .skip_while(|l| l.starts_with('|'))
        .collect::<Vec<_>>();
    let rows: Vec<(String, String)> = after_first
        .into_iter()
        .skip_while(|l| !l.starts_with('|'))
        .take_while(|l| l.starts_with('|'))
        .skip(2)
        .map(|l| {
            let cells: Vec<&str> = l.split('|').map(str::trim).collect();
            (cells[1].trim_matches('`').to_owned(), cells[2].to_owned())
        })
        .collect();
    let table: Vec<(String, String)> = NETWORK_SERIES
        .iter()
        .map(|c| (c.name.to_owned(), c.unit.to_owned()))
        .collect();
    assert_eq!(rows, table);
}

/// A series with the quasi-static columns: the dynamic columns exactly as in a dynamic series
/// (the golden rows), then `residual,newton_iterations,linear_iterations`; a dynamic row
/// leaves those cells empty; a plain series refuses a quasi-static row.
#[test]
fn the_quasi_static_columns_follow_the_dynamic_ones_unchanged() {
    let walls = ["punch", "die"];
    let mut w = SeriesWriter::with_network_columns(Vec::new(), &walls).unwrap();
    assert!(w.has_network_columns());
    let steps = [
        NetworkRecord {
            residual: 1.234_56e-11,
            newton_iterations: 14,
            linear_iterations: 61,
        },
        NetworkRecord::default(),
    ];
    w.write_network(&record(1.0), &steps[0]).unwrap();
    w.write(&record(3.0)).unwrap();
    w.write_network(&record(0.1), &steps[1]).unwrap();
    let csv = String::from_utf8(w.into_inner()).unwrap();
    let golden = include_str!("golden/series_records.csv");
    let tails = [",1.235e-11,14,61", ",,,", ",0.000e0,0,0"];
    let mut lines = csv.lines();
    assert_eq!(
        lines.next().unwrap(),
        format!(
            "{},residual,newton_iterations,linear_iterations",
            golden.lines().next().unwrap()
        )
    );
    for ((got, want), tail) in lines.zip(golden.lines().skip(1)).zip(tails) {
        assert_eq!(got, format!("{want}{tail}"));
    }
    assert_eq!(
        network_columns(&walls),
        [
            columns(&walls),
            vec![
                "residual".into(),
                "newton_iterations".into(),
                "linear_iterations".into()
            ]
        ]
        .concat()
    );
    for c in &NETWORK_SERIES {
        assert_eq!(column_unit(c.name, &walls), Some(""));
    }
    assert_eq!(steps[0].value("newton_iterations"), Some(14.0));
    assert_eq!(steps[0].value("linear_iterations"), Some(61.0));
    assert_eq!(steps[0].value("residual"), Some(1.234_56e-11));
    assert_eq!(steps[0].value("time"), None);
    assert_eq!(record(1.0).value("residual", &["punch".into()]), None);
    let mut plain = SeriesWriter::with_wall_names(Vec::new(), &walls).unwrap();
    let err = plain.write_network(&record(1.0), &steps[0]).unwrap_err();
    assert_eq!(err.kind(), std::io::ErrorKind::InvalidInput);
    assert!(err.to_string().contains("with_network_columns"), "{err}");
}
