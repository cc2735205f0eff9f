//! The map as a hand-written SVG 1.1 drawing for browsers and Inkscape.
//!
//! User units are millimetres and the document's width and height are given in `mm`, so the
//! drawing prints at 1:1. World z is up: SVG y = −z. From the bottom up: the ground truth (light
//! grey, when given), the roller-axis path (thin green), the contact normals (short orange arrows
//! from the contact points, about every [`NORMAL_SPACING_MM`] of path, mapped samples only), the
//! map polyline (`<path id="map-polyline">`), the corners (convex: red filled triangle, concave:
//! blue open circle, each with its turn angle `90.0°`), then a scale bar, a legend and a title.
//! The viewBox fits the data with a margin; every number has three decimals (1 µm).

use super::fixed;
use crate::map::ContourMap;
use crate::map::CornerKind;
use crate::math::Point;

/// Path length between two drawn normals \[mm\].
pub const NORMAL_SPACING_MM: f64 = 5.0;

const TRUTH: &str = "#c8c8c8";
const MAP: &str = "#1a1a1a";
const AXIS: &str = "#2ca02c";
const NORMAL: &str = "#ff7f0e";
const CONVEX: &str = "#d62728";
const CONCAVE: &str = "#1f77b4";
const FONT: &str = "DejaVu Sans, Verdana, Arial, sans-serif";

/// A number of the drawing: three decimals \[mm\].
pub(crate) fn n(v: f64) -> String {
    fixed(v, 3)
}

/// World (x, z) \[m\] to SVG user units \[mm\], y down.
fn to_svg(p: [f64; 2]) -> [f64; 2] {
    [p[0] * 1000.0, -p[1] * 1000.0]
}

/// `s` with the five XML special characters escaped.
pub fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            // Characters XML 1.0 forbids (control characters but tab and newlines).
            c if (c as u32) < 0x20 && !matches!(c, '\t' | '\n' | '\r') => out.push('?'),
            c => out.push(c),
        }
    }
    out
}

/// The `d` of a path through `pts` \[mm\].
pub(crate) fn path_d(pts: &[[f64; 2]]) -> String {
    let mut d = String::with_capacity(pts.len() * 20);
    for (i, p) in pts.iter().enumerate() {
        d.push_str(if i == 0 { "M" } else { " L" });
        d.push_str(&n(p[0]));
        d.push(',');
        d.push_str(&n(p[1]));
    }
    d
}

/// A length of 1, 2 or 5 × 10^k mm close to `target` \[mm\], with its label.
pub fn scale_bar_length(target: f64) -> (f64, String) {
    let target = if target.is_finite() && target > 0.0 { target } else { 1.0 };
    let k = target.log10().floor() as i32;
    let base = 10f64.powi(k);
    // The mantissa nearest to target/base on a log scale, among 1, 2, 5, 10.
    let r = target / base;
    let m = [1u32, 2, 5, 10]
        .into_iter()
        .min_by(|a, b| {
            let da = (r / f64::from(*a)).ln().abs();
            let db = (r / f64::from(*b)).ln().abs();
            da.total_cmp(&db)
        })
        .unwrap_or(1);
    let (m, k) = if m == 10 { (1, k + 1) } else { (m, k) };
    let label = if k >= 0 {
        format!("{}{} mm", m, "0".repeat(k as usize))
    } else {
        format!("0.{}{} mm", "0".repeat((-k - 1) as usize), m)
    };
    (f64::from(m) * 10f64.powi(k), label)
}

/// What the drawing shows, in SVG user units \[mm\] (y down).
struct Drawing {
    line: Vec<[f64; 2]>,
    truth: Vec<[f64; 2]>,
    axis: Vec<[f64; 2]>,
    corners: Vec<([f64; 2], CornerKind, f64)>,
    /// Normals: a contact point and the unit direction.
    normals: Vec<([f64; 2], [f64; 2])>,
}

