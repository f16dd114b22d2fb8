//! The offline planner: programmed points in, a feasible rest-to-rest cubic B-spline out.
//!
//! 1. Merge identical consecutive points, triple the first and the last (NOTES 1): control
//!    points `x_0 = x_1 = x_2 = p_0`, `x_3..x_{N-3} = p_1..p_{M-2}`, `x_{N-2} = x_{N-1} = x_N =
//!    p_{M-1}`, `N = M + 3`.
//! 2. Initial knots (NOTES 2): clamped uniform, stretched by the smallest factor `lambda` that
//!    makes every bound hold (velocity scales with `1/lambda`, acceleration with `1/lambda^2`)
//!    and every interval at least `eta`.
//! 3. Sweeps: for every interval `h_3..h_N` in turn (the paper's `t_j`, `j = 4..N+1`), shrink it
//!    by one-sided bisection ([`crate::shift`]); where it reaches `eta`, try knot removal
//!    ([`crate::removal`]). Repeat until a sweep shortens the duration by less than `1e-9`
//!    relative and removes nothing, or `max_sweeps`.
//!
//! The interval `h_N` (knot `t_{N+1}`, the end knot) is shrunk too: the paper's `j = 4..N`
//! would leave the last interval at its stretched initial length, and Theorem 1's property (10)
//! would fail there.

use crate::bspline::BSpline;
use crate::constraints::{all_ratios, jerk_ratio_between, ratios_between, Limits, Norm};
use crate::contour::{segment_spheres, segment_twins, Contour, Polyline};
use crate::error::{check_finite_matrix, KnotshiftError, Result};
use crate::kinematics::TwoLinkArm;
use crate::optimize::{optimize_intervals, BarrierOptions};
use crate::removal::{decimate_floor_runs, removable, try_remove};
use crate::shift::{relax_interval, Bracket, KnotState, Relaxed};
use std::time::Instant;

/// Largest bound margin [`rounding_margin`] accepts: beyond it the motion is too long for its
/// knot intervals in double precision.
pub const MAX_ROUNDING_MARGIN: f64 = 1e-4;

/// `16 eps T0 / eta` for the initial intervals `h` (duration `T0`, every interval `>= eta`):
/// more than three times the relative rounding a returned interval can suffer (`2 eps T / eta`),
/// so bounds shrunk by it hold on the returned absolute knots. Errors beyond
/// [`MAX_ROUNDING_MARGIN`].
pub fn rounding_margin(h: &[f64], eta: f64) -> Result<f64> {
    let mut t0 = 0.0;
    for v in h {
        t0 += v;
    }
    let margin = 16.0 * f64::EPSILON * t0 / eta;
    if margin.is_nan() || margin > MAX_ROUNDING_MARGIN {
        return Err(KnotshiftError::parameter(
            "eta",
            format!("{eta:?}"),
            format!(
                "the motion would last up to {t0:e} s, too long for intervals of {eta:e} s in double precision (knot times would round by {margin:e} of an interval); raise eta or rescale the path"
            ),
        ));
    }
    Ok(margin)
}

/// Relative decrease of the duration below which the sweeps stop.
pub const CONVERGENCE_TOL: f64 = 1e-9;

/// Options of [`plan`]; the defaults are the paper's.
#[derive(Debug, Clone, PartialEq)]
pub struct PlanOptions {
    /// Floor on every knot interval: the controller's reaction time (about 5 ms).
    pub eta: f64,
    /// Relative tolerance on a binding constraint: bisection stops at ratio in `[1 - eps, 1]`.
    pub eps: f64,
    /// Try knot removal where an interval reaches `eta`.
    pub remove_knots: bool,
    /// Largest distance a removal may put the curve from the programmed polyline.
    pub tolerance: Option<f64>,
    /// Cap on the number of sweeps.
    pub max_sweeps: usize,
    /// The algorithm (see [`Method`]).
    pub method: Method,
    /// Optional jerk bound `J` (per axis or Euclidean, like the other bounds): `|x'''| <= J`
    /// exactly, on the piecewise constant jerk (see [`crate::constraints`]).
    pub jmax: Option<Vec<f64>>,
    /// Bound the velocity by its exact maximum on each span instead of the control polygon
    /// of (5) ([`crate::constraints::exact_velocity_in`]). Off by default (the paper's bound).
    pub exact_velocity: bool,
    /// How each interval's shrink searches its bracket. The sweep method is the paper's
    /// bisection; the interior-point method's polishing sweeps use regula falsi
    /// ([`Bracket::Illinois`]) whatever this says.
    pub bracket: Bracket,
    /// With [`Method::InteriorPoint`], `remove_knots` and no contour tolerance: halve the
    /// knots of long runs of intervals at the floor `eta` between barrier rounds
    /// ([`crate::removal::decimate_floor_runs`], kept only where it shortens the motion). On by
    /// default; off, the method keeps to single removals (as the online planner's pushes do).
    pub decimate: bool,
    /// With [`Method::InteriorPoint`]: also run the barrier rounds from the sweeps' result, not
    /// only where that result is shorter than theirs from the uniform stretch, and keep the
    /// shortest. Problem (8) is not convex and the two starts can end in different local
    /// optima, mostly through knot removal (the sweeps' removals can be the better start): on
    /// 500 seeded random paths 26 came out more than 1% shorter (by up to 17.5%; 23 of them
    /// among 100 smooth paths with 2% noise; the Fig. 2 triangle 2.5%), none longer, for 1.6
    /// times the planning time (median). Off by default.
    pub multistart: bool,
}

/// How [`plan`] shortens the motion.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Method {
    /// The paper's sweeps of one-sided bisection (section 3), exactly as the reference has them.
    Sweep,
    /// The sweeps, then all intervals jointly by the barrier method of [`crate::optimize`]
    /// (problem (8)), then sweeps again to make the bounds hold with equality.
    #[default]
    InteriorPoint,
}

impl std::str::FromStr for Method {
    type Err = KnotshiftError;
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "sweep" => Ok(Method::Sweep),
            "interior-point" => Ok(Method::InteriorPoint),
            other => Err(KnotshiftError::parameter(
                "method",
                format!("'{other}'"),
                "unknown method; expected 'interior-point' (problem (8) in all intervals jointly) or 'sweep' (the paper's one-interval bisection)",
            )),
        }
    }
}

impl Method {
    /// The name accepted by `from_str`.
    pub fn name(self) -> &'static str {
        match self {
            Method::Sweep => "sweep",
            Method::InteriorPoint => "interior-point",
        }
    }
}

impl Default for PlanOptions {
    fn default() -> Self {
        PlanOptions {
            eta: 0.005,
            eps: 1e-6,
            remove_knots: true,
            tolerance: None,
            max_sweeps: 1000,
            method: Method::default(),
            jmax: None,
            exact_velocity: false,
            bracket: Bracket::Bisection,
            decimate: true,
            multistart: false,
        }
    }
}

impl PlanOptions {
    /// Checks every option's range.
    pub fn validate(&self) -> Result<()> {
        if !(self.eta.is_finite() && self.eta > 0.0) {
            return Err(KnotshiftError::parameter(
                "eta",
                self.eta,
                "must be a positive finite number (seconds)",
            ));
        }
        if !(self.eps > 0.0 && self.eps < 1.0) {
            return Err(KnotshiftError::parameter(
                "eps",
                self.eps,
                "must lie in the open interval (0, 1)",
            ));
        }
        if let Some(tol) = self.tolerance {
            if !(tol.is_finite() && tol > 0.0) {
                return Err(KnotshiftError::parameter(
                    "tolerance",
                    tol,
                    "must be a positive finite number or None",
                ));
            }
        }
        if self.max_sweeps == 0 {
            return Err(KnotshiftError::parameter(
                "max_sweeps",
                0,
                "must be at least 1",
            ));
        }
        Ok(())
    }
}

/// What the planner did.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct PlanStats {
    /// Duration of the uniformly stretched initial knots.
    pub initial_duration: f64,
    /// Duration of the result, `t_{N+1} - t_3`.
    pub duration: f64,
    /// Sweeps run.
    pub sweeps: usize,
    /// Knots (and control points) removed.
    pub knots_removed: usize,
    /// Constraint evaluations (one per trial interval length or removal candidate).
    pub constraint_evaluations: u64,
    /// Whether the sweeps stopped by the convergence test rather than by `max_sweeps`.
    pub converged: bool,
    /// Wall time of the planning, seconds.
    pub wall_time: f64,
    /// Newton steps of the interior-point method (0 for the sweep).
    pub newton_steps: usize,
}

