use knotshift_core::{paths, plan, Method, Norm, PlanOptions};
use std::time::Instant;
fn main() {
    let pts = paths::random_smooth(1000, 6, 1);
    let o = PlanOptions {
        method: Method::InteriorPoint,
        ..Default::default()
    };
    let mut ts = vec![];
    for _ in 0..30 {
        let t = Instant::now();
        let p = plan(&pts, 6, &[1.0], &[2.0], Norm::Axis, &o).unwrap();
        ts.push(t.elapsed().as_secs_f64());
        std::hint::black_box(p);
    }
    ts.sort_by(|a, b| a.partial_cmp(b).unwrap());
    println!("median {:.2} ms", ts[15] * 1e3);
}
