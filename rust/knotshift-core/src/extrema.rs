//! Exact maxima of derivative norms of low-degree splines: the velocity of a cubic is a
//! quadratic spline, its acceleration a linear one ((7)), so on each knot span the maximum is
//! at an end or at a stationary point that can be computed in closed form (per axis) or as a
//! root of a cubic (Euclidean norm of a quadratic vector polynomial).

use crate::bspline::BSpline;
use crate::constraints::{norm_ratio, Norm};
use crate::error::{KnotshiftError, Result};
use nalgebra::DVector;

/// Bisection steps for a root of the Euclidean stationarity cubic on a monotone bracket.
const ROOT_STEPS: usize = 100;

/// The largest `|x^(nu)(t)|` over the domain: one entry per axis for `Norm::Axis`, one entry for
/// `Norm::Euclidean`. Requires `degree - nu <= 2` (so the derivative is at most quadratic) and
/// `nu >= 1`. One-sided limits at knots are included, so a derivative that jumps at a knot of
/// full multiplicity is counted on both sides.
pub fn max_derivative_norm(spline: &BSpline, nu: usize, norm: Norm) -> Result<Vec<f64>> {
    if nu == 0 || nu > spline.degree() || spline.degree() - nu > 2 {
        return Err(KnotshiftError::parameter(
            "nu",
            nu,
            format!(
                "exact maxima need 1 <= nu <= degree and degree - nu <= 2 (degree = {})",
                spline.degree()
            ),
        ));
    }
    let d = spline.dim();
    let der = spline.derivative_n(nu);
    let q = der.degree();
    let knots = der.knots().to_vec();
    let n = der.num_control_points();
    let mut work = vec![0.0; (q + 1) * d];
    let mut val = vec![0.0; d];
    let mut best = vec![0.0f64; if norm == Norm::Axis { d } else { 1 }];
    let mut eval = |s: usize, t: f64, val: &mut Vec<f64>| der.eval_in_span(s, t, &mut work, val);
    for s in q..n {
        let (t0, t1) = (knots[s], knots[s + 1]);
        if t1 <= t0 {
            continue;
        }
        let hs = t1 - t0;
        let mut f0 = vec![0.0; d];
        let mut f1 = vec![0.0; d];
        let mut fm = vec![0.0; d];
        eval(s, t0, &mut f0);
        eval(s, t1, &mut f1);
        eval(s, 0.5 * (t0 + t1), &mut fm);
        // Local quadratic in u in [0, 1]: a + b u + c u^2.
        let a = DVector::from_column_slice(&f0);
        let c = DVector::from_fn(d, |i, _| {
            if q == 2 {
                2.0 * (f1[i] - 2.0 * fm[i] + f0[i])
            } else {
                0.0
            }
        });
        let b = DVector::from_fn(d, |i, _| f1[i] - f0[i] - c[i]);
        let mut candidates = vec![0.0, 1.0];
        match norm {
            Norm::Axis => {
                for i in 0..d {
                    if c[i] != 0.0 {
                        let u = -b[i] / (2.0 * c[i]);
                        if u > 0.0 && u < 1.0 {
                            candidates.push(u);
                        }
                    }
                }
            }
            Norm::Euclidean => {
                if q == 2 {
                    // Roots are scale-invariant: scale so the dot products cannot overflow.
                    let m = a.amax().max(b.amax()).max(c.amax());
                    if m > 0.0 && m.is_finite() {
                        let (a, b, c) = (&a / m, &b / m, &c / m);
                        stationary_points(a.as_slice(), b.as_slice(), c.as_slice(), |u| {
                            candidates.push(u)
                        });
                    }
                }
            }
        }
        for &u in &candidates {
            eval(s, t0 + u * hs, &mut val);
            match norm {
                Norm::Axis => {
                    for i in 0..d {
                        best[i] = best[i].max(val[i].abs());
                    }
                }
                Norm::Euclidean => {
                    // Scaled Euclidean norm (no overflow or underflow of the squares).
                    best[0] = best[0].max(norm_ratio(&val, &[1.0], Norm::Euclidean));
                }
            }
        }
    }
    Ok(best)
}

