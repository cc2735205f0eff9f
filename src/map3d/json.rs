//! The map3d file: written deterministically (the same map, the same bytes: fields in a fixed
//! order, numbers as serde_json writes them, as the 2D map's file), read back with validation.
//! The JSON Schema beside this file ([`SCHEMA`]) documents every field.

use super::model::{HeightMap, Map3d, FORMAT, VERSION};
use crate::error::{Error, Result};
use crate::map::file::{
    check_constants, coords, read_versioned, value as val, value, Check, MapJson, MAX_COORDINATE,
};
use std::path::Path;

/// The JSON Schema of the map3d format (draft 2020-12).
pub const SCHEMA: &str = include_str!("map3d.schema.json");
/// The largest map3d file read \[bytes\] (a cloud of a million points is about 80 MB).
pub const MAX_MAP3D_FILE: u64 = 256 << 20;
/// How deep a map3d's JSON may nest (its own structure needs 5 levels; `source` a few more).
/// The most height-map nodes a file may declare.
const MAX_NODES: usize = 1 << 26;

impl Map3d {
    /// The map as JSON text, indented, each point on one line and each height-map row on one
    /// line, ending in a newline. (A map that fails [`Map3d::validate`] may write `null` for a
    /// non-finite number: writers check first.)
    pub fn to_json(&self) -> String {
        let mut out = MapJson::new();
        out.field("format", &self.format);
        out.field("version", &self.version);
        out.field("units", &self.units);
        out.field("frame", &self.frame);
        out.field("tool", &self.tool);
        out.field("sweeps", &self.sweeps);
        out.field("edges", &self.edges);
        out.raw("heightmap", |out| write_heightmap(&self.heightmap, out));
        out.field("contours", &self.contours);
        out.rows("cloud", self.cloud.iter().map(value));
        out.field("samples", &self.samples);
        out.finish("source", &self.source)
    }

    /// Parses a map3d from JSON text; `path` names it in errors.
    ///
    /// # Errors
    /// [`Error::BadFile`] when it is not JSON, not a haptimap map3d, of another version, a field
    /// is missing or of the wrong type, or [`Map3d::validate`] refuses it (naming the field).
    pub fn from_json(text: &str, path: &Path) -> Result<Self> {
        let map: Map3d = read_versioned(text, path, FORMAT, VERSION, "map3d")?;
        map.validate().map_err(|(field, why)| Error::BadFile {
            path: path.to_path_buf(),
            reason: format!("not a valid map3d: {field}: {why}"),
        })?;
        Ok(map)
    }

    /// Reads a map3d file.
    ///
    /// # Errors
    /// [`Error::Io`] when it cannot be read; see [`Map3d::from_json`].
    pub fn load(path: &Path) -> Result<Self> {
        use crate::input::kind::{expect, FileKind};
        expect(path, &[FileKind::Map2d, FileKind::Map3d], "a map file")?;
        let text = crate::input::read_text(path, MAX_MAP3D_FILE)?;
        Self::from_json(&text, path)
    }

