//! The tool's contact geometry ([`ToolGeometry`]): a ball, or a roller cylinder along world y.

use crate::math::Vector3;
use crate::robot::ROLLER_WIDTH;

/// The tool's contact geometry, centred on the tool point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ToolGeometry {
    /// A ball of this radius \[m\].
    Ball(f64),
    /// A cylinder of this radius \[m\] and width [`ROLLER_WIDTH`], axis along world y.
    Roller(f64),
}

impl ToolGeometry {
    /// Half the extent of the tool's bounding box along x, y, z \[m\].
    pub(super) fn half_extents(&self) -> Vector3 {
        match *self {
            ToolGeometry::Ball(r) => Vector3::repeat(r),
            ToolGeometry::Roller(r) => Vector3::new(r, ROLLER_WIDTH / 2.0, r),
        }
    }

    /// The radius \[m\].
    pub fn radius(&self) -> f64 {
        match *self {
            ToolGeometry::Ball(r) | ToolGeometry::Roller(r) => r,
        }
    }
}
