//! Controller behaviour from first principles, through the public FRI-shaped interface: feed
//! the wrench a wall would give and check where the set-point goes.

use haptimap::control::planar::InPlane;
use haptimap::control::{method1::Method1, method2::Method2, ControlParams, Controller, Mode};
use haptimap::math::{pt, Isometry3, Point, Vector3, Wrench};
use haptimap::robot::{Command, Observation, Plane, Tool};

const L: f64 = 0.10;
const PLANE: Plane = Plane::Xz;

/// Observations while moving (after the settle time), at a fixed position in the x–z plane,
/// with the planar wrench `w` (the sensor keeps the world's orientation).
fn obs(k: usize, position: Point, w: Wrench) -> Observation {
    Observation {
        t_ns: 2_000_000_000 + k as u64 * 4_000_000,
        pose: Isometry3::translation(position.x, 0.0, position.y),
        wrench: PLANE.lift_wrench(&w),
        wrench_age: 0,
    }
}

/// The set-point of a command, in the plane.
fn setpoint(c: &Command) -> Point {
    PLANE.point(&c.setpoint.translation.vector.into())
}

/// The commanded force, in the plane.
fn force(c: &Command) -> haptimap::math::Vector {
    PLANE.vector(&c.wrench.force)
}

fn method2(start: Point) -> InPlane<Method2> {
    let p = ControlParams::default();
    let pose = Isometry3::translation(start.x, 0.0, start.y);
    InPlane::new(Method2::new(&p, &Tool::default(), start), PLANE, &pose, &p)
}

/// The wrench of a force `f` through the roller axis, L below the sensor: τ_y = −L·F_x.
fn through_axis(fx: f64, fz: f64) -> Wrench {
    Wrench::new(fx, fz, -L * fx)
}

fn controllers() -> Vec<(&'static str, Box<dyn Controller>)> {
    let p = ControlParams::default();
    let tool = Tool::default();
    let s = pt(0.0, 0.12);
    let pose = Isometry3::translation(s.x, 0.0, s.y);
    vec![
        ("m1", Box::new(InPlane::new(Method1::new(&p, &tool, s), PLANE, &pose, &p))),
        ("m2", Box::new(method2(s))),
    ]
}

#[test]
fn blocked_by_a_wall_ahead_the_tool_climbs() {
    for (name, mut c) in controllers() {
        let s = pt(0.08, 0.12);
        // The wall ahead pushes back 10 N along −x; the table still carries the tool.
        let w = through_axis(-10.0, 10.0);
        let mut cmd = c.step(&obs(0, s, w));
        for k in 1..200 {
            cmd = c.step(&obs(k, s, w));
        }
        let sp = setpoint(&cmd);
        assert!(sp.y > s.y + 1e-4, "{name}: set-point z {} not above {}", sp.y, s.y);
        // And its pressing direction d = (β, −α) leans into the wall (+x), not away from it.
        let st = c.state();
        assert!(st.beta > 0.5, "{name}: pressing direction ({}, {})", st.beta, -st.alpha);
    }
}

#[test]
fn on_a_far_wall_the_tool_descends() {
    for (name, mut c) in controllers() {
        let s = pt(0.36, 0.12);
        // Rolling down the far wall: it pushes the tool along +x (τ_y = −1 N·m).
        let w = through_axis(10.0, 0.0);
        let mut cmd = c.step(&obs(0, s, w));
        for k in 1..400 {
            cmd = c.step(&obs(k, s, w));
        }
        let sp = setpoint(&cmd);
        assert!(sp.y < s.y - 1e-4, "{name}: set-point z {} not below {}", sp.y, s.y);
        // Pressing into the far wall: toward −x.
        assert!(force(&cmd).x < 0.0, "{name}: force {:?}", force(&cmd));
    }
}

