//! Recording a run as an MCAP log that Foxglove opens and plots.
//!
//! Chunked (256 KiB), zstd-compressed, with chunk CRCs, message and chunk indexes and a summary
//! (the `mcap` crate's writer, single-threaded so that the bytes are the same on every machine).
//! Messages are JSON with `jsonschema` schemas; the Foxglove ones are the official schemas
//! (`schemas/`, copied from foxglove-sdk), with the official field names:
//!
//! | topic | schema | rate |
//! | --- | --- | --- |
//! | `/ft_sensor/wrench` | `haptimap.WrenchStamped` (ours, WrenchStamped-shaped) | each fresh sensor sample |
//! | `/tool/pose` | `foxglove.PoseInFrame` | each control cycle |
//! | `/tf` | `foxglove.FrameTransform` (world → ft_sensor) | each control cycle |
//! | `/controller/state` | `haptimap.ControllerState` (ours) | each control cycle |
//! | `/map/scene` | `foxglove.SceneUpdate`: the roller, the measured force as an arrow at the contact and at the sensor (100 N/m, labelled), the growing contour | 10 Hz |
//! | `/map/full` | `foxglove.SceneUpdate`: the objects, the whole contour, the corners labelled | 1 Hz, at each new corner and at the end |
//! | `/log` | `foxglove.Log`: the start, each corner found, how the run ended | at the events |
//!
//! `/map/full` holds the whole picture in each message, so that a player that seeks (and shows
//! each topic's last message before the seek point) shows the objects and the map so far.
//!
//! A metadata record `haptimap.run` written first carries what offline mapping needs (format,
//! tool, rates, scene, method, the whole run configuration, the mapper's settings, seed,
//! version), so `haptimap map run.mcap` needs no flags; `haptimap.outcome` at the end says how the
//! run ended. Log time (and every message's `timestamp`) is the run's time from a fixed epoch,
//! [`LOG_EPOCH_NS`] (2026-01-01T00:00:00Z, so that players show a date and the bytes stay the
//! same from run to run), which the metadata's `start_time_ns` gives. The file is written to a
//! temporary name and renamed when the log is finished, also when a run aborts or is
//! interrupted; a process that dies leaves no half-written log.

use super::foxglove::{
    color, entity, entity_with_texts, force_arrow, line, log_line, msg, v3, Level, IDENTITY,
};
pub use super::foxglove::{SCHEMAS, SENSOR_FRAME, WORLD_FRAME};
use super::mcap_json::JsonMcap;
pub use super::mcap_json::LOG_EPOCH_NS;
use crate::error::{Error, Result};
use crate::map::{CornerKind, Preview};
use crate::math::Point;
use crate::output::Staged;
use crate::record::{Outcome, Record};
use crate::robot::{Plane, Tool};
use serde_json::{json, Value};
use std::collections::BTreeMap;
use std::path::Path;

/// The format name in the `haptimap.run` metadata.
pub const LOG_FORMAT: &str = "haptimap.log";
/// Its version.
pub const LOG_VERSION: u32 = 1;
/// The metadata record that describes a run.
pub const RUN_METADATA: &str = "haptimap.run";
/// The metadata record that says how a run ended.
pub const OUTCOME_METADATA: &str = "haptimap.outcome";
/// The format name in a scan log's `haptimap.scan` metadata.
pub const SCAN_FORMAT: &str = "haptimap.scan";
/// Its version.
pub const SCAN_VERSION: u32 = 1;
/// The metadata record of a scan's log.
pub const SCAN_METADATA: &str = "haptimap.scan";
/// Topics of a haptimap log.
pub mod topics {
    /// The sensor's wrench.
    pub const WRENCH: &str = "/ft_sensor/wrench";
    /// The sensor origin's pose.
    pub const POSE: &str = "/tool/pose";
    /// The world → ft_sensor transform.
    pub const TF: &str = "/tf";
    /// The controller's state.
    pub const STATE: &str = "/controller/state";
    /// The roller, the force and the growing contour, as a 3D scene.
    pub const SCENE: &str = "/map/scene";
    /// The whole picture (objects, contour, corners), each message complete.
    pub const FULL: &str = "/map/full";
    /// Events, as log lines.
    pub const LOG: &str = "/log";
}

