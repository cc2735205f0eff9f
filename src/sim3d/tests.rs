//! The 3D simulator against hand-computed wrenches.

use super::*;
use crate::math::Rotation3;
use crate::robot::Impedance;
use crate::scene::Material;
use crate::sim::NoisePreset;
use parry3d_f64::math::Isometry;
use parry3d_f64::shape::SharedShape;

fn slab(name: &str, shape: SharedShape, pose: Isometry<f64>, material: Material) -> Solid3d {
    Solid3d { name: name.into(), shape, pose, material, mesh: (Vec::new(), Vec::new()) }
}

/// The table: a 1 m × 1 m wood slab 0.1 m thick whose top is z = 0.
fn table() -> Solid3d {
    slab("table", SharedShape::cuboid(0.5, 0.5, 0.05), Isometry::translation(0.0, 0.0, -0.05), Material::WOOD)
}

fn ball() -> Tool {
    Tool { shape: ToolShape::Ball, ..Tool::default() }
}

fn sim(solids: Vec<Solid3d>, tool: &Tool, noise: NoisePreset, seed: u64, start: Point3) -> Simulator3d {
    let p = SimParams { sensor: noise.params(), ..SimParams::default() };
    Simulator3d::new(solids, tool, &p, 250.0, seed, start).unwrap()
}

/// A command that pushes with `force` \[N\] and holds the sensor at `setpoint` with `stiffness`
/// \[N/m\] per world axis, damping 100 N·s/m on every axis.
fn push(setpoint: Point3, stiffness: Vector3, force: Vector3) -> Command {
    Command {
        setpoint: Isometry3::translation(setpoint.x, setpoint.y, setpoint.z),
        wrench: Wrench6::new(force, Vector3::zeros()),
        impedance: Impedance { frame: Rotation3::identity(), stiffness, damping: Vector3::repeat(100.0) },
    }
}

/// Runs `cycles` control periods of `cmd` and returns the last observation.
fn settle(s: &mut Simulator3d, cmd: &Command, cycles: usize) -> Observation {
    for _ in 0..cycles {
        s.command(cmd).unwrap();
    }
    s.observe().unwrap().unwrap()
}

#[test]
fn a_ball_pressed_on_the_table_settles_at_f_over_k_and_reads_the_force() {
    let mut s = sim(vec![table()], &ball(), NoisePreset::None, 0, Point3::new(0.1, 0.05, 0.021));
    let cmd =
        push(s.pose().translation.vector.into(), Vector3::new(2000.0, 2000.0, 0.0), -Vector3::z() * 10.0);
    let o = settle(&mut s, &cmd, 500);
    let t = s.truth().unwrap();
    // δ = F/k = 10 / 1e5 = 0.1 mm; the ball centre at r − δ; the sensor 0.1 m above it.
    assert_eq!(t.contacts, 1);
    assert!((t.max_depth - 1e-4).abs() < 1e-9, "δ = {}", t.max_depth);
    assert!((t.tool_point.z - (0.02 - 1e-4)).abs() < 1e-9);
    assert!((o.pose.translation.vector - (t.tool_point.coords + Vector3::z() * 0.1)).norm() < 1e-12);
    // F = (0, 0, 10), and no torque: the force is vertical through the centre, under the sensor.
    assert!((o.wrench.force - Vector3::z() * 10.0).norm() < 1e-6, "{:?}", o.wrench.force);
    assert!(o.wrench.torque.norm() < 1e-9, "{:?}", o.wrench.torque);
    assert_eq!(s.contacts()[0].solid, 0);
    assert!((s.contacts()[0].point.z).abs() < 1e-12);
}

#[test]
fn a_ball_on_a_face_tilted_30_degrees_about_x_reads_its_normal_and_moment() {
    // A slab turned 30° about x: top normal n = R_x(30°)·z = (0, −sin 30°, cos 30°), top face
    // through the origin. The ball pushed along −n with 10 N settles with F = 10·n.
    let rot = Isometry::rotation(Vector3::x() * 30f64.to_radians());
    let face = slab(
        "face",
        SharedShape::cuboid(0.2, 0.2, 0.05),
        rot * Isometry::translation(0.0, 0.0, -0.05),
        Material::WOOD,
    );
    let n = Vector3::new(0.0, -0.5, 3f64.sqrt() / 2.0);
    let mut s = sim(vec![face], &ball(), NoisePreset::None, 0, Point3::origin() + n * 0.021);
    let cmd = push(s.pose().translation.vector.into(), Vector3::zeros(), -n * 10.0);
    let o = settle(&mut s, &cmd, 500);
    let f = o.wrench.force;
    assert!((f - n * 10.0).norm() < 1e-6, "{f:?}");
    assert!((f.y / f.z + 30f64.to_radians().tan()).abs() < 1e-6, "F_y/F_z = {}", f.y / f.z);
    // τ = r × F with r = (0, 0, −0.1) from the sensor to the ball centre (the line of action):
    // (−r_z·F_y, r_z·F_x, 0) = (−0.1·5, 0, 0) = (−0.5, 0, 0) N·m.
    assert!((o.wrench.torque - Vector3::new(-0.5, 0.0, 0.0)).norm() < 1e-6, "{:?}", o.wrench.torque);
    assert!((s.truth().unwrap().max_depth - 1e-4).abs() < 1e-9);
}

