//! The contour map as data: what the mapper produces, what the map JSON holds, what the exports
//! and plots read. Versioned: [`FORMAT`] and [`VERSION`] identify the file; the JSON Schema
//! beside this file ([`SCHEMA`]) documents every field.
//!
//! Lengths are metres in world axes of the motion plane (x, z); angles whose names end in `_deg`
//! are degrees. Numbers are rounded to 1 µm and 1e-4° when the map is built, so files are
//! stable and small.

use super::file::{check_constants, coords, in_range, read_versioned, value, Check, MapJson};
use crate::error::{Error, Result};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The `format` of a map file.
pub const FORMAT: &str = "haptimap.map";
/// The `version` of the map format this build writes and reads.
pub const VERSION: u32 = 1;
/// The largest magnitude of any number of a map (coordinates \[m\], times \[s\], forces \[N\]).
pub const MAX_COORDINATE: f64 = 1e6;
/// The JSON Schema of the map format (draft 2020-12).
pub const SCHEMA: &str = include_str!("map.schema.json");

/// A 2D contour map of a surface felt by the roller.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ContourMap {
    /// Always [`FORMAT`].
    pub format: String,
    /// Always [`VERSION`].
    pub version: u32,
    /// Unit of every length: `m`.
    pub units: String,
    /// The frame of every position: `world`.
    pub frame: String,
    /// The motion plane: `xz` (the 2D points are (x, z)), `xy` ((x, y)) or `yz` ((y, z)).
    pub plane: String,
    /// The tool that felt the surface.
    pub tool: ToolInfo,
    /// The surface as a polyline, in the order it was felt: \[\[x, z\], ...\] \[m\].
    pub polyline: Vec<[f64; 2]>,
    /// The sharp corners found, in the order they were felt.
    pub discontinuities: Vec<Discontinuity>,
    /// The pieces of surface between corners.
    pub faces: Vec<Face>,
    /// The contact samples the map was built from, decimated (optional).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub samples: Option<Vec<MapSample>>,
    /// Where the data came from.
    pub source: Source,
}

/// The tool geometry of a map.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ToolInfo {
    /// Roller radius \[m\].
    pub roller_radius: f64,
    /// Roller axis relative to the sensor origin, sensor frame (x, z) \[m\].
    pub axis_offset: [f64; 2],
}

/// A sharp corner of the surface.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Discontinuity {
    /// Where it is, \[x, z\] \[m\].
    pub position: [f64; 2],
    /// `convex` (the roller wrapped around it) or `concave` (the roller could not reach into it).
    pub kind: CornerKind,
    /// Magnitude of the change of the direction of travel \[deg\]: 90 at a box's corners, 120 at
    /// an equilateral triangle's apex, 60 at its base.
    pub turn_deg: f64,
    /// The angle of the wedge of solid at the corner, 180° + signed turn \[deg\]: 90 at a box's
    /// top edge, 60 at a triangle's apex, 270 where a box meets the table.
    pub interior_deg: f64,
    /// How sure the mapper is, in \[0, 1\].
    pub confidence: f64,
    /// Time the roller was at it \[s\].
    pub t: f64,
    /// Index of its vertex in `polyline`.
    pub vertex: usize,
}

/// Convex or concave, as seen from the tool's side.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum CornerKind {
    /// The surface turns away from the tool (an edge the roller wraps around).
    Convex,
    /// The surface turns toward the tool (a corner the roller cannot reach into).
    Concave,
}

impl CornerKind {
    /// `convex` or `concave`.
    pub fn as_str(self) -> &'static str {
        match self {
            CornerKind::Convex => "convex",
            CornerKind::Concave => "concave",
        }
    }
}

/// How a face is represented.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum FaceShape {
    /// A straight face: a total-least-squares line.
    Line,
    /// A curved face: a simplified polyline of its contact points.
    Curve,
}

/// A piece of surface between two corners (or a run's ends).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Face {
    /// Straight or curved.
    pub shape: FaceShape,
    /// Index of its first vertex in `polyline`.
    pub from: usize,
    /// Index of its last vertex in `polyline`.
    pub to: usize,
    /// Length along the polyline \[m\].
    pub length: f64,
    /// Direction of travel along it (angle from +x toward +z) at its start \[deg\].
    pub direction_deg: f64,
    /// RMS distance of its contact points from its representation \[m\].
    pub rms_residual: f64,
    /// Contact samples on it.
    pub samples: usize,
}

