//! The constraints of problem (8): velocity through the control polygon of the derivative,
//! `3 |x^(1)_k| <= V` (k = 1..N, eq. (5)), and acceleration, exact by (7),
//! `6 |x^(2)_k| <= A` (k = 2..N, eq. (6)).
//!
//! The planner keeps the knots as *intervals* `h[i] = t_{i+1} - t_i` (`h.len() == N + 4`,
//! zero for the clamped ends `i < 3` and `i > N`), so that shrinking one interval translates
//! every later knot for free (NOTES 3). A knot difference is the left-to-right sum of the
//! intervals between; the NumPy reference sums in the same order, so both agree bit for bit.
//!
//! Every constraint is reported as a *ratio* value / bound: feasible means `ratio <= 1`.
//!
//! An optional jerk bound `J` (beyond the paper): the cubic's jerk is constant on each span,
//! `x'''(t) = 6 x^(3)_k` on `[t_k, t_{k+1}]` with `x^(3)_k = (x^(2)_k - x^(2)_{k-1}) / h_k`
//! (`k = 3..=N`), so `6 |x^(3)_k| <= J` is exact, like (7).

use crate::error::{KnotshiftError, Result};
use std::str::FromStr;
use wide::f64x2;

/// How a vector bound is measured.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Norm {
    /// Per-axis (box) limits, one per coordinate: joint limits. `|v_i| <= V_i`.
    Axis,
    /// One Euclidean limit on the vector: a Cartesian speed or acceleration. `|v|_2 <= V`.
    Euclidean,
}

impl FromStr for Norm {
    type Err = KnotshiftError;
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "axis" => Ok(Norm::Axis),
            "euclidean" => Ok(Norm::Euclidean),
            other => Err(KnotshiftError::parameter(
                "norm",
                format!("'{other}'"),
                "unknown norm; expected 'axis' (per-axis limits) or 'euclidean' (one Cartesian limit)",
            )),
        }
    }
}

impl Norm {
    /// The name accepted by [`Norm::from_str`].
    pub fn name(self) -> &'static str {
        match self {
            Norm::Axis => "axis",
            Norm::Euclidean => "euclidean",
        }
    }
}

/// `Some(f::<D>(args))` for an axis count `d` of 1 to 8 (the kernels with the axis count known
/// at compile time), `None` for more: the one dispatch of the fixed-size kernels below.
macro_rules! fixed_axes {
    ($d:expr, $f:ident($($arg:expr),* $(,)?)) => {
        match $d {
            1 => Some($f::<1>($($arg),*)),
            2 => Some($f::<2>($($arg),*)),
            3 => Some($f::<3>($($arg),*)),
            4 => Some($f::<4>($($arg),*)),
            5 => Some($f::<5>($($arg),*)),
            6 => Some($f::<6>($($arg),*)),
            7 => Some($f::<7>($($arg),*)),
            8 => Some($f::<8>($($arg),*)),
            _ => None,
        }
    };
}

/// `|v| / lim` in the given norm: per axis the largest `|v_i| / lim_i`; Euclidean
/// `m sqrt(sum (v_i / m)^2) / lim_0` with `m = max |v_i|` (scaled so that tiny or huge
/// components neither underflow nor overflow; squares summed left to right). A NaN ratio
/// (from an overflowed difference) is returned as infinity: never feasible.
#[inline]
pub fn norm_ratio(v: &[f64], lim: &[f64], norm: Norm) -> f64 {
    let r = match norm {
        Norm::Axis => {
            let mut m = 0.0;
            for (x, l) in v.iter().zip(lim) {
                let r = x.abs() / l;
                if r > m || r.is_nan() {
                    m = r;
                    if r.is_nan() {
                        break;
                    }
                }
            }
            m
        }
        Norm::Euclidean => {
            let mut m = 0.0f64;
            for x in v {
                let a = x.abs();
                if a > m || a.is_nan() {
                    m = a;
                }
            }
            if m == 0.0 {
                0.0
            } else if !m.is_finite() {
                m
            } else {
                let mut s = 0.0;
                for x in v {
                    let y = x / m;
                    s += y * y;
                }
                m * s.sqrt() / lim[0]
            }
        }
    };
    if r.is_nan() {
        f64::INFINITY
    } else {
        r
    }
}

/// The validated bounds, already divided by the factors of (8): `vlim = V / 3`, `alim = A / 6`.
#[derive(Debug, Clone, PartialEq)]
pub struct Limits {
    pub norm: Norm,
    /// `V_i / 3` (length d for `Axis`, 1 for `Euclidean`).
    pub vlim: Vec<f64>,
    /// `A_i / 6`.
    pub alim: Vec<f64>,
    /// `J_i / 6` when a jerk bound is given.
    pub jlim: Option<Vec<f64>>,
    /// Bound the velocity exactly (its maximum on each span of the quadratic velocity spline)
    /// instead of through the control polygon of (5) (conservative, convex hull).
    pub exact_velocity: bool,
}

/// Smallest and largest bound accepted: `V / 3`, `A / 6` and their products with knot
/// intervals must stay normal doubles.
pub const MIN_BOUND: f64 = 1e-290;
/// See [`MIN_BOUND`].
pub const MAX_BOUND: f64 = 1e290;

pub(crate) fn check_bound(
    arg: &'static str,
    values: &[f64],
    norm: Norm,
    dim: usize,
) -> Result<Vec<f64>> {
    match norm {
        Norm::Axis => {
            if values.len() != 1 && values.len() != dim {
                return Err(KnotshiftError::shape(
                    arg,
                    format!(
                        "has length {}; with norm='axis' it must be a scalar or have one entry per axis (d = {dim})",
                        values.len()
                    ),
                ));
            }
        }
        Norm::Euclidean => {
            if values.len() != 1 {
                return Err(KnotshiftError::shape(
                    arg,
                    format!(
                        "has length {}; with norm='euclidean' it must be a scalar",
                        values.len()
                    ),
                ));
            }
        }
    }
    for (index, &value) in values.iter().enumerate() {
        if !(value.is_finite() && value > 0.0) {
            return Err(KnotshiftError::Bound {
                arg,
                index,
                value,
                rule: "bounds must be positive finite numbers",
            });
        }
        if !(MIN_BOUND..=MAX_BOUND).contains(&value) {
            return Err(KnotshiftError::Bound {
                arg,
                index,
                value,
                rule: "bounds must lie between 1e-290 and 1e290 (beyond, double precision cannot hold the constraints exactly; rescale the units)",
            });
        }
    }
    Ok(if norm == Norm::Axis && values.len() == 1 {
        vec![values[0]; dim]
    } else {
        values.to_vec()
    })
}

impl Limits {
    /// Validates `vmax` and `amax` (scalars, or one per axis with `Norm::Axis`) for paths in `R^dim`.
    pub fn new(vmax: &[f64], amax: &[f64], norm: Norm, dim: usize) -> Result<Self> {
        let v = check_bound("vmax", vmax, norm, dim)?;
        let a = check_bound("amax", amax, norm, dim)?;
        Ok(Limits {
            norm,
            vlim: v.iter().map(|x| x / 3.0).collect(),
            alim: a.iter().map(|x| x / 6.0).collect(),
            jlim: None,
            exact_velocity: false,
        })
    }

    /// [`Limits::new`] with an optional jerk bound `jmax` (same shape rules).
    pub fn with_jerk(
        vmax: &[f64],
        amax: &[f64],
        jmax: Option<&[f64]>,
        norm: Norm,
        dim: usize,
    ) -> Result<Self> {
        let mut l = Limits::new(vmax, amax, norm, dim)?;
        if let Some(j) = jmax {
            let j = check_bound("jmax", j, norm, dim)?;
            l.jlim = Some(j.iter().map(|x| x / 6.0).collect());
        }
        Ok(l)
    }

    /// `6 |x^(3)| / J` (0 without a jerk bound).
    #[inline(always)]
    pub fn jerk_ratio(&self, x3: &[f64]) -> f64 {
        match &self.jlim {
            Some(j) => norm_ratio(x3, j, self.norm),
            None => 0.0,
        }
    }

