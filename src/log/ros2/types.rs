//! Typed extraction of the three message types haptimap reads from a ROS 2 bag:
//! `geometry_msgs/msg/WrenchStamped`, `geometry_msgs/msg/PoseStamped` and
//! `tf2_msgs/msg/TFMessage`.
//!
//! Each decoder is compiled from the definition the bag carries and finds its fields by name, so
//! a definition with extra or reordered fields still decodes; a definition that lacks one of the
//! fields, or gives it another kind (a string for a number), is refused when compiling. Stamps
//! are `header.stamp.sec` · 10⁹ + `header.stamp.nanosec` \[ns\] (saturating); frame ids are
//! decoded as UTF-8, invalid bytes replaced by U+FFFD.

use super::cdr::{Plan, Sink};
use super::msg::{normalize_type_name, Definitions};
use crate::error::{Error, Result};

/// A `geometry_msgs/msg/WrenchStamped`.
#[derive(Clone, Debug, PartialEq)]
pub struct WrenchStamped {
    /// `header.stamp` \[ns since the epoch of the stamp's clock\].
    pub stamp_ns: i64,
    /// `header.frame_id`: the frame the wrench is expressed in.
    pub frame_id: String,
    /// `wrench.force` (x, y, z) \[N\].
    pub force: [f64; 3],
    /// `wrench.torque` (x, y, z) \[N·m\].
    pub torque: [f64; 3],
}

/// A `geometry_msgs/msg/PoseStamped`.
#[derive(Clone, Debug, PartialEq)]
pub struct PoseStamped {
    /// `header.stamp` \[ns\].
    pub stamp_ns: i64,
    /// `header.frame_id`: the frame the pose is given in.
    pub frame_id: String,
    /// `pose.position` (x, y, z) \[m\].
    pub position: [f64; 3],
    /// `pose.orientation` as a quaternion (x, y, z, w), as in the message (not normalized).
    pub orientation: [f64; 4],
}

/// One `geometry_msgs/msg/TransformStamped` of a `tf2_msgs/msg/TFMessage`: the pose of frame
/// `child` in frame `parent`.
#[derive(Clone, Debug, PartialEq)]
pub struct TransformStamped {
    /// `header.stamp` \[ns\].
    pub stamp_ns: i64,
    /// `header.frame_id`: the parent frame.
    pub parent: String,
    /// `child_frame_id`.
    pub child: String,
    /// `transform.translation` (x, y, z) \[m\].
    pub translation: [f64; 3],
    /// `transform.rotation` as a quaternion (x, y, z, w).
    pub rotation: [f64; 4],
}

/// The message types haptimap reads.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum MsgKind {
    /// `geometry_msgs/msg/WrenchStamped`.
    Wrench,
    /// `geometry_msgs/msg/PoseStamped`.
    Pose,
    /// `tf2_msgs/msg/TFMessage`.
    Tf,
}

impl MsgKind {
    /// The kind of a type name (`pkg/msg/Type` or `pkg/Type`), `None` for other types.
    pub fn of(type_name: &str) -> Option<MsgKind> {
        match normalize_type_name(type_name).as_str() {
            "geometry_msgs/WrenchStamped" => Some(MsgKind::Wrench),
            "geometry_msgs/PoseStamped" => Some(MsgKind::Pose),
            "tf2_msgs/TFMessage" => Some(MsgKind::Tf),
            _ => None,
        }
    }

    /// Its full ROS 2 name, `pkg/msg/Type`.
    pub fn type_name(self) -> &'static str {
        match self {
            MsgKind::Wrench => "geometry_msgs/msg/WrenchStamped",
            MsgKind::Pose => "geometry_msgs/msg/PoseStamped",
            MsgKind::Tf => "tf2_msgs/msg/TFMessage",
        }
    }
}

/// A decoded message of one of the kinds haptimap reads.
#[derive(Clone, Debug, PartialEq)]
pub enum Ros2Msg {
    /// A wrench.
    Wrench(WrenchStamped),
    /// A pose.
    Pose(PoseStamped),
    /// The transforms of a TF message, in message order.
    Tf(Vec<TransformStamped>),
}

/// `sec` · 10⁹ + `nanosec` \[ns\], saturating (the values are whole numbers from int32/uint32
/// fields, exact in `f64`).
fn stamp_ns(sec: f64, nanosec: f64) -> i64 {
    (sec as i64).saturating_mul(1_000_000_000).saturating_add(nanosec as i64)
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

/// The slots of a flat (non-repeated) message: `N` numbers and one string.
struct Flat<'m, const N: usize> {
    nums: [f64; N],
    frame: &'m [u8],
}

