//! Controllers, shaped like KUKA's Fast Research Interface (FRI).
//!
//! Each control cycle a [`Controller`] gets a [`robot::Observation`](Observation) (time, measured
//! sensor pose, measured 6D wrench) and returns a [`robot::Command`](Command): exactly what FRI
//! lets one set in Cartesian impedance mode, eq. (1) of the paper: the set-point x_FRI, the
//! wrench F_FRI, the stiffness k_c and the damping d_c per axis of a frame. The same trait drives
//! the simulator, a log replay and a real arm; nothing here knows about scenes or the simulator.
//!
//! The paper's methods are planar: they run in a [`crate::robot::Plane`] ([`planar`]), see the
//! plane's projection of each observation and emit their commands in it; the axis normal to the
//! plane is held by stiffness at the depth the run started at.
//!
//! - [`method1`]: superposition of motion and force control (paper §III).
//! - [`method2`]: rotation of the control frame (paper §IV).
//! - [`method3`]: ours, not the paper's: the force-derived tangent, curvature feed-forward and
//!   speed adaptation.
//! - [`planar`]: the 2D view of observations and commands, and the setup both methods share.
//! - [`force_law`]: the force PID of eq. (3), shared by both.
//! - [`profile`]: how far the set-point advances each cycle (constant speed, or eq. (2)).
//! - [`safety`]: the wrapper that clamps commands and stops a run on a fault.
//!
//! Start with [`build`], which makes the controller a [`ControlParams`] asks for.

pub mod force_law;
pub mod method1;
pub mod method2;
pub mod method3;
pub mod planar;
pub mod profile;
pub mod safety;

pub use crate::record::{ControllerState, Fault, Method, Mode};
pub use force_law::{ForceGains, ForcePid};
pub use profile::{MotionProfile, ProfileKind};
pub use safety::{Safety, SafetyLimits};

use crate::error::{Error, Result};
use crate::math::{Isometry3, Point, Vector};
use crate::robot::{Command, Observation, Plane, Tool};
use serde::{Deserialize, Serialize};

/// A controller in the FRI shape.
pub trait Controller: Send {
    /// One control cycle: from what the robot measures to what it is commanded.
    fn step(&mut self, obs: &Observation) -> Command;
    /// The state after the last cycle.
    fn state(&self) -> ControllerState;
    /// The fault that stopped it, if any (only the safety wrapper has faults).
    fn fault(&self) -> Option<Fault> {
        None
    }
}

/// How Method 1 turns its measured torque into a direction of motion.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum M1Direction {
    /// The paper's eq. (4): α = 1 − |τ̂|, β = sgn(τ̂)·√(1 − α²).
    Paper,
    /// Ours, not the paper's: move along the tangent of the force-derived normal.
    Geometric,
}

/// Method 1's own settings.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct Method1Params {
    /// Dead-band on the normalised torque τ̂ (default 0.05): below it τ̂ reads 0, above it is
    /// rescaled so that τ̂ = 1 still reads 1. Without it, rolling friction tilts the motion.
    pub dead_band: f64,
    /// The paper's direction law or the geometric variant (default paper).
    pub direction: M1Direction,
}

impl Default for Method1Params {
    fn default() -> Self {
        Method1Params { dead_band: 0.05, direction: M1Direction::Paper }
    }
}

/// Method 2's own settings.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct Method2Params {
    /// Gain kf_c of eq. (9) at the reference speed: frame rotation per cycle per newton of
    /// tangential force \[rad/N\] (default 0.002).
    pub k_theta: f64,
    /// Largest frame rotation in one cycle at the reference speed \[rad\] (default 0.03).
    pub max_theta: f64,
    /// Below this fraction of the desired force the contact is "about to be lost" and the
    /// global rotation model wraps the frame around the edge (default 0.3).
    pub lost_fraction: f64,
    /// The speed at which `k_theta` and `max_theta` hold \[m/s\] (default 0.02, the default
    /// speed). Faster, both grow in proportion to the speed: around an edge the roller turns at
    /// v / r, and eq. (9) can turn the frame at most kf_c·|F| per cycle, so a gain tuned at one
    /// speed lags the edge at a faster one (see [`method2`]).
    pub reference_speed: f64,
}

