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
//!               └──Record{Sample}──► sinks: MapSink (mapper) | CSV log
//! Sample stream ──► MapBuilder ──► ContourMap ──► export (json, svg, geojson, csv, dxf)
//!                                            ├──► plot (force and surface profiles)
//!                                            └──► eval (against a ground truth)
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
//! - [`export`]: a map to SVG, GeoJSON, CSV, DXF R12 or JSON files for other tools.
//! - [`plot`]: plotters figures (force vs time, surface z vs x) as SVG and PNG, with a bundled font.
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
pub mod sample;
pub mod scene;
pub mod sim;
pub mod tool;

pub use error::{Error, Result};
