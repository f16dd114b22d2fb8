//! The paper's robot: a planar arm with two revolute joints (section 1, Fig. 1). The programmed
//! contour is Cartesian; the planning happens in the machine coordinates, the joint angles
//! `phi = (phi_1, phi_2)`. The kinematic transformation of the paper is
//!
//! ```text
//! x_WP = L1 cos(phi_1) + L2 cos(phi_1 + phi_2)
//! y_WP = L1 sin(phi_1) + L2 sin(phi_1 + phi_2)
//! ```
//!
//! and its Jacobian `J(phi) = d(x, y) / d(phi_1, phi_2)` is
//!
//! ```text
//! J = [ -L1 sin(phi_1) - L2 sin(phi_1 + phi_2)   -L2 sin(phi_1 + phi_2) ]
//!     [  L1 cos(phi_1) + L2 cos(phi_1 + phi_2)    L2 cos(phi_1 + phi_2) ]
//! ```
//!
//! with `det J = L1 L2 sin(phi_2)`. In general a point has two joint solutions ("elbow up" and
//! "elbow down"); the paper's joint limits `25 deg <= phi_1 <= 106 deg`, `48 deg <= phi_2 <= 150
//! deg` make the transformation one-to-one. [`TwoLinkArm::new`] accepts any limits with the same
//! property: the elbow range strictly inside `(0, pi)` or `(-pi, 0)` (one elbow sign, never
//! stretched or folded, so `det J != 0`) and the shoulder range shorter than a full turn.
//!
//! All angles are radians. Arrays are row-major `n x 2` (one point or joint vector per row); a
//! Jacobian array is row-major `n x 4` (`J_11, J_12, J_21, J_22` per row).

use crate::constraints::{Limits, Norm};
use crate::error::{check_finite_matrix, KnotshiftError, Result};
use std::f64::consts::{PI, TAU};

/// The seed robot's joint limits in degrees (section 1): `[[phi_1 min, phi_1 max], [phi_2 min,
/// phi_2 max]]`.
pub const SEED_LIMITS_DEG: [[f64; 2]; 2] = [[25.0, 106.0], [48.0, 150.0]];

/// Slack in radians within which [`TwoLinkArm::inverse`] accepts an angle on a joint limit
/// (and clamps it onto the limit): points computed from angles on a limit round-trip.
pub const LIMIT_SLACK: f64 = 1e-12;

/// A planar two-link arm: link lengths `l1`, `l2` (any length unit; the Cartesian points are in
/// the same unit) and joint limits `limits[i] = [lo, hi]` in radians. Build it with
/// [`TwoLinkArm::new`], which checks the invariants the inverse relies on.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TwoLinkArm {
    l1: f64,
    l2: f64,
    limits: [[f64; 2]; 2],
}

/// Radians to degrees, for messages.
fn deg(v: f64) -> f64 {
    v.to_degrees()
}

impl TwoLinkArm {
    /// Validates and builds the arm.
    ///
    /// Rules: `l1`, `l2` positive finite; every limit finite with `lo < hi`; `hi_1 - lo_1 < 2
    /// pi` (one shoulder angle per direction); the elbow range `[lo_2, hi_2]` strictly inside
    /// `(0, pi)` or `(-pi, 0)` (one elbow sign, so the transformation is one-to-one on the
    /// limits and its Jacobian is regular there).
    pub fn new(l1: f64, l2: f64, limits: [[f64; 2]; 2]) -> Result<Self> {
        for (arg, v) in [("l1", l1), ("l2", l2)] {
            if !(v.is_finite() && v > 0.0) {
                return Err(KnotshiftError::parameter(
                    arg,
                    format!("{v:?}"),
                    "a link length must be a positive finite number",
                ));
            }
        }
        for (j, [lo, hi]) in limits.iter().copied().enumerate() {
            if !(lo.is_finite() && hi.is_finite() && lo < hi) {
                return Err(KnotshiftError::parameter(
                    "joint_limits",
                    format!("[{j}] = ({lo:?}, {hi:?}) rad"),
                    format!(
                        "the limits of joint {} must be finite with lower < upper",
                        j + 1
                    ),
                ));
            }
        }
        let [lo1, hi1] = limits[0];
        if hi1 - lo1 >= TAU {
            return Err(KnotshiftError::parameter(
                "joint_limits",
                format!("[0] = ({lo1:?}, {hi1:?}) rad"),
                "the shoulder range must be shorter than a full turn (2 pi), or a direction has two shoulder angles",
            ));
        }
        let [lo2, hi2] = limits[1];
        let elbow_ok = (0.0 < lo2 && hi2 < PI) || (-PI < lo2 && hi2 < 0.0);
        if !elbow_ok {
            return Err(KnotshiftError::parameter(
                "joint_limits",
                format!("[1] = ({lo2:?}, {hi2:?}) rad ({:?} to {:?} deg)", deg(lo2), deg(hi2)),
                "the elbow range must lie strictly inside (0, pi) or (-pi, 0): one elbow sign makes the kinematic transformation one-to-one, and excluding 0 and pi keeps the arm from the stretched and folded singularities (det J = l1 l2 sin phi2 = 0)",
            ));
        }
        Ok(TwoLinkArm { l1, l2, limits })
    }

