//! Named example paths, the one source of the paths used by tests, benches, the demo and the
//! Python package (`knotshift.examples`), so that no two of them define a path twice.
//!
//! Every function returns row-major `m x d` programmed points.

use std::f64::consts::PI;

/// Equidistant points (by arc length) along the closed polyline through `corners` (row-major
/// `k x 2`), starting and ending at the first corner; `m >= 2`.
pub fn closed_polygon(corners: &[[f64; 2]], m: usize) -> Vec<f64> {
    let k = corners.len();
    let seg = |i: usize| (corners[i], corners[(i + 1) % k]);
    let lens: Vec<f64> = (0..k)
        .map(|i| {
            let (a, b) = seg(i);
            ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2)).sqrt()
        })
        .collect();
    let total: f64 = lens.iter().sum();
    let mut out = Vec::with_capacity(2 * m);
    for r in 0..m {
        let mut s = total * r as f64 / (m - 1) as f64;
        let mut i = 0;
        while i + 1 < k && s > lens[i] {
            s -= lens[i];
            i += 1;
        }
        let (a, b) = seg(i);
        let u = (s / lens[i]).clamp(0.0, 1.0);
        out.push(a[0] + u * (b[0] - a[0]));
        out.push(a[1] + u * (b[1] - a[1]));
    }
    out
}

/// The paper's Fig. 2 example: a triangle programmed with `m` (30 in the paper) points, in metres.
/// `knotshift demo` moves it into the working area of its two-joint arm (with the seed robot's
/// joint limits no arm reaches it where it stands: its corner (1.15, 0.55) needs phi1 < 25 deg).
pub fn triangle(m: usize) -> Vec<f64> {
    closed_polygon(&[[0.55, 0.45], [1.15, 0.55], [0.75, 1.05]], m)
}

/// A full circle of radius `r` through `m` points (first = last).
pub fn circle(m: usize, r: f64) -> Vec<f64> {
    (0..m)
        .flat_map(|k| {
            let a = 2.0 * PI * k as f64 / (m - 1) as f64;
            [r * a.cos(), r * a.sin()]
        })
        .collect()
}

/// A lemniscate of Gerono (figure eight) of half-width `r`, `m` points.
pub fn figure_eight(m: usize, r: f64) -> Vec<f64> {
    (0..m)
        .flat_map(|k| {
            let a = 2.0 * PI * k as f64 / (m - 1) as f64;
            [r * a.sin(), r * a.sin() * a.cos()]
        })
        .collect()
}

/// A zig-zag of `runs` straight runs of length `run` (alternating direction, offset `pitch`
/// between runs), sampled with `m` points in all: long straight runs with sharp turns.
pub fn zigzag(m: usize, runs: usize, run: f64, pitch: f64) -> Vec<f64> {
    let mut corners = Vec::with_capacity(2 * runs);
    for r in 0..runs {
        let y = r as f64 * pitch;
        let (x0, x1) = if r % 2 == 0 { (0.0, run) } else { (run, 0.0) };
        corners.push([x0, y]);
        corners.push([x1, y]);
    }
    open_polyline(&corners, m)
}

/// Equidistant points along the open polyline through `corners`.
pub fn open_polyline(corners: &[[f64; 2]], m: usize) -> Vec<f64> {
    let k = corners.len();
    let lens: Vec<f64> = corners
        .windows(2)
        .map(|w| ((w[1][0] - w[0][0]).powi(2) + (w[1][1] - w[0][1]).powi(2)).sqrt())
        .collect();
    let total: f64 = lens.iter().sum();
    let mut out = Vec::with_capacity(2 * m);
    for r in 0..m {
        let mut s = total * r as f64 / (m - 1) as f64;
        let mut i = 0;
        while i + 2 < k && s > lens[i] {
            s -= lens[i];
            i += 1;
        }
        let (a, b) = (corners[i], corners[i + 1]);
        let u = if lens[i] > 0.0 {
            (s / lens[i]).clamp(0.0, 1.0)
        } else {
            0.0
        };
        out.push(a[0] + u * (b[0] - a[0]));
        out.push(a[1] + u * (b[1] - a[1]));
    }
    out
}

/// SplitMix64: a small, well-known seeded generator, so paths are the same on every platform.
#[derive(Debug, Clone)]
pub struct SplitMix64(u64);

impl SplitMix64 {
    pub fn new(seed: u64) -> Self {
        SplitMix64(seed)
    }
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in `[0, 1)`.
    pub fn next_f64(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// A random smooth joint-space path in `dim` dimensions (a robot's joints, radians): each axis a
/// sum of three sinusoids of random amplitude, frequency and phase over the path parameter.
pub fn random_smooth(m: usize, dim: usize, seed: u64) -> Vec<f64> {
    let mut rng = SplitMix64::new(seed);
    let mut terms = Vec::with_capacity(dim);
    for _ in 0..dim {
        let axis: Vec<[f64; 3]> = (0..3)
            .map(|_| {
                [
                    0.2 + 0.8 * rng.next_f64(),
                    0.5 + 2.5 * rng.next_f64(),
                    2.0 * PI * rng.next_f64(),
                ]
            })
            .collect();
        terms.push(axis);
    }
    let mut out = Vec::with_capacity(m * dim);
    for k in 0..m {
        let s = k as f64 / (m - 1) as f64;
        for axis in &terms {
            out.push(
                axis.iter()
                    .map(|[a, f, p]| a * (2.0 * PI * f * s + p).sin())
                    .sum(),
            );
        }
    }
    out
}

/// A dense CAM-like planar path: a rose-modulated spiral sampled with `m` points (tool path in
/// millimetres with curvature varying along it).
pub fn cam_like(m: usize) -> Vec<f64> {
    (0..m)
        .flat_map(|k| {
            let s = k as f64 / (m - 1) as f64;
            let a = 12.0 * PI * s;
            let r = 20.0 + 30.0 * s + 4.0 * (5.0 * a).cos();
            [r * a.cos(), r * a.sin()]
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn polygons_start_and_end_at_a_corner() {
        let t = triangle(30);
        assert_eq!(t.len(), 60);
        assert!(
            (t[0] - 0.55).abs() < 1e-15
                && (t[58] - 0.55).abs() < 1e-12
                && (t[59] - 0.45).abs() < 1e-12
        );
        let z = zigzag(100, 4, 1.0, 0.2);
        assert!((z[198] - 0.0).abs() < 1e-12 && (z[199] - 0.6).abs() < 1e-12);
    }

    #[test]
    fn random_paths_are_seeded() {
        assert_eq!(random_smooth(10, 6, 7), random_smooth(10, 6, 7));
        assert_ne!(random_smooth(10, 6, 7), random_smooth(10, 6, 8));
    }
}
