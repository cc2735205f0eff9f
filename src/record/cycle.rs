//! One control cycle as the sinks see it ([`Record`]), the [`Sink`] trait that takes the
//! stream of them, and two small sinks that keep part of it.

use super::{ControllerState, Outcome};
use crate::error::Result;
use crate::robot::{Command, Sample, Truth};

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
