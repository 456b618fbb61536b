//! `swesph replay`: a recorded run back out as CSV (the library's `swesph::export`),
//! pictures of its frames, an animation, figures of its gauges and run-up lines, and
//! ParaView files (the library's `swesph::paraview`).

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use clap::Args;
use plotters::style::colors::BLUE;
use swesph::engine::record::RunLog;
use swesph::engine::scene::build_bed;
use swesph::engine::scene::{FrameField, parse_scene_layout};
use swesph::export::{frame_csv, gauges_csv, lines_csv};
use swesph::run::RecordedScene;

use crate::plan_view::{Show, Style, View, frame_image};
use crate::plot::{Panel, Series, panels_png};

/// What `swesph replay` writes: at least one of its outputs.
#[derive(Args)]
#[command(group(clap::ArgGroup::new("output").required(true).multiple(true)
    .args(["csv", "png", "gauges", "lines", "plot", "runup", "frames", "gif", "vtk", "netcdf"])))]
pub struct ReplayArgs {
    run: PathBuf,
    /// Time of the frame to export (the nearest recorded one is taken).
    #[arg(long)]
    at: Option<f64>,
    /// Write the particles of that frame: x,y,depth,vx,vy,h,mass,bed.
    #[arg(long, requires = "at")]
    csv: Option<PathBuf>,
    /// Draw that frame as a PNG: a plan view of the depth in 2-D (walls, gauges, colour
    /// bar), the water surface and bed along the channel in 1-D.
    #[arg(long, requires = "at")]
    png: Option<PathBuf>,
    /// Draw only x in [MIN, MAX] (m) in --png, --frames and --gif.
    #[arg(long, num_args = 2, value_names = ["MIN", "MAX"], allow_negative_numbers = true)]
    x_range: Option<Vec<f64>>,
    /// Draw only y in [MIN, MAX] (m; the elevation in 1-D) in --png, --frames and --gif.
    #[arg(long, num_args = 2, value_names = ["MIN", "MAX"], allow_negative_numbers = true)]
    y_range: Option<Vec<f64>>,
    /// A measured surface profile to draw over a 1-D --png: two columns, x and surface
    /// elevation, separated by a comma or spaces.
    #[arg(long, requires = "png")]
    measured: Option<PathBuf>,
    /// Multiplies both columns of --measured (for non-dimensional data: the depth d).
    #[arg(long, default_value_t = 1.0, requires = "measured")]
    measured_scale: f64,
    /// Write the gauge series: t, depth at each gauge, then NAME_vx,NAME_vy for each gauge NAME.
    #[arg(long)]
    gauges: Option<PathBuf>,
    /// Write the line gauges, one row per point and time: t,line,x,y,depth,surface,vx,vy.
    #[arg(long)]
    lines: Option<PathBuf>,
    /// Draw the gauge depths against time as a PNG, a panel per gauge.
    #[arg(long)]
    plot: Option<PathBuf>,
    /// Draw the wet/dry edge's bed elevation on each run-up line against time as a PNG,
    /// from the runup_lines.csv beside the log.
    #[arg(long)]
    runup: Option<PathBuf>,
    /// Draw every recorded frame as a picture (as --png does) into DIR/frame_NNNN.png,
    /// all on the same axes and depth scale.
    #[arg(long, value_name = "DIR")]
    frames: Option<PathBuf>,
    /// Animate every recorded frame into one looping GIF, on the axes of --frames.
    #[arg(long)]
    gif: Option<PathBuf>,
    /// What a 2-D --png, --frames and --gif draw: the depth or the speed as a field
    /// (E12 at every pixel, dry pixels blank, over the bed's shaded relief), or every
    /// column as a dot coloured by its depth.
    #[arg(long, value_enum, default_value_t = Show::Depth)]
    show: Show,
    /// Write every frame for ParaView: DIR/frames/frame_NNNN.vtp (the columns, with
    /// depth, surface, velocity, speed, h, mass and bed), DIR/run.pvd (the series, with
    /// the frames' times), DIR/bed.vts (the bed particles' grid) and DIR/walls.vtp.
    #[arg(long, value_name = "DIR")]
    vtk: Option<PathBuf>,
    /// Write every frame interpolated onto a regular grid (of --grid m over the scene's
    /// fluid and walls) as CF-1.8 NetCDF: depth, surface, u, v over (time, y, x), in the
    /// bed raster's coordinate system.
    #[arg(long, requires = "grid")]
    netcdf: Option<PathBuf>,
    /// The cell size of --netcdf's grid (m).
    #[arg(long, requires = "netcdf")]
    grid: Option<f64>,
    /// Playback speed of --gif: simulated seconds shown per second.
    #[arg(long, default_value_t = 1.0, requires = "gif")]
    speed: f64,
    /// Replace existing output files.
    #[arg(long)]
    force: bool,
}

