//! The one error type of the analytic crate.

use thiserror::Error;

/// Why a set of mechanism parameters, a firing order or a phase list was rejected.
///
/// Every variant names the offending parameter (by its Rust field name, e.g.
/// `rod_length`) so that front ends can map it onto their own key names.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum AnalyticError {
    /// A scalar parameter is NaN or infinite.
    #[error("{parameter} must be a finite number, got {value}")]
    NotFinite {
        /// Field name of the parameter.
        parameter: &'static str,
        /// The value given.
        value: f64,
    },
    /// A scalar parameter is outside its physical range.
    #[error("{parameter} = {value}: {reason}")]
    OutOfRange {
        /// Field name of the parameter.
        parameter: &'static str,
        /// The value given.
        value: f64,
        /// What the range is and why.
        reason: String,
    },
    /// One sample of a sampled series (a logged run-up) is unusable.
    #[error("{series} sample {sample}: {reason}")]
    InvalidSample {
        /// The series' name (e.g. `run_up`).
        series: &'static str,
        /// The sample's number in the series, from 1.
        sample: usize,
        /// What is wrong with it.
        reason: String,
    },
    /// The firing order is not a permutation of the cylinder numbers 1..=n.
    #[error("firing_order {order:?}: {reason}")]
    InvalidFiringOrder {
        /// The firing order given (cylinder numbers).
        order: Vec<i64>,
        /// Why it is not a permutation.
        reason: String,
    },
    /// An explicit phase list is unusable.
    #[error("phases {phases:?}: {reason}")]
    InvalidPhases {
        /// The phases given, in degrees.
        phases: Vec<f64>,
        /// Why they were rejected.
        reason: String,
    },
    /// The cylinders' placements (banks, pins, positions) are unusable.
    #[error("cylinder layout: {reason}")]
    InvalidPlacement {
        /// Why they were rejected.
        reason: String,
    },
    /// The number of strokes per cycle is neither 2 nor 4.
    #[error("strokes = {strokes}: an engine cycle has 2 or 4 strokes")]
    InvalidStrokes {
        /// The number given.
        strokes: i64,
    },
}

/// Checks that `value` is finite.
pub(crate) fn finite(parameter: &'static str, value: f64) -> Result<f64, AnalyticError> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(AnalyticError::NotFinite { parameter, value })
    }
}

/// Checks that `value` is finite and strictly positive.
pub(crate) fn positive(parameter: &'static str, value: f64) -> Result<f64, AnalyticError> {
    finite(parameter, value)?;
    if value > 0.0 {
        Ok(value)
    } else {
        Err(AnalyticError::OutOfRange {
            parameter,
            value,
            reason: "must be greater than zero".into(),
        })
    }
}

/// Checks that `value` is finite and not negative.
pub(crate) fn non_negative(parameter: &'static str, value: f64) -> Result<f64, AnalyticError> {
    finite(parameter, value)?;
    if value >= 0.0 {
        Ok(value)
    } else {
        Err(AnalyticError::OutOfRange {
            parameter,
            value,
            reason: "must not be negative".into(),
        })
    }
}

/// Largest length accepted (m). No engine is larger; the bound keeps squares and products of
/// lengths far from overflow.
pub const MAX_LENGTH: f64 = 1.0e3;
/// Smallest crank radius, rod length or bore accepted (m).
pub const MIN_LENGTH: f64 = 1.0e-6;

/// Checks that a length is finite and within [`MIN_LENGTH`, `MAX_LENGTH`] m.
pub(crate) fn length(parameter: &'static str, value: f64) -> Result<f64, AnalyticError> {
    positive(parameter, value)?;
    if !(MIN_LENGTH..=MAX_LENGTH).contains(&value) {
        return Err(AnalyticError::OutOfRange {
            parameter,
            value,
            reason: format!("must be between {MIN_LENGTH} m and {MAX_LENGTH} m"),
        });
    }
    Ok(value)
}

/// Checks that `value` is finite, greater than zero and at most `max` (`unit` for the message).
pub(crate) fn positive_at_most(
    parameter: &'static str,
    value: f64,
    max: f64,
    unit: &str,
) -> Result<f64, AnalyticError> {
    positive(parameter, value)?;
    if value > max {
        return Err(AnalyticError::OutOfRange {
            parameter,
            value,
            reason: format!("must not exceed {max} {unit}"),
        });
    }
    Ok(value)
}
