//! A robot on a bus: the third [`Robot`] beside the simulator and the replay.
//!
//! Each cycle [`LiveRobot::observe`] takes what arrived — wrenches, poses (a PoseStamped topic
//! or the TF tree), static transforms — and pairs the newest wrench with the newest pose,
//! extrapolated to the wrench's stamp (never held back waiting for a later pose). Then
//! [`LiveRobot::command`] turns the controller's FRI command into what the arm behind the bus
//! takes ([`CommandMode`]), publishes it, and waits for the next period.
//!
//! Its safety rules ([`super::safety`]) end a run by returning no observation, with the reason in
//! [`LiveRobot::stop`]: the caller retracts and writes its outputs.

use super::bus::{Bus, Clock, Kind, Msg, TopicInfo, TF, TF_STATIC};
use super::msg::{Header, Pose, PoseStamped, Time, Wrench, WrenchStamped};
use super::safety::{Hold, LiveStop, Watchdog};
pub use super::stream::Stream;
use super::{CommandMode, LiveParams, PoseSource};
use crate::error::Result;
use crate::ingest::tf::{Chain, TfBuffer};
use crate::math::{na, Isometry3, Vector3, Wrench6};
use crate::robot::{Command, Observation, Robot, Tool};
use std::collections::VecDeque;

/// Messages refused, by reason.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Refused {
    /// A number not finite, or a rotation that is none.
    pub non_finite: u64,
    /// A stamp not after the last of its stream.
    pub out_of_order: u64,
}

/// The longest a wait blocks before it looks at the clock again \[ns\].
const WAIT_SLICE_NS: i64 = 1_000_000;

/// `a − b`.
fn minus(a: &Wrench6, b: &Wrench6) -> Wrench6 {
    Wrench6 { force: a.force - b.force, torque: a.torque - b.torque }
}

/// A pose with the stamp it holds at.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Stamped<T> {
    stamp: i64,
    value: T,
}

/// The robot at the other end of a bus.
pub struct LiveRobot {
    bus: Box<dyn Bus>,
    clock: Box<dyn Clock>,
    p: LiveParams,
    tool: Tool,
    tf: TfBuffer,
    chain: Option<Chain>,
    /// The wrench's frame, from the first wrench's header.
    pub sensor_frame: Option<String>,
    wrench: Option<Stamped<Wrench6>>,
    wrench_age: u32,
    poses: VecDeque<Stamped<Isometry3>>,
    velocity: Vector3,
    angular: Vector3,
    /// The wrench stream.
    pub wrenches: Stream,
    /// The pose stream.
    pub pose_stream: Stream,
    /// The bias taken off every wrench (set by the tare).
    pub bias: Wrench6,
    t0: i64,
    next: i64,
    period: i64,
    /// Messages refused.
    pub refused: Refused,
    /// Why the robot stopped observing, if it did.
    pub stop: Option<LiveStop>,
    hold: Hold,
    watch: Watchdog,
    inbox: Vec<(String, Msg)>,
    last: Option<Observation>,
    /// When kept ([`LiveRobot::keep_timings`]): for each target published, the clock when the
    /// newest wrench had arrived and when the target was sent \[ns\].
    pub timings: Option<Vec<(i64, i64)>>,
}

