//! The 3D map's exports and plots read back in Rust: PLY, OBJ and STL parsed here, GeoJSON by
//! serde_json, SVG by roxmltree, PNG by the `png` crate; determinism and degenerate maps. (The
//! conformance suite reads the same files with independent readers: PLY, OBJ and STL with
//! Python's trimesh, DXF with ezdxf, GeoJSON with Python's json, SVG with CairoSVG.)
//!
//! The map is the hand-built stool3d map of `tests/common/maps.rs`; what each export must hold
//! is counted by hand there and below.

use crate::harness::tempdir;
use crate::maps::{
    box_map, contour_loop, degenerate_maps, node_height, write, FULL_CELLS, LEVELS, TOP, VERTICES,
};
use haptimap::export3d::{self, Format3d};
use haptimap::map3d::*;
use serde_json::Value;
use std::collections::{BTreeMap, BTreeSet};

/// The PLY's header lines and its body as rows of six little-endian f32.
fn read_ply(bytes: &[u8]) -> (Vec<String>, Vec<[f32; 6]>) {
    let end = bytes.windows(11).position(|w| w == b"end_header\n").expect("an end_header line") + 11;
    let header =
        std::str::from_utf8(&bytes[..end]).expect("an ASCII header").lines().map(String::from).collect();
    let body = &bytes[end..];
    assert_eq!(body.len() % 24, 0, "the body is whole points of 6 floats");
    let rows = body
        .chunks(24)
        .map(|r| std::array::from_fn(|i| f32::from_le_bytes(r[4 * i..4 * i + 4].try_into().unwrap())))
        .collect();
    (header, rows)
}

#[test]
fn ply_holds_every_point_and_normal() {
    let d = tempdir();
    let m = box_map();
    let p = write(d.path(), &m, Format3d::Ply);
    let (header, raw) = read_ply(&std::fs::read(&p).unwrap());
    assert_eq!(m.cloud.len(), 130);
    assert_eq!(header[..2], ["ply", "format binary_little_endian 1.0"]);
    let body: Vec<&str> = header.iter().map(String::as_str).filter(|l| !l.starts_with("comment")).collect();
    assert_eq!(
        body[2..],
        [
            "element vertex 130",
            "property float x",
            "property float y",
            "property float z",
            "property float nx",
            "property float ny",
            "property float nz",
            "end_header"
        ]
    );
    assert_eq!(raw.len(), 130);
    for (k, c) in m.cloud.iter().enumerate() {
        for i in 0..6 {
            // float is f32: the nearest f32 to the map's value, exactly.
            assert_eq!(raw[k][i], c[i] as f32, "point {k} property {i}");
        }
    }
}

/// A triangle mesh read back: its vertices (STL's repeated corners merged where their
/// coordinates are equal) and its triangles as vertex indices.
struct Mesh {
    vertices: Vec<[f64; 3]>,
    faces: Vec<[usize; 3]>,
}

fn read_obj(text: &str) -> Mesh {
    let mut mesh = Mesh { vertices: Vec::new(), faces: Vec::new() };
    for l in text.lines() {
        let f: Vec<&str> = l.split_whitespace().collect();
        match f.first() {
            Some(&"v") => mesh.vertices.push(std::array::from_fn(|i| f[i + 1].parse().unwrap())),
            Some(&"f") => {
                assert_eq!(f.len(), 4, "a triangle: {l}");
                mesh.faces.push(std::array::from_fn(|i| f[i + 1].parse::<usize>().unwrap() - 1));
            }
            _ => {}
        }
    }
    mesh
}

fn read_stl(bytes: &[u8]) -> Mesh {
    let n = u32::from_le_bytes(bytes[80..84].try_into().unwrap()) as usize;
    assert_eq!(bytes.len(), 84 + 50 * n, "binary STL: header, count, 50 bytes per triangle");
    let mut mesh = Mesh { vertices: Vec::new(), faces: Vec::new() };
    let mut index: BTreeMap<[u32; 3], usize> = BTreeMap::new();
    for t in bytes[84..].chunks(50) {
        let f = |k: usize| f32::from_le_bytes(t[4 * k..4 * k + 4].try_into().unwrap());
        let face = std::array::from_fn(|v| {
            let p: [f32; 3] = std::array::from_fn(|i| f(3 + 3 * v + i));
            *index.entry(p.map(f32::to_bits)).or_insert_with(|| {
                mesh.vertices.push(p.map(f64::from));
                mesh.vertices.len() - 1
            })
        });
        assert_eq!(t[48..], [0, 0], "a zero attribute");
        mesh.faces.push(face);
    }
    mesh
}

