//! How to read a log: the choices a user makes ([`LogOptions`]) and the settings a bag may
//! leave to the data ([`Given`]: the wrench's sign, the roller's offset).

use crate::log::reader;
use crate::robot::Plane;

/// The flag that maps with the given geometry when the data contradict it.
pub const TRUST_FLAG: &str = "--trust-flags";

/// The sign convention of a logged wrench.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, clap::ValueEnum)]
pub enum WrenchSign {
    /// The wrench the environment exerts on the tool (haptimap's convention).
    #[default]
    EnvOnTool,
    /// The wrench the tool exerts on the environment (many sensors' convention).
    ToolOnEnv,
}

impl WrenchSign {
    /// `env-on-tool` or `tool-on-env`.
    pub fn as_str(self) -> &'static str {
        match self {
            WrenchSign::EnvOnTool => "env-on-tool",
            WrenchSign::ToolOnEnv => "tool-on-env",
        }
    }
}

/// A setting given, or left to the data.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Given<T> {
    /// Estimated from the data.
    Auto,
    /// As given.
    Value(T),
}

/// How to read a log; every field `None`/default means: from the log's own metadata, else the
/// usual choice.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct LogOptions {
    /// Topic of the wrench (default: the one with a wrench type).
    pub wrench_topic: Option<String>,
    /// Topic of the sensor pose: a PoseStamped topic, or `/tf` (default: the TF tree when it
    /// holds the sensor frame, else the PoseStamped topic).
    pub pose_topic: Option<String>,
    /// Parent and child frame of the sensor's transform (the fixed and the sensor frame).
    pub tf_frames: Option<(String, String)>,
    /// The fixed frame of the TF tree (default: the root of the sensor frame's tree).
    pub fixed_frame: Option<String>,
    /// The sensor frame (default: the wrench's `header.frame_id`).
    pub sensor_frame: Option<String>,
    /// Roller radius \[m\] (default: the log's, else 0.02).
    pub roller_radius: Option<f64>,
    /// Roller axis in the sensor frame (x, y, z) \[m\] (default: the log's, else from the
    /// torques).
    pub roller_offset: Option<Given<[f64; 3]>>,
    /// Sign convention of the wrench (default: the log's, else from the first press).
    pub wrench_sign: Option<Given<WrenchSign>>,
    /// The motion plane (default xz).
    pub plane: Option<Plane>,
    /// The sensor's bias (default: none for haptimap's logs, the no-contact stretch before the
    /// first press for others).
    pub tare: Option<Tare>,
    /// Cut-off of a first-order low-pass on the wrench \[Hz\].
    pub lowpass: Option<f64>,
    /// Mass below the sensor \[kg\] (default: the log's, else none).
    pub tool_mass: Option<f64>,
    /// Its centre of mass in the sensor frame \[m\] (default: the roller axis).
    pub tool_com: Option<[f64; 3]>,
    /// Map with the given offset and sign even when the data contradict them.
    pub trust_flags: bool,
    /// How the file is read (the largest chunk).
    pub read: reader::ReadOptions,
}

/// How the bias is found.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Tare {
    /// No bias removed.
    Off,
    /// The mean of the first seconds.
    Seconds(f64),
    /// The mean of the no-contact stretch before the first press.
    Auto,
}
