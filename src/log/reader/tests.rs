//! The reader's unit tests: schemas found with or without the summary's, a damaged summary,
//! records of unknown opcode, the limits; and the summary as a second witness of the data
//! section.

use super::*;
use crate::log::records::op;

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
            assert_eq!(schemas, vec![Some("test.Thing".to_string())], "chunked {chunked}, repeat {repeat}");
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

// --- The summary as a second witness ----------------------------------------------------------

/// A zstd-chunked log of 1000 messages on two channels in some twelve chunks, with message
/// indexes, chunk indexes and statistics; `private`: a private record (0x80) between two chunks
/// and one inside a chunk.
fn chunked_log(private: bool) -> Vec<u8> {
    let mut buf = std::io::Cursor::new(Vec::new());
    {
        let opts =
            mcap::WriteOptions::new().compression(Some(mcap::Compression::Zstd)).chunk_size(Some(8000));
        let mut w = opts.create(&mut buf).unwrap();
        let s = w.add_schema("test.Thing", "jsonschema", b"{}").unwrap();
        let a = w.add_channel(s, "/a", "json", &BTreeMap::new()).unwrap();
        let b = w.add_channel(s, "/b", "json", &BTreeMap::new()).unwrap();
        for k in 0..1000u32 {
            let h = mcap::records::MessageHeader {
                channel_id: if k % 3 == 0 { b } else { a },
                sequence: k,
                log_time: k as u64,
                publish_time: k as u64,
            };
            w.write_to_known_channel(&h, format!("{{\"k\": {k}, \"pad\": \"{:080}\"}}", k).as_bytes())
                .unwrap();
            if private && k == 500 {
                w.write_private_record(0x80, b"between", Default::default()).unwrap();
            }
            if private && k == 700 {
                let inside = mcap::write::PrivateRecordOptions::IncludeInChunks.into();
                w.write_private_record(0x81, b"inside", inside).unwrap();
            }
        }
        w.finish().unwrap();
    }
    buf.into_inner()
}

/// The records of the data section up to its Data End: (offset, opcode, body length).
fn data_records(b: &[u8]) -> Vec<(usize, u8, usize)> {
    let mut out = Vec::new();
    let mut at = 8;
    while at + 9 <= b.len() {
        let len = u64::from_le_bytes(b[at + 1..at + 9].try_into().unwrap()) as usize;
        out.push((at, b[at], len));
        if b[at] == op::DATA_END || b[at] == op::FOOTER {
            break;
        }
        at += 9 + len;
    }
    out
}

/// The offsets of the chunks.
fn chunk_offsets(b: &[u8]) -> Vec<usize> {
    data_records(b).into_iter().filter(|r| r.1 == op::CHUNK).map(|r| r.0).collect()
}

/// `b` with `f` applied to the body of each summary record (opcode, body; lengths kept), the
/// footer's summary CRC made again.
fn edit_summary(b: &[u8], mut f: impl FnMut(u8, &mut [u8])) -> Vec<u8> {
    let mut x = b.to_vec();
    let footer = x.len() - 8 - 29;
    let start = u64::from_le_bytes(x[footer + 9..footer + 17].try_into().unwrap()) as usize;
    let mut at = start;
    while at < footer {
        let len = u64::from_le_bytes(x[at + 1..at + 9].try_into().unwrap()) as usize;
        let opcode = x[at];
        f(opcode, &mut x[at + 9..at + 9 + len]);
        at += 9 + len;
    }
    let mut h = crc32fast::Hasher::new();
    h.update(&x[start..footer + 25]);
    x[footer + 25..footer + 29].copy_from_slice(&h.finalize().to_le_bytes());
    x
}

/// The messages the chunk at `at` holds, by its message indexes in the data section.
fn messages_in_chunk(b: &[u8], at: usize) -> u64 {
    let recs = data_records(b);
    let k = recs.iter().position(|r| r.0 == at).unwrap();
    recs[k + 1..]
        .iter()
        .take_while(|r| r.1 == op::MESSAGE_INDEX)
        .map(|r| u32::from_le_bytes(b[r.0 + 11..r.0 + 15].try_into().unwrap()) as u64 / 16)
        .sum()
}

fn read_quietly(b: &[u8]) -> ReadReport {
    read_bytes(b, Path::new("t.mcap"), &ReadOptions::default(), |_| {}).unwrap()
}

fn said(r: &ReadReport) -> String {
    format!("{}\n{}", crate::log::report::damage_parts(r).join(", "), r.warnings.join("\n"))
}

