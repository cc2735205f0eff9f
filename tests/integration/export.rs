//! Map files and their exports: the map JSON round trip and its errors, and `haptimap export` end
//! to end. (The conformance suite reads the DXF with a real CAD library, Python's ezdxf.)

use crate::harness::{run_in, said, tempdir};
use crate::maps::stool_map;
use haptimap::export::{self, Format};
use haptimap::map::ContourMap;
use haptimap::scene::builtin;
use std::path::Path;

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

/// The DXF read back as its group codes: R12, the map's layers, the map's polyline in
/// millimetres, the truth's, a point and a label per corner on its kind's layer.
#[test]
fn dxf_holds_the_map_its_corners_and_the_truth() {
    let d = tempdir();
    let m = stool_map();
    let truth = builtin::stool().profile().points;
    let p = export::write(&m, Format::Dxf, Some(&truth), &d.path().join("stool.dxf")).unwrap();
    let dxf = crate::dxf::read(&std::fs::read_to_string(&p).unwrap());
    assert_eq!(dxf.version, "AC1009");
    for layer in ["MAP", "CONVEX", "CONCAVE", "TRUTH"] {
        assert!(dxf.layers.iter().any(|l| l == layer), "no layer {layer}: {:?}", dxf.layers);
    }
    let map = dxf.polylines_on("MAP");
    assert_eq!(map.len(), 1);
    assert_eq!(map[0].vertices.len(), m.polyline.len());
    for (a, b) in map[0].vertices.iter().zip(&m.polyline) {
        assert!(
            (a[0] - b[0] * 1000.0).abs() < 1e-6 && (a[1] - b[1] * 1000.0).abs() < 1e-6,
            "{a:?} vs {b:?} m"
        );
    }
    let truth_vertices: usize = dxf.polylines_on("TRUTH").iter().map(|p| p.vertices.len()).sum();
    assert_eq!(truth_vertices, truth.len());
    assert_eq!(dxf.count("POINT", "CONVEX"), 2);
    assert_eq!(dxf.count("POINT", "CONCAVE"), 2);
    assert_eq!(dxf.count("TEXT", "CONVEX") + dxf.count("TEXT", "CONCAVE"), 4);
    assert_eq!(dxf.count("POLYLINE", "MAP"), 1);
    // `%%d` is R12's degree sign.
    let labels: Vec<String> = dxf.texts().into_iter().map(|t| t.1).collect();
    assert_eq!(labels, ["90.0%%d", "90.0%%d", "90.0%%d", "90.0%%d"]);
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
