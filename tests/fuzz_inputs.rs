//! Structured random inputs for the three readers of user files (`docs/reliability.md`):
//! the scene and pair schemas and the LAMMPS data reader. Each case is a valid document with
//! a few random edits (a real key set to an edge value, removed, or added to another table;
//! a data-file line deleted, repeated or with a field replaced), and must give a typed error
//! or a valid result: no panic, no hang. Small scenes that validate are also generated and
//! stepped a few times through the solver.
//!
//! 4096 + 2048 + 4096 + 256 = 10 496 cases per run, about 8 s in a debug build.

#![cfg(feature = "serde")]

use glam::DVec3;
use proptest::prelude::*;
use sinterdem::ContactModel;
use sinterdem::solver::{Solver, read_lammps_data};
use sinterdem::spec::{LawVisitor, PairSpec, Scene, SceneSpec};
use toml::{Table, Value};

/// A small deterministic generator: the case's randomness is its proptest-drawn seed.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        // splitmix64
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }
    fn pick<'a, T>(&mut self, items: &'a [T]) -> &'a T {
        &items[self.below(items.len())]
    }
}

const FLOATS: [f64; 18] = [
    f64::NAN,
    f64::INFINITY,
    f64::NEG_INFINITY,
    0.0,
    -0.0,
    -1.0,
    1.0,
    0.5,
    2.0,
    1e-300,
    5e-324,
    1e300,
    f64::MAX,
    1e-30,
    1e-9,
    1e9,
    0.7,
    293.15,
];

/// An edge value of any TOML type (a scalar of another type is a type error to report).
fn edge_value(rng: &mut Rng, like: &Value) -> Value {
    match rng.below(16) {
        0 => Value::Integer(*rng.pick(&[0, -1, 1, 3, i64::MAX, i64::MIN, 1_000_000_000_000])),
        1 => Value::String(
            rng.pick(&[
                "",
                "x",
                "kelvin-voigt",
                "sintering",
                "blend",
                "maxwell",
                "time",
                "uniform",
                "../..",
                "é",
            ])
            .to_string(),
        ),
        2 => Value::Boolean(rng.below(2) == 0),
        3 => {
            let n = rng.below(5);
            Value::Array((0..n).map(|_| Value::Float(*rng.pick(&FLOATS))).collect())
        }
        4 => {
            // A schedule-like list of [time, value] points.
            let n = rng.below(4);
            Value::Array(
                (0..n)
                    .map(|_| {
                        Value::Array(vec![
                            Value::Float(*rng.pick(&FLOATS)),
                            Value::Float(*rng.pick(&FLOATS)),
                        ])
                    })
                    .collect(),
            )
        }
        5 => Value::Table(Table::new()),
        _ => match like {
            // The same type as the key's own value: the common case of a bad number.
            Value::Integer(i) => Value::Integer(*rng.pick(&[0, -1, *i * 1000, i64::MAX, 1 << 40])),
            Value::Array(a) => Value::Array(
                a.iter()
                    .map(|v| match v {
                        Value::Float(_) | Value::Integer(_) => Value::Float(*rng.pick(&FLOATS)),
                        other => other.clone(),
                    })
                    .collect(),
            ),
            Value::Float(x) => Value::Float(match rng.below(3) {
                0 => *rng.pick(&FLOATS),
                1 => x * rng.pick(&[1e-12, 1e-3, 0.5, 2.0, 1e3, 1e12, -1.0]),
                _ => x * (1.0 + 1e-12),
            }),
            _ => Value::Float(*rng.pick(&FLOATS)),
        },
    }
}

/// Every `(table path, key, value)` of a document, nested tables included.
fn leaves(table: &Table, path: &mut Vec<String>, out: &mut Vec<(Vec<String>, String, Value)>) {
    for (k, v) in table {
        if let Value::Table(t) = v {
            path.push(k.clone());
            leaves(t, path, out);
            path.pop();
        } else {
            out.push((path.clone(), k.clone(), v.clone()));
        }
    }
}

fn table_at<'a>(doc: &'a mut Table, path: &[String]) -> &'a mut Table {
    let mut t = doc;
    for p in path {
        t = t
            .entry(p.clone())
            .or_insert_with(|| Value::Table(Table::new()))
            .as_table_mut()
            .expect("a table path");
    }
    t
}

/// A few random edits of `base`, with keys drawn from the documents in `pool`.
fn mutate(base: &Table, pool: &[(Vec<String>, String, Value)], rng: &mut Rng) -> String {
    let mut doc = base.clone();
    let mut own = Vec::new();
    leaves(&doc, &mut Vec::new(), &mut own);
    for _ in 0..1 + rng.below(4) {
        match rng.below(6) {
            // A real key of this document set to an edge value (the most common edit).
            0..=2 if !own.is_empty() => {
                let (path, key, value) = rng.pick(&own).clone();
                let v = edge_value(rng, &value);
                table_at(&mut doc, &path).insert(key, v);
            }
            3 if !own.is_empty() => {
                let (path, key, _) = rng.pick(&own).clone();
                table_at(&mut doc, &path).remove(&key);
            }
            // A key of another document (or another table), with its value or an edge one.
            _ => {
                let (path, key, value) = rng.pick(pool).clone();
                let v = if rng.below(2) == 0 {
                    value
                } else {
                    edge_value(rng, &value)
                };
                // Now and then into a table where the key does not belong.
                let path = if rng.below(8) == 0 {
                    own.get(rng.below(own.len().max(1))).map_or(path, |o| o.0.clone())
                } else {
                    path
                };
                table_at(&mut doc, &path).insert(key, v);
            }
        }
    }
    toml::to_string(&doc).expect("a table serialises")
}