    /// The paper's arm: link lengths `l1`, `l2` with the seed robot's limits
    /// [`SEED_LIMITS_DEG`].
    pub fn seed(l1: f64, l2: f64) -> Result<Self> {
        let r = |v: f64| v.to_radians();
        let [[a, b], [c, d]] = SEED_LIMITS_DEG;
        Self::new(l1, l2, [[r(a), r(b)], [r(c), r(d)]])
    }

    /// The link lengths `(l1, l2)`.
    pub fn lengths(&self) -> (f64, f64) {
        (self.l1, self.l2)
    }

    /// The joint limits in radians.
    pub fn limits(&self) -> [[f64; 2]; 2] {
        self.limits
    }

    /// The working point for the joint angles `(phi1, phi2)`.
    #[inline]
    pub fn forward_one(&self, phi1: f64, phi2: f64) -> [f64; 2] {
        let p12 = phi1 + phi2;
        [
            self.l1 * phi1.cos() + self.l2 * p12.cos(),
            self.l1 * phi1.sin() + self.l2 * p12.sin(),
        ]
    }

    /// The Jacobian `[J_11, J_12, J_21, J_22]` at `(phi1, phi2)`.
    #[inline]
    pub fn jacobian_one(&self, phi1: f64, phi2: f64) -> [f64; 4] {
        let (s1, c1) = phi1.sin_cos();
        let (s12, c12) = (phi1 + phi2).sin_cos();
        [
            -self.l1 * s1 - self.l2 * s12,
            -self.l2 * s12,
            self.l1 * c1 + self.l2 * c12,
            self.l2 * c12,
        ]
    }

    /// The joint angles of the working point `(x, y)` inside the limits, or the rule it breaks.
    ///
    /// Law of cosines: `cos(phi2) = (x^2 + y^2 - l1^2 - l2^2) / (2 l1 l2)`, `phi2` with the sign
    /// of the elbow range, `phi1 = atan2(y, x) - atan2(l2 sin(phi2), l1 + l2 cos(phi2))` taken within
    /// half a turn of the middle of its range, then one Newton step on the forward transformation (the round trip
    /// holds to rounding).
    pub fn inverse_one(&self, x: f64, y: f64) -> std::result::Result<[f64; 2], String> {
        let (l1, l2) = (self.l1, self.l2);
        let r2 = x * x + y * y;
        let c2 = (r2 - l1 * l1 - l2 * l2) / (2.0 * l1 * l2);
        if !(-1.0..=1.0).contains(&c2) {
            let r = r2.sqrt();
            return Err(if c2 > 1.0 {
                format!(
                    "out of reach: its distance {r:?} from the shoulder exceeds l1 + l2 = {:?} (outside the working area)",
                    l1 + l2
                )
            } else {
                format!(
                    "out of reach: its distance {r:?} from the shoulder is below |l1 - l2| = {:?} (outside the working area)",
                    (l1 - l2).abs()
                )
            });
        }
        let [[lo1, hi1], [lo2, hi2]] = self.limits;
        let sign = if lo2 > 0.0 { 1.0 } else { -1.0 };
        let s2 = sign * (1.0 - c2 * c2).max(0.0).sqrt();
        let mut phi2 = s2.atan2(c2);
        let mut phi1 = y.atan2(x) - (l2 * s2).atan2(l1 + l2 * c2);
        // The shoulder angle within half a turn of the middle of its range (which holds the
        // whole range, shorter than a turn): the one representative that can be inside it.
        let base = 0.5 * (lo1 + hi1) - PI;
        phi1 = base + (phi1 - base).rem_euclid(TAU);
        // One Newton step: phi += J^-1 ((x, y) - f(phi)).
        let [fx, fy] = self.forward_one(phi1, phi2);
        let [a, b, c, d] = self.jacobian_one(phi1, phi2);
        let det = a * d - b * c;
        if det != 0.0 {
            let (ex, ey) = (x - fx, y - fy);
            phi1 += (d * ex - b * ey) / det;
            phi2 += (a * ey - c * ex) / det;
        }
        let check = |j: usize, v: f64, lo: f64, hi: f64| -> std::result::Result<f64, String> {
            if v < lo - LIMIT_SLACK {
                Err(format!(
                    "needs phi{} = {v:?} rad ({:.4} deg), below the joint limit phi{} >= {lo:?} rad ({:.4} deg) (outside the working area)",
                    j, deg(v), j, deg(lo)
                ))
            } else if v > hi + LIMIT_SLACK {
                Err(format!(
                    "needs phi{} = {v:?} rad ({:.4} deg), above the joint limit phi{} <= {hi:?} rad ({:.4} deg) (outside the working area)",
                    j, deg(v), j, deg(hi)
                ))
            } else {
                Ok(v.clamp(lo, hi))
            }
        };
        let phi2 = check(2, phi2, lo2, hi2)?;
        let phi1 = check(1, phi1, lo1, hi1)?;
        Ok([phi1, phi2])
    }

