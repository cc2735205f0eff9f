//! The true surface of a 3D scene for the evaluation: [`SurfaceTruth`] for [`Scene3d`] (and,
//! built once for many queries, for [`Truth3d`]).
//!
//! The surface is the boundary of the union of the table's slab and the objects. The rules:
//! - **distance**: outside every solid, the least parry3d distance to a solid (exact). Inside
//!   one or more solids (a contact point dented into a face), the largest of the distances to
//!   the boundaries of the solids that hold the point: exact when one solid holds it and its
//!   nearest boundary point is not buried in another solid, else a lower bound (a point deep
//!   in two overlapping objects, or near an object's face that rests on the table).
//! - **height**: a ray cast straight down from above every solid; the highest hit. 0 on the
//!   bare table, `None` off the table rectangle.
//! - **creases** (straight segments; a curved crease in `SEGMENTS` (48)
//!   chords):
//!   - box, prism, convex and mesh objects: every edge of their triangulation whose two faces'
//!     normals turn by at least 15° (the mapper's `min_turn`), convex or concave as the
//!     faces fold, dihedral = 180° − that turn (collinear pieces of one edge joined);
//!   - object–table junctions: where a face meets the table top along z = 0, a concave crease
//!     of dihedral 180° − θ, θ the angle between the face's outward normal and +z (a wall:
//!     90°; a face sloped 45°: 135°), listed only when the two meet at an angle of at least 15°
//!     (15° ≤ θ ≤ 165°): a face tangent to the table (θ → 180°, a lying cylinder) or nearly
//!     flush with it (θ → 0) makes none. The object's own edges there, against the table, are
//!     not creases of the union;
//!   - cylinders: their rims (convex, 90°), a standing cylinder's foot (concave, 90°); a lying
//!     one touches the table tangentially: no crease there;
//!   - spheres: none. Where the table cuts one, its face curves into the junction: a ball
//!     cannot enter it, and the face has no straight run whose extension would place it, so
//!     the mapper does not report it (`map3d::fuse`'s curved-face rule, as for the cusp under
//!     a lying cylinder); docs/scan-3d.md has `dome3d` crease-free;
//!   - pieces of a crease buried in another object are cut away: where a point 1 µm out from
//!     the crease (along the mean of its two faces' outward normals) is inside another object
//!     (a foot under a neighbour, an edge inside it). Where objects meet each other no new
//!     crease is made, and an edge flush with a neighbour's face (two boxes of one height side
//!     by side) is kept. The table's own rim is not listed (no sweep reaches it).

use super::geometry::{world_mesh, z_to, SEGMENTS};
use super::{Axis, Scene3d, Shape3d, Solid3d, Table3d};
use crate::map::CornerKind;
use crate::map3d::{SurfaceTruth, TrueCrease};
use crate::math::{Point3, Vector3};
use parry3d_f64::query::Ray;
use std::collections::HashMap;
use std::f64::consts::TAU;

/// A crease piece under construction: vertex indices, kind, dihedral \[deg\], the two faces'
/// outward normals, and (for an object's own edge between two of its faces) the two faces'
/// directions away from the edge within them.
type Seg = (u32, u32, CornerKind, f64, Vector3, Vector3, Option<[Vector3; 2]>);

/// Faces that turn less than this are one smooth surface \[deg\].
pub const MIN_CREASE_DEG: f64 = 15.0;
/// How close to the table top a vertex lies to count as on it \[m\].
const ON_TABLE: f64 = 1e-9;
/// How far out from a crease (along the mean of its faces' normals) the point tested for burial
/// lies \[m\].
const PROBE: f64 = 1e-6;
/// The length of the pieces a crease is checked in for burial \[m\].
const CLIP_STEP: f64 = 1e-3;
/// How far into a face from its edge the points tested for a junction lie \[m\].
const JUNCTION_STEP: f64 = 2e-4;

/// A scene's true surface made once: its solids and creases, for many queries.
#[derive(Clone, Debug)]
pub struct Truth3d {
    /// The solids, table first ([`Scene3d::solids`]).
    pub solids: Vec<Solid3d>,
    /// The table rectangle.
    pub table: Table3d,
    /// The creases ([`Scene3d::creases`] rules).
    pub creases: Vec<TrueCrease>,
    /// A height above every solid \[m\].
    z_top: f64,
}

