//! JSON documents a user hands over, read field by field so that every error names its full
//! path (`objects[2].shape.radius`, `objects[0].colour: unknown field (did you mean
//! \`color\`?)`): the reader core of the 2D and 3D scene files. serde's derives with
//! `deny_unknown_fields` cannot name the path without another crate; here the rules are the same
//! for every file: the document's size and depth bounded before a tree is made of it, a key given
//! twice refused, `NaN`/`Infinity`/1e999 named where they are, unknown fields refused with the
//! nearest known name.

use crate::error::{Error, Result};
use serde_json::{Map, Value};

/// Parses `text` into a JSON tree for field-by-field reading: a byte-order mark skipped, at most
/// `max_values` values nested at most `max_depth` deep (checked before the tree is made), the
/// numbers JSON cannot hold marked ([`mark_non_finite`]) so that [`num`] names them, and a key
/// given twice refused.
///
/// # Errors
/// `bad` with the field `(file)` (or the key's path) and the reason.
pub fn document(text: &str, max_values: usize, max_depth: usize, bad: &BadFn) -> Result<Value> {
    let text = super::strip_bom(text);
    super::check_structure(text, max_values, max_depth).map_err(|r| bad("(file)", r))?;
    let marked = mark_non_finite(text);
    let root: Value =
        serde_json::from_str(&marked).map_err(|e| bad("(file)", format!("not valid JSON: {e}")))?;
    if let Some((object, key)) = super::duplicate_key(&marked) {
        let field = if object == "(file)" { key.clone() } else { format!("{object}.{key}") };
        return Err(bad(&field, format!("`{key}` is given twice (which one is meant?)")));
    }
    Ok(root)
}

/// The name of `known` nearest to `given`, when it is near enough to be what was meant: at
/// most a third of its letters apart (edits: insert, delete, replace, swap two neighbours), and
/// not the same.
pub fn did_you_mean<'a>(given: &str, known: &[&'a str]) -> Option<&'a str> {
    let given_l = given.to_lowercase();
    let best = known
        .iter()
        .map(|k| (edit_distance(&given_l, &k.to_lowercase()), *k))
        .filter(|(d, k)| *k != given && *d <= (k.chars().count().max(3) / 3).max(1))
        .min_by_key(|(d, _)| *d)?;
    Some(best.1)
}

/// The optimal-string-alignment distance between `a` and `b`.
fn edit_distance(a: &str, b: &str) -> usize {
    let (a, b): (Vec<char>, Vec<char>) = (a.chars().collect(), b.chars().collect());
    let mut d = vec![vec![0usize; b.len() + 1]; a.len() + 1];
    for (i, row) in d.iter_mut().enumerate() {
        row[0] = i;
    }
    for (j, x) in d[0].iter_mut().enumerate() {
        *x = j;
    }
    for i in 1..=a.len() {
        for j in 1..=b.len() {
            let cost = usize::from(a[i - 1] != b[j - 1]);
            d[i][j] = (d[i - 1][j] + 1).min(d[i][j - 1] + 1).min(d[i - 1][j - 1] + cost);
            if i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1] {
                d[i][j] = d[i][j].min(d[i - 2][j - 2] + 1);
            }
        }
    }
    d[a.len()][b.len()]
}

/// Makes the error of the field at a path (`objects[2].shape.radius`) with a reason.
pub type BadFn<'a> = dyn Fn(&str, String) -> Error + 'a;

/// An object's fields while they are read: each taken once, the rest "unknown field"
/// ([`Fields::finish`], with the nearest known name as a suggestion); errors name the field by
/// its path.
pub struct Fields<'b> {
    map: Map<String, Value>,
    at: String,
    /// The keys asked for so far: the names this object knows.
    asked: Vec<String>,
    /// Makes the error of a field (its path) and a reason.
    pub bad: &'b BadFn<'b>,
}

