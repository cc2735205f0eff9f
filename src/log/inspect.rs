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
    /// The channels by id.
    pub channels: BTreeMap<u16, ChannelStats>,
    /// The metadata records, in order: name and key–value pairs.
    pub metadata: Vec<(String, BTreeMap<String, String>)>,
}

/// Reads the log at `path` through, with `opts`, and takes its inventory.
///
/// # Errors
/// As [`reader::read`].
pub fn inventory(path: &Path, opts: &reader::ReadOptions) -> Result<Inventory> {
    let mut channels: BTreeMap<u16, ChannelStats> = BTreeMap::new();
    let mut metadata = Vec::new();
    let report = reader::read(path, opts, |ev| match ev {
        Event::Channel(c) => {
            let e = channels.entry(c.id).or_default();
            e.topic = c.topic.clone();
            e.encoding = c.message_encoding.clone();
            if let Some(s) = &c.schema {
                e.schema = s.name.clone();
                e.schema_encoding = s.encoding.clone();
            }
        }
        Event::Message { channel, log_time, .. } => {
            let e = channels.entry(channel.id).or_default();
            e.count += 1;
            e.first.get_or_insert(log_time);
            e.last = Some(log_time);
        }
        Event::Metadata { name, values } => metadata.push((name.to_string(), values.clone())),
    })?;
    Ok(Inventory { report, channels, metadata })
}
