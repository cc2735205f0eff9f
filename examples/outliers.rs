//! The cloud points of a scan's map farthest from the true surface: `cargo run --release
//! --example outliers -- SCENE MAP3D [N]`.

use haptimap::map3d::{Map3d, SurfaceTruth};
use haptimap::math::Point3;
use std::path::Path;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let (Some(scene), Some(map)) = (args.get(1), args.get(2)) else {
        return Err("usage: outliers SCENE MAP3D [N]".into());
    };
    let n: usize = args.get(3).map_or(Ok(20), |s| s.parse())?;
    let truth = haptimap::scene3d::resolve3d(scene)?.truth();
    let map = Map3d::load(Path::new(map))?;
    let mut far: Vec<(f64, [f64; 6])> =
        map.cloud.iter().map(|c| (truth.distance(&Point3::new(c[0], c[1], c[2])), *c)).collect();
    far.sort_by(|a, b| b.0.total_cmp(&a.0));
    for (d, c) in far.iter().take(n) {
        println!(
            "{:.2} mm at ({:.4} {:.4} {:.4}) n ({:.2} {:.2} {:.2})",
            d * 1e3,
            c[0],
            c[1],
            c[2],
            c[3],
            c[4],
            c[5]
        );
    }
    Ok(())
}