/// The result of [`plan`].
#[derive(Debug, Clone, PartialEq)]
pub struct Plan {
    /// The trajectory: a clamped cubic B-spline on `[0, duration]`.
    pub spline: BSpline,
    pub stats: PlanStats,
    /// Input row indices of the programmed points whose control point was removed, ascending.
    pub removed_points: Vec<usize>,
    /// Input row indices dropped because they repeat the row before them exactly.
    pub merged_points: Vec<usize>,
}

/// Validates `points` (row-major `m x dim`) and merges exact consecutive duplicates. Returns the
/// kept rows (row-major) and for each kept row its input index, plus the merged indices.
pub fn dedupe_points(points: &[f64], dim: usize) -> Result<(Vec<f64>, Vec<usize>, Vec<usize>)> {
    if dim == 0 {
        return Err(KnotshiftError::shape(
            "points",
            "must have at least one column (dimension d >= 1)",
        ));
    }
    if !points.len().is_multiple_of(dim) {
        return Err(KnotshiftError::shape(
            "points",
            format!("length {} is not a multiple of d = {dim}", points.len()),
        ));
    }
    let m = points.len() / dim;
    if m < 2 {
        return Err(KnotshiftError::shape(
            "points",
            format!(
                "has {m} row{}; at least 2 points are needed",
                if m == 1 { "" } else { "s" }
            ),
        ));
    }
    check_finite_matrix("points", points, dim)?;
    let mut kept = Vec::with_capacity(points.len());
    let mut index = Vec::with_capacity(m);
    let mut merged = Vec::new();
    for r in 0..m {
        let row = &points[r * dim..(r + 1) * dim];
        if r > 0 && row == &points[(r - 1) * dim..r * dim] {
            merged.push(r);
            continue;
        }
        kept.extend_from_slice(row);
        index.push(r);
    }
    if index.len() < 2 {
        return Err(KnotshiftError::shape(
            "points",
            format!("all {m} points are identical; there is no motion to plan"),
        ));
    }
    Ok((kept, index, merged))
}

/// Control points with tripled ends (NOTES 1) and their programmed-point origins.
pub fn tripled_control_points(points: &[f64], dim: usize) -> (Vec<f64>, Vec<usize>) {
    let m = points.len() / dim;
    let mut x = Vec::with_capacity((m + 4) * dim);
    x.extend_from_slice(&points[..dim]);
    x.extend_from_slice(&points[..dim]);
    x.extend_from_slice(points);
    x.extend_from_slice(&points[(m - 1) * dim..]);
    x.extend_from_slice(&points[(m - 1) * dim..]);
    let mut origin = vec![0, 0];
    origin.extend(0..m);
    origin.extend([m - 1, m - 1]);
    (x, origin)
}

/// Uniform intervals stretched by the smallest `lambda` that makes every bound hold and every
/// interval at least `eta` (section 3: velocity scales with `lambda^-1`, acceleration with
/// `lambda^-2`). Returns the feasible interval vector.
pub fn initial_intervals(x: &[f64], d: usize, limits: &Limits, eta: f64) -> Result<Vec<f64>> {
    let big_n = x.len() / d - 1;
    let mut h = vec![0.0; big_n + 4];
    for v in &mut h[3..=big_n] {
        *v = 1.0;
    }
    // Velocity scales with 1/lambda, acceleration with 1/lambda^2, jerk with 1/lambda^3.
    let (rv, ra) = ratios_between(x, &h, d, limits, 1, big_n);
    let rj = jerk_ratio_between(x, &h, d, limits, 3, big_n);
    let mut lambda = rv.max(ra.sqrt()).max(rj.cbrt()).max(eta);
    for _ in 0..64 {
        if !lambda.is_finite() {
            break;
        }
        for v in &mut h[3..=big_n] {
            *v = lambda;
        }
        let (rv, ra) = all_ratios(x, &h, d, limits);
        if rv <= 1.0 && ra <= 1.0 {
            return Ok(h);
        }
        lambda *= 1.0 + 4.0 * f64::EPSILON;
    }
    Err(KnotshiftError::parameter(
        "points",
        "(scale)",
        format!("no finite uniform stretch makes the bounds hold (stretch factor {lambda}); rescale the path or the bounds"),
    ))
}

/// Which constraint sets the uniform stretch of [`initial_intervals`] (the largest of the
/// velocity ratio, the square root of the acceleration ratio and the cube root of the jerk
/// ratio at unit intervals), named by the input rows it reads (`origin`: kept row of each control
/// point; `index`: input row of each kept row) and its bound: for the error of a motion too
/// long for double precision, which the path's extent against the bounds causes rather than
/// `eta` alone.
fn stretch_cause(
    x: &[f64],
    d: usize,
    limits: &Limits,
    origin: &[usize],
    index: &[usize],
) -> String {
    let big_n = x.len() / d - 1;
    let mut h = vec![0.0; big_n + 4];
    for v in &mut h[3..=big_n] {
        *v = 1.0;
    }
    // (stretch, what, bound, first control point read, constraint index)
    let mut best: Option<(f64, &str, &str, usize, usize)> = None;
    for k in 1..=big_n {
        let (rv, ra) = ratios_between(x, &h, d, limits, k, k);
        let rj = if k >= 3 && limits.jlim.is_some() {
            jerk_ratio_between(x, &h, d, limits, k, k)
        } else {
            0.0
        };
        let mut candidates = vec![(rv, "velocity", "vmax", k - 1)];
        if k >= 2 {
            candidates.push((ra.sqrt(), "acceleration", "amax", k - 2));
        }
        if k >= 3 {
            candidates.push((rj.cbrt(), "jerk", "jmax", k - 3));
        }
        for (c, what, bound, first) in candidates {
            // NaN (an overflowing difference) wins too: it is the cause.
            if best.is_none_or(|b| c > b.0 || (c.is_nan() && !b.0.is_nan())) {
                best = Some((c, what, bound, first, k));
            }
        }
    }
    let Some((c, what, bound, first, k)) = best else {
        return String::new();
    };
    let mut rows: Vec<usize> = (first..=k).map(|j| index[origin[j]]).collect();
    rows.dedup();
    let rows = rows
        .iter()
        .map(|r| r.to_string())
        .collect::<Vec<_>>()
        .join(", ");
    format!(
        "; the longest interval is set by the {what} through points [{rows}] against {bound} (a uniform stretch of {c:e} s per interval)"
    )
}

/// `err` (from [`rounding_margin`]) with [`stretch_cause`] appended to its rule.
pub(crate) fn with_stretch_cause(
    err: KnotshiftError,
    x: &[f64],
    d: usize,
    limits: &Limits,
    origin: &[usize],
    index: &[usize],
) -> KnotshiftError {
    match err {
        KnotshiftError::Parameter { arg, value, rule } => KnotshiftError::Parameter {
            arg,
            value,
            rule: rule + &stretch_cause(x, d, limits, origin, index),
        },
        other => other,
    }
}

/// How far left of a changed interval the next sweep must look again (see
/// [`sweep_to_fixpoint`]).
pub const SWEEP_REACH: usize = 6;
/// [`SWEEP_REACH`] with a jerk bound or the exact velocity bound: the jerk and the velocity on
/// span `k` read `h_{k-2..=k+2}`, so relaxing interval `i` reads `h_{i-4..=i+4}`.
pub const SWEEP_REACH_JERK: usize = 8;

/// What [`sweep_to_fixpoint`] did.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct SweepOutcome {
    /// Sweeps run.
    pub sweeps: usize,
    /// Knots removed.
    pub removed: usize,
    /// Whether the last sweep met the convergence test (rather than `max_sweeps` ending it).
    pub converged: bool,
}

