//! CDR (XCDR1) decoding of ROS 2 messages, driven by a [`Plan`] compiled once per channel from
//! the message [`Definitions`].
//!
//! A message is a 4-byte encapsulation header (`00 00` big-endian CDR, `00 01` little-endian
//! CDR; two option bytes, ignored) then the data. In the data, each primitive is aligned to its
//! size (at most 8) relative to the start of the data; a string is a `uint32` length including
//! the terminating NUL then the bytes (a length of 0 is read as the empty string); a sequence is
//! a `uint32` count then the elements, which are aligned only when there is at least one (as
//! Fast-CDR and rosbags do); a fixed array is its elements with no count; a nested message is
//! its fields in order (an empty message is the one `uint8` ROS 2 puts in it). Bytes after the
//! last field are ignored. Bounds of bounded strings and sequences are not enforced.
//!
//! The plan is a flat list of operations with the nested messages inlined, so that decoding a
//! message is one pass over it with no allocation. The caller names, when compiling, the leaves
//! it wants (`wrench.force.x`, `header.frame_id`): each gets a slot, and decoding hands its value
//! to a [`Sink`]: numbers as `f64`, strings as bytes borrowed from the message. Leaves inside a
//! sequence or array of messages (`transforms.child_frame_id`) come once per element, between
//! [`Sink::begin`] and [`Sink::end`] of that repeated field's group.
//!
//! Every read is bounds-checked; a count is checked against the bytes that remain (times the
//! smallest size of an element) before it is used, so a hostile count cannot make the decoder
//! loop or allocate: decoding is linear in the message size. Errors are [`Error::Cdr`] naming
//! the field, its byte offset in the message and the sizes involved.

pub use super::msg::MAX_DEPTH;
use super::msg::{Arity, BaseType, Definitions, Field, MsgDef, Primitive};
use crate::error::{Error, Result};

/// The most operations a plan may have (nested messages are inlined; this bounds a schema that
/// multiplies its fields through nesting).
pub const MAX_OPS: usize = 1 << 16;

/// Receives the wanted leaves of a message as it is decoded.
pub trait Sink<'m> {
    /// A numeric leaf: every primitive as `f64` (`bool` as 0 or 1; 64-bit integers beyond 2^53
    /// rounded).
    fn num(&mut self, slot: usize, value: f64);
    /// A string leaf: its bytes without the terminating NUL, borrowed from the message.
    fn str(&mut self, slot: usize, value: &'m [u8]);
    /// The start of one element of a repeated field whose elements hold wanted leaves.
    fn begin(&mut self, _group: usize) {}
    /// The end of that element.
    fn end(&mut self, _group: usize) {}
}

/// How many elements an array or sequence has.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Count {
    /// A fixed array.
    Fixed(u32),
    /// A sequence: read the `uint32` count from the data.
    Read,
}

/// One step of a plan. `path` indexes the plan's field paths, for errors.
#[derive(Clone, Copy, Debug)]
enum Op {
    /// A single primitive, handed to the sink when it has a slot.
    Prim { prim: Primitive, slot: Option<u32>, path: u32 },
    /// An array or sequence of primitives, skipped.
    Prims { prim: Primitive, count: Count, path: u32 },
    /// A single string, handed to the sink when it has a slot.
    Str { slot: Option<u32>, path: u32 },
    /// An array or sequence of strings, skipped.
    Strs { count: Count, path: u32 },
    /// An array or sequence of messages: the next `body` ops, once per element; `min_size` is an
    /// element's smallest encoding \[bytes, ≥ 1\].
    Repeat { count: Count, body: u32, min_size: u64, group: Option<u32>, path: u32 },
}

/// A message definition compiled for decoding, with the leaves a caller wants.
#[derive(Clone, Debug)]
pub struct Plan {
    type_name: String,
    ops: Vec<Op>,
    paths: Vec<String>,
    num_groups: Vec<Option<usize>>,
    str_groups: Vec<Option<usize>>,
    groups: usize,
}

struct Compiler<'d> {
    defs: &'d Definitions,
    nums: &'d [&'d str],
    strs: &'d [&'d str],
    ops: Vec<Op>,
    paths: Vec<String>,
    num_groups: Vec<Option<usize>>,
    str_groups: Vec<Option<usize>>,
    num_found: Vec<bool>,
    str_found: Vec<bool>,
    /// Slots in the order they were found: (numeric?, slot).
    assigned: Vec<(bool, usize)>,
    groups: usize,
}

