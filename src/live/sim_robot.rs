//! The simulator served as a ROS 2 robot: a gravity-compensated arm behind a force controller
//! (`--command wrench`) or a compliance controller (`--command pose`), at its own rate, publishing
//! its force/torque sensor's wrench and its pose on `/tf` (and on a PoseStamped topic if asked),
//! so that `haptimap live` can be tried without an arm.
//!
//! The arm: the simulator's plant (the apparent mass M, default 2.5 kg, the roller's contacts,
//! the sensor model) driven each period by what the last target messages say:
//!
//! - **wrench**: M·s̈ = F_target + F_contact − c_res·ṡ — the target wrench (`/target_wrench`,
//!   force at the sensor origin in the fixed frame) is what a force controller applies, and a
//!   residual damping c_res (default 10 N·s/m) is what such an arm keeps;
//! - **pose**: M·s̈ = K_r·(x_target − s) − D_r·ṡ + F_target + F_contact — the arm's own Cartesian
//!   impedance (`--stiffness`, `--damping`) pulls toward the target pose (`/target_frame`), and
//!   the target wrench is added.
//!
//! Frames: `world` (fixed) → `base_link` (static, identity) → `tool0` (dynamic: the arm's flange)
//! → `ft_sensor` (static, identity; the wrench's frame). Without a target the arm holds still.

use super::bus::{Bus, Kind, Msg, TF, TF_STATIC};
use super::msg::{Header, PoseStamped, TfMessage, Time, Transform, TransformStamped, Wrench, WrenchStamped};
use super::CommandMode;
use crate::error::Result;
use crate::math::{Isometry3, Wrench6};
use crate::robot::{Command, Impedance, Robot, Tool};
use crate::scene::Scene;
use crate::sim::{NoisePreset, SimParams, Simulator};

/// How the served robot behaves and what it speaks.
#[derive(Clone, Debug, PartialEq)]
pub struct ServeParams {
    /// The arm's rate: how often it reads targets and publishes its state \[Hz\] (default 250).
    pub rate_hz: f64,
    /// What it takes: a target wrench, or a target pose plus a wrench (default wrench).
    pub command: CommandMode,
    /// Apparent mass of the arm with the tool \[kg\] (default 2.5).
    pub mass: f64,
    /// The damping a force-controlled arm keeps \[N·s/m\] (default 10).
    pub residual_damping: f64,
    /// The arm's Cartesian stiffness in pose mode \[N/m\] (default 2000).
    pub stiffness: f64,
    /// The arm's Cartesian damping in pose mode \[N·s/m\] (default 100).
    pub damping: f64,
    /// How far above the surface the tool starts \[m\] (default 0.02).
    pub clearance: f64,
    /// The sensor's noise (default none).
    pub noise: NoisePreset,
    /// The seed of the sensor's noise (default 0).
    pub seed: u64,
    /// The topics.
    pub topics: super::Topics,
    /// Also publish the sensor frame's pose as a PoseStamped on this topic (default none).
    pub pose_topic: Option<String>,
}

impl Default for ServeParams {
    fn default() -> Self {
        ServeParams {
            rate_hz: 250.0,
            command: CommandMode::Wrench,
            mass: 2.5,
            residual_damping: 10.0,
            stiffness: 2000.0,
            damping: 100.0,
            clearance: 0.02,
            noise: NoisePreset::None,
            seed: 0,
            topics: super::Topics::default(),
            pose_topic: None,
        }
    }
}

/// The frame names of the served robot.
pub mod frames {
    /// The fixed frame, the root of the tree.
    pub const WORLD: &str = "world";
    /// The arm's base.
    pub const BASE: &str = "base_link";
    /// The arm's flange.
    pub const FLANGE: &str = "tool0";
    /// The force/torque sensor: the wrench's frame.
    pub const SENSOR: &str = "ft_sensor";
}

/// The simulator behind a bus.
pub struct SimRobot {
    sim: Simulator,
    bus: Box<dyn Bus>,
    p: ServeParams,
    target_wrench: Wrench6,
    target_pose: Option<Isometry3>,
    inbox: Vec<(String, Msg)>,
    /// Messages taken that were not usable (non-finite, no rotation).
    pub refused: u64,
}

