//! A run's point gauges against a measured series, scored per gauge by the accuracy
//! figures of E10 (A_s, P_s), the wave's arrival time and its peak depth.

use std::fmt::Write as _;
use std::path::Path;

use anyhow::{Context, Result, bail};
use serde::Serialize;
use swesph_engine::record::RunLog;

/// Measured depth series: a tab-separated table whose first line names the gauges (after
/// the time column), whose second line gives units, and whose rows are t, then the depth
/// at each gauge (m). A gauge that reads exactly 0 has no reading yet.
#[derive(Debug, Clone, PartialEq)]
pub struct Measured {
    /// The gauges, in column order.
    pub names: Vec<String>,
    /// Times of the readings (s).
    pub time: Vec<f64>,
    /// `depth[g][i]`: gauge g at `time[i]`.
    pub depth: Vec<Vec<f64>>,
}

impl Measured {
    /// Reads a table with two header lines (names, units); errors name the line and column.
    pub fn read(path: &Path) -> Result<Self> {
        let p = path.display();
        let text = std::fs::read_to_string(path).with_context(|| format!("{p}: cannot read"))?;
        let mut lines = text.lines();
        let header = lines.next().with_context(|| format!("{p}: is empty"))?;
        let names: Vec<String> = header
            .split('\t')
            .skip(1)
            .map(|n| n.trim().into())
            .collect();
        if names.is_empty() || names.iter().any(String::is_empty) {
            bail!(
                "{p}:1: the first line must name the gauges, tab-separated after the time column"
            );
        }
        lines
            .next()
            .with_context(|| format!("{p}: has no units line"))?;
        let mut measured = Measured {
            depth: vec![Vec::new(); names.len()],
            names,
            time: Vec::new(),
        };
        for (i, line) in lines.enumerate().filter(|(_, l)| !l.trim().is_empty()) {
            let number = i + 3;
            let fields: Vec<&str> = line.split('\t').collect();
            if fields.len() != measured.names.len() + 1 {
                bail!(
                    "{p}:{number}: {} fields, expected {} (t and {} gauges)",
                    fields.len(),
                    measured.names.len() + 1,
                    measured.names.len()
                );
            }
            measured.push_row(&fields, &format!("{p}:{number}"))?;
        }
        measured.check_length(&p.to_string())?;
        Ok(measured)
    }

    /// Reads a table without header lines, as tide-gauge records come: rows of t and one
    /// value per gauge separated by spaces, tabs or commas, the gauges named by `names`.
    pub fn read_columns(path: &Path, names: &[String]) -> Result<Self> {
        let p = path.display();
        let text = std::fs::read_to_string(path).with_context(|| format!("{p}: cannot read"))?;
        let mut measured = Measured {
            depth: vec![Vec::new(); names.len()],
            names: names.to_vec(),
            time: Vec::new(),
        };
        for (i, line) in text.lines().enumerate() {
            let fields: Vec<&str> = (line.split(|c: char| c.is_whitespace() || c == ','))
                .filter(|f| !f.is_empty())
                .collect();
            if fields.is_empty() {
                continue;
            }
            if fields.len() != names.len() + 1 {
                bail!(
                    "{p}:{}: {} fields, expected {} (t and the gauges {names:?})",
                    i + 1,
                    fields.len(),
                    names.len() + 1
                );
            }
            measured.push_row(&fields, &format!("{p}:{}", i + 1))?;
        }
        measured.check_length(&p.to_string())?;
        Ok(measured)
    }

    /// Appends a row of t and one value per gauge; `at` names the file and line.
    fn push_row(&mut self, fields: &[&str], at: &str) -> Result<()> {
        let values: Vec<f64> = (fields.iter().enumerate())
            .map(|(c, f)| {
                (f.trim().parse::<f64>().ok().filter(|v| v.is_finite()))
                    .with_context(|| format!("{at}: column {}: {f:?} is not a number", c + 1))
            })
            .collect::<Result<_>>()?;
        if self.time.last().is_some_and(|&t| values[0] <= t) {
            bail!("{at}: time {} does not follow the row before", values[0]);
        }
        self.time.push(values[0]);
        for (g, &v) in values[1..].iter().enumerate() {
            self.depth[g].push(v);
        }
        Ok(())
    }

    fn check_length(&self, p: &str) -> Result<()> {
        if self.time.len() < 2 {
            bail!("{p}: needs at least two rows of readings");
        }
        Ok(())
    }

