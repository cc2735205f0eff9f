//! Force figures of a run — from the ground truth in a simulation, from the measured force on a
//! robot that has none — and the metrics JSON of a run.

use crate::config::RunConfig;
use serde::{Deserialize, Serialize};

/// The `force` block of the metrics JSON. Figures are over the control cycles after the first
/// touch, which for a run that starts resting on the table is the end of the initial press: the
/// first time the contact force reaches the desired force. The error and the maximum are over
/// the cycles in contact.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct ForceMetrics {
    /// The desired normal force \[N\].
    pub desired_n: f64,
    /// RMS of |F| − F_des over the cycles in contact \[N\].
    pub rms_error_n: f64,
    /// Largest |F| in contact \[N\].
    pub max_n: f64,
    /// Fraction of cycles after the first touch with the roller in contact.
    pub contact_fraction: f64,
    /// Times contact was lost after the first touch.
    pub contact_losses: u32,
}

impl ForceMetrics {
    /// Whether every figure is finite (a metrics file never holds `null` for a number).
    pub fn is_finite(&self) -> bool {
        [self.desired_n, self.rms_error_n, self.max_n, self.contact_fraction].iter().all(|x| x.is_finite())
    }
}

/// Accumulates [`ForceMetrics`] cycle by cycle.
#[derive(Clone, Debug)]
pub struct ForceAccumulator {
    desired: f64,
    touch: f64,
    touched: bool,
    cycles: u64,
    in_contact: u64,
    sum_sq: f64,
    max: f64,
    losses: u32,
    prev: bool,
}

impl ForceAccumulator {
    /// For a desired force `desired` \[N\]; the first touch is when |F| first exceeds `touch` \[N\].
    pub fn new(desired: f64, touch: f64) -> Self {
        ForceAccumulator {
            desired,
            touch,
            touched: false,
            cycles: 0,
            in_contact: 0,
            sum_sq: 0.0,
            max: 0.0,
            losses: 0,
            prev: false,
        }
    }

    /// Takes one cycle: the contact force magnitude `f` \[N\] and whether the tool touched.
    pub fn add(&mut self, f: f64, touching: bool) {
        if !self.touched {
            if f < self.touch {
                return;
            }
            self.touched = true;
            self.prev = true;
        }
        let contact = touching && f > 0.0;
        self.cycles += 1;
        if contact {
            self.in_contact += 1;
            let e = f - self.desired;
            self.sum_sq += e * e;
            self.max = self.max.max(f);
        } else if self.prev {
            self.losses += 1;
        }
        self.prev = contact;
    }

    /// The figures so far.
    pub fn finish(&self) -> ForceMetrics {
        ForceMetrics {
            desired_n: self.desired,
            rms_error_n: if self.in_contact > 0 {
                (self.sum_sq / self.in_contact as f64).sqrt()
            } else {
                0.0
            },
            max_n: self.max,
            contact_fraction: if self.cycles > 0 { self.in_contact as f64 / self.cycles as f64 } else { 0.0 },
            contact_losses: self.losses,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn figures_from_a_known_force_trace() {
        let mut a = ForceAccumulator::new(10.0, 2.0);
        // Before the first touch: ignored.
        for f in [0.0, 1.0] {
            a.add(f, f > 0.0);
        }
        // 9, 11, lost, lost, 12, 10.
        for f in [9.0, 11.0, 0.0, 0.0, 12.0, 10.0] {
            a.add(f, f > 0.0);
        }
        let m = a.finish();
        assert_eq!(m.contact_losses, 1);
        assert!((m.contact_fraction - 4.0 / 6.0).abs() < 1e-12);
        assert_eq!(m.max_n, 12.0);
        // errors −1, 1, 2, 0 → rms √(6/4)
        assert!((m.rms_error_n - 1.5f64.sqrt()).abs() < 1e-12);
    }
}

/// The metrics JSON of a run (`--metrics-json`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunMetrics {
    /// Scene name.
    pub scene: String,
    /// `m1` or `m2`.
    pub method: String,
    /// Reached the goal.
    pub completed: bool,
    /// Why it stopped early, `null` when completed.
    pub abort_reason: Option<String>,
    /// Simulated time \[s\].
    pub sim_time_s: f64,
    /// Wall-clock time \[s\].
    pub wall_time_s: f64,
    /// Force figures.
    pub force: ForceMetrics,
    /// Map figures against the scene's ground truth (when a map was made).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub map: Option<crate::eval::MapMetrics>,
}

impl RunMetrics {
    /// Whether every figure is finite.
    pub fn is_finite(&self) -> bool {
        self.sim_time_s.is_finite()
            && self.wall_time_s.is_finite()
            && self.force.is_finite()
            && self.map.is_none_or(|m| m.is_finite())
    }

    /// The metrics of a run of `cfg` that ended with `outcome`.
    pub fn new(cfg: &RunConfig, outcome: &super::Outcome) -> Self {
        RunMetrics {
            scene: cfg.scene.name.clone(),
            method: cfg.control.method.as_str().into(),
            completed: outcome.completed,
            abort_reason: outcome.stop.abort_reason(),
            sim_time_s: outcome.sim_time,
            wall_time_s: outcome.wall_time,
            force: outcome.force,
            map: None,
        }
    }
}
