//! Problem (8) solved jointly in all knot intervals: a primal log-barrier interior-point method
//! with Newton steps on the banded Hessian (`method = "interior-point"`).
//!
//! The sweep of section 3 shrinks one interval at a time and stops where no single interval can
//! shrink (NOTES 10). Here the intervals `h_3..h_N` (the variables; the duration is their sum,
//! NOTES 5) move together. With `D_k = x_k - x_{k-1}` the constraints of (8) are
//!
//! - velocity (5): `S_k = h_k + h_{k+1} + h_{k+2} >= c_k = |D_k| / (V/3)` for `k = 1..=N`
//!   (linear in `h`);
//! - acceleration (6): `r_k = ((D_k / S_k - D_{k-1} / S_{k-1}) / P_k) / (A/6)`, `P_k = h_k +
//!   h_{k+1}`, with `|r_k| <= 1` (per axis, both signs) or `|r_k|_2 <= 1` (Euclidean), for
//!   `k = 2..=N`; it depends on `h_{k-1}..h_{k+2}` only through the three sums `P_k`,
//!   `S_{k-1}`, `S_k`;
//! - the floor `h_i >= eta`.
//!
//! For a barrier weight `tau` the method minimises
//! `phi(h) = tau sum h_i - sum log(g(h))` over the constraint functions `g >= 0` above
//! (`S - c`, `1 - r`, `1 + r` per axis or `1 - |r|^2`, `h - eta`). Each `g` touches at most four
//! consecutive intervals, so the Hessian of `phi` is banded (half-bandwidth 3) and a Newton step
//! costs `O(N)` ([`crate::banded`]). The derivatives are exact: those of `r` with respect to
//! `(P, S_{k-1}, S_k)` in closed form, mapped to the four intervals by the 0/1 sums. The
//! constraints are not convex in `h`, so an indefinite Hessian is shifted until its Cholesky
//! factor exists; a backtracking (Armijo) line search keeps every iterate strictly feasible.
//! `tau` grows a hundredfold after each centring (the first step after it along the central
//! path's tangent in `1 / tau`) until the barrier's gap `m / tau` (`m` terms) is below
//! `gap * T`; the centrings before that last one stop at a looser Newton decrement
//! ([`CENTRED_PATH`]) than it ([`CENTRED`]).
//!
//! Guarantee of [`optimize_intervals`]: the state's intervals change only if the new ones pass
//! the same exact check as the sweep's ([`crate::constraints::all_ratios`]` <= 1`, every
//! interval `>= eta`) and the duration is shorter. Frozen intervals never change. The start is
//! the given feasible intervals times `1 + START_SLACK` (every constraint strictly inside).

// Numerical loops over band indices read clearer with ranges; `!(x > 0.0)` is deliberate
// (it also rejects NaN).
#![allow(clippy::needless_range_loop, clippy::neg_cmp_op_on_partial_ord)]

use crate::banded::SymBanded;
use crate::constraints::{all_ratios, jerk_ratio_between, norm_ratio, ratios_below, Limits, Norm};
use crate::jet::Jet5;
use crate::shift::KnotState;
use wide::f64x2;

/// Relative slack of the starting point: the given intervals times `1 + START_SLACK`.
pub const START_SLACK: f64 = 0.05;
/// Growth of the barrier weight `tau` per centring.
pub const TAU_GROWTH: f64 = 100.0;
/// The first weight puts the barrier's gap `m / tau` at this fraction of the start's duration.
pub const INITIAL_GAP: f64 = 0.1;
/// When rounding stops the Newton steps early, the result still counts as converged if the gap
/// `m / tau` is below this fraction of the duration.
pub const STALLED_GAP: f64 = 1e-6;
/// Most Newton steps of one centring.
pub const MAX_CENTRING: usize = 30;
/// The last centring (the weight at which the gap target is met, or `max_tau`) stops when the
/// Newton decrement `g^T H^-1 g` is below this.
pub const CENTRED: f64 = 1e-3;
/// The centrings before it stop when the decrement is below this: the next weight's steps
/// start far from its centre anyway (the weight grows a hundredfold), and the last centring
/// and the polishing sweeps decide the result. Against stopping all at [`CENTRED`], on the 87
/// interior-point parity cases: 3,044 -> 2,598 Newton steps (-15%), durations equal to 1e-10
/// relative but one (seed 28, 8.7e-6 longer: the problem is not convex); on benches/compare.py's
/// paths 38 -> 31 steps (triangle), 46 -> 40 (1,000-point circle), 43 -> 39 (1,000 points in
/// 6-D), durations equal to 1e-9. Looser was measured worse: 2 gave seed 28 2.8e-4 longer,
/// 5 and 10 the zig-zag 1e-4 and 2.6e-4 longer. The online planner's own barrier runs (its
/// first plan, joint polish and finish) keep [`CENTRED`] throughout
/// ([`BarrierOptions::centred_path`]): a stream with knot removal follows the iterate far
/// (a jagged walk, tests/test_online.py seed 16, ended at 95.7 s instead of 64.0 s with it).
pub const CENTRED_PATH: f64 = 1.0;
/// Armijo constant of the line search.
const ARMIJO: f64 = 1e-4;
/// [`track_intervals`]: the proximal weight `rho` of its steps, which solve
/// `(H + rho diag(1 / h^2)) p = -g` rather than the plain Newton system. Without it the steps of
/// the online planner's tail are ruled by the stopping intervals, whose Newton components are
/// hundreds of times their length (the sums `P`, `S` of the last intervals are nearly constant
/// along `(.., -1, +1)`, a near-null direction of the barrier's Hessian): the line search then
/// cut every step to about `1/1000` and the other intervals hardly moved. Measured over 240
/// streams (benches/bench_online.py's evaluation, at 3 steps a block): rho = 5 gave a median of
/// 1.004 of the offline duration and none above 1.02 (0: 1.005, 2 above; 30: 1.007; 100: 1.04).
pub const TRACK_PROXIMAL: f64 = 5.0;
/// The proximal weight of the online planner's older block (away from the stop, where the
/// steps are nearer the centre and a lighter weight converges in fewer steps; see
/// [`crate::lookahead::TRACK_STEPS_OLDER`]).
pub const TRACK_PROXIMAL_OLDER: f64 = 1.0;
/// [`track_intervals`]: the first Hessian shift tried is this fraction of the last one that
/// worked (the shift then grows fourfold). A small fraction follows a falling need for a shift
/// within a few steps: 0.03 against 0.25 took the streams above 1.02 of the offline duration
/// from 7 of 240 to none.
pub const TRACK_SHIFT_WARM: f64 = 0.03;

/// Whether the barrier bounds the velocity exactly: with `exact_velocity` and per-axis bounds.
/// On span `s` the velocity over `V/3` is, per axis, the quadratic Bezier curve `(b0, b1, b2)`
/// of [`crate::constraints::exact_velocity_in`], and `|b(u)| <= 1` on `[0, 1]` holds exactly
/// when, for both signs, the quadratic `p = 1 -+ b` (Bernstein coefficients) is nonnegative on
/// `[0, 1]`: [`bernstein_factors`]' barrier per span, axis and sign replaces the polygon's
/// `S_k >= c_k`. With the Euclidean norm the barrier keeps the polygon bound and only the
/// polishing sweeps use the exact one.
pub fn exact_in_barrier(limits: &Limits) -> bool {
    limits.exact_velocity && limits.norm == Norm::Axis
}

/// The Bernstein coefficient (0, 1, 2) each of the eight exact velocity forms feeds
/// ([`Barrier::exact_forms`]).
const EXACT_OF: [usize; 8] = [0, 1, 2, 0, 0, 1, 2, 2];

/// The lower triangle of the forms' 8x8 Hessian, row by row: `(u, v, f)` with `v <= u` and `f`
/// the packed index ([`sym3_index`]) of the coefficients' Hessian entry it takes.
const EXACT_PAIRS: [(usize, usize, usize); 36] = exact_pairs();

const fn exact_pairs() -> [(usize, usize, usize); 36] {
    let mut out = [(0, 0, 0); 36];
    let (mut u, mut idx) = (0, 0);
    while u < 8 {
        let mut v = 0;
        while v <= u {
            out[idx] = (u, v, sym3_index(EXACT_OF[u], EXACT_OF[v]));
            idx += 1;
            v += 1;
        }
        u += 1;
    }
    out
}

/// Index of `(i, j)` in a packed symmetric 3x3 ([`Sym3`]'s order `00, 01, 02, 11, 12, 22`).
const fn sym3_index(i: usize, j: usize) -> usize {
    let (a, b) = if i <= j { (i, j) } else { (j, i) };
    [[0, 1, 2], [1, 3, 4], [2, 4, 5]][a][b]
}

/// The barrier of the quadratic `p(u) = p0 (1-u)^2 + 2 p1 u (1-u) + p2 u^2 >= 0` on `[0, 1]`
/// ([`exact_in_barrier`]): that holds exactly when `p = sigma_0 + u (1 - u) sigma_1` with
/// `sigma_0 = [1-u, u] Q [1-u, u]^T`, `Q = [[p0, t], [t, p2]]` positive semidefinite and
/// `sigma_1 = 2 (p1 - t) >= 0` for some `t` (Markov-Lukacs), so `-ln det Q - ln(p1 - t)`
/// minimised over `t` is a barrier of that set (self-concordant with parameter 3, where
/// `-ln(p1 + sqrt(p0 p2))` is not: it has no bounded Hessian where the velocity cruises at its
/// bound, `p0, p1, p2 -> 0` together). The minimiser is `t = (p1 - S) / 3` with
/// `S = sqrt(p1^2 + 3 p0 p2)` (formed as `-p0 p2 / (p1 + S)` where `p1 > 0`, without
/// cancellation). Returns `D = p0 p2 - t^2`, `E = p1 - t` (the barrier is `-ln D - ln E`) and
/// the barrier's gradient and Hessian in `p` (packed like [`Sym3`]): by the envelope theorem
/// the partial derivatives of `G(p, t) = -ln(p0 p2 - t^2) - ln(p1 - t)` at `t`, and
/// `G_pp - G_pt G_tp / G_tt`; `None` unless `p0, p2, D, E > 0`.
#[inline]
fn bernstein_factors(p: [f64; 3]) -> Option<(f64, f64, ([f64; 3], Sym3))> {
    let [p0, p1, p2] = p;
    if !(p0 > 0.0 && p2 > 0.0) {
        return None;
    }
    let pp = p0 * p2;
    let root = (p1 * p1 + 3.0 * pp).sqrt();
    let t = if p1 > 0.0 {
        -pp / (p1 + root)
    } else {
        (p1 - root) / 3.0
    };
    let dd = pp - t * t;
    let e = p1 - t;
    if !(dd > 0.0 && e > 0.0) {
        return None;
    }
    let (id, ie) = (1.0 / dd, 1.0 / e);
    let (id2, ie2) = (id * id, ie * ie);
    let grad = [-p2 * id, -ie, -p0 * id];
    // G_pp (00, 01, 02, 11, 12, 22), G_tp and G_tt.
    let gpp = [p2 * p2 * id2, 0.0, t * t * id2, ie2, 0.0, p0 * p0 * id2];
    let gtp = [-2.0 * t * p2 * id2, -ie2, -2.0 * t * p0 * id2];
    let gtt = 2.0 * id + 4.0 * t * t * id2 + ie2;
    let igtt = 1.0 / gtt;
    let hess = [
        gpp[0] - gtp[0] * gtp[0] * igtt,
        gpp[1] - gtp[0] * gtp[1] * igtt,
        gpp[2] - gtp[0] * gtp[2] * igtt,
        gpp[3] - gtp[1] * gtp[1] * igtt,
        gpp[4] - gtp[1] * gtp[2] * igtt,
        gpp[5] - gtp[2] * gtp[2] * igtt,
    ];
    Some((dd, e, (grad, hess)))
}

/// Options of [`optimize_intervals`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BarrierOptions {
    /// Stop when the barrier's gap `m / tau` is below `gap` times the duration.
    pub gap: f64,
    /// Cap on Newton steps in all.
    pub max_newton: usize,
    /// The start is the given intervals times `1 + start_slack` (frozen ones unchanged). Zero
    /// starts from the given intervals as they are, which must then be strictly inside every
    /// constraint (the online planner's barrier iterate, next to a frozen junction a stretch
    /// could break).
    pub start_slack: f64,
    /// Stop after the centring at the first weight `tau >= max_tau` (the weight grows to it at
    /// most): the online planner's start, centred at the weight it keeps tracking.
    pub max_tau: f64,
    /// The Newton decrement at which the centrings before the last one stop
    /// ([`CENTRED_PATH`]; the online planner's barrier runs keep [`CENTRED`] for all).
    pub centred_path: f64,
}

/// The barrier's gap target by default: stop when `m / tau <= BARRIER_GAP T` (`T` the duration),
/// which bounds how far the barrier's result is from the optimum of problem (8); the polishing
/// sweeps then push the bounds to equality. At 1e-6 rather than 1e-8 the last centring is left
/// out: measured on the 87 interior-point parity cases, 7.4% fewer Newton steps (3,286 ->
/// 3,044) for durations longer by 2.6e-8 relative (median; at most 1.8e-7, a Euclidean
/// zig-zag); on benches/compare.py's 1,000-point circle 53 -> 46 steps.
pub const BARRIER_GAP: f64 = 1e-6;

impl Default for BarrierOptions {
    fn default() -> Self {
        BarrierOptions {
            gap: BARRIER_GAP,
            max_newton: 500,
            start_slack: START_SLACK,
            max_tau: f64::INFINITY,
            centred_path: CENTRED_PATH,
        }
    }
}

/// What [`optimize_intervals`] did.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct BarrierOutcome {
    /// Newton steps taken.
    pub newton_steps: usize,
    /// Barrier (and derivative) evaluations, line search included.
    pub evaluations: u64,
    /// Whether the gap target was reached (rather than `max_newton` or a stalled line search).
    pub converged: bool,
    /// Whether the intervals were replaced (shorter and exactly feasible).
    pub improved: bool,
    /// The weight of the last centring.
    pub tau: f64,
}

/// The barrier problem over one state's control points.
struct Barrier<'a> {
    d: usize,
    big_n: usize,
    limits: &'a Limits,
    eta: f64,
    /// `c_k` of the velocity constraint, indexed by `k` (0 where `D_k = 0`: no constraint).
    vel: Vec<f64>,
    /// Per interval index (like `h`): a variable (not a clamped end, not frozen).
    free: Vec<bool>,
    /// `D_k / (A/6)` per row `k = 1..=N` (row 0 unused), per axis (the Euclidean bound for all).
    dl: Vec<f64>,
    /// Per `k = 2..=N`: the acceleration point moves at all (`D_{k-1}` or `D_k` nonzero).
    accel: Vec<bool>,
    /// With a jerk bound, `(J/6) / (A/6)` per axis (one for the Euclidean bound): the jerk
    /// constraint in the units of `r` is `|r_k - r_{k-1}| <= beta h_k`.
    beta: Option<Vec<f64>>,
    /// Per `k = 3..=N`: the jerk constraint is not identically satisfied.
    jerk: Vec<bool>,
    /// The exact velocity bound is in the barrier ([`exact_in_barrier`]): no polygon velocity
    /// terms, and per span `s` the terms of [`Barrier::exact_span`].
    exact: bool,
    /// With `exact`: `D_k / (V/3)` per row `k` and axis (row-major like `dl`).
    dv: Vec<f64>,
    /// With `exact`, per span `s = 3..=N`: 1 if its terms are in the barrier (an axis moves
    /// on it and its window `h_{s-2}..h_{s+2}` holds a variable), else 0.
    espan: Vec<u8>,
    /// Number of barrier terms `m`.
    terms: usize,
    /// Per `k`: the acceleration point moves (kept for its allocation).
    moving: Vec<bool>,
    /// One row's differences (kept for its allocation).
    diff: Vec<f64>,
}

