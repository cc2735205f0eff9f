//! A solid ready for contact queries ([`ContactSolid`]): its world box and its leaves, each a
//! convex shape or a triangle mesh (a compound's parts are leaves of the one solid).

use super::mesh::MeshLeaf;
use crate::scene::Material;
use crate::scene3d::Solid3d;
use parry3d_f64::bounding_volume::Aabb;
use parry3d_f64::math::Isometry;
use parry3d_f64::shape::SharedShape;

/// One queryable piece of a solid.
#[derive(Clone)]
pub(super) enum Leaf {
    /// A convex shape at its pose.
    Convex { pose: Isometry<f64>, shape: SharedShape },
    /// A triangle mesh at its pose.
    Mesh { pose: Isometry<f64>, mesh: Box<MeshLeaf> },
}

/// A solid ready for contact queries.
#[derive(Clone)]
pub struct ContactSolid {
    /// Its queryable pieces.
    pub(super) leaves: Vec<Leaf>,
    /// Its bounding box in the world.
    pub(super) aabb: Aabb,
    /// Its surface.
    pub material: Material,
}

impl ContactSolid {
    /// Prepares `solid` for queries.
    pub fn new(solid: &Solid3d) -> Self {
        let mut leaves = Vec::new();
        push_leaves(&solid.pose, &solid.shape, &mut leaves);
        ContactSolid { leaves, aabb: solid.shape.compute_aabb(&solid.pose), material: solid.material }
    }

    /// Its bounding box in the world.
    pub fn aabb(&self) -> &Aabb {
        &self.aabb
    }
}

fn push_leaves(pose: &Isometry<f64>, shape: &SharedShape, out: &mut Vec<Leaf>) {
    if let Some(c) = shape.as_compound() {
        for (p, s) in c.shapes() {
            push_leaves(&(pose * p), s, out);
        }
    } else if let Some(m) = shape.as_trimesh() {
        out.push(Leaf::Mesh { pose: *pose, mesh: Box::new(MeshLeaf::new(m.clone())) });
    } else {
        out.push(Leaf::Convex { pose: *pose, shape: shape.clone() });
    }
}
