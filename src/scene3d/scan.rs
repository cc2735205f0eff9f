//! Where a scan's sweeps run: the scene file's `scan` block ([`ScanSpec`]) or its defaults, and
//! the plan made of it ([`ScanPlan`]: the sweeps' y and the x range of each).
//!
//! Sweep k runs along +x at y = y_from + k·spacing for k = 0 … round((y_to − y_from)/spacing):
//! integer k, so the last sweep is not lost to rounding (docs/formats.md, "Scene3d files").

use super::{Scene3d, Table3d};
use crate::error::{Error, Result};

/// The default spacing between sweeps \[m\].
pub const DEFAULT_SPACING: f64 = 0.01;
/// How far before and after the objects the default sweeps run \[m\].
pub const DEFAULT_X_MARGIN: f64 = 0.10;
/// The finest spacing accepted \[m\] (0.1 mm: finer is no scan, it is a typo).
pub const MIN_SPACING: f64 = 1e-4;
/// The most sweeps a scan may have.
pub const MAX_SWEEPS: usize = 10_000;

/// A scan block: where the tool point (the ball's centre) runs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ScanSpec {
    /// Where each sweep starts \[m\].
    pub x_start: f64,
    /// Where each sweep ends \[m\] (greater than `x_start`).
    pub x_goal: f64,
    /// The first sweep's y \[m\].
    pub y_from: f64,
    /// The last sweep's y (when it falls on the grid) \[m\].
    pub y_to: f64,
    /// Between neighbouring sweeps \[m\] (default 0.01).
    pub spacing: f64,
}

/// The sweeps of a scan.
#[derive(Clone, Debug, PartialEq)]
pub struct ScanPlan {
    /// Where each sweep starts (tool point x) \[m\].
    pub x_start: f64,
    /// Where each sweep ends (tool point x) \[m\].
    pub x_goal: f64,
    /// The sweeps' planes y = y_i, in order \[m\].
    pub ys: Vec<f64>,
}

impl ScanSpec {
    /// The number of sweeps: round((y_to − y_from)/spacing) + 1.
    pub fn sweeps(&self) -> usize {
        ((self.y_to - self.y_from) / self.spacing).round().max(0.0) as usize + 1
    }

    /// The plan: sweep k at y_from + k·spacing.
    pub fn plan(&self) -> ScanPlan {
        let n = self.sweeps();
        ScanPlan {
            x_start: self.x_start,
            x_goal: self.x_goal,
            ys: (0..n).map(|k| self.y_from + k as f64 * self.spacing).collect(),
        }
    }

    /// The same block with another spacing (`haptimap scan --spacing`).
    ///
    /// # Errors
    /// [`Error::ConfigInvalid`] for `spacing` when it is not finite, below [`MIN_SPACING`], or
    /// makes more than [`MAX_SWEEPS`] sweeps.
    pub fn with_spacing(self, spacing: f64) -> Result<ScanSpec> {
        let s = ScanSpec { spacing, ..self };
        s.check_spacing().map_err(|r| Error::config("spacing", r))?;
        Ok(s)
    }

    fn check_spacing(&self) -> Result<(), String> {
        if !self.spacing.is_finite() || self.spacing <= 0.0 {
            return Err(format!("must be a positive number of metres, got {}", self.spacing));
        }
        if self.spacing < MIN_SPACING {
            return Err(format!("{} m is finer than the {MIN_SPACING} m a scan may have", self.spacing));
        }
        let n = (self.y_to - self.y_from) / self.spacing;
        if n > MAX_SWEEPS as f64 {
            return Err(format!(
                "{} m makes {:.0} sweeps: at most {MAX_SWEEPS}",
                self.spacing,
                n.round() + 1.0
            ));
        }
        Ok(())
    }

    /// Checks the block against the table: finite numbers, x_goal > x_start, y_to ≥ y_from,
    /// both ranges on the table, a spacing neither ≤ 0 nor absurdly small.
    ///
    /// # Errors
    /// The field (`x_goal`, `spacing`, ...) and the reason.
    pub fn validate(&self, t: &Table3d) -> Result<(), (&'static str, String)> {
        let fields = [
            ("x_start", self.x_start),
            ("x_goal", self.x_goal),
            ("y_from", self.y_from),
            ("y_to", self.y_to),
            ("spacing", self.spacing),
        ];
        for (f, v) in fields {
            if !v.is_finite() {
                return Err((f, format!("non-finite number {v}")));
            }
        }
        if self.x_goal <= self.x_start {
            return Err(("x_goal", format!("must be greater than x_start ({})", self.x_start)));
        }
        if self.y_to < self.y_from {
            return Err(("y_to", format!("must not be less than y_from ({})", self.y_from)));
        }
        for (f, v) in [("x_start", self.x_start), ("x_goal", self.x_goal)] {
            if v < t.x_min || v > t.x_max {
                return Err((f, format!("{v} is not on the table (x from {} to {})", t.x_min, t.x_max)));
            }
        }
        for (f, v) in [("y_from", self.y_from), ("y_to", self.y_to)] {
            if v < t.y_min || v > t.y_max {
                return Err((f, format!("{v} is not on the table (y from {} to {})", t.y_min, t.y_max)));
            }
        }
        self.check_spacing().map_err(|r| ("spacing", r))
    }
}