/// The allocations of a [`Barrier`]'s tables, kept between builds.
#[derive(Debug, Clone, Default)]
struct BarrierBuffers {
    vel: Vec<f64>,
    dv: Vec<f64>,
    espan: Vec<u8>,
    free: Vec<bool>,
    dl: Vec<f64>,
    accel: Vec<bool>,
    jerk: Vec<bool>,
    moving: Vec<bool>,
    diff: Vec<f64>,
}

/// `v` as `len` copies of `value`, keeping its allocation.
fn reset<T: Copy>(v: &mut Vec<T>, len: usize, value: T) {
    v.clear();
    v.resize(len, value);
}

/// A running product of positive factors whose logarithm is taken once in a while: `-sum ln g`
/// with far fewer logarithms. Factors outside `[1e-100, 1e100]` are logged on their own, and the
/// product is flushed before it can leave `[1e-200, 1e200]`.
struct LogSum {
    prod: f64,
    sum: f64,
}

impl LogSum {
    fn new() -> Self {
        LogSum {
            prod: 1.0,
            sum: 0.0,
        }
    }

    #[inline]
    fn push(&mut self, g: f64) {
        if (1e-100..=1e100).contains(&g) {
            self.prod *= g;
            if !(1e-100..=1e100).contains(&self.prod) {
                self.sum += self.prod.ln();
                self.prod = 1.0;
            }
        } else {
            self.sum += g.ln();
        }
    }

    fn ln(&self) -> f64 {
        self.sum + self.prod.ln()
    }
}

/// The number types of the barrier's kernels: `f64`, and `f64x2` for two points or spans in two
/// lanes (the same operations per lane).
trait Lanes:
    Copy
    + std::ops::Add<Output = Self>
    + std::ops::Sub<Output = Self>
    + std::ops::Mul<Output = Self>
    + std::ops::Neg<Output = Self>
    + std::ops::AddAssign
    + From<f64>
{
}

impl<T> Lanes for T where
    T: Copy
        + std::ops::Add<Output = T>
        + std::ops::Sub<Output = T>
        + std::ops::Mul<Output = T>
        + std::ops::Neg<Output = T>
        + std::ops::AddAssign
        + From<f64>
{
}

/// The per-axis jerk terms of a span mapped to its window `h_{k-2}..h_{k+2}` (the second half
/// of [`Barrier::jerk_axis_span`]): from the axis sums `gz = sum psi_dr z`, `qz = sum psi_dr,dr
/// z z^T` (packed `(AA, AB, AC, BB, BC, CC)`), `cz = sum psi_dr,w beta z`, `(sw, sww) = (sum
/// psi_w beta, sum psi_w,w beta^2)` and the inverses `(1/P_{k-1}, 1/P_k)`, `(1/S_{k-2},
/// 1/S_{k-1}, 1/S_k)`, the window gradient and Hessian (lower triangle, packed as [`L5`]).
/// Generic over the number type, so that two spans form in two lanes by the same operations.
#[inline(always)]
fn jerk_window<T: Lanes>(
    gz: [T; 3],
    qz: [T; 6],
    cz: [T; 3],
    (sw, sww): (T, T),
    [ip0, ip1]: [T; 2],
    [is0, is1, is2]: [T; 3],
) -> ([T; 5], [T; 15]) {
    let (zero, two, minus_two) = (T::from(0.0), T::from(2.0), T::from(-2.0));
    // The window gradient of dr is `N z`, `N = E^T M`: `E` maps the forms `P_{k-1}`
    // {1,2}, `P_k` {2,3}, `S_{k-2}` {0..2}, `S_{k-1}` {1..3}, `S_k` {2..4} to the window
    // positions they sum (`h_{k-2+u}`), and `d dr / dF = M z` has the rows
    // `P_{k-1}: (-1, 1, 0) / P_{k-1}^2`, `P_k: (0, 1, -1) / P_k^2`,
    // `S_{k-2}: (-1, 0, 0) / (P_{k-1} S_{k-2})`, `S_{k-1}: (0, 1/P_{k-1} + 1/P_k, 0) / S_{k-1}`,
    // `S_k: (0, 0, -1) / (P_k S_k)`.
    let (ip0_2, ip1_2) = (ip0 * ip0, ip1 * ip1);
    let (ms0, ms1, ms2) = (-ip0 * is0, (ip0 + ip1) * is1, -ip1 * is2);
    let na = -ip0_2 + ms0;
    let nb1 = ip0_2 + ms1;
    let nc3 = -ip1_2 + ms2;
    let nrow: [[T; 3]; 5] = [
        [ms0, zero, zero],
        [na, nb1, zero],
        [na, nb1 + ip1_2, nc3],
        [zero, ip1_2 + ms1, nc3],
        [zero, zero, ms2],
    ];
    let qf = [
        [qz[0], qz[1], qz[2]],
        [qz[1], qz[3], qz[4]],
        [qz[2], qz[4], qz[5]],
    ];
    let mut g = [zero; 5];
    let mut cw = [zero; 5];
    let mut nq = [[zero; 3]; 5];
    for u in 0..5 {
        let r = &nrow[u];
        g[u] = r[0] * gz[0] + r[1] * gz[1] + r[2] * gz[2];
        cw[u] = r[0] * cz[0] + r[1] * cz[1] + r[2] * cz[2];
        for j in 0..3 {
            nq[u][j] = r[0] * qf[0][j] + r[1] * qf[1][j] + r[2] * qf[2][j];
        }
    }
    g[2] += sw;
    // sum psi_dr,dr (N z)(N z)^T, and the cross terms with W = h_k (position 2).
    let mut hw = [zero; 15];
    for u in 0..5 {
        let base = u * (u + 1) / 2;
        for v in 0..=u {
            hw[base + v] = nq[u][0] * nrow[v][0] + nq[u][1] * nrow[v][1] + nq[u][2] * nrow[v][2];
        }
    }
    hw[3] += cw[0];
    hw[4] += cw[1];
    hw[5] += two * cw[2] + sww;
    hw[8] += cw[3];
    hw[12] += cw[4];
    // sum_j (sum psi_dr z_j) H_j, the Hessian of dr in the forms (entries (f, f')), mapped
    // to the window: row u sums the rows `R_f = sum_f' D_ff' E_f'` of the forms holding u.
    let (ga, gb, gc) = (gz[0], gz[1], gz[2]);
    let d_p0 = two * ip0_2 * ip0 * (ga - gb);
    let d_p1 = two * ip1_2 * ip1 * (gc - gb);
    let x02 = ip0_2 * is0 * ga;
    let x03 = -ip0_2 * is1 * gb;
    let x13 = -ip1_2 * is1 * gb;
    let x14 = ip1_2 * is2 * gc;
    let d_s0 = two * ip0 * is0 * is0 * ga;
    let d_s1 = minus_two * (ip0 + ip1) * is1 * is1 * gb;
    let d_s2 = two * ip1 * is2 * is2 * gc;
    // R_f over positions 0..4 (E_P0 = {1,2}, E_P1 = {2,3}, E_S0 = {0,1,2}, E_S1 = {1,2,3},
    // E_S2 = {2,3,4}).
    let r_p0 = [x02, d_p0 + x02 + x03, d_p0 + x02 + x03, x03, zero];
    let r_p1 = [zero, x13, d_p1 + x13 + x14, d_p1 + x13 + x14, x14];
    let r_s0 = [d_s0, x02 + d_s0, x02 + d_s0, zero, zero];
    let r_s1 = [zero, x03 + d_s1, x03 + x13 + d_s1, x13 + d_s1, zero];
    let r_s2 = [zero, zero, x14 + d_s2, x14 + d_s2, d_s2];
    for v in 0..5 {
        let (p0, p1, s0, s1, s2) = (r_p0[v], r_p1[v], r_s0[v], r_s1[v], r_s2[v]);
        let rows = [s0, p0 + s0 + s1, p0 + p1 + s0 + s1 + s2, p1 + s1 + s2, s2];
        for (u, &x) in rows.iter().enumerate().skip(v) {
            hw[u * (u + 1) / 2 + v] += x;
        }
    }
    (g, hw)
}

/// Symmetric 3x3 in the forms `(P, S_{k-1}, S_k)`: `[PP, PS0, PS1, S0S0, S0S1, S1S1]`.
type Sym3 = [f64; 6];
/// Lower triangle of a symmetric 5x5, row by row.
type L5 = [f64; 15];

/// `r = ((D_k / S_k - D_{k-1} / S_{k-1}) / P) / lim` from the scaled differences `dl0 =
/// D_{k-1} / lim`, `dl1 = D_k / lim` and the inverses of the forms; with its gradient and
/// second derivative in the forms (`S0S1` is zero).
#[inline]
fn accel_form(dl0: f64, dl1: f64, ip: f64, i0: f64, i1: f64) -> (f64, [f64; 3], Sym3) {
    let u0 = dl0 * i0;
    let u1 = dl1 * i1;
    let r = (u1 - u0) * ip;
    let rp = -r * ip;
    let rs0 = u0 * i0 * ip;
    let rs1 = -u1 * i1 * ip;
    (
        r,
        [rp, rs0, rs1],
        [
            -2.0 * rp * ip,
            -rs0 * ip,
            -rs1 * ip,
            -2.0 * rs0 * i0,
            0.0,
            -2.0 * rs1 * i1,
        ],
    )
}

/// Scratch space of the derivative pass (per acceleration point `k`).
#[derive(Debug, Clone, Default)]
struct Scratch {
    /// Per point and axis (`k * d + a`), for the jerk terms: `r` and its window derivatives.
    jr: Vec<f64>,
    jg: Vec<[f64; 4]>,
    jh: Vec<[[f64; 4]; 4]>,
}

/// `h += w1 * g g^T + w2 * hr` on the symmetric 3x3.
#[inline]
fn accumulate(h: &mut Sym3, w1: f64, g: &[f64; 3], w2: f64, hr: &Sym3) {
    h[0] += w1 * g[0] * g[0] + w2 * hr[0];
    h[1] += w1 * g[0] * g[1] + w2 * hr[1];
    h[2] += w1 * g[0] * g[2] + w2 * hr[2];
    h[3] += w1 * g[1] * g[1] + w2 * hr[3];
    h[4] += w1 * g[1] * g[2] + w2 * hr[4];
    h[5] += w1 * g[2] * g[2] + w2 * hr[5];
}

/// Form-space gradient and Hessian of an acceleration point mapped to its four intervals
/// `h_{k-1}..h_{k+2}` (`P = {k, k+1}`, `S_{k-1} = {k-1, k, k+1}`, `S_k = {k, k+1, k+2}`).
/// Generic over the number type, so that two points' windows form in two lanes
/// ([`Barrier::add_accel_window_pair`]) by the same operations.
#[inline]
fn window4<T: Copy + std::ops::Add<Output = T>>(g: &[T; 3], hm: &[T; 6]) -> ([T; 4], [[T; 4]; 4]) {
    let gsum = g[0] + g[1] + g[2];
    // Row sums of the full symmetric [[PP, PS0, PS1], [PS0, S0S0, S0S1], [PS1, S0S1, S1S1]].
    let rs = [
        hm[0] + hm[1] + hm[2],
        hm[1] + hm[3] + hm[4],
        hm[2] + hm[4] + hm[5],
    ];
    let tot = rs[0] + rs[1] + rs[2];
    (
        [g[1], gsum, gsum, g[2]],
        [
            [hm[3], rs[1], rs[1], hm[4]],
            [rs[1], tot, tot, rs[2]],
            [rs[1], tot, tot, rs[2]],
            [hm[4], rs[2], rs[2], hm[5]],
        ],
    )
}

/// The per-axis barrier's row tables for `k = 1..=N` from control points `x`: `dl_k = D_k / A`
/// per axis, `moving[k]` (row `k` nonzero) and the velocity constant `vel[k] = max_a |D_{k,a}| /
/// V_a` where `velocity(k)` (else 0; infinite if a ratio is NaN, as [`norm_ratio`]). Returns how
/// many velocity constants are positive (barrier terms).
///
/// The constant takes one division per row where that gives the same number: the quotients
/// `|D_a| / V_a` are first formed as `|D_a| (1 / V_a)` (within 3 units in the last place of the
/// exact quotient), and only the axes within `1e-15` (relative) of the largest of those are
/// divided exactly; an axis below that has a smaller exact quotient than the largest one's, so
/// (rounding being monotonic) its rounded quotient is not above that one's. Where the
/// estimates are NaN, infinite, zero or below `1e-290` (subnormal error), every axis is divided.
/// `D` axes known at compile time (the loops unroll), or any number for `D = 0`.
#[inline(always)]
fn axis_tables<const D: usize>(
    x: &[f64],
    d: usize,
    limits: &Limits,
    velocity: impl Fn(usize) -> bool,
    (dl, vel, moving): (&mut [f64], &mut [f64], &mut [bool]),
) -> usize {
    let d = if D == 0 { d } else { D };
    let (vlim, alim) = (&limits.vlim[..d], &limits.alim[..d]);
    let mut inv_v = [0.0f64; 8];
    if d <= 8 {
        for a in 0..d {
            inv_v[a] = 1.0 / vlim[a];
        }
    }
    let mut terms = 0;
    let big_n = x.len() / d - 1;
    for k in 1..=big_n {
        let (prev, cur) = (&x[(k - 1) * d..][..d], &x[k * d..][..d]);
        let row = &mut dl[k * d..][..d];
        // Two axes at a time in two lanes (the same division per lane).
        let mut a = 0;
        while a + 1 < d {
            let q = (f64x2::new([cur[a], cur[a + 1]]) - f64x2::new([prev[a], prev[a + 1]]))
                / f64x2::new([alim[a], alim[a + 1]]);
            row[a..a + 2].copy_from_slice(&q.to_array());
            a += 2;
        }
        if a < d {
            row[a] = (cur[a] - prev[a]) / alim[a];
        }
        moving[k] = row.iter().any(|&v| v != 0.0);
        if !velocity(k) {
            vel[k] = 0.0;
            continue;
        }
        // The exact maximum over `axes` (the original form: NaN makes it infinite).
        let exact_max = |pick: &dyn Fn(usize) -> bool| {
            let (mut c, mut nan) = (0.0f64, false);
            for a in 0..d {
                if pick(a) {
                    let r = (cur[a] - prev[a]).abs() / vlim[a];
                    if r > c {
                        c = r;
                    } else if r.is_nan() {
                        nan = true;
                    }
                }
            }
            if nan {
                f64::INFINITY
            } else {
                c
            }
        };
        let c = if d <= 8 && d > 1 {
            let mut est = [0.0f64; 8];
            let mut top = 0.0f64;
            for a in 0..d {
                est[a] = (cur[a] - prev[a]).abs() * inv_v[a];
                top = if est[a] > top { est[a] } else { top };
            }
            let sane = top.is_finite() && top >= 1e-290 && est[..d].iter().all(|e| !e.is_nan());
            if sane {
                let cut = top * (1.0 - 1e-15);
                exact_max(&|a| est[a] >= cut)
            } else {
                exact_max(&|_| true)
            }
        } else {
            exact_max(&|_| true)
        };
        if c > 0.0 {
            terms += 1;
        }
        vel[k] = c;
    }
    terms
}

impl<'a> Barrier<'a> {
    /// The inverses `(1/P_k, 1/S_{k-1}, 1/S_k)` of acceleration point `k`'s forms.
    #[inline]
    fn inv_forms(h: &[f64], k: usize) -> (f64, f64, f64) {
        (
            1.0 / (h[k] + h[k + 1]),
            1.0 / (h[k - 1] + h[k] + h[k + 1]),
            1.0 / (h[k] + h[k + 1] + h[k + 2]),
        )
    }

    /// [`Barrier::inv_forms`] along increasing `k`: `1 / S_{k-1}` of point `k` is `1 / S_k` of
    /// point `k - 1` (the same sum, so the same number), taken from `last` (the previous point
    /// and its `1 / S_k`) when that point was `k - 1`; `last` moves to `k`.
    #[inline]
    fn inv_forms_after(h: &[f64], k: usize, last: &mut (usize, f64)) -> (f64, f64, f64) {
        let ip = 1.0 / (h[k] + h[k + 1]);
        let i0 = if last.0 + 1 == k {
            last.1
        } else {
            1.0 / (h[k - 1] + h[k] + h[k + 1])
        };
        let i1 = 1.0 / (h[k] + h[k + 1] + h[k + 2]);
        *last = (k, i1);
        (ip, i0, i1)
    }