/// Sweeps the intervals `first..=N` (section 3): relax each ([`relax_interval`]); where one
/// sits at `eta`, try removing its knot ([`try_remove`]) and relax the merged interval again.
/// Repeats until a sweep removes nothing and shortens the duration by at most
/// [`CONVERGENCE_TOL`] relative, or `opts.max_sweeps`.
///
/// Intervals below `first` are frozen, and so is every control point a removal would need
/// below `first + 1`. The first sweep starts at `start` (`>= first`): a caller that changed
/// nothing left of `start + SWEEP_REACH` since the last fixpoint loses nothing. After it, a sweep starts [`SWEEP_REACH`] intervals before
/// the lowest interval the previous sweep changed: relaxing interval `i` reads only
/// `h_{i-3..=i+3}` (with a contour, guarded pieces read `h_{i-4..=i+4}`, and a removal at `i`
/// marks pieces up to `i+3` guarded), so an interval further left would find exactly what it
/// found before. The result is therefore bit for bit that of full sweeps (the NumPy reference
/// sweeps in full; the parity tests hold the two equal).
pub fn sweep_to_fixpoint(
    state: &mut KnotState,
    first: usize,
    start: usize,
    limits: &Limits,
    opts: &PlanOptions,
    contour: Option<&Contour>,
    evals: &mut u64,
) -> SweepOutcome {
    sweep_blocked(
        state,
        first,
        start,
        limits,
        opts,
        contour,
        evals,
        SWEEP_BLOCK,
    )
}

/// Intervals one block of a long sweep works on (see [`sweep_blocked`]).
pub const SWEEP_BLOCK: usize = 2048;
/// Context copied on each side of a block: every read of a relaxation or removal at interval
/// `i` stays within `i - 7 ..= i + 5`.
const BLOCK_CONTEXT: usize = 8;

/// [`sweep_to_fixpoint`] with a block size: on a long spline, each sweep runs block by block
/// on a copy of `block` intervals plus [`BLOCK_CONTEXT`] on each side, and writes the block
/// back with one splice. A removal then moves only the block, not the whole tail, so a sweep
/// costs O(N) instead of O(N x removals). The steps and their order are unchanged, so the
/// result is bit for bit that of `block = usize::MAX` (tested).
#[allow(clippy::too_many_arguments)]
pub fn sweep_blocked(
    state: &mut KnotState,
    first: usize,
    start: usize,
    limits: &Limits,
    opts: &PlanOptions,
    contour: Option<&Contour>,
    evals: &mut u64,
    block: usize,
) -> SweepOutcome {
    let mut out = SweepOutcome::default();
    let mut duration = state.duration();
    let mut start = start.max(first);
    for sweep in 1..=opts.max_sweeps {
        let mut removed_now = 0;
        let mut lowest_changed = usize::MAX;
        let mut i = start;
        loop {
            let n = state.big_n();
            if i > n {
                break;
            }
            if block == usize::MAX || n - i < 2 * block + 2 * BLOCK_CONTEXT || i < BLOCK_CONTEXT {
                // The rest in place (short splines, the end, and the start).
                let stop = if i < BLOCK_CONTEXT
                    && block != usize::MAX
                    && n - i >= 2 * block + 2 * BLOCK_CONTEXT
                {
                    Some(BLOCK_CONTEXT)
                } else {
                    None
                };
                let r = sweep_range(state, i, stop, first, 0, limits, opts, contour, evals);
                removed_now += r.removed;
                lowest_changed = lowest_changed.min(r.lowest_changed);
                i = r.next;
                if stop.is_none() {
                    break;
                }
                continue;
            }
            // Block [i, i + block) on a copy of rows a..c (intervals a..c+3).
            let a = i - BLOCK_CONTEXT;
            let c = i + block + BLOCK_CONTEXT;
            let d = state.d;
            let mut local = KnotState::new(
                state.x[a * d..c * d].to_vec(),
                state.h[a..c + 3].to_vec(),
                d,
                state.origin[a..c].to_vec(),
            );
            local.guarded.copy_from_slice(&state.guarded[a..c + 3]);
            let r = sweep_range(
                &mut local,
                i - a,
                Some(i - a + block),
                first,
                a,
                limits,
                opts,
                contour,
                evals,
            );
            removed_now += r.removed;
            if r.lowest_changed != usize::MAX {
                lowest_changed = lowest_changed.min(r.lowest_changed + a);
            }
            state.x.splice(a * d..c * d, local.x);
            state.h.splice(a..c + 3, local.h);
            state.origin.splice(a..c, local.origin);
            state.guarded.splice(a..c + 3, local.guarded);
            i = r.next + a;
        }
        out.sweeps = sweep;
        out.removed += removed_now;
        let now = state.duration();
        let decrease = duration - now;
        duration = now;
        if removed_now == 0 && decrease <= CONVERGENCE_TOL * now {
            out.converged = true;
            break;
        }
        let reach = if limits.jlim.is_some() || limits.exact_velocity {
            SWEEP_REACH_JERK
        } else {
            SWEEP_REACH
        };
        start = lowest_changed.saturating_sub(reach).max(first);
    }
    out
}

/// What [`sweep_range`] did (indices local to the state it ran on).
struct RangeOutcome {
    removed: usize,
    lowest_changed: usize,
    /// The first interval not processed.
    next: usize,
}

/// One sweep's steps over intervals `from..` of `state`: up to (not including) `until` after
/// removals shift it, or to the end. `offset` is the global index of the state's local 0 (for
/// the frozen limit `first`, which is global).
#[allow(clippy::too_many_arguments)]
fn sweep_range(
    state: &mut KnotState,
    from: usize,
    until: Option<usize>,
    first: usize,
    offset: usize,
    limits: &Limits,
    opts: &PlanOptions,
    contour: Option<&Contour>,
    evals: &mut u64,
) -> RangeOutcome {
    let mut out = RangeOutcome {
        removed: 0,
        lowest_changed: usize::MAX,
        next: from,
    };
    let mut i = from;
    let mut until = until;
    while i <= state.big_n() && until.is_none_or(|u| i < u) {
        let before = state.h[i];
        let outcome = relax_interval(
            state,
            i,
            limits,
            opts.eta,
            opts.eps,
            contour,
            evals,
            opts.bracket,
        );
        if state.h[i] != before {
            out.lowest_changed = out.lowest_changed.min(i);
        }
        let j = i + 1;
        if outcome == Relaxed::AtFloor
            && opts.remove_knots
            && j + offset > first
            && removable(state, j)
            && try_remove(state, j, limits, contour, evals)
        {
            out.removed += 1;
            out.lowest_changed = out.lowest_changed.min(i);
            if let Some(u) = until.as_mut() {
                *u -= 1; // the block's end moved left with the removal
            }
            continue; // the merged interval is now h_i: relax it again
        }
        i += 1;
    }
    out.next = i;
    out
}

/// What [`improve_jointly`] did.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct JointOutcome {
    pub newton_steps: usize,
    /// Polishing sweeps run after the barrier method.
    pub sweeps: usize,
    /// Knots the polishing sweeps removed.
    pub removed: usize,
    /// Whether the barrier method met its gap and the polishing sweeps converged.
    pub converged: bool,
}

impl From<SweepOutcome> for JointOutcome {
    fn from(sw: SweepOutcome) -> Self {
        JointOutcome {
            newton_steps: 0,
            sweeps: sw.sweeps,
            removed: sw.removed,
            converged: sw.converged,
        }
    }
}

impl JointOutcome {
    /// This outcome together with the sweeps `sw` run before or after it, counting
    /// `newton_steps` Newton steps in all.
    fn with_sweeps(self, sw: &SweepOutcome, newton_steps: usize) -> JointOutcome {
        JointOutcome {
            newton_steps,
            sweeps: self.sweeps + sw.sweeps,
            removed: self.removed + sw.removed,
            converged: self.converged && sw.converged,
        }
    }
}

/// Most rounds of barrier solve and knot removal in [`improve_jointly`] (rounds that follow a
/// floor decimation do not count: each is needed to re-solve from the decimation's stretch).
pub const MAX_JOINT_ROUNDS: usize = 4;

/// Most floor decimations in one [`improve_jointly`]: each halves the knots of the runs it
/// takes, so a run of `L` intervals is gone after `log2(L / MIN_DECIMATION_RUN)` of them
/// (measured: 4 to 5 on 10,000 to 30,000 dense points, before the one that does not pay).
pub const MAX_DECIMATIONS: usize = 24;

/// Whether [`improve_jointly`] decimates floor runs: the option, knot removal, no contour
/// tolerance (the decimation does not check the contour).
pub fn decimates(opts: &PlanOptions, contour: Option<&Contour>) -> bool {
    opts.decimate && opts.remove_knots && contour.is_none()
}

