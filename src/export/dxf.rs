//! The map as a DXF R12 ASCII drawing (`$ACADVER AC1009`), the version every CAD tool reads.
//!
//! Drawing units are millimetres: DXF X = world x, DXF Y = world z (up), Z = 0 (a 999 comment
//! at the top of the file says so). Layers: `MAP` (the polyline, white/black), `CONVEX` (red)
//! and `CONCAVE` (blue) (each corner as a POINT with a TEXT label of its turn angle, `90.0°`
//! written with the `%%d` degree code), and `TRUTH` (the ground truth, grey, when given). R12 has
//! no LWPOLYLINE: polylines are POLYLINE / VERTEX / SEQEND. Coordinates have four decimals
//! (0.1 µm); text is ASCII (other characters become `?`); lines end in `\n`.

use super::fixed;
use crate::map::ContourMap;
use crate::map::CornerKind;
use crate::math::Point;

/// The layers of the drawing with their AutoCAD colour index, in table order.
pub const LAYERS: [(&str, u8); 4] = [("MAP", 7), ("CONVEX", 1), ("CONCAVE", 5), ("TRUTH", 8)];

/// Decimals of every coordinate \[mm\].
const DECIMALS: usize = 4;

/// A DXF text being written: group-code / value pairs.
struct Writer {
    s: String,
}

impl Writer {
    fn pair(&mut self, code: u16, value: &str) {
        self.s.push_str(&format!("{code:>3}\n{value}\n"));
    }
    fn int(&mut self, code: u16, value: i64) {
        self.pair(code, &value.to_string());
    }
    fn num(&mut self, code: u16, value: f64) {
        self.pair(code, &fixed(value, DECIMALS));
    }
    /// A point (x, y, 0) with base group code `code` (10, 11, ...) \[mm\].
    fn xy(&mut self, code: u16, p: [f64; 2]) {
        self.num(code, p[0]);
        self.num(code + 10, p[1]);
        self.num(code + 20, 0.0);
    }
    fn polyline(&mut self, layer: &str, pts: &[[f64; 2]]) {
        self.pair(0, "POLYLINE");
        self.pair(8, layer);
        self.int(66, 1);
        self.xy(10, [0.0, 0.0]);
        self.int(70, 0);
        for p in pts {
            self.pair(0, "VERTEX");
            self.pair(8, layer);
            self.xy(10, *p);
            self.int(70, 0);
        }
        self.pair(0, "SEQEND");
        self.pair(8, layer);
    }
}

/// Text safe for a DXF R12 string: printable ASCII, anything else as `?`.
fn ascii(s: &str) -> String {
    s.chars().map(|c| if (' '..='~').contains(&c) { c } else { '?' }).collect()
}

/// Metres to millimetres.
fn mm(p: [f64; 2]) -> [f64; 2] {
    [p[0] * 1000.0, p[1] * 1000.0]
}

