//! The safety wrapper around any controller: it clamps the commanded force, limits how fast the
//! set-point may move, and stops the run with a recorded [`Fault`] when the measured force passes
//! the abort level, the sensor goes stale or a number is not finite. Once faulted it commands a
//! compliant hold at the measured position with no force, every cycle after.

use super::{Command, Controller, ControllerState, Fault, Mode, Observation};
use crate::error::{Error, Result};
use crate::math::Isometry3;
use crate::robot::finite_pose;
use serde::{Deserialize, Serialize};

/// Limits the safety wrapper enforces.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct SafetyLimits {
    /// Largest commanded force magnitude |F_FRI| \[N\] (default 30, 3x the desired force).
    pub max_command_force: f64,
    /// Measured force magnitude that aborts the run \[N\] (default 50).
    pub abort_force: f64,
    /// Cycles without a fresh wrench that abort the run (default 25, 0.1 s at 250 Hz).
    pub stale_cycles: u32,
    /// Largest set-point speed \[m/s\] (default 0.25).
    pub max_setpoint_speed: f64,
}

impl Default for SafetyLimits {
    fn default() -> Self {
        SafetyLimits {
            max_command_force: 30.0,
            abort_force: 50.0,
            stale_cycles: 25,
            max_setpoint_speed: 0.25,
        }
    }
}

impl SafetyLimits {
    /// Limits scaled to a desired force `force` \[N\]: 3x for the command, 5x for the abort.
    pub fn for_force(force: f64) -> Self {
        SafetyLimits { max_command_force: 3.0 * force, abort_force: 5.0 * force, ..Default::default() }
    }

    /// Checks the limits against the desired force `force` \[N\].
    ///
    /// # Errors
    /// [`Error::ConfigInvalid`] naming the limit.
    pub fn validate(&self, force: f64) -> Result<()> {
        if !(self.max_command_force.is_finite() && self.max_command_force > force) {
            return Err(Error::config(
                "control.safety.max_command_force",
                format!("must exceed the desired force {force} N, got {}", self.max_command_force),
            ));
        }
        if !(self.abort_force.is_finite() && self.abort_force > force) {
            return Err(Error::config(
                "control.safety.abort_force",
                format!("must exceed the desired force {force} N, got {}", self.abort_force),
            ));
        }
        if self.stale_cycles == 0 {
            return Err(Error::config("control.safety.stale_cycles", "must be at least 1"));
        }
        if !(self.max_setpoint_speed.is_finite() && self.max_setpoint_speed > 0.0) {
            return Err(Error::config("control.safety.max_setpoint_speed", "must be positive"));
        }
        Ok(())
    }
}

/// A controller inside the safety limits.
pub struct Safety<C> {
    inner: C,
    limits: SafetyLimits,
    dt: f64,
    last_setpoint: Option<Isometry3>,
    fault: Option<Fault>,
    state: Option<ControllerState>,
}

impl<C: Controller> Safety<C> {
    /// Wraps `inner`, running every `dt` seconds.
    pub fn new(inner: C, limits: SafetyLimits, dt: f64) -> Self {
        Safety { inner, limits, dt, last_setpoint: None, fault: None, state: None }
    }

    fn check(&self, obs: &Observation) -> Option<Fault> {
        let t = obs.t();
        if !obs.wrench.is_finite() {
            return Some(Fault::NonFinite { t, what: "wrench" });
        }
        if !finite_pose(&obs.pose) {
            return Some(Fault::NonFinite { t, what: "position" });
        }
        if obs.wrench_age >= self.limits.stale_cycles {
            return Some(Fault::StaleSensor { t, cycles: obs.wrench_age });
        }
        let force = obs.wrench.force.norm();
        if force > self.limits.abort_force {
            return Some(Fault::OverForce { t, force, limit: self.limits.abort_force });
        }
        None
    }

    fn safe_hold(&self, obs: &Observation) -> Command {
        let p = if finite_pose(&obs.pose) {
            obs.pose
        } else {
            self.last_setpoint.unwrap_or_else(Isometry3::identity)
        };
        Command::hold(p, 0.0, 200.0)
    }
}

impl<C: Controller> Controller for Safety<C> {
    fn step(&mut self, obs: &Observation) -> Command {
        if self.fault.is_none() {
            self.fault = self.check(obs);
        }
        if self.fault.is_some() {
            let mut s = self.inner.state();
            s.mode = Mode::Fault;
            self.state = Some(s);
            return self.safe_hold(obs);
        }
        let mut cmd = self.inner.step(obs);
        let n = cmd.wrench.force.norm();
        if n > self.limits.max_command_force {
            cmd.wrench.force *= self.limits.max_command_force / n;
        }
        if let Some(prev) = self.last_setpoint {
            let step = cmd.setpoint.translation.vector - prev.translation.vector;
            let max = self.limits.max_setpoint_speed * self.dt;
            if step.norm() > max {
                cmd.setpoint.translation.vector = prev.translation.vector + step * (max / step.norm());
            }
        }
        if !cmd.is_finite() {
            self.fault = Some(Fault::NonFinite { t: obs.t(), what: "command" });
            return self.safe_hold(obs);
        }
        self.last_setpoint = Some(cmd.setpoint);
        self.state = None;
        cmd
    }