/// The interior-point stage of [`Method::InteriorPoint`] on a feasible state: rounds of
///
/// 1. [`optimize_intervals`] over every interval not within two of a guarded piece (the contour
///    error of a guarded piece depends on `h_{s-2..=s+2}`);
/// 2. sweeps from the result, which push the constraints the barrier left strictly inside to
///    equality (`eps`) and may remove knots;
/// 3. with `remove_knots`, a removal pass over every interval at the floor `eta` (the barrier
///    optimum often has a bound active there too, where the sweep would not try removal);
/// 4. where [`decimates`], [`crate::removal::decimate_floor_runs`]: long runs at the floor are
///    thinned by their stride (groups of 2 to 64 intervals merge, as far as the bounds leave
///    room) and time stretches until feasible; the next round solves from there, and
///    if its result is not shorter than the state before the decimation, that state comes back
///    and the rounds go on from it without decimation (as they would have without it);
///
/// repeated while knots go, at most [`MAX_JOINT_ROUNDS`] times (plus the rounds after
/// decimations). Never lengthens the motion.
pub fn improve_jointly(
    state: &mut KnotState,
    limits: &Limits,
    opts: &PlanOptions,
    contour: Option<&Contour>,
    evals: &mut u64,
) -> JointOutcome {
    let mut out = JointOutcome {
        converged: true,
        ..Default::default()
    };
    // The state before the last decimation, its convergence and the knots its round removed,
    // until the round after it shows whether it paid.
    let mut before_decimation: Option<(KnotState, bool, usize)> = None;
    let (mut rounds, mut decimations) = (0, 0);
    let mut decimating = decimates(opts, contour);
    loop {
        let n = state.h.len();
        let mut frozen = vec![false; n];
        for (s, &g) in state.guarded.iter().enumerate() {
            if g {
                for f in frozen
                    .iter_mut()
                    .take((s + 3).min(n))
                    .skip(s.saturating_sub(2))
                {
                    *f = true;
                }
            }
        }
        let bo = optimize_intervals(state, limits, opts.eta, &frozen, &BarrierOptions::default());
        *evals += bo.evaluations;
        out.newton_steps += bo.newton_steps;
        let polish_opts = PlanOptions {
            bracket: Bracket::Illinois,
            ..opts.clone()
        };
        let polish = sweep_to_fixpoint(state, 3, 3, limits, &polish_opts, contour, evals);
        out.sweeps += polish.sweeps;
        out.removed += polish.removed;
        out.converged = bo.converged && polish.converged;
        let mut removed = polish.removed;
        if opts.remove_knots {
            let mut i = 3;
            while i <= state.big_n() {
                if state.h[i] <= opts.eta
                    && removable(state, i + 1)
                    && try_remove(state, i + 1, limits, contour, evals)
                {
                    removed += 1;
                    out.removed += 1;
                }
                i += 1;
            }
        }
        match before_decimation.take() {
            Some((prev, converged, prev_removed)) if state.duration() >= prev.duration() => {
                // The decimation did not pay: back to the state before it, and on from there
                // as without decimation (the same state, round count and removals).
                out.removed -= prev.big_n() - state.big_n();
                *state = prev;
                out.converged = converged;
                removed = prev_removed;
                decimating = false;
            }
            Some(_) => {}
            None => rounds += 1,
        }
        if decimating && decimations < MAX_DECIMATIONS {
            let snapshot = (state.clone(), out.converged, removed);
            let k = decimate_floor_runs(state, limits, opts.eta, evals);
            if k > 0 {
                decimations += 1;
                out.removed += k;
                before_decimation = Some(snapshot);
                continue; // solve from the stretch
            }
        }
        if removed == 0 || rounds >= MAX_JOINT_ROUNDS {
            break;
        }
    }
    out
}

/// [`interior_point`] runs the sweep's copy and the barrier from the uniform stretch on two
/// threads where the sweep's work estimate [`sweep_work`] is at least this and rayon's pool has
/// more than one thread: the calling thread runs the barrier while the sweep is handed to one
/// pool thread (`rayon::in_place_scope`: one thread is woken, and the caller does not wait for
/// it to start). Waking a sleeping pool thread takes tens of microseconds, so parallel pays
/// only where the sweep takes about 50 us or more. Measured from Python (`knotshift.plan`,
/// medians of 5 interleaved processes of 1,000 plans each, 2 cores), in sequence -> in
/// parallel, with the work each has: the 8-point triangle (44) 37 -> 50 us, the 30-point
/// triangle (132) 117 -> 128 us, the 40-point circle (172) 136 -> 142 us; the 50-point
/// triangle (212) 182 -> 161 us, the 60-point circle (252) 185 -> 165 us, random_smooth(30, 6)
/// (264) 197 -> 157 us, random_smooth(60, 6) (504) 407 -> 304 us; with a jerk bound the
/// 12-point triangle (120) 95 -> 120 us and the 30-point one (264) 307 -> 282 us. Against
/// `rayon::join` (used before, from work 800 on; it wakes two pool threads and blocks the
/// caller): the 60-point circle with a jerk bound (504) 463 -> 357 us.
pub const PARALLEL_SWEEP_WORK: usize = 200;

/// A relative measure of one sweep's cost: intervals times `d + 2`, twice that with a jerk
/// bound, four times with the exact velocity bound or a contour tolerance (each makes every
/// check dearer; a jerk-bounded sweep took 1.3-2 times as long as the same sweep without, per
/// interval, on the triangle and the circle).
pub fn sweep_work(state: &KnotState, limits: &Limits, contour: bool) -> usize {
    let factor = if limits.exact_velocity || contour {
        4
    } else if limits.jlim.is_some() {
        2
    } else {
        1
    };
    state.big_n() * (state.d + 2) * factor
}

/// [`Method::InteriorPoint`] from the uniform stretch `uniform`: the paper's sweep on a copy,
/// the barrier rounds of [`improve_jointly`] from the uniform start, and where the sweep's result
/// is shorter (the problem is not convex, and the sweep's knot removals can pay) the barrier
/// rounds from that result too; the shortest wins, so it is never worse than [`Method::Sweep`]
/// (measured on 400 seeded cases: the sweep won 27 times, and the second barrier run improved 24
/// of them by 3.6% median, 16% at most, for 6% more Newton steps in all). Starting from the
/// uniform stretch takes fewer Newton steps than from a sweep fixpoint (measured). The barrier
/// keeps every knot (`h_3..h_N`, each `>= eta`), so it cannot go below `(N - 2) eta`: where the
/// sweep is already there, it is skipped, unless [`decimates`] (floor decimation goes below).
/// With `polygon` (given with the exact velocity bound) the same on the polygon bound from its
/// own start, then the exact polishing sweeps; the shorter of the two wins.
pub(crate) fn interior_point(
    uniform: KnotState,
    limits: &Limits,
    opts: &PlanOptions,
    contour: Option<&Contour>,
    evals: &mut u64,
    polygon: Option<PolygonStart>,
) -> (KnotState, JointOutcome) {
    let parallel = sweep_work(&uniform, limits, contour.is_some()) >= PARALLEL_SWEEP_WORK
        && rayon::current_num_threads() > 1;
    let (state, out, _) = interior_point_on(uniform, limits, opts, contour, evals, parallel);
    let Some(PolygonStart {
        state: start,
        limits: poly,
    }) = polygon
    else {
        return (state, out);
    };
    // With the exact velocity bound (in the barrier per axis, in the polishing sweeps only with
    // the Euclidean norm), also the whole method on the polygon bound as `plan` without
    // `exact_velocity` runs it (its own start and rounding margin, so the same result), then the
    // exact polishing sweeps (which only shorten); and the sweeps of `Method::Sweep`'s own
    // polygon candidate (polygon sweeps from that start, then exact ones). The shortest wins, so
    // the exact bound never gives a longer motion than the polygon's, nor than the sweep's with
    // it (the problem is not convex, and knot removals take different paths: of 46 seeded paths
    // without removal the exact barrier alone was longer once, by 5e-6; a 22-point walk with
    // removal 3.6% longer).
    let mut sweep_state = start.clone();
    // The polygon candidate as `plan` runs it without `multistart` (also with `multistart`:
    // its polishing sweeps below need not shorten a shorter start, so with that candidate
    // alone `multistart` could end longer than the default).
    let poly_opts = PlanOptions {
        multistart: false,
        ..opts.clone()
    };
    let multistart_start = opts.multistart.then(|| start.clone());
    let (mut poly_state, poly_out, poly_floor) =
        interior_point_on(start, &poly, &poly_opts, contour, evals, parallel);
    let polish_opts = PlanOptions {
        bracket: Bracket::Illinois,
        ..opts.clone()
    };
    let polish = sweep_to_fixpoint(&mut poly_state, 3, 3, limits, &polish_opts, contour, evals);
    let swept = polygon_then_exact_sweeps(&mut sweep_state, &poly, limits, opts, contour, evals);
    // With `multistart`, also the polygon candidate as `plan` runs it with `multistart`
    // (polished the same way), so that the exact bound is never longer than the polygon bound
    // with the same options either (a stress run: a 32-point 4-D path, 47.80 s with both
    // options against 47.44 s with `multistart` alone).
    let multistart_run = multistart_start.map(|start| {
        let (mut st, run, _) = interior_point_on(start, &poly, opts, contour, evals, parallel);
        let polish = sweep_to_fixpoint(&mut st, 3, 3, limits, &polish_opts, contour, evals);
        (st, run, polish)
    });
    let newton_steps = out.newton_steps
        + poly_out.newton_steps
        + multistart_run.as_ref().map_or(0, |r| r.1.newton_steps);
    let mut best = (
        state,
        JointOutcome {
            newton_steps,
            ..out
        },
    );
    if poly_state.duration() < best.0.duration() {
        best = (poly_state, poly_out.with_sweeps(&polish, newton_steps));
    }
    if let Some((mut floor_state, floor_out)) = poly_floor {
        // The polygon candidate as without decimation (FloorSweep), polished the same way.
        let floor_polish =
            sweep_to_fixpoint(&mut floor_state, 3, 3, limits, &polish_opts, contour, evals);
        if floor_state.duration() < best.0.duration() {
            best = (
                floor_state,
                floor_out.with_sweeps(&floor_polish, newton_steps),
            );
        }
    }
    if sweep_state.duration() < best.0.duration() {
        best = (
            sweep_state,
            JointOutcome {
                newton_steps,
                ..swept
            },
        );
    }
    if let Some((st, run, polish)) = multistart_run {
        if st.duration() < best.0.duration() {
            best = (st, run.with_sweeps(&polish, newton_steps));
        }
    }
    best
}

