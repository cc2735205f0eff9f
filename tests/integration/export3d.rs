//! The 3D map's exports and plots read by independent readers: PLY, OBJ and STL by Python's
//! trimesh, DXF by ezdxf, GeoJSON by serde_json and Python's json, SVG by roxmltree and
//! cairosvg, PNG by the `png` crate; determinism and degenerate maps.
//!
//! The map is built by hand: the stool3d box (0.24 × 0.20 × 0.11 at x 0.10–0.34, y ±0.10) on
//! a 23 × 7 height map (x 0 … 0.44 every 0.02, y −0.12 … 0.12 every 0.04) with six unexplored
//! nodes, two sweeps (y = ∓0.04) with their four corners each, the four edges they link, four
//! contour loops (5, 12.5, 55 and 105 mm) and an empty level (155 mm), and a cloud of 130
//! points. What each export must hold is counted by hand below.

use crate::harness::{said, tempdir};
use haptimap::export3d::{self, Format3d};
use haptimap::map::{CornerKind, Source};
use haptimap::map3d::model::{FORMAT, VERSION};
use haptimap::map3d::*;
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::Command;

/// The box top \[m\].
const TOP: f64 = 0.11;
/// Height-map grid: nodes in x and y.
const NX: usize = 23;
const NY: usize = 7;
/// Cells with all four nodes explored: 22 × 6, less 5 along the unexplored start of row 0
/// (nodes i = 0 … 4) and 1 at the unexplored corner node (22, 6).
const FULL_CELLS: usize = 22 * 6 - 5 - 1;
/// Explored nodes, every one in some full cell: 23 × 7 − 6.
const VERTICES: usize = NX * NY - 6;
/// Contour levels \[m\] with one loop each, and one above the box with none.
const LEVELS: [f64; 4] = [0.005, 0.0125, 0.055, 0.105];
const EMPTY_LEVEL: f64 = 0.155;

/// The height of node (i, j), `None` where unexplored.
fn node_height(i: usize, j: usize) -> Option<f64> {
    if (j == 0 && i <= 4) || (i == 22 && j == 6) {
        return None;
    }
    let (x, y) = (i as f64 * 0.02, -0.12 + j as f64 * 0.04);
    Some(if (0.1..=0.34).contains(&x) && y.abs() <= 0.1 { TOP } else { 0.0 })
}

/// A contour loop at level `z` around the box, where marching squares puts it on this grid.
fn contour_loop(z: f64) -> Vec<[f64; 2]> {
    let (xa, xb) = (0.08 + 0.02 * z / TOP, 0.36 - 0.02 * z / TOP);
    let yb = 0.12 - 0.04 * z / TOP;
    vec![[xa, -yb], [xb, -yb], [xb, yb], [xa, yb], [xa, -yb]]
}

/// The hand-built stool3d map.
fn box_map() -> Map3d {
    let kinds = [CornerKind::Concave, CornerKind::Convex, CornerKind::Convex, CornerKind::Concave];
    let sweeps: Vec<SweepMap> = [-0.04, 0.04]
        .iter()
        .map(|&y| {
            let polyline = vec![
                [0.0, y, 0.0],
                [0.1, y, 0.0],
                [0.1, y, TOP],
                [0.34, y, TOP],
                [0.34, y, 0.0],
                [0.44, y, 0.0],
            ];
            let discontinuities = (0..4)
                .map(|k| Discontinuity3d {
                    position: polyline[k + 1],
                    kind: kinds[k],
                    turn_deg: 90.0,
                    confidence: 0.9,
                })
                .collect();
            SweepMap { y, polyline, discontinuities }
        })
        .collect();
    let edges = (0..4)
        .map(|k| Edge3d {
            kind: kinds[k],
            points: vec![sweeps[0].polyline[k + 1], sweeps[1].polyline[k + 1]],
            dihedral_deg: 90.0,
            direction: [0.0, 1.0, 0.0],
            sweeps: vec![0, 1],
            confidence: 0.97,
        })
        .collect();
    let z = (0..NY).map(|j| (0..NX).map(|i| node_height(i, j)).collect()).collect();
    let heightmap = HeightMap { x0: 0.0, y0: -0.12, dx: 0.02, dy: 0.04, nx: NX, ny: NY, z };
    let mut contours: Vec<ContourLevel> =
        LEVELS.iter().map(|&z| ContourLevel { z, lines: vec![contour_loop(z)] }).collect();
    contours.push(ContourLevel { z: EMPTY_LEVEL, lines: Vec::new() });
    let mut cloud = Vec::new();
    for y in [-0.04, 0.04] {
        for k in 0..45 {
            let x = f64::from(k) / 100.0;
            let z = if (0.1..=0.34).contains(&x) { TOP } else { 0.0 };
            cloud.push([x, y, z, 0.0, 0.0, 1.0]);
        }
        for k in 1..=10 {
            let z = f64::from(k) / 100.0;
            cloud.push([0.1, y, z, -1.0, 0.0, 0.0]);
            cloud.push([0.34, y, z, 0.6, 0.0, 0.8]);
        }
    }
    Map3d {
        format: FORMAT.into(),
        version: VERSION,
        units: "m".into(),
        frame: "world".into(),
        tool: Tool3dInfo { shape: "ball".into(), radius: 0.02, axis_offset: [0.0, 0.0, -0.1] },
        sweeps,
        edges,
        heightmap,
        contours,
        cloud,
        samples: 4321,
        source: Source {
            kind: "simulation".into(),
            scene: Some("stool3d".into()),
            log: None,
            method: Some("m3".into()),
            settings: serde_json::json!({ "seed": 1 }),
        },
    }
}