#[test]
fn the_test_log_is_clean_and_has_chunks_enough() {
    for private in [false, true] {
        let b = chunked_log(private);
        let r = read_quietly(&b);
        assert!(r.is_clean(), "{r:?}");
        assert_eq!((r.messages, r.summary_messages), (1000, Some(1000)));
        assert!(chunk_offsets(&b).len() >= 8, "{} chunks", chunk_offsets(&b).len());
        assert_eq!(r.unknown_records, if private { 2 } else { 0 });
    }
}

#[test]
fn a_chunk_the_index_names_with_its_opcode_damaged_is_damage_its_messages_lost() {
    let b = chunked_log(false);
    let chunks = chunk_offsets(&b);
    for (which, at) in [("first", chunks[0]), ("middle", chunks[chunks.len() / 2])] {
        let n = messages_in_chunk(&b, at);
        assert!(n > 0, "{which}");
        // 0x77 (unknown), 0x05 (a message: it must not be handed on as one), 0x0F (data end:
        // the data section must not end there).
        for opcode in [0x77u8, op::MESSAGE, op::DATA_END] {
            let mut x = b.clone();
            x[at] = opcode;
            let r = read_quietly(&x);
            let s = said(&r);
            assert!(!r.is_clean(), "{which} {opcode:#04x}: {s}");
            assert_eq!((r.index_mismatches, r.chunks_skipped, r.unknown_records), (1, 1, 0), "{which}: {s}");
            assert_eq!((r.messages, r.messages_lost), (1000 - n, n), "{which} {opcode:#04x}: {s}");
            assert_eq!(r.unknown_channel, 0, "{s}");
            assert!(!r.statistics_mismatch, "the lost messages are counted: {s}");
            let want = format!(
                "the chunk at byte {at} (named by the summary's chunk index) has opcode {opcode:#04x}: skipped, {n} messages lost"
            );
            assert!(r.warnings.contains(&want), "{which}: {s}");
            assert!(s.contains("1 chunk indexes of the summary that the data section contradicts"), "{s}");
        }
        // Read as a stream there is no summary to witness: a record of unknown opcode, said
        // nothing of (the first chunk held the channels: its messages are on undeclared ones).
        let mut x = b.clone();
        x[at] = 0x77;
        let r = read_stream(&x[..], Path::new("t"), &ReadOptions::default(), |_| {}).unwrap();
        assert_eq!((r.unknown_records, r.index_mismatches, r.statistics_mismatch), (1, 0, false), "{r:?}");
        assert_eq!(r.messages + r.unknown_channel, 1000 - n, "{r:?}");
        assert_eq!(r.is_clean(), which == "middle", "{r:?}");
    }
}

#[test]
fn a_record_of_another_length_than_its_chunk_index_says_is_damage() {
    let b = chunked_log(false);
    let at = chunk_offsets(&b)[3];
    let n = messages_in_chunk(&b, at);
    let len = u64::from_le_bytes(b[at + 1..at + 9].try_into().unwrap());
    let with_len = |opcode: u8, len: u64| {
        let mut x = b.clone();
        x[at] = opcode;
        x[at + 1..at + 9].copy_from_slice(&len.to_le_bytes());
        read_quietly(&x)
    };
    // A chunk 10 bytes shorter: read as it says, it does not parse; its messages are missing
    // from what the statistics count.
    let r = with_len(op::CHUNK, len - 10);
    let s = said(&r);
    let want = format!(
        "the chunk at byte {at} is {} bytes long where the summary's chunk index says {}",
        len - 1,
        len + 9
    );
    assert!(r.warnings.iter().any(|w| w.starts_with(&want)), "{s}");
    assert_eq!((r.messages, r.messages_lost, r.statistics_mismatch), (1000 - n, n, true), "{s}");
    // 10 bytes longer: it parses and checks out, its messages are read; the framing after it,
    // broken, resumes at the next chunk.
    let r = with_len(op::CHUNK, len + 10);
    let s = said(&r);
    assert!(
        !r.is_clean()
            && r.index_mismatches >= 1
            && r.warnings[0].starts_with(&format!("the chunk at byte {at} is")),
        "{s}"
    );
    assert_eq!((r.messages, r.messages_lost), (1000, 0), "{s}");
    // Neither a chunk nor of its length: skipped, not handed on as a message.
    let r = with_len(op::MESSAGE, len - 10);
    let s = said(&r);
    assert!(
        s.contains(&format!("where a record of opcode 0x05 and {} bytes starts: skipped", len - 1)),
        "{s}"
    );
    assert_eq!((r.messages, r.messages_lost, r.unknown_channel), (1000 - n, n, 0), "{s}");
}