/// [`Method::Sweep`]'s candidate with the exact velocity bound: sweeps on the polygon bound
/// `poly` (from [`PolygonStart`]), then on the exact `limits` from their result; what both did.
fn polygon_then_exact_sweeps(
    state: &mut KnotState,
    poly: &Limits,
    limits: &Limits,
    opts: &PlanOptions,
    contour: Option<&Contour>,
    evals: &mut u64,
) -> JointOutcome {
    let first = sweep_to_fixpoint(state, 3, 3, poly, opts, contour, evals);
    let then = sweep_to_fixpoint(state, 3, 3, limits, opts, contour, evals);
    JointOutcome::from(first).with_sweeps(&then, 0)
}

/// The start of [`plan`] on the polygon velocity bound, for a plan with the exact one in the
/// barrier ([`interior_point`]): the uniform intervals and the limits shrunk for rounding as
/// `plan` makes them without `exact_velocity`.
pub(crate) struct PolygonStart {
    state: KnotState,
    limits: Limits,
}

/// [`PolygonStart`] from the control points, their origins and the user's limits (those of
/// `plan` before the rounding margin), or `None` if the polygon bound has no start.
fn polygon_start(
    x: &[f64],
    d: usize,
    origin: &[usize],
    user_limits: &Limits,
    eta: f64,
) -> Option<PolygonStart> {
    let poly = Limits {
        exact_velocity: false,
        ..user_limits.clone()
    };
    let h = initial_intervals(x, d, &poly, eta).ok()?;
    let margin = rounding_margin(&h, eta).ok()?;
    let limits = poly.for_rounding(margin, eta);
    let h = initial_intervals(x, d, &limits, eta).ok()?;
    Some(PolygonStart {
        state: KnotState::new(x.to_vec(), h, d, origin.to_vec()),
        limits,
    })
}

/// Where the sweep reached the floor `(N - 2) eta` and floor decimation ran the barrier
/// anyway: the sweep's result and outcome, which [`interior_point_on`] returns without
/// decimation. With the exact velocity bound, [`interior_point`] polishes it too: a shorter
/// state on the polygon bound is not always shorter after the exact polishing sweeps (a
/// stress run: 3 of 3,916 random dense plans ended up to 6e-8 longer than without decimation).
type FloorSweep = Option<(KnotState, JointOutcome)>;

/// [`interior_point`], the sweep's copy and the first barrier run on two threads if `parallel`
/// (the result is the same either way).
fn interior_point_on(
    uniform: KnotState,
    limits: &Limits,
    opts: &PlanOptions,
    contour: Option<&Contour>,
    evals: &mut u64,
    parallel: bool,
) -> (KnotState, JointOutcome, FloorSweep) {
    let floor = (uniform.big_n() - 2) as f64 * opts.eta;
    let sweep_copy = |mut swept: KnotState| {
        let mut e = 0;
        let sw = sweep_to_fixpoint(&mut swept, 3, 3, limits, opts, contour, &mut e);
        (swept, sw, e)
    };
    let barrier = |mut ip: KnotState| {
        let mut e = 0;
        let out = improve_jointly(&mut ip, limits, opts, contour, &mut e);
        (ip, out, e)
    };
    // The two are independent: in parallel the sweep runs on a pool thread while this one runs
    // the barrier (the result, the statistics included, is the same as in sequence). `ip_run`:
    // the barrier's run, or (`Err`) the stretch it will start from if it is needed.
    let (swept_run, ip_run) = if parallel {
        let copy = uniform.clone();
        let mut a = None;
        let b = rayon::in_place_scope(|s| {
            s.spawn(|_| a = Some(sweep_copy(copy)));
            barrier(uniform)
        });
        // The scope returns after every job it spawned (and passes on a panic of one).
        (a.expect("in_place_scope ran its job"), Ok(b))
    } else {
        (sweep_copy(uniform.clone()), Err(uniform))
    };
    let (swept, sw, sweep_evals) = swept_run;
    *evals += sweep_evals;
    let sweep_outcome = JointOutcome::from(sw);
    let at_floor = swept.duration() <= floor;
    if at_floor && !decimates(opts, contour) {
        return (swept, sweep_outcome, None);
    }
    // Without decimation the result would be the sweep's here (see FloorSweep).
    let floor_sweep = at_floor.then(|| (swept.clone(), sweep_outcome));
    let (ip, ip_out, ip_evals) = ip_run.unwrap_or_else(barrier);
    *evals += ip_evals;
    let ip_wins = ip.duration() <= swept.duration();
    if ip_wins && !opts.multistart {
        return (ip, ip_out, floor_sweep);
    }
    // The barrier from the sweeps' result too (where that result is shorter, or with
    // `multistart`); the shortest wins.
    let mut again = swept.clone();
    let again_out = improve_jointly(&mut again, limits, opts, contour, evals);
    let newton_steps = ip_out.newton_steps + again_out.newton_steps;
    let (best, best_out) = if ip_wins {
        (ip, ip_out)
    } else {
        (swept, sweep_outcome)
    };
    if again.duration() < best.duration() {
        (again, again_out.with_sweeps(&sw, newton_steps), floor_sweep)
    } else {
        (
            best,
            JointOutcome {
                newton_steps,
                ..best_out
            },
            floor_sweep,
        )
    }
}

/// [`plan`] for many paths at once, in parallel on all cores (rayon), with the same bounds and
/// options. The result holds each path's plan or error, in input order: one bad path does not
/// fail the others. Paths are `(row-major points, dim)`.
pub fn plan_many(
    paths: &[(Vec<f64>, usize)],
    vmax: &[f64],
    amax: &[f64],
    norm: Norm,
    opts: &PlanOptions,
) -> Vec<Result<Plan>> {
    use rayon::prelude::*;
    paths
        .par_iter()
        .map(|(pts, dim)| plan(pts, *dim, vmax, amax, norm, opts))
        .collect()
}

/// Plans a time-optimal (in the sense of the paper's sweep) rest-to-rest C2 motion through the
/// programmed `points` (row-major `m x dim`) under `vmax`, `amax`.
///
/// With [`Method::InteriorPoint`] (the default) the duration is also at most that of
/// [`Method::Sweep`].
///
/// Guarantee: the returned spline satisfies `3 |x^(1)_k| <= V` and `6 |x^(2)_k| <= A` for every
/// `k` (so the velocity, by the convex hull property, and the acceleration, exactly by (7), hold
/// their bounds everywhere; with `opts.exact_velocity` the velocity's exact maximum on every span
/// holds instead of the polygon bound, and with `opts.jmax` also `6 |x^(3)_k| <= J`), starts and
/// ends at rest, and its duration is at most the initial uniform duration.
pub fn plan(
    points: &[f64],
    dim: usize,
    vmax: &[f64],
    amax: &[f64],
    norm: Norm,
    opts: &PlanOptions,
) -> Result<Plan> {
    plan_with_arm(points, dim, vmax, amax, norm, opts, None)
}

