//! The online look-ahead planner: programmed points stream in while the machine moves; C2
//! segments are committed and never change; the plan can always stop at the last point
//! received (`shared/design/online-feasibility.md`).
//!
//! One cubic B-spline is kept, as in the offline planner, in a [`KnotState`] window (global
//! index = local index + `base`; whatever lies left of the window was committed and is either
//! kept in the history or dropped). Pieces `s < next_piece` are committed: piece `s` (on
//! `[t_s, t_{s+1}]`) depends on `x_{s-3..=s}` and `h_{s-2..=s+2}`, so the intervals
//! `h_i, i < next_piece + 2` and the control points `x_k, k < next_piece` are frozen; the sweep
//! runs on the rest ([`sweep_to_fixpoint`] with `first = next_piece + 2`).
//!
//! When points arrive, the plan (which stops at the last point `y_m`, tripled) is extended:
//! 1. *Continuation* (design note 3): the two extra copies of `y_m` give way to the new points
//!    (tripled at the new end), the old intervals are kept, new ones appended, and intervals at
//!    the junction are stretched until every changed constraint holds.
//! 2. *Stop-and-go* fallback (design note 2), when the junction is frozen or the stretch fails:
//!    `y_m` stays tripled (rest there), new points and intervals are appended; every old
//!    constraint keeps its value and every new one depends only on new intervals, so a uniform
//!    stretch of the new intervals always makes it feasible.
//!
//! Then the free part is swept to its fixpoint (or, with [`Method::InteriorPoint`], the default,
//! the plan is kept a strictly feasible barrier iterate and tracked by a few Newton steps per
//! push: see [`OnlineOptions::plan`]), and every piece ending more than `horizon`
//! seconds before the plan's end is committed. `advance(t)` commits whatever starts before
//! `t + lead`, the stopping tail included when input starves.

use crate::bspline::{restrict, BSpline};
use crate::constraints::{ratios_below, ratios_between, Limits, Norm};
use crate::contour::{segment_spheres, segment_twins, Contour, Polyline};
use crate::error::{check_finite_matrix, KnotshiftError, Result};
use crate::optimize::{
    optimize_intervals, track_intervals, BarrierOptions, TrackWork, CENTRED, START_SLACK,
};
use crate::plan::{
    initial_intervals, interior_point, rounding_margin, sweep_to_fixpoint, tripled_control_points,
    Method, PlanOptions, MAX_ROUNDING_MARGIN, SWEEP_REACH,
};
use crate::removal::{floor_speedup, removable, try_remove};
use crate::shift::{knot_after, knots_after, relax_interval, Bracket, KnotState, Relaxed};

/// Drain the window once this many entries left of it are no longer needed.
const DRAIN_CHUNK: usize = 64;
/// Context kept left of the first uncommitted piece (reads of the sweep and removal reach 7).
const CONTEXT: usize = 8;
/// Stretch attempts of the continuation before falling back to stop-and-go.
const STRETCH_STEPS: usize = 48;
/// Interior-point continuation: where the continuation adds more than this many new intervals'
/// worth of time, it is compared with stop-and-go (which wins if the continuation adds more
/// than twice its time).
pub const SLOW_CONTINUATION: f64 = 4.0;
/// With a contour tolerance, the point window from this many points on gets the polyline's
/// search index ([`segment_spheres`], [`segment_twins`]) for each push's contour checks.
pub const CONTOUR_INDEX_POINTS: usize = 256;
/// Interior-point mode: the tracked weight is `tau = m_i / (ONLINE_GAP mean h)` (`m_i` barrier
/// terms per interval, `mean h` over the free intervals): the barrier's gap is this fraction of
/// a mean interval per interval. The shrinks before each commit
/// (`OnlinePlanner::polish_before_commit`) take up most of the slack this leaves; a looser
/// weight keeps the warm-started Newton steps in their fast phase (measured over 120 streams:
/// 3e-2 with 3 steps per block gave a median of 1.005 of the offline duration, 1e-3 with 2
/// steps 1.017).
pub const ONLINE_GAP: f64 = 3e-2;
/// Interior-point mode: the Newton steps of one push run on at most this many of the last free
/// intervals (the others keep their values; constraints are local), and as many on a block of
/// older ones. Measured over 240 streams with the proximal steps
/// ([`crate::optimize::TRACK_PROXIMAL`]): 24 kept every stream within 2% of the offline
/// duration, as 32 did, at three quarters of the cost; 16 did not (dense streams, 1.03).
pub const TRACK_WINDOW: usize = 24;
/// Interior-point mode: Newton steps per push on the tail block (fewer when centred; the tail
/// is hardly ever centred, so this sets the cost of a push). Measured over 360 streams
/// (benches/bench_online_streams.py --sets 18): 2 steps gave a median of 1.0038 of the offline
/// duration (largest 1.0155, none above 1.02) against 1.0025 (1.0124) with 3, for 18% fewer
/// instructions per push (online_probe, N = 3,000: 716M against 869M); 3 steps on the tail
/// with the older block only every other push saved as much but put the dense 6-D stream at
/// 1.021. (With the tail taking the older block's steps where nothing else is free, see
/// `track`, the 360 streams give a median of 1.0024, largest 1.0175; with the commit front's
/// steps, [`COMMIT_FRONT_STEPS`], 1.0024 and 1.0099.)
pub const TRACK_STEPS: usize = 2;
/// Interior-point mode: Newton steps per push on the older block, whose proximal weight is
/// [`crate::optimize::TRACK_PROXIMAL_OLDER`]. Measured over 360 streams: 2 steps at weight 1 kept
/// the quality of 3 steps at weight 5 (median 1.0037 of the offline duration, none above 1.02)
/// at a sixth less work per push; 1 step alone did not (dense streams, 1.02-1.035). With the
/// commit front's steps ([`COMMIT_FRONT_STEPS`]) 1 step is what is kept.
pub const TRACK_STEPS_OLDER: usize = 1;

/// Interior-point mode: Newton steps of the tail block where it is all that is free, beyond
/// [`TRACK_STEPS`] (it takes the older block's, at least this many; see `track`).
pub const TRACK_STEPS_TAIL_ALONE: usize = 2;

/// Interior-point mode: free intervals next to the committed part that take
/// [`COMMIT_FRONT_STEPS`] Newton steps at each commit batch.
pub const COMMIT_FRONT_WINDOW: usize = 4 * TRACK_WINDOW;

/// Interior-point mode: Newton steps on the [`COMMIT_FRONT_WINDOW`] intervals next to the
/// committed part at each commit batch (before they are shrunk and frozen). Long dense streams
/// with a small `eta` lost 4-18% against offline in their middle, where the intervals' period-3
/// pattern (the velocity reads sums of three intervals) must shift phase and the tracked blocks
/// of 24 intervals do not move it before it is committed. Measured on 40 random smooth streams
/// of 2,000-3,000 points (2-6 axes, random per-axis bounds, eta 1e-4..1e-3, no removal), with
/// the older block down to 1 step: the five above 1.01 went 1.037, 1.137, 1.177, 1.071, 1.083 ->
/// 1.020, 1.086, 1.075, 1.025, 1.044; 360 streams median 1.0024 (unchanged), largest 1.0175 ->
/// 1.0099; instructions per push +2% (random_smooth(3000, 6)), median push 17.1 -> 13.9 us, p99
/// 41 -> 52-57 us (the commit batches carry the steps). 3 steps (+10%) gave 1.017-1.064 on the
/// five; 8 steps on the block 1.019-1.031 at a p99 above 100 us.
pub const COMMIT_FRONT_STEPS: usize = 2;
/// Interior-point mode: Newton steps on the whole free window (`track_whole_window`) every
/// [`WHOLE_WINDOW_EVERY`] pushes that commit nothing, on one block of half of it at a time
/// (at most [`WHOLE_WINDOW_BLOCK`] intervals), the blocks taken in turn from the committed part
/// to the tail block, a single-point push leaving out the older block's step. The commit
/// front's and the older blocks' steps move intervals only within a block of each other; long
/// dense streams with a small `eta` kept a slow-down hundreds of intervals long (after a
/// stretch run faster than offline) until it was committed. Measured on
/// benches/bench_online_hard.py's `dense` suite (40 random smooth streams of 2,000-3,000
/// points, 2-6 axes, eta 1e-4..1e-3, no removal): largest online / offline 1.0772 -> 1.0279,
/// five above 1.02 -> two (1.028, 1.026); `smooth` (300) largest 1.0186 -> 1.0067; the other
/// suites unchanged, the 360 streams median 1.0024 -> 1.0025. The whole window every 4 pushes
/// gave none above 1.02 (largest 1.0081) but a p99 push of about 100 us (random_smooth(10000,
/// 6), Rust and Python); halves every 3 pushes one above 1.02, every 2 none, at a median push
/// of 18-31 us. With halves every 4 the push stays at about the cost without the steps
/// (online_probe, N = 6,000: median 14.9-15.4 against 13.6-13.8 us, p99 57-61 against 55-60
/// us). Those halves were the front half and the middle of at most 1,024 intervals next to the
/// committed part, which left the last quarter before the tail block (and, on longer windows,
/// everything past 1,024) to the older block; taking the blocks in turn up to the tail block
/// (with [`AFTER_COLD_PUSHES`]) took the `dense` suite's largest from 1.0279 to 1.0060. They
/// also run before the first commit, which on long horizons comes thousands of pushes in (the
/// tracked iterate had drifted 12.7 s from the window's optimum over 1,551 points in `long`
/// stream 3): benches/bench_online_hard.py's `long` suite (40 streams of 6,000-9,000 points,
/// horizons of 7-50 s) 8 -> 2 above 1.02, median 1.0018 -> 1.0006, largest 1.057 -> 1.030;
/// 120 `dense` streams largest 1.0387 -> 1.0204; `smooth`, the removal suites and the 360
/// streams unchanged.
pub const WHOLE_WINDOW_STEPS: usize = 1;
/// Interior-point mode: pushes without a commit between two whole-window steps
/// ([`WHOLE_WINDOW_STEPS`]).
pub const WHOLE_WINDOW_EVERY: usize = 4;
/// Interior-point mode: the whole-window steps ([`WHOLE_WINDOW_STEPS`]) take blocks of half the
/// free intervals before the tail block, of at most this many (a bound on a push's cost where
/// the horizon holds many short intervals), each half a block after the last.
pub const WHOLE_WINDOW_BLOCK: usize = 512;
/// Interior-point mode: pushes after the first commit's cold solve (`cold_ip`) that take
/// [`AFTER_COLD_STEPS`] Newton steps on the [`AFTER_COLD_WINDOW`] free intervals before the
/// tail block. The cold solve is the window's optimum, whose stop at the last point spreads
/// over a hundred intervals or more (the tracked iterate's stop lies in its last few), and the
/// continuations after it kept that slow-down: the tail block's steps reach only its last 24
/// intervals, so that the new points came in at its speed. Such a push leaves out the older
/// block's step (the block covers it), which keeps the push's cost (online_probe, N = 10,000,
/// three interleaved runs: median 18.6-18.8 against 17.7-20.2 us, p99 67-72 against 61-87 us).
/// Two of benches/bench_online_hard.py's `dense` streams ended 1.0279 and 1.0222 of offline
/// this way, a `smooth` stream 1.0219; with the steps (and the whole-window blocks taken up to
/// the tail block) the suites' largest are 1.0060 (`dense`) and 1.0067 (`smooth`); on 80
/// further dense streams (seeds 40-119) 1 is above 1.02 (4 before), the mean 1.0030 -> 1.0013;
/// the other suites and the 360 streams unchanged (median 1.0023, largest 1.0100). Keeping the
/// older block's step as well gave 2 of the 80 above 1.02; 32 pushes, 2 steps or a block of
/// 128 gave the `dense` suite's largest at 1.0066-1.0081.
pub const AFTER_COLD_PUSHES: usize = 64;
/// See [`AFTER_COLD_PUSHES`].
pub const AFTER_COLD_STEPS: usize = 1;
/// See [`AFTER_COLD_PUSHES`].
pub const AFTER_COLD_WINDOW: usize = 192;
/// Interior-point mode, where the free part holds at least [`PRE_TAIL_MIN_FREE`] intervals
/// (horizons of many seconds, or short intervals): every this many such pushes, one that is not
/// due for the whole-window step takes the [`AFTER_COLD_STEPS`] steps on the
/// [`AFTER_COLD_WINDOW`] intervals before the tail block in place of the older block's. There
/// the provisional stop spreads over hundreds of intervals and after each push its old profile
/// must become a cruise again; the whole-window blocks (at most [`WHOLE_WINDOW_BLOCK`]) come back
/// to it only every few dozen pushes. benches/bench_online_hard.py's `long` suite (40 streams
/// of 6,000-9,000 points, horizons of 7-50 s): 3 -> 0 above 1.02 of offline, largest 1.0297 ->
/// 1.0140, mean 1.0046 -> 1.0017 (every 8 pushes on any window: largest 1.0185 at about +10%
/// of a dense 6-D stream's instructions; every 16: 1.0452; in place of every other
/// whole-window step: 1.0467). 21 of 120 `dense` streams reach the threshold (19 shorter, at
/// most 0.0095 of offline, 2 longer by at most 3e-5); the `smooth` suite and online_probe's
/// 6-D stream never do (their instructions unchanged).
pub const PRE_TAIL_EVERY: usize = 8;
/// See [`PRE_TAIL_EVERY`]: twice [`WHOLE_WINDOW_BLOCK`].
pub const PRE_TAIL_MIN_FREE: usize = 2 * WHOLE_WINDOW_BLOCK;
/// A push never commits the last this many intervals. In interior-point mode appended
/// intervals start long and shrink over a few pushes. In sweep mode (where this came later) a
/// continuation needs `x_{N-1}`, `x_N` and the junction free: on sparse points, whose knot
/// intervals can each be longer than the horizon, committing `horizon` before the end took the
/// whole tail, and every next point had to stop and go (300 random points in a 3 x 3 box:
/// 195 stops, 1100.6 s online against 524.0 s offline; with 16 kept free: no stop, 524.05 s).
pub const MIN_FREE: usize = 16;
/// Interior-point mode: a push commits (and shrinks before freezing, see
/// `OnlinePlanner::polish_before_commit`) only once at least this many pieces are due, so the
/// committed motion runs up to this many pieces behind the commit line (`advance` still commits
/// whatever the machine needs). Measured over 360 streams: 8 gave a median of 1.0025 of the
/// offline duration against 1.0036 when each push committed (and shrank) what was due, at
/// about 1 us less per push.
pub const COMMIT_BATCH: usize = 8;
/// Interior-point mode: bounds of the shrinks before a commit, relative (see
/// `OnlinePlanner::polish_before_commit`).
pub const POLISH_SLACK: f64 = 1e-6;
/// Interior-point mode: at the first commit, the planner continues by sweeps if the sweep's plan
/// of the window is shorter than the barrier's by more than this fraction (knot removal at the
/// floor, which the barrier cannot do: dense points).
pub const SWEEP_SWITCH: f64 = 0.02;
/// Interior-point mode: every this many commit batches at first (see
/// [`FLOOR_CHECK_MAX_BATCHES`]), where at least half the free intervals
/// are within 1% of the floor `eta`, the planner sweeps two copies of the free part, with and
/// without knot removal, and continues by sweeps (`stats.at_floor`) if removal shortens it by
/// more than [`SWEEP_SWITCH`]: dense points that reach the floor only later in the stream (the
/// first commit decides on the first points alone). Measured on cam_like streams of 30,000 and
/// 40,000 points: online / offline 1.025 and 1.124 without it.
pub const FLOOR_CHECK_BATCHES: usize = 8;
/// Interior-point mode: each check of [`FLOOR_CHECK_BATCHES`] that sweeps and does not switch
/// doubles the batches until the next one, up to this many. A check sweeps the whole free part
/// (about 150 us on a dense 6-D stream at the default horizon), so at every eighth batch the
/// checks alone were 1.6% of the pushes, and the 99th percentile of a push was a check
/// (random_smooth(10000, 6): 290 us against 49 us without them).
pub const FLOOR_CHECK_MAX_BATCHES: usize = 128;
/// Interior-point mode: doublings of the appended intervals tried before stop-and-go.
const STRICT_DOUBLINGS: usize = 64;

/// Interior-point mode with knot removal: pushes a sweep-mode trial runs through (see
/// [`OnlinePlanner::shadow_trial`]).
pub const TRIAL_PUSHES: usize = 64;

/// Interior-point mode with knot removal: most pushes between the end of one sweep-mode trial
/// and the start of the next (the gap doubles from 0 after each trial that does not switch).
pub const TRIAL_MAX_GAP: usize = 32 * TRIAL_PUSHES;

/// A trial is given up after this many pushes once the copy's plan ends more than
/// [`TRIAL_GIVE_UP`] of the time added since the trial started later than the planner's does.
pub const TRIAL_GIVE_UP_AFTER: usize = 8;
/// See [`TRIAL_GIVE_UP_AFTER`].
pub const TRIAL_GIVE_UP: f64 = 0.5;

/// Free intervals a sweep-mode trial's copy starts with (the rest are kept as if committed).
pub const TRIAL_FREE: usize = 2 * MIN_FREE;

/// Sweep mode entered from the interior-point mode: free intervals after those a commit batch
/// freezes that the barrier solves with them ([`OnlinePlanner::joint_polish`]).
pub const JOINT_POLISH_WINDOW: usize = 24;

/// Newton steps of the barrier per commit batch in [`OnlinePlanner::joint_polish`]. Measured
/// on 80 jagged random walks: 8 steps gave online / offline more than 1.02 on 9 of them, an
/// uncapped solve 10 (from 23 without the polish), at a 99th percentile push of 57-66 us
/// against 130-190 us.
pub const JOINT_POLISH_STEPS: usize = 8;

