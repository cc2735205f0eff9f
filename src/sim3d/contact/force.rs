//! One contact of the tool with a solid ([`Contact3`]) and the force it makes
//! ([`contact_force`]: the penalty force that never pulls, and the rolling resistance).

use crate::math::{Point3, Vector3};
use crate::scene::material::rolling_slip;
use crate::scene::Material;

/// One contact between the tool and a solid.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Contact3 {
    /// Index of the solid (in the order given to the simulator).
    pub solid: usize,
    /// The closest point of the solid's surface \[m\], world.
    pub point: Point3,
    /// Unit normal out of the solid toward the tool, world.
    pub normal: Vector3,
    /// Penetration depth δ ≥ 0 \[m\].
    pub depth: f64,
    /// Where the force acts on the tool \[m\], world: the tool's surface point (for a ball,
    /// centre − r·n, so a frictionless contact's force passes through the centre).
    pub at: Point3,
}

/// The force the surface exerts on the tool at one contact \[N\]: normal penalty force that
/// never pulls, plus the regularised rolling resistance. `v_rel` is the tool's velocity relative
/// to the solid \[m/s\]. Returns (force, normal force magnitude).
pub fn contact_force(c: &Contact3, m: &Material, v_rel: &Vector3) -> (Vector3, f64) {
    let f_n = m.normal_force(c.depth, -v_rel.dot(&c.normal));
    let v_t = v_rel - c.normal * v_rel.dot(&c.normal);
    let speed = v_t.norm();
    if speed == 0.0 || f_n == 0.0 {
        return (c.normal * f_n, f_n);
    }
    (c.normal * f_n - v_t * (m.friction * f_n * rolling_slip(speed) / speed), f_n)
}
