//! A recorded run played back through a fresh controller: the log's observations on a
//! [`ReplayRobot`], the controller built from the log's own configuration (method, gains,
//! tool), driven by [`crate::explore::run`] as any robot is, and each command it answers
//! compared with the one recorded online at the same cycle (`examples/replay.rs`). The log is
//! read by [`crate::ingest::replay`]; the controller is this module's to build, as a replay gets
//! its controller from its caller.

use crate::config::RunConfig;
use crate::error::{Error, Result};
use crate::explore::{self, Outcome, Quiet, Record, Sink};
use crate::ingest::replay::read;
use crate::robot::{replay::ReplayRobot, Command, Plane};
use std::path::Path;

/// How a controller's answers to a log's observations compare with the commands recorded.
#[derive(Clone, Debug)]
pub struct Comparison {
    /// Cycles in the log.
    pub recorded: usize,
    /// Cycles the replayed run took (it ends by its own stop rules, like the recorded one).
    pub replayed: usize,
    /// How the replayed run ended.
    pub outcome: Outcome,
    /// Largest distance between a replayed and a recorded set-point \[m\].
    pub max_setpoint_error: f64,
    /// Largest difference between a replayed and a recorded commanded force \[N\].
    pub max_force_error: f64,
}

/// Replays the log at `path` through a fresh controller made from the log's own configuration
/// (method, gains, tool), driven by [`crate::explore::run`] on a
/// [`ReplayRobot`], and compares each command it answers
/// with the one recorded online at the same cycle.
///
/// # Errors
/// As [`crate::ingest::replay::read`]; [`Error::BadLog`] when the log has no run configuration or no cycles.
pub fn compare(path: &Path) -> Result<Comparison> {
    let bad = |reason: String| Error::BadLog { path: path.to_path_buf(), reason };
    let rec = read(path)?;
    let text =
        rec.config.as_deref().ok_or_else(|| bad("the log has no run configuration to replay".into()))?;
    let cfg: RunConfig =
        serde_json::from_str(text).map_err(|e| bad(format!("its run configuration does not parse: {e}")))?;
    cfg.validate().map_err(|e| bad(format!("its run configuration is refused: {e}")))?;
    let first = rec.observations.first().ok_or_else(|| bad("the log has no cycles".into()))?;
    let mut ctl = crate::control::build(&cfg.control, &cfg.tool, Plane::Xz, &first.pose)?;
    /// Keeps every command the controller answered (the last one too, which the run does not
    /// send because it stops first).
    struct Answers(Vec<Command>);
    impl Sink for Answers {
        fn record(&mut self, r: &Record) -> Result<()> {
            self.0.push(r.command);
            Ok(())
        }
    }
    let mut answers = Answers(Vec::new());
    let period = cfg.control.dt();
    let mut robot = ReplayRobot::new(rec.observations.iter().copied(), (period * 1e9).round() as u64);
    let outcome = explore::run(&mut robot, &mut ctl, &cfg.task(), &mut [&mut answers], &mut Quiet)?;
    let (mut max_setpoint_error, mut max_force_error) = (0.0f64, 0.0f64);
    for (a, r) in answers.0.iter().zip(&rec.commands) {
        max_setpoint_error =
            max_setpoint_error.max((a.setpoint.translation.vector - r.setpoint.coords).norm());
        max_force_error = max_force_error.max((a.wrench.force - r.force).norm());
    }
    Ok(Comparison {
        recorded: rec.commands.len(),
        replayed: answers.0.len(),
        outcome,
        max_setpoint_error,
        max_force_error,
    })
}
