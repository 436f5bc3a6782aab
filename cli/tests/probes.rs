//! The `sinterdem` command probed as a hostile but realistic user would
//! (`docs/reliability.md`): bad numbers, NaN and infinity (valid TOML floats), empty files,
//! directories for files, huge counts and tiny intervals, outputs on inputs and on each
//! other, broken data files. Every probe must exit 2 (bad input) or 1 (a run that failed)
//! with a message naming the cause, never 101 (a panic), 134 (an abort) or a signal, never
//! hang (each run is killed after [`TIMEOUT`] and the probe fails), and never succeed at a run
//! that did not do what was asked. Scene resume and lock files are probed by their own tests.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

const EXE: &str = env!("CARGO_BIN_EXE_sinterdem");
/// Longest a probe may run (a debug build; every probe here takes well under a second when
/// it does not hang).
const TIMEOUT: Duration = Duration::from_secs(60);

fn scratch(test: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("sinterdem-probes-{}-{test}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("writable temporary directory");
    dir
}

fn p(path: &Path) -> &str {
    path.to_str().expect("a UTF-8 temporary path")
}

/// Runs the command with a deadline: its exit status (`None` for a signal) and its stderr and
/// stdout. A run past the deadline is killed and fails the test.
fn run(args: &[&str]) -> (Option<i32>, String, String) {
    let dir = std::env::temp_dir();
    let tag = format!("{}-{:?}", std::process::id(), std::thread::current().id()).replace(['(', ')'], "");
    let (out, err) = (
        dir.join(format!("probe-{tag}.out")),
        dir.join(format!("probe-{tag}.err")),
    );
    // SINTERDEM_PROBE_EXE runs the probes against another build (an older one, to see
    // which probes it fails).
    let exe = std::env::var("SINTERDEM_PROBE_EXE").unwrap_or_else(|_| EXE.to_owned());
    let mut child = Command::new(exe)
        .args(args)
        .stdin(Stdio::null())
        .stdout(std::fs::File::create(&out).unwrap())
        .stderr(std::fs::File::create(&err).unwrap())
        .spawn()
        .expect("the sinterdem binary runs");
    let start = Instant::now();
    let status = loop {
        if let Some(status) = child.try_wait().unwrap() {
            break status;
        }
        if start.elapsed() > TIMEOUT {
            let _ = child.kill();
            let status = child.wait().unwrap();
            fail(&format!("sinterdem {args:?} did not finish within {TIMEOUT:?}"));
            break status;
        }
        std::thread::sleep(Duration::from_millis(5));
    };
    let text = |f: &Path| String::from_utf8_lossy(&std::fs::read(f).unwrap_or_default()).into_owned();
    let result = (status.code(), text(&err), text(&out));
    let _ = std::fs::remove_file(out);
    let _ = std::fs::remove_file(err);
    result
}

/// A failed probe: a panic, or with `SINTERDEM_PROBE_EXE` set (surveying another build) a
/// line on stderr, so that every probe runs.
#[track_caller]
fn fail(message: &str) {
    if std::env::var_os("SINTERDEM_PROBE_EXE").is_some() {
        eprintln!(
            "PROBE FAILED at line {}: {message}",
            std::panic::Location::caller().line()
        );
    } else {
        panic!("{message}");
    }
}

/// Runs a probe that must fail with `code`, naming every one of `needles` on stderr.
#[track_caller]
fn refused(args: &[&str], code: i32, needles: &[&str]) {
    let (status, stderr, _) = run(args);
    if status != Some(code) {
        return fail(&format!(
            "sinterdem {args:?}: status {status:?}, not {code}:\n{stderr}"
        ));
    }
    for n in ["error:"].iter().chain(needles) {
        if !stderr.contains(n) {
            return fail(&format!("{n:?} missing for {args:?}:\n{stderr}"));
        }
    }
}

/// True when this process can write into a directory it made read-only (root can): the
/// read-only probes then say nothing and are skipped.
fn permissions_bypassed(dir: &Path) -> bool {
    std::fs::File::create(dir.join("probe")).is_ok()
}

// ------------------------------------------------------------------------------------------
// pair
// ------------------------------------------------------------------------------------------

/// A pair study of five seconds: compaction and half the blend, so fast in a debug build.
const SHORT: &str = "[process]\nend_time = 5.0\n[numerics]\ntolerance = 1e-5\n";

#[test]
fn pair_outputs_on_inputs_or_on_each_other_are_refused_before_the_run() {
    let d = scratch("pair-paths");
    let config = d.join("keep.toml");
    std::fs::write(&config, SHORT).unwrap();
    let c = p(&config);
    let csv = d.join("a.csv");
    // The config by another spelling and through a link.
    let dotted = d.join("sub/../keep.toml");
    refused(
        &["pair", "--config", c, "--out", p(&dotted)],
        2,
        &["--out", "configuration"],
    );
    #[cfg(unix)]
    {
        let link = d.join("link.svg");
        std::os::unix::fs::symlink(&config, &link).unwrap();
        refused(
            &["pair", "--config", c, "--chart", p(&link)],
            2,
            &["--chart", "configuration"],
        );
    }
    // The two outputs on one (new) file.
    refused(
        &[
            "pair",
            "--config",
            c,
            "--out",
            p(&csv),
            "--chart",
            p(&d.join("./a.csv")),
        ],
        2,
        &["same file"],
    );
    // A directory, a path under a file, an empty path.
    refused(&["pair", "--config", c, "--out", p(&d)], 2, &["directory"]);
    refused(
        &["pair", "--config", c, "--out", p(&config.join("x.csv"))],
        2,
        &["is a file"],
    );
    refused(&["pair", "--config", c, "--out", ""], 2, &["--out"]);
    assert_eq!(
        std::fs::read_to_string(&config).unwrap(),
        SHORT,
        "the config survived"
    );
    assert!(!csv.exists(), "nothing written on bad input");
}

#[test]
fn pair_read_only_output_directory_is_refused_before_the_run() {
    let d = scratch("pair-ro");
    let ro = d.join("ro");
    std::fs::create_dir(&ro).unwrap();
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt as _;
        std::fs::set_permissions(&ro, std::fs::Permissions::from_mode(0o555)).unwrap();
    }
    if permissions_bypassed(&ro) {
        eprintln!("skipped: this user writes into read-only directories");
        return;
    }
    let config = d.join("c.toml");
    std::fs::write(&config, SHORT).unwrap();
    refused(
        &["pair", "--config", p(&config), "--out", p(&ro.join("sub/a.csv"))],
        2,
        &["--out", "cannot create a file"],
    );
}

