//! A run log read back into memory, a log its run did not close up to its last
//! complete chunk.

use std::collections::BTreeMap;
use std::path::Path;

use mcap::records::Record;

use super::*;
use crate::scene::FrameField;

/// What a log that its run did not close says of itself: read to its last complete
/// chunk.
const NOT_CLOSED: &str = "not closed by its run (killed?); read to its last complete chunk";

/// The most a chunk can grow by decompression: LZ4's limit is about 255 to 1; zstd's
/// about 32,000 to 1 (a run-length block of 128 KiB in 4 bytes).
fn max_chunk_ratio(compression: &[u8]) -> u64 {
    match compression {
        b"lz4" => 256,
        _ => 1 << 16,
    }
}

/// Where the data section stops being trustworthy: the offset of the first chunk whose
/// header declares more bytes than its compressed data can hold (the mcap reader would
/// allocate them before it found out), with why. Records are walked by their lengths;
/// the walk ends at the data's end, or where a record runs past the bytes (a log cut
/// short, which the reader handles).
fn corrupt_chunk(bytes: &[u8]) -> Option<(usize, String)> {
    const CHUNK: u8 = 0x06;
    const DATA_END: u8 = 0x0F;
    let u64_at = |i: usize| Some(u64::from_le_bytes(bytes.get(i..i + 8)?.try_into().ok()?));
    let u32_at = |i: usize| Some(u32::from_le_bytes(bytes.get(i..i + 4)?.try_into().ok()?));
    let mut at = mcap::MAGIC.len();
    while let (Some(&opcode), Some(length)) = (bytes.get(at), u64_at(at + 1)) {
        let body = at + 9;
        let end = (body as u64).checked_add(length)?;
        if opcode == DATA_END || end > bytes.len() as u64 {
            return None;
        }
        if opcode == CHUNK {
            // start and end times, uncompressed size and CRC, compression, compressed size
            let uncompressed = u64_at(body + 16)?;
            let name = u32_at(body + 28)? as usize;
            let compressed = u64_at(body + 32 + name)?;
            let compression = bytes.get(body + 32..body + 32 + name)?;
            let most = if compression.is_empty() {
                compressed
            } else {
                compressed
                    .saturating_mul(max_chunk_ratio(compression))
                    .saturating_add(1024)
            };
            if uncompressed > most || compressed > length {
                return Some((
                    at,
                    format!("a chunk declares {uncompressed} bytes from {compressed} compressed"),
                ));
            }
        }
        at = end as usize;
    }
    None
}

/// Why reading stopped: the log's own structure, or what a record holds.
enum ReadError {
    Mcap(mcap::McapError),
    Record(RecordError),
}

impl From<mcap::McapError> for ReadError {
    fn from(e: mcap::McapError) -> Self {
        Self::Mcap(e)
    }
}

impl From<RecordError> for ReadError {
    fn from(e: RecordError) -> Self {
        Self::Record(e)
    }
}

