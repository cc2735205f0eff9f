//! A live run's own safety rules, for a real arm (explore's safety wrapper stays in the
//! controller as it is):
//!
//! - a wrench or pose older than 3 of its own periods (the stream's rate, measured at the start)
//!   → hold: the commanded wrench ramps to 0 within 0.1 s; 0.5 s without → abort;
//! - a force above `--abort-force` → retract along the measured normal and stop;
//! - the arm not following: its pose more than `--max-tracking-error` from where the commands
//!   should have taken it, or still while the set-point moves → abort;
//! - torques that contradict the tool's lever arm in the first contact → stop before moving on.
//!
//! Where the commands should have taken the arm: the impedance law's rest point. Along each axis
//! of the command's frame with stiffness k > 0 the law K·(x_d − x) + F_cmd + F_env = 0 rests at
//! x = x_d + (F_cmd + F_env)/k; the distance of the measured pose from that point, over those
//! axes, is the tracking error. Axes without stiffness (the pressing direction of Methods 1 and
//! 2) are force-controlled and have no position to track.

use super::stream::Stream;
use super::LiveParams;
use crate::math::{Isometry3, Vector3, Wrench6};
use crate::robot::{Command, Observation, Tool};
use std::collections::VecDeque;

/// Why a live run stopped early.
#[derive(Clone, Debug, PartialEq)]
pub enum LiveStop {
    /// A stream went quiet for too long.
    Stale {
        /// `wrench` or `pose`.
        stream: &'static str,
        /// How long since its last message \[s\].
        seconds: f64,
    },
    /// The force passed `--abort-force`.
    OverForce {
        /// The force \[N\].
        force: f64,
        /// The limit \[N\].
        limit: f64,
        /// The force's direction in the fixed frame (the measured normal): the way out.
        normal: Vector3,
    },
    /// The arm is farther than `--max-tracking-error` from the impedance law's rest point.
    Tracking {
        /// The distance \[m\].
        error: f64,
        /// The limit \[m\].
        limit: f64,
    },
    /// The commands asked for a motion and the arm did not move.
    NotFollowing {
        /// How far the set-point moved \[m\].
        setpoint: f64,
        /// How far the arm moved \[m\].
        arm: f64,
        /// Over how long \[s\].
        seconds: f64,
        /// How far the set-point led the arm's rest point, at the least \[m\].
        lead: f64,
    },
    /// The torques in the first contact contradict the tool's lever arm.
    Tool(String),
    /// Ctrl-C.
    Interrupted,
}

impl std::fmt::Display for LiveStop {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            LiveStop::Stale { stream, seconds } => {
                write!(f, "no {stream} message for {seconds:.2} s (the abort limit is 0.5 s)")
            }
            LiveStop::OverForce { force, limit, .. } => {
                write!(f, "force {force:.1} N above --abort-force {limit:.1} N")
            }
            LiveStop::Tracking { error, limit } => write!(
                f,
                "the arm is {:.1} mm from where the commands should have taken it (--max-tracking-error {:.1} mm)",
                error * 1e3,
                limit * 1e3
            ),
            LiveStop::NotFollowing { setpoint, arm, seconds, lead } => write!(
                f,
                "the arm does not follow: in {seconds:.2} s it moved {:.2} mm while the set-point moved {:.1} mm and led it by {:.1} mm or more",
                arm * 1e3,
                setpoint * 1e3,
                lead * 1e3
            ),
            LiveStop::Tool(why) => write!(f, "{why}"),
            LiveStop::Interrupted => write!(f, "interrupted"),
        }
    }
}

/// The ramp of a hold: the commanded wrench scaled down to 0 over [`HOLD_RAMP_S`] while the
/// streams are stale, and back up to 1 over as long once they are fresh again (a step back to the
/// full command would strike the surface with whatever the controller asks after the gap).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hold {
    level: f64,
    holding: bool,
    at: Option<i64>,
}

impl Default for Hold {
    fn default() -> Self {
        Hold { level: 1.0, holding: false, at: None }
    }
}

/// How long a hold takes to ramp the commanded wrench to 0 (and back) \[s\].
pub const HOLD_RAMP_S: f64 = 0.1;
/// A stream quiet for this long aborts the run \[s\].
pub const STALE_ABORT_S: f64 = 0.5;
/// A stream older than this many of its periods holds the arm.
pub const STALE_PERIODS: f64 = 3.0;

impl Hold {
    /// The level at `now`, moved from the last update toward 0 (holding) or 1.
    fn level_at(&self, now: i64) -> f64 {
        let Some(at) = self.at else { return self.level };
        let step = (now - at).max(0) as f64 * 1e-9 / HOLD_RAMP_S;
        if self.holding {
            (self.level - step).max(0.0)
        } else {
            (self.level + step).min(1.0)
        }
    }

