//! The map files' core, shared by the 2D map (`haptimap.map`, [`super::ContourMap`]) and the
//! 3D one (`haptimap.map3d`, `crate::map3d::Map3d`): one way to write them and one way to read
//! them, as parry shares its code between its dimensions.
//!
//! - Writing ([`MapJson`]): deterministic JSON — the fields in a fixed order, indented by two
//!   spaces a level, each point (an array of numbers) on one line, long lists written an item
//!   at a time ([`MapJson::rows`]) so that no tree of them all is built; the same map, the same
//!   bytes.
//! - Reading ([`read_versioned`]): a byte-order mark skipped, the nesting bounded before a tree
//!   is made, a key given twice refused, the format and the version checked before the whole
//!   document is parsed, so that another kind of file is named for what it is.
//! - Checking: the constants ([`check_constants`]) and the ranges ([`in_range`], [`coords`])
//!   every validator of a map file applies beyond its JSON Schema's types.

use crate::error::{Error, Result};
use serde::de::DeserializeOwned;
use serde::Serialize;
use std::path::Path;

/// The largest coordinate a map may hold \[m\].
pub const MAX_COORDINATE: f64 = 1e6;
/// How deep a map's JSON may nest (its own structure needs 5 levels; `source` may hold a few
/// more): a deeper text is refused before a tree is made of it (a tree 128 levels deep takes a
/// gigabyte to write back indented).
pub const MAX_JSON_DEPTH: usize = 16;

/// What a validator says of a map: `Err((field, why))` for the first field that fails.
pub type Check = std::result::Result<(), (String, String)>;

/// A part of a map as a JSON value.
pub fn value<T: Serialize>(x: &T) -> serde_json::Value {
    serde_json::to_value(x).expect("a map's parts serialise")
}

/// A map file's JSON being written, one top-level field after the other.
pub struct MapJson {
    out: String,
}

impl Default for MapJson {
    fn default() -> Self {
        Self::new()
    }
}

impl MapJson {
    /// An object with no field yet.
    pub fn new() -> Self {
        MapJson { out: String::from("{\n") }
    }

    fn key(&mut self, key: &str) {
        self.out.push_str("  ");
        self.out.push_str(&serde_json::to_string(key).expect("a key serialises"));
        self.out.push_str(": ");
    }

    /// The field `key` with the value `v` ([`write_json`]).
    pub fn field(&mut self, key: &str, v: &impl Serialize) {
        self.key(key);
        write_json(&value(v), 1, &mut self.out);
        self.out.push_str(",\n");
    }

    /// The field `key`, its value written by `write` (at the first level's indentation).
    pub fn raw(&mut self, key: &str, write: impl FnOnce(&mut String)) {
        self.key(key);
        write(&mut self.out);
        self.out.push_str(",\n");
    }

    /// The field `key`: a list written one item per line (without a tree of them all).
    pub fn rows(&mut self, key: &str, items: impl ExactSizeIterator<Item = serde_json::Value>) {
        let n = items.len();
        if n == 0 {
            self.out.push_str(&format!("  \"{key}\": [],\n"));
            return;
        }
        self.out.push_str(&format!("  \"{key}\": [\n"));
        for (i, x) in items.enumerate() {
            self.out.push_str("    ");
            write_json(&x, 2, &mut self.out);
            self.out.push_str(if i + 1 < n { ",\n" } else { "\n" });
        }
        self.out.push_str("  ],\n");
    }

    /// The last field, `key` with `v`; the text, ending in a newline.
    pub fn finish(mut self, key: &str, v: &impl Serialize) -> String {
        self.key(key);
        write_json(&value(v), 1, &mut self.out);
        self.out.push_str("\n}\n");
        self.out
    }
}

