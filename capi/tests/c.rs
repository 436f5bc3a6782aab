//! The header against the libraries: every function it declares is exported by the shared
//! library and every exported `sinterdem_*` symbol is declared (`nm -D`), the status values and
//! the ABI version are the Rust side's; and `tests/c/smoke.c`, compiled with `cc` against the
//! static library, builds laws, evaluates contacts and checks the forces.
//!
//! The libraries are built by a nested `cargo build -p sinterdem-capi` into a target directory
//! of their own (the outer `cargo test` holds the lock on its own). Without `cc` or `nm` on the
//! machine the test fails: a C ABI that was never compiled as C is not tested.

use sinterdem_capi::{ABI_VERSION, HEADER, Status};
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

/// The crate's directory.
fn here() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// Builds the static and shared libraries once; the directory holding them.
fn libraries() -> &'static Path {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    DIR.get_or_init(|| {
        let target = here().join("../target/capi-c");
        let status = Command::new(env!("CARGO"))
            .args([
                "build",
                "--quiet",
                "-p",
                "sinterdem-capi",
                "--lib",
                "--target-dir",
            ])
            .arg(&target)
            .current_dir(here())
            .status()
            .expect("cargo runs");
        assert!(status.success(), "cargo build -p sinterdem-capi failed");
        target.join("debug")
    })
}

/// The function names the header declares: `name(` after a return type, at the start of a
/// declaration.
fn declared() -> BTreeSet<String> {
    let code: String = strip_comments(HEADER);
    code.split(';')
        .filter_map(|decl| {
            let open = decl.find('(')?;
            let name = decl[..open].split_whitespace().last()?.trim_start_matches('*');
            (name.starts_with("sinterdem_") && !decl.contains("typedef")).then(|| name.to_owned())
        })
        .collect()
}

/// `text` without its `/* */` comments.
fn strip_comments(text: &str) -> String {
    let mut out = String::new();
    let mut rest = text;
    while let Some(start) = rest.find("/*") {
        out.push_str(&rest[..start]);
        let end = rest[start..].find("*/").expect("closed comment");
        rest = &rest[start + end + 2..];
    }
    out.push_str(rest);
    out
}

#[test]
fn the_header_declares_exactly_the_exported_functions() {
    let so = libraries().join("libsinterdem_capi.so");
    let out = Command::new("nm")
        .args(["-D", "--defined-only"])
        .arg(&so)
        .output()
        .expect("nm runs");
    assert!(out.status.success(), "nm -D {}", so.display());
    let exported: BTreeSet<String> = String::from_utf8(out.stdout)
        .unwrap()
        .lines()
        .filter_map(|l| {
            let mut f = l.split_whitespace();
            let (kind, name) = (f.nth(1)?, f.next()?);
            (kind == "T" && name.starts_with("sinterdem_")).then(|| name.to_owned())
        })
        .collect();
    let declared = declared();
    assert_eq!(declared.len(), 17, "{declared:?}");
    assert_eq!(declared, exported);
}

#[test]
fn the_header_has_the_rust_status_values_and_abi_version() {
    let code = strip_comments(HEADER);
    for (status, name) in Status::ALL {
        let line = format!("{name} = {}", status as i32);
        assert!(code.contains(&line), "the header lacks `{line}`");
    }
    let count = code.matches("SINTERDEM_ERROR_").count() + 1;
    assert_eq!(
        count,
        Status::ALL.len(),
        "the header has status codes Rust does not"
    );
    assert!(code.contains(&format!("#define SINTERDEM_ABI_VERSION {ABI_VERSION}\n")));
    // The force struct: 14 doubles in the Rust order.
    let fields = [
        "total",
        "elastic",
        "viscous",
        "damping",
        "driving",
        "stiffness",
        "damping_coefficient",
        "relaxation_time",
        "critical_step",
        "neck_radius",
        "viscous_displacement",
        "stored_energy",
        "dissipation",
        "dissipated_work",
    ];
    let body = &code[code.find("typedef struct sinterdem_force {").unwrap()..];
    let body = &body[..body.find('}').unwrap()];
    let in_header: Vec<&str> = body
        .lines()
        .filter_map(|l| l.trim().strip_prefix("double ")?.strip_suffix(';'))
        .collect();
    assert_eq!(in_header, fields);
    assert_eq!(size_of::<sinterdem_capi::Force>(), 14 * size_of::<f64>());
}

#[test]
fn smoke_c_runs_against_the_static_library() {
    let dir = libraries();
    let exe = dir.join("smoke");
    let out = Command::new("cc")
        .args(["-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic", "-O1"])
        .arg("-I")
        .arg(here().join("include"))
        .arg(here().join("tests/c/smoke.c"))
        .arg(dir.join("libsinterdem_capi.a"))
        .args(["-lpthread", "-ldl", "-lm", "-o"])
        .arg(&exe)
        .output()
        .expect("cc runs");
    assert!(
        out.status.success(),
        "cc:\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let run = Command::new(&exe).output().expect("smoke runs");
    let stdout = String::from_utf8_lossy(&run.stdout);
    assert!(
        run.status.success(),
        "{stdout}{}",
        String::from_utf8_lossy(&run.stderr)
    );
    assert_eq!(stdout, "smoke.c: ok\n");
}

#[test]
fn the_header_compiles_as_cpp() {
    let out = Command::new("c++")
        .args([
            "-x",
            "c++",
            "-std=c++11",
            "-fsyntax-only",
            "-Wall",
            "-Wextra",
            "-Werror",
            "-pedantic",
        ])
        .arg(here().join("include/sinterdem.h"))
        .output()
        .expect("c++ runs");
    assert!(
        out.status.success(),
        "c++:\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
}
