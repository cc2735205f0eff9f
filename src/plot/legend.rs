//! A plot's legend, the same for the panels of both dimensions: its entries (a mark and a
//! text each), its size as plotters lays the text out, where it goes — inside the plot area
//! where it covers no data and no label ([`place`]), or else in a band above the plot area
//! ([`band_height`], [`Legend::draw_band`]) — and its drawing.
//!
//! Inside, the legend is a white box with a grey border, its marks in a 30 px column and one
//! text line per entry (the look of plotters' series labels, drawn the way plotters draws
//! them). In the band, the entries run in rows across the panel, with no box.

use super::placer::{Placer, Rect};
use super::FAMILY;
use crate::error::Result;
use plotters::coord::Shift;
use plotters::element::MultiLineText;
use plotters::prelude::*;

/// Width of the marks' column \[px\].
const MARK_W: i32 = 30;
/// Margin inside the legend box \[px\].
const PAD: i32 = 10;
/// Distance of the legend box from the plot area's edges \[px\].
const INSET: i32 = 5;
/// Height of a row of the band \[px\].
const BAND_ROW: u32 = 20;
/// Gap between two entries of a band row \[px\].
const BAND_GAP: i32 = 18;

/// An entry's mark, drawn from the start of its line.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Mark {
    /// A line 20 px long.
    Line(RGBColor, u32),
    /// A filled dot of the radius \[px\], 10 px in.
    Dot(RGBColor, u32),
    /// An open circle of the radius and stroke width \[px\], 10 px in.
    Ring(RGBColor, u32, u32),
    /// A filled triangle of the size \[px\], 10 px in.
    Triangle(RGBColor, u32),
    /// A square of the colour with a grey outline, 10 px in (an area's colour).
    Swatch(RGBColor),
}

impl Mark {
    fn draw<DB: DrawingBackend>(
        self,
        area: &DrawingArea<DB, Shift>,
        (x, y): (i32, i32),
    ) -> std::result::Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
        match self {
            Mark::Line(c, w) => area.draw(&PathElement::new([(x, y), (x + 20, y)], c.stroke_width(w))),
            Mark::Dot(c, r) => area.draw(&Circle::new((x + 10, y), r, c.filled())),
            Mark::Ring(c, r, w) => area.draw(&Circle::new((x + 10, y), r, c.stroke_width(w))),
            Mark::Triangle(c, s) => area.draw(&TriangleMarker::new((x + 10, y), s, c.filled())),
            Mark::Swatch(c) => {
                area.draw(&Rectangle::new([(x + 3, y - 6), (x + 17, y + 6)], c.filled()))?;
                area.draw(&Rectangle::new(
                    [(x + 3, y - 6), (x + 17, y + 6)],
                    RGBColor(120, 120, 120).stroke_width(1),
                ))
            }
        }
    }
}

/// The named places of a legend in the plot area, as plotters names them.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Corner {
    /// Top left.
    UpperLeft,
    /// Top, centred.
    UpperMiddle,
    /// Top right.
    UpperRight,
    /// Middle of the left side.
    MiddleLeft,
    /// Middle of the right side.
    MiddleRight,
    /// Bottom left.
    LowerLeft,
    /// Bottom, centred.
    LowerMiddle,
    /// Bottom right.
    LowerRight,
}

impl Corner {
    /// Every place, corners first.
    pub const ALL: [Corner; 8] = [
        Corner::UpperRight,
        Corner::UpperLeft,
        Corner::LowerRight,
        Corner::LowerLeft,
        Corner::UpperMiddle,
        Corner::LowerMiddle,
        Corner::MiddleRight,
        Corner::MiddleLeft,
    ];

    /// The top left of a `size` legend at this place in a plot area of `dim`, relative to the
    /// area (plotters' arithmetic).
    pub fn at(self, size: (i32, i32), dim: (u32, u32)) -> (i32, i32) {
        let (w, h) = (dim.0 as i32, dim.1 as i32);
        let x = match self {
            Corner::UpperLeft | Corner::MiddleLeft | Corner::LowerLeft => INSET,
            Corner::UpperMiddle | Corner::LowerMiddle => (w - size.0) / 2,
            Corner::UpperRight | Corner::MiddleRight | Corner::LowerRight => w - size.0 - INSET,
        };
        let y = match self {
            Corner::UpperLeft | Corner::UpperMiddle | Corner::UpperRight => INSET,
            Corner::MiddleLeft | Corner::MiddleRight => (h - size.1) / 2,
            Corner::LowerLeft | Corner::LowerMiddle | Corner::LowerRight => h - size.1 - INSET,
        };
        (x, y)
    }
}

/// A legend: its entries and its font size.
#[derive(Clone, Debug, PartialEq)]
pub struct Legend {
    /// The entries, top to bottom: text and mark.
    pub entries: Vec<(String, Mark)>,
    /// Font size of the texts \[px\].
    pub font: u32,
}

impl Legend {
    /// An empty legend with texts of `font` px.
    pub fn new(font: u32) -> Self {
        Legend { entries: Vec::new(), font }
    }