fn scene_bases() -> Vec<Table> {
    ["die_compaction", "hot_pressing", "free_sintering"]
        .iter()
        .map(|name| {
            let path = format!("{}/examples/scenes/{name}.toml", env!("CARGO_MANIFEST_DIR"));
            toml::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
        })
        .collect()
}

fn pool_of(bases: &[Table]) -> Vec<(Vec<String>, String, Value)> {
    let mut pool = Vec::new();
    for b in bases {
        leaves(b, &mut Vec::new(), &mut pool);
    }
    pool
}

/// What a scene that validates must hold.
fn check_scene(scene: &Scene) {
    assert!(scene.end_time.is_finite() && scene.end_time > 0.0);
    assert!(scene.series_interval.is_finite() && scene.series_interval > 0.0);
    assert!(scene.snapshot_interval.is_finite() && scene.snapshot_interval >= 0.0);
    assert!(scene.skin.is_finite() && scene.skin > 0.0);
    assert!(scene.end_time / scene.series_interval <= sinterdem::spec::MAX_SERIES_ROWS);
    assert!(scene.packing.count() <= sinterdem::solver::MAX_PARTICLES);
}

/// Steps a small scene that validates: the solver must give a typed error or a run.
struct Steps<'a>(&'a Scene);

impl LawVisitor for Steps<'_> {
    type Output = ();
    fn visit<L: ContactModel>(self, law: L) {
        let scene = self.0;
        let Ok(packing) = scene.packing.generate() else {
            return;
        };
        let Ok(particles) = packing.particles(scene.density, scene.mass_scaling) else {
            return;
        };
        let Ok(domain) = packing.domain() else { return };
        let walls: Result<Vec<_>, _> = scene
            .walls
            .iter()
            .map(|(face, motion)| packing.face_wall(*face, motion.clone()))
            .collect();
        let Ok(walls) = walls else { return };
        let Ok(mut solver) = Solver::new(law, particles, domain, walls, scene.solver_params()) else {
            return;
        };
        for _ in 0..5 {
            let before = solver.time();
            if solver.step_until(scene.end_time).is_err() {
                return;
            }
            assert!(solver.time() <= scene.end_time && solver.time() >= before);
            assert!(
                solver.dt().is_finite() && solver.dt() > 0.0,
                "dt = {}",
                solver.dt()
            );
        }
    }
}

