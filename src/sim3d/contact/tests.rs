//! The contact queries against exact shapes, meshes of them and parry's own answers; the
//! contact force.

use super::mesh::MeshLeaf;
use super::*;
use crate::math::Vector3;
use crate::scene::Material;
use crate::scene3d::Solid3d;
use parry3d_f64::math::Isometry;
use parry3d_f64::shape::{Ball, Cuboid, SharedShape, TriMesh};
use proptest::prelude::*;

fn solid(shape: SharedShape, pose: Isometry<f64>) -> ContactSolid {
    ContactSolid::new(&Solid3d {
        name: "s".into(),
        shape,
        pose,
        material: Material::WOOD,
        mesh: (Vec::new(), Vec::new()),
    })
}

fn contacts(s: &ContactSolid, tool: ToolGeometry, c: Point3) -> Vec<Contact3> {
    let mut out = Vec::new();
    tool_contacts(0, s, tool, &c, &mut Scratch::default(), &mut out);
    out
}

/// A UV sphere of radius `radius` centred at the origin: `stacks` bands × `slices`, outward
/// counter-clockwise triangles (2·slices·(stacks − 1) of them).
fn uv_sphere(radius: f64, stacks: usize, slices: usize) -> TriMesh {
    use std::f64::consts::{PI, TAU};
    let mut v = vec![Point3::new(0.0, 0.0, radius)];
    for i in 1..stacks {
        let th = PI * i as f64 / stacks as f64;
        for j in 0..slices {
            let ph = TAU * j as f64 / slices as f64;
            v.push(Point3::new(th.sin() * ph.cos(), th.sin() * ph.sin(), th.cos()) * radius);
        }
    }
    v.push(Point3::new(0.0, 0.0, -radius));
    let bottom = (v.len() - 1) as u32;
    let at = |i: usize, j: usize| (1 + (i - 1) * slices + j % slices) as u32;
    let mut t = Vec::new();
    for j in 0..slices {
        t.push([0, at(1, j), at(1, j + 1)]);
        t.push([bottom, at(stacks - 1, j + 1), at(stacks - 1, j)]);
    }
    for i in 1..stacks - 1 {
        for j in 0..slices {
            t.push([at(i, j), at(i + 1, j), at(i + 1, j + 1)]);
            t.push([at(i, j), at(i + 1, j + 1), at(i, j + 1)]);
        }
    }
    TriMesh::with_flags(v, t, parry3d_f64::shape::TriMeshFlags::ORIENTED).unwrap()
}

#[test]
fn uv_sphere_has_2000_outward_facets() {
    let m = uv_sphere(0.06, 26, 40);
    assert_eq!(m.num_triangles(), 2000);
    let leaf = MeshLeaf::new(m);
    for (f, n) in leaf.face_normals.iter().enumerate() {
        let centroid = leaf.mesh.triangle(f as u32).center();
        assert!(n.dot(&centroid.coords) > 0.0, "facet {f} faces inward");
    }
}

#[test]
fn ball_on_a_box_face_edge_and_inside() {
    let b = solid(SharedShape::cuboid(0.1, 0.1, 0.05), Isometry::translation(0.0, 0.0, 0.05));
    // 1 mm into the top face at z = 0.1.
    let v = contacts(&b, ToolGeometry::Ball(0.02), Point3::new(0.02, 0.03, 0.119));
    assert_eq!(v.len(), 1);
    assert!((v[0].depth - 0.001).abs() < 1e-12 && (v[0].normal - Vector3::z()).norm() < 1e-12);
    assert!((v[0].point - Point3::new(0.02, 0.03, 0.1)).norm() < 1e-12);
    assert!((v[0].at - Point3::new(0.02, 0.03, 0.099)).norm() < 1e-12);
    // Wrapping the edge x = 0.1, z = 0.1 at 45°: one contact, normal (1, 0, 1)/√2.
    let d = 0.0195 / 2f64.sqrt();
    let v = contacts(&b, ToolGeometry::Ball(0.02), Point3::new(0.1 + d, 0.0, 0.1 + d));
    assert_eq!(v.len(), 1);
    assert!((v[0].normal - Vector3::new(1.0, 0.0, 1.0).normalize()).norm() < 1e-12);
    assert!((v[0].depth - 0.0005).abs() < 1e-12);
    // The centre 1 mm inside under the top: out through the top, δ = r + 1 mm.
    let v = contacts(&b, ToolGeometry::Ball(0.02), Point3::new(0.0, 0.0, 0.099));
    assert!((v[0].depth - 0.021).abs() < 1e-12 && (v[0].normal - Vector3::z()).norm() < 1e-12);
    // Far away: nothing.
    assert!(contacts(&b, ToolGeometry::Ball(0.02), Point3::new(0.0, 0.0, 0.2)).is_empty());
}

