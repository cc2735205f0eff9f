//! What a controller reports of itself each cycle, and why a run was stopped for safety.
//!
//! These are the controller's half of a [`super::Record`]; they live here, below both the
//! controllers that make them and the logs that write them, so that a log writer needs nothing
//! of the controllers.

use serde::{Deserialize, Serialize};

/// The controllers: the paper's two methods, and ours.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum Method {
    /// Superposition of motion and force control (paper §III).
    #[value(alias = "M1", alias = "1")]
    M1,
    /// Rotation of the control frame (paper §IV).
    #[value(alias = "M2", alias = "2")]
    M2,
    /// Ours, not the paper's: the force-derived tangent with curvature feed-forward and speed
    /// adaptation (docs/design.md, Method 3).
    #[value(alias = "M3", alias = "3")]
    M3,
}

impl Method {
    /// `m1`, `m2` or `m3`.
    pub fn as_str(self) -> &'static str {
        match self {
            Method::M1 => "m1",
            Method::M2 => "m2",
            Method::M3 => "m3",
        }
    }

    /// The paper's two methods, in order (its Table I, `reproduce`); Method 3 is ours.
    pub const ALL: [Method; 2] = [Method::M1, Method::M2];

    /// Every controller: the paper's two and ours.
    pub const EVERY: [Method; 3] = [Method::M1, Method::M2, Method::M3];
}

/// What a controller is doing, for logs and plots.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Mode {
    /// Pressing onto the surface before moving.
    Settle,
    /// Following the surface.
    Follow,
    /// Method 2's global rotation model: wrapping an edge while contact is weak.
    Wrap,
    /// Stopped by the safety wrapper.
    Fault,
}

impl Mode {
    /// The mode's name in logs.
    pub fn as_str(self) -> &'static str {
        match self {
            Mode::Settle => "settle",
            Mode::Follow => "follow",
            Mode::Wrap => "wrap",
            Mode::Fault => "fault",
        }
    }
}

/// A controller's internal state after a cycle. Both methods report a motion direction
/// (α, β) = (cos ψ, sin ψ): Method 1's weights of eq. (4), Method 2's control-frame axis C_x.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ControllerState {
    /// Which method.
    pub method: Method,
    /// Weight of motion along x (Method 1's α; cos ψ for Method 2).
    pub alpha: f64,
    /// Weight of motion along z (Method 1's β; sin ψ for Method 2).
    pub beta: f64,
    /// Angle of the motion direction from +x toward +z \[rad\] (Method 2's control frame).
    pub psi: f64,
    /// What it is doing.
    pub mode: Mode,
    /// The normal force the force law regulates, as measured (filtered) \[N\].
    pub normal_force: f64,
    /// Whether the controller believes it is in contact (hysteresis on |F|).
    pub in_contact: bool,
}

impl ControllerState {
    /// The state of `method` before its first cycle: settling, not in contact, moving along +x.
    pub fn at_rest(method: Method) -> Self {
        ControllerState {
            method,
            alpha: 1.0,
            beta: 0.0,
            psi: 0.0,
            mode: Mode::Settle,
            normal_force: 0.0,
            in_contact: false,
        }
    }
}

/// Why the safety wrapper stopped a run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Fault {
    /// The measured force passed the abort level.
    OverForce {
        /// When \[s\].
        t: f64,
        /// Measured |F| \[N\].
        force: f64,
        /// The abort level \[N\].
        limit: f64,
    },
    /// No fresh wrench for too many cycles.
    StaleSensor {
        /// When \[s\].
        t: f64,
        /// Cycles without a fresh sample.
        cycles: u32,
    },
    /// A measured or commanded number was not finite.
    NonFinite {
        /// When \[s\].
        t: f64,
        /// What was not finite.
        what: &'static str,
    },
}

impl std::fmt::Display for Fault {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Fault::OverForce { t, force, limit } => {
                write!(f, "over-force: measured {force:.1} N > {limit:.1} N at t = {t:.3} s")
            }
            Fault::StaleSensor { t, cycles } => {
                write!(f, "stale sensor: no fresh wrench for {cycles} cycles at t = {t:.3} s")
            }
            Fault::NonFinite { t, what } => write!(f, "non-finite {what} at t = {t:.3} s"),
        }
    }
}
