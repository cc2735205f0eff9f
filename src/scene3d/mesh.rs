//! Closed triangle meshes: read from binary or ASCII STL and from OBJ files, their vertices
//! merged, validated (closed, consistently oriented, no degenerate triangle, not
//! self-intersecting) and turned outward.
//!
//! Start with [`TriMesh3::load`]; [`TriMesh3::from_soup`] builds one from loose triangles.
//! Errors are reasons (`String`s) that the scene parser puts under the field that names the
//! file. Hostile input is refused before anything large is allocated: a binary STL's triangle
//! count must match its size, and no file may hold more than [`MAX_TRIANGLES`] triangles.

use crate::math::{Point3, Vector3};
use std::collections::HashMap;
use std::path::Path;

/// The largest mesh file read \[bytes\] (256 MiB: five million binary STL triangles).
pub const MAX_MESH_FILE: u64 = 256 << 20;
/// The most triangles a mesh may have.
pub const MAX_TRIANGLES: usize = 2_000_000;
/// Vertices closer than this are one vertex \[m\].
pub const MERGE_DISTANCE: f64 = 1e-9;
/// How far from the origin a mesh vertex may be \[m\] (as for scene coordinates).
const MAX_COORDINATE: f64 = 100.0;

/// A closed, consistently oriented triangle mesh whose triangles run counter-clockwise seen
/// from outside (positive signed volume).
#[derive(Clone, Debug, PartialEq)]
pub struct TriMesh3 {
    /// Vertices \[m\], each distinct (closer ones merged).
    pub vertices: Vec<Point3>,
    /// Triangles as indices into `vertices`.
    pub triangles: Vec<[u32; 3]>,
}

/// The file formats a mesh may come in.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MeshFormat {
    /// STL, binary or ASCII (told apart by the content).
    Stl,
    /// Wavefront OBJ (`v` and `f` statements).
    Obj,
}

impl MeshFormat {
    /// The format of a file by its extension (`.stl`, `.obj`, any case).
    pub fn of_path(path: &Path) -> Option<MeshFormat> {
        let ext = path.extension()?.to_str()?.to_ascii_lowercase();
        match ext.as_str() {
            "stl" => Some(MeshFormat::Stl),
            "obj" => Some(MeshFormat::Obj),
            _ => None,
        }
    }
}

impl TriMesh3 {
    /// Reads, merges, validates and orients the mesh in `path` (format by extension).
    ///
    /// # Errors
    /// Why the file cannot be a solid: unreadable, unknown extension, malformed, open,
    /// inconsistently oriented, degenerate, self-intersecting.
    pub fn load(path: &Path) -> Result<TriMesh3, String> {
        let format = MeshFormat::of_path(path)
            .ok_or_else(|| format!("{}: not a mesh file (use .stl or .obj)", path.display()))?;
        let bytes = read_bytes(path)?;
        let soup = match format {
            MeshFormat::Stl => parse_stl(&bytes),
            MeshFormat::Obj => parse_obj(&bytes),
        }
        .map_err(|r| format!("{}: {r}", path.display()))?;
        TriMesh3::from_soup(&soup).map_err(|r| format!("{}: {r}", path.display()))
    }

    /// Builds a mesh from loose triangles: vertices within [`MERGE_DISTANCE`] merged, then
    /// validated ([`TriMesh3::validate`]) and turned outward if it was inside out.
    ///
    /// # Errors
    /// Why the triangles do not bound a solid.
    pub fn from_soup(soup: &[[Point3; 3]]) -> Result<TriMesh3, String> {
        if soup.is_empty() {
            return Err("has no triangles".into());
        }
        if soup.len() > MAX_TRIANGLES {
            return Err(format!("{} triangles: at most {MAX_TRIANGLES}", soup.len()));
        }
        for (k, t) in soup.iter().enumerate() {
            for p in t {
                if !p.coords.iter().all(|c| c.is_finite()) {
                    return Err(format!("triangle {k}: non-finite coordinate"));
                }
                if p.coords.amax() > MAX_COORDINATE {
                    return Err(format!("triangle {k}: a vertex is farther than {MAX_COORDINATE} m out"));
                }
            }
        }
        let mut merger = Merger::default();
        let triangles = soup.iter().map(|t| t.map(|p| merger.index(&p))).collect();
        let mut mesh = TriMesh3 { vertices: merger.vertices, triangles };
        mesh.validate()?;
        if mesh.signed_volume() < 0.0 {
            mesh.flip();
        }
        Ok(mesh)
    }

