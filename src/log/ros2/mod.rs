//! ROS 2 messages in MCAP: `ros2msg` schema definitions and CDR-encoded messages.
//!
//! A ROS 2 bag in MCAP storage (profile `ros2`) gives each channel a schema of encoding
//! [`SCHEMA_ENCODING`] (`ros2msg` text: the message definition and its dependencies) and
//! messages of encoding [`MESSAGE_ENCODING`] (`cdr`). This module owns their decoding, with no
//! knowledge of files or of the sample stream:
//! - [`msg`] parses the schema text into [`Definitions`];
//! - [`cdr`] compiles a definition into a flat [`Plan`] once per channel and decodes each message
//!   by walking it, handing the wanted leaves to a [`Sink`] (numbers as `f64`, strings as
//!   borrowed bytes), bounds-checked, without allocating;
//! - [`types`] builds on them the three messages haptimap reads, found by field name in
//!   whatever definition the bag carries: [`WrenchStamped`], [`PoseStamped`] and the
//!   [`TransformStamped`]s of a TFMessage, and [`Ros2Type`], the decoder of one channel.
//!
//! ```
//! use haptimap::log::ros2::{Ros2Msg, Ros2Type};
//!
//! let text = "std_msgs/Header header\nWrench wrench\n\
//!             ===\nMSG: std_msgs/Header\nbuiltin_interfaces/Time stamp\nstring frame_id\n\
//!             ===\nMSG: geometry_msgs/Wrench\nVector3 force\nVector3 torque\n\
//!             ===\nMSG: geometry_msgs/Vector3\nfloat64 x\nfloat64 y\nfloat64 z\n";
//! let channel = Ros2Type::new("geometry_msgs/msg/WrenchStamped", text).unwrap();
//! // Little-endian CDR: stamp 3 s + 5 ns, frame "s", force (0, 0, 10) N, torque 0.
//! let mut msg = vec![0, 1, 0, 0, 3, 0, 0, 0, 5, 0, 0, 0, 2, 0, 0, 0, b's', 0, 0, 0];
//! for v in [0.0f64, 0.0, 10.0, 0.0, 0.0, 0.0] {
//!     msg.extend_from_slice(&v.to_le_bytes());
//! }
//! let w = channel.decode_wrench(&msg).unwrap();
//! assert_eq!((w.stamp_ns, w.frame_id.as_str(), w.force), (3_000_000_005, "s", [0.0, 0.0, 10.0]));
//! assert!(matches!(channel.decode(&msg[..30]), Err(haptimap::Error::Cdr { .. })));
//! ```

pub mod bag;
pub mod cdr;
pub mod msg;
pub mod types;

pub use cdr::{Plan, Sink};
pub use msg::{normalize_type_name, Definitions};
pub use types::{
    MsgKind, PoseDecoder, PoseStamped, Ros2Msg, Ros2Type, TfDecoder, TransformRef, TransformStamped,
    WrenchDecoder, WrenchStamped,
};

