//! The 3D mapper end to end on synthetic sweeps ([`super::synth`]): a ball rolled over shapes
//! whose creases, dihedrals and heights are known by hand, the sensor reading the exact contact
//! force along the true normal.

use super::synth::{ball, sweep, Noise, Shape};
use super::TrueCrease;
use super::*;
use crate::map::{CornerKind, Source};
use crate::math::{Isometry3, Point, Point3, Vector3, Wrench6};
use crate::robot::Sample;
use parry3d_f64::shape::SharedShape;
use proptest::prelude::*;

/// A contact sample at time `t` with its point and unit normal, under 10 N (off the 2D plane:
/// tests of the 3D stages only).
fn contact(t: f64, point: Point3, normal: Vector3) -> super::sweep::Contact3d {
    super::sweep::Contact3d { t, point, normal, force: 10.0, planar: Point::new(0.0, 0.0) }
}

/// Sweep results at each y of `ys` over `shape`.
fn sweeps(shape: &Shape, ys: &[f64], p: &Map3dParams, sigma: Option<(u64, f64)>) -> Vec<SweepResult> {
    let tool = ball();
    ys.iter()
        .enumerate()
        .map(|(k, &y)| {
            let mut rng = sigma.map(|(seed, _)| Noise::new(seed.wrapping_add(k as u64)));
            let noise = rng.as_mut().map(|r| (r, sigma.expect("with a seed").1));
            let samples = sweep(shape, &tool, y, 10.0, noise);
            let mut m = SweepMapper::new(y, &tool, p);
            for s in &samples {
                m.push(s);
            }
            m.finish(Source::new("simulation"))
        })
        .collect()
}

fn scan(shape: &Shape, ys: &[f64], sigma: Option<(u64, f64)>) -> Map3d {
    let p = Map3dParams::default();
    let s = sweeps(shape, ys, &p, sigma);
    fuse(&ball(), &s, &p, 0, Source::new("simulation"))
}

fn grid_ys(from: f64, n: usize) -> Vec<f64> {
    (0..n).map(|k| from + k as f64 * 0.01).collect()
}

fn pt(p: &[f64; 3]) -> Point3 {
    Point3::new(p[0], p[1], p[2])
}

/// Distance from `p` to the line through `a` and `b` \[m\].
fn to_line(p: &Point3, a: &Point3, b: &Point3) -> f64 {
    let u = (b - a).normalize();
    let d = p - a;
    (d - u * d.dot(&u)).norm()
}

/// The edge of `kind` whose points all lie within 2 mm of the line a–b; it must exist.
fn edge_on(map: &Map3d, kind: CornerKind, a: [f64; 3], b: [f64; 3]) -> &Edge3d {
    let (a, b) = (Point3::from(a), Point3::from(b));
    map.edges
        .iter()
        .find(|e| e.kind == kind && e.points.iter().all(|q| to_line(&pt(q), &a, &b) < 0.002))
        .unwrap_or_else(|| panic!("no {kind:?} edge along {a:?}–{b:?}: {:#?}", map.edges))
}

