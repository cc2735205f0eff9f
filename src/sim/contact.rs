//! Contacts of the roller circle against the scene's solids, and the penalty forces they make.
//!
//! Geometry is parry2d-f64's: every solid edge is projected on as parry's
//! [`Segment`](parry2d_f64::shape::Segment) projects (the same arithmetic, written out here so
//! that it inlines and computes b − a once per edge, not per step; tested bit for bit), which
//! tells the closest point and whether it is the edge's interior or one of its vertices; an
//! [`Aabb`] per solid skips the far ones and a tree over its outline
//! ([`ChainTree`]) finds the few edges near the roller, so a solid of thousands of facets costs
//! little more than a box; the tree also catches a roller centre that got inside a solid. A contact with an
//! edge's interior counts once per edge, a contact with a vertex once per vertex and only where
//! the vertex is the closest feature of both of its edges (its Voronoi region), so a roller
//! wrapping a convex edge feels one contact and a roller in a concave corner feels one per face
//! (they sum).
//!
//! Fine facets feel smooth: of the contacts with one solid, one whose normal is within
//! [`MERGE_ANGLE_DEG`] of a deeper one's is the same patch of surface and is dropped. Without that
//! a roller on a dome of 0.07 mm facets touches thirty of them at once and feels thirty times
//! the stiffness; with it, it feels the deepest, as on the true curve. Faces that meet at a
//! corner of more than that (a box's foot: 90°) keep a contact each.
//!
//! Force per contact (normal n from the surface to the roller centre, penetration δ ≥ 0, its
//! rate δ̇): F_n = max(0, k·δ + c·δ̇), never pulling; plus a rolling resistance opposing the
//! tangential velocity v_t, F_t = −μ·F_n·tanh(v_t / v_reg), regularised so that it is smooth
//! through v_t = 0. The force acts on the roller at its surface point, centre − r·n.

use crate::geometry::ChainTree;
use crate::math::{Point, Vector};
use crate::scene::material::{merge_patches, rolling_slip};
use crate::scene::{Material, Solid};
use parry2d_f64::bounding_volume::Aabb;

pub use crate::scene::material::{FRICTION_REGULARISATION, MERGE_ANGLE_DEG};

/// A solid ready for contact queries.
#[derive(Clone, Debug)]
pub struct ContactShape {
    polygon: Vec<Point>,
    edges: Vec<Edge>,
    tree: ChainTree,
    aabb: Aabb,
    /// Its surface.
    pub material: Material,
}

impl ContactShape {
    /// Prepares `solid` for queries.
    pub fn new(solid: &Solid) -> Self {
        let n = solid.polygon.len();
        let edges: Vec<Edge> =
            (0..n).map(|i| Edge::new(solid.polygon[i], solid.polygon[(i + 1) % n])).collect();
        let tree = ChainTree::new(edges.iter().map(|e| (e.a, e.b)).collect());
        let aabb = Aabb::from_points(solid.polygon.iter().copied());
        ContactShape { polygon: solid.polygon.clone(), edges, tree, aabb, material: solid.material }
    }

    /// The polygon's vertices (rest position).
    pub fn polygon(&self) -> &[Point] {
        &self.polygon
    }
}

/// One edge of a solid's outline, with what every query of it needs computed once.
#[derive(Clone, Copy, Debug)]
struct Edge {
    a: Point,
    b: Point,
    /// b − a.
    ab: Vector,
    /// |b − a|².
    ab_squared: f64,
    /// (b − a) / |b − a|.
    direction: Vector,
}

/// Where on an edge the point closest to a query point lies.
#[derive(Clone, Copy, Debug, PartialEq)]
enum On {
    /// Its interior.
    Interior,
    /// Vertex a (0) or b (1).
    End(u8),
}

impl Edge {
    fn new(a: Point, b: Point) -> Self {
        let ab = b - a;
        Edge { a, b, ab, ab_squared: ab.norm_squared(), direction: ab.normalize() }
    }