/// The MCAP schema encoding of ROS 2 message definitions.
pub const SCHEMA_ENCODING: &str = "ros2msg";
/// The MCAP message encoding of ROS 2 messages.
pub const MESSAGE_ENCODING: &str = "cdr";
/// The MCAP profile of ROS 2 bags.
pub const PROFILE: &str = "ros2";

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    const TEXTS: [(&str, &str); 4] = [
        (
            "geometry_msgs/msg/WrenchStamped",
            "std_msgs/Header header\nWrench wrench\n===\nMSG: std_msgs/Header\n\
             builtin_interfaces/Time stamp\nstring frame_id\n===\nMSG: geometry_msgs/Wrench\n\
             Vector3 force\nVector3 torque\n===\nMSG: geometry_msgs/Vector3\nfloat64 x\nfloat64 y\nfloat64 z\n",
        ),
        (
            "geometry_msgs/msg/PoseStamped",
            "std_msgs/Header header\nPose pose\n===\nMSG: std_msgs/Header\n\
             builtin_interfaces/Time stamp\nstring frame_id\n===\nMSG: geometry_msgs/Pose\n\
             Point position\nQuaternion orientation\n===\nMSG: geometry_msgs/Point\n\
             float64 x\nfloat64 y\nfloat64 z\n===\nMSG: geometry_msgs/Quaternion\n\
             float64 x\nfloat64 y\nfloat64 z\nfloat64 w\n",
        ),
        (
            "tf2_msgs/msg/TFMessage",
            "geometry_msgs/TransformStamped[] transforms\n===\nMSG: geometry_msgs/TransformStamped\n\
             std_msgs/Header header\nstring child_frame_id\nTransform transform\n===\n\
             MSG: std_msgs/Header\nbuiltin_interfaces/Time stamp\nstring frame_id\n===\n\
             MSG: geometry_msgs/Transform\nVector3 translation\nQuaternion rotation\n===\n\
             MSG: geometry_msgs/Vector3\nfloat64 x\nfloat64 y\nfloat64 z\n===\n\
             MSG: geometry_msgs/Quaternion\nfloat64 x\nfloat64 y\nfloat64 z\nfloat64 w\n",
        ),
        // Everything the decoder can skip, for the fuzzing below.
        (
            "geometry_msgs/msg/WrenchStamped",
            "std_msgs/Header header\nWrench wrench\nstring[] names\nuint8[<=9] bytes\nint16[3] trio\n\
             Item[] items\nItem[2] pair\nbool done\n===\nMSG: geometry_msgs/Item\nstring s\nfloat64[] v\n\
             Empty e\nint64 k\n===\nMSG: geometry_msgs/Empty\n===\nMSG: std_msgs/Header\n\
             builtin_interfaces/Time stamp\nstring frame_id\n===\nMSG: geometry_msgs/Wrench\n\
             Vector3 force\nVector3 torque\n===\nMSG: geometry_msgs/Vector3\nfloat64 x\nfloat64 y\nfloat64 z\n",
        ),
    ];

    fn decoders() -> Vec<Ros2Type> {
        TEXTS.iter().map(|(n, t)| Ros2Type::new(n, t).unwrap()).collect()
    }

    /// A valid little- or big-endian TF message of `n` transforms, to mutate.
    fn tf_message(big: bool, n: u32) -> Vec<u8> {
        let mut w = cdr::tests::W::new(big);
        w.u32(n);
        for k in 0..n {
            w.i32(k as i32).u32(7).str("world").str("ft_sensor");
            for v in 0..7 {
                w.f64(f64::from(v));
            }
        }
        w.buf
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(2000))]

        /// Random bytes, with a valid header half of the time: an error or a value, never a
        /// panic.
        #[test]
        fn random_bytes_never_panic(
            header in prop_oneof![Just(vec![0u8, 1, 0, 0]), Just(vec![0u8, 0, 0, 0]),
                                  proptest::collection::vec(any::<u8>(), 0..5)],
            body in proptest::collection::vec(any::<u8>(), 0..300),
        ) {
            let mut msg = header;
            msg.extend_from_slice(&body);
            for d in decoders() {
                let _ = d.decode(&msg);
            }
        }

        /// A valid message with bytes overwritten and truncated: an error or a value, never a
        /// panic.
        #[test]
        fn mutated_messages_never_panic(
            big in any::<bool>(),
            n in 0u32..4,
            edits in proptest::collection::vec((any::<usize>(), any::<u8>()), 1..6),
            cut in any::<usize>(),
        ) {
            let mut msg = tf_message(big, n);
            let len = msg.len();
            for (at, b) in edits {
                if let Some(x) = msg.get_mut(at % len) {
                    *x = b;
                }
            }
            msg.truncate(cut % (len + 1));
            for d in decoders() {
                let _ = d.decode(&msg);
            }
        }
    }

    /// A transform as bits, to compare (NaN included).
    type Bits = (i64, Vec<u8>, Vec<u8>, [u64; 3], [u64; 4]);

    fn bits(t: TransformRef<'_>) -> Bits {
        (
            t.stamp_ns,
            t.parent.to_vec(),
            t.child.to_vec(),
            t.translation.map(f64::to_bits),
            t.rotation.map(f64::to_bits),
        )
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(4000))]

        /// The standard TFMessage read directly gives what walking its plan gives, damaged or
        /// not: the same transforms to the bit, in order, then the same error.
        #[test]
        fn standard_tf_messages_read_as_the_plan_reads_them(
            big in any::<bool>(),
            n in 0u32..4,
            edits in proptest::collection::vec((any::<usize>(), any::<u8>()), 0..4),
            cut in any::<usize>(),
        ) {
            let mut msg = tf_message(big, n);
            let len = msg.len();
            for (at, b) in edits {
                if let Some(x) = msg.get_mut(at % len) {
                    *x = b;
                }
            }
            if cut % 3 == 0 {
                msg.truncate(cut % (len + 1));
            }
            let Ros2Type::Tf(d) = &decoders()[2] else { unreachable!() };
            prop_assert!(d.is_standard());
            let (mut direct, mut walked) = (Vec::new(), Vec::new());
            let a = d.for_each(&msg, |t| direct.push(bits(t))).map_err(|e| e.to_string());
            let b = d.for_each_walked(&msg, |t| walked.push(bits(t))).map_err(|e| e.to_string());
            prop_assert_eq!(direct, walked);
            prop_assert_eq!(a, b);
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(1000))]

        /// Random schema text built from the pieces of real ones: a definition or an error,
        /// never a panic; what parses compiles (or is refused) and decodes without panicking.
        #[test]
        fn random_schema_text_never_panics(
            lines in proptest::collection::vec(
                prop_oneof![
                    Just("===".to_string()),
                    Just("MSG: pkg/B".to_string()),
                    Just("MSG: std_msgs/Header".to_string()),
                    Just("IDL: pkg/msg/C".to_string()),
                    Just("Header header".to_string()),
                    Just("B b".to_string()),
                    Just("B[] bs".to_string()),
                    "[a-z0-9_/<=\\[\\] #\"=]{0,24}",
                    "(bool|uint8|float64|string|wstring|string<=3|B|pkg/msg/B)(\\[\\]|\\[2\\]|\\[<=2\\])? [a-z]{1,3}( 0| \"a b\"|=1)?",
                ],
                0..16,
            ),
            body in proptest::collection::vec(any::<u8>(), 0..64),
        ) {
            let text = lines.join("\n");
            if let Ok(defs) = Definitions::parse("pkg/A", &text) {
                if let Ok(plan) = Plan::compile(&defs, &[], &[]) {
                    struct Nothing;
                    impl Sink<'_> for Nothing {
                        fn num(&mut self, _: usize, _: f64) {}
                        fn str(&mut self, _: usize, _: &[u8]) {}
                    }
                    let mut msg = vec![0, 1, 0, 0];
                    msg.extend_from_slice(&body);
                    let _ = plan.decode(&msg, &mut Nothing);
                }
            }
        }
    }

    #[test]
    fn a_valid_tf_message_decodes() {
        let d = &decoders()[2];
        for big in [false, true] {
            let t = d.decode_tf(&tf_message(big, 3)).unwrap();
            assert_eq!(t.len(), 3);
            assert_eq!(t[2].stamp_ns, 2_000_000_007);
            assert_eq!(t[2].rotation, [3.0, 4.0, 5.0, 6.0]);
        }
    }
}
