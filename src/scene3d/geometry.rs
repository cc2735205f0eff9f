//! The shapes of a scene made solids: parry3d shapes placed in the world, and closed world-frame
//! triangulations of them (curved surfaces in [`SEGMENTS`] segments around).

use super::{Axis, Object3d, Shape3d, Solid3d, Table3d, TABLE_THICKNESS};
use crate::math::{Point3, Vector3};
use parry3d_f64::math::Isometry;
use parry3d_f64::na::{Translation3, UnitQuaternion};
use parry3d_f64::shape::{SharedShape, TriMeshFlags};
use std::f64::consts::{FRAC_PI_2, PI, TAU};

/// Segments around a cylinder's or a sphere's circles (7.5° each: below the 15° that makes a
/// crease, so their facets read as smooth).
pub const SEGMENTS: usize = 48;

/// A triangle mesh: vertices and counter-clockwise (seen from outside) triangles.
pub type Mesh = (Vec<Point3>, Vec<[u32; 3]>);

/// The flags parry's triangle meshes get: outward pseudo-normals (robust inside tests) and the
/// internal-edge fix (no bumps where flat triangles meet).
pub fn trimesh_flags() -> TriMeshFlags {
    TriMeshFlags::ORIENTED | TriMeshFlags::FIX_INTERNAL_EDGES | TriMeshFlags::HALF_EDGE_TOPOLOGY
}

/// The table's slab: top at z = 0 over the rectangle, [`TABLE_THICKNESS`] thick.
pub fn table_solid(t: &Table3d) -> Solid3d {
    let half = Vector3::new(0.5 * (t.x_max - t.x_min), 0.5 * (t.y_max - t.y_min), 0.5 * TABLE_THICKNESS);
    let pose =
        Isometry::translation(0.5 * (t.x_min + t.x_max), 0.5 * (t.y_min + t.y_max), -0.5 * TABLE_THICKNESS);
    Solid3d {
        name: "table".into(),
        shape: SharedShape::cuboid(half.x, half.y, half.z),
        pose,
        material: t.material,
        mesh: box_mesh(&half, &pose),
    }
}

/// An object as a solid: its parry3d shape and pose, its material, its world mesh.
pub fn object_solid(o: &Object3d) -> Solid3d {
    let mesh = world_mesh(&o.shape);
    let (shape, pose) = parry_shape(&o.shape, &mesh);
    Solid3d { name: o.name.clone(), shape, pose, material: o.material, mesh }
}

/// The rotation of a box turned by `yaw_deg` about +z.
pub fn yaw(yaw_deg: f64) -> UnitQuaternion<f64> {
    UnitQuaternion::from_axis_angle(&Vector3::z_axis(), yaw_deg.to_radians())
}

/// The parry3d shape of `shape` and where it sits (`mesh` is its world mesh, for the shapes
/// given by vertices).
fn parry_shape(shape: &Shape3d, mesh: &Mesh) -> (SharedShape, Isometry<f64>) {
    match shape {
        Shape3d::Box { center, size, yaw_deg } => {
            let pose = Isometry::from_parts(Translation3::from(center.coords), yaw(*yaw_deg));
            (SharedShape::cuboid(0.5 * size.x, 0.5 * size.y, 0.5 * size.z), pose)
        }
        Shape3d::Prism { profile, .. } if profile_is_convex(profile) => (hull(&mesh.0), Isometry::identity()),
        Shape3d::Convex { .. } => (hull(&mesh.0), Isometry::identity()),
        Shape3d::Prism { .. } | Shape3d::Mesh { .. } => (
            SharedShape::trimesh_with_flags(mesh.0.clone(), mesh.1.clone(), trimesh_flags())
                .unwrap_or_else(|_| SharedShape::ball(1e-9)),
            Isometry::identity(),
        ),
        Shape3d::Cylinder { center, radius, height, axis } => {
            // parry's cylinder runs along its local y.
            let rot = match axis {
                Axis::X => UnitQuaternion::from_axis_angle(&Vector3::z_axis(), -FRAC_PI_2),
                Axis::Y => UnitQuaternion::identity(),
                Axis::Z => UnitQuaternion::from_axis_angle(&Vector3::x_axis(), FRAC_PI_2),
            };
            let pose = Isometry::from_parts(Translation3::from(center.coords), rot);
            (SharedShape::cylinder(0.5 * height, *radius), pose)
        }
        Shape3d::Sphere { center, radius } => {
            (SharedShape::ball(*radius), Isometry::translation(center.x, center.y, center.z))
        }
    }
}

