//! The 3D simulator: the robot in Cartesian impedance mode, a ball or roller tool touching
//! parry3d solids, the 6-axis sensor — the 2D [`crate::sim`] physics in space.
//!
//! The plant is eq. (1) in three translational axes, the orientation held constant (the world's,
//! as in 2D and in the paper):
//!
//!   M·s̈ = K·(x_cmd − s) − D·ṡ + F_cmd + F_contact
//!
//! with s the sensor origin, K and D the 3x3 stiffness and damping of the [`Command`]'s
//! [`crate::robot::Impedance`]. It integrates with semi-implicit Euler at
//! [`SimParams::physics_hz`], one control period in `physics_hz / control_hz` steps, with the
//! stability bound of the 2D simulator (a mass above (k·h² + 2c·h)/4, see `stability.rs`). The
//! contacts come from [`contact`] (one per patch of each solid's surface; a table–object junction
//! feels both), the sensor from [`sensor`]: it measures the contact forces and their moments
//! about the sensor origin, minus the inertia of the tool below it, in the sensor frame (the
//! world's axes here).
//!
//! Start with [`Simulator3d::new`]; it is a [`Robot`]. [`Robot::truth`] is for metrics only.

pub mod contact;
pub mod sensor;
#[cfg(test)]
mod stability;
#[cfg(test)]
mod tests;

pub use contact::{Contact3, ContactSolid, ToolGeometry, ROLLER_WIDTH};
pub use sensor::{Reading6, Sensor6};

use crate::error::{Error, Result};
use crate::math::{na, Isometry3, Point3, Vector3, Wrench6};
use crate::robot::{Command, Observation, Robot, Tool, ToolShape, Truth};
use crate::scene3d::Solid3d;
use crate::sim::SimParams;
use contact::{contact_force, tool_contacts, Scratch};

/// The 3D impedance inputs of a [`Command`], as the plant uses them.
#[derive(Clone, Copy, Debug)]
struct Drive {
    setpoint: Point3,
    force: Vector3,
    stiffness: na::Matrix3<f64>,
    damping: na::Matrix3<f64>,
}

impl Drive {
    fn of(cmd: &Command) -> Self {
        Drive {
            setpoint: cmd.setpoint.translation.vector.into(),
            force: cmd.wrench.force,
            stiffness: cmd.impedance.stiffness_matrix(),
            damping: cmd.impedance.damping_matrix(),
        }
    }
}

/// The simulated robot, tool, sensor and solids.
pub struct Simulator3d {
    solids: Vec<ContactSolid>,
    names: Vec<String>,
    tool: ToolGeometry,
    offset: Vector3,
    p: SimParams,
    s: Point3,
    v: Vector3,
    acc: Vector3,
    t_ns: u64,
    control_dt_ns: u64,
    substeps: u32,
    sensor: Sensor6,
    contacts: Vec<Contact3>,
    scratch: Scratch,
    /// The contact wrench at the sensor origin at the last evaluation.
    contact_wrench: Wrench6,
    /// Whether the last evaluation is of the present state (so the next step need not repeat
    /// it): true from the end of one control period to the first step of the next.
    forces_current: bool,
    truth: Truth,
}

impl Simulator3d {
    /// A simulator of `solids` with `tool`, at rest with the tool point (ball centre or roller
    /// axis centre) at `start` \[m\], world; the sensor origin is `start − tool.axis_offset`, its
    /// orientation the world's. `control_hz` is the controller's rate \[Hz\]; `seed` seeds the
    /// sensor (the 2D simulator's scheme).
    ///
    /// # Errors
    /// [`Error::ConfigInvalid`] for out-of-range settings (`sim.*`, `tool.*`) or a non-finite
    /// `start`; [`Error::SceneInvalid`] (field `start`) when the tool at the start overlaps a
    /// solid by more than 1 µm.
    pub fn new(
        solids: Vec<Solid3d>,
        tool: &Tool,
        p: &SimParams,
        control_hz: f64,
        seed: u64,
        start: Point3,
    ) -> Result<Self> {
        p.validate(control_hz)?;
        tool.validate()?;
        if !start.iter().all(|x| x.is_finite()) {
            return Err(Error::config("start", format!("must be finite, got {:?}", start.coords.as_slice())));
        }
        let geometry = match tool.shape {
            ToolShape::Ball => ToolGeometry::Ball(tool.radius),
            ToolShape::Roller => ToolGeometry::Roller(tool.radius),
        };
        let mut sim = Simulator3d {
            solids: solids.iter().map(ContactSolid::new).collect(),
            names: solids.iter().map(|s| s.name.clone()).collect(),
            tool: geometry,
            offset: tool.axis_offset,
            p: *p,
            s: start - tool.axis_offset,
            v: Vector3::zeros(),
            acc: Vector3::zeros(),
            t_ns: 0,
            control_dt_ns: (1e9 / control_hz).round() as u64,
            substeps: (p.physics_hz / control_hz).round() as u32,
            sensor: Sensor6::new(p.sensor, 1.0 / control_hz, seed ^ 0x5e45_0a5e),
            contacts: Vec::new(),
            scratch: Scratch::default(),
            contact_wrench: Wrench6::default(),
            forces_current: false,
            truth: Truth::default(),
        };
        sim.contact_forces();
        sim.forces_current = true;
        if let Some(c) = sim.contacts.iter().find(|c| c.depth > 1e-6) {
            return Err(Error::SceneInvalid {
                source_name: "sim3d".into(),
                field: "start".into(),
                reason: format!(
                    "the {} at {:?} overlaps solid `{}` by {:.3} mm",
                    tool.shape.as_str(),
                    start.coords.as_slice(),
                    sim.names[c.solid],
                    c.depth * 1e3
                ),
            });
        }
        sim.truth = sim.make_truth();
        Ok(sim)
    }

