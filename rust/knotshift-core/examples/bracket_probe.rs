//! Constraint evaluations of one sweep fixpoint with bisection against regula falsi (Illinois).
use knotshift_core::shift::Bracket;
use knotshift_core::{paths, plan, Method, Norm, PlanOptions};
fn main() {
    for (name, pts, d, v, a) in [
        ("triangle", paths::triangle(30), 2, 0.5, 2.0),
        ("circle", paths::circle(60, 1.0), 2, 1.0, 2.0),
        ("zigzag", paths::zigzag(400, 4, 1.0, 0.2), 2, 1.0, 2.0),
        ("random 6-D", paths::random_smooth(200, 6, 0), 6, 1.0, 2.0),
        ("cam 2000", paths::cam_like(2000), 2, 100.0, 1000.0),
    ] {
        let mut row = vec![];
        for b in [Bracket::Bisection, Bracket::Illinois] {
            let o = PlanOptions {
                method: Method::Sweep,
                bracket: b,
                max_sweeps: 1,
                remove_knots: false,
                eps: std::env::var("EPS")
                    .ok()
                    .and_then(|v| v.parse().ok())
                    .unwrap_or(1e-6),
                ..Default::default()
            };
            let p = plan(&pts, d, &[v], &[a], Norm::Axis, &o).unwrap();
            row.push(format!(
                "{b:?}: T={:.4} evals={}",
                p.stats.duration, p.stats.constraint_evaluations
            ));
        }
        println!("{name:11} {}", row.join(" | "));
    }
}
