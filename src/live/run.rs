//! A live run's phases, in order:
//!
//! 1. **wait** for the wrench and pose streams (up to `wait_s`): say which topics and rates it
//!    sees, or fail naming what is missing and what the graph has;
//! 2. **tare** at rest (`tare_s`, holding the pose): the mean wrench is the bias; the tool must
//!    be still (and out of contact: a force at rest is said);
//! 3. **descend** along the surface normal guess (the negative second axis of the plane: −z for
//!    xz) at `descend_speed` until contact; the first touch must push the tool up (else the
//!    wrench's sign is the other one, and the run stops before it presses);
//! 4. **explore**: the controller of the chosen method, built at the contact pose, through
//!    [`crate::explore::run`] with its stop rules and the live ones;
//! 5. **retreat**: lift off along the plane's up axis (or along the measured normal after an
//!    over-force) and hold.

use super::robot::LiveRobot;
use super::safety::{LiveStop, HOLD_RAMP_S};
use crate::control::{self, ControlParams};
use crate::error::{Error, Result};
use crate::explore::{Monitor, Task, Workspace};
use crate::math::{Isometry3, Vector3, Wrench6};
use crate::record::{Outcome, Sink, Stop};
use crate::robot::{Command, Plane};

/// What a live run is asked to do.
#[derive(Clone, Debug, PartialEq)]
pub struct LiveTask {
    /// The controller's settings (method, force, speed, gains).
    pub control: ControlParams,
    /// The plane of motion in the fixed frame (default xz).
    pub plane: Plane,
    /// How far to go along the direction of motion from the contact \[m\].
    pub length: f64,
    /// Where to stop along the plane's forward axis instead, if given \[m\].
    pub goal_x: Option<f64>,
    /// Longest exploration \[s\].
    pub max_time: f64,
    /// The box the tool point must stay in (x0, x1, y0, y1, z0, z1 in the fixed frame) \[m\].
    pub workspace: Option<[f64; 6]>,
    /// How long to wait for the streams \[s\] (default 5).
    pub wait_s: f64,
    /// How long the tare averages \[s\] (default 0.5).
    pub tare_s: f64,
    /// The descent's speed \[m/s\] (default 0.01).
    pub descend_speed: f64,
    /// The farthest the descent goes before it gives up \[m\] (default 0.15).
    pub max_descent: f64,
    /// How far the retreat lifts \[m\] (default 0.03).
    pub lift: f64,
}

impl LiveTask {
    /// A task of `control` going `length` along +x in the xz plane.
    pub fn new(control: ControlParams, length: f64) -> Self {
        LiveTask {
            control,
            plane: Plane::Xz,
            length,
            goal_x: None,
            max_time: 300.0,
            workspace: None,
            wait_s: 5.0,
            tare_s: 0.5,
            descend_speed: 0.01,
            max_descent: 0.15,
            lift: 0.03,
        }
    }
}

/// What the streams looked like when the run started.
#[derive(Clone, Debug, PartialEq)]
pub struct Streams {
    /// The wrench's rate \[Hz\].
    pub wrench_hz: f64,
    /// The pose's rate \[Hz\].
    pub pose_hz: f64,
    /// The sensor frame (the wrench's header).
    pub sensor_frame: String,
    /// Where the pose comes from: the TF chain, or the topic.
    pub pose_from: String,
}

/// What the tare found.
#[derive(Clone, Debug, PartialEq)]
pub struct Tare {
    /// The bias removed \[N, N·m\].
    pub bias: Wrench6,
    /// How far the sensor moved while taring \[m\].
    pub moved: f64,
    /// The spread of the force (standard deviation of its norm) \[N\].
    pub force_sd: f64,
}

/// A live run, done.
#[derive(Clone, Debug)]
pub struct LiveRun {
    /// The exploration's outcome.
    pub outcome: Outcome,
    /// Why the live robot stopped it, if it did.
    pub stop: Option<LiveStop>,
    /// The streams.
    pub streams: Streams,
    /// The tare.
    pub tare: Tare,
    /// Where the tool touched, the sensor's pose.
    pub contact: Isometry3,
    /// The largest tracking error \[m\].
    pub max_tracking_error: f64,
    /// Things to tell the user.
    pub notes: Vec<String>,
}

impl LiveRun {
    /// Why the run did not reach its goal, if it did not.
    pub fn abort_reason(&self) -> Option<String> {
        match (&self.stop, &self.outcome.stop) {
            (Some(s), _) => Some(s.to_string()),
            (None, s) => s.abort_reason(),
        }
    }
}

