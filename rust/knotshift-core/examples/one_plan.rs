//! Probe: `REPS` interior-point plans of one path (`CASE` = circle (1,000 points), rand
//! (random_smooth(1000, 6, 0)), tri (the Fig. 2 triangle, `M` points, default 30), circle60, tri4 (the triangle's 4 corners), line3 (3 points), rand200; `JM=1` adds the jerk bound
//! J = 8 / V of benches/compare.py), for callgrind's instruction counts and interleaved A/B
//! timings of two builds (`cargo run --release --example one_plan`).
use knotshift_core::{paths, plan, Method, Norm, PlanOptions};
fn main() {
    let case = std::env::var("CASE").unwrap_or("circle".into());
    let (pts, d) = match case.as_str() {
        "circle" => (paths::circle(1000, 1.0), 2),
        "rand" => (paths::random_smooth(1000, 6, 0), 6),
        "tri" => (
            paths::triangle(std::env::var("M").map_or(30, |m| m.parse().unwrap())),
            2,
        ),
        "circle60" => (paths::circle(60, 1.0), 2),
        "tri4" => (paths::triangle(4), 2),
        "line3" => (paths::triangle(5)[..6].to_vec(), 2),
        "rand200" => (paths::random_smooth(200, 6, 0), 6),
        _ => panic!(),
    };
    let v = if case.starts_with("tri") { 0.5 } else { 1.0 };
    let jm = std::env::var("JM").ok().map(|_| vec![8.0 / v]);
    let o = PlanOptions {
        method: Method::InteriorPoint,
        jmax: jm,
        ..Default::default()
    };
    let reps: usize = std::env::var("REPS")
        .map(|s| s.parse().unwrap())
        .unwrap_or(1);
    for _ in 0..reps {
        let p = plan(&pts, d, &[v], &[2.0], Norm::Axis, &o).unwrap();
        std::hint::black_box(&p);
    }
}