impl<'m, const N: usize> Sink<'m> for Flat<'m, N> {
    #[inline(always)]
    fn num(&mut self, slot: usize, value: f64) {
        if let Some(x) = self.nums.get_mut(slot) {
            *x = value;
        }
    }
    #[inline(always)]
    fn str(&mut self, _slot: usize, value: &'m [u8]) {
        self.frame = value;
    }
}

fn compile_flat(defs: &Definitions, nums: &[&str], strs: &[&str]) -> Result<Plan> {
    let plan = Plan::compile(defs, nums, strs)?;
    let inside = (0..nums.len())
        .filter_map(|i| plan.num_group(i).map(|_| nums.get(i).copied().unwrap_or("?")))
        .chain((0..strs.len()).filter_map(|i| plan.str_group(i).map(|_| strs.get(i).copied().unwrap_or("?"))))
        .next();
    if let Some(path) = inside {
        return Err(Error::Ros2Schema {
            type_name: defs.root_name().to_string(),
            reason: format!("`{path}` is inside a sequence or array, expected a single field"),
        });
    }
    Ok(plan)
}

const WRENCH_NUMS: [&str; 8] = [
    "header.stamp.sec",
    "header.stamp.nanosec",
    "wrench.force.x",
    "wrench.force.y",
    "wrench.force.z",
    "wrench.torque.x",
    "wrench.torque.y",
    "wrench.torque.z",
];

/// Decodes `geometry_msgs/msg/WrenchStamped` messages of one definition.
#[derive(Clone, Debug)]
pub struct WrenchDecoder {
    plan: Plan,
}

impl WrenchDecoder {
    /// Compiles the definition of a channel's schema (`type_name`, `ros2msg` text).
    ///
    /// # Errors
    /// [`Error::Ros2Schema`]: the text does not parse, or lacks a field of a WrenchStamped.
    pub fn new(type_name: &str, text: &str) -> Result<WrenchDecoder> {
        Self::from_definitions(&Definitions::parse(type_name, text)?)
    }

    /// Compiles parsed definitions.
    ///
    /// # Errors
    /// As [`WrenchDecoder::new`].
    pub fn from_definitions(defs: &Definitions) -> Result<WrenchDecoder> {
        Ok(WrenchDecoder { plan: compile_flat(defs, &WRENCH_NUMS, &["header.frame_id"])? })
    }

    /// Decodes one CDR message (with its encapsulation header).
    ///
    /// # Errors
    /// [`Error::Cdr`] when the bytes do not hold a message of this definition.
    pub fn decode(&self, msg: &[u8]) -> Result<WrenchStamped> {
        let (w, frame) = self.decode_ref(msg)?;
        Ok(WrenchStamped { frame_id: text(frame), ..w })
    }

    /// Decodes one message without allocating: the wrench (its `frame_id` left empty) and the
    /// frame id's bytes, borrowed from `msg`.
    ///
    /// # Errors
    /// As [`WrenchDecoder::decode`].
    pub fn decode_ref<'m>(&self, msg: &'m [u8]) -> Result<(WrenchStamped, &'m [u8])> {
        let mut s = Flat { nums: [0.0; 8], frame: &[] };
        self.plan.decode(msg, &mut s)?;
        let [sec, nsec, fx, fy, fz, tx, ty, tz] = s.nums;
        let w = WrenchStamped {
            stamp_ns: stamp_ns(sec, nsec),
            frame_id: String::new(),
            force: [fx, fy, fz],
            torque: [tx, ty, tz],
        };
        Ok((w, s.frame))
    }
}

const POSE_NUMS: [&str; 9] = [
    "header.stamp.sec",
    "header.stamp.nanosec",
    "pose.position.x",
    "pose.position.y",
    "pose.position.z",
    "pose.orientation.x",
    "pose.orientation.y",
    "pose.orientation.z",
    "pose.orientation.w",
];

/// Decodes `geometry_msgs/msg/PoseStamped` messages of one definition.
#[derive(Clone, Debug)]
pub struct PoseDecoder {
    plan: Plan,
}

impl PoseDecoder {
    /// Compiles the definition of a channel's schema (`type_name`, `ros2msg` text).
    ///
    /// # Errors
    /// [`Error::Ros2Schema`]: the text does not parse, or lacks a field of a PoseStamped.
    pub fn new(type_name: &str, text: &str) -> Result<PoseDecoder> {
        Self::from_definitions(&Definitions::parse(type_name, text)?)
    }

