//! The summary as a second witness of what the data section holds: its chunk indexes say where
//! each chunk is, how long it is and (through the length of the message indexes after it) how
//! many messages it has; its statistics say how many messages the file has. Where the data
//! section disagrees, the file is damaged — counted in [`ReadReport::index_mismatches`] and
//! [`ReadReport::statistics_mismatch`], said with what was lost:
//! - a chunk index outside the data section (past its end, or where the header must be): it
//!   is not used (whether its messages are elsewhere, the statistics tell);
//! - a record at a chunk's offset that is not a chunk but has the chunk's length (a damaged
//!   opcode): it is skipped as that chunk, its messages counted lost. It is not read as a chunk
//!   although its bytes may be intact: nothing checks the opcode or a chunk's header (its CRC
//!   covers the decompressed records only), so such a read would rest on the summary's word
//!   alone, and the reader repairs nothing it cannot check;
//! - a chunk at a chunk's offset of another length than the index's: said, and read as it says
//!   (its own checks, its CRC, decide: the index may be what is wrong); a record there that is
//!   neither a chunk nor of the chunk's length: said, and skipped (not handed on);
//! - a record that runs over a chunk's offset: the framing resumes at the chunk;
//! - a chunk whose messages are not as many as its index lists, a chunk no record starts at;
//! - fewer or more messages than the statistics count.
//!
//! A file without an intact summary, or read as a stream, has no second witness: nothing is
//! checked then. Records of unknown opcode that no chunk index names are not damage (the spec
//! allows private and newer records).

use super::ReadReport;
use crate::log::records::op;
use std::collections::BTreeMap;

/// The least a chunk record has: opcode and length (9 bytes), then start and end time, the
/// uncompressed size, its CRC, an empty compression string and the records' length (40 bytes).
const MIN_CHUNK: u64 = 9 + 40;
/// Where the first chunk can start: after the magic and the header record (the first record,
/// 17 bytes at least: opcode, length, two empty strings).
const FIRST_CHUNK_AT: u64 = 8 + 17;

/// One chunk as the summary's chunk index names it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(super) struct IndexedChunk {
    /// The chunk record's length, opcode and length field included \[bytes\].
    pub(super) length: u64,
    /// Its messages, from the length of the message indexes after it; none when the index lists
    /// no message index (a writer that writes none, or a chunk without messages).
    pub(super) messages: Option<u64>,
    /// Whether a record was found at its offset.
    reached: bool,
}

impl IndexedChunk {
    /// The chunk a chunk index describes: the chunk record's `length`, and the number of
    /// channels and the total length of the message index records after the chunk.
    pub(super) fn new(length: u64, message_index_channels: u64, message_index_length: u64) -> IndexedChunk {
        // A message index record: opcode and length (9 bytes), channel id (2), the entries'
        // length (4), then 16 bytes a message.
        let messages = (message_index_channels > 0)
            .then(|| message_index_length.checked_sub(15 * message_index_channels))
            .flatten()
            .filter(|b| b % 16 == 0)
            .map(|b| b / 16);
        IndexedChunk { length, messages, reached: false }
    }
}

/// What the framing does with the record at an offset, as the chunk index sees it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Verdict {
    /// Read it as it says.
    Read,
    /// It is the chunk the index names here, damaged: skip `length` bytes from its start (it is
    /// counted lost already). `counted`: its messages are counted lost already; if not, the
    /// message indexes that follow count them.
    LostChunk {
        /// The chunk's length by its index \[bytes\].
        length: u64,
        /// Whether its messages were counted lost.
        counted: bool,
    },
    /// It runs over the chunk the index names at this offset: resume there (the bytes before it
    /// are counted lost already).
    ResumeAt(u64),
}

/// The summary's chunk indexes, by the offset of their chunk.
#[derive(Clone, Debug, Default)]
pub(super) struct ChunkIndex {
    chunks: BTreeMap<u64, IndexedChunk>,
    /// Second indexes of an offset with another length: (offset, the first's length, the
    /// second's), said by [`ChunkIndex::settle`] once the summary checks out.
    twice: Vec<(u64, u64, u64)>,
}

