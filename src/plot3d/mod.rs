//! Figures of a [`Map3d`], drawn with plotters as PNG and SVG ([`SIZE`] pixels, as the 2D
//! plots): the plan-view contour plot ([`contour_plot`]: the height map filled by height, its
//! contour lines, the sweep tracks and the edges over equal-scale axes in mm, with a colour
//! bar) and a 3D view of the surface ([`surface_view`]: the height-map mesh in an oblique
//! axonometric projection, its cells drawn far to near as quads shaded by height and by a
//! light (grey where seen from below, through the map's open border) and outlined where the
//! cells are large enough on the page, with the edges as thick lines on top and the axes'
//! ticks in mm).
//!
//! plotters draws no shaded 3D meshes, so [`project`] maps world points onto a plain 2D
//! chart: the view turns the world by [`AZIMUTH_DEG`] about z and tilts it by
//! [`ELEVATION_DEG`]. Text uses the bundled font ([`crate::plot::register_font`]); PNG text is
//! rasterised through [`crate::plot::text::TextFix`] and the pixels encoded by
//! [`crate::plot::encode_png`], so both files are byte-identical across runs and machines.

use crate::error::{Error, Result};
use crate::export3d::mesh::{cells, height, node, Cell};
use crate::export3d::svg::{height_colour, height_range, label_vertex};
use crate::map::CornerKind;
use crate::map3d::Map3d;
use crate::output::Batch;
use crate::plot::{note, panel_err, png_of, svg_of, Figure};
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

/// Size of the figures \[px\]: width, height (the 2D plots' [`crate::plot::SIZE`]).
pub const SIZE: (u32, u32) = crate::plot::SIZE;

/// The view's turn about +z \[deg\]: world x runs to the right and toward the viewer, y to the
/// right and away.
pub const AZIMUTH_DEG: f64 = -30.0;
/// The view's elevation above the table \[deg\].
pub const ELEVATION_DEG: f64 = 35.0;

const FAMILY: &str = "sans-serif";
const INK: RGBColor = RGBColor(26, 26, 26);
const SWEEP: RGBColor = RGBColor(150, 150, 150);
const CONVEX: RGBColor = RGBColor(214, 39, 40);
const CONCAVE: RGBColor = RGBColor(31, 119, 180);
const FRAME: RGBColor = RGBColor(120, 120, 120);
const UNDERSIDE: RGBColor = RGBColor(190, 190, 190);

/// An edge on a chart: its points in the chart's coordinates \[mm\], kind and dihedral angle \[deg\].
type PageEdge = (Vec<(f64, f64)>, CornerKind, f64);
/// A ticked axis: its index (0 x, 1 y, 2 z), the fixed coordinates of its line \[mm\], the
/// labels' pixel offset and its name.
type TickAxis<'a> = (usize, [f64; 3], (i32, i32), &'a str);
/// The smallest cell side on the page \[px\] for which the surface view draws the wireframe.
const WIREFRAME_MIN_PX: f64 = 8.0;
/// Width of the colour bar's area \[px\].
const BAR_W: u32 = 120;

/// The plan-view contour plot as (PNG bytes, SVG text) of [`SIZE`].
///
/// # Errors
/// [`Error::Plot`] when plotters or the PNG encoder fails.
pub fn contour_plot(map: &Map3d) -> Result<(Vec<u8>, String)> {
    let title = format!("Contour map: {}", crate::export3d::source_label(map));
    let fig = ContourFigure { title: &title, map };
    Ok((png_of(&fig, SIZE)?, svg_of(&fig, SIZE)?))
}

/// The 3D view of the surface as (PNG bytes, SVG text) of [`SIZE`].
///
/// # Errors
/// [`Error::Plot`] when plotters or the PNG encoder fails.
pub fn surface_view(map: &Map3d) -> Result<(Vec<u8>, String)> {
    let title = format!("Surface: {}", crate::export3d::source_label(map));
    let fig = SurfaceFigure { title: &title, map };
    Ok((png_of(&fig, SIZE)?, svg_of(&fig, SIZE)?))
}

