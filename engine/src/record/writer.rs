//! The recorder: a run log written on a thread of its own.

use std::fs::File;
use std::io::BufWriter;
use std::path::Path;
use std::sync::Arc;
use std::sync::mpsc::{SyncSender, sync_channel};
use std::thread::JoinHandle;

use mcap::records::{MessageHeader, Metadata};
use serde::Serialize;

use ::foxglove::messages::PointCloud;

use super::cloud::{self, CloudLayout};
use super::schema::*;
use super::*;

/// What a log records about how it was made.
pub struct RunInfo<'a> {
    /// The scene file as written.
    pub scene_text: &'a str,
    /// The scene as run, overrides applied, and the folder its rasters are read from:
    /// what `swesph resume` rebuilds it from.
    pub scene_as_run: &'a str,
    /// The folder the scene's rasters are read from.
    pub scene_folder: &'a str,
    /// Program and version.
    pub program_version: &'a str,
    /// The names of the plugins the program added to the scene's, as a JSON list.
    pub program_plugins: &'a str,
    /// The command line.
    pub command_line: &'a str,
    /// The point gauges' names, in order.
    pub gauge_names: &'a [String],
    /// The line gauges' names, in order.
    pub line_names: &'a [String],
    /// How the particle frames are packed.
    pub frames: CloudLayout,
}

/// Messages waiting for the writer thread at most: a few frames.
const QUEUED_MESSAGES: usize = 8;

/// A message body, encoded by the writer thread.
type Body = Box<dyn FnOnce() -> Vec<u8> + Send>;

/// A serde message as JSON.
fn json(message: impl Serialize + Send + 'static) -> Body {
    Box::new(move || serde_json::to_vec(&message).expect("plain data serialises"))
}

/// The zstd level of the log's chunks: zstd's default, the best size for the time of
/// the levels measured (docs/speed.md, "Log size").
const ZSTD_LEVEL: u32 = 3;

/// Writes a run log. Messages are handed, as they are, to a thread of the recorder's
/// own, which encodes them (frames as protobuf point clouds, keyframes as CBOR, the rest
/// as JSON), writes them and compresses the log's chunks, so the step goes on meanwhile.
/// The log's bytes do not depend on it: one thread writes the messages in the order they
/// were made.
pub struct Recorder {
    path: String,
    queue: Option<SyncSender<(MessageHeader, Body)>>,
    /// Writes every message it is handed, then closes the log with its summary and index
    /// once the queue is dropped; stops at the first error and returns it.
    writing: Option<JoinHandle<Result<(), mcap::McapError>>>,
    layout: Arc<CloudLayout>,
    particles: u16,
    gauges: u16,
    lines: u16,
    diagnostics: u16,
    keyframes: u16,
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
            .compression(Some(mcap::Compression::Zstd))
            .compression_level(ZSTD_LEVEL)
            // In the writer thread alone: the step has the cores.
            .compression_threads(0)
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
        let cloud_schema = <PointCloud as ::foxglove::Encode>::get_schema()
            .expect("foxglove's types have schemas");
        let cloud_channel = |writer: &mut mcap::Writer<_>, topic: &str| {
            let schema = writer.add_schema(
                &cloud_schema.name,
                &cloud_schema.encoding,
                &cloud_schema.data,
            )?;
            writer.add_channel(schema, topic, "protobuf", &BTreeMap::new())
        };
        let particles = cloud_channel(&mut writer, PARTICLES_TOPIC).map_err(mcap_err)?;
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
        // CBOR, schemaless (an MCAP well-known encoding): exact f64 and the plugins'
        // sections as they are.
        let keyframes =
            (writer.add_channel(0, KEYFRAMES_TOPIC, "cbor", &BTreeMap::new())).map_err(mcap_err)?;
        let bed = cloud_channel(&mut writer, foxglove::BED_TOPIC).map_err(mcap_err)?;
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
            (
                "program",
                vec![
                    ("version", info.program_version),
                    ("plugins", info.program_plugins),
                ],
            ),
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
        let (queue, messages) = sync_channel::<(MessageHeader, Body)>(QUEUED_MESSAGES);
        let writing = std::thread::Builder::new()
            .name("swesph-recorder".into())
            .spawn(move || {
                let mut writer = writer;
                for (header, body) in messages {
                    writer.write_to_known_channel(&header, &body())?;
                    // A keyframe ends its chunk, on disk: a run killed after it resumes
                    // from it.
                    if header.channel_id == keyframes {
                        writer.flush()?;
                    }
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
            layout: Arc::new(info.frames.clone()),
            particles,
            gauges,
            lines,
            diagnostics,
            keyframes,
            bed,
            walls,
            sequence: 0,
        })
    }

    fn write(&mut self, channel_id: u16, time: f64, body: Body) -> Result<(), RecordError> {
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
        if queue.send((header, body)).is_err() {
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

    /// Queues a particle frame, packed as the log's layout says.
    pub fn write_frame(&mut self, frame: ParticleFrame) -> Result<(), RecordError> {
        let (layout, time) = (Arc::clone(&self.layout), frame.time);
        let body = move || cloud::encode(&layout.pack_frame(&frame));
        self.write(self.particles, time, Box::new(body))
    }

    /// Queues a point gauge sample.
    pub fn write_gauges(&mut self, sample: GaugeSample) -> Result<(), RecordError> {
        self.write(self.gauges, sample.time, json(sample))
    }

    /// Queues a line gauge sample.
    pub fn write_line(&mut self, sample: LineSample) -> Result<(), RecordError> {
        self.write(self.lines, sample.time, json(sample))
    }

    /// Queues a keyframe.
    pub fn write_keyframe(&mut self, k: Keyframe) -> Result<(), RecordError> {
        let time = k.time;
        let body = move || {
            let mut bytes = Vec::new();
            ciborium::into_writer(&k, &mut bytes).expect("plain data serialises");
            bytes
        };
        self.write(self.keyframes, time, Box::new(body))
    }

    /// Queues diagnostics.
    pub fn write_diagnostics(&mut self, d: Diagnostics) -> Result<(), RecordError> {
        self.write(self.diagnostics, d.time, json(d))
    }

    /// The bed particles, once: x, y and their elevation as z.
    pub fn write_bed(&mut self, time: f64, cloud: PointCloud) -> Result<(), RecordError> {
        self.write(self.bed, time, Box::new(move || cloud::encode(&cloud)))
    }

    /// Queues the wall pieces' outlines.
    pub fn write_walls(
        &mut self,
        time: f64,
        update: foxglove::SceneUpdate,
    ) -> Result<(), RecordError> {
        self.write(self.walls, time, json(update))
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