/// Interior-point mode with floor decimation ([`crate::plan::decimates`]): the thinning of the
/// stream is reconsidered on the (at most) this many free intervals before the tail block (see
/// [`OnlinePlanner::adjust_thinning`]). Measured on cam_like streams against the free part
/// before the tail block (the part next to the committed part first): 1,500 of 100,000 points
/// 0.982 -> 0.982 of the offline duration, 5,000 of them 0.916 -> 0.899, all 100,000 0.630 ->
/// 0.623 (the nearer the tail, the sooner a change shows there).
pub const THIN_REGION: usize = 16;
/// ... and on at least this many.
pub const THIN_MIN_REGION: usize = 4;
/// An interval counts as at the floor below this many `eta` (the tracked barrier iterate keeps
/// every interval a little above it).
pub const THIN_FLOOR: f64 = 1.01;
/// The thinning's stride grows by at most this factor at once, and only where it would let
/// the motion run at least [`THIN_MIN_GAIN`] times faster. Measured on cam_like streams
/// (online / offline duration): with at most 8, 1,500 of 100,000 points 2.47 and 5,000 of
/// them 1.36 (the stride took three changes to reach the density, each waiting for the
/// window to fill); with at most 32, 1.08 and 1.01; 64, 0.98 and 0.92 (no change above).
pub const THIN_MAX_STEP: f64 = 64.0;
/// See [`THIN_MAX_STEP`].
/// (At least 1: at the floor the stride grows by one even where the ratios promise less than
/// 1.25; measured against 1.25: dense smooth walks 13 -> 12 of 40 more than 2% over offline,
/// CAM streams unchanged or up to 0.3% shorter.)
pub const THIN_MIN_GAIN: f64 = 1.0;
/// The thinning never drops a point farther than this many `eta` of travel at the speed bound
/// from the point before it: only where the points are dense against the reaction time.
pub const THIN_MAX: f64 = 3.0;
/// The thinning's spacing halves where the intervals before the tail block are above this many
/// `eta` (none at the floor).
pub const THIN_RELAX: f64 = 2.5;

/// Thinning: 2% growth steps of the stop's last intervals tried per width after a point took
/// the last one's place (see [`OnlinePlanner::extend_ip`]; 64 gave the same motions on the CAM
/// streams, at 10% more constraint checks).
const REPLACE_STEPS: usize = 16;

/// Thinning: doublings of the new last interval tried after a point took the last one's place
/// (instead of [`STRICT_DOUBLINGS`]). Where three do not hold, a fourth or later one that does
/// adds so much time that the zone candidates run as well (eight of them, up to 48 steps
/// each), where the growth steps above find a continuation that adds less: measured on
/// random_smooth(10000, 6) (a floor-bound stream, thinned), the Rust push median 25.8 ->
/// 19.0-20.9 us with every measured motion unchanged (the CAM streams, the floor, walks and
/// box suites); with 2, cam_like 3,000 points ended at 1.069 of offline instead of 0.983.
const REPLACE_DOUBLINGS: usize = 3;
/// [`OnlinePlanner::adjust_thinning`] reads the free intervals before the provisional stop's
/// ramp: the last intervals up to `THIN_RAMP` times the time to stop from the speed bound,
/// `max_i V_i / A_i` (at least the tail block's [`TRACK_WINDOW`]). Reading just before the
/// tail block, as it did, it read the ramp itself where stopping takes longer than the tail
/// block (slow accelerations), found it off the floor and halved the stride back to 1: the
/// dense random_smooth(10,000, 6) stream (V 1, A 2) ended at 47.05 s against 16.87 s offline,
/// 17.97 s with this; five more dense random streams of 3,000-20,000 points in 2-6 axes went
/// 1.25 -> 0.99, 1.26 -> 1.18, 2.04 -> 1.03, 1.18 -> 1.12 and 1.033 -> 1.009 of offline, one
/// 1.010 -> 1.037 (`2.5` made one 1.03 -> 1.52). The CAM streams (their stop fits the tail
/// block) and the other hard suites are unchanged; the floor suite p90 1.101 -> 1.069.
pub const THIN_RAMP: f64 = 1.5;

/// A new point replaces the last one ([`OnlinePlanner::thins_out`]) only where `N + base >=
/// next_piece + REPLACE_MIN_FREE`: the replaced point `x_{N-2}` and the intervals the
/// replacement changes (from the stop's, `h_{N-2}` on, and never before the first free one)
/// are free, with two to spare. It was 8, which held the thinning off for the few pushes after
/// a cold solve that had thinned its window to a handful of points: those pushes appended
/// their dense points next to the sparse ones, and the motion all but stopped there (the first
/// 5,000 points of cam_like(100,000): online / offline 1.064 -> 0.984; the first 1,500 and
/// 3,000 of cam_like(40,000): 0.925 -> 0.872 and 1.015 -> 0.984; the floor suite of
/// benches/bench_online_hard.py: 10 -> 8 of 40 streams more than 2% over, max 1.61 -> 1.48).
const REPLACE_MIN_FREE: usize = 4;

/// Options of the online planner.
#[derive(Debug, Clone, PartialEq)]
pub struct OnlineOptions {
    /// The offline planner's options (eta, eps, removal, tolerance, max_sweeps, method).
    /// `plan.method` picks how the plan is continued: [`Method::Sweep`] by the paper's sweeps
    /// from a continuation that restarts the junction at the running uniform stretch;
    /// [`Method::InteriorPoint`] (the default) by a warm-started barrier: the plan is always a
    /// barrier iterate strictly inside every bound, appended points start from long intervals
    /// (where the changed constraints tend to their old, strictly feasible values), and each
    /// push takes at most [`TRACK_STEPS`] proximal Newton steps at one weight on the last
    /// [`TRACK_WINDOW`] free intervals and [`TRACK_STEPS_OLDER`] on a block of older ones.
    /// Before intervals
    /// are committed they are shrunk one-sidedly against bounds `1 - POLISH_SLACK` inside; the
    /// first commit is made from a cold solve of the window; the last [`MIN_FREE`] intervals
    /// are never committed by a push, which commits in batches of [`COMMIT_BATCH`] pieces; knots are removed there (at the floor) and by `finish`. At
    /// the first commit a sweep of the window decides whether to continue by sweeps instead
    /// ([`SWEEP_SWITCH`], `stats.at_floor`).
    pub plan: PlanOptions,
    /// Seconds of plan before its end that stay free (re-plannable); earlier pieces are
    /// committed when points arrive.
    pub horizon: f64,
    /// `advance(t)` commits everything starting before `t + lead`.
    pub lead: f64,
    /// Keep committed pieces (for `committed` and `provisional`); off, memory is bounded by the
    /// horizon.
    pub keep_history: bool,
}

/// The default horizon: four times the longest time any axis needs to stop from its speed limit
/// at its acceleration limit, `4 max_i V_i / A_i`, and at least `10 eta`. A C2 stop takes longer
/// than a bang-bang one (the acceleration ramps); measured on the example paths, shorter
/// horizons cost 5-30% of duration, longer ones gain nothing (benches/bench_online.py).
pub fn default_horizon(limits: &Limits, eta: f64) -> f64 {
    (4.0 * stop_time(limits)).max(10.0 * eta)
}

/// The time to stop from the speed bound at the acceleration bound, `max_i V_i / A_i`.
fn stop_time(limits: &Limits) -> f64 {
    let mut worst = 0.0f64;
    for (v, a) in limits.vlim.iter().zip(&limits.alim) {
        worst = worst.max((3.0 * v) / (6.0 * a));
    }
    worst
}

/// [`default_horizon`] and the default lead `10 eta`, or an error naming `eta` where they are
/// not finite (an `eta` near the largest double).
pub fn default_horizon_and_lead(limits: &Limits, eta: f64) -> Result<(f64, f64)> {
    let (horizon, lead) = (default_horizon(limits, eta), 10.0 * eta);
    if horizon.is_finite() && lead.is_finite() {
        Ok((horizon, lead))
    } else {
        Err(KnotshiftError::parameter(
            "eta",
            format!("{eta:?}"),
            "too large: the default horizon (at least 10 eta) and lead (10 eta) are not finite; pass a smaller eta",
        ))
    }
}

/// A run of committed pieces `first_piece..first_piece + pieces`, as an unclamped cubic B-spline
/// on `[t_start, t_end]`: knots `t_{a-3}..t_{b+4}` and control points `x_{a-3}..x_b` for pieces
/// `a..=b` (`scipy.interpolate.BSpline(knots, control_points, 3)` evaluates it on its base
/// interval, which is `[t_start, t_end]`).
#[derive(Debug, Clone, PartialEq)]
pub struct Segment {
    pub first_piece: usize,
    pub t_start: f64,
    pub t_end: f64,
    pub knots: Vec<f64>,
    pub control_points: Vec<f64>,
    pub dim: usize,
}

impl Segment {
    /// The same curve as a clamped spline on `[t_start, t_end]` (knot insertion).
    pub fn to_bspline(&self) -> Result<BSpline> {
        restrict(
            &self.knots,
            &self.control_points,
            self.dim,
            3,
            self.t_start,
            self.t_end,
        )
    }
}

/// Counters of the online planner.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct OnlineStats {
    pub points: usize,
    pub pushes: usize,
    pub continuations: usize,
    pub stop_and_go: usize,
    pub sweeps: usize,
    pub knots_removed: usize,
    pub constraint_evaluations: u64,
    pub segments: usize,
    /// Newton steps of the interior-point mode (warm-started tracking and the final solve).
    pub newton_steps: usize,
    /// Pushes whose tracking could not run (the plan was not strictly inside every bound).
    pub tracking_skipped: usize,
    /// Interior-point mode: the plan reached the floor `(N - 2) eta` at the first commit and is
    /// continued by sweeps (see `OnlinePlanner::cold_ip`).
    pub at_floor: bool,
    /// Interior-point mode with knot removal: a sweep-mode trial did better, and the planner
    /// continues by sweeps (see `OnlinePlanner::shadow_trial`).
    pub switched_to_sweeps: bool,
    /// Interior-point mode with floor decimation: points that took the place of the plan's
    /// last point (see `OnlinePlanner::adjust_thinning`).
    pub thinned: usize,
}

/// The online look-ahead planner (see the module docs). Not shareable across threads while in
/// use (`&mut self` everywhere); it is `Send`.
#[derive(Debug, Clone)]
pub struct OnlinePlanner {
    dim: usize,
    /// The bounds as given, and as planned against (shrunk by `margin` for knot rounding).
    base_limits: Limits,
    limits: Limits,
    margin: f64,
    opts: OnlineOptions,
    /// Distinct points received, from global point index `point_base` on.
    points: Vec<f64>,
    point_base: usize,
    state: Option<KnotState>,
    /// Global index of local index 0 of the window (control points and intervals).
    base: usize,
    /// Absolute time of global knot `t_base`.
    time_base: f64,
    /// First piece not yet committed (global).
    next_piece: usize,
    history_x: Vec<f64>,
    history_h: Vec<f64>,
    finished: bool,
    stats: OnlineStats,
    /// The running uniform stretch: the interval length the offline start would give the
    /// points so far (the largest needed by any of them).
    lambda: f64,
    /// Sampler cursor: a committed piece and its start time, and scratch space.
    cursor: Option<(usize, f64)>,
    work: Vec<f64>,
    /// Interior-point mode: global interval where the next block of older free intervals starts
    /// (0: just before the tail block).
    track_cursor: usize,
    /// Interior-point mode: the Hessian shift that worked last (see [`track_intervals`]), for
    /// the tail block and for the older block (their Hessians differ: the tail's is the more
    /// indefinite one).
    last_delta: [f64; 2],
    /// Interior-point mode: the cold solve before the first commit has run.
    cold_done: bool,
    /// Buffers of the tracking steps (no allocation per push).
    track_work: TrackWork,
    /// Interior-point mode: commit batches so far, the batch of the next floor check and the
    /// present spacing of the checks (see [`FLOOR_CHECK_BATCHES`]).
    batches: usize,
    floor_check_at: usize,
    floor_check_gap: usize,
    /// Interior-point mode with knot removal: the running sweep-mode trial, the push count at
    /// which the next one starts and the present gap between trials.
    trial: Option<Box<Trial>>,
    trial_at: usize,
    trial_gap: usize,
    /// Interior-point mode with knot removal, before the first commit: a copy of the planner
    /// in sweep mode that commits nothing, fed every push (see [`OnlinePlanner::cold_ip`]).
    cold_shadow: Option<Box<OnlinePlanner>>,
    /// Sweep mode entered from the interior-point mode: before a commit the intervals it
    /// freezes are also solved jointly (see [`OnlinePlanner::joint_polish`]).
    joint_polish: bool,
    /// Whether a switch to sweeps turns [`OnlinePlanner::joint_polish`] on (off in tests that
    /// measure without it).
    joint_polish_allowed: bool,
    /// The method the planner was made with (a switch to sweeps changes `opts.plan.method`).
    requested_method: Method,
    /// [`COMMIT_FRONT_STEPS`] (0 in tests that measure without them).
    front_steps: usize,
    /// [`WHOLE_WINDOW_STEPS`] (0 in tests that measure without them).
    whole_steps: usize,
    /// [`AFTER_COLD_PUSHES`] (0 in tests that measure without the steps after the cold solve).
    after_cold_pushes: usize,
    /// Pushes without a commit since the last whole-window steps.
    since_whole: usize,
    /// Pushes with a long free part since the last step before the tail ([`PRE_TAIL_EVERY`]).
    since_pre_tail: usize,
    /// Pushes planned, a batch split into its points counting each (the trials' cadence).
    rounds: usize,
    /// Which block the next whole-window step takes (`track_whole_window`).
    whole_position: usize,
    /// Pushes left that take the steps after the cold solve ([`AFTER_COLD_PUSHES`]).
    after_cold: usize,
    /// [`CONTOUR_INDEX_POINTS`] (changed in tests that compare the search with and without
    /// the index).
    contour_index_points: usize,
    /// Interior-point mode with floor decimation: a new point takes the place of the plan's
    /// last one where it comes at most this many points after the point before that (and
    /// within [`THIN_MAX`] `eta` of travel); 1: no thinning (see
    /// [`OnlinePlanner::adjust_thinning`]).
    thin: usize,
    /// Global control point index from which the present `thin` applies.
    thin_from: usize,
}

/// A sweep-mode trial: a copy of the planner (history dropped) switched to sweep mode when the
/// trial started and fed every push since, and the plan's end time then.
#[derive(Debug, Clone)]
struct Trial {
    planner: OnlinePlanner,
    end_at_start: f64,
    pushes_at_start: usize,
    /// Global interval from which the copy was free (and a switch sweeps).
    sweep_from: usize,
}

impl OnlinePlanner {
    /// A planner for paths in `R^dim` under `vmax`, `amax` (as for [`crate::plan()`]).
    pub fn new(
        dim: usize,
        vmax: &[f64],
        amax: &[f64],
        norm: Norm,
        opts: OnlineOptions,
    ) -> Result<Self> {
        if dim == 0 {
            return Err(KnotshiftError::parameter("dim", 0, "must be at least 1"));
        }
        opts.plan.validate()?;
        if opts.plan.jmax.is_some() {
            return Err(KnotshiftError::parameter(
                "jmax",
                "(given)",
                "the online planner does not take a jerk bound yet; plan offline with jmax",
            ));
        }
        let limits = Limits::new(vmax, amax, norm, dim)?;
        if !(opts.horizon.is_finite() && opts.horizon > 0.0) {
            return Err(KnotshiftError::parameter(
                "horizon",
                format!("{:?}", opts.horizon),
                "must be a positive finite number of seconds",
            ));
        }
        if !(opts.lead.is_finite() && opts.lead >= 0.0) {
            return Err(KnotshiftError::parameter(
                "lead",
                format!("{:?}", opts.lead),
                "must be a non-negative finite number of seconds",
            ));
        }
        let mut planner = OnlinePlanner {
            dim,
            base_limits: limits.clone(),
            limits,
            margin: 0.0,
            opts,
            points: Vec::new(),
            point_base: 0,
            state: None,
            base: 0,
            time_base: 0.0,
            next_piece: 3,
            history_x: Vec::new(),
            history_h: Vec::new(),
            finished: false,
            stats: OnlineStats::default(),
            lambda: 0.0,
            cursor: None,
            work: vec![0.0; 13 * dim],
            track_cursor: 0,
            last_delta: [0.0; 2],
            cold_done: false,
            track_work: TrackWork::default(),
            batches: 0,
            floor_check_at: FLOOR_CHECK_BATCHES,
            floor_check_gap: FLOOR_CHECK_BATCHES,
            trial: None,
            trial_at: 0,
            trial_gap: TRIAL_PUSHES,
            cold_shadow: None,
            joint_polish: false,
            joint_polish_allowed: true,
            requested_method: Method::Sweep,
            front_steps: COMMIT_FRONT_STEPS,
            whole_steps: WHOLE_WINDOW_STEPS,
            after_cold_pushes: AFTER_COLD_PUSHES,
            since_whole: 0,
            since_pre_tail: 0,
            rounds: 0,
            whole_position: 0,
            after_cold: 0,
            contour_index_points: CONTOUR_INDEX_POINTS,
            thin: 1,
            thin_from: 0,
        };
        planner.requested_method = planner.opts.plan.method;
        if planner.opts.plan.method == Method::InteriorPoint && planner.opts.plan.remove_knots {
            let mut shadow = planner.clone();
            shadow.opts.plan.method = Method::Sweep;
            shadow.opts.horizon = f64::INFINITY;
            shadow.opts.keep_history = false;
            planner.cold_shadow = Some(Box::new(shadow));
        }
        Ok(planner)
    }

    /// Local index of the first free interval: committed pieces `s < next_piece` freeze the
    /// intervals `h_{<= next_piece + 1}`; with nothing committed, none is frozen.
    fn first_free_local(&self) -> usize {
        if self.next_piece == 3 {
            3 - self.base
        } else {
            self.next_piece + 2 - self.base
        }
    }

    /// Dimension of the points.
    pub fn dim(&self) -> usize {
        self.dim
    }

    /// Counters so far.
    pub fn stats(&self) -> OnlineStats {
        self.stats
    }

    /// The options in force.
    pub fn options(&self) -> &OnlineOptions {
        &self.opts
    }

    /// Whether [`OnlinePlanner::finish`] was called.
    pub fn is_finished(&self) -> bool {
        self.finished
    }

    /// Absolute time up to which the motion is committed.
    pub fn committed_until(&self) -> f64 {
        match &self.state {
            None => 0.0,
            Some(_) => self.knot_time(self.next_piece),
        }
    }

    /// Absolute end time of the current plan (at rest at the last point).
    pub fn end_time(&self) -> f64 {
        match &self.state {
            None => 0.0,
            Some(st) => self.knot_time(st.big_n() + 1 + self.base),
        }
    }

    /// Time of global knot `g` (`g >= base`).
    fn knot_time(&self, g: usize) -> f64 {
        let st = self.state.as_ref().expect("a plan exists");
        knots_after(self.time_base, &st.h[..g - self.base], self.opts.plan.eta)
    }

