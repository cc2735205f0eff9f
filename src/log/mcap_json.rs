//! The JSON-MCAP writer core that haptimap's logs share — a run's (`crate::log::writer`) and a
//! scan's (`crate::scan::log`): one file, one set of options, one timeline.
//!
//! Chunked (256 KiB), zstd-compressed (level 1), with chunk CRCs, message and chunk indexes and
//! a summary: the `mcap` crate's writer, single-threaded so that the bytes are the same on every
//! machine. Messages are JSON with `jsonschema` schemas. Log time (and publish time) is the
//! run's time from a fixed epoch, [`LOG_EPOCH_NS`], so that players show a date and the bytes
//! stay the same from run to run. The file is written to a temporary name and staged when the
//! log is finished ([`JsonMcap::finish`]); dropped unfinished ([`JsonMcap::abort`]), it leaves
//! the file at its path as it was.

use crate::error::{Error, Result};
use crate::output::{AtomicFile, Staged};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Log time of the run's start \[ns since the Unix epoch\]: 2026-01-01T00:00:00Z.
pub const LOG_EPOCH_NS: u64 = 1_767_225_600_000_000_000;

/// A second reader of everything a log writes, as it is written: a live view serves the log's
/// channels from it. It sees the same schemas, channels and message bytes as the file.
pub trait Tap: Send {
    /// The `jsonschema` schema `name` with its `text` got the id `id`.
    fn schema(&mut self, id: u16, name: &str, text: &str);
    /// The JSON channel `topic` of schema `schema` got the id `id`.
    fn channel(&mut self, id: u16, schema: u16, topic: &str);
    /// A message on `channel` at the log time `log_time_ns`, as JSON bytes.
    fn message(&mut self, channel: u16, log_time_ns: u64, json: &[u8]);
}

/// An MCAP file of JSON messages being written. Once finished or aborted, writes do nothing.
///
/// Or, made with [`JsonMcap::tap_only`], no file at all: the same schemas, channels and message
/// bytes handed to a tap only (a live view of a log that is written later).
pub struct JsonMcap {
    w: Option<mcap::Writer<AtomicFile>>,
    path: PathBuf,
    seq: u32,
    buf: Vec<u8>,
    tap: Option<Box<dyn Tap>>,
    /// For a tap-only writer: the ids given so far (schemas, channels); `None` for a file.
    ids: Option<(u16, u16)>,
}

/// An `mcap` error while writing `path`: an I/O error as one, anything else as a bad log.
pub fn mcap_err(path: &Path, e: mcap::McapError) -> Error {
    match e {
        mcap::McapError::Io(io) => Error::io(path, io),
        other => Error::BadLog { path: path.to_path_buf(), reason: format!("writing: {other}") },
    }
}

impl JsonMcap {
    /// Starts the file at `path` (written to a temporary name until staged).
    ///
    /// # Errors
    /// [`Error::Io`] when the file cannot be made.
    pub fn create(path: &Path) -> Result<Self> {
        let file = AtomicFile::create(path)?;
        let opts = mcap::WriteOptions::new()
            .compression(Some(mcap::Compression::Zstd))
            .compression_level(1)
            .compression_threads(0)
            .chunk_size(Some(256 * 1024))
            .profile("");
        let w = opts.create(file).map_err(|e| mcap_err(path, e))?;
        Ok(JsonMcap {
            w: Some(w),
            path: path.to_path_buf(),
            seq: 0,
            buf: Vec::with_capacity(4096),
            tap: None,
            ids: None,
        })
    }

    /// A writer of no file: everything goes to `tap` only (ids given as a file's writer gives
    /// them: schemas from 1, channels from 0). Metadata is not a tap's business and goes
    /// nowhere.
    pub fn tap_only(tap: Box<dyn Tap>) -> Self {
        JsonMcap {
            w: None,
            path: PathBuf::from("(the live view)"),
            seq: 0,
            buf: Vec::with_capacity(4096),
            tap: Some(tap),
            ids: Some((0, 0)),
        }
    }

    /// Hands everything written from now on to `tap` as well (set it before the first schema).
    pub fn set_tap(&mut self, tap: Box<dyn Tap>) {
        self.tap = Some(tap);
    }

