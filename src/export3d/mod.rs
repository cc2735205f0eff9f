//! Exports of a [`Map3d`] to the files other tools read (docs/formats.md, "Exports of a 3D map"):
//! the contact cloud with its normals as binary PLY ([`ply`]), a triangle mesh of the height
//! map as OBJ and binary STL ([`mesh`]), a plan-view SVG drawing ([`svg`]), GeoJSON
//! ([`geojson`]), a DXF R12 drawing of 3D polylines ([`dxf`]) and the map JSON itself.
//!
//! Every export is a pure function of the map: the same map gives byte-identical bytes. Text
//! numbers are written with Rust's `{}` Display (the shortest text that reads back to the same
//! `f64`) or with a fixed precision; binary numbers are little-endian IEEE `f32`, rounded to
//! nearest. Nothing depends on the order of a hash map. A map holding a non-finite number is
//! refused ([`crate::Error::NonFinite`]) rather than written as `NaN` or `null`.
//!
//! Lengths follow each format's custom: metres in PLY, OBJ, STL, GeoJSON and JSON (like the
//! map), millimetres in SVG user units and DXF drawing units.

pub mod dxf;
pub mod geojson;
pub mod mesh;
pub mod ply;
pub mod svg;

use crate::error::{Error, Result};
pub use crate::export::drawing::bounds;
use crate::map3d::Map3d;
use std::path::{Path, PathBuf};

/// A file format a 3D map can be exported to (`haptimap export MAP3D --format ...`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, clap::ValueEnum)]
pub enum Format3d {
    /// Binary little-endian PLY: one vertex (x y z nx ny nz, `float`) per cloud point.
    Ply,
    /// Wavefront OBJ: the height-map mesh, shared vertices, unexplored cells left out.
    Obj,
    /// Binary STL: the same mesh as [`Format3d::Obj`].
    Stl,
    /// The plan-view SVG drawing: contour lines, edges, sweep tracks, scale bar, legend.
    Svg,
    /// An RFC 7946 GeoJSON FeatureCollection of the contour lines and the edges, in metres.
    #[value(name = "geojson")]
    Geojson,
    /// A DXF R12 ASCII drawing of 3D polylines in millimetres, one layer per contour level.
    Dxf,
    /// The map JSON itself ([`map_json`]).
    Json,
}

impl Format3d {
    /// Every format, in a fixed order.
    pub const ALL: [Format3d; 7] = [
        Format3d::Ply,
        Format3d::Obj,
        Format3d::Stl,
        Format3d::Svg,
        Format3d::Geojson,
        Format3d::Dxf,
        Format3d::Json,
    ];

    /// The name used on the command line: `ply`, `obj`, `stl`, `svg`, `geojson`, `dxf` or `json`.
    pub fn as_str(self) -> &'static str {
        match self {
            Format3d::Ply => "ply",
            Format3d::Obj => "obj",
            Format3d::Stl => "stl",
            Format3d::Svg => "svg",
            Format3d::Geojson => "geojson",
            Format3d::Dxf => "dxf",
            Format3d::Json => "json",
        }
    }

    /// The file extension, without the dot (the same as [`Format3d::as_str`]).
    pub fn extension(self) -> &'static str {
        self.as_str()
    }

    /// Whether the bytes are text (UTF-8) rather than binary (PLY and STL are binary).
    pub fn is_text(self) -> bool {
        !matches!(self, Format3d::Ply | Format3d::Stl)
    }
}

impl std::fmt::Display for Format3d {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

impl std::str::FromStr for Format3d {
    type Err = Error;

