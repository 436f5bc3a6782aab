//! The scene's checkpoint file: what identifies the run, where its outputs stood, and the
//! solver's state, behind a magic number, a format version and a checksum.
//!
//! Layout (little-endian): `SDEMCKPT`, the format version (u32), the payload length (u64),
//! the FNV-1a 64 hash of the payload (u64), then the payload: the [`Identity`], the
//! [`Progress`] and the solver's state ([`Saved`]: the dynamic solver's [`SolverCheckpoint`]
//! or the quasi-static solver's [`NetworkCheckpoint`]), each in bincode's fixed-width encoding
//! (an `f64` is its 8 bytes, so every value comes back bit for bit). bincode is in the command
//! only: the library stays at serde derives, and bincode 1 is one small crate with no other
//! dependency.

use anyhow::{Context as _, bail};
use serde::{Deserialize, Serialize};
use sinterdem::network::NetworkCheckpoint;
use sinterdem::solver::SolverCheckpoint;
use sinterdem::solver::output::{NetworkRecord, SeriesRecord};
use std::path::Path;

/// The file name in the scene's output directory.
pub const FILE: &str = "checkpoint.bin";
const MAGIC: &[u8; 8] = b"SDEMCKPT";
/// Raised whenever the payload changes shape (2: the solver state tagged dynamic or
/// quasi-static, the quasi-static figures in the progress).
const FORMAT: u32 = 2;
const HEADER: usize = 8 + 4 + 8 + 8;

/// FNV-1a, 64 bits: enough to catch a torn or altered file, and a few lines.
pub fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3)
    })
}

/// What a checkpoint belongs to; a resume refuses one that differs, saying in what.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Identity {
    /// The command and library version and the solvers' checkpoint layouts.
    pub version: String,
    /// The scene's name.
    pub scene: String,
    /// The law's kind.
    pub law: String,
    /// Hash of the validated law and wall law with every parameter (their `Debug` text).
    pub law_hash: u64,
    /// Hash of the scene file's bytes.
    pub scene_hash: u64,
}

impl Identity {
    /// The identity of a run of `scene`, read from a file holding `text`.
    pub fn of(scene: &sinterdem::spec::Scene, text: &[u8]) -> Self {
        Self {
            version: format!(
                "sinterdem {} (checkpoint layout {}, quasi-static layout {})",
                env!("CARGO_PKG_VERSION"),
                sinterdem::solver::CHECKPOINT_LAYOUT,
                sinterdem::network::NETWORK_CHECKPOINT_LAYOUT
            ),
            scene: scene.name.clone(),
            law: scene.law.name().to_owned(),
            law_hash: fnv1a(format!("{:?} {:?}", scene.law, scene.wall_law).as_bytes()),
            scene_hash: fnv1a(text),
        }
    }

    /// Refuses a checkpoint of another version, scene, law or scene file, in that order.
    fn check(&self, saved: &Self) -> anyhow::Result<()> {
        if saved.version != self.version {
            bail!(
                "it was written by {}, this is {}: a run continues only on the version that started it",
                saved.version,
                self.version
            );
        }
        if saved.scene != self.scene {
            bail!(
                "it is a checkpoint of scene {:?}, not {:?}",
                saved.scene,
                self.scene
            );
        }
        if saved.law != self.law || saved.law_hash != self.law_hash {
            bail!(
                "it is a checkpoint of another law: {} (parameters hash {:016x}), the scene has {} ({:016x})",
                saved.law,
                saved.law_hash,
                self.law,
                self.law_hash
            );
        }
        if saved.scene_hash != self.scene_hash {
            bail!(
                "the scene file changed since the checkpoint (hash {:016x}, now {:016x}): a run continues only with the file it started from",
                saved.scene_hash,
                self.scene_hash
            );
        }
        Ok(())
    }
}

/// Where the outputs and the output schedule stood at the checkpoint.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Progress {
    /// Length of `series.csv` in bytes, header and rows written up to the checkpoint.
    pub series_bytes: u64,
    /// Every row written so far (the chart and the summary of a resumed run need them all).
    pub records: Vec<SeriesRecord>,
    /// The quasi-static figures of each row of `records` (`None`: a row of the dynamic
    /// solver), for the chart; empty in a dynamic run.
    pub network: Vec<Option<NetworkRecord>>,
    /// What the quasi-static solver did so far (`None` before it took over), for the summary.
    pub quasi_static: Option<super::quasi::Totals>,
    /// The snapshots written so far, `(time, file)`: what the PVD lists.
    pub snapshots: Vec<(f64, String)>,
    /// Time of the next series row, snapshot and checkpoint, s.
    pub next_series: f64,
    /// See `next_series`.
    pub next_snapshot: f64,
    /// See `next_series`.
    pub next_checkpoint: f64,
    /// Smallest and largest step so far, s.
    pub dt_range: (f64, f64),
    /// The run reached its end and wrote every output.
    pub finished: bool,
}