#[test]
fn a_box_has_its_four_crossed_edges_at_90_degrees_where_they_are() {
    let ys = grid_ys(-0.04, 9);
    let map = scan(&Shape::stool(), &ys, None);
    assert_eq!(map.edges.len(), 4, "{:#?}", map.edges);
    for (kind, x, z) in [
        (CornerKind::Convex, 0.10, 0.11),
        (CornerKind::Convex, 0.34, 0.11),
        (CornerKind::Concave, 0.10, 0.0),
        (CornerKind::Concave, 0.34, 0.0),
    ] {
        let e = edge_on(&map, kind, [x, -0.1, z], [x, 0.1, z]);
        assert_eq!(e.sweeps, (0..9).collect::<Vec<_>>(), "{e:?}");
        assert!((e.dihedral_deg - 90.0).abs() < 2.0, "{e:?}");
        assert!(e.direction[1] > 0.999, "along +y: {e:?}");
        for (q, &j) in e.points.iter().zip(&e.sweeps) {
            assert!((q[1] - ys[j]).abs() < 1e-3, "in the sweep's plane: {q:?}");
        }
    }
    let m = evaluate(&map, &Shape::stool(), 0.01, 0.02);
    assert_eq!(m.creases, CreaseCounts { truth: 4, matched: 4, false_edges: 0 }, "{m:?}");
    assert!(m.dihedral_err_max_deg.expect("matched") < 2.0, "{m:?}");
    // Exact data: the points are on the surface, but for a few the 2D mapper's 9-tap smoothing
    // mixes the table's and the wall's normals where the ball switches between them at a
    // concave corner (within 1.5 mm of the 2D polyline, so not refused as wedged).
    assert!(m.cloud_error_mm.p95 < 0.001 && m.cloud_error_mm.max < 1.0, "exact data: {m:?}");
    // A node within dx/2 of a wall is off by that much at most.
    assert!(m.heightmap_error_mm.p95 < 0.01 && m.heightmap_error_mm.max <= 1.0 + 1e-6, "{m:?}");
    assert!(m.coverage > 0.97, "{m:?}");
    // Heights known by hand: the box top and the bare table.
    let h = &map.heightmap;
    let node = |x: f64, y: f64| {
        let (i, j) = (((x - h.x0) / h.dx).round() as usize, ((y - h.y0) / h.dy).round() as usize);
        h.z[j][i]
    };
    assert_eq!(h.ny, 9);
    assert!((node(0.22, 0.0).expect("felt") - 0.11).abs() < 2e-6);
    assert!(node(0.03, 0.02).expect("felt").abs() < 2e-6);
    assert_eq!(node(0.09, 0.0), None, "the ball cannot reach the table within r of the wall");
    // Contours: every level crosses the walls, where the nodes beside them (the table within r
    // of the wall, which the ball cannot reach) are null: those cells are skipped, no line.
    assert!(map.contours.is_empty(), "{:?}", map.contours);
}

#[test]
fn a_45_degree_ramp_has_its_foot_at_135_and_its_top_at_45() {
    let map = scan(&Shape::ramp(), &grid_ys(-0.02, 5), None);
    let foot = edge_on(&map, CornerKind::Concave, [0.10, -0.1, 0.0], [0.10, 0.1, 0.0]);
    assert!((foot.dihedral_deg - 135.0).abs() < 2.0, "{foot:?}");
    let top = edge_on(&map, CornerKind::Convex, [0.20, -0.1, 0.10], [0.20, 0.1, 0.10]);
    assert!((top.dihedral_deg - 45.0).abs() < 2.0, "{top:?}");
    let back = edge_on(&map, CornerKind::Concave, [0.20, -0.1, 0.0], [0.20, 0.1, 0.0]);
    assert!((back.dihedral_deg - 90.0).abs() < 2.0, "{back:?}");
    let m = evaluate(&map, &Shape::ramp(), 0.01, 0.02);
    assert_eq!(m.creases, CreaseCounts { truth: 3, matched: 3, false_edges: 0 }, "{m:?}");
}

#[test]
fn a_ridge_yawed_30_degrees_is_linked_along_its_true_line() {
    let shape = Shape::tent(30.0);
    let map = scan(&shape, &grid_ys(-0.03, 7), None);
    let (s, c) = 30f64.to_radians().sin_cos();
    let along = |w: f64, z: f64| {
        let o = [0.25 - s * w, c * w, z];
        ([o[0] - 0.2 * c, o[1] - 0.2 * s, z], [o[0] + 0.2 * c, o[1] + 0.2 * s, z])
    };
    let (a, b) = along(0.0, 0.05);
    let ridge = edge_on(&map, CornerKind::Convex, a, b);
    assert!((ridge.dihedral_deg - 90.0).abs() < 2.0, "{ridge:?}");
    assert_eq!(ridge.sweeps.len(), 7, "{ridge:?}");
    let dir = Vector3::from(ridge.direction);
    assert!(dir.dot(&Vector3::new(c, s, 0.0)) > 0.995, "along the ridge: {ridge:?}");
    for w in [-0.05, 0.05] {
        let (a, b) = along(w, 0.0);
        let foot = edge_on(&map, CornerKind::Concave, a, b);
        assert!((foot.dihedral_deg - 135.0).abs() < 2.0, "{foot:?}");
    }
    let m = evaluate(&map, &shape, 0.01, 0.02);
    assert_eq!(m.creases, CreaseCounts { truth: 3, matched: 3, false_edges: 0 }, "{m:?}");
}

