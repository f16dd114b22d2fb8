//! Probe: a dense CAM stream at the floor, online against offline (`M`, `TAKE`).
use knotshift_core::lookahead::{default_horizon, OnlineOptions, OnlinePlanner};
use knotshift_core::{paths, plan, Limits, Norm, PlanOptions};
fn main() {
    let m: usize = std::env::var("M")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(100_000);
    let take: usize = std::env::var("TAKE")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(5000);
    let pts = &paths::cam_like(m)[..2 * take];
    let limits = Limits::new(&[100.0], &[1000.0], Norm::Axis, 2).unwrap();
    let off = plan(
        pts,
        2,
        &[100.0],
        &[1000.0],
        Norm::Axis,
        &PlanOptions::default(),
    )
    .unwrap();
    let o = OnlineOptions {
        plan: PlanOptions::default(),
        horizon: default_horizon(&limits, 0.005),
        lead: 0.05,
        keep_history: false,
    };
    let mut on = OnlinePlanner::new(2, &[100.0], &[1000.0], Norm::Axis, o).unwrap();
    let mut end = 0.0;
    for row in pts.chunks(2) {
        for s in on.push(row).unwrap() {
            end = s.t_end;
        }
    }
    for s in on.finish().unwrap() {
        end = s.t_end;
    }
    println!(
        "offline {:.4} online {:.4} ratio {:.4} thinned {}",
        off.stats.duration,
        end,
        end / off.stats.duration,
        on.stats().thinned
    );
}
