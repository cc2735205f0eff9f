//! The mapper: from the sample stream (time, pose, wrench) and the tool geometry to a
//! [`ContourMap`]. It sees only what a real robot gives, never the scene.

pub mod model;

pub use model::{ContourMap, Discontinuity, Face, FaceShape, MapSample, Source, ToolInfo};
