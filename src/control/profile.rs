//! How far the set-point advances along the direction of motion each control cycle.
//!
//! The default is a constant speed reached smoothly: the tool first presses onto the surface
//! (`settle`), then the speed rises along a raised cosine (`ramp`). The paper's eq. (2),
//! Δp = A (sin ωt − sin(ωt − φ)), is the other choice.

use crate::error::{Error, Result};
use serde::{Deserialize, Serialize};

/// Which kind of profile, as the command line names it: [`MotionProfile::Constant`] or
/// [`MotionProfile::Sinusoid`]. (Its variants' docs are the command line's help: plain text.)
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum ProfileKind {
    /// Constant speed with a smooth start.
    Constant,
    /// The paper's eq. (2) sinusoid.
    Sine,
}

/// A motion profile: the step Δp \[m\] of each control cycle as a function of time.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum MotionProfile {
    /// Constant speed after a settle time and a raised-cosine ramp.
    Constant {
        /// Speed along the surface \[m/s\] (default 0.02).
        speed: f64,
        /// Time spent pressing before moving \[s\] (default 0.5).
        settle: f64,
        /// Duration of the raised-cosine speed ramp \[s\] (default 1.0).
        ramp: f64,
    },
    /// The paper's eq. (2): Δp = A (sin ωt − sin(ωt − φ)), applied after the settle time.
    Sinusoid {
        /// Amplitude A \[m\].
        amplitude: f64,
        /// Angular frequency ω \[rad/s\].
        omega: f64,
        /// Phase φ \[rad\], which sets the step size.
        phase: f64,
        /// Time spent pressing before moving \[s\].
        settle: f64,
    },
}

impl Default for MotionProfile {
    fn default() -> Self {
        MotionProfile::Constant { speed: 0.02, settle: 0.5, ramp: 1.0 }
    }
}

impl MotionProfile {
    /// A constant-speed profile at `speed` \[m/s\] with the default settle and ramp.
    pub fn constant(speed: f64) -> Self {
        MotionProfile::Constant { speed, settle: 0.5, ramp: 1.0 }
    }

    /// Eq. (2) with a peak speed `speed` \[m/s\] at control period `dt` whose positive half-wave
    /// lasts `duration` \[s\]: ω = π / duration, φ = 0.05 rad, A = speed·dt / (2 sin(φ/2)).
    pub fn sinusoid(speed: f64, dt: f64, duration: f64) -> Self {
        let phase: f64 = 0.05;
        MotionProfile::Sinusoid {
            amplitude: speed * dt / (2.0 * (phase / 2.0).sin()),
            omega: std::f64::consts::PI / duration,
            phase,
            settle: 0.5,
        }
    }

    /// The step Δp \[m\] for the cycle at time `t` \[s\] with period `dt` \[s\].
    pub fn step(&self, t: f64, dt: f64) -> f64 {
        match *self {
            MotionProfile::Constant { speed, settle, ramp } => {
                let s = t - settle;
                if s <= 0.0 {
                    0.0
                } else if s < ramp {
                    speed * dt * 0.5 * (1.0 - (std::f64::consts::PI * s / ramp).cos())
                } else {
                    speed * dt
                }
            }
            MotionProfile::Sinusoid { amplitude, omega, phase, settle } => {
                let s = t - settle;
                if s <= 0.0 {
                    0.0
                } else {
                    amplitude * ((omega * s).sin() - (omega * s - phase).sin()) // eq. (2)
                }
            }
        }
    }

    /// Time spent pressing before moving \[s\].
    pub fn settle(&self) -> f64 {
        match *self {
            MotionProfile::Constant { settle, .. } | MotionProfile::Sinusoid { settle, .. } => settle,
        }
    }

    /// The cruising speed \[m/s\]: the constant speed, or eq. (2)'s peak.
    pub fn speed(&self, dt: f64) -> f64 {
        match *self {
            MotionProfile::Constant { speed, .. } => speed,
            MotionProfile::Sinusoid { amplitude, phase, .. } => 2.0 * amplitude * (phase / 2.0).sin() / dt,
        }
    }

    /// Checks the ranges.
    ///
    /// # Errors
    /// [`Error::ConfigInvalid`] naming the setting.
    pub fn validate(&self) -> Result<()> {
        let ok = |f: &str, v: f64, allow_zero: bool| {
            if v.is_finite() && (v > 0.0 || (allow_zero && v == 0.0)) {
                Ok(())
            } else {
                Err(Error::config(format!("control.profile.{f}"), format!("must be positive, got {v}")))
            }
        };
        match *self {
            MotionProfile::Constant { speed, settle, ramp } => {
                ok("speed", speed, false)?;
                ok("settle", settle, true)?;
                ok("ramp", ramp, true)
            }
            MotionProfile::Sinusoid { amplitude, omega, phase, settle } => {
                ok("amplitude", amplitude, false)?;
                ok("omega", omega, false)?;
                ok("phase", phase, false)?;
                ok("settle", settle, true)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn constant_profile_settles_ramps_and_cruises() {
        let p = MotionProfile::constant(0.02);
        let dt = 0.004;
        assert_eq!(p.step(0.25, dt), 0.0);
        // Half-way up the ramp: half the speed.
        assert!((p.step(1.0, dt) - 0.5 * 0.02 * dt).abs() < 1e-15);
        assert!((p.step(5.0, dt) - 0.02 * dt).abs() < 1e-15);
    }

    #[test]
    fn sinusoid_peak_matches_speed() {
        let dt = 0.004;
        let p = MotionProfile::sinusoid(0.02, dt, 60.0);
        // At ωs = φ/2 the step is at its peak 2A sin(φ/2) = speed·dt.
        if let MotionProfile::Sinusoid { omega, phase, settle, .. } = p {
            let t = settle + phase / 2.0 / omega;
            assert!((p.step(t, dt) - 0.02 * dt).abs() < 1e-12);
            // And it turns negative after the half-wave: eq. (2) goes back.
            assert!(p.step(settle + 0.75 * 2.0 * std::f64::consts::PI / omega, dt) < 0.0);
        } else {
            unreachable!()
        }
        assert!((p.speed(dt) - 0.02).abs() < 1e-12);
    }
}
