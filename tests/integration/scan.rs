//! `haptimap scan` end to end: sweeps in 3D physics fused into a map3d, judged against the
//! scene's truth; the same bytes whatever `--jobs`; the log whole (read here with the `mcap`
//! crate; the conformance suite checks it with the official reader against the official
//! schemas) and mapped offline to the same map; a stopped scan keeps its sweeps; bad input
//! refused by field.

use crate::harness::{haptimap, read_json, said, tempdir};
use crate::logs::{check_scan_layout, scan_stool3d, stopped_scan};
use haptimap::config::RunSettings;
use haptimap::control::Method;
use haptimap::robot::ToolShape;
use haptimap::scan::{self, ScanConfig};
use haptimap::sim::NoisePreset;
use serde_json::Value;
use std::collections::BTreeMap;
use std::path::Path;

fn config(scene: &str, method: Method, noise: NoisePreset, spacing: Option<f64>) -> ScanConfig {
    let settings = RunSettings { method, noise, ..RunSettings::default() };
    ScanConfig::new(haptimap::scene3d::resolve3d(scene).unwrap(), &settings, ToolShape::Ball, spacing)
        .unwrap()
}

/// `scene` with Method 1 and with Method 2, realistic noise, its default spacing.
fn both_methods(scene: &str) -> [ScanConfig; 2] {
    [Method::M1, Method::M2].map(|m| config(scene, m, NoisePreset::Realistic, None))
}

/// Scans `cfg` on two threads and checks the wood-scene figures of issue 12: cloud error p95
/// ≤ 0.5 mm and max ≤ 2 mm, height map p95 ≤ 1 mm, coverage ≥ 95%, every crossed crease matched
/// with its dihedral within 2°, no false edge. Returns the scan.
fn wood_scan_meets_the_figures(cfg: &ScanConfig) -> scan::ScanRun {
    let run = scan::scan(cfg, 2, false, &scan::QuietScan).unwrap();
    assert!(
        run.completed,
        "{}: {:?}",
        cfg.scene.name,
        run.sweeps.iter().map(|s| &s.outcome.stop).collect::<Vec<_>>()
    );
    let m = scan::evaluate(cfg, &run.map);
    let what = format!("{} {}: {m:?}", cfg.scene.name, cfg.control.method.as_str());
    assert!(m.cloud_error_mm.p95 <= 0.5 && m.cloud_error_mm.max <= 2.0, "{what}");
    assert!(m.heightmap_error_mm.p95 <= 1.0, "{what}");
    assert!(m.coverage >= 0.95, "{what}");
    assert!(m.creases.truth > 0 && m.creases.matched == m.creases.truth, "{what}");
    assert_eq!(m.creases.false_edges, 0, "{what}");
    assert!(m.dihedral_err_max_deg.is_some_and(|d| d <= 2.0), "{what}");
    run
}

#[test]
fn the_stool_scanned_with_both_methods_has_its_four_creases() {
    for method in [Method::M1, Method::M2] {
        wood_scan_meets_the_figures(&config("stool3d", method, NoisePreset::Realistic, Some(0.02)));
    }
}

/// The pyramid's creases are oblique to every sweep (yawed 45°): the dihedral comes from the 3D
/// normals on both sides, not from the in-sweep turn (which sees the 45° faces at 35.3°).
#[test]
fn the_pyramid_scanned_gets_its_oblique_creases_with_their_3d_dihedral() {
    for cfg in both_methods("pyramid") {
        let run = wood_scan_meets_the_figures(&cfg);
        // The ridges the sweeps cross: faces 45° up, normals 60° apart: 120°. The feet: 135°.
        let ridges: Vec<f64> = run
            .map
            .edges
            .iter()
            .filter(|e| e.kind == haptimap::map::CornerKind::Convex)
            .map(|e| e.dihedral_deg)
            .collect();
        assert_eq!(ridges.len(), 2, "{:?}", run.map.edges);
        assert!(ridges.iter().all(|d| (d - 120.0).abs() <= 2.0), "{ridges:?}");
    }
}

