//! Fuzz the online planner: bytes become a stream of pushes and clock advances.
#![no_main]

use knotshift_core::lookahead::{OnlineOptions, OnlinePlanner};
use knotshift_core::verify::verify;
use knotshift_core::{Limits, Method, Norm, PlanOptions};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if data.len() < 3 {
        return;
    }
    let dim = 1 + (data[0] % 3) as usize;
    let horizon = [0.05, 0.5, 2.0, 20.0][(data[1] % 4) as usize];
    let method = if (data[1] / 4) % 2 == 0 {
        Method::InteriorPoint
    } else {
        Method::Sweep
    };
    let opts = OnlineOptions {
        plan: PlanOptions {
            method,
            ..Default::default()
        },
        horizon,
        lead: 0.05,
        keep_history: true,
    };
    let Ok(mut on) = OnlinePlanner::new(dim, &[1.0], &[2.0], Norm::Axis, opts) else {
        return;
    };
    let mut clock = 0.0;
    for chunk in data[2..].chunks(1 + dim) {
        if chunk.len() < 1 + dim {
            break;
        }
        if chunk[0] % 5 == 0 {
            clock += (chunk[1] as f64) / 64.0;
            on.advance(clock).unwrap();
            continue;
        }
        let pt: Vec<f64> = chunk[1..]
            .iter()
            .map(|b| (*b as f64 - 128.0) / 32.0)
            .collect();
        on.push(&pt).unwrap();
        if let Some(p) = on.provisional().unwrap() {
            let limits = Limits::new(&[1.0], &[2.0], Norm::Axis, dim).unwrap();
            let r = verify(&p, &limits, None);
            assert!(
                r.ok,
                "provisional motion fails verification: {:?}",
                r.problems
            );
        }
    }
    if on.provisional().unwrap().is_some() {
        on.finish().unwrap();
    }
});