    /// Parses a format name (exactly as [`Format3d::as_str`] writes it, lower case).
    fn from_str(s: &str) -> Result<Self> {
        Format3d::ALL.into_iter().find(|f| f.as_str() == s).ok_or_else(|| {
            let names: Vec<&str> = Format3d::ALL.iter().map(|f| f.as_str()).collect();
            Error::config("--format", format!("`{s}` is not a 3D export format ({})", names.join(", ")))
        })
    }
}

/// The map JSON, pretty-printed, ending in a newline.
///
/// The map3d model's own writer ([`Map3d::to_json`]: deterministic, one point per line).
pub fn map_json(map: &Map3d) -> String {
    map.to_json()
}

/// The first non-finite number of the map that an export would write, by its field path
/// (`cloud[3]`, `heightmap.z[2][7]`, `edges[0].points[1]`), or `None`.
pub fn first_non_finite(map: &Map3d) -> Option<String> {
    let bad = |v: &[f64]| v.iter().any(|x| !x.is_finite());
    let h = &map.heightmap;
    if bad(&[h.x0, h.y0, h.dx, h.dy]) {
        return Some("heightmap.x0/y0/dx/dy".into());
    }
    for (j, row) in h.z.iter().enumerate() {
        if let Some(i) = row.iter().position(|z| z.is_some_and(|z| !z.is_finite())) {
            return Some(format!("heightmap.z[{j}][{i}]"));
        }
    }
    if let Some(k) = map.cloud.iter().position(|p| bad(p)) {
        return Some(format!("cloud[{k}]"));
    }
    for (k, s) in map.sweeps.iter().enumerate() {
        if !s.y.is_finite() {
            return Some(format!("sweeps[{k}].y"));
        }
        if let Some(i) = s.polyline.iter().position(|p| bad(p)) {
            return Some(format!("sweeps[{k}].polyline[{i}]"));
        }
    }
    for (k, e) in map.edges.iter().enumerate() {
        if let Some(i) = e.points.iter().position(|p| bad(p)) {
            return Some(format!("edges[{k}].points[{i}]"));
        }
        if !e.dihedral_deg.is_finite() {
            return Some(format!("edges[{k}].dihedral_deg"));
        }
    }
    for (k, c) in map.contours.iter().enumerate() {
        if !c.z.is_finite() {
            return Some(format!("contours[{k}].z"));
        }
        for (l, line) in c.lines.iter().enumerate() {
            if let Some(i) = line.iter().position(|p| bad(p)) {
                return Some(format!("contours[{k}].lines[{l}][{i}]"));
            }
        }
    }
    None
}

/// The map in `format` as bytes.
///
/// # Errors
/// [`Error::NonFinite`] (its `path` the format's name, e.g. `map3d.ply`) when the map holds a
/// non-finite number; [`write()`] names the real file.
pub fn render(map: &Map3d, format: Format3d) -> Result<Vec<u8>> {
    if let Some(what) = first_non_finite(map) {
        return Err(Error::NonFinite { path: PathBuf::from(format!("map3d.{format}")), what });
    }
    Ok(match format {
        Format3d::Ply => ply::render(map),
        Format3d::Obj => mesh::render_obj(map).into_bytes(),
        Format3d::Stl => mesh::render_stl(map),
        Format3d::Svg => svg::render(map).into_bytes(),
        Format3d::Geojson => geojson::render(map).into_bytes(),
        Format3d::Dxf => dxf::render(map).into_bytes(),
        Format3d::Json => map_json(map).into_bytes(),
    })
}

/// Writes the map in `format` to `path` atomically ([`crate::output::write_atomic`]) and
/// returns the path.
///
/// # Errors
/// [`Error::NonFinite`] naming `path` when the map holds a non-finite number, [`Error::Io`]
/// when the file cannot be written.
pub fn write(map: &Map3d, format: Format3d, path: &Path) -> Result<PathBuf> {
    let bytes = render(map, format).map_err(|e| match e {
        Error::NonFinite { what, .. } => Error::NonFinite { path: path.to_path_buf(), what },
        other => other,
    })?;
    crate::output::write_atomic(path, &bytes)
}

/// The default export path of a map3d file: `maps/box3d-m3.map3d.json` ->
/// `maps/box3d-m3.ply` (a `.map3d.json` suffix is replaced whole, any other extension alone).
pub fn default_path(map_path: &Path, format: Format3d) -> PathBuf {
    let name = map_path.file_name().and_then(|n| n.to_str()).unwrap_or("");
    match name.strip_suffix(".map3d.json") {
        Some(stem) if !stem.is_empty() => map_path.with_file_name(format!("{stem}.{}", format.extension())),
        _ => map_path.with_extension(format.extension()),
    }
}

/// A one-line description of where a map came from, for titles: `stool3d, m3 (simulation)`,
/// `log logs/a.mcap, m2`, or `unknown source`.
pub fn source_label(map: &Map3d) -> String {
    map.source.label()
}

/// A contour level \[m\] in millimetres as a name: rounded to 1 µm, trailing zeros dropped,
/// the decimal point written `_` (0.005 -> `5`, 0.0125 -> `12_5`, -0.002 -> `-2`).
pub fn level_name_mm(level: f64) -> String {
    let s = crate::export::fixed(level * 1000.0, 3);
    let s = if s.contains('.') { s.trim_end_matches('0').trim_end_matches('.').to_string() } else { s };
    let s = if s == "-0" { "0".to_string() } else { s };
    s.replace('.', "_")
}

/// A contour level \[m\] as a label in millimetres: `5 mm`, `12.5 mm`.
pub fn level_label_mm(level: f64) -> String {
    format!("{} mm", level_name_mm(level).replace('_', "."))
}

#[cfg(test)]
pub(crate) mod fixture {
    //! A hand-built map of `stool3d`: a box 0.24 × 0.20 × 0.11 at x 0.10–0.34, two sweeps
    //! (y = ∓0.02), its four edges, a coarse height map with a few unexplored nodes, contour
    //! lines at three levels and a short cloud.

