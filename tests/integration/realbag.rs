//! Bags laid out as real arms record them, mapped with nothing but `--roller-radius`.
//!
//! A recorded exploration (the independent simulator's stool bag, or a haptimap run on a shape
//! of the test's own) is re-recorded as a real arm's driver stack would publish it:
//! - a TF tree: `/tf_static` with `world → base_link` (the robot stands yawed and off the
//!   origin) and `tool0 → ati_sensor` (the sensor mounted upside down and turned), `/tf` at
//!   100 Hz with `base_link → link_1 → tool0` (two moving links, stamped apart);
//! - the wrench at 1 kHz in the sensor's own frame `ati_sensor`, untared (a bias in every axis
//!   and the weight of a 0.35 kg tool below the sensor, with its inertia), with noise, the roller
//!   axis where the test puts it (not where haptimap's default tool has it);
//! - optionally split over several files in a rosbag2 folder with its `metadata.yaml`.
//!
//! The physics of the re-recording: the roller axis A(t) and the contact's force F(t) (world
//! axes, through the axis) are the recording's. The sensor, at orientation R(t) with the axis
//! at `a` in its frame, sits at S = A − R a and reads, in the environment-on-tool convention,
//! `F_s = Rᵀ (F + m (g − S̈)) + bias`, `τ_s = a × Rᵀ F + c × Rᵀ m (g − S̈) + bias` (the contact
//! torque about the axis is the recording's, ≈ 0 for a free-rolling roller).

use crate::harness::{fixture, read_json, run_in, said, stderr, tempdir};
use haptimap::log::ros2::bag::BagWriter;
use haptimap::log::ros2::{MsgKind, Ros2Type, TransformStamped};
use haptimap::log::rosbag2::{metadata_yaml, FileInfo, TopicInfo};
use haptimap::math::na::{Isometry3, Translation3, UnitQuaternion, Vector3};
use rand_chacha::rand_core::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use std::path::{Path, PathBuf};

const WRENCH_TOPIC: &str = "/force_torque_sensor_broadcaster/wrench";
const SENSOR: &str = "ati_sensor";
const G: f64 = 9.806_65;

/// A recorded exploration: per sample, the stamp, the roller axis in the world, and the
/// contact's force and torque about the axis in world axes.
struct Run {
    t_ns: Vec<i64>,
    axis: Vec<Vector3<f64>>,
    force: Vec<Vector3<f64>>,
    torque: Vec<Vector3<f64>>,
}

/// The independent simulator's stool bag (250 Hz; the sensor's axes are the world's, the axis
/// 0.10 m below it; tared, with the inertia of its 0.25 kg).
fn fixture_run() -> Run {
    let bytes = std::fs::read(fixture("ros2/stool.mcap")).unwrap();
    let mut types = std::collections::BTreeMap::new();
    let (mut wrenches, mut poses) = (Vec::new(), Vec::new());
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.unwrap();
        let schema = m.channel.schema.as_ref().unwrap();
        let t = types.entry(m.channel.id).or_insert_with(|| {
            Ros2Type::new(&schema.name, std::str::from_utf8(&schema.data).unwrap()).unwrap()
        });
        if m.channel.topic == "/ft_sensor/wrench" {
            wrenches.push(t.decode_wrench(&m.data).unwrap());
        } else {
            poses.push(t.decode_pose(&m.data).unwrap());
        }
    }
    let v = |a: [f64; 3]| Vector3::new(a[0], a[1], a[2]);
    let a0 = Vector3::new(0.0, 0.0, -0.10);
    let mut run = Run { t_ns: Vec::new(), axis: Vec::new(), force: Vec::new(), torque: Vec::new() };
    for (w, p) in wrenches.iter().zip(&poses) {
        assert_eq!(w.stamp_ns, p.stamp_ns);
        let f = v(w.force);
        run.t_ns.push(w.stamp_ns);
        run.axis.push(v(p.position) + a0);
        run.force.push(f);
        run.torque.push(v(w.torque) - a0.cross(&f));
    }
    run
}