impl Default for Method2Params {
    fn default() -> Self {
        Method2Params { k_theta: 0.002, max_theta: 0.03, lost_fraction: 0.3, reference_speed: 0.02 }
    }
}

impl Method2Params {
    /// The factor by which eq. (9)'s gain and bound grow at cruising speed `speed` \[m/s\]:
    /// max(1, speed / reference_speed). Exactly 1 at and below the reference speed.
    pub fn speed_factor(&self, speed: f64) -> f64 {
        if speed <= self.reference_speed {
            1.0
        } else {
            speed / self.reference_speed
        }
    }
}

/// Method 3's own settings (ours, not the paper's; see [`method3`]).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct Method3Params {
    /// Slowest set-point speed, taken on any discontinuity signal \[m/s\] (default 0.06).
    pub floor_speed: f64,
    /// Fastest cruise on a face, whatever the profile's speed \[m/s\] (default 0.12): a wall the
    /// tool cannot see coming is met at this speed, with a peak of about 0.81·v·√(k·M) on a
    /// contact of stiffness k (49 N on wood at 0.12 m/s, just under the 50 N abort; see
    /// [`method3::impact_peak`]).
    pub impact_speed: f64,
    /// Largest acceleration across the path, v·ω with ω the normal's turn rate: the speed is
    /// held to lateral_accel / |ω| \[m/s²\] (default 3).
    pub lateral_accel: f64,
    /// Half-width of the force band, as a fraction of F_des, outside which the speed drops
    /// (default 0.3).
    pub band: f64,
    /// |F| below this fraction of F_des: contact weakening, the speed drops (default 0.6).
    pub weak_fraction: f64,
    /// |F| below this fraction of F_des: the normal is no longer read from the force and the
    /// roller wraps the edge at v / r (default 0.3).
    pub lost_fraction: f64,
    /// Raw force along the last direction of motion, as a fraction of F_des, that reads as a wall
    /// ahead (default 0.3).
    pub tangential_fraction: f64,
    /// Time without a signal before the speed climbs again \[s\] (default 0.02).
    pub hold: f64,
    /// How fast the speed climbs back on a face \[m/s²\] (default 3).
    pub accel: f64,
    /// Look-ahead of the curvature feed-forward: the motion turns ahead of the tangent by
    /// ω·lead_time \[s\] (default 0.01, the force filter's delay and a cycle).
    pub lead_time: f64,
    /// Low-pass cut-off on the normal's turn rate \[Hz\] (default 10).
    pub turn_filter_hz: f64,
}

impl Default for Method3Params {
    fn default() -> Self {
        Method3Params {
            floor_speed: 0.06,
            impact_speed: 0.12,
            lateral_accel: 3.0,
            band: 0.3,
            weak_fraction: 0.6,
            lost_fraction: 0.3,
            tangential_fraction: 0.3,
            hold: 0.02,
            accel: 3.0,
            lead_time: 0.01,
            turn_filter_hz: 10.0,
        }
    }
}