impl<'b> Fields<'b> {
    /// The fields of the object `v` at the path `at` (`""` for the document's top).
    ///
    /// # Errors
    /// `bad` when `v` is not an object.
    pub fn new(v: &Value, at: &str, bad: &'b BadFn<'b>) -> Result<Self> {
        let map = v
            .as_object()
            .ok_or_else(|| bad(if at.is_empty() { "(file)" } else { at }, "must be an object".into()))?
            .clone();
        Ok(Fields { map, at: at.to_string(), asked: Vec::new(), bad })
    }

    /// The path of the field `key` of this object.
    pub fn path(&self, key: &str) -> String {
        if self.at.is_empty() {
            key.to_string()
        } else {
            format!("{}.{key}", self.at)
        }
    }

    /// The field `key`, if given (taken: it is no longer unknown).
    pub fn take(&mut self, key: &str) -> Option<Value> {
        self.asked.push(key.to_string());
        self.map.remove(key)
    }

    /// The field `key`, which must be there.
    ///
    /// # Errors
    /// `bad` ("missing") when it is not.
    pub fn req(&mut self, key: &str) -> Result<Value> {
        let p = self.path(key);
        self.take(key).ok_or_else(|| (self.bad)(&p, "missing".into()))
    }

    /// The finite number `key`, which must be there.
    ///
    /// # Errors
    /// `bad` when it is missing, not a number or not finite.
    pub fn num(&mut self, key: &str) -> Result<f64> {
        let v = self.req(key)?;
        num(v, &self.path(key), self.bad)
    }

    /// The end of the object: a field not taken is an unknown one (a typo is not silently
    /// ignored), said with the known name nearest to it.
    ///
    /// # Errors
    /// `bad` ("unknown field") for the first field not taken.
    pub fn finish(self) -> Result<()> {
        match self.map.keys().next() {
            Some(k) => {
                let known: Vec<&str> = self.asked.iter().map(String::as_str).collect();
                let hint =
                    did_you_mean(k, &known).map(|s| format!(" (did you mean `{s}`?)")).unwrap_or_default();
                Err((self.bad)(&self.path(k), format!("unknown field{hint}")))
            }
            None => Ok(()),
        }
    }
}

/// Marks the numbers JSON cannot hold as strings, so that the field they are in can be named:
/// `NaN`, `Infinity`, `-Infinity` (as Python writes them) and literals too large for f64.
pub fn mark_non_finite(text: &str) -> String {
    let b = text.as_bytes();
    let mut out = String::with_capacity(text.len());
    let (mut i, mut start) = (0, 0);
    let mut in_str = false;
    while i < b.len() {
        let c = b[i];
        if in_str {
            if c == b'\\' {
                i += 1;
            } else if c == b'"' {
                in_str = false;
            }
            i += 1;
            continue;
        }
        if c == b'"' {
            in_str = true;
            i += 1;
            continue;
        }
        if c == b'-' || c.is_ascii_alphanumeric() {
            let j = i + b[i..]
                .iter()
                .take_while(|&&d| d == b'-' || d == b'+' || d == b'.' || d.is_ascii_alphanumeric())
                .count();
            let tok = &text[i..j];
            let non_finite = matches!(tok, "NaN" | "-NaN" | "Infinity" | "-Infinity")
                || (tok.starts_with(|d: char| d == '-' || d.is_ascii_digit())
                    && tok.parse::<f64>().is_ok_and(|x| !x.is_finite()));
            if non_finite {
                out.push_str(&text[start..i]);
                // JSON's escape for the marker's leading NUL, which no scene file contains.
                out.push_str(&format!("\"\\u0000non-finite:{tok}\""));
                start = j;
            }
            i = j;
            continue;
        }
        i += 1;
    }
    out.push_str(&text[start..]);
    out
}

/// The prefix [`mark_non_finite`] gives the numbers it marks.
pub const NON_FINITE: &str = "\u{0}non-finite:";

