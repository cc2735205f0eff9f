//! MCAP logs: what `explore` records (checked by the official Python MCAP reader against the
//! official Foxglove schemas), offline maps equal to the online ones, `inspect`, and every kind
//! of bad or damaged log.

use crate::harness::{read_json, run_in, said, tempdir};
use haptimap::map::ContourMap;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;

/// Runs `tests/tools/checklog.py` (official `mcap` reader, `jsonschema`) on a log.
fn checklog(log: &Path) {
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/tools/checklog.py");
    let o = crate::harness::python()
        .arg(&script)
        .arg(log)
        .output()
        .expect("python3 runs (the log check needs `pip install mcap jsonschema`)");
    assert!(
        o.status.success(),
        "official reader refuses {}: {}{}\n(needs `pip install mcap jsonschema`)",
        log.display(),
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
}

/// Explores `scene` with `method` in `dir`; returns the paths of the log and the online map.
fn explore(dir: &Path, scene: &str, method: &str, extra: &[&str]) -> (PathBuf, PathBuf) {
    let mut args = vec!["explore", "--scene", scene, "--method", method, "-q", "--out", "run"];
    args.extend_from_slice(extra);
    let o = run_in(dir, &args);
    assert!(o.status.success(), "{}", said(&o));
    let stem = format!("{scene}-{method}");
    (dir.join("run").join(format!("{stem}.mcap")), dir.join("run").join(format!("{stem}.json")))
}

fn without_source(map: &Path) -> String {
    let text = std::fs::read_to_string(map).unwrap();
    let at = text.find("  \"source\": {").expect("a source block");
    text[..at].to_string()
}

#[test]
fn explore_logs_are_valid_for_the_official_reader() {
    let d = tempdir();
    let (log, _) = explore(d.path(), "triangle", "m2", &["--noise", "realistic"]);
    checklog(&log);
    // Field by field, through the official reader: every wrench of the log is in the CSV.
    let script = r#"
import sys, json, csv
from mcap.reader import make_reader
rows = {round(float(r["t"]) * 1e9): r for r in csv.DictReader(open(sys.argv[2]))}
n = 0
with open(sys.argv[1], "rb") as f:
    run = [m for m in make_reader(f, validate_crcs=True).iter_metadata() if m.name == "haptimap.run"][0]
    # Log time at a fixed epoch, 2026-01-01T00:00:00Z.
    t0 = int(run.metadata["start_time_ns"])
    assert t0 == 1767225600 * 10**9, t0
    f.seek(0)
    for schema, channel, msg in make_reader(f, validate_crcs=True).iter_messages(topics=["/ft_sensor/wrench", "/tool/pose"]):
        m = json.loads(msg.data)
        t = m["timestamp"]["sec"] * 10**9 + m["timestamp"]["nsec"]
        assert t == msg.log_time, (t, msg.log_time)
        r = rows[t - t0]
        if channel.topic == "/ft_sensor/wrench":
            assert schema.name == "haptimap.WrenchStamped" and m["frame_id"] == "ft_sensor"
            assert m["force"]["x"] == float(r["fx"]) and m["force"]["z"] == float(r["fz"]), (m, r)
            assert m["torque"]["y"] == float(r["ty"]) and m["force"]["y"] == 0.0
        else:
            assert schema.name == "foxglove.PoseInFrame" and m["frame_id"] == "world"
            p = m["pose"]["position"]
            assert p["x"] == float(r["x"]) and p["z"] == float(r["z"]) and p["y"] == 0.0
            assert m["pose"]["orientation"] == {"x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0}
        n += 1
print(n)
"#;
    let csv = log.with_extension("csv");
    let o = crate::harness::python().args(["-c", script]).arg(&log).arg(&csv).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let n: usize = String::from_utf8_lossy(&o.stdout).trim().parse().unwrap();
    assert!(n > 9000, "only {n} messages checked");
}

/// A seek shows the whole picture: each `/map/full` message holds the objects, the contour so
/// far and the corners with their labels (the last one the map's corners); `/log` says the start,
/// each corner found and the end.
#[test]
fn logs_replay_well_after_a_seek() {
    let d = tempdir();
    let (log, map) = explore(d.path(), "stool", "m1", &[]);
    let map = ContourMap::load(&map).unwrap();
    let script = r#"
import sys, json
from mcap.reader import make_reader
full, lines = [], []
with open(sys.argv[1], "rb") as f:
    for schema, channel, msg in make_reader(f).iter_messages(topics=["/map/full", "/log"]):
        m = json.loads(msg.data)
        if channel.topic == "/log":
            lines.append((msg.log_time, m["level"], m["message"]))
        else:
            full.append((msg.log_time, m))
    f.seek(0)
    topics = sorted(c.topic for c in make_reader(f).get_summary().channels.values())
print(json.dumps({"full": [(t, m) for t, m in full], "lines": lines, "topics": topics}))
"#;
    let o = crate::harness::python().args(["-c", script]).arg(&log).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let full = v["full"].as_array().unwrap();
    // 1 Hz over a 33 s run, and at each corner.
    assert!(full.len() >= 30, "{} whole-picture updates", full.len());
    let mut last_points = 0;
    for f in full {
        let ents = f[1]["entities"].as_array().unwrap();
        let id = |k: &str| ents.iter().find(|e| e["id"] == k).unwrap_or_else(|| panic!("no {k} entity"));
        assert_eq!(id("scene")["lines"].as_array().unwrap().len(), 2, "the table and the stool");
        let points = id("contour")["lines"][0]["points"].as_array().unwrap().len();
        assert!(points + 50 >= last_points, "the contour shrank: {last_points} -> {points}");
        last_points = points;
        let corners = id("corners");
        assert_eq!(corners["spheres"].as_array().unwrap().len(), corners["texts"].as_array().unwrap().len());
    }
    let last = full.last().unwrap()[1]["entities"]
        .as_array()
        .unwrap()
        .iter()
        .find(|e| e["id"] == "corners")
        .unwrap()
        .clone();
    let labels: Vec<&str> =
        last["texts"].as_array().unwrap().iter().map(|t| t["text"].as_str().unwrap()).collect();
    let want: Vec<String> =
        map.discontinuities.iter().map(|d| format!("{} {:.1}°", d.kind.as_str(), d.turn_deg.abs())).collect();
    assert_eq!(labels, want);
    let lines = v["lines"].as_array().unwrap();
    let text = |i: usize| lines[i][2].as_str().unwrap().to_string();
    assert!(text(0).starts_with("explore `stool` with m1"), "{}", text(0));
    assert!(text(lines.len() - 1).starts_with("reached the goal"), "{}", text(lines.len() - 1));
    let said: Vec<String> = (0..lines.len()).map(text).filter(|l| l.contains(" corner, turn ")).collect();
    assert_eq!(said.len(), map.discontinuities.len(), "{said:?}");
    for (l, d) in said.iter().zip(&map.discontinuities) {
        assert!(l.starts_with(d.kind.as_str()), "{l} vs {d:?}");
    }
    // The Foxglove layout shipped with the logs names topics and fields the log has.
    let layout = read_json(&Path::new(env!("CARGO_MANIFEST_DIR")).join("logs/haptimap.foxglove-layout.json"));
    let topics: Vec<&str> = v["topics"].as_array().unwrap().iter().map(|t| t.as_str().unwrap()).collect();
    let mut named = Vec::new();
    for panel in layout["configById"].as_object().unwrap().values() {
        named.extend(panel["topics"].as_object().into_iter().flat_map(|t| t.keys().cloned()));
        for p in panel["paths"].as_array().into_iter().flatten() {
            named.push(p["value"].as_str().unwrap().split('.').next().unwrap().to_string());
        }
        for k in ["topicToRender", "topicPath"] {
            named.extend(panel[k].as_str().map(String::from));
        }
    }
    assert!(named.len() >= 8, "{named:?}");
    for t in &named {
        assert!(
            topics.contains(&t.as_str()),
            "the layout names {t}, which the log does not have ({topics:?})"
        );
    }
}

/// `haptimap map` on the log of each of the six default runs gives the online map, byte for
/// byte apart from the `source` block.
#[test]
fn offline_maps_of_the_six_runs_equal_the_online_maps() {
    let d = tempdir();
    for scene in ["stool", "triangle", "box"] {
        for method in ["m1", "m2"] {
            let (log, online) = explore(d.path(), scene, method, &[]);
            let o = run_in(
                d.path(),
                &["map", log.to_str().unwrap(), "--out", "offline", "-q", "--metrics-json", "m.json"],
            );
            assert!(o.status.success(), "{}", said(&o));
            let offline = d.path().join("offline").join(online.file_name().unwrap());
            assert_eq!(
                without_source(&online),
                without_source(&offline),
                "{scene}-{method}: offline map differs"
            );
            let map = ContourMap::load(&offline).unwrap();
            crate::harness::assert_valid_map(&map);
            assert_eq!(map.source.kind, "log");
            assert_eq!(map.source.scene.as_deref(), Some(scene));
            let m = read_json(&d.path().join("m.json"));
            assert_eq!(m["map"]["corners_matched"], m["map"]["corners_true"], "{m}");
            for ext in ["svg", "json"] {
                assert!(d.path().join("offline").join(format!("{scene}-{method}.{ext}")).exists());
            }
            assert!(d.path().join("offline").join(format!("{scene}-{method}-force.png")).exists());
        }
    }
}

#[test]
fn inspect_lists_channels_metadata_and_damage() {
    let d = tempdir();
    let (log, _) = explore(d.path(), "stool", "m1", &[]);
    let o = run_in(d.path(), &["inspect", log.to_str().unwrap()]);
    assert!(o.status.success(), "{}", said(&o));
    let s = String::from_utf8_lossy(&o.stdout);
    for want in [
        "profile ``",
        "/ft_sensor/wrench      haptimap.WrenchStamped",
        "/tool/pose             foxglove.PoseInFrame",
        "/map/scene             foxglove.SceneUpdate",
        "250.0",
        "metadata `haptimap.run`",
        "method: m1",
        "no damage found",
    ] {
        assert!(s.contains(want), "missing `{want}` in\n{s}");
    }
    let bytes = std::fs::read(&log).unwrap();
    let cut = d.path().join("cut.mcap");
    std::fs::write(&cut, &bytes[..bytes.len() / 2]).unwrap();
    let o = run_in(d.path(), &["inspect", cut.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(3), "{}", said(&o));
    assert!(String::from_utf8_lossy(&o.stdout).contains("DAMAGED"), "{}", said(&o));
}

/// The offsets of the records of an MCAP file: (offset, opcode, length).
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

fn count_messages(summary_line: &str) -> usize {
    summary_line.split_whitespace().nth(1).unwrap().parse().unwrap()
}

/// A log cut anywhere: everything before the cut is mapped, the loss is said, exit 3.
#[test]
fn truncated_logs_map_what_is_before_the_cut() {
    let d = tempdir();
    let (log, _) = explore(d.path(), "stool", "m2", &[]);
    let bytes = std::fs::read(&log).unwrap();
    let n = bytes.len();
    let mut last = 0;
    for frac in [0.15, 0.4, 0.65, 0.9, 0.9999] {
        let cut = d.path().join(format!("cut-{frac}.mcap"));
        std::fs::write(&cut, &bytes[..(n as f64 * frac) as usize]).unwrap();
        let o = run_in(d.path(), &["map", cut.to_str().unwrap(), "--out", "cut"]);
        assert_eq!(o.status.code(), Some(3), "cut at {frac}: {}", said(&o));
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains("the log is cut at byte") && err.contains("bytes not readable"), "{err}");
        let out = String::from_utf8_lossy(&o.stdout);
        let read = count_messages(out.lines().next().unwrap());
        // Roughly the share of the file before the cut (the log's time runs with its bytes).
        let total = 33_392.0;
        assert!(read as f64 > total * (frac - 0.1), "cut at {frac}: only {read} messages");
        assert!(read >= last, "more cut, more messages?");
        last = read;
        assert!(d.path().join("cut").join(format!("cut-{frac}.json")).exists());
    }
    // Cut just after the magic: nothing to map, exit 1.
    let cut = d.path().join("tiny.mcap");
    std::fs::write(&cut, &bytes[..20]).unwrap();
    let o = run_in(d.path(), &["map", cut.to_str().unwrap(), "--out", "cut"]);
    assert_eq!(o.status.code(), Some(1), "{}", said(&o));
    assert!(String::from_utf8_lossy(&o.stderr).contains("no wrench topic"), "{}", said(&o));
}

/// A flipped byte inside a chunk: the chunk is skipped with a warning, the rest is mapped.
#[test]
fn a_chunk_with_a_flipped_byte_is_skipped_and_the_rest_mapped() {
    let d = tempdir();
    let (log, _) = explore(d.path(), "stool", "m1", &[]);
    let mut bytes = std::fs::read(&log).unwrap();
    let chunks: Vec<_> = records(&bytes).into_iter().filter(|r| r.1 == 0x06).collect();
    assert!(chunks.len() > 10);
    let (at, _, len) = chunks[chunks.len() / 2];
    bytes[at + 9 + len - 100] ^= 0x5a;
    let bad = d.path().join("flipped.mcap");
    std::fs::write(&bad, &bytes).unwrap();
    let o = run_in(d.path(), &["map", bad.to_str().unwrap(), "--out", "bad"]);
    assert_eq!(o.status.code(), Some(3), "{}", said(&o));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains(&format!("chunk at byte {at} skipped")), "{err}");
    assert!(err.contains("1 chunks skipped") && err.contains("messages lost"), "{err}");
    let read = count_messages(String::from_utf8_lossy(&o.stdout).lines().next().unwrap());
    assert!(read > 30_000 && read < 33_392, "{read} messages read");
    let m = ContourMap::load(&d.path().join("bad/flipped.json")).unwrap();
    assert!(m.discontinuities.len() >= 3, "{:?}", m.discontinuities);
}

/// A corrupt length field: no attempt to allocate it; reading resumes at the next chunk the
/// summary lists.
#[test]
fn a_corrupt_length_field_resumes_at_the_next_chunk() {
    let d = tempdir();
    let (log, _) = explore(d.path(), "triangle", "m1", &[]);
    let mut bytes = std::fs::read(&log).unwrap();
    let chunks: Vec<_> = records(&bytes).into_iter().filter(|r| r.1 == 0x06).collect();
    let (at, _, _) = chunks[3];
    bytes[at + 1..at + 9].copy_from_slice(&(1u64 << 50).to_le_bytes());
    let bad = d.path().join("badlen.mcap");
    std::fs::write(&bad, &bytes).unwrap();
    let o = run_in(d.path(), &["map", bad.to_str().unwrap(), "--out", "bad"]);
    assert_eq!(o.status.code(), Some(3), "{}", said(&o));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains(&format!("damaged record at byte {at}")) && err.contains("resuming at the next chunk"),
        "{err}"
    );
}

