//! Figures drawn with plotters: the normal force of a run against time ([`force_panel`]) and
//! the felt surface, z against x at equal scale ([`surface_panel`]), written as SVG and PNG.
//!
//! The panels are generic over the plotters backend and draw into a caller's area, so that a
//! grid of them (the paper's Table I, [`table1`]: rows = objects, columns = M1 surface, M2
//! surface, M1 force, M2 force) can be composed by splitting one root area.
//! [`write_force_profile`] and [`write_surface_profile`] draw one panel into `STEM.svg` and
//! `STEM.png` ([`SIZE`] pixels), each rendered in memory and written atomically. [`speed`] draws
//! a sweep's speed limits.
//!
//! The layout every panel of both dimensions shares (the 3D figures of [`crate::plot3d`] too):
//! [`panel`] (title band, margin, axis-label areas, ranges, chart and mesh, note, and
//! [`panel::lay_out`]: labels, then the legend inside or in a band above the plot),
//! [`legend`] (entries, size, place, drawing), [`colour_bar`], [`placer`] (label boxes kept
//! off the data and each other; the [`Layout`] each panel returns and the tests check) and
//! [`text`] (the bundled font's raster text and its measures). [`png`] encodes the pixels.
//!
//! Text uses a font the binary carries, never the system's: a subset of DejaVu Sans 2.37
//! (Debian's fonts-dejavu-core, licence in `src/plot/FONT-LICENSE.txt`), registered with
//! plotters as `sans-serif` on first use ([`register_font`]). It was made with fontTools 4.69:
//!
//! ```text
//! pyftsubset /usr/share/fonts/truetype/dejavu/DejaVuSans.ttf \
//!   --unicodes="U+0020-007E,U+00A0-00FF,U+0370-03FF,U+2013-2014,U+2026,U+2212" \
//!   --no-hinting --desubroutinize --legacy-kern --layout-features='' \
//!   --drop-tables+=GSUB,GPOS,GDEF,MATH --output-file=src/plot/DejaVuSans-subset.ttf
//! ```
//!
//! (ASCII, Latin-1 with ° · ± ² µ, Greek with τ α β ψ, en and em dashes, the ellipsis and the
//! minus sign −; no hinting and no OpenType layout, which ab_glyph does not use; the legacy
//! `kern` table, which it does.) SVG text names the family `sans-serif` and is laid out by the
//! viewer; PNG text is rasterised from the bundled font ([`text::TextFix`]), so PNG files are
//! byte-identical across runs and machines.
//!
//! Units on the axes: time in s, force in N, positions in mm.

use crate::error::{Error, Result};
use crate::map::ContourMap;
use crate::map::CornerKind;
use crate::math::Point;
use crate::output::Batch;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

pub mod colour_bar;
pub mod force;
pub mod legend;
pub mod panel;
pub mod placer;
pub mod png;
pub mod speed;
pub mod surface;
pub mod table1;
pub mod text;
pub mod trace;

pub use force::force_panel;
pub use panel::note;
pub use placer::Layout;
pub use png::encode_png;
pub use surface::surface_panel;

/// The bundled font: a subset of DejaVu Sans (see the module documentation).
pub const FONT: &[u8] = include_bytes!("DejaVuSans-subset.ttf");

/// Size of the figures \[px\]: width, height.
pub const SIZE: (u32, u32) = (900, 500);

/// The font family the bundled font is registered as.
pub const FAMILY: &str = "sans-serif";
const FORCE: RGBColor = RGBColor(60, 60, 60);
const DESIRED: RGBColor = RGBColor(255, 127, 14);
const TRUTH: RGBColor = RGBColor(200, 200, 200);
const MAP: RGBColor = RGBColor(26, 26, 26);
const POINT: RGBColor = RGBColor(44, 160, 44);
const PHANTOM: RGBColor = RGBColor(255, 127, 14);
/// The colour of convex corners and edges, in the plots of both dimensions.
pub const CONVEX: RGBColor = RGBColor(214, 39, 40);
/// The colour of concave corners and edges, in the plots of both dimensions.
pub const CONCAVE: RGBColor = RGBColor(31, 119, 180);
/// The colour of notes and reference lines.
pub const NOTE: RGBColor = RGBColor(128, 128, 128);

