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

use super::{ScanConfig, ScanRun};
use crate::error::{Error, Result};
use crate::log::writer::msg::{self, Quat, Time, V3};
use crate::log::writer::{LOG_EPOCH_NS, SCHEMAS, SENSOR_FRAME, WORLD_FRAME};
use crate::map::CornerKind;
use crate::output::{AtomicFile, Staged};
use serde_json::{json, Value};
use std::collections::BTreeMap;
use std::path::Path;

pub use crate::log::writer::{SCAN_FORMAT, SCAN_METADATA, SCAN_VERSION};

const POINT_CLOUD: &str = include_str!("PointCloud.json");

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

struct Writer {
    w: mcap::Writer<AtomicFile>,
    ids: [u16; 6],
    seq: u32,
    buf: Vec<u8>,
    path: std::path::PathBuf,
}

fn err(path: &Path, e: mcap::McapError) -> Error {
    Error::io(path, std::io::Error::other(e.to_string()))
}

impl Writer {
    fn write(&mut self, k: usize, t_ns: u64, v: &impl serde::Serialize) -> Result<()> {
        self.buf.clear();
        serde_json::to_writer(&mut self.buf, v).expect("a message serialises");
        self.seq = self.seq.wrapping_add(1);
        let header = mcap::records::MessageHeader {
            channel_id: self.ids[k],
            sequence: self.seq,
            log_time: LOG_EPOCH_NS + t_ns,
            publish_time: LOG_EPOCH_NS + t_ns,
        };
        self.w.write_to_known_channel(&header, &self.buf).map_err(|e| err(&self.path, e))
    }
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

fn v3(p: &crate::math::Point3) -> V3 {
    V3 { x: p.x, y: p.y, z: p.z }
}

fn color(r: f64, g: f64, b: f64, a: f64) -> Value {
    json!({ "r": r, "g": g, "b": b, "a": a })
}

/// A SceneEntity with `lines` and `triangles` (JSON primitives), for ever.
fn entity(t_ns: u64, id: &str, lines: Vec<Value>, triangles: Vec<Value>) -> Value {
    json!({
        "timestamp": Time::of(t_ns), "frame_id": WORLD_FRAME, "id": id,
        "lifetime": { "sec": 0, "nsec": 0 }, "frame_locked": false, "metadata": [],
        "arrows": [], "cubes": [], "spheres": [], "cylinders": [], "lines": lines,
        "triangles": triangles, "texts": [], "models": []
    })
}

fn identity_pose() -> Value {
    json!({ "position": { "x": 0.0, "y": 0.0, "z": 0.0 }, "orientation": { "x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0 } })
}

/// A LinePrimitive (line strip) through `points`.
fn line(points: &[[f64; 3]], thickness: f64, c: Value) -> Value {
    let pts: Vec<Value> = points.iter().map(|p| json!({ "x": p[0], "y": p[1], "z": p[2] })).collect();
    json!({
        "type": 0, "pose": identity_pose(), "thickness": thickness, "scale_invariant": false,
        "points": pts, "color": c, "colors": [], "indices": []
    })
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

/// Writes the log of `run` to `path` (staged: in place when committed).
///
/// # Errors
/// [`Error::Io`] when writing fails.
pub fn write(path: &Path, cfg: &ScanConfig, run: &ScanRun) -> Result<Staged> {
    // The timeline: sweep k starts after every sweep and move before it.
    let mut spans = Vec::new();
    let mut t0 = 0u64;
    let dt = (1e9 / cfg.control.rate_hz).round() as u64;
    for (k, s) in run.sweeps.iter().enumerate() {
        let last = s.records.last().map(|r| r.sample.t_ns).unwrap_or(0);
        spans.push(SweepSpan { index: s.plan.index, y: s.plan.y, start_ns: t0, end_ns: t0 + last });
        t0 += last + dt;
        if let Some(tr) = run.transfers.get(k) {
            t0 += tr.path.len() as u64 * dt;
        }
    }
    let file = AtomicFile::create(path)?;
    let opts = mcap::WriteOptions::new()
        .compression(Some(mcap::Compression::Zstd))
        .compression_level(1)
        .compression_threads(0)
        .chunk_size(Some(256 * 1024))
        .profile("");
    let mut w = opts.create(file).map_err(|e| err(path, e))?;
    let schema = |w: &mut mcap::Writer<AtomicFile>, name: &str| -> Result<u16> {
        let text = SCHEMAS.iter().find(|(n, _)| *n == name).map(|(_, t)| *t).unwrap_or(POINT_CLOUD);
        w.add_schema(name, "jsonschema", text.as_bytes()).map_err(|e| err(path, e))
    };
    let names = [
        ("/ft_sensor/wrench", "haptimap.WrenchStamped"),
        ("/tool/pose", "foxglove.PoseInFrame"),
        ("/tf", "foxglove.FrameTransform"),
        ("/scan/scene", "foxglove.SceneUpdate"),
        ("/scan/cloud", "foxglove.PointCloud"),
        ("/log", "foxglove.Log"),
    ];
    let mut ids = [0u16; 6];
    let mut known: BTreeMap<&str, u16> = BTreeMap::new();
    for (k, (topic, name)) in names.iter().enumerate() {
        let s = match known.get(name) {
            Some(&s) => s,
            None => {
                let s = schema(&mut w, name)?;
                known.insert(name, s);
                s
            }
        };
        ids[k] = w.add_channel(s, topic, "json", &BTreeMap::new()).map_err(|e| err(path, e))?;
    }
    w.write_metadata(&mcap::records::Metadata {
        name: SCAN_METADATA.into(),
        metadata: metadata(cfg, &spans),
    })
    .map_err(|e| err(path, e))?;
    let mut out = Writer { w, ids, seq: 0, buf: Vec::with_capacity(4096), path: path.to_path_buf() };
    out.write(
        SCENE,
        0,
        &json!({ "deletions": [], "entities": [entity(0, "objects", vec![], objects(cfg))] }),
    )?;
    let mut felt: Vec<[f64; 6]> = Vec::new();
    let q = Quat { x: 0.0, y: 0.0, z: 0.0, w: 1.0 };
    let pose_at = |out: &mut Writer, t: u64, p: V3| -> Result<()> {
        let pose = msg::PoseInFrame {
            timestamp: Time::of(t),
            frame_id: WORLD_FRAME,
            pose: msg::Pose { position: p.clone(), orientation: q.clone() },
        };
        out.write(POSE, t, &pose)?;
        let tf = msg::FrameTransform {
            timestamp: Time::of(t),
            parent_frame_id: WORLD_FRAME,
            child_frame_id: SENSOR_FRAME,
            translation: p,
            rotation: q.clone(),
        };
        out.write(TF, t, &tf)
    };
    for (k, (s, span)) in run.sweeps.iter().zip(&spans).enumerate() {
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
                out.write(WRENCH, t, &m)?;
            }
            let p = r.sample.pose.translation.vector;
            pose_at(&mut out, t, V3 { x: p.x, y: p.y, z: p.z })?;
        }
        let end = span.end_ns;
        if let Some(m) = run.map.sweeps.get(k) {
            let track = line(&m.polyline, 0.0015, color(0.1, 0.6, 0.2, 1.0));
            out.write(SCENE, end, &json!({ "deletions": [], "entities": [entity(end, &format!("sweep-{k}"), vec![track], vec![])] }))?;
        }
        felt.extend(
            s.result
                .contacts
                .iter()
                .map(|c| [c.point.x, c.point.y, c.point.z, c.normal.x, c.normal.y, c.normal.z]),
        );
        out.write(CLOUD, end, &cloud(end, &felt))?;
        let how = s.outcome.stop.abort_reason().unwrap_or_else(|| "reached its goal".into());
        let level = if s.outcome.completed { 2 } else { 3 };
        out.write(LOG, end, &json!({ "timestamp": Time::of(end), "level": level, "message": format!("sweep {k} at y = {:+.4} m: {how}", s.plan.y), "name": "haptimap", "file": "", "line": 0 }))?;
        if let Some(tr) = run.transfers.get(k) {
            let offset = cfg.tool.axis_offset;
            for (i, p) in tr.path.iter().enumerate() {
                let sensor = p - offset;
                pose_at(&mut out, end + (i as u64 + 1) * dt, v3(&sensor))?;
            }
        }
    }
    let end = spans.last().map(|s| s.end_ns).unwrap_or(0);
    let edges: Vec<Value> = run
        .map
        .edges
        .iter()
        .map(|e| {
            let c = match e.kind {
                CornerKind::Convex => color(0.85, 0.1, 0.1, 1.0),
                CornerKind::Concave => color(0.1, 0.2, 0.85, 1.0),
            };
            line(&e.points, 0.003, c)
        })
        .collect();
    out.write(SCENE, end, &json!({ "deletions": [], "entities": [entity(end, "edges", edges, vec![])] }))?;
    let line = format!(
        "scan {}: {}/{} sweeps reached their goal, {} edges",
        if run.completed { "completed" } else { "not completed" },
        run.sweeps.iter().filter(|s| s.outcome.completed).count(),
        run.planned,
        run.map.edges.len()
    );
    out.write(LOG, end, &json!({ "timestamp": Time::of(end), "level": 2, "message": line, "name": "haptimap", "file": "", "line": 0 }))?;
    let Writer { mut w, .. } = out;
    w.finish().map_err(|e| err(path, e))?;
    let file = w.into_inner();
    file.stage()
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
