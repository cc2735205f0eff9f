//! Hand-held objects (issue 11, item 5): an object on a spring-damper to the world moves under the
//! tool, as the paper's objects did in a person's hand. The truth is the object where the scene
//! puts it, at rest (README, "Hand-held objects"); pressed with the force F, each face it shows
//! the roller lies F/k_hold (plus the dent F/k_surface) inside that pose, and the bounds below
//! say so. First, hand-computed contact streams of a held object's corner and of a jog between a
//! held object and its fixed neighbour; then the README's own example and three more held
//! scenes, explored with both methods, without and with sensor noise.

use crate::map::check;
use crate::runs::{
    explore_all, explore_and_map, held_configs, held_scene, low_trapezoid, readme_scene, HELD_SCENES,
};
use crate::streams::{self, map_of, HELD_EDGE_X, HELD_HEIGHT, R};
use haptimap::config::RunConfig;
use haptimap::control::Method;
use haptimap::eval;
use haptimap::geometry::polygon::segments_meet;
use haptimap::map::{ContourMap, CornerKind, FaceShape};
use haptimap::math::{pt, Point};
use haptimap::scene::Scene;

/// The first pair of non-adjacent segments of `map`'s polyline that meet, if any.
fn self_crossing(map: &ContourMap) -> Option<(usize, usize)> {
    let p: Vec<Point> = map.points();
    for i in 0..p.len().saturating_sub(1) {
        for j in i + 2..p.len() - 1 {
            if segments_meet(&p[i], &p[i + 1], &p[j], &p[j + 1]) {
                return Some((i, j));
            }
        }
    }
    None
}

/// A block held on its spring, pressed down by d = 5 mm while the roller rolls along its top,
/// wraps its right edge and rolls down its right face, the block swinging on its hold
/// ([`streams::held_block_wrapped_at_its_edge`]). The contact path is a fish tail: the top ends
/// d past the wall's line and the wall starts d above the top's. One convex corner of 90° at the
/// median of the edge's points, the point of the arc at 45°, (X − d/√2, H − d/√2); the wall one
/// straight line at X − d; the polyline does not cross itself.
///
/// With d = 9 mm (0.45 r, a hold of 1100 N/m at 10 N) the contact point moves 9 mm per radian
/// and the axis 11: neither stays put within 0.4 r, but the contact point moves against the
/// axis, and that is what marks the corner.
#[test]
fn a_held_block_wrapped_at_its_edge_gives_one_convex_corner() {
    for d in [0.005, 0.009] {
        held_edge(d);
    }
}

fn held_edge(d: f64) {
    let (x_edge, h) = (HELD_EDGE_X, HELD_HEIGHT);
    let m = map_of(&streams::held_block_wrapped_at_its_edge(d));
    assert_eq!(m.discontinuities.len(), 1, "d = {d}: {:#?}", m.discontinuities);
    let c = m.discontinuities[0];
    assert_eq!(c.kind, CornerKind::Convex);
    assert!((c.turn_deg - 90.0).abs() < 0.5, "turn {}", c.turn_deg);
    let expected = pt(x_edge - d / 2f64.sqrt(), h - d / 2f64.sqrt());
    let err = (pt(c.position[0], c.position[1]) - expected).norm();
    assert!(err < 5e-4, "corner at {:?}, {err} m from {expected:?}", c.position);
    assert!(
        m.faces.iter().all(|f| f.shape == FaceShape::Line),
        "the swinging wall is straight: {:?}",
        m.faces
    );
    let wall = m.polyline.last().unwrap();
    assert!((wall[0] - (x_edge - d)).abs() < 2e-4, "the wall at x = {} for {}", wall[0], x_edge - d);
    assert_eq!(self_crossing(&m), None, "{:?}", m.polyline);
}

/// The map of [`streams::wall_with_a_slope`]: a wall, a slope turned by `turn` 6 mm long, a wall
/// offset by the slope's width. Each turn well over the 15° of a corner, opposite, with a short
/// face between: under 45° it is a jog of the surface (a held object's face ending a few
/// millimetres off its fixed neighbour's), no corner; over it, a step with two corners.
fn wall_with_a_slope(turn: f64) -> ContourMap {
    map_of(&streams::wall_with_a_slope(turn))
}

#[test]
fn a_short_jog_of_the_surface_is_not_two_corners() {
    let m = wall_with_a_slope(20f64.to_radians());
    assert!(m.discontinuities.is_empty(), "{:#?}", m.discontinuities);
    assert_eq!(self_crossing(&m), None, "{:?}", m.polyline);
    // The polyline still steps out, by the slope's width and the wrap at its end:
    // 6 mm · sin 20° + r (1 − cos 20°) = 2.05 + 1.21 mm.
    let th = 20f64.to_radians();
    let out = 0.006 * th.sin() + R * (1.0 - th.cos());
    let (first, last) = (m.polyline[0], m.polyline[m.polyline.len() - 1]);
    assert!((first[0] - 0.10).abs() < 2e-4, "{:?}", m.polyline);
    assert!((last[0] - 0.10 - out).abs() < 2e-4, "{:?} vs {out}", m.polyline);
}