/// A haptimap exploration of `scene` (a file), read back from its log.
fn simulated_run(dir: &Path, scene: &Path, method: &str) -> Run {
    let o = run_in(
        dir,
        &[
            "explore",
            "--scene",
            scene.to_str().unwrap(),
            "--method",
            method,
            "--noise",
            "realistic",
            "--log",
            "sim.mcap",
            "--out",
            "sim",
            "-q",
        ],
    );
    assert!(o.status.success(), "{}", said(&o));
    let mut run = Run { t_ns: Vec::new(), axis: Vec::new(), force: Vec::new(), torque: Vec::new() };
    let opts = haptimap::ingest::LogOptions::default();
    haptimap::ingest::read_samples(&dir.join("sim.mcap"), &opts, |s, summary| {
        let r = s.pose.rotation;
        let a = summary.tool.axis_offset;
        let (f, t) = (s.wrench.force, s.wrench.torque);
        run.t_ns.push(1_800_000_000_000_000_000 + s.t_ns as i64);
        run.axis.push(s.pose.translation.vector + r * a);
        run.force.push(r * f);
        run.torque.push(r * (t - a.cross(&f)));
    })
    .unwrap();
    run
}

/// How the arm, its sensor and the recording are laid out.
struct Rig {
    /// world → base_link.
    base: Isometry3<f64>,
    /// tool0 → sensor.
    mount: Isometry3<f64>,
    /// The roller axis in the sensor frame.
    lever: Vector3<f64>,
    /// The tool below the sensor: mass and centre of mass in the sensor frame.
    mass: f64,
    com: Vector3<f64>,
    /// The sensor's bias: force, torque.
    bias: (Vector3<f64>, Vector3<f64>),
    /// Tilt of the tool about the world y axis: amplitude \[rad\] (a slow sine, 0.15 Hz).
    tilt: f64,
    /// +1: the wrench the environment exerts on the tool; −1: the other convention.
    sign: f64,
    /// Files of the bag folder (1: one MCAP file, no folder).
    files: usize,
    /// How the tool comes down to its first contact.
    lead: Lead,
}

impl Default for Rig {
    fn default() -> Self {
        Rig {
            base: Isometry3::from_parts(
                Translation3::new(-0.35, 0.42, 0.05),
                UnitQuaternion::from_axis_angle(&Vector3::z_axis(), 25f64.to_radians()),
            ),
            mount: Isometry3::from_parts(
                Translation3::new(0.0, 0.0, 0.045),
                UnitQuaternion::from_axis_angle(&Vector3::z_axis(), (-60f64).to_radians()),
            ),
            // The sensor's z points down (the tool flange's), the axis 0.12 m along it, 4 mm off.
            lever: Vector3::new(0.004, 0.0, 0.12),
            mass: 0.35,
            com: Vector3::new(0.002, 0.0, 0.07),
            bias: (Vector3::new(2.3, -4.1, 6.0), Vector3::new(0.11, -0.07, 0.02)),
            tilt: 0.0,
            sign: 1.0,
            files: 1,
            lead: Lead::Hover,
        }
    }
}

impl Rig {
    /// The tool flange's orientation in the world at `t` s: pointing down, tilted about y.
    fn flange(&self, t: f64) -> UnitQuaternion<f64> {
        let tilt = self.tilt * (2.0 * std::f64::consts::PI * 0.15 * t).sin();
        UnitQuaternion::from_axis_angle(&Vector3::y_axis(), tilt)
            * UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI)
    }
    /// The sensor's orientation in the world at `t` s.
    fn sensor_rotation(&self, t: f64) -> UnitQuaternion<f64> {
        self.flange(t) * self.mount.rotation
    }
}

