//! The height map as a triangle mesh, written as Wavefront OBJ and binary STL.
//!
//! A grid cell whose four nodes all have a height becomes two triangles, (a, b, c) and
//! (a, c, d) with a = (i, j), b = (i+1, j), c = (i+1, j+1), d = (i, j+1): counter-clockwise
//! seen from above when dx·dy > 0 (the winding is reversed when it is not), so every face
//! normal points up (+z side). Cells with an unexplored (`null`) node are left out. Vertices
//! are the nodes that some kept cell uses, numbered in row-major node order (j, then i); OBJ
//! shares them between triangles, STL repeats them (its format has no sharing).
//!
//! OBJ numbers are Rust's `{}` Display of the `f64` (they read back exactly); STL numbers are
//! `f32`. Units: metres, world frame (x forward, y left, z up).

use crate::map3d::{HeightMap, Map3d};

/// A triangle mesh: vertices \[m\] and triangles as indices into them (0-based).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Mesh {
    /// Vertex positions (x, y, z) \[m\].
    pub vertices: Vec<[f64; 3]>,
    /// Triangles, counter-clockwise seen from their upper side.
    pub triangles: Vec<[u32; 3]>,
}

/// A cell of the height map whose four nodes all have a height.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cell {
    /// Column of its first node.
    pub i: usize,
    /// Row of its first node.
    pub j: usize,
    /// Its corners a, b, c, d (see the module documentation) \[m\].
    pub corners: [[f64; 3]; 4],
}

/// The height of node (i, j) \[m\], `None` where unexplored or outside the grid.
pub fn height(h: &HeightMap, i: usize, j: usize) -> Option<f64> {
    if i >= h.nx || j >= h.ny {
        return None;
    }
    h.z.get(j).and_then(|row| row.get(i)).copied().flatten()
}

/// The position of node (i, j) with height `z` \[m\].
pub fn node(h: &HeightMap, i: usize, j: usize, z: f64) -> [f64; 3] {
    [h.x0 + i as f64 * h.dx, h.y0 + j as f64 * h.dy, z]
}

/// The full cells of the height map, row by row (j, then i).
pub fn cells(h: &HeightMap) -> Vec<Cell> {
    let mut out = Vec::new();
    for j in 0..h.ny.saturating_sub(1) {
        for i in 0..h.nx.saturating_sub(1) {
            let ids = [(i, j), (i + 1, j), (i + 1, j + 1), (i, j + 1)];
            let z: Vec<f64> = ids.iter().filter_map(|&(a, b)| height(h, a, b)).collect();
            if z.len() == 4 {
                let corners = [0, 1, 2, 3].map(|k| node(h, ids[k].0, ids[k].1, z[k]));
                out.push(Cell { i, j, corners });
            }
        }
    }
    out
}

/// The mesh of the height map (see the module documentation).
pub fn heightmap_mesh(h: &HeightMap) -> Mesh {
    let cells = cells(h);
    // Which nodes a kept cell uses, then their indices in row-major order.
    let mut used = vec![false; h.nx * h.ny];
    for c in &cells {
        for (a, b) in [(c.i, c.j), (c.i + 1, c.j), (c.i + 1, c.j + 1), (c.i, c.j + 1)] {
            used[b * h.nx + a] = true;
        }
    }
    let mut index = vec![u32::MAX; used.len()];
    let mut vertices = Vec::new();
    for (k, _) in used.iter().enumerate().filter(|(_, u)| **u) {
        let (i, j) = (k % h.nx, k / h.nx);
        index[k] = vertices.len() as u32;
        vertices.push(node(h, i, j, height(h, i, j).unwrap_or(0.0)));
    }
    let flip = h.dx * h.dy < 0.0;
    let mut triangles = Vec::with_capacity(2 * cells.len());
    for c in &cells {
        let id = |a: usize, b: usize| index[b * h.nx + a];
        let (a, b, cc, d) = (id(c.i, c.j), id(c.i + 1, c.j), id(c.i + 1, c.j + 1), id(c.i, c.j + 1));
        if flip {
            triangles.push([a, cc, b]);
            triangles.push([a, d, cc]);
        } else {
            triangles.push([a, b, cc]);
            triangles.push([a, cc, d]);
        }
    }
    Mesh { vertices, triangles }
}

/// The unit normal of triangle (p, q, r) (right hand, q − p then r − p), zero if degenerate.
pub fn normal(p: [f64; 3], q: [f64; 3], r: [f64; 3]) -> [f64; 3] {
    let u = [q[0] - p[0], q[1] - p[1], q[2] - p[2]];
    let v = [r[0] - p[0], r[1] - p[1], r[2] - p[2]];
    let n = [u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]];
    let len = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
    if len > 0.0 && len.is_finite() {
        n.map(|c| c / len)
    } else {
        [0.0; 3]
    }
}

