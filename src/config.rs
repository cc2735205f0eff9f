//! The run configuration: everything an `explore` run needs — scene, tool, simulated robot and
//! sensor, controller, limits, seed — validated once and written into the run's log, so that
//! `haptimap map run.mcap` needs nothing else. It sits below both the runner ([`crate::explore`])
//! and the logs that record it ([`crate::log`]).

use crate::control::{self, ControlParams};
use crate::error::{Error, Result};
use crate::robot::Tool;
use crate::scene::Scene;
use crate::sim::{NoisePreset, SimParams};
use serde::{Deserialize, Serialize};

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
    pub fn new(scene: Scene, method: control::Method) -> Self {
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
