//! Errors of robot loading. Every URDF error names the file, the line and what was expected.

use std::path::PathBuf;

/// Where in a file something was found (1-based line).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Location {
    pub file: PathBuf,
    pub line: u32,
}

impl std::fmt::Display for Location {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}:{}", self.file.display(), self.line)
    }
}

#[derive(Debug, thiserror::Error)]
pub enum RobotError {
    #[error("{file}: cannot read: {source}")]
    Io {
        file: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("{file}:{line}: not well-formed XML: {message}")]
    NotXml {
        file: PathBuf,
        line: u32,
        message: String,
    },
    /// A URDF element or attribute is missing or malformed.
    #[error("{at}: {message}")]
    Urdf { at: Location, message: String },
    /// The URDF is valid XML but not the expected 4-leg tree.
    #[error("{at}: {message}")]
    Structure { at: Location, message: String },
    #[error("{file}: {message}")]
    Config { file: PathBuf, message: String },
}

impl RobotError {
    pub(crate) fn urdf(at: Location, message: impl Into<String>) -> Self {
        RobotError::Urdf {
            at,
            message: message.into(),
        }
    }
    pub(crate) fn structure(at: Location, message: impl Into<String>) -> Self {
        RobotError::Structure {
            at,
            message: message.into(),
        }
    }
}
