//! A streaming MCAP reader that survives damage and hostile files: it maps what can be read,
//! counts what cannot, and never allocates what a file merely claims.
//!
//! The records are framed (`framing.rs`) on any byte stream (`input.rs`):
//! - no record but a chunk is loaded when longer than [`MAX_RECORD`] (4 MiB); records that are
//!   not needed (attachments, indexes, statistics, records of unknown opcode — those counted) are
//!   skipped without being loaded;
//! - a chunk longer than [`ReadOptions::max_chunk`] (default 16 MiB, `--max-chunk-mib` to raise)
//!   is skipped with a warning that names the flag, and so is one whose declared uncompressed size
//!   is; a chunk is decompressed into at most its declared size (a zstd bomb stops there) and its
//!   CRC checked *before* any of its messages are handed on; a bad chunk is skipped and its
//!   messages counted from the message indexes that follow it (`chunk.rs`);
//! - a length that runs past the end of the file breaks the framing: reading resumes at the next
//!   chunk the summary lists, if the file has an intact summary (`summary.rs`);
//! - the intact summary is a second witness of the data section (`witness.rs`): a chunk index
//!   that names a record which is not a chunk of its length (a damaged opcode: that record is
//!   skipped as the chunk, its messages counted lost from the index), a record that runs over an
//!   indexed chunk, a chunk index outside the data section, a chunk whose messages are not as
//!   many as its index lists, and messages the statistics count that the file does not hold are
//!   damage, said with what was lost;
//! - a file cut anywhere yields everything before the cut, including the complete records of a
//!   chunk cut in half (decompressed as far as its bytes go), and says where it is cut;
//! - a file read through a pipe (`/dev/stdin`, a FIFO) is read as a stream: no summary, no
//!   resuming, no second witness, the same records otherwise;
//! - schemas and channels are taken from the data section and from the summary, whichever has
//!   them (the spec allows a summary that repeats channels but not their schemas); an id defined
//!   twice with different contents is damage, and the first definition stands (`defs.rs`); a
//!   summary whose CRC does not match is damage, and is not used;
//! - the data section ends at its Data End record: the summary's records after it are never
//!   read as data (a file that ends in its footer is read on from there; a stream or a cut file
//!   is framed on to its end, its records skipped), and its records of unknown opcode are counted
//!   with the data section's.
//!
//! Memory is one chunk at a time (its compressed and its decompressed bytes), whatever the
//! file's length. What the reader knows as it goes is kept in `state.rs`.

mod chunk;
mod defs;
mod framing;
mod input;
mod state;
mod summary;
mod witness;

pub use super::report::ReadReport;
use crate::error::{Error, Result};
use framing::{read_records, Stop};
use input::{FileInput, Input, StreamInput};
use state::State;
use std::collections::BTreeMap;
use std::fs::File;
use std::io::{BufReader, Read};
use std::path::Path;
use std::sync::Arc;

/// The largest record other than a chunk that the reader loads \[bytes\] (4 MiB).
pub const MAX_RECORD: u64 = 4 << 20;
/// The default largest chunk, compressed or not \[bytes\] (16 MiB; writers use 1–4 MiB).
pub const DEFAULT_MAX_CHUNK: u64 = 16 << 20;
/// The largest summary section the reader loads \[bytes\] (16 MiB).
pub const MAX_SUMMARY: u64 = 16 << 20;
/// MCAP's magic, at both ends of a file.
pub const MAGIC: &[u8; 8] = b"\x89MCAP0\r\n";

/// How to read.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ReadOptions {
    /// The largest chunk read, compressed and decompressed \[bytes\] (default 16 MiB).
    pub max_chunk: u64,
}

impl Default for ReadOptions {
    fn default() -> Self {
        ReadOptions { max_chunk: DEFAULT_MAX_CHUNK }
    }
}

