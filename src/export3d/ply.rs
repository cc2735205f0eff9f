//! The contact cloud as binary little-endian PLY: one vertex per cloud point, its position and
//! unit normal as six `float` (IEEE f32) properties, the layout MeshLab, CloudCompare and
//! Blender read:
//!
//! ```text
//! ply
//! format binary_little_endian 1.0
//! comment haptimap.map3d version 1 contact cloud, metres, world frame (z up): SOURCE
//! element vertex N
//! property float x
//! property float y
//! property float z
//! property float nx
//! property float ny
//! property float nz
//! end_header
//! ```
//!
//! then N × 24 bytes. An empty cloud gives `element vertex 0` and no data.

use crate::map3d::Map3d;

/// The names of the vertex properties, in file order.
pub const PROPERTIES: [&str; 6] = ["x", "y", "z", "nx", "ny", "nz"];

/// The PLY header for `n` vertices, ending with `end_header\n`.
pub fn header(map: &Map3d, n: usize) -> String {
    let mut s = String::from("ply\nformat binary_little_endian 1.0\n");
    s.push_str(&format!(
        "comment {} version {} contact cloud, metres, world frame (z up): {}\n",
        crate::export::ascii(&map.format),
        map.version,
        crate::export::ascii(&super::source_label(map))
    ));
    s.push_str(&format!("element vertex {n}\n"));
    for p in PROPERTIES {
        s.push_str(&format!("property float {p}\n"));
    }
    s.push_str("end_header\n");
    s
}

/// The cloud as PLY bytes (see the module documentation).
pub fn render(map: &Map3d) -> Vec<u8> {
    let mut out = header(map, map.cloud.len()).into_bytes();
    out.reserve(24 * map.cloud.len());
    for p in &map.cloud {
        for v in p {
            out.extend_from_slice(&(*v as f32).to_le_bytes());
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::export3d::fixture::{box_map, empty_map};

    /// Splits a PLY file into its header lines and its data.
    fn split(b: &[u8]) -> (Vec<String>, &[u8]) {
        let end = b.windows(11).position(|w| w == b"end_header\n").expect("end_header") + 11;
        let head = std::str::from_utf8(&b[..end]).unwrap().lines().map(String::from).collect();
        (head, &b[end..])
    }

    #[test]
    fn header_and_values_read_back() {
        let m = box_map();
        let b = render(&m);
        let (head, data) = split(&b);
        assert_eq!(head[0], "ply");
        assert_eq!(head[1], "format binary_little_endian 1.0");
        assert!(head[2].starts_with("comment "));
        assert_eq!(head[3], format!("element vertex {}", m.cloud.len()));
        let props: Vec<&str> =
            head[4..10].iter().map(|l| l.strip_prefix("property float ").unwrap()).collect();
        assert_eq!(props, PROPERTIES);
        assert_eq!(head[10], "end_header");
        assert_eq!(data.len(), 24 * m.cloud.len());
        for (k, p) in m.cloud.iter().enumerate() {
            for (c, want) in p.iter().enumerate() {
                let o = 24 * k + 4 * c;
                let v = f32::from_le_bytes(data[o..o + 4].try_into().unwrap());
                assert_eq!(v, *want as f32, "point {k} property {c}");
            }
        }
    }

    #[test]
    fn an_empty_cloud_is_a_header_only() {
        let b = render(&empty_map());
        let (head, data) = split(&b);
        assert!(head.contains(&"element vertex 0".to_string()));
        assert!(data.is_empty());
    }
}