impl Scene3d {
    /// The true surface, built once (cheaper than the [`SurfaceTruth`] methods on the scene,
    /// which build it at every call).
    pub fn truth(&self) -> Truth3d {
        let solids = self.solids();
        let creases = creases_of(self, &solids);
        let z_top = solids.iter().map(|s| s.shape.compute_aabb(&s.pose).maxs.z).fold(0.0, f64::max) + 1.0;
        Truth3d { solids, table: self.table.clone(), creases, z_top }
    }

    /// Every crease of the surface (see the module's rules).
    pub fn creases(&self) -> Vec<TrueCrease> {
        creases_of(self, &self.solids())
    }
}

impl SurfaceTruth for Truth3d {
    fn distance(&self, p: &Point3) -> f64 {
        let mut outside = f64::INFINITY;
        let mut inside: Option<f64> = None;
        for s in &self.solids {
            let proj = s.shape.project_point(&s.pose, p, false);
            let d = (proj.point - p).norm();
            if proj.is_inside {
                inside = Some(inside.map_or(d, |x: f64| x.max(d)));
            } else {
                outside = outside.min(d);
            }
        }
        inside.unwrap_or(outside)
    }

    fn height(&self, x: f64, y: f64) -> Option<f64> {
        let t = &self.table;
        if !(x >= t.x_min && x <= t.x_max && y >= t.y_min && y <= t.y_max) {
            return None;
        }
        let ray = Ray::new(Point3::new(x, y, self.z_top), -Vector3::z());
        let max_toi = self.z_top + 1.0;
        let hit = self
            .solids
            .iter()
            .filter_map(|s| s.shape.cast_ray(&s.pose, &ray, max_toi, true))
            .fold(None, |m: Option<f64>, toi| Some(m.map_or(toi, |m| m.min(toi))));
        Some(hit.map_or(0.0, |toi| self.z_top - toi))
    }

    fn creases(&self) -> Vec<TrueCrease> {
        self.creases.clone()
    }
}

/// Builds the truth at every call: for a few queries; use [`Scene3d::truth`] for many.
impl SurfaceTruth for Scene3d {
    fn distance(&self, p: &Point3) -> f64 {
        self.truth().distance(p)
    }

    fn height(&self, x: f64, y: f64) -> Option<f64> {
        self.truth().height(x, y)
    }

    fn creases(&self) -> Vec<TrueCrease> {
        Scene3d::creases(self)
    }
}

/// A crease while it is made: with the mean of its two faces' outward normals (`out`), the side
/// from which it is tested for burial, and for an object's own edge its two faces (outward
/// normal, direction away from the edge within the face), from which a buried edge may make a
/// junction with a neighbour ([`junctions`]).
#[derive(Clone, Copy, Debug)]
struct Piece {
    crease: TrueCrease,
    out: Vector3,
    faces: Option<[(Vector3, Vector3); 2]>,
}

fn piece(kind: CornerKind, a: Point3, b: Point3, dihedral_deg: f64, n1: &Vector3, n2: &Vector3) -> Piece {
    let out = (n1 + n2).try_normalize(1e-12).unwrap_or(*n1);
    Piece { crease: TrueCrease { kind, a, b, dihedral_deg }, out, faces: None }
}

/// The junction of a face (outward normal `n`) with the table top, if it is a crease.
fn junction(n: &Vector3) -> Option<f64> {
    let theta = n.z.clamp(-1.0, 1.0).acos().to_degrees();
    (MIN_CREASE_DEG..=180.0 - MIN_CREASE_DEG).contains(&theta).then_some(180.0 - theta)
}

fn creases_of(scene: &Scene3d, solids: &[Solid3d]) -> Vec<TrueCrease> {
    let mut out = Vec::new();
    for (i, o) in scene.objects.iter().enumerate() {
        let own = match &o.shape {
            Shape3d::Cylinder { center, radius, height, axis } => {
                cylinder_creases(center, *radius, *height, *axis)
            }
            // Its face curves into the table: no crease (see the module doc).
            Shape3d::Sphere { .. } => Vec::new(),
            shape => {
                let (v, t) = world_mesh(shape);
                mesh_creases(&v, &t)
            }
        };
        // Solid i + 1 is object i (the table is solid 0).
        let others: Vec<&Solid3d> =
            solids.iter().enumerate().filter(|&(k, _)| k != 0 && k != i + 1).map(|(_, s)| s).collect();
        for p in own {
            for (a, b) in clip(&p, &others) {
                out.push(TrueCrease { a, b, ..p.crease });
            }
            out.extend(junctions(&p, &others));
        }
    }
    out
}

