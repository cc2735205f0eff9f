//! Force figures of a run, cycle by cycle — from the ground truth in a simulation, from the
//! measured force on a robot that has none.

use super::ForceMetrics;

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
