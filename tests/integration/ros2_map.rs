//! Offline mapping of ROS 2 bags: the independent simulator's fixture, and bags made from it
//! with the sensor mounted at an angle, the other sign convention, another plane, a bias, a TF
//! pose, NaNs, and a missing topic.

use crate::bags::{
    fixture_messages, write_biased, write_lifted, write_plain, write_rotated, write_tool_on_env, write_xy,
};
use crate::harness::{fixture, read_json, run_in, said, tempdir};
use haptimap::log::ros2::bag::BagWriter;
use haptimap::map::ContourMap;
use std::path::Path;

/// The roller axis a refusal gives: `… the roller axis is at (x, y, z) m …`.
fn estimate_in(msg: &str) -> [f64; 3] {
    let at = msg.find("roller axis is at (").expect("an estimate") + "roller axis is at (".len();
    let v: Vec<f64> =
        msg[at..msg[at..].find(')').unwrap() + at].split(", ").map(|x| x.parse().unwrap()).collect();
    [v[0], v[1], v[2]]
}

fn corners(map: &Path) -> Vec<(String, [f64; 2], f64)> {
    let m = ContourMap::load(map).unwrap();
    m.discontinuities.iter().map(|d| (d.kind.as_str().to_string(), d.position, d.turn_deg)).collect()
}

fn same_corners(a: &[(String, [f64; 2], f64)], b: &[(String, [f64; 2], f64)], tol_m: f64) {
    assert_eq!(a.len(), b.len(), "{a:?}\n{b:?}");
    for (x, y) in a.iter().zip(b) {
        assert_eq!(x.0, y.0);
        assert!((x.1[0] - y.1[0]).abs() <= tol_m && (x.1[1] - y.1[1]).abs() <= tol_m, "{x:?} vs {y:?}");
        assert!((x.2 - y.2).abs() <= 0.05, "{x:?} vs {y:?}");
    }
}

/// The fixture bag (MuJoCo, Method 1, σ 0.05 N noise) maps with every corner found, right kind,
/// within 1 mm and 1.5°, no false corner, Hausdorff ≤ 1 mm to its traversed profile.
#[test]
fn the_independent_simulators_bag_maps_its_stool() {
    let d = tempdir();
    let bag = fixture("ros2/stool.mcap");
    let truth = fixture("ros2/stool.truth.json");
    let o = run_in(
        d.path(),
        &[
            "map",
            bag.to_str().unwrap(),
            "--truth",
            truth.to_str().unwrap(),
            "--out",
            "out",
            "--metrics-json",
            "m.json",
        ],
    );
    assert!(o.status.success(), "{}", said(&o));
    let m = read_json(&d.path().join("m.json"))["map"].clone();
    assert_eq!(m["corners_true"], 4, "{m}");
    assert_eq!(m["corners_found"], 4, "{m}");
    assert_eq!(m["corners_matched"], 4, "{m}");
    assert_eq!(m["kind_correct"], 4, "{m}");
    assert!(m["position_error_mm_max"].as_f64().unwrap() <= 1.0, "{m}");
    assert!(m["angle_error_deg_max"].as_f64().unwrap() <= 1.5, "{m}");
    assert!(m["hausdorff_mm"].as_f64().unwrap() <= 1.0, "{m}");
    let c = corners(&d.path().join("out/stool.json"));
    let kinds: Vec<&str> = c.iter().map(|c| c.0.as_str()).collect();
    assert_eq!(kinds, ["concave", "convex", "convex", "concave"]);
}

