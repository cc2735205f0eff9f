//! Zero-lag smoothing of the wrench: a symmetric Hann-window FIR whose output is paired with the
//! pose at the window's centre. It delays the stream by half a window, which a map can afford,
//! and does not shift the normal's direction against the position the way a causal low-pass
//! does. A gap in time (a dropout, a pause in the log) restarts it.

use crate::math::Wrench;
use crate::robot::PlanarSample;
use std::collections::VecDeque;

/// Smooths the wrench of a sample stream with a symmetric FIR.
#[derive(Clone, Debug)]
pub struct Smoother {
    weights: Vec<f64>,
    window: VecDeque<PlanarSample>,
    max_gap_ns: u64,
    primed: bool,
}

impl Smoother {
    /// A Hann window of `taps` samples (odd; 1 passes through); a gap longer than `max_gap`
    /// seconds restarts the window.
    pub fn new(taps: usize, max_gap: f64) -> Self {
        let taps = taps.max(1) | 1;
        let mut weights: Vec<f64> = (0..taps)
            .map(|k| {
                let x = std::f64::consts::PI * (k + 1) as f64 / (taps + 1) as f64;
                x.sin().powi(2)
            })
            .collect();
        let sum: f64 = weights.iter().sum();
        weights.iter_mut().for_each(|w| *w /= sum);
        Smoother {
            weights,
            window: VecDeque::with_capacity(taps),
            max_gap_ns: (max_gap * 1e9) as u64,
            primed: false,
        }
    }

    /// Half the window: how many samples the output lags the input.
    pub fn delay(&self) -> usize {
        self.weights.len() / 2
    }

    /// Feeds a sample; appends to `out`, in order, what it releases: the smoothed sample at the
    /// window's centre once the window is full (the first half-window of a stream unsmoothed,
    /// and what a restart flushes).
    pub fn push(&mut self, s: &PlanarSample, out: &mut Vec<PlanarSample>) {
        if let Some(last) = self.window.back() {
            if s.t_ns.saturating_sub(last.t_ns) > self.max_gap_ns {
                self.flush(out);
            }
        }
        self.window.push_back(*s);
        if self.window.len() < self.weights.len() {
            return;
        }
        if !self.primed {
            // The samples before the first centre have no full window around them.
            out.extend(self.window.iter().take(self.delay()).copied());
            self.primed = true;
        }
        let mut w = Wrench::default();
        for (k, q) in self.window.iter().enumerate() {
            w += q.wrench * self.weights[k];
        }
        let mut centre = self.window[self.delay()];
        centre.wrench = w;
        out.push(centre);
        self.window.pop_front();
    }

    /// Emits what is left in the window (unsmoothed: the window is incomplete) and empties it.
    pub fn flush(&mut self, out: &mut Vec<PlanarSample>) {
        // Once the window has filled, the samples up to the last centre were already emitted.
        let skip = if self.primed { self.delay() } else { 0 };
        out.extend(self.window.drain(..).skip(skip));
        self.primed = false;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::{pt, vec2};

    fn sample(k: u64, fx: f64) -> PlanarSample {
        PlanarSample {
            t_ns: k * 4_000_000,
            position: pt(k as f64, 0.0),
            axis_offset: vec2(0.0, -0.1),
            wrench: Wrench::new(fx, 0.0, 0.0),
        }
    }

    #[test]
    fn passes_a_ramp_without_lag_and_keeps_every_sample() {
        let mut s = Smoother::new(9, 0.1);
        let mut out = Vec::new();
        for k in 0..100 {
            s.push(&sample(k, k as f64), &mut out);
        }
        s.flush(&mut out);
        // A linear signal through a symmetric filter comes out unchanged at the centre sample.
        for o in &out {
            assert!((o.wrench.force.x - o.position.x).abs() < 1e-9, "{o:?}");
        }
        let xs: Vec<f64> = out.iter().map(|o| o.position.x).collect();
        assert_eq!(xs, (0..100).map(|k| k as f64).collect::<Vec<_>>(), "every sample once, in order");
    }

    #[test]
    fn a_gap_restarts_the_window() {
        let mut s = Smoother::new(5, 0.05);
        let mut out = Vec::new();
        for k in (0..10).chain(100..103).chain(200..210) {
            s.push(&sample(k, 1.0), &mut out);
        }
        s.flush(&mut out);
        let ks: Vec<u64> = out.iter().map(|o| o.t_ns / 4_000_000).collect();
        let want: Vec<u64> = (0..10).chain(100..103).chain(200..210).collect();
        assert_eq!(ks, want);
    }
}
