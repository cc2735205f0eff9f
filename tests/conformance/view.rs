//! The live view (`explore --view`) read by an independent client of the Foxglove WebSocket
//! protocol (`tools/ws_view.py`, Python `websockets`, offering the published subprotocol name
//! `foxglove.websocket.v1`), each test in a network namespace of its own (its own loopback, so
//! the default port is free): the channels advertised with their schemas, every JSON message
//! valid against its advertised schema, the last map's corners equal to the written map's; a
//! client that connects late, one that stalls, one that sends garbage; a busy port; and
//! `live --view` against `sim-robot`.

use crate::checkers::tool;
use crate::harness::{read_json, said, tempdir};
use std::path::Path;
use std::process::Output;

/// Runs `script` in a network namespace of its own (`$CLIENT` is the client).
fn in_netns(dir: &Path, script: &str) -> Output {
    crate::netns::in_netns(dir, script, &[("CLIENT", &tool("ws_view.py"))])
}

/// The written map's corners as the client reports them: [kind, x, z].
fn map_corners(map: &Path) -> serde_json::Value {
    let m = read_json(map);
    let c: Vec<serde_json::Value> = m["discontinuities"]
        .as_array()
        .unwrap()
        .iter()
        .map(|d| serde_json::json!([d["kind"], d["position"][0], d["position"][1]]))
        .collect();
    serde_json::Value::Array(c)
}

/// The channels a run's view advertises, with their schemas.
const CHANNELS: [(&str, &str); 7] = [
    ("/ft_sensor/wrench", "haptimap.WrenchStamped"),
    ("/tool/pose", "foxglove.PoseInFrame"),
    ("/tf", "foxglove.FrameTransform"),
    ("/controller/state", "haptimap.ControllerState"),
    ("/map/scene", "foxglove.SceneUpdate"),
    ("/map/full", "foxglove.SceneUpdate"),
    ("/log", "foxglove.Log"),
];

#[test]
fn explore_view_serves_the_logs_channels_valid_and_its_map() {
    let _turn = crate::live::real_time();
    let dir = tempdir();
    let d = dir.path();
    let script = "\"$HAPTIMAP\" explore --scene stool --method m2 --view --realtime 6 --out run -q & E=$!; \
                  \"$PYTHON\" \"$CLIENT\" ws://127.0.0.1:8765 --report read.json & \
                  \"$PYTHON\" \"$CLIENT\" ws://127.0.0.1:8765 --mode late --delay 3 --report late.json & \
                  \"$PYTHON\" \"$CLIENT\" ws://127.0.0.1:8765 --mode stall --seconds 20 --report stall.json & \
                  \"$PYTHON\" \"$CLIENT\" ws://127.0.0.1:8765 --mode garbage --delay 1 --report garbage.json & \
                  \"$PYTHON\" \"$CLIENT\" ws://127.0.0.1:8765 --mode leave --seconds 2 --report leave.json & \
                  wait $E; R=$?; wait; exit $R";
    let o = in_netns(d, script);
    assert!(o.status.success(), "{}", said(&o));
    let written = map_corners(&d.join("run/stool-m2.json"));
    assert_eq!(written.as_array().unwrap().len(), 4);
    for name in ["read", "late"] {
        let r = read_json(&d.join(format!("{name}.json")));
        assert_eq!(r["server_info_first"], true, "{name}: {r}");
        for (topic, schema) in CHANNELS {
            assert_eq!(r["channels"][topic]["schemaName"], schema, "{name}: {topic}");
            assert_eq!(r["channels"][topic]["encoding"], "json", "{name}: {topic}");
            assert!(r["counts"][topic].as_u64().unwrap_or(0) > 0, "{name}: nothing on {topic}: {r}");
        }
        assert_eq!(r["invalid"], serde_json::json!([]), "{name}: messages against their schemas");
        assert!(r["official_checked"].as_u64().unwrap() > 100, "{name}: foxglove messages checked: {r}");
        assert_eq!(r["last_corners"], written, "{name}: the last map is the written one");
        assert_eq!(r["closed"], "by the server", "{name}");
    }
    // The wrench is drawn at the contact and at the sensor, its size and scale in the labels.
    let read = read_json(&d.join("read.json"));
    let labels: Vec<&str> =
        read["arrow_labels"].as_array().unwrap().iter().filter_map(|l| l.as_str()).collect();
    for what in ["contact force", "sensor force"] {
        assert!(
            labels.iter().any(|l| l.starts_with(what) && l.ends_with(" N (100 N/m)")),
            "{what}: {labels:?}"
        );
    }
    // A client that left in the middle of the run stopped nothing (the run exited 0, above).
    assert_eq!(read_json(&d.join("leave.json"))["closed"], "by us");
    // The late client got the map so far at once: its first message came as it subscribed.
    let late = read_json(&d.join("late.json"));
    assert!(late["first_message_s"].as_f64().unwrap() < 0.5, "{late}");
    // The stalled client held up nothing: the run finished in its paced time while the client
    // slept, and what it read afterwards is valid.
    let stall = read_json(&d.join("stall.json"));
    assert_eq!(stall["invalid"], serde_json::json!([]), "{stall}");
    // The run with its view gives the map a run without one gives.
    let plain =
        crate::harness::run_in(d, &["explore", "--scene", "stool", "--method", "m2", "--out", "plain", "-q"]);
    assert!(plain.status.success(), "{}", said(&plain));
    assert_eq!(
        std::fs::read(d.join("plain/stool-m2.json")).unwrap(),
        std::fs::read(d.join("run/stool-m2.json")).unwrap()
    );
}

