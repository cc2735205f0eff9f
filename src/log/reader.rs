//! A streaming MCAP reader that survives damage: it maps what can be read and counts what
//! cannot.
//!
//! Built on the `mcap` crate's sans-io [`LinearReader`], with the defaults that bite changed:
//! - a record-length limit (never more than the file's size, at most [`MAX_RECORD`]), so a
//!   corrupt length field is an error instead of an attempt to allocate terabytes;
//! - chunks are taken whole (`emit_chunks`) and their CRC is checked *before* any of their
//!   messages are handed on; a chunk with a bad CRC is skipped with a warning, its messages
//!   counted from the message indexes that follow it, and the rest of the file is read;
//! - when the framing breaks mid-file (a corrupt length or opcode), reading resumes at the next
//!   chunk the summary's chunk index lists, if the file has an intact summary;
//! - a file cut anywhere yields everything before the cut, including the complete records of a
//!   chunk cut in half (decompressed as far as the bytes go), and says how many bytes were lost.
//!
//! Memory is one chunk at a time, whatever the file's length. Channels and schemas are kept as
//! they come (and from the summary, when there is one), so a skipped chunk does not orphan the
//! channels it declared.

use crate::error::{Error, Result};
use mcap::records::{op, ChunkHeader, Record};
use mcap::sans_io::linear_reader::{LinearReadEvent, LinearReader, LinearReaderOptions};
use std::collections::BTreeMap;
use std::fs::File;
use std::io::{BufReader, Read, Seek, SeekFrom};
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// The largest record the reader accepts \[bytes\] (1 GiB; never more than the file's size).
pub const MAX_RECORD: u64 = 1 << 30;
/// The largest decompressed chunk the reader accepts \[bytes\] (256 MiB; writers use 1–4 MiB).
pub const MAX_CHUNK: u64 = 256 << 20;
/// MCAP's magic, at both ends of a file.
pub const MAGIC: &[u8; 8] = b"\x89MCAP0\r\n";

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
    /// Its schema (id 0: none).
    pub schema: Option<Arc<SchemaInfo>>,
}

/// What the reader hands on.
#[derive(Debug)]
pub enum Event<'a> {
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

/// What was read, and what was lost.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ReadReport {
    /// The file.
    pub path: PathBuf,
    /// Size of the file \[bytes\].
    pub file_bytes: u64,
    /// The header's profile, e.g. `ros2`.
    pub profile: String,
    /// The header's library.
    pub library: String,
    /// Messages handed on.
    pub messages: u64,
    /// Chunks read.
    pub chunks: u64,
    /// Chunks skipped (bad CRC, bad compression, bad inner records).
    pub chunks_skipped: u64,
    /// Messages known to be lost in skipped chunks (from their message indexes).
    pub messages_lost: u64,
    /// Bytes that could not be read (skipped chunks, a damaged stretch, a cut tail).
    pub bytes_lost: u64,
    /// Messages on channels that were never declared.
    pub unknown_channel: u64,
    /// The file ends before its footer: cut at this offset.
    pub truncated_at: Option<u64>,
    /// Whether the file had an intact summary.
    pub has_summary: bool,
    /// Message count the summary's statistics give, if any.
    pub summary_messages: Option<u64>,
    /// Messages per channel id, as read.
    pub per_channel: BTreeMap<u16, u64>,
    /// What went wrong, in order, one line each.
    pub warnings: Vec<String>,
}

impl ReadReport {
    /// True when nothing was lost or skipped.
    pub fn is_clean(&self) -> bool {
        self.chunks_skipped == 0
            && self.messages_lost == 0
            && self.bytes_lost == 0
            && self.unknown_channel == 0
            && self.truncated_at.is_none()
    }

    fn warn(&mut self, w: String) {
        if self.warnings.len() < 1000 {
            self.warnings.push(w);
        }
    }
}