/// The measured normal force of a run: |F| \[N\] at times `t` \[s\].
///
/// The two vectors pair up by index; extra entries of the longer one are ignored, and pairs
/// with a non-finite number are skipped.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ForceTrace {
    /// Times \[s\], increasing.
    pub t: Vec<f64>,
    /// Measured contact force magnitude at each time \[N\].
    pub force: Vec<f64>,
}

impl ForceTrace {
    /// The finite (t \[s\], |F| \[N\]) pairs.
    pub fn points(&self) -> impl Iterator<Item = (f64, f64)> + Clone + '_ {
        self.t.iter().zip(&self.force).map(|(t, f)| (*t, *f)).filter(|(t, f)| t.is_finite() && f.is_finite())
    }
}

/// The times \[s\] and kinds of a map's corners, for the markers of [`force_panel`].
pub fn corner_times(map: &ContourMap) -> Vec<(f64, CornerKind)> {
    map.discontinuities.iter().map(|d| (d.t, d.kind)).collect()
}

/// Registers the bundled font with plotters as `sans-serif` (once per process; later calls
/// return the first result).
///
/// # Errors
/// [`Error::Plot`] if plotters refuses the font (it does not: a unit test loads it).
pub fn register_font() -> Result<()> {
    static DONE: OnceLock<bool> = OnceLock::new();
    let ok = *DONE.get_or_init(|| plotters::style::register_font(FAMILY, FontStyle::Normal, FONT).is_ok());
    if ok {
        Ok(())
    } else {
        Err(Error::Plot {
            target: "font".into(),
            reason: "the bundled DejaVu Sans subset does not load".into(),
        })
    }
}

/// One figure: panels that can be drawn on any backend.
pub trait Figure {
    /// Draws it into `area`; what each of its panels placed.
    ///
    /// # Errors
    /// [`Error::Plot`] when plotters fails.
    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> Result<Vec<Layout>>;
}

struct ForceFigure<'a> {
    title: &'a str,
    trace: &'a ForceTrace,
    desired: f64,
    corner_times: &'a [(f64, CornerKind)],
}

impl Figure for ForceFigure<'_> {
    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> Result<Vec<Layout>> {
        Ok(vec![force_panel(area, self.title, self.trace, self.desired, self.corner_times)?])
    }
}

struct SurfaceFigure<'a> {
    title: &'a str,
    map: &'a ContourMap,
    truth: Option<&'a [Point]>,
}

impl Figure for SurfaceFigure<'_> {
    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> Result<Vec<Layout>> {
        Ok(vec![surface_panel(area, self.title, self.map, self.truth)?])
    }
}

/// A figure as SVG text of `size` \[px\], and what its panels placed.
///
/// # Errors
/// [`Error::Plot`] when plotters fails.
pub fn svg_and_layouts(fig: &impl Figure, size: (u32, u32)) -> Result<(String, Vec<Layout>)> {
    let err = |e: String| Error::Plot { target: "SVG".into(), reason: e };
    let mut s = String::new();
    let layouts = {
        let root = SVGBackend::with_string(&mut s, size).into_drawing_area();
        root.fill(&WHITE).map_err(|e| err(e.to_string()))?;
        let layouts = fig.draw(&root)?;
        root.present().map_err(|e| err(e.to_string()))?;
        layouts
    };
    Ok((s, layouts))
}

/// A figure as SVG text of `size` \[px\].
///
/// # Errors
/// [`Error::Plot`] when plotters fails.
pub fn svg_of(fig: &impl Figure, size: (u32, u32)) -> Result<String> {
    Ok(svg_and_layouts(fig, size)?.0)
}