/// Writes each output the arguments ask for.
pub fn replay(args: &ReplayArgs) -> Result<()> {
    let log = RunLog::read(&args.run)?;
    // Refused before anything is written: outputs the run has nothing for.
    let run = args.run.display();
    if (args.gauges.is_some() || args.plot.is_some()) && log.gauge_names.is_empty() {
        bail!(
            "{run}: the run has no point gauges (outputs.gauges): --gauges and --plot have nothing to write"
        );
    }
    if args.lines.is_some() && log.line_names.is_empty() {
        bail!("{run}: the run has no line gauges (outputs.lines): --lines has nothing to write");
    }
    if let (Some(t), Some(path)) = (args.at, &args.csv) {
        let frame = log.frame_nearest(t);
        write_new(path, frame_csv(frame), args.force)?;
        println!(
            "wrote {} ({} particles at t = {} s)",
            path.display(),
            frame.x.len(),
            frame.time
        );
    }
    let pictures = args.png.is_some() || args.frames.is_some() || args.gif.is_some();
    if pictures {
        let needs = match args.show {
            Show::Dots => &[FrameField::Depth, FrameField::Bed][..],
            _ => &swesph::interpolate::NEEDS,
        };
        log.require("replay --png, --frames and --gif", needs)
            .map_err(anyhow::Error::msg)?;
    }
    let scene = (log.metadata.get("scene"))
        .and_then(|m| m.get("text"))
        .and_then(|text| parse_scene_layout(text, "the log's scene").ok());
    let range = |r: &Option<Vec<f64>>, flag: &str| -> Result<Option<(f64, f64)>> {
        match r.as_deref() {
            Some(&[a, b]) if a.is_finite() && b.is_finite() && a < b => Ok(Some((a, b))),
            Some(r) => bail!("{flag} needs MIN < MAX, got {r:?}"),
            None => Ok(None),
        }
    };
    let (x_range, y_range) = (
        range(&args.x_range, "--x-range")?,
        range(&args.y_range, "--y-range")?,
    );
    let measured: Vec<(f64, f64)> = match &args.measured {
        Some(path) => (swesph::validation::read_profile(path)?.into_iter())
            .map(|(x, z)| (x * args.measured_scale, z * args.measured_scale))
            .collect(),
        None => Vec::new(),
    };
    // The bed the relief is shaded from: the recorded scene with its rasters, where they
    // load.
    let bed = (pictures && args.show != Show::Dots)
        .then(|| RecordedScene::of(&log, &args.run).ok().map(|r| r.scene))
        .flatten();
    let style = Style::new(args.show, bed);
    if let (Some(t), Some(path)) = (args.at, &args.png) {
        let frame = log.frame_nearest(t);
        let view =
            (View::of([frame], scene.as_ref(), x_range).including(&measured)).with_y_range(y_range);
        let picture = frame_image(frame, scene.as_ref(), &view, &style, &measured)?;
        write_new(path, picture.png()?, args.force)?;
        println!("wrote {} (t = {} s)", path.display(), frame.time);
    }
    let view = View::of(&log.frames, scene.as_ref(), x_range).with_y_range(y_range);
    let image = |frame| frame_image(frame, scene.as_ref(), &view, &style, &[]);
    if let Some(dir) = &args.frames {
        std::fs::create_dir_all(dir)
            .with_context(|| format!("{}: cannot create", dir.display()))?;
        let bar = indicatif::ProgressBar::new(log.frames.len() as u64);
        for (i, frame) in log.frames.iter().enumerate() {
            let path = dir.join(format!("frame_{i:04}.png"));
            write_new(&path, image(frame)?.png()?, args.force)?;
            bar.inc(1);
        }
        bar.finish_and_clear();
        println!("wrote {} frames to {}", log.frames.len(), dir.display());
    }
    if let Some(path) = &args.gif {
        if !(args.speed.is_finite() && args.speed > 0.0) {
            bail!("--speed must be a positive number, not {}", args.speed);
        }
        let times: Vec<f64> = log.frames.iter().map(|f| f.time).collect();
        let delays = frame_delays(&times, args.speed);
        let bar = indicatif::ProgressBar::new(log.frames.len() as u64);
        let animation = crate::plot::gif(log.frames.iter().zip(delays).map(|(frame, delay)| {
            bar.inc(1);
            Ok((image(frame)?, delay))
        }))?;
        bar.finish_and_clear();
        write_new(path, animation, args.force)?;
        println!(
            "wrote {} ({} frames at {}x real time)",
            path.display(),
            log.frames.len(),
            args.speed
        );
    }
    if let Some(dir) = &args.vtk {
        paraview(&log, &args.run, dir, args.force)?;
    }
    if let (Some(path), Some(cell)) = (&args.netcdf, args.grid) {
        if path.exists() && !args.force {
            bail!("{}: exists; pass --force to replace it", path.display());
        }
        let scene = RecordedScene::of(&log, &args.run)?.scene;
        let written = swesph::netcdf::write(&log, &scene, cell, path)?;
        println!(
            "wrote {} ({} frames on {} x {} points of {cell} m)",
            path.display(),
            written.frames,
            written.ncols,
            written.nrows
        );
    }
    if let Some(path) = &args.gauges {
        write_new(path, gauges_csv(&log), args.force)?;
        println!(
            "wrote {} ({} gauges, {} samples)",
            path.display(),
            log.gauge_names.len(),
            log.gauges.len()
        );
    }
    if let Some(path) = &args.runup {
        let csv_path = (args.run.parent())
            .unwrap_or(Path::new("."))
            .join("runup_lines.csv");
        let csv = std::fs::read_to_string(&csv_path).with_context(|| {
            format!(
                "{}: cannot read (the scene needs outputs.runup_lines)",
                csv_path.display()
            )
        })?;
        let png = runup_png(&csv, &csv_path.display().to_string())?;
        write_new(path, png, args.force)?;
        println!("wrote {}", path.display());
    }
    if let Some(path) = &args.plot {
        write_new(path, gauges_png(&log)?, args.force)?;
        println!(
            "wrote {} ({} gauges)",
            path.display(),
            log.gauge_names.len()
        );
    }
    if let Some(path) = &args.lines {
        write_new(path, lines_csv(&log), args.force)?;
        println!(
            "wrote {} ({} lines, {} samples)",
            path.display(),
            log.line_names.len(),
            log.lines.len()
        );
    }
    Ok(())
}

