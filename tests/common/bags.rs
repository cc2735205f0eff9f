//! ROS 2 bags made from the independent simulator's fixture (`tests/fixtures/ros2/stool.mcap`),
//! shared by both suites: the sensor mounted at an angle, the other sign convention, another
//! world plane, a bias. The default suite checks their maps (`ros2_map.rs`), the conformance
//! suite validates them against the shipped JSON Schema.

use crate::harness::fixture;
use haptimap::log::ros2::bag::BagWriter;
use haptimap::log::ros2::Ros2Type;
use haptimap::math::na::{UnitQuaternion, Vector3};
use std::path::Path;

/// The fixture's messages: (stamp, force, torque) and (stamp, position, orientation).
pub struct Recording {
    pub wrenches: Vec<(i64, [f64; 3], [f64; 3])>,
    pub poses: Vec<(i64, [f64; 3], [f64; 4])>,
}

pub fn fixture_messages() -> Recording {
    let bytes = std::fs::read(fixture("ros2/stool.mcap")).unwrap();
    let mut rec = Recording { wrenches: Vec::new(), poses: Vec::new() };
    let mut types = std::collections::BTreeMap::new();
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.unwrap();
        let schema = m.channel.schema.as_ref().unwrap();
        let t = types.entry(m.channel.id).or_insert_with(|| {
            Ros2Type::new(&schema.name, std::str::from_utf8(&schema.data).unwrap()).unwrap()
        });
        match m.channel.topic.as_str() {
            "/ft_sensor/wrench" => {
                let w = t.decode_wrench(&m.data).unwrap();
                rec.wrenches.push((w.stamp_ns, w.force, w.torque));
            }
            "/tool/pose" => {
                let p = t.decode_pose(&m.data).unwrap();
                rec.poses.push((p.stamp_ns, p.position, p.orientation));
            }
            other => panic!("unexpected topic {other}"),
        }
    }
    rec
}

/// Writes `rec` as a bag, the wrench and pose passed through `f`.
pub fn write_bag(
    path: &Path,
    rec: &Recording,
    wrench: impl Fn([f64; 3], [f64; 3]) -> ([f64; 3], [f64; 3]),
    pose: impl Fn([f64; 3], [f64; 4]) -> ([f64; 3], [f64; 4]),
) {
    let file = std::io::BufWriter::new(std::fs::File::create(path).unwrap());
    let mut b = BagWriter::new(file, "/ft_sensor/wrench", "/tool/pose", true).unwrap();
    for (w, p) in rec.wrenches.iter().zip(&rec.poses) {
        let (pos, q) = pose(p.1, p.2);
        b.pose(p.0, "world", pos, q).unwrap();
        let (f, t) = wrench(w.1, w.2);
        b.wrench(w.0, "ft_sensor", f, t).unwrap();
    }
    b.finish().unwrap();
}

/// `rec` as recorded.
pub fn write_plain(path: &Path, rec: &Recording) {
    write_bag(path, rec, |f, t| (f, t), |p, q| (p, q));
}

/// The sensor mounted at an angle (rotated 90° about z, then 30° about x): the wrench in the
/// sensor frame, the pose carrying the rotation. Returns the roller offset (0, 0, −0.10) of the
/// unrotated sensor, in the rotated sensor's frame.
pub fn write_rotated(path: &Path, rec: &Recording) -> [f64; 3] {
    let r = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), std::f64::consts::FRAC_PI_2)
        * UnitQuaternion::from_axis_angle(&Vector3::x_axis(), 30f64.to_radians());
    let inv = r.inverse();
    let to_sensor = |v: [f64; 3]| {
        let s = inv * Vector3::new(v[0], v[1], v[2]);
        [s.x, s.y, s.z]
    };
    let q = r.quaternion().coords;
    write_bag(path, rec, |f, t| (to_sensor(f), to_sensor(t)), |p, _| (p, [q.x, q.y, q.z, q.w]));
    to_sensor([0.0, 0.0, -0.10])
}

