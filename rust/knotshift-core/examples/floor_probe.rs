//! Probe: how much the paper's sweep with knot removal depends on where it starts, on a path at
//! the `eta` floor. Sweeps cam_like(M) (vmax 100, amax 1000, eta 0.005) from its uniform stretch
//! times f and prints the duration and the knots removed: the offline reference that the online
//! planner's floor streams are compared with (env `M`, default 50000).
use knotshift_core::plan::{initial_intervals, sweep_to_fixpoint, tripled_control_points};
use knotshift_core::shift::KnotState;
use knotshift_core::{paths, Limits, Norm, PlanOptions};

fn main() {
    let m: usize = std::env::var("M")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(50_000);
    let pts = paths::cam_like(m);
    let limits = Limits::new(&[100.0], &[1000.0], Norm::Axis, 2).unwrap();
    let opts = PlanOptions::default();
    let (x, origin) = tripled_control_points(&pts, 2);
    let h0 = initial_intervals(&x, 2, &limits, opts.eta).unwrap();
    println!("cam_like({m}): uniform stretch {:.4} eta", h0[3] / opts.eta);
    for f in [1.0, 1.02, 1.05, 1.1, 1.2, 1.3, 1.5, 2.0] {
        let h: Vec<f64> = h0.iter().map(|v| v * f).collect();
        let mut st = KnotState::new(x.clone(), h, 2, origin.clone());
        let mut evals = 0;
        let out = sweep_to_fixpoint(&mut st, 3, 3, &limits, &opts, None, &mut evals);
        println!(
            "  start x {f:.2}: T {:8.3} s, {} knots removed, {} sweeps",
            st.duration(),
            out.removed,
            out.sweeps
        );
    }
}