    /// The point of the edge closest to `p`, and where it lies: parry's
    /// `Segment::project_local_point_and_get_location`, the same arithmetic in the same order
    /// (so the same f64s, test `projection_is_parrys`), with b − a and its square computed once
    /// and without the containment flag the contacts do not use.
    #[inline]
    fn closest(&self, p: &Point) -> (Point, On) {
        let ap = p - self.a;
        let ab_ap = self.ab.dot(&ap);
        if ab_ap <= 0.0 {
            (self.a, On::End(0))
        } else if ab_ap >= self.ab_squared {
            (self.b, On::End(1))
        } else {
            let u = ab_ap / self.ab_squared;
            (self.a + self.ab * u, On::Interior)
        }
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

/// Reusable buffers of [`roller_contacts`], so that a query allocates nothing in steady state.
#[derive(Clone, Debug, Default)]
pub struct Scratch {
    near: Vec<usize>,
    votes: Vec<(usize, u8)>,
    found: Vec<Contact>,
}

/// Appends to `out` the contacts of a roller of radius `r` centred at `centre` with `shape`
/// displaced by `offset` (for hand-held solids; zero otherwise).
pub fn roller_contacts(
    shape_index: usize,
    shape: &ContactShape,
    offset: Vector,
    centre: Point,
    r: f64,
    scratch: &mut Scratch,
    out: &mut Vec<Contact>,
) {
    let c = centre - offset; // the centre in the shape's rest frame
    let near_box = &shape.aabb;
    if c.x < near_box.mins.x - r
        || c.x > near_box.maxs.x + r
        || c.y < near_box.mins.y - r
        || c.y > near_box.maxs.y + r
    {
        return;
    }
    let roller = Roller { shape_index, shape, offset, c, r };
    // The edges near the roller, in index order; the closest feature of each. Vertices are kept
    // only where both neighbours agree.
    let Scratch { near, votes, found } = scratch;
    near.clear();
    shape.tree.for_each_within(&c, r, |k| near.push(k));
    votes.clear();
    found.clear();
    // Whether the centre is known to be outside: off the solid's box, or on the outer side of the
    // interior of the closest edge (the closest boundary point's side is the point's side).
    let off_box =
        c.x < near_box.mins.x || c.x > near_box.maxs.x || c.y < near_box.mins.y || c.y > near_box.maxs.y;
    let outer_side = roller.edge_contacts(near, votes, found);
    if !(off_box || outer_side) && shape.tree.contains(&c) {
        out.push(roller.pushed_out());
        return;
    }
    roller.vertex_contacts(votes, found);
    merge_patches(found, out);
}

/// A roller query: a roller of radius `r` centred at `c` in the rest frame of `shape` (number
/// `shape_index`), which is displaced by `offset`.
struct Roller<'a> {
    shape_index: usize,
    shape: &'a ContactShape,
    offset: Vector,
    c: Point,
    r: f64,
}

impl Roller<'_> {
    /// Appends to `found` the contacts with the interiors of the edges `near` (in index order),
    /// and to `votes` the vertices that are the closest feature of those edges. Returns whether
    /// the centre is on the outer side of the interior of the closest edge.
    fn edge_contacts(&self, near: &[usize], votes: &mut Vec<(usize, u8)>, found: &mut Vec<Contact>) -> bool {
        let (shape, c, r) = (self.shape, self.c, self.r);
        let n = shape.edges.len();
        let (mut closest, mut outer_side) = (r, false);
        for &k in near.iter() {
            let e = &shape.edges[k];
            let (proj, loc) = e.closest(&c);
            let dist = (proj - c).norm();
            if dist >= r {
                continue;
            }
            if dist < closest {
                closest = dist;
                let side = (c - proj).dot(&Vector::new(e.ab.y, -e.ab.x));
                outer_side = loc == On::Interior && side > 0.0 && dist > 1e-9;
            }
            match loc {
                On::Interior => {
                    let d = e.direction;
                    let normal = if dist > 1e-12 { (c - proj) / dist } else { Vector::new(d.y, -d.x) };
                    found.push(Contact {
                        shape: self.shape_index,
                        feature: Feature::Edge(k),
                        point: proj + self.offset,
                        normal,
                        depth: r - dist,
                    });
                }
                On::End(i) => vote(votes, (k + i as usize) % n),
            }
        }
        outer_side
    }

