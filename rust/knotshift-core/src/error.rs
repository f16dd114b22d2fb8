//! Typed errors of the core. Every message names the argument, the index (where there is one),
//! the offending value and the rule it breaks, so that the binding can pass it on unchanged.

use thiserror::Error;

/// Every way an input can be rejected. The binding maps each variant to one Python exception
/// class (all subclasses of `knotshift.KnotshiftError`, itself a `ValueError`).
#[derive(Debug, Clone, PartialEq, Error)]
pub enum KnotshiftError {
    /// Wrong rank, wrong length, too few rows, mismatched lengths.
    #[error("{arg}: {rule}")]
    Shape { arg: &'static str, rule: String },

    /// NaN or infinity where a finite number is required.
    #[error("{arg}[{index}] = {value:?}: must be finite (NaN and inf are not allowed)")]
    NonFinite {
        arg: &'static str,
        index: String,
        value: f64,
    },

    /// A velocity, acceleration or jerk bound that is not a positive finite number.
    #[error("{arg}[{index}] = {value:?}: {rule}")]
    Bound {
        arg: &'static str,
        index: usize,
        value: f64,
        rule: &'static str,
    },

    /// A scalar option (eta, eps, tolerance, norm, degree, nu, dt, ...) out of its range.
    #[error("{arg} = {value}: {rule}")]
    Parameter {
        arg: &'static str,
        value: String,
        rule: String,
    },

    /// A knot vector that is not valid for a clamped B-spline.
    #[error("knots[{index}] = {value:?}: {rule}")]
    Knot {
        index: usize,
        value: f64,
        rule: String,
    },

    /// A Cartesian point the arm cannot reach: out of its reach, or needing a joint angle
    /// outside the joint limits (outside the working area, [`crate::kinematics`]).
    #[error("{arg}[{index}] = ({x:?}, {y:?}): {rule}")]
    Reach {
        arg: &'static str,
        index: usize,
        x: f64,
        y: f64,
        rule: String,
    },

    /// An evaluation time outside the spline's domain.
    #[error("t[{index}] = {value:?}: {rule}")]
    Domain {
        index: usize,
        value: f64,
        rule: String,
    },
}

/// Result alias of the core.
pub type Result<T> = std::result::Result<T, KnotshiftError>;

impl KnotshiftError {
    pub(crate) fn parameter(
        arg: &'static str,
        value: impl ToString,
        rule: impl Into<String>,
    ) -> Self {
        KnotshiftError::Parameter {
            arg,
            value: value.to_string(),
            rule: rule.into(),
        }
    }

    pub(crate) fn shape(arg: &'static str, rule: impl Into<String>) -> Self {
        KnotshiftError::Shape {
            arg,
            rule: rule.into(),
        }
    }
}

/// Checks that every entry of a row-major `rows x cols` array is finite.
pub(crate) fn check_finite_matrix(arg: &'static str, data: &[f64], cols: usize) -> Result<()> {
    match data.iter().position(|v| !v.is_finite()) {
        None => Ok(()),
        Some(p) => Err(KnotshiftError::NonFinite {
            arg,
            index: format!("{}, {}", p / cols.max(1), p % cols.max(1)),
            value: data[p],
        }),
    }
}

/// Checks that every entry of a vector is finite.
pub(crate) fn check_finite_vector(arg: &'static str, data: &[f64]) -> Result<()> {
    match data.iter().position(|v| !v.is_finite()) {
        None => Ok(()),
        Some(p) => Err(KnotshiftError::NonFinite {
            arg,
            index: p.to_string(),
            value: data[p],
        }),
    }
}
