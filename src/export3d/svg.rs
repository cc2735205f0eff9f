//! The 3D map's plan view as a hand-written SVG 1.1 drawing for browsers and Inkscape.
//!
//! User units are millimetres and the document's size is given in `mm`, so it prints at 1:1.
//! World x is to the right, world y up: SVG (x, y) = (1000·x, −1000·y). From the bottom up: the
//! sweep tracks (grey dashed lines at each sweep's y over its polyline's x range, class
//! `sweep-track`), the contour lines coloured by height (class `contour`, in one group per
//! level, `data-z-mm` its level) each labelled with its height (`15 mm`, class
//! `contour-label`; the colour map's first four fifths, its yellows being faint on white), the edges coloured by kind (convex red, concave blue; class `edge convex`)
//! each labelled with its dihedral angle (`90.0°`, class `edge-label`), then a scale bar, a
//! legend and a title. The viewBox fits the data with a margin; numbers have three decimals.

use crate::export::fixed;
use crate::export::svg::{escape, n, path_d, scale_bar_at, titles_at};
use crate::map::CornerKind;
use crate::map3d::Map3d;

const SWEEP: &str = "#9a9a9a";
const INK: &str = "#1a1a1a";
const CONVEX: &str = "#d62728";
const CONCAVE: &str = "#1f77b4";
const FONT: &str = "DejaVu Sans, Verdana, Arial, sans-serif";

/// The colour map of heights, from low to high: viridis at five stops, linearly between.
const STOPS: [[u8; 3]; 5] = [[68, 1, 84], [59, 82, 139], [33, 145, 140], [94, 201, 98], [253, 231, 37]];

/// The colour of a height at `t` of the way from the lowest to the highest (clamped to 0 … 1;
/// non-finite as 0): RGB.
pub fn height_colour(t: f64) -> [u8; 3] {
    let t = if t.is_finite() { t.clamp(0.0, 1.0) } else { 0.0 };
    let x = t * (STOPS.len() - 1) as f64;
    let k = (x.floor() as usize).min(STOPS.len() - 2);
    let f = x - k as f64;
    let (a, b) = (STOPS[k], STOPS[k + 1]);
    [0, 1, 2].map(|c| (f64::from(a[c]) + f * (f64::from(b[c]) - f64::from(a[c]))).round() as u8)
}

/// The colour of a contour line on white paper at `t` of the height range: the colour map's
/// first four fifths (its last yellows barely show on white).
fn line_colour(t: f64) -> [u8; 3] {
    height_colour(0.8 * t.clamp(0.0, 1.0))
}

/// Where on a line of `len` vertices the label of level `k` of `levels` goes: a vertex index,
/// staggered by level so that the labels of lines stacked side by side (the levels on a wall)
/// do not sit on one another.
pub fn label_vertex(len: usize, k: usize, levels: usize) -> usize {
    if len == 0 {
        return 0;
    }
    ((k % levels.max(1) + 1) * (len - 1) / (levels.max(1) + 1)).min(len - 1)
}

/// `#rrggbb` of an RGB colour.
fn hex(c: [u8; 3]) -> String {
    format!("#{:02x}{:02x}{:02x}", c[0], c[1], c[2])
}

/// The height range \[m\] the colours span: the explored heights and the contour levels.
pub fn height_range(map: &Map3d) -> (f64, f64) {
    let z = map
        .heightmap
        .z
        .iter()
        .flatten()
        .flatten()
        .copied()
        .chain(map.contours.iter().map(|c| c.z))
        .filter(|z| z.is_finite());
    let (lo, hi) = z.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), z| (a.min(z), b.max(z)));
    if lo.is_finite() {
        (lo, hi)
    } else {
        (0.0, 0.0)
    }
}

/// World (x, y) \[m\] to SVG user units \[mm\], y down.
fn to_svg(x: f64, y: f64) -> [f64; 2] {
    [x * 1000.0, -y * 1000.0]
}

/// What the drawing shows, in SVG user units \[mm\].
struct Drawing {
    /// Sweep tracks: from, to.
    sweeps: Vec<([f64; 2], [f64; 2])>,
    /// Per level: its height \[m\] and lines.
    contours: Vec<(f64, Vec<Vec<[f64; 2]>>)>,
    /// Edges: points, kind, dihedral \[deg\].
    edges: Vec<(Vec<[f64; 2]>, CornerKind, f64)>,
    /// The explored nodes' corners of the height map, for the bounds.
    extent: Vec<[f64; 2]>,
}