/// At 20° to the sweeps a ridge crosses neighbouring sweeps 27 mm apart in x (0.01 / tan 20°),
/// beyond the 2-spacing link distance: linked along the crease direction its faces give.
#[test]
fn a_ridge_at_20_degrees_to_the_sweeps_is_one_edge() {
    let shape = Shape::tent(20.0);
    let map = scan(&shape, &grid_ys(-0.03, 7), None);
    let (s, c) = 20f64.to_radians().sin_cos();
    let (a, b) = ([0.25 - 0.2 * c, -0.2 * s, 0.05], [0.25 + 0.2 * c, 0.2 * s, 0.05]);
    let ridge = edge_on(&map, CornerKind::Convex, a, b);
    assert_eq!(ridge.sweeps.len(), 7, "{ridge:?}");
    assert!((ridge.dihedral_deg - 90.0).abs() < 2.0, "{ridge:?}");
    let m = evaluate(&map, &shape, 0.01, 0.02);
    assert_eq!(m.creases.false_edges, 0, "{m:?}");
    assert_eq!(m.creases.matched, m.creases.truth, "{m:?}");
}

/// A crease that one sweep crosses and that spans a spacing or more in y (it runs out of the
/// scanned band) is not counted: no edge is made of one sweep. Two sweeps count it.
#[test]
fn a_long_crease_crossed_by_one_sweep_is_not_counted() {
    let shape = Shape::tent(30.0);
    let one = evaluate(&scan(&shape, &[0.0], None), &shape, 0.01, 0.02);
    assert_eq!(one.creases.truth, 0, "{one:?}");
    let two = evaluate(&scan(&shape, &grid_ys(0.0, 2), None), &shape, 0.01, 0.02);
    assert_eq!(two.creases.truth, 3, "{two:?}");
    // A curved crease is listed as short chords: one sweep crossing a chord counts it.
    let map = scan(&shape, &[0.0], None);
    let chord = TrueCrease {
        kind: CornerKind::Concave,
        a: Point3::new(0.25, -0.002, 0.0),
        b: Point3::new(0.251, 0.003, 0.0),
        dihedral_deg: 90.0,
    };
    let (matches, _) = crate::map3d::eval::crease_matches(&map, &[chord], 0.01);
    assert!(matches[0].crossed, "{matches:?}");
}

/// A sweep sees a 45° face of the pyramid yawed 45° at atan(tan 45°·cos 45°) = 35.26°: the
/// in-sweep turn at a ridge is 70.5° (interior 109.5°); the faces' normals (±½, ½, √½) make
/// 60°, a dihedral of 120°.
#[test]
fn a_yawed_pyramid_ridge_has_the_3d_dihedral_not_the_in_sweep_turn() {
    let shape = Shape::pyramid();
    let map = scan(&shape, &grid_ys(0.02, 6), None);
    let a = 0.08 * 2f64.sqrt();
    let ridge = edge_on(&map, CornerKind::Convex, [0.22, 0.0, 0.08], [0.22, a, 0.0]);
    assert!((ridge.dihedral_deg - 120.0).abs() < 2.0, "{ridge:?}");
    let in_sweep = 180.0 - 2.0 * (45f64.to_radians().cos()).atan().to_degrees();
    assert!((in_sweep - 109.47).abs() < 0.01);
    assert!((ridge.dihedral_deg - in_sweep).abs() > 8.0);
    for q in &ridge.points {
        assert!(to_line(&pt(q), &Point3::new(0.22, 0.0, 0.08), &Point3::new(0.22, a, 0.0)) < 0.002);
    }
    for (p0, p1) in [([0.22 - a, 0.0, 0.0], [0.22, a, 0.0]), ([0.22 + a, 0.0, 0.0], [0.22, a, 0.0])] {
        let foot = edge_on(&map, CornerKind::Concave, p0, p1);
        assert!((foot.dihedral_deg - 135.0).abs() < 2.0, "{foot:?}");
    }
    // The level z cuts the pyramid in the square |x − 0.22| + |y| = a·(1 − z/0.08).
    let c = map.contours.iter().find(|c| (c.z - 0.035).abs() < 1e-9).expect("a 35 mm level");
    assert!(!c.lines.is_empty());
    for q in c.lines.iter().flatten() {
        let want = a * (1.0 - 0.035 / 0.08);
        assert!(((q[0] - 0.22).abs() + q[1].abs() - want).abs() < 0.0015, "{q:?}");
    }
    let m = evaluate(&map, &shape, 0.01, 0.02);
    assert!(m.creases.matched >= 3, "{m:?}");
    assert_eq!(m.creases.false_edges, 0, "{m:?}");
    assert!(m.dihedral_err_max_deg.expect("matched") < 2.0, "{m:?}");
}