    /// Holds from `now` when `hold`, releases when not.
    pub fn update(&mut self, hold: bool, now: i64) {
        self.level = self.level_at(now);
        self.holding = hold;
        self.at = Some(now);
    }

    /// Drops the commanded wrench to 0 at once and holds (the run is over).
    pub fn zero(&mut self, now: i64) {
        *self = Hold { level: 0.0, holding: true, at: Some(now) };
    }

    /// The factor on the commanded wrench at `now`.
    pub fn scale(&self, now: i64) -> f64 {
        self.level_at(now)
    }

    /// Whether it holds.
    pub fn holding(&self) -> bool {
        self.holding
    }
}

/// What the watchdog says of the streams.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Verdict {
    /// Hold the arm.
    pub hold: bool,
    /// Stop the run.
    pub stop: Option<LiveStop>,
}

/// How many contact samples the tool check takes.
const TOOL_SAMPLES: usize = 100;
/// The force above which a sample is in contact for the tool check \[N\].
const TOOL_CONTACT_N: f64 = 2.0;
/// How long the arm must have stood still while the set-point moved \[s\].
const FOLLOW_WINDOW_S: f64 = 0.5;
/// The arm stands: it moved less than this over the window \[m\].
const FOLLOW_STILL_M: f64 = 0.001;
/// A set-point that leads the arm's rest point by more than this the whole window asks for a
/// motion \[m\].
const FOLLOW_LEAD_M: f64 = 0.004;

/// The safety rules' state.
#[derive(Clone, Debug)]
pub struct Watchdog {
    abort_force: f64,
    max_tracking: f64,
    /// Contact samples of the tool check: (torque, predicted torque a × F, the minimal lever arm).
    tool_samples: Vec<(f64, f64, Vector3)>,
    tool_done: bool,
    follow: VecDeque<(i64, Vector3, Vector3, f64)>,
    /// The largest tracking error seen \[m\].
    pub max_tracking_seen: f64,
    /// Cycles the arm was held.
    pub held_cycles: u64,
}

impl Watchdog {
    /// The rules of `p` for `tool`.
    pub fn new(p: &LiveParams, _tool: &Tool) -> Self {
        Watchdog {
            abort_force: p.abort_force,
            max_tracking: p.max_tracking_error,
            tool_samples: Vec::new(),
            tool_done: false,
            follow: VecDeque::new(),
            max_tracking_seen: 0.0,
            held_cycles: 0,
        }
    }

    /// The streams' ages at `now`: hold past 3 periods, stop past 0.5 s.
    pub fn observe(&mut self, now: i64, wrench: &Stream, pose: &Stream, control_period: i64) -> Verdict {
        let mut v = Verdict::default();
        for (name, s) in [("wrench", wrench), ("pose", pose)] {
            let age = s.last_arrival.map_or(f64::INFINITY, |a| (now - a) as f64 * 1e-9);
            let period = s.period_ns().unwrap_or(control_period) as f64 * 1e-9;
            if age > STALE_ABORT_S {
                v.stop = v.stop.or(Some(LiveStop::Stale { stream: name, seconds: age }));
            }
            if age > STALE_PERIODS * period {
                v.hold = true;
            }
        }
        if v.hold {
            self.held_cycles += 1;
        }
        v
    }

    /// A fresh wrench: the force limit, and in the first contact the tool's lever arm.
    pub fn check_wrench(&mut self, obs: &Observation, tool: &Tool) -> Option<LiveStop> {
        let f = obs.wrench.force;
        if f.norm() > self.abort_force {
            let normal = obs.pose.rotation * f.normalize();
            return Some(LiveStop::OverForce { force: f.norm(), limit: self.abort_force, normal });
        }
        if self.tool_done || f.norm() < TOOL_CONTACT_N {
            return None;
        }
        self.tool_check(&obs.wrench, tool)
    }

