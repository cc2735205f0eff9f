//! The decoder of `tf2_msgs/msg/TFMessage`: a sequence of transforms, each handed on as it is
//! read. A little-endian message of the standard definition is read directly (the same checks
//! and numbers as the plan's); any other, and whatever the direct read stops at, by walking the
//! plan.

use super::super::cdr::{Plan, Sink};
use super::super::msg::Definitions;
use super::{stamp_ns, text, TransformStamped};
use crate::error::{Error, Result};

/// The numeric leaves of a transform, in slot order.
const TF_NUMS: [&str; 9] = [
    "transforms.header.stamp.sec",
    "transforms.header.stamp.nanosec",
    "transforms.transform.translation.x",
    "transforms.transform.translation.y",
    "transforms.transform.translation.z",
    "transforms.transform.rotation.x",
    "transforms.transform.rotation.y",
    "transforms.transform.rotation.z",
    "transforms.transform.rotation.w",
];
/// The string leaves of a transform: its parent, its child.
const TF_STRS: [&str; 2] = ["transforms.header.frame_id", "transforms.child_frame_id"];

/// Decodes `tf2_msgs/msg/TFMessage` messages of one definition.
#[derive(Clone, Debug)]
pub struct TfDecoder {
    plan: Plan,
    /// The plan is the standard TFMessage's ([`Plan::is_standard_tf`]): little-endian messages
    /// are read directly ([`standard_tf`]), the plan walked only from where that stops.
    standard: bool,
}

/// One transform of a TF message, its frame names borrowed from the message.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TransformRef<'m> {
    /// `header.stamp` \[ns\].
    pub stamp_ns: i64,
    /// `header.frame_id`: the parent frame.
    pub parent: &'m [u8],
    /// `child_frame_id`.
    pub child: &'m [u8],
    /// `transform.translation` (x, y, z) \[m\].
    pub translation: [f64; 3],
    /// `transform.rotation` (x, y, z, w).
    pub rotation: [f64; 4],
}

/// Hands each transform of a TF message, one per element of `transforms`, to `f`.
struct TfSink<'m, F> {
    nums: [f64; 9],
    parent: &'m [u8],
    child: &'m [u8],
    f: F,
}

impl<'m, F: FnMut(TransformRef<'m>)> Sink<'m> for TfSink<'m, F> {
    fn num(&mut self, slot: usize, value: f64) {
        if let Some(x) = self.nums.get_mut(slot) {
            *x = value;
        }
    }
    fn str(&mut self, slot: usize, value: &'m [u8]) {
        if slot == 0 {
            self.parent = value;
        } else {
            self.child = value;
        }
    }
    fn end(&mut self, _group: usize) {
        let [sec, nsec, x, y, z, qx, qy, qz, qw] = self.nums;
        (self.f)(TransformRef {
            stamp_ns: stamp_ns(sec, nsec),
            parent: self.parent,
            child: self.child,
            translation: [x, y, z],
            rotation: [qx, qy, qz, qw],
        });
    }
}

impl TfDecoder {
    /// Compiles the definition of a channel's schema (`type_name`, `ros2msg` text).
    ///
    /// # Errors
    /// [`Error::Ros2Schema`]: the text does not parse, or its `transforms` is not a sequence (or
    /// array) of messages holding every field of a TransformStamped.
    pub fn new(type_name: &str, text: &str) -> Result<TfDecoder> {
        Self::from_definitions(&Definitions::parse(type_name, text)?)
    }

    /// Compiles parsed definitions.
    ///
    /// # Errors
    /// As [`TfDecoder::new`].
    pub fn from_definitions(defs: &Definitions) -> Result<TfDecoder> {
        let plan = Plan::compile(defs, &TF_NUMS, &TF_STRS)?;
        let groups: Vec<Option<usize>> = (0..TF_NUMS.len())
            .map(|i| plan.num_group(i))
            .chain((0..TF_STRS.len()).map(|i| plan.str_group(i)))
            .collect();
        // Every leaf must come once per element of the one repeated field `transforms`.
        if plan.groups() != 1 || groups.iter().any(|g| *g != Some(0)) {
            return Err(Error::Ros2Schema {
                type_name: defs.root_name().to_string(),
                reason: "`transforms` must be a sequence of transforms whose header, \
                         child_frame_id and transform are single fields"
                    .into(),
            });
        }
        let standard = plan.is_standard_tf();
        Ok(TfDecoder { plan, standard })
    }

    /// Decodes one CDR message (with its encapsulation header) into its transforms.
    ///
    /// # Errors
    /// [`Error::Cdr`] when the bytes do not hold a message of this definition.
    pub fn decode(&self, msg: &[u8]) -> Result<Vec<TransformStamped>> {
        let mut out = Vec::new();
        self.decode_into(msg, &mut out)?;
        Ok(out)
    }

