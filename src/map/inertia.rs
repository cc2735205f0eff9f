//! The tool's inertia off the wrench, before the contact test: a sensor carrying a mass m below
//! it (centred on the roller axis) reads, besides the contact, −m·ä with ä the axis's
//! acceleration. At speed the roller leaves a top edge for a few tens of milliseconds and flies;
//! the sensor then reads the tool's inertia alone (1.7 N for 0.25 kg at 0.125 m/s), above the
//! contact threshold, and free space would be mapped. The acceleration comes from the pose
//! stream, by the three-point second difference over neighbours `SPAN` samples away (8 ms at
//! 250 Hz): the samples leave this stage that many samples late.

use crate::math::{moment_y, Point, Vector};
use crate::robot::PlanarSample;
use std::collections::VecDeque;

/// How many samples on each side the second difference reaches.
pub const SPAN: usize = 2;

/// The delay line that adds m·ä back to each sample's wrench.
#[derive(Clone, Debug)]
pub struct Inertia {
    mass: f64,
    max_gap_ns: u64,
    buf: VecDeque<PlanarSample>,
    /// Whether the window has been full since the last flush (its first `SPAN` are out).
    full: bool,
}

impl Inertia {
    /// A stage for a tool of `mass` kg; neighbours farther apart in time than `max_gap` s are not
    /// differenced.
    pub fn new(mass: f64, max_gap: f64) -> Self {
        Inertia {
            mass,
            max_gap_ns: (max_gap * 1e9) as u64,
            buf: VecDeque::with_capacity(2 * SPAN + 1),
            full: false,
        }
    }

    /// Takes a sample; hands on the one `SPAN` samples back, corrected.
    pub fn push(&mut self, s: &PlanarSample, out: &mut Vec<PlanarSample>) {
        if self.buf.back().is_some_and(|b| s.t_ns.saturating_sub(b.t_ns) > self.max_gap_ns) {
            // A gap: what is held is released with the neighbours it has.
            self.flush(out);
        }
        self.buf.push_back(*s);
        if self.buf.len() == 2 * SPAN + 1 {
            // The first full window also releases the ones before its middle.
            let from = if self.full { SPAN } else { 0 };
            for k in from..=SPAN {
                out.push(self.corrected(k));
            }
            self.buf.pop_front();
            self.full = true;
        }
    }

    /// Releases what is held (at the end, or before a gap).
    pub fn flush(&mut self, out: &mut Vec<PlanarSample>) {
        // The last SPAN (all of them when the window never filled).
        let from = if self.full { SPAN } else { 0 };
        for k in from..self.buf.len() {
            out.push(self.corrected(k));
        }
        self.buf.clear();
        self.full = false;
    }

    /// Sample `k` of the buffer with m·ä added, ä from the farthest neighbours it has on both
    /// sides (none: unchanged).
    fn corrected(&self, k: usize) -> PlanarSample {
        let mut s = self.buf[k];
        let reach = SPAN.min(k).min(self.buf.len() - 1 - k);
        if reach == 0 {
            return s;
        }
        let (a, b, c) = (&self.buf[k - reach], &self.buf[k], &self.buf[k + reach]);
        let acc = second_difference((a.t_ns, a.axis()), (b.t_ns, b.axis()), (c.t_ns, c.axis()));
        let f = acc * self.mass;
        s.wrench.force += f;
        // The inertial force acts at the axis: its moment about the sensor origin too.
        s.wrench.torque_y += moment_y(s.axis_offset, f);
        s
    }
}

/// The acceleration through three timed points (any spacing).
fn second_difference(a: (u64, Point), b: (u64, Point), c: (u64, Point)) -> Vector {
    let (ta, tb, tc) = (a.0 as f64 * 1e-9, b.0 as f64 * 1e-9, c.0 as f64 * 1e-9);
    if !(tc > tb && tb > ta) {
        return Vector::zeros();
    }
    let v1 = (b.1 - a.1) / (tb - ta);
    let v2 = (c.1 - b.1) / (tc - tb);
    (v2 - v1) * (2.0 / (tc - ta))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::Wrench;

    fn sample(t_ns: u64, axis: Point, force: Vector) -> PlanarSample {
        PlanarSample {
            t_ns,
            position: axis - Vector::new(0.0, -0.1),
            axis_offset: Vector::new(0.0, -0.1),
            wrench: Wrench { force, torque_y: moment_y(Vector::new(0.0, -0.1), force) },
        }
    }

    /// A tool flying on a parabola, x = t, z = −½ g' t² (g' = 3 m/s²): the sensor reads −m ä =
    /// (0, +m g') and nothing else; the stage gives back zero force and zero torque (a second
    /// difference is exact on a parabola), however unevenly the samples come.
    #[test]
    fn free_flight_reads_nothing_once_the_inertia_is_off() {
        let (m, g) = (0.25, 3.0);
        let mut out = Vec::new();
        let mut st = Inertia::new(m, 0.1);
        let mut t = 0u64;
        for k in 0..40u64 {
            let s = t as f64 * 1e-9;
            st.push(&sample(t, Point::new(s, -0.5 * g * s * s), Vector::new(0.0, m * g)), &mut out);
            t += 4_000_000 + (k % 3) * 1_000_000;
        }
        st.flush(&mut out);
        assert_eq!(out.len(), 40);
        for q in &out[SPAN..out.len() - SPAN] {
            assert!(q.wrench.force.norm() < 1e-9, "{:?}", q.wrench);
            assert!(q.wrench.torque_y.abs() < 1e-9, "{:?}", q.wrench);
        }
        // In order, none lost.
        assert!(out.windows(2).all(|w| w[0].t_ns < w[1].t_ns));
    }

    /// At constant velocity a contact force passes unchanged; a gap releases what is held.
    #[test]
    fn constant_motion_and_gaps_leave_the_contact_alone() {
        let mut out = Vec::new();
        let mut st = Inertia::new(0.25, 0.1);
        let f = Vector::new(0.0, 10.0);
        for k in 0..12u64 {
            // Five samples, a gap, four (the window never fills), a gap, three.
            let t = match k {
                0..5 => k * 4_000_000,
                5..9 => 1_000_000_000 + k * 4_000_000,
                _ => 2_000_000_000 + k * 4_000_000,
            };
            st.push(&sample(t, Point::new(0.02 * t as f64 * 1e-9, 0.02), f), &mut out);
        }
        st.flush(&mut out);
        assert_eq!(out.len(), 12);
        assert!(out.windows(2).all(|w| w[0].t_ns < w[1].t_ns));
        for q in &out {
            assert!((q.wrench.force - f).norm() < 1e-9, "{:?}", q.wrench);
        }
    }
}
