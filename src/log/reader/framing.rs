//! The framing of records (opcode, length, body) on any byte stream: which records are loaded,
//! which skipped unread, where the input is cut and where the framing breaks, and what the
//! summary's chunk indexes say of each record (see [`super::witness`]).
//!
//! No record but a chunk is loaded when longer than [`MAX_RECORD`]; records that are not needed
//! (attachments, indexes, statistics, records of unknown opcode — those counted) are skipped
//! without being loaded; after the data section's Data End record only the footer is read.

use super::chunk::read_chunk;
use super::input::{read_up_to, Input};
use super::state::{handle_plain, State};
use super::witness::Verdict;
use super::{Event, ReadReport, MAX_RECORD};
use crate::log::records::{self, op, Rec};

/// How reading a stretch of records ended.
pub(super) enum Stop {
    /// The footer.
    End,
    /// The input ends inside (or just before) the record that starts at this offset; the bytes
    /// of it that were there.
    Eof {
        /// Where the record starts.
        at: u64,
        /// Its bytes that were there.
        partial: Vec<u8>,
    },
    /// The framing is broken at this offset.
    Broken {
        /// Where the record starts.
        at: u64,
        /// What is wrong with it.
        reason: String,
    },
}

/// What to do after a record.
enum Step {
    /// Go on at this offset (the input is there).
    Next(u64),
    /// Stop, at this offset reached.
    Stop(Stop, u64),
}

/// A record's opcode and length, read at `at`.
struct Head {
    at: u64,
    opcode: u8,
    len: u64,
}

impl Head {
    /// The offset just after the record.
    fn end(&self) -> u64 {
        self.at + 9 + self.len
    }
}

/// Reads records from `input`, positioned at `start` (after the magic, or at a chunk). Returns
/// how it stopped and the offset reached.
pub(super) fn read_records(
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
        let h =
            Head { at, opcode: head[0], len: u64::from_le_bytes(head[1..9].try_into().expect("8 bytes")) };
        let step = match past_the_end(input, &h, &head, st) {
            Some(stop) => Step::Stop(stop.0, stop.1),
            None => match witnessed(input, &h, st, report) {
                Some(step) => step,
                None => one_record(input, &h, &mut body, &head, st, report, on_event),
            },
        };
        match step {
            Step::Next(next) => offset = next,
            Step::Stop(stop, reached) => return (stop, reached),
        }
    }
}

/// When the record's length runs past the end of the input: broken framing in a file that has
/// its summary (it is not cut), a cut otherwise (the bytes of a chunk that are there kept).
fn past_the_end(input: &mut impl Input, h: &Head, head: &[u8], st: &State) -> Option<(Stop, u64)> {
    let left = st.size.map(|s| s.saturating_sub(h.at + 9)).filter(|l| h.len > *l)?;
    let (at, opcode, len) = (h.at, h.opcode, h.len);
    if st.has_summary {
        // The file has its footer and summary, so it is not cut: the length is wrong.
        return Some((
            Stop::Broken { at, reason: format!("record of {len} bytes, opcode {opcode:#04x}") },
            at,
        ));
    }
    // The file ends inside this record: cut. Keep what a chunk has of its bytes.
    let mut partial = head.to_vec();
    if opcode == op::CHUNK {
        let mut rest = Vec::new();
        let _ = read_up_to(input, st.opts.max_chunk.min(left), &mut rest);
        partial.extend(rest);
    }
    Some((Stop::Eof { at, partial }, at + 9 + left))
}

/// What the summary's chunk indexes say of the record: `None` to read it as it says; a step
/// past it (a damaged chunk skipped) or to the chunk it runs over otherwise.
fn witnessed(input: &mut impl Input, h: &Head, st: &mut State, report: &mut ReadReport) -> Option<Step> {
    let to = match st.index.check(h.at, h.opcode, h.len, report) {
        Verdict::Read => return None,
        Verdict::LostChunk { length, counted } => {
            st.skipping_indexes = !counted;
            h.at + length
        }
        Verdict::ResumeAt(to) => {
            st.skipping_indexes = false;
            to
        }
    };
    // Inside the data section (the index was checked against it), in a file that seeks.
    Some(match input.seek_to(to) {
        Ok(true) => Step::Next(to),
        Ok(false) => Step::Stop(Stop::Broken { at: h.at, reason: "the input cannot seek".into() }, h.at),
        Err(e) => Step::Stop(Stop::Broken { at: h.at, reason: format!("read error: {e}") }, h.at),
    })
}

