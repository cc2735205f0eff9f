//! Mapping a scan's log offline (`haptimap map scan.mcap`): the same sweeps, the same mappers,
//! the same fusion as online, so the same map3d apart from its `source`.
//!
//! The `haptimap.scan` metadata gives the tool, the mapper's settings and each sweep's span on
//! the log's timeline; each wrench message and the pose logged at the same time make one sample,
//! which goes to the sweep whose span holds it, at the sweep's own time. A log damaged in places
//! maps what is left (the reader counts what it skipped, [`OfflineScan::report`]).

use super::log::{SweepSpan, SCAN_FORMAT, SCAN_METADATA};
use crate::error::{Error, Result};
use crate::log::reader::{self, Event, ReadOptions, ReadReport};
use crate::map::Source;
use crate::map3d::sweep::{SweepMapper, SweepResult};
use crate::map3d::{Map3d, Map3dParams};
use crate::math::{na, Isometry3, UnitQuaternion, Vector3, Wrench6};
use crate::robot::{Sample, Tool};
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
    /// Wrench or pose messages that did not decode, or held non-finite numbers (skipped).
    pub bad_messages: u64,
}

/// Whether the MCAP file at `path` is a scan's log: its `haptimap.scan` metadata, which the
/// writer puts before every message, is in the file's first 256 KiB (only those are read).
///
/// # Errors
/// [`Error::Io`] when the file cannot be read.
pub fn is_scan_log(path: &Path) -> Result<bool> {
    use std::io::Read;
    let mut head = Vec::new();
    let file = std::fs::File::open(path).map_err(|e| Error::io(path, e))?;
    file.take(256 * 1024).read_to_end(&mut head).map_err(|e| Error::io(path, e))?;
    if !head.starts_with(reader::MAGIC) {
        return Ok(false);
    }
    let mut found = false;
    // The prefix ends mid-file: the reader counts that as damage, which does not matter here.
    let _ = reader::read_bytes(&head, path, &ReadOptions::default(), |e| {
        if let Event::Metadata { name, values } = e {
            found |= name == SCAN_METADATA && values.get("format").map(String::as_str) == Some(SCAN_FORMAT);
        }
    });
    Ok(found)
}

#[derive(serde::Deserialize)]
struct WrenchMsg {
    force: V,
    torque: V,
}

#[derive(serde::Deserialize)]
struct V {
    x: f64,
    y: f64,
    z: f64,
}

#[derive(serde::Deserialize)]
struct PoseMsg {
    pose: PoseBody,
}

#[derive(serde::Deserialize)]
struct PoseBody {
    position: V,
    orientation: Q,
}

#[derive(serde::Deserialize)]
struct Q {
    x: f64,
    y: f64,
    z: f64,
    w: f64,
}

/// The numbers after each of `keys` in `data`, searched in order (each from where the last
/// one ended): the layout this crate's writer gives the wrench and pose messages, read without
/// building anything. `None` when the message is not UTF-8, or a key or a number is not where
/// that layout has it: each number runs from its key to a `,` or `}` (the caller then decodes
/// the message in full). `fast_float2` rounds correctly, as serde_json does with
/// `float_roundtrip`: the same f64s (the tests check it, bit for bit).
fn numbers_after<const N: usize>(data: &[u8], keys: [&[u8]; N]) -> Option<[f64; N]> {
    std::str::from_utf8(data).ok()?;
    let mut out = [0.0; N];
    let mut at = 0;
    for (k, key) in keys.iter().enumerate() {
        let i = at + find(data.get(at..)?, key)? + key.len();
        let (v, n) = fast_float2::parse_partial::<f64, _>(&data[i..]).ok()?;
        at = i + n;
        if !matches!(data.get(at), Some(b',' | b'}')) {
            return None;
        }
        out[k] = v;
    }
    Some(out)
}

/// Where `key` first occurs in `hay`. In the writer's layout a key after the first follows the
/// last number's `,` or `},`: those places are looked at first.
fn find(hay: &[u8], key: &[u8]) -> Option<usize> {
    (0..3)
        .find(|&i| hay.get(i..).is_some_and(|h| h.starts_with(key)))
        .or_else(|| memchr::memmem::find(hay, key))
}

fn wrench_of(data: &[u8]) -> Option<Wrench6> {
    let [fx, fy, fz, tx, ty, tz] = match numbers_after(
        data,
        [b"\"force\":{\"x\":", b"\"y\":", b"\"z\":", b"\"torque\":{\"x\":", b"\"y\":", b"\"z\":"],
    ) {
        Some(v) => v,
        None => {
            let m: WrenchMsg = serde_json::from_slice(data).ok()?;
            [m.force.x, m.force.y, m.force.z, m.torque.x, m.torque.y, m.torque.z]
        }
    };
    Some(Wrench6::new(Vector3::new(fx, fy, fz), Vector3::new(tx, ty, tz)))
}