/// Phase 1: waits for both streams and their rates.
///
/// # Errors
/// [`Error::Live`] after `task.wait_s` without them, naming what is missing and what the graph
/// has.
pub fn wait_for_streams(robot: &mut LiveRobot, task: &LiveTask) -> Result<Streams> {
    let start = robot.now_ns();
    loop {
        robot.pump()?;
        let (w, p) = (robot.wrenches.rate_hz(), robot.pose_stream.rate_hz());
        if let (Some(wrench_hz), Some(pose_hz)) = (w, p) {
            if robot.wrenches.count >= 10 && robot.pose_stream.count >= 10 {
                let pose_from = match (robot.chain(), &robot.params().pose) {
                    (Some(c), _) => format!("TF {}", c.describe()),
                    (None, super::PoseSource::Topic(t)) => t.clone(),
                    (None, _) => "TF".into(),
                };
                let sensor_frame = robot.sensor_frame.clone().unwrap_or_default();
                return Ok(Streams { wrench_hz, pose_hz, sensor_frame, pose_from });
            }
        }
        if (robot.now_ns() - start) as f64 * 1e-9 > task.wait_s {
            return Err(Error::Live(missing(robot, task.wait_s)));
        }
        // Nothing is commanded while waiting: only time passes.
        robot.wait()?;
    }
}

/// The sentence of what did not come.
fn missing(robot: &LiveRobot, waited: f64) -> String {
    let p = robot.params();
    let mut lacks = Vec::new();
    if robot.wrenches.count < 10 {
        lacks.push(format!("wrenches on `{}` ({} came)", p.topics.wrench, robot.wrenches.count));
    }
    if robot.pose_stream.count < 10 {
        let what = match &p.pose {
            super::PoseSource::Topic(t) => format!("poses on `{t}`"),
            super::PoseSource::Tf { fixed } => {
                let frame = match robot.sensor_frame.as_deref() {
                    Some(f) => format!("`{f}`"),
                    None => "the sensor frame (no wrench has named it yet)".into(),
                };
                let from = fixed.as_deref().map_or("the root of its tree".to_string(), |f| format!("`{f}`"));
                format!("TF pose of {frame} from {from} ({})", robot.tf_description())
            }
        };
        lacks.push(format!("{what} ({} came)", robot.pose_stream.count));
    }
    let graph: Vec<String> = robot
        .graph()
        .iter()
        .map(|t| {
            format!(
                "{} [{}, {} publisher{}]",
                t.name,
                t.type_name,
                t.publishers,
                if t.publishers == 1 { "" } else { "s" }
            )
        })
        .collect();
    let graph = if graph.is_empty() { "no topics".to_string() } else { graph.join(", ") };
    format!("after {waited:.1} s: no {}; the graph has {graph}", lacks.join(" and no "))
}

/// The sentence of streams that went quiet `when`.
fn quiet(when: &str, robot: &LiveRobot) -> String {
    format!(
        "the streams stopped {when}: no message for {:.2} s ({} wrenches, {} poses so far); the arm is released",
        robot.quiet_for(),
        robot.wrenches.count,
        robot.pose_stream.count
    )
}

/// The hold command at `pose` with the controller's motion gains.
fn hold_at(pose: Isometry3, task: &LiveTask) -> Command {
    Command::hold(pose, task.control.stiffness, task.control.damping)
}

/// Phase 2: the mean wrench at rest, holding the pose.
///
/// # Errors
/// [`Error::Live`] when the tool moves while taring (it must be still), or the streams stop.
pub fn tare(robot: &mut LiveRobot, task: &LiveTask) -> Result<Tare> {
    let start_pose = robot.pose().ok_or_else(|| Error::Live("no pose to tare at".into()))?;
    let cycles = (task.tare_s * robot.params().rate_hz).ceil().max(5.0) as usize;
    let (mut sum, mut norms, mut moved) = (Wrench6::default(), Vec::new(), 0.0f64);
    let mut last_count = robot.wrenches.count;
    for _ in 0..cycles {
        robot.send(&hold_at(start_pose, task))?;
        if robot.wrenches.count > last_count {
            let w = robot.raw_wrench().expect("a wrench came");
            sum = Wrench6 { force: sum.force + w.force, torque: sum.torque + w.torque };
            norms.push(w.force.norm());
            last_count = robot.wrenches.count;
        }
        if let Some(p) = robot.pose() {
            moved = moved.max((p.translation.vector - start_pose.translation.vector).norm());
        }
        if robot.quiet_for() > super::safety::STALE_ABORT_S {
            return Err(Error::Live(quiet("while taring", robot)));
        }
    }
    let n = norms.len().max(1) as f64;
    let bias = Wrench6 { force: sum.force / n, torque: sum.torque / n };
    let mean = norms.iter().sum::<f64>() / n;
    let force_sd = (norms.iter().map(|f| (f - mean).powi(2)).sum::<f64>() / n).sqrt();
    if moved > 0.002 {
        return Err(Error::Live(format!(
            "the tool moved {:.1} mm while taring: it must be still and out of contact (hold the arm, or let it settle, and start again)",
            moved * 1e3
        )));
    }
    robot.bias = bias;
    Ok(Tare { bias, moved, force_sd })
}