    /// Compiles parsed definitions.
    ///
    /// # Errors
    /// As [`PoseDecoder::new`].
    pub fn from_definitions(defs: &Definitions) -> Result<PoseDecoder> {
        Ok(PoseDecoder { plan: compile_flat(defs, &POSE_NUMS, &["header.frame_id"])? })
    }

    /// Decodes one CDR message (with its encapsulation header).
    ///
    /// # Errors
    /// [`Error::Cdr`] when the bytes do not hold a message of this definition.
    pub fn decode(&self, msg: &[u8]) -> Result<PoseStamped> {
        let (p, frame) = self.decode_ref(msg)?;
        Ok(PoseStamped { frame_id: text(frame), ..p })
    }

    /// Decodes one message without allocating: the pose (its `frame_id` left empty) and the
    /// frame id's bytes, borrowed from `msg`.
    ///
    /// # Errors
    /// As [`PoseDecoder::decode`].
    pub fn decode_ref<'m>(&self, msg: &'m [u8]) -> Result<(PoseStamped, &'m [u8])> {
        let mut s = Flat { nums: [0.0; 9], frame: &[] };
        self.plan.decode(msg, &mut s)?;
        let [sec, nsec, px, py, pz, qx, qy, qz, qw] = s.nums;
        let p = PoseStamped {
            stamp_ns: stamp_ns(sec, nsec),
            frame_id: String::new(),
            position: [px, py, pz],
            orientation: [qx, qy, qz, qw],
        };
        Ok((p, s.frame))
    }
}

const TF_NUMS: [&str; 9] = [
    "transforms.header.stamp.sec",
    "transforms.header.stamp.nanosec",
    "transforms.transform.translation.x",
    "transforms.transform.translation.y",
    "transforms.transform.translation.z",
    "transforms.transform.rotation.x",
    "transforms.transform.rotation.y",
    "transforms.transform.rotation.z",
    "transforms.transform.rotation.w",
];
const TF_STRS: [&str; 2] = ["transforms.header.frame_id", "transforms.child_frame_id"];

/// Decodes `tf2_msgs/msg/TFMessage` messages of one definition.
#[derive(Clone, Debug)]
pub struct TfDecoder {
    plan: Plan,
    /// The plan is the standard TFMessage's ([`Plan::is_standard_tf`]): little-endian messages
    /// are read directly ([`standard_tf`]), the plan walked only from where that stops.
    standard: bool,
}

/// One transform of a TF message, its frame names borrowed from the message.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TransformRef<'m> {
    /// `header.stamp` \[ns\].
    pub stamp_ns: i64,
    /// `header.frame_id`: the parent frame.
    pub parent: &'m [u8],
    /// `child_frame_id`.
    pub child: &'m [u8],
    /// `transform.translation` (x, y, z) \[m\].
    pub translation: [f64; 3],
    /// `transform.rotation` (x, y, z, w).
    pub rotation: [f64; 4],
}

/// Hands each transform of a TF message, one per element of `transforms`, to `f`.
struct TfSink<'m, F> {
    nums: [f64; 9],
    parent: &'m [u8],
    child: &'m [u8],
    f: F,
}

impl<'m, F: FnMut(TransformRef<'m>)> Sink<'m> for TfSink<'m, F> {
    fn num(&mut self, slot: usize, value: f64) {
        if let Some(x) = self.nums.get_mut(slot) {
            *x = value;
        }
    }
    fn str(&mut self, slot: usize, value: &'m [u8]) {
        if slot == 0 {
            self.parent = value;
        } else {
            self.child = value;
        }
    }
    fn end(&mut self, _group: usize) {
        let [sec, nsec, x, y, z, qx, qy, qz, qw] = self.nums;
        (self.f)(TransformRef {
            stamp_ns: stamp_ns(sec, nsec),
            parent: self.parent,
            child: self.child,
            translation: [x, y, z],
            rotation: [qx, qy, qz, qw],
        });
    }
}

impl TfDecoder {
    /// Compiles the definition of a channel's schema (`type_name`, `ros2msg` text).
    ///
    /// # Errors
    /// [`Error::Ros2Schema`]: the text does not parse, or its `transforms` is not a sequence (or
    /// array) of messages holding every field of a TransformStamped.
    pub fn new(type_name: &str, text: &str) -> Result<TfDecoder> {
        Self::from_definitions(&Definitions::parse(type_name, text)?)
    }

