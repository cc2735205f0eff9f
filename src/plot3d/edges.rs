//! The edges of a 3D map on a chart (the contour plot's plan view or the surface view's
//! projection): thick lines, red convex and blue concave, each labelled with its dihedral angle
//! where the label covers no data and no other label — beside the edge's middle first, then
//! beside other points of it, then beyond its ends.

use crate::error::Result;
use crate::map::CornerKind;
use crate::plot::legend::{Legend, Mark};
use crate::plot::panel::{panel_err, Chart};
use crate::plot::placer::{along, spread, Placer, Rect};
use crate::plot::text::raster_box;
use crate::plot::{CONCAVE, CONVEX, FAMILY};
use plotters::prelude::*;

/// An edge on a chart: its points in the chart's coordinates \[mm\], kind and dihedral angle \[deg\].
pub type PageEdge = (Vec<(f64, f64)>, CornerKind, f64);

/// Font size of the edges' labels \[px\].
pub const LABEL_FONT: u32 = 13;
/// Stroke width of an edge \[px\].
const WIDTH: u32 = 4;

/// The label of an edge.
pub fn label(dihedral: f64) -> String {
    format!("{dihedral:.1}°")
}

fn colour(kind: CornerKind) -> RGBColor {
    match kind {
        CornerKind::Convex => CONVEX,
        CornerKind::Concave => CONCAVE,
    }
}

/// The legend's entries of the edges: one per kind present, in the order they first appear.
pub fn legend(edges: &[PageEdge], legend: &mut Legend) {
    let mut shown = [false, false];
    for (_, kind, _) in edges.iter().filter(|e| !e.0.is_empty()) {
        let k = usize::from(*kind == CornerKind::Concave);
        if !std::mem::replace(&mut shown[k], true) {
            legend.push(format!("{} edge", kind.as_str()), Mark::Line(colour(*kind), WIDTH));
        }
    }
}

/// The edges as lines of `placer`, in backend pixels.
pub fn block<DB: DrawingBackend>(placer: &mut Placer, chart: &Chart<'_, DB>, edges: &[PageEdge]) {
    for (pts, _, _) in edges {
        placer.line(pts.iter().map(|p| px(chart, *p)), f64::from(WIDTH) / 2.0 + 0.5);
    }
}

/// A chart point in backend pixels.
pub fn px<DB: DrawingBackend>(chart: &Chart<'_, DB>, p: (f64, f64)) -> [f64; 2] {
    let (x, y) = chart.backend_coord(&p);
    [f64::from(x), f64::from(y)]
}

/// Places the edges' labels (after [`block`]): the top left of each label's text, by edge,
/// `None` where it was left out.
pub fn place<DB: DrawingBackend>(
    placer: &mut Placer,
    chart: &Chart<'_, DB>,
    edges: &[PageEdge],
) -> Vec<Option<(i32, i32)>> {
    edges
        .iter()
        .map(|(pts, kind, dihedral)| {
            if pts.is_empty() {
                return None;
            }
            let text = label(*dihedral);
            let b = raster_box(&text, LABEL_FONT);
            let page: Vec<[f64; 2]> = pts.iter().map(|p| px(chart, *p)).collect();
            let mid = page[page.len() / 2];
            // Where it always was first: above right of a convex edge's middle, below right of
            // a concave one's (on a vertical wall the two coincide in plan).
            let legacy = if *kind == CornerKind::Convex { (6.0, -18.0) } else { (6.0, 6.0) };
            let mut candidates = vec![b.shift(mid[0] + legacy.0, mid[1] + legacy.1)];
            candidates.extend(along(&spread(&page, 9), (b.width(), b.height()), 5.0, 0.5, 9, 4));
            let whole =
                candidates.into_iter().map(|r: Rect| b.shift((r.x0 - b.x0).round(), (r.y0 - b.y0).round()));
            placer.label(&text, mid, whole).map(|r| ((r.x0 - b.x0) as i32, (r.y0 - b.y0) as i32))
        })
        .collect()
}

/// Draws the edges and their labels at `at` (text top lefts in backend pixels, by edge).
///
/// # Errors
/// [`crate::Error::Plot`] when plotters fails.
pub fn draw<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    title: &str,
    edges: &[PageEdge],
    at: &[Option<(i32, i32)>],
) -> Result<()> {
    let err = panel_err::<DB::ErrorType>(title);
    for ((pts, kind, dihedral), at) in edges.iter().zip(at).filter(|(e, _)| !e.0.is_empty()) {
        let c = colour(*kind);
        chart.draw_series([PathElement::new(pts.clone(), c.stroke_width(WIDTH))]).map_err(&err)?;
        if let Some(at) = at {
            let anchor = chart.backend_coord(&pts[0]);
            let style = TextStyle::from((FAMILY, LABEL_FONT).into_font()).color(&c);
            let offset = (at.0 - anchor.0, at.1 - anchor.1);
            chart
                .draw_series([EmptyElement::at(pts[0]) + Text::new(label(*dihedral), offset, style)])
                .map_err(&err)?;
        }
    }
    Ok(())
}