    /// The same limits times `factor` (elementwise).
    pub fn scaled(&self, factor: f64) -> Self {
        Limits {
            norm: self.norm,
            vlim: self.vlim.iter().map(|v| v * factor).collect(),
            alim: self.alim.iter().map(|a| a * factor).collect(),
            jlim: self
                .jlim
                .as_ref()
                .map(|j| j.iter().map(|v| v * factor).collect()),
            exact_velocity: self.exact_velocity,
        }
    }

    /// The limits a plan is made against so that the bounds hold on its absolute knots as
    /// returned (each interval rounds by a relative `2 eps T / eta` at most, see
    /// [`crate::plan::rounding_margin`]): velocity and acceleration bounds times `1 - margin`;
    /// the jerk bound times `1 - min(margin (1 + A / (J eta)), MAX_JERK_MARGIN)` per axis, since
    /// the jerk `(x''_k - x''_{k-1}) / h_k` turns an interval's relative rounding `delta` into
    /// an error of up to about `delta A / (J h)` of its bound (a difference of accelerations of
    /// size `A` over an interval `h >= eta`). Measured on plans whose jerk the plain margin let
    /// exceed its bound by up to `2.6e-8` on the returned knots: a hundredth of this margin
    /// would have done. Where the cap binds, `plan` stretches the result by the little that is
    /// left (it re-checks the jerk on the returned knots).
    pub fn for_rounding(&self, margin: f64, eta: f64) -> Self {
        let mut out = self.scaled(1.0 - margin);
        if let (Some(j_in), Some(j_out)) = (self.jlim.as_ref(), out.jlim.as_mut()) {
            for (i, (jo, ji)) in j_out.iter_mut().zip(j_in).enumerate() {
                let a = self.alim[i.min(self.alim.len() - 1)];
                let m = (margin * (1.0 + a / (ji * eta))).min(MAX_JERK_MARGIN);
                *jo = ji * (1.0 - m);
            }
        }
        out
    }

    /// An upper bound on the Euclidean speed `|x'(t)|` of any motion within the limits:
    /// `V` (Euclidean) or `sqrt(sum V_i^2)` (per axis), summed left to right.
    pub fn speed_bound(&self) -> f64 {
        match self.norm {
            Norm::Euclidean => 3.0 * self.vlim[0],
            Norm::Axis => {
                let mut s = 0.0;
                for v in &self.vlim {
                    let w = 3.0 * v;
                    s += w * w;
                }
                s.sqrt()
            }
        }
    }

    /// `3 |x^(1)| / V`.
    #[inline]
    pub fn velocity_ratio(&self, x1: &[f64]) -> f64 {
        norm_ratio(x1, &self.vlim, self.norm)
    }

    /// `6 |x^(2)| / A`.
    #[inline]
    pub fn acceleration_ratio(&self, x2: &[f64]) -> f64 {
        norm_ratio(x2, &self.alim, self.norm)
    }
}

/// `t_b - t_a` as the left-to-right sum `h[a] + h[a+1] + ... + h[b-1]`.
#[inline]
pub fn span(h: &[f64], a: usize, b: usize) -> f64 {
    let mut s = h[a];
    for v in &h[a + 1..b] {
        s += v;
    }
    s
}

/// Eq. (5): `x^(1)_k = (x_k - x_{k-1}) / (t_{k+3} - t_k)`, written into `out` (length d).
/// `x` is row-major with rows indexed like `h`'s knots (`x` row `k` is `x_k`).
#[inline(always)]
pub fn first_derivative_point(x: &[f64], h: &[f64], d: usize, k: usize, out: &mut [f64]) {
    let den = span(h, k, k + 3);
    let (a, b) = (&x[(k - 1) * d..k * d], &x[k * d..(k + 1) * d]);
    for i in 0..d {
        out[i] = (b[i] - a[i]) / den;
    }
}

/// Eq. (6): `x^(2)_k = (x^(1)_k - x^(1)_{k-1}) / (t_{k+2} - t_k)` from the two first-derivative
/// points, written into `out`.
#[inline(always)]
pub fn second_derivative_point(
    x1_prev: &[f64],
    x1_k: &[f64],
    h: &[f64],
    k: usize,
    out: &mut [f64],
) {
    let den = span(h, k, k + 2);
    for i in 0..out.len() {
        out[i] = (x1_k[i] - x1_prev[i]) / den;
    }
}

/// Largest velocity ratio over `k = 1..=N` and acceleration ratio over `k = 2..=N` of the whole
/// spline (`n = N + 1` rows in `x`), the jerk ratio over `k = 3..=N` folded into the second
/// (with a jerk bound). Returns `(velocity, acceleration or jerk)`.
pub fn all_ratios(x: &[f64], h: &[f64], d: usize, limits: &Limits) -> (f64, f64) {
    let big_n = x.len() / d - 1;
    let (rv, ra) = ratios_between(x, h, d, limits, 1, big_n);
    (rv, ra.max(jerk_ratio_between(x, h, d, limits, 3, big_n)))
}

/// Largest jerk ratio `6 |x^(3)_k| / J` for `k = lo..=hi` (clipped to `3..=N`); 0 without a jerk
/// bound.
pub fn jerk_ratio_between(
    x: &[f64],
    h: &[f64],
    d: usize,
    limits: &Limits,
    lo: usize,
    hi: usize,
) -> f64 {
    if limits.jlim.is_none() {
        return 0.0;
    }
    let mut stack = [0.0; 40];
    if d <= 8 {
        return jerk_ratio_in(x, h, d, limits, lo, hi, &mut stack[..5 * d]);
    }
    let mut work = vec![0.0; 5 * d];
    jerk_ratio_in(x, h, d, limits, lo, hi, &mut work)
}

/// [`jerk_ratio_between`] with caller-provided scratch (`5 d` entries): no allocation.
pub fn jerk_ratio_in(
    x: &[f64],
    h: &[f64],
    d: usize,
    limits: &Limits,
    lo: usize,
    hi: usize,
    work: &mut [f64],
) -> f64 {
    if limits.jlim.is_none() {
        return 0.0;
    }
    let big_n = x.len() / d - 1;
    let (lo, hi) = (lo.max(3), hi.min(big_n));
    if lo > hi {
        return 0.0;
    }
    if limits.norm == Norm::Axis {
        if let Some(m) = fixed_axes!(d, jerk_ratio_axis(x, h, limits, lo, hi)) {
            return m;
        }
    }
    jerk_ratio_general(x, h, d, limits, lo, hi, work)
}

/// [`jerk_ratio_in`] for the per-axis norm and `D` axes (`lo..=hi` within `3..=N`, a jerk
/// bound given): the derivative points (5), (6) and `(x^(2)_k - x^(2)_{k-1}) / h_k` and the
/// ratios two axes at a time in two lanes (each lane one axis's divisions), an odd last axis
/// alone. The same number as the general form: a point's ratio is the largest of its axes'
/// (whatever the order), infinite where one is NaN.
fn jerk_ratio_axis<const D: usize>(
    x: &[f64],
    h: &[f64],
    limits: &Limits,
    lo: usize,
    hi: usize,
) -> f64 {
    let jlim = &limits.jlim.as_ref().expect("a jerk bound")[..D];
    let x1 = |k: usize| {
        lane_quotient::<D>(
            &x[k * D..(k + 1) * D],
            &x[(k - 1) * D..k * D],
            span(h, k, k + 3),
        )
    };
    let mut x1a = x1(lo - 2);
    let mut x1b = x1(lo - 1);
    let mut x2p = lane_quotient::<D>(&x1b, &x1a, span(h, lo - 1, lo + 1));
    let mut m = 0.0f64;
    for k in lo..=hi {
        x1a = x1b;
        x1b = x1(k);
        let x2 = lane_quotient::<D>(&x1b, &x1a, span(h, k, k + 2));
        let x3 = lane_quotient::<D>(&x2, &x2p, h[k]);
        let r = lane_axis_ratio(&x3, jlim);
        if r > m {
            m = r;
        }
        x2p = x2;
    }
    m
}