/// Writes both figures into `dir`, staged in `batch`, in this order: `<stem>-contours.png`,
/// `<stem>-contours.svg`, `<stem>-surface3d.png`, `<stem>-surface3d.svg`.
///
/// # Errors
/// [`Error::Plot`] when drawing fails, [`Error::Io`] when a file cannot be written.
pub fn stage_plots(batch: &mut Batch, dir: &Path, stem: &str, map: &Map3d) -> Result<()> {
    for (name, (png, svg)) in [("contours", contour_plot(map)?), ("surface3d", surface_view(map)?)] {
        batch.write(&dir.join(format!("{stem}-{name}.png")), &png)?;
        batch.write(&dir.join(format!("{stem}-{name}.svg")), svg.as_bytes())?;
    }
    Ok(())
}

struct ContourFigure<'a> {
    title: &'a str,
    map: &'a Map3d,
}

impl Figure for ContourFigure<'_> {
    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> Result<()> {
        contour_panel(area, self.title, self.map)
    }
}

struct SurfaceFigure<'a> {
    title: &'a str,
    map: &'a Map3d,
}

impl Figure for SurfaceFigure<'_> {
    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> Result<()> {
        surface_panel(area, self.title, self.map)
    }
}

/// The plotters colour of a height at `t` of the colour range.
fn colour(t: f64) -> RGBColor {
    let [r, g, b] = height_colour(t);
    RGBColor(r, g, b)
}

/// `t` of a height \[m\] in `range` (0.5 when the range is a point).
fn fraction(z: f64, range: (f64, f64)) -> f64 {
    if range.1 > range.0 {
        (z - range.0) / (range.1 - range.0)
    } else {
        0.5
    }
}