    /// Compiles parsed definitions.
    ///
    /// # Errors
    /// As [`TfDecoder::new`].
    pub fn from_definitions(defs: &Definitions) -> Result<TfDecoder> {
        let plan = Plan::compile(defs, &TF_NUMS, &TF_STRS)?;
        let groups: Vec<Option<usize>> = (0..TF_NUMS.len())
            .map(|i| plan.num_group(i))
            .chain((0..TF_STRS.len()).map(|i| plan.str_group(i)))
            .collect();
        // Every leaf must come once per element of the one repeated field `transforms`.
        if plan.groups() != 1 || groups.iter().any(|g| *g != Some(0)) {
            return Err(Error::Ros2Schema {
                type_name: defs.root_name().to_string(),
                reason: "`transforms` must be a sequence of transforms whose header, \
                         child_frame_id and transform are single fields"
                    .into(),
            });
        }
        let standard = plan.is_standard_tf();
        Ok(TfDecoder { plan, standard })
    }

    /// Decodes one CDR message (with its encapsulation header) into its transforms.
    ///
    /// # Errors
    /// [`Error::Cdr`] when the bytes do not hold a message of this definition.
    pub fn decode(&self, msg: &[u8]) -> Result<Vec<TransformStamped>> {
        let mut out = Vec::new();
        self.decode_into(msg, &mut out)?;
        Ok(out)
    }

    /// Decodes one message, appending its transforms to `out` (on error, `out` may have
    /// received the transforms before the fault).
    ///
    /// # Errors
    /// As [`TfDecoder::decode`].
    pub fn decode_into(&self, msg: &[u8], out: &mut Vec<TransformStamped>) -> Result<()> {
        self.for_each(msg, |t| {
            out.push(TransformStamped {
                stamp_ns: t.stamp_ns,
                parent: text(t.parent),
                child: text(t.child),
                translation: t.translation,
                rotation: t.rotation,
            })
        })
    }

    /// Decodes one message and hands each of its transforms to `f` as it is read, without
    /// allocating (on error, `f` may have had the transforms before the fault).
    ///
    /// # Errors
    /// As [`TfDecoder::decode`].
    pub fn for_each<'m>(&self, msg: &'m [u8], mut f: impl FnMut(TransformRef<'m>)) -> Result<()> {
        let done = match self.standard {
            true => match standard_tf(msg, &mut f) {
                Ok(()) => return Ok(()),
                Err(done) => done,
            },
            false => 0,
        };
        self.walk(msg, done, f)
    }

    /// Decodes by walking the plan, handing `f` the transforms after the first `skip` (those
    /// [`standard_tf`] handed on before it stopped).
    fn walk<'m>(&self, msg: &'m [u8], skip: usize, mut f: impl FnMut(TransformRef<'m>)) -> Result<()> {
        let mut seen = 0usize;
        let on = |t: TransformRef<'m>| {
            if seen >= skip {
                f(t);
            }
            seen += 1;
        };
        let mut s = TfSink { nums: [0.0; 9], parent: &[], child: &[], f: on };
        self.plan.decode(msg, &mut s)
    }

    /// Whether its messages are read directly ([`Plan::is_standard_tf`]), for the tests.
    #[cfg(test)]
    pub(crate) fn is_standard(&self) -> bool {
        self.standard
    }

    /// [`TfDecoder::for_each`] by the plan alone, for the tests that compare the two.
    #[cfg(test)]
    pub(crate) fn for_each_walked<'m>(&self, msg: &'m [u8], f: impl FnMut(TransformRef<'m>)) -> Result<()> {
        self.walk(msg, 0, f)
    }
}

/// A little-endian `uint32` at `*pos` aligned to 4 (XCDR1: relative to the data).
#[inline(always)]
fn le_u32(data: &[u8], pos: &mut usize) -> Option<u32> {
    let at = (*pos + 3) & !3;
    let b = data.get(at..)?.first_chunk::<4>()?;
    *pos = at + 4;
    Some(u32::from_le_bytes(*b))
}

/// A string at `*pos` (its length, with the NUL, then its bytes), without the NUL.
#[inline(always)]
fn le_string<'m>(data: &'m [u8], pos: &mut usize) -> Option<&'m [u8]> {
    let length = le_u32(data, pos)? as usize;
    if length == 0 {
        return Some(&[]);
    }
    let bytes = data.get(*pos..)?.get(..length)?;
    *pos += length;
    match bytes.split_last() {
        Some((0, text)) => Some(text),
        _ => None,
    }
}