/// [`jerk_ratio_in`] for any norm and number of axes (`lo..=hi` within `3..=N`).
fn jerk_ratio_general(
    x: &[f64],
    h: &[f64],
    d: usize,
    limits: &Limits,
    lo: usize,
    hi: usize,
    work: &mut [f64],
) -> f64 {
    let (x1a, rest) = work.split_at_mut(d);
    let (x1b, rest) = rest.split_at_mut(d);
    let (x2p, rest) = rest.split_at_mut(d);
    let (x2, x3) = rest.split_at_mut(d);
    let x3 = &mut x3[..d];
    // x^(2)_{lo-1} from x^(1)_{lo-2}, x^(1)_{lo-1}.
    first_derivative_point(x, h, d, lo - 2, x1a);
    first_derivative_point(x, h, d, lo - 1, x1b);
    second_derivative_point(x1a, x1b, h, lo - 1, x2p);
    let mut m = 0.0f64;
    let (mut x1a, mut x1b, mut x2p, mut x2) = (x1a, x1b, x2p, x2);
    for k in lo..=hi {
        std::mem::swap(&mut x1a, &mut x1b);
        first_derivative_point(x, h, d, k, x1b);
        second_derivative_point(x1a, x1b, h, k, x2);
        third_derivative_point(x2p, x2, h, k, x3);
        let r = limits.jerk_ratio(x3);
        if r > m || r.is_nan() {
            m = if r.is_nan() { f64::INFINITY } else { r };
        }
        std::mem::swap(&mut x2p, &mut x2);
    }
    m
}

/// Exact `max |x'(t)| / V` over the spans `[t_s, t_{s+1}]`, `s = slo..=shi` (clipped to
/// `3..=N`). On span `s` the velocity is the quadratic Bezier curve `3 (b0, b1, b2)` with
/// `b0 = (h_s x^(1)_{s-2} + h_{s-1} x^(1)_{s-1}) / (h_{s-1} + h_s)`, `b1 = x^(1)_{s-1}`,
/// `b2 = (h_{s+1} x^(1)_{s-1} + h_s x^(1)_s) / (h_s + h_{s+1})` (the ends are the spline's
/// values at the knots); its maximum is at an end or at a stationary point (closed form per axis,
/// the roots of a cubic for the Euclidean norm). `work` needs `4 d` entries.
pub fn exact_velocity_in(
    x: &[f64],
    h: &[f64],
    d: usize,
    limits: &Limits,
    slo: usize,
    shi: usize,
    work: &mut [f64],
) -> f64 {
    let big_n = x.len() / d - 1;
    let (slo, shi) = (slo.max(3), shi.min(big_n));
    if slo > shi {
        return 0.0;
    }
    let (p0, rest) = work.split_at_mut(d);
    let (p1, rest) = rest.split_at_mut(d);
    let (p2, b) = rest.split_at_mut(d);
    let b = &mut b[..d];
    first_derivative_point(x, h, d, slo - 2, p0);
    first_derivative_point(x, h, d, slo - 1, p1);
    let (mut p0, mut p1, mut p2) = (p0, p1, p2);
    let mut m = 0.0f64;
    let take = |r: f64, m: &mut f64| {
        if r > *m || r.is_nan() {
            *m = if r.is_nan() { f64::INFINITY } else { r };
        }
    };
    for s in slo..=shi {
        first_derivative_point(x, h, d, s, p2);
        let (hl, hs, hr) = (h[s - 1], h[s], h[s + 1]);
        let (wl, wr) = (1.0 / (hl + hs), 1.0 / (hs + hr));
        match limits.norm {
            Norm::Axis => {
                for a in 0..d {
                    let b0 = (hs * p0[a] + hl * p1[a]) * wl;
                    let b1 = p1[a];
                    let b2 = (hr * p1[a] + hs * p2[a]) * wr;
                    let mut v = b0.abs().max(b2.abs());
                    let den = b0 - 2.0 * b1 + b2;
                    if den != 0.0 {
                        let u = (b0 - b1) / den;
                        if u > 0.0 && u < 1.0 {
                            let w = 1.0 - u;
                            v = v.max((w * w * b0 + 2.0 * u * w * b1 + u * u * b2).abs());
                        }
                    }
                    take(v / limits.vlim[a], &mut m);
                }
            }
            Norm::Euclidean => {
                // a + b u + c u^2 with a = b0, b = 2 (b1 - b0), c = b0 - 2 b1 + b2; write the
                // three into b (reusing p-buffers would clobber the rolling window).
                let mut best = 0.0f64;
                let at = |u: f64, out: &mut [f64]| {
                    let w = 1.0 - u;
                    for a in 0..d {
                        let b0 = (hs * p0[a] + hl * p1[a]) * wl;
                        let b2 = (hr * p1[a] + hs * p2[a]) * wr;
                        out[a] = w * w * b0 + 2.0 * u * w * p1[a] + u * u * b2;
                    }
                };
                for u in [0.0, 1.0] {
                    at(u, b);
                    best = best.max(norm_ratio(b, &limits.vlim, Norm::Euclidean));
                }
                let mut ca = [0.0; 8];
                let mut cb = [0.0; 8];
                let mut cc = [0.0; 8];
                if d <= 8 {
                    let mut scale = 0.0f64;
                    for a in 0..d {
                        let b0 = (hs * p0[a] + hl * p1[a]) * wl;
                        let b2 = (hr * p1[a] + hs * p2[a]) * wr;
                        ca[a] = b0;
                        cb[a] = 2.0 * (p1[a] - b0);
                        cc[a] = b0 - 2.0 * p1[a] + b2;
                        scale = scale.max(ca[a].abs()).max(cb[a].abs()).max(cc[a].abs());
                    }
                    if scale > 0.0 && scale.is_finite() {
                        for a in 0..d {
                            ca[a] /= scale;
                            cb[a] /= scale;
                            cc[a] /= scale;
                        }
                        let mut us = [0.0; 5];
                        let mut nu = 0;
                        crate::extrema::stationary_points(&ca[..d], &cb[..d], &cc[..d], |u| {
                            if nu < 5 {
                                us[nu] = u;
                                nu += 1;
                            }
                        });
                        for &u in &us[..nu] {
                            at(u, b);
                            best = best.max(norm_ratio(b, &limits.vlim, Norm::Euclidean));
                        }
                    }
                } else {
                    // Beyond 8 axes: the control polygon (conservative) for this span.
                    for p in [&*p0, &*p1, &*p2] {
                        best = best.max(norm_ratio(p, &limits.vlim, Norm::Euclidean));
                    }
                }
                take(best, &mut m);
            }
        }
        let t = p0;
        p0 = p1;
        p1 = p2;
        p2 = t;
    }
    m
}

/// `x^(3)_k = (x^(2)_k - x^(2)_{k-1}) / h_k`, written into `out`.
#[inline(always)]
pub fn third_derivative_point(x2_prev: &[f64], x2_k: &[f64], h: &[f64], k: usize, out: &mut [f64]) {
    for i in 0..out.len() {
        out[i] = (x2_k[i] - x2_prev[i]) / h[k];
    }
}

/// Largest velocity ratio of `x^(1)_k` and acceleration ratio of `x^(2)_k` for
/// `k = lo..=hi` (acceleration from `k = 2`). Returns `(velocity, acceleration)`.
pub fn ratios_between(
    x: &[f64],
    h: &[f64],
    d: usize,
    limits: &Limits,
    lo: usize,
    hi: usize,
) -> (f64, f64) {
    if limits.norm == Norm::Axis && !limits.exact_velocity {
        if let Some(r) = fixed_axes!(d, ratios_between_axis(x, h, limits, lo, hi)) {
            return r;
        }
    }
    ratios_between_general(x, h, d, limits, lo, hi)
}