    fn new(state: &'a KnotState, limits: &'a Limits, eta: f64, frozen: &[bool]) -> Self {
        Self::from_parts(
            &state.x,
            state.d,
            limits,
            eta,
            frozen,
            BarrierBuffers::default(),
        )
    }

    /// The barrier over control points `x` (`d` per row), building its tables in `bufs` (their
    /// allocations are reused; [`Barrier::into_buffers`] gives them back).
    fn from_parts(
        x: &[f64],
        d: usize,
        limits: &'a Limits,
        eta: f64,
        frozen: &[bool],
        bufs: BarrierBuffers,
    ) -> Self {
        let big_n = x.len() / d - 1;
        let BarrierBuffers {
            mut vel,
            mut dv,
            mut espan,
            mut free,
            mut dl,
            mut accel,
            mut jerk,
            mut moving,
            mut diff,
        } = bufs;
        free.clear();
        free.extend(
            (0..big_n + 4)
                .map(|i| (3..=big_n).contains(&i) && !frozen.get(i).copied().unwrap_or(false)),
        );
        // A constraint on fixed intervals only is a constant: it stays out of the barrier (it
        // may sit exactly at its bound, where its logarithm would be infinite).
        let touches = |free: &[bool], lo: usize, hi: usize| free[lo..=hi].contains(&true);
        let per_point = match limits.norm {
            Norm::Axis => 2 * d,
            Norm::Euclidean => 1,
        };
        let mut terms = free.iter().filter(|&&f| f).count();
        let exact = exact_in_barrier(limits);
        reset(&mut vel, big_n + 1, 0.0);
        reset(&mut diff, d, 0.0);
        reset(&mut dl, (big_n + 1) * d, 0.0);
        // `moving[k]`: row `k` of the differences is nonzero (then, from `k = 2`, whether the
        // acceleration point moves at all: `D_{k-1}` or `D_k` nonzero).
        reset(&mut moving, big_n + 1, false);
        let alim_of = |a: usize| match limits.norm {
            Norm::Axis => limits.alim[a],
            Norm::Euclidean => limits.alim[0],
        };
        if limits.norm == Norm::Axis {
            // The same numbers as the loop below, per axis in one pass (the velocity constant
            // is norm_ratio's: the largest |D_a| / vlim_a, infinite if one is NaN).
            let velocity = |k: usize| !exact && touches(&free, k, k + 2);
            let tables = (&mut dl[..], &mut vel[..], &mut moving[..]);
            terms += match d {
                1 => axis_tables::<1>(x, d, limits, velocity, tables),
                2 => axis_tables::<2>(x, d, limits, velocity, tables),
                3 => axis_tables::<3>(x, d, limits, velocity, tables),
                4 => axis_tables::<4>(x, d, limits, velocity, tables),
                5 => axis_tables::<5>(x, d, limits, velocity, tables),
                6 => axis_tables::<6>(x, d, limits, velocity, tables),
                _ => axis_tables::<0>(x, d, limits, velocity, tables),
            };
        }
        for k in 1..=big_n {
            if limits.norm == Norm::Axis {
                break;
            }
            let (prev, cur) = (&x[(k - 1) * d..k * d], &x[k * d..(k + 1) * d]);
            let row = &mut dl[k * d..(k + 1) * d];
            for (a, ((o, q), (&xc, &xp))) in row
                .iter_mut()
                .zip(diff.iter_mut())
                .zip(cur.iter().zip(prev))
                .enumerate()
            {
                let v = xc - xp;
                *q = v;
                *o = v / alim_of(a);
            }
            moving[k] = row.iter().any(|&q| q != 0.0);
            let c = if !exact && touches(&free, k, k + 2) {
                norm_ratio(&diff, &limits.vlim, limits.norm)
            } else {
                0.0
            };
            if c > 0.0 {
                terms += 1;
            }
            vel[k] = c;
        }
        for k in (1..=big_n).rev() {
            moving[k] = k >= 2 && (moving[k] || moving[k - 1]);
        }
        moving[0] = false;
        reset(&mut accel, big_n + 1, false);
        for k in 2..=big_n {
            accel[k] = moving[k] && touches(&free, k - 1, k + 2);
            if accel[k] {
                terms += per_point;
            }
        }
        let beta = limits.jlim.as_ref().map(|j| {
            j.iter()
                .zip(&limits.alim)
                .map(|(j, a)| j / a)
                .collect::<Vec<f64>>()
        });
        reset(&mut jerk, big_n + 1, false);
        if beta.is_some() {
            for k in 3..=big_n {
                jerk[k] = (moving[k] || moving[k - 1]) && touches(&free, k - 2, k + 2);
                if jerk[k] {
                    terms += per_point;
                }
            }
        }
        reset(&mut dv, if exact { (big_n + 1) * d } else { 0 }, 0.0);
        reset(&mut espan, if exact { big_n + 1 } else { 0 }, 0);
        if exact {
            for k in 1..=big_n {
                for a in 0..d {
                    dv[k * d + a] = (x[k * d + a] - x[(k - 1) * d + a]) / limits.vlim[a];
                }
            }
            for s in 3..=big_n {
                let moving = (0..d)
                    .filter(|&a| (s - 2..=s).any(|k| dv[k * d + a] != 0.0))
                    .count();
                if moving > 0 && touches(&free, s - 2, s + 2) {
                    espan[s] = 1;
                    // Two signs per moving axis, each a barrier of parameter 3.
                    terms += 6 * moving;
                }
            }
        }
        Barrier {
            d,
            big_n,
            limits,
            eta,
            exact,
            dv,
            espan,
            vel,
            free,
            dl,
            accel,
            beta,
            jerk,
            terms,
            moving,
            diff,
        }
    }

    /// Gives back the tables' allocations for the next [`Barrier::from_parts`].
    fn into_buffers(self) -> BarrierBuffers {
        BarrierBuffers {
            vel: self.vel,
            dv: self.dv,
            espan: self.espan,
            free: self.free,
            dl: self.dl,
            accel: self.accel,
            jerk: self.jerk,
            moving: self.moving,
            diff: self.diff,
        }
    }

    /// Adds a form-space gradient `g` and Hessian `hm` of the acceleration term at `k` to the
    /// window `h_{k-1}..h_{k+2}` (`P = {k, k+1}`, `S_{k-1} = {k-1, k, k+1}`,
    /// `S_k = {k, k+1, k+2}`).
    #[inline(always)]
    fn add_accel_window(
        &self,
        k: usize,
        g: [f64; 3],
        hm: &Sym3,
        grad: &mut [f64],
        hess: &mut SymBanded,
    ) {
        // Rows of fixed intervals are added too and cleared by `derivs` at the end.
        let (gw, hw) = window4(&g, hm);
        let w1 = hess.bw + 1;
        for w in 0..4 {
            let iw = k - 1 + w;
            grad[iw] += gw[w];
            let row = &mut hess.data[iw * w1..iw * w1 + w + 1];
            for (v, hv) in hw[w].iter().enumerate().take(w + 1) {
                row[w - v] += *hv;
            }
        }
    }

    /// Armijo backtracking from `alpha0` along `dir` (at most 60 halvings) on
    /// `phi = tau sum h + barrier`, differenced exactly: `tau alpha sum(dir) + B(trial) - B(h)`
    /// (`dir_sum` over the variables). On acceptance `h` and its barrier
    /// `value` move to the trial point (`trial` is scratch) and the step is returned.
    ///
    /// With `derivs` (the caller takes another Newton step at the same `tau` after this one),
    /// a trial point inside the floor and velocity terms ([`Barrier::linear_inside`]; outside
    /// them, where most damped steps' rejected points lie, the value is `+inf`) gets the
    /// derivative pass instead of the value pass ([`Barrier::derivs_and_value`], the same
    /// value): on acceptance `grad` and `hess` hold the next step's derivatives (as
    /// [`Barrier::derivs`] would compute them there, bit for bit), and a pass over the terms is
    /// saved. Each trial point counts one evaluation.
    #[allow(clippy::too_many_arguments)]
    fn line_search(
        &self,
        (h, trial, value): (&mut Vec<f64>, &mut Vec<f64>, &mut f64),
        dir: &[f64],
        (tau, dir_sum): (f64, f64),
        slope: f64,
        alpha0: f64,
        evaluations: &mut u64,
        mut derivs: Option<(&mut [f64], &mut SymBanded, &mut Scratch)>,
    ) -> Option<f64> {
        let mut alpha = alpha0;
        for _ in 0..60 {
            for i in 0..h.len() {
                trial[i] = h[i] + alpha * dir[i];
            }
            let v = match derivs.as_mut() {
                Some(_) if !self.linear_inside(trial) => f64::INFINITY,
                Some((grad, hess, scratch)) => self
                    .derivs_and_value(trial, tau, grad, hess, scratch)
                    .unwrap_or(f64::INFINITY),
                None => self.value(trial),
            };
            *evaluations += 1;
            if tau * alpha * dir_sum + (v - *value) <= ARMIJO * alpha * slope {
                std::mem::swap(h, trial);
                *value = v;
                return Some(alpha);
            }
            alpha *= 0.5;
        }
        None
    }

    /// Whether [`Barrier::derivs_and_value`] takes the value from its derivative pass (not with
    /// the exact velocity bound or a Euclidean jerk bound, whose factors it forms differently:
    /// there a fused pass would only add the derivatives of rejected trial points). The
    /// per-axis jerk terms' factors `(w - dr)(w + dr)` come out of [`Barrier::jerk_axis_span`]
    /// bit for bit as [`Barrier::value`] forms them (the same forms, sums and products), in the
    /// same order.
    fn value_with_derivs(&self) -> bool {
        !self.exact && (self.beta.is_none() || self.limits.norm == Norm::Axis)
    }

    /// Whether `h` is strictly inside every floor and velocity term (the linear ones), by the
    /// same arithmetic as [`Barrier::value`]'s, which is `+inf` where this is `false`.
    fn linear_inside(&self, h: &[f64]) -> bool {
        for i in 3..=self.big_n {
            if self.free[i] && !(h[i] - self.eta > 0.0) {
                return false;
            }
        }
        for k in 1..=self.big_n {
            let c = self.vel[k];
            if c != 0.0 && !(h[k] + h[k + 1] + h[k + 2] - c > 0.0) {
                return false;
            }
        }
        true
    }

    /// The barrier part `-sum log g(h)` of `phi` (`+inf` outside the strict interior). Keeping
    /// `tau sum h` out of the value lets the line search difference it exactly at any `tau`.
    fn value(&self, h: &[f64]) -> f64 {
        let (d, big_n) = (self.d, self.big_n);
        let mut logs = LogSum::new();
        for i in 3..=big_n {
            if self.free[i] {
                let g = h[i] - self.eta;
                if !(g > 0.0) {
                    return f64::INFINITY;
                }
                logs.push(g);
            }
        }
        for k in 1..=big_n {
            let c = self.vel[k];
            if c != 0.0 {
                let g = h[k] + h[k + 1] + h[k + 2] - c;
                if !(g > 0.0) {
                    return f64::INFINITY;
                }
                logs.push(g);
            }
        }
        let inside = match (self.limits.norm, d) {
            (Norm::Euclidean, _) => true,
            (Norm::Axis, 1) => self.accel_axis_value::<1>(h, &mut logs),
            (Norm::Axis, 2) => self.accel_axis_value::<2>(h, &mut logs),
            (Norm::Axis, 3) => self.accel_axis_value::<3>(h, &mut logs),
            (Norm::Axis, 4) => self.accel_axis_value::<4>(h, &mut logs),
            (Norm::Axis, 5) => self.accel_axis_value::<5>(h, &mut logs),
            (Norm::Axis, 6) => self.accel_axis_value::<6>(h, &mut logs),
            (Norm::Axis, _) => self.accel_axis_value::<0>(h, &mut logs),
        };
        if !inside {
            return f64::INFINITY;
        }
        if self.limits.norm == Norm::Euclidean {
            let mut last = (0, 0.0);
            for k in 2..=big_n {
                if !self.accel[k] {
                    continue;
                }
                let (ip, i0, i1) = Self::inv_forms_after(h, k, &mut last);
                let (r0, r1) = (&self.dl[(k - 1) * d..k * d], &self.dl[k * d..(k + 1) * d]);
                let mut sum_sq = 0.0;
                for a in 0..d {
                    let r = (r1[a] * i1 - r0[a] * i0) * ip;
                    sum_sq += r * r;
                }
                let q = 1.0 - sum_sq;
                if !(q > 0.0) {
                    return f64::INFINITY;
                }
                logs.push(q);
            }
        }
        if self.exact && !self.exact_value(h, &mut logs) {
            return f64::INFINITY;
        }
        if let Some(beta) = &self.beta {
            // r_{k,a} for every k once (each jerk term reads two consecutive points).
            let mut rr = vec![0.0; (big_n + 1) * d];
            for k in 2..=big_n {
                let (ip, i0, i1) = Self::inv_forms(h, k);
                for a in 0..d {
                    rr[k * d + a] = (self.dl[k * d + a] * i1 - self.dl[(k - 1) * d + a] * i0) * ip;
                }
            }
            for k in 3..=big_n {
                if !self.jerk[k] {
                    continue;
                }
                match self.limits.norm {
                    Norm::Axis => {
                        for a in 0..d {
                            let w = beta[a] * h[k];
                            let dr = rr[k * d + a] - rr[(k - 1) * d + a];
                            let q = (w - dr) * (w + dr);
                            if !(q > 0.0 && w > dr.abs()) {
                                return f64::INFINITY;
                            }
                            logs.push(q);
                        }
                    }
                    Norm::Euclidean => {
                        let w = beta[0] * h[k];
                        let mut s = 0.0;
                        for a in 0..d {
                            let dr = rr[k * d + a] - rr[(k - 1) * d + a];
                            s += dr * dr;
                        }
                        let q = w * w - s;
                        if !(q > 0.0) {
                            return f64::INFINITY;
                        }
                        logs.push(q);
                    }
                }
            }
        }
        let v = -logs.ln();
        if v.is_nan() {
            f64::INFINITY
        } else {
            v
        }
    }

    /// The per-axis acceleration terms' part of [`Barrier::value`]: `-ln(1 - r) - ln(1 + r) =
    /// -ln(1 - r^2)` per axis, each point's factors (each in `(0, 1]`) multiplied first, one at a
    /// time if that underflows, pushed to `logs` in order; `false` outside the domain (the check
    /// after the axis loop keeps it free of branches). `D` as in
    /// [`Barrier::accel_axis_derivs`].
    #[inline(always)]
    fn accel_axis_value<const D: usize>(&self, h: &[f64], logs: &mut LogSum) -> bool {
        let mut last = (0, 0.0);
        let mut k = 1;
        while k < self.big_n {
            k += 1;
            if !self.accel[k] {
                continue;
            }
            let forms = Self::inv_forms_after(h, k, &mut last);
            if k < self.big_n && self.accel[k + 1] {
                // Points `k` and `k + 1` in two lanes, their factors pushed in order.
                let forms1 = Self::inv_forms_after(h, k + 1, &mut last);
                let Some([prod, prod1]) = self.accel_value_pair::<D>(k, [forms, forms1]) else {
                    return false;
                };
                self.push_axis_point(logs, k, prod, forms);
                self.push_axis_point(logs, k + 1, prod1, forms1);
                k += 1;
                continue;
            }
            let Some(prod) = self.accel_value_point::<D>(k, forms) else {
                return false;
            };
            self.push_axis_point(logs, k, prod, forms);
        }
        true
    }

