//! The runner: drives any [`Robot`] with a controller, feeds every cycle to the sinks, and
//! decides when the run ends.
//!
//! Each control cycle: the robot is observed, the safety-wrapped controller turns the
//! observation into a command, the cycle's [`Record`] goes to every [`Sink`], and the robot is
//! commanded for one control period. A run ends at the goal (completed), at the time limit, on a
//! safety fault, when the tool leaves the workspace or loses the surface for good, when the robot
//! has nothing more to give (a replay at its end), or when the caller asks it to stop (Ctrl-C);
//! the [`Outcome`] says which. The goal, the workspace and contact are judged from what the
//! robot measures ([`Task`]); the ground truth, which only a simulation has
//! ([`Robot::truth`]), reaches the force metrics and the records' truth columns, nothing else.
//!
//! [`run`] takes any robot; [`simulate`] builds the simulator and the controller of a
//! [`RunConfig`] and runs them. Sinks see the [`Sample`] a real robot would give; the mapper
//! plugs in as a [`MapperSink`], which reads `record.sample` and nothing else.

pub mod metrics;

pub use metrics::ForceMetrics;

use crate::config::RunConfig;
use crate::control::{self, Controller, ControllerState, Fault, Hysteresis};
use crate::error::Result;
use crate::map::Mapper;
use crate::math::Point3;
use crate::robot::{Command, Plane, Robot, Sample, Tool, Truth};
use crate::scene::Scene;
use crate::sim::{Simulator, PLANE};

/// One control cycle, as the sinks see it.
#[derive(Clone, Copy, Debug)]
pub struct Record {
    /// What the robot measured this cycle.
    pub sample: Sample,
    /// Whether the sensor's sample arrived this cycle (a dropout repeats the last one).
    pub fresh: bool,
    /// What the controller commanded.
    pub command: Command,
    /// The controller's state after the cycle.
    pub state: ControllerState,
    /// Ground truth at the sample instant, when the robot is a simulation: for metrics and
    /// pictures only.
    pub truth: Option<Truth>,
}

impl Record {
    /// What in the record is not finite (the sample, the command, the controller's state, the
    /// truth), if anything: a writer refuses such a record rather than write `null` or `NaN`.
    pub fn non_finite(&self) -> Option<&'static str> {
        let st = &self.state;
        if !self.sample.is_finite() {
            Some("sample")
        } else if !self.command.is_finite() {
            Some("command")
        } else if ![st.alpha, st.beta, st.psi, st.normal_force].iter().all(|x| x.is_finite()) {
            Some("controller state")
        } else if self.truth.is_some_and(|t| {
            !(t.tool_point.coords.iter().chain(t.contact_force.iter()).all(|x| x.is_finite()))
        }) {
            Some("ground truth")
        } else {
            None
        }
    }
}

/// A consumer of the record stream: the mapper, a log writer, a CSV file.
pub trait Sink {
    /// Takes one cycle.
    ///
    /// # Errors
    /// Whatever the sink's output fails with; the run stops with that error.
    fn record(&mut self, rec: &Record) -> Result<()>;

    /// Called once when the run ends — at its goal, on a fault, on a stop request: however it
    /// ends, as long as nothing failed.
    ///
    /// # Errors
    /// Whatever the sink's output fails with.
    fn finish(&mut self, _outcome: &Outcome) -> Result<()> {
        Ok(())
    }

    /// Called once instead of [`Sink::finish`] when the run failed (a sink's or the robot's
    /// error): the sink drops what it was writing, so that a failed run replaces no output.
    fn abort(&mut self) {}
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

/// A sink that keeps the last cycle of a run: where and when it ended.
#[derive(Clone, Copy, Debug, Default)]
pub struct LastRecord(pub Option<Record>);

impl Sink for LastRecord {
    fn record(&mut self, rec: &Record) -> Result<()> {
        self.0 = Some(*rec);
        Ok(())
    }
}

/// A mapper as a sink of the run: it takes the samples a real robot would log (fresh sensor
/// samples only; a dropout is a sample that never arrived) and nothing of the ground truth.
#[derive(Clone, Debug)]
pub struct MapperSink<M>(pub M);

impl<M: Mapper> Sink for MapperSink<M> {
    fn record(&mut self, rec: &Record) -> Result<()> {
        if rec.fresh {
            self.0.push(&rec.sample);
        }
        Ok(())
    }
}

/// The region a run may move in, in the motion plane: the tool point below `z_min` or outside
/// `[x_min, x_max]` ends the run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Workspace {
    /// Lowest x of the tool point \[m\].
    pub x_min: f64,
    /// Highest x of the tool point \[m\].
    pub x_max: f64,
    /// Lowest z of the tool point \[m\].
    pub z_min: f64,
}

