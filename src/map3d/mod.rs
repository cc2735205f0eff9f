//! The 3D mapper: from the sweeps of a scan to a [`Map3d`] (DESIGN-3D.md "The 3D map").

pub mod model;
pub mod truth;

pub use model::{ContourLevel, Discontinuity3d, Edge3d, HeightMap, Map3d, SweepMap, Tool3dInfo};
pub use truth::{SurfaceTruth, TrueCrease};
