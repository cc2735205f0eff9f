//! MCAP read as the spec says, proved on files of other writers: the fixture bag's messages
//! written again by the official Python `mcap` writer in every layout it offers (chunked or not,
//! each compression, summary repetition on and off — a summary with channels but not schemas —,
//! no indexes, no statistics, no summary at all), by `mcap-ros2-support` and by `rosbags`
//! (rosbag2 bag folders); records of unknown opcode (skipped, counted, said, not damage); and a
//! summary whose CRC does not match (damage, exit 3, the map made from the data section).
//!
//! Every variant must give the fixture's own map, byte for byte as JSON apart from the log's
//! path in `source` (and that map valid against the shipped schema), and `inspect` must list its
//! channels with their schema and count. The files are made at test time by
//! `tests/conformance/tools/rewrite_bag.py`.

use crate::checkers::{assert_valid_map, python, tool};
use crate::harness::{fixture, haptimap, run_in, said, tempdir};
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Output, Stdio};

/// Map flags that make the test one of reading, not of the self-calibration: the fixture's tool
/// and sign convention, no tare.
const GIVEN: [&str; 8] = [
    "--roller-radius",
    "0.02",
    "--roller-offset",
    "0,0,-0.1",
    "--wrench-sign",
    "env-on-tool",
    "--tare",
    "off",
];

/// The fixture's message count, as the summary of every variant with statistics counts it.
const MESSAGES: u64 = 5142;

/// Writes `variants` into `dir` with `tests/conformance/tools/rewrite_bag.py`; returns its
/// manifest.
fn rewrite(dir: &Path, variants: &[&str]) -> Value {
    let o = python()
        .arg(tool("rewrite_bag.py"))
        .arg(fixture("ros2/stool.mcap"))
        .arg(dir)
        .args(variants)
        .output()
        .expect("python3 runs (needs `pip install mcap mcap-ros2-support rosbags`)");
    assert!(o.status.success(), "rewrite_bag.py: {}", said(&o));
    let m: Value = serde_json::from_slice(&o.stdout).expect("a JSON manifest");
    for v in variants {
        assert!(m.get(*v).is_some(), "{v} missing from the manifest: {m}");
    }
    m
}

/// The map JSON of `log` mapped into `dir/out` (`log` read through a pipe when `stdin`), its
/// path in `source` removed; and the command's output.
fn map_in(dir: &Path, log: &Path, out: &str, stdin: bool) -> (Output, Option<Value>) {
    let mut c = haptimap();
    c.current_dir(dir).arg("map").arg(if stdin { Path::new("/dev/stdin") } else { log });
    c.args(["--out", out]).args(GIVEN);
    let o = if stdin {
        // A pipe, not the file redirected: it cannot seek.
        use std::io::Write;
        let mut child = c
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .expect("the binary runs");
        let mut pipe = child.stdin.take().unwrap();
        let bytes = std::fs::read(log).unwrap();
        let feed = std::thread::spawn(move || pipe.write_all(&bytes));
        let o = child.wait_with_output().unwrap();
        feed.join().unwrap().expect("the whole file is read from the pipe");
        o
    } else {
        c.output().expect("the binary runs")
    };
    let stem =
        if stdin { "stdin".to_string() } else { log.file_stem().unwrap().to_string_lossy().into_owned() };
    let json = dir.join(out).join(format!("{stem}.json"));
    let map = json.exists().then(|| {
        let mut v: Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
        let log = v["source"].as_object_mut().expect("a source block").remove("log");
        assert!(log.is_some(), "the source names the log");
        v
    });
    (o, map)
}

/// The fixture's map (written by rosbags, uncompressed chunks), to compare every variant with.
fn reference(dir: &Path) -> Value {
    let (o, map) = map_in(dir, &fixture("ros2/stool.mcap"), "reference", false);
    assert!(o.status.success(), "{}", said(&o));
    let m = haptimap::map::ContourMap::load(&dir.join("reference/stool.json")).unwrap();
    assert_valid_map(&m);
    let kinds: Vec<&str> = m.discontinuities.iter().map(|d| d.kind.as_str()).collect();
    assert_eq!(kinds, ["concave", "convex", "convex", "concave"], "the fixture maps its stool");
    map.unwrap()
}

/// Asserts two maps are equal, naming the first field that differs.
fn same_map(got: &Value, want: &Value, what: &str) {
    if got == want {
        return;
    }
    for (k, v) in want.as_object().unwrap() {
        assert_eq!(got.get(k), Some(v), "{what}: the map's `{k}` differs from the fixture's");
    }
    panic!("{what}: the map has other fields than the fixture's");
}

/// Maps `log` (a file or a bag folder) in `dir` and checks the map is the fixture's; the
/// command's output.
fn maps_as_the_fixture(dir: &Path, log: &Path, want: &Value, what: &str, stdin: bool) -> Output {
    let out = format!("out-{what}{}", if stdin { "-pipe" } else { "" });
    let (o, map) = map_in(dir, log, &out, stdin);
    assert!(o.status.success(), "{what} (pipe: {stdin}): {}", said(&o));
    same_map(&map.expect("a map"), want, what);
    o
}

