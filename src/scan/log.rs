//! A scan's MCAP log: what Foxglove's 3D panel shows, and what `haptimap map` maps again.
//!
//! Written once the sweeps are done, in scan order on one timeline: sweep 0, the move to sweep
//! 1, sweep 1, … (sweep k's samples at its own time plus the time of everything before it).
//! JSON messages with `jsonschema` schemas, zstd chunks, as the 2D log:
//!
//! | topic | schema | when |
//! | --- | --- | --- |
//! | `/ft_sensor/wrench` | `haptimap.WrenchStamped` | each fresh sensor sample of a sweep |
//! | `/tool/pose` | `foxglove.PoseInFrame` | each control cycle, sweeps and moves |
//! | `/tf` | `foxglove.FrameTransform` (world → ft_sensor) | each control cycle |
//! | `/scan/scene` | `foxglove.SceneUpdate` | the objects (triangle lists of their meshes) at the start; each sweep's track at its end; the crease edges at the end |
//! | `/scan/cloud` | `foxglove.PointCloud` | the contact points felt so far (x, y, z as float32), at the end of each sweep |
//! | `/log` | `foxglove.Log` | each sweep's end, the scan's end |
//!
//! The metadata record `haptimap.scan` comes first: the format, the tool, the mapper's
//! settings, and each sweep's y and time span on the log's timeline, which is all `map` needs
//! to cut the sample stream back into sweeps. `foxglove.PointCloud`'s schema is the official one
//! (foxglove-sdk `schemas/jsonschema`) without its two newest optional properties (`uuid`,
//! `lineage`, which refers to a file of its own).

use super::{ScanConfig, ScanRun, SweepRun, Transfer};
use crate::error::Result;
use crate::log::foxglove::msg::{self, Quat, Time, V3};
use crate::log::foxglove::{
    color, identity_pose, line3, log_line, scene_update, Level, POINT_CLOUD, SCHEMAS, SENSOR_FRAME,
    WORLD_FRAME,
};
use crate::log::mcap_json::{JsonMcap, Tap, LOG_EPOCH_NS};
pub use crate::log::writer::{SCAN_FORMAT, SCAN_METADATA, SCAN_VERSION};
use crate::map::CornerKind;
use crate::map3d::Map3d;
use crate::output::Staged;
use serde_json::{json, Value};
use std::collections::BTreeMap;
use std::path::Path;

/// Topics (index into the channel table).
const WRENCH: usize = 0;
const POSE: usize = 1;
const TF: usize = 2;
const SCENE: usize = 3;
const CLOUD: usize = 4;
const LOG: usize = 5;

/// One sweep's place on the log's timeline, as the metadata records it.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SweepSpan {
    /// Its index.
    pub index: usize,
    /// Its plane's y \[m\].
    pub y: f64,
    /// Its first sample's time on the log's timeline, from the log's start \[ns\]; the sweep's
    /// own times are the log's minus this.
    pub start_ns: u64,
    /// Its last sample's time on the log's timeline \[ns\].
    pub end_ns: u64,
}

/// The metadata of a scan: format, settings, the sweeps' spans.
fn metadata(cfg: &ScanConfig, spans: &[SweepSpan]) -> BTreeMap<String, String> {
    let mut m = BTreeMap::new();
    m.insert("format".into(), SCAN_FORMAT.into());
    m.insert("format_version".into(), SCAN_VERSION.to_string());
    m.insert("scene".into(), cfg.scene.name.clone());
    m.insert("method".into(), cfg.control.method.as_str().into());
    m.insert("seed".into(), cfg.seed.to_string());
    m.insert("noise".into(), cfg.noise.as_str().into());
    m.insert("tool".into(), serde_json::to_string(&cfg.tool).expect("a tool serialises"));
    m.insert("map_params".into(), serde_json::to_string(&cfg.map_params()).expect("settings serialise"));
    m.insert("source_settings".into(), cfg.map_source().settings.to_string());
    m.insert("sweeps".into(), serde_json::to_string(spans).expect("spans serialise"));
    m.insert("start_time_ns".into(), LOG_EPOCH_NS.to_string());
    m.insert("version".into(), env!("CARGO_PKG_VERSION").into());
    m
}