/// A schema as the reader knows it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SchemaInfo {
    /// Schema id.
    pub id: u16,
    /// Name, e.g. `foxglove.PoseInFrame` or `geometry_msgs/msg/WrenchStamped`.
    pub name: String,
    /// Encoding, e.g. `jsonschema` or `ros2msg`.
    pub encoding: String,
    /// The schema's text.
    pub data: Vec<u8>,
}

/// A channel as the reader knows it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ChannelInfo {
    /// Channel id.
    pub id: u16,
    /// Topic.
    pub topic: String,
    /// Message encoding, e.g. `json` or `cdr`.
    pub message_encoding: String,
    /// Its schema (none: id 0, or never defined).
    pub schema: Option<Arc<SchemaInfo>>,
}

/// What the reader hands on.
#[derive(Debug)]
pub enum Event<'a> {
    /// The start of a file (a bag folder's files come one after the other, each numbering its
    /// schemas and channels anew).
    File {
        /// Its place in the folder, from 0.
        index: usize,
        /// Its path.
        path: &'a Path,
    },
    /// A new channel (before its first message).
    Channel(&'a Arc<ChannelInfo>),
    /// A message.
    Message {
        /// Its channel.
        channel: &'a Arc<ChannelInfo>,
        /// Log time \[ns\].
        log_time: u64,
        /// Publish time \[ns\].
        publish_time: u64,
        /// The encoded message.
        data: &'a [u8],
    },
    /// A metadata record.
    Metadata {
        /// Its name.
        name: &'a str,
        /// Its key–value pairs.
        values: &'a BTreeMap<String, String>,
    },
}

