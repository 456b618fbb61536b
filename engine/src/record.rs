//! The MCAP run log: particle frames, gauge samples and diagnostics as JSON messages
//! with embedded JSON schemas, the same frames in Foxglove's well-known types
//! ([`foxglove`]), and the scene text, program version and command line as metadata.
//! Both the writer and the reader of that layout live here.

pub mod foxglove;

use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufWriter;
use std::path::Path;
use std::sync::mpsc::{SyncSender, sync_channel};
use std::thread::JoinHandle;

use mcap::records::{MessageHeader, Metadata};
use serde::{Deserialize, Serialize};

pub const PARTICLES_TOPIC: &str = "/particles";
pub const GAUGES_TOPIC: &str = "/gauges";
pub const LINES_TOPIC: &str = "/lines";
pub const DIAGNOSTICS_TOPIC: &str = "/diagnostics";
pub const KEYFRAMES_TOPIC: &str = "/keyframes";

/// State of every fluid particle at one time.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ParticleFrame {
    pub time: f64,
    pub step: u64,
    pub x: Vec<f64>,
    pub y: Vec<f64>,
    pub depth: Vec<f64>,
    pub vx: Vec<f64>,
    pub vy: Vec<f64>,
    pub h: Vec<f64>,
    pub mass: Vec<f64>,
    /// Bed elevation b under each particle (E6); 0 on a flat bed. Surface = depth + bed.
    pub bed: Vec<f64>,
}

/// Depth and velocity at every gauge at one time, in the order of the channel's `gauges`
/// metadata.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GaugeSample {
    pub time: f64,
    pub depth: Vec<f64>,
    pub vx: Vec<f64>,
    pub vy: Vec<f64>,
}

/// One line gauge at one time: `line` indexes the channel's `lines` metadata, and the
/// arrays run along the line from its first point. Surface = depth + bed; at a dry point
/// it is the bed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LineSample {
    pub time: f64,
    pub line: u32,
    pub x: Vec<f64>,
    pub y: Vec<f64>,
    pub depth: Vec<f64>,
    pub surface: Vec<f64>,
    pub vx: Vec<f64>,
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
    pub time: f64,
    pub step: u64,
    pub dt: f64,
    pub next_frame: f64,
    pub next_gauge: f64,
    pub next_keyframe: f64,
    pub fluid: ParticleState,
    pub walls: ParticleState,
    /// Fluid only: the smoothing-length law (E3), scale and cap.
    pub law_scale: Vec<f64>,
    pub law_max: Vec<f64>,
    /// Each plugin's state by its name. A keyframe of a swesph before the plugins kept
    /// their own has none: it reads back, but does not resume.
    #[serde(default)]
    pub sections: BTreeMap<String, serde_json::Value>,
}

/// Per-particle state, one array per quantity.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct ParticleState {
    pub x: Vec<f64>,
    pub y: Vec<f64>,
    pub vx: Vec<f64>,
    pub vy: Vec<f64>,
    pub mass: Vec<f64>,
    pub density: Vec<f64>,
    pub h: Vec<f64>,
    pub alpha: Vec<f64>,
}

/// Conservation and solver figures at one time.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Diagnostics {
    pub time: f64,
    pub step: u64,
    pub dt: f64,
    pub mass: f64,
    pub momentum_x: f64,
    pub momentum_y: f64,
    pub newton_iterations_max: u32,
    pub capped_particles: usize,
    /// Neighbour-list rebuilds forced by h outgrowing the lists' skin, since the start.
    pub forced_rebuilds: u64,
    /// Total energy of the fluid, sum of m (|v|^2 / 2 + g (d / 2 + b)): kinetic plus the
    /// potential of a column of depth d standing on a bed at b (J per kg/m^3 of rho_w).
    pub energy: f64,
}