impl LiveRobot {
    /// A robot on `bus`, keeping time by `clock`: subscribes the wrench and pose topics and
    /// advertises the targets.
    ///
    /// # Errors
    /// The bus's.
    pub fn new(mut bus: Box<dyn Bus>, clock: Box<dyn Clock>, p: LiveParams, tool: Tool) -> Result<Self> {
        let t = &p.topics;
        bus.subscribe(&t.wrench, Kind::Wrench)?;
        match &p.pose {
            PoseSource::Tf { .. } => {
                bus.subscribe(TF, Kind::Tf)?;
                bus.subscribe(TF_STATIC, Kind::Tf)?;
            }
            PoseSource::Topic(topic) => bus.subscribe(topic, Kind::Pose)?,
        }
        bus.advertise(&t.target_wrench, Kind::Wrench)?;
        if p.command == CommandMode::Pose {
            bus.advertise(&t.target_pose, Kind::Pose)?;
        }
        let period = (1e9 / p.rate_hz).round() as i64;
        let now = clock.now_ns();
        let watch = Watchdog::new(&p, &tool);
        Ok(LiveRobot {
            bus,
            clock,
            tool,
            tf: TfBuffer::default(),
            chain: None,
            sensor_frame: None,
            wrench: None,
            wrench_age: 0,
            poses: VecDeque::new(),
            velocity: Vector3::zeros(),
            angular: Vector3::zeros(),
            wrenches: Stream::default(),
            pose_stream: Stream::default(),
            bias: Wrench6::default(),
            t0: now,
            next: now + period,
            period,
            refused: Refused::default(),
            stop: None,
            hold: Hold::default(),
            watch,
            inbox: Vec::new(),
            last: None,
            timings: None,
            p,
        })
    }

    /// Keeps, from now, when each target is sent and when its wrench arrived
    /// ([`LiveRobot::timings`]): for the loop's figures.
    pub fn keep_timings(&mut self) {
        self.timings = Some(Vec::with_capacity(1 << 16));
    }

    /// The safety rules' state (the largest tracking error, the cycles held).
    pub fn watchdog(&self) -> &Watchdog {
        &self.watch
    }

    /// The settings.
    pub fn params(&self) -> &LiveParams {
        &self.p
    }

    /// The tool.
    pub fn tool(&self) -> &Tool {
        &self.tool
    }

    /// The robot's clock now \[ns\].
    pub fn now_ns(&self) -> i64 {
        self.clock.now_ns()
    }

    /// Time since the start of the run \[s\].
    pub fn elapsed(&self) -> f64 {
        (self.clock.now_ns() - self.t0) as f64 * 1e-9
    }

    /// Starts the run's time (t = 0) now: the observations' times count from here.
    pub fn start_clock(&mut self) {
        self.t0 = self.clock.now_ns();
        self.next = self.t0 + self.period;
    }

    /// The topics others publish.
    pub fn graph(&self) -> Vec<TopicInfo> {
        self.bus.graph()
    }

    /// The TF tree as far as it is known (for messages).
    pub fn tf_description(&self) -> String {
        self.tf.describe()
    }

    /// The chain from the fixed frame to the sensor, once found.
    pub fn chain(&self) -> Option<&Chain> {
        self.chain.as_ref()
    }

    /// The newest wrench, bias removed, in the sensor frame.
    pub fn wrench(&self) -> Option<Wrench6> {
        self.wrench.map(|w| minus(&w.value, &self.bias))
    }

    /// The newest wrench as measured (no bias removed).
    pub fn raw_wrench(&self) -> Option<Wrench6> {
        self.wrench.map(|w| w.value)
    }

    /// The newest pose of the sensor in the fixed frame.
    pub fn pose(&self) -> Option<Isometry3> {
        self.poses.back().map(|p| p.value)
    }

    /// Takes what arrived and files it.
    ///
    /// # Errors
    /// The bus's.
    pub fn pump(&mut self) -> Result<()> {
        let now = self.clock.now_ns();
        self.inbox.clear();
        self.bus.take(&mut self.inbox)?;
        let inbox = std::mem::take(&mut self.inbox);
        for (topic, msg) in &inbox {
            match msg {
                Msg::Wrench(w) if *topic == self.p.topics.wrench => self.take_wrench(w, now),
                Msg::Pose(p) => {
                    let ok = matches!(&self.p.pose, PoseSource::Topic(t) if t == topic);
                    if ok {
                        self.take_pose_msg(p, now);
                    }
                }
                Msg::Tf(tf) if topic == TF || topic == TF_STATIC => self.take_tf(tf, topic == TF_STATIC, now),
                _ => {}
            }
        }
        self.inbox = inbox;
        Ok(())
    }

