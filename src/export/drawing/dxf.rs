//! A DXF R12 ASCII drawing being written (`$ACADVER AC1009`, the version every CAD tool reads),
//! for the 2D and the 3D map exports.
//!
//! The writer holds group-code / value pairs and writes the sections in their order: comments
//! (999), HEADER (version, insertion base, extents, limits, and optionally the point display),
//! TABLES (the `CONTINUOUS` line type, the layers, the `STANDARD` text style), an empty BLOCKS
//! section, then ENTITIES — polylines, points and texts — and EOF.
//!
//! The dimension is the length `N` of the points given: `[f64; 2]` points are written as
//! (x, y, 0) and their polylines are plain (flags 0), `[f64; 3]` points as (x, y, z) and their
//! polylines are 3D polylines (POLYLINE flag 8, VERTEX flag 32). R12 has no LWPOLYLINE: a
//! polyline is POLYLINE / VERTEX … / SEQEND. Coordinates have [`DECIMALS`] decimals; text is
//! printable ASCII ([`crate::export::ascii`]); lines end in `\n`.

use crate::export::{ascii, fixed};

/// Decimals of every coordinate (0.1 µm when the drawing units are millimetres).
pub const DECIMALS: usize = 4;

/// A DXF R12 text being written (see the module documentation).
#[derive(Clone, Debug, Default)]
pub struct Dxf {
    s: String,
}

impl Dxf {
    /// A drawing that starts with one 999 comment per line of `comments` (made ASCII), with
    /// room for about `capacity` bytes.
    pub fn new(comments: &[&str], capacity: usize) -> Self {
        let mut d = Dxf { s: String::with_capacity(capacity) };
        for c in comments {
            d.pair(999, &ascii(c));
        }
        d
    }

    /// One group-code / value pair: the code right-aligned in three columns, then the value.
    pub fn pair(&mut self, code: u16, value: &str) {
        self.s.push_str(&format!("{code:>3}\n{value}\n"));
    }

    /// An integer value.
    pub fn int(&mut self, code: u16, value: i64) {
        self.pair(code, &value.to_string());
    }

    /// A real value with [`DECIMALS`] decimals.
    pub fn num(&mut self, code: u16, value: f64) {
        self.pair(code, &fixed(value, DECIMALS));
    }

    /// A point with base group code `code` (10, 11, …): x at `code`, y at `code + 10`, z at
    /// `code + 20` (0 for a 2D point).
    pub fn point<const N: usize>(&mut self, code: u16, p: [f64; N]) {
        self.num(code, p[0]);
        self.num(code + 10, p[1]);
        self.num(code + 20, if N > 2 { p[2] } else { 0.0 });
    }

    /// The HEADER section: version, insertion base, extents `lo` … `hi` and limits (their x and
    /// y); with `point_size`, points are displayed as a circle with a cross of that size.
    pub fn header<const N: usize>(&mut self, lo: [f64; N], hi: [f64; N], point_size: Option<f64>) {
        self.pair(0, "SECTION");
        self.pair(2, "HEADER");
        self.pair(9, "$ACADVER");
        self.pair(1, "AC1009");
        self.pair(9, "$INSBASE");
        self.point(10, [0.0; N]);
        self.pair(9, "$EXTMIN");
        self.point(10, lo);
        self.pair(9, "$EXTMAX");
        self.point(10, hi);
        self.pair(9, "$LIMMIN");
        self.num(10, lo[0]);
        self.num(20, lo[1]);
        self.pair(9, "$LIMMAX");
        self.num(10, hi[0]);
        self.num(20, hi[1]);
        if let Some(size) = point_size {
            // Points drawn as a circle with a cross (34), sized like the text.
            self.pair(9, "$PDMODE");
            self.int(70, 34);
            self.pair(9, "$PDSIZE");
            self.num(40, size);
        }
        self.pair(0, "ENDSEC");
    }

