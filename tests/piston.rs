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
            "piston U = {u} m/s, t = {t_end} s, dx = 0.02 m: h1 = {h1:.5} m (exact {h1_exact:.5}), \
             height above h0 off by {:+.3} %, bore speed {:.4} m/s ({:+.3} %), {} steps",
            100.0 * height_error,
            r.figure("bore speed").unwrap(),
            100.0 * speed_error,
            r.steps
        );
        assert!(
            r.error < 0.05,
            "bore height off by {:.2} %",
            100.0 * r.error
        );
        assert!(
            speed_error.abs() < 0.05,
            "bore speed off by {:.2} %",
            100.0 * speed_error
        );
        assert_eq!(r.figure("particles inside a wall"), Some(0.0));
        assert!(r.mass_change < 1e-12);
    }
}