    /// `call`: the method refused once the path is finished (`push` or `finish`).
    fn check_open(&self, call: &'static str) -> Result<()> {
        if self.finished {
            return Err(KnotshiftError::parameter(
                call,
                "(after finish)",
                "the path was finished; start a new OnlinePlanner",
            ));
        }
        Ok(())
    }

    /// Appends programmed points (row-major `k x dim`); returns the segments committed by this
    /// call. Exact repeats of the previous point are merged.
    pub fn push(&mut self, pts: &[f64]) -> Result<Vec<Segment>> {
        self.check_open("push")?;
        let d = self.dim;
        if !pts.len().is_multiple_of(d) {
            return Err(KnotshiftError::shape(
                "points",
                format!("length {} is not a multiple of dim = {d}", pts.len()),
            ));
        }
        check_finite_matrix("points", pts, d)?;
        let mut fresh = Vec::with_capacity(pts.len());
        for row in pts.chunks(d) {
            let last = if fresh.len() >= d {
                Some(&fresh[fresh.len() - d..])
            } else if !self.points.is_empty() {
                Some(&self.points[self.points.len() - d..])
            } else {
                None
            };
            if last != Some(row) {
                fresh.extend_from_slice(row);
            }
        }
        if fresh.is_empty() {
            self.stats.pushes += 1;
            return Ok(Vec::new());
        }
        if self.state.is_none() && self.points.len() / d + fresh.len() / d >= 2 {
            // The first plan's stretch and margin, checked before anything changes.
            let mut all = self.points.clone();
            all.extend_from_slice(&fresh);
            self.first_margin(&all)?;
        }
        // A batch after the first plan is planned as its points pushed one at a time (the
        // same result): in interior-point mode each point gets the tail block's steps for the
        // pushes it spends in it and commits come between them. A batch planned at once (its
        // new intervals starting long, at most 32 rounds of steps on the last 24) was committed
        // before the steps reached most of it: a 1,500-point curve pushed 100 points at a time
        // ended 2.9x after offline (24 at a time 1.71x, one at a time 1.015x). Sweep mode, one
        // sweep over a batch, had ended 1.05-1.21x after offline on a stream where single
        // pushes ended 0.83x.
        if self.state.is_some() && fresh.len() > d {
            // Before anything changes: the whole batch's reach is checked; each point then
            // raises the margin for its own, as pushed alone (within the largest one: the
            // batch's check stands for theirs, so nothing is refused halfway).
            self.reach_margin(&fresh)?;
            self.stats.pushes += 1;
            let mut out = Vec::new();
            for row in fresh.chunks(d) {
                out.extend(self.push_fresh(row.to_vec(), true)?);
            }
            return Ok(out);
        }
        self.push_fresh(fresh, false)
    }

    /// The bounds' rounding margin for the end time a push of `fresh` (deduplicated rows) may
    /// reach, estimated by the uniform stretch through the last point and the new ones; an
    /// error if that end time is too long for double precision. Precondition: a plan exists.
    fn reach_margin(&self, fresh: &[f64]) -> Result<f64> {
        let d = self.dim;
        let mut through = self.points[self.points.len() - d..].to_vec();
        through.extend_from_slice(fresh);
        let (x, _) = tripled_control_points(&through, d);
        let eta = self.opts.plan.eta;
        let h = initial_intervals(&x, d, &self.base_limits, eta)?;
        let reach = self.end_time() + h.iter().sum::<f64>();
        // As offline (16 eps T0 / eta, T0 the uniform stretch's duration).
        let m = 16.0 * f64::EPSILON * reach / eta;
        if m.is_nan() || m > MAX_ROUNDING_MARGIN {
            return Err(too_long(eta, reach));
        }
        Ok(m)
    }

    /// [`OnlinePlanner::push`] of deduplicated rows `fresh` (nonempty) whose first plan's or
    /// batch's checks passed; `in_batch`: a point of a batch (the batch is the push counted in
    /// the statistics, and its check stands for the point's).
    fn push_fresh(&mut self, fresh: Vec<f64>, in_batch: bool) -> Result<Vec<Segment>> {
        let d = self.dim;
        if self.state.is_some() {
            // Before anything changes (a refused push leaves the planner as it was), raised
            // before the push is planned so that the new pieces are planned against it (the
            // margin raised after the push covered only the next push's: a stream whose next
            // points lie far away broke a bound by 2e-7 of it). A batch's point: checked with
            // the batch.
            let m = match self.reach_margin(&fresh) {
                Ok(m) => m,
                Err(_) if in_batch => MAX_ROUNDING_MARGIN,
                Err(e) => return Err(e),
            };
            if m > self.margin {
                self.margin = m;
                self.limits = self.base_limits.scaled(1.0 - m);
            }
        }
        if !in_batch {
            self.stats.pushes += 1;
        }
        self.rounds += 1;
        self.stats.points += fresh.len() / d;
        if self.next_piece > 3 {
            // Something was committed without the cold solve (`advance`): no adoption is
            // possible any more.
            self.cold_shadow = None;
        }
        if let Some(shadow) = self.cold_shadow.as_mut() {
            if shadow.push(&fresh).is_err() {
                self.cold_shadow = None;
            }
        }
        let first_plan = self.state.is_none();
        let old_len = self.points.len() / d;
        self.points.extend_from_slice(&fresh);
        let mut evals = 0;
        let ip = self.opts.plan.method == Method::InteriorPoint;
        let had_plan = !first_plan;
        if !had_plan {
            if self.points.len() / d < 2 {
                return Ok(Vec::new());
            }
            // The first plan: exactly the offline planner on everything received.
            let mut st = self.uniform_state(true)?;
            self.lambda = st.h[3];
            if ip {
                self.first_plan_ip(&mut st, &mut evals);
            } else {
                let out = self.sweep_whole(&mut st, &mut evals);
                self.record(out);
            }
            self.state = Some(st);
            if ip {
                // Centre the first plan at the tracked weight before the next push continues it.
                let all = crate::optimize::MAX_CENTRING;
                self.track(all, all, &mut evals);
            }
        } else if ip {
            // `push` splits a batch into its points.
            let k = fresh.len() / d;
            debug_assert_eq!(k, 1);
            if !(self.thins_out(&fresh) && self.extend_ip(old_len, k, true)?) {
                self.extend_ip(old_len, k, false)?;
            }
            // A push due for the whole-window step (if it commits nothing), one of the steps
            // after the cold solve or a step before the tail block leaves out the older block's
            // step: the window's block, or the block before the tail, covers it (the push costs
            // about what it did).
            let whole_due = self.whole_steps > 0 && self.since_whole + 1 >= WHOLE_WINDOW_EVERY;
            let after_cold = self.after_cold > 0;
            let before_tail = after_cold || (!whole_due && self.pre_tail_due());
            let older = if whole_due || before_tail {
                0
            } else {
                TRACK_STEPS_OLDER
            };
            self.track(TRACK_STEPS, older, &mut evals);
            if after_cold {
                self.after_cold -= 1;
            }
            if before_tail {
                self.track_before_tail(&mut evals);
            }
        } else {
            let ext = self.extend(old_len, fresh.len() / d)?;
            let out = match ext.swept {
                Some(out) => out,
                None => {
                    let first = self.first_free_local();
                    let contour = self.contour_owned();
                    let st = self.state.as_mut().expect("a plan exists");
                    sweep_to_fixpoint(
                        st,
                        first,
                        ext.start,
                        &self.limits,
                        &self.opts.plan,
                        borrow(&contour).as_ref(),
                        &mut evals,
                    )
                }
            };
            self.record(out);
        }
        self.stats.constraint_evaluations += evals;
        // Knot times grow with the stream: the margin for the next extension covers up to
        // twice the present end time (16 eps T / eta, as offline), at most the largest one. Not
        // a refusal: the push is planned (a stream too long for the next points is refused by
        // their own check, before anything changes; an error here had kept the refused push's
        // points, and lost a batch's committed segments).
        let m =
            (32.0 * f64::EPSILON * self.end_time() / self.opts.plan.eta).min(MAX_ROUNDING_MARGIN);
        if m > self.margin {
            self.margin = m;
            self.limits = self.base_limits.scaled(1.0 - m);
        }
        if ip && first_plan {
            // The first plan commits nothing in interior-point mode, so that a path pushed whole
            // and finished is the offline plan (finish replans while nothing is committed).
            return Ok(Vec::new());
        }
        let mut until = self.commit_line();
        if ip && !self.cold_done && self.next_piece == 3 && until >= self.knot_time(4) {
            // The first commit is made from a plan solved as offline from the uniform stretch:
            // the continued iterate still carries the optimum of the first few points, which
            // the nonconvex problem does not leave. Once: the solve shortens the plan, which
            // can move the commit line back before the first piece's end for a few pushes.
            self.cold_done = true;
            self.cold_ip(&mut evals)?;
            self.after_cold = self.after_cold_pushes;
            self.stats.constraint_evaluations += evals;
            until = self.commit_line();
        }
        if ip {
            // Pieces are committed (and first shrunk) in batches: the last ones stay free a
            // few pushes longer, and the per-commit work is shared.
            if self.pieces_ending_by(until, COMMIT_BATCH) < COMMIT_BATCH {
                // The whole window's steps on pushes that commit nothing (a commit batch
                // carries the commit front's steps and the shrinks), before the first commit
                // too (see WHOLE_WINDOW_STEPS).
                self.since_whole += 1;
                if self.since_whole >= WHOLE_WINDOW_EVERY {
                    self.since_whole = 0;
                    let mut e = 0;
                    self.track_whole_window(&mut e);
                    self.stats.constraint_evaluations += e;
                }
                if self.opts.plan.remove_knots && self.next_piece > 3 {
                    self.shadow_trial(&fresh);
                }
                return Ok(Vec::new());
            }
            self.batches += 1;
            let decimating = self.decimating();
            if decimating {
                self.adjust_thinning();
            }
            // With the thinning, the floor is left by fewer points (not by sweeps).
            let check = !decimating && self.batches >= self.floor_check_at;
            let switched = check && self.reconsider_sweeps(&mut evals);
            if check && !switched {
                self.floor_check_at = self.batches + self.floor_check_gap;
            }
            if !switched {
                self.track_commit_front(&mut evals);
                self.polish_before_commit(until, &mut evals);
            }
            until = self.commit_line();
            self.stats.constraint_evaluations += evals;
        }
        if !ip && self.joint_polish {
            // As in interior-point mode, pieces are committed in batches (the polish of a
            // batch is shared).
            if self.pieces_ending_by(until, COMMIT_BATCH) < COMMIT_BATCH {
                return Ok(Vec::new());
            }
            let mut evals = 0;
            self.joint_polish(until, &mut evals);
            self.stats.constraint_evaluations += evals;
            until = self.commit_line();
        }
        let segs = self.commit_while(|t_end, _| t_end <= until);
        if ip && self.opts.plan.remove_knots && self.next_piece > 3 {
            self.shadow_trial(&fresh);
        }
        Ok(segs)
    }

    /// Interior-point mode with knot removal: whether the sweep mode would have done better on
    /// the last [`TRIAL_PUSHES`] pushes; if so, the planner continues by sweeps.
    ///
    /// The paper's knot removal fires where sweeps shrink an interval to the floor `eta`
    /// against slower neighbours, which the sweep mode's continuation (new points start at the
    /// running uniform stretch) provides at every push, and the barrier iterate (balanced
    /// intervals) does not. On jagged paths removal can take out most points and shorten the
    /// motion severalfold, but the first commit's window rarely shows it. So a copy of the
    /// planner taken after a push (all but its last [`TRIAL_FREE`] intervals kept as if
    /// committed) is fed the next [`TRIAL_PUSHES`] pushes in sweep mode, and if it then ends
    /// more than [`SWEEP_SWITCH`] of those pushes' added time sooner, the free part from there
    /// is swept (with removal) and the planner continues by sweeps. A trial adds about one
    /// sweep-mode push to each push it runs through; the next starts `gap` pushes after one
    /// that did not switch (the gap doubles up to [`TRIAL_MAX_GAP`]).
    fn shadow_trial(&mut self, fresh: &[f64]) {
        if let Some(mut trial) = self.trial.take() {
            // Fed push by push as they come (the sweep mode's removals depend on it), given
            // up once the copy is far behind (on smooth paths the sweep mode is slower).
            let end = self.end_time();
            let fed = trial.planner.push(fresh).is_ok();
            let pushed = trial.planner.rounds - trial.pushes_at_start;
            let behind = trial.planner.end_time() - end;
            if !fed
                || (pushed > TRIAL_GIVE_UP_AFTER
                    && behind > TRIAL_GIVE_UP * (end - trial.end_at_start))
            {
                self.trial_at = self.rounds + self.trial_gap;
                self.trial_gap = (2 * self.trial_gap).min(TRIAL_MAX_GAP);
                return;
            }
            if pushed < TRIAL_PUSHES {
                self.trial = Some(trial);
                return;
            }
            let added = self.end_time() - trial.end_at_start;
            let ahead = self.end_time() - trial.planner.end_time();
            if ahead > SWEEP_SWITCH * added {
                let mut evals = 0;
                let first = (trial.sweep_from.saturating_sub(self.base))
                    .max(self.first_free_local())
                    .max(3);
                let contour = self.contour_owned();
                let st = self.state.as_mut().expect("a plan exists");
                let out = sweep_to_fixpoint(
                    st,
                    first,
                    first,
                    &self.limits,
                    &self.opts.plan,
                    borrow(&contour).as_ref(),
                    &mut evals,
                );
                self.record(out);
                self.stats.constraint_evaluations += evals;
                self.stats.switched_to_sweeps = true;
                self.continue_by_sweeps();
                return;
            }
            self.trial_at = self.rounds + self.trial_gap;
            self.trial_gap = (2 * self.trial_gap).min(TRIAL_MAX_GAP);
            return;
        }
        if self.rounds < self.trial_at || self.opts.plan.method != Method::InteriorPoint {
            return;
        }
        // A stream the thinning works on is not tried in sweep mode: over its 64 pushes the
        // copy's sweeps remove knots at the floor and end sooner, but continued by sweeps such
        // streams ended later (dense smooth walks, `bench_online_hard.py --suite floor`: 31 of
        // 40 more than 2% over offline, median 1.233, against 13 and 0.957 with this (12 since
        // THIN_MIN_GAIN = 1); without the thinning, 39 and 1.442).
        if self.decimating() && (self.thin > 1 || self.at_floor(THIN_FLOOR)) {
            self.trial_at = self.rounds + self.trial_gap;
            return;
        }
        let history = (
            std::mem::take(&mut self.history_x),
            std::mem::take(&mut self.history_h),
        );
        let mut planner = self.clone();
        (self.history_x, self.history_h) = history;
        let pushes_at_start = planner.rounds;
        planner.opts.keep_history = false;
        planner.opts.plan.method = Method::Sweep;
        planner.cursor = None;
        // The copy keeps all but the last free intervals as they are (as if committed): its
        // sweeps then start near the end, where the sweep mode's continuations work, instead
        // of sweeping the barrier's whole free part to a fixpoint first (milliseconds).
        let n = self.state.as_ref().expect("a plan exists").big_n();
        let keep_to = (n + self.base)
            .saturating_sub(TRIAL_FREE)
            .max(self.next_piece);
        planner.next_piece = keep_to;
        let sweep_from = keep_to + 2;
        let end_at_start = self.end_time();
        self.trial = Some(Box::new(Trial {
            planner,
            end_at_start,
            pushes_at_start,
            sweep_from,
        }));
    }

    /// Sweep mode entered from the interior-point mode: before intervals are frozen by a
    /// commit, the barrier solves them and the next ones jointly (the rest frozen), then the
    /// sweep pushes their bounds to equality again (as `plan` polishes its sweep's result).
    fn joint_polish(&mut self, until: f64, evals: &mut u64) {
        let first = self.first_free_local().max(3);
        let last = self.next_piece - self.base + self.pieces_ending_by(until, usize::MAX);
        let st = self.state.as_ref().expect("a plan exists");
        let n = st.big_n();
        let hi = (last + 1 + JOINT_POLISH_WINDOW).min(n);
        if first + 4 > hi || last + 1 < first {
            return;
        }
        let eta = self.opts.plan.eta;
        let d = self.dim;
        // The block and the context its constraints read (x_{first-4}..x_{hi+2}, h up to
        // hi+5): every constraint touching it is in the local barrier.
        let o = first.saturating_sub(4);
        let end = (hi + 2).min(n);
        let mut local = KnotState::new(
            st.x[o * d..(end + 1) * d].to_vec(),
            st.h[o..end + 4].to_vec(),
            d,
            st.origin[o..=end].to_vec(),
        );
        let frozen: Vec<bool> = (0..local.h.len())
            .map(|i| {
                i + o < first
                    || i + o > hi
                    || st.guarded[(i + o).saturating_sub(2)..=(i + o + 2).min(n + 3)]
                        .iter()
                        .any(|&g| g)
            })
            .collect();
        let bo = BarrierOptions {
            max_newton: JOINT_POLISH_STEPS,
            centred_path: CENTRED,
            ..Default::default()
        };
        let out = optimize_intervals(&mut local, &self.limits, eta, &frozen, &bo);
        *evals += out.evaluations;
        self.stats.newton_steps += out.newton_steps;
        if !out.improved {
            return;
        }
        let contour = self.contour_owned();
        let contour = borrow(&contour);
        let st = self.state.as_mut().expect("a plan exists");
        let before = st.h[first..=hi].to_vec();
        st.h[first..=hi].copy_from_slice(&local.h[first - o..=hi - o]);
        if !constraints_hold(
            &st.x,
            &st.h,
            d,
            &self.limits,
            first.saturating_sub(3),
            (hi + 2).min(n),
        ) {
            // (The barrier checks its result exactly; this guards the copy's context.)
            st.h[first..=hi].copy_from_slice(&before);
            return;
        }
        // The bounds to equality again, and knots at the floor removed (as the sweep does).
        let rules = (
            &self.limits,
            eta,
            self.opts.plan.eps,
            self.opts.plan.remove_knots,
        );
        self.stats.knots_removed += relax_range(st, first, hi, rules, contour.as_ref(), evals);
    }

    /// How many uncommitted pieces end by time `until`, counted up to `most`.
    fn pieces_ending_by(&self, until: f64, most: usize) -> usize {
        let st = self.state.as_ref().expect("a plan exists");
        let n = st.big_n();
        let mut t = self.knot_time(self.next_piece);
        let mut s = self.next_piece - self.base;
        let mut count = 0;
        let eta = self.opts.plan.eta;
        while count < most && s <= n && knot_after(t, st.h[s], eta) <= until {
            t = knot_after(t, st.h[s], eta);
            s += 1;
            count += 1;
        }
        count
    }