    /// Checks that the mesh bounds a solid: no degenerate triangle, every edge shared by
    /// exactly two triangles that run it in opposite directions, no two triangles
    /// intersecting (except along the edges and vertices they share), a non-zero volume.
    ///
    /// # Errors
    /// The first defect found, with the triangle indices or the edge's coordinates.
    pub fn validate(&self) -> Result<(), String> {
        self.check_degenerate()?;
        self.check_closed()?;
        if let Some((i, j)) = find_self_intersection(self) {
            return Err(format!("is self-intersecting: triangles {i} and {j} cross"));
        }
        let v = self.signed_volume();
        let extent = self.extent();
        if v.abs() <= 1e-12 * extent.powi(3) {
            return Err("encloses no volume".into());
        }
        Ok(())
    }

    /// The signed volume it encloses \[m³\] (positive when its triangles face outward).
    pub fn signed_volume(&self) -> f64 {
        self.triangles
            .iter()
            .map(|t| {
                let [a, b, c] = self.corners(t);
                a.coords.dot(&b.coords.cross(&c.coords)) / 6.0
            })
            .sum()
    }

    /// Reverses every triangle (turns the mesh inside out).
    pub fn flip(&mut self) {
        for t in &mut self.triangles {
            t.swap(1, 2);
        }
    }

    /// The mesh moved by `offset` \[m\].
    pub fn translated(&self, offset: &Vector3) -> TriMesh3 {
        TriMesh3 {
            vertices: self.vertices.iter().map(|p| p + offset).collect(),
            triangles: self.triangles.clone(),
        }
    }

    /// The three corners of triangle `t`.
    pub fn corners(&self, t: &[u32; 3]) -> [Point3; 3] {
        t.map(|i| self.vertices[i as usize])
    }

    /// The lowest and highest corner of its bounding box \[m\].
    pub fn bounds(&self) -> (Point3, Point3) {
        let first = self.vertices.first().copied().unwrap_or_else(Point3::origin);
        self.vertices.iter().fold((first, first), |(lo, hi), p| (lo.inf(p), hi.sup(p)))
    }

    fn extent(&self) -> f64 {
        let (lo, hi) = self.bounds();
        (hi - lo).amax().max(f64::MIN_POSITIVE)
    }

    fn check_degenerate(&self) -> Result<(), String> {
        for (k, t) in self.triangles.iter().enumerate() {
            if t[0] == t[1] || t[1] == t[2] || t[2] == t[0] {
                return Err(format!("triangle {k} is degenerate: two of its corners are one point"));
            }
            let [a, b, c] = self.corners(t);
            let longest = (b - a).norm_squared().max((c - b).norm_squared()).max((a - c).norm_squared());
            if (b - a).cross(&(c - a)).norm() <= 1e-10 * longest {
                return Err(format!("triangle {k} is degenerate: its corners are collinear"));
            }
        }
        Ok(())
    }

    fn check_closed(&self) -> Result<(), String> {
        let mut directed: HashMap<(u32, u32), usize> = HashMap::with_capacity(self.triangles.len() * 3);
        for (k, t) in self.triangles.iter().enumerate() {
            for e in 0..3 {
                let key = (t[e], t[(e + 1) % 3]);
                if let Some(other) = directed.insert(key, k) {
                    return Err(format!(
                        "is inconsistently oriented or not a manifold: triangles {other} and {k} both run the \
                         edge {} -> {} the same way",
                        fmt_point(&self.vertices[key.0 as usize]),
                        fmt_point(&self.vertices[key.1 as usize])
                    ));
                }
            }
        }
        for (&(a, b), &k) in &directed {
            if !directed.contains_key(&(b, a)) {
                return Err(format!(
                    "is open: the edge {} -> {} of triangle {k} belongs to no other triangle",
                    fmt_point(&self.vertices[a as usize]),
                    fmt_point(&self.vertices[b as usize])
                ));
            }
        }
        Ok(())
    }
}

fn fmt_point(p: &Point3) -> String {
    format!("({}, {}, {})", p.x, p.y, p.z)
}