/// The creases of a closed polyhedral mesh standing on (or above) the table.
fn mesh_creases(v: &[Point3], t: &[[u32; 3]]) -> Vec<Piece> {
    let normals: Vec<Vector3> = t
        .iter()
        .map(|f| {
            let [a, b, c] = f.map(|i| v[i as usize]);
            (b - a).cross(&(c - a)).normalize()
        })
        .collect();
    let low = |i: u32| v[i as usize].z <= ON_TABLE;
    let bottom: Vec<bool> =
        t.iter().zip(&normals).map(|(f, n)| f.iter().all(|&i| low(i)) && n.z < -1.0 + 1e-9).collect();
    let mut edges: HashMap<(u32, u32), usize> = HashMap::with_capacity(3 * t.len());
    for (k, f) in t.iter().enumerate() {
        for e in 0..3 {
            edges.insert((f[e], f[(e + 1) % 3]), k);
        }
    }
    let mut segs: Vec<Seg> = Vec::new();
    let up = Vector3::z();
    for (k, f) in t.iter().enumerate() {
        for e in 0..3 {
            let (a, b) = (f[e], f[(e + 1) % 3]);
            let Some(&u) = edges.get(&(b, a)) else { continue };
            if a > b {
                continue; // each edge once
            }
            let on_table = low(a) && low(b);
            match (bottom[k], bottom[u]) {
                (true, true) => {}
                (true, false) | (false, true) => {
                    let side = if bottom[k] { u } else { k };
                    if let Some(d) = junction(&normals[side]) {
                        segs.push((a, b, CornerKind::Concave, d, normals[side], up, None));
                    }
                }
                (false, false) if on_table => {
                    // An edge the object rests on: each face meets the table.
                    for side in [k, u] {
                        if let Some(d) = junction(&normals[side]) {
                            segs.push((a, b, CornerKind::Concave, d, normals[side], up, None));
                        }
                    }
                }
                (false, false) => {
                    let turn = normals[k].dot(&normals[u]).clamp(-1.0, 1.0).acos().to_degrees();
                    let far = |f: usize| t[f].iter().copied().find(|&q| q != a && q != b).unwrap_or(a);
                    // Within face f, away from the edge: towards its third vertex, square to the edge.
                    let inward = |f: usize| {
                        let e = (v[b as usize] - v[a as usize]).normalize();
                        let w = v[far(f) as usize] - v[a as usize];
                        (w - e * e.dot(&w)).try_normalize(1e-12).unwrap_or_else(Vector3::zeros)
                    };
                    let faces = Some([inward(k), inward(u)]);
                    if turn >= MIN_CREASE_DEG {
                        let below = normals[k].dot(&(v[far(u) as usize] - v[a as usize])) < 0.0;
                        let kind = if below { CornerKind::Convex } else { CornerKind::Concave };
                        segs.push((a, b, kind, 180.0 - turn, normals[k], normals[u], faces));
                    }
                }
            }
        }
    }
    join_collinear(v, segs)
}

/// Joins crease pieces that continue each other (same kind and dihedral, collinear, meeting at
/// a vertex no other crease piece of theirs reaches).
fn join_collinear(v: &[Point3], mut segs: Vec<Seg>) -> Vec<Piece> {
    loop {
        let mut at: HashMap<u32, Vec<usize>> = HashMap::new();
        for (k, s) in segs.iter().enumerate() {
            at.entry(s.0).or_default().push(k);
            at.entry(s.1).or_default().push(k);
        }
        let joinable = at.iter().find_map(|(&q, list)| {
            let [i, j] = list[..] else { return None };
            let (si, sj) = (segs[i], segs[j]);
            let same = si.2 == sj.2 && (si.3 - sj.3).abs() < 1e-9;
            let ends = |s: Seg| if s.0 == q { s.1 } else { s.0 };
            let (ei, ej) = (ends(si), ends(sj));
            let (p, a, b) = (v[q as usize], v[ei as usize], v[ej as usize]);
            let (da, db) = ((a - p).normalize(), (b - p).normalize());
            (same && da.dot(&db) < -1.0 + 1e-12).then_some((i, j, ei, ej))
        });
        let Some((i, j, ei, ej)) = joinable else { break };
        let merged = (ei, ej, segs[i].2, segs[i].3, segs[i].4, segs[i].5, segs[i].6);
        let (hi, lo) = (i.max(j), i.min(j));
        segs.swap_remove(hi);
        segs[lo] = merged;
    }
    segs.into_iter()
        .map(|(a, b, k, d, n1, n2, dirs)| Piece {
            faces: dirs.map(|[d1, d2]| [(n1, d1), (n2, d2)]),
            ..piece(k, v[a as usize], v[b as usize], d, &n1, &n2)
        })
        .collect()
}

