//! What the command line makes of a log: `compare` scores, `info`, `replay` CSVs and
//! pictures, and run-up (the flood maps are tests/gis.rs).

mod common;

use common::cli::{ok, run_coarse_ritter, scratch, swesph, text};

/// `compare` scores a run against a measured file, writes its figure once, and keeps it
/// unless told to replace it; a bad measured file is an error naming its line.
#[test]
fn compare_scores_a_run_against_measured_depths_and_keeps_its_figure() {
    let dir = scratch("compare");
    let run = dir.join("run");
    run_coarse_ritter(&run, None);
    // Ritter's depth (dam at 5 m, d0 = 5 mm) as "measured" at the scene's gauges: x4,
    // reached by the rarefaction at 1 / c0 = 4.5 s, and x6, on the dry bed, reached by
    // the front at 1 / (2 c0) = 2.26 s.
    let (d0, g) = (0.005_f64, 9.81_f64);
    let c0 = (g * d0).sqrt();
    let ritter = |x: f64, t: f64| {
        let xi = (x - 5.0) / t.max(1e-9);
        if xi <= -c0 {
            d0
        } else if xi >= 2.0 * c0 {
            0.0
        } else {
            (2.0 * c0 - xi).powi(2) / (9.0 * g)
        }
    };
    let mut measured = String::from("\tx4\tx6\nt (s)\th (m)\th (m)\n");
    for i in 0..=120 {
        let t = i as f64 * 0.05;
        measured += &format!("{t}\t{}\t{}\n", ritter(4.0, t), ritter(6.0, t));
    }
    let measured_path = dir.join("measured.txt");
    std::fs::write(&measured_path, measured).unwrap();
    let png = dir.join("gauges.png");
    let log = run.join("run.mcap");
    let args = [
        "compare",
        log.to_str().unwrap(),
        measured_path.to_str().unwrap(),
        "--png",
        png.to_str().unwrap(),
        "--rise",
        "0.0002",
    ];
    let table = ok(swesph(&args));
    let scores = |gauge: &str| -> (f64, f64, f64) {
        let row = (table.lines())
            .find(|l| l.starts_with(&format!("| {gauge} |")))
            .expect(&table);
        let cells: Vec<f64> = row
            .split('|')
            .skip(2)
            .take(4)
            .map(|c| c.trim().parse().unwrap())
            .collect();
        (cells[0], cells[1], cells[3])
    };
    let ((a4, p4, _), (a6, p6, arrival6)) = (scores("x4"), scores("x6"));
    println!(
        "compare against Ritter, dx = 0.02 m: x4 A_s = {a4}, P_s = {p4}; x6 (dry bed) A_s = {a6}, \
         P_s = {p6}, arrival {arrival6:+} s"
    );
    assert!((a4 - 1.0).abs() < 0.01 && p4 < 0.02, "{table}");
    assert!(p6 < 0.5 && arrival6.abs() < 0.3, "{table}");
    let figure = std::fs::read(&png).unwrap();
    assert_eq!(&figure[..4], b"\x89PNG");
    let again = swesph(&args);
    assert!(!again.status.success() && text(&again).contains("exists; pass --force"));
    assert_eq!(std::fs::read(&png).unwrap(), figure);

    std::fs::write(&measured_path, "\tx4\nt (s)\th (m)\n0\t0.1\n0.5\tdeep\n").unwrap();
    let bad = swesph(&args[..3]);
    assert!(
        text(&bad).contains("measured.txt:4: column 2: \"deep\" is not a number"),
        "{}",
        text(&bad)
    );
}