/// The channels: (topic, index into [`SCHEMAS`]); a message's channel is its index here.
const CHANNELS: [(&str, usize); 7] = [
    (topics::WRENCH, 0),
    (topics::POSE, 1),
    (topics::TF, 2),
    (topics::STATE, 3),
    (topics::SCENE, 4),
    (topics::FULL, 4),
    (topics::LOG, 5),
];
const SCENE: usize = 4;
const FULL: usize = 5;
const LOG: usize = 6;

/// Simulated time between scene updates \[ns\] (10 Hz).
const SCENE_PERIOD_NS: u64 = 100_000_000;
/// Simulated time between whole-picture updates \[ns\] (1 Hz).
const FULL_PERIOD_NS: u64 = 1_000_000_000;

/// Contact points per contour entity of the scene (older entities stay as they are).
const CONTOUR_BLOCK: usize = 200;

/// An MCAP log being written.
pub struct McapLog {
    out: JsonMcap,
    ids: [u16; 7],
    next_scene_ns: u64,
    next_full_ns: u64,
    contour_block: usize,
    kept_generation: u32,
    events: usize,
    /// The scene's solids, as line strips (sent in each whole-picture update).
    solids: Vec<msg::Line>,
    /// The corners said on `/log` so far: (kind, position).
    said: Vec<(CornerKind, [f64; 2])>,
    /// The last cycle's time \[ns\].
    last_ns: u64,
    tool: Tool,
}

/// What a run's log says of the run before its first cycle: everything a log writer needs of
/// the run, made by whoever knows the run (`crate::config::RunConfig::log_header`), so that the
/// writers need nothing of the configuration or the scene.
#[derive(Clone, Debug, PartialEq)]
pub struct RunHeader {
    /// The `haptimap.run` metadata record: what offline mapping needs (the format, the tool,
    /// rates, scene, method, seed, the whole configuration as JSON, the mapper's settings, the
    /// topics, the log's start time).
    pub metadata: BTreeMap<String, String>,
    /// The tool: drawn in the scene, and for the plane's view of the samples.
    pub tool: Tool,
    /// The scene's solids as closed outlines in the motion plane (x, z), drawn in every
    /// whole-picture update.
    pub outlines: Vec<Vec<Point>>,
    /// The first line on `/log`: what the run is.
    pub start: String,
}

impl McapLog {
    /// Starts the log of the run `header` describes at `path`: its metadata, then the line that
    /// says what the run is.
    ///
    /// # Errors
    /// [`Error::Io`] when the file cannot be made.
    pub fn create(path: &Path, header: &RunHeader) -> Result<Self> {
        Self::create_tapped(path, header, None)
    }

    /// [`McapLog::create`] with a second reader of everything written, as it is written (a live
    /// view).
    ///
    /// # Errors
    /// [`Error::Io`] when the file cannot be made.
    pub fn create_tapped(
        path: &Path,
        header: &RunHeader,
        tap: Option<Box<dyn super::mcap_json::Tap>>,
    ) -> Result<Self> {
        let mut out = JsonMcap::create(path)?;
        if let Some(t) = tap {
            out.set_tap(t);
        }
        let mut schemas = [0u16; 6];
        for (k, (name, text)) in SCHEMAS.iter().enumerate() {
            schemas[k] = out.schema(name, text)?;
        }
        let mut ids = [0u16; 7];
        for (k, (topic, schema)) in CHANNELS.iter().enumerate() {
            ids[k] = out.channel(schemas[*schema], topic)?;
        }
        out.metadata(RUN_METADATA, header.metadata.clone())?;
        // The scene's solids, sent in each whole-picture update.
        let solids: Vec<msg::Line> = header
            .outlines
            .iter()
            .map(|s| line(1, s.iter().copied(), 0.001, color(0.6, 0.6, 0.6, 1.0)))
            .collect();
        let mut log = McapLog {
            out,
            ids,
            next_scene_ns: 0,
            next_full_ns: 0,
            contour_block: 0,
            kept_generation: 0,
            events: usize::MAX,
            solids,
            said: Vec::new(),
            last_ns: 0,
            tool: header.tool,
        };
        log.say(0, Level::Info, &header.start)?;
        Ok(log)
    }