#[test]
fn statistics_that_disagree_are_damage() {
    let b = chunked_log(false);
    for (count, lost) in [(1005u64, 5u64), (990, 0)] {
        let x = edit_summary(&b, |opcode, body| {
            if opcode == op::STATISTICS {
                body[..8].copy_from_slice(&count.to_le_bytes());
            }
        });
        let r = read_quietly(&x);
        let s = said(&r);
        assert!(!r.is_clean() && r.statistics_mismatch && r.index_mismatches == 0, "{count}: {s}");
        assert_eq!((r.messages, r.messages_lost, r.summary_messages), (1000, lost, Some(count)), "{s}");
        let want = if lost > 0 {
            format!("the summary's statistics count {count} messages, 1000 were read: {lost} lost")
        } else {
            format!("the summary's statistics count {count} messages, 1000 were read: more than it counts")
        };
        assert!(r.warnings.contains(&want), "{s}");
        assert!(
            s.contains(&format!("the messages are not what the summary's statistics count ({count})")),
            "{s}"
        );
    }
}

#[test]
fn a_chunk_index_outside_the_data_section_is_damage() {
    let b = chunked_log(false);
    let last = *chunk_offsets(&b).last().unwrap() as u64;
    for (to, want) in
        [(b.len() as u64 + 100, "past the end of the file"), (3, "where the file's header must be")]
    {
        let x = edit_summary(&b, |opcode, body| {
            if opcode == op::CHUNK_INDEX && u64::from_le_bytes(body[16..24].try_into().unwrap()) == last {
                body[16..24].copy_from_slice(&to.to_le_bytes());
            }
        });
        let r = read_quietly(&x);
        let s = said(&r);
        assert!(!r.is_clean() && r.index_mismatches == 1, "{to}: {s}");
        assert!(s.contains(&format!("names a chunk at byte {to} of")) && s.contains(want), "{s}");
        // The chunk is where it was: read, unindexed; nothing is lost.
        assert_eq!((r.messages, r.messages_lost, r.statistics_mismatch), (1000, 0, false), "{s}");
    }
}

#[test]
fn a_chunk_holding_other_than_its_index_lists_is_damage() {
    let b = chunked_log(false);
    let at = chunk_offsets(&b)[2] as u64;
    // The index's message index length one entry longer: it lists a message more.
    let x = edit_summary(&b, |opcode, body| {
        if opcode == op::CHUNK_INDEX && u64::from_le_bytes(body[16..24].try_into().unwrap()) == at {
            let map = u32::from_le_bytes(body[32..36].try_into().unwrap()) as usize;
            let f = 36 + map;
            let len = u64::from_le_bytes(body[f..f + 8].try_into().unwrap());
            body[f..f + 8].copy_from_slice(&(len + 16).to_le_bytes());
        }
    });
    let r = read_quietly(&x);
    let s = said(&r);
    assert!(!r.is_clean() && r.index_mismatches == 1 && r.messages == 1000, "{s}");
    assert!(s.contains(&format!("the chunk at byte {at} holds")) && s.contains(": 1 messages lost"), "{s}");
}

#[test]
fn a_record_running_over_an_indexed_chunk_resumes_at_it() {
    let b = chunked_log(false);
    let next = chunk_offsets(&b)[4];
    // The message index just before that chunk made 100 bytes longer: it runs into the chunk.
    let recs = data_records(&b);
    let k = recs.iter().position(|r| r.0 == next).unwrap();
    let (at, opcode, len) = recs[k - 1];
    assert_eq!(opcode, op::MESSAGE_INDEX);
    let mut x = b.clone();
    x[at + 1..at + 9].copy_from_slice(&(len as u64 + 100).to_le_bytes());
    let r = read_quietly(&x);
    let s = said(&r);
    assert!(!r.is_clean() && r.index_mismatches == 1, "{s}");
    assert_eq!((r.messages, r.messages_lost, r.bytes_lost), (1000, 0, (next - at) as u64), "{s}");
    assert!(
        s.contains(&format!("runs over the chunk the summary's chunk index names at byte {next}")),
        "{s}"
    );
}

#[test]
fn private_records_in_a_clean_file_stay_clean() {
    let b = chunked_log(true);
    for stream in [false, true] {
        let r = if stream {
            read_stream(&b[..], Path::new("t"), &ReadOptions::default(), |_| {}).unwrap()
        } else {
            read_quietly(&b)
        };
        assert!(r.is_clean(), "stream {stream}: {}", said(&r));
        assert_eq!((r.unknown_records, r.messages, r.index_mismatches), (2, 1000, 0));
        assert!(crate::log::report::unknown_records_said(&r).is_some());
    }
}
