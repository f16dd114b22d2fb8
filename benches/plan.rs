//! Criterion benches of the Rust core: the full planner, one sweep of it, and B-spline
//! evaluation of a planned trajectory.
//!
//! Every path comes from `knotshift_core::paths` (the one module shared by the tests, these
//! benches, the demo and `knotshift.examples`), with the bounds of `knotshift.examples.
//! DEFAULT_BOUNDS`. Run with
//!
//! ```text
//! cargo bench -p knotshift-core --bench plan
//! ```
//!
//! (`-- --quick` for a fast check, `-- plan_one_sweep` to run one group). See `benches/README.md`.

use std::hint::black_box;
use std::time::Duration;

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use knotshift_core::lookahead::{default_horizon, OnlineOptions, OnlinePlanner};
use knotshift_core::paths;
use knotshift_core::{plan, BSpline, Limits, Method, Norm, OutOfDomain, PlanOptions};

/// Seed of the random smooth 6-D joint path (the default of `knotshift.examples.random_smooth`).
const SEED: u64 = 0;
/// Joints of the random smooth path.
const JOINTS: usize = 6;

/// One planning problem: row-major points, their dimension and per-axis bounds.
struct Problem {
    points: Vec<f64>,
    dim: usize,
    vmax: Vec<f64>,
    amax: Vec<f64>,
}

impl Problem {
    fn new(points: Vec<f64>, dim: usize, vmax: f64, amax: f64) -> Self {
        Problem {
            points,
            dim,
            vmax: vec![vmax; dim],
            amax: vec![amax; dim],
        }
    }

    fn random_smooth(m: usize) -> Self {
        Problem::new(paths::random_smooth(m, JOINTS, SEED), JOINTS, 1.0, 2.0)
    }

    fn triangle(m: usize) -> Self {
        Problem::new(paths::triangle(m), 2, 0.5, 2.0)
    }

    fn cam_like(m: usize) -> Self {
        Problem::new(paths::cam_like(m), 2, 100.0, 1000.0)
    }

    fn points(&self) -> usize {
        self.points.len() / self.dim
    }

    fn plan(&self, opts: &PlanOptions) -> knotshift_core::Plan {
        plan(
            black_box(&self.points),
            self.dim,
            black_box(&self.vmax),
            black_box(&self.amax),
            Norm::Axis,
            opts,
        )
        .expect("an example path must plan")
    }
}

/// Fewer samples for the slow cases, so that a sample's iterations fit the measurement time.
fn sample_size_for(points: usize) -> usize {
    if points >= 3000 {
        30
    } else {
        100
    }
}

/// The full planner (knot removal on) at 30 to 3,000 points, with each method: the paper's sweep
/// (to convergence) and the interior-point default (barrier method, then sweeps), and the
/// interior-point method with a jerk bound.
fn bench_plan(c: &mut Criterion) {
    let cases: Vec<(&str, Problem)> = vec![
        ("random_smooth_6d", Problem::random_smooth(30)),
        ("random_smooth_6d", Problem::random_smooth(300)),
        ("random_smooth_6d", Problem::random_smooth(1000)),
        ("random_smooth_6d", Problem::random_smooth(3000)),
        ("triangle", Problem::triangle(30)),
        ("cam_like", Problem::cam_like(300)),
        ("cam_like", Problem::cam_like(3000)),
    ];
    let methods = [
        ("plan_sweep", Method::Sweep, None),
        ("plan_interior_point", Method::InteriorPoint, None),
        ("plan_interior_point_jerk", Method::InteriorPoint, Some(5.0)),
    ];
    for (group_name, method, jerk) in methods {
        let mut group = c.benchmark_group(group_name);
        for (name, problem) in &cases {
            let m = problem.points();
            if jerk.is_some() && m > 1000 {
                continue;
            }
            let opts = PlanOptions {
                method,
                // A jerk bound in the units of each path's acceleration bound: J = 2.5 A / s.
                jmax: jerk.map(|j| vec![j * problem.amax[0] / 2.0; problem.dim]),
                ..PlanOptions::default()
            };
            group.sample_size(sample_size_for(m));
            group.throughput(Throughput::Elements(m as u64));
            group.bench_with_input(BenchmarkId::new(*name, m), problem, |b, p| {
                b.iter(|| p.plan(&opts))
            });
        }
        group.finish();
    }
}

/// The planner capped at one sweep (initial stretch plus one pass of bisection and removal).
fn bench_plan_one_sweep(c: &mut Criterion) {
    let opts = PlanOptions {
        max_sweeps: 1,
        method: Method::Sweep,
        ..PlanOptions::default()
    };
    let mut group = c.benchmark_group("plan_one_sweep");
    let cases: Vec<(&str, Problem)> = vec![
        ("random_smooth_6d", Problem::random_smooth(300)),
        ("random_smooth_6d", Problem::random_smooth(3000)),
        ("cam_like", Problem::cam_like(300)),
        ("cam_like", Problem::cam_like(3000)),
    ];
    for (name, problem) in &cases {
        let m = problem.points();
        group.sample_size(sample_size_for(m));
        group.throughput(Throughput::Elements(m as u64));
        group.bench_with_input(BenchmarkId::new(*name, m), problem, |b, p| {
            b.iter(|| p.plan(&opts))
        });
    }
    group.finish();
}

