//! # haptimap
//!
//! Explore unknown surfaces by touch and draw contour maps of them: a robot end-effector with a
//! roller tool on a force/torque sensor follows an unknown 2D surface through sharp corners and
//! drops, keeping a constant normal force using only the force/torque signal, with the two
//! controllers of Jamisola, Kormushev, Bicchi and Caldwell, "Haptic Exploration of Unknown
//! Surfaces with Discontinuities" (IROS 2014).
//!
//! ## The data flow
//! ```text
//!            ┌──────────── robot::Robot ────────────┐
//! Scene ──► sim::Simulator   robot::replay   live::LiveRobot (a real arm through ROS 2)
//!                 │ Observation (pose, 6D wrench)  ▲ Command (pose, wrench, gains per axis)
//!                 ▼                                │
//!            control::Controller — Methods 1, 2 (and ours, 3) in a robot::Plane, safety wrapper
//!                 │
//!            explore::run ──record::Record{Sample, Command, state, truth?}──► record::Sink s
//!                 │                                      ├─ map::Mapper (MapBuilder, ForceTracer)
//!                 │                                      ├─ log::writer::RunLog: MCAP for
//!                 │                                      │  Foxglove, a ROS 2 bag; log::csv
//!                 ▼                                      └─ session::Recorder (all of them)
//! session::simulate: a config::RunConfig made the simulator, the controller and the task
//!
//! MCAP log / ROS 2 bag (file or rosbag2 folder) ──log::reader──► ingest: the sample stream
//!     decode (ingest::json, CDR) → ingest::pairing (pose topic or ingest::tf tree)
//!           → ingest::calibrate (tare, sign, lever arm, payload, low-pass) ──Sample──► a Mapper
//! Sample stream ──► map::MapBuilder ──► map::ContourMap ──► export (json, svg, geojson, csv, dxf)
//!                                                 ├──► plot (force and surface profiles)
//!                                                 └──► eval (against a ground truth)
//! six explore runs ──► reproduce ──► Table I figure, metrics, claims              (reproduce)
//! plan (axes) ──► sweep: runs in parallel ──► rows ──► CSV, JSON, summary, speed figure  (sweep)
//!
//! The 3D stage (scan): the same robot interface, controllers, runner and 2D mapper, per sweep
//! Scene3d ──solids──► sim3d::Simulator3d (a robot::Robot; ball or roller, parry3d contacts)
//!    │ scan_plan: sweeps y_k            │ explore::run, the controller in the plane y = y_k
//!    └────────────► scan::scan (--jobs) ┴──► map3d::sweep::SweepMapper (2D map + 3D contacts)
//!            ──► map3d::fuse::fuse (wraps ──► map3d::dent: each body's dent out of its points)
//!                ──► Map3d (sweeps, edges with dihedrals, height map,
//!                contours, cloud) ──► export3d (ply, obj, stl, svg, geojson, dxf, json),
//!                plot3d (contour plot, surface view), map3d::eval (against scene3d's truth)
//!            ──► scan::log (MCAP for Foxglove's 3D panel)
//!            ──► ingest (the same sample stream) ──► scan::offline ──► the same Map3d
//! ```
//! Modules, from the bottom up (a module imports only from the ones above it in this list;
//! `tests/integration/architecture.rs` checks it):
//! - [`error`], [`math`] (planar and 3D points, vectors, wrenches, filters), [`output`] (files
//!   written whole or not at all), [`input`] (files read with limits); [`geometry`] (lines,
//!   circles, polylines);
//! - [`robot`]: the robot interface — [`robot::Observation`], [`robot::Command`] (FRI's Cartesian
//!   impedance inputs), [`robot::Robot`], the [`robot::Sample`] stream, the [`robot::Tool`], the
//!   [`robot::Plane`] through which the 2D code sees 3D measurements, and a replay robot;
//! - [`record`]: what a run records — the controller's state, safety faults, the per-cycle
//!   [`record::Record`], the [`record::Sink`] trait, the [`record::Outcome`];
//! - [`map`]: the [`map::Mapper`] trait, the 2D mapper ([`map::MapBuilder`]) and the map's
//!   versioned data model ([`map::ContourMap`]); [`map3d`]: the 3D map (`haptimap.map3d`), a
//!   sweep's mapper, the fusion of sweeps, its evaluation against a [`map3d::SurfaceTruth`];
//! - [`scene`]: the table and objects (the paper's three built in, or JSON files), their
//!   materials, and the ground-truth surface; [`control`]: the FRI-shaped
//!   [`control::Controller`] trait, the force law of eq. (3), [`control::method1`] (§III),
//!   [`control::method2`] (§IV), our [`control::method3`], and the safety wrapper;
//! - [`sim`]: the Cartesian-impedance plant of eq. (1), roller contacts through parry2d, the
//!   sensor model with seeded noise — a [`robot::Robot`]; [`scene3d`]: 3D scenes
//!   (`haptimap.scene3d`: boxes, prisms, convex hulls, cylinders, spheres, STL/OBJ meshes), their
//!   solids and their true surface; [`sim3d`]: the same plant in 3D with a ball or a roller,
//!   parry3d contacts, a 6-axis sensor;
//! - [`log`]: logs as bytes — the damage-tolerant MCAP reader of files and rosbag2 folders
//!   ([`log::rosbag2`]), one JSON-MCAP writer core ([`log::mcap_json`], with the Foxglove
//!   messages of [`log::foxglove`]) under the run's log ([`log::writer`]) and the scan's, the
//!   ROS 2 bag writer
//!   ([`log::ros2_log`]), CSV, ROS 2 messages and CDR ([`log::ros2`]); nothing of who ran;
//! - [`ingest`]: a log as a sample stream — decoding, pairing with poses or a TF tree
//!   ([`ingest::pairing`], [`ingest::tf`]), corrections from what the data say
//!   ([`ingest::calibrate`]); a log's cycles for a replay;
//! - [`explore`]: the runner that drives any robot with a controller, its stop rules and force
//!   metrics (it names no simulator); [`config`]: the run configuration
//!   ([`config::RunConfig`]), validated once, its task and its log's header;
//! - [`eval`]: a map's errors and corner matches against a ground truth; [`plot`]: plotters
//!   figures (force vs time, surface z vs x, Table I) as SVG and PNG, with a bundled font;
//!   [`export`]: a map to SVG, GeoJSON, CSV, DXF R12 or JSON files for other tools;
//!   [`export3d`]: a 3D map to PLY, OBJ, STL, SVG, GeoJSON, DXF or JSON; [`plot3d`]: a 3D map's
//!   contour plot and surface view;
//! - [`view`]: the live view, a Foxglove WebSocket server fed by a log writer's
//!   [`log::mcap_json::Tap`];
//! - [`session`]: one run built from a configuration, explored, mapped, logged, written and
//!   evaluated; a log replayed through a fresh controller; [`scan`]: a 3D scan — its sweeps (in
//!   parallel), the moves between them, the fused map, its log, offline mapping; [`reproduce`]:
//!   the paper's Table I — six runs, figure, metrics, claims; [`sweep`]: batches of runs over
//!   scenes × methods × speeds × seeds × noise, sharded, merged, tabulated; [`live`]: a real
//!   arm through ROS 2 — [`live::LiveRobot`], the third [`robot::Robot`], over a small bus
//!   (DDS, or in process), its safety rules and phases, and the simulator served as an arm.
//!
//! ## Running an exploration
//! ```
//! use haptimap::{config::RunConfig, control::Method, explore, scene::builtin, session};
//!
//! let mut cfg = RunConfig::new(builtin::triangle(), Method::M2);
//! cfg.max_time = 2.0; // a short run for the example
//! let outcome = session::simulate(&cfg, &mut [], &mut explore::Quiet).unwrap();
//! assert!(outcome.sim_time <= 2.0 + 1e-9);
//! ```
//!
//! ## Mapping a recorded log
//! ```no_run
//! use haptimap::ingest::{map_log, own_map_params, LogOptions, LogSummary};
//! use haptimap::map::{MapBuilder, Source};
//!
//! // A haptimap log needs no options; a ROS 2 bag may want topics, frames, a roller offset.
//! let make = |info: &LogSummary| MapBuilder::new(&info.tool, info.plane, own_map_params(info));
//! let (summary, mapper) = map_log("logs/stool-m1.mcap".as_ref(), &LogOptions::default(), make)?;
//! let map = mapper.expect("the log has samples").finish(Source::new("log"));
//! println!("{} samples, {} corners", summary.samples, map.discontinuities.len());
//! std::fs::write("stool-m1.json", map.to_json())?;
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! ## Mapping your own data
//! ```
//! use haptimap::map::{MapBuilder, MapParams, Source};
//! use haptimap::math::{Isometry3, Vector3, Wrench6};
//! use haptimap::robot::{Plane, Sample, Tool};
//!
//! // A roller rolling along a table at z = 0, pressed with 10 N: the sensor 0.12 m above it.
//! let mut mapper = MapBuilder::new(&Tool::default(), Plane::Xz, MapParams::default());
//! for k in 0..2000u64 {
//!     let x = k as f64 * 8e-5;
//!     mapper.push(&Sample {
//!         t_ns: k * 4_000_000,
//!         pose: Isometry3::translation(x, 0.0, 0.12),
//!         wrench: Wrench6::new(Vector3::new(0.0, 0.0, 10.0), Vector3::zeros()),
//!     });
//! }
//! let map = mapper.finish(Source::new("log"));
//! assert!(map.polyline.len() >= 2 && map.discontinuities.is_empty());
//! assert!(map.polyline.iter().all(|p| p[1].abs() < 1e-9), "the table is flat at z = 0");
//! ```
#![warn(missing_docs)]

pub mod config;
pub mod control;
pub mod error;
pub mod eval;
pub mod explore;
pub mod export;
pub mod export3d;
pub mod geometry;
pub mod ingest;
pub mod input;
pub mod live;
pub mod log;
pub mod map;
pub mod map3d;
pub mod math;
pub mod output;
pub mod plot;
pub mod plot3d;
pub mod record;
pub mod reproduce;
pub mod robot;
pub mod scan;
pub mod scene;
pub mod scene3d;
pub mod session;
pub mod sim;
pub mod sim3d;
pub mod sweep;
pub mod view;

pub use error::{Error, Result};