/// Reads `path` from start to end and hands every channel, message and metadata record to
/// `on_event`, in file order. Damage is counted in the returned report, not returned as an
/// error, as long as the file is an MCAP file at all.
///
/// # Errors
/// [`Error::Io`] when the file cannot be opened; [`Error::BadLog`] when it is a directory or not
/// an MCAP file (no magic).
pub fn read(path: &Path, opts: &ReadOptions, on_event: impl FnMut(Event<'_>)) -> Result<ReadReport> {
    let file = File::open(path).map_err(|e| Error::io(path, e))?;
    let meta = file.metadata().map_err(|e| Error::io(path, e))?;
    if meta.is_dir() {
        return Err(Error::BadLog {
            path: path.to_path_buf(),
            reason: "is a directory, not an MCAP file".into(),
        });
    }
    let seekable = meta.is_file();
    let size = seekable.then_some(meta.len());
    let input = FileInput { r: BufReader::with_capacity(1 << 16, file), seekable };
    read_input(input, path, size, opts, on_event)
}

/// [`read`] on bytes in memory (`name` names them in messages).
///
/// # Errors
/// As [`read`].
pub fn read_bytes(
    data: &[u8],
    name: &Path,
    opts: &ReadOptions,
    on_event: impl FnMut(Event<'_>),
) -> Result<ReadReport> {
    read_input(std::io::Cursor::new(data), name, Some(data.len() as u64), opts, on_event)
}

/// [`read`] on a stream that cannot seek (`name` names it in messages): no summary, no
/// resuming after damage; the records as a file's otherwise.
///
/// # Errors
/// As [`read`].
pub fn read_stream(
    stream: impl Read,
    name: &Path,
    opts: &ReadOptions,
    on_event: impl FnMut(Event<'_>),
) -> Result<ReadReport> {
    read_input(StreamInput(std::io::BufReader::with_capacity(1 << 16, stream)), name, None, opts, on_event)
}

/// Reads the input through: the magic, the summary from the end (when the input's size is
/// known), then the records from the start, resuming after broken framing where the summary
/// allows; then what the summary witnesses is checked.
fn read_input<I: Input>(
    mut input: I,
    path: &Path,
    size: Option<u64>,
    opts: &ReadOptions,
    mut on_event: impl FnMut(Event<'_>),
) -> Result<ReadReport> {
    let mut report = ReadReport {
        path: path.to_path_buf(),
        streamed: size.is_none(),
        file_bytes: size.unwrap_or(0),
        ..Default::default()
    };
    check_magic(&mut input, path, size)?;
    let mut st = State::new(opts, size);
    if let Some(size) = size {
        if let Some(s) = summary::read_summary(&mut input, size, &mut st.footer_at, &mut report) {
            st.take_summary(s, &mut report);
        }
    }
    let mut offset = 8u64;
    loop {
        if !input.seek_to(offset).map_err(|e| Error::io(path, e))? && offset != 8 {
            break;
        }
        let (stop, end) = read_records(&mut input, offset, &mut st, &mut report, &mut on_event);
        match stop {
            Stop::End => {
                report.file_bytes = report.file_bytes.max(end);
                break;
            }
            Stop::Eof { at, partial } => {
                cut_at(size.unwrap_or(end), at, &partial, &mut st, &mut report, &mut on_event);
                break;
            }
            Stop::Broken { at, reason } => {
                report.file_bytes = report.file_bytes.max(end);
                match resume_after(at, &reason, size, end, &mut st, &mut report) {
                    Some(next) => offset = next,
                    None => break,
                }
            }
        }
    }
    if st.has_summary {
        st.index.check_reached(&mut report);
        witness::check_statistics(&mut report);
    }
    Ok(report)
}

/// Checks the MCAP magic at the start of the input.
fn check_magic(input: &mut impl Input, path: &Path, size: Option<u64>) -> Result<()> {
    let mut magic = Vec::with_capacity(8);
    let got = input.take(8).read_to_end(&mut magic).map_err(|e| Error::io(path, e))?;
    if got == 8 && magic[..] == MAGIC[..] {
        return Ok(());
    }
    let what = if got < 8 && magic[..] == MAGIC[..got] && got > 0 {
        format!("the file is cut at byte {got}, inside the MCAP magic")
    } else {
        let n = size.map(|s| format!("; {s} bytes")).unwrap_or_default();
        format!("not an MCAP file (it does not start with the MCAP magic{n})")
    };
    Err(Error::BadLog { path: path.to_path_buf(), reason: what })
}

/// The input ends at `end` inside the record at `at` (`partial`: its bytes there): a cut.
/// Recovers what the tail holds.
fn cut_at(
    end: u64,
    at: u64,
    partial: &[u8],
    st: &mut State,
    report: &mut ReadReport,
    on_event: &mut impl FnMut(Event<'_>),
) {
    report.file_bytes = report.file_bytes.max(end);
    report.truncated_at = Some(end);
    let lost = end.saturating_sub(at);
    chunk::recover_tail(partial, at, st, report, on_event);
    report.bytes_lost += lost;
    report.warn(format!(
        "the file is cut at byte {end}: the record at byte {at} is incomplete ({lost} bytes not readable)"
    ));
}

/// The framing is broken at `at`: the offset of the next chunk the summary indexes, where
/// reading resumes (in a file that seeks), or `None` when nothing after `at` can be read.
fn resume_after(
    at: u64,
    reason: &str,
    size: Option<u64>,
    end: u64,
    st: &mut State,
    report: &mut ReadReport,
) -> Option<u64> {
    let next = st.index.next_after(at).filter(|_| size.is_some());
    let Some(n) = next else {
        let total = size.unwrap_or(end);
        report.bytes_lost += total.saturating_sub(at);
        report.warn(format!(
            "damaged record at byte {at} ({reason}); nothing after it can be read ({} bytes)",
            total.saturating_sub(at)
        ));
        return None;
    };
    report.bytes_lost += n - at;
    report.warn(format!(
        "damaged record at byte {at} ({reason}); resuming at the next chunk, byte {n} ({} bytes skipped)",
        n - at
    ));
    st.skipping_indexes = false;
    Some(n)
}

#[cfg(test)]
mod tests;