/// [`ratios_between`] for the per-axis norm without the exact velocity bound and `D` axes: two
/// axes at a time in two lanes (each lane the divisions of (5), (6) and by the bound on its
/// axis), an odd last axis alone. The same numbers as the general form: a point's ratio is
/// the largest of its axes' (whatever the order), infinite where one is NaN (as
/// [`norm_ratio`]).
fn ratios_between_axis<const D: usize>(
    x: &[f64],
    h: &[f64],
    limits: &Limits,
    lo: usize,
    hi: usize,
) -> (f64, f64) {
    let (vlim, alim) = (&limits.vlim[..D], &limits.alim[..D]);
    // Eq. (5) for point k.
    let x1 = |k: usize| {
        lane_quotient::<D>(
            &x[k * D..(k + 1) * D],
            &x[(k - 1) * D..k * D],
            span(h, k, k + 3),
        )
    };
    let (mut rv, mut ra) = (0.0f64, 0.0f64);
    let mut prev = [0.0; D];
    if lo >= 2 {
        prev = x1(lo - 1);
    }
    for k in lo..=hi {
        let cur = x1(k);
        rv = rv.max(lane_axis_ratio(&cur, vlim));
        if k >= 2 {
            // Eq. (6).
            let acc = lane_quotient::<D>(&cur, &prev, span(h, k, k + 2));
            ra = ra.max(lane_axis_ratio(&acc, alim));
        }
        prev = cur;
    }
    (rv, ra)
}

/// `(a_i - b_i) / den` for the `D` axes, two at a time in two lanes (an odd last one alone):
/// the same divisions as one axis at a time.
#[inline(always)]
fn lane_quotient<const D: usize>(a: &[f64], b: &[f64], den: f64) -> [f64; D] {
    let lanes = |v: &[f64], p: usize| f64x2::new([v[2 * p], v[2 * p + 1]]);
    let mut out = [0.0; D];
    let den2 = f64x2::splat(den);
    for p in 0..D / 2 {
        out[2 * p..2 * p + 2].copy_from_slice(&((lanes(a, p) - lanes(b, p)) / den2).to_array());
    }
    if D % 2 == 1 {
        out[D - 1] = (a[D - 1] - b[D - 1]) / den;
    }
    out
}

/// [`norm_ratio`] for the per-axis norm (the largest `|v_a| / lim_a`, infinite if one is NaN),
/// two axes at a time in two lanes: the same number, a maximum not depending on its order.
#[inline(always)]
fn lane_axis_ratio<const D: usize>(v: &[f64; D], lim: &[f64]) -> f64 {
    let lanes = |v: &[f64], p: usize| f64x2::new([v[2 * p], v[2 * p + 1]]);
    let mut m2 = f64x2::splat(0.0);
    let mut nan = f64x2::splat(0.0);
    for p in 0..D / 2 {
        let r = lanes(v, p).abs() / lanes(lim, p);
        nan |= r.is_nan();
        m2 = m2.fast_max(r);
    }
    let mut m = 0.0f64;
    for r in m2.to_array() {
        m = if r > m { r } else { m };
    }
    if D % 2 == 1 {
        let r = v[D - 1].abs() / lim[D - 1];
        if r.is_nan() {
            return f64::INFINITY;
        }
        m = if r > m { r } else { m };
    }
    if nan.any() {
        f64::INFINITY
    } else {
        m
    }
}

/// [`ratios_between`] for any norm and number of axes.
fn ratios_between_general(
    x: &[f64],
    h: &[f64],
    d: usize,
    limits: &Limits,
    lo: usize,
    hi: usize,
) -> (f64, f64) {
    // Scratch on the stack up to 8 axes (the online planner checks a few points per push).
    let mut stack = [0.0; 24];
    let mut heap = Vec::new();
    let buf: &mut [f64] = if d <= 8 {
        &mut stack[..3 * d]
    } else {
        heap.resize(3 * d, 0.0);
        &mut heap
    };
    let (mut prev, rest) = buf.split_at_mut(d);
    let (mut cur, acc) = rest.split_at_mut(d);
    let (mut rv, mut ra) = (0.0f64, 0.0f64);
    if lo >= 2 {
        first_derivative_point(x, h, d, lo - 1, prev);
    }
    if limits.exact_velocity {
        // The spans whose velocity reads x^(1)_lo..x^(1)_hi.
        let mut work = vec![0.0; 4 * d];
        rv = exact_velocity_in(x, h, d, limits, lo, hi + 2, &mut work);
    }
    for k in lo..=hi {
        first_derivative_point(x, h, d, k, cur);
        if !limits.exact_velocity {
            rv = rv.max(limits.velocity_ratio(cur));
        }
        if k >= 2 {
            second_derivative_point(prev, cur, h, k, acc);
            ra = ra.max(limits.acceleration_ratio(acc));
        }
        std::mem::swap(&mut prev, &mut cur);
    }
    (rv, ra)
}

/// Largest share of the jerk bound [`Limits::for_rounding`] gives to knot rounding.
pub const MAX_JERK_MARGIN: f64 = 1e-3;

/// Relative margin within which [`ratios_between_fast`] leaves the decision to the exact check:
/// its ratios are within a few units in the last place (about `1e-15`) of the exact ones.
pub const FAST_RATIO_MARGIN: f64 = 1e-12;

/// [`ratios_between`] with the divisions by the bounds and by `t_{k+2} - t_k` of (6) replaced by
/// multiplications with their reciprocals. The first-derivative points (5) are divided exactly
/// as there, so the differences in (6) are the same numbers and every ratio is within a few
/// units in the last place of the exact one (relative; no cancellation is added). Only for the
/// per-axis norm without the exact velocity bound; `None` otherwise or if a ratio is not finite.
/// `work` needs `4 d` entries.
pub fn ratios_between_fast(
    x: &[f64],
    h: &[f64],
    d: usize,
    limits: &Limits,
    (lo, hi): (usize, usize),
    work: &mut [f64],
) -> Option<(f64, f64)> {
    if limits.norm != Norm::Axis || limits.exact_velocity {
        return None;
    }
    // Up to 8 axes with the axis count known at compile time (the loops over the axes unroll,
    // the rows stay in registers, two axes a lane pair); each axis's operations those of the
    // general form, and the same largest ratios.
    match fixed_axes!(d, fast_ratios_fixed(x, h, limits, (lo, hi))) {
        Some(r) => r,
        None => fast_ratios_general(x, h, d, limits, (lo, hi), work),
    }
}

/// [`ratios_between_fast`] for `D` axes: two axes at a time in two lanes (each lane the
/// operations of the general form on its axis), an odd last axis alone; the largest ratios are
/// the same numbers (a maximum does not depend on the order it is taken in, and NaN anywhere
/// gives `None`).
fn fast_ratios_fixed<const D: usize>(
    x: &[f64],
    h: &[f64],
    limits: &Limits,
    (lo, hi): (usize, usize),
) -> Option<(f64, f64)> {
    let mut inv_v = [0.0; D];
    let mut inv_a = [0.0; D];
    for a in 0..D {
        inv_v[a] = 1.0 / limits.vlim[a];
        inv_a[a] = 1.0 / limits.alim[a];
    }
    let pairs = D / 2;
    let lanes = |v: &[f64; D], p: usize| f64x2::new([v[2 * p], v[2 * p + 1]]);
    let (mut rv2, mut ra2) = (f64x2::splat(0.0), f64x2::splat(0.0));
    let (mut rv, mut ra) = (0.0f64, 0.0f64);
    let mut nan = false;
    let mut nan2 = f64x2::splat(0.0);
    // Row k of the control points.
    #[inline(always)]
    fn row<const D: usize>(x: &[f64], k: usize) -> &[f64; D] {
        x[k * D..(k + 1) * D].try_into().expect("D entries")
    }
    // x^(1)_k from rows k - 1 and k.
    #[inline(always)]
    fn x1<const D: usize>(h: &[f64], k: usize, before: &[f64; D], b: &[f64; D]) -> [f64; D] {
        let inv_s = 1.0 / (h[k] + h[k + 1] + h[k + 2]);
        let mut out = [0.0; D];
        for a in 0..D {
            out[a] = (b[a] - before[a]) * inv_s;
        }
        out
    }
    let mut prev = [0.0; D];
    if lo >= 2 {
        prev = x1(h, lo - 1, row(x, lo - 2), row(x, lo - 1));
    }
    for k in lo..=hi {
        let cur = x1(h, k, row(x, k - 1), row(x, k));
        for p in 0..pairs {
            let v = lanes(&cur, p).abs() * lanes(&inv_v, p);
            nan2 |= v.is_nan();
            rv2 = rv2.fast_max(v);
        }
        if D % 2 == 1 {
            let v = cur[D - 1].abs() * inv_v[D - 1];
            nan |= v.is_nan();
            rv = if v > rv { v } else { rv };
        }
        if k >= 2 {
            let inv_p = 1.0 / (h[k] + h[k + 1]);
            let inv_p2 = f64x2::splat(inv_p);
            for p in 0..pairs {
                let v = ((lanes(&cur, p) - lanes(&prev, p)) * inv_p2).abs() * lanes(&inv_a, p);
                nan2 |= v.is_nan();
                ra2 = ra2.fast_max(v);
            }
            if D % 2 == 1 {
                let v = ((cur[D - 1] - prev[D - 1]) * inv_p).abs() * inv_a[D - 1];
                nan |= v.is_nan();
                ra = if v > ra { v } else { ra };
            }
        }
        prev = cur;
    }
    nan |= nan2.any();
    for v in rv2.to_array() {
        rv = if v > rv { v } else { rv };
    }
    for v in ra2.to_array() {
        ra = if v > ra { v } else { ra };
    }
    (!nan && rv.is_finite() && ra.is_finite()).then_some((rv, ra))
}