    /// Decodes one message, appending its transforms to `out` (on error, `out` may have
    /// received the transforms before the fault).
    ///
    /// # Errors
    /// As [`TfDecoder::decode`].
    pub fn decode_into(&self, msg: &[u8], out: &mut Vec<TransformStamped>) -> Result<()> {
        self.for_each(msg, |t| {
            out.push(TransformStamped {
                stamp_ns: t.stamp_ns,
                parent: text(t.parent),
                child: text(t.child),
                translation: t.translation,
                rotation: t.rotation,
            })
        })
    }

    /// Decodes one message and hands each of its transforms to `f` as it is read, without
    /// allocating (on error, `f` may have had the transforms before the fault).
    ///
    /// # Errors
    /// As [`TfDecoder::decode`].
    pub fn for_each<'m>(&self, msg: &'m [u8], mut f: impl FnMut(TransformRef<'m>)) -> Result<()> {
        let done = match self.standard {
            true => match standard_tf(msg, &mut f) {
                Ok(()) => return Ok(()),
                Err(done) => done,
            },
            false => 0,
        };
        self.walk(msg, done, f)
    }

    /// Decodes by walking the plan, handing `f` the transforms after the first `skip` (those
    /// [`standard_tf`] handed on before it stopped).
    fn walk<'m>(&self, msg: &'m [u8], skip: usize, mut f: impl FnMut(TransformRef<'m>)) -> Result<()> {
        let mut seen = 0usize;
        let on = |t: TransformRef<'m>| {
            if seen >= skip {
                f(t);
            }
            seen += 1;
        };
        let mut s = TfSink { nums: [0.0; 9], parent: &[], child: &[], f: on };
        self.plan.decode(msg, &mut s)
    }

    /// Whether its messages are read directly ([`Plan::is_standard_tf`]), for the tests.
    #[cfg(test)]
    pub(crate) fn is_standard(&self) -> bool {
        self.standard
    }

    /// [`TfDecoder::for_each`] by the plan alone, for the tests that compare the two.
    #[cfg(test)]
    pub(crate) fn for_each_walked<'m>(&self, msg: &'m [u8], f: impl FnMut(TransformRef<'m>)) -> Result<()> {
        self.walk(msg, 0, f)
    }
}

/// A little-endian `uint32` at `*pos` aligned to 4 (XCDR1: relative to the data).
#[inline(always)]
fn le_u32(data: &[u8], pos: &mut usize) -> Option<u32> {
    let at = (*pos + 3) & !3;
    let b = data.get(at..)?.first_chunk::<4>()?;
    *pos = at + 4;
    Some(u32::from_le_bytes(*b))
}

/// A string at `*pos` (its length, with the NUL, then its bytes), without the NUL.
#[inline(always)]
fn le_string<'m>(data: &'m [u8], pos: &mut usize) -> Option<&'m [u8]> {
    let length = le_u32(data, pos)? as usize;
    if length == 0 {
        return Some(&[]);
    }
    let bytes = data.get(*pos..)?.get(..length)?;
    *pos += length;
    match bytes.split_last() {
        Some((0, text)) => Some(text),
        _ => None,
    }
}

/// One transform of a standard TFMessage at `*pos`.
#[inline(always)]
fn standard_transform<'m>(data: &'m [u8], pos: &mut usize) -> Option<TransformRef<'m>> {
    let sec = le_u32(data, pos)? as i32;
    let nanosec = le_u32(data, pos)?;
    let parent = le_string(data, pos)?;
    let child = le_string(data, pos)?;
    let at = (*pos + 7) & !7;
    let b = data.get(at..)?.first_chunk::<56>()?;
    *pos = at + 56;
    let v = |k: usize| {
        let mut x = [0u8; 8];
        x.copy_from_slice(&b[8 * k..8 * k + 8]);
        f64::from_le_bytes(x)
    };
    Some(TransformRef {
        stamp_ns: stamp_ns(f64::from(sec), f64::from(nanosec)),
        parent,
        child,
        translation: [v(0), v(1), v(2)],
        rotation: [v(3), v(4), v(5), v(6)],
    })
}

/// A little-endian message of the standard TFMessage read as the plan would read it (the same
/// alignment, checks and numbers), each transform handed to `f`. `Err(n)` when it stops — a
/// big-endian or bad header, a count, length or string the plan would refuse — after handing
/// on `n` transforms: the plan is then walked for the rest, and says what is wrong.
fn standard_tf<'m>(msg: &'m [u8], f: &mut impl FnMut(TransformRef<'m>)) -> std::result::Result<(), usize> {
    let [0, 1, _, _, data @ ..] = msg else { return Err(0) };
    let mut pos = 0usize;
    let n = le_u32(data, &mut pos).ok_or(0usize)?;
    // The plan's check: each element takes at least 72 bytes.
    if u64::from(n) * 72 > data.len().saturating_sub(pos) as u64 {
        return Err(0);
    }
    for done in 0..n as usize {
        match standard_transform(data, &mut pos) {
            Some(t) => f(t),
            None => return Err(done),
        }
    }
    Ok(())
}
