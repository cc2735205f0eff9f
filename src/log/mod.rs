//! Logs as bytes: the wire formats haptimap writes and reads, and nothing of what the data mean.
//!
//! - writing: a run's MCAP log for Foxglove ([`writer`]: the JSON-MCAP writer core that the
//!   explore and scan logs share, and the run log on it), a run as a ROS 2 bag ([`ros2_log`]),
//!   the CSV log ([`csv`]);
//! - reading: a streaming MCAP [`reader`] that survives damage and hostile files (over the
//!   bounds-checked [`records`]), what a read lost ([`report`]), rosbag2 bag folders
//!   ([`rosbag2`]), what a log holds ([`inspect`]);
//! - ROS 2 messages: `ros2msg` schemas and CDR ([`ros2`]).
//!
//! What a log's messages mean — samples paired, corrected, mapped — is [`crate::ingest`]'s.

pub mod csv;
pub mod foxglove;
pub mod inspect;
pub mod mcap_json;
pub mod reader;
pub mod records;
pub mod report;
pub mod ros2;
pub mod ros2_log;
pub mod rosbag2;
pub mod writer;
