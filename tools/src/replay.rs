//! `swesph replay`: a recorded run back out as CSV and figures.

use std::fmt::Write as _;
use std::path::Path;

use anyhow::{Context, Result, bail};
use plotters::style::colors::BLUE;
use swesph_engine::record::{ParticleFrame, RunLog};

use crate::plot::{Panel, Series, panels_png};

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

/// The fluid particles of a frame, columns `x,y,depth,vx,vy,h,mass,bed`. Numbers are written
/// in Rust's shortest round-trip form, so equal states give equal bytes.
pub fn frame_csv(frame: &ParticleFrame) -> String {
    let mut out = String::from("x,y,depth,vx,vy,h,mass,bed\n");
    for i in 0..frame.x.len() {
        writeln!(
            out,
            "{},{},{},{},{},{},{},{}",
            frame.x[i],
            frame.y[i],
            frame.depth[i],
            frame.vx[i],
            frame.vy[i],
            frame.h[i],
            frame.mass[i],
            frame.bed[i]
        )
        .expect("writing to a String");
    }
    out
}

/// The gauge series: columns `t`, the depth at each gauge under its name, then its
/// velocity as `<name>_vx` and `<name>_vy`.
pub fn gauges_csv(log: &RunLog) -> String {
    let mut out = String::from("t");
    for name in &log.gauge_names {
        write!(out, ",{name}").expect("writing to a String");
    }
    for name in &log.gauge_names {
        write!(out, ",{name}_vx,{name}_vy").expect("writing to a String");
    }
    out.push('\n');
    for sample in &log.gauges {
        write!(out, "{}", sample.time).expect("writing to a String");
        for d in &sample.depth {
            write!(out, ",{d}").expect("writing to a String");
        }
        for (vx, vy) in sample.vx.iter().zip(&sample.vy) {
            write!(out, ",{vx},{vy}").expect("writing to a String");
        }
        out.push('\n');
    }
    out
}

/// The line gauges in long form, one row per point and sample:
/// `t,line,x,y,depth,surface,vx,vy`, with the line by its name.
pub fn lines_csv(log: &RunLog) -> String {
    let mut out = String::from("t,line,x,y,depth,surface,vx,vy\n");
    for sample in &log.lines {
        let name = &log.line_names[sample.line as usize];
        for i in 0..sample.x.len() {
            writeln!(
                out,
                "{},{name},{},{},{},{},{},{}",
                sample.time,
                sample.x[i],
                sample.y[i],
                sample.depth[i],
                sample.surface[i],
                sample.vx[i],
                sample.vy[i]
            )
            .expect("writing to a String");
        }
    }
    out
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
