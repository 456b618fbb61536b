//! A run's progress where its user sees it: a bar with the elapsed time and an ETA on a
//! terminal, and, where stderr is a file (a batch job's log), a line `progress: ...`
//! each time another 5 % of the simulated time is done.

use std::io::IsTerminal;
use std::sync::{Arc, Mutex};
use std::time::Instant;

use indicatif::{ProgressBar, ProgressStyle};
use swesph::run::{Progress, RunProgress};

/// The share of the simulated time between two lines of a batch log.
const LINE_EVERY: f64 = 0.05;

/// Seconds as h:mm:ss.
pub fn hms(seconds: f64) -> String {
    let s = seconds.max(0.0).round() as u64;
    format!("{}:{:02}:{:02}", s / 3600, s / 60 % 60, s % 60)
}

/// The batch log's line for `p`, `elapsed` seconds into the run.
pub fn line(p: &RunProgress, elapsed: f64) -> String {
    let done = p.done();
    let rate = p.particle_steps as f64 / elapsed.max(1e-9);
    let eta = if done > 0.0 {
        hms(elapsed * (1.0 - done) / done)
    } else {
        "unknown".into()
    };
    format!(
        "progress: t = {:.3} of {:.3} s ({:.0} %), {} steps, {rate:.3e} particle-steps/s, {} elapsed, eta {eta}",
        p.time,
        p.end,
        100.0 * done,
        p.steps,
        hms(elapsed)
    )
}

/// What shows the progress, and the bar to clear (or to print above) once the run
/// ends; the bar draws nothing where stderr is not a terminal.
pub fn shown() -> (Progress, ProgressBar) {
    let bar = ProgressBar::new(0);
    bar.set_style(
        ProgressStyle::with_template(
            "{bar:40} t = {msg} s, {elapsed_precise} elapsed, eta {eta_precise}",
        )
        .expect("valid template"),
    );
    let started = Instant::now();
    let progress: Progress = if std::io::stderr().is_terminal() {
        let shown = bar.clone();
        let ms = |t: f64| (t * 1e3).round() as u64;
        Arc::new(move |p: &RunProgress| {
            shown.set_length(ms(p.end - p.start));
            shown.set_position(ms(p.time - p.start));
            shown.set_message(format!("{:.3}", p.time));
        })
    } else {
        let next = Mutex::new(LINE_EVERY);
        Arc::new(move |p: &RunProgress| {
            let mut next = next.lock().expect("not poisoned");
            if p.done() >= *next - 1e-12 {
                eprintln!("{}", line(p, started.elapsed().as_secs_f64()));
                while *next <= p.done() + 1e-12 {
                    *next += LINE_EVERY;
                }
            }
        })
    };
    (progress, bar)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_line_gives_the_time_the_rate_and_the_eta_in_hours() {
        let p = RunProgress {
            time: 7.5,
            start: 5.0,
            end: 15.0,
            steps: 1200,
            particle_steps: 12_000_000,
        };
        assert_eq!(hms(3725.4), "1:02:05");
        assert_eq!(
            line(&p, 4000.0),
            "progress: t = 7.500 of 15.000 s (25 %), 1200 steps, 3.000e3 particle-steps/s, \
             1:06:40 elapsed, eta 3:20:00"
        );
    }
}