/// [`plan`] in the joint space of a two-joint arm: `points` are joint angles (`dim == 2`,
/// radians), the bounds joint limits, and the contour tolerance (`opts.tolerance`) is measured
/// in Cartesian units, between the working point `f(x(t))` of the curve and the polyline through
/// the working points `f(p_j)` of the programmed points (`f` the forward transformation of
/// [`crate::kinematics`]). Between samples the contour check bounds the working point's speed by
/// [`TwoLinkArm::speed_bound`]. With `arm = None` this is [`plan`].
pub fn plan_with_arm(
    points: &[f64],
    dim: usize,
    vmax: &[f64],
    amax: &[f64],
    norm: Norm,
    opts: &PlanOptions,
    arm: Option<&TwoLinkArm>,
) -> Result<Plan> {
    let started = Instant::now();
    opts.validate()?;
    if dim == 0 {
        // Before the bounds are matched to the axes (a per-axis bound would be blamed).
        return Err(KnotshiftError::shape(
            "points",
            "must have at least one column (dimension d >= 1)",
        ));
    }
    if arm.is_some() && dim != 2 {
        return Err(KnotshiftError::shape(
            "points",
            format!("has {dim} columns; planning for a two-joint arm needs 2 (phi1, phi2)"),
        ));
    }
    let mut limits = Limits::with_jerk(vmax, amax, opts.jmax.as_deref(), norm, dim)?;
    limits.exact_velocity = opts.exact_velocity;
    let (kept, index, merged) = dedupe_points(points, dim)?;
    // The programmed points in the contour's (Cartesian) coordinates.
    let cartesian = match (arm, opts.tolerance) {
        (Some(arm), Some(_)) => Some(arm.forward_unchecked(&kept)),
        _ => None,
    };
    let (x, origin) = tripled_control_points(&kept, dim);
    let h = initial_intervals(&x, dim, &limits, opts.eta)?;
    // The result's absolute knots round each interval by up to 2 eps T / eta relative; plan
    // against bounds shrunk by more than that, so the bounds hold on the knots as returned.
    let margin = rounding_margin(&h, opts.eta)
        .map_err(|e| with_stretch_cause(e, &x, dim, &limits, &origin, &index))?;
    let user_limits = limits.clone();
    let limits = limits.for_rounding(margin, opts.eta);
    let h = initial_intervals(&x, dim, &limits, opts.eta)?;
    let polygon = limits
        .exact_velocity
        .then(|| polygon_start(&x, dim, &origin, &user_limits, opts.eta))
        .flatten();
    let mut state = KnotState::new(x, h, dim, origin);
    let mut stats = PlanStats {
        initial_duration: state.end_time(opts.eta),
        ..Default::default()
    };
    let poly_points = cartesian.as_deref().unwrap_or(&kept);
    let (spheres, twins) = if opts.tolerance.is_some() {
        (
            segment_spheres(poly_points, dim),
            segment_twins(poly_points, dim),
        )
    } else {
        (Vec::new(), Vec::new())
    };
    let contour = opts.tolerance.map(|tol| Contour {
        tol,
        poly: Polyline {
            points: poly_points,
            d: dim,
            groups: &spheres,
            twins: &twins,
        },
        speed: arm.map_or_else(|| limits.speed_bound(), |a| a.speed_bound(&limits)),
        arm: arm.copied(),
    });
    let contour = contour.as_ref();
    let mut evals = 0u64;
    let outcome = match opts.method {
        Method::Sweep => {
            let out = sweep_to_fixpoint(&mut state, 3, 3, &limits, opts, contour, &mut evals);
            let mut joint = JointOutcome::from(out);
            // With the exact velocity bound, also the sweeps on the polygon bound as `plan`
            // runs them without it, then sweeps on the exact bound from their result; the
            // shorter wins (the sweeps are local: on the exact bound alone a stress run had
            // them end up to 25x longer than on the polygon's).
            if let Some(PolygonStart {
                state: mut poly_state,
                limits: poly,
            }) = polygon
            {
                let swept = polygon_then_exact_sweeps(
                    &mut poly_state,
                    &poly,
                    &limits,
                    opts,
                    contour,
                    &mut evals,
                );
                if poly_state.duration() < state.duration() {
                    state = poly_state;
                    joint = swept;
                }
            }
            joint
        }
        Method::InteriorPoint => {
            let (best, out) = interior_point(state, &limits, opts, contour, &mut evals, polygon);
            state = best;
            out
        }
    };
    stats.sweeps = outcome.sweeps;
    stats.knots_removed = outcome.removed;
    stats.converged = outcome.converged;
    stats.newton_steps = outcome.newton_steps;
    let duration = state.duration();
    stats.duration = duration;
    stats.constraint_evaluations = evals;
    let removed_points: Vec<usize> = {
        let mut keep = vec![false; index.len()];
        for &o in &state.origin {
            keep[o] = true;
        }
        (0..index.len())
            .filter(|&r| !keep[r])
            .map(|r| index[r])
            .collect()
    };
    let knots = state.knots(opts.eta);
    // The duration as the returned knots state it (raised by an ulp where an interval would
    // have lost one to rounding, `knot_after`).
    stats.duration = knots[knots.len() - 1];
    // Every interval is >= eta > 0, but at absolute times far above eta the cumulative sums
    // round the knots: beyond a relative error of KNOT_ROUNDING in an interval the bounds could
    // no longer be guaranteed to 1e-9 on the absolute knots (and two knots could even merge,
    // breaking C2): refuse rather than return that.
    let bad = (3..=state.big_n()).find(|&i| {
        let dt = knots[i + 1] - knots[i];
        !(dt > 0.0 && (dt - state.h[i]).abs() <= margin * state.h[i])
    });
    if let Some(i) = bad {
        return Err(KnotshiftError::parameter(
            "eta",
            format!("{:?}", opts.eta),
            format!(
                "the motion lasts {:e} s, too long for intervals of {:e} s in double precision (knots {} and {} at {:e} s lose their interval to rounding); raise eta or rescale the path",
                duration,
                state.h[i],
                i,
                i + 1,
                knots[i]
            ),
        ));
    }
    let x = if user_limits.jlim.is_some() {
        state.x.clone()
    } else {
        Vec::new()
    };
    let mut spline = BSpline::new(3, knots, std::mem::take(&mut state.x), dim)?;
    if user_limits.jlim.is_some() {
        // The jerk on the knots as returned: where the rounding margin was capped (or fell
        // short), stretch time uniformly by what is left (velocity scales by 1/f, acceleration
        // by 1/f^2, jerk by 1/f^3; the curve is unchanged).
        for _ in 0..4 {
            let r = crate::verify::jerk_ratio_of(&spline, &user_limits);
            if !r.is_finite() || r <= 1.0 {
                break;
            }
            let f = r.cbrt() * (1.0 + 16.0 * f64::EPSILON);
            let big_n = state.big_n();
            for v in &mut state.h[3..=big_n] {
                *v *= f;
            }
            let knots = state.knots(opts.eta);
            stats.duration = knots[knots.len() - 1];
            spline = BSpline::new(3, knots, x.clone(), dim)?;
        }
    }
    // Debug builds (the test suites) re-check every result from its coefficients.
    #[cfg(debug_assertions)]
    {
        let report = crate::verify::verify(&spline, &limits, Some(opts.eta));
        debug_assert!(
            report.ok,
            "plan failed its own verification: {:?}",
            report.problems
        );
    }
    stats.wall_time = started.elapsed().as_secs_f64();
    Ok(Plan {
        spline,
        stats,
        removed_points,
        merged_points: merged,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bspline::OutOfDomain;

    fn circle(m: usize) -> Vec<f64> {
        (0..m)
            .flat_map(|k| {
                let a = 2.0 * std::f64::consts::PI * k as f64 / (m - 1) as f64;
                [a.cos(), a.sin()]
            })
            .collect()
    }

    #[test]
    fn circle_plan_is_feasible_and_shorter() {
        let pts = circle(40);
        let p = plan(&pts, 2, &[1.0], &[2.0], Norm::Axis, &PlanOptions::default()).unwrap();
        assert!(p.stats.duration < p.stats.initial_duration);
        assert!(p.stats.converged);
        let (a, b) = p.spline.domain();
        let ts: Vec<f64> = (0..=5000)
            .map(|k| (a + (b - a) * k as f64 / 5000.0).min(b))
            .collect();
        let v = p.spline.evaluate(&ts, 1, OutOfDomain::Error).unwrap();
        let acc = p.spline.evaluate(&ts, 2, OutOfDomain::Error).unwrap();
        for k in 0..v.len() {
            assert!(v[k].abs() <= 1.0 * (1.0 + 1e-9), "v={}", v[k]);
            assert!(acc[k].abs() <= 2.0 * (1.0 + 1e-9), "a={}", acc[k]);
        }
        for c in 0..2 {
            assert!(v[c].abs() < 1e-12 && v[v.len() - 2 + c].abs() < 1e-12);
            assert!(acc[c].abs() < 1e-12 && acc[acc.len() - 2 + c].abs() < 1e-12);
        }
        assert!((p.stats.duration - (b - a)).abs() < 1e-12 * b);
    }

    #[test]
    fn blocked_sweeps_equal_full_sweeps() {
        use crate::paths;
        for (pts, d, v, a, tol) in [
            (paths::cam_like(3000), 2, 100.0, 1000.0, None),
            (paths::cam_like(1200), 2, 100.0, 1000.0, Some(0.05)),
            (paths::random_smooth(800, 3, 4), 3, 1.0, 2.0, None),
            (paths::zigzag(1500, 4, 1.0, 0.2), 2, 1.0, 2.0, None),
        ] {
            let opts = PlanOptions {
                tolerance: tol,
                ..Default::default()
            };
            let limits = Limits::new(&[v], &[a], Norm::Axis, d).unwrap();
            let (kept, _, _) = dedupe_points(&pts, d).unwrap();
            let (x, origin) = tripled_control_points(&kept, d);
            let h = initial_intervals(&x, d, &limits, opts.eta).unwrap();
            let contour = tol.map(|tol| Contour {
                tol,
                poly: Polyline {
                    points: &kept,
                    d,
                    groups: &[],
                    twins: &[],
                },
                speed: limits.speed_bound(),
                arm: None,
            });
            let mut results = Vec::new();
            for block in [37, 64, usize::MAX] {
                let mut st = KnotState::new(x.clone(), h.clone(), d, origin.clone());
                let mut evals = 0;
                let out = sweep_blocked(
                    &mut st,
                    3,
                    3,
                    &limits,
                    &opts,
                    contour.as_ref(),
                    &mut evals,
                    block,
                );
                results.push((out, st.x, st.h, st.origin, evals));
            }
            if d == 2 && tol.is_none() && pts.len() == 6000 {
                assert!(results[2].0.removed > 100, "the case must exercise removal");
            }
            for r in &results[..2] {
                assert_eq!(r.0, results[2].0);
                assert_eq!(r.1, results[2].1);
                assert_eq!(r.2, results[2].2);
                assert_eq!(r.3, results[2].3);
                assert_eq!(r.4, results[2].4);
            }
        }
    }

    #[test]
    fn straight_run_loses_knots() {
        // Dense collinear points: the eta floor binds before any bound, so knots go.
        let pts: Vec<f64> = (0..60).map(|k| k as f64 * 1e-4).collect();
        let p = plan(
            &pts,
            1,
            &[1.0],
            &[10.0],
            Norm::Axis,
            &PlanOptions::default(),
        )
        .unwrap();
        assert!(p.stats.knots_removed > 0, "{:?}", p.stats);
        assert_eq!(p.removed_points.len(), p.stats.knots_removed);
        assert!(!p.removed_points.contains(&0) && !p.removed_points.contains(&59));
        let x = p.spline.control_points();
        let h: Vec<f64> = p.spline.knots().windows(2).map(|w| w[1] - w[0]).collect();
        let limits = Limits::new(&[1.0], &[10.0], Norm::Axis, 1).unwrap();
        let (rv, ra) = all_ratios(x, &h, 1, &limits);
        assert!(rv <= 1.0 + 1e-12 && ra <= 1.0 + 1e-12, "rv={rv} ra={ra}");
    }

    #[test]
    fn bad_inputs_are_typed_errors() {
        let pts = circle(5);
        let o = PlanOptions::default();
        assert!(matches!(
            plan(&pts, 2, &[0.0], &[1.0], Norm::Axis, &o),
            Err(KnotshiftError::Bound { arg: "vmax", .. })
        ));
        assert!(matches!(
            plan(&pts, 2, &[1.0, 1.0, 1.0], &[1.0], Norm::Axis, &o),
            Err(KnotshiftError::Shape { .. })
        ));
        assert!(matches!(
            plan(&pts[..2], 2, &[1.0], &[1.0], Norm::Axis, &o),
            Err(KnotshiftError::Shape { .. })
        ));
        let mut nan = pts.clone();
        nan[3] = f64::NAN;
        let e = plan(&nan, 2, &[1.0], &[1.0], Norm::Axis, &o).unwrap_err();
        assert_eq!(
            e.to_string(),
            "points[1, 1] = NaN: must be finite (NaN and inf are not allowed)"
        );
        let bad_eta = PlanOptions {
            eta: -1.0,
            ..o.clone()
        };
        assert!(matches!(
            plan(&pts, 2, &[1.0], &[1.0], Norm::Axis, &bad_eta),
            Err(KnotshiftError::Parameter { arg: "eta", .. })
        ));
    }
}

/// The contour of tolerance `tol` over the polyline `kept` with its search index, as `plan`
/// builds it (for the tests).
#[cfg(test)]
fn test_contour<'a>(
    kept: &'a [f64],
    d: usize,
    (groups, twins): (&'a [f64], &'a [usize]),
    limits: &Limits,
    tol: f64,
) -> Contour<'a> {
    Contour {
        tol,
        poly: Polyline {
            points: kept,
            d,
            groups,
            twins,
        },
        speed: limits.speed_bound(),
        arm: None,
    }
}

