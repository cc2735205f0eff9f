//! The robot interface's second implementation: a replay robot plays a recorded log's
//! observations back, a fresh controller answers them through `explore::run`, and its commands
//! match the ones recorded online, cycle for cycle.

use haptimap::config::RunConfig;
use haptimap::control::Method;
use haptimap::explore::Quiet;
use haptimap::log::writer::McapLog;
use haptimap::map::MapParams;
use haptimap::scene::builtin;
use haptimap::session::Recorder;
use haptimap::sim::NoisePreset;

fn record(cfg: &RunConfig, dir: &std::path::Path) -> std::path::PathBuf {
    let path = dir.join("run.mcap");
    let mcap = McapLog::create(&path, &cfg.log_header(&MapParams::default())).unwrap();
    let run = Recorder::new(cfg, MapParams::default(), Some(Box::new(mcap)), None)
        .run(cfg, dir, "run", &mut [], &mut Quiet)
        .unwrap();
    assert!(run.outcome.completed, "{:?}", run.outcome.stop);
    run.outputs.commit().unwrap();
    path
}

#[test]
fn replayed_method_1_commands_what_was_recorded_on_the_stool() {
    let d = crate::harness::tempdir();
    let cfg = RunConfig::new(builtin::stool(), Method::M1);
    let c = haptimap::session::replay::compare(&record(&cfg, d.path())).unwrap();
    assert!(c.recorded > 7000, "{} cycles", c.recorded);
    assert_eq!(c.replayed, c.recorded, "the replay stops where the recording stopped");
    assert!(
        c.outcome.completed,
        "the replayed run reaches the goal from the measurements: {:?}",
        c.outcome.stop
    );
    assert_eq!(c.max_setpoint_error, 0.0);
    assert_eq!(c.max_force_error, 0.0);
}

/// With dropouts the replay must age the wrench as the sensor did, or the stale-sensor check and
/// the filter would see something else.
#[test]
fn replayed_method_2_commands_what_was_recorded_through_dropouts() {
    let d = crate::harness::tempdir();
    let mut cfg = RunConfig::new(builtin::triangle(), Method::M2).with_noise(NoisePreset::Harsh);
    cfg.seed = 5;
    let c = haptimap::session::replay::compare(&record(&cfg, d.path())).unwrap();
    assert_eq!(c.replayed, c.recorded);
    assert_eq!(c.max_setpoint_error, 0.0);
    assert_eq!(c.max_force_error, 0.0);
}

/// The comparison can fail: a controller of another method answers otherwise.
#[test]
fn another_controller_answers_otherwise() {
    let d = crate::harness::tempdir();
    let mut cfg = RunConfig::new(builtin::stool(), Method::M1);
    let path = record(&cfg, d.path());
    // Rewrite the log's metadata to say Method 2, keeping its observations.
    let mut rec = haptimap::ingest::replay::read(&path).unwrap();
    assert_eq!(rec.observations.len(), rec.commands.len());
    cfg.control.method = Method::M2;
    rec.config = Some(serde_json::to_string(&cfg).unwrap());
    let first = rec.observations[0];
    let mut ctl =
        haptimap::control::build(&cfg.control, &cfg.tool, haptimap::robot::Plane::Xz, &first.pose).unwrap();
    use haptimap::control::Controller;
    let differs = rec.observations.iter().zip(&rec.commands).any(|(o, r)| {
        let a = ctl.step(o);
        (a.setpoint.translation.vector - r.setpoint.coords).norm() > 1e-6
    });
    assert!(differs, "Method 2 answered Method 1's observations exactly as Method 1 did");
}
