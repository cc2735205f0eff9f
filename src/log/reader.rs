//! A streaming MCAP reader that survives damage and hostile files: it maps what can be read,
//! counts what cannot, and never allocates what a file merely claims.
//!
//! The records are framed here (opcode, length, body), on any byte stream:
//! - no record but a chunk is loaded when longer than [`MAX_RECORD`] (4 MiB); records that are
//!   not needed (attachments, indexes, statistics, records of unknown opcode — those counted) are
//!   skipped without being loaded;
//! - a chunk longer than [`ReadOptions::max_chunk`] (default 16 MiB, `--max-chunk-mib` to raise)
//!   is skipped with a warning that names the flag, and so is one whose declared uncompressed size
//!   is; a chunk is decompressed into at most its declared size (a zstd bomb stops there) and its
//!   CRC checked *before* any of its messages are handed on; a bad chunk is skipped and its
//!   messages counted from the message indexes that follow it;
//! - a length that runs past the end of the file breaks the framing: reading resumes at the next
//!   chunk the summary lists, if the file has an intact summary;
//! - a file cut anywhere yields everything before the cut, including the complete records of a
//!   chunk cut in half (decompressed as far as its bytes go), and says where it is cut;
//! - a file read through a pipe (`/dev/stdin`, a FIFO) is read as a stream: no summary, no
//!   resuming, the same records otherwise;
//! - schemas and channels are taken from the data section and from the summary, whichever has
//!   them (the spec allows a summary that repeats channels but not their schemas); an id defined
//!   twice with different contents is damage, and the first definition stands; a summary whose
//!   CRC does not match is damage, and is not used;
//! - the data section ends at its Data End record: the summary's records after it are never
//!   read as data (a file that ends in its footer is read on from there; a stream or a cut file
//!   is framed on to its end, its records skipped), and its records of unknown opcode are counted
//!   with the data section's.
//!
//! Memory is one chunk at a time (its compressed and its decompressed bytes), whatever the
//! file's length.

use super::records::{self, op, Rec};
pub use super::report::ReadReport;
use crate::error::{Error, Result};
use std::collections::BTreeMap;
use std::fs::File;
use std::io::{BufReader, Read, Seek, SeekFrom};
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

/// The summary section of a file, when it has an intact one.
#[derive(Clone, Debug, Default)]
struct Summary {
    schemas: BTreeMap<u16, Arc<SchemaInfo>>,
    channels: BTreeMap<u16, ChannelDef>,
    chunk_offsets: Vec<u64>,
    message_count: Option<u64>,
    /// Its records of unknown opcode.
    unknown_records: u64,
}

/// A channel record before its first message: its schema is looked up when that comes.
#[derive(Clone, Debug, PartialEq, Eq)]
struct ChannelDef {
    topic: String,
    message_encoding: String,
    schema_id: u16,
}

/// A byte source: a file (seekable) or a stream.
trait Input: Read {
    /// Moves to `pos`; false when the input cannot seek.
    fn seek_to(&mut self, pos: u64) -> std::io::Result<bool>;

    /// Skips `n` bytes (by seeking where the input can); returns how many were there.
    fn skip(&mut self, n: u64) -> std::io::Result<u64> {
        std::io::copy(&mut self.take(n), &mut std::io::sink())
    }
}

/// A file, or a pipe that cannot seek.
struct FileInput {
    r: BufReader<File>,
    seekable: bool,
}

impl Read for FileInput {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        self.r.read(buf)
    }
}

impl Input for FileInput {
    fn seek_to(&mut self, pos: u64) -> std::io::Result<bool> {
        if !self.seekable {
            return Ok(false);
        }
        self.r.seek(SeekFrom::Start(pos)).map(|_| true)
    }

    fn skip(&mut self, n: u64) -> std::io::Result<u64> {
        // The caller checked that the bytes are there (the file's size is known when it seeks).
        match (self.seekable, i64::try_from(n)) {
            (true, Ok(k)) => self.r.seek_relative(k).map(|_| n),
            _ => std::io::copy(&mut (&mut self.r).take(n), &mut std::io::sink()),
        }
    }
}

impl Input for std::io::Cursor<&[u8]> {
    fn seek_to(&mut self, pos: u64) -> std::io::Result<bool> {
        self.set_position(pos);
        Ok(true)
    }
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

/// A byte stream that cannot seek (a decompressor, a socket).
struct StreamInput<R: Read>(R);

impl<R: Read> Read for StreamInput<R> {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        self.0.read(buf)
    }
}