impl Plan {
    /// Compiles the top-level type of `defs`. `nums` and `strs` are the dotted paths of the
    /// numeric and string leaves to hand to the sink (`header.stamp.sec`; through a repeated
    /// field by its name alone: `transforms.header.frame_id`); their slots are their indices.
    ///
    /// # Errors
    /// [`Error::Ros2Schema`]: a wanted path that is not a single numeric (resp. string) field, a
    /// `wstring` field (its CDR layout depends on the ROS middleware), a definition nested
    /// deeper than [`MAX_DEPTH`] or larger than [`MAX_OPS`] operations.
    pub fn compile(defs: &Definitions, nums: &[&str], strs: &[&str]) -> Result<Plan> {
        let mut c = Compiler {
            defs,
            nums,
            strs,
            ops: Vec::new(),
            paths: Vec::new(),
            num_groups: vec![None; nums.len()],
            str_groups: vec![None; strs.len()],
            num_found: vec![false; nums.len()],
            str_found: vec![false; strs.len()],
            assigned: Vec::new(),
            groups: 0,
        };
        c.message(defs.root(), "", "", 0)?;
        let fields = || defs.root().fields.iter().map(|f| f.name.as_str()).collect::<Vec<_>>().join(", ");
        for (want, kind, found) in nums
            .iter()
            .zip(&c.num_found)
            .map(|(w, f)| (w, "numeric", f))
            .chain(strs.iter().zip(&c.str_found).map(|(w, f)| (w, "string", f)))
        {
            if !found {
                return Err(Error::Ros2Schema {
                    type_name: defs.root_name().to_string(),
                    reason: format!("no {kind} field `{want}` (its fields: {})", fields()),
                });
            }
        }
        Ok(Plan {
            type_name: defs.root_name().to_string(),
            ops: c.ops,
            paths: c.paths,
            num_groups: c.num_groups,
            str_groups: c.str_groups,
            groups: c.groups,
        })
    }

    /// The decoded type's name, `pkg/Type`.
    pub fn type_name(&self) -> &str {
        &self.type_name
    }

    /// The number of operations (a measure of the flattened definition's size).
    pub fn len(&self) -> usize {
        self.ops.len()
    }

    /// Whether the plan has no operations (never: an empty message still has one byte).
    pub fn is_empty(&self) -> bool {
        self.ops.is_empty()
    }

    /// The group (innermost repeated field) of numeric slot `slot`, `None` when it is not inside
    /// a sequence or array of messages.
    pub fn num_group(&self, slot: usize) -> Option<usize> {
        self.num_groups.get(slot).copied().flatten()
    }

    /// The group of string slot `slot`, as [`Plan::num_group`].
    pub fn str_group(&self, slot: usize) -> Option<usize> {
        self.str_groups.get(slot).copied().flatten()
    }

    /// How many repeated fields hold wanted leaves (groups are numbered from 0, inner before
    /// outer).
    pub fn groups(&self) -> usize {
        self.groups
    }

    /// Whether the plan is the one of the standard `tf2_msgs/msg/TFMessage` (rosbag2's and every
    /// ROS 2 distribution's definition) compiled for the TF leaves in their order: a sequence of
    /// elements of `int32` sec, `uint32` nanosec, the parent and child frame strings, then seven
    /// `float64` (translation, rotation), every one wanted, in slot order. Its messages can then
    /// be read without walking the plan ([`super::types::TfDecoder`]).
    pub(crate) fn is_standard_tf(&self) -> bool {
        use Primitive::{Float64, Int32, Uint32};
        let [Op::Repeat { count: Count::Read, body: 11, min_size: 72, group: Some(0), .. }, Op::Prim { prim: Int32, slot: Some(0), .. }, Op::Prim { prim: Uint32, slot: Some(1), .. }, Op::Str { slot: Some(0), .. }, Op::Str { slot: Some(1), .. }, rest @ ..] =
            self.ops.as_slice()
        else {
            return false;
        };
        rest.len() == 7
            && rest
                .iter()
                .zip(2u32..)
                .all(|(op, k)| matches!(op, Op::Prim { prim: Float64, slot: Some(s), .. } if *s == k))
    }

