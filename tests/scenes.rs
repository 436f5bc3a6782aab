//! Scenes and the pieces they are made of: the scene files parse (`sinterdem::spec`) and
//! reject unknown keys, the packing generator reaches its fraction without overlaps above its
//! tolerance and is deterministic, and the observers write well-formed CSV and VTU.

#![cfg(feature = "serde")]

use glam::DVec3;
use sinterdem::neighbour::Domain;
use sinterdem::schedule::Schedule;
use sinterdem::solver::output::{SeriesWriter, write_pvd, write_vtu};
use sinterdem::solver::packing::{Face, Packing, PackingError, PackingSpec, SizeDistribution};
use sinterdem::solver::{Solver, SolverParams, TimeStep, WallMotion};
use sinterdem::spec::{Law, Scene, SceneSpec};
use sinterdem::{KelvinVoigt, KelvinVoigtParams};
use std::path::Path;

const SCENES: [&str; 3] = ["die_compaction", "hot_pressing", "free_sintering"];

fn scene_path(name: &str) -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("examples/scenes")
        .join(format!("{name}.toml"))
}

fn shipped(name: &str) -> String {
    std::fs::read_to_string(scene_path(name)).unwrap()
}

/// What a program reading scene `text` from `source` does: TOML, then the library's checks,
/// every message prefixed by the source.
fn parse(text: &str, source: &str, default_name: &str) -> Result<Scene, String> {
    let spec: SceneSpec = toml::from_str(text).map_err(|e| format!("{source}: {e}"))?;
    spec.build(default_name).map_err(|e| format!("{source}: {e}"))
}

/// [`parse`] of the file at `path`, named after it.
fn load(path: &Path) -> Result<Scene, String> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| format!("{}: cannot read the scene file: {e}", path.display()))?;
    let stem = path.file_stem().unwrap().to_string_lossy();
    parse(&text, &path.display().to_string(), &stem)
}

// ---------------------------------------------------------------------------------------------
// Scene files.

#[test]
fn shipped_scenes_parse_and_choose_their_laws() {
    for name in SCENES {
        let scene = load(&scene_path(name)).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(scene.name, name);
        assert!(scene.end_time > 0.0);
        let law = match (name, &scene.law) {
            ("die_compaction", Law::KelvinVoigt(_)) => "kelvin-voigt",
            ("hot_pressing" | "free_sintering", Law::Blend(_)) => "blend",
            (n, l) => panic!("{n}: unexpected law {}", l.name()),
        };
        assert_eq!(scene.law.name(), law);
        // The chart's columns are columns of the series.
        let columns = scene.columns();
        assert!(columns.contains(&scene.chart.x));
        assert!(scene.chart.y.iter().all(|c| columns.contains(c)));
    }
    let die = load(&scene_path("die_compaction")).unwrap();
    assert_eq!(die.walls.len(), 6);
    assert!(matches!(die.walls[5], (Face::ZMax, WallMotion::Velocity(v)) if v > 0.0));
    let hot = load(&scene_path("hot_pressing")).unwrap();
    assert_eq!(hot.wall_names(), ["z_min", "z_max"]);
    assert!(matches!(&hot.walls[1].1, WallMotion::Servo { pressure, .. } if pressure.value(1.0) == 20e6));
    // Free sintering: a fully periodic box, no walls, the box servo pressing at 1 MPa and
    // then released to 0 Pa.
    let free = load(&scene_path("free_sintering")).unwrap();
    assert!(free.walls.is_empty());
    assert_eq!(free.packing.periodic(), [true; 3]);
    let servo = free.box_control.as_ref().expect("a box servo");
    assert_eq!(servo.stress.value(0.0), 1e6);
    assert_eq!(servo.stress.value(1.0), 0.0);
    assert!(servo.gain > 0.0 && servo.max_strain_per_step > 0.0);
    assert!(hot.box_control.is_none() && die.box_control.is_none());
}