/// [`ratios_between_fast`] for any number of axes. `work` needs `4 d` entries.
fn fast_ratios_general(
    x: &[f64],
    h: &[f64],
    d: usize,
    limits: &Limits,
    (lo, hi): (usize, usize),
    work: &mut [f64],
) -> Option<(f64, f64)> {
    let (prev, rest) = work.split_at_mut(d);
    let (cur, rest) = rest.split_at_mut(d);
    let (inv_v, inv_a) = rest.split_at_mut(d);
    for a in 0..d {
        inv_v[a] = 1.0 / limits.vlim[a];
        inv_a[a] = 1.0 / limits.alim[a];
    }
    let (mut rv, mut ra) = (0.0f64, 0.0f64);
    // NaN anywhere makes the answer undecided (`max` by comparison alone would drop it).
    let mut nan = false;
    let x1 = |k: usize, out: &mut [f64]| {
        let inv_s = 1.0 / (h[k] + h[k + 1] + h[k + 2]);
        let (a, b) = (&x[(k - 1) * d..k * d], &x[k * d..(k + 1) * d]);
        for ((o, &xa), &xb) in out.iter_mut().zip(a).zip(b) {
            *o = (xb - xa) * inv_s;
        }
    };
    if lo >= 2 {
        x1(lo - 1, prev);
    }
    for k in lo..=hi {
        x1(k, cur);
        for (&c, &iv) in cur.iter().zip(inv_v.iter()) {
            let v = c.abs() * iv;
            nan |= v.is_nan();
            rv = if v > rv { v } else { rv };
        }
        if k >= 2 {
            let inv_p = 1.0 / (h[k] + h[k + 1]);
            for ((&c, &p), &ia) in cur.iter().zip(prev.iter()).zip(inv_a.iter()) {
                let v = ((c - p) * inv_p).abs() * ia;
                nan |= v.is_nan();
                ra = if v > ra { v } else { ra };
            }
        }
        prev.copy_from_slice(cur);
    }
    (!nan && rv.is_finite() && ra.is_finite()).then_some((rv, ra))
}

/// Whether every velocity and acceleration ratio of [`ratios_between`] over `lo..=hi` is below
/// `bound` (at most `bound` with `inclusive`): by [`ratios_between_fast`] where it decides by
/// more than [`FAST_RATIO_MARGIN`], else by the exact check. `work` needs `4 d` entries.
#[allow(clippy::too_many_arguments)]
pub fn ratios_below(
    x: &[f64],
    h: &[f64],
    d: usize,
    limits: &Limits,
    (lo, hi): (usize, usize),
    bound: f64,
    inclusive: bool,
    work: &mut [f64],
) -> bool {
    if let Some((rv, ra)) = ratios_between_fast(x, h, d, limits, (lo, hi), work) {
        let m = rv.max(ra);
        if m <= bound * (1.0 - FAST_RATIO_MARGIN) {
            return true;
        }
        if m > bound * (1.0 + FAST_RATIO_MARGIN) {
            return false;
        }
    }
    let (rv, ra) = ratios_between(x, h, d, limits, lo, hi);
    if inclusive {
        rv <= bound && ra <= bound
    } else {
        rv < bound && ra < bound
    }
}

/// The constraints that interval `h[i]` touches (NOTES 4): `x^(1)_k` for `k = i-2..=i` and
/// `x^(2)_k` for `k = i-2..=i+1`, clipped to the valid ranges `1..=N` and `2..=N`. Returns the
/// largest ratio among them. `work` needs `6 d` entries.
pub fn touched_ratio(
    x: &[f64],
    h: &[f64],
    d: usize,
    big_n: usize,
    i: usize,
    limits: &Limits,
    work: &mut [f64],
) -> f64 {
    // First-derivative points k = lo1..=hi1 (one more on each side than touched, for x^(2)).
    let lo1 = if i >= 4 { i - 3 } else { 1 };
    let hi1 = (i + 1).min(big_n);
    if limits.norm == Norm::Axis {
        return touched_ratio_axis(x, h, (d, big_n), (lo1, hi1), i, limits, work);
    }
    touched_ratio_points(x, h, (d, big_n), (lo1, hi1), i, limits, work)
}

/// [`touched_ratio`] through the derivative points of (5), (6) and [`norm_ratio`] (any norm).
fn touched_ratio_points(
    x: &[f64],
    h: &[f64],
    (d, big_n): (usize, usize),
    (lo1, hi1): (usize, usize),
    i: usize,
    limits: &Limits,
    work: &mut [f64],
) -> f64 {
    let (x1s, acc) = work.split_at_mut(5 * d);
    for k in lo1..=hi1 {
        let r = k - lo1;
        first_derivative_point(x, h, d, k, &mut x1s[r * d..(r + 1) * d]);
    }
    let mut m = 0.0f64;
    let vlo = if i >= 3 { i - 2 } else { 1 }.max(1);
    if !limits.exact_velocity {
        // (With the exact velocity bound the caller checks spans i-2..=i+2 instead.)
        for k in vlo..=i.min(big_n) {
            let r = k - lo1;
            m = m.max(limits.velocity_ratio(&x1s[r * d..(r + 1) * d]));
        }
    }
    let alo = (i - 2).max(2).max(lo1 + 1);
    for k in alo..=(i + 1).min(big_n) {
        let r = k - lo1;
        second_derivative_point(
            &x1s[(r - 1) * d..r * d],
            &x1s[r * d..(r + 1) * d],
            h,
            k,
            &mut acc[..d],
        );
        m = m.max(limits.acceleration_ratio(&acc[..d]));
    }
    m
}

/// [`touched_ratio`] per axis, in one pass over `k = lo1..=hi1`: each first-derivative point
/// is formed once, its velocity ratio taken, and the acceleration point from it and the one
/// before; the same operations on the same values as the general form (so the same result, bit
/// for bit: a maximum does not depend on the order), without its per-point slices and calls.
/// `work` needs `2 d` entries.
#[inline]
fn touched_ratio_axis(
    x: &[f64],
    h: &[f64],
    (d, big_n): (usize, usize),
    (lo1, hi1): (usize, usize),
    i: usize,
    limits: &Limits,
    work: &mut [f64],
) -> f64 {
    let args = TouchedArgs {
        x,
        h,
        big_n,
        points: (lo1, hi1),
        i,
        limits,
    };
    match fixed_axes!(d, touched_ratio_fixed(args)).flatten() {
        Some(m) => m,
        None => touched_ratio_each(args, d, work),
    }
}