#[test]
fn a_dome_has_no_edge_on_it_and_an_exact_height_map() {
    let shape = Shape::dome();
    let map = scan(&shape, &grid_ys(-0.03, 7), None);
    // Nor at its foot, where the face curves into the table (see the next test).
    assert!(map.edges.is_empty(), "{:?}", map.edges);
    let m = evaluate(&map, &shape, 0.01, 0.02);
    assert!(m.cloud_error_mm.p95 < 0.001 && m.cloud_error_mm.max < 1.0, "{m:?}");
    // Seen from above the heights are exact to the curvature over half a spacing; at the steep
    // foot (n_z < 0.5) a point's own z stands for a node up to (dx/2, dy/2) away.
    assert!(m.heightmap_error_mm.p95 < 0.1 && m.heightmap_error_mm.max < 2.5, "{m:?}");
    assert!(m.coverage > 0.9, "{m:?}");
    // The top's contours are circles about (0.22, 0): the level z at radius √(R² − z²).
    let c = map.contours.iter().find(|c| (c.z - 0.045).abs() < 1e-9).expect("a 45 mm level");
    for l in &c.lines {
        for q in l {
            let rho = (q[0] - 0.22).hypot(q[1]);
            assert!((rho - (0.06f64.powi(2) - 0.045f64.powi(2)).sqrt()).abs() < 0.002, "{q:?}");
        }
    }
}

#[test]
fn the_map_is_the_same_bytes_whatever_order_the_sweeps_come_in() {
    let p = Map3dParams::default();
    let mut s = sweeps(&Shape::ramp(), &grid_ys(-0.02, 5), &p, None);
    let a = fuse(&ball(), &s, &p, 7, Source::new("simulation")).to_json();
    s.reverse();
    s.swap(0, 2);
    let b = fuse(&ball(), &s, &p, 7, Source::new("simulation")).to_json();
    assert_eq!(a, b);
    let back = Map3d::from_json(&a, std::path::Path::new("m.map3d.json")).expect("reads back");
    assert_eq!(back.to_json(), a, "round trip");
    let dir = tempfile::tempdir().expect("temp dir");
    let path = dir.path().join("m.map3d.json");
    std::fs::write(&path, &a).expect("written");
    assert_eq!(Map3d::load(&path).expect("loads"), back);
}

#[test]
fn files_that_break_the_format_are_refused_naming_the_field() {
    let p = Map3dParams::default();
    let s = sweeps(&Shape::ramp(), &grid_ys(-0.01, 3), &p, None);
    let map = fuse(&ball(), &s, &p, 1, Source::new("simulation"));
    assert!(!map.edges.is_empty());
    let path = std::path::Path::new("bad.map3d.json");
    let refused = |m: &Map3d, needle: &str| {
        let e = Map3d::from_json(&m.to_json(), path).expect_err("refused").to_string();
        assert!(e.contains(needle), "{needle}: {e}");
    };
    let mut m = map.clone();
    m.heightmap.z.pop();
    refused(&m, "heightmap.z");
    let mut m = map.clone();
    m.heightmap.z[0].push(None);
    refused(&m, "heightmap.z[0]");
    let mut m = map.clone();
    m.edges[0].sweeps[1] = 3;
    refused(&m, "edges[0].sweeps[1]");
    let mut m = map.clone();
    m.cloud[0][4] = 2.0;
    refused(&m, "cloud[0][4]");
    let mut m = map.clone();
    m.edges[0].dihedral_deg = 200.0;
    refused(&m, "edges[0].dihedral_deg");
    let text = map.to_json().replace("\"version\": 1", "\"version\": 2");
    assert!(Map3d::from_json(&text, path).expect_err("v2").to_string().contains("version 2"));
    let text = map.to_json().replace("haptimap.map3d", "haptimap.map");
    assert!(Map3d::from_json(&text, path).expect_err("2D").to_string().contains("format"));
    let nan = map.to_json().replacen("\"samples\": 1", "\"samples\": -1", 1);
    assert!(Map3d::from_json(&nan, path).is_err());
}

