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
//! [`run`] takes any robot: the runner names no simulator and no scene. Whoever builds the
//! robot builds the task too (`crate::config::RunConfig::task` for a simulated run,
//! `crate::session::simulate` for the whole of one). Sinks see the [`Sample`](crate::robot::Sample) a real robot would
//! give; the mapper plugs in as a [`MapperSink`], which reads `record.sample` and nothing else.
//! The record types themselves ([`Record`], [`Sink`], [`Outcome`], [`Stop`]) live in
//! [`crate::record`], below the runner and the logs alike, and are re-exported here.

pub mod metrics;

pub use crate::record::{ForceMetrics, LastRecord, Outcome, Record, SampleTape, Sink, Stop};

use crate::control::{Controller, Hysteresis};
use crate::error::Result;
use crate::map::Mapper;
use crate::robot::{Plane, Robot, Tool};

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

/// What the runner watches from cycle to cycle: the force figures, the contact, the progress,
/// and so when the run ends.
struct Watch<'a> {
    task: &'a Task,
    force: metrics::ForceAccumulator,
    contact: Hysteresis,
    last_contact_t: f64,
    next_progress: f64,
}

impl<'a> Watch<'a> {
    fn new(task: &'a Task) -> Self {
        Watch {
            task,
            force: metrics::ForceAccumulator::new(task.desired_force, task.desired_force),
            contact: Hysteresis::new(task.contact_on, task.contact_off),
            last_contact_t: 0.0,
            next_progress: 0.0,
        }
    }

    /// Takes one cycle's record: the force figures (from the truth when there is one), the
    /// contact and the progress from what the robot measured. Returns why the run ends, if it
    /// does (the stop rules of the module's description, in order).
    fn cycle(
        &mut self,
        rec: &Record,
        t: f64,
        ctl: &dyn Controller,
        monitor: &mut dyn Monitor,
    ) -> Option<Stop> {
        let task = self.task;
        let ws = &task.workspace;
        let seen = task.plane.sample(&rec.sample, &task.tool);
        let tool_point = seen.axis();
        let in_contact = self.contact.update(seen.wrench.force.norm());
        match &rec.truth {
            Some(tr) => self.force.add(tr.contact_force.norm(), tr.contacts > 0),
            None => self.force.add(seen.wrench.force.norm(), in_contact),
        }
        if in_contact {
            self.last_contact_t = t;
        }
        if t >= self.next_progress {
            self.next_progress += 0.1;
            let span = task.goal_x - task.start_x;
            monitor.progress(t, ((tool_point.x - task.start_x) / span).clamp(0.0, 1.0));
        }
        if let Some(f) = ctl.fault() {
            return Some(Stop::Fault(f));
        }
        if tool_point.x >= task.goal_x && in_contact {
            return Some(Stop::Goal);
        }
        if tool_point.y < ws.z_min || tool_point.x < ws.x_min || tool_point.x > ws.x_max {
            return Some(Stop::LeftWorkspace);
        }
        if self.contact.was_ever_on() && t - self.last_contact_t > CONTACT_LOST_LIMIT {
            return Some(Stop::ContactLost { seconds: t - self.last_contact_t });
        }
        if t >= task.max_time {
            return Some(Stop::TimeLimit);
        }
        monitor.should_stop().then_some(Stop::Interrupted)
    }
}

/// Finishes every sink, so that each closes its file properly; if anything failed (`error`, or
/// a sink's finish), every sink drops its output instead.
fn close(sinks: &mut [&mut dyn Sink], outcome: &Outcome, mut error: Option<crate::Error>) -> Result<()> {
    if error.is_none() {
        for s in sinks.iter_mut() {
            if let Err(e) = s.finish(outcome) {
                error = Some(e);
                break;
            }
        }
    }
    if error.is_some() {
        sinks.iter_mut().for_each(|s| s.abort());
    }
    error.map_or(Ok(()), Err)
}

/// Runs one exploration of `robot` with `ctl` (safety-wrapped already, see
/// `crate::control::build`) toward `task`.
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
    let mut watch = Watch::new(task);
    let (mut cycles, mut last_t_ns, mut error) = (0u64, 0u64, None);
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
        let rec = Record {
            sample: obs.sample(),
            fresh: obs.is_fresh(),
            command: cmd,
            state: ctl.state(),
            truth: robot.truth(),
        };
        if let Some(e) = sinks.iter_mut().find_map(|s| s.record(&rec).err()) {
            error = Some(e);
            break Stop::Interrupted;
        }
        cycles += 1;
        if let Some(stop) = watch.cycle(&rec, obs.t(), &*ctl, monitor) {
            break stop;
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
        force: watch.force.finish(),
    };
    close(sinks, &outcome, error)?;
    Ok(outcome)
}
