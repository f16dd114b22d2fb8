//! Output integrity: re-check a planned motion from its coefficients, independently of how it
//! was planned. The velocity maximum is exact (the velocity of a cubic is a quadratic spline,
//! [`crate::extrema`]), the acceleration maximum exact by (7), rest is evaluated at both ends.

use crate::bspline::{BSpline, OutOfDomain};
use crate::constraints::{Limits, Norm};
use crate::error::{KnotshiftError, Result};
use crate::extrema::max_derivative_norm;

/// Relative slack of a bound in [`verify`]: the planner's own checks are exact on the knot
/// intervals; absolute knots add rounding of a few ulps.
pub const VERIFY_SLACK: f64 = 1e-9;

/// What [`verify`] found.
#[derive(Debug, Clone, PartialEq)]
pub struct VerifyReport {
    /// Largest `|x'(t)| / V` over the motion (exact), over axes.
    pub velocity_ratio: f64,
    /// Largest `|x''(t)| / A` over the motion (exact), over axes.
    pub acceleration_ratio: f64,
    /// Exact `max |x'''| / J` (worst axis); 0 without a jerk bound.
    pub jerk_ratio: f64,
    /// Largest velocity and acceleration norm at the two ends.
    pub rest_residual: f64,
    /// Shortest interior knot interval.
    pub min_interval: f64,
    /// Every knot and control point finite.
    pub finite: bool,
    /// Everything within its rule.
    pub ok: bool,
    /// One line per broken rule.
    pub problems: Vec<String>,
}

/// Exact `max |x'''| / J` of a cubic (the jerk is constant on each span: from the third
/// derivative's coefficients); infinite if one is not a number. Precondition: `limits` has a
/// jerk bound.
pub fn jerk_ratio_of(spline: &BSpline, limits: &Limits) -> f64 {
    let x3 = &spline.derivative_control_points()[2];
    let d = spline.dim();
    let mut m = 0.0f64;
    for row in x3.chunks(d) {
        let r = limits.jerk_ratio(row);
        if r > m || r.is_nan() {
            m = if r.is_nan() { f64::INFINITY } else { r };
        }
    }
    m
}

/// The `eta` of [`verify`] must be a positive finite number (as [`crate::plan`]'s): a NaN
/// would pass every comparison.
pub fn check_eta(eta: f64) -> Result<()> {
    if eta.is_finite() && eta > 0.0 {
        Ok(())
    } else {
        Err(KnotshiftError::parameter(
            "eta",
            eta,
            "must be a positive finite number (seconds)",
        ))
    }
}

/// Re-checks a cubic motion: finite, interior knots strictly increasing (C2), every interval
/// at least `eta` (if given, to rounding of the absolute knots), at rest at both ends, every
/// velocity and acceleration within `limits` to `1 + VERIFY_SLACK`.
pub fn verify(spline: &BSpline, limits: &Limits, eta: Option<f64>) -> VerifyReport {
    let mut problems = Vec::new();
    let finite = spline
        .knots()
        .iter()
        .chain(spline.control_points())
        .all(|v| v.is_finite());
    if !finite {
        problems.push("a knot or control point is not finite".to_string());
    }
    let k = spline.knots();
    let p = spline.degree();
    let n = spline.num_control_points();
    let (t0, t1) = spline.domain();
    let mut min_interval = f64::INFINITY;
    for i in p..n {
        let h = k[i + 1] - k[i];
        min_interval = min_interval.min(h);
        if h <= 0.0 {
            problems.push(format!(
                "knots[{}] = {:?} repeats knots[{i}]: the motion is not C2 there",
                i + 1,
                k[i + 1]
            ));
        }
    }
    if let Some(eta) = eta {
        if min_interval < eta - 8.0 * f64::EPSILON * t1.abs().max(1.0) {
            problems.push(format!(
                "shortest knot interval {min_interval:?} is below eta = {eta:?}"
            ));
        }
    }
    let ratio = |maxima: Vec<f64>, lim: &[f64], factor: f64| -> f64 {
        match limits.norm {
            Norm::Axis => maxima
                .iter()
                .zip(lim)
                .map(|(m, l)| m / (factor * l))
                .fold(0.0, f64::max),
            Norm::Euclidean => maxima[0] / (factor * lim[0]),
        }
    };
    let velocity_ratio = match max_derivative_norm(spline, 1, limits.norm) {
        Ok(m) => ratio(m, &limits.vlim, 3.0),
        Err(e) => {
            problems.push(format!("velocity maximum: {e}"));
            f64::NAN
        }
    };
    let acceleration_ratio = match max_derivative_norm(spline, 2, limits.norm) {
        Ok(m) => ratio(m, &limits.alim, 6.0),
        Err(e) => {
            problems.push(format!("acceleration maximum: {e}"));
            f64::NAN
        }
    };
    // The jerk is constant on each span: exact from the third derivative coefficients.
    let jerk_ratio = match &limits.jlim {
        None => 0.0,
        Some(_) if spline.degree() != 3 => {
            problems.push("a jerk bound needs a cubic".to_string());
            f64::NAN
        }
        Some(_) => jerk_ratio_of(spline, limits),
    };
    if jerk_ratio.is_nan() || jerk_ratio > 1.0 + VERIFY_SLACK {
        problems.push(format!("jerk reaches {jerk_ratio:?} of its bound"));
    }
    if velocity_ratio.is_nan() || velocity_ratio > 1.0 + VERIFY_SLACK {
        problems.push(format!("velocity reaches {velocity_ratio:?} of its bound"));
    }
    if acceleration_ratio.is_nan() || acceleration_ratio > 1.0 + VERIFY_SLACK {
        problems.push(format!(
            "acceleration reaches {acceleration_ratio:?} of its bound"
        ));
    }
    let mut rest_residual = 0.0f64;
    for nu in 1..=2 {
        if let Ok(v) = spline.evaluate(&[t0, t1], nu, OutOfDomain::Error) {
            rest_residual = v.iter().fold(rest_residual, |m, x| m.max(x.abs()));
        }
    }
    if rest_residual.is_nan() || rest_residual > 1e-12 {
        problems.push(format!(
            "not at rest at the ends: |v| or |a| = {rest_residual:?}"
        ));
    }
    VerifyReport {
        velocity_ratio,
        acceleration_ratio,
        jerk_ratio,
        rest_residual,
        min_interval,
        finite,
        ok: problems.is_empty(),
        problems,
    }
}
