//! Points, vectors and wrenches — of space (what a robot measures) and of the motion plane (what
//! the 2D controllers and the 2D mapper work on) — and the few helpers every module shares.
//!
//! Measurements are 3D: [`Point3`], [`Vector3`], [`Isometry3`] poses and [`Wrench6`]. The 2D
//! code sees them through a [`crate::robot::Plane`], which projects them onto the motion plane.
//! The default plane is the world x–z plane: x forward (right in pictures), z up, y into the
//! page (right-handed). A 2D point is (x, z). nalgebra names the components of a 2-vector
//! `.x` and `.y`: in haptimap's planar types **`.y` holds z**. Angles in the plane are measured
//! from +x toward +z, in radians. Everything is SI (m, s, N, N·m).

use serde::{Deserialize, Serialize};

pub use parry2d_f64::na;

/// A point of the motion plane, (x, z) \[m\].
pub type Point = na::Point2<f64>;
/// A vector of the motion plane, (x, z).
pub type Vector = na::Vector2<f64>;

/// A point of space (x, y, z) \[m\].
pub type Point3 = na::Point3<f64>;
/// A vector of space (x, y, z).
pub type Vector3 = na::Vector3<f64>;
/// A rigid pose in space: a rotation and a translation.
pub type Isometry3 = na::Isometry3<f64>;
/// A rotation in space as a 3x3 matrix (its columns are the rotated frame's axes).
pub type Rotation3 = na::Rotation3<f64>;
/// A rotation in space as a unit quaternion.
pub type UnitQuaternion = na::UnitQuaternion<f64>;

/// Builds a point from its x and z coordinates \[m\].
#[inline]
pub fn pt(x: f64, z: f64) -> Point {
    Point::new(x, z)
}

/// Builds a vector from its x and z components.
#[inline]
pub fn vec2(x: f64, z: f64) -> Vector {
    Vector::new(x, z)
}

/// The y component of the moment r × f of a force `f` applied at lever arm `r` \[N·m\].
///
/// With y into the page, (r × f)_y = r_z f_x − r_x f_z: a force (−10, 0) N through a point
/// 0.1 m below the origin gives +1.0 N·m.
#[inline]
pub fn moment_y(r: Vector, f: Vector) -> f64 {
    r.y * f.x - r.x * f.y
}

/// Unit vector at angle `phi` \[rad\] from +x toward +z.
#[inline]
pub fn unit(phi: f64) -> Vector {
    Vector::new(phi.cos(), phi.sin())
}

/// Angle of `v` from +x toward +z \[rad\], in (−π, π\].
#[inline]
pub fn angle(v: Vector) -> f64 {
    v.y.atan2(v.x)
}

/// The surface tangent for an outward normal `n`: n rotated by −90°, t = (n_z, −n_x).
///
/// For a run from left to right over a surface below the tool, the tangent points in the
/// direction of travel: n = (0, 1) on a table gives t = (1, 0).
#[inline]
pub fn tangent_of_normal(n: Vector) -> Vector {
    Vector::new(n.y, -n.x)
}

/// Wraps an angle \[rad\] into (−π, π\].
#[inline]
pub fn wrap_angle(a: f64) -> f64 {
    let two_pi = std::f64::consts::TAU;
    let mut a = a % two_pi;
    if a <= -std::f64::consts::PI {
        a += two_pi;
    } else if a > std::f64::consts::PI {
        a -= two_pi;
    }
    a
}

/// A planar wrench: the force in the plane and the torque about the plane's normal axis (y).
///
/// In haptimap a wrench is always the one the ENVIRONMENT exerts ON THE TOOL, expressed in
/// world axes at the sensor origin, unless a name says otherwise.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Wrench {
    /// Force (f_x, f_z) \[N\].
    pub force: Vector,
    /// Torque about +y (into the page) \[N·m\].
    pub torque_y: f64,
}

impl Wrench {
    /// A wrench from its components \[N, N, N·m\].
    pub fn new(fx: f64, fz: f64, torque_y: f64) -> Self {
        Wrench { force: Vector::new(fx, fz), torque_y }
    }

    /// The wrench at the origin of a force `force` applied at `r` (relative to the origin).
    pub fn from_force_at(force: Vector, r: Vector) -> Self {
        Wrench { force, torque_y: moment_y(r, force) }
    }

    /// True when every component is finite.
    pub fn is_finite(&self) -> bool {
        self.force.x.is_finite() && self.force.y.is_finite() && self.torque_y.is_finite()
    }
}

impl std::ops::Add for Wrench {
    type Output = Wrench;
    fn add(self, o: Wrench) -> Wrench {
        Wrench { force: self.force + o.force, torque_y: self.torque_y + o.torque_y }
    }
}

impl std::ops::AddAssign for Wrench {
    fn add_assign(&mut self, o: Wrench) {
        *self = *self + o;
    }
}

impl std::ops::Sub for Wrench {
    type Output = Wrench;
    fn sub(self, o: Wrench) -> Wrench {
        Wrench { force: self.force - o.force, torque_y: self.torque_y - o.torque_y }
    }
}

impl std::ops::Mul<f64> for Wrench {
    type Output = Wrench;
    fn mul(self, k: f64) -> Wrench {
        Wrench { force: self.force * k, torque_y: self.torque_y * k }
    }
}