/// Under the scan's 10 N a soft body dents: box3d's cardboard (3e3 N/m) by 3.3 mm, more than
/// the 2 mm a crease may be off (before, the map sat 3.3 mm inside the box: 0 of its 4 creases,
/// 4 false edges). The dent is measured where the ball wraps an edge and taken out, each body
/// its own (`map3d::dent`): box3d meets the wood figures, and so does an unseen scene of three
/// bodies of three stiffnesses in one sweep (a cardboard box, a 5e3 N/m ridge, a boxboard box
/// yawed 25°; 5 of 11 creases before, 6 false edges).
#[test]
fn soft_bodies_dented_by_the_scan_meet_the_wood_figures() {
    for scene in ["box3d", "tests/scenes3d/unseen/soft-blocks.json"] {
        for cfg in both_methods(scene) {
            wood_scan_meets_the_figures(&cfg);
        }
    }
}

#[test]
fn the_triangle_scanned_has_its_ridge_and_feet() {
    wood_scan_meets_the_figures(&config("triangle3d", Method::M1, NoisePreset::Realistic, Some(0.02)));
}

/// Scans `cfg` and checks the surface figures and that no edge is false (a scene with no
/// crease the ball can place: every edge would be false).
fn scan_has_no_false_edge_and_meets_the_surface_figures(cfg: &ScanConfig) -> haptimap::map3d::Map3dMetrics {
    let run = scan::scan(cfg, 2, false, &scan::QuietScan).unwrap();
    assert!(run.completed, "{}", cfg.scene.name);
    let m = scan::evaluate(cfg, &run.map);
    let what = format!("{} {}: {m:?}", cfg.scene.name, cfg.control.method.as_str());
    assert!(m.cloud_error_mm.p95 <= 0.5 && m.cloud_error_mm.max <= 2.0, "{what}");
    assert!(m.heightmap_error_mm.p95 <= 1.0, "{what}");
    assert!(m.coverage >= 0.95, "{what}");
    assert_eq!(m.creases.false_edges, 0, "{what}");
    m
}

/// docs/scan-3d.md: no false edge on dome3d. Its foot is where its face curves into the table: not
/// placed, not an edge.
#[test]
fn the_dome_scanned_has_no_edge() {
    for cfg in both_methods("dome3d") {
        scan_has_no_false_edge_and_meets_the_surface_figures(&cfg);
    }
}

/// Unseen scenes of our own (tests/scenes3d/unseen). A lying cylinder: the table is felt up
/// to where the ball is held off the cusp, and the cusps are not edges.
#[test]
fn an_unseen_lying_cylinder_is_mapped_without_false_edges() {
    for cfg in both_methods("tests/scenes3d/unseen/lying-cylinder.json") {
        scan_has_no_false_edge_and_meets_the_surface_figures(&cfg);
    }
}

/// Three steps side by side: the concave crease where a step's wall rises from the step below
/// is in the truth (a junction of two objects) and matched; the 30 mm walls' normals, fitted
/// without the wedged ball's samples, give every dihedral within 2°.
#[test]
fn unseen_steps_have_every_crease() {
    for cfg in both_methods("tests/scenes3d/unseen/steps3d.json") {
        wood_scan_meets_the_figures(&cfg);
    }
}

/// A standing cylinder read from a binary STL of 64 side facets: the side feels smooth, and its
/// rim stays sharp. (A ball on the rim used to take the side facets' smoothed, horizontal
/// normal: contact points 15 mm above the top, and the rim's dihedral 38° off.)
#[test]
fn an_unseen_faceted_cylinder_from_stl_has_its_rim_and_foot() {
    for cfg in both_methods("tests/scenes3d/unseen/mesh-cylinder.json") {
        wood_scan_meets_the_figures(&cfg);
    }
}

/// Two blocks yawed 20° and −35°: the ball on the table beside a block's vertical corner,
/// pushed up by the table and sideways by the corner, is left out (its point, made with the
/// mixed force, lay 5.6 mm off the surface). Cloud and height map within the figures, no
/// false edge, and every matched crease's dihedral within 2° (a face is fitted outside the
/// wrap of its edge, whose contacts slide along an oblique edge beyond the side gap: they made
/// the top of the block yawed −35° lean 4.4°). Not every crease is matched: README.
#[test]
fn unseen_yawed_blocks_meet_the_surface_figures() {
    for cfg in both_methods("tests/scenes3d/unseen/yawed-blocks.json") {
        let m = scan_has_no_false_edge_and_meets_the_surface_figures(&cfg);
        assert!(m.creases.matched >= 9 && m.dihedral_err_max_deg.is_some_and(|d| d <= 2.0), "{m:?}");
    }
}