/// The sensor mounted at an angle (rotated 90° about z, then 30° about x): the wrench and the
/// roller offset are in the sensor frame, the pose carries the rotation. The map is the same.
#[test]
fn a_rotated_sensor_maps_the_same() {
    let d = tempdir();
    let rec = fixture_messages();
    write_plain(&d.path().join("plain.mcap"), &rec);
    let o = write_rotated(&d.path().join("rotated.mcap"), &rec);
    let offset = format!("{},{},{}", o[0], o[1], o[2]);
    let a = run_in(d.path(), &["map", "plain.mcap", "--out", "out", "-q", "--roller-offset", "0,0,-0.1"]);
    assert!(a.status.success(), "{}", said(&a));
    let b = run_in(d.path(), &["map", "rotated.mcap", "--out", "out", "-q", "--roller-offset", &offset]);
    assert!(b.status.success(), "{}", said(&b));
    let (ca, cb) = (corners(&d.path().join("out/plain.json")), corners(&d.path().join("out/rotated.json")));
    assert_eq!(ca.len(), 4);
    same_corners(&ca, &cb, 1e-6);
    // With no offset, the torques give it, in the sensor frame: the same map within 0.3 mm.
    let c = run_in(d.path(), &["map", "rotated.mcap", "--out", "auto", "-q"]);
    assert!(c.status.success(), "{}", said(&c));
    same_corners(&ca, &corners(&d.path().join("auto/rotated.json")), 3e-4);
    // The offset of the unrotated sensor contradicts the torques: refused, with the estimate.
    let w = run_in(d.path(), &["map", "rotated.mcap", "--out", "wrong", "--roller-offset", "0,0,-0.1"]);
    assert_eq!(w.status.code(), Some(1), "{}", said(&w));
    let e = String::from_utf8_lossy(&w.stderr);
    assert!(e.contains("contradicts the data") && e.contains("--trust-flags"), "{e}");
    let est = estimate_in(&e);
    assert!((0..3).all(|k| (est[k] - o[k]).abs() < 3e-4), "{est:?} vs {o:?}: {e}");
    assert!(!d.path().join("wrong").exists(), "nothing is written");
    // Trusted, it maps (wrongly) as asked.
    let t = run_in(
        d.path(),
        &["map", "rotated.mcap", "--out", "wrong", "-q", "--roller-offset", "0,0,-0.1", "--trust-flags"],
    );
    assert!(t.status.success(), "{}", said(&t));
}

/// The other sign convention, another world plane, and a sensor bias removed by the tare.
#[test]
fn sign_plane_and_tare_flags() {
    let d = tempdir();
    let rec = fixture_messages();
    write_plain(&d.path().join("plain.mcap"), &rec);
    write_tool_on_env(&d.path().join("tool_on_env.mcap"), &rec);
    write_xy(&d.path().join("xy.mcap"), &rec);
    write_biased(&d.path().join("biased.mcap"), &rec);
    let run = |args: &[&str]| {
        let o = run_in(d.path(), args);
        assert!(o.status.success(), "{args:?}: {}", said(&o));
    };
    let given = ["-q", "--roller-offset", "0,0,-0.1", "--tare", "off"];
    run(&[&["map", "plain.mcap", "--out", "out"][..], &given].concat());
    run(&[&["map", "tool_on_env.mcap", "--out", "out", "--wrench-sign", "tool-on-env"][..], &given].concat());
    run(&[
        "map",
        "xy.mcap",
        "--out",
        "out",
        "-q",
        "--plane",
        "xy",
        "--roller-offset",
        "0,-0.1,0",
        "--tare",
        "off",
    ]);
    run(&["map", "biased.mcap", "--out", "out", "-q", "--tare", "0.4", "--roller-offset", "0,0,-0.1"]);
    run(&["map", "biased.mcap", "--out", "untared", "-q", "--tare", "off", "--roller-offset", "0,0,-0.1"]);
    let plain = corners(&d.path().join("out/plain.json"));
    same_corners(&plain, &corners(&d.path().join("out/tool_on_env.json")), 1e-9);
    same_corners(&plain, &corners(&d.path().join("out/xy.json")), 1e-6);
    // The map says its plane (its points are (x, y)), and exports read it.
    assert_eq!(ContourMap::load(&d.path().join("out/xy.json")).unwrap().plane, "xy");
    assert_eq!(ContourMap::load(&d.path().join("out/plain.json")).unwrap().plane, "xz");
    run(&["export", "out/xy.json", "-f", "geojson", "-o", "out/xy.geojson"]);
    // The tare takes out the bias (up to the noise of 0.4 s of samples); without it the map is
    // off by more.
    same_corners(&plain, &corners(&d.path().join("out/biased.json")), 2e-4);
    let untared = corners(&d.path().join("untared/biased.json"));
    assert!(
        untared.len() != plain.len()
            || untared
                .iter()
                .zip(&plain)
                .any(|(a, b)| (a.1[0] - b.1[0]).abs() > 5e-4 || (a.1[1] - b.1[1]).abs() > 5e-4),
        "the bias did not show: {untared:?}"
    );
    // With nothing given, the data tell the sign, the bias and the lever arm: the same map
    // within 0.3 mm; a sign the first press contradicts is refused.
    for (bag, plane) in [("plain", "xz"), ("tool_on_env", "xz"), ("xy", "xy"), ("biased", "xz")] {
        run(&["map", &format!("{bag}.mcap"), "--out", "auto", "-q", "--plane", plane]);
        same_corners(&plain, &corners(&d.path().join(format!("auto/{bag}.json"))), 3e-4);
    }
    let o = run_in(d.path(), &["map", "tool_on_env.mcap", "--out", "wrong", "--wrench-sign", "env-on-tool"]);
    assert_eq!(o.status.code(), Some(1), "{}", said(&o));
    assert!(String::from_utf8_lossy(&o.stderr).contains("use --wrench-sign tool-on-env"), "{}", said(&o));
}