/// A contact sample as the mapper saw it.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MapSample {
    /// Time \[s\].
    pub t: f64,
    /// Roller axis \[x, z\] \[m\].
    pub axis: [f64; 2],
    /// Contact point, axis − r·normal \[x, z\] \[m\].
    pub point: [f64; 2],
    /// Unit normal from the force direction \[x, z\].
    pub normal: [f64; 2],
    /// Measured contact force magnitude \[N\].
    pub force: f64,
    /// Whether the point is on the surface (false: a phantom point at a concave corner, or a
    /// contact off the roller).
    pub mapped: bool,
}

/// Where the data of a map came from.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Source {
    /// `simulation` (an `explore` run), `log` (offline from a recorded log) or `live` (a
    /// `live` run on a robot).
    pub kind: String,
    /// The scene, when known.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub scene: Option<String>,
    /// The log file, for offline maps.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub log: Option<String>,
    /// The controller, when known (`m1`, `m2`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub method: Option<String>,
    /// Everything else worth keeping: run settings, seed, reader flags.
    #[serde(default)]
    pub settings: serde_json::Value,
}

impl Source {
    /// A one-line description, for titles: `stool, m1 (simulation)`, `log runs/a.mcap, m2`, or
    /// `unknown source` (the 2D and the 3D exports' `source_label`).
    pub fn label(&self) -> String {
        let mut parts = Vec::new();
        if let Some(scene) = &self.scene {
            parts.push(scene.clone());
        }
        if let Some(log) = &self.log {
            parts.push(format!("log {log}"));
        }
        if let Some(m) = &self.method {
            parts.push(m.clone());
        }
        let mut label = if parts.is_empty() { "unknown source".to_string() } else { parts.join(", ") };
        if !self.kind.is_empty() && self.log.is_none() {
            label.push_str(&format!(" ({})", self.kind));
        }
        label
    }

    /// A source of kind `kind` (`simulation` or `log`) with nothing else known.
    pub fn new(kind: &str) -> Self {
        Source { kind: kind.into(), scene: None, log: None, method: None, settings: serde_json::Value::Null }
    }
}

impl ContourMap {
    /// An empty map for `tool` from `source`.
    pub fn empty(tool: ToolInfo, source: Source) -> Self {
        ContourMap {
            format: FORMAT.into(),
            version: VERSION,
            units: "m".into(),
            frame: "world".into(),
            plane: "xz".into(),
            tool,
            polyline: Vec::new(),
            discontinuities: Vec::new(),
            faces: Vec::new(),
            samples: None,
            source,
        }
    }

    /// The map as JSON text, indented, with each point on one line, ending in a newline. The
    /// samples are written one at a time, so a map with many does not need a tree of them all.
    /// (A map that fails [`ContourMap::validate`] would write `null` for a non-finite number:
    /// the writers check first.)
    pub fn to_json(&self) -> String {
        let mut out = MapJson::new();
        out.field("format", &self.format);
        out.field("version", &self.version);
        out.field("units", &self.units);
        out.field("frame", &self.frame);
        out.field("plane", &self.plane);
        out.field("tool", &self.tool);
        out.field("polyline", &self.polyline);
        out.field("discontinuities", &self.discontinuities);
        out.field("faces", &self.faces);
        if let Some(samples) = &self.samples {
            out.rows("samples", samples.iter().map(value));
        }
        out.finish("source", &self.source)
    }

    /// Parses a map from JSON text; `path` names it in errors.
    ///
    /// # Errors
    /// [`Error::BadFile`] when it is not JSON, not a haptimap map, of another version, or a
    /// field is missing or of the wrong type (with line and column).
    pub fn from_json(text: &str, path: &Path) -> Result<Self> {
        let map: ContourMap = read_versioned(text, path, FORMAT, VERSION, "map")?;
        map.validate().map_err(|(field, why)| Error::BadFile {
            path: path.to_path_buf(),
            reason: format!("not a valid map: {field}: {why}"),
        })?;
        Ok(map)
    }