/// The OBJ and the STL are the height-map mesh: two triangles per full cell, a vertex at each
/// explored node at its height, every face facing up, the winding consistent (no edge walked
/// twice the same way).
#[test]
fn obj_and_stl_are_the_height_map_mesh() {
    let d = tempdir();
    let m = box_map();
    for (format, tol) in [(Format3d::Obj, 1e-12), (Format3d::Stl, 1e-6)] {
        let bytes = std::fs::read(write(d.path(), &m, format)).unwrap();
        let mesh = match format {
            Format3d::Obj => read_obj(std::str::from_utf8(&bytes).unwrap()),
            _ => read_stl(&bytes),
        };
        assert_eq!(mesh.faces.len(), 2 * FULL_CELLS, "{format}: two triangles per full cell");
        let v = &mesh.vertices;
        // STL's repeated corners merged: both give the explored nodes.
        assert_eq!(v.len(), VERTICES, "{format}");
        let expect = [[0.0, -0.12, 0.0], [0.44, 0.12, TOP]];
        for k in 0..3 {
            let lo = v.iter().map(|p| p[k]).fold(f64::INFINITY, f64::min);
            let hi = v.iter().map(|p| p[k]).fold(f64::NEG_INFINITY, f64::max);
            assert!(
                (lo - expect[0][k]).abs() < tol && (hi - expect[1][k]).abs() < tol,
                "{format}: axis {k} from {lo} to {hi}"
            );
        }
        // Every vertex is a node of the grid at that node's height.
        for p in v {
            let (i, j) = ((p[0] / 0.02).round() as usize, ((p[1] + 0.12) / 0.04).round() as usize);
            assert!(
                (p[0] - i as f64 * 0.02).abs() < tol && (p[1] - (-0.12 + j as f64 * 0.04)).abs() < tol,
                "{p:?}"
            );
            let z = node_height(i, j)
                .unwrap_or_else(|| panic!("{format}: a vertex at unexplored node ({i}, {j})"));
            assert!((p[2] - z).abs() < tol, "{format}: node ({i}, {j}) at z {} not {z}", p[2]);
        }
        // Upward orientation: every face normal points up (the walls too: they slope over a
        // cell), so each face turns counter-clockwise seen from above; and the winding is
        // consistent: no edge is walked twice the same way.
        let mut walked = BTreeSet::new();
        for f in &mesh.faces {
            let [a, b, c] = f.map(|k| v[k]);
            let (u, w) = ([b[0] - a[0], b[1] - a[1]], [c[0] - a[0], c[1] - a[1]]);
            assert!(u[0] * w[1] - u[1] * w[0] > 0.0, "{format}: face {f:?} does not face up");
            for e in [(f[0], f[1]), (f[1], f[2]), (f[2], f[0])] {
                assert!(walked.insert(e), "{format}: edge {e:?} walked twice the same way");
            }
        }
    }
}