/// A wrench in space: force and torque, each in the same frame and at the same point.
///
/// A measured wrench is the one the ENVIRONMENT exerts ON THE TOOL, at the sensor origin, in the
/// sensor frame {F} (whose orientation is the measured pose's; the world's in simulation).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Wrench6 {
    /// Force (f_x, f_y, f_z) \[N\].
    pub force: Vector3,
    /// Torque (τ_x, τ_y, τ_z) \[N·m\].
    pub torque: Vector3,
}

impl Wrench6 {
    /// A wrench from its force \[N\] and torque \[N·m\].
    pub fn new(force: Vector3, torque: Vector3) -> Self {
        Wrench6 { force, torque }
    }

    /// True when every component is finite.
    pub fn is_finite(&self) -> bool {
        self.force.iter().all(|x| x.is_finite()) && self.torque.iter().all(|x| x.is_finite())
    }

    /// The same wrench expressed in axes rotated by `r` (its point of application unchanged).
    pub fn rotated(&self, r: &UnitQuaternion) -> Wrench6 {
        Wrench6 { force: r * self.force, torque: r * self.torque }
    }
}

/// A first-order low-pass filter, discretised exactly for a fixed sample period.
#[derive(Clone, Copy, Debug)]
pub struct LowPass {
    /// Smoothing factor in (0, 1\]; 1 passes the input through.
    pub k: f64,
    state: Option<f64>,
}

impl LowPass {
    /// A filter with cut-off `hz` \[Hz\] at sample period `dt` \[s\]; `hz <= 0` passes through.
    pub fn new(hz: f64, dt: f64) -> Self {
        let k = if hz > 0.0 { 1.0 - (-std::f64::consts::TAU * hz * dt).exp() } else { 1.0 };
        LowPass { k, state: None }
    }

    /// Feeds one sample `dt` \[s\] after the last and returns the value filtered at `hz` \[Hz\],
    /// the filter discretised exactly for that step (for samples at an uneven or unknown rate;
    /// the first sample initialises it).
    pub fn update_step(&mut self, x: f64, hz: f64, dt: f64) -> f64 {
        self.k = if hz > 0.0 { 1.0 - (-std::f64::consts::TAU * hz * dt).exp() } else { 1.0 };
        self.update(x)
    }

    /// Feeds one sample and returns the filtered value (the first sample initialises it).
    pub fn update(&mut self, x: f64) -> f64 {
        let y = match self.state {
            None => x,
            Some(y) => y + self.k * (x - y),
        };
        self.state = Some(y);
        y
    }
}

/// A low-pass filter on all three components of a wrench.
#[derive(Clone, Copy, Debug)]
pub struct WrenchFilter {
    fx: LowPass,
    fz: LowPass,
    ty: LowPass,
}

impl WrenchFilter {
    /// A filter with cut-off `hz` \[Hz\] at sample period `dt` \[s\]; `hz <= 0` passes through.
    pub fn new(hz: f64, dt: f64) -> Self {
        let f = LowPass::new(hz, dt);
        WrenchFilter { fx: f, fz: f, ty: f }
    }

    /// Feeds one wrench and returns the filtered one.
    pub fn update(&mut self, w: &Wrench) -> Wrench {
        Wrench::new(self.fx.update(w.force.x), self.fz.update(w.force.y), self.ty.update(w.torque_y))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn moment_of_a_wall_push_below_the_sensor() {
        // Force (−10, 0) N through the roller axis 0.1 m below the sensor: τ_y = −L·F_x = +1 N·m.
        let w = Wrench::from_force_at(vec2(-10.0, 0.0), vec2(0.0, -0.1));
        assert!((w.torque_y - 1.0).abs() < 1e-12);
        // A vertical force through the axis has no moment.
        let w = Wrench::from_force_at(vec2(0.0, 10.0), vec2(0.0, -0.1));
        assert_eq!(w.torque_y, 0.0);
        // A vertical force 0.02 m ahead (+x) of the origin: τ_y = −r_x·F_z = −0.2 N·m.
        let w = Wrench::from_force_at(vec2(0.0, 10.0), vec2(0.02, 0.0));
        assert!((w.torque_y + 0.2).abs() < 1e-12);
    }

    #[test]
    fn tangent_points_along_travel() {
        assert_eq!(tangent_of_normal(vec2(0.0, 1.0)), vec2(1.0, 0.0));
        // Near wall (normal −x): climb.
        assert_eq!(tangent_of_normal(vec2(-1.0, 0.0)), vec2(0.0, 1.0));
        // Far wall (normal +x): descend.
        assert_eq!(tangent_of_normal(vec2(1.0, 0.0)), vec2(0.0, -1.0));
    }

    #[test]
    fn wrap_angle_range() {
        use std::f64::consts::PI;
        assert!((wrap_angle(3.0 * PI) - PI).abs() < 1e-12);
        assert!((wrap_angle(-PI) - PI).abs() < 1e-12);
        assert!((wrap_angle(0.5) - 0.5).abs() < 1e-12);
        assert!((wrap_angle(-2.0 * PI - 0.25) + 0.25).abs() < 1e-12);
    }

    #[test]
    fn low_pass_step_response() {
        // After one time constant a first-order filter reaches 1 − 1/e of a step.
        let dt = 1e-3;
        let hz = 10.0;
        let mut f = LowPass::new(hz, dt);
        f.update(0.0);
        let tau = 1.0 / (std::f64::consts::TAU * hz);
        let n = (tau / dt).round() as usize;
        let mut y = 0.0;
        for _ in 0..n {
            y = f.update(1.0);
        }
        let t = n as f64 * dt;
        let expect = 1.0 - (-t / tau).exp();
        assert!((y - expect).abs() < 1e-9, "{y} vs {expect}");
    }
}
