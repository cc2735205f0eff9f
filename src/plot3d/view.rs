//! The 3D view of a map's height-map surface: an oblique axonometric projection ([`project`])
//! of the table's frame with ticks on x, y and z \[mm\], the explored cells as quads drawn far
//! to near, coloured by height and shaded by a light from the upper left (grey where seen from
//! below), a wireframe where the cells are large on the page, and the edges with their dihedral
//! angles on top; labels where they cover no line, mark or other label, the legend where it
//! covers none of the surface (else in a band above the view).

use super::edges::{self, PageEdge};
use super::{colour, fraction, has_unexplored, AZIMUTH_DEG, ELEVATION_DEG, FRAME, UNDERSIDE};
use crate::error::Result;
use crate::export3d::mesh::{cells, Cell};
use crate::export3d::svg::height_range;
use crate::map::CornerKind;
use crate::map3d::Map3d;
use crate::plot::legend::{Corner, Legend, Mark};
use crate::plot::panel::{self, Chart, Panel};
use crate::plot::placer::{around, Compass, Layout, Placer, Rect};
use crate::plot::text::raster_box;
use crate::plot::FAMILY;
use plotters::coord::Shift;
use plotters::prelude::*;

/// The smallest cell side on the page \[px\] for which the surface view draws the wireframe.
const WIREFRAME_MIN_PX: f64 = 8.0;
/// Font size of the ticks' labels and the axes' names \[px\].
const TICK_FONT: u32 = 12;

/// The view of world point `p` \[mm\]: (u, v) on the page (v up) and its depth (larger is
/// farther from the viewer).
pub fn project(p: [f64; 3]) -> ((f64, f64), f64) {
    let (a, e) = (AZIMUTH_DEG.to_radians(), ELEVATION_DEG.to_radians());
    let x1 = p[0] * a.cos() - p[1] * a.sin();
    let y1 = p[0] * a.sin() + p[1] * a.cos();
    ((x1, p[2] * e.cos() + y1 * e.sin()), y1 * e.cos() - p[2] * e.sin())
}

/// The unit vector from the surface toward the viewer (minus the gradient of [`project`]'s
/// depth).
pub fn toward_viewer() -> [f64; 3] {
    let (a, e) = (AZIMUTH_DEG.to_radians(), ELEVATION_DEG.to_radians());
    [-a.sin() * e.cos(), -a.cos() * e.cos(), e.sin()]
}

/// A tick spacing of 1, 2 or 5 × 10^k close to `span` / 5.
fn tick_step(span: f64) -> f64 {
    crate::export::drawing::svg::scale_bar_length(span / 5.0).0
}

fn mm(p: [f64; 3]) -> [f64; 3] {
    p.map(|v| v * 1000.0)
}

fn p2(p: [f64; 3]) -> (f64, f64) {
    project(p).0
}

/// A text on the view: what it reads, the world point it is anchored at \[mm\], its legacy
/// offset \[px\] and the direction to try first after it.
type Anchored = (String, [f64; 3], (f64, f64), Compass);

/// What the view draws, in world mm.
struct View<'a> {
    title: &'a str,
    /// Cells far to near, with their fill colours.
    quads: Vec<(Cell, RGBColor)>,
    edges: Vec<(Vec<[f64; 3]>, CornerKind, f64)>,
    lo: [f64; 3],
    hi: [f64; 3],
    /// The smaller side of a cell \[mm\].
    cell_mm: f64,
    unexplored: bool,
}

