use knotshift_core::{paths, plan, Norm, PlanOptions};
fn main() {
    let pts = paths::random_smooth(300, 6, 0);
    let o = PlanOptions {
        jmax: Some(vec![5.0]),
        ..Default::default()
    };
    let t = std::time::Instant::now();
    for _ in 0..20 {
        std::hint::black_box(plan(&pts, 6, &[1.0], &[2.0], Norm::Axis, &o).unwrap());
    }
    println!("{:.2} ms", t.elapsed().as_secs_f64() * 1e3 / 20.0);
}
