//! Numbers for the paper's claims, from the ground truth of a run.
//!
//! Definitions (the claims section of `reproduce` states them too):
//! - a corner's window: the cycles with the roller axis within r + 10 mm of the true corner;
//! - a corner's peak: the largest true |F| in its window;
//! - settling time after a corner: from the corner's peak until |F| stays within 5% of the
//!   desired force for 0.2 s;
//! - flat-face steadiness: the standard deviation of the true |F| over the cycles in contact with
//!   the axis farther than r + 20 mm from every corner, once the motion is at speed.

use crate::explore::{Record, Sink};
use crate::math::Point;
use crate::scene::Corner;
use serde::{Deserialize, Serialize};

/// Distance beyond r within which the roller is "at" a corner \[m\].
pub const CORNER_WINDOW: f64 = 0.010;
/// Distance beyond r past which the roller is on a flat face \[m\].
pub const FLAT_CLEARANCE: f64 = 0.020;
/// Band around the desired force that counts as settled (fraction).
pub const SETTLE_BAND: f64 = 0.05;
/// How long the force must stay in the band \[s\].
pub const SETTLE_HOLD: f64 = 0.2;

/// One cycle's truth, as the probe keeps it.
#[derive(Clone, Copy, Debug)]
struct Tick {
    t: f64,
    force: f64,
    axis: Point,
    contact: bool,
}

/// Keeps the truth of each cycle of a run (a sink).
#[derive(Clone, Debug, Default)]
pub struct Probe {
    ticks: Vec<Tick>,
}

impl Sink for Probe {
    fn record(&mut self, rec: &Record) -> crate::Result<()> {
        // A run without a ground truth (not a simulation) leaves the probe empty.
        if let Some(tr) = &rec.truth {
            self.ticks.push(Tick {
                t: rec.sample.t(),
                force: tr.contact_force.norm(),
                axis: crate::sim::truth_point(tr),
                contact: tr.contacts > 0,
            });
        }
        Ok(())
    }
}

/// The force figures of a run around its corners and on its faces.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct CornerForces {
    /// Peak true |F| within each corner's window, in corner order \[N\].
    pub peaks_n: Vec<f64>,
    /// Largest true |F| anywhere after the first touch \[N\].
    pub max_n: f64,
    /// Largest true |F| away from the corners (farther than r + 10 mm) \[N\].
    pub max_off_corners_n: f64,
    /// Mean settling time after the corners \[s\] (`None` when the force never settles).
    pub settle_s: Option<f64>,
    /// Settling time after each corner \[s\].
    pub settle_each_s: Vec<Option<f64>>,
    /// Standard deviation of |F| on the flat faces \[N\].
    pub flat_std_n: f64,
    /// Mean |F| on the flat faces \[N\].
    pub flat_mean_n: f64,
}

impl Probe {
    /// The figures for the true `corners`, a roller of radius `r` \[m\], a desired force
    /// `desired` \[N\], the motion at speed from `moving_from` \[s\].
    pub fn corner_forces(&self, corners: &[Corner], r: f64, desired: f64, moving_from: f64) -> CornerForces {
        let dist = |p: Point| corners.iter().map(|c| (p - c.position).norm()).fold(f64::INFINITY, f64::min);
        let first = self.ticks.iter().position(|k| k.force >= desired).unwrap_or(self.ticks.len());
        let ticks = &self.ticks[first..];
        let mut out = CornerForces::default();
        for k in ticks {
            out.max_n = out.max_n.max(k.force);
            if dist(k.axis) > r + CORNER_WINDOW {
                out.max_off_corners_n = out.max_off_corners_n.max(k.force);
            }
        }
        for c in corners {
            let window: Vec<usize> = (0..ticks.len())
                .filter(|&i| (ticks[i].axis - c.position).norm() <= r + CORNER_WINDOW)
                .collect();
            let Some(&peak_i) = window.iter().max_by(|&&a, &&b| ticks[a].force.total_cmp(&ticks[b].force))
            else {
                out.peaks_n.push(0.0);
                out.settle_each_s.push(None);
                continue;
            };
            out.peaks_n.push(ticks[peak_i].force);
            out.settle_each_s.push(settle_time(ticks, peak_i, desired));
        }
        let known: Vec<f64> = out.settle_each_s.iter().flatten().copied().collect();
        out.settle_s = (!known.is_empty() && known.len() == out.settle_each_s.len())
            .then(|| known.iter().sum::<f64>() / known.len() as f64);
        let flat: Vec<f64> = ticks
            .iter()
            .filter(|k| k.contact && k.t >= moving_from && dist(k.axis) > r + FLAT_CLEARANCE)
            .map(|k| k.force)
            .collect();
        if !flat.is_empty() {
            let n = flat.len() as f64;
            out.flat_mean_n = flat.iter().sum::<f64>() / n;
            out.flat_std_n = (flat.iter().map(|f| (f - out.flat_mean_n).powi(2)).sum::<f64>() / n).sqrt();
        }
        out
    }
}

/// From tick `from`, the time until |F| stays within the band for [`SETTLE_HOLD`].
fn settle_time(ticks: &[Tick], from: usize, desired: f64) -> Option<f64> {
    let band = SETTLE_BAND * desired;
    let t0 = ticks[from].t;
    let mut start: Option<f64> = None;
    for k in &ticks[from..] {
        if (k.force - desired).abs() <= band {
            let s = *start.get_or_insert(k.t);
            if k.t - s >= SETTLE_HOLD {
                return Some(s - t0);
            }
        } else {
            start = None;
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::map::CornerKind;
    use crate::math::pt;

    fn probe(forces: &[(f64, f64)]) -> Probe {
        // (x of the axis, force) every 4 ms.
        Probe {
            ticks: forces
                .iter()
                .enumerate()
                .map(|(i, &(x, f))| Tick { t: i as f64 * 0.004, force: f, axis: pt(x, 0.02), contact: true })
                .collect(),
        }
    }

    #[test]
    fn peak_at_a_corner_and_settling_after_it() {
        // Flat at 10 N, a 15 N peak at x = 0.1 (the corner), then 11 N for 0.1 s, then 10 N.
        let mut f = Vec::new();
        for i in 0..500 {
            let x = i as f64 * 0.0004;
            let force = if i == 250 {
                15.0
            } else if (251..276).contains(&i) {
                11.0
            } else {
                10.0
            };
            f.push((x, force));
        }
        let c = [Corner { position: pt(0.1, 0.0), kind: CornerKind::Concave, turn: 1.0 }];
        let cf = probe(&f).corner_forces(&c, 0.02, 10.0, 0.0);
        assert_eq!(cf.peaks_n, vec![15.0]);
        assert_eq!(cf.max_n, 15.0);
        assert_eq!(cf.max_off_corners_n, 10.0);
        // The force is back in the band 26 ticks after the peak: 0.104 s.
        assert!((cf.settle_s.unwrap() - 0.104).abs() < 1e-9, "{:?}", cf.settle_s);
        assert!(cf.flat_std_n < 1e-12 && (cf.flat_mean_n - 10.0).abs() < 1e-12);
    }
}
