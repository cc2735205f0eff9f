//! haptimap's own logs and bags read by independent readers: the official Python MCAP reader
//! (CRCs checked, every message against its channel's schema and the official Foxglove schemas,
//! `tools/checklog.py` and `tools/checkscanlog.py`), rosbags and mcap_ros2 — the runs made as the
//! default suite makes them (`tests/common/logs.rs`), what the readers find handed to the same
//! checks.

use crate::checkers::{checklog, checkscanlog, run_python, run_script};
use crate::harness::{explore, read_json, tempdir};
use crate::logs::{
    check_abort_is_the_last_line, check_replay, check_scan_layout, interrupted_run, ros2_run, scan_stool3d,
    stopped_scan,
};
use haptimap::map::ContourMap;

/// An explored run's log passes the official reader and schemas, and field by field, through the
/// official reader, every wrench and pose of the log is in the CSV.
#[test]
fn explore_logs_are_valid_for_the_official_reader() {
    let _turn = crate::live::not_real_time();
    let d = tempdir();
    let (log, _) = explore(d.path(), "triangle", "m2", &["--noise", "realistic"]);
    checklog(&log);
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
    let o = run_script(script, &[&log, &log.with_extension("csv")]);
    let n: usize = String::from_utf8_lossy(&o.stdout).trim().parse().unwrap();
    assert!(n > 9000, "only {n} messages checked");
}

/// What a seek shows, as the official reader finds it: the default suite's `check_replay`.
#[test]
fn logs_replay_well_after_a_seek_in_the_official_reader() {
    let _turn = crate::live::not_real_time();
    let d = tempdir();
    let (log, map) = explore(d.path(), "stool", "m1", &[]);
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
    check_replay(&run_python(script, &[&log]), &ContourMap::load(&map).unwrap());
}

/// Ctrl-C during a run: the log is closed properly for the official reader, its last line the
/// abort.
#[cfg(unix)]
#[test]
fn an_interrupted_runs_log_is_valid_for_the_official_reader() {
    let _turn = crate::live::not_real_time();
    let d = tempdir();
    let log = interrupted_run(d.path());
    checklog(&log);
    let script = r#"
import sys, json
from mcap.reader import make_reader
last = [json.loads(m.data) for _, _, m in make_reader(open(sys.argv[1], "rb")).iter_messages(topics=["/log"])][-1]
print(json.dumps(last))
"#;
    let last = run_python(script, &[&log]);
    check_abort_is_the_last_line(last["level"].as_u64().unwrap(), last["message"].as_str().unwrap());
}

/// `explore --log-format ros2` writes a rosbag2 folder that rosbags and mcap_ros2 read: the
/// topics, types and counts of metadata.yaml; the wrench, TF, path and corner markers decoded.
#[test]
fn a_ros2_bag_out_reads_in_ros2_tools() {
    let _turn = crate::live::not_real_time();
    let d = tempdir();
    let (bag, online) = ros2_run(d.path());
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
    let v = run_python(script, &[&bag]);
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
}

/// A scan's log passes the official reader and schemas, and the scan layout shipped with the
/// logs names topics and fields of it, as the official reader finds them.
#[test]
fn a_scan_log_is_valid_for_the_official_reader() {
    let _turn = crate::live::not_real_time();
    let d = tempdir();
    let out = d.path().join("run");
    let log = scan_stool3d(&out);
    let sweeps = read_json(&out.join("stool3d-m2.map3d.json"))["sweeps"].as_array().unwrap().len();
    checkscanlog(&log, sweeps);
    let last = run_python(
        "import sys, json; from mcap.reader import make_reader; r = make_reader(open(sys.argv[1], 'rb')); print(json.dumps({c.topic: json.loads(m.data) for _, c, m in r.iter_messages()}))",
        &[&log],
    );
    check_scan_layout(&last);
}

/// A scan stopped after two sweeps closes its log properly for the official reader.
#[test]
fn a_stopped_scans_log_is_valid_for_the_official_reader() {
    let _turn = crate::live::not_real_time();
    let (cfg, run) = stopped_scan();
    assert_eq!(run.sweeps.len(), 2);
    let d = tempdir();
    let path = d.path().join("stopped.mcap");
    haptimap::scan::log::write(&path, &cfg, &run).unwrap().commit().unwrap();
    checkscanlog(&path, 2);
}