/// Linear interpolation of `v` (sampled at `t`) at `at`.
fn lerp(t: &[i64], v: &[Vector3<f64>], at: i64) -> Vector3<f64> {
    let i = t.partition_point(|&x| x <= at).clamp(1, t.len() - 1);
    let s = (at - t[i - 1]) as f64 / (t[i] - t[i - 1]) as f64;
    v[i - 1] + (v[i] - v[i - 1]) * s.clamp(0.0, 1.0)
}

fn tf(stamp_ns: i64, parent: &str, child: &str, x: &Isometry3<f64>) -> TransformStamped {
    let q = x.rotation.coords;
    TransformStamped {
        stamp_ns,
        parent: parent.into(),
        child: child.into(),
        translation: [x.translation.x, x.translation.y, x.translation.z],
        rotation: [q.x, q.y, q.z, q.w],
    }
}

/// How the tool comes down to its first contact before the recording starts.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Lead {
    /// A second of hovering: the tool 6 mm above its first contact, coming down at a constant
    /// speed, touching nothing.
    Hover,
    /// Held still `still` s, `height` m above the first contact, then brought down onto it in
    /// `descent` s (a smooth move: its inertia is felt, its start and end at rest).
    StillThenDescent { still: f64, descent: f64, height: f64 },
}

impl Lead {
    /// How long before the first contact the recording starts \[s\].
    fn span(&self) -> f64 {
        match self {
            Lead::Hover => 1.0,
            Lead::StillThenDescent { still, descent, .. } => still + descent,
        }
    }

    /// The tool's height above its first contact `s` seconds before it \[m\].
    fn height(&self, s: f64) -> f64 {
        match *self {
            Lead::Hover => 0.006 * s,
            Lead::StillThenDescent { descent, height, .. } if s < descent => {
                // Minimum jerk from rest to rest: h(u) = H (10u³ − 15u⁴ + 6u⁵), u from contact.
                let u = s / descent;
                height * (10.0 * u.powi(3) - 15.0 * u.powi(4) + 6.0 * u.powi(5))
            }
            Lead::StillThenDescent { height, .. } => height,
        }
    }
}

/// The recording's motion on the rig: the roller axis, the contact, the sensor's pose and
/// acceleration at any time, the lead-in before the first contact first.
struct Motion<'a> {
    run: &'a Run,
    rig: &'a Rig,
    t0: i64,
}

impl Motion<'_> {
    fn axis_at(&self, t: i64) -> Vector3<f64> {
        let first = self.run.t_ns[0];
        if t < first {
            self.run.axis[0] + Vector3::new(0.0, 0.0, self.rig.lead.height((first - t) as f64 / 1e9))
        } else {
            lerp(&self.run.t_ns, &self.run.axis, t)
        }
    }

    fn contact_at(&self, t: i64) -> (Vector3<f64>, Vector3<f64>) {
        if t < self.run.t_ns[0] {
            (Vector3::zeros(), Vector3::zeros())
        } else {
            (lerp(&self.run.t_ns, &self.run.force, t), lerp(&self.run.t_ns, &self.run.torque, t))
        }
    }

    fn secs(&self, t: i64) -> f64 {
        (t - self.t0) as f64 / 1e9
    }

    fn sensor_at(&self, t: i64) -> Isometry3<f64> {
        let r = self.rig.sensor_rotation(self.secs(t));
        Isometry3::from_parts(Translation3::from(self.axis_at(t) - r * self.rig.lever), r)
    }

    /// The sensor's acceleration: a central difference over 8 ms (the recording's own samples
    /// are 4 ms apart; a shorter step would see the kinks of the interpolation).
    fn acc_at(&self, t: i64) -> Vector3<f64> {
        let h = 8_000_000;
        let p = |t: i64| self.sensor_at(t).translation.vector;
        (p(t + h) - p(t) * 2.0 + p(t - h)) / (h as f64 / 1e9).powi(2)
    }

    /// The wrench the sensor reads at `t` (with its bias and sign; without noise): the contact,
    /// and the tool's weight and inertia.
    fn wrench_at(&self, t: i64) -> (Vector3<f64>, Vector3<f64>) {
        let rig = self.rig;
        let r = rig.sensor_rotation(self.secs(t));
        let (f, tau_axis) = self.contact_at(t);
        let load = r.inverse_transform_vector(&((Vector3::new(0.0, 0.0, -G) - self.acc_at(t)) * rig.mass));
        let f_s = r.inverse_transform_vector(&f);
        let force = f_s + load + rig.bias.0;
        let torque =
            r.inverse_transform_vector(&tau_axis) + rig.lever.cross(&f_s) + rig.com.cross(&load) + rig.bias.1;
        (force * rig.sign, torque * rig.sign)
    }

    /// The moving TF links at `t`: base_link → link_1 (swinging about z) → tool0.
    fn links_at(&self, t: i64) -> [TransformStamped; 2] {
        let world_tool0 = self.sensor_at(t) * self.rig.mount.inverse();
        let base_tool0 = self.rig.base.inverse() * world_tool0;
        let swing = 0.3 * (0.5 * self.secs(t)).sin();
        let link1 = Isometry3::from_parts(
            Translation3::new(0.0, 0.0, 0.163),
            UnitQuaternion::from_axis_angle(&Vector3::z_axis(), swing),
        );
        [tf(t, "base_link", "link_1", &link1), tf(t, "link_1", "tool0", &(link1.inverse() * base_tool0))]
    }
}