impl Scene3d {
    /// The scan block in effect for a tool of radius `tool_radius` \[m\]: the file's, or by
    /// default the objects' y extent inset by 2·`tool_radius` (one sweep through the middle
    /// when they are narrower than that), [`DEFAULT_SPACING`] apart, from
    /// [`DEFAULT_X_MARGIN`] before the objects to as far after them in x (kept on the table).
    /// Without objects and without a block: one sweep along the table's middle.
    pub fn scan_spec(&self, tool_radius: f64) -> ScanSpec {
        if let Some(s) = self.scan {
            return s;
        }
        let t = &self.table;
        let Some((lo, hi)) = self.objects_bounds() else {
            let y = 0.5 * (t.y_min + t.y_max);
            return ScanSpec {
                x_start: t.x_min,
                x_goal: t.x_max,
                y_from: y,
                y_to: y,
                spacing: DEFAULT_SPACING,
            };
        };
        let (mut y_from, mut y_to) = (lo.y + 2.0 * tool_radius, hi.y - 2.0 * tool_radius);
        if y_from > y_to {
            let mid = 0.5 * (lo.y + hi.y);
            (y_from, y_to) = (mid, mid);
        }
        ScanSpec {
            x_start: (lo.x - DEFAULT_X_MARGIN).clamp(t.x_min, t.x_max),
            x_goal: (hi.x + DEFAULT_X_MARGIN).clamp(t.x_min, t.x_max),
            y_from,
            y_to,
            spacing: DEFAULT_SPACING,
        }
    }

    /// The sweeps for a tool of radius `tool_radius` \[m\] ([`Scene3d::scan_spec`] planned).
    pub fn scan_plan(&self, tool_radius: f64) -> ScanPlan {
        self.scan_spec(tool_radius).plan()
    }

    /// The sweeps with the spacing overridden when `spacing` is given \[m\].
    ///
    /// # Errors
    /// [`Error::ConfigInvalid`] for `spacing` (see [`ScanSpec::with_spacing`]).
    pub fn scan_plan_with_spacing(&self, tool_radius: f64, spacing: Option<f64>) -> Result<ScanPlan> {
        let spec = self.scan_spec(tool_radius);
        Ok(match spacing {
            Some(s) => spec.with_spacing(s)?.plan(),
            None => spec.plan(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec(y_from: f64, y_to: f64, spacing: f64) -> ScanSpec {
        ScanSpec { x_start: 0.0, x_goal: 0.4, y_from, y_to, spacing }
    }

    #[test]
    fn seventeen_sweeps_from_minus_to_plus_eight_centimetres() {
        let p = spec(-0.08, 0.08, 0.01).plan();
        assert_eq!(p.ys.len(), 17);
        for (k, y) in p.ys.iter().enumerate() {
            assert!((y - (-0.08 + 0.01 * k as f64)).abs() < 1e-12, "{k}: {y}");
        }
        assert!((p.ys[16] - 0.08).abs() < 1e-12);
    }

    #[test]
    fn the_count_rounds_to_the_nearest_grid_line() {
        // 0.1 / 0.03 = 3.33: sweeps at 0, 0.03, 0.06, 0.09 (y_to is not on the grid).
        assert_eq!(spec(0.0, 0.1, 0.03).plan().ys.len(), 4);
        // 0.1 / 0.04 = 2.5 rounds up: the last sweep 0.02 past y_to.
        assert_eq!(spec(0.0, 0.1, 0.04).plan().ys.len(), 4);
        assert_eq!(spec(0.05, 0.05, 0.01).plan().ys, vec![0.05]);
        // (0.3 - 0.0) / 0.1 is 2.9999999999999996 in f64: still 4 sweeps.
        assert_eq!(spec(0.0, 0.3, 0.1).plan().ys.len(), 4);
    }

    #[test]
    fn spacing_overrides_are_checked() {
        let s = spec(-0.08, 0.08, 0.01);
        assert_eq!(s.with_spacing(0.02).unwrap().plan().ys.len(), 9);
        for bad in [0.0, -0.01, f64::NAN, 1e-6] {
            let e = s.with_spacing(bad).unwrap_err().to_string();
            assert!(e.contains("spacing"), "{e}");
        }
        let wide = spec(-50.0, 50.0, 0.01);
        assert!(wide.with_spacing(0.001).unwrap_err().to_string().contains("at most 10000"));
    }
}