/// The convex hull of points validated to span a volume.
fn hull(points: &[Point3]) -> SharedShape {
    SharedShape::convex_hull(points).unwrap_or_else(|| SharedShape::ball(1e-9))
}

/// Whether a counter-clockwise profile (no collinear neighbours) is convex.
pub fn profile_is_convex(p: &[[f64; 2]]) -> bool {
    let n = p.len();
    (0..n).all(|i| cross2(p[i], p[(i + 1) % n], p[(i + 2) % n]) > 0.0)
}

fn cross2(o: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])
}

/// The closed world-frame triangulation of a shape (a sphere cut by the table: its dome closed
/// by a disc at z = 0).
pub fn world_mesh(shape: &Shape3d) -> Mesh {
    match shape {
        Shape3d::Box { center, size, yaw_deg } => {
            box_mesh(&(0.5 * size), &Isometry::from_parts(Translation3::from(center.coords), yaw(*yaw_deg)))
        }
        Shape3d::Prism { profile, y_min, y_max } => prism_mesh(profile, *y_min, *y_max),
        Shape3d::Convex { points } => match parry3d_f64::shape::ConvexPolyhedron::from_convex_hull(points) {
            Some(h) => h.to_trimesh(),
            None => (Vec::new(), Vec::new()),
        },
        Shape3d::Cylinder { center, radius, height, axis } => cylinder_mesh(center, *radius, *height, *axis),
        Shape3d::Sphere { center, radius } => dome_mesh(center, *radius),
        Shape3d::Mesh { offset, mesh, .. } => {
            let m = mesh.translated(offset);
            (m.vertices, m.triangles)
        }
    }
}

/// The lowest and highest corner of the part of a shape above the table \[m\].
pub fn shape_bounds(shape: &Shape3d) -> (Point3, Point3) {
    match shape {
        Shape3d::Box { center, size, yaw_deg } => {
            let (s, c) = yaw_deg.to_radians().sin_cos();
            let e = Vector3::new(
                0.5 * (c.abs() * size.x + s.abs() * size.y),
                0.5 * (s.abs() * size.x + c.abs() * size.y),
                0.5 * size.z,
            );
            (center - e, center + e)
        }
        Shape3d::Prism { profile, y_min, y_max } => {
            let lo = profile.iter().fold([f64::INFINITY; 2], |a, p| [a[0].min(p[0]), a[1].min(p[1])]);
            let hi = profile.iter().fold([f64::NEG_INFINITY; 2], |a, p| [a[0].max(p[0]), a[1].max(p[1])]);
            (Point3::new(lo[0], *y_min, lo[1]), Point3::new(hi[0], *y_max, hi[1]))
        }
        Shape3d::Convex { points } => points_bounds(points),
        Shape3d::Cylinder { center, radius, height, axis } => {
            let e = Vector3::repeat(*radius) + axis.unit() * (0.5 * height - radius);
            (center - e, center + e)
        }
        Shape3d::Sphere { center, radius } => {
            let r = *radius;
            let rho = if center.z >= 0.0 { r } else { (r * r - center.z * center.z).max(0.0).sqrt() };
            (
                Point3::new(center.x - rho, center.y - rho, (center.z - r).max(0.0)),
                Point3::new(center.x + rho, center.y + rho, center.z + r),
            )
        }
        Shape3d::Mesh { offset, mesh, .. } => {
            let (lo, hi) = mesh.bounds();
            (lo + offset, hi + offset)
        }
    }
}

/// The bounding box of points.
pub fn points_bounds(points: &[Point3]) -> (Point3, Point3) {
    let first = points.first().copied().unwrap_or_else(Point3::origin);
    points.iter().fold((first, first), |(lo, hi), p| (lo.inf(p), hi.sup(p)))
}

