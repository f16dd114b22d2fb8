//! # knotshift-core
//!
//! Time-optimal rest-to-rest motion along a prescribed path as a clamped cubic B-spline whose
//! control points are the programmed points, by the knot-shifting algorithm of Hoffmann & Sauer,
//! "A spline optimization problem from robotics" (2006). Plain Rust: no Python in this crate.
//!
//! - [`bspline`]: clamped B-splines, de Boor evaluation, derivative control points (5), (6).
//! - [`constraints`]: the bounds of problem (8) as ratios on derivative control points.
//! - [`shift`]: the one-sided bisection knot shift of section 3 (13).
//! - [`removal`]: knot removal where an interval reaches the floor `eta`.
//! - [`contour`]: the curve's distance from the programmed polyline (the removal tolerance).
//! - [`optimize`]: problem (8) in all intervals jointly (barrier method, banded Newton steps).
//! - [`banded`]: banded symmetric Cholesky for those Newton steps.
//! - [`jet`]: second-order forward-mode derivatives over five intervals (exact velocity terms).
//! - [`plan`]: the offline planner that strings them together.
//! - [`lookahead`]: the online look-ahead planner (points stream in, C2 segments out).
//! - [`quadratic`]: the velocity-only quadratic spline in closed form (12).
//! - [`extrema`]: exact maxima of velocity and acceleration of a planned spline.
//! - [`kinematics`]: the paper's two-joint arm (forward, inverse within the joint limits, Jacobian).
//! - [`verify`]: re-checks a planned motion from its coefficients.
//! - [`paths`]: the named example paths shared by tests, benches and the demo.

pub mod banded;
pub mod bspline;
pub mod constraints;
pub mod contour;
pub mod error;
pub mod extrema;
pub mod jet;
pub mod kinematics;
pub mod lookahead;
pub mod optimize;
pub mod paths;
pub mod plan;
pub mod quadratic;
pub mod removal;
pub mod shift;
pub mod verify;

pub use bspline::{BSpline, OutOfDomain};
pub use constraints::{Limits, Norm};
pub use error::{KnotshiftError, Result};
pub use kinematics::TwoLinkArm;
pub use plan::{plan, plan_many, plan_with_arm, Method, Plan, PlanOptions, PlanStats};
pub use quadratic::plan_quadratic;
