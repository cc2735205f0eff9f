//! Every kind of map the default suite makes, validated against the shipped JSON Schemas
//! (`src/map/map.schema.json`, `src/map3d/map3d.schema.json`) by the reference Python
//! implementation, `jsonschema`: the mapper's maps of hand-computed streams, of the paper's six
//! runs with and without noise, of unseen and random shapes and of held objects; the command
//! line's maps, online and offline; the maps of ROS 2 bags (the independent simulator's fixture
//! and the bags made from it); and a fused 3D map.

use crate::bags;
use crate::checkers::{assert_valid_map, availability, validate_map, validate_map3d};
use crate::harness::{explore, fixture, run_in, said, tempdir};
use crate::runs::{self, explore_all, explore_and_map};
use crate::streams::{self, map_of};
use haptimap::config::RunConfig;
use haptimap::control::Method;
use haptimap::map::ContourMap;
use haptimap::sim::NoisePreset;
use proptest::prelude::*;
use std::path::Path;

/// Fails at once (before a simulation) when the validator is missing.
fn need_the_checkers() {
    if let Err(message) = availability() {
        panic!("{message}");
    }
}

/// Explores each of `cfgs` (one thread each) and validates its map.
fn validate_runs(cfgs: &[RunConfig]) {
    for (cfg, (_, map, _)) in cfgs.iter().zip(explore_all(cfgs)) {
        assert_eq!(map.source.scene.as_deref(), Some(cfg.scene.name.as_str()));
        assert_valid_map(&map);
    }
}

/// The maps of `map.rs`'s and `handheld.rs`'s hand-computed streams: a convex edge, a concave
/// corner, contacts off the roller, non-finite samples, a held block's edge (pushed in 5 and
/// 9 mm), a wall with a slope (a jog of 20°, a step of 60°). And the schema is not vacuous: a
/// map with an unknown field and a corner of an unknown kind is refused, both named.
#[test]
fn hand_computed_stream_maps_are_valid() {
    let _turn = crate::live::not_real_time();
    need_the_checkers();
    let mut streams = vec![
        streams::wrapping_a_convex_edge(),
        streams::in_a_concave_corner(),
        streams::off_the_roller(),
        streams::with_non_finite_values(),
    ];
    for d in [0.005, 0.009] {
        streams.push(streams::held_block_wrapped_at_its_edge(d));
    }
    for turn in [20f64, 60.0] {
        streams.push(streams::wall_with_a_slope(turn.to_radians()));
    }
    for s in &streams {
        assert_valid_map(&map_of(s));
    }
    let mut v: serde_json::Value = serde_json::from_str(&map_of(&streams[0]).to_json()).unwrap();
    v["discontinuities"][0]["kind"] = "sharp".into();
    v["extra"] = 1.into();
    let said = validate_map(&v.to_string()).expect_err("refused");
    assert!(said.contains("extra") && said.contains("discontinuities/0/kind"), "{said}");
}

/// The paper's six runs without noise and with the realistic sensor, and the harshly noisy
/// triangle run `map.rs` maps again offline.
#[test]
fn the_six_paper_runs_maps_are_valid() {
    let _turn = crate::live::not_real_time();
    need_the_checkers();
    let mut cfgs = runs::paper_runs(NoisePreset::None);
    cfgs.extend(runs::paper_runs(NoisePreset::Realistic));
    cfgs.push(runs::harsh_triangle());
    validate_runs(&cfgs);
}

/// The unseen shapes of `map.rs` and `handheld.rs`, with both methods: a dome and a hill, stairs
/// and a cliff, a low trapezoid.
#[test]
fn unseen_shape_maps_are_valid() {
    let _turn = crate::live::not_real_time();
    need_the_checkers();
    let mut scenes: Vec<_> = runs::curved_scenes().into_iter().map(|s| s.0).collect();
    scenes.extend(runs::stairs_and_cliff());
    scenes.push(runs::low_trapezoid());
    let cfgs: Vec<RunConfig> =
        scenes.iter().flat_map(|s| Method::ALL.map(|m| RunConfig::new(s.clone(), m))).collect();
    validate_runs(&cfgs);
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, failure_persistence: None, ..ProptestConfig::default() })]

    /// Random convex polygons explored in simulation, as `map.rs` explores them.
    #[test]
    fn random_convex_polygon_maps_are_valid(poly in runs::convex_polygon(), m in 0usize..2) {
        let _turn = crate::live::not_real_time();
        need_the_checkers();
        let scene = runs::scene_with("polygon", poly, None);
        let (_, map, _) = explore_and_map(&RunConfig::new(scene, Method::ALL[m]));
        assert_valid_map(&map);
    }
}

/// The held objects of `handheld.rs`: the README's example (seeds 0–4 with noise) and the three
/// held scenes (seeds 0–1), both methods, without noise and with the realistic sensor.
#[test]
fn held_object_maps_are_valid() {
    let _turn = crate::live::not_real_time();
    need_the_checkers();
    let mut cfgs = runs::held_configs(&runs::readme_scene(), 0..5);
    for name in runs::HELD_SCENES {
        cfgs.extend(runs::held_configs(&runs::held_scene(name), 0..2));
    }
    validate_runs(&cfgs);
}

