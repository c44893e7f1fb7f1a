//! The command line's one error type, with its exit code, and the constructors the commands
//! share.

use crate::model::input::{InputError, InputIssue};
use crate::sweep::study::StudyError;
use std::path::Path;

/// A failure with its causes, as the library returned it (never flattened to a string).
pub type Cause = Box<dyn std::error::Error + Send + Sync>;

/// A command's failure, with its exit code.
#[derive(Debug, thiserror::Error)]
pub enum CliError {
    /// Bad input (exit code 2).
    #[error("{0}")]
    Input(#[from] InputError),
    /// The analysis failed (exit code 1); the message is the error and every cause it keeps.
    #[error("{}", chain(.0.as_ref()))]
    Analysis(Cause),
    /// Output could not be written (exit code 1).
    #[error("{path}: {message}")]
    Output {
        /// File.
        path: String,
        /// Cause.
        message: String,
    },
    /// Standard output was closed by its reader (`tiltsweep point | head`): the command stops
    /// quietly with exit code 0, since everything the reader wanted was written.
    #[error("standard output closed")]
    BrokenPipe,
}

/// An error in context: `context` first, the error it wraps as its cause.
#[derive(Debug, thiserror::Error)]
#[error("{context}")]
pub struct InContext {
    /// What was being done.
    pub context: String,
    /// The error.
    #[source]
    pub source: Cause,
}

/// The message of `error` followed by each cause it keeps, each once
/// ([`crate::sweep::study::error_chain`]).
#[must_use]
pub fn chain(error: &(dyn std::error::Error + 'static)) -> String {
    crate::sweep::study::error_chain(error)
}

impl CliError {
    /// 2 for bad input, 0 for a closed standard output, 1 for a failed analysis or output.
    #[must_use]
    pub fn exit_code(&self) -> u8 {
        match self {
            Self::Input(_) => 2,
            Self::BrokenPipe => 0,
            _ => 1,
        }
    }

    /// Bad input on the command line: the flag (or variable) `key`, its value and what is wrong.
    pub fn usage(key: &str, value: impl std::fmt::Display, message: impl Into<String>) -> Self {
        Self::Input(InputError::single(InputIssue::new(
            "<command line>",
            key,
            value,
            message,
        )))
    }

    /// A file that could not be written.
    pub fn output(path: &Path, cause: impl std::fmt::Display) -> Self {
        Self::Output {
            path: path.display().to_string(),
            message: cause.to_string(),
        }
    }

    /// A failed analysis or results-store operation, its causes kept.
    pub fn analysis(cause: impl Into<Cause>) -> Self {
        Self::Analysis(cause.into())
    }

    /// A failed analysis in context (`tilt 0 deg, V/(Omega R) 0.2`), the error kept as its
    /// cause.
    pub fn analysis_in(context: impl Into<String>, cause: impl Into<Cause>) -> Self {
        Self::Analysis(Box::new(InContext {
            context: context.into(),
            source: cause.into(),
        }))
    }

    /// Issues of a model built from the aircraft file `file`, attributed to that file.
    pub fn in_aircraft_file(mut error: InputError, file: &Path) -> Self {
        let name = file.display().to_string();
        for issue in &mut error.issues {
            // Issues that already name their own file (a C81 table the aircraft refers to)
            // keep it; placeholders are replaced by the aircraft file.
            if issue.file.is_empty()
                || issue.file.starts_with('<')
                || issue.file.ends_with("<aircraft file>")
            {
                issue.file.clone_from(&name);
            }
        }
        Self::Input(error)
    }
}

impl From<StudyError> for CliError {
    fn from(e: StudyError) -> Self {
        match e {
            StudyError::Input(e) => Self::Input(e),
            other @ StudyError::Failed { .. } => Self::Analysis(Box::new(other)),
        }
    }
}

/// Writes `text` to standard output; a reader that closed the pipe is [`CliError::BrokenPipe`]
/// (the command stops quietly), any other failure an output error.
pub fn write_stdout(text: std::fmt::Arguments<'_>) -> Result<(), CliError> {
    use std::io::Write as _;
    let mut out = std::io::stdout().lock();
    out.write_fmt(text)
        .and_then(|()| out.flush())
        .map_err(|e| stdout_error(&e))
}

/// A failed write to standard output as the command's error.
#[must_use]
pub fn stdout_error(e: &std::io::Error) -> CliError {
    if e.kind() == std::io::ErrorKind::BrokenPipe {
        CliError::BrokenPipe
    } else {
        CliError::output(Path::new("<stdout>"), e)
    }
}

/// `println!` for the commands: a closed standard output ends the command quietly.
#[macro_export]
macro_rules! outln {
    () => { $crate::cli::error::write_stdout(format_args!("\n"))? };
    ($($arg:tt)*) => {
        $crate::cli::error::write_stdout(format_args!("{}\n", format_args!($($arg)*)))?
    };
}

/// `print!` for the commands: a closed standard output ends the command quietly.
#[macro_export]
macro_rules! out {
    ($($arg:tt)*) => { $crate::cli::error::write_stdout(format_args!($($arg)*))? };
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn an_analysis_error_keeps_every_cause_once() {
        let io = std::io::Error::other("disk full");
        let store = crate::sweep::results::store::StoreError::Io {
            path: "results/points.jsonl".into(),
            source: io,
        };
        let e = CliError::analysis_in("sweep into results", store);
        // The context, then the store's message (which already holds the I/O error's text).
        assert_eq!(
            e.to_string(),
            "sweep into results: results/points.jsonl: disk full"
        );
        assert_eq!(e.exit_code(), 1);
        assert_eq!(CliError::BrokenPipe.exit_code(), 0);
    }
}