/// A box of half extents `half` placed by `pose`.
fn box_mesh(half: &Vector3, pose: &Isometry<f64>) -> Mesh {
    let v: Vec<Point3> = (0..8)
        .map(|k| {
            let s = |bit: usize| if k & bit != 0 { 1.0 } else { -1.0 };
            // Corner order: 0 (-,-,-), 1 (+,-,-), 2 (+,+,-), 3 (-,+,-), then the same at +z.
            let (sx, sy) = match k & 3 {
                0 => (-1.0, -1.0),
                1 => (1.0, -1.0),
                2 => (1.0, 1.0),
                _ => (-1.0, 1.0),
            };
            pose * Point3::new(sx * half.x, sy * half.y, s(4) * half.z)
        })
        .collect();
    let quads = [[0, 3, 2, 1], [4, 5, 6, 7], [0, 1, 5, 4], [1, 2, 6, 5], [2, 3, 7, 6], [3, 0, 4, 7]];
    (v, quads.iter().flat_map(|q| [[q[0], q[1], q[2]], [q[0], q[2], q[3]]]).collect())
}

/// A prism: the counter-clockwise (x, z) profile extruded over [y0, y1].
fn prism_mesh(profile: &[[f64; 2]], y0: f64, y1: f64) -> Mesh {
    let n = profile.len() as u32;
    let mut v: Vec<Point3> = profile.iter().map(|p| Point3::new(p[0], y0, p[1])).collect();
    v.extend(profile.iter().map(|p| Point3::new(p[0], y1, p[1])));
    let mut t = Vec::with_capacity(4 * n as usize);
    // Counter-clockwise in (x, z) faces -y (x × z = -y): the y0 cap as it comes, y1 reversed.
    for [a, b, c] in ear_clip(profile) {
        t.push([a, b, c]);
        t.push([n + a, n + c, n + b]);
    }
    for i in 0..n {
        let j = (i + 1) % n;
        t.push([i, n + i, n + j]);
        t.push([i, n + j, j]);
    }
    (v, t)
}

/// Ear clipping of a simple counter-clockwise polygon: n − 2 counter-clockwise triangles.
pub fn ear_clip(p: &[[f64; 2]]) -> Vec<[u32; 3]> {
    let mut idx: Vec<u32> = (0..p.len() as u32).collect();
    let mut out = Vec::with_capacity(p.len().saturating_sub(2));
    let at = |i: u32| p[i as usize];
    while idx.len() > 3 {
        let m = idx.len();
        let is_ear = |k: usize| {
            let (a, b, c) = (idx[(k + m - 1) % m], idx[k], idx[(k + 1) % m]);
            cross2(at(a), at(b), at(c)) > 0.0
                && idx.iter().all(|&q| {
                    q == a || q == b || q == c || {
                        let x = at(q);
                        !(cross2(at(a), at(b), x) >= 0.0
                            && cross2(at(b), at(c), x) >= 0.0
                            && cross2(at(c), at(a), x) >= 0.0)
                    }
                })
        };
        // A simple polygon always has an ear; fall back to the most convex vertex on round-off.
        let k = (0..m).find(|&k| is_ear(k)).unwrap_or_else(|| {
            (0..m)
                .max_by(|&i, &j| {
                    let turn = |k: usize| cross2(at(idx[(k + m - 1) % m]), at(idx[k]), at(idx[(k + 1) % m]));
                    turn(i).total_cmp(&turn(j))
                })
                .unwrap_or(0)
        });
        out.push([idx[(k + m - 1) % m], idx[k], idx[(k + 1) % m]]);
        idx.remove(k);
    }
    if idx.len() == 3 {
        out.push([idx[0], idx[1], idx[2]]);
    }
    out
}

/// A closed surface of revolution about +z through `center`, given its rings from bottom to
/// top as (radius, z above the centre); a ring of radius 0 is a pole.
fn revolution(center: &Point3, rings: &[(f64, f64)], rot: &UnitQuaternion<f64>) -> Mesh {
    let n = SEGMENTS as u32;
    let mut v = Vec::new();
    let mut starts = Vec::with_capacity(rings.len());
    for &(rho, z) in rings {
        starts.push(v.len() as u32);
        if rho == 0.0 {
            v.push(center + rot * Vector3::new(0.0, 0.0, z));
        } else {
            for i in 0..n {
                let a = TAU * i as f64 / n as f64;
                v.push(center + rot * Vector3::new(rho * a.cos(), rho * a.sin(), z));
            }
        }
    }
    let mut t = Vec::new();
    for w in 0..rings.len() - 1 {
        let (lo, hi) = (starts[w], starts[w + 1]);
        let (lo_pole, hi_pole) = (rings[w].0 == 0.0, rings[w + 1].0 == 0.0);
        for i in 0..n {
            let j = (i + 1) % n;
            match (lo_pole, hi_pole) {
                (true, false) => t.push([lo, hi + j, hi + i]),
                (false, true) => t.push([lo + i, lo + j, hi]),
                (false, false) => {
                    t.push([lo + i, lo + j, hi + j]);
                    t.push([lo + i, hi + j, hi + i]);
                }
                (true, true) => {}
            }
        }
    }
    (v, t)
}

