//! The 3D mapper: from the sweeps of a scan to a [`Map3d`] (docs/design-3d.md, "The 3D map").
//!
//! A scan is a raster of sweeps, each a 2D exploration in the vertical plane y = y_k. Sweeps may
//! run in parallel, so the mapping is split in two:
//! 1. one [`SweepMapper`] per sweep ([`crate::map::Mapper`]): it feeds the 2D mapper
//!    ([`crate::map::MapBuilder`], the sweep's contour in x–z) and keeps the sweep's 3D contact
//!    samples (point, 3D normal from the full force, time); its map is a [`SweepResult`];
//! 2. [`fuse()`]: a pure function of the sweep results (whatever order they come in) that takes
//!    the dent of soft bodies out of the contact points ([`dent`]), lifts each sweep's contour
//!    into 3D, links corners of neighbouring sweeps into crease edges with
//!    their dihedral angle from the faces' 3D normals, grids a height map, draws its iso-height
//!    contours ([`grid`]) and thins the contact cloud.
//!
//! [`json`] reads and writes the map3d file, [`eval`] scores a map against a scene's truth.

pub mod dent;
pub mod eval;
pub mod fuse;
pub mod grid;
pub mod json;
pub mod model;
pub mod sweep;
pub mod truth;
pub mod turns;
pub mod wrap;

#[cfg(test)]
mod synth;
#[cfg(test)]
mod tests;

pub use eval::{evaluate, CreaseCounts, ErrorStats, Map3dMetrics};
pub use fuse::fuse;
pub use model::{ContourLevel, Discontinuity3d, Edge3d, HeightMap, Map3d, SweepMap, Tool3dInfo};
pub use sweep::{Contact3d, SweepMapper, SweepResult};
pub use truth::{SurfaceTruth, TrueCrease};

use crate::map::MapParams;
use serde::{Deserialize, Serialize};

/// Settings of the 3D mapper.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Map3dParams {
    /// The 2D mapper's settings, for each sweep's contour (its contact thresholds, smoothing and
    /// tool mass also make the 3D contact samples).
    pub map: MapParams,
    /// The sweep spacing \[m\] (default 0.01): the height map's row spacing and the scale of the
    /// edge linking.
    pub spacing: f64,
    /// Height-map node spacing in x \[m\] (default 0.002).
    pub dx: f64,
    /// Contour level step \[m\] (default 0.01: levels at 0.005, 0.015, …).
    pub contour_step: f64,
    /// The cloud keeps at most one contact point per this much contact-point travel \[m\]
    /// (default 0.0005).
    pub cloud_spacing: f64,
    /// A sweep keeps a contact sample when its contact point moved this far since the last kept
    /// one \[m\] (default 0.0001) …
    pub keep_spacing: f64,
    /// … or its normal turned this much \[deg\] (default 1).
    pub keep_turn_deg: f64,
    /// Corners of neighbouring sweeps link when this many spacings apart or less in x–z
    /// (default 2).
    pub link_distance: f64,
    /// … and their link turns from the edge's direction so far (or from the crease direction
    /// the corner's faces give) by no more than this \[deg\] (default 30).
    pub link_turn_deg: f64,
    /// Contact samples closer than this to a corner are not on its faces (the wrap of a convex
    /// edge; the 9-tap smoothing and a ball wedged in a concave corner mix the two faces there)
    /// \[m\] (default 0.008: at 0.0015 the pyramid's 135° feet came out at 140°).
    pub side_gap: f64,
    /// A face's normal at a corner is fitted over this much of it, from its nearest sample
    /// \[m\] (default 0.015).
    pub side_reach: f64,
    /// A contact sample is on a face when its 2D contact point lies this close to the face's 2D
    /// polyline \[m\] (default 0.00075): the samples wedged in a concave corner are not.
    pub side_tolerance: f64,
}

impl Default for Map3dParams {
    fn default() -> Self {
        Map3dParams {
            map: MapParams::default(),
            spacing: 0.01,
            dx: 0.002,
            contour_step: 0.01,
            cloud_spacing: 0.0005,
            keep_spacing: 0.0001,
            keep_turn_deg: 1.0,
            link_distance: 2.0,
            link_turn_deg: 30.0,
            side_gap: 0.008,
            side_reach: 0.015,
            side_tolerance: 0.00075,
        }
    }
}

impl Map3dParams {
    /// Checks every setting against its range.
    ///
    /// # Errors
    /// [`crate::Error::ConfigInvalid`] naming the setting (`map3d.NAME`, or `map.NAME` for the
    /// 2D mapper's).
    pub fn validate(&self) -> crate::Result<()> {
        use crate::error::Error;
        self.map.validate()?;
        let within = |name: &str, v: f64, lo: f64, hi: f64| {
            if v.is_finite() && v >= lo && v <= hi {
                Ok(())
            } else {
                Err(Error::config(format!("map3d.{name}"), format!("{v} is outside [{lo}, {hi}]")))
            }
        };
        within("spacing", self.spacing, 1e-4, 1.0)?;
        within("dx", self.dx, 1e-4, 1.0)?;
        within("contour_step", self.contour_step, 1e-4, 10.0)?;
        within("cloud_spacing", self.cloud_spacing, 1e-6, 1.0)?;
        within("keep_spacing", self.keep_spacing, 1e-6, 1.0)?;
        within("keep_turn_deg", self.keep_turn_deg, 0.01, 90.0)?;
        within("link_distance", self.link_distance, 0.1, 100.0)?;
        within("link_turn_deg", self.link_turn_deg, 0.0, 90.0)?;
        within("side_gap", self.side_gap, 0.0, 0.1)?;
        within("side_reach", self.side_reach, 1e-4, 1.0)?;
        within("side_tolerance", self.side_tolerance, 1e-6, 0.1)?;
        Ok(())
    }
}
