//! ROS 2 bags read through the `mcap` crate and decoded by `log::ros2`: the synthetic bags of
//! `tests/fixtures/ros2/make_bags.py` (every value checked against what the script wrote) and
//! the real `stool.mcap`.

use haptimap::log::ros2::{self, MsgKind, Ros2Msg, Ros2Type, TransformStamped};
use std::collections::BTreeMap;

const N: u64 = 250;
const DT_NS: u64 = 4_000_000;
const T0_NS: u64 = 1_700_000_000 * 1_000_000_000 + 123_000_000;

fn fixture(name: &str) -> Vec<u8> {
    let path = format!("{}/tests/fixtures/ros2/{name}", env!("CARGO_MANIFEST_DIR"));
    std::fs::read(&path).unwrap_or_else(|e| panic!("{path}: {e}"))
}

/// The values `make_bags.py` wrote for sample k, recomputed with the same operations.
fn wrench_values(k: u64) -> ([f64; 3], [f64; 3]) {
    let k = k as f64;
    ([0.01 * k, -0.5, 10.0], [0.001 * k, -0.002 * k, 0.25])
}

fn pose_values(k: u64) -> ([f64; 3], [f64; 4]) {
    let k = k as f64;
    let s = 1e-3 * k;
    ([1e-4 * k, 0.05, 0.3 - 1e-5 * k], [0.0, 0.0, s, (1.0 - s * s).sqrt()])
}

/// What a bag holds, decoded.
#[derive(Default)]
struct Bag {
    profile: String,
    /// topic → (schema name, schema text)
    schemas: BTreeMap<String, (String, String)>,
    /// (topic, log time, first byte pair of the data, decoded message)
    messages: Vec<(String, u64, [u8; 2], Ros2Msg)>,
    chunk_crcs: Vec<u32>,
}

fn read_bag(name: &str) -> Bag {
    let bytes = fixture(name);
    let mut bag = Bag::default();
    for rec in mcap::read::LinearReader::new(&bytes).unwrap() {
        match rec.unwrap() {
            mcap::records::Record::Header(h) => bag.profile = h.profile,
            mcap::records::Record::Chunk { header, .. } => bag.chunk_crcs.push(header.uncompressed_crc),
            _ => {}
        }
    }
    let mut types: BTreeMap<u16, Ros2Type> = BTreeMap::new();
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.unwrap();
        assert_eq!(m.channel.message_encoding, ros2::MESSAGE_ENCODING);
        let schema = m.channel.schema.as_ref().expect("a schema");
        let ty = types
            .entry(m.channel.id)
            .or_insert_with(|| Ros2Type::from_schema(schema).unwrap_or_else(|e| panic!("{name}: {e}")));
        bag.schemas
            .entry(m.channel.topic.clone())
            .or_insert_with(|| (schema.name.clone(), String::from_utf8(schema.data.to_vec()).unwrap()));
        let decoded = ty.decode(&m.data).unwrap_or_else(|e| panic!("{name} {}: {e}", m.channel.topic));
        let head = [m.data.first().copied().unwrap_or(9), m.data.get(1).copied().unwrap_or(9)];
        bag.messages.push((m.channel.topic.clone(), m.log_time, head, decoded));
    }
    bag
}

/// Checks every message of a synthetic bag; `pose_topic` is `/tool/pose` or `/tf`.
fn check_synthetic(bag: &Bag, big_endian: bool, pose_topic: &str) {
    assert_eq!(bag.profile, ros2::PROFILE);
    let mut counts: BTreeMap<&str, u64> = BTreeMap::new();
    let mut transforms = 0;
    for (topic, log_time, head, msg) in &bag.messages {
        assert_eq!(*head, if big_endian { [0, 0] } else { [0, 1] }, "{topic}");
        let dt = log_time - T0_NS;
        assert_eq!(dt % DT_NS, 0);
        let k = dt / DT_NS;
        assert!(k < N);
        let stamp = *log_time as i64;
        *counts.entry(topic.as_str()).or_default() += 1;
        match msg {
            Ros2Msg::Wrench(w) => {
                assert_eq!(topic, "/ft_sensor/wrench");
                let (force, torque) = wrench_values(k);
                assert_eq!((w.stamp_ns, w.frame_id.as_str()), (stamp, "ft_sensor"));
                assert_eq!((w.force, w.torque), (force, torque), "k = {k}");
            }
            Ros2Msg::Pose(p) => {
                assert_eq!(topic, pose_topic);
                let (position, orientation) = pose_values(k);
                assert_eq!((p.stamp_ns, p.frame_id.as_str()), (stamp, "world"));
                assert_eq!((p.position, p.orientation), (position, orientation), "k = {k}");
            }
            Ros2Msg::Tf(t) => {
                assert_eq!(topic, pose_topic);
                let (translation, rotation) = pose_values(k);
                let mut want = vec![TransformStamped {
                    stamp_ns: stamp,
                    parent: "world".into(),
                    child: "ft_sensor".into(),
                    translation,
                    rotation,
                }];
                if k.is_multiple_of(5) {
                    want.push(TransformStamped {
                        stamp_ns: stamp,
                        parent: "ft_sensor".into(),
                        child: "roller".into(),
                        translation: [0.0, 0.0, -0.1],
                        rotation: [0.0, 0.0, 0.0, 1.0],
                    });
                }
                assert_eq!(t, &want, "k = {k}");
                transforms += t.len();
            }
        }
    }
    assert_eq!(counts.get("/ft_sensor/wrench"), Some(&N));
    assert_eq!(counts.get(pose_topic), Some(&N));
    assert_eq!(counts.len(), 2);
    if pose_topic == "/tf" {
        assert_eq!(transforms, 300);
    }
}