impl<'a> View<'a> {
    fn of(map: &Map3d, title: &'a str) -> Self {
        let range = height_range(map);
        let mut quads: Vec<(Cell, f64)> = cells(&map.heightmap)
            .into_iter()
            .map(|c| (c, c.corners.iter().map(|p| project(mm(*p)).1).sum::<f64>() / 4.0))
            .collect();
        // Far to near (painter's order); the sort is stable, so ties keep row-major order.
        quads.sort_by(|a, b| b.1.total_cmp(&a.1));
        let edges: Vec<(Vec<[f64; 3]>, CornerKind, f64)> = map
            .edges
            .iter()
            .map(|e| (e.points.iter().map(|p| mm(*p)).collect(), e.kind, e.dihedral_deg))
            .collect();
        let world = quads
            .iter()
            .flat_map(|q| q.0.corners.iter().map(|p| mm(*p)))
            .chain(edges.iter().flat_map(|e| e.0.iter().copied()));
        let (lo, hi) = crate::export3d::bounds(world).unwrap_or(([0.0, -50.0, 0.0], [100.0, 50.0, 50.0]));
        let hi = [hi[0], hi[1], hi[2].max(lo[2] + 1.0)];
        let quads = quads.into_iter().map(|(c, _)| (c, shade(&c, range))).collect();
        View {
            title,
            quads,
            edges,
            lo,
            hi,
            cell_mm: map.heightmap.dx.abs().min(map.heightmap.dy.abs()) * 1000.0,
            unexplored: has_unexplored(map),
        }
    }

    fn has_data(&self) -> bool {
        !self.quads.is_empty() || self.edges.iter().any(|e| !e.0.is_empty())
    }

    /// The table's frame (closed) and the z axis, in world mm.
    fn frame(&self) -> ([[f64; 3]; 5], [[f64; 3]; 2]) {
        let (lo, hi) = (self.lo, self.hi);
        let f = [[lo[0], lo[1], lo[2]], [hi[0], lo[1], lo[2]], [hi[0], hi[1], lo[2]], [lo[0], hi[1], lo[2]]];
        ([f[0], f[1], f[2], f[3], f[0]], [[lo[0], hi[1], lo[2]], [lo[0], hi[1], hi[2]]])
    }

    fn flat_edges(&self) -> Vec<PageEdge> {
        self.edges.iter().map(|(pts, k, d)| (pts.iter().map(|p| p2(*p)).collect(), *k, *d)).collect()
    }

    fn legend(&self) -> Legend {
        let mut l = Legend::new(13);
        edges::legend(&self.flat_edges(), &mut l);
        if self.unexplored && !self.quads.is_empty() {
            l.push("unexplored (white)", Mark::Swatch(WHITE));
        }
        let toward = super::toward_viewer();
        if self.quads.iter().any(|(c, _)| facing(c, toward) < 0.0) {
            l.push("seen from below (grey)", Mark::Swatch(UNDERSIDE));
        }
        l
    }

    /// The ticks (a dot and its label each) and then the axes' names.
    fn ticks(&self) -> (Vec<Anchored>, Vec<Anchored>) {
        let (lo, hi) = (self.lo, self.hi);
        // (axis, the fixed coordinates of the tick line, the label's offset, the axis name).
        let axes = [
            (0, [0.0, lo[1], lo[2]], (-12.0, 6.0), "x [mm]", Compass::SW),
            (1, [hi[0], 0.0, lo[2]], (6.0, 2.0), "y [mm]", Compass::E),
            (2, [lo[0], hi[1], 0.0], (-40.0, -6.0), "z [mm]", Compass::W),
        ];
        let (mut ticks, mut names) = (Vec::new(), Vec::new());
        for (axis, base, offset, name, dir) in axes {
            let step = tick_step(hi[axis] - lo[axis]);
            for k in (lo[axis] / step).ceil() as i64..=(hi[axis] / step).floor() as i64 {
                let mut p = base;
                p[axis] = k as f64 * step;
                ticks.push((crate::export::fixed(p[axis], if step >= 1.0 { 0 } else { 1 }), p, offset, dir));
            }
            let mut end = base;
            end[axis] = hi[axis];
            let at = if axis == 2 { (offset.0 + 20.0, offset.1 - 16.0) } else { (offset.0, offset.1 + 16.0) };
            names.push((name.to_string(), end, at, if axis == 2 { Compass::N } else { dir }));
        }
        (ticks, names)
    }
}

