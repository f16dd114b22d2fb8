//! Knot removal (section 3, NOTES 8): when the interval `h_{j-1}` has reached the floor `eta`,
//! try removing the knot `t_j` together with the control point `x_j`. The removal is accepted
//! only if every constraint it changes still holds and, with a contour tolerance, the changed
//! part of the curve stays within it of the programmed polyline (measured on samples, not
//! assumed from the paper's "the curve is straight there").
//!
//! Removing `t_j` merges `h_{j-1}` and `h_j`; it changes `x^(1)_k` for `k = j-3..=j`,
//! `x^(2)_k` for `k = j-3..=j+1` and the curve pieces `s = j-3..=j+2` (indices after removal).
//! Everything else keeps its value under the index shift.

use crate::constraints::{first_derivative_point, second_derivative_point, Limits};
use crate::shift::KnotState;

/// Samples per curve piece in the tolerance check (the piece's two ends included).
pub const SAMPLES_PER_PIECE: usize = 16;

/// The programmed polyline the tolerance is measured against (row-major `m x d`).
pub struct Polyline<'a> {
    pub points: &'a [f64],
    pub d: usize,
}

impl Polyline<'_> {
    /// Distance from `q` to the polyline through points `lo..=hi`, left-to-right sums.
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
            let (a, b) = (p(k), p(k + 1));
            let (mut vv, mut wv) = (0.0, 0.0);
            for i in 0..d {
                let v = b[i] - a[i];
                let w = q[i] - a[i];
                vv += v * v;
                wv += w * v;
            }
            let tau = if vv > 0.0 { (wv / vv).clamp(0.0, 1.0) } else { 0.0 };
            let mut s = 0.0;
            for i in 0..d {
                let r = q[i] - a[i] - tau * (b[i] - a[i]);
                s += r * r;
            }
            let dist = s.sqrt();
            if dist < best {
                best = dist;
            }
        }
        best
    }
}

/// A local copy of the spline after the candidate removal, covering new indices `a..` only.
struct Window {
    /// First (new) index held.
    a: usize,
    x: Vec<f64>,
    h: Vec<f64>,
    origin: Vec<usize>,
}

impl Window {
    fn x(&self, k: usize) -> usize {
        k - self.a
    }
}

/// Whether `x_j` may be removed at all: the tripled end points `x_0..x_2` and `x_{N-2}..x_N` never are.
pub fn removable(state: &KnotState, j: usize) -> bool {
    j >= 3 && j + 3 <= state.big_n()
}

/// Tries to remove knot `t_j` and control point `x_j` (precondition: [`removable`]). Applies it
/// and returns `true` if accepted. `evals` counts constraint evaluations.
pub fn try_remove(
    state: &mut KnotState,
    j: usize,
    limits: &Limits,
    tolerance: Option<(f64, &Polyline)>,
    evals: &mut u64,
) -> bool {
    let d = state.d;
    let n_old = state.big_n();
    let n_new = n_old - 1;
    // Window of new indices a..=bx (control points) and a..=bh (intervals).
    let a = j.saturating_sub(7);
    let bx = (j + 3).min(n_new);
    let bh = (j + 5).min(n_new + 3);
    let old_x = |m: usize| if m < j { m } else { m + 1 };
    let mut w = Window {
        a,
        x: Vec::with_capacity((bx - a + 1) * d),
        h: Vec::with_capacity(bh - a + 1),
        origin: Vec::with_capacity(bx - a + 1),
    };
    for m in a..=bx {
        let o = old_x(m);
        w.x.extend_from_slice(&state.x[o * d..(o + 1) * d]);
        w.origin.push(state.origin[o]);
    }
    for m in a..=bh {
        let v = if m + 1 < j {
            state.h[m]
        } else if m + 1 == j {
            state.h[j - 1] + state.h[j]
        } else {
            state.h[m + 1]
        };
        w.h.push(v);
    }

    // Constraints changed by the removal, in new indices.
    *evals += 1;
    let mut x1_prev = vec![0.0; d];
    let mut x1 = vec![0.0; d];
    let mut x2 = vec![0.0; d];
    let k_lo = j.saturating_sub(4).max(1);
    for k in k_lo..=(j + 1).min(n_new) {
        first_derivative_point(&w.x, &w.h, d, w.x(k), &mut x1);
        if k + 3 >= j && k <= j && limits.velocity_ratio(&x1) > 1.0 {
            return false;
        }
        if k > k_lo && k >= 2 && k + 3 >= j {
            second_derivative_point(&x1_prev, &x1, &w.h, w.x(k), &mut x2);
            if limits.acceleration_ratio(&x2) > 1.0 {
                return false;
            }
        }
        std::mem::swap(&mut x1_prev, &mut x1);
    }

    if let Some((tol, poly)) = tolerance {
        let lo = w.origin[0];
        let hi = *w.origin.last().unwrap();
        let mut q = vec![0.0; d];
        let mut work = vec![0.0; 4 * d];
        let s_lo = j.saturating_sub(3).max(3);
        let s_hi = (j + 2).min(n_new);
        for s in s_lo..=s_hi {
            let hs = w.h[w.x(s)];
            for step in 0..=SAMPLES_PER_PIECE {
                let tau = hs * (step as f64 / SAMPLES_PER_PIECE as f64);
                eval_piece(&w.x, &w.h, d, w.x(s), tau, &mut work, &mut q);
                if poly.distance(&q, lo, hi) > tol {
                    return false;
                }
            }
        }
    }

    // Accept: x_j goes, h_{j-1} and h_j merge.
    state.x.drain(j * d..(j + 1) * d);
    state.origin.remove(j);
    state.h[j - 1] += state.h[j];
    state.h.remove(j);
    true
}

/// De Boor evaluation of the cubic piece on `[t_s, t_{s+1}]` at `t_s + tau`, from the control
/// points `x_{s-3..=s}` and the intervals around `s` (indices local to the slices).
pub fn eval_piece(x: &[f64], h: &[f64], d: usize, s: usize, tau: f64, work: &mut [f64], out: &mut [f64]) {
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