    /// The file's path.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Whether the file is still being written (neither finished nor aborted).
    pub fn is_open(&self) -> bool {
        self.w.is_some() || self.ids.is_some()
    }

    fn writer(&mut self) -> Result<&mut mcap::Writer<AtomicFile>> {
        let path = self.path.clone();
        self.w.as_mut().ok_or_else(|| Error::BadLog { path, reason: "the log was already finished".into() })
    }

    /// Adds the `jsonschema` schema `name` with its `text`; its id.
    ///
    /// # Errors
    /// [`Error::Io`] when writing fails.
    pub fn schema(&mut self, name: &str, text: &str) -> Result<u16> {
        let path = self.path.clone();
        let id = match self.ids.as_mut() {
            Some((schemas, _)) => {
                *schemas += 1;
                *schemas
            }
            None => self
                .writer()?
                .add_schema(name, "jsonschema", text.as_bytes())
                .map_err(|e| mcap_err(&path, e))?,
        };
        if let Some(t) = self.tap.as_mut() {
            t.schema(id, name, text);
        }
        Ok(id)
    }

    /// Adds the JSON channel `topic` of the schema `schema`; its id.
    ///
    /// # Errors
    /// [`Error::Io`] when writing fails.
    pub fn channel(&mut self, schema: u16, topic: &str) -> Result<u16> {
        let path = self.path.clone();
        let id = match self.ids.as_mut() {
            Some((_, channels)) => {
                *channels += 1;
                *channels - 1
            }
            None => self
                .writer()?
                .add_channel(schema, topic, "json", &BTreeMap::new())
                .map_err(|e| mcap_err(&path, e))?,
        };
        if let Some(t) = self.tap.as_mut() {
            t.channel(id, schema, topic);
        }
        Ok(id)
    }

    /// Writes the metadata record `name`.
    ///
    /// # Errors
    /// [`Error::Io`] when writing fails.
    pub fn metadata(&mut self, name: &str, values: BTreeMap<String, String>) -> Result<()> {
        if self.ids.is_some() {
            return Ok(());
        }
        let path = self.path.clone();
        let record = mcap::records::Metadata { name: name.into(), metadata: values };
        self.writer()?.write_metadata(&record).map_err(|e| mcap_err(&path, e))
    }

    /// Writes `message` as JSON on `channel` at the run's time `t_ns` (nothing once the file is
    /// finished or aborted).
    ///
    /// # Errors
    /// [`Error::Io`] when writing fails.
    pub fn write(&mut self, channel: u16, t_ns: u64, message: &impl serde::Serialize) -> Result<()> {
        self.buf.clear();
        serde_json::to_writer(&mut self.buf, message).expect("a message serialises");
        if self.w.is_none() && self.ids.is_none() {
            return Ok(());
        }
        self.seq = self.seq.wrapping_add(1);
        let header = mcap::records::MessageHeader {
            channel_id: channel,
            sequence: self.seq,
            log_time: LOG_EPOCH_NS + t_ns,
            publish_time: LOG_EPOCH_NS + t_ns,
        };
        if let Some(w) = self.w.as_mut() {
            w.write_to_known_channel(&header, &self.buf).map_err(|e| mcap_err(&self.path, e))?;
        }
        if let Some(t) = self.tap.as_mut() {
            t.message(channel, header.log_time, &self.buf);
        }
        Ok(())
    }

    /// Ends the file: its summary written and synced, staged but not yet renamed into place
    /// ([`Staged::commit`]).
    ///
    /// # Errors
    /// [`Error::Io`] when writing fails; [`Error::BadLog`] when it was finished already.
    pub fn finish(&mut self) -> Result<Staged> {
        let path = self.path.clone();
        let Some(mut w) = self.w.take() else {
            return Err(Error::BadLog { path, reason: "the log was already finished".into() });
        };
        w.finish().map_err(|e| mcap_err(&path, e))?;
        w.into_inner().stage()
    }

    /// Drops the file unfinished: its temporary file goes, the file at its path stays as it was.
    pub fn abort(&mut self) {
        self.w = None;
        self.ids = None;
    }
}