/// What a run is asked to do, judged from what the robot measures.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Task {
    /// The tool, to place its point (the roller axis) from the measured pose.
    pub tool: Tool,
    /// The plane the run moves in.
    pub plane: Plane,
    /// Where the tool point starts, along the plane's forward axis \[m\] (for progress).
    pub start_x: f64,
    /// The run is complete when the tool point passes this, in contact \[m\].
    pub goal_x: f64,
    /// Where the tool may go.
    pub workspace: Workspace,
    /// Longest run \[s\].
    pub max_time: f64,
    /// The desired normal force \[N\]: the force figures start when it is first reached.
    pub desired_force: f64,
    /// |F| above which the tool is in contact \[N\].
    pub contact_on: f64,
    /// |F| below which contact ends again \[N\].
    pub contact_off: f64,
}

/// How long without contact after the first touch ends a run \[s\].
pub const CONTACT_LOST_LIMIT: f64 = 3.0;
/// Below the lowest solid by this much, the roller has left the scene \[m\].
pub const FALL_LIMIT: f64 = 0.2;
/// How far beyond the table's ends the workspace reaches \[m\].
pub const TABLE_REACH: f64 = 0.5;

impl Task {
    /// The task of a simulated run of `cfg`: from the scene's start to its goal, over its table.
    pub fn of(cfg: &RunConfig) -> Self {
        let scene = &cfg.scene;
        Task {
            tool: cfg.tool,
            plane: PLANE,
            start_x: scene.start_x,
            goal_x: scene.goal_x,
            workspace: Workspace {
                x_min: scene.table.x_min - TABLE_REACH,
                x_max: scene.table.x_max + TABLE_REACH,
                z_min: lowest_z(scene) - FALL_LIMIT,
            },
            max_time: cfg.max_time,
            desired_force: cfg.control.force,
            contact_on: cfg.control.contact_on,
            contact_off: cfg.control.contact_off,
        }
    }
}

/// Why a run ended.
#[derive(Clone, Debug, PartialEq)]
pub enum Stop {
    /// The tool passed the goal in contact: completed.
    Goal,
    /// The time limit.
    TimeLimit,
    /// The safety wrapper stopped it.
    Fault(Fault),
    /// The tool left the workspace (fell off the table).
    LeftWorkspace,
    /// No contact for too long after the first touch.
    ContactLost {
        /// How long without contact \[s\].
        seconds: f64,
    },
    /// The robot had nothing more to give (a replay reached its end).
    RobotEnded,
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
            Stop::LeftWorkspace => Some("left the workspace".into()),
            Stop::ContactLost { seconds } => Some(format!("contact lost for {seconds:.1} s")),
            Stop::RobotEnded => Some("the robot ended the run".into()),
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
    /// Time of the run, from its first observation to its last \[s\].
    pub sim_time: f64,
    /// Wall-clock time of the run \[s\].
    pub wall_time: f64,
    /// Control cycles run.
    pub cycles: u64,
    /// Force figures over the time in contact after the first touch: from the ground truth when
    /// the robot has one, else from the measured force.
    pub force: ForceMetrics,
}

/// Hooks for the caller: progress and a stop request.
pub trait Monitor {
    /// Called every 0.1 s of the run with the time \[s\] and the progress toward the goal in
    /// \[0, 1\].
    fn progress(&mut self, _t: f64, _fraction: f64) {}
    /// Polled every cycle; true ends the run as [`Stop::Interrupted`].
    fn should_stop(&self) -> bool {
        false
    }
}

/// A monitor that does nothing.
pub struct Quiet;
impl Monitor for Quiet {}