/// The inputs of [`touched_ratio_fixed`]: those of [`touched_ratio_axis`] (`points`: the
/// first-derivative points `lo1..=hi1`).
#[derive(Clone, Copy)]
struct TouchedArgs<'a> {
    x: &'a [f64],
    h: &'a [f64],
    big_n: usize,
    points: (usize, usize),
    i: usize,
    limits: &'a Limits,
}

impl TouchedArgs<'_> {
    /// The velocity points `vlo..=vhi` that interval `i` touches, whether they count (not with
    /// the exact velocity bound, checked by spans instead), and the acceleration points
    /// `alo..=ahi` (the first one after `lo1`, so that its predecessor is formed).
    fn ranges(&self) -> ((usize, usize), bool, (usize, usize)) {
        let (i, (lo1, hi1)) = (self.i, self.points);
        (
            (if i >= 3 { i - 2 } else { 1 }, i.min(self.big_n)),
            !self.limits.exact_velocity,
            ((i - 2).max(2).max(lo1 + 1), hi1),
        )
    }
}

/// Relative margin below the largest estimated ratio within which [`touched_ratio_fixed`]
/// divides exactly: the estimates (products with reciprocals) and the exact ratios (one or two
/// rounded divisions) are each within about 4 units in the last place (relative) of the true
/// quotient, so an estimate more than this below the largest belongs to a ratio whose rounded
/// value is not above the largest's.
const RATIO_ESTIMATE_MARGIN: f64 = 1e-14;

/// [`touched_ratio_axis`] for `D` axes with fewer divisions and the same result, bit for bit:
/// the first-derivative points are divided exactly (they enter the accelerations), every
/// ratio is first estimated through reciprocals of the bounds and of `t_{k+2} - t_k`, and only
/// the ratios within [`RATIO_ESTIMATE_MARGIN`] of the largest estimate are formed exactly (the
/// maximum of the rest is not above theirs). `None` (the caller takes the exact pass) where an
/// estimate is NaN, or the largest one is not finite, zero or below `1e-290` (reciprocals and
/// products that overflow or lose relative precision).
#[inline(always)]
fn touched_ratio_fixed<const D: usize>(args: TouchedArgs) -> Option<f64> {
    let TouchedArgs { x, h, limits, .. } = args;
    let (lo1, hi1) = args.points;
    let (vlim, alim) = (&limits.vlim[..D], &limits.alim[..D]);
    let ((vlo, vhi), velocity, (alo, ahi)) = args.ranges();
    let count = hi1 + 1 - lo1;
    if count > 5 {
        return None;
    }
    let (mut inv_v, mut inv_a) = ([0.0; D], [0.0; D]);
    for j in 0..D {
        inv_v[j] = 1.0 / vlim[j];
        inv_a[j] = 1.0 / alim[j];
    }
    // The first-derivative points, the acceleration points' differences and `t_{k+2} - t_k`.
    let mut x1 = [[0.0; D]; 5];
    let mut diff = [[0.0; D]; 5];
    let mut den2 = [0.0; 5];
    let mut top = 0.0f64;
    let mut nan = false;
    // Two axes at a time in two lanes (each lane one axis's operations), an odd last axis alone;
    // the largest estimate is the same number whatever the order (a NaN one gives `None`).
    let pairs = D / 2;
    let lanes = |v: &[f64], p: usize| f64x2::new([v[2 * p], v[2 * p + 1]]);
    let (mut top2, mut nan2) = (f64x2::splat(0.0), f64x2::splat(0.0));
    for r in 0..count {
        let k = lo1 + r;
        let den = span(h, k, k + 3);
        let (a, b) = x[(k - 1) * D..(k + 1) * D].split_at(D);
        let den_2 = f64x2::splat(den);
        for p in 0..pairs {
            let v = (lanes(b, p) - lanes(a, p)) / den_2;
            x1[r][2 * p..2 * p + 2].copy_from_slice(&v.to_array());
        }
        if D % 2 == 1 {
            x1[r][D - 1] = (b[D - 1] - a[D - 1]) / den;
        }
        if velocity && k >= vlo && k <= vhi {
            for p in 0..pairs {
                let e = lanes(&x1[r], p).abs() * lanes(&inv_v, p);
                nan2 |= e.is_nan();
                top2 = top2.fast_max(e);
            }
            if D % 2 == 1 {
                let e = x1[r][D - 1].abs() * inv_v[D - 1];
                nan |= e.is_nan();
                top = if e > top { e } else { top };
            }
        }
        if k >= alo && k <= ahi {
            den2[r] = span(h, k, k + 2);
            let inv2 = 1.0 / den2[r];
            let inv2_2 = f64x2::splat(inv2);
            for p in 0..pairs {
                let dv = lanes(&x1[r], p) - lanes(&x1[r - 1], p);
                diff[r][2 * p..2 * p + 2].copy_from_slice(&dv.to_array());
                let e = dv.abs() * inv2_2 * lanes(&inv_a, p);
                nan2 |= e.is_nan();
                top2 = top2.fast_max(e);
            }
            if D % 2 == 1 {
                let j = D - 1;
                diff[r][j] = x1[r][j] - x1[r - 1][j];
                let e = diff[r][j].abs() * inv2 * inv_a[j];
                nan |= e.is_nan();
                top = if e > top { e } else { top };
            }
        }
    }
    nan |= nan2.any();
    for e in top2.to_array() {
        top = if e > top { e } else { top };
    }
    // (Without a NaN estimate `top` is not NaN: it only takes estimates above it.)
    if nan || !top.is_finite() || top < 1e-290 {
        return None;
    }
    let cut = top * (1.0 - RATIO_ESTIMATE_MARGIN);
    let mut m = 0.0f64;
    for r in 0..count {
        let k = lo1 + r;
        if velocity && k >= vlo && k <= vhi {
            for j in 0..D {
                if x1[r][j].abs() * inv_v[j] >= cut {
                    let q = x1[r][j].abs() / vlim[j];
                    m = if q > m { q } else { m };
                }
            }
        }
        if k >= alo && k <= ahi {
            let inv2 = 1.0 / den2[r];
            for j in 0..D {
                if diff[r][j].abs() * inv2 * inv_a[j] >= cut {
                    let q = (diff[r][j] / den2[r]).abs() / alim[j];
                    m = if q > m { q } else { m };
                }
            }
        }
    }
    // An exact ratio that is NaN where its estimate was not (a subnormal interval sum whose
    // reciprocal overflows): the exact pass decides.
    (!m.is_nan()).then_some(m)
}

/// [`touched_ratio_axis`] with every ratio divided (any number of axes). `work` needs `2 d`
/// entries.
fn touched_ratio_each(args: TouchedArgs, d: usize, work: &mut [f64]) -> f64 {
    let TouchedArgs { x, h, limits, .. } = args;
    let (lo1, hi1) = args.points;
    let (vlim, alim) = (&limits.vlim[..d], &limits.alim[..d]);
    let ((vlo, vhi), velocity, (alo, ahi)) = args.ranges();
    let (mut prev, mut cur) = work[..2 * d].split_at_mut(d);
    let mut m = 0.0f64;
    for k in lo1..=hi1 {
        let den = span(h, k, k + 3);
        let (a, b) = x[(k - 1) * d..(k + 1) * d].split_at(d);
        for j in 0..d {
            cur[j] = (b[j] - a[j]) / den;
        }
        if velocity && k >= vlo && k <= vhi {
            for j in 0..d {
                let r = cur[j].abs() / vlim[j];
                if r > m {
                    m = r;
                } else if r.is_nan() {
                    return f64::INFINITY;
                }
            }
        }
        if k >= alo && k <= ahi {
            let den2 = span(h, k, k + 2);
            for j in 0..d {
                let r = ((cur[j] - prev[j]) / den2).abs() / alim[j];
                if r > m {
                    m = r;
                } else if r.is_nan() {
                    return f64::INFINITY;
                }
            }
        }
        std::mem::swap(&mut prev, &mut cur);
    }
    m
}

#[cfg(test)]
mod touched_ratio_tests {
    use super::*;
    use crate::paths::SplitMix64;

