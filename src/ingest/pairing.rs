//! Pairing each wrench with the sensor's pose at its stamp, from one of two pose sources: a
//! pose topic (PoseStamped, or a haptimap log's PoseInFrame), or the TF tree (the chain from
//! the fixed frame down to the sensor frame, see [`super::tf`]).
//!
//! A wrench waits until its pose is as known as it will be (a pose at or after its stamp, on
//! every dynamic link of the chain), then pairs with the pose there: exact, or interpolated
//! between the two around it (no pose across a gap longer than [`MAX_POSE_GAP_NS`]). When the
//! tool's mass is compensated the sensor's acceleration is wanted too: the second difference of
//! the positions [`ACC_STEP_NS`] either side, and the wrench waits for the later one.
//!
//! Which source is used is decided once, when the first wrench has waited
//! [`DECIDE_GRACE_NS`] of the log (so that the static transforms recorded at the start are in):
//! the topic asked for; else the TF tree when it holds the sensor frame; else the pose topic.

use super::message::{isometry, PoseMsg, WrenchMsg};
use super::tf::{Chain, ChainTop, TfBuffer};
use crate::math::{na, Isometry3, Vector3};
use std::collections::VecDeque;

/// Poses farther apart than this are a gap: no pose is interpolated across it \[ns\] (0.1 s).
pub const MAX_POSE_GAP_NS: i64 = super::tf::MAX_GAP_NS;
/// Wrenches waiting for a pose before the oldest is given up as unpaired, and the most poses
/// kept for them.
pub const MAX_WAITING: usize = 100_000;
/// A wrench after the last pose pairs with it when within this \[ns\] (10 ms).
pub const LAST_POSE_REACH_NS: i64 = 10_000_000;
/// How long the first wrench waits before the pose source is chosen \[ns\] (0.5 s of the log).
pub const DECIDE_GRACE_NS: i64 = 500_000_000;
/// The step of the second difference that gives the sensor's acceleration \[ns\] (10 ms).
pub const ACC_STEP_NS: i64 = 10_000_000;

/// Where the poses come from.
#[derive(Clone, Debug, PartialEq)]
pub enum PoseSource {
    /// Not chosen yet.
    Undecided,
    /// A pose topic.
    Topic(String),
    /// The TF tree, through this chain.
    Tf(Chain),
    /// None could be used: why.
    Failed(String),
}

/// What the stream knows of the pose topics when the source is chosen.
#[derive(Clone, Debug, Default)]
pub struct Candidates {
    /// The topic asked for (`--pose-topic`, or a haptimap log's metadata) and whether it is a TF
    /// topic (`None`: no channel of that name yet).
    pub asked: Option<(String, Option<bool>)>,
    /// The first pose topic seen.
    pub pose_topic: Option<String>,
    /// The sensor frame: asked for, or the first wrench's frame id.
    pub sensor_frame: Option<String>,
    /// The fixed frame asked for.
    pub fixed_frame: Option<String>,
    /// Whether any TF topic was seen.
    pub tf_topics: bool,
    /// Whether the TF tree was asked for (`--tf-frames`, `--fixed-frame`, `--sensor-frame`).
    pub tf_asked: bool,
}

/// The pairing state.
#[derive(Debug)]
pub struct Pairer {
    /// The pose source.
    pub source: PoseSource,
    /// The transforms read.
    pub tf: TfBuffer,
    /// The static top of the TF chain, multiplied once while its links stand.
    tf_top: Option<ChainTop>,
    poses: VecDeque<PoseMsg>,
    waiting: VecDeque<WrenchMsg>,
    /// The stamp of the last wrench pushed.
    last_wrench: Option<i64>,
    /// Whether to wait for and compute the acceleration.
    want_acc: bool,
    /// Wrenches given up (no pose, too many waiting).
    pub unpaired: u64,
    /// Wrenches in another frame than the sensor's (TF source).
    pub other_frame: u64,
    /// Wrenches stamped before the pose stream's first pose or after its last (a driver's
    /// wrench starts before its arm's TF): not mapped, and not a loss.
    pub outside: u64,
    /// Whether a wrench has been paired yet.
    paired_any: bool,
}

/// A wrench with its pose and the sensor's acceleration in the fixed frame (zero when not asked
/// for, or not known).
pub type Paired = (WrenchMsg, Isometry3, Vector3);

