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

/// The programmed polyline (row-major `m x d`), with optional bounding spheres of its segments
/// in groups of [`GROUP`] ([`segment_spheres`]; empty: none) and the index of their repeated
/// segments ([`segment_twins`]; empty: none) for the nearest-segment search.
#[derive(Debug, Clone, Copy)]
pub struct Polyline<'a> {
    pub points: &'a [f64],
    pub d: usize,
    pub groups: &'a [f64],
    pub twins: &'a [usize],
}

/// Segments per bounding sphere of [`segment_spheres`].
pub const GROUP: usize = 16;

/// Groups of [`GROUP`] per sphere of the second level of [`segment_spheres`].
pub const SUPER: usize = 16;

/// The sphere `(centre, radius)` around points `first..=last` (rows of `d`): centre the middle
/// of their box, radius the largest distance from it to a point (which bounds the distance to
/// any point of the segments between them).
fn sphere_of(points: &[f64], d: usize, first: usize, last: usize, out: &mut Vec<f64>) {
    let rows = &points[first * d..(last + 1) * d];
    let start = out.len();
    for i in 0..d {
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for row in rows.chunks(d) {
            lo = lo.min(row[i]);
            hi = hi.max(row[i]);
        }
        out.push(0.5 * (lo + hi));
    }
    let mut r = 0.0f64;
    for row in rows.chunks(d) {
        let mut sq = 0.0;
        for i in 0..d {
            let w = row[i] - out[start + i];
            sq += w * w;
        }
        r = r.max(sq.sqrt());
    }
    out.push(r);
}

/// Bounding spheres of the segments of the polyline through `points` (row-major, `d`
/// columns), `d + 1` numbers each (centre, radius): first one per group of [`GROUP`] segments
/// (`g GROUP .. (g + 1) GROUP`), then one per [`SUPER`] groups.
pub fn segment_spheres(points: &[f64], d: usize) -> Vec<f64> {
    let m = points.len() / d;
    let mut out = Vec::new();
    if m < 2 {
        return out;
    }
    let segments = m - 1;
    for span in [GROUP, GROUP * SUPER] {
        for g in 0..segments.div_ceil(span) {
            let last = ((g + 1) * span).min(segments);
            sphere_of(points, d, g * span, last, &mut out);
        }
    }
    out
}

/// Repeated segments of the polyline through `points` (row-major, `d` columns), for a search
/// that measures each distinct segment of a range once: per segment `k`, `1 + k'` for the last
/// `k' < k` whose segment has bit for bit the same start and end (the same computed distance
/// from any point), or 0; then, laid out as [`segment_spheres`], the least of these over each
/// group of [`GROUP`] segments and over each [`SUPER`] groups. A search of segments `lo..hi`
/// may skip a group whose least entry is at least `lo + 1`: each of its segments repeats one
/// before it in the range. A path that goes back and forth over the same points (a reversal
/// every point, or repeated passes) has few distinct segments however many points it has.
pub fn segment_twins(points: &[f64], d: usize) -> Vec<usize> {
    use std::collections::HashMap;
    let m = points.len() / d;
    if m < 2 {
        return Vec::new();
    }
    let segments = m - 1;
    let seg = |k: usize| &points[k * d..(k + 2) * d];
    // Keyed by a hash of the segment's bits (no allocation); a hit counts only if the
    // coordinates are bit for bit equal, so a collision loses a repeat, never invents one.
    let mut last: HashMap<u64, usize> = HashMap::with_capacity(segments);
    let mut out = Vec::with_capacity(segments + segments.div_ceil(GROUP) + 1);
    for k in 0..segments {
        let key = seg(k).iter().fold(0xcbf2_9ce4_8422_2325u64, |h, v| {
            (h ^ v.to_bits()).wrapping_mul(0x0100_0000_01b3)
        });
        let same = |t: usize| {
            seg(t)
                .iter()
                .zip(seg(k))
                .all(|(a, b)| a.to_bits() == b.to_bits())
        };
        out.push(
            last.insert(key, k)
                .filter(|&t| same(t))
                .map_or(0, |t| t + 1),
        );
    }
    for span in [GROUP, GROUP * SUPER] {
        for g in 0..segments.div_ceil(span) {
            let least = out[g * span..((g + 1) * span).min(segments)]
                .iter()
                .copied()
                .min()
                .unwrap_or(0);
            out.push(least);
        }
    }
    out
}