/// The height-map mesh as OBJ text: comments, `o heightmap`, one `v x y z` per vertex, one
/// `f a b c` (1-based) per triangle, ending in a newline.
pub fn render_obj(map: &Map3d) -> String {
    let mesh = heightmap_mesh(&map.heightmap);
    let mut s = String::with_capacity(64 * mesh.vertices.len() + 32 * mesh.triangles.len() + 512);
    s.push_str(&format!(
        "# haptimap {} version {}: height-map mesh, {}\n",
        map.format,
        map.version,
        crate::export::ascii(&super::source_label(map))
    ));
    s.push_str("# units: metres; frame: world (x forward, y left, z up); unexplored cells left out\n");
    s.push_str(&format!("# {} vertices, {} triangles\n", mesh.vertices.len(), mesh.triangles.len()));
    s.push_str("o heightmap\n");
    for v in &mesh.vertices {
        s.push_str(&format!("v {} {} {}\n", v[0], v[1], v[2]));
    }
    for t in &mesh.triangles {
        s.push_str(&format!("f {} {} {}\n", t[0] + 1, t[1] + 1, t[2] + 1));
    }
    s
}

/// The STL header: 80 bytes of ASCII that do not start with `solid` (which would make readers
/// take the file for ASCII STL), padded with spaces.
pub const STL_HEADER: &str = "haptimap map3d height-map mesh, metres, world frame (z up)";

