//! A sweep's speed limits as one figure of two panels: the share of runs completed against the
//! speed, and the peak true contact force against the speed (mean over the runs, with a
//! whisker from the lowest to the highest) under the safety wrapper's abort level — a curve
//! per method. SVG and PNG, [`FIGURE`] pixels.

use super::{note, panel_err, register_font, write_figure, Figure, FAMILY, NOTE};
use crate::error::Result;
use crate::output::Batch;
use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

/// Size of the figure \[px\].
pub const FIGURE: (u32, u32) = (1200, 500);

/// The curves' colours, by the method's place in the plan.
const COLOURS: [RGBColor; 5] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
];

/// The runs of one method at one speed.
#[derive(Clone, Debug, PartialEq)]
pub struct SpeedPoint {
    /// Speed along the surface \[m/s\].
    pub speed: f64,
    /// Runs that ran.
    pub runs: usize,
    /// Of them, completed.
    pub completed: usize,
    /// Mean of the runs' peak true contact force \[N\].
    pub peak_mean: f64,
    /// Lowest peak \[N\].
    pub peak_min: f64,
    /// Highest peak \[N\].
    pub peak_max: f64,
}

/// One method's points, by increasing speed.
#[derive(Clone, Debug, PartialEq)]
pub struct SpeedCurve {
    /// `m1`, `m2`.
    pub method: String,
    /// Its points.
    pub points: Vec<SpeedPoint>,
}

/// A panel's chart: speed against a figure.
type Chart<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

struct SpeedFigure<'a> {
    curves: &'a [SpeedCurve],
    abort_force: f64,
}

impl Figure for SpeedFigure<'_> {
    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> Result<()> {
        let panels = area.split_evenly((1, 2));
        completion_panel(&panels[0], self.curves)?;
        force_panel(&panels[1], self.curves, self.abort_force)
    }
}

/// The speed axis: from 0 to a little past the highest speed \[m/s\].
fn speed_range(curves: &[SpeedCurve]) -> f64 {
    let top = curves.iter().flat_map(|c| &c.points).map(|p| p.speed).fold(0.0, f64::max);
    if top > 0.0 {
        top * 1.08
    } else {
        0.25
    }
}

fn colour(i: usize) -> RGBColor {
    COLOURS[i % COLOURS.len()]
}

fn completion_panel<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, curves: &[SpeedCurve]) -> Result<()> {
    register_font()?;
    let title = "Runs completed against speed";
    let err = panel_err::<DB::ErrorType>(title);
    let body = area.titled(title, (FAMILY, 22)).map_err(&err)?;
    let mut chart = chart(&body, title, speed_range(curves), 105.0, "completed [%]")?;
    let pct = |p: &SpeedPoint| 100.0 * p.completed as f64 / p.runs.max(1) as f64;
    for (i, c) in curves.iter().enumerate().filter(|(_, c)| !c.points.is_empty()) {
        let col = colour(i);
        chart
            .draw_series(LineSeries::new(c.points.iter().map(|p| (p.speed, pct(p))), col.stroke_width(2)))
            .map_err(&err)?
            .label(c.method.clone())
            .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], col.stroke_width(2)));
        chart
            .draw_series(c.points.iter().map(|p| Circle::new((p.speed, pct(p)), 4, col.filled())))
            .map_err(&err)?;
    }
    legend(&mut chart, curves, title, SeriesLabelPosition::LowerLeft)
}

fn force_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    curves: &[SpeedCurve],
    abort_force: f64,
) -> Result<()> {
    register_font()?;
    let title = "Peak true contact force against speed";
    let err = panel_err::<DB::ErrorType>(title);
    let body = area.titled(title, (FAMILY, 22)).map_err(&err)?;
    let x1 = speed_range(curves);
    let top = curves.iter().flat_map(|c| &c.points).map(|p| p.peak_max).fold(abort_force, f64::max);
    let mut chart = chart(&body, title, x1, top * 1.1, "peak |F| [N]: mean, lowest–highest")?;
    chart
        .draw_series(DashedLineSeries::new(
            [(0.0, abort_force), (x1, abort_force)],
            10,
            6,
            NOTE.stroke_width(2),
        ))
        .map_err(&err)?
        .label(format!("abort level {abort_force} N (measured force)"))
        .legend(|(x, y)| PathElement::new([(x, y), (x + 20, y)], NOTE.stroke_width(2)));
    // Whiskers of the methods side by side, a little apart, so that they do not hide each other.
    let n = curves.len() as f64;
    for (i, c) in curves.iter().enumerate().filter(|(_, c)| !c.points.is_empty()) {
        let col = colour(i);
        let dx = (i as f64 - (n - 1.0) / 2.0) * 0.006 * x1;
        chart
            .draw_series(LineSeries::new(
                c.points.iter().map(|p| (p.speed + dx, p.peak_mean)),
                col.stroke_width(2),
            ))
            .map_err(&err)?
            .label(c.method.clone())
            .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], col.stroke_width(2)));
        chart
            .draw_series(c.points.iter().map(|p| {
                EmptyElement::at((p.speed + dx, p.peak_mean)) + Circle::new((0, 0), 4, col.filled())
            }))
            .map_err(&err)?;
        chart
            .draw_series(c.points.iter().map(|p| {
                PathElement::new(
                    [(p.speed + dx, p.peak_min), (p.speed + dx, p.peak_max)],
                    col.stroke_width(2),
                )
            }))
            .map_err(&err)?;
    }
    legend(&mut chart, curves, title, SeriesLabelPosition::UpperLeft)
}

