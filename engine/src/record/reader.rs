//! A run log read back into memory, a log its run did not close up to its last
//! complete chunk.

use std::collections::BTreeMap;
use std::path::Path;

use super::*;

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
    /// The log's path.
    pub path: String,
    /// Particle frames, in time order.
    pub frames: Vec<ParticleFrame>,
    /// The point gauges, in the order of each sample's arrays.
    pub gauge_names: Vec<String>,
    /// Point gauge samples.
    pub gauges: Vec<GaugeSample>,
    /// The line gauges, by index.
    pub line_names: Vec<String>,
    /// Line gauge samples.
    pub lines: Vec<LineSample>,
    /// Diagnostics, one per frame.
    pub diagnostics: Vec<Diagnostics>,
    /// Keyframes, in time order.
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