/// The height-map mesh as binary STL: the 80-byte header, the triangle count (u32), then per
/// triangle its unit normal and three vertices (12 × f32) and a zero attribute (u16), all
/// little-endian.
pub fn render_stl(map: &Map3d) -> Vec<u8> {
    let mesh = heightmap_mesh(&map.heightmap);
    let mut out = Vec::with_capacity(84 + 50 * mesh.triangles.len());
    let mut header = [b' '; 80];
    header[..STL_HEADER.len()].copy_from_slice(STL_HEADER.as_bytes());
    out.extend_from_slice(&header);
    out.extend_from_slice(&(mesh.triangles.len() as u32).to_le_bytes());
    for t in &mesh.triangles {
        let [p, q, r] = t.map(|k| mesh.vertices[k as usize]);
        for v in [normal(p, q, r), p, q, r] {
            for c in v {
                out.extend_from_slice(&(c as f32).to_le_bytes());
            }
        }
        out.extend_from_slice(&0u16.to_le_bytes());
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::export3d::fixture::{box_map, empty_map, TOP};

    #[test]
    fn the_box_mesh_has_two_triangles_per_full_cell() {
        let m = box_map();
        let mesh = heightmap_mesh(&m.heightmap);
        // 22 × 4 cells; node (0, 0) takes one, nodes (20..=22, 4) take three.
        let full = 22 * 4 - 1 - 3;
        assert_eq!(cells(&m.heightmap).len(), full);
        assert_eq!(mesh.triangles.len(), 2 * full);
        // Every explored node is used: 23 × 5 − 4.
        assert_eq!(mesh.vertices.len(), 23 * 5 - 4);
        for t in &mesh.triangles {
            let n = normal(
                mesh.vertices[t[0] as usize],
                mesh.vertices[t[1] as usize],
                mesh.vertices[t[2] as usize],
            );
            assert!(n[2] > 0.0, "a triangle faces down: {n:?}");
        }
        assert!(mesh.vertices.iter().any(|v| v[2] == TOP));
    }

    #[test]
    fn a_negative_spacing_keeps_the_normals_up() {
        let mut m = box_map();
        m.heightmap.dy = -m.heightmap.dy;
        let mesh = heightmap_mesh(&m.heightmap);
        for t in &mesh.triangles {
            let [p, q, r] = t.map(|k| mesh.vertices[k as usize]);
            assert!(normal(p, q, r)[2] > 0.0);
        }
    }

    #[test]
    fn obj_lists_vertices_and_faces() {
        let m = box_map();
        let text = render_obj(&m);
        let v: Vec<[f64; 3]> = text
            .lines()
            .filter_map(|l| l.strip_prefix("v "))
            .map(|l| {
                let p: Vec<f64> = l.split(' ').map(|x| x.parse().unwrap()).collect();
                [p[0], p[1], p[2]]
            })
            .collect();
        assert_eq!(v, heightmap_mesh(&m.heightmap).vertices);
        assert_eq!(text.lines().filter(|l| l.starts_with("f ")).count(), 2 * 84);
        // Node (1, 0) is the first vertex (node (0, 0) is unexplored).
        assert_eq!(v[0], [0.02, -0.08, 0.0]);
    }

    #[test]
    fn stl_has_its_size_and_no_solid_header() {
        let m = box_map();
        let b = render_stl(&m);
        assert!(!b.starts_with(b"solid"));
        let n = u32::from_le_bytes(b[80..84].try_into().unwrap()) as usize;
        assert_eq!(n, 2 * 84);
        assert_eq!(b.len(), 84 + 50 * n);
        // The first triangle, on the table from node (1, 0) (z = 0) to row 1 (z = 1 mm, 40 mm
        // on): its normal leans back by 1/40.
        let f = |k: usize| f32::from_le_bytes(b[84 + 4 * k..88 + 4 * k].try_into().unwrap());
        let len = (1.0f64 + 1.0 / 1600.0).sqrt();
        let expect = [0.0, -1.0 / 40.0 / len, 1.0 / len];
        for (k, want) in expect.iter().enumerate() {
            assert!((f64::from(f(k)) - want).abs() < 1e-6, "{k}: {} vs {want}", f(k));
        }
        assert_eq!([f(3), f(4), f(5)], [0.02, -0.08, 0.0]);
    }

    #[test]
    fn an_unexplored_map_gives_empty_but_valid_files() {
        let m = empty_map();
        assert_eq!(heightmap_mesh(&m.heightmap), Mesh::default());
        let b = render_stl(&m);
        assert_eq!(b.len(), 84);
        assert_eq!(b[80..84], [0, 0, 0, 0]);
        let text = render_obj(&m);
        assert!(text.contains("o heightmap") && !text.contains("\nv ") && !text.contains("\nf "));
    }

    #[test]
    fn ragged_rows_are_read_as_unexplored() {
        let mut m = box_map();
        m.heightmap.z[1].truncate(3);
        m.heightmap.z.truncate(4);
        let c = cells(&m.heightmap);
        assert!(c.iter().all(|c| c.j < 3));
        assert!(c.iter().all(|c| !(c.j <= 1 && c.i >= 2)));
    }

    proptest::proptest! {
        /// On any grid with any unexplored nodes: two upward triangles per cell whose four
        /// nodes are explored, counted directly; each vertex an explored node at its height and
        /// used by a triangle; STL's size follows.
        #[test]
        fn any_height_map_meshes_consistently(
            nx in 0usize..7,
            ny in 0usize..7,
            seed in proptest::collection::vec((proptest::bool::weighted(0.75), -0.05f64..0.2), 49),
            flip_x in proptest::bool::ANY,
        ) {
            let z: Vec<Vec<Option<f64>>> =
                (0..ny).map(|j| (0..nx).map(|i| { let (k, h) = seed[j * 7 + i]; k.then_some(h) }).collect()).collect();
            let h = HeightMap { x0: 0.1, y0: -0.2, dx: if flip_x { -0.01 } else { 0.01 }, dy: 0.02, nx, ny, z };
            let full = (0..ny.saturating_sub(1))
                .flat_map(|j| (0..nx.saturating_sub(1)).map(move |i| (i, j)))
                .filter(|&(i, j)| [(i, j), (i + 1, j), (i, j + 1), (i + 1, j + 1)].iter().all(|&(a, b)| height(&h, a, b).is_some()))
                .count();
            let mesh = heightmap_mesh(&h);
            proptest::prop_assert_eq!(mesh.triangles.len(), 2 * full);
            let mut used = vec![false; mesh.vertices.len()];
            for t in &mesh.triangles {
                let [p, q, r] = t.map(|k| mesh.vertices[k as usize]);
                // Never downward; exactly up for no tilt at all is fine too.
                let n = normal(p, q, r);
                proptest::prop_assert!(n[2] > 0.0, "{:?}", n);
                t.iter().for_each(|k| used[*k as usize] = true);
            }
            proptest::prop_assert!(used.iter().all(|u| *u));
            for v in &mesh.vertices {
                let i = ((v[0] - h.x0) / h.dx).round() as usize;
                let j = ((v[1] - h.y0) / h.dy).round() as usize;
                proptest::prop_assert_eq!(height(&h, i, j), Some(v[2]));
            }
            let mut m = box_map();
            m.heightmap = h;
            proptest::prop_assert_eq!(render_stl(&m).len(), 84 + 50 * 2 * full);
        }
    }
}