    /// A `foxglove.Log` line on `/log`.
    fn say(&mut self, t_ns: u64, level: Level, message: &str) -> Result<()> {
        self.write(LOG, t_ns, &log_line(t_ns, level, message))
    }

    /// The whole picture on `/map/full`: the objects, the contour so far, the corners labelled.
    fn full_update(
        &mut self,
        t_ns: u64,
        map: &dyn Preview,
        corners: &[crate::map::Discontinuity],
    ) -> Result<()> {
        let contour = map.contour(0, map.points());
        let mut entities = vec![
            entity(t_ns, "scene", self.solids.clone(), vec![], vec![]),
            entity(
                t_ns,
                "contour",
                vec![line(0, contour, 0.0015, color(0.1, 0.6, 0.2, 1.0))],
                vec![],
                vec![],
            ),
        ];
        let (spheres, texts): (Vec<Value>, Vec<Value>) = corners
            .iter()
            .map(|d| {
                let c = match d.kind {
                    CornerKind::Convex => color(0.85, 0.1, 0.1, 1.0),
                    CornerKind::Concave => color(0.1, 0.3, 0.9, 1.0),
                };
                let at = v3(d.position[0], 0.0, d.position[1]);
                let sphere = json!({
                    "pose": { "position": at, "orientation": IDENTITY() },
                    "size": v3(0.006, 0.006, 0.006),
                    "color": c
                });
                // The label above the corner, facing the camera.
                let text = json!({
                    "pose": { "position": v3(d.position[0], 0.0, d.position[1] + 0.012), "orientation": IDENTITY() },
                    "billboard": true,
                    "font_size": 14.0,
                    "scale_invariant": true,
                    "color": c,
                    "text": format!("{} {:.1}°", d.kind.as_str(), d.turn_deg.abs())
                });
                (sphere, text)
            })
            .unzip();
        entities.push(entity_with_texts(t_ns, "corners", vec![], spheres, vec![], texts));
        self.write(FULL, t_ns, &msg::SceneUpdate { deletions: msg::NONE, entities })
    }

    fn write(&mut self, k: usize, t_ns: u64, v: &impl serde::Serialize) -> Result<()> {
        self.out.write(self.ids[k], t_ns, v)
    }

