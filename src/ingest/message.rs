//! The messages a log's wrench and pose topics are decoded into, before pairing: a
//! [`WrenchMsg`] in the sensor frame and a [`PoseMsg`] of the sensor frame, with the limits
//! beyond which a value is no measurement.

use crate::math::{na, Isometry3, Vector3};

type Quat = na::UnitQuaternion<f64>;

/// The largest force or torque component a sample may have \[N, N·m\]: beyond any sensor, and
/// small enough that no product of two overflows.
pub const MAX_WRENCH: f64 = 1e6;
/// The longest a log may last, from its first stamp \[ns\] (a million seconds, 11.6 days, as
/// a map's times may).
pub const MAX_LOG_SPAN_NS: i64 = 1_000_000_000_000_000;
/// The largest coordinate of a pose \[m\].
pub const MAX_POSITION: f64 = 1e6;

/// A wrench as read, in the sensor frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WrenchMsg {
    /// Stamp \[ns\].
    pub stamp: i64,
    /// Force \[N\].
    pub force: [f64; 3],
    /// Torque \[N·m\].
    pub torque: [f64; 3],
    /// Whether its frame id is the sensor frame's (a wrench in another frame pairs with no TF
    /// pose).
    pub in_sensor_frame: bool,
}

/// A pose of the sensor frame in the world.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PoseMsg {
    /// Stamp \[ns\].
    pub stamp: i64,
    /// Position \[m\].
    pub position: [f64; 3],
    /// Orientation (x, y, z, w).
    pub orientation: [f64; 4],
}

fn quat(o: &[f64; 4]) -> Quat {
    Quat::from_quaternion(na::Quaternion::new(o[3], o[0], o[1], o[2]))
}

/// The pose of a pose message.
pub fn isometry(p: &PoseMsg) -> Isometry3 {
    let position = Vector3::new(p.position[0], p.position[1], p.position[2]);
    Isometry3::from_parts(position.into(), quat(&p.orientation))
}