/// The objects as triangle lists of their meshes.
fn objects(cfg: &ScanConfig) -> Vec<Value> {
    cfg.scene
        .solids()
        .iter()
        .map(|s| {
            let (v, t) = &s.mesh;
            let points: Vec<Value> = t
                .iter()
                .flat_map(|tri| {
                    tri.iter()
                        .map(|&i| json!({ "x": v[i as usize].x, "y": v[i as usize].y, "z": v[i as usize].z }))
                })
                .collect();
            let c = if s.name == "table" { color(0.75, 0.65, 0.5, 1.0) } else { color(0.6, 0.6, 0.65, 0.8) };
            json!({ "pose": identity_pose(), "points": points, "color": c, "colors": [], "indices": [] })
        })
        .collect()
}

/// A PointCloud of `points` (x, y, z as little-endian float32).
fn cloud(t_ns: u64, points: &[[f64; 6]]) -> Value {
    use base64_lite::encode;
    let mut data = Vec::with_capacity(points.len() * 12);
    for p in points {
        for v in &p[..3] {
            data.extend_from_slice(&(*v as f32).to_le_bytes());
        }
    }
    json!({
        "timestamp": Time::of(t_ns), "frame_id": WORLD_FRAME, "pose": identity_pose(), "point_stride": 12,
        "fields": [ { "name": "x", "offset": 0, "type": 7 }, { "name": "y", "offset": 4, "type": 7 },
                    { "name": "z", "offset": 8, "type": 7 } ],
        "data": encode(&data)
    })
}

/// The channels of a scan's log: (topic, schema name), in the order they are added.
const CHANNELS: [(&str, &str); 6] = [
    ("/ft_sensor/wrench", "haptimap.WrenchStamped"),
    ("/tool/pose", "foxglove.PoseInFrame"),
    ("/tf", "foxglove.FrameTransform"),
    ("/scan/scene", "foxglove.SceneUpdate"),
    ("/scan/cloud", "foxglove.PointCloud"),
    ("/log", "foxglove.Log"),
];

/// A scan's log being written: the file (or the view's tap) and its channels' ids.
pub(super) struct Writer {
    out: JsonMcap,
    ids: [u16; 6],
}

impl Writer {
    /// The file at `path` with the scan's channels (each schema added when a channel first
    /// needs it) and its metadata.
    fn create(path: &Path, metadata: BTreeMap<String, String>) -> Result<Self> {
        Self::with(JsonMcap::create(path)?, metadata)
    }

    /// The scan's channels and `metadata` on `out`.
    fn with(mut out: JsonMcap, metadata: BTreeMap<String, String>) -> Result<Self> {
        let mut ids = [0u16; 6];
        let mut known: BTreeMap<&str, u16> = BTreeMap::new();
        for (k, (topic, name)) in CHANNELS.iter().enumerate() {
            let s = match known.get(name) {
                Some(&s) => s,
                None => {
                    let text =
                        SCHEMAS.iter().find(|(n, _)| n == name).map(|(_, t)| *t).unwrap_or(POINT_CLOUD);
                    let s = out.schema(name, text)?;
                    known.insert(name, s);
                    s
                }
            };
            ids[k] = out.channel(s, topic)?;
        }
        out.metadata(SCAN_METADATA, metadata)?;
        Ok(Writer { out, ids })
    }

    fn write(&mut self, k: usize, t_ns: u64, v: &impl serde::Serialize) -> Result<()> {
        self.out.write(self.ids[k], t_ns, v)
    }

    /// The sensor's pose at `t`, as a pose and as the world → ft_sensor transform.
    fn pose(&mut self, t: u64, p: V3) -> Result<()> {
        let q = Quat { x: 0.0, y: 0.0, z: 0.0, w: 1.0 };
        let frame_id = WORLD_FRAME;
        let pose = msg::PoseInFrame {
            timestamp: Time::of(t),
            frame_id,
            pose: msg::Pose { position: p.clone(), orientation: q.clone() },
        };
        self.write(POSE, t, &pose)?;
        let tf = msg::FrameTransform {
            timestamp: Time::of(t),
            parent_frame_id: WORLD_FRAME,
            child_frame_id: SENSOR_FRAME,
            translation: p,
            rotation: q,
        };
        self.write(TF, t, &tf)
    }

