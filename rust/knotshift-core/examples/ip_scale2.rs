use knotshift_core::{paths, plan, Method, Norm, PlanOptions};
fn main() {
    for m in [10_000usize, 100_000] {
        let pts = paths::cam_like(m);
        for method in [Method::Sweep, Method::InteriorPoint] {
            let o = PlanOptions {
                method,
                ..Default::default()
            };
            let t = std::time::Instant::now();
            let p = plan(&pts, 2, &[100.0], &[1000.0], Norm::Axis, &o).unwrap();
            let n = p.spline.num_control_points() - 3;
            println!(
                "cam {m} {method:?}: {:.1} ms T={:.3} floor={:.3} removed={}",
                t.elapsed().as_secs_f64() * 1e3,
                p.stats.duration,
                n as f64 * 0.005,
                p.stats.knots_removed
            );
        }
    }
}