    /// [`TwoLinkArm::forward_one`] on every row of `phi` (row-major `n x 2`).
    pub fn forward(&self, phi: &[f64]) -> Result<Vec<f64>> {
        check_rows("phi", phi)?;
        Ok(self.forward_unchecked(phi))
    }

    /// [`TwoLinkArm::forward`] without the checks (`phi.len()` even, finite or not).
    pub fn forward_unchecked(&self, phi: &[f64]) -> Vec<f64> {
        phi.chunks_exact(2)
            .flat_map(|p| self.forward_one(p[0], p[1]))
            .collect()
    }

    /// [`TwoLinkArm::jacobian_one`] on every row of `phi`; row-major `n x 4`.
    pub fn jacobian(&self, phi: &[f64]) -> Result<Vec<f64>> {
        check_rows("phi", phi)?;
        Ok(phi
            .chunks_exact(2)
            .flat_map(|p| self.jacobian_one(p[0], p[1]))
            .collect())
    }

    /// The joint angles of every working point of `xy` (row-major `n x 2`), inside the limits.
    ///
    /// Errors: [`KnotshiftError::Reach`] naming the first point that is out of reach or needs an
    /// angle outside the joint limits, and which limit it breaks.
    pub fn inverse(&self, xy: &[f64]) -> Result<Vec<f64>> {
        check_rows("xy", xy)?;
        let mut out = Vec::with_capacity(xy.len());
        for (index, p) in xy.chunks_exact(2).enumerate() {
            match self.inverse_one(p[0], p[1]) {
                Ok(phi) => out.extend_from_slice(&phi),
                Err(rule) => {
                    return Err(KnotshiftError::Reach {
                        arg: "xy",
                        index,
                        x: p[0],
                        y: p[1],
                        rule,
                    })
                }
            }
        }
        Ok(out)
    }

    /// Whether each working point of `xy` lies in the working area (has joint angles inside the
    /// limits).
    pub fn reachable(&self, xy: &[f64]) -> Result<Vec<bool>> {
        check_rows("xy", xy)?;
        Ok(xy
            .chunks_exact(2)
            .map(|p| self.inverse_one(p[0], p[1]).is_ok())
            .collect())
    }