impl SimRobot {
    /// Serves `scene` with `tool` on `bus`: advertises and subscribes the topics and publishes
    /// the static transforms.
    ///
    /// # Errors
    /// The simulator's (a bad scene or setting) or the bus's.
    pub fn new(scene: &Scene, tool: &Tool, p: ServeParams, mut bus: Box<dyn Bus>) -> Result<Self> {
        let sp = SimParams { mass: p.mass, sensor: p.noise.params(), ..SimParams::default() };
        let mut sim = Simulator::new(scene, tool, &sp, p.rate_hz, p.seed)?;
        sim.raise(p.clearance);
        let t = &p.topics;
        bus.advertise(&t.wrench, Kind::Wrench)?;
        bus.advertise(TF, Kind::Tf)?;
        bus.advertise(TF_STATIC, Kind::Tf)?;
        if let Some(pt) = &p.pose_topic {
            bus.advertise(pt, Kind::Pose)?;
        }
        bus.subscribe(&t.target_wrench, Kind::Wrench)?;
        if p.command == CommandMode::Pose {
            bus.subscribe(&t.target_pose, Kind::Pose)?;
        }
        let stat = |parent: &str, child: &str| TransformStamped {
            header: Header { stamp: Time::default(), frame_id: parent.into() },
            child_frame_id: child.into(),
            transform: Transform::of(&Isometry3::identity()),
        };
        let statics = TfMessage {
            transforms: vec![stat(frames::WORLD, frames::BASE), stat(frames::FLANGE, frames::SENSOR)],
        };
        bus.publish(TF_STATIC, &Msg::Tf(statics))?;
        Ok(SimRobot {
            sim,
            bus,
            p,
            target_wrench: Wrench6::default(),
            target_pose: None,
            inbox: Vec::new(),
            refused: 0,
        })
    }

    /// The control period \[ns\].
    pub fn period_ns(&self) -> i64 {
        self.sim.period_ns() as i64
    }

    /// The ground truth of the simulation (for tests and figures).
    pub fn truth(&self) -> Option<crate::robot::Truth> {
        self.sim.truth()
    }

    /// Reads the targets that arrived.
    fn read_targets(&mut self) -> Result<()> {
        self.inbox.clear();
        self.bus.take(&mut self.inbox)?;
        for (topic, msg) in self.inbox.drain(..) {
            match msg {
                Msg::Wrench(w) if topic == self.p.topics.target_wrench => match w.wrench.wrench6() {
                    Some(w) => self.target_wrench = w,
                    None => self.refused += 1,
                },
                Msg::Pose(p) if topic == self.p.topics.target_pose => match p.pose.isometry() {
                    Some(p) => self.target_pose = Some(p),
                    None => self.refused += 1,
                },
                _ => {}
            }
        }
        Ok(())
    }

    /// What the arm's controller applies this period, as the plant's command.
    fn drive(&self) -> Command {
        let here = self.sim.pose();
        match self.p.command {
            CommandMode::Wrench => Command {
                setpoint: here,
                wrench: self.target_wrench,
                impedance: Impedance::isotropic(0.0, self.p.residual_damping),
            },
            CommandMode::Pose => match self.target_pose {
                Some(target) => Command {
                    setpoint: target,
                    wrench: self.target_wrench,
                    impedance: Impedance::isotropic(self.p.stiffness, self.p.damping),
                },
                None => Command::hold(here, self.p.stiffness, self.p.damping),
            },
        }
    }

    /// Publishes the arm's state: the pose (on `/tf`, and the pose topic if any) and, when the
    /// sensor's sample is fresh, the wrench; stamped `stamp_ns`.
    pub fn publish_state(&mut self, stamp_ns: i64) -> Result<()> {
        let obs = self.sim.observe()?.expect("a simulator always observes");
        let stamp = Time::from_ns(stamp_ns);
        let tf = TransformStamped {
            header: Header { stamp, frame_id: frames::BASE.into() },
            child_frame_id: frames::FLANGE.into(),
            transform: Transform::of(&obs.pose),
        };
        self.bus.publish(TF, &Msg::Tf(TfMessage { transforms: vec![tf] }))?;
        if let Some(pt) = self.p.pose_topic.clone() {
            let pose = PoseStamped {
                header: Header { stamp, frame_id: frames::WORLD.into() },
                pose: super::msg::Pose::of(&obs.pose),
            };
            self.bus.publish(&pt, &Msg::Pose(pose))?;
        }
        if obs.is_fresh() {
            let w = WrenchStamped {
                header: Header { stamp, frame_id: frames::SENSOR.into() },
                wrench: Wrench::of(&obs.wrench),
            };
            self.bus.publish(&self.p.topics.wrench.clone(), &Msg::Wrench(w))?;
        }
        Ok(())
    }

    /// One period: read the targets, integrate, publish the state stamped `stamp_ns`.
    ///
    /// # Errors
    /// The bus's.
    pub fn step(&mut self, stamp_ns: i64) -> Result<()> {
        self.read_targets()?;
        let cmd = self.drive();
        self.sim.command(&cmd)?;
        self.publish_state(stamp_ns)
    }
}
