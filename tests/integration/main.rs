//! Integration tests, one binary: explorations end to end, controller behaviour through the
//! public API, map files and their exports, ROS 2 bags decoded, MCAP files of other writers read
//! as they meant them, and the command line (exit codes, files, determinism).

mod architecture;
mod cli;
mod conformance;
mod control;
mod explore;
mod export;
mod export3d;
mod handheld;
mod harness;
mod hostile;
mod log;
mod map;
mod map3d;
mod method3;
mod pictures;
mod realbag;
mod replay;
mod reproduce;
mod ros2;
mod ros2_map;
mod scan;
mod speed;
mod sweep;