    fn take_wrench(&mut self, w: &WrenchStamped, now: i64) {
        let Some(value) = w.wrench.wrench6() else {
            self.refused.non_finite += 1;
            return;
        };
        let stamp = w.header.stamp.ns();
        if self.wrench.is_some_and(|last| stamp <= last.stamp) {
            self.refused.out_of_order += 1;
            return;
        }
        if self.sensor_frame.is_none() {
            self.sensor_frame = Some(w.header.frame_id.clone());
        }
        self.wrench = Some(Stamped { stamp, value });
        self.wrench_age = 0;
        self.wrenches.arrived(now, stamp);
    }

    fn take_pose_msg(&mut self, p: &PoseStamped, now: i64) {
        match p.pose.isometry() {
            Some(iso) => self.take_pose(p.header.stamp.ns(), iso, now),
            None => self.refused.non_finite += 1,
        }
    }

    fn take_tf(&mut self, tf: &super::msg::TfMessage, is_static: bool, now: i64) {
        let mut newest = None;
        for t in &tf.transforms {
            let (tr, q) = (t.transform.translation, t.transform.rotation);
            let before = self.tf.counts.invalid;
            let stamp = t.header.stamp.ns();
            self.tf.insert(
                t.header.frame_id.as_bytes(),
                t.child_frame_id.as_bytes(),
                stamp,
                [tr.x, tr.y, tr.z],
                [q.x, q.y, q.z, q.w],
                is_static,
            );
            if self.tf.counts.invalid > before {
                self.refused.non_finite += 1;
            } else if !is_static {
                newest = Some(newest.map_or(stamp, |n: i64| n.max(stamp)));
            }
        }
        if self.chain.is_none() {
            if let (Some(frame), PoseSource::Tf { fixed }) = (&self.sensor_frame, &self.p.pose) {
                self.chain = self.tf.chain(frame, fixed.as_deref()).ok();
            }
        }
        let Some(chain) = &self.chain else { return };
        // The pose at the newest dynamic stamp: every link of the chain at that time.
        let stamp = newest.or_else(|| is_static.then(|| self.poses.back().map_or(0, |p| p.stamp)));
        if let Some(stamp) = stamp {
            let reach = 3 * self.period.max(1);
            if let Some(iso) = self.tf.pose_held(chain, stamp, reach) {
                if self.poses.back().is_none_or(|p| stamp > p.stamp) {
                    self.take_pose(stamp, iso, now);
                    self.tf.forget_before(stamp - 1_000_000_000);
                }
            }
        }
    }

    fn take_pose(&mut self, stamp: i64, iso: Isometry3, now: i64) {
        if let Some(last) = self.poses.back() {
            if stamp <= last.stamp {
                self.refused.out_of_order += 1;
                return;
            }
            // Velocity from the last two poses, lightly filtered (a 2-sample mean of the
            // differences: the arm's pose is smooth, its quantisation is not).
            let dt = (stamp - last.stamp) as f64 * 1e-9;
            let v = (iso.translation.vector - last.value.translation.vector) / dt;
            let w = (iso.rotation * last.value.rotation.inverse()).scaled_axis() / dt;
            self.velocity = 0.5 * (self.velocity + v);
            self.angular = 0.5 * (self.angular + w);
        }
        self.poses.push_back(Stamped { stamp, value: iso });
        while self.poses.len() > 2 {
            self.poses.pop_front();
        }
        self.pose_stream.arrived(now, stamp);
    }

    /// The newest pose extrapolated to `stamp` (at most three periods ahead; the rotation held).
    fn pose_at(&self, stamp: i64) -> Option<Isometry3> {
        let last = self.poses.back()?;
        let ahead = ((stamp - last.stamp) as f64 * 1e-9).clamp(0.0, 3.0 * self.period as f64 * 1e-9);
        let mut p = last.value;
        p.translation.vector += self.velocity * ahead;
        Some(p)
    }

    /// The velocity of the sensor origin, from the poses \[m/s\].
    pub fn velocity(&self) -> Vector3 {
        self.velocity
    }

