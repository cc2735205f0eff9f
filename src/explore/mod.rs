//! The runner: wires a scene, the simulator and a controller, feeds every cycle to the sinks,
//! and decides when the run ends.
//!
//! This is the only module that connects `sim`/`scene` with `control` and the sinks. Each control
//! cycle: the simulator is observed (pose + sensor reading), the safety-wrapped controller turns
//! the observation into a command, the cycle's [`Record`] goes to every [`Sink`], and the
//! simulator advances one control period under the command. A run ends at the goal (completed),
//! at the time limit, on a safety fault, when the roller leaves the scene or loses the surface for
//! good, or when the caller asks it to stop (Ctrl-C); the [`Outcome`] says which.
//!
//! Sinks see the [`Sample`] a real robot would give; the ground truth in a record is there for
//! metrics only. The mapper plugs in as a sink that reads `record.sample` and nothing else.

pub mod csv;
pub mod mapsink;
pub mod metrics;
pub mod recorder;

pub use metrics::ForceMetrics;

use crate::control::{self, Command, ControlParams, Controller, ControllerState, Fault};
use crate::error::{Error, Result};
use crate::sample::Sample;
use crate::scene::Scene;
use crate::sim::{NoisePreset, SimParams, Simulator, Truth};
use crate::tool::Tool;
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

    /// The `source` block of a map made from this run.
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
        let t = &self.tool;
        if !(t.roller_radius.is_finite() && t.roller_radius > 0.0) {
            return Err(Error::config("tool.roller_radius", "must be positive"));
        }
        if !(t.length().is_finite() && t.length() > 0.0) {
            return Err(Error::config("tool.axis_offset", "must be a non-zero offset"));
        }
        if !(self.max_time.is_finite() && self.max_time > 0.0) {
            return Err(Error::config("max_time", format!("must be positive, got {}", self.max_time)));
        }
        Ok(())
    }
}

/// One control cycle, as the sinks see it.
#[derive(Clone, Copy, Debug)]
pub struct Record<'a> {
    /// What the robot measured this cycle.
    pub sample: Sample,
    /// Whether the sensor's sample arrived this cycle (a dropout repeats the last one).
    pub fresh: bool,
    /// What the controller commanded.
    pub command: Command,
    /// The controller's state after the cycle.
    pub state: ControllerState,
    /// Ground truth at the sample instant: for metrics and pictures only.
    pub truth: &'a Truth,
}

/// A consumer of the record stream: the mapper, a log writer, a CSV file.
pub trait Sink {
    /// Takes one cycle.
    ///
    /// # Errors
    /// Whatever the sink's output fails with; the run stops with that error.
    fn record(&mut self, rec: &Record) -> Result<()>;

    /// Called once when the run ends, however it ends.
    ///
    /// # Errors
    /// Whatever the sink's output fails with.
    fn finish(&mut self, _outcome: &Outcome) -> Result<()> {
        Ok(())
    }
}

/// A sink that keeps the samples a real robot would have logged (fresh ones only), e.g. to map
/// them again offline or to make a log of them.
#[derive(Clone, Debug, Default)]
pub struct SampleTape(pub Vec<Sample>);

impl Sink for SampleTape {
    fn record(&mut self, rec: &Record) -> Result<()> {
        if rec.fresh {
            self.0.push(rec.sample);
        }
        Ok(())
    }
}

/// Why a run ended.
#[derive(Clone, Debug, PartialEq)]
pub enum Stop {
    /// The roller passed the goal in contact: completed.
    Goal,
    /// The simulated time limit.
    TimeLimit,
    /// The safety wrapper stopped it.
    Fault(Fault),
    /// The roller left the scene (fell off the table).
    LeftScene,
    /// No contact for too long after the first touch.
    ContactLost {
        /// How long without contact \[s\].
        seconds: f64,
    },
    /// The caller asked it to stop (Ctrl-C).
    Interrupted,
}

impl Stop {
    /// The abort reason for metrics: `None` when completed.
    pub fn abort_reason(&self) -> Option<String> {
        match self {
            Stop::Goal => None,
            Stop::TimeLimit => Some("time limit".into()),
            Stop::Fault(f) => Some(f.to_string()),
            Stop::LeftScene => Some("left the scene".into()),
            Stop::ContactLost { seconds } => Some(format!("contact lost for {seconds:.1} s")),
            Stop::Interrupted => Some("interrupted".into()),
        }
    }
}