#[test]
fn ball_on_a_meshed_box_matches_the_cuboid() {
    // The same box as a 12-triangle mesh: face, edge and corner contacts as the exact box's,
    // one each (the other triangles around an edge or a face's diagonal are not closer).
    let (vs, ts) = crate_box_mesh();
    let mesh = solid(SharedShape::new(TriMesh::new(vs, ts).unwrap()), Isometry::identity());
    let exact = solid(SharedShape::cuboid(0.1, 0.1, 0.05), Isometry::translation(0.0, 0.0, 0.05));
    let d = 0.0195 / 3f64.sqrt();
    for c in [
        Point3::new(0.0, 0.0, 0.119),
        Point3::new(0.05, 0.05, 0.1185), // over the top's diagonal
        Point3::new(0.1 + 0.0195 / 2f64.sqrt(), 0.02, 0.1 + 0.0195 / 2f64.sqrt()),
        Point3::new(0.1 + d, 0.1 + d, 0.1 + d), // a corner
        Point3::new(0.0, -0.1185, 0.03),        // a side
    ] {
        let (a, b) =
            (contacts(&mesh, ToolGeometry::Ball(0.02), c), contacts(&exact, ToolGeometry::Ball(0.02), c));
        assert_eq!(a.len(), 1, "{c:?}: {a:?}");
        assert!((a[0].normal - b[0].normal).norm() < 1e-9, "{c:?}");
        assert!((a[0].depth - b[0].depth).abs() < 1e-12, "{c:?}");
    }
}

/// An axis-aligned box [−0.1, 0.1] × [−0.1, 0.1] × [0, 0.1] as 12 outward triangles.
fn crate_box_mesh() -> (Vec<Point3>, Vec<[u32; 3]>) {
    let v: Vec<Point3> = (0..8)
        .map(|i| {
            Point3::new(
                if i & 1 == 0 { -0.1 } else { 0.1 },
                if i & 2 == 0 { -0.1 } else { 0.1 },
                if i & 4 == 0 { 0.0 } else { 0.1 },
            )
        })
        .collect();
    let t = vec![
        [0, 2, 1],
        [1, 2, 3], // bottom (−z)
        [4, 5, 6],
        [5, 7, 6], // top (+z)
        [0, 1, 4],
        [1, 5, 4], // −y
        [2, 6, 3],
        [3, 6, 7], // +y
        [0, 4, 2],
        [2, 4, 6], // −x
        [1, 3, 5],
        [3, 7, 5], // +x
    ];
    (v, t)
}

#[test]
fn ball_in_a_meshed_concave_corner_touches_both_faces() {
    // An L-shaped step extruded along y, as a mesh: the ball sits in the inner corner at
    // x = 0.05, z = 0.05 (floor z = 0.05 for x < 0.05, wall x = 0.05 up to z = 0.1).
    let p = [[0.0, 0.0], [0.1, 0.0], [0.1, 0.1], [0.05, 0.1], [0.05, 0.05], [0.0, 0.05]];
    let mut v = Vec::new();
    for y in [-0.1, 0.1] {
        v.extend(p.iter().map(|q| Point3::new(q[0], y, q[1])));
    }
    let mut t: Vec<[u32; 3]> = Vec::new();
    for i in 0..6u32 {
        let j = (i + 1) % 6;
        t.push([i, j + 6, j]);
        t.push([i, i + 6, j + 6]);
    }
    // The end caps (y = −0.1 faces −y, y = +0.1 faces +y), as fans of convex pieces.
    for [a, b, c] in [[0u32, 1, 4], [1, 2, 3], [1, 3, 4], [0, 4, 5]] {
        t.push([a, b, c]);
        t.push([a + 6, c + 6, b + 6]);
    }
    let s = solid(SharedShape::new(TriMesh::new(v, t).unwrap()), Isometry::identity());
    let v = contacts(&s, ToolGeometry::Ball(0.02), Point3::new(0.0305, 0.0, 0.0695));
    assert_eq!(v.len(), 2, "{v:?}");
    let sum: Vector3 = v.iter().map(|c| c.normal).sum();
    assert!((sum - Vector3::new(-1.0, 0.0, 1.0)).norm() < 1e-9, "{sum:?}");
    assert!(v.iter().all(|c| (c.depth - 0.0005).abs() < 1e-12));
}

#[test]
fn rolling_resistance_opposes_the_tangential_velocity() {
    let c = Contact3 {
        solid: 0,
        point: Point3::origin(),
        normal: Vector3::z(),
        depth: 1e-4,
        at: Point3::origin(),
    };
    let m = Material { stiffness: 1e5, damping: 0.0, friction: 0.01 };
    // Moving at 2 cm/s along (3, 4, 0)/5 and pressing in: μ·F_n = 0.1 N against it, and the
    // normal velocity does not enter the tangential part.
    let v = Vector3::new(0.012, 0.016, 0.0);
    let (f, n) = contact_force(&c, &m, &v);
    assert!((n - 10.0).abs() < 1e-9);
    let want = -v.normalize() * 0.1;
    assert!((f.xy() - want.xy()).norm() < 1e-12 && (f.z - 10.0).abs() < 1e-9, "{f:?}");
    // Slowly (0.5 mm/s): regularised, 0.1·tanh(0.5).
    let (f, _) = contact_force(&c, &m, &Vector3::new(0.0, -5e-4, 0.0));
    assert!((f.y - 0.1 * 0.5f64.tanh()).abs() < 1e-12, "{f:?}");
    // Leaving fast: no force at all.
    let m = Material { damping: 300.0, ..m };
    assert_eq!(contact_force(&c, &m, &Vector3::new(0.05, 0.0, 0.1)).0, Vector3::zeros());
}

