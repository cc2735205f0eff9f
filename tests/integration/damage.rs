//! Damage the summary witnesses: a haptimap log whose data section disagrees with its summary's
//! chunk indexes or statistics — a chunk's opcode byte damaged (the first chunk, the first with
//! messages, one in the middle), statistics that count other than the file holds, a chunk index
//! past the end of the file — is damaged for `inspect` and `map` (exit 3), said with what was
//! lost; records of unknown opcode that no chunk index names are not (exit 0), and are said.

use crate::harness::{explore, run_in, said, tempdir};
use std::path::Path;

/// The records of a file up to its footer: (offset, opcode, body length).
fn records(bytes: &[u8]) -> Vec<(usize, u8, usize)> {
    let mut out = Vec::new();
    let mut at = 8;
    while at + 9 <= bytes.len() {
        let len = u64::from_le_bytes(bytes[at + 1..at + 9].try_into().unwrap()) as usize;
        out.push((at, bytes[at], len));
        if bytes[at] == 0x02 {
            break;
        }
        at += 9 + len;
    }
    out
}

/// The messages of the chunk at record `k` of `recs`, by the message indexes after it.
fn messages_after(bytes: &[u8], recs: &[(usize, u8, usize)], k: usize) -> u64 {
    recs[k + 1..]
        .iter()
        .take_while(|r| r.1 == 0x07)
        .map(|r| u32::from_le_bytes(bytes[r.0 + 11..r.0 + 15].try_into().unwrap()) as u64 / 16)
        .sum()
}

/// `bytes` with `f` applied to each summary record (opcode, body), the summary CRC made again.
fn edit_summary(bytes: &[u8], mut f: impl FnMut(u8, &mut [u8])) -> Vec<u8> {
    let mut x = bytes.to_vec();
    let footer = x.len() - 8 - 29;
    let start = u64::from_le_bytes(x[footer + 9..footer + 17].try_into().unwrap()) as usize;
    let mut at = start;
    while at < footer {
        let len = u64::from_le_bytes(x[at + 1..at + 9].try_into().unwrap()) as usize;
        let opcode = x[at];
        f(opcode, &mut x[at + 9..at + 9 + len]);
        at += 9 + len;
    }
    let crc = crc32fast::hash(&x[start..footer + 25]);
    x[footer + 25..footer + 29].copy_from_slice(&crc.to_le_bytes());
    x
}