    /// Interior-point mode: before intervals are frozen by a commit, each is shrunk as far as its
    /// constraints allow against the bounds times `1 - POLISH_SLACK` (one-sided, as the sweep),
    /// so that what the barrier's gap (or a trap of the nonconvex problem) left is not frozen
    /// in, while every constraint stays strictly inside for the barrier.
    fn polish_before_commit(&mut self, until: f64, evals: &mut u64) {
        let first = self.first_free_local().max(3);
        // The pieces ending by `until` (`next_piece..last`) freeze the intervals up to `last + 1`.
        let last = self.next_piece - self.base + self.pieces_ending_by(until, usize::MAX);
        let n = self.state.as_ref().expect("a plan exists").big_n();
        let hi = (last + 1).min(n.saturating_sub(MIN_FREE));
        if first > hi {
            return; // nothing free gets frozen by this commit
        }
        let eta = self.opts.plan.eta * (1.0 + 1e-9);
        let limits = self.limits.scaled(1.0 - POLISH_SLACK);
        let eps = self.opts.plan.eps;
        let remove = self.opts.plan.remove_knots;
        let contour = self.contour_owned();
        let contour = borrow(&contour);
        let st = self.state.as_mut().expect("a plan exists");
        // Removal is checked against the same shrunk bounds, so the barrier stays strictly
        // inside.
        let rules = (&limits, eta, eps, remove);
        self.stats.knots_removed += relax_range(st, first, hi, rules, contour.as_ref(), evals);
    }

    /// Pieces ending by this time are committed by a push: `horizon` before the plan's end, and
    /// never the last [`MIN_FREE`] intervals (in interior-point mode appended intervals start
    /// long and shrink over a few pushes; in both modes the next continuation needs the last
    /// pieces free).
    fn commit_line(&self) -> f64 {
        let st = self.state.as_ref().expect("a plan exists");
        let n = st.big_n();
        if n <= MIN_FREE + 3 {
            return f64::NEG_INFINITY;
        }
        // `knot_time(n - MIN_FREE)` and `end_time()` in one pass (the same sums).
        let mid = n - MIN_FREE;
        let eta = self.opts.plan.eta;
        let at_mid = knots_after(self.time_base, &st.h[..mid], eta);
        let end = knots_after(at_mid, &st.h[mid..=n], eta);
        (end - self.opts.horizon).min(at_mid)
    }

    /// Interior-point mode, before the first commit: the whole window planned again from the
    /// uniform stretch (the barrier from it, centred at the tracked weight); kept if shorter.
    ///
    /// As offline, the paper's sweep runs on a copy too: where it reaches the floor
    /// `(N - 2) eta` (dense points: every interval at the controller's reaction time, where only
    /// knot removal shortens the motion), the planner continues by sweeps from its result
    /// (`stats.at_floor`), as `plan` skips the barrier there.
    fn cold_ip(&mut self, evals: &mut u64) -> Result<()> {
        let mut st = self.uniform_state(false)?;
        let mut swept = st.clone();
        let out = self.sweep_whole(&mut swept, evals);
        self.first_plan_ip(&mut st, evals);
        let old = self.state.replace(st).expect("a plan exists");
        let all = crate::optimize::MAX_CENTRING;
        self.track(all, all, evals);
        if self.state.as_ref().expect("a plan exists").duration() >= old.duration() {
            self.state = Some(old);
        }
        let ip_duration = self.state.as_ref().expect("a plan exists").duration();
        // With floor decimation, a plan at the floor is left by thinning the points still to
        // come (see `adjust_thinning`), not by sweeps: the window itself is planned as offline,
        // floor decimation included, and kept unless the sweep's plan is still shorter by
        // SWEEP_SWITCH. (Taken also where the sweep alone would switch, random points in a box
        // ended at a median of 10.5 times the offline duration against 1.09, jagged walks had
        // 21 of 80 more than 2% over it against 9: the sweep mode's own trials do better there.)
        let sweeps_win = swept.duration() < ip_duration * (1.0 - SWEEP_SWITCH);
        let mut thinning = false;
        // (Near the floor: the first plan of a batch that starts at the floor sits at the
        // barrier's start slack above it.)
        if self.decimating() && self.at_floor(THIN_FLOOR * (1.0 + START_SLACK)) {
            // The stride from the window as it is (its points at the floor), then the window.
            self.adjust_thinning();
            self.cold_decimated(evals)?;
            let now = self.state.as_ref().expect("a plan exists").duration();
            if now <= swept.duration() * (1.0 + SWEEP_SWITCH) {
                thinning = true;
                if self.thin > 1 {
                    self.thin_from =
                        self.state.as_ref().expect("a plan exists").big_n() + self.base;
                }
            } else {
                self.thin = 1;
            }
        }
        if sweeps_win && !thinning {
            self.record(out);
            self.state = Some(swept);
            self.stats.at_floor = true;
            self.continue_by_sweeps();
        }
        // The sweep mode's own plan of the same pushes (its continuations restart the new
        // points at the running uniform stretch, where the sweeps remove knots that a sweep of
        // the window from its uniform stretch does not): adopted if shorter by SWEEP_SWITCH.
        if let Some(shadow) = self.cold_shadow.take() {
            let now = self.state.as_ref().expect("a plan exists").duration();
            if self.next_piece == 3
                && shadow.next_piece == 3
                && shadow.state.is_some()
                && shadow.end_time() < now * (1.0 - SWEEP_SWITCH)
            {
                let real = std::mem::replace(self, *shadow);
                let mut stats = self.stats;
                stats.pushes = real.stats.pushes;
                self.rounds = real.rounds;
                stats.points = real.stats.points;
                stats.newton_steps += real.stats.newton_steps;
                stats.constraint_evaluations += real.stats.constraint_evaluations + *evals;
                stats.switched_to_sweeps = true;
                *evals = 0;
                self.opts = real.opts;
                self.stats = stats;
                self.history_x = real.history_x;
                self.history_h = real.history_h;
                self.cursor = real.cursor;
                self.cold_done = true;
                self.joint_polish_allowed = real.joint_polish_allowed;
                self.continue_by_sweeps();
            }
        }
        Ok(())
    }

    /// Interior-point mode with floor decimation, in the cold solve of a window at the floor
    /// (nothing committed): the offline plan of the window ([`crate::plan()`]'s interior-point
    /// method, floor decimation included), stretched by `1 + START_SLACK` (strictly inside
    /// every bound: velocity ratios divide by the factor, acceleration ratios by its square)
    /// and centred at the tracked weight, replaces the plan if it ends sooner; where the
    /// thinning already has a stride (read from the window as it was), the same of the window's
    /// points thinned at it ([`OnlinePlanner::thinned_window`]) too, the shorter kept. (Measured
    /// on cam_like streams, online / offline duration without the offline plan and with it: 800
    /// of 40,000 points 1.401 -> 1.000, 1,500 of them 0.964 -> 0.687, 5,000 of 100,000 0.878
    /// -> 0.798, all 100,000 0.621 -> 0.620, before the offline decimation's strides. Since,
    /// the thinned window: 1,500 of 40,000 0.965 -> 0.925, 5,000 of 100,000 1.113 -> 1.064,
    /// 100,000 0.924 -> 0.922; dense smooth walks 12 -> 10 of 40 more than 2% over offline.)
    fn cold_decimated(&mut self, evals: &mut u64) -> Result<()> {
        let st = self.uniform_state(false)?;
        let (mut best, mut out) =
            interior_point(st, &self.limits, &self.opts.plan, None, evals, None);
        self.stats.newton_steps += out.newton_steps;
        let mut dropped = 0;
        if self.thin > 1 {
            // The window's own points thinned at the stride too (nothing is committed yet).
            let (thinned, gone) = self.thinned_window()?;
            let (b, o) = interior_point(thinned, &self.limits, &self.opts.plan, None, evals, None);
            self.stats.newton_steps += o.newton_steps;
            if b.duration() < best.duration() {
                (best, out, dropped) = (b, o, gone);
            }
        }
        let n = best.big_n();
        for v in &mut best.h[3..=n] {
            *v *= 1.0 + START_SLACK;
        }
        let now = self.state.as_ref().expect("a plan exists").duration();
        if best.duration().partial_cmp(&now) != Some(std::cmp::Ordering::Less) {
            return Ok(());
        }
        self.stats.sweeps += out.sweeps;
        self.stats.knots_removed += out.removed;
        self.stats.thinned += dropped;
        let old = self.state.replace(best).expect("a plan exists");
        let all = crate::optimize::MAX_CENTRING;
        self.track(all, all, evals);
        if self.state.as_ref().expect("a plan exists").duration() >= now {
            self.state = Some(old);
            self.stats.thinned -= dropped;
            return Ok(());
        }
        Ok(())
    }

    /// The uniform stretch of the points received thinned as the pushes thin them
    /// ([`OnlinePlanner::thins_out`] at stride `thin`): a point takes the place of the one
    /// before while it comes at most `thin` points after the last kept one and within
    /// [`THIN_MAX`] `eta` of travel of it; the first and the last point are kept. Origins refer
    /// to the points received. Also returns how many points it dropped.
    fn thinned_window(&self) -> Result<(KnotState, usize)> {
        let (d, eta) = (self.dim, self.opts.plan.eta);
        let total = self.points.len() / d;
        let row = |i: usize| &self.points[i * d..(i + 1) * d];
        let mut keep = vec![0usize];
        let mut diff = vec![0.0; d];
        let mut pending = 1;
        for j in 2..total {
            let k = *keep.last().expect("the first point is kept");
            if !(j - k <= self.thin
                && within_travel(&self.limits, THIN_MAX * eta, row(k), row(j), &mut diff))
            {
                keep.push(pending);
            }
            pending = j;
        }
        if total > 1 {
            keep.push(pending.min(total - 1));
        }
        let mut sub = Vec::with_capacity(keep.len() * d);
        for &i in &keep {
            sub.extend_from_slice(row(i));
        }
        let (x, origin) = tripled_control_points(&sub, d);
        let origin = origin.into_iter().map(|o| keep[o]).collect();
        let h = initial_intervals(&x, d, &self.limits, eta)?;
        Ok((KnotState::new(x, h, d, origin), total - keep.len()))
    }

    /// Interior-point mode, at a commit batch: whether to continue by sweeps from here (see
    /// [`FLOOR_CHECK_BATCHES`]); if so, the plan is the swept copy with knot removal.
    fn reconsider_sweeps(&mut self, evals: &mut u64) -> bool {
        let eta = self.opts.plan.eta;
        let first = self.first_free_local().max(3);
        let st = self.state.as_ref().expect("a plan exists");
        let n = st.big_n();
        if first > n {
            return false;
        }
        let near = st.h[first..=n].iter().filter(|&&h| h < 1.01 * eta).count();
        if 2 * near < n + 1 - first {
            return false;
        }
        // From here the check costs a sweep of the free part: the next one comes later unless
        // this one switches.
        self.floor_check_gap = (2 * self.floor_check_gap).min(FLOOR_CHECK_MAX_BATCHES);
        let contour = self.contour_owned();
        let st = self.state.as_ref().expect("a plan exists");
        let mut with = st.clone();
        let out = sweep_to_fixpoint(
            &mut with,
            first,
            first,
            &self.limits,
            &self.opts.plan,
            borrow(&contour).as_ref(),
            evals,
        );
        // Near the floor a removal saves about one interval of about eta: too few removals
        // cannot make the switch pay, and the second sweep is skipped.
        if (out.removed as f64) * 2.0 * eta < SWEEP_SWITCH * with.duration() {
            return false;
        }
        let mut without = st.clone();
        let keep = PlanOptions {
            remove_knots: false,
            ..self.opts.plan.clone()
        };
        sweep_to_fixpoint(
            &mut without,
            first,
            first,
            &self.limits,
            &keep,
            borrow(&contour).as_ref(),
            evals,
        );
        if with.duration() < without.duration() * (1.0 - SWEEP_SWITCH) {
            self.record(out);
            self.state = Some(with);
            self.stats.at_floor = true;
            self.continue_by_sweeps();
            return true;
        }
        false
    }

    /// Interior-point mode, from here on: continued by sweeps, each commit batch polished
    /// jointly first ([`OnlinePlanner::joint_polish`]).
    fn continue_by_sweeps(&mut self) {
        self.opts.plan.method = Method::Sweep;
        self.joint_polish = self.joint_polish_allowed;
    }

    fn record(&mut self, out: crate::plan::SweepOutcome) {
        self.stats.sweeps += out.sweeps;
        self.stats.knots_removed += out.removed;
    }

    /// The contour of the tolerance over the retained points (a copy of the point window, so
    /// the state can be borrowed mutably beside it).
    fn contour_owned(&self) -> Option<OwnedContour> {
        self.opts.plan.tolerance.map(|tol| {
            // The window's pieces usually span few points, and the copy is made per push: no
            // search index. Where removals have merged a long stretch into few pieces (the
            // window then holds all its points, and every sample's search reads them all),
            // the index pays: the bounding spheres and the repeated segments.
            let (spheres, twins) = if self.points.len() / self.dim >= self.contour_index_points {
                (
                    segment_spheres(&self.points, self.dim),
                    segment_twins(&self.points, self.dim),
                )
            } else {
                (Vec::new(), Vec::new())
            };
            OwnedContour {
                tol,
                points: self.points.clone(),
                d: self.dim,
                speed: self.limits.speed_bound(),
                spheres,
                twins,
            }
        })
    }

    /// Extends the plan by the `k` new points at point index `old_len..` (local). Returns the
    /// local interval index from which the first sweep must start (or the sweep already done).
    fn extend(&mut self, old_len: usize, k: usize) -> Result<Extended> {
        let contour = self.contour_owned();
        let d = self.dim;
        let first_free = self.first_free_local(); // local
        let st = self.state.as_mut().expect("a plan exists");
        let n = st.big_n();
        // Continuation needs x_{N-1}, x_N free (pieces >= N-1 uncommitted) and a feasible
        // junction. Without a stretch it is taken as it is; with one (the motion was too fast
        // for the turn at the frozen junction), both it and stop-and-go are swept and the
        // sooner end wins. Stop-and-go always works.
        let first = first_free;
        if self.next_piece < n + self.base {
            let mut cont = st.clone();
            if let Some((start, stretched)) = Self::try_continue(
                &mut cont,
                &self.points,
                old_len,
                k,
                d,
                first_free,
                &self.limits,
                &mut self.lambda,
                self.opts.plan.eta,
            ) {
                // A piece a removal changed under the tolerance was checked against the curve
                // of its time; the continuation moves the pieces at the old end (their control
                // points and intervals), so they are checked again, and where one leaves the
                // tolerance the points are appended by stop-and-go instead (which keeps every
                // old piece).
                let c = borrow(&contour);
                let within = c
                    .as_ref()
                    .is_none_or(|c| guarded_pieces_within(&cont, first_free.saturating_sub(2), c));
                if within && !stretched {
                    *st = cont;
                    self.stats.continuations += 1;
                    return Ok(Extended { start, swept: None });
                }
                if within {
                    let mut evals = 0;
                    let out_c = sweep_to_fixpoint(
                        &mut cont,
                        first,
                        start,
                        &self.limits,
                        &self.opts.plan,
                        c.as_ref(),
                        &mut evals,
                    );
                    let mut stop = st.clone();
                    let s_start = Self::stop_and_go(
                        &mut stop,
                        &self.points,
                        old_len,
                        k,
                        d,
                        &self.limits,
                        self.opts.plan.eta,
                    )?;
                    let out_s = sweep_to_fixpoint(
                        &mut stop,
                        first,
                        s_start,
                        &self.limits,
                        &self.opts.plan,
                        c.as_ref(),
                        &mut evals,
                    );
                    self.stats.constraint_evaluations += evals;
                    if cont.duration() <= stop.duration() {
                        *st = cont;
                        self.stats.continuations += 1;
                        return Ok(Extended {
                            start,
                            swept: Some(out_c),
                        });
                    }
                    *st = stop;
                    self.stats.stop_and_go += 1;
                    return Ok(Extended {
                        start: s_start,
                        swept: Some(out_s),
                    });
                }
            }
        }
        // No continuation (or one that would leave a guarded piece outside the tolerance).
        self.stats.stop_and_go += 1;
        let start = Self::stop_and_go(
            st,
            &self.points,
            old_len,
            k,
            d,
            &self.limits,
            self.opts.plan.eta,
        )?;
        Ok(Extended { start, swept: None })
    }

    /// Barrier terms per interval (floor, velocity, acceleration per axis and sign).
    fn per_interval(&self) -> usize {
        match self.limits.norm {
            Norm::Axis => 2 * self.dim + 2,
            Norm::Euclidean => 3,
        }
    }

    /// The uniform stretch of every point received (nothing committed, the window holds them
    /// all), as the offline planner starts. With `fresh_margin`, the bounds' rounding margin is
    /// set as offline from this stretch (the first plan, and `finish`'s offline replan); else
    /// the margin in force is kept.
    fn uniform_state(&mut self, fresh_margin: bool) -> Result<KnotState> {
        let (d, eta) = (self.dim, self.opts.plan.eta);
        if fresh_margin {
            self.margin = self.first_margin(&self.points)?;
            self.limits = self.base_limits.scaled(1.0 - self.margin);
        }
        let (x, origin) = tripled_control_points(&self.points, d);
        let h = initial_intervals(&x, d, &self.limits, eta)?;
        Ok(KnotState::new(x, h, d, origin))
    }

    /// The bounds' rounding margin of a plan of `points` (the distinct points received, from
    /// `point_base` on) from their uniform stretch, as offline; its errors name those points.
    fn first_margin(&self, points: &[f64]) -> Result<f64> {
        let (d, eta) = (self.dim, self.opts.plan.eta);
        let (x, origin) = tripled_control_points(points, d);
        let h = initial_intervals(&x, d, &self.base_limits, eta)?;
        rounding_margin(&h, eta).map_err(|e| {
            // Rows counted among the distinct points received (repeats are dropped).
            let index: Vec<usize> = (0..points.len() / d).map(|r| self.point_base + r).collect();
            crate::plan::with_stretch_cause(e, &x, d, &self.base_limits, &origin, &index)
        })
    }