/// Messages written, per topic.
#[derive(Default)]
struct Counts {
    wrench: u64,
    tf: u64,
    statics: u64,
}

/// Writes the stretch `from..to` of the recording into the bag file `path` (the static mounts
/// first when `first`): /tf at 100 Hz, 3 ms after the wrench's 10 ms marks, the wrench at 1 kHz.
fn write_file(
    m: &Motion,
    path: &Path,
    (from, to): (i64, i64),
    first: bool,
    rng: &mut ChaCha8Rng,
    n: &mut Counts,
) -> FileInfo {
    let (nf, nt) = (Normal::new(0.0, 0.05).unwrap(), Normal::new(0.0, 0.002).unwrap());
    let file = std::io::BufWriter::new(std::fs::File::create(path).unwrap());
    let mut b = BagWriter::create(file, true).unwrap();
    let (ch_static, ch_tf) =
        (b.channel("/tf_static", MsgKind::Tf).unwrap(), b.channel("/tf", MsgKind::Tf).unwrap());
    let ch_wrench = b.channel(WRENCH_TOPIC, MsgKind::Wrench).unwrap();
    let (mut messages, mut start, mut last) = (0u64, None, from);
    if first {
        let statics = [tf(m.t0, "world", "base_link", &m.rig.base), tf(m.t0, "tool0", SENSOR, &m.rig.mount)];
        b.tf(ch_static, m.t0, &statics).unwrap();
        (messages, n.statics, start) = (messages + 1, n.statics + 1, Some(m.t0));
    }
    let mut t = from;
    while t < to {
        if (t - m.t0) % 10_000_000 == 3_000_000 {
            b.tf(ch_tf, t, &m.links_at(t)).unwrap();
            (messages, n.tf) = (messages + 1, n.tf + 1);
        }
        if (t - m.t0) % 1_000_000 == 0 {
            let (force, torque) = m.wrench_at(t);
            let noisy = |v: Vector3<f64>, d: &Normal<f64>, rng: &mut ChaCha8Rng| {
                [v.x + d.sample(rng), v.y + d.sample(rng), v.z + d.sample(rng)]
            };
            let (fa, ta) = (noisy(force, &nf, rng), noisy(torque, &nt, rng));
            b.write(ch_wrench, t, &haptimap::log::ros2::bag::encode_wrench(t, SENSOR, fa, ta)).unwrap();
            (messages, n.wrench, last) = (messages + 1, n.wrench + 1, t);
            start.get_or_insert(t);
        }
        t += 1_000_000;
    }
    b.finish().unwrap();
    let name = path.file_name().unwrap().to_string_lossy().into_owned();
    let start = start.unwrap_or(from);
    FileInfo { path: name, start_ns: start, duration_ns: last - start, messages }
}