#[cfg(test)]
mod contour_held_tests {
    use super::*;
    use crate::paths;
    use crate::shift::{relax_interval, Bracket};

    /// Next to a guarded piece, an interval the contour holds is searched to within relative
    /// `HELD_BRACKET eps`, not to neighbouring doubles: after a sweep with a tolerance on a path
    /// at the floor (where removal guards most pieces), slowed down 4 times, one more sweep by
    /// hand keeps each interval next to a guarded piece feasible, within the tolerance and no
    /// longer, with at most `4 + log2((h - eta) / (HELD_BRACKET eps eta))` evaluations (both
    /// brackets; the search to neighbouring doubles took up to 55 there).
    #[test]
    fn a_contour_held_interval_is_searched_to_eps() {
        let d = 3;
        let pts: Vec<f64> = paths::random_smooth(300, d, 1)
            .iter()
            .map(|v| v * 1e-3)
            .collect();
        let limits = Limits::new(&[1.0], &[2.0], Norm::Axis, d).unwrap();
        let (kept, _, _) = dedupe_points(&pts, d).unwrap();
        let size = kept.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let opts = PlanOptions {
            tolerance: Some(2e-3 * size),
            ..Default::default()
        };
        let (x, origin) = tripled_control_points(&kept, d);
        let h = initial_intervals(&x, d, &limits, opts.eta).unwrap();
        let mut st = KnotState::new(x, h, d, origin);
        let (spheres, twins) = (segment_spheres(&kept, d), segment_twins(&kept, d));
        let contour = test_contour(
            &kept,
            d,
            (&spheres, &twins),
            &limits,
            opts.tolerance.unwrap(),
        );
        let mut evals = 0;
        let out = sweep_to_fixpoint(&mut st, 3, 3, &limits, &opts, Some(&contour), &mut evals);
        assert!(out.removed > 50, "removed {}", out.removed);
        let mut held = 0;
        for bracket in [Bracket::Bisection, Bracket::Illinois] {
            // The sweep's result slowed down 4 times (the same curve, every bound slack): one
            // more sweep over it by hand.
            let mut trial = st.clone();
            trial.h.iter_mut().for_each(|v| *v *= 4.0);
            for i in 3..=trial.big_n() {
                if !trial.touches_guarded(i) {
                    continue;
                }
                let before = trial.h[i];
                let mut e = 0;
                relax_interval(
                    &mut trial,
                    i,
                    &limits,
                    opts.eta,
                    opts.eps,
                    Some(&contour),
                    &mut e,
                    bracket,
                );
                let after = trial.h[i];
                assert!(after <= before && after >= opts.eta, "{bracket:?} i={i}");
                assert!(
                    trial.ratio_with(i, after, &limits) <= 1.0,
                    "{bracket:?} i={i}"
                );
                assert!(
                    trial.guarded_within(i, after, &contour),
                    "{bracket:?} i={i}"
                );
                let width = crate::shift::HELD_BRACKET * opts.eps * opts.eta;
                let cap = 4.0 + ((before - opts.eta) / width).log2().ceil();
                assert!(
                    e as f64 <= cap,
                    "{bracket:?} i={i}: {e} evaluations (at most {cap}), h {before} -> {after}"
                );
                held += usize::from(after > opts.eta);
            }
        }
        assert!(
            held > 20,
            "{held} intervals held above the floor next to guarded pieces"
        );
    }
}