/// The range of `v` padded by `pad` of its span each side; `fallback` when empty; a point
/// widened to `min_span`.
fn padded(v: impl Iterator<Item = f64>, pad: f64, fallback: (f64, f64), min_span: f64) -> (f64, f64) {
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

/// Widens the ranges (a, b) so that one unit is as many pixels along both in an area of
/// `dim` \[px\].
fn equal_aspect(a: (f64, f64), b: (f64, f64), dim: (f64, f64)) -> ((f64, f64), (f64, f64)) {
    let scale = ((a.1 - a.0) / dim.0).max((b.1 - b.0) / dim.1);
    let (ca, cb) = ((a.0 + a.1) / 2.0, (b.0 + b.1) / 2.0);
    (
        (ca - scale * dim.0 / 2.0, ca + scale * dim.0 / 2.0),
        (cb - scale * dim.1 / 2.0, cb + scale * dim.1 / 2.0),
    )
}

/// Draws the plan-view contour plot into `area`: the explored nodes as cells filled by height
/// (the colour map at 60 % over white, so that the lines show on every height),
/// the contour lines (dark, thin), the sweep tracks (grey dashed), the edges (thick, red convex,
/// blue concave, labelled with their dihedral angle), axes x and y in mm at equal scale, and a
/// colour bar of the heights in mm at the right.
///
/// # Errors
/// [`Error::Plot`] when plotters fails.
pub fn contour_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    title: &str,
    map: &Map3d,
) -> Result<()> {
    crate::plot::register_font()?;
    let err = panel_err::<DB::ErrorType>(title);
    let body = area.titled(title, (FAMILY, 22)).map_err(&err)?;
    let (bw, _) = body.dim_in_pixel();
    let (main, bar) = body.split_horizontally(bw.saturating_sub(BAR_W));
    let h = &map.heightmap;
    let range = height_range(map);
    let nodes: Vec<([f64; 3], f64)> = (0..h.ny)
        .flat_map(|j| (0..h.nx).map(move |i| (i, j)))
        .filter_map(|(i, j)| height(h, i, j).map(|z| (node(h, i, j, z).map(|v| v * 1000.0), z)))
        .collect();
    let mm2 = |p: [f64; 2]| (p[0] * 1000.0, p[1] * 1000.0);
    let contours: Vec<(f64, Vec<(f64, f64)>)> = map
        .contours
        .iter()
        .flat_map(|c| c.lines.iter().map(|l| (c.z, l.iter().map(|p| mm2(*p)).collect())))
        .collect();
    let tracks: Vec<[(f64, f64); 2]> = map
        .sweeps
        .iter()
        .filter_map(|s| {
            let (lo, hi) = padded(s.polyline.iter().map(|p| p[0]), 0.0, (f64::NAN, f64::NAN), 0.0);
            lo.is_finite().then(|| [mm2([lo, s.y]), mm2([hi, s.y])])
        })
        .collect();
    let edges: Vec<PageEdge> = map
        .edges
        .iter()
        .map(|e| (e.points.iter().map(|p| mm2([p[0], p[1]])).collect(), e.kind, e.dihedral_deg))
        .collect();
    let xs = || {
        nodes
            .iter()
            .map(|n| (n.0[0], n.0[1]))
            .chain(contours.iter().flat_map(|c| c.1.iter().copied()))
            .chain(tracks.iter().flatten().copied())
            .chain(edges.iter().flat_map(|e| e.0.iter().copied()))
    };
    let has_data = xs().next().is_some();
    let half = (h.dx.abs() * 500.0, h.dy.abs() * 500.0);
    let xr = padded(xs().map(|p| p.0), 0.04, (0.0, 100.0), 10.0);
    let yr = padded(xs().map(|p| p.1), 0.06, (-50.0, 50.0), 10.0);
    let (mw, mh) = main.dim_in_pixel();
    let dim = ((f64::from(mw) - 24.0 - 60.0).max(1.0), (f64::from(mh) - 24.0 - 45.0).max(1.0));
    let (xr, yr) = equal_aspect(xr, yr, dim);
    let mut chart = ChartBuilder::on(&main)
        .margin(12)
        .x_label_area_size(45)
        .y_label_area_size(60)
        .build_cartesian_2d(xr.0..xr.1, yr.0..yr.1)
        .map_err(&err)?;
    chart
        .configure_mesh()
        .x_desc("x [mm]")
        .y_desc("y [mm]")
        .label_style((FAMILY, 14))
        .axis_desc_style((FAMILY, 16))
        .disable_mesh()
        .draw()
        .map_err(&err)?;
    chart
        .draw_series(nodes.iter().map(|(p, z)| {
            Rectangle::new(
                [(p[0] - half.0, p[1] - half.1), (p[0] + half.0, p[1] + half.1)],
                colour(fraction(*z, range)).mix(0.6).filled(),
            )
        }))
        .map_err(&err)?;
    if !tracks.is_empty() {
        let mut first = true;
        for t in &tracks {
            let s = chart
                .draw_series(DashedLineSeries::new(t.iter().copied(), 8, 5, SWEEP.stroke_width(1)))
                .map_err(&err)?;
            if std::mem::take(&mut first) {
                s.label("sweep track")
                    .legend(|(x, y)| PathElement::new([(x, y), (x + 20, y)], SWEEP.stroke_width(1)));
            }
        }
    }
    if !contours.is_empty() {
        chart
            .draw_series(contours.iter().map(|l| PathElement::new(l.1.clone(), INK.stroke_width(1))))
            .map_err(&err)?
            .label("contour line")
            .legend(|(x, y)| PathElement::new([(x, y), (x + 20, y)], INK.stroke_width(1)));
        let style = TextStyle::from((FAMILY, 11).into_font()).color(&INK);
        chart
            .draw_series(contours.iter().filter(|l| !l.1.is_empty()).map(|(z, l)| {
                let k = map.contours.iter().position(|c| c.z == *z).unwrap_or(0);
                EmptyElement::at(l[label_vertex(l.len(), k, map.contours.len())])
                    + Text::new(crate::export3d::level_label_mm(*z), (3, -12), style.clone())
            }))
            .map_err(&err)?;
    }
    draw_edges(&mut chart, &edges, &err)?;
    if has_data {
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .label_font((FAMILY, 13))
            .background_style(WHITE.mix(0.85))
            .border_style(RGBColor(180, 180, 180))
            .draw()
            .map_err(&err)?;
    } else {
        note(&chart.plotting_area().strip_coord_spec(), title, "no surface data in this map")?;
    }
    colour_bar(&bar, title, range)
}

