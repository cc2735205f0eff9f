//! The sample stream: what a robot gives, one record per control cycle, and what the mapper and
//! the logs consume. A simulated run and a real robot's bag both become a stream of [`Sample`]s.

use crate::math::{Point, Vector, Wrench};
use serde::{Deserialize, Serialize};

/// One measurement: time, sensor pose, wrench; everything in world axes.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Sample {
    /// Time since the start of the run \[ns\]; [`Sample::t`] gives seconds.
    pub t_ns: u64,
    /// Sensor origin in the world (x, z) \[m\].
    pub position: Point,
    /// Roller axis minus sensor origin, in world axes \[m\]: the tool offset rotated by the
    /// sensor's orientation.
    pub axis_offset: Vector,
    /// Wrench of the environment on the tool, world axes, at the sensor origin.
    pub wrench: Wrench,
}

impl Sample {
    /// Time since the start \[s\].
    pub fn t(&self) -> f64 {
        seconds(self.t_ns)
    }

    /// The roller axis in the world (x, z) \[m\].
    pub fn axis(&self) -> Point {
        self.position + self.axis_offset
    }

    /// True when every number is finite.
    pub fn is_finite(&self) -> bool {
        self.position.x.is_finite()
            && self.position.y.is_finite()
            && self.axis_offset.x.is_finite()
            && self.axis_offset.y.is_finite()
            && self.wrench.is_finite()
    }
}

/// Nanoseconds to seconds: the one conversion used everywhere, so that a time read back from a
/// log is bit-identical to the one the online mapper saw.
pub fn seconds(ns: u64) -> f64 {
    ns as f64 * 1e-9
}

/// Seconds to nanoseconds, rounded to the nearest (negative times clamp to 0).
pub fn nanos(t: f64) -> u64 {
    (t * 1e9).round().max(0.0) as u64
}