    /// The Cartesian motion of the working point from a joint motion: position `f(phi)`,
    /// velocity `J(phi) phi'` and acceleration `J(phi) phi'' + (dJ/dt) phi'`, i.e. with
    /// `w1 = phi1'`, `w12 = phi1' + phi2'`, `a1 = phi1''`, `a12 = phi1'' + phi2''`:
    ///
    /// ```text
    /// x'' = -L1 (cos(phi1) w1^2 + sin(phi1) a1) - L2 (cos(phi12) w12^2 + sin(phi12) a12)
    /// y'' =  L1 (cos(phi1) a1 - sin(phi1) w1^2) + L2 (cos(phi12) a12 - sin(phi12) w12^2)
    /// ```
    ///
    /// All three inputs are row-major `n x 2`; returns `(position, velocity, acceleration)`.
    pub fn motion(
        &self,
        phi: &[f64],
        dphi: &[f64],
        ddphi: &[f64],
    ) -> Result<(Vec<f64>, Vec<f64>, Vec<f64>)> {
        check_rows("phi", phi)?;
        check_rows("dphi", dphi)?;
        check_rows("ddphi", ddphi)?;
        if dphi.len() != phi.len() || ddphi.len() != phi.len() {
            return Err(KnotshiftError::shape(
                "dphi, ddphi",
                format!(
                    "have {} and {} rows; they must have as many rows as phi ({})",
                    dphi.len() / 2,
                    ddphi.len() / 2,
                    phi.len() / 2
                ),
            ));
        }
        let (l1, l2) = (self.l1, self.l2);
        let n = phi.len();
        let (mut pos, mut vel, mut acc) = (
            Vec::with_capacity(n),
            Vec::with_capacity(n),
            Vec::with_capacity(n),
        );
        for r in 0..n / 2 {
            let (p1, p2) = (phi[2 * r], phi[2 * r + 1]);
            let (w1, w12) = (dphi[2 * r], dphi[2 * r] + dphi[2 * r + 1]);
            let (a1, a12) = (ddphi[2 * r], ddphi[2 * r] + ddphi[2 * r + 1]);
            let (s1, c1) = p1.sin_cos();
            let (s12, c12) = (p1 + p2).sin_cos();
            pos.extend_from_slice(&[l1 * c1 + l2 * c12, l1 * s1 + l2 * s12]);
            vel.extend_from_slice(&[
                -l1 * s1 * w1 - l2 * s12 * w12,
                l1 * c1 * w1 + l2 * c12 * w12,
            ]);
            acc.extend_from_slice(&[
                -l1 * (c1 * w1 * w1 + s1 * a1) - l2 * (c12 * w12 * w12 + s12 * a12),
                l1 * (c1 * a1 - s1 * w1 * w1) + l2 * (c12 * a12 - s12 * w12 * w12),
            ]);
        }
        Ok((pos, vel, acc))
    }

    /// An upper bound on the Cartesian speed of the working point for any joint motion within
    /// `limits` (joint speed bound `V`): `|d(x, y)/dt| = |L1 e1' w1 + L2 e12' (w1 + w2)| <= L1
    /// |w1| + L2 |w1 + w2|`, so `<= (L1 + L2) V_1 + L2 V_2` per axis and `<= sqrt((L1 + L2)^2 +
    /// L2^2) V` for a Euclidean joint speed bound (Cauchy-Schwarz). `limits` must be for
    /// `d = 2`.
    pub fn speed_bound(&self, limits: &Limits) -> f64 {
        let (l1, l2) = (self.l1, self.l2);
        match limits.norm {
            Norm::Axis => (l1 + l2) * (3.0 * limits.vlim[0]) + l2 * (3.0 * limits.vlim[1]),
            Norm::Euclidean => ((l1 + l2) * (l1 + l2) + l2 * l2).sqrt() * (3.0 * limits.vlim[0]),
        }
    }
}

