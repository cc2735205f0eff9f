//! Exports of a [`ContourMap`] to the files other tools read: the map JSON itself, an SVG
//! drawing ([`svg`]), GeoJSON ([`geojson`]), a CSV table ([`csv`]) and a DXF R12 drawing for
//! CAD ([`dxf`]). The SVG and DXF writers that the 2D and the 3D drawings share are in
//! [`drawing`]; the numbers and text of every export are [`fixed`] and [`ascii`].
//!
//! Every export is a pure function of the map (and, for the drawings, of an optional ground
//! truth): the same input gives byte-identical bytes. Numbers are written with Rust's `{}`
//! Display (the shortest text that reads back to the same `f64`) or with a fixed precision,
//! and nothing depends on the order of a hash map. Files are written atomically
//! ([`crate::output::write_atomic`]).
//!
//! Lengths follow each format's custom: metres in GeoJSON and CSV (like the map), millimetres
//! in SVG user units and in DXF drawing units.

pub mod csv;
pub mod drawing;
pub mod dxf;
pub mod geojson;
pub mod svg;

use crate::error::Result;
use crate::map::ContourMap;
use crate::math::Point;
use std::path::{Path, PathBuf};

/// A file format a map can be exported to.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, clap::ValueEnum)]
pub enum Format {
    /// The map JSON itself ([`ContourMap::to_json`]).
    Json,
    /// An SVG drawing: map, ground truth, roller path, normals, corners, scale bar, legend.
    Svg,
    /// An RFC 7946 GeoJSON FeatureCollection of the polyline and the corners, in metres.
    #[value(name = "geojson")]
    GeoJson,
    /// A CSV table of the polyline's vertices and the corners, in metres.
    Csv,
    /// A DXF R12 ASCII drawing in millimetres, for CAD tools.
    Dxf,
}

impl Format {
    /// Every format, in a fixed order.
    pub const ALL: [Format; 5] = [Format::Json, Format::Svg, Format::GeoJson, Format::Csv, Format::Dxf];

    /// The name used on the command line: `json`, `svg`, `geojson`, `csv` or `dxf`.
    pub fn as_str(self) -> &'static str {
        match self {
            Format::Json => "json",
            Format::Svg => "svg",
            Format::GeoJson => "geojson",
            Format::Csv => "csv",
            Format::Dxf => "dxf",
        }
    }

    /// The file extension of the format, without the dot (the same as [`Format::as_str`]).
    pub fn extension(self) -> &'static str {
        self.as_str()
    }

    /// Whether the format draws a ground truth given to [`render`] (SVG and DXF do).
    pub fn draws_truth(self) -> bool {
        matches!(self, Format::Svg | Format::Dxf)
    }
}

