//! The typed decoders against hand-written CDR in both byte orders: wrench, pose and TF;
//! extra and reordered fields found by name, missing or mistyped ones refused, every truncation
//! an error.

use super::*;
use crate::log::ros2::cdr::tests::W;

const SEP: &str = "================================================================================";

fn wrench_text() -> String {
    format!(
        "std_msgs/Header header\ngeometry_msgs/Wrench wrench\n{SEP}\nMSG: std_msgs/Header\n\
             builtin_interfaces/Time stamp\nstring frame_id\n{SEP}\nMSG: geometry_msgs/Wrench\n\
             geometry_msgs/Vector3 force\ngeometry_msgs/Vector3 torque\n{SEP}\n\
             MSG: geometry_msgs/Vector3\nfloat64 x\nfloat64 y\nfloat64 z\n"
    )
}

fn pose_text() -> String {
    format!(
        "std_msgs/Header header\nPose pose\n{SEP}\nMSG: std_msgs/Header\n\
             builtin_interfaces/Time stamp\nstring frame_id\n{SEP}\nMSG: geometry_msgs/Pose\n\
             Point position\nQuaternion orientation\n{SEP}\nMSG: geometry_msgs/Point\n\
             float64 x\nfloat64 y\nfloat64 z\n{SEP}\nMSG: geometry_msgs/Quaternion\n\
             float64 x 0\nfloat64 y 0\nfloat64 z 0\nfloat64 w 1\n"
    )
}

fn tf_text() -> String {
    format!(
        "geometry_msgs/TransformStamped[] transforms\n{SEP}\nMSG: geometry_msgs/TransformStamped\n\
             std_msgs/Header header\nstring child_frame_id\nTransform transform\n{SEP}\n\
             MSG: std_msgs/Header\nbuiltin_interfaces/Time stamp\nstring frame_id\n{SEP}\n\
             MSG: geometry_msgs/Transform\nVector3 translation\nQuaternion rotation\n{SEP}\n\
             MSG: geometry_msgs/Vector3\nfloat64 x\nfloat64 y\nfloat64 z\n{SEP}\n\
             MSG: geometry_msgs/Quaternion\nfloat64 x\nfloat64 y\nfloat64 z\nfloat64 w\n"
    )
}

fn header(w: &mut W, sec: i32, nsec: u32, frame: &str) {
    w.i32(sec).u32(nsec).str(frame);
}

pub(crate) fn wrench_bytes(big: bool) -> Vec<u8> {
    let mut w = W::new(big);
    header(&mut w, 1_700_000_000, 123_456_789, "ft_sensor");
    for v in [1.5, -2.25, 10.0, 0.125, -0.5, 3.0] {
        w.f64(v);
    }
    w.buf
}

#[test]
fn wrench_both_byte_orders() {
    let d = WrenchDecoder::new("geometry_msgs/msg/WrenchStamped", &wrench_text()).unwrap();
    for big in [false, true] {
        let bytes = wrench_bytes(big);
        // 4 header + 8 stamp + 4 length + 10 "ft_sensor\0" + 2 padding + 48.
        assert_eq!(bytes.len(), 76);
        let m = d.decode(&bytes).unwrap();
        assert_eq!(
            m,
            WrenchStamped {
                stamp_ns: 1_700_000_000_123_456_789,
                frame_id: "ft_sensor".into(),
                force: [1.5, -2.25, 10.0],
                torque: [0.125, -0.5, 3.0],
            }
        );
    }
}

#[test]
fn pose_both_byte_orders_and_negative_stamp() {
    let d = PoseDecoder::new("geometry_msgs/PoseStamped", &pose_text()).unwrap();
    for big in [false, true] {
        let mut w = W::new(big);
        header(&mut w, -2, 300_000_000, "world");
        for v in [0.1, 0.2, 0.3, 0.0, 0.0, 0.6, 0.8] {
            w.f64(v);
        }
        let m = d.decode(&w.buf).unwrap();
        assert_eq!(m.stamp_ns, -1_700_000_000);
        assert_eq!(m.frame_id, "world");
        assert_eq!(m.position, [0.1, 0.2, 0.3]);
        assert_eq!(m.orientation, [0.0, 0.0, 0.6, 0.8]);
    }
}

#[test]
fn tf_both_byte_orders() {
    let d = TfDecoder::new("tf2_msgs/msg/TFMessage", &tf_text()).unwrap();
    for big in [false, true] {
        let mut w = W::new(big);
        w.u32(2);
        header(&mut w, 5, 6, "world");
        w.str("ft_sensor");
        for v in [1.0, 2.0, 3.0, 0.0, 0.0, 0.0, 1.0] {
            w.f64(v);
        }
        header(&mut w, 7, 8, "ft_sensor");
        w.str("roller");
        for v in [0.0, 0.0, -0.1, 0.5, 0.5, 0.5, 0.5] {
            w.f64(v);
        }
        let t = d.decode(&w.buf).unwrap();
        assert_eq!(t.len(), 2);
        assert_eq!(t[0].stamp_ns, 5_000_000_006);
        assert_eq!((t[0].parent.as_str(), t[0].child.as_str()), ("world", "ft_sensor"));
        assert_eq!(t[0].translation, [1.0, 2.0, 3.0]);
        assert_eq!(t[0].rotation, [0.0, 0.0, 0.0, 1.0]);
        assert_eq!(t[1].stamp_ns, 7_000_000_008);
        assert_eq!((t[1].parent.as_str(), t[1].child.as_str()), ("ft_sensor", "roller"));
        assert_eq!(t[1].translation, [0.0, 0.0, -0.1]);
        assert_eq!(t[1].rotation, [0.5, 0.5, 0.5, 0.5]);
        // An empty TF message.
        let mut w = W::new(big);
        w.u32(0);
        assert!(d.decode(&w.buf).unwrap().is_empty());
    }
}