    /// The contact of a centre that went inside (a far too deep penetration): pushed out through
    /// the nearest edge.
    fn pushed_out(&self) -> Contact {
        let (shape, c) = (self.shape, self.c);
        let (k, proj) = (0..shape.edges.len())
            .map(|k| (k, shape.edges[k].closest(&c).0))
            .min_by(|a, b| (a.1 - c).norm().total_cmp(&(b.1 - c).norm()))
            .expect("a polygon has edges");
        let d = shape.edges[k].direction;
        let normal = Vector::new(d.y, -d.x);
        Contact {
            shape: self.shape_index,
            feature: Feature::Edge(k),
            point: proj + self.offset,
            normal,
            depth: self.r + (proj - c).norm(),
        }
    }

    /// Appends to `found` the contacts with the vertices both of whose edges voted for them.
    fn vertex_contacts(&self, votes: &[(usize, u8)], found: &mut Vec<Contact>) {
        let c = self.c;
        for &(v, count) in votes.iter() {
            if count < 2 {
                continue;
            }
            let p = self.shape.polygon[v];
            let dist = (p - c).norm();
            if dist > 1e-12 {
                found.push(Contact {
                    shape: self.shape_index,
                    feature: Feature::Vertex(v),
                    point: p + self.offset,
                    normal: (c - p) / dist,
                    depth: self.r - dist,
                });
            }
        }
    }
}

/// Counts an edge's vote for vertex `v` as its closest feature. Vertex v is voted for by edges
/// v − 1 and v only, which come one after the other in index order (edge n − 1 and edge 0, last
/// and first, for vertex 0): its vote is the last one, or the first.
fn vote(votes: &mut Vec<(usize, u8)>, v: usize) {
    let slot = match votes.last() {
        Some((x, _)) if *x == v => votes.len().checked_sub(1),
        _ => votes.first().filter(|(x, _)| *x == v).map(|_| 0),
    };
    match slot {
        Some(s) => votes[s].1 += 1,
        None => votes.push((v, 1)),
    }
}

impl crate::scene::material::Patch for Contact {
    fn depth(&self) -> f64 {
        self.depth
    }
    fn facing(&self, other: &Self) -> f64 {
        self.normal.dot(&other.normal)
    }
}

