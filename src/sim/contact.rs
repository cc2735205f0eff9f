//! Contacts of the roller circle against the scene's solids, and the penalty forces they make.
//!
//! Geometry goes through parry2d-f64: every solid edge is a parry [`Segment`] whose point
//! projection tells the closest point and whether it is the edge's interior or one of its
//! vertices; an [`Aabb`] per solid skips the far ones; [`point_in_poly2d`] catches a roller centre
//! that got inside a solid. A contact with an edge's interior counts once per edge, a contact
//! with a vertex once per vertex and only where the vertex is the closest feature of both of its
//! edges (its Voronoi region), so a roller wrapping a convex edge feels one contact and a roller
//! in a concave corner feels one per face (they sum).
//!
//! Force per contact (normal n from the surface to the roller centre, penetration δ ≥ 0, its
//! rate δ̇): F_n = max(0, k·δ + c·δ̇), never pulling; plus a rolling resistance opposing the
//! tangential velocity v_t, F_t = −μ·F_n·tanh(v_t / v_reg), regularised so that it is smooth
//! through v_t = 0. The force acts on the roller at its surface point, centre − r·n.

use crate::math::{Point, Vector};
use crate::scene::{Material, Solid};
use parry2d_f64::bounding_volume::Aabb;
use parry2d_f64::query::PointQueryWithLocation;
use parry2d_f64::shape::{Segment, SegmentPointLocation};
use parry2d_f64::utils::point_in_poly2d;

/// Tangential speed below which the rolling resistance fades out linearly \[m/s\].
pub const FRICTION_REGULARISATION: f64 = 1e-3;

/// A solid ready for contact queries.
#[derive(Clone, Debug)]
pub struct ContactShape {
    polygon: Vec<Point>,
    edges: Vec<Segment>,
    aabb: Aabb,
    /// Its surface.
    pub material: Material,
}

impl ContactShape {
    /// Prepares `solid` for queries.
    pub fn new(solid: &Solid) -> Self {
        let n = solid.polygon.len();
        let edges = (0..n).map(|i| Segment::new(solid.polygon[i], solid.polygon[(i + 1) % n])).collect();
        let aabb = Aabb::from_points(solid.polygon.iter().copied());
        ContactShape { polygon: solid.polygon.clone(), edges, aabb, material: solid.material }
    }

    /// The polygon's vertices (rest position).
    pub fn polygon(&self) -> &[Point] {
        &self.polygon
    }
}

/// Which feature of a polygon a contact touches.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Feature {
    /// The interior of edge k (from vertex k to vertex k+1).
    Edge(usize),
    /// Vertex k.
    Vertex(usize),
}

/// One contact between the roller and a solid.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Contact {
    /// Index of the solid.
    pub shape: usize,
    /// The feature touched.
    pub feature: Feature,
    /// Closest point of the solid's boundary (x, z) \[m\].
    pub point: Point,
    /// Unit normal from the surface to the roller centre.
    pub normal: Vector,
    /// Penetration depth δ ≥ 0 \[m\].
    pub depth: f64,
}

