//! The first press of a log and the no-contact stretch before it: where the wrench first leaves
//! its starting level (by more than max([`PRESS_MIN_N`], 8× its starting spread), for 10 ms),
//! and which samples before it the bias can be taken from.
//!
//! The no-contact stretch is the samples before the press's onset when they are steady (at
//! least 5, lasting 50 ms or more, their spread the noise's). When they are not — a tool held
//! still, then moved down onto the surface: the move's inertia is no contact, but not steady
//! either — it is the still stretch from the start, up to where the force first moves by more
//! than the noise allows ([`Base`]).

use super::PRESS_MIN_N;
use crate::math::Vector3;

/// A tare stretch lasts at least this \[ns\] (50 ms) ...
pub(super) const MIN_STILL_NS: i64 = 50_000_000;
/// ... and holds at least this many samples.
pub(super) const MIN_STILL_SAMPLES: usize = 5;

/// The first press found in the held pairs.
#[derive(Clone, Copy, Debug)]
pub(super) struct Press {
    /// Where the wrench starts to leave its level.
    pub onset: usize,
    /// The first sample off it.
    pub at: usize,
    /// The change of force that made it a press \[N\].
    pub threshold: f64,
    /// The force noise of the start (per axis) \[N\].
    pub sigma: f64,
}

impl Press {
    /// How far a sample may lie from the level and still be quiet \[N\].
    fn quiet(&self) -> f64 {
        (3.0 * self.sigma).max(0.25 * self.threshold)
    }
}

/// Where the search for the first press stands: it carries on from there as pairs come.
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct Scan {
    /// The next sample to look at.
    k: usize,
    /// The starting level's sum and count.
    sum: Vector3,
    n: usize,
    /// Samples in a row off the level.
    run: usize,
    /// Samples in a row that make a press.
    sustain: usize,
    /// The force noise per axis, and the band around the level \[N\].
    sigma: f64,
    band: f64,
}

impl Scan {
    /// Looks for the first press in the `len` forces `f` (stamped `stamp`), from where the last
    /// look stopped.
    pub fn find(
        &mut self,
        len: usize,
        f: &dyn Fn(usize) -> Vector3,
        stamp: &dyn Fn(usize) -> i64,
    ) -> Option<Press> {
        if self.band == 0.0 {
            // The noise from the first 100 samples' differences: the median |ΔF| of Gaussian noise
            // σ per axis is 2.18 σ.
            if len < 100 {
                return None;
            }
            let mut d: Vec<f64> = (1..100).map(|k| (f(k) - f(k - 1)).norm()).collect();
            d.sort_by(f64::total_cmp);
            self.sigma = d[d.len() / 2] / 2.18;
            self.band = PRESS_MIN_N.max(8.0 * self.sigma);
            let step = ((stamp(99) - stamp(0)) / 99).max(1);
            self.sustain = ((10_000_000 / step) as usize).clamp(3, 50);
        }
        while self.k < len {
            let fk = f(self.k);
            if self.n > 0 && (fk - self.sum / self.n as f64).norm() > self.band {
                self.run += 1;
                if self.run >= self.sustain {
                    let at = self.k + 1 - self.run;
                    let mean = self.sum / self.n as f64;
                    let mut p = Press { onset: at, at, threshold: self.band, sigma: self.sigma };
                    let quiet = p.quiet();
                    while p.onset > 0 && (f(p.onset - 1) - mean).norm() > quiet {
                        p.onset -= 1;
                    }
                    return Some(p);
                }
            } else {
                // Within the band (a short excursion is a spike, left out of the level).
                self.run = 0;
                self.sum += fk;
                self.n += 1;
            }
            self.k += 1;
        }
        None
    }

    /// Samples in a row that make a press (once the noise is known).
    pub fn sustain(&self) -> usize {
        self.sustain
    }
}

/// The first sample of the first run of `sustain` samples among `0..len` that lie farther
/// than `band` from the level of the samples before them (their mean; a shorter run is a spike,
/// left out of the level).
fn departure(f: &dyn Fn(usize) -> Vector3, len: usize, band: f64, sustain: usize) -> Option<usize> {
    let (mut sum, mut n, mut run) = (Vector3::zeros(), 0usize, 0usize);
    for k in 0..len {
        let fk = f(k);
        if n > 0 && (fk - sum / n as f64).norm() > band {
            run += 1;
            if run >= sustain {
                return Some(k + 1 - run);
            }
        } else {
            run = 0;
            sum += fk;
            n += 1;
        }
    }
    None
}

/// The no-contact stretch before a press: the samples `0..end` but the spikes in `skip`.
#[derive(Clone, Debug, PartialEq)]
pub(super) struct Base {
    /// Where it ends (exclusive).
    pub end: usize,
    /// Samples of it left out (ascending): spikes — a move's jolt, a glitch — shorter than a
    /// press.
    pub skip: Vec<usize>,
    /// The mean raw force over it \[N\].
    pub mean: Vector3,
    /// How long it lasts \[ns\].
    pub lasts_ns: i64,
    /// Its RMS spread \[N\], and the most the noise allows \[N\].
    pub spread: f64,
    pub allowed: f64,
    /// Whether the bias can be taken from it: steady, long enough.
    pub steady: bool,
}

/// The mean and the RMS spread of the raw forces at `keep` (at least one sample).
fn stats(raw: &dyn Fn(usize) -> Vector3, keep: &[usize]) -> (Vector3, f64) {
    let keep = if keep.is_empty() { &[0][..] } else { keep };
    let n = keep.len() as f64;
    let mean = keep.iter().map(|&k| raw(k)).sum::<Vector3>() / n;
    let spread = (keep.iter().map(|&k| (raw(k) - mean).norm_squared()).sum::<f64>() / n).sqrt();
    (mean, spread)
}

