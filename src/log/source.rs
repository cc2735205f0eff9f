//! A recorded log as a sample stream: the wrench and the sensor pose, paired by time, turned into
//! the world and projected onto the motion plane, as the mapper wants them.
//!
//! Two kinds of log are read:
//! - haptimap's own (a `haptimap.run` metadata record says so): JSON messages, everything the
//!   mapper needs is in the metadata, no flags needed; the samples come out bit-identical to
//!   the ones the online mapper saw, so the offline map equals the online one;
//! - ROS 2 bags (profile `ros2`, CDR): `geometry_msgs/msg/WrenchStamped` for the wrench,
//!   `geometry_msgs/msg/PoseStamped` or `tf2_msgs/msg/TFMessage` for the sensor pose; topics,
//!   frames and tool geometry by [`LogOptions`], with defaults that fit the common case.
//!
//! Per wrench message: checks (NaN or infinity, a stamp going backwards: skipped and counted),
//! pairing with the pose interpolated at the wrench's stamp, the optional tare (the mean wrench
//! of the first seconds, before contact, subtracted) and low-pass, and the sign convention. The
//! samples keep the wrench in the sensor frame and the pose as it came; the mappers see them in
//! their plane ([`crate::robot::Plane`]), which turns the wrench and the roller offset into the
//! world with the pose's orientation.

use super::reader::{self, ChannelInfo, Event, ReadReport};
use super::ros2;
use super::writer::{LOG_FORMAT, RUN_METADATA};
use crate::config::RunConfig;
use crate::error::{Error, Result};
use crate::map::{MapParams, Mapper};
use crate::math::{na, Isometry3, Vector3, Wrench6};
use crate::robot::{Plane, Sample, Tool};
use serde::Deserialize;
use std::collections::{BTreeMap, VecDeque};
use std::path::Path;
use std::sync::Arc;

type Quat = na::UnitQuaternion<f64>;

/// Poses kept to interpolate between \[messages\]: a wrench pairs with the poses around its stamp.
const POSE_WINDOW: usize = 64;
/// Wrenches waiting for a pose at or after their stamp before the oldest is given up as
/// unpaired \[messages\].
const MAX_WAITING: usize = 100_000;
/// Poses farther apart than this are a gap: no pose is interpolated across it \[ns\] (0.1 s).
const MAX_POSE_GAP_NS: i64 = 100_000_000;
/// A wrench after the last pose pairs with it when within this \[ns\] (10 ms).
const LAST_POSE_REACH_NS: i64 = 10_000_000;
/// The sample period the low-pass assumes before it has seen two wrenches \[s\] (250 Hz).
const LOWPASS_FIRST_DT: f64 = 0.004;
/// The shortest sample period the low-pass is designed for \[s\].
const LOWPASS_MIN_DT: f64 = 1e-6;
/// Most warnings kept in a summary.
const MAX_WARNINGS: usize = 100;
/// The largest force or torque component a sample may have \[N, N·m\]: beyond any sensor, and
/// small enough that no product of two overflows.
pub const MAX_WRENCH: f64 = 1e6;
/// The most samples a tare window holds (a minute at 1 kHz and more): past it the bias is taken
/// from those.
const MAX_TARE_SAMPLES: usize = 100_000;
/// The longest a log may last, from its first stamp \[ns\] (a million seconds, 11.6 days, as
/// a map's times may).
pub const MAX_LOG_SPAN_NS: i64 = 1_000_000_000_000_000;
/// The largest coordinate of a pose \[m\].
pub const MAX_POSITION: f64 = 1e6;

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

