//! haptimap's exports opened by independent readers: the 2D map's DXF by a CAD library
//! (Python's ezdxf, audited); the 3D map's PLY, OBJ and STL by trimesh, its DXF by ezdxf, its
//! GeoJSON by Python's json, its SVG and plots by CairoSVG; the figure of `reproduce` by Pillow
//! and CairoSVG. The maps are the hand-built ones the default suite reads back in Rust
//! (`tests/common/maps.rs`).

use crate::checkers::{run_python, run_script};
use crate::harness::{run_in, said, tempdir};
use crate::maps::{
    box_map, contour_loop, degenerate_maps, node_height, stool_map, write, FULL_CELLS, LEVELS, TOP, VERTICES,
};
use haptimap::export::{self, Format};
use haptimap::export3d::{self, Format3d};
use haptimap::scene::builtin;

/// Reads a DXF file with ezdxf, audits it and reports what it found, as JSON.
const EZDXF_SCRIPT: &str = r#"
import json, sys
import ezdxf
doc = ezdxf.readfile(sys.argv[1])
auditor = doc.audit()
msp = doc.modelspace()
print(json.dumps({
    "version": doc.dxfversion,
    "errors": [str(e.message) for e in auditor.errors],
    "layers": sorted(layer.dxf.name for layer in doc.layers),
    "entities": [[e.dxftype(), e.dxf.layer] for e in msp],
    "map": [[v.dxf.location.x, v.dxf.location.y]
            for p in msp.query('POLYLINE[layer=="MAP"]') for v in p.vertices],
    "truth": len([v for p in msp.query('POLYLINE[layer=="TRUTH"]') for v in p.vertices]),
    "labels": [t.plain_text() for t in msp.query("TEXT")],
}))
"#;