#[test]
fn pair_bad_configs_exit_2_naming_the_cause() {
    let d = scratch("pair-config");
    let cases: [(&str, &[&str]); 9] = [
        ("[process]\nend_time = nan\n", &["end_time", "NaN"]),
        ("[process]\nend_time = inf\n", &["end_time", "inf"]),
        ("[process]\nend_time = -1.0\n", &["end_time"]),
        ("[process]\nend_time = 1e308\n", &["steps"]),
        ("[numerics]\ntolerance = nan\n", &["tolerance"]),
        ("[contact]\nstiffness = 0.0\n", &["stiffness"]),
        ("[process]\nend_time = \"long\"\n", &["end_time"]),
        ("[process\n", &["keep.toml"]),
        ("[nonsense]\n", &["nonsense"]),
    ];
    for (text, needles) in cases {
        let config = d.join("keep.toml");
        std::fs::write(&config, text).unwrap();
        let out = d.join("out.csv");
        refused(
            &[
                "pair",
                "--config",
                p(&config),
                "--out",
                p(&out),
                "--model",
                "dynamic",
            ],
            2,
            needles,
        );
        assert!(!out.exists(), "{text}");
    }
    refused(&["pair", "--config", p(&d)], 2, &["cannot read"]);
    refused(
        &["pair", "--config", p(&d.join("absent.toml"))],
        2,
        &["cannot read"],
    );
}