/// The plane's up axis in the fixed frame: the second axis (z for xz).
fn up(plane: Plane) -> Vector3 {
    plane.lift_vector(crate::math::Vector::new(0.0, 1.0))
}

/// Phase 3: descends until the tool touches; returns the sensor's pose at the touch.
///
/// # Errors
/// [`Error::Live`]: no contact within `max_descent`; the first touch pulling the tool down (the
/// wrench's sign is the other one); the streams stopped; a target outside the workspace.
pub fn descend(robot: &mut LiveRobot, task: &LiveTask) -> Result<Isometry3> {
    let start = robot.pose().ok_or_else(|| Error::Live("no pose to descend from".into()))?;
    let up = up(task.plane);
    let step = task.descend_speed / robot.params().rate_hz;
    let mut setpoint = start;
    let on = task.control.contact_on;
    let mut touching = 0;
    loop {
        let went = (start.translation.vector - setpoint.translation.vector).norm();
        if went > task.max_descent {
            return Err(Error::Live(format!(
                "no contact after descending {:.0} mm (--max-descent): the surface is farther, or the wrench does not reach the topic",
                went * 1e3
            )));
        }
        // A stream late by more than 3 of its periods holds the set-point where it is; quiet
        // for 0.5 s, it ends the descent.
        if robot.fresh(super::safety::STALE_PERIODS) {
            setpoint.translation.vector -= up * step;
        }
        check_workspace(task, robot, &setpoint)?;
        robot.send(&hold_at(setpoint, task))?;
        if robot.quiet_for() > super::safety::STALE_ABORT_S {
            return Err(Error::Live(quiet("during the descent", robot)));
        }
        let Some(w) = robot.wrench_in_fixed() else { continue };
        if w.force.norm() > on {
            touching += 1;
        } else {
            touching = 0;
        }
        if touching >= 3 {
            let pose = robot.pose().expect("a pose came");
            if w.force.dot(&up) < 0.0 {
                return Err(Error::Live(format!(
                    "the first touch pulls the tool down ({:.1} N along the plane's up axis): the wrench is the tool's on the environment, not the environment's on the tool; negate the sensor's output (or its frame) and start again",
                    w.force.dot(&up)
                )));
            }
            return Ok(pose);
        }
    }
}

/// Refuses a set-point whose tool point is outside the workspace box.
fn check_workspace(task: &LiveTask, robot: &LiveRobot, setpoint: &Isometry3) -> Result<()> {
    let Some(b) = task.workspace else { return Ok(()) };
    let p = setpoint * crate::math::Point3::from(robot.tool().axis_offset);
    let inside = (b[0]..=b[1]).contains(&p.x) && (b[2]..=b[3]).contains(&p.y) && (b[4]..=b[5]).contains(&p.z);
    if inside {
        return Ok(());
    }
    Err(Error::Live(format!(
        "a target of the tool point at ({:.3}, {:.3}, {:.3}) m is outside --workspace {},{},{},{},{},{}: refused",
        p.x, p.y, p.z, b[0], b[1], b[2], b[3], b[4], b[5]
    )))
}

/// The explore task from the contact: to `length` along the plane's forward axis.
fn explore_task(task: &LiveTask, robot: &LiveRobot, contact: &Isometry3) -> Task {
    let tool = *robot.tool();
    let axis = task.plane.point(&(contact * crate::math::Point3::from(tool.axis_offset)));
    let goal_x = task.goal_x.unwrap_or(axis.x + task.length);
    let workspace = match task.workspace {
        Some(b) => {
            let lo = task.plane.point(&crate::math::Point3::new(b[0], b[2], b[4]));
            let hi = task.plane.point(&crate::math::Point3::new(b[1], b[3], b[5]));
            Workspace { x_min: lo.x.min(hi.x), x_max: lo.x.max(hi.x), z_min: lo.y.min(hi.y) }
        }
        None => Workspace { x_min: axis.x - 0.05, x_max: goal_x + 0.05, z_min: axis.y - 0.3 },
    };
    Task {
        tool,
        plane: task.plane,
        start_x: axis.x,
        goal_x,
        workspace,
        max_time: task.max_time,
        desired_force: task.control.force,
        contact_on: task.control.contact_on,
        contact_off: task.control.contact_off,
    }
}

