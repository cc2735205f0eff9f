//! Decoding a message by walking its plan over the bytes: every read bounds-checked, every
//! count checked against the bytes left before it is used, in either byte order; what goes
//! wrong a [`Fail`], which the plan turns into an error naming the field.

use super::super::msg::Primitive;
use super::ops::{Count, Op};
use super::Sink;

/// What went wrong while decoding; `at` is the offset in the data (after the header).
#[derive(Clone, Copy, Debug)]
pub(super) enum Fail {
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

/// Walks `ops` over `data` (the message after its encapsulation header; `big`: big-endian),
/// handing the wanted leaves to `sink`.
#[inline]
pub(super) fn run_on<'m, S: Sink<'m>>(
    ops: &[Op],
    big: bool,
    data: &'m [u8],
    sink: &mut S,
) -> Result<(), Fail> {
    let mut cur = Cur { buf: data, pos: 0 };
    if big {
        run::<Be, S>(ops, &mut cur, sink)
    } else {
        run::<Le, S>(ops, &mut cur, sink)
    }
}
