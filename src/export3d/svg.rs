//! The 3D map's plan view as a hand-written SVG 1.1 drawing for browsers and Inkscape.
//!
//! User units are millimetres and the document's size is given in `mm`, so it prints at 1:1.
//! World x is to the right, world y up: SVG (x, y) = (1000·x, −1000·y). From the bottom up: the
//! explored cells of the height map (light grey, class `explored`; white is unexplored), the
//! sweep tracks (grey dashed lines at each sweep's y over its polyline's x range, class
//! `sweep-track`), the contour lines coloured by height (class `contour`, in one group per
//! level, `data-z-mm` its level; the colour map's first four fifths, its yellows being faint on
//! white) labelled with their height (`15 mm`, class `contour-label`), the edges coloured by
//! kind (convex red, concave blue; class `edge convex`) labelled with their dihedral angle
//! (`90.0°`, class `edge-label`), then a scale bar, a legend and a title (the frame of
//! [`crate::export::drawing::frame`], shared with the 2D drawing).
//!
//! The labels go where they cover no contour line, no edge and no other label
//! ([`crate::plot::placer`]; [`layout`] says where): the edges' first, beside the edge's middle
//! (left of a convex one, right of a concave one) when that is free, else beside another point
//! of it or beyond its ends; then a label per contour line, by its staggered vertex
//! ([`label_vertex`]) when free, else beside another of its points or beyond its ends. A label
//! with no room anywhere is left out (on a steep slope the lines are closer than a label is
//! high: the colours and the legend tell those heights). The sweep tracks and the explored fill
//! are background; labels may lie over them. The legend is right of the data, over none of it.
//! The viewBox fits the data with a margin; numbers have three decimals.

use crate::export::drawing::frame::{Frame, Symbol};
use crate::export::drawing::svg::{escape, num as n, path_d, FONT};
use crate::export::fixed;
use crate::map::CornerKind;
use crate::map3d::Map3d;
use crate::plot::placer::{along, spread, Layout, Placer, Rect};
use crate::plot::text::svg_box;

const SWEEP: &str = "#9a9a9a";
const INK: &str = "#1a1a1a";
const CONVEX: &str = "#d62728";
const CONCAVE: &str = "#1f77b4";
const EXPLORED: &str = "#eeeeee";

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

/// The cells around the explored nodes of the height map, one box per run of explored nodes
/// along a row \[mm\] (SVG y down).
fn explored_runs(h: &crate::map3d::HeightMap) -> Vec<Rect> {
    let mut out = Vec::new();
    for j in 0..h.ny {
        let mut i = 0;
        while i < h.nx {
            if super::mesh::height(h, i, j).is_none() {
                i += 1;
                continue;
            }
            let start = i;
            while i < h.nx && super::mesh::height(h, i, j).is_some() {
                i += 1;
            }
            let a = super::mesh::node(h, start, j, 0.0);
            let b = super::mesh::node(h, i - 1, j, 0.0);
            let (hx, hy) = (h.dx.abs() / 2.0, h.dy.abs() / 2.0);
            let p = to_svg(a[0].min(b[0]) - hx, a[1] - hy);
            let q = to_svg(a[0].max(b[0]) + hx, a[1] + hy);
            out.push(Rect::new(p[0], p[1], q[0], q[1]));
        }
    }
    out
}

/// Whether a node of the height map was left unexplored.
fn has_unexplored(h: &crate::map3d::HeightMap) -> bool {
    (0..h.ny).any(|j| (0..h.nx).any(|i| super::mesh::height(h, i, j).is_none()))
}