/// The DXF read back as its group codes: R12, a layer per corner kind, per contour level and
/// for the sweeps; 3D polylines (in millimetres) for the sweeps, the edges and the contour loops;
/// a label per corner.
#[test]
fn dxf_has_the_layers_and_3d_polylines() {
    let d = tempdir();
    let m = box_map();
    let dxf = crate::dxf::read(&std::fs::read_to_string(write(d.path(), &m, Format3d::Dxf)).unwrap());
    assert_eq!(dxf.version, "AC1009");
    for l in [
        "0",
        "CONCAVE",
        "CONTOUR_105",
        "CONTOUR_12_5",
        "CONTOUR_155",
        "CONTOUR_5",
        "CONTOUR_55",
        "CONVEX",
        "SWEEPS",
    ] {
        assert!(dxf.layers.iter().any(|g| g == l), "no layer {l}: {:?}", dxf.layers);
    }
    let count = |layer: &str, vertices: usize| {
        let ls = dxf.polylines_on(layer);
        assert!(!ls.is_empty(), "no polyline on {layer}");
        assert!(ls.iter().all(|l| l.is_3d), "{layer}: not 3D polylines");
        assert!(ls.iter().all(|l| l.vertices.len() == vertices), "{layer}");
        ls.len()
    };
    assert_eq!(count("SWEEPS", 6), 2);
    assert_eq!(count("CONVEX", 2), 2);
    assert_eq!(count("CONCAVE", 2), 2);
    for level in LEVELS {
        let layer = format!("CONTOUR_{}", export3d::level_name_mm(level));
        assert_eq!(count(&layer, 5), 1, "{layer}");
        for (a, b) in dxf.polylines_on(&layer)[0].vertices.iter().zip(contour_loop(level)) {
            let want = [b[0] * 1000.0, b[1] * 1000.0, level * 1000.0];
            assert!((0..3).all(|k| (a[k] - want[k]).abs() < 1e-3), "{layer}: {a:?} vs {want:?} mm");
        }
    }
    assert!(dxf.polylines_on("CONTOUR_155").is_empty(), "the empty level has a layer but no line");
    // The box's near top edge: convex, at x = 100 mm, z = 110 mm, from y = -40 to 40 mm.
    assert_eq!(dxf.polylines_on("CONVEX")[0].vertices, [[100.0, -40.0, 110.0], [100.0, 40.0, 110.0]]);
    let labels = dxf.texts();
    assert_eq!(labels.len(), 4);
    // `%%d` is R12's degree sign.
    assert!(labels.iter().all(|(_, t)| t == "90.0%%d"), "{labels:?}");
}

#[test]
fn geojson_has_the_contour_lines_and_the_3d_edges() {
    let d = tempdir();
    let m = box_map();
    let p = write(d.path(), &m, Format3d::Geojson);
    let v: Value = serde_json::from_str(&std::fs::read_to_string(&p).unwrap()).unwrap();
    assert_eq!(v["type"], "FeatureCollection");
    let f = v["features"].as_array().unwrap();
    // Four contour loops (the empty level has none), four edges.
    assert_eq!(f.len(), 4 + 4);
    for (x, level) in f[..4].iter().zip(LEVELS) {
        assert_eq!(x["properties"]["kind"], "contour");
        assert_eq!(x["properties"]["z"], level);
        assert_eq!(x["geometry"]["type"], "LineString");
        let c: Vec<[f64; 2]> = serde_json::from_value(x["geometry"]["coordinates"].clone()).unwrap();
        assert_eq!(c, contour_loop(level));
    }
    for (x, e) in f[4..].iter().zip(&m.edges) {
        assert_eq!(x["properties"]["kind"], e.kind.as_str());
        assert_eq!(x["properties"]["dihedral_deg"], 90.0);
        let c: Vec<[f64; 3]> = serde_json::from_value(x["geometry"]["coordinates"].clone()).unwrap();
        assert_eq!(c, e.points);
    }
}

#[test]
fn the_plan_view_svg_is_well_formed_and_draws_the_map() {
    let d = tempdir();
    let m = box_map();
    let p = write(d.path(), &m, Format3d::Svg);
    let text = std::fs::read_to_string(&p).unwrap();
    let doc = roxmltree::Document::parse(&text).expect("well-formed XML");
    let class = |c: &str| doc.descendants().filter(|n| n.attribute("class") == Some(c)).count();
    assert_eq!(class("contour"), 4);
    assert_eq!(class("sweep-track"), 2);
    assert_eq!(class("edge convex") + class("edge concave"), 4);
    let labels: Vec<&str> = doc
        .descendants()
        .filter(|n| n.attribute("class") == Some("contour-label"))
        .filter_map(|n| n.text())
        .collect();
    assert_eq!(labels, ["5 mm", "12.5 mm", "55 mm", "105 mm"]);
}

/// Decodes a PNG with the `png` crate: its size.
fn png_size(bytes: &[u8]) -> (u32, u32) {
    let decoder = png::Decoder::new(std::io::Cursor::new(bytes));
    let mut reader = decoder.read_info().expect("a PNG header");
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).expect("PNG data decodes");
    (info.width, info.height)
}

