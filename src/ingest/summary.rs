//! What a log is and how it was read ([`LogSummary`]), and the sentences that say what was lost.

use super::calibrate;
use super::options::{LogOptions, Tare};
use crate::log::reader::ReadReport;
use crate::map::MapParams;
use crate::robot::{Plane, Tool};
use std::path::Path;

/// Most warnings kept in a summary.
pub(crate) const MAX_WARNINGS: usize = 100;

/// What the log is and how it was read.
#[derive(Clone, Debug, Default)]
pub struct LogSummary {
    /// The reader's report: messages, damage, warnings.
    pub read: ReadReport,
    /// Whether the log is haptimap's own (its `haptimap.run` metadata says so).
    pub own: bool,
    /// The run configuration of a haptimap log, as the JSON text of its `config` metadata: for
    /// the caller to read and check (`crate::session::logged_config`).
    pub run_config: Option<String>,
    /// The scene a haptimap log names (its `scene` metadata).
    pub scene: Option<String>,
    /// The method a haptimap log names (its `method` metadata).
    pub method: Option<String>,
    /// The mapper's settings a haptimap log was made with.
    pub map_params: Option<MapParams>,
    /// The tool used for the samples (its axis offset as estimated, when it was).
    pub tool: Tool,
    /// The motion plane.
    pub plane: Plane,
    /// The wrench topic used.
    pub wrench_topic: Option<String>,
    /// The pose topic used (`/tf` for the TF tree).
    pub pose_topic: Option<String>,
    /// The TF chain used, fixed frame first (`world → base_link → tool0 → ft_sensor`).
    pub tf_chain: Option<String>,
    /// Why no pose could be had, when none could.
    pub pose_problem: Option<String>,
    /// Samples produced.
    pub samples: u64,
    /// The wrench messages' mean rate \[Hz\].
    pub wrench_rate_hz: Option<f64>,
    /// Wrench, pose and TF messages that did not decode.
    pub undecodable: u64,
    /// Per topic whose messages did not decode: (topic, how many, the decoder's first error).
    pub decode_errors: Vec<(String, u64, String)>,
    /// Messages with a NaN or infinite value.
    pub non_finite: u64,
    /// Messages whose stamp went backwards, repeated the last one, or lies too far from the
    /// first to be a time of this log.
    pub backwards: u64,
    /// Messages with a value beyond any sensor's or robot's range (|F|, |τ| or a coordinate above
    /// 1e6, a rotation that is not one).
    pub out_of_range: u64,
    /// Settings of the log's own metadata that were refused (each with a warning that names
    /// it, its value and why): (where, key, what is used instead).
    pub refused_settings: Vec<RefusedSetting>,
    /// Channels whose schema did not parse: (topic, why).
    pub schema_errors: Vec<(String, String)>,
    /// Wrench messages with no pose to pair with (before the first or after the last, in a gap).
    pub unpaired: u64,
    /// Wrench messages in another frame than the sensor's (their pose is not in the TF chain).
    pub other_frame: u64,
    /// Wrench messages stamped before the first pose or after the last: not mapped, and not a
    /// loss (a driver's wrench stream starts before its arm's TF and ends after it).
    pub outside_poses: u64,
    /// Every channel seen: (topic, schema name, message encoding).
    pub channels: Vec<(String, String, String)>,
    /// What the data said of the bias, the sign and the lever arm.
    pub calibration: calibrate::Report,
    /// Transforms the TF buffer refused.
    pub tf_counts: super::tf::TfCounts,
}

/// A setting of a log's metadata that was refused.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RefusedSetting {
    /// Where it is: the metadata record (`haptimap.run`) or a bag folder's `custom_data`.
    pub record: String,
    /// Its key.
    pub key: String,
    /// What is used in its place.
    pub instead: String,
}

impl LogSummary {
    /// Samples refused for bad values or times, or with no pose.
    pub fn refused(&self) -> u64 {
        self.undecodable
            + self.non_finite
            + self.backwards
            + self.unpaired
            + self.out_of_range
            + self.other_frame
    }

