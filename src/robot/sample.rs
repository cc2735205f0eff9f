//! The sample stream: what a robot gives, one record per fresh sensor sample, and what the
//! mappers and the logs consume. A simulated run and a real robot's bag both become a stream of
//! [`Sample`]s; the 2D code sees each through a [`super::Plane`] as a [`super::PlanarSample`].

use crate::math::{Isometry3, Wrench6};

/// One measurement: time, the sensor's pose, the wrench it measured.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample {
    /// Time since the start of the run \[ns\]; [`Sample::t`] gives seconds.
    pub t_ns: u64,
    /// Pose of the sensor frame {F} in the world.
    pub pose: Isometry3,
    /// Wrench of the environment on the tool, at the sensor origin, in the sensor frame.
    pub wrench: Wrench6,
}

impl Sample {
    /// Time since the start \[s\].
    pub fn t(&self) -> f64 {
        seconds(self.t_ns)
    }

    /// True when every number is finite.
    pub fn is_finite(&self) -> bool {
        super::finite_pose(&self.pose) && self.wrench.is_finite()
    }

    /// The wrench in world axes (still at the sensor origin).
    pub fn wrench_world(&self) -> Wrench6 {
        in_world(&self.pose, &self.wrench)
    }
}

/// `w`, measured in the frame of `pose`, in world axes. The identity rotation is skipped, so a
/// sensor that keeps the world's orientation (as in simulation) passes its numbers bit for bit.
pub fn in_world(pose: &Isometry3, w: &Wrench6) -> Wrench6 {
    if is_identity(pose) {
        *w
    } else {
        w.rotated(&pose.rotation)
    }
}

/// Whether `pose` has exactly the world's orientation.
pub fn is_identity(pose: &Isometry3) -> bool {
    let q = pose.rotation.coords;
    q.x == 0.0 && q.y == 0.0 && q.z == 0.0 && q.w == 1.0
}

/// Nanoseconds to seconds: the one conversion used everywhere, so that a time read back from a
/// log is bit-identical to the one the online mapper saw.
pub fn seconds(ns: u64) -> f64 {
    ns as f64 * 1e-9
}
