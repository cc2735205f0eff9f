//! The summary section, read from the end of a file: the footer, the summary's records and its
//! CRC. What it gives the reader: the schemas and channels (a channel whose record is lost with
//! its chunk still decodes), the chunk indexes (where reading resumes after broken framing, and
//! the second witness of the data section: see [`super::witness`]) and the statistics' message
//! count. A summary that is there but does not check out is damage, and is not used.

use super::defs::{ChannelDef, Defs};
use super::input::{read_up_to, Input};
use super::witness::{ChunkIndex, IndexedChunk};
use super::{ReadReport, SchemaInfo, MAGIC, MAX_SUMMARY};
use crate::log::records::{self, op, Rec};

/// The length of a footer record: opcode, length, summary start, summary offset start, CRC.
const FOOTER_LEN: u64 = 1 + 8 + 20;

/// The summary section of a file, when it has an intact one.
#[derive(Clone, Debug, Default)]
pub(super) struct Summary {
    /// Its schemas and channels.
    pub(super) defs: Defs,
    /// Its chunk indexes, those outside the data section left out (as damage).
    pub(super) index: ChunkIndex,
    /// The statistics' message count, when it has statistics.
    pub(super) message_count: Option<u64>,
    /// Its records of unknown opcode.
    pub(super) unknown_records: u64,
}

/// A file's footer.
struct Footer {
    /// Where it starts.
    at: u64,
    /// Where the summary starts (0: there is none).
    summary_start: u64,
    /// The summary's CRC (0: none).
    summary_crc: u32,
    /// Its bytes up to the CRC, which the CRC covers after the summary's.
    crc_covered: Vec<u8>,
}

/// Reads the summary from the end of the file. `None` when the file has none that checks out
/// (cut, damaged, too large, or written without one); a summary that is there but does not
/// check out is reported as damage. `footer_at_found` is set when the file ends in a footer and
/// the magic, whatever its summary.
pub(super) fn read_summary(
    input: &mut impl Input,
    size: u64,
    footer_at_found: &mut Option<u64>,
    report: &mut ReadReport,
) -> Option<Summary> {
    let footer = read_footer(input, size)?;
    *footer_at_found = Some(footer.at);
    if footer.summary_start == 0 {
        return None;
    }
    let buf = match load(input, &footer, report) {
        Ok(buf) => buf?,
        Err(why) => return damaged(report, why),
    };
    let mut s = match parse(&buf, report) {
        Ok(s) => s,
        Err(why) => return damaged(report, why),
    };
    s.index.settle(footer.summary_start, size, report);
    Some(s)
}

/// A summary that does not check out: damage, and not used.
fn damaged(report: &mut ReadReport, why: String) -> Option<Summary> {
    report.summary_damaged = true;
    report.warn(format!("the summary {why}: its index is not used, the file is read from the start"));
    None
}

/// The footer, when the file ends in one and the magic.
fn read_footer(input: &mut impl Input, size: u64) -> Option<Footer> {
    if size < 8 + FOOTER_LEN + 8 {
        return None;
    }
    let at = size - FOOTER_LEN - 8;
    input.seek_to(at).ok()?;
    let mut tail = Vec::new();
    read_up_to(input, FOOTER_LEN + 8, &mut tail).ok()?;
    if tail.len() as u64 != FOOTER_LEN + 8 || &tail[FOOTER_LEN as usize..] != MAGIC || tail[0] != op::FOOTER {
        return None;
    }
    Some(Footer {
        at,
        summary_start: u64::from_le_bytes(tail[9..17].try_into().ok()?),
        summary_crc: u32::from_le_bytes(tail[25..29].try_into().ok()?),
        crc_covered: tail[..25].to_vec(),
    })
}

/// The summary's bytes, its CRC checked: `Err` when it is damaged, `Ok(None)` when it cannot be
/// read (or is above [`MAX_SUMMARY`], said).
fn load(input: &mut impl Input, footer: &Footer, report: &mut ReadReport) -> Result<Option<Vec<u8>>, String> {
    let start = footer.summary_start;
    if start > footer.at || start < 8 {
        return Err(format!("starts at byte {start}, outside the file"));
    }
    let len = footer.at - start;
    if len > MAX_SUMMARY {
        report.warn(format!(
            "the summary has {} MiB, above the {} MiB read: the file is read from the start without it",
            len >> 20,
            MAX_SUMMARY >> 20
        ));
        return Ok(None);
    }
    let mut buf = Vec::new();
    if input.seek_to(start).is_err() || read_up_to(input, len, &mut buf).is_err() {
        return Ok(None);
    }
    if footer.summary_crc != 0 {
        let mut h = crc32fast::Hasher::new();
        h.update(&buf);
        h.update(&footer.crc_covered);
        let crc = h.finalize();
        if crc != footer.summary_crc {
            return Err(format!("has a bad CRC (expected {:08X}, got {crc:08X})", footer.summary_crc));
        }
    }
    Ok(Some(buf))
}

/// The summary's records: `Err` when one does not parse or the last is incomplete.
fn parse(buf: &[u8], report: &mut ReadReport) -> Result<Summary, String> {
    let mut s = Summary::default();
    let mut used = 0usize;
    for (opcode, body) in records::split(buf) {
        used += 9 + body.len();
        if !records::is_known(opcode) {
            s.unknown_records += 1;
            continue;
        }
        match records::parse(opcode, body) {
            Ok(Rec::Schema { id, name, encoding, data }) if id != 0 => {
                s.defs.schema(SchemaInfo { id, name, encoding, data: data.to_vec() }, report)
            }
            Ok(Rec::Channel { id, schema_id, topic, message_encoding }) => {
                s.defs.channel(id, ChannelDef { topic, message_encoding, schema_id }, report)
            }
            Ok(Rec::ChunkIndex {
                chunk_start_offset,
                chunk_length,
                message_index_channels,
                message_index_length,
            }) => {
                let c = IndexedChunk::new(chunk_length, message_index_channels, message_index_length);
                s.index.add(chunk_start_offset, c)
            }
            Ok(Rec::Statistics { message_count }) => s.message_count = Some(message_count),
            Ok(_) => {}
            Err(e) => return Err(format!("has a record that does not parse ({e})")),
        }
    }
    if used != buf.len() {
        return Err(format!("ends in {} bytes that are not a record", buf.len() - used));
    }
    Ok(s)
}