/// One transform of a standard TFMessage at `*pos`.
#[inline(always)]
fn standard_transform<'m>(data: &'m [u8], pos: &mut usize) -> Option<TransformRef<'m>> {
    let sec = le_u32(data, pos)? as i32;
    let nanosec = le_u32(data, pos)?;
    let parent = le_string(data, pos)?;
    let child = le_string(data, pos)?;
    let at = (*pos + 7) & !7;
    let b = data.get(at..)?.first_chunk::<56>()?;
    *pos = at + 56;
    let v = |k: usize| {
        let mut x = [0u8; 8];
        x.copy_from_slice(&b[8 * k..8 * k + 8]);
        f64::from_le_bytes(x)
    };
    Some(TransformRef {
        stamp_ns: stamp_ns(f64::from(sec), f64::from(nanosec)),
        parent,
        child,
        translation: [v(0), v(1), v(2)],
        rotation: [v(3), v(4), v(5), v(6)],
    })
}

/// A little-endian message of the standard TFMessage read as the plan would read it (the same
/// alignment, checks and numbers), each transform handed to `f`. `Err(n)` when it stops — a
/// big-endian or bad header, a count, length or string the plan would refuse — after handing
/// on `n` transforms: the plan is then walked for the rest, and says what is wrong.
fn standard_tf<'m>(msg: &'m [u8], f: &mut impl FnMut(TransformRef<'m>)) -> std::result::Result<(), usize> {
    let [0, 1, _, _, data @ ..] = msg else { return Err(0) };
    let mut pos = 0usize;
    let n = le_u32(data, &mut pos).ok_or(0usize)?;
    // The plan's check: each element takes at least 72 bytes.
    if u64::from(n) * 72 > data.len().saturating_sub(pos) as u64 {
        return Err(0);
    }
    for done in 0..n as usize {
        match standard_transform(data, &mut pos) {
            Some(t) => f(t),
            None => return Err(done),
        }
    }
    Ok(())
}

/// The decoder of one channel, by the kind of its schema.
#[derive(Clone, Debug)]
pub enum Ros2Type {
    /// A WrenchStamped channel.
    Wrench(WrenchDecoder),
    /// A PoseStamped channel.
    Pose(PoseDecoder),
    /// A TFMessage channel.
    Tf(TfDecoder),
}

impl Ros2Type {
    /// Compiles a channel's schema: its name (`geometry_msgs/msg/WrenchStamped` or
    /// `geometry_msgs/WrenchStamped`, …) picks the kind, its `ros2msg` text the layout.
    ///
    /// # Errors
    /// [`Error::Ros2Schema`]: a type haptimap does not read, or a definition that does not parse
    /// or lacks a field.
    pub fn new(type_name: &str, text: &str) -> Result<Ros2Type> {
        let Some(kind) = MsgKind::of(type_name) else {
            return Err(Error::Ros2Schema {
                type_name: type_name.to_string(),
                reason: "not a type haptimap reads (geometry_msgs/msg/WrenchStamped, \
                         geometry_msgs/msg/PoseStamped, tf2_msgs/msg/TFMessage)"
                    .into(),
            });
        };
        let defs = Definitions::parse(type_name, text)?;
        Ok(match kind {
            MsgKind::Wrench => Ros2Type::Wrench(WrenchDecoder::from_definitions(&defs)?),
            MsgKind::Pose => Ros2Type::Pose(PoseDecoder::from_definitions(&defs)?),
            MsgKind::Tf => Ros2Type::Tf(TfDecoder::from_definitions(&defs)?),
        })
    }

    /// Compiles an MCAP schema record, which must have the encoding `ros2msg` and UTF-8 text.
    ///
    /// # Errors
    /// As [`Ros2Type::new`], and [`Error::Ros2Schema`] for another encoding or non-UTF-8 text.
    pub fn from_schema(schema: &mcap::Schema<'_>) -> Result<Ros2Type> {
        if schema.encoding != super::SCHEMA_ENCODING {
            return Err(Error::Ros2Schema {
                type_name: schema.name.clone(),
                reason: format!(
                    "schema encoding `{}` is not supported (only `{}`)",
                    schema.encoding,
                    super::SCHEMA_ENCODING
                ),
            });
        }
        let text = std::str::from_utf8(&schema.data).map_err(|e| Error::Ros2Schema {
            type_name: schema.name.clone(),
            reason: format!("the schema text is not UTF-8 (at byte {})", e.valid_up_to()),
        })?;
        Self::new(&schema.name, text)
    }