impl Method3Params {
    /// Checks the ranges.
    ///
    /// # Errors
    /// [`Error::ConfigInvalid`] naming the setting, `control.m3.<field>`.
    pub fn validate(&self, rate_hz: f64) -> Result<()> {
        let positive = [
            ("floor_speed", self.floor_speed),
            ("impact_speed", self.impact_speed),
            ("lateral_accel", self.lateral_accel),
            ("band", self.band),
            ("tangential_fraction", self.tangential_fraction),
            ("accel", self.accel),
            ("turn_filter_hz", self.turn_filter_hz),
        ];
        for (f, v) in positive {
            if !(v.is_finite() && v > 0.0) {
                return Err(Error::config(format!("control.m3.{f}"), format!("must be positive, got {v}")));
            }
        }
        for (f, v) in [("hold", self.hold), ("lead_time", self.lead_time)] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(Error::config(
                    format!("control.m3.{f}"),
                    format!("must not be negative, got {v}"),
                ));
            }
        }
        if self.floor_speed > self.impact_speed {
            return Err(Error::config(
                "control.m3.floor_speed",
                format!("must not exceed impact_speed {}, got {}", self.impact_speed, self.floor_speed),
            ));
        }
        if !(self.lost_fraction > 0.0 && self.lost_fraction < 1.0) {
            return Err(Error::config("control.m3.lost_fraction", "must be in (0, 1)"));
        }
        if !(self.weak_fraction >= self.lost_fraction && self.weak_fraction < 1.0) {
            return Err(Error::config("control.m3.weak_fraction", "must be in [lost_fraction, 1)"));
        }
        if self.turn_filter_hz >= rate_hz / 2.0 {
            return Err(Error::config("control.m3.turn_filter_hz", "must be below half the control rate"));
        }
        Ok(())
    }
}

/// Settings shared by the controllers.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct ControlParams {
    /// Which method (default m1).
    pub method: Method,
    /// Desired normal force F_des \[N\] (default 10, the paper's).
    pub force: f64,
    /// Control rate \[Hz\] (default 250, the paper's).
    pub rate_hz: f64,
    /// How the set-point advances (default: constant 0.02 m/s with a smooth start).
    pub profile: MotionProfile,
    /// Impedance stiffness along the direction of motion \[N/m\] (default 2000).
    pub stiffness: f64,
    /// Impedance damping along the direction of motion \[N·s/m\] (default 100).
    pub damping: f64,
    /// Impedance damping along the pressing direction \[N·s/m\] (default 0, as eq. (16)).
    pub normal_damping: f64,
    /// Largest lead of the set-point over the measured position along the motion \[m\]
    /// (default 0.01): caps the force a blocked tool builds, k·max_lag.
    pub max_lag: f64,
    /// Force PID gains.
    pub gains: ForceGains,
    /// Low-pass cut-off on the measured wrench \[Hz\] (default 25; 0 = off).
    pub filter_hz: f64,
    /// |F| above which contact is on \[N\] (default 2).
    pub contact_on: f64,
    /// |F| below which contact is off again \[N\] (default 1).
    pub contact_off: f64,
    /// Method 1 settings.
    pub m1: Method1Params,
    /// Method 2 settings.
    pub m2: Method2Params,
    /// Method 3 settings.
    pub m3: Method3Params,
    /// Safety limits.
    pub safety: SafetyLimits,
}

impl Default for ControlParams {
    fn default() -> Self {
        ControlParams {
            method: Method::M1,
            force: 10.0,
            rate_hz: 250.0,
            profile: MotionProfile::default(),
            stiffness: 2000.0,
            damping: 100.0,
            normal_damping: 0.0,
            max_lag: 0.01,
            gains: ForceGains::default(),
            filter_hz: 25.0,
            contact_on: 2.0,
            contact_off: 1.0,
            m1: Method1Params::default(),
            m2: Method2Params::default(),
            m3: Method3Params::default(),
            safety: SafetyLimits::default(),
        }
    }
}

impl ControlParams {
    /// The control period \[s\].
    pub fn dt(&self) -> f64 {
        1.0 / self.rate_hz
    }

    /// The desired force at time `t` \[N\]: it rises along a raised cosine from 0 to
    /// [`ControlParams::force`] over the first 60% of the profile's settle time (the tool starts
    /// resting on the surface; a step would overshoot), then holds.
    pub fn desired_force(&self, t: f64) -> f64 {
        let rise = 0.6 * self.profile.settle();
        if t >= rise {
            self.force
        } else {
            self.force * 0.5 * (1.0 - (std::f64::consts::PI * t / rise).cos())
        }
    }