    /// The product of point `k`'s per-axis factors `1 - r_a^2` in axis order, given the
    /// inverses of its forms; `None` if some `|r_a| >= 1`.
    #[inline(always)]
    fn accel_value_point<const D: usize>(
        &self,
        k: usize,
        (ip, i0, i1): (f64, f64, f64),
    ) -> Option<f64> {
        let d = if D == 0 { self.d } else { D };
        let (r0, r1) = (&self.dl[(k - 1) * d..][..d], &self.dl[k * d..][..d]);
        let mut prod = 1.0;
        let mut inside = true;
        for a in 0..d {
            let r = (r1[a] * i1 - r0[a] * i0) * ip;
            let q = 1.0 - r * r;
            inside &= q > 0.0;
            prod *= q;
        }
        inside.then_some(prod)
    }

    /// [`Barrier::accel_value_point`] of points `k` and `k + 1` in two lanes (the same
    /// operations per lane, so the same numbers); `None` if either has some `|r_a| >= 1`.
    #[inline(always)]
    fn accel_value_pair<const D: usize>(
        &self,
        k: usize,
        forms: [(f64, f64, f64); 2],
    ) -> Option<[f64; 2]> {
        let d = if D == 0 { self.d } else { D };
        let rows = &self.dl[(k - 1) * d..][..3 * d];
        let ip = f64x2::new([forms[0].0, forms[1].0]);
        let i0 = f64x2::new([forms[0].1, forms[1].1]);
        let i1 = f64x2::new([forms[0].2, forms[1].2]);
        let one = f64x2::splat(1.0);
        let mut prod = one;
        let mut inside = true;
        for a in 0..d {
            let l0 = f64x2::new([rows[a], rows[d + a]]);
            let l1 = f64x2::new([rows[d + a], rows[2 * d + a]]);
            let r = (l1 * i1 - l0 * i0) * ip;
            let q = one - r * r;
            let qa = q.to_array();
            inside &= qa[0] > 0.0 && qa[1] > 0.0;
            prod *= q;
        }
        inside.then_some(prod.to_array())
    }

    /// The logarithms of acceleration point `k`'s per-axis factors `1 - r_a^2`, whose product
    /// (in axis order) is `prod`: as one factor, or one at a time where the product underflows
    /// (the value pass and the derivative pass push the same numbers).
    #[inline(always)]
    fn push_axis_point(&self, logs: &mut LogSum, k: usize, prod: f64, forms: (f64, f64, f64)) {
        if prod >= 1e-280 {
            logs.push(prod);
            return;
        }
        let (ip, i0, i1) = forms;
        let d = self.d;
        let (r0, r1) = (&self.dl[(k - 1) * d..k * d], &self.dl[k * d..(k + 1) * d]);
        for (&l0, &l1) in r0.iter().zip(r1) {
            let r = (l1 * i1 - l0 * i0) * ip;
            logs.push(1.0 - r * r);
        }
    }

    /// Span `s`'s eight velocity forms `z`, in which the rescaled Bernstein coefficients of
    /// `p = 1 + sg b` (`b` the velocity's Bezier points over `V/3`, `sg = -1, +1`) are linear:
    /// `P0 = z0 + sg (l_{s-2} z3 + l_{s-1} z4)`, `P1 = z1 + sg l_{s-1} z5`,
    /// `P2 = z2 + sg (l_{s-1} z6 + l_s z7)` (`l_k = D_k / (V/3)`), with `z0 = h_{s-1} + h_s`,
    /// `z1 = R = sqrt((h_{s-1} + h_s)(h_s + h_{s+1}))`, `z2 = h_s + h_{s+1}`,
    /// `z3 = h_s / S_{s-2}`, `z4 = h_{s-1} / S_{s-1}`, `z5 = R / S_{s-1}`, `z6 = h_{s+1} / S_{s-1}`,
    /// `z7 = h_s / S_s`. These are `(a^2 p0, a c p1, c^2 p2)` for `a^2 = h_{s-1} + h_s`,
    /// `c^2 = h_s + h_{s+1}`, a scaling that keeps the set of nonnegative quadratics
    /// ([`bernstein_factors`]) and clears the knot weights of `b0` and `b2`: where the velocity
    /// cruises at its bound, `P` stays zero, without curvature, along the directions that keep
    /// the sums `S` (the polygon's barrier has none there either; with `p` itself the terms'
    /// curvature made the Hessian indefinite there and the Newton steps stalled).
    #[inline]
    fn exact_forms(h: &[f64], s: usize) -> [f64; 8] {
        let (hl, hs, hr) = (h[s - 1], h[s], h[s + 1]);
        let (al, ar) = (hl + hs, hs + hr);
        let r = (al * ar).sqrt();
        let is0 = 1.0 / (h[s - 2] + hl + hs);
        let is1 = 1.0 / (hl + hs + hr);
        let is2 = 1.0 / (hs + hr + h[s + 2]);
        [al, r, ar, hs * is0, hl * is1, r * is1, hr * is1, hs * is2]
    }

    /// [`Barrier::exact_forms`] with their derivatives in the window `h_{s-2}..h_{s+2}` (the
    /// same values, formed in the same order).
    #[inline]
    fn exact_jets(h: &[f64], s: usize) -> [Jet5; 8] {
        let (hl, hs, hr) = (h[s - 1], h[s], h[s + 1]);
        let al = Jet5::linear(hl + hs, &[1, 2]);
        let ar = Jet5::linear(hs + hr, &[2, 3]);
        let r = al.mul(&ar).sqrt();
        let is0 = Jet5::linear(h[s - 2] + hl + hs, &[0, 1, 2]).recip();
        let is1 = Jet5::linear(hl + hs + hr, &[1, 2, 3]).recip();
        let is2 = Jet5::linear(hs + hr + h[s + 2], &[2, 3, 4]).recip();
        let (jl, js, jr) = (
            Jet5::linear(hl, &[1]),
            Jet5::linear(hs, &[2]),
            Jet5::linear(hr, &[3]),
        );
        [
            al,
            r,
            ar,
            js.mul(&is0),
            jl.mul(&is1),
            r.mul(&is1),
            jr.mul(&is1),
            js.mul(&is2),
        ]
    }

    /// The scaled differences `(l_{s-2}, l_{s-1}, l_s)` of span `s` on axis `a`.
    #[inline]
    fn exact_rows(&self, s: usize, a: usize) -> (f64, f64, f64) {
        let d = self.d;
        (
            self.dv[(s - 2) * d + a],
            self.dv[(s - 1) * d + a],
            self.dv[s * d + a],
        )
    }

    /// The rescaled Bernstein coefficients `(P0, P1, P2)` of [`Barrier::exact_forms`] for one
    /// axis and sign.
    #[inline]
    fn exact_coefficients(z: &[f64; 8], (l0, l1, l2): (f64, f64, f64), sg: f64) -> [f64; 3] {
        [
            z[0] + sg * (l0 * z[3] + l1 * z[4]),
            z[1] + sg * (l1 * z[5]),
            z[2] + sg * (l1 * z[6] + l2 * z[7]),
        ]
    }

    /// The exact velocity terms' factors ([`exact_in_barrier`]) pushed onto `logs`: per span,
    /// axis and sign, [`bernstein_factors`]' `D` and `E` of [`Barrier::exact_coefficients`];
    /// `false` outside their domain.
    fn exact_value(&self, h: &[f64], logs: &mut LogSum) -> bool {
        for s in 3..=self.big_n {
            if self.espan[s] == 0 {
                continue;
            }
            let z = Self::exact_forms(h, s);
            for a in 0..self.d {
                let l = self.exact_rows(s, a);
                if l.0 == 0.0 && l.1 == 0.0 && l.2 == 0.0 {
                    continue;
                }
                for sg in [-1.0, 1.0] {
                    match bernstein_factors(Self::exact_coefficients(&z, l, sg)) {
                        Some((dd, e, _)) => {
                            logs.push(dd);
                            logs.push(e);
                        }
                        None => return false,
                    }
                }
            }
        }
        true
    }

    /// Adds the exact velocity terms' gradient and Hessian ([`Barrier::exact_value`]'s terms):
    /// per span, their derivatives in the eight forms `z` of [`Barrier::exact_forms`] are
    /// summed over axes and signs (the coefficients are linear in `z`), then mapped to the
    /// window `h_{s-2}..h_{s+2}` once through the forms' [`Jet5`]s. `false` outside the terms'
    /// domain.
    fn exact_derivs(&self, h: &[f64], grad: &mut [f64], hess: &mut SymBanded) -> bool {
        for s in 3..=self.big_n {
            if self.espan[s] == 0 {
                continue;
            }
            let z = Self::exact_forms(h, s);
            // Form-space gradient and Hessian (lower triangle, row by row) over the terms.
            let mut fa = [0.0; 8];
            let mut fm = [0.0; 36];
            let mut any = false;
            for a in 0..self.d {
                let l = self.exact_rows(s, a);
                if l.0 == 0.0 && l.1 == 0.0 && l.2 == 0.0 {
                    continue;
                }
                any = true;
                for sg in [-1.0, 1.0] {
                    let Some((_, _, (fg, fh))) =
                        bernstein_factors(Self::exact_coefficients(&z, l, sg))
                    else {
                        return false;
                    };
                    // d P_i / d z_j.
                    let q = [
                        1.0,
                        1.0,
                        1.0,
                        sg * l.0,
                        sg * l.1,
                        sg * l.1,
                        sg * l.1,
                        sg * l.2,
                    ];
                    for u in 0..8 {
                        fa[u] += fg[EXACT_OF[u]] * q[u];
                    }
                    for (m, &(u, v, f)) in fm.iter_mut().zip(&EXACT_PAIRS) {
                        *m += fh[f] * q[u] * q[v];
                    }
                }
            }
            if !any {
                continue;
            }
            let jets = Self::exact_jets(h, s);
            let mut g5 = [0.0; 5];
            let mut h5: L5 = [0.0; 15];
            for (j, jet) in jets.iter().enumerate() {
                for u in 0..5 {
                    g5[u] += fa[j] * jet.g[u];
                }
                for i in 0..15 {
                    h5[i] += fa[j] * jet.h[i];
                }
            }
            // sum_jk fm_jk grad z_j grad z_k^T: first y_j = sum_k fm_jk grad z_k.
            let mut y = [[0.0; 5]; 8];
            for (&m, &(j, k, _)) in fm.iter().zip(&EXACT_PAIRS) {
                for v in 0..5 {
                    y[j][v] += m * jets[k].g[v];
                }
                if j != k {
                    for v in 0..5 {
                        y[k][v] += m * jets[j].g[v];
                    }
                }
            }
            let mut idx = 0;
            for u in 0..5 {
                for v in 0..=u {
                    let mut x = 0.0;
                    for j in 0..8 {
                        x += jets[j].g[u] * y[j][v];
                    }
                    h5[idx] += x;
                    idx += 1;
                }
            }
            Self::add_window5(s, &g5, &h5, grad, hess);
        }
        true
    }

    /// Gradient and Hessian of `phi = tau sum h + barrier` at a strictly feasible `h` (rows of
    /// fixed intervals left zero). Returns `false` if `h` is not strictly feasible.
    #[inline(always)]
    fn derivs(
        &self,
        h: &[f64],
        tau: f64,
        grad: &mut [f64],
        hess: &mut SymBanded,
        scratch: &mut Scratch,
    ) -> bool {
        self.derivs_impl::<false>(h, tau, grad, hess, scratch)
            .is_some()
    }

    /// [`Barrier::derivs`] and the barrier's value at `h` ([`Barrier::value`], the same number:
    /// the same factors pushed in the same order; with a jerk bound, a separate value pass), or
    /// `None` where `derivs` is `false`.
    fn derivs_and_value(
        &self,
        h: &[f64],
        tau: f64,
        grad: &mut [f64],
        hess: &mut SymBanded,
        scratch: &mut Scratch,
    ) -> Option<f64> {
        let v = self.derivs_impl::<true>(h, tau, grad, hess, scratch)?;
        debug_assert_eq!(v.to_bits(), self.value(h).to_bits());
        Some(v)
    }

    /// The derivative pass; with `VALUE`, also the value's logarithms (`LogSum`, in
    /// [`Barrier::value`]'s order), else `Some(0.0)` on success.
    fn derivs_impl<const VALUE: bool>(
        &self,
        h: &[f64],
        tau: f64,
        grad: &mut [f64],
        hess: &mut SymBanded,
        scratch: &mut Scratch,
    ) -> Option<f64> {
        let (d, big_n) = (self.d, self.big_n);
        let mut logs = LogSum::new();
        grad.iter_mut().for_each(|v| *v = 0.0);
        hess.clear();
        for i in 3..=big_n {
            if !self.free[i] {
                continue;
            }
            let g = h[i] - self.eta;
            if !(g > 0.0) {
                return None;
            }
            if VALUE {
                logs.push(g);
            }
            let ig = 1.0 / g;
            grad[i] += tau - ig;
            hess.add(i, i, ig * ig);
        }
        let w1 = hess.bw + 1;
        for k in 1..=big_n {
            let c = self.vel[k];
            if c == 0.0 {
                continue;
            }
            let g = h[k] + h[k + 1] + h[k + 2] - c;
            if !(g > 0.0) {
                return None;
            }
            if VALUE {
                logs.push(g);
            }
            let ig = 1.0 / g;
            let g2 = ig * ig;
            // Rows k..k+2 of the lower band, entries (a, b) for b = k..=a (offset a - b).
            for (r, a) in (k..k + 3).enumerate() {
                grad[a] -= ig;
                for e in &mut hess.data[a * w1..a * w1 + r + 1] {
                    *e += g2;
                }
            }
        }
        if self.limits.norm == Norm::Axis {
            let mut logs_v = VALUE.then_some(&mut logs);
            let done = match d {
                1 => self.accel_axis_derivs::<1>(h, grad, hess, &mut logs_v),
                2 => self.accel_axis_derivs::<2>(h, grad, hess, &mut logs_v),
                3 => self.accel_axis_derivs::<3>(h, grad, hess, &mut logs_v),
                4 => self.accel_axis_derivs::<4>(h, grad, hess, &mut logs_v),
                5 => self.accel_axis_derivs::<5>(h, grad, hess, &mut logs_v),
                6 => self.accel_axis_derivs::<6>(h, grad, hess, &mut logs_v),
                _ => self.accel_axis_derivs::<0>(h, grad, hess, &mut logs_v),
            };
            done?;
        } else {
            for k in 2..=big_n {
                if !self.accel[k] {
                    continue;
                }
                let ip = 1.0 / (h[k] + h[k + 1]);
                let i0 = 1.0 / (h[k - 1] + h[k] + h[k + 1]);
                let i1 = 1.0 / (h[k] + h[k + 1] + h[k + 2]);
                let (r0, r1) = (&self.dl[(k - 1) * d..k * d], &self.dl[k * d..(k + 1) * d]);
                let mut g = [0.0; 3];
                let mut hm: Sym3 = [0.0; 6];
                // psi = -ln q, q = 1 - sum r_a^2.
                let mut sum_sq = 0.0;
                let mut rsum = [0.0; 3]; // sum r grad r
                let mut rh2: Sym3 = [0.0; 6]; // sum (grad r grad r^T + r hess r)
                for a in 0..d {
                    if r0[a] == 0.0 && r1[a] == 0.0 {
                        continue;
                    }
                    let (r, rg, rh) = accel_form(r0[a], r1[a], ip, i0, i1);
                    sum_sq += r * r;
                    for u in 0..3 {
                        rsum[u] += r * rg[u];
                    }
                    accumulate(&mut rh2, 1.0, &rg, r, &rh);
                }
                let q = 1.0 - sum_sq;
                if !(q > 0.0) {
                    return None;
                }
                if VALUE {
                    logs.push(q);
                }
                let iq = 1.0 / q;
                for u in 0..3 {
                    g[u] = 2.0 * rsum[u] * iq;
                }
                let zero: Sym3 = [0.0; 6];
                accumulate(&mut hm, 4.0 * iq * iq, &rsum, 0.0, &zero);
                for (e, v) in hm.iter_mut().zip(rh2) {
                    *e += 2.0 * v * iq;
                }
                self.add_accel_window(k, g, &hm, grad, hess);
            }
        }
        if self.exact && !self.exact_derivs(h, grad, hess) {
            return None;
        }
        if let Some(beta) = &self.beta {
            if self.limits.norm == Norm::Axis {
                let mut k = 2;
                while k < big_n {
                    k += 1;
                    if !self.jerk[k] {
                        continue;
                    }
                    if d <= 8 && k < big_n && self.jerk[k + 1] {
                        // Spans `k` and `k + 1` in two lanes, then each one's factors and
                        // window in order (the same numbers and sums as one at a time).
                        let (g, hw) =
                            self.jerk_axis_pair(h, k, beta, VALUE.then_some(&mut logs))?;
                        let (g, hw) = (g.map(f64x2::to_array), hw.map(f64x2::to_array));
                        for l in 0..2 {
                            let (gl, hl) = (g.map(|v| v[l]), hw.map(|v| v[l]));
                            Self::add_window5(k + l, &gl, &hl, grad, hess);
                        }
                        k += 1;
                        continue;
                    }
                    let (g, hw) = self.jerk_axis_span(h, k, beta, VALUE.then_some(&mut logs))?;
                    Self::add_window5(k, &g, &hw, grad, hess);
                }
            } else {
                // Each acceleration point's r and its window derivatives once: the jerk terms
                // on spans k and k + 1 both read point k.
                scratch.jr.resize((big_n + 1) * d, 0.0);
                scratch.jg.resize((big_n + 1) * d, [0.0; 4]);
                scratch.jh.resize((big_n + 1) * d, [[0.0; 4]; 4]);
                for k in 2..=big_n {
                    let (ip, i0, i1) = Self::inv_forms(h, k);
                    for a in 0..d {
                        let (r, rg, rh) =
                            accel_form(self.dl[(k - 1) * d + a], self.dl[k * d + a], ip, i0, i1);
                        let (g4, h4) = window4(&rg, &rh);
                        scratch.jr[k * d + a] = r;
                        scratch.jg[k * d + a] = g4;
                        scratch.jh[k * d + a] = h4;
                    }
                }
                for k in 3..=big_n {
                    if self.jerk[k] && !self.add_jerk(h, k, beta, grad, hess, scratch) {
                        return None;
                    }
                }
            }
        }
        // Fixed intervals are not variables: clear their rows and columns.
        let (bw, w1) = (hess.bw, hess.bw + 1);
        for i in 0..grad.len() {
            if !self.free[i] {
                grad[i] = 0.0;
                hess.data[i * w1..(i + 1) * w1].fill(0.0);
                for b in 1..=bw.min(grad.len() - 1 - i) {
                    hess.data[(i + b) * w1 + b] = 0.0;
                }
            }
        }
        if !VALUE {
            return Some(0.0);
        }
        if !self.value_with_derivs() {
            // The exact velocity and Euclidean jerk terms' factors are formed differently here:
            // a separate value pass.
            let v = self.value(h);
            return v.is_finite().then_some(v);
        }
        let v = -logs.ln();
        Some(if v.is_nan() { f64::INFINITY } else { v })
    }

