//! Fuzz the offline planner: any bytes become points, bounds and options (NaN, inf, huge,
//! tiny and repeated values included). It must return a typed error or a motion that passes
//! `verify`; it must never panic or hang.
#![no_main]

use knotshift_core::verify::verify;
use knotshift_core::{plan, Limits, Method, Norm, PlanOptions};
use libfuzzer_sys::fuzz_target;

fn f64s(data: &[u8]) -> impl Iterator<Item = f64> + '_ {
    data.chunks_exact(8)
        .map(|c| f64::from_le_bytes(c.try_into().unwrap()))
}

fuzz_target!(|data: &[u8]| {
    if data.len() < 4 {
        return;
    }
    let dim = 1 + (data[0] % 4) as usize;
    let norm = if data[1] & 1 == 0 {
        Norm::Axis
    } else {
        Norm::Euclidean
    };
    let remove = data[1] & 2 == 0;
    let with_tol = data[1] & 4 != 0;
    let eta = [5e-3, 1e-4, 0.1, 1e-9][(data[2] % 4) as usize];
    // Bits 3-5: the method, a jerk bound, the exact velocity bound.
    let method = if data[1] & 8 == 0 {
        Method::InteriorPoint
    } else {
        Method::Sweep
    };
    let with_jerk = data[1] & 16 != 0;
    let exact_velocity = data[1] & 32 != 0;
    let mut vals = f64s(&data[3..]);
    let nb = if norm == Norm::Axis { dim } else { 1 };
    let vmax: Vec<f64> = (0..nb).map(|_| vals.next().unwrap_or(1.0)).collect();
    let amax: Vec<f64> = (0..nb).map(|_| vals.next().unwrap_or(2.0)).collect();
    let jmax: Option<Vec<f64>> = if with_jerk {
        Some((0..nb).map(|_| vals.next().unwrap_or(5.0)).collect())
    } else {
        None
    };
    let tolerance = if with_tol {
        Some(vals.next().unwrap_or(1e-3).abs())
    } else {
        None
    };
    let rest: Vec<f64> = vals.take(400).collect();
    let m = rest.len() / dim;
    let pts = &rest[..m * dim];
    let opts = PlanOptions {
        eta,
        remove_knots: remove,
        tolerance,
        max_sweeps: 50,
        method,
        jmax: jmax.clone(),
        exact_velocity,
        ..Default::default()
    };
    if let Ok(p) = plan(pts, dim, &vmax, &amax, norm, &opts) {
        let limits = Limits::with_jerk(&vmax, &amax, jmax.as_deref(), norm, dim).unwrap();
        let report = verify(&p.spline, &limits, Some(eta));
        assert!(
            report.ok,
            "planned motion fails verification: {:?}",
            report.problems
        );
    }
});
