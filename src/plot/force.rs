//! The normal force of a 2D run against time: the measured |F|, the desired force dashed, a
//! dashed vertical line at each corner's time, and the legend where it covers none of them
//! (else in a band above the plot).

use super::legend::{Corner, Legend, Mark};
use super::panel::{self, Axes, Chart, Panel};
use super::placer::{Layout, Placer};
use super::{register_font, ForceTrace, CONCAVE, CONVEX, DESIRED, FORCE};
use crate::error::Result;
use crate::map::CornerKind;
use plotters::coord::Shift;
use plotters::prelude::*;

/// Font size of the legend \[px\].
const LEGEND_FONT: u32 = 14;

/// What the panel draws.
struct Data<'a> {
    title: &'a str,
    trace: &'a ForceTrace,
    desired: f64,
    /// The corners inside the time range.
    corners: Vec<(f64, CornerKind)>,
    t: (f64, f64),
    fmax: f64,
}

impl<'a> Data<'a> {
    fn of(trace: &'a ForceTrace, desired: f64, corner_times: &[(f64, CornerKind)], title: &'a str) -> Self {
        let t = panel::padded_range(trace.points().map(|p| p.0), 0.0, (0.0, 1.0));
        let fmax =
            trace.points().map(|p| p.1).chain(desired.is_finite().then_some(desired)).fold(0.0, f64::max);
        let fmax = if fmax > 0.0 { fmax * 1.15 } else { 1.0 };
        let corners =
            corner_times.iter().filter(|c| c.0.is_finite() && c.0 >= t.0 && c.0 <= t.1).copied().collect();
        Data { title, trace, desired, corners, t, fmax }
    }

    fn has_data(&self) -> bool {
        self.trace.points().next().is_some()
    }

    fn legend(&self) -> Legend {
        let mut l = Legend::new(LEGEND_FONT);
        if self.has_data() {
            l.push("measured |F|", Mark::Line(FORCE, 2));
        }
        if self.desired.is_finite() {
            l.push(format!("desired {} N", self.desired), Mark::Line(DESIRED, 2));
        }
        let mut shown = [false, false];
        for (_, kind) in &self.corners {
            let (k, colour) = match kind {
                CornerKind::Convex => (0, CONVEX),
                CornerKind::Concave => (1, CONCAVE),
            };
            if !std::mem::replace(&mut shown[k], true) {
                l.push(format!("{} corner", kind.as_str()), Mark::Line(colour, 2));
            }
        }
        l
    }

    /// The lines of the panel on the page, in backend pixels.
    fn placer<DB: DrawingBackend>(&self, chart: &Chart<'_, DB>) -> Placer {
        let px = |p: (f64, f64)| {
            let (x, y) = chart.backend_coord(&p);
            [f64::from(x), f64::from(y)]
        };
        let mut placer = Placer::new(panel::plot_rect(chart), 1.0);
        placer.line(self.trace.points().map(px), 1.0);
        if self.desired.is_finite() {
            placer.line([px((self.t.0, self.desired)), px((self.t.1, self.desired))], 1.5);
        }
        for (t, _) in &self.corners {
            placer.line([px((*t, 0.0)), px((*t, self.fmax))], 1.0);
        }
        placer
    }
}

/// Draws the normal force against time into `area`: the measured |F| \[N\], a dashed line at
/// the `desired` force \[N\], and a vertical line at each corner time \[s\] (red convex, blue
/// concave), with axis labels in s and N; the legend goes where it covers none of them, else
/// in a band above the plot. Returns what it placed.
///
/// A trace without finite samples gives an empty panel with a note.
///
/// # Errors
/// [`crate::Error::Plot`] when plotters fails (a backend error, or an area too small to lay
/// out).
pub fn force_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    title: &str,
    trace: &ForceTrace,
    desired: f64,
    corner_times: &[(f64, CornerKind)],
) -> Result<Layout> {
    register_font()?;
    let body = panel::titled(area, title)?;
    let d = Data::of(trace, desired, corner_times, title);
    let note = (!d.has_data()).then_some("no force samples");
    panel::lay_out(&body, title, &d, &d.legend(), Corner::LowerRight, note)
}

impl Panel for Data<'_> {
    type Spots = ();

    fn place<'a, DB: DrawingBackend + 'a>(
        &self,
        area: &'a DrawingArea<DB, Shift>,
    ) -> Result<(Chart<'a, DB>, Placer, ())> {
        let chart = panel::chart(area, self.title, self.t, (0.0, self.fmax), true)?;
        let placer = self.placer(&chart);
        Ok((chart, placer, ()))
    }

    fn draw<DB: DrawingBackend>(&self, chart: &mut Chart<'_, DB>, _: &()) -> Result<()> {
        draw(chart, self.title, self)
    }
}

/// Draws the mesh and the lines.
fn draw<DB: DrawingBackend>(chart: &mut Chart<'_, DB>, title: &str, d: &Data<'_>) -> Result<()> {
    let err = panel::panel_err::<DB::ErrorType>(title);
    let axes = Axes {
        x: "time t [s]",
        y: "normal force |F| [N]",
        grid: Some(RGBColor(235, 235, 235)),
        whole_y: false,
    };
    panel::mesh(chart, title, axes)?;
    if d.has_data() {
        chart.draw_series(LineSeries::new(d.trace.points(), FORCE.stroke_width(1))).map_err(&err)?;
    }
    if d.desired.is_finite() {
        let line = [(d.t.0, d.desired), (d.t.1, d.desired)];
        chart.draw_series(DashedLineSeries::new(line, 10, 6, DESIRED.stroke_width(2))).map_err(&err)?;
    }
    for (t, kind) in &d.corners {
        let colour = match kind {
            CornerKind::Convex => CONVEX,
            CornerKind::Concave => CONCAVE,
        };
        let line = [(*t, 0.0), (*t, d.fmax)];
        chart.draw_series(DashedLineSeries::new(line, 6, 4, colour.stroke_width(1))).map_err(&err)?;
    }
    Ok(())
}
