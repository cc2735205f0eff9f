//! The mapper from first principles: hand-computed sample streams of a roller wrapping a convex
//! edge and sitting in a concave corner; the torque check; the paper's six runs and unseen shapes
//! explored in simulation; online equals offline.

use haptimap::config::RunConfig;
use haptimap::control::Method;
use haptimap::eval;
use haptimap::explore::{self, MapperSink, Quiet, Sink};
use haptimap::map::{ContourMap, CornerKind, MapBuilder, MapParams, Source};
use haptimap::math::{moment_y, pt, unit, vec2, Isometry3, Point, Vector, Wrench};
use haptimap::robot::{Plane, Sample, Tool};
use haptimap::scene::{builtin, Material, Object, Scene};
use haptimap::sim::NoisePreset;
use proptest::prelude::*;
use std::f64::consts::{FRAC_PI_2, PI};

const R: f64 = 0.02;
const DT: f64 = 0.004;
const V: f64 = 0.02;

fn source() -> Source {
    Source::new("simulation")
}

/// A sample of a roller whose axis is at `axis`, pressed with `force` through the axis.
pub fn sample(k: usize, axis: Point, force: Vector) -> Sample {
    let offset = vec2(0.0, -0.10);
    let position = axis - offset;
    Sample {
        t_ns: (k as u64) * 4_000_000,
        pose: Isometry3::translation(position.x, 0.0, position.y),
        wrench: Plane::Xz.lift_wrench(&Wrench { force, torque_y: moment_y(offset, force) }),
    }
}

/// The roller rolling along the table z = 0 at 2 cm/s, pressed with 10 N, from x = 0 to `x_end`.
fn roll_on_table(x_end: f64) -> Vec<Sample> {
    (0..)
        .map(|k| k as f64 * V * DT)
        .take_while(|x| *x < x_end)
        .enumerate()
        .map(|(k, x)| sample(k, pt(x, R), vec2(0.0, 10.0)))
        .collect()
}

pub fn map_of(samples: &[Sample]) -> ContourMap {
    let mut b = MapBuilder::new(&Tool::default(), Plane::Xz, MapParams::default());
    for s in samples {
        b.push(s);
    }
    let m = b.finish(source());
    crate::harness::assert_valid_map(&m);
    m
}