#[test]
fn pair_exact_comparison_is_not_claimed_where_the_reference_never_started() {
    let d = scratch("pair-exact");
    let config = d.join("short.toml");
    std::fs::write(&config, SHORT).unwrap();
    let (out, chart) = (d.join("a.csv"), d.join("a.svg"));
    let (status, stderr, stdout) = run(&[
        "pair",
        "--config",
        p(&config),
        "--out",
        p(&out),
        "--chart",
        p(&chart),
    ]);
    assert_eq!(status, Some(0), "{stderr}");
    assert!(!stdout.contains("deviation"), "{stdout}");
    assert!(stdout.contains("not applicable (the run ends before"), "{stdout}");
    let csv = std::fs::read_to_string(&out).unwrap();
    assert!(
        csv.lines().skip(1).all(|l| l.ends_with(',')),
        "no reference values"
    );
    // No temporary files left beside the outputs.
    let names: Vec<String> = std::fs::read_dir(&d)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert!(names.iter().all(|n| !n.starts_with('.')), "{names:?}");
}

// ------------------------------------------------------------------------------------------
// scene
// ------------------------------------------------------------------------------------------

fn scene_text(dir: &Path, extra_packing: &str, process: &str, output: &str) -> String {
    format!(
        "name = \"probe\"\n[packing]\ncount = 8\nsizes = \"monodisperse\"\nradius = 1e-5\nfraction = 0.01\nseed = 1\n{extra_packing}\
         [material]\ndensity = 2500.0\n[law]\nkind = \"kelvin-voigt\"\n[law.kelvin_voigt]\nstiffness = 1e4\n\
         [process]\n{process}\n[output]\ndirectory = {:?}\nsnapshot_interval = 0.0\n{output}",
        p(dir)
    )
}

#[test]
fn a_sparse_scene_without_contacts_runs_to_its_end_time_in_bounded_steps() {
    // Once the automatic step of 1 s: one step past end_time, reported as a success.
    let d = scratch("scene-sparse");
    let file = d.join("sparse.toml");
    std::fs::write(&file, scene_text(&d, "", "end_time = 1e-3", "")).unwrap();
    let (status, stderr, stdout) = run(&["scene", p(&file)]);
    assert_eq!(status, Some(0), "{stderr}");
    let series = std::fs::read_to_string(d.join("probe/series.csv")).unwrap();
    let rows: Vec<&str> = series.lines().skip(1).collect();
    assert!(rows.len() > 100, "{} rows:\n{stdout}", rows.len());
    let last: f64 = rows.last().unwrap().split(',').next().unwrap().parse().unwrap();
    assert!(
        (last - 1e-3).abs() <= 1e-3 / 500.0 * 1.0001,
        "last row at t = {last}"
    );
}