/// On a plane sloped 30° in y (normal (0, −sin 30°, cos 30°)) the sweep's contacts carry the
/// full 3D normal and lie r·n beside the ball centre, not below it; the 2D point is the
/// in-plane view (c − r·(0, 1) in x–z).
#[test]
fn the_contact_normal_is_the_full_3d_force_direction() {
    let tool = ball();
    let n = Vector3::new(0.0, -0.5, 3f64.sqrt() / 2.0);
    let mut m = SweepMapper::new(0.0, &tool, &Map3dParams::default());
    for k in 0..200u64 {
        let c = Point3::new(0.1 + k as f64 * 1e-4, 0.0, 0.05);
        let s = c - tool.axis_offset;
        let f = n * 8.0;
        m.push(&Sample {
            t_ns: k * 4_000_000,
            pose: Isometry3::translation(s.x, s.y, s.z),
            wrench: Wrench6::new(f, tool.axis_offset.cross(&f)),
        });
    }
    let r = m.finish(Source::new("simulation"));
    assert!(r.contacts.len() > 150, "{}", r.contacts.len());
    for c in &r.contacts {
        assert!((c.normal - n).norm() < 1e-12, "{c:?}");
        let centre = Point3::new(c.point.x, 0.0, 0.05);
        assert!((c.point - (centre - n * 0.02)).norm() < 1e-12, "{c:?}");
        assert!((c.planar.y - 0.03).abs() < 1e-12, "{c:?}");
    }
}

/// With the tool's mass known, a tool flying on a parabola in x, y and z (no contact) reads only
/// its inertia, −m·ä, which the stages take off: nothing is mapped.
#[test]
fn the_tools_inertia_comes_off_all_three_axes() {
    let tool = ball();
    let mut p = Map3dParams::default();
    p.map.tool_mass = 0.25;
    let acc = Vector3::new(-8.0, 12.0, -6.0);
    let feed = |p: &Map3dParams| {
        let mut m = SweepMapper::new(0.0, &tool, p);
        for k in 0..400u64 {
            let t = k as f64 * 0.004;
            let c = Point3::new(0.1 + 0.02 * t, 0.0, 0.2) + acc * (0.5 * t * t);
            let s = c - tool.axis_offset;
            let f = -acc * 0.25;
            m.push(&Sample {
                t_ns: k * 4_000_000,
                pose: Isometry3::translation(s.x, s.y, s.z),
                wrench: Wrench6::new(f, tool.axis_offset.cross(&f)),
            });
        }
        m.finish(Source::new("simulation"))
    };
    // The stage has no neighbours for the first and last SPAN samples (it passes them as they
    // are), so only they can read as contact.
    let ends = feed(&p).contacts;
    let span = crate::map::inertia::SPAN as f64 * 0.004;
    assert!(
        ends.iter().all(|c| c.t < span + 1e-9 || c.t > 399.0 * 0.004 - span - 1e-9),
        "the inertia is off: {ends:?}"
    );
    p.map.tool_mass = 0.0;
    assert!(!feed(&p).contacts.is_empty(), "without the mass the inertia reads as a contact (|F| 3.9 N)");
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 6, ..ProptestConfig::default() })]

    /// Noise of σ 0.1 N per force axis (at 10 N) leaves every box dihedral within 2°.
    #[test]
    fn force_noise_keeps_the_dihedral_within_2_degrees(seed in 0u64..1_000_000) {
        let map = scan(&Shape::stool(), &grid_ys(-0.01, 3), Some((seed, 0.1)));
        let m = evaluate(&map, &Shape::stool(), 0.01, 0.02);
        prop_assert_eq!(m.creases.matched, 4, "{:?} {:#?}", m, map.edges);
        prop_assert_eq!(m.creases.false_edges, 0, "{:?} {:#?}", m, map.edges);
        for e in &map.edges {
            prop_assert!((e.dihedral_deg - 90.0).abs() < 2.0, "{:?}", e);
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 3, ..ProptestConfig::default() })]

    /// The same noise on the yawed pyramid: the ridge's dihedral stays within 2° of the 3D 120°.
    #[test]
    fn force_noise_keeps_the_pyramid_ridge_within_2_degrees(seed in 0u64..1_000_000) {
        let map = scan(&Shape::pyramid(), &grid_ys(0.02, 4), Some((seed, 0.1)));
        let a = 0.08 * 2f64.sqrt();
        let ridge = edge_on(&map, CornerKind::Convex, [0.22, 0.0, 0.08], [0.22, a, 0.0]);
        prop_assert!((ridge.dihedral_deg - 120.0).abs() < 2.0, "{:?}", ridge);
    }
}

