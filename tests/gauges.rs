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
    let sample = sim.gauge_samples().0;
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
    // Measured: 0.01 % each (the 4 decimals printed round it).
    assert!(
        depth_error < 3e-4 && u_error < 3e-4,
        "{depth_error:e}, {u_error:e}"
    );
    assert_eq!(sample.vy[0], 0.0);
}

/// A line gauge across the lake at rest over the emerged bump, recorded and read back
/// from the log: the surface is level where the line is wet and is the bed (the parabola
/// 0.2 - 0.05 (x - 10)^2) on the dry crest, 8.59 < x < 11.41.
#[test]
fn line_gauge_reads_a_level_lake_and_the_dry_crest_from_the_log() {
    let mut scene = common::with(
        common::scene("lake_at_rest_emerged_bump.ron"),
        Some(0.05),
        Some(1.0),
    );
    scene.outputs.lines = vec![swesph_engine::scene::LineGauge {
        name: "thalweg".into(),
        from: glam::DVec2::new(0.0, 0.0),
        to: glam::DVec2::new(25.0, 0.0),
        points: 101,
    }];
    let out = std::env::temp_dir().join(format!("swesph-line-gauge-{}", std::process::id()));
    let options = swesph::run::RunOptions {
        out: out.clone(),
        force: true,
        ..Default::default()
    };
    swesph::run::run_scene(scene, "", &options).unwrap_or_else(|e| panic!("{e:#}"));
    let log = swesph_engine::record::RunLog::read(&out.join("run.mcap")).unwrap();
    assert_eq!(log.line_names, ["thalweg"]);
    let last = log.lines.last().expect("line samples");
    assert_eq!((last.time, last.x.len()), (1.0, 101));
    let (mut wet, mut dry) = (0.0_f64, 0.0_f64);
    let mut dry_points = 0;
    for i in 0..last.x.len() {
        if last.depth[i] > 0.0 {
            wet = wet.max((last.surface[i] - 0.1).abs());
        } else {
            let bed = 0.2 - 0.05 * (last.x[i] - 10.0).powi(2);
            assert!(bed > 0.1, "dry at x = {} m, off the crest", last.x[i]);
            dry = dry.max((last.surface[i] - bed).abs());
            dry_points += 1;
        }
    }
    println!(
        "line gauge at t = 1 s, dx = 0.05 m: wet surface within {:.2} mm of the level, \
         {dry_points} dry points on the bed to {:.1e} m",
        wet * 1e3,
        dry
    );
    assert!(wet < 2e-3, "{wet}");
    assert!(
        (7..=11).contains(&dry_points) && dry < 1e-9,
        "{dry_points} dry, {dry}"
    );
    let csv = swesph::export::lines_csv(&log);
    assert_eq!(csv.lines().count(), 1 + 101 * log.lines.len());
    std::fs::remove_dir_all(&out).unwrap();
}