    /// Records one control cycle; `map` is a preview of the run's map, for the scene's growing
    /// contour.
    ///
    /// # Errors
    /// [`Error::Io`] when writing fails.
    pub fn record(&mut self, rec: &Record, map: &dyn Preview) -> Result<()> {
        use msg::{Quat, Time, V3};
        if let Some(what) = rec.non_finite() {
            let what = format!("{what} at t = {:.3} s", rec.sample.t());
            return Err(Error::NonFinite { path: self.out.path().to_path_buf(), what });
        }
        let s = &rec.sample;
        let t = s.t_ns;
        let v3 = |v: &crate::math::Vector3| V3 { x: v.x, y: v.y, z: v.z };
        if rec.fresh {
            let w = &s.wrench;
            let m = msg::Wrench {
                timestamp: Time::of(t),
                frame_id: SENSOR_FRAME,
                force: v3(&w.force),
                torque: v3(&w.torque),
            };
            self.write(0, t, &m)?;
        }
        let q = s.pose.rotation.coords;
        let rotation = || Quat { x: q.x, y: q.y, z: q.z, w: q.w };
        let position = v3(&s.pose.translation.vector);
        let pose = msg::PoseInFrame {
            timestamp: Time::of(t),
            frame_id: WORLD_FRAME,
            pose: msg::Pose { position, orientation: rotation() },
        };
        self.write(1, t, &pose)?;
        let tf = msg::FrameTransform {
            timestamp: Time::of(t),
            parent_frame_id: WORLD_FRAME,
            child_frame_id: SENSOR_FRAME,
            translation: v3(&s.pose.translation.vector),
            rotation: rotation(),
        };
        self.write(2, t, &tf)?;
        let st = &rec.state;
        let c = &rec.command;
        let state = msg::ControllerState {
            timestamp: Time::of(t),
            method: st.method.as_str(),
            alpha: st.alpha,
            beta: st.beta,
            psi: st.psi,
            mode: st.mode.as_str(),
            setpoint: v3(&c.setpoint.translation.vector),
            command_force: v3(&c.wrench.force),
            normal_force: st.normal_force,
            in_contact: st.in_contact,
        };
        self.write(3, t, &state)?;
        self.last_ns = t;
        if t >= self.next_scene_ns {
            self.next_scene_ns = t + SCENE_PERIOD_NS;
            let update = self.scene_update(rec, map);
            self.write(SCENE, t, &update)?;
        }
        // A corner event closed: the corners as they stand; the new ones said.
        let events = map.events();
        let mut corners = None;
        if events != self.events {
            self.events = events;
            let now = map.corners();
            for d in &now {
                let known = self.said.iter().any(|(k, p)| {
                    *k == d.kind
                        && (p[0] - d.position[0]).hypot(p[1] - d.position[1]) < 2.0 * self.tool.radius
                });
                if !known {
                    self.said.push((d.kind, d.position));
                    let line = format!(
                        "{} corner, turn {:+.1}°, at ({:.4}, {:.4}) m",
                        d.kind.as_str(),
                        d.turn_deg,
                        d.position[0],
                        d.position[1]
                    );
                    self.say(t, Level::Info, &line)?;
                    self.next_full_ns = t;
                }
            }
            corners = Some(now);
        }
        if t >= self.next_full_ns {
            self.next_full_ns = t + FULL_PERIOD_NS;
            let corners = corners.unwrap_or_else(|| map.corners());
            self.full_update(t, map, &corners)?;
        }
        Ok(())
    }

    /// The scene update: the tail of the contour, the roller, the force arrows at the contact
    /// and at the sensor.
    fn scene_update(&mut self, rec: &Record, map: &dyn Preview) -> msg::SceneUpdate {
        let t = rec.sample.t_ns;
        let n = map.points();
        let mut entities = Vec::new();
        if map.generation() != self.kept_generation {
            // The mapper thinned its samples: draw the contour again from the first block.
            self.kept_generation = map.generation();
            self.contour_block = 0;
        }
        // Contour blocks: finished blocks stay; the current one is replaced.
        let green = color(0.1, 0.6, 0.2, 1.0);
        while self.contour_block * CONTOUR_BLOCK < n {
            let from = self.contour_block * CONTOUR_BLOCK;
            let to = (from + CONTOUR_BLOCK + 1).min(n);
            let pts = map.contour(from, to);
            let id = format!("contour-{}", self.contour_block);
            entities.push(entity(t, &id, vec![line(0, pts, 0.0015, green.clone())], vec![], vec![]));
            if to - from <= CONTOUR_BLOCK {
                break;
            }
            self.contour_block += 1;
        }
        // The roller, and the measured force drawn twice, 1 cm per newton: at the contact (the
        // roller's rim opposite the force) and at the sensor, each labelled with its size.
        let seen = Plane::Xz.sample(&rec.sample, &self.tool);
        let axis = seen.axis();
        let r = self.tool.radius;
        let circle = (0..=24).map(|k| axis + crate::math::unit(k as f64 * std::f64::consts::TAU / 24.0) * r);
        let f = seen.wrench.force;
        let (mut arrows, mut texts) = (Vec::new(), Vec::new());
        if f.norm() > 0.1 {
            let contact = axis - f.normalize() * r;
            let force = [f.x, 0.0, f.y];
            let sensor = seen.position;
            for (at, what, c) in [
                (contact, "contact force", color(0.9, 0.4, 0.0, 1.0)),
                (sensor, "sensor force", color(0.55, 0.2, 0.7, 1.0)),
            ] {
                if let Some((a, t)) = force_arrow([at.x, 0.0, at.y], force, what, c) {
                    arrows.push(a);
                    texts.push(t);
                }
            }
        }
        entities.push(entity_with_texts(
            t,
            "roller",
            vec![line(0, circle, 0.001, color(0.2, 0.2, 0.8, 1.0))],
            vec![],
            arrows,
            texts,
        ));
        msg::SceneUpdate { deletions: msg::NONE, entities }
    }