/// Maps with nothing to draw: no cloud, an all-null height map, no contours, and no sweeps or
/// edges either; and a 0 × 0 height map.
fn degenerate_maps() -> Vec<Map3d> {
    let mut a = box_map();
    a.cloud.clear();
    a.contours.clear();
    for row in &mut a.heightmap.z {
        row.iter_mut().for_each(|z| *z = None);
    }
    let mut b = a.clone();
    b.sweeps.clear();
    b.edges.clear();
    let mut c = b.clone();
    c.heightmap = HeightMap { x0: 0.0, y0: 0.0, dx: 0.01, dy: 0.01, nx: 0, ny: 0, z: Vec::new() };
    vec![a, b, c]
}

/// `python3` with the harness's checkers (trimesh among them).
fn python() -> Command {
    crate::harness::python()
}

/// Runs a Python `script` on `file` and parses what it prints as JSON.
fn run_python(script: &str, file: &Path) -> Value {
    let o = python().arg("-c").arg(script).arg(file).output().expect("python3 runs");
    assert!(o.status.success(), "the Python reader failed on {}: {}", file.display(), said(&o));
    serde_json::from_slice(&o.stdout).unwrap_or_else(|e| panic!("{e}: {}", said(&o)))
}

/// Writes the map in `format` into `dir` and returns the path.
fn write(dir: &Path, map: &Map3d, format: Format3d) -> PathBuf {
    export3d::write(map, format, &dir.join(format!("stool3d-m3.{format}"))).unwrap()
}

const TRIMESH_PLY: &str = r#"
import json, sys
import numpy as np, trimesh
pc = trimesh.load(sys.argv[1], process=False)
data = open(sys.argv[1], "rb").read()
end = data.index(b"end_header\n") + len(b"end_header\n")
raw = np.frombuffer(data[end:], dtype="<f4").reshape(-1, 6)
# An empty cloud loads as an empty Scene.
vertices = pc.vertices.tolist() if hasattr(pc, "vertices") else [
    v for g in pc.geometry.values() for v in g.vertices.tolist()]
print(json.dumps({
    "type": type(pc).__name__,
    "n": len(vertices),
    "vertices": vertices,
    "raw": raw.tolist(),
    "header": data[:end].decode("ascii").splitlines(),
}))
"#;

#[test]
fn ply_reads_back_in_trimesh_with_every_point_and_normal() {
    let d = tempdir();
    let m = box_map();
    let p = write(d.path(), &m, Format3d::Ply);
    let r = run_python(TRIMESH_PLY, &p);
    assert_eq!(r["type"], "PointCloud");
    assert_eq!(r["n"], 130);
    assert_eq!(m.cloud.len(), 130);
    let header: Vec<String> = serde_json::from_value(r["header"].clone()).unwrap();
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
    let v: Vec<[f64; 3]> = serde_json::from_value(r["vertices"].clone()).unwrap();
    let raw: Vec<[f64; 6]> = serde_json::from_value(r["raw"].clone()).unwrap();
    assert_eq!(raw.len(), 130);
    for (k, c) in m.cloud.iter().enumerate() {
        for i in 0..6 {
            // float is f32: the nearest f32 to the map's value, exactly.
            assert_eq!(raw[k][i], f64::from(c[i] as f32), "point {k} property {i}");
        }
        for i in 0..3 {
            assert_eq!(v[k][i], f64::from(c[i] as f32), "trimesh's point {k} coordinate {i}");
        }
    }
}

const TRIMESH_MESH: &str = r#"
import json, sys
import trimesh
m = trimesh.load(sys.argv[1], force="mesh")
print(json.dumps({
    "faces": len(m.faces),
    "vertices": m.vertices.tolist(),
    "bounds": m.bounds.tolist(),
    "normal_z_min": float(m.face_normals[:, 2].min()),
    "winding_consistent": bool(m.is_winding_consistent),
}))
"#;

