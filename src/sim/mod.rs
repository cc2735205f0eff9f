//! The simulator: the robot in Cartesian impedance mode, the roller's contacts, the sensor.
//!
//! KUKA's Cartesian impedance mode, eq. (1), with its dynamics model compensated, leaves the
//! end-effector behaving as a mass–spring–damper driven by the commanded set-point and force:
//!
//!   M·s̈ = K_c·(x_cmd − s) − D_c·ṡ + F_cmd + F_contact
//!
//! with s the sensor origin, M the apparent mass and K_c, D_c the stiffness and damping the
//! controller sets each cycle ([`crate::robot::Command`], seen in the x–z plane: the 2D simulator
//! lives in that plane, and its pose keeps y = 0 and the world's orientation). The contacts of the roller against
//! every solid come from [`contact`]; the sensor model from [`sensor`]. Physics integrates with
//! semi-implicit Euler at `physics_hz` (default 5 kHz, 20 steps per 250 Hz control cycle),
//! stable for surface stiffness up to 1e6 N/m (for a mass above (k·h² + 2c·h)/4 at step h: 53 g
//! on steel at 10 kHz, 110 g at 5 kHz; the tests in `stability.rs` show it). Time is kept in
//! integer nanoseconds.
//!
//! The simulator is a [`Robot`]: [`Robot::observe`] gives what a real robot gives (pose and
//! wrench), [`Robot::command`] integrates one control period, and [`Robot::truth`] — which a real
//! robot does not have — is for the runner's metrics only.

pub mod contact;
pub mod sensor;
#[cfg(test)]
mod stability;

pub use sensor::{NoisePreset, Reading, Sensor, SensorParams};

use crate::error::{Error, Result};
use crate::math::{moment_y, na, Isometry3, Point, Vector, Wrench};
use crate::robot::{Command, Observation, Plane, Robot, Tool, Truth};
use crate::scene::{HandHold, Scene};
use contact::{contact_force, roller_contacts, Contact, ContactShape, Scratch};
use serde::{Deserialize, Serialize};

/// Settings of the simulated robot and sensor.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct SimParams {
    /// Physics rate \[Hz\], a multiple of the control rate (default 5000: the lowest accepted; stable on every material, see `stability.rs`).
    pub physics_hz: f64,
    /// Apparent mass M of the end-effector with the tool \[kg\] (default 2.5).
    pub mass: f64,
    /// Part of the mass below the sensor, centred on the roller axis \[kg\] (default 0.25): the
    /// sensor feels its inertia, as a real one does.
    pub tool_mass: f64,
    /// The sensor model (default: perfect).
    pub sensor: SensorParams,
}

impl Default for SimParams {
    fn default() -> Self {
        SimParams { physics_hz: 5_000.0, mass: 2.5, tool_mass: 0.25, sensor: SensorParams::default() }
    }
}

impl SimParams {
    /// Checks the ranges against the control rate `control_hz`.
    ///
    /// # Errors
    /// [`Error::ConfigInvalid`] naming the setting.
    pub fn validate(&self, control_hz: f64) -> Result<()> {
        let ratio = self.physics_hz / control_hz;
        if !(self.physics_hz >= 5000.0 && (ratio - ratio.round()).abs() < 1e-9) {
            return Err(Error::config(
                "sim.physics_hz",
                format!(
                    "must be at least 5000 and a multiple of the control rate {control_hz} Hz, got {}",
                    self.physics_hz
                ),
            ));
        }
        if !(self.mass.is_finite() && self.mass > 0.0) {
            return Err(Error::config("sim.mass", format!("must be positive, got {}", self.mass)));
        }
        if !(self.tool_mass.is_finite() && self.tool_mass >= 0.0 && self.tool_mass < self.mass) {
            return Err(Error::config(
                "sim.tool_mass",
                format!("must be in [0, mass), got {}", self.tool_mass),
            ));
        }
        self.sensor.validate()
    }
}

/// The plane the 2D simulator lives in.
pub const PLANE: Plane = Plane::Xz;

/// The tool point of a truth in the simulator's plane, for the sinks that draw or probe it.
pub fn truth_point(truth: &Truth) -> Point {
    PLANE.point(&crate::math::Point3::from(truth.tool_point.coords))
}

/// The ground truth in the simulator's plane, lifted to [`Truth`] when asked for.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
struct PlanarTruth {
    position: Point,
    velocity: Vector,
    axis: Point,
    contact_force: Vector,
    wrench: Wrench,
    contacts: usize,
    max_depth: f64,
}

/// The 2D impedance inputs of a [`Command`], seen in the simulator's plane.
#[derive(Clone, Copy, Debug)]
struct PlanarDrive {
    setpoint: Point,
    force: Vector,
    stiffness: na::Matrix2<f64>,
    damping: na::Matrix2<f64>,
}

impl PlanarDrive {
    fn of(cmd: &Command) -> Self {
        PlanarDrive {
            setpoint: PLANE.point(&cmd.setpoint.translation.vector.into()),
            force: PLANE.vector(&cmd.wrench.force),
            stiffness: cmd.impedance.stiffness_in_plane(PLANE),
            damping: cmd.impedance.damping_in_plane(PLANE),
        }
    }
}

