//! Raster text with correct letter spacing: a backend wrapper that draws `sans-serif` text with
//! the bundled font itself, every glyph at its own side bearing and sub-pixel pen position,
//! kerned by the font's `kern` table.
//!
//! plotters 0.3.7 rasterises ab_glyph text by putting each glyph's ink box at the truncated
//! pen position, dropping the glyph's left side bearing: letters then sit 0–2 px off and words
//! read unevenly ("corner" as "comer"). Everything but text goes straight to the wrapped
//! backend; text keeps plotters' layout (anchor, rotation, the vertical placement of
//! `DrawingBackend::draw_text`), so charts lay out exactly as without the wrapper.
//!
//! The same font measures the labels that [`super::placer`] places: [`raster_box`] is the box
//! plotters' text takes on a PNG and an SVG page, [`svg_box`] the box of the hand-written SVG
//! drawings' text (laid out by the viewer in DejaVu Sans or a font of about its widths).

use super::{FAMILY, FONT};
use crate::error::{Error, Result};
use ab_glyph::{Font, FontRef, ScaleFont};
use plotters_backend::text_anchor::{HPos, VPos};
use plotters_backend::{
    BackendColor, BackendCoord, BackendStyle, BackendTextStyle, DrawingBackend, DrawingErrorKind,
};

fn font() -> Option<FontRef<'static>> {
    FontRef::try_from_slice(FONT).ok()
}

/// The ink of `text` in ems of the bundled font, kerned, from the pen's start on the baseline
/// (x right, y down): (left, top, right, bottom); `None` for text without ink (or if the font
/// does not load; a unit test loads it).
pub fn ink_em(text: &str) -> Option<[f64; 4]> {
    let font = font()?;
    let em = f64::from(font.units_per_em().unwrap_or(2048.0));
    let (mut pen, mut prev) = (0.0f64, None);
    let mut ink: Option<[f64; 4]> = None;
    for c in text.chars() {
        let id = font.glyph_id(c);
        if let Some(p) = prev {
            pen += f64::from(font.kern_unscaled(p, id));
        }
        if let Some(o) = font.outline(id) {
            // The bounds' y are up from the baseline, their order as the font has them.
            let (ya, yb) = (f64::from(o.bounds.min.y), f64::from(o.bounds.max.y));
            let b =
                [pen + f64::from(o.bounds.min.x), -ya.max(yb), pen + f64::from(o.bounds.max.x), -ya.min(yb)];
            ink = Some(match ink {
                None => b,
                Some(i) => [i[0].min(b[0]), i[1].min(b[1]), i[2].max(b[2]), i[3].max(b[3])],
            });
        }
        pen += f64::from(font.h_advance_unscaled(id));
        prev = Some(id);
    }
    ink.map(|i| i.map(|v| v / em))
}

/// The font's height from descent to ascent in ems (plotters scales a PNG's text to make it
/// the font size).
fn height_em() -> f64 {
    font().map_or(1.164, |f| f64::from(f.height_unscaled()) / f64::from(f.units_per_em().unwrap_or(2048.0)))
}

/// The box that the ink of `text` of plotters' font size `size` \[px\] takes when drawn with
/// its anchor, the top left, at (0, 0), on a PNG through [`TextFix`] (the font scaled to a
/// descent-to-ascent height of `size`, the baseline `size`/2 under the anchor) and on an SVG
/// page (plotters writes `font-size` `size`/1.24 and `dy` 0.76 em, the viewer puts the baseline
/// there), whichever reaches further, grown by a pixel for antialiasing. An empty box at the
/// anchor for text without ink.
pub fn raster_box(text: &str, size: u32) -> super::placer::Rect {
    let s = f64::from(size);
    let Some(i) = ink_em(text) else { return super::placer::Rect::new(0.0, 0.0, 0.0, 0.0) };
    let (png_em, svg_em) = (s / height_em(), s / 1.24);
    let (png_base, svg_base) = (s / 2.0, 0.76 * svg_em);
    let x0 = (i[0] * png_em).min(i[0] * svg_em);
    let x1 = (i[2] * png_em).max(i[2] * svg_em);
    let y0 = (png_base + i[1] * png_em).min(svg_base + i[1] * svg_em);
    let y1 = (png_base + i[3] * png_em).max(svg_base + i[3] * svg_em);
    super::placer::Rect::new(x0, y0, x1, y1).inflate(1.0)
}

