//! A solid of a 3D scene as the simulator and the evaluation query it.

use crate::math::Point3;
use crate::scene::Material;
use parry3d_f64::math::Isometry;
use parry3d_f64::shape::SharedShape;

/// One solid of a 3D scene, in world coordinates (x forward, y left, z up): the table's slab or
/// an object.
#[derive(Clone)]
pub struct Solid3d {
    /// Its name (`table` for the table).
    pub name: String,
    /// The shape for parry3d queries (contacts, distances), placed by `pose`.
    pub shape: SharedShape,
    /// Where the shape sits in the world.
    pub pose: Isometry<f64>,
    /// Its surface material.
    pub material: Material,
    /// Its surface as a closed triangle mesh in world coordinates (vertices, counter-clockwise
    /// triangles seen from outside), for drawing, logs and exports.
    pub mesh: (Vec<Point3>, Vec<[u32; 3]>),
}

impl std::fmt::Debug for Solid3d {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Solid3d")
            .field("name", &self.name)
            .field("pose", &self.pose)
            .field("material", &self.material)
            .field("triangles", &self.mesh.1.len())
            .finish_non_exhaustive()
    }
}
