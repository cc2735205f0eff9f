//! A motion plane: how the 2D controllers and the 2D mapper see 3D measurements, and how their
//! 2D commands become 3D ones.
//!
//! A plane has a forward axis u, an up axis v and a normal n = v × u, so that (u, n, v) is
//! right-handed as (x, y, z) is for the default x–z plane. A point p of space is seen as
//! (p·u, p·v); a wrench as (F·u, F·v, τ·n) — for the x–z plane (F_x, F_z, τ_y), the torque about
//! the roller axis. The projections pick components rather than multiply by unit vectors, so a
//! number passes through a projection and back bit for bit.

use super::sample::{in_world, Sample};
use super::tool::Tool;
use crate::math::{na, Point, Point3, Rotation3, Vector, Vector3, Wrench, Wrench6};
use serde::{Deserialize, Serialize};

/// A world plane the motion is in.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum Plane {
    /// x forward, z up (haptimap's own; normal +y).
    #[default]
    Xz,
    /// x forward, y up (normal −z).
    Xy,
    /// y forward, z up (normal −x).
    Yz,
}

/// A sample as the 2D code sees it: everything projected onto a [`Plane`], in world axes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlanarSample {
    /// Time since the start of the run \[ns\].
    pub t_ns: u64,
    /// Sensor origin in the plane (u, v) \[m\].
    pub position: Point,
    /// Roller axis minus sensor origin in the plane \[m\]: the tool offset rotated by the
    /// sensor's orientation, projected.
    pub axis_offset: Vector,
    /// Wrench of the environment on the tool at the sensor origin: (F·u, F·v, τ·n).
    pub wrench: Wrench,
}

impl PlanarSample {
    /// Time since the start \[s\].
    pub fn t(&self) -> f64 {
        super::seconds(self.t_ns)
    }

    /// The roller axis in the plane \[m\].
    pub fn axis(&self) -> Point {
        self.position + self.axis_offset
    }
}

