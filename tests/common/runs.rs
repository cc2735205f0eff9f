//! Simulated 2D explorations mapped online, shared by both suites: the paper's six runs, unseen
//! shapes (curved faces, stairs, a cliff, a low trapezoid, random convex polygons) and held
//! objects. The default suite judges the maps against their scenes (`map.rs`, `handheld.rs`);
//! the conformance suite validates them against the shipped JSON Schema.

use haptimap::config::RunConfig;
use haptimap::control::Method;
use haptimap::explore::{self, MapperSink, Quiet, Sink};
use haptimap::map::{ContourMap, MapBuilder};
use haptimap::math::{pt, unit, Point};
use haptimap::robot::{Plane, Sample};
use haptimap::scene::{builtin, file, Material, Object, Scene};
use haptimap::sim::NoisePreset;
use proptest::prelude::*;
use std::f64::consts::PI;
use std::path::Path;

/// Runs `cfg` with the mapper as a sink; returns the outcome, the map and the samples fed.
pub fn explore_and_map(cfg: &RunConfig) -> (explore::Outcome, ContourMap, Vec<Sample>) {
    let mut sink = MapperSink(MapBuilder::new(&cfg.tool, Plane::Xz, cfg.map_params()));
    let mut tape = haptimap::explore::SampleTape::default();
    let o =
        haptimap::session::simulate(cfg, &mut [&mut sink as &mut dyn Sink, &mut tape], &mut Quiet).unwrap();
    let map = sink.0.finish(cfg.map_source());
    (o, map, tape.0)
}

/// [`explore_and_map`] of each of `cfgs`, one thread each.
pub fn explore_all(cfgs: &[RunConfig]) -> Vec<(explore::Outcome, ContourMap, Vec<Sample>)> {
    std::thread::scope(|sc| {
        let hs: Vec<_> = cfgs.iter().map(|c| sc.spawn(move || explore_and_map(c))).collect();
        hs.into_iter().map(|h| h.join().unwrap()).collect()
    })
}

/// The paper's six runs (stool, triangle, box; Methods 1 and 2) with the sensor `noise`.
pub fn paper_runs(noise: NoisePreset) -> Vec<RunConfig> {
    builtin::all()
        .into_iter()
        .flat_map(|s| Method::ALL.map(|m| RunConfig::new(s.clone(), m).with_noise(noise)))
        .collect()
}

/// The run whose samples `map.rs` maps again offline: the triangle, Method 2, harsh noise.
pub fn harsh_triangle() -> RunConfig {
    RunConfig::new(builtin::triangle(), Method::M2).with_noise(NoisePreset::Harsh)
}

/// The stool scene with its object replaced by `polygon` (its goal 10 cm past it).
pub fn scene_with(name: &str, polygon: Vec<Point>, cliff: Option<f64>) -> Scene {
    let mut s = builtin::stool();
    s.name = name.into();
    let right = polygon.iter().map(|p| p.x).fold(f64::MIN, f64::max);
    s.objects = vec![Object { name: name.into(), polygon, material: Material::WOOD, hand_held: None }];
    s.goal_x = right + 0.10;
    s.table.cliff_depth = cliff;
    s
}

/// A dome (a half disc of radius 5 cm, 64 segments) and a low hill (a circular segment), each
/// with the turn where it meets the table \[°\].
pub fn curved_scenes() -> Vec<(Scene, f64)> {
    let dome: Vec<Point> = (0..=64)
        .map(|k| pt(0.2 + 0.05 * (PI * k as f64 / 64.0).cos(), 0.05 * (PI * k as f64 / 64.0).sin()))
        .collect();
    let (half, h) = (0.08f64, 0.02f64);
    let rad = (half * half + h * h) / (2.0 * h);
    let a0 = (half / rad).asin();
    let hill: Vec<Point> = (0..=48)
        .rev()
        .map(|k| {
            let a = -a0 + 2.0 * a0 * k as f64 / 48.0;
            pt(0.2 + rad * a.sin(), h - rad + rad * a.cos())
        })
        .collect();
    vec![(scene_with("dome", dome, None), 90.0), (scene_with("hill", hill, None), a0.to_degrees())]
}

