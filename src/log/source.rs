//! A recorded log as a sample stream: the wrench and the sensor pose, paired by time, corrected,
//! as the mapper wants them.
//!
//! Two kinds of log are read, as a file or a rosbag2 bag folder ([`super::rosbag2`]):
//! - haptimap's own (a `haptimap.run` metadata record says so): everything the mapper needs is
//!   in the metadata, no flags needed; the samples come out bit-identical to the ones the online
//!   mapper saw, so the offline map equals the online one;
//! - ROS 2 bags (profile `ros2`, CDR): `geometry_msgs/msg/WrenchStamped` for the wrench; the
//!   sensor's pose from the TF tree (`/tf` and `/tf_static`, [`super::tf`]) or a
//!   `geometry_msgs/msg/PoseStamped` topic ([`super::pairing`]); what the bag does not say —
//!   the sensor's bias, the wrench's sign, the roller's lever arm — from the data
//!   ([`super::calibrate`]), unless [`LogOptions`] give it.
//!
//! Per wrench message: checks (NaN or infinity, values beyond any sensor, a stamp going
//! backwards: skipped and counted), pairing with the pose at its stamp, then the corrections
//! (sign, the tool's gravity and inertia, bias, low-pass). The samples keep the wrench in the
//! sensor frame and the pose as it came; the mappers see them in their plane
//! ([`crate::robot::Plane`]), which turns the wrench and the roller offset into the world with
//! the pose's orientation.

use super::calibrate::{self, Conditioner, Tare};
pub use super::pairing::WrenchMsg;
use super::pairing::{Candidates, Pairer, PoseSource};
use super::reader::{self, ChannelInfo, Event, ReadReport};
use super::ros2;
use super::rosbag2;
use super::writer::{LOG_FORMAT, RUN_METADATA};
use crate::config::RunConfig;
use crate::error::{Error, Result};
use crate::map::{MapParams, Mapper};
use crate::math::{na, Isometry3, Vector3, Wrench6};
use crate::robot::{Payload, Plane, Sample, Tool};
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::Path;
use std::rc::Rc;
use std::sync::Arc;

type Quat = na::UnitQuaternion<f64>;

/// Most warnings kept in a summary.
const MAX_WARNINGS: usize = 100;
/// The largest force or torque component a sample may have \[N, N·m\]: beyond any sensor, and
/// small enough that no product of two overflows.
pub const MAX_WRENCH: f64 = 1e6;
/// The longest a log may last, from its first stamp \[ns\] (a million seconds, 11.6 days, as
/// a map's times may).
pub const MAX_LOG_SPAN_NS: i64 = 1_000_000_000_000_000;
/// The largest coordinate of a pose \[m\].
pub const MAX_POSITION: f64 = 1e6;
/// The `custom_data` key of a bag folder's `metadata.yaml` that holds its tool (a [`Tool`] as
/// JSON).
pub const CUSTOM_TOOL: &str = "haptimap.tool";
/// The `custom_data` key that holds the mass below the sensor (a [`Payload`] as JSON).
pub const CUSTOM_PAYLOAD: &str = "haptimap.payload";
/// The flag that maps with the given geometry when the data contradict it.
pub const TRUST_FLAG: &str = "--trust-flags";

/// The sign convention of a logged wrench.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, clap::ValueEnum)]
pub enum WrenchSign {
    /// The wrench the environment exerts on the tool (haptimap's convention).
    #[default]
    EnvOnTool,
    /// The wrench the tool exerts on the environment (many sensors' convention).
    ToolOnEnv,
}

impl WrenchSign {
    /// `env-on-tool` or `tool-on-env`.
    pub fn as_str(self) -> &'static str {
        match self {
            WrenchSign::EnvOnTool => "env-on-tool",
            WrenchSign::ToolOnEnv => "tool-on-env",
        }
    }
}

/// A setting given, or left to the data.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Given<T> {
    /// Estimated from the data.
    Auto,
    /// As given.
    Value(T),
}

/// How to read a log; every field `None`/default means: from the log's own metadata, else the
/// usual choice.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct LogOptions {
    /// Topic of the wrench (default: the one with a wrench type).
    pub wrench_topic: Option<String>,
    /// Topic of the sensor pose: a PoseStamped topic, or `/tf` (default: the TF tree when it
    /// holds the sensor frame, else the PoseStamped topic).
    pub pose_topic: Option<String>,
    /// Parent and child frame of the sensor's transform (the fixed and the sensor frame).
    pub tf_frames: Option<(String, String)>,
    /// The fixed frame of the TF tree (default: the root of the sensor frame's tree).
    pub fixed_frame: Option<String>,
    /// The sensor frame (default: the wrench's `header.frame_id`).
    pub sensor_frame: Option<String>,
    /// Roller radius \[m\] (default: the log's, else 0.02).
    pub roller_radius: Option<f64>,
    /// Roller axis in the sensor frame (x, y, z) \[m\] (default: the log's, else from the
    /// torques).
    pub roller_offset: Option<Given<[f64; 3]>>,
    /// Sign convention of the wrench (default: the log's, else from the first press).
    pub wrench_sign: Option<Given<WrenchSign>>,
    /// The motion plane (default xz).
    pub plane: Option<Plane>,
    /// The sensor's bias (default: none for haptimap's logs, the no-contact stretch before the
    /// first press for others).
    pub tare: Option<Tare>,
    /// Cut-off of a first-order low-pass on the wrench \[Hz\].
    pub lowpass: Option<f64>,
    /// Mass below the sensor \[kg\] (default: the log's, else none).
    pub tool_mass: Option<f64>,
    /// Its centre of mass in the sensor frame \[m\] (default: the roller axis).
    pub tool_com: Option<[f64; 3]>,
    /// Map with the given offset and sign even when the data contradict them.
    pub trust_flags: bool,
    /// How the file is read (the largest chunk).
    pub read: reader::ReadOptions,
}