    /// Checks what the JSON Schema says beyond the types (constants, ranges) and the map's own
    /// invariants: every number finite and within 1e6 of zero, every index into `polyline`
    /// within it, every face's `from` ≤ `to`. A map that passes can be drawn and written.
    ///
    /// # Errors
    /// The offending field (`discontinuities[2].vertex`) and why.
    pub fn validate(&self) -> Check {
        let fail = |f: String, why: String| Err((f, why));
        let constants = [
            ("format", self.format.as_str(), FORMAT),
            ("units", self.units.as_str(), "m"),
            ("frame", self.frame.as_str(), "world"),
        ];
        check_constants(&constants, self.version, VERSION)?;
        if !matches!(self.plane.as_str(), "xz" | "xy" | "yz") {
            return fail("plane".into(), format!("is `{}`, must be `xz`, `xy` or `yz`", self.plane));
        }
        let num = in_range;
        let point = |f: String, p: &[f64; 2]| coords(&f, p);
        if !(self.tool.roller_radius.is_finite()
            && self.tool.roller_radius > 0.0
            && self.tool.roller_radius <= 1.0)
        {
            return fail(
                "tool.roller_radius".into(),
                format!("{} is not in (0, 1] m", self.tool.roller_radius),
            );
        }
        point("tool.axis_offset".into(), &self.tool.axis_offset)?;
        for (k, p) in self.polyline.iter().enumerate() {
            point(format!("polyline[{k}]"), p)?;
        }
        let n = self.polyline.len();
        for (k, d) in self.discontinuities.iter().enumerate() {
            let at = |f: &str| format!("discontinuities[{k}].{f}");
            point(at("position"), &d.position)?;
            num(at("turn_deg"), d.turn_deg, 0.0, 180.0)?;
            num(at("interior_deg"), d.interior_deg, 0.0, 360.0)?;
            num(at("confidence"), d.confidence, 0.0, 1.0)?;
            num(at("t"), d.t, -MAX_COORDINATE, MAX_COORDINATE)?;
            if d.vertex >= n {
                return fail(
                    at("vertex"),
                    format!("{} is not a vertex of the {n}-vertex polyline", d.vertex),
                );
            }
        }
        for (k, f) in self.faces.iter().enumerate() {
            let at = |x: &str| format!("faces[{k}].{x}");
            if f.from > f.to || f.to >= n {
                return fail(
                    at("to"),
                    format!("{}..={} is not a span of the {n}-vertex polyline", f.from, f.to),
                );
            }
            num(at("length"), f.length, 0.0, MAX_COORDINATE)?;
            num(at("direction_deg"), f.direction_deg, -180.0, 180.0)?;
            num(at("rms_residual"), f.rms_residual, 0.0, MAX_COORDINATE)?;
        }
        for (k, s) in self.samples.iter().flatten().enumerate() {
            let at = |x: &str| format!("samples[{k}].{x}");
            num(at("t"), s.t, -MAX_COORDINATE, MAX_COORDINATE)?;
            point(at("axis"), &s.axis)?;
            point(at("point"), &s.point)?;
            num(at("normal[0]"), s.normal[0], -1.0 - 1e-6, 1.0 + 1e-6)?;
            num(at("normal[1]"), s.normal[1], -1.0 - 1e-6, 1.0 + 1e-6)?;
            num(at("force"), s.force, 0.0, MAX_COORDINATE)?;
        }
        Ok(())
    }

    /// Reads a map file.
    ///
    /// # Errors
    /// [`Error::Io`] when it cannot be read; see [`ContourMap::from_json`].
    pub fn load(path: &Path) -> Result<Self> {
        use crate::input::kind::{expect, FileKind};
        expect(path, &[FileKind::Map2d, FileKind::Map3d], "a map file")?;
        let text = crate::input::read_text(path, crate::input::MAX_JSON_FILE)?;
        Self::from_json(&text, path)
    }

    /// The polyline's vertices as points.
    pub fn points(&self) -> Vec<crate::math::Point> {
        self.polyline.iter().map(|p| crate::math::pt(p[0], p[1])).collect()
    }

    /// Length of the polyline \[m\].
    pub fn length(&self) -> f64 {
        self.polyline
            .windows(2)
            .map(|w| ((w[1][0] - w[0][0]).powi(2) + (w[1][1] - w[0][1]).powi(2)).sqrt())
            .sum()
    }
}

/// Rounds a length to 1 µm (as metres).
pub fn round_len(x: f64) -> f64 {
    (x * 1e6).round() / 1e6
}

/// Rounds an angle in degrees to 1e-4°.
pub fn round_deg(x: f64) -> f64 {
    (x * 1e4).round() / 1e4
}

/// Rounds a point to 1 µm.
pub fn round_pt(p: crate::math::Point) -> [f64; 2] {
    [round_len(p.x), round_len(p.y)]
}