/// The rotation taking +z to `axis`.
pub fn z_to(axis: Axis) -> UnitQuaternion<f64> {
    match axis {
        Axis::X => UnitQuaternion::from_axis_angle(&Vector3::y_axis(), FRAC_PI_2),
        Axis::Y => UnitQuaternion::from_axis_angle(&Vector3::x_axis(), -FRAC_PI_2),
        Axis::Z => UnitQuaternion::identity(),
    }
}

fn cylinder_mesh(center: &Point3, r: f64, h: f64, axis: Axis) -> Mesh {
    let rings = [(0.0, -0.5 * h), (r, -0.5 * h), (r, 0.5 * h), (0.0, 0.5 * h)];
    revolution(center, &rings, &z_to(axis))
}

/// The latitude the table cuts a sphere at \[rad\] (−π/2 when it does not cut it).
pub fn cut_latitude(center: &Point3, r: f64) -> f64 {
    if center.z >= r {
        -FRAC_PI_2
    } else {
        (-center.z / r).clamp(-1.0, 1.0).asin()
    }
}

/// A sphere above the table: whole, or its dome above z = 0 closed by a disc there.
fn dome_mesh(center: &Point3, r: f64) -> Mesh {
    let b0 = cut_latitude(center, r);
    let steps = (((FRAC_PI_2 - b0) / (PI / 24.0)).ceil() as usize).max(2);
    let mut rings = Vec::with_capacity(steps + 2);
    let whole = b0 <= -FRAC_PI_2;
    rings.push((0.0, r * b0.sin()));
    for k in usize::from(whole)..steps {
        let b = b0 + (FRAC_PI_2 - b0) * k as f64 / steps as f64;
        rings.push((r * b.cos(), r * b.sin()));
    }
    rings.push((0.0, r));
    revolution(center, &rings, &UnitQuaternion::identity())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene3d::TriMesh3;

    fn check(m: &Mesh, volume: f64, tol: f64) {
        let mesh = TriMesh3 { vertices: m.0.clone(), triangles: m.1.clone() };
        mesh.validate().unwrap();
        let v = mesh.signed_volume();
        assert!((v - volume).abs() <= tol * volume, "volume {v}, expected {volume}");
    }

    #[test]
    fn meshes_are_closed_outward_and_of_the_right_volume() {
        let c = Point3::new(0.2, 0.1, 0.05);
        check(&box_mesh(&Vector3::new(0.1, 0.2, 0.05), &Isometry::translation(1.0, 0.0, 0.0)), 8e-3, 1e-12);
        check(&cylinder_mesh(&c, 0.04, 0.2, Axis::X), PI * 0.04f64.powi(2) * 0.2, 0.01);
        check(&cylinder_mesh(&c, 0.04, 0.2, Axis::Y), PI * 0.04f64.powi(2) * 0.2, 0.01);
        // A hemisphere (centre on the table) and a whole ball above it.
        check(&dome_mesh(&Point3::new(0.2, 0.0, 0.0), 0.06), 2.0 / 3.0 * PI * 0.06f64.powi(3), 0.01);
        check(&dome_mesh(&Point3::new(0.2, 0.0, 0.1), 0.06), 4.0 / 3.0 * PI * 0.06f64.powi(3), 0.01);
        // An L-shaped (non-convex) prism: area 0.02 + 0.01, depth 0.2.
        let l = [[0.0, 0.0], [0.2, 0.0], [0.2, 0.1], [0.1, 0.1], [0.1, 0.2], [0.0, 0.2]];
        assert!(!profile_is_convex(&l));
        check(&prism_mesh(&l, -0.1, 0.1), 0.03 * 0.2, 1e-12);
    }
}
