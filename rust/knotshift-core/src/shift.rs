//! The knot shift of section 3: shrink one interval `h_{j-1} = t_j - t_{j-1}` (which translates
//! every later knot, NOTES 3) by one-sided bisection on the constraints it touches (NOTES 4, 7),
//! solving (13) from the feasible side.

use crate::constraints::{exact_velocity_in, jerk_ratio_in, touched_ratio, Limits};
use crate::contour::Contour;

/// Most bisection steps on one interval. Bisection of a double-precision bracket stops on its own
/// (the midpoint stops moving) long before; this is the loop's hard cap.
pub const MAX_BISECTION_STEPS: usize = 200;

/// [`relax_interval`] next to a guarded piece stops once its bracket is within this times `eps`
/// of its feasible end (relative). At `1` (within `eps`) the online planner's sweep-mode trials
/// followed other removals on a walk with a tolerance (walks-tol seed 12 of
/// benches/bench_online_hard.py streamed 1.0266 of offline instead of 1.0096); at `1e-3` they do
/// not, for about ten more steps on the first search of such an interval (later ones end at the
/// probe).
pub const HELD_BRACKET: f64 = 1e-3;

/// How [`relax_interval`] searches its bracket `[eta, h_old]`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Bracket {
    /// The paper's bisection (section 3, NOTES 7): the midpoint, about 20 evaluations.
    #[default]
    Bisection,
    /// Regula falsi with the Illinois modification on `ratio(h) - (1 - eps / 2)`, safeguarded by
    /// bisection whenever a step fails to halve the bracket. The ratios are smooth rational
    /// functions of `h` between the kinks where the active constraint changes, so the secant
    /// converges superlinearly; the guarantee is the same one-sided one.
    Illinois,
}

/// What one relaxation did to the interval.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Relaxed {
    /// A touched constraint was already within `eps` of its bound: nothing to gain.
    Binding,
    /// Shrunk by bisection to where a touched constraint is within `eps` of its bound (or, next
    /// to a removed knot, to where the contour tolerance stops it).
    Shrunk,
    /// The interval sits at the floor `eta` (set now or earlier): a candidate for knot removal.
    AtFloor,
}

/// Working data of the planner: control points `x` (row-major `(N+1) x d`) and intervals `h`
/// (`N + 4` entries, see [`crate::constraints`]).
#[derive(Debug, Clone)]
pub struct KnotState {
    pub x: Vec<f64>,
    pub h: Vec<f64>,
    pub d: usize,
    /// Index of the programmed point each control point came from.
    pub origin: Vec<usize>,
    /// Per piece `s` (indexed like `h`): changed by an accepted removal under a contour
    /// tolerance, so it must stay within the tolerance.
    pub guarded: Vec<bool>,
    work: Vec<f64>,
}

impl KnotState {
    /// Builds the state; `x` has `origin.len()` rows of `d`.
    pub fn new(x: Vec<f64>, h: Vec<f64>, d: usize, origin: Vec<usize>) -> Self {
        debug_assert_eq!(x.len(), origin.len() * d);
        debug_assert_eq!(h.len(), origin.len() + 3);
        let guarded = vec![false; h.len()];
        KnotState {
            x,
            h,
            d,
            origin,
            guarded,
            work: vec![0.0; 16 * d],
        }
    }

    /// `N`, the index of the last control point.
    pub fn big_n(&self) -> usize {
        self.origin.len() - 1
    }

    /// The duration `t_{N+1} - t_3`, summed left to right.
    pub fn duration(&self) -> f64 {
        let mut s = 0.0;
        for v in &self.h {
            s += v;
        }
        s
    }