    /// Adds an entry.
    pub fn push(&mut self, text: impl Into<String>, mark: Mark) {
        self.entries.push((text.into(), mark));
    }

    /// Whether there is no entry.
    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }

    fn text(&self) -> MultiLineText<'_, (i32, i32), &str> {
        let mut t = MultiLineText::new((0, 0), TextStyle::from((FAMILY, self.font).into_font()));
        for (s, _) in &self.entries {
            t.push_line(s.as_str());
        }
        t
    }

    /// The box's size \[px\]: the texts as plotters lays them out, the marks' column and the
    /// margin.
    pub fn size(&self) -> (i32, i32) {
        let (w, h) = self.text().estimate_dimension().unwrap_or((0, 0));
        (w + MARK_W + 2 * PAD, h + 2 * PAD)
    }

    /// Draws the legend box with its top left at `at`, relative to `area` (the plot area).
    ///
    /// # Errors
    /// [`crate::Error::Plot`] when plotters fails.
    pub fn draw<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        at: (i32, i32),
        title: &str,
    ) -> Result<()> {
        let err = super::panel_err::<DB::ErrorType>(title);
        let (w, h) = self.size();
        let (x, y) = at;
        let mut text = self.text();
        text.relocate((x + MARK_W + PAD, y + PAD));
        let corners = [(x, y), (x + w, y + h)];
        area.draw(&Rectangle::new(corners, WHITE.mix(0.85).filled())).map_err(&err)?;
        area.draw(&Rectangle::new(corners, RGBColor(180, 180, 180).stroke_width(1))).map_err(&err)?;
        area.draw(&text).map_err(&err)?;
        let lines = text.compute_line_layout().map_err(|e| crate::Error::Plot {
            target: format!("panel \"{title}\""),
            reason: format!("legend text: {e:?}"),
        })?;
        for (((_, y0), (_, y1)), (_, mark)) in lines.into_iter().zip(&self.entries) {
            mark.draw(area, (x + PAD, (y0 + y1) / 2)).map_err(&err)?;
        }
        Ok(())
    }

    /// The entries' widths in a band row \[px\].
    fn band_widths(&self) -> Vec<i32> {
        let font = (FAMILY, self.font).into_font();
        self.entries
            .iter()
            .map(|(s, _)| MARK_W + font.box_size(s).map(|b| b.0 as i32).unwrap_or(0) + BAND_GAP)
            .collect()
    }

    /// The band's grid in a panel `width` px wide: the fewest rows whose columns (as many as
    /// the first row has entries, each as wide as its widest entry) fit across; each entry's row
    /// and x offset, and the grid's width.
    fn band_grid(&self, width: u32) -> (Vec<(usize, i32)>, i32) {
        let w = self.band_widths();
        let n = w.len();
        let room = width as i32 - 2 * PAD;
        let mut best: Option<(Vec<(usize, i32)>, i32)> = None;
        for rows in 1..=n.max(1) {
            let cols = n.div_ceil(rows).max(1);
            let col_w: Vec<i32> =
                (0..cols).map(|c| (c..n).step_by(cols).map(|i| w[i]).max().unwrap_or(0)).collect();
            let total = col_w.iter().sum::<i32>() - BAND_GAP;
            let cells = (0..n).map(|i| (i / cols, col_w[..i % cols].iter().sum())).collect();
            best = Some((cells, total));
            if total <= room {
                break;
            }
        }
        best.unwrap_or((Vec::new(), 0))
    }

    /// Draws the legend as a band filling `band` (see [`band_height`]).
    ///
    /// # Errors
    /// [`crate::Error::Plot`] when plotters fails.
    pub fn draw_band<DB: DrawingBackend>(&self, band: &DrawingArea<DB, Shift>, title: &str) -> Result<()> {
        let err = super::panel_err::<DB::ErrorType>(title);
        let style = TextStyle::from((FAMILY, self.font).into_font()).color(&BLACK);
        let (w, _) = band.dim_in_pixel();
        let (cells, total) = self.band_grid(w);
        let x0 = (w as i32 - total) / 2;
        for ((text, mark), (row, x)) in self.entries.iter().zip(cells) {
            let y = (row as u32 * BAND_ROW + BAND_ROW / 2) as i32 + 2;
            mark.draw(band, (x0 + x, y)).map_err(&err)?;
            band.draw_text(text, &style, (x0 + x + MARK_W, y - self.font as i32 / 2)).map_err(&err)?;
        }
        Ok(())
    }

    /// The boxes of the band's entries inside a band at `origin`, `width` px wide: for checks
    /// that the band holds them.
    pub fn band_boxes(&self, origin: (f64, f64), width: u32) -> Vec<Rect> {
        let widths = self.band_widths();
        let (cells, total) = self.band_grid(width);
        let x0 = (width as i32 - total) / 2;
        cells
            .into_iter()
            .enumerate()
            .map(|(i, (row, x))| {
                let left = origin.0 + f64::from(x0 + x);
                let top = origin.1 + f64::from(row as u32 * BAND_ROW);
                Rect::new(left, top, left + f64::from(widths[i] - BAND_GAP), top + f64::from(BAND_ROW))
            })
            .collect()
    }
}