/// `inspect LOG`: the channels the writer wrote, with their schema and count, the summary as
/// the official reader sees it, no damage, exit 0; its standard output.
fn inspects_as_written(dir: &Path, log: &Path, entry: &Value, what: &str) -> String {
    let o = run_in(dir, &["inspect", log.to_str().unwrap()]);
    assert!(o.status.success(), "{what}: {}", said(&o));
    let s = String::from_utf8_lossy(&o.stdout).into_owned();
    let total: u64 = entry["channels"].as_object().unwrap().values().map(|c| c[1].as_u64().unwrap()).sum();
    assert_eq!(total, MESSAGES);
    assert!(s.contains(&format!("\n  {total} messages in ")), "{what}: {s}");
    let said_of_summary = match entry["summary"].as_str().unwrap() {
        "counts" => format!("(the summary counts {total})"),
        "no statistics" => "(the summary has no statistics)".into(),
        "none" => "(no summary)".into(),
        "stream" => "(read as a stream: no summary)".into(),
        other => panic!("manifest: {other}"),
    };
    assert!(s.contains(&said_of_summary), "{what}: wants {said_of_summary}\n{s}");
    for (topic, c) in entry["channels"].as_object().unwrap() {
        let line = s
            .lines()
            .find(|l| l.split_whitespace().next() == Some(topic.as_str()))
            .unwrap_or_else(|| panic!("{what}: no line for {topic}\n{s}"));
        let f: Vec<&str> = line.split_whitespace().collect();
        assert_eq!(f[1], c[0].as_str().unwrap(), "{what}: {topic}'s schema\n{s}");
        assert_eq!(f[2], "cdr/ros2msg", "{what}: {topic}'s encodings\n{s}");
        assert_eq!(f[3], c[1].to_string(), "{what}: {topic}'s count\n{s}");
    }
    let unknown = entry["unknown"].as_u64().unwrap();
    let note = format!("{unknown} records of unknown opcode skipped");
    assert_eq!(s.contains(&note), unknown > 0, "{what}: {s}");
    assert!(s.contains("no damage found"), "{what}: {s}");
    s
}

const OFFICIAL: [&str; 17] = [
    "chunked_zstd",
    "chunked_lz4",
    "chunked_none",
    "chunked_small_chunks",
    "chunked_channels_not_schemas",
    "chunked_neither_repeated",
    "chunked_no_indexes",
    "chunked_no_statistics",
    "chunked_no_crcs",
    "chunked_data_crc",
    "chunked_attachment_metadata",
    "chunked_no_summary",
    "unchunked",
    "unchunked_channels_not_schemas",
    "unchunked_no_summary_offsets",
    "unchunked_attachment_metadata",
    "unchunked_no_summary",
];

/// The official writer, every layout: `inspect` lists what was written and `map` makes the
/// fixture's map, from the file and through a pipe (no summary, no seeking).
#[test]
fn conformance_official_writer_every_layout() {
    let _turn = crate::live::not_real_time();
    let d = tempdir();
    let want = reference(d.path());
    let m = rewrite(d.path(), &OFFICIAL);
    for v in OFFICIAL {
        let log = d.path().join(format!("{v}.mcap"));
        let s = inspects_as_written(d.path(), &log, &m[v], v);
        if v.contains("attachment_metadata") {
            assert!(s.contains("metadata `operator`:") && s.contains("site: lab 3"), "{v}: {s}");
        }
        let o = maps_as_the_fixture(d.path(), &log, &want, v, false);
        let out = String::from_utf8_lossy(&o.stdout);
        assert!(
            out.contains("5142 messages, 2571 samples (wrench on /ft_sensor/wrench, pose on /tool/pose)"),
            "{v}: {out}"
        );
        assert!(o.stderr.is_empty(), "{v}: {}", said(&o));
        maps_as_the_fixture(d.path(), &log, &want, v, true);
    }
}

/// `mcap-ros2-support`: its own CDR encoder and file layout.
#[test]
fn conformance_mcap_ros2_writer() {
    let _turn = crate::live::not_real_time();
    let d = tempdir();
    let want = reference(d.path());
    let variants = ["mcap_ros2_zstd", "mcap_ros2_none_small_chunks"];
    let m = rewrite(d.path(), &variants);
    for v in variants {
        let log = d.path().join(format!("{v}.mcap"));
        let s = inspects_as_written(d.path(), &log, &m[v], v);
        assert!(s.contains("mcap-ros2-support/"), "{v}: the header's library\n{s}");
        maps_as_the_fixture(d.path(), &log, &want, v, false);
    }
}

/// `rosbags`: rosbag2 bag folders in MCAP storage (version 8 and 9; no compression, zstd
/// chunks, zstd messages, the file compressed whole), read as folders.
#[test]
fn conformance_rosbags_bag_folders() {
    let _turn = crate::live::not_real_time();
    let d = tempdir();
    let want = reference(d.path());
    let variants =
        ["rosbags_v8", "rosbags_v9_storage_zstd", "rosbags_v9_message_zstd", "rosbags_v9_file_zstd"];
    let m = rewrite(d.path(), &variants);
    for v in variants {
        let dir: PathBuf = d.path().join(v);
        assert!(dir.join("metadata.yaml").exists(), "{v}: a bag folder");
        let s = inspects_as_written(d.path(), &dir, &m[v], v);
        assert!(
            s.contains("bag folder: 1 file, storage `mcap`") && s.contains("library `rosbags-"),
            "{v}: {s}"
        );
        maps_as_the_fixture(d.path(), &dir, &want, v, false);
    }
}

