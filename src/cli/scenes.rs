//! `haptimap scenes`: the built-in scenes, their size, material and corners; then the 3D ones
//! (`haptimap scan`), their extent, creases and default sweeps.

use super::Status;
use haptimap::map::CornerKind;
use haptimap::scene::builtin;
use haptimap::scene3d::builtin3d;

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
    list_3d()?;
    Ok(Status::Ok)
}

/// The ball's radius the default sweeps are listed for \[m\] (the 3D scans' default tool, docs/design-3d.md).
const BALL_RADIUS: f64 = 0.02;

/// The "3D scenes (haptimap scan)" section.
fn list_3d() -> anyhow::Result<()> {
    outln!("");
    outln!("3D scenes (haptimap scan):");
    for s in builtin3d::all() {
        outln!("{}: {}", s.name, s.description);
        let o = &s.objects[0];
        if let Some((lo, hi)) = s.objects_bounds() {
            outln!(
                "  {} from x = {:.3} to {:.3} m, y = {:.3} to {:.3} m, up to z = {:.3} m; {} ({:.0e} N/m)",
                o.shape.kind(),
                lo.x,
                hi.x,
                lo.y,
                hi.y,
                hi.z,
                o.material.name().unwrap_or("custom"),
                o.material.stiffness
            );
        }
        let creases = s.creases();
        let convex = creases.iter().filter(|c| c.kind == CornerKind::Convex).count();
        let mut dihedrals: Vec<String> = Vec::new();
        for c in &creases {
            let d = format!("{} {:.0}°", c.kind.as_str(), c.dihedral_deg);
            if !dihedrals.contains(&d) {
                dihedrals.push(d);
            }
        }
        outln!(
            "  creases: {} ({convex} convex, {} concave){}{}",
            creases.len(),
            creases.len() - convex,
            if dihedrals.is_empty() { "" } else { "; dihedral " },
            dihedrals.join(", ")
        );
        let plan = s.scan_plan(BALL_RADIUS);
        outln!(
            "  default scan (ball r {BALL_RADIUS} m): {} sweeps at y = {:.3} ... {:.3} m, x = {:.3} to {:.3} m",
            plan.ys.len(),
            plan.ys.first().copied().unwrap_or_default(),
            plan.ys.last().copied().unwrap_or_default(),
            plan.x_start,
            plan.x_goal
        );
    }
    Ok(())
}