/// How a run went.
#[derive(Clone, Debug, PartialEq)]
pub struct Outcome {
    /// Reached the goal.
    pub completed: bool,
    /// Why it ended.
    pub stop: Stop,
    /// Simulated time \[s\].
    pub sim_time: f64,
    /// Wall-clock time of the run \[s\].
    pub wall_time: f64,
    /// Control cycles run.
    pub cycles: u64,
    /// Force figures over the time in contact after the first touch.
    pub force: ForceMetrics,
}

/// Hooks for the caller: progress and a stop request.
pub trait Monitor {
    /// Called every simulated 0.1 s with the time \[s\] and the progress toward the goal in \[0, 1\].
    fn progress(&mut self, _t: f64, _fraction: f64) {}
    /// Polled every cycle; true ends the run as [`Stop::Interrupted`].
    fn should_stop(&self) -> bool {
        false
    }
}

/// A monitor that does nothing.
pub struct Quiet;
impl Monitor for Quiet {}

/// How long without contact after the first touch ends a run \[s\].
pub const CONTACT_LOST_LIMIT: f64 = 3.0;
/// Below the lowest solid by this much, the roller has left the scene \[m\].
pub const FALL_LIMIT: f64 = 0.2;

/// Runs one exploration.
///
/// # Errors
/// A configuration error before the start; a sink's error during the run (the other sinks are
/// still finished, so their files are closed properly).
pub fn run(cfg: &RunConfig, sinks: &mut [&mut dyn Sink], monitor: &mut dyn Monitor) -> Result<Outcome> {
    cfg.validate()?;
    let wall = std::time::Instant::now();
    let mut sim = Simulator::new(&cfg.scene, &cfg.tool, &cfg.sim, cfg.control.rate_hz, cfg.seed)?;
    let start = sim.truth().position;
    let mut ctl = control::build(&cfg.control, &cfg.tool, start)?;
    let mut force = metrics::ForceAccumulator::new(cfg.control.force, cfg.control.force);
    let scene = &cfg.scene;
    let floor = lowest_z(scene) - FALL_LIMIT;
    let (x_lo, x_hi) = (scene.table.x_min - 0.5, scene.table.x_max + 0.5);
    let span = scene.goal_x - scene.start_x;
    let mut cycles = 0u64;
    let mut last_contact_t = 0.0;
    let mut next_progress = 0.0;
    let mut error = None;

    let stop = loop {
        let (obs, reading) = sim.observe();
        let cmd = ctl.step(&obs);
        let truth = *sim.truth();
        let sample = Sample {
            t_ns: sim.time_ns(),
            position: obs.position,
            axis_offset: cfg.tool.axis_offset,
            wrench: obs.wrench,
        };
        let rec = Record { sample, fresh: reading.fresh, command: cmd, state: ctl.state(), truth: &truth };
        for s in sinks.iter_mut() {
            if let Err(e) = s.record(&rec) {
                error = Some(e);
                break;
            }
        }
        if error.is_some() {
            break Stop::Interrupted;
        }
        force.add(&truth);
        cycles += 1;
        let t = obs.t;
        if truth.contacts > 0 {
            last_contact_t = t;
        }
        if t >= next_progress {
            next_progress += 0.1;
            monitor.progress(t, ((truth.axis.x - scene.start_x) / span).clamp(0.0, 1.0));
        }
        if let Some(f) = ctl.fault() {
            break Stop::Fault(f);
        }
        if truth.axis.x >= scene.goal_x && truth.contacts > 0 {
            break Stop::Goal;
        }
        if truth.axis.y < floor || truth.axis.x < x_lo || truth.axis.x > x_hi {
            break Stop::LeftScene;
        }
        if force.touched() && t - last_contact_t > CONTACT_LOST_LIMIT {
            break Stop::ContactLost { seconds: t - last_contact_t };
        }
        if t >= cfg.max_time {
            break Stop::TimeLimit;
        }
        if monitor.should_stop() {
            break Stop::Interrupted;
        }
        sim.advance(&cmd);
    };
    let outcome = Outcome {
        completed: stop == Stop::Goal,
        stop,
        sim_time: sim.time(),
        wall_time: wall.elapsed().as_secs_f64(),
        cycles,
        force: force.finish(),
    };
    // Finish every sink even if one failed, so that each closes its file properly.
    for s in sinks.iter_mut() {
        if let Err(e) = s.finish(&outcome) {
            error.get_or_insert(e);
        }
    }
    match error {
        Some(e) => Err(e),
        None => Ok(outcome),
    }
}

fn lowest_z(scene: &Scene) -> f64 {
    let mut z = -scene.table.cliff_depth.unwrap_or(0.0);
    for o in &scene.objects {
        for p in &o.polygon {
            z = z.min(p.y);
        }
    }
    z
}