/// The map as DXF R12 text; `truth` (x, z) \[m\] goes on layer `TRUTH`.
pub fn render(map: &ContourMap, truth: Option<&[Point]>) -> String {
    let line: Vec<[f64; 2]> = map.polyline.iter().map(|p| mm(*p)).collect();
    let truth: Vec<[f64; 2]> = truth.unwrap_or(&[]).iter().map(|p| mm([p.x, p.y])).collect();
    let corners: Vec<[f64; 2]> = map.discontinuities.iter().map(|d| mm(d.position)).collect();
    let all = || line.iter().chain(&truth).chain(&corners).filter(|p| p[0].is_finite() && p[1].is_finite());
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for p in all() {
        for k in 0..2 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    if !lo[0].is_finite() {
        (lo, hi) = ([0.0; 2], [0.0; 2]);
    }
    let size = (hi[0] - lo[0]).max(hi[1] - lo[1]);
    // Text and point markers scale with the drawing: 2 % of its size, at least 1 mm.
    let text_h = (size * 0.02).max(1.0);

    let mut w = Writer { s: String::with_capacity(200 * (line.len() + truth.len() + corners.len()) + 4096) };
    w.pair(
        999,
        &ascii(&format!(
            "haptimap contour map ({} version {}), {}",
            map.format,
            map.version,
            super::source_label(map)
        )),
    );
    w.pair(999, "Units: millimetres. X = world x (forward), Y = world z (up), Z = 0.");

    w.pair(0, "SECTION");
    w.pair(2, "HEADER");
    w.pair(9, "$ACADVER");
    w.pair(1, "AC1009");
    w.pair(9, "$INSBASE");
    w.xy(10, [0.0, 0.0]);
    w.pair(9, "$EXTMIN");
    w.xy(10, lo);
    w.pair(9, "$EXTMAX");
    w.xy(10, hi);
    w.pair(9, "$LIMMIN");
    w.num(10, lo[0]);
    w.num(20, lo[1]);
    w.pair(9, "$LIMMAX");
    w.num(10, hi[0]);
    w.num(20, hi[1]);
    // Points drawn as a circle with a cross (34), sized like the text.
    w.pair(9, "$PDMODE");
    w.int(70, 34);
    w.pair(9, "$PDSIZE");
    w.num(40, text_h);
    w.pair(0, "ENDSEC");

    w.pair(0, "SECTION");
    w.pair(2, "TABLES");
    w.pair(0, "TABLE");
    w.pair(2, "LTYPE");
    w.int(70, 1);
    w.pair(0, "LTYPE");
    w.pair(2, "CONTINUOUS");
    w.int(70, 0);
    w.pair(3, "Solid line");
    w.int(72, 65);
    w.int(73, 0);
    w.num(40, 0.0);
    w.pair(0, "ENDTAB");
    w.pair(0, "TABLE");
    w.pair(2, "LAYER");
    w.int(70, LAYERS.len() as i64 + 1);
    for (name, colour) in [("0", 7)].into_iter().chain(LAYERS) {
        w.pair(0, "LAYER");
        w.pair(2, name);
        w.int(70, 0);
        w.int(62, i64::from(colour));
        w.pair(6, "CONTINUOUS");
    }
    w.pair(0, "ENDTAB");
    w.pair(0, "TABLE");
    w.pair(2, "STYLE");
    w.int(70, 1);
    w.pair(0, "STYLE");
    w.pair(2, "STANDARD");
    w.int(70, 0);
    w.num(40, 0.0);
    w.num(41, 1.0);
    w.num(50, 0.0);
    w.int(71, 0);
    w.num(42, text_h);
    w.pair(3, "txt");
    w.pair(4, "");
    w.pair(0, "ENDTAB");
    w.pair(0, "ENDSEC");

    w.pair(0, "SECTION");
    w.pair(2, "BLOCKS");
    w.pair(0, "ENDSEC");

    w.pair(0, "SECTION");
    w.pair(2, "ENTITIES");
    // Ground truth first, so that it is drawn under the map.
    if truth.len() >= 2 {
        w.polyline("TRUTH", &truth);
    }
    match line.len() {
        0 => {}
        1 => {
            w.pair(0, "POINT");
            w.pair(8, "MAP");
            w.xy(10, line[0]);
        }
        _ => w.polyline("MAP", &line),
    }
    for (d, p) in map.discontinuities.iter().zip(&corners) {
        let (layer, dy) = match d.kind {
            CornerKind::Convex => ("CONVEX", 0.8 * text_h),
            CornerKind::Concave => ("CONCAVE", -1.8 * text_h),
        };
        w.pair(0, "POINT");
        w.pair(8, layer);
        w.xy(10, *p);
        w.pair(0, "TEXT");
        w.pair(8, layer);
        w.xy(10, [p[0] + 0.8 * text_h, p[1] + dy]);
        w.num(40, text_h);
        w.pair(1, &format!("{}%%d", fixed(d.turn_deg, 1)));
        w.pair(7, "STANDARD");
    }
    w.pair(0, "ENDSEC");
    w.pair(0, "EOF");
    w.s
}

/// A minimal reader of DXF group-code / value pairs, for the tests.
#[cfg(test)]
pub(crate) mod read {
    /// One entity: its type and its pairs (without the leading `0`).
    #[derive(Debug)]
    pub struct Entity {
        pub kind: String,
        pub pairs: Vec<(u16, String)>,
    }

    impl Entity {
        /// The first value of group `code`.
        pub fn get(&self, code: u16) -> Option<&str> {
            self.pairs.iter().find(|(c, _)| *c == code).map(|(_, v)| v.as_str())
        }
        /// The first value of group `code` as a number.
        pub fn num(&self, code: u16) -> f64 {
            self.get(code).and_then(|v| v.trim().parse().ok()).unwrap_or(f64::NAN)
        }
    }

    /// Every pair of the text; panics on an odd line count or a bad code.
    pub fn pairs(text: &str) -> Vec<(u16, String)> {
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines.len() % 2, 0, "odd number of lines");
        lines
            .chunks(2)
            .map(|c| {
                (
                    c[0].trim().parse().unwrap_or_else(|_| panic!("bad group code {:?}", c[0])),
                    c[1].to_string(),
                )
            })
            .collect()
    }

    /// The `0`-delimited records of section `name` (entities of ENTITIES, tables of TABLES).
    pub fn section(text: &str, name: &str) -> Vec<Entity> {
        let p = pairs(text);
        let start = p
            .windows(2)
            .position(|w| w[0] == (0, "SECTION".into()) && w[1] == (2, name.into()))
            .unwrap_or_else(|| panic!("no {name} section"));
        let mut out: Vec<Entity> = Vec::new();
        for (code, value) in &p[start + 2..] {
            if *code == 0 {
                if value == "ENDSEC" {
                    return out;
                }
                out.push(Entity { kind: value.clone(), pairs: Vec::new() });
            } else if let Some(e) = out.last_mut() {
                e.pairs.push((*code, value.clone()));
            }
        }
        panic!("section {name} has no ENDSEC");
    }
}

