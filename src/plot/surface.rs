//! The felt surface of a 2D run: z against x at equal scale, the ground truth under the map
//! polyline, the contact points, and the corners with their turn angles — each label placed
//! clear of the data and of the other labels, the legend where it covers nothing (else in a
//! band above the plot).

use super::legend::{Corner, Legend, Mark};
use super::panel::{self, Axes, Chart, Panel};
use super::placer::{around, Compass, Layout, Placer, Rect};
use super::{register_font, text, CONCAVE, CONVEX, FAMILY, MAP, PHANTOM, POINT, TRUTH};
use crate::error::Result;
use crate::map::{ContourMap, CornerKind};
use crate::math::Point;
use plotters::coord::Shift;
use plotters::prelude::*;

/// Font size of the corner labels \[px\].
const LABEL_FONT: u32 = 13;
/// Font size of the legend \[px\].
const LEGEND_FONT: u32 = 14;
/// Half the size of a corner's marker box \[px\].
const MARKER: f64 = 7.5;

/// What the panel draws, in mm.
struct Data<'t> {
    title: &'t str,
    line: Vec<(f64, f64)>,
    truth: Vec<(f64, f64)>,
    /// Contact points and whether each was mapped.
    points: Vec<((f64, f64), bool)>,
    corners: Vec<((f64, f64), CornerKind, f64)>,
    plane: (String, String),
}

impl<'t> Data<'t> {
    fn of(map: &ContourMap, truth: Option<&[Point]>, title: &'t str) -> Self {
        let mm = |p: [f64; 2]| (p[0] * 1000.0, p[1] * 1000.0);
        let samples = map.samples.as_deref().unwrap_or(&[]);
        Data {
            title,
            line: map.polyline.iter().map(|p| mm(*p)).collect(),
            truth: truth.unwrap_or(&[]).iter().map(|p| mm([p.x, p.y])).collect(),
            points: samples.iter().map(|s| (mm(s.point), s.mapped)).collect(),
            corners: map.discontinuities.iter().map(|d| (mm(d.position), d.kind, d.turn_deg)).collect(),
            plane: (
                map.plane[..map.plane.len().min(1)].to_string(),
                map.plane.get(1..2).unwrap_or("z").to_string(),
            ),
        }
    }

    fn all(&self) -> impl Iterator<Item = &(f64, f64)> + '_ {
        self.line
            .iter()
            .chain(&self.truth)
            .chain(self.points.iter().map(|p| &p.0))
            .chain(self.corners.iter().map(|c| &c.0))
            .filter(|p| p.0.is_finite() && p.1.is_finite())
    }

    /// The ranges \[mm\] at equal scale in a plot area of `dim` \[px\].
    fn ranges(&self, dim: (f64, f64)) -> ((f64, f64), (f64, f64)) {
        let x = panel::padded_range(self.all().map(|p| p.0), 0.05, (0.0, 100.0));
        let z = panel::padded_range(self.all().map(|p| p.1), 0.08, (0.0, 50.0));
        panel::equal_aspect(x, z, dim)
    }

    fn legend(&self) -> Legend {
        let mut l = Legend::new(LEGEND_FONT);
        if self.truth.len() >= 2 {
            l.push("ground truth", Mark::Line(TRUTH, 5));
        }
        if !self.points.is_empty() {
            l.push("contact points", Mark::Dot(POINT, 3));
            if self.points.iter().any(|p| !p.1) {
                l.push("unmapped points", Mark::Dot(PHANTOM, 3));
            }
        }
        if self.line.len() >= 2 {
            l.push("map polyline", Mark::Line(MAP, 2));
        }
        let mut shown = [false, false];
        for (_, kind, _) in &self.corners {
            let (k, text, mark) = match kind {
                CornerKind::Convex => (0, "convex corner", Mark::Triangle(CONVEX, 6)),
                CornerKind::Concave => (1, "concave corner", Mark::Ring(CONCAVE, 5, 2)),
            };
            if !std::mem::replace(&mut shown[k], true) {
                l.push(text, mark);
            }
        }
        l
    }
}

/// The text of a corner's label.
fn corner_label(turn: f64) -> String {
    format!("{turn:.1}°")
}

/// Draws the felt surface, z against x \[mm\] at equal scale, into `area`: the ground truth
/// `truth` (x, z) \[m\] underneath in light grey, the map polyline, the contact points of the
/// map's samples as small dots (green; phantom, unmapped points orange) and the corners (red
/// triangle convex, blue circle concave, each labelled with its turn angle where there is room
/// clear of the data and the other labels). The legend goes where it covers nothing, else in a
/// band above the plot. Returns what it placed.
///
/// A map without polyline, samples or truth gives an empty panel with a note.
///
/// # Errors
/// [`crate::Error::Plot`] when plotters fails (a backend error, or an area too small to lay
/// out).
pub fn surface_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    title: &str,
    map: &ContourMap,
    truth: Option<&[Point]>,
) -> Result<Layout> {
    register_font()?;
    let body = panel::titled(area, title)?;
    let d = Data::of(map, truth, title);
    let note = d.all().next().is_none().then_some("no surface data in this map");
    panel::lay_out(&body, title, &d, &d.legend(), Corner::UpperRight, note)
}