/// The force the surface exerts on the roller at one contact \[N\]: normal penalty force that
/// never pulls, plus the regularised rolling resistance. `v_rel` is the roller centre's velocity
/// relative to the solid. Returns (force, normal force magnitude).
pub fn contact_force(c: &Contact, m: &Material, v_rel: Vector) -> (Vector, f64) {
    let f_n = m.normal_force(c.depth, -v_rel.dot(&c.normal));
    let t = Vector::new(c.normal.y, -c.normal.x);
    let f_t = -m.friction * f_n * rolling_slip(v_rel.dot(&t));
    (c.normal * f_n + t * f_t, f_n)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::{pt, vec2};
    use crate::scene::rect;
    use parry2d_f64::na::Isometry2;
    use parry2d_f64::query::PointQueryWithLocation;
    use parry2d_f64::shape::{Ball, ConvexPolygon, Segment, SegmentPointLocation};
    use proptest::prelude::*;

    proptest! {
        /// The edge projection is parry's, to the bit: point and location.
        #[test]
        fn projection_is_parrys(a in (-1.0f64..1.0, -1.0f64..1.0), b in (-1.0f64..1.0, -1.0f64..1.0),
                                p in (-2.0f64..2.0, -2.0f64..2.0)) {
            let (a, b, p) = (pt(a.0, a.1), pt(b.0, b.1), pt(p.0, p.1));
            prop_assume!(a != b);
            let (ours, on) = Edge::new(a, b).closest(&p);
            let (theirs, loc) = Segment::new(a, b).project_local_point_and_get_location(&p, false);
            prop_assert_eq!((ours.x.to_bits(), ours.y.to_bits()), (theirs.point.x.to_bits(), theirs.point.y.to_bits()));
            let same = match (on, loc) {
                (On::Interior, SegmentPointLocation::OnEdge(_)) => true,
                (On::End(i), SegmentPointLocation::OnVertex(j)) => u32::from(i) == j,
                _ => false,
            };
            prop_assert!(same, "{:?} vs {:?}", on, loc);
        }
    }

    fn square() -> ContactShape {
        ContactShape::new(&Solid {
            polygon: rect(0.0, 0.0, 1.0, 1.0),
            material: Material::WOOD,
            hand_held: None,
        })
    }

    fn contacts(s: &ContactShape, c: Point, r: f64) -> Vec<Contact> {
        let mut v = Vec::new();
        roller_contacts(0, s, Vector::zeros(), c, r, &mut Scratch::default(), &mut v);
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
        // Pin the sign convention against parry's own contact query, with the ball as the second
        // shape: the order whose convention checks out (with the ball first, parry 0.25 reads a
        // 1 mm penetration of a half-space as 39 mm).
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

    /// A roller pressed 0.1 mm into a dome, or into a valley, feels k·δ whatever the facets:
    /// 5000 of 0.04 mm push back as 50 of 4 mm do, and as the true circle would. (Inside a valley
    /// every facet near the roller has it in front of its face; without merging one patch's
    /// contacts, their forces would add up with the number of facets.)
    #[test]
    fn the_force_does_not_depend_on_the_facets() {
        use std::f64::consts::PI;
        let m = Material { stiffness: 1e5, damping: 0.0, friction: 0.0 };
        let (r, depth) = (0.02, 1e-4);
        for n in [50usize, 500, 5000, 20_000] {
            // The dome: a half disc of radius 0.06; the roller above its top, between two vertices.
            let dome: Vec<Point> =
                (0..=n).map(|k| pt(0.16, 0.0) + crate::math::unit(PI * k as f64 / n as f64) * 0.06).collect();
            let a = PI * (n / 2) as f64 / n as f64 + 0.3 * PI / n as f64;
            let above = pt(0.16, 0.0) + crate::math::unit(a) * (0.06 + r - depth);
            // The valley: a block whose top is the bottom arc (±0.6 rad) of a circle of radius 0.08
            // centred 0.1 m up; the roller at its bottom, pressed in.
            let (rv, centre) = (0.08, pt(0.16, 0.1));
            let arc = (0..=n).map(|k| -PI / 2.0 + 0.6 - 1.2 * k as f64 / n as f64);
            let mut valley = vec![pt(0.16 - 0.08, -0.05), pt(0.16 + 0.08, -0.05)];
            valley.extend(arc.map(|a| centre + crate::math::unit(a) * rv));
            let bottom = pt(0.16, 0.1 - (rv - r + depth));
            // Over a vertex of the dome: the vertex is the contact (both its edges end there),
            // however many vertices lie within reach.
            let over = pt(0.16, 0.0) + crate::math::unit(PI * (n / 2) as f64 / n as f64) * (0.06 + r - depth);
            let v = contacts(
                &ContactShape::new(&Solid { polygon: dome.clone(), material: m, hand_held: None }),
                over,
                r,
            );
            assert_eq!(v.len(), 1, "dome, {n} facets, over a vertex");
            assert_eq!(v[0].feature, Feature::Vertex(n / 2));
            assert!((v[0].depth - depth).abs() < 1e-12);
            for (what, polygon, c, sag_r) in [("dome", dome, above, 0.06), ("valley", valley, bottom, rv)] {
                let shape = ContactShape::new(&Solid { polygon, material: m, hand_held: None });
                let v = contacts(&shape, c, r);
                assert_eq!(v.len(), 1, "{what}, {n} facets: {} contacts", v.len());
                let (f, _) = contact_force(&v[0], &m, Vector::zeros());
                // Between vertices the facet lies inside the circle by up to its sagitta.
                let step = if what == "dome" { PI / n as f64 } else { 1.2 / n as f64 };
                let sagitta = sag_r * (1.0 - (step / 2.0).cos());
                let (lo, hi) = (10.0 - 1e5 * sagitta - 1e-6, 10.0 + 1e5 * sagitta + 1e-6);
                assert!(f.norm() >= lo && f.norm() <= hi, "{what}, {n} facets: {} N", f.norm());
            }
        }
    }
}