#[test]
fn a_busy_view_port_is_a_usage_error_naming_it() {
    let _turn = crate::live::not_real_time();
    let dir = tempdir();
    let script = "\"$PYTHON\" -c 'import socket,time; s=socket.socket(); s.bind((\"127.0.0.1\",8765)); s.listen(); time.sleep(5)' & \
                  sleep 0.5; \"$HAPTIMAP\" explore --scene stool --view --out run -q";
    let o = in_netns(dir.path(), script);
    assert_eq!(o.status.code(), Some(2), "{}", said(&o));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("--view 127.0.0.1:8765: cannot listen there"), "{err}");
}

#[test]
fn live_view_serves_a_live_run_against_sim_robot() {
    let _turn = crate::live::real_time();
    let dir = tempdir();
    let d = dir.path();
    let script = "\"$HAPTIMAP\" sim-robot -q --duration 60 & S=$!; sleep 0.5; \
                  \"$HAPTIMAP\" live -q --length 0.44 --view --out run & L=$!; \
                  \"$PYTHON\" \"$CLIENT\" ws://127.0.0.1:8765 --report read.json; \
                  wait $L; R=$?; kill $S; wait $S; exit $R";
    let o = in_netns(d, script);
    assert!(o.status.success(), "{}", said(&o));
    let r = read_json(&d.join("read.json"));
    for (topic, schema) in CHANNELS {
        assert_eq!(r["channels"][topic]["schemaName"], schema, "{topic}");
    }
    assert_eq!(r["invalid"], serde_json::json!([]));
    assert!(r["official_checked"].as_u64().unwrap() > 100, "{r}");
    assert_eq!(
        r["last_corners"],
        map_corners(&d.join("run/live-m1.json")),
        "the last map is the written one"
    );
}

/// The SHA-256 of the log's last /scan/cloud message and its last `edges` entity, by the
/// official MCAP reader.
const LAST_OF_LOG: &str = r#"
import hashlib, json, sys
from mcap.reader import make_reader
cloud, edges = None, None
with open(sys.argv[1], "rb") as f:
    for schema, channel, message in make_reader(f).iter_messages():
        if channel.topic == "/scan/cloud":
            cloud = hashlib.sha256(message.data).hexdigest()
        if channel.topic == "/scan/scene":
            for e in json.loads(message.data)["entities"]:
                if e["id"] == "edges":
                    edges = json.dumps(e, sort_keys=True)
json.dump({"cloud": cloud, "edges": edges}, open(sys.argv[2], "w"))
"#;

