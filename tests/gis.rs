//! Rasters in and out as GIS tools see them, checked with rasterio (GDAL): GeoTIFF beds
//! written by rasterio read to the same bed as their ESRI ASCII twins, to the bit; the
//! flood maps of a run open in rasterio on the DEM's own grid, in its coordinate system.

mod common;

use std::path::Path;

use common::cli::{ok, scratch, swesph};
use swesph_engine::scene::{Crs, Raster, build_bed, load_scene};

/// scenes/dem_example.ron with its bed read from `dem` (a path from `dir`).
fn dem_scene(dir: &Path, name: &str, dem: &str) -> std::path::PathBuf {
    let text = std::fs::read_to_string("scenes/dem_example.ron")
        .unwrap()
        .replace("data/dem_example.asc", dem);
    assert!(text.contains(dem));
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

/// rasterio's GeoTIFFs of scenes/data/dem_example.asc (see tests/rasterio_check.py), by
/// variant: (GeoTIFF, its ESRI ASCII twin).
fn rasterio_dems(dir: &Path) -> serde_json::Map<String, serde_json::Value> {
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/rasterio_check.py");
    let written = common::python::json(&[
        script.as_os_str(),
        "write".as_ref(),
        "scenes/data/dem_example.asc".as_ref(),
        dir.as_os_str(),
    ]);
    written.as_object().unwrap().clone()
}

#[test]
fn geotiff_beds_from_rasterio_read_as_their_ascii_twins_to_the_bit() {
    let dir = scratch("gis_dems");
    let variants = rasterio_dems(&dir);
    assert_eq!(
        variants.len(),
        5,
        "float64 strips and PixelIsPoint, float32 tiles and LZW, int16"
    );
    for (variant, files) in &variants {
        let [tif, asc] = [0, 1].map(|k| files[k].as_str().unwrap().to_string());
        let beds = [&tif, &asc].map(|f| {
            let scene = dem_scene(&dir, &format!("{variant}.ron"), f);
            let (scene, _) = load_scene(&scene).unwrap_or_else(|e| panic!("{variant}: {e}"));
            build_bed(&scene).unwrap().unwrap()
        });
        assert_eq!(
            beds[0].grid, beds[1].grid,
            "{variant}: the same bed particles"
        );
        let bits = |b: &swesph_engine::scene::BuiltBed| -> Vec<u64> {
            b.elevation.iter().map(|z| z.to_bits()).collect()
        };
        assert_eq!(
            bits(&beds[0]),
            bits(&beds[1]),
            "{variant}: the same elevations"
        );
        let (t, a) = (
            Raster::read(Path::new(&tif)).unwrap(),
            Raster::read(Path::new(&asc)).unwrap(),
        );
        assert_eq!(
            (t.ncols, t.nrows, t.origin, t.cell),
            (a.ncols, a.nrows, a.origin, a.cell)
        );
        assert_eq!(t.crs, Some(Crs::Epsg(32633)), "{variant}: the GeoKeys' CRS");
        let prj = a.crs.as_ref().unwrap();
        assert_eq!(prj.epsg(), Some(32633), "{variant}: the .prj's CRS");
        // The int16 grid's north-east corner is no data in both.
        let corner = (
            t.value(t.ncols - 1, t.nrows - 1),
            a.value(a.ncols - 1, a.nrows - 1),
        );
        assert_eq!(corner.0.is_nan(), variant == "i16", "{variant}");
        assert_eq!(corner.0.is_nan(), corner.1.is_nan(), "{variant}");
        println!(
            "{variant}: {} bed particles from {} as from {}, bit for bit, CRS {}",
            beds[0].elevation.len(),
            Path::new(&tif).file_name().unwrap().to_string_lossy(),
            Path::new(&asc).file_name().unwrap().to_string_lossy(),
            t.crs.as_ref().unwrap()
        );
    }
}

/// The six flood maps of the DEM basin's first 0.5 s from a GeoTIFF bed in EPSG:32633:
/// rasterio opens each on the DEM's grid and CRS, its ESRI ASCII copy (and `.prj`) holds
/// the same values, and what they hold is what the flood did.
#[test]
fn flood_maps_open_in_rasterio_on_the_dems_grid_and_crs() {
    let dir = scratch("gis_maps");
    let dem = rasterio_dems(&dir)["f64"][0].as_str().unwrap().to_string();
    let scene = dem_scene(&dir, "basin.ron", &dem);
    let run = dir.join("run");
    let printed = ok(swesph(&[
        "run",
        scene.to_str().unwrap(),
        "--until",
        "0.5",
        "--set",
        "outputs.map_settings.esri_ascii=true",
        "--out",
        run.to_str().unwrap(),
    ]));
    // Points: in the reservoir, half-way to the mound on the centre line, beyond the
    // front, and outside the walls (on the DEM, never wet).
    let points = [(0.475, 1.025), (1.475, 1.025), (3.475, 1.025), (5.0, 1.0)];
    std::fs::write(
        run.join("points.json"),
        serde_json::to_string(&points).unwrap(),
    )
    .unwrap();
    let names = [
        "max_depth",
        "max_speed",
        "max_hazard",
        "max_surface",
        "arrival_time",
        "duration",
    ];
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/rasterio_check.py");
    let mut args = vec![script.as_os_str(), "read".as_ref(), run.as_os_str()];
    args.extend(names.iter().map(std::ffi::OsStr::new));
    let seen = common::python::json(&args);
    println!("{printed}\nrasterio: {seen}");
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(run.join("summary.json")).unwrap()).unwrap();
    let dem_transform = [0.05, 0.0, -0.25, 0.0, -0.05, 2.25];
    for (name, report) in names.iter().zip(summary["maps"].as_array().unwrap()) {
        let m = &seen[*name];
        assert_eq!(
            (m["width"].as_u64(), m["height"].as_u64()),
            (Some(130), Some(50)),
            "{name}"
        );
        let transform: Vec<f64> = serde_json::from_value(m["transform"].clone()).unwrap();
        assert_eq!(transform, dem_transform, "{name}: on the DEM's grid");
        assert_eq!(m["epsg"], 32633, "{name}");
        assert_eq!(
            (m["nodata"].as_f64(), m["dtype"].as_str()),
            (Some(-9999.0), Some("float32"))
        );
        assert_eq!(m["cells_with_data"], report["cells_with_data"], "{name}");
        let greatest = report["greatest"].as_f64().unwrap() as f32 as f64;
        assert_eq!(m["greatest"].as_f64(), Some(greatest), "{name}");
        assert_eq!(
            (m["asc_epsg"].as_u64(), m["asc_agrees"].as_bool()),
            (Some(32633), Some(true))
        );
        assert_eq!(m["asc_transform"], m["transform"], "{name}");
        assert!(
            m["at"][2].is_null() && m["at"][3].is_null(),
            "{name}: dry beyond the front"
        );
    }
    let at = |name: &str, k: usize| seen[name]["at"][k].as_f64().unwrap();
    // The reservoir started 0.2 m - b deep (b = 0.0800 m there, from the DEM) and is
    // drawing down: its greatest depth is its first, to the interpolation's round-off.
    let bed = Raster::read(Path::new(&dem))
        .unwrap()
        .sample(glam::DVec2::new(0.475, 1.025))
        .unwrap();
    let still = 0.2 - bed;
    assert!(
        (at("max_depth", 0) - still).abs() < 0.01 * still,
        "{} vs {still}",
        at("max_depth", 0)
    );
    assert!(
        (at("max_surface", 0) - 0.2).abs() < 2e-3,
        "{}",
        at("max_surface", 0)
    );
    // Wet from the start at the reservoir and for the whole 0.5 s; reached later down
    // the basin, where the bore is faster than in the reservoir.
    assert_eq!(at("arrival_time", 0), 0.0);
    assert!(
        (at("duration", 0) - 0.5).abs() < 1e-6,
        "{}",
        at("duration", 0)
    );
    // 0.358 s when written: the dry-bed front's speed within 30 %.
    let arrival = at("arrival_time", 1);
    assert!(arrival > 0.25 && arrival < 0.47, "{arrival}");
    assert!(
        (at("duration", 1) - (0.5 - arrival)).abs() < 0.01,
        "{}",
        at("duration", 1)
    );
    assert!(at("max_speed", 1) > at("max_speed", 0));
    assert!(at("max_hazard", 1) <= at("max_depth", 1) * at("max_speed", 1) * (1.0 + 1e-6));
    // The same maps, byte for byte, on one thread.
    let one = dir.join("one_thread");
    ok(swesph(&[
        "run",
        scene.to_str().unwrap(),
        "--until",
        "0.5",
        "--threads",
        "1",
        "--out",
        one.to_str().unwrap(),
    ]));
    for name in names {
        let file = format!("{name}.tif");
        let same =
            std::fs::read(run.join(&file)).unwrap() == std::fs::read(one.join(&file)).unwrap();
        assert!(same, "{file} depends on the thread count");
    }
}

