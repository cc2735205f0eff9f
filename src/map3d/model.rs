//! The 3D map's data (`haptimap.map3d`, version 1; docs/design-3d.md, "The 3D map"): what the scan
//! runner writes, what `map` makes offline, what the exports and plots read.

use crate::map::{CornerKind, Source};
use serde::{Deserialize, Serialize};

/// The format name in a map3d file.
pub const FORMAT: &str = "haptimap.map3d";
/// Its version.
pub const VERSION: u32 = 1;

/// A 3D surface map: each sweep's contour, crease edges across sweeps, a height map, its contour
/// lines and the contact cloud.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Map3d {
    /// Always [`FORMAT`].
    pub format: String,
    /// Always [`VERSION`].
    pub version: u32,
    /// Always `m`.
    pub units: String,
    /// Always `world`.
    pub frame: String,
    /// The tool that felt it.
    pub tool: Tool3dInfo,
    /// One per sweep, in scan order.
    pub sweeps: Vec<SweepMap>,
    /// Crease edges linked across sweeps.
    pub edges: Vec<Edge3d>,
    /// The surface height on a grid.
    pub heightmap: HeightMap,
    /// Iso-height lines of the height map.
    pub contours: Vec<ContourLevel>,
    /// Contact points with their unit normals: \[x, y, z, nx, ny, nz\].
    pub cloud: Vec<[f64; 6]>,
    /// Sensor samples the map was made from.
    pub samples: u64,
    /// Where the data came from.
    pub source: Source,
}

/// The tool as a map3d file records it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Tool3dInfo {
    /// `ball` or `roller`.
    pub shape: String,
    /// Its radius \[m\].
    pub radius: f64,
    /// The tool point relative to the sensor origin, sensor frame \[m\].
    pub axis_offset: [f64; 3],
}

/// One sweep's 2D map, its points in the world.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweepMap {
    /// The sweep plane's y \[m\].
    pub y: f64,
    /// Contact points along the sweep, in order \[m\] (3D: a ball on a face sloped in y touches
    /// it beside the plane).
    pub polyline: Vec<[f64; 3]>,
    /// The corners this sweep found.
    pub discontinuities: Vec<Discontinuity3d>,
}

/// A corner one sweep found.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Discontinuity3d {
    /// Where \[m\].
    pub position: [f64; 3],
    /// Convex or concave.
    pub kind: CornerKind,
    /// The in-sweep turn \[deg\].
    pub turn_deg: f64,
    /// 0 … 1.
    pub confidence: f64,
}

/// A crease: corners of neighbouring sweeps linked into a polyline.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Edge3d {
    /// Convex or concave.
    pub kind: CornerKind,
    /// The linked corner positions, in sweep order \[m\].
    pub points: Vec<[f64; 3]>,
    /// 180° minus the angle between the two faces' outward normals \[deg\].
    pub dihedral_deg: f64,
    /// Unit vector from the first point to the last.
    pub direction: [f64; 3],
    /// Indices into [`Map3d::sweeps`].
    pub sweeps: Vec<usize>,
    /// 0 … 1.
    pub confidence: f64,
}

/// Surface heights at the nodes (x0 + i·dx, y0 + j·dy).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HeightMap {
    /// x of node column 0 \[m\].
    pub x0: f64,
    /// y of node row 0 \[m\].
    pub y0: f64,
    /// Node spacing in x \[m\].
    pub dx: f64,
    /// Node spacing in y \[m\].
    pub dy: f64,
    /// Columns.
    pub nx: usize,
    /// Rows.
    pub ny: usize,
    /// `z[j][i]`: ny rows of nx heights \[m\], `None` (null) where nothing was felt.
    pub z: Vec<Vec<Option<f64>>>,
}

/// The iso-height lines at one level.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ContourLevel {
    /// The level \[m\].
    pub z: f64,
    /// Lines of \[x, y\] points (closed ones end where they start).
    pub lines: Vec<Vec<[f64; 2]>>,
}
