//! The operations of a [`super::Plan`]: a flat list, nested messages inlined, each a primitive,
//! a string, or an array or sequence of them or of messages, with the slot its value goes to.

use super::super::msg::Primitive;

/// How many elements an array or sequence has.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Count {
    /// A fixed array.
    Fixed(u32),
    /// A sequence: read the `uint32` count from the data.
    Read,
}

/// One step of a plan. `path` indexes the plan's field paths, for errors.
#[derive(Clone, Copy, Debug)]
pub(super) enum Op {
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
