//! MCAP logs: what `explore` records (read here with the `mcap` crate; the conformance suite
//! checks the same logs with the official Python MCAP reader against the official Foxglove
//! schemas), offline maps equal to the online ones, `inspect`, and every kind of bad or damaged
//! log.

use crate::harness::{explore, read_json, run_in, said, tempdir, without_source};
use crate::logs::{check_abort_is_the_last_line, check_replay, interrupted_run, ros2_run};
use haptimap::map::ContourMap;
use serde_json::Value;
use std::collections::BTreeMap;
use std::path::Path;

/// The messages of `log` on `topics`, in the file's order, read with the `mcap` crate: (topic,
/// schema name, log time, the message as JSON).
fn json_messages(log: &Path, topics: &[&str]) -> Vec<(String, String, u64, Value)> {
    let bytes = std::fs::read(log).unwrap();
    let mut out = Vec::new();
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.unwrap();
        if !topics.contains(&m.channel.topic.as_str()) {
            continue;
        }
        let schema = m.channel.schema.as_ref().map(|s| s.name.clone()).unwrap_or_default();
        let v =
            serde_json::from_slice(&m.data).unwrap_or_else(|e| panic!("{}: not JSON: {e}", m.channel.topic));
        out.push((m.channel.topic.clone(), schema, m.log_time, v));
    }
    out
}

/// The summary of `log`, read with the `mcap` crate.
fn summary(log: &Path) -> mcap::Summary {
    mcap::Summary::read(&std::fs::read(log).unwrap()).unwrap().expect("a summary")
}

/// The metadata record `name` of `log`, found through the summary's index.
fn metadata(log: &Path, name: &str) -> BTreeMap<String, String> {
    let bytes = std::fs::read(log).unwrap();
    let s = summary(log);
    let index =
        s.metadata_indexes.iter().find(|i| i.name == name).unwrap_or_else(|| panic!("no {name} metadata"));
    mcap::read::metadata(&bytes, index).unwrap().metadata
}

/// A haptimap log as the `mcap` crate reads it: the summary lists the topics the README names,
/// each with JSON messages and a JSON Schema (the Foxglove ones by their names), its statistics
/// count every message in the file, and the run's metadata is there.
fn check_log(log: &Path) {
    let bytes = std::fs::read(log).unwrap();
    let s = summary(log);
    let topics: BTreeMap<&str, _> = s.channels.values().map(|c| (c.topic.as_str(), c)).collect();
    for t in
        ["/ft_sensor/wrench", "/tool/pose", "/tf", "/controller/state", "/map/scene", "/map/full", "/log"]
    {
        assert!(topics.contains_key(t), "no {t}: {:?}", topics.keys());
    }
    for (t, c) in &topics {
        let schema = c.schema.as_ref().unwrap_or_else(|| panic!("{t}: no schema"));
        assert_eq!((c.message_encoding.as_str(), schema.encoding.as_str()), ("json", "jsonschema"), "{t}");
    }
    for (t, name) in [
        ("/tool/pose", "foxglove.PoseInFrame"),
        ("/tf", "foxglove.FrameTransform"),
        ("/map/scene", "foxglove.SceneUpdate"),
        ("/map/full", "foxglove.SceneUpdate"),
        ("/log", "foxglove.Log"),
    ] {
        assert_eq!(topics[t].schema.as_ref().unwrap().name, name, "{t}");
    }
    let n = mcap::MessageStream::new(&bytes).unwrap().inspect(|m| assert!(m.is_ok(), "{m:?}")).count() as u64;
    assert_eq!(s.stats.as_ref().expect("statistics").message_count, n);
    assert!(s.metadata_indexes.iter().any(|m| m.name == "haptimap.run"), "no haptimap.run metadata");
}

