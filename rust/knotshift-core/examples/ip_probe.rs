use knotshift_core::{paths, plan, Method, Norm, PlanOptions};
use std::time::Instant;
fn main() {
    let all: Vec<(&str, Vec<f64>, usize, f64, f64)> = vec![
        ("triangle", paths::triangle(30), 2, 0.5, 2.0),
        ("circle", paths::circle(60, 1.0), 2, 1.0, 2.0),
        ("fig8", paths::figure_eight(120, 1.0), 2, 1.0, 2.0),
        ("zigzag", paths::zigzag(400, 4, 1.0, 0.2), 2, 1.0, 2.0),
        ("rand0", paths::random_smooth(200, 6, 0), 6, 1.0, 2.0),
        ("rand1000", paths::random_smooth(1000, 6, 1), 6, 1.0, 2.0),
        ("cam", paths::cam_like(10000), 2, 100.0, 1000.0),
    ];
    let only = std::env::var("CASE").ok();
    for (name, pts, d, v, a) in all
        .into_iter()
        .filter(|c| only.as_deref().is_none_or(|o| o == c.0))
    {
        for rk in [true, false] {
            let mut o = PlanOptions {
                remove_knots: rk,
                method: Method::Sweep,
                ..Default::default()
            };
            let t = Instant::now();
            let s = plan(&pts, d, &[v], &[a], Norm::Axis, &o).unwrap();
            let ts = t.elapsed().as_secs_f64();
            o.method = Method::InteriorPoint;
            let t = Instant::now();
            let p = plan(&pts, d, &[v], &[a], Norm::Axis, &o).unwrap();
            let tp = t.elapsed().as_secs_f64();
            println!("{name:9} rk={rk:5} sweep {:.4} ({:.2} ms)  ip {:.4} ({:.2} ms) ratio {:.4} newton {} evals {} init {:.3}",
                s.stats.duration, ts*1e3, p.stats.duration, tp*1e3, p.stats.duration/s.stats.duration, p.stats.newton_steps, p.stats.constraint_evaluations, s.stats.initial_duration);
        }
    }
}
