//! Figures drawn with plotters: the normal force of a run against time ([`force_panel`]) and
//! the felt surface, z against x at equal scale ([`surface_panel`]), written as SVG and PNG.
//!
//! The panels are generic over the plotters backend and draw into a caller's area, so that a
//! grid of them (the paper's Table I: rows = objects, columns = M1 surface, M2 surface, M1
//! force, M2 force) can be composed by splitting one root area. [`write_force_profile`] and
//! [`write_surface_profile`] draw one panel into `STEM.svg` and `STEM.png` ([`SIZE`] pixels),
//! each rendered in memory and written atomically. [`speed`] draws a sweep's speed limits.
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

pub mod speed;
pub mod table1;
pub mod text;
pub mod trace;

/// The bundled font: a subset of DejaVu Sans (see the module documentation).
pub const FONT: &[u8] = include_bytes!("DejaVuSans-subset.ttf");

/// Size of the figures \[px\]: width, height.
pub const SIZE: (u32, u32) = (900, 500);

const FAMILY: &str = "sans-serif";
const FORCE: RGBColor = RGBColor(60, 60, 60);
const DESIRED: RGBColor = RGBColor(255, 127, 14);
const TRUTH: RGBColor = RGBColor(200, 200, 200);
const MAP: RGBColor = RGBColor(26, 26, 26);
const POINT: RGBColor = RGBColor(44, 160, 44);
const PHANTOM: RGBColor = RGBColor(255, 127, 14);
const CONVEX: RGBColor = RGBColor(214, 39, 40);
const CONCAVE: RGBColor = RGBColor(31, 119, 180);
const NOTE: RGBColor = RGBColor(128, 128, 128);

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

/// Turns a plotters error of the panel `title` into an [`Error::Plot`].
pub(crate) fn panel_err<E: std::error::Error + Send + Sync>(
    title: &str,
) -> impl Fn(DrawingAreaErrorKind<E>) -> Error + '_ {
    move |e| Error::Plot { target: format!("panel \"{title}\""), reason: e.to_string() }
}

/// The range of `v` padded by `pad` of its span on each side, or `fallback` when empty.
fn padded_range(v: impl Iterator<Item = f64>, pad: f64, fallback: (f64, f64)) -> (f64, f64) {
    let (lo, hi) = v
        .filter(|x| x.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| (a.min(x), b.max(x)));
    if !lo.is_finite() {
        return fallback;
    }
    let span = hi - lo;
    if span <= 0.0 {
        let h = if lo == 0.0 { 0.5 } else { lo.abs() * 0.05 };
        return (lo - h, hi + h);
    }
    (lo - pad * span, hi + pad * span)
}

/// Draws a note in the middle of an area (for panels without data).
pub(crate) fn note<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, title: &str, text: &str) -> Result<()> {
    let (w, h) = area.dim_in_pixel();
    let style =
        TextStyle::from((FAMILY, 18).into_font()).color(&NOTE).pos(plotters::style::text_anchor::Pos::new(
            plotters::style::text_anchor::HPos::Center,
            plotters::style::text_anchor::VPos::Center,
        ));
    area.draw_text(text, &style, (w as i32 / 2, h as i32 / 2)).map_err(panel_err(title))
}

