//! The decoders of the two flat messages haptimap reads — `geometry_msgs/msg/WrenchStamped`
//! and `geometry_msgs/msg/PoseStamped` — each a plan of single fields found by name, decoded
//! into a fixed set of slots without allocating.

use super::super::cdr::{Plan, Sink};
use super::super::msg::Definitions;
use super::{stamp_ns, text, PoseStamped, WrenchStamped};
use crate::error::{Error, Result};

/// The slots of a flat (non-repeated) message: `N` numbers and one string.
struct Flat<'m, const N: usize> {
    nums: [f64; N],
    frame: &'m [u8],
}

impl<'m, const N: usize> Sink<'m> for Flat<'m, N> {
    #[inline(always)]
    fn num(&mut self, slot: usize, value: f64) {
        if let Some(x) = self.nums.get_mut(slot) {
            *x = value;
        }
    }
    #[inline(always)]
    fn str(&mut self, _slot: usize, value: &'m [u8]) {
        self.frame = value;
    }
}

/// Compiles a plan whose wanted leaves are single fields (none inside a sequence or array).
fn compile_flat(defs: &Definitions, nums: &[&str], strs: &[&str]) -> Result<Plan> {
    let plan = Plan::compile(defs, nums, strs)?;
    let inside = (0..nums.len())
        .filter_map(|i| plan.num_group(i).map(|_| nums.get(i).copied().unwrap_or("?")))
        .chain((0..strs.len()).filter_map(|i| plan.str_group(i).map(|_| strs.get(i).copied().unwrap_or("?"))))
        .next();
    if let Some(path) = inside {
        return Err(Error::Ros2Schema {
            type_name: defs.root_name().to_string(),
            reason: format!("`{path}` is inside a sequence or array, expected a single field"),
        });
    }
    Ok(plan)
}

/// The numeric leaves of a WrenchStamped, in slot order.
const WRENCH_NUMS: [&str; 8] = [
    "header.stamp.sec",
    "header.stamp.nanosec",
    "wrench.force.x",
    "wrench.force.y",
    "wrench.force.z",
    "wrench.torque.x",
    "wrench.torque.y",
    "wrench.torque.z",
];

/// Decodes `geometry_msgs/msg/WrenchStamped` messages of one definition.
#[derive(Clone, Debug)]
pub struct WrenchDecoder {
    plan: Plan,
}

impl WrenchDecoder {
    /// Compiles the definition of a channel's schema (`type_name`, `ros2msg` text).
    ///
    /// # Errors
    /// [`Error::Ros2Schema`]: the text does not parse, or lacks a field of a WrenchStamped.
    pub fn new(type_name: &str, text: &str) -> Result<WrenchDecoder> {
        Self::from_definitions(&Definitions::parse(type_name, text)?)
    }

    /// Compiles parsed definitions.
    ///
    /// # Errors
    /// As [`WrenchDecoder::new`].
    pub fn from_definitions(defs: &Definitions) -> Result<WrenchDecoder> {
        Ok(WrenchDecoder { plan: compile_flat(defs, &WRENCH_NUMS, &["header.frame_id"])? })
    }

    /// Decodes one CDR message (with its encapsulation header).
    ///
    /// # Errors
    /// [`Error::Cdr`] when the bytes do not hold a message of this definition.
    pub fn decode(&self, msg: &[u8]) -> Result<WrenchStamped> {
        let (w, frame) = self.decode_ref(msg)?;
        Ok(WrenchStamped { frame_id: text(frame), ..w })
    }

    /// Decodes one message without allocating: the wrench (its `frame_id` left empty) and the
    /// frame id's bytes, borrowed from `msg`.
    ///
    /// # Errors
    /// As [`WrenchDecoder::decode`].
    pub fn decode_ref<'m>(&self, msg: &'m [u8]) -> Result<(WrenchStamped, &'m [u8])> {
        let mut s = Flat { nums: [0.0; 8], frame: &[] };
        self.plan.decode(msg, &mut s)?;
        let [sec, nsec, fx, fy, fz, tx, ty, tz] = s.nums;
        let w = WrenchStamped {
            stamp_ns: stamp_ns(sec, nsec),
            frame_id: String::new(),
            force: [fx, fy, fz],
            torque: [tx, ty, tz],
        };
        Ok((w, s.frame))
    }
}

/// The numeric leaves of a PoseStamped, in slot order.
const POSE_NUMS: [&str; 9] = [
    "header.stamp.sec",
    "header.stamp.nanosec",
    "pose.position.x",
    "pose.position.y",
    "pose.position.z",
    "pose.orientation.x",
    "pose.orientation.y",
    "pose.orientation.z",
    "pose.orientation.w",
];

/// Decodes `geometry_msgs/msg/PoseStamped` messages of one definition.
#[derive(Clone, Debug)]
pub struct PoseDecoder {
    plan: Plan,
}

impl PoseDecoder {
    /// Compiles the definition of a channel's schema (`type_name`, `ros2msg` text).
    ///
    /// # Errors
    /// [`Error::Ros2Schema`]: the text does not parse, or lacks a field of a PoseStamped.
    pub fn new(type_name: &str, text: &str) -> Result<PoseDecoder> {
        Self::from_definitions(&Definitions::parse(type_name, text)?)
    }

    /// Compiles parsed definitions.
    ///
    /// # Errors
    /// As [`PoseDecoder::new`].
    pub fn from_definitions(defs: &Definitions) -> Result<PoseDecoder> {
        Ok(PoseDecoder { plan: compile_flat(defs, &POSE_NUMS, &["header.frame_id"])? })
    }

    /// Decodes one CDR message (with its encapsulation header).
    ///
    /// # Errors
    /// [`Error::Cdr`] when the bytes do not hold a message of this definition.
    pub fn decode(&self, msg: &[u8]) -> Result<PoseStamped> {
        let (p, frame) = self.decode_ref(msg)?;
        Ok(PoseStamped { frame_id: text(frame), ..p })
    }

    /// Decodes one message without allocating: the pose (its `frame_id` left empty) and the
    /// frame id's bytes, borrowed from `msg`.
    ///
    /// # Errors
    /// As [`PoseDecoder::decode`].
    pub fn decode_ref<'m>(&self, msg: &'m [u8]) -> Result<(PoseStamped, &'m [u8])> {
        let mut s = Flat { nums: [0.0; 9], frame: &[] };
        self.plan.decode(msg, &mut s)?;
        let [sec, nsec, px, py, pz, qx, qy, qz, qw] = s.nums;
        let p = PoseStamped {
            stamp_ns: stamp_ns(sec, nsec),
            frame_id: String::new(),
            position: [px, py, pz],
            orientation: [qx, qy, qz, qw],
        };
        Ok((p, s.frame))
    }
}
