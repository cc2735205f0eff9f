//! ROS 2 messages in MCAP: `ros2msg` schema definitions and CDR-encoded messages.
//! (Interface stub: the decoder lands with the ros2 branch.)

#![allow(missing_docs, dead_code)]

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    WrenchStamped,
    PoseStamped,
    TfMessage,
}

impl Kind {
    pub fn of(name: &str) -> Option<Kind> {
        let n = name.replace("/msg/", "/");
        match n.as_str() {
            "geometry_msgs/WrenchStamped" => Some(Kind::WrenchStamped),
            "geometry_msgs/PoseStamped" => Some(Kind::PoseStamped),
            "tf2_msgs/TFMessage" => Some(Kind::TfMessage),
            _ => None,
        }
    }
}

pub struct Wrench3 {
    pub stamp_ns: i64,
    pub force: [f64; 3],
    pub torque: [f64; 3],
}
pub struct Pose3 {
    pub stamp_ns: i64,
    pub position: [f64; 3],
    pub orientation: [f64; 4],
}
pub struct Transform3 {
    pub stamp_ns: i64,
    pub parent: String,
    pub child: String,
    pub translation: [f64; 3],
    pub rotation: [f64; 4],
}

pub struct Decoder;

impl Decoder {
    pub fn new(_name: &str, _text: &str) -> Result<Decoder, String> {
        Err("ROS 2 decoding is not built yet".into())
    }
    pub fn wrench(&self, _d: &[u8]) -> Result<Wrench3, String> {
        Err("stub".into())
    }
    pub fn pose(&self, _d: &[u8]) -> Result<Pose3, String> {
        Err("stub".into())
    }
    pub fn tf(&self, _d: &[u8]) -> Result<Vec<Transform3>, String> {
        Err("stub".into())
    }
}
