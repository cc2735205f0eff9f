//! Contacts of the 3D tool (a ball or a roller cylinder) against the scene's solids, and the
//! penalty forces they make.
//!
//! Geometry goes through parry3d-f64. Each solid is prepared once ([`ContactSolid`]): its world
//! [`Aabb`] (the broad phase: a solid whose box is farther than the tool's reach costs one box
//! test) and its leaves — a convex shape (box, ball, cylinder, convex hull, ...), or a triangle
//! mesh; a compound's parts are leaves of the one solid.
//!
//! - Ball vs a convex leaf: the ball centre projected onto the shape (`PointQuery`, exact and
//!   cheap: a box is a clamp); one contact, normal from the closest point to the centre, or out
//!   through the closest boundary point when the centre went inside.
//! - Ball vs a mesh: the triangles near the ball from the mesh's BVH (searched with a 5 mm margin
//!   and reused until the tool has moved that far), the closest point of each
//!   with its feature (face, edge, vertex). An edge or vertex point counts only where no triangle
//!   around that feature comes closer (its Voronoi region: the ball wrapping a convex ridge
//!   feels one contact, not one per triangle around it).
//! - Roller vs anything: parry's GJK/EPA `query::contact` of the cylinder with each convex leaf
//!   or each near triangle.
//!
//! One contact per patch of surface, as in 2D: of the contacts with one solid, one whose normal
//! is within [`MERGE_ANGLE_DEG`] of a deeper one's is dropped. Faces meeting at more than that (a
//! box's foot, a table–object junction) keep one each, and they sum. A fine mesh also feels
//! smooth in direction (force shading, Morgenbesser & Srinivasan 1996): where the triangles
//! around a vertex turn by less than [`MERGE_ANGLE_DEG`] their normals are averaged into a corner
//! normal (with Max's weights, exact on a sphere), and a ball's contact normal is the corner normals interpolated where the ball's line
//! of action meets the facet (a short fixed-point iteration). On a sharp edge the corner normals
//! are the face normals, so sharp stays sharp. Depth stays the facet's (the force magnitude
//! varies by the facets' sagitta, as in 2D).
//!
//! Force per contact (normal n out of the solid toward the tool, penetration δ ≥ 0, its rate δ̇):
//! F_n = max(0, k·δ + c·δ̇), never pulling; plus the rolling resistance opposite the tangential
//! velocity v_t, −μ·F_n·tanh(|v_t| / v_reg)·v_t/|v_t|, the 2D model's constants.
//!
//! The files: the tool (`tool`), a contact and its force (`force`), the solids (`solid`, with
//! the meshes of `mesh`), the ball's contacts (`ball`), the roller's (`roller`), and the reusable
//! buffers (`scratch`); [`tool_contacts`] runs them.

mod ball;
mod force;
mod mesh;
mod roller;
mod scratch;
mod solid;
#[cfg(test)]
mod tests;
mod tool;

pub use crate::robot::ROLLER_WIDTH;
pub use force::{contact_force, Contact3};
pub use scratch::Scratch;
pub use solid::ContactSolid;
pub use tool::ToolGeometry;

use crate::math::Point3;
use crate::scene::material::merge_patches;
use ball::{ball_convex, ball_mesh};
use parry3d_f64::bounding_volume::{Aabb, BoundingVolume};
use roller::roller_convex;
use scratch::near_triangles;
use solid::Leaf;

/// Appends to `out` the contacts of `tool` centred at `centre` (world) with solid number
/// `index`, one per patch of its surface.
pub fn tool_contacts(
    index: usize,
    solid: &ContactSolid,
    tool: ToolGeometry,
    centre: &Point3,
    scratch: &mut Scratch,
    out: &mut Vec<Contact3>,
) {
    let h = tool.half_extents();
    let reach = Aabb::new(centre - h, centre + h);
    if !solid.aabb.intersects(&reach) {
        return;
    }
    scratch.found.clear();
    for (li, leaf) in solid.leaves.iter().enumerate() {
        match (leaf, tool) {
            (Leaf::Convex { pose, shape }, ToolGeometry::Ball(r)) => {
                if let Some(c) = ball_convex(index, pose, shape.as_ref(), centre, r) {
                    scratch.found.push(c);
                }
            }
            (Leaf::Mesh { pose, mesh }, ToolGeometry::Ball(r)) => {
                ball_mesh((index, li), pose, mesh, centre, r, scratch);
            }
            (Leaf::Convex { pose, shape }, ToolGeometry::Roller(r)) => {
                if let Some(c) = roller_convex(index, pose, shape.as_ref(), centre, r, &solid.aabb) {
                    scratch.found.push(c);
                }
            }
            (Leaf::Mesh { pose, mesh }, ToolGeometry::Roller(r)) => {
                let local = pose.inverse_transform_point(centre);
                let near = near_triangles(&mut scratch.near_cache, (index, li), &mesh.mesh, &local, &h);
                for &t in near {
                    let tri = mesh.mesh.triangle(t);
                    if let Some(c) = roller_convex(index, pose, &tri, centre, r, &solid.aabb) {
                        scratch.found.push(c);
                    }
                }
            }
        }
    }
    merge_patches(&scratch.found, out);
}

impl crate::scene::material::Patch for Contact3 {
    fn depth(&self) -> f64 {
        self.depth
    }
    fn facing(&self, other: &Self) -> f64 {
        self.normal.dot(&other.normal)
    }
}