impl ChunkIndex {
    /// Adds the index of the chunk at `offset`; a second one for that offset with another
    /// length is damage, and the first stands.
    pub(super) fn add(&mut self, offset: u64, c: IndexedChunk) {
        match self.chunks.get(&offset) {
            None => {
                self.chunks.insert(offset, c);
            }
            Some(old) if *old == c => {}
            Some(old) => self.twice.push((offset, old.length, c.length)),
        }
    }

    /// Once the summary checks out: counts the offsets indexed twice, and drops the chunk
    /// indexes that name a chunk outside the data section (which ends at `data_end`, in a file
    /// of `size` bytes) — damage; the statistics tell whether their messages are elsewhere.
    pub(super) fn settle(&mut self, data_end: u64, size: u64, report: &mut ReadReport) {
        for (o, first, second) in std::mem::take(&mut self.twice) {
            report.index_mismatches += 1;
            report.warn(format!(
                "the summary has two chunk indexes for the chunk at byte {o}, of {first} and of {second} bytes: the first is used"
            ));
        }
        let outside = |o: u64, c: &IndexedChunk| {
            o < FIRST_CHUNK_AT || c.length < MIN_CHUNK || o.checked_add(c.length).is_none_or(|e| e > data_end)
        };
        let bad: Vec<u64> = self.chunks.iter().filter(|(o, c)| outside(**o, c)).map(|(o, _)| *o).collect();
        for o in bad {
            let c = self.chunks.remove(&o).expect("listed");
            report.index_mismatches += 1;
            let where_ = if o < FIRST_CHUNK_AT {
                "where the file's header must be".to_string()
            } else if c.length < MIN_CHUNK {
                format!("too short for a chunk (a chunk has {MIN_CHUNK} bytes at least)")
            } else if o.saturating_add(c.length) > size {
                format!("past the end of the file ({size} bytes)")
            } else {
                format!("past the end of the data section (byte {data_end})")
            };
            // Whether its messages are elsewhere, the statistics tell.
            report.warn(format!(
                "the summary's chunk index names a chunk at byte {o} of {} bytes, {where_}: the index is not used for it",
                c.length
            ));
        }
    }

    /// The offset of the first indexed chunk after `at`.
    pub(super) fn next_after(&self, at: u64) -> Option<u64> {
        self.chunks.range(at + 1..).next().map(|(o, _)| *o)
    }

    /// Checks the record at `at` (`opcode`, a body of `len` bytes, inside the file) against the
    /// index, and counts what a disagreement loses.
    ///
    /// At a chunk's offset: a chunk of the index's length agrees; a record of the index's
    /// length that is not a chunk is that chunk with its opcode damaged (skipped, its messages
    /// lost); a chunk of another length is said and read as it says (its own checks, its CRC,
    /// decide: the index may be what is wrong); a record that is neither is said and skipped.
    /// A record that runs over a chunk's offset is cut there, and reading resumes at the chunk.
    pub(super) fn check(&mut self, at: u64, opcode: u8, len: u64, report: &mut ReadReport) -> Verdict {
        let end = at.saturating_add(9).saturating_add(len);
        if let Some(c) = self.chunks.get_mut(&at) {
            c.reached = true;
            let (length, messages) = (c.length, c.messages);
            match (opcode == op::CHUNK, end - at == length) {
                (true, true) => return Verdict::Read,
                (false, true) => return lost_chunk(at, opcode, length, messages, report),
                (true, false) => {
                    report.index_mismatches += 1;
                    report.warn(format!(
                        "the chunk at byte {at} is {} bytes long where the summary's chunk index says {length}: it is read as it says",
                        end - at
                    ));
                }
                (false, false) => {
                    // Not handed on: where a chunk should be, it is not a record to trust.
                    let to = self.chunks.range(at + 1..end).next().map_or(end, |(o, _)| *o);
                    report.index_mismatches += 1;
                    report.bytes_lost += to - at;
                    report.warn(format!(
                        "the summary's chunk index names a chunk of {length} bytes at byte {at}, where a record of opcode {opcode:#04x} and {} bytes starts: skipped ({} bytes)",
                        end - at,
                        to - at
                    ));
                    return Verdict::ResumeAt(to);
                }
            }
        }
        match self.chunks.range(at + 1..end).next() {
            Some((&to, _)) => {
                report.index_mismatches += 1;
                report.bytes_lost += to - at;
                report.warn(format!(
                    "the record at byte {at} (opcode {opcode:#04x}, {len} bytes) runs over the chunk the summary's chunk index names at byte {to}: reading resumes there ({} bytes skipped)",
                    to - at
                ));
                Verdict::ResumeAt(to)
            }
            None => Verdict::Read,
        }
    }

