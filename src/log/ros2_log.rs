//! Recording a run as a ROS 2 bag (`explore --log-format ros2`): a rosbag2 folder in MCAP
//! storage, as `ros2 bag record -s mcap` writes it — `<name>_0.mcap` and `metadata.yaml` — that
//! ROS 2 tools (`ros2 bag info`, rosbags, mcap_ros2, Foxglove) read, and that `haptimap map`
//! maps back to the run's map.
//!
//! | topic | type | rate |
//! | --- | --- | --- |
//! | `/ft_sensor/wrench` | `geometry_msgs/msg/WrenchStamped` (frame `ft_sensor`) | each fresh sensor sample |
//! | `/tf` | `tf2_msgs/msg/TFMessage` (`world` → `ft_sensor`) | each control cycle |
//! | `/map/path` | `nav_msgs/msg/Path`: the map's contact points so far | 1 Hz and at the end |
//! | `/map/corners` | `visualization_msgs/msg/MarkerArray`: a sphere and a label per corner | at each corner event and at the end |
//!
//! Little-endian CDR, zstd chunks. Stamps are the run's time from
//! [`super::writer::LOG_EPOCH_NS`]. The MCAP file carries the `haptimap.run` metadata record of
//! haptimap's own logs (its pose topic `/tf`), so `haptimap map` needs no flags;
//! `metadata.yaml` carries the tool in `custom_data` (`haptimap.tool`) for other readers. Both
//! files are written to temporary names and renamed into place when the run ends.

use super::ros2::bag::{self, BagWriter, Marker};
use super::ros2::{MsgKind, TransformStamped};
use super::rosbag2::{metadata_yaml, FileInfo, TopicInfo};
use super::writer::{topics, RunHeader, RunLog, LOG_EPOCH_NS, RUN_METADATA, SENSOR_FRAME, WORLD_FRAME};
use crate::error::{Error, Result};
use crate::map::{CornerKind, Preview};
use crate::output::{AtomicFile, Batch};
use crate::record::{Outcome, Record};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The map's contact points as a path.
pub const PATH_TOPIC: &str = "/map/path";
/// The corners as markers.
pub const CORNERS_TOPIC: &str = "/map/corners";
/// Simulated time between path updates \[ns\] (1 Hz).
const PATH_PERIOD_NS: u64 = 1_000_000_000;

/// The bag file's name in its folder: `<folder name>_0.mcap`, as rosbag2 names it.
pub fn bag_file(folder: &Path) -> PathBuf {
    let name = folder.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_else(|| "run".into());
    folder.join(format!("{name}_0.mcap"))
}

/// A run's ROS 2 bag being written.
pub struct Ros2Log {
    w: Option<BagWriter<AtomicFile>>,
    folder: PathBuf,
    ch: Channels,
    counts: [u64; 4],
    first_ns: Option<u64>,
    last_ns: u64,
    next_path_ns: u64,
    events: usize,
    tool: crate::robot::Tool,
}

/// The channel ids: wrench, TF, path, corners.
#[derive(Clone, Copy)]
struct Channels([u16; 4]);

const TYPES: [&str; 4] = [
    "geometry_msgs/msg/WrenchStamped",
    "tf2_msgs/msg/TFMessage",
    "nav_msgs/msg/Path",
    "visualization_msgs/msg/MarkerArray",
];

impl Ros2Log {
    /// Starts the bag folder of the run `header` describes at `folder` (made if missing).
    ///
    /// # Errors
    /// [`Error::Io`] when the folder or the file cannot be made.
    pub fn create(folder: &Path, header: &RunHeader) -> Result<Self> {
        if folder.is_file() {
            return Err(Error::io(folder, std::io::Error::other("is a file: a ROS 2 bag is a folder")));
        }
        let file = AtomicFile::create(&bag_file(folder))?;
        let mut w = BagWriter::create(file, true)?;
        let ids = [
            w.channel(topics::WRENCH, MsgKind::Wrench)?,
            w.channel(topics::TF, MsgKind::Tf)?,
            w.channel_of(PATH_TOPIC, TYPES[2], &bag::path_schema())?,
            w.channel_of(CORNERS_TOPIC, TYPES[3], &bag::marker_array_schema())?,
        ];
        let mut meta = header.metadata.clone();
        meta.insert("pose_topic".into(), topics::TF.into());
        meta.insert("log_format".into(), "ros2".into());
        w.metadata(RUN_METADATA, meta)?;
        Ok(Ros2Log {
            w: Some(w),
            folder: folder.to_path_buf(),
            ch: Channels(ids),
            counts: [0; 4],
            first_ns: None,
            last_ns: 0,
            next_path_ns: 0,
            events: usize::MAX,
            tool: header.tool,
        })
    }