    /// Decodes one message (with its encapsulation header), handing the wanted leaves to `sink`
    /// in the order they are serialized.
    ///
    /// # Errors
    /// [`Error::Cdr`]: a header other than plain CDR, a truncated message, a length or count
    /// that runs past its end, a string without its NUL. The sink may have received part of the
    /// message.
    pub fn decode<'m, S: Sink<'m>>(&self, msg: &'m [u8], sink: &mut S) -> Result<()> {
        let (big, data) = match msg {
            [0, kind @ (0 | 1), _, _, data @ ..] => (*kind == 0, data),
            _ => return Err(self.header_error(msg)),
        };
        let mut cur = Cur { buf: data, pos: 0 };
        let r = if big {
            run::<Be, S>(&self.ops, &mut cur, sink)
        } else {
            run::<Le, S>(&self.ops, &mut cur, sink)
        };
        r.map_err(|f| self.error(f, msg.len()))
    }

    #[cold]
    fn header_error(&self, msg: &[u8]) -> Error {
        let reason = match msg {
            [a, b, _, _, ..] => {
                let what = match (a, b) {
                    (0, 2 | 3) => "parameter-list CDR (PL_CDR), which ROS 2 messages do not use",
                    (0, 6..=11) => "XCDR2 (CDR2, D_CDR2 or PL_CDR2), which is not supported",
                    _ => "not a known CDR encapsulation",
                };
                format!("encapsulation header {a:02x} {b:02x}: {what} (expected 00 00 or 00 01, plain CDR)")
            }
            _ => format!("{} bytes: shorter than the 4-byte encapsulation header", msg.len()),
        };
        Error::Cdr { type_name: self.type_name.clone(), reason }
    }

    #[cold]
    fn error(&self, f: Fail, len: usize) -> Error {
        let path = |p: u32| self.paths.get(p as usize).map(String::as_str).unwrap_or("?");
        // Offsets in the message count its 4-byte header.
        let reason = match f {
            Fail::Truncated { at, need, path: p } => format!(
                "truncated: field `{}` needs {need} bytes at byte {}, the message has {len} bytes",
                path(p),
                at + 4
            ),
            Fail::Length { at, length, path: p } => format!(
                "string `{}` of length {length} at byte {} runs past the end of the {len}-byte message",
                path(p),
                at + 4
            ),
            Fail::Count { at, count, min_size, left, path: p } => format!(
                "field `{}` at byte {}: {count} elements of at least {min_size} bytes cannot fit in \
                 the {left} bytes left of the {len}-byte message",
                path(p),
                at + 4,
            ),
            Fail::Nul { at, path: p } => {
                format!("string `{}` ending at byte {} has no terminating NUL", path(p), at + 4)
            }
            Fail::Internal => "inconsistent decoding plan".to_string(),
        };
        Error::Cdr { type_name: self.type_name.clone(), reason }
    }
}