    /// The pose of the sensor: its origin, the world's orientation.
    pub fn pose(&self) -> Isometry3 {
        Isometry3::translation(self.s.x, self.s.y, self.s.z)
    }

    /// The contacts found at the last evaluation (the end of the last control period).
    pub fn contacts(&self) -> &[Contact3] {
        &self.contacts
    }

    /// The tool's contact geometry.
    pub fn tool(&self) -> ToolGeometry {
        self.tool
    }

    fn tool_point(&self) -> Point3 {
        self.s + self.offset
    }

    /// Integrates one control period under `cmd`.
    fn advance(&mut self, cmd: &Drive) {
        let dt = 1.0 / self.p.physics_hz;
        for _ in 0..self.substeps {
            // The contacts at the end of the last period are those of this state: nothing moved
            // since (observing does not), so the first step reuses them.
            if !self.forces_current {
                self.contact_forces();
            }
            self.forces_current = false;
            let f_imp = cmd.stiffness * (cmd.setpoint - self.s) - cmd.damping * self.v + cmd.force;
            self.acc = (f_imp + self.contact_wrench.force) / self.p.mass;
            self.v += self.acc * dt;
            self.s += self.v * dt;
        }
        self.t_ns += self.control_dt_ns;
        self.contact_forces();
        self.forces_current = true;
        self.truth = self.make_truth();
    }

    /// Finds the contacts and the contact wrench at the sensor origin (each force at its point
    /// of action on the tool).
    fn contact_forces(&mut self) {
        let centre = self.tool_point();
        self.contacts.clear();
        for (i, solid) in self.solids.iter().enumerate() {
            tool_contacts(i, solid, self.tool, &centre, &mut self.scratch, &mut self.contacts);
        }
        let mut w = Wrench6::default();
        for c in &self.contacts {
            let (f, _) = contact_force(c, &self.solids[c.solid].material, &self.v);
            w.force += f;
            w.torque += (c.at - self.s).cross(&f);
        }
        self.contact_wrench = w;
    }

    fn make_truth(&self) -> Truth {
        // The tool below the sensor is accelerated through it: the sensor reads the contact
        // wrench minus the tool's inertial force m·s̈, which acts at the tool point.
        let inertial = -self.acc * self.p.tool_mass;
        let c = self.contact_wrench;
        Truth {
            position: self.s,
            velocity: self.v,
            tool_point: self.tool_point(),
            contact_force: c.force,
            wrench: Wrench6::new(c.force + inertial, c.torque + self.offset.cross(&inertial)),
            contacts: self.contacts.len(),
            max_depth: self.contacts.iter().map(|c| c.depth).fold(0.0, f64::max),
        }
    }
}

impl Robot for Simulator3d {
    fn period_ns(&self) -> u64 {
        self.control_dt_ns
    }

    /// Samples the robot as a real one would report it: the sensor's pose and its 6D wrench.
    fn observe(&mut self) -> Result<Option<Observation>> {
        let r = self.sensor.sample(&self.truth.wrench);
        Ok(Some(Observation { t_ns: self.t_ns, pose: self.pose(), wrench: r.wrench, wrench_age: r.age }))
    }

    fn command(&mut self, cmd: &Command) -> Result<()> {
        self.advance(&Drive::of(cmd));
        Ok(())
    }

    fn truth(&self) -> Option<Truth> {
        Some(self.truth)
    }
}