    /// Largest touched ratio if interval `i` had length `value` (NOTES 4).
    pub fn ratio_with(&mut self, i: usize, value: f64, limits: &Limits) -> f64 {
        let old = self.h[i];
        self.h[i] = value;
        let big_n = self.big_n();
        let mut r = touched_ratio(&self.x, &self.h, self.d, big_n, i, limits, &mut self.work);
        if limits.exact_velocity {
            // The velocity on spans s = i-2..=i+2 reads h_i (it reads h_{s-2..=s+2}).
            let lo = i.saturating_sub(2);
            let work = &mut self.work[6 * self.d..];
            r = r.max(exact_velocity_in(
                &self.x,
                &self.h,
                self.d,
                limits,
                lo,
                i + 2,
                work,
            ));
        }
        if limits.jlim.is_some() {
            // The jerk on spans k = i-2..=i+2 reads h_i (constraints module docs).
            let lo = i.saturating_sub(2);
            let work = &mut self.work[11 * self.d..];
            r = r.max(jerk_ratio_in(
                &self.x,
                &self.h,
                self.d,
                limits,
                lo,
                i + 2,
                work,
            ));
        }
        self.h[i] = old;
        r
    }

    /// Whether interval `i` touches a guarded piece (`s = i-2..=i+2`): one whose contour
    /// [`KnotState::guarded_within`] checks.
    pub fn touches_guarded(&self, i: usize) -> bool {
        let (lo, hi) = ((i - 2).max(3), (i + 2).min(self.big_n()));
        lo <= hi && self.guarded[lo..=hi].contains(&true)
    }

    /// Whether, with interval `i` of length `value`, every guarded piece it touches
    /// (`s = i-2..=i+2`) stays within the contour tolerance.
    pub fn guarded_within(&mut self, i: usize, value: f64, contour: &Contour) -> bool {
        if !self.touches_guarded(i) {
            return true;
        }
        let (lo, hi) = ((i - 2).max(3), (i + 2).min(self.big_n()));
        let old = self.h[i];
        self.h[i] = value;
        let d = self.d;
        let (work, q) = self.work[6 * d..].split_at_mut(4 * d);
        let ok = (lo..=hi)
            .filter(|&s| self.guarded[s])
            .all(|s| contour.piece_within(&self.x, &self.h, &self.origin, d, s, work, &mut q[..d]));
        self.h[i] = old;
        ok
    }

    /// The last knot as [`KnotState::knots`] forms it: the duration the result states.
    pub fn end_time(&self, eta: f64) -> f64 {
        knots_after(0.0, &self.h, eta)
    }

    /// The absolute knots `t_0..t_{N+4}` (cumulative sums of the intervals by [`knot_after`]
    /// with the floor `eta`, so that each knot difference is at least `eta`).
    pub fn knots(&self, eta: f64) -> Vec<f64> {
        let mut t = Vec::with_capacity(self.h.len() + 1);
        let mut acc = 0.0;
        t.push(0.0);
        for &v in &self.h {
            acc = knot_after(acc, v, eta);
            t.push(acc);
        }
        t
    }
}

/// The knot time after `t` across an interval `h >= 0`, as every absolute time of the planners
/// is formed: the rounded sum `t + h`, raised by an ulp (at most four) where rounding would put
/// the difference `s - t` (exact for nearby times) of a nonzero interval below `floor` (the
/// plan's `eta`; every interval is at least that). Every knot difference of a result is then at
/// least `eta`, and longer than its interval by at most 1.5 ulps of the time (which the bounds'
/// rounding margin, `16 eps T / eta`, covers). Only intervals within an ulp of the floor can
/// take the slow path, so the test is a well-predicted branch in the running sums.
#[inline(always)]
pub fn knot_after(t: f64, h: f64, floor: f64) -> f64 {
    let s = t + h;
    if h > 0.0 && s - t < floor {
        knot_after_raised(t, floor, s)
    } else {
        s
    }
}

/// `t0` carried across the intervals `h` by [`knot_after`].
#[inline]
pub fn knots_after(t0: f64, h: &[f64], floor: f64) -> f64 {
    h.iter().fold(t0, |t, &v| knot_after(t, v, floor))
}

/// [`knot_after`] where the rounded sum `s` fell below the floor: raised by an ulp until
/// `s - t >= floor` (at most four; `f64::next_up` is newer than the crate's MSRV: the next
/// float above a positive finite `s` is the next bit pattern).
#[cold]
#[inline(never)]
fn knot_after_raised(t: f64, floor: f64, mut s: f64) -> f64 {
    for _ in 0..4 {
        if s - t >= floor || !(s.is_finite() && s > 0.0) {
            break;
        }
        s = f64::from_bits(s.to_bits() + 1);
    }
    s
}