fn array_schema(title: &str, numbers: &[&str], integers: &[&str]) -> String {
    let mut props = serde_json::Map::new();
    for n in numbers {
        props.insert(
            n.to_string(),
            serde_json::json!({"type": "array", "items": {"type": "number"}}),
        );
    }
    for n in integers {
        props.insert(n.to_string(), serde_json::json!({"type": "integer"}));
    }
    props.insert("time".into(), serde_json::json!({"type": "number"}));
    let mut required: Vec<&str> = numbers.iter().chain(integers).copied().collect();
    required.push("time");
    serde_json::json!({
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "title": title,
        "type": "object",
        "properties": props,
        "required": required,
    })
    .to_string()
}

fn particle_schema() -> String {
    array_schema(
        "swesph.ParticleFrame",
        &["x", "y", "depth", "vx", "vy", "h", "mass", "bed"],
        &["step"],
    )
}

fn gauge_schema() -> String {
    array_schema("swesph.GaugeSample", &["depth", "vx", "vy"], &[])
}

fn line_schema() -> String {
    array_schema(
        "swesph.LineSample",
        &["x", "y", "depth", "surface", "vx", "vy"],
        &["line"],
    )
}

fn keyframe_schema() -> String {
    let numbers = serde_json::json!({"type": "array", "items": {"type": "number"}});
    let state = serde_json::json!({
        "type": "object",
        "properties": {
            "x": numbers, "y": numbers, "vx": numbers, "vy": numbers,
            "mass": numbers, "density": numbers, "h": numbers, "alpha": numbers,
        },
        "required": ["x", "y", "vx", "vy", "mass", "density", "h", "alpha"],
    });
    let number = serde_json::json!({"type": "number"});
    let integer = serde_json::json!({"type": "integer"});
    serde_json::json!({
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "title": "swesph.Keyframe",
        "type": "object",
        "properties": {
            "time": number, "step": integer, "dt": number,
            "next_frame": number, "next_gauge": number, "next_keyframe": number,
            "fluid": state, "walls": state,
            "law_scale": numbers, "law_max": numbers,
            "sections": {
                "type": "object",
                "description": "each plugin's own state, by the plugin's name",
                "additionalProperties": true,
            },
        },
        "required": ["time", "step", "dt", "next_frame", "next_gauge", "next_keyframe",
                     "fluid", "walls", "law_scale", "law_max", "sections"],
    })
    .to_string()
}

fn diagnostics_schema() -> String {
    let number = serde_json::json!({"type": "number"});
    let integer = serde_json::json!({"type": "integer"});
    serde_json::json!({
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "title": "swesph.Diagnostics",
        "type": "object",
        "properties": {
            "time": number, "step": integer, "dt": number, "mass": number,
            "momentum_x": number, "momentum_y": number,
            "newton_iterations_max": integer, "capped_particles": integer,
            "forced_rebuilds": integer, "energy": number,
        },
        "required": ["time", "step", "dt", "mass", "momentum_x", "momentum_y",
                     "newton_iterations_max", "capped_particles", "forced_rebuilds",
                     "energy"],
    })
    .to_string()
}

#[derive(Debug, thiserror::Error)]
pub enum RecordError {
    #[error("{path}")]
    Io {
        path: String,
        source: std::io::Error,
    },
    #[error("{path}")]
    Mcap {
        path: String,
        source: mcap::McapError,
    },
    #[error("{path}: message {what} is not valid")]
    Json {
        path: String,
        what: String,
        source: serde_json::Error,
    },
    #[error("{path}: {message}")]
    Format { path: String, message: String },
}

/// What a log records about how it was made.
pub struct RunInfo<'a> {
    pub scene_text: &'a str,
    /// The scene as run, overrides applied, and the folder its rasters are read from:
    /// what `swesph resume` rebuilds it from.
    pub scene_as_run: &'a str,
    pub scene_folder: &'a str,
    pub program_version: &'a str,
    pub command_line: &'a str,
    pub gauge_names: &'a [String],
    pub line_names: &'a [String],
}

