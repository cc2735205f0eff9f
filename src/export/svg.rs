//! The map as a hand-written SVG 1.1 drawing for browsers and Inkscape.
//!
//! User units are millimetres and the document's width and height are given in `mm`, so the
//! drawing prints at 1:1. World z is up: SVG y = −z. From the bottom up: the ground truth (light
//! grey, when given), the roller-axis path (thin green), the contact normals (short orange arrows
//! from the contact points, about every [`NORMAL_SPACING_MM`] of path, mapped samples only), the
//! map polyline (`<path id="map-polyline">`), the corners (convex: red filled triangle, concave:
//! blue open circle, each with its turn angle `90.0°`), then a scale bar, a legend and a title
//! (the frame of [`super::drawing::frame`], shared with the 3D plan view). A corner's label goes
//! where it covers no line (truth, axis path, normals, map), no marker and no other label
//! ([`crate::plot::placer`]; [`layout`] says where): above right of a convex corner or below
//! right of a concave one when that is free, else around the corner; a label with no room
//! anywhere is left out. The legend is right of the data, over none of it. The viewBox fits the
//! data with a margin; every number has three decimals (1 µm).

use super::drawing::frame::{Frame, Symbol};
use super::drawing::svg::{escape, num as n, path_d, FONT};
use super::fixed;
use crate::map::ContourMap;
use crate::map::CornerKind;
use crate::math::Point;
use crate::plot::placer::{around, Compass, Layout, Placer, Rect};
use crate::plot::text::svg_box;

pub use super::drawing::svg::scale_bar_length;

/// Path length between two drawn normals \[mm\].
pub const NORMAL_SPACING_MM: f64 = 5.0;

const TRUTH: &str = "#c8c8c8";
const MAP: &str = "#1a1a1a";
const AXIS: &str = "#2ca02c";
const NORMAL: &str = "#ff7f0e";
const CONVEX: &str = "#d62728";
const CONCAVE: &str = "#1f77b4";

