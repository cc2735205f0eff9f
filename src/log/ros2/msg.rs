//! The `ros2msg` schema text of an MCAP channel parsed into message definitions.
//!
//! The text is the top-level type's `.msg` text, then each dependency after a line of `=` signs
//! and a line `MSG: pkg/Type` (rosbag2 writes the `.msg` files verbatim, with comments, blank
//! lines and default values; other writers give bare `TYPE NAME` lines). Parsed here:
//! - fields `TYPE NAME` with an optional default value (`float64 x 0.0`, `string s "a b"`,
//!   `int32[] v [1, 2]`), kept as text;
//! - constants `TYPE NAME=VALUE` (`uint8 FOO=1`, `string S="x"`), which are not serialized;
//! - comments from `#` (outside quotes) to the end of the line, and blank lines;
//! - `IDL: pkg/msg/Type` sections, skipped (their types cannot be used);
//! - types: `bool byte char int8 uint8 int16 uint16 int32 uint32 int64 uint64 float32 float64
//!   string wstring`, bounded strings `string<=N`, fixed arrays `T\[N\]`, sequences `T\[\]`, bounded
//!   sequences `T[<=N]`, and nested messages `pkg/Type`, `pkg/msg/Type` or `Type` (same package
//!   as the referring type; `Header` is `std_msgs/Header`).
//!
//! Type names are normalized to `pkg/Type` ([`normalize_type_name`]). `builtin_interfaces/Time`
//! and `builtin_interfaces/Duration` are known when the text does not define them. Every error
//! names the type and the schema line.

use crate::error::{Error, Result};
use std::collections::{BTreeMap, BTreeSet};

/// The deepest nesting of message types accepted (a chain of nested fields, counted from any
/// type); real messages nest less than ten deep.
pub const MAX_DEPTH: usize = 32;

/// A fixed-size CDR primitive.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Primitive {
    /// `bool`: one byte, 0 or 1.
    Bool,
    /// `byte`: one octet.
    Byte,
    /// `char`: one unsigned byte.
    Char,
    /// `int8`.
    Int8,
    /// `uint8`.
    Uint8,
    /// `int16`.
    Int16,
    /// `uint16`.
    Uint16,
    /// `int32`.
    Int32,
    /// `uint32`.
    Uint32,
    /// `int64`.
    Int64,
    /// `uint64`.
    Uint64,
    /// `float32`: IEEE 754 single.
    Float32,
    /// `float64`: IEEE 754 double.
    Float64,
}

impl Primitive {
    /// The primitive a `.msg` type name denotes, if any.
    pub fn from_name(name: &str) -> Option<Primitive> {
        Some(match name {
            "bool" => Primitive::Bool,
            "byte" => Primitive::Byte,
            "char" => Primitive::Char,
            "int8" => Primitive::Int8,
            "uint8" => Primitive::Uint8,
            "int16" => Primitive::Int16,
            "uint16" => Primitive::Uint16,
            "int32" => Primitive::Int32,
            "uint32" => Primitive::Uint32,
            "int64" => Primitive::Int64,
            "uint64" => Primitive::Uint64,
            "float32" => Primitive::Float32,
            "float64" => Primitive::Float64,
            _ => return None,
        })
    }

    /// Its `.msg` name.
    pub fn name(self) -> &'static str {
        match self {
            Primitive::Bool => "bool",
            Primitive::Byte => "byte",
            Primitive::Char => "char",
            Primitive::Int8 => "int8",
            Primitive::Uint8 => "uint8",
            Primitive::Int16 => "int16",
            Primitive::Uint16 => "uint16",
            Primitive::Int32 => "int32",
            Primitive::Uint32 => "uint32",
            Primitive::Int64 => "int64",
            Primitive::Uint64 => "uint64",
            Primitive::Float32 => "float32",
            Primitive::Float64 => "float64",
        }
    }

    /// Its serialized size \[bytes\], which is also its CDR alignment.
    pub fn size(self) -> usize {
        match self {
            Primitive::Bool | Primitive::Byte | Primitive::Char | Primitive::Int8 | Primitive::Uint8 => 1,
            Primitive::Int16 | Primitive::Uint16 => 2,
            Primitive::Int32 | Primitive::Uint32 | Primitive::Float32 => 4,
            Primitive::Int64 | Primitive::Uint64 | Primitive::Float64 => 8,
        }
    }
}

