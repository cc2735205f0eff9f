//! Plane geometry the mapper, the evaluation and the scenes share: total-least-squares lines
//! ([`line`](mod@line)), circles ([`circle`]) and polylines ([`polyline`]: distances, arc length,
//! clipping, resampling, simplification).
//!
//! Everything here is pure maths on [`crate::math::Point`]s of the motion plane; nothing knows
//! what a scene, a sample or a map is.

pub mod chain;
pub mod circle;
pub mod grid;
pub mod line;
pub mod polygon;
pub mod polyline;

pub use chain::ChainTree;
pub use circle::Circle;
pub use grid::SegmentGrid;
pub use line::{Line, LineFit};
pub use polyline::{arc_param, clip, distance_to_polyline, distance_to_segment, resample, simplify};