/// How much a cell faces the viewer (negative: seen from below).
fn facing(c: &Cell, toward: [f64; 3]) -> f64 {
    let p = c.corners.map(mm);
    let n = crate::export3d::mesh::normal(p[0], p[1], p[2]);
    n[0] * toward[0] + n[1] * toward[1] + n[2] * toward[2]
}

/// A cell's fill: its height's colour (grey seen from below) shaded by a light from the upper
/// left.
fn shade(c: &Cell, range: (f64, f64)) -> RGBColor {
    let light = {
        let l = [-0.4, -0.3, 1.0];
        let n: f64 = l[0] * l[0] + l[1] * l[1] + l[2] * l[2];
        l.map(|c: f64| c / n.sqrt())
    };
    let p = c.corners.map(mm);
    let n = crate::export3d::mesh::normal(p[0], p[1], p[2]);
    let lambert = (n[0] * light[0] + n[1] * light[1] + n[2] * light[2]).max(0.0);
    let z = c.corners.iter().map(|q| q[2]).sum::<f64>() / 4.0;
    // A face seen from below (through the open border of the map) is grey.
    let base = if facing(c, super::toward_viewer()) >= 0.0 { colour(fraction(z, range)) } else { UNDERSIDE };
    let k = 0.55 + 0.45 * lambert;
    let s = |v: u8| (f64::from(v) * k).round() as u8;
    RGBColor(s(base.0), s(base.1), s(base.2))
}

/// Where the texts went (top lefts in backend pixels): ticks, axes' names, edges.
struct Spots {
    ticks: Vec<Option<(i32, i32)>>,
    names: Vec<Option<(i32, i32)>>,
    edges: Vec<Option<(i32, i32)>>,
}

/// Places the texts `items` (after the data): the legacy offset first, then around the anchor
/// on `rings` rings.
fn place_texts<DB: DrawingBackend>(
    placer: &mut Placer,
    chart: &Chart<'_, DB>,
    items: &[Anchored],
    rings: usize,
) -> Vec<Option<(i32, i32)>> {
    items
        .iter()
        .map(|(text, p, legacy, dir)| {
            let b = raster_box(text, TICK_FONT);
            let a = edges::px(chart, p2(*p));
            let mut candidates = vec![b.shift(a[0] + legacy.0, a[1] + legacy.1)];
            candidates.extend(around(a, (b.width(), b.height()), 4.0, *dir, rings));
            let whole = candidates.into_iter().map(|r| b.shift((r.x0 - b.x0).round(), (r.y0 - b.y0).round()));
            placer.label(text, a, whole).map(|r| ((r.x0 - b.x0) as i32, (r.y0 - b.y0) as i32))
        })
        .collect()
}