/// Merges vertices closer than [`MERGE_DISTANCE`] through a grid of that cell size.
#[derive(Default)]
struct Merger {
    vertices: Vec<Point3>,
    cells: HashMap<[i64; 3], Vec<u32>>,
}

impl Merger {
    fn index(&mut self, p: &Point3) -> u32 {
        let cell = p.coords.map(|c| (c / MERGE_DISTANCE).floor() as i64);
        for dx in -1..=1 {
            for dy in -1..=1 {
                for dz in -1..=1 {
                    let key = [cell.x + dx, cell.y + dy, cell.z + dz];
                    if let Some(list) = self.cells.get(&key) {
                        if let Some(&i) =
                            list.iter().find(|&&i| (self.vertices[i as usize] - p).norm() <= MERGE_DISTANCE)
                        {
                            return i;
                        }
                    }
                }
            }
        }
        let i = self.vertices.len() as u32;
        self.vertices.push(*p);
        self.cells.entry([cell.x, cell.y, cell.z]).or_default().push(i);
        i
    }
}

fn read_bytes(path: &Path) -> Result<Vec<u8>, String> {
    use std::io::Read;
    let f = std::fs::File::open(path).map_err(|e| format!("{}: {e}", path.display()))?;
    if f.metadata().map(|m| m.is_dir()).unwrap_or(false) {
        return Err(format!("{}: is a directory, not a file", path.display()));
    }
    let mut buf = Vec::new();
    f.take(MAX_MESH_FILE + 1).read_to_end(&mut buf).map_err(|e| format!("{}: {e}", path.display()))?;
    if buf.len() as u64 > MAX_MESH_FILE {
        return Err(format!(
            "{}: larger than the {} MiB a mesh file may have",
            path.display(),
            MAX_MESH_FILE >> 20
        ));
    }
    Ok(buf)
}

/// Parses an STL file, binary or ASCII. A file whose size matches the binary layout for the
/// triangle count in its header is binary (even when it starts with `solid`, as some exporters
/// write); else one that starts with `solid` is ASCII.
///
/// # Errors
/// What is malformed, with the byte sizes or the line.
pub fn parse_stl(bytes: &[u8]) -> Result<Vec<[Point3; 3]>, String> {
    let binary_size = (bytes.len() >= 84).then(|| 84 + 50 * u32_at(bytes, 80) as u64);
    if binary_size == Some(bytes.len() as u64) {
        return parse_binary_stl(bytes);
    }
    let head = String::from_utf8_lossy(&bytes[..bytes.len().min(512)]);
    if head.trim_start().starts_with("solid") {
        if let Ok(text) = std::str::from_utf8(bytes) {
            if text.contains("endsolid") || text.contains("facet") {
                return parse_ascii_stl(text);
            }
        }
    }
    parse_binary_stl(bytes)
}

fn u32_at(b: &[u8], at: usize) -> u32 {
    u32::from_le_bytes([b[at], b[at + 1], b[at + 2], b[at + 3]])
}

fn f32_at(b: &[u8], at: usize) -> f64 {
    f32::from_le_bytes([b[at], b[at + 1], b[at + 2], b[at + 3]]) as f64
}

fn parse_binary_stl(bytes: &[u8]) -> Result<Vec<[Point3; 3]>, String> {
    if bytes.len() < 84 {
        return Err(format!("binary STL truncated: {} bytes, the header alone has 84", bytes.len()));
    }
    let count = u32_at(bytes, 80) as u64;
    let expected = 84 + 50 * count;
    if expected != bytes.len() as u64 {
        return Err(format!(
            "binary STL: the header says {count} triangles ({expected} bytes) but the file has {} bytes",
            bytes.len()
        ));
    }
    if count as usize > MAX_TRIANGLES {
        return Err(format!("binary STL: {count} triangles, at most {MAX_TRIANGLES}"));
    }
    let mut out = Vec::with_capacity(count as usize);
    for k in 0..count as usize {
        let at = 84 + 50 * k + 12; // skip the normal
        let p = |v: usize| {
            let o = at + 12 * v;
            Point3::new(f32_at(bytes, o), f32_at(bytes, o + 4), f32_at(bytes, o + 8))
        };
        out.push([p(0), p(1), p(2)]);
    }
    Ok(out)
}