/// Maps that look at the fluid every `map_settings.interval` rather than after every
/// step: the flood of the DEM basin's first 0.5 s, its maps against every step's cell by
/// cell. A look comes at most one interval late, so a cell's arrival comes as late at
/// most, its greatest depth at most what every step saw, and the last look is at the end.
#[test]
fn maps_taken_every_interval_stay_close_to_every_steps() {
    let dir = scratch("gis_map_interval");
    let scene = Path::new("scenes/dem_example.ron");
    let interval = 0.05;
    let runs = [None, Some(interval)].map(|every| {
        let out = dir.join(format!("every_{every:?}"));
        let mut args = vec!["run", scene.to_str().unwrap(), "--until", "0.5", "--force"];
        let set = every.map(|t| format!("outputs.map_settings.interval={t}"));
        if let Some(set) = &set {
            args.extend(["--set", set]);
        }
        args.extend(["--out", out.to_str().unwrap()]);
        ok(swesph(&args));
        out
    });
    let read = |run: &Path, name: &str| Raster::read(&run.join(format!("{name}.tif"))).unwrap();
    let summary = |run: &Path| -> serde_json::Value {
        serde_json::from_str(&std::fs::read_to_string(run.join("summary.json")).unwrap()).unwrap()
    };
    let observing = runs
        .each_ref()
        .map(|r| summary(r)["observing_seconds"].as_f64().unwrap());
    let steps = summary(&runs[0])["steps"].as_u64().unwrap();
    let (depth, arrival, duration) = (
        runs.each_ref().map(|r| read(r, "max_depth")),
        runs.each_ref().map(|r| read(r, "arrival_time")),
        runs.each_ref().map(|r| read(r, "duration")),
    );
    let (mut wet, mut deepest_gap, mut latest) = (0, 0.0f64, 0.0f64);
    for row in 0..depth[0].nrows {
        for col in 0..depth[0].ncols {
            let [every, sampled] = depth.each_ref().map(|m| m.value(col, row));
            if every.is_nan() {
                assert!(sampled.is_nan(), "({col}, {row}) wet only when sampled");
                continue;
            }
            wet += 1;
            if sampled.is_nan() {
                continue;
            }
            // Written as f32.
            assert!(
                sampled <= every + 1e-6,
                "({col}, {row}): {sampled} > {every}"
            );
            deepest_gap = deepest_gap.max(every - sampled);
            let [a0, a1] = arrival.each_ref().map(|m| m.value(col, row));
            if !a0.is_nan() && !a1.is_nan() {
                latest = latest.max(a1 - a0);
                assert!(a1 >= a0 - 1e-6, "({col}, {row}): arrival {a1} before {a0}");
            }
        }
    }
    let reservoir = duration.each_ref().map(|m| m.value(10, 20));
    println!(
        "maps every {interval} s against every step's ({steps} steps, 0.5 s): {wet} wet cells, depth at most {deepest_gap:.2e} m below, arrival at most {latest:.3} s later; reservoir wet for {reservoir:?} s; observing {observing:?} s"
    );
    assert!(wet > 1000, "{wet}");
    assert!(latest <= interval + 0.01, "{latest}");
    assert!(latest > 0.0, "the interval makes no difference");
    // Measured: 9.3 mm below, at the dam-break front (12 steps a look).
    assert!(deepest_gap < 0.02, "{deepest_gap}");
    assert_eq!(
        reservoir,
        [0.5, 0.5].map(|d| d as f32 as f64),
        "the last look at the end"
    );
}