    /// A scene update holding one entity of `lines` and `triangles`, at `t`.
    fn scene(&mut self, t: u64, id: &str, lines: Vec<msg::Line>, triangles: Vec<Value>) -> Result<()> {
        let mut e = crate::log::foxglove::entity(t, id, lines, vec![], vec![]);
        e.triangles = triangles;
        self.write(SCENE, t, &scene_update(vec![e]))
    }
}

/// The log's timeline: sweep k starts after every sweep and move before it, each a control
/// cycle apart. The file and the view's stream both step it.
pub(super) struct Timeline {
    /// Where the next sweep or move starts \[ns\].
    t0: u64,
    /// One control cycle \[ns\].
    pub(super) dt: u64,
}

impl Timeline {
    pub(super) fn new(cfg: &ScanConfig) -> Self {
        Timeline { t0: 0, dt: (1e9 / cfg.control.rate_hz).round() as u64 }
    }

    /// The span of sweep `s`, from now; the timeline moves past it.
    pub(super) fn sweep(&mut self, s: &SweepRun) -> SweepSpan {
        let last = s.records.last().map(|r| r.sample.t_ns).unwrap_or(0);
        let span = SweepSpan { index: s.plan.index, y: s.plan.y, start_ns: self.t0, end_ns: self.t0 + last };
        self.t0 += last + self.dt;
        span
    }

    /// The move `tr` after the last sweep: the timeline moves past it.
    pub(super) fn transfer(&mut self, tr: &Transfer) {
        self.t0 += tr.path.len() as u64 * self.dt;
    }
}

/// Every sweep's span on the log's timeline, and one control cycle \[ns\].
fn timeline(cfg: &ScanConfig, run: &ScanRun) -> (Vec<SweepSpan>, u64) {
    let mut clock = Timeline::new(cfg);
    let mut spans = Vec::new();
    for (k, s) in run.sweeps.iter().enumerate() {
        spans.push(clock.sweep(s));
        if let Some(tr) = run.transfers.get(k) {
            clock.transfer(tr);
        }
    }
    (spans, clock.dt)
}

/// Writes the log of `run` to `path` (staged: in place when committed).
///
/// # Errors
/// [`crate::Error::Io`] when writing fails.
pub fn write(path: &Path, cfg: &ScanConfig, run: &ScanRun) -> Result<Staged> {
    let (spans, dt) = timeline(cfg, run);
    let mut out = Writer::create(path, metadata(cfg, &spans))?;
    out.begin(cfg)?;
    let mut felt: Vec<[f64; 6]> = Vec::new();
    for (k, (s, span)) in run.sweeps.iter().zip(&spans).enumerate() {
        let track = run.map.sweeps.get(k).map(|m| m.polyline.as_slice());
        out.sweep(k, s, span, track, &mut felt)?;
        if let Some(tr) = run.transfers.get(k) {
            out.transfer(cfg, span.end_ns, tr, dt)?;
        }
    }
    let end = spans.last().map(|s| s.end_ns).unwrap_or(0);
    out.end(&run.map, &last_line(run), end)?;
    out.out.finish()
}

/// The scan's last line.
pub(super) fn last_line(run: &ScanRun) -> String {
    format!(
        "scan {}: {}/{} sweeps reached their goal, {} edges",
        if run.completed { "completed" } else { "not completed" },
        run.sweeps.iter().filter(|s| s.outcome.completed).count(),
        run.planned,
        run.map.edges.len()
    )
}

impl Writer {
    /// The view's writer: the log's schemas, channels and messages, to `tap` only.
    pub(super) fn tap_only(tap: Box<dyn Tap>) -> Result<Self> {
        Self::with(JsonMcap::tap_only(tap), BTreeMap::new())
    }

    /// The scene's objects, at the start.
    pub(super) fn begin(&mut self, cfg: &ScanConfig) -> Result<()> {
        self.scene(0, "objects", vec![], objects(cfg))
    }