#[test]
fn roller_on_a_face_sloped_in_y_touches_at_its_rim() {
    // A slab turned 30° about x: its top normal n = (0, −sin 30°, cos 30°). The roller's
    // deepest point is on its +y rim, straight below the axis: (0, +w/2, −r) from the centre
    // (it minimises n·p). The contact normal is the face's, with its lateral part.
    let rot = Isometry::rotation(Vector3::x() * 30f64.to_radians());
    let s = solid(SharedShape::cuboid(0.2, 0.2, 0.05), rot * Isometry::translation(0.0, 0.0, -0.05));
    let n = Vector3::new(0.0, -0.5, 3f64.sqrt() / 2.0);
    // The centre placed so that the rim point is 0.5 mm into the plane through the origin.
    let (r, w) = (0.02, ROLLER_WIDTH);
    let rim = Vector3::new(0.0, w / 2.0, -r);
    let centre = Point3::origin() - rim + n * (-0.0005);
    let v = contacts(&s, ToolGeometry::Roller(r), centre);
    assert_eq!(v.len(), 1, "{v:?}");
    assert!((v[0].normal - n).norm() < 1e-6, "{:?}", v[0].normal);
    assert!((v[0].depth - 0.0005).abs() < 1e-6, "{}", v[0].depth);
    assert!((v[0].at - (centre + rim)).norm() < 1e-5, "{:?}", v[0].at);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]
    /// A ball pressed into a 2000-facet sphere mesh feels the force of the exact ball to 1° in
    /// direction, and to the facets' sagitta in magnitude, anywhere on the upper hemisphere.
    /// (A facet lies inside the sphere by up to its sagitta, 0.29 mm here: the depths tried
    /// are those at which the ball reaches the facets wherever it is.)
    #[test]
    fn a_fine_mesh_feels_like_the_exact_sphere(theta in 0.0f64..1.55, phi in 0.0f64..std::f64::consts::TAU, depth in 4e-4f64..3e-3) {
        let (big, r) = (0.06, 0.02);
        let centre = Point3::new(0.2, 0.0, 0.0);
        let pose = Isometry::translation(centre.x, centre.y, centre.z);
        let mesh = solid(SharedShape::new(uv_sphere(big, 26, 40)), pose);
        let exact = solid(SharedShape::new(Ball::new(big)), pose);
        let dir = Vector3::new(theta.sin() * phi.cos(), theta.sin() * phi.sin(), theta.cos());
        let c = centre + dir * (big + r - depth);
        let a = contacts(&mesh, ToolGeometry::Ball(r), c);
        let b = contacts(&exact, ToolGeometry::Ball(r), c);
        prop_assert_eq!(b.len(), 1);
        prop_assert!(a.len() == 1, "{} contacts: {:?}", a.len(), a);
        let angle = a[0].normal.angle(&b[0].normal).to_degrees();
        prop_assert!(angle < 1.0, "{angle}° off at θ {theta}, φ {phi}");
        // A facet lies inside the sphere by at most its sagitta: 9° slices → R(1 − cos 4.5°·…).
        let sag = big * (1.0 - (9f64.to_radians() / 2.0).cos() * (6.93f64.to_radians() / 2.0).cos());
        prop_assert!(a[0].depth <= b[0].depth + 1e-12 && a[0].depth >= b[0].depth - sag - 1e-12);
    }
}

#[test]
fn ball_on_a_table_cuboid_and_a_box_side_sums_two_normals() {
    let table = solid(
        SharedShape::new(Cuboid::new(Vector3::new(0.5, 0.5, 0.05))),
        Isometry::translation(0.0, 0.0, -0.05),
    );
    let b = solid(SharedShape::cuboid(0.05, 0.1, 0.05), Isometry::translation(0.1, 0.0, 0.05));
    let c = Point3::new(0.05 - 0.0195, 0.0, 0.0195);
    let mut out = Vec::new();
    let mut s = Scratch::default();
    tool_contacts(0, &table, ToolGeometry::Ball(0.02), &c, &mut s, &mut out);
    tool_contacts(1, &b, ToolGeometry::Ball(0.02), &c, &mut s, &mut out);
    assert_eq!(out.len(), 2);
    assert!((out[0].normal - Vector3::z()).norm() < 1e-12 && (out[1].normal + Vector3::x()).norm() < 1e-12);
}
