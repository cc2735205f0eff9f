//! `haptimap sweep`: the same bytes whatever the job count and however the plan is sharded
//! (wall times aside: the last column of sweep.csv, the `wall_time_s` lines of sweep.json), a
//! row equal to `explore --metrics-json` of its run, merges that refuse what does not belong
//! together, Ctrl-C, and flags and files refused with their name.

use crate::harness::{haptimap, read_json, run_in, said, tempdir};
use std::path::Path;

/// The small plan: 2 scenes × 2 methods × 2 speeds × 2 seeds, realistic noise (so that seeds
/// differ); at 0.15 m/s both methods strike the stool's first wall too hard and abort there.
const AXES: [&str; 10] = [
    "--scenes",
    "triangle,stool",
    "--methods",
    "m1,m2",
    "--speeds",
    "0.05,0.15",
    "--seeds",
    "0,1",
    "--noise",
    "realistic",
];

const OUTPUTS: [&str; 5] = ["sweep.csv", "sweep.json", "sweep.md", "sweep-speed.svg", "sweep-speed.png"];

fn sweep(dir: &Path, extra: &[&str]) {
    let args: Vec<&str> = ["sweep"].iter().chain(&AXES).chain(extra).copied().collect();
    let o = run_in(dir, &args);
    assert!(o.status.success(), "{}", said(&o));
}

/// A sweep's output with the wall times taken out: the CSV's last column, sweep.json's
/// `wall_time_s` lines (the last field of each row, so the lines around them are unchanged).
fn without_wall_time(dir: &Path, name: &str) -> Vec<u8> {
    let bytes = std::fs::read(dir.join(name)).unwrap_or_else(|e| panic!("{}/{name}: {e}", dir.display()));
    let text = String::from_utf8_lossy(&bytes);
    let kept: Vec<&str> = match name {
        "sweep.csv" => text.lines().map(|l| l.rsplit_once(',').expect("a last column").0).collect(),
        "sweep.json" => text.lines().filter(|l| !l.contains("\"wall_time_s\"")).collect(),
        _ => return bytes,
    };
    kept.join("\n").into_bytes()
}

/// Runs `args` in `dir` and checks that it exits with `code` and says `want` on stderr.
fn refused(dir: &Path, code: i32, args: &[&str], want: &str) {
    let o = run_in(dir, args);
    assert_eq!(o.status.code(), Some(code), "{args:?}: {}", said(&o));
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(e.contains(want), "{args:?}: wants {want:?}: {e}");
}

fn assert_same_outputs(a: &Path, b: &Path, what: &str) {
    for n in OUTPUTS {
        assert!(without_wall_time(a, n) == without_wall_time(b, n), "{n} differs: {what}");
    }
}

#[test]
fn sweep_is_the_same_with_one_or_two_jobs_and_in_shards() {
    let d = tempdir();
    sweep(d.path(), &["--jobs", "1", "--out", "one", "-q"]);
    sweep(d.path(), &["--jobs", "2", "--out", "two"]);
    let (one, two) = (d.path().join("one"), d.path().join("two"));
    assert_same_outputs(&one, &two, "--jobs 1 against --jobs 2");
    let s = read_json(&one.join("sweep.json"));
    check_rows_and_tables(&s, &one);
    rows_are_explores_metrics(d.path(), s["rows"].as_array().unwrap());
    shards_merge_into_the_sweep(d.path(), &one);
}