    /// The TABLES section: the `CONTINUOUS` line type, the layer `0` and then `layers` (name,
    /// AutoCAD colour index) in their order, and the `STANDARD` text style of height `text_h`.
    pub fn tables(&mut self, layers: &[(&str, u8)], text_h: f64) {
        self.pair(0, "SECTION");
        self.pair(2, "TABLES");
        self.pair(0, "TABLE");
        self.pair(2, "LTYPE");
        self.int(70, 1);
        self.pair(0, "LTYPE");
        self.pair(2, "CONTINUOUS");
        self.int(70, 0);
        self.pair(3, "Solid line");
        self.int(72, 65);
        self.int(73, 0);
        self.num(40, 0.0);
        self.pair(0, "ENDTAB");
        self.pair(0, "TABLE");
        self.pair(2, "LAYER");
        self.int(70, layers.len() as i64 + 1);
        for (name, colour) in [("0", 7)].iter().chain(layers) {
            self.pair(0, "LAYER");
            self.pair(2, name);
            self.int(70, 0);
            self.int(62, i64::from(*colour));
            self.pair(6, "CONTINUOUS");
        }
        self.pair(0, "ENDTAB");
        self.pair(0, "TABLE");
        self.pair(2, "STYLE");
        self.int(70, 1);
        self.pair(0, "STYLE");
        self.pair(2, "STANDARD");
        self.int(70, 0);
        self.num(40, 0.0);
        self.num(41, 1.0);
        self.num(50, 0.0);
        self.int(71, 0);
        self.num(42, text_h);
        self.pair(3, "txt");
        self.pair(4, "");
        self.pair(0, "ENDTAB");
        self.pair(0, "ENDSEC");
    }

    /// The (empty) BLOCKS section, then the start of the ENTITIES section.
    pub fn begin_entities(&mut self) {
        self.pair(0, "SECTION");
        self.pair(2, "BLOCKS");
        self.pair(0, "ENDSEC");
        self.pair(0, "SECTION");
        self.pair(2, "ENTITIES");
    }

    /// A POINT entity on `layer`.
    pub fn point_entity<const N: usize>(&mut self, layer: &str, p: [f64; N]) {
        self.pair(0, "POINT");
        self.pair(8, layer);
        self.point(10, p);
    }

    /// A polyline through `pts` on `layer` (a 3D polyline for 3D points); a POINT when there
    /// is one point, nothing when there is none.
    pub fn polyline<const N: usize>(&mut self, layer: &str, pts: &[[f64; N]]) {
        let (flags, vertex_flags) = if N > 2 { (8, 32) } else { (0, 0) };
        match pts {
            [] => {}
            [p] => self.point_entity(layer, *p),
            _ => {
                self.pair(0, "POLYLINE");
                self.pair(8, layer);
                self.int(66, 1);
                self.point(10, [0.0; N]);
                self.int(70, flags);
                for p in pts {
                    self.pair(0, "VERTEX");
                    self.pair(8, layer);
                    self.point(10, *p);
                    self.int(70, vertex_flags);
                }
                self.pair(0, "SEQEND");
                self.pair(8, layer);
            }
        }
    }

    /// A TEXT entity on `layer` at `at`, `height` high, in the `STANDARD` style (`text` made
    /// ASCII; `%%d` is the degree sign).
    pub fn text<const N: usize>(&mut self, layer: &str, at: [f64; N], height: f64, text: &str) {
        self.pair(0, "TEXT");
        self.pair(8, layer);
        self.point(10, at);
        self.num(40, height);
        self.pair(1, &ascii(text));
        self.pair(7, "STANDARD");
    }

    /// Ends the ENTITIES section and the file; the text.
    pub fn finish(mut self) -> String {
        self.pair(0, "ENDSEC");
        self.pair(0, "EOF");
        self.s
    }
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
    use super::*;

    #[test]
    fn points_are_written_in_their_dimension() {
        let mut d = Dxf::new(&["a°"], 0);
        d.point(10, [1.0, 2.0]);
        d.point(11, [1.0, 2.0, 3.5]);
        let text = d.s.clone();
        assert_eq!(
            text,
            "999\na?\n 10\n1.0000\n 20\n2.0000\n 30\n0.0000\n 11\n1.0000\n 21\n2.0000\n 31\n3.5000\n"
        );
    }

    #[test]
    fn a_3d_polyline_is_flagged_and_a_short_one_is_a_point() {
        let mut d = Dxf::new(&[], 0);
        d.polyline("A", &[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0]]);
        d.polyline("B", &[[0.0, 0.0]]);
        d.polyline::<2>("C", &[]);
        let text = d.finish();
        assert!(text.contains(" 70\n8\n") && text.contains(" 70\n32\n"), "{text}");
        assert!(text.contains("  0\nPOINT\n  8\nB\n"), "{text}");
        assert!(!text.contains("\nC\n"), "{text}");
        assert!(text.ends_with("  0\nENDSEC\n  0\nEOF\n"));
    }
}
