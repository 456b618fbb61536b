//! The MCAP run log, in zstd chunks: particle frames as Foxglove point clouds in
//! protobuf ([`cloud`]), the one copy both Foxglove and swesph read; keyframes as CBOR,
//! exact; gauge samples, diagnostics and the walls' outlines ([`foxglove`]) as JSON with
//! embedded JSON schemas; the scene text, program version and command line as metadata.
//! The messages are here; `schema` holds their JSON schemas, `writer` the recorder and
//! `reader` the reader of that layout, which reads the JSON frames and keyframes of
//! earlier logs too.

pub mod cloud;
pub mod foxglove;
mod reader;
mod schema;
mod writer;

pub use reader::RunLog;
pub use writer::{Recorder, RunInfo};

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use crate::scene::FrameField;

/// The particle frames' channel.
pub const PARTICLES_TOPIC: &str = "/particles";
/// The point gauges' channel.
pub const GAUGES_TOPIC: &str = "/gauges";
/// The line gauges' channel.
pub const LINES_TOPIC: &str = "/lines";
/// The diagnostics' channel.
pub const DIAGNOSTICS_TOPIC: &str = "/diagnostics";
/// The keyframes' channel.
pub const KEYFRAMES_TOPIC: &str = "/keyframes";

/// State of every fluid particle at one time. Read from a log, an array the log's
/// frames do not record (`outputs.fields`) is empty.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct ParticleFrame {
    /// t (s).
    pub time: f64,
    /// Steps taken.
    pub step: u64,
    /// x of each column (m).
    pub x: Vec<f64>,
    /// y of each column (m; 0 in 1-D).
    pub y: Vec<f64>,
    /// Depth d = rho / rho_w (m).
    pub depth: Vec<f64>,
    /// x velocity (m/s).
    pub vx: Vec<f64>,
    /// y velocity (m/s).
    pub vy: Vec<f64>,
    /// h (m).
    pub h: Vec<f64>,
    /// Mass (kg).
    pub mass: Vec<f64>,
    /// Bed elevation b under each particle (E6); 0 on a flat bed. Surface = depth + bed.
    pub bed: Vec<f64>,
}

/// Depth and velocity at every gauge at one time, in the order of the channel's `gauges`
/// metadata.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GaugeSample {
    /// t (s).
    pub time: f64,
    /// Depth at each gauge (m).
    pub depth: Vec<f64>,
    /// x velocity at each gauge (m/s).
    pub vx: Vec<f64>,
    /// y velocity at each gauge (m/s).
    pub vy: Vec<f64>,
}

/// One line gauge at one time: `line` indexes the channel's `lines` metadata, and the
/// arrays run along the line from its first point. Surface = depth + bed; at a dry point
/// it is the bed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LineSample {
    /// t (s).
    pub time: f64,
    /// The line's index in the channel's `lines` metadata.
    pub line: u32,
    /// x of each point (m).
    pub x: Vec<f64>,
    /// y of each point (m).
    pub y: Vec<f64>,
    /// Depth at each point (m).
    pub depth: Vec<f64>,
    /// Water surface at each point (m).
    pub surface: Vec<f64>,
    /// x velocity (m/s).
    pub vx: Vec<f64>,
    /// y velocity (m/s).
    pub vy: Vec<f64>,
}

/// The whole state of a run between two steps, enough to continue it bit for bit: every
/// component of every fluid and wall particle that a step reads before it writes, in
/// table order, the clock, the output schedule, and one section per plugin with state
/// of its own ([`crate::schedule::PluginState`]: the gates opened, the open boundaries'
/// buffers, what the neighbour lists were built from, a user's own). Bed samples and
/// accelerations are made again by the next evaluation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Keyframe {
    /// t (s).
    pub time: f64,
    /// Steps taken.
    pub step: u64,
    /// The last step's dt (s).
    pub dt: f64,
    /// When the next frame is due (s).
    pub next_frame: f64,
    /// When the next gauge sample is due (s).
    pub next_gauge: f64,
    /// When the next keyframe is due (s).
    pub next_keyframe: f64,
    /// Every fluid column, in table order.
    pub fluid: ParticleState,
    /// Every wall particle, in table order.
    pub walls: ParticleState,
    /// Fluid only: the smoothing-length law (E3), scale and cap.
    pub law_scale: Vec<f64>,
    /// Fluid only: the law's cap on h (m).
    pub law_max: Vec<f64>,
    /// Each plugin's state by its name. A keyframe of a swesph before the plugins kept
    /// their own has none: it reads back, but does not resume.
    #[serde(default)]
    pub sections: BTreeMap<String, serde_json::Value>,
    /// The run driver's maxima so far, so that a resumed run's flood maps, run-up and
    /// reach cover the whole run; none in a keyframe written without them.
    #[serde(default)]
    pub inundation: Option<InundationState>,
}

