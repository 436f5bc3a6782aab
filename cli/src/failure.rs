//! Why a subcommand failed, and the exit status that says so.

/// An error report and its exit status: 2 for bad input (nothing was run or written), 1 for a
/// run or an output that failed.
#[derive(Debug)]
pub struct Failure {
    /// The exit status.
    pub status: u8,
    /// The report, with its chain of causes.
    pub error: anyhow::Error,
}

/// Exit status of bad input: a bad option, file, key or value.
pub const BAD_INPUT: u8 = 2;
/// Exit status of a run or an output that failed.
pub const RUN_FAILED: u8 = 1;

/// Bad input: exit status 2.
pub fn input(error: impl Into<anyhow::Error>) -> Failure {
    Failure {
        status: BAD_INPUT,
        error: error.into(),
    }
}

/// `?` on any other error: the run failed, exit status 1.
impl<E: Into<anyhow::Error>> From<E> for Failure {
    fn from(error: E) -> Self {
        Self {
            status: RUN_FAILED,
            error: error.into(),
        }
    }
}
