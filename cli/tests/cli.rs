//! The `sinterdem` command as a user runs it: help, exit statuses, error reports and the files
//! written. Every run here is short (seconds in a debug build).

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const EXE: &str = env!("CARGO_BIN_EXE_sinterdem");

/// A scratch folder of its own for one test, removed and made anew.
fn scratch(test: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("sinterdem-cli-{}-{test}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("writable temporary directory");
    dir
}

fn run(args: &[&str]) -> Output {
    Command::new(EXE)
        .args(args)
        .output()
        .expect("the sinterdem binary runs")
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

fn path(p: &Path) -> &str {
    p.to_str().expect("a UTF-8 temporary path")
}

#[track_caller]
fn assert_contains(haystack: &str, needles: &[&str]) {
    for needle in needles {
        assert!(haystack.contains(needle), "{needle:?} missing from:\n{haystack}");
    }
}

/// The pair study's CSV header, as the old example wrote it.
const PAIR_HEADER: &str = "time,overlap,viscous_displacement,neck_radius,force_total,force_maxwell,\
force_driving,force_damping,force_elastic,viscosity,temperature,external_force,dissipated,\
kinetic_energy,reference_neck_radius";

/// A pair study of the built-in default shortened to 60 s: compaction, the blend and fifty
/// seconds of sintering under the load, at a tolerance tight enough for a few hundred steps
/// (the default 1e-5 takes about 100).
const SHORT_PAIR: &str = "[process]\nend_time = 60.0\n[numerics]\ntolerance = 1e-7\n";

#[test]
fn help_of_every_subcommand_names_its_options() {
    let cases: [(&[&str], &[&str]); 5] = [
        (&["--help"], &["pair", "scene", "precision", "packing"]),
        (&["pair", "--help"], &["--config", "--out", "--chart", "--model"]),
        (&["scene", "--help"], &["FILE.toml"]),
        (
            &["precision", "--help"],
            &["--quick", "--out", "--only", "--lammps-deck"],
        ),
        (
            &["packing", "--help"],
            &["--data", "--steps", "--threads", "--integrator"],
        ),
    ];
    for (args, options) in cases {
        let out = run(args);
        assert!(out.status.success(), "{args:?}: {:?}", out.status);
        let help = text(&out.stdout);
        assert_contains(&help, &["Usage: sinterdem"]);
        assert_contains(&help, options);
    }
}

#[test]
fn short_pair_run_writes_the_csv_and_the_chart() {
    let dir = scratch("pair");
    let config = dir.join("short.toml");
    std::fs::write(&config, SHORT_PAIR).unwrap();
    let (csv, svg) = (dir.join("out/pair.csv"), dir.join("out/pair.svg"));
    let out = run(&[
        "pair",
        "--config",
        path(&config),
        "--out",
        path(&csv),
        "--chart",
        path(&svg),
    ]);
    assert!(out.status.success(), "{:?}\n{}", out.status, text(&out.stderr));
    // A log is not a terminal: no progress bar lines.
    assert!(!text(&out.stderr).contains('\r'), "{}", text(&out.stderr));
    assert_contains(
        &text(&out.stdout),
        &["sinterdem pair: quasi-static model", "final a/R"],
    );
    let table = std::fs::read_to_string(&csv).expect("the CSV");
    let mut lines = table.lines();
    assert_eq!(lines.next(), Some(PAIR_HEADER));
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert!(rows.len() > 100, "{} rows", rows.len());
    assert!(rows.iter().all(|r| r.len() == 15));
    let last = rows.last().unwrap();
    let time: f64 = last[0].parse().unwrap();
    assert!((time - 60.0).abs() < 1e-9, "last row at t = {time}");
    // After the blend (11 s) under a constant load the exact reference applies.
    assert!(!last[14].is_empty(), "no reference neck in the last row");
    let chart = std::fs::read_to_string(&svg).expect("the chart");
    assert!(chart.starts_with("<svg") && chart.contains("Neck growth"));
}

#[test]
fn bad_config_exits_2_naming_file_key_value_and_range() {
    let dir = scratch("bad-config");
    let config = dir.join("bad.toml");
    std::fs::write(&config, "[numerics]\ntolerance = 0.5\n").unwrap();
    let csv = dir.join("never.csv");
    let out = run(&["pair", "--config", path(&config), "--out", path(&csv)]);
    assert_eq!(out.status.code(), Some(2));
    assert_contains(
        &text(&out.stderr),
        &[path(&config), "tolerance", "0.5", "(0, 0.1]"],
    );
    assert!(!csv.exists(), "bad input wrote the CSV");

    let out = run(&["pair", "--config", path(&dir.join("absent.toml"))]);
    assert_eq!(out.status.code(), Some(2));
    assert_contains(&text(&out.stderr), &["absent.toml", "cannot read"]);
}

#[test]
fn out_equal_to_config_is_refused() {
    let dir = scratch("out-is-config");
    let config = dir.join("short.toml");
    std::fs::write(&config, SHORT_PAIR).unwrap();
    for option in ["--out", "--chart"] {
        let out = run(&["pair", "--config", path(&config), option, path(&config)]);
        assert_eq!(out.status.code(), Some(2), "{option}");
        assert_contains(&text(&out.stderr), &[option, "configuration file"]);
        assert_eq!(std::fs::read_to_string(&config).unwrap(), SHORT_PAIR);
    }
}

#[test]
fn bad_options_exit_2() {
    let cases: [&[&str]; 5] = [
        &["pair", "--model", "static"],
        &["pair", "--frobnicate"],
        &["scene"],
        &["packing", "--steps", "10"],
        &["packing", "--data", "x.data", "--steps", "0"],
    ];
    for args in cases {
        assert_eq!(run(args).status.code(), Some(2), "{args:?}");
    }
    let out = run(&[
        "packing",
        "--data",
        "x",
        "--steps",
        "1",
        "--integrator",
        "leapfrog",
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert_contains(&text(&out.stderr), &["leapfrog", "velocity-verlet"]);
}

#[test]
fn scene_with_an_unknown_key_exits_2_naming_it() {
    let dir = scratch("bad-scene");
    let scene = dir.join("bad.toml");
    let good = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../examples/scenes/die_compaction.toml"
    ))
    .unwrap();
    std::fs::write(
        &scene,
        good.replace("speed = 0.02", "speed = 0.02\nfriction = 0.3"),
    )
    .unwrap();
    let out = run(&["scene", path(&scene)]);
    assert_eq!(out.status.code(), Some(2));
    assert_contains(&text(&out.stderr), &[path(&scene), "friction", "speed"]);
}

#[test]
fn tiny_scene_runs_and_writes_its_series() {
    let dir = scratch("scene");
    let scene = dir.join("tiny.toml");
    let file = format!(
        "name = \"tiny\"\n[packing]\ncount = 20\nsizes = \"uniform\"\nmin_radius = 8e-6\n\
         max_radius = 12e-6\nfraction = 0.4\nseed = 3\n[material]\ndensity = 5900.0\n\
         [law]\nkind = \"kelvin-voigt\"\n[law.kelvin_voigt]\nstiffness = 1e4\n\
         [process]\nend_time = 2e-6\ntemperature = 293.15\n[numerics]\nmax_time_step = 1e-8\n\
         [output]\ndirectory = {:?}\nseries_interval = 5e-7\nsnapshot_interval = 0.0\n",
        path(&dir)
    );
    std::fs::write(&scene, file).unwrap();
    let out = run(&["scene", path(&scene)]);
    assert!(out.status.success(), "{:?}\n{}", out.status, text(&out.stderr));
    let series = std::fs::read_to_string(dir.join("tiny/series.csv")).expect("series.csv");
    // A dynamic scene's series has the dynamic solver's columns only, as before the
    // quasi-static columns were added.
    assert_eq!(
        series.lines().next(),
        Some(
            "time,step,dt,kinetic_energy,elastic_energy,potential_energy,dissipated_energy,wall_work,\
             coordination,relative_density,mean_neck_radius,mean_overlap,temperature,mean_stress"
        ),
        "{series}"
    );
    // The header, the row at t = 0 and one per 5e-7 s.
    assert_eq!(series.lines().count(), 1 + 5, "{series}");
    assert!(dir.join("tiny/chart.svg").is_file());
}

/// Writes `two.data` into `dir`: two 1 mm spheres of the packing deck just touching in a
/// periodic box.
fn two_spheres(dir: &std::path::Path) -> std::path::PathBuf {
    let data = dir.join("two.data");
    std::fs::write(
        &data,
        "two spheres\n\n2 atoms\n0 0.01 xlo xhi\n0 0.01 ylo yhi\n0 0.01 zlo zhi\n\nAtoms # sphere\n\n\
         1 1 0.002 2500 0.004 0.005 0.005\n2 1 0.002 2500 0.00599 0.005 0.005\n",
    )
    .unwrap();
    data
}

#[test]
fn packing_prints_the_summary_line() {
    let dir = scratch("packing");
    let data = two_spheres(&dir);
    let out = run(&[
        "packing",
        "--data",
        path(&data),
        "--steps",
        "20",
        "--threads",
        "2",
    ]);
    assert!(out.status.success(), "{:?}\n{}", out.status, text(&out.stderr));
    let line = text(&out.stdout);
    let fields: Vec<&str> = line.trim_end().split(' ').collect();
    assert_eq!(fields[0], "sinterdem");
    let keys: Vec<&str> = fields[1..].iter().map(|f| f.split('=').next().unwrap()).collect();
    assert_eq!(
        keys,
        [
            "N",
            "steps",
            "threads",
            "loop_s",
            "particle_steps_per_s",
            "ke_end",
            "contacts_per_particle_end"
        ]
    );
    assert_contains(&line, &["N=2 ", "steps=20 ", "threads=2 "]);
    // `%.8e` as LAMMPS prints it: a signed exponent of at least two digits.
    let ke = fields[6].strip_prefix("ke_end=").unwrap();
    assert!(ke.contains("e-") || ke.contains("e+"), "{ke}");

    let out = run(&[
        "packing",
        "--data",
        path(&dir.join("absent.data")),
        "--steps",
        "1",
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert_contains(&text(&out.stderr), &["absent.data"]);
}

/// `--replicate 2 3 1`: six copies of the two touching spheres, each copy moving as the
/// original, so six times the particles and the kinetic energy; a count of 0 is refused.
#[test]
fn packing_replicates_the_data() {
    let dir = scratch("packing_replicate");
    let data = two_spheres(&dir);
    let ke = |extra: &[&str]| -> (String, f64) {
        let mut args = vec!["packing", "--data", path(&data), "--steps", "20"];
        args.extend_from_slice(extra);
        let out = run(&args);
        assert!(out.status.success(), "{:?}\n{}", out.status, text(&out.stderr));
        let line = text(&out.stdout);
        let ke = line
            .split(' ')
            .find_map(|f| f.strip_prefix("ke_end="))
            .unwrap()
            .parse()
            .unwrap();
        (line, ke)
    };
    let (_, one) = ke(&[]);
    assert!(one > 0.0);
    let (line, six) = ke(&["--replicate", "2", "3", "1"]);
    assert_contains(&line, &["N=12 "]);
    assert!((six / (6.0 * one) - 1.0).abs() < 1e-8, "{six} against 6 x {one}");
    let out = run(&[
        "packing",
        "--data",
        path(&data),
        "--steps",
        "1",
        "--replicate",
        "2",
        "0",
        "1",
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert_contains(&text(&out.stderr), &["--replicate", "\"0\""]);
}

#[test]
fn precision_quick_maxwell_study_writes_its_table() {
    let dir = scratch("precision");
    let out = run(&["precision", "--quick", "--only", "maxwell", "--out", path(&dir)]);
    assert!(out.status.success(), "{:?}\n{}", out.status, text(&out.stderr));
    let table = std::fs::read_to_string(dir.join("maxwell.csv")).expect("maxwell.csv");
    assert!(
        table.starts_with("loading,scheme,dt_over_tau,max_error,wall_s\n"),
        "{table}"
    );
    assert!(dir.join("maxwell.svg").is_file());
    assert!(!dir.join("collision.csv").exists(), "--only ran another study");
}

/// Two spheres of 10 um overlapping by 0.1 um in a periodic box of 100 um (LAMMPS data).
const TWO_SPHERES: &str = "two\n\n2 atoms\n1 atom types\n\n0 1e-4 xlo xhi\n0 1e-4 ylo yhi\n0 1e-4 zlo zhi\n\n\
Atoms # sphere\n\n1 1 2e-5 5900 4e-5 5e-5 5e-5\n2 1 2e-5 5900 5.99e-5 5e-5 5e-5\n";

/// A quasi-static sintering scene of the two spheres, writing under `dir`, with `extra`
/// appended.
fn quasi_static_scene(dir: &Path, extra: &str) -> String {
    format!(
        "name = \"two\"\n[packing]\ndata = \"two.data\"\n[law]\nkind = \"sintering\"\n[law.sintering]\n\
         stiffness = 1e5\ntime_scale = 3e5\n[process]\nend_time = 4e-3\ntemperature = 1673.0\n\
         [numerics]\nmodel = \"quasi-static\"\n{extra}[output]\ndirectory = {:?}\nseries_interval = 1e-3\n\
         snapshot_interval = 2e-3\n",
        path(dir)
    )
}

#[test]
fn a_quasi_static_scene_runs_from_a_data_file_and_writes_the_dynamic_outputs() {
    let dir = scratch("quasi-static");
    std::fs::write(dir.join("two.data"), TWO_SPHERES).unwrap();
    let scene = dir.join("two.toml");
    std::fs::write(&scene, quasi_static_scene(&dir, "")).unwrap();
    let out = run(&["scene", path(&scene)]);
    assert!(out.status.success(), "{:?}\n{}", out.status, text(&out.stderr));
    assert_contains(
        &text(&out.stdout),
        &[
            "sintering law, 2 particles",
            "from ",
            "quasi-static from t = 0.0000e0 s",
        ],
    );
    let series = std::fs::read_to_string(dir.join("two/series.csv")).expect("series.csv");
    let mut lines = series.lines();
    // The dynamic solver's columns, then the quasi-static solver's.
    let header = lines.next().unwrap();
    assert!(header.starts_with("time,step,dt,kinetic_energy,"), "{header}");
    assert!(
        header.ends_with(",mean_stress,residual,newton_iterations,linear_iterations"),
        "{header}"
    );
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    // A row every 1e-3 s, exactly on the output times.
    let times: Vec<f64> = rows.iter().map(|r| r[0]).collect();
    assert_eq!(times.len(), 5, "{times:?}");
    for (k, t) in times.iter().enumerate() {
        assert!((t - k as f64 * 1e-3).abs() < 1e-15, "{times:?}");
    }
    // The neck grows from sqrt(2 R* u) (Coble: a^2 = 4 R* u) = 1.41 um.
    let neck = header.split(',').position(|c| c == "mean_neck_radius").unwrap();
    assert!(
        (rows[0][neck] - 2f64.sqrt() * 1e-6).abs() < 1e-12,
        "{}",
        rows[0][neck]
    );
    assert!(rows.windows(2).all(|w| w[1][neck] > w[0][neck]), "{series}");
    // The quasi-static columns: nothing before the first step; after it, the last step's
    // force-balance residual (finite, at most the Newton tolerance 1e-10 or the positions'
    // round-off, 1e-8 here) and its Newton and linear iterations (at least one each for the
    // three solves of a doubled step).
    let column = |name: &str| header.split(',').position(|c| c == name).unwrap();
    let (res, newton, linear) = (
        column("residual"),
        column("newton_iterations"),
        column("linear_iterations"),
    );
    assert_eq!((rows[0][res], rows[0][newton], rows[0][linear]), (0.0, 0.0, 0.0));
    for r in &rows[1..] {
        assert!(r[res].is_finite() && (0.0..=1e-8).contains(&r[res]), "{series}");
        assert!(r[newton] >= 3.0 && r[newton].fract() == 0.0, "{series}");
        assert!(r[linear] >= r[newton], "{series}");
    }
    for file in [
        "two/chart.svg",
        "two/snapshots.pvd",
        "two/snapshot_00000.vtu",
        "two/snapshot_00002.vtu",
    ] {
        assert!(dir.join(file).is_file(), "{file}");
    }
    // The checkpoint of the finished run: --resume has nothing left to do.
    assert!(dir.join("two/checkpoint.bin").is_file());
    let out = run(&["scene", path(&scene), "--resume"]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert_contains(&text(&out.stdout), &["is finished", "nothing to resume"]);
}

#[test]
fn a_quasi_static_blend_scene_leaves_the_quasi_static_cells_of_its_dynamic_rows_empty() {
    let dir = scratch("quasi-static-blend");
    std::fs::write(dir.join("two.data"), TWO_SPHERES).unwrap();
    let scene = dir.join("two.toml");
    // Compaction and the blend dynamically to 2e-3 s, the quasi-static solver from there.
    let file = quasi_static_scene(&dir, "mass_scaling = 1e4\n")
        .replace(
            "kind = \"sintering\"",
            "kind = \"blend\"\n[law.kelvin_voigt]\nstiffness = 1e5\ndamping_ratio = 0.7",
        )
        .replace(
            "[process]",
            "[law.blend]\nramp = \"time\"\nstart = 1e-3\nwidth = 1e-3\n[process]",
        );
    std::fs::write(&scene, file).unwrap();
    let out = run(&["scene", path(&scene)]);
    assert!(out.status.success(), "{:?}\n{}", out.status, text(&out.stderr));
    assert_contains(&text(&out.stdout), &["quasi-static from t = 2.0000e-3 s"]);
    let series = std::fs::read_to_string(dir.join("two/series.csv")).expect("series.csv");
    let mut lines = series.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(
        header[header.len() - 3..],
        ["residual", "newton_iterations", "linear_iterations"]
    );
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert!(rows.iter().all(|r| r.len() == header.len()), "{series}");
    // Rows at 0, 1e-3 and 2e-3 s (the hand-over) of the dynamic solver: the quasi-static
    // cells empty; rows at 3e-3 and 4e-3 s of the quasi-static solver: its figures (the
    // Kelvin-Voigt compaction pushes the unloaded spheres apart, so it has no contact left
    // to balance: residual and iterations 0; the sintering scene above has them non-zero).
    let time = |r: &Vec<&str>| r[0].parse::<f64>().unwrap();
    for r in &rows {
        let tail = &r[r.len() - 3..];
        if time(r) <= 2e-3 * (1.0 + 1e-12) {
            assert_eq!(tail, ["", "", ""], "{series}");
        } else {
            let v: Vec<f64> = tail.iter().map(|c| c.parse().unwrap()).collect();
            assert!(
                v.iter().all(|x| x.is_finite() && *x >= 0.0) && v[0] <= 1e-8,
                "{series}"
            );
        }
    }
    assert!(rows.iter().filter(|r| time(r) > 2.5e-3).count() >= 2, "{series}");
}

#[test]
fn bad_new_scene_options_exit_2_naming_file_key_value_and_range_and_write_nothing() {
    let dir = scratch("bad-options");
    std::fs::write(dir.join("two.data"), TWO_SPHERES).unwrap();
    let scene = dir.join("two.toml");
    let good = quasi_static_scene(&dir, "");
    let cases: Vec<(String, Vec<&str>)> = vec![
        (
            quasi_static_scene(&dir, "tolerance = 0.5\n"),
            vec!["[numerics] tolerance = 0.5 is out of range", "(0, 0.1]"],
        ),
        (
            quasi_static_scene(&dir, "max_newton_iterations = 0\n"),
            vec!["[numerics] max_newton_iterations = 0", ">= 1"],
        ),
        (
            quasi_static_scene(&dir, "mass_scaling = 1e5\n"),
            vec!["[numerics] mass_scaling is not used with model = \"quasi-static\""],
        ),
        (
            good.replace("model = \"quasi-static\"", "model = \"static\""),
            vec!["unknown variant `static`", "`dynamic`", "`quasi-static`"],
        ),
        (
            good.replace("model = \"quasi-static\"", "tolerance = 1e-5"),
            vec!["[numerics] tolerance is not used with model = \"dynamic\""],
        ),
        (
            good.replace("two.data", "three.data"),
            vec!["[packing] data = \"three.data\"", "three.data", "cannot open"],
        ),
        (
            good.replace("data = \"two.data\"", "data = \"two.data\"\ncount = 2"),
            vec!["[packing] count is not used with data"],
        ),
        (
            good.replace(
                "[law]",
                "[box]\nperiodic = [true, true, false]\n[walls.kelvin_voigt]\nstiffness = -1.0\n[law]",
            ),
            vec!["[walls.kelvin_voigt] stiffness = -1 is out of range"],
        ),
        (
            good.replace("[law]", "[walls]\nlaw = \"glue\"\n[law]"),
            vec!["unknown variant `glue`", "`kelvin-voigt`", "`scene`"],
        ),
        (
            good.replace("[output]", "[output]\ncheckpoint_interval = -1e-3\n"),
            vec!["[output] checkpoint_interval = -0.001 is out of range"],
        ),
    ];
    for (file, needles) in cases {
        std::fs::write(&scene, &file).unwrap();
        let out = run(&["scene", path(&scene)]);
        assert_eq!(out.status.code(), Some(2), "{file}\n{}", text(&out.stderr));
        let err = text(&out.stderr);
        assert_contains(&err, &[path(&scene)]);
        assert_contains(&err, &needles);
        assert!(!dir.join("two").exists(), "something written for\n{file}");
    }
}
