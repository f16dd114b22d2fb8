//! Probe: the interior-point method's durations, median planning times and Newton steps on
//! benches/compare.py's paths (with the same bounds; `JM=1` adds its jerk bound J = 2 A^2 / V,
//! `ONLY=name` picks paths, `REPS` repeats). `cargo run --release --example bench_paths_probe`.
use knotshift_core::{paths, plan, Method, Norm, PlanOptions};
use std::time::Instant;
fn main() {
    let reps: usize = std::env::var("REPS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(9);
    let cases: Vec<(&str, Vec<f64>, usize, f64)> = vec![
        ("triangle", paths::triangle(30), 2, 0.5),
        ("circle60", paths::circle(60, 1.0), 2, 1.0),
        ("fig8", paths::figure_eight(120, 1.0), 2, 1.0),
        ("zigzag", paths::zigzag(400, 4, 1.0, 0.2), 2, 1.0),
        ("rand200s0", paths::random_smooth(200, 6, 0), 6, 1.0),
        ("rand200s1", paths::random_smooth(200, 6, 1), 6, 1.0),
        ("rand200s2", paths::random_smooth(200, 6, 2), 6, 1.0),
        ("circle1k", paths::circle(1000, 1.0), 2, 1.0),
        ("rand1k", paths::random_smooth(1000, 6, 0), 6, 1.0),
    ];
    let only = std::env::var("ONLY").ok();
    let mut tot = 0.0;
    for (name, pts, d, v) in &cases {
        if only.as_deref().is_some_and(|o| !name.contains(o)) {
            continue;
        }
        for jm in std::env::var("JM")
            .map(|_| vec![Some(2.0 * 4.0 / v)])
            .unwrap_or(vec![None])
        {
            let o = PlanOptions {
                method: Method::InteriorPoint,
                jmax: jm.map(|j| vec![j]),
                ..Default::default()
            };
            let mut times = vec![];
            let mut last = None;
            for _ in 0..reps {
                let t = Instant::now();
                let p = plan(pts, *d, &[*v], &[2.0], Norm::Axis, &o).unwrap();
                times.push(t.elapsed().as_secs_f64() * 1e3);
                last = Some(p);
            }
            times.sort_by(f64::total_cmp);
            let p = last.unwrap();
            tot += times[reps / 2];
            println!(
                "{name:10} j={:5} T={:.9} {:8.3} ms newton {}",
                jm.is_some(),
                p.stats.duration,
                times[reps / 2],
                p.stats.newton_steps
            );
        }
    }
    println!("total {tot:.3} ms");
}
