//! The mapper from first principles: hand-computed sample streams of a roller wrapping a convex
//! edge and sitting in a concave corner; the torque check; the paper's six runs and unseen shapes
//! explored in simulation; online equals offline. (The same streams and runs are in the
//! conformance suite, whose maps it validates against the shipped JSON Schema.)

use crate::runs::{
    convex_polygon, curved_scenes, explore_all, explore_and_map, harsh_triangle, paper_runs, scene_with,
    stairs_and_cliff,
};
use crate::streams::{self, map_of, source, CONCAVE_FOOT, CONVEX_EDGE, R, WEDGED};
use haptimap::config::RunConfig;
use haptimap::control::Method;
use haptimap::eval;
use haptimap::explore::{MapperSink, Quiet, Sink};
use haptimap::map::{ContourMap, CornerKind, MapBuilder, MapParams};
use haptimap::math::pt;
use haptimap::robot::{Plane, Tool};
use haptimap::scene::{builtin, Scene};
use haptimap::sim::NoisePreset;
use proptest::prelude::*;

/// [`streams::wrapping_a_convex_edge`]: the roller wraps the table's right edge at (0.10, 0) and
/// rolls down the cliff wall: one convex corner of 90° at the edge.
#[test]
fn a_roller_wrapping_a_convex_edge_gives_one_convex_corner() {
    let edge = CONVEX_EDGE;
    let m = map_of(&streams::wrapping_a_convex_edge());
    assert_eq!(m.discontinuities.len(), 1, "{:#?}", m.discontinuities);
    let c = m.discontinuities[0];
    assert_eq!(c.kind, CornerKind::Convex);
    assert!((c.turn_deg - 90.0).abs() < 0.1, "turn {}", c.turn_deg);
    assert!((c.interior_deg - 90.0).abs() < 0.1, "interior {}", c.interior_deg);
    let err = (pt(c.position[0], c.position[1]) - edge).norm();
    assert!(err < 1e-4, "corner at {:?}, {err} m from the edge", c.position);
    // The polyline is table, edge, wall.
    assert_eq!(m.polyline.len(), 3, "{:?}", m.polyline);
    assert!(m.samples.as_ref().unwrap().iter().all(|s| s.mapped), "a convex corner has no phantoms");
}

/// [`streams::in_a_concave_corner`]: the roller rolls into the foot of a wall at x = 0.10, sits
/// there while the force moves from the table to the wall, then climbs: one concave corner of
/// 90° at the foot.
#[test]
fn a_roller_in_a_concave_corner_gives_one_concave_corner() {
    let (foot, wedged) = (CONCAVE_FOOT, WEDGED);
    let m = map_of(&streams::in_a_concave_corner());
    assert_eq!(m.discontinuities.len(), 1, "{:#?}", m.discontinuities);
    let c = m.discontinuities[0];
    assert_eq!(c.kind, CornerKind::Concave);
    assert!((c.turn_deg - 90.0).abs() < 0.1, "turn {}", c.turn_deg);
    assert!((c.interior_deg - 270.0).abs() < 0.1);
    let err = (pt(c.position[0], c.position[1]) - foot).norm();
    assert!(err < 1e-4, "corner at {:?}, {err} m from the foot of the wall", c.position);
    // While wedged, a − r·n is a phantom in free space: those samples are not mapped.
    let samples = m.samples.as_ref().unwrap();
    let phantoms: Vec<_> = samples.iter().filter(|s| !s.mapped).collect();
    assert!(!phantoms.is_empty());
    for p in &phantoms {
        let q = pt(p.point[0], p.point[1]);
        assert!((q - wedged).norm() < R + 1e-6, "phantom {q:?} not on the roller");
    }
    // The polyline goes through the reconstructed corner the roller never touched.
    assert!(m.polyline.iter().any(|v| (pt(v[0], v[1]) - foot).norm() < 1e-4), "{:?}", m.polyline);
}