impl Compiler<'_> {
    fn schema_error(&self, reason: String) -> Error {
        Error::Ros2Schema { type_name: self.defs.root_name().to_string(), reason }
    }

    fn path(&mut self, shown: &str) -> Result<u32> {
        if self.paths.len() >= MAX_OPS {
            return Err(
                self.schema_error(format!("more than {MAX_OPS} fields once nested messages are expanded"))
            );
        }
        self.paths.push(shown.to_string());
        Ok((self.paths.len() - 1) as u32)
    }

    /// Emits the fields of `def`; returns its smallest encoding \[bytes\].
    fn message(&mut self, def: &MsgDef, key: &str, shown: &str, depth: usize) -> Result<u64> {
        if depth > MAX_DEPTH {
            return Err(self.schema_error(format!("messages nested more than {MAX_DEPTH} deep at `{shown}`")));
        }
        if def.fields.is_empty() {
            // rosidl gives an empty message one `uint8 structure_needs_at_least_one_member`.
            let path = self.path(&join(shown, "structure_needs_at_least_one_member"))?;
            self.ops.push(Op::Prim { prim: Primitive::Uint8, slot: None, path });
            return Ok(1);
        }
        let mut min = 0u64;
        for f in &def.fields {
            let size = self.field(def, f, &join(key, &f.name), &join(shown, &f.name), depth)?;
            min = min.saturating_add(size);
        }
        Ok(min)
    }

    /// Emits one field; returns its smallest encoding \[bytes\].
    fn field(&mut self, owner: &MsgDef, f: &Field, key: &str, shown: &str, depth: usize) -> Result<u64> {
        let num = self.nums.iter().position(|w| *w == key);
        let string = self.strs.iter().position(|w| *w == key);
        let wanted = num.is_some() || string.is_some();
        let ty_name = type_label(f);
        let count = match f.ty.arity {
            Arity::Single => None,
            Arity::Array(n) => Some(Count::Fixed(n)),
            Arity::Sequence | Arity::BoundedSequence(_) => Some(Count::Read),
        };
        let mismatch = |this: &Self, what: &str| {
            this.schema_error(format!("`{key}` (line {} of {}) is {ty_name}, not {what}", f.line, owner.name))
        };
        match (&f.ty.base, count) {
            (BaseType::Primitive(prim), None) => {
                if string.is_some() {
                    return Err(mismatch(self, "a string"));
                }
                let path = self.path(shown)?;
                let slot = num.map(|s| self.assign(true, s));
                self.ops.push(Op::Prim { prim: *prim, slot, path });
                Ok(prim.size() as u64)
            }
            (BaseType::String { .. }, None) => {
                if num.is_some() {
                    return Err(mismatch(self, "a number"));
                }
                let path = self.path(shown)?;
                let slot = string.map(|s| self.assign(false, s));
                self.ops.push(Op::Str { slot, path });
                Ok(4)
            }
            (BaseType::WString { .. }, _) => Err(self.schema_error(format!(
                "`{key}` (line {} of {}) is a wstring, which is not supported: its CDR layout \
                 depends on the ROS middleware",
                f.line, owner.name
            ))),
            (BaseType::Primitive(_) | BaseType::String { .. }, Some(count)) => {
                if wanted {
                    return Err(mismatch(self, "a single field"));
                }
                let path = self.path(shown)?;
                let (op, elem) = match f.ty.base {
                    BaseType::Primitive(prim) => (Op::Prims { prim, count, path }, prim.size() as u64),
                    _ => (Op::Strs { count, path }, 4),
                };
                self.ops.push(op);
                Ok(match count {
                    Count::Fixed(n) => elem.saturating_mul(u64::from(n)),
                    Count::Read => 4,
                })
            }
            (BaseType::Message(name), count) => {
                if wanted {
                    return Err(mismatch(self, "a single numeric or string field"));
                }
                let Some(sub) = self.defs.get(name) else {
                    return Err(self.schema_error(format!("unknown type `{name}` of `{key}`")));
                };
                let Some(count) = count else {
                    return self.message(sub, key, shown, depth + 1);
                };
                let path = self.path(shown)?;
                let at = self.ops.len();
                self.ops.push(Op::Repeat { count, body: 0, min_size: 1, group: None, path });
                let before = self.assigned.len();
                let elem = self.message(sub, key, &format!("{shown}[]"), depth + 1)?.max(1);
                let body = (self.ops.len() - at - 1) as u32;
                let group = if self.assigned.len() > before {
                    let g = self.groups;
                    self.groups += 1;
                    for &(is_num, slot) in self.assigned.get(before..).unwrap_or(&[]) {
                        let groups = if is_num { &mut self.num_groups } else { &mut self.str_groups };
                        if let Some(x @ None) = groups.get_mut(slot) {
                            *x = Some(g);
                        }
                    }
                    Some(g as u32)
                } else {
                    None
                };
                if let Some(op) = self.ops.get_mut(at) {
                    *op = Op::Repeat { count, body, min_size: elem, group, path };
                }
                Ok(match count {
                    Count::Fixed(n) => elem.saturating_mul(u64::from(n)),
                    Count::Read => 4,
                })
            }
        }
    }

    fn assign(&mut self, is_num: bool, slot: usize) -> u32 {
        let found = if is_num { &mut self.num_found } else { &mut self.str_found };
        if let Some(x) = found.get_mut(slot) {
            *x = true;
        }
        self.assigned.push((is_num, slot));
        slot as u32
    }
}

fn join(prefix: &str, name: &str) -> String {
    if prefix.is_empty() {
        name.to_string()
    } else {
        format!("{prefix}.{name}")
    }
}

/// A field's type as text, for errors: `a float64`, `a string`, `an array of float64`.
fn type_label(f: &Field) -> String {
    let base = match &f.ty.base {
        BaseType::Primitive(p) => p.name().to_string(),
        BaseType::String { .. } => "string".to_string(),
        BaseType::WString { .. } => "wstring".to_string(),
        BaseType::Message(m) => format!("message {m}"),
    };
    match f.ty.arity {
        Arity::Single => format!("a {base}"),
        Arity::Array(n) => format!("an array of {n} {base}"),
        Arity::Sequence | Arity::BoundedSequence(_) => format!("a sequence of {base}"),
    }
}