/// A circle of crease: chords between the points the drawing mesh uses. The faces' normals at
/// a point: `(radial, axial)` components of each, in the circle's frame.
fn circle(
    center: &Point3,
    axis: Axis,
    radius: f64,
    z: f64,
    kind: CornerKind,
    dihedral: f64,
    normals: [[f64; 2]; 2],
) -> Vec<Piece> {
    let rot = z_to(axis);
    let angle = |i: usize| TAU * (i % SEGMENTS) as f64 / SEGMENTS as f64;
    let p = |i: usize| center + rot * Vector3::new(radius * angle(i).cos(), radius * angle(i).sin(), z);
    let n = |i: usize, k: usize| {
        let a = angle(i) + 0.5 * TAU / SEGMENTS as f64;
        rot * Vector3::new(normals[k][0] * a.cos(), normals[k][0] * a.sin(), normals[k][1])
    };
    (0..SEGMENTS).map(|i| piece(kind, p(i), p(i + 1), dihedral, &n(i, 0), &n(i, 1))).collect()
}

fn cylinder_creases(c: &Point3, r: f64, h: f64, axis: Axis) -> Vec<Piece> {
    let mut out = circle(c, axis, r, 0.5 * h, CornerKind::Convex, 90.0, [[1.0, 0.0], [0.0, 1.0]]);
    let standing_on_table = axis == Axis::Z && c.z - 0.5 * h <= ON_TABLE;
    // A standing cylinder's foot: its side and the table (+z); else its bottom rim.
    let (foot, cap) = if standing_on_table { (CornerKind::Concave, 1.0) } else { (CornerKind::Convex, -1.0) };
    out.extend(circle(c, axis, r, -0.5 * h, foot, 90.0, [[1.0, 0.0], [0.0, cap]]));
    out
}

/// The solids of `others` whose boxes come near the segment a–b.
fn near<'s>(a: &Point3, b: &Point3, others: &[&'s Solid3d]) -> Vec<&'s Solid3d> {
    let (lo, hi) = (a.inf(b) - Vector3::repeat(JUNCTION_STEP), a.sup(b) + Vector3::repeat(JUNCTION_STEP));
    others
        .iter()
        .copied()
        .filter(|s| {
            let bb = s.shape.compute_aabb(&s.pose);
            (0..3).all(|d| bb.mins[d] <= hi[d] && lo[d] <= bb.maxs[d])
        })
        .collect()
}

/// The runs of the segment a–b where `keep` (of the parameter t in 0 … 1) holds: checked every
/// [`CLIP_STEP`], the changes found by bisection.
fn runs(a: &Point3, b: &Point3, keep: impl Fn(f64) -> bool) -> Vec<(Point3, Point3)> {
    let n = (((b - a).norm() / CLIP_STEP).ceil() as usize).max(1);
    let mut out = Vec::new();
    let mut start = keep(0.0).then_some(0.0);
    let mut prev = (0.0, keep(0.0));
    for k in 1..=n {
        let t = k as f64 / n as f64;
        let now = keep(t);
        if now != prev.1 {
            // Bisect the change between prev.0 and t.
            let (mut l, mut r) = (prev.0, t);
            for _ in 0..40 {
                let m = 0.5 * (l + r);
                if keep(m) == prev.1 {
                    l = m;
                } else {
                    r = m;
                }
            }
            let edge = 0.5 * (l + r);
            match start.take() {
                Some(s) => out.push((s, edge)),
                None => start = Some(edge),
            }
        }
        prev = (t, now);
    }
    if let Some(s) = start {
        out.push((s, 1.0));
    }
    out.into_iter().filter(|(s, e)| e > s).map(|(s, e)| (a + (b - a) * s, a + (b - a) * e)).collect()
}

/// The pieces of a crease not buried in any of `others`: where a point [`PROBE`] out from it
/// (along the mean of its faces' normals) is inside another solid, it is not on the union's
/// surface.
fn clip(piece: &Piece, others: &[&Solid3d]) -> Vec<(Point3, Point3)> {
    let (a, b) = (&piece.crease.a, &piece.crease.b);
    let near = near(a, b, others);
    if near.is_empty() {
        return vec![(*a, *b)];
    }
    runs(a, b, |t| {
        let p = a + (b - a) * t + piece.out * PROBE;
        !near.iter().any(|s| s.shape.contains_point(&s.pose, &p))
    })
}

