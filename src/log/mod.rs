//! Logs: MCAP recording of runs (Foxglove-ready) and reading them back — our own logs and ROS 2
//! bags — as a sample stream for the mapper.

pub mod ros2;
