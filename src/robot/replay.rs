//! A robot that replays recorded observations: the second implementation of [`Robot`], and not
//! a simulator. Its commands move nothing; it keeps them, so that what a controller answers to
//! a recording can be compared with what was commanded when it was made (`examples/replay.rs`
//! does that with a haptimap log, whose observations [`crate::ingest::replay`] reads).

use super::{Command, Observation, Robot};
use crate::error::Result;

/// Plays observations back one per control cycle and records the commands it receives.
pub struct ReplayRobot<I> {
    observations: I,
    period_ns: u64,
    last_t_ns: Option<u64>,
    commands: Vec<(u64, Command)>,
}

impl<I: Iterator<Item = Observation>> ReplayRobot<I> {
    /// A replay of `observations`, recorded every `period_ns` nanoseconds.
    pub fn new(observations: impl IntoIterator<IntoIter = I>, period_ns: u64) -> Self {
        ReplayRobot {
            observations: observations.into_iter(),
            period_ns,
            last_t_ns: None,
            commands: Vec::new(),
        }
    }

    /// The commands received, each with the time of the observation it answered \[ns\].
    pub fn commands(&self) -> &[(u64, Command)] {
        &self.commands
    }
}

impl<I: Iterator<Item = Observation>> Robot for ReplayRobot<I> {
    fn period_ns(&self) -> u64 {
        self.period_ns
    }

    fn observe(&mut self) -> Result<Option<Observation>> {
        let next = self.observations.next();
        self.last_t_ns = next.map(|o| o.t_ns);
        Ok(next)
    }

    fn command(&mut self, cmd: &Command) -> Result<()> {
        self.commands.push((self.last_t_ns.unwrap_or(0), *cmd));
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::{Isometry3, Vector3, Wrench6};

    #[test]
    fn plays_back_in_order_and_keeps_what_it_was_told() {
        let obs = (0..3u64).map(|k| Observation {
            t_ns: k * 4_000_000,
            pose: Isometry3::translation(0.01 * k as f64, 0.0, 0.12),
            wrench: Wrench6::new(Vector3::new(0.0, 0.0, k as f64), Vector3::zeros()),
            wrench_age: 0,
        });
        let mut r = ReplayRobot::new(obs, 4_000_000);
        let mut seen = Vec::new();
        while let Some(o) = r.observe().unwrap() {
            seen.push(o.t_ns);
            r.command(&Command::hold(o.pose, 100.0 * o.wrench.force.z, 1.0)).unwrap();
        }
        assert_eq!(seen, [0, 4_000_000, 8_000_000]);
        let got: Vec<(u64, f64)> = r.commands().iter().map(|(t, c)| (*t, c.impedance.stiffness.x)).collect();
        assert_eq!(got, [(0, 0.0), (4_000_000, 100.0), (8_000_000, 200.0)]);
        assert!(r.truth().is_none(), "a replay knows no ground truth");
    }
}