#[test]
fn obj_and_stl_are_the_height_map_mesh_in_trimesh() {
    let d = tempdir();
    let m = box_map();
    for (format, tol) in [(Format3d::Obj, 1e-12), (Format3d::Stl, 1e-6)] {
        let p = write(d.path(), &m, format);
        let r = run_python(TRIMESH_MESH, &p);
        assert_eq!(r["faces"], 2 * FULL_CELLS, "{format}: two triangles per full cell");
        let v: Vec<[f64; 3]> = serde_json::from_value(r["vertices"].clone()).unwrap();
        // trimesh merges STL's repeated corners: both give the explored nodes.
        assert_eq!(v.len(), VERTICES, "{format}");
        let b: [[f64; 3]; 2] = serde_json::from_value(r["bounds"].clone()).unwrap();
        let expect = [[0.0, -0.12, 0.0], [0.44, 0.12, TOP]];
        for k in 0..3 {
            assert!(
                (b[0][k] - expect[0][k]).abs() < tol && (b[1][k] - expect[1][k]).abs() < tol,
                "{format}: {b:?}"
            );
        }
        // Every vertex is a node of the grid at that node's height.
        for p in &v {
            let (i, j) = ((p[0] / 0.02).round() as usize, ((p[1] + 0.12) / 0.04).round() as usize);
            assert!(
                (p[0] - i as f64 * 0.02).abs() < tol && (p[1] - (-0.12 + j as f64 * 0.04)).abs() < tol,
                "{p:?}"
            );
            let z = node_height(i, j)
                .unwrap_or_else(|| panic!("{format}: a vertex at unexplored node ({i}, {j})"));
            assert!((p[2] - z).abs() < tol, "{format}: node ({i}, {j}) at z {} not {z}", p[2]);
        }
        // Upward orientation: every face normal points up (the walls too: they slope over a cell).
        assert!(r["normal_z_min"].as_f64().unwrap() > 0.0, "{format}: {}", r["normal_z_min"]);
        assert_eq!(r["winding_consistent"], true, "{format}");
    }
}

const EZDXF: &str = r#"
import json, sys
import ezdxf
doc = ezdxf.readfile(sys.argv[1])
auditor = doc.audit()
msp = doc.modelspace()
lines = {}
for p in msp.query("POLYLINE"):
    lines.setdefault(p.dxf.layer, []).append({
        "is_3d": p.is_3d_polyline,
        "vertices": [[v.dxf.location.x, v.dxf.location.y, v.dxf.location.z] for v in p.vertices],
    })
print(json.dumps({
    "version": doc.dxfversion,
    "errors": [str(e.message) for e in auditor.errors],
    "layers": sorted(layer.dxf.name for layer in doc.layers),
    "lines": lines,
    "labels": [[t.dxf.layer, t.plain_text()] for t in msp.query("TEXT")],
}))
"#;

#[test]
fn dxf_layers_and_3d_polylines_in_ezdxf() {
    let d = tempdir();
    let m = box_map();
    let p = write(d.path(), &m, Format3d::Dxf);
    let r = run_python(EZDXF, &p);
    assert_eq!(r["version"], "AC1009");
    assert_eq!(r["errors"], serde_json::json!([]), "ezdxf audit errors");
    let mut layers: Vec<&str> = vec![
        "0",
        "CONCAVE",
        "CONTOUR_105",
        "CONTOUR_12_5",
        "CONTOUR_155",
        "CONTOUR_5",
        "CONTOUR_55",
        "CONVEX",
        "SWEEPS",
    ];
    layers.sort_unstable();
    let got: Vec<String> = serde_json::from_value(r["layers"].clone()).unwrap();
    // ezdxf may add its own standard layers (Defpoints); ours are all there.
    for l in &layers {
        assert!(got.iter().any(|g| g == l), "no layer {l}: {got:?}");
    }
    let lines = &r["lines"];
    let count = |layer: &str, vertices: usize| {
        let ls = lines[layer].as_array().unwrap_or_else(|| panic!("no polyline on {layer}"));
        assert!(ls.iter().all(|l| l["is_3d"] == true), "{layer}: not 3D polylines");
        assert!(ls.iter().all(|l| l["vertices"].as_array().unwrap().len() == vertices), "{layer}");
        ls.len()
    };
    assert_eq!(count("SWEEPS", 6), 2);
    assert_eq!(count("CONVEX", 2), 2);
    assert_eq!(count("CONCAVE", 2), 2);
    for level in LEVELS {
        let layer = format!("CONTOUR_{}", export3d::level_name_mm(level));
        assert_eq!(count(&layer, 5), 1, "{layer}");
        let v: Vec<[f64; 3]> = serde_json::from_value(lines[&layer][0]["vertices"].clone()).unwrap();
        for (a, b) in v.iter().zip(contour_loop(level)) {
            let want = [b[0] * 1000.0, b[1] * 1000.0, level * 1000.0];
            assert!((0..3).all(|k| (a[k] - want[k]).abs() < 1e-3), "{layer}: {a:?} vs {want:?} mm");
        }
    }
    assert!(lines.get("CONTOUR_155").is_none(), "the empty level has a layer but no line");
    // The box's near top edge: convex, at x = 100 mm, z = 110 mm, from y = -40 to 40 mm.
    let convex: Vec<[f64; 3]> = serde_json::from_value(lines["CONVEX"][0]["vertices"].clone()).unwrap();
    assert_eq!(convex, [[100.0, -40.0, 110.0], [100.0, 40.0, 110.0]]);
    let labels: Vec<(String, String)> = serde_json::from_value(r["labels"].clone()).unwrap();
    assert_eq!(labels.len(), 4);
    assert!(labels.iter().all(|(_, t)| t == "90.0°"), "{labels:?}");
}