/// Messages waiting for the writer thread at most: a few frames.
const QUEUED_MESSAGES: usize = 8;

/// A message body, encoded as JSON by the writer thread.
trait Body: Send {
    fn json(&self) -> Vec<u8>;
}

impl<T: Serialize + Send> Body for T {
    fn json(&self) -> Vec<u8> {
        serde_json::to_vec(self).expect("plain data serialises")
    }
}

/// Writes a run log. Messages are handed, as they are, to a thread of the recorder's
/// own, which encodes them as JSON, writes them and compresses the log's chunks, so the
/// step goes on meanwhile. The log's bytes do not depend on it: one thread writes the
/// messages in the order they were made.
pub struct Recorder {
    path: String,
    queue: Option<SyncSender<(MessageHeader, Box<dyn Body>)>>,
    /// Writes every message it is handed, then closes the log with its summary and index
    /// once the queue is dropped; stops at the first error and returns it.
    writing: Option<JoinHandle<Result<(), mcap::McapError>>>,
    particles: u16,
    gauges: u16,
    lines: u16,
    diagnostics: u16,
    keyframes: u16,
    cloud: u16,
    bed: u16,
    walls: u16,
    sequence: u32,
}

fn nanos(time: f64) -> u64 {
    (time * 1e9).round() as u64
}

impl Recorder {
    /// Creates `path`, which must not exist yet (a run is never overwritten silently).
    pub fn create(path: &Path, info: &RunInfo) -> Result<Self, RecordError> {
        let p = path.display().to_string();
        let file = File::create_new(path).map_err(|source| RecordError::Io {
            path: p.clone(),
            source,
        })?;
        let mcap_err = |source| RecordError::Mcap {
            path: p.clone(),
            source,
        };
        let mut writer = mcap::WriteOptions::new()
            .compression(Some(mcap::Compression::Lz4))
            .profile("")
            .create(BufWriter::new(file))
            .map_err(mcap_err)?;
        let channel = |writer: &mut mcap::Writer<_>,
                       topic: &str,
                       name: &str,
                       schema: String,
                       meta: BTreeMap<String, String>| {
            let schema = writer.add_schema(name, "jsonschema", schema.as_bytes())?;
            writer.add_channel(schema, topic, "json", &meta)
        };
        let names = |key: &str, names: &[String]| {
            BTreeMap::from([(
                key.to_string(),
                serde_json::to_string(names).expect("strings serialise"),
            )])
        };
        let particles = channel(
            &mut writer,
            PARTICLES_TOPIC,
            "swesph.ParticleFrame",
            particle_schema(),
            BTreeMap::new(),
        )
        .map_err(mcap_err)?;
        let gauges = channel(
            &mut writer,
            GAUGES_TOPIC,
            "swesph.GaugeSample",
            gauge_schema(),
            names("gauges", info.gauge_names),
        )
        .map_err(mcap_err)?;
        let lines = channel(
            &mut writer,
            LINES_TOPIC,
            "swesph.LineSample",
            line_schema(),
            names("lines", info.line_names),
        )
        .map_err(mcap_err)?;
        let diagnostics = channel(
            &mut writer,
            DIAGNOSTICS_TOPIC,
            "swesph.Diagnostics",
            diagnostics_schema(),
            BTreeMap::new(),
        )
        .map_err(mcap_err)?;
        let keyframes = channel(
            &mut writer,
            KEYFRAMES_TOPIC,
            "swesph.Keyframe",
            keyframe_schema(),
            BTreeMap::new(),
        )
        .map_err(mcap_err)?;
        let cloud = channel(
            &mut writer,
            foxglove::CLOUD_TOPIC,
            "foxglove.PointCloud",
            foxglove::point_cloud_schema(),
            BTreeMap::new(),
        )
        .map_err(mcap_err)?;
        let bed = channel(
            &mut writer,
            foxglove::BED_TOPIC,
            "foxglove.PointCloud",
            foxglove::point_cloud_schema(),
            BTreeMap::new(),
        )
        .map_err(mcap_err)?;
        let walls = channel(
            &mut writer,
            foxglove::WALLS_TOPIC,
            "foxglove.SceneUpdate",
            foxglove::scene_update_schema(),
            BTreeMap::new(),
        )
        .map_err(mcap_err)?;
        for (name, entries) in [
            (
                "scene",
                vec![
                    ("text", info.scene_text),
                    ("as_run", info.scene_as_run),
                    ("folder", info.scene_folder),
                ],
            ),
            ("program", vec![("version", info.program_version)]),
            ("command_line", vec![("args", info.command_line)]),
        ] {
            let metadata = (entries.into_iter())
                .map(|(k, v)| (k.to_string(), v.to_string()))
                .collect();
            writer
                .write_metadata(&Metadata {
                    name: name.to_string(),
                    metadata,
                })
                .map_err(mcap_err)?;
        }
        let (queue, messages) = sync_channel::<(MessageHeader, Box<dyn Body>)>(QUEUED_MESSAGES);
        let writing = std::thread::Builder::new()
            .name("swesph-recorder".into())
            .spawn(move || {
                let mut writer = writer;
                for (header, body) in messages {
                    writer.write_to_known_channel(&header, &body.json())?;
                }
                writer.finish().map(|_summary| ())
            })
            .map_err(|source| RecordError::Io {
                path: p.clone(),
                source,
            })?;
        Ok(Self {
            path: p,
            queue: Some(queue),
            writing: Some(writing),
            particles,
            gauges,
            lines,
            diagnostics,
            keyframes,
            cloud,
            bed,
            walls,
            sequence: 0,
        })
    }

