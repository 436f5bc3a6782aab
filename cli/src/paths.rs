//! Output paths checked before a run starts, and files written whole.
//!
//! A run that fails on its outputs after hours of computing has lost the hours: every output
//! path is checked first ([`check_outputs`]): it is not an input of the run nor another output
//! (compared after resolving links, for files that do not exist yet through their nearest
//! existing ancestor), it is not a directory, and its directory exists or can be created and
//! takes a new file. [`write_atomic`] then writes each whole file under a temporary name and
//! renames it into place, so a reader never sees half a chart.

use anyhow::{Context as _, anyhow, bail};
use std::path::{Component, Path, PathBuf};

/// `path` made absolute with every link resolved: the path itself if it exists, else its
/// nearest existing ancestor resolved and the rest appended (`..` in the rest resolved
/// lexically).
///
/// # Errors
/// When the current directory cannot be read.
pub fn resolve(path: &Path) -> std::io::Result<PathBuf> {
    let absolute = std::path::absolute(path)?;
    let mut existing = absolute.as_path();
    let mut rest = Vec::new();
    loop {
        if let Ok(real) = existing.canonicalize() {
            let mut out = real;
            for part in rest.iter().rev() {
                match part {
                    Component::ParentDir => {
                        out.pop();
                    }
                    Component::CurDir => {}
                    other => out.push(other.as_os_str()),
                }
            }
            return Ok(out);
        }
        match (existing.parent(), existing.components().next_back()) {
            (Some(parent), Some(last)) => {
                rest.push(last);
                existing = parent;
            }
            _ => return Ok(absolute),
        }
    }
}

/// The nearest ancestor of `path` (or `path` itself) that exists.
fn existing_ancestor(path: &Path) -> Option<&Path> {
    path.ancestors().find(|a| a.exists())
}

/// Checks the run's `outputs` (an option name such as `--out`, and the path) against its
/// `inputs` and each other, and that each can be written, before anything is computed.
///
/// # Errors
/// Naming the option and the path: an output that is an input or another output, a
/// directory, or in a place where no file can be created.
pub fn check_outputs(inputs: &[(&str, &Path)], outputs: &[(&str, &Path)]) -> anyhow::Result<()> {
    let resolved = |path: &Path| resolve(path).with_context(|| format!("cannot resolve {}", path.display()));
    let inputs: Vec<(&str, &Path, PathBuf)> = inputs
        .iter()
        .map(|&(name, path)| Ok((name, path, resolved(path)?)))
        .collect::<anyhow::Result<_>>()?;
    let mut seen: Vec<(&str, &Path, PathBuf)> = Vec::new();
    for &(name, path) in outputs {
        let real = resolved(path)?;
        if let Some((input, input_path, _)) = inputs.iter().find(|(_, _, r)| *r == real) {
            bail!(
                "{name} {} is the {input} file {} itself: it would be overwritten",
                path.display(),
                input_path.display()
            );
        }
        if let Some((other, other_path, _)) = seen.iter().find(|(_, _, r)| *r == real) {
            bail!(
                "{name} {} and {other} {} are the same file: one would overwrite the other",
                path.display(),
                other_path.display()
            );
        }
        check_writable(name, path, &real)?;
        seen.push((name, path, real));
    }
    Ok(())
}

/// Checks that a file can be created at `real` (the resolved `path`): not a directory, and
/// its nearest existing ancestor a directory that takes a new file (tried with a probe file,
/// removed again: permissions alone do not say, e.g. on a read-only mount).
fn check_writable(name: &str, path: &Path, real: &Path) -> anyhow::Result<()> {
    if real.is_dir() {
        bail!("{name} {} is a directory, not a file", path.display());
    }
    if path.as_os_str().is_empty() || real.file_name().is_none() {
        bail!("{name} {:?} names no file", path.display().to_string());
    }
    let parent = real
        .parent()
        .ok_or_else(|| anyhow!("{name} {} has no directory", path.display()))?;
    let base = existing_ancestor(parent)
        .ok_or_else(|| anyhow!("{name} {}: no existing directory", path.display()))?;
    if !base.is_dir() {
        bail!(
            "{name} {}: {} is a file, so the directory cannot be created",
            path.display(),
            base.display()
        );
    }
    let probe = base.join(format!(".sinterdem-probe-{}", std::process::id()));
    std::fs::File::create(&probe).with_context(|| {
        format!(
            "{name} {}: cannot create a file in {}",
            path.display(),
            base.display()
        )
    })?;
    let _ = std::fs::remove_file(&probe);
    Ok(())
}

