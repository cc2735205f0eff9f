//! The tool below the force/torque sensor: its shape, its radius and where its axis (or
//! centre) sits in the sensor frame.

use crate::math::Vector3;
use serde::{Deserialize, Serialize};

/// What touches the surface.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum ToolShape {
    /// A free-rolling roller (the paper's painting roller): a cylinder whose axis is the sensor's
    /// y axis, the 2D default.
    #[default]
    Roller,
    /// A ball whose centre is the tool point: touches with any normal (the 3D scans' default).
    Ball,
}

impl ToolShape {
    /// `roller` or `ball`.
    pub fn as_str(self) -> &'static str {
        match self {
            ToolShape::Roller => "roller",
            ToolShape::Ball => "ball",
        }
    }
}

/// Width of the roller cylinder along its axis (world y in a scan) \[m\]: where it touches a
/// face sloped across its axis (its rim) for the 3D mapper, its solid for the 3D simulator.
pub const ROLLER_WIDTH: f64 = 0.02;

/// Geometry of the tool, as the controllers and the mapper know it.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(from = "ToolRepr")]
pub struct Tool {
    /// Roller or ball (default roller).
    pub shape: ToolShape,
    /// Radius r of the roller or the ball \[m\] (default 0.02).
    pub radius: f64,
    /// The roller axis (or the ball centre) relative to the sensor origin, in the sensor frame
    /// (x, y, z) \[m\] (default (0, 0, −0.10): L = 0.10 m below the sensor).
    pub axis_offset: Vector3,
}

impl Default for Tool {
    fn default() -> Self {
        Tool { shape: ToolShape::Roller, radius: 0.02, axis_offset: Vector3::new(0.0, 0.0, -0.10) }
    }
}

impl Tool {
    /// Distance L from the sensor origin to the roller axis \[m\].
    pub fn length(&self) -> f64 {
        self.axis_offset.norm()
    }

    /// Checks the geometry: a radius in \[1 mm, 0.5 m\], an axis 5 mm to 2 m from the sensor.
    ///
    /// # Errors
    /// [`crate::Error::ConfigInvalid`] naming `tool.radius` or `tool.axis_offset`.
    pub fn validate(&self) -> crate::Result<()> {
        use crate::error::Error;
        if !(self.radius.is_finite() && (0.001..=0.5).contains(&self.radius)) {
            return Err(Error::config("tool.radius", format!("{} m is outside [0.001, 0.5] m", self.radius)));
        }
        let l = self.length();
        if !(l.is_finite() && (0.005..=2.0).contains(&l) && self.axis_offset.iter().all(|x| x.abs() <= 2.0)) {
            return Err(Error::config(
                "tool.axis_offset",
                format!(
                    "{:?} puts the axis {l} m from the sensor: it must be 0.005 to 2 m",
                    self.axis_offset.as_slice()
                ),
            ));
        }
        Ok(())
    }
}

/// How a tool is written: this version's form, or haptimap 0.1's planar one (`roller_radius`,
/// `axis_offset` as (x, z)), which logs of that version carry.
#[derive(Deserialize)]
#[serde(untagged)]
enum ToolRepr {
    Current {
        #[serde(default)]
        shape: ToolShape,
        radius: f64,
        axis_offset: [f64; 3],
    },
    Planar {
        roller_radius: f64,
        axis_offset: [f64; 2],
    },
}

impl From<ToolRepr> for Tool {
    fn from(r: ToolRepr) -> Tool {
        match r {
            ToolRepr::Current { shape, radius, axis_offset: [x, y, z] } => {
                Tool { shape, radius, axis_offset: Vector3::new(x, y, z) }
            }
            ToolRepr::Planar { roller_radius, axis_offset: [x, z] } => {
                Tool { shape: ToolShape::Roller, radius: roller_radius, axis_offset: Vector3::new(x, 0.0, z) }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_this_version_and_the_planar_form_of_0_1() {
        let t = Tool::default();
        let text = serde_json::to_string(&t).unwrap();
        assert_eq!(text, r#"{"shape":"roller","radius":0.02,"axis_offset":[0.0,0.0,-0.1]}"#);
        assert_eq!(serde_json::from_str::<Tool>(&text).unwrap(), t);
        let old: Tool = serde_json::from_str(r#"{"roller_radius":0.03,"axis_offset":[0.01,-0.12]}"#).unwrap();
        assert_eq!(
            old,
            Tool { shape: ToolShape::Roller, radius: 0.03, axis_offset: Vector3::new(0.01, 0.0, -0.12) }
        );
        assert!((old.length() - (0.01f64.powi(2) + 0.12f64.powi(2)).sqrt()).abs() < 1e-15);
        assert!(serde_json::from_str::<Tool>(r#"{"radius":0.02}"#).is_err(), "an axis offset is required");
    }
}
