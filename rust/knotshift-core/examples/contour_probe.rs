//! Probe: planning time with a contour tolerance on a saved path (`POINTS=file.txt`: one
//! point per line; `V`, `A`, `ETA`, `TOL` from the environment), for profiling.
use knotshift_core::{plan, Method, Norm, PlanOptions};
use std::time::Instant;
fn main() {
    let get = |k: &str, d: f64| {
        std::env::var(k)
            .ok()
            .and_then(|v| v.parse().ok())
            .unwrap_or(d)
    };
    let list = |k: &str, d: f64| -> Vec<f64> {
        std::env::var(k).map_or(vec![d], |v| {
            v.split(',').map(|x| x.parse().unwrap()).collect()
        })
    };
    let text = std::fs::read_to_string(std::env::var("POINTS").expect("POINTS")).unwrap();
    let rows: Vec<Vec<f64>> = text
        .lines()
        .map(|l| l.split_whitespace().map(|v| v.parse().unwrap()).collect())
        .collect();
    let d = rows[0].len();
    let pts: Vec<f64> = rows.concat();
    let method = if std::env::var("SWEEP").is_ok() {
        Method::Sweep
    } else {
        Method::InteriorPoint
    };
    let o = PlanOptions {
        eta: get("ETA", 0.005),
        tolerance: Some(get("TOL", 0.01)),
        method,
        exact_velocity: std::env::var("EV").is_ok(),
        ..Default::default()
    };
    let t = Instant::now();
    let p = plan(&pts, d, &list("V", 1.0), &list("A", 2.0), Norm::Axis, &o).unwrap();
    println!(
        "T={:.6} in {:.3} s, removed {}, evals {}, sweeps {}",
        p.stats.duration,
        t.elapsed().as_secs_f64(),
        p.stats.knots_removed,
        p.stats.constraint_evaluations,
        p.stats.sweeps
    );
}