/// World (x, z) \[m\] to SVG user units \[mm\], y down.
fn to_svg(p: [f64; 2]) -> [f64; 2] {
    [p[0] * 1000.0, -p[1] * 1000.0]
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

    /// The legend's entries, in drawing order, for the drawing's unit `u` \[mm\].
    fn legend(&self, u: f64) -> Vec<(Symbol, String)> {
        let stroke = |colour: &str, width: f64| Symbol::Stroke { colour: colour.into(), width, dash: None };
        let mut legend = Vec::new();
        if self.truth.len() >= 2 {
            legend.push((stroke(TRUTH, 1.2 * u), "ground truth".to_string()));
        }
        legend.push((stroke(MAP, 0.4 * u), "map polyline".to_string()));
        if self.axis.len() >= 2 {
            legend.push((stroke(AXIS, 0.15 * u), "roller axis path".to_string()));
        }
        if !self.normals.is_empty() {
            legend.push((
                Symbol::Arrow { colour: NORMAL.into(), width: 0.15 * u },
                "contact normals".to_string(),
            ));
        }
        if self.corners.iter().any(|c| c.1 == CornerKind::Convex) {
            legend.push((Symbol::Triangle { colour: CONVEX.into() }, "convex corner".to_string()));
        }
        if self.corners.iter().any(|c| c.1 == CornerKind::Concave) {
            legend.push((Symbol::Ring { colour: CONCAVE.into() }, "concave corner".to_string()));
        }
        legend
    }

    /// The drawing's data and its corners' labels placed: the layout, and each label's text
    /// position (start of its baseline), by corner, `None` where it was left out.
    fn place(&self, f: &Frame) -> (Layout, Vec<Option<[f64; 2]>>) {
        let u = f.u;
        let mut placer = Placer::new(f.label_area(), 0.2 * u);
        if self.truth.len() >= 2 {
            placer.line(self.truth.iter().copied(), 0.6 * u);
        }
        placer.line(self.axis.iter().copied(), 0.1 * u);
        let len = normal_len(u);
        for (p, dir) in &self.normals {
            placer.line([*p, [p[0] + dir[0] * len, p[1] + dir[1] * len]], 0.35 * u);
        }
        placer.line(self.line.iter().copied(), 0.25 * u);
        for (p, kind, _) in &self.corners {
            placer.marker(match kind {
                CornerKind::Convex => Rect::new(p[0] - u, p[1] - 1.2 * u, p[0] + u, p[1] + 0.6 * u),
                CornerKind::Concave => Rect::around(*p, 1.15 * u),
            });
        }
        let fs = 0.9 * f.fs;
        let at = self
            .corners
            .iter()
            .map(|(p, kind, turn)| {
                let label = corner_label(*turn);
                let b = svg_box(&label, fs, 0.0, 0.0);
                // The place it always had first (above right of a convex corner, below right
                // of a concave one), then around the corner, on rings farther out.
                let (legacy, first) = match kind {
                    CornerKind::Convex => ([1.5 * u, -1.5 * u], Compass::NE),
                    CornerKind::Concave => ([1.5 * u, 3.0 * u], Compass::SE),
                };
                let mut candidates = vec![b.shift(p[0] + legacy[0], p[1] + legacy[1])];
                candidates.extend(around(*p, (b.width(), b.height()), 1.6 * u, first, 4));
                placer.label(&label, *p, candidates).map(|r| [r.x0 - b.x0, r.y0 - b.y0])
            })
            .collect();
        let rows = self.legend(u).len() as f64;
        let lx = f.hi[0] + f.margin;
        placer.legend_outside(Rect::new(lx, f.lo[1], f.view[0] + f.view[2], f.lo[1] + rows * f.row));
        (placer.finish(), at)
    }

    /// The frame of the drawing: the data's bounds (a placeholder when there is none) and the
    /// legend's rows.
    fn frame(&self) -> Frame {
        let rows = self.legend(1.0).len();
        Frame::new(super::drawing::bounds(self.points().copied()), ([0.0, -50.0], [100.0, 0.0]), rows, 40.0)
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

/// What the drawing of the map (and of the ground truth `truth`, (x, z) \[m\]) places, in its
/// user units \[mm\]: the corners' labels clear of the lines, the markers and each other, and
/// the legend (right of the data).
pub fn layout(map: &ContourMap, truth: Option<&[Point]>) -> Layout {
    let d = Drawing::of(map, truth);
    d.place(&d.frame()).0
}

/// The map (and the ground truth `truth`, (x, z) \[m\]) as SVG text, ending in a newline.
pub fn render(map: &ContourMap, truth: Option<&[Point]>) -> String {
    let d = Drawing::of(map, truth);
    let f = d.frame();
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
    let desc = format!(
        "{subtitle}. User units are millimetres; x to the right, world z up (SVG y = -z). Map format {} version {}.",
        map.format, map.version
    );
    let defs = format!(
        r#"<defs><marker id="arrow" viewBox="0 0 10 10" refX="9" refY="5" markerWidth="4" markerHeight="4" orient="auto"><path d="M0,0 L10,5 L0,10 z" fill="{NORMAL}"/></marker></defs>"#
    );
    let (_, at) = d.place(&f);
    f.header(&mut out, &title, &desc, Some(&defs));
    paths(&mut out, &d, f.u);
    normal_arrows(&mut out, &d, f.u);
    polyline(&mut out, &d, f.u);
    corner_marks(&mut out, &d, &f, &at);
    if f.empty {
        f.note(&mut out, "no polyline in this map");
    }
    f.scale_bar(&mut out, MAP);
    f.legend(&mut out, &d.legend(f.u), MAP);
    f.titles(&mut out, &title, &subtitle, MAP);
    s
}

/// The ground truth and the roller-axis path.
fn paths(out: &mut impl FnMut(String), d: &Drawing, u: f64) {
    if d.truth.len() >= 2 {
        out(format!(
            r#"<path id="truth" d="{}" fill="none" stroke="{TRUTH}" stroke-width="{}" stroke-linejoin="round" stroke-linecap="round"/>"#,
            path_d(&d.truth),
            n(1.2 * u)
        ));
    }
    if d.axis.len() >= 2 {
        out(format!(
            r#"<path id="axis-path" d="{}" fill="none" stroke="{AXIS}" stroke-width="{}" stroke-linejoin="round"/>"#,
            path_d(&d.axis),
            n(0.15 * u)
        ));
    }
}

/// The length of a drawn normal for the drawing's unit `u` \[mm\].
fn normal_len(u: f64) -> f64 {
    (3.0 * u).clamp(3.0, 15.0)
}

/// The contact normals as arrows.
fn normal_arrows(out: &mut impl FnMut(String), d: &Drawing, u: f64) {
    if d.normals.is_empty() {
        return;
    }
    let len = normal_len(u);
    out(format!(
        r#"<g id="normals" stroke="{NORMAL}" stroke-width="{}" marker-end="url(#arrow)">"#,
        n(0.15 * u)
    ));
    for (p, dir) in &d.normals {
        out(format!(
            r#"<line x1="{}" y1="{}" x2="{}" y2="{}"/>"#,
            n(p[0]),
            n(p[1]),
            n(p[0] + dir[0] * len),
            n(p[1] + dir[1] * len)
        ));
    }
    out("</g>".into());
}

/// The map polyline (a dot when it has one vertex).
fn polyline(out: &mut impl FnMut(String), d: &Drawing, u: f64) {
    match d.line.len() {
        0 => {}
        1 => out(format!(
            r#"<circle id="map-polyline" cx="{}" cy="{}" r="{}" fill="{MAP}"/>"#,
            n(d.line[0][0]),
            n(d.line[0][1]),
            n(0.4 * u)
        )),
        _ => out(format!(
            r#"<path id="map-polyline" d="{}" fill="none" stroke="{MAP}" stroke-width="{}" stroke-linejoin="round" stroke-linecap="round"/>"#,
            path_d(&d.line),
            n(0.4 * u)
        )),
    }
}

/// The text of a corner's label: its turn.
fn corner_label(turn: f64) -> String {
    format!("{}°", fixed(turn, 1))
}

/// The corners: convex as red filled triangles, concave as blue open circles, each labelled
/// with its turn where there was room (`at`: the labels' text positions, by corner).
fn corner_marks(out: &mut impl FnMut(String), d: &Drawing, f: &Frame, at: &[Option<[f64; 2]>]) {
    let u = f.u;
    out(format!(r#"<g id="corners" font-family="{FONT}" font-size="{}">"#, n(0.9 * f.fs)));
    for ((p, kind, turn), at) in d.corners.iter().zip(at) {
        let label = corner_label(*turn);
        let (x, y) = (p[0], p[1]);
        let class = match kind {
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
                ("convex", CONVEX)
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
                ("concave", CONCAVE)
            }
        };
        if let Some(at) = at {
            out(format!(
                r#"<text class="corner-label {}" x="{}" y="{}" fill="{}">{}</text>"#,
                class.0,
                n(at[0]),
                n(at[1]),
                class.1,
                escape(&label)
            ));
        }
    }
    out("</g>".into());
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
    fn every_corner_label_is_placed_off_the_normals_the_paths_and_the_markers() {
        let (m, truth) = (stool_map(), stool_truth());
        let l = layout(&m, Some(&truth));
        assert!(l.overlaps().is_empty(), "{:?}", l.overlaps());
        assert_eq!(l.labels.len(), 4, "dropped {:?}", l.dropped);
        // With normals along the top, the convex labels' old place, above right, is on them:
        // they move.
        let mut m = m;
        let top: Vec<crate::map::MapSample> = (0..48)
            .map(|i| {
                let x = 0.1 + f64::from(i) * 5.0 / 1000.0;
                crate::map::MapSample {
                    t: 10.0 + f64::from(i) / 10.0,
                    axis: [x, 0.13],
                    point: [x, 0.11],
                    normal: [0.0, 1.0],
                    force: 10.0,
                    mapped: true,
                }
            })
            .collect();
        m.samples.as_mut().unwrap().extend(top);
        let l = layout(&m, Some(&truth));
        assert!(l.overlaps().is_empty(), "{:?}", l.overlaps());
        assert_eq!(l.labels.len(), 4, "dropped {:?}", l.dropped);
        let d = Drawing::of(&m, Some(&truth));
        let f = d.frame();
        let old = svg_box("90.4°", 0.9 * f.fs, d.corners[1].0[0] + 1.5 * f.u, d.corners[1].0[1] - 1.5 * f.u);
        assert!(l.lines.iter().any(|x| x.hits(&old)), "the old place is free");
        assert!(!l.labels[1].rect.intersects(&old));
        // The text is where the layout put it.
        let text = render(&m, Some(&truth));
        let doc = parse(&text);
        let label = doc.descendants().find(|n| n.text() == Some("90.4°")).unwrap();
        let x: f64 = label.attribute("x").unwrap().parse().unwrap();
        assert!((x - (l.labels[1].rect.x0 - svg_box("90.4°", 0.9 * f.fs, 0.0, 0.0).x0)).abs() < 1e-3);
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
}