/// Appends to `out` the contacts of a roller of radius `r` centred at `centre` with `shape`
/// displaced by `offset` (for hand-held solids; zero otherwise).
pub fn roller_contacts(
    shape_index: usize,
    shape: &ContactShape,
    offset: Vector,
    centre: Point,
    r: f64,
    out: &mut Vec<Contact>,
) {
    let c = centre - offset; // the centre in the shape's rest frame
    let near = &shape.aabb;
    if c.x < near.mins.x - r || c.x > near.maxs.x + r || c.y < near.mins.y - r || c.y > near.maxs.y + r {
        return;
    }
    let n = shape.edges.len();
    if point_in_poly2d(&c, &shape.polygon) {
        // The centre went inside (a far too deep penetration): push out through the nearest edge.
        let (k, proj) = (0..n)
            .map(|k| (k, shape.edges[k].project_local_point_and_get_location(&c, false).0.point))
            .min_by(|a, b| (a.1 - c).norm().total_cmp(&(b.1 - c).norm()))
            .expect("a polygon has edges");
        let e = shape.edges[k];
        let d = (e.b - e.a).normalize();
        let normal = Vector::new(d.y, -d.x);
        out.push(Contact {
            shape: shape_index,
            feature: Feature::Edge(k),
            point: proj + offset,
            normal,
            depth: r + (proj - c).norm(),
        });
        return;
    }
    // Closest feature of each edge; vertices are kept only where both neighbours agree.
    let mut vertex_votes: [(usize, u8); 8] = [(usize::MAX, 0); 8];
    let mut votes = 0usize;
    let mut edge_hits: [(usize, Point, f64); 8] = [(0, Point::origin(), 0.0); 8];
    let mut hits = 0usize;
    for (k, e) in shape.edges.iter().enumerate() {
        let (proj, loc) = e.project_local_point_and_get_location(&c, false);
        let dist = (proj.point - c).norm();
        if dist >= r {
            continue;
        }
        match loc {
            SegmentPointLocation::OnEdge(_) => {
                if hits < edge_hits.len() {
                    edge_hits[hits] = (k, proj.point, dist);
                    hits += 1;
                }
            }
            SegmentPointLocation::OnVertex(i) => {
                let v = (k + i as usize) % n;
                if let Some(slot) = vertex_votes[..votes].iter_mut().find(|(x, _)| *x == v) {
                    slot.1 += 1;
                } else if votes < vertex_votes.len() {
                    vertex_votes[votes] = (v, 1);
                    votes += 1;
                }
            }
        }
    }
    for &(k, p, dist) in &edge_hits[..hits] {
        let e = shape.edges[k];
        let d = (e.b - e.a).normalize();
        let normal = if dist > 1e-12 { (c - p) / dist } else { Vector::new(d.y, -d.x) };
        out.push(Contact {
            shape: shape_index,
            feature: Feature::Edge(k),
            point: p + offset,
            normal,
            depth: r - dist,
        });
    }
    for &(v, count) in &vertex_votes[..votes] {
        if count < 2 {
            continue;
        }
        let p = shape.polygon[v];
        let dist = (p - c).norm();
        if dist > 1e-12 {
            out.push(Contact {
                shape: shape_index,
                feature: Feature::Vertex(v),
                point: p + offset,
                normal: (c - p) / dist,
                depth: r - dist,
            });
        }
    }
}

