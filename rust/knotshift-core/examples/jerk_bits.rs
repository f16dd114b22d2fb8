//! Probe: the interior-point plans of seven paths (2-6 axes, 30-1,000 points), without and
//! with a jerk bound, printed as the bits of each duration and the Newton step count, to diff
//! two builds for bit-identical results (`cargo run --release -p knotshift-core --example
//! jerk_bits > a.txt` on each, then `diff`).
use knotshift_core::{paths, plan, Method, Norm, PlanOptions};
fn main() {
    for (name, pts, d, v) in [
        ("circle60", paths::circle(60, 1.0), 2, 1.0),
        ("circle1k", paths::circle(1000, 1.0), 2, 1.0),
        ("rand200", paths::random_smooth(200, 6, 0), 6, 1.0),
        ("rand1k", paths::random_smooth(1000, 6, 0), 6, 1.0),
        ("rand300x5", paths::random_smooth(300, 5, 3), 5, 1.0),
        ("rand300x3", paths::random_smooth(300, 3, 4), 3, 1.0),
        ("tri", paths::triangle(30), 2, 0.5),
    ] {
        for jm in [None, Some(8.0 / v)] {
            let o = PlanOptions {
                method: Method::InteriorPoint,
                jmax: jm.map(|j| vec![j]),
                ..Default::default()
            };
            let p = plan(&pts, d, &[v], &[2.0], Norm::Axis, &o).unwrap();
            println!(
                "{name} {jm:?} {:?} {}",
                p.stats.duration.to_bits(),
                p.stats.newton_steps
            );
        }
    }
}