/// How to read a log; every field `None`/default means: from the log's own metadata, else the
/// usual choice.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct LogOptions {
    /// Topic of the wrench (default: the one with a wrench type).
    pub wrench_topic: Option<String>,
    /// Topic of the sensor pose (default: the one with a PoseStamped type, else `/tf`).
    pub pose_topic: Option<String>,
    /// Parent and child frame of the sensor's transform on a TFMessage topic (default: the
    /// child is the wrench's frame id, the parent whatever it hangs from).
    pub tf_frames: Option<(String, String)>,
    /// Roller radius \[m\] (default 0.02).
    pub roller_radius: Option<f64>,
    /// Roller axis in the sensor frame (x, y, z) \[m\] (default (0, 0, −0.10)).
    pub roller_offset: Option<[f64; 3]>,
    /// Sign convention of the wrench (default env-on-tool).
    pub wrench_sign: Option<WrenchSign>,
    /// The motion plane (default xz).
    pub plane: Option<Plane>,
    /// Seconds at the start, before contact, whose mean wrench is the sensor's bias.
    pub tare: Option<f64>,
    /// Cut-off of a first-order low-pass on the wrench \[Hz\].
    pub lowpass: Option<f64>,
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
    /// The tool used for the samples.
    pub tool: Tool,
    /// The motion plane.
    pub plane: Plane,
    /// The wrench topic used.
    pub wrench_topic: Option<String>,
    /// The pose topic used.
    pub pose_topic: Option<String>,
    /// Samples produced.
    pub samples: u64,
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
    /// Wrench messages with no pose to pair with (before the first or after the last).
    pub unpaired: u64,
    /// Every channel seen: (topic, schema name, message encoding).
    pub channels: Vec<(String, String, String)>,
    /// The bias the tare removed (sensor frame): force \[N\], torque \[N·m\].
    pub bias: Option<([f64; 3], [f64; 3])>,
}

impl LogSummary {
    /// Samples refused for bad values or times, or with no pose.
    pub fn refused(&self) -> u64 {
        self.undecodable + self.non_finite + self.backwards + self.unpaired + self.out_of_range
    }
}

/// A wrench message in the sensor frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WrenchMsg {
    /// Stamp \[ns\].
    pub stamp: i64,
    /// Force \[N\].
    pub force: [f64; 3],
    /// Torque \[N·m\].
    pub torque: [f64; 3],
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

    fn is_wrench(&self) -> bool {
        match self {
            Decoder::JsonWrench => true,
            Decoder::Ros2(t) => t.kind() == ros2::MsgKind::Wrench,
            Decoder::JsonPose => false,
        }
    }

    fn is_pose(&self) -> bool {
        match self {
            Decoder::JsonPose => true,
            Decoder::Ros2(t) => matches!(t.kind(), ros2::MsgKind::Pose | ros2::MsgKind::Tf),
            Decoder::JsonWrench => false,
        }
    }
}

/// Reads a log and hands each sample to `on_sample` in order, with what is known of the log
/// so far (its tool and settings come from its metadata, which precedes the samples).
///
/// # Errors
/// [`Error::Io`] when the file cannot be read; [`Error::BadLog`] when it is not an MCAP file, or
/// has no usable wrench or pose topic (the message lists the topics and types it has).
pub fn read_samples(
    path: &Path,
    opts: &LogOptions,
    on_sample: impl FnMut(&Sample, &LogSummary),
) -> Result<LogSummary> {
    samples_of(path, opts, on_sample, |on_event| reader::read(path, &opts.read, on_event))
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
    samples_of(name, opts, on_sample, |on_event| reader::read_bytes(data, name, &opts.read, on_event))
}

