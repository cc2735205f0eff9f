//! What a run records: the vocabulary that the controllers, the runner, the logs and the
//! sessions share, kept below all of them so that none has to import another for it.
//!
//! - [`state`]: what a controller reports of itself each cycle — its [`Method`], [`Mode`] and
//!   [`ControllerState`] — and the [`Fault`] that stops a run for safety;
//! - [`cycle`]: one control cycle as the sinks see it ([`Record`]: the sample, the command, the
//!   controller's state, the ground truth of a simulation), the [`Sink`] trait, and two small
//!   sinks ([`SampleTape`], [`LastRecord`]);
//! - [`outcome`]: how a run ended ([`Outcome`], [`Stop`], [`ForceMetrics`]);
//! - [`threaded`]: a sink on a thread of its own, for a loop that must keep its period.
//!
//! The runner (`crate::explore`) produces these; the log writers (`crate::log`) and the
//! session (`crate::session`) consume them. Nothing here knows a controller, a simulator or a
//! file format.

pub mod cycle;
pub mod outcome;
pub mod state;
pub mod threaded;

pub use cycle::{LastRecord, Record, SampleTape, Sink};
pub use outcome::{ForceMetrics, Outcome, Stop};
pub use state::{ControllerState, Fault, Method, Mode};