impl Panel for View<'_> {
    type Spots = Spots;

    fn place<'a, DB: DrawingBackend + 'a>(
        &self,
        area: &'a DrawingArea<DB, Shift>,
    ) -> Result<(Chart<'a, DB>, Placer, Spots)> {
        let (frame, z_axis) = self.frame();
        let world = self
            .quads
            .iter()
            .flat_map(|q| q.0.corners.iter().map(|p| mm(*p)))
            .chain(self.edges.iter().flat_map(|e| e.0.iter().copied()));
        let page: Vec<(f64, f64)> = world.chain(frame).chain(z_axis).map(p2).collect();
        let ur = panel::centred_range(page.iter().map(|p| p.0), 0.08, (0.0, 1.0), 10.0);
        let vr = panel::centred_range(page.iter().map(|p| p.1), 0.10, (0.0, 1.0), 10.0);
        let (ur, vr) = panel::equal_aspect(ur, vr, panel::plot_dim(area.dim_in_pixel(), false));
        let chart = panel::chart(area, self.title, ur, vr, false)?;
        let px = |p: [f64; 3]| edges::px(&chart, p2(p));
        let mut placer = Placer::new(panel::plot_rect(&chart).inflate(-2.0), 1.0);
        placer.line(frame.iter().map(|p| px(*p)), 1.0);
        placer.line(z_axis.iter().map(|p| px(*p)), 1.0);
        let flat = self.flat_edges();
        edges::block(&mut placer, &chart, &flat);
        let (ticks, names) = self.ticks();
        for (_, p, _, _) in &ticks {
            placer.obstacle(Rect::around(px(*p), 3.0));
        }
        for (c, _) in &self.quads {
            let pts = c.corners.map(|q| px(mm(q)));
            placer.fill(Rect::bounding(pts).unwrap_or(Rect::around(pts[0], 0.0)));
        }
        let ticks = place_texts(&mut placer, &chart, &ticks, 1);
        let names = place_texts(&mut placer, &chart, &names, 3);
        let edges = edges::place(&mut placer, &chart, &flat);
        Ok((chart, placer, Spots { ticks, names, edges }))
    }

    fn draw<DB: DrawingBackend>(&self, chart: &mut Chart<'_, DB>, spots: &Spots) -> Result<()> {
        let err = panel::panel_err::<DB::ErrorType>(self.title);
        let (frame, z_axis) = self.frame();
        // The table's frame and the axes' ticks, under the surface.
        chart.draw_series([PathElement::new(frame.map(p2).to_vec(), FRAME.stroke_width(1))]).map_err(&err)?;
        chart
            .draw_series([PathElement::new(z_axis.map(p2).to_vec(), FRAME.stroke_width(1))])
            .map_err(&err)?;
        let style = TextStyle::from((FAMILY, TICK_FONT).into_font()).color(&FRAME);
        let (ticks, names) = self.ticks();
        for (i, (text, p, _, _)) in ticks.iter().chain(&names).enumerate() {
            let a = chart.backend_coord(&p2(*p));
            let tick = i < ticks.len();
            let at = if tick { spots.ticks[i] } else { spots.names[i - ticks.len()] };
            let dot =
                EmptyElement::at(p2(*p)) + Circle::new((0, 0), if tick { 2 } else { 0 }, FRAME.filled());
            match at {
                Some(at) => chart
                    .draw_series([dot + Text::new(text.clone(), (at.0 - a.0, at.1 - a.1), style.clone())])
                    .map_err(&err)?,
                None => chart.draw_series([dot]).map_err(&err)?,
            };
        }
        chart
            .draw_series(
                self.quads
                    .iter()
                    .map(|(c, fill)| Polygon::new(c.corners.map(|q| p2(mm(q))).to_vec(), fill.filled())),
            )
            .map_err(&err)?;
        // The wireframe over the quads, thin and dark, where the cells are big enough on the page
        // for it not to hide them (WIREFRAME_MIN_PX).
        let plot = panel::plot_rect(chart);
        let (x0, x1) = (chart.as_coord_spec().get_x_range().start, chart.as_coord_spec().get_x_range().end);
        let cell_px = self.cell_mm * plot.width() / (x1 - x0);
        let wire = if cell_px >= WIREFRAME_MIN_PX { &self.quads[..] } else { &[] };
        chart
            .draw_series(wire.iter().map(|(c, _)| {
                let pts: Vec<(f64, f64)> =
                    c.corners.iter().chain(&c.corners[..1]).map(|q| p2(mm(*q))).collect();
                PathElement::new(pts, RGBColor(40, 40, 40).mix(0.35).stroke_width(1))
            }))
            .map_err(&err)?;
        edges::draw(chart, self.title, &self.flat_edges(), &spots.edges)
    }
}

/// Draws the 3D view of the height-map surface into `area` (see the module documentation).
/// Returns what it placed.
///
/// # Errors
/// [`crate::Error::Plot`] when plotters fails.
pub fn surface_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    title: &str,
    map: &Map3d,
) -> Result<Layout> {
    crate::plot::register_font()?;
    let body = panel::titled(area, title)?;
    let v = View::of(map, title);
    let note = (!v.has_data()).then_some("no surface data in this map");
    panel::lay_out(&body, title, &v, &v.legend(), Corner::UpperLeft, note)
}
