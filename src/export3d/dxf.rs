//! The 3D map as a DXF R12 ASCII drawing (`$ACADVER AC1009`, as the 2D export) of 3D
//! polylines, for CAD tools (FreeCAD, LibreCAD, AutoCAD).
//!
//! Drawing units are millimetres, DXF X, Y, Z = world x, y, z (a 999 comment at the top says
//! so). Layers: `SWEEPS` (grey: each sweep's polyline), `CONVEX` (red) and `CONCAVE` (blue):
//! each edge as a 3D polyline with a TEXT label of its dihedral angle (`90.0%%d`, the degree
//! code) at its first point, and one layer per contour level, `CONTOUR_<level in mm>` (see
//! [`super::level_name_mm`]: 0.005 m -> `CONTOUR_5`, 0.0125 m -> `CONTOUR_12_5`, the decimal
//! point written `_`, since R12 layer names allow only letters, digits, `$`, `-` and `_`),
//! each line a 3D polyline at the level's height. A 3D polyline is POLYLINE (flag 8) / VERTEX
//! (flag 32) / SEQEND; a line of one point is a POINT. Coordinates have four decimals (0.1 µm);
//! text is ASCII; lines end in `\n`.

use super::level_name_mm;
use crate::export::fixed;
use crate::map::CornerKind;
use crate::map3d::Map3d;

/// The fixed layers with their AutoCAD colour index, in table order (after `0`).
pub const LAYERS: [(&str, u8); 3] = [("SWEEPS", 8), ("CONVEX", 1), ("CONCAVE", 5)];

/// Colours of the contour layers, by level index (cycled): green, cyan, yellow, magenta, orange,
/// light blue.
const CONTOUR_COLOURS: [u8; 6] = [3, 4, 2, 6, 30, 140];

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
    /// A point with base group code `code` (10, 11, ...) \[mm\].
    fn xyz(&mut self, code: u16, p: [f64; 3]) {
        self.num(code, p[0]);
        self.num(code + 10, p[1]);
        self.num(code + 20, p[2]);
    }
    /// A 3D polyline (two or more points) or a POINT (one) on `layer`, points in mm.
    fn polyline3d(&mut self, layer: &str, pts: &[[f64; 3]]) {
        match pts.len() {
            0 => {}
            1 => {
                self.pair(0, "POINT");
                self.pair(8, layer);
                self.xyz(10, pts[0]);
            }
            _ => {
                self.pair(0, "POLYLINE");
                self.pair(8, layer);
                self.int(66, 1);
                self.xyz(10, [0.0; 3]);
                self.int(70, 8);
                for p in pts {
                    self.pair(0, "VERTEX");
                    self.pair(8, layer);
                    self.xyz(10, *p);
                    self.int(70, 32);
                }
                self.pair(0, "SEQEND");
                self.pair(8, layer);
            }
        }
    }
}

/// Metres to millimetres.
fn mm(p: [f64; 3]) -> [f64; 3] {
    p.map(|v| v * 1000.0)
}

/// The contour layer of a level \[m\]: `CONTOUR_5`, `CONTOUR_12_5`.
pub fn contour_layer(level: f64) -> String {
    format!("CONTOUR_{}", level_name_mm(level))
}

/// The contour layers of the map, each once, in the order of the levels.
fn contour_layers(map: &Map3d) -> Vec<String> {
    let mut names: Vec<String> = Vec::new();
    for c in &map.contours {
        let n = contour_layer(c.z);
        if !names.contains(&n) {
            names.push(n);
        }
    }
    names
}

/// The map as DXF R12 text.
pub fn render(map: &Map3d) -> String {
    let sweeps: Vec<Vec<[f64; 3]>> =
        map.sweeps.iter().map(|s| s.polyline.iter().map(|p| mm(*p)).collect()).collect();
    let edges: Vec<Vec<[f64; 3]>> =
        map.edges.iter().map(|e| e.points.iter().map(|p| mm(*p)).collect()).collect();
    let contours: Vec<(String, Vec<Vec<[f64; 3]>>)> = map
        .contours
        .iter()
        .map(|c| {
            let lines = c.lines.iter().map(|l| l.iter().map(|p| mm([p[0], p[1], c.z])).collect()).collect();
            (contour_layer(c.z), lines)
        })
        .collect();
    let all = sweeps.iter().chain(&edges).chain(contours.iter().flat_map(|c| &c.1)).flatten().copied();
    let (lo, hi) = super::bounds(all).unwrap_or(([0.0; 3], [0.0; 3]));
    let size = (0..3).map(|k| hi[k] - lo[k]).fold(0.0, f64::max);
    // Text scales with the drawing: 2 % of its size, at least 1 mm.
    let text_h = (size * 0.02).max(1.0);
    let layers = contour_layers(map);

    let mut w = Writer { s: String::with_capacity(4096) };
    w.pair(
        999,
        &super::mesh::ascii_line(&format!(
            "haptimap 3D map ({} version {}), {}",
            map.format,
            map.version,
            super::source_label(map)
        )),
    );
    w.pair(999, "Units: millimetres. X, Y, Z = world x (forward), y (left), z (up).");
    header(&mut w, lo, hi);
    tables(&mut w, &layers, text_h);
    w.pair(0, "SECTION");
    w.pair(2, "BLOCKS");
    w.pair(0, "ENDSEC");

    w.pair(0, "SECTION");
    w.pair(2, "ENTITIES");
    for s in &sweeps {
        w.polyline3d("SWEEPS", s);
    }
    for (layer, lines) in &contours {
        for l in lines {
            w.polyline3d(layer, l);
        }
    }
    for (e, pts) in map.edges.iter().zip(&edges) {
        let layer = match e.kind {
            CornerKind::Convex => "CONVEX",
            CornerKind::Concave => "CONCAVE",
        };
        w.polyline3d(layer, pts);
        if let Some(p) = pts.first() {
            w.pair(0, "TEXT");
            w.pair(8, layer);
            w.xyz(10, [p[0] + 0.8 * text_h, p[1], p[2] + 0.8 * text_h]);
            w.num(40, text_h);
            w.pair(1, &format!("{}%%d", fixed(e.dihedral_deg, 1)));
            w.pair(7, "STANDARD");
        }
    }
    w.pair(0, "ENDSEC");
    w.pair(0, "EOF");
    w.s
}

