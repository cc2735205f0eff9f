//! Stability of the 3D physics step: the 2D bound (`crate::sim` stability tests: semi-implicit
//! Euler on m·δ̈ = −k·δ − c·δ̇ is stable iff m > (k·h² + 2c·h)/4) holds for the same plant in
//! space, shown by dropping the ball onto steel, straight and obliquely.

use super::*;
use crate::robot::Impedance;
use crate::scene::Material;
use parry3d_f64::math::Isometry;
use parry3d_f64::shape::SharedShape;

/// A drop of the ball at velocity `v0` \[m/s\] onto a table of `material`, from 1 mm above it,
/// one physics step per command: (deepest penetration \[m\], velocity after the bounce \[m/s\]).
fn drop_onto(material: Material, physics_hz: f64, v0: Vector3) -> (f64, Vector3) {
    let table = Solid3d {
        name: "table".into(),
        shape: SharedShape::cuboid(0.5, 0.5, 0.05),
        pose: Isometry::translation(0.0, 0.0, -0.05),
        material,
        mesh: (Vec::new(), Vec::new()),
    };
    let p = SimParams { physics_hz, ..SimParams::default() };
    let tool = Tool { shape: ToolShape::Ball, ..Tool::default() };
    let mut sim = Simulator3d::new(vec![table], &tool, &p, 250.0, 0, Point3::new(0.0, 0.0, 0.021)).unwrap();
    sim.v = v0;
    sim.forces_current = false;
    sim.substeps = 1;
    let cmd = Command {
        setpoint: sim.pose(),
        wrench: Wrench6::default(),
        impedance: Impedance::isotropic(0.0, 0.0),
    };
    let (mut deepest, mut touched) = (0.0f64, false);
    for _ in 0..100_000 {
        sim.command(&cmd).unwrap();
        deepest = deepest.max(sim.truth.max_depth);
        touched |= sim.truth.contacts > 0;
        if touched && sim.truth.contacts == 0 {
            return (deepest, sim.v);
        }
    }
    panic!("no bounce");
}

#[test]
fn a_drop_onto_steel_gains_no_energy_and_penetrates_as_the_spring_says() {
    let m = SimParams::default().mass;
    for hz in [10_000.0, 5_000.0] {
        // Steel as rated: the damper takes energy, none is made.
        let v0 = Vector3::new(0.0, 0.0, -0.1);
        let (_, v1) = drop_onto(Material::STEEL, hz, v0);
        assert!(v1.z > 0.0 && v1.z < 0.1, "{hz} Hz: bounced off at {v1:?}");
        // Undamped and frictionless: the spring gives back what it took, to 1%, and the deepest
        // penetration is v0·√(m/k) = 0.158 mm, to 1%.
        let spring = Material { damping: 0.0, friction: 0.0, ..Material::STEEL };
        let (deepest, v1) = drop_onto(spring, hz, v0);
        assert!((v1.z / 0.1 - 1.0).abs() < 0.01, "{hz} Hz: {v1:?}");
        let want = 0.1 * (m / spring.stiffness).sqrt();
        assert!((deepest / want - 1.0).abs() < 0.01, "{hz} Hz: {deepest} m against {want}");
        // An oblique drop: the normal part bounces as before, the tangential part is kept but for
        // the rolling resistance's impulse (μ·∫F_n ≤ μ·2·m·v_n = 0.005·0.5 kg·m/s: ≤ 1e-3 m/s).
        let (_, v1) =
            drop_onto(Material { damping: 0.0, ..Material::STEEL }, hz, Vector3::new(0.05, 0.03, -0.1));
        assert!((v1.z / 0.1 - 1.0).abs() < 0.01, "{hz} Hz oblique: {v1:?}");
        let lost = Vector3::new(0.05, 0.03, 0.0).norm() - v1.xy().norm();
        assert!((0.0..=1.001e-3).contains(&lost), "{hz} Hz oblique: {lost} m/s lost");
    }
}