/// What the log is and how it was read.
#[derive(Clone, Debug, Default)]
pub struct LogSummary {
    /// The reader's report: messages, damage, warnings.
    pub read: ReadReport,
    /// The run configuration of a haptimap log.
    pub run: Option<RunConfig>,
    /// The mapper's settings a haptimap log was made with.
    pub map_params: Option<MapParams>,
    /// The tool used for the samples (its axis offset as estimated, when it was).
    pub tool: Tool,
    /// The motion plane.
    pub plane: Plane,
    /// The wrench topic used.
    pub wrench_topic: Option<String>,
    /// The pose topic used (`/tf` for the TF tree).
    pub pose_topic: Option<String>,
    /// The TF chain used, fixed frame first (`world → base_link → tool0 → ft_sensor`).
    pub tf_chain: Option<String>,
    /// Why no pose could be had, when none could.
    pub pose_problem: Option<String>,
    /// Samples produced.
    pub samples: u64,
    /// The wrench messages' mean rate \[Hz\].
    pub wrench_rate_hz: Option<f64>,
    /// Wrench messages that did not decode.
    pub undecodable: u64,
    /// Messages with a NaN or infinite value.
    pub non_finite: u64,
    /// Messages whose stamp went backwards, repeated the last one, or lies too far from the
    /// first to be a time of this log.
    pub backwards: u64,
    /// Messages with a value beyond any sensor's or robot's range (|F|, |τ| or a coordinate above
    /// 1e6, a rotation that is not one).
    pub out_of_range: u64,
    /// Settings of the log's own metadata that were refused (each with a warning).
    pub bad_metadata: u64,
    /// Channels whose schema did not parse: (topic, why).
    pub schema_errors: Vec<(String, String)>,
    /// Wrench messages with no pose to pair with (before the first or after the last, in a gap).
    pub unpaired: u64,
    /// Wrench messages in another frame than the sensor's (their pose is not in the TF chain).
    pub other_frame: u64,
    /// Wrench messages stamped before the first pose or after the last: not mapped, and not a
    /// loss (a driver's wrench stream starts before its arm's TF and ends after it).
    pub outside_poses: u64,
    /// Every channel seen: (topic, schema name, message encoding).
    pub channels: Vec<(String, String, String)>,
    /// What the data said of the bias, the sign and the lever arm.
    pub calibration: calibrate::Report,
    /// Transforms the TF buffer refused.
    pub tf_counts: super::tf::TfCounts,
}

impl LogSummary {
    /// Samples refused for bad values or times, or with no pose.
    pub fn refused(&self) -> u64 {
        self.undecodable
            + self.non_finite
            + self.backwards
            + self.unpaired
            + self.out_of_range
            + self.other_frame
    }

    fn warn(&mut self, w: String) {
        if self.read.warnings.len() < MAX_WARNINGS {
            self.read.warnings.push(w);
        }
    }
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

/// A JSON time of haptimap's logs: seconds and nanoseconds.
#[derive(Deserialize)]
pub(super) struct JTime {
    sec: i64,
    nsec: i64,
}
/// A JSON 3-vector of haptimap's logs.
#[derive(Deserialize)]
pub(super) struct JV3 {
    pub(super) x: f64,
    pub(super) y: f64,
    pub(super) z: f64,
}
#[derive(Deserialize)]
struct JQ {
    x: f64,
    y: f64,
    z: f64,
    w: f64,
}
#[derive(Deserialize)]
struct JWrench {
    timestamp: JTime,
    force: JV3,
    torque: JV3,
}
#[derive(Deserialize)]
struct JPose {
    position: JV3,
    orientation: JQ,
}
#[derive(Deserialize)]
struct JPoseInFrame {
    timestamp: JTime,
    pose: JPose,
}

/// How the messages of a channel are decoded.
enum Decoder {
    JsonWrench,
    JsonPose,
    Ros2(ros2::Ros2Type),
}

/// A JSON time in nanoseconds (saturating).
pub(super) fn stamp(t: &JTime) -> i64 {
    t.sec.saturating_mul(1_000_000_000).saturating_add(t.nsec)
}

impl Decoder {
    /// The decoder for a channel, by its encoding and schema name.
    fn for_channel(c: &ChannelInfo) -> std::result::Result<Option<Decoder>, String> {
        let Some(schema) = &c.schema else { return Ok(None) };
        let name = schema.name.as_str();
        match (c.message_encoding.as_str(), name) {
            ("json", "haptimap.WrenchStamped") => Ok(Some(Decoder::JsonWrench)),
            ("json", "foxglove.PoseInFrame") => Ok(Some(Decoder::JsonPose)),
            (ros2::MESSAGE_ENCODING, _) if schema.encoding == ros2::SCHEMA_ENCODING => {
                if ros2::MsgKind::of(name).is_none() {
                    return Ok(None);
                }
                let text = std::str::from_utf8(&schema.data)
                    .map_err(|e| format!("schema text is not UTF-8: {e}"))?;
                Ok(Some(Decoder::Ros2(ros2::Ros2Type::new(name, text).map_err(|e| e.to_string())?)))
            }
            _ => Ok(None),
        }
    }

