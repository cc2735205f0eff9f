//! Mapping a scan's log offline (`haptimap map scan.mcap`): the same sweeps, the same mappers,
//! the same fusion as online, so the same map3d apart from its `source`.
//!
//! The `haptimap.scan` metadata, which the writer puts before every message, gives the tool,
//! the mapper's settings and each sweep's span on the log's timeline. The samples come from the
//! sample stream every log is read through ([`crate::ingest`]: each wrench paired with the pose
//! at its stamp, on a second thread from the reading one); each goes to the sweep whose span
//! holds it, at the sweep's own time. A log damaged in places maps what is left
//! (the reader counts what it skipped, [`OfflineScan::report`]).

use super::log::{SweepSpan, SCAN_FORMAT, SCAN_METADATA};
use crate::error::{Error, Result};
use crate::ingest::{self, LogOptions, LogSummary};
use crate::log::reader::{self, Event, ReadOptions, ReadReport};
use crate::map::{Mapper, Source};
use crate::map3d::sweep::{SweepMapper, SweepResult};
use crate::map3d::{Map3d, Map3dParams};
use crate::robot::{Sample, Tool};
use std::collections::BTreeMap;
use std::path::Path;

/// A scan log mapped offline.
#[derive(Debug)]
pub struct OfflineScan {
    /// The map.
    pub map: Map3d,
    /// What the reader read and skipped.
    pub report: ReadReport,
    /// Samples mapped.
    pub samples: u64,
    /// Wrench or pose messages refused: they did not decode, held non-finite or out-of-range
    /// numbers, or went back in time (skipped).
    pub bad_messages: u64,
}

/// The bytes of a file's head that hold a scan log's metadata (the writer puts it first).
const HEAD: u64 = 256 * 1024;

/// The `haptimap.scan` metadata of the MCAP file at `path`, when it is a scan's log: read from
/// the file's first 256 KiB, where the writer puts it before every message.
///
/// # Errors
/// [`Error::Io`] when the file cannot be read.
pub fn scan_metadata(path: &Path) -> Result<Option<BTreeMap<String, String>>> {
    use std::io::Read;
    let mut head = Vec::new();
    let file = std::fs::File::open(path).map_err(|e| Error::io(path, e))?;
    file.take(HEAD).read_to_end(&mut head).map_err(|e| Error::io(path, e))?;
    if !head.starts_with(reader::MAGIC) {
        return Ok(None);
    }
    let mut found = None;
    // The prefix ends mid-file: the reader counts that as damage, which does not matter here.
    let _ = reader::read_bytes(&head, path, &ReadOptions::default(), |e| {
        if let Event::Metadata { name, values } = e {
            let ours = name == SCAN_METADATA && values.get("format").map(String::as_str) == Some(SCAN_FORMAT);
            if ours && found.is_none() {
                found = Some(values.clone());
            }
        }
    });
    Ok(found)
}

/// Whether the MCAP file at `path` is a scan's log (see [`scan_metadata`]).
///
/// # Errors
/// [`Error::Io`] when the file cannot be read.
pub fn is_scan_log(path: &Path) -> Result<bool> {
    Ok(scan_metadata(path)?.is_some())
}

/// What the metadata says.
struct Setup {
    tool: Tool,
    params: Map3dParams,
    spans: Vec<SweepSpan>,
    settings: serde_json::Value,
    scene: String,
    method: String,
}

fn setup(values: &std::collections::BTreeMap<String, String>, path: &Path) -> Result<Setup> {
    let bad = |what: &str, e: String| Error::BadLog {
        path: path.to_path_buf(),
        reason: format!("metadata `{SCAN_METADATA}`: `{what}`: {e}"),
    };
    let get = |k: &str| values.get(k).ok_or_else(|| bad(k, "missing".into()));
    let tool: Tool = serde_json::from_str(get("tool")?).map_err(|e| bad("tool", e.to_string()))?;
    tool.validate().map_err(|e| bad("tool", e.to_string()))?;
    let params: Map3dParams =
        serde_json::from_str(get("map_params")?).map_err(|e| bad("map_params", e.to_string()))?;
    let spans: Vec<SweepSpan> =
        serde_json::from_str(get("sweeps")?).map_err(|e| bad("sweeps", e.to_string()))?;
    if spans.len() > 100_000 {
        return Err(bad("sweeps", format!("{} sweeps is more than 100000", spans.len())));
    }
    for (i, s) in spans.iter().enumerate() {
        if !s.y.is_finite() || s.end_ns < s.start_ns || (i > 0 && s.start_ns <= spans[i - 1].end_ns) {
            return Err(bad("sweeps", format!("sweep {i} has a bad span or y")));
        }
    }
    let settings =
        values.get("source_settings").and_then(|s| serde_json::from_str(s).ok()).unwrap_or_default();
    Ok(Setup {
        tool,
        params,
        spans,
        settings,
        scene: values.get("scene").cloned().unwrap_or_default(),
        method: values.get("method").cloned().unwrap_or_default(),
    })
}

/// The sweeps' mappers as one: each sample goes to the sweep whose span holds its time, at the
/// sweep's own time; samples between sweeps (the moves) go nowhere.
struct Sweeps {
    spans: Vec<SweepSpan>,
    mappers: Vec<SweepMapper>,
    /// Samples handed to a sweep.
    samples: u64,
}

impl Sweeps {
    fn new(s: &Setup) -> Self {
        let mappers = s.spans.iter().map(|sp| SweepMapper::new(sp.y, &s.tool, &s.params)).collect();
        Sweeps { spans: s.spans.clone(), mappers, samples: 0 }
    }
}

impl Mapper for Sweeps {
    type Map = Vec<SweepResult>;

    fn push(&mut self, s: &Sample) {
        let t = s.t_ns;
        let k = self.spans.partition_point(|sp| sp.end_ns < t);
        let Some(sp) = self.spans.get(k).filter(|sp| sp.start_ns <= t) else { return };
        self.mappers[k].push(&Sample { t_ns: t - sp.start_ns, ..*s });
        self.samples += 1;
    }

    fn finish(self, source: Source) -> Vec<SweepResult> {
        self.mappers.into_iter().map(|m| m.finish(source.clone())).collect()
    }
}

/// Maps the scan log at `path`.
///
/// # Errors
/// [`Error::Io`] when it cannot be read; [`Error::BadLog`] when it is not a scan log, its
/// metadata is unusable, or it holds no wrench or pose stream.
pub fn map_scan_log(path: &Path) -> Result<OfflineScan> {
    let values = scan_metadata(path)?.ok_or_else(|| Error::BadLog {
        path: path.to_path_buf(),
        reason: format!("no `{SCAN_METADATA}` metadata: not a scan's log"),
    })?;
    let s = setup(&values, path)?;
    let (summary, sweeps) = ingest::map_log(path, &LogOptions::default(), |_: &LogSummary| Sweeps::new(&s))?;
    let sweeps = sweeps.unwrap_or_else(|| Sweeps::new(&s));
    let samples = sweeps.samples;
    let results = sweeps.finish(super::sweep_source());
    let source = Source {
        kind: "log".into(),
        scene: Some(s.scene),
        log: Some(path.display().to_string()),
        method: Some(s.method),
        settings: s.settings,
    };
    let total = results.iter().map(|r| r.stats.samples).sum();
    let map = crate::map3d::fuse::fuse(&s.tool, &results, &s.params, total, source);
    Ok(OfflineScan { map, report: summary.read.clone(), samples, bad_messages: summary.refused() })
}
