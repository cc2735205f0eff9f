//! Typed extraction of the three message types haptimap reads from a ROS 2 bag:
//! `geometry_msgs/msg/WrenchStamped`, `geometry_msgs/msg/PoseStamped` and
//! `tf2_msgs/msg/TFMessage`.
//!
//! Each decoder is compiled from the definition the bag carries and finds its fields by name, so
//! a definition with extra or reordered fields still decodes; a definition that lacks one of the
//! fields, or gives it another kind (a string for a number), is refused when compiling. Stamps
//! are `header.stamp.sec` · 10⁹ + `header.stamp.nanosec` \[ns\] (saturating); frame ids are
//! decoded as UTF-8, invalid bytes replaced by U+FFFD.
//!
//! The decoders of the flat messages (a wrench, a pose) are in `flat.rs`, the TF
//! message's (a sequence of transforms, read directly when its definition is the standard one)
//! in `tf.rs`; here are the decoded messages and [`Ros2Type`], the decoder of one channel.

mod flat;
mod tf;

pub use flat::{PoseDecoder, WrenchDecoder};
pub use tf::{TfDecoder, TransformRef};

use super::msg::{normalize_type_name, Definitions};
use crate::error::{Error, Result};

/// A `geometry_msgs/msg/WrenchStamped`.
#[derive(Clone, Debug, PartialEq)]
pub struct WrenchStamped {
    /// `header.stamp` \[ns since the epoch of the stamp's clock\].
    pub stamp_ns: i64,
    /// `header.frame_id`: the frame the wrench is expressed in.
    pub frame_id: String,
    /// `wrench.force` (x, y, z) \[N\].
    pub force: [f64; 3],
    /// `wrench.torque` (x, y, z) \[N·m\].
    pub torque: [f64; 3],
}

/// A `geometry_msgs/msg/PoseStamped`.
#[derive(Clone, Debug, PartialEq)]
pub struct PoseStamped {
    /// `header.stamp` \[ns\].
    pub stamp_ns: i64,
    /// `header.frame_id`: the frame the pose is given in.
    pub frame_id: String,
    /// `pose.position` (x, y, z) \[m\].
    pub position: [f64; 3],
    /// `pose.orientation` as a quaternion (x, y, z, w), as in the message (not normalized).
    pub orientation: [f64; 4],
}

/// One `geometry_msgs/msg/TransformStamped` of a `tf2_msgs/msg/TFMessage`: the pose of frame
/// `child` in frame `parent`.
#[derive(Clone, Debug, PartialEq)]
pub struct TransformStamped {
    /// `header.stamp` \[ns\].
    pub stamp_ns: i64,
    /// `header.frame_id`: the parent frame.
    pub parent: String,
    /// `child_frame_id`.
    pub child: String,
    /// `transform.translation` (x, y, z) \[m\].
    pub translation: [f64; 3],
    /// `transform.rotation` as a quaternion (x, y, z, w).
    pub rotation: [f64; 4],
}

/// The message types haptimap reads.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum MsgKind {
    /// `geometry_msgs/msg/WrenchStamped`.
    Wrench,
    /// `geometry_msgs/msg/PoseStamped`.
    Pose,
    /// `tf2_msgs/msg/TFMessage`.
    Tf,
}

impl MsgKind {
    /// The kind of a type name (`pkg/msg/Type` or `pkg/Type`), `None` for other types.
    pub fn of(type_name: &str) -> Option<MsgKind> {
        match normalize_type_name(type_name).as_str() {
            "geometry_msgs/WrenchStamped" => Some(MsgKind::Wrench),
            "geometry_msgs/PoseStamped" => Some(MsgKind::Pose),
            "tf2_msgs/TFMessage" => Some(MsgKind::Tf),
            _ => None,
        }
    }

    /// Its full ROS 2 name, `pkg/msg/Type`.
    pub fn type_name(self) -> &'static str {
        match self {
            MsgKind::Wrench => "geometry_msgs/msg/WrenchStamped",
            MsgKind::Pose => "geometry_msgs/msg/PoseStamped",
            MsgKind::Tf => "tf2_msgs/msg/TFMessage",
        }
    }
}

/// A decoded message of one of the kinds haptimap reads.
#[derive(Clone, Debug, PartialEq)]
pub enum Ros2Msg {
    /// A wrench.
    Wrench(WrenchStamped),
    /// A pose.
    Pose(PoseStamped),
    /// The transforms of a TF message, in message order.
    Tf(Vec<TransformStamped>),
}

/// `sec` · 10⁹ + `nanosec` \[ns\], saturating (the values are whole numbers from int32/uint32
/// fields, exact in `f64`).
fn stamp_ns(sec: f64, nanosec: f64) -> i64 {
    (sec as i64).saturating_mul(1_000_000_000).saturating_add(nanosec as i64)
}