/// Runs one exploration of `robot` with `ctl` (safety-wrapped already, see
/// [`control::build`]) toward `task`.
///
/// # Errors
/// The robot's error; a sink's error during the run (the other sinks are still finished, so
/// their files are closed properly).
pub fn run(
    robot: &mut dyn Robot,
    ctl: &mut dyn Controller,
    task: &Task,
    sinks: &mut [&mut dyn Sink],
    monitor: &mut dyn Monitor,
) -> Result<Outcome> {
    let wall = std::time::Instant::now();
    let mut force = metrics::ForceAccumulator::new(task.desired_force, task.desired_force);
    let mut contact = Hysteresis::new(task.contact_on, task.contact_off);
    let ws = &task.workspace;
    let span = task.goal_x - task.start_x;
    let mut cycles = 0u64;
    let mut last_contact_t = 0.0;
    let mut next_progress = 0.0;
    let mut last_t_ns = 0u64;
    let mut error = None;

    let stop = loop {
        let obs = match robot.observe() {
            Ok(Some(obs)) => obs,
            Ok(None) => break Stop::RobotEnded,
            Err(e) => {
                error = Some(e);
                break Stop::Interrupted;
            }
        };
        last_t_ns = obs.t_ns;
        let cmd = ctl.step(&obs);
        let truth = robot.truth();
        let sample = obs.sample();
        let rec = Record { sample, fresh: obs.is_fresh(), command: cmd, state: ctl.state(), truth };
        for s in sinks.iter_mut() {
            if let Err(e) = s.record(&rec) {
                error = Some(e);
                break;
            }
        }
        if error.is_some() {
            break Stop::Interrupted;
        }
        // What the robot measures: the tool point and the contact.
        let seen = task.plane.sample(&sample, &task.tool);
        let tool_point = seen.axis();
        let in_contact = contact.update(seen.wrench.force.norm());
        match &truth {
            Some(tr) => {
                let f = tr.contact_force.norm();
                force.add(f, tr.contacts > 0);
            }
            None => force.add(seen.wrench.force.norm(), in_contact),
        }
        cycles += 1;
        let t = obs.t();
        if in_contact {
            last_contact_t = t;
        }
        if t >= next_progress {
            next_progress += 0.1;
            monitor.progress(t, ((tool_point.x - task.start_x) / span).clamp(0.0, 1.0));
        }
        if let Some(f) = ctl.fault() {
            break Stop::Fault(f);
        }
        if tool_point.x >= task.goal_x && in_contact {
            break Stop::Goal;
        }
        if tool_point.y < ws.z_min || tool_point.x < ws.x_min || tool_point.x > ws.x_max {
            break Stop::LeftWorkspace;
        }
        if contact.was_ever_on() && t - last_contact_t > CONTACT_LOST_LIMIT {
            break Stop::ContactLost { seconds: t - last_contact_t };
        }
        if t >= task.max_time {
            break Stop::TimeLimit;
        }
        if monitor.should_stop() {
            break Stop::Interrupted;
        }
        if let Err(e) = robot.command(&cmd) {
            error = Some(e);
            break Stop::Interrupted;
        }
    };
    let outcome = Outcome {
        completed: stop == Stop::Goal,
        stop,
        sim_time: crate::robot::seconds(last_t_ns),
        wall_time: wall.elapsed().as_secs_f64(),
        cycles,
        force: force.finish(),
    };
    // Finish every sink, so that each closes its file properly; if anything failed, every sink
    // drops its output instead.
    if error.is_none() {
        for s in sinks.iter_mut() {
            if let Err(e) = s.finish(&outcome) {
                error = Some(e);
                break;
            }
        }
    }
    if error.is_some() {
        sinks.iter_mut().for_each(|s| s.abort());
    }
    match error {
        Some(e) => Err(e),
        None => Ok(outcome),
    }
}

/// Runs the simulated exploration `cfg` describes: its scene in the simulator, its controller,
/// its task.
///
/// # Errors
/// A configuration error before the start; then as [`run`].
pub fn simulate(cfg: &RunConfig, sinks: &mut [&mut dyn Sink], monitor: &mut dyn Monitor) -> Result<Outcome> {
    cfg.validate()?;
    let mut sim = Simulator::new(&cfg.scene, &cfg.tool, &cfg.sim, cfg.control.rate_hz, cfg.seed)?;
    let mut ctl = control::build(&cfg.control, &cfg.tool, PLANE, &sim.pose())?;
    run(&mut sim, &mut ctl, &Task::of(cfg), sinks, monitor)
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

/// The tool point of a truth in the simulator's plane, for the sinks that draw or probe it.
pub fn truth_point(truth: &Truth) -> crate::math::Point {
    PLANE.point(&Point3::from(truth.tool_point.coords))
}
