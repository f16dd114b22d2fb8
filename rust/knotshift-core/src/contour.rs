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
            self.nearest(q, lo, hi, seed)
        }
    }

    /// The distance to the polyline through points `lo..=hi` (`lo < hi`) and a segment at that
    /// distance, skipping groups of segments by their bounding spheres (see
    /// [`Polyline::distance`]) and stopping at a distance of zero.
    /// `seed`: a segment to measure first (a good first `best` lets the spheres skip more).
    fn nearest(&self, q: &[f64], lo: usize, hi: usize, seed: Option<usize>) -> (f64, usize) {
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
            if grouped && best.is_finite() {
                let sg = n_groups + k / span;
                if far(sg, best) || repeated(sg) {
                    k = ((k / span + 1) * span).min(hi);
                    continue;
                }
            }
            let g = k / GROUP;
            let end = ((g + 1) * GROUP).min(hi);
            if grouped && best.is_finite() && (far(g, best) || repeated(g)) {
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
    /// of `q`, that segment's distance (an upper bound on the distance, at most `enough`).
    /// `*hint` becomes the segment used (the nearest one otherwise), so that consecutive samples
    /// of a piece find theirs at once.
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
        let (best, best_k) = self.nearest(q, lo, hi, Some(start));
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
        // Rounding of a computed distance: a few ulps of the coordinates involved.
        let scale = x[(s - 3) * d..(s + 1) * d]
            .iter()
            .fold(self.tol, |m, v| m.max(v.abs()));
        let noise = 64.0 * f64::EPSILON * scale;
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
        let near = std::cell::Cell::new(lo);
        let dist = |tau: f64, work: &mut [f64], q: &mut [f64]| {
            eval_piece(x, h, d, s, tau, work, q);
            let (v, k) = match &self.arm {
                None => self.poly.nearest_from(q, lo, hi, Some(near.get())),
                Some(arm) => {
                    self.poly
                        .nearest_from(&arm.forward_one(q[0], q[1]), lo, hi, Some(near.get()))
                }
            };
            near.set(k);
            v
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
                    // Every later evaluation lies in [a, b], each point of which is within
                    // (1 - g) (b - a) of c or e, so the distance (`speed`-Lipschitz in time)
                    // stays below max(fc, fe) + speed (1 - g) (b - a), up to the rounding of
                    // the computed distances (`noise`): if that is within the tolerance, none of
                    // them can break it, and the search may stop with the decision it would
                    // reach.
                    if fc.max(fe) + speed * (1.0 - g) * (b - a) + noise <= self.tol {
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
                        grouped.nearest(&q, lo, hi, Some(seed)),
                        exhaustive(&plain, &q, lo, hi, seed),
                        "trial {trial} {lo}..{hi} seed {seed}"
                    );
                }
                let enough = exact * 2.0 * rng.next_f64();
                let mut hint = lo + (rng.next_f64() * (hi - lo) as f64) as usize;
                let got = grouped.distance_within(&q, lo, hi, enough, &mut hint);
                assert!(
                    got == exact || (got <= enough && got >= exact),
                    "{got} {exact} {enough}"
                );
            }
        }
    }
}
