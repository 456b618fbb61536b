//! `swesph compare`: the library's gauge scores (`swesph::compare`) printed as a table,
//! written as JSON, and drawn, every scored gauge in its own panel over the measured one.

use std::path::PathBuf;

use anyhow::Result;
use clap::Args;
use plotters::style::colors::{BLACK, BLUE};
use swesph::compare::{GaugeScore, Measured, Scoring};
use swesph::engine::record::RunLog;

use crate::plot::{Panel, Series, panels_png};
use crate::replay::write_new;

/// What `swesph compare` scores and writes.
#[derive(Args)]
pub struct CompareArgs {
    run: PathBuf,
    /// Measured depths: tab-separated, gauge names on line 1, units on line 2, then
    /// rows of t and one depth per gauge (0 = no reading yet); with --columns, rows
    /// only.
    measured: PathBuf,
    /// The measured file has no header lines: these are its gauges, in column order
    /// after the time (e.g. --columns g5,g7,g9).
    #[arg(long, value_delimiter = ',')]
    columns: Option<Vec<String>>,
    /// Multiplies every measured value (0.01 for centimetres).
    #[arg(long, default_value_t = 1.0)]
    scale: f64,
    /// Score the water-level anomaly (depth minus the gauge's depth at t = 0) against a
    /// measured water level, as tide gauges over still water record it.
    #[arg(long)]
    anomaly: bool,
    /// Score only readings from this time (s).
    #[arg(long, requires = "to")]
    from: Option<f64>,
    /// Score only readings up to this time (s).
    #[arg(long, requires = "from")]
    to: Option<f64>,
    /// Rise above its initial depth that marks the wave's arrival at a simulated gauge
    /// (m).
    #[arg(long, default_value_t = 0.005)]
    rise: f64,
    /// Draw simulated against measured depth, every gauge on one figure.
    #[arg(long)]
    png: Option<PathBuf>,
    /// Write the scores as JSON.
    #[arg(long)]
    json: Option<PathBuf>,
    /// Replace existing output files.
    #[arg(long)]
    force: bool,
}

/// Scores the run, prints the table and writes what the arguments ask for.
pub fn compare(args: &CompareArgs) -> Result<()> {
    if !(args.rise.is_finite() && args.rise > 0.0) {
        anyhow::bail!("--rise must be a positive depth (m), got {}", args.rise);
    }
    if !(args.scale.is_finite() && args.scale != 0.0) {
        anyhow::bail!("--scale must be a non-zero number, got {}", args.scale);
    }
    let window = args.from.zip(args.to);
    if let Some((from, to)) = window
        && !(from.is_finite() && to.is_finite() && from < to)
    {
        anyhow::bail!("--from must come before --to, got {from} and {to}");
    }
    let scoring = swesph::compare::Scoring {
        rise: args.rise,
        anomaly: args.anomaly,
        window,
    };
    let log = RunLog::read(&args.run)?;
    let measured = match &args.columns {
        Some(names) => swesph::compare::Measured::read_columns(&args.measured, names)?,
        None => swesph::compare::Measured::read(&args.measured)?,
    }
    .scaled(args.scale);
    let scores = swesph::compare::score(&log, &measured, &scoring)?;
    print!("{}", swesph::compare::table(&scores));
    if let Some(path) = &args.json {
        write_new(
            path,
            serde_json::to_string_pretty(&scores)? + "\n",
            args.force,
        )?;
        println!("wrote {}", path.display());
    }
    if let Some(path) = &args.png {
        write_new(path, plot(&log, &measured, &scores, &scoring)?, args.force)?;
        println!("wrote {}", path.display());
    }
    Ok(())
}

/// Every scored gauge in its own panel: the measured depth from its arrival (the
/// measured level over the window, for an anomaly) and the simulated one over the run.
pub fn plot(
    log: &RunLog,
    measured: &Measured,
    scores: &[GaugeScore],
    scoring: &Scoring,
) -> Result<Vec<u8>> {
    let end = log.gauges.last().expect("samples").time;
    let (from, to) = match (scoring.anomaly, scoring.window) {
        (_, Some((from, to))) => (from, to.min(end)),
        (true, None) => (0.0, end),
        (false, None) => (f64::NEG_INFINITY, end),
    };
    let panels: Vec<Panel> = (scores.iter())
        .map(|score| {
            let m = measured
                .names
                .iter()
                .position(|n| *n == score.gauge)
                .expect("scored");
            let g = log
                .gauge_names
                .iter()
                .position(|n| *n == score.gauge)
                .expect("scored");
            let start = if scoring.anomaly {
                from
            } else {
                score.arrival_measured.max(from)
            };
            let readings = (measured.time.iter().zip(&measured.depth[m]))
                .filter(|&(&t, _)| t >= start && t <= to)
                .map(|(&t, &d)| (t, d))
                .collect();
            let datum = if scoring.anomaly {
                log.gauges[0].depth[g]
            } else {
                0.0
            };
            Panel {
                title: format!(
                    "{}: A_s = {:.3}, P_s = {:.3}",
                    score.gauge, score.a_s, score.p_s
                ),
                series: vec![
                    Series {
                        label: "measured".into(),
                        colour: BLACK,
                        points: readings,
                    },
                    Series {
                        label: "simulated".into(),
                        colour: BLUE,
                        points: (log.gauges.iter())
                            .filter(|s| s.time >= from && s.time <= to)
                            .map(|s| (s.time, s.depth[g] - datum))
                            .collect(),
                    },
                ],
            }
        })
        .collect();
    let values = || {
        panels
            .iter()
            .flat_map(|p| &p.series)
            .flat_map(|s| &s.points)
    };
    let top = values().map(|p| p.1).fold(0.0, f64::max);
    let bottom = values().map(|p| p.1).fold(0.0, f64::min);
    let margin = 0.1 * (top - bottom);
    let label = if scoring.anomaly {
        "water level (m)"
    } else {
        "depth (m)"
    };
    let low = if bottom < 0.0 { bottom - margin } else { 0.0 };
    panels_png(
        &panels,
        from.max(0.0)..to,
        low..top + margin,
        ("t (s)", label),
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use swesph::compare::score;
    use swesph::engine::record::GaugeSample;

    #[test]
    fn the_figure_is_a_png() {
        let log = RunLog {
            gauge_names: vec!["G".into()],
            gauges: (0..=30)
                .map(|i| GaugeSample {
                    time: i as f64 * 0.1,
                    depth: vec![if i < 13 { 0.02 } else { 0.11 }],
                    vx: vec![0.0],
                    vy: vec![0.0],
                })
                .collect(),
            ..RunLog::default()
        };
        let time: Vec<f64> = (0..=80).map(|i| i as f64 * 0.05).collect();
        let measured = Measured {
            names: vec!["G".into()],
            depth: vec![
                time.iter()
                    .map(|&t| if t < 1.0 { 0.0 } else { 0.1 })
                    .collect(),
            ],
            time,
        };
        for scoring in [
            Scoring::depth(0.005),
            Scoring {
                rise: 0.01,
                anomaly: true,
                window: Some((0.5, 2.0)),
            },
        ] {
            let scores = score(&log, &measured, &scoring).unwrap();
            assert_eq!(scores.len(), 1);
            let png = plot(&log, &measured, &scores, &scoring).unwrap();
            assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
        }
    }
}