/// What a run has taken in of where the water went (the maxima of `swesph::inundation`).
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub struct InundationState {
    /// Per map cell, in the grid's order: the greatest depth, speed, hazard and surface,
    /// the arrival time and the duration (NaN where never wet).
    pub maps: Vec<[f64; 6]>,
    /// When the maps last took the water in (s).
    pub maps_last: Option<f64>,
    /// Per run-up zone: the highest point reached, (elevation, x, y, time).
    pub runup: Vec<Option<[f64; 4]>>,
    /// Per run-up line: the furthest edge, (distance, x, y, elevation, time).
    pub reach: Vec<Option<[f64; 5]>>,
}

impl PartialEq for InundationState {
    /// The same bits, so that a never-wet cell (NaN) equals itself.
    fn eq(&self, other: &Self) -> bool {
        fn bits<const N: usize>(a: &[[f64; N]]) -> impl Iterator<Item = u64> + '_ {
            a.iter().flatten().map(|v| v.to_bits())
        }
        bits(&self.maps).eq(bits(&other.maps))
            && self.maps_last.map(f64::to_bits) == other.maps_last.map(f64::to_bits)
            && self.runup == other.runup
            && self.reach == other.reach
    }
}

/// Per-particle state, one array per quantity.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct ParticleState {
    /// x (m).
    pub x: Vec<f64>,
    /// y (m).
    pub y: Vec<f64>,
    /// x velocity (m/s).
    pub vx: Vec<f64>,
    /// y velocity (m/s).
    pub vy: Vec<f64>,
    /// Mass (kg).
    pub mass: Vec<f64>,
    /// rho (kg/m^2).
    pub density: Vec<f64>,
    /// h (m).
    pub h: Vec<f64>,
    /// alpha (E4).
    pub alpha: Vec<f64>,
}

/// Conservation and solver figures at one time.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Diagnostics {
    /// t (s).
    pub time: f64,
    /// Steps taken.
    pub step: u64,
    /// The last step's dt (s).
    pub dt: f64,
    /// Fluid mass (kg).
    pub mass: f64,
    /// Fluid momentum, x (kg m/s).
    pub momentum_x: f64,
    /// Fluid momentum, y (kg m/s).
    pub momentum_y: f64,
    /// The most Newton iterations a column took in the last step.
    pub newton_iterations_max: u32,
    /// Columns at the cap on h.
    pub capped_particles: usize,
    /// Neighbour-list rebuilds forced by h outgrowing the lists' skin, since the start.
    pub forced_rebuilds: u64,
    /// Total energy of the fluid, sum of m (|v|^2 / 2 + g (d / 2 + b)): kinetic plus the
    /// potential of a column of depth d standing on a bed at b (J per kg/m^3 of rho_w).
    pub energy: f64,
}

/// Why a log could not be written or read.
#[derive(Debug, thiserror::Error)]
pub enum RecordError {
    /// The file could not be created, written or read.
    #[error("{path}")]
    Io {
        /// The log.
        path: String,
        /// The cause.
        source: std::io::Error,
    },
    /// The MCAP layer failed.
    #[error("{path}")]
    Mcap {
        /// The log.
        path: String,
        /// The cause.
        source: mcap::McapError,
    },
    /// A message could not be decoded.
    #[error("{path}: message {what} is not valid")]
    Json {
        /// The log.
        path: String,
        /// Which message.
        what: String,
        /// The cause.
        source: serde_json::Error,
    },
    /// The log is not laid out as a run log.
    #[error("{path}: {message}")]
    Format {
        /// The log.
        path: String,
        /// What is wrong with it.
        message: String,
    },
}