    fn write(
        &mut self,
        channel_id: u16,
        time: f64,
        body: impl Serialize + Send + 'static,
    ) -> Result<(), RecordError> {
        self.sequence += 1;
        let header = MessageHeader {
            channel_id,
            sequence: self.sequence,
            log_time: nanos(time),
            publish_time: nanos(time),
        };
        let queue = self
            .queue
            .as_ref()
            .expect("a recorder writes until finished");
        if queue.send((header, Box::new(body))).is_err() {
            // The writer thread stopped at an error: report it.
            return Err(self.close().unwrap_err());
        }
        Ok(())
    }

    /// Drops the queue, so that the writer thread writes what is left and closes the log,
    /// and waits for it; its error if it had one.
    fn close(&mut self) -> Result<(), RecordError> {
        self.queue = None;
        let mcap_err = |source| RecordError::Mcap {
            path: self.path.clone(),
            source,
        };
        match self.writing.take().map(JoinHandle::join) {
            Some(Ok(result)) => result.map_err(mcap_err),
            Some(Err(_)) => Err(RecordError::Format {
                path: self.path.clone(),
                message: "the writer thread panicked".into(),
            }),
            None => Ok(()),
        }
    }

    pub fn write_frame(&mut self, frame: ParticleFrame) -> Result<(), RecordError> {
        self.write(self.particles, frame.time, frame)
    }

    pub fn write_gauges(&mut self, sample: GaugeSample) -> Result<(), RecordError> {
        self.write(self.gauges, sample.time, sample)
    }

    pub fn write_line(&mut self, sample: LineSample) -> Result<(), RecordError> {
        self.write(self.lines, sample.time, sample)
    }

    pub fn write_keyframe(&mut self, k: Keyframe) -> Result<(), RecordError> {
        self.write(self.keyframes, k.time, k)
    }

    pub fn write_diagnostics(&mut self, d: Diagnostics) -> Result<(), RecordError> {
        self.write(self.diagnostics, d.time, d)
    }

    /// A frame of every particle, for Foxglove's 3D panel.
    pub fn write_cloud(
        &mut self,
        time: f64,
        cloud: foxglove::PointCloud,
    ) -> Result<(), RecordError> {
        self.write(self.cloud, time, cloud)
    }