/// The finite number `v`, the field at `at`.
///
/// # Errors
/// `bad` when it is not a number, or not finite (a marked `NaN`, `Infinity`, `1e999`).
pub fn num(v: Value, at: &str, bad: &BadFn) -> Result<f64> {
    if let Some(tok) = v.as_str().and_then(|s| s.strip_prefix(NON_FINITE)) {
        return Err(bad(at, format!("non-finite number {tok}")));
    }
    match v.as_f64() {
        Some(x) if x.is_finite() => Ok(x),
        Some(x) => Err(bad(at, format!("non-finite number {x}"))),
        None => Err(bad(at, format!("must be a number, got {v}"))),
    }
}

/// The string `v`, the field at `at`.
///
/// # Errors
/// `bad` when it is not a string.
pub fn str_of(v: Value, at: &str, bad: &BadFn) -> Result<String> {
    v.as_str().map(str::to_string).ok_or_else(|| bad(at, "must be a string".into()))
}

/// `x` is finite.
///
/// # Errors
/// Why not.
pub fn finite(x: f64) -> Result<(), String> {
    if x.is_finite() {
        Ok(())
    } else {
        Err(format!("non-finite number {x}"))
    }
}

/// `x` is at most `max`.
///
/// # Errors
/// Why not.
pub fn at_most(x: f64, max: f64) -> Result<(), String> {
    if x <= max {
        Ok(())
    } else {
        Err(format!("{x} is above {max:e}"))
    }
}

/// `x` is finite and positive.
///
/// # Errors
/// Why not.
pub fn positive(x: f64) -> Result<(), String> {
    finite(x)?;
    if x > 0.0 {
        Ok(())
    } else {
        Err(format!("must be positive, got {x}"))
    }
}

/// `x` is finite and not negative.
///
/// # Errors
/// Why not.
pub fn non_negative(x: f64) -> Result<(), String> {
    finite(x)?;
    if x >= 0.0 {
        Ok(())
    } else {
        Err(format!("must not be negative, got {x}"))
    }
}

/// Replaces characters that do not belong in a file name.
pub fn sanitize(name: &str) -> String {
    name.chars().map(|c| if c.is_ascii_alphanumeric() || "-_.".contains(c) { c } else { '_' }).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_nearest_name_is_suggested() {
        let known = ["stool", "triangle", "box"];
        assert_eq!(did_you_mean("stoool", &known), Some("stool"));
        assert_eq!(did_you_mean("Box", &known), Some("box"));
        assert_eq!(did_you_mean("trinagle", &known), Some("triangle"));
        assert_eq!(did_you_mean("pyramid", &known), None);
        assert_eq!(did_you_mean("stool", &known), None, "the same name is no suggestion");
        assert_eq!(edit_distance("colour", "color"), 1);
        assert_eq!(edit_distance("ab", "ba"), 1);
    }

    #[test]
    fn an_unknown_field_is_named_with_a_suggestion() {
        let bad = |f: &str, r: String| Error::ConfigInvalid { field: f.into(), reason: r };
        let v = document(r#"{"name": "x", "matrial": "wood"}"#, 100, 4, &bad).unwrap();
        let mut f = Fields::new(&v, "objects[0]", &bad).unwrap();
        f.take("name");
        f.take("material");
        let e = f.finish().unwrap_err().to_string();
        assert!(e.contains("objects[0].matrial") && e.contains("did you mean `material`?"), "{e}");
        let e = document(r#"{"a": 1, "a": 2}"#, 100, 4, &bad).unwrap_err().to_string();
        assert!(e.contains("given twice"), "{e}");
        let v = document(r#"{"x": NaN}"#, 100, 4, &bad).unwrap();
        let e = num(v["x"].clone(), "x", &bad).unwrap_err().to_string();
        assert!(e.contains("non-finite number NaN"), "{e}");
    }
}
