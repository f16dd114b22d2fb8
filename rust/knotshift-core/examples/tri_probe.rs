//! Plans the triangle (Fig. 2) with the default interior-point method `REPS` times: the mean
//! duration and wall time per plan (a small path, for profiles of fixed costs).
use knotshift_core::{paths, plan, Norm, PlanOptions};
fn main() {
    let pts = paths::triangle(30);
    let o = PlanOptions::default();
    let reps: usize = std::env::var("REPS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(100);
    let t = std::time::Instant::now();
    let mut d = 0.0;
    for _ in 0..reps {
        d += plan(&pts, 2, &[0.5], &[2.0], Norm::Axis, &o)
            .unwrap()
            .stats
            .duration;
    }
    println!(
        "{} {:.1} us",
        d / reps as f64,
        t.elapsed().as_secs_f64() * 1e6 / reps as f64
    );
}
