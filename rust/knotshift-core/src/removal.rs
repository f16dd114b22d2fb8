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

/// Runs of consecutive intervals at the floor `eta` shorter than this are left to the single
/// removals of [`try_remove`] by [`decimate_floor_runs`]. Measured (interior-point method,
/// benches of the issue-6 note): with runs of at least 2, 4, 8, 16, 32, 64, 128 intervals the
/// CAM path at 3,000 / 10,000 / 30,000 points ended at 14.11 / 14.24 / 14.42 s (2), 13.81 /
/// 13.98 / 14.42 s (16), 13.74 / 14.00 / 14.42 s (32), 13.84 / 14.16 / 15.01 s (128); 20,000
/// random 3-D points 14.37 s up to 16, 14.14 s from 32 on; dense circles, a figure eight and
/// 5,000 random 6-D points within 0.1% of each other from 2 to 128. Short runs sit where the
/// floor gives way to the acceleration bound, and halving the points there puts kinks into
/// the curve that the following barrier solve cannot undo.
pub const MIN_DECIMATION_RUN: usize = 32;

/// [`decimate_floor_runs`] leaves the state alone where the intervals it would merge take less
/// than this share of the motion's duration: it can gain at most about half of their time,
/// and each run's two ends cost some (the spacing of the points doubles there). Measured on the
/// paths of [`MIN_DECIMATION_RUN`]: of 26 decimations, the one undone (a 1,000-point circle,
/// 6.28 s against 6.75 s after it) took 13% of the motion, the one below that (10%, a dense
/// zigzag) gained 0.3%; all others took 27% to 100% and gained 1.7% to 50%.
pub const MIN_DECIMATION_SHARE: f64 = 0.2;

/// The speed-up the bounds leave a stretch at the floor: the median over its constraints
/// `k = lo..=hi` of `min(1 / r_v, 1 / sqrt(r_a))` (control polygon; at unchanged intervals,
/// velocity ratios divide by the factor by which the spacing grows, acceleration ratios by its
/// square), each at most `cap` (also where it is NaN). Shared by the floor decimation's stride
/// ([`run_stride`]) and the online planner's thinning.
pub(crate) fn floor_speedup(
    state: &KnotState,
    limits: &Limits,
    lo: usize,
    hi: usize,
    cap: f64,
) -> f64 {
    let d = state.d;
    let (mut prev, mut cur, mut acc) = (vec![0.0; d], vec![0.0; d], vec![0.0; d]);
    first_derivative_point(&state.x, &state.h, d, lo - 1, &mut prev);
    let mut gains = Vec::with_capacity(hi + 1 - lo);
    for k in lo..=hi {
        first_derivative_point(&state.x, &state.h, d, k, &mut cur);
        second_derivative_point(&prev, &cur, &state.h, k, &mut acc);
        let g =
            (1.0 / limits.velocity_ratio(&cur)).min(1.0 / limits.acceleration_ratio(&acc).sqrt());
        gains.push(if g.is_nan() { cap } else { g.min(cap) });
        std::mem::swap(&mut prev, &mut cur);
    }
    gains.sort_by(f64::total_cmp);
    gains[gains.len() / 2]
}

/// The stride of a floor run's decimation ([`decimate_floor_runs`]): its
/// [`floor_speedup`] truncated, at least 2 (halving), at most [`MAX_DECIMATION_STRIDE`].
fn run_stride(state: &KnotState, limits: &Limits, lo: usize, hi: usize) -> usize {
    let top = MAX_DECIMATION_STRIDE as f64;
    (floor_speedup(state, limits, lo, hi, top) as usize).clamp(2, MAX_DECIMATION_STRIDE)
}

/// The largest stride of [`decimate_floor_runs`].
pub const MAX_DECIMATION_STRIDE: usize = 64;