#[test]
fn scene_inputs_that_would_run_for_ever_or_fill_the_disk_or_memory_exit_2() {
    let d = scratch("scene-bad");
    let cases: [(&str, &str, &str, &[&str]); 12] = [
        (
            "",
            "end_time = 1e-3",
            "series_interval = 1e-30",
            &["series_interval", "rows"],
        ),
        (
            "",
            "end_time = 1e-3",
            "snapshot_interval = 1e-12",
            &["snapshot_interval", "snapshot files"],
        ),
        ("", "end_time = 1e300", "", &["max_time_step", "at least"]),
        ("", "end_time = nan", "", &["end_time"]),
        ("", "end_time = inf", "", &["end_time"]),
        (
            "",
            "end_time = 1e-3\n[numerics]\ntime_step = 1e-20",
            "",
            &["time_step", "steps"],
        ),
        (
            "",
            "end_time = 1e-3\n[numerics]\ntime_step = nan",
            "",
            &["time_step"],
        ),
        (
            "",
            "end_time = 1e-3\n[numerics]\nsafety_factor = inf",
            "",
            &["safety_factor"],
        ),
        ("", "end_time = 1e-3\n[numerics]\nskin = -1.0", "", &["skin"]),
        ("", "end_time = 1e-3\ntemperature = nan", "", &["temperature"]),
        ("tolerance = nan\n", "end_time = 1e-3", "", &["tolerance"]),
        ("aspect = [1.0, inf, 1.0]\n", "end_time = 1e-3", "", &["aspect"]),
    ];
    for (packing, process, output, needles) in cases {
        let file = d.join("bad.toml");
        let text = scene_text(&d, packing, process, output);
        let text = text.replace("snapshot_interval = 0.0\nsnapshot_interval", "snapshot_interval");
        std::fs::write(&file, text).unwrap();
        refused(&["scene", p(&file)], 2, needles);
    }
    // Huge counts, as an integer and as a float.
    let huge = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../examples/scenes/die_compaction.toml"
    ))
    .unwrap();
    let file = d.join("huge.toml");
    std::fs::write(&file, huge.replace("count = 500", "count = 1000000000")).unwrap();
    refused(&["scene", p(&file)], 2, &["count", "bytes"]);
    std::fs::write(&file, huge.replace("count = 500", "count = 1e9")).unwrap();
    refused(&["scene", p(&file)], 2, &["count"]);
    std::fs::write(
        &file,
        huge.replace("seed = 1", "seed = 1\nmax_sweeps = 100000000"),
    )
    .unwrap();
    refused(&["scene", p(&file)], 2, &["max_sweeps", "sphere-sweeps"]);
    std::fs::write(&file, huge.replace("count = 500", "count = -5")).unwrap();
    refused(&["scene", p(&file)], 2, &["count"]);
    // Empty files, directories, absent files.
    std::fs::write(&file, "").unwrap();
    refused(&["scene", p(&file)], 2, &["huge.toml"]);
    refused(&["scene", p(&d)], 2, &["cannot read"]);
    refused(&["scene", p(&d.join("absent.toml"))], 2, &["absent.toml"]);
    assert!(!d.join("probe").exists(), "nothing written on bad input");
}

// ------------------------------------------------------------------------------------------
// packing
// ------------------------------------------------------------------------------------------

const DATA_HEAD: &str =
    "probe\n\n2 atoms\n0 0.01 xlo xhi\n0 0.01 ylo yhi\n0 0.01 zlo zhi\n\nAtoms # sphere\n\n";
const DATA_ATOMS: &str = "1 1 0.002 2500 0.004 0.005 0.005\n2 1 0.002 2500 0.00599 0.005 0.005\n";

#[test]
fn packing_bad_data_files_exit_2_naming_the_file_and_line() {
    let d = scratch("packing-data");
    let file = d.join("bad.data");
    let cases: [(String, &[&str]); 10] = [
        (String::new(), &["bad.data", "line 0"]),
        (
            DATA_HEAD.replace("2 atoms", "1000000000000 atoms"),
            &["bad.data", "line 3", "bytes"],
        ),
        (DATA_HEAD.replace("2 atoms", "-2 atoms"), &["line 3"]),
        (
            format!("{DATA_HEAD}{}", DATA_ATOMS.replace("0.004", "nan")),
            &["line 10", "finite"],
        ),
        (
            format!("{DATA_HEAD}{}", DATA_ATOMS.replace("0.004", "1e400")),
            &["line 10"],
        ),
        (
            format!("{DATA_HEAD}1 1 0.002 2500 0.004 0.005 0.005\n"),
            &["line 8", "atom id 2"],
        ),
        (DATA_HEAD.replace("0 0.01 ylo", "0.01 0 ylo"), &["line 5"]),
        // Coincident spheres and one outside the box: input errors, not time-step hints.
        (
            format!("{DATA_HEAD}{}", DATA_ATOMS.replace("0.00599", "0.004")),
            &["particles 0 and 1 overlap"],
        ),
        (
            format!("{DATA_HEAD}{DATA_ATOMS}3 1 0.002 2500 0.008 0.005 0.005\n"),
            &["line 12", "atom id 3"],
        ),
        (
            format!(
                "{DATA_HEAD}{}",
                DATA_ATOMS.replace("0.002 2500 0.004", "0.03 2500 0.004")
            ),
            &["own image"],
        ),
    ];
    for (text, needles) in cases {
        std::fs::write(&file, &text).unwrap();
        refused(&["packing", "--data", p(&file), "--steps", "5"], 2, needles);
    }
    refused(&["packing", "--data", p(&d), "--steps", "5"], 2, &[p(&d)]);
}

