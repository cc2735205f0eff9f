//! Integration tests, one binary: explorations end to end, controller behaviour through the
//! public API, map files and their exports, ROS 2 bags decoded, MCAP files of other writers read
//! as they meant them, and the command line (exit codes, files, determinism). Hermetic: no test
//! here calls Python or the network; the cross-checks with independent tools are the
//! conformance suite's (`tests/conformance`, see `tests/README.md`).

// Shared with the conformance suite (what one suite does not use is not dead).
#[allow(dead_code)]
#[path = "../common/bags.rs"]
mod bags;
#[allow(dead_code)]
#[path = "../common/harness.rs"]
mod harness;
#[allow(dead_code)]
#[path = "../common/logs.rs"]
mod logs;
#[allow(dead_code)]
#[path = "../common/maps.rs"]
mod maps;
#[allow(dead_code)]
#[path = "../common/runs.rs"]
mod runs;
#[allow(dead_code)]
#[path = "../common/streams.rs"]
mod streams;

mod architecture;
mod cli;
mod control;
mod damage;
mod dxf;
mod explore;
mod export;
mod export3d;
mod handheld;
mod hostile;
mod live;
mod log;
mod map;
mod map3d;
mod messages;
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
