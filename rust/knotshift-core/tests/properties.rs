//! Property tests (proptest) of the core: B-spline identities and the planner's guarantees on
//! random inputs. A failing case is printed by proptest with its seed and shrunk input.

use knotshift_core::constraints::all_ratios;
use knotshift_core::lookahead::{default_horizon_and_lead, OnlineOptions, OnlinePlanner};
use knotshift_core::verify::verify;
use knotshift_core::{
    plan, BSpline, KnotshiftError, Limits, Method, Norm, OutOfDomain, PlanOptions,
};
use proptest::prelude::*;

/// A clamped cubic knot vector with `n` control points and random positive interior gaps.
fn knots_from_gaps(gaps: &[f64]) -> Vec<f64> {
    let mut t = vec![0.0; 4];
    let mut acc = 0.0;
    for g in gaps {
        acc += g;
        t.push(acc);
    }
    let end = *t.last().unwrap();
    t.extend([end; 3]);
    t
}

fn intervals(knots: &[f64]) -> Vec<f64> {
    knots.windows(2).map(|w| w[1] - w[0]).collect()
}

/// A smooth random curve of `steps.len() / dim` points in `R^dim`: each axis moves by a
/// low-passed random velocity (`steps` in `-1..1`), `step` per point.
fn dense_walk(steps: &[f64], dim: usize, step: f64) -> Vec<f64> {
    let m = steps.len() / dim;
    let mut pts = vec![0.0; m * dim];
    let mut vel = vec![0.5; dim];
    for r in 1..m {
        for c in 0..dim {
            vel[c] = 0.95 * vel[c] + 0.05 * steps[r * dim + c];
            pts[r * dim + c] = pts[(r - 1) * dim + c] + step * vel[c];
        }
    }
    pts
}

