//! A sweep's speed limits as one figure of two panels: the share of runs completed against the
//! speed, and the peak true contact force against the speed (mean over the runs, with a
//! whisker from the lowest to the highest) under the safety wrapper's abort level — a curve
//! per method. SVG and PNG, [`FIGURE`] pixels.

use super::legend::{Corner, Legend, Mark};
use super::panel::{self, Axes, Chart};
use super::placer::{Layout, Placer, Rect};
use super::{register_font, write_figure, Figure, NOTE};
use crate::error::Result;
use crate::output::Batch;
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

struct SpeedFigure<'a> {
    curves: &'a [SpeedCurve],
    abort_force: f64,
}

impl Figure for SpeedFigure<'_> {
    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> Result<Vec<Layout>> {
        let panels = area.split_evenly((1, 2));
        Ok(vec![
            completion_panel(&panels[0], self.curves)?,
            force_panel(&panels[1], self.curves, self.abort_force)?,
        ])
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

/// A curve of a panel: its colour, its method, its points (speed, value) and its whiskers
/// (speed, lowest, highest).
type Curve = (RGBColor, String, Vec<(f64, f64)>, Vec<(f64, f64, f64)>);

/// One panel's data: its curves' points (speed, value) with their whiskers (speed, low, high),
/// each curve's colour and method, and the dashed reference level.
struct SpeedPanel<'a> {
    title: &'a str,
    y_desc: &'a str,
    y1: f64,
    x1: f64,
    curves: Vec<Curve>,
    level: Option<(f64, String)>,
    first: Corner,
}

impl SpeedPanel<'_> {
    fn legend(&self) -> Legend {
        let mut l = Legend::new(14);
        if let Some((_, text)) = &self.level {
            l.push(text.clone(), Mark::Line(NOTE, 2));
        }
        for (col, method, _, _) in &self.curves {
            l.push(method.clone(), Mark::Line(*col, 2));
        }
        l
    }

    /// The panel's data on the page, in backend pixels.
    fn placer<DB: DrawingBackend>(&self, chart: &Chart<'_, DB>) -> Placer {
        let px = |p: (f64, f64)| {
            let (x, y) = chart.backend_coord(&p);
            [f64::from(x), f64::from(y)]
        };
        let mut placer = Placer::new(panel::plot_rect(chart), 1.0);
        if let Some((y, _)) = &self.level {
            placer.line([px((0.0, *y)), px((self.x1, *y))], 1.5);
        }
        for (_, _, pts, whiskers) in &self.curves {
            placer.line(pts.iter().map(|p| px(*p)), 1.5);
            for p in pts {
                placer.obstacle(Rect::around(px(*p), 5.0));
            }
            for (x, lo, hi) in whiskers {
                placer.line([px((*x, *lo)), px((*x, *hi))], 1.5);
            }
        }
        placer
    }

    fn draw_data<DB: DrawingBackend>(&self, chart: &mut Chart<'_, DB>) -> Result<()> {
        let err = panel::panel_err::<DB::ErrorType>(self.title);
        let axes =
            Axes { x: "speed [m/s]", y: self.y_desc, grid: Some(RGBColor(235, 235, 235)), whole_y: true };
        panel::mesh(chart, self.title, axes)?;
        if let Some((y, _)) = &self.level {
            let line = [(0.0, *y), (self.x1, *y)];
            chart.draw_series(DashedLineSeries::new(line, 10, 6, NOTE.stroke_width(2))).map_err(&err)?;
        }
        for (col, _, pts, whiskers) in &self.curves {
            chart.draw_series(LineSeries::new(pts.iter().copied(), col.stroke_width(2))).map_err(&err)?;
            chart
                .draw_series(pts.iter().map(|p| EmptyElement::at(*p) + Circle::new((0, 0), 4, col.filled())))
                .map_err(&err)?;
            if !whiskers.is_empty() {
                chart
                    .draw_series(
                        whiskers
                            .iter()
                            .map(|(x, lo, hi)| PathElement::new([(*x, *lo), (*x, *hi)], col.stroke_width(2))),
                    )
                    .map_err(&err)?;
            }
        }
        Ok(())
    }

    /// Draws the panel into `area`, its legend where it covers nothing (else in a band above
    /// the plot), or a note when there is no curve; what it placed.
    fn render<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> Result<Layout> {
        register_font()?;
        let body = panel::titled(area, self.title)?;
        let note = self.curves.is_empty().then_some("no run has run");
        panel::lay_out(&body, self.title, self, &self.legend(), self.first, note)
    }
}

impl panel::Panel for SpeedPanel<'_> {
    type Spots = ();

    fn place<'a, DB: DrawingBackend + 'a>(
        &self,
        area: &'a DrawingArea<DB, Shift>,
    ) -> Result<(Chart<'a, DB>, Placer, ())> {
        let chart = panel::chart(area, self.title, (0.0, self.x1), (0.0, self.y1), true)?;
        let placer = self.placer(&chart);
        Ok((chart, placer, ()))
    }

    fn draw<DB: DrawingBackend>(&self, chart: &mut Chart<'_, DB>, _: &()) -> Result<()> {
        self.draw_data(chart)
    }
}

fn completion_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    curves: &[SpeedCurve],
) -> Result<Layout> {
    let pct = |p: &SpeedPoint| 100.0 * p.completed as f64 / p.runs.max(1) as f64;
    SpeedPanel {
        title: "Runs completed against speed",
        y_desc: "completed [%]",
        y1: 105.0,
        x1: speed_range(curves),
        curves: curves
            .iter()
            .enumerate()
            .filter(|(_, c)| !c.points.is_empty())
            .map(|(i, c)| {
                (
                    colour(i),
                    c.method.clone(),
                    c.points.iter().map(|p| (p.speed, pct(p))).collect(),
                    Vec::new(),
                )
            })
            .collect(),
        level: None,
        first: Corner::LowerLeft,
    }
    .render(area)
}

fn force_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    curves: &[SpeedCurve],
    abort_force: f64,
) -> Result<Layout> {
    let x1 = speed_range(curves);
    let top = curves.iter().flat_map(|c| &c.points).map(|p| p.peak_max).fold(abort_force, f64::max);
    // Whiskers of the methods side by side, a little apart, so that they do not hide each other.
    let n = curves.len() as f64;
    SpeedPanel {
        title: "Peak true contact force against speed",
        y_desc: "peak |F| [N]: mean, lowest–highest",
        y1: top * 1.1,
        x1,
        curves: curves
            .iter()
            .enumerate()
            .filter(|(_, c)| !c.points.is_empty())
            .map(|(i, c)| {
                let dx = (i as f64 - (n - 1.0) / 2.0) * 0.006 * x1;
                let pts = c.points.iter().map(|p| (p.speed + dx, p.peak_mean)).collect();
                let whiskers = c.points.iter().map(|p| (p.speed + dx, p.peak_min, p.peak_max)).collect();
                (colour(i), c.method.clone(), pts, whiskers)
            })
            .collect(),
        level: Some((abort_force, format!("abort level {abort_force} N (measured force)"))),
        first: Corner::UpperLeft,
    }
    .render(area)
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