/// Draws the normal force against time into `area`: the measured |F| \[N\], a dashed line at
/// the `desired` force \[N\], and a vertical line at each corner time \[s\] (red convex, blue
/// concave), with axis labels in s and N.
///
/// A trace without finite samples gives an empty panel with a note.
///
/// # Errors
/// [`Error::Plot`] when plotters fails (a backend error, or an area too small to lay out).
pub fn force_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    title: &str,
    trace: &ForceTrace,
    desired: f64,
    corner_times: &[(f64, CornerKind)],
) -> Result<()> {
    register_font()?;
    let err = panel_err::<DB::ErrorType>(title);
    let body = area.titled(title, (FAMILY, 22)).map_err(&err)?;
    let has_data = trace.points().next().is_some();
    let (t0, t1) = padded_range(trace.points().map(|p| p.0), 0.0, (0.0, 1.0));
    let fmax = trace.points().map(|p| p.1).chain(desired.is_finite().then_some(desired)).fold(0.0, f64::max);
    let fmax = if fmax > 0.0 { fmax * 1.15 } else { 1.0 };
    let mut chart = ChartBuilder::on(&body)
        .margin(12)
        .x_label_area_size(45)
        .y_label_area_size(60)
        .build_cartesian_2d(t0..t1, 0.0..fmax)
        .map_err(&err)?;
    chart
        .configure_mesh()
        .x_desc("time t [s]")
        .y_desc("normal force |F| [N]")
        .label_style((FAMILY, 14))
        .axis_desc_style((FAMILY, 16))
        .light_line_style(RGBColor(235, 235, 235))
        .draw()
        .map_err(&err)?;
    if has_data {
        chart
            .draw_series(LineSeries::new(trace.points(), FORCE.stroke_width(1)))
            .map_err(&err)?
            .label("measured |F|")
            .legend(|(x, y)| PathElement::new([(x, y), (x + 20, y)], FORCE.stroke_width(2)));
    }
    if desired.is_finite() {
        chart
            .draw_series(DashedLineSeries::new(
                [(t0, desired), (t1, desired)],
                10,
                6,
                DESIRED.stroke_width(2),
            ))
            .map_err(&err)?
            .label(format!("desired {desired} N"))
            .legend(|(x, y)| PathElement::new([(x, y), (x + 20, y)], DESIRED.stroke_width(2)));
    }
    let mut shown = [false, false];
    for (t, kind) in corner_times.iter().filter(|c| c.0.is_finite() && c.0 >= t0 && c.0 <= t1) {
        let (colour, k) = match kind {
            CornerKind::Convex => (CONVEX, 0),
            CornerKind::Concave => (CONCAVE, 1),
        };
        let s = chart
            .draw_series(DashedLineSeries::new([(*t, 0.0), (*t, fmax)], 6, 4, colour.stroke_width(1)))
            .map_err(&err)?;
        if !shown[k] {
            shown[k] = true;
            s.label(format!("{} corner", kind.as_str()))
                .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], colour.stroke_width(2)));
        }
    }
    if has_data {
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::LowerRight)
            .label_font((FAMILY, 14))
            .background_style(WHITE.mix(0.85))
            .border_style(RGBColor(180, 180, 180))
            .draw()
            .map_err(&err)?;
    } else {
        note(&chart.plotting_area().strip_coord_spec(), title, "no force samples")?;
    }
    Ok(())
}

/// Pixel size of the plotting area of [`surface_panel`] inside a body area of `dim` \[px\].
fn surface_plot_dim(dim: (u32, u32)) -> (f64, f64) {
    let (w, h) = (f64::from(dim.0), f64::from(dim.1));
    ((w - 2.0 * 12.0 - 60.0).max(1.0), (h - 2.0 * 12.0 - 45.0).max(1.0))
}