impl Polyline<'_> {
    /// Distance from `q` to the polyline through points `lo..=hi` (sums left to right). A group
    /// of segments wholly inside the range whose bounding sphere is farther from `q` than the
    /// nearest segment so far (with a margin far above rounding) is skipped: the minimum, and
    /// so the result, is the one of the exhaustive search.
    pub fn distance(&self, q: &[f64], lo: usize, hi: usize) -> f64 {
        self.nearest_from(q, lo, hi, None).0
    }

    /// [`Polyline::distance`] and a nearest segment (`lo` for a single point), measuring
    /// segment `seed` first.
    fn nearest_from(&self, q: &[f64], lo: usize, hi: usize, seed: Option<usize>) -> (f64, usize) {
        if lo == hi {
            (self.distance_plain(q, lo, hi), lo)
        } else {
            self.nearest(q, lo, hi, seed, f64::INFINITY)
        }
    }

    /// The distance to the polyline through points `lo..=hi` (`lo < hi`) and a segment at that
    /// distance, skipping groups of segments by their bounding spheres (see
    /// [`Polyline::distance`]) and stopping at a distance of zero.
    /// `seed`: a segment to measure first (a good first `best` lets the spheres skip more).
    /// `cap`: only a distance up to `cap` need be exact: the spheres also skip groups farther
    /// than `cap`, so where the distance exceeds it the result is some distance above `cap` (at
    /// least the true one, with its segment); up to `cap` it is exact, its segment too.
    fn nearest(
        &self,
        q: &[f64],
        lo: usize,
        hi: usize,
        seed: Option<usize>,
        cap: f64,
    ) -> (f64, usize) {
        let d = self.d;
        let qscale = q.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let mut best = f64::INFINITY;
        let mut best_k = lo;
        if let Some(k) = seed.filter(|&k| k >= lo && k < hi) {
            best = self.segment_distance(q, k);
            best_k = k;
            if best == 0.0 {
                return (best, best_k);
            }
        }
        let mut k = lo;
        let grouped = !self.groups.is_empty();
        let n_groups = (self.points.len() / d - 1).div_ceil(GROUP);
        // Whether the sphere at `at` (in `groups`) lies farther from q than `best` (with a
        // margin far above the rounding of the test).
        let far = |at: usize, best: f64| -> bool {
            let sphere = &self.groups[at * (d + 1)..(at + 1) * (d + 1)];
            let (centre, r) = (&sphere[..d], sphere[d]);
            let mut sq = 0.0;
            let mut cscale = 0.0f64;
            for i in 0..d {
                let w = q[i] - centre[i];
                sq += w * w;
                cscale = cscale.max(centre[i].abs());
            }
            let margin = 1e-9 * (r + best) + 1e-12 * (qscale + cscale);
            sq.sqrt() - r > best + margin
        };
        let span = GROUP * SUPER;
        let segments = self.points.len() / d - 1;
        let twins = (self.twins.len() > segments).then_some(self.twins);
        // Whether every segment of group `at` (in `twins`' group entries) repeats one earlier in
        // the range: their distances are among those measured (or skipped) already.
        let repeated = |at: usize| twins.is_some_and(|t| t[segments + at] > lo);
        while k < hi {
            // A sphere (or a group of repeats) covers all of its segments, so it may skip the
            // part of its group from `k` on even where the range starts or ends inside it.
            let limit = best.min(cap);
            if grouped && limit.is_finite() {
                let sg = n_groups + k / span;
                if far(sg, limit) || repeated(sg) {
                    k = ((k / span + 1) * span).min(hi);
                    continue;
                }
            }
            let g = k / GROUP;
            let end = ((g + 1) * GROUP).min(hi);
            if grouped && limit.is_finite() && (far(g, limit) || repeated(g)) {
                k = end;
                continue;
            }
            for kk in k..end {
                if twins.is_some_and(|t| t[kk] > lo) {
                    continue; // the same segment as one before it in the range
                }
                let dist = self.segment_distance(q, kk);
                if dist < best {
                    best = dist;
                    best_k = kk;
                }
            }
            if best == 0.0 {
                break; // no segment is nearer
            }
            k = end;
        }
        (best, best_k)
    }

    fn distance_plain(&self, q: &[f64], lo: usize, hi: usize) -> f64 {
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

    /// [`Polyline::distance`], or, if segment `*hint` or one next to it lies within `enough`
    /// of `q`, that segment's distance (an upper bound on the distance, at most `enough`); where
    /// the distance exceeds `enough`, some value above `enough` (at least the distance: the
    /// search skips what lies farther than `enough`). `*hint` becomes the segment used (the
    /// nearest one otherwise), so that consecutive samples of a piece find theirs at once.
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
        for k in [start, start + 1, start.wrapping_sub(1)] {
            if k >= lo && k < hi {
                let dist = self.segment_distance(q, k);
                if dist <= enough {
                    *hint = k;
                    return dist;
                }
            }
        }
        let (best, best_k) = self.nearest(q, lo, hi, Some(start), enough);
        *hint = best_k;
        best
    }
}

