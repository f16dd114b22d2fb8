//! Plans with the exact velocity bound (per axis) on sparse paths: duration, Newton steps and
//! wall time against the polygon bound. `CASE=walk|circle20|rand200`, `REPS`.
use knotshift_core::{paths, plan, Norm, PlanOptions};
use std::time::Instant;

fn walk(n: usize, d: usize, seed: u64) -> Vec<f64> {
    let mut s = seed.wrapping_mul(6364136223846793005).wrapping_add(1);
    let mut x = vec![0.0; d];
    let mut out = Vec::with_capacity(n * d);
    for _ in 0..n {
        for v in x.iter_mut() {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            *v += 2.0 * ((s >> 11) as f64 / (1u64 << 53) as f64) - 1.0;
        }
        out.extend_from_slice(&x);
    }
    out
}

fn main() {
    let case = std::env::var("CASE").unwrap_or_else(|_| "circle20".into());
    let reps: usize = std::env::var("REPS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(5);
    let (pts, d, v, a) = match case.as_str() {
        "walk" => (walk(100, 3, 3), 3, 1.0, 20.0),
        "rand200" => (paths::random_smooth(200, 6, 0), 6, 1.0, 2.0),
        _ => (paths::circle(20, 1.0), 2, 1.0, 20.0),
    };
    for exact in [false, true] {
        let o = PlanOptions {
            exact_velocity: exact,
            ..Default::default()
        };
        let t = Instant::now();
        let mut p = None;
        for _ in 0..reps {
            p = Some(plan(&pts, d, &[v], &[a], Norm::Axis, &o).unwrap());
        }
        let p = p.unwrap();
        println!(
            "{case} exact={exact}: T {:.6} newton {} evals {} {:.3} ms",
            p.stats.duration,
            p.stats.newton_steps,
            p.stats.constraint_evaluations,
            t.elapsed().as_secs_f64() * 1e3 / reps as f64
        );
    }
}