#[cfg(test)]
mod parallel_tests {
    use super::*;
    use crate::paths;

    /// The interior-point method's two threads give the same spline and statistics as the
    /// same work in sequence (with a jerk bound, a tolerance, both norms).
    #[test]
    fn parallel_and_sequential_interior_point_agree() {
        for (pts, d, norm, jmax, tolerance) in [
            (paths::random_smooth(300, 3, 5), 3, Norm::Axis, None, None),
            // Just above PARALLEL_SWEEP_WORK (53 intervals in 2-D).
            (paths::triangle(50), 2, Norm::Axis, None, None),
            (
                paths::circle(200, 1.0),
                2,
                Norm::Euclidean,
                Some(vec![8.0]),
                None,
            ),
            (
                paths::zigzag(300, 4, 1.0, 0.2),
                2,
                Norm::Axis,
                None,
                Some(0.01),
            ),
        ] {
            let opts = PlanOptions {
                jmax,
                tolerance,
                ..Default::default()
            };
            let limits = Limits::with_jerk(&[1.0], &[2.0], opts.jmax.as_deref(), norm, d).unwrap();
            let (kept, _, _) = dedupe_points(&pts, d).unwrap();
            let (x, origin) = tripled_control_points(&kept, d);
            let h = initial_intervals(&x, d, &limits, opts.eta).unwrap();
            let uniform = KnotState::new(x, h, d, origin);
            let (spheres, twins) = (segment_spheres(&kept, d), segment_twins(&kept, d));
            let contour =
                tolerance.map(|tol| test_contour(&kept, d, (&spheres, &twins), &limits, tol));
            let runs: Vec<_> = [false, true]
                .into_iter()
                .map(|parallel| {
                    let mut evals = 0;
                    let (state, out, _) = interior_point_on(
                        uniform.clone(),
                        &limits,
                        &opts,
                        contour.as_ref(),
                        &mut evals,
                        parallel,
                    );
                    (state.h, state.x, out, evals)
                })
                .collect();
            assert!(runs[0].2.newton_steps > 0, "the barrier ran");
            assert_eq!(runs[0].0, runs[1].0, "intervals");
            assert_eq!(runs[0].1, runs[1].1, "control points");
            assert_eq!(runs[0].2, runs[1].2, "outcome");
            assert_eq!(runs[0].3, runs[1].3, "evaluations");
        }
    }

    /// `multistart` never lengthens a plan, and on the Fig. 2 triangle (the barrier's two
    /// starts end in different local optima) it shortens it; the result passes `verify`, in
    /// sequence (30 points) and in parallel (60 points).
    #[test]
    fn multistart_is_never_longer_and_shortens_the_triangle() {
        for (pts, d, v, jmax) in [
            (paths::triangle(30), 2, 0.5, None),
            (paths::triangle(60), 2, 0.5, None),
            (paths::random_smooth(80, 3, 2), 3, 1.0, None),
            (paths::random_smooth(40, 2, 4), 2, 1.0, Some(vec![8.0])),
        ] {
            let base = PlanOptions {
                jmax,
                ..Default::default()
            };
            let multi = PlanOptions {
                multistart: true,
                ..base.clone()
            };
            let a = plan(&pts, d, &[v], &[2.0], Norm::Axis, &base).unwrap();
            let b = plan(&pts, d, &[v], &[2.0], Norm::Axis, &multi).unwrap();
            assert!(
                b.stats.duration <= a.stats.duration,
                "{:?} {:?}",
                b.stats,
                a.stats
            );
            assert!(
                b.stats.newton_steps > a.stats.newton_steps,
                "the second start ran"
            );
            let limits =
                Limits::with_jerk(&[v], &[2.0], multi.jmax.as_deref(), Norm::Axis, d).unwrap();
            let report = crate::verify::verify(&b.spline, &limits, Some(multi.eta));
            assert!(report.ok, "{report:?}");
            if pts.len() / d == 30 {
                assert!(b.stats.duration < 0.99 * a.stats.duration, "{:?}", b.stats);
            }
        }
    }
}

#[cfg(test)]
mod jerk_tests {
    use super::*;
    use crate::paths;
    use crate::verify::verify;

    /// A jerk bound holds exactly (by the third derivative coefficients), for both methods and
    /// both norms, and it costs duration against the same plan without it.
    #[test]
    fn jerk_bound_holds_and_costs_duration() {
        for norm in [Norm::Axis, Norm::Euclidean] {
            for method in [Method::Sweep, Method::InteriorPoint] {
                let pts = paths::random_smooth(60, 2, 3);
                let free = PlanOptions {
                    method,
                    ..Default::default()
                };
                let jerky = PlanOptions {
                    jmax: Some(vec![2.0]),
                    ..free.clone()
                };
                let a = plan(&pts, 2, &[1.0], &[2.0], norm, &free).unwrap();
                let b = plan(&pts, 2, &[1.0], &[2.0], norm, &jerky).unwrap();
                let limits = Limits::with_jerk(&[1.0], &[2.0], Some(&[2.0]), norm, 2).unwrap();
                let report = verify(&b.spline, &limits, Some(0.005));
                assert!(report.ok, "{norm:?} {method:?}: {:?}", report.problems);
                assert!(
                    report.jerk_ratio > 0.5,
                    "{norm:?} {method:?}: the bound binds"
                );
                let unbounded = verify(&a.spline, &limits, None);
                assert!(
                    unbounded.jerk_ratio > 1.0,
                    "{norm:?} {method:?}: the case needs it"
                );
                assert!(b.stats.duration > a.stats.duration);
            }
        }
    }

    #[test]
    fn floor_decimation_breaks_the_floor_feasibly_and_never_lengthens() {
        use crate::paths;
        use crate::verify::verify;
        // Dense points where the sweep and the barrier sit at (N - 2) eta; and sparse ones
        // where no run is long enough (the plan must be the same with and without).
        for (pts, d, v, a, jmax, dense) in [
            (paths::cam_like(3000), 2, 100.0, 1000.0, None, true),
            (paths::circle(300, 1.0), 2, 10.0, 200.0, None, true),
            (paths::circle(300, 1.0), 2, 10.0, 200.0, Some(2e4), true),
            (paths::circle(60, 1.0), 2, 1.0, 2.0, None, false),
        ] {
            let base = PlanOptions {
                jmax: jmax.map(|j| vec![j]),
                ..Default::default()
            };
            let off = PlanOptions {
                decimate: false,
                ..base.clone()
            };
            let with = plan(&pts, d, &[v], &[a], Norm::Axis, &base).unwrap();
            let without = plan(&pts, d, &[v], &[a], Norm::Axis, &off).unwrap();
            let limits =
                Limits::with_jerk(&[v], &[a], base.jmax.as_deref(), Norm::Axis, d).unwrap();
            let report = verify(&with.spline, &limits, Some(base.eta));
            assert!(report.ok, "{:?}", report.problems);
            let floor = (pts.len() / d + 1) as f64 * base.eta;
            if dense {
                assert!(
                    without.stats.duration >= 0.99 * floor,
                    "{} {floor}",
                    without.stats.duration
                );
                // Below the floor of the programmed points, where single removals stop.
                assert!(
                    with.stats.duration < 0.95 * floor,
                    "{} vs {} (floor {floor})",
                    with.stats.duration,
                    without.stats.duration
                );
            } else {
                assert_eq!(with.stats.duration, without.stats.duration);
                assert_eq!(with.spline.knots(), without.spline.knots());
            }
            assert!(with.stats.duration <= without.stats.duration);
        }
    }
}
