//! Status codes, the per-thread error message, and the guard that keeps panics on the Rust side.

use std::cell::RefCell;
use std::ffi::{CString, c_char};
use std::panic::{AssertUnwindSafe, catch_unwind};

/// What a call did: `sinterdem_status` in the header, with the same values.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Status {
    /// `SINTERDEM_OK`.
    Ok = 0,
    /// `SINTERDEM_ERROR_NULL`: a required pointer was NULL.
    Null = 1,
    /// `SINTERDEM_ERROR_TOML`: not UTF-8, not TOML, or not the schema (unknown key, wrong type).
    Toml = 2,
    /// `SINTERDEM_ERROR_SPEC`: a value out of range, a missing or unused key ([`SpecError`]).
    ///
    /// [`SpecError`]: sinterdem::spec::SpecError
    Spec = 3,
    /// `SINTERDEM_ERROR_ARGUMENT`: a number argument out of range.
    Argument = 4,
    /// `SINTERDEM_ERROR_STATE_SIZE`: fewer state doubles than the law needs.
    StateSize = 5,
    /// `SINTERDEM_ERROR_NOT_PREPARED`: an evaluate call before the first prepare.
    NotPrepared = 6,
    /// `SINTERDEM_ERROR_IO`: a file could not be read.
    Io = 7,
    /// `SINTERDEM_ERROR_PANIC`: a panic caught at the boundary.
    Panic = 8,
}

impl Status {
    /// Every status, with its name in the header, in value order.
    pub const ALL: [(Self, &'static str); 9] = [
        (Self::Ok, "SINTERDEM_OK"),
        (Self::Null, "SINTERDEM_ERROR_NULL"),
        (Self::Toml, "SINTERDEM_ERROR_TOML"),
        (Self::Spec, "SINTERDEM_ERROR_SPEC"),
        (Self::Argument, "SINTERDEM_ERROR_ARGUMENT"),
        (Self::StateSize, "SINTERDEM_ERROR_STATE_SIZE"),
        (Self::NotPrepared, "SINTERDEM_ERROR_NOT_PREPARED"),
        (Self::Io, "SINTERDEM_ERROR_IO"),
        (Self::Panic, "SINTERDEM_ERROR_PANIC"),
    ];

    /// A short description, NUL-terminated for `sinterdem_status_name`.
    #[must_use]
    pub fn describe(self) -> &'static str {
        match self {
            Self::Ok => "ok\0",
            Self::Null => "null pointer\0",
            Self::Toml => "invalid law file\0",
            Self::Spec => "invalid law parameter\0",
            Self::Argument => "argument out of range\0",
            Self::StateSize => "state too small\0",
            Self::NotPrepared => "law not prepared\0",
            Self::Io => "file not readable\0",
            Self::Panic => "internal error (panic)\0",
        }
    }
}

/// A failed call: its status and the message for `sinterdem_last_error`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Failure {
    /// The status returned.
    pub status: Status,
    /// What went wrong, for a person.
    pub message: String,
}

impl Failure {
    /// A failure with `status` and `message`.
    pub fn new(status: Status, message: impl Into<String>) -> Self {
        Self {
            status,
            message: message.into(),
        }
    }

    /// A NULL `name` argument of `function`.
    #[must_use]
    pub fn null(function: &str, name: &str) -> Self {
        Self::new(Status::Null, format!("{function}: {name} is NULL"))
    }
}

thread_local! {
    static LAST_ERROR: RefCell<CString> = RefCell::new(CString::default());
}

/// Stores `message` as this thread's last error (a NUL inside it becomes `?`).
fn set_last_error(message: &str) {
    let clean = CString::new(message.replace('\0', "?")).unwrap_or_default();
    LAST_ERROR.with(|e| *e.borrow_mut() = clean);
}

/// This thread's last error message; valid until the next [`set_last_error`] on this thread.
pub fn last_error() -> *const c_char {
    // The CString's buffer lives in the thread-local, not in the RefCell borrow.
    LAST_ERROR.with(|e| e.borrow().as_ptr())
}

/// Runs `body` behind the boundary: its failure or a panic becomes a status and this thread's
/// last error.
pub fn guard(function: &str, body: impl FnOnce() -> Result<(), Failure>) -> Status {
    match catch_unwind(AssertUnwindSafe(body)) {
        Ok(Ok(())) => Status::Ok,
        Ok(Err(failure)) => {
            set_last_error(&failure.message);
            failure.status
        }
        Err(payload) => {
            let what = payload
                .downcast_ref::<&str>()
                .map(|s| (*s).to_owned())
                .or_else(|| payload.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "a panic without a message".to_owned());
            set_last_error(&format!(
                "{function}: internal error (a bug, please report it): {what}"
            ));
            Status::Panic
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::ffi::CStr;

    fn last() -> String {
        // SAFETY: `last_error` points to this thread's NUL-terminated message.
        unsafe { CStr::from_ptr(last_error()) }
            .to_str()
            .unwrap()
            .to_owned()
    }

    #[test]
    fn a_panic_becomes_a_status_and_a_message() {
        let status = guard("sinterdem_test", || panic!("index 3 out of bounds"));
        assert_eq!(status, Status::Panic);
        assert_eq!(
            last(),
            "sinterdem_test: internal error (a bug, please report it): index 3 out of bounds"
        );
    }

    #[test]
    fn a_failure_sets_the_message_and_success_keeps_it() {
        let status = guard("f", || Err(Failure::new(Status::Spec, "bad\0key")));
        assert_eq!((status, last()), (Status::Spec, "bad?key".to_owned()));
        assert_eq!(guard("f", || Ok(())), Status::Ok);
        assert_eq!(last(), "bad?key");
    }

    #[test]
    fn values_and_names_are_in_order() {
        for (i, (status, name)) in Status::ALL.iter().enumerate() {
            assert_eq!(*status as usize, i, "{name}");
            assert!(status.describe().ends_with('\0'));
        }
    }
}