#[test]
fn little_endian_bag_with_rosbag2_style_schemas() {
    let bag = read_bag("synthetic_le.mcap");
    check_synthetic(&bag, false, "/tool/pose");
    let (name, text) = &bag.schemas["/tool/pose"];
    assert_eq!(name, "geometry_msgs/msg/PoseStamped");
    // The text is what it claims: comments, blank lines, defaults, unqualified names.
    assert!(text.contains("# A Pose with reference coordinate frame and timestamp\n\n"));
    assert!(text.contains("float64 w 1\n") && text.contains("\nPoint position\n"));
    assert!(bag.schemas["/ft_sensor/wrench"].1.contains("Vector3  force"));
    assert!(bag.chunk_crcs.iter().all(|&c| c == 0) && !bag.chunk_crcs.is_empty());
}

#[test]
fn big_endian_bag() {
    let bag = read_bag("synthetic_be.mcap");
    check_synthetic(&bag, true, "/tool/pose");
    assert!(bag.chunk_crcs.iter().all(|&c| c == 0) && !bag.chunk_crcs.is_empty());
}

#[test]
fn minimal_schema_text_from_another_writer() {
    let bag = read_bag("synthetic_minimal.mcap");
    check_synthetic(&bag, false, "/tool/pose");
    let (_, text) = &bag.schemas["/ft_sensor/wrench"];
    assert!(!text.contains('#') && !text.contains("MSG: builtin_interfaces/Time"));
    assert!(text.contains("MSG: std_msgs/msg/Header"));
    // This writer computes chunk CRCs; the mcap crate checks them.
    assert!(bag.chunk_crcs.iter().all(|&c| c != 0) && !bag.chunk_crcs.is_empty());
}

#[test]
fn tf_bag() {
    let bag = read_bag("synthetic_tf.mcap");
    check_synthetic(&bag, false, "/tf");
    assert_eq!(bag.schemas["/tf"].0, "tf2_msgs/msg/TFMessage");
    assert!(bag.chunk_crcs.iter().all(|&c| c == 0) && !bag.chunk_crcs.is_empty());
}

#[test]
fn the_real_stool_bag_decodes() {
    let bag = read_bag("stool.mcap");
    assert_eq!(bag.profile, "ros2");
    let (mut wrenches, mut poses) = (0, 0);
    let mut last: BTreeMap<MsgKind, i64> = BTreeMap::new();
    for (topic, log_time, head, msg) in &bag.messages {
        assert_eq!(*head, [0, 1]);
        let (kind, stamp) = match msg {
            Ros2Msg::Wrench(w) => {
                assert_eq!((topic.as_str(), w.frame_id.as_str()), ("/ft_sensor/wrench", "ft_sensor"));
                assert!(w.force.iter().chain(&w.torque).all(|v| v.is_finite() && v.abs() < 1e3));
                wrenches += 1;
                (MsgKind::Wrench, w.stamp_ns)
            }
            Ros2Msg::Pose(p) => {
                assert_eq!((topic.as_str(), p.frame_id.as_str()), ("/tool/pose", "world"));
                assert_eq!(p.orientation, [0.0, 0.0, 0.0, 1.0]);
                assert!(p.position.iter().all(|v| v.is_finite() && v.abs() < 2.0));
                poses += 1;
                (MsgKind::Pose, p.stamp_ns)
            }
            Ros2Msg::Tf(_) => panic!("no TF in this bag"),
        };
        // Header stamp = log time, increasing per topic.
        assert_eq!(stamp, *log_time as i64);
        if let Some(prev) = last.insert(kind, stamp) {
            assert!(stamp > prev);
        }
    }
    assert_eq!((wrenches, poses), (2571, 2571));
}
