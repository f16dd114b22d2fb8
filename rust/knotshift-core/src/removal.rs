//! Knot removal (section 3, NOTES 8): when the interval `h_{j-1}` has reached the floor `eta`,
//! try removing the knot `t_j` together with the control point `x_j`. The removal is accepted
//! only if every constraint it changes still holds and, with a contour tolerance, every curve
//! piece it changes stays within it of the programmed polyline (measured on samples, not
//! assumed from the paper's "the curve is straight there"). Those pieces are then *guarded*:
//! later knot shifts must keep them within the tolerance too ([`crate::shift`]).
//!
//! Removing `t_j` merges `h_{j-1}` and `h_j`; it changes `x^(1)_k` for `k = j-3..=j`,
//! `x^(2)_k` for `k = j-3..=j+1` and the curve pieces `s = j-3..=j+2` (indices after removal).
//! Everything else keeps its value under the index shift.

use crate::constraints::{
    exact_velocity_in, first_derivative_point, jerk_ratio_between, second_derivative_point, Limits,
};
use crate::contour::Contour;
use crate::shift::KnotState;

/// Whether `x_j` may be removed at all: the tripled end points `x_0..x_2` and `x_{N-2}..x_N`
/// never are.
pub fn removable(state: &KnotState, j: usize) -> bool {
    j >= 3 && j + 3 <= state.big_n()
}

/// Tries to remove knot `t_j` and control point `x_j` (precondition: [`removable`]). Applies it
/// and returns `true` if accepted. `evals` counts constraint evaluations.
pub fn try_remove(
    state: &mut KnotState,
    j: usize,
    limits: &Limits,
    contour: Option<&Contour>,
    evals: &mut u64,
) -> bool {
    let d = state.d;
    let n_new = state.big_n() - 1;
    // A copy of new indices a..=bx (control points) and a..=bh (intervals) after the removal.
    let a = j.saturating_sub(7);
    let bx = (j + 3).min(n_new);
    let bh = (j + 5).min(n_new + 3);
    let old = |m: usize| if m < j { m } else { m + 1 };
    let mut x = Vec::with_capacity((bx - a + 1) * d);
    let mut origin = Vec::with_capacity(bx - a + 1);
    for m in a..=bx {
        let o = old(m);
        x.extend_from_slice(&state.x[o * d..(o + 1) * d]);
        origin.push(state.origin[o]);
    }
    let h: Vec<f64> = (a..=bh)
        .map(|m| match (m + 1).cmp(&j) {
            std::cmp::Ordering::Less => state.h[m],
            std::cmp::Ordering::Equal => state.h[j - 1] + state.h[j],
            std::cmp::Ordering::Greater => state.h[m + 1],
        })
        .collect();
    let local = |k: usize| k - a;

    // Constraints changed by the removal, in new indices.
    *evals += 1;
    let mut x1_prev = vec![0.0; d];
    let mut x1 = vec![0.0; d];
    let mut x2 = vec![0.0; d];
    let k_lo = j.saturating_sub(4).max(1);
    for k in k_lo..=(j + 1).min(n_new) {
        first_derivative_point(&x, &h, d, local(k), &mut x1);
        if !limits.exact_velocity && k + 3 >= j && k <= j && limits.velocity_ratio(&x1) > 1.0 {
            return false;
        }
        if k > k_lo && k >= 2 && k + 3 >= j {
            second_derivative_point(&x1_prev, &x1, &h, local(k), &mut x2);
            if limits.acceleration_ratio(&x2) > 1.0 {
                return false;
            }
        }
        std::mem::swap(&mut x1_prev, &mut x1);
    }

    // With the exact velocity bound, the velocity on spans s = j-3..=j+2 reads the changed
    // x^(1) or the merged interval (span s reads x^(1)_{s-2..=s} and h_{s-1..=s+1}).
    if limits.exact_velocity {
        let (lo, hi) = (j.saturating_sub(3).max(3).max(a + 3), (j + 2).min(n_new));
        let mut work = vec![0.0; 4 * d];
        if lo <= hi && exact_velocity_in(&x, &h, d, limits, local(lo), local(hi), &mut work) > 1.0 {
            return false;
        }
    }
    // The jerk on spans k = j-3..=j+2 reads the changed x^(2) and the merged interval; the local
    // copy holds everything from x^(1)_{a+1} on.
    if limits.jlim.is_some() {
        let (lo, hi) = (j.saturating_sub(3).max(3).max(a + 3), (j + 2).min(n_new));
        if lo <= hi && jerk_ratio_between(&x, &h, d, limits, local(lo), local(hi)) > 1.0 {
            return false;
        }
    }

    let (s_lo, s_hi) = (j.saturating_sub(3).max(3), (j + 2).min(n_new));
    if let Some(c) = contour {
        let mut q = vec![0.0; d];
        let mut work = vec![0.0; 4 * d];
        for s in s_lo..=s_hi {
            if !c.piece_within(&x, &h, &origin, d, local(s), &mut work, &mut q) {
                return false;
            }
        }
    }

    // Accept: x_j goes, h_{j-1} and h_j merge, the changed pieces are guarded.
    state.x.drain(j * d..(j + 1) * d);
    state.origin.remove(j);
    state.h[j - 1] += state.h[j];
    state.h.remove(j);
    state.guarded[j - 1] |= state.guarded[j];
    state.guarded.remove(j);
    if contour.is_some() {
        for s in s_lo..=s_hi {
            state.guarded[s] = true;
        }
    }
    true
}
