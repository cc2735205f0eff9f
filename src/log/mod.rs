//! Logs: MCAP recording of runs (Foxglove-ready) and reading them back — our own logs and ROS 2
//! bags — as a sample stream for the mapper.

pub mod reader;
pub mod ros2;
pub mod source;
pub mod writer;
