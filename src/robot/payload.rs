//! The mass below the sensor: what its gravity and inertia add to the measured wrench, and how
//! they come off.
//!
//! The sensor carries the tool (mass m, centre of mass c in the sensor frame). Newton on the
//! tool, with g the gravity and a the acceleration of the sensor (the tool is rigid on it, its
//! rotation slow), gives for the wrench the sensor reads in haptimap's convention (the wrench
//! the environment exerts on the tool, at the sensor origin, in the sensor frame {F}):
//!
//! ```text
//! F_read = F_contact + m (g − a)            τ_read = τ_contact + c × m (g − a)
//! ```
//!
//! with g and a turned into {F}. At rest in free air the sensor reads the tool's weight, m g
//! (pointing down); accelerated upward it reads less. [`Payload::remove`] takes both off, so what
//! is left is the contact's wrench alone.

use crate::math::{UnitQuaternion, Vector3, Wrench6};
use serde::{Deserialize, Serialize};

/// Standard gravity \[m/s²\].
pub const G: f64 = 9.806_65;

/// Gravity in a fixed frame whose z points up (ROS REP 103) \[m/s²\].
pub fn gravity() -> Vector3 {
    Vector3::new(0.0, 0.0, -G)
}

/// The mass carried below the sensor.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Payload {
    /// Mass \[kg\].
    pub mass: f64,
    /// Centre of mass in the sensor frame (x, y, z) \[m\].
    pub com: [f64; 3],
}

impl Payload {
    /// Checks the numbers: a mass in \[0, 100\] kg, a centre within 2 m of the sensor.
    ///
    /// # Errors
    /// [`crate::Error::ConfigInvalid`] naming `payload.mass` or `payload.com`.
    pub fn validate(&self) -> crate::Result<()> {
        use crate::error::Error;
        if !(self.mass.is_finite() && (0.0..=100.0).contains(&self.mass)) {
            return Err(Error::config("payload.mass", format!("{} kg is outside [0, 100] kg", self.mass)));
        }
        if !self.com.iter().all(|x| x.is_finite() && x.abs() <= 2.0) {
            return Err(Error::config(
                "payload.com",
                format!("{:?} is not within 2 m of the sensor", self.com),
            ));
        }
        Ok(())
    }

    /// The wrench of the contact alone: `read` (in the sensor frame {F}) less the payload's
    /// gravity and inertia, for a sensor oriented `rotation` in a fixed frame where gravity is
    /// `g` and the sensor accelerates by `acc`.
    pub fn remove(&self, read: &Wrench6, rotation: &UnitQuaternion, acc: &Vector3, g: &Vector3) -> Wrench6 {
        // m (g − a), turned into {F}.
        let load = rotation.inverse_transform_vector(&((g - acc) * self.mass));
        let c = Vector3::new(self.com[0], self.com[1], self.com[2]);
        Wrench6::new(read.force - load, read.torque - c.cross(&load))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::na;

    #[test]
    fn a_hanging_tool_reads_its_weight_and_is_removed_whatever_the_orientation() {
        let p = Payload { mass: 0.35, com: [0.0, 0.0, -0.08] };
        for (axis, angle) in [(Vector3::x(), 0.0), (Vector3::x(), std::f64::consts::PI), (Vector3::y(), 0.7)]
        {
            let r = UnitQuaternion::from_axis_angle(&na::Unit::new_normalize(axis), angle);
            // At rest, no contact: the sensor reads m g in its own axes, with its moment about the
            // sensor origin.
            let w_f = r.inverse_transform_vector(&(gravity() * 0.35));
            let c = Vector3::new(0.0, 0.0, -0.08);
            let read = Wrench6::new(w_f, c.cross(&w_f));
            let left = p.remove(&read, &r, &Vector3::zeros(), &gravity());
            assert!(left.force.norm() < 1e-12 && left.torque.norm() < 1e-12, "{left:?}");
        }
        // Identity orientation: 0.35 kg reads 3.43 N down and, 8 cm below, no moment.
        let read = Wrench6::new(Vector3::new(0.0, 0.0, -0.35 * G), Vector3::zeros());
        assert!(
            p.remove(&read, &UnitQuaternion::identity(), &Vector3::zeros(), &gravity()).force.norm() < 1e-12
        );
    }

    #[test]
    fn an_accelerated_tool_in_contact_leaves_the_contact_wrench() {
        // 10 N up from the surface at the roller axis, the sensor accelerating 2 m/s² along x.
        let p = Payload { mass: 0.25, com: [0.0, 0.0, -0.1] };
        let a = Vector3::new(2.0, 0.0, 0.0);
        let contact = Wrench6::new(Vector3::new(0.0, 0.0, 10.0), Vector3::zeros());
        let load = (gravity() - a) * 0.25;
        let c = Vector3::new(0.0, 0.0, -0.1);
        let read = Wrench6::new(contact.force + load, contact.torque + c.cross(&load));
        // The inertial force is −m a = −0.5 N along x: the sensor reads it.
        assert!((read.force.x + 0.5).abs() < 1e-12);
        let left = p.remove(&read, &UnitQuaternion::identity(), &a, &gravity());
        assert!((left.force - contact.force).norm() < 1e-12 && (left.torque - contact.torque).norm() < 1e-12);
    }
}
