//! The map3d file: written deterministically (the same map, the same bytes: fields in a fixed
//! order, numbers as serde_json writes them, as the 2D map's file), read back with validation.
//! The JSON Schema beside this file ([`SCHEMA`]) documents every field.

use super::model::{HeightMap, Map3d, FORMAT, VERSION};
use crate::error::{Error, Result};
use crate::map::model::{write_json, MAX_COORDINATE};
use serde::Serialize;
use std::path::Path;

/// The JSON Schema of the map3d format (draft 2020-12).
pub const SCHEMA: &str = include_str!("map3d.schema.json");
/// The largest map3d file read \[bytes\] (a cloud of a million points is about 80 MB).
pub const MAX_MAP3D_FILE: u64 = 256 << 20;
/// How deep a map3d's JSON may nest (its own structure needs 5 levels; `source` a few more).
const MAX_JSON_DEPTH: usize = 16;
/// The most height-map nodes a file may declare.
const MAX_NODES: usize = 1 << 26;

fn val<T: Serialize>(x: &T) -> serde_json::Value {
    serde_json::to_value(x).expect("a map's parts serialise")
}

impl Map3d {
    /// The map as JSON text, indented, each point on one line and each height-map row on one
    /// line, ending in a newline. (A map that fails [`Map3d::validate`] may write `null` for a
    /// non-finite number: writers check first.)
    pub fn to_json(&self) -> String {
        let mut out = String::from("{\n");
        let put = |out: &mut String, k: &str, x: &serde_json::Value| {
            out.push_str("  ");
            out.push_str(&serde_json::to_string(k).expect("a key serialises"));
            out.push_str(": ");
            write_json(x, 1, out);
            out.push_str(",\n");
        };
        put(&mut out, "format", &val(&self.format));
        put(&mut out, "version", &val(&self.version));
        put(&mut out, "units", &val(&self.units));
        put(&mut out, "frame", &val(&self.frame));
        put(&mut out, "tool", &val(&self.tool));
        put(&mut out, "sweeps", &val(&self.sweeps));
        put(&mut out, "edges", &val(&self.edges));
        out.push_str("  \"heightmap\": ");
        write_heightmap(&self.heightmap, &mut out);
        out.push_str(",\n");
        put(&mut out, "contours", &val(&self.contours));
        write_rows(&mut out, "cloud", self.cloud.iter().map(val));
        put(&mut out, "samples", &val(&self.samples));
        out.push_str("  \"source\": ");
        write_json(&val(&self.source), 1, &mut out);
        out.push_str("\n}\n");
        out
    }

    /// Parses a map3d from JSON text; `path` names it in errors.
    ///
    /// # Errors
    /// [`Error::BadFile`] when it is not JSON, not a haptimap map3d, of another version, a field
    /// is missing or of the wrong type, or [`Map3d::validate`] refuses it (naming the field).
    pub fn from_json(text: &str, path: &Path) -> Result<Self> {
        let bad = |reason: String| Error::BadFile { path: path.to_path_buf(), reason };
        let text = crate::input::strip_bom(text);
        crate::input::check_structure(text, usize::MAX, MAX_JSON_DEPTH)
            .map_err(|r| bad(format!("not a valid map3d: {r}")))?;
        #[derive(serde::Deserialize)]
        struct Head {
            format: Option<serde_json::Value>,
            version: Option<serde_json::Value>,
        }
        let v: Head = serde_json::from_str(text).map_err(|e| bad(format!("not valid JSON: {e}")))?;
        if let Some((object, key)) = crate::input::duplicate_key(text) {
            return Err(bad(format!("{object}: `{key}` is given twice")));
        }
        match v.format.as_ref().and_then(|f| f.as_str()) {
            Some(FORMAT) => {}
            Some(other) => {
                return Err(bad(format!("format is `{other}`, not a haptimap map3d (`{FORMAT}`)")))
            }
            None => return Err(bad(format!("no `format` field: not a haptimap map3d (`{FORMAT}`)"))),
        }
        match v.version.as_ref().and_then(|f| f.as_u64()) {
            Some(n) if n == u64::from(VERSION) => {}
            Some(n) => {
                return Err(bad(format!("map3d format version {n}; this haptimap reads version {VERSION}")))
            }
            None => return Err(bad("no integer `version` field".into())),
        }
        let map: Map3d = serde_json::from_str(text).map_err(|e| bad(format!("not a valid map3d: {e}")))?;
        map.validate().map_err(|(field, why)| bad(format!("not a valid map3d: {field}: {why}")))?;
        Ok(map)
    }

    /// Reads a map3d file.
    ///
    /// # Errors
    /// [`Error::Io`] when it cannot be read; see [`Map3d::from_json`].
    pub fn load(path: &Path) -> Result<Self> {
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
    pub fn validate(&self) -> std::result::Result<(), (String, String)> {
        for (f, got, want) in [
            ("format", self.format.as_str(), FORMAT),
            ("units", self.units.as_str(), "m"),
            ("frame", self.frame.as_str(), "world"),
        ] {
            if got != want {
                return Err((f.into(), format!("is `{got}`, must be `{want}`")));
            }
        }
        if self.version != VERSION {
            return Err(("version".into(), format!("is {}, must be {VERSION}", self.version)));
        }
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

type Check = std::result::Result<(), (String, String)>;

fn num(f: String, v: f64, lo: f64, hi: f64) -> Check {
    if v.is_finite() && v >= lo && v <= hi {
        Ok(())
    } else {
        Err((f, format!("{v} is outside [{lo}, {hi}]")))
    }
}

fn coords(f: &str, p: &[f64]) -> Check {
    for (k, x) in p.iter().enumerate() {
        num(format!("{f}[{k}]"), *x, -MAX_COORDINATE, MAX_COORDINATE)?;
    }
    Ok(())
}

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

/// Writes `key: [...]` with each item on one line (without a tree of them all).
fn write_rows(out: &mut String, key: &str, items: impl ExactSizeIterator<Item = serde_json::Value>) {
    let n = items.len();
    if n == 0 {
        out.push_str(&format!("  \"{key}\": [],\n"));
        return;
    }
    out.push_str(&format!("  \"{key}\": [\n"));
    for (i, x) in items.enumerate() {
        out.push_str("    ");
        write_json(&x, 2, out);
        out.push_str(if i + 1 < n { ",\n" } else { "\n" });
    }
    out.push_str("  ],\n");
}
