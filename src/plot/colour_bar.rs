//! A vertical colour bar beside a chart: the colour map from the lowest to the highest value,
//! 64 bands, with the values' ticks and a description at its left.

use super::panel::panel_err;
use super::FAMILY;
use crate::error::Result;
use plotters::coord::Shift;
use plotters::prelude::*;

/// Width of a colour bar's area \[px\].
pub const BAR_W: u32 = 120;

/// Draws a colour bar of the values `range` (lowest, highest; a point is widened by 0.5 each
/// way), described as `desc`, into `area`; `colour` gives the colour at a fraction 0 … 1 of the
/// range.
///
/// # Errors
/// [`crate::Error::Plot`] when plotters fails.
pub fn colour_bar<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    title: &str,
    range: (f64, f64),
    desc: &str,
    colour: impl Fn(f64) -> RGBColor,
) -> Result<()> {
    let err = panel_err::<DB::ErrorType>(title);
    let (z0, z1) = range;
    let (z0, z1) = if z1 > z0 { (z0, z1) } else { (z0 - 0.5, z1 + 0.5) };
    let mut chart = ChartBuilder::on(area)
        .margin_top(20)
        .margin_bottom(57)
        .margin_right(12)
        .y_label_area_size(55)
        .build_cartesian_2d(0.0..1.0, z0..z1)
        .map_err(&err)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .y_desc(desc)
        .label_style((FAMILY, 13))
        .axis_desc_style((FAMILY, 14))
        .draw()
        .map_err(&err)?;
    let n = 64;
    chart
        .draw_series((0..n).map(|k| {
            let (a, b) = (f64::from(k) / f64::from(n), f64::from(k + 1) / f64::from(n));
            Rectangle::new(
                [(0.0, z0 + a * (z1 - z0)), (1.0, z0 + b * (z1 - z0))],
                colour((a + b) / 2.0).filled(),
            )
        }))
        .map_err(&err)?;
    Ok(())
}
