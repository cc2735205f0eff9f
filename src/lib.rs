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
//! Scene ─► Simulator ──Observation──► Controller ──Command──► Simulator        (explore)
//!               └──Record{Sample}──► sinks: MapSink (mapper) | McapLog | CSV log
//! MCAP log / ROS 2 bag ──log::reader──► log::source ──Sample──► MapSink           (map)
//! Sample stream ──► MapBuilder ──► ContourMap ──► export (json, svg, geojson, csv, dxf)
//!                                            ├──► plot (force and surface profiles)
//!                                            └──► eval (against a ground truth)
//! six explore runs ──► reproduce ──► Table I figure, metrics, claims         (reproduce)
//! ```
//! - [`scene`]: the table and objects (the paper's three built in, or JSON files), their
//!   materials, and the ground-truth surface.
//! - [`sim`]: the Cartesian-impedance plant of eq. (1), roller contacts through parry2d, the
//!   sensor model with seeded noise.
//! - [`control`]: the FRI-shaped [`control::Controller`] trait, the force law of eq. (3),
//!   [`control::method1`] (§III) and [`control::method2`] (§IV), and the safety wrapper.
//! - [`explore`]: the runner that wires them, its stop conditions, metrics and sinks.
//! - [`map`]: the mapper — sample stream to contour map with convex and concave corners — and
//!   the map's versioned data model ([`map::ContourMap`]).
//! - [`eval`]: a map's errors and corner matches against a ground truth.
//! - [`log`]: MCAP logs — the Foxglove-ready writer, a reader that survives damage, and the
//!   sample stream of a log (haptimap's own, or a ROS 2 bag through [`log::ros2`]).
//! - [`export`]: a map to SVG, GeoJSON, CSV, DXF R12 or JSON files for other tools.
//! - [`plot`]: plotters figures (force vs time, surface z vs x, Table I) as SVG and PNG, with a
//!   bundled font.
//! - [`reproduce`]: the paper's Table I — six runs, figure, metrics, claims.
//! - [`math`], [`tool`], [`sample`]: the shared vocabulary (plane vectors, wrenches, the tool's
//!   geometry, the sample stream a real robot gives).
//!
//! ## Running an exploration
//! ```
//! use haptimap::{control::Method, explore, scene::builtin};
//!
//! let mut cfg = explore::RunConfig::new(builtin::triangle(), Method::M2);
//! cfg.max_time = 2.0; // a short run for the example
//! let outcome = explore::run(&cfg, &mut [], &mut explore::Quiet).unwrap();
//! assert!(outcome.sim_time <= 2.0 + 1e-9);
//! ```
//!
//! ## Mapping a recorded log
//! ```no_run
//! use haptimap::log::source::{map_log, LogOptions};
//! use haptimap::map::Source;
//!
//! // A haptimap log needs no options; a ROS 2 bag may want topics, frames, a roller offset.
//! let (summary, mapper) = map_log("logs/stool-m1.mcap".as_ref(), &LogOptions::default())?;
//! let source = Source::new("log");
//! let map = mapper.expect("the log has samples").builder.finish(source);
//! println!("{} samples, {} corners", summary.samples, map.discontinuities.len());
//! std::fs::write("stool-m1.json", map.to_json())?;
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
#![warn(missing_docs)]

pub mod control;
pub mod error;
pub mod eval;
pub mod explore;
pub mod export;
pub mod log;
pub mod map;
pub mod math;
pub mod output;
pub mod plot;
pub mod reproduce;
pub mod sample;
pub mod scene;
pub mod sim;
pub mod tool;

pub use error::{Error, Result};
