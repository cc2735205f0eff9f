//! The map as a DXF R12 ASCII drawing (`$ACADVER AC1009`), the version every CAD tool reads.
//!
//! Drawing units are millimetres: DXF X = world x, DXF Y = world z (up), Z = 0 (a 999 comment
//! at the top of the file says so). Layers: `MAP` (the polyline, white/black), `CONVEX` (red)
//! and `CONCAVE` (blue) (each corner as a POINT with a TEXT label of its turn angle, `90.0°`
//! written with the `%%d` degree code), and `TRUTH` (the ground truth, grey, when given). R12 has
//! no LWPOLYLINE: polylines are POLYLINE / VERTEX / SEQEND. Coordinates have four decimals
//! (0.1 µm); text is ASCII (other characters become `?`); lines end in `\n`. The writer is
//! [`super::drawing::dxf::Dxf`], shared with the 3D export.

use super::drawing::dxf::Dxf;
use super::fixed;
use crate::map::ContourMap;
use crate::map::CornerKind;
use crate::math::Point;

/// The layers of the drawing with their AutoCAD colour index, in table order.
pub const LAYERS: [(&str, u8); 4] = [("MAP", 7), ("CONVEX", 1), ("CONCAVE", 5), ("TRUTH", 8)];

/// Metres to millimetres.
fn mm(p: [f64; 2]) -> [f64; 2] {
    [p[0] * 1000.0, p[1] * 1000.0]
}

/// The map as DXF R12 text; `truth` (x, z) \[m\] goes on layer `TRUTH`.
pub fn render(map: &ContourMap, truth: Option<&[Point]>) -> String {
    let line: Vec<[f64; 2]> = map.polyline.iter().map(|p| mm(*p)).collect();
    let truth: Vec<[f64; 2]> = truth.unwrap_or(&[]).iter().map(|p| mm([p.x, p.y])).collect();
    let corners: Vec<[f64; 2]> = map.discontinuities.iter().map(|d| mm(d.position)).collect();
    let (lo, hi) = super::drawing::bounds(line.iter().chain(&truth).chain(&corners).copied())
        .unwrap_or(([0.0; 2], [0.0; 2]));
    let size = (hi[0] - lo[0]).max(hi[1] - lo[1]);
    // Text and point markers scale with the drawing: 2 % of its size, at least 1 mm.
    let text_h = (size * 0.02).max(1.0);

    let title = format!(
        "haptimap contour map ({} version {}), {}",
        map.format,
        map.version,
        super::source_label(map)
    );
    let mut w = Dxf::new(
        &[&title, "Units: millimetres. X = world x (forward), Y = world z (up), Z = 0."],
        200 * (line.len() + truth.len() + corners.len()) + 4096,
    );
    w.header(lo, hi, Some(text_h));
    w.tables(&LAYERS, text_h);
    w.begin_entities();
    // Ground truth first, so that it is drawn under the map.
    if truth.len() >= 2 {
        w.polyline("TRUTH", &truth);
    }
    w.polyline("MAP", &line);
    for (d, p) in map.discontinuities.iter().zip(&corners) {
        let (layer, dy) = match d.kind {
            CornerKind::Convex => ("CONVEX", 0.8 * text_h),
            CornerKind::Concave => ("CONCAVE", -1.8 * text_h),
        };
        w.point_entity(layer, *p);
        w.text(layer, [p[0] + 0.8 * text_h, p[1] + dy], text_h, &format!("{}%%d", fixed(d.turn_deg, 1)));
    }
    w.finish()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::export::drawing::dxf::read::*;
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
}