#[test]
fn box_servo_keys_are_checked() {
    let base = |b: &str| {
        format!(
            "[packing]\ncount = 10\nradius = 1e-5\nfraction = 0.3\n[box]\n{b}\n[law]\nkind = \"kelvin-voigt\"\n\
             [process]\nend_time = 1e-3\n"
        )
    };
    let ok = parse(&base("stress = 0.0\ngain = 1e-6"), "x.toml", "x").unwrap();
    let b = ok.box_control.unwrap();
    assert_eq!((b.gain, b.max_strain_per_step), (1e-6, 1e-5));
    let e = parse_err(&base("stress = 0.0"));
    assert!(e.contains("[box] gain is missing"), "{e}");
    let e = parse_err(&base("gain = 1e-6"));
    assert!(e.contains("[box] gain is not used"), "{e}");
    let e = parse_err(&base("stress = 0.0\ngain = -1.0"));
    assert!(e.contains("[box] gain = -1 is out of range"), "{e}");
    let e = parse_err(&base("stress = 0.0\ngain = 1e-6\nmax_strain_per_step = 0.5"));
    assert!(e.contains("max_strain_per_step = 0.5 is out of range"), "{e}");
    let e = parse_err(&base("stress = 0.0\ngain = 1e-6\nperiodic = [true, true, false]"));
    assert!(
        e.contains("[box] stress needs periodic = [true, true, true]"),
        "{e}"
    );
    let e = parse_err(&base("stress = [[0.0, 1.0], [0.0, 2.0]]\ngain = 1e-6"));
    assert!(e.contains("[box]"), "{e}");
}

#[test]
fn shipped_scenes_packings_generate() {
    for name in SCENES {
        let scene = load(&scene_path(name)).unwrap();
        let p = scene.packing.generate().unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(p.radii.len(), scene.packing.count());
        assert!((p.fraction() - scene.packing.spec().unwrap().fraction).abs() < 1e-12);
    }
}

fn parse_err(text: &str) -> String {
    parse(text, "test.toml", "test").unwrap_err()
}

#[test]
fn unknown_keys_are_rejected_by_name() {
    let base = shipped("hot_pressing");
    // A top-level key, a key in a section, a key in a wall and one in a law section.
    let cases = [
        (format!("bogus_top = 1\n{base}"), "bogus_top"),
        (base.replace("[packing]\n", "[packing]\ncolour = 3\n"), "colour"),
        (
            base.replace("[walls.z_max]\n", "[walls.z_max]\nfriction = 0.3\n"),
            "friction",
        ),
        (
            base.replace("[law.sintering]\n", "[law.sintering]\nviscosity = 1.0\n"),
            "viscosity",
        ),
        (
            base.replace("[numerics]\n", "[numerics]\ntimestep = 1e-6\n"),
            "timestep",
        ),
        (format!("{base}\n[walls.w_max]\nmotion = \"fixed\"\n"), "w_max"),
    ];
    for (text, key) in cases {
        let e = parse_err(&text);
        assert!(e.starts_with("test.toml: "), "{e}");
        assert!(e.contains(&format!("unknown field `{key}`")), "{key}: {e}");
    }
}

#[test]
fn out_of_range_values_name_file_key_value_and_range() {
    let base = shipped("die_compaction");
    let cases = [
        (
            base.replace("fraction = 0.55", "fraction = 0.8"),
            "[packing] fraction = 0.8",
            "(0, 0.7]",
        ),
        (
            base.replace("density = 5900.0", "density = -1.0"),
            "[material] density = -1",
            "> 0 kg/m^3",
        ),
        (
            base.replace("stiffness = 1e4", "stiffness = 0.0"),
            "[law.kelvin_voigt] stiffness = 0",
            "> 0 N/m",
        ),
        (
            base.replace("end_time = 2.5e-3", "end_time = 0.0"),
            "[process] end_time = 0",
            "> 0 s",
        ),
        (
            base.replace("safety_factor = 0.8", "safety_factor = 2.0"),
            "[numerics] safety_factor = 2",
            "(0, 1]",
        ),
        (
            base.replace("integrator = \"predicted-verlet\"", "integrator = \"rk4\""),
            "[numerics] integrator = \"rk4\"",
            "velocity-verlet",
        ),
        (
            base.replace("chart_x = \"relative_density\"", "chart_x = \"density\""),
            "[output] chart_x = \"density\"",
            "z_max_pressure",
        ),
        (
            base.replace("max_radius = 12e-6", "max_radius = 6e-6"),
            "[packing] max_radius = 0.000006",
            ">= min_radius",
        ),
    ];
    for (text, head, range) in cases {
        let e = parse_err(&text);
        assert!(e.starts_with(&format!("test.toml: {head}")), "{head}: {e}");
        assert!(e.contains("out of range") && e.contains(range), "{head}: {e}");
    }
}

