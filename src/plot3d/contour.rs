//! The plan-view contour plot of a 3D map: the explored nodes filled by height (white where
//! unexplored), the contour lines each labelled with its height, the sweep tracks, the edges
//! with their dihedral angles, equal-scale axes in mm and a colour bar of the heights; the
//! labels where they cover no line and no other label, the legend where it covers no data
//! (else in a band above the plot).

use super::edges::{self, PageEdge};
use super::{colour, fraction, has_unexplored, INK, SWEEP};
use crate::error::Result;
use crate::export3d::mesh::{height, node};
use crate::export3d::svg::{height_range, label_vertex};
use crate::map3d::Map3d;
use crate::plot::colour_bar::{colour_bar, BAR_W};
use crate::plot::legend::{Corner, Legend, Mark};
use crate::plot::panel::{self, Axes, Chart, Panel};
use crate::plot::placer::{along, Layout, Placer, Rect};
use crate::plot::text::raster_box;
use crate::plot::FAMILY;
use plotters::coord::Shift;
use plotters::prelude::*;

/// Font size of the contour labels \[px\].
const LABEL_FONT: u32 = 11;

/// A contour line: its level \[m\], the level's index, its points \[mm\].
type Level = (f64, usize, Vec<(f64, f64)>);

/// What the contour plot draws, in mm.
struct Contours<'a> {
    title: &'a str,
    levels: usize,
    range: (f64, f64),
    /// Explored nodes: position \[mm\] and height \[m\].
    nodes: Vec<([f64; 3], f64)>,
    /// Half a cell \[mm\].
    half: (f64, f64),
    /// Contour lines: level \[m\], the level's index, points.
    lines: Vec<Level>,
    tracks: Vec<[(f64, f64); 2]>,
    edges: Vec<PageEdge>,
    unexplored: bool,
}

impl<'a> Contours<'a> {
    fn of(map: &Map3d, title: &'a str) -> Self {
        let h = &map.heightmap;
        let nodes = (0..h.ny)
            .flat_map(|j| (0..h.nx).map(move |i| (i, j)))
            .filter_map(|(i, j)| height(h, i, j).map(|z| (node(h, i, j, z).map(|v| v * 1000.0), z)))
            .collect();
        let mm2 = |p: [f64; 2]| (p[0] * 1000.0, p[1] * 1000.0);
        let lines = map
            .contours
            .iter()
            .enumerate()
            .flat_map(|(k, c)| c.lines.iter().map(move |l| (c.z, k, l.iter().map(|p| mm2(*p)).collect())))
            .collect();
        let tracks = map
            .sweeps
            .iter()
            .filter_map(|s| {
                let (lo, hi) =
                    panel::centred_range(s.polyline.iter().map(|p| p[0]), 0.0, (f64::NAN, f64::NAN), 0.0);
                lo.is_finite().then(|| [mm2([lo, s.y]), mm2([hi, s.y])])
            })
            .collect();
        let edges = map
            .edges
            .iter()
            .map(|e| (e.points.iter().map(|p| mm2([p[0], p[1]])).collect(), e.kind, e.dihedral_deg))
            .collect();
        Contours {
            title,
            levels: map.contours.len(),
            range: height_range(map),
            nodes,
            half: (h.dx.abs() * 500.0, h.dy.abs() * 500.0),
            lines,
            tracks,
            edges,
            unexplored: has_unexplored(map),
        }
    }

    fn points(&self) -> impl Iterator<Item = (f64, f64)> + '_ {
        self.nodes
            .iter()
            .map(|n| (n.0[0], n.0[1]))
            .chain(self.lines.iter().flat_map(|c| c.2.iter().copied()))
            .chain(self.tracks.iter().flatten().copied())
            .chain(self.edges.iter().flat_map(|e| e.0.iter().copied()))
    }

    fn legend(&self) -> Legend {
        let mut l = Legend::new(13);
        if !self.tracks.is_empty() {
            l.push("sweep track", Mark::Line(SWEEP, 1));
        }
        if !self.lines.is_empty() {
            l.push("contour line", Mark::Line(INK, 1));
        }
        edges::legend(&self.edges, &mut l);
        if self.unexplored && !self.nodes.is_empty() {
            l.push("unexplored (white)", Mark::Swatch(WHITE));
        }
        l
    }

    /// The data on the page, the edges' labels and then the contours' labels placed.
    fn placed<DB: DrawingBackend>(&self, chart: &Chart<'_, DB>) -> (Placer, Spots) {
        let px = |p: (f64, f64)| edges::px(chart, p);
        let mut placer = Placer::new(panel::plot_rect(chart).inflate(-2.0), 1.0);
        for (_, _, l) in &self.lines {
            placer.line(l.iter().map(|p| px(*p)), 1.0);
        }
        edges::block(&mut placer, chart, &self.edges);
        // The filled map and the tracks: under the labels, never under the legend.
        for row in self.nodes.chunk_by(|a, b| a.0[1] == b.0[1]) {
            let (first, last) = (row[0].0, row[row.len() - 1].0);
            let a = px((first[0] - self.half.0, first[1] + self.half.1));
            let b = px((last[0] + self.half.0, last[1] - self.half.1));
            placer.fill(Rect::new(a[0], a[1], b[0], b[1]));
        }
        for t in &self.tracks {
            let (a, b) = (px(t[0]), px(t[1]));
            placer.fill(Rect::new(a[0], a[1] - 1.0, b[0], b[1] + 1.0));
        }
        let edges = edges::place(&mut placer, chart, &self.edges);
        let contours = self
            .lines
            .iter()
            .map(|(z, k, l)| {
                if l.is_empty() {
                    return None;
                }
                let text = crate::export3d::level_label_mm(*z);
                let b = raster_box(&text, LABEL_FONT);
                let page: Vec<[f64; 2]> = l.iter().map(|p| px(*p)).collect();
                // Where it always was first: above right of a vertex staggered by level.
                let v = label_vertex(l.len(), *k, self.levels);
                let mut candidates = vec![b.shift(page[v][0] + 3.0, page[v][1] - 12.0)];
                let start = v as f64 / (l.len() - 1).max(1) as f64;
                candidates.extend(along(&page, (b.width(), b.height()), 3.0, start, 16, 3));
                let whole =
                    candidates.into_iter().map(|r| b.shift((r.x0 - b.x0).round(), (r.y0 - b.y0).round()));
                placer.label(&text, page[v], whole).map(|r| ((r.x0 - b.x0) as i32, (r.y0 - b.y0) as i32))
            })
            .collect();
        (placer, Spots { edges, contours })
    }
}