    fn state(&self) -> ControllerState {
        self.state.unwrap_or_else(|| self.inner.state())
    }

    fn fault(&self) -> Option<Fault> {
        self.fault
    }
}

impl Controller for Box<dyn Controller> {
    fn step(&mut self, obs: &Observation) -> Command {
        (**self).step(obs)
    }
    fn state(&self) -> ControllerState {
        (**self).state()
    }
    fn fault(&self) -> Option<Fault> {
        (**self).fault()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::{method2::Method2, planar::InPlane, ControlParams, Method};
    use crate::math::{pt, Vector3, Wrench6};
    use crate::robot::{Plane, Tool};

    fn obs(t: f64, fz: f64, age: u32) -> Observation {
        Observation {
            t_ns: (t * 1e9).round() as u64,
            pose: Isometry3::translation(0.0, 0.0, 0.12),
            wrench: Wrench6::new(Vector3::new(0.0, 0.0, fz), Vector3::zeros()),
            wrench_age: age,
        }
    }

    fn wrapped() -> Safety<InPlane<Method2>> {
        let p = ControlParams::default();
        let start = Isometry3::translation(0.0, 0.0, 0.12);
        let m2 = InPlane::new(Method2::new(&p, &Tool::default(), pt(0.0, 0.12)), Plane::Xz, &start, &p);
        Safety::new(m2, p.safety, p.dt())
    }

    /// A controller that asks for a fixed force and a set-point that runs away.
    struct Greedy {
        force: f64,
        k: u32,
    }

    impl Controller for Greedy {
        fn step(&mut self, obs: &Observation) -> Command {
            self.k += 1;
            let mut c = Command::hold(obs.pose, 2000.0, 100.0);
            c.wrench.force = Vector3::new(0.6, 0.0, -0.8) * self.force;
            c.setpoint.translation.vector.x += 0.01 * f64::from(self.k); // 2.5 m/s at 250 Hz
            c
        }
        fn state(&self) -> ControllerState {
            ControllerState {
                method: Method::M1,
                alpha: 1.0,
                beta: 0.0,
                psi: 0.0,
                mode: Mode::Follow,
                normal_force: 0.0,
                in_contact: false,
            }
        }
    }

    #[test]
    fn aborts_on_over_force_and_stays_stopped() {
        let mut c = wrapped();
        c.step(&obs(0.0, 10.0, 0));
        assert!(c.fault().is_none());
        let cmd = c.step(&obs(0.004, 60.0, 0));
        match c.fault() {
            Some(Fault::OverForce { force, limit, .. }) => {
                assert_eq!(force, 60.0);
                assert_eq!(limit, 50.0);
            }
            f => panic!("expected over-force, got {f:?}"),
        }
        assert_eq!(cmd.wrench.force.norm(), 0.0);
        assert_eq!(cmd.impedance.stiffness, Vector3::zeros(), "a compliant hold");
        assert_eq!(c.state().mode, Mode::Fault);
        // A later calm sample does not clear it.
        c.step(&obs(0.008, 10.0, 0));
        assert!(matches!(c.fault(), Some(Fault::OverForce { .. })));
    }

    #[test]
    fn aborts_on_a_stale_sensor() {
        let mut c = wrapped();
        for k in 0..=25u32 {
            c.step(&obs(k as f64 * 0.004, 10.0, k));
            if k < 25 {
                assert!(c.fault().is_none(), "fault too early at age {k}");
            }
        }
        assert!(matches!(c.fault(), Some(Fault::StaleSensor { cycles: 25, .. })), "{:?}", c.fault());
    }

    #[test]
    fn clamps_the_commanded_force() {
        // The inner controller asks for 100 N; the wrapper passes 30 N in the same direction.
        let limits = SafetyLimits::default();
        let mut c = Safety::new(Greedy { force: 100.0, k: 0 }, limits, 0.004);
        let cmd = c.step(&obs(0.0, 10.0, 0));
        assert!((cmd.wrench.force.norm() - 30.0).abs() < 1e-12, "{:?}", cmd.wrench.force);
        assert!((cmd.wrench.force.normalize() - Vector3::new(0.6, 0.0, -0.8)).norm() < 1e-12);
        // A force within the clamp passes untouched.
        let mut c = Safety::new(Greedy { force: 12.5, k: 0 }, limits, 0.004);
        assert_eq!(c.step(&obs(0.0, 10.0, 0)).wrench.force, Vector3::new(0.6, 0.0, -0.8) * 12.5);
    }

    #[test]
    fn limits_the_setpoint_speed() {
        let limits = SafetyLimits::default();
        let mut c = Safety::new(Greedy { force: 0.0, k: 0 }, limits, 0.004);
        let first = c.step(&obs(0.0, 10.0, 0)).setpoint.translation.x;
        let second = c.step(&obs(0.004, 10.0, 0)).setpoint.translation.x;
        // 0.25 m/s at 4 ms: 1 mm per cycle, though the controller asked for 2 cm.
        assert!((second - first - 0.001).abs() < 1e-12, "{first} → {second}");
    }

    #[test]
    fn non_finite_wrench_is_a_fault() {
        let mut c = wrapped();
        c.step(&obs(0.0, f64::NAN, 0));
        assert!(matches!(c.fault(), Some(Fault::NonFinite { what: "wrench", .. })));
    }
}