/// Checks a directory the run writes files into (`--out DIR`): resolved, not a file, and
/// able to take new files; also each of the `files` in it against the `inputs`.
///
/// # Errors
/// As [`check_outputs`].
pub fn check_output_dir(
    name: &str,
    dir: &Path,
    files: &[&str],
    inputs: &[(&str, &Path)],
) -> anyhow::Result<()> {
    let real = resolve(dir).with_context(|| format!("cannot resolve {}", dir.display()))?;
    if real.exists() && !real.is_dir() {
        bail!("{name} {} is a file, not a directory", dir.display());
    }
    let paths: Vec<PathBuf> = files.iter().map(|f| dir.join(f)).collect();
    let outputs: Vec<(&str, &Path)> = paths.iter().map(|p| (name, p.as_path())).collect();
    check_outputs(inputs, &outputs)
}

/// Writes `bytes` to `path` whole, creating its directory first: the scene's
/// [`write_atomic`](crate::scene::files::write_atomic) (a temporary file beside it, synced,
/// renamed over it, the directory synced), so `path` is either the old file or the new one.
///
/// # Errors
/// Naming the path, when a step fails.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> anyhow::Result<()> {
    let dir = path
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let name = path
        .file_name()
        .and_then(|n| n.to_str())
        .ok_or_else(|| anyhow!("{} names no file (or not in UTF-8)", path.display()))?;
    crate::scene::files::write_atomic(dir, name, bytes)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn temp_dir(tag: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("sinterdem-paths-{tag}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    #[test]
    fn an_output_equal_to_an_input_through_a_link_or_dots_is_refused() {
        let d = temp_dir("link");
        let input = d.join("keep.toml");
        std::fs::write(&input, "x").unwrap();
        #[cfg(unix)]
        std::os::unix::fs::symlink(&input, d.join("alias.csv")).unwrap();
        let dotted = d.join("sub/../keep.toml");
        let e = check_outputs(&[("config", &input)], &[("--out", &dotted)]).unwrap_err();
        assert!(e.to_string().contains("config"), "{e}");
        #[cfg(unix)]
        assert!(check_outputs(&[("config", &input)], &[("--out", &d.join("alias.csv"))]).is_err());
        assert!(check_outputs(&[("config", &input)], &[("--out", &d.join("new/a.csv"))]).is_ok());
    }

    #[test]
    fn two_outputs_on_one_new_path_are_refused() {
        let d = temp_dir("same");
        let a = d.join("new/x.csv");
        let b = d.join("new/./x.csv");
        let e = check_outputs(&[], &[("--out", &a), ("--chart", &b)]).unwrap_err();
        assert!(e.to_string().contains("same file"), "{e}");
    }

    #[test]
    fn a_directory_or_a_file_as_parent_is_refused() {
        let d = temp_dir("dir");
        assert!(check_outputs(&[], &[("--out", &d)]).is_err());
        let f = d.join("file");
        std::fs::write(&f, "x").unwrap();
        let e = check_outputs(&[], &[("--out", &f.join("x.csv"))]).unwrap_err();
        assert!(e.to_string().contains("is a file"), "{e}");
    }

    #[test]
    fn write_atomic_replaces_whole_and_leaves_no_temporary() {
        let d = temp_dir("atomic");
        let p = d.join("deep/out.svg");
        write_atomic(&p, b"one").unwrap();
        write_atomic(&p, b"two").unwrap();
        assert_eq!(std::fs::read(&p).unwrap(), b"two");
        let names: Vec<_> = std::fs::read_dir(d.join("deep")).unwrap().collect();
        assert_eq!(names.len(), 1);
    }
}
