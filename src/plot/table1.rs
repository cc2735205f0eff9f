//! The paper's Table I as one figure: a row per object, four columns — M1 surface profile, M2
//! surface profile, M1 force profile, M2 force profile — drawn with the same panels as the
//! single-run plots, as PNG and SVG.

use super::{force_panel, surface_panel, text::TextFix, ForceTrace, Layout, FAMILY};
use crate::error::{Error, Result};
use crate::map::ContourMap;
use crate::map::CornerKind;
use crate::math::Point;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

/// One method's run of an object.
#[derive(Clone, Debug)]
pub struct Side {
    /// Its map.
    pub map: ContourMap,
    /// Its measured force.
    pub trace: ForceTrace,
    /// The desired force \[N\].
    pub desired: f64,
    /// Its corners' times and kinds.
    pub corner_times: Vec<(f64, CornerKind)>,
}

/// One object: its name, its true surface, and the two methods' runs.
#[derive(Clone, Debug)]
pub struct Row {
    /// The object's name, as the paper calls it.
    pub object: String,
    /// The true surface.
    pub truth: Vec<Point>,
    /// Method 1's run.
    pub m1: Side,
    /// Method 2's run.
    pub m2: Side,
}

/// Size of one panel \[px\].
pub const PANEL: (u32, u32) = (480, 300);
/// Height of the figure's title band \[px\].
const HEADER: u32 = 50;
/// Points per force panel at most (the traces are thinned, keeping peaks).
const TRACE_POINTS: usize = 1200;

/// The figure's size for `rows` objects \[px\].
pub fn size(rows: usize) -> (u32, u32) {
    (4 * PANEL.0, HEADER + rows as u32 * PANEL.1)
}

/// Draws the figure into `root`; what each panel placed, row by row (M1 surface, M2 surface,
/// M1 force, M2 force).
fn draw<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, rows: &[Row]) -> Result<Vec<Layout>> {
    let err = |e: String| Error::Plot { target: "Table I".into(), reason: e };
    root.fill(&WHITE).map_err(|e| err(e.to_string()))?;
    let (header, body) = root.split_vertically(HEADER);
    header
        .draw_text(
            "Table I, reproduced: surface and force profiles of Method 1 (M1) and Method 2 (M2)",
            &TextStyle::from((FAMILY, 26).into_font()).color(&BLACK),
            (16, 12),
        )
        .map_err(|e| err(e.to_string()))?;
    let cells = body.split_evenly((rows.len().max(1), 4));
    let mut layouts = Vec::with_capacity(4 * rows.len());
    for (i, row) in rows.iter().enumerate() {
        let c = &cells[4 * i..4 * i + 4];
        let truth = Some(row.truth.as_slice());
        layouts.push(surface_panel(
            &c[0],
            &format!("M1: Surface Profile of {}", row.object),
            &row.m1.map,
            truth,
        )?);
        layouts.push(surface_panel(
            &c[1],
            &format!("M2: Surface Profile of {}", row.object),
            &row.m2.map,
            truth,
        )?);
        let thin = |s: &Side| thin(&s.trace, TRACE_POINTS);
        layouts.push(force_panel(
            &c[2],
            &format!("M1: Force Profile of {}", row.object),
            &thin(&row.m1),
            row.m1.desired,
            &row.m1.corner_times,
        )?);
        layouts.push(force_panel(
            &c[3],
            &format!("M2: Force Profile of {}", row.object),
            &thin(&row.m2),
            row.m2.desired,
            &row.m2.corner_times,
        )?);
    }
    Ok(layouts)
}

/// What each panel of the figure of `rows` places, in the figure's pixels, row by row (M1
/// surface, M2 surface, M1 force, M2 force): the same layout [`write()`] draws.
///
/// # Errors
/// [`Error::Plot`] when drawing fails.
pub fn layouts(rows: &[Row]) -> Result<Vec<Layout>> {
    let mut svg = String::new();
    let root = SVGBackend::with_string(&mut svg, size(rows.len())).into_drawing_area();
    draw(&root, rows)
}

/// A trace thinned to at most `n` points, keeping each stretch's lowest and highest.
fn thin(t: &ForceTrace, n: usize) -> ForceTrace {
    let len = t.t.len().min(t.force.len());
    if len <= n {
        return t.clone();
    }
    let mut b = super::trace::TraceBuilder::new(1e-9, n / 2);
    for i in 0..len {
        b.push(t.t[i], t.force[i]);
    }
    b.finish()
}

/// Writes the figure of `rows` to `stem.png` and `stem.svg`, staged in `batch`.
///
/// # Errors
/// [`Error::Plot`] when drawing fails, [`Error::Io`] when a file cannot be written.
pub fn write(batch: &mut crate::output::Batch, stem: &Path, rows: &[Row]) -> Result<()> {
    let (w, h) = size(rows.len());
    let err = |p: &Path| {
        let target = p.display().to_string();
        move |e: String| Error::Plot { target: target.clone(), reason: e }
    };
    let png_path = stem.with_extension("png");
    let svg_path = stem.with_extension("svg");
    let mut rgb = vec![0u8; 3 * w as usize * h as usize];
    {
        let backend: BitMapBackend<'_> = BitMapBackend::with_buffer_and_format(&mut rgb, (w, h))
            .map_err(|e| err(&png_path)(e.to_string()))?;
        let root = TextFix::new(backend)?.into_drawing_area();
        draw(&root, rows)?;
        root.present().map_err(|e| err(&png_path)(e.to_string()))?;
    }
    let png = super::encode_png(&rgb, w, h).map_err(err(&png_path))?;
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (w, h)).into_drawing_area();
        draw(&root, rows)?;
        root.present().map_err(|e| err(&svg_path)(e.to_string()))?;
    }
    batch.write(&png_path, &png)?;
    batch.write(&svg_path, svg.as_bytes())
}