    /// The newest wrench in the fixed frame's axes, bias removed.
    pub fn wrench_in_fixed(&self) -> Option<Wrench6> {
        let (w, p) = (self.wrench()?, self.pose()?);
        Some(Wrench6 { force: p.rotation * w.force, torque: p.rotation * w.torque })
    }

    /// The observation of now: the newest wrench with the pose at its stamp.
    fn observation(&self) -> Option<Observation> {
        let w = self.wrench?;
        let pose = self.pose_at(w.stamp)?;
        let t = (self.clock.now_ns() - self.t0).max(0) as u64;
        Some(Observation { t_ns: t, pose, wrench: minus(&w.value, &self.bias), wrench_age: self.wrench_age })
    }

    /// Ends the run with `why` (the first reason stands).
    pub fn halt(&mut self, why: LiveStop) {
        if self.stop.is_none() {
            self.stop = Some(why);
        }
    }

    /// What the arm is sent for `cmd` now: the target wrench, and in pose mode the target pose.
    fn targets(&self, cmd: &Command) -> (Wrench6, Option<Isometry3>) {
        let x = self.pose().unwrap_or(cmd.setpoint);
        let k = cmd.impedance.stiffness_matrix();
        let d = cmd.impedance.damping_matrix();
        let e = cmd.setpoint.translation.vector - x.translation.vector;
        let rot_err = (cmd.setpoint.rotation * x.rotation.inverse()).scaled_axis();
        let torque = self.p.rot_stiffness * rot_err - self.p.rot_damping * self.angular + cmd.wrench.torque;
        let scale = self.hold.scale(self.clock.now_ns());
        match self.p.command {
            // eq. (1), closed here: the force the impedance law asks for, with the command's own.
            CommandMode::Wrench => {
                let force = k * e - d * self.velocity + cmd.wrench.force;
                (Wrench6 { force: force * scale, torque: torque * scale }, None)
            }
            // The arm's own spring K_r pulls toward the target pose; the wrench adds what the
            // command's impedance asks beyond it.
            CommandMode::Pose => {
                let kr = na::Matrix3::identity() * self.p.stiffness;
                let dr = na::Matrix3::identity() * self.p.damping;
                let force = (k - kr) * e - (d - dr) * self.velocity + cmd.wrench.force;
                let target = if scale < 1.0 { x } else { cmd.setpoint };
                (Wrench6 { force: force * scale, torque: cmd.wrench.torque * scale }, Some(target))
            }
        }
    }

    fn publish(&mut self, cmd: &Command) -> Result<()> {
        let (wrench, pose) = self.targets(cmd);
        let (wrench, pose) =
            if wrench.is_finite() { (wrench, pose) } else { (Wrench6::default(), self.pose()) };
        let frame = self.chain.as_ref().map_or_else(|| "world".to_string(), |c| c.fixed().to_string());
        let stamp = Time::from_ns(self.clock.ros_time_ns());
        let header = Header { stamp, frame_id: frame };
        let w = WrenchStamped { header: header.clone(), wrench: Wrench::of(&wrench) };
        self.bus.publish(&self.p.topics.target_wrench.clone(), &Msg::Wrench(w))?;
        if let Some(p) = pose {
            let msg = PoseStamped { header, pose: Pose::of(&p) };
            self.bus.publish(&self.p.topics.target_pose.clone(), &Msg::Pose(msg))?;
        }
        if let (Some(t), Some(arrived)) = (self.timings.as_mut(), self.wrenches.last_arrival) {
            t.push((arrived, self.clock.now_ns()));
        }
        Ok(())
    }

    /// Releases the arm: a zero target wrench (and in pose mode the pose it is at), published
    /// once, for an end that cannot retreat.
    ///
    /// # Errors
    /// The bus's.
    pub fn release(&mut self) -> Result<()> {
        let here = self.pose().unwrap_or_else(Isometry3::identity);
        self.hold.zero(self.clock.now_ns());
        self.publish(&Command::hold(here, 0.0, 0.0))
    }

