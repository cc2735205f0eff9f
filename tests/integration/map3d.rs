//! The map3d file against its shipped JSON Schema (src/map3d/map3d.schema.json), checked by the
//! reference Python implementation (`jsonschema`, installed by [`crate::harness::python`] when
//! missing; the test fails, not skips, when Python cannot provide it), on a map fused from
//! synthetic sweeps of a ball over a box.

use haptimap::map::Source;
use haptimap::map3d::{fuse, Map3d, Map3dParams, SweepMapper};
use haptimap::math::{Isometry3, Point3, Vector3, Wrench6};
use haptimap::robot::{Sample, Tool, ToolShape};
use std::io::Write;
use std::path::Path;
use std::process::Stdio;

/// The ball centre's path over a box x 0.10–0.34, 0.11 high, on the table, with the normal of
/// the contact: table, front wall, the front edge's arc, top, the back edge's arc, back wall,
/// table; every 0.1 mm.
fn box_path(r: f64) -> Vec<(Point3, Vector3)> {
    let (x0, x1, h, step) = (0.10, 0.34, 0.11, 1e-4);
    let mut out = Vec::new();
    let line = |a: (f64, f64), b: (f64, f64), n: Vector3, out: &mut Vec<(Point3, Vector3)>| {
        let len = (b.0 - a.0).hypot(b.1 - a.1);
        let k = (len / step).ceil() as usize;
        for m in 0..k {
            let s = m as f64 / k as f64;
            out.push((Point3::new(a.0 + s * (b.0 - a.0), 0.0, a.1 + s * (b.1 - a.1)), n));
        }
    };
    line((0.0, r), (x0 - r, r), Vector3::z(), &mut out);
    line((x0 - r, r), (x0 - r, h), -Vector3::x(), &mut out);
    let arc = |from: f64, to: f64, cx: f64, out: &mut Vec<(Point3, Vector3)>| {
        let k = (r * (to - from).abs() / step).ceil() as usize;
        for m in 0..k {
            let a = from + (to - from) * m as f64 / k as f64;
            let n = Vector3::new(a.cos(), 0.0, a.sin());
            out.push((Point3::new(cx, 0.0, h) + n * r, n));
        }
    };
    arc(std::f64::consts::PI, std::f64::consts::FRAC_PI_2, x0, &mut out);
    line((x0, h + r), (x1, h + r), Vector3::z(), &mut out);
    arc(std::f64::consts::FRAC_PI_2, 0.0, x1, &mut out);
    line((x1 + r, h), (x1 + r, r), Vector3::x(), &mut out);
    line((x1 + r, r), (0.45, r), Vector3::z(), &mut out);
    out
}

fn fused_box() -> Map3d {
    let tool = Tool { shape: ToolShape::Ball, radius: 0.02, axis_offset: Vector3::new(0.0, 0.0, -0.1) };
    let p = Map3dParams::default();
    let path = box_path(tool.radius);
    let sweeps: Vec<_> = [-0.01, 0.0, 0.01]
        .iter()
        .map(|&y| {
            let mut m = SweepMapper::new(y, &tool, &p);
            for (k, (c, n)) in path.iter().enumerate() {
                let c = c + Vector3::new(0.0, y, 0.0);
                let s = c - tool.axis_offset;
                let f = n * 10.0;
                m.push(&Sample {
                    t_ns: k as u64 * 4_000_000,
                    pose: Isometry3::translation(s.x, s.y, s.z),
                    wrench: Wrench6::new(f, tool.axis_offset.cross(&f)),
                });
            }
            m.finish(Source::new("simulation"))
        })
        .collect();
    fuse(&tool, &sweeps, &p, 3 * path.len() as u64, Source::new("simulation"))
}

#[test]
fn a_fused_map_validates_against_the_shipped_schema() {
    let map = fused_box();
    assert_eq!(map.edges.len(), 4, "{:#?}", map.edges);
    assert!(map.heightmap.z.iter().flatten().any(Option::is_none), "nulls are exercised");
    let text = map.to_json();
    assert_eq!(Map3d::from_json(&text, Path::new("box.map3d.json")).expect("reads back"), map);
    let schema = Path::new(env!("CARGO_MANIFEST_DIR")).join("src/map3d/map3d.schema.json");
    const SCRIPT: &str = r#"
import sys, json
try:
    import jsonschema
except ImportError:
    print("python module jsonschema missing: pip install jsonschema"); sys.exit(2)
schema = json.load(open(sys.argv[1]))
jsonschema.Draft202012Validator.check_schema(schema)
errs = sorted(jsonschema.Draft202012Validator(schema).iter_errors(json.load(sys.stdin)), key=lambda e: list(e.absolute_path))
for e in errs[:5]:
    print(e.message[:200] + " at /" + "/".join(map(str, e.absolute_path)))
sys.exit(1 if errs else 0)
"#;
    let check = |text: &str| {
        let mut child = crate::harness::python()
            .args(["-c", SCRIPT])
            .arg(&schema)
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .spawn()
            .expect("python3 runs (the schema check needs python3 with `pip install jsonschema`)");
        child.stdin.take().expect("stdin").write_all(text.as_bytes()).expect("written");
        let o = child.wait_with_output().expect("python ends");
        (o.status.code(), String::from_utf8_lossy(&o.stdout).into_owned())
    };
    let (code, said) = check(&text);
    assert_eq!(code, Some(0), "map does not validate against src/map3d/map3d.schema.json: {said}");
    // The schema is not vacuous: a map with an unknown field or a 1-point edge is refused.
    let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
    v["edges"][0]["points"] = serde_json::json!([[0.0, 0.0, 0.0]]);
    v["extra"] = serde_json::json!(1);
    let (code, said) = check(&v.to_string());
    assert_eq!(code, Some(1), "refused: {said}");
    assert!(said.contains("extra") && said.contains("edges/0/points"), "{said}");
}