/// GeoTIFFs that cannot be a bed, written by rasterio: each is a one-line error naming
/// the file and what to do.
#[test]
fn geotiffs_that_cannot_be_a_bed_say_why_in_one_line() {
    let dir = scratch("gis_bad");
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/rasterio_check.py");
    let files = common::python::json(&[script.as_os_str(), "bad".as_ref(), dir.as_os_str()]);
    let cases = [
        ("rotated", "ModelTransformation rotates or shears the grid"),
        (
            "two_bands",
            "has 2 bands; give a raster of one band (gdal_translate -b 1)",
        ),
        ("plain", "has no georeferencing"),
        ("oblong", "cells of 0.25 x 0.5 are not square"),
    ];
    for (name, expected) in cases {
        let tif = files[name].as_str().unwrap();
        let scene = dem_scene(&dir, &format!("{name}.ron"), tif);
        let out = swesph(&["check", scene.to_str().unwrap()]);
        let err = String::from_utf8_lossy(&out.stderr).trim().to_string();
        println!("{err}");
        assert_eq!(out.status.code(), Some(1), "{err}");
        assert!(err.contains(&format!("bed.elevation: {tif}: ")), "{err}");
        assert!(
            err.contains(expected),
            "{name}: expected {expected:?} in {err:?}"
        );
        assert_eq!(err.lines().count(), 1, "{err}");
    }
}

