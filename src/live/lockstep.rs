//! A live run and the served simulator in one process, on one clock: the clock that the live
//! robot waits on steps the simulator as time passes, so that the run is exactly as it would
//! be in real time, only faster, and the same every time. The tests drive `live` this way; the
//! conformance suite runs the two as processes over DDS in real time.

use super::bus::Clock;
use super::sim_robot::SimRobot;
use crate::error::Result;
use std::sync::{Arc, Mutex};

/// The served simulator, stepped by time.
pub struct Lockstep {
    robot: Arc<Mutex<SimRobot>>,
    t: i64,
    next_step: i64,
    period: i64,
}

impl Lockstep {
    /// A clock at 0 that steps `robot` (which publishes its first state now).
    ///
    /// # Errors
    /// The robot's bus's.
    pub fn new(mut robot: SimRobot) -> Result<Self> {
        robot.publish_state(0)?;
        let period = robot.period_ns();
        Ok(Lockstep { robot: Arc::new(Mutex::new(robot)), t: 0, next_step: period, period })
    }

    /// The served robot (for its ground truth).
    pub fn robot(&self) -> Arc<Mutex<SimRobot>> {
        Arc::clone(&self.robot)
    }
}

impl Clock for Lockstep {
    fn now_ns(&self) -> i64 {
        self.t
    }

    fn sleep_until(&mut self, t_ns: i64) -> Result<()> {
        let mut robot = self.robot.lock().expect("the served robot's lock is never poisoned");
        while self.next_step <= t_ns {
            robot.step(self.next_step)?;
            self.next_step += self.period;
        }
        self.t = self.t.max(t_ns);
        Ok(())
    }
}