    /// Checks what the schema says beyond the types and the map's own invariants: the
    /// constants, every number finite and within 1e6 of zero, normals and directions within
    /// \[−1, 1\], angles in \[0, 180\], confidences in \[0, 1\], the height map's rows and columns
    /// as many as `ny` and `nx` say, every edge's sweeps indices into `sweeps`, one point per
    /// sweep, at least two.
    ///
    /// # Errors
    /// The offending field (`edges[2].sweeps[1]`) and why.
    pub fn validate(&self) -> Check {
        let constants = [
            ("format", self.format.as_str(), FORMAT),
            ("units", self.units.as_str(), "m"),
            ("frame", self.frame.as_str(), "world"),
        ];
        check_constants(&constants, self.version, VERSION)?;
        if !matches!(self.tool.shape.as_str(), "ball" | "roller") {
            return Err((
                "tool.shape".into(),
                format!("is `{}`, must be `ball` or `roller`", self.tool.shape),
            ));
        }
        num("tool.radius".into(), self.tool.radius, 1e-9, 1.0)?;
        coords("tool.axis_offset", &self.tool.axis_offset)?;
        for (k, s) in self.sweeps.iter().enumerate() {
            num(format!("sweeps[{k}].y"), s.y, -MAX_COORDINATE, MAX_COORDINATE)?;
            for (m, p) in s.polyline.iter().enumerate() {
                coords(&format!("sweeps[{k}].polyline[{m}]"), p)?;
            }
            for (m, d) in s.discontinuities.iter().enumerate() {
                let at = |f: &str| format!("sweeps[{k}].discontinuities[{m}].{f}");
                coords(&at("position"), &d.position)?;
                num(at("turn_deg"), d.turn_deg, 0.0, 180.0)?;
                num(at("confidence"), d.confidence, 0.0, 1.0)?;
            }
        }
        let n = self.sweeps.len();
        for (k, e) in self.edges.iter().enumerate() {
            let at = |f: &str| format!("edges[{k}].{f}");
            if e.sweeps.len() < 2 || e.points.len() != e.sweeps.len() {
                return Err((
                    at("sweeps"),
                    format!(
                        "{} sweeps for {} points: an edge has one point per sweep, two or more",
                        e.sweeps.len(),
                        e.points.len()
                    ),
                ));
            }
            for (m, &s) in e.sweeps.iter().enumerate() {
                if s >= n {
                    return Err((
                        format!("edges[{k}].sweeps[{m}]"),
                        format!("{s} is not one of the {n} sweeps"),
                    ));
                }
            }
            for (m, p) in e.points.iter().enumerate() {
                coords(&format!("edges[{k}].points[{m}]"), p)?;
            }
            num(at("dihedral_deg"), e.dihedral_deg, 0.0, 180.0)?;
            for (m, x) in e.direction.iter().enumerate() {
                num(format!("edges[{k}].direction[{m}]"), *x, -1.0 - 1e-6, 1.0 + 1e-6)?;
            }
            num(at("confidence"), e.confidence, 0.0, 1.0)?;
        }
        validate_heightmap(&self.heightmap)?;
        for (k, c) in self.contours.iter().enumerate() {
            num(format!("contours[{k}].z"), c.z, -MAX_COORDINATE, MAX_COORDINATE)?;
            for (l, line) in c.lines.iter().enumerate() {
                for (m, p) in line.iter().enumerate() {
                    coords(&format!("contours[{k}].lines[{l}][{m}]"), p)?;
                }
            }
        }
        for (k, c) in self.cloud.iter().enumerate() {
            coords(&format!("cloud[{k}]"), &[c[0], c[1], c[2]])?;
            for (m, x) in c.iter().enumerate().skip(3) {
                num(format!("cloud[{k}][{m}]"), *x, -1.0 - 1e-6, 1.0 + 1e-6)?;
            }
        }
        Ok(())
    }
}

use crate::map::file::in_range as num;

fn validate_heightmap(h: &HeightMap) -> Check {
    num("heightmap.x0".into(), h.x0, -MAX_COORDINATE, MAX_COORDINATE)?;
    num("heightmap.y0".into(), h.y0, -MAX_COORDINATE, MAX_COORDINATE)?;
    num("heightmap.dx".into(), h.dx, 1e-9, MAX_COORDINATE)?;
    num("heightmap.dy".into(), h.dy, 1e-9, MAX_COORDINATE)?;
    if h.nx.saturating_mul(h.ny) > MAX_NODES {
        return Err(("heightmap.nx".into(), format!("{} × {} nodes is more than {MAX_NODES}", h.nx, h.ny)));
    }
    if h.z.len() != h.ny {
        return Err(("heightmap.z".into(), format!("has {} rows, `ny` says {}", h.z.len(), h.ny)));
    }
    for (j, row) in h.z.iter().enumerate() {
        if row.len() != h.nx {
            return Err((
                format!("heightmap.z[{j}]"),
                format!("has {} values, `nx` says {}", row.len(), h.nx),
            ));
        }
        for (i, z) in row.iter().enumerate() {
            if let Some(z) = z {
                num(format!("heightmap.z[{j}][{i}]"), *z, -MAX_COORDINATE, MAX_COORDINATE)?;
            }
        }
    }
    Ok(())
}

/// Writes the height map with each row on one line.
fn write_heightmap(h: &HeightMap, out: &mut String) {
    out.push_str("{\n");
    for (k, v) in [
        ("x0", val(&h.x0)),
        ("y0", val(&h.y0)),
        ("dx", val(&h.dx)),
        ("dy", val(&h.dy)),
        ("nx", val(&h.nx)),
        ("ny", val(&h.ny)),
    ] {
        out.push_str(&format!("    \"{k}\": {v},\n"));
    }
    if h.z.is_empty() {
        out.push_str("    \"z\": []\n  }");
        return;
    }
    out.push_str("    \"z\": [\n");
    for (j, row) in h.z.iter().enumerate() {
        out.push_str("      ");
        out.push_str(&val(row).to_string().replace(',', ", "));
        out.push_str(if j + 1 < h.z.len() { ",\n" } else { "\n" });
    }
    out.push_str("    ]\n  }");
}
