//! A panel's frame, the same for the plots of both dimensions: the title band above the
//! panel, the margin, the axis-label areas, the plot area's size, the data ranges (padded, or
//! widened to equal scale), the chart over them and its mesh, the note of a panel without data,
//! and the error of a panel that plotters cannot draw.

use super::FAMILY;
use crate::error::Result;
use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;

/// Font size of a panel's title \[px\].
pub const TITLE_FONT: u32 = 22;
/// Margin around a panel's chart \[px\].
pub const MARGIN: u32 = 12;
/// Height of the x-axis label area under a chart \[px\].
pub const X_LABEL_AREA: u32 = 45;
/// Width of the y-axis label area left of a chart \[px\].
pub const Y_LABEL_AREA: u32 = 60;
/// Font size of tick labels \[px\].
pub const TICK_FONT: u32 = 14;
/// Font size of axis descriptions \[px\].
pub const AXIS_FONT: u32 = 16;

/// A chart of `f64` against `f64`, the kind every panel draws.
pub type Chart<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

pub use super::panel_err;

/// The panel's body: `area` under its title band.
///
/// # Errors
/// [`Error::Plot`](crate::Error::Plot) when plotters fails.
pub fn titled<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    title: &str,
) -> Result<DrawingArea<DB, Shift>> {
    area.titled(title, (FAMILY, TITLE_FONT)).map_err(panel_err::<DB::ErrorType>(title))
}

/// Pixel size of the plot area of a chart in a body of `dim` \[px\]: inside the margin, and
/// beside the axis-label areas when the chart has `axes`.
pub fn plot_dim(dim: (u32, u32), axes: bool) -> (f64, f64) {
    let (w, h) = (f64::from(dim.0), f64::from(dim.1));
    let m = 2.0 * f64::from(MARGIN);
    let (lx, ly) = if axes { (f64::from(Y_LABEL_AREA), f64::from(X_LABEL_AREA)) } else { (0.0, 0.0) };
    ((w - m - lx).max(1.0), (h - m - ly).max(1.0))
}

/// The range of `v` padded by `pad` of its span on each side, or `fallback` when empty; a
/// single value is widened by 5 % of itself (0.5 at zero).
pub fn padded_range(v: impl Iterator<Item = f64>, pad: f64, fallback: (f64, f64)) -> (f64, f64) {
    let (lo, hi) = v
        .filter(|x| x.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| (a.min(x), b.max(x)));
    if !lo.is_finite() {
        return fallback;
    }
    let span = hi - lo;
    if span <= 0.0 {
        let h = if lo == 0.0 { 0.5 } else { lo.abs() * 0.05 };
        return (lo - h, hi + h);
    }
    (lo - pad * span, hi + pad * span)
}

/// The range of `v` around its middle, its span at least `min_span` and padded by `pad` of it
/// on each side; `fallback` when empty.
pub fn centred_range(
    v: impl Iterator<Item = f64>,
    pad: f64,
    fallback: (f64, f64),
    min_span: f64,
) -> (f64, f64) {
    let (lo, hi) = v
        .filter(|x| x.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| (a.min(x), b.max(x)));
    if !lo.is_finite() {
        return fallback;
    }
    let span = (hi - lo).max(min_span);
    let c = (lo + hi) / 2.0;
    (c - span * (0.5 + pad), c + span * (0.5 + pad))
}

/// The ranges (a, b) widened about their middles so that one unit is as many pixels along both
/// in a plot area of `dim` \[px\].
pub fn equal_aspect(a: (f64, f64), b: (f64, f64), dim: (f64, f64)) -> ((f64, f64), (f64, f64)) {
    let scale = ((a.1 - a.0) / dim.0).max((b.1 - b.0) / dim.1);
    let (ca, cb) = ((a.0 + a.1) / 2.0, (b.0 + b.1) / 2.0);
    (
        (ca - scale * dim.0 / 2.0, ca + scale * dim.0 / 2.0),
        (cb - scale * dim.1 / 2.0, cb + scale * dim.1 / 2.0),
    )
}

/// How a chart's axes and mesh are drawn.
#[derive(Clone, Copy, Debug)]
pub struct Axes<'a> {
    /// The x axis' description.
    pub x: &'a str,
    /// The y axis' description.
    pub y: &'a str,
    /// The colour of the light grid lines; no grid when `None`.
    pub grid: Option<RGBColor>,
    /// Whether the y ticks are written without decimals.
    pub whole_y: bool,
}

/// A chart over `x` × `y` in `body`, inside the margin; with `axes`, beside the axis-label
/// areas. Nothing is drawn yet (see [`mesh`]).
///
/// # Errors
/// [`Error::Plot`](crate::Error::Plot) when plotters fails.
pub fn chart<'a, DB: DrawingBackend + 'a>(
    body: &'a DrawingArea<DB, Shift>,
    title: &str,
    x: (f64, f64),
    y: (f64, f64),
    axes: bool,
) -> Result<Chart<'a, DB>> {
    let mut b = ChartBuilder::on(body);
    b.margin(MARGIN);
    if axes {
        b.x_label_area_size(X_LABEL_AREA).y_label_area_size(Y_LABEL_AREA);
    }
    b.build_cartesian_2d(x.0..x.1, y.0..y.1).map_err(panel_err::<DB::ErrorType>(title))
}