/// The edges as thick lines in a chart, red convex and blue concave, each labelled with its
/// dihedral angle at its middle; one legend entry per kind present.
fn draw_edges<DB: DrawingBackend, E: Fn(DrawingAreaErrorKind<DB::ErrorType>) -> Error>(
    chart: &mut ChartContext<
        '_,
        DB,
        Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
    >,
    edges: &[PageEdge],
    err: &E,
) -> Result<()> {
    let mut shown = [false, false];
    for (pts, kind, dihedral) in edges.iter().filter(|e| !e.0.is_empty()) {
        // Labels of a convex edge above it, of a concave one below (on a vertical wall they
        // coincide in plan).
        let (c, k, name, offset) = match kind {
            CornerKind::Convex => (CONVEX, 0, "convex edge", (6, -18)),
            CornerKind::Concave => (CONCAVE, 1, "concave edge", (6, 6)),
        };
        let s = chart.draw_series([PathElement::new(pts.clone(), c.stroke_width(4))]).map_err(err)?;
        if !std::mem::replace(&mut shown[k], true) {
            s.label(name).legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], c.stroke_width(4)));
        }
        let mid = pts[pts.len() / 2];
        let label = format!("{dihedral:.1}°");
        let style = TextStyle::from((FAMILY, 13).into_font()).color(&c);
        chart.draw_series([EmptyElement::at(mid) + Text::new(label, offset, style)]).map_err(err)?;
    }
    Ok(())
}

/// A vertical colour bar of the heights in `range` \[m\], labelled in mm.
fn colour_bar<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    title: &str,
    range: (f64, f64),
) -> Result<()> {
    let err = panel_err::<DB::ErrorType>(title);
    let (z0, z1) = (range.0 * 1000.0, range.1 * 1000.0);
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
        .y_desc("height z [mm]")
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
    crate::export::svg::scale_bar_length(span / 5.0).0
}

