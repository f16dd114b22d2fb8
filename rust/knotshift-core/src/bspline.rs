//! Clamped B-spline curves in any dimension: validation, de Boor evaluation, the derivative
//! control points of the paper's equations (5) and (6) (and the jerk coefficients), and the
//! Greville abscissae.
//!
//! Notation as in the paper: control points `x_0..x_N` (`n = N + 1` of them), knots
//! `t_0..t_{N+p+1}` for degree `p` (the paper's cubic case is `p = 3`, knots `t_0..t_{N+4}`).

use crate::error::{check_finite_matrix, check_finite_vector, KnotshiftError, Result};

/// What to do with an evaluation time outside `[t_p, t_{N+1}]`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum OutOfDomain {
    /// Reject it with [`KnotshiftError::Domain`].
    Error,
    /// Hold the end state: the position of the nearer end, all derivatives zero (a trajectory at
    /// rest before its start and after its end).
    Hold,
}

/// A clamped B-spline curve `x(t) = sum_j x_j N_j^p(t | T)` in `R^d`.
///
/// Invariants (checked by [`BSpline::new`]): `knots.len() == n + p + 1`, `n >= p + 1`, knots finite
/// and non-decreasing, the first `p + 1` and the last `p + 1` knots equal (and no more than that),
/// `t_p < t_n`, every interior knot of multiplicity `<= p`, control points finite.
#[derive(Debug, Clone, PartialEq)]
pub struct BSpline {
    degree: usize,
    dim: usize,
    knots: Vec<f64>,
    /// Row-major `n x dim`.
    control_points: Vec<f64>,
}

/// Largest degree accepted by [`BSpline::new`].
pub const MAX_DEGREE: usize = 7;

impl BSpline {
    /// Validates and builds a clamped spline of degree `degree` from `knots` and the row-major
    /// `n x dim` array `control_points`.
    pub fn new(
        degree: usize,
        knots: Vec<f64>,
        control_points: Vec<f64>,
        dim: usize,
    ) -> Result<Self> {
        if degree == 0 || degree > MAX_DEGREE {
            return Err(KnotshiftError::parameter(
                "degree",
                degree,
                format!("must be between 1 and {MAX_DEGREE}"),
            ));
        }
        if dim == 0 {
            return Err(KnotshiftError::shape(
                "control_points",
                "must have at least one column (dimension d >= 1)",
            ));
        }
        if !control_points.len().is_multiple_of(dim) {
            return Err(KnotshiftError::shape(
                "control_points",
                format!(
                    "length {} is not a multiple of d = {dim}",
                    control_points.len()
                ),
            ));
        }
        let n = control_points.len() / dim;
        if n < degree + 1 {
            return Err(KnotshiftError::shape(
                "control_points",
                format!(
                    "has {n} rows; a clamped spline of degree {degree} needs at least {}",
                    degree + 1
                ),
            ));
        }
        if knots.len() != n + degree + 1 {
            return Err(KnotshiftError::shape(
                "knots",
                format!(
                    "has length {}; {n} control points of degree {degree} need n + p + 1 = {} knots",
                    knots.len(),
                    n + degree + 1
                ),
            ));
        }
        check_finite_vector("knots", &knots)?;
        check_finite_matrix("control_points", &control_points, dim)?;
        validate_clamped_knots(&knots, degree)?;
        Ok(BSpline {
            degree,
            dim,
            knots,
            control_points,
        })
    }

    /// Builds without validation; used for derivative splines, whose knot vectors may carry an
    /// interior multiplicity of `p + 1` (a jump of the derivative) where the parent had `p`.
    pub(crate) fn from_parts_unchecked(
        degree: usize,
        knots: Vec<f64>,
        control_points: Vec<f64>,
        dim: usize,
    ) -> Self {
        BSpline {
            degree,
            dim,
            knots,
            control_points,
        }
    }