impl<R: Read> Input for StreamInput<R> {
    fn seek_to(&mut self, _pos: u64) -> std::io::Result<bool> {
        Ok(false)
    }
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

/// How reading a stretch of records ended.
enum Stop {
    /// The footer.
    End,
    /// The input ends inside (or just before) the record that starts at this offset; the bytes
    /// of it that were there.
    Eof { at: u64, partial: Vec<u8> },
    /// The framing is broken at this offset.
    Broken { at: u64, reason: String },
}

struct State {
    schemas: BTreeMap<u16, Arc<SchemaInfo>>,
    channels: BTreeMap<u16, ChannelDef>,
    announced: BTreeMap<u16, Arc<ChannelInfo>>,
    /// After a skipped chunk, its message indexes tell how many messages were lost.
    skipping_indexes: bool,
    opts: ReadOptions,
    /// The size of the input, when known.
    size: Option<u64>,
    /// Whether the input has an intact summary (then it is not cut: a record running past its
    /// end is broken framing).
    has_summary: bool,
    /// Where the footer starts, when the input ends in one (and the magic).
    footer_at: Option<u64>,
    /// Whether the data section has ended (its Data End record was read): what follows is the
    /// summary, read from the end or not at all, never as data.
    data_ended: bool,
    /// The intact summary's records of unknown opcode (counted when it is not read through).
    summary_unknown_records: u64,
    /// The zstd context, made at the first zstd chunk and used for every one after it.
    zstd: Option<zstd::bulk::Decompressor<'static>>,
}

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
    let mut magic = Vec::with_capacity(8);
    let got = (&mut input).take(8).read_to_end(&mut magic).map_err(|e| Error::io(path, e))?;
    if got < 8 || magic[..] != MAGIC[..] {
        let what = if got < 8 && magic[..] == MAGIC[..got] && got > 0 {
            format!("the file is cut at byte {got}, inside the MCAP magic")
        } else {
            let n = size.map(|s| format!("; {s} bytes")).unwrap_or_default();
            format!("not an MCAP file (it does not start with the MCAP magic{n})")
        };
        return Err(Error::BadLog { path: path.to_path_buf(), reason: what });
    }
    let mut st = State {
        schemas: BTreeMap::new(),
        channels: BTreeMap::new(),
        announced: BTreeMap::new(),
        skipping_indexes: false,
        opts: *opts,
        size,
        has_summary: false,
        footer_at: None,
        data_ended: false,
        summary_unknown_records: 0,
        zstd: None,
    };
    let summary = match size {
        Some(size) => read_summary(&mut input, size, &mut st.footer_at, &mut report),
        None => None,
    };
    if let Some(s) = &summary {
        report.has_summary = true;
        st.has_summary = true;
        report.summary_messages = s.message_count;
        st.schemas = s.schemas.clone();
        st.channels = s.channels.clone();
        st.summary_unknown_records = s.unknown_records;
    }
    let mut offset = 8u64;
    loop {
        if !input.seek_to(offset).map_err(|e| Error::io(path, e))? && offset != 8 {
            break;
        }
        match read_records(&mut input, offset, &mut st, &mut report, &mut on_event) {
            (Stop::End, end) => {
                report.file_bytes = report.file_bytes.max(end);
                break;
            }
            (Stop::Eof { at, partial }, end) => {
                // The input ends inside a record: a cut. Recover what the tail holds.
                let end = size.unwrap_or(end);
                report.file_bytes = report.file_bytes.max(end);
                report.truncated_at = Some(end);
                let lost = end.saturating_sub(at);
                recover_tail(&partial, at, &mut st, &mut report, &mut on_event);
                report.bytes_lost += lost;
                report.warn(format!(
                    "the file is cut at byte {end}: the record at byte {at} is incomplete ({lost} bytes not readable)"
                ));
                break;
            }
            (Stop::Broken { at, reason }, end) => {
                report.file_bytes = report.file_bytes.max(end);
                let next = summary.as_ref().and_then(|s| s.chunk_offsets.iter().copied().find(|&o| o > at));
                let total = size.unwrap_or(end);
                match next {
                    Some(n) if size.is_some() => {
                        report.bytes_lost += n - at;
                        report.warn(format!(
                            "damaged record at byte {at} ({reason}); resuming at the next chunk, byte {n} ({} bytes skipped)",
                            n - at
                        ));
                        offset = n;
                        st.skipping_indexes = false;
                    }
                    _ => {
                        report.bytes_lost += total.saturating_sub(at);
                        report.warn(format!(
                            "damaged record at byte {at} ({reason}); nothing after it can be read ({} bytes)",
                            total.saturating_sub(at)
                        ));
                        break;
                    }
                }
            }
        }
    }
    if let Some(n) = report.summary_messages {
        let missing = n.saturating_sub(report.messages + report.messages_lost);
        if missing > 0 && !report.is_clean() {
            report.messages_lost += missing;
        }
    }
    Ok(report)
}

