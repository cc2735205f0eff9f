//! How each channel of a log is decoded, by its encoding and schema: haptimap's JSON messages
//! or a ROS 2 type (CDR), and what the channel is to the stream ([`Role`]).

use crate::log::reader::ChannelInfo;
use crate::log::ros2;

/// How the messages of a channel are decoded.
pub enum Decoder {
    /// haptimap's `haptimap.WrenchStamped` (JSON).
    JsonWrench,
    /// haptimap's `foxglove.PoseInFrame` (JSON).
    JsonPose,
    /// A ROS 2 type the stream reads (CDR): a wrench, a pose or a TF message.
    Ros2(ros2::Ros2Type),
}

impl Decoder {
    /// The decoder for a channel, by its encoding and schema name.
    pub fn for_channel(c: &ChannelInfo) -> std::result::Result<Option<Decoder>, String> {
        let Some(schema) = &c.schema else { return Ok(None) };
        let name = schema.name.as_str();
        match (c.message_encoding.as_str(), name) {
            ("json", "haptimap.WrenchStamped") => Ok(Some(Decoder::JsonWrench)),
            ("json", "foxglove.PoseInFrame") => Ok(Some(Decoder::JsonPose)),
            (ros2::MESSAGE_ENCODING, _) if schema.encoding == ros2::SCHEMA_ENCODING => {
                if ros2::MsgKind::of(name).is_none() {
                    return Ok(None);
                }
                let text = std::str::from_utf8(&schema.data)
                    .map_err(|e| format!("schema text is not UTF-8: {e}"))?;
                Ok(Some(Decoder::Ros2(ros2::Ros2Type::new(name, text).map_err(|e| e.to_string())?)))
            }
            _ => Ok(None),
        }
    }

    /// What a channel of this decoder on `topic` is to the stream.
    pub fn role(&self, topic: &str) -> Role {
        match self {
            Decoder::JsonWrench => Role::Wrench,
            Decoder::JsonPose => Role::Pose,
            Decoder::Ros2(t) => match t.kind() {
                ros2::MsgKind::Wrench => Role::Wrench,
                ros2::MsgKind::Pose => Role::Pose,
                ros2::MsgKind::Tf => Role::Tf { is_static: is_static_tf(topic) },
            },
        }
    }
}

/// Whether a TF topic holds static transforms (`/tf_static`, or a namespaced one).
pub fn is_static_tf(topic: &str) -> bool {
    topic == "/tf_static" || topic.ends_with("/tf_static") || topic == "tf_static"
}

/// What a channel is to the stream.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Role {
    /// The wrench stream.
    Wrench,
    /// A pose topic.
    Pose,
    /// TF transforms.
    Tf {
        /// Whether the topic holds the static mounts (`/tf_static`).
        is_static: bool,
    },
}