    /// Degree `p`.
    pub fn degree(&self) -> usize {
        self.degree
    }
    /// Dimension `d` of the control points.
    pub fn dim(&self) -> usize {
        self.dim
    }
    /// Number of control points `n = N + 1`.
    pub fn num_control_points(&self) -> usize {
        self.control_points.len() / self.dim
    }
    /// The knot vector `t_0..t_{N+p+1}`.
    pub fn knots(&self) -> &[f64] {
        &self.knots
    }
    /// The control points, row-major `n x d`.
    pub fn control_points(&self) -> &[f64] {
        &self.control_points
    }
    /// Control point `x_k`.
    pub fn control_point(&self, k: usize) -> &[f64] {
        &self.control_points[k * self.dim..(k + 1) * self.dim]
    }
    /// The control points as an `n x d` nalgebra matrix (a copy).
    pub fn control_points_matrix(&self) -> nalgebra::DMatrix<f64> {
        nalgebra::DMatrix::from_row_slice(self.num_control_points(), self.dim, &self.control_points)
    }
    /// Domain `[t_p, t_{N+1}]`.
    pub fn domain(&self) -> (f64, f64) {
        (
            self.knots[self.degree],
            self.knots[self.num_control_points()],
        )
    }

    /// The derivative as a spline of degree `p - 1` on the knots `t_1..t_{N+p}` (standard
    /// normalisation: coefficient `p (x_{j+1} - x_j) / (t_{j+p+1} - t_{j+1})`; a zero-length
    /// support gives a zero coefficient). The derivative of a degree-0 spline is zero.
    pub fn derivative(&self) -> BSpline {
        let p = self.degree;
        let d = self.dim;
        let n = self.num_control_points();
        if p == 0 {
            return BSpline::from_parts_unchecked(
                0,
                self.knots.clone(),
                vec![0.0; self.control_points.len()],
                d,
            );
        }
        let mut coef = vec![0.0; (n - 1) * d];
        for j in 0..n - 1 {
            let den = self.knots[j + p + 1] - self.knots[j + 1];
            if den > 0.0 {
                let f = p as f64 / den;
                for i in 0..d {
                    coef[j * d + i] =
                        f * (self.control_points[(j + 1) * d + i] - self.control_points[j * d + i]);
                }
            }
        }
        BSpline::from_parts_unchecked(p - 1, self.knots[1..self.knots.len() - 1].to_vec(), coef, d)
    }

    /// The `nu`-th derivative spline (`nu = 0` is a copy of `self`).
    pub fn derivative_n(&self, nu: usize) -> BSpline {
        let mut s = self.clone();
        for _ in 0..nu.min(self.degree + 1) {
            s = s.derivative();
        }
        s
    }

    /// The paper's derivative control points: for `m = 1..=p`, `x^(m)_j` for `j = m..=N`,
    /// `x^(m)_j = (x^(m-1)_j - x^(m-1)_{j-1}) / (t_{j+p+1-m} - t_j)` with `x^(0) = x`.
    /// For the cubic this is (5) (`m = 1`), (6) (`m = 2`) and the jerk coefficients (`m = 3`):
    /// `x' = 3 sum x^(1)_j N_j^2`, `x'' = 6 sum x^(2)_j N_j^1`, `x''' = 6 x^(3)_j` on
    /// `[t_j, t_{j+1})`. Entry `m - 1` of the result is row-major `(N + 1 - m) x d`, row `r` holding
    /// `x^(m)_{m + r}`. A zero denominator (a knot of full multiplicity) gives a zero row.
    pub fn derivative_control_points(&self) -> Vec<Vec<f64>> {
        let p = self.degree;
        let d = self.dim;
        let n = self.num_control_points();
        let mut out = Vec::with_capacity(p);
        let mut prev: Vec<f64> = self.control_points.clone(); // x^(0)_j, j = 0..N, row r <-> j = r
        for m in 1..=p {
            // prev row r <-> j = m - 1 + r; new row r <-> j = m + r.
            let rows = n - m;
            let mut cur = vec![0.0; rows * d];
            for r in 0..rows {
                let j = m + r;
                let den = self.knots[j + p + 1 - m] - self.knots[j];
                if den > 0.0 {
                    for i in 0..d {
                        cur[r * d + i] = (prev[(r + 1) * d + i] - prev[r * d + i]) / den;
                    }
                }
            }
            out.push(cur.clone());
            prev = cur;
        }
        out
    }