/// Writes `v` indented by two spaces a level, with arrays of numbers (points) on one line.
pub fn write_json(v: &serde_json::Value, level: usize, out: &mut String) {
    use serde_json::Value;
    let pad = |n: usize, out: &mut String| out.extend(std::iter::repeat_n(' ', 2 * n));
    match v {
        Value::Object(map) if !map.is_empty() => {
            out.push_str("{\n");
            for (i, (k, x)) in map.iter().enumerate() {
                pad(level + 1, out);
                out.push_str(&serde_json::to_string(k).expect("a key serialises"));
                out.push_str(": ");
                write_json(x, level + 1, out);
                out.push_str(if i + 1 < map.len() { ",\n" } else { "\n" });
            }
            pad(level, out);
            out.push('}');
        }
        Value::Array(items) if !items.is_empty() && !items.iter().all(|x| x.is_number()) => {
            out.push_str("[\n");
            for (i, x) in items.iter().enumerate() {
                pad(level + 1, out);
                write_json(x, level + 1, out);
                out.push_str(if i + 1 < items.len() { ",\n" } else { "\n" });
            }
            pad(level, out);
            out.push(']');
        }
        Value::Array(items) => {
            let inner: Vec<String> = items.iter().map(|x| x.to_string()).collect();
            out.push('[');
            out.push_str(&inner.join(", "));
            out.push(']');
        }
        other => out.push_str(&other.to_string()),
    }
}

/// Parses the map file `text` of the format `format` at `version` (a `noun`, `map` or `map3d`,
/// names it in messages); `path` names the file. The caller then validates what it got.
///
/// # Errors
/// [`Error::BadFile`] when it is not JSON, nests too deep, gives a key twice, is another kind of
/// file or another version, or a field is missing or of the wrong type (with line and column).
pub fn read_versioned<T: DeserializeOwned>(
    text: &str,
    path: &Path,
    format: &str,
    version: u32,
    noun: &str,
) -> Result<T> {
    let bad = |reason: String| Error::BadFile { path: path.to_path_buf(), reason };
    let text = crate::input::strip_bom(text);
    crate::input::check_structure(text, usize::MAX, MAX_JSON_DEPTH)
        .map_err(|r| bad(format!("not a valid {noun}: {r}")))?;
    // The format and the version first, without a tree of the whole document.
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
        Some(f) if f == format => {}
        Some(other) => return Err(bad(format!("format is `{other}`, not a haptimap {noun} (`{format}`)"))),
        None => return Err(bad(format!("no `format` field: not a haptimap {noun} (`{format}`)"))),
    }
    match v.version.as_ref().and_then(|f| f.as_u64()) {
        Some(n) if n == u64::from(version) => {}
        Some(n) => {
            return Err(bad(format!("{noun} format version {n}; this haptimap reads version {version}")))
        }
        None => return Err(bad("no integer `version` field".into())),
    }
    serde_json::from_str(text).map_err(|e| bad(format!("not a valid {noun}: {e}")))
}

/// The constant fields of a map file — (field, what it holds, what it must hold) — and its
/// version against the one this build writes.
///
/// # Errors
/// The first field that differs, and how.
pub fn check_constants(fields: &[(&str, &str, &str)], version: u32, want: u32) -> Check {
    for (f, got, must) in fields {
        if got != must {
            return Err((f.to_string(), format!("is `{got}`, must be `{must}`")));
        }
    }
    if version != want {
        return Err(("version".into(), format!("is {version}, must be {want}")));
    }
    Ok(())
}

/// `v` is finite and in [`lo`, `hi`].
///
/// # Errors
/// The field and the range.
pub fn in_range(f: String, v: f64, lo: f64, hi: f64) -> Check {
    if v.is_finite() && v >= lo && v <= hi {
        Ok(())
    } else {
        Err((f, format!("{v} is outside [{lo}, {hi}]")))
    }
}

/// Every coordinate of the point `p` at `f` is finite and within [`MAX_COORDINATE`] of zero.
///
/// # Errors
/// The coordinate (`f[1]`) and the range.
pub fn coords(f: &str, p: &[f64]) -> Check {
    for (k, x) in p.iter().enumerate() {
        in_range(format!("{f}[{k}]"), *x, -MAX_COORDINATE, MAX_COORDINATE)?;
    }
    Ok(())
}