#[test]
fn a_ball_in_the_corner_of_the_table_and_a_box_feels_both_normals() {
    // A box whose side x = 0.05 faces −x; the ball pushed down 10 N and forward 5 N into the
    // corner feels the table's +z and the side's −x, summed.
    let b = slab(
        "box",
        SharedShape::cuboid(0.05, 0.1, 0.05),
        Isometry::translation(0.1, 0.0, 0.05),
        Material::WOOD,
    );
    let mut s = sim(vec![table(), b], &ball(), NoisePreset::None, 0, Point3::new(0.029, 0.0, 0.0201));
    let cmd = push(
        s.pose().translation.vector.into(),
        Vector3::new(0.0, 2000.0, 0.0),
        Vector3::new(5.0, 0.0, -10.0),
    );
    let o = settle(&mut s, &cmd, 500);
    let c = s.contacts();
    assert_eq!(c.len(), 2, "{c:?}");
    assert!((c[0].normal - Vector3::z()).norm() < 1e-12 && (c[1].normal + Vector3::x()).norm() < 1e-12);
    assert!((c[0].depth - 1e-4).abs() < 1e-9 && (c[1].depth - 5e-5).abs() < 1e-9);
    assert!((o.wrench.force - Vector3::new(-5.0, 0.0, 10.0)).norm() < 1e-6, "{:?}", o.wrench.force);
    // τ = (0, 0, −0.1) × (−5, 0, 10) = (0, 0.5, 0) N·m.
    assert!((o.wrench.torque - Vector3::new(0.0, 0.5, 0.0)).norm() < 1e-6, "{:?}", o.wrench.torque);
}

#[test]
fn rolling_resistance_opposes_motion_with_mu_times_the_normal_force() {
    // Pressed with 10 N on wood (μ = 0.01) and pushed diagonally with no stiffness, damping
    // 100 N·s/m: a push of 100·0.02 + 0.1 = 2.1 N balances the damper at 2 cm/s and the rolling
    // resistance −μ·F_n = 0.1 N against the motion. The sensor feels that 0.1 N, acting at the
    // ball's lowest point 0.12 m below it: τ = (0, 0, −0.12) × F = (0.12·F_y, −0.12·F_x, 0).
    let mut s = sim(vec![table()], &ball(), NoisePreset::None, 0, Point3::new(0.0, 0.0, 0.0201));
    let dir = Vector3::new(1.0, 1.0, 0.0).normalize();
    let cmd = push(s.pose().translation.vector.into(), Vector3::zeros(), dir * 2.1 - Vector3::z() * 10.0);
    let w = settle(&mut s, &cmd, 1000).wrench;
    let v = s.truth().unwrap().velocity;
    assert!((v - dir * 0.02).norm() < 1e-9, "{v:?}");
    assert!((w.force - (Vector3::z() * 10.0 - dir * 0.1)).norm() < 1e-9, "{:?}", w.force);
    let tau = Vector3::new(0.12 * w.force.y, -0.12 * w.force.x, 0.0);
    assert!((w.torque - tau).norm() < 1e-9, "{:?} vs {tau:?}", w.torque);
}

#[test]
fn the_same_seed_gives_the_same_observations_bit_for_bit() {
    let run = |seed: u64| {
        let b = slab(
            "box",
            SharedShape::cuboid(0.05, 0.1, 0.05),
            Isometry::translation(0.1, 0.0, 0.05),
            Material::WOOD,
        );
        let mut s = sim(vec![table(), b], &ball(), NoisePreset::Harsh, seed, Point3::new(0.0, 0.0, 0.0201));
        let start: Point3 = s.pose().translation.vector.into();
        (0..300)
            .map(|k| {
                let at = start + Vector3::x() * (0.05 * k as f64 / 250.0);
                s.command(&push(at, Vector3::new(2000.0, 2000.0, 0.0), -Vector3::z() * 10.0)).unwrap();
                s.observe().unwrap().unwrap()
            })
            .collect::<Vec<_>>()
    };
    let bits = |v: &[Observation]| -> Vec<u64> {
        v.iter()
            .flat_map(|o| {
                let w = o.wrench;
                [w.force.x, w.force.y, w.force.z, w.torque.x, w.torque.y, w.torque.z, o.pose.translation.x]
                    .map(f64::to_bits)
                    .into_iter()
                    .chain([o.t_ns, o.wrench_age as u64])
            })
            .collect()
    };
    let (a, b, c) = (run(3), run(3), run(4));
    assert_eq!(bits(&a), bits(&b));
    assert_ne!(bits(&a), bits(&c));
}