/// Draws the felt surface, z against x \[mm\] at equal scale, into `area`: the ground truth
/// `truth` (x, z) \[m\] underneath in light grey, the map polyline, the contact points of the
/// map's samples as small dots (green; phantom, unmapped points orange) and the corners (red
/// triangle convex, blue circle concave, each labelled with its turn angle).
///
/// A map without polyline, samples or truth gives an empty panel with a note.
///
/// # Errors
/// [`Error::Plot`] when plotters fails (a backend error, or an area too small to lay out).
pub fn surface_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    title: &str,
    map: &ContourMap,
    truth: Option<&[Point]>,
) -> Result<()> {
    register_font()?;
    let err = panel_err::<DB::ErrorType>(title);
    let body = area.titled(title, (FAMILY, 22)).map_err(&err)?;
    let mm = |p: [f64; 2]| (p[0] * 1000.0, p[1] * 1000.0);
    let line: Vec<(f64, f64)> = map.polyline.iter().map(|p| mm(*p)).collect();
    let truth: Vec<(f64, f64)> = truth.unwrap_or(&[]).iter().map(|p| mm([p.x, p.y])).collect();
    let samples = map.samples.as_deref().unwrap_or(&[]);
    let points: Vec<((f64, f64), bool)> = samples.iter().map(|s| (mm(s.point), s.mapped)).collect();
    let corners: Vec<((f64, f64), CornerKind, f64)> =
        map.discontinuities.iter().map(|d| (mm(d.position), d.kind, d.turn_deg)).collect();
    let all = || {
        line.iter()
            .chain(&truth)
            .chain(points.iter().map(|p| &p.0))
            .chain(corners.iter().map(|c| &c.0))
            .filter(|p| p.0.is_finite() && p.1.is_finite())
    };
    let has_data = all().next().is_some();
    let (mut x0, mut x1) = padded_range(all().map(|p| p.0), 0.05, (0.0, 100.0));
    let (mut z0, mut z1) = padded_range(all().map(|p| p.1), 0.08, (0.0, 50.0));
    // Equal aspect: one mm is as many pixels along x as along z; widen the tighter range.
    let (pw, ph) = surface_plot_dim(body.dim_in_pixel());
    let scale = ((x1 - x0) / pw).max((z1 - z0) / ph);
    let (cx, cz) = ((x0 + x1) / 2.0, (z0 + z1) / 2.0);
    (x0, x1) = (cx - scale * pw / 2.0, cx + scale * pw / 2.0);
    (z0, z1) = (cz - scale * ph / 2.0, cz + scale * ph / 2.0);

    let mut chart = ChartBuilder::on(&body)
        .margin(12)
        .x_label_area_size(45)
        .y_label_area_size(60)
        .build_cartesian_2d(x0..x1, z0..z1)
        .map_err(&err)?;
    chart
        .configure_mesh()
        .x_desc(format!("{} [mm]", &map.plane[..map.plane.len().min(1)]))
        .y_desc(format!("{} [mm]", map.plane.get(1..2).unwrap_or("z")))
        .label_style((FAMILY, 14))
        .axis_desc_style((FAMILY, 16))
        .light_line_style(RGBColor(240, 240, 240))
        .draw()
        .map_err(&err)?;
    if truth.len() >= 2 {
        chart
            .draw_series(LineSeries::new(truth.iter().copied(), TRUTH.stroke_width(5)))
            .map_err(&err)?
            .label("ground truth")
            .legend(|(x, y)| PathElement::new([(x, y), (x + 20, y)], TRUTH.stroke_width(5)));
    }
    if !points.is_empty() {
        chart
            .draw_series(points.iter().filter(|p| p.1).map(|p| Circle::new(p.0, 2, POINT.filled())))
            .map_err(&err)?
            .label("contact points")
            .legend(|(x, y)| Circle::new((x + 10, y), 3, POINT.filled()));
        if points.iter().any(|p| !p.1) {
            chart
                .draw_series(points.iter().filter(|p| !p.1).map(|p| Circle::new(p.0, 2, PHANTOM.filled())))
                .map_err(&err)?
                .label("unmapped points")
                .legend(|(x, y)| Circle::new((x + 10, y), 3, PHANTOM.filled()));
        }
    }
    if line.len() >= 2 {
        chart
            .draw_series(LineSeries::new(line.iter().copied(), MAP.stroke_width(2)))
            .map_err(&err)?
            .label("map polyline")
            .legend(|(x, y)| PathElement::new([(x, y), (x + 20, y)], MAP.stroke_width(2)));
    } else if let Some(p) = line.first() {
        chart.draw_series([Circle::new(*p, 3, MAP.filled())]).map_err(&err)?;
    }
    let label_style = |c: &'static RGBColor| TextStyle::from((FAMILY, 13).into_font()).color(c);
    let mut shown = [false, false];
    for (p, kind, turn) in &corners {
        let label = format!("{turn:.1}°");
        let (k, s) = match kind {
            CornerKind::Convex => (
                0,
                chart
                    .draw_series([EmptyElement::at(*p)
                        + TriangleMarker::new((0, 0), 7, CONVEX.filled())
                        + Text::new(label, (8, -18), label_style(&CONVEX))])
                    .map_err(&err)?,
            ),
            CornerKind::Concave => (
                1,
                chart
                    .draw_series([EmptyElement::at(*p)
                        + Circle::new((0, 0), 6, CONCAVE.stroke_width(2))
                        + Text::new(label, (8, 6), label_style(&CONCAVE))])
                    .map_err(&err)?,
            ),
        };
        if !shown[k] {
            shown[k] = true;
            match kind {
                CornerKind::Convex => s
                    .label("convex corner")
                    .legend(|(x, y)| TriangleMarker::new((x + 10, y), 6, CONVEX.filled())),
                CornerKind::Concave => s
                    .label("concave corner")
                    .legend(|(x, y)| Circle::new((x + 10, y), 5, CONCAVE.stroke_width(2))),
            };
        }
    }
    if has_data {
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .label_font((FAMILY, 14))
            .background_style(WHITE.mix(0.85))
            .border_style(RGBColor(180, 180, 180))
            .draw()
            .map_err(&err)?;
    } else {
        note(&chart.plotting_area().strip_coord_spec(), title, "no surface data in this map")?;
    }
    Ok(())
}

