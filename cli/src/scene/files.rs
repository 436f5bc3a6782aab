//! The scene's output directory as a whole: files written whole or not at all, one live run
//! at a time, an earlier run's files never mixed with a new run's, and the roll-back of a
//! resume to the checkpoint.

use super::checkpoint::{FILE as CHECKPOINT, Progress};
use anyhow::{Context as _, bail};
use std::fs::{File, OpenOptions};
use std::io::{Read as _, Seek as _, SeekFrom, Write as _};
use std::path::Path;

/// The series file.
pub const SERIES: &str = "series.csv";
/// The ParaView collection of the snapshots.
pub const PVD: &str = "snapshots.pvd";
/// The chart of the finished run.
pub const CHART: &str = "chart.svg";
/// The lock of the live run.
pub const LOCK: &str = "run.lock";

/// A snapshot's file name.
pub fn snapshot_name(index: usize) -> String {
    format!("snapshot_{index:05}.vtu")
}

fn is_snapshot(name: &str) -> bool {
    name.starts_with("snapshot_") && name.ends_with(".vtu")
}

/// A temporary file of ours: `.NAME.tmp`.
fn is_temporary(name: &str) -> bool {
    name.starts_with('.') && name.ends_with(".tmp")
}

/// Writes `bytes` to `dir/name` whole or not at all: into `.name.tmp` beside it, synced,
/// renamed over `name`, and the directory synced so that the rename survives a power cut.
pub fn write_atomic(dir: &Path, name: &str, bytes: &[u8]) -> anyhow::Result<()> {
    let path = dir.join(name);
    let tmp = dir.join(format!(".{name}.tmp"));
    let io = || format!("cannot write {}", path.display());
    let mut f = File::create(&tmp).with_context(io)?;
    f.write_all(bytes).with_context(io)?;
    f.sync_all().with_context(io)?;
    drop(f);
    std::fs::rename(&tmp, &path).with_context(io)?;
    sync_dir(dir)
}

/// Makes the renames and removals in `dir` durable.
pub fn sync_dir(dir: &Path) -> anyhow::Result<()> {
    File::open(dir)
        .and_then(|d| d.sync_all())
        .with_context(|| format!("cannot sync the directory {}", dir.display()))
}

/// Holds `dir/run.lock` for as long as it lives.
///
/// The lock is an advisory `flock`-style lock on the file ([`File::try_lock`]), not the file's
/// existence: the kernel drops it when the process ends, however it ends (SIGKILL, a crash, a
/// power cut), so a lock left by a dead run is simply free and the next run takes it over;
/// no pid is probed, and a reused pid cannot fool it. The file stays in place (removing it
/// would let two runs lock two different files); it holds the pid of the run that last held
/// it, for the message of a run refused. (Network file systems may not honour the lock.)
pub struct Lock {
    _file: File,
}

impl Lock {
    /// Takes the lock of `dir`, or says which live process holds it.
    pub fn take(dir: &Path) -> anyhow::Result<Self> {
        let path = dir.join(LOCK);
        let mut file = OpenOptions::new()
            .read(true)
            .write(true)
            .create(true)
            .truncate(false)
            .open(&path)
            .with_context(|| format!("cannot open {}", path.display()))?;
        match file.try_lock() {
            Ok(()) => {}
            Err(std::fs::TryLockError::WouldBlock) => {
                let mut pid = String::new();
                let _ = file.read_to_string(&mut pid);
                bail!(
                    "{} is in use by another run (process {}, holding {}): wait for it or stop it",
                    dir.display(),
                    pid.trim(),
                    path.display()
                );
            }
            Err(std::fs::TryLockError::Error(e)) => {
                return Err(e).with_context(|| format!("cannot lock {}", path.display()));
            }
        }
        file.set_len(0)?;
        file.seek(SeekFrom::Start(0))?;
        writeln!(file, "{}", std::process::id())?;
        file.flush()?;
        Ok(Self { _file: file })
    }
}

/// The outputs of an earlier run in `dir`, if any (the lock and temporary files aside).
pub fn earlier_outputs(dir: &Path) -> anyhow::Result<Vec<String>> {
    let mut found = Vec::new();
    for e in std::fs::read_dir(dir).with_context(|| format!("cannot read {}", dir.display()))? {
        let name = e?.file_name().to_string_lossy().into_owned();
        if [SERIES, PVD, CHART, CHECKPOINT].contains(&name.as_str()) || is_snapshot(&name) {
            found.push(name);
        }
    }
    found.sort();
    Ok(found)
}

/// Removes an earlier run's outputs from `dir`, the checkpoint first: a kill half-way leaves
/// nothing a resume could take for a run.
pub fn clear(dir: &Path) -> anyhow::Result<()> {
    remove(dir, CHECKPOINT)?;
    sync_dir(dir)?;
    for e in std::fs::read_dir(dir)? {
        let name = e?.file_name().to_string_lossy().into_owned();
        if [SERIES, PVD, CHART].contains(&name.as_str()) || is_snapshot(&name) || is_temporary(&name) {
            remove(dir, &name)?;
        }
    }
    sync_dir(dir)
}

fn remove(dir: &Path, name: &str) -> anyhow::Result<()> {
    match std::fs::remove_file(dir.join(name)) {
        Err(e) if e.kind() != std::io::ErrorKind::NotFound => {
            Err(e).with_context(|| format!("cannot remove {}", dir.join(name).display()))
        }
        _ => Ok(()),
    }
}

/// Puts `dir` back as it stood at the checkpoint `progress`: the PVD lists the checkpoint's
/// snapshots, later snapshots and temporary files go, the chart of the end goes, and
/// `series.csv` is cut to its length then. Returns the series file, positioned there.
pub fn roll_back(
    dir: &Path,
    progress: &Progress,
    write_pvd: impl Fn(&[(f64, String)]) -> anyhow::Result<()>,
) -> anyhow::Result<File> {
    let path = dir.join(SERIES);
    let series = OpenOptions::new()
        .write(true)
        .open(&path)
        .with_context(|| format!("cannot open {} to resume", path.display()))?;
    let len = series.metadata()?.len();
    if len < progress.series_bytes {
        bail!(
            "{} holds {len} bytes, fewer than the {} of the checkpoint: it was cut or replaced since",
            path.display(),
            progress.series_bytes
        );
    }
    // The PVD first: it never lists a file that is not there.
    write_pvd(&progress.snapshots)?;
    let kept: Vec<&str> = progress.snapshots.iter().map(|(_, f)| f.as_str()).collect();
    for e in std::fs::read_dir(dir)? {
        let name = e?.file_name().to_string_lossy().into_owned();
        if (is_snapshot(&name) && !kept.contains(&name.as_str())) || is_temporary(&name) || name == CHART {
            remove(dir, &name)?;
        }
    }
    series.set_len(progress.series_bytes)?;
    series.sync_all()?;
    sync_dir(dir)?;
    let mut series = series;
    series.seek(SeekFrom::Start(progress.series_bytes))?;
    Ok(series)
}