/// A force that does not pass through the roller axis (the shaft touching an edge 5 cm above
/// the axis, [`streams::off_the_roller`]) is refused by the torque check and not mapped.
#[test]
fn contacts_off_the_roller_are_not_mapped() {
    let mut b = MapBuilder::new(&Tool::default(), Plane::Xz, MapParams::default());
    for q in &streams::off_the_roller() {
        b.push(q);
    }
    let st = b.stats();
    assert!(st.off_roller >= 90 && st.off_roller <= 110, "{st:?}");
    let m = b.finish(source());
    assert!(m.discontinuities.is_empty(), "{:?}", m.discontinuities);
    // The table is mapped flat: the refused samples did not tilt it.
    for v in &m.polyline {
        assert!(v[1].abs() < 1e-6, "{:?}", m.polyline);
    }
}

/// NaN and infinity in a sample are counted and skipped, never mapped.
#[test]
fn non_finite_samples_are_skipped() {
    let mut b = MapBuilder::new(&Tool::default(), Plane::Xz, MapParams::default());
    for q in &streams::with_non_finite_values() {
        b.push(q);
    }
    assert_eq!(b.stats().non_finite, 2);
    let m = b.finish(source());
    assert!(m.polyline.iter().all(|v| v[0].is_finite() && v[1].is_finite()));
}

/// Checks a map against its scene: every true corner found with the right kind, no false
/// corner, positions within `pos_mm`, turns within `angle_deg`, Hausdorff within `h_mm`.
pub fn check(name: &str, scene: &Scene, map: &ContourMap, pos_mm: f64, angle_deg: f64, h_mm: f64) {
    let truth = scene.profile();
    let corners = scene.corners();
    let m = eval::evaluate(map, &truth.points, &corners);
    let msg = format!("{name}: {m:?}\n{:#?}", map.discontinuities);
    assert_eq!(m.corners_true, corners.len(), "{msg}");
    assert_eq!(m.corners_matched, m.corners_true, "{msg}");
    assert_eq!(m.corners_found, m.corners_true, "false corners: {msg}");
    assert_eq!(m.kind_correct, m.corners_true, "{msg}");
    assert!(m.position_error_mm_max <= pos_mm, "{msg}");
    assert!(m.angle_error_deg_max <= angle_deg, "{msg}");
    assert!(m.hausdorff_mm <= h_mm, "{msg}");
}

fn six_runs(noise: NoisePreset, scale: f64) {
    let runs = paper_runs(noise);
    let maps = explore_all(&runs);
    for (cfg, (o, map, _)) in runs.iter().zip(&maps) {
        let name = format!("{}-{} ({})", cfg.scene.name, cfg.control.method.as_str(), noise.as_str());
        assert!(o.completed, "{name}: {:?}", o.stop);
        let (pos, h) = if cfg.scene.name == "box" { (4.0, 5.0) } else { (1.0, 1.0) };
        check(&name, &cfg.scene, map, pos * scale, 1.5 * scale, h * scale);
    }
}

/// The six paper runs without noise: corners within 1 mm (box: 4 mm, it dents), turns within
/// 1.5°, Hausdorff within 1 mm (box: 5 mm), no false corner.
#[test]
fn six_paper_runs_map_their_corners() {
    six_runs(NoisePreset::None, 1.0);
}

/// The same with the realistic sensor (σ 0.05 N, 0.002 N·m), at twice the tolerances.
#[test]
fn six_paper_runs_map_their_corners_with_realistic_noise() {
    six_runs(NoisePreset::Realistic, 2.0);
}

/// Mapping the samples of a run again, offline, gives the online map byte for byte.
#[test]
fn offline_map_equals_online_map() {
    let cfg = harsh_triangle();
    let (_, online, samples) = explore_and_map(&cfg);
    let mut b = MapBuilder::new(&cfg.tool, Plane::Xz, cfg.map_params());
    samples.iter().for_each(|s| b.push(s));
    let mut offline = b.finish(source());
    offline.source = online.source.clone();
    let (a, b) = (online.to_json(), offline.to_json());
    let first_diff = a.lines().zip(b.lines()).position(|(x, y)| x != y);
    assert!(a == b, "online and offline maps differ at line {first_diff:?}");
}