    /// The bed particles, once.
    pub fn write_bed(&mut self, time: f64, cloud: foxglove::PointCloud) -> Result<(), RecordError> {
        self.write(self.bed, time, cloud)
    }

    pub fn write_walls(
        &mut self,
        time: f64,
        update: foxglove::SceneUpdate,
    ) -> Result<(), RecordError> {
        self.write(self.walls, time, update)
    }

    /// Writes the summary and index; a log is complete only after this.
    pub fn finish(mut self) -> Result<(), RecordError> {
        self.close()
    }
}

impl Drop for Recorder {
    /// A run that stops at an error still closes its log, as mcap's writer does when it
    /// is dropped.
    fn drop(&mut self) {
        let _ = self.close();
    }
}

/// What a log that its run did not close says of itself: read to its last complete
/// chunk.
const NOT_CLOSED: &str = "not closed by its run (killed?); read to its last complete chunk";

/// Reads the names a channel lists under `key` in its metadata, once.
fn read_names(
    channel: &mcap::Channel,
    key: &str,
    names: &mut Vec<String>,
) -> Result<(), serde_json::Error> {
    if let Some(text) = channel.metadata.get(key)
        && names.is_empty()
    {
        *names = serde_json::from_str(text)?;
    }
    Ok(())
}

/// A run log read back into memory.
#[derive(Default)]
pub struct RunLog {
    pub path: String,
    pub frames: Vec<ParticleFrame>,
    pub gauge_names: Vec<String>,
    pub gauges: Vec<GaugeSample>,
    pub line_names: Vec<String>,
    pub lines: Vec<LineSample>,
    pub diagnostics: Vec<Diagnostics>,
    pub keyframes: Vec<Keyframe>,
    /// Metadata records by name.
    pub metadata: BTreeMap<String, BTreeMap<String, String>>,
    /// Every channel read, Foxglove's included: topic -> (schema name, messages).
    pub channels: BTreeMap<String, (String, u64)>,
    /// The first and last message times (s), over every channel.
    pub time_range: Option<(f64, f64)>,
    /// None for a closed log; for one whose run never closed it (killed), where its
    /// readable part ends. Such a log is read up to its last complete chunk.
    pub truncated: Option<String>,
}

impl RunLog {
    /// Reads a log that holds at least one particle frame.
    pub fn read(path: &Path) -> Result<Self, RecordError> {
        let log = Self::read_any(path)?;
        if log.frames.is_empty() {
            return Err(RecordError::Format {
                path: log.path,
                message: match log.truncated {
                    Some(why) => format!("holds no particle frame: {why}"),
                    None => "holds no particle frames".into(),
                },
            });
        }
        Ok(log)
    }