#[test]
fn inconsistent_scenes_are_rejected() {
    let hot = shipped("hot_pressing");
    // A wall on a periodic axis.
    let e = parse_err(&format!("{hot}\n[walls.x_min]\nmotion = \"fixed\"\n"));
    assert!(e.contains("[walls.x_min] is on a periodic axis"), "{e}");
    // A servo without its gain, a key the motion does not use.
    let e = parse_err(&hot.replace("gain = 1e-10", ""));
    assert!(e.contains("[walls.z_max] gain is missing"), "{e}");
    let e = parse_err(&hot.replace("gain = 1e-10", "gain = 1e-10\nspeed = 1.0"));
    assert!(
        e.contains("[walls.z_max] speed is not used with motion = \"servo\""),
        "{e}"
    );
    // A blend without its ramp, a law section the kind does not use.
    let die = shipped("die_compaction");
    let e = parse_err(&die.replace("kind = \"kelvin-voigt\"", "kind = \"blend\""));
    assert!(
        e.contains("[law.blend] is missing: it is required with kind = \"blend\""),
        "{e}"
    );
    let e = parse_err(&format!("{die}\n[law.sintering]\ntime_scale = 10.0\n"));
    assert!(
        e.contains("[law.sintering] is not used with kind = \"kelvin-voigt\""),
        "{e}"
    );
    // Radii the size distribution does not use.
    let e = parse_err(&die.replace("min_radius = 8e-6", "min_radius = 8e-6\nradius = 1e-5"));
    assert!(
        e.contains("[packing] radius is not used with sizes = \"uniform\""),
        "{e}"
    );
    // A missing file.
    let e = load(Path::new("no/such/scene.toml")).unwrap_err();
    assert!(
        e.starts_with("no/such/scene.toml: cannot read the scene file"),
        "{e}"
    );
}

// ---------------------------------------------------------------------------------------------
// The packing generator.

/// The largest overlap of a packing over every pair (brute force, minimum image) and every
/// wall, relative to the smaller radius: independent of the generator's own check.
fn brute_max_overlap(p: &Packing) -> f64 {
    let domain = p.domain().unwrap();
    let n = p.radii.len();
    let mut worst = 0.0f64;
    for i in 0..n {
        for j in i + 1..n {
            let (d, _) = domain.minimum_image(p.positions[i], p.positions[j]).unwrap();
            let u = p.radii[i] + p.radii[j] - d.length();
            worst = worst.max(u / p.radii[i].min(p.radii[j]));
        }
        for axis in 0..3 {
            if !p.periodic[axis] {
                let x = p.positions[i][axis];
                let r = p.radii[i];
                worst = worst.max((p.lo[axis] + r - x) / r).max((x + r - p.hi[axis]) / r);
            } else {
                assert!((p.lo[axis]..p.hi[axis]).contains(&p.positions[i][axis]));
            }
        }
    }
    worst
}

fn spec(count: usize, sizes: SizeDistribution, fraction: f64, periodic: [bool; 3]) -> PackingSpec {
    PackingSpec {
        count,
        sizes,
        fraction,
        periodic,
        aspect: DVec3::new(1.0, 1.0, 1.2),
        ..PackingSpec::default()
    }
}

const MONO: SizeDistribution = SizeDistribution::Monodisperse { radius: 10e-6 };
const UNIFORM: SizeDistribution = SizeDistribution::Uniform {
    min: 6e-6,
    max: 12e-6,
};
const LOG_NORMAL: SizeDistribution = SizeDistribution::LogNormal {
    mean: 10e-6,
    sigma: 0.3,
    min: 5e-6,
    max: 20e-6,
};

