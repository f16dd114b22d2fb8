//! Probe: offline interior-point planning time and Newton steps at 1,000 points, with and
//! without a jerk bound (medians of repeated runs), for profiling.
use knotshift_core::{paths, plan, Method, Norm, PlanOptions};
use std::time::Instant;
fn main() {
    let reps: usize = std::env::var("REPS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(15);
    let only = std::env::var("ONLY").ok();
    for (name, pts, d) in [
        ("circle60", paths::circle(60, 1.0), 2),
        ("rand200", paths::random_smooth(200, 6, 0), 6),
        ("circle1k", paths::circle(1000, 1.0), 2),
        ("rand1k", paths::random_smooth(1000, 6, 0), 6),
    ] {
        for jm in [None, Some(8.0)] {
            if only
                .as_deref()
                .is_some_and(|o| o != format!("{name}{}", jm.map_or("", |_| "j")))
            {
                continue;
            }
            let o = PlanOptions {
                method: Method::InteriorPoint,
                jmax: jm.map(|j| vec![j]),
                ..Default::default()
            };
            let mut times = vec![];
            let mut last = None;
            for _ in 0..reps {
                let t = Instant::now();
                let p = plan(&pts, d, &[1.0], &[2.0], Norm::Axis, &o).unwrap();
                times.push(t.elapsed().as_secs_f64() * 1e3);
                last = Some(p);
            }
            times.sort_by(f64::total_cmp);
            let p = last.unwrap();
            println!(
                "{name} jmax={jm:?}: T={:.5} median {:.2} ms, newton {}, sweeps {}, evals {}",
                p.stats.duration,
                times[reps / 2],
                p.stats.newton_steps,
                p.stats.sweeps,
                p.stats.constraint_evaluations
            );
        }
    }
}
