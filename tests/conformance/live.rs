//! `live` over DDS, in real time, inside network namespaces the tests make (DDS traffic never
//! leaves them): against `sim-robot` (stool with M1, triangle with M2, box with M3, the stool
//! once with `--command pose`), and against a robot served by an independent DDS implementation
//! with an independent physics (`tools/ros2_peer.py`: Eclipse Cyclone DDS's Python binding, a
//! point mass behind a force controller over a table with a box), at 250 Hz and 1 kHz, with
//! faults injected: the sensor stops, NaN bursts, the arm's brakes hold it while the sensor goes
//! on. Real time: judged by accuracy, not bytes.

use crate::checkers::tool;
use crate::harness::{read_json, said, tempdir};
use std::path::Path;
use std::process::Output;

/// One real-time test at a time, and nothing else beside it: each runs its own robots in
/// parallel already, and real time on two cores wants the headroom (the other tests run their
/// Python checkers flat out). The other tests share the lock among themselves.
static REAL_TIME: std::sync::RwLock<()> = std::sync::RwLock::new(());

/// Holds the machine for the real-time test that calls it.
pub fn real_time() -> std::sync::RwLockWriteGuard<'static, ()> {
    REAL_TIME.write().unwrap_or_else(|e| e.into_inner())
}

/// Keeps a test that is not real time off the machine while a real-time one runs.
pub fn not_real_time() -> std::sync::RwLockReadGuard<'static, ()> {
    REAL_TIME.read().unwrap_or_else(|e| e.into_inner())
}

fn in_netns(dir: &Path, script: &str) -> Output {
    crate::netns::in_netns(dir, script, &[])
}

/// A map file's corners: (kind, x, z, turn).
fn corners(map: &Path) -> Vec<(String, f64, f64, f64)> {
    read_json(map)["discontinuities"]
        .as_array()
        .unwrap()
        .iter()
        .map(|d| {
            let p = &d["position"];
            (
                d["kind"].as_str().unwrap().to_string(),
                p[0].as_f64().unwrap(),
                p[1].as_f64().unwrap(),
                d["turn_deg"].as_f64().unwrap(),
            )
        })
        .collect()
}

/// Every corner of `got` within 1 mm and 1.5° of the one of `want` at its place, of its kind; no
/// other corner.
fn same_corners(name: &str, got: &[(String, f64, f64, f64)], want: &[(String, f64, f64, f64)]) {
    assert_eq!(got.len(), want.len(), "{name}: {got:?} against {want:?}");
    for (g, w) in got.iter().zip(want) {
        let d = (g.1 - w.1).hypot(g.2 - w.2);
        assert!(
            g.0 == w.0 && d <= 1e-3 && (g.3 - w.3).abs() <= 1.5,
            "{name}: {g:?} against {w:?} ({:.2} mm)",
            d * 1e3
        );
    }
}

/// The true corners of a built-in scene, as the map names them.
fn scene_corners(scene: &str) -> Vec<(String, f64, f64, f64)> {
    let s = haptimap::scene::builtin::by_name(scene).unwrap();
    s.corners()
        .iter()
        .map(|c| (c.kind.as_str().to_string(), c.position.x, c.position.y, c.turn.abs().to_degrees()))
        .collect()
}

/// One run of `live` against `sim-robot` in a namespace of its own: `serve` the served robot's
/// flags, `live` the live run's; returns the command's output and the run's folder.
fn against_sim_robot(dir: &Path, name: &str, serve: &str, live: &str) -> Output {
    let script = format!(
        "\"$HAPTIMAP\" sim-robot -q {serve} --duration 120 & S=$!; sleep 0.5; \
         \"$HAPTIMAP\" live -q {live} --out {name}; E=$?; kill $S; wait $S; exit $E"
    );
    in_netns(dir, &script)
}

