//! [`SpecError`]: what is wrong with a specification, by key path, value and valid range.

use crate::error::ParameterError;
use std::fmt;

/// A value or a combination of keys that a specification rejects.
///
/// It names the table as a key path (`law.sintering`, `walls.z_max`; empty for a top-level
/// key), the key, and for a value out of range the value as written and the valid range:
///
/// ```text
/// [law.sintering] stiffness = -1 is out of range: expected a finite value > 0 N/m
/// [law.blend] is missing: it is required with kind = "blend"
/// [walls.z_max] speed is not used with motion = "servo": remove it
/// ```
///
/// It does not name the file: the caller, who read it, writes `"{source}: {err}"`. Keys that
/// are not part of the schema at all are reported by serde while deserialising
/// (`unknown field `colour`, expected one of ...`), before a `SpecError` can arise.
#[derive(Debug, Clone, PartialEq, Eq)]
#[non_exhaustive]
pub enum SpecError {
    /// `[table] key = value is out of range: expected ...`.
    OutOfRange {
        /// Key path of the table, empty at the top level.
        table: String,
        /// The key.
        key: String,
        /// The value as shown to the user (a number, a quoted string, a list).
        value: String,
        /// The valid range, with units.
        expected: String,
    },
    /// `[table] key is missing: it is required ...` (`[table] is missing` for a whole table).
    Missing {
        /// Key path of the table, empty at the top level.
        table: String,
        /// The key, `None` when the whole table is missing.
        key: Option<String>,
        /// When it is required, e.g. `with kind = "blend"`.
        required: String,
    },
    /// `[table] key is not used ...: remove it` (`[table] is not used` for a whole table).
    Unused {
        /// Key path of the table, empty at the top level.
        table: String,
        /// The key, `None` when the whole table is not used.
        key: Option<String>,
        /// Why it is not used, e.g. `with motion = "servo"`.
        reason: String,
    },
    /// `[table] key = value: message`: the file the key names cannot be used (it cannot be
    /// read, or what it holds is wrong, as the message says).
    File {
        /// Key path of the table, empty at the top level.
        table: String,
        /// The key.
        key: String,
        /// The value as written (the path, quoted).
        value: String,
        /// What is wrong, naming the file as read and the line where there is one.
        message: String,
    },
    /// Keys that are valid one by one but not together: `[table] message`.
    Inconsistent {
        /// Key path of the table, empty at the top level.
        table: String,
        /// What does not fit, naming the keys and their values.
        message: String,
    },
}

impl SpecError {
    /// The key `key` of `table` holds `value`, outside `expected`.
    #[must_use]
    pub fn out_of_range(
        table: &str,
        key: &str,
        value: impl fmt::Display,
        expected: impl Into<String>,
    ) -> Self {
        Self::OutOfRange {
            table: table.to_owned(),
            key: key.to_owned(),
            value: value.to_string(),
            expected: expected.into(),
        }
    }

    /// A library [`ParameterError`] for a value of `table` whose key is the parameter's name.
    #[must_use]
    pub fn parameter(table: &str, error: ParameterError) -> Self {
        Self::parameter_as(table, error.parameter, error)
    }

    /// A library [`ParameterError`] for the one value held by `key` of `table`, where the
    /// library calls that value by another name (the key `elastic_damping_ratio` is the
    /// sintering law's `Damping::Ratio`, whose check calls it `damping_ratio`). The value and
    /// the range are the library's.
    #[must_use]
    pub fn parameter_as(table: &str, key: &str, error: ParameterError) -> Self {
        Self::out_of_range(table, key, error.value, error.expected)
    }

    /// `key` of `table` (the whole table for `None`) is missing, `required` when.
    #[must_use]
    pub fn missing(table: &str, key: Option<&str>, required: impl Into<String>) -> Self {
        Self::Missing {
            table: table.to_owned(),
            key: key.map(str::to_owned),
            required: required.into(),
        }
    }

    /// `key` of `table` (the whole table for `None`) is given but not used, for `reason`.
    #[must_use]
    pub fn unused(table: &str, key: Option<&str>, reason: impl Into<String>) -> Self {
        Self::Unused {
            table: table.to_owned(),
            key: key.map(str::to_owned),
            reason: reason.into(),
        }
    }

    /// The file named by `key = value` of `table` cannot be used, as `message` says.
    #[must_use]
    pub fn file(table: &str, key: &str, value: impl fmt::Display, message: impl Into<String>) -> Self {
        Self::File {
            table: table.to_owned(),
            key: key.to_owned(),
            value: value.to_string(),
            message: message.into(),
        }
    }

