//! What an MCAP log holds: its channels with their schema, encoding, message count, rate and
//! duration, its metadata records, and the reader's report of what was lost — what
//! `haptimap inspect` prints.

use super::reader::{self, Event, ReadReport};
use crate::error::Result;
use std::collections::BTreeMap;
use std::path::Path;

/// One channel of a log, as read.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ChannelStats {
    /// Topic.
    pub topic: String,
    /// Schema name (empty: none).
    pub schema: String,
    /// Schema encoding, e.g. `jsonschema`, `ros2msg`.
    pub schema_encoding: String,
    /// Message encoding, e.g. `json`, `cdr`.
    pub encoding: String,
    /// Messages read.
    pub count: u64,
    /// Log time of the first message \[ns\].
    pub first: Option<u64>,
    /// Log time of the last message \[ns\].
    pub last: Option<u64>,
}

impl ChannelStats {
    /// From the first message to the last \[s\].
    pub fn duration(&self) -> f64 {
        match (self.first, self.last) {
            (Some(f), Some(l)) => l.saturating_sub(f) as f64 * 1e-9,
            _ => 0.0,
        }
    }

    /// Messages per second over [`ChannelStats::duration`] (0 for fewer than two).
    pub fn rate(&self) -> f64 {
        let d = self.duration();
        if d > 0.0 {
            self.count.saturating_sub(1) as f64 / d
        } else {
            0.0
        }
    }
}

/// A log's inventory.
#[derive(Clone, Debug, Default)]
pub struct Inventory {
    /// What was read and lost.
    pub report: ReadReport,
    /// The channels by topic and schema name (a bag folder's files each declare theirs: they
    /// are counted together).
    pub channels: BTreeMap<(String, String), ChannelStats>,
    /// The bag folder's `metadata.yaml`, when the log is a folder.
    pub folder: Option<super::rosbag2::Folder>,
    /// The metadata records, in order: name and key–value pairs.
    pub metadata: Vec<(String, BTreeMap<String, String>)>,
}

/// Reads the log at `path` — an MCAP file or a rosbag2 bag folder — through, with `opts`, and
/// takes its inventory.
///
/// # Errors
/// As [`super::rosbag2::open`] and [`reader::read`].
pub fn inventory(path: &Path, opts: &reader::ReadOptions) -> Result<Inventory> {
    let input = super::rosbag2::open(path)?;
    let mut channels: BTreeMap<(String, String), ChannelStats> = BTreeMap::new();
    let key = |c: &reader::ChannelInfo| {
        (c.topic.clone(), c.schema.as_ref().map(|s| s.name.clone()).unwrap_or_default())
    };
    let mut metadata = Vec::new();
    let report = super::rosbag2::read(&input, opts, |ev| match ev {
        Event::File { .. } => {}
        Event::Channel(c) => {
            let e = channels.entry(key(c)).or_default();
            e.topic = c.topic.clone();
            e.encoding = c.message_encoding.clone();
            if let Some(s) = &c.schema {
                e.schema = s.name.clone();
                e.schema_encoding = s.encoding.clone();
            }
        }
        Event::Message { channel, log_time, .. } => {
            let e = channels.entry(key(channel)).or_default();
            e.count += 1;
            e.first = Some(e.first.map_or(log_time, |f| f.min(log_time)));
            e.last = Some(e.last.map_or(log_time, |l| l.max(log_time)));
        }
        Event::Metadata { name, values } => {
            if metadata.len() < 1000 {
                metadata.push((name.to_string(), values.clone()))
            }
        }
    })?;
    let folder = match input {
        super::rosbag2::LogInput::Folder(f) => Some(*f),
        super::rosbag2::LogInput::File(_) => None,
    };
    Ok(Inventory { report, channels, metadata, folder })
}
