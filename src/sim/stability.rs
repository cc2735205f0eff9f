//! Stability of the physics step, from first principles and on the simulator itself.
//!
//! A contact is a spring–damper on the mass that meets it: m·δ̈ = −k·δ − c·δ̇, ω² = k/m,
//! γ = c/m. One semi-implicit Euler step of length h (v ← v + h·a(x, v), then x ← x + h·v) maps
//! (v, x) by the matrix [[1 − γh, −ω²h], [h(1 − γh), 1 − ω²h²]], of determinant 1 − γh and trace
//! 2 − γh − ω²h². Its eigenvalues lie inside the unit circle (Jury's test) if and only if
//! 0 < γh < 2 and ω²h² + 2γh < 4; undamped, that is the familiar h < 2/ω. For a given surface
//! the second condition is a lightest mass, m > (k·h² + 2c·h)/4: the tool (2.5 kg) is far above
//! it on every material; a hand-held object, which meets the roller with the reduced mass
//! m·m_h/(m + m_h) < m_h, is not.

use super::{lightest_stable_mass, SimParams, Simulator};
use crate::math::{Isometry3, Vector};
use crate::robot::{Command, Robot, Tool};
use crate::scene::{builtin, Material};

/// The spectral radius of one semi-implicit Euler step of m·δ̈ = −k·δ − c·δ̇ with step `h`.
fn spectral_radius(m: f64, k: f64, c: f64, h: f64) -> f64 {
    let (w2, g) = (k / m, c / m);
    let (tr, det) = (2.0 - g * h - w2 * h * h, 1.0 - g * h);
    let disc = tr * tr / 4.0 - det;
    if disc < 0.0 {
        det.sqrt()
    } else {
        (tr / 2.0).abs() + disc.sqrt()
    }
}

#[test]
fn the_step_is_stable_for_the_stiffest_contact_at_10_and_5_khz() {
    let steel = Material::STEEL;
    let p = SimParams::default();
    for hz in [10_000.0, 5_000.0] {
        let h = 1.0 / hz;
        // The tool on steel: ω = 632 rad/s, ωh = 0.063 at 10 kHz, 0.126 at 5 kHz.
        let rho = spectral_radius(p.mass, steel.stiffness, steel.damping, h);
        assert!(rho < 1.0, "{hz} Hz: ρ = {rho}");
        assert!((steel.stiffness / p.mass).sqrt() * h < 0.2);
        // The closed-form bound is the matrix's: stable just above the lightest mass, not below.
        let m_min = lightest_stable_mass(steel.stiffness, steel.damping, h);
        assert!(spectral_radius(m_min * 1.01, steel.stiffness, steel.damping, h) < 1.0);
        assert!(spectral_radius(m_min * 0.99, steel.stiffness, steel.damping, h) > 1.0);
        // Hand-computed: (1e6·h² + 2·1000·h)/4 = 0.0525 kg at 10 kHz, 0.11 kg at 5 kHz.
        let want = if hz == 10_000.0 { 0.0525 } else { 0.11 };
        assert!((m_min - want).abs() < 1e-12, "{hz} Hz: {m_min}");
        // The tool is at least 20 times heavier than that; a 0.25 kg hand-held object on steel
        // (reduced mass 0.227 kg with the tool) keeps a margin of 2 at 5 kHz, 4 at 10 kHz.
        assert!(p.mass > 20.0 * m_min);
        let reduced = p.mass * 0.25 / (p.mass + 0.25);
        assert!(reduced > 2.0 * m_min && spectral_radius(reduced, steel.stiffness, steel.damping, h) < 1.0);
    }
}