/// `inspect` and `map` on `file`: both exit `code`; returns what inspect printed and what map
/// wrote on its standard error.
fn inspect_and_map(dir: &Path, file: &Path, code: i32) -> (String, String) {
    let f = file.to_str().unwrap();
    let o = run_in(dir, &["inspect", f]);
    assert_eq!(o.status.code(), Some(code), "inspect {f}: {}", said(&o));
    let inspect = String::from_utf8_lossy(&o.stdout).into_owned();
    let out = dir.join(format!("map-{}", file.file_stem().unwrap().to_string_lossy()));
    let o = run_in(dir, &["map", f, "--out", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(code), "map {f}: {}", said(&o));
    assert!(
        out.join(format!("{}.json", file.file_stem().unwrap().to_string_lossy())).exists(),
        "{}",
        said(&o)
    );
    (inspect, String::from_utf8_lossy(&o.stderr).into_owned())
}

#[test]
fn a_chunk_opcode_damaged_is_damage_where_the_summary_names_the_chunk() {
    let d = tempdir();
    let (log, _) = explore(d.path(), "stool", "m1", &[]);
    let bytes = std::fs::read(&log).unwrap();
    let recs = records(&bytes);
    let chunks: Vec<usize> = (0..recs.len()).filter(|&k| recs[k].1 == 0x06).collect();
    assert!(chunks.len() > 10, "{} chunks", chunks.len());
    let first_with_messages = *chunks.iter().find(|&&k| messages_after(&bytes, &recs, k) > 0).unwrap();
    let total: u64 = chunks.iter().map(|&k| messages_after(&bytes, &recs, k)).sum();
    for (name, k) in [
        ("first", chunks[0]),
        ("first-with-messages", first_with_messages),
        ("middle", chunks[chunks.len() / 2]),
    ] {
        let (at, n) = (recs[k].0, messages_after(&bytes, &recs, k));
        let mut x = bytes.clone();
        x[at] = 0x77;
        let bad = d.path().join(format!("{name}.mcap"));
        std::fs::write(&bad, &x).unwrap();
        let (inspect, err) = inspect_and_map(d.path(), &bad, 3);
        let lost =
            if n > 0 { format!("{n} messages lost") } else { "its index lists no message index".into() };
        let want = format!(
            "the chunk at byte {at} (named by the summary's chunk index) has opcode 0x77: skipped, {lost}"
        );
        for (what, text) in [("inspect", &inspect), ("map", &err)] {
            assert!(text.contains(&want), "{name}, {what}: {text}");
            assert!(
                text.contains("1 chunk indexes of the summary that the data section contradicts"),
                "{text}"
            );
            assert!(
                !text.contains("records of unknown opcode"),
                "{name}, {what}: not a private record: {text}"
            );
        }
        assert!(inspect.contains("  DAMAGED: 1 chunks skipped, "), "{inspect}");
        assert!(
            inspect.contains(&format!("  {} messages in {} chunks", total - n, chunks.len())),
            "{inspect}"
        );
    }
}

#[test]
fn a_summary_that_counts_other_than_the_file_holds_is_damage() {
    let d = tempdir();
    let (log, _) = explore(d.path(), "stool", "m1", &[]);
    let bytes = std::fs::read(&log).unwrap();
    // The statistics counting 7 messages more.
    let mut counted = 0;
    let x = edit_summary(&bytes, |opcode, body| {
        if opcode == 0x0B {
            counted = u64::from_le_bytes(body[..8].try_into().unwrap());
            body[..8].copy_from_slice(&(counted + 7).to_le_bytes());
        }
    });
    let bad = d.path().join("stats.mcap");
    std::fs::write(&bad, &x).unwrap();
    let (inspect, err) = inspect_and_map(d.path(), &bad, 3);
    let want =
        format!("the summary's statistics count {} messages, {counted} were read: 7 lost", counted + 7);
    assert!(inspect.contains(&want) && err.contains(&want), "{inspect}\n{err}");
    assert!(inspect.contains("7 messages lost"), "{inspect}");
    // The last chunk's index pointing past the end of the file.
    let last = records(&bytes).iter().rfind(|r| r.1 == 0x06).unwrap().0 as u64;
    let past = bytes.len() as u64 + 1000;
    let x = edit_summary(&bytes, |opcode, body| {
        if opcode == 0x08 && u64::from_le_bytes(body[16..24].try_into().unwrap()) == last {
            body[16..24].copy_from_slice(&past.to_le_bytes());
        }
    });
    let bad = d.path().join("past.mcap");
    std::fs::write(&bad, &x).unwrap();
    let (inspect, err) = inspect_and_map(d.path(), &bad, 3);
    let want = format!("the summary's chunk index names a chunk at byte {past} of");
    assert!(inspect.contains(&want) && err.contains(&want), "{inspect}\n{err}");
    assert!(inspect.contains(&format!("past the end of the file ({} bytes)", bytes.len())), "{inspect}");
}

#[test]
fn private_records_no_chunk_index_names_are_not_damage() {
    let d = tempdir();
    let (log, _) = explore(d.path(), "stool", "m1", &[]);
    let bytes = std::fs::read(&log).unwrap();
    // The log written again by the mcap crate (chunked, indexed), its metadata and messages as
    // they were, with a private record between two chunks and one inside a chunk.
    let inv = haptimap::log::inspect::inventory(&log, &Default::default()).unwrap();
    let mut out = std::io::Cursor::new(Vec::new());
    {
        let mut w = mcap::WriteOptions::new().chunk_size(Some(1 << 18)).create(&mut out).unwrap();
        for (name, values) in &inv.metadata {
            let m = mcap::records::Metadata { name: name.clone(), metadata: values.clone() };
            w.write_metadata(&m).unwrap();
        }
        let mut ids = std::collections::BTreeMap::new();
        for (k, m) in mcap::MessageStream::new(&bytes).unwrap().enumerate() {
            crate::logs::copy_message(&mut w, &mut ids, &m.unwrap());
            if k == 5000 {
                w.write_private_record(0x80, b"between chunks", Default::default()).unwrap();
            }
            if k == 9000 {
                let inside = mcap::write::PrivateRecordOptions::IncludeInChunks.into();
                w.write_private_record(0xA5, b"inside a chunk", inside).unwrap();
            }
        }
        w.finish().unwrap();
    }
    let file = d.path().join("private.mcap");
    std::fs::write(&file, out.into_inner()).unwrap();
    assert!(records(&std::fs::read(&file).unwrap()).iter().any(|r| r.1 == 0x80));
    let (inspect, _) = inspect_and_map(d.path(), &file, 0);
    assert!(
        inspect.contains("  2 records of unknown opcode skipped (the MCAP spec allows them"),
        "{inspect}"
    );
    assert!(inspect.contains("  no damage found"), "{inspect}");
}
