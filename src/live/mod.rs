//! A live robot through ROS 2: `haptimap live` runs Methods 1, 2 and 3 on a real arm behind a
//! ROS 2 force or compliance controller, and `haptimap sim-robot` serves the simulator as such
//! an arm.
//!
//! - [`msg`]: the ROS 2 messages, field for field (WrenchStamped, PoseStamped, TFMessage);
//! - [`bus`]: the publish/subscribe layer ([`bus::Bus`]), in process ([`bus::LocalBus`]) for
//!   the tests, and the clock;
//! - [`dds`]: the bus over DDS, ROS 2's wire protocol (`ros2-client` on RustDDS, pure Rust);
//! - [`robot`]: [`robot::LiveRobot`], the third [`crate::robot::Robot`] beside the simulator and
//!   the replay: it pairs the streams and closes the impedance law of eq. (1) itself;
//! - [`safety`]: the live rules (stale streams, force, tracking, the tool check), on the
//!   streams' arrivals ([`stream`]);
//! - [`run`]: a run's phases: wait for the streams, tare, descend, press and explore, lift off;
//! - [`sim_robot`]: the simulator served on a bus; [`lockstep`]: it and a live run in one
//!   process on one clock, for the tests.

pub mod bus;
pub mod dds;
pub mod lockstep;
pub mod msg;
pub mod robot;
pub mod run;
pub mod safety;
pub mod sim_robot;
pub mod stream;

pub use robot::LiveRobot;
pub use run::{LiveRun, LiveTask};
pub use safety::LiveStop;

/// What the arm behind the bus takes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum CommandMode {
    /// The total Cartesian force and torque to apply (a force controller's input: FZI's
    /// cartesian_force_controller, a torque-controlled arm).
    Wrench,
    /// A pose set-point plus a wrench, for an arm whose own Cartesian impedance is set to
    /// `--stiffness` (FZI's cartesian_compliance_controller).
    Pose,
}

impl CommandMode {
    /// Its name on the command line.
    pub fn as_str(self) -> &'static str {
        match self {
            CommandMode::Wrench => "wrench",
            CommandMode::Pose => "pose",
        }
    }
}

/// The topics a live run and the served robot speak on.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Topics {
    /// The sensor's wrench, `geometry_msgs/msg/WrenchStamped` (default `/ft_sensor_wrench`).
    pub wrench: String,
    /// The target wrench, `geometry_msgs/msg/WrenchStamped` (default `/target_wrench`).
    pub target_wrench: String,
    /// The target pose, `geometry_msgs/msg/PoseStamped` (default `/target_frame`).
    pub target_pose: String,
}

impl Default for Topics {
    fn default() -> Self {
        Topics {
            wrench: "/ft_sensor_wrench".into(),
            target_wrench: "/target_wrench".into(),
            target_pose: "/target_frame".into(),
        }
    }
}

/// Where the pose of the sensor frame comes from.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum PoseSource {
    /// The TF tree (`/tf`, `/tf_static`): the chain from `fixed` (default the root of the
    /// tree) to the wrench's frame.
    Tf {
        /// The fixed frame.
        fixed: Option<String>,
    },
    /// A `geometry_msgs/msg/PoseStamped` topic of the sensor frame's pose.
    Topic(String),
}

/// The settings of a live robot.
#[derive(Clone, Debug, PartialEq)]
pub struct LiveParams {
    /// The control rate \[Hz\] (default 250, as the paper's FRI; up to 1000).
    pub rate_hz: f64,
    /// What the arm takes (default wrench).
    pub command: CommandMode,
    /// The arm's own Cartesian stiffness in pose mode \[N/m\] (default 2000).
    pub stiffness: f64,
    /// The arm's own Cartesian damping in pose mode \[N·s/m\] (default 100).
    pub damping: f64,
    /// The stiffness that holds the orientation, in wrench mode \[N·m/rad\] (default 20).
    pub rot_stiffness: f64,
    /// Its damping \[N·m·s/rad\] (default 1).
    pub rot_damping: f64,
    /// The force that aborts the run \[N\] (default 50: 5x the default force).
    pub abort_force: f64,
    /// The farthest the arm may be from where the commands should have taken it \[m\]
    /// (default 0.02).
    pub max_tracking_error: f64,
    /// The topics.
    pub topics: Topics,
    /// Where the pose comes from (default the TF tree).
    pub pose: PoseSource,
}

impl Default for LiveParams {
    fn default() -> Self {
        LiveParams {
            rate_hz: 250.0,
            command: CommandMode::Wrench,
            stiffness: 2000.0,
            damping: 100.0,
            rot_stiffness: 20.0,
            rot_damping: 1.0,
            abort_force: 50.0,
            max_tracking_error: 0.02,
            topics: Topics::default(),
            pose: PoseSource::Tf { fixed: None },
        }
    }
}
