//! Mapping a scan's log offline (`haptimap map scan.mcap`): the same sweeps, the same mappers,
//! the same fusion as online, so the same map3d apart from its `source`.
//!
//! The `haptimap.scan` metadata gives the tool, the mapper's settings and each sweep's span on
//! the log's timeline; each wrench message and the pose logged at the same time make one sample,
//! which goes to the sweep whose span holds it, at the sweep's own time. A log damaged in places
//! maps what is left (the reader counts what it skipped, [`OfflineScan::report`]).
//!
//! Two threads share the work: the calling thread reads the file (chunks decompressed, CRCs
//! checked) and hands the wrench and pose messages, in file order, in batches to a second
//! one, which pairs them, decodes them and feeds the mappers. The wrenches are decoded on the
//! reading thread instead while the second one has batches waiting. Messages in this crate's
//! layout are read by a fast path (the numbers after their keys, parsed in place); any other
//! layout is decoded in full by serde_json, with the same f64s.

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

/// Where the numbers of a message are, in the layout this crate's writer gives it: the key of
/// each number, in order. The first is looked for anywhere (a prepared searcher); each one
/// after it just after the number before (past its `,` or `},`), else anywhere after it.
struct Layout<const N: usize> {
    first: memchr::memmem::Finder<'static>,
    keys: [&'static [u8]; N],
}

impl<const N: usize> Layout<N> {
    fn new(keys: [&'static [u8]; N]) -> Self {
        Layout { first: memchr::memmem::Finder::new(keys[0]), keys }
    }

    /// The numbers after each key in `data`, each key searched from where the number before
    /// ended, read without building anything. `None` when a key or a number is not where the
    /// layout has it: each number runs from its key to a `,` or `}` (the caller then decodes
    /// the message in full). `fast_float2` rounds correctly, as serde_json does with
    /// `float_roundtrip`: the same f64s (the tests check it, bit for bit).
    fn numbers(&self, data: &[u8]) -> Option<[f64; N]> {
        let mut out = [0.0; N];
        let mut at = 0;
        for (k, key) in self.keys.iter().enumerate() {
            let rest = data.get(at..)?;
            let found = if k == 0 { self.first.find(rest) } else { find(rest, key) };
            let i = at + found? + key.len();
            let (v, n) = fast_float2::parse_partial::<f64, _>(&data[i..]).ok()?;
            at = i + n;
            if !matches!(data.get(at), Some(b',' | b'}')) {
                return None;
            }
            out[k] = v;
        }
        Some(out)
    }
}

/// Where `key` first occurs in `hay`: its first three places looked at first.
fn find(hay: &[u8], key: &[u8]) -> Option<usize> {
    let here = |i: usize| hay.len() >= i + key.len() && hay[i..].iter().zip(key).all(|(a, b)| a == b);
    (0..3).find(|&i| here(i)).or_else(|| memchr::memmem::find(hay, key))
}

static WRENCH_LAYOUT: std::sync::LazyLock<Layout<6>> = std::sync::LazyLock::new(|| {
    Layout::new([b"\"force\":{\"x\":", b"\"y\":", b"\"z\":", b"\"torque\":{\"x\":", b"\"y\":", b"\"z\":"])
});

static POSE_LAYOUT: std::sync::LazyLock<Layout<7>> = std::sync::LazyLock::new(|| {
    Layout::new([
        b"\"position\":{\"x\":",
        b"\"y\":",
        b"\"z\":",
        b"\"orientation\":{\"x\":",
        b"\"y\":",
        b"\"z\":",
        b"\"w\":",
    ])
});

fn wrench_of(data: &[u8]) -> Option<Wrench6> {
    let [fx, fy, fz, tx, ty, tz] = match WRENCH_LAYOUT.numbers(data) {
        Some(v) => v,
        None => {
            let m: WrenchMsg = serde_json::from_slice(data).ok()?;
            [m.force.x, m.force.y, m.force.z, m.torque.x, m.torque.y, m.torque.z]
        }
    };
    Some(Wrench6::new(Vector3::new(fx, fy, fz), Vector3::new(tx, ty, tz)))
}

fn pose_of(data: &[u8]) -> Option<Isometry3> {
    let [x, y, z, qx, qy, qz, qw] = match POSE_LAYOUT.numbers(data) {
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

/// A wrench or pose message on its way to the mapping thread.
#[derive(Clone, Copy)]
enum Item {
    /// A wrench message decoded on the reading thread (`None`: it did not decode).
    Wrench(u64, Option<Wrench6>),
    /// A wrench message left for the mapping thread: its bytes end at this offset of
    /// [`Batch::bytes`] (they start where the item before ends).
    RawWrench(u64, usize),
    /// A pose message, its bytes likewise.
    Pose(u64, usize),
}

/// The wrench and pose messages, in file order, with their log times, on their way to the
/// mapping thread. The poses are decoded there; the wrenches there too while it keeps up, else
/// on the reading thread: the decoding is shared out between the two threads (decoding is the
/// same on either, so the samples are too).
#[derive(Default)]
struct Batch {
    items: Vec<Item>,
    /// The messages left to decode, one after the other.
    bytes: Vec<u8>,
}

impl Batch {
    /// Items a batch holds before it is sent.
    const LEN: usize = 1024;

    fn raw(&mut self, data: &[u8]) -> usize {
        self.bytes.extend_from_slice(data);
        self.bytes.len()
    }

    fn clear(&mut self) {
        self.items.clear();
        self.bytes.clear();
    }
}

/// The mapping thread's half: pairs each wrench with the pose logged at its time, and hands
/// the sample to the sweep whose span holds it.
struct Mapping {
    spans: Vec<SweepSpan>,
    mappers: Vec<SweepMapper>,
    /// The last wrench that decoded, with its log time, until a pose at that time takes it.
    pending: Option<(u64, Wrench6)>,
    samples: u64,
    bad_messages: u64,
}

impl Mapping {
    fn new(spans: Vec<SweepSpan>, mappers: Vec<SweepMapper>) -> Self {
        Mapping { spans, mappers, pending: None, samples: 0, bad_messages: 0 }
    }

    /// Takes a batch's messages, in order.
    fn take(&mut self, b: &Batch) {
        let mut start = 0;
        for item in &b.items {
            match *item {
                Item::Wrench(t, w) => self.wrench(t, w),
                Item::RawWrench(t, end) => {
                    self.wrench(t, wrench_of(&b.bytes[start..end]));
                    start = end;
                }
                Item::Pose(t, end) => {
                    self.pose(t, &b.bytes[start..end]);
                    start = end;
                }
            }
        }
    }

    fn wrench(&mut self, log_time: u64, w: Option<Wrench6>) {
        match w {
            Some(w) => self.pending = Some((log_time, w)),
            None => self.bad_messages += 1,
        }
    }

    fn pose(&mut self, log_time: u64, data: &[u8]) {
        let Some((t, wrench)) = self.pending.take_if(|(t, _)| *t == log_time) else { return };
        let Some(pose) = pose_of(data) else {
            self.bad_messages += 1;
            return;
        };
        let t = t.saturating_sub(crate::log::writer::LOG_EPOCH_NS);
        let k = self.spans.partition_point(|sp| sp.end_ns < t);
        let Some(sp) = self.spans.get(k).filter(|sp| sp.start_ns <= t) else { return };
        let sample = Sample { t_ns: t - sp.start_ns, pose, wrench };
        if sample.is_finite() {
            self.mappers[k].push(&sample);
            self.samples += 1;
        } else {
            self.bad_messages += 1;
        }
    }
}

/// Maps the scan log at `path`.
///
/// # Errors
/// [`Error::Io`] when it cannot be read; [`Error::BadLog`] when it is not a scan log or its
/// metadata is unusable.
pub fn map_scan_log(path: &Path) -> Result<OfflineScan> {
    use std::sync::atomic::{AtomicUsize, Ordering};
    use std::sync::mpsc::{channel, sync_channel};
    let mut setup_err: Option<Error> = None;
    let mut st: Option<Setup> = None;
    let (mut wrench_ch, mut pose_ch) = (None, None);
    // Reading here, decoding and mapping on a second thread: the two halves overlap on two
    // cores. Used batches come back to be filled again. While the mapping thread has batches
    // waiting, the wrenches are decoded here.
    let (tx, rx) = sync_channel::<Batch>(4);
    let (back_tx, back_rx) = channel::<Batch>();
    let (start_tx, start_rx) = sync_channel::<Mapping>(1);
    let waiting = &AtomicUsize::new(0);
    let (report, mapping) = std::thread::scope(|scope| {
        let worker = scope.spawn(move || {
            let mut mapping = start_rx.recv().ok()?;
            for mut b in rx {
                mapping.take(&b);
                waiting.fetch_sub(1, Ordering::Relaxed);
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
                        let _ = start_tx.send(Mapping::new(s.spans.clone(), mappers));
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
                let item = if Some(channel.id) == wrench_ch {
                    if waiting.load(Ordering::Relaxed) >= 2 {
                        Item::Wrench(log_time, wrench_of(data))
                    } else {
                        Item::RawWrench(log_time, batch.raw(data))
                    }
                } else if Some(channel.id) == pose_ch {
                    Item::Pose(log_time, batch.raw(data))
                } else {
                    return;
                };
                batch.items.push(item);
                if batch.items.len() == Batch::LEN {
                    let next = back_rx.try_recv().unwrap_or_default();
                    waiting.fetch_add(1, Ordering::Relaxed);
                    let _ = tx.send(std::mem::replace(&mut batch, next));
                }
            }
            _ => {}
        });
        if !batch.items.is_empty() {
            waiting.fetch_add(1, Ordering::Relaxed);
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
    Ok(OfflineScan { map, report, samples: mapping.samples, bad_messages: mapping.bad_messages })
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

    /// The same messages give the same samples and counts whichever thread decodes the
    /// wrenches; a wrench that does not decode leaves the one before it waiting for its pose.
    #[test]
    fn pairing_is_the_same_whoever_decodes_the_wrenches() {
        let wrench = |f: f64| {
            format!("{{\"force\":{{\"x\":{f},\"y\":0.0,\"z\":1.0}},\"torque\":{{\"x\":0.0,\"y\":0.0,\"z\":0.0}}}}")
        };
        let pose = |x: f64| {
            format!("{{\"pose\":{{\"position\":{{\"x\":{x},\"y\":0.0,\"z\":0.1}},\"orientation\":{{\"x\":0.0,\"y\":0.0,\"z\":0.0,\"w\":1.0}}}}}}")
        };
        let e = crate::log::writer::LOG_EPOCH_NS;
        // (log time, wrench or pose, its bytes): a good wrench at 1, a bad one at 2, the pose
        // at 1 (takes the good one), a pose at 2 (nothing waits), a wrench and pose at 3.
        let msgs = [
            (e + 1, true, wrench(0.5)),
            (e + 2, true, "{\"force\": 1}".to_string()),
            (e + 1, false, pose(0.1)),
            (e + 2, false, pose(0.2)),
            (e + 3, true, wrench(0.7)),
            (e + 3, false, pose(0.3)),
        ];
        let run = |raw: bool| {
            let span = SweepSpan { index: 0, y: 0.0, start_ns: 0, end_ns: 10 };
            let (tool, params) = (Tool::default(), Map3dParams::default());
            let mut m = Mapping::new(vec![span], vec![SweepMapper::new(0.0, &tool, &params)]);
            let mut b = Batch::default();
            for (t, is_wrench, data) in &msgs {
                let item = match (is_wrench, raw) {
                    (true, true) => Item::RawWrench(*t, b.raw(data.as_bytes())),
                    (true, false) => Item::Wrench(*t, wrench_of(data.as_bytes())),
                    (false, _) => Item::Pose(*t, b.raw(data.as_bytes())),
                };
                b.items.push(item);
            }
            m.take(&b);
            let result = m.mappers.pop().unwrap().finish(crate::scan::sweep_source());
            (m.samples, m.bad_messages, result)
        };
        let (a, b) = (run(true), run(false));
        assert_eq!((a.0, a.1), (2, 1));
        assert_eq!(a, b);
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
