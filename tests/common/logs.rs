//! Logs and what a reader finds in them, shared by both suites: the runs that write them (an
//! interrupted run, a ROS 2 bag out, a scan) and the checks of what a reader extracted — the
//! default suite reads the logs with the `mcap` crate, the conformance suite with the official
//! Python reader, and both hand their findings to the same checks.

use crate::harness::{explore, haptimap, read_json, said};
use haptimap::config::RunSettings;
use haptimap::control::Method;
use haptimap::map::ContourMap;
use haptimap::robot::ToolShape;
use haptimap::scan::{self, ScanConfig, ScanMonitor, SweepRun};
use haptimap::sim::NoisePreset;
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::atomic::{AtomicUsize, Ordering};

/// What a seek shows (`log.rs`, `logs_replay_well_after_a_seek`), from `view`, what a reader
/// found in the stool-m1 log of `map`: `{"full": [[log time, message]…]}` for each `/map/full`
/// message, `{"lines": [[log time, level, text]…]}` for each `/log` message, and `{"topics":
/// […]}`, the topics of the summary's channels, sorted. Each `/map/full` message holds the
/// objects, the contour so far and the corners with their labels (the last one the map's
/// corners); `/log` says the start, each corner found and the end; and the Foxglove layout
/// shipped with the logs names topics and fields the log has.
pub fn check_replay(v: &Value, map: &ContourMap) {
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

/// A run stopped by Ctrl-C in `dir`: the box at 0.5 mm/s, interrupted after 0.7 s. It stops as
/// `interrupted` (exit 4, `abort_reason` in its metrics); returns its log.
pub fn interrupted_run(dir: &Path) -> PathBuf {
    let mut child = haptimap()
        .current_dir(dir)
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
    let m = read_json(&dir.join("m.json"));
    assert_eq!(m["abort_reason"], "interrupted", "{m}");
    dir.join("run/box-m1.mcap")
}

/// The last `/log` line of an interrupted run (its level and text) is the abort, an error.
pub fn check_abort_is_the_last_line(level: u64, text: &str) {
    assert!(
        level == 4 && text.starts_with("aborted after") && text.trim_end().ends_with("interrupted"),
        "{level} {text}"
    );
}

/// `explore --log-format ros2` of the triangle with Method 2 and realistic noise in `dir`: the
/// bag folder (`run/triangle-m2`) and the online map.
pub fn ros2_run(dir: &Path) -> (PathBuf, PathBuf) {
    let (_, online) = explore(dir, "triangle", "m2", &["--log-format", "ros2", "--noise", "realistic"]);
    let bag = dir.join("run/triangle-m2");
    assert!(bag.join("metadata.yaml").is_file() && bag.join("triangle-m2_0.mcap").is_file());
    (bag, online)
}

/// `scan` of stool3d (spacing 0.04, Method 2, realistic noise) into `out`; returns its log.
pub fn scan_stool3d(out: &Path) -> PathBuf {
    let o = haptimap()
        .args([
            "scan",
            "--scene",
            "stool3d",
            "--spacing",
            "0.04",
            "--method",
            "m2",
            "--noise",
            "realistic",
            "-q",
        ])
        .arg("--out")
        .arg(out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", said(&o));
    out.join("stool3d-m2.mcap")
}

/// The scan layout shipped with the logs names topics the log has, and fields of them: checked
/// on `last`, what a reader found as the last message of each topic (`{topic: message}`).
pub fn check_scan_layout(last: &Value) {
    check_layout("haptimap-scan.foxglove-layout.json", last);
}

/// The layout `logs/<file>` names topics of `last` (`{topic: its last message}`), and fields of
/// them.
pub fn check_layout(file: &str, last: &Value) {
    let layout = read_json(&Path::new(env!("CARGO_MANIFEST_DIR")).join("logs").join(file));
    let mut named = 0;
    for panel in layout["configById"].as_object().unwrap().values() {
        for t in panel["topics"].as_object().into_iter().flat_map(|t| t.keys()) {
            assert!(last.get(t).is_some(), "{file} names {t}, which the log does not have");
            named += 1;
        }
        for p in panel["paths"].as_array().into_iter().flatten() {
            let path = p["value"].as_str().unwrap();
            let (topic, field) = path.split_once('.').unwrap();
            let mut v = &last[topic];
            for k in field.split('.') {
                v = &v[k];
            }
            assert!(v.is_number(), "{file} plots {path}, which the log does not have");
            named += 1;
        }
        if let Some(t) = panel["topicToRender"].as_str() {
            assert!(last.get(t).is_some(), "{file} names {t}");
            named += 1;
        }
    }
    assert!(named >= 8, "{named}");
}

/// The last message of each topic of the MCAP log `log`, as `{topic: message}`.
pub fn last_messages(log: &Path) -> serde_json::Map<String, Value> {
    let bytes = std::fs::read(log).unwrap();
    let mut last = serde_json::Map::new();
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.unwrap();
        last.insert(m.channel.topic.clone(), serde_json::from_slice(&m.data).unwrap());
    }
    last
}

/// Stops the scan once `after` sweeps are done.
pub struct StopAfter {
    pub after: usize,
    pub done: AtomicUsize,
}

impl ScanMonitor for StopAfter {
    fn sweep_done(&self, _k: usize, _run: &SweepRun) {
        self.done.fetch_add(1, Ordering::SeqCst);
    }
    fn should_stop(&self) -> bool {
        self.done.load(Ordering::SeqCst) >= self.after
    }
}

/// A scan of stool3d (Method 1, no noise, spacing 0.02) stopped after its second sweep, as a
/// stop request (Ctrl-C) stops it, its log kept; and its configuration.
pub fn stopped_scan() -> (ScanConfig, scan::ScanRun) {
    let settings = RunSettings { method: Method::M1, noise: NoisePreset::None, ..RunSettings::default() };
    let scene = haptimap::scene3d::resolve3d("stool3d").unwrap();
    let cfg = ScanConfig::new(scene, &settings, ToolShape::Ball, Some(0.02)).unwrap();
    let run = scan::scan(&cfg, 1, true, &StopAfter { after: 2, done: AtomicUsize::new(0) }).unwrap();
    (cfg, run)
}

/// Writes `m` (a message read from another log) to `w` as it was: its schema and channel added
/// the first time (`ids`: the other log's channel id → `w`'s), its sequence and times kept.
pub fn copy_message<W: std::io::Write + std::io::Seek>(
    w: &mut mcap::Writer<W>,
    ids: &mut std::collections::BTreeMap<u16, u16>,
    m: &mcap::Message,
) {
    let id = *ids.entry(m.channel.id).or_insert_with(|| {
        let s = m.channel.schema.as_ref().unwrap();
        let sid = w.add_schema(&s.name, &s.encoding, &s.data).unwrap();
        w.add_channel(sid, &m.channel.topic, &m.channel.message_encoding, &Default::default()).unwrap()
    });
    let h = mcap::records::MessageHeader {
        channel_id: id,
        sequence: m.sequence,
        log_time: m.log_time,
        publish_time: m.publish_time,
    };
    w.write_to_known_channel(&h, &m.data).unwrap();
}