impl Drawing {
    fn of(map: &Map3d) -> Self {
        let sweeps = map
            .sweeps
            .iter()
            .filter_map(|s| {
                let xs = s.polyline.iter().map(|p| p[0]).filter(|x| x.is_finite());
                let (lo, hi) = xs.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| (a.min(x), b.max(x)));
                lo.is_finite().then(|| (to_svg(lo, s.y), to_svg(hi, s.y)))
            })
            .collect();
        let contours = map
            .contours
            .iter()
            .map(|c| (c.z, c.lines.iter().map(|l| l.iter().map(|p| to_svg(p[0], p[1])).collect()).collect()))
            .collect();
        let edges = map
            .edges
            .iter()
            .map(|e| (e.points.iter().map(|p| to_svg(p[0], p[1])).collect(), e.kind, e.dihedral_deg))
            .collect();
        let h = &map.heightmap;
        let explored: Vec<[f64; 2]> = (0..h.ny)
            .flat_map(|j| (0..h.nx).map(move |i| (i, j)))
            .filter(|&(i, j)| super::mesh::height(h, i, j).is_some())
            .map(|(i, j)| {
                let p = super::mesh::node(h, i, j, 0.0);
                to_svg(p[0], p[1])
            })
            .collect();
        let extent = match super::bounds(explored.into_iter()) {
            Some((lo, hi)) => vec![lo, hi],
            None => Vec::new(),
        };
        Drawing { sweeps, contours, edges, extent }
    }

    fn points(&self) -> impl Iterator<Item = [f64; 2]> + '_ {
        self.sweeps
            .iter()
            .flat_map(|s| [s.0, s.1])
            .chain(self.contours.iter().flat_map(|c| c.1.iter().flatten().copied()))
            .chain(self.edges.iter().flat_map(|e| e.0.iter().copied()))
            .chain(self.extent.iter().copied())
    }

    /// The legend's entries, in drawing order.
    fn legend(&self) -> Vec<&'static str> {
        let mut l = Vec::new();
        if !self.sweeps.is_empty() {
            l.push("sweep");
        }
        if self.contours.iter().any(|c| !c.1.is_empty()) {
            l.push("contour-low");
            l.push("contour-high");
        }
        if self.edges.iter().any(|e| e.1 == CornerKind::Convex) {
            l.push("convex");
        }
        if self.edges.iter().any(|e| e.1 == CornerKind::Concave) {
            l.push("concave");
        }
        l
    }
}

/// Where everything goes: the data's bounds and sizes, multiples of u (1 % of the larger side).
struct Layout {
    lo: [f64; 2],
    hi: [f64; 2],
    empty: bool,
    w: f64,
    u: f64,
    margin: f64,
    fs: f64,
    row: f64,
    body_h: f64,
    view: [f64; 4],
}

impl Layout {
    fn of(d: &Drawing, legend_rows: usize) -> Self {
        let (lo, hi, empty) = match super::bounds(d.points()) {
            Some((lo, hi)) => (lo, hi, false),
            None => ([0.0, -100.0], [100.0, 0.0], true),
        };
        let (w, h) = ((hi[0] - lo[0]).max(1.0), (hi[1] - lo[1]).max(1.0));
        let u = w.max(h) / 100.0;
        let margin = 6.0 * u;
        let (title_h, footer_h, legend_w, row) = (8.0 * u, 7.0 * u, 45.0 * u, 4.0 * u);
        let body_h = (h + 2.0 * margin).max(legend_rows as f64 * row + 2.0 * margin);
        let view = [
            lo[0] - margin,
            lo[1] - margin - title_h,
            w + 2.0 * margin + legend_w,
            title_h + body_h + footer_h,
        ];
        Layout { lo, hi, empty, w, u, margin, fs: 2.5 * u, row, body_h, view }
    }
}