/// The sample stream of what `read` hands on.
fn samples_of(
    path: &Path,
    opts: &LogOptions,
    mut on_sample: impl FnMut(&Sample, &LogSummary),
    read: impl FnOnce(&mut dyn FnMut(Event<'_>)) -> Result<ReadReport>,
) -> Result<LogSummary> {
    let mut st = Stream::new(opts.clone());
    let report = read(&mut |ev| st.event(ev, &mut on_sample))?;
    st.flush(&mut on_sample);
    let covered = st.tare_covers_log;
    let mut summary = st.summary;
    // The reader's warnings first, then what the stream itself said (schemas, metadata).
    let said = std::mem::take(&mut summary.read.warnings);
    summary.read = report;
    summary.read.warnings.extend(said);
    if covered {
        return Err(Error::BadLog {
            path: path.to_path_buf(),
            reason: format!(
                "--tare {} s is as long as the log's wrenches (all {} of them fell in it): nothing is left to map; give a shorter --tare",
                opts.tare.unwrap_or(0.0),
                summary.samples
            ),
        });
    }
    if summary.wrench_topic.is_none() || summary.pose_topic.is_none() {
        let mut list: Vec<String> =
            summary.channels.iter().map(|(t, s, e)| format!("{t} ({s}, {e})")).collect();
        list.sort();
        let what = if summary.wrench_topic.is_none() { "wrench" } else { "pose" };
        let asked = match what {
            "wrench" => opts.wrench_topic.as_deref(),
            _ => opts.pose_topic.as_deref(),
        };
        let mut reason = format!(
            "no {what} topic{}: the log has {}",
            asked.map(|t| format!(" `{t}`")).unwrap_or_default(),
            if list.is_empty() { "no channels".to_string() } else { list.join(", ") }
        );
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
    let mut what = Vec::new();
    if let Some(at) = r.truncated_at {
        what.push(format!("the log is cut at byte {at}"));
    }
    if r.summary_damaged {
        what.push("its summary is damaged".to_string());
    }
    if r.chunks_skipped > 0 {
        what.push(format!("{} chunks skipped", r.chunks_skipped));
    }
    if r.messages_lost > 0 {
        what.push(format!("{} messages lost", r.messages_lost));
    }
    if r.bytes_lost > 0 {
        what.push(format!("{} bytes not readable", r.bytes_lost));
    }
    if r.unknown_channel > 0 {
        what.push(format!("{} messages on undeclared channels", r.unknown_channel));
    }
    if r.conflicts > 0 {
        what.push(format!("{} schemas or channels defined twice differently", r.conflicts));
    }
    if r.oversized_records > 0 {
        what.push(format!("{} records too large to read", r.oversized_records));
    }
    if what.is_empty() {
        what.push("the log is damaged".to_string());
    }
    let first = r.warnings.first().map(|w| format!(" ({w})")).unwrap_or_default();
    Some(format!("{}{first}", what.join(", ")))
}

/// The streaming state of [`read_samples`].
struct Stream {
    opts: LogOptions,
    summary: LogSummary,
    decoders: BTreeMap<u16, Option<Arc<Decoder>>>,
    schema_decoders: BTreeMap<(u16, String), Option<Arc<Decoder>>>,
    wrench_channel: Option<u16>,
    pose_channel: Option<u16>,
    own: bool,
    t0: Option<i64>,
    last_wrench: Option<i64>,
    last_pose: Option<i64>,
    poses: VecDeque<PoseMsg>,
    waiting: VecDeque<WrenchMsg>,
    tare: Option<Tare>,
    /// The tare window reached past the last wrench.
    tare_covers_log: bool,
    lowpass: Option<(crate::math::LowPass, [crate::math::LowPass; 6], Option<i64>)>,
}

struct Tare {
    until: Option<i64>,
    seconds: f64,
    sum: [f64; 6],
    n: u64,
    held: Vec<(WrenchMsg, PoseMsg)>,
    bias: Option<[f64; 6]>,
}

impl Stream {
    fn new(opts: LogOptions) -> Self {
        let tare = opts.tare.map(|s| Tare {
            until: None,
            seconds: s,
            sum: [0.0; 6],
            n: 0,
            held: Vec::new(),
            bias: None,
        });
        let mut st = Stream {
            opts,
            summary: LogSummary { tool: Tool::default(), ..Default::default() },
            decoders: BTreeMap::new(),
            schema_decoders: BTreeMap::new(),
            wrench_channel: None,
            pose_channel: None,
            own: false,
            t0: None,
            last_wrench: None,
            last_pose: None,
            poses: VecDeque::new(),
            waiting: VecDeque::new(),
            tare,
            tare_covers_log: false,
            lowpass: None,
        };
        st.apply_tool_options();
        st
    }

    /// The tool as the options say, over what the log says.
    fn apply_tool_options(&mut self) {
        if let Some(r) = self.opts.roller_radius {
            self.summary.tool.radius = r;
        }
        if let Some(o) = self.opts.roller_offset {
            self.summary.tool.axis_offset = Vector3::new(o[0], o[1], o[2]);
        }
        self.summary.plane = self.opts.plane.unwrap_or_default();
    }

    fn event(&mut self, ev: Event<'_>, out: &mut impl FnMut(&Sample, &LogSummary)) {
        match ev {
            Event::Metadata { name, values } => {
                if name == RUN_METADATA && values.get("format").map(String::as_str) == Some(LOG_FORMAT) {
                    self.own = true;
                    // The log's own settings are checked as the command line's would be; one that
                    // does not parse or is out of range is not used, and said.
                    match values.get("config").map(|c| {
                        serde_json::from_str::<RunConfig>(c)
                            .map_err(|e| e.to_string())
                            .and_then(|c| c.validate().map(|_| c).map_err(|e| e.to_string()))
                    }) {
                        Some(Ok(c)) => {
                            self.summary.tool = c.tool;
                            self.summary.run = Some(c);
                        }
                        Some(Err(e)) => self.bad_metadata(format!("its run configuration is refused ({e})")),
                        None => {}
                    }
                    self.apply_tool_options();
                    match values.get("map_params").map(|m| {
                        serde_json::from_str::<MapParams>(m)
                            .map_err(|e| e.to_string())
                            .and_then(|m| m.validate().map(|_| m).map_err(|e| e.to_string()))
                    }) {
                        Some(Ok(m)) => self.summary.map_params = Some(m),
                        Some(Err(e)) => self.bad_metadata(format!(
                            "its mapper settings are refused ({e}); the defaults are used"
                        )),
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
                    if self.opts.pose_topic.is_none() {
                        self.opts.pose_topic = values.get("pose_topic").cloned();
                    }
                }
            }
            Event::Channel(c) => {
                let schema = c.schema.as_ref().map(|s| s.name.clone()).unwrap_or_default();
                self.summary.channels.push((c.topic.clone(), schema, c.message_encoding.clone()));
                // Channels that share a schema share its decoder: it is compiled once.
                let key = c.schema.as_ref().map(|s| (s.id, c.message_encoding.clone()));
                let cached = key.as_ref().and_then(|k| self.schema_decoders.get(k).cloned());
                let d = match cached {
                    Some(d) => d,
                    None => {
                        let d = match Decoder::for_channel(c) {
                            Ok(d) => d.map(Arc::new),
                            Err(e) => {
                                let msg = format!("channel {}: its schema does not parse: {e}", c.topic);
                                if self.summary.read.warnings.len() < MAX_WARNINGS {
                                    self.summary.read.warnings.push(msg);
                                }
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
                if let Some(d) = &d {
                    let want = |asked: &Option<String>| asked.as_ref().is_none_or(|t| *t == c.topic);
                    if d.is_wrench() && self.wrench_channel.is_none() && want(&self.opts.wrench_topic) {
                        self.wrench_channel = Some(c.id);
                        self.summary.wrench_topic = Some(c.topic.clone());
                    }
                    if d.is_pose() && self.pose_channel.is_none() && want(&self.opts.pose_topic) {
                        self.pose_channel = Some(c.id);
                        self.summary.pose_topic = Some(c.topic.clone());
                    }
                }
                self.decoders.insert(c.id, d);
            }
            Event::Message { channel, data, .. } => {
                let id = channel.id;
                let Some(Some(d)) = self.decoders.get(&id).cloned() else { return };
                if Some(id) == self.wrench_channel {
                    match decode_wrench(&d, data) {
                        Ok(w) => self.wrench(w, out),
                        Err(_) => self.summary.undecodable += 1,
                    }
                } else if Some(id) == self.pose_channel {
                    match decode_pose(&d, data, &self.opts.tf_frames) {
                        Ok(Some(p)) => self.pose(p, out),
                        Ok(None) => {}
                        Err(_) => self.summary.undecodable += 1,
                    }
                }
            }
        }
    }

    /// A refused metadata setting: counted and said.
    fn bad_metadata(&mut self, what: String) {
        self.summary.bad_metadata += 1;
        if self.summary.read.warnings.len() < MAX_WARNINGS {
            self.summary.read.warnings.push(format!("metadata `{RUN_METADATA}`: {what}"));
        }
    }

    /// Whether a stamp can be a time of this log: after its start, by at most
    /// [`MAX_LOG_SPAN_NS`] (a stamp 53 years on is a corrupt one, and refusing it keeps the
    /// samples after it).
    fn in_time(&self, stamp: i64) -> bool {
        self.t0.is_none_or(|t0| stamp.checked_sub(t0).is_some_and(|d| (0..=MAX_LOG_SPAN_NS).contains(&d)))
    }

    fn wrench(&mut self, w: WrenchMsg, out: &mut impl FnMut(&Sample, &LogSummary)) {
        if !(w.force.iter().chain(&w.torque).all(|x| x.is_finite())) {
            self.summary.non_finite += 1;
            return;
        }
        if !(w.force.iter().chain(&w.torque).all(|x| x.abs() <= MAX_WRENCH)) {
            self.summary.out_of_range += 1;
            return;
        }
        if self.last_wrench.is_some_and(|l| w.stamp <= l) || !self.in_time(w.stamp) {
            self.summary.backwards += 1;
            return;
        }
        self.last_wrench = Some(w.stamp);
        self.t0.get_or_insert(w.stamp);
        self.waiting.push_back(w);
        self.pair(out);
    }

    /// A wrench paired with its pose: the tare holds the first seconds and takes their mean as
    /// the bias, then every pair goes on with the bias removed.
    fn paired(&mut self, w: WrenchMsg, p: PoseMsg, out: &mut impl FnMut(&Sample, &LogSummary)) {
        let t0 = self.t0.unwrap_or(w.stamp);
        if let Some(tare) = &mut self.tare {
            if tare.bias.is_none() {
                let until = *tare.until.get_or_insert(t0.saturating_add((tare.seconds * 1e9) as i64));
                if w.stamp < until && tare.held.len() < MAX_TARE_SAMPLES {
                    for (k, x) in w.force.iter().chain(&w.torque).enumerate() {
                        tare.sum[k] += x;
                    }
                    tare.n += 1;
                    tare.held.push((w, p));
                    return;
                }
                self.end_tare(out);
            }
        }
        self.corrected(w, p, out);
    }

    /// Ends the tare window: the bias is the mean of what it held; the held pairs go on.
    fn end_tare(&mut self, out: &mut impl FnMut(&Sample, &LogSummary)) {
        let Some(tare) = &mut self.tare else { return };
        if tare.bias.is_some() {
            return;
        }
        let n = tare.n.max(1) as f64;
        let bias = tare.sum.map(|s| s / n);
        tare.bias = Some(bias);
        self.summary.bias = Some(([bias[0], bias[1], bias[2]], [bias[3], bias[4], bias[5]]));
        let held = std::mem::take(&mut tare.held);
        for (hw, hp) in held {
            self.corrected(hw, hp, out);
        }
    }

    /// A pair past the tare: bias removed, low-passed, made a sample.
    fn corrected(&mut self, mut w: WrenchMsg, p: PoseMsg, out: &mut impl FnMut(&Sample, &LogSummary)) {
        if let Some(b) = self.tare.as_ref().and_then(|t| t.bias) {
            for k in 0..3 {
                w.force[k] -= b[k];
                w.torque[k] -= b[k + 3];
            }
        }
        if let Some(hz) = self.opts.lowpass {
            let dt_guess = match &self.lowpass {
                Some((_, _, Some(last))) => ((w.stamp - last) as f64 * 1e-9).max(LOWPASS_MIN_DT),
                _ => LOWPASS_FIRST_DT,
            };
            let lp = self.lowpass.get_or_insert_with(|| {
                let f = crate::math::LowPass::new(hz, dt_guess);
                (f, [f; 6], None)
            });
            lp.2 = Some(w.stamp);
            for k in 0..3 {
                w.force[k] = lp.1[k].update(w.force[k]);
                w.torque[k] = lp.1[k + 3].update(w.torque[k]);
            }
        }
        let s = self.sample(&w, &p);
        self.summary.samples += 1;
        out(&s, &self.summary);
    }

    fn pose(&mut self, p: PoseMsg, out: &mut impl FnMut(&Sample, &LogSummary)) {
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
            || !self.t0.is_none_or(|t0| p.stamp.checked_sub(t0).is_some_and(|d| d.abs() <= MAX_LOG_SPAN_NS))
        {
            self.summary.backwards += 1;
            return;
        }
        self.last_pose = Some(p.stamp);
        self.poses.push_back(p);
        while self.poses.len() > POSE_WINDOW {
            self.poses.pop_front();
        }
        self.pair(out);
    }

    /// Pairs the waiting wrenches with the pose at their stamp (exact, or interpolated between
    /// the poses around it), as soon as a pose at or after their stamp has arrived.
    fn pair(&mut self, out: &mut impl FnMut(&Sample, &LogSummary)) {
        while let Some(w) = self.waiting.front().copied() {
            let Some(last) = self.poses.back() else {
                if self.waiting.len() > MAX_WAITING {
                    self.waiting.pop_front();
                    self.summary.unpaired += 1;
                    continue;
                }
                return;
            };
            if last.stamp < w.stamp {
                if self.waiting.len() > MAX_WAITING {
                    self.waiting.pop_front();
                    self.summary.unpaired += 1;
                    continue;
                }
                return;
            }
            self.waiting.pop_front();
            match self.pose_at(w.stamp) {
                Some(pose) => self.paired(w, pose, out),
                None => self.summary.unpaired += 1,
            }
        }
    }

    fn pose_at(&self, t: i64) -> Option<PoseMsg> {
        let k = self.poses.iter().position(|p| p.stamp >= t)?;
        let b = self.poses[k];
        if b.stamp == t {
            return Some(b);
        }
        let a = *self.poses.get(k.checked_sub(1)?)?;
        // Poses further apart than 0.1 s are a gap: no pose there.
        if b.stamp.checked_sub(a.stamp).is_none_or(|d| d > MAX_POSE_GAP_NS) {
            return None;
        }
        let u = (t - a.stamp) as f64 / (b.stamp - a.stamp) as f64;
        let lerp = |x: f64, y: f64| x + (y - x) * u;
        let qa = quat(&a.orientation);
        let qb = quat(&b.orientation);
        let q = qa.try_slerp(&qb, u, 1e-9).unwrap_or(qa);
        let qc = q.quaternion().coords;
        Some(PoseMsg {
            stamp: t,
            position: [
                lerp(a.position[0], b.position[0]),
                lerp(a.position[1], b.position[1]),
                lerp(a.position[2], b.position[2]),
            ],
            orientation: [qc.x, qc.y, qc.z, qc.w],
        })
    }

    fn sample(&self, w: &WrenchMsg, p: &PoseMsg) -> Sample {
        let sign =
            if self.opts.wrench_sign.unwrap_or_default() == WrenchSign::ToolOnEnv { -1.0 } else { 1.0 };
        let v = |a: [f64; 3]| Vector3::new(a[0], a[1], a[2]) * sign;
        let t0 = self.t0.unwrap_or(w.stamp);
        Sample {
            t_ns: (w.stamp - t0).max(0) as u64,
            pose: isometry(p),
            wrench: Wrench6::new(v(w.force), v(w.torque)),
        }
    }

    fn flush(&mut self, out: &mut impl FnMut(&Sample, &LogSummary)) {
        // Wrenches after the last pose: pair with the last pose when it is within 10 ms.
        while let Some(w) = self.waiting.pop_front() {
            match self.poses.back() {
                Some(p) if w.stamp.abs_diff(p.stamp) <= LAST_POSE_REACH_NS as u64 => {
                    let pose = *p;
                    self.paired(w, pose, out);
                }
                _ => self.summary.unpaired += 1,
            }
        }
        // A log no longer than its tare window has nothing left to map.
        if let Some(t) = &self.tare {
            if t.bias.is_none() && t.n > 0 {
                self.tare_covers_log = true;
            }
        }
        self.end_tare(out);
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

fn decode_wrench(d: &Decoder, data: &[u8]) -> std::result::Result<WrenchMsg, String> {
    match d {
        Decoder::JsonWrench => json_wrench(data),
        Decoder::Ros2(r) => {
            let w = r.decode_wrench(data).map_err(|e| e.to_string())?;
            Ok(WrenchMsg { stamp: w.stamp_ns, force: w.force, torque: w.torque })
        }
        Decoder::JsonPose => Err("not a wrench channel".into()),
    }
}

fn decode_pose(
    d: &Decoder,
    data: &[u8],
    frames: &Option<(String, String)>,
) -> std::result::Result<Option<PoseMsg>, String> {
    match d {
        Decoder::JsonPose => json_pose(data).map(Some),
        Decoder::Ros2(r) if r.kind() == ros2::MsgKind::Pose => {
            let p = r.decode_pose(data).map_err(|e| e.to_string())?;
            Ok(Some(PoseMsg { stamp: p.stamp_ns, position: p.position, orientation: p.orientation }))
        }
        Decoder::Ros2(r) => {
            let tfs = r.decode_tf(data).map_err(|e| e.to_string())?;
            let pick = tfs.into_iter().find(|t| match frames {
                Some((parent, child)) => t.parent == *parent && t.child == *child,
                None => t.child == super::writer::SENSOR_FRAME,
            });
            Ok(pick.map(|t| PoseMsg { stamp: t.stamp_ns, position: t.translation, orientation: t.rotation }))
        }
        Decoder::JsonWrench => Err("not a pose channel".into()),
    }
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
                "tool": self.tool,
                "tare": opts.tare,
                "lowpass": opts.lowpass,
                "wrench_sign": opts.wrench_sign.map(WrenchSign::as_str),
                "plane": opts.plane.map(Plane::as_str),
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
    std::thread::scope(|s| {
        let mapper = s.spawn(move || {
            let mut mapper: Option<M> = None;
            for m in rx {
                match m {
                    Msg::Start(m) => mapper = Some(m),
                    Msg::Batch(b) => {
                        if let Some(m) = mapper.as_mut() {
                            b.iter().for_each(|x| m.push(x));
                        }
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
                let _ = tx.send(Msg::Batch(std::mem::replace(&mut batch, Vec::with_capacity(BATCH))));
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