/// The no-contact stretch before the press `p` among `len` samples (raw forces `raw`, stamped
/// `stamp`): the samples before its onset when they are steady; else the still stretch from the
/// start, up to where the force first moves (by more than the quiet band, for as long as a press
/// must last: `sustain` samples), when that one is.
pub(super) fn base(
    raw: &dyn Fn(usize) -> Vector3,
    stamp: &dyn Fn(usize) -> i64,
    len: usize,
    p: &Press,
    sustain: usize,
) -> Base {
    let t0 = stamp(0);
    let lasts = |end: usize| stamp(end.min(len - 1)) - t0;
    let allowed = 3.0 * p.sigma + 0.05 * p.threshold;
    let judge = |end: usize, skip: Vec<usize>| {
        let keep: Vec<usize> = (0..end.max(1)).filter(|k| skip.binary_search(k).is_err()).collect();
        let (mean, spread) = stats(raw, &keep);
        let steady = keep.len() >= MIN_STILL_SAMPLES && lasts(end) >= MIN_STILL_NS && spread <= allowed;
        Base { end, skip, mean, lasts_ns: lasts(end), spread, allowed, steady }
    };
    let whole = judge(p.onset, Vec::new());
    if whole.steady || p.onset < MIN_STILL_SAMPLES {
        return whole;
    }
    // The still stretch: up to where the force first moves for as long as a press must last,
    // its spikes (shorter runs off its level) left out, as the press's scan leaves them out of
    // its level — at most a tenth of it.
    let still = departure(raw, p.onset, p.quiet(), sustain).unwrap_or(p.onset);
    let level = stats(raw, &(0..still.max(1)).collect::<Vec<_>>()).0;
    let skip: Vec<usize> = (0..still).filter(|&k| (raw(k) - level).norm() > p.quiet()).collect();
    if skip.len() > still / 10 {
        return judge(still, Vec::new());
    }
    judge(still, skip)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A force trace: still at 2 N, then from `move_at` a bump of `bump` N (a move's inertia)
    /// for 30 samples, then flat again until the press at `press_at` (+10 N).
    fn trace(move_at: usize, bump: f64, press_at: usize) -> Vec<Vector3> {
        (0..600)
            .map(|k| {
                let mut z = 2.0;
                if (move_at..move_at + 30).contains(&k) {
                    z += bump * ((k - move_at) as f64 / 30.0 * std::f64::consts::PI).sin();
                }
                if k >= press_at {
                    z += 10.0;
                }
                Vector3::new(0.0, 0.0, z)
            })
            .collect()
    }

    fn base_of(f: &[Vector3]) -> (Press, Base) {
        let raw = |k: usize| f[k];
        let stamp = |k: usize| k as i64 * 1_000_000;
        let mut s = Scan::default();
        let p = s.find(f.len(), &raw, &stamp).expect("a press");
        let b = base(&raw, &stamp, f.len(), &p, s.sustain());
        (p, b)
    }

    #[test]
    fn a_still_start_is_the_whole_stretch_before_the_press() {
        let f = trace(0, 0.0, 400);
        let (p, b) = base_of(&f);
        assert_eq!((p.at, p.onset), (400, 400));
        assert_eq!(
            (b.end, b.mean, b.lasts_ns, b.steady),
            (400, Vector3::new(0.0, 0.0, 2.0), 400_000_000, true)
        );
        assert!(b.skip.is_empty());
    }

    #[test]
    fn a_still_start_then_a_move_is_tared_from_the_still_part() {
        // Still for 300 ms, a 0.9 N bump of the move's inertia (under the press band, over the
        // quiet one), the press at 450 ms: the stretch before the onset is not steady, the
        // still one is.
        let f = trace(300, 0.9, 450);
        let (p, b) = base_of(&f);
        assert_eq!(p.at, 450);
        assert!(b.steady, "{b:?}");
        assert!((295..=310).contains(&b.end), "the still stretch ends where the move starts: {b:?}");
        // Its level: the still 2 N, and the move's first samples, under the quiet band.
        assert!((b.mean - Vector3::new(0.0, 0.0, 2.0)).norm() < 0.01, "{b:?}");
    }

    #[test]
    fn a_spike_in_the_still_stretch_is_left_out_of_it() {
        // Still, a one-sample jolt of 3.75 N at 300 ms (a move starting at a constant speed),
        // the press at 450 ms: the jolt alone makes the stretch unsteady; left out, it is not.
        let mut f = trace(0, 0.0, 450);
        f[300].z += 3.75;
        let (_, b) = base_of(&f);
        assert!(b.steady, "{b:?}");
        assert_eq!((b.end, b.skip.clone(), b.mean), (450, vec![300], Vector3::new(0.0, 0.0, 2.0)));
        // Jolts on more than a tenth of the stretch: not a still one.
        for k in (0..450).step_by(8) {
            f[k].z += 3.75;
        }
        assert!(!base_of(&f).1.steady);
    }

    #[test]
    fn a_start_that_moves_at_once_has_no_tare_stretch() {
        // The move starts after 20 ms: too short a still stretch to tare from.
        let f = trace(20, 0.9, 300);
        let (_, b) = base_of(&f);
        assert!(!b.steady, "{b:?}");
        assert!(b.lasts_ns < MIN_STILL_NS);
    }
}
