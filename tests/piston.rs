//! A moving wall: a piston started at constant speed U into still water of depth h0
//! (scenes/piston_bore_1d.ron) pushes a bore ahead of it. Behind the bore the water
//! moves with the piston at depth h1, and the bore runs at S, as the shallow-water shock
//! relations give. A weak and a strong piston, every step checked for particles inside
//! a wall.

mod common;

use glam::DVec2;
use swesph::validation::piston;
use swesph_engine::scene::Path;

#[test]
fn a_piston_makes_the_bore_of_the_shock_relations() {
    for (u, t_end) in [(0.5, 3.0), (1.5, 2.5)] {
        let mut scene = common::scene("piston_bore_1d.ron");
        scene.moving_walls[0].path = Path(vec![
            (0.0, DVec2::ZERO),
            (t_end, DVec2::new(u * t_end, 0.0)),
        ]);
        scene.end_time = t_end;
        let r = piston(scene, 0.02).unwrap();
        let (h1, h1_exact) = (r.figure("h1").unwrap(), r.figure("exact h1").unwrap());
        let speed_error = r.figure("bore speed error").unwrap();
        let height_error = r.figure("bore height error").unwrap();
        println!(
            "piston U = {u} m/s, t = {t_end} s, dx = 0.02 m: h1 = {h1:.6} m (exact {h1_exact:.6}), \
             height above h0 off by {:+.2e}, bore speed {:.4} m/s ({:+.3} %), {} steps",
            height_error,
            r.figure("bore speed").unwrap(),
            100.0 * speed_error,
            r.steps
        );
        // The error is |h1 - h1*| / (h1* - h0): relative to the bore's height.
        assert!((r.error - height_error.abs()).abs() < 1e-12);
        // Measured: 1.4e-6 (U = 0.5 m/s) and 2e-5 (1.5 m/s).
        assert!(r.error < 5e-5, "bore height off by {:.2e}", r.error);
        // Measured: -0.032 % and -0.135 %.
        assert!(
            speed_error.abs() < 4e-3,
            "bore speed off by {:.2} %",
            100.0 * speed_error
        );
        assert_eq!(r.figure("particles inside a wall"), Some(0.0));
        assert!(r.mass_change < 1e-12);
    }
}
