//! The run configuration: everything an `explore` run needs — scene, tool, simulated robot and
//! sensor, controller, limits, seed — validated once and written into the run's log, so that
//! `haptimap map run.mcap` needs nothing else. It sits above the runner ([`crate::explore`]),
//! whose [`Task`] it makes ([`RunConfig::task`]), and above the logs, which record it as
//! the JSON text the session hands them: neither needs to know it.

use crate::control::{ControlParams, M1Direction, Method, MotionProfile, ProfileKind, SafetyLimits};
use crate::error::{Error, Result};
use crate::explore::{Task, Workspace};
use crate::log::writer::{topics, RunHeader, LOG_EPOCH_NS, LOG_FORMAT, LOG_VERSION};
use crate::map::MapParams;
use crate::robot::Tool;
use crate::scene::Scene;
use crate::sim::{NoisePreset, SimParams, PLANE};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// A setting's documented range: from `lo` (excluded when `open_lo`) to `hi`, in `unit`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Range {
    /// The lowest value.
    pub lo: f64,
    /// The highest value.
    pub hi: f64,
    /// Whether `lo` itself is excluded.
    pub open_lo: bool,
    /// The unit, for messages.
    pub unit: &'static str,
}

impl Range {
    /// `v` when it is finite and in the range.
    ///
    /// # Errors
    /// A message that gives the range, e.g. `0.3 is out of range: (0, 0.25] m/s`.
    pub fn check(&self, v: f64) -> std::result::Result<f64, String> {
        let low_ok = if self.open_lo { v > self.lo } else { v >= self.lo };
        if !v.is_finite() || !low_ok || v > self.hi {
            let open = if self.open_lo { "(" } else { "[" };
            return Err(format!("{v} is out of range: {open}{}, {}] {}", self.lo, self.hi, self.unit));
        }
        Ok(v)
    }
}

/// The speed along the surface: (0, 0.25] m/s, the set-point speed limit.
pub const SPEED: Range = Range { lo: 0.0, hi: 0.25, open_lo: true, unit: "m/s" };
/// The desired normal force: [0.5, 50] N.
pub const FORCE: Range = Range { lo: 0.5, hi: 50.0, open_lo: false, unit: "N" };
/// A duration given on the command line or in a plan (a time limit): (0, 3600] s.
pub const DURATION: Range = Range { lo: 0.0, hi: 3600.0, open_lo: true, unit: "s" };

/// How far beyond the table's ends the workspace of a simulated run reaches \[m\].
pub const TABLE_REACH: f64 = 0.5;
/// Below the lowest solid by this much, the roller has left the scene \[m\].
pub const FALL_LIMIT: f64 = 0.2;

/// The few settings a run is chosen by (the flags of `haptimap explore`, the axes of a sweep);
/// with a scene they make a [`RunConfig`] ([`RunSettings::config`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RunSettings {
    /// The controller (default m1).
    pub method: Method,
    /// Seed of every random stream (default 0).
    pub seed: u64,
    /// Speed along the surface \[m/s\] (default 0.02).
    pub speed: f64,
    /// Desired normal force \[N\] (default 10); the safety limits scale with it.
    pub force: f64,
    /// The sensor preset (default none).
    pub noise: NoisePreset,
    /// Longest simulated time \[s\] (default 300).
    pub max_time: f64,
    /// Constant speed or the paper's sinusoid (default constant).
    pub profile: ProfileKind,
    /// The sinusoid's forward half-wave \[s\] (default 300).
    pub sine_duration: f64,
    /// Method 1's direction law (default paper).
    pub m1_direction: M1Direction,
}

impl Default for RunSettings {
    fn default() -> Self {
        RunSettings {
            method: Method::M1,
            seed: 0,
            speed: 0.02,
            force: 10.0,
            noise: NoisePreset::None,
            max_time: 300.0,
            profile: ProfileKind::Constant,
            sine_duration: 300.0,
            m1_direction: M1Direction::Paper,
        }
    }
}

impl RunSettings {
    /// The validated configuration of a run of `scene` with these settings.
    ///
    /// # Errors
    /// [`Error::ConfigInvalid`] or [`Error::SceneInvalid`] naming the setting.
    pub fn config(&self, scene: Scene) -> Result<RunConfig> {
        let mut cfg = RunConfig::new(scene, self.method).with_noise(self.noise);
        cfg.seed = self.seed;
        cfg.max_time = self.max_time;
        cfg.control.force = self.force;
        cfg.control.safety = SafetyLimits::for_force(self.force);
        cfg.control.profile = match self.profile {
            ProfileKind::Sine => MotionProfile::sinusoid(self.speed, cfg.control.dt(), self.sine_duration),
            ProfileKind::Constant => MotionProfile::constant(self.speed),
        };
        cfg.control.m1.direction = self.m1_direction;
        cfg.validate()?;
        Ok(cfg)
    }
}

/// Everything a run needs, validated once; written into logs so a run can be mapped offline.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunConfig {
    /// The scene.
    pub scene: Scene,
    /// The tool.
    pub tool: Tool,
    /// Robot and sensor simulation.
    pub sim: SimParams,
    /// The controller.
    pub control: ControlParams,
    /// Which sensor preset `sim.sensor` came from (for the record).
    pub noise: NoisePreset,
    /// Longest simulated time \[s\] (default 300).
    pub max_time: f64,
    /// Seed of every random stream of the run.
    pub seed: u64,
}