/// A figure as PNG bytes of `size` \[px\] (8-bit RGB).
///
/// # Errors
/// [`Error::Plot`] when plotters or the PNG encoder fails.
pub fn png_of(fig: &impl Figure, size: (u32, u32)) -> Result<Vec<u8>> {
    let err = |e: String| Error::Plot { target: "PNG".into(), reason: e };
    let (w, h) = size;
    let mut rgb = vec![0u8; 3 * w as usize * h as usize];
    {
        let backend: BitMapBackend<'_> =
            BitMapBackend::with_buffer_and_format(&mut rgb, size).map_err(|e| err(e.to_string()))?;
        // Text through TextFix: plotters 0.3.7 drops the glyphs' side bearings when it rasterises.
        let root = text::TextFix::new(backend)?.into_drawing_area();
        root.fill(&WHITE).map_err(|e| err(e.to_string()))?;
        fig.draw(&root)?;
        root.present().map_err(|e| err(e.to_string()))?;
    }
    encode_png(&rgb, w, h).map_err(err)
}

/// `stem` with `.ext` appended (not replacing a dot in the stem: `a/run.1` -> `a/run.1.svg`).
fn with_ext(stem: &Path, ext: &str) -> PathBuf {
    let mut s = stem.as_os_str().to_os_string();
    s.push(".");
    s.push(ext);
    PathBuf::from(s)
}

/// Renders a figure of `size` \[px\] to `stem.svg` and `stem.png`, staged in `batch`.
fn write_figure(batch: &mut Batch, stem: &Path, fig: &impl Figure, size: (u32, u32)) -> Result<()> {
    let svg_path = with_ext(stem, "svg");
    let png_path = with_ext(stem, "png");
    let rename = |p: &Path| {
        let target = p.display().to_string();
        move |e: Error| match e {
            Error::Plot { reason, .. } => Error::Plot { target: target.clone(), reason },
            other => other,
        }
    };
    let svg = svg_of(fig, size).map_err(rename(&svg_path))?;
    let png = png_of(fig, size).map_err(rename(&png_path))?;
    batch.write(&svg_path, svg.as_bytes())?;
    batch.write(&png_path, &png)
}

/// The force figure ([`force_panel`]) as SVG text of `size` \[px\].
///
/// # Errors
/// [`Error::Plot`] when plotters fails.
pub fn force_svg(
    title: &str,
    trace: &ForceTrace,
    desired: f64,
    corner_times: &[(f64, CornerKind)],
    size: (u32, u32),
) -> Result<String> {
    svg_of(&ForceFigure { title, trace, desired, corner_times }, size)
}

/// The force figure ([`force_panel`]) as PNG bytes of `size` \[px\].
///
/// # Errors
/// [`Error::Plot`] when plotters or the PNG encoder fails.
pub fn force_png(
    title: &str,
    trace: &ForceTrace,
    desired: f64,
    corner_times: &[(f64, CornerKind)],
    size: (u32, u32),
) -> Result<Vec<u8>> {
    png_of(&ForceFigure { title, trace, desired, corner_times }, size)
}

/// The surface figure ([`surface_panel`]) as SVG text of `size` \[px\].
///
/// # Errors
/// [`Error::Plot`] when plotters fails.
pub fn surface_svg(
    title: &str,
    map: &ContourMap,
    truth: Option<&[Point]>,
    size: (u32, u32),
) -> Result<String> {
    svg_of(&SurfaceFigure { title, map, truth }, size)
}

/// The surface figure ([`surface_panel`]) as PNG bytes of `size` \[px\].
///
/// # Errors
/// [`Error::Plot`] when plotters or the PNG encoder fails.
pub fn surface_png(
    title: &str,
    map: &ContourMap,
    truth: Option<&[Point]>,
    size: (u32, u32),
) -> Result<Vec<u8>> {
    png_of(&SurfaceFigure { title, map, truth }, size)
}