/// Where labels' texts start (their baselines' left ends) \[mm\], by line; `None` for a label
/// left out.
type Spots = Vec<Option<[f64; 2]>>;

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
    /// The explored cells around the nodes, a box per run of them along a row.
    explored: Vec<Rect>,
    /// Whether a node of the height map was left unexplored.
    unexplored: bool,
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
        Drawing { sweeps, contours, edges, extent, explored: explored_runs(h), unexplored: has_unexplored(h) }
    }

    fn points(&self) -> impl Iterator<Item = [f64; 2]> + '_ {
        self.sweeps
            .iter()
            .flat_map(|s| [s.0, s.1])
            .chain(self.contours.iter().flat_map(|c| c.1.iter().flatten().copied()))
            .chain(self.edges.iter().flat_map(|e| e.0.iter().copied()))
            .chain(self.extent.iter().copied())
    }

    /// The legend's entries, in drawing order, for the drawing's unit `u` \[mm\] and the
    /// height range `range` \[m\] of the colours.
    fn legend(&self, u: f64, range: (f64, f64)) -> Vec<(Symbol, String)> {
        let line = |colour: &str, width: f64, dash| Symbol::Stroke { colour: colour.into(), width, dash };
        let mut l = Vec::new();
        if !self.sweeps.is_empty() {
            l.push((line(SWEEP, 0.2 * u, Some([1.5 * u, 1.0 * u])), "sweep track".to_string()));
        }
        let drawn = || self.contours.iter().filter(|c| !c.1.is_empty()).map(|c| c.0);
        if drawn().next().is_some() {
            for (which, z) in [
                ("lowest", drawn().fold(f64::INFINITY, f64::min)),
                ("highest", drawn().fold(f64::NEG_INFINITY, f64::max)),
            ] {
                let t = if range.1 > range.0 { (z - range.0) / (range.1 - range.0) } else { 0.5 };
                l.push((
                    line(&hex(line_colour(t)), 0.3 * u, None),
                    format!("contour, {which} {}", super::level_label_mm(z)),
                ));
            }
        }
        if self.edges.iter().any(|e| e.1 == CornerKind::Convex) {
            l.push((line(CONVEX, 0.8 * u, None), "convex edge (dihedral)".to_string()));
        }
        if self.edges.iter().any(|e| e.1 == CornerKind::Concave) {
            l.push((line(CONCAVE, 0.8 * u, None), "concave edge (dihedral)".to_string()));
        }
        if !self.explored.is_empty() {
            l.push((Symbol::Swatch { fill: EXPLORED.into(), outline: SWEEP.into() }, "explored".to_string()));
            if self.unexplored {
                l.push((
                    Symbol::Swatch { fill: "white".into(), outline: SWEEP.into() },
                    "unexplored (white)".to_string(),
                ));
            }
        }
        l
    }

    /// The drawing's data and its labels placed (the edges' first, then the contours'): the
    /// layout, and the labels' text positions (start of the baseline), by edge and by contour
    /// line of each level, `None` where a label was left out.
    fn place(&self, f: &Frame) -> (Layout, Spots, Vec<Spots>) {
        let u = f.u;
        let mut placer = Placer::new(f.label_area(), 0.2 * u);
        for (_, lines) in &self.contours {
            for l in lines {
                placer.line(l.iter().copied(), 0.2 * u);
            }
        }
        for (pts, _, _) in &self.edges {
            match pts.as_slice() {
                [p] => placer.marker(Rect::around(*p, 0.9 * u)),
                _ => placer.line(pts.iter().copied(), 0.45 * u),
            }
        }
        let fs = 0.9 * f.fs;
        let edges = self
            .edges
            .iter()
            .map(|(pts, kind, dihedral)| {
                if pts.is_empty() {
                    return None;
                }
                let (a, b) = (pts[(pts.len() - 1) / 2], pts[pts.len() / 2]);
                let mid = [(a[0] + b[0]) / 2.0, (a[1] + b[1]) / 2.0];
                let text = format!("{}°", fixed(*dihedral, 1));
                let bx = svg_box(&text, fs, 0.0, 0.0);
                // Where it always was first: left of a convex edge's middle, right of a concave
                // one's; then beside other points of it, then beyond its ends.
                let legacy = if *kind == CornerKind::Convex { -1.2 * u - bx.x1 } else { 1.2 * u };
                let mut candidates = vec![bx.shift(mid[0] + legacy, mid[1] + 0.35 * fs)];
                candidates.extend(along(&spread(pts, 9), (bx.width(), bx.height()), 1.0 * u, 0.5, 9, 4));
                placer.label(&text, mid, candidates).map(|r| [r.x0 - bx.x0, r.y0 - bx.y0])
            })
            .collect();
        let fs = 0.8 * f.fs;
        let levels = self.contours.len();
        let contours = self
            .contours
            .iter()
            .enumerate()
            .map(|(k, (z, lines))| {
                let text = super::level_label_mm(*z);
                let bx = svg_box(&text, fs, 0.0, 0.0);
                lines
                    .iter()
                    .map(|line| {
                        let v = label_vertex(line.len(), k, levels);
                        let p = *line.get(v)?;
                        let mut candidates = vec![bx.shift(p[0] + 0.8 * u, p[1] - 0.8 * u)];
                        let start = v as f64 / (line.len() - 1).max(1) as f64;
                        candidates.extend(along(line, (bx.width(), bx.height()), 0.6 * u, start, 16, 3));
                        placer.label(&text, p, candidates).map(|r| [r.x0 - bx.x0, r.y0 - bx.y0])
                    })
                    .collect()
            })
            .collect();
        let rows = self.legend(u, (0.0, 1.0)).len() as f64;
        let lx = f.hi[0] + f.margin;
        placer.legend_outside(Rect::new(lx, f.lo[1], f.view[0] + f.view[2], f.lo[1] + rows * f.row));
        (placer.finish(), edges, contours)
    }

    /// The frame of the drawing: the data's bounds (a placeholder when there is none) and the
    /// legend's rows.
    fn frame(&self) -> Frame {
        let rows = self.legend(1.0, (0.0, 1.0)).len();
        Frame::new(super::bounds(self.points()), ([0.0, -100.0], [100.0, 0.0]), rows, 45.0)
    }
}

/// What the plan view of `map` places, in its user units \[mm\]: the edges' and the contour
/// lines' labels clear of the lines, the edges and each other, and the legend (right of the
/// data).
pub fn layout(map: &Map3d) -> Layout {
    let d = Drawing::of(map);
    d.place(&d.frame()).0
}