impl Panel for Data<'_> {
    type Spots = Vec<Option<(i32, i32)>>;

    fn place<'a, DB: DrawingBackend + 'a>(
        &self,
        area: &'a DrawingArea<DB, Shift>,
    ) -> Result<(Chart<'a, DB>, Placer, Self::Spots)> {
        let (x, z) = self.ranges(panel::plot_dim(area.dim_in_pixel(), true));
        let chart = panel::chart(area, self.title, x, z, true)?;
        let (placer, at) = place_labels(&chart, self);
        Ok((chart, placer, at))
    }

    fn draw<DB: DrawingBackend>(&self, chart: &mut Chart<'_, DB>, at: &Self::Spots) -> Result<()> {
        draw(chart, self.title, self, at)
    }
}

/// The data on the page and the corners' labels placed, in backend pixels; the labels' text
/// positions (top left) by corner, `None` for a label left out.
fn place_labels<DB: DrawingBackend>(
    chart: &Chart<'_, DB>,
    d: &Data<'_>,
) -> (Placer, Vec<Option<(i32, i32)>>) {
    let px = |p: &(f64, f64)| {
        let (x, y) = chart.backend_coord(p);
        [f64::from(x), f64::from(y)]
    };
    let mut placer = Placer::new(panel::plot_rect(chart).inflate(-2.0), 1.0);
    if d.truth.len() >= 2 {
        placer.line(d.truth.iter().map(px), 3.0);
    }
    placer.line(d.line.iter().map(px), 1.5);
    for (p, _) in &d.points {
        placer.obstacle(Rect::around(px(p), 2.5));
    }
    for (p, _, _) in &d.corners {
        placer.marker(Rect::around(px(p), MARKER));
    }
    let mut at = Vec::with_capacity(d.corners.len());
    for (p, kind, turn) in &d.corners {
        let label = corner_label(*turn);
        let b = text::raster_box(&label, LABEL_FONT);
        let a = px(p);
        // The place it always had first (above right of a convex corner, below right of a
        // concave one), then around the corner, on rings farther out.
        let (legacy, first) = match kind {
            CornerKind::Convex => ((8.0, -18.0), Compass::NE),
            CornerKind::Concave => ((8.0, 6.0), Compass::SE),
        };
        let mut candidates = vec![b.shift(a[0] + legacy.0, a[1] + legacy.1)];
        candidates.extend(around(a, (b.width(), b.height()), MARKER + 2.0, first, 3));
        // Whole pixels, where plotters puts text.
        let candidates =
            candidates.into_iter().map(|r| b.shift((r.x0 - b.x0).round(), (r.y0 - b.y0).round()));
        at.push(placer.label(&label, a, candidates).map(|r| ((r.x0 - b.x0) as i32, (r.y0 - b.y0) as i32)));
    }
    (placer, at)
}

/// Draws the mesh, the data and the placed labels (text top lefts `at`, by corner).
fn draw<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    title: &str,
    d: &Data<'_>,
    at: &[Option<(i32, i32)>],
) -> Result<()> {
    let err = panel::panel_err::<DB::ErrorType>(title);
    let (xd, yd) = (format!("{} [mm]", d.plane.0), format!("{} [mm]", d.plane.1));
    panel::mesh(chart, title, Axes { x: &xd, y: &yd, grid: Some(RGBColor(240, 240, 240)), whole_y: false })?;
    if d.truth.len() >= 2 {
        chart.draw_series(LineSeries::new(d.truth.iter().copied(), TRUTH.stroke_width(5))).map_err(&err)?;
    }
    if !d.points.is_empty() {
        chart
            .draw_series(d.points.iter().filter(|p| p.1).map(|p| Circle::new(p.0, 2, POINT.filled())))
            .map_err(&err)?;
        if d.points.iter().any(|p| !p.1) {
            chart
                .draw_series(d.points.iter().filter(|p| !p.1).map(|p| Circle::new(p.0, 2, PHANTOM.filled())))
                .map_err(&err)?;
        }
    }
    if d.line.len() >= 2 {
        chart.draw_series(LineSeries::new(d.line.iter().copied(), MAP.stroke_width(2))).map_err(&err)?;
    } else if let Some(p) = d.line.first() {
        chart.draw_series([Circle::new(*p, 3, MAP.filled())]).map_err(&err)?;
    }
    let label_style = |c: &'static RGBColor| TextStyle::from((FAMILY, LABEL_FONT).into_font()).color(c);
    for ((p, kind, turn), at) in d.corners.iter().zip(at) {
        let c = chart.backend_coord(p);
        let offset = at.map(|a| (a.0 - c.0, a.1 - c.1));
        let label = corner_label(*turn);
        match kind {
            CornerKind::Convex => {
                let m = EmptyElement::at(*p) + TriangleMarker::new((0, 0), 7, CONVEX.filled());
                match offset {
                    Some(o) => {
                        chart.draw_series([m + Text::new(label, o, label_style(&CONVEX))]).map_err(&err)?
                    }
                    None => chart.draw_series([m]).map_err(&err)?,
                }
            }
            CornerKind::Concave => {
                let m = EmptyElement::at(*p) + Circle::new((0, 0), 6, CONCAVE.stroke_width(2));
                match offset {
                    Some(o) => {
                        chart.draw_series([m + Text::new(label, o, label_style(&CONCAVE))]).map_err(&err)?
                    }
                    None => chart.draw_series([m]).map_err(&err)?,
                }
            }
        };
    }
    Ok(())
}
