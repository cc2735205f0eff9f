//! Writing ROS 2 bags (MCAP storage, profile `ros2`, little-endian CDR), as a robot's logger
//! would: `geometry_msgs/msg/WrenchStamped`, `geometry_msgs/msg/PoseStamped` and
//! `tf2_msgs/msg/TFMessage` — and, for a run's map, `nav_msgs/msg/Path` and
//! `visualization_msgs/msg/MarkerArray` — each with its full `ros2msg` definition as rosbag2
//! stores it. `explore --log-format ros2` records runs with it; the tests use it to make bags of
//! known content (TF trees, rotated sensors, other signs and planes, damage) and the benchmark to
//! make large ones.

use super::{MsgKind, TransformStamped};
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

/// The definition of `tf2_msgs/msg/TFMessage`, as rosbag2 stores it (without comments).
pub fn tf_schema() -> String {
    format!(
        "geometry_msgs/TransformStamped[] transforms\n{SEP}\nMSG: geometry_msgs/TransformStamped\nstd_msgs/Header header\nstring child_frame_id\nTransform transform\n\
         {SEP}\nMSG: std_msgs/Header\nbuiltin_interfaces/Time stamp\nstring frame_id\n{SEP}\nMSG: builtin_interfaces/Time\nint32 sec\nuint32 nanosec\n\
         {SEP}\nMSG: geometry_msgs/Transform\nVector3 translation\nQuaternion rotation\n{SEP}\nMSG: geometry_msgs/Vector3\nfloat64 x\nfloat64 y\nfloat64 z\n\
         {SEP}\nMSG: geometry_msgs/Quaternion\nfloat64 x\nfloat64 y\nfloat64 z\nfloat64 w\n"
    )
}

/// The definition of `nav_msgs/msg/Path`, as rosbag2 stores it (without comments).
pub fn path_schema() -> String {
    format!(
        "std_msgs/Header header\ngeometry_msgs/PoseStamped[] poses\n{SEP}\nMSG: std_msgs/Header\nbuiltin_interfaces/Time stamp\nstring frame_id\n\
         {SEP}\nMSG: builtin_interfaces/Time\nint32 sec\nuint32 nanosec\n{SEP}\nMSG: geometry_msgs/PoseStamped\nstd_msgs/Header header\nPose pose\n\
         {SEP}\nMSG: geometry_msgs/Pose\nPoint position\nQuaternion orientation\n{SEP}\nMSG: geometry_msgs/Point\nfloat64 x\nfloat64 y\nfloat64 z\n\
         {SEP}\nMSG: geometry_msgs/Quaternion\nfloat64 x\nfloat64 y\nfloat64 z\nfloat64 w\n"
    )
}

/// The definition of `visualization_msgs/msg/MarkerArray` (the Humble `Marker`), as rosbag2
/// stores it (without comments).
pub fn marker_array_schema() -> String {
    format!(
        "Marker[] markers\n{SEP}\nMSG: visualization_msgs/Marker\nstd_msgs/Header header\nstring ns\nint32 id\nint32 type\nint32 action\n\
         geometry_msgs/Pose pose\ngeometry_msgs/Vector3 scale\nstd_msgs/ColorRGBA color\nbuiltin_interfaces/Duration lifetime\nbool frame_locked\n\
         geometry_msgs/Point[] points\nstd_msgs/ColorRGBA[] colors\nstring text\nstring mesh_resource\nbool mesh_use_embedded_materials\n\
         {SEP}\nMSG: std_msgs/Header\nbuiltin_interfaces/Time stamp\nstring frame_id\n{SEP}\nMSG: builtin_interfaces/Time\nint32 sec\nuint32 nanosec\n\
         {SEP}\nMSG: geometry_msgs/Pose\nPoint position\nQuaternion orientation\n{SEP}\nMSG: geometry_msgs/Point\nfloat64 x\nfloat64 y\nfloat64 z\n\
         {SEP}\nMSG: geometry_msgs/Quaternion\nfloat64 x\nfloat64 y\nfloat64 z\nfloat64 w\n{SEP}\nMSG: geometry_msgs/Vector3\nfloat64 x\nfloat64 y\nfloat64 z\n\
         {SEP}\nMSG: std_msgs/ColorRGBA\nfloat32 r\nfloat32 g\nfloat32 b\nfloat32 a\n{SEP}\nMSG: builtin_interfaces/Duration\nint32 sec\nuint32 nanosec\n"
    )
}

