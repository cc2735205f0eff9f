//! The ROS 2 messages a live run speaks, as ROS 2 defines them, field for field, so that their
//! CDR encoding (by serde) is the one every ROS 2 node reads: `geometry_msgs/msg/WrenchStamped`,
//! `geometry_msgs/msg/PoseStamped` and `tf2_msgs/msg/TFMessage`, with `std_msgs/msg/Header` and
//! `builtin_interfaces/msg/Time`.
//!
//! The conversions to haptimap's types say the frame in their name: a [`WrenchStamped`] holds a
//! wrench in its header's frame, a [`PoseStamped`] the pose of some frame in its header's frame.

use crate::math::{na, Isometry3, Vector3, Wrench6};
use serde::{Deserialize, Serialize};

/// `builtin_interfaces/msg/Time`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Time {
    /// Seconds.
    pub sec: i32,
    /// Nanoseconds, below 10⁹.
    pub nanosec: u32,
}

impl Time {
    /// The time `t_ns` nanoseconds after the epoch (clamped to what the message can hold).
    pub fn from_ns(t_ns: i64) -> Self {
        let t = t_ns.clamp(0, i64::from(i32::MAX) * 1_000_000_000 + 999_999_999);
        Time { sec: (t / 1_000_000_000) as i32, nanosec: (t % 1_000_000_000) as u32 }
    }

    /// Nanoseconds since the epoch.
    pub fn ns(&self) -> i64 {
        i64::from(self.sec) * 1_000_000_000 + i64::from(self.nanosec)
    }
}

/// `std_msgs/msg/Header`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Header {
    /// When.
    pub stamp: Time,
    /// The frame the message's data are in.
    pub frame_id: String,
}

/// `geometry_msgs/msg/Vector3` (and `Point`, which has the same fields).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Vec3 {
    /// x.
    pub x: f64,
    /// y.
    pub y: f64,
    /// z.
    pub z: f64,
}

/// `geometry_msgs/msg/Quaternion`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Quat {
    /// x.
    pub x: f64,
    /// y.
    pub y: f64,
    /// z.
    pub z: f64,
    /// w.
    pub w: f64,
}

impl Default for Quat {
    fn default() -> Self {
        Quat { x: 0.0, y: 0.0, z: 0.0, w: 1.0 }
    }
}

/// `geometry_msgs/msg/Wrench`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Wrench {
    /// Force \[N\].
    pub force: Vec3,
    /// Torque \[N·m\].
    pub torque: Vec3,
}

/// `geometry_msgs/msg/WrenchStamped`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct WrenchStamped {
    /// Stamp and frame.
    pub header: Header,
    /// The wrench, in the header's frame.
    pub wrench: Wrench,
}

/// `geometry_msgs/msg/Pose`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Pose {
    /// Position \[m\] (a `geometry_msgs/msg/Point`).
    pub position: Vec3,
    /// Orientation.
    pub orientation: Quat,
}

/// `geometry_msgs/msg/PoseStamped`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct PoseStamped {
    /// Stamp and the frame the pose is in.
    pub header: Header,
    /// The pose.
    pub pose: Pose,
}

/// `geometry_msgs/msg/Transform`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Transform {
    /// Translation \[m\].
    pub translation: Vec3,
    /// Rotation.
    pub rotation: Quat,
}

/// `geometry_msgs/msg/TransformStamped`: the pose of `child_frame_id` in the header's frame.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct TransformStamped {
    /// Stamp and parent frame.
    pub header: Header,
    /// The child frame.
    pub child_frame_id: String,
    /// The child's pose in the parent.
    pub transform: Transform,
}

/// `tf2_msgs/msg/TFMessage`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct TfMessage {
    /// The transforms.
    pub transforms: Vec<TransformStamped>,
}

impl Vec3 {
    /// From a vector.
    pub fn of(v: &Vector3) -> Self {
        Vec3 { x: v.x, y: v.y, z: v.z }
    }

    /// As a vector.
    pub fn vector(&self) -> Vector3 {
        Vector3::new(self.x, self.y, self.z)
    }