impl Pairer {
    /// A pairer; `want_acc` when the tool's mass is compensated.
    pub fn new(want_acc: bool) -> Self {
        Pairer {
            source: PoseSource::Undecided,
            tf: TfBuffer::default(),
            tf_top: None,
            poses: VecDeque::new(),
            waiting: VecDeque::new(),
            last_wrench: None,
            want_acc,
            unpaired: 0,
            other_frame: 0,
            outside: 0,
            paired_any: false,
        }
    }

    /// A wrench (stamps increasing; the caller refuses the others).
    pub fn push_wrench(&mut self, w: WrenchMsg) {
        self.last_wrench = Some(w.stamp);
        self.waiting.push_back(w);
        while self.waiting.len() > MAX_WAITING {
            self.waiting.pop_front();
            self.unpaired += 1;
        }
    }

    /// A pose of the pose topic (stamps not decreasing; the caller refuses the others).
    pub fn push_pose(&mut self, p: PoseMsg) {
        if matches!(self.source, PoseSource::Tf(_) | PoseSource::Failed(_)) {
            return;
        }
        self.poses.push_back(p);
        while self.poses.len() > MAX_WAITING {
            self.poses.pop_front();
        }
    }

    /// Whether a pose topic message has been pushed.
    pub fn has_poses(&self) -> bool {
        !self.poses.is_empty()
    }

    /// Chooses the pose source when it is time (see the module's description); `end` at the end
    /// of the log.
    pub fn decide(&mut self, c: &Candidates, end: bool) {
        if self.source != PoseSource::Undecided {
            return;
        }
        let settled = end
            || match (self.waiting.front(), self.waiting.back()) {
                (Some(a), Some(b)) => b.stamp.saturating_sub(a.stamp) >= DECIDE_GRACE_NS,
                _ => false,
            };
        let tf_chain = |tf: &TfBuffer| -> Result<Chain, String> {
            match &c.sensor_frame {
                Some(s) if !s.is_empty() => tf.chain(s, c.fixed_frame.as_deref()),
                _ => Err(format!(
                    "the wrench messages name no frame (an empty frame_id): give --sensor-frame; {}",
                    tf.describe()
                )),
            }
        };
        self.source = match &c.asked {
            Some((t, Some(false))) => PoseSource::Topic(t.clone()),
            _ if !settled => return,
            Some((t, None)) => PoseSource::Failed(format!("the log has no topic `{t}` (--pose-topic)")),
            Some((_, Some(true))) => match tf_chain(&self.tf) {
                Ok(chain) => PoseSource::Tf(chain),
                Err(e) => PoseSource::Failed(e),
            },
            None => {
                let tf = (c.tf_topics || c.tf_asked).then(|| tf_chain(&self.tf));
                match (tf, &c.pose_topic) {
                    (Some(Ok(chain)), _) => PoseSource::Tf(chain),
                    (Some(Err(e)), _) if c.tf_asked => PoseSource::Failed(e),
                    (_, Some(t)) if self.has_poses() => PoseSource::Topic(t.clone()),
                    (Some(Err(e)), _) => PoseSource::Failed(e),
                    (None, Some(t)) => PoseSource::Failed(format!(
                        "the pose topic `{t}` has no usable messages before the wrenches end"
                    )),
                    (None, None) => PoseSource::Failed("the log has no pose topic and no TF tree".into()),
                }
            }
        };
        if matches!(self.source, PoseSource::Tf(_)) {
            self.poses.clear();
        }
    }

    /// The time a wrench at `t` needs the pose source to reach.
    fn needs(&self, t: i64) -> i64 {
        if self.want_acc {
            t.saturating_add(ACC_STEP_NS)
        } else {
            t
        }
    }

    /// The newest time the pose source reaches.
    fn reach(&self) -> Option<i64> {
        match &self.source {
            PoseSource::Topic(_) => self.poses.back().map(|p| p.stamp),
            PoseSource::Tf(chain) => self.tf.reach(chain),
            _ => None,
        }
    }

    /// The pose at `t`, when known.
    fn pose_at(&self, t: i64) -> Option<Isometry3> {
        match &self.source {
            PoseSource::Topic(_) => pose_in(&self.poses, t).map(|p| isometry(&p)),
            PoseSource::Tf(chain) => match &self.tf_top {
                Some(top) if self.tf.is_current(top) => self.tf.pose_from(chain, top, t),
                _ => self.tf.pose(chain, t),
            },
            _ => None,
        }
    }