/// The solver's state in a checkpoint file: the dynamic solver's, or the quasi-static
/// solver's (a scene under `[numerics] model = "quasi-static"`; a blend scene's is the dynamic
/// one's before its hand-over).
#[derive(Debug, Serialize, Deserialize)]
pub enum Saved<S, WS> {
    /// The dynamic solver.
    Dynamic(SolverCheckpoint<S, WS>),
    /// The quasi-static solver.
    QuasiStatic(NetworkCheckpoint<S, WS>),
}

/// The bytes of a checkpoint file.
pub fn encode<S: Serialize, WS: Serialize>(
    identity: &Identity,
    progress: &Progress,
    solver: &Saved<S, WS>,
) -> anyhow::Result<Vec<u8>> {
    let mut payload = Vec::new();
    bincode::serialize_into(&mut payload, identity)?;
    bincode::serialize_into(&mut payload, progress)?;
    bincode::serialize_into(&mut payload, solver)?;
    let mut out = Vec::with_capacity(HEADER + payload.len());
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(&FORMAT.to_le_bytes());
    out.extend_from_slice(&(payload.len() as u64).to_le_bytes());
    out.extend_from_slice(&fnv1a(&payload).to_le_bytes());
    out.extend_from_slice(&payload);
    Ok(out)
}

/// The checked payload of the file at `path`, positioned after the identity: refuses another
/// format, a torn or altered file, or a checkpoint `identity` does not match.
fn payload<'a>(bytes: &'a [u8], identity: &Identity, path: &Path) -> anyhow::Result<&'a [u8]> {
    let what = || format!("{} cannot be resumed from", path.display());
    let header = bytes.get(..HEADER).filter(|h| h.starts_with(MAGIC));
    let Some(header) = header else {
        return Err(anyhow::anyhow!("not a sinterdem checkpoint (no SDEMCKPT header)")).with_context(what);
    };
    let word =
        |r: core::ops::Range<usize>| header[r].iter().rev().fold(0u64, |a, &b| (a << 8) | u64::from(b));
    let format = word(8..12);
    if format != u64::from(FORMAT) {
        return Err(anyhow::anyhow!(
            "checkpoint format version {format}, this sinterdem reads version {FORMAT}"
        ))
        .with_context(what);
    }
    let payload = &bytes[HEADER..];
    if payload.len() as u64 != word(12..20) || fnv1a(payload) != word(20..28) {
        return Err(anyhow::anyhow!(
            "the checksum does not match: the file is torn or altered ({} payload bytes, {} announced)",
            payload.len(),
            word(12..20)
        ))
        .with_context(what);
    }
    let mut rest = payload;
    let saved: Identity = bincode::deserialize_from(&mut rest).with_context(what)?;
    identity.check(&saved).with_context(what)?;
    Ok(rest)
}

/// The progress of the checkpoint at `path`, checked against `identity`.
pub fn read_progress(path: &Path, identity: &Identity) -> anyhow::Result<Progress> {
    let bytes = std::fs::read(path).with_context(|| format!("cannot read {}", path.display()))?;
    let mut rest = payload(&bytes, identity, path)?;
    Ok(bincode::deserialize_from(&mut rest)?)
}

/// The progress and solver state of the checkpoint at `path`, checked against `identity`.
pub fn read<S: serde::de::DeserializeOwned, WS: serde::de::DeserializeOwned>(
    path: &Path,
    identity: &Identity,
) -> anyhow::Result<(Progress, Saved<S, WS>)> {
    let bytes = std::fs::read(path).with_context(|| format!("cannot read {}", path.display()))?;
    let mut rest = payload(&bytes, identity, path)?;
    let progress = bincode::deserialize_from(&mut rest)?;
    let solver = bincode::deserialize_from(&mut rest)
        .with_context(|| format!("{}: the solver state does not decode", path.display()))?;
    Ok((progress, solver))
}