    /// The per-axis acceleration terms' part of the derivative pass (points `k = 2..=N` in
    /// order), their factors pushed to `logs` where given; `None` outside the domain. `D` axes
    /// known at compile time (the axis loops unroll), or `D = 0` for any number: the same
    /// operations in the same order.
    #[inline]
    fn accel_axis_derivs<const D: usize>(
        &self,
        h: &[f64],
        grad: &mut [f64],
        hess: &mut SymBanded,
        logs: &mut Option<&mut LogSum>,
    ) -> Option<()> {
        let mut last = (0, 0.0);
        let mut k = 2;
        while k <= self.big_n {
            if !self.accel[k] {
                k += 1;
                continue;
            }
            let forms = Self::inv_forms_after(h, k, &mut last);
            if k < self.big_n && self.accel[k + 1] {
                // Points `k` and `k + 1` together, then each one's factors and window in
                // order (the same numbers and sums as one at a time).
                let forms1 = Self::inv_forms_after(h, k + 1, &mut last);
                let (g, hm, prod) = self.accel_axis_pair_lanes::<D>(k, [forms, forms1])?;
                if let Some(logs) = logs.as_deref_mut() {
                    let prod = prod.to_array();
                    self.push_axis_point(logs, k, prod[0], forms);
                    self.push_axis_point(logs, k + 1, prod[1], forms1);
                }
                Self::add_accel_window_pair(k, &g, &hm, grad, hess);
                k += 2;
                continue;
            }
            let (g, hm, prod) = self.accel_axis_point::<D>(k, forms)?;
            if let Some(logs) = logs.as_deref_mut() {
                self.push_axis_point(logs, k, prod, forms);
            }
            self.add_accel_window(k, g, &hm, grad, hess);
            k += 1;
        }
        Some(())
    }

    /// [`Barrier::accel_axis_point`] of points `k` and `k + 1` at once, given their forms'
    /// inverses: lane 0 is point `k`, lane 1 point `k + 1`, each lane the same operations in
    /// the same order as one point alone (so the same numbers), written as two-lane arrays
    /// that the compiler packs into vector instructions. `None` if either point has some
    /// `|r_a| >= 1`.
    #[inline(always)]
    fn accel_axis_pair_lanes<const D: usize>(
        &self,
        k: usize,
        forms: [(f64, f64, f64); 2],
    ) -> Option<([f64x2; 3], [f64x2; 6], f64x2)> {
        let d = if D == 0 { self.d } else { D };
        let rows = &self.dl[(k - 1) * d..][..3 * d];
        let ip = f64x2::new([forms[0].0, forms[1].0]);
        let i0 = f64x2::new([forms[0].1, forms[1].1]);
        let i1 = f64x2::new([forms[0].2, forms[1].2]);
        let (one, two) = (f64x2::splat(1.0), f64x2::splat(2.0));
        let mut prod = one;
        let mut sums = [f64x2::splat(0.0); 9];
        let mut ok = true;
        for a in 0..d {
            let u0 = f64x2::new([rows[a], rows[d + a]]) * i0;
            let u1 = f64x2::new([rows[d + a], rows[2 * d + a]]) * i1;
            let r = (u1 - u0) * ip;
            let rr = r * r;
            let q = one - rr;
            let qa = q.to_array();
            ok &= qa[0] > 0.0 && qa[1] > 0.0;
            prod *= q;
            let iq = one / q;
            let d1p = two * r * iq;
            let d2p = two * (one + rr) * iq * iq;
            sums[0] += d1p * r;
            sums[1] += d1p * u0;
            sums[2] += d1p * u1;
            let (e_r, e_0, e_1) = (d2p * r, d2p * u0, d2p * u1);
            sums[3] += e_r * r;
            sums[4] += e_r * u0;
            sums[5] += e_r * u1;
            sums[6] += e_0 * u0;
            sums[7] += e_0 * u1;
            sums[8] += e_1 * u1;
        }
        if !ok {
            return None;
        }
        let [a_r, a_0, a_1, b_rr, b_r0, b_r1, b_00, b_01, b_11] = sums;
        let ip2 = ip * ip;
        let g = [-ip * a_r, i0 * ip * a_0, -i1 * ip * a_1];
        let hm = [
            ip2 * (b_rr + two * a_r),
            -i0 * ip2 * (b_r0 + a_0),
            i1 * ip2 * (b_r1 + a_1),
            i0 * i0 * ip * (ip * b_00 - two * a_0),
            -i0 * i1 * ip2 * b_01,
            i1 * i1 * ip * (ip * b_11 + two * a_1),
        ];
        Some((g, hm, prod))
    }

    /// [`Barrier::accel_axis_pair_lanes`] as one result per point (lane).
    #[cfg(test)]
    fn accel_axis_pair<const D: usize>(
        &self,
        k: usize,
        forms: [(f64, f64, f64); 2],
    ) -> Option<[([f64; 3], Sym3, f64); 2]> {
        let (g, hm, prod) = self.accel_axis_pair_lanes::<D>(k, forms)?;
        let (g, hm, prod) = (
            g.map(f64x2::to_array),
            hm.map(f64x2::to_array),
            prod.to_array(),
        );
        let lane = |l: usize| (g.map(|v| v[l]), hm.map(|v| v[l]), prod[l]);
        Some([lane(0), lane(1)])
    }

    /// [`Barrier::add_accel_window`] of points `k` (lane 0) and then `k + 1` (lane 1), their
    /// windows formed in two lanes (the same sums in the same order as two calls).
    #[inline(always)]
    fn add_accel_window_pair(
        k: usize,
        g: &[f64x2; 3],
        hm: &[f64x2; 6],
        grad: &mut [f64],
        hess: &mut SymBanded,
    ) {
        let (gw, hw) = window4(g, hm);
        let w1 = hess.bw + 1;
        for l in 0..2 {
            for w in 0..4 {
                let iw = k - 1 + l + w;
                grad[iw] += gw[w].to_array()[l];
                let row = &mut hess.data[iw * w1..iw * w1 + w + 1];
                for (v, hv) in hw[w].iter().enumerate().take(w + 1) {
                    row[w - v] += hv.to_array()[l];
                }
            }
        }
    }

