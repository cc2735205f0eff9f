//! Method 3 (ours) end to end: the paper's objects and the unseen scenes of `tests/scenes` at a
//! nominal 0.25 m/s with realistic sensor noise, seeds 0–4, against Methods 1 and 2 at their
//! own speed limit (0.125 m/s); the impact at a wall ahead against the damped mass–spring bound; and the
//! replay of a Method 3 log.

use haptimap::config::{RunConfig, RunSettings};
use haptimap::control::method3::impact_peak;
use haptimap::control::{M1Direction, Method, ProfileKind};
use haptimap::eval::MapMetrics;
use haptimap::explore::{Outcome, Quiet};
use haptimap::map::MapParams;
use haptimap::session::Recorder;
use haptimap::sim::NoisePreset;

const SEEDS: [u64; 5] = [0, 1, 2, 3, 4];

/// The built-in objects and the unseen scenes.
fn scenes() -> Vec<String> {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/scenes");
    let mut v: Vec<String> = ["stool", "triangle", "box"].map(String::from).to_vec();
    for s in ["steps", "ramp", "cliff", "curve", "overhang"] {
        v.push(format!("{dir}/{s}.json"));
    }
    v
}

fn config(scene: &str, method: Method, speed: f64, seed: u64) -> RunConfig {
    let s = RunSettings {
        method,
        seed,
        speed,
        force: 10.0,
        noise: NoisePreset::Realistic,
        max_time: 60.0,
        profile: ProfileKind::Constant,
        sine_duration: 300.0,
        m1_direction: M1Direction::Paper,
    };
    s.config(haptimap::scene::resolve(scene).unwrap()).unwrap()
}

/// Every (scene, seed) run of `method` at `speed`, mapped and evaluated, two at a time.
fn runs(method: Method, speed: f64) -> Vec<(String, u64, Outcome, MapMetrics)> {
    let jobs: Vec<(String, u64)> =
        scenes().into_iter().flat_map(|s| SEEDS.map(|seed| (s.clone(), seed))).collect();
    let run = |(scene, seed): &(String, u64)| {
        let cfg = config(scene, method, speed, *seed);
        let r = Recorder::new(&cfg, cfg.map_params(), None, None).explore(&cfg, &mut [], &mut Quiet).unwrap();
        (cfg.scene.name.clone(), *seed, r.outcome, r.metrics)
    };
    let (a, b) = jobs.split_at(jobs.len() / 2);
    std::thread::scope(|sc| {
        let h = sc.spawn(|| a.iter().map(run).collect::<Vec<_>>());
        let mut out: Vec<_> = b.iter().map(run).collect();
        let mut first = h.join().unwrap();
        first.append(&mut out);
        first
    })
}

/// The peak of an impact on wood (1e5 N/m, 300 N·s/m) with the simulator's 2.5 kg at Method 3's
/// default cruise speed, 0.12 m/s: 48.8 N.
fn wood_bound() -> f64 {
    impact_peak(2.5, 1e5, 300.0, haptimap::control::Method3Params::default().impact_speed)
}

/// The mean of `f` over a scene's seeds.
fn mean(rs: &[(String, u64, Outcome, MapMetrics)], scene: &str, f: impl Fn(&Outcome) -> f64) -> f64 {
    let v: Vec<f64> = rs.iter().filter(|r| r.0 == scene).map(|r| f(&r.2)).collect();
    v.iter().sum::<f64>() / v.len() as f64
}