    /// The paper's sweeps on a whole plan (nothing frozen), as offline.
    fn sweep_whole(&self, st: &mut KnotState, evals: &mut u64) -> crate::plan::SweepOutcome {
        let contour = self.contour_owned();
        sweep_to_fixpoint(
            st,
            3,
            3,
            &self.limits,
            &self.opts.plan,
            borrow(&contour).as_ref(),
            evals,
        )
    }

    /// The weight the interior-point mode tracks for free intervals `free`: the barrier's gap
    /// [`ONLINE_GAP`] of their mean per interval.
    fn tracked_weight(&self, free: &[f64]) -> f64 {
        let mean = free.iter().sum::<f64>() / free.len() as f64;
        self.per_interval() as f64 / (ONLINE_GAP * mean.max(self.opts.plan.eta))
    }

    /// Interior-point mode, the first plan: the barrier method from the uniform stretch (as
    /// offline), stopped at the weight the pushes will track. The result is strictly inside every
    /// bound (a barrier iterate), which is what the warm start of the next push needs.
    fn first_plan_ip(&mut self, st: &mut KnotState, evals: &mut u64) {
        let eta = self.opts.plan.eta;
        let n = st.big_n();
        let bo = BarrierOptions {
            gap: 0.0,
            max_tau: self.tracked_weight(&st.h[3..=n]),
            centred_path: CENTRED,
            ..Default::default()
        };
        let frozen = vec![false; st.h.len()];
        let out = optimize_intervals(st, &self.limits, eta, &frozen, &bo);
        *evals += out.evaluations;
        self.stats.newton_steps += out.newton_steps;
        if !out.improved {
            // The uniform stretch sits on a bound; a uniform slack puts it strictly inside
            // (velocity ratios scale by 1 / (1 + s), acceleration ratios by 1 / (1 + s)^2).
            let n = st.big_n();
            for v in &mut st.h[3..=n] {
                *v *= 1.0 + START_SLACK;
            }
        }
    }

    /// Interior-point mode: appends `k` points at point index `old_len..` keeping the plan
    /// strictly inside every bound. Continuation (the last point's two extra copies give way to
    /// the new points; old intervals kept): only the constraints `k >= N - 1` change, and as the
    /// appended intervals grow they tend to the old values (the new velocity control point and
    /// the accelerations it enters vanish), so doubling the appended intervals makes them strictly
    /// feasible unless the old ones were on their bound. Else stop-and-go, with the appended
    /// intervals stretched by `1 + START_SLACK` (its new constraints scale with them alone).
    ///
    /// With `replace` (the thinning, [`OnlinePlanner::thins_out`]), the new point takes the
    /// place of the last one: that point's control point and its last interval go, as if the
    /// plan had stopped at the point before it. Only as a continuation that is not slow: where
    /// it would stop and go, the plan is left as it was and `Ok(false)` returned (the caller
    /// then appends the point). Otherwise returns `Ok(true)`.
    fn extend_ip(&mut self, old_len: usize, k: usize, replace: bool) -> Result<bool> {
        const STRICT: f64 = 1.0 - 1e-9;
        let d = self.dim;
        let eta = self.opts.plan.eta;
        let first_free = self.first_free_local();
        let st = self.state.as_mut().expect("a plan exists");
        let n = st.big_n() - usize::from(replace);
        if self.next_piece < n + self.base {
            // In place: the last point's two extra copies (and with `replace` the point) give
            // way to the new points (restored below if no candidate holds).
            let saved_x = st.x[(n - 1) * d..].to_vec();
            let saved_origin = st.origin[n - 1..].to_vec();
            let saved_h = st.h[n + 1..].to_vec();
            // With `replace`, what else a continuation changes, to restore the plan as it was
            // where it is slow (rather than a clone of the window per replacement): the
            // guarded flags from `n + 1` and the old intervals a zone may stretch (from 16
            // before the stop at most, never before the first free one).
            let zone_lo = n.saturating_sub(16).max(first_free).max(3).min(n + 1);
            let (saved_guarded, saved_zone) = if replace {
                (st.guarded[n + 1..].to_vec(), st.h[zone_lo..=n].to_vec())
            } else {
                (Vec::new(), Vec::new())
            };
            let restore = |st: &mut KnotState| {
                st.x.truncate((n - 1) * d);
                st.x.extend_from_slice(&saved_x);
                st.origin.truncate(n - 1);
                st.origin.extend_from_slice(&saved_origin);
                st.h.truncate(n + 1);
                st.h.extend_from_slice(&saved_h);
            };
            st.x.truncate((n - 1) * d);
            st.origin.truncate(n - 1);
            for r in old_len..old_len + k {
                st.x.extend_from_slice(&self.points[r * d..(r + 1) * d]);
                st.origin.push(r);
            }
            let last = old_len + k - 1;
            for _ in 0..2 {
                st.x.extend_from_slice(&self.points[last * d..(last + 1) * d]);
                st.origin.push(last);
            }
            let n_new = n + k;
            // From the interval before the stop's (the last ones are long: they stop).
            // With `replace`, the new last interval starts as the stop's last one (the new point
            // takes the old one's place in the stop).
            let seed = if replace {
                saved_h[0].max(eta)
            } else {
                st.h[n.saturating_sub(3).max(3)].max(eta)
            };
            st.h.truncate(n + 1);
            st.h.extend(std::iter::repeat_n(1.0, k));
            st.h.extend([0.0; 3]);
            // The running uniform stretch, as the sweep mode keeps it (for a switch to it):
            // the new constraints from unit intervals.
            let kept = [st.h[n - 2], st.h[n - 1], st.h[n]];
            st.h[n - 2..=n].fill(1.0);
            let (rv, ra) = ratios_between(&st.x, &st.h, d, &self.limits, n - 1, n_new);
            self.lambda = self.lambda.max(rv.max(ra.sqrt())).max(eta);
            st.h[n - 2..=n].copy_from_slice(&kept);
            st.h[n + 1..=n_new].fill(seed);
            let limits = &self.limits;
            let mut work = vec![0.0; 4 * d];
            let mut strict = |x: &[f64], h: &[f64], lo: usize| {
                ratios_below(
                    x,
                    h,
                    d,
                    limits,
                    (lo.max(1), n_new),
                    STRICT,
                    false,
                    &mut work,
                )
            };
            // Candidates: the appended intervals alone, doubled; or the last `back` old intervals
            // and the appended ones stretched together (a turn at the old stop needs the motion
            // slow on both sides of it). The least added time wins: `(added, zone start, the
            // zone's intervals)`.
            let mut best: Option<(f64, usize, Vec<f64>)> = None;
            let mut s = seed;
            let doublings = if replace {
                REPLACE_DOUBLINGS
            } else {
                STRICT_DOUBLINGS
            };
            for _ in 0..doublings {
                st.h[n + 1..=n_new].fill(s);
                if strict(&st.x, &st.h, n - 1) {
                    best = Some(((s - seed) * k as f64, n + 1, st.h[n + 1..=n_new].to_vec()));
                    break;
                }
                s *= 2.0;
            }
            st.h[n + 1..=n_new].fill(seed);
            if replace {
                // The new point lies a little farther than the one it replaces: the stop's last
                // `w` intervals grown by 2% steps (a doubling costs far more than it needs; on
                // the CAM streams, online / offline 1.13 -> 1.00 at 10,000 points and 1.65 -> 0.98
                // at 30,000 with them).
                for w in 1..=3usize {
                    let zs = (n_new + 1 - w).max(first_free).max(3);
                    let base = st.h[zs..=n_new].to_vec();
                    // From the factor the end's ratios ask for (scaling the intervals a
                    // constraint reads by c divides a velocity ratio by c, an acceleration
                    // ratio by c^2), then in 2% steps.
                    let (rv, ra) =
                        ratios_between(&st.x, &st.h, d, limits, zs.saturating_sub(2).max(1), n_new);
                    let mut c = rv.max(ra.sqrt()).max(1.0);
                    for _ in 0..REPLACE_STEPS {
                        for (v, b) in st.h[zs..=n_new].iter_mut().zip(&base) {
                            *v = b * c;
                        }
                        let added = (c - 1.0) * base.iter().sum::<f64>();
                        if best.as_ref().is_some_and(|(b, _, _)| added >= *b) {
                            break;
                        }
                        if strict(&st.x, &st.h, zs.saturating_sub(2)) {
                            best = Some((added, zs, st.h[zs..=n_new].to_vec()));
                            break;
                        }
                        c *= 1.02;
                    }
                    st.h[zs..=n_new].copy_from_slice(&base);
                }
            }
            if best
                .as_ref()
                .is_none_or(|(added, _, _)| *added > seed * k as f64)
            {
                // Each zone scaled by a factor ramping from 1 at its start to `f` at the stop
                // (a gradual slow-down: a step in the factor makes its own steep acceleration),
                // or raised to at least `f * seed` (short intervals next to the stop make the
                // turn's acceleration steep).
                let zones = [2usize, 4, 8, 16];
                for (back, raise) in zones.iter().flat_map(|&b| [(b, false), (b, true)]) {
                    let zs = n.saturating_sub(back).max(first_free).max(3);
                    if zs > n {
                        continue;
                    }
                    let base = st.h[zs..=n_new].to_vec();
                    let width = (n + 1 - zs) as f64;
                    let mut f = 1.25f64;
                    for _ in 0..48 {
                        for (j, (v, b)) in st.h[zs..=n_new].iter_mut().zip(&base).enumerate() {
                            let ramp = 1.0 + (f - 1.0) * ((j + 1) as f64 / width).min(1.0);
                            *v = if raise { b.max(f * seed) } else { *b * ramp };
                        }
                        let added: f64 = (zs..=n_new).map(|i| st.h[i] - base[i - zs]).sum::<f64>();
                        if best.as_ref().is_some_and(|(b, _, _)| added >= *b) {
                            break;
                        }
                        if strict(&st.x, &st.h, zs.saturating_sub(2)) {
                            best = Some((added, zs, st.h[zs..=n_new].to_vec()));
                            break;
                        }
                        f *= 1.25;
                    }
                    st.h[zs..=n_new].copy_from_slice(&base);
                }
            }
            if let Some((added, zs, zone)) = best {
                // A continuation that must slow down for hundreds of times the new intervals
                // (the old intervals next to the stop are committed, so that only the new ones
                // can take the turn) can cost far more than stopping at the old end: where it
                // adds more than twice what stop-and-go adds, stop there instead.
                let stop = if added > SLOW_CONTINUATION * seed * k as f64 {
                    let mut stop = st.clone();
                    restore(&mut stop);
                    let before = stop.duration();
                    Self::stop_and_go_ip(&mut stop, &self.points, old_len, k, &self.limits, eta)
                        .ok()
                        .map(|_| {
                            let stop_added = stop.duration() - before;
                            (stop, stop_added, before)
                        })
                } else {
                    None
                };
                st.h[zs..=n_new].copy_from_slice(&zone);
                st.guarded.truncate(n + 1);
                st.guarded.extend(std::iter::repeat_n(false, k + 3));
                if let Some((stop, stop_added, before)) = stop {
                    if st.duration() - before > 2.0 * stop_added {
                        if replace {
                            restore(st);
                            st.h[zone_lo..=n].copy_from_slice(&saved_zone);
                            st.guarded.truncate(n + 1);
                            st.guarded.extend_from_slice(&saved_guarded);
                            return Ok(false);
                        }
                        *st = stop;
                        self.stats.stop_and_go += 1;
                        return Ok(true);
                    }
                }
                self.stats.continuations += 1;
                self.stats.thinned += usize::from(replace);
                return Ok(true);
            }
            // No candidate: the old plan back, for stop-and-go.
            restore(st);
            if replace {
                return Ok(false);
            }
        } else if replace {
            return Ok(false);
        }
        self.stats.stop_and_go += 1;
        Self::stop_and_go_ip(st, &self.points, old_len, k, &self.limits, eta).map(|()| true)
    }

    /// Whether at least half the free intervals are below `floor` times `eta`.
    fn at_floor(&self, floor: f64) -> bool {
        let eta = self.opts.plan.eta;
        let st = self.state.as_ref().expect("a plan exists");
        let first = self.first_free_local().max(3);
        let n = st.big_n();
        if first > n {
            return false;
        }
        let near = st.h[first..=n].iter().filter(|&&h| h < floor * eta).count();
        2 * near >= n + 1 - first
    }

    /// Interior-point mode: whether the pushes thin a stream whose points are dense against the
    /// floor (the plan's [`crate::plan::decimates`]: the option, knot removal, no tolerance).
    fn decimating(&self) -> bool {
        self.opts.plan.method == Method::InteriorPoint
            && crate::plan::decimates(&self.opts.plan, None)
            && self.opts.plan.tolerance.is_none()
    }

    /// Whether the new point `fresh` takes the place of the plan's last point (see
    /// [`OnlinePlanner::adjust_thinning`]): it comes at most `thin` points after the point
    /// before the last and within [`THIN_MAX`] `eta` of travel at the speed bound of it, and
    /// the last point is well inside the free part.
    fn thins_out(&mut self, fresh: &[f64]) -> bool {
        if self.thin <= 1 || !self.decimating() {
            return false;
        }
        let Some(st) = self.state.as_ref() else {
            return false;
        };
        let (d, n) = (self.dim, st.big_n());
        // The last point is x_{N-2} (tripled); the one before it x_{N-3}, not the tripled start.
        if n < 7 || self.next_piece + REPLACE_MIN_FREE > n + self.base {
            return false;
        }
        // `fresh` is the last point received.
        if self.points.len() / d - 1 - st.origin[n - 3] > self.thin {
            return false;
        }
        let before = &st.x[(n - 3) * d..(n - 2) * d];
        within_travel(
            &self.limits,
            THIN_MAX * self.opts.plan.eta,
            before,
            fresh,
            &mut self.work[..d],
        )
    }

    /// Interior-point mode with floor decimation, at a commit batch: the thinning of the points
    /// still to come.
    ///
    /// At the floor (dense points, intervals at the reaction time `eta`) the speed is the
    /// points' spacing over `eta`: only fewer points make the motion faster, and the barrier
    /// cannot remove them (offline, [`crate::removal::decimate_floor_runs`] thins such runs by
    /// a stride between barrier rounds). Online, where at least half of the (at most [`THIN_REGION`])
    /// free intervals before the tail block and the stop's ramp ([`THIN_RAMP`]) are within
    /// [`THIN_FLOOR`] of `eta`, the stride
    /// `thin` within which a new point takes the place of the last one
    /// ([`OnlinePlanner::thins_out`]) becomes `floor(thin g)`, at least `thin + 1`, where `g`
    /// is the speed-up the bounds leave those intervals, `min(1 / r_v, 1 / sqrt(r_a))` (median
    /// over their constraints, at most [`THIN_MAX_STEP`]; not where it is below
    /// [`THIN_MIN_GAIN`]). Where none are at the floor and their median is above
    /// [`THIN_RELAX`] `eta`, it halves. It is reconsidered once the intervals it looks at all
    /// came after its last change.
    fn adjust_thinning(&mut self) {
        let eta = self.opts.plan.eta;
        let st = self.state.as_ref().expect("a plan exists");
        let first = self.first_free_local().max(3);
        let n = st.big_n();
        if n < first + 3 + 2 * THIN_MIN_REGION {
            return;
        }
        // Before the stop: the tail block's intervals and the provisional stop's ramp (the
        // last intervals up to THIN_RAMP times the time to stop from the speed bound), or the
        // last half of a short free part.
        let ramp = THIN_RAMP * stop_time(&self.limits);
        let max_back = (n - 3 - first) / 2;
        let mut back = 0;
        let mut t: f64 = st.h[n - 2..=n].iter().sum();
        while back < max_back && (back < TRACK_WINDOW || t < ramp) {
            back += 1;
            t += st.h[n - 2 - back];
        }
        let hi = n - 3 - back;
        let first = first.max(hi.saturating_sub(THIN_REGION));
        if first + THIN_MIN_REGION > hi || first + self.base < self.thin_from {
            return;
        }
        let region = &st.h[first..=hi];
        let near = region.iter().filter(|&&h| h < THIN_FLOOR * eta).count();
        if 2 * near >= region.len() {
            let gain = floor_speedup(st, &self.limits, first, hi, THIN_MAX_STEP);
            if gain >= THIN_MIN_GAIN {
                self.thin = ((self.thin as f64 * gain) as usize).max(self.thin + 1);
                self.thin_from = n + self.base;
            }
        } else if near == 0 && self.thin > 1 {
            let mut hs = region.to_vec();
            hs.sort_by(f64::total_cmp);
            if hs[hs.len() / 2] > THIN_RELAX * eta {
                self.thin /= 2;
                self.thin_from = n + self.base;
            }
        }
    }

    /// Interior-point mode's stop-and-go: [`OnlinePlanner::stop_and_go`], the new intervals
    /// then stretched by `1 + START_SLACK` (strictly inside every bound, for the barrier).
    fn stop_and_go_ip(
        st: &mut KnotState,
        points: &[f64],
        old_len: usize,
        k: usize,
        limits: &Limits,
        eta: f64,
    ) -> Result<()> {
        let n = st.big_n();
        Self::stop_and_go(st, points, old_len, k, st.d, limits, eta)?;
        let n_new = st.big_n();
        for v in &mut st.h[n + 1..=n_new] {
            *v *= 1.0 + START_SLACK;
        }
        Ok(())
    }

