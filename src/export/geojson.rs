//! The map as an RFC 7946 GeoJSON FeatureCollection: one `LineString` feature for the polyline
//! (with the map's metadata as properties), then one `Point` feature per discontinuity.
//!
//! Coordinates are `[x, z]` in metres of the local world motion plane, NOT longitude and
//! latitude: GeoJSON viewers that assume WGS 84 will show the map near (0°, 0°). The top-level
//! foreign member `description` says so (RFC 7946 §6.1 allows foreign members). A polyline of
//! fewer than two vertices has a `null` geometry (a LineString needs two positions).

use crate::map::ContourMap;
use serde::Serialize;

/// The top-level `description` of every export.
pub const DESCRIPTION: &str = "haptimap contour map. Coordinates are [x, z] in metres in the \
    local world x-z plane of the exploration (x forward, z up), not longitude/latitude.";

#[derive(Serialize)]
struct Collection<'a> {
    #[serde(rename = "type")]
    kind: &'static str,
    description: &'static str,
    features: Vec<Feature<'a>>,
}

#[derive(Serialize)]
struct Feature<'a> {
    #[serde(rename = "type")]
    kind: &'static str,
    geometry: Option<Geometry>,
    properties: Properties<'a>,
}

#[derive(Serialize)]
#[serde(tag = "type", content = "coordinates")]
enum Geometry {
    LineString(Vec<[f64; 2]>),
    Point([f64; 2]),
}

#[derive(Serialize)]
#[serde(untagged)]
enum Properties<'a> {
    Map(MapProps<'a>),
    Corner(CornerProps),
}

#[derive(Serialize)]
struct MapProps<'a> {
    feature: &'static str,
    format: &'a str,
    version: u32,
    units: &'a str,
    frame: &'a str,
    plane: &'a str,
    tool: &'a crate::map::ToolInfo,
    source: SourceProps<'a>,
    vertices: usize,
    length: f64,
}

#[derive(Serialize)]
struct SourceProps<'a> {
    kind: &'a str,
    #[serde(skip_serializing_if = "Option::is_none")]
    scene: Option<&'a str>,
    #[serde(skip_serializing_if = "Option::is_none")]
    method: Option<&'a str>,
    #[serde(skip_serializing_if = "Option::is_none")]
    log: Option<&'a str>,
}

#[derive(Serialize)]
struct CornerProps {
    feature: &'static str,
    index: usize,
    kind: &'static str,
    turn_deg: f64,
    interior_deg: f64,
    confidence: f64,
    t: f64,
    vertex: usize,
}

/// The map as GeoJSON text (pretty-printed), ending in a newline.
///
/// The polyline feature's properties: `feature` (`polyline`), `format` (the map's, normally
/// `haptimap.map`), `version`, `units` (`m`), `frame`, `plane` (`xz`), `tool`, `source` (`kind`,
/// `scene`, `method`, `log`), `vertices` and `length` \[m\]. A corner's: `feature` (`corner`),
/// `index` (its number), `kind`, `turn_deg`, `interior_deg`, `confidence`, `t` \[s\] and `vertex`.
pub fn render(map: &ContourMap) -> String {
    let s = &map.source;
    let line = Feature {
        kind: "Feature",
        geometry: (map.polyline.len() >= 2).then(|| Geometry::LineString(map.polyline.clone())),
        properties: Properties::Map(MapProps {
            feature: "polyline",
            format: &map.format,
            version: map.version,
            units: &map.units,
            frame: &map.frame,
            plane: &map.plane,
            tool: &map.tool,
            source: SourceProps {
                kind: &s.kind,
                scene: s.scene.as_deref(),
                method: s.method.as_deref(),
                log: s.log.as_deref(),
            },
            vertices: map.polyline.len(),
            length: crate::map::model::round_len(map.length()),
        }),
    };
    let mut features = vec![line];
    features.extend(map.discontinuities.iter().enumerate().map(|(i, d)| Feature {
        kind: "Feature",
        geometry: Some(Geometry::Point(d.position)),
        properties: Properties::Corner(CornerProps {
            feature: "corner",
            index: i,
            kind: d.kind.as_str(),
            turn_deg: d.turn_deg,
            interior_deg: d.interior_deg,
            confidence: d.confidence,
            t: d.t,
            vertex: d.vertex,
        }),
    }));
    let fc = Collection { kind: "FeatureCollection", description: DESCRIPTION, features };
    // These plain structs always serialise (serde_json writes a non-finite number as `null`).
    serde_json::to_string_pretty(&fc).expect("GeoJSON always serialises") + "\n"
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::export::fixture::stool_map;
    use serde_json::Value;

    #[test]
    fn parses_back_with_the_polyline_and_corners() {
        let m = stool_map();
        let v: Value = serde_json::from_str(&render(&m)).unwrap();
        assert_eq!(v["type"], "FeatureCollection");
        assert!(v["description"].as_str().unwrap().contains("metres"));
        let f = v["features"].as_array().unwrap();
        assert_eq!(f.len(), 1 + m.discontinuities.len());
        assert_eq!(f[0]["type"], "Feature");
        assert_eq!(f[0]["geometry"]["type"], "LineString");
        let coords: Vec<[f64; 2]> = serde_json::from_value(f[0]["geometry"]["coordinates"].clone()).unwrap();
        assert_eq!(coords, m.polyline);
        let p = &f[0]["properties"];
        assert_eq!(p["format"], "haptimap.map");
        assert_eq!(p["version"], 1);
        assert_eq!(p["units"], "m");
        assert_eq!(p["plane"], "xz");
        assert_eq!(p["tool"]["roller_radius"], 0.02);
        assert_eq!(p["source"]["scene"], "stool");
        assert_eq!(p["source"]["method"], "m1");
        assert!(p["source"].get("log").is_none());
        for (i, (c, d)) in f[1..].iter().zip(&m.discontinuities).enumerate() {
            assert_eq!(c["geometry"]["type"], "Point");
            let pos: [f64; 2] = serde_json::from_value(c["geometry"]["coordinates"].clone()).unwrap();
            assert_eq!(pos, d.position);
            let q = &c["properties"];
            assert_eq!(q["index"], i);
            assert_eq!(q["kind"], d.kind.as_str());
            assert_eq!(q["turn_deg"], d.turn_deg);
            assert_eq!(q["interior_deg"], d.interior_deg);
            assert_eq!(q["confidence"], d.confidence);
            assert_eq!(q["t"], d.t);
            assert_eq!(q["vertex"], d.vertex);
        }
    }

    #[test]
    fn a_short_polyline_has_a_null_geometry() {
        let mut m = stool_map();
        m.polyline.truncate(1);
        m.discontinuities.clear();
        let v: Value = serde_json::from_str(&render(&m)).unwrap();
        let f = v["features"].as_array().unwrap();
        assert_eq!(f.len(), 1);
        assert!(f[0]["geometry"].is_null());
        assert_eq!(f[0]["properties"]["vertices"], 1);
    }
}