/// The sweep's rows (16, in order, wall time last), its CSV, its summary and its figure.
fn check_rows_and_tables(s: &serde_json::Value, one: &std::path::Path) {
    assert_eq!((s["format"].as_str(), s["version"].as_u64()), (Some("haptimap.sweep"), Some(1)));
    let rows = s["rows"].as_array().unwrap();
    assert_eq!(rows.len(), 16);
    assert_eq!(s["runs_total"], 16);
    assert!(s.get("shard").is_none());
    for (i, r) in rows.iter().enumerate() {
        assert_eq!(r["index"], i);
        assert_eq!(r["ran"], true, "{r}");
        let keys: Vec<&String> = r.as_object().unwrap().keys().collect();
        assert_eq!(keys.last().unwrap().as_str(), "wall_time_s", "wall time is the last field");
    }
    assert_eq!(rows[0]["id"], "triangle-m1-0.05-s0-realistic");
    assert_eq!(rows[15]["id"], "stool-m2-0.15-s1-realistic");
    let csv = std::fs::read_to_string(one.join("sweep.csv")).unwrap();
    assert_eq!(csv.lines().count(), 17);
    assert!(
        csv.starts_with("index,id,scene,method,speed_m_s,seed,noise,ran,completed,abort_reason,"),
        "{csv}"
    );
    assert!(csv.lines().next().unwrap().ends_with(",wall_time_s"));
    // The seeds differ under noise, and the fast Method 2 run on the stool aborts, with where.
    assert_ne!(rows[0]["rms_force_error_n"], rows[1]["rms_force_error_n"]);
    let aborted = rows.iter().find(|r| r["id"] == "stool-m2-0.15-s1-realistic").unwrap();
    assert_eq!(aborted["completed"], false, "{aborted}");
    assert!(aborted["abort_reason"].as_str().unwrap().starts_with("over-force"), "{aborted}");
    for k in ["abort_t_s", "abort_x_m", "abort_z_m"] {
        assert!(aborted[k].is_number(), "{k}: {aborted}");
    }
    assert!(aborted["abort_place"].as_str().unwrap().contains("corner 1 (concave)"), "{aborted}");
    let md = std::fs::read_to_string(one.join("sweep.md")).unwrap();
    assert!(md.contains("| 0.15 |") && md.contains("| stool | m2 | 0.15 | 2 | over-force |"), "{md}");
    let png = std::fs::read(one.join("sweep-speed.png")).unwrap();
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
    assert_eq!((&png[16..20], &png[20..24]), (&1200u32.to_be_bytes()[..], &500u32.to_be_bytes()[..]));
    roxmltree::Document::parse(&std::fs::read_to_string(one.join("sweep-speed.svg")).unwrap()).unwrap();
}

/// A row is the run's own metrics: `explore --metrics-json` of the same settings.
fn rows_are_explores_metrics(dir: &std::path::Path, rows: &[serde_json::Value]) {
    for id in ["stool-m2-0.15-s1-realistic", "stool-m1-0.05-s1-realistic"] {
        let row = rows.iter().find(|r| r["id"] == id).unwrap();
        let (scene, method, speed) =
            (row["scene"].as_str().unwrap(), row["method"].as_str().unwrap(), row["speed_m_s"].to_string());
        let o = run_in(
            dir,
            &[
                "explore",
                "--scene",
                scene,
                "--method",
                method,
                "--speed",
                &speed,
                "--seed",
                "1",
                "--noise",
                "realistic",
                "--no-log",
                "--out",
                "explore",
                "--metrics-json",
                "m.json",
                "-q",
            ],
        );
        assert!(matches!(o.status.code(), Some(0) | Some(4)), "{}", said(&o));
        let m = read_json(&dir.join("m.json"));
        for (r, e) in [
            ("completed", &m["completed"]),
            ("abort_reason", &m["abort_reason"]),
            ("sim_time_s", &m["sim_time_s"]),
            ("rms_force_error_n", &m["force"]["rms_error_n"]),
            ("max_force_n", &m["force"]["max_n"]),
            ("contact_losses", &m["force"]["contact_losses"]),
            ("hausdorff_mm", &m["map"]["hausdorff_mm"]),
            ("corners_true", &m["map"]["corners_true"]),
            ("corners_matched", &m["map"]["corners_matched"]),
            ("angle_error_deg_max", &m["map"]["angle_error_deg_max"]),
            ("position_error_mm_max", &m["map"]["position_error_mm_max"]),
        ] {
            assert_eq!(&row[r], e, "{id}: {r} of the sweep against explore's");
        }
        let found =
            m["map"]["corners_found"].as_u64().unwrap() - m["map"]["corners_matched"].as_u64().unwrap();
        assert_eq!(row["corners_false"], found, "{id}");
    }
}