#[test]
fn packings_reach_their_fraction_without_overlap() {
    let cases = [
        (MONO, 0.58, [true; 3]),
        (UNIFORM, 0.6, [true; 3]),
        (LOG_NORMAL, 0.6, [true; 3]),
        (MONO, 0.55, [true, true, false]),
        (UNIFORM, 0.55, [true, true, false]),
        (MONO, 0.5, [false; 3]),
        (LOG_NORMAL, 0.5, [false; 3]),
    ];
    for (sizes, fraction, periodic) in cases {
        let s = spec(250, sizes, fraction, periodic);
        let p = s
            .generate()
            .unwrap_or_else(|e| panic!("{sizes:?} {fraction} {periodic:?}: {e}"));
        assert_eq!(p.positions.len(), 250);
        assert!((p.fraction() - fraction).abs() < 1e-12, "{}", p.fraction());
        let size = p.size();
        assert!((size.z / size.x - 1.2).abs() < 1e-12 && (size.y / size.x - 1.0).abs() < 1e-12);
        let worst = brute_max_overlap(&p);
        assert!(
            worst <= s.tolerance,
            "{sizes:?} {fraction} {periodic:?}: overlap {worst}"
        );
        assert!(
            (worst - p.max_overlap).abs() < 1e-12,
            "reported {} vs {worst}",
            p.max_overlap
        );
        // The radii follow the distribution.
        let (lo, hi) = match sizes {
            SizeDistribution::Monodisperse { radius } => (radius, radius),
            SizeDistribution::Uniform { min, max } | SizeDistribution::LogNormal { min, max, .. } => {
                (min, max)
            }
        };
        assert!(p.radii.iter().all(|r| (lo..=hi).contains(r)));
        if lo < hi {
            let mean = p.radii.iter().sum::<f64>() / p.radii.len() as f64;
            assert!((mean / 10e-6 - 1.0).abs() < 0.12, "mean radius {mean}");
            assert!(p.radii.iter().any(|&r| r < 0.9 * mean) && p.radii.iter().any(|&r| r > 1.1 * mean));
        }
    }
}

#[test]
fn packings_are_deterministic_per_seed() {
    let s = spec(150, UNIFORM, 0.55, [true, true, false]);
    let a = s.generate().unwrap();
    let b = s.generate().unwrap();
    assert_eq!(a, b);
    let c = PackingSpec { seed: 2, ..s }.generate().unwrap();
    assert_ne!(a.positions, c.positions);
    assert_ne!(a.radii, c.radii);
}

#[test]
fn packing_errors_are_typed() {
    let too_dense = PackingSpec {
        max_sweeps: 20,
        ..spec(100, MONO, 0.66, [true; 3])
    };
    match too_dense.generate() {
        Err(PackingError::NotReached {
            fraction,
            sweeps,
            max_overlap,
            tolerance,
        }) => {
            assert_eq!((fraction, sweeps, tolerance), (0.66, 20, 1e-3));
            assert!(max_overlap > tolerance);
        }
        other => panic!("{other:?}"),
    }
    // Too few spheres for a periodic box: the nearest image would not be the only one.
    assert!(matches!(
        spec(4, MONO, 0.5, [true; 3]).generate(),
        Err(PackingError::BoxTooSmall { .. })
    ));
    let bad = |s: PackingSpec| match s.generate() {
        Err(PackingError::Parameter(e)) => e.parameter,
        other => panic!("{other:?}"),
    };
    assert_eq!(bad(spec(100, MONO, 0.75, [true; 3])), "fraction");
    assert_eq!(bad(spec(0, MONO, 0.5, [true; 3])), "count");
    assert_eq!(
        bad(spec(
            100,
            SizeDistribution::Monodisperse { radius: -1.0 },
            0.5,
            [true; 3]
        )),
        "radius"
    );
    assert_eq!(
        bad(PackingSpec {
            tolerance: 0.0,
            ..spec(100, MONO, 0.5, [true; 3])
        }),
        "tolerance"
    );
    let narrow = SizeDistribution::LogNormal {
        mean: 10e-6,
        sigma: 0.01,
        min: 20e-6,
        max: 21e-6,
    };
    assert!(matches!(
        spec(10, narrow, 0.5, [false; 3]).generate(),
        Err(PackingError::Truncation)
    ));
}