/// Where the labels' texts went (top lefts in backend pixels), by edge and by contour line.
struct Spots {
    edges: Vec<Option<(i32, i32)>>,
    contours: Vec<Option<(i32, i32)>>,
}

impl Panel for Contours<'_> {
    type Spots = Spots;

    fn place<'a, DB: DrawingBackend + 'a>(
        &self,
        area: &'a DrawingArea<DB, Shift>,
    ) -> Result<(Chart<'a, DB>, Placer, Spots)> {
        let xr = panel::centred_range(self.points().map(|p| p.0), 0.04, (0.0, 100.0), 10.0);
        let yr = panel::centred_range(self.points().map(|p| p.1), 0.06, (-50.0, 50.0), 10.0);
        let (xr, yr) = panel::equal_aspect(xr, yr, panel::plot_dim(area.dim_in_pixel(), true));
        let chart = panel::chart(area, self.title, xr, yr, true)?;
        let (placer, spots) = self.placed(&chart);
        Ok((chart, placer, spots))
    }

    fn draw<DB: DrawingBackend>(&self, chart: &mut Chart<'_, DB>, spots: &Spots) -> Result<()> {
        let err = panel::panel_err::<DB::ErrorType>(self.title);
        panel::mesh(chart, self.title, Axes { x: "x [mm]", y: "y [mm]", grid: None, whole_y: false })?;
        let (half, range) = (self.half, self.range);
        chart
            .draw_series(self.nodes.iter().map(|(p, z)| {
                Rectangle::new(
                    [(p[0] - half.0, p[1] - half.1), (p[0] + half.0, p[1] + half.1)],
                    colour(fraction(*z, range)).mix(0.6).filled(),
                )
            }))
            .map_err(&err)?;
        for t in &self.tracks {
            chart
                .draw_series(DashedLineSeries::new(t.iter().copied(), 8, 5, SWEEP.stroke_width(1)))
                .map_err(&err)?;
        }
        if !self.lines.is_empty() {
            chart
                .draw_series(self.lines.iter().map(|l| PathElement::new(l.2.clone(), INK.stroke_width(1))))
                .map_err(&err)?;
            let style = TextStyle::from((FAMILY, LABEL_FONT).into_font()).color(&INK);
            for ((z, _, l), at) in self.lines.iter().zip(&spots.contours) {
                if let (Some(at), Some(p)) = (at, l.first()) {
                    let a = chart.backend_coord(p);
                    let text = Text::new(
                        crate::export3d::level_label_mm(*z),
                        (at.0 - a.0, at.1 - a.1),
                        style.clone(),
                    );
                    chart.draw_series([EmptyElement::at(*p) + text]).map_err(&err)?;
                }
            }
        }
        edges::draw(chart, self.title, &self.edges, &spots.edges)
    }
}

/// Draws the plan-view contour plot into `area`: the explored nodes as cells filled by height
/// (the colour map at 60 % over white, so that the lines show on every height; white where
/// unexplored), the contour lines (dark, thin) labelled with their heights, the sweep tracks
/// (grey dashed), the edges (thick, red convex, blue concave, labelled with their dihedral
/// angle), axes x and y in mm at equal scale, and a colour bar of the heights in mm at the
/// right. Labels go where they cover no line and no other label, the legend where it covers
/// no data (else in a band above the plot). Returns what it placed.
///
/// # Errors
/// [`crate::Error::Plot`] when plotters fails.
pub fn contour_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    title: &str,
    map: &Map3d,
) -> Result<Layout> {
    crate::plot::register_font()?;
    let body = panel::titled(area, title)?;
    let (bw, _) = body.dim_in_pixel();
    let (main, bar) = body.split_horizontally(bw.saturating_sub(BAR_W));
    let c = Contours::of(map, title);
    let note = c.points().next().is_none().then_some("no surface data in this map");
    let layout = panel::lay_out(&main, title, &c, &c.legend(), Corner::UpperRight, note)?;
    let range = (c.range.0 * 1000.0, c.range.1 * 1000.0);
    colour_bar(&bar, title, range, "height z [mm]", colour)?;
    Ok(layout)
}
