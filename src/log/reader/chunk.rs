//! Chunks: decompressed into at most their declared size (a zstd bomb stops there), their CRC
//! checked before any of their messages are handed on, their records handed on; a bad chunk is
//! skipped (its messages counted from the message indexes that follow it). And the tail of a
//! cut file: the complete records of a chunk cut in half, decompressed as far as its bytes go.

use super::state::{handle_plain, State};
use super::witness::held;
use super::{Event, ReadReport};
use crate::log::records::{self, op, Rec};
use std::io::Read;

/// Reads the chunk record at `at` (its body `data`) and hands on its records. `Err` when it
/// does not parse as a chunk (broken framing); a chunk that parses but does not check out is
/// skipped and counted.
pub(super) fn read_chunk(
    data: &[u8],
    at: u64,
    st: &mut State,
    report: &mut ReadReport,
    on_event: &mut impl FnMut(Event<'_>),
) -> Result<(), String> {
    st.skipping_indexes = false;
    let Rec::Chunk { uncompressed_size, uncompressed_crc, compression, records: compressed } =
        records::parse(op::CHUNK, data).map_err(|e| format!("chunk does not parse: {e}"))?
    else {
        return Err("not a chunk".into());
    };
    report.chunks += 1;
    let max = st.opts.max_chunk;
    match open_chunk(uncompressed_size, uncompressed_crc, &compression, compressed, max, &mut st.zstd) {
        Ok(plain) => {
            let before = held(report);
            let whole = match inner_records(&plain, st, report, on_event) {
                Ok(()) => true,
                Err(e) => {
                    report.chunks_skipped += 1;
                    report.warn(format!("chunk at byte {at}: {e}; the rest of the chunk is skipped"));
                    false
                }
            };
            st.index.check_count(at, held(report) - before, whole, report);
        }
        Err(e) => {
            report.chunks_skipped += 1;
            report.bytes_lost += 9 + data.len() as u64;
            st.skipping_indexes = true;
            report.warn(format!("chunk at byte {at} skipped: {e}"));
        }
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
) -> Result<Vec<u8>, String> {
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
) -> Result<Vec<u8>, String> {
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

/// Hands on the records of a decompressed chunk.
fn inner_records(
    plain: &[u8],
    st: &mut State,
    report: &mut ReadReport,
    on_event: &mut impl FnMut(Event<'_>),
) -> Result<(), String> {
    let mut used = 0usize;
    for (opcode, body) in records::split(plain) {
        used += 9 + body.len();
        if !records::is_known(opcode) {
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

/// Reads the tail of a cut file: the complete records of a cut chunk, as far as its compressed
/// bytes go (into at most the chunk limit).
pub(super) fn recover_tail(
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
    let Some(plain) = decompress_cut(compression, data, size_field.min(st.opts.max_chunk)) else { return };
    let before = report.messages;
    for (opcode, body) in records::split(&plain) {
        if !records::is_known(opcode) {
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

/// Decompresses the bytes of a cut chunk as far as they go, into at most `size` bytes; `None`
/// for a compression this reader does not know or a stream that does not start.
fn decompress_cut(compression: &str, data: &[u8], size: u64) -> Option<Vec<u8>> {
    let mut plain = Vec::new();
    match compression {
        "" => plain.extend_from_slice(&data[..data.len().min(size as usize)]),
        "zstd" => {
            let _ = zstd::stream::read::Decoder::new(data).ok()?.take(size).read_to_end(&mut plain);
        }
        "lz4" => {
            let _ = lz4::Decoder::new(data).ok()?.take(size).read_to_end(&mut plain);
        }
        _ => return None,
    }
    Some(plain)
}