/// The element type of a field, without its array part.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum BaseType {
    /// A fixed-size primitive.
    Primitive(Primitive),
    /// `string` or `string<=N` (`bound` N bytes).
    String {
        /// The maximum length \[bytes\], if bounded.
        bound: Option<u32>,
    },
    /// `wstring` or `wstring<=N` (`bound` N characters).
    WString {
        /// The maximum length \[characters\], if bounded.
        bound: Option<u32>,
    },
    /// A nested message, by its normalized name `pkg/Type`.
    Message(String),
}

/// How many elements a field holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Arity {
    /// One element: `T`.
    Single,
    /// A fixed array of N ≥ 1 elements, serialized without a count: `T[N]`.
    Array(u32),
    /// An unbounded sequence, serialized as a `uint32` count then the elements: `T[]`.
    Sequence,
    /// A sequence of at most N elements: `T[<=N]`.
    BoundedSequence(u32),
}

/// A field's full type.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct FieldType {
    /// The element type.
    pub base: BaseType,
    /// Single, array or sequence.
    pub arity: Arity,
}

/// A field of a message: serialized, in order.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Field {
    /// Its name.
    pub name: String,
    /// Its type, nested message names resolved to `pkg/Type`.
    pub ty: FieldType,
    /// Its default value as written in the text (not interpreted), if any.
    pub default: Option<String>,
    /// Its line in the schema text (1-based).
    pub line: usize,
}

/// A constant of a message: part of the definition, not of the serialized data.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Constant {
    /// Its name.
    pub name: String,
    /// Its type (a primitive or a string).
    pub ty: FieldType,
    /// Its value as written in the text.
    pub value: String,
    /// Its line in the schema text (1-based).
    pub line: usize,
}

/// One message type's definition.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct MsgDef {
    /// Its normalized name, `pkg/Type`.
    pub name: String,
    /// Its fields in serialization order.
    pub fields: Vec<Field>,
    /// Its constants.
    pub constants: Vec<Constant>,
}

/// The definitions in one schema text: the top-level type and every type it uses.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Definitions {
    root: String,
    defs: BTreeMap<String, MsgDef>,
}

/// `pkg/msg/Type` → `pkg/Type`; other names unchanged (surrounding spaces removed).
pub fn normalize_type_name(name: &str) -> String {
    let name = name.trim();
    let parts: Vec<&str> = name.split('/').collect();
    match parts.as_slice() {
        [pkg, "msg", ty] => format!("{pkg}/{ty}"),
        _ => name.to_string(),
    }
}

/// The definitions of `builtin_interfaces/Time` and `Duration`, used when the text has none.
fn builtin(name: &str) -> Option<MsgDef> {
    if name != "builtin_interfaces/Time" && name != "builtin_interfaces/Duration" {
        return None;
    }
    let field = |n: &str, p: Primitive| Field {
        name: n.to_string(),
        ty: FieldType { base: BaseType::Primitive(p), arity: Arity::Single },
        default: None,
        line: 0,
    };
    Some(MsgDef {
        name: name.to_string(),
        fields: vec![field("sec", Primitive::Int32), field("nanosec", Primitive::Uint32)],
        constants: Vec::new(),
    })
}