#[test]
fn live_maps_the_paper_objects_against_sim_robot_over_dds() {
    let _turn = real_time();
    let dir = tempdir();
    let d = dir.path();
    let runs = [
        ("stool-m1", "--scene stool", "--method m1 --length 0.44"),
        ("triangle-m2", "--scene triangle", "--method m2 --goal-x 0.37"),
        ("box-m3", "--scene box", "--method m3 --length 0.54"),
        ("stool-m1-pose", "--scene stool --command pose", "--method m1 --length 0.44 --command pose"),
    ];
    let outputs: Vec<Output> = std::thread::scope(|s| {
        let handles: Vec<_> = runs
            .iter()
            .map(|(name, serve, live)| s.spawn(move || against_sim_robot(d, name, serve, live)))
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    for ((name, _, live), o) in runs.iter().zip(&outputs) {
        assert!(o.status.success(), "{name}: {}", said(o));
        let method = if live.contains("m1") {
            "m1"
        } else if live.contains("m2") {
            "m2"
        } else {
            "m3"
        };
        let map = d.join(name).join(format!("live-{method}.json"));
        let scene = name.split('-').next().unwrap();
        if scene == "box" {
            // The cardboard box gives about 3.3 mm under 10 N: explore's map of it is the
            // reference (the material's bound, not the controller's).
            let e = crate::harness::run_in(
                d,
                &["explore", "--scene", "box", "--method", "m3", "-q", "--no-log", "--out", "ex"],
            );
            assert!(e.status.success(), "{}", said(&e));
            same_corners(name, &corners(&map), &corners(&d.join("ex/box-m3.json")));
        } else {
            same_corners(name, &corners(&map), &scene_corners(scene));
        }
        // The log maps offline to the live map.
        let log = d.join(name).join(format!("live-{method}.mcap"));
        let m = crate::harness::run_in(
            d,
            &["map", log.to_str().unwrap(), "-q", "--out", &format!("{name}-offline")],
        );
        assert!(m.status.success(), "{name}: {}", said(&m));
        let offline = d.join(format!("{name}-offline")).join(format!("live-{method}.json"));
        assert_eq!(corners(&offline), corners(&map), "{name}: the log's map");
        crate::checkers::checklog(&log);
    }
}

/// One run of `live` against the Cyclone DDS peer in a namespace of its own.
fn against_peer(dir: &Path, name: &str, peer: &str, live: &str) -> Output {
    let script = format!(
        "\"$PYTHON\" {} {peer} --report {name}.report.json & P=$!; sleep 1; \
         \"$HAPTIMAP\" live -q --length 0.33 --speed 0.04 {live} --out {name}; E=$?; wait $P; exit $E",
        tool("ros2_peer.py").display()
    );
    in_netns(dir, &script)
}

/// The peer's box: concave and convex 90° corners at x = 0.10 and 0.25 m, 0.05 m high.
fn peer_corners(report: &serde_json::Value) -> Vec<(String, f64, f64, f64)> {
    report["corners"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| {
            (
                c[0].as_str().unwrap().into(),
                c[1].as_f64().unwrap(),
                c[2].as_f64().unwrap(),
                c[3].as_f64().unwrap(),
            )
        })
        .collect()
}

#[test]
fn live_explores_a_robot_of_an_independent_dds_and_physics_and_stops_on_its_faults() {
    let _turn = real_time();
    let dir = tempdir();
    let d = dir.path();
    // name, the peer's flags, live's flags, the exit code, what the reason says.
    let runs: [(&str, &str, &str, i32, &str); 6] = [
        ("m1-250", "--rate 250 --seconds 25", "--method m1 --rate 250", 0, ""),
        ("m2-1000", "--rate 1000 --seconds 25", "--method m2 --rate 1000", 0, ""),
        ("m3-250", "--rate 250 --seconds 25", "--method m3 --rate 250", 0, ""),
        ("nan", "--rate 250 --seconds 25 --fault nan", "--method m2", 0, ""),
        (
            "sensor-stop",
            "--rate 250 --seconds 25 --fault sensor-stop",
            "--method m2",
            4,
            "no wrench message for 0.5",
        ),
        ("brakes", "--rate 250 --seconds 25 --fault brakes", "--method m2", 4, "the arm does not follow"),
    ];
    // Three at a time: the peer is Python, and real time on two cores wants headroom.
    let mut outputs: Vec<Output> = Vec::new();
    for batch in runs.chunks(3) {
        outputs.extend(std::thread::scope(|s| {
            let handles: Vec<_> = batch
                .iter()
                .map(|(name, peer, live, _, _)| s.spawn(move || against_peer(d, name, peer, live)))
                .collect();
            handles.into_iter().map(|h| h.join().unwrap()).collect::<Vec<_>>()
        }));
    }
    for ((name, _, live, code, reason), o) in runs.iter().zip(&outputs) {
        assert_eq!(o.status.code(), Some(*code), "{name}: {}", said(o));
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains(reason), "{name}: {err}");
        let report = read_json(&d.join(format!("{name}.report.json")));
        // What the peer read: haptimap's targets, by ROS 2's type name, in the fixed frame, finite.
        assert!(report["targets"].as_u64().unwrap() > 500, "{name}: {report}");
        assert_eq!(report["target_frames"], serde_json::json!(["world"]), "{name}");
        assert_eq!(report["non_finite_targets"], 0, "{name}");
        assert!(report["max_target_force"].as_f64().unwrap() < 60.0, "{name}: {report}");
        let method = live.split_whitespace().nth(1).unwrap();
        let map = d.join(name).join(format!("live-{method}.json"));
        let log = d.join(name).join(format!("live-{method}.mcap"));
        if *code == 0 {
            same_corners(name, &corners(&map), &peer_corners(&report));
        } else {
            // An abort leaves a valid map and log: the part explored, closed properly.
            assert!(!corners(&map).is_empty(), "{name}: the part explored is mapped");
        }
        crate::checkers::checklog(&log);
    }
}

#[test]
fn live_without_a_robot_names_what_is_missing() {
    let _turn = real_time();
    let dir = tempdir();
    let o = in_netns(dir.path(), "\"$HAPTIMAP\" live --length 0.3 --wait 1 -q");
    assert_eq!(o.status.code(), Some(1), "{}", said(&o));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("no wrenches on `/ft_sensor_wrench` (0 came)"), "{err}");
    assert!(err.contains("the graph has"), "{err}");
}