/// Three shards, merged in any order, are the unsharded sweep `one`; what does not belong
/// together is refused.
fn shards_merge_into_the_sweep(dir: &std::path::Path, one: &std::path::Path) {
    let d = dir;
    for k in 1..=3 {
        sweep(d, &["--shard", &format!("{k}/3"), "--jobs", "1", "--out", &format!("s{k}"), "-q"]);
    }
    let s2 = read_json(&d.join("s2/sweep.json"));
    assert_eq!(s2["shard"], serde_json::json!({"k": 2, "n": 3}));
    let idx: Vec<u64> = s2["rows"].as_array().unwrap().iter().map(|r| r["index"].as_u64().unwrap()).collect();
    assert_eq!(idx, [1, 4, 7, 10, 13]);
    let o = run_in(d, &["sweep", "merge", "s3", "s1", "s2/sweep.json", "--out", "merged"]);
    assert!(o.status.success(), "{}", said(&o));
    assert!(String::from_utf8_lossy(&o.stdout).contains("merged 3 shards"), "{}", said(&o));
    assert_same_outputs(one, &d.join("merged"), "merged shards against the unsharded sweep");

    // What does not belong together is refused, naming what is missing or given twice.
    let refused = |args: &[&str], want: &str| refused(d, 1, args, want);
    refused(&["sweep", "merge", "s1", "s3", "--out", "m"], "shard 2/3 is missing");
    refused(&["sweep", "merge", "s1", "s2", "s1", "--out", "m"], "shard 1/3, which s1/sweep.json is too");
    refused(&["sweep", "merge", "s1", "s2", "s3", "one", "--out", "m"], "is shard 1/1 but");
    // A shard of another plan (one seed more).
    let mut other: Vec<&str> =
        ["sweep"].iter().chain(&AXES).map(|a| if *a == "0,1" { "0,1,2" } else { a }).collect();
    other.extend(["--shard", "3/3", "--max-time", "1", "--out", "other", "-q"]);
    let o = run_in(d, &other);
    assert!(o.status.success(), "{}", said(&o));
    refused(&["sweep", "merge", "s1", "s2", "other", "--out", "m"], "another plan");
    refused(&["sweep", "merge", "one/sweep.csv", "--out", "m"], "not valid JSON");
    // The merge's outputs may not overwrite a shard's.
    let o = run_in(d, &["sweep", "merge", "s1", "s2", "s3", "--out", "s1"]);
    assert_eq!(o.status.code(), Some(2), "{}", said(&o));
}

#[cfg(unix)]
#[test]
fn ctrl_c_ends_after_the_runs_in_flight_and_marks_the_rest() {
    let d = tempdir();
    let seeds: Vec<String> = (0..300).map(|s| s.to_string()).collect();
    let seeds = seeds.join(",");
    let child = haptimap()
        .current_dir(d.path())
        .args([
            "sweep",
            "--scenes",
            "triangle",
            "--methods",
            "m1",
            "--speeds",
            "0.05",
            "--noise",
            "realistic",
        ])
        .args(["--seeds", &seeds, "--jobs", "1", "--out", "o", "-q"])
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(std::time::Duration::from_millis(300));
    // SAFETY: kill with a valid pid and signal number.
    unsafe { libc::kill(child.id() as libc::pid_t, libc::SIGINT) };
    let o = child.wait_with_output().unwrap();
    assert_eq!(o.status.code(), Some(4), "{}", said(&o));
    assert!(String::from_utf8_lossy(&o.stderr).contains("did not run"), "{}", said(&o));
    let s = read_json(&d.path().join("o/sweep.json"));
    let rows = s["rows"].as_array().unwrap();
    assert_eq!(rows.len(), 300);
    let ran = rows.iter().filter(|r| r["ran"] == true).count();
    assert!(ran < 300, "every run ran before the signal");
    // The runs done are the first ones; the rest are marked, with no figures.
    assert!(rows[..ran].iter().all(|r| r["ran"] == true && r["completed"].is_boolean()));
    assert!(rows[ran..].iter().all(|r| r["ran"] == false && r.get("completed").is_none()));
    let o = run_in(d.path(), &["sweep", "merge", "o", "--out", "m"]);
    assert_eq!(o.status.code(), Some(1), "{}", said(&o));
    assert!(String::from_utf8_lossy(&o.stderr).contains("incomplete"), "{}", said(&o));
}

