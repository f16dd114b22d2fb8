use knotshift_core::{paths, plan, Method, Norm, PlanOptions};
use std::time::Instant;
fn med(mut v: Vec<f64>) -> f64 {
    v.sort_by(|a, b| a.partial_cmp(b).unwrap());
    v[v.len() / 2]
}
fn main() {
    for (name, pts, d) in [
        ("rand1000", paths::random_smooth(1000, 6, 1), 6),
        ("circle1000", paths::circle(1000, 1.0), 2),
        ("rand200", paths::random_smooth(200, 6, 0), 6),
    ] {
        let mut res = vec![];
        for m in [Method::Sweep, Method::InteriorPoint] {
            let o = PlanOptions {
                method: m,
                ..Default::default()
            };
            let mut ts = vec![];
            let mut st = None;
            for _ in 0..21 {
                let t = Instant::now();
                let p = plan(&pts, d, &[1.0], &[2.0], Norm::Axis, &o).unwrap();
                ts.push(t.elapsed().as_secs_f64());
                st = Some(p.stats);
            }
            let st = st.unwrap();
            res.push(format!(
                "{:?}: {:.3} ms T={:.5} newton={}",
                m,
                med(ts) * 1e3,
                st.duration,
                st.newton_steps
            ));
        }
        println!("{name}: {}", res.join(" | "));
    }
}