    /// Greville abscissae `xi_j = (t_{j+1} + ... + t_{j+p}) / p`, `j = 0..=N`.
    pub fn greville(&self) -> Vec<f64> {
        let p = self.degree;
        (0..self.num_control_points())
            .map(|j| self.knots[j + 1..=j + p].iter().sum::<f64>() / p as f64)
            .collect()
    }

    /// Index `s` of the knot span `[t_s, t_{s+1})` holding `t` (the last non-empty span for
    /// `t = t_{N+1}`). Precondition: `t` inside the domain.
    pub fn find_span(&self, t: f64) -> usize {
        let p = self.degree;
        let n = self.num_control_points();
        // First index in p+1..=n whose knot is > t, minus one.
        let k = &self.knots[p + 1..=n];
        let pos = k.partition_point(|&x| x <= t);
        let s = p + pos;
        s.min(n - 1)
    }

    /// De Boor's algorithm at `t` in the domain, writing `x(t)` into `out` (length `d`). `work`
    /// is scratch space of length at least `(p + 1) d`.
    pub fn eval_into(&self, t: f64, work: &mut [f64], out: &mut [f64]) {
        self.eval_in_span(self.find_span(t), t, work, out);
    }

    /// De Boor's algorithm with the polynomial piece of span `s` (`p <= s < n`), which may be
    /// evaluated beyond the span (used for one-sided limits at knots).
    pub fn eval_in_span(&self, s: usize, t: f64, work: &mut [f64], out: &mut [f64]) {
        let p = self.degree;
        let d = self.dim;
        for r in 0..=p {
            let src = &self.control_points[(s - p + r) * d..(s - p + r + 1) * d];
            work[r * d..(r + 1) * d].copy_from_slice(src);
        }
        for level in 1..=p {
            for r in (level..=p).rev() {
                let i = s - p + r;
                let left = self.knots[i];
                let right = self.knots[i + p + 1 - level];
                let den = right - left;
                let alpha = if den > 0.0 { (t - left) / den } else { 0.0 };
                for c in 0..d {
                    work[r * d + c] =
                        (1.0 - alpha) * work[(r - 1) * d + c] + alpha * work[r * d + c];
                }
            }
        }
        out.copy_from_slice(&work[p * d..(p + 1) * d]);
    }

    /// Evaluates the `nu`-th derivative at every time in `ts`; returns row-major `len(ts) x d`.
    /// Times outside the domain follow `mode`; NaN times are always rejected.
    pub fn evaluate(&self, ts: &[f64], nu: usize, mode: OutOfDomain) -> Result<Vec<f64>> {
        let (a, b) = self.domain();
        for (index, &value) in ts.iter().enumerate() {
            if value.is_nan() {
                return Err(KnotshiftError::Domain {
                    index,
                    value,
                    rule: "evaluation times must not be NaN".into(),
                });
            }
            if mode == OutOfDomain::Error && (value < a || value > b) {
                return Err(KnotshiftError::Domain {
                    index,
                    value,
                    rule: format!("outside the spline's domain [{a:?}, {b:?}]"),
                });
            }
        }
        let d = self.dim;
        let mut out = vec![0.0; ts.len() * d];
        if nu > self.degree {
            return Ok(out);
        }
        let deriv = self.derivative_n(nu);
        let mut work = vec![0.0; (deriv.degree + 1) * d];
        for (k, &t) in ts.iter().enumerate() {
            let row = &mut out[k * d..(k + 1) * d];
            if t < a || t > b {
                // Hold: position of the nearer end, derivatives zero.
                if nu == 0 {
                    let idx = if t < a {
                        0
                    } else {
                        self.num_control_points() - 1
                    };
                    row.copy_from_slice(self.control_point(idx));
                }
                continue;
            }
            deriv.eval_into(t, &mut work, row);
        }
        Ok(out)
    }
}

