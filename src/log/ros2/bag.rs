//! Writing ROS 2 bags (MCAP storage, profile `ros2`, little-endian CDR) of a wrench and a pose
//! topic, as a robot's logger would: `geometry_msgs/msg/WrenchStamped` and
//! `geometry_msgs/msg/PoseStamped`, each with its full `ros2msg` definition. The tests use it to
//! make bags of known content (rotated sensors, other signs and planes, damage) and the benchmark
//! to make a large one.

use crate::error::{Error, Result};
use std::collections::BTreeMap;
use std::io::{Seek, Write};

const SEP: &str = "================================================================================";

/// The definition of `geometry_msgs/msg/WrenchStamped`, as rosbag2 stores it (without comments).
pub fn wrench_schema() -> String {
    format!(
        "std_msgs/Header header\nWrench wrench\n{SEP}\nMSG: std_msgs/Header\nbuiltin_interfaces/Time stamp\nstring frame_id\n\
         {SEP}\nMSG: builtin_interfaces/Time\nint32 sec\nuint32 nanosec\n{SEP}\nMSG: geometry_msgs/Wrench\nVector3 force\nVector3 torque\n\
         {SEP}\nMSG: geometry_msgs/Vector3\nfloat64 x\nfloat64 y\nfloat64 z\n"
    )
}

/// The definition of `geometry_msgs/msg/PoseStamped`, as rosbag2 stores it (without comments).
pub fn pose_schema() -> String {
    format!(
        "std_msgs/Header header\nPose pose\n{SEP}\nMSG: std_msgs/Header\nbuiltin_interfaces/Time stamp\nstring frame_id\n\
         {SEP}\nMSG: builtin_interfaces/Time\nint32 sec\nuint32 nanosec\n{SEP}\nMSG: geometry_msgs/Pose\nPoint position\nQuaternion orientation\n\
         {SEP}\nMSG: geometry_msgs/Point\nfloat64 x\nfloat64 y\nfloat64 z\n{SEP}\nMSG: geometry_msgs/Quaternion\nfloat64 x\nfloat64 y\nfloat64 z\nfloat64 w\n"
    )
}

/// Little-endian CDR with XCDR1 alignment (relative to the data after the 4-byte header).
struct Cdr {
    buf: Vec<u8>,
}

impl Cdr {
    fn new() -> Self {
        Cdr { buf: vec![0x00, 0x01, 0x00, 0x00] }
    }
    fn align(&mut self, n: usize) {
        while !(self.buf.len() - 4).is_multiple_of(n) {
            self.buf.push(0);
        }
    }
    fn u32(&mut self, v: u32) {
        self.align(4);
        self.buf.extend_from_slice(&v.to_le_bytes());
    }
    fn f64(&mut self, v: f64) {
        self.align(8);
        self.buf.extend_from_slice(&v.to_le_bytes());
    }
    fn string(&mut self, s: &str) {
        self.u32(s.len() as u32 + 1);
        self.buf.extend_from_slice(s.as_bytes());
        self.buf.push(0);
    }
    fn header(&mut self, stamp_ns: i64, frame: &str) {
        let sec = stamp_ns.div_euclid(1_000_000_000);
        let nsec = stamp_ns.rem_euclid(1_000_000_000);
        self.u32(sec as i32 as u32);
        self.u32(nsec as u32);
        self.string(frame);
    }
}

/// The CDR bytes of a `geometry_msgs/msg/WrenchStamped`.
pub fn encode_wrench(stamp_ns: i64, frame: &str, force: [f64; 3], torque: [f64; 3]) -> Vec<u8> {
    let mut c = Cdr::new();
    c.header(stamp_ns, frame);
    for v in force.iter().chain(&torque) {
        c.f64(*v);
    }
    c.buf
}

/// The CDR bytes of a `geometry_msgs/msg/PoseStamped`; `orientation` is (x, y, z, w).
pub fn encode_pose(stamp_ns: i64, frame: &str, position: [f64; 3], orientation: [f64; 4]) -> Vec<u8> {
    let mut c = Cdr::new();
    c.header(stamp_ns, frame);
    for v in position.iter().chain(&orientation) {
        c.f64(*v);
    }
    c.buf
}

/// A ROS 2 bag being written.
pub struct BagWriter<W: Write + Seek> {
    w: mcap::Writer<W>,
    wrench: u16,
    pose: u16,
    seq: u32,
}

fn err(e: mcap::McapError) -> Error {
    Error::BadLog { path: "(bag being written)".into(), reason: e.to_string() }
}