    fn role(&self, topic: &str) -> Role {
        match self {
            Decoder::JsonWrench => Role::Wrench,
            Decoder::JsonPose => Role::Pose,
            Decoder::Ros2(t) => match t.kind() {
                ros2::MsgKind::Wrench => Role::Wrench,
                ros2::MsgKind::Pose => Role::Pose,
                ros2::MsgKind::Tf => Role::Tf { is_static: is_static_tf(topic) },
            },
        }
    }
}

/// A setting of a log's metadata: JSON that parses and passes its checks, or why not.
fn checked<T: serde::de::DeserializeOwned>(
    text: &str,
    validate: impl Fn(&T) -> Result<()>,
) -> std::result::Result<T, String> {
    let v: T = serde_json::from_str(text).map_err(|e| e.to_string())?;
    validate(&v).map_err(|e| e.to_string())?;
    Ok(v)
}

/// Whether a TF topic holds static transforms (`/tf_static`, or a namespaced one).
pub fn is_static_tf(topic: &str) -> bool {
    topic == "/tf_static" || topic.ends_with("/tf_static") || topic == "tf_static"
}

/// What a channel is to the stream.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Role {
    Wrench,
    Pose,
    Tf { is_static: bool },
}

/// Reads a log — an MCAP file, or a rosbag2 bag folder — and hands each sample to `on_sample`
/// in order, with what is known of the log so far (its tool and settings come from its
/// metadata, which precedes the samples).
///
/// # Errors
/// [`Error::Io`] when the file cannot be read; [`Error::BadLog`] when it is not an MCAP file or
/// bag folder (a sqlite3 or ROS 1 bag is named, with how to convert it), has no usable wrench
/// or pose topic (the message lists the topics and types it has), or when a given roller offset
/// or wrench sign contradicts the data (the message gives the estimate).
pub fn read_samples(
    path: &Path,
    opts: &LogOptions,
    on_sample: impl FnMut(&Sample, &LogSummary),
) -> Result<LogSummary> {
    let input = rosbag2::open(path)?;
    let folder = input.metadata().cloned();
    samples_of(path, opts, folder.as_ref(), on_sample, |on_event| rosbag2::read(&input, &opts.read, on_event))
}

/// [`read_samples`] on an MCAP file in memory (`name` names it in messages): for tests and
/// fuzzing.
///
/// # Errors
/// As [`read_samples`].
pub fn read_samples_bytes(
    data: &[u8],
    name: &Path,
    opts: &LogOptions,
    on_sample: impl FnMut(&Sample, &LogSummary),
) -> Result<LogSummary> {
    samples_of(name, opts, None, on_sample, |on_event| reader::read_bytes(data, name, &opts.read, on_event))
}

