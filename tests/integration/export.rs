//! Map files and their exports: the map JSON round trip and its errors, the DXF read by a real
//! CAD library (Python's ezdxf), and `haptimap export` end to end.

use crate::harness::{run_in, said, tempdir};
use haptimap::export::{self, Format};
use haptimap::map::CornerKind;
use haptimap::map::{ContourMap, Discontinuity, MapSample, Source, ToolInfo};
use haptimap::scene::builtin;
use std::path::Path;

/// A hand-built map of the stool: table, up the near wall, top, down the far wall, table.
fn stool_map() -> ContourMap {
    let tool = ToolInfo { roller_radius: 0.02, axis_offset: [0.0, -0.1] };
    let source = Source {
        kind: "simulation".into(),
        scene: Some("stool".into()),
        log: None,
        method: Some("m2".into()),
        settings: serde_json::json!({ "seed": 3 }),
    };
    let mut m = ContourMap::empty(tool, source);
    m.polyline = vec![[0.0, 0.0], [0.1, 0.0], [0.1, 0.11], [0.34, 0.11], [0.34, 0.0], [0.44, 0.0]];
    let kinds = [CornerKind::Concave, CornerKind::Convex, CornerKind::Convex, CornerKind::Concave];
    m.discontinuities = kinds
        .iter()
        .enumerate()
        .map(|(i, &kind)| Discontinuity {
            position: m.polyline[i + 1],
            kind,
            turn_deg: 90.0,
            interior_deg: if kind == CornerKind::Convex { 90.0 } else { 270.0 },
            confidence: 1.0,
            t: 5.0 + 6.0 * i as f64,
            vertex: i + 1,
        })
        .collect();
    m.samples = Some(
        (0..20)
            .map(|i| MapSample {
                t: i as f64 / 10.0,
                axis: [i as f64 * 5.0 / 1000.0, 0.02],
                point: [i as f64 * 5.0 / 1000.0, 0.0],
                normal: [0.0, 1.0],
                force: 10.0,
                mapped: true,
            })
            .collect(),
    );
    m
}

fn write_map(dir: &Path, name: &str, map: &ContourMap) -> std::path::PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, map.to_json()).unwrap();
    p
}

#[test]
fn map_json_round_trips() {
    let m = stool_map();
    let back = ContourMap::from_json(&m.to_json(), Path::new("m.json")).unwrap();
    assert_eq!(back, m);
    // And through a file.
    let d = tempdir();
    let p = write_map(d.path(), "m.json", &m);
    assert_eq!(ContourMap::load(&p).unwrap(), m);
}