    /// Checks the messages of the chunk at `at` against its index: `held` were found in it,
    /// `whole` when the chunk was read to its end (the rest of a chunk skipped for damage is
    /// counted lost, and is damage already).
    pub(super) fn check_count(&self, at: u64, held: u64, whole: bool, report: &mut ReadReport) {
        let Some(n) = self.chunks.get(&at).and_then(|c| c.messages) else { return };
        if held < n {
            report.messages_lost += n - held;
        }
        if whole && held != n {
            report.index_mismatches += 1;
            let lost = if held < n { format!(": {} messages lost", n - held) } else { String::new() };
            report.warn(format!(
                "the chunk at byte {at} holds {held} messages where the summary's chunk index lists {n}{lost}"
            ));
        }
    }

    /// Counts the indexed chunks no record was found at: damage, their messages lost.
    pub(super) fn check_reached(&self, report: &mut ReadReport) {
        for (o, c) in self.chunks.iter().filter(|(_, c)| !c.reached) {
            report.index_mismatches += 1;
            let lost = lost_said(c.messages, report, "its messages, if any, are not read");
            report.warn(format!(
                "the summary's chunk index names a chunk at byte {o} of {} bytes, where no record starts: {lost}",
                c.length
            ));
        }
    }
}

/// What a chunk index lists of a chunk's messages when it lists no message index.
const NO_MESSAGE_INDEX: &str =
    "its index lists no message index: its messages, if any, are counted from those after it and from the statistics";

/// The chunk at `at` (`length` bytes by its index, `messages` by its message indexes) has its
/// opcode damaged: counted a skipped chunk, its bytes and messages lost.
fn lost_chunk(at: u64, opcode: u8, length: u64, messages: Option<u64>, report: &mut ReadReport) -> Verdict {
    report.index_mismatches += 1;
    report.chunks += 1;
    report.chunks_skipped += 1;
    report.bytes_lost += length;
    let lost = lost_said(messages, report, NO_MESSAGE_INDEX);
    report.warn(format!(
        "the chunk at byte {at} (named by the summary's chunk index) has opcode {opcode:#04x}: skipped, {lost}"
    ));
    Verdict::LostChunk { length, counted: messages.is_some() }
}

/// Counts `messages` lost, when known, and says so; `otherwise` when not.
fn lost_said(messages: Option<u64>, report: &mut ReadReport, otherwise: &str) -> String {
    match messages {
        Some(n) => {
            report.messages_lost += n;
            format!("{n} messages lost")
        }
        None => otherwise.to_string(),
    }
}

/// The messages found so far: handed on, or on channels never declared.
pub(super) fn held(report: &ReadReport) -> u64 {
    report.messages + report.unknown_channel
}

/// Checks the messages read and counted lost against the summary's statistics, when it has
/// them: those it counts and the file does not hold are lost; more than it counts is damage too.
pub(super) fn check_statistics(report: &mut ReadReport) {
    let Some(counted) = report.summary_messages else { return };
    let read = held(report);
    let known = read + report.messages_lost;
    if counted > known {
        let missing = counted - known;
        report.messages_lost += missing;
        report.statistics_mismatch = true;
        let lost = if report.messages_lost > missing {
            format!("were read and {} are counted lost: {missing} more lost", report.messages_lost - missing)
        } else {
            format!("were read: {missing} lost")
        };
        report.warn(format!("the summary's statistics count {counted} messages, {read} {lost}"));
    } else if read > counted {
        report.statistics_mismatch = true;
        report.warn(format!(
            "the summary's statistics count {counted} messages, {read} were read: more than it counts"
        ));
    }
}