/// Draws a chart's axes and mesh.
///
/// # Errors
/// [`Error::Plot`](crate::Error::Plot) when plotters fails.
pub fn mesh<DB: DrawingBackend>(chart: &mut Chart<'_, DB>, title: &str, axes: Axes<'_>) -> Result<()> {
    let whole = |v: &f64| format!("{v:.0}");
    let mut mesh = chart.configure_mesh();
    mesh.x_desc(axes.x).y_desc(axes.y).label_style((FAMILY, TICK_FONT)).axis_desc_style((FAMILY, AXIS_FONT));
    match axes.grid {
        Some(c) => mesh.light_line_style(c),
        None => mesh.disable_mesh(),
    };
    if axes.whole_y {
        mesh.y_label_formatter(&whole);
    }
    mesh.draw().map_err(panel_err::<DB::ErrorType>(title))
}

/// The box of a drawing area in backend pixels.
pub fn area_rect<DB: DrawingBackend, CT: plotters::coord::CoordTranslate>(
    area: &DrawingArea<DB, CT>,
) -> super::placer::Rect {
    let (x, y) = area.get_base_pixel();
    let (w, h) = area.dim_in_pixel();
    super::placer::Rect::new(
        f64::from(x),
        f64::from(y),
        f64::from(x) + f64::from(w),
        f64::from(y) + f64::from(h),
    )
}

/// The chart's plot area in backend pixels.
pub fn plot_rect<DB: DrawingBackend>(chart: &Chart<'_, DB>) -> super::placer::Rect {
    area_rect(chart.plotting_area())
}

/// Draws a note in the middle of an area (for panels without data).
///
/// # Errors
/// [`Error::Plot`](crate::Error::Plot) when plotters fails.
pub fn note<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, title: &str, text: &str) -> Result<()> {
    let (w, h) = area.dim_in_pixel();
    let style = TextStyle::from((FAMILY, 18).into_font()).color(&super::NOTE).pos(
        plotters::style::text_anchor::Pos::new(
            plotters::style::text_anchor::HPos::Center,
            plotters::style::text_anchor::VPos::Center,
        ),
    );
    area.draw_text(text, &style, (w as i32 / 2, h as i32 / 2)).map_err(panel_err(title))
}

/// A panel that lays itself out in a body: its chart, its labels placed, then its drawing.
pub trait Panel {
    /// Where its labels went (whatever its [`Panel::draw`] needs).
    type Spots;

    /// Builds the chart in `area` (drawing nothing) and places the data and the labels.
    ///
    /// # Errors
    /// [`Error::Plot`](crate::Error::Plot) when plotters fails.
    fn place<'a, DB: DrawingBackend + 'a>(
        &self,
        area: &'a DrawingArea<DB, Shift>,
    ) -> Result<(Chart<'a, DB>, super::placer::Placer, Self::Spots)>;

    /// Draws the chart's mesh, the data and the labels at `spots`.
    ///
    /// # Errors
    /// [`Error::Plot`](crate::Error::Plot) when plotters fails.
    fn draw<DB: DrawingBackend>(&self, chart: &mut Chart<'_, DB>, spots: &Self::Spots) -> Result<()>;
}

/// Lays `panel` out in `body` and draws it with its `legend`: the legend inside the plot area
/// where it covers no data and no label (the place `first` tried first), else in a band above
/// the plot area, the chart made smaller and the labels placed again. Without data (`note`
/// given), the note instead of the legend; an empty legend is not drawn. What was placed.
///
/// # Errors
/// [`Error::Plot`](crate::Error::Plot) when plotters fails.
pub fn lay_out<DB: DrawingBackend, P: Panel>(
    body: &DrawingArea<DB, Shift>,
    title: &str,
    panel: &P,
    legend: &super::legend::Legend,
    first: super::legend::Corner,
    note_text: Option<&str>,
) -> Result<super::placer::Layout> {
    use super::legend::{band_height, place};
    let (mut chart, mut placer, spots) = panel.place(body)?;
    let plot = plot_rect(&chart);
    let show = note_text.is_none() && !legend.is_empty();
    let inside = if show { place(legend, &mut placer, plot, first) } else { None };
    if inside.is_some() || !show {
        panel.draw(&mut chart, &spots)?;
        let area = chart.plotting_area().strip_coord_spec();
        if let Some(spot) = inside {
            legend.draw(&area, spot, title)?;
        } else if let Some(text) = note_text {
            note(&area, title, text)?;
        }
        return Ok(placer.finish());
    }
    let (w, _) = body.dim_in_pixel();
    let (band, rest) = body.split_vertically(band_height(legend, w));
    let (mut chart, mut placer, spots) = panel.place(&rest)?;
    placer.legend_outside(area_rect(&band));
    panel.draw(&mut chart, &spots)?;
    legend.draw_band(&band, title)?;
    Ok(placer.finish())
}
