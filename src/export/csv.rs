//! The map as one CSV table: a `vertex` row per polyline vertex, then a `corner` row per
//! discontinuity. Lengths are metres, angles degrees, times seconds, numbers in Rust's `{}`
//! Display (shortest round-trip form).
//!
//! Columns ([`HEADER`]):
//! - `record`: `vertex` or `corner`;
//! - `index`: the vertex's index in the polyline (for a corner: the index of its vertex, so a
//!   corner row joins its vertex row);
//! - `x`, `z`: position \[m\];
//! - `kind`, `turn_deg`, `interior_deg`, `confidence`, `t`: the corner's fields (empty on
//!   vertex rows), see [`crate::map::Discontinuity`].

use crate::map::ContourMap;
use std::fmt::Write;

/// The CSV header.
pub const HEADER: &str = "record,index,x,z,kind,turn_deg,interior_deg,confidence,t";

/// The map as CSV text, ending in a newline.
pub fn render(map: &ContourMap) -> String {
    let mut s = String::with_capacity(64 * (map.polyline.len() + map.discontinuities.len() + 1));
    s.push_str(HEADER);
    s.push('\n');
    for (i, p) in map.polyline.iter().enumerate() {
        // Writing to a String cannot fail.
        let _ = writeln!(s, "vertex,{i},{},{},,,,,", p[0], p[1]);
    }
    for d in &map.discontinuities {
        let _ = writeln!(
            s,
            "corner,{},{},{},{},{},{},{},{}",
            d.vertex,
            d.position[0],
            d.position[1],
            d.kind.as_str(),
            d.turn_deg,
            d.interior_deg,
            d.confidence,
            d.t
        );
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::export::fixture::stool_map;

    #[test]
    fn rows_parse_back_to_the_map() {
        let m = stool_map();
        let text = render(&m);
        let mut lines = text.lines();
        assert_eq!(lines.next(), Some(HEADER));
        let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
        assert!(rows.iter().all(|r| r.len() == 9), "ragged rows");
        let vertices: Vec<_> = rows.iter().filter(|r| r[0] == "vertex").collect();
        let corners: Vec<_> = rows.iter().filter(|r| r[0] == "corner").collect();
        assert_eq!(vertices.len(), m.polyline.len());
        assert_eq!(corners.len(), m.discontinuities.len());
        assert_eq!(vertices.len() + corners.len(), rows.len());
        for (i, (r, p)) in vertices.iter().zip(&m.polyline).enumerate() {
            assert_eq!(r[1].parse::<usize>().unwrap(), i);
            assert_eq!(r[2].parse::<f64>().unwrap(), p[0]);
            assert_eq!(r[3].parse::<f64>().unwrap(), p[1]);
            assert!(r[4..].iter().all(|c| c.is_empty()), "vertex row with corner fields: {r:?}");
        }
        for (r, d) in corners.iter().zip(&m.discontinuities) {
            assert_eq!(r[1].parse::<usize>().unwrap(), d.vertex);
            assert_eq!(r[2].parse::<f64>().unwrap(), d.position[0]);
            assert_eq!(r[3].parse::<f64>().unwrap(), d.position[1]);
            assert_eq!(r[4], d.kind.as_str());
            assert_eq!(r[5].parse::<f64>().unwrap(), d.turn_deg);
            assert_eq!(r[6].parse::<f64>().unwrap(), d.interior_deg);
            assert_eq!(r[7].parse::<f64>().unwrap(), d.confidence);
            assert_eq!(r[8].parse::<f64>().unwrap(), d.t);
        }
        // Vertex rows come first.
        assert!(rows[..m.polyline.len()].iter().all(|r| r[0] == "vertex"));
    }

    #[test]
    fn an_empty_map_is_just_the_header() {
        let mut m = stool_map();
        m.polyline.clear();
        m.discontinuities.clear();
        assert_eq!(render(&m), format!("{HEADER}\n"));
    }
}