/// Stairs (three steps up and down, 3 cm rise) and a table ending in a cliff.
pub fn stairs_and_cliff() -> [Scene; 2] {
    let stairs = vec![
        pt(0.10, 0.0),
        pt(0.45, 0.0),
        pt(0.45, 0.03),
        pt(0.40, 0.03),
        pt(0.40, 0.06),
        pt(0.35, 0.06),
        pt(0.35, 0.09),
        pt(0.20, 0.09),
        pt(0.20, 0.06),
        pt(0.15, 0.06),
        pt(0.15, 0.03),
        pt(0.10, 0.03),
    ];
    let scene = scene_with("stairs", stairs, None);
    let mut cliff = builtin::stool();
    cliff.name = "cliff".into();
    cliff.objects.clear();
    cliff.table.x_max = 0.3;
    cliff.table.cliff_depth = Some(0.08);
    cliff.goal_x = 0.45;
    [scene, cliff]
}

/// A low trapezoid (2.3 cm high, sides at 30° and 44°, a case the random convex polygons found).
pub fn low_trapezoid() -> Scene {
    let poly = vec![pt(0.1, 0.0), pt(0.2076, 0.0), pt(0.1835, 0.0234), pt(0.1405, 0.0234)];
    scene_with("trapezoid", poly, None)
}

/// A convex polygon standing on the table: base interior angles in [30°, 90°] (no overhang),
/// upper turns in [30°, 120°], edges 3–8 cm.
pub fn convex_polygon() -> impl Strategy<Value = Vec<Point>> {
    (
        30.0f64..90.0,
        proptest::collection::vec((30.0f64..120.0, 0.03f64..0.08), 1..4),
        0.03f64..0.08,
        30.0f64..90.0,
    )
        .prop_filter_map("closes on the table", |(first, turns, l0, last)| {
            let mut dir = first.to_radians();
            let mut p = pt(0.10, 0.0);
            let mut pts = vec![p];
            p += unit(dir) * l0;
            pts.push(p);
            for (t, l) in &turns {
                dir -= t.to_radians();
                if dir < -last.to_radians() {
                    return None;
                }
                p += unit(dir) * *l;
                if p.y < 0.02 {
                    return None;
                }
                pts.push(p);
            }
            // Down to the table along −last degrees, a turn of at least 30° from the last edge.
            let down = -last.to_radians();
            if dir - down < 30f64.to_radians() {
                return None;
            }
            let len = p.y / (-down).sin();
            if len < 0.03 {
                return None;
            }
            let end = p + unit(down) * len;
            pts.push(pt(end.x, 0.0));
            // Counter-clockwise with the base first: reverse the upper chain.
            let base = pts.len() - 1;
            let mut poly = vec![pts[0], pts[base]];
            poly.extend(pts[1..base].iter().rev());
            Some(poly)
        })
}

/// The manual's example scene file, read from the manual itself (docs/formats.md, "Scene
/// files").
pub fn readme_scene() -> Scene {
    let doc = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/formats.md")).unwrap();
    let at = doc.find("## Scene files").expect("docs/formats.md has a Scene files section");
    let start = doc[at..].find("```json\n").expect("with a JSON example") + at + 8;
    let end = doc[start..].find("```").unwrap() + start;
    file::parse(&doc[start..end], "docs/formats.md", "steps").expect("the manual's example is a valid scene")
}

/// The held scenes of `tests/scenes/hand-held`.
pub const HELD_SCENES: [&str; 3] = ["triangle.json", "box.json", "block-on-step.json"];

/// A scene of `tests/scenes/hand-held`.
pub fn held_scene(name: &str) -> Scene {
    file::load(&Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/scenes/hand-held").join(name)).unwrap()
}

/// `scene` with both methods, without noise and with the realistic sensor (seeds `seeds`).
pub fn held_configs(scene: &Scene, seeds: std::ops::Range<u64>) -> Vec<RunConfig> {
    let mut cfgs = Vec::new();
    for m in Method::ALL {
        cfgs.push(RunConfig::new(scene.clone(), m));
        for seed in seeds.clone() {
            let mut c = RunConfig::new(scene.clone(), m).with_noise(NoisePreset::Realistic);
            c.seed = seed;
            cfgs.push(c);
        }
    }
    cfgs
}