impl<W: Write + Seek> BagWriter<W> {
    /// Starts a bag with a wrench topic and a pose topic; `zstd` compresses its chunks.
    ///
    /// # Errors
    /// [`Error::BadLog`] when the writer fails.
    pub fn new(out: W, wrench_topic: &str, pose_topic: &str, zstd: bool) -> Result<Self> {
        let opts = mcap::WriteOptions::new()
            .profile(super::PROFILE)
            .compression(if zstd { Some(mcap::Compression::Zstd) } else { None })
            .compression_threads(0)
            .chunk_size(Some(1 << 20));
        let mut w = opts.create(out).map_err(err)?;
        let ws = w
            .add_schema("geometry_msgs/msg/WrenchStamped", super::SCHEMA_ENCODING, wrench_schema().as_bytes())
            .map_err(err)?;
        let ps = w
            .add_schema("geometry_msgs/msg/PoseStamped", super::SCHEMA_ENCODING, pose_schema().as_bytes())
            .map_err(err)?;
        let wrench =
            w.add_channel(ws, wrench_topic, super::MESSAGE_ENCODING, &BTreeMap::new()).map_err(err)?;
        let pose = w.add_channel(ps, pose_topic, super::MESSAGE_ENCODING, &BTreeMap::new()).map_err(err)?;
        Ok(BagWriter { w, wrench, pose, seq: 0 })
    }

    fn put(&mut self, channel: u16, stamp_ns: i64, data: &[u8]) -> Result<()> {
        self.seq = self.seq.wrapping_add(1);
        let t = stamp_ns.max(0) as u64;
        let h = mcap::records::MessageHeader {
            channel_id: channel,
            sequence: self.seq,
            log_time: t,
            publish_time: t,
        };
        self.w.write_to_known_channel(&h, data).map_err(err)
    }

    /// Writes a wrench message (sensor frame `frame`).
    ///
    /// # Errors
    /// [`Error::BadLog`] when the writer fails.
    pub fn wrench(&mut self, stamp_ns: i64, frame: &str, force: [f64; 3], torque: [f64; 3]) -> Result<()> {
        let id = self.wrench;
        self.put(id, stamp_ns, &encode_wrench(stamp_ns, frame, force, torque))
    }

    /// Writes a pose message (the sensor frame in `frame`).
    ///
    /// # Errors
    /// [`Error::BadLog`] when the writer fails.
    pub fn pose(
        &mut self,
        stamp_ns: i64,
        frame: &str,
        position: [f64; 3],
        orientation: [f64; 4],
    ) -> Result<()> {
        let id = self.pose;
        self.put(id, stamp_ns, &encode_pose(stamp_ns, frame, position, orientation))
    }

    /// Writes any message on the wrench channel (for damaged-bag tests).
    ///
    /// # Errors
    /// [`Error::BadLog`] when the writer fails.
    pub fn raw_wrench(&mut self, stamp_ns: i64, data: &[u8]) -> Result<()> {
        let id = self.wrench;
        self.put(id, stamp_ns, data)
    }

    /// Ends the bag (summary, footer) and returns the output.
    ///
    /// # Errors
    /// [`Error::BadLog`] when the writer fails.
    pub fn finish(mut self) -> Result<W> {
        self.w.finish().map_err(err)?;
        Ok(self.w.into_inner())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::log::ros2::Ros2Type;

    #[test]
    fn what_is_written_decodes_back() {
        let w = Ros2Type::new("geometry_msgs/msg/WrenchStamped", &wrench_schema()).unwrap();
        let m = w
            .decode_wrench(&encode_wrench(1_500_000_004, "ft_sensor", [1.0, -2.0, 10.0], [0.1, 0.2, -0.3]))
            .unwrap();
        assert_eq!(m.stamp_ns, 1_500_000_004);
        assert_eq!(m.frame_id, "ft_sensor");
        assert_eq!((m.force, m.torque), ([1.0, -2.0, 10.0], [0.1, 0.2, -0.3]));
        let p = Ros2Type::new("geometry_msgs/msg/PoseStamped", &pose_schema()).unwrap();
        let m = p.decode_pose(&encode_pose(7, "world", [0.1, 0.0, 0.12], [0.0, 0.0, 0.0, 1.0])).unwrap();
        assert_eq!((m.stamp_ns, m.position, m.orientation), (7, [0.1, 0.0, 0.12], [0.0, 0.0, 0.0, 1.0]));
    }
}
