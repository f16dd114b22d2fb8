//! The velocity-only quadratic spline of section 2, solved in closed form by (12).
//!
//! For a quadratic spline with control points `x_0..x_N` and knots `t_0..t_{N+3}`, the velocity
//! is the piecewise linear spline with coefficients `2 (x_j - x_{j-1}) / (t_{j+2} - t_j)`, so
//! `|v| <= V` everywhere iff `t_{j+2} - t_j >= c_j = 2 |x_j - x_{j-1}| / V` for `j = 1..N`.
//! (The paper writes the factor as 3, the cubic's; for the quadratic it is 2.) Choosing every
//! knot as small as the constraints allow, (12)
//! `t_{j+2} = max(t_{j+1}, t_j + c_j)`, is the componentwise smallest feasible knot vector,
//! hence time optimal. The clamped end takes the larger of the last two constraints.

use crate::bspline::BSpline;
use crate::constraints::{check_bound, norm_ratio, Norm};
use crate::error::{KnotshiftError, Result};
use crate::plan::dedupe_points;

/// Plans the velocity-only quadratic spline through `points` (row-major `m x dim`, `m >= 2`;
/// identical consecutive rows merged; with two points a midpoint is inserted, since a clamped
/// quadratic needs three control points). The start and end are *not* at rest: a velocity-only
/// model jumps to speed. Interior knots may be double (the velocity may jump there).
pub fn plan_quadratic(points: &[f64], dim: usize, vmax: &[f64], norm: Norm) -> Result<BSpline> {
    let v = check_bound("vmax", vmax, norm, dim)?;
    let (mut x, _, _) = dedupe_points(points, dim)?;
    if x.len() == 2 * dim {
        let mid: Vec<f64> = (0..dim).map(|i| 0.5 * (x[i] + x[dim + i])).collect();
        x.splice(dim..dim, mid);
    }
    let big_n = x.len() / dim - 1;
    let mut delta = vec![0.0; dim];
    let mut c = |j: usize| {
        for (i, dv) in delta.iter_mut().enumerate() {
            *dv = x[j * dim + i] - x[(j - 1) * dim + i];
        }
        2.0 * norm_ratio(&delta, &v, norm)
    };
    let mut t = vec![0.0f64; big_n + 4];
    for j in 1..=big_n - 2 {
        t[j + 2] = t[j + 1].max(t[j] + c(j));
    }
    let end = (t[big_n - 1] + c(big_n - 1)).max(t[big_n] + c(big_n));
    t[big_n + 1..].fill(end);
    if !end.is_finite() {
        return Err(KnotshiftError::parameter(
            "vmax",
            format!("{vmax:?}"),
            format!("the motion's duration overflows ({end:?} s): the path is too long for this velocity bound; rescale the path or the bound"),
        ));
    }
    BSpline::new(2, t, x, dim)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::extrema::max_derivative_norm;

    #[test]
    fn straight_line_at_full_speed() {
        let s = plan_quadratic(&[0.0, 3.0], 1, &[2.0], Norm::Axis).unwrap();
        assert!((s.domain().1 - 1.5).abs() < 1e-15);
        let vmax = max_derivative_norm(&s, 1, Norm::Axis).unwrap();
        assert!((vmax[0] - 2.0).abs() < 1e-12);
    }

    #[test]
    fn every_velocity_coefficient_is_at_most_v_and_some_bind() {
        let pts = [0.0, 0.0, 1.0, 0.5, 1.5, 2.0, 3.0, 2.0, 3.2, 2.1];
        let s = plan_quadratic(&pts, 2, &[1.0, 0.5], Norm::Axis).unwrap();
        let vmax = max_derivative_norm(&s, 1, Norm::Axis).unwrap();
        assert!(vmax[0] <= 1.0 + 1e-12 && vmax[1] <= 0.5 + 1e-12);
        assert!(vmax[0] > 1.0 - 1e-12 || vmax[1] > 0.5 - 1e-12);
    }
}