/// Arrays of one message that must be of one length: the message's name and time, or
/// what differs.
fn one_length(what: &str, time: f64, arrays: &[&[f64]]) -> Result<(), String> {
    match arrays
        .iter()
        .map(|a| a.len())
        .collect::<Vec<_>>()
        .as_slice()
    {
        [first, rest @ ..] if rest.iter().any(|n| n != first) => Err(format!(
            "the {what} at t = {time} s has arrays of different lengths {:?}",
            arrays.iter().map(|a| a.len()).collect::<Vec<_>>()
        )),
        _ => Ok(()),
    }
}

impl ParticleFrame {
    /// Its per-particle arrays: x, y, depth, vx, vy, h, mass, bed.
    fn arrays(&self) -> [&Vec<f64>; 8] {
        [
            &self.x,
            &self.y,
            &self.depth,
            &self.vx,
            &self.vy,
            &self.h,
            &self.mass,
            &self.bed,
        ]
    }

    /// Whether the two frames hold the same particles to the bit (a run on several ranks
    /// against one process's).
    pub fn same_bytes(&self, other: &ParticleFrame) -> bool {
        let bits = |a: &Vec<f64>| a.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
        (self.arrays().iter().zip(other.arrays())).all(|(a, b)| bits(a) == bits(b))
    }

    /// Its arrays are one per particle, or empty where not recorded: the error says
    /// which message is ragged.
    pub fn check(&self) -> Result<(), String> {
        let n = self.x.len();
        let recorded = self.arrays().map(|a| a.as_slice());
        let recorded: Vec<&[f64]> = (recorded.iter().enumerate())
            .filter(|(k, a)| *k < 2 || !a.is_empty() || n == 0)
            .map(|(_, a)| *a)
            .collect();
        one_length("particle frame", self.time, &recorded)
    }

    /// Whether the frame holds `fields` (all of them, for frames made by a simulation);
    /// if not, a line naming what is missing, for `what` to report.
    pub fn require(&self, what: &str, fields: &[FrameField]) -> Result<(), String> {
        let n = self.x.len();
        let missing: Vec<String> = (fields.iter())
            .filter(|f| match f {
                FrameField::Depth => self.depth.len() != n,
                FrameField::Velocity => self.vx.len() != n || self.vy.len() != n,
                FrameField::H => self.h.len() != n,
                FrameField::Mass => self.mass.len() != n,
                FrameField::Bed | FrameField::Surface => self.bed.len() != n,
                FrameField::Speed => false,
            })
            .map(|f| format!("{f:?}"))
            .collect();
        if missing.is_empty() {
            return Ok(());
        }
        Err(format!(
            "{what} needs {} in the frames, which this log's scene left out of \
             outputs.fields",
            missing.join(" and ")
        ))
    }
}

impl GaugeSample {
    /// Its arrays are one per gauge, of the `gauges` the log names.
    pub fn check(&self, gauges: usize) -> Result<(), String> {
        one_length(
            "gauge sample",
            self.time,
            &[&self.depth, &self.vx, &self.vy],
        )?;
        if self.depth.len() != gauges {
            return Err(format!(
                "the gauge sample at t = {} s holds {} gauges, the log names {gauges}",
                self.time,
                self.depth.len()
            ));
        }
        Ok(())
    }
}

impl LineSample {
    /// Its arrays are one per point of the line.
    pub fn check(&self) -> Result<(), String> {
        let arrays = [
            &self.x,
            &self.y,
            &self.depth,
            &self.surface,
            &self.vx,
            &self.vy,
        ];
        one_length("line sample", self.time, &arrays.map(|a| a.as_slice()))
    }
}