/// Boehm's knot insertion: the same curve with the knot `u` added once (`knots[p] <= u <
/// knots[n]`). Returns the new knots and row-major control points.
pub fn insert_knot(knots: &[f64], cps: &[f64], d: usize, p: usize, u: f64) -> (Vec<f64>, Vec<f64>) {
    let n = cps.len() / d;
    // Span s: knots[s] <= u < knots[s + 1], the rightmost such s (so s - p + 1.. covers u).
    let s = knots
        .partition_point(|&t| t <= u)
        .saturating_sub(1)
        .min(n - 1);
    let mut out = Vec::with_capacity(cps.len() + d);
    for i in 0..=n {
        if i + p <= s {
            out.extend_from_slice(&cps[i * d..(i + 1) * d]);
        } else if i > s {
            out.extend_from_slice(&cps[(i - 1) * d..i * d]);
        } else {
            let alpha = (u - knots[i]) / (knots[i + p] - knots[i]);
            for c in 0..d {
                out.push((1.0 - alpha) * cps[(i - 1) * d + c] + alpha * cps[i * d + c]);
            }
        }
    }
    let mut k = knots.to_vec();
    k.insert(s + 1, u);
    (k, out)
}

/// The curve restricted to `[lo, hi]` (both inside the domain, `lo < hi`) as a clamped spline of
/// the same degree, by inserting `lo` and `hi` until each has multiplicity `p` and cutting there.
/// The input need not be clamped (a window of a longer spline: knots `t_{a-p}..t_{b+p+1}`,
/// control points `x_{a-p}..x_b`, domain `[t_a, t_{b+1}]`).
pub fn restrict(
    knots: &[f64],
    cps: &[f64],
    d: usize,
    p: usize,
    lo: f64,
    hi: f64,
) -> Result<BSpline> {
    let n = cps.len() / d.max(1);
    if d == 0 || !cps.len().is_multiple_of(d) || n < p + 1 || knots.len() != n + p + 1 {
        return Err(KnotshiftError::shape(
            "knots",
            format!(
                "{} knots for {n} control points of degree {p}: need n + p + 1",
                knots.len()
            ),
        ));
    }
    check_finite_vector("knots", knots)?;
    check_finite_matrix("control_points", cps, d)?;
    if let Some(i) = (1..knots.len()).find(|&i| knots[i] < knots[i - 1]) {
        return Err(KnotshiftError::Knot {
            index: i,
            value: knots[i],
            rule: "knots must be non-decreasing".into(),
        });
    }
    let (a, b) = (knots[p], knots[n]);
    if !(lo.is_finite() && hi.is_finite() && a <= lo && lo < hi && hi <= b) {
        return Err(KnotshiftError::parameter(
            "lo, hi",
            format!("{lo:?}, {hi:?}"),
            format!("need {a:?} <= lo < hi <= {b:?} (the spline's base interval)"),
        ));
    }
    let (mut k, mut c) = (knots.to_vec(), cps.to_vec());
    for u in [lo, hi] {
        while k.iter().filter(|&&t| t == u).count() < p {
            let (k2, c2) = insert_knot(&k, &c, d, p, u);
            k = k2;
            c = c2;
        }
    }
    // Left cut at hi.
    let r0 = k.iter().position(|&t| t == hi).expect("hi was inserted");
    let mut kl: Vec<f64> = k[..r0 + p].to_vec();
    kl.push(hi);
    let cl = c[..r0 * d].to_vec();
    // Right cut at lo.
    let r1 = kl.iter().rposition(|&t| t == lo).expect("lo was inserted");
    let mut kr = vec![lo];
    kr.extend_from_slice(&kl[r1 + 1 - p..]);
    let cr = cl[(r1 - p) * d..].to_vec();
    BSpline::new(p, kr, cr, d)
}