#[test]
fn from_json_says_what_is_wrong() {
    let p = Path::new("maps/bad.json");
    let err = |text: &str| ContourMap::from_json(text, p).unwrap_err().to_string();
    let e = err("{ not json");
    assert!(e.contains("maps/bad.json") && e.contains("not valid JSON"), "{e}");
    let e = err(r#"{"format": "geojson", "version": 1}"#);
    assert!(e.contains("format is `geojson`") && e.contains("haptimap.map"), "{e}");
    let e = err(r#"{"version": 1}"#);
    assert!(e.contains("no `format`"), "{e}");
    let mut v: serde_json::Value = serde_json::from_str(&stool_map().to_json()).unwrap();
    v["version"] = 7.into();
    let e = err(&v.to_string());
    assert!(e.contains("version 7") && e.contains("reads version 1"), "{e}");
    v["version"] = 1.into();
    v["polyline"] = "oops".into();
    let e = err(&v.to_string());
    assert!(e.contains("not a valid map"), "{e}");
}

/// Reads a DXF file with ezdxf, audits it and reports what it found, as JSON.
const EZDXF_SCRIPT: &str = r#"
import json, sys
try:
    import ezdxf
except ImportError:
    sys.exit(3)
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
    let d = tempdir();
    let m = stool_map();
    let truth = builtin::stool().profile().points;
    let p = export::write(&m, Format::Dxf, Some(&truth), &d.path().join("stool.dxf")).unwrap();
    let o = match crate::harness::python().arg("-c").arg(EZDXF_SCRIPT).arg(&p).output() {
        Ok(o) => o,
        Err(e) => panic!("cannot run python3 ({e}): this test needs Python 3 with ezdxf (pip install ezdxf)"),
    };
    if o.status.code() == Some(3) {
        panic!("the Python package ezdxf is missing: pip install ezdxf");
    }
    assert!(o.status.success(), "ezdxf failed to read the DXF: {}", said(&o));
    let r: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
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

#[test]
fn export_writes_every_format_next_to_the_map() {
    let d = tempdir();
    let m = stool_map();
    write_map(d.path(), "stool-m2.json", &m);
    for (f, format, ext) in [
        (Format::Svg, "svg", "svg"),
        (Format::GeoJson, "geojson", "geojson"),
        (Format::Csv, "csv", "csv"),
        (Format::Dxf, "dxf", "dxf"),
    ] {
        let o = run_in(d.path(), &["export", "stool-m2.json", "--format", format]);
        assert!(o.status.success(), "{}", said(&o));
        let out = d.path().join(format!("stool-m2.{ext}"));
        assert!(String::from_utf8_lossy(&o.stdout).contains(&format!("stool-m2.{ext}")), "{}", said(&o));
        let bytes = std::fs::read(&out).unwrap_or_else(|e| panic!("{}: {e}", out.display()));
        let truth = builtin::stool().profile().points;
        let expect = export::render(&m, f, f.draws_truth().then_some(&truth[..]));
        assert_eq!(bytes, expect, "{format} differs from the library's render");
    }
    let svg = std::fs::read_to_string(d.path().join("stool-m2.svg")).unwrap();
    let doc = roxmltree::Document::parse(&svg).unwrap();
    assert!(
        doc.descendants().any(|n| n.attribute("id") == Some("truth")),
        "no ground truth from the built-in scene"
    );
    let dxf = std::fs::read_to_string(d.path().join("stool-m2.dxf")).unwrap();
    assert!(dxf.contains("\n  8\nTRUTH\n"));
    let gj: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.path().join("stool-m2.geojson")).unwrap()).unwrap();
    assert_eq!(gj["features"].as_array().unwrap().len(), 5);
    let csv = std::fs::read_to_string(d.path().join("stool-m2.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 6 + 4);
}

#[test]
fn export_honours_output_and_json_needs_it() {
    let d = tempdir();
    let m = stool_map();
    write_map(d.path(), "m.json", &m);
    // Exporting onto the input map is refused before anything is written: a usage error.
    let o = run_in(d.path(), &["export", "m.json", "--format", "json"]);
    assert_eq!(o.status.code(), Some(2), "{}", said(&o));
    assert!(String::from_utf8_lossy(&o.stderr).contains("-o"), "{}", said(&o));
    let o = run_in(d.path(), &["export", "m.json", "--format", "json", "-o", "./m.json"]);
    assert_eq!(o.status.code(), Some(2), "{}", said(&o));
    assert_eq!(std::fs::read_to_string(d.path().join("m.json")).unwrap(), m.to_json());
    // `-o -` is standard output.
    let o = run_in(d.path(), &["export", "m.json", "--format", "json", "-o", "-"]);
    assert!(o.status.success(), "{}", said(&o));
    assert_eq!(String::from_utf8_lossy(&o.stdout), m.to_json());
    assert!(!d.path().join("-").exists());
    let o = run_in(d.path(), &["export", "m.json", "--format", "json", "-o", "out/copy.json", "-q"]);
    assert!(o.status.success(), "{}", said(&o));
    assert!(o.stdout.is_empty());
    assert_eq!(std::fs::read_to_string(d.path().join("out/copy.json")).unwrap(), m.to_json());
    let o = run_in(d.path(), &["export", "m.json", "-f", "svg", "--output", "pic.svg"]);
    assert!(o.status.success(), "{}", said(&o));
    assert!(d.path().join("pic.svg").exists());
    assert!(!d.path().join("m.svg").exists());
}

#[test]
fn export_of_a_bad_map_exits_1_naming_the_file() {
    let d = tempdir();
    std::fs::write(d.path().join("junk.json"), "this is not json").unwrap();
    let o = run_in(d.path(), &["export", "junk.json", "--format", "svg"]);
    assert_eq!(o.status.code(), Some(1), "{}", said(&o));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("junk.json") && err.contains("not valid JSON"), "{err}");
    assert!(!d.path().join("junk.svg").exists());

    let mut v: serde_json::Value = serde_json::from_str(&stool_map().to_json()).unwrap();
    v["version"] = 2.into();
    std::fs::write(d.path().join("future.json"), v.to_string()).unwrap();
    let o = run_in(d.path(), &["export", "future.json", "--format", "csv"]);
    assert_eq!(o.status.code(), Some(1), "{}", said(&o));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("future.json") && err.contains("version 2"), "{err}");
}

#[test]
fn export_of_a_missing_file_exits_1() {
    let d = tempdir();
    let o = run_in(d.path(), &["export", "nowhere.json", "--format", "dxf"]);
    assert_eq!(o.status.code(), Some(1), "{}", said(&o));
    assert!(String::from_utf8_lossy(&o.stderr).contains("nowhere.json"), "{}", said(&o));
}

#[test]
fn export_of_an_unknown_format_is_a_usage_error() {
    let d = tempdir();
    write_map(d.path(), "m.json", &stool_map());
    let o = run_in(d.path(), &["export", "m.json", "--format", "pdf"]);
    assert_eq!(o.status.code(), Some(2), "{}", said(&o));
}