/// A drop of the tool at `v0` \[m/s\] onto a table of `material`, integrated by the simulator
/// one physics step at a time: (deepest penetration \[m\], speed after the bounce \[m/s\]).
fn drop_onto(material: Material, physics_hz: f64, v0: f64) -> (f64, f64) {
    let mut scene = builtin::stool();
    scene.table.material = material;
    let p = SimParams { physics_hz, ..SimParams::default() };
    let mut sim = Simulator::new(&scene, &Tool::default(), &p, 250.0, 0).unwrap();
    // 1 mm above the table, falling; no impedance, no commanded force.
    sim.s.y += 1e-3;
    sim.v = Vector::new(0.0, -v0);
    sim.forces_current = false;
    sim.substeps = 1;
    let cmd = Command::hold(Isometry3::translation(sim.s.x, 0.0, sim.s.y), 0.0, 0.0);
    let (mut deepest, mut touched) = (0.0f64, false);
    for _ in 0..100_000 {
        sim.command(&cmd).unwrap();
        deepest = deepest.max(sim.truth.max_depth);
        touched |= sim.truth.contacts > 0;
        if touched && sim.truth.contacts == 0 {
            return (deepest, sim.v.y);
        }
    }
    panic!("no bounce");
}

#[test]
fn a_drop_onto_steel_gains_no_energy_and_penetrates_as_the_spring_says() {
    let v0 = 0.1;
    let m = SimParams::default().mass;
    for hz in [10_000.0, 5_000.0] {
        // Steel as rated (1e6 N/m, 1000 N·s/m): the damper takes energy, none is made.
        let (_, v1) = drop_onto(Material::STEEL, hz, v0);
        assert!(v1 > 0.0 && v1 < v0, "{hz} Hz: bounced off at {v1} m/s after {v0}");
        // Without damping the spring gives back what it took, to 1%, and the deepest
        // penetration is v0·√(m/k) = 0.158 mm, to 1%.
        let spring = Material { damping: 0.0, ..Material::STEEL };
        let (deepest, v1) = drop_onto(spring, hz, v0);
        assert!((v1 / v0 - 1.0).abs() < 0.01, "{hz} Hz: {v1} m/s after {v0}");
        let want = v0 * (m / spring.stiffness).sqrt();
        assert!((deepest / want - 1.0).abs() < 0.01, "{hz} Hz: {deepest} m against {want}");
    }
}

/// A hand-held object too light for the step is refused before the run, naming its field; one
/// just heavy enough runs. On steel with a 2000 N/m, 40 N·s/m hold at 10 kHz the bound is
/// (1.002e6·1e-8 + 2·1040·1e-4)/4 = 0.054505 kg of reduced mass with the 2.5 kg robot: 0.0557 kg.
#[test]
fn a_hand_held_object_too_light_for_the_step_is_refused() {
    use crate::scene::{rect, HandHold, Object, Scene, Table};
    let scene = |mass: f64| Scene {
        name: "light".into(),
        description: String::new(),
        table: Table { x_min: -0.3, x_max: 0.6, material: Material::WOOD, cliff_depth: None },
        objects: vec![Object {
            name: "chip".into(),
            polygon: rect(0.10, 0.0, 0.20, 0.02),
            material: Material::STEEL,
            hand_held: Some(HandHold { stiffness: 2000.0, damping: 40.0, mass }),
        }],
        start_x: 0.0,
        goal_x: 0.3,
    };
    let least = lightest_stable_mass(1.002e6, 1040.0, 1e-4);
    assert!((least - 0.054505).abs() < 1e-12, "{least}");
    let need = least * 2.5 / (2.5 - least);
    let p = SimParams { physics_hz: 10_000.0, ..SimParams::default() };
    let e = Simulator::new(&scene(0.05), &Tool::default(), &p, 250.0, 0).err().expect("refused");
    let text = e.to_string();
    assert!(text.contains("objects[0].hand_held.mass") && text.contains("too light"), "{text}");
    assert!(text.contains(&format!("{need:.4} kg")), "{text}");
    assert!(Simulator::new(&scene(1.01 * need), &Tool::default(), &p, 250.0, 0).is_ok());
    // At 5 kHz (the default) the same object needs about twice the mass.
    let p5 = SimParams::default();
    assert_eq!(p5.physics_hz, 5000.0);
    assert!(Simulator::new(&scene(1.01 * need), &Tool::default(), &p5, 250.0, 0).is_err());
}