/// Evaluation of a planned 3,000-point spline at 10,000 times (position and acceleration) and
/// its derivative control points (5), (6).
fn bench_bspline(c: &mut Criterion) {
    const TIMES: usize = 10_000;
    let problem = Problem::random_smooth(3000);
    let spline: BSpline = problem.plan(&PlanOptions::default()).spline;
    let (a, b) = spline.domain();
    let ts: Vec<f64> = (0..TIMES)
        .map(|k| a + (b - a) * k as f64 / (TIMES - 1) as f64)
        .collect();

    let mut group = c.benchmark_group("bspline");
    group.throughput(Throughput::Elements(TIMES as u64));
    group.sample_size(50);
    for nu in [0usize, 2] {
        group.bench_with_input(BenchmarkId::new("evaluate_nu", nu), &nu, |bch, &nu| {
            bch.iter(|| {
                spline
                    .evaluate(black_box(&ts), nu, OutOfDomain::Error)
                    .expect("times are inside the domain")
            })
        });
    }
    let n = spline.num_control_points();
    group.sample_size(100);
    group.throughput(Throughput::Elements(n as u64));
    group.bench_function(BenchmarkId::new("derivative_control_points", 3000), |bch| {
        bch.iter(|| black_box(&spline).derivative_control_points())
    });
    group.finish();
}

/// The online planner: one `push` of one 6-D point into a planner that has already streamed 500
/// points (default horizon), the mean push over a 10,000-point stream, and the controller-loop
/// sampler of the committed motion.
fn bench_online(c: &mut Criterion) {
    let dim = 6;
    let pts = paths::random_smooth(2000, dim, 0);
    let limits = Limits::new(&[1.0], &[2.0], Norm::Axis, dim).unwrap();
    let opts = OnlineOptions {
        plan: PlanOptions::default(),
        horizon: default_horizon(&limits, 0.005),
        lead: 0.05,
        keep_history: false,
    };
    // A fresh planner with these options and `method`.
    let planner_with = |method: Method| {
        let plan = PlanOptions {
            method,
            ..Default::default()
        };
        let o = OnlineOptions {
            plan,
            ..opts.clone()
        };
        OnlinePlanner::new(dim, &[1.0], &[2.0], Norm::Axis, o).unwrap()
    };
    let mut group = c.benchmark_group("online");
    // Always the true next point onto a copy of the warmed planner; the default method (the
    // warm-started barrier) and the paper's sweeps. In interior-point mode the 501st point's push
    // commits a batch (the commit front's Newton steps and the shrinks before the commit, about
    // one push in nine on this stream), the 500th's commits nothing (the tail and older blocks'
    // steps: most pushes); see the stream below for the mean over all kinds.
    for (name, method, before) in [
        ("push_one_point_6d", Method::InteriorPoint, 500),
        ("push_no_commit_6d", Method::InteriorPoint, 499),
        ("push_one_point_6d_sweep", Method::Sweep, 500),
    ] {
        let mut warm = planner_with(method);
        for row in pts[..before * dim].chunks(dim) {
            warm.push(row).unwrap();
        }
        let next = &pts[before * dim..(before + 1) * dim];
        group.bench_function(name, |bch| {
            bch.iter_batched_ref(
                || warm.clone(),
                |planner| black_box(planner.push(next).unwrap()),
                criterion::BatchSize::SmallInput,
            )
        });
    }
    // A stream: each iteration pushes the next point of `random_smooth(10000, 6)` into one
    // planner (a fresh one, untimed, when the path is used up), so the time per iteration is
    // the mean over a stream's pushes, with warm caches as in a controller loop.
    let stream = paths::random_smooth(10_000, dim, 0);
    for (name, method) in [
        ("push_stream_6d", Method::InteriorPoint),
        ("push_stream_6d_sweep", Method::Sweep),
    ] {
        let fresh = || planner_with(method);
        let mut planner = fresh();
        let mut next = 0;
        group.bench_function(name, |bch| {
            bch.iter_custom(|iters| {
                let mut total = std::time::Duration::ZERO;
                for _ in 0..iters {
                    if next == 10_000 {
                        planner = fresh();
                        next = 0;
                    }
                    let row = &stream[next * dim..(next + 1) * dim];
                    let t = std::time::Instant::now();
                    black_box(planner.push(row).unwrap());
                    total += t.elapsed();
                    next += 1;
                }
                total
            })
        });
    }
    // Sampler: a finished 6-D stream with its history, sampled at a 1 ms cycle.
    let mut done = OnlinePlanner::new(
        dim,
        &[1.0],
        &[2.0],
        Norm::Axis,
        OnlineOptions {
            keep_history: true,
            ..opts
        },
    )
    .unwrap();
    for row in pts[..1000 * dim].chunks(dim) {
        done.push(row).unwrap();
    }
    done.finish().unwrap();
    let end = done.committed_until();
    let mut out = vec![0.0; 3 * dim];
    let mut t = 0.0;
    group.bench_function("sample_6d", |bch| {
        bch.iter(|| {
            t += 1e-3;
            if t > end {
                t = 0.0;
            }
            done.sample_into(black_box(t), &mut out).unwrap();
            black_box(out[0])
        })
    });
    group.finish();
}

criterion_group! {
    name = benches;
    // Short windows so the whole bench takes about a minute; a noisy shared machine gets a wider
    // noise threshold. Command-line options (`--quick`, `--measurement-time`, ...) override these.
    config = Criterion::default()
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(3))
        .noise_threshold(0.05);
    targets = bench_plan, bench_plan_one_sweep, bench_bspline, bench_online
}
criterion_main!(benches);