#[test]
fn the_plots_decode_at_their_size_and_their_svg_is_well_formed() {
    let m = box_map();
    for (name, (png, svg)) in [
        ("contours", haptimap::plot3d::contour_plot(&m).unwrap()),
        ("surface3d", haptimap::plot3d::surface_view(&m).unwrap()),
    ] {
        assert_eq!(png_size(&png), haptimap::plot::SIZE, "{name}");
        let doc = roxmltree::Document::parse(&svg).unwrap_or_else(|e| panic!("{name}: {e}"));
        let root = doc.root_element();
        assert_eq!([root.attribute("width"), root.attribute("height")], [Some("900"), Some("500")], "{name}");
    }
}

#[test]
fn every_export_and_plot_is_deterministic() {
    let m = box_map();
    for f in Format3d::ALL {
        assert_eq!(export3d::render(&m, f).unwrap(), export3d::render(&m.clone(), f).unwrap(), "{f}");
    }
    assert_eq!(haptimap::plot3d::contour_plot(&m).unwrap(), haptimap::plot3d::contour_plot(&m).unwrap());
    assert_eq!(haptimap::plot3d::surface_view(&m).unwrap(), haptimap::plot3d::surface_view(&m).unwrap());
    // Through a file too: the written bytes are the rendered ones.
    let d = tempdir();
    for f in Format3d::ALL {
        let p = write(d.path(), &m, f);
        assert_eq!(std::fs::read(&p).unwrap(), export3d::render(&m, f).unwrap(), "{f}");
    }
}

#[test]
fn json_is_the_map() {
    let m = box_map();
    let back: Map3d = serde_json::from_slice(&export3d::render(&m, Format3d::Json).unwrap()).unwrap();
    assert_eq!(back, m);
    assert_eq!(export3d::render(&m, Format3d::Json).unwrap(), export3d::map_json(&m).into_bytes());
}

#[test]
fn degenerate_maps_export_to_valid_empty_files() {
    for (k, m) in degenerate_maps().iter().enumerate() {
        let ply = export3d::render(m, Format3d::Ply).unwrap();
        let text = String::from_utf8_lossy(&ply);
        assert!(text.contains("element vertex 0\n") && ply.ends_with(b"end_header\n"), "{k}: {text}");
        let stl = export3d::render(m, Format3d::Stl).unwrap();
        assert_eq!(stl.len(), 84, "{k}: header and a zero count");
        assert_eq!(stl[80..], [0, 0, 0, 0]);
        let obj = String::from_utf8(export3d::render(m, Format3d::Obj).unwrap()).unwrap();
        assert!(!obj.lines().any(|l| l.starts_with("v ") || l.starts_with("f ")), "{k}");
        let gj: Value = serde_json::from_slice(&export3d::render(m, Format3d::Geojson).unwrap()).unwrap();
        assert_eq!(gj["type"], "FeatureCollection");
        assert_eq!(gj["features"].as_array().unwrap().len(), m.edges.len(), "{k}: no contour lines");
        let svg = String::from_utf8(export3d::render(m, Format3d::Svg).unwrap()).unwrap();
        roxmltree::Document::parse(&svg).unwrap_or_else(|e| panic!("{k}: {e}"));
        let json: Map3d = serde_json::from_slice(&export3d::render(m, Format3d::Json).unwrap()).unwrap();
        assert_eq!(&json, m);
        for (png, svg) in
            [haptimap::plot3d::contour_plot(m).unwrap(), haptimap::plot3d::surface_view(m).unwrap()]
        {
            assert_eq!(png_size(&png), haptimap::plot::SIZE, "{k}");
            roxmltree::Document::parse(&svg).unwrap_or_else(|e| panic!("{k}: {e}"));
        }
        // The DXF reads back, with sweep lines where the map has sweeps.
        let dxf = std::str::from_utf8(&export3d::render(m, Format3d::Dxf).unwrap()).unwrap().to_string();
        let dxf = crate::dxf::read(&dxf);
        assert_eq!(dxf.polylines_on("SWEEPS").is_empty(), m.sweeps.is_empty(), "{k}");
    }
}
