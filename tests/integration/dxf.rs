//! A DXF file (R12, as `export` writes it) read back as its group codes, for the export tests:
//! the version, the layer table, and the entities with their polylines put together. (The
//! conformance suite opens the same files with a CAD library, Python's ezdxf, and audits them.)

/// An entity: its type (`POINT`, `TEXT`, `POLYLINE`, `VERTEX`, …) and its group codes.
pub struct Entity {
    pub kind: String,
    pub codes: Vec<(i32, String)>,
}

impl Entity {
    /// The value of the first group `code`.
    pub fn get(&self, code: i32) -> Option<&str> {
        self.codes.iter().find(|c| c.0 == code).map(|c| c.1.as_str())
    }

    pub fn layer(&self) -> &str {
        self.get(8).expect("an entity on a layer")
    }

    fn number(&self, code: i32) -> f64 {
        self.get(code).unwrap_or_else(|| panic!("{} without group {code}", self.kind)).parse().unwrap()
    }
}

/// A POLYLINE with its VERTEX entities.
pub struct Polyline {
    pub layer: String,
    /// Flag 8 of group 70: a 3D polyline.
    pub is_3d: bool,
    pub vertices: Vec<[f64; 3]>,
}

pub struct Dxf {
    /// `$ACADVER`.
    pub version: String,
    /// The names in the LAYER table.
    pub layers: Vec<String>,
    /// The ENTITIES section, in order.
    pub entities: Vec<Entity>,
}

/// Reads `text` as (group code, value) pairs, section by section.
pub fn read(text: &str) -> Dxf {
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len() % 2, 0, "DXF is pairs of lines");
    let pairs: Vec<(i32, &str)> = lines
        .chunks(2)
        .map(|p| (p[0].trim().parse().unwrap_or_else(|e| panic!("group code {:?}: {e}", p[0])), p[1].trim()))
        .collect();
    assert_eq!(pairs.last(), Some(&(0, "EOF")), "DXF ends with EOF");
    let version = pairs.windows(2).find(|p| p[0] == (9, "$ACADVER")).map(|p| p[1].1.to_string());
    let mut dxf = Dxf { version: version.unwrap_or_default(), layers: Vec::new(), entities: Vec::new() };
    let mut section = "";
    let mut k = 0;
    while k < pairs.len() {
        let (code, value) = pairs[k];
        k += 1;
        if code != 0 {
            continue;
        }
        match value {
            "SECTION" => section = pairs[k].1,
            "ENDSEC" => section = "",
            _ => {}
        }
        let mut codes = Vec::new();
        while k < pairs.len() && pairs[k].0 != 0 {
            codes.push((pairs[k].0, pairs[k].1.to_string()));
            k += 1;
        }
        let e = Entity { kind: value.to_string(), codes };
        match section {
            "TABLES" if e.kind == "LAYER" => dxf.layers.push(e.get(2).expect("a layer name").to_string()),
            "ENTITIES" if e.kind != "SECTION" => dxf.entities.push(e),
            _ => {}
        }
    }
    dxf
}

impl Dxf {
    /// How many entities of `kind` are on `layer`.
    pub fn count(&self, kind: &str, layer: &str) -> usize {
        self.entities.iter().filter(|e| e.kind == kind && e.layer() == layer).count()
    }

    /// The polylines, each with its vertices up to its SEQEND.
    pub fn polylines(&self) -> Vec<Polyline> {
        let mut out: Vec<Polyline> = Vec::new();
        let mut open = false;
        for e in &self.entities {
            match e.kind.as_str() {
                "POLYLINE" => {
                    assert!(!open, "a POLYLINE inside a POLYLINE");
                    let flags: i32 = e.get(70).unwrap_or("0").parse().unwrap();
                    out.push(Polyline {
                        layer: e.layer().to_string(),
                        is_3d: flags & 8 != 0,
                        vertices: Vec::new(),
                    });
                    open = true;
                }
                "VERTEX" => {
                    assert!(open, "a VERTEX outside a POLYLINE");
                    out.last_mut().unwrap().vertices.push([e.number(10), e.number(20), e.number(30)]);
                }
                "SEQEND" => {
                    assert!(open, "a SEQEND without a POLYLINE");
                    open = false;
                }
                _ => {}
            }
        }
        assert!(!open, "a POLYLINE without its SEQEND");
        out
    }

    /// The polylines on `layer`.
    pub fn polylines_on(&self, layer: &str) -> Vec<Polyline> {
        self.polylines().into_iter().filter(|p| p.layer == layer).collect()
    }

    /// The TEXT entities: (layer, text).
    pub fn texts(&self) -> Vec<(String, String)> {
        self.entities
            .iter()
            .filter(|e| e.kind == "TEXT")
            .map(|e| (e.layer().to_string(), e.get(1).unwrap_or("").to_string()))
            .collect()
    }
}
