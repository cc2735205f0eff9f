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
//!
//! The plan's operations are in `ops.rs`, its compiling from the definitions in `compile.rs`,
//! the walk of a message's bytes in `decode.rs`.

mod compile;
mod decode;
mod ops;

pub use super::msg::MAX_DEPTH;
use super::msg::{Definitions, Primitive};
use crate::error::{Error, Result};
use decode::Fail;
use ops::{Count, Op};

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
        compile::compile(defs, nums, strs)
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
        decode::run_on(&self.ops, big, data, sink).map_err(|f| self.error(f, msg.len()))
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

#[cfg(test)]
pub(crate) mod tests;
