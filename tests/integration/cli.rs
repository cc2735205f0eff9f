//! The command line: exit codes, files, messages, determinism.

use crate::harness::{read_json, run_in, said, tempdir};

#[test]
fn explore_writes_log_and_metrics() {
    let d = tempdir();
    let o =
        run_in(d.path(), &["explore", "--scene", "triangle", "--method", "m2", "--metrics-json", "m.json"]);
    assert!(o.status.success(), "{}", said(&o));
    let csv = std::fs::read_to_string(d.path().join("logs/triangle-m2.csv")).unwrap();
    let mut lines = csv.lines();
    assert!(lines.next().unwrap().starts_with("t,x,z,fx,fz,ty,"));
    assert!(lines.count() > 4000);
    let m = read_json(&d.path().join("m.json"));
    assert_eq!(m["scene"], "triangle");
    assert_eq!(m["method"], "m2");
    assert_eq!(m["completed"], true);
    assert!(m["abort_reason"].is_null());
    for k in ["desired_n", "rms_error_n", "max_n", "contact_fraction", "contact_losses"] {
        assert!(m["force"][k].is_number(), "force.{k} missing: {m}");
    }
    assert!(m["sim_time_s"].as_f64().unwrap() > 10.0 && m["wall_time_s"].is_number());
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(stdout.contains("triangle-m2: completed"), "{stdout}");
    // The map, its corners and its metrics.
    let map = haptimap::map::ContourMap::load(&d.path().join("maps/triangle-m2.json")).unwrap();
    assert_eq!(map.discontinuities.len(), 3);
    assert_eq!(map.source.scene.as_deref(), Some("triangle"));
    assert_eq!(m["map"]["corners_matched"], 3);
    assert!(m["map"]["hausdorff_mm"].as_f64().unwrap() < 1.0, "{m}");
}

#[test]
fn out_dir_takes_every_output() {
    let d = tempdir();
    let o = run_in(d.path(), &["explore", "--scene", "stool", "--max-time", "1", "--out", "run1", "-q"]);
    assert_eq!(o.status.code(), Some(4), "{}", said(&o));
    assert!(d.path().join("run1/stool-m1.csv").exists());
    assert!(!d.path().join("logs").exists());
}

#[test]
fn same_seed_gives_byte_identical_logs() {
    let d = tempdir();
    let args = |out: &'static str, seed: &'static str| {
        vec![
            "explore",
            "--scene",
            "stool",
            "--method",
            "m1",
            "--noise",
            "harsh",
            "--seed",
            seed,
            "--max-time",
            "8",
            "-q",
            "--out",
            out,
        ]
    };
    for (out, seed) in [("a", "5"), ("b", "5"), ("c", "6")] {
        let o = run_in(d.path(), &args(out, seed));
        assert!(o.status.code() == Some(4), "{}", said(&o));
    }
    for file in ["stool-m1.csv", "stool-m1.json"] {
        let read = |x: &str| std::fs::read(d.path().join(x).join(file)).unwrap();
        assert_eq!(read("a"), read("b"), "{file}: same seed, different bytes");
        assert_ne!(read("a"), read("c"), "{file}: different seeds, same bytes");
    }
}

#[test]
fn a_run_that_does_not_reach_the_goal_exits_4_with_its_reason() {
    let d = tempdir();
    let o = run_in(d.path(), &["explore", "--scene", "box", "--max-time", "2", "--metrics-json", "m.json"]);
    assert_eq!(o.status.code(), Some(4), "{}", said(&o));
    let m = read_json(&d.path().join("m.json"));
    assert_eq!(m["completed"], false);
    assert_eq!(m["abort_reason"], "time limit");
    assert!(String::from_utf8_lossy(&o.stdout).contains("NOT completed: time limit"));
}

#[test]
fn usage_errors_exit_2() {
    let d = tempdir();
    for args in [
        &["explore", "--method", "m9"][..],
        &["explore", "--speed", "fast"],
        &["frobnicate"],
        &["explore", "--noise", "loud"],
    ] {
        let o = run_in(d.path(), args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", said(&o));
    }
}

#[test]
fn bad_settings_and_scenes_exit_1_naming_what() {
    let d = tempdir();
    let o = run_in(d.path(), &["explore", "--scene", "nowhere"]);
    assert_eq!(o.status.code(), Some(1), "{}", said(&o));
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(e.contains("unknown scene `nowhere`") && e.contains("stool, triangle, box"), "{e}");

    std::fs::write(d.path().join("bad.json"), r#"{"objects": [{"polygon": [[0.1,0],[0.2,0],[0.2,0.1]], "material": {"stiffness": -1, "damping": 0, "friction": 0}}]}"#).unwrap();
    let o = run_in(d.path(), &["explore", "--scene", "bad.json"]);
    assert_eq!(o.status.code(), Some(1), "{}", said(&o));
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(e.contains("bad.json: objects[0].material.stiffness: must be positive, got -1"), "{e}");

    // An out-of-range value is a usage error (exit 2) that gives the range, written either way.
    for args in [&["explore", "--speed=-1"][..], &["explore", "--speed", "-1"]] {
        let o = run_in(d.path(), args);
        assert_eq!(o.status.code(), Some(2), "{}", said(&o));
        assert!(String::from_utf8_lossy(&o.stderr).contains("(0, 0.25] m/s"), "{}", said(&o));
    }
    assert!(!d.path().join("logs").exists(), "a refused run wrote files");
}

#[test]
fn custom_scene_file_runs() {
    let d = tempdir();
    let scene = r#"{
        "name": "step",
        "description": "one low step and a cliff",
        "table": {"x_min": -0.3, "x_max": 0.35, "material": "wood", "cliff_depth": 0.05},
        "objects": [{"name": "step", "polygon": [[0.1, 0], [0.25, 0], [0.25, 0.04], [0.1, 0.04]], "material": "steel"}],
        "goal_x": 0.5
    }"#;
    std::fs::write(d.path().join("step.json"), scene).unwrap();
    let o = run_in(
        d.path(),
        &["explore", "--scene", "step.json", "--method", "m2", "-q", "--metrics-json", "m.json"],
    );
    assert!(o.status.success(), "{}", said(&o));
    assert_eq!(read_json(&d.path().join("m.json"))["scene"], "step");
    assert!(d.path().join("logs/step-m2.csv").exists());
}

#[test]
fn scenes_lists_sizes_and_corners() {
    let d = tempdir();
    let o = run_in(d.path(), &["scenes"]);
    assert!(o.status.success(), "{}", said(&o));
    let s = String::from_utf8_lossy(&o.stdout);
    for want in [
        "stool:",
        "triangle:",
        "box:",
        "size 0.240 m long x 0.110 m high",
        "convex  at (0.1000, 0.1100) m, turn -90.0°",
        "turn -120.0°",
        "concave at (0.1000, 0.0000) m, turn +60.0°",
    ] {
        assert!(s.contains(want), "missing `{want}` in:\n{s}");
    }
}

/// The scene file shown in the manual (docs/formats.md, "Scene files") is valid and explorable.
#[test]
fn the_manuals_scene_example_is_valid() {
    let doc = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/docs/formats.md")).unwrap();
    let at = doc.find("## Scene files").expect("docs/formats.md has a scene files section");
    let start = doc[at..].find("```json").unwrap() + at + "```json".len();
    let end = doc[start..].find("```").unwrap() + start;
    let scene = haptimap::scene::file::parse(&doc[start..end], "docs/formats.md", "example").unwrap();
    assert_eq!(scene.name, "steps");
    assert_eq!(scene.objects.len(), 2);
    assert!(scene.objects[1].hand_held.is_some());
}