    use crate::map::{CornerKind, Source};
    use crate::map3d::model::{FORMAT, VERSION};
    use crate::map3d::*;

    /// Height of the box top \[m\].
    pub const TOP: f64 = 0.11;

    /// The stool3d map.
    pub fn box_map() -> Map3d {
        let profile = |y: f64| {
            vec![[0.0, y, 0.0], [0.1, y, 0.0], [0.1, y, TOP], [0.34, y, TOP], [0.34, y, 0.0], [0.44, y, 0.0]]
        };
        let kinds = [CornerKind::Concave, CornerKind::Convex, CornerKind::Convex, CornerKind::Concave];
        let sweeps: Vec<SweepMap> = [-0.02, 0.02]
            .iter()
            .map(|&y| {
                let polyline = profile(y);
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
                dihedral_deg: 90.0 + k as f64 * 0.5,
                direction: [0.0, 1.0, 0.0],
                sweeps: vec![0, 1],
                confidence: 0.95,
            })
            .collect();
        let (nx, ny) = (23, 5);
        let z = (0..ny)
            .map(|j| {
                (0..nx)
                    .map(|i| {
                        let x = i as f64 * 0.02;
                        let top = (0.1..=0.34).contains(&x);
                        let unexplored = (i == 0 && j == 0) || (j == 4 && i >= 20);
                        (!unexplored).then_some(if top { TOP } else { 0.001 * j as f64 })
                    })
                    .collect()
            })
            .collect();
        let heightmap = HeightMap { x0: 0.0, y0: -0.08, dx: 0.02, dy: 0.04, nx, ny, z };
        let wall = |x: f64| (0..5).map(|j| [x, -0.08 + 0.04 * j as f64]).collect::<Vec<_>>();
        let contours = [0.005, 0.0125, 0.055, 0.105]
            .iter()
            .map(|&level| ContourLevel {
                z: level,
                lines: if level == 0.0125 {
                    vec![wall(0.08 + 0.02 * level / TOP)]
                } else {
                    vec![wall(0.08 + 0.02 * level / TOP), wall(0.36 - 0.02 * level / TOP)]
                },
            })
            .collect();
        let cloud = (0..10).map(|k| [0.1 + 0.02 * k as f64, -0.02, TOP, 0.0, 0.0, 1.0]).collect();
        let source = Source {
            kind: "simulation".into(),
            scene: Some("stool3d".into()),
            log: None,
            method: Some("m3".into()),
            settings: serde_json::json!({ "seed": 0 }),
        };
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
            samples: 1000,
            source,
        }
    }