/// Reads or skips one record whose bytes are all there.
fn one_record(
    input: &mut impl Input,
    h: &Head,
    body: &mut Vec<u8>,
    head: &[u8],
    st: &mut State,
    report: &mut ReadReport,
    on_event: &mut impl FnMut(Event<'_>),
) -> Step {
    let (at, opcode, len) = (h.at, h.opcode, h.len);
    let limit = if opcode == op::CHUNK { st.opts.max_chunk } else { MAX_RECORD };
    // After the data section only the footer is read: the summary's records are the
    // summary's (read from the end when it checks out), not data.
    let wanted = opcode == op::FOOTER
        || (!st.data_ended
            && matches!(
                opcode,
                op::HEADER | op::SCHEMA | op::CHANNEL | op::MESSAGE | op::CHUNK | op::METADATA
            ));
    if !wanted || len > limit {
        return skip_record(input, h, wanted, limit, st, report);
    }
    if let Err(e) = read_up_to(input, len, body) {
        return Step::Stop(Stop::Broken { at, reason: format!("read error: {e}") }, at);
    }
    if (body.len() as u64) < len {
        let mut partial = head.to_vec();
        partial.extend_from_slice(body);
        return Step::Stop(Stop::Eof { at, partial }, at + 9 + body.len() as u64);
    }
    if opcode == op::FOOTER {
        return Step::Stop(Stop::End, h.end() + 8);
    }
    match handle_record(opcode, body, at, st, report, on_event) {
        Ok(()) => Step::Next(h.end()),
        Err(reason) => Step::Stop(Stop::Broken { at, reason }, h.end()),
    }
}

/// Skips a record that is not needed (counting the messages of a skipped chunk from its message
/// indexes, and records of unknown opcode) or that is above its `limit` (damage).
fn skip_record(
    input: &mut impl Input,
    h: &Head,
    wanted: bool,
    limit: u64,
    st: &mut State,
    report: &mut ReadReport,
) -> Step {
    let (at, opcode, len) = (h.at, h.opcode, h.len);
    if opcode == op::MESSAGE_INDEX && st.skipping_indexes && len >= 6 {
        count_lost_messages(input, len, report);
        return Step::Next(h.end());
    }
    let skipped = input.skip(len).unwrap_or(0);
    if skipped < len {
        return Step::Stop(Stop::Eof { at, partial: Vec::new() }, at + 9 + skipped);
    }
    if len > limit && wanted {
        too_large(h, st, report);
    } else {
        if !records::is_known(opcode) {
            report.unknown_records += 1;
        }
        if opcode == op::DATA_END {
            st.data_ended = true;
            if let Some(footer_at) = st.footer_at {
                // The file ends in its footer: the summary between is not data.
                report.unknown_records += st.summary_unknown_records;
                return Step::Stop(Stop::End, footer_at + 29 + 8);
            }
        }
    }
    Step::Next(h.end())
}

/// Counts the messages a message index lists as lost (its chunk was skipped), and skips it.
fn count_lost_messages(input: &mut impl Input, len: u64, report: &mut ReadReport) {
    // channel id (u16), then the records' byte length (u32): 16 bytes each.
    let mut h = Vec::new();
    let _ = read_up_to(input, 6, &mut h);
    if h.len() == 6 {
        let bytes = u32::from_le_bytes(h[2..6].try_into().expect("4 bytes"));
        report.messages_lost += u64::from(bytes) / 16;
    }
    let _ = input.skip(len - h.len() as u64);
}

/// Counts a record skipped for being above its limit: a chunk (named with the flag that raises
/// the limit; its messages counted from the message indexes that follow) or another record.
fn too_large(h: &Head, st: &mut State, report: &mut ReadReport) {
    let (at, opcode, len) = (h.at, h.opcode, h.len);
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
}

/// Hands on a loaded record of the data section.
fn handle_record(
    opcode: u8,
    data: &[u8],
    at: u64,
    st: &mut State,
    report: &mut ReadReport,
    on_event: &mut impl FnMut(Event<'_>),
) -> Result<(), String> {
    if opcode == op::CHUNK {
        return read_chunk(data, at, st, report, on_event);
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