/// The explored cells of the height map, filled light grey under everything (white is
/// unexplored).
fn explored(out: &mut impl FnMut(String), d: &Drawing) {
    if d.explored.is_empty() {
        return;
    }
    out(format!(r#"<g id="explored" fill="{EXPLORED}" stroke="none">"#));
    for r in &d.explored {
        out(format!(
            r#"<rect class="explored" x="{}" y="{}" width="{}" height="{}"/>"#,
            n(r.x0),
            n(r.y0),
            n(r.width()),
            n(r.height())
        ));
    }
    out("</g>".into());
}

/// The plan view as SVG text, ending in a newline.
pub fn render(map: &Map3d) -> String {
    let d = Drawing::of(map);
    let f = d.frame();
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
    let desc = format!(
        "{subtitle}. User units are millimetres; world x to the right, world y up (SVG y = -y). Map format {} version {}.",
        map.format, map.version
    );
    let (_, edge_at, contour_at) = d.place(&f);
    f.header(&mut out, &title, &desc, None);
    explored(&mut out, &d);
    sweep_tracks(&mut out, &d, f.u);
    contour_lines(&mut out, &d, &f, range, &contour_at);
    edge_lines(&mut out, &d, &f, &edge_at);
    if f.empty {
        f.note(&mut out, "no surface data in this map");
    }
    f.scale_bar(&mut out, INK);
    f.legend(&mut out, &d.legend(f.u, range), INK);
    f.titles(&mut out, &title, &subtitle, INK);
    s
}

/// The sweep tracks: dashed lines.
fn sweep_tracks(out: &mut impl FnMut(String), d: &Drawing, u: f64) {
    if d.sweeps.is_empty() {
        return;
    }
    out(format!(
        r#"<g id="sweeps" stroke="{SWEEP}" stroke-width="{}" stroke-dasharray="{} {}">"#,
        n(0.2 * u),
        n(1.5 * u),
        n(1.0 * u)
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

/// The contour lines, coloured by height, each labelled with its height where there was room
/// (`at`: the labels' text positions, by level and line).
fn contour_lines(
    out: &mut impl FnMut(String),
    d: &Drawing,
    l: &Frame,
    range: (f64, f64),
    at: &[Vec<Option<[f64; 2]>>],
) {
    out(format!(r#"<g id="contours" fill="none" stroke-width="{}" stroke-linejoin="round">"#, n(0.3 * l.u)));
    for ((z, lines), at) in d.contours.iter().zip(at) {
        let t = if range.1 > range.0 { (z - range.0) / (range.1 - range.0) } else { 0.5 };
        let colour = hex(line_colour(t));
        let name = super::level_name_mm(*z).replace('_', ".");
        out(format!(r#"<g class="contour-level" data-z-mm="{name}" stroke="{colour}">"#));
        for line in lines.iter().filter(|l| !l.is_empty()) {
            out(format!(r#"<path class="contour" d="{}"/>"#, path_d(line)));
        }
        for p in at.iter().flatten() {
            out(format!(
                r#"<text class="contour-label" x="{}" y="{}" stroke="none" fill="{colour}" font-family="{FONT}" font-size="{}">{}</text>"#,
                n(p[0]),
                n(p[1]),
                n(0.8 * l.fs),
                escape(&super::level_label_mm(*z))
            ));
        }
        out("</g>".into());
    }
    out("</g>".into());
}

/// The edges, coloured by kind, each labelled with its dihedral angle where there was room
/// (`at`: the labels' text positions, by edge).
fn edge_lines(out: &mut impl FnMut(String), d: &Drawing, l: &Frame, at: &[Option<[f64; 2]>]) {
    out(format!(
        r#"<g id="edges" fill="none" stroke-width="{}" stroke-linecap="round" font-family="{FONT}" font-size="{}">"#,
        n(0.8 * l.u),
        n(0.9 * l.fs)
    ));
    for ((pts, kind, dihedral), at) in d.edges.iter().zip(at).filter(|e| !e.0 .0.is_empty()) {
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
        if let Some(p) = at {
            out(format!(
                r#"<text class="edge-label {class}" x="{}" y="{}" fill="{colour}" stroke="none">{}</text>"#,
                n(p[0]),
                n(p[1]),
                escape(&label)
            ));
        }
    }
    out("</g>".into());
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
    fn labels_keep_off_the_lines_and_each_other_and_white_is_explained() {
        let m = box_map();
        let l = layout(&m);
        assert!(l.overlaps().is_empty(), "{:?}", l.overlaps());
        assert!(l.dropped.is_empty(), "dropped {:?}", l.dropped);
        let text = render(&m);
        let doc = parse(&text);
        assert!(!with_class(&doc, "explored").is_empty());
        let legend: Vec<&str> = doc
            .descendants()
            .find(|n| n.attribute("id") == Some("legend"))
            .unwrap()
            .descendants()
            .filter_map(|n| n.text())
            .collect();
        assert!(legend.contains(&"unexplored (white)") && legend.contains(&"explored"), "{legend:?}");
        // A fully explored map has no white to explain.
        let mut full = box_map();
        full.heightmap.z.iter_mut().flatten().for_each(|z| *z = Some(z.unwrap_or(0.0)));
        assert!(!render(&full).contains("unexplored"));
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