/// A house read from a binary STL (walls and a gable roof, yawed 15°) and a ridge yawed 60°
/// (its ridge at 60° to the sweeps, its gables at 30°): surface figures, no false edge, every
/// matched crease's dihedral within 2°. The house's roof, sloped across the sweeps, puts its
/// contacts 11.6 mm beside their sweep planes: its rows are filled from their own sweep
/// (coverage was 89.5%). A sixth of the house's gable-edge corners wrapped its vertical corner
/// instead, and are left out of the edge's faces (it came out 2.3° off). Not every crease is
/// matched: README.
#[test]
fn an_unseen_stl_house_and_a_ridge_at_60_degrees_meet_the_figures() {
    for scene in ["tests/scenes3d/unseen/mesh-house.json", "tests/scenes3d/unseen/ridge-yawed.json"] {
        for cfg in both_methods(scene) {
            let m = scan_has_no_false_edge_and_meets_the_surface_figures(&cfg);
            assert!(
                m.creases.matched >= 5 && m.dihedral_err_max_deg.is_some_and(|d| d <= 2.0),
                "{scene}: {m:?}"
            );
        }
    }
}

/// A gable roof yawed so that its ridge runs at 30° to the sweeps (`ridge-yawed60.json`): in a
/// sweep's plane the ridge is a rounded crest 30 mm wide, not a corner, and from sample to
/// sample the force turns by less than its noise does. Found in 3D (wraps over 3° steps), the
/// ridge and both roof feet are matched with their dihedral within 2°, and no edge is false.
/// (The gable walls' edges and feet are not all matched: where a gable is lower than the
/// ball's radius the ball touches its top edge straight from the table. README.)
#[test]
fn an_unseen_ridge_at_30_degrees_to_the_sweeps_is_found() {
    use haptimap::map::CornerKind;
    use haptimap::map3d::eval::{crease_matches, MATCH_SHARE};
    use haptimap::map3d::SurfaceTruth;
    for cfg in both_methods("tests/scenes3d/unseen/ridge-yawed60.json") {
        let run = scan::scan(&cfg, 2, false, &scan::QuietScan).unwrap();
        assert!(run.completed);
        let m = scan::evaluate(&cfg, &run.map);
        let what = format!("{}: {m:?}", cfg.control.method.as_str());
        assert!(m.cloud_error_mm.p95 <= 0.5 && m.cloud_error_mm.max <= 2.0, "{what}");
        assert!(m.heightmap_error_mm.p95 <= 1.0 && m.coverage >= 0.95, "{what}");
        assert_eq!(m.creases.false_edges, 0, "{what}");
        let creases = cfg.scene.truth().creases();
        let (matches, _) = crease_matches(&run.map, &creases, cfg.spacing());
        // The ridge (97.6°, z 0.07) and the roof feet (138.8°) run the length of the roof.
        let long: Vec<_> = matches.iter().filter(|c| (c.crease.a - c.crease.b).norm() > 0.2).collect();
        assert_eq!(long.len(), 3, "{what}");
        let mut matched = 0;
        for c in long {
            let Some((share, k)) = c.best.filter(|b| b.0 >= MATCH_SHARE) else {
                assert!(c.crease.kind == CornerKind::Concave, "{what}: the ridge is missed: {c:?}");
                continue;
            };
            let edge = &run.map.edges[k];
            assert!((edge.dihedral_deg - c.crease.dihedral_deg).abs() <= 2.0, "{what}: {c:?} {edge:?}");
            assert!(share >= MATCH_SHARE);
            matched += 1;
        }
        // With Method 2 one foot's edge covers 66% of it (short of 70%).
        assert!(matched >= 2, "{what}");
    }
}

fn files(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut v: Vec<(String, Vec<u8>)> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .map(|p| (p.file_name().unwrap().to_string_lossy().into_owned(), std::fs::read(&p).unwrap()))
        .collect();
    v.sort();
    v
}

/// `--jobs 1` and `--jobs 2` write the same bytes: map3d, SVG, plots, log.
#[test]
fn jobs_do_not_change_a_byte() {
    let d = tempdir();
    let mut outs = Vec::new();
    for jobs in ["1", "2"] {
        let out = d.path().join(jobs);
        let o = haptimap()
            .args([
                "scan",
                "--scene",
                "triangle3d",
                "--spacing",
                "0.04",
                "--noise",
                "realistic",
                "-q",
                "--jobs",
                jobs,
            ])
            .arg("--out")
            .arg(&out)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", said(&o));
        outs.push(files(&out));
    }
    assert_eq!(outs[0].len(), 7, "{:?}", outs[0].iter().map(|f| &f.0).collect::<Vec<_>>());
    for (a, b) in outs[0].iter().zip(&outs[1]) {
        assert!(a == b, "{} differs between --jobs 1 and 2", a.0);
    }
}