/// Draws the 3D view of the height-map surface into `area` (see the module documentation): the
/// table's rectangle under the map with ticks on x, y and z \[mm\], the explored cells as quads
/// far to near, coloured by height and shaded by a light from the upper left, and the edges as
/// thick lines labelled with their dihedral angle.
///
/// # Errors
/// [`Error::Plot`] when plotters fails.
pub fn surface_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    title: &str,
    map: &Map3d,
) -> Result<()> {
    crate::plot::register_font()?;
    let err = panel_err::<DB::ErrorType>(title);
    let body = area.titled(title, (FAMILY, 22)).map_err(&err)?;
    let range = height_range(map);
    let mm = |p: [f64; 3]| p.map(|v| v * 1000.0);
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
    let world = || {
        quads
            .iter()
            .flat_map(|q| q.0.corners.iter().map(|p| mm(*p)))
            .chain(edges.iter().flat_map(|e| e.0.iter().copied()))
    };
    let has_data = world().next().is_some();
    let lo_hi = crate::export3d::bounds(world()).unwrap_or(([0.0, -50.0, 0.0], [100.0, 50.0, 50.0]));
    let (lo, hi) = (lo_hi.0, [lo_hi.1[0], lo_hi.1[1], lo_hi.1[2].max(lo_hi.0[2] + 1.0)]);
    let frame = [[lo[0], lo[1], lo[2]], [hi[0], lo[1], lo[2]], [hi[0], hi[1], lo[2]], [lo[0], hi[1], lo[2]]];
    let z_axis = [[lo[0], hi[1], lo[2]], [lo[0], hi[1], hi[2]]];
    let page: Vec<(f64, f64)> = world().chain(frame).chain(z_axis).map(|p| project(p).0).collect();
    let ur = padded(page.iter().map(|p| p.0), 0.08, (0.0, 1.0), 10.0);
    let vr = padded(page.iter().map(|p| p.1), 0.10, (0.0, 1.0), 10.0);
    let (bw, bh) = body.dim_in_pixel();
    let (ur, vr) = equal_aspect(ur, vr, ((f64::from(bw) - 24.0).max(1.0), (f64::from(bh) - 24.0).max(1.0)));
    let mut chart =
        ChartBuilder::on(&body).margin(12).build_cartesian_2d(ur.0..ur.1, vr.0..vr.1).map_err(&err)?;
    let p2 = |p: [f64; 3]| project(p).0;
    // The table's frame and the axes' ticks, under the surface.
    chart
        .draw_series([PathElement::new(
            frame.iter().chain(&frame[..1]).map(|p| p2(*p)).collect::<Vec<_>>(),
            FRAME.stroke_width(1),
        )])
        .map_err(&err)?;
    chart.draw_series([PathElement::new(z_axis.map(p2).to_vec(), FRAME.stroke_width(1))]).map_err(&err)?;
    ticks(&mut chart, &err, lo, hi)?;
    let light = {
        let l = [-0.4, -0.3, 1.0];
        let n: f64 = l[0] * l[0] + l[1] * l[1] + l[2] * l[2];
        l.map(|c: f64| c / n.sqrt())
    };
    let toward = toward_viewer();
    chart
        .draw_series(quads.iter().map(|(c, _)| {
            let p = c.corners.map(mm);
            let n = crate::export3d::mesh::normal(p[0], p[1], p[2]);
            let lambert = (n[0] * light[0] + n[1] * light[1] + n[2] * light[2]).max(0.0);
            let z = c.corners.iter().map(|q| q[2]).sum::<f64>() / 4.0;
            let facing = n[0] * toward[0] + n[1] * toward[1] + n[2] * toward[2];
            // A face seen from below (through the open border of the map) is grey.
            let base = if facing >= 0.0 { colour(fraction(z, range)) } else { UNDERSIDE };
            let k = 0.55 + 0.45 * lambert;
            let shade = |v: u8| (f64::from(v) * k).round() as u8;
            let fill = RGBColor(shade(base.0), shade(base.1), shade(base.2));
            let pts: Vec<(f64, f64)> = p.iter().map(|q| p2(*q)).collect();
            Polygon::new(pts, fill.filled())
        }))
        .map_err(&err)?;
    // The wireframe over the quads, thin and dark, where the cells are big enough on the page
    // for it not to hide them (WIREFRAME_MIN_PX).
    let px_per_mm = (f64::from(bw) - 24.0).max(1.0) / (ur.1 - ur.0);
    let cell_px = map.heightmap.dx.abs().min(map.heightmap.dy.abs()) * 1000.0 * px_per_mm;
    let wire = if cell_px >= WIREFRAME_MIN_PX { &quads[..] } else { &[] };
    chart
        .draw_series(wire.iter().map(|(c, _)| {
            let pts: Vec<(f64, f64)> = c.corners.iter().chain(&c.corners[..1]).map(|q| p2(mm(*q))).collect();
            PathElement::new(pts, RGBColor(40, 40, 40).mix(0.35).stroke_width(1))
        }))
        .map_err(&err)?;
    let flat: Vec<PageEdge> =
        edges.iter().map(|(pts, k, d)| (pts.iter().map(|p| p2(*p)).collect(), *k, *d)).collect();
    draw_edges(&mut chart, &flat, &err)?;
    if has_data {
        if !flat.is_empty() {
            chart
                .configure_series_labels()
                .position(SeriesLabelPosition::UpperLeft)
                .label_font((FAMILY, 13))
                .background_style(WHITE.mix(0.85))
                .border_style(RGBColor(180, 180, 180))
                .draw()
                .map_err(&err)?;
        }
    } else {
        note(&chart.plotting_area().strip_coord_spec(), title, "no surface data in this map")?;
    }
    Ok(())
}