#[cfg(test)]
mod tests {
    use super::read::*;
    use super::*;
    use crate::export::fixture::{stool_map, stool_truth};

    #[test]
    fn header_layers_and_entities_read_back() {
        let m = stool_map();
        let truth = stool_truth();
        let text = render(&m, Some(&truth));
        assert!(text.is_ascii());
        let p = pairs(&text);
        assert_eq!(p[0].0, 999);
        assert!(p[1].1.contains("millimetres"));
        assert_eq!(p.last().unwrap(), &(0, "EOF".to_string()));
        let header = section(&text, "HEADER");
        assert!(header.is_empty(), "header variables are not 0-records");
        let hp: Vec<_> = {
            let i = p.iter().position(|x| x.1 == "$ACADVER").unwrap();
            p[i..i + 2].to_vec()
        };
        assert_eq!(hp[1], (1, "AC1009".to_string()));

        let tables = section(&text, "TABLES");
        let layers: Vec<(&str, &str)> = tables
            .iter()
            .filter(|t| t.kind == "LAYER")
            .map(|t| (t.get(2).unwrap(), t.get(62).unwrap()))
            .collect();
        assert_eq!(layers, [("0", "7"), ("MAP", "7"), ("CONVEX", "1"), ("CONCAVE", "5"), ("TRUTH", "8")]);

        let ents = section(&text, "ENTITIES");
        // TRUTH polyline: POLYLINE + 6 VERTEX + SEQEND; MAP likewise; 4 x (POINT + TEXT).
        let kinds: Vec<&str> = ents.iter().map(|e| e.kind.as_str()).collect();
        assert_eq!(kinds.iter().filter(|k| **k == "POLYLINE").count(), 2);
        assert_eq!(kinds.iter().filter(|k| **k == "SEQEND").count(), 2);
        assert_eq!(kinds.iter().filter(|k| **k == "POINT").count(), 4);
        assert_eq!(kinds.iter().filter(|k| **k == "TEXT").count(), 4);
        let map_vertices: Vec<[f64; 2]> = ents
            .iter()
            .filter(|e| e.kind == "VERTEX" && e.get(8) == Some("MAP"))
            .map(|e| [e.num(10), e.num(20)])
            .collect();
        assert_eq!(map_vertices.len(), m.polyline.len());
        for (v, p) in map_vertices.iter().zip(&m.polyline) {
            assert!(
                (v[0] - p[0] * 1000.0).abs() < 1e-9 && (v[1] - p[1] * 1000.0).abs() < 1e-9,
                "{v:?} vs {p:?}"
            );
        }
        let truth_vertices = ents.iter().filter(|e| e.kind == "VERTEX" && e.get(8) == Some("TRUTH")).count();
        assert_eq!(truth_vertices, truth.len());
        // The truth comes first (drawn underneath).
        assert_eq!(ents[0].kind, "POLYLINE");
        assert_eq!(ents[0].get(8), Some("TRUTH"));

        let points: Vec<&Entity> = ents.iter().filter(|e| e.kind == "POINT").collect();
        let texts: Vec<&Entity> = ents.iter().filter(|e| e.kind == "TEXT").collect();
        for ((pt, tx), d) in points.iter().zip(&texts).zip(&m.discontinuities) {
            let layer = if d.kind == CornerKind::Convex { "CONVEX" } else { "CONCAVE" };
            assert_eq!(pt.get(8), Some(layer));
            assert_eq!(tx.get(8), Some(layer));
            assert!((pt.num(10) - d.position[0] * 1000.0).abs() < 1e-9);
            assert!((pt.num(20) - d.position[1] * 1000.0).abs() < 1e-9);
            assert_eq!(tx.get(1).unwrap(), format!("{:.1}%%d", d.turn_deg));
        }
    }

    #[test]
    fn without_truth_there_is_no_truth_entity() {
        let text = render(&stool_map(), None);
        let ents = section(&text, "ENTITIES");
        assert!(ents.iter().all(|e| e.get(8) != Some("TRUTH")));
        assert_eq!(ents.iter().filter(|e| e.kind == "POLYLINE").count(), 1);
    }

    #[test]
    fn an_empty_map_is_still_a_drawing() {
        let mut m = stool_map();
        m.polyline.clear();
        m.discontinuities.clear();
        let text = render(&m, None);
        assert!(section(&text, "ENTITIES").is_empty());
        assert!(text.ends_with("  0\nEOF\n"));
    }

    #[test]
    fn text_is_ascii() {
        assert_eq!(ascii("stoöl\n°"), "sto?l??");
    }
}