    /// Interior-point mode: at most `steps` Newton steps of the barrier at the tracked weight on
    /// the last [`TRACK_WINDOW`] free intervals (`steps + older` where nothing else is free),
    /// and, where more of the plan is free, at most `older` on a block of as many older free
    /// intervals that moves back by 3/4 of a block per push
    /// (cycling through the free part). The weight puts the barrier's gap at [`ONLINE_GAP`] of the free
    /// intervals' mean (one weight for all: a weight falling towards the stop was tried and
    /// measured worse, 1.10-1.39 against 1.04-1.11 of the offline duration, as it led the
    /// nonconvex problem to slower optima).
    fn track(&mut self, steps: usize, older: usize, evals: &mut u64) {
        let st = self.state.as_ref().expect("a plan exists");
        // Intervals within two of a guarded piece (a removal under a contour tolerance) stay as
        // they are: the piece's contour error depends on them (as offline).
        let guard = st.guarded.iter().rposition(|&g| g).map_or(0, |s| s + 3);
        let first = self.first_free_local().max(3).max(guard);
        let n = st.big_n();
        if first > n {
            return;
        }
        let tau = self.tracked_weight(&st.h[first..=n]);
        let tail = first.max(n.saturating_sub(TRACK_WINDOW));
        let tail_step = (tau, crate::optimize::TRACK_PROXIMAL);
        // Where the tail block is all that is free, it also takes the older block's steps (the
        // same work per push). Measured over 300 random streams (random bounds per axis, eta
        // 1e-4 to 5e-3, 20-500 points, 2-7 dimensions): median 1.0040 -> 1.0021 and 90th
        // percentile 1.0104 -> 1.0044 of the offline duration, and a 33-point 7-D stream of the
        // randomised campaign 1.097 -> 1.0005; 360 streams median 1.0038 -> 1.0024.
        let tail_steps = if tail > first {
            steps
        } else {
            steps.saturating_add(older.max(TRACK_STEPS_TAIL_ALONE))
        };
        self.track_block(tail, n, tail_step, tail_steps, evals);
        if tail > first {
            let mut lo = self.track_cursor.saturating_sub(self.base);
            if lo < first || lo >= tail {
                lo = tail.saturating_sub(TRACK_WINDOW).max(first);
            }
            let older_step = (tau, crate::optimize::TRACK_PROXIMAL_OLDER);
            self.track_block(lo, (lo + TRACK_WINDOW).min(tail), older_step, older, evals);
            // The next block lies one block further back, or again just before the tail.
            self.track_cursor = lo.saturating_sub(TRACK_WINDOW * 3 / 4).max(1) + self.base;
            if lo == first {
                self.track_cursor = 0;
            }
        }
    }

    /// The free part's first local interval (past any guarded piece's), the last interval and
    /// the tracked weight, where more than a tail block's worth (with context) is free: the
    /// blocks of the commit front and the whole window lie between them.
    fn free_before_tail(&self) -> Option<(usize, usize, f64)> {
        let st = self.state.as_ref().expect("a plan exists");
        let guard = st.guarded.iter().rposition(|&g| g).map_or(0, |s| s + 3);
        let first = self.first_free_local().max(3).max(guard);
        let n = st.big_n();
        if first + TRACK_WINDOW + 4 > n {
            return None;
        }
        Some((first, n, self.tracked_weight(&st.h[first..=n])))
    }

    /// Interior-point mode, at a commit batch: [`COMMIT_FRONT_STEPS`] Newton steps at the
    /// tracked weight on the [`COMMIT_FRONT_WINDOW`] free intervals next to the committed part
    /// (those the commit freezes first), a wider block than the older blocks' (see
    /// [`COMMIT_FRONT_STEPS`] for what it measured).
    fn track_commit_front(&mut self, evals: &mut u64) {
        let Some((first, n, tau)) = self.free_before_tail() else {
            return;
        };
        let hi = (first + COMMIT_FRONT_WINDOW).min(n - TRACK_WINDOW);
        let step = (tau, crate::optimize::TRACK_PROXIMAL_OLDER);
        self.track_block(first, hi, step, self.front_steps, evals);
    }

    /// Interior-point mode: whether this push takes the step before the tail block of
    /// [`PRE_TAIL_EVERY`] (counts the pushes with a free part of [`PRE_TAIL_MIN_FREE`]).
    fn pre_tail_due(&mut self) -> bool {
        let n = self.state.as_ref().map_or(0, |st| st.big_n());
        if n.saturating_sub(self.first_free_local()) < PRE_TAIL_MIN_FREE {
            return false;
        }
        self.since_pre_tail += 1;
        if self.since_pre_tail < PRE_TAIL_EVERY {
            return false;
        }
        self.since_pre_tail = 0;
        true
    }

    /// Interior-point mode, on the [`AFTER_COLD_PUSHES`] pushes after the cold solve (where its
    /// stop lay) and every [`PRE_TAIL_EVERY`] pushes on long windows: [`AFTER_COLD_STEPS`]
    /// Newton steps at the tracked weight on the [`AFTER_COLD_WINDOW`] free intervals before
    /// the tail block.
    fn track_before_tail(&mut self, evals: &mut u64) {
        let Some((first, n, tau)) = self.free_before_tail() else {
            return;
        };
        let hi = n - TRACK_WINDOW;
        let lo = hi.saturating_sub(AFTER_COLD_WINDOW).max(first);
        let step = (tau, crate::optimize::TRACK_PROXIMAL_OLDER);
        self.track_block(lo, hi, step, AFTER_COLD_STEPS, evals);
    }

    /// Interior-point mode, every [`WHOLE_WINDOW_EVERY`] pushes that commit nothing:
    /// [`WHOLE_WINDOW_STEPS`] Newton steps at the tracked weight on a block of half of the free
    /// intervals before the tail block's (at most [`WHOLE_WINDOW_BLOCK`]), the blocks taken in
    /// turn from the committed part to the tail block. The tail and older blocks of
    /// [`OnlinePlanner::track`] move the intervals only within 24 of each other, so a deviation
    /// of the window's shape (a slow-down hundreds of intervals long, where the iterate runs
    /// faster than the optimum before it) stays until it is committed; steps over half the
    /// window move it (see [`WHOLE_WINDOW_STEPS`]).
    fn track_whole_window(&mut self, evals: &mut u64) {
        let Some((first, n, tau)) = self.free_before_tail() else {
            return;
        };
        // Blocks of half the free part (at most WHOLE_WINDOW_BLOCK), each a quarter of the
        // free part or half a block after the last, in turn from the committed part to the
        // tail block's: front, middle, back where the free part is within two blocks.
        let free = n - TRACK_WINDOW - first;
        let block = (free / 2).min(WHOLE_WINDOW_BLOCK);
        let stride = block / 2;
        let positions = (free - block).div_ceil(stride) + 1;
        let lo = (first + (self.whole_position % positions) * stride).min(first + free - block);
        self.whole_position = (self.whole_position + 1) % positions;
        let hi = lo + block;
        let step = (tau, crate::optimize::TRACK_PROXIMAL_OLDER);
        self.track_block(lo, hi, step, self.whole_steps, evals);
    }

    /// Newton steps on the free intervals `lo..=hi` (local) of the window, on a copy of that
    /// stretch with the context every constraint touching them reads (`x_{lo-4}..x_{hi+2}`,
    /// `h_{lo-4}..h_{hi+5}`).
    /// `(tau, proximal)`: the weight and the proximal weight of the steps.
    fn track_block(
        &mut self,
        lo: usize,
        hi: usize,
        weights: (f64, f64),
        steps: usize,
        evals: &mut u64,
    ) {
        let eta = self.opts.plan.eta;
        let st = self.state.as_mut().expect("a plan exists");
        let n = st.big_n();
        let o = lo.saturating_sub(4);
        let end = (hi + 2).min(n);
        let d = st.d;
        let out = track_intervals(
            &st.x[o * d..(end + 1) * d],
            &mut st.h[o..end + 4],
            d,
            &self.limits,
            eta,
            (lo - o, hi - o),
            weights,
            steps,
            &mut self.last_delta[usize::from(hi < n)],
            &mut self.track_work,
        );
        *evals += out.evaluations;
        self.stats.newton_steps += out.newton_steps;
        if !out.strict {
            self.stats.tracking_skipped += 1;
        }
    }

    /// Sweep mode, at `finish`: with nothing committed, the offline plan of every point received
    /// by the method the planner was made with (the paper's sweeps from the uniform stretch, or,
    /// after a switch to sweeps, the interior-point method, as `plan`) where that is shorter
    /// than the streamed window. The sweeps are local: from the streamed window (each push swept
    /// on from the last fixpoint) they can stop far from `plan`'s (a 300-point 1-axis cosine
    /// streamed 2.30 times as long), while a stream that switched to sweeps often ends shorter
    /// than `plan` (random walks with removal: median 0.93 of it), which stays. If the uniform
    /// stretch of all the points is too long for double precision (the pushes' plans were
    /// not), the streamed window stays too.
    fn finish_sweep(&mut self) {
        if !(self.next_piece == 3 && self.base == 0) {
            return;
        }
        let streamed = self
            .state
            .as_ref()
            .map_or(f64::INFINITY, KnotState::duration);
        let (margin, limits) = (self.margin, self.limits.clone());
        let Ok(st) = self.uniform_state(true) else {
            (self.margin, self.limits) = (margin, limits);
            return;
        };
        let mut evals = 0;
        let (best, (sweeps, removed, newton)) =
            self.plan_offline(st, self.requested_method, &mut evals);
        self.stats.constraint_evaluations += evals;
        self.stats.sweeps += sweeps;
        self.stats.newton_steps += newton;
        if best.duration() < streamed {
            self.stats.knots_removed += removed;
            self.state = Some(best);
        } else {
            (self.margin, self.limits) = (margin, limits);
        }
    }

    /// `plan`'s `method` from `st`, the uniform stretch of every point received: the plan and
    /// its sweeps, knots removed and Newton steps.
    fn plan_offline(
        &self,
        st: KnotState,
        method: Method,
        evals: &mut u64,
    ) -> (KnotState, (usize, usize, usize)) {
        if method == Method::InteriorPoint {
            let contour = self.contour_owned();
            let opts = PlanOptions {
                method,
                ..self.opts.plan.clone()
            };
            let (best, out) = interior_point(
                st,
                &self.limits,
                &opts,
                borrow(&contour).as_ref(),
                evals,
                None,
            );
            (best, (out.sweeps, out.removed, out.newton_steps))
        } else {
            let mut st = st;
            let out = self.sweep_whole(&mut st, evals);
            (st, (out.sweeps, out.removed, 0))
        }
    }

    /// Interior-point mode, at `finish`: with nothing committed, the offline plan of every point
    /// received (so that pushing a path whole and finishing it is [`crate::plan()`]); otherwise the
    /// free part by the barrier to the offline gap from the tracked iterate, then polishing
    /// sweeps (bounds to equality; knot removal as offline).
    fn finish_ip(&mut self) -> Result<()> {
        let eta = self.opts.plan.eta;
        let mut evals = 0;
        // With nothing committed, the offline plan of everything received (as `plan`), unless
        // its uniform stretch is too long for double precision where the pushes' plan was not
        // (their reach counts the tracked plan's end): then the free part is solved as below.
        let offline = if self.next_piece == 3 && self.base == 0 {
            self.uniform_state(true).ok()
        } else {
            None
        };
        if let Some(st) = offline {
            let (best, (sweeps, removed, newton)) =
                self.plan_offline(st, Method::InteriorPoint, &mut evals);
            self.stats.newton_steps += newton;
            self.stats.sweeps += sweeps;
            self.stats.knots_removed += removed;
            self.state = Some(best);
        } else {
            let first = self.first_free_local();
            let contour = self.contour_owned();
            let st = self.state.as_mut().expect("a plan exists");
            let mut frozen: Vec<bool> = (0..st.h.len()).map(|i| i < first).collect();
            for (s, &g) in st.guarded.iter().enumerate() {
                if g {
                    for f in frozen.iter_mut().take(s + 3).skip(s.saturating_sub(2)) {
                        *f = true;
                    }
                }
            }
            let bo = BarrierOptions {
                start_slack: 0.0,
                centred_path: CENTRED,
                ..Default::default()
            };
            let out = optimize_intervals(st, &self.limits, eta, &frozen, &bo);
            evals += out.evaluations;
            self.stats.newton_steps += out.newton_steps;
            let polish = PlanOptions {
                bracket: Bracket::Illinois,
                ..self.opts.plan.clone()
            };
            let sw = sweep_to_fixpoint(
                st,
                first,
                first,
                &self.limits,
                &polish,
                borrow(&contour).as_ref(),
                &mut evals,
            );
            self.record(sw);
        }
        self.stats.constraint_evaluations += evals;
        Ok(())
    }

    /// Continuation: replace the two extra copies of the last point by the new points (tripled
    /// at the end), append intervals, stretch the junction until every changed constraint holds.
    #[allow(clippy::too_many_arguments)]
    fn try_continue(
        st: &mut KnotState,
        points: &[f64],
        old_len: usize,
        k: usize,
        d: usize,
        first_free: usize,
        limits: &Limits,
        lambda: &mut f64,
        eta: f64,
    ) -> Option<(usize, bool)> {
        let n = st.big_n();
        let mut x = st.x[..(n - 1) * d].to_vec();
        let mut origin = st.origin[..n - 1].to_vec();
        for r in old_len..old_len + k {
            x.extend_from_slice(&points[r * d..(r + 1) * d]);
            origin.push(r);
        }
        let last = old_len + k - 1;
        for _ in 0..2 {
            x.extend_from_slice(&points[last * d..(last + 1) * d]);
            origin.push(last);
        }
        let n_new = n + k;
        let mut base_h = st.h[..=n].to_vec();
        let seed = st.h[n].max(st.h[n - 1]);
        base_h.extend(std::iter::repeat_n(seed, k));
        base_h.extend([0.0; 3]);
        let mut guarded = st.guarded[..=n].to_vec();
        guarded.extend(std::iter::repeat_n(false, k + 3));
        // The uniform stretch the new constraints need (as the offline start computes it, from
        // unit intervals): the running lambda is the largest so far.
        let mut unit = base_h.clone();
        for v in &mut unit[n - 2..=n_new] {
            *v = 1.0;
        }
        let (rv, ra) = ratios_between(&x, &unit, d, limits, n - 1, n_new);
        *lambda = lambda.max(rv.max(ra.sqrt())).max(eta);
        // First choice, as the offline sweep sees it: the intervals next to the old stop (which
        // were shrunk against a rest there) and the new ones start over at lambda; where the
        // junction forbids it, start over from further back.
        for back in [4usize, 8, 16, 32, usize::MAX] {
            let zs = n.saturating_sub(back).max(first_free);
            if zs > n + 1 {
                break;
            }
            // The running lambda, else the one this zone alone needs (its inner constraints,
            // from unit intervals): a smaller one eases the junction with the part left of it.
            let mut h = base_h.clone();
            for v in &mut h[zs..=n_new] {
                *v = 1.0;
            }
            let (rv, ra) = ratios_between(&x, &h, d, limits, (zs + 1).max(2), n_new);
            let local = rv.max(ra.sqrt()).max(eta);
            // (Each with a few ulps of growth: uniform scaling hits the bound to rounding.)
            for mu in [*lambda, local]
                .into_iter()
                .flat_map(|m| (0..4).map(move |r| m * (1.0 + 4.0 * f64::EPSILON).powi(r)))
            {
                for v in &mut h[zs..=n_new] {
                    *v = mu;
                }
                if constraints_hold(&x, &h, d, limits, zs.saturating_sub(3).max(1), n_new) {
                    st.x = x;
                    st.h = h;
                    st.origin = origin;
                    st.guarded = guarded;
                    return Some((
                        zs.min(n - 2).saturating_sub(SWEEP_REACH).max(first_free),
                        false,
                    ));
                }
            }
            if zs == first_free {
                break;
            }
        }
        // Constraints changed: x^(1)_k and x^(2)_k for k >= N - 1 (and those the stretch
        // touches). Stretch intervals zs..=n_new by a growing factor.
        for zone in [3usize, 6, 10, 20, 40] {
            let zs = n.saturating_sub(zone).max(first_free);
            if zs > n + 1 {
                continue;
            }
            let mut h = base_h.clone();
            let mut factor = 1.0f64;
            for _ in 0..STRETCH_STEPS {
                for i in zs..=n_new {
                    h[i] = base_h[i].max(seed * factor);
                }
                if constraints_hold(&x, &h, d, limits, zs.saturating_sub(3).max(1), n_new) {
                    st.x = x;
                    st.h = h;
                    st.origin = origin;
                    st.guarded = guarded;
                    return Some((
                        zs.min(n - 2).saturating_sub(SWEEP_REACH).max(first_free),
                        factor > 1.0,
                    ));
                }
                factor *= 1.5;
            }
        }
        None
    }

    /// Stop-and-go: keep the last point tripled (rest there) and append the new points with
    /// intervals stretched uniformly until every new constraint holds.
    fn stop_and_go(
        st: &mut KnotState,
        points: &[f64],
        old_len: usize,
        k: usize,
        d: usize,
        limits: &Limits,
        eta: f64,
    ) -> Result<usize> {
        let n = st.big_n();
        for r in old_len..old_len + k {
            st.x.extend_from_slice(&points[r * d..(r + 1) * d]);
            st.origin.push(r);
        }
        let last = old_len + k - 1;
        for _ in 0..2 {
            st.x.extend_from_slice(&points[last * d..(last + 1) * d]);
            st.origin.push(last);
        }
        let n_new = n + k + 2;
        st.h.truncate(n + 1);
        st.h.extend(std::iter::repeat_n(1.0, k + 2));
        st.h.extend([0.0; 3]);
        st.guarded.truncate(n + 1);
        st.guarded.extend(std::iter::repeat_n(false, k + 5));
        // Uniform stretch of the new intervals, as the offline start (velocity ~ 1/lambda,
        // acceleration ~ 1/lambda^2), then grow until feasible.
        let (rv, ra) = ratios_between(&st.x, &st.h, d, limits, n + 1, n_new);
        // At least eta, like every interval (a tiny appended segment would otherwise get
        // intervals whose absolute knots round by more than the bounds' margin).
        let mut lambda = rv.max(ra.sqrt()).max(eta);
        for _ in 0..64 {
            for i in n + 1..=n_new {
                st.h[i] = lambda;
            }
            if constraints_hold(&st.x, &st.h, d, limits, n + 1, n_new) {
                return Ok(n + 1 - SWEEP_REACH.min(n + 1));
            }
            lambda *= 1.0 + 4.0 * f64::EPSILON;
        }
        Err(KnotshiftError::parameter(
            "points",
            "(scale)",
            "no finite stretch makes the appended motion feasible; rescale the path or the bounds",
        ))
    }

    /// Commits pieces from `next_piece` on while `keep(t_end_of_piece, t_start_of_piece)`.
    fn commit_while(&mut self, keep: impl Fn(f64, f64) -> bool) -> Vec<Segment> {
        let Some(st) = self.state.as_ref() else {
            return Vec::new();
        };
        let n = st.big_n() + self.base;
        let a = self.next_piece;
        let mut b = a;
        let mut t0 = self.knot_time(a);
        let start = t0;
        while b <= n {
            let t1 = knot_after(t0, st.h[b - self.base], self.opts.plan.eta);
            if !keep(t1, t0) {
                break;
            }
            t0 = t1;
            b += 1;
        }
        if b == a {
            return Vec::new();
        }
        let d = self.dim;
        let la = a - self.base;
        let lb = b - 1 - self.base;
        let control_points = st.x[(la - 3) * d..(lb + 1) * d].to_vec();
        // t_{a-3}..t_{b+3}, summed forward from the window's time base like every other time.
        let mut tk = self.knot_time(a - 3);
        let mut knots = Vec::with_capacity(lb - la + 8);
        knots.push(tk);
        for i in la - 3..lb + 4 {
            tk = knot_after(tk, st.h[i], self.opts.plan.eta);
            knots.push(tk);
        }
        // The span's ends as the segment states them (the sums differ by rounding from where
        // they start), so that its spline's domain is exactly [t_start, t_end].
        knots[3] = start;
        knots[lb - la + 4] = t0;
        let seg = Segment {
            first_piece: a,
            t_start: start,
            t_end: t0,
            knots,
            control_points,
            dim: d,
        };
        self.next_piece = b;
        self.stats.segments += 1;
        self.drain();
        vec![seg]
    }

