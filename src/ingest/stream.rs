//! A recorded log as a sample stream: the wrench and the sensor pose, paired by time, corrected,
//! as the mapper wants them.
//!
//! Two kinds of log are read, as a file or a rosbag2 bag folder ([`crate::log::rosbag2`]):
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

use super::calibrate::{self, Conditioner};
use super::decoder::{Decoder, Role};
use super::json::{json_pose, json_wrench};
use super::message::{PoseMsg, WrenchMsg, MAX_LOG_SPAN_NS, MAX_POSITION, MAX_WRENCH};
use super::options::{Given, LogOptions, Tare, WrenchSign, TRUST_FLAG};
use super::pairing::{Candidates, Pairer, PoseSource};
use super::summary::{LogSummary, MAX_WARNINGS};
use crate::error::{Error, Result};
use crate::log::reader::{self, ChannelInfo, Event, ReadReport};
use crate::log::report::damage_said;
use crate::log::ros2;
use crate::log::rosbag2::{self, CUSTOM_PAYLOAD, CUSTOM_TOOL};
use crate::log::writer::{LOG_FORMAT, RUN_METADATA, SCAN_FORMAT, SCAN_METADATA};
use crate::map::MapParams;
use crate::math::{Isometry3, Vector3, Wrench6};
use crate::robot::{Payload, Sample, Tool};
use std::collections::BTreeMap;
use std::path::Path;
use std::rc::Rc;
use std::sync::Arc;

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
        return Err(Error::BadLog { path: path.to_path_buf(), reason: no_stream(&summary, opts) });
    }
    Ok(summary)
}