/// `info` lists a log's channels with their message counts, its scene and time range; a
/// log cut short (no summary) is refused with a message that says so; `replay --plot`
/// draws the gauges.
#[test]
fn info_describes_a_log_and_replay_plots_its_gauges() {
    let dir = scratch("info");
    let run = dir.join("run");
    run_coarse_ritter(&run, Some("1"));
    let log = run.join("run.mcap");
    let log = log.to_str().unwrap();
    let info = ok(swesph(&["info", log]));
    let count = |topic: &str| -> u64 {
        let line = (info.lines())
            .find(|l| l.trim_start().starts_with(topic))
            .unwrap_or_else(|| panic!("{topic} missing: {info}"));
        line.split_whitespace()
            .rev()
            .nth(1)
            .unwrap()
            .parse()
            .unwrap()
    };
    // Frames every 0.5 s and gauges every 0.05 s, both at 0 and at the end.
    assert_eq!(
        (count("/particles"), count("/diagnostics")),
        (3, 3),
        "{info}"
    );
    assert_eq!((count("/gauges"), count("/lines")), (21, 0), "{info}");
    assert!(info.contains("scene:        dam_break_dry_1d"), "{info}");
    assert!(info.contains("gauges:       [0] x4, [1] x6"), "{info}");
    assert_eq!(count("/foxglove/walls"), 3, "{info}");
    assert!(info.contains("time:         0.000 to 1.000 s"), "{info}");

    let bytes = std::fs::read(log).unwrap();
    let cut = dir.join("cut.mcap");
    std::fs::write(&cut, &bytes[..bytes.len() / 2]).unwrap();
    let o = ok(swesph(&["info", cut.to_str().unwrap()]));
    assert!(o.contains("TRUNCATED: not closed by its run"), "{o}");

    let png = dir.join("gauges.png");
    ok(swesph(&["replay", log, "--plot", png.to_str().unwrap()]));
    assert_eq!(&std::fs::read(&png).unwrap()[..4], b"\x89PNG");
}

/// `replay --png` draws a frame: a plan view in 2-D, a profile in 1-D; it refuses to
/// replace a picture without --force.
#[test]
fn replay_draws_a_frame_as_a_picture() {
    let dir = scratch("picture");
    for (scene, name) in [
        ("scenes/dem_example.ron", "plan"),
        ("scenes/dam_break_dry_1d.ron", "profile"),
    ] {
        let run = dir.join(name);
        ok(swesph(&[
            "run",
            scene,
            "--until",
            "0.5",
            "--out",
            run.to_str().unwrap(),
        ]));
        let png = dir.join(format!("{name}.png"));
        let args = [
            "replay".to_string(),
            run.join("run.mcap").to_str().unwrap().to_string(),
            "--at".into(),
            "0.5".into(),
            "--png".into(),
            png.to_str().unwrap().to_string(),
        ];
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        assert!(ok(swesph(&args)).contains("t = 0.5 s"));
        let bytes = std::fs::read(&png).unwrap();
        assert_eq!(&bytes[..4], b"\x89PNG", "{name}");
        // The picture has colour in it, not just the white page: well over 1 kB.
        assert!(bytes.len() > 10_000, "{name}: {} bytes", bytes.len());
        let again = swesph(&args);
        assert!(!again.status.success() && text(&again).contains("exists; pass --force"));
    }
    // Every frame of the 1-D run (0 and 0.5 s) as a picture sequence.
    let frames = dir.join("frames");
    let log = dir.join("profile/run.mcap");
    ok(swesph(&[
        "replay",
        log.to_str().unwrap(),
        "--frames",
        frames.to_str().unwrap(),
    ]));
    for name in ["frame_0000.png", "frame_0001.png"] {
        assert_eq!(
            &std::fs::read(frames.join(name)).unwrap()[..4],
            b"\x89PNG",
            "{name}"
        );
    }
    assert!(!frames.join("frame_0002.png").exists());

    // The 2-D run as a looping GIF at half speed: every frame, one size, delays from the
    // frames' times; and as a picture sequence whose pictures share that size.
    let log = dir.join("plan/run.mcap");
    let times: Vec<f64> = (swesph_engine::record::RunLog::read(&log)
        .unwrap()
        .frames
        .iter())
    .map(|f| f.time)
    .collect();
    let gif_path = dir.join("plan.gif");
    let args = [
        "replay",
        log.to_str().unwrap(),
        "--gif",
        gif_path.to_str().unwrap(),
    ];
    assert!(ok(swesph(&[&args[..], &["--speed", "0.5"]].concat())).contains("0.5x real time"));
    let mut options = gif::DecodeOptions::new();
    options.set_color_output(gif::ColorOutput::RGBA);
    let mut decoder = options
        .read_info(std::fs::File::open(&gif_path).unwrap())
        .unwrap();
    let size = (decoder.width(), decoder.height());
    let mut delays = Vec::new();
    while let Some(frame) = decoder.read_next_frame().unwrap() {
        assert_eq!((frame.width, frame.height), size);
        delays.push(frame.delay);
        // Not a blank page: viridis dots are in it.
        let coloured = frame
            .buffer
            .chunks(4)
            .filter(|p| p[0] != p[1] || p[1] != p[2]);
        assert!(coloured.count() > 1000);
    }
    assert_eq!(delays.len(), times.len());
    let expected = ((times[1] - times[0]) * 100.0 / 0.5).round() as u16;
    assert_eq!(delays[0], expected, "{delays:?}");
    let refused = swesph(&args);
    assert!(!refused.status.success() && text(&refused).contains("exists; pass --force"));
    let bad = swesph(&[&args[..], &["--force", "--speed", "0"]].concat());
    assert!(!bad.status.success() && text(&bad).contains("--speed must be a positive"));

    let frames = dir.join("plan_frames");
    ok(swesph(&[
        "replay",
        log.to_str().unwrap(),
        "--frames",
        frames.to_str().unwrap(),
    ]));
    let png_size = |i: usize| {
        let bytes = std::fs::read(frames.join(format!("frame_{i:04}.png"))).unwrap();
        bytes[16..24].to_vec()
    };
    assert!(
        (1..times.len()).all(|i| png_size(i) == png_size(0)),
        "one size for all"
    );
}

