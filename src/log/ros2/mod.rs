//! ROS 2 messages in MCAP: `ros2msg` schema definitions and CDR-encoded messages.