#[test]
fn face_walls_bound_the_box() {
    let p = spec(100, MONO, 0.5, [true, true, false]).generate().unwrap();
    let top = p.face_wall(Face::ZMax, WallMotion::Fixed).unwrap();
    assert_eq!(top.normal, -DVec3::Z);
    assert_eq!(top.point.z, p.hi.z);
    assert!((top.area - p.size().x * p.size().y).abs() < 1e-24);
    assert!(p.face_wall(Face::XMin, WallMotion::Fixed).is_err());
    for f in Face::ALL {
        assert_eq!(Face::from_name(f.name()), Some(f));
    }
}

// ---------------------------------------------------------------------------------------------
// Observers.

/// A small die compaction: 60 spheres, a punch moving down.
fn small_run() -> Solver<KelvinVoigt> {
    let p = spec(60, UNIFORM, 0.5, [true, true, false]).generate().unwrap();
    let walls = vec![
        p.face_wall(Face::ZMin, WallMotion::Fixed).unwrap(),
        p.face_wall(Face::ZMax, WallMotion::Velocity(0.5)).unwrap(),
    ];
    let mut params = SolverParams::default();
    params.time_step = TimeStep::Auto {
        safety: 0.5,
        max: 1e-6,
    };
    params.skin = 2e-6;
    params.temperature = Schedule::temperature(293.0).unwrap();
    let law = KelvinVoigt::new(KelvinVoigtParams::default()).unwrap();
    Solver::new(
        law,
        p.particles(5900.0, 1.0).unwrap(),
        p.domain().unwrap(),
        walls,
        params,
    )
    .unwrap()
}

#[test]
fn csv_has_the_header_and_one_row_per_record() {
    let mut solver = small_run();
    let mut csv = SeriesWriter::with_wall_names(Vec::new(), &["bottom", "punch"]).unwrap();
    csv.record(&solver).unwrap();
    for _ in 0..40 {
        for _ in 0..50 {
            solver.step().unwrap();
        }
        csv.record(&solver).unwrap();
    }
    assert_eq!(csv.rows(), 41);
    let columns = csv.columns();
    let text = String::from_utf8(csv.into_inner()).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 42);
    assert_eq!(lines[0], columns.join(","));
    for required in [
        "time",
        "kinetic_energy",
        "elastic_energy",
        "dissipated_energy",
        "coordination",
        "relative_density",
        "mean_neck_radius",
        "temperature",
        "mean_stress",
        "punch_force",
        "punch_pressure",
        "bottom_pressure",
    ] {
        assert!(columns.iter().any(|c| c == required), "{required}");
    }
    let col = |name: &str| columns.iter().position(|c| c == name).unwrap();
    let rows: Vec<Vec<f64>> = lines[1..]
        .iter()
        .map(|l| l.split(',').map(|v| v.parse::<f64>().unwrap()).collect())
        .collect();
    assert!(rows.iter().all(|r| r.len() == columns.len()));
    // Time increases, the punch comes down and the density rises.
    assert!(rows.windows(2).all(|w| w[1][col("time")] > w[0][col("time")]));
    let last = rows.last().unwrap();
    assert!(last[col("punch_position")] < rows[0][col("punch_position")]);
    assert!(last[col("relative_density")] > rows[0][col("relative_density")]);
    assert_eq!(last[col("step")], 2000.0);
    assert_eq!(last[col("temperature")], 293.0);
    // A record of the wrong shape is refused.
    let mut one = SeriesWriter::with_wall_names(Vec::new(), &["only"]).unwrap();
    assert!(one.record(&solver).is_err());
    assert!(SeriesWriter::with_wall_names(Vec::new(), &["a,b"]).is_err());
}

/// A `DataArray` read back: name, components, values as written.
type Array = (String, usize, Vec<String>);