/// The ParaView export of `log` (read from `run`) into `dir`: refused before anything is
/// written where `dir` holds an export already, unless `force`.
fn paraview(log: &RunLog, run: &Path, dir: &Path, force: bool) -> Result<()> {
    let series = dir.join("run.pvd");
    if series.exists() && !force {
        bail!(
            "{}: exists; pass --force to replace the export",
            series.display()
        );
    }
    // The bed is rebuilt from the recorded scene, its rasters from the scene's folder.
    let scene = RecordedScene::of(log, run);
    let bed = match &scene {
        Ok(s) => build_bed(&s.scene).map_err(|(field, e)| anyhow::anyhow!("{field}: {e}")),
        Err(e) => Err(anyhow::anyhow!("{e:#}")),
    };
    let bed = bed.unwrap_or_else(|e| {
        println!("note: no bed.vts: {e}");
        None
    });
    let scene = scene.ok().map(|s| s.scene);
    let files = swesph::paraview::export(log, scene.as_ref(), bed.as_ref())?;
    std::fs::create_dir_all(dir.join("frames"))
        .with_context(|| format!("{}: cannot create", dir.display()))?;
    for file in &files {
        let path = dir.join(&file.name);
        std::fs::write(&path, &file.bytes)
            .with_context(|| format!("{}: cannot write", path.display()))?;
    }
    println!(
        "wrote {} frames, {}{}to {} (open run.pvd in ParaView)",
        log.frames.len(),
        if bed.is_some() { "the bed, " } else { "" },
        if scene.is_some_and(|s| !s.wall_pieces().is_empty()) {
            "the walls "
        } else {
            ""
        },
        dir.display()
    );
    Ok(())
}

/// Writes `contents` to `path`, refusing to replace an existing file unless `force`.
pub fn write_new(path: &Path, contents: impl AsRef<[u8]>, force: bool) -> Result<()> {
    if path.exists() && !force {
        bail!("{}: exists; pass --force to replace it", path.display());
    }
    std::fs::write(path, contents).with_context(|| format!("{}: cannot write", path.display()))
}

/// How long each frame of an animation shows, in hundredths of a second: the time to the
/// next frame over `speed` (the last frame keeps the interval before it), at least 2,
/// the shortest delay viewers honour.
pub fn frame_delays(times: &[f64], speed: f64) -> Vec<u16> {
    let gaps: Vec<f64> = times.windows(2).map(|w| w[1] - w[0]).collect();
    (0..times.len())
        .map(|i| {
            let gap = gaps.get(i).or(gaps.last()).copied().unwrap_or(1.0);
            (100.0 * gap / speed).round().clamp(2.0, u16::MAX as f64) as u16
        })
        .collect()
}

