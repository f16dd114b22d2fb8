use knotshift_core::{paths, plan, Norm, PlanOptions};
fn main() {
    for m in [10_000usize, 100_000, 1_000_000] {
        let pts = paths::cam_like(m);
        let t = std::time::Instant::now();
        let p = plan(
            &pts,
            2,
            &[100.0],
            &[1000.0],
            Norm::Axis,
            &PlanOptions::default(),
        )
        .unwrap();
        println!(
            "cam {m}: {:.1} ms T={:.3} newton={} converged={}",
            t.elapsed().as_secs_f64() * 1e3,
            p.stats.duration,
            p.stats.newton_steps,
            p.stats.converged
        );
    }
}
