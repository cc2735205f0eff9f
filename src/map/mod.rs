//! Mappers: from the sample stream a robot gives to a map of the surface it felt.
//!
//! A [`Mapper`] takes [`Sample`]s one at a time and, when the stream ends, makes its map. The 2D
//! mapper ([`planar::MapBuilder`]) sees the samples in a motion plane and makes a
//! [`ContourMap`]: a polyline with its convex and concave corners. [`model`] is the map's data:
//! the versioned file format, what exports and plots read. The 2D mapper and the 3D sweep's
//! (`crate::map3d::sweep`) condition the wrench alike, with [`inertia`] (the tool's inertia
//! off) and [`filter`] (zero-lag smoothing).
//!
//! Mapping is a pure function of the sample stream: online (fed during `explore`) and offline
//! (fed from a log) it is the same code and gives the same map. Nothing here knows scenes, the
//! simulator or the controllers.

pub mod file;
pub mod filter;
pub mod inertia;
pub mod model;
pub mod planar;

pub use model::{ContourMap, CornerKind, Discontinuity, Face, FaceShape, MapSample, Source, ToolInfo};
pub use planar::{MapBuilder, MapParams, MapStats};

use crate::math::Point;
use crate::robot::Sample;

/// Something that makes a map of a sample stream.
pub trait Mapper {
    /// The map it makes.
    type Map;
    /// Takes one sample.
    fn push(&mut self, s: &Sample);
    /// Ends the stream and makes the map, with `source` saying where the samples came from.
    fn finish(self, source: Source) -> Self::Map;
}

/// Two mappers fed the same stream: each makes its own map.
impl<A: Mapper, B: Mapper> Mapper for (A, B) {
    type Map = (A::Map, B::Map);

    fn push(&mut self, s: &Sample) {
        self.0.push(s);
        self.1.push(s);
    }

    fn finish(self, source: Source) -> Self::Map {
        (self.0.finish(source.clone()), self.1.finish(source))
    }
}

/// A look at a 2D map while it grows, for logs that draw it (`log::writer`).
pub trait Preview {
    /// How many contact points the map keeps so far.
    fn points(&self) -> usize;
    /// Changes each time the kept points are thinned (their indices then change).
    fn generation(&self) -> u32;
    /// The kept contact points with indices in `from..to` (phantoms included: which are phantoms
    /// is only decided when the stream ends).
    fn contour(&self, from: usize, to: usize) -> Vec<Point>;
    /// Corner events closed so far (candidates: short or shallow ones dissolve at the end).
    fn events(&self) -> usize;
    /// The corners the map would have if the stream ended now.
    fn corners(&self) -> Vec<Discontinuity>;
}
