//! The command line's one error type, with its exit code, and the constructors the commands
//! share.

use crate::model::input::{InputError, InputIssue};
use std::path::Path;

/// A command's failure, with its exit code.
#[derive(Debug, thiserror::Error)]
pub enum CliError {
    /// Bad input (exit code 2).
    #[error("{0}")]
    Input(#[from] InputError),
    /// The analysis failed (exit code 1).
    #[error("{0}")]
    Analysis(String),
    /// Output could not be written (exit code 1).
    #[error("{path}: {message}")]
    Output {
        /// File.
        path: String,
        /// Cause.
        message: String,
    },
}

impl CliError {
    /// 2 for bad input, 1 for a failed analysis or output.
    #[must_use]
    pub fn exit_code(&self) -> u8 {
        match self {
            Self::Input(_) => 2,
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

    /// A failed analysis or results-store operation.
    pub fn analysis(cause: impl std::fmt::Display) -> Self {
        Self::Analysis(cause.to_string())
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