impl Definitions {
    /// Parses the schema text of a channel whose schema is named `type_name` (`pkg/msg/Type` or
    /// `pkg/Type`).
    ///
    /// # Errors
    /// [`Error::Ros2Schema`] naming the type and the line: a malformed line, a duplicate field,
    /// a nested type the text does not define, a recursive definition.
    pub fn parse(type_name: &str, text: &str) -> Result<Definitions> {
        let root = normalize_type_name(type_name);
        if root.is_empty() || !is_type_name(&root) {
            return Err(Error::Ros2Schema {
                type_name: type_name.to_string(),
                reason: "not a message type name (`pkg/msg/Type` or `pkg/Type`)".into(),
            });
        }
        let mut defs: BTreeMap<String, MsgDef> = BTreeMap::new();
        let mut current = Some(MsgDef { name: root.clone(), ..MsgDef::default() });
        let mut awaiting_header = false;
        for (idx, raw) in text.lines().enumerate() {
            let line_no = idx + 1;
            let trimmed = raw.trim();
            if trimmed.len() >= 3 && trimmed.bytes().all(|b| b == b'=') {
                if let Some(def) = current.take() {
                    insert(&mut defs, def, line_no)?;
                }
                awaiting_header = true;
                continue;
            }
            if awaiting_header {
                if trimmed.is_empty() {
                    continue;
                }
                awaiting_header = false;
                if let Some(name) = trimmed.strip_prefix("MSG:") {
                    let name = normalize_type_name(name);
                    if !is_type_name(&name) {
                        return Err(line_error(&root, line_no, trimmed, "not a message type name"));
                    }
                    current = Some(MsgDef { name, ..MsgDef::default() });
                } else if trimmed.starts_with("IDL:") {
                    current = None; // skipped up to the next separator
                } else {
                    return Err(line_error(
                        &root,
                        line_no,
                        trimmed,
                        "expected `MSG: pkg/Type` or `IDL: pkg/msg/Type` after a separator line",
                    ));
                }
                continue;
            }
            let Some(def) = current.as_mut() else { continue };
            let content = strip_comment(trimmed).trim();
            if content.is_empty() {
                continue;
            }
            parse_line(def, content, line_no)?;
        }
        if awaiting_header {
            return Err(Error::Ros2Schema {
                type_name: root,
                reason: "the text ends with a separator line and no `MSG:` section".into(),
            });
        }
        if let Some(def) = current.take() {
            insert(&mut defs, def, text.lines().count())?;
        }
        let mut out = Definitions { root, defs };
        out.resolve(text)?;
        Ok(out)
    }

    /// The top-level type's normalized name, `pkg/Type`.
    pub fn root_name(&self) -> &str {
        &self.root
    }

    /// The top-level type's definition.
    pub fn root(&self) -> &MsgDef {
        // `parse` always inserts the root; an empty definition stands in if that ever changed.
        static EMPTY: MsgDef = MsgDef { name: String::new(), fields: Vec::new(), constants: Vec::new() };
        self.defs.get(&self.root).unwrap_or(&EMPTY)
    }

    /// The definition of a type by name (`pkg/Type` or `pkg/msg/Type`), including the built-in
    /// `builtin_interfaces/Time` and `Duration` when the text did not define them.
    pub fn get(&self, name: &str) -> Option<&MsgDef> {
        self.defs.get(name).or_else(|| self.defs.get(&normalize_type_name(name)))
    }

    /// Every definition, by name, in name order.
    pub fn iter(&self) -> impl Iterator<Item = &MsgDef> {
        self.defs.values()
    }

    /// Adds the built-ins the text uses but does not define, then checks that every nested type
    /// is defined and that no type contains itself.
    fn resolve(&mut self, text: &str) -> Result<()> {
        let mut missing = Vec::new();
        for def in self.defs.values() {
            for f in &def.fields {
                if let BaseType::Message(name) = &f.ty.base {
                    if !self.defs.contains_key(name) {
                        match builtin(name) {
                            Some(b) => missing.push(b),
                            None => {
                                let line = text.lines().nth(f.line.saturating_sub(1)).unwrap_or("").trim();
                                return Err(line_error(
                                    &def.name,
                                    f.line,
                                    line,
                                    &format!("unknown type `{name}`: the schema text does not define it"),
                                ));
                            }
                        }
                    }
                }
            }
        }
        for b in missing {
            self.defs.entry(b.name.clone()).or_insert(b);
        }
        // Cycle check: depth-first from every type; `state` 1 = on the path, 2 = done.
        let mut state: BTreeMap<&str, u8> = BTreeMap::new();
        for name in self.defs.keys() {
            self.visit(name, &mut state, &mut Vec::new())?;
        }
        Ok(())
    }