impl Plane {
    /// `xz`, `xy` or `yz`.
    pub fn as_str(self) -> &'static str {
        match self {
            Plane::Xz => "xz",
            Plane::Xy => "xy",
            Plane::Yz => "yz",
        }
    }

    /// The plane's axes in the world: forward u, up v and the normal n = v × u.
    pub fn axes(self) -> (Vector3, Vector3, Vector3) {
        let (u, v) = match self {
            Plane::Xz => (Vector3::x(), Vector3::z()),
            Plane::Xy => (Vector3::x(), Vector3::y()),
            Plane::Yz => (Vector3::y(), Vector3::z()),
        };
        (u, v, v.cross(&u))
    }

    /// The vector `v` seen in the plane: (v·u, v·v).
    pub fn vector(self, v: &Vector3) -> Vector {
        match self {
            Plane::Xz => Vector::new(v.x, v.z),
            Plane::Xy => Vector::new(v.x, v.y),
            Plane::Yz => Vector::new(v.y, v.z),
        }
    }

    /// The point `p` seen in the plane: (p·u, p·v).
    pub fn point(self, p: &Point3) -> Point {
        Point::from(self.vector(&p.coords))
    }

    /// The component of `v` along the plane's normal n.
    pub fn normal_component(self, v: &Vector3) -> f64 {
        match self {
            Plane::Xz => v.y,
            Plane::Xy => -v.z,
            Plane::Yz => -v.x,
        }
    }

    /// The wrench `w` seen in the plane: the force in the plane and the torque about its normal.
    pub fn wrench(self, w: &Wrench6) -> Wrench {
        let f = self.vector(&w.force);
        Wrench::new(f.x, f.y, self.normal_component(&w.torque))
    }

    /// The plane vector `v` as a vector of space.
    pub fn lift_vector(self, v: Vector) -> Vector3 {
        match self {
            Plane::Xz => Vector3::new(v.x, 0.0, v.y),
            Plane::Xy => Vector3::new(v.x, v.y, 0.0),
            Plane::Yz => Vector3::new(0.0, v.x, v.y),
        }
    }

    /// The plane point `p` as a point of space at `depth` along the normal.
    pub fn lift_point(self, p: Point, depth: f64) -> Point3 {
        match self {
            Plane::Xz => Point3::new(p.x, depth, p.y),
            Plane::Xy => Point3::new(p.x, p.y, -depth),
            Plane::Yz => Point3::new(-depth, p.x, p.y),
        }
    }

    /// How far `p` lies along the normal from the plane through the origin \[m\].
    pub fn depth(self, p: &Point3) -> f64 {
        self.normal_component(&p.coords)
    }

    /// The planar wrench `w` as a wrench of space (the torque about the plane's normal).
    pub fn lift_wrench(self, w: &Wrench) -> Wrench6 {
        let (_, _, n) = self.axes();
        let torque = match self {
            Plane::Xz => Vector3::new(0.0, w.torque_y, 0.0),
            _ => n * w.torque_y,
        };
        Wrench6 { force: self.lift_vector(w.force), torque }
    }

    /// The frame whose axes are the plane direction `u` (unit), the plane's normal and the
    /// in-plane perpendicular w = (−u_v, u_u): a proper rotation, columns (u, n, w).
    pub fn frame(self, u: Vector) -> Rotation3 {
        let (_, _, n) = self.axes();
        let w = Vector::new(-u.y, u.x);
        Rotation3::from_matrix_unchecked(na::Matrix3::from_columns(&[
            self.lift_vector(u),
            n,
            self.lift_vector(w),
        ]))
    }

    /// The sample `s` of a sensor carrying `tool`, seen in the plane: the wrench and the tool's
    /// axis offset rotated into the world by the sensor's orientation, then projected.
    pub fn sample(self, s: &Sample, tool: &Tool) -> PlanarSample {
        let offset = if super::sample::is_identity(&s.pose) {
            tool.axis_offset
        } else {
            s.pose.rotation * tool.axis_offset
        };
        PlanarSample {
            t_ns: s.t_ns,
            position: self.point(&Point3::from(s.pose.translation.vector)),
            axis_offset: self.vector(&offset),
            wrench: self.wrench(&in_world(&s.pose, &s.wrench)),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::{pt, vec2, Isometry3, UnitQuaternion};

    #[test]
    fn every_plane_is_right_handed_and_round_trips() {
        for plane in [Plane::Xz, Plane::Xy, Plane::Yz] {
            let (u, v, n) = plane.axes();
            // (u, n, v) right-handed like (x, y, z): u × n = v.
            assert_eq!(u.cross(&n), v, "{plane:?}");
            let p = pt(0.3, -0.7);
            let q = plane.lift_point(p, 0.25);
            assert_eq!(plane.point(&q), p);
            assert_eq!(plane.depth(&q), 0.25);
            assert!((q.coords.dot(&u) - 0.3).abs() < 1e-15 && (q.coords.dot(&n) - 0.25).abs() < 1e-15);
            let w = Wrench::new(1.5, -2.0, 0.125);
            assert_eq!(plane.wrench(&plane.lift_wrench(&w)), w);
            let r = plane.frame(vec2(0.6, 0.8));
            assert!((r.matrix().determinant() - 1.0).abs() < 1e-12, "a proper rotation");
            assert!((r.matrix() * r.matrix().transpose() - na::Matrix3::identity()).norm() < 1e-12);
            assert_eq!(plane.vector(&r.matrix().column(0).into_owned()), vec2(0.6, 0.8));
            assert_eq!(plane.vector(&r.matrix().column(2).into_owned()), vec2(-0.8, 0.6));
        }
    }

    #[test]
    fn the_xz_view_of_a_wall_push_below_the_sensor() {
        // A wall ahead pushes the roller back with 10 N, 0.1 m below the sensor: τ_y = −L·F_x.
        let force = Vector3::new(-10.0, 0.0, 0.0);
        let at = Vector3::new(0.0, 0.0, -0.1);
        let w = Wrench6::new(force, at.cross(&force));
        let seen = Plane::Xz.wrench(&w);
        assert_eq!(seen, Wrench::new(-10.0, 0.0, 1.0));
    }

    #[test]
    fn a_rotated_sensor_is_seen_in_world_axes() {
        // The sensor turned 90° about +y: its +x axis points along world −z. A force of 10 N
        // along the sensor's +x is a downward push in the world; the offset (0, 0, −0.1) in the
        // sensor frame lies along world −x.
        let q = UnitQuaternion::from_axis_angle(&Vector3::y_axis(), std::f64::consts::FRAC_PI_2);
        let s = Sample {
            t_ns: 4_000_000,
            pose: Isometry3::from_parts(Vector3::new(0.2, 0.0, 0.3).into(), q),
            wrench: Wrench6::new(Vector3::new(10.0, 0.0, 0.0), Vector3::zeros()),
        };
        let tool = Tool::default();
        let v = Plane::Xz.sample(&s, &tool);
        assert!((v.wrench.force - vec2(0.0, -10.0)).norm() < 1e-12, "{:?}", v.wrench);
        assert!((v.axis_offset - vec2(-0.1, 0.0)).norm() < 1e-12, "{:?}", v.axis_offset);
        assert_eq!(v.position, pt(0.2, 0.3));
        assert!((v.axis() - pt(0.1, 0.3)).norm() < 1e-12);
    }
}