/// The log of a run is whole; field by field, every wrench and pose of it is the CSV's row of
/// its time; log time at a fixed epoch, 2026-01-01T00:00:00Z; the schemas and frames the README
/// names.
#[test]
fn explore_logs_hold_the_samples_of_the_csv() {
    let d = tempdir();
    let (log, _) = explore(d.path(), "triangle", "m2", &["--noise", "realistic"]);
    check_log(&log);
    let t0: u64 = metadata(&log, "haptimap.run")["start_time_ns"].parse().unwrap();
    assert_eq!(t0, 1_767_225_600 * 1_000_000_000);
    let csv = std::fs::read_to_string(log.with_extension("csv")).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let rows: BTreeMap<u64, BTreeMap<&str, f64>> = lines
        .map(|l| {
            // The columns compared, as numbers (`mode` is a word).
            let row: BTreeMap<&str, f64> = header
                .iter()
                .zip(l.split(','))
                .filter(|(k, _)| ["t", "x", "z", "fx", "fz", "ty"].contains(k))
                .map(|(k, v)| (*k, v.parse().unwrap()))
                .collect();
            ((row["t"] * 1e9).round() as u64, row)
        })
        .collect();
    let mut n = 0;
    for (topic, schema, log_time, m) in json_messages(&log, &["/ft_sensor/wrench", "/tool/pose"]) {
        let t = m["timestamp"]["sec"].as_u64().unwrap() * 1_000_000_000
            + m["timestamp"]["nsec"].as_u64().unwrap();
        assert_eq!(t, log_time);
        let r = &rows[&(t - t0)];
        if topic == "/ft_sensor/wrench" {
            assert!(schema == "haptimap.WrenchStamped" && m["frame_id"] == "ft_sensor", "{m}");
            assert!(m["force"]["x"] == r["fx"] && m["force"]["z"] == r["fz"], "{m} {r:?}");
            assert!(m["torque"]["y"] == r["ty"] && m["force"]["y"] == 0.0, "{m} {r:?}");
        } else {
            assert!(schema == "foxglove.PoseInFrame" && m["frame_id"] == "world", "{m}");
            let p = &m["pose"]["position"];
            assert!(p["x"] == r["x"] && p["z"] == r["z"] && p["y"] == 0.0, "{m} {r:?}");
            assert_eq!(m["pose"]["orientation"], serde_json::json!({"x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0}));
        }
        n += 1;
    }
    assert!(n > 9000, "only {n} messages checked");
}

/// What a seek shows of a stool-m1 log, read with the `mcap` crate: see [`check_replay`].
fn replay_view(log: &Path) -> Value {
    let (mut full, mut lines) = (Vec::new(), Vec::new());
    for (topic, _, t, m) in json_messages(log, &["/map/full", "/log"]) {
        if topic == "/log" {
            lines.push(serde_json::json!([t, m["level"], m["message"]]));
        } else {
            full.push(serde_json::json!([t, m]));
        }
    }
    let mut topics: Vec<String> = summary(log).channels.values().map(|c| c.topic.clone()).collect();
    topics.sort();
    serde_json::json!({"full": full, "lines": lines, "topics": topics})
}

/// A seek shows the whole picture: each `/map/full` message holds the objects, the contour so
/// far and the corners with their labels (the last one the map's corners); `/log` says the start,
/// each corner found and the end; the shipped layout names what the log has.
#[test]
fn logs_replay_well_after_a_seek() {
    let d = tempdir();
    let (log, map) = explore(d.path(), "stool", "m1", &[]);
    check_replay(&replay_view(&log), &ContourMap::load(&map).unwrap());
}

/// The live view's layout names topics and fields that a run's log or a scan's log has (one
/// layout for every view: the panels of the other kind stay empty).
#[test]
fn the_live_layout_names_what_run_and_scan_logs_have() {
    let d = tempdir();
    let (log, _) = explore(d.path(), "stool", "m1", &[]);
    let mut last = crate::logs::last_messages(&log);
    last.extend(crate::logs::last_messages(&crate::logs::scan_stool3d(&d.path().join("scan"))));
    crate::logs::check_layout("haptimap-live.foxglove-layout.json", &Value::Object(last));
}

/// The force is drawn in the scene at the contact and at the sensor, each arrow as long as the
/// force over its scale and labelled with both: on a flat stretch of the stool's table, the
/// contact arrow starts on the table (z = 0, within the cardboard's dent) and points up.
#[test]
fn the_scene_draws_the_force_at_the_contact_and_at_the_sensor() {
    let d = tempdir();
    let (log, _) = explore(d.path(), "stool", "m1", &[]);
    let bytes = std::fs::read(&log).unwrap();
    let mut checked = 0;
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.unwrap();
        if m.channel.topic != "/map/scene" {
            continue;
        }
        let v: Value = serde_json::from_slice(&m.data).unwrap();
        for e in v["entities"].as_array().unwrap().iter().filter(|e| e["id"] == "roller") {
            let (arrows, texts) = (e["arrows"].as_array().unwrap(), e["texts"].as_array().unwrap());
            if arrows.len() != 2 {
                continue;
            }
            let at = |i: usize, k: &str| arrows[i]["pose"]["position"][k].as_f64().unwrap();
            let length =
                arrows[0]["shaft_length"].as_f64().unwrap() + arrows[0]["head_length"].as_f64().unwrap();
            let size: f64 = texts[0]["text"].as_str().unwrap()["contact force ".len()..]
                .split(' ')
                .next()
                .unwrap()
                .parse()
                .unwrap();
            assert!((length * 100.0 - size).abs() < 0.051, "{length} m for {size} N");
            assert!(texts[0]["text"].as_str().unwrap().ends_with("N (100 N/m)"));
            assert!(texts[1]["text"].as_str().unwrap().starts_with("sensor force "));
            // The sensor is L = 0.1 m above the roller's axis, the contact r = 0.02 m below it.
            let x = at(0, "x");
            if (0.03..0.08).contains(&x) && (size - 10.0).abs() < 0.5 {
                assert!(at(0, "z").abs() < 0.002, "the contact arrow starts on the table: {}", at(0, "z"));
                assert!((at(1, "z") - at(0, "z") - 0.12).abs() < 0.003, "{} {}", at(1, "z"), at(0, "z"));
                let q = &arrows[0]["pose"]["orientation"];
                // +x turned to +z: a quarter turn about −y.
                assert!((q["y"].as_f64().unwrap() + 0.5f64.sqrt()).abs() < 0.02, "{q}");
                checked += 1;
            }
        }
    }
    assert!(checked >= 5, "{checked} scene updates on the flat stretch");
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
        "profile (none)",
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

/// Ctrl-C during a run: it stops as `interrupted`, and the log is closed properly: `inspect`
/// reads it whole, and its last line is the abort.
#[cfg(unix)]
#[test]
fn an_interrupted_run_closes_its_log() {
    let d = tempdir();
    let log = interrupted_run(d.path());
    check_log(&log);
    let o = run_in(d.path(), &["inspect", log.to_str().unwrap()]);
    assert!(o.status.success(), "{}", said(&o));
    let s = String::from_utf8_lossy(&o.stdout);
    assert!(s.contains("abort_reason: interrupted") && s.contains("no damage found"), "{}", said(&o));
    let (_, _, _, last) = json_messages(&log, &["/log"]).pop().expect("a /log line");
    check_abort_is_the_last_line(last["level"].as_u64().unwrap(), last["message"].as_str().unwrap());
}

/// `explore --log-format ros2` writes a rosbag2 folder whose metadata.yaml counts what the bag
/// has (read with the `mcap` crate: the topics, their ROS 2 types, their counts), that `map` maps
/// back to the online map, byte for byte apart from `source`; and the same run writes the same
/// bytes. (The conformance suite reads it with rosbags and mcap_ros2.)
#[test]
fn a_ros2_bag_out_maps_back_and_is_the_same_each_run() {
    let d = tempdir();
    let (bag, online) = ros2_run(d.path());
    let bytes = std::fs::read(bag.join("triangle-m2_0.mcap")).unwrap();
    let (mut types, mut counts) = (BTreeMap::new(), BTreeMap::<String, u64>::new());
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.unwrap();
        let schema = m.channel.schema.as_ref().expect("a schema");
        assert_eq!((schema.encoding.as_str(), m.channel.message_encoding.as_str()), ("ros2msg", "cdr"));
        types.insert(m.channel.topic.clone(), schema.name.clone());
        *counts.entry(m.channel.topic.clone()).or_default() += 1;
    }
    assert_eq!(types["/ft_sensor/wrench"], "geometry_msgs/msg/WrenchStamped");
    assert_eq!(types["/tf"], "tf2_msgs/msg/TFMessage");
    assert_eq!(types["/map/path"], "nav_msgs/msg/Path");
    assert_eq!(types["/map/corners"], "visualization_msgs/msg/MarkerArray");
    assert!(counts["/ft_sensor/wrench"] > 5000, "{counts:?}");
    let total: u64 = counts.values().sum();
    // metadata.yaml agrees with what the reader counts.
    let yaml = std::fs::read_to_string(bag.join("metadata.yaml")).unwrap();
    assert!(yaml.contains(&format!("message_count: {total}")), "{yaml}");
    for (topic, n) in &counts {
        let at = yaml.find(&format!("name: '{topic}'\n")).unwrap_or_else(|| panic!("{topic} not in {yaml}"));
        let entry = &yaml[at..];
        assert!(entry.contains(&format!("type: '{}'", types[topic])), "{topic}: {yaml}");
        let count = &entry[entry.find("message_count: ").unwrap() + 15..];
        assert_eq!(count.lines().next(), Some(n.to_string().as_str()), "{topic}: {yaml}");
    }
    assert!(yaml.contains("'haptimap.tool'"), "{yaml}");
    // map reads the folder back into the same map.
    let o = run_in(d.path(), &["map", bag.to_str().unwrap(), "--out", "offline", "-q"]);
    assert!(o.status.success(), "{}", said(&o));
    assert_eq!(without_source(&online), without_source(&d.path().join("offline/triangle-m2.json")));
    // The same run, the same bytes.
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
    assert_eq!(bytes, std::fs::read(d.path().join("again/triangle-m2/triangle-m2_0.mcap")).unwrap());
    assert_eq!(yaml, std::fs::read_to_string(d.path().join("again/triangle-m2/metadata.yaml")).unwrap());
}