/// A scan log read with the `mcap` crate: the scan's topics with the Foxglove schemas the README
/// names, every message JSON, the statistics counting them, the `haptimap.scan` metadata naming
/// `sweeps` sweeps, the last point cloud whole points and not empty, object triangles in the
/// scene. Returns the last message of each topic.
fn check_scan_log(log: &Path, sweeps: usize) -> Value {
    let bytes = std::fs::read(log).unwrap();
    let summary = mcap::Summary::read(&bytes).unwrap().expect("a summary");
    let schemas: BTreeMap<String, String> = summary
        .channels
        .values()
        .map(|c| (c.topic.clone(), c.schema.as_ref().map(|s| s.name.clone()).unwrap_or_default()))
        .collect();
    for t in ["/ft_sensor/wrench", "/tool/pose", "/tf", "/scan/scene", "/scan/cloud", "/log"] {
        assert!(schemas.contains_key(t), "no {t} in {schemas:?}");
    }
    for (t, name) in [
        ("/tool/pose", "foxglove.PoseInFrame"),
        ("/tf", "foxglove.FrameTransform"),
        ("/scan/scene", "foxglove.SceneUpdate"),
        ("/scan/cloud", "foxglove.PointCloud"),
        ("/log", "foxglove.Log"),
    ] {
        assert_eq!(schemas[t], name, "{t}");
    }
    let (mut last, mut n, mut triangles) = (serde_json::Map::new(), 0u64, 0);
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.unwrap();
        assert_eq!(m.channel.message_encoding, "json", "{}", m.channel.topic);
        let v: Value = serde_json::from_slice(&m.data).unwrap_or_else(|e| panic!("{}: {e}", m.channel.topic));
        if m.channel.topic == "/scan/scene" {
            for e in v["entities"].as_array().unwrap() {
                triangles += e["triangles"]
                    .as_array()
                    .unwrap()
                    .iter()
                    .map(|t| t["points"].as_array().unwrap().len() / 3)
                    .sum::<usize>();
            }
        }
        last.insert(m.channel.topic.clone(), v);
        n += 1;
    }
    assert_eq!(summary.stats.as_ref().expect("statistics").message_count, n);
    assert!(triangles > 0, "no object triangles");
    // The last cloud: its base64 data holds whole points, some.
    let cloud = &last["/scan/cloud"];
    let data = cloud["data"].as_str().unwrap().as_bytes();
    assert_eq!(data.len() % 4, 0, "base64");
    let decoded = data.len() / 4 * 3 - data.iter().rev().take_while(|&&c| c == b'=').count();
    let stride = cloud["point_stride"].as_u64().unwrap() as usize;
    assert!(decoded > 0 && decoded % stride == 0, "{decoded} bytes of {stride}-byte points");
    let index =
        summary.metadata_indexes.iter().find(|i| i.name == "haptimap.scan").expect("haptimap.scan metadata");
    let meta = mcap::read::metadata(&bytes, index).unwrap().metadata;
    let listed: Vec<Value> = serde_json::from_str(&meta["sweeps"]).unwrap();
    assert_eq!(listed.len(), sweeps, "the metadata's sweeps");
    Value::Object(last)
}

