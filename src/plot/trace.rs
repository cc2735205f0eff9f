//! A force trace of bounded size for plots, however long the run: the time axis is cut into
//! bins, each keeping its lowest and highest force (so peaks survive); when there are too many
//! bins, neighbours merge and the bins double in width.

use super::ForceTrace;
use crate::map::{Mapper, Source};
use crate::robot::{Plane, Sample};

#[derive(Clone, Copy, Debug)]
struct Bin {
    lo: (f64, f64),
    hi: (f64, f64),
}

/// Builds a [`ForceTrace`] from a stream of (time, force), keeping at most `2 × max_bins` points.
#[derive(Clone, Debug)]
pub struct TraceBuilder {
    width: f64,
    max_bins: usize,
    start: Option<f64>,
    bins: Vec<Bin>,
}

impl TraceBuilder {
    /// Starts with bins `width` seconds wide, at most `max_bins` of them.
    pub fn new(width: f64, max_bins: usize) -> Self {
        TraceBuilder { width, max_bins: max_bins.max(2), start: None, bins: Vec::new() }
    }

    /// Adds a sample: time \[s\], force \[N\]. Times must not go backwards.
    pub fn push(&mut self, t: f64, f: f64) {
        if !(t.is_finite() && f.is_finite()) {
            return;
        }
        let t0 = *self.start.get_or_insert(t);
        let bin = |w: f64| ((t - t0) / w).floor().max(0.0) as usize;
        let mut k = bin(self.width);
        while k >= self.max_bins {
            self.halve();
            k = bin(self.width);
        }
        match self.bins.get_mut(k) {
            Some(b) => {
                if f < b.lo.1 {
                    b.lo = (t, f);
                }
                if f > b.hi.1 {
                    b.hi = (t, f);
                }
            }
            None => {
                // Empty bins in a gap are left out: fill with the sample itself.
                while self.bins.len() < k {
                    self.bins.push(Bin { lo: (f64::NAN, f64::INFINITY), hi: (f64::NAN, f64::NEG_INFINITY) });
                }
                self.bins.push(Bin { lo: (t, f), hi: (t, f) });
            }
        }
    }

    fn halve(&mut self) {
        let merged = self
            .bins
            .chunks(2)
            .map(|c| {
                let mut b = c[0];
                if let Some(o) = c.get(1) {
                    if o.lo.1 < b.lo.1 {
                        b.lo = o.lo;
                    }
                    if o.hi.1 > b.hi.1 {
                        b.hi = o.hi;
                    }
                }
                b
            })
            .collect();
        self.bins = merged;
        self.width *= 2.0;
    }

    /// The trace: each bin's low and high, in time order.
    pub fn finish(&self) -> ForceTrace {
        let mut t = Vec::with_capacity(2 * self.bins.len());
        let mut force = Vec::with_capacity(2 * self.bins.len());
        for b in &self.bins {
            if b.lo.0.is_nan() {
                continue;
            }
            let (first, second) = if b.lo.0 <= b.hi.0 { (b.lo, b.hi) } else { (b.hi, b.lo) };
            t.push(first.0);
            force.push(first.1);
            if second.0 != first.0 {
                t.push(second.0);
                force.push(second.1);
            }
        }
        ForceTrace { t, force }
    }
}

/// The force profile of a sample stream, as a [`Mapper`]: the magnitude of the measured force
/// in a plane (world axes) over time, binned by a [`TraceBuilder`] of 4 ms bins, at most 4096.
#[derive(Clone, Debug)]
pub struct ForceTracer {
    plane: Plane,
    trace: TraceBuilder,
}

impl ForceTracer {
    /// A tracer of the force seen in `plane`.
    pub fn new(plane: Plane) -> Self {
        ForceTracer { plane, trace: TraceBuilder::new(0.004, 4096) }
    }
}

impl Mapper for ForceTracer {
    type Map = ForceTrace;

    fn push(&mut self, s: &Sample) {
        let f = self.plane.vector(&s.wrench_world().force);
        self.trace.push(s.t(), f.norm());
    }

    fn finish(self, _source: Source) -> ForceTrace {
        self.trace.finish()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keeps_peaks_and_stays_bounded() {
        let mut b = TraceBuilder::new(0.01, 100);
        for k in 0..100_000 {
            let t = k as f64 * 0.004;
            let f = if k == 50_000 { 42.0 } else { 10.0 + (t * 0.5).sin() };
            b.push(t, f);
        }
        let tr = b.finish();
        assert!(tr.t.len() <= 200, "{} points", tr.t.len());
        assert!(tr.force.contains(&42.0), "the peak was lost");
        assert!(tr.t.windows(2).all(|w| w[0] <= w[1]), "not in time order");
    }

    #[test]
    fn a_short_trace_is_kept_whole() {
        let mut b = TraceBuilder::new(0.01, 1000);
        for k in 0..10 {
            b.push(k as f64 * 0.02, k as f64);
        }
        assert_eq!(b.finish().force, (0..10).map(|k| k as f64).collect::<Vec<_>>());
    }
}
