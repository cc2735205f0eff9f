//! The robot interface: what a robot measures, what it can be commanded, and the trait every
//! robot implements — the simulator ([`crate::sim::Simulator`]), a log replay ([`replay`]), a
//! real arm through ROS 2 (`crate::live::LiveRobot`).
//!
//! - [`Observation`]: time, the sensor's measured pose, the measured 6D wrench and its age;
//! - [`Command`]: exactly what KUKA's Fast Research Interface takes in Cartesian impedance mode,
//!   eq. (1) of the paper: a set-point pose x_FRI, a wrench F_FRI, and the stiffness k_c and
//!   damping d_c given per axis of a frame ([`Impedance`]);
//! - [`Robot`]: observe, command, and — for a simulation only — the ground truth ([`Truth`]),
//!   which reaches the metrics and nothing else;
//! - the shared vocabulary of measurements: [`Sample`], [`Tool`], and [`Plane`], the projection
//!   through which the 2D controllers and the 2D mapper see all of it.
//!
//! Nothing here knows scenes, controllers or maps.

pub mod payload;
pub mod plane;
pub mod replay;
pub mod sample;
pub mod tool;

pub use payload::Payload;
pub use plane::{PlanarSample, Plane};
pub use sample::{seconds, Sample};
pub use tool::{Tool, ToolShape, ROLLER_WIDTH};

use crate::error::Result;
use crate::math::{na, Isometry3, Point3, Rotation3, Vector3, Wrench6};

/// What a robot measures each control cycle: nothing more than a real one gives.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Observation {
    /// Time since the start of the run \[ns\].
    pub t_ns: u64,
    /// Measured pose of the sensor frame {F} in the world.
    pub pose: Isometry3,
    /// Measured wrench of the environment on the tool, at the sensor origin, in {F}.
    pub wrench: Wrench6,
    /// Control cycles since the wrench was last updated by the sensor (0: fresh this cycle).
    pub wrench_age: u32,
}

impl Observation {
    /// Time since the start \[s\].
    pub fn t(&self) -> f64 {
        seconds(self.t_ns)
    }

    /// Whether the sensor's sample arrived this cycle.
    pub fn is_fresh(&self) -> bool {
        self.wrench_age == 0
    }

    /// The observation as a sample of the measurement stream.
    pub fn sample(&self) -> Sample {
        Sample { t_ns: self.t_ns, pose: self.pose, wrench: self.wrench }
    }
}

/// Whether every number of a pose is finite.
pub fn finite_pose(p: &Isometry3) -> bool {
    p.translation.vector.iter().all(|x| x.is_finite()) && p.rotation.coords.iter().all(|x| x.is_finite())
}

/// The Cartesian impedance FRI takes: a frame and, along each of its axes, a stiffness and a
/// damping. The matrices in the world are R·diag(values)·Rᵀ.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Impedance {
    /// The frame: its columns are the axes, in world coordinates.
    pub frame: Rotation3,
    /// Translational stiffness k_c along each axis of the frame \[N/m\].
    pub stiffness: Vector3,
    /// Translational damping d_c along each axis of the frame \[N·s/m\].
    pub damping: Vector3,
}

impl Impedance {
    /// The same stiffness \[N/m\] and damping \[N·s/m\] along every world axis.
    pub fn isotropic(stiffness: f64, damping: f64) -> Self {
        Impedance {
            frame: Rotation3::identity(),
            stiffness: Vector3::repeat(stiffness),
            damping: Vector3::repeat(damping),
        }
    }

    /// The stiffness as a 3x3 matrix in world axes.
    pub fn stiffness_matrix(&self) -> na::Matrix3<f64> {
        in_world(&self.frame, &self.stiffness)
    }

    /// The damping as a 3x3 matrix in world axes.
    pub fn damping_matrix(&self) -> na::Matrix3<f64> {
        in_world(&self.frame, &self.damping)
    }

    /// The stiffness seen in `plane` (see [`in_plane`]).
    pub fn stiffness_in_plane(&self, plane: Plane) -> na::Matrix2<f64> {
        in_plane(&self.frame, &self.stiffness, plane)
    }

    /// The damping seen in `plane` (see [`in_plane`]).
    pub fn damping_in_plane(&self, plane: Plane) -> na::Matrix2<f64> {
        in_plane(&self.frame, &self.damping, plane)
    }

    /// True when every number is finite.
    pub fn is_finite(&self) -> bool {
        self.stiffness.iter().all(|x| x.is_finite())
            && self.damping.iter().all(|x| x.is_finite())
            && self.frame.matrix().iter().all(|x| x.is_finite())
    }
}

/// R·diag(values)·Rᵀ.
fn in_world(frame: &Rotation3, values: &Vector3) -> na::Matrix3<f64> {
    let r = frame.matrix();
    r * na::Matrix3::from_diagonal(values) * r.transpose()
}

/// The matrix of `values` along the axes of `frame`, seen in `plane`: Σ values_i · p_i p_iᵀ over
/// the frame's axes projected onto the plane (p_i = the axis seen in the plane). Axes normal to
/// the plane (p_i = 0) add nothing and are skipped, so a frame built in the plane
/// ([`Plane::frame`]) gives exactly a·u uᵀ + b·w wᵀ.
pub fn in_plane(frame: &Rotation3, values: &Vector3, plane: Plane) -> na::Matrix2<f64> {
    let mut m: Option<na::Matrix2<f64>> = None;
    for i in 0..3 {
        let p = plane.vector(&frame.matrix().column(i).into_owned());
        if p.x == 0.0 && p.y == 0.0 {
            continue;
        }
        let term = p * p.transpose() * values[i];
        m = Some(match m {
            None => term,
            Some(m) => m + term,
        });
    }
    m.unwrap_or_else(na::Matrix2::zeros)
}