    /// The one-pass per-axis form returns the general form's value bit for bit, at every
    /// interval (the ends included), with and without the velocity part, on random data with
    /// zero, huge and non-finite differences (NaN on every axis position).
    #[test]
    fn the_axis_pass_equals_the_derivative_points() {
        let mut rng = SplitMix64::new(5);
        for trial in 0..4000 {
            // 1-8 axes take the fixed-size pass (estimates, exact division near the largest),
            // 9 and 10 the one dividing every ratio.
            let d = 1 + trial % 10;
            let big_n = 3 + trial % 9;
            let mut x: Vec<f64> = (0..(big_n + 1) * d)
                .map(|_| rng.next_f64() * 4.0 - 2.0)
                .collect();
            // Near ties (below): bounds proportional across the axes and steps proportional to
            // them within a few units in the last place, on rows alternating between 0 and the
            // step (exact differences), so that the ratios of different axes tie to an ulp.
            let ties = trial % 4 == 1;
            let c = 0.05 + rng.next_f64();
            match trial % 7 {
                0 => x[d] = x[0],
                1 => x[(big_n / 2) * d] = 1e300,
                2 => x[d + d / 2] = f64::INFINITY,
                3 => x[big_n * d] = f64::NAN,
                // NaN on any axis (a lane of a pair or the odd last axis).
                4 => x[((trial / 7) % big_n + 1) * d + (trial / 7) % d] = f64::NAN,
                _ => {}
            }
            let mut h = vec![0.0; big_n + 4];
            for v in &mut h[3..=big_n] {
                *v = if trial % 11 == 0 {
                    1e-300
                } else {
                    0.01 + rng.next_f64()
                };
            }
            let v: Vec<f64> = (0..d).map(|_| 0.1 + rng.next_f64()).collect();
            let a: Vec<f64> = (0..d)
                .map(|j| {
                    if ties {
                        3.7 * v[j]
                    } else {
                        0.1 + rng.next_f64()
                    }
                })
                .collect();
            if ties {
                for k in 1..=big_n {
                    for j in 0..d {
                        let step = c * v[j];
                        let ulps = (rng.next_u64() % 5) as i64 - 2;
                        let step = f64::from_bits((step.to_bits() as i64 + ulps) as u64);
                        x[k * d + j] = if k % 2 == 0 { 0.0 } else { step };
                    }
                }
                x[..d].fill(0.0);
            }
            let mut limits = Limits::new(&v, &a, Norm::Axis, d).unwrap();
            limits.exact_velocity = trial % 3 == 0;
            let mut work = vec![0.0; 6 * d];
            for i in 3..=big_n {
                let lo1 = if i >= 4 { i - 3 } else { 1 };
                let span = (lo1, (i + 1).min(big_n));
                let fast = touched_ratio_axis(&x, &h, (d, big_n), span, i, &limits, &mut work);
                let general = touched_ratio_points(&x, &h, (d, big_n), span, i, &limits, &mut work);
                assert_eq!(
                    fast.to_bits(),
                    general.to_bits(),
                    "trial {trial}, interval {i}: {fast} against {general} (x {x:?}, h {h:?})"
                );
            }
        }
    }
}

#[cfg(test)]
mod exact_velocity_tests {
    use super::*;
    use crate::bspline::{BSpline, OutOfDomain};
    use crate::paths::SplitMix64;

    /// The span maxima of the exact velocity bound agree with dense evaluation of the spline's
    /// velocity, and never exceed the control polygon's bound.
    #[test]
    fn exact_velocity_matches_dense_sampling() {
        let mut rng = SplitMix64::new(11);
        for trial in 0..40 {
            let d = 1 + trial % 4;
            let big_n = 6 + trial % 7;
            let x: Vec<f64> = (0..(big_n + 1) * d)
                .map(|_| rng.next_f64() * 2.0 - 1.0)
                .collect();
            let mut h = vec![0.0; big_n + 4];
            for v in &mut h[3..=big_n] {
                *v = 0.1 + rng.next_f64();
            }
            let mut t = vec![0.0];
            for v in &h {
                t.push(t.last().unwrap() + v);
            }
            let s = BSpline::new(3, t.clone(), x.clone(), d).unwrap();
            for norm in [Norm::Axis, Norm::Euclidean] {
                let v = vec![1.0; if norm == Norm::Axis { d } else { 1 }];
                let mut limits = Limits::new(&v, &v, norm, d).unwrap();
                limits.exact_velocity = true;
                let mut work = vec![0.0; 4 * d];
                for span in 3..=big_n {
                    let exact = exact_velocity_in(&x, &h, d, &limits, span, span, &mut work);
                    let ts: Vec<f64> = (0..=2000)
                        .map(|k| t[span] + (t[span + 1] - t[span]) * k as f64 / 2000.0)
                        .collect();
                    let vel = s.evaluate(&ts, 1, OutOfDomain::Error).unwrap();
                    let mut dense = 0.0f64;
                    for row in vel.chunks(d) {
                        dense = dense.max(norm_ratio(row, &[1.0; 8][..v.len()], norm));
                    }
                    assert!(
                        exact >= dense - 1e-12,
                        "{trial} {norm:?} s={span} {exact} {dense}"
                    );
                    assert!(
                        exact - dense < 1e-6 * (1.0 + exact),
                        "{trial} {norm:?} s={span}"
                    );
                }
                let poly = Limits {
                    exact_velocity: false,
                    ..limits.clone()
                };
                let (rp, _) = all_ratios(&x, &h, d, &poly);
                let (re, _) = all_ratios(&x, &h, d, &limits);
                assert!(
                    re <= rp * (1.0 + 1e-12),
                    "{trial} {norm:?}: exact {re} > polygon {rp}"
                );
            }
        }
    }
}

#[cfg(test)]
mod fast_ratio_tests {
    use super::*;
    use crate::paths::SplitMix64;

    /// The per-axis exact check in two lanes (`ratios_between` for 1-8 axes) gives the general
    /// form's numbers bit for bit, also where points carry NaN, infinite or zero entries and
    /// intervals (a NaN ratio counts as infinite in both).
    #[test]
    fn two_lane_ratios_equal_the_general_form() {
        let mut rng = SplitMix64::new(17);
        let mut nan_rows = 0;
        for trial in 0..3000 {
            let d = 1 + trial % 8;
            let big_n = 3 + trial % 20;
            let mut x: Vec<f64> = (0..(big_n + 1) * d)
                .map(|_| (rng.next_f64() * 2.0 - 1.0) * 10f64.powi(trial as i32 % 5 - 2))
                .collect();
            let mut h = vec![0.0; big_n + 4];
            for v in &mut h[3..=big_n] {
                *v = 10f64.powf(rng.next_f64() * 7.0 - 5.0);
            }
            let at = |r: u64, m: usize| (r as usize) % m;
            match trial % 7 {
                0 => {
                    let i = at(rng.next_u64(), x.len());
                    x[i] = f64::NAN;
                    nan_rows += 1;
                }
                1 => {
                    let i = at(rng.next_u64(), x.len());
                    x[i] = f64::INFINITY;
                }
                2 => h[3 + at(rng.next_u64(), big_n - 2)] = 0.0,
                3 => {
                    // A repeated row: zero differences.
                    let r = 1 + at(rng.next_u64(), big_n);
                    let (a, b) = x.split_at_mut(r * d);
                    b[..d].copy_from_slice(&a[(r - 1) * d..]);
                }
                _ => {}
            }
            let vl: Vec<f64> = (0..d).map(|_| 0.1 + rng.next_f64()).collect();
            let al: Vec<f64> = (0..d).map(|_| 0.1 + 10.0 * rng.next_f64()).collect();
            let limits = Limits::new(&vl, &al, Norm::Axis, d).unwrap();
            let lo = 1 + trial % 3;
            let hi = big_n - trial % 2;
            let (rv, ra) = ratios_between(&x, &h, d, &limits, lo, hi);
            let (gv, ga) = ratios_between_general(&x, &h, d, &limits, lo, hi);
            assert_eq!(
                (rv.to_bits(), ra.to_bits()),
                (gv.to_bits(), ga.to_bits()),
                "trial {trial}: ({rv}, {ra}) vs ({gv}, {ga})"
            );
        }
        assert!(nan_rows > 100);
    }