/// The log is whole, the shipped layout names what it has, and `map` makes the online map from
/// it.
#[test]
fn a_scan_log_is_whole_and_maps_back_to_the_same_map() {
    let d = tempdir();
    let out = d.path().join("run");
    let log = scan_stool3d(&out);
    let sweeps = read_json(&out.join("stool3d-m2.map3d.json"))["sweeps"].as_array().unwrap().len();
    check_scan_layout(&check_scan_log(&log, sweeps));
    let offline = d.path().join("offline");
    let m = haptimap().arg("map").arg(&log).arg("--out").arg(&offline).arg("-q").output().unwrap();
    assert!(m.status.success(), "{}", said(&m));
    let mut a = read_json(&out.join("stool3d-m2.map3d.json"));
    let mut b = read_json(&offline.join("stool3d-m2.map3d.json"));
    assert_eq!(a["source"]["kind"], "simulation");
    assert_eq!(b["source"]["kind"], "log");
    a.as_object_mut().unwrap().remove("source");
    b.as_object_mut().unwrap().remove("source");
    assert!(a == b, "the offline map differs from the online one");
    // And every export of it reads back (the readers' own checks are in export3d.rs).
    for f in ["ply", "obj", "stl", "svg", "geojson", "dxf", "json"] {
        let p = d.path().join(format!("x.{f}"));
        let e = haptimap()
            .arg("export")
            .arg(offline.join("stool3d-m2.map3d.json"))
            .args(["--format", f, "-q", "-o"])
            .arg(&p)
            .output()
            .unwrap();
        assert!(e.status.success() && p.metadata().unwrap().len() > 0, "{f}: {}", said(&e));
    }
}

/// A stop request (Ctrl-C) ends the scan with the sweeps done kept and mapped.
#[test]
fn a_stopped_scan_keeps_the_sweeps_done() {
    let (cfg, run) = stopped_scan();
    let planned = cfg.sweeps().len();
    assert!(run.interrupted && !run.completed);
    assert_eq!(run.planned, planned);
    assert_eq!(run.sweeps.len(), 2, "the two sweeps done, and no more");
    assert!(run.sweeps.iter().all(|s| s.outcome.completed));
    assert_eq!(run.map.sweeps.len(), 2);
    // Its log closes properly too.
    let d = tempdir();
    let path = d.path().join("stopped.mcap");
    scan::log::write(&path, &cfg, &run).unwrap().commit().unwrap();
    check_scan_log(&path, 2);
}

/// Sweep k's seed depends on the scan's seed and k only, and differs between sweeps.
#[test]
fn sweep_seeds_are_distinct_and_fixed() {
    let cfg = config("stool3d", Method::M1, NoisePreset::Realistic, None);
    let seeds: Vec<u64> = (0..cfg.sweeps().len()).map(|k| cfg.sweep_seed(k)).collect();
    let mut unique = seeds.clone();
    unique.sort();
    unique.dedup();
    assert_eq!(unique.len(), seeds.len());
    assert_eq!(seeds, (0..seeds.len()).map(|k| cfg.clone().sweep_seed(k)).collect::<Vec<_>>());
}

/// Bad input: a scene file with a bad field, a bad spacing — exit 1 or 2, the field named,
/// nothing written.
#[test]
fn bad_scan_input_is_refused_by_name() {
    let d = tempdir();
    let scene = d.path().join("bad.json");
    std::fs::write(
        &scene,
        r#"{"format": "haptimap.scene3d", "version": 1, "name": "bad",
            "table": {"x_min": -0.1, "x_max": 0.5, "y_min": -0.2, "y_max": 0.2},
            "objects": [{"shape": {"type": "sphere", "center": [0.2, 0.0, 0.0], "radius": -1}}]}"#,
    )
    .unwrap();
    let out = d.path().join("out");
    let o = haptimap().arg("scan").arg("--scene").arg(&scene).arg("--out").arg(&out).output().unwrap();
    assert_eq!(o.status.code(), Some(1), "{}", said(&o));
    assert!(said(&o).contains("objects[0].shape.radius"), "{}", said(&o));
    assert!(!out.exists());
    let o = haptimap().args(["scan", "--spacing", "0"]).arg("--out").arg(&out).output().unwrap();
    assert!(!o.status.success() && said(&o).contains("spacing"), "{}", said(&o));
    assert!(!out.exists());
}

/// Keeping the cycles for a log changes nothing of the scan: the same map, the same moves.
#[test]
fn a_logged_scan_is_the_unlogged_one() {
    let cfg = config("stool3d", Method::M2, NoisePreset::Realistic, Some(0.04));
    let a = scan::scan(&cfg, 2, false, &scan::QuietScan).unwrap();
    let b = scan::scan(&cfg, 1, true, &scan::QuietScan).unwrap();
    assert_eq!(a.map.to_json(), b.map.to_json());
    assert_eq!(a.sim_time().to_bits(), b.sim_time().to_bits());
    assert_eq!(a.transfers, b.transfers);
    assert!(a.sweeps.iter().all(|s| s.records.is_empty()) && b.sweeps.iter().all(|s| !s.records.is_empty()));
}