/// The HEADER section: version, insertion base, extents and limits \[mm\].
fn header(w: &mut Writer, lo: [f64; 3], hi: [f64; 3]) {
    w.pair(0, "SECTION");
    w.pair(2, "HEADER");
    w.pair(9, "$ACADVER");
    w.pair(1, "AC1009");
    w.pair(9, "$INSBASE");
    w.xyz(10, [0.0; 3]);
    w.pair(9, "$EXTMIN");
    w.xyz(10, lo);
    w.pair(9, "$EXTMAX");
    w.xyz(10, hi);
    w.pair(9, "$LIMMIN");
    w.num(10, lo[0]);
    w.num(20, lo[1]);
    w.pair(9, "$LIMMAX");
    w.num(10, hi[0]);
    w.num(20, hi[1]);
    w.pair(0, "ENDSEC");
}

/// The TABLES section: the line type, the layers (`0`, the fixed ones, the contour levels) and
/// the text style.
fn tables(w: &mut Writer, contour_layers: &[String], text_h: f64) {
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
    w.int(70, (1 + LAYERS.len() + contour_layers.len()) as i64);
    let contours = contour_layers
        .iter()
        .enumerate()
        .map(|(k, n)| (n.as_str(), CONTOUR_COLOURS[k % CONTOUR_COLOURS.len()]));
    for (name, colour) in [("0", 7)].into_iter().chain(LAYERS).chain(contours) {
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
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::export::dxf::read::{pairs, section};
    use crate::export3d::fixture::{box_map, empty_map};

    #[test]
    fn layers_and_polylines_read_back() {
        let m = box_map();
        let text = render(&m);
        assert!(text.is_ascii());
        let layers: Vec<String> = section(&text, "TABLES")
            .iter()
            .filter(|t| t.kind == "LAYER")
            .map(|t| t.get(2).unwrap().to_string())
            .collect();
        assert_eq!(
            layers,
            ["0", "SWEEPS", "CONVEX", "CONCAVE", "CONTOUR_5", "CONTOUR_12_5", "CONTOUR_55", "CONTOUR_105"]
        );
        let ents = section(&text, "ENTITIES");
        let polylines =
            |layer: &str| ents.iter().filter(|e| e.kind == "POLYLINE" && e.get(8) == Some(layer)).count();
        assert_eq!(polylines("SWEEPS"), 2);
        assert_eq!(polylines("CONVEX"), 2);
        assert_eq!(polylines("CONCAVE"), 2);
        assert_eq!(polylines("CONTOUR_5"), 2);
        assert_eq!(polylines("CONTOUR_12_5"), 1);
        assert!(ents.iter().filter(|e| e.kind == "POLYLINE").all(|e| e.get(70) == Some("8")));
        // Contour vertices are at their level's height, in mm.
        let z: Vec<f64> = ents
            .iter()
            .filter(|e| e.kind == "VERTEX" && e.get(8) == Some("CONTOUR_55"))
            .map(|e| e.num(30))
            .collect();
        assert_eq!(z.len(), 10);
        assert!(z.iter().all(|z| (z - 55.0).abs() < 1e-9), "{z:?}");
        let sweep: Vec<[f64; 3]> = ents
            .iter()
            .filter(|e| e.kind == "VERTEX" && e.get(8) == Some("SWEEPS"))
            .map(|e| [e.num(10), e.num(20), e.num(30)])
            .take(6)
            .collect();
        for (v, p) in sweep.iter().zip(&m.sweeps[0].polyline) {
            for k in 0..3 {
                assert!((v[k] - p[k] * 1000.0).abs() < 1e-9, "{v:?} vs {p:?}");
            }
        }
        let labels: Vec<&str> = ents.iter().filter(|e| e.kind == "TEXT").map(|e| e.get(1).unwrap()).collect();
        assert_eq!(labels, ["90.0%%d", "90.5%%d", "91.0%%d", "91.5%%d"]);
        assert_eq!(pairs(&text).last().unwrap(), &(0, "EOF".to_string()));
    }

    #[test]
    fn an_empty_map_is_still_a_drawing() {
        let text = render(&empty_map());
        assert!(section(&text, "ENTITIES").is_empty());
        assert!(text.ends_with("  0\nEOF\n"));
    }
}