fn parse_ascii_stl(text: &str) -> Result<Vec<[Point3; 3]>, String> {
    let mut out = Vec::new();
    let mut corners: Vec<Point3> = Vec::with_capacity(3);
    let mut in_loop = false;
    for (n, line) in text.lines().enumerate() {
        let line_no = n + 1;
        let mut words = line.split_whitespace();
        match words.next() {
            Some("outer") => {
                in_loop = true;
                corners.clear();
            }
            Some("vertex") => {
                if !in_loop {
                    return Err(format!("ASCII STL line {line_no}: `vertex` outside `outer loop`"));
                }
                if corners.len() == 3 {
                    return Err(format!("ASCII STL line {line_no}: a facet with more than 3 vertices"));
                }
                let mut c = [0.0; 3];
                for v in &mut c {
                    let w = words
                        .next()
                        .ok_or_else(|| format!("ASCII STL line {line_no}: a vertex needs x y z"))?;
                    *v = w
                        .parse::<f64>()
                        .map_err(|_| format!("ASCII STL line {line_no}: `{w}` is not a number"))?;
                    if !v.is_finite() {
                        return Err(format!("ASCII STL line {line_no}: non-finite coordinate `{w}`"));
                    }
                }
                corners.push(Point3::new(c[0], c[1], c[2]));
            }
            Some("endloop") => {
                if corners.len() != 3 {
                    return Err(format!(
                        "ASCII STL line {line_no}: a facet with {} vertices, needs 3",
                        corners.len()
                    ));
                }
                if out.len() == MAX_TRIANGLES {
                    return Err(format!("ASCII STL: more than {MAX_TRIANGLES} triangles"));
                }
                out.push([corners[0], corners[1], corners[2]]);
                in_loop = false;
            }
            _ => {}
        }
    }
    if in_loop {
        return Err("ASCII STL truncated: the last facet is not closed (`endloop` missing)".into());
    }
    Ok(out)
}

/// Parses an OBJ file: `v x y z` vertices and `f` faces (`i`, `i/t`, `i//n`, `i/t/n`, negative
/// indices counting back from the last vertex), polygons fan-triangulated; every other
/// statement (`vn`, `vt`, `o`, `g`, comments, ...) ignored.
///
/// # Errors
/// What is malformed, with the line.
pub fn parse_obj(bytes: &[u8]) -> Result<Vec<[Point3; 3]>, String> {
    let text = std::str::from_utf8(bytes)
        .map_err(|e| format!("OBJ is not UTF-8 text (byte {})", e.valid_up_to()))?;
    let mut vertices: Vec<Point3> = Vec::new();
    let mut out = Vec::new();
    for (n, line) in text.lines().enumerate() {
        let line_no = n + 1;
        let line = line.split('#').next().unwrap_or("");
        let mut words = line.split_whitespace();
        match words.next() {
            Some("v") => {
                let mut c = [0.0; 3];
                for v in &mut c {
                    let w = words.next().ok_or_else(|| format!("OBJ line {line_no}: `v` needs x y z"))?;
                    *v =
                        w.parse::<f64>().map_err(|_| format!("OBJ line {line_no}: `{w}` is not a number"))?;
                    if !v.is_finite() {
                        return Err(format!("OBJ line {line_no}: non-finite coordinate `{w}`"));
                    }
                }
                if vertices.len() == 3 * MAX_TRIANGLES {
                    return Err(format!("OBJ: more than {} vertices", 3 * MAX_TRIANGLES));
                }
                vertices.push(Point3::new(c[0], c[1], c[2]));
            }
            Some("f") => {
                let mut idx = Vec::new();
                for w in words {
                    idx.push(obj_index(w, vertices.len()).map_err(|r| format!("OBJ line {line_no}: {r}"))?);
                }
                if idx.len() < 3 {
                    return Err(format!(
                        "OBJ line {line_no}: a face needs at least 3 vertices, has {}",
                        idx.len()
                    ));
                }
                for k in 1..idx.len() - 1 {
                    if out.len() == MAX_TRIANGLES {
                        return Err(format!("OBJ: more than {MAX_TRIANGLES} triangles"));
                    }
                    out.push([vertices[idx[0]], vertices[idx[k]], vertices[idx[k + 1]]]);
                }
            }
            _ => {}
        }
    }
    Ok(out)
}