impl std::fmt::Display for Format {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// Refuses to write a map that is not valid (a non-finite or absurd number would become `null`
/// or `NaN` in the file).
fn check(map: &ContourMap, path: &Path) -> Result<()> {
    map.validate().map_err(|(field, why)| crate::Error::BadFile {
        path: path.to_path_buf(),
        reason: format!("refusing to write an invalid map: {field}: {why}"),
    })
}

/// The map in `format` as bytes.
///
/// `truth` is the ground-truth surface (x, z) \[m\], drawn under the map by the formats that
/// draw ([`Format::draws_truth`]); the others ignore it.
pub fn render(map: &ContourMap, format: Format, truth: Option<&[Point]>) -> Vec<u8> {
    match format {
        Format::Json => map.to_json().into_bytes(),
        Format::Svg => svg::render(map, truth).into_bytes(),
        Format::GeoJson => geojson::render(map).into_bytes(),
        Format::Csv => csv::render(map).into_bytes(),
        Format::Dxf => dxf::render(map, truth).into_bytes(),
    }
}

/// Writes the map in `format` to `path` atomically and returns the path.
///
/// # Errors
/// [`crate::Error::Io`] when the file cannot be written.
pub fn write(map: &ContourMap, format: Format, truth: Option<&[Point]>, path: &Path) -> Result<PathBuf> {
    check(map, path)?;
    crate::output::write_atomic(path, &render(map, format, truth))
}

/// The paths [`stage_run_outputs`] writes, in its order.
pub fn run_output_paths(dir: &Path, stem: &str) -> Vec<PathBuf> {
    ["", ".svg", "-force.svg", "-force.png", "-surface.svg", "-surface.png"]
        .iter()
        .map(|s| if s.is_empty() { dir.join(format!("{stem}.json")) } else { dir.join(format!("{stem}{s}")) })
        .collect()
}

/// Writes the outputs of a mapped run into `dir`, staged in `batch` (in place when the batch is
/// committed): `<stem>.json` (the map), `<stem>.svg` (the map drawing, over the truth when
/// known), `<stem>-force.{svg,png}` (normal force vs time with the desired force and the corner
/// times) and `<stem>-surface.{svg,png}` (z vs x), in that order.
///
/// # Errors
/// [`crate::Error::Io`] or [`crate::Error::Plot`] for the first file that fails.
pub fn stage_run_outputs(
    batch: &mut crate::output::Batch,
    dir: &Path,
    stem: &str,
    map: &ContourMap,
    truth: Option<&[Point]>,
    trace: &crate::plot::ForceTrace,
    desired: f64,
) -> Result<()> {
    let label = source_label(map);
    check(map, &dir.join(format!("{stem}.json")))?;
    batch.write(&dir.join(format!("{stem}.json")), map.to_json().as_bytes())?;
    batch.write(&dir.join(format!("{stem}.svg")), &render(map, Format::Svg, truth))?;
    let corners = crate::plot::corner_times(map);
    crate::plot::write_force_profile(
        batch,
        &dir.join(format!("{stem}-force")),
        &format!("Force profile: {label}"),
        trace,
        desired,
        &corners,
    )?;
    crate::plot::write_surface_profile(
        batch,
        &dir.join(format!("{stem}-surface")),
        &format!("Surface profile: {label}"),
        map,
        truth,
    )
}

/// The default export path of a map file: `map_path` with its extension replaced by the
/// format's (`maps/stool-m1.json` -> `maps/stool-m1.geojson`).
pub fn default_path(map_path: &Path, format: Format) -> PathBuf {
    map_path.with_extension(format.extension())
}

/// A one-line description of where a map came from, for titles: `stool, m1 (simulation)`,
/// `log runs/a.mcap, m2`, or `unknown source`.
pub fn source_label(map: &ContourMap) -> String {
    map.source.label()
}

/// `x` with `decimals` digits after the point, never `-0.000`: the fixed-precision numbers of
/// every text export, 2D and 3D.
pub fn fixed(x: f64, decimals: usize) -> String {
    let s = format!("{x:.decimals$}");
    if s.starts_with('-') && s[1..].bytes().all(|b| b == b'0' || b == b'.') {
        s[1..].to_string()
    } else {
        s
    }
}

/// `s` as printable ASCII on one line, any other character (°, ö, a newline) as `?`: the text of
/// DXF files and of PLY, OBJ and STL headers.
pub fn ascii(s: &str) -> String {
    s.chars().map(|c| if (' '..='~').contains(&c) { c } else { '?' }).collect()
}

#[cfg(test)]
pub(crate) mod fixture {
    //! A hand-built map of the stool: table -> up the near wall -> top -> down the far wall ->
    //! table, with its four corners, faces and a few samples.

    use crate::map::CornerKind;
    use crate::map::{ContourMap, Discontinuity, Face, FaceShape, MapSample, Source, ToolInfo};
    use crate::math::{pt, Point};

    /// The stool's surface (x, z) \[m\].
    pub fn stool_truth() -> Vec<Point> {
        vec![pt(0.0, 0.0), pt(0.1, 0.0), pt(0.1, 0.11), pt(0.34, 0.11), pt(0.34, 0.0), pt(0.44, 0.0)]
    }