#[test]
fn dxf_opens_and_audits_clean_in_ezdxf() {
    let _turn = crate::live::not_real_time();
    let d = tempdir();
    let m = stool_map();
    let truth = builtin::stool().profile().points;
    let p = export::write(&m, Format::Dxf, Some(&truth), &d.path().join("stool.dxf")).unwrap();
    let r = run_python(EZDXF_SCRIPT, &[&p]);
    assert_eq!(r["version"], "AC1009");
    assert_eq!(r["errors"], serde_json::json!([]), "ezdxf audit errors");
    for layer in ["MAP", "CONVEX", "CONCAVE", "TRUTH"] {
        assert!(
            r["layers"].as_array().unwrap().iter().any(|l| l == layer),
            "no layer {layer}: {}",
            r["layers"]
        );
    }
    let map: Vec<[f64; 2]> = serde_json::from_value(r["map"].clone()).unwrap();
    assert_eq!(map.len(), m.polyline.len());
    for (a, b) in map.iter().zip(&m.polyline) {
        assert!(
            (a[0] - b[0] * 1000.0).abs() < 1e-6 && (a[1] - b[1] * 1000.0).abs() < 1e-6,
            "{a:?} vs {b:?} m"
        );
    }
    assert_eq!(r["truth"], truth.len());
    let ents: Vec<(String, String)> = serde_json::from_value(r["entities"].clone()).unwrap();
    let count = |kind: &str, layer: &str| ents.iter().filter(|(k, l)| k == kind && l == layer).count();
    assert_eq!(count("POINT", "CONVEX"), 2);
    assert_eq!(count("POINT", "CONCAVE"), 2);
    assert_eq!(count("TEXT", "CONVEX") + count("TEXT", "CONCAVE"), 4);
    assert_eq!(count("POLYLINE", "MAP"), 1);
    assert_eq!(r["labels"], serde_json::json!(["90.0°", "90.0°", "90.0°", "90.0°"]));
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
    let _turn = crate::live::not_real_time();
    let d = tempdir();
    let m = box_map();
    let p = write(d.path(), &m, Format3d::Ply);
    let r = run_python(TRIMESH_PLY, &[&p]);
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
    let _turn = crate::live::not_real_time();
    let d = tempdir();
    let m = box_map();
    for (format, tol) in [(Format3d::Obj, 1e-12), (Format3d::Stl, 1e-6)] {
        let p = write(d.path(), &m, format);
        let r = run_python(TRIMESH_MESH, &[&p]);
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
    let _turn = crate::live::not_real_time();
    let d = tempdir();
    let m = box_map();
    let p = write(d.path(), &m, Format3d::Dxf);
    let r = run_python(EZDXF, &[&p]);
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
fn geojson_reads_in_pythons_json() {
    let _turn = crate::live::not_real_time();
    let d = tempdir();
    let p = write(d.path(), &box_map(), Format3d::Geojson);
    let r = run_python(PY_JSON, &[&p]);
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

#[test]
fn the_plan_view_svg_renders_in_cairosvg() {
    let _turn = crate::live::not_real_time();
    let d = tempdir();
    let p = write(d.path(), &box_map(), Format3d::Svg);
    let r = run_python(CAIROSVG, &[&p]);
    let size: [u32; 2] = serde_json::from_value(r["size"].clone()).unwrap();
    assert!(size[0] > 100 && size[1] > 50, "{size:?}");
    assert!(r["colours"].as_u64().unwrap() > 4, "the drawing is blank: {r}");
}

#[test]
fn the_plots_svg_renders_in_cairosvg_at_their_size() {
    let _turn = crate::live::not_real_time();
    let d = tempdir();
    let m = box_map();
    for (name, (_, svg)) in [
        ("contours", haptimap::plot3d::contour_plot(&m).unwrap()),
        ("surface3d", haptimap::plot3d::surface_view(&m).unwrap()),
    ] {
        let p = d.path().join(format!("{name}.svg"));
        std::fs::write(&p, &svg).unwrap();
        let r = run_python(CAIROSVG, &[&p]);
        assert_eq!(r["size"], serde_json::json!([900, 500]), "{name}");
    }
}

/// Maps with nothing to draw (`tests/common/maps.rs`): ezdxf audits the DXF clean, cairosvg
/// draws the SVG, trimesh reads the empty point cloud (as an empty scene).
#[test]
fn degenerate_maps_export_to_files_the_readers_take() {
    let _turn = crate::live::not_real_time();
    let d = tempdir();
    for (k, m) in degenerate_maps().iter().enumerate() {
        let sub = d.path().join(k.to_string());
        let p = write(&sub, m, Format3d::Dxf);
        let r = run_python(EZDXF, &[&p]);
        assert_eq!(r["errors"], serde_json::json!([]), "{k}");
        assert_eq!(r["lines"].get("SWEEPS").is_some(), !m.sweeps.is_empty(), "{k}");
        run_python(CAIROSVG, &[&write(&sub, m, Format3d::Svg)]);
    }
    let p = write(d.path(), &degenerate_maps()[0], Format3d::Ply);
    let r = run_python(TRIMESH_PLY, &[&p]);
    assert_eq!((&r["n"], &r["raw"]), (&serde_json::json!(0), &serde_json::json!([])));
}

/// The figure of `reproduce`, opened by independent code: Pillow decodes the PNG, CairoSVG
/// renders the SVG, both at 1920 × 950, the rendering not blank.
#[test]
fn the_reproduced_figure_opens_in_pillow_and_cairosvg() {
    let _turn = crate::live::not_real_time();
    let d = tempdir();
    let o = run_in(d.path(), &["reproduce", "--out", "fig", "--jobs", "2"]);
    assert!(o.status.success(), "{}", said(&o));
    let script = r#"
import sys, io
from PIL import Image
import cairosvg
png = Image.open(sys.argv[1]); png.load()
assert png.size == (1920, 950), png.size
svg = Image.open(io.BytesIO(cairosvg.svg2png(url=sys.argv[2])))
assert svg.size == (1920, 950), svg.size
dark = sum(1 for p in svg.convert("L").getdata() if p < 128)
assert dark > 10000, dark
print("ok", png.size, dark)
"#;
    let fig = d.path().join("fig");
    run_script(script, &[fig.join("table1.png"), fig.join("table1.svg")]);
}