/// The schema text of a message kind.
pub fn schema_of(kind: MsgKind) -> String {
    match kind {
        MsgKind::Wrench => wrench_schema(),
        MsgKind::Pose => pose_schema(),
        MsgKind::Tf => tf_schema(),
    }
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
    fn f32(&mut self, v: f32) {
        self.align(4);
        self.buf.extend_from_slice(&v.to_le_bytes());
    }
    fn i32(&mut self, v: i32) {
        self.align(4);
        self.buf.extend_from_slice(&v.to_le_bytes());
    }
    fn bool(&mut self, v: bool) {
        self.buf.push(u8::from(v));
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

/// The CDR bytes of a `tf2_msgs/msg/TFMessage`.
pub fn encode_tf(transforms: &[TransformStamped]) -> Vec<u8> {
    let mut c = Cdr::new();
    c.u32(transforms.len() as u32);
    for t in transforms {
        c.header(t.stamp_ns, &t.parent);
        c.string(&t.child);
        for v in t.translation.iter().chain(&t.rotation) {
            c.f64(*v);
        }
    }
    c.buf
}

/// The CDR bytes of a `nav_msgs/msg/Path` in `frame` of `points` (each a pose with the
/// identity orientation, stamped like the path).
pub fn encode_path(stamp_ns: i64, frame: &str, points: &[[f64; 3]]) -> Vec<u8> {
    let mut c = Cdr::new();
    c.header(stamp_ns, frame);
    c.u32(points.len() as u32);
    for p in points {
        c.header(stamp_ns, frame);
        for v in p.iter().chain(&[0.0, 0.0, 0.0, 1.0]) {
            c.f64(*v);
        }
    }
    c.buf
}

/// One `visualization_msgs/msg/Marker` (action ADD, for ever, no points).
#[derive(Clone, Debug, PartialEq)]
pub struct Marker {
    /// Its namespace.
    pub ns: String,
    /// Its id in the namespace.
    pub id: i32,
    /// Its type: 2 SPHERE, 9 TEXT_VIEW_FACING, ….
    pub kind: i32,
    /// Its position \[m\].
    pub position: [f64; 3],
    /// Its size (for text, `z` is the letters' height) \[m\].
    pub scale: [f64; 3],
    /// Its colour, RGBA in \[0, 1\].
    pub color: [f32; 4],
    /// Its text (TEXT_VIEW_FACING).
    pub text: String,
}

/// The CDR bytes of a `visualization_msgs/msg/MarkerArray` of `markers` in `frame`.
pub fn encode_markers(stamp_ns: i64, frame: &str, markers: &[Marker]) -> Vec<u8> {
    let mut c = Cdr::new();
    c.u32(markers.len() as u32);
    for m in markers {
        c.header(stamp_ns, frame);
        c.string(&m.ns);
        c.i32(m.id);
        c.i32(m.kind);
        c.i32(0); // ADD
        for v in m.position.iter().chain(&[0.0, 0.0, 0.0, 1.0]).chain(&m.scale) {
            c.f64(*v);
        }
        for v in m.color {
            c.f32(v);
        }
        c.i32(0); // lifetime: for ever
        c.u32(0);
        c.bool(false);
        c.u32(0); // points
        c.u32(0); // colors
        c.string(&m.text);
        c.string("");
        c.bool(false);
    }
    c.buf
}

/// A ROS 2 bag being written.
pub struct BagWriter<W: Write + Seek> {
    w: mcap::Writer<W>,
    schemas: BTreeMap<MsgKind, u16>,
    other_schemas: BTreeMap<String, u16>,
    wrench: u16,
    pose: u16,
    seq: u32,
}

fn err(e: mcap::McapError) -> Error {
    Error::BadLog { path: "(bag being written)".into(), reason: e.to_string() }
}

impl<W: Write + Seek> BagWriter<W> {
    /// Starts a bag with no channels; `zstd` compresses its chunks.
    ///
    /// # Errors
    /// [`Error::BadLog`] when the writer fails.
    pub fn create(out: W, zstd: bool) -> Result<Self> {
        let opts = mcap::WriteOptions::new()
            .profile(super::PROFILE)
            .library("haptimap")
            .compression(if zstd { Some(mcap::Compression::Zstd) } else { None })
            .compression_threads(0)
            .chunk_size(Some(1 << 20));
        let w = opts.create(out).map_err(err)?;
        Ok(BagWriter {
            w,
            schemas: BTreeMap::new(),
            other_schemas: BTreeMap::new(),
            wrench: 0,
            pose: 0,
            seq: 0,
        })
    }

    /// Starts a bag with a wrench topic and a pose topic; `zstd` compresses its chunks.
    ///
    /// # Errors
    /// [`Error::BadLog`] when the writer fails.
    pub fn new(out: W, wrench_topic: &str, pose_topic: &str, zstd: bool) -> Result<Self> {
        let mut b = Self::create(out, zstd)?;
        b.wrench = b.channel(wrench_topic, MsgKind::Wrench)?;
        b.pose = b.channel(pose_topic, MsgKind::Pose)?;
        Ok(b)
    }

    /// Adds a channel of `kind` on `topic` (its schema once per bag) and returns its id.
    ///
    /// # Errors
    /// [`Error::BadLog`] when the writer fails.
    pub fn channel(&mut self, topic: &str, kind: MsgKind) -> Result<u16> {
        let schema = match self.schemas.get(&kind) {
            Some(id) => *id,
            None => {
                let id = self
                    .w
                    .add_schema(kind.type_name(), super::SCHEMA_ENCODING, schema_of(kind).as_bytes())
                    .map_err(err)?;
                self.schemas.insert(kind, id);
                id
            }
        };
        self.w.add_channel(schema, topic, super::MESSAGE_ENCODING, &BTreeMap::new()).map_err(err)
    }

    /// Adds a channel of the type `type_name` (`pkg/msg/Type`) with the definition `schema` on
    /// `topic` (the schema once per type) and returns its id.
    ///
    /// # Errors
    /// [`Error::BadLog`] when the writer fails.
    pub fn channel_of(&mut self, topic: &str, type_name: &str, schema: &str) -> Result<u16> {
        let id = match self.other_schemas.get(type_name) {
            Some(id) => *id,
            None => {
                let id =
                    self.w.add_schema(type_name, super::SCHEMA_ENCODING, schema.as_bytes()).map_err(err)?;
                self.other_schemas.insert(type_name.to_string(), id);
                id
            }
        };
        self.w.add_channel(id, topic, super::MESSAGE_ENCODING, &BTreeMap::new()).map_err(err)
    }

    /// Writes a metadata record.
    ///
    /// # Errors
    /// [`Error::BadLog`] when the writer fails.
    pub fn metadata(&mut self, name: &str, values: BTreeMap<String, String>) -> Result<()> {
        self.w.write_metadata(&mcap::records::Metadata { name: name.into(), metadata: values }).map_err(err)
    }

    /// Writes a message's bytes on a channel at log time `log_ns`.
    ///
    /// # Errors
    /// [`Error::BadLog`] when the writer fails.
    pub fn write(&mut self, channel: u16, log_ns: i64, data: &[u8]) -> Result<()> {
        self.seq = self.seq.wrapping_add(1);
        let t = log_ns.max(0) as u64;
        let h = mcap::records::MessageHeader {
            channel_id: channel,
            sequence: self.seq,
            log_time: t,
            publish_time: t,
        };
        self.w.write_to_known_channel(&h, data).map_err(err)
    }

    /// Writes a TF message of `transforms` on a channel at log time `log_ns`.
    ///
    /// # Errors
    /// [`Error::BadLog`] when the writer fails.
    pub fn tf(&mut self, channel: u16, log_ns: i64, transforms: &[TransformStamped]) -> Result<()> {
        self.write(channel, log_ns, &encode_tf(transforms))
    }

    fn put(&mut self, channel: u16, stamp_ns: i64, data: &[u8]) -> Result<()> {
        self.write(channel, stamp_ns, data)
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
        let tf = Ros2Type::new("tf2_msgs/msg/TFMessage", &tf_schema()).unwrap();
        let ts = vec![
            TransformStamped {
                stamp_ns: 3,
                parent: "world".into(),
                child: "base_link".into(),
                translation: [1.0, 2.0, 3.0],
                rotation: [0.0, 0.0, 0.0, 1.0],
            },
            TransformStamped {
                stamp_ns: 1_000_000_004,
                parent: "tool0".into(),
                child: "ft".into(),
                translation: [0.0, 0.0, 0.05],
                rotation: [1.0, 0.0, 0.0, 0.0],
            },
        ];
        assert_eq!(tf.decode_tf(&encode_tf(&ts)).unwrap(), ts);
    }
}