/// A scene's run-up zone lands in summary.json, and `replay --png` draws a 1-D window
/// with a measured profile over it; a window the wrong way round is refused.
#[test]
fn run_up_is_summarised_and_a_measured_profile_is_drawn_over_the_run() {
    let dir = scratch("runup");
    let run = dir.join("beach");
    let printed = ok(swesph(&[
        "run",
        "scenes/solitary_wave_beach.ron",
        "--dx",
        "0.05",
        "--out",
        run.to_str().unwrap(),
    ]));
    assert!(
        printed.contains("maximum run-up in beach: bed elevation"),
        "{printed}"
    );
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(run.join("summary.json")).unwrap()).unwrap();
    let reached = &summary["runup"][0]["reached"];
    assert_eq!(summary["runup"][0]["zone"], "beach");
    // Above still water and on the beach, inland of the initial shoreline.
    assert!(reached["elevation"].as_f64().unwrap() > 0.01, "{summary}");
    assert!(reached["x"].as_f64().unwrap() < 0.0, "{summary}");

    let measured = dir.join("measured.txt");
    std::fs::write(&measured, "0.0 0.01\n1.0 0.0\n2.0 0.0\n").unwrap();
    let png = dir.join("profile.png");
    let log = run.join("run.mcap");
    let args = |x_range: [&str; 2]| {
        [
            "replay",
            log.to_str().unwrap(),
            "--at",
            "8.74",
            "--png",
            png.to_str().unwrap(),
            "--x-range",
            x_range[0],
            x_range[1],
            "--y-range",
            "-0.01",
            "0.03",
            "--measured",
            measured.to_str().unwrap(),
            "--measured-scale",
            "0.3",
            "--force",
        ]
        .map(String::from)
    };
    let good = args(["-1", "4"]);
    ok(swesph(&good.iter().map(String::as_str).collect::<Vec<_>>()));
    assert_eq!(&std::fs::read(&png).unwrap()[..4], b"\x89PNG");
    let bad = args(["4", "-1"]);
    let refused = swesph(&bad.iter().map(String::as_str).collect::<Vec<_>>());
    assert!(!refused.status.success() && text(&refused).contains("--x-range needs MIN < MAX"));
}

/// The pixels of a PNG as RGB triples, row by row, and its width.
fn rgb_pixels(path: &std::path::Path) -> (Vec<[u8; 3]>, usize) {
    let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(path).unwrap()));
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut buf).unwrap();
    let channels = info.color_type.samples();
    let pixels = (buf[..info.buffer_size()].chunks(channels))
        .map(|p| [p[0], p[1], p[2]])
        .collect();
    (pixels, info.width as usize)
}

/// Pixels neither white nor grey nor the gauges' red.
fn coloured(pixels: &[[u8; 3]]) -> usize {
    (pixels.iter())
        .filter(|[r, g, b]| r != g || g != b)
        .filter(|&&p| p != [255, 0, 0])
        .count()
}