#[test]
fn scan_view_serves_each_sweep_valid_and_ends_on_the_logs_cloud_and_edges() {
    let _turn = crate::live::real_time();
    let dir = tempdir();
    let d = dir.path();
    std::fs::write(d.join("last.py"), LAST_OF_LOG).unwrap();
    // stool3d: 13 sweeps, 515 s simulated; at 50x about 10 s.
    let script = "\"$HAPTIMAP\" scan --scene stool3d --jobs 2 --view --realtime 50 --out run -q & E=$!; \
                  \"$PYTHON\" \"$CLIENT\" ws://127.0.0.1:8765 --report read.json & \
                  \"$PYTHON\" \"$CLIENT\" ws://127.0.0.1:8765 --mode late --delay 4 --report late.json & \
                  \"$PYTHON\" \"$CLIENT\" ws://127.0.0.1:8765 --mode stall --seconds 8 --report stall.json & \
                  \"$PYTHON\" \"$CLIENT\" ws://127.0.0.1:8765 --mode leave --seconds 2 --report leave.json & \
                  \"$PYTHON\" \"$CLIENT\" ws://127.0.0.1:8765 --mode garbage --delay 1 --report garbage.json & \
                  wait $E; R=$?; wait; \"$PYTHON\" last.py run/stool3d-m1.mcap last.json; exit $R";
    let o = in_netns(d, script);
    assert!(o.status.success(), "{}", said(&o));
    let last = read_json(&d.join("last.json"));
    assert!(last["cloud"].is_string() && last["edges"].is_string(), "{last}");
    let channels = [
        ("/ft_sensor/wrench", "haptimap.WrenchStamped"),
        ("/tool/pose", "foxglove.PoseInFrame"),
        ("/tf", "foxglove.FrameTransform"),
        ("/scan/scene", "foxglove.SceneUpdate"),
        ("/scan/cloud", "foxglove.PointCloud"),
        ("/log", "foxglove.Log"),
    ];
    for name in ["read", "late"] {
        let r = read_json(&d.join(format!("{name}.json")));
        assert_eq!(r["server_info_first"], true, "{name}");
        for (topic, schema) in channels {
            assert_eq!(r["channels"][topic]["schemaName"], schema, "{name}: {topic}");
            assert!(r["counts"][topic].as_u64().unwrap_or(0) > 0, "{name}: nothing on {topic}: {r}");
        }
        assert_eq!(r["invalid"], serde_json::json!([]), "{name}");
        assert!(r["official_checked"].as_u64().unwrap() > 1000, "{name}: {r}");
        assert_eq!(r["last_cloud_sha256"], last["cloud"], "{name}: the last cloud is the log's");
        assert_eq!(r["last_edges"], last["edges"], "{name}: the last edges are the log's");
        assert_eq!(r["closed"], "by the server", "{name}");
    }
    // The late client got the scene so far at once: the objects and the sweeps' tracks.
    let late = read_json(&d.join("late.json"));
    assert!(late["first_message_s"].as_f64().unwrap() < 0.5, "{late}");
    // The scan streamed to its end: the read client's last line is the scan's last line (a
    // client slower than the stream has its oldest messages dropped, so it may miss earlier
    // lines).
    let read = read_json(&d.join("read.json"));
    assert_eq!(read["last_log"], "scan completed: 13/13 sweeps reached their goal, 4 edges", "{read}");
    let stall = read_json(&d.join("stall.json"));
    assert_eq!(stall["invalid"], serde_json::json!([]), "{stall}");
    assert_eq!(read_json(&d.join("leave.json"))["closed"], "by us");
    // The view changes nothing of the scan's outputs.
    let plain =
        crate::harness::run_in(d, &["scan", "--scene", "stool3d", "--jobs", "2", "--out", "plain", "-q"]);
    assert!(plain.status.success(), "{}", said(&plain));
    for f in ["stool3d-m1.map3d.json", "stool3d-m1.mcap"] {
        assert_eq!(
            std::fs::read(d.join("plain").join(f)).unwrap(),
            std::fs::read(d.join("run").join(f)).unwrap(),
            "{f}"
        );
    }
}