    /// Makes the TF chain's static top anew if its links changed since it was made.
    fn refresh_top(&mut self) {
        if let PoseSource::Tf(chain) = &self.source {
            if !self.tf_top.is_some_and(|top| self.tf.is_current(&top)) {
                self.tf_top = Some(self.tf.chain_top(chain));
            }
        }
    }

    /// The sensor's acceleration at `t` in the fixed frame, by the second difference of the
    /// positions `ACC_STEP_NS` either side (zero where they are not known).
    fn acc_at(&self, t: i64, here: &Isometry3) -> Vector3 {
        if !self.want_acc {
            return Vector3::zeros();
        }
        let h = ACC_STEP_NS;
        match (self.pose_at(t - h), self.pose_at(t + h)) {
            (Some(a), Some(b)) => {
                let s = h as f64 * 1e-9;
                (a.translation.vector - 2.0 * here.translation.vector + b.translation.vector) / (s * s)
            }
            _ => Vector3::zeros(),
        }
    }

    /// Pairs the waiting wrenches whose pose is known, in order, handing each to `out`.
    pub fn drain(&mut self, out: &mut impl FnMut(Paired)) {
        if matches!(self.source, PoseSource::Undecided) {
            return;
        }
        self.refresh_top();
        while let Some(w) = self.waiting.front().copied() {
            if let PoseSource::Failed(_) = self.source {
                self.waiting.pop_front();
                self.unpaired += 1;
                continue;
            }
            match self.reach() {
                Some(r) if r >= self.needs(w.stamp) => {}
                _ => break,
            }
            self.waiting.pop_front();
            self.emit(w, None, out);
        }
        self.forget();
    }

    fn emit(&mut self, w: WrenchMsg, held: Option<i64>, out: &mut impl FnMut(Paired)) {
        if matches!(self.source, PoseSource::Tf(_)) && !w.in_sensor_frame {
            self.other_frame += 1;
            return;
        }
        let pose = match (held, &self.source) {
            (None, _) => self.pose_at(w.stamp),
            (Some(reach), PoseSource::Tf(chain)) => self.tf.pose_held(chain, w.stamp, reach),
            (Some(reach), _) => {
                self.poses.back().filter(|p| w.stamp.abs_diff(p.stamp) <= reach as u64).map(isometry)
            }
        };
        match pose {
            Some(p) => {
                self.paired_any = true;
                let acc = self.acc_at(w.stamp, &p);
                out((w, p, acc));
            }
            // Before the first pose, or (held: at the end) after the last.
            None if !self.paired_any || held.is_some() => self.outside += 1,
            None => self.unpaired += 1,
        }
    }

    /// Drops the poses no waiting or later wrench needs.
    fn forget(&mut self) {
        let Some(oldest) = self.waiting.front().map(|w| w.stamp).or(self.last_wrench) else { return };
        let keep = oldest.saturating_sub(if self.want_acc { ACC_STEP_NS } else { 0 });
        while self.poses.len() >= 2 && self.poses[1].stamp <= keep {
            self.poses.pop_front();
        }
        if matches!(self.source, PoseSource::Tf(_)) {
            self.tf.forget_before(keep);
        }
    }

    /// At the end of the log: the source chosen if it was not, the wrenches that can still pair
    /// paired (those just past the last pose pair with it, within [`LAST_POSE_REACH_NS`]), the
    /// others counted outside the pose stream.
    pub fn finish(&mut self, c: &Candidates, out: &mut impl FnMut(Paired)) {
        self.decide(c, true);
        self.drain(out);
        while let Some(w) = self.waiting.pop_front() {
            if matches!(self.source, PoseSource::Failed(_)) {
                self.unpaired += 1;
                continue;
            }
            match self.pose_at(w.stamp) {
                Some(_) => self.emit(w, None, out),
                None => self.emit(w, Some(LAST_POSE_REACH_NS), out),
            }
        }
    }
}

