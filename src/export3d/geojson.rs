//! The 3D map as an RFC 7946 GeoJSON FeatureCollection: one `LineString` feature per contour
//! line (coordinates `[x, y]`, properties `kind: "contour"`, `z` the level \[m\], `z_mm`, the
//! `level` and `line` indices), then one 3D `LineString` per edge (coordinates `[x, y, z]`,
//! properties `kind` (`convex` or `concave`), `dihedral_deg`, `confidence`, `sweeps`,
//! `direction` and `index`).
//!
//! Coordinates are metres in the scan's local world frame (x forward, y left), NOT longitude
//! and latitude: viewers that assume WGS 84 (QGIS without a project CRS) show the map near
//! (0°, 0°). The top-level foreign member `description` says so. A line of fewer than two
//! points has a `null` geometry (a LineString needs two positions).

use crate::map3d::Map3d;
use serde_json::{json, Value};

/// The top-level `description` of every export.
pub const DESCRIPTION: &str = "haptimap 3D surface map. Coordinates are metres in the local world \
    frame of the scan (x forward, y left, z up), not longitude/latitude; contour lines are [x, y] \
    at the height of their `z` property, edges [x, y, z].";

/// A LineString geometry, or `null` for fewer than two points.
fn line_string<T: serde::Serialize>(points: &[T]) -> Value {
    if points.len() < 2 {
        Value::Null
    } else {
        json!({ "type": "LineString", "coordinates": points })
    }
}

/// The map as GeoJSON text (pretty-printed), ending in a newline.
pub fn render(map: &Map3d) -> String {
    let mut features = Vec::new();
    for (level, c) in map.contours.iter().enumerate() {
        for (line, pts) in c.lines.iter().enumerate() {
            features.push(json!({
                "type": "Feature",
                "geometry": line_string(pts),
                "properties": {
                    "kind": "contour",
                    "z": c.z,
                    "z_mm": super::level_name_mm(c.z).replace('_', "."),
                    "level": level,
                    "line": line,
                },
            }));
        }
    }
    for (index, e) in map.edges.iter().enumerate() {
        features.push(json!({
            "type": "Feature",
            "geometry": line_string(&e.points),
            "properties": {
                "kind": e.kind.as_str(),
                "dihedral_deg": e.dihedral_deg,
                "confidence": e.confidence,
                "sweeps": e.sweeps,
                "direction": e.direction,
                "index": index,
            },
        }));
    }
    let fc = json!({
        "type": "FeatureCollection",
        "description": DESCRIPTION,
        "source": super::source_label(map),
        "features": features,
    });
    serde_json::to_string_pretty(&fc).expect("a JSON value always serialises") + "\n"
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::export3d::fixture::{box_map, empty_map};

    #[test]
    fn contour_lines_then_edges() {
        let m = box_map();
        let v: Value = serde_json::from_str(&render(&m)).unwrap();
        assert_eq!(v["type"], "FeatureCollection");
        let f = v["features"].as_array().unwrap();
        // 2 + 1 + 2 + 2 contour lines, 4 edges.
        assert_eq!(f.len(), 7 + 4);
        let z: Vec<f64> = f[..7].iter().map(|x| x["properties"]["z"].as_f64().unwrap()).collect();
        assert_eq!(z, [0.005, 0.005, 0.0125, 0.055, 0.055, 0.105, 0.105]);
        assert!(f[..7].iter().all(|x| x["properties"]["kind"] == "contour"));
        assert_eq!(f[2]["properties"]["z_mm"], "12.5");
        let c: Vec<[f64; 2]> = serde_json::from_value(f[0]["geometry"]["coordinates"].clone()).unwrap();
        assert_eq!(c, m.contours[0].lines[0]);
        for (x, e) in f[7..].iter().zip(&m.edges) {
            assert_eq!(x["geometry"]["type"], "LineString");
            let c: Vec<[f64; 3]> = serde_json::from_value(x["geometry"]["coordinates"].clone()).unwrap();
            assert_eq!(c, e.points);
            assert_eq!(x["properties"]["kind"], e.kind.as_str());
            assert_eq!(x["properties"]["dihedral_deg"], e.dihedral_deg);
        }
    }

    #[test]
    fn an_empty_map_has_no_features_and_a_short_line_no_geometry() {
        let v: Value = serde_json::from_str(&render(&empty_map())).unwrap();
        assert_eq!(v["features"], json!([]));
        let mut m = box_map();
        m.edges[0].points.truncate(1);
        let v: Value = serde_json::from_str(&render(&m)).unwrap();
        assert!(v["features"][7]["geometry"].is_null());
    }
}
