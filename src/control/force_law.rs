//! The force law of eq. (3): feed-forward of the desired force plus a PID on the force error,
//! with the derivative on the measured force and an integral that cannot wind up.
//!
//! F_FRI = F_des + kf_p (f_des − f_msr) + kf_i ∫(f_des − f_msr) dt − kd d/dt f_msr     (eq. 3)
//!
//! The paper writes `+ kf_d d/dt f_msr`; a damping term has to oppose a rising force, so its
//! kf_d is negative. Here `kd ≥ 0` and the sign is in the law.

use crate::error::{Error, Result};
use serde::{Deserialize, Serialize};

/// Gains of the force PID.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct ForceGains {
    /// Proportional gain kf_p (dimensionless, default 0.5).
    pub kp: f64,
    /// Integral gain kf_i \[1/s\] (default 5).
    pub ki: f64,
    /// Derivative gain on the measured force \[s\] (default 0.002).
    pub kd: f64,
    /// Bound on the integral term \[N\] (default 8): the anti-windup clamp.
    pub integral_limit: f64,
}

impl Default for ForceGains {
    fn default() -> Self {
        ForceGains { kp: 0.5, ki: 5.0, kd: 0.002, integral_limit: 8.0 }
    }
}

impl ForceGains {
    /// Checks that every gain is finite and not negative.
    ///
    /// # Errors
    /// [`Error::ConfigInvalid`] naming the gain.
    pub fn validate(&self) -> Result<()> {
        for (f, v) in
            [("kp", self.kp), ("ki", self.ki), ("kd", self.kd), ("integral_limit", self.integral_limit)]
        {
            if !(v.is_finite() && v >= 0.0) {
                return Err(Error::config(
                    format!("control.gains.{f}"),
                    format!("must not be negative, got {v}"),
                ));
            }
        }
        Ok(())
    }
}

/// A scalar force PID (eq. 3) at a fixed period.
#[derive(Clone, Copy, Debug)]
pub struct ForcePid {
    gains: ForceGains,
    dt: f64,
    integral: f64,
    last_measured: Option<f64>,
    /// Largest output magnitude \[N\]; the integral stops growing while the output is pinned there.
    pub output_limit: f64,
}

impl ForcePid {
    /// A PID with `gains` running every `dt` seconds, output bounded by `output_limit` \[N\].
    pub fn new(gains: ForceGains, dt: f64, output_limit: f64) -> Self {
        ForcePid { gains, dt, integral: 0.0, last_measured: None, output_limit }
    }

    /// One cycle: the force to command \[N\] for a `desired` and a `measured` force \[N\].
    pub fn update(&mut self, desired: f64, measured: f64) -> f64 {
        let g = &self.gains;
        let e = desired - measured;
        let rate = match self.last_measured {
            Some(m) => (measured - m) / self.dt,
            None => 0.0,
        };
        self.last_measured = Some(measured);
        let unclamped_without_i = desired + g.kp * e - g.kd * rate;
        let candidate = (self.integral + g.ki * e * self.dt).clamp(-g.integral_limit, g.integral_limit);
        let out = unclamped_without_i + candidate;
        // Conditional integration: do not integrate further into a saturated output.
        let saturated = (out > self.output_limit && e > 0.0) || (out < -self.output_limit && e < 0.0);
        if !saturated {
            self.integral = candidate;
        }
        (unclamped_without_i + self.integral).clamp(-self.output_limit, self.output_limit)
    }

    /// The integral term \[N\].
    pub fn integral(&self) -> f64 {
        self.integral
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn feed_forward_at_zero_error() {
        let mut pid = ForcePid::new(ForceGains::default(), 0.004, 30.0);
        assert_eq!(pid.update(10.0, 10.0), 10.0);
    }

    #[test]
    fn proportional_and_integral_terms() {
        let g = ForceGains { kp: 0.5, ki: 5.0, kd: 0.0, integral_limit: 8.0 };
        let mut pid = ForcePid::new(g, 0.004, 100.0);
        // Error 2 N: 10 + 0.5·2 + 5·2·0.004 = 11.04 N.
        assert!((pid.update(10.0, 8.0) - 11.04).abs() < 1e-12);
        assert!((pid.integral() - 0.04).abs() < 1e-12);
    }

    #[test]
    fn integral_is_clamped() {
        let g = ForceGains { kp: 0.0, ki: 100.0, kd: 0.0, integral_limit: 8.0 };
        let mut pid = ForcePid::new(g, 0.004, 100.0);
        for _ in 0..1000 {
            pid.update(10.0, 0.0);
        }
        assert_eq!(pid.integral(), 8.0);
        assert_eq!(pid.update(10.0, 0.0), 18.0);
    }

    #[test]
    fn no_windup_while_saturated() {
        let g = ForceGains { kp: 0.5, ki: 5.0, kd: 0.0, integral_limit: 8.0 };
        let mut pid = ForcePid::new(g, 0.004, 12.0);
        for _ in 0..500 {
            // Error 10 N: output 10 + 5 = 15 > 12 → pinned; the integral must stay at 0.
            assert_eq!(pid.update(10.0, 0.0), 12.0);
        }
        assert_eq!(pid.integral(), 0.0);
    }

    #[test]
    fn derivative_opposes_a_rising_force() {
        let g = ForceGains { kp: 0.0, ki: 0.0, kd: 0.01, integral_limit: 8.0 };
        let mut pid = ForcePid::new(g, 0.004, 100.0);
        pid.update(10.0, 10.0);
        // Measured rises 1 N in 4 ms: 250 N/s · 0.01 s = 2.5 N less.
        assert!((pid.update(10.0, 11.0) - 7.5).abs() < 1e-12);
    }
}