/// A TFMessage pose (the helper's synthetic bag, world -> ft_sensor), picked by frames.
#[test]
fn a_tf_pose_is_paired_by_its_frames() {
    let d = tempdir();
    let bag = fixture("ros2/synthetic_tf.mcap");
    for extra in [&[][..], &["--tf-frames", "world:ft_sensor"][..]] {
        let mut args = vec!["map", bag.to_str().unwrap(), "--out", "out"];
        args.extend_from_slice(extra);
        let o = run_in(d.path(), &args);
        assert!(o.status.success(), "{}", said(&o));
        let s = String::from_utf8_lossy(&o.stdout);
        assert!(s.contains("250 samples") && s.contains("pose on /tf"), "{s}");
    }
    let o = run_in(d.path(), &["map", bag.to_str().unwrap(), "--out", "out", "--tf-frames", "world:nowhere"]);
    assert_eq!(o.status.code(), Some(1), "{}", said(&o));
}

/// Little- and big-endian bags of the same values give the same samples, hence the same map.
#[test]
fn both_byte_orders_map_the_same() {
    let d = tempdir();
    for b in ["synthetic_le", "synthetic_be", "synthetic_minimal"] {
        let bag = fixture(&format!("ros2/{b}.mcap"));
        let o = run_in(d.path(), &["map", bag.to_str().unwrap(), "--out", "out", "-q"]);
        assert!(o.status.success(), "{b}: {}", said(&o));
    }
    let strip = |f: &str| {
        let t = std::fs::read_to_string(d.path().join("out").join(f)).unwrap();
        t[..t.find("  \"source\"").unwrap()].to_string()
    };
    assert_eq!(strip("synthetic_le.json"), strip("synthetic_be.json"));
    assert_eq!(strip("synthetic_le.json"), strip("synthetic_minimal.json"));
}