/// Ticks with labels \[mm\] along the frame's front x edge, its right y edge and the z axis.
fn ticks<DB: DrawingBackend, E: Fn(DrawingAreaErrorKind<DB::ErrorType>) -> Error>(
    chart: &mut ChartContext<
        '_,
        DB,
        Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
    >,
    err: &E,
    lo: [f64; 3],
    hi: [f64; 3],
) -> Result<()> {
    let style = TextStyle::from((FAMILY, 12).into_font()).color(&FRAME);
    // (axis, the fixed coordinates of the tick line, the label's pixel offset, the axis name).
    let axes: [TickAxis<'_>; 3] = [
        (0, [0.0, lo[1], lo[2]], (-12, 6), "x [mm]"),
        (1, [hi[0], 0.0, lo[2]], (6, 2), "y [mm]"),
        (2, [lo[0], hi[1], 0.0], (-40, -6), "z [mm]"),
    ];
    for (axis, base, offset, name) in axes {
        let step = tick_step(hi[axis] - lo[axis]);
        let first = (lo[axis] / step).ceil() as i64;
        let last = (hi[axis] / step).floor() as i64;
        for k in first..=last {
            let mut p = base;
            p[axis] = k as f64 * step;
            let label = crate::export::fixed(p[axis], if step >= 1.0 { 0 } else { 1 });
            chart
                .draw_series([EmptyElement::at(project(p).0)
                    + Circle::new((0, 0), 2, FRAME.filled())
                    + Text::new(label, offset, style.clone())])
                .map_err(err)?;
        }
        let mut end = base;
        end[axis] = hi[axis];
        let (dx, dy) = if axis == 2 { (offset.0 + 20, offset.1 - 16) } else { (offset.0, offset.1 + 16) };
        chart
            .draw_series([
                EmptyElement::at(project(end).0) + Text::new(name.to_string(), (dx, dy), style.clone())
            ])
            .map_err(err)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::export3d::fixture::{box_map, empty_map};

    fn decode(png: &[u8]) -> image::RgbImage {
        image::load_from_memory_with_format(png, image::ImageFormat::Png).expect("PNG decodes").to_rgb8()
    }

    #[test]
    fn both_figures_render_at_their_size_deterministically() {
        let m = box_map();
        for f in [contour_plot, surface_view] {
            let (png, svg) = f(&m).unwrap();
            let img = decode(&png);
            assert_eq!(img.dimensions(), SIZE);
            roxmltree::Document::parse(&svg).expect("well-formed SVG");
            let again = f(&m).unwrap();
            assert_eq!(png, again.0);
            assert_eq!(svg, again.1);
            // The convex edges are drawn in their colour.
            assert!(img.pixels().any(|p| p.0 == [CONVEX.0, CONVEX.1, CONVEX.2]));
            let labels: Vec<String> = roxmltree::Document::parse(&svg)
                .unwrap()
                .descendants()
                .filter(|n| n.tag_name().name() == "text")
                .filter_map(|n| n.text().map(|t| t.trim().to_string()))
                .filter(|t| t.ends_with('°'))
                .collect();
            assert_eq!(labels, ["90.0°", "90.5°", "91.0°", "91.5°"]);
        }
    }

    #[test]
    fn the_top_colour_fills_the_contour_plot() {
        let (png, _) = contour_plot(&box_map()).unwrap();
        let img = decode(&png);
        // The top's colour at 60 % over white.
        let top = height_colour(1.0).map(|c| (0.6 * f64::from(c) + 0.4 * 255.0).round() as u8);
        let near = |p: &image::Rgb<u8>| (0..3).all(|k| (i32::from(p.0[k]) - i32::from(top[k])).abs() <= 2);
        assert!(img.pixels().filter(|p| near(p)).count() > 1000);
    }

    #[test]
    fn empty_maps_render_a_note() {
        let m = empty_map();
        for f in [contour_plot, surface_view] {
            let (png, svg) = f(&m).unwrap();
            assert_eq!(decode(&png).dimensions(), SIZE);
            assert!(svg.contains("no surface data in this map"));
        }
    }

    #[test]
    fn the_projection_puts_z_up_and_y_behind() {
        let ((_, v0), d0) = project([0.0, 0.0, 0.0]);
        let ((_, v1), _) = project([0.0, 0.0, 10.0]);
        let (_, d2) = project([0.0, 10.0, 0.0]);
        assert!(v1 > v0);
        assert!(d2 > d0, "a point further along y is further away");
        // x runs to the right.
        assert!(project([10.0, 0.0, 0.0]).0 .0 > 0.0);
        // The viewer is toward decreasing depth, above the table.
        let t = toward_viewer();
        let ((_, _), d3) = project(t);
        assert!(d3 < d0 && t[2] > 0.0);
        assert!((t.iter().map(|c| c * c).sum::<f64>() - 1.0).abs() < 1e-12);
    }

    #[test]
    fn stage_plots_writes_four_files() {
        let d = tempfile::tempdir().unwrap();
        let mut b = Batch::new();
        stage_plots(&mut b, d.path(), "stool3d-m3", &box_map()).unwrap();
        let paths = b.commit().unwrap();
        let names: Vec<String> =
            paths.iter().map(|p| p.file_name().unwrap().to_string_lossy().into_owned()).collect();
        assert_eq!(
            names,
            [
                "stool3d-m3-contours.png",
                "stool3d-m3-contours.svg",
                "stool3d-m3-surface3d.png",
                "stool3d-m3-surface3d.svg"
            ]
        );
    }
}
