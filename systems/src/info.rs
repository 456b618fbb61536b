//! `swesph info`: what a run log holds, from its summary section: each channel with its
//! schema and message count, the time range, the scene, the program and the command line.

use std::fmt;
use std::path::Path;

use anyhow::{Context, Result, bail};
use swesph_engine::scene::parse_scene_layout;

/// One channel of a log.
#[derive(Debug, Clone, PartialEq)]
pub struct ChannelInfo {
    /// The channel's topic.
    pub topic: String,
    /// Its schema's name, or its message encoding where it has no schema (`cbor`).
    pub schema: String,
    /// Messages on it.
    pub messages: u64,
}

/// What `swesph info` prints.
#[derive(Debug, Clone, PartialEq)]
pub struct LogInfo {
    /// The log's path.
    pub path: String,
    /// Its size (bytes).
    pub bytes: usize,
    /// The scene's name, from the metadata.
    pub scene: Option<String>,
    /// The program that wrote it.
    pub program: Option<String>,
    /// The command line that made it.
    pub command_line: Option<String>,
    /// Every channel, by topic.
    pub channels: Vec<ChannelInfo>,
    /// The point gauges, in the order of the `/gauges` arrays.
    pub gauges: Vec<String>,
    /// The scene's source terms (E13), with their parameters.
    pub source_terms: Vec<String>,
    /// Compressed chunks.
    pub chunks: u32,
    /// First and last message times (s).
    pub time_range: (f64, f64),
    /// For a log its run did not close, where it stops being readable.
    pub truncated: Option<String>,
}

impl LogInfo {
    /// Reads a log's summary, or scans a log its run did not close.
    pub fn read(path: &Path) -> Result<Self> {
        let p = path.display().to_string();
        let bytes = std::fs::read(path).with_context(|| format!("{p}: cannot read"))?;
        Self::parse(&bytes, &p)
    }

    /// The same from the bytes of a log named `p`.
    pub fn parse(bytes: &[u8], p: &str) -> Result<Self> {
        let p = p.to_string();
        if !bytes.starts_with(mcap::MAGIC) {
            bail!("{p}: not an MCAP file");
        }
        let Ok(Some(summary)) = mcap::Summary::read(bytes) else {
            return Self::scanned(bytes, &p);
        };
        let stats = summary
            .stats
            .as_ref()
            .with_context(|| format!("{p}: its summary has no statistics"))?;
        let mut channels: Vec<ChannelInfo> = (summary.channels.values())
            .map(|c| ChannelInfo {
                topic: c.topic.clone(),
                schema: (c.schema.as_ref())
                    .map_or_else(|| c.message_encoding.clone(), |s| s.name.clone()),
                messages: stats
                    .channel_message_counts
                    .get(&c.id)
                    .copied()
                    .unwrap_or(0),
            })
            .collect();
        channels.sort_by(|a, b| a.topic.cmp(&b.topic));
        let gauges = (summary.channels.values())
            .find(|c| c.topic == swesph_engine::record::GAUGES_TOPIC)
            .and_then(|c| c.metadata.get("gauges"))
            .map(|names| serde_json::from_str(names))
            .transpose()
            .with_context(|| format!("{p}: the gauges' names"))?
            .unwrap_or_default();
        let mut info = LogInfo {
            path: p.clone(),
            bytes: bytes.len(),
            scene: None,
            program: None,
            command_line: None,
            channels,
            gauges,
            source_terms: Vec::new(),
            chunks: stats.chunk_count,
            time_range: (
                stats.message_start_time as f64 * 1e-9,
                stats.message_end_time as f64 * 1e-9,
            ),
            truncated: None,
        };
        for index in &summary.metadata_indexes {
            let record = mcap::read::metadata(bytes, index)
                .with_context(|| format!("{p}: metadata {}", index.name))?;
            let value = |key: &str| record.metadata.get(key).cloned();
            match record.name.as_str() {
                "scene" => {
                    info.scene = value("text").map(|text| scene_name(&text));
                    info.source_terms = value("as_run").map_or_else(Vec::new, |t| source_terms(&t));
                }
                "program" => info.program = value("version"),
                "command_line" => info.command_line = value("args"),
                _ => {}
            }
        }
        Ok(info)
    }
}

impl LogInfo {
    /// A log without a summary (its run was killed): what its complete chunks hold,
    /// message by message.
    fn scanned(bytes: &[u8], p: &str) -> Result<Self> {
        let log = swesph_engine::record::RunLog::parse(bytes, p)?;
        let meta = |name: &str, key: &str| log.metadata.get(name).and_then(|m| m.get(key)).cloned();
        Ok(LogInfo {
            path: log.path.clone(),
            bytes: bytes.len(),
            scene: meta("scene", "text").map(|text| scene_name(&text)),
            program: meta("program", "version"),
            command_line: meta("command_line", "args"),
            channels: (log.channels.iter())
                .map(|(topic, (schema, messages))| ChannelInfo {
                    topic: topic.clone(),
                    schema: schema.clone(),
                    messages: *messages,
                })
                .collect(),
            gauges: log.gauge_names.clone(),
            source_terms: meta("scene", "as_run").map_or_else(Vec::new, |t| source_terms(&t)),
            chunks: 0,
            time_range: log.time_range.unwrap_or((f64::NAN, f64::NAN)),
            truncated: log.truncated.clone(),
        })
    }
}

/// The name in a recorded scene's text.
fn scene_name(text: &str) -> String {
    parse_scene_layout(text, "the log's scene")
        .map_or_else(|_| "(unreadable scene text)".into(), |s| s.name)
}

/// The source terms of the scene as run (E13), each with its parameters.
fn source_terms(as_run: &str) -> Vec<String> {
    parse_scene_layout(as_run, "the log's scene").map_or_else(
        |_| Vec::new(),
        |s| s.source_terms.iter().map(|t| t.to_string()).collect(),
    )
}

impl fmt::Display for LogInfo {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let or_unknown = |v: &Option<String>| v.clone().unwrap_or_else(|| "(not recorded)".into());
        let mb = self.bytes as f64 / 1e6;
        match &self.truncated {
            None => writeln!(
                f,
                "{}: {mb:.1} MB in {} chunks, complete",
                self.path, self.chunks
            )?,
            Some(why) => writeln!(
                f,
                "{}: {mb:.1} MB, TRUNCATED: {why}; it holds messages to t = {:.3} s",
                self.path, self.time_range.1
            )?,
        }
        writeln!(f, "  scene:        {}", or_unknown(&self.scene))?;
        writeln!(f, "  program:      {}", or_unknown(&self.program))?;
        writeln!(f, "  command line: {}", or_unknown(&self.command_line))?;
        writeln!(
            f,
            "  time:         {:.3} to {:.3} s",
            self.time_range.0, self.time_range.1
        )?;
        if !self.source_terms.is_empty() {
            writeln!(f, "  source terms: {}", self.source_terms.join(", "))?;
        }
        if !self.gauges.is_empty() {
            let listed: Vec<String> = (self.gauges.iter().enumerate())
                .map(|(i, g)| format!("[{i}] {g}"))
                .collect();
            writeln!(f, "  gauges:       {}", listed.join(", "))?;
        }
        let width = (self.channels.iter())
            .map(|c| c.topic.len())
            .max()
            .unwrap_or(0);
        for c in &self.channels {
            writeln!(
                f,
                "  {:<width$} {:<22} {} messages",
                c.topic, c.schema, c.messages
            )?;
        }
        Ok(())
    }
}