/// A chart of speed \[m/s\] from 0 to `x1` against 0 to `y1`, its mesh drawn.
fn chart<'a, DB: DrawingBackend + 'a>(
    body: &'a DrawingArea<DB, Shift>,
    title: &str,
    x1: f64,
    y1: f64,
    y_desc: &str,
) -> Result<Chart<'a, DB>> {
    let err = panel_err::<DB::ErrorType>(title);
    let mut chart = ChartBuilder::on(body)
        .margin(12)
        .x_label_area_size(45)
        .y_label_area_size(60)
        .build_cartesian_2d(0.0..x1, 0.0..y1)
        .map_err(&err)?;
    chart
        .configure_mesh()
        .x_desc("speed [m/s]")
        .y_desc(y_desc)
        .y_label_formatter(&|v| format!("{v:.0}"))
        .label_style((FAMILY, 14))
        .axis_desc_style((FAMILY, 16))
        .light_line_style(RGBColor(235, 235, 235))
        .draw()
        .map_err(&err)?;
    Ok(chart)
}

/// The legend, or a note when there is nothing to show.
fn legend<'a, DB: DrawingBackend + 'a>(
    chart: &mut Chart<'a, DB>,
    curves: &[SpeedCurve],
    title: &str,
    at: SeriesLabelPosition,
) -> Result<()> {
    if curves.iter().all(|c| c.points.is_empty()) {
        return note(&chart.plotting_area().strip_coord_spec(), title, "no run has run");
    }
    chart
        .configure_series_labels()
        .position(at)
        .label_font((FAMILY, 14))
        .background_style(WHITE.mix(0.85))
        .border_style(RGBColor(180, 180, 180))
        .draw()
        .map_err(panel_err::<DB::ErrorType>(title))
}

/// Writes the figure of `curves` to `stem.svg` and `stem.png`, staged in `batch`; the
/// safety wrapper's abort level `abort_force` \[N\] is drawn dashed.
///
/// # Errors
/// [`crate::Error::Plot`] when drawing fails, [`crate::Error::Io`] when a file cannot be
/// written.
pub fn write(batch: &mut Batch, stem: &Path, curves: &[SpeedCurve], abort_force: f64) -> Result<()> {
    write_figure(batch, stem, &SpeedFigure { curves, abort_force }, FIGURE)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn curves() -> Vec<SpeedCurve> {
        let p = |speed: f64, completed: usize, peak: f64| SpeedPoint {
            speed,
            runs: 5,
            completed,
            peak_mean: peak,
            peak_min: peak - 1.0,
            peak_max: peak + 1.0,
        };
        vec![
            SpeedCurve {
                method: "m1".into(),
                points: vec![p(0.02, 5, 13.0), p(0.1, 5, 41.0), p(0.2, 0, 60.0)],
            },
            SpeedCurve { method: "m2".into(), points: vec![p(0.02, 5, 14.0), p(0.1, 2, 45.0)] },
        ]
    }

    #[test]
    fn the_figure_renders_the_same_bytes_twice() {
        let d = tempfile::tempdir().unwrap();
        let mut a = Batch::new();
        write(&mut a, &d.path().join("a"), &curves(), 50.0).unwrap();
        let pa = a.commit().unwrap();
        let mut b = Batch::new();
        write(&mut b, &d.path().join("b"), &curves(), 50.0).unwrap();
        let pb = b.commit().unwrap();
        for (x, y) in pa.iter().zip(&pb) {
            assert_eq!(std::fs::read(x).unwrap(), std::fs::read(y).unwrap(), "{}", x.display());
        }
        let svg = std::fs::read_to_string(&pa[0]).unwrap();
        roxmltree::Document::parse(&svg).expect("well-formed SVG");
        assert!(svg.contains("abort level 50 N") && svg.contains("m2"), "{svg}");
        let img = image::load_from_memory(&std::fs::read(&pa[1]).unwrap()).unwrap();
        assert_eq!((img.width(), img.height()), FIGURE);
        // Nothing to draw: notes, no panic.
        let mut c = Batch::new();
        let empty = vec![SpeedCurve { method: "m1".into(), points: vec![] }];
        write(&mut c, &d.path().join("c"), &empty, 50.0).unwrap();
        assert!(std::fs::read_to_string(&c.commit().unwrap()[0]).unwrap().contains("no run has run"));
    }
}