const PY_JSON: &str = r#"
import json, sys
fc = json.load(open(sys.argv[1]))
print(json.dumps({
    "type": fc["type"],
    "kinds": [f["properties"]["kind"] for f in fc["features"]],
    "z": [f["properties"].get("z") for f in fc["features"]],
    "dims": [len(f["geometry"]["coordinates"][0]) for f in fc["features"]],
}))
"#;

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
    let r = run_python(PY_JSON, &p);
    assert_eq!(r["type"], "FeatureCollection");
    assert_eq!(
        r["kinds"],
        serde_json::json!([
            "contour", "contour", "contour", "contour", "concave", "convex", "convex", "concave"
        ])
    );
    assert_eq!(r["z"], serde_json::json!([0.005, 0.0125, 0.055, 0.105, null, null, null, null]));
    assert_eq!(r["dims"], serde_json::json!([2, 2, 2, 2, 3, 3, 3, 3]));
}

const CAIROSVG: &str = r#"
import json, sys, io
import cairosvg
from PIL import Image
png = cairosvg.svg2png(url=sys.argv[1])
im = Image.open(io.BytesIO(png)).convert("RGB")
colours = set(im.getdata())
print(json.dumps({"size": im.size, "colours": len(colours)}))
"#;

#[test]
fn the_plan_view_svg_is_well_formed_and_renders_in_cairosvg() {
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
    let r = run_python(CAIROSVG, &p);
    let size: [u32; 2] = serde_json::from_value(r["size"].clone()).unwrap();
    assert!(size[0] > 100 && size[1] > 50, "{size:?}");
    assert!(r["colours"].as_u64().unwrap() > 4, "the drawing is blank: {r}");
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
fn the_plots_decode_at_their_size_and_their_svg_renders() {
    let d = tempdir();
    let m = box_map();
    for (name, (png, svg)) in [
        ("contours", haptimap::plot3d::contour_plot(&m).unwrap()),
        ("surface3d", haptimap::plot3d::surface_view(&m).unwrap()),
    ] {
        assert_eq!(png_size(&png), haptimap::plot::SIZE, "{name}");
        roxmltree::Document::parse(&svg).unwrap_or_else(|e| panic!("{name}: {e}"));
        let p = d.path().join(format!("{name}.svg"));
        std::fs::write(&p, &svg).unwrap();
        let r = run_python(CAIROSVG, &p);
        assert_eq!(r["size"], serde_json::json!([900, 500]), "{name}");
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
    let d = tempdir();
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
        // The readers take them: ezdxf audits the DXF clean, cairosvg draws the SVG.
        let sub = d.path().join(k.to_string());
        let p = write(&sub, m, Format3d::Dxf);
        let r = run_python(EZDXF, &p);
        assert_eq!(r["errors"], serde_json::json!([]), "{k}");
        assert_eq!(r["lines"].get("SWEEPS").is_some(), !m.sweeps.is_empty(), "{k}");
        run_python(CAIROSVG, &write(&sub, m, Format3d::Svg));
    }
    // trimesh reads the empty point cloud (as an empty scene), and the header says 0.
    let p = write(d.path(), &degenerate_maps()[0], Format3d::Ply);
    let r = run_python(TRIMESH_PLY, &p);
    assert_eq!((&r["n"], &r["raw"]), (&serde_json::json!(0), &serde_json::json!([])));
}
