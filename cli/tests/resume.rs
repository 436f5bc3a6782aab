//! `sinterdem scene --resume`: runs killed (SIGKILL) at several moments and resumed write the
//! same bytes, in every output file, as a run that was never stopped; SIGINT checkpoints and
//! exits 130; checkpoints of another scene, law or file and torn checkpoints are refused; a
//! live run's directory is refused and a dead run's lock taken over. The same for scenes
//! under `[numerics] model = "quasi-static"`: a box held at a stress, servo walls, and a blend
//! scene resumed before and after its hand-over to the quasi-static solver.
//!
//! Each scene writes to `out/` under the working directory the test gives it, so the same
//! scene file (same bytes, same checkpoint identity) runs in several directories.

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

const EXE: &str = env!("CARGO_BIN_EXE_sinterdem");

fn scratch(test: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("sinterdem-resume-{}-{test}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("writable temporary directory");
    dir
}

/// A die pressed by a punch at constant speed: Kelvin-Voigt, six walls.
const COMPACTION: &str = "name = \"press\"\n[packing]\ncount = 30\nsizes = \"uniform\"\n\
    min_radius = 8e-6\nmax_radius = 12e-6\nfraction = 0.4\nseed = 3\n[material]\ndensity = 5900.0\n\
    [box]\nperiodic = [false, false, false]\n[walls.z_max]\nmotion = \"velocity\"\nspeed = 0.05\n\
    [walls.x_min]\nmotion = \"servo\"\npressure = [[0.0, 0.0], [4e-4, 5e6]]\ngain = 1e-9\nmax_speed = 0.01\n\
    [law]\nkind = \"kelvin-voigt\"\n[process]\nend_time = 4e-4\n\
    [output]\ndirectory = \"out\"\nseries_interval = 4e-6\nsnapshot_interval = 4e-5\n\
    checkpoint_interval = 4e-5\n";

/// Free sintering in a periodic box under a stress servo: the blend law across its ramp.
const SINTERING: &str = "name = \"sinter\"\n[packing]\ncount = 30\nsizes = \"uniform\"\n\
    min_radius = 8e-6\nmax_radius = 12e-6\nfraction = 0.5\nseed = 4\n[material]\ndensity = 5900.0\n\
    [box]\nperiodic = [true, true, true]\nstress = [[0.0, 1e6], [0.004, 1e6], [0.008, 0.0]]\n\
    gain = 1e-5\nmax_strain_per_step = 1e-5\n[law]\nkind = \"blend\"\n\
    [law.kelvin_voigt]\nstiffness = 1e5\ndamping_ratio = 0.7\n\
    [law.sintering]\nstiffness = 1e5\nelastic_damping_ratio = 0.7\ntime_scale = 3e5\n\
    [law.blend]\nramp = \"time\"\nstart = 0.004\nwidth = 0.004\n\
    [process]\nend_time = 0.02\ntemperature = [[0.0, 1573.0], [0.01, 1673.0]]\n\
    [numerics]\nmass_scaling = 1e5\nsafety_factor = 0.25\n\
    [output]\ndirectory = \"out\"\nseries_interval = 2e-4\nsnapshot_interval = 2e-3\n\
    checkpoint_interval = 2e-3\n";

/// The scene file, written once beside the working directories.
fn scene_file(root: &Path, text: &str) -> PathBuf {
    let path = root.join("scene.toml");
    std::fs::write(&path, text).unwrap();
    path
}

fn command(cwd: &Path, scene: &Path, flags: &[&str]) -> Command {
    std::fs::create_dir_all(cwd).unwrap();
    let mut c = Command::new(EXE);
    c.current_dir(cwd).arg("scene").arg(scene).args(flags);
    c
}

fn run(cwd: &Path, scene: &Path, flags: &[&str]) -> Output {
    command(cwd, scene, flags)
        .output()
        .expect("the sinterdem binary runs")
}

fn spawn(cwd: &Path, scene: &Path, flags: &[&str]) -> Child {
    command(cwd, scene, flags)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .expect("the sinterdem binary runs")
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

fn rows(dir: &Path) -> usize {
    std::fs::read(dir.join("series.csv")).map_or(0, |b| b.iter().filter(|&&c| c == b'\n').count())
}

/// Waits until `series.csv` under `dir` has `n` lines, or the child ends; true if it still runs.
fn wait_for_rows(child: &mut Child, dir: &Path, n: usize) -> bool {
    let start = Instant::now();
    while rows(dir) < n {
        if child.try_wait().unwrap().is_some() {
            return false;
        }
        assert!(start.elapsed() < Duration::from_secs(300), "no progress in 300 s");
        std::thread::sleep(Duration::from_millis(2));
    }
    true
}

/// What a kill leaves: whole rows only, and a PVD that lists only files that are there.
#[track_caller]
fn assert_whole(dir: &Path) {
    let series = std::fs::read(dir.join("series.csv")).unwrap_or_default();
    assert!(
        series.is_empty() || series.ends_with(b"\n"),
        "a torn row in series.csv"
    );
    let Ok(pvd) = std::fs::read_to_string(dir.join("snapshots.pvd")) else {
        return;
    };
    assert!(pvd.ends_with("</VTKFile>\n"), "a torn PVD");
    for entry in pvd.split("file=\"").skip(1) {
        let file = &entry[..entry.find('"').unwrap()];
        assert!(
            dir.join(file).is_file(),
            "the PVD lists {file}, which is not there"
        );
    }
}

/// Every file of the run (the lock, which holds a pid, aside), name and bytes.
fn outputs(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut files: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n != "run.lock")
        .map(|n| (n.clone(), std::fs::read(dir.join(&n)).unwrap()))
        .collect();
    files.sort();
    files
}

#[track_caller]
fn assert_same_files(reference: &Path, resumed: &Path) -> usize {
    let (a, b) = (outputs(reference), outputs(resumed));
    let names = |f: &[(String, Vec<u8>)]| f.iter().map(|(n, _)| n.clone()).collect::<Vec<_>>();
    assert_eq!(names(&a), names(&b), "not the same files");
    for ((name, x), (_, y)) in a.iter().zip(&b) {
        assert!(x == y, "{name} differs ({} and {} bytes)", x.len(), y.len());
    }
    a.iter().map(|(_, x)| x.len()).sum()
}

/// Runs the scene uninterrupted, then again killed with SIGKILL once `series.csv` has each
/// of `kill_rows` lines and resumed after each kill; compares every output byte for byte.
fn killed_and_resumed_match(test: &str, scene_text: &str, name: &str, kill_rows: &[usize]) {
    killed_and_resumed_match_with(test, scene_text, &[], name, kill_rows);
}

/// [`killed_and_resumed_match`] for a scene beside the files `beside` (name, text).
fn killed_and_resumed_match_with(
    test: &str,
    scene_text: &str,
    beside: &[(&str, String)],
    name: &str,
    kill_rows: &[usize],
) {
    let root = scratch(test);
    for (file, text) in beside {
        std::fs::write(root.join(file), text).unwrap();
    }
    let scene = scene_file(&root, scene_text);
    let reference = root.join("reference");
    let out = run(&reference, &scene, &[]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let total = rows(&reference.join("out").join(name));
    assert!(
        total > *kill_rows.last().unwrap(),
        "the kill points must fall inside the run"
    );

    let work = root.join("killed");
    let dir = work.join("out").join(name);
    let mut flags: &[&str] = &[];
    let mut kills = 0;
    for &n in kill_rows {
        let mut child = spawn(&work, &scene, flags);
        if wait_for_rows(&mut child, &dir, n) {
            child.kill().unwrap();
            kills += 1;
        }
        let status = child.wait().unwrap();
        assert!(status.code().is_none_or(|c| c == 0), "{status:?}");
        assert_whole(&dir);
        // Killed before its first checkpoint, a run starts over.
        flags = if dir.join("checkpoint.bin").is_file() {
            &["--resume"]
        } else {
            &["--overwrite"]
        };
    }
    assert!(
        kills >= kill_rows.len() - 1,
        "the run ended before most kill points"
    );
    let out = run(&work, &scene, flags);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let bytes = assert_same_files(&reference.join("out").join(name), &dir);
    assert!(bytes > 10_000, "{bytes} bytes compared");
    eprintln!(
        "{test}: killed {kills} times (at {kill_rows:?} of {total} series lines), {} files, {bytes} bytes identical",
        outputs(&dir).len()
    );
}

#[test]
fn a_compaction_killed_four_times_and_resumed_writes_the_same_bytes() {
    killed_and_resumed_match("compaction", COMPACTION, "press", &[2, 15, 40, 80]);
}

#[test]
fn a_sintering_run_killed_four_times_and_resumed_writes_the_same_bytes() {
    killed_and_resumed_match("sintering", SINTERING, "sinter", &[3, 30, 55, 90]);
}

#[test]
fn sigint_checkpoints_exits_130_and_the_resumed_run_matches() {
    let root = scratch("sigint");
    let scene = scene_file(&root, SINTERING);
    let reference = root.join("reference");
    assert!(run(&reference, &scene, &[]).status.success());
    let work = root.join("interrupted");
    let dir = work.join("out/sinter");
    let mut child = spawn(&work, &scene, &[]);
    assert!(wait_for_rows(&mut child, &dir, 25), "the run ended too soon");
    let killed = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(killed.success());
    let status = child.wait().unwrap();
    assert_eq!(status.code(), Some(130), "{status:?}");
    // The checkpoint is of the moment it stopped: no later row than it counts.
    let written = rows(&dir);
    let out = run(&work, &scene, &["--resume"]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert!(rows(&dir) > written);
    assert_same_files(&reference.join("out/sinter"), &dir);
    // A finished run is not resumed again, nor silently mixed with a new one.
    let again = run(&work, &scene, &["--resume"]);
    assert!(again.status.success());
    assert!(
        text(&again.stdout).contains("is finished"),
        "{}",
        text(&again.stdout)
    );
    let fresh = run(&work, &scene, &[]);
    assert_eq!(fresh.status.code(), Some(2));
    assert!(
        text(&fresh.stderr).contains("--overwrite"),
        "{}",
        text(&fresh.stderr)
    );
    assert_same_files(&reference.join("out/sinter"), &dir);
}

#[test]
fn checkpoints_of_another_law_scene_file_or_scene_and_torn_ones_are_refused() {
    let root = scratch("refused");
    let scene = scene_file(&root, COMPACTION);
    let work = root.join("work");
    let dir = work.join("out/press");
    let mut child = spawn(&work, &scene, &[]);
    assert!(wait_for_rows(&mut child, &dir, 20));
    child.kill().unwrap();
    child.wait().unwrap();
    let saved = std::fs::read(dir.join("checkpoint.bin")).unwrap();

    let refused = |text: &str, needle: &str| {
        std::fs::write(&scene, text).unwrap();
        let out = run(&work, &scene, &["--resume"]);
        assert_eq!(out.status.code(), Some(2), "{}", self::text(&out.stderr));
        let stderr = self::text(&out.stderr);
        assert!(stderr.contains(needle), "{needle:?} missing from {stderr}");
    };
    refused(
        &COMPACTION.replace(
            "kind = \"kelvin-voigt\"",
            "kind = \"kelvin-voigt\"\n[law.kelvin_voigt]\nstiffness = 2e4",
        ),
        "another law: kelvin-voigt",
    );
    refused(
        &COMPACTION.replace("series_interval = 4e-6", "series_interval = 8e-6"),
        "the scene file changed",
    );
    // Another scene's checkpoint, copied into this scene's directory.
    std::fs::create_dir_all(work.join("out/other")).unwrap();
    std::fs::write(work.join("out/other/checkpoint.bin"), &saved).unwrap();
    refused(
        &COMPACTION.replace("name = \"press\"", "name = \"other\""),
        "checkpoint of scene \"press\", not \"other\"",
    );
    // A torn or altered checkpoint.
    let mut torn = saved.clone();
    let last = torn.len() - 1;
    torn[last] ^= 1;
    std::fs::write(dir.join("checkpoint.bin"), &torn).unwrap();
    refused(COMPACTION, "checksum does not match");
    std::fs::write(dir.join("checkpoint.bin"), &saved[..saved.len() / 2]).unwrap();
    refused(COMPACTION, "checksum does not match");
    std::fs::write(
        dir.join("checkpoint.bin"),
        b"not a checkpoint at all, but long enough",
    )
    .unwrap();
    refused(COMPACTION, "not a sinterdem checkpoint");
    let mut other_version = saved.clone();
    other_version[8] = 99;
    std::fs::write(dir.join("checkpoint.bin"), &other_version).unwrap();
    refused(COMPACTION, "format version 99");
    // The intact one still resumes.
    std::fs::write(dir.join("checkpoint.bin"), &saved).unwrap();
    let out = run(&work, &scene, &["--resume"]);
    assert!(out.status.success(), "{}", text(&out.stderr));
}

#[test]
fn a_live_runs_directory_is_refused_and_a_dead_runs_lock_taken_over() {
    let root = scratch("lock");
    let scene = scene_file(&root, SINTERING);
    let work = root.join("work");
    let dir = work.join("out/sinter");
    let mut first = spawn(&work, &scene, &[]);
    assert!(wait_for_rows(&mut first, &dir, 5));
    for flags in [&[][..], &["--resume"], &["--overwrite"]] {
        let second = run(&work, &scene, flags);
        assert_eq!(
            second.status.code(),
            Some(2),
            "{flags:?}: {}",
            text(&second.stderr)
        );
        let stderr = text(&second.stderr);
        let holder = format!("in use by another run (process {}", first.id());
        assert!(stderr.contains(&holder), "{holder:?} missing from {stderr}");
    }
    // SIGKILL leaves the lock file behind, unlocked: the next run takes it over.
    first.kill().unwrap();
    first.wait().unwrap();
    assert!(dir.join("run.lock").is_file());
    let out = run(&work, &scene, &["--resume"]);
    assert!(out.status.success(), "{}", text(&out.stderr));
}

#[test]
fn sigterm_checkpoints_and_exits_143() {
    let root = scratch("sigterm");
    let scene = scene_file(&root, COMPACTION);
    let work = root.join("work");
    let dir = work.join("out/press");
    let mut child = spawn(&work, &scene, &[]);
    assert!(wait_for_rows(&mut child, &dir, 30), "the run ended too soon");
    let sent = Command::new("kill")
        .args(["-TERM", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(sent.success());
    assert_eq!(child.wait().unwrap().code(), Some(143));
    assert!(dir.join("checkpoint.bin").is_file());
    let out = run(&work, &scene, &["--resume"]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    // The header and the 101 rows of the whole run, none twice.
    assert_eq!(rows(&dir), 102);
}

// ------------------------------------------------------------------------------------------
// Quasi-static scenes
// ------------------------------------------------------------------------------------------

/// A LAMMPS data file of 32 spheres of radius 10 um on a face-centred cubic lattice of 2^3
/// cells (periodic in x and y), each touching its neighbours with the overlap of a neck of
/// 1.5 um, moved by up to 2 % of that overlap per axis: lowest layer at `z0`, the box
/// `[0, top]` in z (`None`: periodic, two cells high), `count` of its spheres.
fn fcc_data(z0: f64, top: Option<f64>, count: usize) -> String {
    let r = 10e-6;
    let u0 = (0.15 * r) * (0.15 * r) / (2.0 * r);
    let a = (2.0 * r - u0) * 2f64.sqrt();
    let basis = [
        [0.25, 0.25, 0.0],
        [0.75, 0.75, 0.0],
        [0.75, 0.25, 0.5],
        [0.25, 0.75, 0.5],
    ];
    let mut seed = 0x2545_f491_4f6c_dd1du64;
    let mut jitter = || {
        seed = seed
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        ((seed >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0) * 0.02 * u0
    };
    let mut atoms = Vec::new();
    for k in 0..2 {
        for j in 0..2 {
            for i in 0..2 {
                for b in basis {
                    let x = (f64::from(i) + b[0]) * a + jitter();
                    let y = (f64::from(j) + b[1]) * a + jitter();
                    let z = (f64::from(k) + b[2]) * a + z0 + jitter();
                    atoms.push(format!(
                        "{} 1 {:e} 5900 {x:e} {y:e} {z:e}",
                        atoms.len() + 1,
                        2.0 * r
                    ));
                }
            }
        }
    }
    atoms.truncate(count);
    format!(
        "fcc\n\n{} atoms\n1 atom types\n\n0 {:e} xlo xhi\n0 {:e} ylo yhi\n0 {:e} zlo zhi\n\nAtoms # sphere\n\n{}\n",
        atoms.len(),
        2.0 * a,
        2.0 * a,
        top.unwrap_or(2.0 * a),
        atoms.join("\n")
    )
}

/// The FCC edge of [`fcc_data`] and its overlap.
fn fcc_edge() -> (f64, f64) {
    let r = 10e-6;
    let u0 = (0.15 * r) * (0.15 * r) / (2.0 * r);
    ((2.0 * r - u0) * 2f64.sqrt(), u0)
}

/// The lattice in a periodic box whose mean stress is held at 5 MPa, sintering quasi-statically
/// from the start; the chart shows the residual column (the quasi-static figures of every row).
const QS_BOX: &str = "name = \"qs_box\"\n[packing]\ndata = \"box.data\"\n[box]\nperiodic = [true, true, true]\n\
    stress = 5e6\n[law]\nkind = \"sintering\"\n[law.sintering]\nstiffness = 1e9\n\
    [process]\nend_time = 1000.0\ntemperature = 1673.0\n[numerics]\nmodel = \"quasi-static\"\n\
    [output]\ndirectory = \"out\"\nseries_interval = 10.0\nsnapshot_interval = 250.0\n\
    checkpoint_interval = 100.0\nchart_y = [\"residual\"]\n";

fn box_data() -> String {
    fcc_data(0.25 * fcc_edge().0, None, 32)
}

/// The lattice between a fixed wall and a servo punch at 5 MPa (the walls sinter to the
/// spheres: `[walls] law = "scene"`).
const QS_WALLS: &str = "name = \"qs_walls\"\n[packing]\ndata = \"walls.data\"\n[box]\nperiodic = [true, true, false]\n\
    [walls]\nlaw = \"scene\"\n[walls.z_max]\nmotion = \"servo\"\npressure = 5e6\n\
    [law]\nkind = \"sintering\"\n[law.sintering]\nstiffness = 1e9\n\
    [process]\nend_time = 1000.0\ntemperature = 1673.0\n[numerics]\nmodel = \"quasi-static\"\n\
    [output]\ndirectory = \"out\"\nseries_interval = 10.0\nsnapshot_interval = 250.0\n\
    checkpoint_interval = 100.0\n";

fn walls_data() -> String {
    let (a, u0) = fcc_edge();
    let r = 10e-6;
    let z0 = r - 0.5 * u0;
    fcc_data(z0, Some(z0 + 1.5 * a + r - 0.5 * u0), 32)
}

/// The lattice in a box at 5 MPa, a blend: Kelvin-Voigt and the blend dynamically to the
/// ramp's end at 2e-4 s (rows 0 to 4), the quasi-static solver from there (rows 5 to 40).
const QS_BLEND: &str = "name = \"qs_blend\"\n[packing]\ndata = \"box.data\"\n[box]\nperiodic = [true, true, true]\n\
    stress = 5e6\ngain = 1e-6\nmax_strain_per_step = 1e-5\n[law]\nkind = \"blend\"\n\
    [law.kelvin_voigt]\nstiffness = 1e5\ndamping_ratio = 0.7\n\
    [law.sintering]\nstiffness = 1e5\nelastic_damping_ratio = 0.7\ntime_scale = 3e5\n\
    [law.blend]\nramp = \"time\"\nstart = 1e-4\nwidth = 1e-4\n\
    [process]\nend_time = 2e-3\ntemperature = 1673.0\n\
    [numerics]\nmodel = \"quasi-static\"\nmass_scaling = 1e5\nsafety_factor = 0.25\n\
    [output]\ndirectory = \"out\"\nseries_interval = 5e-5\nsnapshot_interval = 5e-4\n\
    checkpoint_interval = 1e-4\n";

#[test]
fn a_quasi_static_box_killed_three_times_and_resumed_writes_the_same_bytes() {
    killed_and_resumed_match_with(
        "qs-box",
        QS_BOX,
        &[("box.data", box_data())],
        "qs_box",
        &[3, 30, 70],
    );
}

#[test]
fn quasi_static_servo_walls_killed_three_times_and_resumed_write_the_same_bytes() {
    killed_and_resumed_match_with(
        "qs-walls",
        QS_WALLS,
        &[("walls.data", walls_data())],
        "qs_walls",
        &[3, 30, 70],
    );
}

/// SIGINT once `series.csv` has `lines` lines: exit 130, a checkpoint of that moment; the
/// resume says which solver it goes on with, and the files come out as the reference's.
fn interrupted_and_resumed(root: &Path, scene: &Path, name: &str, lines: usize, solver: &str) {
    let work = root.join(format!("interrupted-{lines}"));
    let dir = work.join("out").join(name);
    let mut child = spawn(&work, scene, &[]);
    assert!(wait_for_rows(&mut child, &dir, lines), "the run ended too soon");
    let sent = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(sent.success());
    assert_eq!(child.wait().unwrap().code(), Some(130));
    assert_whole(&dir);
    let out = run(&work, scene, &["--resume"]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let stderr = text(&out.stderr);
    assert!(stderr.contains(&format!("with the {solver}")), "{stderr}");
    let bytes = assert_same_files(&root.join("reference/out").join(name), &dir);
    eprintln!("{name}: interrupted at line {lines}, resumed with the {solver}: {bytes} bytes identical");
}

#[test]
fn a_blend_scene_resumed_before_and_after_its_hand_over_writes_the_same_bytes() {
    let root = scratch("qs-blend");
    std::fs::write(root.join("box.data"), box_data()).unwrap();
    let scene = scene_file(&root, QS_BLEND);
    let reference = root.join("reference");
    let out = run(&reference, &scene, &[]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert!(
        text(&out.stdout).contains("quasi-static from t = 2.0000e-4 s"),
        "{}",
        text(&out.stdout)
    );
    // Line 3 holds the row of 1e-4 s (dynamic); line 20 that of 9e-4 s (quasi-static).
    interrupted_and_resumed(
        &root,
        &scene,
        "qs_blend",
        3,
        "dynamic solver (before the hand-over",
    );
    interrupted_and_resumed(&root, &scene, "qs_blend", 20, "quasi-static solver");
}

#[test]
fn a_quasi_static_box_interrupted_by_sigint_resumes_to_the_same_bytes() {
    let root = scratch("qs-sigint");
    std::fs::write(root.join("box.data"), box_data()).unwrap();
    let scene = scene_file(&root, QS_BOX);
    assert!(run(&root.join("reference"), &scene, &[]).status.success());
    interrupted_and_resumed(&root, &scene, "qs_box", 40, "quasi-static solver");
}

#[test]
fn quasi_static_checkpoints_that_are_torn_or_of_another_scene_are_refused_and_nothing_written() {
    let root = scratch("qs-refused");
    std::fs::write(root.join("box.data"), box_data()).unwrap();
    let scene = scene_file(&root, QS_BOX);
    let work = root.join("work");
    let dir = work.join("out/qs_box");
    let mut child = spawn(&work, &scene, &[]);
    assert!(wait_for_rows(&mut child, &dir, 30));
    child.kill().unwrap();
    child.wait().unwrap();
    let saved = std::fs::read(dir.join("checkpoint.bin")).unwrap();
    let refused = |flags: &[&str], needle: &str| {
        let before = outputs(&dir);
        let out = run(&work, &scene, flags);
        assert_eq!(out.status.code(), Some(2), "{}", text(&out.stderr));
        let stderr = text(&out.stderr);
        assert!(stderr.contains(needle), "{needle:?} missing from {stderr}");
        assert!(outputs(&dir) == before, "{needle}: the outputs changed");
    };
    // Without --resume or --overwrite the outputs are the user's: refused.
    refused(&[], "pass --resume to continue it, or --overwrite");
    // A torn or cut checkpoint.
    let mut torn = saved.clone();
    torn[saved.len() / 2] ^= 1;
    std::fs::write(dir.join("checkpoint.bin"), &torn).unwrap();
    refused(&["--resume"], "checksum does not match");
    std::fs::write(dir.join("checkpoint.bin"), &saved[..saved.len() - 9]).unwrap();
    refused(&["--resume"], "checksum does not match");
    std::fs::write(dir.join("checkpoint.bin"), &saved).unwrap();
    // The scene file changed since.
    std::fs::write(&scene, QS_BOX.replace("stress = 5e6", "stress = 4e6")).unwrap();
    refused(&["--resume"], "the scene file changed since the checkpoint");
    std::fs::write(&scene, QS_BOX).unwrap();
    // The same scene file over another packing: a data file with a sphere fewer.
    std::fs::write(root.join("box.data"), fcc_data(0.25 * fcc_edge().0, None, 31)).unwrap();
    refused(
        &["--resume"],
        "the solver state holds 32 particles and 0 walls, the scene 31 and 0",
    );
    std::fs::write(root.join("box.data"), box_data()).unwrap();
    // The intact checkpoint resumes.
    let out = run(&work, &scene, &["--resume"]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert!(
        text(&out.stderr).contains("with the quasi-static solver"),
        "{}",
        text(&out.stderr)
    );
}