/// The box of the ink of `text` in a hand-written SVG drawing at font size `fs` (its em),
/// starting at `x` on the baseline `y`, grown by a tenth of an em for a viewer's font of other
/// widths than DejaVu Sans (Verdana's, Arial's are close to it).
pub fn svg_box(text: &str, fs: f64, x: f64, y: f64) -> super::placer::Rect {
    match ink_em(text) {
        Some(i) => {
            super::placer::Rect::new(x + i[0] * fs, y + i[1] * fs, x + i[2] * fs * 1.05, y + i[3] * fs)
                .inflate(0.1 * fs)
        }
        None => super::placer::Rect::new(x, y, x, y),
    }
}

/// A drawing backend that draws the bundled font's text itself and passes everything else to
/// `B` (use it around a `BitMapBackend`; vector backends lay text out themselves).
pub struct TextFix<B> {
    inner: B,
    font: FontRef<'static>,
}

impl<B: DrawingBackend> TextFix<B> {
    /// Wraps `inner`.
    ///
    /// # Errors
    /// [`Error::Plot`] if the bundled font does not parse (it does: a unit test loads it).
    pub fn new(inner: B) -> Result<Self> {
        let font = FontRef::try_from_slice(FONT)
            .map_err(|e| Error::Plot { target: "font".into(), reason: format!("bundled font: {e}") })?;
        Ok(TextFix { inner, font })
    }

    /// The wrapped backend.
    pub fn into_inner(self) -> B {
        self.inner
    }
}

impl<B: DrawingBackend> DrawingBackend for TextFix<B> {
    type ErrorType = B::ErrorType;

    fn get_size(&self) -> (u32, u32) {
        self.inner.get_size()
    }