    /// The per-axis acceleration terms of point `k`, `sum_a -ln(1 - r_a^2)`: their gradient and
    /// Hessian in the forms `(P, S_{k-1}, S_k)` (given as their inverses `(ip, i0, i1)`), and the
    /// product of the factors `q_a` in axis order (as [`Barrier::value`] forms it), or `None` if
    /// some `|r_a| >= 1`.
    ///
    /// With `u0 = D_{k-1} / (lim S_{k-1})`, `u1 = D_k / (lim S_k)`, `r = (u1 - u0) / P`,
    /// `psi' = 2 r / q`, `psi'' = 2 (1 + r^2) / q^2` (`q = 1 - r^2`), the gradient of `r` is
    /// `(-r, u0 / S_{k-1}, -u1 / S_k) / P` and its Hessian (packed as [`Sym3`])
    /// `(2 r / P^2, -u0 / (S_{k-1} P^2), u1 / (S_k P^2), -2 u0 / (S_{k-1}^2 P), 0,
    /// 2 u1 / (S_k^2 P))`, so the sums over the axes need only nine running sums:
    /// `A_x = sum psi' x` and `B_xy = sum psi'' x y` for `x, y` in `(r, u0, u1)`.
    #[inline(always)]
    fn accel_axis_point<const D: usize>(
        &self,
        k: usize,
        (ip, i0, i1): (f64, f64, f64),
    ) -> Option<([f64; 3], Sym3, f64)> {
        let d = if D == 0 { self.d } else { D };
        let (dl0, dl1) = (&self.dl[(k - 1) * d..][..d], &self.dl[k * d..][..d]);
        let mut prod = 1.0;
        let (mut a_r, mut a_0, mut a_1) = (0.0, 0.0, 0.0);
        let (mut b_rr, mut b_r0, mut b_r1, mut b_00, mut b_01, mut b_11) =
            (0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
        let mut ok = true;
        for (&l0, &l1) in dl0.iter().zip(dl1) {
            let u0 = l0 * i0;
            let u1 = l1 * i1;
            let r = (u1 - u0) * ip;
            let q = 1.0 - r * r;
            ok &= q > 0.0;
            prod *= q;
            let iq = 1.0 / q;
            let d1p = 2.0 * r * iq;
            let d2p = 2.0 * (1.0 + r * r) * iq * iq;
            a_r += d1p * r;
            a_0 += d1p * u0;
            a_1 += d1p * u1;
            let (e_r, e_0, e_1) = (d2p * r, d2p * u0, d2p * u1);
            b_rr += e_r * r;
            b_r0 += e_r * u0;
            b_r1 += e_r * u1;
            b_00 += e_0 * u0;
            b_01 += e_0 * u1;
            b_11 += e_1 * u1;
        }
        if !ok {
            return None;
        }
        let ip2 = ip * ip;
        Some((
            [-ip * a_r, i0 * ip * a_0, -i1 * ip * a_1],
            [
                ip2 * (b_rr + 2.0 * a_r),
                -i0 * ip2 * (b_r0 + a_0),
                i1 * ip2 * (b_r1 + a_1),
                i0 * i0 * ip * (ip * b_00 - 2.0 * a_0),
                -i0 * i1 * ip2 * b_01,
                i1 * i1 * ip * (ip * b_11 + 2.0 * a_1),
            ],
            prod,
        ))
    }

    /// [`Barrier::jerk_axis_span`] of spans `k` (lane 0) and `k + 1` (lane 1) at once, for at
    /// most 8 axes: each lane the operations of one span in the one-span order, the factors
    /// pushed to `logs` span `k`'s first (in axis order), so the same numbers and sums as two
    /// calls; `None` if either span has some `|dr_a| >= w_a`.
    #[inline(always)]
    fn jerk_axis_pair(
        &self,
        h: &[f64],
        k: usize,
        beta: &[f64],
        logs: Option<&mut LogSum>,
    ) -> Option<([f64x2; 5], [f64x2; 15])> {
        let d = self.d;
        debug_assert!(d <= 8);
        let inv = |a: f64, b: f64| f64x2::splat(1.0) / f64x2::new([a, b]);
        let ip0 = inv(h[k - 1] + h[k], h[k] + h[k + 1]);
        let ip1 = inv(h[k] + h[k + 1], h[k + 1] + h[k + 2]);
        let is0 = inv(h[k - 2] + h[k - 1] + h[k], h[k - 1] + h[k] + h[k + 1]);
        let is1 = inv(h[k - 1] + h[k] + h[k + 1], h[k] + h[k + 1] + h[k + 2]);
        let is2 = inv(h[k] + h[k + 1] + h[k + 2], h[k + 1] + h[k + 2] + h[k + 3]);
        let wk = f64x2::new([h[k], h[k + 1]]);
        let rows = &self.dl[(k - 2) * d..(k + 2) * d];
        let zero = f64x2::splat(0.0);
        let (one, two, minus_two, minus_four) = (
            f64x2::splat(1.0),
            f64x2::splat(2.0),
            f64x2::splat(-2.0),
            f64x2::splat(-4.0),
        );
        let mut gz = [zero; 3];
        let mut qz = [zero; 6];
        let mut cz = [zero; 3];
        let (mut sw, mut sww) = (zero, zero);
        let mut qs = [[0.0f64; 2]; 8];
        let mut ok = true;
        for a in 0..d {
            let row = |r: usize| f64x2::new([rows[r * d + a], rows[(r + 1) * d + a]]);
            let z = [row(0) * is0, row(1) * is1, row(2) * is2];
            let dr = (z[2] - z[1]) * ip1 - (z[1] - z[0]) * ip0;
            let b = f64x2::splat(beta[a]);
            let w = b * wk;
            let q = (w - dr) * (w + dr);
            let (qa, wa, da) = (q.to_array(), w.to_array(), dr.abs().to_array());
            ok &= qa[0] > 0.0 && wa[0] > da[0] && qa[1] > 0.0 && wa[1] > da[1];
            qs[a] = qa;
            let iq = one / q;
            let f1 = two * dr * iq;
            let f2 = two * (w * w + dr * dr) * iq * iq;
            let fx = minus_four * dr * w * iq * iq * b;
            sw += minus_two * w * iq * b;
            sww += f2 * b * b;
            for j in 0..3 {
                gz[j] += f1 * z[j];
                cz[j] += fx * z[j];
            }
            let (e0, e1, e2) = (f2 * z[0], f2 * z[1], f2 * z[2]);
            qz[0] += e0 * z[0];
            qz[1] += e0 * z[1];
            qz[2] += e0 * z[2];
            qz[3] += e1 * z[1];
            qz[4] += e1 * z[2];
            qz[5] += e2 * z[2];
        }
        if !ok {
            return None;
        }
        if let Some(logs) = logs {
            for l in 0..2 {
                for q in &qs[..d] {
                    logs.push(q[l]);
                }
            }
        }
        Some(jerk_window(
            gz,
            qz,
            cz,
            (sw, sww),
            [ip0, ip1],
            [is0, is1, is2],
        ))
    }

    /// The per-axis jerk terms of span `k`, `sum_a -ln(w_a^2 - dr_a^2)` (`w_a = beta_a h_k`,
    /// `dr_a = r_{k,a} - r_{k-1,a}`): their gradient and Hessian (lower triangle, packed as
    /// [`L5`]) in the window `h_{k-2}..h_{k+2}`, or `None` if some `|dr_a| >= w_a`. With
    /// `logs`, each axis's factor `q_a = (w_a - dr_a)(w_a + dr_a)` is pushed there too, in axis
    /// order: the number [`Barrier::value`] forms (its `r_k - r_{k-1}` is this `dr`, the same
    /// operations on the same forms).
    ///
    /// With `A = D_{k-2} / (lim S_{k-2})`, `B = D_{k-1} / (lim S_{k-1})`, `C = D_k / (lim S_k)`,
    /// `dr = (C - B) / P_k - (B - A) / P_{k-1}` is linear in `z = (A, B, C)` once the five forms
    /// `F = (P_{k-1}, P_k, S_{k-2}, S_{k-1}, S_k)` are fixed, and so are its gradient `M z` and
    /// Hessian `sum_j z_j H_j` in `F` (`M`, `H_j` depend on `F` only). With `psi = -ln q`,
    /// `q = w^2 - dr^2`: `psi_dr = 2 dr / q`, `psi_w = -2 w / q`,
    /// `psi_dr,dr = psi_w,w = 2 (w^2 + dr^2) / q^2`, `psi_dr,w = -4 dr w / q^2`, so the sums
    /// over the axes need only fourteen running sums (`sum psi_dr z`, `sum psi_dr,dr z z^T`,
    /// `sum psi_dr,w beta z`, `sum psi_w beta`, `sum psi_w,w beta^2`); the form-space result
    /// (with `W = h_k` as a sixth form) is mapped to the window once per span.
    #[inline(always)]
    fn jerk_axis_span(
        &self,
        h: &[f64],
        k: usize,
        beta: &[f64],
        mut logs: Option<&mut LogSum>,
    ) -> Option<([f64; 5], L5)> {
        let d = self.d;
        let ip0 = 1.0 / (h[k - 1] + h[k]);
        let ip1 = 1.0 / (h[k] + h[k + 1]);
        let is0 = 1.0 / (h[k - 2] + h[k - 1] + h[k]);
        let is1 = 1.0 / (h[k - 1] + h[k] + h[k + 1]);
        let is2 = 1.0 / (h[k] + h[k + 1] + h[k + 2]);
        let wk = h[k];
        let (dl0, dl1, dl2) = (
            &self.dl[(k - 2) * d..(k - 1) * d],
            &self.dl[(k - 1) * d..k * d],
            &self.dl[k * d..(k + 1) * d],
        );
        let mut gz = [0.0f64; 3];
        let mut qz = [0.0f64; 6]; // (AA, AB, AC, BB, BC, CC)
        let mut cz = [0.0f64; 3];
        let (mut sw, mut sww) = (0.0f64, 0.0f64);
        let mut ok = true;
        for a in 0..d {
            let z = [dl0[a] * is0, dl1[a] * is1, dl2[a] * is2];
            let dr = (z[2] - z[1]) * ip1 - (z[1] - z[0]) * ip0;
            let b = beta[a];
            let w = b * wk;
            let q = (w - dr) * (w + dr);
            ok &= q > 0.0 && w > dr.abs();
            if let Some(logs) = logs.as_mut() {
                logs.push(q);
            }
            let iq = 1.0 / q;
            let f1 = 2.0 * dr * iq;
            let f2 = 2.0 * (w * w + dr * dr) * iq * iq;
            let fx = -4.0 * dr * w * iq * iq * b;
            sw += -2.0 * w * iq * b;
            sww += f2 * b * b;
            for j in 0..3 {
                gz[j] += f1 * z[j];
                cz[j] += fx * z[j];
            }
            let (e0, e1, e2) = (f2 * z[0], f2 * z[1], f2 * z[2]);
            qz[0] += e0 * z[0];
            qz[1] += e0 * z[1];
            qz[2] += e0 * z[2];
            qz[3] += e1 * z[1];
            qz[4] += e1 * z[2];
            qz[5] += e2 * z[2];
        }
        if !ok {
            return None;
        }
        Some(jerk_window(
            gz,
            qz,
            cz,
            (sw, sww),
            [ip0, ip1],
            [is0, is1, is2],
        ))
    }

    /// Adds a window gradient `g` and lower-triangle Hessian `hw` of a jerk term of span `k`
    /// (window `h_{k-2}..h_{k+2}`; half-bandwidth 4). Rows of fixed intervals are added too and
    /// cleared by `derivs` at the end.
    #[inline(always)]
    fn add_window5(k: usize, g: &[f64; 5], hw: &L5, grad: &mut [f64], hess: &mut SymBanded) {
        let w1 = hess.bw + 1;
        debug_assert!(hess.bw >= 4);
        for u in 0..5 {
            let iu = k - 2 + u;
            grad[iu] += g[u];
            let base = u * (u + 1) / 2;
            let row = &mut hess.data[iu * w1..iu * w1 + u + 1];
            for v in 0..=u {
                row[u - v] += hw[base + v];
            }
        }
    }

    /// Adds the barrier of the Euclidean jerk constraint on span `k` (window
    /// `h_{k-2}..h_{k+2}`): `-ln(w^2 - |dr|^2)`, `w = beta h_k`, `dr = r_k - r_{k-1}` (per-axis
    /// bounds: [`Barrier::jerk_axis_span`]).
    /// Lower triangles only (`L5` packs `(u, v)`, `v <= u`, at `u (u + 1) / 2 + v`).
    fn add_jerk(
        &self,
        h: &[f64],
        k: usize,
        beta: &[f64],
        grad: &mut [f64],
        hess: &mut SymBanded,
        cache: &Scratch,
    ) -> bool {
        let d = self.d;
        let mut g = [0.0; 5];
        let mut hw: L5 = [0.0; 15];
        // Accumulators: sum dr grad dr, sum (grad dr grad dr^T + dr hess dr), sum dr^2.
        let mut eg = [0.0; 5];
        let mut eh: L5 = [0.0; 15];
        let mut esum = 0.0;
        for a in 0..d {
            let (dl0, dl1, dl2) = (
                self.dl[(k - 2) * d + a],
                self.dl[(k - 1) * d + a],
                self.dl[k * d + a],
            );
            if dl0 == 0.0 && dl1 == 0.0 && dl2 == 0.0 {
                continue;
            }
            let (r1, g1, h1) = (
                cache.jr[k * d + a],
                &cache.jg[k * d + a],
                &cache.jh[k * d + a],
            );
            let (r0, g0, h0) = (
                cache.jr[(k - 1) * d + a],
                &cache.jg[(k - 1) * d + a],
                &cache.jh[(k - 1) * d + a],
            );
            // dr = r_k - r_{k-1}: r_k on window positions 1..=4, r_{k-1} on 0..=3.
            let dr = r1 - r0;
            let mut gd = [0.0; 5];
            for w in 0..4 {
                gd[w + 1] += g1[w];
                gd[w] -= g0[w];
            }
            let hd = |u: usize, v: usize| -> f64 {
                let mut x = 0.0;
                if u >= 1 && v >= 1 {
                    x += h1[u - 1][v - 1];
                }
                if u <= 3 && v <= 3 {
                    x -= h0[u][v];
                }
                x
            };
            esum += dr * dr;
            let mut idx = 0;
            for u in 0..5 {
                eg[u] += dr * gd[u];
                for v in 0..=u {
                    eh[idx] += gd[u] * gd[v] + dr * hd(u, v);
                    idx += 1;
                }
            }
        }
        let w = beta[0] * h[k];
        let q = w * w - esum;
        if !(q > 0.0) {
            return false;
        }
        let iq = 1.0 / q;
        let mut gq = [0.0; 5];
        for u in 0..5 {
            gq[u] = -2.0 * eg[u];
        }
        gq[2] += 2.0 * w * beta[0];
        let mut idx = 0;
        for u in 0..5 {
            g[u] = -gq[u] * iq;
            for v in 0..=u {
                let mut hq = -2.0 * eh[idx];
                if u == 2 && v == 2 {
                    hq += 2.0 * beta[0] * beta[0];
                }
                hw[idx] = (gq[u] * gq[v] * iq - hq) * iq;
                idx += 1;
            }
        }
        Self::add_window5(k, &g, &hw, grad, hess);
        true
    }
}

/// Minimises the duration over the intervals `h_3..=h_N` of `state` jointly (problem (8)) by the
/// barrier method described in the module docs. `frozen[i]` (indexed like `h`) keeps interval
/// `i` fixed.
///
/// Precondition: the state is feasible (every ratio `<= 1`, every interval `>= eta`).
/// Guarantee: `state.h` is replaced only by intervals that are exactly feasible by
/// [`all_ratios`] and at least `eta`, with a shorter duration (the last iterate, else the
/// newest centre of the path that is); otherwise it is unchanged.
pub fn optimize_intervals(
    state: &mut KnotState,
    limits: &Limits,
    eta: f64,
    frozen: &[bool],
    opts: &BarrierOptions,
) -> BarrierOutcome {
    let mut out = BarrierOutcome::default();
    let big_n = state.big_n();
    let n = big_n + 4;
    let duration0 = state.duration();
    // With the exact velocity bound and the Euclidean norm the barrier bounds the velocity
    // through the control polygon (conservative), which the state may exceed: stretch the
    // start until it holds. Per axis the barrier has the exact bound itself.
    let mut stretch = 1.0;
    if limits.exact_velocity && !exact_in_barrier(limits) {
        let poly = Limits {
            exact_velocity: false,
            ..limits.clone()
        };
        let (rv, _) = all_ratios(&state.x, &state.h, state.d, &poly);
        if !rv.is_finite() || (rv > 1.0 && frozen.iter().any(|&f| f)) {
            return out;
        }
        stretch = rv.max(1.0);
    }
    let mut h: Vec<f64> = state
        .h
        .iter()
        .map(|v| v * stretch * (1.0 + opts.start_slack))
        .collect();
    let candidates = {
        let bar = Barrier::new(state, limits, eta, frozen);
        if !bar.free.iter().any(|&f| f) {
            return out;
        }
        for i in 0..n {
            if !bar.free[i] {
                h[i] = state.h[i];
            }
        }
        let m = bar.terms as f64;
        let mut grad = vec![0.0; n];
        let bw = if bar.beta.is_some() || bar.exact {
            4
        } else {
            3
        };
        let mut hess = SymBanded::zeros(n, bw);
        let mut factor = SymBanded::zeros(n, bw);
        let mut dir = vec![0.0; n];
        let mut trial = h.clone();
        let mut scratch = Scratch::default();
        // The first weight puts the barrier's gap at INITIAL_GAP of the duration.
        let mut tau = m / (duration0 * INITIAL_GAP);
        let mut value = bar.value(&h);
        out.evaluations += 1;
        if !value.is_finite() {
            return out;
        }
        let mut stalled = false;
        let mut last_delta = 0.0;
        let mut first_after_growth = false;
        // The iterate after each centring, newest last: the fallbacks of the exact check.
        let mut centres: Vec<Vec<f64>> = Vec::new();
        'outer: loop {
            // Centring: Newton steps on phi_tau until the decrement is small (or, inexactly, after
            // MAX_CENTRING steps: a nearly flat direction can make Newton's progress linear);
            // small is CENTRED at the weight that meets the gap target (judged from the
            // duration as the centring starts) or the largest one, CENTRED_PATH before it.
            let last_weight = m / tau <= opts.gap * h.iter().sum::<f64>() || tau >= opts.max_tau;
            let centred = if last_weight {
                CENTRED
            } else {
                opts.centred_path
            };
            // Whether `grad` and `hess` already hold the derivatives at `h` for this `tau`
            // (the line search's fused pass).
            let mut fresh = false;
            for round in 0..MAX_CENTRING {
                if out.newton_steps >= opts.max_newton {
                    break 'outer;
                }
                if !fresh {
                    if !bar.derivs(&h, tau, &mut grad, &mut hess, &mut scratch) {
                        break 'outer;
                    }
                    out.evaluations += 1;
                }
                for i in 0..n {
                    if !bar.free[i] {
                        hess.add(i, i, 1.0);
                        grad[i] = 0.0;
                    }
                }
                if !newton_direction(&hess, &mut factor, &grad, &mut dir, &mut last_delta, false) {
                    break 'outer;
                }
                out.newton_steps += 1;
                let slope: f64 = grad.iter().zip(&dir).map(|(g, p)| g * p).sum();
                if !(slope < 0.0) {
                    break;
                }
                let dir_sum: f64 = (0..n).filter(|&i| bar.free[i]).map(|i| dir[i]).sum();
                // After `tau` grew, the Newton step from the old centre is `TAU_GROWTH` times the
                // tangent of the central path in `mu = 1 / tau`, which predicts the new centre far
                // better: start the line search there.
                let alpha0 = if first_after_growth {
                    1.0 / TAU_GROWTH
                } else {
                    1.0
                };
                first_after_growth = false;
                // Another step follows at this weight unless this one ends the centring (the
                // decrement test below) or a cap does: then the line search also computes
                // its derivatives.
                let another = bar.value_with_derivs()
                    && -slope >= centred
                    && round + 1 < MAX_CENTRING
                    && out.newton_steps < opts.max_newton;
                let step = bar.line_search(
                    (&mut h, &mut trial, &mut value),
                    &dir,
                    (tau, dir_sum),
                    slope,
                    alpha0,
                    &mut out.evaluations,
                    another.then_some((&mut grad[..], &mut hess, &mut scratch)),
                );
                fresh = another && step.is_some();
                if step.is_none_or(|alpha| alpha < 1e-12) {
                    // No representable progress (the value is rounded at this weight).
                    stalled = true;
                    break;
                }
                if -slope < centred {
                    break;
                }
            }
            let duration: f64 = h.iter().sum();
            centres.push(h.clone());
            if m / tau <= opts.gap * duration {
                out.converged = true;
                break;
            }
            if stalled {
                // Rounding ended the path; still converged if the gap is small.
                out.converged = m / tau <= STALLED_GAP * duration;
                break;
            }
            if tau >= opts.max_tau {
                out.converged = true;
                break;
            }
            tau *= TAU_GROWTH;
            first_after_growth = true;
        }
        out.tau = tau;
        if centres.last() != Some(&h) {
            centres.push(h);
        }
        centres
    };
    // Accept only an exactly feasible, shorter result: the last iterate, or where it fails the
    // exact check the newest centre that passes it. Near the bounds (a large weight) the barrier
    // keeps every term positive by its own rounding, which can leave a ratio an ulp above 1 by
    // `all_ratios`' (a 6,574-point stream's 19.10 s iterate failed by 2e-16 and the plan fell
    // back to 92.5 s).
    for cand in candidates.into_iter().rev() {
        let duration: f64 = cand.iter().sum();
        let floor_ok = (3..=big_n).all(|i| cand[i] >= eta);
        if !(floor_ok && duration < duration0) {
            continue;
        }
        let (rv, ra) = all_ratios(&state.x, &cand, state.d, limits);
        if rv <= 1.0 && ra <= 1.0 {
            state.h = cand;
            out.improved = true;
            break;
        }
    }
    out
}

/// What [`track_intervals`] did.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TrackOutcome {
    /// Newton steps taken.
    pub newton_steps: usize,
    /// Barrier (and derivative) evaluations, line search included.
    pub evaluations: u64,
    /// The start was strictly inside every constraint touching a variable (else nothing ran).
    pub strict: bool,
    /// The last step's Newton decrement was below [`CENTRED`].
    pub centred: bool,
    /// The intervals changed.
    pub moved: bool,
}