    /// Moves what no free computation needs any more out of the window.
    fn drain(&mut self) {
        let keep_from = self.next_piece.saturating_sub(CONTEXT);
        if keep_from < self.base + DRAIN_CHUNK {
            return;
        }
        let cut = keep_from - self.base;
        let d = self.dim;
        let st = self.state.as_mut().expect("a plan exists");
        if self.opts.keep_history {
            self.history_x.extend_from_slice(&st.x[..cut * d]);
            self.history_h.extend_from_slice(&st.h[..cut]);
        }
        for &v in &st.h[..cut] {
            self.time_base = knot_after(self.time_base, v, self.opts.plan.eta);
        }
        st.x.drain(..cut * d);
        st.h.drain(..cut);
        st.guarded.drain(..cut);
        st.origin.drain(..cut);
        self.base += cut;
        // Points no control point (and no polyline window) refers to any more.
        let pcut = st.origin[0].saturating_sub(1);
        if pcut > DRAIN_CHUNK {
            self.points.drain(..pcut * d);
            self.point_base += pcut;
            for o in &mut st.origin {
                *o -= pcut;
            }
        }
    }

    /// Commits everything the machine may need before `t + lead` (the stopping tail too, if the
    /// plan ends before that). Returns the segments committed.
    pub fn advance(&mut self, t: f64) -> Result<Vec<Segment>> {
        if !t.is_finite() {
            return Err(KnotshiftError::parameter(
                "t",
                format!("{t:?}"),
                "must be a finite time in seconds",
            ));
        }
        let until = t + self.opts.lead;
        Ok(self.commit_while(|_, t_start| t_start < until))
    }

    /// The path is complete: commits the rest (ending at rest at the last point).
    pub fn finish(&mut self) -> Result<Vec<Segment>> {
        self.check_open("finish")?;
        if self.state.is_none() {
            let m = self.points.len() / self.dim;
            return Err(KnotshiftError::shape(
                "points",
                format!(
                    "{m} distinct point{} received; at least 2 are needed to finish a path",
                    if m == 1 { "" } else { "s" }
                ),
            ));
        }
        if self.opts.plan.method == Method::InteriorPoint {
            self.finish_ip()?;
        } else {
            self.finish_sweep();
        }
        let segs = self.commit_while(|_, _| true);
        self.finished = true;
        Ok(segs)
    }

    /// Interval `h_g` (global index), from the history or the window.
    fn h_global(&self, g: usize) -> f64 {
        if g < self.base {
            self.history_h[g]
        } else {
            self.state.as_ref().expect("a plan exists").h[g - self.base]
        }
    }

    /// First global piece whose data is still held (0 history dropped: the window's).
    fn first_sampled_piece(&self) -> usize {
        if self.opts.keep_history || self.base == 0 {
            3
        } else {
            self.base + CONTEXT / 2
        }
    }

    /// Samples the committed motion at time `t` without allocating: position, velocity and
    /// acceleration into `out` (`3 d` entries: position, then velocity, then acceleration).
    /// Times are those of the committed pieces that are held (all of them with the history);
    /// the cursor makes a monotone sequence of calls O(1) each.
    pub fn sample_into(&mut self, t: f64, out: &mut [f64]) -> Result<()> {
        let d = self.dim;
        let first = self.first_sampled_piece();
        if self.state.is_none() || self.next_piece <= first {
            return Err(KnotshiftError::Domain {
                index: 0,
                value: t,
                rule: "nothing is committed yet".into(),
            });
        }
        let t_lo = if first == 3 {
            0.0
        } else {
            self.knot_time(first)
        };
        let t_hi = self.committed_until();
        if !(t >= t_lo && t <= t_hi) {
            return Err(KnotshiftError::Domain {
                index: 0,
                value: t,
                rule: format!("outside the committed motion [{t_lo:?}, {t_hi:?}]"),
            });
        }
        let (mut s, mut ts) = match self.cursor {
            Some((s, ts)) if s >= first && ts <= t => (s, ts),
            _ => (first, t_lo),
        };
        while s + 1 < self.next_piece && t >= knot_after(ts, self.h_global(s), self.opts.plan.eta) {
            ts = knot_after(ts, self.h_global(s), self.opts.plan.eta);
            s += 1;
        }
        self.cursor = Some((s, ts));
        // The piece's window: x_{s-3..=s}, knots t_{s-2..=s+3} relative to t_s.
        let h = |g: usize| self.h_global(g);
        let u = [
            -(h(s - 2) + h(s - 1)),
            -h(s - 1),
            0.0,
            h(s),
            h(s) + h(s + 1),
            h(s) + h(s + 1) + h(s + 2),
        ];
        let tau = t - ts;
        let mut work = std::mem::take(&mut self.work);
        for r in 0..4 {
            let g = s - 3 + r;
            let row = if g < self.base {
                &self.history_x[g * d..(g + 1) * d]
            } else {
                let st = self.state.as_ref().expect("a plan exists");
                &st.x[(g - self.base) * d..(g - self.base + 1) * d]
            };
            work[r * d..(r + 1) * d].copy_from_slice(row);
        }
        let (p, rest) = work.split_at_mut(4 * d);
        let (q, rest) = rest.split_at_mut(3 * d);
        let (r2, scratch) = rest.split_at_mut(2 * d);
        // Derivative control points of the local window (standard scaling).
        for j in 0..3 {
            let f = 3.0 / (u[j + 3] - u[j]);
            for c in 0..d {
                q[j * d + c] = f * (p[(j + 1) * d + c] - p[j * d + c]);
            }
        }
        for j in 0..2 {
            let f = 2.0 / (u[j + 3] - u[j + 1]);
            for c in 0..d {
                r2[j * d + c] = f * (q[(j + 1) * d + c] - q[j * d + c]);
            }
        }
        let w = tau / u[3];
        for c in 0..d {
            out[2 * d + c] = (1.0 - w) * r2[c] + w * r2[d + c];
        }
        de_boor_local(q, &u[1..5], 2, tau, d, scratch, &mut out[d..2 * d]);
        de_boor_local(p, &u, 3, tau, d, scratch, &mut out[..d]);
        self.work = work;
        Ok(())
    }

    /// The whole spline (history + window) as knots and control points, if the history is kept.
    fn full(&self) -> Option<(Vec<f64>, Vec<f64>)> {
        let st = self.state.as_ref()?;
        if !self.opts.keep_history && self.base > 0 {
            return None;
        }
        let mut h = self.history_h.clone();
        h.extend_from_slice(&st.h);
        let mut x = self.history_x.clone();
        x.extend_from_slice(&st.x);
        let mut t = Vec::with_capacity(h.len() + 1);
        let mut acc = 0.0;
        t.push(0.0);
        for &v in &h {
            acc = knot_after(acc, v, self.opts.plan.eta);
            t.push(acc);
        }
        Some((t, x))
    }

    /// The committed motion as a clamped spline on `[0, committed_until]` (needs the history;
    /// `None` before anything is committed).
    pub fn committed(&self) -> Result<Option<BSpline>> {
        if self.state.is_none() || self.next_piece == 3 {
            return Ok(None);
        }
        let (t, x) = self.full().ok_or_else(history_off)?;
        let end = t[self.next_piece];
        restrict(&t, &x, self.dim, 3, 0.0, end).map(Some)
    }

    /// The full current plan: committed part plus the planned rest that stops at the last point
    /// received (needs the history).
    pub fn provisional(&self) -> Result<Option<BSpline>> {
        if self.state.is_none() {
            return Ok(None);
        }
        let (t, x) = self.full().ok_or_else(history_off)?;
        BSpline::new(3, t, x, self.dim).map(Some)
    }
}

/// How [`OnlinePlanner::extend`] left the plan.
struct Extended {
    /// Local interval from which the first sweep must start.
    start: usize,
    /// The sweep's outcome if it already ran.
    swept: Option<crate::plan::SweepOutcome>,
}

fn history_off() -> KnotshiftError {
    KnotshiftError::parameter(
        "keep_history",
        "False",
        "the committed history was not kept; use the segments returned by push/advance/finish",
    )
}

/// A contour owning a copy of its points (see [`OnlinePlanner::contour_owned`]).
/// The error of a stream too long for intervals of `eta` in double precision.
fn too_long(eta: f64, end: f64) -> KnotshiftError {
    KnotshiftError::parameter(
        "eta",
        format!("{eta:?}"),
        format!(
            "the stream would last {end:e} s, too long for intervals of this size in double precision; start a new planner (at rest) or raise eta"
        ),
    )
}

struct OwnedContour {
    tol: f64,
    points: Vec<f64>,
    d: usize,
    speed: f64,
    spheres: Vec<f64>,
    twins: Vec<usize>,
}

impl OwnedContour {
    fn as_ref(&self) -> Contour<'_> {
        Contour {
            tol: self.tol,
            poly: Polyline {
                points: &self.points,
                d: self.d,
                groups: &self.spheres,
                twins: &self.twins,
            },
            speed: self.speed,
            arm: None,
        }
    }
}

/// Whether every guarded piece `s >= from` of `st` (a removal changed it under the tolerance)
/// is within the contour's tolerance as the curve now stands.
fn guarded_pieces_within(st: &KnotState, from: usize, contour: &Contour) -> bool {
    let d = st.d;
    let mut work = vec![0.0; 4 * d];
    let mut q = vec![0.0; d];
    (from.max(3)..=st.big_n()).all(|s| {
        !st.guarded.get(s).copied().unwrap_or(false)
            || contour.piece_within(&st.x, &st.h, &st.origin, d, s, &mut work, &mut q)
    })
}

fn borrow(c: &Option<OwnedContour>) -> Option<Contour<'_>> {
    c.as_ref().map(|c| c.as_ref())
}

/// One-sided shrinks of intervals `lo..=hi` against `(limits, eta, eps)` (Illinois brackets),
/// in order; with `remove`, an interval at the floor loses its knot where [`try_remove`]
/// accepts it, and the merged interval is shrunk again (as the sweep does). Returns the knots
/// removed.
fn relax_range(
    st: &mut KnotState,
    lo: usize,
    hi: usize,
    (limits, eta, eps, remove): (&Limits, f64, f64, bool),
    contour: Option<&Contour>,
    evals: &mut u64,
) -> usize {
    let (mut i, mut hi, mut removed) = (lo, hi, 0);
    while i <= hi {
        let outcome = relax_interval(st, i, limits, eta, eps, contour, evals, Bracket::Illinois);
        if outcome == Relaxed::AtFloor
            && remove
            && removable(st, i + 1)
            && try_remove(st, i + 1, limits, contour, evals)
        {
            removed += 1;
            hi -= 1;
            continue; // the merged interval is now h_i: shrink it again
        }
        i += 1;
    }
    removed
}

/// Whether `to` lies within `most` seconds of travel of `from` at the speed bound
/// (`max_i |dx_i| / V_i`, or `|dx| / V`): the thinning's rule for the points it may drop.
/// `work` holds `d` entries.
fn within_travel(limits: &Limits, most: f64, from: &[f64], to: &[f64], work: &mut [f64]) -> bool {
    for ((w, a), b) in work.iter_mut().zip(to).zip(from) {
        *w = a - b;
    }
    // `3 |dx| / V` over 3.
    limits.velocity_ratio(work) / 3.0 <= most
}

fn constraints_hold(x: &[f64], h: &[f64], d: usize, limits: &Limits, lo: usize, hi: usize) -> bool {
    let (rv, ra) = ratios_between(x, h, d, limits, lo.max(2), hi);
    rv <= 1.0 && ra <= 1.0
}