/// NaN in a CDR message, a message that does not decode, and a bag without a pose topic.
#[test]
fn bad_ros2_messages_are_counted_and_missing_topics_listed() {
    let d = tempdir();
    let rec = fixture_messages();
    let file = std::io::BufWriter::new(std::fs::File::create(d.path().join("bad.mcap")).unwrap());
    let mut b = BagWriter::new(file, "/ft_sensor/wrench", "/tool/pose", true).unwrap();
    for (k, (w, p)) in rec.wrenches.iter().zip(&rec.poses).enumerate() {
        b.pose(p.0, "world", p.1, p.2).unwrap();
        match k % 500 {
            100 => b.wrench(w.0, "ft_sensor", [f64::NAN, 0.0, 10.0], w.2).unwrap(),
            200 => b.raw_wrench(w.0, &[0, 1, 0, 0, 1, 2]).unwrap(),
            _ => b.wrench(w.0, "ft_sensor", w.1, w.2).unwrap(),
        }
    }
    b.finish().unwrap();
    let o = run_in(d.path(), &["map", "bad.mcap", "--out", "out"]);
    assert_eq!(o.status.code(), Some(3), "{}", said(&o));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("5 messages did not decode") && err.contains("5 messages had NaN or infinite values"),
        "{err}"
    );
    // No pose topic at all.
    let file = std::io::BufWriter::new(std::fs::File::create(d.path().join("nopose.mcap")).unwrap());
    let mut b = BagWriter::new(file, "/ft_sensor/wrench", "/other", true).unwrap();
    for w in &rec.wrenches[..10] {
        b.wrench(w.0, "ft_sensor", w.1, w.2).unwrap();
    }
    b.finish().unwrap();
    let o = run_in(d.path(), &["map", "nopose.mcap", "--pose-topic", "/tool/pose"]);
    assert_eq!(o.status.code(), Some(1), "{}", said(&o));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("no pose topic `/tool/pose`: the log has /ft_sensor/wrench (geometry_msgs/msg/WrenchStamped, cdr)"), "{err}");
}

/// The sensor still in the air for 0.4 s, brought down in 0.1 s at a constant speed (its
/// tool's inertia a spike where the speed changes) onto the stool: `--tare auto` takes the
/// bias from the still stretch (not "the log starts pressing"), and the map is the plain one's
/// within 0.3 mm, with no false corner. (A force still while the tool moves through the air is
/// a still stretch too: still is the force's, not the pose's.) A still stretch too short to
/// tare from is refused with what was seen: how long still, at what force.
#[test]
fn a_still_stretch_then_a_short_descent_is_a_tare_stretch() {
    let d = tempdir();
    let rec = fixture_messages();
    write_plain(&d.path().join("plain.mcap"), &rec);
    write_lifted(&d.path().join("lifted.mcap"), &rec, 0.4, 0.1, 0.006, 0.25);
    // 20 ms off the surface before the press: too short to tare from.
    write_lifted(&d.path().join("short.mcap"), &rec, 0.02, 0.0, 0.0, 0.0);
    let map = |bag: &str, tare: &str| {
        let o =
            run_in(d.path(), &["map", bag, "--out", "out", "--tare", tare, "--roller-offset", "0,0,-0.1"]);
        assert!(o.status.success(), "{bag}: {}", said(&o));
        String::from_utf8_lossy(&o.stdout).into_owned()
    };
    map("plain.mcap", "off");
    let said_ = map("lifted.mcap", "auto");
    assert!(!said_.contains("no bias is removed"), "{said_}");
    // The bias (0.8, 0, −0.6) N, up to the noise and the first millinewtons of the press.
    let at =
        said_.find("bias removed (auto): force (").expect("a bias") + "bias removed (auto): force (".len();
    let b: Vec<f64> =
        said_[at..].split(')').next().unwrap().split(", ").map(|x| x.parse().unwrap()).collect();
    for (got, want) in b.iter().zip([0.8, 0.0, -0.6]) {
        assert!((got - want).abs() < 5e-3, "bias {b:?}: {said_}");
    }
    let plain = corners(&d.path().join("out/plain.json"));
    same_corners(&plain, &corners(&d.path().join("out/lifted.json")), 3e-4);
    let said_ = map("short.mcap", "auto");
    assert!(said_.contains("no bias is removed"), "{said_}");
    assert!(said_.contains("the force is still for only 0.0"), "how long: {said_}");
    assert!(said_.contains(" samples, at (0.8"), "at what force: {said_}");
    assert!(said_.contains(" N) where a tare needs 0.050 s"), "what a tare needs: {said_}");
}