#[test]
fn on_a_flat_table_both_move_forward_and_press_down() {
    for (name, mut c) in controllers() {
        let s = pt(0.0, 0.12);
        let w = through_axis(-0.1, 10.0); // 1% rolling resistance
        let mut cmd = c.step(&obs(0, s, w));
        for k in 1..500 {
            cmd = c.step(&obs(k, s, w));
        }
        let st = c.state();
        assert!(st.psi.abs() < 0.02, "{name}: ψ = {} on a flat table", st.psi);
        let sp = setpoint(&cmd);
        assert!(sp.x > s.x && (sp.y - s.y).abs() < 2e-4, "{name}: {sp:?}");
        let f = force(&cmd);
        assert!(f.y < -9.0 && f.x.abs() < 0.5, "{name}: force {f:?}");
        assert_eq!(cmd.wrench.force.y, 0.0, "{name}: no force out of the plane");
        assert_eq!(cmd.wrench.torque, Vector3::zeros(), "{name}: no torque");
        assert_eq!(st.mode, Mode::Follow);
        // Zero stiffness along the pressing direction d = (β, −α): it is force-controlled (eq. 15).
        let k = cmd.impedance.stiffness_matrix();
        let d = Vector3::new(st.beta, 0.0, -st.alpha);
        assert!((k * d).norm() < 1e-9, "{name}: k_c·d = {:?}", k * d);
        let m = Vector3::new(st.alpha, 0.0, st.beta);
        assert!(((k * m).norm() - 2000.0).abs() < 1e-6, "{name}: stiffness along the motion {:?}", k * m);
        // The axis normal to the plane is held by the motion stiffness.
        assert!((k * Vector3::y() - Vector3::y() * 2000.0).norm() < 1e-6, "{name}: {:?}", k * Vector3::y());
        // The set-point stays in the plane the run started in, with its orientation.
        assert_eq!(cmd.setpoint.translation.y, 0.0);
        assert_eq!(cmd.setpoint.rotation, Isometry3::identity().rotation);
    }
}

#[test]
fn method2_frame_turns_up_against_a_wall_ahead() {
    let mut c = method2(pt(0.08, 0.12));
    let s = pt(0.08, 0.12);
    let mut last = 0.0;
    // The wall pushes back along −x: f_t = −10·cos ψ turns the frame up until C_x is vertical,
    // where the wall's push lies along −C_z and the turn stops.
    for k in 0..400 {
        c.step(&obs(k, s, through_axis(-10.0, 0.0)));
        assert!(c.state().psi >= last - 1e-12, "ψ went back down at cycle {k}");
        last = c.state().psi;
    }
    let psi = c.state().psi.to_degrees();
    assert!((psi - 90.0).abs() < 3.0, "frame at {psi}° after a wall ahead, expected ~90°");
}

#[test]
fn method2_wraps_a_convex_edge() {
    let mut c = method2(pt(0.0, 0.12));
    let s = pt(0.30, 0.23);
    // In firm contact on the top face first.
    for k in 0..50 {
        c.step(&obs(k, s, through_axis(0.0, 10.0)));
    }
    let before = c.state().psi;
    // Past the far edge the force leans forward (the normal turns toward +x): eq. (9) turns the
    // frame down.
    for k in 50..60 {
        c.step(&obs(k, s, through_axis(4.0, 9.0)));
    }
    assert!(c.state().psi < before - 0.01, "frame did not turn down: {} → {}", before, c.state().psi);
    // Then contact is about to be lost (|F| < 3 N): the global rotation model wraps the frame
    // toward the surface at Δp / r per cycle.
    for k in 60..70 {
        c.step(&obs(k, s, through_axis(0.0, 0.5)));
    }
    assert_eq!(c.state().mode, Mode::Wrap);
    let psi0 = c.state().psi;
    let n = 25;
    for k in 70..70 + n {
        c.step(&obs(k, s, through_axis(0.0, 0.5)));
        assert_eq!(c.state().mode, Mode::Wrap);
    }
    let expect = n as f64 * 0.02 * 0.004 / 0.02;
    assert!(
        ((psi0 - c.state().psi) - expect).abs() < 1e-9,
        "wrapped {} rad, expected {expect}",
        psi0 - c.state().psi
    );
}
