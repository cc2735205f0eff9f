//! Controller behaviour from first principles, through the public FRI-shaped interface: feed
//! the wrench a wall would give and check where the set-point goes.

use haptimap::control::{method1::Method1, method2::Method2, ControlParams, Controller, Mode, Observation};
use haptimap::math::{pt, Point, Wrench};
use haptimap::tool::Tool;

const L: f64 = 0.10;

/// Observations while moving (after the settle time), at a fixed position, with wrench `w`.
fn obs(k: usize, position: Point, w: Wrench) -> Observation {
    Observation { t: 2.0 + k as f64 * 0.004, position, wrench: w, wrench_age: 0 }
}

/// The wrench of a force `f` through the roller axis, L below the sensor: τ_y = −L·F_x.
fn through_axis(fx: f64, fz: f64) -> Wrench {
    Wrench::new(fx, fz, -L * fx)
}

fn controllers() -> Vec<(&'static str, Box<dyn Controller>)> {
    let p = ControlParams::default();
    let tool = Tool::default();
    let s = pt(0.0, 0.12);
    vec![("m1", Box::new(Method1::new(&p, &tool, s))), ("m2", Box::new(Method2::new(&p, &tool, s)))]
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
        assert!(cmd.setpoint.y > s.y + 1e-4, "{name}: set-point z {} not above {}", cmd.setpoint.y, s.y);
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
        assert!(cmd.setpoint.y < s.y - 1e-4, "{name}: set-point z {} not below {}", cmd.setpoint.y, s.y);
        // Pressing into the far wall: toward −x.
        assert!(cmd.force.x < 0.0, "{name}: force {:?}", cmd.force);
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
        assert!(cmd.setpoint.x > s.x && (cmd.setpoint.y - s.y).abs() < 2e-4, "{name}: {:?}", cmd.setpoint);
        assert!(cmd.force.y < -9.0 && cmd.force.x.abs() < 0.5, "{name}: force {:?}", cmd.force);
        assert_eq!(st.mode, Mode::Follow);
        // Zero stiffness along the pressing direction d = (β, −α): it is force-controlled (eq. 15).
        let d = haptimap::math::vec2(st.beta, -st.alpha);
        assert!((cmd.stiffness * d).norm() < 1e-9, "{name}: k_c·d = {:?}", cmd.stiffness * d);
        let m = haptimap::math::vec2(st.alpha, st.beta);
        assert!(
            ((cmd.stiffness * m).norm() - 2000.0).abs() < 1e-6,
            "{name}: stiffness along the motion {:?}",
            cmd.stiffness * m
        );
    }
}

#[test]
fn method2_frame_turns_up_against_a_wall_ahead() {
    let p = ControlParams::default();
    let mut c = Method2::new(&p, &Tool::default(), pt(0.08, 0.12));
    let s = pt(0.08, 0.12);
    let mut last = 0.0;
    // The wall pushes back along −x: f_t = −10·cos ψ turns the frame up until C_x is vertical,
    // where the wall's push lies along −C_z and the turn stops.
    for k in 0..400 {
        c.step(&obs(k, s, through_axis(-10.0, 0.0)));
        assert!(c.psi() >= last - 1e-12, "ψ went back down at cycle {k}");
        last = c.psi();
    }
    let psi = c.psi().to_degrees();
    assert!((psi - 90.0).abs() < 3.0, "frame at {psi}° after a wall ahead, expected ~90°");
}

#[test]
fn method2_wraps_a_convex_edge() {
    let p = ControlParams::default();
    let mut c = Method2::new(&p, &Tool::default(), pt(0.0, 0.12));
    let s = pt(0.30, 0.23);
    // In firm contact on the top face first.
    for k in 0..50 {
        c.step(&obs(k, s, through_axis(0.0, 10.0)));
    }
    let before = c.psi();
    // Past the far edge the force leans forward (the normal turns toward +x): eq. (9) turns the
    // frame down.
    for k in 50..60 {
        c.step(&obs(k, s, through_axis(4.0, 9.0)));
    }
    assert!(c.psi() < before - 0.01, "frame did not turn down: {} → {}", before, c.psi());
    // Then contact is about to be lost (|F| < 3 N): the global rotation model wraps the frame
    // toward the surface at Δp / r per cycle.
    for k in 60..70 {
        c.step(&obs(k, s, through_axis(0.0, 0.5)));
    }
    assert_eq!(c.state().mode, Mode::Wrap);
    let psi0 = c.psi();
    let n = 25;
    for k in 70..70 + n {
        c.step(&obs(k, s, through_axis(0.0, 0.5)));
        assert_eq!(c.state().mode, Mode::Wrap);
    }
    let expect = n as f64 * 0.02 * 0.004 / 0.02;
    assert!(((psi0 - c.psi()) - expect).abs() < 1e-9, "wrapped {} rad, expected {expect}", psi0 - c.psi());
}
