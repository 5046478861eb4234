//! Errors that name the field and the value at fault.

use thiserror::Error;

/// An error of rapier-rods: bad input named by its field, or a refused setting.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum DemError {
    /// A value out of its range.
    #[error("{field} = {value}: {reason}")]
    Invalid {
        /// The field, as a path (`rods[2].radius`).
        field: String,
        /// The offending value, printed.
        value: String,
        /// What it must be.
        reason: String,
    },
    /// A name that refers to nothing (a material, a collider).
    #[error("{field} = \"{name}\": {reason}")]
    Unknown {
        /// The field.
        field: String,
        /// The name given.
        name: String,
        /// What was expected.
        reason: String,
    },
    /// A file that cannot be read or parsed (an STL mesh).
    #[error("{path}: {reason}")]
    File {
        /// The file, as given.
        path: String,
        /// What is wrong, with where (a line, a triangle) when known.
        reason: String,
    },
}

impl DemError {
    /// An out-of-range value.
    pub fn invalid(field: impl Into<String>, value: impl std::fmt::Display, reason: &str) -> Self {
        DemError::Invalid {
            field: field.into(),
            value: value.to_string(),
            reason: reason.to_string(),
        }
    }

    /// A file that cannot be read or parsed.
    pub fn file(path: impl Into<String>, reason: impl Into<String>) -> Self {
        DemError::File {
            path: path.into(),
            reason: reason.into(),
        }
    }

    /// A dangling name.
    pub fn unknown(field: impl Into<String>, name: impl Into<String>, reason: &str) -> Self {
        DemError::Unknown {
            field: field.into(),
            name: name.into(),
            reason: reason.to_string(),
        }
    }
}