/// The summary section of a file, when it has an intact one.
#[derive(Clone, Debug, Default)]
pub struct Summary {
    /// Schemas by id.
    pub schemas: BTreeMap<u16, Arc<SchemaInfo>>,
    /// Channels by id.
    pub channels: BTreeMap<u16, Arc<ChannelInfo>>,
    /// Offsets of the chunks, in file order.
    pub chunk_offsets: Vec<u64>,
    /// Total message count from the statistics.
    pub message_count: Option<u64>,
    /// Messages per channel from the statistics.
    pub channel_message_counts: BTreeMap<u16, u64>,
    /// Message start and end times from the statistics \[ns\].
    pub time_range: Option<(u64, u64)>,
}

/// Reads the summary from the end of the file: footer, summary records, and its CRC. `None`
/// when the file has no intact summary (cut, damaged, or written without one).
pub fn read_summary(file: &mut File, size: u64) -> Option<Summary> {
    const FOOTER_LEN: u64 = 1 + 8 + 20;
    if size < 8 + FOOTER_LEN + 8 {
        return None;
    }
    let mut tail = [0u8; (FOOTER_LEN + 8) as usize];
    file.seek(SeekFrom::Start(size - FOOTER_LEN - 8)).ok()?;
    file.read_exact(&mut tail).ok()?;
    if &tail[FOOTER_LEN as usize..] != MAGIC || tail[0] != op::FOOTER {
        return None;
    }
    let summary_start = u64::from_le_bytes(tail[9..17].try_into().ok()?);
    let summary_crc = u32::from_le_bytes(tail[25..29].try_into().ok()?);
    let footer_at = size - FOOTER_LEN - 8;
    if summary_start == 0 || summary_start > footer_at {
        return None;
    }
    let len = footer_at - summary_start;
    if len > MAX_RECORD {
        return None;
    }
    let mut buf = vec![0u8; len as usize];
    file.seek(SeekFrom::Start(summary_start)).ok()?;
    file.read_exact(&mut buf).ok()?;
    if summary_crc != 0 {
        let mut h = crc32fast::Hasher::new();
        h.update(&buf);
        h.update(&tail[..25]);
        if h.finalize() != summary_crc {
            return None;
        }
    }
    let mut s = Summary::default();
    for (opcode, body) in records(&buf) {
        match mcap::parse_record(opcode, body) {
            Ok(Record::Schema { header, data }) => {
                s.schemas.insert(
                    header.id,
                    Arc::new(SchemaInfo {
                        id: header.id,
                        name: header.name,
                        encoding: header.encoding,
                        data: data.into_owned(),
                    }),
                );
            }
            Ok(Record::Channel(c)) => {
                let schema = s.schemas.get(&c.schema_id).cloned();
                s.channels.insert(
                    c.id,
                    Arc::new(ChannelInfo {
                        id: c.id,
                        topic: c.topic,
                        message_encoding: c.message_encoding,
                        schema,
                    }),
                );
            }
            Ok(Record::ChunkIndex(ci)) => s.chunk_offsets.push(ci.chunk_start_offset),
            Ok(Record::Statistics(st)) => {
                s.message_count = Some(st.message_count);
                s.channel_message_counts = st.channel_message_counts.clone();
                s.time_range = Some((st.message_start_time, st.message_end_time));
            }
            Ok(_) => {}
            Err(_) => return None,
        }
    }
    s.chunk_offsets.sort_unstable();
    Some(s)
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

/// Reads `path` from start to end and hands every channel, message and metadata record to
/// `on_event`, in file order. Damage is counted in the returned report, not returned as an
/// error, as long as the file is an MCAP file at all.
///
/// # Errors
/// [`Error::Io`] when the file cannot be opened; [`Error::BadLog`] when it is not an MCAP file
/// (no magic).
pub fn read(path: &Path, mut on_event: impl FnMut(Event<'_>)) -> Result<ReadReport> {
    let mut file = File::open(path).map_err(|e| Error::io(path, e))?;
    let size = file.metadata().map_err(|e| Error::io(path, e))?.len();
    let mut report = ReadReport { path: path.to_path_buf(), file_bytes: size, ..Default::default() };
    let mut magic = [0u8; 8];
    if file.read_exact(&mut magic).is_err() || &magic != MAGIC {
        return Err(Error::BadLog {
            path: path.to_path_buf(),
            reason: format!("not an MCAP file (it does not start with the MCAP magic; {size} bytes)"),
        });
    }
    let summary = read_summary(&mut file, size);
    report.has_summary = summary.is_some();
    report.summary_messages = summary.as_ref().and_then(|s| s.message_count);
    let mut st = State {
        schemas: summary.as_ref().map(|s| s.schemas.clone()).unwrap_or_default(),
        channels: summary.as_ref().map(|s| s.channels.clone()).unwrap_or_default(),
        announced: Default::default(),
        skipping_indexes: false,
    };
    let limit = size.min(MAX_RECORD);
    let mut offset = 8u64; // end of the last complete record
    loop {
        file.seek(SeekFrom::Start(offset)).map_err(|e| Error::io(path, e))?;
        let outcome = read_from(&mut file, offset, limit, &mut st, &mut report, &mut on_event);
        match outcome {
            Stop::End => break,
            Stop::Eof(at) => {
                // The file ends inside a record: a cut. Recover what the tail holds.
                report.truncated_at = Some(size);
                let lost = recover_tail(&mut file, at, size, &mut st, &mut report, &mut on_event);
                report.bytes_lost += lost;
                report.warn(format!(
                    "the file is cut at byte {size}: the record at byte {at} is incomplete ({} bytes not readable)",
                    lost
                ));
                break;
            }
            Stop::Broken { at, reason } => {
                let next = summary.as_ref().and_then(|s| s.chunk_offsets.iter().copied().find(|&o| o > at));
                match next {
                    Some(n) => {
                        report.bytes_lost += n - at;
                        report.warn(format!(
                            "damaged record at byte {at} ({reason}); resuming at the next chunk, byte {n} ({} bytes skipped)",
                            n - at
                        ));
                        offset = n;
                        st.skipping_indexes = false;
                    }
                    None => {
                        report.bytes_lost += size.saturating_sub(at);
                        report.warn(format!(
                            "damaged record at byte {at} ({reason}); nothing after it can be read ({} bytes)",
                            size.saturating_sub(at)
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

struct State {
    schemas: BTreeMap<u16, Arc<SchemaInfo>>,
    channels: BTreeMap<u16, Arc<ChannelInfo>>,
    announced: std::collections::BTreeSet<u16>,
    /// After a skipped chunk, its message indexes tell how many messages were lost.
    skipping_indexes: bool,
}

enum Stop {
    /// The end of the file (the footer and the magic).
    End,
    /// The file ends inside the record that starts at this offset.
    Eof(u64),
    /// The framing is broken at this offset.
    Broken { at: u64, reason: String },
}

/// Reads records from `file`, positioned at `start` (after the magic, or at a chunk).
fn read_from(
    file: &mut File,
    start: u64,
    limit: u64,
    st: &mut State,
    report: &mut ReadReport,
    on_event: &mut impl FnMut(Event<'_>),
) -> Stop {
    let options = LinearReaderOptions::default()
        .with_skip_start_magic(true)
        .with_emit_chunks(true)
        .with_record_length_limit(limit as usize);
    let mut reader = LinearReader::new_with_options(options);
    let mut src = BufReader::with_capacity(1 << 16, file);
    let mut offset = start;
    while let Some(event) = reader.next_event() {
        match event {
            Ok(LinearReadEvent::ReadRequest(need)) => {
                let n = loop {
                    match src.read(reader.insert(need)) {
                        Ok(n) => break n,
                        Err(e) if e.kind() == std::io::ErrorKind::Interrupted => continue,
                        Err(e) => return Stop::Broken { at: offset, reason: format!("read error: {e}") },
                    }
                };
                reader.notify_read(n);
            }
            Ok(LinearReadEvent::Record { opcode, data }) => {
                let len = data.len() as u64;
                let at = offset;
                offset += 9 + len;
                if opcode == op::FOOTER {
                    return Stop::End;
                }
                match handle_record(opcode, data, at, st, report, on_event) {
                    Ok(()) => {}
                    Err(reason) => return Stop::Broken { at, reason },
                }
            }
            Err(mcap::McapError::UnexpectedEof) => return Stop::Eof(offset),
            Err(e) => return Stop::Broken { at: offset, reason: e.to_string() },
        }
    }
    // The reader stopped without a footer.
    Stop::Eof(offset)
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
        let rec = mcap::parse_record(opcode, data).map_err(|e| format!("chunk does not parse: {e}"))?;
        let Record::Chunk { header, data: compressed } = rec else { return Err("not a chunk".into()) };
        report.chunks += 1;
        match open_chunk(&header, &compressed) {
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
    match mcap::parse_record(opcode, data) {
        Ok(Record::MessageIndex(mi)) => {
            if st.skipping_indexes {
                report.messages_lost += mi.records.len() as u64;
            }
        }
        Ok(Record::Header(h)) => {
            report.profile = h.profile;
            report.library = h.library;
        }
        Ok(rec) => handle_plain(rec, st, report, on_event),
        Err(e) => return Err(format!("record (opcode {opcode:#04x}) does not parse: {e}")),
    }
    Ok(())
}

/// Decompresses and checks a chunk.
fn open_chunk(h: &ChunkHeader, compressed: &[u8]) -> std::result::Result<Vec<u8>, String> {
    if h.uncompressed_size > MAX_CHUNK {
        return Err(format!("its size {} bytes is beyond the limit {MAX_CHUNK}", h.uncompressed_size));
    }
    if h.compressed_size != compressed.len() as u64 {
        return Err(format!("compressed size {} but {} bytes of data", h.compressed_size, compressed.len()));
    }
    let plain = decompress(&h.compression, compressed, h.uncompressed_size as usize)?;
    if plain.len() as u64 != h.uncompressed_size {
        return Err(format!("{} bytes decompressed, {} expected", plain.len(), h.uncompressed_size));
    }
    if h.uncompressed_crc != 0 {
        let crc = crc32fast::hash(&plain);
        if crc != h.uncompressed_crc {
            return Err(format!("bad CRC (expected {:08X}, got {crc:08X})", h.uncompressed_crc));
        }
    }
    Ok(plain)
}

fn decompress(compression: &str, data: &[u8], size: usize) -> std::result::Result<Vec<u8>, String> {
    match compression {
        "" => Ok(data.to_vec()),
        "zstd" => zstd::bulk::decompress(data, size).map_err(|e| format!("zstd: {e}")),
        "lz4" => {
            let mut out = Vec::with_capacity(size);
            let mut d = lz4::Decoder::new(data).map_err(|e| format!("lz4: {e}"))?;
            (&mut d).take(size as u64 + 1).read_to_end(&mut out).map_err(|e| format!("lz4: {e}"))?;
            Ok(out)
        }
        other => Err(format!("unsupported compression `{other}`")),
    }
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
        let rec =
            mcap::parse_record(opcode, body).map_err(|e| format!("inner record does not parse: {e}"))?;
        handle_plain(rec, st, report, on_event);
    }
    if used != plain.len() {
        return Err(format!("{} bytes at its end are not a record", plain.len() - used));
    }
    Ok(())
}

fn handle_plain(
    rec: Record<'_>,
    st: &mut State,
    report: &mut ReadReport,
    on_event: &mut impl FnMut(Event<'_>),
) {
    match rec {
        Record::Schema { header, data } if header.id != 0 => {
            st.schemas.entry(header.id).or_insert_with(|| {
                Arc::new(SchemaInfo {
                    id: header.id,
                    name: header.name,
                    encoding: header.encoding,
                    data: data.into_owned(),
                })
            });
        }
        Record::Channel(c) => {
            let schema = st.schemas.get(&c.schema_id).cloned();
            st.channels.entry(c.id).or_insert_with(|| {
                Arc::new(ChannelInfo {
                    id: c.id,
                    topic: c.topic,
                    message_encoding: c.message_encoding,
                    schema,
                })
            });
        }
        Record::Message { header, data } => {
            let Some(channel) = st.channels.get(&header.channel_id) else {
                report.unknown_channel += 1;
                if report.unknown_channel == 1 {
                    report
                        .warn(format!("messages on channel {} which was never declared", header.channel_id));
                }
                return;
            };
            if st.announced.insert(channel.id) {
                on_event(Event::Channel(channel));
            }
            report.messages += 1;
            *report.per_channel.entry(channel.id).or_default() += 1;
            on_event(Event::Message {
                channel,
                log_time: header.log_time,
                publish_time: header.publish_time,
                data: &data,
            });
        }
        Record::Metadata(m) => on_event(Event::Metadata { name: &m.name, values: &m.metadata }),
        _ => {}
    }
}

/// Reads the tail of a cut file from `at`: the complete records of a cut chunk, as far as its
/// compressed bytes go. Returns the bytes that could not be read.
fn recover_tail(
    file: &mut File,
    at: u64,
    size: u64,
    st: &mut State,
    report: &mut ReadReport,
    on_event: &mut impl FnMut(Event<'_>),
) -> u64 {
    let lost = size.saturating_sub(at);
    let mut tail = Vec::new();
    if file.seek(SeekFrom::Start(at)).is_err() || file.take(MAX_RECORD).read_to_end(&mut tail).is_err() {
        return lost;
    }
    // opcode, length, then the chunk header: start, end, size, crc, compression, compressed size.
    if tail.first() != Some(&op::CHUNK) || tail.len() < 9 + 32 {
        return lost;
    }
    let h = &tail[9..];
    let get_u32 = |o: usize| h.get(o..o + 4).and_then(|b| b.try_into().ok()).map(u32::from_le_bytes);
    let Some(clen) = get_u32(28) else { return lost };
    let comp_end = 32 + clen as usize;
    let Some(compression) = h.get(32..comp_end).and_then(|b| std::str::from_utf8(b).ok()) else {
        return lost;
    };
    let Some(size_field) = h.get(16..24).and_then(|b| b.try_into().ok()).map(u64::from_le_bytes) else {
        return lost;
    };
    let Some(data) = h.get(comp_end + 8..) else { return lost };
    if size_field > MAX_CHUNK {
        return lost;
    }
    let mut plain = Vec::new();
    let ok = match compression {
        "" => {
            plain.extend_from_slice(data);
            true
        }
        "zstd" => match zstd::stream::read::Decoder::new(data) {
            Ok(d) => {
                let _ = d.take(size_field).read_to_end(&mut plain);
                true
            }
            Err(_) => false,
        },
        "lz4" => match lz4::Decoder::new(data) {
            Ok(d) => {
                let _ = d.take(size_field).read_to_end(&mut plain);
                true
            }
            Err(_) => false,
        },
        _ => false,
    };
    if !ok {
        return lost;
    }
    let before = report.messages;
    let mut used = 0usize;
    for (opcode, body) in records(&plain) {
        let Ok(rec) = mcap::parse_record(opcode, body) else { break };
        used += 9 + body.len();
        handle_plain(rec, st, report, on_event);
    }
    let recovered = report.messages - before;
    if recovered > 0 {
        report.warn(format!(
            "recovered {recovered} messages from the cut chunk at byte {at} (its CRC cannot be checked)"
        ));
    }
    let _ = used;
    lost
}
