//! A haptimap log as what its robot observed and what it was commanded: the observations a
//! [`ReplayRobot`](crate::robot::replay::ReplayRobot) plays back, and the commands recorded
//! online, to compare a controller's answers with (`crate::session::replay`, which builds the
//! controller from the log's configuration; `examples/replay.rs`).
//!
//! Each control cycle of a haptimap log has a pose (`/tool/pose`) and a controller state
//! (`/controller/state`: the commanded set-point and force); the wrench (`/ft_sensor/wrench`)
//! only when the sensor's sample arrived. An observation is the cycle's pose with the last
//! wrench logged, aged by the cycles since, as the sensor reported it.

use super::json::{json_pose, json_wrench, stamp, JTime, JV3};
use super::message::isometry;
use crate::error::{Error, Result};
use crate::log::reader::{self, Event};
use crate::log::writer::{topics, LOG_FORMAT, RUN_METADATA};
use crate::math::{Point3, Vector3, Wrench6};
use crate::robot::Observation;
use serde::Deserialize;
use std::path::Path;

/// A command as a haptimap log records it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RecordedCommand {
    /// Time of the cycle \[ns\].
    pub t_ns: u64,
    /// The commanded set-point of the sensor origin \[m\].
    pub setpoint: Point3,
    /// The commanded force \[N\].
    pub force: Vector3,
}

/// What a haptimap log holds of its robot's cycles.
#[derive(Clone, Debug, Default)]
pub struct Recording {
    /// The run's configuration as the log's metadata holds it (JSON text), for the caller to
    /// read and check: it builds the controller that answers the observations.
    pub config: Option<String>,
    /// One observation per control cycle, in order.
    pub observations: Vec<Observation>,
    /// One command per control cycle, in order.
    pub commands: Vec<RecordedCommand>,
}

#[derive(Deserialize)]
struct JState {
    timestamp: JTime,
    setpoint: JV3,
    command_force: JV3,
}

/// Reads the cycles of a haptimap log (all of them in memory: a replay is a test of the
/// controllers, on logs of minutes).
///
/// # Errors
/// As [`reader::read`]; [`Error::BadLog`] when the log is not haptimap's or a message does not
/// decode.
pub fn read(path: &Path) -> Result<Recording> {
    let bad = |reason: String| Error::BadLog { path: path.to_path_buf(), reason };
    let mut rec = Recording::default();
    let mut own = false;
    let mut wrench = Wrench6::default();
    let mut wrench_t: Option<i64> = None;
    let mut age = 0u32;
    let mut failure: Option<String> = None;
    // Stamps are log times: the run's time from the log's start (`start_time_ns`, the fixed
    // epoch of newer logs, 0 in older ones).
    let mut t0 = 0i64;
    reader::read(path, &reader::ReadOptions::default(), |ev| {
        if failure.is_some() {
            return;
        }
        match ev {
            Event::Metadata { name, values } if name == RUN_METADATA => {
                own = values.get("format").map(String::as_str) == Some(LOG_FORMAT);
                if values.get("log_format").map(String::as_str) == Some("ros2") {
                    failure = Some("a ROS 2 bag of a run (--log-format ros2) holds no controller state: replay the run's Foxglove log".into());
                }
                rec.config = values.get("config").cloned();
                match values.get("start_time_ns").map(|t| t.parse::<i64>()) {
                    Some(Ok(t)) => t0 = t,
                    Some(Err(e)) => failure = Some(format!("its start_time_ns does not parse ({e})")),
                    None => {}
                }
            }
            Event::Message { channel, data, .. } => match channel.topic.as_str() {
                topics::WRENCH => match json_wrench(data) {
                    Ok(w) => {
                        let v = |a: [f64; 3]| Vector3::new(a[0], a[1], a[2]);
                        wrench = Wrench6::new(v(w.force), v(w.torque));
                        wrench_t = Some(w.stamp);
                    }
                    Err(e) => failure = Some(format!("a wrench message does not decode: {e}")),
                },
                topics::POSE => match json_pose(data) {
                    Ok(p) => {
                        age = if wrench_t == Some(p.stamp) { 0 } else { age + 1 };
                        rec.observations.push(Observation {
                            t_ns: p.stamp.saturating_sub(t0).max(0) as u64,
                            pose: isometry(&p),
                            wrench,
                            wrench_age: age,
                        });
                    }
                    Err(e) => failure = Some(format!("a pose message does not decode: {e}")),
                },
                topics::STATE => match serde_json::from_slice::<JState>(data) {
                    Ok(s) => rec.commands.push(RecordedCommand {
                        t_ns: stamp(&s.timestamp).saturating_sub(t0).max(0) as u64,
                        setpoint: Point3::new(s.setpoint.x, s.setpoint.y, s.setpoint.z),
                        force: Vector3::new(s.command_force.x, s.command_force.y, s.command_force.z),
                    }),
                    Err(e) => failure = Some(format!("a controller state does not decode: {e}")),
                },
                _ => {}
            },
            _ => {}
        }
    })?;
    if let Some(f) = failure {
        return Err(bad(f));
    }
    if !own {
        return Err(bad("not a haptimap log (no `haptimap.run` metadata): nothing to replay".into()));
    }
    Ok(rec)
}
