//! Point gauges read depth and velocity: at the dam site of Ritter's dam break both are
//! constant for t > 0, d = 4/9 d0 and u = 2/3 sqrt(g d0).

mod common;

use swesph_engine::scene::Gauge;

#[test]
fn gauge_at_the_dam_site_reads_ritters_critical_state() {
    let mut scene = common::with(
        common::scene("dam_break_dry_1d.ron"),
        Some(0.005),
        Some(3.0),
    );
    scene.outputs.gauges = vec![Gauge {
        name: "dam".into(),
        position: glam::DVec2::new(5.0, 0.0),
    }];
    let (mut sim, _) = common::run_to_end(scene);
    let sample = sim.gauge_sample();
    let (d0, g): (f64, f64) = (0.005, 9.81);
    let (depth, u) = (4.0 / 9.0 * d0, 2.0 / 3.0 * (g * d0).sqrt());
    let (depth_error, u_error) = (
        (sample.depth[0] - depth).abs() / depth,
        (sample.vx[0] - u).abs() / u,
    );
    println!(
        "gauge at the dam site, t = 3 s: depth {:.6} m (exact {depth:.6}, {:.2} % off), u {:.5} m/s (exact {u:.5}, {:.2} % off), v {:.1e} m/s",
        sample.depth[0],
        depth_error * 100.0,
        sample.vx[0],
        u_error * 100.0,
        sample.vy[0]
    );
    assert!(depth_error < 0.01 && u_error < 0.01);
    assert_eq!(sample.vy[0], 0.0);
}