#[test]
fn packing_with_an_infinite_kinetic_energy_fails_with_a_message() {
    // Velocities finite in the file but whose kinetic energy overflows: once a panic (101).
    let d = scratch("packing-inf");
    let file = d.join("fast.data");
    let apart = DATA_ATOMS.replace("0.004", "0.002").replace("0.00599", "0.008");
    let text = format!("{DATA_HEAD}{apart}\nVelocities\n\n1 1e200 0 0\n2 0 1e200 0\n");
    std::fs::write(&file, text).unwrap();
    refused(
        &["packing", "--data", p(&file), "--steps", "3"],
        1,
        &["kinetic energy", "inf"],
    );
    // Driven into each other instead: a blow-up naming the contact, without a hint of a step
    // that would not help.
    let text = format!("{DATA_HEAD}{DATA_ATOMS}\nVelocities\n\n1 1e200 0 0\n2 0 0 0\n");
    std::fs::write(&file, text).unwrap();
    refused(
        &["packing", "--data", p(&file), "--steps", "1"],
        1,
        &["went unstable", "check the inputs"],
    );
}

// ------------------------------------------------------------------------------------------
// precision
// ------------------------------------------------------------------------------------------

#[test]
fn precision_output_directory_problems_exit_2_before_any_study_runs() {
    let d = scratch("precision");
    let file = d.join("file");
    std::fs::write(&file, "x").unwrap();
    refused(
        &["precision", "--quick", "--only", "maxwell", "--out", p(&file)],
        2,
        &["is a file"],
    );
    refused(
        &[
            "precision",
            "--quick",
            "--only",
            "maxwell",
            "--out",
            p(&file.join("sub")),
        ],
        2,
        &["is a file"],
    );
    // The deck given as input is one of the tables the study writes.
    let deck = d.join("collision.csv");
    std::fs::write(&deck, "deck").unwrap();
    refused(
        &[
            "precision",
            "--quick",
            "--only",
            "collision",
            "--out",
            p(&d),
            "--lammps-deck",
            p(&deck),
        ],
        2,
        &["--lammps-deck"],
    );
    refused(
        &[
            "precision",
            "--quick",
            "--only",
            "collision",
            "--out",
            p(&d.join("o")),
            "--lammps-deck",
            p(&d),
        ],
        2,
        &["--lammps-deck"],
    );
    assert_eq!(std::fs::read_to_string(&deck).unwrap(), "deck");
}

#[test]
fn precision_with_a_deck_lammps_cannot_run_fails_instead_of_dropping_its_rows() {
    // Once an index out of bounds (101) on the empty LAMMPS points; without lmp installed the
    // LAMMPS points are skipped by design, and there is nothing to probe.
    let lmp = std::env::var_os("PATH")
        .is_some_and(|paths| std::env::split_paths(&paths).any(|d| d.join("lmp").is_file()));
    if !lmp {
        eprintln!("skipped: no lmp on PATH");
        return;
    }
    let d = scratch("precision-deck");
    let deck = d.join("in.collision");
    std::fs::write(&deck, "this is not a LAMMPS deck\n").unwrap();
    refused(
        &[
            "precision",
            "--quick",
            "--only",
            "collision",
            "--out",
            p(&d.join("o")),
            "--lammps-deck",
            p(&deck),
        ],
        1,
        &["LAMMPS", "in.collision"],
    );
}
