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
    /// An argument of a constructor, setter or builder method of the core API out of its
    /// range: which argument (`RodBuilder::translation`, `DemPipeline::configure(dt)`), its
    /// value and what is wrong with it. (Field paths such as `rods[3].radius` are the scene
    /// layer's, in [`DemError::Invalid`].)
    #[error("{argument} = {value}: {problem}")]
    Argument {
        /// The function and argument, e.g. `RodWorld::set_gravity(g)`.
        argument: &'static str,
        /// The offending value, printed.
        value: String,
        /// What is wrong.
        problem: Problem,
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
    /// A field that may not be given here, or whose whole request cannot be met (an insertion
    /// that finds no room): no single value to print.
    #[error("{field}: {reason}")]
    Refused {
        /// The field.
        field: String,
        /// What is wrong.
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

/// What is wrong with an argument ([`DemError::Argument`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Problem {
    /// NaN or infinite (in any component).
    NotFinite,
    /// Must be > 0 (and finite).
    NotPositive,
    /// Must be >= 0 (and finite).
    Negative,
    /// A direction of zero length (or one too long to normalise).
    ZeroDirection,
    /// A rotation that is not a finite unit quaternion.
    NotUnitQuaternion,
    /// Positive but below the smallest normal `f64` (about 2.2e-308): a step or length that
    /// small loses precision in every product it enters.
    Subnormal,
    /// A time step above the stability limit of the contacts that can occur (s).
    AboveStabilityLimit {
        /// The limit (s).
        limit: f64,
    },
}

impl std::fmt::Display for Problem {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Problem::NotFinite => f.write_str("must be finite"),
            Problem::NotPositive => f.write_str("must be a positive finite number"),
            Problem::Negative => f.write_str("must be a finite number >= 0"),
            Problem::ZeroDirection => {
                f.write_str("must be a direction: finite and of non-zero length")
            }
            Problem::NotUnitQuaternion => f.write_str("must be a finite unit quaternion"),
            Problem::Subnormal => f.write_str(
                "is subnormal (below 2.2e-308): too small to compute with; check the units",
            ),
            Problem::AboveStabilityLimit { limit } => write!(
                f,
                "exceeds the stability limit {limit:.3e} s of the contacts that can occur \
                 (1/5 of the shortest contact duration)"
            ),
        }
    }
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

    /// A field refused as a whole ([`DemError::Refused`]).
    pub fn refused(field: impl Into<String>, reason: impl Into<String>) -> Self {
        DemError::Refused {
            field: field.into(),
            reason: reason.into(),
        }
    }

    /// A bad argument of a core function.
    pub fn argument(argument: &'static str, value: impl std::fmt::Debug, problem: Problem) -> Self {
        DemError::Argument {
            argument,
            value: format!("{value:?}"),
            problem,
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

/// Checks that `v` is positive, finite and normal.
pub(crate) fn positive(argument: &'static str, v: f64) -> Result<f64, DemError> {
    if !(v > 0.0 && v.is_finite()) {
        return Err(DemError::argument(argument, v, Problem::NotPositive));
    }
    if !v.is_normal() {
        return Err(DemError::argument(argument, v, Problem::Subnormal));
    }
    Ok(v)
}

/// Checks that every component of `v` is finite.
pub(crate) fn finite_vector(
    argument: &'static str,
    v: rapier3d_f64::math::Vector,
) -> Result<rapier3d_f64::math::Vector, DemError> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(DemError::argument(argument, v, Problem::NotFinite))
    }
}

/// Checks that `v` can be normalised; returns the unit vector.
pub(crate) fn direction(
    argument: &'static str,
    v: rapier3d_f64::math::Vector,
) -> Result<rapier3d_f64::math::Vector, DemError> {
    let length = v.length();
    if v.is_finite() && length > 0.0 && length.is_finite() {
        Ok(v / length)
    } else {
        Err(DemError::argument(argument, v, Problem::ZeroDirection))
    }
}

/// Checks that `q` is a finite unit quaternion.
pub(crate) fn unit_rotation(
    argument: &'static str,
    q: rapier3d_f64::math::Rotation,
) -> Result<rapier3d_f64::math::Rotation, DemError> {
    if q.is_finite() && (q.length() - 1.0).abs() < 1e-9 {
        Ok(q)
    } else {
        Err(DemError::argument(argument, q, Problem::NotUnitQuaternion))
    }
}