#[test]
fn bad_flags_and_plans_are_refused_with_their_name() {
    let d = tempdir();
    let usage = |args: &[&str], want: &str| refused(d.path(), 2, args, want);
    usage(&["sweep", "--speeds", "0.05,0.3"], "--speeds");
    usage(&["sweep", "--speeds", "-1"], "(0, 0.25] m/s");
    usage(&["sweep", "--speeds", "0.05,0.05"], "--speeds: 0.05 is given twice");
    usage(&["sweep", "--seeds", "1,x"], "--seeds");
    usage(&["sweep", "--methods", "m9"], "--methods");
    usage(&["sweep", "--noise", "loud"], "--noise");
    usage(&["sweep", "--scenes", "stool,stool"], "--scenes: stool is given twice");
    usage(&["sweep", "--shard", "4/3"], "--shard");
    usage(&["sweep", "--jobs", "0"], "--jobs");
    usage(&["sweep", "--max-time", "0"], "--max-time");
    usage(&["sweep", "--plan", "p.json", "--speeds", "0.1"], "--plan");
    usage(&["sweep", "merge"], "DIR");
    std::fs::write(d.path().join("sweep.json"), r#"{"scenes": ["triangle"], "max_time": 1}"#).unwrap();
    usage(&["sweep", "--plan", "sweep.json", "--out", "."], "sweep.json");

    let bad_file = |args: &[&str], want: &str| refused(d.path(), 1, args, want);
    bad_file(&["sweep", "--scenes", "nowhere"], "unknown scene `nowhere`");
    for (text, want) in [
        (r#"{"speeds": [0.1], "colour": "red"}"#, "plan.json: colour: unknown field"),
        (r#"{"seeds": [1], "seeds": [2]}"#, "plan.json: seeds: `seeds` is given twice"),
        (r#"{"speeds": [0.1, 0.5]}"#, "plan.json: speeds[1]: 0.5 is out of range"),
        (r#"{"methods": []}"#, "plan.json: methods: is empty"),
    ] {
        std::fs::write(d.path().join("plan.json"), text).unwrap();
        bad_file(&["sweep", "--plan", "plan.json"], want);
    }
    // A good plan file runs, with its scene file found next to it.
    std::fs::create_dir(d.path().join("plans")).unwrap();
    std::fs::write(
        d.path().join("plans/bump.json"),
        r#"{"objects": [{"polygon": [[0.1, 0], [0.2, 0], [0.15, 0.02]]}]}"#,
    )
    .unwrap();
    std::fs::write(
        d.path().join("plans/p.json"),
        r#"{"scenes": ["bump.json"], "methods": ["m2"], "speeds": [0.05], "seeds": [0, 1], "max_time": 2}"#,
    )
    .unwrap();
    let o = run_in(d.path(), &["sweep", "--plan", "plans/p.json", "--out", "p", "-q"]);
    assert!(o.status.success(), "{}", said(&o));
    let s = read_json(&d.path().join("p/sweep.json"));
    assert_eq!(s["plan"]["scenes"], serde_json::json!(["bump"]));
    assert_eq!(s["rows"][1]["id"], "bump-m2-0.05-s1-none");
    assert_eq!(s["rows"][1]["abort_reason"], "time limit");
}