/// Reads up to `n` bytes (fewer at the end of the input).
fn read_up_to(input: &mut impl Read, n: u64, buf: &mut Vec<u8>) -> std::io::Result<()> {
    buf.clear();
    input.take(n).read_to_end(buf)?;
    Ok(())
}

/// Reads records from `input`, positioned at `start` (after the magic, or at a chunk). Returns
/// how it stopped and the offset reached.
fn read_records(
    input: &mut impl Input,
    start: u64,
    st: &mut State,
    report: &mut ReadReport,
    on_event: &mut impl FnMut(Event<'_>),
) -> (Stop, u64) {
    let mut offset = start;
    let mut body = Vec::new();
    let mut head = Vec::with_capacity(9);
    loop {
        let at = offset;
        if let Err(e) = read_up_to(input, 9, &mut head) {
            return (Stop::Broken { at, reason: format!("read error: {e}") }, offset);
        }
        if head.len() < 9 {
            // The end of the input without a footer: cut between records, or inside a header.
            return (Stop::Eof { at, partial: std::mem::take(&mut head) }, offset + head.len() as u64);
        }
        let opcode = head[0];
        let len = u64::from_le_bytes(head[1..9].try_into().expect("8 bytes"));
        let left = st.size.map(|s| s.saturating_sub(at + 9));
        let limit = if opcode == op::CHUNK { st.opts.max_chunk } else { MAX_RECORD };
        // After the data section only the footer is read: the summary's records are the
        // summary's (read from the end when it checks out), not data.
        let wanted = opcode == op::FOOTER
            || (!st.data_ended
                && matches!(
                    opcode,
                    op::HEADER | op::SCHEMA | op::CHANNEL | op::MESSAGE | op::CHUNK | op::METADATA
                ));
        if let Some(left) = left.filter(|l| len > *l) {
            if st.has_summary {
                // The file has its footer and summary, so it is not cut: the length is wrong.
                return (
                    Stop::Broken { at, reason: format!("record of {len} bytes, opcode {opcode:#04x}") },
                    offset,
                );
            }
            // The file ends inside this record: cut. Keep what a chunk has of its bytes.
            let mut partial = head.clone();
            if opcode == op::CHUNK {
                let mut rest = Vec::new();
                let _ = read_up_to(input, st.opts.max_chunk.min(left), &mut rest);
                partial.extend(rest);
            }
            return (Stop::Eof { at, partial }, at + 9 + left);
        }
        if !wanted || len > limit {
            if opcode == op::MESSAGE_INDEX && st.skipping_indexes && len >= 6 {
                // channel id (u16), then the records' byte length (u32): 16 bytes each.
                let mut h = Vec::new();
                let _ = read_up_to(input, 6, &mut h);
                if h.len() == 6 {
                    let bytes = u32::from_le_bytes(h[2..6].try_into().expect("4 bytes"));
                    report.messages_lost += u64::from(bytes) / 16;
                }
                let _ = input.skip(len - h.len() as u64);
            } else if len > limit && wanted {
                let skipped = input.skip(len).unwrap_or(0);
                if skipped < len {
                    return (Stop::Eof { at, partial: Vec::new() }, at + 9 + skipped);
                }
                if opcode == op::CHUNK {
                    report.chunks += 1;
                    report.chunks_skipped += 1;
                    report.chunks_too_large += 1;
                    st.skipping_indexes = true;
                    report.warn(format!(
                        "chunk at byte {at} skipped: {} MiB, above the limit of {} MiB (raise it with --max-chunk-mib)",
                        len.div_ceil(1 << 20),
                        st.opts.max_chunk >> 20
                    ));
                } else {
                    report.oversized_records += 1;
                    report.warn(format!(
                        "record at byte {at} (opcode {opcode:#04x}) skipped: {len} bytes, above the {} MiB such a record may have",
                        MAX_RECORD >> 20
                    ));
                }
                report.bytes_lost += 9 + len;
            } else {
                let skipped = input.skip(len).unwrap_or(0);
                if skipped < len {
                    return (Stop::Eof { at, partial: Vec::new() }, at + 9 + skipped);
                }
                if !is_known(opcode) {
                    report.unknown_records += 1;
                }
                if opcode == op::DATA_END {
                    st.data_ended = true;
                    if let Some(footer_at) = st.footer_at {
                        // The file ends in its footer: the summary between is not data.
                        report.unknown_records += st.summary_unknown_records;
                        return (Stop::End, footer_at + 29 + 8);
                    }
                }
            }
            offset = at + 9 + len;
            continue;
        }
        if let Err(e) = read_up_to(input, len, &mut body) {
            return (Stop::Broken { at, reason: format!("read error: {e}") }, offset);
        }
        if (body.len() as u64) < len {
            let mut partial = head.clone();
            partial.extend_from_slice(&body);
            return (Stop::Eof { at, partial }, at + 9 + body.len() as u64);
        }
        offset = at + 9 + len;
        if opcode == op::FOOTER {
            return (Stop::End, offset + 8);
        }
        if let Err(reason) = handle_record(opcode, &body, at, st, report, on_event) {
            return (Stop::Broken { at, reason }, offset);
        }
    }
}

/// Whether this reader knows `opcode` (0x01–0x0F).
fn is_known(opcode: u8) -> bool {
    (op::HEADER..=op::DATA_END).contains(&opcode)
}

fn handle_record(
    opcode: u8,
    data: &[u8],
    at: u64,
    st: &mut State,
    report: &mut ReadReport,
    on_event: &mut impl FnMut(Event<'_>),
) -> std::result::Result<(), String> {
    if opcode == op::CHUNK {
        st.skipping_indexes = false;
        let Rec::Chunk { uncompressed_size, uncompressed_crc, compression, records: compressed } =
            records::parse(opcode, data).map_err(|e| format!("chunk does not parse: {e}"))?
        else {
            return Err("not a chunk".into());
        };
        report.chunks += 1;
        let max = st.opts.max_chunk;
        match open_chunk(uncompressed_size, uncompressed_crc, &compression, compressed, max, &mut st.zstd) {
            Ok(plain) => {
                if let Err(e) = inner_records(&plain, st, report, on_event) {
                    report.chunks_skipped += 1;
                    report.warn(format!("chunk at byte {at}: {e}; the rest of the chunk is skipped"));
                }
            }
            Err(e) => {
                report.chunks_skipped += 1;
                report.bytes_lost += 9 + data.len() as u64;
                st.skipping_indexes = true;
                report.warn(format!("chunk at byte {at} skipped: {e}"));
            }
        }
        return Ok(());
    }
    match records::parse(opcode, data) {
        Ok(Rec::Header { profile, library }) => {
            report.profile = profile;
            report.library = library;
        }
        Ok(rec) => handle_plain(rec, st, report, on_event),
        Err(e) => return Err(format!("record (opcode {opcode:#04x}) does not parse: {e}")),
    }
    Ok(())
}

/// Decompresses and checks a chunk, allocating at most `max` bytes.
fn open_chunk(
    size: u64,
    crc: u32,
    compression: &str,
    compressed: &[u8],
    max: u64,
    zstd: &mut Option<zstd::bulk::Decompressor<'static>>,
) -> std::result::Result<Vec<u8>, String> {
    if size > max {
        return Err(format!(
            "it declares {} MiB uncompressed, above the limit of {} MiB (raise it with --max-chunk-mib)",
            size.div_ceil(1 << 20),
            max >> 20
        ));
    }
    let plain = decompress(compression, compressed, size as usize, zstd)?;
    if plain.len() as u64 != size {
        return Err(format!("{} bytes decompressed, {size} expected", plain.len()));
    }
    if crc != 0 {
        let got = crc32fast::hash(&plain);
        if got != crc {
            return Err(format!("bad CRC (expected {crc:08X}, got {got:08X})"));
        }
    }
    Ok(plain)
}

/// Decompresses into at most `size` bytes: more is an error, never an allocation. `zstd` is the
/// context zstd frames are decompressed with (made here when there is none yet).
fn decompress(
    compression: &str,
    data: &[u8],
    size: usize,
    zstd: &mut Option<zstd::bulk::Decompressor<'static>>,
) -> std::result::Result<Vec<u8>, String> {
    match compression {
        "" => Ok(data.to_vec()),
        "zstd" => {
            let d = match zstd {
                Some(d) => d,
                None => zstd.insert(zstd::bulk::Decompressor::new().map_err(|e| format!("zstd: {e}"))?),
            };
            d.decompress(data, size).map_err(|e| format!("zstd: {e}"))
        }
        "lz4" => {
            let mut out = Vec::with_capacity(size);
            let mut d = lz4::Decoder::new(data).map_err(|e| format!("lz4: {e}"))?;
            (&mut d).take(size as u64 + 1).read_to_end(&mut out).map_err(|e| format!("lz4: {e}"))?;
            Ok(out)
        }
        other => Err(format!("unsupported compression `{other}`")),
    }
}

/// Splits a buffer of records into (opcode, body), stopping at the first incomplete one.
fn records(buf: &[u8]) -> impl Iterator<Item = (u8, &[u8])> {
    let mut at = 0usize;
    std::iter::from_fn(move || {
        let head = buf.get(at..at + 9)?;
        let len = u64::from_le_bytes(head[1..9].try_into().ok()?);
        let end = (at as u64 + 9).checked_add(len)?;
        let body = buf.get(at + 9..usize::try_from(end).ok()?)?;
        let opcode = head[0];
        at = end as usize;
        Some((opcode, body))
    })
}

/// Hands on the records of a decompressed chunk.
fn inner_records(
    plain: &[u8],
    st: &mut State,
    report: &mut ReadReport,
    on_event: &mut impl FnMut(Event<'_>),
) -> std::result::Result<(), String> {
    let mut used = 0usize;
    for (opcode, body) in records(plain) {
        used += 9 + body.len();
        if !is_known(opcode) {
            report.unknown_records += 1;
            continue;
        }
        let rec = records::parse(opcode, body).map_err(|e| format!("inner record does not parse: {e}"))?;
        handle_plain(rec, st, report, on_event);
    }
    if used != plain.len() {
        return Err(format!("{} bytes at its end are not a record", plain.len() - used));
    }
    Ok(())
}

/// Keeps a schema; a second definition of its id with other contents is damage.
fn define_schema(s: SchemaInfo, st: &mut State, report: &mut ReadReport) {
    match st.schemas.get(&s.id) {
        None => {
            st.schemas.insert(s.id, Arc::new(s));
        }
        Some(old) if **old == s => {}
        Some(old) => {
            report.conflicts += 1;
            let msg = format!(
                "schema {} is defined twice with different contents (`{}`, then `{}`): the first is used",
                s.id, old.name, s.name
            );
            report.warn(msg);
        }
    }
}

/// Keeps a channel; a second definition of its id with other contents is damage.
fn define_channel(id: u16, c: ChannelDef, st: &mut State, report: &mut ReadReport) {
    match st.channels.get(&id) {
        None => {
            st.channels.insert(id, c);
        }
        Some(old) if *old == c => {}
        Some(old) => {
            report.conflicts += 1;
            let msg = format!(
                "channel {id} is defined twice with different contents (`{}`, then `{}`): the first is used",
                old.topic, c.topic
            );
            report.warn(msg);
        }
    }
}

fn handle_plain(rec: Rec<'_>, st: &mut State, report: &mut ReadReport, on_event: &mut impl FnMut(Event<'_>)) {
    match rec {
        Rec::Schema { id, name, encoding, data } if id != 0 => {
            define_schema(SchemaInfo { id, name, encoding, data: data.to_vec() }, st, report)
        }
        Rec::Channel { id, schema_id, topic, message_encoding } => {
            define_channel(id, ChannelDef { topic, message_encoding, schema_id }, st, report)
        }
        Rec::Message { channel_id: id, log_time, publish_time, data } => {
            let channel = match st.announced.entry(id) {
                std::collections::btree_map::Entry::Occupied(e) => e.into_mut(),
                std::collections::btree_map::Entry::Vacant(e) => {
                    let Some(def) = st.channels.get(&id) else {
                        report.unknown_channel += 1;
                        if report.unknown_channel == 1 {
                            report.warn(format!("messages on channel {id} which was never declared"));
                        }
                        return;
                    };
                    let info = Arc::new(ChannelInfo {
                        id,
                        topic: def.topic.clone(),
                        message_encoding: def.message_encoding.clone(),
                        schema: st.schemas.get(&def.schema_id).cloned(),
                    });
                    let channel = e.insert(info);
                    on_event(Event::Channel(channel));
                    channel
                }
            };
            report.messages += 1;
            *report.per_channel.entry(id).or_default() += 1;
            on_event(Event::Message { channel, log_time, publish_time, data });
        }
        Rec::Metadata { name, values } => on_event(Event::Metadata { name: &name, values: &values }),
        _ => {}
    }
}

/// Reads the summary from the end of the file: footer, summary records, and its CRC. `None`
/// when the file has none that checks out (cut, damaged, too large, or written without one);
/// a summary that is there but does not check out is reported as damage. `footer_at_found` is
/// set when the file ends in a footer and the magic, whatever its summary.
fn read_summary(
    input: &mut impl Input,
    size: u64,
    footer_at_found: &mut Option<u64>,
    report: &mut ReadReport,
) -> Option<Summary> {
    const FOOTER_LEN: u64 = 1 + 8 + 20;
    if size < 8 + FOOTER_LEN + 8 {
        return None;
    }
    let footer_at = size - FOOTER_LEN - 8;
    input.seek_to(footer_at).ok()?;
    let mut tail = Vec::new();
    read_up_to(input, FOOTER_LEN + 8, &mut tail).ok()?;
    if tail.len() as u64 != FOOTER_LEN + 8 || &tail[FOOTER_LEN as usize..] != MAGIC || tail[0] != op::FOOTER {
        return None;
    }
    *footer_at_found = Some(footer_at);
    let summary_start = u64::from_le_bytes(tail[9..17].try_into().ok()?);
    let summary_crc = u32::from_le_bytes(tail[25..29].try_into().ok()?);
    if summary_start == 0 {
        return None;
    }
    let damaged = |report: &mut ReadReport, why: String| {
        report.summary_damaged = true;
        report.warn(format!("the summary {why}: its index is not used, the file is read from the start"));
        None
    };
    if summary_start > footer_at || summary_start < 8 {
        return damaged(report, format!("starts at byte {summary_start}, outside the file"));
    }
    let len = footer_at - summary_start;
    if len > MAX_SUMMARY {
        report.warn(format!(
            "the summary has {} MiB, above the {} MiB read: the file is read from the start without it",
            len >> 20,
            MAX_SUMMARY >> 20
        ));
        return None;
    }
    input.seek_to(summary_start).ok()?;
    let mut buf = Vec::new();
    read_up_to(input, len, &mut buf).ok()?;
    if summary_crc != 0 {
        let mut h = crc32fast::Hasher::new();
        h.update(&buf);
        h.update(&tail[..25]);
        let crc = h.finalize();
        if crc != summary_crc {
            return damaged(report, format!("has a bad CRC (expected {summary_crc:08X}, got {crc:08X})"));
        }
    }
    let mut s = Summary::default();
    let mut st = State {
        schemas: BTreeMap::new(),
        channels: BTreeMap::new(),
        announced: BTreeMap::new(),
        skipping_indexes: false,
        opts: ReadOptions::default(),
        size: None,
        has_summary: false,
        footer_at: None,
        data_ended: false,
        summary_unknown_records: 0,
        zstd: None,
    };
    let mut used = 0usize;
    for (opcode, body) in records(&buf) {
        used += 9 + body.len();
        if !is_known(opcode) {
            s.unknown_records += 1;
            continue;
        }
        match records::parse(opcode, body) {
            Ok(Rec::Schema { id, name, encoding, data }) if id != 0 => {
                define_schema(SchemaInfo { id, name, encoding, data: data.to_vec() }, &mut st, report)
            }
            Ok(Rec::Channel { id, schema_id, topic, message_encoding }) => {
                define_channel(id, ChannelDef { topic, message_encoding, schema_id }, &mut st, report)
            }
            Ok(Rec::ChunkIndex { chunk_start_offset }) => s.chunk_offsets.push(chunk_start_offset),
            Ok(Rec::Statistics { message_count }) => s.message_count = Some(message_count),
            Ok(_) => {}
            Err(e) => return damaged(report, format!("has a record that does not parse ({e})")),
        }
    }
    if used != buf.len() {
        return damaged(report, format!("ends in {} bytes that are not a record", buf.len() - used));
    }
    s.schemas = st.schemas;
    s.channels = st.channels;
    s.chunk_offsets.sort_unstable();
    s.chunk_offsets.dedup();
    Some(s)
}

/// Reads the tail of a cut file: the complete records of a cut chunk, as far as its compressed
/// bytes go (into at most the chunk limit).
fn recover_tail(
    partial: &[u8],
    at: u64,
    st: &mut State,
    report: &mut ReadReport,
    on_event: &mut impl FnMut(Event<'_>),
) {
    // opcode, length, then the chunk header: start, end, size, crc, compression, compressed size.
    if partial.first() != Some(&op::CHUNK) || partial.len() < 9 + 32 {
        return;
    }
    let h = &partial[9..];
    let get_u32 = |o: usize| h.get(o..o + 4).and_then(|b| b.try_into().ok()).map(u32::from_le_bytes);
    let Some(clen) = get_u32(28) else { return };
    let comp_end = 32 + clen as usize;
    let Some(compression) = h.get(32..comp_end).and_then(|b| std::str::from_utf8(b).ok()) else { return };
    let Some(size_field) = h.get(16..24).and_then(|b| b.try_into().ok()).map(u64::from_le_bytes) else {
        return;
    };
    let Some(data) = h.get(comp_end + 8..) else { return };
    let size = size_field.min(st.opts.max_chunk);
    let mut plain = Vec::new();
    let ok = match compression {
        "" => {
            plain.extend_from_slice(&data[..data.len().min(size as usize)]);
            true
        }
        "zstd" => match zstd::stream::read::Decoder::new(data) {
            Ok(d) => {
                let _ = d.take(size).read_to_end(&mut plain);
                true
            }
            Err(_) => false,
        },
        "lz4" => match lz4::Decoder::new(data) {
            Ok(d) => {
                let _ = d.take(size).read_to_end(&mut plain);
                true
            }
            Err(_) => false,
        },
        _ => false,
    };
    if !ok {
        return;
    }
    let before = report.messages;
    for (opcode, body) in records(&plain) {
        if !is_known(opcode) {
            continue;
        }
        let Ok(rec) = records::parse(opcode, body) else { break };
        handle_plain(rec, st, report, on_event);
    }
    let recovered = report.messages - before;
    if recovered > 0 {
        report.warn(format!(
            "recovered {recovered} messages from the cut chunk at byte {at} (its CRC cannot be checked)"
        ));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn log_bytes(chunked: bool, repeat_schemas: bool) -> Vec<u8> {
        let mut buf = std::io::Cursor::new(Vec::new());
        {
            let opts = mcap::WriteOptions::new()
                .use_chunks(chunked)
                .compression(Some(mcap::Compression::Zstd))
                .repeat_schemas(repeat_schemas);
            let mut w = opts.create(&mut buf).unwrap();
            let s = w.add_schema("test.Thing", "jsonschema", b"{}").unwrap();
            let c = w.add_channel(s, "/thing", "json", &BTreeMap::new()).unwrap();
            for k in 0..100u32 {
                let h = mcap::records::MessageHeader {
                    channel_id: c,
                    sequence: k,
                    log_time: k as u64,
                    publish_time: k as u64,
                };
                w.write_to_known_channel(&h, b"{\"a\": 1}").unwrap();
            }
            w.finish().unwrap();
        }
        buf.into_inner()
    }

    fn read_all(bytes: &[u8]) -> (ReadReport, Vec<Option<String>>) {
        let mut schemas = Vec::new();
        let r = read_bytes(bytes, Path::new("t.mcap"), &ReadOptions::default(), |ev| {
            if let Event::Channel(c) = ev {
                schemas.push(c.schema.as_ref().map(|s| s.name.clone()));
            }
        })
        .unwrap();
        (r, schemas)
    }

    #[test]
    fn channels_find_their_schema_whether_or_not_the_summary_repeats_it() {
        for chunked in [true, false] {
            for repeat in [true, false] {
                let (r, schemas) = read_all(&log_bytes(chunked, repeat));
                assert_eq!(r.messages, 100, "chunked {chunked}, repeat {repeat}");
                assert!(r.is_clean(), "{r:?}");
                assert_eq!(
                    schemas,
                    vec![Some("test.Thing".to_string())],
                    "chunked {chunked}, repeat {repeat}"
                );
            }
        }
    }

    #[test]
    fn a_summary_with_a_bad_crc_is_damage() {
        let mut b = log_bytes(true, true);
        // The summary CRC sits 12 bytes before the end (4 CRC bytes, then the 8-byte magic).
        let at = b.len() - 12;
        b[at] ^= 0xff;
        let (r, _) = read_all(&b);
        assert!(r.summary_damaged && !r.is_clean(), "{r:?}");
        assert_eq!(r.messages, 100, "the data section is still read");
        assert!(r.warnings.iter().any(|w| w.contains("bad CRC")), "{:?}", r.warnings);
    }

    #[test]
    fn records_of_unknown_opcode_are_skipped_and_counted() {
        let b = log_bytes(false, true);
        // Insert an unknown record (opcode 0x80, 5 bytes) after the header record.
        let hlen = u64::from_le_bytes(b[9..17].try_into().unwrap()) as usize;
        let cut = 8 + 9 + hlen;
        let mut x = b[..cut].to_vec();
        x.push(0x80);
        x.extend_from_slice(&5u64.to_le_bytes());
        x.extend_from_slice(b"hello");
        x.extend_from_slice(&b[cut..]);
        let r = read_bytes(&x, Path::new("t"), &ReadOptions::default(), |_| {}).unwrap();
        assert_eq!(r.unknown_records, 1);
        assert_eq!(r.messages, 100);
    }

    #[test]
    fn a_damaged_summary_is_not_read_as_data() {
        let b = log_bytes(true, true);
        let footer = b.len() - 8 - 29;
        let start = u64::from_le_bytes(b[footer + 9..footer + 17].try_into().unwrap()) as usize;
        // The summary's schema record (the first of the summary) renamed: its CRC no longer matches.
        assert_eq!(b[start], op::SCHEMA);
        let mut x = b.clone();
        x[start + 9 + 2 + 4] = b'X';
        for (bytes, stream) in [(&x, false), (&x, true), (&b, true)] {
            let mut names = Vec::new();
            let on = |ev: Event<'_>| {
                if let Event::Channel(c) = ev {
                    names.push(c.schema.as_ref().map(|s| s.name.clone()));
                }
            };
            let r = if stream {
                read_stream(&bytes[..], Path::new("t"), &ReadOptions::default(), on).unwrap()
            } else {
                read_bytes(bytes, Path::new("t"), &ReadOptions::default(), on).unwrap()
            };
            assert_eq!(r.messages, 100);
            assert_eq!(names, vec![Some("test.Thing".to_string())]);
            // Damage is the CRC (a stream does not see it), never a schema defined twice.
            assert_eq!(r.conflicts, 0, "{r:?}");
            assert_eq!(r.summary_damaged, !stream && bytes == &x, "{r:?}");
            assert_eq!(r.is_clean(), stream || bytes != &x, "{r:?}");
        }
    }

    #[test]
    fn records_of_unknown_opcode_in_the_summary_are_counted() {
        let b = log_bytes(true, true);
        let footer = b.len() - 8 - 29;
        let start = u64::from_le_bytes(b[footer + 9..footer + 17].try_into().unwrap()) as usize;
        // A private record at the end of the summary, the footer's CRC made again.
        let mut x = b[..footer].to_vec();
        x.push(0x80);
        x.extend_from_slice(&3u64.to_le_bytes());
        x.extend_from_slice(b"abc");
        let mut f = b[footer..footer + 25].to_vec();
        f[17..25].copy_from_slice(&0u64.to_le_bytes());
        let mut h = crc32fast::Hasher::new();
        h.update(&x[start..]);
        h.update(&f);
        f.extend_from_slice(&h.finalize().to_le_bytes());
        x.extend_from_slice(&f);
        x.extend_from_slice(MAGIC);
        for stream in [false, true] {
            let r = if stream {
                read_stream(&x[..], Path::new("t"), &ReadOptions::default(), |_| {}).unwrap()
            } else {
                read_bytes(&x, Path::new("t"), &ReadOptions::default(), |_| {}).unwrap()
            };
            assert!(r.is_clean() && r.has_summary != stream, "{r:?}");
            assert_eq!((r.unknown_records, r.messages), (1, 100), "stream {stream}");
        }
    }

    #[test]
    fn a_chunk_above_the_limit_is_skipped_naming_the_flag() {
        let b = log_bytes(true, true);
        let r = read_bytes(&b, Path::new("t"), &ReadOptions { max_chunk: 16 }, |_| {}).unwrap();
        assert_eq!(r.messages, 0);
        assert!(r.chunks_too_large >= 1 && !r.is_clean());
        assert!(r.warnings.iter().any(|w| w.contains("--max-chunk-mib")), "{:?}", r.warnings);
    }

    #[test]
    fn a_record_claiming_a_gigabyte_allocates_nothing() {
        let mut b = log_bytes(false, true);
        // The header record's length set to 1 GiB: past the end of the file, the framing breaks.
        b[9..17].copy_from_slice(&(1u64 << 30).to_le_bytes());
        let r = read_bytes(&b, Path::new("t"), &ReadOptions::default(), |_| {}).unwrap();
        assert!(!r.is_clean());
        assert!(r.bytes_lost > 0 && r.messages == 0, "{r:?}");
    }
}
