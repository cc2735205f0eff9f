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
//! text is ASCII; lines end in `\n`. The writer is the 2D export's
//! ([`crate::export::drawing::dxf::Dxf`]), given 3D points.

use super::level_name_mm;
use crate::export::drawing::dxf::Dxf;
use crate::export::fixed;
use crate::map::CornerKind;
use crate::map3d::Map3d;

/// The fixed layers with their AutoCAD colour index, in table order (after `0`).
pub const LAYERS: [(&str, u8); 3] = [("SWEEPS", 8), ("CONVEX", 1), ("CONCAVE", 5)];

/// Colours of the contour layers, by level index (cycled): green, cyan, yellow, magenta, orange,
/// light blue.
const CONTOUR_COLOURS: [u8; 6] = [3, 4, 2, 6, 30, 140];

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

    let title =
        format!("haptimap 3D map ({} version {}), {}", map.format, map.version, super::source_label(map));
    let mut w =
        Dxf::new(&[&title, "Units: millimetres. X, Y, Z = world x (forward), y (left), z (up)."], 4096);
    w.header(lo, hi, None);
    let contours_layers =
        layers.iter().enumerate().map(|(k, n)| (n.as_str(), CONTOUR_COLOURS[k % CONTOUR_COLOURS.len()]));
    let all_layers: Vec<(&str, u8)> = LAYERS.into_iter().chain(contours_layers).collect();
    w.tables(&all_layers, text_h);
    w.begin_entities();
    for s in &sweeps {
        w.polyline("SWEEPS", s);
    }
    for (layer, lines) in &contours {
        for l in lines {
            w.polyline(layer, l);
        }
    }
    for (e, pts) in map.edges.iter().zip(&edges) {
        let layer = match e.kind {
            CornerKind::Convex => "CONVEX",
            CornerKind::Concave => "CONCAVE",
        };
        w.polyline(layer, pts);
        if let Some(p) = pts.first() {
            let at = [p[0] + 0.8 * text_h, p[1], p[2] + 0.8 * text_h];
            w.text(layer, at, text_h, &format!("{}%%d", fixed(e.dihedral_deg, 1)));
        }
    }
    w.finish()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::export::drawing::dxf::read::{pairs, section};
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