    /// Checks the ranges.
    ///
    /// # Errors
    /// [`Error::ConfigInvalid`] naming the setting.
    pub fn validate(&self) -> Result<()> {
        let pos = |f: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(Error::config(f, format!("must be positive, got {v}")))
            }
        };
        let nonneg = |f: &str, v: f64| {
            if v.is_finite() && v >= 0.0 {
                Ok(())
            } else {
                Err(Error::config(f, format!("must not be negative, got {v}")))
            }
        };
        pos("control.force", self.force)?;
        pos("control.rate_hz", self.rate_hz)?;
        pos("control.stiffness", self.stiffness)?;
        nonneg("control.damping", self.damping)?;
        nonneg("control.normal_damping", self.normal_damping)?;
        pos("control.max_lag", self.max_lag)?;
        nonneg("control.filter_hz", self.filter_hz)?;
        if self.filter_hz >= self.rate_hz / 2.0 {
            return Err(Error::config("control.filter_hz", "must be below half the control rate"));
        }
        if !(self.contact_off < self.contact_on && self.contact_off >= 0.0) {
            return Err(Error::config("control.contact_off", "must be in [0, contact_on)"));
        }
        if !(0.0..1.0).contains(&self.m1.dead_band) {
            return Err(Error::config("control.m1.dead_band", "must be in [0, 1)"));
        }
        pos("control.m2.k_theta", self.m2.k_theta)?;
        pos("control.m2.max_theta", self.m2.max_theta)?;
        pos("control.m2.reference_speed", self.m2.reference_speed)?;
        if !(self.m2.lost_fraction > 0.0 && self.m2.lost_fraction < 1.0) {
            return Err(Error::config("control.m2.lost_fraction", "must be in (0, 1)"));
        }
        self.m3.validate(self.rate_hz)?;
        self.profile.validate()?;
        self.gains.validate()?;
        self.safety.validate(self.force)?;
        Ok(())
    }
}

/// Contact on/off from |F| with hysteresis.
#[derive(Clone, Copy, Debug)]
pub struct Hysteresis {
    on: f64,
    off: f64,
    state: bool,
    ever: bool,
}

impl Hysteresis {
    /// Switches on above `on` and off below `off` (`off < on`).
    pub fn new(on: f64, off: f64) -> Self {
        Hysteresis { on, off, state: false, ever: false }
    }

    /// Feeds one value; returns the state.
    pub fn update(&mut self, x: f64) -> bool {
        if self.state && x < self.off {
            self.state = false;
        } else if !self.state && x > self.on {
            self.state = true;
            self.ever = true;
        }
        self.state
    }

    /// Whether it was ever on.
    pub fn was_ever_on(&self) -> bool {
        self.ever
    }
}

/// The set-point for a motion along unit `dir`: the measured position plus the previous lead
/// along `dir` advanced by `dp`, capped at ±`max_lag`. Across `dir` the set-point sits on the
/// measured position (zero stiffness there anyway), so nothing winds up along the pressing axis.
pub(crate) fn advance_setpoint(prev: Point, measured: Point, dir: Vector, dp: f64, max_lag: f64) -> Point {
    let lead = ((prev - measured).dot(&dir) + dp).clamp(-max_lag, max_lag);
    measured + dir * lead
}

/// Makes the controller `params.method` asks for, in `plane`, for `tool`, with the sensor
/// starting at `start`; wrapped in the safety wrapper.
///
/// # Errors
/// [`Error::ConfigInvalid`] when a setting is out of range.
pub fn build(
    params: &ControlParams,
    tool: &Tool,
    plane: Plane,
    start: &Isometry3,
) -> Result<Safety<Box<dyn Controller>>> {
    params.validate()?;
    let at = plane.point(&start.translation.vector.into());
    let inner: Box<dyn Controller> = match params.method {
        Method::M1 => {
            Box::new(planar::InPlane::new(method1::Method1::new(params, tool, at), plane, start, params))
        }
        Method::M2 => {
            Box::new(planar::InPlane::new(method2::Method2::new(params, tool, at), plane, start, params))
        }
        Method::M3 => {
            Box::new(planar::InPlane::new(method3::Method3::new(params, tool, at), plane, start, params))
        }
    };
    Ok(Safety::new(inner, params.safety, params.dt()))
}