/// The DEM basin run to 1 s, once for the tests that draw it: its folder.
fn dem_basin_to_1_s() -> &'static std::path::Path {
    static RUN: std::sync::OnceLock<std::path::PathBuf> = std::sync::OnceLock::new();
    RUN.get_or_init(|| {
        let run = scratch("dem_basin_1s").join("run");
        ok(swesph(&[
            "run",
            "scenes/dem_example.ron",
            "--until",
            "1",
            "--out",
            run.to_str().unwrap(),
        ]));
        run
    })
}

/// A 2-D frame drawn as a field: E12 at every pixel fills the water where the dots
/// leave gaps, and the dry bed shows as shaded relief (the DEM basin's mound lit from
/// the north-west, so greys of many levels).
#[test]
fn replay_draws_the_depth_as_a_field_over_the_shaded_bed() {
    let dir = scratch("field_picture");
    let run = dem_basin_to_1_s();
    let log = run.join("run.mcap");
    let draw = |show: &str| {
        let png = dir.join(format!("{show}.png"));
        ok(swesph(&[
            "replay",
            log.to_str().unwrap(),
            "--at",
            "1",
            "--png",
            png.to_str().unwrap(),
            "--show",
            show,
        ]));
        rgb_pixels(&png).0
    };
    let (field, speed, dots) = (draw("depth"), draw("speed"), draw("dots"));
    let greys: std::collections::BTreeSet<u8> = (field.iter())
        .filter(|[r, g, b]| r == g && g == b && *r > 60 && *r < 250)
        .map(|p| p[0])
        .collect();
    let (wet, dotted, fast) = (coloured(&field), coloured(&dots), coloured(&speed));
    println!(
        "field: {wet} coloured pixels, dots: {dotted}, speed: {fast}; {} grey levels of relief",
        greys.len()
    );
    // The water covers x 0 to 2.2 m of the 4 m basin: about half its 1,550 x 680 pixels
    // of basin; the dots leave the gaps between them white.
    assert!((400_000..700_000).contains(&wet), "{wet}");
    assert!(dotted < wet * 9 / 10, "{dotted} against {wet}");
    assert!(fast.abs_diff(wet) < wet / 20, "speed covers the same water");
    assert!(greys.len() > 30, "{} grey levels", greys.len());
}

/// `swesph map` draws a flood map GeoTIFF on its own grid: as many pixels coloured as
/// its cells with data cover, the colour bar apart.
#[test]
fn map_draws_a_flood_map_with_its_cells_with_data() {
    let dir = scratch("map_picture");
    let run = dem_basin_to_1_s();
    let tif = run.join("max_depth.tif");
    let png = dir.join("max_depth.png");
    let said = ok(swesph(&[
        "map",
        tif.to_str().unwrap(),
        "--png",
        png.to_str().unwrap(),
    ]));
    assert!(said.contains("130 x 50 cells"), "{said}");
    let raster = swesph_engine::scene::Raster::read(&tif).unwrap();
    let cells = raster.ncols * raster.nrows;
    let with_data = (0..raster.nrows)
        .flat_map(|r| (0..raster.ncols).map(move |c| (c, r)))
        .filter(|&(c, r)| raster.value(c, r).is_finite())
        .count();
    let (pixels, width) = rgb_pixels(&png);
    // The map's part of the picture: all but the colour bar's 260 columns.
    let map: Vec<[u8; 3]> = (pixels.chunks(width))
        .flat_map(|row| row[..width - 260].to_vec())
        .collect();
    // The drawing area is 1,500 x 577 pixels for the raster's 6.5 x 2.5 m.
    let expected = with_data as f64 / cells as f64 * 1500.0 * 1500.0 / 6.5 * 2.5;
    let drawn = coloured(&map) as f64;
    println!(
        "max_depth.tif: {with_data} of {cells} cells with data, {drawn} pixels coloured, {expected:.0} expected"
    );
    assert!(
        (drawn / expected - 1.0).abs() < 0.1,
        "{drawn} against {expected}"
    );
    let again = swesph(&["map", tif.to_str().unwrap(), "--png", png.to_str().unwrap()]);
    assert!(!again.status.success() && text(&again).contains("exists; pass --force"));
}