fn pose_of(data: &[u8]) -> Option<Isometry3> {
    let keys: [&[u8]; 7] = [
        b"\"position\":{\"x\":",
        b"\"y\":",
        b"\"z\":",
        b"\"orientation\":{\"x\":",
        b"\"y\":",
        b"\"z\":",
        b"\"w\":",
    ];
    let [x, y, z, qx, qy, qz, qw] = match numbers_after(data, keys) {
        Some(v) => v,
        None => {
            let m: PoseMsg = serde_json::from_slice(data).ok()?;
            let (p, q) = (m.pose.position, m.pose.orientation);
            [p.x, p.y, p.z, q.x, q.y, q.z, q.w]
        }
    };
    let rotation = UnitQuaternion::new_unchecked(na::Quaternion::new(qw, qx, qy, qz));
    Some(Isometry3::from_parts(na::Translation3::new(x, y, z), rotation))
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

/// Wrenches paired with the bytes of the pose logged at their time, on their way to the
/// mapping thread, which decodes the poses: the decoding is shared between the two threads.
#[derive(Default)]
struct Batch {
    /// Each pair: its log time (from the log's start) \[ns\], its wrench, and where its pose
    /// message ends in `poses` (it starts where the one before ends).
    pairs: Vec<(u64, Wrench6, usize)>,
    /// The pose messages, one after the other.
    poses: Vec<u8>,
}

impl Batch {
    /// Pairs a batch holds before it is sent.
    const LEN: usize = 1024;

    fn push(&mut self, t: u64, wrench: Wrench6, pose: &[u8]) {
        self.poses.extend_from_slice(pose);
        self.pairs.push((t, wrench, self.poses.len()));
    }

    fn clear(&mut self) {
        self.pairs.clear();
        self.poses.clear();
    }
}

/// The mapping thread's half: each sweep's mapper, fed the samples the batches make.
struct Mapping {
    spans: Vec<SweepSpan>,
    mappers: Vec<SweepMapper>,
    samples: u64,
    bad_messages: u64,
}

impl Mapping {
    /// Decodes the batch's poses and hands each sample to the sweep whose span holds it.
    fn take(&mut self, b: &Batch) {
        let mut start = 0;
        for &(t, wrench, end) in &b.pairs {
            let data = &b.poses[start..end];
            start = end;
            let Some(pose) = pose_of(data) else {
                self.bad_messages += 1;
                continue;
            };
            let k = self.spans.partition_point(|sp| sp.end_ns < t);
            let Some(sp) = self.spans.get(k).filter(|sp| sp.start_ns <= t) else { continue };
            let sample = Sample { t_ns: t - sp.start_ns, pose, wrench };
            if sample.is_finite() {
                self.mappers[k].push(&sample);
                self.samples += 1;
            } else {
                self.bad_messages += 1;
            }
        }
    }
}

/// Maps the scan log at `path`.
///
/// # Errors
/// [`Error::Io`] when it cannot be read; [`Error::BadLog`] when it is not a scan log or its
/// metadata is unusable.
pub fn map_scan_log(path: &Path) -> Result<OfflineScan> {
    use std::sync::mpsc::{channel, sync_channel};
    let mut setup_err: Option<Error> = None;
    let mut st: Option<Setup> = None;
    let (mut wrench_ch, mut pose_ch) = (None, None);
    let mut pending: Option<(u64, Wrench6)> = None;
    let mut bad_wrenches = 0u64;
    // Reading and the wrenches here, the poses and the mapping on a second thread: the two
    // halves overlap on two cores. Used batches come back to be filled again.
    let (tx, rx) = sync_channel::<Batch>(4);
    let (back_tx, back_rx) = channel::<Batch>();
    let (start_tx, start_rx) = sync_channel::<Mapping>(1);
    let (report, mapping) = std::thread::scope(|scope| {
        let worker = scope.spawn(move || {
            let mut mapping = start_rx.recv().ok()?;
            for mut b in rx {
                mapping.take(&b);
                b.clear();
                let _ = back_tx.send(b);
            }
            Some(mapping)
        });
        let mut batch = Batch::default();
        let report = reader::read(path, &ReadOptions::default(), |e| match e {
            Event::Metadata { name, values }
                if name == SCAN_METADATA && st.is_none() && setup_err.is_none() =>
            {
                match setup(values, path) {
                    Ok(s) => {
                        let mappers =
                            s.spans.iter().map(|sp| SweepMapper::new(sp.y, &s.tool, &s.params)).collect();
                        let spans = s.spans.clone();
                        let _ = start_tx.send(Mapping { spans, mappers, samples: 0, bad_messages: 0 });
                        st = Some(s);
                    }
                    Err(e) => setup_err = Some(e),
                }
            }
            Event::Channel(c) => match c.topic.as_str() {
                "/ft_sensor/wrench" => wrench_ch = Some(c.id),
                "/tool/pose" => pose_ch = Some(c.id),
                _ => {}
            },
            Event::Message { channel, log_time, data, .. } => {
                if st.is_none() {
                    return;
                }
                if Some(channel.id) == wrench_ch {
                    match wrench_of(data) {
                        Some(w) => pending = Some((log_time, w)),
                        None => bad_wrenches += 1,
                    }
                } else if Some(channel.id) == pose_ch {
                    let Some((t, wrench)) = pending.take_if(|(t, _)| *t == log_time) else { return };
                    batch.push(t.saturating_sub(crate::log::writer::LOG_EPOCH_NS), wrench, data);
                    if batch.pairs.len() == Batch::LEN {
                        let next = back_rx.try_recv().unwrap_or_default();
                        let _ = tx.send(std::mem::replace(&mut batch, next));
                    }
                }
            }
            _ => {}
        });
        if !batch.pairs.is_empty() {
            let _ = tx.send(batch);
        }
        drop((tx, start_tx));
        (report, worker.join().expect("the mapping thread does not panic"))
    });
    let report = report?;
    if let Some(e) = setup_err {
        return Err(e);
    }
    let (Some(s), Some(mapping)) = (st, mapping) else {
        return Err(Error::BadLog {
            path: path.to_path_buf(),
            reason: format!("no `{SCAN_METADATA}` metadata: not a scan's log"),
        });
    };
    let results: Vec<SweepResult> =
        mapping.mappers.into_iter().map(|m| m.finish(super::sweep_source())).collect();
    let source = Source {
        kind: "log".into(),
        scene: Some(s.scene),
        log: Some(path.display().to_string()),
        method: Some(s.method),
        settings: s.settings,
    };
    let total = results.iter().map(|r| r.stats.samples).sum();
    let map = crate::map3d::fuse::fuse(&s.tool, &results, &s.params, total, source);
    let bad_messages = bad_wrenches + mapping.bad_messages;
    Ok(OfflineScan { map, report, samples: mapping.samples, bad_messages })
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        /// The fast read of a wrench message gives serde_json's f64s, bit for bit.
        #[test]
        fn fast_numbers_are_serde_jsons(v in proptest::array::uniform6(any::<f64>().prop_filter("finite", |x| x.is_finite()))) {
            let text = format!(
                "{{\"timestamp\":{{\"sec\":1,\"nsec\":2}},\"frame_id\":\"ft_sensor\",\"force\":{{\"x\":{},\"y\":{},\"z\":{}}},\"torque\":{{\"x\":{},\"y\":{},\"z\":{}}}}}",
                serde_json::to_string(&v[0]).unwrap(), serde_json::to_string(&v[1]).unwrap(), serde_json::to_string(&v[2]).unwrap(),
                serde_json::to_string(&v[3]).unwrap(), serde_json::to_string(&v[4]).unwrap(), serde_json::to_string(&v[5]).unwrap()
            );
            let w = wrench_of(text.as_bytes()).unwrap();
            let m: WrenchMsg = serde_json::from_slice(text.as_bytes()).unwrap();
            let theirs = [m.force.x, m.force.y, m.force.z, m.torque.x, m.torque.y, m.torque.z];
            let ours = [w.force.x, w.force.y, w.force.z, w.torque.x, w.torque.y, w.torque.z];
            for (a, b) in ours.iter().zip(theirs) {
                prop_assert_eq!(a.to_bits(), b.to_bits());
            }
        }
    }

    proptest! {
        /// The fast read of a pose message gives serde_json's f64s, bit for bit.
        #[test]
        fn fast_poses_are_serde_jsons(v in proptest::array::uniform7(any::<f64>().prop_filter("finite", |x| x.is_finite()))) {
            let n = |x: f64| serde_json::to_string(&x).unwrap();
            let text = format!(
                "{{\"timestamp\":{{\"sec\":1,\"nsec\":2}},\"frame_id\":\"world\",\"pose\":{{\"position\":{{\"x\":{},\"y\":{},\"z\":{}}},\"orientation\":{{\"x\":{},\"y\":{},\"z\":{},\"w\":{}}}}}}}",
                n(v[0]), n(v[1]), n(v[2]), n(v[3]), n(v[4]), n(v[5]), n(v[6])
            );
            let p = pose_of(text.as_bytes()).unwrap();
            let m: PoseMsg = serde_json::from_slice(text.as_bytes()).unwrap();
            let (a, q) = (m.pose.position, m.pose.orientation);
            let theirs = [a.x, a.y, a.z, q.x, q.y, q.z, q.w];
            let (t, r) = (p.translation.vector, p.rotation.quaternion());
            let ours = [t.x, t.y, t.z, r.i, r.j, r.k, r.w];
            for (a, b) in ours.iter().zip(theirs) {
                prop_assert_eq!(a.to_bits(), b.to_bits());
            }
        }
    }

    #[test]
    fn another_layout_is_decoded_in_full() {
        // Keys in another order, spaces: the fast read fails, serde_json decodes it.
        let text =
            br#"{ "torque": {"x": 4, "y": 5, "z": 6}, "force": {"z": 3, "y": 2, "x": 1}, "frame_id": "s" }"#;
        let w = wrench_of(text).unwrap();
        assert_eq!((w.force.x, w.force.z, w.torque.y), (1.0, 3.0, 5.0));
        assert!(wrench_of(b"{\"force\": 1}").is_none());
    }
}