/// Throughput, printed (`--nocapture`): SweepMapper::push per sample, and fuse of 17 sweeps of
/// the box.
#[test]
fn throughput() {
    let p = Map3dParams::default();
    let tool = ball();
    let ys = grid_ys(-0.08, 17);
    let streams: Vec<Vec<Sample>> =
        ys.iter().map(|&y| sweep(&Shape::stool(), &tool, y, 10.0, None)).collect();
    let n: usize = streams.iter().map(Vec::len).sum();
    let t0 = std::time::Instant::now();
    let results: Vec<SweepResult> = ys
        .iter()
        .zip(&streams)
        .map(|(&y, st)| {
            let mut m = SweepMapper::new(y, &tool, &p);
            for s in st {
                m.push(s);
            }
            m.finish(Source::new("simulation"))
        })
        .collect();
    let mapped = t0.elapsed();
    let t1 = std::time::Instant::now();
    let map = fuse(&tool, &results, &p, n as u64, Source::new("simulation"));
    let fused = t1.elapsed();
    let t2 = std::time::Instant::now();
    let text = map.to_json();
    let written = t2.elapsed();
    println!(
        "{n} samples in 17 sweeps: SweepMapper {:.0} samples/s ({mapped:?}); fuse {fused:?}; to_json {written:?} ({} bytes, {} cloud points)",
        n as f64 / mapped.as_secs_f64(),
        text.len(),
        map.cloud.len()
    );
    assert_eq!(map.sweeps.len(), 17);
    assert_eq!(map.samples, n as u64);
}

#[test]
fn settings_out_of_range_are_refused_by_name() {
    assert!(Map3dParams::default().validate().is_ok());
    let p = Map3dParams { spacing: 0.0, ..Map3dParams::default() };
    assert!(p.validate().expect_err("refused").to_string().contains("map3d.spacing"));
    let mut p = Map3dParams::default();
    p.map.contact_on = f64::NAN;
    assert!(p.validate().expect_err("refused").to_string().contains("map.contact_on"));
}

/// A ball wedged in a 90° corner (centre still, force turning from the table's +z to the
/// wall's −x) has its inner samples marked; the first and last touch one surface each. A ball
/// rolling on the table with its force jittering by 0.6° is never wedged.
#[test]
fn a_wedged_ball_is_told_from_a_rolling_one() {
    use super::fuse::wedged;
    use super::sweep::Contact3d;
    let r = 0.02;
    let c = Point3::new(0.08, 0.0, r);
    let at = |t: f64, n: Vector3| contact(t, c - n * r, n);
    let corner: Vec<Contact3d> = (0..=18)
        .map(|k| {
            let a = (k as f64 * 5.0).to_radians();
            at(k as f64, Vector3::new(-a.sin(), 0.0, a.cos()))
        })
        .collect();
    let w = wedged(&corner, r);
    assert!(w[1..18].iter().all(|x| *x), "{w:?}");
    let mut rng = Noise::new(7);
    let rolling: Vec<Contact3d> = (0..400)
        .map(|k| {
            let n = Vector3::new(rng.gauss(0.01), rng.gauss(0.01), 1.0).normalize();
            let centre = Point3::new(0.0001 * k as f64, 0.0, r);
            contact(k as f64, centre - n * r, n)
        })
        .collect();
    assert!(!wedged(&rolling, r).iter().any(|x| *x));
    // Pushed along the foot of a wall met at a shallow angle: the centre slides along the
    // crease (y) 1 mm a sample while the force turns about it: wedged, though it moves.
    let sliding: Vec<Contact3d> = (0..=18)
        .map(|k| {
            let a = (k as f64 * 5.0).to_radians();
            let n = Vector3::new(-a.sin(), 0.0, a.cos());
            let centre = Point3::new(0.08, 0.001 * k as f64, r);
            contact(k as f64, centre - n * r, n)
        })
        .collect();
    let w = wedged(&sliding, r);
    assert!(w[1..18].iter().all(|x| *x), "{w:?}");
    // Rolling over a convex arc of radius R = 0.03 (its axis 0.03 above the table, so that the
    // ball stays clear of the table down to the side): the centre moves (R + r)·φ across the
    // axis.
    let over: Vec<Contact3d> = (0..=36)
        .map(|k| {
            let a = (k as f64 * 2.5).to_radians();
            let n = Vector3::new(a.sin(), 0.0, a.cos());
            let p = Point3::new(0.2, 0.0, 0.03) + n * 0.03;
            contact(k as f64, p, n)
        })
        .collect();
    assert!(!wedged(&over, r).iter().any(|x| *x));
}