/// The other sign convention: the wrench the tool exerts on the environment.
pub fn write_tool_on_env(path: &Path, rec: &Recording) {
    let neg = |v: [f64; 3]| [-v[0], -v[1], -v[2]];
    write_bag(path, rec, |f, t| (neg(f), neg(t)), |p, q| (p, q));
}

/// The motion in the world x–y plane: world (x, y, z) = (x, z, −y) of the x–z run.
pub fn write_xy(path: &Path, rec: &Recording) {
    let swap = |v: [f64; 3]| [v[0], v[2], -v[1]];
    write_bag(path, rec, |f, t| (swap(f), swap(t)), |p, q| (swap(p), q));
}

/// A bias of (0.8, 0, −0.6) N and 0.05 N·m about y, and 0.5 s of the resting sensor (bias and
/// noise only) before the run, for the tare.
pub fn write_biased(path: &Path, rec: &Recording) {
    let mut biased = Recording { wrenches: Vec::new(), poses: Vec::new() };
    let (t0, p0) = (rec.poses[0].0, rec.poses[0]);
    for k in 0..125i64 {
        let noise = if k % 2 == 0 { 0.05 } else { -0.05 };
        biased.wrenches.push((t0 + k * 4_000_000, [noise, 0.0, -noise], [0.0, noise * 0.01, 0.0]));
        biased.poses.push((t0 + k * 4_000_000, p0.1, p0.2));
    }
    let shift = 125 * 4_000_000;
    biased.wrenches.extend(rec.wrenches.iter().map(|w| (w.0 + shift, w.1, w.2)));
    biased.poses.extend(rec.poses.iter().map(|p| (p.0 + shift, p.1, p.2)));
    write_bag(
        path,
        &biased,
        |f, t| ([f[0] + 0.8, f[1], f[2] - 0.6], [t[0], t[1] + 0.05, t[2]]),
        |p, q| (p, q),
    );
}

/// The sensor held still in the air `still` s, `height` m above the run's first pose, then
/// brought straight down onto it at a constant speed in `descent` s, before the run: the
/// recording's 250 Hz, a bias of (0.8, 0, −0.6) N with ±0.05 N of noise, and the inertia of
/// the `mass` below the sensor where its speed changes (a spike at the start and at the touch).
pub fn write_lifted(path: &Path, rec: &Recording, still: f64, descent: f64, height: f64, mass: f64) {
    let dt = 4_000_000i64;
    let (n_still, n_descent) = ((still * 250.0).round() as i64, (descent * 250.0).round() as i64);
    let n = n_still + n_descent;
    let (t0, p0) = (rec.poses[0].0 - n * dt, rec.poses[0]);
    let z = |k: i64| match k {
        k if k <= n_still => height,
        k if k < n => height * (n - k) as f64 / n_descent as f64,
        _ => 0.0,
    };
    let mut lifted = Recording { wrenches: Vec::new(), poses: Vec::new() };
    for k in 0..n {
        let noise = if k % 2 == 0 { 0.05 } else { -0.05 };
        // The sensor's acceleration by the second difference of its height; the tool's inertia
        // −m·a on the sensor (the environment's wrench on the tool, as recorded).
        let a = (z(k + 1) - 2.0 * z(k) + z((k - 1).max(0))) / (dt as f64 * 1e-9).powi(2);
        lifted.wrenches.push((t0 + k * dt, [noise, 0.0, -noise - mass * a], [0.0, noise * 0.01, 0.0]));
        lifted.poses.push((t0 + k * dt, [p0.1[0], p0.1[1], p0.1[2] + z(k)], p0.2));
    }
    lifted.wrenches.extend(rec.wrenches.iter().copied());
    lifted.poses.extend(rec.poses.iter().copied());
    write_bag(
        path,
        &lifted,
        |f, t| ([f[0] + 0.8, f[1], f[2] - 0.6], [t[0], t[1] + 0.05, t[2]]),
        |p, q| (p, q),
    );
}