/// Shrinks interval `i` (`3 <= i <= N`; the paper's knot `t_j` with `j = i + 1`) as far as its
/// touched constraints allow, keeping every one of them feasible (and, with a contour, every
/// guarded piece within the tolerance).
///
/// Precondition: the state is feasible (every ratio `<= 1`, guarded pieces within tolerance)
/// and `h[i] >= eta`.
/// Guarantee: afterwards it is still feasible, `eta <= h[i] <=` its old value, and if the
/// result is `Shrunk`, a touched constraint has ratio in `[1 - eps, 1]`, or the contour stopped
/// it, or bisection ran out of representable midpoints (it returns the feasible end). `evals`
/// counts constraint evaluations.
#[allow(clippy::too_many_arguments)]
pub fn relax_interval(
    state: &mut KnotState,
    i: usize,
    limits: &Limits,
    eta: f64,
    eps: f64,
    contour: Option<&Contour>,
    evals: &mut u64,
    bracket: Bracket,
) -> Relaxed {
    let h0 = state.h[i];
    let r0 = state.ratio_with(i, h0, limits);
    *evals += 1;
    if r0 >= 1.0 - eps {
        return Relaxed::Binding;
    }
    if h0 <= eta {
        return Relaxed::AtFloor;
    }
    let feasible = |state: &mut KnotState, value: f64, evals: &mut u64| -> (bool, f64) {
        let r = state.ratio_with(i, value, limits);
        *evals += 1;
        let ok = r <= 1.0 && contour.is_none_or(|c| state.guarded_within(i, value, c));
        (ok, r)
    };
    let (ok_eta, r_eta) = feasible(state, eta, evals);
    if ok_eta {
        state.h[i] = eta;
        return Relaxed::AtFloor;
    }
    // Next to a guarded piece the contour, not a bound, can hold the interval; then no ratio
    // reaches `1 - eps`, and the search would run until its bracket is two neighbouring doubles
    // (about 50 steps, each with a contour check). There the search stops once the bracket is
    // within `HELD_BRACKET eps` of its feasible end, and `h0 (1 - eps)` is tried first: where
    // the contour holds the interval already (a later sweep), that ends it at once.
    let held = contour.is_some() && state.touches_guarded(i);
    if held {
        let probe = h0 * (1.0 - eps);
        if probe > eta && !feasible(state, probe, evals).0 {
            return Relaxed::Shrunk;
        }
    }
    if bracket == Bracket::Illinois {
        return relax_illinois(state, i, limits, eta, eps, held, contour, evals, r0, r_eta);
    }
    // One-sided bisection: `hi` is always feasible, `lo` never.
    let (mut lo, mut hi) = (eta, h0);
    for _ in 0..MAX_BISECTION_STEPS {
        let mid = 0.5 * (lo + hi);
        if !(lo < mid && mid < hi) || (held && hi - lo <= HELD_BRACKET * eps * hi) {
            break;
        }
        let (ok, r) = feasible(state, mid, evals);
        if ok {
            hi = mid;
            if r >= 1.0 - eps {
                break;
            }
        } else {
            lo = mid;
        }
    }
    state.h[i] = hi;
    Relaxed::Shrunk
}

