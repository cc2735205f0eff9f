//! What a read of a log lost, skipped or found contradictory ([`ReadReport`]), and the
//! sentences that say so.

use std::collections::BTreeMap;
use std::path::PathBuf;

/// What was read, and what was lost.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ReadReport {
    /// The file.
    pub path: PathBuf,
    /// Size of the file \[bytes\] (for a stream: the bytes read).
    pub file_bytes: u64,
    /// Whether it was read as a stream (a pipe): no summary, no resuming.
    pub streamed: bool,
    /// The header's profile, e.g. `ros2`.
    pub profile: String,
    /// The header's library.
    pub library: String,
    /// Messages handed on.
    pub messages: u64,
    /// Chunks read.
    pub chunks: u64,
    /// Chunks skipped (bad CRC, bad compression, bad inner records, too large).
    pub chunks_skipped: u64,
    /// Chunks skipped because they are larger than the limit.
    pub chunks_too_large: u64,
    /// Messages known to be lost in skipped chunks (from their message indexes).
    pub messages_lost: u64,
    /// Bytes that could not be read (skipped chunks, a damaged stretch, a cut tail).
    pub bytes_lost: u64,
    /// Messages on channels that were never declared.
    pub unknown_channel: u64,
    /// Schemas or channels defined twice with different contents (the first one is used).
    pub conflicts: u64,
    /// Records other than chunks skipped for being larger than [`super::reader::MAX_RECORD`].
    pub oversized_records: u64,
    /// Records of an opcode this reader does not know, skipped (not damage: the format may
    /// grow). One at an offset the summary's chunk index names is a damaged chunk instead
    /// ([`ReadReport::index_mismatches`]).
    pub unknown_records: u64,
    /// The file ends before its footer: cut at this offset.
    pub truncated_at: Option<u64>,
    /// Whether the file had an intact summary.
    pub has_summary: bool,
    /// Whether the file had a summary that did not check out (its CRC, or its records).
    pub summary_damaged: bool,
    /// Message count the summary's statistics give, if any.
    pub summary_messages: Option<u64>,
    /// Disagreements between the intact summary's chunk indexes and the data section: a chunk
    /// index naming a record that is not a chunk of its length (a damaged opcode or length),
    /// no record, or bytes outside the data section; a record running over an indexed chunk; a
    /// chunk holding other than the messages its index lists. Damage; what they lost is in
    /// [`ReadReport::messages_lost`], [`ReadReport::chunks_skipped`] and
    /// [`ReadReport::bytes_lost`].
    pub index_mismatches: u64,
    /// Whether the messages read and counted lost are not what the summary's statistics count
    /// (damage; the messages it counts and the file does not hold are in
    /// [`ReadReport::messages_lost`]).
    pub statistics_mismatch: bool,
    /// Messages per channel id, as read (of one file: a bag folder's files each number their
    /// channels from 1, and the sum over them is empty).
    pub per_channel: BTreeMap<u16, u64>,
    /// Files of a bag folder read (0 for a single file).
    pub files: u64,
    /// Files a bag folder lists that are not there.
    pub missing_files: u64,
    /// What went wrong, in order, one line each.
    pub warnings: Vec<String>,
}

impl ReadReport {
    /// True when nothing was lost, skipped or contradictory.
    pub fn is_clean(&self) -> bool {
        self.chunks_skipped == 0
            && self.messages_lost == 0
            && self.bytes_lost == 0
            && self.unknown_channel == 0
            && self.conflicts == 0
            && self.oversized_records == 0
            && !self.summary_damaged
            && self.index_mismatches == 0
            && !self.statistics_mismatch
            && self.truncated_at.is_none()
            && self.missing_files == 0
    }

    /// Adds the report of the next file of a bag folder to this one (`first`: it is the first
    /// file, whose header names the profile and library). Its warnings are prefixed with its name.
    pub fn absorb(&mut self, r: ReadReport, first: bool) {
        if first {
            self.profile = r.profile.clone();
            self.library = r.library.clone();
        }
        let name = r.path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
        self.files += 1;
        self.file_bytes += r.file_bytes;
        self.streamed |= r.streamed;
        self.messages += r.messages;
        self.chunks += r.chunks;
        self.chunks_skipped += r.chunks_skipped;
        self.chunks_too_large += r.chunks_too_large;
        self.messages_lost += r.messages_lost;
        self.bytes_lost += r.bytes_lost;
        self.unknown_channel += r.unknown_channel;
        self.conflicts += r.conflicts;
        self.oversized_records += r.oversized_records;
        self.unknown_records += r.unknown_records;
        self.truncated_at = self.truncated_at.or(r.truncated_at);
        self.has_summary = r.has_summary && (first || self.has_summary);
        self.summary_damaged |= r.summary_damaged;
        self.index_mismatches += r.index_mismatches;
        self.statistics_mismatch |= r.statistics_mismatch;
        self.summary_messages = match (first, self.summary_messages, r.summary_messages) {
            (true, _, b) => b,
            (false, Some(a), Some(b)) => Some(a + b),
            _ => None,
        };
        self.per_channel.clear();
        for w in r.warnings {
            self.warn(format!("{name}: {w}"));
        }
    }
    /// A warning, kept while there are fewer than 1000.
    pub(crate) fn warn(&mut self, w: String) {
        if self.warnings.len() < 1000 {
            self.warnings.push(w);
        }
    }
}

/// What damage the reader found, in one sentence (none when the file is clean).
pub fn damage_said(r: &ReadReport) -> Option<String> {
    if r.is_clean() {
        return None;
    }
    let mut what = damage_parts(r);
    if what.is_empty() {
        what.push("the log is damaged".to_string());
    }
    let first = r.warnings.first().map(|w| format!(" ({w})")).unwrap_or_default();
    Some(format!("{}{first}", what.join(", ")))
}

/// The records of unknown opcode the reader skipped, when there were any: not damage (the
/// spec reserves opcodes for private records and for its own future ones), but said.
pub fn unknown_records_said(r: &ReadReport) -> Option<String> {
    (r.unknown_records > 0).then(|| {
        format!(
            "{} records of unknown opcode skipped (the MCAP spec allows them: private or newer records)",
            r.unknown_records
        )
    })
}

/// What the reader lost or skipped, one clause each (empty for a clean file).
pub fn damage_parts(r: &ReadReport) -> Vec<String> {
    let mut what = Vec::new();
    if let Some(at) = r.truncated_at {
        what.push(format!("the log is cut at byte {at}"));
    }
    if r.summary_damaged {
        what.push("its summary is damaged".to_string());
    }
    if r.statistics_mismatch {
        let counted = r.summary_messages.map(|n| format!(" ({n})")).unwrap_or_default();
        what.push(format!("the messages are not what the summary's statistics count{counted}"));
    }
    for (n, label) in [
        (r.chunks_skipped, "chunks skipped"),
        (r.messages_lost, "messages lost"),
        (r.bytes_lost, "bytes not readable"),
        (r.unknown_channel, "messages on undeclared channels"),
        (r.conflicts, "schemas or channels defined twice differently"),
        (r.oversized_records, "records too large to read"),
        (r.index_mismatches, "chunk indexes of the summary that the data section contradicts"),
        (r.missing_files, "files of the bag folder missing"),
    ] {
        if n > 0 {
            what.push(format!("{n} {label}"));
        }
    }
    what
}