    fn tool_check(&mut self, w: &Wrench6, tool: &Tool) -> Option<LiveStop> {
        let a = tool.axis_offset;
        let predicted = a.cross(&w.force);
        let minimal = w.force.cross(&w.torque) / w.force.norm_squared();
        self.tool_samples.push(((w.torque - predicted).norm(), predicted.norm(), minimal));
        if self.tool_samples.len() < TOOL_SAMPLES {
            return None;
        }
        self.tool_done = true;
        let n = self.tool_samples.len() as f64;
        let residual = self.tool_samples.iter().map(|s| s.0).sum::<f64>() / n;
        let size = self.tool_samples.iter().map(|s| s.1).sum::<f64>() / n;
        // A free-rolling roller takes its contact force through its axis: τ = a × F. The
        // sensor's noise and rolling resistance leave a few hundredths of a N·m.
        if residual <= 0.02 + 0.3 * size {
            return None;
        }
        let est = self.tool_samples.iter().map(|s| s.2).sum::<Vector3>() / n;
        Some(LiveStop::Tool(format!(
            "the torques contradict the tool: with the roller axis at ({:.3}, {:.3}, {:.3}) m in the sensor frame they leave {residual:.3} N·m unexplained (against {size:.3} N·m explained); they say the axis lies on the line through ({:.3}, {:.3}, {:.3}) m along the force: give --roller-offset",
            a.x, a.y, a.z, est.x, est.y, est.z
        )))
    }