    /// Every reading multiplied by `scale` (0.01 for centimetres).
    pub fn scaled(mut self, scale: f64) -> Self {
        self.depth.iter_mut().flatten().for_each(|v| *v *= scale);
        self
    }
}

/// What is scored.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Scoring {
    /// The rise above its start that marks a wave's arrival (m).
    pub rise: f64,
    /// Score the water-level anomaly, the depth minus the gauge's depth at t = 0, against
    /// a measured level (a tide gauge's record over still water), rather than depth.
    /// The readings count from t = 0 (or the window's start), not from the first
    /// non-zero one, and the measured arrival is its first rise by `rise`.
    pub anomaly: bool,
    /// Only readings at times in [from, to] count.
    pub window: Option<(f64, f64)>,
}

impl Scoring {
    /// Depth against measured depth from the measured arrival on.
    pub fn depth(rise: f64) -> Self {
        Self {
            rise,
            anomaly: false,
            window: None,
        }
    }

    fn counts(&self, t: f64) -> bool {
        self.window.is_none_or(|(from, to)| t >= from && t <= to)
    }
}

/// One gauge's scores, over the measured readings from the wave's arrival (the first
/// non-zero reading) to the end of the shorter series.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct GaugeScore {
    /// The gauge's name, in both the run and the record.
    pub gauge: String,
    /// Time of the first measured reading (s).
    pub arrival_measured: f64,
    /// First time the simulated depth rises `rise` above its initial value; 0 for a
    /// gauge wet from the start.
    pub arrival_simulated: Option<f64>,
    /// The largest measured depth (or level) over the window (m).
    pub peak_measured: f64,
    /// The largest simulated one (m).
    pub peak_simulated: f64,
    /// A_s = sqrt(sum d_sim^2 / sum d_exp^2), 1 is perfect (E10).
    pub a_s: f64,
    /// P_s = sqrt(sum (d_sim - d_exp)^2 / sum d_exp^2), 0 is perfect (E10).
    pub p_s: f64,
    /// Measured readings scored.
    pub readings: usize,
}

impl GaugeScore {
    /// Simulated minus measured arrival (s); none where the wave never arrived in the run.
    pub fn arrival_error(&self) -> Option<f64> {
        self.arrival_simulated.map(|t| t - self.arrival_measured)
    }

    /// Relative error of the peak depth.
    pub fn peak_error(&self) -> f64 {
        self.peak_simulated / self.peak_measured - 1.0
    }
}

/// A run's series of one gauge, linearly interpolated in time, less `datum`.
struct Simulated<'a> {
    log: &'a RunLog,
    gauge: usize,
    datum: f64,
}

impl Simulated<'_> {
    fn at(&self, t: f64) -> f64 {
        self.depth_at(t) - self.datum
    }

    fn depth_at(&self, t: f64) -> f64 {
        let samples = &self.log.gauges;
        let i = samples
            .partition_point(|s| s.time <= t)
            .clamp(1, samples.len() - 1);
        let (a, b) = (&samples[i - 1], &samples[i]);
        let w = ((t - a.time) / (b.time - a.time)).clamp(0.0, 1.0);
        a.depth[self.gauge] + w * (b.depth[self.gauge] - a.depth[self.gauge])
    }

    fn arrival(&self, rise: f64) -> Option<f64> {
        let start = self.log.gauges[0].depth[self.gauge];
        (self.log.gauges.iter())
            .find(|s| s.depth[self.gauge] > start + rise)
            .map(|s| s.time)
    }
}

