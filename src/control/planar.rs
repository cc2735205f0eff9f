//! The paper's controllers in a plane: what they see of an observation, what they command, the
//! adapter that makes them 6D [`Controller`]s, and the setup both methods share.
//!
//! A [`PlanarLaw`] sees a [`PlanarObservation`] — the sensor origin and the wrench (F_u, F_v,
//! τ_n) projected onto the plane, in world axes — and answers a [`PlanarCommand`]: a set-point
//! and a force in the plane, the stiffness and the damping along a direction of motion u and
//! across it. [`InPlane`] turns that into the 6D [`Command`] FRI takes: the set-point at the
//! depth the run started at, with the orientation it started with; the force in the plane and
//! no torque; the gains per axis of the frame (u, n, w), where the axis n normal to the plane is
//! held with the motion stiffness and damping.
//!
//! [`Core`] is what Method 1 and Method 2 share: the parameters, the wrench filter, the force
//! PID, the contact hysteresis and the set-point, and one [`Core::sense`] per cycle (filter →
//! |F| → contact check → Δp).

use super::{Command, ControlParams, Controller, ControllerState, ForcePid, Hysteresis, Observation};
use crate::math::{Isometry3, Point, UnitQuaternion, Vector, Vector3, Wrench, Wrench6, WrenchFilter};
use crate::robot::sample::in_world;
use crate::robot::{Impedance, Plane};

/// An observation seen in the plane.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlanarObservation {
    /// Time since the start of the run \[s\].
    pub t: f64,
    /// Measured position of the sensor origin in the plane \[m\].
    pub position: Point,
    /// Measured wrench of the environment on the tool, world axes, at the sensor origin.
    pub wrench: Wrench,
    /// Cycles since the wrench was last updated by the sensor (0: fresh this cycle).
    pub wrench_age: u32,
}

impl PlanarObservation {
    /// `obs` seen in `plane`.
    pub fn of(obs: &Observation, plane: Plane) -> Self {
        PlanarObservation {
            t: obs.t(),
            position: plane.point(&obs.pose.translation.vector.into()),
            wrench: plane.wrench(&in_world(&obs.pose, &obs.wrench)),
            wrench_age: obs.wrench_age,
        }
    }
}

/// A command in the plane.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlanarCommand {
    /// Set-point of the sensor origin in the plane \[m\].
    pub setpoint: Point,
    /// Force the robot adds at the sensor origin, in the plane \[N\].
    pub force: Vector,
    /// Unit direction of motion u in the plane: the first axis of the gains' frame.
    pub axis: Vector,
    /// Stiffness along u and across it, in the plane \[N/m\].
    pub stiffness: [f64; 2],
    /// Damping along u and across it, in the plane \[N·s/m\].
    pub damping: [f64; 2],
}

/// A control law in the plane.
pub trait PlanarLaw: Send {
    /// One control cycle.
    fn step(&mut self, obs: &PlanarObservation) -> PlanarCommand;
    /// The state after the last cycle.
    fn state(&self) -> ControllerState;
}

/// A planar law driving a robot in 3D, in `plane`.
pub struct InPlane<L> {
    law: L,
    plane: Plane,
    depth: f64,
    orientation: UnitQuaternion,
    held: [f64; 2],
}

impl<L: PlanarLaw> InPlane<L> {
    /// `law` in `plane`, holding the depth and the orientation of `start`, the axis normal to the
    /// plane held with the motion stiffness and damping of `p`.
    pub fn new(law: L, plane: Plane, start: &Isometry3, p: &ControlParams) -> Self {
        InPlane {
            law,
            plane,
            depth: plane.depth(&start.translation.vector.into()),
            orientation: start.rotation,
            held: [p.stiffness, p.damping],
        }
    }

    /// The 6D command of a planar one.
    pub fn lift(&self, c: &PlanarCommand) -> Command {
        let frame = self.plane.frame(c.axis);
        let setpoint = self.plane.lift_point(c.setpoint, self.depth);
        Command {
            setpoint: Isometry3::from_parts(setpoint.coords.into(), self.orientation),
            wrench: Wrench6::new(self.plane.lift_vector(c.force), Vector3::zeros()),
            impedance: Impedance {
                frame,
                stiffness: Vector3::new(c.stiffness[0], self.held[0], c.stiffness[1]),
                damping: Vector3::new(c.damping[0], self.held[1], c.damping[1]),
            },
        }
    }
}

impl<L: PlanarLaw> Controller for InPlane<L> {
    fn step(&mut self, obs: &Observation) -> Command {
        let c = self.law.step(&PlanarObservation::of(obs, self.plane));
        self.lift(&c)
    }

    fn state(&self) -> ControllerState {
        self.law.state()
    }
}

/// What Method 1 and Method 2 share.
pub struct Core {
    /// The settings.
    pub p: ControlParams,
    filter: WrenchFilter,
    /// The force PID of eq. (3).
    pub pid: ForcePid,
    /// Contact on/off from the filtered |F|.
    pub contact: Hysteresis,
    /// The set-point of the last cycle \[m\].
    pub setpoint: Point,
}

/// What [`Core::sense`] makes of one observation.
#[derive(Clone, Copy, Debug)]
pub struct Sensed {
    /// The filtered wrench.
    pub wrench: Wrench,
    /// Its force magnitude |F| \[N\].
    pub force: f64,
    /// Whether the tool is in contact (hysteresis on |F|).
    pub in_contact: bool,
    /// This cycle's advance along the path Δp \[m\] (0 while settling).
    pub dp: f64,
}

impl Core {
    /// The shared state for settings `p`, the sensor starting at `start`.
    pub fn new(p: &ControlParams, start: Point) -> Self {
        let dt = p.dt();
        Core {
            p: *p,
            filter: WrenchFilter::new(p.filter_hz, dt),
            pid: ForcePid::new(p.gains, dt, p.safety.max_command_force),
            contact: Hysteresis::new(p.contact_on, p.contact_off),
            setpoint: start,
        }
    }

    /// One cycle's sensing: filter the wrench, take |F|, update the contact, step the profile.
    pub fn sense(&mut self, obs: &PlanarObservation) -> Sensed {
        let wrench = self.filter.update(&obs.wrench);
        let force = wrench.force.norm();
        let in_contact = self.contact.update(force);
        let dp = self.p.profile.step(obs.t, self.p.dt());
        Sensed { wrench, force, in_contact, dp }
    }

    /// Advances the set-point along `dir` by `dp` from the measured `position` (see
    /// `advance_setpoint`) and returns it.
    pub fn advance(&mut self, position: Point, dir: Vector, dp: f64) -> Point {
        self.setpoint = super::advance_setpoint(self.setpoint, position, dir, dp, self.p.max_lag);
        self.setpoint
    }

    /// The command for motion along `dir` with the force `force` along the pressing direction.
    pub fn command(&self, dir: Vector, force: Vector) -> PlanarCommand {
        PlanarCommand {
            setpoint: self.setpoint,
            force,
            axis: dir,
            stiffness: [self.p.stiffness, 0.0],
            damping: [self.p.damping, self.p.normal_damping],
        }
    }
}
