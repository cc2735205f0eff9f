//! Reading input files a user (or anybody) hands over: whole text files read up to a limit, so
//! that a file that never ends (`/dev/zero`) is an error that says the limit; a UTF-8 byte-order
//! mark skipped; JSON objects with a key given twice refused, naming where, instead of letting
//! the last one win; and the field-by-field reader of JSON documents the scene files share
//! ([`fields`]); and what kind of file a path holds ([`kind`]), so that a file handed to the
//! wrong command is named for what it is.

pub mod fields;
pub mod kind;

use crate::error::{Error, Result};
use serde::de::{DeserializeSeed, MapAccess, SeqAccess, Visitor};
use std::cell::RefCell;
use std::fs::File;
use std::path::Path;

/// The largest JSON file (scene, map, truth) read \[bytes\] (16 MiB: a map with its samples is
/// a few MiB).
pub const MAX_JSON_FILE: u64 = 16 << 20;

/// Reads a file of at most `limit` bytes whole, as text.
///
/// # Errors
/// [`Error::Io`] when it cannot be read, is larger than `limit` (the message says the limit; a
/// file that never ends, like `/dev/zero`, stops there), or is not UTF-8.
pub fn read_text(path: &Path, limit: u64) -> Result<String> {
    use std::io::Read;
    let f = File::open(path).map_err(|e| Error::io(path, e))?;
    if f.metadata().map(|m| m.is_dir()).unwrap_or(false) {
        return Err(Error::io(path, std::io::Error::other("is a directory, not a file")));
    }
    let mut buf = Vec::new();
    f.take(limit + 1).read_to_end(&mut buf).map_err(|e| Error::io(path, e))?;
    if buf.len() as u64 > limit {
        return Err(Error::io(
            path,
            std::io::Error::other(format!("larger than the {} MiB this file may have", limit >> 20)),
        ));
    }
    String::from_utf8(buf).map_err(|e| {
        Error::io(
            path,
            std::io::Error::other(format!("not UTF-8 text (byte {})", e.utf8_error().valid_up_to())),
        )
    })
}

/// Checks the shape of a JSON text before it is parsed into a tree: at most `max_values`
/// values (a tree of them takes tens of bytes each, whatever the text) and at most `max_depth`
/// levels of nesting. Counted lexically (commas and brackets outside strings), in one pass.
///
/// # Errors
/// How many there are, and the limit.
pub fn check_structure(text: &str, max_values: usize, max_depth: usize) -> std::result::Result<(), String> {
    let (mut values, mut depth, mut in_str, mut escaped) = (1usize, 0usize, false, false);
    for b in text.bytes() {
        if in_str {
            if escaped {
                escaped = false;
            } else if b == b'\\' {
                escaped = true;
            } else if b == b'"' {
                in_str = false;
            }
            continue;
        }
        match b {
            b'"' => in_str = true,
            b'[' | b'{' => {
                depth += 1;
                values += 1;
                if depth > max_depth {
                    return Err(format!("nested more than {max_depth} levels deep"));
                }
            }
            b']' | b'}' => depth = depth.saturating_sub(1),
            b',' => {
                values += 1;
                if values > max_values {
                    return Err(format!("more than {max_values} values"));
                }
            }
            _ => {}
        }
    }
    Ok(())
}

/// `text` without a leading UTF-8 byte-order mark.
pub fn strip_bom(text: &str) -> &str {
    text.strip_prefix('\u{feff}').unwrap_or(text)
}

/// The first key given twice in one object of the JSON `text`: (the object's path, like
/// `objects[1].table`, or `(file)` for the top level; the key). `None` when there is none or the
/// text is not JSON (the caller's parser says why).
pub fn duplicate_key(text: &str) -> Option<(String, String)> {
    let found = RefCell::new(None);
    let mut de = serde_json::Deserializer::from_str(text);
    let _ = Walk { path: String::new(), found: &found }.deserialize(&mut de);
    found.into_inner()
}

/// Walks a JSON value, noting the first object with a key given twice.
struct Walk<'a> {
    path: String,
    found: &'a RefCell<Option<(String, String)>>,
}

impl<'de> DeserializeSeed<'de> for Walk<'_> {
    type Value = ();
    fn deserialize<D: serde::Deserializer<'de>>(self, d: D) -> std::result::Result<(), D::Error> {
        d.deserialize_any(self)
    }
}

impl<'de> Visitor<'de> for Walk<'_> {
    type Value = ();

    fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("any JSON value")
    }

    fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> std::result::Result<(), A::Error> {
        let mut keys = std::collections::HashSet::new();
        while let Some(k) = map.next_key::<String>()? {
            let at = if self.path.is_empty() { k.clone() } else { format!("{}.{k}", self.path) };
            if !keys.insert(k.clone()) && self.found.borrow().is_none() {
                let object = if self.path.is_empty() { "(file)".to_string() } else { self.path.clone() };
                *self.found.borrow_mut() = Some((object, k));
            }
            map.next_value_seed(Walk { path: at, found: self.found })?;
        }
        Ok(())
    }

    fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> std::result::Result<(), A::Error> {
        let mut i = 0usize;
        while seq
            .next_element_seed(Walk { path: format!("{}[{i}]", self.path), found: self.found })?
            .is_some()
        {
            i += 1;
        }
        Ok(())
    }

    fn visit_bool<E>(self, _: bool) -> std::result::Result<(), E> {
        Ok(())
    }
    fn visit_i64<E>(self, _: i64) -> std::result::Result<(), E> {
        Ok(())
    }
    fn visit_u64<E>(self, _: u64) -> std::result::Result<(), E> {
        Ok(())
    }
    fn visit_f64<E>(self, _: f64) -> std::result::Result<(), E> {
        Ok(())
    }
    fn visit_str<E>(self, _: &str) -> std::result::Result<(), E> {
        Ok(())
    }
    fn visit_unit<E>(self) -> std::result::Result<(), E> {
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reading_stops_at_the_limit() {
        let e = read_text(Path::new("/dev/zero"), 1 << 20).unwrap_err().to_string();
        assert!(e.contains("1 MiB"), "{e}");
        let dir = tempfile::tempdir().unwrap();
        assert!(read_text(dir.path(), 1 << 20).unwrap_err().to_string().contains("directory"));
    }

    #[test]
    fn duplicate_keys_are_found_where_they_are() {
        assert_eq!(
            duplicate_key(r#"{"a": 1, "b": {"c": [1, {"d": 2, "d": 3}]}}"#),
            Some(("b.c[1]".into(), "d".into()))
        );
        assert_eq!(
            duplicate_key(r#"{"start_x": 0, "start_x": 1}"#),
            Some(("(file)".into(), "start_x".into()))
        );
        assert_eq!(duplicate_key(r#"{"a": {"x": 1}, "b": {"x": 1}}"#), None);
        assert_eq!(duplicate_key("not json"), None);
        assert_eq!(strip_bom("\u{feff}{}"), "{}");
        assert!(check_structure(r#"{"a": [1, 2, 3], "b": "[[[,,,"}"#, 10, 3).is_ok());
        assert!(check_structure("[[[[1]]]]", 100, 3).unwrap_err().contains("3 levels"));
        assert!(check_structure("[1,2,3,4,5]", 3, 3).unwrap_err().contains("3 values"));
    }
}