fn dot(x: &[f64], y: &[f64]) -> f64 {
    let mut s = 0.0;
    for (a, b) in x.iter().zip(y) {
        s += a * b;
    }
    s
}

/// Roots in `(0, 1)` of `g(u) = (a + b u + c u^2) . (b + 2 c u)`, half the derivative of
/// `|a + b u + c u^2|^2`, passed to `out` (at most five).
pub(crate) fn stationary_points(a: &[f64], b: &[f64], c: &[f64], mut out: impl FnMut(f64)) {
    let g0 = dot(a, b);
    let g1 = dot(b, b) + 2.0 * dot(a, c);
    let g2 = 3.0 * dot(b, c);
    let g3 = 2.0 * dot(c, c);
    let g = |u: f64| ((g3 * u + g2) * u + g1) * u + g0;
    // g'(u) = g1 + 2 g2 u + 3 g3 u^2: its roots split [0, 1] into monotone pieces of g.
    let mut cuts = [0.0, 1.0, 2.0, 2.0];
    let mut nc = 2;
    let (qa, qb, qc) = (3.0 * g3, 2.0 * g2, g1);
    if qa != 0.0 {
        let disc = qb * qb - 4.0 * qa * qc;
        if disc >= 0.0 {
            let r = disc.sqrt();
            for u in [(-qb - r) / (2.0 * qa), (-qb + r) / (2.0 * qa)] {
                if u > 0.0 && u < 1.0 {
                    cuts[nc] = u;
                    nc += 1;
                }
            }
        }
    } else if qb != 0.0 {
        let u = -qc / qb;
        if u > 0.0 && u < 1.0 {
            cuts[nc] = u;
            nc += 1;
        }
    }
    let cuts = &mut cuts[..nc];
    cuts.sort_by(|x, y| x.total_cmp(y));
    for w in cuts.windows(2) {
        let (mut lo, mut hi) = (w[0], w[1]);
        let (glo, ghi) = (g(lo), g(hi));
        if glo == 0.0 {
            out(lo);
            continue;
        }
        if glo.signum() == ghi.signum() {
            continue;
        }
        for _ in 0..ROOT_STEPS {
            let mid = 0.5 * (lo + hi);
            if g(mid).signum() == glo.signum() {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        out(0.5 * (lo + hi));
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bspline::OutOfDomain;

    fn dense_max(s: &BSpline, nu: usize, norm: Norm) -> Vec<f64> {
        let (a, b) = s.domain();
        let ts: Vec<f64> = (0..=200_000)
            .map(|k| a + (b - a) * k as f64 / 200_000.0)
            .collect();
        let v = s.evaluate(&ts, nu, OutOfDomain::Error).unwrap();
        let d = s.dim();
        let mut best = vec![0.0f64; if norm == Norm::Axis { d } else { 1 }];
        for row in v.chunks(d) {
            match norm {
                Norm::Axis => (0..d).for_each(|i| best[i] = best[i].max(row[i].abs())),
                Norm::Euclidean => {
                    best[0] = best[0].max(row.iter().map(|x| x * x).sum::<f64>().sqrt())
                }
            }
        }
        best
    }

    #[test]
    fn exact_maxima_match_dense_sampling_and_bound_it() {
        let knots = vec![0., 0., 0., 0., 0.3, 0.7, 1.6, 2.0, 2.0, 2.0, 2.0];
        let cps: Vec<f64> = (0..14)
            .map(|k| ((k * 7 % 11) as f64 * 0.61).sin())
            .collect();
        let s = BSpline::new(3, knots, cps, 2).unwrap();
        for norm in [Norm::Axis, Norm::Euclidean] {
            for nu in 1..=2 {
                let exact = max_derivative_norm(&s, nu, norm).unwrap();
                let dense = dense_max(&s, nu, norm);
                for (e, dm) in exact.iter().zip(&dense) {
                    assert!(*e >= dm - 1e-12, "{norm:?} nu={nu} exact={e} dense={dm}");
                    assert!(
                        *e - dm < 1e-8 * (1.0 + e),
                        "{norm:?} nu={nu} exact={e} dense={dm}"
                    );
                }
            }
        }
    }
}