    /// The stool map: six vertices, four corners (concave, convex, convex, concave).
    pub fn stool_map() -> ContourMap {
        let tool = ToolInfo { roller_radius: 0.02, axis_offset: [0.0, -0.1] };
        let source = Source {
            kind: "simulation".into(),
            scene: Some("stool".into()),
            log: None,
            method: Some("m1".into()),
            settings: serde_json::json!({ "seed": 0 }),
        };
        let mut m = ContourMap::empty(tool, source);
        m.polyline = vec![
            [0.0, 0.0],
            [0.099_5, 0.000_2],
            [0.100_3, 0.110_1],
            [0.339_8, 0.109_9],
            [0.340_2, -0.000_1],
            [0.44, 0.0],
        ];
        let corner = |v: usize, kind, turn: f64, t| Discontinuity {
            position: m.polyline[v],
            kind,
            turn_deg: turn,
            interior_deg: match kind {
                CornerKind::Convex => 180.0 - turn,
                CornerKind::Concave => 180.0 + turn,
            },
            confidence: 0.9,
            t,
            vertex: v,
        };
        m.discontinuities = vec![
            corner(1, CornerKind::Concave, 89.7, 5.1),
            corner(2, CornerKind::Convex, 90.4, 11.2),
            corner(3, CornerKind::Convex, 90.1, 23.5),
            corner(4, CornerKind::Concave, 89.9, 29.0),
        ];
        m.faces = (0..5)
            .map(|i| Face {
                shape: FaceShape::Line,
                from: i,
                to: i + 1,
                length: 0.1,
                direction_deg: 0.0,
                rms_residual: 1e-4,
                samples: 10,
            })
            .collect();
        let mut samples = Vec::new();
        for i in 0..60 {
            // Exact quotients, like the rounded numbers of a real map (they read back exactly).
            let x = f64::from(i) * 5.0 / 1000.0;
            samples.push(MapSample {
                t: f64::from(i) / 10.0,
                axis: [x, 0.02],
                point: [x, 0.0],
                normal: [0.0, 1.0],
                force: f64::from(100 + i % 7) / 10.0,
                mapped: i % 10 != 9,
            });
        }
        m.samples = Some(samples);
        m
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn format_names_round_trip() {
        use clap::ValueEnum;
        for f in Format::ALL {
            // The command line's name is the extension, and every format is listed.
            assert_eq!(Format::from_str(f.as_str(), false).unwrap(), f);
            assert_eq!(f.to_string(), f.as_str());
        }
        assert_eq!(Format::value_variants().len(), Format::ALL.len());
        let e = Format::from_str("png", false).unwrap_err();
        assert!(e.contains("png"), "{e}");
    }

    #[test]
    fn default_path_replaces_the_extension() {
        assert_eq!(
            default_path(Path::new("maps/stool-m1.json"), Format::GeoJson),
            Path::new("maps/stool-m1.geojson")
        );
        assert_eq!(default_path(Path::new("a.b/map"), Format::Dxf), Path::new("a.b/map.dxf"));
    }

    #[test]
    fn fixed_never_writes_negative_zero() {
        assert_eq!(fixed(-0.0001, 3), "0.000");
        assert_eq!(fixed(-0.0, 1), "0.0");
        assert_eq!(fixed(-1.25, 1), "-1.2");
        assert_eq!(fixed(2.0, 3), "2.000");
    }

    #[test]
    fn ascii_replaces_what_is_not_printable_ascii() {
        assert_eq!(ascii("stoöl\n°"), "sto?l??");
    }

    #[test]
    fn source_label_names_scene_and_method() {
        let m = fixture::stool_map();
        assert_eq!(source_label(&m), "stool, m1 (simulation)");
    }

    #[test]
    fn every_format_renders_deterministically() {
        let m = fixture::stool_map();
        let truth = fixture::stool_truth();
        for f in Format::ALL {
            let a = render(&m, f, Some(&truth));
            let b = render(&m, f, Some(&truth));
            assert!(!a.is_empty(), "{f}");
            assert_eq!(a, b, "{f} is not deterministic");
        }
    }

    #[test]
    fn json_export_is_the_map_json() {
        let m = fixture::stool_map();
        let bytes = render(&m, Format::Json, None);
        let text = String::from_utf8(bytes).unwrap();
        assert_eq!(text, m.to_json());
        let back = ContourMap::from_json(&text, Path::new("x.json")).unwrap();
        assert_eq!(back, m);
    }

    #[test]
    fn write_is_atomic_and_returns_the_path() {
        let d = tempfile::tempdir().unwrap();
        let m = fixture::stool_map();
        let p = d.path().join("out/stool.csv");
        let got = write(&m, Format::Csv, None, &p).unwrap();
        assert_eq!(got, p);
        assert_eq!(std::fs::read(&p).unwrap(), render(&m, Format::Csv, None));
        let left: Vec<_> = std::fs::read_dir(d.path().join("out")).unwrap().collect();
        assert_eq!(left.len(), 1, "temporary file left behind");
    }
}