    fn visit<'a>(
        &'a self,
        name: &'a str,
        state: &mut BTreeMap<&'a str, u8>,
        path: &mut Vec<&'a str>,
    ) -> Result<()> {
        if path.len() > MAX_DEPTH {
            return Err(Error::Ros2Schema {
                type_name: name.to_string(),
                reason: format!("messages nested more than {MAX_DEPTH} deep: {} …", path.join(" → ")),
            });
        }
        match state.get(name) {
            Some(2) => return Ok(()),
            Some(_) => {
                path.push(name);
                return Err(Error::Ros2Schema {
                    type_name: name.to_string(),
                    reason: format!("recursive definition: {}", path.join(" → ")),
                });
            }
            None => {}
        }
        state.insert(name, 1);
        path.push(name);
        if let Some(def) = self.defs.get(name) {
            for f in &def.fields {
                if let BaseType::Message(sub) = &f.ty.base {
                    self.visit(sub, state, path)?;
                }
            }
        }
        path.pop();
        state.insert(name, 2);
        Ok(())
    }
}

fn line_error(type_name: &str, line: usize, text: &str, reason: &str) -> Error {
    Error::Ros2Schema { type_name: type_name.to_string(), reason: format!("line {line} `{text}`: {reason}") }
}

/// Adds a parsed section, whose names must be unique; a second section of the same name must
/// be identical (or the first one empty, as when a writer repeats the top-level type as a `MSG:`
/// section).
fn insert(defs: &mut BTreeMap<String, MsgDef>, def: MsgDef, line: usize) -> Result<()> {
    let mut seen: BTreeSet<&str> = BTreeSet::new();
    let names =
        def.fields.iter().map(|f| (&f.name, f.line)).chain(def.constants.iter().map(|c| (&c.name, c.line)));
    for (name, at) in names {
        if !seen.insert(name.as_str()) {
            return Err(Error::Ros2Schema {
                type_name: def.name.clone(),
                reason: format!("line {at}: `{name}` defined twice"),
            });
        }
    }
    match defs.get(&def.name) {
        Some(old) if old.fields.is_empty() && old.constants.is_empty() => {}
        Some(old) => {
            let same = old.fields.len() == def.fields.len()
                && old.fields.iter().zip(&def.fields).all(|(a, b)| a.name == b.name && a.ty == b.ty);
            if !same {
                return Err(Error::Ros2Schema {
                    type_name: def.name.clone(),
                    reason: format!("defined twice, differently (the second ends at line {line})"),
                });
            }
            return Ok(());
        }
        None => {}
    }
    defs.insert(def.name.clone(), def);
    Ok(())
}

/// The line up to a `#` that is not inside quotes.
fn strip_comment(line: &str) -> &str {
    let mut quote: Option<u8> = None;
    let mut escaped = false;
    for (i, b) in line.bytes().enumerate() {
        match quote {
            Some(q) => {
                if escaped {
                    escaped = false;
                } else if b == b'\\' {
                    escaped = true;
                } else if b == q {
                    quote = None;
                }
            }
            None => match b {
                b'#' => return line.get(..i).unwrap_or(line),
                b'"' | b'\'' => quote = Some(b),
                _ => {}
            },
        }
    }
    line
}

fn is_ident(s: &str) -> bool {
    let mut bytes = s.bytes();
    matches!(bytes.next(), Some(b) if b.is_ascii_alphabetic())
        && bytes.all(|b| b.is_ascii_alphanumeric() || b == b'_')
}

/// `Type`, `pkg/Type` or `pkg/sub/Type`, each part an identifier.
fn is_type_name(s: &str) -> bool {
    let parts: Vec<&str> = s.split('/').collect();
    parts.len() <= 3 && parts.iter().all(|p| is_ident(p))
}

