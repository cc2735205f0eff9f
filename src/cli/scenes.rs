//! `haptimap scenes`: the built-in scenes, their size, material and corners.

use super::Status;
use haptimap::scene::builtin;

/// Arguments of `haptimap scenes`.
#[derive(Debug, clap::Args)]
pub struct Args {}

/// Runs the command.
pub fn run(_a: Args) -> anyhow::Result<Status> {
    for s in builtin::all() {
        let o = &s.objects[0];
        let (lo, hi) = o.polygon.iter().fold(
            (haptimap::math::pt(f64::MAX, f64::MAX), haptimap::math::pt(f64::MIN, f64::MIN)),
            |(lo, hi), p| (lo.inf(p), hi.sup(p)),
        );
        let m = o.material;
        outln!("{}: {}", s.name, s.description);
        outln!(
            "  size {:.3} m long x {:.3} m high, from x = {:.3} to {:.3} m; {} ({:.0e} N/m)",
            hi.x - lo.x,
            hi.y - lo.y,
            lo.x,
            hi.x,
            m.name().unwrap_or("custom"),
            m.stiffness
        );
        outln!("  start x = {:.3} m, goal x = {:.3} m", s.start_x, s.goal_x);
        outln!("  corners (in traversal order):");
        for c in s.corners() {
            outln!(
                "    {:<7} at ({:.4}, {:.4}) m, turn {:+.1}°, interior {:.1}°",
                c.kind.as_str(),
                c.position.x,
                c.position.y,
                c.turn.to_degrees(),
                c.interior().to_degrees()
            );
        }
    }
    Ok(Status::Ok)
}