/// The sample stream of what `read` hands on.
fn samples_of(
    path: &Path,
    opts: &LogOptions,
    folder: Option<&rosbag2::Metadata>,
    mut on_sample: impl FnMut(&Sample, &LogSummary),
    read: impl FnOnce(&mut dyn FnMut(Event<'_>)) -> Result<ReadReport>,
) -> Result<LogSummary> {
    let mut st = Stream::new(opts.clone());
    if let Some(m) = folder {
        st.folder_metadata(m);
    }
    let report = read(&mut |ev| st.event(ev, &mut on_sample))?;
    st.finish(&mut on_sample);
    let covered = st.cond.as_ref().is_some_and(Conditioner::tare_covers_all);
    let refusal = st.cond.as_ref().and_then(|c| c.refusal().map(str::to_string));
    let mut summary = st.summary;
    // The reader's warnings first, then what the stream itself said (schemas, metadata).
    let said = std::mem::take(&mut summary.read.warnings);
    summary.read = report;
    summary.read.warnings.extend(said);
    if let Some(r) = refusal {
        return Err(Error::BadLog { path: path.to_path_buf(), reason: r });
    }
    if covered {
        let s = match opts.tare {
            Some(Tare::Seconds(s)) => s,
            _ => 0.0,
        };
        return Err(Error::BadLog {
            path: path.to_path_buf(),
            reason: format!(
                "--tare {s} s is as long as the log's wrenches: nothing is left to map; give a shorter --tare, or --tare auto"
            ),
        });
    }
    let no_pose = summary.pose_topic.is_none() || (summary.samples == 0 && summary.pose_problem.is_some());
    if summary.wrench_topic.is_none() || no_pose {
        let mut list: Vec<String> =
            summary.channels.iter().map(|(t, s, e)| format!("{t} ({s}, {e})")).collect();
        list.sort();
        list.dedup();
        let what = if summary.wrench_topic.is_none() { "wrench" } else { "pose" };
        let asked = match what {
            "wrench" => opts.wrench_topic.as_deref(),
            _ => opts.pose_topic.as_deref(),
        };
        let has = if list.is_empty() { "no channels".to_string() } else { list.join(", ") };
        let mut reason = match (&summary.pose_problem, what) {
            (Some(why), "pose") => format!("no pose for the wrenches: {why} (the log has {has})"),
            _ => format!(
                "no {what} topic{}: the log has {has}",
                asked.map(|t| format!(" `{t}`")).unwrap_or_default()
            ),
        };
        for (topic, e) in &summary.schema_errors {
            reason.push_str(&format!("; the schema of {topic} does not parse: {e}"));
        }
        if let Some(damage) = damage_said(&summary.read) {
            // The cause first: a cut or damaged file, then what it does not have.
            reason = format!("{damage}; so {reason}");
        }
        return Err(Error::BadLog { path: path.to_path_buf(), reason });
    }
    Ok(summary)
}

/// What damage the reader found, in one sentence (none when the file is clean).
pub fn damage_said(r: &ReadReport) -> Option<String> {
    if r.is_clean() {
        return None;
    }
    let mut what = damage_parts(r);
    if what.is_empty() {
        what.push("the log is damaged".to_string());
    }
    let first = r.warnings.first().map(|w| format!(" ({w})")).unwrap_or_default();
    Some(format!("{}{first}", what.join(", ")))
}

/// The records of unknown opcode the reader skipped, when there were any: not damage (the
/// spec reserves opcodes for private records and for its own future ones), but said.
pub fn unknown_records_said(r: &ReadReport) -> Option<String> {
    (r.unknown_records > 0).then(|| {
        format!(
            "{} records of unknown opcode skipped (the MCAP spec allows them: private or newer records)",
            r.unknown_records
        )
    })
}

/// What the reader lost or skipped, one clause each (empty for a clean file).
pub fn damage_parts(r: &ReadReport) -> Vec<String> {
    let mut what = Vec::new();
    if let Some(at) = r.truncated_at {
        what.push(format!("the log is cut at byte {at}"));
    }
    if r.summary_damaged {
        what.push("its summary is damaged".to_string());
    }
    for (n, label) in [
        (r.chunks_skipped, "chunks skipped"),
        (r.messages_lost, "messages lost"),
        (r.bytes_lost, "bytes not readable"),
        (r.unknown_channel, "messages on undeclared channels"),
        (r.conflicts, "schemas or channels defined twice differently"),
        (r.oversized_records, "records too large to read"),
        (r.missing_files, "files of the bag folder missing"),
    ] {
        if n > 0 {
            what.push(format!("{n} {label}"));
        }
    }
    what
}

/// The streaming state of [`read_samples`].
struct Stream {
    opts: LogOptions,
    summary: LogSummary,
    /// The channels of the file being read, by id (a bag folder's files number them anew).
    /// (Each message takes its channel's decoder out: an `Rc`, whose count is not atomic, as
    /// the stream stays on its thread.)
    channels: BTreeMap<u16, Option<(Rc<Decoder>, Role)>>,
    schema_decoders: BTreeMap<(u16, String), Option<Rc<Decoder>>>,
    /// Whether a haptimap log's metadata was read.
    own: bool,
    /// The tool of the log (its metadata, or the bag folder's `custom_data`).
    log_tool: Option<Tool>,
    /// The payload of the bag folder's `custom_data`.
    log_payload: Option<Payload>,
    cands: Candidates,
    t0: Option<i64>,
    first_wrench: Option<i64>,
    wrenches: u64,
    last_wrench: Option<i64>,
    last_pose: Option<i64>,
    pairer: Pairer,
    cond: Option<Conditioner>,
}

impl Stream {
    fn new(opts: LogOptions) -> Self {
        let want_acc = opts.tool_mass.is_some_and(|m| m > 0.0);
        let (fixed, sensor) = match &opts.tf_frames {
            Some((p, c)) => (Some(p.clone()), Some(c.clone())),
            None => (None, None),
        };
        let cands = Candidates {
            asked: opts.pose_topic.clone().map(|t| (t, None)),
            sensor_frame: opts.sensor_frame.clone().or(sensor),
            fixed_frame: opts.fixed_frame.clone().or(fixed),
            tf_asked: opts.tf_frames.is_some() || opts.fixed_frame.is_some() || opts.sensor_frame.is_some(),
            ..Default::default()
        };
        let mut st = Stream {
            summary: LogSummary {
                tool: Tool::default(),
                plane: opts.plane.unwrap_or_default(),
                ..Default::default()
            },
            opts,
            channels: BTreeMap::new(),
            schema_decoders: BTreeMap::new(),
            own: false,
            log_tool: None,
            log_payload: None,
            cands,
            t0: None,
            first_wrench: None,
            wrenches: 0,
            last_wrench: None,
            last_pose: None,
            pairer: Pairer::new(want_acc),
            cond: None,
        };
        st.apply_tool();
        st
    }

    /// The tool as the options say, over what the log says.
    fn apply_tool(&mut self) {
        if let Some(t) = self.log_tool {
            self.summary.tool = t;
        }
        if let Some(r) = self.opts.roller_radius {
            self.summary.tool.radius = r;
        }
        if let Some(Given::Value(o)) = self.opts.roller_offset {
            self.summary.tool.axis_offset = Vector3::from(o);
        }
    }

    /// What a bag folder's `metadata.yaml` says: its `custom_data` may carry the tool and the
    /// payload.
    fn folder_metadata(&mut self, m: &rosbag2::Metadata) {
        if let Some(t) = m.custom_data.get(CUSTOM_TOOL) {
            match checked(t, Tool::validate) {
                Ok(t) => self.log_tool = Some(t),
                Err(e) => self.bad_metadata(format!("custom_data `{CUSTOM_TOOL}` is refused ({e})")),
            }
        }
        if let Some(p) = m.custom_data.get(CUSTOM_PAYLOAD) {
            match checked(p, Payload::validate) {
                Ok(p) => self.log_payload = Some(p),
                Err(e) => self.bad_metadata(format!("custom_data `{CUSTOM_PAYLOAD}` is refused ({e})")),
            }
        }
        self.apply_tool();
    }

    /// The corrections' settings, from the options over what the log says.
    fn settings(&self) -> calibrate::Settings {
        let knows_tool = self.own || self.log_tool.is_some();
        let offset = match self.opts.roller_offset {
            Some(Given::Value(o)) => Some(Vector3::from(o)),
            Some(Given::Auto) => None,
            None if knows_tool => Some(self.summary.tool.axis_offset),
            None => None,
        };
        let sign = match self.opts.wrench_sign {
            Some(Given::Value(s)) => Some(s),
            Some(Given::Auto) => None,
            None if self.own => Some(WrenchSign::EnvOnTool),
            None => None,
        };
        let prior = self.log_tool.map(|t| t.axis_offset).unwrap_or(Tool::default().axis_offset);
        let payload = match self.opts.tool_mass {
            Some(m) => {
                Some(Payload { mass: m, com: self.opts.tool_com.unwrap_or(offset.unwrap_or(prior).into()) })
            }
            None => self.log_payload,
        };
        calibrate::Settings {
            sign,
            check_sign: matches!(self.opts.wrench_sign, Some(Given::Value(_))) && !self.opts.trust_flags,
            tare: self.opts.tare.unwrap_or(if self.own { Tare::Off } else { Tare::Auto }),
            offset,
            check_offset: matches!(self.opts.roller_offset, Some(Given::Value(_))) && !self.opts.trust_flags,
            prior_offset: offset.unwrap_or(prior),
            payload: payload.filter(|p| p.mass > 0.0),
            gravity: crate::robot::payload::gravity(),
            up: self.summary.plane.axes().1,
            lowpass: self.opts.lowpass,
            override_flag: TRUST_FLAG,
        }
    }

    fn offset_from(&self) -> &'static str {
        match self.opts.roller_offset {
            Some(Given::Value(_)) => "flag",
            _ => "log",
        }
    }

    fn event(&mut self, ev: Event<'_>, out: &mut impl FnMut(&Sample, &LogSummary)) {
        match ev {
            Event::File { .. } => self.channels.clear(),
            Event::Metadata { name, values } => self.metadata(name, values),
            Event::Channel(c) => self.channel(c),
            Event::Message { channel, data, .. } => {
                let Some(Some((d, role))) = self.channels.get(&channel.id).cloned() else { return };
                match role {
                    Role::Wrench => self.wrench(&d, data),
                    Role::Pose => self.pose(&d, data),
                    Role::Tf { is_static } => self.tf(&d, data, is_static),
                }
                self.flow(out);
            }
        }
    }

    fn metadata(&mut self, name: &str, values: &BTreeMap<String, String>) {
        if name != RUN_METADATA || values.get("format").map(String::as_str) != Some(LOG_FORMAT) {
            return;
        }
        self.own = true;
        // The log's own settings are checked as the command line's would be; one that does not
        // parse or is out of range is not used, and said.
        match values.get("config").map(|c| checked(c, RunConfig::validate)) {
            Some(Ok(c)) => {
                self.log_tool = Some(c.tool);
                self.summary.run = Some(c);
            }
            Some(Err(e)) => self.bad_metadata(format!("its run configuration is refused ({e})")),
            None => {}
        }
        self.apply_tool();
        match values.get("map_params").map(|m| checked(m, MapParams::validate)) {
            Some(Ok(m)) => self.summary.map_params = Some(m),
            Some(Err(e)) => {
                self.bad_metadata(format!("its mapper settings are refused ({e}); the defaults are used"))
            }
            None => {}
        }
        match values.get("start_time_ns").map(|t| t.parse::<i64>()) {
            Some(Ok(t)) => self.t0 = Some(t),
            Some(Err(e)) => self.bad_metadata(format!("its start_time_ns does not parse ({e})")),
            None => {}
        }
        if self.opts.wrench_topic.is_none() {
            self.opts.wrench_topic = values.get("wrench_topic").cloned();
        }
        if self.cands.asked.is_none() {
            self.cands.asked = values.get("pose_topic").map(|t| (t.clone(), None));
        }
    }

    fn channel(&mut self, c: &Arc<ChannelInfo>) {
        let schema = c.schema.as_ref().map(|s| s.name.clone()).unwrap_or_default();
        if self.summary.channels.len() < 10_000 {
            self.summary.channels.push((c.topic.clone(), schema, c.message_encoding.clone()));
        }
        // Channels that share a schema share its decoder: it is compiled once.
        let key = c.schema.as_ref().map(|s| (s.id, c.message_encoding.clone()));
        let cached = key.as_ref().and_then(|k| self.schema_decoders.get(k).cloned());
        let d = match cached {
            Some(d) => d,
            None => {
                let d = match Decoder::for_channel(c) {
                    Ok(d) => d.map(Rc::new),
                    Err(e) => {
                        self.summary.warn(format!("channel {}: its schema does not parse: {e}", c.topic));
                        if self.summary.schema_errors.len() < MAX_WARNINGS {
                            self.summary.schema_errors.push((c.topic.clone(), e));
                        }
                        None
                    }
                };
                if let Some(k) = key {
                    self.schema_decoders.insert(k, d.clone());
                }
                d
            }
        };
        let Some(d) = d else {
            self.channels.insert(c.id, None);
            return;
        };
        let role = d.role(&c.topic);
        let topic = c.topic.as_str();
        let used = match role {
            Role::Wrench => {
                let chosen = match (&self.summary.wrench_topic, &self.opts.wrench_topic) {
                    (Some(t), _) => t == topic,
                    (None, Some(asked)) => asked == topic,
                    (None, None) => true,
                };
                if chosen {
                    self.summary.wrench_topic = Some(topic.to_string());
                }
                chosen
            }
            Role::Pose => {
                if let Some((t, kind)) = &mut self.cands.asked {
                    if t == topic {
                        *kind = Some(false);
                    }
                }
                let chosen = match (&self.cands.asked, &self.cands.pose_topic) {
                    (Some((t, _)), _) => t == topic,
                    (None, Some(p)) => p == topic,
                    (None, None) => true,
                };
                if chosen && self.cands.pose_topic.is_none() {
                    self.cands.pose_topic = Some(topic.to_string());
                }
                chosen
            }
            Role::Tf { is_static } => {
                self.cands.tf_topics = true;
                if let Some((t, kind)) = &mut self.cands.asked {
                    if t == topic && is_static {
                        self.pairer.source = PoseSource::Failed(format!(
                            "`{topic}` holds the static mounts of the TF tree, never a pose stream: the sensor's pose comes from the TF tree (the default, or --pose-topic /tf), or from a PoseStamped topic"
                        ));
                    } else if t == topic {
                        *kind = Some(true);
                    }
                }
                true
            }
        };
        self.channels.insert(c.id, used.then_some((d, role)));
    }

    /// A refused metadata setting: counted and said.
    fn bad_metadata(&mut self, what: String) {
        self.summary.bad_metadata += 1;
        self.summary.warn(format!("metadata `{RUN_METADATA}`: {what}"));
    }

    /// Whether a stamp can be a time of this log: after its start, by at most
    /// [`MAX_LOG_SPAN_NS`] (a stamp 53 years on is a corrupt one, and refusing it keeps the
    /// samples after it).
    fn in_time(&self, stamp: i64) -> bool {
        self.t0.is_none_or(|t0| stamp.checked_sub(t0).is_some_and(|d| (0..=MAX_LOG_SPAN_NS).contains(&d)))
    }

    fn wrench(&mut self, d: &Decoder, data: &[u8]) {
        let (stamp, force, torque, frame) = match d {
            Decoder::JsonWrench => match json_wrench(data) {
                Ok(w) => (w.stamp, w.force, w.torque, None),
                Err(_) => {
                    self.summary.undecodable += 1;
                    return;
                }
            },
            Decoder::Ros2(r) => match r {
                ros2::Ros2Type::Wrench(w) => match w.decode_ref(data) {
                    Ok((w, frame)) => (w.stamp_ns, w.force, w.torque, Some(frame)),
                    Err(_) => {
                        self.summary.undecodable += 1;
                        return;
                    }
                },
                _ => return,
            },
            Decoder::JsonPose => return,
        };
        if !(force.iter().chain(&torque).all(|x| x.is_finite())) {
            self.summary.non_finite += 1;
            return;
        }
        if !(force.iter().chain(&torque).all(|x| x.abs() <= MAX_WRENCH)) {
            self.summary.out_of_range += 1;
            return;
        }
        if self.last_wrench.is_some_and(|l| stamp <= l) || !self.in_time(stamp) {
            self.summary.backwards += 1;
            return;
        }
        let in_sensor_frame = match (frame, &self.cands.sensor_frame) {
            (None, _) => true,
            (Some(f), Some(s)) => f == s.as_bytes(),
            (Some(f), None) => {
                self.cands.sensor_frame = Some(String::from_utf8_lossy(f).into_owned());
                true
            }
        };
        self.last_wrench = Some(stamp);
        self.first_wrench.get_or_insert(stamp);
        self.wrenches += 1;
        self.t0.get_or_insert(stamp);
        self.pairer.push_wrench(WrenchMsg { stamp, force, torque, in_sensor_frame });
    }

    fn pose(&mut self, d: &Decoder, data: &[u8]) {
        let p = match d {
            Decoder::JsonPose => json_pose(data).map_err(|_| ()),
            Decoder::Ros2(ros2::Ros2Type::Pose(r)) => r
                .decode_ref(data)
                .map(|(p, _)| PoseMsg { stamp: p.stamp_ns, position: p.position, orientation: p.orientation })
                .map_err(|_| ()),
            Decoder::Ros2(r) => r
                .decode_pose(data)
                .map(|p| PoseMsg { stamp: p.stamp_ns, position: p.position, orientation: p.orientation })
                .map_err(|_| ()),
            Decoder::JsonWrench => return,
        };
        let Ok(p) = p else {
            self.summary.undecodable += 1;
            return;
        };
        if !(p.position.iter().chain(&p.orientation).all(|x| x.is_finite())) {
            self.summary.non_finite += 1;
            return;
        }
        let q2: f64 = p.orientation.iter().map(|x| x * x).sum();
        if !(p.position.iter().all(|x| x.abs() <= MAX_POSITION) && (1e-6..=1e6).contains(&q2)) {
            // A coordinate beyond any workspace, or a quaternion that is no rotation (zero).
            self.summary.out_of_range += 1;
            return;
        }
        if self
            .last_pose
            .is_some_and(|l| p.stamp < l || p.stamp.checked_sub(l).is_none_or(|d| d > MAX_LOG_SPAN_NS))
            || self.t0.is_some_and(|t0| p.stamp.checked_sub(t0).is_none_or(|d| d.abs() > MAX_LOG_SPAN_NS))
        {
            self.summary.backwards += 1;
            return;
        }
        self.last_pose = Some(p.stamp);
        self.pairer.push_pose(p);
    }

    fn tf(&mut self, d: &Decoder, data: &[u8], is_static: bool) {
        let Decoder::Ros2(ros2::Ros2Type::Tf(dec)) = d else { return };
        let tf = &mut self.pairer.tf;
        if dec
            .for_each(data, |t| {
                tf.insert(t.parent, t.child, t.stamp_ns, t.translation, t.rotation, is_static)
            })
            .is_err()
        {
            self.summary.undecodable += 1;
        }
    }

    /// Pairs what can be paired and corrects it into samples.
    fn flow(&mut self, out: &mut impl FnMut(&Sample, &LogSummary)) {
        self.pairer.decide(&self.cands, false);
        self.drain(false, out);
    }

    fn drain(&mut self, end: bool, out: &mut impl FnMut(&Sample, &LogSummary)) {
        if self.pairer.source == PoseSource::Undecided {
            return;
        }
        if self.cond.is_none() {
            self.decided();
            self.cond = Some(Conditioner::new(self.settings(), self.offset_from()));
        }
        let Stream { pairer, cond, summary, t0, cands, .. } = self;
        let Some(cond) = cond.as_mut() else { return };
        let t0 = t0.unwrap_or(0);
        let mut emit = |stamp: i64, pose: &Isometry3, w: &Wrench6, offset: &Vector3| {
            if summary.samples == 0 {
                summary.tool.axis_offset = *offset;
            }
            let s = Sample { t_ns: (stamp - t0).max(0) as u64, pose: *pose, wrench: *w };
            summary.samples += 1;
            out(&s, summary);
        };
        if end {
            pairer.finish(cands, &mut |p| cond.push(p, &mut emit));
            cond.finish(&mut emit);
        } else {
            pairer.drain(&mut |p| cond.push(p, &mut emit));
        }
    }

    /// The pose source is chosen: said in the summary.
    fn decided(&mut self) {
        match &self.pairer.source {
            PoseSource::Topic(t) => self.summary.pose_topic = Some(t.clone()),
            PoseSource::Tf(chain) => {
                self.summary.pose_topic = Some(match &self.cands.asked {
                    Some((t, _)) => t.clone(),
                    None => "/tf".into(),
                });
                self.summary.tf_chain = Some(chain.describe());
            }
            // An asked topic the log does not have: said with the topics it has.
            PoseSource::Failed(_) if matches!(self.cands.asked, Some((_, None))) => {}
            PoseSource::Failed(why) => self.summary.pose_problem = Some(why.clone()),
            PoseSource::Undecided => {}
        }
    }

    fn finish(&mut self, out: &mut impl FnMut(&Sample, &LogSummary)) {
        if self.wrenches > 0 {
            self.pairer.decide(&self.cands, true);
            self.drain(true, out);
        }
        self.summary.unpaired = self.pairer.unpaired;
        self.summary.other_frame = self.pairer.other_frame;
        self.summary.outside_poses = self.pairer.outside;
        self.summary.tf_counts = self.pairer.tf.counts;
        if let Some(c) = &self.cond {
            self.summary.calibration = c.report.clone();
        }
        if let (Some(a), Some(b)) = (self.first_wrench, self.last_wrench) {
            if b > a && self.wrenches > 1 {
                let hz = (self.wrenches - 1) as f64 / ((b - a) as f64 * 1e-9);
                self.summary.wrench_rate_hz = Some(hz);
                if let Some(lp) = self.opts.lowpass.filter(|lp| *lp >= hz / 2.0) {
                    self.summary.warn(format!(
                        "--lowpass {lp} Hz is not below half the wrench rate ({hz:.0} Hz): it barely filters"
                    ));
                }
            }
        }
        if self.summary.samples == 0
            && self.summary.pose_problem.is_none()
            && self.wrenches > 0
            && !matches!(self.pairer.source, PoseSource::Failed(_))
        {
            self.summary.pose_problem = Some(self.no_pose_said());
        }
        if self.pairer.other_frame > 0 {
            self.summary.warn(format!(
                "{} wrench messages name another frame than the sensor frame `{}`: their pose is not in the TF chain",
                self.pairer.other_frame,
                self.cands.sensor_frame.as_deref().unwrap_or("")
            ));
        }
    }

    /// Why the wrenches found no pose, when the source was chosen but paired none.
    fn no_pose_said(&self) -> String {
        let span = |a: Option<i64>, b: Option<i64>| match (a, b) {
            (Some(a), Some(b)) => format!("{:.3} s to {:.3} s", a as f64 * 1e-9, b as f64 * 1e-9),
            _ => "none".into(),
        };
        let wrenches = span(self.first_wrench, self.last_wrench);
        match &self.pairer.source {
            PoseSource::Tf(chain) => format!(
                "the TF chain {} gives no pose at the wrenches' stamps ({wrenches}): its dynamic links do not cover them; {}",
                chain.describe(),
                self.pairer.tf.describe()
            ),
            PoseSource::Topic(t) => format!(
                "the poses of {t} do not cover the wrenches' stamps ({wrenches}), or are more than 0.1 s apart"
            ),
            _ => "no pose source".into(),
        }
    }
}

fn quat(o: &[f64; 4]) -> Quat {
    Quat::from_quaternion(na::Quaternion::new(o[3], o[0], o[1], o[2]))
}

/// A haptimap log's wrench message (JSON, `haptimap.WrenchStamped`).
pub(super) fn json_wrench(data: &[u8]) -> std::result::Result<WrenchMsg, String> {
    let j: JWrench = serde_json::from_slice(data).map_err(|e| e.to_string())?;
    Ok(WrenchMsg {
        stamp: stamp(&j.timestamp),
        force: [j.force.x, j.force.y, j.force.z],
        torque: [j.torque.x, j.torque.y, j.torque.z],
        in_sensor_frame: true,
    })
}

/// A haptimap log's pose message (JSON, `foxglove.PoseInFrame`).
pub(super) fn json_pose(data: &[u8]) -> std::result::Result<PoseMsg, String> {
    let j: JPoseInFrame = serde_json::from_slice(data).map_err(|e| e.to_string())?;
    let (p, o) = (j.pose.position, j.pose.orientation);
    Ok(PoseMsg { stamp: stamp(&j.timestamp), position: [p.x, p.y, p.z], orientation: [o.x, o.y, o.z, o.w] })
}

/// The pose of a pose message.
pub(super) fn isometry(p: &PoseMsg) -> Isometry3 {
    let position = Vector3::new(p.position[0], p.position[1], p.position[2]);
    Isometry3::from_parts(position.into(), quat(&p.orientation))
}

impl LogSummary {
    /// The `source` block of a map made from the log at `path`, read with `opts`.
    pub fn map_source(&self, path: &Path, opts: &LogOptions) -> crate::map::Source {
        let run = self.run.as_ref();
        crate::map::Source {
            kind: "log".into(),
            scene: run.map(|r| r.scene.name.clone()),
            log: Some(path.display().to_string()),
            method: run.map(|r| r.control.method.as_str().to_string()),
            settings: serde_json::json!({
                "wrench_topic": self.wrench_topic,
                "pose_topic": self.pose_topic,
                "tf_chain": self.tf_chain,
                "tool": self.tool,
                "tare": opts.tare.map(|t| match t {
                    Tare::Off => serde_json::json!("off"),
                    Tare::Auto => serde_json::json!("auto"),
                    Tare::Seconds(s) => serde_json::json!(s),
                }),
                "lowpass": opts.lowpass,
                "wrench_sign": self.calibration.sign_used,
                "plane": opts.plane.map(Plane::as_str),
                "calibration": self.calibration,
            }),
        }
    }
}

/// Whether the samples of a haptimap log are to be mapped with its own settings.
pub fn own_map_params(s: &LogSummary) -> MapParams {
    s.map_params.unwrap_or_default()
}

/// Reads a log and maps it: the samples go to the mapper `make` builds (from what the log says
/// of itself by its first sample: tool, plane, the mapper's settings) on a second thread, in
/// batches, while this one reads and decodes — the two halves of the work overlap on two cores.
/// Returns what was read, and the mapper once it has seen a sample.
///
/// # Errors
/// As [`read_samples`].
pub fn map_log<M, F>(path: &Path, opts: &LogOptions, make: F) -> Result<(LogSummary, Option<M>)>
where
    M: Mapper + Send,
    F: FnOnce(&LogSummary) -> M,
{
    use std::sync::mpsc::sync_channel;
    const BATCH: usize = 4096;
    enum Msg<M> {
        Start(M),
        Batch(Vec<Sample>),
    }
    let (tx, rx) = sync_channel::<Msg<M>>(4);
    // The mapped batches come back empty to be filled again: no allocation (and no fresh pages
    // to fault in) per batch, and no more batches than are in flight at once.
    let (back_tx, back_rx) = std::sync::mpsc::channel::<Vec<Sample>>();
    std::thread::scope(|s| {
        let mapper = s.spawn(move || {
            let mut mapper: Option<M> = None;
            for m in rx {
                match m {
                    Msg::Start(m) => mapper = Some(m),
                    Msg::Batch(mut b) => {
                        if let Some(m) = mapper.as_mut() {
                            b.iter().for_each(|x| m.push(x));
                        }
                        b.clear();
                        let _ = back_tx.send(b);
                    }
                }
            }
            mapper
        });
        let mut batch = Vec::with_capacity(BATCH);
        let mut make = Some(make);
        let summary = read_samples(path, opts, |s, info| {
            if let Some(make) = make.take() {
                let _ = tx.send(Msg::Start(make(info)));
            }
            batch.push(*s);
            if batch.len() == BATCH {
                let next = back_rx.try_recv().unwrap_or_else(|_| Vec::with_capacity(BATCH));
                let _ = tx.send(Msg::Batch(std::mem::replace(&mut batch, next)));
            }
        });
        if !batch.is_empty() {
            let _ = tx.send(Msg::Batch(batch));
        }
        drop(tx);
        let mapper = mapper.join().expect("the mapping thread does not panic");
        summary.map(|sum| (sum, mapper))
    })
}