#[derive(Clone, Copy, Debug)]
struct Held {
    hold: HandHold,
    q: Vector,
    qd: Vector,
}

/// The simulated robot, tool, sensor and scene.
pub struct Simulator {
    shapes: Vec<ContactShape>,
    held: Vec<Option<Held>>,
    radius: f64,
    offset: Vector,
    p: SimParams,
    s: Point,
    v: Vector,
    acc: Vector,
    t_ns: u64,
    control_dt_ns: u64,
    substeps: u32,
    sensor: Sensor,
    contacts: Vec<Contact>,
    scratch: Scratch,
    contact_wrench: Wrench,
    /// The force on the tool from each solid at the last evaluation.
    per_shape: Vec<Vector>,
    /// Whether the last evaluation is of the present state (so the next step need not repeat
    /// it): true from the end of one control period to the first step of the next.
    forces_current: bool,
    truth: PlanarTruth,
}

/// The lightest mass a contact of stiffness `k` \[N/m\] and damping `c` \[N·s/m\] integrates
/// stably with step `h` \[s\]: (k·h² + 2c·h)/4 (see the `stability` tests).
pub(crate) fn lightest_stable_mass(k: f64, c: f64, h: f64) -> f64 {
    (k * h * h + 2.0 * c * h) / 4.0
}

/// Refuses a hand-held object too light to integrate stably at step `h` with the robot's
/// apparent mass `mass`: it meets the roller with the reduced mass m·M/(m + M), on its material
/// and its hold at once.
fn check_held_masses(scene: &Scene, mass: f64, h: f64) -> Result<()> {
    for (i, o) in scene.objects.iter().enumerate() {
        let Some(hold) = o.hand_held else { continue };
        let reduced = hold.mass * mass / (hold.mass + mass);
        let k = o.material.stiffness + hold.stiffness;
        let c = o.material.damping + hold.damping;
        let least = lightest_stable_mass(k, c, h);
        if reduced <= least {
            let need = least * mass / (mass - least).max(f64::MIN_POSITIVE);
            return Err(Error::SceneInvalid {
                source_name: scene.name.clone(),
                field: format!("objects[{i}].hand_held.mass"),
                reason: format!(
                    "{} kg is too light to simulate stably at {:.0} Hz on its material and hold \
                     ({k} N/m, {c} N·s/m): at least {need:.4} kg",
                    hold.mass,
                    1.0 / h
                ),
            });
        }
    }
    Ok(())
}

impl Simulator {
    /// A simulator of `scene` with `tool`, the robot at rest with the roller on the table at the
    /// scene's start, for a controller running at `control_hz`. `seed` seeds the sensor.
    ///
    /// # Errors
    /// [`Error::ConfigInvalid`] for out-of-range settings; [`Error::SceneInvalid`] when the
    /// roller at the start overlaps an object, or a hand-held object is too light for the
    /// physics step.
    pub fn new(scene: &Scene, tool: &Tool, p: &SimParams, control_hz: f64, seed: u64) -> Result<Self> {
        p.validate(control_hz)?;
        check_held_masses(scene, p.mass, 1.0 / p.physics_hz)?;
        let solids = scene.solids();
        let shapes: Vec<ContactShape> = solids.iter().map(ContactShape::new).collect();
        let held = solids
            .iter()
            .map(|s| s.hand_held.map(|h| Held { hold: h, q: Vector::zeros(), qd: Vector::zeros() }))
            .collect();
        let axis = scene.start_axis(tool.radius);
        let offset = PLANE.vector(&tool.axis_offset);
        let control_dt_ns = (1e9 / control_hz).round() as u64;
        let substeps = (p.physics_hz / control_hz).round() as u32;
        let mut sim = Simulator {
            shapes,
            held,
            radius: tool.radius,
            offset,
            p: *p,
            s: axis - offset,
            v: Vector::zeros(),
            acc: Vector::zeros(),
            t_ns: 0,
            control_dt_ns,
            substeps,
            sensor: Sensor::new(p.sensor, 1.0 / control_hz, seed ^ 0x5e45_0a5e),
            contacts: Vec::new(),
            scratch: Scratch::default(),
            contact_wrench: Wrench::default(),
            per_shape: Vec::new(),
            forces_current: false,
            truth: PlanarTruth::default(),
        };
        sim.contact_forces();
        sim.forces_current = true;
        if let Some(c) = sim.contacts.iter().find(|c| c.shape > 0 && c.depth > 1e-6) {
            let i = c.shape - if scene.table.cliff_depth.is_some() { 2 } else { 1 };
            let name = scene.objects.get(i).map(|o| o.name.as_str()).unwrap_or("?");
            return Err(Error::SceneInvalid {
                source_name: scene.name.clone(),
                field: "start_x".into(),
                reason: format!("the roller at the start overlaps object `{name}`"),
            });
        }
        sim.truth = sim.make_truth();
        Ok(sim)
    }