#[test]
fn a_steep_step_keeps_its_two_corners() {
    let m = wall_with_a_slope(60f64.to_radians());
    let kinds: Vec<CornerKind> = m.discontinuities.iter().map(|c| c.kind).collect();
    assert_eq!(kinds, [CornerKind::Concave, CornerKind::Convex], "{:#?}", m.discontinuities);
    for c in &m.discontinuities {
        assert!((c.turn_deg - 60.0).abs() < 1.0, "{c:?}");
    }
}

/// A low trapezoid (2.3 cm high, sides at 30° and 44°, a case the random convex polygons of
/// `map.rs` found): each side is a pair of opposite turns under 45° with a short face between,
/// but its faces are offset by the trapezoid's height, more than half the roller's radius: four
/// corners, not a jog.
#[test]
fn a_low_trapezoid_keeps_its_corners() {
    let scene = low_trapezoid();
    for m in Method::ALL {
        let (o, map, _) = explore_and_map(&RunConfig::new(scene.clone(), m));
        assert!(o.completed, "{:?}", o.stop);
        check(&format!("trapezoid-{}", m.as_str()), &scene, &map, 1.0, 1.5, 1.0);
    }
}

/// How far, at most, a face a held object shows the roller lies inside its rest pose \[m\]: the
/// desired force over the hold's stiffness plus the dent, the softest hold of the scene.
fn push_in(scene: &Scene, force: f64) -> f64 {
    scene
        .objects
        .iter()
        .filter_map(|o| o.hand_held.map(|h| force / h.stiffness + force / o.material.stiffness))
        .fold(0.0, f64::max)
}

/// Explores `scene` with both methods, without noise and with the realistic sensor (seeds
/// `seeds`), and checks each map: every true corner found, of the right kind, and no other; the
/// turns within `angle_deg`; the polyline simple; corners within 1.25 push-ins + 0.5 mm of the
/// rest pose (a concave corner where a pushed face meets a fixed one moves along the fixed one
/// by push-in / sin of their angle: 1.15 for 60°) and the polyline within 1.25 push-ins + 1 mm
/// (the force overshoots after a corner).
fn held_runs(scene: &Scene, seeds: std::ops::Range<u64>, angle_deg: f64) {
    let cfgs = held_configs(scene, seeds);
    let runs = explore_all(&cfgs);
    let truth = scene.profile();
    let corners = scene.corners();
    for (cfg, (o, map, _)) in cfgs.iter().zip(&runs) {
        let name = format!(
            "{}-{} seed {} ({})",
            scene.name,
            cfg.control.method.as_str(),
            cfg.seed,
            if cfg.sim.sensor == Default::default() { "no noise" } else { "realistic" }
        );
        assert!(o.completed, "{name}: {:?}", o.stop);
        let m = eval::evaluate(map, &truth.points, &corners);
        let msg = format!("{name}: {m:?}\n{:#?}", map.discontinuities);
        assert_eq!((m.corners_true, m.corners_found), (corners.len(), corners.len()), "{msg}");
        assert_eq!((m.corners_matched, m.kind_correct), (corners.len(), corners.len()), "{msg}");
        assert!(m.angle_error_deg_max <= angle_deg, "{msg}");
        assert_eq!(self_crossing(map), None, "{name}: the polyline crosses itself");
        let d = push_in(scene, cfg.control.force) * 1e3;
        assert!(m.position_error_mm_max <= 1.25 * d + 0.5, "{msg}\npush-in {d} mm");
        assert!(m.hausdorff_mm <= 1.25 * d + 1.0, "{msg}\npush-in {d} mm");
    }
}

/// Issue 11 item 5: the README's example (a block held on 2000 N/m on a fixed one, flush with
/// its right end) maps its 8 corners with both methods, no false corner, no self-crossing.
#[test]
fn the_readme_example_maps_its_eight_corners() {
    let scene = readme_scene();
    assert_eq!(scene.corners().len(), 8);
    held_runs(&scene, 0..5, 2.5);
}

/// A triangle held on 3000 N/m, a low box held loosely (1500 N/m, lightly damped: it swings
/// after each hit) and a block held on 5000 N/m on a fixed step.
#[test]
fn held_triangle_box_and_block_on_a_step_map_their_corners() {
    for name in HELD_SCENES {
        held_runs(&held_scene(name), 0..2, 2.5);
    }
}
