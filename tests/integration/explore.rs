//! Explorations end to end: the six paper runs, and the simulator's wrench from first principles.

use haptimap::config::RunConfig;
use haptimap::control::Method;
use haptimap::explore::Quiet;
use haptimap::math::{Isometry3, Vector3};
use haptimap::robot::{Command, Plane, Robot, Tool};
use haptimap::scene::{builtin, rect, Material, Object, Scene, Table};
use haptimap::sim::{SimParams, Simulator};

/// The six default runs (stool, triangle, box × m1, m2, no noise) complete with the normal
/// force held: RMS error ≤ 1.5 N, peak ≤ 30 N.
#[test]
fn the_six_paper_runs_complete_within_force_limits() {
    let runs: Vec<_> =
        builtin::all().into_iter().flat_map(|s| Method::ALL.map(|m| RunConfig::new(s.clone(), m))).collect();
    let results: Vec<_> = std::thread::scope(|sc| {
        let handles: Vec<_> = runs
            .iter()
            .map(|cfg| sc.spawn(move || haptimap::session::simulate(cfg, &mut [], &mut Quiet).unwrap()))
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    for (cfg, o) in runs.iter().zip(&results) {
        let name = format!("{}-{}", cfg.scene.name, cfg.control.method.as_str());
        assert!(o.completed, "{name}: not completed: {:?}", o.stop);
        assert!(o.force.rms_error_n <= 1.5, "{name}: RMS force error {} N", o.force.rms_error_n);
        assert!(o.force.max_n <= 30.0, "{name}: peak force {} N", o.force.max_n);
        assert!(o.force.contact_fraction > 0.99, "{name}: in contact {}", o.force.contact_fraction);
        // It took the long way round, over the object, not through or above it: the roller-axis
        // path is within a few cm of the surface's length (shorter by 2r at concave corners,
        // longer by r·|turn| at convex ones) at 2 cm/s.
        let length = cfg.scene.profile().length();
        assert!(o.sim_time > 0.9 * length / 0.02, "{name}: {} s for {length} m", o.sim_time);
    }
}

/// A scene with one tall wall at x = 0.10 m.
fn wall_scene() -> Scene {
    Scene {
        name: "wall".into(),
        description: String::new(),
        table: Table { x_min: -0.3, x_max: 1.0, material: Material::WOOD, cliff_depth: None },
        objects: vec![Object {
            name: "wall".into(),
            polygon: rect(0.10, 0.0, 0.20, 0.50),
            material: Material::WOOD,
            hand_held: None,
        }],
        start_x: 0.0,
        goal_x: 0.3,
    }
}

/// Pushing 10 N into a wall ahead through the roller axis, the sensor reads F_x = −10 N and
/// τ_y = −L·F_x = +1 N·m; the wall dents by F/k.
#[test]
fn sensor_torque_of_a_known_wall_push() {
    let tool = Tool::default();
    let p = SimParams { tool_mass: 0.0, ..Default::default() };
    let mut sim = Simulator::new(&wall_scene(), &tool, &p, 250.0, 0).unwrap();
    // Lift off the table and hold z there; push +x with 10 N, no stiffness along x.
    let z = 0.10 + 0.05;
    let mut cmd = Command::hold(Isometry3::translation(0.0, 0.0, z), 2000.0, 200.0);
    cmd.impedance.stiffness.x = 0.0;
    cmd.impedance.damping.x = 100.0;
    cmd.wrench.force = Vector3::new(10.0, 0.0, 0.0);
    for _ in 0..1000 {
        sim.command(&cmd).unwrap();
    }
    let obs = sim.observe().unwrap().expect("a simulator always observes");
    let w = obs.wrench;
    assert!((w.force.x + 10.0).abs() < 1e-6, "F_x = {}", w.force.x);
    assert!(w.force.z.abs() < 1e-6, "F_z = {}", w.force.z);
    assert!((w.torque.y - 1.0).abs() < 1e-6, "τ_y = {}", w.torque.y);
    assert_eq!((w.force.y, w.torque.x, w.torque.z), (0.0, 0.0, 0.0), "nothing out of the plane");
    let t = sim.truth().expect("a simulator knows its truth");
    assert_eq!(t.contacts, 1);
    assert!((t.max_depth - 10.0 / Material::WOOD.stiffness).abs() < 1e-8, "dent {}", t.max_depth);
    assert!((t.tool_point.x - (0.10 - 0.02 + 1e-4)).abs() < 1e-8, "axis x {}", t.tool_point.x);
}

/// The peak force of a mass–spring–damper striking a penalty wall, from first principles:
/// M·x″ = −k·x − (c + D)·x′ + D·v with x(0) = 0, x′(0) = v (cruising at v against the impedance
/// damping D, pushed by the D·v that held it there); the wall pushes back k·x + c·x′, which
/// peaks while the wall is still being pressed in (its rate k·x′ + c·x″ is negative once x′ ≤ 0).
/// Integrated by RK4 at 1 µs.
fn impact_peak(m: f64, k: f64, c: f64, d: f64, v: f64) -> f64 {
    let f = |x: f64, xd: f64| (-k * x - (c + d) * xd + d * v) / m;
    let (mut x, mut xd, h, mut peak) = (0.0, v, 1e-6, 0.0f64);
    while xd > 0.0 {
        let (k1x, k1v) = (xd, f(x, xd));
        let (k2x, k2v) = (xd + 0.5 * h * k1v, f(x + 0.5 * h * k1x, xd + 0.5 * h * k1v));
        let (k3x, k3v) = (xd + 0.5 * h * k2v, f(x + 0.5 * h * k2x, xd + 0.5 * h * k2v));
        let (k4x, k4v) = (xd + h * k3v, f(x + h * k3x, xd + h * k3v));
        x += h / 6.0 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x);
        xd += h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
        peak = peak.max(k * x + c * xd);
    }
    peak
}

/// A wall met at speed strikes with the force its mass, its speed and the wall set, whatever
/// the controller does after the touch: the simulator's peak equals the analytic one within 2%.
/// It is why no controller that learns of a wall only by touching it keeps the peak at the
/// stool's first wall under 30 N at 0.125 m/s (52 N, wood, M = 2.5 kg): the README's speed
/// limits and Method 3's slow-downs rest on this.
#[test]
fn a_wall_met_at_speed_strikes_with_the_analytic_peak() {
    let tool = Tool::default();
    let p = SimParams { tool_mass: 0.0, ..Default::default() };
    let d = 100.0;
    for (v, at_least) in [(0.05, 15.0), (0.125, 45.0), (0.25, 90.0)] {
        // Control at the physics rate: the truth is seen at every physics step, the peak not missed.
        let mut sim = Simulator::new(&wall_scene(), &tool, &p, p.physics_hz, 0).unwrap();
        let z = 0.10 + 0.05;
        let mut cmd = Command::hold(Isometry3::translation(0.0, 0.0, z), 2000.0, 200.0);
        cmd.impedance.stiffness.x = 0.0;
        cmd.impedance.damping.x = d;
        cmd.wrench.force = Vector3::new(d * v, 0.0, 0.0); // terminal speed v
        let mut peak = 0.0f64;
        let mut speed_at_touch = None;
        for _ in 0..20_000 {
            sim.command(&cmd).unwrap();
            let t = sim.truth().unwrap();
            if t.contacts > 0 && speed_at_touch.is_none() {
                speed_at_touch = Some(t.velocity.x);
            }
            peak = peak.max(t.contact_force.norm());
        }
        let touch = speed_at_touch.expect("it reached the wall");
        assert!((touch - v).abs() < 1e-3 * v, "met the wall at {touch} m/s, not {v}");
        let w = Material::WOOD;
        let expected = impact_peak(p.mass, w.stiffness, w.damping, d, v);
        assert!((peak - expected).abs() < 0.02 * expected, "v = {v}: peak {peak} N, analytic {expected} N");
        assert!(expected > at_least, "v = {v}: analytic peak {expected} N");
    }
}

/// Resting on the table pressed down with 10 N: F_z = +10 N, no torque, dent 0.1 mm.
#[test]
fn sensor_reads_the_table_push() {
    let tool = Tool::default();
    let p = SimParams::default();
    let mut sim = Simulator::new(&builtin::stool(), &tool, &p, 250.0, 0).unwrap();
    let mut cmd = Command::hold(Isometry3::translation(0.0, 0.0, 0.12), 2000.0, 100.0);
    cmd.impedance.stiffness.z = 0.0;
    cmd.impedance.damping.z = 50.0;
    cmd.wrench.force = Vector3::new(0.0, 0.0, -10.0);
    for _ in 0..1000 {
        sim.command(&cmd).unwrap();
    }
    let obs = sim.observe().unwrap().unwrap();
    let w = Plane::Xz.wrench(&obs.wrench);
    assert!((w.force.y - 10.0).abs() < 1e-6 && w.force.x.abs() < 1e-6, "{w:?}");
    assert!(w.torque_y.abs() < 1e-6);
    assert!((sim.truth().unwrap().tool_point.z - (0.02 - 1e-4)).abs() < 1e-8);
}

/// Stable at the rated stiffness: a steel table (1e6 N/m) pressed at 10 N settles to a
/// 10 µm dent without oscillating off.
#[test]
fn stable_at_the_rated_stiffness() {
    let mut s = builtin::stool();
    s.table.material = Material::STEEL;
    let mut cfg = RunConfig::new(s, Method::M1);
    cfg.max_time = 4.0;
    let o = haptimap::session::simulate(&cfg, &mut [], &mut Quiet).unwrap();
    assert_eq!(o.force.contact_losses, 0);
    assert!(o.force.rms_error_n < 1.0, "{:?}", o.force);
}

/// Same seed, same noise: identical outcomes; another seed: different.
#[test]
fn same_seed_same_run() {
    let cfg = RunConfig::new(builtin::triangle(), Method::M2).with_noise(haptimap::sim::NoisePreset::Harsh);
    let a = haptimap::session::simulate(&cfg, &mut [], &mut Quiet).unwrap();
    let b = haptimap::session::simulate(&cfg, &mut [], &mut Quiet).unwrap();
    assert_eq!(a.force, b.force);
    assert_eq!(a.cycles, b.cycles);
    let mut other = cfg.clone();
    other.seed = 1;
    let c = haptimap::session::simulate(&other, &mut [], &mut Quiet).unwrap();
    assert_ne!(a.force, c.force);
}

/// Fine facets feel smooth: a dome of 5000 facets (0.04 mm each) is explored like one of 500,
/// with no contact lost (a scanner's mesh is made of such facets).
#[test]
fn a_finely_faceted_dome_feels_smooth() {
    let dome = |n: usize| {
        let polygon = (0..=n)
            .map(|k| {
                let a = std::f64::consts::PI * k as f64 / n as f64;
                haptimap::math::pt(0.16 + 0.06 * a.cos(), 0.06 * a.sin())
            })
            .collect::<Vec<_>>();
        let mut s = builtin::stool();
        s.name = format!("dome{n}");
        s.objects = vec![Object { name: "dome".into(), polygon, material: Material::WOOD, hand_held: None }];
        s.goal_x = 0.32;
        s
    };
    for m in Method::ALL {
        let coarse = haptimap::session::simulate(&RunConfig::new(dome(500), m), &mut [], &mut Quiet).unwrap();
        let fine = haptimap::session::simulate(&RunConfig::new(dome(5000), m), &mut [], &mut Quiet).unwrap();
        for (name, o) in [("500", &coarse), ("5000", &fine)] {
            assert!(o.completed, "{name} facets, {m:?}: {:?}", o.stop);
            assert_eq!(o.force.contact_losses, 0, "{name} facets, {m:?}");
            assert!(o.force.max_n < 20.0, "{name} facets, {m:?}: peak {} N", o.force.max_n);
        }
        assert!((coarse.force.rms_error_n - fine.force.rms_error_n).abs() < 0.1, "{coarse:?} vs {fine:?}");
    }
}
