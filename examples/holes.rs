//! The height-map nodes a ball could touch that have no value: `cargo run --release --example
//! holes -- SCENE MAP3D`. For finding out why coverage is short (the share is the metrics'),
//! and the nodes farthest from the true surface.

use haptimap::map3d::eval::touchable_at;
use haptimap::map3d::{Map3d, SurfaceTruth};
use std::path::Path;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let [_, scene, map] = args.as_slice() else {
        return Err("usage: holes SCENE MAP3D".into());
    };
    let truth = haptimap::scene3d::resolve3d(scene)?.truth();
    let map = Map3d::load(Path::new(map))?;
    let h = &map.heightmap;
    let r = map.tool.radius;
    let (mut touchable, mut holes) = (0, 0);
    for (j, row) in h.z.iter().enumerate() {
        let y = h.y0 + j as f64 * h.dy;
        for (i, z) in row.iter().enumerate() {
            let x = h.x0 + i as f64 * h.dx;
            if touchable_at(&truth, x, y, r) {
                touchable += 1;
                if z.is_none() {
                    holes += 1;
                    println!("hole at ({x:.4} {y:.4}) true z {:.4}", truth.height(x, y).unwrap_or(f64::NAN));
                }
            }
        }
    }
    println!("{holes} holes of {touchable} touchable nodes");
    let mut worst: Vec<(f64, f64, f64, f64)> = Vec::new();
    for (j, row) in h.z.iter().enumerate() {
        let y = h.y0 + j as f64 * h.dy;
        for (i, z) in row.iter().enumerate() {
            if let Some(z) = z {
                let x = h.x0 + i as f64 * h.dx;
                worst.push((truth.distance(&haptimap::math::Point3::new(x, y, *z)), x, y, *z));
            }
        }
    }
    worst.sort_by(|a, b| b.0.total_cmp(&a.0));
    for (d, x, y, z) in worst.iter().take(5) {
        println!("node ({x:.4} {y:.4}) z {z:.4}: {:.2} mm off", d * 1e3);
    }
    Ok(())
}