/// Re-records `run` on `rig` at `out` (a file, or a folder when `rig.files` > 1), with the
/// rig's lead-in before it.
fn record(run: &Run, rig: &Rig, out: &Path, seed: u64) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let t0 = run.t_ns[0] - (rig.lead.span() * 1e9).round() as i64;
    let end = *run.t_ns.last().unwrap();
    let motion = Motion { run, rig, t0 };
    let files: Vec<PathBuf> = if rig.files > 1 {
        std::fs::create_dir_all(out).unwrap();
        (0..rig.files).map(|i| out.join(format!("rig_{i}.mcap"))).collect()
    } else {
        vec![out.to_path_buf()]
    };
    // Each file's share, in whole 10 ms.
    let span = ((end - t0) / rig.files as i64 / 10_000_000 + 1) * 10_000_000;
    let mut counts = Counts::default();
    let infos: Vec<FileInfo> = files
        .iter()
        .enumerate()
        .map(|(k, path)| {
            let stretch = (t0 + span * k as i64, (t0 + span * (k as i64 + 1)).min(end + 1));
            write_file(&motion, path, stretch, k == 0, &mut rng, &mut counts)
        })
        .collect();
    if rig.files > 1 {
        let topic = |name: &str, type_name: &str, messages| TopicInfo {
            name: name.into(),
            type_name: type_name.into(),
            messages,
        };
        let topics = [
            topic("/tf_static", "tf2_msgs/msg/TFMessage", counts.statics),
            topic("/tf", "tf2_msgs/msg/TFMessage", counts.tf),
            topic(WRENCH_TOPIC, "geometry_msgs/msg/WrenchStamped", counts.wrench),
        ];
        let yaml = metadata_yaml(&infos, &topics, &Default::default());
        std::fs::write(out.join("metadata.yaml"), yaml).unwrap();
    }
}

/// Maps `bag` with `extra` flags against `truth`; the metrics' `map` block.
fn map_metrics(dir: &Path, bag: &Path, truth: &Path, extra: &[&str]) -> (serde_json::Value, String) {
    let _ = std::fs::remove_file(dir.join("m.json"));
    let mut args = vec![
        "map",
        bag.to_str().unwrap(),
        "--truth",
        truth.to_str().unwrap(),
        "--out",
        "out",
        "--metrics-json",
        "m.json",
        "--roller-radius",
        "0.02",
    ];
    args.extend_from_slice(extra);
    let o = run_in(dir, &args);
    assert!(o.status.success(), "{}", said(&o));
    (read_json(&dir.join("m.json"))["map"].clone(), String::from_utf8_lossy(&o.stdout).into_owned())
}

fn assert_every_corner(m: &serde_json::Value, what: &str) {
    let n = m["corners_true"].as_u64().unwrap();
    assert!(n >= 4, "{what}: {m}");
    for k in ["corners_found", "corners_matched", "kind_correct"] {
        assert_eq!(m[k].as_u64(), Some(n), "{what}: {k}: {m}");
    }
    assert!(m["position_error_mm_max"].as_f64().unwrap() <= 1.0, "{what}: {m}");
    assert!(m["angle_error_deg_max"].as_f64().unwrap() <= 1.5, "{what}: {m}");
}

