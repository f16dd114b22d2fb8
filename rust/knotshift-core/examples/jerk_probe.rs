use knotshift_core::{paths, plan, Method, Norm, PlanOptions};
fn main() {
    for (name, pts, d, v, a, j) in [
        ("circle", paths::circle(60, 1.0), 2, 1.0, 2.0, 5.0),
        ("rand200", paths::random_smooth(200, 6, 0), 6, 1.0, 2.0, 5.0),
        ("triangle", paths::triangle(30), 2, 0.5, 2.0, 5.0),
    ] {
        for jm in [None, Some(j)] {
            let mut out = vec![];
            for m in [Method::Sweep, Method::InteriorPoint] {
                let o = PlanOptions {
                    method: m,
                    jmax: jm.map(|j| vec![j]),
                    ..Default::default()
                };
                let t = std::time::Instant::now();
                let p = plan(&pts, d, &[v], &[a], Norm::Axis, &o).unwrap();
                out.push(format!(
                    "{:?} T={:.4} ({:.2} ms, newton {})",
                    m,
                    p.stats.duration,
                    t.elapsed().as_secs_f64() * 1e3,
                    p.stats.newton_steps
                ));
            }
            println!("{name} jmax={jm:?}: {}", out.join(" | "));
        }
    }
}