/// At most `max_steps` steps on `phi_tau` over the intervals `h_lo..=h_hi` of the spline with
/// control points `x` (`d` per row) and intervals `h_state` (the others fixed; constraints on
/// fixed intervals only are left out), from the intervals as they are: the online planner's
/// warm-started barrier (one weight, no path following). The steps solve the proximal Newton
/// system `(H + proximal diag(1/h^2)) p = -g` ([`TRACK_PROXIMAL`]), and far from the centre (decrement
/// `lambda > 1`) the line search starts at the damped step `1 / (1 + lambda)`. `last_delta` is
/// the inertia correction that worked last (kept by the caller across calls, so that an
/// indefinite Hessian does not retry every shift from zero); `work` holds the buffers.
///
/// Precondition: every interval `>= eta`; the spline is feasible.
/// Guarantee: `h_state` changes only to intervals strictly inside every barrier term, `>= eta`
/// and exactly feasible (each accepted step keeps the barrier finite; every constraint that
/// reads a changed interval is checked again on the result by [`ratios_between`]). If the start
/// is not strictly inside (some term at or beyond its bound), nothing runs and `strict` is
/// false.
#[allow(clippy::too_many_arguments)]
pub fn track_intervals(
    x: &[f64],
    h_state: &mut [f64],
    d: usize,
    limits: &Limits,
    eta: f64,
    (lo, hi): (usize, usize),
    (tau, proximal): (f64, f64),
    max_steps: usize,
    last_delta: &mut f64,
    work: &mut TrackWork,
) -> TrackOutcome {
    let mut out = TrackOutcome::default();
    let big_n = x.len() / d - 1;
    let n = big_n + 4;
    debug_assert_eq!(h_state.len(), n);
    reset(&mut work.frozen, n, false);
    for (i, f) in work.frozen.iter_mut().enumerate() {
        *f = i < lo || i > hi;
    }
    let bar = Barrier::from_parts(
        x,
        d,
        limits,
        eta,
        &work.frozen,
        std::mem::take(&mut work.bufs),
    );
    let TrackWork {
        h,
        trial,
        grad,
        dir,
        hess,
        factor,
        scratch,
        ..
    } = work;
    if !bar.free.iter().any(|&f| f) {
        out.strict = true;
        out.centred = true;
        work.bufs = bar.into_buffers();
        return out;
    }
    h.clear();
    h.extend_from_slice(h_state);
    // The start's value comes with the first derivative pass (the same number as `value`).
    let mut value = if max_steps == 0 {
        out.evaluations += 1;
        bar.value(h)
    } else {
        f64::NAN
    };
    if max_steps > 0 || value.is_finite() {
        let bw = if bar.beta.is_some() || bar.exact {
            4
        } else {
            3
        };
        hess.reset(n, bw);
        reset(grad, n, 0.0);
        reset(dir, n, 0.0);
        trial.clear();
        trial.extend_from_slice(h);
        out.strict = value.is_finite();
        for step in 0..max_steps {
            if step == 0 {
                match bar.derivs_and_value(h, tau, grad, hess, scratch) {
                    Some(v) if v.is_finite() => {
                        value = v;
                        out.strict = true;
                    }
                    _ => break,
                }
            } else if !bar.derivs(h, tau, grad, hess, scratch) {
                break;
            }
            out.evaluations += 1;
            for i in 0..n {
                if !bar.free[i] {
                    hess.add(i, i, 1.0);
                    grad[i] = 0.0;
                } else {
                    hess.add(i, i, proximal / (h[i] * h[i]));
                }
            }
            if !newton_direction(hess, factor, grad, dir, last_delta, true) {
                break;
            }
            out.newton_steps += 1;
            let slope: f64 = grad.iter().zip(dir.iter()).map(|(g, p)| g * p).sum();
            if !(slope < 0.0) || -slope < CENTRED {
                // Centred already: a step would not change the plan measurably.
                out.centred = true;
                break;
            }
            let dir_sum: f64 = (0..n).filter(|&i| bar.free[i]).map(|i| dir[i]).sum();
            // Far from the centre (Newton decrement `lambda > 1`) the damped Newton step
            // `1 / (1 + lambda)` of self-concordant barriers: the full step would leave the
            // domain and the line search would halve it about `log2 lambda` times.
            let lambda = (-slope).sqrt();
            let alpha0 = if lambda > 1.0 {
                1.0 / (1.0 + lambda)
            } else {
                1.0
            };
            // No fused derivative pass here: measured on the online latency stream (6-D, 3,000
            // points) it cost 1.7% more instructions (the tracking's line searches reject more
            // trial points inside the linear terms than the barrier's do).
            let step = bar.line_search(
                (h, trial, &mut value),
                dir,
                (tau, dir_sum),
                slope,
                alpha0,
                &mut out.evaluations,
                None,
            );
            if step.is_none() {
                break;
            }
            out.moved = true;
        }
    }
    if out.moved {
        // Only constraints reading a changed interval can have changed: velocity points
        // `k = lo-2..=hi` (`S_k` reads `h_k..h_{k+2}`), acceleration points `k = lo-2..=hi+1`
        // (`h_{k-1}..h_{k+2}`), jerk spans `k = lo-2..=hi+2`; the others hold by the
        // precondition.
        let floor_ok = (lo.max(3)..=hi.min(big_n)).all(|i| h[i] >= eta);
        let (k_lo, k_hi) = (lo.saturating_sub(2).max(1), (hi + 1).min(big_n));
        reset(&mut work.check, 4 * d, 0.0);
        let within = ratios_below(x, h, d, limits, (k_lo, k_hi), 1.0, true, &mut work.check);
        let rj = jerk_ratio_between(x, h, d, limits, k_lo.max(3), (hi + 2).min(big_n));
        if floor_ok && within && rj <= 1.0 {
            h_state.copy_from_slice(h);
        } else {
            out.moved = false;
        }
    }
    work.bufs = bar.into_buffers();
    out
}

/// The reusable buffers of [`track_intervals`] (the online planner calls it twice a push).
#[derive(Debug, Clone, Default)]
pub struct TrackWork {
    bufs: BarrierBuffers,
    frozen: Vec<bool>,
    h: Vec<f64>,
    trial: Vec<f64>,
    grad: Vec<f64>,
    dir: Vec<f64>,
    hess: SymBanded,
    factor: SymBanded,
    scratch: Scratch,
    /// Scratch of the exact re-check.
    check: Vec<f64>,
}