/// One figure: a panel that can be drawn on any backend.
pub(crate) trait Figure {
    /// Draws it into `area`.
    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> Result<()>;
}

struct ForceFigure<'a> {
    title: &'a str,
    trace: &'a ForceTrace,
    desired: f64,
    corner_times: &'a [(f64, CornerKind)],
}

impl Figure for ForceFigure<'_> {
    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> Result<()> {
        force_panel(area, self.title, self.trace, self.desired, self.corner_times)
    }
}

struct SurfaceFigure<'a> {
    title: &'a str,
    map: &'a ContourMap,
    truth: Option<&'a [Point]>,
}

impl Figure for SurfaceFigure<'_> {
    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> Result<()> {
        surface_panel(area, self.title, self.map, self.truth)
    }
}

/// A figure as SVG text of `size` \[px\].
pub(crate) fn svg_of(fig: &impl Figure, size: (u32, u32)) -> Result<String> {
    let err = |e: String| Error::Plot { target: "SVG".into(), reason: e };
    let mut s = String::new();
    {
        let root = SVGBackend::with_string(&mut s, size).into_drawing_area();
        root.fill(&WHITE).map_err(|e| err(e.to_string()))?;
        fig.draw(&root)?;
        root.present().map_err(|e| err(e.to_string()))?;
    }
    Ok(s)
}