/// The height of the band that holds `legend` across a panel `width` px wide \[px\].
pub fn band_height(legend: &Legend, width: u32) -> u32 {
    let rows = legend.band_grid(width).0.iter().map(|c| c.0 + 1).max().unwrap_or(0);
    rows as u32 * BAND_ROW + 4
}

/// Where the legend goes in the plot area `plot` (backend pixels) of `placer`: the first of
/// `first`, the named places and places along the top and bottom edges whose box is free
/// (see [`Placer::legend`]); the top left relative to the plot area, or `None` when no place
/// is free.
pub fn place(legend: &Legend, placer: &mut Placer, plot: Rect, first: Corner) -> Option<(i32, i32)> {
    let size = legend.size();
    let dim = (plot.width() as u32, plot.height() as u32);
    let mut spots: Vec<(i32, i32)> = vec![first.at(size, dim)];
    spots.extend(Corner::ALL.iter().map(|c| c.at(size, dim)));
    let free_w = dim.0 as i32 - size.0 - 2 * INSET;
    if free_w > 0 {
        let steps = (free_w / 8).max(1);
        for y in [dim.1 as i32 - size.1 - INSET, INSET] {
            spots.extend((0..=steps).map(|k| (INSET + free_w * k / steps, y)));
        }
    }
    let to_rect = |(x, y): (i32, i32)| {
        Rect::new(
            plot.x0 + f64::from(x),
            plot.y0 + f64::from(y),
            plot.x0 + f64::from(x + size.0),
            plot.y0 + f64::from(y + size.1),
        )
    };
    let rect = placer.legend(spots.iter().map(|s| to_rect(*s)))?;
    spots.into_iter().find(|s| to_rect(*s) == rect)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The legend box draws exactly what plotters' series labels draw at the same place.
    #[test]
    fn the_legend_box_is_drawn_as_plotters_draws_it() {
        super::super::register_font().unwrap();
        let entries =
            [("ground truth", RGBColor(200, 200, 200), 5), ("map polyline", RGBColor(26, 26, 26), 2)];
        let theirs = {
            let mut s = String::new();
            {
                let root = SVGBackend::with_string(&mut s, (400, 300)).into_drawing_area();
                let mut chart =
                    ChartBuilder::on(&root).margin(12).build_cartesian_2d(0.0..1.0, 0.0..1.0).unwrap();
                for (text, c, w) in entries {
                    chart
                        .draw_series(LineSeries::new([(0.0, 0.0)], c.stroke_width(w)))
                        .unwrap()
                        .label(text)
                        .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], c.stroke_width(w)));
                }
                chart
                    .configure_series_labels()
                    .position(SeriesLabelPosition::UpperRight)
                    .label_font((FAMILY, 14))
                    .background_style(WHITE.mix(0.85))
                    .border_style(RGBColor(180, 180, 180))
                    .draw()
                    .unwrap();
            }
            s
        };
        let ours = {
            let mut s = String::new();
            {
                let root = SVGBackend::with_string(&mut s, (400, 300)).into_drawing_area();
                let mut chart =
                    ChartBuilder::on(&root).margin(12).build_cartesian_2d(0.0..1.0, 0.0..1.0).unwrap();
                let mut legend = Legend::new(14);
                for (text, c, w) in entries {
                    chart.draw_series(LineSeries::new([(0.0, 0.0)], c.stroke_width(w))).unwrap();
                    legend.push(text, Mark::Line(c, w));
                }
                let area = chart.plotting_area().strip_coord_spec();
                legend.draw(&area, Corner::UpperRight.at(legend.size(), area.dim_in_pixel()), "t").unwrap();
            }
            s
        };
        assert_eq!(ours, theirs);
    }

    #[test]
    fn a_band_packs_its_entries_into_balanced_rows() {
        super::super::register_font().unwrap();
        let mut l = Legend::new(14);
        for t in ["measured |F|", "desired 10 N", "concave corner", "convex corner"] {
            l.push(t, Mark::Line(BLACK, 2));
        }
        assert_eq!(band_height(&l, 2000), BAND_ROW + 4, "one row when wide");
        assert_eq!(band_height(&l, 400), 2 * BAND_ROW + 4, "two rows of two");
        let boxes = l.band_boxes((0.0, 0.0), 400);
        assert_eq!(boxes.len(), 4);
        assert_eq!(boxes[0].y0, boxes[1].y0);
        assert_eq!(boxes[0].x0, boxes[2].x0, "columns are aligned");
        for (i, a) in boxes.iter().enumerate() {
            assert!(a.x0 >= 0.0 && a.x1 <= 400.0, "{a:?}");
            assert!(boxes[i + 1..].iter().all(|b| !a.intersects(b)));
        }
    }
}
