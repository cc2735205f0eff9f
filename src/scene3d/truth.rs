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
//! - **creases** (straight segments; a curved crease in [`SEGMENTS`](super::geometry::SEGMENTS)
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
//!   - spheres: the circle where the table cuts them, concave, dihedral 180° − θ as above (a
//!     dome cut at its equator: 90°); a sphere resting on or above the table: none;
//!   - pieces of a crease strictly inside another object (deeper than 0.1 µm) are cut away;
//!     where objects meet each other no new crease is made, and a crease lying on another
//!     object's face is kept. The table's own rim is not listed (no sweep reaches it).

use super::geometry::{cut_latitude, world_mesh, z_to, SEGMENTS};
use super::{Axis, Scene3d, Shape3d, Solid3d, Table3d};
use crate::map::CornerKind;
use crate::map3d::{SurfaceTruth, TrueCrease};
use crate::math::{Point3, Vector3};
use parry3d_f64::query::Ray;
use std::collections::HashMap;
use std::f64::consts::TAU;

/// Faces that turn less than this are one smooth surface \[deg\].
pub const MIN_CREASE_DEG: f64 = 15.0;
/// How close to the table top a vertex lies to count as on it \[m\].
const ON_TABLE: f64 = 1e-9;
/// How deep inside another object a point must be to be buried \[m\].
const BURIED: f64 = 1e-7;
/// The length of the pieces a crease is checked in for burial \[m\].
const CLIP_STEP: f64 = 1e-3;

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

fn crease(kind: CornerKind, a: Point3, b: Point3, dihedral_deg: f64) -> TrueCrease {
    TrueCrease { kind, a, b, dihedral_deg }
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
            Shape3d::Sphere { center, radius } => sphere_creases(center, *radius),
            shape => {
                let (v, t) = world_mesh(shape);
                mesh_creases(&v, &t)
            }
        };
        // Solid i + 1 is object i (the table is solid 0).
        let others: Vec<&Solid3d> =
            solids.iter().enumerate().filter(|&(k, _)| k != 0 && k != i + 1).map(|(_, s)| s).collect();
        for c in own {
            for (a, b) in clip(&c.a, &c.b, &others) {
                out.push(TrueCrease { a, b, ..c });
            }
        }
    }
    out
}

/// The creases of a closed polyhedral mesh standing on (or above) the table.
pub fn mesh_creases(v: &[Point3], t: &[[u32; 3]]) -> Vec<TrueCrease> {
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
    let mut segs: Vec<(u32, u32, CornerKind, f64)> = Vec::new();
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
                        segs.push((a, b, CornerKind::Concave, d));
                    }
                }
                (false, false) if on_table => {
                    // An edge the object rests on: each face meets the table.
                    for side in [k, u] {
                        if let Some(d) = junction(&normals[side]) {
                            segs.push((a, b, CornerKind::Concave, d));
                        }
                    }
                }
                (false, false) => {
                    let turn = normals[k].dot(&normals[u]).clamp(-1.0, 1.0).acos().to_degrees();
                    if turn >= MIN_CREASE_DEG {
                        let far = t[u].iter().copied().find(|&q| q != a && q != b).unwrap_or(a);
                        let below = normals[k].dot(&(v[far as usize] - v[a as usize])) < 0.0;
                        let kind = if below { CornerKind::Convex } else { CornerKind::Concave };
                        segs.push((a, b, kind, 180.0 - turn));
                    }
                }
            }
        }
    }
    join_collinear(v, segs)
}

