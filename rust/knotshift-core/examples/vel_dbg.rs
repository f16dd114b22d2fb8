use knotshift_core::verify::verify;
use knotshift_core::{paths, plan, Limits, Method, Norm, PlanOptions};
fn main() {
    let pts = paths::random_smooth(15, 3, 4);
    for ex in [false, true] {
        for m in [Method::Sweep, Method::InteriorPoint] {
            let o = PlanOptions {
                method: m,
                exact_velocity: ex,
                ..Default::default()
            };
            let p = plan(&pts, 3, &[0.3], &[10.0], Norm::Axis, &o).unwrap();
            let l = Limits::new(&[0.3], &[10.0], Norm::Axis, 3).unwrap();
            let r = verify(&p.spline, &l, None);
            println!(
                "exact={ex} {m:?} {:?} vr={} ar={}",
                p.stats, r.velocity_ratio, r.acceleration_ratio
            );
        }
    }
}