/// A figure as PNG bytes of `size` \[px\] (8-bit RGB).
pub(crate) fn png_of(fig: &impl Figure, size: (u32, u32)) -> Result<Vec<u8>> {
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

/// Encodes 8-bit RGB pixels as a PNG. Plots have few colours: when there are more than 256, the
/// 255 most frequent are kept exactly and the rest mapped to the nearest of them, and the image
/// is written with a palette — a fifth of the size of RGB, and the same bytes on every machine.
///
/// Deflate at zlib's default level with no row filter: on these plots that is 3 times faster
/// than the best level with the `Sub` filter, and 4–12% smaller (a palette image's indices do
/// not predict from their neighbours' the way intensities do). `cargo bench --bench core --
/// plot/png` measures it.
///
/// # Errors
/// A message when the encoder fails.
pub fn encode_png(rgb: &[u8], w: u32, h: u32) -> std::result::Result<Vec<u8>, String> {
    use std::collections::HashMap;
    // A colour as one number, 0xRRGGBB: its order is that of the [r, g, b] bytes.
    let key = |p: &[u8]| u32::from(p[0]) << 16 | u32::from(p[1]) << 8 | u32::from(p[2]);
    let bytes = |c: u32| [(c >> 16) as u8, (c >> 8) as u8, c as u8];
    // Runs of one colour are the rule in plots: count them as runs, look each up once.
    let mut counts: HashMap<u32, u64, ColourHash> = HashMap::default();
    let mut run: Option<(u32, u64)> = None;
    for p in rgb.chunks_exact(3) {
        let c = key(p);
        match &mut run {
            Some((rc, n)) if *rc == c => *n += 1,
            _ => {
                if let Some((rc, n)) = run.replace((c, 1)) {
                    *counts.entry(rc).or_default() += n;
                }
            }
        }
    }
    if let Some((rc, n)) = run {
        *counts.entry(rc).or_default() += n;
    }
    let mut colors: Vec<(u32, u64)> = counts.into_iter().collect();
    colors.sort_by(|a, b| b.1.cmp(&a.1).then(a.0.cmp(&b.0)));
    let palette: Vec<[u8; 3]> = colors.iter().take(256).map(|c| bytes(c.0)).collect();
    let nearest = |c: [u8; 3]| -> u8 {
        let d = |p: &[u8; 3]| (0..3).map(|k| (i32::from(p[k]) - i32::from(c[k])).pow(2)).sum::<i32>();
        let (i, _) = palette.iter().enumerate().min_by_key(|(i, p)| (d(p), *i)).expect("a palette");
        i as u8
    };
    // A colour of the palette is its own nearest (the palette's colours are distinct).
    let index: HashMap<u32, u8, ColourHash> = colors
        .iter()
        .enumerate()
        .map(|(i, c)| (c.0, if i < palette.len() { i as u8 } else { nearest(bytes(c.0)) }))
        .collect();
    let mut last: Option<(u32, u8)> = None;
    let pixels: Vec<u8> = rgb
        .chunks_exact(3)
        .map(|p| {
            let c = key(p);
            match last {
                Some((lc, i)) if lc == c => i,
                _ => {
                    let i = index[&c];
                    last = Some((c, i));
                    i
                }
            }
        })
        .collect();
    let mut out = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut out, w, h);
        enc.set_color(png::ColorType::Indexed);
        enc.set_depth(png::BitDepth::Eight);
        enc.set_palette(palette.iter().flatten().copied().collect::<Vec<u8>>());
        enc.set_compression(png::Compression::Default);
        enc.set_filter(png::FilterType::NoFilter);
        let mut wr = enc.write_header().map_err(|e| e.to_string())?;
        wr.write_image_data(&pixels).map_err(|e| e.to_string())?;
    }
    Ok(out)
}

/// A hasher for 0xRRGGBB colours (the default SipHash costs more than the rest of the palette
/// work): one multiply, folded so that the table's bucket bits see every channel.
#[derive(Clone, Copy, Default)]
struct ColourHash;

impl std::hash::BuildHasher for ColourHash {
    type Hasher = ColourHasher;
    fn build_hasher(&self) -> ColourHasher {
        ColourHasher(0)
    }
}

struct ColourHasher(u64);

impl std::hash::Hasher for ColourHasher {
    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.write_u32(u32::from(b));
        }
    }

    fn write_u32(&mut self, n: u32) {
        self.0 = (self.0 ^ u64::from(n)).wrapping_mul(0x9e37_79b9_7f4a_7c15);
    }

    fn finish(&self) -> u64 {
        self.0 ^ (self.0 >> 29)
    }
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
        let (pw, ph) = surface_plot_dim(body);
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