/// The gauge depths as a figure, a panel per gauge on common axes.
pub fn gauges_png(log: &RunLog) -> Result<Vec<u8>> {
    if log.gauge_names.is_empty() || log.gauges.is_empty() {
        bail!("{}: holds no gauge samples to plot", log.path);
    }
    let end = log.gauges.last().expect("samples").time;
    let top = (log.gauges.iter())
        .flat_map(|s| s.depth.iter().copied())
        .fold(0.0, f64::max);
    let panels: Vec<Panel> = (log.gauge_names.iter().enumerate())
        .map(|(g, name)| Panel {
            title: name.clone(),
            series: vec![Series {
                label: "depth".into(),
                colour: BLUE,
                points: log.gauges.iter().map(|s| (s.time, s.depth[g])).collect(),
            }],
        })
        .collect();
    panels_png(
        &panels,
        0.0..end.max(f64::MIN_POSITIVE),
        0.0..(1.1 * top).max(1e-3),
        ("t (s)", "depth (m)"),
    )
}

/// The wet/dry edge's bed elevation on each run-up line against time, a panel per line,
/// from a run's `runup_lines.csv` (its text; `source` names it in errors).
pub fn runup_png(csv: &str, source: &str) -> Result<Vec<u8>> {
    let mut lines: Vec<(String, Vec<(f64, f64)>)> = Vec::new();
    for (n, row) in csv.lines().enumerate().skip(1) {
        let f: Vec<&str> = row.split(',').collect();
        let number = |c: usize| -> Result<Option<f64>> {
            match f.get(c) {
                Some(&"") => Ok(None),
                Some(v) => v.parse().map(Some).map_err(|_| {
                    anyhow::anyhow!(
                        "{source}:{}: column {}: {v:?} is not a number",
                        n + 1,
                        c + 1
                    )
                }),
                None => bail!("{source}:{}: expected 6 columns", n + 1),
            }
        };
        let (Some(t), name, elevation) = (number(0)?, f[1], number(5)?) else {
            bail!("{source}:{}: no time", n + 1);
        };
        let k = match lines.iter().position(|(l, _)| l == name) {
            Some(k) => k,
            None => {
                lines.push((name.to_string(), Vec::new()));
                lines.len() - 1
            }
        };
        if let Some(b) = elevation {
            lines[k].1.push((t, b));
        }
    }
    let points = || lines.iter().flat_map(|(_, p)| p);
    let Some(end) = points().map(|p| p.0).reduce(f64::max) else {
        bail!("{source}: the water never reached a run-up line");
    };
    let (low, high) =
        (points().map(|p| p.1)).fold((f64::MAX, f64::MIN), |(a, b), v| (a.min(v), b.max(v)));
    let margin = 0.1 * (high - low).max(1e-3);
    let panels: Vec<Panel> = (lines.into_iter())
        .map(|(name, points)| Panel {
            title: format!("{name}: wet/dry edge"),
            series: vec![Series {
                label: "bed elevation at the edge".into(),
                colour: BLUE,
                points,
            }],
        })
        .collect();
    panels_png(
        &panels,
        0.0..end.max(f64::MIN_POSITIVE),
        low - margin..high + margin,
        ("t (s)", "elevation (m)"),
    )
}

#[cfg(test)]
mod tests {
    use super::{frame_delays, runup_png};

    #[test]
    fn the_run_up_figure_reads_the_edge_series_and_says_where_it_is_bad() {
        let csv = "t,line,distance,x,y,elevation\n0,a,,,,\n0.5,a,1,2,3,0.01\n1,a,2,3,3,0.04\n";
        let png = runup_png(csv, "r.csv").unwrap();
        assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
        let e = runup_png("t,line\n0,a,,,,\n", "r.csv")
            .unwrap_err()
            .to_string();
        assert_eq!(e, "r.csv: the water never reached a run-up line");
        let e = runup_png("h\n0,a,1,2,3,x\n", "r.csv")
            .unwrap_err()
            .to_string();
        assert_eq!(e, "r.csv:2: column 6: \"x\" is not a number");
    }

    #[test]
    fn a_frame_shows_until_the_next_at_the_chosen_speed() {
        // 0.5 s apart at double speed is 25 hundredths; the last keeps the gap before it;
        // nothing is shorter than 2.
        assert_eq!(frame_delays(&[0.0, 0.5, 1.5, 2.0], 2.0), [25, 50, 25, 25]);
        assert_eq!(frame_delays(&[0.0, 0.001], 1.0), [2, 2]);
        assert_eq!(frame_delays(&[3.0], 1.0), [100]);
    }
}