/// Parses one field or constant line (comment removed, trimmed, not empty) into `def`.
fn parse_line(def: &mut MsgDef, content: &str, line: usize) -> Result<()> {
    let bad = |reason: &str| line_error(&def.name, line, content, reason);
    let (type_tok, rest) = match content.find(char::is_whitespace) {
        Some(i) => (content.get(..i).unwrap_or(""), content.get(i..).unwrap_or("").trim_start()),
        None => return Err(bad("expected `TYPE NAME`")),
    };
    let name_len = rest.bytes().take_while(|b| b.is_ascii_alphanumeric() || *b == b'_').count();
    let name = rest.get(..name_len).unwrap_or("");
    let after = rest.get(name_len..).unwrap_or("");
    if !is_ident(name) {
        return Err(bad("expected a field or constant name after the type"));
    }
    let ty = parse_type(type_tok, &def.name).map_err(|r| bad(&r))?;
    let after_trim = after.trim_start();
    if let Some(value) = after_trim.strip_prefix('=') {
        let scalar =
            matches!(ty.base, BaseType::Primitive(_) | BaseType::String { .. } | BaseType::WString { .. });
        if !scalar || ty.arity != Arity::Single {
            return Err(bad("a constant must be a single primitive or string"));
        }
        let value = value.trim();
        if value.is_empty() && !matches!(ty.base, BaseType::String { .. } | BaseType::WString { .. }) {
            return Err(bad("a constant needs a value"));
        }
        def.constants.push(Constant { name: name.to_string(), ty, value: value.to_string(), line });
        return Ok(());
    }
    if !after.is_empty() && !after.starts_with(char::is_whitespace) {
        return Err(bad(&format!(
            "bad field name `{name}{}`",
            after.split_whitespace().next().unwrap_or("")
        )));
    }
    let default = (!after_trim.is_empty()).then(|| after_trim.to_string());
    def.fields.push(Field { name: name.to_string(), ty, default, line });
    Ok(())
}

/// Parses a type token such as `float64`, `string<=10`, `Vector3[3]`, `int32[<=5]`; nested
/// names are resolved against the package of `owner` (`pkg/Type`).
fn parse_type(tok: &str, owner: &str) -> std::result::Result<FieldType, String> {
    let (base_tok, arity) = match tok.find('[') {
        Some(i) => {
            let inner = tok
                .get(i + 1..)
                .and_then(|s| s.strip_suffix(']'))
                .ok_or_else(|| format!("bad array type `{tok}`"))?;
            let arity = if inner.is_empty() {
                Arity::Sequence
            } else if let Some(n) = inner.strip_prefix("<=") {
                Arity::BoundedSequence(parse_bound(n, tok)?)
            } else {
                Arity::Array(parse_bound(inner, tok)?)
            };
            (tok.get(..i).unwrap_or(""), arity)
        }
        None => (tok, Arity::Single),
    };
    let base = if let Some(p) = Primitive::from_name(base_tok) {
        BaseType::Primitive(p)
    } else if base_tok == "string" {
        BaseType::String { bound: None }
    } else if base_tok == "wstring" {
        BaseType::WString { bound: None }
    } else if let Some(n) = base_tok.strip_prefix("string<=") {
        BaseType::String { bound: Some(parse_bound(n, tok)?) }
    } else if let Some(n) = base_tok.strip_prefix("wstring<=") {
        BaseType::WString { bound: Some(parse_bound(n, tok)?) }
    } else if is_type_name(base_tok) {
        BaseType::Message(resolve_name(base_tok, owner))
    } else {
        return Err(format!("unknown type `{base_tok}`"));
    };
    Ok(FieldType { base, arity })
}

/// A positive integer bound or array size.
fn parse_bound(s: &str, tok: &str) -> std::result::Result<u32, String> {
    match s.parse::<u32>() {
        Ok(n) if n > 0 => Ok(n),
        _ => Err(format!("bad size `{s}` in `{tok}` (expected an integer from 1 to {})", u32::MAX)),
    }
}