impl Keyframe {
    /// Its arrays are one per particle, fluid and walls apart, the law's with the fluid.
    pub fn check(&self) -> Result<(), String> {
        fn state(s: &ParticleState) -> [&[f64]; 8] {
            [
                &s.x, &s.y, &s.vx, &s.vy, &s.mass, &s.density, &s.h, &s.alpha,
            ]
            .map(|a| a.as_slice())
        }
        let fluid = state(&self.fluid);
        let mut with_law = fluid.to_vec();
        with_law.extend([self.law_scale.as_slice(), self.law_max.as_slice()]);
        one_length("keyframe's fluid", self.time, &with_law)?;
        one_length("keyframe's walls", self.time, &state(&self.walls))?;
        // A state the step can take: finite, with positive fluid masses, densities and
        // smoothing lengths (a negative density inverted the density solve's bracket, a
        // panic).
        let names = ["x", "y", "vx", "vy", "mass", "density", "h", "alpha"];
        let mut arrays: Vec<(&str, &str, &[f64])> = Vec::new();
        arrays.extend(names.iter().zip(fluid).map(|(n, a)| ("fluid", *n, a)));
        arrays.push(("fluid", "law_scale", &self.law_scale));
        arrays.push(("fluid", "law_max", &self.law_max));
        arrays.extend(
            names
                .iter()
                .zip(state(&self.walls))
                .map(|(n, a)| ("wall", *n, a)),
        );
        for (kind, name, values) in arrays {
            // A wall particle's mass and density are the step's to set; alpha may be 0.
            let positive =
                kind == "fluid" && ["mass", "density", "h", "law_scale", "law_max"].contains(&name);
            let bad = (values.iter()).position(|&v| !v.is_finite() || (positive && v <= 0.0));
            if let Some(i) = bad {
                return Err(format!(
                    "the keyframe at t = {} s has {name} = {:?} at {kind} particle {i}",
                    self.time, values[i]
                ));
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn frame(time: f64, n: usize) -> ParticleFrame {
        let column = |k: f64| (0..n).map(|i| k * i as f64).collect::<Vec<_>>();
        ParticleFrame {
            time,
            step: (time * 100.0) as u64,
            x: column(time),
            y: column(0.0),
            depth: column(1.0),
            vx: column(2.0),
            vy: column(0.0),
            h: column(0.5),
            mass: column(3.0),
            bed: column(0.0),
        }
    }

    /// Writes 30 frames of 2,000 particles (more than the queue holds) to a fresh log
    /// and ends the recorder with `end`.
    fn record(name: &str, end: impl FnOnce(Recorder)) -> (Vec<ParticleFrame>, RunLog) {
        let dir = std::env::temp_dir().join(format!("swesph-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("run.mcap");
        let info = RunInfo {
            scene_text: "Scene()",
            scene_as_run: "Scene()",
            scene_folder: ".",
            program_version: "test",
            program_plugins: "[]",
            command_line: "test",
            gauge_names: &[],
            line_names: &[],
            frames: cloud::CloudLayout::new(
                &FrameField::DEFAULT,
                crate::scene::Precision::F64,
                glam::DVec2::ZERO,
            ),
        };
        let mut recorder = Recorder::create(&path, &info).unwrap();
        let frames: Vec<ParticleFrame> = (0..30).map(|k| frame(k as f64 * 0.1, 2000)).collect();
        for f in &frames {
            recorder.write_frame(f.clone()).unwrap();
        }
        end(recorder);
        let log = RunLog::read(&path).unwrap();
        std::fs::remove_dir_all(&dir).unwrap();
        // No diagnostics: the frames' steps are not in the log.
        let frames = (frames.into_iter())
            .map(|f| ParticleFrame { step: 0, ..f })
            .collect();
        (frames, log)
    }

    #[test]
    fn the_writer_thread_writes_every_frame_in_order() {
        let (frames, log) = record("finished", |r| r.finish().unwrap());
        assert!(log.truncated.is_none(), "{:?}", log.truncated);
        assert_eq!(log.frames, frames);
    }

    #[test]
    fn a_recorder_dropped_unfinished_still_closes_its_log() {
        let (frames, log) = record("dropped", drop);
        assert!(log.truncated.is_none(), "{:?}", log.truncated);
        assert_eq!(log.frames, frames);
    }
}
