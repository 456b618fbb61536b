//! The bed (E6) and its balance: lakes at rest over bumps (SWASHES) must stay at rest, and
//! a raster bed must give the flow of the analytic bed it samples.

mod common;

use swesph::validation::lake_at_rest;
use swesph_engine::scene::{BedShape, Elevation, Extent, build_bed};

fn lake(file: &str, label: &str) {
    let r = lake_at_rest(common::scene(file), 0.025).unwrap();
    let speed = r.figure("max |v|").unwrap();
    let fitted = r.figure("on the fitted bed, deeper than 1 mm").unwrap();
    println!(
        "{label}: dx = {} m, {} particles, {} steps to 50 s: max |v| = {speed:.2e} m/s, max |d + b - level| = {:.2e} m over every column on the analytic bed (at x = {:.3} m), {fitted:.2e} m over those deeper than 1 mm on the fitted bed, mass change {:.1e}",
        r.particle_spacing,
        r.fluid_particles,
        r.steps,
        r.error,
        r.figure("worst surface at x").unwrap(),
        r.mass_change
    );
    // Measured: 2.1e-5 and 2.8e-5 m/s; 1.3e-4 m on the analytic bed, 3.9e-4 m on the
    // fitted one (at h/dx 1.2, 7.5e-4 m).
    assert!(speed <= 8e-5, "{label}: max |v| = {speed} m/s");
    assert!(
        r.error <= 4e-4,
        "{label}: surface off level by {} m",
        r.error
    );
    assert!(fitted <= 5e-4, "{label}: {fitted} m on the fitted bed");
    assert!(r.mass_change < 1e-12);
}

#[test]
fn lake_at_rest_over_an_immersed_bump() {
    lake("lake_at_rest_immersed_bump.ron", "immersed bump");
}

#[test]
fn lake_at_rest_over_an_emerged_bump() {
    lake("lake_at_rest_emerged_bump.ron", "emerged bump");
}

#[test]
fn raster_bed_gives_the_flow_of_the_analytic_bed() {
    let raster = common::with(common::scene("dem_example.ron"), Some(0.04), Some(1.0));
    let built = build_bed(&raster).unwrap().unwrap();
    // The same bed as shapes, on the same bed particles.
    let mut analytic = raster.clone();
    let (min, max) = built.grid.bounds();
    analytic.bed.elevation = Elevation::Shapes(vec![
        BedShape::Plane {
            elevation: 0.1,
            slope: glam::DVec2::new(-0.02, 0.0),
        },
        BedShape::GaussianBump {
            centre: glam::DVec2::new(2.5, 1.0),
            width: 0.25,
            height: 0.15,
        },
    ]);
    analytic.bed.spacing = Some(built.grid.spacing);
    analytic.bed.extent = Some(Extent { min, max });
    analytic.validate().unwrap();
    let twin = build_bed(&analytic).unwrap().unwrap();
    assert_eq!((twin.grid.nx, twin.grid.ny), (built.grid.nx, built.grid.ny));
    // Bed particles beyond the raster (in the margin the kernel support adds round the
    // walls) take its edge values; no fluid particle reaches them.
    let Elevation::Raster { grid: Some(r), .. } = &raster.bed.elevation else {
        panic!("dem_example has a raster bed")
    };
    let on_raster: Vec<usize> = (0..built.grid.len())
        .filter(|&k| r.covers(built.grid.position(k)))
        .collect();
    let bed_gap = on_raster
        .iter()
        .map(|&k| (built.elevation[k] - twin.elevation[k]).abs())
        .fold(0.0, f64::max);
    let (_, a) = common::run_to_end(raster);
    let (_, b) = common::run_to_end(analytic);
    assert_eq!(a.x.len(), b.x.len());
    let gap = |u: &[f64], v: &[f64]| {
        u.iter()
            .zip(v)
            .map(|(p, q)| (p - q).abs())
            .fold(0.0, f64::max)
    };
    let (dx, dd) = (
        gap(&a.x, &b.x).max(gap(&a.y, &b.y)),
        gap(&a.depth, &b.depth),
    );
    println!(
        "raster vs analytic bed: {} bed particles, {} on the raster, whose values differ by {bed_gap:.1e} m; after 1 s, {} particles differ by {dx:.1e} m in position and {dd:.1e} m in depth",
        built.grid.len(),
        on_raster.len(),
        a.x.len()
    );
    assert!(bed_gap < 1e-11);
    assert!(dx < 1e-6 && dd < 1e-6);
}

/// A bathymetry given as `x y z` depths (positive down), as the NTHMP's Monai valley
/// (BP7) is, reads through the scene as elevations on its 393 x 244 grid of 0.014 m.
#[test]
fn an_xyz_bathymetry_of_depths_reads_as_the_bed() {
    let data = std::path::Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/data/monai_valley/MonaiValley_Bathymetry.txt"
    ));
    let dir = std::env::temp_dir().join(format!("swesph-xyz-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let scene_path = dir.join("monai.ron");
    std::fs::write(
        &scene_path,
        format!(
            r#"Scene(version: 1, name: "monai", dimension: 2,
                numerics: (particle_spacing: 0.1),
                fluid: [(shape: Box(min: (0.2, 0.2), max: (1.0, 1.0)), level: 0.0)],
                bed: (elevation: Raster(file: "{}", format: Xyz, positive_down: true)),
                end_time: 1.0)"#,
            data.display()
        ),
    )
    .unwrap();
    let (scene, _) =
        swesph_engine::scene::load_scene(&scene_path).unwrap_or_else(|e| panic!("{e}"));
    let Elevation::Raster { grid: Some(r), .. } = &scene.bed.elevation else {
        panic!("not read as a raster");
    };
    println!(
        "Monai valley: {} x {} points, spacing {} m, origin {}",
        r.ncols, r.nrows, r.cell, r.origin
    );
    assert_eq!((r.ncols, r.nrows), (393, 244));
    assert!((r.cell - 0.014).abs() < 1e-12 && r.origin.length() < 1e-12);
    // The README's range: depth 0.13535 m at x = 0, land 0.125 m high at the far corner.
    assert!((r.value(0, 0) + 0.13535).abs() < 1e-9, "{}", r.value(0, 0));
    assert!(
        (r.value(392, 243) - 0.125).abs() < 1e-9,
        "{}",
        r.value(392, 243)
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

/// With `bed.spacing`, a raster bed is resampled: bed particles at that spacing, each
/// with the raster's bilinear value there.
#[test]
fn a_raster_bed_resamples_at_a_given_spacing() {
    let mut scene = common::scene("dem_example.ron");
    let per_cell = build_bed(&scene).unwrap().unwrap();
    scene.bed.spacing = Some(0.1);
    let resampled = build_bed(&scene).unwrap().unwrap();
    let Elevation::Raster { grid: Some(r), .. } = &scene.bed.elevation else {
        panic!("dem_example has a raster bed");
    };
    assert_eq!(per_cell.grid.spacing, r.cell);
    assert_eq!(resampled.grid.spacing, 0.1);
    assert!(resampled.grid.len() * 3 < per_cell.grid.len());
    for k in (0..resampled.grid.len()).step_by(37) {
        let p = resampled.grid.position(k);
        assert_eq!(
            resampled.elevation[k],
            r.sample(p).unwrap(),
            "bed particle {k} at {p}"
        );
    }
}
