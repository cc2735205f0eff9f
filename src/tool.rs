//! The tool: a free-rolling roller below a six-axis force/torque sensor.

use crate::math::Vector;
use serde::{Deserialize, Serialize};

/// Geometry of the roller tool, as the controllers and the mapper know it.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct Tool {
    /// Radius r of the roller \[m\] (default 0.02).
    pub roller_radius: f64,
    /// Roller axis relative to the sensor origin, in the sensor frame (x, z) \[m\]
    /// (default (0, −0.10): L = 0.10 m below the sensor).
    pub axis_offset: Vector,
}

impl Default for Tool {
    fn default() -> Self {
        Tool { roller_radius: 0.02, axis_offset: Vector::new(0.0, -0.10) }
    }
}

impl Tool {
    /// Distance L from the sensor origin to the roller axis \[m\].
    pub fn length(&self) -> f64 {
        self.axis_offset.norm()
    }
}