/// What the force figure ([`force_panel`]) of `size` \[px\] places, in pixels.
///
/// # Errors
/// [`Error::Plot`] when plotters fails.
pub fn force_layout(
    title: &str,
    trace: &ForceTrace,
    desired: f64,
    corner_times: &[(f64, CornerKind)],
    size: (u32, u32),
) -> Result<Layout> {
    let (_, mut l) = svg_and_layouts(&ForceFigure { title, trace, desired, corner_times }, size)?;
    Ok(l.remove(0))
}

/// What the surface figure ([`surface_panel`]) of `size` \[px\] places, in pixels.
///
/// # Errors
/// [`Error::Plot`] when plotters fails.
pub fn surface_layout(
    title: &str,
    map: &ContourMap,
    truth: Option<&[Point]>,
    size: (u32, u32),
) -> Result<Layout> {
    let (_, mut l) = svg_and_layouts(&SurfaceFigure { title, map, truth }, size)?;
    Ok(l.remove(0))
}

/// Writes the force figure to `stem.svg` and `stem.png` ([`SIZE`]), SVG first, staged in
/// `batch` (renamed into place when the batch is committed).
///
/// # Errors
/// [`Error::Plot`] when drawing fails, [`Error::Io`] when a file cannot be written.
pub fn write_force_profile(
    batch: &mut Batch,
    stem: &Path,
    title: &str,
    trace: &ForceTrace,
    desired: f64,
    corner_times: &[(f64, CornerKind)],
) -> Result<()> {
    write_figure(batch, stem, &ForceFigure { title, trace, desired, corner_times }, SIZE)
}

/// Writes the surface figure to `stem.svg` and `stem.png` ([`SIZE`]), SVG first, staged in
/// `batch`.
///
/// # Errors
/// [`Error::Plot`] when drawing fails, [`Error::Io`] when a file cannot be written.
pub fn write_surface_profile(
    batch: &mut Batch,
    stem: &Path,
    title: &str,
    map: &ContourMap,
    truth: Option<&[Point]>,
) -> Result<()> {
    write_figure(batch, stem, &SurfaceFigure { title, map, truth }, SIZE)
}