    /// Keys of `table` that do not fit together, as `message` says.
    #[must_use]
    pub fn inconsistent(table: &str, message: impl Into<String>) -> Self {
        Self::Inconsistent {
            table: table.to_owned(),
            message: message.into(),
        }
    }

    /// Key path of the table the error is in, empty for a top-level key.
    #[must_use]
    pub fn table(&self) -> &str {
        match self {
            Self::OutOfRange { table, .. }
            | Self::Missing { table, .. }
            | Self::Unused { table, .. }
            | Self::File { table, .. }
            | Self::Inconsistent { table, .. } => table,
        }
    }

    /// The key the error is about, if it is about one key.
    #[must_use]
    pub fn key(&self) -> Option<&str> {
        match self {
            Self::OutOfRange { key, .. } | Self::File { key, .. } => Some(key),
            Self::Missing { key, .. } | Self::Unused { key, .. } => key.as_deref(),
            Self::Inconsistent { .. } => None,
        }
    }
}

impl fmt::Display for SpecError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        // `[table] key`, `[table]`, or `key` at the top level.
        let subject = |f: &mut fmt::Formatter<'_>, table: &str, key: Option<&str>| match (table, key) {
            ("", Some(k)) => f.write_str(k),
            ("", None) => f.write_str("the file"),
            (t, Some(k)) => write!(f, "[{t}] {k}"),
            (t, None) => write!(f, "[{t}]"),
        };
        match self {
            Self::OutOfRange {
                table,
                key,
                value,
                expected,
            } => {
                subject(f, table, Some(key))?;
                write!(f, " = {value} is out of range: expected {expected}")
            }
            Self::Missing { table, key, required } => {
                subject(f, table, key.as_deref())?;
                write!(f, " is missing: it is required {required}")
            }
            Self::Unused { table, key, reason } => {
                subject(f, table, key.as_deref())?;
                write!(f, " is not used {reason}: remove it")
            }
            Self::File {
                table,
                key,
                value,
                message,
            } => {
                subject(f, table, Some(key))?;
                write!(f, " = {value}: {message}")
            }
            Self::Inconsistent { table, message } => {
                subject(f, table, None)?;
                write!(f, " {message}")
            }
        }
    }
}

impl std::error::Error for SpecError {}

/// Accepts a finite `value` for which `ok` holds; else an out-of-range error for
/// `[table] key`.
pub(crate) fn check(
    table: &str,
    key: &str,
    value: f64,
    ok: impl Fn(f64) -> bool,
    expected: &str,
) -> Result<f64, SpecError> {
    if value.is_finite() && ok(value) {
        Ok(value)
    } else {
        Err(SpecError::out_of_range(table, key, value, expected))
    }
}

/// The keys a scene's and a pair study's `[numerics]` share: `time_step` (0 = automatic),
/// `safety_factor` and `mass_scaling`.
pub(crate) fn check_numerics(time_step: f64, safety_factor: f64, mass_scaling: f64) -> Result<(), SpecError> {
    let t = "numerics";
    check(
        t,
        "time_step",
        time_step,
        |v| v >= 0.0,
        "a finite value >= 0 s (0 = automatic)",
    )?;
    check(
        t,
        "safety_factor",
        safety_factor,
        |v| v > 0.0 && v <= 1.0,
        "a value in (0, 1]",
    )?;
    check(t, "mass_scaling", mass_scaling, |v| v > 0.0, "a finite value > 0").map(drop)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn messages_name_table_key_value_and_range() {
        let e = SpecError::parameter(
            "law.sintering",
            ParameterError::new("stiffness", -1.0, "a finite value > 0 N/m"),
        );
        assert_eq!(
            e.to_string(),
            "[law.sintering] stiffness = -1 is out of range: expected a finite value > 0 N/m"
        );
        assert_eq!((e.table(), e.key()), ("law.sintering", Some("stiffness")));
        let top = SpecError::out_of_range("", "name", "\"a b\"", "a directory name");
        assert_eq!(
            top.to_string(),
            "name = \"a b\" is out of range: expected a directory name"
        );
        assert_eq!(
            SpecError::missing("law.blend", None, "with kind = \"blend\"").to_string(),
            "[law.blend] is missing: it is required with kind = \"blend\""
        );
        assert_eq!(
            SpecError::unused("box", Some("gain"), "without stress").to_string(),
            "[box] gain is not used without stress: remove it"
        );
        assert_eq!(
            check("numerics", "skin", f64::NAN, |_| true, "a value")
                .unwrap_err()
                .key(),
            Some("skin")
        );
    }
}