    /// A message of `topic` that did not decode: counted, and its error kept (the first of the
    /// topic's).
    pub fn undecodable(&mut self, topic: &str, error: &dyn std::fmt::Display) {
        self.undecodable += 1;
        if let Some(d) = self.decode_errors.iter_mut().find(|d| d.0 == topic) {
            d.1 += 1;
        } else if self.decode_errors.len() < MAX_WARNINGS {
            self.decode_errors.push((topic.to_string(), 1, error.to_string()));
        }
    }

    /// The decoders' errors in one clause: "412 messages of `/pose` did not decode (the first:
    /// ...)", each topic once; empty when every message decoded.
    pub fn decode_errors_said(&self) -> Vec<String> {
        self.decode_errors
            .iter()
            .map(|(t, n, e)| format!("{n} messages of `{t}` did not decode (the first: {e})"))
            .collect()
    }

    /// Settings of the log's own metadata that were refused.
    pub fn bad_metadata(&self) -> u64 {
        self.refused_settings.len() as u64
    }

    /// Reads the setting `key` of the log's metadata record (or bag folder block) `record`: its
    /// JSON text `text` parsed and checked by `validate`, or refused — counted, and said with
    /// its record, key, value and reason, and `instead` (what is used in its place).
    pub fn setting<T: serde::de::DeserializeOwned>(
        &mut self,
        record: &str,
        key: &str,
        text: &str,
        validate: impl Fn(&T) -> crate::error::Result<()>,
        instead: &str,
    ) -> Option<T> {
        let parsed = serde_json::from_str::<T>(text).map_err(|e| match e.classify() {
            serde_json::error::Category::Syntax | serde_json::error::Category::Eof => {
                format!("it is not JSON ({e})")
            }
            _ => e.to_string(),
        });
        match parsed.and_then(|v| validate(&v).map(|()| v).map_err(|e| e.to_string())) {
            Ok(v) => Some(v),
            Err(reason) => {
                self.refuse(record, key, text, &reason, instead);
                None
            }
        }
    }

    /// A setting of the log's metadata refused: counted, and said with its value and `reason`.
    pub fn refuse(&mut self, record: &str, key: &str, value: &str, reason: &str, instead: &str) {
        const SHOWN: usize = 60;
        let shown: String = value.chars().take(SHOWN).collect();
        let cut = if value.chars().count() > SHOWN { "…" } else { "" };
        self.warn(format!(
            "metadata `{record}`: setting `{key}` = `{shown}{cut}` is refused: {reason}; {instead}"
        ));
        self.refused_settings.push(RefusedSetting {
            record: record.into(),
            key: key.into(),
            instead: instead.into(),
        });
    }

    pub(crate) fn warn(&mut self, w: String) {
        if self.read.warnings.len() < MAX_WARNINGS {
            self.read.warnings.push(w);
        }
    }
}

impl LogSummary {
    /// The `source` block of a map made from the log at `path`, read with `opts`.
    pub fn map_source(&self, path: &Path, opts: &LogOptions) -> crate::map::Source {
        crate::map::Source {
            kind: "log".into(),
            scene: self.scene.clone(),
            log: Some(path.display().to_string()),
            method: self.method.clone(),
            settings: serde_json::json!({
                "wrench_topic": self.wrench_topic,
                "pose_topic": self.pose_topic,
                "tf_chain": self.tf_chain,
                "tool": self.tool,
                "tare": opts.tare.map(|t| match t {
                    Tare::Off => serde_json::json!("off"),
                    Tare::Auto => serde_json::json!("auto"),
                    Tare::Seconds(s) => serde_json::json!(s),
                }),
                "lowpass": opts.lowpass,
                "wrench_sign": self.calibration.sign_used,
                "plane": opts.plane.map(Plane::as_str),
                "calibration": self.calibration,
            }),
        }
    }
}

/// Whether the samples of a haptimap log are to be mapped with its own settings.
pub fn own_map_params(s: &LogSummary) -> MapParams {
    s.map_params.unwrap_or_default()
}