    /// Moves the tool up by `dz` \[m\] before the first cycle: a start in the air, for a robot
    /// that finds the surface itself (the served simulator, `crate::live::sim_robot`).
    pub fn raise(&mut self, dz: f64) {
        self.s.y += dz;
        self.contact_forces();
        self.forces_current = true;
        self.truth = self.make_truth();
    }

    /// The measured pose of the sensor: its position in the plane, y = 0, the world's
    /// orientation.
    pub fn pose(&self) -> Isometry3 {
        Isometry3::translation(self.s.x, 0.0, self.s.y)
    }

    /// Integrates one control period under the 2D inputs `cmd`.
    fn advance(&mut self, cmd: &PlanarDrive) {
        let dt = 1.0 / (self.p.physics_hz);
        for _ in 0..self.substeps {
            // The contacts at the end of the last period are those of this state: nothing moved
            // since (observing does not), so the first step reuses them.
            if !self.forces_current {
                self.contact_forces();
            }
            self.forces_current = false;
            let f_contact = self.contact_wrench.force;
            let f_imp = cmd.stiffness * (cmd.setpoint - self.s) - cmd.damping * self.v + cmd.force;
            self.acc = (f_imp + f_contact) / self.p.mass;
            self.v += self.acc * dt;
            self.s += self.v * dt;
            for (h, f) in self.held.iter_mut().zip(&self.per_shape) {
                if let Some(h) = h {
                    let a = (-h.q * h.hold.stiffness - h.qd * h.hold.damping - f) / h.hold.mass;
                    h.qd += a * dt;
                    h.q += h.qd * dt;
                }
            }
        }
        self.t_ns += self.control_dt_ns;
        self.contact_forces();
        self.forces_current = true;
        self.truth = self.make_truth();
    }

    /// The contacts found at the last evaluation.
    pub fn contacts(&self) -> &[Contact] {
        &self.contacts
    }

    fn axis(&self) -> Point {
        self.s + self.offset
    }

    /// Finds the contacts, the total contact force on the tool and the force on the tool from
    /// each solid (into `contacts`, `per_shape`, `contact_wrench`).
    fn contact_forces(&mut self) {
        let centre = self.axis();
        let r = self.radius;
        self.contacts.clear();
        for (i, shape) in self.shapes.iter().enumerate() {
            let offset = self.held[i].map(|h| h.q).unwrap_or_else(Vector::zeros);
            roller_contacts(i, shape, offset, centre, r, &mut self.scratch, &mut self.contacts);
        }
        let mut total = Vector::zeros();
        let per_shape = &mut self.per_shape;
        per_shape.clear();
        per_shape.resize(self.shapes.len(), Vector::zeros());
        let mut wrench = Wrench::default();
        for c in &self.contacts {
            let shape_v = self.held[c.shape].map(|h| h.qd).unwrap_or_else(Vector::zeros);
            let (f, _) = contact_force(c, &self.shapes[c.shape].material, self.v - shape_v);
            total += f;
            per_shape[c.shape] += f;
            // The force acts on the roller's surface point; its moment about the sensor origin.
            let at = centre - c.normal * r;
            wrench.torque_y += moment_y(at - self.s, f);
        }
        wrench.force = total;
        self.contact_wrench = wrench;
    }

    fn make_truth(&self) -> PlanarTruth {
        // The tool below the sensor is accelerated by the sensor too: the sensor reads the
        // contact wrench minus the tool's inertial force m·s̈, acting at the roller axis.
        let inertial = -self.acc * self.p.tool_mass;
        let contact = self.contact_wrench;
        let wrench = Wrench {
            force: contact.force + inertial,
            torque_y: contact.torque_y + moment_y(self.offset, inertial),
        };
        PlanarTruth {
            position: self.s,
            velocity: self.v,
            axis: self.axis(),
            contact_force: contact.force,
            wrench,
            contacts: self.contacts.len(),
            max_depth: self.contacts.iter().map(|c| c.depth).fold(0.0, f64::max),
        }
    }
}

impl Robot for Simulator {
    fn period_ns(&self) -> u64 {
        self.control_dt_ns
    }

    /// Samples the robot as a real one would report it: measured pose and wrench.
    fn observe(&mut self) -> Result<Option<Observation>> {
        let r = self.sensor.sample(&self.truth.wrench);
        Ok(Some(Observation {
            t_ns: self.t_ns,
            pose: self.pose(),
            wrench: PLANE.lift_wrench(&r.wrench),
            wrench_age: r.age,
        }))
    }

    fn command(&mut self, cmd: &Command) -> Result<()> {
        self.advance(&PlanarDrive::of(cmd));
        Ok(())
    }

    fn truth(&self) -> Option<Truth> {
        let t = &self.truth;
        let at = |p: Point| PLANE.lift_point(p, 0.0);
        Some(Truth {
            position: at(t.position),
            velocity: PLANE.lift_vector(t.velocity),
            tool_point: at(t.axis),
            contact_force: PLANE.lift_vector(t.contact_force),
            wrench: PLANE.lift_wrench(&t.wrench),
            contacts: t.contacts,
            max_depth: t.max_depth,
        })
    }
}