/// Points, cells and every `DataArray` of a `.vtu`, after checking that the tags nest.
fn parse_vtu(text: &str) -> (usize, usize, Vec<Array>) {
    let mut stack: Vec<String> = Vec::new();
    let mut arrays = Vec::new();
    let mut points = None;
    let mut cells = None;
    let mut rest = text;
    while let Some(open) = rest.find('<') {
        let close = rest[open..].find('>').unwrap() + open;
        let tag = &rest[open + 1..close];
        let after = &rest[close + 1..];
        if tag.starts_with('?') {
        } else if let Some(name) = tag.strip_prefix('/') {
            assert_eq!(stack.pop().as_deref(), Some(name), "unbalanced </{name}>");
        } else {
            let name = tag.split_whitespace().next().unwrap().to_owned();
            let attr = |key: &str| {
                let k = format!("{key}=\"");
                tag.find(&k).map(|s| {
                    let v = &tag[s + k.len()..];
                    v[..v.find('"').unwrap()].to_owned()
                })
            };
            if name == "Piece" {
                points = attr("NumberOfPoints").map(|v| v.parse().unwrap());
                cells = attr("NumberOfCells").map(|v| v.parse().unwrap());
            }
            if name == "DataArray" {
                let body = &after[..after.find("</DataArray>").unwrap()];
                let components = attr("NumberOfComponents").map_or(1, |v| v.parse().unwrap());
                let values = body.split_whitespace().map(str::to_owned).collect();
                arrays.push((attr("Name").unwrap(), components, values));
            }
            if !tag.ends_with('/') {
                stack.push(name);
            }
        }
        rest = after;
    }
    assert!(stack.is_empty(), "unclosed {stack:?}");
    (points.unwrap(), cells.unwrap(), arrays)
}

#[test]
fn vtu_is_well_formed_and_counts_match() {
    let mut solver = small_run();
    for _ in 0..500 {
        solver.step().unwrap();
    }
    let mut out = Vec::new();
    write_vtu(&mut out, &solver).unwrap();
    let text = String::from_utf8(out).unwrap();
    assert!(text.starts_with("<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\""));
    let (points, cells, arrays) = parse_vtu(&text);
    let n = solver.particles().len();
    assert_eq!((points, cells), (n, n));
    let get = |name: &str| {
        arrays
            .iter()
            .find(|a| a.0 == name)
            .unwrap_or_else(|| panic!("no {name}"))
    };
    for (name, components) in [
        ("radius", 1),
        ("velocity", 3),
        ("force", 3),
        ("coordination", 1),
        ("neck_radius", 1),
        ("id", 1),
        ("position", 3),
        ("connectivity", 1),
        ("offsets", 1),
        ("types", 1),
    ] {
        let (_, c, values) = get(name);
        assert_eq!(*c, components, "{name}");
        assert_eq!(values.len(), n * components, "{name}");
        assert!(values.iter().all(|v| v.parse::<f64>().is_ok()), "{name}");
    }
    assert!(get("types").2.iter().all(|t| t == "1")); // VTK_VERTEX
    assert_eq!(get("offsets").2.last().unwrap(), &n.to_string());
    let time: f64 = get("TimeValue").2[0].parse().unwrap();
    assert_eq!(time, solver.time());
    // The values are the solver's, in its order.
    let x: Vec<f64> = get("position").2.iter().map(|v| v.parse().unwrap()).collect();
    assert_eq!(x[3], solver.particles().position[1].x);
    let (z, _) = solver.per_particle_contacts();
    let zv: Vec<u32> = get("coordination").2.iter().map(|v| v.parse().unwrap()).collect();
    assert_eq!(zv, z);
    assert!(z.iter().any(|&c| c > 0));

    let mut pvd = Vec::new();
    write_pvd(&mut pvd, &[(0.0, "a_00000.vtu"), (1e-3, "a_00001.vtu")]).unwrap();
    let pvd = String::from_utf8(pvd).unwrap();
    assert_eq!(pvd.matches("<DataSet ").count(), 2);
    assert!(pvd.contains("timestep=\"1e-3\"") && pvd.contains("file=\"a_00001.vtu\""));
    assert!(write_pvd(Vec::new(), &[(0.0, "a\"b")]).is_err());
}

#[test]
fn minimum_image_helper_agrees_with_the_domain() {
    // The brute-force check above relies on Domain::minimum_image for periodic pairs.
    let d = Domain::periodic_box(DVec3::ZERO, DVec3::splat(1.0)).unwrap();
    let (dx, _) = d.minimum_image(DVec3::splat(0.05), DVec3::splat(0.95)).unwrap();
    assert!((dx.length() - 0.1 * 3f64.sqrt()).abs() < 1e-12);
}