/// The stool bag re-recorded on a real arm's layout (TF tree, rotated and offset sensor,
/// untared, 1 kHz, tool weight) maps every corner within 1 mm and 1.5°, with the frames, the
/// bias, the sign and the lever arm found from the data alone; split over a bag folder it maps
/// to the same map.
#[test]
fn a_real_arms_bag_maps_with_nothing_but_the_roller_radius() {
    let d = tempdir();
    let run = fixture_run();
    let truth = fixture("ros2/stool.truth.json");
    record(&run, &Rig::default(), &d.path().join("arm.mcap"), 1);
    let (m, said_) = map_metrics(d.path(), &d.path().join("arm.mcap"), &truth, &[]);
    assert_every_corner(&m, "one file");
    assert!(m["hausdorff_mm"].as_f64().unwrap() <= 1.0, "{m}");
    // The chain and the estimates are said.
    assert!(said_.contains("world → base_link → link_1 → tool0 → ati_sensor"), "{said_}");
    assert!(said_.contains("(estimated)"), "{said_}");
    let map = read_json(&d.path().join("out/arm.json"));
    let est = &map["source"]["settings"]["calibration"];
    let lever = est["offset_used"].as_array().unwrap_or_else(|| panic!("no offset_used in {est}"));
    for (got, want) in lever.iter().zip([0.004, 0.0, 0.12]) {
        assert!((got.as_f64().unwrap() - want).abs() < 1.5e-3, "lever arm {lever:?}");
    }
    assert_eq!(est["sign_used"], "env-on-tool", "{est}");
    // /tf_static never a pose stream.
    assert_eq!(map["source"]["settings"]["pose_topic"], "/tf", "{}", map["source"]);

    // The same run over three files of a bag folder: the same map.
    record(&run, &Rig { files: 3, ..Rig::default() }, &d.path().join("arm_bag"), 1);
    let (m2, said2) = map_metrics(d.path(), &d.path().join("arm_bag"), &truth, &[]);
    assert!(said2.contains("3 files"), "{said2}");
    assert_eq!(m, m2);
    let folder_map = read_json(&d.path().join("out/arm_bag.json"));
    assert_eq!(map["polyline"], folder_map["polyline"]);
    assert_eq!(map["discontinuities"], folder_map["discontinuities"]);
}

/// The other sign convention and a tilting tool with its weight: the sign is found, and the
/// weight taken off with --tool-mass (the tilt turns it in the sensor frame: without the mass
/// the map is worse).
#[test]
fn the_sign_is_found_and_the_tools_weight_taken_off() {
    let d = tempdir();
    let run = fixture_run();
    let truth = fixture("ros2/stool.truth.json");
    let rig = Rig { sign: -1.0, tilt: 12f64.to_radians(), ..Rig::default() };
    record(&run, &rig, &d.path().join("tilt.mcap"), 2);
    let bag = d.path().join("tilt.mcap");
    let (with, _) =
        map_metrics(d.path(), &bag, &truth, &["--tool-mass", "0.35", "--tool-com", "0.002,0,0.07"]);
    assert_every_corner(&with, "with the tool's mass");
    let map = read_json(&d.path().join("out/tilt.json"));
    assert_eq!(map["source"]["settings"]["calibration"]["sign_used"], "tool-on-env", "{}", map["source"]);
    let (without, _) = map_metrics(d.path(), &bag, &truth, &[]);
    let angle = |m: &serde_json::Value| m["angle_error_deg_max"].as_f64().unwrap_or(f64::INFINITY);
    let haus = |m: &serde_json::Value| m["hausdorff_mm"].as_f64().unwrap();
    assert!(angle(&without) > angle(&with) || haus(&without) > haus(&with), "{with}\n{without}");
}