/// The 0-based vertex index of an OBJ face corner (`7`, `7/1`, `7//3`, `-1`).
fn obj_index(word: &str, count: usize) -> Result<usize, String> {
    let first = word.split('/').next().unwrap_or("");
    let i: i64 = first.parse().map_err(|_| format!("`{word}` is not a vertex index"))?;
    let resolved = match i {
        0 => return Err("vertex index 0 (OBJ counts from 1)".into()),
        i if i > 0 => i - 1,
        i => count as i64 + i,
    };
    if resolved < 0 || resolved >= count as i64 {
        return Err(format!("vertex index {i} refers to none of the {count} vertices defined so far"));
    }
    Ok(resolved as usize)
}

// ---- Self-intersection: sort-and-sweep over the triangles' boxes, then exact-sign tests. ----

/// The first pair of triangles that intersect other than along what they share, if any.
fn find_self_intersection(mesh: &TriMesh3) -> Option<(usize, usize)> {
    let n = mesh.triangles.len();
    let boxes: Vec<(Point3, Point3)> = mesh
        .triangles
        .iter()
        .map(|t| {
            let [a, b, c] = mesh.corners(t);
            (a.inf(&b).inf(&c), a.sup(&b).sup(&c))
        })
        .collect();
    // Sweep along the axis of the largest extent.
    let (lo, hi) = mesh.bounds();
    let axis = (hi - lo).iamax();
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&i, &j| boxes[i].0[axis].total_cmp(&boxes[j].0[axis]));
    for (k, &i) in order.iter().enumerate() {
        for &j in &order[k + 1..] {
            if boxes[j].0[axis] > boxes[i].1[axis] {
                break;
            }
            let overlap = (0..3).all(|d| boxes[i].0[d] <= boxes[j].1[d] && boxes[j].0[d] <= boxes[i].1[d]);
            if overlap && triangles_cross(mesh, i, j) {
                return Some((i.min(j), i.max(j)));
            }
        }
    }
    None
}

/// Whether triangles `i` and `j` of the mesh intersect anywhere but their shared vertices and
/// edge.
fn triangles_cross(mesh: &TriMesh3, i: usize, j: usize) -> bool {
    let (ti, tj) = (mesh.triangles[i], mesh.triangles[j]);
    let shared: Vec<u32> = ti.iter().copied().filter(|v| tj.contains(v)).collect();
    let a = mesh.corners(&ti);
    let b = mesh.corners(&tj);
    match shared.len() {
        0 => tri_tri(&a, &b),
        1 => {
            shared_vertex_cross(&ti, &a, &tj, &b, shared[0])
                || shared_vertex_cross(&tj, &b, &ti, &a, shared[0])
        }
        2 => shared_edge_fold(&ti, &a, &tj, &b),
        _ => true, // the same triangle twice
    }
}

/// `(b - a) × (c - a) · (d - a)`: positive when `d` is on the side the triangle abc faces.
fn orient(a: &Point3, b: &Point3, c: &Point3, d: &Point3) -> f64 {
    (b - a).cross(&(c - a)).dot(&(d - a))
}

/// Two triangles with no common vertex: do they touch or cross?
fn tri_tri(a: &[Point3; 3], b: &[Point3; 3]) -> bool {
    (0..3).any(|k| seg_tri(&a[k], &a[(k + 1) % 3], b)) || (0..3).any(|k| seg_tri(&b[k], &b[(k + 1) % 3], a))
}

/// Does the segment pq touch the triangle t (boundary included)?
fn seg_tri(p: &Point3, q: &Point3, t: &[Point3; 3]) -> bool {
    let dp = orient(&t[0], &t[1], &t[2], p);
    let dq = orient(&t[0], &t[1], &t[2], q);
    if (dp > 0.0 && dq > 0.0) || (dp < 0.0 && dq < 0.0) {
        return false;
    }
    if dp == 0.0 && dq == 0.0 {
        return coplanar_seg_tri(p, q, t);
    }
    // The segment crosses the plane: inside when the three edge orientations agree.
    let s0 = orient(p, q, &t[0], &t[1]);
    let s1 = orient(p, q, &t[1], &t[2]);
    let s2 = orient(p, q, &t[2], &t[0]);
    (s0 >= 0.0 && s1 >= 0.0 && s2 >= 0.0) || (s0 <= 0.0 && s1 <= 0.0 && s2 <= 0.0)
}