fn small_scene_text(rng: &mut Rng, bases: &[Table], pool: &[(Vec<String>, String, Value)]) -> String {
    let mut base = rng.pick(bases).clone();
    let packing = base.get_mut("packing").and_then(Value::as_table_mut).unwrap();
    packing.insert("count".into(), Value::Integer(16 + rng.below(48) as i64));
    packing.insert("max_sweeps".into(), Value::Integer(5000));
    mutate(&base, pool, rng)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(4096))]

    #[test]
    fn scene_documents_give_a_scene_or_a_typed_error(seed in any::<u64>()) {
        thread_local! {
            static BASES: Vec<Table> = scene_bases();
        }
        BASES.with(|bases| {
            let pool = pool_of(bases);
            let mut rng = Rng(seed);
            let text = mutate(rng.pick(bases), &pool, &mut rng);
            if let Ok(spec) = toml::from_str::<SceneSpec>(&text) {
                match spec.build("fuzz") {
                    Ok(scene) => check_scene(&scene),
                    Err(e) => assert!(!e.to_string().is_empty()),
                }
            }
        });
    }

    #[test]
    fn data_files_give_a_packing_or_an_error_naming_the_line(seed in any::<u64>()) {
        let mut rng = Rng(seed);
        let text = mutate_data(&mut rng);
        let lines = text.lines().count();
        match read_lammps_data(text.as_bytes()) {
            Ok(d) => {
                let n = d.position.len();
                assert!(n > 0 && n == d.velocity.len() && n == d.radius.len() && n == d.mass.len());
                assert!(d.position.iter().chain(&d.velocity).all(|x| x.is_finite()), "{text}");
                assert!(d.radius.iter().chain(&d.mass).all(|r| r.is_finite() && *r > 0.0), "{text}");
                assert!((d.hi - d.lo).cmpgt(DVec3::ZERO).all());
            }
            Err(e) => assert!(e.line >= 1 && e.line <= lines.max(1) || lines == 0, "{e} ({lines} lines)\n{text}"),
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2048))]

    #[test]
    fn pair_documents_give_a_study_or_a_typed_error(seed in any::<u64>()) {
        let base: Table = toml::from_str(&toml::to_string(&PairSpec::default()).unwrap()).unwrap();
        let pool = pool_of(std::slice::from_ref(&base));
        let mut rng = Rng(seed);
        let text = mutate(&base, &pool, &mut rng);
        if let Ok(Ok(study)) = toml::from_str::<PairSpec>(&text).map(PairSpec::build) {
            assert!(study.end_time().is_finite() && study.end_time() > 0.0);
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn small_scenes_that_validate_start_and_step_or_give_a_typed_error(seed in any::<u64>()) {
        let bases = scene_bases();
        let pool = pool_of(&bases);
        let mut rng = Rng(seed);
        let text = small_scene_text(&mut rng, &bases, &pool);
        if let Ok(Ok(scene)) = toml::from_str::<SceneSpec>(&text).map(|s| s.build("fuzz")) {
            // Within the limits a generation may still take a million sweeps: minutes.
            if scene.packing.count() <= 64 && scene.packing.spec().is_some_and(|s| s.max_sweeps <= 20_000) {
                scene.law.visit(Steps(&scene));
            }
        }
    }
}

/// A valid data file of three atoms with velocities, then a few random line edits.
fn mutate_data(rng: &mut Rng) -> String {
    let mut lines: Vec<String> = [
        "LAMMPS data file via write_data",
        "",
        "3 atoms",
        "1 atom types",
        "",
        "0 0.01 xlo xhi",
        "0 0.01 ylo yhi",
        "0 0.01 zlo zhi",
        "",
        "Atoms # sphere",
        "",
        "1 1 0.002 2500 0.002 0.005 0.005 0 0 0",
        "2 1 0.002 2500 0.00399 0.005 0.005 0 0 0",
        "3 1 0.002 2500 0.008 0.005 0.005 1 0 -1",
        "",
        "Velocities",
        "",
        "1 0 0 0 0 0 0",
        "2 0.1 0 0 0 0 0",
        "3 0 0 -0.1 0 0 0",
    ]
    .iter()
    .map(|s| (*s).to_owned())
    .collect();
    const WORDS: [&str; 22] = [
        "nan",
        "inf",
        "-inf",
        "0",
        "-1",
        "1e400",
        "1e-400",
        "3.5",
        "1000000000000",
        "18446744073709551616",
        "x",
        "",
        "#",
        "Atoms",
        "Velocities",
        "atoms",
        "xlo xhi",
        "4",
        "-0",
        "0x10",
        "1e308",
        "2",
    ];
    for _ in 0..1 + rng.below(3) {
        let k = rng.below(lines.len());
        match rng.below(5) {
            0 => {
                lines.remove(k);
            }
            1 => {
                let l = lines[k].clone();
                lines.insert(k, l);
            }
            2 => {
                lines.truncate(k);
            }
            _ => {
                let mut words: Vec<String> = lines[k].split_whitespace().map(str::to_owned).collect();
                if words.is_empty() {
                    words.push(rng.pick(&WORDS).to_string());
                } else {
                    let w = rng.below(words.len());
                    words[w] = rng.pick(&WORDS).to_string();
                }
                lines[k] = words.join(" ");
            }
        }
        if lines.is_empty() {
            break;
        }
    }
    lines.join("\n")
}

/// The edits are neither all fatal nor all harmless: over 400 seeds each reader sees both
/// valid documents and each kind of refusal, and small scenes validate to be stepped.
#[test]
fn the_edits_reach_both_valid_and_refused_documents() {
    let bases = scene_bases();
    let pool = pool_of(&bases);
    let (mut parse_errors, mut refused, mut valid, mut stepped) = (0, 0, 0, 0);
    for seed in 0..400 {
        let mut rng = Rng(seed);
        let text = mutate(rng.pick(&bases), &pool, &mut rng);
        match toml::from_str::<SceneSpec>(&text).map(|s| s.build("fuzz")) {
            Err(_) => parse_errors += 1,
            Ok(Err(_)) => refused += 1,
            Ok(Ok(_)) => valid += 1,
        }
        let mut rng = Rng(seed);
        let text = small_scene_text(&mut rng, &bases, &pool);
        if let Ok(Ok(scene)) = toml::from_str::<SceneSpec>(&text).map(|s| s.build("fuzz")) {
            stepped += usize::from(scene.packing.count() <= 64);
        }
    }
    eprintln!(
        "scenes: {parse_errors} type errors, {refused} refused, {valid} valid; {stepped} small scenes to step"
    );
    assert!(parse_errors >= 20 && refused >= 20 && valid >= 20 && stepped >= 20);
    let (mut ok, mut err) = (0, 0);
    for seed in 0..400 {
        match read_lammps_data(mutate_data(&mut Rng(seed)).as_bytes()) {
            Ok(_) => ok += 1,
            Err(_) => err += 1,
        }
    }
    eprintln!("data files: {ok} read, {err} refused");
    assert!(ok >= 20 && err >= 20);
}