    /// Its kind.
    pub fn kind(&self) -> MsgKind {
        match self {
            Ros2Type::Wrench(_) => MsgKind::Wrench,
            Ros2Type::Pose(_) => MsgKind::Pose,
            Ros2Type::Tf(_) => MsgKind::Tf,
        }
    }

    /// Decodes one CDR message of this channel.
    ///
    /// # Errors
    /// [`Error::Cdr`] when the bytes do not hold a message of this definition.
    pub fn decode(&self, msg: &[u8]) -> Result<Ros2Msg> {
        Ok(match self {
            Ros2Type::Wrench(d) => Ros2Msg::Wrench(d.decode(msg)?),
            Ros2Type::Pose(d) => Ros2Msg::Pose(d.decode(msg)?),
            Ros2Type::Tf(d) => Ros2Msg::Tf(d.decode(msg)?),
        })
    }

    /// Decodes a WrenchStamped message of this channel.
    ///
    /// # Errors
    /// [`Error::Cdr`] for bad bytes; [`Error::Ros2Schema`] when the channel is of another kind.
    pub fn decode_wrench(&self, msg: &[u8]) -> Result<WrenchStamped> {
        match self {
            Ros2Type::Wrench(d) => d.decode(msg),
            _ => Err(self.wrong_kind(MsgKind::Wrench)),
        }
    }

    /// Decodes a PoseStamped message of this channel.
    ///
    /// # Errors
    /// As [`Ros2Type::decode_wrench`].
    pub fn decode_pose(&self, msg: &[u8]) -> Result<PoseStamped> {
        match self {
            Ros2Type::Pose(d) => d.decode(msg),
            _ => Err(self.wrong_kind(MsgKind::Pose)),
        }
    }

    /// Decodes the transforms of a TFMessage of this channel.
    ///
    /// # Errors
    /// As [`Ros2Type::decode_wrench`].
    pub fn decode_tf(&self, msg: &[u8]) -> Result<Vec<TransformStamped>> {
        match self {
            Ros2Type::Tf(d) => d.decode(msg),
            _ => Err(self.wrong_kind(MsgKind::Tf)),
        }
    }