/// Scores every measured gauge that the run also has, in the measured order.
pub fn score(log: &RunLog, measured: &Measured, scoring: &Scoring) -> Result<Vec<GaugeScore>> {
    let rise = scoring.rise;
    if log.gauges.len() < 2 {
        bail!("{}: holds fewer than two gauge samples", log.path);
    }
    let end = log.gauges.last().expect("samples").time;
    let mut scores = Vec::new();
    for (m, name) in measured.names.iter().enumerate() {
        let Some(gauge) = log.gauge_names.iter().position(|n| n == name) else {
            continue;
        };
        let datum = if scoring.anomaly {
            log.gauges[0].depth[gauge]
        } else {
            0.0
        };
        let simulated = Simulated { log, gauge, datum };
        let depth = &measured.depth[m];
        let (first, arrival_measured, arrival_simulated) = if scoring.anomaly {
            let start = depth[0];
            let Some(arrival) = (depth.iter().zip(&measured.time))
                .find(|&(&d, &t)| d > start + rise && scoring.counts(t))
                .map(|(_, &t)| t)
            else {
                bail!("measured gauge {name} never rises {rise} above its start");
            };
            (0, arrival, simulated.arrival(rise))
        } else {
            let Some(first) = depth.iter().position(|&d| d != 0.0) else {
                bail!("measured gauge {name} has no reading");
            };
            if first == 0 {
                (0, 0.0, Some(0.0))
            } else {
                (first, measured.time[first], simulated.arrival(rise))
            }
        };
        let (mut sim2, mut exp2, mut diff2) = (0.0, 0.0, 0.0);
        let (mut peak_measured, mut peak_simulated, mut readings) = (0.0_f64, 0.0_f64, 0);
        let counted = (first..depth.len())
            .take_while(|&i| measured.time[i] <= end)
            .filter(|&i| scoring.counts(measured.time[i]));
        for i in counted {
            let (d_exp, d_sim) = (depth[i], simulated.at(measured.time[i]));
            sim2 += d_sim * d_sim;
            exp2 += d_exp * d_exp;
            diff2 += (d_sim - d_exp) * (d_sim - d_exp);
            peak_measured = peak_measured.max(d_exp);
            peak_simulated = peak_simulated.max(d_sim);
            readings += 1;
        }
        if readings == 0 {
            bail!(
                "gauge {name}: no measured reading from {} s to the run's end at {end} s{}",
                measured.time[first],
                scoring
                    .window
                    .map_or(String::new(), |(a, b)| format!(" within {a}-{b} s"))
            );
        }
        scores.push(GaugeScore {
            gauge: name.clone(),
            arrival_measured,
            arrival_simulated,
            peak_measured,
            peak_simulated,
            a_s: (sim2 / exp2).sqrt(),
            p_s: (diff2 / exp2).sqrt(),
            readings,
        });
    }
    if scores.is_empty() {
        bail!(
            "{}: none of its gauges {:?} is among the measured {:?}",
            log.path,
            log.gauge_names,
            measured.names
        );
    }
    Ok(scores)
}