/// Before a wall the ball on the table stops r short of it; a node nearer is not touchable, one
/// farther is; the top is, to its edge. Beside the 45° ramp's foot (135°) the ball is held off
/// r·tan(22.5°) = 8.3 mm.
#[test]
fn touchable_nodes_are_those_a_lowered_ball_reaches() {
    use super::eval::touchable_at;
    let (stool, r) = (Shape::stool(), 0.02);
    assert!(!touchable_at(&stool, 0.10 - 0.019, 0.0, r));
    assert!(touchable_at(&stool, 0.10 - 0.021, 0.0, r));
    assert!(touchable_at(&stool, 0.10, 0.0, r) && touchable_at(&stool, 0.2, 0.0, r));
    let ramp = Shape::ramp();
    let held = r * 22.5f64.to_radians().tan();
    // Square to the foot at x = 0.10 on the table: x = 0.10 − d.
    assert!(!touchable_at(&ramp, 0.10 - 0.95 * held, 0.0, r));
    assert!(touchable_at(&ramp, 0.10 - 1.05 * held, 0.0, r));
}

/// A face that curves into a junction the ball cannot enter (the cusp under a lying cylinder)
/// gives no edge: its 2D polyline turns ~28° over the 20 mm next to the corner. The table
/// under it stays in the height map up to where the ball is held off.
#[test]
fn a_lying_cylinder_has_no_edge_at_its_cusps_and_the_table_is_kept() {
    let cyl = SharedShape::cylinder(0.11, 0.04); // along y, as it lies
    let placed = SharedShape::compound(vec![(Isometry3::translation(0.22, 0.0, 0.04), cyl)]);
    let shape = Shape { solids: vec![placed], creases: Vec::new() };
    let map = scan(&shape, &grid_ys(-0.01, 3), None);
    assert!(map.edges.is_empty(), "{:?}", map.edges);
    let m = evaluate(&map, &shape, 0.01, 0.02);
    assert!(m.cloud_error_mm.max < 0.5, "{m:?}");
    assert!(m.coverage > 0.95, "{m:?}");
}

/// A ridge at 30° to the sweep (the tent yawed 30°, faces 90° apart) under the realistic force
/// noise ([`SIGMA`]): in the sweep's plane it is a rounded crest, and from sample to sample (0.1 mm
/// apart) its normal turns by about 0.15°, no more than the noise turns it. Taken over steps of
/// 3° the wrap is one run over the whole turn, and the edge it gives crosses the sweep plane on
/// the ridge.
#[test]
fn a_ridge_at_30_degrees_under_force_noise_is_one_wrap_on_the_ridge() {
    use super::wrap::wraps_of;
    let shape = Shape::tent(30.0);
    let p = Map3dParams::default();
    for seed in [1, 2, 3] {
        let s = &sweeps(&shape, &[0.0], &p, Some((seed, SIGMA)))[0];
        let wraps = wraps_of(&s.contacts, 0.02, p.map.signature, p.map.min_turn);
        let turns: Vec<f64> = wraps.iter().map(|w| w.turn.to_degrees()).collect();
        let ridge: Vec<&super::wrap::Wrap> = wraps
            .iter()
            .filter(|w| {
                to_line(
                    &s.contacts[w.middle].point,
                    &Point3::new(0.25, 0.0, 0.05),
                    &Point3::new(0.25 + 0.866, 0.5, 0.05),
                ) < 0.002
            })
            .collect();
        assert_eq!(ridge.len(), 1, "seed {seed}: {turns:?}");
        assert!(ridge[0].turn.to_degrees() > 80.0, "seed {seed}: {turns:?}");
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 3, ..ProptestConfig::default() })]

    /// The same ridge over 5 sweeps under noise: one convex edge through all of them, its points
    /// on the ridge and in their sweeps' planes, its dihedral within 2° of 90°.
    #[test]
    fn force_noise_keeps_a_ridge_at_30_degrees_one_edge(seed in 0u64..1_000_000) {
        let shape = Shape::tent(30.0);
        let ys = grid_ys(-0.02, 5);
        let map = scan(&shape, &ys, Some((seed, SIGMA)));
        let (s, c) = 30f64.to_radians().sin_cos();
        let (a, b) = ([0.25 - 0.2 * c, -0.2 * s, 0.05], [0.25 + 0.2 * c, 0.2 * s, 0.05]);
        let ridge = edge_on(&map, CornerKind::Convex, a, b);
        prop_assert_eq!(ridge.sweeps.len(), 5, "{:?}", ridge);
        prop_assert!((ridge.dihedral_deg - 90.0).abs() < 2.0, "{:?}", ridge);
        for (q, &k) in ridge.points.iter().zip(&ridge.sweeps) {
            prop_assert!((q[1] - ys[k]).abs() < 5e-4, "{:?} off sweep {}", q, k);
        }
    }
}