/// Records of unknown opcode (0x80 and 0xFF private, 0x42 reserved) in the data section and
/// one (0x81) in the summary: skipped, counted and said by `inspect` and `map`, not damage
/// (exit 0), the map the fixture's; through a pipe too.
#[test]
fn conformance_unknown_opcodes_are_skipped_counted_and_said() {
    let _turn = crate::live::not_real_time();
    let d = tempdir();
    let want = reference(d.path());
    let m = rewrite(d.path(), &["unknown_opcodes"]);
    assert_eq!(m["unknown_opcodes"]["unknown"], 4);
    let log = d.path().join("unknown_opcodes.mcap");
    inspects_as_written(d.path(), &log, &m["unknown_opcodes"], "unknown_opcodes");
    for stdin in [false, true] {
        let o = maps_as_the_fixture(d.path(), &log, &want, "unknown_opcodes", stdin);
        let out = String::from_utf8_lossy(&o.stdout);
        assert!(
            out.contains("4 records of unknown opcode skipped (the MCAP spec allows them"),
            "{}",
            said(&o)
        );
        assert!(o.stderr.is_empty(), "not a warning: {}", said(&o));
    }
}

/// The records of a summary section, as (offset, opcode), and where its footer is.
fn summary_records(b: &[u8]) -> (Vec<(usize, u8)>, usize) {
    let footer = b.len() - 8 - 29;
    assert_eq!(b[footer], 0x02, "a footer");
    let mut at = u64::from_le_bytes(b[footer + 9..footer + 17].try_into().unwrap()) as usize;
    assert!(at > 0, "a summary");
    let mut recs = Vec::new();
    while at < footer {
        recs.push((at, b[at]));
        at += 9 + u64::from_le_bytes(b[at + 1..at + 9].try_into().unwrap()) as usize;
    }
    assert_eq!(at, footer, "the summary's records end at the footer");
    (recs, footer)
}

/// A byte of the summary flipped (a schema's name, a chunk index's offset, the footer's
/// summary-offset field — all covered by the footer's summary CRC): `map` exits 3 saying the
/// summary is damaged, and the map, made from the data section, is the fixture's; `inspect`
/// says so too; no schema is said to be defined twice (the damaged summary's records are not
/// read as data). Read through a pipe (where no summary is read) it is a clean file.
#[test]
fn conformance_a_summary_crc_mismatch_is_damage() {
    let _turn = crate::live::not_real_time();
    let d = tempdir();
    let want = reference(d.path());
    rewrite(d.path(), &["chunked_zstd", "unchunked"]);
    let mut cases = Vec::new();
    for v in ["chunked_zstd", "unchunked"] {
        let b = std::fs::read(d.path().join(format!("{v}.mcap"))).unwrap();
        let (recs, footer) = summary_records(&b);
        let schema = recs.iter().find(|r| r.1 == 0x03).expect("the summary repeats the schemas").0;
        // id (2), name length (4), then the name: its first letter.
        cases.push((format!("{v}-schema-name"), b.clone(), schema + 9 + 2 + 4));
        if let Some(ci) = recs.iter().find(|r| r.1 == 0x08) {
            // start and end time (8 + 8), then the chunk's offset.
            cases.push((format!("{v}-chunk-index"), b.clone(), ci.0 + 9 + 16));
        }
        cases.push((format!("{v}-footer-offsets"), b, footer + 17));
    }
    assert_eq!(cases.len(), 5);
    for (name, mut b, at) in cases {
        b[at] ^= 0x01;
        let log = d.path().join(format!("{name}.mcap"));
        std::fs::write(&log, &b).unwrap();
        let (o, map) = map_in(d.path(), &log, "damaged", false);
        assert_eq!(o.status.code(), Some(3), "{name}: {}", said(&o));
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(
            err.contains("warning: data lost or skipped: its summary is damaged\n")
                && err.contains("the summary has a bad CRC"),
            "{name}: {err}"
        );
        assert!(!err.contains("defined twice"), "{name}: the summary read as data: {err}");
        same_map(&map.expect("a map"), &want, &name);
        let i = run_in(d.path(), &["inspect", log.to_str().unwrap()]);
        assert_eq!(i.status.code(), Some(3), "{name}: {}", said(&i));
        let s = String::from_utf8_lossy(&i.stdout);
        assert!(
            s.contains("5142 messages in ")
                && s.contains("(its summary is damaged: not used)")
                && s.contains("DAMAGED: its summary is damaged\n")
                && s.contains("the summary has a bad CRC"),
            "{name}: {s}"
        );
        maps_as_the_fixture(d.path(), &log, &want, &name, true);
    }
}