/// The scores as a Markdown table.
pub fn table(scores: &[GaugeScore]) -> String {
    let mut out = String::from(
        "| gauge | A_s | P_s | arrival measured (s) | arrival error (s) | peak measured (m) | peak simulated (m) | peak error |\n\
         |---|---|---|---|---|---|---|---|\n",
    );
    for s in scores {
        let arrival = s
            .arrival_error()
            .map_or("never".to_string(), |e| format!("{e:+.2}"));
        writeln!(
            out,
            "| {} | {:.3} | {:.3} | {:.2} | {arrival} | {:.3} | {:.3} | {:+.1} % |",
            s.gauge,
            s.a_s,
            s.p_s,
            s.arrival_measured,
            s.peak_measured,
            s.peak_simulated,
            100.0 * s.peak_error()
        )
        .expect("writing to a String");
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use swesph_engine::record::GaugeSample;

    /// A log whose one gauge "G" reads `depth(t)` every 0.1 s to 3 s.
    fn log_of(depth: impl Fn(f64) -> f64) -> RunLog {
        RunLog {
            path: "test.mcap".into(),
            gauge_names: vec!["G".into()],
            gauges: (0..=30)
                .map(|i| {
                    let t = i as f64 * 0.1;
                    GaugeSample {
                        time: t,
                        depth: vec![depth(t)],
                        vx: vec![0.0],
                        vy: vec![0.0],
                    }
                })
                .collect(),
            ..RunLog::default()
        }
    }

    /// Measured: no reading before 1 s, then 0.1 m, every 0.05 s to 4 s.
    fn measured() -> Measured {
        let time: Vec<f64> = (0..=80).map(|i| i as f64 * 0.05).collect();
        let depth = time
            .iter()
            .map(|&t| if t < 1.0 { 0.0 } else { 0.1 })
            .collect();
        Measured {
            names: vec!["G".into(), "elsewhere".into()],
            depth: vec![depth, vec![0.3; time.len()]],
            time,
        }
    }

    #[test]
    fn scores_count_from_the_measured_arrival_to_the_end_of_the_run() {
        // 10 % too deep after an arrival 0.3 s late, on a 0.02 m film.
        let log = log_of(|t| if t < 1.3 { 0.02 } else { 0.11 });
        let scores = score(&log, &measured(), &Scoring::depth(0.005)).unwrap();
        assert_eq!(scores.len(), 1, "only the gauge both have");
        let s = &scores[0];
        assert_eq!(s.readings, 41, "1.00 to 3.00 s");
        assert!((s.arrival_error().unwrap() - 0.3).abs() < 1e-12);
        assert!((s.peak_error() - 0.1).abs() < 1e-12);
        // Five readings (1.00-1.20 s) still see the film, 0.02 against 0.1; the one at
        // 1.25 s is halfway up the simulated rise (0.065); the other 35 read 0.11.
        let exp2 = 41.0 * 0.01;
        let sim2 = 5.0 * 0.02f64.powi(2) + 0.065f64.powi(2) + 35.0 * 0.11f64.powi(2);
        let diff2 = 5.0 * 0.08f64.powi(2) + 0.035f64.powi(2) + 35.0 * 0.01f64.powi(2);
        let (a_s, p_s) = ((sim2 / exp2).sqrt(), (diff2 / exp2).sqrt());
        assert!(
            (s.a_s - a_s).abs() < 1e-9 && (s.p_s - p_s).abs() < 1e-9,
            "{s:?}"
        );
    }

    #[test]
    fn a_wave_that_never_comes_has_no_arrival() {
        let scores = score(&log_of(|_| 0.02), &measured(), &Scoring::depth(0.005)).unwrap();
        assert_eq!(scores[0].arrival_simulated, None);
        assert!(table(&scores).contains("| never |"));
    }

    #[test]
    fn measured_files_name_the_line_and_column_of_a_bad_value() {
        let dir = std::env::temp_dir().join(format!("swesph-measured-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("m.txt");
        std::fs::write(
            &path,
            "\tG1\tG2\nt (s)\th (m)\th (m)\n0\t0\t0.4\n0.01\t0\tx\n",
        )
        .unwrap();
        let e = Measured::read(&path).unwrap_err().to_string();
        assert!(
            e.ends_with("m.txt:4: column 3: \"x\" is not a number"),
            "{e}"
        );
        std::fs::write(&path, "\tG1\nt (s)\th (m)\n0\t0\n0\t0.1\n").unwrap();
        let e = Measured::read(&path).unwrap_err().to_string();
        assert!(
            e.ends_with("m.txt:4: time 0 does not follow the row before"),
            "{e}"
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn an_anomaly_is_scored_from_the_start_of_the_window_against_a_level() {
        // A gauge over 0.5 m of still water that rises by 0.02 m from 1 s; the record is
        // the level itself, 0 then 0.02 from 1.1 s: a tenth of a second late.
        let log = log_of(|t| if t < 1.0 { 0.5 } else { 0.52 });
        let mut m = measured();
        m.depth[0] = (m.time.iter())
            .map(|&t| if t < 1.1 { 0.0 } else { 0.02 })
            .collect();
        let scoring = Scoring {
            rise: 0.01,
            anomaly: true,
            window: Some((0.5, 2.0)),
        };
        let s = &score(&log, &m, &scoring).unwrap()[0];
        assert_eq!(s.readings, 31, "0.50 to 2.00 s");
        assert!((s.arrival_measured - 1.1).abs() < 1e-12);
        assert!((s.arrival_error().unwrap() + 0.1).abs() < 1e-12);
        assert!((s.peak_simulated - 0.02).abs() < 1e-12 && s.peak_error().abs() < 1e-12);
        // Readings at 1.00 and 1.05 s see 0.02 against 0, the one at 0.95 s halfway up the
        // simulated rise (sampled every 0.1 s): sum (d_sim - d_exp)^2 = 2.25 (0.02)^2 over
        // sum d_exp^2 = 19 (0.02)^2 (1.10 to 2.00 s).
        assert!((s.p_s - (2.25f64 / 19.0).sqrt()).abs() < 1e-9, "{s:?}");
    }

    #[test]
    fn headerless_records_read_by_column_and_scale() {
        let dir = std::env::temp_dir().join(format!("swesph-columns-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("m.txt");
        let names = ["a".to_string(), "b".to_string()];
        std::fs::write(&path, "0.0 1.0 2.0\n\n0.05  3.0\t-4.0\n").unwrap();
        let m = Measured::read_columns(&path, &names).unwrap().scaled(0.01);
        assert_eq!(m.time, vec![0.0, 0.05]);
        assert_eq!(m.depth, vec![vec![0.01, 0.03], vec![0.02, -0.04]]);
        std::fs::write(&path, "0.0 1.0 2.0\n0.05 3.0\n").unwrap();
        let e = Measured::read_columns(&path, &names)
            .unwrap_err()
            .to_string();
        assert!(
            e.ends_with("m.txt:2: 2 fields, expected 3 (t and the gauges [\"a\", \"b\"])"),
            "{e}"
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