/// Bytes as text, invalid UTF-8 replaced by U+FFFD.
fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}
/// The decoder of one channel, by the kind of its schema.
#[derive(Clone, Debug)]
pub enum Ros2Type {
    /// A WrenchStamped channel.
    Wrench(WrenchDecoder),
    /// A PoseStamped channel.
    Pose(PoseDecoder),
    /// A TFMessage channel.
    Tf(TfDecoder),
}

impl Ros2Type {
    /// Compiles a channel's schema: its name (`geometry_msgs/msg/WrenchStamped` or
    /// `geometry_msgs/WrenchStamped`, …) picks the kind, its `ros2msg` text the layout.
    ///
    /// # Errors
    /// [`Error::Ros2Schema`]: a type haptimap does not read, or a definition that does not parse
    /// or lacks a field.
    pub fn new(type_name: &str, text: &str) -> Result<Ros2Type> {
        let Some(kind) = MsgKind::of(type_name) else {
            return Err(Error::Ros2Schema {
                type_name: type_name.to_string(),
                reason: "not a type haptimap reads (geometry_msgs/msg/WrenchStamped, \
                         geometry_msgs/msg/PoseStamped, tf2_msgs/msg/TFMessage)"
                    .into(),
            });
        };
        let defs = Definitions::parse(type_name, text)?;
        Ok(match kind {
            MsgKind::Wrench => Ros2Type::Wrench(WrenchDecoder::from_definitions(&defs)?),
            MsgKind::Pose => Ros2Type::Pose(PoseDecoder::from_definitions(&defs)?),
            MsgKind::Tf => Ros2Type::Tf(TfDecoder::from_definitions(&defs)?),
        })
    }

    /// Compiles an MCAP schema record, which must have the encoding `ros2msg` and UTF-8 text.
    ///
    /// # Errors
    /// As [`Ros2Type::new`], and [`Error::Ros2Schema`] for another encoding or non-UTF-8 text.
    pub fn from_schema(schema: &mcap::Schema<'_>) -> Result<Ros2Type> {
        if schema.encoding != super::SCHEMA_ENCODING {
            return Err(Error::Ros2Schema {
                type_name: schema.name.clone(),
                reason: format!(
                    "schema encoding `{}` is not supported (only `{}`)",
                    schema.encoding,
                    super::SCHEMA_ENCODING
                ),
            });
        }
        let text = std::str::from_utf8(&schema.data).map_err(|e| Error::Ros2Schema {
            type_name: schema.name.clone(),
            reason: format!("the schema text is not UTF-8 (at byte {})", e.valid_up_to()),
        })?;
        Self::new(&schema.name, text)
    }

    /// Its kind.
    pub fn kind(&self) -> MsgKind {
        match self {
            Ros2Type::Wrench(_) => MsgKind::Wrench,
            Ros2Type::Pose(_) => MsgKind::Pose,
            Ros2Type::Tf(_) => MsgKind::Tf,
        }
    }

    /// Decodes one CDR message of this channel.
    ///
    /// # Errors
    /// [`Error::Cdr`] when the bytes do not hold a message of this definition.
    pub fn decode(&self, msg: &[u8]) -> Result<Ros2Msg> {
        Ok(match self {
            Ros2Type::Wrench(d) => Ros2Msg::Wrench(d.decode(msg)?),
            Ros2Type::Pose(d) => Ros2Msg::Pose(d.decode(msg)?),
            Ros2Type::Tf(d) => Ros2Msg::Tf(d.decode(msg)?),
        })
    }

    /// Decodes a WrenchStamped message of this channel.
    ///
    /// # Errors
    /// [`Error::Cdr`] for bad bytes; [`Error::Ros2Schema`] when the channel is of another kind.
    pub fn decode_wrench(&self, msg: &[u8]) -> Result<WrenchStamped> {
        match self {
            Ros2Type::Wrench(d) => d.decode(msg),
            _ => Err(self.wrong_kind(MsgKind::Wrench)),
        }
    }

    /// Decodes a PoseStamped message of this channel.
    ///
    /// # Errors
    /// As [`Ros2Type::decode_wrench`].
    pub fn decode_pose(&self, msg: &[u8]) -> Result<PoseStamped> {
        match self {
            Ros2Type::Pose(d) => d.decode(msg),
            _ => Err(self.wrong_kind(MsgKind::Pose)),
        }
    }

    /// Decodes the transforms of a TFMessage of this channel.
    ///
    /// # Errors
    /// As [`Ros2Type::decode_wrench`].
    pub fn decode_tf(&self, msg: &[u8]) -> Result<Vec<TransformStamped>> {
        match self {
            Ros2Type::Tf(d) => d.decode(msg),
            _ => Err(self.wrong_kind(MsgKind::Tf)),
        }
    }

    fn wrong_kind(&self, asked: MsgKind) -> Error {
        Error::Ros2Schema {
            type_name: self.kind().type_name().to_string(),
            reason: format!("the channel does not hold {} messages", asked.type_name()),
        }
    }
}

#[cfg(test)]
mod tests;
