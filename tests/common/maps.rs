//! Hand-built maps shared by both suites. A 2D map of the stool, whose exports the default suite
//! checks (`export.rs`) and whose DXF the conformance suite opens in ezdxf. The stool3d map,
//! whose exports and plots the default suite reads back in Rust (`export3d.rs`) and the
//! conformance suite in trimesh, ezdxf, Python's json and CairoSVG: the stool3d box
//! (0.24 × 0.20 × 0.11 at x 0.10–0.34, y ±0.10) on a 23 × 7 height map (x 0 … 0.44 every 0.02,
//! y −0.12 … 0.12 every 0.04) with six unexplored nodes, two sweeps (y = ∓0.04) with their four
//! corners each, the four edges they link, four contour loops (5, 12.5, 55 and 105 mm) and an
//! empty level (155 mm), and a cloud of 130 points; what each export must hold is counted by
//! hand in the tests. And a map fused from synthetic sweeps of a ball over a box (`map3d.rs`;
//! the conformance suite validates it against the shipped schema).

use haptimap::export3d::{self, Format3d};
use haptimap::map::{ContourMap, CornerKind, Discontinuity, MapSample, Source, ToolInfo};
use haptimap::map3d::model::{FORMAT, VERSION};
use haptimap::map3d::*;
use haptimap::math::{Isometry3, Point3, Vector3, Wrench6};
use haptimap::robot::{Sample, Tool, ToolShape};
use std::path::{Path, PathBuf};

/// A hand-built map of the stool: table, up the near wall, top, down the far wall, table.
pub fn stool_map() -> ContourMap {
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

/// The stool3d box's top \[m\].
pub const TOP: f64 = 0.11;
/// Height-map grid: nodes in x and y.
pub const NX: usize = 23;
pub const NY: usize = 7;
/// Cells with all four nodes explored: 22 × 6, less 5 along the unexplored start of row 0
/// (nodes i = 0 … 4) and 1 at the unexplored corner node (22, 6).
pub const FULL_CELLS: usize = 22 * 6 - 5 - 1;
/// Explored nodes, every one in some full cell: 23 × 7 − 6.
pub const VERTICES: usize = NX * NY - 6;
/// Contour levels \[m\] with one loop each, and one above the box with none.
pub const LEVELS: [f64; 4] = [0.005, 0.0125, 0.055, 0.105];
pub const EMPTY_LEVEL: f64 = 0.155;

/// The height of node (i, j), `None` where unexplored.
pub fn node_height(i: usize, j: usize) -> Option<f64> {
    if (j == 0 && i <= 4) || (i == 22 && j == 6) {
        return None;
    }
    let (x, y) = (i as f64 * 0.02, -0.12 + j as f64 * 0.04);
    Some(if (0.1..=0.34).contains(&x) && y.abs() <= 0.1 { TOP } else { 0.0 })
}

/// A contour loop at level `z` around the box, where marching squares puts it on this grid.
pub fn contour_loop(z: f64) -> Vec<[f64; 2]> {
    let (xa, xb) = (0.08 + 0.02 * z / TOP, 0.36 - 0.02 * z / TOP);
    let yb = 0.12 - 0.04 * z / TOP;
    vec![[xa, -yb], [xb, -yb], [xb, yb], [xa, yb], [xa, -yb]]
}

/// The hand-built stool3d map.
pub fn box_map() -> Map3d {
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
pub fn degenerate_maps() -> Vec<Map3d> {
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

/// Writes the map in `format` into `dir` and returns the path.
pub fn write(dir: &Path, map: &Map3d, format: Format3d) -> PathBuf {
    export3d::write(map, format, &dir.join(format!("stool3d-m3.{format}"))).unwrap()
}

/// The ball centre's path over a box x 0.10–0.34, 0.11 high, on the table, with the normal of
/// the contact: table, front wall, the front edge's arc, top, the back edge's arc, back wall,
/// table; every 0.1 mm.
pub fn box_path(r: f64) -> Vec<(Point3, Vector3)> {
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

/// The map fused from three sweeps (y = −0.01, 0, 0.01) of a ball of radius 0.02 along
/// [`box_path`], pressed with 10 N along the contact normal.
pub fn fused_box() -> Map3d {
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