/// What went wrong while decoding; `at` is the offset in the data (after the header).
#[derive(Clone, Copy, Debug)]
enum Fail {
    Truncated { at: usize, need: u64, path: u32 },
    Length { at: usize, length: u32, path: u32 },
    Count { at: usize, count: u32, min_size: u64, left: usize, path: u32 },
    Nul { at: usize, path: u32 },
    Internal,
}

/// Byte order of the data.
trait Order {
    fn u16(b: [u8; 2]) -> u16;
    fn u32(b: [u8; 4]) -> u32;
    fn u64(b: [u8; 8]) -> u64;
}

struct Le;
struct Be;

impl Order for Le {
    #[inline(always)]
    fn u16(b: [u8; 2]) -> u16 {
        u16::from_le_bytes(b)
    }
    #[inline(always)]
    fn u32(b: [u8; 4]) -> u32 {
        u32::from_le_bytes(b)
    }
    #[inline(always)]
    fn u64(b: [u8; 8]) -> u64 {
        u64::from_le_bytes(b)
    }
}

impl Order for Be {
    #[inline(always)]
    fn u16(b: [u8; 2]) -> u16 {
        u16::from_be_bytes(b)
    }
    #[inline(always)]
    fn u32(b: [u8; 4]) -> u32 {
        u32::from_be_bytes(b)
    }
    #[inline(always)]
    fn u64(b: [u8; 8]) -> u64 {
        u64::from_be_bytes(b)
    }
}

/// A read position in the data after the encapsulation header.
struct Cur<'m> {
    buf: &'m [u8],
    pos: usize,
}

impl<'m> Cur<'m> {
    /// Pads to a multiple of `a` (a power of two ≤ 8). The position may pass the end; the next
    /// read then fails.
    #[inline(always)]
    fn align(&mut self, a: usize) {
        self.pos = (self.pos + (a - 1)) & !(a - 1);
    }

    #[inline(always)]
    fn remaining(&self) -> usize {
        self.buf.len().saturating_sub(self.pos)
    }

    #[inline(always)]
    fn bytes<const N: usize>(&mut self, path: u32) -> Result<[u8; N], Fail> {
        match self.buf.get(self.pos..).and_then(|rest| rest.first_chunk::<N>()) {
            Some(b) => {
                self.pos += N;
                Ok(*b)
            }
            None => Err(Fail::Truncated { at: self.pos, need: N as u64, path }),
        }
    }

    #[inline(always)]
    fn skip(&mut self, n: u64, path: u32) -> Result<(), Fail> {
        if n > self.remaining() as u64 {
            return Err(Fail::Truncated { at: self.pos, need: n, path });
        }
        self.pos += n as usize;
        Ok(())
    }

    #[inline(always)]
    fn u32<O: Order>(&mut self, path: u32) -> Result<u32, Fail> {
        self.align(4);
        Ok(O::u32(self.bytes(path)?))
    }

    #[inline(always)]
    fn prim<O: Order>(&mut self, prim: Primitive, path: u32) -> Result<f64, Fail> {
        Ok(match prim {
            Primitive::Bool => {
                let [b] = self.bytes(path)?;
                f64::from(u8::from(b != 0))
            }
            Primitive::Byte | Primitive::Char | Primitive::Uint8 => {
                let [b] = self.bytes(path)?;
                f64::from(b)
            }
            Primitive::Int8 => {
                let [b] = self.bytes(path)?;
                f64::from(b as i8)
            }
            Primitive::Int16 => {
                self.align(2);
                f64::from(O::u16(self.bytes(path)?) as i16)
            }
            Primitive::Uint16 => {
                self.align(2);
                f64::from(O::u16(self.bytes(path)?))
            }
            Primitive::Int32 => f64::from(self.u32::<O>(path)? as i32),
            Primitive::Uint32 => f64::from(self.u32::<O>(path)?),
            Primitive::Float32 => f64::from(f32::from_bits(self.u32::<O>(path)?)),
            Primitive::Int64 => {
                self.align(8);
                O::u64(self.bytes(path)?) as i64 as f64
            }
            Primitive::Uint64 => {
                self.align(8);
                O::u64(self.bytes(path)?) as f64
            }
            Primitive::Float64 => {
                self.align(8);
                f64::from_bits(O::u64(self.bytes(path)?))
            }
        })
    }