#[test]
fn method3_completes_every_scene_at_a_nominal_quarter_metre_per_second() {
    let m3 = runs(Method::M3, 0.25);
    let m1 = runs(Method::M1, 0.125);
    let m2 = runs(Method::M2, 0.125);
    for (scene, seed, o, m) in &m3 {
        let name = format!("{scene} m3 0.25 s{seed}");
        assert!(o.completed, "{name}: {:?}", o.stop);
        // The peak is the impact at a wall ahead met at the cruise speed, plus at most 10% of
        // the drive that was pushing when it hit: under the 50 N abort level, never at it.
        assert!(o.force.max_n <= 1.1 * wood_bound(), "{name}: peak {} N", o.force.max_n);
        assert!(o.force.contact_fraction > 0.99, "{name}: in contact {}", o.force.contact_fraction);
        // The map: every corner, no false one, of the right kind.
        assert_eq!(m.corners_found, m.corners_true, "{name}: corners found");
        assert_eq!(m.corners_matched, m.corners_true, "{name}: corners matched");
        assert_eq!(m.kind_correct, m.corners_true, "{name}: kinds");
        let (hausdorff, angle) = match scene.as_str() {
            // The soft box dents 3.3 mm under 10 N (3e3 N/m): the map is the dented surface.
            "box" => (3.5, 1.5),
            _ => (1.0, 1.5),
        };
        assert!(m.hausdorff_mm <= hausdorff, "{name}: Hausdorff {} mm", m.hausdorff_mm);
        assert!(m.angle_error_deg_max <= angle, "{name}: corner angle error {}°", m.angle_error_deg_max);
    }
    for scene in ["stool", "triangle", "steps", "ramp", "cliff", "curve", "overhang", "box"] {
        for (other, rs) in [("m1", &m1), ("m2", &m2)] {
            let (t3, t) = (mean(&m3, scene, |o| o.sim_time), mean(rs, scene, |o| o.sim_time));
            let (e3, e) =
                (mean(&m3, scene, |o| o.force.rms_error_n), mean(rs, scene, |o| o.force.rms_error_n));
            let (p3, p) = (mean(&m3, scene, |o| o.force.max_n), mean(rs, scene, |o| o.force.max_n));
            assert!(e3 < e, "{scene}: RMS force error m3 {e3} N, {other} at 0.125 m/s {e} N");
            assert!(p3 < p, "{scene}: peak m3 {p3} N, {other} at 0.125 m/s {p} N");
            // Faster than Methods 1 and 2 at their speed limit, but for the box, whose long faces
            // are cruise-bound (0.12 m/s against 0.125): within 1% there.
            let slack = if scene == "box" { 1.01 } else { 1.0 };
            assert!(t3 < slack * t, "{scene}: m3 {t3} s, {other} at 0.125 m/s {t} s");
        }
    }
}

/// The first wall of the stool is met at the cruise speed: the measured peak is the analytic
/// peak of a 2.5 kg mass meeting a 1e5 N/m, 300 N·s/m contact (48.8 N at 0.12 m/s), give or
/// take the drive and the sampling: no reaction after the first touch takes it off.
#[test]
fn the_impact_at_a_wall_ahead_is_the_damped_spring_bound() {
    for seed in SEEDS {
        let cfg = config("stool", Method::M3, 0.25, seed);
        let o = haptimap::session::simulate(&cfg, &mut [], &mut Quiet).unwrap();
        let ratio = o.force.max_n / wood_bound();
        assert!((0.95..=1.1).contains(&ratio), "seed {seed}: peak {} N = {ratio} × the bound", o.force.max_n);
    }
    // And the bound at a nominal 0.25 m/s (102 N) is twice the abort level: no controller that
    // meets a wall at full speed finishes the stool.
    assert!(impact_peak(2.5, 1e5, 300.0, 0.25) > 2.0 * 50.0);
}

#[test]
fn replayed_method_3_commands_what_was_recorded() {
    let d = crate::harness::tempdir();
    let cfg = config("stool", Method::M3, 0.25, 1);
    let path = d.path().join("run.mcap");
    let mcap = haptimap::log::writer::McapLog::create(&path, &cfg.log_header(&MapParams::default())).unwrap();
    let run = Recorder::new(&cfg, MapParams::default(), Some(Box::new(mcap)), None)
        .run(&cfg, d.path(), "run", &mut [], &mut Quiet)
        .unwrap();
    assert!(run.outcome.completed, "{:?}", run.outcome.stop);
    run.outputs.commit().unwrap();
    let c = haptimap::session::replay::compare(&path).unwrap();
    assert_eq!(c.replayed, c.recorded, "the replay stops where the recording stopped");
    assert!(c.outcome.completed, "{:?}", c.outcome.stop);
    assert_eq!(c.max_setpoint_error, 0.0);
    assert_eq!(c.max_force_error, 0.0);
}