/// Projects onto the coordinate plane the triangle's normal is most along.
fn drop_axis(t: &[Point3; 3]) -> impl Fn(&Point3) -> [f64; 2] {
    let n = (t[1] - t[0]).cross(&(t[2] - t[0]));
    let axis = n.iamax();
    let (u, v) = match axis {
        0 => (1, 2),
        1 => (2, 0),
        _ => (0, 1),
    };
    move |p: &Point3| [p[u], p[v]]
}

fn cross2(o: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])
}

fn in_tri2(p: [f64; 2], t: [[f64; 2]; 3]) -> bool {
    let s = [cross2(t[0], t[1], p), cross2(t[1], t[2], p), cross2(t[2], t[0], p)];
    s.iter().all(|&x| x >= 0.0) || s.iter().all(|&x| x <= 0.0)
}

fn segs_touch2(a: [f64; 2], b: [f64; 2], c: [f64; 2], d: [f64; 2]) -> bool {
    let (d1, d2) = (cross2(a, b, c), cross2(a, b, d));
    let (d3, d4) = (cross2(c, d, a), cross2(c, d, b));
    let on = |p: [f64; 2], q: [f64; 2], r: [f64; 2]| {
        r[0] >= p[0].min(q[0]) && r[0] <= p[0].max(q[0]) && r[1] >= p[1].min(q[1]) && r[1] <= p[1].max(q[1])
    };
    if ((d1 > 0.0 && d2 < 0.0) || (d1 < 0.0 && d2 > 0.0))
        && ((d3 > 0.0 && d4 < 0.0) || (d3 < 0.0 && d4 > 0.0))
    {
        return true;
    }
    (d1 == 0.0 && on(a, b, c))
        || (d2 == 0.0 && on(a, b, d))
        || (d3 == 0.0 && on(c, d, a))
        || (d4 == 0.0 && on(c, d, b))
}

fn coplanar_seg_tri(p: &Point3, q: &Point3, t: &[Point3; 3]) -> bool {
    let f = drop_axis(t);
    let t2 = [f(&t[0]), f(&t[1]), f(&t[2])];
    let (p2, q2) = (f(p), f(q));
    in_tri2(p2, t2) || in_tri2(q2, t2) || (0..3).any(|k| segs_touch2(p2, q2, t2[k], t2[(k + 1) % 3]))
}

/// Triangles `a` (indices `ta`) and `b` share the one vertex `v`: does `a` reach into `b`
/// elsewhere? (Called both ways round.)
fn shared_vertex_cross(ta: &[u32; 3], a: &[Point3; 3], tb: &[u32; 3], b: &[Point3; 3], v: u32) -> bool {
    let k = ta.iter().position(|&x| x == v).unwrap_or(0);
    let (o, a1, a2) = (a[k], a[(k + 1) % 3], a[(k + 2) % 3]);
    if seg_tri(&a1, &a2, b) {
        return true;
    }
    // The edges from the shared vertex: only when they lie in b's plane can they enter it.
    let kb = tb.iter().position(|&x| x == v).unwrap_or(0);
    let (b1, b2) = (b[(kb + 1) % 3], b[(kb + 2) % 3]);
    [a1, a2].iter().any(|e| {
        orient(&b[0], &b[1], &b[2], e) == 0.0 && {
            let f = drop_axis(b);
            let (o2, e2, p1, p2) = (f(&o), f(e), f(&b1), f(&b2));
            // e strictly inside the angle p1-o-p2 (which is less than 180°).
            let s = cross2(o2, p1, p2).signum();
            s != 0.0 && cross2(o2, p1, e2) * s > 0.0 && cross2(o2, e2, p2) * s > 0.0
        }
    })
}