    /// The command of a cycle against the arm's pose `x` and the measured wrench `w` (fixed
    /// frame): the tracking error and whether the arm follows.
    pub fn check_tracking(
        &mut self,
        now: i64,
        cmd: &Command,
        x: &Isometry3,
        w: &Wrench6,
    ) -> Option<LiveStop> {
        let imp = &cmd.impedance;
        let dx = x.translation.vector - cmd.setpoint.translation.vector;
        let pull = cmd.wrench.force + w.force;
        let mut e2 = 0.0;
        for i in 0..3 {
            let k = imp.stiffness[i];
            if k > 1.0 {
                let axis = imp.frame.matrix().column(i).into_owned();
                let e = axis.dot(&dx) - axis.dot(&pull) / k;
                e2 += e * e;
            }
        }
        let error = e2.sqrt();
        self.max_tracking_seen = self.max_tracking_seen.max(error);
        if error > self.max_tracking {
            return Some(LiveStop::Tracking { error, limit: self.max_tracking });
        }
        self.follow.push_back((now, cmd.setpoint.translation.vector, x.translation.vector, error));
        while self.follow.front().is_some_and(|f| (now - f.0) as f64 * 1e-9 > FOLLOW_WINDOW_S) {
            self.follow.pop_front();
        }
        let first = self.follow.front()?;
        let seconds = (now - first.0) as f64 * 1e-9;
        if seconds < 0.9 * FOLLOW_WINDOW_S {
            return None;
        }
        let setpoint = (cmd.setpoint.translation.vector - first.1).norm();
        let arm = self.follow.iter().map(|f| (f.2 - first.2).norm()).fold(0.0, f64::max);
        // The set-point walked away from an arm that stood.
        if setpoint > 0.010 && arm < 0.1 * setpoint.min(0.010) {
            return Some(LiveStop::NotFollowing { setpoint, arm, seconds, lead: error });
        }
        // The set-point leads an arm that stands, by more than any force explains: a controller
        // that caps its lead (Methods 1 to 3: max_lag) keeps asking for the same motion.
        let lead = self.follow.iter().map(|f| f.3).fold(f64::INFINITY, f64::min);
        if arm < FOLLOW_STILL_M && lead > FOLLOW_LEAD_M {
            return Some(LiveStop::NotFollowing { setpoint, arm, seconds, lead });
        }
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::robot::Impedance;

    fn params() -> LiveParams {
        LiveParams::default()
    }

    #[test]
    fn a_hold_ramps_to_zero_in_a_tenth_of_a_second_and_back_as_fast() {
        let mut h = Hold::default();
        assert_eq!(h.scale(0), 1.0);
        h.update(false, 500_000_000);
        assert_eq!(h.scale(600_000_000), 1.0, "fresh streams: the full command");
        h.update(true, 1_000_000_000);
        h.update(true, 1_050_000_000);
        assert!((h.scale(1_050_000_000) - 0.5).abs() < 1e-12, "half way after 50 ms");
        assert_eq!(h.scale(1_200_000_000), 0.0);
        h.update(false, 1_300_000_000);
        assert_eq!(h.scale(1_300_000_000), 0.0, "no step back to the full command");
        assert!((h.scale(1_325_000_000) - 0.25).abs() < 1e-12);
        assert_eq!(h.scale(1_400_000_000), 1.0);
        h.zero(1_500_000_000);
        assert_eq!(h.scale(1_900_000_000), 0.0);
    }

    #[test]
    fn a_stream_three_periods_old_holds_and_half_a_second_old_stops() {
        let mut w = Watchdog::new(&params(), &Tool::default());
        let mut s = Stream::default();
        let ms = 1_000_000;
        for k in 0..10 {
            s.arrived(k * 4 * ms, k * 4 * ms);
        }
        let last = 36 * ms;
        assert_eq!(w.observe(last + 4 * ms, &s, &s, 4 * ms), Verdict::default());
        let v = w.observe(last + 13 * ms, &s, &s, 4 * ms);
        assert!(v.hold && v.stop.is_none(), "{v:?}");
        let v = w.observe(last + 501 * ms, &s, &s, 4 * ms);
        assert!(matches!(v.stop, Some(LiveStop::Stale { stream: "wrench", .. })), "{v:?}");
    }

    #[test]
    fn the_tracking_error_is_the_distance_from_the_laws_rest_point() {
        let mut w = Watchdog::new(&params(), &Tool::default());
        let cmd = Command {
            setpoint: Isometry3::translation(0.0, 0.0, 0.0),
            wrench: Wrench6::default(),
            impedance: Impedance {
                frame: crate::math::Rotation3::identity(),
                stiffness: Vector3::new(2000.0, 2000.0, 0.0),
                damping: Vector3::zeros(),
            },
        };
        // 10 mm behind along x, pushed back by 20 N: the law rests at x = -20/2000 = -10 mm.
        let x = Isometry3::translation(-0.010, 0.0, 0.5);
        let env = Wrench6 { force: Vector3::new(-20.0, 0.0, 10.0), torque: Vector3::zeros() };
        assert!(w.check_tracking(0, &cmd, &x, &env).is_none());
        assert!(w.max_tracking_seen < 1e-12, "z has no stiffness: not tracked");
        // The same place with no force: 10 mm off, then 30 mm off: past the 20 mm limit.
        assert!(w.check_tracking(1, &cmd, &x, &Wrench6::default()).is_none());
        let far = Isometry3::translation(-0.030, 0.0, 0.0);
        let stop = w.check_tracking(2, &cmd, &far, &Wrench6::default());
        assert!(matches!(stop, Some(LiveStop::Tracking { error, .. }) if (error - 0.030).abs() < 1e-12));
    }

    #[test]
    fn an_arm_that_stands_while_its_set_point_moves_is_stopped() {
        let mut w = Watchdog::new(&params(), &Tool::default());
        let x = Isometry3::identity();
        let ms = 1_000_000;
        let mut stop = None;
        for k in 0..200 {
            // The set-point walks at 30 mm/s; the arm does not move; no stiffness so no
            // tracking error: only the follow rule can see it.
            let sp = Isometry3::translation(0.00003 * k as f64 * 4.0, 0.0, 0.0);
            let cmd = Command {
                setpoint: sp,
                wrench: Wrench6::default(),
                impedance: Impedance::isotropic(0.0, 0.0),
            };
            stop = w.check_tracking(k * 4 * ms, &cmd, &x, &Wrench6::default());
            if stop.is_some() {
                break;
            }
        }
        assert!(matches!(stop, Some(LiveStop::NotFollowing { .. })), "{stop:?}");
    }

    #[test]
    fn torques_through_the_axis_pass_the_tool_check_and_others_do_not() {
        let tool = Tool::default();
        let obs = |torque: Vector3| Observation {
            t_ns: 0,
            pose: Isometry3::identity(),
            wrench: Wrench6 { force: Vector3::new(1.0, 0.0, 10.0), torque },
            wrench_age: 0,
        };
        let mut good = Watchdog::new(&params(), &tool);
        let a = tool.axis_offset;
        let through = a.cross(&Vector3::new(1.0, 0.0, 10.0));
        assert!((0..TOOL_SAMPLES).all(|_| good.check_wrench(&obs(through), &tool).is_none()));
        let mut bad = Watchdog::new(&params(), &tool);
        // A roller 0.25 m below the sensor, where the tool says 0.10 m.
        let other = Vector3::new(0.0, 0.0, -0.25).cross(&Vector3::new(1.0, 0.0, 10.0));
        let stops: Vec<_> = (0..TOOL_SAMPLES).filter_map(|_| bad.check_wrench(&obs(other), &tool)).collect();
        assert_eq!(stops.len(), 1);
        assert!(stops[0].to_string().contains("--roller-offset"), "{}", stops[0]);
    }

    #[test]
    fn a_force_over_the_limit_stops_with_the_way_out() {
        let mut w = Watchdog::new(&params(), &Tool::default());
        let o = Observation {
            t_ns: 0,
            pose: Isometry3::identity(),
            wrench: Wrench6 { force: Vector3::new(0.0, 0.0, 60.0), torque: Vector3::zeros() },
            wrench_age: 0,
        };
        match w.check_wrench(&o, &Tool::default()) {
            Some(LiveStop::OverForce { force, limit, normal }) => {
                assert_eq!((force, limit), (60.0, 50.0));
                assert!((normal - Vector3::z()).norm() < 1e-12);
            }
            s => panic!("{s:?}"),
        }
    }
}
