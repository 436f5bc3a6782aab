//! The law file: a `[law]` table in the scene schema and an optional `[process] temperature`.

use crate::status::{Failure, Status};
use serde::Deserialize;
use sinterdem::schedule::{Schedule, ScheduleSpec};
use sinterdem::spec::{Law, LawSpec, SpecError};

/// The file as written.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct LawFile {
    /// `[law]`, required: [`LawSpec`].
    law: LawSpec,
    /// `[process]`.
    process: Option<ProcessTable>,
}

/// `[process]` of a law file: the temperature only (a scene's `end_time` is the host's).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct ProcessTable {
    /// `temperature`, K: a number or `[[t, T], ...]`.
    temperature: Option<ScheduleSpec>,
}

/// A checked law file: the law and its temperature history, if it has one.
#[derive(Debug, Clone, PartialEq)]
pub struct LawText {
    /// The law of `[law]`.
    pub law: Law,
    /// `[process] temperature`.
    pub temperature: Option<Schedule>,
}

impl LawText {
    /// Reads and checks `text`; the messages are the TOML reader's (unknown keys, types) and
    /// [`SpecError`]'s (values), as for a scene.
    ///
    /// # Errors
    /// A [`Failure`] with [`Status::Toml`] or [`Status::Spec`].
    pub fn parse(text: &str) -> Result<Self, Failure> {
        let file: LawFile = toml::from_str(text).map_err(|e| Failure::new(Status::Toml, e.to_string()))?;
        let spec = |e: SpecError| Failure::new(Status::Spec, e.to_string());
        let temperature = match file.process.and_then(|p| p.temperature) {
            // The scenes' check and message.
            Some(t) => Some(Schedule::temperature(t).map_err(|e| spec(SpecError::parameter("process", e)))?),
            None => None,
        };
        let law = file.law.build().map_err(spec)?;
        Ok(Self { law, temperature })
    }
}