    /// A string's bytes without the NUL.
    #[inline(always)]
    fn string<O: Order>(&mut self, path: u32) -> Result<&'m [u8], Fail> {
        let length = self.u32::<O>(path)?;
        if length == 0 {
            return Ok(&[]);
        }
        let at = self.pos;
        let Some(bytes) = self.buf.get(at..).and_then(|rest| rest.get(..length as usize)) else {
            return Err(Fail::Length { at: at.saturating_sub(4), length, path });
        };
        self.pos += length as usize;
        match bytes.split_last() {
            Some((0, text)) => Ok(text),
            _ => Err(Fail::Nul { at: self.pos, path }),
        }
    }

    /// The element count of an array or sequence, checked to fit in what remains.
    #[inline(always)]
    fn count<O: Order>(&mut self, count: Count, min_size: u64, path: u32) -> Result<u32, Fail> {
        if count == Count::Read {
            self.align(4);
        }
        let at = self.pos;
        let n = match count {
            Count::Fixed(n) => n,
            Count::Read => self.u32::<O>(path)?,
        };
        let left = self.remaining();
        if u64::from(n).saturating_mul(min_size) > left as u64 {
            return Err(Fail::Count { at, count: n, min_size, left, path });
        }
        Ok(n)
    }
}

fn run<'m, O: Order, S: Sink<'m>>(ops: &[Op], cur: &mut Cur<'m>, sink: &mut S) -> Result<(), Fail> {
    let mut i = 0;
    while let Some(op) = ops.get(i) {
        i += 1;
        match *op {
            Op::Prim { prim, slot, path } => {
                let v = cur.prim::<O>(prim, path)?;
                if let Some(slot) = slot {
                    sink.num(slot as usize, v);
                }
            }
            Op::Str { slot, path } => {
                let s = cur.string::<O>(path)?;
                if let Some(slot) = slot {
                    sink.str(slot as usize, s);
                }
            }
            Op::Prims { prim, count, path } => {
                let size = prim.size() as u64;
                let n = cur.count::<O>(count, size, path)?;
                if n > 0 {
                    cur.align(prim.size());
                    cur.skip(u64::from(n) * size, path)?;
                }
            }
            Op::Strs { count, path } => {
                let n = cur.count::<O>(count, 4, path)?;
                for _ in 0..n {
                    cur.string::<O>(path)?;
                }
            }
            Op::Repeat { count, body, min_size, group, path } => {
                let n = cur.count::<O>(count, min_size, path)?;
                let end = i + body as usize;
                let body_ops = ops.get(i..end).ok_or(Fail::Internal)?;
                for _ in 0..n {
                    if let Some(g) = group {
                        sink.begin(g as usize);
                    }
                    run::<O, S>(body_ops, cur, sink)?;
                    if let Some(g) = group {
                        sink.end(g as usize);
                    }
                }
                i = end;
            }
        }
    }
    Ok(())
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// A CDR writer for tests: XCDR1, either byte order.
    pub(crate) struct W {
        pub buf: Vec<u8>,
        big: bool,
    }

    impl W {
        pub fn new(big: bool) -> W {
            W { buf: vec![0, u8::from(!big), 0, 0], big }
        }
        fn align(&mut self, a: usize) {
            while !(self.buf.len() - 4).is_multiple_of(a) {
                self.buf.push(0);
            }
        }
        fn put(&mut self, le: &[u8]) {
            self.align(le.len());
            if self.big {
                self.buf.extend(le.iter().rev());
            } else {
                self.buf.extend_from_slice(le);
            }
        }
        pub fn u8(&mut self, v: u8) -> &mut W {
            self.put(&[v]);
            self
        }
        pub fn i16(&mut self, v: i16) -> &mut W {
            self.put(&v.to_le_bytes());
            self
        }
        pub fn i32(&mut self, v: i32) -> &mut W {
            self.put(&v.to_le_bytes());
            self
        }
        pub fn u32(&mut self, v: u32) -> &mut W {
            self.put(&v.to_le_bytes());
            self
        }
        pub fn i64(&mut self, v: i64) -> &mut W {
            self.put(&v.to_le_bytes());
            self
        }
        pub fn f32(&mut self, v: f32) -> &mut W {
            self.put(&v.to_le_bytes());
            self
        }
        pub fn f64(&mut self, v: f64) -> &mut W {
            self.put(&v.to_le_bytes());
            self
        }
        pub fn str(&mut self, s: &str) -> &mut W {
            self.u32(s.len() as u32 + 1);
            self.buf.extend_from_slice(s.as_bytes());
            self.buf.push(0);
            self
        }
    }

    /// Records what the decoder hands over, as text lines.
    #[derive(Default)]
    struct Log(Vec<String>);
    impl<'m> Sink<'m> for Log {
        fn num(&mut self, slot: usize, value: f64) {
            self.0.push(format!("n{slot}={value}"));
        }
        fn str(&mut self, slot: usize, value: &'m [u8]) {
            self.0.push(format!("s{slot}={}", String::from_utf8_lossy(value)));
        }
        fn begin(&mut self, group: usize) {
            self.0.push(format!("<{group}"));
        }
        fn end(&mut self, group: usize) {
            self.0.push(format!(">{group}"));
        }
    }

    fn plan(text: &str, nums: &[&str], strs: &[&str]) -> Plan {
        Plan::compile(&Definitions::parse("t/T", text).unwrap(), nums, strs).unwrap()
    }

    fn decode(p: &Plan, bytes: &[u8]) -> Result<Vec<String>> {
        let mut log = Log::default();
        p.decode(bytes, &mut log)?;
        Ok(log.0)
    }

    const ALL: &str = "bool b\nbyte y\nchar c\nint8 i8\nuint8 u8\nint16 i16\nuint16 u16\nint32 i32\n\
                       uint32 u32\nint64 i64\nuint64 u64\nfloat32 f32\nfloat64 f64\nstring s\n";

    #[test]
    fn every_primitive_in_both_byte_orders() {
        let names = ["b", "y", "c", "i8", "u8", "i16", "u16", "i32", "u32", "i64", "u64", "f32", "f64"];
        let p = plan(ALL, &names, &["s"]);
        for big in [false, true] {
            let mut w = W::new(big);
            w.u8(1).u8(200).u8(65).u8(0xfe).u8(255).i16(-300).i16(-2); // -2 as u16 = 65534
            w.i32(-70000).u32(4_000_000_000).i64(-5_000_000_000).i64(-1).f32(1.5).f64(-0.25).str("héllo");
            let got = decode(&p, &w.buf).unwrap();
            let want = "n0=1 n1=200 n2=65 n3=-2 n4=255 n5=-300 n6=65534 n7=-70000 n8=4000000000 \
                        n9=-5000000000 n10=18446744073709552000 n11=1.5 n12=-0.25 s0=héllo";
            assert_eq!(got.join(" "), want, "big endian: {big}");
        }
    }

    #[test]
    fn alignment_is_relative_to_the_data_start() {
        // uint8 at 0, float64 padded to 8, uint16 at 16, int32 padded to 20.
        let p = plan("uint8 a\nfloat64 b\nuint16 c\nint32 d\n", &["a", "b", "c", "d"], &[]);
        let mut w = W::new(false);
        w.u8(7).f64(2.5).i16(9).i32(-4);
        assert_eq!(w.buf.len(), 4 + 24);
        assert_eq!(decode(&p, &w.buf).unwrap().join(" "), "n0=7 n1=2.5 n2=9 n3=-4");
    }

    #[test]
    fn arrays_sequences_and_nested_repeats() {
        let text = "uint8 tag\nfloat64[] empty\nuint8 after_empty\nfloat64[2] pair\nint16[<=3] few\n\
                    string[] names\nstring<=4[2] two\nItem[] items\nItem[2] fixed\nfloat64 last\n\
                    ===\nMSG: t/Item\nstring name\nPart[] parts\nfloat32 w\n\
                    ===\nMSG: t/Part\nuint8 k\n";
        let p = plan(text, &["tag", "after_empty", "items.w", "items.parts.k", "last"], &["items.name"]);
        assert_eq!(p.num_group(0), None);
        assert_eq!(p.num_group(3), Some(0)); // parts: inner, numbered first
        assert_eq!(p.num_group(2), Some(1));
        assert_eq!(p.str_group(0), Some(1));
        assert_eq!(p.groups(), 2);
        for big in [false, true] {
            let mut w = W::new(big);
            w.u8(1).u32(0).u8(2); // an empty float64 sequence is not padded
            w.f64(0.5).f64(0.75);
            w.u32(2).i16(1).i16(2);
            w.u32(2).str("a").str("bc");
            w.str("x").str("yz");
            w.u32(2);
            w.str("first").u32(2).u8(10).u8(11).f32(1.0);
            w.str("second").u32(0).f32(2.0);
            for _ in 0..2 {
                w.str("f").u32(1).u8(0).f32(0.0);
            }
            w.f64(9.0);
            let got = decode(&p, &w.buf).unwrap().join(" ");
            assert_eq!(
                got, "n0=1 n1=2 <1 s0=first <0 n3=10 >0 <0 n3=11 >0 n2=1 >1 <1 s0=second n2=2 >1 n4=9",
                "big endian: {big}"
            );
        }
    }

    #[test]
    fn empty_message_is_one_byte() {
        let p = plan("Empty e\nuint8 x\n===\nMSG: t/Empty\n# nothing\n", &["x"], &[]);
        let mut w = W::new(false);
        w.u8(0).u8(42);
        assert_eq!(decode(&p, &w.buf).unwrap(), ["n0=42"]);
    }

    #[test]
    fn compile_errors() {
        let defs = Definitions::parse("t/T", "float64 x\nstring s\nfloat64[3] v\n").unwrap();
        let e = |n: &[&str], s: &[&str]| Plan::compile(&defs, n, s).unwrap_err().to_string();
        assert!(e(&["y"], &[]).contains("no numeric field `y` (its fields: x, s, v)"));
        assert!(e(&[], &["x"]).contains("is a float64, not a string"));
        assert!(e(&["s"], &[]).contains("is a string, not a number"));
        assert!(e(&["v"], &[]).contains("an array of 3 float64, not a single field"));
        assert!(e(&["x.y"], &[]).contains("no numeric field `x.y`"));
        let defs = Definitions::parse("t/T", "float64 x\nwstring w\n").unwrap();
        assert!(Plan::compile(&defs, &[], &[]).unwrap_err().to_string().contains("wstring"));
        // A schema that multiplies its fields through nesting is refused, not expanded.
        let mut text = String::from("A0 a\nA0 b\n");
        for k in 0..20 {
            text += &format!("===\nMSG: t/A{k}\nA{n} a\nA{n} b\n", n = k + 1);
        }
        text += "===\nMSG: t/A20\nfloat64 x\n";
        let defs = Definitions::parse("t/T", &text).unwrap();
        let e = Plan::compile(&defs, &[], &[]).unwrap_err().to_string();
        assert!(e.contains("more than 65536 fields"), "{e}");
    }

    #[test]
    fn malformed_messages_are_errors() {
        let p = plan(ALL, &[], &["s"]);
        let err = |b: &[u8]| p.decode(b, &mut Log::default()).unwrap_err().to_string();
        assert!(err(&[0, 1]).contains("shorter than the 4-byte encapsulation header"));
        assert!(err(&[0, 3, 0, 0]).contains("PL_CDR"));
        assert!(err(&[0, 7, 0, 0, 1]).contains("XCDR2"));
        assert!(err(&[1, 1, 0, 0]).contains("not a known CDR encapsulation"));
        let p = plan("string s\nItem[] items\n===\nMSG: t/Item\nfloat64 x\n", &[], &[]);
        let err = |b: &[u8]| p.decode(b, &mut Log::default()).unwrap_err().to_string();
        let mut w = W::new(false);
        w.u32(100).u8(b'a');
        let e = err(&w.buf);
        assert!(
            e.contains("string `s` of length 100 at byte 4 runs past the end of the 9-byte message"),
            "{e}"
        );
        let mut w = W::new(false);
        w.u32(2).u8(b'a').u8(b'b');
        assert!(err(&w.buf).contains("has no terminating NUL"));
        let mut w = W::new(false);
        w.str("").u32(u32::MAX);
        let e = err(&w.buf);
        assert!(e.contains("field `items` at byte 12: 4294967295 elements of at least 8 bytes"), "{e}");
        let mut w = W::new(false);
        w.str("").u32(1).f64(1.0);
        w.buf.pop();
        let e = err(&w.buf);
        assert!(e.contains("items[].x` needs 8 bytes at byte 20, the message has 27 bytes"), "{e}");
    }

    #[test]
    fn huge_counts_of_skipped_fields_are_errors() {
        for text in ["float64[] v\n", "string[] v\n", "float64[100000000] v\n", "string[100000000] v\n"] {
            let p = plan(text, &[], &[]);
            let mut w = W::new(false);
            w.u32(u32::MAX).u32(0);
            assert!(p.decode(&w.buf, &mut Log::default()).is_err(), "{text}");
        }
    }
}