/// Checks a row-major `n x 2` array: even length, finite entries.
fn check_rows(arg: &'static str, data: &[f64]) -> Result<()> {
    if !data.len().is_multiple_of(2) {
        return Err(KnotshiftError::shape(
            arg,
            format!(
                "length {} is not a multiple of 2 (rows of two entries)",
                data.len()
            ),
        ));
    }
    check_finite_matrix(arg, data, 2)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::paths::SplitMix64;

    fn arm() -> TwoLinkArm {
        TwoLinkArm::seed(1.0, 0.8).unwrap()
    }

    #[test]
    fn forward_inverse_round_trip_over_the_working_area() {
        let a = arm();
        let [[lo1, hi1], [lo2, hi2]] = a.limits();
        let mut rng = SplitMix64::new(3);
        for k in 0..20_000 {
            // Corners and edges of the limits too.
            let (u, v) = match k {
                0 => (0.0, 0.0),
                1 => (1.0, 1.0),
                2 => (0.0, 1.0),
                3 => (1.0, 0.0),
                _ => (rng.next_f64(), rng.next_f64()),
            };
            let phi = [lo1 + u * (hi1 - lo1), lo2 + v * (hi2 - lo2)];
            let xy = a.forward_one(phi[0], phi[1]);
            let back = a.inverse_one(xy[0], xy[1]).unwrap();
            assert!(
                (back[0] - phi[0]).abs() <= 1e-12 && (back[1] - phi[1]).abs() <= 1e-12,
                "{phi:?} -> {xy:?} -> {back:?}"
            );
            let again = a.forward_one(back[0], back[1]);
            assert!((again[0] - xy[0]).abs() <= 1e-12 && (again[1] - xy[1]).abs() <= 1e-12);
        }
    }

    #[test]
    fn jacobian_matches_central_differences() {
        let a = arm();
        let mut rng = SplitMix64::new(5);
        for _ in 0..200 {
            let phi = [4.0 * rng.next_f64() - 2.0, 4.0 * rng.next_f64() - 2.0];
            let j = a.jacobian_one(phi[0], phi[1]);
            let h = 1e-6;
            for col in 0..2 {
                let mut p = phi;
                let mut m = phi;
                p[col] += h;
                m[col] -= h;
                let (fp, fm) = (a.forward_one(p[0], p[1]), a.forward_one(m[0], m[1]));
                for row in 0..2 {
                    let fd = (fp[row] - fm[row]) / (2.0 * h);
                    assert!((fd - j[2 * row + col]).abs() < 1e-8, "{phi:?} {row} {col}");
                }
            }
        }
    }

    #[test]
    fn motion_is_the_derivative_of_the_position() {
        let a = arm();
        // phi(t) = p0 + w t + al t^2 / 2.
        let (p0, w, al) = ([0.8, 1.5], [0.7, -1.1], [2.0, 0.5]);
        let at = |t: f64| [0, 1].map(|i| p0[i] + w[i] * t + 0.5 * al[i] * t * t);
        let t = 0.3;
        let phi = at(t);
        let dphi = [0, 1].map(|i| w[i] + al[i] * t);
        let (pos, vel, acc) = a.motion(&phi, &dphi, &al).unwrap();
        let h = 1e-4;
        let (fp, f0, fm) = (
            a.forward_one(at(t + h)[0], at(t + h)[1]),
            a.forward_one(phi[0], phi[1]),
            a.forward_one(at(t - h)[0], at(t - h)[1]),
        );
        for i in 0..2 {
            assert_eq!(pos[i], f0[i]);
            assert!((vel[i] - (fp[i] - fm[i]) / (2.0 * h)).abs() < 1e-7);
            assert!((acc[i] - (fp[i] - 2.0 * f0[i] + fm[i]) / (h * h)).abs() < 1e-5);
        }
    }

    #[test]
    fn seed_limits_are_enforced() {
        let a = arm();
        let r = |v: f64| v.to_radians();
        // Just outside each limit, the other angle in the middle of its range.
        let cases = [
            ([r(24.9), r(100.0)], "phi1 >= "),
            ([r(106.1), r(100.0)], "phi1 <= "),
            ([r(60.0), r(47.9)], "phi2 >= "),
            ([r(60.0), r(150.1)], "phi2 <= "),
        ];
        for (phi, rule) in cases {
            let xy = a.forward_one(phi[0], phi[1]);
            let pts = [0.0, 1.2, xy[0], xy[1]];
            let e = a.inverse(&pts).unwrap_err();
            match &e {
                KnotshiftError::Reach { index, .. } => assert_eq!(*index, 1, "{e}"),
                other => panic!("{other:?}"),
            }
            assert!(e.to_string().contains(rule), "{e}");
            assert!(e.to_string().starts_with("xy[1] = ("), "{e}");
        }
        // Out of reach, beyond l1 + l2 and inside |l1 - l2|.
        let far = a.inverse(&[2.0, 1.0]).unwrap_err().to_string();
        assert!(far.contains("exceeds l1 + l2 = 1.8"), "{far}");
        let near = a.inverse(&[0.1, 0.0]).unwrap_err().to_string();
        assert!(near.contains("below |l1 - l2|"), "{near}");
        // The elbow-down twin of a reachable point is not in the limits: one solution only.
        let phi = [r(60.0), r(100.0)];
        let xy = a.forward_one(phi[0], phi[1]);
        let beta = (0.8 * phi[1].sin()).atan2(1.0 + 0.8 * phi[1].cos());
        let twin = [phi[0] + 2.0 * beta, -phi[1]];
        let xy2 = a.forward_one(twin[0], twin[1]);
        assert!((xy[0] - xy2[0]).abs() < 1e-12 && (xy[1] - xy2[1]).abs() < 1e-12);
        let got = a.inverse_one(xy[0], xy[1]).unwrap();
        assert!((got[0] - phi[0]).abs() < 1e-12 && (got[1] - phi[1]).abs() < 1e-12);
    }

    #[test]
    fn bad_arms_are_parameter_errors() {
        let ok = [[0.4, 1.8], [0.8, 2.6]];
        for (l1, l2, limits, arg) in [
            (0.0, 1.0, ok, "l1"),
            (1.0, f64::NAN, ok, "l2"),
            (1.0, 1.0, [[1.0, 0.5], [0.8, 2.6]], "joint_limits"),
            (1.0, 1.0, [[0.0, 7.0], [0.8, 2.6]], "joint_limits"),
            (1.0, 1.0, [[0.0, 1.0], [-0.5, 2.6]], "joint_limits"),
            (1.0, 1.0, [[0.0, 1.0], [0.5, PI]], "joint_limits"),
        ] {
            match TwoLinkArm::new(l1, l2, limits) {
                Err(KnotshiftError::Parameter { arg: a, .. }) => assert_eq!(a, arg),
                other => panic!("{other:?}"),
            }
        }
        // A negative elbow range is fine (mirror image).
        let m = TwoLinkArm::new(1.0, 0.8, [[0.5, 2.0], [-2.6, -0.8]]).unwrap();
        let xy = m.forward_one(1.0, -1.5);
        let back = m.inverse_one(xy[0], xy[1]).unwrap();
        assert!((back[0] - 1.0).abs() < 1e-12 && (back[1] + 1.5).abs() < 1e-12);
    }

    #[test]
    fn rows_are_checked() {
        let a = arm();
        assert!(matches!(
            a.forward(&[1.0, 2.0, 3.0]),
            Err(KnotshiftError::Shape { .. })
        ));
        let e = a.jacobian(&[1.0, f64::NAN]).unwrap_err().to_string();
        assert_eq!(
            e,
            "phi[0, 1] = NaN: must be finite (NaN and inf are not allowed)"
        );
    }

    #[test]
    fn plan_with_arm_measures_the_tolerance_in_cartesian_units() {
        use crate::plan::{plan, plan_with_arm, PlanOptions};
        // 100 points on a straight 608 mm line, an arm in millimetres: a tolerance of 0.01 is
        // 0.01 mm with the arm, 0.01 rad (about 10 mm here) without it.
        let a = TwoLinkArm::seed(1000.0, 800.0).unwrap();
        let xy: Vec<f64> = (0..100)
            .flat_map(|k| {
                let u = k as f64 / 99.0;
                [-700.0 + 600.0 * u, 700.0 + 100.0 * u]
            })
            .collect();
        let phi = a.inverse(&xy).unwrap();
        let opts = PlanOptions {
            tolerance: Some(0.01),
            method: crate::plan::Method::Sweep,
            ..Default::default()
        };
        let (v, acc) = ([3.0], [10.0]);
        let mapped = plan_with_arm(&phi, 2, &v, &acc, Norm::Axis, &opts, Some(&a)).unwrap();
        let joint = plan(&phi, 2, &v, &acc, Norm::Axis, &opts).unwrap();
        assert!(
            joint.stats.knots_removed > mapped.stats.knots_removed,
            "{:?} {:?}",
            joint.stats,
            mapped.stats
        );
        // Without a tolerance the arm changes nothing.
        let free = PlanOptions::default();
        let (p1, p2) = (
            plan_with_arm(&phi, 2, &v, &acc, Norm::Axis, &free, Some(&a)).unwrap(),
            plan(&phi, 2, &v, &acc, Norm::Axis, &free).unwrap(),
        );
        assert_eq!(p1.spline, p2.spline);
        assert_eq!(p1.removed_points, p2.removed_points);
        let three = [0.0, 1.0, 2.0, 1.0, 2.0, 3.0];
        assert!(matches!(
            plan_with_arm(&three, 3, &v, &acc, Norm::Axis, &opts, Some(&a)),
            Err(KnotshiftError::Shape { arg: "points", .. })
        ));
    }

    #[test]
    fn speed_bound_bounds_the_cartesian_speed() {
        let a = arm();
        let limits = Limits::new(&[1.0, 2.0], &[1.0], Norm::Axis, 2).unwrap();
        let bound = a.speed_bound(&limits);
        let mut rng = SplitMix64::new(9);
        for _ in 0..2000 {
            let phi = [4.0 * rng.next_f64(), 4.0 * rng.next_f64()];
            let w = [2.0 * rng.next_f64() - 1.0, 4.0 * rng.next_f64() - 2.0];
            let (_, v, _) = a.motion(&phi, &w, &[0.0, 0.0]).unwrap();
            assert!(v[0].hypot(v[1]) <= bound * (1.0 + 1e-12));
        }
    }
}