/// Newton direction `-H^{-1} g`. An indefinite `H` (the constraints are not convex) is shifted
/// to `H + delta diag(|H|)`, `delta` growing fourfold from a quarter of the last shift that
/// worked (kept in `last_delta`), as inertia-correcting interior-point codes do. With `warm`
/// (the online planner's tracking, whose consecutive Hessians mostly need a similar shift) the
/// first try is that quarter itself rather than no shift.
fn newton_direction(
    hess: &SymBanded,
    factor: &mut SymBanded,
    grad: &[f64],
    dir: &mut [f64],
    last_delta: &mut f64,
    warm: bool,
) -> bool {
    let mut delta = if warm && *last_delta > 1e-10 {
        TRACK_SHIFT_WARM * *last_delta
    } else {
        0.0
    };
    loop {
        if hess.cholesky_scaled_into(0.0, delta, factor) {
            break;
        }
        delta = if delta == 0.0 {
            (0.25 * *last_delta).max(1e-10)
        } else {
            delta * 4.0
        };
        if delta > 1e6 {
            return false;
        }
    }
    *last_delta = delta;
    for (p, g) in dir.iter_mut().zip(grad) {
        *p = -g;
    }
    factor.solve_factored(dir);
    dir.iter().all(|v| v.is_finite())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::paths;
    use crate::plan::{dedupe_points, initial_intervals, tripled_control_points};

    fn state_for(pts: &[f64], d: usize, limits: &Limits) -> KnotState {
        let (kept, _, _) = dedupe_points(pts, d).unwrap();
        let (x, origin) = tripled_control_points(&kept, d);
        let h = initial_intervals(&x, d, limits, 0.005).unwrap();
        KnotState::new(x, h, d, origin)
    }

    /// The two-lane kernels of the acceleration terms (points `k` and `k + 1` at once) give,
    /// bit for bit, what the one-point kernels give for each point, for 1-10 axes (the fixed
    /// kernels and the general loop): the derivative pass's gradient, Hessian and product of
    /// factors (and their windows added to a gradient and a band), the value pass's product,
    /// and `None` exactly where either point has a
    /// factor at or below zero (intervals shrunk until some `|r_a| >= 1`, NaN entries).
    #[test]
    fn two_lane_accel_kernels_equal_one_point_kernels() {
        fn check<const D: usize>(bar: &Barrier, h: &[f64], trial: usize) -> usize {
            let mut outside = 0;
            for k in 2..bar.big_n {
                let f0 = Barrier::inv_forms(h, k);
                let f1 = Barrier::inv_forms(h, k + 1);
                let one = [
                    bar.accel_axis_point::<D>(k, f0),
                    bar.accel_axis_point::<D>(k + 1, f1),
                ];
                let pair = bar.accel_axis_pair::<D>(k, [f0, f1]);
                match (pair, one) {
                    (Some(p), [Some(a), Some(b)]) => {
                        for (got, want) in p.iter().zip([a, b]) {
                            let bits = |v: &([f64; 3], Sym3, f64)| {
                                let mut out: Vec<u64> = v.0.iter().map(|x| x.to_bits()).collect();
                                out.extend(v.1.iter().map(|x| x.to_bits()));
                                out.push(v.2.to_bits());
                                out
                            };
                            assert_eq!(bits(got), bits(&want), "trial {trial} k {k} D {D}");
                        }
                        // The two windows added in lanes equal two one-point additions.
                        let (g2, hm2, _) = bar.accel_axis_pair_lanes::<D>(k, [f0, f1]).unwrap();
                        let n = bar.big_n + 4;
                        let mut grad: Vec<f64> = (0..n).map(|i| (i as f64).sin()).collect();
                        let mut hess = SymBanded::zeros(n, 3);
                        for (i, v) in hess.data.iter_mut().enumerate() {
                            *v = (i as f64 * 0.37).cos();
                        }
                        let (mut grad1, mut hess1) = (grad.clone(), hess.clone());
                        Barrier::add_accel_window_pair(k, &g2, &hm2, &mut grad, &mut hess);
                        bar.add_accel_window(k, a.0, &a.1, &mut grad1, &mut hess1);
                        bar.add_accel_window(k + 1, b.0, &b.1, &mut grad1, &mut hess1);
                        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                        assert_eq!(bits(&grad), bits(&grad1), "trial {trial} k {k} D {D}");
                        assert_eq!(bits(&hess.data), bits(&hess1.data), "trial {trial} k {k}");
                    }
                    (None, [a, b]) => {
                        assert!(a.is_none() || b.is_none(), "trial {trial} k {k} D {D}");
                        outside += 1;
                    }
                    (Some(_), _) => panic!("trial {trial} k {k} D {D}: pair inside, a point not"),
                }
                let vone = [
                    bar.accel_value_point::<D>(k, f0),
                    bar.accel_value_point::<D>(k + 1, f1),
                ];
                let vpair = bar.accel_value_pair::<D>(k, [f0, f1]);
                match (vpair, vone) {
                    (Some(p), [Some(a), Some(b)]) => {
                        assert_eq!(p[0].to_bits(), a.to_bits(), "trial {trial} k {k} D {D}");
                        assert_eq!(p[1].to_bits(), b.to_bits(), "trial {trial} k {k} D {D}");
                    }
                    (None, [a, b]) => assert!(a.is_none() || b.is_none(), "trial {trial} k {k}"),
                    (Some(_), _) => panic!("trial {trial} k {k} D {D}: value pair inside"),
                }
            }
            outside
        }
        let mut rng = paths::SplitMix64::new(23);
        let mut outside = 0;
        for trial in 0..2000 {
            let d = 1 + trial % 10;
            let big_n = 3 + trial % 9;
            let vl: Vec<f64> = (0..d).map(|_| 0.05 + 3.0 * rng.next_f64()).collect();
            let al: Vec<f64> = (0..d).map(|_| 0.1 + 10.0 * rng.next_f64()).collect();
            let limits = Limits::new(&vl, &al, Norm::Axis, d).unwrap();
            let mut x = vec![0.0; (big_n + 1) * d];
            for v in x.iter_mut().skip(d) {
                *v = 2.0 * rng.next_f64() - 1.0;
            }
            if trial % 37 == 5 {
                x[d + trial % d] = f64::NAN;
            }
            // Intervals from generous to so short that some factor is at or below zero.
            let scale = 10f64.powf(1.0 - 2.5 * rng.next_f64());
            let h: Vec<f64> = (0..big_n + 4)
                .map(|_| scale * (0.2 + rng.next_f64()))
                .collect();
            let frozen = vec![false; big_n + 4];
            let bar = Barrier::from_parts(&x, d, &limits, 1e-4, &frozen, BarrierBuffers::default());
            outside += match d {
                1 => check::<1>(&bar, &h, trial),
                2 => check::<2>(&bar, &h, trial),
                3 => check::<3>(&bar, &h, trial),
                4 => check::<4>(&bar, &h, trial),
                5 => check::<5>(&bar, &h, trial),
                6 => check::<6>(&bar, &h, trial),
                _ => check::<0>(&bar, &h, trial),
            };
        }
        // Both kinds of pairs were drawn: inside and outside the domain.
        assert!(outside > 500, "{outside} pairs outside");
    }

    /// The two-lane jerk kernel (spans `k` and `k + 1` at once) gives, bit for bit, the window
    /// gradients and Hessians and the logged factors (their running product and sum) of two
    /// one-span calls, for 1-8 axes, and `None` exactly where either span has a factor at or
    /// below zero.
    #[test]
    fn two_lane_jerk_spans_equal_one_span_kernels() {
        let mut rng = paths::SplitMix64::new(29);
        let (mut inside, mut outside) = (0, 0);
        for trial in 0..2000 {
            let d = 1 + trial % 8;
            let big_n = 4 + trial % 9;
            let vl: Vec<f64> = (0..d).map(|_| 0.05 + 3.0 * rng.next_f64()).collect();
            let al: Vec<f64> = (0..d).map(|_| 0.1 + 10.0 * rng.next_f64()).collect();
            let jl: Vec<f64> = (0..d).map(|_| 0.5 + 20.0 * rng.next_f64()).collect();
            let limits = Limits::with_jerk(&vl, &al, Some(&jl), Norm::Axis, d).unwrap();
            let mut x = vec![0.0; (big_n + 1) * d];
            for v in x.iter_mut().skip(d) {
                *v = 2.0 * rng.next_f64() - 1.0;
            }
            let scale = 10f64.powf(1.0 - 2.0 * rng.next_f64());
            let h: Vec<f64> = (0..big_n + 4)
                .map(|_| scale * (0.2 + rng.next_f64()))
                .collect();
            let frozen = vec![false; big_n + 4];
            let bar = Barrier::from_parts(&x, d, &limits, 1e-4, &frozen, BarrierBuffers::default());
            let beta = bar.beta.clone().unwrap();
            for k in 3..bar.big_n {
                let (mut logs1, mut logs2) = (LogSum::new(), LogSum::new());
                let one = [
                    bar.jerk_axis_span(&h, k, &beta, Some(&mut logs1)),
                    bar.jerk_axis_span(&h, k + 1, &beta, Some(&mut logs1)),
                ];
                let pair = bar.jerk_axis_pair(&h, k, &beta, Some(&mut logs2));
                match (pair, one) {
                    (Some((g, hw)), [Some(a), Some(b)]) => {
                        inside += 1;
                        let (g, hw) = (g.map(f64x2::to_array), hw.map(f64x2::to_array));
                        for (l, want) in [a, b].iter().enumerate() {
                            let got_g: Vec<u64> = g.iter().map(|v| v[l].to_bits()).collect();
                            let got_h: Vec<u64> = hw.iter().map(|v| v[l].to_bits()).collect();
                            let want_g: Vec<u64> = want.0.iter().map(|v| v.to_bits()).collect();
                            let want_h: Vec<u64> = want.1.iter().map(|v| v.to_bits()).collect();
                            assert_eq!(got_g, want_g, "trial {trial} k {k} lane {l}");
                            assert_eq!(got_h, want_h, "trial {trial} k {k} lane {l}");
                        }
                        assert_eq!(
                            (logs1.prod.to_bits(), logs1.sum.to_bits()),
                            (logs2.prod.to_bits(), logs2.sum.to_bits()),
                            "trial {trial} k {k}"
                        );
                    }
                    (None, [a, b]) => {
                        assert!(a.is_none() || b.is_none(), "trial {trial} k {k}");
                        outside += 1;
                    }
                    (Some(_), _) => panic!("trial {trial} k {k}: pair inside, a span not"),
                }
            }
        }
        assert!(
            inside > 500 && outside > 500,
            "{inside} inside, {outside} outside"
        );
    }

    /// The per-axis tables of `axis_tables` (one exact division per row for the velocity
    /// constant where the reciprocal estimates single out the largest quotient) equal, bit for
    /// bit, the tables with every axis divided, for 1-10 axes (the fixed kernels and the
    /// general loop), on rows with ties, quotients one unit in the last place apart, zeros,
    /// subnormal and huge differences, and non-finite entries.
    #[test]
    fn axis_tables_equal_the_all_axes_division() {
        let mut rng = paths::SplitMix64::new(11);
        for trial in 0..3000 {
            let d = 1 + trial % 10;
            let big_n = 2 + trial % 7;
            let vl: Vec<f64> = (0..d).map(|_| 0.05 + 3.0 * rng.next_f64()).collect();
            let al: Vec<f64> = (0..d).map(|_| 0.1 + 10.0 * rng.next_f64()).collect();
            let limits = Limits::new(&vl, &al, Norm::Axis, d).unwrap();
            let vl = &limits.vlim;
            let mut x = vec![0.0; (big_n + 1) * d];
            for k in 1..=big_n {
                // Differences aimed at a common quotient q: ties, one ulp apart, or random.
                let q = 10f64.powf(rng.next_f64() * 8.0 - 4.0);
                for a in 0..d {
                    let v = match (trial / 10 + a) % 6 {
                        0 => q * vl[a],
                        1 => f64::from_bits((q * vl[a]).to_bits() + 1),
                        2 => (rng.next_f64() * 2.0 - 1.0) * vl[a],
                        3 => 0.0,
                        4 => q * vl[a] * (1.0 - 2.0 * f64::EPSILON),
                        _ => -q * vl[a],
                    };
                    x[k * d + a] = x[(k - 1) * d + a] + v;
                }
                match trial % 23 {
                    0 => x[k * d] = x[(k - 1) * d] + 1e-300,
                    1 => x[k * d] = f64::NAN,
                    2 => x[k * d] = f64::INFINITY,
                    3 => x[k * d] = x[(k - 1) * d] + 1e300,
                    _ => {}
                }
            }
            let velocity = |k: usize| k % 3 != 1 || trial % 2 == 0;
            let mut got = (vec![0.0; (big_n + 1) * d], vec![0.0; big_n + 1]);
            let mut moving = vec![false; big_n + 1];
            let terms = match d {
                1 => axis_tables::<1>,
                2 => axis_tables::<2>,
                3 => axis_tables::<3>,
                4 => axis_tables::<4>,
                5 => axis_tables::<5>,
                6 => axis_tables::<6>,
                _ => axis_tables::<0>,
            }(
                &x,
                d,
                &limits,
                velocity,
                (&mut got.0, &mut got.1, &mut moving),
            );
            let mut want_terms = 0;
            for k in 1..=big_n {
                let (mut c, mut nan, mut moves) = (0.0f64, false, false);
                for a in 0..d {
                    let v = x[k * d + a] - x[(k - 1) * d + a];
                    let l = v / limits.alim[a];
                    assert_eq!(
                        got.0[k * d + a].to_bits(),
                        l.to_bits(),
                        "{trial} dl {k} {a}"
                    );
                    moves |= l != 0.0;
                    let r = v.abs() / limits.vlim[a];
                    if r > c {
                        c = r;
                    } else if r.is_nan() {
                        nan = true;
                    }
                }
                let c = match (velocity(k), nan) {
                    (false, _) => 0.0,
                    (true, true) => f64::INFINITY,
                    (true, false) => c,
                };
                want_terms += usize::from(c > 0.0);
                assert_eq!(got.1[k].to_bits(), c.to_bits(), "{trial}: vel {k} of {x:?}");
                assert_eq!(moving[k], moves, "{trial}: moving {k}");
            }
            assert_eq!(terms, want_terms, "{trial}");
        }
    }

    /// `track_intervals` on the intervals from `lo` on of a whole state (fresh buffers).
    fn track(
        st: &mut KnotState,
        limits: &Limits,
        lo: usize,
        tau: f64,
        steps: usize,
    ) -> TrackOutcome {
        let n = st.big_n();
        track_intervals(
            &st.x,
            &mut st.h,
            st.d,
            limits,
            0.005,
            (lo, n),
            (tau, TRACK_PROXIMAL),
            steps,
            &mut 0.0,
            &mut TrackWork::default(),
        )
    }

    /// The value the first derivative pass of a track returns is `Barrier::value` bit for bit,
    /// for both norms, with and without a jerk bound and the exact velocity bound, and `None`
    /// exactly where `value` is infinite.
    #[test]
    fn the_derivative_pass_returns_the_barriers_value() {
        for (norm, jmax, exact) in [
            (Norm::Axis, None, false),
            (Norm::Euclidean, None, false),
            (Norm::Axis, Some(8.0), false),
            (Norm::Euclidean, Some(8.0), false),
            (Norm::Axis, None, true),
            (Norm::Axis, Some(8.0), true),
        ] {
            let d = 6;
            let pts = paths::random_smooth(60, d, 3);
            let mut limits = Limits::new(&[1.0], &[2.0], norm, d).unwrap();
            if let Some(j) = jmax {
                limits = Limits::with_jerk(&[1.0], &[2.0], Some(&[j]), norm, d).unwrap();
            }
            limits.exact_velocity = exact;
            let st = state_for(&pts, d, &limits);
            let frozen = vec![false; st.h.len()];
            let bar = Barrier::new(&st, &limits, 0.005, &frozen);
            assert_eq!(bar.exact, exact);
            let n = st.h.len();
            let bw = if jmax.is_some() || exact { 4 } else { 3 };
            let (mut grad, mut hess) = (vec![0.0; n], SymBanded::zeros(n, bw));
            let mut scratch = Scratch::default();
            // Inside (the stretched start), at the bound to 1e-9 (the uniform stretch makes one
            // constraint tight), and outside (shrunk too far); then uneven stretches (each
            // interval by its own factor in [1, 1.3)), which the line search's fused passes
            // (Barrier::line_search) meet at every trial point.
            let mut rng = 0x2545_f491_4f6c_dd1d_u64;
            let mut uneven = || {
                rng ^= rng << 13;
                rng ^= rng >> 7;
                rng ^= rng << 17;
                1.0 + 0.3 * (rng >> 11) as f64 / (1u64 << 53) as f64
            };
            let mut factors: Vec<Vec<f64>> = [1.05, 1.0 + 1e-9, 0.7]
                .iter()
                .map(|&f| vec![f; n])
                .collect();
            factors.extend((0..8).map(|_| (0..n).map(|_| uneven()).collect()));
            for fs in &factors {
                let f = fs[n / 2];
                let h: Vec<f64> = st.h.iter().zip(fs).map(|(v, f)| v * f).collect();
                let v = bar.value(&h);
                let got = bar.derivs_and_value(&h, 10.0, &mut grad, &mut hess, &mut scratch);
                match got {
                    Some(g) => assert_eq!(g.to_bits(), v.to_bits(), "{norm:?} {jmax:?} f {f}"),
                    None => assert!(v.is_infinite(), "{norm:?} {jmax:?} f {f}: value {v}"),
                }
                assert_eq!(got.is_some(), v.is_finite(), "{norm:?} {jmax:?} f {f}");
            }
        }
    }

    /// Warm-started steps at growing weights approach the offline optimum (the barrier's gap
    /// shrinks as `m / tau`), keep every iterate exactly feasible and strictly inside, and leave
    /// the intervals before `lo` alone.
    #[test]
    fn tracking_approaches_the_optimum_and_keeps_feasibility() {
        let pts = paths::circle(60, 1.0);
        let limits = Limits::new(&[1.0], &[2.0], Norm::Axis, 2).unwrap();
        let offline = crate::plan::plan(
            &pts,
            2,
            &[1.0],
            &[2.0],
            Norm::Axis,
            &crate::plan::PlanOptions {
                remove_knots: false,
                ..Default::default()
            },
        )
        .unwrap();
        let mut st = state_for(&pts, 2, &limits);
        for v in &mut st.h[3..] {
            *v *= 1.0 + START_SLACK;
        }
        let mut last_gap = f64::INFINITY;
        for tau in [1e2, 1e3, 1e4, 1e5, 1e6] {
            let out = track(&mut st, &limits, 3, tau, 200);
            assert!(out.strict && out.moved && out.centred, "{tau}: {out:?}");
            let (rv, ra) = all_ratios(&st.x, &st.h, 2, &limits);
            assert!(rv <= 1.0 && ra <= 1.0, "{tau}: ratios {rv} {ra}");
            let gap = st.duration() - offline.stats.duration;
            assert!(
                gap > -1e-9 && gap < last_gap,
                "{tau}: gap {gap} after {last_gap}"
            );
            last_gap = gap;
        }
        assert!(last_gap < 1e-3 * offline.stats.duration, "gap {last_gap}");
        // Intervals before `lo` stay as they are.
        let before = st.h.clone();
        let n = st.big_n();
        let mut nudged = st.clone();
        for v in &mut nudged.h[3..=n] {
            *v *= 1.01;
        }
        let out = track(&mut nudged, &limits, 20, 1e6, 50);
        assert!(out.strict && out.moved);
        assert!((0..20).all(|i| nudged.h[i] == before[i] * if i >= 3 { 1.01 } else { 1.0 }));
        // A start outside the bounds is refused rather than stepped from.
        let mut outside = state_for(&pts, 2, &limits);
        for v in &mut outside.h[3..] {
            *v *= 0.9;
        }
        let h0 = outside.h.clone();
        let out = track(&mut outside, &limits, 3, 1e3, 10);
        assert!(!out.strict && !out.moved && outside.h == h0, "{out:?}");
    }

    /// The analytic gradient and Hessian agree with central finite differences of the barrier.
    #[test]
    fn barrier_derivatives_match_finite_differences() {
        // The last case holds one axis still: its jerk terms `-ln(w^2)` are in the barrier's
        // value, so they must be in its derivatives too.
        // The exact velocity cases: sparse points, so that the exact terms bind in places.
        for (norm, jerk, still, exact) in [
            (Norm::Axis, None, false, false),
            (Norm::Euclidean, None, false, false),
            (Norm::Axis, Some(3.0), false, false),
            (Norm::Euclidean, Some(3.0), false, false),
            (Norm::Axis, Some(3.0), true, false),
            (Norm::Axis, None, false, true),
            (Norm::Axis, Some(3.0), false, true),
            (Norm::Axis, None, true, true),
        ] {
            let d = 3;
            let mut pts = paths::random_smooth(12, d, 7);
            if still {
                for row in pts.chunks_mut(d) {
                    row[2] = 0.25;
                }
            }
            let j = jerk.map(|j| vec![j]);
            let mut limits = Limits::with_jerk(&[1.0], &[2.0], j.as_deref(), norm, d).unwrap();
            limits.exact_velocity = exact;
            let st = state_for(&pts, d, &limits);
            let frozen = vec![false; st.h.len()];
            let bar = Barrier::new(&st, &limits, 0.005, &frozen);
            let n = st.h.len();
            let h: Vec<f64> =
                st.h.iter()
                    .enumerate()
                    .map(|(i, v)| v * (1.2 + 0.05 * (i % 3) as f64))
                    .collect();
            let tau = 3.0;
            let mut grad = vec![0.0; n];
            let mut hess = SymBanded::zeros(n, 4);
            let mut sc = Scratch::default();
            assert!(bar.derivs(&h, tau, &mut grad, &mut hess, &mut sc));
            for i in 3..n - 3 {
                let step = 1e-6 * h[i];
                let mut hp = h.clone();
                let mut hm = h.clone();
                hp[i] += step;
                hm[i] -= step;
                let fd = tau + (bar.value(&hp) - bar.value(&hm)) / (2.0 * step);
                assert!(
                    (fd - grad[i]).abs() <= 1e-5 * grad[i].abs().max(1.0),
                    "{norm:?} {exact} grad[{i}] = {} fd {fd}",
                    grad[i]
                );
                let mut gp = vec![0.0; n];
                let mut gm = vec![0.0; n];
                let mut scratch = SymBanded::zeros(n, 4);
                bar.derivs(&hp, tau, &mut gp, &mut scratch, &mut sc);
                bar.derivs(&hm, tau, &mut gm, &mut scratch, &mut sc);
                for j in 3..n - 3 {
                    let fd2 = (gp[j] - gm[j]) / (2.0 * step);
                    let an = hess.get(i, j);
                    assert!(
                        (fd2 - an).abs() <= 1e-4 * an.abs().max(1.0),
                        "{norm:?} {exact} hess[{i},{j}] = {an} fd {fd2}"
                    );
                }
            }
        }
    }

    /// `bernstein_factors` accepts exactly the strictly nonnegative quadratics on `[0, 1]` (by
    /// dense sampling of random coefficients), and its gradient and Hessian agree with finite
    /// differences of `-ln D - ln E`.
    #[test]
    fn bernstein_barrier_is_exact_and_its_derivatives_match() {
        let mut seed = 12345u64;
        let mut next = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        let (mut inside, mut outside) = (0, 0);
        for _ in 0..20_000 {
            let p = [2.0 * next() - 0.2, 4.0 * next() - 2.5, 2.0 * next() - 0.2];
            let min = (0..=2000)
                .map(|i| {
                    let u = i as f64 / 2000.0;
                    p[0] * (1.0 - u) * (1.0 - u) + 2.0 * p[1] * u * (1.0 - u) + p[2] * u * u
                })
                .fold(f64::INFINITY, f64::min);
            let got = bernstein_factors(p).is_some();
            // Away from the boundary (a margin for the sampling), the two must agree.
            if min > 1e-6 {
                assert!(got, "{p:?}: min {min} but rejected");
                inside += 1;
            } else if min < -1e-6 {
                assert!(!got, "{p:?}: min {min} but accepted");
                outside += 1;
            }
        }
        assert!(inside > 3000 && outside > 3000, "{inside} {outside}");
        let f = |p: [f64; 3]| {
            let (dd, e, _) = bernstein_factors(p).unwrap();
            -dd.ln() - e.ln()
        };
        // Interior vertex (p1 < 0), a positive middle coefficient, near the cruise apex.
        for p in [[0.5, -0.2, 0.8], [0.3, 0.6, 0.1], [2e-3, 1e-3, 3e-3]] {
            let (_, _, (g, hm)) = bernstein_factors(p).unwrap();
            for i in 0..3 {
                let e = 1e-7 * p[i].abs();
                let (mut pp, mut pm) = (p, p);
                pp[i] += e;
                pm[i] -= e;
                let fd = (f(pp) - f(pm)) / (2.0 * e);
                assert!(
                    (fd - g[i]).abs() <= 1e-6 * g[i].abs().max(1.0),
                    "{p:?} g{i}"
                );
                let gp = bernstein_factors(pp).unwrap().2 .0;
                let gm = bernstein_factors(pm).unwrap().2 .0;
                for j in 0..3 {
                    let fd2 = (gp[j] - gm[j]) / (2.0 * e);
                    let an = hm[sym3_index(i, j)];
                    assert!(
                        (fd2 - an).abs() <= 1e-5 * an.abs().max(1.0),
                        "{p:?} h{i}{j}"
                    );
                }
            }
        }
    }
}