/// The creases an object's own edge makes with a neighbour it is buried against: where one of
/// its faces (i) stays on the surface and the other (j) lies flush on a neighbour's boundary (a
/// step's wall against the next step, a block's bottom on another's top), the surface turns
/// from face i to the neighbour's face, whose outward normal is −n_j there. Concave when that
/// normal leans over face i, convex else; none when the turn is under [`MIN_CREASE_DEG`].
/// (Neighbours that cut into a face at an angle, not flush, make creases this does not list.)
fn junctions(piece: &Piece, others: &[&Solid3d]) -> Vec<TrueCrease> {
    let Some(faces) = piece.faces else { return Vec::new() };
    let (a, b) = (&piece.crease.a, &piece.crease.b);
    let near = near(a, b, others);
    if near.is_empty() {
        return Vec::new();
    }
    let inside = |p: &Point3| near.iter().any(|s| s.shape.contains_point(&s.pose, p));
    let on_boundary = |p: &Point3| near.iter().any(|s| s.shape.distance_to_point(&s.pose, p, false) <= PROBE);
    let mut out = Vec::new();
    for (i, j) in [(0, 1), (1, 0)] {
        let ((ni, di), (nj, dj)) = (faces[i], faces[j]);
        let neighbour = -nj;
        let turn = ni.dot(&neighbour).clamp(-1.0, 1.0).acos().to_degrees();
        if turn < MIN_CREASE_DEG {
            continue;
        }
        let kind = if di.dot(&neighbour) > 0.0 { CornerKind::Concave } else { CornerKind::Convex };
        let keep = |t: f64| {
            let p = a + (b - a) * t;
            inside(&(p + piece.out * PROBE))
                && !inside(&(p + di * JUNCTION_STEP + ni * PROBE))
                && on_boundary(&(p + dj * JUNCTION_STEP))
                && inside(&(p + dj * JUNCTION_STEP + nj * PROBE))
        };
        for (a, b) in runs(a, b, keep) {
            out.push(TrueCrease { kind, a, b, dihedral_deg: 180.0 - turn });
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::Material;
    use crate::scene3d::{builtin3d, Object3d};
    use proptest::prelude::*;

    fn table() -> Table3d {
        Table3d { x_min: -0.3, x_max: 1.0, y_min: -0.3, y_max: 0.3, material: Material::WOOD }
    }

    fn scene_of(shapes: Vec<Shape3d>) -> Scene3d {
        let objects = shapes
            .into_iter()
            .enumerate()
            .map(|(i, shape)| Object3d { name: format!("o{i}"), shape, material: Material::WOOD })
            .collect();
        Scene3d { name: "t".into(), description: String::new(), table: table(), objects, scan: None }
    }

    fn count(c: &[TrueCrease], kind: CornerKind, dihedral: f64) -> usize {
        c.iter().filter(|c| c.kind == kind && (c.dihedral_deg - dihedral).abs() < 1e-9).count()
    }

    fn len(c: &TrueCrease) -> f64 {
        (c.b - c.a).norm()
    }

    #[test]
    fn pyramid_ridges_and_feet() {
        let c = builtin3d::pyramid().creases();
        // Faces at 45°: outward normals (±1, 0, 1)/√2 and (0, ±1, 1)/√2 before the yaw. Two
        // neighbours: cos = 1/2, 60° apart, dihedral 120°. A face and the table: 45°, 135°.
        assert_eq!(c.len(), 8, "{c:#?}");
        assert_eq!(count(&c, CornerKind::Convex, 120.0), 4);
        assert_eq!(count(&c, CornerKind::Concave, 135.0), 4);
        let apex = Point3::new(0.10 + 0.08 * 2f64.sqrt(), 0.0, 0.08);
        for r in c.iter().filter(|c| c.kind == CornerKind::Convex) {
            let top = if r.a.z > r.b.z { r.a } else { r.b };
            assert!((top - apex).norm() < 1e-12);
            // Ridge: from the apex to a base corner 0.08·√2 away, 0.08 down.
            assert!((len(r) - (0.08f64.powi(2) * 3.0).sqrt()).abs() < 1e-12);
        }
        for f in c.iter().filter(|c| c.kind == CornerKind::Concave) {
            assert!(f.a.z.abs() < 1e-12 && f.b.z.abs() < 1e-12 && (len(f) - 0.16).abs() < 1e-12);
            // Yawed 45°: the base edges run at ±45° to the sweeps (x).
            let d = (f.b - f.a).normalize();
            assert!((d.x.abs() - d.y.abs()).abs() < 1e-12);
        }
    }

    #[test]
    fn a_box_has_eight_convex_edges_and_four_feet() {
        let c = builtin3d::stool3d().creases();
        assert_eq!(c.len(), 12);
        assert_eq!(count(&c, CornerKind::Convex, 90.0), 8);
        assert_eq!(count(&c, CornerKind::Concave, 90.0), 4);
        let feet: f64 = c.iter().filter(|c| c.kind == CornerKind::Concave).map(len).sum();
        assert!((feet - 2.0 * (0.24 + 0.20)).abs() < 1e-12);
    }

    #[test]
    fn the_triangle_prism_ridge_feet_and_ends() {
        let c = builtin3d::triangle3d().creases();
        // Ridge: the sides' normals (±sin 60°, 0, cos 60°) are 120° apart: dihedral 60°. Each
        // side meets the table with its normal 60° from +z: 120°. The end caps: 90°.
        assert_eq!(count(&c, CornerKind::Convex, 60.0), 1);
        assert_eq!(count(&c, CornerKind::Concave, 120.0), 2);
        assert_eq!(count(&c, CornerKind::Convex, 90.0), 4);
        assert_eq!(count(&c, CornerKind::Concave, 90.0), 2);
        assert_eq!(c.len(), 9);
    }

    #[test]
    fn an_l_shaped_prism_has_a_concave_inner_edge_and_two_heights() {
        // Steps: 0.2 long x 0.1 high, then 0.1 long x 0.2 high at its back (x from 0.1 to 0.2).
        let l = vec![[0.1, 0.0], [0.3, 0.0], [0.3, 0.1], [0.2, 0.1], [0.2, 0.2], [0.1, 0.2]];
        let s = scene_of(vec![Shape3d::Prism { profile: l, y_min: -0.1, y_max: 0.1 }]);
        let t = s.truth();
        assert!((t.height(0.25, 0.0).unwrap() - 0.1).abs() < 1e-12);
        assert!((t.height(0.15, 0.05).unwrap() - 0.2).abs() < 1e-12);
        assert!((t.distance(&Point3::new(0.25, 0.0, 0.13)) - 0.03).abs() < 1e-12);
        let c = t.creases();
        let inner: Vec<&TrueCrease> =
            c.iter().filter(|c| c.kind == CornerKind::Concave && c.a.z > 0.05).collect();
        assert_eq!(inner.len(), 1, "{inner:#?}");
        let e = inner[0];
        assert!((e.dihedral_deg - 90.0).abs() < 1e-9);
        assert!((e.a.x - 0.2).abs() < 1e-12 && (e.a.z - 0.1).abs() < 1e-12 && (len(e) - 0.2).abs() < 1e-12);
        // Convex and 0.2 m long: the three edges along y at (0.3, 0.1), (0.2, 0.2), (0.1, 0.2),
        // and the back wall's (x = 0.1, 0.2 high) two end-cap edges.
        assert_eq!(
            c.iter().filter(|c| c.kind == CornerKind::Convex && (len(c) - 0.2).abs() < 1e-12).count(),
            5
        );
        // Feet: the front and back walls, the two end caps.
        assert_eq!(c.iter().filter(|c| c.kind == CornerKind::Concave && c.a.z.abs() < 1e-12).count(), 4);
    }

    #[test]
    fn a_sphere_makes_no_crease_cut_or_resting() {
        assert!(builtin3d::dome3d().creases().is_empty());
        let cut =
            scene_of(vec![Shape3d::Sphere { center: Point3::new(0.2, 0.0, 0.03), radius: 0.06 }]).creases();
        assert!(cut.is_empty());
        let resting = scene_of(vec![Shape3d::Sphere { center: Point3::new(0.2, 0.0, 0.06), radius: 0.06 }]);
        assert!(resting.creases().is_empty());
    }

    #[test]
    fn cylinders_rims_and_feet() {
        let lying = Shape3d::Cylinder {
            center: Point3::new(0.2, 0.0, 0.04),
            radius: 0.04,
            height: 0.2,
            axis: Axis::Y,
        };
        let c = scene_of(vec![lying]).creases();
        assert_eq!(c.len(), 2 * SEGMENTS);
        assert_eq!(count(&c, CornerKind::Convex, 90.0), 2 * SEGMENTS, "tangent to the table: no foot");
        let standing = Shape3d::Cylinder {
            center: Point3::new(0.2, 0.0, 0.1),
            radius: 0.04,
            height: 0.2,
            axis: Axis::Z,
        };
        let c = scene_of(vec![standing]).creases();
        assert_eq!(count(&c, CornerKind::Convex, 90.0), SEGMENTS);
        assert_eq!(count(&c, CornerKind::Concave, 90.0), SEGMENTS);
        assert!(c.iter().filter(|c| c.kind == CornerKind::Concave).all(|c| c.a.z.abs() < 1e-12));
    }

    fn boxed(c: [f64; 3], size: [f64; 3]) -> Shape3d {
        Shape3d::Box { center: Point3::from(c), size: Vector3::from(size), yaw_deg: 0.0 }
    }

    fn along_y(c: &[TrueCrease], kind: CornerKind, x: f64, z: f64) -> Vec<TrueCrease> {
        let at = |p: &Point3| (p.x - x).abs() < 1e-9 && (p.z - z).abs() < 1e-9;
        c.iter().filter(|c| c.kind == kind && at(&c.a) && at(&c.b)).copied().collect()
    }

    #[test]
    fn a_step_against_the_next_makes_a_concave_crease_where_they_meet() {
        // Two steps: 3 cm high for x 0.1–0.2, 6 cm for x 0.2–0.3, 0.2 deep. The second
        // step's wall rises from the first step's top: a concave 90° crease at x = 0.2,
        // z = 0.03, its whole depth; the first step's own edge there (top–wall) and the second
        // step's foot at x = 0.2 are buried.
        let c = scene_of(vec![
            boxed([0.15, 0.0, 0.015], [0.1, 0.2, 0.03]),
            boxed([0.25, 0.0, 0.03], [0.1, 0.2, 0.06]),
        ])
        .creases();
        let inner = along_y(&c, CornerKind::Concave, 0.2, 0.03);
        assert_eq!(inner.len(), 1, "{c:#?}");
        assert!((len(&inner[0]) - 0.2).abs() < 1e-6 && (inner[0].dihedral_deg - 90.0).abs() < 1e-9);
        assert!(along_y(&c, CornerKind::Convex, 0.2, 0.03).is_empty());
        assert!(along_y(&c, CornerKind::Concave, 0.2, 0.0).is_empty());
        // Up and down: feet at x = 0.1 and 0.3, top edges at x = 0.1 (z 0.03), 0.2 and 0.3
        // (z 0.06).
        assert_eq!(along_y(&c, CornerKind::Concave, 0.1, 0.0).len(), 1);
        assert_eq!(along_y(&c, CornerKind::Concave, 0.3, 0.0).len(), 1);
        assert_eq!(along_y(&c, CornerKind::Convex, 0.2, 0.06).len(), 1);
    }

    #[test]
    fn a_block_on_a_block_has_a_concave_foot_on_the_lower_top() {
        // A 0.1 cube centred on top of a 0.2 × 0.2 × 0.05 slab: its four feet on the slab's top
        // (z = 0.05), each 0.1 long and 90°; the slab's top edges stay convex.
        let c = scene_of(vec![
            boxed([0.2, 0.0, 0.025], [0.2, 0.2, 0.05]),
            boxed([0.2, 0.0, 0.1], [0.1, 0.1, 0.1]),
        ])
        .creases();
        let feet: Vec<&TrueCrease> =
            c.iter().filter(|c| c.kind == CornerKind::Concave && (c.a.z - 0.05).abs() < 1e-9).collect();
        assert_eq!(feet.len(), 4, "{feet:#?}");
        for f in feet {
            assert!((len(f) - 0.1).abs() < 1e-6 && (f.dihedral_deg - 90.0).abs() < 1e-9, "{f:?}");
        }
        assert_eq!(along_y(&c, CornerKind::Convex, 0.1, 0.05).len(), 1);
    }

    #[test]
    fn creases_buried_in_another_object_are_cut_away() {
        let a = Shape3d::Box {
            center: Point3::new(0.2, 0.0, 0.05),
            size: Vector3::new(0.2, 0.2, 0.1),
            yaw_deg: 0.0,
        };
        let b = Shape3d::Box {
            center: Point3::new(0.3, 0.0, 0.05),
            size: Vector3::new(0.1, 0.1, 0.1),
            yaw_deg: 0.0,
        };
        let c = scene_of(vec![a, b]).creases();
        // a's front top edge (x = 0.3, z = 0.1, y from -0.1 to 0.1) runs through b's top face
        // for |y| < 0.05: there it is on b's surface, kept; a's front vertical edges stand clear.
        // b's back top edge (x = 0.25, z = 0.1) lies on a's top: kept (on the surface). a's
        // front foot (x = 0.3, z = 0) is buried in b for |y| < 0.05.
        let foot: Vec<&TrueCrease> = c
            .iter()
            .filter(|c| {
                c.kind == CornerKind::Concave && (c.a.x - 0.3).abs() < 1e-12 && (c.b.x - 0.3).abs() < 1e-12
            })
            .collect();
        assert_eq!(foot.len(), 2, "{foot:#?}");
        let kept: f64 = foot.iter().map(|c| len(c)).sum();
        assert!((kept - 0.1).abs() < 1e-9, "{kept}");
        // b's back foot (x = 0.25) is inside a for |y| < 0.05: its whole length.
        assert!(!c.iter().any(|c| c.kind == CornerKind::Concave
            && (c.a.x - 0.25).abs() < 1e-12
            && (c.b.x - 0.25).abs() < 1e-12));
    }

    #[test]
    fn height_and_distance_on_the_builtins() {
        let t = builtin3d::dome3d().truth();
        assert!((t.height(0.16, 0.0).unwrap() - 0.06).abs() < 1e-12);
        assert!(
            (t.height(0.16 + 0.03, 0.0).unwrap() - (0.06f64.powi(2) - 0.03f64.powi(2)).sqrt()).abs() < 1e-12
        );
        assert_eq!(t.height(0.5, 0.0), Some(0.0));
        assert_eq!(t.height(1.5, 0.0), None);
        assert_eq!(t.height(0.0, -0.31), None);
        assert!((t.distance(&Point3::new(0.16, 0.0, 0.10)) - 0.04).abs() < 1e-12);
        // A contact point dented 0.1 mm into the dome: 0.1 mm from the surface.
        assert!((t.distance(&Point3::new(0.16, 0.0, 0.0599)) - 1e-4).abs() < 1e-12);
        assert!((t.distance(&Point3::new(0.6, 0.1, 0.02)) - 0.02).abs() < 1e-12);
        // The SurfaceTruth of the scene itself agrees.
        let s = builtin3d::dome3d();
        assert_eq!(SurfaceTruth::height(&s, 0.16, 0.0), t.height(0.16, 0.0));
    }

    fn box_scene(size: Vector3, yaw_deg: f64, cx: f64, cy: f64) -> (Scene3d, Point3) {
        let center = Point3::new(cx, cy, 0.5 * size.z);
        (scene_of(vec![Shape3d::Box { center, size, yaw_deg }]), center)
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]

        #[test]
        fn random_boxes_height_and_surface(
            sx in 0.02..0.3f64, sy in 0.02..0.3f64, sz in 0.01..0.3f64, yaw in -180.0..180.0f64,
            cx in 0.2..0.6f64, cy in -0.05..0.05f64,
            u in -1.0..1.0f64, v in -1.0..1.0f64, face in 0usize..5,
        ) {
            let size = Vector3::new(sx, sy, sz);
            let (scene, c) = box_scene(size, yaw, cx, cy);
            let t = scene.truth();
            let rot = crate::scene3d::geometry::yaw(yaw);
            // A point in the box frame at (u, v) of the half size: inside the footprint.
            let world = |p: Vector3| c + rot * p;
            let h = 0.5 * size;
            let inside = world(Vector3::new(u * h.x * 0.999, v * h.y * 0.999, 0.0));
            prop_assert!((t.height(inside.x, inside.y).unwrap() - sz).abs() < 1e-9);
            // Beyond a side (outside the footprint by 1 mm at least): the table.
            let out = world(Vector3::new(u.signum() * (h.x + 0.001), v * h.y, 0.0));
            prop_assert!(t.height(out.x, out.y).unwrap().abs() < 1e-12);
            // A point on the top or a side face is on the surface.
            let on = match face {
                0 => Vector3::new(u * h.x, v * h.y, h.z),
                1 => Vector3::new(h.x, u * h.y, v * h.z),
                2 => Vector3::new(-h.x, u * h.y, v * h.z),
                3 => Vector3::new(u * h.x, h.y, v * h.z),
                _ => Vector3::new(u * h.x, -h.y, v * h.z),
            };
            prop_assert!(t.distance(&world(on)) < 1e-9);
            // Above the top by d: d away.
            let above = world(Vector3::new(u * h.x, v * h.y, h.z + 0.013));
            prop_assert!((t.distance(&above) - 0.013).abs() < 1e-9);
        }
    }
}
