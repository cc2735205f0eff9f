//! How a run ended: why it stopped ([`Stop`]), and its figures ([`Outcome`], [`ForceMetrics`]).

use super::Fault;
use serde::{Deserialize, Serialize};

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

/// The `force` block of the metrics JSON. Figures are over the control cycles after the first
/// touch, which for a run that starts resting on the table is the end of the initial press: the
/// first time the contact force reaches the desired force. The error and the maximum are over
/// the cycles in contact.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct ForceMetrics {
    /// The desired normal force \[N\].
    pub desired_n: f64,
    /// RMS of |F| − F_des over the cycles in contact \[N\].
    pub rms_error_n: f64,
    /// Largest |F| in contact \[N\].
    pub max_n: f64,
    /// Fraction of cycles after the first touch with the roller in contact.
    pub contact_fraction: f64,
    /// Times contact was lost after the first touch.
    pub contact_losses: u32,
}

impl ForceMetrics {
    /// Whether every figure is finite (a metrics file never holds `null` for a number).
    pub fn is_finite(&self) -> bool {
        [self.desired_n, self.rms_error_n, self.max_n, self.contact_fraction].iter().all(|x| x.is_finite())
    }
}