/// Turns a plotters error of the panel `title` into an [`crate::Error::Plot`].
pub fn panel_err<E: std::error::Error + Send + Sync>(
    title: &str,
) -> impl Fn(plotters::drawing::DrawingAreaErrorKind<E>) -> crate::Error + '_ {
    move |e| crate::Error::Plot { target: format!("panel \"{title}\""), reason: e.to_string() }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::export::fixture::{stool_map, stool_truth};

    const PNG_SIGNATURE: [u8; 8] = [0x89, b'P', b'N', b'G', 0x0d, 0x0a, 0x1a, 0x0a];

    fn decode(png: &[u8]) -> image::RgbImage {
        assert_eq!(png[..8], PNG_SIGNATURE);
        image::load_from_memory_with_format(png, image::ImageFormat::Png).expect("PNG decodes").to_rgb8()
    }

    fn trace() -> ForceTrace {
        let t: Vec<f64> = (0..300).map(|i| f64::from(i) * 0.1).collect();
        let force = t.iter().map(|t| 10.0 + (t * 3.0).sin()).collect();
        ForceTrace { t, force }
    }

    fn corners() -> Vec<(f64, CornerKind)> {
        corner_times(&stool_map())
    }

    #[test]
    fn the_font_loads_and_has_the_symbols() {
        use ab_glyph::Font;
        register_font().unwrap();
        let font = ab_glyph::FontRef::try_from_slice(FONT).unwrap();
        for c in "°−·±ταβψ²µ–—… azAZ09|[]".chars() {
            assert_ne!(font.glyph_id(c).0, 0, "no glyph for {c:?}");
        }
        assert_eq!(font.glyph_id('\u{4e00}').0, 0, "a CJK glyph in the subset");
        assert!(FONT.len() < 100 * 1024, "font subset is {} bytes", FONT.len());
    }

    #[test]
    fn force_png_decodes_at_its_size_and_is_deterministic() {
        let a = force_png("stool, m1", &trace(), 10.0, &corners(), SIZE).unwrap();
        let img = decode(&a);
        assert_eq!(img.dimensions(), SIZE);
        let b = force_png("stool, m1", &trace(), 10.0, &corners(), SIZE).unwrap();
        assert_eq!(a, b, "two renders differ");
        // The force line is drawn: some pixels have its colour.
        assert!(img.pixels().any(|p| p.0 == [FORCE.0, FORCE.1, FORCE.2]));
    }

    /// The palette PNG gives back the pixels: exactly with 256 colours or fewer; with more, the
    /// 256 most frequent exactly and each other one as its nearest among them.
    #[test]
    fn encode_png_keeps_the_pixels() {
        let (w, h) = (300u32, 7u32);
        // 256 colours, the first most frequent; then 40 rare ones (one pixel each) at the end.
        let mut rgb = Vec::new();
        for i in 0..(w * h) as usize {
            let c = if i < 256 * 8 { i % 256 } else { 0 };
            rgb.extend_from_slice(&[c as u8, (c * 7) as u8, 255 - c as u8]);
        }
        assert_eq!(decode(&encode_png(&rgb, w, h).unwrap()).into_raw(), rgb, "≤ 256 colours: lossless");
        let n = rgb.len();
        let rare: Vec<[u8; 3]> = (0..40).map(|k| [k as u8, (k * 7) as u8 ^ 1, 255 - k as u8]).collect();
        for (k, c) in rare.iter().enumerate() {
            rgb[n - 3 * (k + 1)..n - 3 * k].copy_from_slice(c);
        }
        let got = decode(&encode_png(&rgb, w, h).unwrap()).into_raw();
        assert_eq!(got[..n - 120], rgb[..n - 120]);
        for (k, c) in rare.iter().enumerate() {
            // Colour k of the palette differs by one in green: the nearest.
            assert_eq!(got[n - 3 * (k + 1)..n - 3 * k], [c[0], c[1] ^ 1, c[2]], "rare colour {k}");
        }
    }

    #[test]
    fn force_svg_is_well_formed_and_deterministic() {
        let a = force_svg("stool, m1 — |F|", &trace(), 10.0, &corners(), SIZE).unwrap();
        let doc = roxmltree::Document::parse(&a).expect("well-formed SVG");
        assert_eq!(doc.root_element().tag_name().name(), "svg");
        assert!(doc.descendants().any(|n| n.is_element() && n.text().map(str::trim) == Some("time t [s]")));
        assert_eq!(a, force_svg("stool, m1 — |F|", &trace(), 10.0, &corners(), SIZE).unwrap());
    }

    #[test]
    fn surface_png_and_svg_render() {
        let m = stool_map();
        let truth = stool_truth();
        let png = surface_png("stool, m1", &m, Some(&truth), SIZE).unwrap();
        assert_eq!(decode(&png).dimensions(), SIZE);
        assert_eq!(png, surface_png("stool, m1", &m, Some(&truth), SIZE).unwrap());
        let svg = surface_svg("stool, m1", &m, Some(&truth), SIZE).unwrap();
        let doc = roxmltree::Document::parse(&svg).expect("well-formed SVG");
        let labels: Vec<_> = doc
            .descendants()
            .filter(|n| n.is_element() && n.tag_name().name() == "text")
            .filter_map(|n| n.text())
            .map(str::trim)
            .filter(|t| t.ends_with('°'))
            .collect();
        assert_eq!(labels, ["89.7°", "90.4°", "90.1°", "89.9°"]);
        assert_eq!(svg, surface_svg("stool, m1", &m, Some(&truth), SIZE).unwrap());
    }

    #[test]
    fn the_surface_plot_has_equal_scale() {
        let body = (SIZE.0, SIZE.1 - 40);
        let (pw, ph) = panel::plot_dim(body, true);
        assert!(pw > 700.0 && ph > 350.0);
        // Checked against plotters' own layout of the same builder settings.
        let mut s = String::new();
        let root = SVGBackend::with_string(&mut s, body).into_drawing_area();
        register_font().unwrap();
        let chart = ChartBuilder::on(&root)
            .margin(12)
            .x_label_area_size(45)
            .y_label_area_size(60)
            .build_cartesian_2d(0.0..1.0, 0.0..1.0)
            .unwrap();
        let (w, h) = chart.plotting_area().dim_in_pixel();
        assert!((f64::from(w) - pw).abs() <= 1.0 && (f64::from(h) - ph).abs() <= 1.0, "{w}x{h} vs {pw}x{ph}");
    }

    #[test]
    fn empty_inputs_render_a_note_instead_of_panicking() {
        let empty = ForceTrace::default();
        let svg = force_svg("empty", &empty, 10.0, &[], SIZE).unwrap();
        assert!(svg.contains("no force samples"));
        decode(&force_png("empty", &empty, f64::NAN, &[(1.0, CornerKind::Convex)], SIZE).unwrap());
        let mut m = stool_map();
        m.polyline.clear();
        m.discontinuities.clear();
        m.samples = None;
        let svg = surface_svg("empty", &m, None, SIZE).unwrap();
        assert!(svg.contains("no surface data"));
        decode(&surface_png("empty", &m, None, SIZE).unwrap());
        // Mismatched lengths and non-finite samples are tolerated.
        let odd = ForceTrace { t: vec![0.0, 1.0, f64::NAN, 3.0], force: vec![1.0, f64::INFINITY, 2.0] };
        decode(&force_png("odd", &odd, 1.0, &[], SIZE).unwrap());
    }

    #[test]
    fn panels_compose_into_a_grid_and_tiny_areas_do_not_panic() {
        // A row of Table I: M1 surface, M2 surface, M1 force, M2 force.
        let m = stool_map();
        let mut s = String::new();
        {
            let root = SVGBackend::with_string(&mut s, (1600, 400)).into_drawing_area();
            let cells = root.split_evenly((1, 4));
            surface_panel(&cells[0], "stool M1", &m, None).unwrap();
            surface_panel(&cells[1], "stool M2", &m, None).unwrap();
            force_panel(&cells[2], "M1 force", &trace(), 10.0, &corners()).unwrap();
            force_panel(&cells[3], "M2 force", &trace(), 10.0, &corners()).unwrap();
            root.present().unwrap();
        }
        roxmltree::Document::parse(&s).unwrap();
        // Too small to lay out: an error or a cramped drawing, never a panic.
        for size in [(60, 40), (1, 1)] {
            let _ = force_png("tiny", &trace(), 10.0, &corners(), size);
            let _ = surface_png("tiny", &m, None, size);
        }
    }

    #[test]
    fn write_makes_svg_and_png_atomically() {
        let d = tempfile::tempdir().unwrap();
        let stem = d.path().join("figs/stool-m1.force");
        let mut batch = Batch::new();
        write_force_profile(&mut batch, &stem, "stool, m1", &trace(), 10.0, &corners()).unwrap();
        assert!(!stem.with_extension("force.svg").exists(), "nothing in place before the commit");
        let paths = batch.commit().unwrap();
        let (svg, png) = (&paths[0], &paths[1]);
        assert_eq!(*svg, d.path().join("figs/stool-m1.force.svg"));
        assert_eq!(*png, d.path().join("figs/stool-m1.force.png"));
        assert_eq!(decode(&std::fs::read(png).unwrap()).dimensions(), SIZE);
        roxmltree::Document::parse(&std::fs::read_to_string(svg).unwrap()).unwrap();
        let mut batch = Batch::new();
        write_surface_profile(
            &mut batch,
            &d.path().join("figs/stool-m1.surface"),
            "stool",
            &stool_map(),
            None,
        )
        .unwrap();
        let paths = batch.commit().unwrap();
        assert!(paths[0].exists() && paths[1].exists());
        let names: Vec<_> =
            std::fs::read_dir(d.path().join("figs")).unwrap().map(|e| e.unwrap().file_name()).collect();
        assert_eq!(names.len(), 4, "temporary files left: {names:?}");
    }
}