/// Joins crease pieces that continue each other (same kind and dihedral, collinear, meeting at
/// a vertex no other crease piece of theirs reaches).
fn join_collinear(v: &[Point3], mut segs: Vec<(u32, u32, CornerKind, f64)>) -> Vec<TrueCrease> {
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
            let ends = |s: (u32, u32, CornerKind, f64)| if s.0 == q { s.1 } else { s.0 };
            let (ei, ej) = (ends(si), ends(sj));
            let (p, a, b) = (v[q as usize], v[ei as usize], v[ej as usize]);
            let (da, db) = ((a - p).normalize(), (b - p).normalize());
            (same && da.dot(&db) < -1.0 + 1e-12).then_some((i, j, ei, ej))
        });
        let Some((i, j, ei, ej)) = joinable else { break };
        let merged = (ei, ej, segs[i].2, segs[i].3);
        let (hi, lo) = (i.max(j), i.min(j));
        segs.swap_remove(hi);
        segs[lo] = merged;
    }
    segs.into_iter().map(|(a, b, k, d)| crease(k, v[a as usize], v[b as usize], d)).collect()
}

/// A circle of crease: chords between the points the drawing mesh uses.
fn circle(
    center: &Point3,
    axis: Axis,
    radius: f64,
    z: f64,
    kind: CornerKind,
    dihedral: f64,
) -> Vec<TrueCrease> {
    let rot = z_to(axis);
    let p = |i: usize| {
        let a = TAU * (i % SEGMENTS) as f64 / SEGMENTS as f64;
        center + rot * Vector3::new(radius * a.cos(), radius * a.sin(), z)
    };
    (0..SEGMENTS).map(|i| crease(kind, p(i), p(i + 1), dihedral)).collect()
}

fn cylinder_creases(c: &Point3, r: f64, h: f64, axis: Axis) -> Vec<TrueCrease> {
    let mut out = circle(c, axis, r, 0.5 * h, CornerKind::Convex, 90.0);
    let standing_on_table = axis == Axis::Z && c.z - 0.5 * h <= ON_TABLE;
    let foot = if standing_on_table { CornerKind::Concave } else { CornerKind::Convex };
    out.extend(circle(c, axis, r, -0.5 * h, foot, 90.0));
    out
}

fn sphere_creases(c: &Point3, r: f64) -> Vec<TrueCrease> {
    let b0 = cut_latitude(c, r);
    if c.z >= r || c.z <= -r {
        return Vec::new();
    }
    // The sphere's outward normal at the cut: (cos b0 · radial, sin b0) with sin b0 = −c.z / r.
    let n = Vector3::new(b0.cos(), 0.0, b0.sin());
    match junction(&n) {
        Some(d) => circle(c, Axis::Z, r * b0.cos(), -c.z, CornerKind::Concave, d),
        None => Vec::new(),
    }
}

/// The pieces of the segment ab not buried in any of `others`.
fn clip(a: &Point3, b: &Point3, others: &[&Solid3d]) -> Vec<(Point3, Point3)> {
    let (lo, hi) = (a.inf(b), a.sup(b));
    let near: Vec<&Solid3d> = others
        .iter()
        .copied()
        .filter(|s| {
            let bb = s.shape.compute_aabb(&s.pose);
            (0..3).all(|d| bb.mins[d] <= hi[d] && lo[d] <= bb.maxs[d])
        })
        .collect();
    if near.is_empty() {
        return vec![(*a, *b)];
    }
    let buried = |t: f64| {
        let p = a + (b - a) * t;
        near.iter().any(|s| {
            let proj = s.shape.project_point(&s.pose, &p, false);
            proj.is_inside && (proj.point - p).norm() > BURIED
        })
    };
    let n = (((b - a).norm() / CLIP_STEP).ceil() as usize).max(1);
    let mut out = Vec::new();
    let mut start = (!buried(0.0)).then_some(0.0);
    let mut prev = (0.0, buried(0.0));
    for k in 1..=n {
        let t = k as f64 / n as f64;
        let now = buried(t);
        if now != prev.1 {
            // Bisect the change between prev.0 and t.
            let (mut l, mut r) = (prev.0, t);
            for _ in 0..40 {
                let m = 0.5 * (l + r);
                if buried(m) == prev.1 {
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
