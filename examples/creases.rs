//! What a scan's map made of each true crease: `cargo run --release --example creases --
//! SCENE MAP3D`. Each crease the sweeps cross, with the best edge of its kind and the share of
//! the crease it lies along; each false edge with its points. For finding out why a crease was
//! missed; the counts are the metrics JSON's.

use haptimap::map3d::eval::{crease_matches, MATCH_SHARE};
use haptimap::map3d::{Map3d, SurfaceTruth};
use std::path::Path;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let [_, scene, map] = args.as_slice() else {
        return Err("usage: creases SCENE MAP3D".into());
    };
    let scene = haptimap::scene3d::resolve3d(scene)?;
    let map = Map3d::load(Path::new(map))?;
    let (matches, false_edges) = crease_matches(&map, &scene.truth().creases(), map.heightmap.dy);
    let p = |q: &[f64; 3]| format!("({:.4} {:.4} {:.4})", q[0], q[1], q[2]);
    for m in matches.iter().filter(|m| m.crossed) {
        let c = &m.crease;
        let verdict = match m.best {
            Some((s, k)) if s >= MATCH_SHARE => {
                format!("matched by edge {k} ({:.0}%, {}°)", s * 100.0, map.edges[k].dihedral_deg)
            }
            Some((s, k)) => format!("MISSED: best edge {k} along {:.0}%", s * 100.0),
            None => "MISSED: no edge of its kind".into(),
        };
        println!(
            "{:?} {:.1}° {} – {}: {verdict}",
            c.kind,
            c.dihedral_deg,
            p(&[c.a.x, c.a.y, c.a.z]),
            p(&[c.b.x, c.b.y, c.b.z])
        );
    }
    for (k, e) in map.edges.iter().enumerate() {
        let pts: Vec<String> = e.points.iter().map(p).collect();
        let tag = if false_edges[k] { "FALSE" } else { "ok" };
        println!("edge {k} {tag} {:?} {}° sweeps {:?}: {}", e.kind, e.dihedral_deg, e.sweeps, pts.join(" "));
    }
    Ok(())
}