/// Calls `each` with every record of the log in file order, each chunk's records in its
/// place. A chunk is decompressed whole, into at most the size its header declares (which
/// [`corrupt_chunk`] has checked against its compressed size), and its records are read
/// with lengths bounded by that: no length in a corrupt log makes the reader allocate
/// more than the log can hold (mcap's own flattening allocates what a record's length
/// field says). Stops at the first error.
fn for_each_record(
    bytes: &[u8],
    options: enumset::EnumSet<mcap::read::Options>,
    each: &mut dyn FnMut(Record<'_>) -> Result<(), ReadError>,
) -> Result<(), ReadError> {
    for record in mcap::read::LinearReader::new_with_options(bytes, options)? {
        match record? {
            Record::Chunk { header, data } => {
                let records = open_chunk(&header, &data)?;
                for record in mcap::read::LinearReader::sans_magic(&records) {
                    each(record?)?;
                }
            }
            record => each(record)?,
        }
    }
    Ok(())
}

/// The records of a chunk, decompressed, checked against its size and CRC.
fn open_chunk(
    header: &mcap::records::ChunkHeader,
    data: &[u8],
) -> Result<Vec<u8>, mcap::McapError> {
    use std::io::Read;
    let mut records = Vec::new();
    match header.compression.as_str() {
        "" => records.extend_from_slice(data),
        "lz4" => {
            lz4::Decoder::new(data)?
                .take(header.uncompressed_size)
                .read_to_end(&mut records)?;
        }
        "zstd" => {
            zstd::Decoder::new(data)?
                .take(header.uncompressed_size)
                .read_to_end(&mut records)?;
        }
        other => return Err(mcap::McapError::UnsupportedCompression(other.to_string())),
    }
    if records.len() as u64 != header.uncompressed_size {
        return Err(mcap::McapError::UnexpectedEoc);
    }
    if header.uncompressed_crc != 0 {
        let crc = crc32fast::hash(&records);
        if crc != header.uncompressed_crc {
            return Err(mcap::McapError::BadChunkCrc {
                saved: header.uncompressed_crc,
                calculated: crc,
            });
        }
    }
    Ok(records)
}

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
    /// Every channel read, Foxglove's included: topic -> (schema name, or the message
    /// encoding of a schemaless channel; messages).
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
        Self::parse(&bytes, &p)
    }

    /// Parses the bytes of a log, named `p` in errors; none of it required.
    pub fn parse(bytes: &[u8], p: &str) -> Result<Self, RecordError> {
        let p = p.to_string();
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
        let corrupt = corrupt_chunk(bytes);
        let bytes = match &corrupt {
            Some((at, _)) => &bytes[..*at],
            None => bytes,
        };
        let closed = corrupt.is_none() && matches!(mcap::Summary::read(bytes), Ok(Some(_)));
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
        let json_err = |what: &str, source| RecordError::Json {
            path: p.clone(),
            what: what.to_string(),
            source,
        };
        let mut channels = mcap::read::ChannelAccumulator::default();
        let mut read = |record: Record<'_>| -> Result<(), ReadError> {
            let (header, data) = match record {
                Record::Metadata(m) => {
                    log.metadata.insert(m.name, m.metadata);
                    return Ok(());
                }
                Record::Schema { header, data } => {
                    return Ok(channels.add_schema_from_slice(header, &data)?);
                }
                Record::Channel(channel) => return Ok(channels.add_channel(channel)?),
                Record::Message { header, data } => (header, data),
                _ => return Ok(()),
            };
            let channel = (channels.get(header.channel_id))
                .ok_or(mcap::McapError::UnknownChannel(0, header.channel_id))?;
            let schema = (channel.schema.as_ref())
                .map_or_else(|| channel.message_encoding.clone(), |s| s.name.clone());
            log.channels
                .entry(channel.topic.clone())
                .or_insert((schema, 0))
                .1 += 1;
            let t = header.log_time as f64 * 1e-9;
            log.time_range = Some(
                log.time_range
                    .map_or((t, t), |(lo, hi)| (lo.min(t), hi.max(t))),
            );
            let topic = channel.topic.as_str();
            let json = |e| ReadError::Record(json_err(topic, e));
            let ragged = |message| {
                ReadError::Record(RecordError::Format {
                    path: p.clone(),
                    message,
                })
            };
            match topic {
                PARTICLES_TOPIC => {
                    let frame = match channel.message_encoding.as_str() {
                        // A log of swesph before its frames were point clouds.
                        "json" => serde_json::from_slice(&data).map_err(json)?,
                        _ => cloud::unpack_frame(&data, t).map_err(ragged)?,
                    };
                    frame.check().map_err(ragged)?;
                    log.frames.push(frame)
                }
                GAUGES_TOPIC => {
                    read_names(&channel, "gauges", &mut log.gauge_names)
                        .map_err(|e| json_err("gauge names", e))?;
                    let sample: GaugeSample = serde_json::from_slice(&data).map_err(json)?;
                    sample.check(log.gauge_names.len()).map_err(ragged)?;
                    log.gauges.push(sample)
                }
                LINES_TOPIC => {
                    read_names(&channel, "lines", &mut log.line_names)
                        .map_err(|e| json_err("line names", e))?;
                    let sample: LineSample = serde_json::from_slice(&data).map_err(json)?;
                    sample.check().map_err(ragged)?;
                    log.lines.push(sample)
                }
                KEYFRAMES_TOPIC => {
                    let keyframe: Keyframe = match channel.message_encoding.as_str() {
                        "json" => serde_json::from_slice(&data).map_err(json)?,
                        _ => ciborium::from_reader(&data[..]).map_err(|e| {
                            ragged(format!("the keyframe at t = {t} s is not valid CBOR ({e})"))
                        })?,
                    };
                    keyframe.check().map_err(ragged)?;
                    log.keyframes.push(keyframe)
                }
                DIAGNOSTICS_TOPIC => log
                    .diagnostics
                    .push(serde_json::from_slice(&data).map_err(json)?),
                _ => {}
            }
            Ok(())
        };
        match for_each_record(bytes, options, &mut read) {
            Ok(()) => {}
            Err(ReadError::Record(e)) => return Err(e),
            // In a log that was not closed, the first unreadable record is the one its
            // run was writing when it stopped (a chunk's length is written once it is
            // complete): the log ends there.
            Err(ReadError::Mcap(e)) if closed => return Err(mcap_err(e)),
            Err(ReadError::Mcap(_)) => {}
        }
        log.time_frames_by_diagnostics();
        if let Some((at, why)) = corrupt {
            log.truncated = Some(format!("corrupt from byte {at} ({why}); read up to there"));
        } else if !closed {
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

    /// A point cloud's time is whole nanoseconds and holds no step: each frame takes
    /// both from the diagnostics written with it, where there are any.
    fn time_frames_by_diagnostics(&mut self) {
        let nanos = |t: f64| (t * 1e9).round() as u64;
        let by_time: BTreeMap<u64, (f64, u64)> = (self.diagnostics.iter())
            .map(|d| (nanos(d.time), (d.time, d.step)))
            .collect();
        for frame in &mut self.frames {
            if let Some(&(time, step)) = by_time.get(&nanos(frame.time)) {
                (frame.time, frame.step) = (time, step);
            }
        }
    }

    /// Whether every frame holds `fields`, which `what` reads; if not, a line saying
    /// what is missing.
    pub fn require(&self, what: &str, fields: &[FrameField]) -> Result<(), String> {
        (self.frames.iter())
            .try_for_each(|f| f.require(what, fields))
            .map_err(|e| format!("{}: {e}", self.path))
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

    /// A closed, uncompressed log of one channel and one message whose body is `body`:
    /// its bytes, and where the message record starts.
    fn one_message_log(topic: &str, body: &[u8]) -> (Vec<u8>, usize) {
        let mut out = std::io::Cursor::new(Vec::new());
        let mut writer = mcap::WriteOptions::new()
            .compression(None)
            .profile("")
            .create(&mut out)
            .unwrap();
        let schema = writer.add_schema("s", "jsonschema", b"{}").unwrap();
        let channel = writer
            .add_channel(schema, topic, "json", &BTreeMap::new())
            .unwrap();
        let header = mcap::records::MessageHeader {
            channel_id: channel,
            sequence: 1,
            log_time: 0,
            publish_time: 0,
        };
        writer.write_to_known_channel(&header, body).unwrap();
        writer.finish().unwrap();
        drop(writer);
        let bytes = out.into_inner();
        let record = [&[0x05u8][..], &(22 + body.len() as u64).to_le_bytes()].concat();
        let at = (bytes.windows(9)).position(|w| w == record).unwrap();
        (bytes, at)
    }

    /// The chunk holding the message at `at`: where its header starts.
    fn chunk_before(bytes: &[u8], at: usize) -> usize {
        let mut i = mcap::MAGIC.len();
        loop {
            let length = u64::from_le_bytes(bytes[i + 1..i + 9].try_into().unwrap()) as usize;
            if bytes[i] == 0x06 && i + 9 + length > at {
                return i;
            }
            i += 9 + length;
        }
    }

    /// Found by tests/fuzz.rs: lengths in a corrupt log made the mcap reader allocate
    /// what they said (up to 4e18 bytes) and aborted the process. Now the chunk's
    /// declared size is checked against its compressed size, and the records inside are
    /// read with lengths bounded by the chunk.
    #[test]
    fn corrupt_lengths_are_errors_not_allocations() {
        let (good, at) = one_message_log("/other", b"{}");
        let read = RunLog::parse(&good, "good.mcap").unwrap();
        assert_eq!(read.channels["/other"].1, 1);
        assert!(read.truncated.is_none());

        // A message record inside the chunk that claims 2^62 bytes (its CRC cleared,
        // so that the length is what fails).
        let mut long_record = good.clone();
        long_record[at + 1..at + 9].copy_from_slice(&(1u64 << 62).to_le_bytes());
        let chunk = chunk_before(&long_record, at);
        long_record[chunk + 9 + 24..chunk + 9 + 28].copy_from_slice(&0u32.to_le_bytes());
        assert!(RunLog::parse(&long_record, "long.mcap").is_err());

        // A chunk that declares 2^62 bytes once decompressed.
        let mut huge_chunk = good.clone();
        let chunk = chunk_before(&huge_chunk, at);
        huge_chunk[chunk + 9 + 16..chunk + 9 + 24].copy_from_slice(&(1u64 << 62).to_le_bytes());
        let read = RunLog::parse(&huge_chunk, "huge.mcap").unwrap();
        let why = read.truncated.unwrap();
        assert!(
            why.starts_with(&format!("corrupt from byte {chunk}")),
            "{why}"
        );
    }

    /// Found by tests/fuzz.rs: a frame whose arrays differ in length read back, and the
    /// CSV export indexed past the shorter ones.
    #[test]
    fn ragged_messages_are_refused_by_the_reader() {
        let frame = r#"{"time":1.0,"step":1,"x":[0.0,1.0],"y":[0.0],"depth":[0.0,0.0],"vx":[0.0,0.0],"vy":[0.0,0.0],"h":[0.0,0.0],"mass":[0.0,0.0],"bed":[0.0,0.0]}"#;
        let (bytes, _) = one_message_log(PARTICLES_TOPIC, frame.as_bytes());
        let err = RunLog::parse(&bytes, "ragged.mcap")
            .err()
            .unwrap()
            .to_string();
        assert!(
            err.contains("the particle frame at t = 1 s has arrays of different lengths [2, 1, 2"),
            "{err}"
        );
    }
}