/// The force the surface exerts on the roller at one contact \[N\]: normal penalty force that
/// never pulls, plus the regularised rolling resistance. `v_rel` is the roller centre's velocity
/// relative to the solid. Returns (force, normal force magnitude).
pub fn contact_force(c: &Contact, m: &Material, v_rel: Vector) -> (Vector, f64) {
    let depth_rate = -v_rel.dot(&c.normal);
    let f_n = (m.stiffness * c.depth + m.damping * depth_rate).max(0.0);
    let t = Vector::new(c.normal.y, -c.normal.x);
    let v_t = v_rel.dot(&t);
    let f_t = -m.friction * f_n * (v_t / FRICTION_REGULARISATION).tanh();
    (c.normal * f_n + t * f_t, f_n)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::{pt, vec2};
    use crate::scene::rect;
    use parry2d_f64::na::Isometry2;
    use parry2d_f64::shape::{Ball, ConvexPolygon};

    fn square() -> ContactShape {
        ContactShape::new(&Solid {
            polygon: rect(0.0, 0.0, 1.0, 1.0),
            material: Material::WOOD,
            hand_held: None,
        })
    }

    fn contacts(s: &ContactShape, c: Point, r: f64) -> Vec<Contact> {
        let mut v = Vec::new();
        roller_contacts(0, s, Vector::zeros(), c, r, &mut v);
        v
    }

    #[test]
    fn roller_on_a_face() {
        // Centre 0.019 m above the top face, r = 0.02: 1 mm penetration, normal +z.
        let v = contacts(&square(), pt(0.5, 1.019), 0.02);
        assert_eq!(v.len(), 1);
        assert_eq!(v[0].feature, Feature::Edge(2));
        assert!((v[0].depth - 0.001).abs() < 1e-12);
        assert!((v[0].normal - vec2(0.0, 1.0)).norm() < 1e-12);
        assert!((v[0].point - pt(0.5, 1.0)).norm() < 1e-12);
    }

    #[test]
    fn roller_wrapping_a_convex_vertex_touches_it_once() {
        // Centre up and right of the top-right vertex at 45°, 0.5 mm inside.
        let d = 0.0195 / 2f64.sqrt();
        let v = contacts(&square(), pt(1.0 + d, 1.0 + d), 0.02);
        assert_eq!(v.len(), 1, "{v:?}");
        assert_eq!(v[0].feature, Feature::Vertex(2));
        assert!((v[0].depth - 0.0005).abs() < 1e-12);
        let n = vec2(1.0, 1.0).normalize();
        assert!((v[0].normal - n).norm() < 1e-12);
    }

    #[test]
    fn roller_near_a_vertex_but_over_the_face_touches_the_face_only() {
        // Over the top face 5 mm left of the corner: the corner is within r but is not the
        // closest feature of the top edge.
        let v = contacts(&square(), pt(0.995, 1.0195), 0.02);
        assert_eq!(v.len(), 1, "{v:?}");
        assert_eq!(v[0].feature, Feature::Edge(2));
    }

    #[test]
    fn roller_in_a_concave_corner_touches_both_faces() {
        // An L-shaped solid (a step): the roller sits in the corner at (0.5, 0.5).
        let l = ContactShape::new(&Solid {
            polygon: vec![pt(0.0, 0.0), pt(1.0, 0.0), pt(1.0, 1.0), pt(0.5, 1.0), pt(0.5, 0.5), pt(0.0, 0.5)],
            material: Material::WOOD,
            hand_held: None,
        });
        let v = contacts(&l, pt(0.4805, 0.5195), 0.02);
        assert_eq!(v.len(), 2, "{v:?}");
        let mut normals: Vec<Vector> = v.iter().map(|c| c.normal).collect();
        normals.sort_by(|a, b| a.x.total_cmp(&b.x));
        assert!((normals[0] - vec2(-1.0, 0.0)).norm() < 1e-12);
        assert!((normals[1] - vec2(0.0, 1.0)).norm() < 1e-12);
        for c in &v {
            assert!((c.depth - 0.0005).abs() < 1e-12);
        }
    }

    #[test]
    fn agrees_with_parry_ball_vs_convex_polygon() {
        // Pin the sign convention against parry's own contact query (ball as the second shape,
        // the order DESIGN.md found right).
        let poly = ConvexPolygon::from_convex_polyline(rect(0.0, 0.0, 1.0, 1.0)).unwrap();
        let ball = Ball::new(0.02);
        for c in [pt(0.5, 1.015), pt(1.012, 0.3), pt(1.01, 1.01), pt(-0.01, 0.99)] {
            let ours = contacts(&square(), c, 0.02);
            assert_eq!(ours.len(), 1);
            let theirs = parry2d_f64::query::contact(
                &Isometry2::identity(),
                &poly,
                &Isometry2::translation(c.x, c.y),
                &ball,
                0.0,
            )
            .unwrap()
            .expect("in contact");
            assert!(
                (ours[0].depth + theirs.dist).abs() < 1e-9,
                "{c:?}: {} vs {}",
                ours[0].depth,
                theirs.dist
            );
            assert!((ours[0].normal - *theirs.normal1).norm() < 1e-9);
            assert!((ours[0].point - theirs.point1).norm() < 1e-9);
        }
    }

    #[test]
    fn penalty_force_for_known_penetration_and_velocity() {
        let c = Contact {
            shape: 0,
            feature: Feature::Edge(0),
            point: pt(0.0, 0.0),
            normal: vec2(0.0, 1.0),
            depth: 1e-4,
        };
        let m = Material { stiffness: 1e5, damping: 300.0, friction: 0.0 };
        // At rest: k·δ = 10 N.
        let (f, n) = contact_force(&c, &m, vec2(0.0, 0.0));
        assert!((n - 10.0).abs() < 1e-9 && (f - vec2(0.0, 10.0)).norm() < 1e-9);
        // Approaching at 0.01 m/s: 10 + 300·0.01 = 13 N.
        let (_, n) = contact_force(&c, &m, vec2(0.0, -0.01));
        assert!((n - 13.0).abs() < 1e-9);
        // Leaving fast at 0.1 m/s: 10 − 30 < 0 → 0, the damper never pulls.
        let (f, n) = contact_force(&c, &m, vec2(0.0, 0.1));
        assert_eq!(n, 0.0);
        assert_eq!(f, vec2(0.0, 0.0));
    }

    #[test]
    fn rolling_resistance_opposes_motion() {
        let c = Contact {
            shape: 0,
            feature: Feature::Edge(0),
            point: pt(0.0, 0.0),
            normal: vec2(0.0, 1.0),
            depth: 1e-4,
        };
        let m = Material { stiffness: 1e5, damping: 0.0, friction: 0.01 };
        // Rolling right at 2 cm/s (well above the regularisation): −μ·F_n = −0.1 N along x.
        let (f, _) = contact_force(&c, &m, vec2(0.02, 0.0));
        assert!((f.x + 0.1 * (20.0f64).tanh()).abs() < 1e-12, "{f:?}");
        let (f, _) = contact_force(&c, &m, vec2(0.0, 0.0));
        assert_eq!(f.x, 0.0);
    }
}