    /// Ends the log: the `haptimap.outcome` metadata and the summary, written and synced but
    /// not yet renamed into place ([`Staged::commit`]).
    ///
    /// # Errors
    /// [`Error::Io`] when writing fails.
    pub fn finish(&mut self, outcome: &Outcome, map: &dyn Preview) -> Result<Staged> {
        if self.out.is_open() {
            let t = self.last_ns;
            let corners = map.corners();
            self.full_update(t, map, &corners)?;
            let (level, line) = match outcome.stop.abort_reason() {
                None => (
                    Level::Info,
                    format!("reached the goal after {:.3} s: {} corners", outcome.sim_time, corners.len()),
                ),
                Some(why) if outcome.completed => {
                    (Level::Warning, format!("ended after {:.3} s: {why}", outcome.sim_time))
                }
                Some(why) => (Level::Error, format!("aborted after {:.3} s: {why}", outcome.sim_time)),
            };
            self.say(t, level, &line)?;
        }
        let mut meta = BTreeMap::new();
        meta.insert("completed".to_string(), outcome.completed.to_string());
        meta.insert("abort_reason".to_string(), outcome.stop.abort_reason().unwrap_or_default());
        meta.insert("sim_time_s".to_string(), outcome.sim_time.to_string());
        meta.insert("cycles".to_string(), outcome.cycles.to_string());
        self.out.metadata(OUTCOME_METADATA, meta)?;
        self.out.finish()
    }

    /// Drops the log unfinished: its temporary file goes, the file at its path stays as it was.
    pub fn abort(&mut self) {
        self.out.abort();
    }
}

/// A run's log being written, in one of the formats ([`McapLog`], or
/// [`super::ros2_log::Ros2Log`]).
pub trait RunLog: Send {
    /// Records one control cycle; `map` is a preview of the run's map.
    ///
    /// # Errors
    /// [`Error::Io`] when writing fails; [`Error::NonFinite`] for a value that is not a number.
    fn record(&mut self, rec: &Record, map: &dyn Preview) -> Result<()>;
    /// Ends the log: its files written and synced, waiting to be renamed into place.
    ///
    /// # Errors
    /// [`Error::Io`] when writing fails.
    fn finish(&mut self, outcome: &Outcome, map: &dyn Preview) -> Result<crate::output::Batch>;
    /// Drops the log unfinished: nothing of it is left, the files at its paths stay as they were.
    fn abort(&mut self);
}

impl RunLog for McapLog {
    fn record(&mut self, rec: &Record, map: &dyn Preview) -> Result<()> {
        McapLog::record(self, rec, map)
    }
    fn finish(&mut self, outcome: &Outcome, map: &dyn Preview) -> Result<crate::output::Batch> {
        let mut b = crate::output::Batch::new();
        b.push(McapLog::finish(self, outcome, map)?);
        Ok(b)
    }
    fn abort(&mut self) {
        McapLog::abort(self);
    }
}