    /// A map with nothing in it: no sweeps, edges, cloud, contours, and an all-null height map.
    pub fn empty_map() -> Map3d {
        let mut m = box_map();
        m.sweeps.clear();
        m.edges.clear();
        m.cloud.clear();
        m.contours.clear();
        for row in &mut m.heightmap.z {
            row.iter_mut().for_each(|z| *z = None);
        }
        m
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn format_names_round_trip() {
        use clap::ValueEnum;
        for f in Format3d::ALL {
            assert_eq!(f.as_str().parse::<Format3d>().unwrap(), f);
            assert_eq!(Format3d::from_str(f.as_str(), false).unwrap(), f);
            assert_eq!(f.to_string(), f.as_str());
        }
        assert_eq!(Format3d::value_variants().len(), Format3d::ALL.len());
        let e = "csv".parse::<Format3d>().unwrap_err().to_string();
        assert!(e.contains("csv") && e.contains("ply"), "{e}");
    }

    #[test]
    fn level_names_in_mm() {
        assert_eq!(level_name_mm(0.005), "5");
        assert_eq!(level_name_mm(0.015), "15");
        assert_eq!(level_name_mm(0.105), "105");
        assert_eq!(level_name_mm(0.0125), "12_5");
        assert_eq!(level_name_mm(0.000_25), "0_25");
        assert_eq!(level_name_mm(-0.002), "-2");
        assert_eq!(level_name_mm(-0.000_000_1), "0");
        assert_eq!(level_label_mm(0.0125), "12.5 mm");
    }

    #[test]
    fn default_path_drops_the_map3d_suffix() {
        assert_eq!(
            default_path(Path::new("maps/box3d-m3.map3d.json"), Format3d::Ply),
            Path::new("maps/box3d-m3.ply")
        );
        assert_eq!(default_path(Path::new("a/m.json"), Format3d::Stl), Path::new("a/m.stl"));
    }

    #[test]
    fn every_format_renders_deterministically() {
        for m in [fixture::box_map(), fixture::empty_map()] {
            for f in Format3d::ALL {
                let a = render(&m, f).unwrap();
                assert!(!a.is_empty(), "{f}");
                assert_eq!(a, render(&m, f).unwrap(), "{f} is not deterministic");
                if f.is_text() {
                    assert!(std::str::from_utf8(&a).is_ok(), "{f}");
                }
            }
        }
    }

    #[test]
    fn json_reads_back_as_the_map() {
        let m = fixture::box_map();
        let back: Map3d = serde_json::from_slice(&render(&m, Format3d::Json).unwrap()).unwrap();
        assert_eq!(back, m);
    }

    #[test]
    fn non_finite_numbers_are_refused_by_field() {
        let mut m = fixture::box_map();
        m.heightmap.z[2][7] = Some(f64::NAN);
        let e = render(&m, Format3d::Obj).unwrap_err().to_string();
        assert!(e.contains("heightmap.z[2][7]"), "{e}");
        let d = tempfile::tempdir().unwrap();
        let p = d.path().join("x.obj");
        let e = write(&m, Format3d::Obj, &p).unwrap_err().to_string();
        assert!(e.contains("x.obj"), "{e}");
        assert!(!p.exists());
        let mut m = fixture::box_map();
        m.cloud[3][4] = f64::INFINITY;
        assert!(render(&m, Format3d::Ply).unwrap_err().to_string().contains("cloud[3]"));
    }

    #[test]
    fn write_is_atomic() {
        let d = tempfile::tempdir().unwrap();
        let m = fixture::box_map();
        let p = d.path().join("out/box.stl");
        assert_eq!(write(&m, Format3d::Stl, &p).unwrap(), p);
        assert_eq!(std::fs::read(&p).unwrap(), render(&m, Format3d::Stl).unwrap());
        assert_eq!(std::fs::read_dir(d.path().join("out")).unwrap().count(), 1);
    }

    #[test]
    fn source_label_names_scene_and_method() {
        assert_eq!(source_label(&fixture::box_map()), "stool3d, m3 (simulation)");
    }
}