/// A wrong roller offset or sign is refused with the estimate and the flag to use; with
/// --trust-flags it is used.
#[test]
fn wrong_geometry_flags_are_refused_with_the_estimate() {
    let d = tempdir();
    record(&fixture_run(), &Rig::default(), &d.path().join("arm.mcap"), 3);
    let o = run_in(d.path(), &["map", "arm.mcap", "--out", "o", "--roller-offset", "0,0,-0.2"]);
    assert_eq!(o.status.code(), Some(1), "{}", said(&o));
    let msg = stderr(&o);
    let at = msg.find("roller axis is at (").expect("an estimate") + "roller axis is at (".len();
    let est: Vec<f64> =
        msg[at..msg[at..].find(')').unwrap() + at].split(", ").map(|x| x.parse().unwrap()).collect();
    for (got, want) in est.iter().zip([0.004, 0.0, 0.12]) {
        assert!((got - want).abs() < 2e-3, "{msg}");
    }
    assert!(msg.contains("--roller-offset"), "{msg}");
    assert!(!d.path().join("o").exists(), "a refused map wrote {:?}", d.path().join("o"));
    let o = run_in(d.path(), &["map", "arm.mcap", "--out", "o", "--wrench-sign", "tool-on-env"]);
    assert_eq!(o.status.code(), Some(1), "{}", said(&o));
    assert!(stderr(&o).contains("--wrench-sign env-on-tool"), "{}", said(&o));
    let o =
        run_in(d.path(), &["map", "arm.mcap", "--out", "o", "--roller-offset", "0,0,-0.2", "--trust-flags"]);
    assert!(o.status.success(), "{}", said(&o));
}

/// A tree with a missing link: the error names the frames there are and the link that is not.
#[test]
fn a_broken_tf_tree_names_its_frames_and_the_missing_link() {
    let d = tempdir();
    let mut run = fixture_run();
    run.t_ns.truncate(600);
    run.axis.truncate(600);
    record(&run, &Rig::default(), &d.path().join("arm.mcap"), 4);
    let o = run_in(d.path(), &["map", "arm.mcap", "--out", "o", "--sensor-frame", "ft_link"]);
    assert_eq!(o.status.code(), Some(1), "{}", said(&o));
    let msg = stderr(&o);
    for frame in ["ft_link", "world", "base_link", "tool0", "ati_sensor"] {
        assert!(msg.contains(frame), "{frame}: {msg}");
    }
    let o = run_in(d.path(), &["map", "arm.mcap", "--out", "o", "--fixed-frame", "tool9"]);
    assert_eq!(o.status.code(), Some(1), "{}", said(&o));
    assert!(stderr(&o).contains("tool9"), "{}", said(&o));
}

/// A shape of the test's own (a ramp, a step, a 120° ridge), explored by haptimap with both
/// methods, re-recorded on the real arm's layout: every corner within 1 mm and 1.5°.
#[test]
fn an_unseen_shape_on_a_real_arms_layout() {
    let d = tempdir();
    let scene = d.path().join("ridge.json");
    std::fs::write(
        &scene,
        r#"{"name": "ridge", "table": {"x_min": -0.1, "x_max": 0.6, "material": "wood"},
            "objects": [
              {"name": "step", "polygon": [[0.08, 0], [0.20, 0], [0.20, 0.03], [0.08, 0.03]], "material": "wood"},
              {"name": "ridge", "polygon": [[0.28, 0], [0.42, 0], [0.35, 0.0404]], "material": "wood"}],
            "start_x": 0.0, "goal_x": 0.5}"#,
    )
    .unwrap();
    for method in ["m1", "m2"] {
        let run = simulated_run(d.path(), &scene, method);
        let bag = d.path().join(format!("ridge-{method}.mcap"));
        record(&run, &Rig::default(), &bag, 5);
        let (m, _) = map_metrics(d.path(), &bag, &scene, &[]);
        assert_every_corner(&m, method);
    }
}