#[test]
fn dry_run_reports_the_streams_and_commands_nothing() {
    let _turn = real_time();
    let dir = tempdir();
    let script = "\"$HAPTIMAP\" sim-robot -q --duration 10 & S=$!; sleep 0.5; \
                  \"$HAPTIMAP\" live --dry-run --length 0.3 -q; E=$?; kill $S; wait $S; exit $E";
    let o = in_netns(dir.path(), script);
    assert!(o.status.success(), "{}", said(&o));
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(out.contains("wrench: /ft_sensor_wrench at 2"), "{out}");
    assert!(out.contains("pose: TF world → base_link → tool0 → ft_sensor"), "{out}");
    assert!(out.contains("nothing was commanded"), "{out}");
}

#[test]
fn ctrl_c_retracts_closes_the_log_and_exits_4() {
    let _turn = real_time();
    let dir = tempdir();
    let script = "\"$HAPTIMAP\" sim-robot -q --duration 30 & S=$!; sleep 0.5; \
                  \"$HAPTIMAP\" live -q --length 0.44 --out run & L=$!; sleep 9; kill -INT $L; \
                  wait $L; E=$?; kill $S; wait $S; exit $E";
    let o = in_netns(dir.path(), script);
    assert_eq!(o.status.code(), Some(4), "{}", said(&o));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("interrupted"), "{err}");
    // The part explored is mapped, and the log is whole: the official reader takes it.
    assert!(!corners(&dir.path().join("run/live-m1.json")).is_empty());
    crate::checkers::checklog(&dir.path().join("run/live-m1.mcap"));
}
