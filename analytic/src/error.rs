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