/// A sqlite3 bag, a ROS 1 bag and a folder of sqlite3 files are named and refused with how to
/// convert them (exit 1), by `map` and `inspect`.
#[test]
fn db3_and_ros1_bags_are_refused_with_how_to_convert_them() {
    let d = tempdir();
    let mut db3 = b"SQLite format 3\0".to_vec();
    db3.resize(4096, 0);
    std::fs::write(d.path().join("run.db3"), &db3).unwrap();
    std::fs::write(d.path().join("run.bag"), b"#ROSBAG V2.0\nE\0\0\0").unwrap();
    std::fs::create_dir(d.path().join("sqlite_bag")).unwrap();
    std::fs::write(d.path().join("sqlite_bag/sqlite_bag_0.db3"), &db3).unwrap();
    std::fs::write(
        d.path().join("sqlite_bag/metadata.yaml"),
        "rosbag2_bagfile_information:\n  version: 5\n  storage_identifier: sqlite3\n  relative_file_paths:\n    - sqlite_bag_0.db3\n",
    )
    .unwrap();
    for (input, want) in [("run.db3", "sqlite3"), ("run.bag", "ROS 1"), ("sqlite_bag", "sqlite3")] {
        for cmd in ["map", "inspect"] {
            let o = run_in(d.path(), &[cmd, input]);
            assert_eq!(o.status.code(), Some(1), "{cmd} {input}: {}", said(&o));
            let msg = stderr(&o);
            assert!(msg.contains(want) && msg.contains("rosbags-convert"), "{cmd} {input}: {msg}");
        }
    }
}

/// A sensor held still in the air for 0.4 s, brought down onto the surface in 0.1 s (the move's
/// inertia felt: no contact, but not steady) and pressing: `--tare auto` tares from the still
/// 0.4 s and maps every corner; a still stretch too short to tare from is refused with what was
/// seen (how long still, at what force).
#[test]
fn a_still_start_then_a_short_descent_is_tared_from_the_still_part() {
    let d = tempdir();
    let run = fixture_run();
    let truth = fixture("ros2/stool.truth.json");
    let rig =
        Rig { lead: Lead::StillThenDescent { still: 0.4, descent: 0.1, height: 0.006 }, ..Rig::default() };
    let bag = d.path().join("still.mcap");
    record(&run, &rig, &bag, 4);
    let (m, said_) = map_metrics(d.path(), &bag, &truth, &["--tare", "auto"]);
    assert_every_corner(&m, "tared from the still stretch");
    assert_eq!(m["corners_found"], m["corners_true"], "no false corner: {m}");
    assert!(m["hausdorff_mm"].as_f64().unwrap() <= 1.0, "{m}");
    assert!(!said_.contains("no bias is removed"), "{said_}");
    let at = said_.find("from the ").expect("the stretch the bias came from") + "from the ".len();
    let secs: f64 = said_[at..].split(' ').next().unwrap().parse().unwrap();
    assert!((0.35..=0.45).contains(&secs), "tared from {secs} s, not the still 0.4 s: {said_}");
    let bias =
        read_json(&d.path().join("out/still.json"))["source"]["settings"]["calibration"]["bias"].clone();
    let b: Vec<f64> = bias.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect();
    // The bias removed is the sensor's bias and the tool's weight at rest, in the sensor frame.
    let r = rig.sensor_rotation(0.0);
    let want = rig.bias.0 + r.inverse_transform_vector(&(Vector3::new(0.0, 0.0, -G) * rig.mass));
    for k in 0..3 {
        assert!((b[k] - want[k]).abs() < 0.02, "bias {b:?}, want {want:?}");
    }

    // Still for 20 ms only, then the same descent: no tare stretch, said with what was seen.
    let rig =
        Rig { lead: Lead::StillThenDescent { still: 0.02, descent: 0.1, height: 0.006 }, ..Rig::default() };
    let bag = d.path().join("short.mcap");
    record(&run, &rig, &bag, 5);
    let (_, said_) = map_metrics(d.path(), &bag, &truth, &["--tare", "auto"]);
    assert!(said_.contains("no bias is removed"), "{said_}");
    assert!(said_.contains("the force is still for only 0.0"), "how long it was still: {said_}");
    assert!(
        said_.contains(" N) where a tare needs 0.050 s"),
        "at what force, and what a tare needs: {said_}"
    );
}
