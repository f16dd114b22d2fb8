//! What the exact velocity bound gains over the control polygon, on paths where velocity binds
//! (without knot removal, which changes the curve).
use knotshift_core::{paths, plan, Method, Norm, PlanOptions};
fn main() {
    for (name, pts, d, v, a) in [
        (
            "circle(12) v=0.5 a=20",
            paths::circle(12, 1.0),
            2,
            0.5,
            20.0,
        ),
        (
            "random(15, 3-D) v=0.3",
            paths::random_smooth(15, 3, 4),
            3,
            0.3,
            10.0,
        ),
        ("circle v=0.5 a=20", paths::circle(60, 1.0), 2, 0.5, 20.0),
        (
            "zigzag v=0.5 a=20",
            paths::zigzag(400, 4, 1.0, 0.2),
            2,
            0.5,
            20.0,
        ),
        (
            "random 6-D v=0.3 a=10",
            paths::random_smooth(200, 6, 0),
            6,
            0.3,
            10.0,
        ),
        ("triangle v=0.5 a=2", paths::triangle(30), 2, 0.5, 2.0),
        ("cam v=100 a=1000", paths::cam_like(2000), 2, 100.0, 1000.0),
    ] {
        let mut row = vec![];
        for m in [Method::Sweep, Method::InteriorPoint] {
            let mut ts = vec![];
            for ex in [false, true] {
                let o = PlanOptions {
                    method: m,
                    exact_velocity: ex,
                    remove_knots: false,
                    ..Default::default()
                };
                ts.push(
                    plan(&pts, d, &[v], &[a], Norm::Axis, &o)
                        .unwrap()
                        .stats
                        .duration,
                );
            }
            row.push(format!(
                "{:?}: polygon {:.4} exact {:.4} ({:+.2}%)",
                m,
                ts[0],
                ts[1],
                100.0 * (ts[1] / ts[0] - 1.0)
            ));
        }
        println!("{name:24} {}", row.join(" | "));
    }
}