fn load(map: &Path) -> ContourMap {
    ContourMap::load(map).unwrap_or_else(|e| panic!("{}: {e}", map.display()))
}

/// The command line's maps: `explore` of the triangle with Method 2 into the default folders
/// (`cli.rs`), and the six runs explored and mapped again offline from their logs (`log.rs`),
/// online and offline maps both.
#[test]
fn command_line_maps_online_and_offline_are_valid() {
    let _turn = crate::live::not_real_time();
    need_the_checkers();
    let d = tempdir();
    let o = run_in(d.path(), &["explore", "--scene", "triangle", "--method", "m2", "-q"]);
    assert!(o.status.success(), "{}", said(&o));
    assert_valid_map(&load(&d.path().join("maps/triangle-m2.json")));
    for scene in ["stool", "triangle", "box"] {
        for method in ["m1", "m2"] {
            let (log, online) = explore(d.path(), scene, method, &[]);
            let o = run_in(d.path(), &["map", log.to_str().unwrap(), "--out", "offline", "-q"]);
            assert!(o.status.success(), "{}", said(&o));
            let offline = load(&d.path().join("offline").join(online.file_name().unwrap()));
            assert_eq!(offline.source.kind, "log");
            assert_valid_map(&offline);
            assert_valid_map(&load(&online));
        }
    }
}

/// The maps of ROS 2 bags (`ros2_map.rs`): the independent simulator's fixture against its
/// truth, and the bags made from it — as recorded (tared and not), the sensor rotated (the offset
/// given, and found from the torques), the other sign, the x–y plane, a bias tared and not —
/// mapped with the flags given and with nothing given.
#[test]
fn ros2_bag_maps_are_valid() {
    let _turn = crate::live::not_real_time();
    need_the_checkers();
    let d = tempdir();
    let run = |args: &[&str]| {
        let o = run_in(d.path(), args);
        assert!(o.status.success(), "{args:?}: {}", said(&o));
    };
    let (bag, truth) = (fixture("ros2/stool.mcap"), fixture("ros2/stool.truth.json"));
    run(&["map", bag.to_str().unwrap(), "--truth", truth.to_str().unwrap(), "--out", "out", "-q"]);
    let rec = bags::fixture_messages();
    bags::write_plain(&d.path().join("plain.mcap"), &rec);
    let o = bags::write_rotated(&d.path().join("rotated.mcap"), &rec);
    bags::write_tool_on_env(&d.path().join("tool_on_env.mcap"), &rec);
    bags::write_xy(&d.path().join("xy.mcap"), &rec);
    bags::write_biased(&d.path().join("biased.mcap"), &rec);
    let offset = format!("{},{},{}", o[0], o[1], o[2]);
    let given = ["-q", "--roller-offset", "0,0,-0.1", "--tare", "off"];
    run(&[&["map", "plain.mcap", "--out", "out"][..], &given].concat());
    run(&["map", "plain.mcap", "--out", "tared", "-q", "--roller-offset", "0,0,-0.1"]);
    run(&["map", "rotated.mcap", "--out", "out", "-q", "--roller-offset", &offset]);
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
    for (b, plane) in
        [("plain", "xz"), ("rotated", "xz"), ("tool_on_env", "xz"), ("xy", "xy"), ("biased", "xz")]
    {
        run(&["map", &format!("{b}.mcap"), "--out", "auto", "-q", "--plane", plane]);
    }
    let maps = [
        "out/stool.json",
        "out/plain.json",
        "tared/plain.json",
        "out/rotated.json",
        "out/tool_on_env.json",
        "out/xy.json",
        "out/biased.json",
        "untared/biased.json",
        "auto/plain.json",
        "auto/rotated.json",
        "auto/tool_on_env.json",
        "auto/xy.json",
        "auto/biased.json",
    ];
    for m in maps {
        let map = load(&d.path().join(m));
        assert_eq!(map.plane, if m.contains("xy") { "xy" } else { "xz" }, "{m}");
        assert_valid_map(&map);
    }
}

/// The map3d file of a map fused from synthetic sweeps of a ball over a box (`map3d.rs`) is valid
/// against the shipped schema, nulls and all; and the schema is not vacuous: a map with an
/// unknown field and a 1-point edge is refused, both named.
#[test]
fn a_fused_map_validates_against_the_shipped_schema() {
    let _turn = crate::live::not_real_time();
    need_the_checkers();
    let map = crate::maps::fused_box();
    assert_eq!(map.edges.len(), 4, "{:#?}", map.edges);
    assert!(map.heightmap.z.iter().flatten().any(Option::is_none), "nulls are exercised");
    let text = map.to_json();
    if let Err(e) = validate_map3d(&text) {
        panic!("the map does not validate against src/map3d/map3d.schema.json: {e}");
    }
    let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
    v["edges"][0]["points"] = serde_json::json!([[0.0, 0.0, 0.0]]);
    v["extra"] = serde_json::json!(1);
    let said = validate_map3d(&v.to_string()).expect_err("refused");
    assert!(said.contains("extra") && said.contains("edges/0/points"), "{said}");
}