/// Checks the knot rules of a clamped spline of degree `p` (see [`BSpline`]).
pub fn validate_clamped_knots(knots: &[f64], p: usize) -> Result<()> {
    let len = knots.len();
    for i in 1..len {
        if knots[i] < knots[i - 1] {
            return Err(KnotshiftError::Knot {
                index: i,
                value: knots[i],
                rule: format!(
                    "knots must be non-decreasing, but knots[{}] = {:?}",
                    i - 1,
                    knots[i - 1]
                ),
            });
        }
    }
    for i in 1..=p {
        if knots[i] != knots[0] {
            return Err(KnotshiftError::Knot {
                index: i,
                value: knots[i],
                rule: format!(
                    "the first p + 1 = {} knots must be equal (clamped start) to knots[0] = {:?}",
                    p + 1,
                    knots[0]
                ),
            });
        }
        if knots[len - 1 - i] != knots[len - 1] {
            return Err(KnotshiftError::Knot {
                index: len - 1 - i,
                value: knots[len - 1 - i],
                rule: format!(
                    "the last p + 1 = {} knots must be equal (clamped end) to knots[{}] = {:?}",
                    p + 1,
                    len - 1,
                    knots[len - 1]
                ),
            });
        }
    }
    if knots[p + 1] == knots[p] {
        return Err(KnotshiftError::Knot {
            index: p + 1,
            value: knots[p + 1],
            rule: format!(
                "the start knot may appear at most p + 1 = {} times (knots must increase after the clamped start)",
                p + 1
            ),
        });
    }
    if knots[len - p - 2] == knots[len - p - 1] {
        return Err(KnotshiftError::Knot {
            index: len - p - 2,
            value: knots[len - p - 2],
            rule: format!(
                "the end knot may appear at most p + 1 = {} times (knots must increase before the clamped end)",
                p + 1
            ),
        });
    }
    // Interior multiplicity <= p.
    let mut run = 1;
    for i in p + 2..len - p - 1 {
        if knots[i] == knots[i - 1] {
            run += 1;
            if run > p {
                return Err(KnotshiftError::Knot {
                    index: i,
                    value: knots[i],
                    rule: format!("interior knot multiplicity must be at most p = {p}"),
                });
            }
        } else {
            run = 1;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn binom(n: usize, k: usize) -> f64 {
        (0..k).fold(1.0, |acc, i| acc * (n - i) as f64 / (i + 1) as f64)
    }

    #[test]
    fn single_segment_is_bernstein() {
        // Closed form: with only the clamped end knots the spline is a Bezier curve.
        let cps = vec![0.0, 1.0, 3.0, 2.0, 4.0, -1.0, 5.0, 0.5];
        let s = BSpline::new(3, vec![0., 0., 0., 0., 2., 2., 2., 2.], cps.clone(), 2).unwrap();
        for k in 0..=20 {
            let t = 2.0 * k as f64 / 20.0;
            let u = t / 2.0;
            let got = s.evaluate(&[t], 0, OutOfDomain::Error).unwrap();
            for c in 0..2 {
                let want: f64 = (0..4)
                    .map(|j| {
                        binom(3, j)
                            * u.powi(j as i32)
                            * (1. - u).powi(3 - j as i32)
                            * cps[j * 2 + c]
                    })
                    .sum();
                assert!(
                    (got[c] - want).abs() < 1e-14,
                    "t={t} c={c} got={} want={want}",
                    got[c]
                );
            }
        }
    }

    #[test]
    fn derivatives_match_finite_differences() {
        let knots = vec![0., 0., 0., 0., 0.3, 1.1, 1.5, 2.0, 2.0, 2.0, 2.0];
        let cps: Vec<f64> = (0..7).map(|k| ((k * k) as f64 * 0.37).sin()).collect();
        let s = BSpline::new(3, knots, cps, 1).unwrap();
        let h = 1e-6;
        for &t in &[0.1, 0.5, 0.9, 1.3, 1.7, 1.95] {
            for nu in 1..=3 {
                let f = |x: f64| s.evaluate(&[x], nu - 1, OutOfDomain::Error).unwrap()[0];
                let fd = (f(t + h) - f(t - h)) / (2.0 * h);
                let d = s.evaluate(&[t], nu, OutOfDomain::Error).unwrap()[0];
                assert!(
                    (fd - d).abs() < 1e-5 * (1.0 + d.abs()),
                    "t={t} nu={nu} fd={fd} d={d}"
                );
            }
        }
    }

    #[test]
    fn paper_derivative_points_reproduce_derivatives() {
        // x'' = 6 sum x^(2)_j N^1_j: at the knot t_{j+1} the hat N^1_j is 1.
        let knots = vec![0., 0., 0., 0., 0.4, 0.9, 1.6, 2.0, 2.0, 2.0, 2.0];
        let cps: Vec<f64> = (0..7).map(|k| (k as f64 * 0.9).cos()).collect();
        let s = BSpline::new(3, knots.clone(), cps, 1).unwrap();
        let dcp = s.derivative_control_points();
        let x2 = &dcp[1];
        for (r, v) in x2.iter().enumerate() {
            let j = 2 + r;
            let acc = s.evaluate(&[knots[j + 1]], 2, OutOfDomain::Error).unwrap()[0];
            assert!((acc - 6.0 * v).abs() < 1e-12, "j={j}");
        }
        // Jerk: 6 x^(3)_j on [t_j, t_{j+1}).
        let x3 = &dcp[2];
        for j in 3..=6 {
            let mid = 0.5 * (knots[j] + knots[j + 1]);
            let jerk = s.evaluate(&[mid], 3, OutOfDomain::Error).unwrap()[0];
            assert!((jerk - 6.0 * x3[j - 3]).abs() < 1e-10, "j={j}");
        }
    }

    #[test]
    fn rejects_bad_knots() {
        let cps = vec![0.0; 5];
        let bad = |k: Vec<f64>| BSpline::new(3, k, cps.clone(), 1).unwrap_err();
        assert!(matches!(
            bad(vec![0., 0., 0., 0., 0.5, 0.4, 1., 1., 1.]),
            KnotshiftError::Knot { index: 5, .. }
        ));
        assert!(matches!(
            bad(vec![0., 0., 0., 0.1, 0.5, 1., 1., 1., 1.]),
            KnotshiftError::Knot { index: 3, .. }
        ));
        assert!(matches!(
            bad(vec![0., 0., 0., 0., 0., 1., 1., 1., 1.]),
            KnotshiftError::Knot { index: 4, .. }
        ));
        assert!(matches!(
            bad(vec![0., 0., 0., 0., f64::NAN, 1., 1., 1., 1.]),
            KnotshiftError::NonFinite { .. }
        ));
        assert!(matches!(
            bad(vec![0., 0., 0., 0., 1., 1., 1.]),
            KnotshiftError::Shape { .. }
        ));
    }

    #[test]
    fn restriction_is_the_same_curve() {
        let knots = vec![0., 0., 0., 0., 0.4, 0.9, 1.6, 2.2, 3.0, 3.0, 3.0, 3.0];
        let cps: Vec<f64> = (0..16).map(|k| ((k * 5 % 7) as f64 * 0.8).sin()).collect();
        let s = BSpline::new(3, knots.clone(), cps.clone(), 2).unwrap();
        for (lo, hi) in [(0.0, 3.0), (0.4, 2.2), (0.0, 0.9), (1.6, 3.0), (0.5, 1.2)] {
            let r = restrict(&knots, &cps, 2, 3, lo, hi).unwrap();
            assert_eq!(r.domain(), (lo, hi));
            for k in 0..=50 {
                let t = lo + (hi - lo) * k as f64 / 50.0;
                for nu in 0..=2 {
                    let a = s.evaluate(&[t], nu, OutOfDomain::Error).unwrap();
                    let b = r.evaluate(&[t], nu, OutOfDomain::Error).unwrap();
                    for c in 0..2 {
                        assert!((a[c] - b[c]).abs() < 1e-12, "lo={lo} hi={hi} t={t} nu={nu}");
                    }
                }
            }
        }
    }

    #[test]
    fn greville_of_uniform_clamped() {
        let s = BSpline::new(3, vec![0., 0., 0., 0., 1., 2., 2., 2., 2.], vec![0.0; 5], 1).unwrap();
        let g = s.greville();
        let want = [0.0, 1.0 / 3.0, 1.0, 5.0 / 3.0, 2.0];
        for (a, b) in g.iter().zip(want) {
            assert!((a - b).abs() < 1e-15);
        }
    }
}