/// Thins each run of at least [`MIN_DECIMATION_RUN`] consecutive intervals at the floor `eta`
/// at once: with the run's stride `s` ([`run_stride`], 2 to [`MAX_DECIMATION_STRIDE`]), each
/// group of `s` intervals `h_i..h_{i+s-1}` from the run's start merges into one (`x_{i+1}..
/// x_{i+s-1}` go), if the merged intervals take at least [`MIN_DECIMATION_SHARE`] of the
/// duration; then, if a bound broke, stretches time uniformly: every interval by
/// `r = max(r_v, sqrt(r_a), cbrt(r_j))` (times `1 + 1e-9`), the largest velocity, acceleration
/// and jerk ratio, since scaling all of `h` by `r` divides `x^(1)` by `r`, `x^(2)` by `r^2` and
/// `x^(3)` by `r^3` (equations (5), (6)). Returns how many knots went (0: the state is
/// unchanged).
///
/// The stride: at the floor the speed is the spacing over `eta`, so `s` times the spacing at
/// the same intervals runs `s` times faster, which the bounds allow up to `min(1 / r_v,
/// 1 / sqrt(r_a))`. Halving instead (`s = 2` every round) took one round per doubling, and the
/// kept points' spacing doubled in steps where the speed ramps, each a dip (measured,
/// halving / stride: CAM path 100,000 points 22.17 / 14.83 s, 30,000 14.42 / 14.09 s, a
/// circle of 20,000 7.16 / 6.74 s, a zigzag of 8,000 10.80 / 9.42 s, planned in 0.49 of the
/// time at 100,000 points).
///
/// Where the floor binds on a long run, single removals fail: each leaves one merged interval
/// among floor intervals, and the acceleration jumps there. Thinning a whole run keeps the
/// spacing even, and the barrier solve after it ([`crate::plan::improve_jointly`]) moves every
/// interval from the stretch to the new optimum. No contour tolerance applies (the caller
/// checks): the curve moves with the points. The removals are local, the stretch global, so
/// the result is feasible but (much) longer until the next solve; the caller keeps it only if
/// that solve shortens the motion.
///
/// Guarantee: on return every velocity, acceleration and jerk bound of `limits` holds (by the
/// same checks as the planner's), and every interval is at least `eta`.
pub fn decimate_floor_runs(
    state: &mut KnotState,
    limits: &Limits,
    eta: f64,
    evals: &mut u64,
) -> usize {
    let (d, n) = (state.d, state.big_n());
    let mut remove = vec![false; n + 1];
    let (mut count, mut merged) = (0, 0);
    let mut q = 3;
    while q <= n {
        if state.h[q] > eta {
            q += 1;
            continue;
        }
        let start = q;
        while q <= n && state.h[q] <= eta {
            q += 1;
        }
        if q - start >= MIN_DECIMATION_RUN {
            // Intervals start..q are at the floor: merge each group of `stride` of them
            // (h_i..h_{i+stride-1}) by removing x_{i+1}..x_{i+stride-1}.
            let stride = run_stride(state, limits, start, q - 1).min(q - start);
            let mut i = start;
            while i + stride <= q {
                let before = count;
                for (j, r) in remove.iter_mut().enumerate().take(i + stride).skip(i + 1) {
                    if removable(state, j) {
                        *r = true;
                        count += 1;
                    }
                }
                if count > before {
                    merged += count - before + 1;
                }
                i += stride;
            }
        }
    }
    // `merged` floor intervals merge.
    if count == 0 || (merged as f64 * eta) < MIN_DECIMATION_SHARE * state.duration() {
        return 0;
    }
    let mut x = Vec::with_capacity(state.x.len() - count * d);
    let mut origin = Vec::with_capacity(state.origin.len() - count);
    for m in (0..=n).filter(|&m| !remove[m]) {
        x.extend_from_slice(&state.x[m * d..(m + 1) * d]);
        origin.push(state.origin[m]);
    }
    // Removing x_j merges h_{j-1} and h_j (consecutive removals merge all their intervals).
    let mut h = Vec::with_capacity(state.h.len() - count);
    let mut guarded = Vec::with_capacity(state.h.len() - count);
    let mut m = 0;
    while m < state.h.len() {
        let (mut sum, mut g) = (state.h[m], state.guarded[m]);
        m += 1;
        while remove.get(m) == Some(&true) {
            sum += state.h[m];
            g |= state.guarded[m];
            m += 1;
        }
        h.push(sum);
        guarded.push(g);
    }
    let nn = origin.len() - 1;
    let ratios = |x: &[f64], h: &[f64]| {
        let (rv, ra) = crate::constraints::ratios_between(x, h, d, limits, 1, nn);
        (rv, ra, jerk_ratio_between(x, h, d, limits, 3, nn))
    };
    *evals += 1;
    let (rv, ra, rj) = ratios(&x, &h);
    let stretch = rv.max(ra.sqrt()).max(rj.cbrt());
    if !stretch.is_finite() {
        return 0;
    }
    if stretch > 1.0 {
        let factor = stretch * (1.0 + 1e-9);
        for v in &mut h[3..=nn] {
            *v *= factor;
        }
        *evals += 1;
        let (rv, ra, rj) = ratios(&x, &h);
        if !(rv <= 1.0 && ra <= 1.0 && rj <= 1.0) {
            return 0; // rounding: keep the state as it was
        }
    }
    state.x = x;
    state.origin = origin;
    state.h = h;
    state.guarded = guarded;
    count
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::constraints::{all_ratios, Limits, Norm};

    /// A straight line through `m` points, at uniform intervals `h` (all at the floor if
    /// `h == eta`).
    fn line_state(m: usize, h: f64) -> KnotState {
        let mut x = vec![0.0; 3];
        x.extend((0..m).map(|k| k as f64 * 1e-3));
        x.extend([x[x.len() - 1]; 2]);
        let n = x.len() - 1;
        let mut hs = vec![0.0; n + 4];
        for v in &mut hs[3..=n] {
            *v = h;
        }
        let origin = (0..=n).collect();
        KnotState::new(x, hs, 1, origin)
    }

    #[test]
    fn a_long_floor_run_loses_every_other_knot_and_stays_feasible() {
        let eta = 0.005;
        let limits = Limits::new(&[0.5], &[50.0], Norm::Axis, 1).unwrap();
        let mut st = line_state(200, eta);
        let (rv, ra) = all_ratios(&st.x, &st.h, 1, &limits);
        assert!(rv <= 1.0 && ra <= 1.0, "{rv} {ra}");
        let n_before = st.big_n();
        let mut evals = 0;
        let k = decimate_floor_runs(&mut st, &limits, eta, &mut evals);
        assert!(k > 0);
        assert_eq!(st.big_n(), n_before - k);
        // One run h_3..=h_N: pairs (h_3, h_4), (h_5, h_6), ... remove x_4, x_6, ... up to the
        // last removable x_{N-3}.
        assert_eq!(k, (4..=n_before - 3).step_by(2).count());
        let (rv, ra) = all_ratios(&st.x, &st.h, 1, &limits);
        assert!(rv <= 1.0 && ra <= 1.0, "{rv} {ra}");
        assert!(st.h[3..=st.big_n()].iter().all(|&h| h >= eta));
        assert_eq!(st.h.len(), st.big_n() + 4);
        assert_eq!(st.origin.len(), st.big_n() + 1);
    }

    #[test]
    fn a_floor_run_far_below_the_speed_bound_is_thinned_by_its_stride() {
        // Speed at the floor 1e-3 / eta = 0.2 against V = 2: the bounds leave a speed-up of 10
        // (9.99... by rounding, truncated to 9), so each group of 9 intervals merges (8 knots of
        // 9 go), not every other one.
        let eta = 0.005;
        let limits = Limits::new(&[2.0], &[50.0], Norm::Axis, 1).unwrap();
        let mut st = line_state(400, eta);
        let n_before = st.big_n();
        assert!((9..=10).contains(&run_stride(&st, &limits, 3, n_before)));
        let mut evals = 0;
        let k = decimate_floor_runs(&mut st, &limits, eta, &mut evals);
        assert!(k > 8 * n_before / 10, "{k} of {n_before}");
        assert_eq!(st.big_n(), n_before - k);
        let (rv, ra) = all_ratios(&st.x, &st.h, 1, &limits);
        assert!(rv <= 1.0 && ra <= 1.0, "{rv} {ra}");
        assert!(st.h[3..=st.big_n()].iter().all(|&h| h >= eta));
        // The merged intervals are groups of 9 floor intervals (before any stretch).
        let merged = st.h[3..=st.big_n()]
            .iter()
            .filter(|&&h| h > 5.0 * eta)
            .count();
        assert!(merged >= n_before / 10 - 2, "{merged}");
        assert_eq!(st.h.len(), st.big_n() + 4);
        assert_eq!(st.origin.len(), st.big_n() + 1);
    }

    #[test]
    fn intervals_above_the_floor_or_short_runs_are_left_alone() {
        let eta = 0.005;
        let limits = Limits::new(&[0.5], &[50.0], Norm::Axis, 1).unwrap();
        let mut evals = 0;
        let mut above = line_state(200, 2.0 * eta);
        assert_eq!(decimate_floor_runs(&mut above, &limits, eta, &mut evals), 0);
        let mut short = line_state(200, 2.0 * eta);
        for v in &mut short.h[10..10 + MIN_DECIMATION_RUN - 1] {
            *v = eta;
        }
        let before = short.h.clone();
        assert_eq!(decimate_floor_runs(&mut short, &limits, eta, &mut evals), 0);
        assert_eq!(short.h, before);
    }
}