/// Most distance evaluations of [`Contour::piece_within`]'s refinement per piece (beyond its
/// samples); a piece whose bound is not proved within them counts as outside the tolerance.
pub const MAX_REFINE_EVALUATIONS: usize = 512;

/// Most halvings of one sample interval in [`Contour::piece_within`].
pub const MAX_REFINE_DEPTH: usize = 48;

/// One interval of [`Contour::piece_within`]'s refinement: its ends' times, their points (rows
/// of the scratch), distances (or upper bounds) and segments, and how often it was halved.
#[derive(Debug, Clone, Copy)]
struct Interval {
    a: f64,
    b: f64,
    rows: (usize, usize),
    dist: (f64, f64),
    segs: (usize, usize),
    depth: usize,
}

thread_local! {
    /// [`Contour::piece_within`]'s buffers (points of the refinement, its stack, one point),
    /// kept per thread so that a check allocates nothing once they have grown.
    #[allow(clippy::type_complexity)]
    static REFINE_SCRATCH: std::cell::RefCell<(Vec<f64>, Vec<Interval>, Vec<f64>)> =
        const { std::cell::RefCell::new((Vec::new(), Vec::new(), Vec::new())) };
}

/// A contour tolerance: the curve near removed knots must stay within `tol` of `poly`.
///
/// A piece is measured at `SAMPLES_PER_PIECE + 1` samples and the distance between two samples
/// bounded from above (branch and bound, halving an interval whose bound could break the
/// tolerance), so a piece that passes lies within the tolerance everywhere, not only at its
/// samples. On `[a, b]` with the distances `f_a`, `f_b`, the bound is the least of
///
/// - the Lipschitz bound `(f_a + f_b) / 2 + speed (b - a) / 2` (`speed` bounds `|x'|` on the
///   piece), and,
/// - without an arm, for the segment `k` nearest either end: `max(g_a, g_b) + acc (b - a)^2 / 8`,
///   `g` the distances of the two ends to segment `k` and `acc` the piece's largest `|x''|`
///   (its acceleration is linear, so that is at one of its ends): the point `c(t)` of segment
///   `k` moving linearly from the foot of `x(a)` to that of `x(b)` gives `|x(t) - c(t)|` (which
///   bounds the distance) a second derivative of norm at most `acc`.
///
/// With a kinematic map (`arm`), the curve is in joint space and each sample `x(t)` is mapped to
/// the working point `f(x(t))` ([`TwoLinkArm::forward_one`]) before its distance to `poly`, the
/// Cartesian polyline, is measured; `speed` then bounds the working point's speed, and only the
/// Lipschitz bound is used.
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
    /// Whether piece `s` stays within the tolerance (every point of it, up to the rounding of
    /// the computed distances: a margin of 64 ulps of the coordinates). `x`, `h`, `origin` may
    /// be a window of the spline (indices local to the slices). `work` needs `4 d` entries and
    /// `q` `d`. A piece the refinement cannot decide within [`MAX_REFINE_EVALUATIONS`] (or
    /// [`MAX_REFINE_DEPTH`] halvings) counts as outside: conservative.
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
        // The distance is Lipschitz in time with the curve's speed: at most `self.speed`, and
        // on this piece at most the largest of its three velocity control points
        // `3 (x_k - x_{k-1}) / (t_{k+3} - t_k)`, `k = s-2..=s` (the velocity is their convex
        // combination). The working point of an arm keeps the global bound.
        // Rounding of a computed distance: a few ulps of the coordinates involved.
        let scale = x[(s - 3) * d..(s + 1) * d]
            .iter()
            .fold(self.tol, |m, v| m.max(v.abs()));
        let noise = 64.0 * f64::EPSILON * scale;
        let (speed, acc) = if self.arm.is_none() {
            let mut local = 0.0f64;
            for k in s - 2..=s {
                let mut sq = 0.0;
                for i in 0..d {
                    let v = x[k * d + i] - x[(k - 1) * d + i];
                    sq += v * v;
                }
                local = local.max(3.0 * sq.sqrt() / (h[k] + h[k + 1] + h[k + 2]));
            }
            (local.min(self.speed), Some(piece_acceleration(x, h, d, s)))
        } else {
            (self.speed, None)
        };
        // A sample's distance need only be exact where it could fire the test against the
        // tolerance: a segment near the last one used that lies within it ends the search for
        // the nearest (its distance, an upper bound, also serves the bounds below). With half
        // the tolerance (before), two of three samples of removal-bound pieces (at 0.5-1 of it)
        // searched the whole range.
        let enough = self.tol;
        let mut hint = lo;
        // The point at `tau`, its distance (or a segment's within `enough`) and that segment.
        let mut measure = |tau: f64, work: &mut [f64], q: &mut [f64], at: &mut [f64]| {
            eval_piece(x, h, d, s, tau, work, q);
            match &self.arm {
                None => at.copy_from_slice(q),
                Some(arm) => at.copy_from_slice(&arm.forward_one(q[0], q[1])),
            }
            (
                self.poly.distance_within(at, lo, hi, enough, &mut hint),
                hint,
            )
        };
        let pd = if self.arm.is_some() { 2 } else { d };
        REFINE_SCRATCH.with(|scratch| {
            let mut scratch = scratch.borrow_mut();
            let (pts, stack, at) = &mut *scratch;
            pts.clear();
            at.clear();
            at.resize(pd, 0.0);
            let mut evaluations = 0usize;
            let (mut prev, mut prev_k, mut prev_tau) = (0.0, 0usize, 0.0);
            for step in 0..=SAMPLES_PER_PIECE {
                let tau = hs * (step as f64 / SAMPLES_PER_PIECE as f64);
                let (cur, cur_k) = measure(tau, work, q, at);
                if cur > self.tol {
                    return false;
                }
                // `pts` holds the previous sample (row 0) and this one (row 1) before the
                // refinement's midpoints.
                pts.extend_from_slice(at);
                if step > 0 {
                    stack.clear();
                    stack.push(Interval {
                        a: prev_tau,
                        b: tau,
                        rows: (0, 1),
                        dist: (prev, cur),
                        segs: (prev_k, cur_k),
                        depth: 0,
                    });
                    while let Some(iv) = stack.pop() {
                        let (ia, ib) = iv.rows;
                        let bound = self.interval_bound(
                            (&pts[ia * pd..(ia + 1) * pd], &pts[ib * pd..(ib + 1) * pd]),
                            iv.dist,
                            iv.segs,
                            iv.b - iv.a,
                            (speed, acc),
                            (lo, hi),
                        );
                        if bound + noise <= self.tol {
                            continue;
                        }
                        if evaluations >= MAX_REFINE_EVALUATIONS || iv.depth >= MAX_REFINE_DEPTH {
                            return false;
                        }
                        let m = 0.5 * (iv.a + iv.b);
                        if !(iv.a < m && m < iv.b) {
                            return false;
                        }
                        evaluations += 1;
                        let (fm, km) = measure(m, work, q, at);
                        if fm > self.tol {
                            return false;
                        }
                        let im = pts.len() / pd;
                        pts.extend_from_slice(at);
                        stack.push(Interval {
                            a: m,
                            rows: (im, ib),
                            dist: (fm, iv.dist.1),
                            segs: (km, iv.segs.1),
                            depth: iv.depth + 1,
                            ..iv
                        });
                        stack.push(Interval {
                            b: m,
                            rows: (ia, im),
                            dist: (iv.dist.0, fm),
                            segs: (iv.segs.0, km),
                            depth: iv.depth + 1,
                            ..iv
                        });
                    }
                    // Only this sample is needed by the next interval.
                    pts.copy_within(pd..2 * pd, 0);
                    pts.truncate(pd);
                }
                prev = cur;
                prev_k = cur_k;
                prev_tau = tau;
            }
            true
        })
    }

    /// The upper bound of [`Contour::piece_within`] on the distance over an interval of
    /// length `len` whose ends are the points `pa`, `pb` at distances (or upper bounds) `fa`,
    /// `fb` from segments `ka`, `kb`.
    fn interval_bound(
        &self,
        (pa, pb): (&[f64], &[f64]),
        (fa, fb): (f64, f64),
        (ka, kb): (usize, usize),
        len: f64,
        (speed, acc): (f64, Option<f64>),
        (lo, hi): (usize, usize),
    ) -> f64 {
        let mut bound = 0.5 * (fa + fb) + 0.5 * speed * len;
        if let Some(acc) = acc {
            if lo < hi {
                let curve = acc * len * len * 0.125;
                for k in [ka, kb] {
                    let g = self
                        .poly
                        .segment_distance(pa, k)
                        .max(self.poly.segment_distance(pb, k));
                    bound = bound.min(g + curve);
                }
            }
        }
        bound
    }
}