impl RunConfig {
    /// The default run of `scene` with `method`: no noise, seed 0.
    pub fn new(scene: Scene, method: Method) -> Self {
        RunConfig {
            scene,
            tool: Tool::default(),
            sim: SimParams::default(),
            control: ControlParams { method, ..Default::default() },
            noise: NoisePreset::None,
            max_time: 300.0,
            seed: 0,
        }
    }

    /// Sets the sensor preset.
    pub fn with_noise(mut self, noise: NoisePreset) -> Self {
        self.noise = noise;
        self.sim.sensor = noise.params();
        self
    }

    /// The mapper's settings for a run of this configuration: the defaults, with the mass below
    /// the sensor whose inertia comes off the wrench (the simulated tool's).
    pub fn map_params(&self) -> crate::map::MapParams {
        crate::map::MapParams { tool_mass: self.sim.tool_mass, ..Default::default() }
    }

    /// The `source` block of a map made online from this run.
    pub fn map_source(&self) -> crate::map::Source {
        crate::map::Source {
            kind: "simulation".into(),
            scene: Some(self.scene.name.clone()),
            log: None,
            method: Some(self.control.method.as_str().into()),
            settings: serde_json::json!({
                "seed": self.seed,
                "noise": self.noise.as_str(),
                "speed": self.control.profile.speed(self.control.dt()),
                "force": self.control.force,
                "max_time": self.max_time,
                "m1_direction": self.control.m1.direction,
            }),
        }
    }

    /// The task of a simulated run of this configuration: from the scene's start to its goal,
    /// over its table, in the simulator's plane.
    pub fn task(&self) -> Task {
        let scene = &self.scene;
        Task {
            tool: self.tool,
            plane: PLANE,
            start_x: scene.start_x,
            goal_x: scene.goal_x,
            workspace: Workspace {
                x_min: scene.table.x_min - TABLE_REACH,
                x_max: scene.table.x_max + TABLE_REACH,
                z_min: lowest_z(scene) - FALL_LIMIT,
            },
            max_time: self.max_time,
            desired_force: self.control.force,
            contact_on: self.control.contact_on,
            contact_off: self.control.contact_off,
        }
    }

    /// The `haptimap.run` metadata of a run of this configuration with the mapper's settings
    /// `map`: what offline mapping needs (the format, the tool, rates, scene, method, seed, the
    /// whole configuration, the mapper's settings, the topics, the log's start time).
    pub fn run_metadata(&self, map: &MapParams) -> BTreeMap<String, String> {
        let mut meta = BTreeMap::new();
        let put = |m: &mut BTreeMap<String, String>, k: &str, v: String| m.insert(k.to_string(), v);
        put(&mut meta, "format", LOG_FORMAT.into());
        put(&mut meta, "format_version", LOG_VERSION.to_string());
        put(&mut meta, "haptimap_version", env!("CARGO_PKG_VERSION").into());
        put(&mut meta, "scene", self.scene.name.clone());
        put(&mut meta, "method", self.control.method.as_str().into());
        put(&mut meta, "seed", self.seed.to_string());
        put(&mut meta, "noise", self.noise.as_str().into());
        put(&mut meta, "control_rate_hz", self.control.rate_hz.to_string());
        put(&mut meta, "physics_rate_hz", self.sim.physics_hz.to_string());
        put(&mut meta, "tool", serde_json::to_string(&self.tool).expect("serialises"));
        put(&mut meta, "map_params", serde_json::to_string(map).expect("serialises"));
        put(&mut meta, "config", serde_json::to_string(self).expect("serialises"));
        put(&mut meta, "start_time_ns", LOG_EPOCH_NS.to_string());
        put(&mut meta, "wrench_topic", topics::WRENCH.into());
        put(&mut meta, "pose_topic", topics::POSE.into());
        put(&mut meta, "wrench_convention", "env-on-tool".into());
        put(
            &mut meta,
            "wrench_frame",
            "sensor frame; its orientation is the pose's (identity in simulation)".into(),
        );
        put(&mut meta, "plane", "xz".into());
        meta
    }

    /// What the log of a run of this configuration says before its first cycle: the
    /// [`RunConfig::run_metadata`], the tool, the scene's outlines, the first line.
    pub fn log_header(&self, map: &MapParams) -> RunHeader {
        let start = format!(
            "explore `{}` with {} at {} m/s, {} N, noise {}, seed {}",
            self.scene.name,
            self.control.method.as_str(),
            self.control.profile.speed(1.0 / self.control.rate_hz),
            self.control.force,
            self.noise.as_str(),
            self.seed
        );
        RunHeader {
            metadata: self.run_metadata(map),
            tool: self.tool,
            outlines: self.scene.solids().into_iter().map(|s| s.polygon).collect(),
            start,
        }
    }

    /// Checks every setting.
    ///
    /// # Errors
    /// [`Error::ConfigInvalid`] or [`Error::SceneInvalid`] naming the setting.
    pub fn validate(&self) -> Result<()> {
        crate::scene::file::validate(&self.scene, &self.scene.name)?;
        self.control.validate()?;
        self.sim.validate(self.control.rate_hz)?;
        self.tool.validate()?;
        if !(self.max_time.is_finite() && self.max_time > 0.0 && self.max_time <= 86_400.0) {
            return Err(Error::config("max_time", format!("must be positive, got {}", self.max_time)));
        }
        Ok(())
    }
}

/// The lowest point of a scene: the floor below its cliff, or its lowest vertex \[m\].
fn lowest_z(scene: &Scene) -> f64 {
    let mut z = -scene.table.cliff_depth.unwrap_or(0.0);
    for o in &scene.objects {
        for p in &o.polygon {
            z = z.min(p.y);
        }
    }
    z
}
