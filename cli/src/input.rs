//! Reading an input file: TOML into a `sinterdem::spec` type, every message prefixed by the
//! file (the library's errors name the key path, value and range, never the file).

use anyhow::anyhow;
use serde::de::DeserializeOwned;
use std::path::Path;

/// Reads the TOML file at `path` (a `what`, for the message when it cannot be read).
pub fn read_toml<T: DeserializeOwned>(path: &Path, what: &str) -> anyhow::Result<T> {
    let source = path.display();
    let text = std::fs::read_to_string(path).map_err(|e| anyhow!("{source}: cannot read the {what}: {e}"))?;
    toml::from_str(&text).map_err(|e| anyhow!("{source}: {e}"))
}