#[test]
fn extra_and_reordered_fields_are_found_by_name() {
    let text = format!(
        "uint32 seq\nWrench wrench\nstd_msgs/Header header\nstring note\n{SEP}\n\
             MSG: geometry_msgs/Wrench\nVector3 torque\nfloat32 quality\nVector3 force\n{SEP}\n\
             MSG: geometry_msgs/Vector3\nfloat64 z\nfloat64 x\nfloat64 y\n{SEP}\n\
             MSG: std_msgs/Header\nbuiltin_interfaces/Time stamp\nstring frame_id\nuint8[] extra\n"
    );
    let d = WrenchDecoder::new("geometry_msgs/msg/WrenchStamped", &text).unwrap();
    let mut w = W::new(false);
    w.u32(99);
    w.f64(30.0).f64(10.0).f64(20.0); // torque z, x, y
    w.f32(0.5);
    w.f64(3.0).f64(1.0).f64(2.0); // force z, x, y
    w.i32(1).u32(2).str("s");
    w.u32(3).u8(1).u8(2).u8(3);
    w.str("a note");
    let m = d.decode(&w.buf).unwrap();
    assert_eq!(m.force, [1.0, 2.0, 3.0]);
    assert_eq!(m.torque, [10.0, 20.0, 30.0]);
    assert_eq!((m.stamp_ns, m.frame_id.as_str()), (1_000_000_002, "s"));
}

#[test]
fn missing_or_mistyped_fields_are_refused() {
    let text = wrench_text().replace("geometry_msgs/Vector3 torque\n", "");
    let e = WrenchDecoder::new("geometry_msgs/WrenchStamped", &text).unwrap_err().to_string();
    assert!(e.contains("no numeric field `wrench.torque.x`"), "{e}");
    let text = wrench_text().replace("string frame_id", "uint32 frame_id");
    let e = WrenchDecoder::new("geometry_msgs/WrenchStamped", &text).unwrap_err().to_string();
    assert!(e.contains("`header.frame_id`") && e.contains("is a uint32, not a string"), "{e}");
    let text = tf_text().replace("TransformStamped[] transforms", "TransformStamped transforms");
    let e = TfDecoder::new("tf2_msgs/TFMessage", &text).unwrap_err().to_string();
    assert!(e.contains("must be a sequence"), "{e}");
    let text = wrench_text().replace("std_msgs/Header header", "std_msgs/Header[1] header");
    let e = WrenchDecoder::new("geometry_msgs/WrenchStamped", &text).unwrap_err().to_string();
    assert!(e.contains("inside a sequence or array"), "{e}");
}

#[test]
fn ros2_type_dispatches_by_name() {
    let t = Ros2Type::new("geometry_msgs/WrenchStamped", &wrench_text()).unwrap();
    assert_eq!(t.kind(), MsgKind::Wrench);
    let bytes = wrench_bytes(false);
    assert!(matches!(t.decode(&bytes).unwrap(), Ros2Msg::Wrench(w) if w.force[0] == 1.5));
    assert_eq!(t.decode_wrench(&bytes).unwrap().torque[2], 3.0);
    let e = t.decode_pose(&bytes).unwrap_err().to_string();
    assert!(e.contains("does not hold geometry_msgs/msg/PoseStamped"), "{e}");
    assert!(t.decode_tf(&bytes).is_err());
    let e = Ros2Type::new("sensor_msgs/msg/Imu", "float64 x\n").unwrap_err().to_string();
    assert!(e.contains("not a type haptimap reads"), "{e}");
    assert_eq!(MsgKind::of("tf2_msgs/msg/TFMessage"), Some(MsgKind::Tf));
    assert_eq!(MsgKind::of("geometry_msgs/PoseStamped"), Some(MsgKind::Pose));
    let schema = mcap::Schema {
        id: 1,
        name: "geometry_msgs/msg/WrenchStamped".into(),
        encoding: "ros2idl".into(),
        data: std::borrow::Cow::Borrowed(b"module x {};"),
    };
    let e = Ros2Type::from_schema(&schema).unwrap_err().to_string();
    assert!(e.contains("schema encoding `ros2idl` is not supported"), "{e}");
}

#[test]
fn every_truncation_is_an_error() {
    let d = Ros2Type::new("geometry_msgs/msg/WrenchStamped", &wrench_text()).unwrap();
    let p = Ros2Type::new("geometry_msgs/msg/PoseStamped", &pose_text()).unwrap();
    let tf = Ros2Type::new("tf2_msgs/msg/TFMessage", &tf_text()).unwrap();
    for big in [false, true] {
        let mut pose = W::new(big);
        header(&mut pose, 1, 2, "world");
        for v in [0.1, 0.2, 0.3, 0.0, 0.0, 0.0, 1.0] {
            pose.f64(v);
        }
        let mut tfm = W::new(big);
        tfm.u32(2);
        for child in ["a", "bcd"] {
            header(&mut tfm, 1, 2, "world");
            tfm.str(child);
            for v in [0.1, 0.2, 0.3, 0.0, 0.0, 0.0, 1.0] {
                tfm.f64(v);
            }
        }
        for (dec, bytes) in [(&d, wrench_bytes(big)), (&p, pose.buf), (&tf, tfm.buf)] {
            for n in 0..bytes.len() {
                let e = dec.decode(&bytes[..n]).unwrap_err();
                assert!(matches!(e, Error::Cdr { .. }), "{:?} {n}: {e}", dec.kind());
            }
            assert!(dec.decode(&bytes).is_ok());
        }
    }
}