    /// The per-axis jerk check in two lanes (1-8 axes) gives the general form's number bit for
    /// bit, also with NaN (on every axis position), infinite and zero entries and intervals.
    #[test]
    fn two_lane_jerk_ratio_equals_the_general_form() {
        let mut rng = SplitMix64::new(31);
        for trial in 0..3000 {
            let d = 1 + trial % 8;
            let big_n = 4 + trial % 20;
            let mut x: Vec<f64> = (0..(big_n + 1) * d)
                .map(|_| (rng.next_f64() * 2.0 - 1.0) * 10f64.powi(trial as i32 % 5 - 2))
                .collect();
            let mut h = vec![0.0; big_n + 4];
            for v in &mut h[3..=big_n] {
                *v = 10f64.powf(rng.next_f64() * 6.0 - 4.0);
            }
            let i = (rng.next_u64() as usize) % x.len();
            match trial % 6 {
                0 => x[i] = f64::NAN,
                1 => x[i] = f64::INFINITY,
                2 => h[3 + (rng.next_u64() as usize) % (big_n - 2)] = 0.0,
                _ => {}
            }
            let vl: Vec<f64> = (0..d).map(|_| 0.1 + rng.next_f64()).collect();
            let al: Vec<f64> = (0..d).map(|_| 0.1 + 10.0 * rng.next_f64()).collect();
            let jl: Vec<f64> = (0..d).map(|_| 0.1 + 30.0 * rng.next_f64()).collect();
            let limits = Limits::with_jerk(&vl, &al, Some(&jl), Norm::Axis, d).unwrap();
            let (lo, hi) = (3 + trial % 3, big_n - trial % 2);
            let got = jerk_ratio_between(&x, &h, d, &limits, lo, hi);
            let mut work = vec![0.0; 5 * d];
            let want = jerk_ratio_general(&x, &h, d, &limits, lo.max(3), hi.min(big_n), &mut work);
            assert_eq!(
                got.to_bits(),
                want.to_bits(),
                "trial {trial}: {got} vs {want}"
            );
        }
    }

    /// The reciprocal ratios agree with the exact ones to far inside the margin, on intervals
    /// spanning seven orders of magnitude, and `ratios_below` decides as the exact check does,
    /// also for bounds placed exactly at an exact ratio (where the fast path must defer).
    #[test]
    fn fast_ratios_agree_with_the_exact_check() {
        let mut rng = SplitMix64::new(5);
        for trial in 0..400 {
            // 1-8 axes take the fixed-size kernels, 9 and 10 the general loop.
            let d = 1 + trial % 10;
            let big_n = 4 + trial % 30;
            let x: Vec<f64> = (0..(big_n + 1) * d)
                .map(|_| (rng.next_f64() * 2.0 - 1.0) * 10f64.powi(trial as i32 % 5 - 2))
                .collect();
            let mut h = vec![0.0; big_n + 4];
            for v in &mut h[3..=big_n] {
                *v = 10f64.powf(rng.next_f64() * 7.0 - 5.0);
            }
            let vl: Vec<f64> = (0..d).map(|_| 0.1 + rng.next_f64()).collect();
            let al: Vec<f64> = (0..d).map(|_| 0.1 + 10.0 * rng.next_f64()).collect();
            let limits = Limits::new(&vl, &al, Norm::Axis, d).unwrap();
            let mut work = vec![0.0; 4 * d];
            let lo = 1 + trial % 3;
            let hi = big_n - trial % 2;
            let (rv, ra) = ratios_between(&x, &h, d, &limits, lo, hi);
            let (fv, fa) = ratios_between_fast(&x, &h, d, &limits, (lo, hi), &mut work).unwrap();
            // The fixed kernels (two axes a lane pair) give the general loop's numbers.
            let (gv, ga) = fast_ratios_general(&x, &h, d, &limits, (lo, hi), &mut work).unwrap();
            assert_eq!(
                (fv.to_bits(), fa.to_bits()),
                (gv.to_bits(), ga.to_bits()),
                "{trial}"
            );
            // A NaN in any axis (a lane of a pair or the odd last axis) leaves the decision
            // to the exact check.
            let mut xn = x.clone();
            xn[(lo + trial % (hi - lo + 1)) * d + trial % d] = f64::NAN;
            assert!(ratios_between_fast(&xn, &h, d, &limits, (lo, hi), &mut work).is_none());
            assert!(
                (fv - rv).abs() <= 1e-14 * rv,
                "{trial}: velocity {fv} vs {rv}"
            );
            assert!(
                (fa - ra).abs() <= 1e-14 * ra,
                "{trial}: acceleration {fa} vs {ra}"
            );
            let m = rv.max(ra);
            for bound in [m * 0.5, m * (1.0 - 1e-13), m, m * (1.0 + 1e-13), m * 2.0] {
                for inclusive in [false, true] {
                    let exact = if inclusive { m <= bound } else { m < bound };
                    let got =
                        ratios_below(&x, &h, d, &limits, (lo, hi), bound, inclusive, &mut work);
                    assert_eq!(
                        got, exact,
                        "{trial}: bound {bound} vs {m}, inclusive {inclusive}"
                    );
                }
            }
        }
        // The Euclidean norm and the exact velocity bound go to the exact check.
        let limits = Limits::new(&[1.0], &[1.0], Norm::Euclidean, 2).unwrap();
        let (x, h) = (
            vec![0.0; 12],
            vec![0.0, 0.0, 0.0, 1.0, 1.0, 1.0, 0.0, 0.0, 0.0],
        );
        assert!(ratios_between_fast(&x, &h, 2, &limits, (1, 5), &mut [0.0; 8]).is_none());
        // A NaN ratio leaves the decision to the exact check (which counts it infeasible).
        let limits = Limits::new(&[1.0], &[1.0], Norm::Axis, 2).unwrap();
        let mut x = vec![0.0; 12];
        x[6] = f64::NAN;
        assert!(ratios_between_fast(&x, &h, 2, &limits, (1, 5), &mut [0.0; 8]).is_none());
        assert!(!ratios_below(
            &x,
            &h,
            2,
            &limits,
            (1, 5),
            1.0,
            true,
            &mut [0.0; 8]
        ));
    }
}

#[cfg(test)]
mod rounding_tests {
    use super::*;

    /// Knot rounding: velocity and acceleration bounds shrink by the margin, each axis's jerk
    /// bound by the margin times `1 + A / (J eta)`, at most by `MAX_JERK_MARGIN`.
    #[test]
    fn the_jerk_bound_gets_the_amplified_rounding_margin() {
        let limits =
            Limits::with_jerk(&[1.0, 2.0], &[3.0, 4.0], Some(&[6.0, 12.0]), Norm::Axis, 2).unwrap();
        let (margin, eta) = (1e-9, 0.01);
        let r = limits.for_rounding(margin, eta);
        for i in 0..2 {
            assert_eq!(r.vlim[i], limits.vlim[i] * (1.0 - margin));
            assert_eq!(r.alim[i], limits.alim[i] * (1.0 - margin));
        }
        let j = limits.jlim.as_ref().unwrap();
        let rj = r.jlim.as_ref().unwrap();
        for i in 0..2 {
            let amplified = margin * (1.0 + limits.alim[i] / (j[i] * eta));
            assert!((rj[i] - j[i] * (1.0 - amplified)).abs() <= 1e-15 * j[i]);
            assert!(
                rj[i] < j[i] * (1.0 - 10.0 * margin),
                "the jerk margin is amplified"
            );
        }
        let no_jerk = Limits::new(&[1.0], &[3.0], Norm::Axis, 2).unwrap();
        assert_eq!(
            no_jerk.for_rounding(margin, eta),
            no_jerk.scaled(1.0 - margin)
        );
        let capped = limits.for_rounding(1e-5, 1e-4);
        for (c, j) in capped.jlim.as_ref().unwrap().iter().zip(j) {
            assert_eq!(*c, j * (1.0 - MAX_JERK_MARGIN));
        }
    }
}