/// A dome (a half disc of radius 5 cm, 64 segments) and a low hill (a circular segment):
/// the curved faces give no corner; only where they meet the table.
#[test]
fn curved_faces_give_no_corner() {
    for (scene, junction_turn) in curved_scenes() {
        let name = scene.name.clone();
        for m in Method::ALL {
            let (o, map, _) = explore_and_map(&RunConfig::new(scene.clone(), m));
            assert!(o.completed, "{name}: {:?}", o.stop);
            let c = &map.discontinuities;
            assert_eq!(c.len(), 2, "{name}-{}: {c:#?}", m.as_str());
            for d in c {
                assert_eq!(d.kind, CornerKind::Concave, "{name}: {d:?}");
                assert!(
                    (d.turn_deg - junction_turn).abs() < 1.5,
                    "{name}: turn {} vs {junction_turn}",
                    d.turn_deg
                );
            }
            assert!(
                map.faces.iter().any(|f| f.shape == haptimap::map::FaceShape::Curve),
                "{name}: no curved face"
            );
            let truth = scene.profile();
            let e = eval::evaluate(&map, &truth.points, &[]);
            assert!(e.hausdorff_mm < 1.0, "{name}: Hausdorff {} mm", e.hausdorff_mm);
        }
    }
}

/// Stairs (three steps up and down, 3 cm rise) and a table ending in a cliff.
#[test]
fn stairs_and_a_cliff() {
    for s in stairs_and_cliff() {
        for m in Method::ALL {
            let (o, map, _) = explore_and_map(&RunConfig::new(s.clone(), m));
            assert!(o.completed, "{}: {:?}", s.name, o.stop);
            check(&format!("{}-{}", s.name, m.as_str()), &s, &map, 1.0, 1.5, 1.0);
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, failure_persistence: None, ..ProptestConfig::default() })]

    /// Random convex polygons explored in simulation yield all their corners, right kind and
    /// place, no false one.
    #[test]
    fn random_convex_polygons_yield_all_their_corners(poly in convex_polygon(), m in 0usize..2) {
        let scene = scene_with("polygon", poly.clone(), None);
        let method = Method::ALL[m];
        let (o, map, _) = explore_and_map(&RunConfig::new(scene.clone(), method));
        prop_assert!(o.completed, "the controller did not complete: {:?}", o.stop);
        check(&format!("{poly:?} {}", method.as_str()), &scene, &map, 1.0, 1.5, 1.0);
    }
}

/// At 0.125 m/s the roller leaves the stool's top edges for some 20 ms and the sensor reads the
/// tool's own inertia (0.25 kg), above the contact threshold: with the inertia taken off (the
/// mass below the sensor times the acceleration from the pose stream) free flight maps nothing,
/// and both methods' maps are as good as at 0.02 m/s (seeds 0–2, realistic noise); without it,
/// Method 2's map has false corners. Method 2 runs here with eq. (9)'s gain held at its
/// 0.02 m/s value (`reference_speed` 1 m/s), as it was before the gain grew with the speed: its
/// frame then lags the edges and the roller flies.
#[test]
fn at_speed_free_flight_maps_nothing() {
    for method in [Method::M1, Method::M2] {
        for seed in 0..3 {
            let mut cfg = RunConfig::new(builtin::stool(), method).with_noise(NoisePreset::Realistic);
            cfg.seed = seed;
            cfg.control.profile = haptimap::control::MotionProfile::constant(0.125);
            cfg.control.m2.reference_speed = 1.0;
            let params = cfg.map_params();
            assert_eq!(params.tool_mass, cfg.sim.tool_mass);
            let mut with = MapperSink(MapBuilder::new(&cfg.tool, Plane::Xz, params));
            let mut without =
                MapperSink(MapBuilder::new(&cfg.tool, Plane::Xz, MapParams { tool_mass: 0.0, ..params }));
            let o = haptimap::session::simulate(
                &cfg,
                &mut [&mut with as &mut dyn Sink, &mut without],
                &mut Quiet,
            )
            .unwrap();
            assert!(o.completed, "{method:?} seed {seed}: {:?}", o.stop);
            let map = with.0.finish(cfg.map_source());
            check(&format!("{method:?} seed {seed}"), &cfg.scene, &map, 1.0, 1.0, 1.0);
            if method == Method::M2 && seed == 0 {
                let raw = without.0.finish(cfg.map_source());
                assert!(
                    raw.discontinuities.len() > 4,
                    "the inertia did not show: {:#?}",
                    raw.discontinuities
                );
            }
        }
    }
}
