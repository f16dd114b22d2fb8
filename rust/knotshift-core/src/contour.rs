//! The programmed contour and the distance of the curve from it, for the contour tolerance of
//! knot removal (NOTES 8). Distances are measured on samples of the cubic pieces, not assumed.
//!
//! Piece `s` is the polynomial on `[t_s, t_{s+1}]`; it depends on the control points
//! `x_{s-3..=s}` and the knots `t_{s-2..=s+3}` (intervals `h_{s-2..=s+2}`), and it is measured
//! against the polyline through the programmed points from which `x_{s-4..=s+1}` came (mapped
//! to Cartesian coordinates by a two-joint arm's forward transformation when planning in joint
//! space, [`crate::kinematics`]).

use crate::kinematics::TwoLinkArm;

/// Samples per curve piece (the piece's two ends included: `SAMPLES_PER_PIECE + 1` points).
pub const SAMPLES_PER_PIECE: usize = 16;

/// The programmed polyline (row-major `m x d`).
#[derive(Debug, Clone, Copy)]
pub struct Polyline<'a> {
    pub points: &'a [f64],
    pub d: usize,
}

impl Polyline<'_> {
    /// Distance from `q` to the polyline through points `lo..=hi` (sums left to right).
    pub fn distance(&self, q: &[f64], lo: usize, hi: usize) -> f64 {
        let d = self.d;
        let p = |k: usize| &self.points[k * d..(k + 1) * d];
        if lo == hi {
            let a = p(lo);
            let mut s = 0.0;
            for i in 0..d {
                let w = q[i] - a[i];
                s += w * w;
            }
            return s.sqrt();
        }
        let mut best = f64::INFINITY;
        for k in lo..hi {
            let dist = self.segment_distance(q, k);
            if dist < best {
                best = dist;
            }
        }
        best
    }

    /// Distance from `q` to the segment from point `k` to point `k + 1`.
    #[inline]
    fn segment_distance(&self, q: &[f64], k: usize) -> f64 {
        let d = self.d;
        let (a, b) = (
            &self.points[k * d..(k + 1) * d],
            &self.points[(k + 1) * d..(k + 2) * d],
        );
        let (mut vv, mut wv) = (0.0, 0.0);
        for i in 0..d {
            let v = b[i] - a[i];
            let w = q[i] - a[i];
            vv += v * v;
            wv += w * v;
        }
        let tau = if vv > 0.0 {
            (wv / vv).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let mut s = 0.0;
        for i in 0..d {
            let r = q[i] - a[i] - tau * (b[i] - a[i]);
            s += r * r;
        }
        s.sqrt()
    }

    /// [`Polyline::distance`], or, as soon as a segment is found within `enough` of `q`, that
    /// segment's distance (an upper bound on the distance, at most `enough`). The search starts
    /// at segment `*hint` and moves outwards; `*hint` becomes the segment found (the nearest
    /// one on a full search). Where it searches in full the result is exactly
    /// [`Polyline::distance`] (a minimum does not depend on the order).
    pub fn distance_within(
        &self,
        q: &[f64],
        lo: usize,
        hi: usize,
        enough: f64,
        hint: &mut usize,
    ) -> f64 {
        if lo == hi {
            return self.distance(q, lo, hi);
        }
        let start = (*hint).clamp(lo, hi - 1);
        let mut best = f64::INFINITY;
        let mut best_k = start;
        let (mut left, mut right) = (start as isize - 1, start + 1);
        let first = self.segment_distance(q, start);
        if first <= enough {
            *hint = start;
            return first;
        }
        best = best.min(first);
        while left >= lo as isize || right < hi {
            for k in [right, left as usize] {
                let inside = if k == right {
                    right < hi
                } else {
                    left >= lo as isize
                };
                if !inside {
                    continue;
                }
                let dist = self.segment_distance(q, k);
                if dist <= enough {
                    *hint = k;
                    return dist;
                }
                if dist < best {
                    best = dist;
                    best_k = k;
                }
            }
            right += 1;
            left -= 1;
        }
        *hint = best_k;
        best
    }
}

/// Golden-section steps refining the distance between two samples.
pub const REFINE_STEPS: usize = 40;

/// A contour tolerance: the curve near removed knots must stay within `tol` of `poly`.
///
/// A piece is measured at `SAMPLES_PER_PIECE + 1` samples; between two samples the distance can
/// exceed their mean by at most `speed * dtau / 2` (`speed` bounds `|x'|`), and where that
/// could break the tolerance, a golden-section search finds the largest distance between them
/// (the distance to a polyline peaks sharply where the nearest segment changes, so plain
/// sampling would miss it by a first-order amount).
///
/// With a kinematic map (`arm`), the curve is in joint space and each sample `x(t)` is mapped to
/// the working point `f(x(t))` ([`TwoLinkArm::forward_one`]) before its distance to `poly`, the
/// Cartesian polyline, is measured; `speed` then bounds the working point's speed.
#[derive(Debug, Clone, Copy)]
pub struct Contour<'a> {
    pub tol: f64,
    pub poly: Polyline<'a>,
    /// Upper bound on the Euclidean speed `|x'(t)|` (or `|d f(x(t))/dt|` with `arm`) of any
    /// feasible motion.
    pub speed: f64,
    /// The forward transformation from the curve's (joint) coordinates to the polyline's.
    pub arm: Option<TwoLinkArm>,
}