impl Drawing {
    fn of(map: &ContourMap, truth: Option<&[Point]>) -> Self {
        let samples = map.samples.as_deref().unwrap_or(&[]);
        Drawing {
            line: map.polyline.iter().map(|p| to_svg(*p)).collect(),
            truth: truth.unwrap_or(&[]).iter().map(|p| to_svg([p.x, p.y])).collect(),
            axis: samples.iter().map(|s| to_svg(s.axis)).collect(),
            corners: map.discontinuities.iter().map(|d| (to_svg(d.position), d.kind, d.turn_deg)).collect(),
            normals: normals(samples),
        }
    }

    /// Every point drawn that is finite.
    fn points(&self) -> impl Iterator<Item = &[f64; 2]> {
        self.line
            .iter()
            .chain(&self.truth)
            .chain(&self.axis)
            .chain(self.normals.iter().map(|(p, _)| p))
            .chain(self.corners.iter().map(|(p, _, _)| p))
            .filter(|p| p[0].is_finite() && p[1].is_finite())
    }

    /// The legend's entries, in drawing order.
    fn legend(&self) -> Vec<&'static str> {
        let mut legend: Vec<&str> = Vec::new();
        if self.truth.len() >= 2 {
            legend.push("truth");
        }
        legend.push("map");
        if self.axis.len() >= 2 {
            legend.push("axis");
        }
        if !self.normals.is_empty() {
            legend.push("normals");
        }
        if self.corners.iter().any(|c| c.1 == CornerKind::Convex) {
            legend.push("convex");
        }
        if self.corners.iter().any(|c| c.1 == CornerKind::Concave) {
            legend.push("concave");
        }
        legend
    }
}

/// Normals from mapped contact points, along the normal, about every [`NORMAL_SPACING_MM`].
fn normals(samples: &[crate::map::MapSample]) -> Vec<([f64; 2], [f64; 2])> {
    let mut normal_at: Vec<([f64; 2], [f64; 2])> = Vec::new();
    let mut since = f64::INFINITY;
    let mut prev: Option<[f64; 2]> = None;
    for s in samples.iter().filter(|s| s.mapped) {
        let p = to_svg(s.point);
        if let Some(q) = prev {
            since += ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2)).sqrt();
        }
        prev = Some(p);
        let len = (s.normal[0].powi(2) + s.normal[1].powi(2)).sqrt();
        if since >= NORMAL_SPACING_MM - 1e-6
            && len > 1e-9
            && len.is_finite()
            && p[0].is_finite()
            && p[1].is_finite()
        {
            normal_at.push((p, [s.normal[0] / len, -s.normal[1] / len]));
            since = 0.0;
        }
    }
    normal_at
}

/// Where everything goes: the data's bounds and every size, multiples of u (1 % of the data's
/// larger side).
struct Layout {
    lo: [f64; 2],
    hi: [f64; 2],
    empty: bool,
    w: f64,
    u: f64,
    margin: f64,
    fs: f64,
    row: f64,
    normal_len: f64,
    body_h: f64,
    view: [f64; 4],
}