    /// Reads whatever a log holds, none of it required.
    pub fn read_any(path: &Path) -> Result<Self, RecordError> {
        let p = path.display().to_string();
        let bytes = std::fs::read(path).map_err(|source| RecordError::Io {
            path: p.clone(),
            source,
        })?;
        let mcap_err = |source| RecordError::Mcap {
            path: p.clone(),
            source,
        };
        if !bytes.starts_with(mcap::MAGIC) {
            return Err(RecordError::Format {
                path: p,
                message: "is not an MCAP file".into(),
            });
        }
        let closed = matches!(mcap::Summary::read(&bytes), Ok(Some(_)));
        let options = if closed {
            Default::default()
        } else {
            mcap::read::Options::IgnoreEndMagic.into()
        };
        let mut log = RunLog {
            path: p.clone(),
            frames: Vec::new(),
            gauge_names: Vec::new(),
            gauges: Vec::new(),
            line_names: Vec::new(),
            lines: Vec::new(),
            diagnostics: Vec::new(),
            keyframes: Vec::new(),
            metadata: BTreeMap::new(),
            channels: BTreeMap::new(),
            time_range: None,
            truncated: None,
        };
        // In a log that was not closed, the first unreadable record is the one its run
        // was writing when it stopped (a chunk's length is written once it is complete):
        // the log ends there.
        let ends = |e: mcap::McapError| if closed { Err(mcap_err(e)) } else { Ok(()) };
        for record in
            mcap::read::LinearReader::new_with_options(&bytes, options).map_err(mcap_err)?
        {
            match record {
                Ok(mcap::records::Record::Metadata(m)) => {
                    log.metadata.insert(m.name, m.metadata);
                }
                Ok(_) => {}
                Err(e) => {
                    ends(e)?;
                    break;
                }
            }
        }
        let json_err = |what: &str, source| RecordError::Json {
            path: p.clone(),
            what: what.to_string(),
            source,
        };
        for message in mcap::MessageStream::new_with_options(&bytes, options).map_err(mcap_err)? {
            let message = match message {
                Ok(m) => m,
                Err(e) => {
                    ends(e)?;
                    break;
                }
            };
            let schema =
                (message.channel.schema.as_ref()).map_or_else(String::new, |s| s.name.clone());
            log.channels
                .entry(message.channel.topic.clone())
                .or_insert((schema, 0))
                .1 += 1;
            let t = message.log_time as f64 * 1e-9;
            log.time_range = Some(
                log.time_range
                    .map_or((t, t), |(lo, hi)| (lo.min(t), hi.max(t))),
            );
            match message.channel.topic.as_str() {
                PARTICLES_TOPIC => log.frames.push(
                    serde_json::from_slice(&message.data)
                        .map_err(|e| json_err(PARTICLES_TOPIC, e))?,
                ),
                GAUGES_TOPIC => {
                    read_names(&message.channel, "gauges", &mut log.gauge_names)
                        .map_err(|e| json_err("gauge names", e))?;
                    log.gauges.push(
                        serde_json::from_slice(&message.data)
                            .map_err(|e| json_err(GAUGES_TOPIC, e))?,
                    )
                }
                LINES_TOPIC => {
                    read_names(&message.channel, "lines", &mut log.line_names)
                        .map_err(|e| json_err("line names", e))?;
                    log.lines.push(
                        serde_json::from_slice(&message.data)
                            .map_err(|e| json_err(LINES_TOPIC, e))?,
                    )
                }
                KEYFRAMES_TOPIC => log.keyframes.push(
                    serde_json::from_slice(&message.data)
                        .map_err(|e| json_err(KEYFRAMES_TOPIC, e))?,
                ),
                DIAGNOSTICS_TOPIC => log.diagnostics.push(
                    serde_json::from_slice(&message.data)
                        .map_err(|e| json_err(DIAGNOSTICS_TOPIC, e))?,
                ),
                _ => {}
            }
        }
        if !closed {
            log.truncated = Some(NOT_CLOSED.into());
        }
        if let Some(bad) = (log.lines.iter()).find(|l| l.line as usize >= log.line_names.len()) {
            return Err(RecordError::Format {
                path: p,
                message: format!(
                    "a line sample at t = {} s is of line {}, but the log names {} lines",
                    bad.time,
                    bad.line,
                    log.line_names.len()
                ),
            });
        }
        Ok(log)
    }

    /// The frame nearest time t (the earlier one on a tie).
    pub fn frame_nearest(&self, t: f64) -> &ParticleFrame {
        self.frames
            .iter()
            .min_by(|a, b| (a.time - t).abs().total_cmp(&(b.time - t).abs()))
            .expect("a log holds at least one frame")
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
            command_line: "test",
            gauge_names: &[],
            line_names: &[],
        };
        let mut recorder = Recorder::create(&path, &info).unwrap();
        let frames: Vec<ParticleFrame> = (0..30).map(|k| frame(k as f64 * 0.1, 2000)).collect();
        for f in &frames {
            recorder.write_frame(f.clone()).unwrap();
        }
        end(recorder);
        let log = RunLog::read(&path).unwrap();
        std::fs::remove_dir_all(&dir).unwrap();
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