/// The full name of a nested type written `name` inside type `owner`.
fn resolve_name(name: &str, owner: &str) -> String {
    if name.contains('/') {
        return normalize_type_name(name);
    }
    if name == "Header" {
        return "std_msgs/Header".to_string();
    }
    match owner.split_once('/') {
        Some((pkg, _)) => format!("{pkg}/{name}"),
        None => name.to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn err(name: &str, text: &str) -> String {
        Definitions::parse(name, text).unwrap_err().to_string()
    }

    fn single(p: Primitive) -> FieldType {
        FieldType { base: BaseType::Primitive(p), arity: Arity::Single }
    }

    #[test]
    fn names_normalize() {
        assert_eq!(normalize_type_name("geometry_msgs/msg/WrenchStamped"), "geometry_msgs/WrenchStamped");
        assert_eq!(normalize_type_name(" geometry_msgs/Wrench "), "geometry_msgs/Wrench");
        assert_eq!(normalize_type_name("pkg/action/Fib_Goal"), "pkg/action/Fib_Goal");
        assert_eq!(resolve_name("Vector3", "geometry_msgs/Wrench"), "geometry_msgs/Vector3");
        assert_eq!(resolve_name("Header", "geometry_msgs/Wrench"), "std_msgs/Header");
        assert_eq!(resolve_name("std_msgs/msg/Header", "a/B"), "std_msgs/Header");
    }

    #[test]
    fn comments_defaults_constants_and_blank_lines() {
        let text = "# leading comment\n\
                    \n\
                    uint8 MODE_A=1   # a constant\n\
                    string NAME=\"x # not a comment\"\n\
                    int32 NEG = -3\n\
                    float64 x 0.0\n\
                    string s \"a b\" # comment\n\
                    int32[] v [1, 2, 3]\n\
                    \tfloat64  y\r\n\
                    string<=8 short\n\
                    uint8[<=4] few\n\
                    float64[36] covariance\n\
                    bool flag true\n";
        let d = Definitions::parse("pkg/msg/Thing", text).unwrap();
        let t = d.root();
        assert_eq!(t.name, "pkg/Thing");
        let names: Vec<&str> = t.fields.iter().map(|f| f.name.as_str()).collect();
        assert_eq!(names, ["x", "s", "v", "y", "short", "few", "covariance", "flag"]);
        assert_eq!(t.fields[0].default.as_deref(), Some("0.0"));
        assert_eq!(t.fields[1].default.as_deref(), Some("\"a b\""));
        assert_eq!(t.fields[2].default.as_deref(), Some("[1, 2, 3]"));
        assert_eq!(t.fields[2].ty.arity, Arity::Sequence);
        assert_eq!(t.fields[3].ty, single(Primitive::Float64));
        assert_eq!(t.fields[3].default, None);
        assert_eq!(t.fields[4].ty.base, BaseType::String { bound: Some(8) });
        assert_eq!(t.fields[5].ty.arity, Arity::BoundedSequence(4));
        assert_eq!(t.fields[6].ty.arity, Arity::Array(36));
        assert_eq!(t.fields[0].line, 6);
        let consts: Vec<(&str, &str)> =
            t.constants.iter().map(|c| (c.name.as_str(), c.value.as_str())).collect();
        assert_eq!(consts, [("MODE_A", "1"), ("NAME", "\"x # not a comment\""), ("NEG", "-3")]);
    }

    #[test]
    fn sections_packages_and_builtins() {
        let text = "std_msgs/Header header\nWrench wrench\n\
                    ================================================================================\n\
                    MSG: std_msgs/msg/Header\nbuiltin_interfaces/Time stamp\nstring frame_id\n\
                    ================================================================================\n\
                    IDL: geometry_msgs/msg/Unused\nmodule geometry_msgs { struct Unused { double x; }; };\n\
                    ================================================================================\n\
                    MSG: geometry_msgs/Wrench\nVector3 force\nVector3 torque\n\
                    ================================================================================\n\
                    MSG: geometry_msgs/Vector3\nfloat64 x\nfloat64 y\nfloat64 z\n";
        let d = Definitions::parse("geometry_msgs/msg/WrenchStamped", text).unwrap();
        assert_eq!(d.root_name(), "geometry_msgs/WrenchStamped");
        let w = d.get("geometry_msgs/msg/Wrench").unwrap();
        assert_eq!(w.fields[0].ty.base, BaseType::Message("geometry_msgs/Vector3".into()));
        let time = d.get("builtin_interfaces/Time").unwrap();
        assert_eq!(time.fields[0].ty, single(Primitive::Int32));
        assert_eq!(time.fields[1].ty, single(Primitive::Uint32));
        assert!(d.get("geometry_msgs/Unused").is_none());
        let names: Vec<&str> = d.iter().map(|m| m.name.as_str()).collect();
        assert_eq!(
            names,
            [
                "builtin_interfaces/Time",
                "geometry_msgs/Vector3",
                "geometry_msgs/Wrench",
                "geometry_msgs/WrenchStamped",
                "std_msgs/Header"
            ]
        );
    }

    #[test]
    fn unqualified_header_means_std_msgs() {
        let text =
            "Header header\n=====\nMSG: std_msgs/Header\nbuiltin_interfaces/Time stamp\nstring frame_id\n";
        let d = Definitions::parse("my_pkg/Stamped", text).unwrap();
        assert_eq!(d.root().fields[0].ty.base, BaseType::Message("std_msgs/Header".into()));
    }

    #[test]
    fn the_real_bag_schemas_parse() {
        let bytes =
            std::fs::read(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/fixtures/ros2/stool.mcap")).unwrap();
        let summary = mcap::Summary::read(&bytes).unwrap().unwrap();
        let mut seen = 0;
        for schema in summary.schemas.values() {
            assert_eq!(schema.encoding, "ros2msg");
            let text = std::str::from_utf8(&schema.data).unwrap();
            let d = Definitions::parse(&schema.name, text).unwrap();
            let fields: Vec<&str> = d.root().fields.iter().map(|f| f.name.as_str()).collect();
            match d.root_name() {
                "geometry_msgs/WrenchStamped" => assert_eq!(fields, ["header", "wrench"]),
                "geometry_msgs/PoseStamped" => assert_eq!(fields, ["header", "pose"]),
                other => panic!("unexpected schema {other}"),
            }
            assert_eq!(d.get("std_msgs/Header").unwrap().fields.len(), 2);
            seen += 1;
        }
        assert_eq!(seen, 2);
    }

    #[test]
    fn errors_name_the_type_and_the_line() {
        let e = err("pkg/msg/A", "float64 x\nfloat46 y\n");
        assert!(e.contains("pkg/A") && e.contains("line 2") && e.contains("float46"), "{e}");
        let e = err("pkg/A", "float64 x\nWrenchx w\n");
        assert!(e.contains("line 2") && e.contains("unknown type `pkg/Wrenchx`"), "{e}");
        let e = err("pkg/A", "float64\n");
        assert!(e.contains("line 1") && e.contains("expected `TYPE NAME`"), "{e}");
        let e = err("pkg/A", "float64 x-y\n");
        assert!(e.contains("bad field name"), "{e}");
        let e = err("pkg/A", "float64[0] x\n");
        assert!(e.contains("bad size `0`"), "{e}");
        let e = err("pkg/A", "float64[abc] x\n");
        assert!(e.contains("bad size `abc`"), "{e}");
        let e = err("pkg/A", "float64[3 x\n");
        assert!(e.contains("bad array type") || e.contains("expected"), "{e}");
        let e = err("pkg/A", "float64 x\nfloat64 x\n");
        assert!(e.contains("line 2: `x` defined twice"), "{e}");
        let e = err("pkg/A", "float64 x\nuint8 X=1\nint8 X=2\n");
        assert!(e.contains("line 3: `X` defined twice"), "{e}");
        let mut deep = String::from("T0 t\n");
        for k in 0..40 {
            deep += &format!("===\nMSG: pkg/T{k}\nT{} t\n", k + 1);
        }
        deep += "===\nMSG: pkg/T40\nfloat64 x\n";
        let e = err("pkg/A", &deep);
        assert!(e.contains("nested more than 32 deep"), "{e}");
        let e = err("pkg/A", "float64[] X=1\n");
        assert!(e.contains("constant"), "{e}");
        let e = err("pkg/A", "float64 x\n=====\nfloat64 y\n");
        assert!(e.contains("line 3") && e.contains("MSG:"), "{e}");
        let e = err("pkg/A", "float64 x\n=====\n");
        assert!(e.contains("ends with a separator"), "{e}");
        let e = err("not a name", "float64 x\n");
        assert!(e.contains("not a message type name"), "{e}");
        let e = err("pkg/A", "B b\n===\nMSG: pkg/B\nA a\n");
        assert!(e.contains("recursive definition"), "{e}");
        let e = err("pkg/A", "B b\n===\nMSG: pkg/B\nfloat64 x\n===\nMSG: pkg/B\nint32 x\n");
        assert!(e.contains("defined twice, differently"), "{e}");
    }

    #[test]
    fn empty_message_and_identical_duplicates_are_fine() {
        let d = Definitions::parse("std_msgs/msg/Empty", "# nothing\n").unwrap();
        assert!(d.root().fields.is_empty());
        let d = Definitions::parse("pkg/A", "B b\n===\nMSG: pkg/B\nfloat64 x\n===\nMSG: pkg/B\nfloat64 x\n")
            .unwrap();
        assert_eq!(d.get("pkg/B").unwrap().fields.len(), 1);
    }
}