    fn wrong_kind(&self, asked: MsgKind) -> Error {
        Error::Ros2Schema {
            type_name: self.kind().type_name().to_string(),
            reason: format!("the channel does not hold {} messages", asked.type_name()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::cdr::tests::W;
    use super::*;

    const SEP: &str = "================================================================================";

    fn wrench_text() -> String {
        format!(
            "std_msgs/Header header\ngeometry_msgs/Wrench wrench\n{SEP}\nMSG: std_msgs/Header\n\
             builtin_interfaces/Time stamp\nstring frame_id\n{SEP}\nMSG: geometry_msgs/Wrench\n\
             geometry_msgs/Vector3 force\ngeometry_msgs/Vector3 torque\n{SEP}\n\
             MSG: geometry_msgs/Vector3\nfloat64 x\nfloat64 y\nfloat64 z\n"
        )
    }

    fn pose_text() -> String {
        format!(
            "std_msgs/Header header\nPose pose\n{SEP}\nMSG: std_msgs/Header\n\
             builtin_interfaces/Time stamp\nstring frame_id\n{SEP}\nMSG: geometry_msgs/Pose\n\
             Point position\nQuaternion orientation\n{SEP}\nMSG: geometry_msgs/Point\n\
             float64 x\nfloat64 y\nfloat64 z\n{SEP}\nMSG: geometry_msgs/Quaternion\n\
             float64 x 0\nfloat64 y 0\nfloat64 z 0\nfloat64 w 1\n"
        )
    }

    fn tf_text() -> String {
        format!(
            "geometry_msgs/TransformStamped[] transforms\n{SEP}\nMSG: geometry_msgs/TransformStamped\n\
             std_msgs/Header header\nstring child_frame_id\nTransform transform\n{SEP}\n\
             MSG: std_msgs/Header\nbuiltin_interfaces/Time stamp\nstring frame_id\n{SEP}\n\
             MSG: geometry_msgs/Transform\nVector3 translation\nQuaternion rotation\n{SEP}\n\
             MSG: geometry_msgs/Vector3\nfloat64 x\nfloat64 y\nfloat64 z\n{SEP}\n\
             MSG: geometry_msgs/Quaternion\nfloat64 x\nfloat64 y\nfloat64 z\nfloat64 w\n"
        )
    }

    fn header(w: &mut W, sec: i32, nsec: u32, frame: &str) {
        w.i32(sec).u32(nsec).str(frame);
    }

    pub(crate) fn wrench_bytes(big: bool) -> Vec<u8> {
        let mut w = W::new(big);
        header(&mut w, 1_700_000_000, 123_456_789, "ft_sensor");
        for v in [1.5, -2.25, 10.0, 0.125, -0.5, 3.0] {
            w.f64(v);
        }
        w.buf
    }

    #[test]
    fn wrench_both_byte_orders() {
        let d = WrenchDecoder::new("geometry_msgs/msg/WrenchStamped", &wrench_text()).unwrap();
        for big in [false, true] {
            let bytes = wrench_bytes(big);
            // 4 header + 8 stamp + 4 length + 10 "ft_sensor\0" + 2 padding + 48.
            assert_eq!(bytes.len(), 76);
            let m = d.decode(&bytes).unwrap();
            assert_eq!(
                m,
                WrenchStamped {
                    stamp_ns: 1_700_000_000_123_456_789,
                    frame_id: "ft_sensor".into(),
                    force: [1.5, -2.25, 10.0],
                    torque: [0.125, -0.5, 3.0],
                }
            );
        }
    }

    #[test]
    fn pose_both_byte_orders_and_negative_stamp() {
        let d = PoseDecoder::new("geometry_msgs/PoseStamped", &pose_text()).unwrap();
        for big in [false, true] {
            let mut w = W::new(big);
            header(&mut w, -2, 300_000_000, "world");
            for v in [0.1, 0.2, 0.3, 0.0, 0.0, 0.6, 0.8] {
                w.f64(v);
            }
            let m = d.decode(&w.buf).unwrap();
            assert_eq!(m.stamp_ns, -1_700_000_000);
            assert_eq!(m.frame_id, "world");
            assert_eq!(m.position, [0.1, 0.2, 0.3]);
            assert_eq!(m.orientation, [0.0, 0.0, 0.6, 0.8]);
        }
    }

    #[test]
    fn tf_both_byte_orders() {
        let d = TfDecoder::new("tf2_msgs/msg/TFMessage", &tf_text()).unwrap();
        for big in [false, true] {
            let mut w = W::new(big);
            w.u32(2);
            header(&mut w, 5, 6, "world");
            w.str("ft_sensor");
            for v in [1.0, 2.0, 3.0, 0.0, 0.0, 0.0, 1.0] {
                w.f64(v);
            }
            header(&mut w, 7, 8, "ft_sensor");
            w.str("roller");
            for v in [0.0, 0.0, -0.1, 0.5, 0.5, 0.5, 0.5] {
                w.f64(v);
            }
            let t = d.decode(&w.buf).unwrap();
            assert_eq!(t.len(), 2);
            assert_eq!(t[0].stamp_ns, 5_000_000_006);
            assert_eq!((t[0].parent.as_str(), t[0].child.as_str()), ("world", "ft_sensor"));
            assert_eq!(t[0].translation, [1.0, 2.0, 3.0]);
            assert_eq!(t[0].rotation, [0.0, 0.0, 0.0, 1.0]);
            assert_eq!(t[1].stamp_ns, 7_000_000_008);
            assert_eq!((t[1].parent.as_str(), t[1].child.as_str()), ("ft_sensor", "roller"));
            assert_eq!(t[1].translation, [0.0, 0.0, -0.1]);
            assert_eq!(t[1].rotation, [0.5, 0.5, 0.5, 0.5]);
            // An empty TF message.
            let mut w = W::new(big);
            w.u32(0);
            assert!(d.decode(&w.buf).unwrap().is_empty());
        }
    }

    #[test]
    fn extra_and_reordered_fields_are_found_by_name() {
        let text = format!(
            "uint32 seq\nWrench wrench\nstd_msgs/Header header\nstring note\n{SEP}\n\
             MSG: geometry_msgs/Wrench\nVector3 torque\nfloat32 quality\nVector3 force\n{SEP}\n\
             MSG: geometry_msgs/Vector3\nfloat64 z\nfloat64 x\nfloat64 y\n{SEP}\n\
             MSG: std_msgs/Header\nbuiltin_interfaces/Time stamp\nstring frame_id\nuint8[] extra\n"
        );
        let d = WrenchDecoder::new("geometry_msgs/msg/WrenchStamped", &text).unwrap();
        let mut w = W::new(false);
        w.u32(99);
        w.f64(30.0).f64(10.0).f64(20.0); // torque z, x, y
        w.f32(0.5);
        w.f64(3.0).f64(1.0).f64(2.0); // force z, x, y
        w.i32(1).u32(2).str("s");
        w.u32(3).u8(1).u8(2).u8(3);
        w.str("a note");
        let m = d.decode(&w.buf).unwrap();
        assert_eq!(m.force, [1.0, 2.0, 3.0]);
        assert_eq!(m.torque, [10.0, 20.0, 30.0]);
        assert_eq!((m.stamp_ns, m.frame_id.as_str()), (1_000_000_002, "s"));
    }

    #[test]
    fn missing_or_mistyped_fields_are_refused() {
        let text = wrench_text().replace("geometry_msgs/Vector3 torque\n", "");
        let e = WrenchDecoder::new("geometry_msgs/WrenchStamped", &text).unwrap_err().to_string();
        assert!(e.contains("no numeric field `wrench.torque.x`"), "{e}");
        let text = wrench_text().replace("string frame_id", "uint32 frame_id");
        let e = WrenchDecoder::new("geometry_msgs/WrenchStamped", &text).unwrap_err().to_string();
        assert!(e.contains("`header.frame_id`") && e.contains("is a uint32, not a string"), "{e}");
        let text = tf_text().replace("TransformStamped[] transforms", "TransformStamped transforms");
        let e = TfDecoder::new("tf2_msgs/TFMessage", &text).unwrap_err().to_string();
        assert!(e.contains("must be a sequence"), "{e}");
        let text = wrench_text().replace("std_msgs/Header header", "std_msgs/Header[1] header");
        let e = WrenchDecoder::new("geometry_msgs/WrenchStamped", &text).unwrap_err().to_string();
        assert!(e.contains("inside a sequence or array"), "{e}");
    }

    #[test]
    fn ros2_type_dispatches_by_name() {
        let t = Ros2Type::new("geometry_msgs/WrenchStamped", &wrench_text()).unwrap();
        assert_eq!(t.kind(), MsgKind::Wrench);
        let bytes = wrench_bytes(false);
        assert!(matches!(t.decode(&bytes).unwrap(), Ros2Msg::Wrench(w) if w.force[0] == 1.5));
        assert_eq!(t.decode_wrench(&bytes).unwrap().torque[2], 3.0);
        let e = t.decode_pose(&bytes).unwrap_err().to_string();
        assert!(e.contains("does not hold geometry_msgs/msg/PoseStamped"), "{e}");
        assert!(t.decode_tf(&bytes).is_err());
        let e = Ros2Type::new("sensor_msgs/msg/Imu", "float64 x\n").unwrap_err().to_string();
        assert!(e.contains("not a type haptimap reads"), "{e}");
        assert_eq!(MsgKind::of("tf2_msgs/msg/TFMessage"), Some(MsgKind::Tf));
        assert_eq!(MsgKind::of("geometry_msgs/PoseStamped"), Some(MsgKind::Pose));
        let schema = mcap::Schema {
            id: 1,
            name: "geometry_msgs/msg/WrenchStamped".into(),
            encoding: "ros2idl".into(),
            data: std::borrow::Cow::Borrowed(b"module x {};"),
        };
        let e = Ros2Type::from_schema(&schema).unwrap_err().to_string();
        assert!(e.contains("schema encoding `ros2idl` is not supported"), "{e}");
    }

    #[test]
    fn every_truncation_is_an_error() {
        let d = Ros2Type::new("geometry_msgs/msg/WrenchStamped", &wrench_text()).unwrap();
        let p = Ros2Type::new("geometry_msgs/msg/PoseStamped", &pose_text()).unwrap();
        let tf = Ros2Type::new("tf2_msgs/msg/TFMessage", &tf_text()).unwrap();
        for big in [false, true] {
            let mut pose = W::new(big);
            header(&mut pose, 1, 2, "world");
            for v in [0.1, 0.2, 0.3, 0.0, 0.0, 0.0, 1.0] {
                pose.f64(v);
            }
            let mut tfm = W::new(big);
            tfm.u32(2);
            for child in ["a", "bcd"] {
                header(&mut tfm, 1, 2, "world");
                tfm.str(child);
                for v in [0.1, 0.2, 0.3, 0.0, 0.0, 0.0, 1.0] {
                    tfm.f64(v);
                }
            }
            for (dec, bytes) in [(&d, wrench_bytes(big)), (&p, pose.buf), (&tf, tfm.buf)] {
                for n in 0..bytes.len() {
                    let e = dec.decode(&bytes[..n]).unwrap_err();
                    assert!(matches!(e, Error::Cdr { .. }), "{:?} {n}: {e}", dec.kind());
                }
                assert!(dec.decode(&bytes).is_ok());
            }
        }
    }
}