/// Why a log gives no samples: its causes first — damage, schemas that do not parse, messages
/// that do not decode (each with the decoder's own error) — then what it lacks (the wrench or
/// the pose stream, with the topics it has and the nearest to one asked for).
fn no_stream(summary: &LogSummary, opts: &LogOptions) -> String {
    let mut list: Vec<String> = summary.channels.iter().map(|(t, s, e)| format!("{t} ({s}, {e})")).collect();
    list.sort();
    list.dedup();
    let what = if summary.wrench_topic.is_none() { "wrench" } else { "pose" };
    let asked = match what {
        "wrench" => opts.wrench_topic.as_deref(),
        _ => opts.pose_topic.as_deref(),
    };
    let has = if list.is_empty() { "no channels".to_string() } else { list.join(", ") };
    let lacks = match (&summary.pose_problem, what) {
        (Some(why), "pose") => format!("no pose for the wrenches: {why} (the log has {has})"),
        _ => {
            let topics: Vec<&str> = summary.channels.iter().map(|c| c.0.as_str()).collect();
            let near = asked
                .and_then(|t| crate::input::fields::did_you_mean(t, &topics))
                .map(|s| format!(" (did you mean `{s}`?)"))
                .unwrap_or_default();
            format!(
                "no {what} topic{}{near}: the log has {has}",
                asked.map(|t| format!(" `{t}`")).unwrap_or_default()
            )
        }
    };
    let mut causes: Vec<String> = damage_said(&summary.read).into_iter().collect();
    causes.extend(
        summary.schema_errors.iter().map(|(topic, e)| format!("the schema of {topic} does not parse: {e}")),
    );
    causes.extend(summary.decode_errors_said());
    if causes.is_empty() {
        lacks
    } else {
        format!("{}; so {lacks}", causes.join("; "))
    }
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
        const WHERE: &str = "metadata.yaml custom_data";
        if let Some(t) = m.custom_data.get(CUSTOM_TOOL) {
            let instead = "the default tool is used";
            self.log_tool = self.summary.setting(WHERE, CUSTOM_TOOL, t, Tool::validate, instead);
        }
        if let Some(p) = m.custom_data.get(CUSTOM_PAYLOAD) {
            let instead = "no payload is removed";
            self.log_payload = self.summary.setting(WHERE, CUSTOM_PAYLOAD, p, Payload::validate, instead);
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
                    Role::Wrench => self.wrench(&d, data, &channel.topic),
                    Role::Pose => self.pose(&d, data, &channel.topic),
                    Role::Tf { is_static } => self.tf(&d, data, is_static, &channel.topic),
                }
                self.flow(out);
            }
        }
    }

    /// A metadata record: a haptimap run's (`haptimap.run`) or a scan's (`haptimap.scan`) says
    /// the log is haptimap's own, and what its samples need (the tool, the log's start, the
    /// topics; a run's also its mapper's settings and configuration).
    fn metadata(&mut self, name: &str, values: &BTreeMap<String, String>) {
        let format = values.get("format").map(String::as_str);
        let run = name == RUN_METADATA && format == Some(LOG_FORMAT);
        let scan = name == SCAN_METADATA && format == Some(SCAN_FORMAT);
        if !run && !scan {
            return;
        }
        self.own = true;
        self.summary.own = true;
        // The log's own settings are checked as the command line's would be; one that does not
        // parse or is out of range is not used, and said.
        if run {
            self.summary.run_config = values.get("config").cloned();
        }
        self.summary.scene = values.get("scene").cloned();
        self.summary.method = values.get("method").cloned();
        let s = &mut self.summary;
        if let Some(t) = values.get("tool") {
            self.log_tool = s.setting(name, "tool", t, Tool::validate, "the default tool is used");
        }
        if let Some(m) = values.get("map_params").filter(|_| run) {
            let instead = "the mapper's defaults are used";
            s.map_params = s.setting(RUN_METADATA, "map_params", m, MapParams::validate, instead);
        }
        if let Some(t) = values.get("start_time_ns") {
            let instead = "times count from the first wrench";
            self.t0 = s.setting(name, "start_time_ns", t, |_: &i64| Ok(()), instead);
        }
        self.apply_tool();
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

    /// Whether a stamp can be a time of this log: after its start, by at most
    /// [`MAX_LOG_SPAN_NS`] (a stamp 53 years on is a corrupt one, and refusing it keeps the
    /// samples after it).
    fn in_time(&self, stamp: i64) -> bool {
        self.t0.is_none_or(|t0| stamp.checked_sub(t0).is_some_and(|d| (0..=MAX_LOG_SPAN_NS).contains(&d)))
    }

    fn wrench(&mut self, d: &Decoder, data: &[u8], topic: &str) {
        let (stamp, force, torque, frame) = match d {
            Decoder::JsonWrench => match json_wrench(data) {
                Ok(w) => (w.stamp, w.force, w.torque, None),
                Err(e) => return self.summary.undecodable(topic, &e),
            },
            Decoder::Ros2(r) => match r {
                ros2::Ros2Type::Wrench(w) => match w.decode_ref(data) {
                    Ok((w, frame)) => (w.stamp_ns, w.force, w.torque, Some(frame)),
                    Err(e) => return self.summary.undecodable(topic, &e),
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

    fn pose(&mut self, d: &Decoder, data: &[u8], topic: &str) {
        let p = match d {
            Decoder::JsonPose => json_pose(data),
            Decoder::Ros2(ros2::Ros2Type::Pose(r)) => r
                .decode_ref(data)
                .map(|(p, _)| PoseMsg { stamp: p.stamp_ns, position: p.position, orientation: p.orientation })
                .map_err(|e| e.to_string()),
            Decoder::Ros2(r) => r
                .decode_pose(data)
                .map(|p| PoseMsg { stamp: p.stamp_ns, position: p.position, orientation: p.orientation })
                .map_err(|e| e.to_string()),
            Decoder::JsonWrench => return,
        };
        let p = match p {
            Ok(p) => p,
            Err(e) => return self.summary.undecodable(topic, &e),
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

    fn tf(&mut self, d: &Decoder, data: &[u8], is_static: bool, topic: &str) {
        let Decoder::Ros2(ros2::Ros2Type::Tf(dec)) = d else { return };
        let tf = &mut self.pairer.tf;
        if let Err(e) = dec.for_each(data, |t| {
            tf.insert(t.parent, t.child, t.stamp_ns, t.translation, t.rotation, is_static)
        }) {
            self.summary.undecodable(topic, &e);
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