/// The maps of a lake at rest over a bump (a bed of shapes, so a grid of its own at the
/// particle spacing over the walls' box): the surface stays level and the depth is the
/// lake's, wet from wall face to wall face, dry inside the walls.
#[test]
fn the_maps_of_a_lake_at_rest_are_level_from_wall_to_wall() {
    use swesph::maps::FloodMaps;
    use swesph_engine::scene::MapField;
    let mut scene = common::with(
        common::scene("lake_at_rest_immersed_bump.ron"),
        None,
        Some(2.0),
    );
    scene.outputs.maps = MapField::ALL.to_vec();
    let mut sim = swesph::simulation::Simulation::new(scene);
    let mut maps = FloodMaps::of(&sim).unwrap();
    sim.observe_maps(&mut maps);
    while !sim.finished() {
        sim.due_outputs();
        sim.step().unwrap();
        sim.observe_maps(&mut maps);
    }
    let [surface, depth, speed, arrival, duration] = [
        MapField::MaxSurface,
        MapField::MaxDepth,
        MapField::MaxSpeed,
        MapField::ArrivalTime,
        MapField::Duration,
    ]
    .map(|f| maps.raster(f));
    assert_eq!((surface.cell, surface.nrows), (0.025, 1));
    let (mut wet, mut worst_surface, mut worst_depth) = (0, 0.0_f64, 0.0_f64);
    for col in 0..surface.ncols {
        let x = surface.origin.x + col as f64 * surface.cell;
        let inside = x > 0.0 && x < 25.0;
        assert_eq!(
            !surface.value(col, 0).is_nan(),
            inside,
            "x = {x}: wet only inside"
        );
        if !inside {
            continue;
        }
        wet += 1;
        let b = if (x - 10.0).abs() < 2.0 {
            0.2 - 0.05 * (x - 10.0).powi(2)
        } else {
            0.0
        };
        worst_surface = worst_surface.max((surface.value(col, 0) - 0.5).abs());
        worst_depth = worst_depth.max((depth.value(col, 0) - (0.5 - b)).abs());
        assert_eq!(arrival.value(col, 0), 0.0);
        assert!((duration.value(col, 0) - 2.0).abs() < 1e-9);
    }
    let fastest = (0..speed.ncols)
        .map(|c| speed.value(c, 0))
        .filter(|v| !v.is_nan())
        .fold(0.0, f64::max);
    println!(
        "lake at rest maps over 2 s: {wet} wet cells, surface within {worst_surface:.2e} m of 0.5, depth within {worst_depth:.2e} m, fastest {fastest:.2e} m/s"
    );
    assert_eq!(wet, 1000);
    assert!(
        worst_surface < 1e-3 && worst_depth < 1e-3,
        "{worst_surface} {worst_depth}"
    );
    assert!(fastest < 2e-3, "{fastest}");
}

/// A DEM in a geographic system (degrees) is read, but as metres: `check` warns, naming
/// the field, the file and its system.
#[test]
fn a_dem_in_degrees_is_warned_of() {
    let dir = scratch("gis_degrees");
    let dem = Raster::read(Path::new("scenes/data/dem_example.asc"))
        .unwrap()
        .with_crs(Some(Crs::Epsg(4326)));
    let tif = dir.join("dem_4326.tif");
    std::fs::write(&tif, swesph_engine::scene::geotiff::encode(&dem).unwrap()).unwrap();
    let scene = dem_scene(&dir, "degrees.ron", tif.to_str().unwrap());
    let printed = ok(swesph(&["check", scene.to_str().unwrap()]));
    let warning = format!(
        "warning: bed.elevation: {} is in EPSG:4326, in degrees, but is read as metres",
        tif.display()
    );
    assert!(printed.contains(&warning), "{printed}");
}

