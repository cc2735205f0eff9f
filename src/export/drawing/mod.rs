//! The drawing primitives that the 2D exports ([`crate::export::svg`], [`crate::export::dxf`])
//! and the 3D ones ([`crate::export3d::svg`], [`crate::export3d::dxf`]) share: one source for
//! both dimensions, the few differences given as parameters (the way parry shares its code
//! between 2D and 3D).
//!
//! - [`dxf`]: the DXF R12 ASCII writer — header, tables (line type, layers, text style),
//!   blocks, entities (polylines, points, texts) in 2D or 3D.
//! - [`svg`]: SVG text — numbers, escaping, path data, the font family, scale-bar lengths.
//! - [`frame`]: the SVG document frame around a drawing — the viewBox and sizes, the document
//!   header, the title and subtitle, the scale bar, the legend box, the empty-drawing note.
//!
//! Where labels go inside a drawing is [`crate::plot::placer`]'s work, shared with the plots.

pub mod dxf;
pub mod frame;
pub mod svg;

/// The bounds (lo, hi) of the points whose coordinates are all finite, or `None` when there
/// is none: of 2D points for the 2D drawings, of 3D points for the 3D ones.
pub fn bounds<const N: usize>(points: impl Iterator<Item = [f64; N]>) -> Option<([f64; N], [f64; N])> {
    let (mut lo, mut hi) = ([f64::INFINITY; N], [f64::NEG_INFINITY; N]);
    let mut any = false;
    for p in points.filter(|p| p.iter().all(|v| v.is_finite())) {
        any = true;
        for k in 0..N {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    any.then_some((lo, hi))
}