/// The roller rolls along a table (z = 0) at 2 cm/s, wraps the table's right edge at
/// (0.10, 0) — its axis on the circle of radius r round the edge while the normal turns from up
/// to +x, 10 N all along — and rolls down the cliff wall x = 0.10.
#[test]
fn a_roller_wrapping_a_convex_edge_gives_one_convex_corner() {
    let edge = pt(0.10, 0.0);
    let mut s = roll_on_table(edge.x);
    let mut k = s.len();
    let step = V * DT;
    let mut a = FRAC_PI_2;
    while a > 0.0 {
        let n = unit(a);
        s.push(sample(k, edge + n * R, n * 10.0));
        a -= step / R;
        k += 1;
    }
    let mut z = 0.0;
    while z > -0.08 {
        s.push(sample(k, pt(edge.x + R, z), vec2(10.0, 0.0)));
        z -= step;
        k += 1;
    }
    let m = map_of(&s);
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

/// The roller rolls along the table into the foot of a wall at x = 0.10, sits there (axis at
/// (0.10 − r, r)) while the force moves from the table to the wall over 0.5 s, then climbs.
#[test]
fn a_roller_in_a_concave_corner_gives_one_concave_corner() {
    let foot = pt(0.10, 0.0);
    let wedged = pt(foot.x - R, R);
    let mut s = roll_on_table(wedged.x);
    let mut k = s.len();
    let step = V * DT;
    for i in 0..=125 {
        // The table's share falls as the wall's rises: F = 10 (cos u · up + sin u · left).
        let u = FRAC_PI_2 * i as f64 / 125.0;
        s.push(sample(k, wedged, vec2(-10.0 * u.sin(), 10.0 * u.cos())));
        k += 1;
    }
    let mut z = R;
    while z < 0.10 {
        s.push(sample(k, pt(wedged.x, z), vec2(-10.0, 0.0)));
        z += step;
        k += 1;
    }
    let m = map_of(&s);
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
/// the axis) is refused by the torque check and not mapped.
#[test]
fn contacts_off_the_roller_are_not_mapped() {
    let mut s = Vec::new();
    for k in 0..500 {
        let x = k as f64 * V * DT;
        let mut q = sample(k, pt(x, R), vec2(0.0, 10.0));
        if (200..300).contains(&k) {
            // Pushed back by 5 N at a point 0.05 m above the axis: τ = moment of that point.
            let f = vec2(-5.0, 10.0);
            q.wrench = Plane::Xz.lift_wrench(&Wrench { force: f, torque_y: moment_y(vec2(0.0, -0.05), f) });
        }
        s.push(q);
    }
    let mut b = MapBuilder::new(&Tool::default(), Plane::Xz, MapParams::default());
    for q in &s {
        b.push(q);
    }
    let st = b.stats();
    assert!(st.off_roller >= 90 && st.off_roller <= 110, "{st:?}");
    let m = b.finish(source());
    crate::harness::assert_valid_map(&m);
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
    for k in 0..100 {
        let mut q = sample(k, pt(k as f64 * 1e-4, R), vec2(0.0, 10.0));
        if k == 50 {
            q.wrench.force.x = f64::NAN;
        }
        if k == 51 {
            q.pose.translation.z = f64::INFINITY;
        }
        b.push(&q);
    }
    assert_eq!(b.stats().non_finite, 2);
    let m = b.finish(source());
    crate::harness::assert_valid_map(&m);
    assert!(m.polyline.iter().all(|v| v[0].is_finite() && v[1].is_finite()));
}

/// Runs `cfg` with the mapper as a sink; returns the outcome, the map and the samples fed.
pub fn explore_and_map(cfg: &RunConfig) -> (explore::Outcome, ContourMap, Vec<Sample>) {
    let mut sink = MapperSink(MapBuilder::new(&cfg.tool, Plane::Xz, cfg.map_params()));
    let mut tape = haptimap::explore::SampleTape::default();
    let o =
        haptimap::session::simulate(cfg, &mut [&mut sink as &mut dyn Sink, &mut tape], &mut Quiet).unwrap();
    let map = sink.0.finish(cfg.map_source());
    crate::harness::assert_valid_map(&map);
    (o, map, tape.0)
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
    let runs: Vec<RunConfig> = builtin::all()
        .into_iter()
        .flat_map(|s| Method::ALL.map(|m| RunConfig::new(s.clone(), m).with_noise(noise)))
        .collect();
    let maps: Vec<_> = std::thread::scope(|sc| {
        let hs: Vec<_> = runs.iter().map(|c| sc.spawn(move || explore_and_map(c))).collect();
        hs.into_iter().map(|h| h.join().unwrap()).collect()
    });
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
    let cfg = RunConfig::new(builtin::triangle(), Method::M2).with_noise(NoisePreset::Harsh);
    let (_, online, samples) = explore_and_map(&cfg);
    let mut b = MapBuilder::new(&cfg.tool, Plane::Xz, cfg.map_params());
    samples.iter().for_each(|s| b.push(s));
    let mut offline = b.finish(source());
    offline.source = online.source.clone();
    let (a, b) = (online.to_json(), offline.to_json());
    let first_diff = a.lines().zip(b.lines()).position(|(x, y)| x != y);
    assert!(a == b, "online and offline maps differ at line {first_diff:?}");
}

pub fn scene_with(name: &str, polygon: Vec<Point>, cliff: Option<f64>) -> Scene {
    let mut s = builtin::stool();
    s.name = name.into();
    let right = polygon.iter().map(|p| p.x).fold(f64::MIN, f64::max);
    s.objects = vec![Object { name: name.into(), polygon, material: Material::WOOD, hand_held: None }];
    s.goal_x = right + 0.10;
    s.table.cliff_depth = cliff;
    s
}

/// A dome (a half disc of radius 5 cm, 64 segments) and a low hill (a circular segment):
/// the curved faces give no corner; only where they meet the table.
#[test]
fn curved_faces_give_no_corner() {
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
    for (name, poly, junction_turn) in [("dome", dome, 90.0), ("hill", hill, a0.to_degrees())] {
        let scene = scene_with(name, poly, None);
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
    for s in [scene, cliff] {
        for m in Method::ALL {
            let (o, map, _) = explore_and_map(&RunConfig::new(s.clone(), m));
            assert!(o.completed, "{}: {:?}", s.name, o.stop);
            check(&format!("{}-{}", s.name, m.as_str()), &s, &map, 1.0, 1.5, 1.0);
        }
    }
}

/// A convex polygon standing on the table: base interior angles in [30°, 90°] (no overhang),
/// upper turns in [30°, 120°], edges 3–8 cm.
fn convex_polygon() -> impl Strategy<Value = Vec<Point>> {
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