/// What a controller commands each cycle: the FRI Cartesian impedance inputs of eq. (1).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Command {
    /// Set-point x_FRI: the pose the sensor frame is pulled toward.
    pub setpoint: Isometry3,
    /// Wrench F_FRI the robot adds at the sensor origin, world axes (force \[N\], torque \[N·m\]).
    pub wrench: Wrench6,
    /// Stiffness k_c and damping d_c, per axis of a frame.
    pub impedance: Impedance,
}

impl Command {
    /// A command that holds `pose` with the given isotropic stiffness \[N/m\] and damping
    /// \[N·s/m\], and adds no wrench.
    pub fn hold(pose: Isometry3, stiffness: f64, damping: f64) -> Command {
        Command {
            setpoint: pose,
            wrench: Wrench6::default(),
            impedance: Impedance::isotropic(stiffness, damping),
        }
    }

    /// True when every number is finite.
    pub fn is_finite(&self) -> bool {
        finite_pose(&self.setpoint) && self.wrench.is_finite() && self.impedance.is_finite()
    }
}

/// What only a simulation knows: for metrics and pictures, never for the controller or the
/// mapper.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Truth {
    /// Sensor origin \[m\].
    pub position: Point3,
    /// Sensor origin velocity \[m/s\].
    pub velocity: Vector3,
    /// The tool point: roller axis or ball centre \[m\].
    pub tool_point: Point3,
    /// Total force the surfaces exert on the tool \[N\].
    pub contact_force: Vector3,
    /// The true wrench at the sensor origin (contact plus the tool's inertia), world axes,
    /// before the sensor model.
    pub wrench: Wrench6,
    /// Number of contacts.
    pub contacts: usize,
    /// Deepest penetration \[m\].
    pub max_depth: f64,
}

/// A robot in Cartesian impedance mode with a force/torque sensor.
///
/// Each control cycle the runner calls [`Robot::observe`], gives the observation to a
/// controller, and passes its answer to [`Robot::command`], which returns once the control
/// period has passed (a simulator integrates it; a real driver waits for the next cycle).
pub trait Robot {
    /// The control period \[ns\].
    fn period_ns(&self) -> u64;

    /// What the robot measures now; `None` when it has nothing more to give (a replay at its
    /// end).
    ///
    /// # Errors
    /// Whatever the driver fails with (a lost connection, a stale interface).
    fn observe(&mut self) -> Result<Option<Observation>>;

    /// Applies `cmd` for one control period.
    ///
    /// # Errors
    /// Whatever the driver fails with.
    fn command(&mut self, cmd: &Command) -> Result<()>;

    /// The ground truth at the last observation; `None` for anything but a simulation.
    fn truth(&self) -> Option<Truth> {
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::vec2;

    #[test]
    fn gains_in_a_frame_have_the_given_values_along_its_axes() {
        let u = vec2(0.6, 0.8);
        let frame = Plane::Xz.frame(u);
        let g = Impedance { frame, stiffness: Vector3::new(2000.0, 700.0, 5.0), damping: Vector3::zeros() };
        let m = g.stiffness_matrix();
        // Along u: 2000; along y (the plane's normal): 700; along w = (−0.8, 0.6) in x–z: 5.
        let (u3, w3) = (Vector3::new(0.6, 0.0, 0.8), Vector3::new(-0.8, 0.0, 0.6));
        assert!((m * u3 - u3 * 2000.0).norm() < 1e-9);
        assert!((m * Vector3::y() - Vector3::y() * 700.0).norm() < 1e-9);
        assert!((m * w3 - w3 * 5.0).norm() < 1e-9);
        // Seen in the plane: the same eigenvalues along u and w, the normal's value gone.
        let k = g.stiffness_in_plane(Plane::Xz);
        assert!((k * u - u * 2000.0).norm() < 1e-9);
        assert!((k * vec2(-0.8, 0.6) - vec2(-0.8, 0.6) * 5.0).norm() < 1e-9);
        // And exactly the planar formula a·u uᵀ + b·w wᵀ.
        let w = vec2(-u.y, u.x);
        assert_eq!(k, u * u.transpose() * 2000.0 + w * w.transpose() * 5.0);
    }

    #[test]
    fn an_isotropic_hold_is_isotropic_in_every_plane() {
        let g = Impedance::isotropic(300.0, 20.0);
        for plane in [Plane::Xz, Plane::Xy, Plane::Yz] {
            assert_eq!(g.stiffness_in_plane(plane), na::Matrix2::identity() * 300.0);
            assert_eq!(g.damping_in_plane(plane), na::Matrix2::identity() * 20.0);
        }
        assert_eq!(g.stiffness_matrix(), na::Matrix3::identity() * 300.0);
    }

    #[test]
    fn a_frame_oblique_to_the_plane_projects_its_matrix() {
        // A frame turned 30° about z: its x axis has a y component, which the x–z plane drops.
        let frame = Rotation3::from_axis_angle(&Vector3::z_axis(), 30f64.to_radians());
        let g = Impedance { frame, stiffness: Vector3::zeros(), damping: Vector3::new(1000.0, 200.0, 50.0) };
        let full = g.damping_matrix();
        let seen = g.damping_in_plane(Plane::Xz);
        assert!((seen[(0, 0)] - full[(0, 0)]).abs() < 1e-9);
        assert!((seen[(0, 1)] - full[(0, 2)]).abs() < 1e-9);
        assert!((seen[(1, 1)] - full[(2, 2)]).abs() < 1e-9);
    }
}