/// [`relax_interval`] by safeguarded regula falsi (see [`Bracket::Illinois`]). Preconditions as
/// there, and `h[i] > eta` is feasible with ratio `r0 < 1 - eps` while `eta` is not. `held`:
/// a guarded piece touches the interval (the bracket stops within relative `HELD_BRACKET eps`, as
/// there).
#[allow(clippy::too_many_arguments)]
fn relax_illinois(
    state: &mut KnotState,
    i: usize,
    limits: &Limits,
    eta: f64,
    eps: f64,
    held: bool,
    contour: Option<&Contour>,
    evals: &mut u64,
    r0: f64,
    r_eta: f64,
) -> Relaxed {
    let target = 1.0 - 0.5 * eps;
    // f = ratio - target: f(hi) < 0 feasible, f(lo) > 0 infeasible. A contour rejection or a
    // non-finite ratio gives no usable value (NaN: bisect).
    let (mut lo, mut hi) = (eta, state.h[i]);
    let mut flo = if r_eta.is_finite() && r_eta > 1.0 {
        r_eta - target
    } else {
        f64::NAN
    };
    let mut fhi = r0 - target;
    let mut side = 0i8; // which end stayed twice in a row (Illinois halving)
    let mut width = hi - lo;
    for _ in 0..MAX_BISECTION_STEPS {
        let secant = if flo.is_finite() && flo > 0.0 && fhi < 0.0 {
            hi - fhi * (hi - lo) / (fhi - flo)
        } else {
            f64::NAN
        };
        // Safeguard: bisect unless the secant point lies well inside the bracket.
        let margin = 0.01 * (hi - lo);
        let mid = if secant.is_finite() && secant > lo + margin && secant < hi - margin {
            secant
        } else {
            0.5 * (lo + hi)
        };
        if !(lo < mid && mid < hi) || (held && hi - lo <= HELD_BRACKET * eps * hi) {
            break;
        }
        let r = state.ratio_with(i, mid, limits);
        *evals += 1;
        let ok = r <= 1.0 && contour.is_none_or(|c| state.guarded_within(i, mid, c));
        if ok {
            hi = mid;
            fhi = r - target;
            if r >= 1.0 - eps {
                break;
            }
            if side == 1 {
                flo *= 0.5;
            }
            side = 1;
        } else {
            lo = mid;
            // A contour rejection or a non-finite ratio gives no slope: bisect next.
            flo = if r.is_finite() && r > 1.0 {
                r - target
            } else {
                f64::NAN
            };
            if side == -1 {
                fhi *= 0.5;
            }
            side = -1;
        }
        // Bisection safeguard: the bracket must at least halve every two steps.
        let w = hi - lo;
        if w > 0.5 * width {
            flo = f64::NAN;
        }
        width = w.max(0.0).min(width);
    }
    state.h[i] = hi;
    Relaxed::Shrunk
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::constraints::Norm;
    use crate::paths;
    use crate::plan::{dedupe_points, initial_intervals, tripled_control_points};

    /// Both brackets keep the one-sided guarantee on every interval of a first sweep: feasible
    /// afterwards, never longer, and a shrunk interval ends with a touched ratio in
    /// `[1 - eps, 1]`; regula falsi needs no more evaluations in all than bisection.
    #[test]
    fn illinois_keeps_the_guarantee_of_bisection() {
        for (pts, d) in [
            (paths::random_smooth(80, 3, 2), 3),
            (paths::circle(50, 1.0), 2),
            (paths::triangle(40), 2),
        ] {
            let limits = Limits::new(&[1.0], &[2.0], Norm::Axis, d).unwrap();
            let (kept, _, _) = dedupe_points(&pts, d).unwrap();
            let (x, origin) = tripled_control_points(&kept, d);
            let h = initial_intervals(&x, d, &limits, 0.005).unwrap();
            let mut totals = vec![];
            for bracket in [Bracket::Bisection, Bracket::Illinois] {
                let mut st = KnotState::new(x.clone(), h.clone(), d, origin.clone());
                let mut evals = 0;
                for i in 3..=st.big_n() {
                    let before = st.h[i];
                    let out =
                        relax_interval(&mut st, i, &limits, 0.005, 1e-6, None, &mut evals, bracket);
                    let r = st.ratio_with(i, st.h[i], &limits);
                    assert!(
                        r <= 1.0 && st.h[i] <= before && st.h[i] >= 0.005,
                        "{bracket:?} i={i}"
                    );
                    if out == Relaxed::Shrunk {
                        assert!(r >= 1.0 - 1e-6, "{bracket:?} i={i}: r={r}");
                    }
                }
                totals.push(evals);
            }
            assert!(totals[1] <= totals[0], "{totals:?}");
        }
    }
}