#[test]
fn a_roller_on_a_face_sloped_in_y_is_pushed_sideways() {
    let roller = Tool::default();
    // Flat table first: a line contact, F = (0, 0, 10) and no torque (the force acts mid-width).
    let mut s = sim(vec![table()], &roller, NoisePreset::None, 0, Point3::new(0.0, 0.0, 0.0201));
    let cmd =
        push(s.pose().translation.vector.into(), Vector3::new(2000.0, 2000.0, 0.0), -Vector3::z() * 10.0);
    let o = settle(&mut s, &cmd, 500);
    assert!((o.wrench.force - Vector3::z() * 10.0).norm() < 1e-5, "{:?}", o.wrench.force);
    assert!(o.wrench.torque.norm() < 1e-6, "{:?}", o.wrench.torque);
    // On the face sloped 30° in y, pressed down 10 N with y held by a spring: the face pushes
    // along its normal (0, −sin 30°, cos 30°), so F_y = −10·tan 30° = −5.77 N.
    let rot = Isometry::rotation(Vector3::x() * 30f64.to_radians());
    let face = slab(
        "face",
        SharedShape::cuboid(0.2, 0.2, 0.05),
        rot * Isometry::translation(0.0, 0.0, -0.05),
        Material::WOOD,
    );
    let mut s = sim(vec![face], &roller, NoisePreset::None, 0, Point3::new(0.0, 0.0, 0.0345));
    let cmd =
        push(s.pose().translation.vector.into(), Vector3::new(2000.0, 2000.0, 0.0), -Vector3::z() * 10.0);
    let o = settle(&mut s, &cmd, 750);
    let f = o.wrench.force;
    assert!((f.z - 10.0).abs() < 1e-4 && (f.y + 10.0 * 30f64.to_radians().tan()).abs() < 1e-3, "{f:?}");
    // It touches at its +y rim, w/2 = 0.01 m beside the axis: τ_x = r_y·F_z − r_z·F_y with the
    // point (0, 0.01, −0.12) from the sensor.
    let c = s.contacts()[0];
    let r = c.at - s.pose().translation.vector;
    assert!((r.coords - Vector3::new(0.0, 0.01, -0.12)).norm() < 2e-4, "{r:?}");
    assert!((o.wrench.torque.x - (r.y * f.z - r.z * f.y)).abs() < 1e-9);
}

#[test]
fn a_start_inside_a_solid_is_refused_naming_start() {
    let p = SimParams::default();
    let e =
        Simulator3d::new(vec![table()], &ball(), &p, 250.0, 0, Point3::new(0.0, 0.0, 0.01)).err().unwrap();
    let text = e.to_string();
    assert!(text.contains("start") && text.contains("`table`"), "{text}");
    assert!(Simulator3d::new(vec![table()], &ball(), &p, 250.0, 0, Point3::new(0.0, 0.0, 0.02)).is_ok());
    let bad = SimParams { physics_hz: 1000.0, ..p };
    assert!(Simulator3d::new(vec![table()], &ball(), &bad, 250.0, 0, Point3::new(0.0, 0.0, 0.05)).is_err());
}

#[test]
fn the_sensor_feels_the_tool_inertia_below_it() {
    // Free in the air, pushed along +x with 5 N and no stiffness: s̈ = 5 / 2.5 = 2 m/s²; the
    // sensor carries the 0.25 kg tool: F = −0.25·2 = −0.5 N along x at the ball centre 0.1 m
    // below, τ = (0, 0, −0.1) × (−0.5, 0, 0) = (0, 0.05, 0) N·m.
    let mut s = sim(vec![table()], &ball(), NoisePreset::None, 0, Point3::new(0.0, 0.0, 0.1));
    let cmd = Command {
        setpoint: s.pose(),
        wrench: Wrench6::new(Vector3::x() * 5.0, Vector3::zeros()),
        impedance: Impedance::isotropic(0.0, 0.0),
    };
    let o = settle(&mut s, &cmd, 1);
    assert!((o.wrench.force - Vector3::new(-0.5, 0.0, 0.0)).norm() < 1e-12, "{:?}", o.wrench.force);
    assert!((o.wrench.torque - Vector3::new(0.0, 0.05, 0.0)).norm() < 1e-12, "{:?}", o.wrench.torque);
}