    fn is_finite(&self) -> bool {
        self.x.is_finite() && self.y.is_finite() && self.z.is_finite()
    }
}

impl Quat {
    /// From a rotation.
    pub fn of(q: &na::UnitQuaternion<f64>) -> Self {
        let c = q.coords;
        Quat { x: c.x, y: c.y, z: c.z, w: c.w }
    }

    /// As a rotation, when it is one (finite, of a norm not far from 1).
    pub fn rotation(&self) -> Option<na::UnitQuaternion<f64>> {
        let q = na::Quaternion::new(self.w, self.x, self.y, self.z);
        let n = q.norm();
        (n.is_finite() && (0.5..=2.0).contains(&n)).then(|| na::UnitQuaternion::from_quaternion(q))
    }
}

impl Wrench {
    /// From a 6D wrench.
    pub fn of(w: &Wrench6) -> Self {
        Wrench { force: Vec3::of(&w.force), torque: Vec3::of(&w.torque) }
    }

    /// As a 6D wrench, when every number is finite.
    pub fn wrench6(&self) -> Option<Wrench6> {
        (self.force.is_finite() && self.torque.is_finite())
            .then(|| Wrench6 { force: self.force.vector(), torque: self.torque.vector() })
    }
}

impl Pose {
    /// From a pose.
    pub fn of(p: &Isometry3) -> Self {
        Pose { position: Vec3::of(&p.translation.vector), orientation: Quat::of(&p.rotation) }
    }

    /// As a pose, when it is one (finite numbers, a rotation).
    pub fn isometry(&self) -> Option<Isometry3> {
        let r = self.orientation.rotation()?;
        self.position.is_finite().then(|| Isometry3::from_parts(self.position.vector().into(), r))
    }
}

impl Transform {
    /// From a pose.
    pub fn of(p: &Isometry3) -> Self {
        let pose = Pose::of(p);
        Transform { translation: pose.position, rotation: pose.orientation }
    }
}

/// A ROS 2 type's name as DDS carries it: `geometry_msgs/msg/WrenchStamped` is
/// `geometry_msgs::msg::dds_::WrenchStamped_`.
pub fn dds_type_name(package: &str, name: &str) -> String {
    format!("{package}::msg::dds_::{name}_")
}

/// The (package, name) of each message type here.
pub mod types {
    /// `geometry_msgs/msg/WrenchStamped`.
    pub const WRENCH: (&str, &str) = ("geometry_msgs", "WrenchStamped");
    /// `geometry_msgs/msg/PoseStamped`.
    pub const POSE: (&str, &str) = ("geometry_msgs", "PoseStamped");
    /// `tf2_msgs/msg/TFMessage`.
    pub const TF: (&str, &str) = ("tf2_msgs", "TFMessage");
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn time_round_trips_and_clamps() {
        let t = Time::from_ns(12_345_678_901);
        assert_eq!((t.sec, t.nanosec), (12, 345_678_901));
        assert_eq!(t.ns(), 12_345_678_901);
        assert_eq!(Time::from_ns(-5), Time { sec: 0, nanosec: 0 });
    }

    #[test]
    fn a_pose_converts_both_ways_and_a_zero_quaternion_is_no_rotation() {
        let p = Isometry3::new(Vector3::new(0.1, -0.2, 0.3), Vector3::new(0.0, 0.4, 0.0));
        let back = Pose::of(&p).isometry().unwrap();
        assert!((back.translation.vector - p.translation.vector).norm() < 1e-15);
        assert!(back.rotation.angle_to(&p.rotation) < 1e-12);
        let bad = Pose { orientation: Quat { x: 0.0, y: 0.0, z: 0.0, w: 0.0 }, ..Pose::default() };
        assert!(bad.isometry().is_none());
        let nan = Pose { position: Vec3 { x: f64::NAN, y: 0.0, z: 0.0 }, ..Pose::default() };
        assert!(nan.isometry().is_none());
    }

    #[test]
    fn the_dds_type_name_is_ros_2s() {
        let (p, n) = types::WRENCH;
        assert_eq!(dds_type_name(p, n), "geometry_msgs::msg::dds_::WrenchStamped_");
    }
}