/// De Boor on one span of a degree-`q` window: control points `pts` (`q + 1` rows), knots
/// `knots` (`2 q` entries, the span is `[knots[q-1], knots[q]]`), at `t`; `scratch` needs
/// `(q + 1) d` entries.
fn de_boor_local(
    pts: &[f64],
    knots: &[f64],
    q: usize,
    t: f64,
    d: usize,
    scratch: &mut [f64],
    out: &mut [f64],
) {
    scratch[..(q + 1) * d].copy_from_slice(&pts[..(q + 1) * d]);
    for level in 1..=q {
        for r in (level..=q).rev() {
            let left = knots[r - 1];
            let right = knots[r + q - level];
            let den = right - left;
            let alpha = if den > 0.0 { (t - left) / den } else { 0.0 };
            for c in 0..d {
                scratch[r * d + c] =
                    (1.0 - alpha) * scratch[(r - 1) * d + c] + alpha * scratch[r * d + c];
            }
        }
    }
    out.copy_from_slice(&scratch[q * d..(q + 1) * d]);
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bspline::OutOfDomain;
    use crate::constraints::all_ratios;
    use crate::paths;
    use crate::plan::plan;

    fn opts(horizon: f64) -> OnlineOptions {
        OnlineOptions {
            plan: PlanOptions::default(),
            horizon,
            lead: 0.05,
            keep_history: true,
        }
    }

    fn feasible(s: &BSpline, limits: &Limits) -> bool {
        let h: Vec<f64> = s.knots().windows(2).map(|w| w[1] - w[0]).collect();
        let (rv, ra) = all_ratios(s.control_points(), &h, s.dim(), limits);
        rv <= 1.0 + 1e-12 && ra <= 1.0 + 1e-12
    }

    #[test]
    fn all_at_once_equals_offline() {
        let pts = paths::random_smooth(60, 3, 1);
        for method in [Method::Sweep, Method::InteriorPoint] {
            let plan_opts = PlanOptions {
                method,
                ..Default::default()
            };
            let off = plan(&pts, 3, &[1.0], &[2.0], Norm::Axis, &plan_opts).unwrap();
            let mut o = opts(1.0);
            o.plan = plan_opts;
            let mut on = OnlinePlanner::new(3, &[1.0], &[2.0], Norm::Axis, o).unwrap();
            let mut segs = on.push(&pts).unwrap();
            segs.extend(on.finish().unwrap());
            let c = on.committed().unwrap().unwrap();
            assert_eq!(c.knots(), off.spline.knots(), "{method:?}");
            assert_eq!(c.control_points(), off.spline.control_points());
            assert!(!segs.is_empty());
        }
    }

    #[test]
    fn streaming_keeps_committed_motion_and_feasibility() {
        let pts = paths::figure_eight(120, 1.0);
        let limits = Limits::new(&[1.0], &[2.0], Norm::Axis, 2).unwrap();
        for horizon in [0.25, 1.0, 4.0] {
            let mut on = OnlinePlanner::new(2, &[1.0], &[2.0], Norm::Axis, opts(horizon)).unwrap();
            let mut segs: Vec<Segment> = Vec::new();
            for (k, row) in pts.chunks(2).enumerate() {
                segs.extend(on.push(row).unwrap());
                if k % 7 == 3 {
                    // A controller clock somewhat behind the plan.
                    let t = on.committed_until() * 0.9;
                    segs.extend(on.advance(t).unwrap());
                }
                if let Some(p) = on.provisional().unwrap() {
                    assert!(feasible(&p, &limits), "horizon {horizon} after point {k}");
                    let (a, b) = p.domain();
                    for nu in 1..=2 {
                        let v = p.evaluate(&[a, b], nu, OutOfDomain::Error).unwrap();
                        assert!(v.iter().all(|x| *x == 0.0), "rest at both ends, point {k}");
                    }
                }
            }
            segs.extend(on.finish().unwrap());
            let c = on.committed().unwrap().unwrap();
            assert!(feasible(&c, &limits));
            // Every segment, evaluated from its own data, is the final motion.
            let mut work = vec![0.0; 4 * 2];
            let mut q = [0.0; 2];
            for s in &segs {
                let b = s.to_bspline().unwrap();
                for k in 0..=20 {
                    let t = (s.t_start + (s.t_end - s.t_start) * k as f64 / 20.0).min(s.t_end);
                    let a = b.evaluate(&[t], 0, OutOfDomain::Error).unwrap();
                    let f = c.evaluate(&[t], 0, OutOfDomain::Error).unwrap();
                    assert!(
                        (a[0] - f[0]).abs() < 1e-9 && (a[1] - f[1]).abs() < 1e-9,
                        "horizon {horizon} t {t} seg {:?} {a:?} {f:?}",
                        (s.t_start, s.t_end)
                    );
                }
                let _ = (&mut work, &mut q);
            }
            // Segments tile [0, end] without gaps.
            for w in segs.windows(2) {
                assert_eq!(w[0].t_end, w[1].t_start);
            }
            assert_eq!(segs[0].t_start, 0.0);
            assert_eq!(segs.last().unwrap().t_end, c.domain().1);
            // The sampler agrees with the committed trajectory.
            let mut out = vec![0.0; 6];
            let end = c.domain().1;
            assert_eq!(end, on.committed_until(), "horizon {horizon}");
            for k in 0..=200 {
                let t = end * (k as f64 / 200.0);
                on.sample_into(t, &mut out).unwrap();
                for nu in 0..=2 {
                    let f = c.evaluate(&[t], nu, OutOfDomain::Error).unwrap();
                    for i in 0..2 {
                        assert!((out[nu * 2 + i] - f[i]).abs() < 1e-9, "t={t} nu={nu}");
                    }
                }
            }
        }
    }

    #[test]
    fn starvation_stops_at_the_last_point_and_resumes() {
        let pts = paths::circle(40, 1.0);
        let limits = Limits::new(&[1.0], &[2.0], Norm::Axis, 2).unwrap();
        let mut on = OnlinePlanner::new(2, &[1.0], &[2.0], Norm::Axis, opts(1.0)).unwrap();
        on.push(&pts[..40]).unwrap();
        // The clock runs past the plan: the stopping tail is committed.
        on.advance(on.end_time() + 1.0).unwrap();
        assert_eq!(on.committed_until(), on.end_time());
        on.push(&pts[40..]).unwrap();
        assert!(on.stats().stop_and_go >= 1);
        on.finish().unwrap();
        let c = on.committed().unwrap().unwrap();
        assert!(feasible(&c, &limits));
    }

    /// A dense 6-D stream, half its free intervals at the floor, whose floor checks sweep but
    /// never switch: the checks space out (8, 16, .. up to FLOOR_CHECK_MAX_BATCHES batches), so
    /// only a few of its pushes pay for one (a check sweeps the free part).
    /// A 1-D random walk of `m` steps of at most `step` (splitmix64).
    fn jagged_walk(m: usize, step: f64, seed: u64) -> Vec<f64> {
        let mut state = seed;
        let mut next = move || {
            state = state.wrapping_add(0x9e37_79b9_7f4a_7c15);
            let mut z = state;
            z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
            ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
        };
        let mut x = 0.0;
        (0..m)
            .map(|_| {
                x += step * (2.0 * next() - 1.0);
                x
            })
            .collect()
    }

    /// Online / offline duration of 1-D jagged walks (`jagged_walk(400, 0.03, seed)`, one point
    /// per push, default options with `eta = 2e-4`), each streamed twice: with the planner as
    /// built, and with `without` applied to it after `new`. Every committed motion is checked
    /// against the bounds, and `check(planner, as_built)` after `finish`. Returns
    /// `[as built, without]`.
    fn walk_ratios(
        seeds: std::ops::Range<u64>,
        without: impl Fn(&mut OnlinePlanner),
        check: impl Fn(&OnlinePlanner, bool),
    ) -> [Vec<f64>; 2] {
        let (v, a, eta) = (0.36, 0.52, 2e-4);
        let limits = Limits::new(&[v], &[a], Norm::Axis, 1).unwrap();
        let mut ratios = [Vec::new(), Vec::new()];
        for seed in seeds {
            let pts = jagged_walk(400, 0.03, seed);
            let plan_opts = PlanOptions {
                eta,
                ..Default::default()
            };
            let off = plan(&pts, 1, &[v], &[a], Norm::Axis, &plan_opts).unwrap();
            for (r, built) in [true, false].into_iter().enumerate() {
                let o = OnlineOptions {
                    plan: plan_opts.clone(),
                    ..opts(default_horizon(&limits, eta))
                };
                let mut on = OnlinePlanner::new(1, &[v], &[a], Norm::Axis, o).unwrap();
                if !built {
                    without(&mut on);
                }
                for row in &pts {
                    on.push(std::slice::from_ref(row)).unwrap();
                }
                on.finish().unwrap();
                let c = on.committed().unwrap().unwrap();
                assert!(feasible(&c, &limits), "seed {seed}, as built {built}");
                check(&on, built);
                ratios[r].push(on.committed_until() / off.stats.duration);
            }
        }
        ratios
    }

    /// How many of `ratios` are above 1.02.
    fn late(ratios: &[f64]) -> usize {
        ratios.iter().filter(|&&q| q > 1.02).count()
    }

    #[test]
    fn a_jagged_walk_with_knot_removal_continues_by_sweeps() {
        // Knot removal takes out most of a jagged walk's points where sweeps shrink intervals
        // to eta against slower neighbours (the sweep mode's continuations); the barrier
        // iterate never gets there, and the first commit's window does not show the gain.
        // 16 walks, each streamed with and without the sweep-mode trials (the cold shadow and
        // the later replays). Measured when written: without, 11 of 16 end more than 2% after
        // the offline plan (up to 1.52 x); with, 4 (up to 1.19 x), median 0.80.
        let ratios = walk_ratios(
            0..16,
            |on| {
                on.cold_shadow = None;
                on.trial_at = usize::MAX;
            },
            |on, trials| assert!(trials || !on.stats().switched_to_sweeps),
        );
        let mut with = ratios[0].clone();
        with.sort_by(f64::total_cmp);
        assert!(
            late(&ratios[0]) <= 4 && with[8] < 1.0 && late(&ratios[1]) >= 8,
            "online / offline with the trials {:?}, without {:?}",
            ratios[0],
            ratios[1]
        );
    }

    #[test]
    fn sweeps_after_a_switch_polish_each_commit_batch_jointly() {
        // The sweep mode entered from the interior-point mode solves each commit batch and the
        // next intervals by a few barrier steps before the sweep pushes the bounds to equality
        // again (offline, `plan` polishes its sweep's result the same way, over the whole path).
        // Measured when written: with the polish every stream at most 0.87 x offline (sum of
        // the 16 ratios 10.25); without, one at 1.24 (sum 12.22).
        let ratios = walk_ratios(
            100..116,
            |on| on.joint_polish_allowed = false,
            |on, polish| {
                assert!(on.joint_polish == (polish && on.opts.plan.method == Method::Sweep));
            },
        );
        let total = |r: &[f64]| r.iter().sum::<f64>();
        assert!(
            late(&ratios[0]) == 0 && total(&ratios[0]) < 0.9 * total(&ratios[1]),
            "online / offline with the polish {:?}, without {:?}",
            ratios[0],
            ratios[1]
        );
    }

    /// Online (one point per push, default horizon, `configure`d) over offline duration.
    fn streamed_over_offline(
        pts: &[f64],
        dim: usize,
        (vmax, amax): (&[f64], &[f64]),
        plan_opts: &PlanOptions,
        configure: impl Fn(&mut OnlinePlanner),
    ) -> f64 {
        let off = plan(pts, dim, vmax, amax, Norm::Axis, plan_opts).unwrap();
        let limits = Limits::new(vmax, amax, Norm::Axis, dim).unwrap();
        let o = OnlineOptions {
            plan: plan_opts.clone(),
            keep_history: false,
            ..opts(default_horizon(&limits, plan_opts.eta))
        };
        let mut on = OnlinePlanner::new(dim, vmax, amax, Norm::Axis, o).unwrap();
        configure(&mut on);
        for row in pts.chunks(dim) {
            on.push(row).unwrap();
        }
        on.finish().unwrap();
        on.committed_until() / off.stats.duration
    }

    #[test]
    fn the_commit_front_and_whole_window_steps_move_a_dense_streams_intervals() {
        // A long dense stream with a small eta (found by the randomised suite of
        // `COMMIT_FRONT_STEPS`): without the steps on the 96 intervals next to the committed
        // part, its middle takes a slower period-3 pattern of intervals than offline; without
        // the whole window's steps (on its halves), a slow-down hundreds of intervals long.
        let dim = 3;
        let pts = paths::random_smooth(2604, dim, 2);
        let (vmax, amax) = ([0.518, 3.128, 0.601], [0.696, 2.439, 0.294]);
        let eta = 1.317e-4;
        let plan_opts = PlanOptions {
            eta,
            remove_knots: false,
            ..Default::default()
        };
        let ratios: Vec<f64> = [
            (COMMIT_FRONT_STEPS, WHOLE_WINDOW_STEPS),
            (COMMIT_FRONT_STEPS, 0),
            (0, 0),
        ]
        .into_iter()
        .map(|(front, whole)| {
            streamed_over_offline(&pts, dim, (&vmax, &amax), &plan_opts, |on| {
                on.front_steps = front;
                on.whole_steps = whole;
            })
        })
        .collect();
        // Measured when written: 1.0065 with both (whole-window steps on halves), 1.113 with
        // the front's steps only, 1.223 without either. With the whole-window blocks taken up
        // to the tail block and the steps after the cold solve: 1.0029, 1.069 and 1.212.
        assert!(
            ratios[0] < 1.01
                && ratios[0] < ratios[1] - 0.05
                && ratios[1] < 1.13
                && ratios[1] < ratios[2] - 0.05,
            "online / offline with both kinds of steps {:.4}, the front's only {:.4}, neither {:.4}",
            ratios[0],
            ratios[1],
            ratios[2]
        );
    }

    #[test]
    fn the_steps_after_the_cold_solve_undo_its_stop() {
        // benches/bench_online_hard.py's `dense` stream 61 (of the seeds past the suite's 40):
        // the first commit's cold solve leaves the window's optimum, whose stop spreads over
        // the last hundred intervals or more; without the steps on the block before the tail,
        // the continuations kept that slow-down.
        let dim = 5;
        let pts = paths::random_smooth(2974, dim, 61);
        let vmax = [
            1.2567343882732034,
            0.39367184764461766,
            0.314988908528455,
            0.2338392862030798,
            1.2125579279143524,
        ];
        let amax = [
            1.0278819812476458,
            0.3338355346596906,
            0.16646439360660725,
            0.14027669005649346,
            7.428662552427965,
        ];
        let eta = 0.0006295298354624303;
        let plan_opts = PlanOptions {
            eta,
            remove_knots: false,
            ..Default::default()
        };
        let ratios: Vec<f64> = [AFTER_COLD_PUSHES, 0]
            .into_iter()
            .map(|pushes| {
                streamed_over_offline(&pts, dim, (&vmax, &amax), &plan_opts, |on| {
                    on.after_cold_pushes = pushes;
                })
            })
            .collect();
        // Measured when written: 1.0066 with the steps, 1.0371 without; with the whole-window
        // steps before the first commit too, 1.0041 and 1.0262.
        assert!(
            ratios[0] < 1.01 && ratios[1] > ratios[0] + 0.015,
            "online / offline with the steps after the cold solve {:.4}, without {:.4}",
            ratios[0],
            ratios[1]
        );
    }

    #[test]
    fn the_contour_search_index_leaves_the_online_plan_unchanged() {
        // Streams whose removals under a tolerance merge long stretches, so that the window
        // holds hundreds of points: back and forth between two points, and a straight line.
        let mut reversal = Vec::new();
        for k in 0..320 {
            reversal.extend_from_slice(if k % 2 == 0 {
                &[0.0, 0.0]
            } else {
                &[-12.0, 0.7]
            });
        }
        let line: Vec<f64> = (0..400).map(|k| k as f64 / 399.0).collect();
        for (pts, dim, v, a, eta, tol) in [
            (reversal, 2, 1e5, 1e5, 0.02, 0.012),
            (line, 1, 1.0, 2.0, 0.05, 1e-6),
        ] {
            for method in [Method::InteriorPoint, Method::Sweep] {
                let limits = Limits::new(&[v], &[a], Norm::Axis, dim).unwrap();
                let o = OnlineOptions {
                    plan: PlanOptions {
                        eta,
                        tolerance: Some(tol),
                        method,
                        ..Default::default()
                    },
                    ..opts(default_horizon(&limits, eta))
                };
                let runs: Vec<(Vec<Segment>, usize)> = [CONTOUR_INDEX_POINTS, 2, usize::MAX]
                    .into_iter()
                    .map(|threshold| {
                        let mut on =
                            OnlinePlanner::new(dim, &[v], &[a], Norm::Axis, o.clone()).unwrap();
                        on.contour_index_points = threshold;
                        let mut segs = Vec::new();
                        let mut widest = 0;
                        for row in pts.chunks(dim) {
                            segs.extend(on.push(row).unwrap());
                            widest = widest.max(on.points.len() / dim);
                        }
                        segs.extend(on.finish().unwrap());
                        (segs, widest)
                    })
                    .collect();
                // Threshold 2: the index at every push; the default from 256 points on.
                assert!(
                    runs[1].1 > 2 * CONTOUR_INDEX_POINTS / 3,
                    "windows of {}",
                    runs[1].1
                );
                assert_eq!(runs[0].0, runs[2].0, "{method:?}: default against no index");
                assert_eq!(runs[1].0, runs[2].0, "{method:?}: always against no index");
            }
        }
    }

    /// The first `take` points of cam_like(m) (vmax 100, amax 1000, eta 0.005) pushed point by
    /// point, with or without floor decimation: the final motion (checked feasible), the
    /// planner, and the offline plan's duration with the same option.
    fn cam_stream(m: usize, take: usize, decimate: bool) -> (BSpline, OnlinePlanner, f64) {
        let pts = &paths::cam_like(m)[..2 * take];
        stream_point_by_point(pts, 2, (100.0, 1000.0), decimate)
    }

    /// `pts` (`d` per row) pushed one point at a time with the default options (per-axis bounds
    /// `v`, `a`) and finished: the committed motion (checked feasible), the planner and the
    /// offline plan's duration.
    fn stream_point_by_point(
        pts: &[f64],
        d: usize,
        (v, a): (f64, f64),
        decimate: bool,
    ) -> (BSpline, OnlinePlanner, f64) {
        let limits = Limits::new(&[v], &[a], Norm::Axis, d).unwrap();
        let plan_opts = PlanOptions {
            decimate,
            ..Default::default()
        };
        let off = plan(pts, d, &[v], &[a], Norm::Axis, &plan_opts).unwrap();
        let o = OnlineOptions {
            plan: plan_opts,
            ..opts(default_horizon(&limits, 0.005))
        };
        let mut on = OnlinePlanner::new(d, &[v], &[a], Norm::Axis, o).unwrap();
        for row in pts.chunks(d) {
            on.push(row).unwrap();
        }
        on.finish().unwrap();
        let c = on.committed().unwrap().unwrap();
        assert!(
            feasible(&c, &limits),
            "{} points, decimate {decimate}",
            pts.len() / d
        );
        (c, on, off.stats.duration)
    }

    #[test]
    fn a_dense_stream_at_the_floor_is_thinned_to_about_the_offline_duration() {
        // Measured when written (online / offline): 0.992 at 3,000 points, 0.687 at the first
        // 1,500 of 40,000 (offline decimation halves runs and stalls where the speed ramps);
        // before the thinning, 1.14 and about 3 (the pushes continued by sweeps at the floor).
        // The first 5,000 of 100,000 points: 1.064 while the few pushes after the cold solve
        // were not thinned (REPLACE_MIN_FREE 8), 0.984 now.
        for (m, take) in [(3000, 3000), (40_000, 1500), (100_000, 5000)] {
            let (c, on, off) = cam_stream(m, take, true);
            let stats = on.stats();
            assert!(stats.thinned > take / 3, "{m}: {stats:?}");
            assert!(!stats.at_floor, "{m}: {stats:?}");
            let ratio = c.domain().1 / off;
            assert!(
                ratio <= 1.02,
                "cam_like({m})[..{take}]: online / offline {ratio}"
            );
            // Thinned points are gone from the motion: fewer control points than points.
            assert!(c.num_control_points() < take, "{}", c.num_control_points());
        }
    }

    #[test]
    fn a_dense_stream_whose_stop_outlasts_the_tail_block_stays_thinned() {
        // V / A = 0.5 s of stopping against the tail block's 24 intervals of eta = 5 ms: the
        // stride was read on the stop's ramp and halved back to 1 (1.252 of offline, nothing
        // thinned); 0.988 with THIN_RAMP.
        let pts = paths::random_smooth(5000, 6, 1);
        let (c, on, off) = stream_point_by_point(&pts, 6, (1.0, 2.0), true);
        assert!(on.stats().thinned > 1000, "{:?}", on.stats());
        let ratio = c.domain().1 / off;
        assert!(ratio <= 1.02, "online / offline {ratio}");
    }

    #[test]
    fn without_decimation_nothing_is_thinned() {
        let (_, on, _) = cam_stream(40_000, 1500, false);
        assert_eq!(on.stats().thinned, 0);
        assert!(on.stats().at_floor, "{:?}", on.stats());
    }

    #[test]
    fn thinning_keeps_points_farther_than_its_travel_bound() {
        // A dense line (points 0.2 eta of travel apart at the speed bound 1) that jumps by 5
        // (5,000 eta of travel) every 1,000 points: both ends of every jump stay control points.
        let eta = 0.001;
        let mut pts = Vec::new();
        let mut ends = Vec::new();
        for leg in 0..4 {
            let y = 5.0 * leg as f64;
            for k in 0..1000 {
                pts.extend([k as f64 * 2e-4, y]);
            }
            ends.push([0.0, y]);
            ends.push([999.0 * 2e-4, y]);
        }
        let limits = Limits::new(&[1.0], &[50.0], Norm::Axis, 2).unwrap();
        let o = OnlineOptions {
            plan: PlanOptions {
                eta,
                ..Default::default()
            },
            ..opts(default_horizon(&limits, eta))
        };
        let mut on = OnlinePlanner::new(2, &[1.0], &[50.0], Norm::Axis, o).unwrap();
        for row in pts.chunks(2) {
            on.push(row).unwrap();
        }
        on.finish().unwrap();
        let c = on.committed().unwrap().unwrap();
        assert!(feasible(&c, &limits));
        assert!(on.stats().thinned > 200, "{:?}", on.stats());
        let cps = c.control_points();
        for e in ends {
            assert!(
                cps.chunks(2)
                    .any(|p| (p[0] - e[0]).abs() < 1e-12 && (p[1] - e[1]).abs() < 1e-12),
                "{e:?} was dropped"
            );
        }
        // Within a leg no two kept points lie more than THIN_MAX eta of travel apart.
        for w in cps.chunks(2).collect::<Vec<_>>().windows(2) {
            let (dx, dy) = ((w[1][0] - w[0][0]).abs(), (w[1][1] - w[0][1]).abs());
            if dy < 1e-9 {
                assert!(dx <= THIN_MAX * eta * (1.0 + 1e-9), "{dx}");
            }
        }
    }

    #[test]
    fn floor_checks_that_do_not_switch_space_out() {
        let dim = 6;
        let pts = paths::random_smooth(4000, dim, 0);
        let limits = Limits::new(&[1.0], &[2.0], Norm::Axis, dim).unwrap();
        // Without floor decimation (with it, the floor is left by thinning, not checked).
        let mut o = OnlineOptions {
            keep_history: false,
            ..opts(default_horizon(&limits, 0.005))
        };
        o.plan.decimate = false;
        let mut on = OnlinePlanner::new(dim, &[1.0], &[2.0], Norm::Axis, o).unwrap();
        let mut swept_checks = 0;
        for row in pts.chunks(dim) {
            let gap = on.floor_check_gap;
            on.push(row).unwrap();
            swept_checks += usize::from(on.floor_check_gap != gap);
        }
        assert!(!on.stats().at_floor, "the stream switched to sweeps");
        assert!(on.batches > 400, "{} commit batches", on.batches);
        // Checked every 8 batches, about 50 checks would have swept; spaced out, at most
        // 1 + log2(batches / 8).
        let most = 1 + (on.batches / FLOOR_CHECK_BATCHES).ilog2() as usize;
        assert!(
            (1..=most).contains(&swept_checks),
            "{swept_checks} sweeping checks in {} batches (at most {most})",
            on.batches
        );
        assert!(on.floor_check_gap > FLOOR_CHECK_BATCHES);
    }
}