/// The largest Euclidean norm of the second derivative on piece `s` (linear there, so at one of
/// its ends: the acceleration control points `6 (D_k / S_k - D_{k-1} / S_{k-1}) / P_k`,
/// `k = s - 1, s`, with `D_k = x_k - x_{k-1}`, `S_k = h_k + h_{k+1} + h_{k+2}`,
/// `P_k = h_k + h_{k+1}`; indices local to the slices).
pub fn piece_acceleration(x: &[f64], h: &[f64], d: usize, s: usize) -> f64 {
    let mut best = 0.0f64;
    for k in s - 1..=s {
        let s0 = h[k - 1] + h[k] + h[k + 1];
        let s1 = h[k] + h[k + 1] + h[k + 2];
        let pk = h[k] + h[k + 1];
        let mut sq = 0.0;
        for i in 0..d {
            let d0 = x[(k - 1) * d + i] - x[(k - 2) * d + i];
            let d1 = x[k * d + i] - x[(k - 1) * d + i];
            let a = 6.0 * (d1 / s1 - d0 / s0) / pk;
            sq += a * a;
        }
        best = best.max(sq.sqrt());
    }
    best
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::paths::SplitMix64;

    /// The exhaustive scan's distance and segment: the seed first, then `lo..hi` in order,
    /// a segment replacing the best only if strictly nearer.
    fn exhaustive(poly: &Polyline, q: &[f64], lo: usize, hi: usize, seed: usize) -> (f64, usize) {
        let mut best = (poly.segment_distance(q, seed), seed);
        for k in lo..hi {
            let dist = poly.segment_distance(q, k);
            if dist < best.0 {
                best = (dist, k);
            }
        }
        best
    }

    /// `piece_acceleration` is the largest `|x''|` on the piece: second differences of the
    /// piece at its two ends agree with it.
    #[test]
    fn piece_acceleration_is_the_largest_second_derivative_at_the_ends() {
        let mut rng = SplitMix64::new(11);
        for trial in 0..200 {
            let d = 1 + trial % 4;
            let x: Vec<f64> = (0..7 * d).map(|_| rng.next_f64() * 4.0 - 2.0).collect();
            let h: Vec<f64> = (0..8).map(|_| 0.2 + rng.next_f64()).collect();
            let s = 3 + trial % 2;
            let (mut work, mut q) = (vec![0.0; 4 * d], vec![0.0; d]);
            let mut at = |tau: f64| {
                eval_piece(&x, &h, d, s, tau, &mut work, &mut q);
                q.clone()
            };
            let e = 1e-4 * h[s];
            let second = |p0: Vec<f64>, p1: Vec<f64>, p2: Vec<f64>| {
                (0..d)
                    .map(|i| ((p0[i] - 2.0 * p1[i] + p2[i]) / (e * e)).powi(2))
                    .sum::<f64>()
                    .sqrt()
            };
            let start = second(at(0.0), at(e), at(2.0 * e));
            let end = second(at(h[s] - 2.0 * e), at(h[s] - e), at(h[s]));
            let want = start.max(end);
            let got = piece_acceleration(&x, &h, d, s);
            assert!(
                (got - want).abs() <= 1e-3 * want.max(1.0),
                "trial {trial}: {got} against {want} (ends {start}, {end})"
            );
        }
    }

    /// A piece that `piece_within` accepts lies within the tolerance at every one of 4,801
    /// points (up to the rounding margin), on random pieces against random polylines with the
    /// tolerance at, just above and just below the pieces' sampled and dense maxima (where a
    /// search between samples that assumes one peak can miss a second one).
    #[test]
    fn an_accepted_piece_is_within_the_tolerance_everywhere() {
        const DENSE: usize = 4_800;
        let mut rng = SplitMix64::new(17);
        let (mut accepted, mut refused) = (0, 0);
        for trial in 0..400 {
            let d = 1 + trial % 3;
            let s = 3 + trial % 2;
            let h: Vec<f64> = (0..8).map(|_| 0.2 + rng.next_f64()).collect();
            let zigzag = trial % 4 >= 2 && d > 1;
            let (pts, x, origin) = if !zigzag {
                let m = 3 + (rng.next_f64() * 6.0) as usize;
                let pts: Vec<f64> = (0..m * d).map(|_| rng.next_f64() * 2.0 - 1.0).collect();
                // Control points near the polyline's points.
                let x: Vec<f64> = (0..7 * d)
                    .map(|i| pts[(i / d).min(m - 1) * d + i % d] + 0.3 * (rng.next_f64() - 0.5))
                    .collect();
                let origin: Vec<usize> = (0..7).map(|i| i.min(m - 1)).collect();
                (pts, x, origin)
            } else {
                // A polyline zigzagging around the piece itself, several corners between two
                // samples: the distance has several peaks there.
                let x: Vec<f64> = (0..7 * d).map(|_| rng.next_f64() * 2.0 - 1.0).collect();
                let m = 40 + (rng.next_f64() * 80.0) as usize;
                let amp = 0.01 + 0.05 * rng.next_f64();
                let (mut work, mut q) = (vec![0.0; 4 * d], vec![0.0; d]);
                let mut pts = Vec::with_capacity(m * d);
                for j in 0..m {
                    let u = (j as f64 + 0.3 * rng.next_f64()) / (m - 1) as f64;
                    eval_piece(&x, &h, d, s, h[s] * u.min(1.0), &mut work, &mut q);
                    let sign = if j % 2 == 0 { 1.0 } else { -1.0 };
                    for (i, v) in q.iter().enumerate() {
                        let off = if i == j % d { sign * amp } else { 0.0 };
                        pts.push(v + off);
                    }
                }
                let origin: Vec<usize> = (0..7).map(|i| if i <= s { 0 } else { m - 1 }).collect();
                (pts, x, origin)
            };
            let poly = Polyline {
                points: &pts,
                d,
                groups: &[],
                twins: &[],
            };
            let (lo, hi) = (origin[s.saturating_sub(4)], origin[(s + 1).min(6)]);
            let (mut work, mut q) = (vec![0.0; 4 * d], vec![0.0; d]);
            let dense: Vec<f64> = (0..=DENSE)
                .map(|j| {
                    eval_piece(
                        &x,
                        &h,
                        d,
                        s,
                        h[s] * (j as f64 / DENSE as f64),
                        &mut work,
                        &mut q,
                    );
                    poly.distance(&q, lo, hi)
                })
                .collect();
            let dense_max = dense.iter().copied().fold(0.0, f64::max);
            let sampled_max = (0..=SAMPLES_PER_PIECE)
                .map(|j| dense[j * DENSE / SAMPLES_PER_PIECE])
                .fold(0.0, f64::max);
            for tol in [
                sampled_max,
                sampled_max * (1.0 + 1e-4),
                dense_max * (1.0 - 1e-6),
                dense_max * (1.0 + 1e-6),
                dense_max * 1.01,
            ] {
                let c = Contour {
                    tol,
                    poly,
                    speed: f64::INFINITY,
                    arm: None,
                };
                let within = c.piece_within(&x, &h, &origin, d, s, &mut work, &mut q);
                if within {
                    accepted += 1;
                    // Rounding: the check's margin of 64 ulps of the coordinates.
                    let scale = x.iter().fold(tol, |m, v| m.max(v.abs()));
                    assert!(
                        dense_max <= tol + 64.0 * f64::EPSILON * scale,
                        "trial {trial}: accepted at tol {tol}, dense max {dense_max}"
                    );
                } else {
                    refused += 1;
                }
            }
        }
        // Both outcomes occur (the tolerances straddle the maxima).
        assert!(
            accepted > 400 && refused > 400,
            "{accepted} accepted, {refused} refused"
        );
    }

    /// The search through bounding spheres and repeated segments, and the sample search from a
    /// hint, give the exhaustive minimum bit for bit (the latter, or a segment within
    /// `enough`), and the search the exhaustive scan's segment, on random polylines in 1 to 5
    /// dimensions, also far from the origin, over random ranges; every third polyline repeats
    /// its points (back and forth over a few of them, or passes over the same stretch).
    #[test]
    fn grouped_and_hinted_searches_match_the_exhaustive_one() {
        let mut rng = SplitMix64::new(5);
        for trial in 0..90 {
            let d = 1 + trial % 5;
            let m = 2 + (rng.next_f64() * 600.0) as usize;
            let offset = if trial % 3 == 0 { 1e6 } else { 0.0 };
            let mut pts = Vec::with_capacity(m * d);
            let mut p = vec![offset; d];
            for _ in 0..m {
                for v in p.iter_mut() {
                    *v += rng.next_f64() - 0.5;
                }
                pts.extend_from_slice(&p);
            }
            if trial % 3 == 1 {
                // Repeats: row j copies row j mod period (or j mod period reflected).
                let period = 2 + (rng.next_f64() * 40.0) as usize;
                let reflect = rng.next_f64() < 0.5;
                for j in period..m {
                    let mut src = j % period;
                    if reflect && (j / period) % 2 == 1 {
                        src = period - 1 - src;
                    }
                    let row: Vec<f64> = pts[src * d..(src + 1) * d].to_vec();
                    pts[j * d..(j + 1) * d].copy_from_slice(&row);
                }
            }
            let spheres = segment_spheres(&pts, d);
            let twins = segment_twins(&pts, d);
            let plain = Polyline {
                points: &pts,
                d,
                groups: &[],
                twins: &[],
            };
            let grouped = Polyline {
                points: &pts,
                d,
                groups: &spheres,
                twins: &twins,
            };
            for _ in 0..40 {
                let lo = (rng.next_f64() * (m - 1) as f64) as usize;
                let hi = (lo + 1 + (rng.next_f64() * (m - lo - 1) as f64) as usize).min(m - 1);
                let k = lo + (rng.next_f64() * (hi - lo) as f64) as usize;
                let q: Vec<f64> = pts[k * d..(k + 1) * d]
                    .iter()
                    .map(|v| v + 2.0 * (rng.next_f64() - 0.5))
                    .collect();
                let exact = plain.distance_plain(&q, lo, hi);
                assert_eq!(
                    grouped.distance(&q, lo, hi),
                    exact,
                    "trial {trial} {lo}..{hi}"
                );
                if lo < hi {
                    let seed = lo + (rng.next_f64() * (hi - lo) as f64) as usize;
                    assert_eq!(
                        grouped.nearest(&q, lo, hi, Some(seed), f64::INFINITY),
                        exhaustive(&plain, &q, lo, hi, seed),
                        "trial {trial} {lo}..{hi} seed {seed}"
                    );
                }
                let enough = exact * 2.0 * rng.next_f64();
                let mut hint = lo + (rng.next_f64() * (hi - lo) as f64) as usize;
                let got = grouped.distance_within(&q, lo, hi, enough, &mut hint);
                // Exact or an upper bound, and on the same side of `enough` as the distance.
                assert!(
                    got >= exact && ((got <= enough) == (exact <= enough)),
                    "{got} {exact} {enough}"
                );
            }
        }
    }
}
