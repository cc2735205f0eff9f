//! Logs: recording runs — MCAP (Foxglove-ready, [`writer`]), a ROS 2 bag ([`ros2_log`]) and CSV
//! ([`csv`]) — and reading them
//! back: a damage-tolerant MCAP [`reader`], the sample stream of a log for the mappers
//! ([`source`]: haptimap's own logs and ROS 2 bags through [`ros2`]), and a log's cycles for a
//! replay ([`replay`]).

pub mod calibrate;
pub mod csv;
pub mod inspect;
pub mod pairing;
pub mod reader;
pub mod records;
pub mod replay;
pub mod ros2;
pub mod ros2_log;
pub mod rosbag2;
pub mod source;
pub mod tf;
pub mod writer;
