//! The map3d file of a map fused from synthetic sweeps of a ball over a box
//! (`tests/common/maps.rs`): its four edges, the unexplored nodes written as nulls, and the
//! file read back as the map. (The conformance suite validates the same map against the shipped
//! JSON Schema, src/map3d/map3d.schema.json, with the reference Python implementation.)

use crate::maps::fused_box;
use haptimap::map3d::Map3d;
use std::path::Path;

#[test]
fn a_fused_map_has_its_edges_and_reads_back() {
    let map = fused_box();
    assert_eq!(map.edges.len(), 4, "{:#?}", map.edges);
    assert!(map.heightmap.z.iter().flatten().any(Option::is_none), "nulls are exercised");
    let text = map.to_json();
    assert_eq!(Map3d::from_json(&text, Path::new("box.map3d.json")).expect("reads back"), map);
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert!(v["heightmap"]["z"]
        .as_array()
        .unwrap()
        .iter()
        .flat_map(|r| r.as_array().unwrap())
        .any(|z| z.is_null()));
}