proptest! {
    // 128 cases each; PROPTEST_CASES=N for a longer local run.
    #![proptest_config(ProptestConfig::with_cases(
        std::env::var("PROPTEST_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(128)
    ))]

    #[test]
    fn partition_of_unity(gaps in prop::collection::vec(0.05f64..2.0, 1..12), u in 0.0f64..1.0) {
        let knots = knots_from_gaps(&gaps);
        let n = knots.len() - 4;
        let s = BSpline::new(3, knots.clone(), vec![1.0; n], 1).unwrap();
        let t = u * knots[knots.len() - 1];
        let v = s.evaluate(&[t], 0, OutOfDomain::Error).unwrap()[0];
        prop_assert!((v - 1.0).abs() < 1e-13, "t={t} v={v}");
    }

    #[test]
    fn derivative_matches_central_differences(
        gaps in prop::collection::vec(0.2f64..2.0, 1..8),
        seed in prop::collection::vec(-3.0f64..3.0, 12),
        u in 0.05f64..0.95,
        nu in 1usize..=3,
    ) {
        let knots = knots_from_gaps(&gaps);
        let n = knots.len() - 4;
        let cps: Vec<f64> = (0..n).map(|k| seed[k % seed.len()] * (1.0 + k as f64 * 0.1)).collect();
        let s = BSpline::new(3, knots.clone(), cps, 1).unwrap();
        let t = u * knots[knots.len() - 1];
        // Stay off the knots for the jerk (piecewise constant).
        let h = 1e-6;
        prop_assume!(knots.iter().all(|k| (k - t).abs() > 10.0 * h));
        let f = |x: f64| s.evaluate(&[x], nu - 1, OutOfDomain::Error).unwrap()[0];
        let fd = (f(t + h) - f(t - h)) / (2.0 * h);
        let d = s.evaluate(&[t], nu, OutOfDomain::Error).unwrap()[0];
        prop_assert!((fd - d).abs() < 1e-4 * (1.0 + d.abs()), "nu={nu} t={t} fd={fd} d={d}");
    }

    #[test]
    fn nasty_paths_plan_feasibly_or_refuse_with_typed_errors(
        dim in 1usize..=7,
        raw in prop::collection::vec(-5.0f64..5.0, 14..200),
        scale_exp in -6i32..=6,
        spread_exp in 0i32..=6,
        kind in 0u8..4,
        eta in prop::sample::select(vec![1e-6, 1e-4, 5e-3]),
        remove in any::<bool>(),
    ) {
        let m = raw.len() / dim;
        prop_assume!(m >= 2);
        let scale = 10f64.powi(scale_exp);
        let mut pts: Vec<f64> = raw[..m * dim].iter().map(|v| v * scale).collect();
        match kind {
            // Near-duplicates: every other point 1e-12 (relative) from its predecessor.
            0 => {
                for r in (1..m).step_by(2) {
                    for c in 0..dim {
                        pts[r * dim + c] = pts[(r - 1) * dim + c] * (1.0 + 1e-12) + 1e-12 * scale;
                    }
                }
            }
            // A collinear run through the middle.
            1 => {
                let (a, b) = (m / 4, 3 * m / 4);
                for r in a..=b {
                    let u = (r - a) as f64 / (b - a).max(1) as f64;
                    for c in 0..dim {
                        pts[r * dim + c] = pts[a * dim + c] + u * scale * (c as f64 + 1.0);
                    }
                }
            }
            // Sharp reversals: a point and straight back.
            2 => {
                for r in (2..m).step_by(3) {
                    for c in 0..dim {
                        pts[r * dim + c] = pts[(r - 2) * dim + c];
                    }
                }
            }
            _ => {}
        }
        // Bounds differing by up to 1e6 between axes.
        let spread = 10f64.powi(spread_exp);
        let f = |c: usize| if dim == 1 { 1.0 } else { spread.powf(c as f64 / (dim - 1) as f64) };
        let vmax: Vec<f64> = (0..dim).map(|c| scale * f(c)).collect();
        let amax: Vec<f64> = (0..dim).map(|c| 3.0 * scale * f(c)).collect();
        let opts = PlanOptions { eta, remove_knots: remove, max_sweeps: 200, ..Default::default() };
        match plan(&pts, dim, &vmax, &amax, Norm::Axis, &opts) {
            Ok(p) => {
                let limits = Limits::new(&vmax, &amax, Norm::Axis, dim).unwrap();
                let r = knotshift_core::verify::verify(&p.spline, &limits, Some(eta));
                prop_assert!(r.ok, "verify: {:?}", r.problems);
                prop_assert!(p.stats.sweeps <= 200);
            }
            Err(KnotshiftError::Shape { rule, .. }) if rule.contains("identical") => {}
            Err(KnotshiftError::Parameter { rule, .. }) if rule.contains("double precision") => {}
            Err(e) => return Err(TestCaseError::fail(format!("unexpected error {e}"))),
        }
    }

    #[test]
    fn planned_motion_is_feasible_at_rest_and_no_longer(
        dim in 1usize..=4,
        raw in prop::collection::vec(-5.0f64..5.0, 2..120),
        vmax in prop::collection::vec(0.1f64..5.0, 4),
        amax in prop::collection::vec(0.1f64..20.0, 4),
        euclidean in any::<bool>(),
        remove in any::<bool>(),
        eta in prop::sample::select(vec![1e-4, 5e-3, 5e-2]),
    ) {
        let m = raw.len() / dim;
        prop_assume!(m >= 2);
        let pts = &raw[..m * dim];
        let norm = if euclidean { Norm::Euclidean } else { Norm::Axis };
        let (v, a) = if euclidean { (&vmax[..1], &amax[..1]) } else { (&vmax[..dim], &amax[..dim]) };
        let opts = PlanOptions { eta, remove_knots: remove, ..Default::default() };
        let p = match plan(pts, dim, v, a, norm, &opts) {
            Ok(p) => p,
            Err(KnotshiftError::Shape { rule, .. }) if rule.contains("identical") => return Ok(()),
            Err(e) => return Err(TestCaseError::fail(format!("unexpected error {e}"))),
        };
        let limits = Limits::new(v, a, norm, dim).unwrap();
        let (rv, ra) = all_ratios(p.spline.control_points(), &intervals(p.spline.knots()), dim, &limits);
        prop_assert!(rv <= 1.0 + 1e-12 && ra <= 1.0 + 1e-12, "rv={rv} ra={ra}");
        prop_assert!(p.stats.duration <= p.stats.initial_duration);
        prop_assert!(p.stats.converged);
        let (t0, t1) = p.spline.domain();
        for nu in 1..=2 {
            let ends = p.spline.evaluate(&[t0, t1], nu, OutOfDomain::Error).unwrap();
            prop_assert!(ends.iter().all(|x| *x == 0.0), "nu={nu} ends={ends:?}");
        }
        // Interior knots simple (C2) and every interval at least eta (up to the rounding of
        // absolute knots of size t1).
        let k = p.spline.knots();
        let n = p.spline.num_control_points() - 1;
        for i in 3..=n {
            let h = k[i + 1] - k[i];
            prop_assert!(h > 0.0 && h >= eta - 8.0 * f64::EPSILON * t1, "h[{i}]={h}");
        }
    }

    /// Jerk bounds and the exact velocity bound, with both methods: the exact re-check passes
    /// (velocity and acceleration maxima, the jerk on every span), and the interior-point method
    /// is never longer than the sweep.
    #[test]
    fn jerk_and_exact_velocity_plans_verify(
        dim in 1usize..=3,
        raw in prop::collection::vec(-3.0f64..3.0, 2..60),
        vmax in 0.1f64..3.0,
        amax in 0.2f64..10.0,
        jmax in prop::option::of(0.2f64..50.0),
        exact in any::<bool>(),
        euclidean in any::<bool>(),
    ) {
        let m = raw.len() / dim;
        prop_assume!(m >= 2);
        let pts = &raw[..m * dim];
        let norm = if euclidean { Norm::Euclidean } else { Norm::Axis };
        let mut durations = vec![];
        for method in [Method::Sweep, Method::InteriorPoint] {
            let opts = PlanOptions {
                method,
                jmax: jmax.map(|j| vec![j]),
                exact_velocity: exact,
                ..Default::default()
            };
            let p = match plan(pts, dim, &[vmax], &[amax], norm, &opts) {
                Ok(p) => p,
                Err(KnotshiftError::Shape { rule, .. }) if rule.contains("identical") => return Ok(()),
                Err(e) => return Err(TestCaseError::fail(format!("unexpected error {e}"))),
            };
            let j = jmax.map(|j| vec![j]);
            let limits = Limits::with_jerk(&[vmax], &[amax], j.as_deref(), norm, dim).unwrap();
            let report = verify(&p.spline, &limits, Some(0.005));
            prop_assert!(report.ok, "{method:?}: {:?}", report.problems);
            durations.push(p.stats.duration);
        }
        prop_assert!(durations[1] <= durations[0], "{durations:?}");
    }

    /// Floor decimation on dense random walks (steps far below `V eta`, so the intervals sit at
    /// the floor): the plan holds every bound, is never longer than without decimation, and
    /// goes below the programmed points' floor `(M + 1) eta` when it decimates.
    #[test]
    fn floor_decimation_is_feasible_and_never_longer(
        dim in 1usize..=3,
        steps in prop::collection::vec(-1.0f64..1.0, 600..1800),
        step in 1e-4f64..2e-3,
        vmax in 0.5f64..4.0,
        amax in 1.0f64..40.0,
        jmax in prop::option::of(20.0f64..2000.0),
        euclidean in any::<bool>(),
    ) {
        let pts = dense_walk(&steps, dim, step);
        let norm = if euclidean { Norm::Euclidean } else { Norm::Axis };
        let j = jmax.map(|j| vec![j]);
        let with = PlanOptions { jmax: j.clone(), ..Default::default() };
        let without = PlanOptions { decimate: false, ..with.clone() };
        let (a, b) = match (
            plan(&pts, dim, &[vmax], &[amax], norm, &with),
            plan(&pts, dim, &[vmax], &[amax], norm, &without),
        ) {
            (Ok(a), Ok(b)) => (a, b),
            (Err(KnotshiftError::Shape { rule, .. }), _) if rule.contains("identical") => return Ok(()),
            (a, b) => return Err(TestCaseError::fail(format!("unexpected {:?} {:?}", a.err(), b.err()))),
        };
        let limits = Limits::with_jerk(&[vmax], &[amax], j.as_deref(), norm, dim).unwrap();
        let report = verify(&a.spline, &limits, Some(0.005));
        prop_assert!(report.ok, "{:?}", report.problems);
        prop_assert!(a.stats.duration <= b.stats.duration, "{} > {}", a.stats.duration, b.stats.duration);
        if a.spline.num_control_points() < b.spline.num_control_points() {
            prop_assert!(a.stats.duration < b.stats.duration);
        }
    }

    /// The online planner's thinning on dense random walks pushed in random chunks: the
    /// committed motion holds every bound (the exact check), rests at both ends at the first
    /// and last points.
    #[test]
    fn thinned_streams_are_feasible(
        dim in 1usize..=3,
        steps in prop::collection::vec(-1.0f64..1.0, 600..1800),
        step in 1e-4f64..2e-3,
        vmax in 0.5f64..4.0,
        amax in 5.0f64..40.0,
        chunks in prop::collection::vec(1usize..30, 1..200),
        euclidean in any::<bool>(),
    ) {
        let pts = dense_walk(&steps, dim, step);
        let m = pts.len() / dim;
        let norm = if euclidean { Norm::Euclidean } else { Norm::Axis };
        let limits = Limits::new(&[vmax], &[amax], norm, dim).unwrap();
        let plan_opts = PlanOptions::default();
        let (horizon, lead) = default_horizon_and_lead(&limits, plan_opts.eta).unwrap();
        let o = OnlineOptions { plan: plan_opts, horizon, lead, keep_history: true };
        let mut on = OnlinePlanner::new(dim, &[vmax], &[amax], norm, o).unwrap();
        let (mut i, mut c) = (0, 0);
        while i < m {
            let k = chunks[c % chunks.len()].min(m - i);
            on.push(&pts[i * dim..(i + k) * dim]).unwrap();
            i += k;
            c += 1;
        }
        on.finish().unwrap();
        let spline = on.committed().unwrap().unwrap();
        let report = verify(&spline, &limits, Some(0.005));
        prop_assert!(report.ok, "{:?} {:?}", report.problems, on.stats());
        let (t0, t1) = spline.domain();
        let ends = spline.evaluate(&[t0, t1], 0, OutOfDomain::Error).unwrap();
        for c in 0..dim {
            prop_assert!((ends[c] - pts[c]).abs() <= 1e-9);
            prop_assert!((ends[dim + c] - pts[(m - 1) * dim + c]).abs() <= 1e-9);
        }
    }
}