    fn ensure_prepared(&mut self) -> std::result::Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.ensure_prepared()
    }

    fn present(&mut self) -> std::result::Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.present()
    }

    fn draw_pixel(
        &mut self,
        point: BackendCoord,
        color: BackendColor,
    ) -> std::result::Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.draw_pixel(point, color)
    }

    fn draw_line<S: BackendStyle>(
        &mut self,
        from: BackendCoord,
        to: BackendCoord,
        style: &S,
    ) -> std::result::Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.draw_line(from, to, style)
    }

    fn draw_rect<S: BackendStyle>(
        &mut self,
        upper_left: BackendCoord,
        bottom_right: BackendCoord,
        style: &S,
        fill: bool,
    ) -> std::result::Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.draw_rect(upper_left, bottom_right, style, fill)
    }

    fn draw_path<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        path: I,
        style: &S,
    ) -> std::result::Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.draw_path(path, style)
    }

    fn draw_circle<S: BackendStyle>(
        &mut self,
        center: BackendCoord,
        radius: u32,
        style: &S,
        fill: bool,
    ) -> std::result::Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.draw_circle(center, radius, style, fill)
    }

    fn fill_polygon<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        vert: I,
        style: &S,
    ) -> std::result::Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.fill_polygon(vert, style)
    }

    fn estimate_text_size<S: BackendTextStyle>(
        &self,
        text: &str,
        style: &S,
    ) -> std::result::Result<(u32, u32), DrawingErrorKind<Self::ErrorType>> {
        self.inner.estimate_text_size(text, style)
    }

    fn blit_bitmap(
        &mut self,
        pos: BackendCoord,
        size: (u32, u32),
        src: &[u8],
    ) -> std::result::Result<(), DrawingErrorKind<Self::ErrorType>> {
        self.inner.blit_bitmap(pos, size, src)
    }

    fn draw_text<S: BackendTextStyle>(
        &mut self,
        text: &str,
        style: &S,
        pos: BackendCoord,
    ) -> std::result::Result<(), DrawingErrorKind<Self::ErrorType>> {
        if style.family().as_str() != FAMILY {
            return self.inner.draw_text(text, style, pos);
        }
        let color = style.color();
        if color.alpha == 0.0 {
            return Ok(());
        }
        // The anchor arithmetic of plotters-backend's default `draw_text`.
        let ((min_x, min_y), (max_x, max_y)) =
            style.layout_box(text).map_err(|e| DrawingErrorKind::FontError(Box::new(e)))?;
        let (width, height) = (max_x - min_x, max_y - min_y);
        let dx = match style.anchor().h_pos {
            HPos::Left => 0,
            HPos::Right => -width,
            HPos::Center => -width / 2,
        };
        let dy = match style.anchor().v_pos {
            VPos::Top => 0,
            VPos::Center => -height / 2,
            VPos::Bottom => -height,
        };
        let trans = style.transform();
        let (w, h) = self.inner.get_size();
        let size = style.size() as f32;
        let font = self.font.clone();
        let scaled = font.as_scaled(size);
        let mut pen = 0f32;
        let mut prev = None;
        for c in text.chars() {
            let id = scaled.glyph_id(c);
            if let Some(p) = prev {
                pen += scaled.kern(p, id);
            }
            prev = Some(id);
            let glyph = id.with_scale_and_position(size, ab_glyph::point(pen, 0.0));
            pen += scaled.h_advance(id);
            let Some(outline) = font.outline_glyph(glyph) else { continue };
            let bounds = outline.px_bounds();
            let x0 = bounds.min.x as i32;
            // plotters' vertical placement: the ink's top at size/2 + its offset above the baseline.
            let y0 = (size / 2.0 + bounds.min.y) as i32;
            let mut failed = None;
            outline.draw(|x, y, coverage| {
                if failed.is_some() {
                    return;
                }
                let (tx, ty) = trans.transform(x0 + x as i32 + dx - min_x, y0 + y as i32 + dy - min_y);
                let (px, py) = (pos.0 + tx, pos.1 + ty);
                if px >= 0 && px < w as i32 && py >= 0 && py < h as i32 {
                    if let Err(e) = self.inner.draw_pixel((px, py), color.mix(f64::from(coverage))) {
                        failed = Some(e);
                    }
                }
            });
            if let Some(e) = failed {
                return Err(e);
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use plotters::prelude::*;

    /// Every pixel a label inks on a PNG lies in its [`raster_box`].
    #[test]
    fn the_raster_box_holds_the_ink() {
        crate::plot::register_font().unwrap();
        for (text, size) in [("90.0°", 13), ("135.1°", 13), ("25 mm", 11), ("y [mm]", 12), ("gÅ|", 22)] {
            let (w, h) = (200u32, 80u32);
            let mut rgb = vec![255u8; 3 * (w * h) as usize];
            let at = (40, 30);
            {
                let backend = BitMapBackend::with_buffer(&mut rgb, (w, h));
                let root = TextFix::new(backend).unwrap().into_drawing_area();
                let style = TextStyle::from((FAMILY, size).into_font()).color(&BLACK);
                root.draw(&Text::new(text, at, style)).unwrap();
                root.present().unwrap();
            }
            let b = raster_box(text, size).shift(f64::from(at.0), f64::from(at.1));
            let mut inked = 0;
            for (i, p) in rgb.chunks(3).enumerate() {
                if p.iter().any(|c| *c < 250) {
                    inked += 1;
                    let (x, y) = ((i as u32 % w) as f64, (i as u32 / w) as f64);
                    assert!(
                        b.contains_point([x, y]) && b.contains_point([x + 1.0, y + 1.0]),
                        "{text}: ({x}, {y}) outside {b:?}"
                    );
                }
            }
            assert!(inked > 10, "{text}: nothing drawn");
        }
    }

    #[test]
    fn ink_and_boxes_grow_with_the_text() {
        let a = ink_em("9").unwrap();
        let b = ink_em("90.0°").unwrap();
        assert!(b[2] > 3.0 * a[2] && (a[1] - b[1]).abs() < 0.1, "{a:?} {b:?}");
        assert!(ink_em(" ").is_none());
        let s = svg_box("90.0°", 10.0, 5.0, 20.0);
        assert!(s.x0 < 5.0 && s.y1 > 20.0 && s.y0 < 20.0 - 7.0 && s.width() > 25.0, "{s:?}");
    }
}