/// A run of wedged samples is one wedge, turning from the first surface's normal to the
/// other's; a ball rolling on the table makes none.
#[test]
fn a_wedged_run_is_a_wedge_of_its_whole_turn() {
    use super::fuse::{wedged, wedges_of};
    use super::sweep::Contact3d;
    let r = 0.02;
    let c = Point3::new(0.08, 0.0, r);
    let at = |t: f64, n: Vector3| contact(t, c - n * r, n);
    let mut contacts: Vec<Contact3d> = (0..50)
        .map(|k| at(k as f64, Vector3::z()))
        .map(|mut x| {
            x.point.x -= 0.001 * (50 - x.t as usize) as f64;
            x
        })
        .collect();
    for k in 0..=18 {
        let a = (k as f64 * 5.0).to_radians();
        contacts.push(at(50.0 + k as f64, Vector3::new(-a.sin(), 0.0, a.cos())));
    }
    let w = wedged(&contacts, r);
    let wedges = wedges_of(&contacts, &w, 15f64.to_radians());
    assert_eq!(wedges.len(), 1, "{wedges:?}");
    assert!((wedges[0].turn.to_degrees() - 90.0).abs() < 5.5, "{wedges:?}");
    let flat: Vec<Contact3d> = contacts[..50].to_vec();
    assert!(wedges_of(&flat, &wedged(&flat, r), 15f64.to_radians()).is_empty());
}
/// Force noise of the ridge tests: the realistic preset's σ per axis \[N\] (at 0.1 N the wrap of
/// one seed in three breaks in two, 62° and 26°, with 3° steps).
const SIGMA: f64 = 0.05;

/// A ball on the table (centre at r) passing a block's vertical corner: the corner pushes it
/// sideways while the table holds it up, and the force, the sum of both, leans 30–60° from the
/// vertical about an axis that turns as the ball passes, while the centre moves on. Neither the
/// still test nor the axis test sees it; its being on the table and leaning does. The same
/// lean with the centre 1 mm higher (on a slope, off the table) is not wedged, nor is the ball
/// on the table with force noise.
#[test]
fn a_ball_on_the_table_against_a_vertical_corner_is_wedged() {
    use super::fuse::wedged;
    use super::sweep::Contact3d;
    let r = 0.02;
    let corner = Point3::new(0.10, 0.025, 0.0); // the vertical edge x = 0.10, y = 0.025
    let pass = |lift: f64| -> Vec<Contact3d> {
        (0..=60)
            .map(|k| {
                let centre = Point3::new(0.085 + 0.0005 * k as f64, 0.0, r + lift);
                // From the edge to the centre, horizontal; the table's push up.
                let side = Vector3::new(centre.x - corner.x, centre.y - corner.y, 0.0).normalize();
                let n = (side + Vector3::z()).normalize();
                contact(k as f64, centre - n * r, n)
            })
            .collect()
    };
    assert!(wedged(&pass(0.0), r).iter().all(|x| *x));
    assert!(!wedged(&pass(0.001), r).iter().any(|x| *x));
    let mut rng = Noise::new(3);
    let table: Vec<Contact3d> = (0..200)
        .map(|k| {
            let n = Vector3::new(rng.gauss(0.005), rng.gauss(0.005), 1.0).normalize();
            let centre = Point3::new(0.0001 * k as f64, 0.0, r - 0.0001);
            contact(k as f64, centre - n * r, n)
        })
        .collect();
    assert!(!wedged(&table, r).iter().any(|x| *x));
}

/// A roof sloped 45° across the sweeps (the tent with its ridge along x): a ball on it touches
/// r·sin 45° = 14 mm beside its sweep plane, in the next row's cell; the rows whose own sweep's
/// contacts all fell out of them are filled from those contacts by their tangent planes. The
/// height map covers what the ball can touch, and stays on the surface.
#[test]
fn a_roof_sloped_across_the_sweeps_fills_every_row() {
    let shape = Shape::tent(0.0);
    let map = scan(&shape, &grid_ys(-0.04, 9), None);
    let m = evaluate(&map, &shape, 0.01, 0.02);
    assert!(m.coverage >= 0.95, "{m:?}");
    assert!(m.heightmap_error_mm.p95 <= 1.0, "{m:?}");
}