/// The pose at `t` in a sorted window of poses: exact, or interpolated between the two around
/// it when they are at most [`MAX_POSE_GAP_NS`] apart.
fn pose_in(poses: &VecDeque<PoseMsg>, t: i64) -> Option<PoseMsg> {
    let k = poses.partition_point(|p| p.stamp < t);
    let b = *poses.get(k)?;
    if b.stamp == t {
        return Some(b);
    }
    let a = *poses.get(k.checked_sub(1)?)?;
    if b.stamp.checked_sub(a.stamp).is_none_or(|d| d > MAX_POSE_GAP_NS) {
        return None;
    }
    let u = (t - a.stamp) as f64 / (b.stamp - a.stamp) as f64;
    let lerp = |x: f64, y: f64| x + (y - x) * u;
    let quat =
        |o: &[f64; 4]| na::UnitQuaternion::from_quaternion(na::Quaternion::new(o[3], o[0], o[1], o[2]));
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

#[cfg(test)]
mod tests {
    use super::*;

    fn w(stamp: i64) -> WrenchMsg {
        WrenchMsg { stamp, force: [0.0; 3], torque: [0.0; 3], in_sensor_frame: true }
    }

    fn p(stamp: i64, x: f64) -> PoseMsg {
        PoseMsg { stamp, position: [x, 0.0, 0.0], orientation: [0.0, 0.0, 0.0, 1.0] }
    }

    fn topic() -> Candidates {
        Candidates { asked: Some(("/pose".into(), Some(false))), ..Default::default() }
    }

    #[test]
    fn wrenches_pair_with_interpolated_poses_once_a_later_pose_is_in() {
        let mut pr = Pairer::new(false);
        let mut got = Vec::new();
        pr.push_pose(p(0, 0.0));
        pr.push_wrench(w(5));
        pr.decide(&topic(), false);
        pr.drain(&mut |x| got.push(x));
        assert!(got.is_empty(), "no pose after 5 yet");
        pr.push_pose(p(10, 1.0));
        pr.drain(&mut |x| got.push(x));
        assert_eq!(got.len(), 1);
        assert!((got[0].1.translation.x - 0.5).abs() < 1e-12);
    }

    #[test]
    fn the_acceleration_is_the_second_difference() {
        // x = t² (t in s): acceleration 2 m/s², poses every 1 ms.
        let mut pr = Pairer::new(true);
        let mut got = Vec::new();
        pr.decide(&topic(), false);
        for k in 0..100 {
            let t = k * 1_000_000;
            let s = t as f64 * 1e-9;
            pr.push_pose(p(t, s * s));
            if k == 40 {
                pr.push_wrench(w(t));
            }
            pr.drain(&mut |x| got.push(x));
        }
        assert_eq!(got.len(), 1);
        assert!((got[0].2.x - 2.0).abs() < 1e-6, "{}", got[0].2);
    }

    #[test]
    fn tf_is_chosen_when_it_holds_the_sensor_frame() {
        let id = [0.0, 0.0, 0.0, 1.0];
        let mut pr = Pairer::new(false);
        let c = Candidates {
            pose_topic: Some("/pose".into()),
            sensor_frame: Some("sensor".into()),
            tf_topics: true,
            ..Default::default()
        };
        pr.push_pose(p(0, 9.0));
        pr.tf.insert(b"world", b"sensor", 0, [1.0, 0.0, 0.0], id, false);
        pr.push_wrench(w(0));
        pr.decide(&c, false);
        assert_eq!(pr.source, PoseSource::Undecided, "the first wrench has not waited long enough");
        pr.tf.insert(b"world", b"sensor", DECIDE_GRACE_NS, [1.0, 0.0, 0.0], id, false);
        pr.push_wrench(w(DECIDE_GRACE_NS));
        pr.decide(&c, false);
        assert!(
            matches!(&pr.source, PoseSource::Tf(ch) if ch.describe() == "world → sensor"),
            "{:?}",
            pr.source
        );
        let mut got = Vec::new();
        pr.drain(&mut |x| got.push(x));
        assert_eq!(got.len(), 2);
        assert_eq!(got[0].1.translation.x, 1.0);
        // Without the sensor frame in the tree, the pose topic.
        let mut pr = Pairer::new(false);
        pr.push_pose(p(0, 9.0));
        pr.tf.insert(b"world", b"other", 0, [1.0, 0.0, 0.0], id, false);
        pr.push_wrench(w(0));
        pr.decide(&c, true);
        assert_eq!(pr.source, PoseSource::Topic("/pose".into()));
    }
}