impl Contour<'_> {
    /// Whether piece `s` stays within the tolerance. `x`, `h`, `origin` may be a window of the
    /// spline (indices local to the slices). `work` needs `4 d` entries and `q` `d`.
    #[allow(clippy::too_many_arguments)]
    pub fn piece_within(
        &self,
        x: &[f64],
        h: &[f64],
        origin: &[usize],
        d: usize,
        s: usize,
        work: &mut [f64],
        q: &mut [f64],
    ) -> bool {
        let lo = origin[s.saturating_sub(4)];
        let hi = origin[(s + 1).min(origin.len() - 1)];
        let hs = h[s];
        let dtau = hs / SAMPLES_PER_PIECE as f64;
        // The distance is Lipschitz in time with the curve's speed: at most `self.speed`, and
        // on this piece at most the largest of its three velocity control points
        // `3 (x_k - x_{k-1}) / (t_{k+3} - t_k)`, `k = s-2..=s` (the velocity is their convex
        // combination). The working point of an arm keeps the global bound.
        let speed = if self.arm.is_none() {
            let mut local = 0.0f64;
            for k in s - 2..=s {
                let mut sq = 0.0;
                for i in 0..d {
                    let v = x[k * d + i] - x[(k - 1) * d + i];
                    sq += v * v;
                }
                local = local.max(3.0 * sq.sqrt() / (h[k] + h[k + 1] + h[k + 2]));
            }
            local.min(self.speed)
        } else {
            self.speed
        };
        let dist = |tau: f64, work: &mut [f64], q: &mut [f64]| {
            eval_piece(x, h, d, s, tau, work, q);
            match &self.arm {
                None => self.poly.distance(q, lo, hi),
                Some(arm) => self.poly.distance(&arm.forward_one(q[0], q[1]), lo, hi),
            }
        };
        // The samples only need the distance where it could matter: below `enough` neither
        // the test against the tolerance nor the refinement's trigger can fire on an upper
        // bound that an exact distance would not fire on (the refinement itself measures
        // exactly), so the search for the nearest segment may stop at one within `enough`.
        let enough = self.tol - 0.5 * speed * dtau;
        let mut hint = lo;
        let mut sample = |tau: f64, work: &mut [f64], q: &mut [f64]| {
            eval_piece(x, h, d, s, tau, work, q);
            match &self.arm {
                None => self.poly.distance_within(q, lo, hi, enough, &mut hint),
                Some(arm) => {
                    let p = arm.forward_one(q[0], q[1]);
                    self.poly.distance_within(&p, lo, hi, enough, &mut hint)
                }
            }
        };
        let mut prev = 0.0;
        for step in 0..=SAMPLES_PER_PIECE {
            let tau = hs * (step as f64 / SAMPLES_PER_PIECE as f64);
            let cur = sample(tau, work, q);
            if cur > self.tol {
                return false;
            }
            if step > 0 && 0.5 * (prev + cur) + 0.5 * speed * dtau > self.tol {
                // Golden-section search for the largest distance in [tau - dtau, tau].
                let g = 0.5 * (5f64.sqrt() - 1.0);
                let (mut a, mut b) = (hs * ((step - 1) as f64 / SAMPLES_PER_PIECE as f64), tau);
                let mut c = b - g * (b - a);
                let mut e = a + g * (b - a);
                let (mut fc, mut fe) = (dist(c, work, q), dist(e, work, q));
                for _ in 0..REFINE_STEPS {
                    if fc.max(fe) > self.tol {
                        return false;
                    }
                    // Every later evaluation lies in [a, b], where the distance (`speed`-
                    // Lipschitz in time) is below max(fc, fe) + speed (b - a): if that is within
                    // the tolerance, none of them can break it, and the search may stop with the
                    // decision it would reach.
                    if fc.max(fe) + speed * (b - a) <= self.tol {
                        break;
                    }
                    if fc > fe {
                        b = e;
                        e = c;
                        fe = fc;
                        c = b - g * (b - a);
                        fc = dist(c, work, q);
                    } else {
                        a = c;
                        c = e;
                        fc = fe;
                        e = a + g * (b - a);
                        fe = dist(e, work, q);
                    }
                }
                if fc.max(fe) > self.tol {
                    return false;
                }
            }
            prev = cur;
        }
        true
    }
}

/// De Boor evaluation of the cubic piece on `[t_s, t_{s+1}]` at `t_s + tau`, from the control
/// points `x_{s-3..=s}` and the intervals around `s` (indices local to the slices).
pub fn eval_piece(
    x: &[f64],
    h: &[f64],
    d: usize,
    s: usize,
    tau: f64,
    work: &mut [f64],
    out: &mut [f64],
) {
    // Knots relative to t_s: u[r] = t_{s-2+r} - t_s, r = 0..=5.
    let u = [
        -(h[s - 2] + h[s - 1]),
        -h[s - 1],
        0.0,
        h[s],
        h[s] + h[s + 1],
        h[s] + h[s + 1] + h[s + 2],
    ];
    work[..4 * d].copy_from_slice(&x[(s - 3) * d..(s + 1) * d]);
    for level in 1..=3 {
        for r in (level..=3).rev() {
            // Control point s-3+r; its de Boor knots t_{s-3+r} .. t_{s+r+1-level}.
            let left = u[r - 1];
            let right = u[r + 3 - level];
            let den = right - left;
            let alpha = if den > 0.0 { (tau - left) / den } else { 0.0 };
            for c in 0..d {
                work[r * d + c] = (1.0 - alpha) * work[(r - 1) * d + c] + alpha * work[r * d + c];
            }
        }
    }
    out.copy_from_slice(&work[3 * d..4 * d]);
}