/// The plan view as SVG text, ending in a newline.
pub fn render(map: &Map3d) -> String {
    let d = Drawing::of(map);
    let legend = d.legend();
    let l = Layout::of(&d, legend.len());
    let range = height_range(map);
    let title = format!("haptimap 3D map: {}", super::source_label(map));
    let subtitle = format!(
        "{} sweeps, {} edges, {} contour levels, {} cloud points; plan view, x right, y up",
        map.sweeps.len(),
        map.edges.len(),
        map.contours.len(),
        map.cloud.len()
    );
    let mut s = String::with_capacity(8192);
    let mut out = |t: String| {
        s.push_str(&t);
        s.push('\n');
    };
    header(&mut out, &l, &title, &subtitle, map);
    sweep_tracks(&mut out, &d, &l);
    contour_lines(&mut out, &d, &l, range);
    edge_lines(&mut out, &d, &l);
    if l.empty {
        out(format!(
            r##"<text id="note" x="{}" y="{}" font-family="{FONT}" font-size="{}" text-anchor="middle" fill="#808080">no surface data in this map</text>"##,
            n((l.lo[0] + l.hi[0]) / 2.0),
            n((l.lo[1] + l.hi[1]) / 2.0),
            n(l.fs)
        ));
    }
    scale_bar(&mut out, &l);
    legend_box(&mut out, &legend, &l, range, &d.contours);
    titles(&mut out, &l, &title, &subtitle);
    s
}

/// The XML declaration, the `<svg>` element, title, description and the white background.
fn header(out: &mut impl FnMut(String), l: &Layout, title: &str, subtitle: &str, map: &Map3d) {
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
        "<desc>{}. User units are millimetres; world x to the right, world y up (SVG y = -y). Map format {} version {}.</desc>",
        escape(subtitle),
        escape(&map.format),
        map.version
    ));
    out(format!(
        r#"<rect id="background" x="{}" y="{}" width="{}" height="{}" fill="white"/>"#,
        n(vx),
        n(vy),
        n(vw),
        n(vh)
    ));
}

/// The sweep tracks: dashed lines.
fn sweep_tracks(out: &mut impl FnMut(String), d: &Drawing, l: &Layout) {
    if d.sweeps.is_empty() {
        return;
    }
    out(format!(
        r#"<g id="sweeps" stroke="{SWEEP}" stroke-width="{}" stroke-dasharray="{} {}">"#,
        n(0.2 * l.u),
        n(1.5 * l.u),
        n(1.0 * l.u)
    ));
    for (a, b) in &d.sweeps {
        out(format!(
            r#"<line class="sweep-track" x1="{}" y1="{}" x2="{}" y2="{}"/>"#,
            n(a[0]),
            n(a[1]),
            n(b[0]),
            n(b[1])
        ));
    }
    out("</g>".into());
}