    /// Waits for the next cycle: the first new wrench within half a period (of the control or
    /// of the wrench stream, the shorter) of the next period's time, or that window's end
    /// without one. A cycle so runs as its wrench arrives — the time from a wrench to its
    /// target is the computation's, not the period's — while the schedule keeps the control
    /// rate when the sensor runs faster.
    ///
    /// # Errors
    /// The clock's or the bus's.
    pub fn wait(&mut self) -> Result<()> {
        let half = self.period.min(self.wrenches.period_ns().unwrap_or(self.period)) / 2;
        let (opens, closes) = (self.next - half, self.next + half);
        let seen = self.wrenches.count;
        // The last cycle's wrench is a cycle older now, until a new one comes.
        self.wrench_age = self.wrench_age.saturating_add(1);
        loop {
            let now = self.clock.now_ns();
            if now >= closes {
                break;
            }
            // Messages that come before the window wait in the reader; it opens with them.
            if now >= opens {
                self.pump()?;
                if self.wrenches.count > seen {
                    break;
                }
            }
            let until = if now < opens { opens } else { closes.min(now + WAIT_SLICE_NS) };
            if !self.bus.wait(until - self.clock.now_ns())? {
                self.clock.sleep_until(until)?;
            }
        }
        self.next += self.period;
        // A loop that fell behind by more than a period starts afresh from now.
        let now = self.clock.now_ns();
        if self.next < now {
            self.next = now + self.period;
        }
        Ok(())
    }

    /// Publishes the targets for `cmd` and waits for the next period, without the run's
    /// watchdog (the tare, the descent and the retreat use it before and after the run).
    ///
    /// # Errors
    /// The bus's or the clock's.
    pub fn send(&mut self, cmd: &Command) -> Result<()> {
        self.publish(cmd)?;
        self.wait()?;
        self.pump()
    }

    /// How long the older of the two streams has been quiet \[s\].
    pub fn quiet_for(&self) -> f64 {
        let now = self.clock.now_ns();
        [&self.wrenches, &self.pose_stream]
            .iter()
            .map(|s| s.last_arrival.map_or(f64::INFINITY, |a| (now - a) as f64 * 1e-9))
            .fold(0.0, f64::max)
    }

    /// Whether both streams are fresh now (not older than `periods` of their own periods).
    pub fn fresh(&self, periods: f64) -> bool {
        let now = self.clock.now_ns();
        [&self.wrenches, &self.pose_stream].iter().all(|s| {
            let age = s.last_arrival.map_or(i64::MAX, |a| now - a);
            let period = s.period_ns().unwrap_or(self.period);
            (age as f64) <= periods * period as f64
        })
    }
}

impl Robot for LiveRobot {
    fn period_ns(&self) -> u64 {
        self.period as u64
    }

    fn observe(&mut self) -> Result<Option<Observation>> {
        self.pump()?;
        if self.stop.is_some() {
            return Ok(None);
        }
        let now = self.clock.now_ns();
        let verdict = self.watch.observe(now, &self.wrenches, &self.pose_stream, self.period);
        self.hold.update(verdict.hold, now);
        if let Some(why) = verdict.stop {
            self.halt(why);
            return Ok(None);
        }
        let Some(obs) = self.observation() else {
            return Ok(self.last);
        };
        if obs.is_fresh() {
            if let Some(why) = self.watch.check_wrench(&obs, &self.tool) {
                self.halt(why);
                return Ok(None);
            }
        }
        self.last = Some(obs);
        Ok(Some(obs))
    }

    fn command(&mut self, cmd: &Command) -> Result<()> {
        if let (Some(x), Some(w)) = (self.pose(), self.wrench_in_fixed()) {
            if let Some(why) = self.watch.check_tracking(self.clock.now_ns(), cmd, &x, &w) {
                self.halt(why);
            }
        }
        self.publish(cmd)?;
        self.wait()
    }
}