    /// Sweep `k` on the log's timeline at `span`: its cycles, then at its end its `track`, the
    /// cloud of the contacts felt so far (`felt`, grown by this sweep's) and its line.
    pub(super) fn sweep(
        &mut self,
        k: usize,
        s: &SweepRun,
        span: &SweepSpan,
        track: Option<&[[f64; 3]]>,
        felt: &mut Vec<[f64; 6]>,
    ) -> Result<()> {
        for r in &s.records {
            let t = span.start_ns + r.sample.t_ns;
            if r.fresh {
                let wr = &r.sample.wrench;
                let m = msg::Wrench {
                    timestamp: Time::of(t),
                    frame_id: SENSOR_FRAME,
                    force: V3 { x: wr.force.x, y: wr.force.y, z: wr.force.z },
                    torque: V3 { x: wr.torque.x, y: wr.torque.y, z: wr.torque.z },
                };
                self.write(WRENCH, t, &m)?;
            }
            let p = r.sample.pose.translation.vector;
            self.pose(t, V3 { x: p.x, y: p.y, z: p.z })?;
        }
        let end = span.end_ns;
        if let Some(track) = track {
            self.track(end, k, track)?;
        }
        felt.extend(
            s.result
                .contacts
                .iter()
                .map(|c| [c.point.x, c.point.y, c.point.z, c.normal.x, c.normal.y, c.normal.z]),
        );
        self.write(CLOUD, end, &cloud(end, felt))?;
        let how = s.outcome.stop.abort_reason().unwrap_or_else(|| "reached its goal".into());
        let level = if s.outcome.completed { Level::Info } else { Level::Warning };
        self.write(LOG, end, &log_line(end, level, &format!("sweep {k} at y = {:+.4} m: {how}", s.plan.y)))
    }

    /// Sweep `k`'s track (its contact points), as the scene entity `sweep-k`, at `t`.
    pub(super) fn track(&mut self, t: u64, k: usize, track: &[[f64; 3]]) -> Result<()> {
        let line = line3(track, 0.0015, color(0.1, 0.6, 0.2, 1.0));
        self.scene(t, &format!("sweep-{k}"), vec![line], vec![])
    }

    /// The move `tr` after a sweep that ended at `end`: one pose per cycle.
    pub(super) fn transfer(&mut self, cfg: &ScanConfig, end: u64, tr: &Transfer, dt: u64) -> Result<()> {
        for (i, p) in tr.path.iter().enumerate() {
            let sensor = p - cfg.tool.axis_offset;
            self.pose(end + (i as u64 + 1) * dt, V3 { x: sensor.x, y: sensor.y, z: sensor.z })?;
        }
        Ok(())
    }

    /// The crease edges of `map`, as the scene entity `edges`, at `t`.
    pub(super) fn edges(&mut self, t: u64, map: &Map3d) -> Result<()> {
        let edges: Vec<msg::Line> = map
            .edges
            .iter()
            .map(|e| {
                let c = match e.kind {
                    CornerKind::Convex => color(0.85, 0.1, 0.1, 1.0),
                    CornerKind::Concave => color(0.1, 0.2, 0.85, 1.0),
                };
                line3(&e.points, 0.003, c)
            })
            .collect();
        self.scene(t, "edges", edges, vec![])
    }

    /// The crease edges of `map` and the scan's last `line`, at `end`.
    pub(super) fn end(&mut self, map: &Map3d, line: &str, end: u64) -> Result<()> {
        self.edges(end, map)?;
        self.write(LOG, end, &log_line(end, Level::Info, line))
    }
}

/// Base64 (RFC 4648, with padding) for the point cloud's bytes.
mod base64_lite {
    const ALPHABET: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";

    pub fn encode(data: &[u8]) -> String {
        let mut out = String::with_capacity(data.len().div_ceil(3) * 4);
        for chunk in data.chunks(3) {
            let b = [chunk[0], *chunk.get(1).unwrap_or(&0), *chunk.get(2).unwrap_or(&0)];
            let n = (u32::from(b[0]) << 16) | (u32::from(b[1]) << 8) | u32::from(b[2]);
            for (i, shift) in [18, 12, 6, 0].iter().enumerate() {
                if i <= chunk.len() {
                    out.push(ALPHABET[((n >> shift) & 63) as usize] as char);
                } else {
                    out.push('=');
                }
            }
        }
        out
    }

    #[cfg(test)]
    mod tests {
        #[test]
        fn rfc_4648_test_vectors() {
            for (plain, coded) in [
                ("", ""),
                ("f", "Zg=="),
                ("fo", "Zm8="),
                ("foo", "Zm9v"),
                ("foob", "Zm9vYg=="),
                ("fooba", "Zm9vYmE="),
                ("foobar", "Zm9vYmFy"),
            ] {
                assert_eq!(super::encode(plain.as_bytes()), coded);
            }
        }
    }
}
