//! The files of a scan's map: the map3d JSON, the plan-view SVG, the contour plot and the 3D
//! surface view (PNG and SVG each), staged so that they appear together or not at all.

use crate::error::Result;
use crate::export3d::{self, Format3d};
use crate::map3d::Map3d;
use crate::output::Batch;
use std::path::Path;

/// Stages the outputs of `map` in `dir`: `<stem>.map3d.json`, `<stem>.svg`,
/// `<stem>-contours.{png,svg}`, `<stem>-surface3d.{png,svg}`, in that order.
///
/// # Errors
/// [`crate::Error::Io`] or [`crate::Error::Plot`] for the first file that fails.
pub fn stage(batch: &mut Batch, dir: &Path, stem: &str, map: &Map3d) -> Result<()> {
    batch.write(&dir.join(format!("{stem}.map3d.json")), map.to_json().as_bytes())?;
    batch.write(&dir.join(format!("{stem}.svg")), &export3d::render(map, Format3d::Svg)?)?;
    crate::plot3d::stage_plots(batch, dir, stem, map)
}
