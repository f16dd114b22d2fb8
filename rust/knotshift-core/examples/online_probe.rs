//! Probe: per-push latency of the online planner on a dense 6-D stream (slowest pushes).
use knotshift_core::lookahead::{default_horizon, OnlineOptions, OnlinePlanner};
use knotshift_core::{paths, Limits, Norm, PlanOptions};
use std::time::Instant;
fn main() {
    let dim = 6;
    let n: usize = std::env::var("N")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(2000);
    let pts = paths::random_smooth(n, dim, 0);
    let limits = Limits::new(&[1.0], &[2.0], Norm::Axis, dim).unwrap();
    let opts = OnlineOptions {
        plan: PlanOptions::default(),
        horizon: default_horizon(&limits, 0.005),
        lead: 0.05,
        keep_history: false,
    };
    let mut on = OnlinePlanner::new(dim, &[1.0], &[2.0], Norm::Axis, opts).unwrap();
    let slow: f64 = std::env::var("SLOW")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(500.0);
    let mut times = Vec::new();
    for (i, row) in pts.chunks(dim).enumerate() {
        let before = on.stats();
        let t = Instant::now();
        let segs = on.push(row).unwrap();
        let dt = t.elapsed().as_secs_f64() * 1e6;
        times.push(dt);
        if dt > slow {
            let after = on.stats();
            println!(
                "push {i}: {dt:.0} us, {} segments, {} sweeps, {} Newton steps",
                segs.len(),
                after.sweeps - before.sweeps,
                after.newton_steps - before.newton_steps
            );
        }
    }
    // The streamed motion's end: the last segment `finish` commits.
    let end = on.finish().unwrap().last().map_or(0.0, |sg| sg.t_end);
    println!("streamed duration {end:.4} s");
    times.sort_by(f64::total_cmp);
    let m = times.len();
    println!(
        "median {:.1} us p99 {:.1} us thinned {} points {}",
        times[m / 2],
        times[m * 99 / 100],
        on.stats().thinned,
        on.stats().points
    );
}
