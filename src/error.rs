//! The library's one error type. Each variant carries what went wrong and where, with the
//! numbers needed to diagnose it. Losing contact or finding no corner are outcomes, not errors.

use std::path::PathBuf;

/// Everything that can go wrong in haptimap's library.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A scene file or scene value breaks a rule; `field` is a path like `objects[1].polygon[3]`.
    #[error("{source_name}: {field}: {reason}")]
    SceneInvalid {
        /// The file the scene came from, or `built-in`.
        source_name: String,
        /// Path of the offending field inside the scene.
        field: String,
        /// What rule it breaks.
        reason: String,
    },

    /// A scene name that is neither built in nor a readable file.
    #[error("unknown scene `{name}`: not a built-in scene ({known}) and no such file{hint}")]
    UnknownScene {
        /// The name given.
        name: String,
        /// The built-in names, comma-separated.
        known: String,
        /// What it may have meant, from `; ` (a built-in name near it, or the command that
        /// takes a scene of the other dimension), or nothing.
        hint: String,
    },

    /// A file of another kind than the one asked for (a log given for a map, a 3D scene for a
    /// 2D one), named for what it is, with the command that takes it.
    #[error("{}: this is {found}, not {wanted}{}", path.display(), hint.as_deref().map(|h| format!(": {h}")).unwrap_or_default())]
    WrongKind {
        /// The file.
        path: PathBuf,
        /// What it is.
        found: &'static str,
        /// What was asked for.
        wanted: &'static str,
        /// The command that takes it.
        hint: Option<String>,
    },

    /// Outputs that would write over each other or over an input: `what` names the output
    /// (the flag that gave it, or what it is when no flag did).
    #[error("{what}: {reason}")]
    OutputClash {
        /// The output.
        what: String,
        /// Which other path it is, and what to do.
        reason: String,
    },

    /// A run configuration value out of its range.
    #[error("invalid setting {field}: {reason}")]
    ConfigInvalid {
        /// The setting, e.g. `control.speed`.
        field: String,
        /// Why it is refused.
        reason: String,
    },

    /// A file that could not be read or written. The message holds the cause, which is
    /// therefore not also given as the error's source (it would be printed twice).
    #[error("{}: {cause}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The underlying error.
        cause: std::io::Error,
    },

    /// A log that cannot be read or mapped at all: not MCAP, no usable topic, nothing decodes.
    #[error("{}: {reason}", path.display())]
    BadLog {
        /// The log file.
        path: PathBuf,
        /// What is wrong, with the counts.
        reason: String,
    },

    /// A JSON document (map, scene, metrics) that does not parse or does not have our shape.
    #[error("{}: {reason}", path.display())]
    BadFile {
        /// The file.
        path: PathBuf,
        /// What is wrong with it, with line and column where known.
        reason: String,
    },

    /// A number that is not finite where a file must hold one: refused rather than written as
    /// `null` or `NaN`.
    #[error("{}: refusing to write a non-finite {what}", path.display())]
    NonFinite {
        /// The file being written.
        path: PathBuf,
        /// What held it, e.g. `wrench at t = 1.204 s`.
        what: String,
    },

    /// A plot that could not be drawn or encoded.
    #[error("{target}: cannot draw the plot: {reason}")]
    Plot {
        /// The file being made, or `panel "TITLE"` for a panel drawn into a caller's area.
        target: String,
        /// What plotters or the encoder said.
        reason: String,
    },

    /// A ROS 2 message definition (`ros2msg` schema text) that does not parse, refers to a type
    /// it does not define, or lacks a field haptimap needs.
    #[error("ROS 2 definition of {type_name}: {reason}")]
    Ros2Schema {
        /// The message type whose text or field is at fault, e.g. `geometry_msgs/Wrench`.
        type_name: String,
        /// What is wrong, with the line number and text of the schema where it applies.
        reason: String,
    },

    /// A CDR-encoded ROS 2 message that does not match its definition: truncated, a length or
    /// count pointing past its end, an unsupported encapsulation.
    #[error("CDR message of type {type_name}: {reason}")]
    Cdr {
        /// The message type being decoded.
        type_name: String,
        /// What is wrong, with the field, the byte offset and the sizes involved.
        reason: String,
    },

    /// A live run's connection to its robot: a topic of another type, a transport that failed,
    /// streams that never came (the message names what is missing and what the graph has).
    #[error("{0}")]
    Live(String),
}

/// `Result` with haptimap's [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;

impl Error {
    /// An I/O error on `path`.
    pub fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        Error::Io { path: path.into(), cause: source }
    }

    /// A configuration error for setting `field`.
    pub fn config(field: impl Into<String>, reason: impl Into<String>) -> Self {
        Error::ConfigInvalid { field: field.into(), reason: reason.into() }
    }
}
