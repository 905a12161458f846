//! Errors of the command line and their exit codes.

use halfmesh::io::IoError;
use std::fmt;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// Why a command failed.
#[derive(Debug)]
pub enum CliError {
    /// Reading or writing a file failed; the message already names the file.
    Io(IoError),
    /// The input is not what the command needs (not a valid mesh, not planar, ...).
    Input {
        /// The offending file.
        path: PathBuf,
        /// What is wrong, naming the element.
        msg: String,
    },
    /// The arguments ask for something refused (such as overwriting an input).
    Usage {
        /// The file concerned.
        path: PathBuf,
        /// What is wrong.
        msg: String,
    },
}

impl CliError {
    /// An invalid-input error about `path`.
    pub fn input(path: &Path, msg: impl fmt::Display) -> Self {
        CliError::Input {
            path: path.to_path_buf(),
            msg: msg.to_string(),
        }
    }

    /// The process exit code: 2 for usage errors, 1 for everything else.
    pub fn exit_code(&self) -> ExitCode {
        match self {
            CliError::Usage { .. } => ExitCode::from(2),
            CliError::Io(IoError::WouldClobber { .. }) => ExitCode::from(2),
            _ => ExitCode::from(1),
        }
    }
}

impl From<IoError> for CliError {
    fn from(e: IoError) -> Self {
        CliError::Io(e)
    }
}

impl fmt::Display for CliError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            CliError::Io(e) => write!(f, "{e}"),
            CliError::Input { path, msg } | CliError::Usage { path, msg } => {
                write!(f, "{}: {msg}", path.display())
            }
        }
    }
}

/// The result of a command.
pub type CliResult<T = ()> = Result<T, CliError>;