/// Triangles sharing an edge intersect only when they fold onto each other: coplanar with
/// their third corners on the same side of the edge.
fn shared_edge_fold(ta: &[u32; 3], a: &[Point3; 3], tb: &[u32; 3], b: &[Point3; 3]) -> bool {
    let ka = (0..3).find(|&k| !tb.contains(&ta[k])).unwrap_or(0);
    let kb = (0..3).find(|&k| !ta.contains(&tb[k])).unwrap_or(0);
    let (u, w) = (a[(ka + 1) % 3], a[(ka + 2) % 3]);
    if orient(&a[0], &a[1], &a[2], &b[kb]) != 0.0 {
        return false;
    }
    let n = (a[1] - a[0]).cross(&(a[2] - a[0]));
    let side = |p: &Point3| (w - u).cross(&(p - u)).dot(&n);
    side(&a[ka]) * side(&b[kb]) > 0.0
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The unit cube [0, s]³ as 12 outward triangles (loose).
    pub(crate) fn cube_soup(s: f64) -> Vec<[Point3; 3]> {
        let p = |x: f64, y: f64, z: f64| Point3::new(x * s, y * s, z * s);
        let v = [
            p(0., 0., 0.),
            p(1., 0., 0.),
            p(1., 1., 0.),
            p(0., 1., 0.),
            p(0., 0., 1.),
            p(1., 0., 1.),
            p(1., 1., 1.),
            p(0., 1., 1.),
        ];
        let quads = [[0, 3, 2, 1], [4, 5, 6, 7], [0, 1, 5, 4], [1, 2, 6, 5], [2, 3, 7, 6], [3, 0, 4, 7]];
        quads.iter().flat_map(|q| [[v[q[0]], v[q[1]], v[q[2]]], [v[q[0]], v[q[2]], v[q[3]]]]).collect()
    }

    #[test]
    fn a_cube_is_a_solid_of_its_volume() {
        let m = TriMesh3::from_soup(&cube_soup(0.1)).unwrap();
        assert_eq!(m.vertices.len(), 8);
        assert!((m.signed_volume() - 1e-3).abs() < 1e-15);
    }

    #[test]
    fn an_inside_out_cube_is_flipped() {
        let mut soup = cube_soup(0.1);
        for t in &mut soup {
            t.swap(1, 2);
        }
        let m = TriMesh3::from_soup(&soup).unwrap();
        assert!((m.signed_volume() - 1e-3).abs() < 1e-15);
    }

    #[test]
    fn near_vertices_merge() {
        let mut soup = cube_soup(0.1);
        soup[0][0].x += 5e-10;
        assert_eq!(TriMesh3::from_soup(&soup).unwrap().vertices.len(), 8);
    }

    #[test]
    fn an_open_cube_is_refused() {
        let soup = &cube_soup(0.1)[1..];
        let e = TriMesh3::from_soup(soup).unwrap_err();
        assert!(e.contains("is open"), "{e}");
    }

    #[test]
    fn one_flipped_triangle_is_inconsistent() {
        let mut soup = cube_soup(0.1);
        soup[3].swap(1, 2);
        let e = TriMesh3::from_soup(&soup).unwrap_err();
        assert!(e.contains("inconsistently oriented"), "{e}");
    }

    #[test]
    fn two_interpenetrating_cubes_self_intersect() {
        let mut soup = cube_soup(0.1);
        let off = Vector3::new(0.05, 0.05, 0.05);
        soup.extend(cube_soup(0.1).iter().map(|t| t.map(|p| p + off)));
        let e = TriMesh3::from_soup(&soup).unwrap_err();
        assert!(e.contains("self-intersecting"), "{e}");
        // Apart, they are a valid (two-part) solid.
        let mut soup = cube_soup(0.1);
        let off = Vector3::new(0.2, 0.0, 0.0);
        soup.extend(cube_soup(0.1).iter().map(|t| t.map(|p| p + off)));
        assert!(TriMesh3::from_soup(&soup).is_ok());
    }

    #[test]
    fn hostile_binary_stl_is_refused_without_allocating() {
        let e = parse_stl(&[0u8; 40]).unwrap_err();
        assert!(e.contains("truncated"), "{e}");
        let mut b = vec![0u8; 84 + 50];
        b[80..84].copy_from_slice(&u32::MAX.to_le_bytes());
        let e = parse_stl(&b).unwrap_err();
        assert!(e.contains("4294967295 triangles") && e.contains("134 bytes"), "{e}");
    }

    #[test]
    fn obj_indices_negative_and_out_of_range() {
        let obj = b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf -3 -2 -1\n";
        let soup = parse_obj(obj).unwrap();
        assert_eq!(soup[0][1], Point3::new(1.0, 0.0, 0.0));
        let e = parse_obj(b"v 0 0 0\nf 1 2 3\n").unwrap_err();
        assert!(e.contains("line 2") && e.contains("index 2"), "{e}");
        let e = parse_obj(b"v 0 0 nan\n").unwrap_err();
        assert!(e.contains("non-finite"), "{e}");
    }
}