#[test]
fn files_that_are_not_logs_are_refused() {
    let d = tempdir();
    std::fs::write(d.path().join("text.mcap"), "hello, this is not MCAP").unwrap();
    std::fs::write(d.path().join("empty.mcap"), "").unwrap();
    for f in ["text.mcap", "empty.mcap"] {
        let o = run_in(d.path(), &["map", f]);
        assert_eq!(o.status.code(), Some(1), "{}", said(&o));
        assert!(String::from_utf8_lossy(&o.stderr).contains("not an MCAP file"), "{}", said(&o));
    }
    let o = run_in(d.path(), &["map", "missing.mcap"]);
    assert_eq!(o.status.code(), Some(1), "{}", said(&o));
    assert!(String::from_utf8_lossy(&o.stderr).contains("missing.mcap"), "{}", said(&o));
    let o = run_in(d.path(), &["map", "x.mcap", "--plane", "ab"]);
    assert_eq!(o.status.code(), Some(2), "{}", said(&o));
}

/// Writes a small JSON log with the mcap crate: a wrench and a pose channel whose messages the
/// caller makes (`bad` picks which wrench messages to spoil and how).
fn write_log(path: &Path, wrench_encoding: &str, bad: impl Fn(usize) -> Option<String>) {
    let mut w = mcap::Writer::new(std::io::BufWriter::new(std::fs::File::create(path).unwrap())).unwrap();
    let ws = w.add_schema("haptimap.WrenchStamped", "jsonschema", b"{}").unwrap();
    let ps = w.add_schema("foxglove.PoseInFrame", "jsonschema", b"{}").unwrap();
    let wc = w.add_channel(ws, "/ft_sensor/wrench", wrench_encoding, &BTreeMap::new()).unwrap();
    let pc = w.add_channel(ps, "/tool/pose", "json", &BTreeMap::new()).unwrap();
    for k in 0..2000usize {
        let t = k as u64 * 4_000_000;
        let x = k as f64 * 8e-5;
        let time = format!(r#"{{"sec": {}, "nsec": {}}}"#, t / 1_000_000_000, t % 1_000_000_000);
        let pose = format!(
            r#"{{"timestamp": {time}, "frame_id": "world", "pose": {{"position": {{"x": {x}, "y": 0.0, "z": 0.12}}, "orientation": {{"x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0}}}}}}"#
        );
        let wrench = bad(k).unwrap_or_else(|| {
            format!(r#"{{"timestamp": {time}, "frame_id": "ft_sensor", "force": {{"x": -0.1, "y": 0.0, "z": 10.0}}, "torque": {{"x": 0.0, "y": 0.01, "z": 0.0}}}}"#)
        });
        let h =
            |c, s| mcap::records::MessageHeader { channel_id: c, sequence: s, log_time: t, publish_time: t };
        w.write_to_known_channel(&h(pc, k as u32), pose.as_bytes()).unwrap();
        w.write_to_known_channel(&h(wc, k as u32), wrench.as_bytes()).unwrap();
    }
    w.finish().unwrap();
}

#[test]
fn undecodable_messages_and_time_going_backwards_are_counted() {
    let d = tempdir();
    let log = d.path().join("spoiled.mcap");
    write_log(&log, "json", |k| {
        match k % 100 {
        10 => Some("{ this is not json".into()),
        20 => Some(r#"{"timestamp": {"sec": 0, "nsec": 0}, "frame_id": "ft_sensor", "force": {"x": null, "y": 0, "z": 10}, "torque": {"x": 0, "y": 0, "z": 0}}"#.into()),
        30 => Some(r#"{"timestamp": {"sec": 0, "nsec": 4000000}, "frame_id": "ft_sensor", "force": {"x": 0, "y": 0, "z": 10}, "torque": {"x": 0, "y": 0, "z": 0}}"#.into()),
        _ => None,
    }
    });
    let o = run_in(d.path(), &["map", "spoiled.mcap", "--out", "out"]);
    assert_eq!(o.status.code(), Some(3), "{}", said(&o));
    let err = String::from_utf8_lossy(&o.stderr);
    // 20 per 2000 don't decode (garbage and null), 20 go back to t = 4 ms (the first one, at
    // k = 30, is not backwards only if ... it is: t = 120 ms before).
    assert!(err.contains("40 messages did not decode"), "{err}");
    assert!(err.contains("20 messages went back in time"), "{err}");
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(out.contains("1940 samples"), "{out}");
}

#[test]
fn an_unknown_encoding_or_a_missing_topic_lists_what_the_log_has() {
    let d = tempdir();
    write_log(&d.path().join("proto.mcap"), "protobuf", |_| None);
    let o = run_in(d.path(), &["map", "proto.mcap"]);
    assert_eq!(o.status.code(), Some(1), "{}", said(&o));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("no wrench topic")
            && err.contains("/ft_sensor/wrench (haptimap.WrenchStamped, protobuf)"),
        "{err}"
    );
    assert!(err.contains("/tool/pose (foxglove.PoseInFrame, json)"), "{err}");
    write_log(&d.path().join("ok.mcap"), "json", |_| None);
    let o = run_in(d.path(), &["map", "ok.mcap", "--wrench-topic", "/nope"]);
    assert_eq!(o.status.code(), Some(1), "{}", said(&o));
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("no wrench topic `/nope`: the log has /ft_sensor/wrench"),
        "{}",
        said(&o)
    );
    let o = run_in(d.path(), &["map", "ok.mcap", "--out", "ok", "--metrics-json", "m.json"]);
    assert_eq!(o.status.code(), Some(1), "no truth for --metrics-json: {}", said(&o));
    assert!(String::from_utf8_lossy(&o.stderr).contains("needs a ground truth"), "{}", said(&o));
}

/// Ctrl-C during a run: it stops as `interrupted`, and the log is closed properly.
#[cfg(unix)]
#[test]
fn an_interrupted_run_closes_its_log() {
    let d = tempdir();
    let mut child = crate::harness::haptimap()
        .current_dir(d.path())
        .args([
            "explore",
            "--scene",
            "box",
            "--speed",
            "0.0005",
            "--max-time",
            "3000",
            "-q",
            "--out",
            "run",
            "--metrics-json",
            "m.json",
        ])
        .spawn()
        .unwrap();
    std::thread::sleep(std::time::Duration::from_millis(700));
    let pid = child.id().to_string();
    assert!(Command::new("kill").args(["-INT", &pid]).status().unwrap().success());
    let status = child.wait().unwrap();
    assert_eq!(status.code(), Some(4), "an interrupted run did not complete");
    let m = read_json(&d.path().join("m.json"));
    assert_eq!(m["abort_reason"], "interrupted", "{m}");
    let log = d.path().join("run/box-m1.mcap");
    checklog(&log);
    let o = run_in(d.path(), &["inspect", log.to_str().unwrap()]);
    assert!(o.status.success(), "{}", said(&o));
    assert!(String::from_utf8_lossy(&o.stdout).contains("abort_reason: interrupted"), "{}", said(&o));
    // The abort is the log's last line, an error.
    let script = r#"
import sys, json
from mcap.reader import make_reader
last = [json.loads(m.data) for _, _, m in make_reader(open(sys.argv[1], "rb")).iter_messages(topics=["/log"])][-1]
print(last["level"], last["message"])
"#;
    let o = crate::harness::python().args(["-c", script]).arg(&log).output().unwrap();
    let last = String::from_utf8_lossy(&o.stdout);
    assert!(last.starts_with("4 aborted after") && last.trim_end().ends_with("interrupted"), "{last}");
}

/// `explore --log-format ros2` writes a rosbag2 folder that rosbags and mcap_ros2 read (the
/// topics, types and counts of metadata.yaml; the wrench, TF, path and corner markers decoded),
/// that `map` maps back to the online map, byte for byte apart from `source`; and the same run
/// writes the same bytes.
#[test]
fn a_ros2_bag_out_reads_in_ros2_tools_and_maps_back() {
    let d = tempdir();
    let (_, online) = explore(d.path(), "triangle", "m2", &["--log-format", "ros2", "--noise", "realistic"]);
    let bag = d.path().join("run/triangle-m2");
    assert!(bag.join("metadata.yaml").is_file() && bag.join("triangle-m2_0.mcap").is_file());
    let map = ContourMap::load(&online).unwrap();
    let script = r#"
import sys, json
from pathlib import Path
from rosbags.highlevel import AnyReader
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory
out = {"counts": {}, "types": {}}
with AnyReader([Path(sys.argv[1])]) as r:
    for c in r.connections:
        out["types"][c.topic] = c.msgtype
    for c, t, raw in r.messages():
        out["counts"][c.topic] = out["counts"].get(c.topic, 0) + 1
        m = r.deserialize(raw, c.msgtype)
        if c.topic == "/tf":
            tf = m.transforms[0]
            assert (tf.header.frame_id, tf.child_frame_id) == ("world", "ft_sensor")
        elif c.topic == "/ft_sensor/wrench":
            assert m.header.frame_id == "ft_sensor"
            assert m.header.stamp.sec >= 1767225600
        elif c.topic == "/map/path":
            out["path"] = len(m.poses)
        elif c.topic == "/map/corners":
            out["labels"] = [k.text for k in m.markers if k.ns == "labels"]
            out["spheres"] = sum(1 for k in m.markers if k.type == 2)
# The other reader agrees, message for message.
n = 0
with open(sys.argv[1] + "/triangle-m2_0.mcap", "rb") as f:
    for schema, channel, message, decoded in make_reader(f, decoder_factories=[DecoderFactory()]).iter_decoded_messages():
        n += 1
out["mcap_ros2"] = n
print(json.dumps(out))
"#;
    let o = crate::harness::python().args(["-c", script]).arg(&bag).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["types"]["/ft_sensor/wrench"], "geometry_msgs/msg/WrenchStamped");
    assert_eq!(v["types"]["/tf"], "tf2_msgs/msg/TFMessage");
    assert_eq!(v["types"]["/map/path"], "nav_msgs/msg/Path");
    assert_eq!(v["types"]["/map/corners"], "visualization_msgs/msg/MarkerArray");
    let total: u64 = v["counts"].as_object().unwrap().values().map(|c| c.as_u64().unwrap()).sum();
    assert_eq!(v["mcap_ros2"].as_u64(), Some(total));
    assert!(v["counts"]["/ft_sensor/wrench"].as_u64().unwrap() > 5000, "{v}");
    assert!(v["path"].as_u64().unwrap() > 100, "{v}");
    let want: Vec<String> =
        map.discontinuities.iter().map(|d| format!("{} {:.1}°", d.kind.as_str(), d.turn_deg.abs())).collect();
    assert_eq!(v["labels"], serde_json::json!(want));
    assert_eq!(v["spheres"].as_u64(), Some(want.len() as u64));
    // metadata.yaml agrees with what the readers count.
    let yaml = std::fs::read_to_string(bag.join("metadata.yaml")).unwrap();
    assert!(yaml.contains(&format!("message_count: {total}")), "{yaml}");
    assert!(yaml.contains("'haptimap.tool'"), "{yaml}");
    // map reads the folder back into the same map.
    let o = run_in(d.path(), &["map", bag.to_str().unwrap(), "--out", "offline", "-q"]);
    assert!(o.status.success(), "{}", said(&o));
    assert_eq!(without_source(&online), without_source(&d.path().join("offline/triangle-m2.json")));
    // The same run, the same bytes.
    let first = std::fs::read(bag.join("triangle-m2_0.mcap")).unwrap();
    let o = run_in(
        d.path(),
        &[
            "explore",
            "--scene",
            "triangle",
            "--method",
            "m2",
            "-q",
            "--out",
            "again",
            "--log-format",
            "ros2",
            "--noise",
            "realistic",
        ],
    );
    assert!(o.status.success(), "{}", said(&o));
    assert_eq!(first, std::fs::read(d.path().join("again/triangle-m2/triangle-m2_0.mcap")).unwrap());
    assert_eq!(yaml, std::fs::read_to_string(d.path().join("again/triangle-m2/metadata.yaml")).unwrap());
}