/// The controller's settings for the live robot: its rate, and a stale-sensor limit past the
/// live rule's 0.5 s, so that a quiet stream holds the arm and then aborts as the live rules say
/// rather than faulting the controller first.
pub fn live_control(task: &LiveTask, robot: &LiveRobot) -> ControlParams {
    let mut c = task.control;
    c.rate_hz = robot.params().rate_hz;
    c.safety.stale_cycles = ((super::safety::STALE_ABORT_S + 0.1) * c.rate_hz).ceil() as u32;
    c
}

/// Phases 4 and 5: explores from the contact into `sinks`, then retreats.
///
/// # Errors
/// A sink's or the bus's error (the sinks are closed properly first).
pub fn explore(
    robot: &mut LiveRobot,
    task: &LiveTask,
    streams: Streams,
    tare: Tare,
    contact: Isometry3,
    sinks: &mut [&mut dyn Sink],
    monitor: &mut dyn Monitor,
) -> Result<LiveRun> {
    let t = explore_task(task, robot, &contact);
    let mut ctl = control::build(&live_control(task, robot), robot.tool(), task.plane, &contact)?;
    robot.start_clock();
    let outcome = crate::explore::run(robot, &mut ctl, &t, sinks, monitor)?;
    if outcome.stop == Stop::Interrupted && robot.stop.is_none() {
        robot.halt(LiveStop::Interrupted);
    }
    let mut notes = Vec::new();
    if let Err(e) = retreat(robot, task) {
        notes.push(format!("the retreat did not finish: {e}"));
    }
    Ok(LiveRun {
        outcome,
        stop: robot.stop.clone(),
        streams,
        tare,
        contact,
        max_tracking_error: robot.max_tracking_error(),
        notes,
    })
}

/// Phase 5: lifts off (along the measured normal after an over-force, else the plane's up axis)
/// by `task.lift` at twice the descent's speed, then holds; after a stale stream, only ramps the
/// commanded wrench to zero.
///
/// # Errors
/// The bus's.
pub fn retreat(robot: &mut LiveRobot, task: &LiveTask) -> Result<()> {
    let rate = robot.params().rate_hz;
    let Some(start) = robot.pose() else { return Ok(()) };
    let blind = matches!(robot.stop, Some(LiveStop::Stale { .. }));
    if blind {
        // Nothing to steer by: hold where it was last seen with no added force.
        for _ in 0..((HOLD_RAMP_S * rate).ceil() as usize + 1) {
            robot.send(&Command::hold(start, 0.0, task.control.damping))?;
        }
        return Ok(());
    }
    let away = match robot.stop {
        Some(LiveStop::OverForce { normal, .. }) => normal,
        _ => up(task.plane),
    };
    let steps = (task.lift / (2.0 * task.descend_speed) * rate).ceil() as usize;
    let mut setpoint = start;
    for _ in 0..steps {
        setpoint.translation.vector += away * (task.lift / steps as f64);
        robot.send(&hold_at(setpoint, task))?;
    }
    for _ in 0..(0.5 * rate) as usize {
        robot.send(&hold_at(setpoint, task))?;
    }
    Ok(())
}

impl LiveRobot {
    /// The largest tracking error of the run \[m\].
    pub fn max_tracking_error(&self) -> f64 {
        self.watchdog().max_tracking_seen
    }
}

/// Phases 1 to 3: waits for the streams, tares and descends to the surface. On an error after
/// the streams came, the arm is released first ([`LiveRobot::release`]): a force controller
/// left with a last target would go on applying it.
///
/// # Errors
/// The phase's.
pub fn prepare(robot: &mut LiveRobot, task: &LiveTask) -> Result<(Streams, Tare, Isometry3)> {
    let streams = wait_for_streams(robot, task)?;
    let rest = tare(robot, task).and_then(|t| descend(robot, task).map(|c| (t, c)));
    match rest {
        Ok((tare, contact)) => Ok((streams, tare, contact)),
        Err(e) => {
            let _ = robot.release();
            Err(e)
        }
    }
}

/// Runs every phase: wait, tare, descend, explore, retreat.
///
/// # Errors
/// A phase's error before the exploration (nothing pressed yet); a sink's during it.
pub fn run(
    robot: &mut LiveRobot,
    task: &LiveTask,
    sinks: &mut [&mut dyn Sink],
    monitor: &mut dyn Monitor,
) -> Result<LiveRun> {
    let (streams, tare, contact) = prepare(robot, task)?;
    explore(robot, task, streams, tare, contact, sinks, monitor)
}