    fn put(&mut self, k: usize, t_ns: u64, data: &[u8]) -> Result<()> {
        let Some(w) = self.w.as_mut() else { return Ok(()) };
        w.write(self.ch.0[k], (LOG_EPOCH_NS + t_ns) as i64, data)?;
        self.counts[k] += 1;
        self.first_ns.get_or_insert(t_ns);
        self.last_ns = self.last_ns.max(t_ns);
        Ok(())
    }

    fn path(&mut self, t_ns: u64, map: &dyn Preview) -> Result<()> {
        let points: Vec<[f64; 3]> = map.contour(0, map.points()).iter().map(|p| [p.x, 0.0, p.y]).collect();
        let data = bag::encode_path(stamp(t_ns), WORLD_FRAME, &points);
        self.put(2, t_ns, &data)
    }

    fn corners(&mut self, t_ns: u64, map: &dyn Preview) -> Result<()> {
        let mut markers = Vec::new();
        for (i, d) in map.corners().iter().enumerate() {
            let color = match d.kind {
                CornerKind::Convex => [0.85, 0.1, 0.1, 1.0],
                CornerKind::Concave => [0.1, 0.3, 0.9, 1.0],
            };
            let at = [d.position[0], 0.0, d.position[1]];
            markers.push(Marker {
                ns: "corners".into(),
                id: i as i32,
                kind: 2,
                position: at,
                scale: [0.006; 3],
                color,
                text: String::new(),
            });
            markers.push(Marker {
                ns: "labels".into(),
                id: i as i32,
                kind: 9,
                position: [at[0], 0.0, at[2] + 0.012],
                scale: [0.0, 0.0, 0.008],
                color,
                text: format!("{} {:.1}°", d.kind.as_str(), d.turn_deg.abs()),
            });
        }
        let data = bag::encode_markers(stamp(t_ns), WORLD_FRAME, &markers);
        self.put(3, t_ns, &data)
    }
}

/// A run time as a ROS stamp.
fn stamp(t_ns: u64) -> i64 {
    (LOG_EPOCH_NS + t_ns) as i64
}

impl RunLog for Ros2Log {
    fn record(&mut self, rec: &Record, map: &dyn Preview) -> Result<()> {
        if let Some(what) = rec.non_finite() {
            let what = format!("{what} at t = {:.3} s", rec.sample.t());
            return Err(Error::NonFinite { path: self.folder.clone(), what });
        }
        let s = &rec.sample;
        let t = s.t_ns;
        let v = |v: &crate::math::Vector3| [v.x, v.y, v.z];
        if rec.fresh {
            let data = bag::encode_wrench(stamp(t), SENSOR_FRAME, v(&s.wrench.force), v(&s.wrench.torque));
            self.put(0, t, &data)?;
        }
        let q = s.pose.rotation.coords;
        let tf = TransformStamped {
            stamp_ns: stamp(t),
            parent: WORLD_FRAME.into(),
            child: SENSOR_FRAME.into(),
            translation: v(&s.pose.translation.vector),
            rotation: [q.x, q.y, q.z, q.w],
        };
        self.put(1, t, &bag::encode_tf(&[tf]))?;
        if t >= self.next_path_ns {
            self.next_path_ns = t + PATH_PERIOD_NS;
            self.path(t, map)?;
        }
        if map.events() != self.events {
            self.events = map.events();
            self.corners(t, map)?;
        }
        Ok(())
    }

    fn finish(&mut self, _outcome: &Outcome, map: &dyn Preview) -> Result<Batch> {
        let t = self.last_ns;
        self.path(t, map)?;
        self.corners(t, map)?;
        let Some(w) = self.w.take() else {
            return Err(Error::BadLog {
                path: self.folder.clone(),
                reason: "the log was already finished".into(),
            });
        };
        let mut batch = Batch::new();
        batch.push(w.finish()?.stage()?);
        let file = bag_file(&self.folder);
        let start = LOG_EPOCH_NS + self.first_ns.unwrap_or(0);
        let messages: u64 = self.counts.iter().sum();
        let files = [FileInfo {
            path: file.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default(),
            start_ns: start as i64,
            duration_ns: (self.last_ns - self.first_ns.unwrap_or(0)) as i64,
            messages,
        }];
        let names = [topics::WRENCH, topics::TF, PATH_TOPIC, CORNERS_TOPIC];
        let topics: Vec<TopicInfo> = (0..4)
            .map(|k| TopicInfo {
                name: names[k].into(),
                type_name: TYPES[k].into(),
                messages: self.counts[k],
            })
            .collect();
        let mut custom = BTreeMap::new();
        custom.insert(
            super::rosbag2::CUSTOM_TOOL.to_string(),
            serde_json::to_string(&self.tool).expect("serialises"),
        );
        let yaml = metadata_yaml(&files, &topics, &custom);
        batch.write(&self.folder.join("metadata.yaml"), yaml.as_bytes())?;
        Ok(batch)
    }

    fn abort(&mut self) {
        self.w = None;
    }
}