/// The contour lines, coloured by height, each labelled at its middle vertex.
fn contour_lines(out: &mut impl FnMut(String), d: &Drawing, l: &Layout, range: (f64, f64)) {
    out(format!(r#"<g id="contours" fill="none" stroke-width="{}" stroke-linejoin="round">"#, n(0.3 * l.u)));
    let levels = d.contours.len();
    for (k, (z, lines)) in d.contours.iter().enumerate() {
        let t = if range.1 > range.0 { (z - range.0) / (range.1 - range.0) } else { 0.5 };
        let colour = hex(line_colour(t));
        let name = super::level_name_mm(*z).replace('_', ".");
        out(format!(r#"<g class="contour-level" data-z-mm="{name}" stroke="{colour}">"#));
        for line in lines.iter().filter(|l| !l.is_empty()) {
            out(format!(r#"<path class="contour" d="{}"/>"#, path_d(line)));
        }
        for line in lines.iter().filter(|l| !l.is_empty()) {
            let p = line[label_vertex(line.len(), k, levels)];
            out(format!(
                r#"<text class="contour-label" x="{}" y="{}" stroke="none" fill="{colour}" font-family="{FONT}" font-size="{}">{}</text>"#,
                n(p[0] + 0.8 * l.u),
                n(p[1] - 0.8 * l.u),
                n(0.8 * l.fs),
                escape(&super::level_label_mm(*z))
            ));
        }
        out("</g>".into());
    }
    out("</g>".into());
}

/// The edges, coloured by kind, each labelled with its dihedral angle.
fn edge_lines(out: &mut impl FnMut(String), d: &Drawing, l: &Layout) {
    out(format!(
        r#"<g id="edges" fill="none" stroke-width="{}" stroke-linecap="round" font-family="{FONT}" font-size="{}">"#,
        n(0.8 * l.u),
        n(0.9 * l.fs)
    ));
    for (pts, kind, dihedral) in d.edges.iter().filter(|e| !e.0.is_empty()) {
        let (class, colour) = match kind {
            CornerKind::Convex => ("convex", CONVEX),
            CornerKind::Concave => ("concave", CONCAVE),
        };
        let label = format!("{}°", fixed(*dihedral, 1));
        if pts.len() == 1 {
            out(format!(
                r#"<circle class="edge {class}" cx="{}" cy="{}" r="{}" fill="{colour}"><title>{class} edge, dihedral {label}</title></circle>"#,
                n(pts[0][0]),
                n(pts[0][1]),
                n(0.8 * l.u)
            ));
        } else {
            out(format!(
                r#"<path class="edge {class}" d="{}" stroke="{colour}"><title>{class} edge, dihedral {label}</title></path>"#,
                path_d(pts)
            ));
        }
        let (a, b) = (pts[(pts.len() - 1) / 2], pts[pts.len() / 2]);
        let side = if *kind == CornerKind::Convex { -1.0 } else { 1.0 };
        out(format!(
            r#"<text class="edge-label {class}" x="{}" y="{}" fill="{colour}" stroke="none" text-anchor="{}">{}</text>"#,
            n((a[0] + b[0]) / 2.0 + side * 1.2 * l.u),
            n((a[1] + b[1]) / 2.0 + 0.35 * l.fs),
            if side < 0.0 { "end" } else { "start" },
            escape(&label)
        ));
    }
    out("</g>".into());
}

/// The scale bar under the data, at the left: about a fifth of the data's width.
fn scale_bar(out: &mut impl FnMut(String), l: &Layout) {
    let by = l.lo[1] - l.margin + l.body_h + 2.5 * l.u;
    scale_bar_at(out, l.lo[0], by, l.w / 5.0, l.u, l.fs, INK);
}

/// The legend, right of the data: a symbol and a text per entry.
fn legend_box(
    out: &mut impl FnMut(String),
    legend: &[&str],
    l: &Layout,
    range: (f64, f64),
    contours: &[(f64, Vec<Vec<[f64; 2]>>)],
) {
    let u = l.u;
    let lx = l.hi[0] + l.margin;
    out(format!(r#"<g id="legend" font-family="{FONT}" font-size="{}">"#, n(l.fs)));
    for (i, entry) in legend.iter().enumerate() {
        let y = l.lo[1] + i as f64 * l.row + 0.5 * l.row;
        let line = |colour: &str, width: f64, dash: &str| {
            format!(
                r#"<path d="M{},{} L{},{}" stroke="{colour}" stroke-width="{}"{dash}/>"#,
                n(lx),
                n(y),
                n(lx + 6.0 * u),
                n(y),
                n(width)
            )
        };
        let dash = format!(r#" stroke-dasharray="{} {}""#, n(1.5 * u), n(1.0 * u));
        let (sym, text) = match *entry {
            "sweep" => (line(SWEEP, 0.2 * u, &dash), "sweep track".to_string()),
            "contour-low" | "contour-high" => {
                let drawn = contours.iter().filter(|c| !c.1.is_empty()).map(|c| c.0);
                let z = if *entry == "contour-low" {
                    drawn.fold(f64::INFINITY, f64::min)
                } else {
                    drawn.fold(f64::NEG_INFINITY, f64::max)
                };
                let t = if range.1 > range.0 { (z - range.0) / (range.1 - range.0) } else { 0.5 };
                let which = if *entry == "contour-low" { "lowest" } else { "highest" };
                (
                    line(&hex(line_colour(t)), 0.3 * u, ""),
                    format!("contour, {which} {}", super::level_label_mm(z)),
                )
            }
            "convex" => (line(CONVEX, 0.8 * u, ""), "convex edge (dihedral)".to_string()),
            _ => (line(CONCAVE, 0.8 * u, ""), "concave edge (dihedral)".to_string()),
        };
        out(sym);
        out(format!(
            r#"<text x="{}" y="{}" fill="{INK}">{}</text>"#,
            n(lx + 7.5 * u),
            n(y + 0.35 * l.fs),
            escape(&text)
        ));
    }
    out("</g>".into());
}

/// The title and the subtitle above the data, and the end of the document.
fn titles(out: &mut impl FnMut(String), l: &Layout, title: &str, subtitle: &str) {
    titles_at(out, l.lo[0], l.view[1] + 4.0 * l.u, l.fs, INK, title, subtitle);
    out("</svg>".into());
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::export3d::fixture::{box_map, empty_map};

    fn parse(text: &str) -> roxmltree::Document<'_> {
        roxmltree::Document::parse(text).unwrap_or_else(|e| panic!("not well-formed: {e}\n{text}"))
    }

    fn with_class<'a>(doc: &'a roxmltree::Document<'a>, class: &str) -> Vec<roxmltree::Node<'a, 'a>> {
        doc.descendants().filter(|n| n.attribute("class") == Some(class)).collect()
    }

    #[test]
    fn contours_edges_and_sweeps_are_drawn_and_labelled() {
        let m = box_map();
        let text = render(&m);
        let doc = parse(&text);
        assert_eq!(with_class(&doc, "contour").len(), 7);
        let labels: Vec<&str> = with_class(&doc, "contour-label").iter().filter_map(|n| n.text()).collect();
        assert_eq!(labels, ["5 mm", "5 mm", "12.5 mm", "55 mm", "55 mm", "105 mm", "105 mm"]);
        assert_eq!(with_class(&doc, "edge convex").len(), 2);
        assert_eq!(with_class(&doc, "edge concave").len(), 2);
        let angles: Vec<&str> = doc
            .descendants()
            .filter(|n| n.attribute("class").is_some_and(|c| c.starts_with("edge-label")))
            .filter_map(|n| n.text())
            .collect();
        assert_eq!(angles, ["90.0°", "90.5°", "91.0°", "91.5°"]);
        let tracks = with_class(&doc, "sweep-track");
        assert_eq!(tracks.len(), 2);
        // Sweep 0 at y = -0.02 m: SVG y = +20 mm, over x 0 … 440 mm.
        let t = tracks[0];
        assert_eq!((t.attribute("x1"), t.attribute("x2")), (Some("0.000"), Some("440.000")));
        assert_eq!((t.attribute("y1"), t.attribute("y2")), (Some("20.000"), Some("20.000")));
        // The near wall's first edge, concave, at x = 100 mm from y = +20 to -20 (SVG).
        let e = with_class(&doc, "edge concave")[0].attribute("d").unwrap();
        assert_eq!(e, "M100.000,20.000 L100.000,-20.000");
        for id in ["scale-bar", "legend", "title"] {
            assert!(doc.descendants().any(|n| n.attribute("id") == Some(id)), "{id}");
        }
        // The view box holds the height map (x 0 … 440 mm, y -80 … 80 mm).
        let vb: Vec<f64> =
            doc.root_element().attribute("viewBox").unwrap().split(' ').map(|v| v.parse().unwrap()).collect();
        assert!(vb[0] < 0.0 && vb[0] + vb[2] > 440.0 && vb[1] < -80.0 && vb[1] + vb[3] > 80.0, "{vb:?}");
    }

    #[test]
    fn an_empty_map_renders_a_note() {
        let text = render(&empty_map());
        let doc = parse(&text);
        assert!(doc.descendants().any(|n| n.attribute("id") == Some("note")));
        assert!(with_class(&doc, "contour").is_empty());
    }

    #[test]
    fn the_colour_map_runs_from_purple_to_yellow() {
        assert_eq!(height_colour(0.0), STOPS[0]);
        assert_eq!(height_colour(1.0), STOPS[4]);
        assert_eq!(height_colour(0.5), STOPS[2]);
        assert_eq!(height_colour(f64::NAN), STOPS[0]);
        assert_eq!(height_colour(7.0), STOPS[4]);
    }

    #[test]
    fn labels_of_stacked_levels_are_staggered() {
        let at: Vec<usize> = (0..4).map(|k| label_vertex(5, k, 4)).collect();
        assert_eq!(at, [0, 1, 2, 3]);
        assert_eq!(label_vertex(1, 3, 4), 0);
        assert_eq!(label_vertex(0, 0, 0), 0);
        assert!((0..10).all(|k| label_vertex(3, k, 10) < 3));
    }
}