/// The DEM basin's first 0.5 s as NetCDF on a 0.05 m grid, from a GeoTIFF bed in
/// EPSG:32633: xarray opens it with its times, coordinates and CRS, and its depths are
/// E12 at the grid's points, to f32.
#[test]
fn a_run_as_netcdf_opens_in_xarray_with_its_grid_times_and_crs() {
    use swesph::interpolate::shepard_sample;
    let dir = scratch("gis_netcdf");
    let dem = Raster::read(Path::new("scenes/data/dem_example.asc"))
        .unwrap()
        .with_crs(Some(Crs::Epsg(32633)));
    let tif = dir.join("dem_32633.tif");
    std::fs::write(&tif, swesph_engine::scene::geotiff::encode(&dem).unwrap()).unwrap();
    let scene = dem_scene(&dir, "basin.ron", tif.to_str().unwrap());
    let run = dir.join("run");
    let (s, r) = (scene.to_str().unwrap(), run.to_str().unwrap());
    ok(swesph(&[
        "run",
        s,
        "--until",
        "0.5",
        "--set",
        "outputs.maps=[]",
        "--out",
        r,
    ]));
    let log_path = run.join("run.mcap");
    let nc = dir.join("basin.nc");
    let args = [
        "replay",
        log_path.to_str().unwrap(),
        "--netcdf",
        nc.to_str().unwrap(),
        "--grid",
        "0.05",
    ];
    let printed = ok(swesph(&args));
    let log = swesph_engine::record::RunLog::read(&log_path).unwrap();
    // Points (time, row, col): the reservoir at the start and the end, and behind the
    // bore at x = 1.475 m (reached at 0.36 s) at the end.
    let last = log.frames.len() - 1;
    let points = [(0, 24, 13), (last, 24, 13), (last, 24, 33)];
    let json = serde_json::to_string(&points).unwrap();
    std::fs::write(dir.join("basin.nc.points.json"), json).unwrap();
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/xarray_check.py");
    let seen = common::python::json(&[script.as_os_str(), "read".as_ref(), nc.as_os_str()]);
    println!(
        "{printed}xarray: {} depths of {} at the points (E12: {:?})",
        seen["dims"], seen["depth_at"], points
    );
    let (nx, ny) = (
        seen["dims"]["x"].as_u64().unwrap(),
        seen["dims"]["y"].as_u64().unwrap(),
    );
    assert_eq!(seen["dims"]["time"].as_u64(), Some(log.frames.len() as u64));
    let xs: Vec<f64> = serde_json::from_value(seen["x"].clone()).unwrap();
    let ys: Vec<f64> = serde_json::from_value(seen["y"].clone()).unwrap();
    // The walls' box, -0.2 to 4.2 by -0.2 to 2.2, at 0.05 m: 88 x 48 cell centres.
    assert_eq!((nx, ny), (88, 48));
    assert!((xs[0] + 0.175).abs() < 1e-12 && (ys[0] + 0.175).abs() < 1e-12);
    assert!((xs[1] - xs[0] - 0.05).abs() < 1e-12);
    let times: Vec<f64> = serde_json::from_value(seen["time"].clone()).unwrap();
    for (t, frame) in times.iter().zip(&log.frames) {
        assert!((t - frame.time).abs() < 1e-9, "{t} vs {}", frame.time);
    }
    let kernel = swesph_engine::kernel::Wendland::new(2);
    for (k, &(t, row, col)) in points.iter().enumerate() {
        let p = glam::DVec2::new(xs[col], ys[row]);
        let expected = shepard_sample(&log.frames[t], &kernel, 1000.0, p).depth;
        let read = seen["depth_at"][k].as_f64().unwrap();
        assert!(
            expected > 0.01,
            "{p} is in the water at t = {}",
            log.frames[t].time
        );
        assert!(
            (read - expected).abs() < 1e-6 * expected,
            "{p}: {read} vs {expected}"
        );
    }
    // Outside the water (the walls, the dry basin): fill values, read as NaN.
    // The water covers a quarter of the walls' box (0.749 of the points were dry when
    // written).
    let dry = seen["dry_points"].as_f64().unwrap() / (nx * ny * times.len() as u64) as f64;
    assert!(dry > 0.6 && dry < 0.9, "{dry}");
    assert_eq!(seen["conventions"], "CF-1.8");
    assert_eq!(seen["grid_mapping"], "crs");
    assert!(seen["crs_wkt"].as_str().unwrap().contains("32633"));
    assert_eq!(seen["units"]["u"], "m s-1");
    // A second export to the same file is refused, as is a grid of no size.
    let refused = swesph(&args);
    assert!(common::cli::text(&refused).contains("basin.nc: exists; pass --force"));
    let other = dir.join("other.nc");
    let mut zero = args;
    (zero[3], zero[5]) = (other.to_str().unwrap(), "0");
    let refused = common::cli::text(&swesph(&zero));
    assert!(
        refused.contains("--grid must be a positive cell size (m), not 0"),
        "{refused}"
    );
    assert!(!other.exists() && !dir.join("other.nc.partial").exists());
}