impl Layout {
    fn of(d: &Drawing, legend_rows: usize) -> Self {
        let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        for p in d.points() {
            for k in 0..2 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
        let empty = !lo[0].is_finite();
        if empty {
            (lo, hi) = ([0.0, -50.0], [100.0, 0.0]);
        }
        let (w, h) = ((hi[0] - lo[0]).max(1.0), (hi[1] - lo[1]).max(1.0));
        let u = w.max(h) / 100.0;
        let margin = 6.0 * u;
        let title_h = 8.0 * u;
        let footer_h = 7.0 * u;
        let legend_w = 40.0 * u;
        let row = 4.0 * u;
        let body_h = (h + 2.0 * margin).max(legend_rows as f64 * row + 2.0 * margin);
        let view = [
            lo[0] - margin,
            lo[1] - margin - title_h,
            w + 2.0 * margin + legend_w,
            title_h + body_h + footer_h,
        ];
        Layout {
            lo,
            hi,
            empty,
            w,
            u,
            margin,
            fs: 2.5 * u,
            row,
            normal_len: (3.0 * u).clamp(3.0, 15.0),
            body_h,
            view,
        }
    }
}

/// The map (and the ground truth `truth`, (x, z) \[m\]) as SVG text, ending in a newline.
pub fn render(map: &ContourMap, truth: Option<&[Point]>) -> String {
    let d = Drawing::of(map, truth);
    let legend = d.legend();
    let l = Layout::of(&d, legend.len());
    let title = format!("haptimap map: {}", super::source_label(map));
    let subtitle = format!(
        "{} vertices, {} corners, length {} mm",
        map.polyline.len(),
        map.discontinuities.len(),
        fixed(map.length() * 1000.0, 1)
    );
    let mut s = String::with_capacity(
        4096 + 40 * (d.line.len() + d.truth.len() + d.axis.len()) + 200 * d.normals.len(),
    );
    let mut out = |t: String| {
        s.push_str(&t);
        s.push('\n');
    };
    header(&mut out, &l, &title, &subtitle, map);
    paths(&mut out, &d, &l);
    normal_arrows(&mut out, &d, &l);
    polyline(&mut out, &d, &l);
    corner_marks(&mut out, &d, &l);
    if l.empty {
        out(format!(
            r##"<text id="note" x="{}" y="{}" font-family="{FONT}" font-size="{}" text-anchor="middle" fill="#808080">no polyline in this map</text>"##,
            n((l.lo[0] + l.hi[0]) / 2.0),
            n((l.lo[1] + l.hi[1]) / 2.0),
            n(l.fs)
        ));
    }
    scale_bar(&mut out, &l);
    legend_box(&mut out, &legend, &l);
    titles(&mut out, &l, &title, &subtitle);
    s
}

/// The XML declaration, the `<svg>` element, title, description, the arrow marker and the
/// white background.
fn header(out: &mut impl FnMut(String), l: &Layout, title: &str, subtitle: &str, map: &ContourMap) {
    let [vx, vy, vw, vh] = l.view;
    out(r#"<?xml version="1.0" encoding="UTF-8" standalone="no"?>"#.into());
    out(format!(
        r#"<svg xmlns="http://www.w3.org/2000/svg" version="1.1" width="{}mm" height="{}mm" viewBox="{} {} {} {}">"#,
        n(vw),
        n(vh),
        n(vx),
        n(vy),
        n(vw),
        n(vh)
    ));
    out(format!("<title>{}</title>", escape(title)));
    out(format!(
        "<desc>{}. User units are millimetres; x to the right, world z up (SVG y = -z). {}</desc>",
        escape(subtitle),
        escape(&format!("Map format {} version {}.", map.format, map.version))
    ));
    out(format!(
        r#"<defs><marker id="arrow" viewBox="0 0 10 10" refX="9" refY="5" markerWidth="4" markerHeight="4" orient="auto"><path d="M0,0 L10,5 L0,10 z" fill="{NORMAL}"/></marker></defs>"#
    ));
    out(format!(
        r#"<rect id="background" x="{}" y="{}" width="{}" height="{}" fill="white"/>"#,
        n(vx),
        n(vy),
        n(vw),
        n(vh)
    ));
}

/// The ground truth and the roller-axis path.
fn paths(out: &mut impl FnMut(String), d: &Drawing, l: &Layout) {
    if d.truth.len() >= 2 {
        out(format!(
            r#"<path id="truth" d="{}" fill="none" stroke="{TRUTH}" stroke-width="{}" stroke-linejoin="round" stroke-linecap="round"/>"#,
            path_d(&d.truth),
            n(1.2 * l.u)
        ));
    }
    if d.axis.len() >= 2 {
        out(format!(
            r#"<path id="axis-path" d="{}" fill="none" stroke="{AXIS}" stroke-width="{}" stroke-linejoin="round"/>"#,
            path_d(&d.axis),
            n(0.15 * l.u)
        ));
    }
}

/// The contact normals as arrows.
fn normal_arrows(out: &mut impl FnMut(String), d: &Drawing, l: &Layout) {
    if d.normals.is_empty() {
        return;
    }
    out(format!(
        r#"<g id="normals" stroke="{NORMAL}" stroke-width="{}" marker-end="url(#arrow)">"#,
        n(0.15 * l.u)
    ));
    for (p, dir) in &d.normals {
        out(format!(
            r#"<line x1="{}" y1="{}" x2="{}" y2="{}"/>"#,
            n(p[0]),
            n(p[1]),
            n(p[0] + dir[0] * l.normal_len),
            n(p[1] + dir[1] * l.normal_len)
        ));
    }
    out("</g>".into());
}

/// The map polyline (a dot when it has one vertex).
fn polyline(out: &mut impl FnMut(String), d: &Drawing, l: &Layout) {
    match d.line.len() {
        0 => {}
        1 => out(format!(
            r#"<circle id="map-polyline" cx="{}" cy="{}" r="{}" fill="{MAP}"/>"#,
            n(d.line[0][0]),
            n(d.line[0][1]),
            n(0.4 * l.u)
        )),
        _ => out(format!(
            r#"<path id="map-polyline" d="{}" fill="none" stroke="{MAP}" stroke-width="{}" stroke-linejoin="round" stroke-linecap="round"/>"#,
            path_d(&d.line),
            n(0.4 * l.u)
        )),
    }
}

/// The corners: convex as red filled triangles, concave as blue open circles, each labelled
/// with its turn.
fn corner_marks(out: &mut impl FnMut(String), d: &Drawing, l: &Layout) {
    let u = l.u;
    out(format!(r#"<g id="corners" font-family="{FONT}" font-size="{}">"#, n(0.9 * l.fs)));
    for (p, kind, turn) in &d.corners {
        let label = format!("{}°", fixed(*turn, 1));
        let (x, y) = (p[0], p[1]);
        match kind {
            CornerKind::Convex => {
                out(format!(
                    r#"<path class="corner-marker convex" d="M{},{} L{},{} L{},{} z" fill="{CONVEX}"><title>convex corner, turn {}</title></path>"#,
                    n(x),
                    n(y - 1.2 * u),
                    n(x + 1.0 * u),
                    n(y + 0.6 * u),
                    n(x - 1.0 * u),
                    n(y + 0.6 * u),
                    escape(&label)
                ));
                out(format!(
                    r#"<text class="corner-label convex" x="{}" y="{}" fill="{CONVEX}">{}</text>"#,
                    n(x + 1.5 * u),
                    n(y - 1.5 * u),
                    escape(&label)
                ));
            }
            CornerKind::Concave => {
                out(format!(
                    r#"<circle class="corner-marker concave" cx="{}" cy="{}" r="{}" fill="none" stroke="{CONCAVE}" stroke-width="{}"><title>concave corner, turn {}</title></circle>"#,
                    n(x),
                    n(y),
                    n(1.0 * u),
                    n(0.3 * u),
                    escape(&label)
                ));
                out(format!(
                    r#"<text class="corner-label concave" x="{}" y="{}" fill="{CONCAVE}">{}</text>"#,
                    n(x + 1.5 * u),
                    n(y + 3.0 * u),
                    escape(&label)
                ));
            }
        }
    }
    out("</g>".into());
}

/// The scale bar under the data, at the left: about a fifth of the data's width.
fn scale_bar(out: &mut impl FnMut(String), l: &Layout) {
    let by = l.lo[1] - l.margin + l.body_h + 2.5 * l.u;
    scale_bar_at(out, l.lo[0], by, l.w / 5.0, l.u, l.fs, MAP);
}

/// A scale bar of about `target` \[mm\] from (`bx`, `by`), its ticks and label scaled by the
/// drawing's unit `u` and font size `fs`, in `ink` (the 2D and the 3D map drawings').
pub(crate) fn scale_bar_at(
    out: &mut impl FnMut(String),
    bx: f64,
    by: f64,
    target: f64,
    u: f64,
    fs: f64,
    ink: &str,
) {
    let (bar, bar_label) = scale_bar_length(target);
    out(format!(
        r#"<g id="scale-bar" stroke="{ink}" stroke-width="{}" font-family="{FONT}" font-size="{}">"#,
        n(0.25 * u),
        n(fs)
    ));
    out(format!(
        r#"<path d="M{},{} L{},{} M{},{} L{},{} M{},{} L{},{}" fill="none"/>"#,
        n(bx),
        n(by),
        n(bx + bar),
        n(by),
        n(bx),
        n(by - 0.8 * u),
        n(bx),
        n(by + 0.8 * u),
        n(bx + bar),
        n(by - 0.8 * u),
        n(bx + bar),
        n(by + 0.8 * u)
    ));
    out(format!(
        r#"<text x="{}" y="{}" stroke="none" fill="{ink}">{}</text>"#,
        n(bx + bar + 1.5 * u),
        n(by + 0.35 * fs),
        escape(&bar_label)
    ));
    out("</g>".into());
}

/// The legend, right of the data: a symbol and a text per entry.
fn legend_box(out: &mut impl FnMut(String), legend: &[&str], l: &Layout) {
    let u = l.u;
    let lx = l.hi[0] + l.margin;
    let ly = l.lo[1];
    out(format!(r#"<g id="legend" font-family="{FONT}" font-size="{}">"#, n(l.fs)));
    for (i, entry) in legend.iter().enumerate() {
        let y = ly + i as f64 * l.row + 0.5 * l.row;
        let (x0, x1, xm) = (lx, lx + 6.0 * u, lx + 3.0 * u);
        let stroke = |color: &str, width: f64| {
            format!(
                r#"<path d="M{},{} L{},{}" stroke="{color}" stroke-width="{}"/>"#,
                n(x0),
                n(y),
                n(x1),
                n(y),
                n(width)
            )
        };
        let (sym, text) = match *entry {
            "truth" => (stroke(TRUTH, 1.2 * u), "ground truth"),
            "map" => (stroke(MAP, 0.4 * u), "map polyline"),
            "axis" => (stroke(AXIS, 0.15 * u), "roller axis path"),
            "normals" => (
                format!(
                    r#"<line x1="{}" y1="{}" x2="{}" y2="{}" stroke="{NORMAL}" stroke-width="{}" marker-end="url(#arrow)"/>"#,
                    n(x0),
                    n(y),
                    n(x1),
                    n(y),
                    n(0.15 * u)
                ),
                "contact normals",
            ),
            "convex" => (
                format!(
                    r#"<path d="M{},{} L{},{} L{},{} z" fill="{CONVEX}"/>"#,
                    n(xm),
                    n(y - 1.2 * u),
                    n(xm + 1.0 * u),
                    n(y + 0.6 * u),
                    n(xm - 1.0 * u),
                    n(y + 0.6 * u)
                ),
                "convex corner",
            ),
            _ => (
                format!(
                    r#"<circle cx="{}" cy="{}" r="{}" fill="none" stroke="{CONCAVE}" stroke-width="{}"/>"#,
                    n(xm),
                    n(y),
                    n(1.0 * u),
                    n(0.3 * u)
                ),
                "concave corner",
            ),
        };
        out(sym);
        out(format!(
            r#"<text x="{}" y="{}" fill="{MAP}">{}</text>"#,
            n(x1 + 1.5 * u),
            n(y + 0.35 * l.fs),
            text
        ));
    }
    out("</g>".into());
}

/// The title and the subtitle above the data, and the end of the document.
fn titles(out: &mut impl FnMut(String), l: &Layout, title: &str, subtitle: &str) {
    titles_at(out, l.lo[0], l.view[1] + 4.0 * l.u, l.fs, MAP, title, subtitle);
    out("</svg>".into());
}

/// The title at (`x`, `y`) and the subtitle under it, in `ink` (the 2D and the 3D map drawings').
pub(crate) fn titles_at(
    out: &mut impl FnMut(String),
    x: f64,
    y: f64,
    fs: f64,
    ink: &str,
    title: &str,
    subtitle: &str,
) {
    out(format!(
        r#"<text id="title" x="{}" y="{}" font-family="{FONT}" font-size="{}" font-weight="bold" fill="{ink}">{}</text>"#,
        n(x),
        n(y),
        n(1.2 * fs),
        escape(title)
    ));
    out(format!(
        r#"<text id="subtitle" x="{}" y="{}" font-family="{FONT}" font-size="{}" fill="{ink}">{}</text>"#,
        n(x),
        n(y + 1.1 * fs),
        n(0.8 * fs),
        escape(subtitle)
    ));
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::export::fixture::{stool_map, stool_truth};

    fn parse(text: &str) -> roxmltree::Document<'_> {
        roxmltree::Document::parse(text).unwrap_or_else(|e| panic!("not well-formed: {e}\n{text}"))
    }

    #[test]
    fn is_well_formed_with_the_polyline_and_one_marker_per_corner() {
        let m = stool_map();
        let truth = stool_truth();
        let text = render(&m, Some(&truth));
        let doc = parse(&text);
        let root = doc.root_element();
        assert_eq!(root.tag_name().name(), "svg");
        assert_eq!(root.tag_name().namespace(), Some("http://www.w3.org/2000/svg"));
        let by_id = |id: &str| doc.descendants().find(|n| n.attribute("id") == Some(id));
        let poly = by_id("map-polyline").expect("map polyline");
        let d = poly.attribute("d").unwrap();
        // M + 5 L for six vertices, y flipped: the stool top at z = 0.1101 m is y = -110.100.
        assert_eq!(d.matches('L').count(), m.polyline.len() - 1);
        assert!(d.contains("100.300,-110.100"), "{d}");
        assert!(by_id("truth").is_some());
        assert!(by_id("axis-path").is_some());
        assert!(by_id("scale-bar").is_some());
        assert!(by_id("legend").is_some());
        let markers: Vec<_> = doc
            .descendants()
            .filter(|n| n.attribute("class").is_some_and(|c| c.starts_with("corner-marker")))
            .collect();
        assert_eq!(markers.len(), m.discontinuities.len());
        let convex = markers.iter().filter(|n| n.attribute("class") == Some("corner-marker convex")).count();
        assert_eq!(convex, 2);
        let labels: Vec<_> = doc
            .descendants()
            .filter(|n| n.attribute("class").is_some_and(|c| c.starts_with("corner-label")))
            .filter_map(|n| n.text())
            .collect();
        assert_eq!(labels, ["89.7°", "90.4°", "90.1°", "89.9°"]);
        let title = by_id("title").and_then(|n| n.text()).unwrap();
        assert!(title.contains("stool") && title.contains("m1"), "{title}");
        // Normals only for mapped samples, about every 5 mm: the fixture's samples are 5 mm apart.
        let normals = by_id("normals").unwrap().children().filter(|n| n.is_element()).count();
        assert!(normals > 40 && normals <= 54, "{normals} normals");
    }

    #[test]
    fn the_view_box_holds_the_data() {
        let text = render(&stool_map(), None);
        let doc = parse(&text);
        let vb: Vec<f64> =
            doc.root_element().attribute("viewBox").unwrap().split(' ').map(|v| v.parse().unwrap()).collect();
        let (x0, y0, w, h) = (vb[0], vb[1], vb[2], vb[3]);
        // The map spans x 0..440 mm, y -110.1..0.1 mm.
        assert!(x0 < 0.0 && x0 + w > 440.0 && y0 < -110.1 && y0 + h > 0.1, "{vb:?}");
        assert!(doc.root_element().attribute("width").unwrap().ends_with("mm"));
    }

    #[test]
    fn text_is_escaped() {
        let mut m = stool_map();
        m.source.scene = Some("a<b & \"c\"".into());
        let text = render(&m, None);
        let doc = parse(&text);
        let title =
            doc.descendants().find(|n| n.attribute("id") == Some("title")).and_then(|n| n.text()).unwrap();
        assert!(title.contains("a<b & \"c\""), "{title}");
    }

    #[test]
    fn an_empty_map_renders_a_note() {
        let mut m = stool_map();
        m.polyline.clear();
        m.discontinuities.clear();
        m.samples = None;
        let text = render(&m, None);
        let doc = parse(&text);
        assert!(doc.descendants().any(|n| n.attribute("id") == Some("note")));
        assert!(!doc.descendants().any(|n| n.attribute("id") == Some("map-polyline")));
    }

    #[test]
    fn scale_bar_is_one_two_or_five() {
        assert_eq!(scale_bar_length(88.0), (100.0, "100 mm".into()));
        assert_eq!(scale_bar_length(40.0), (50.0, "50 mm".into()));
        assert_eq!(scale_bar_length(2.3), (2.0, "2 mm".into()));
        assert_eq!(scale_bar_length(0.3).1, "0.2 mm");
        assert_eq!(scale_bar_length(0.04).1, "0.05 mm");
        assert_eq!(scale_bar_length(7.9).1, "10 mm");
        assert_eq!(scale_bar_length(f64::NAN).1, "1 mm");
    }
}
