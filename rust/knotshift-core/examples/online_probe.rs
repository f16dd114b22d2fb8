//! Probe: per-push latency of the online planner on a dense 6-D stream (slowest pushes, mean,
//! percentiles, and the median by kind of push: points thinned, committed or not, Newton steps,
//! sweeps).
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
    let mut kinds = std::collections::BTreeMap::new();
    for (i, row) in pts.chunks(dim).enumerate() {
        let before = on.stats();
        let t = Instant::now();
        let segs = on.push(row).unwrap();
        let dt = t.elapsed().as_secs_f64() * 1e6;
        times.push(dt);
        let after = on.stats();
        let key = (
            after.thinned - before.thinned,
            usize::from(!segs.is_empty()),
            after.newton_steps - before.newton_steps,
            after.sweeps - before.sweeps,
        );
        if i > 50 {
            kinds.entry(key).or_insert_with(Vec::new).push(dt);
        }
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
    for (k, v) in kinds.iter_mut() {
        v.sort_by(f64::total_cmp);
        if v.len() > 50 {
            println!(
                "kind (thinned, committed, Newton steps, sweeps) {k:?}: {} pushes, median {:.1} us",
                v.len(),
                v[v.len() / 2]
            );
        }
    }
    let mean = times.iter().sum::<f64>() / times.len() as f64;
    println!("mean {mean:.1} us");
    times.sort_by(f64::total_cmp);
    let m = times.len();
    println!(
        "p10 {:.1} p25 {:.1} p50 {:.1} p75 {:.1} p90 {:.1}",
        times[m / 10],
        times[m / 4],
        times[m / 2],
        times[3 * m / 4],
        times[9 * m / 10]
    );
    println!(
        "median {:.1} us p99 {:.1} us thinned {} points {}",
        times[m / 2],
        times[m * 99 / 100],
        on.stats().thinned,
        on.stats().points
    );
}
