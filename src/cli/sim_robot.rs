//! `haptimap sim-robot`: the simulator served as a ROS 2 robot, in real time, so that `live`
//! can be tried without an arm.

use super::Status;
use haptimap::live::bus::{Clock, WallClock};
use haptimap::live::dds::{domain_from_env, DdsBus};
use haptimap::live::sim_robot::{frames, ServeParams, SimRobot};
use haptimap::live::{CommandMode, Topics};
use haptimap::robot::Tool;
use haptimap::sim::NoisePreset;
use std::sync::atomic::Ordering;

/// Arguments of `haptimap sim-robot`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Built-in scene (stool, triangle, box) or a scene JSON file.
    #[arg(long, default_value = "stool")]
    scene: String,
    /// What the served arm takes: a target wrench (a force controller) or a target pose plus a
    /// wrench (a compliance controller).
    #[arg(long, value_enum, default_value_t = CommandMode::Wrench)]
    command: CommandMode,
    /// The arm's rate: targets read and state published (Hz, 50 to 1000).
    #[arg(long, default_value_t = 250.0, value_name = "HZ", value_parser = super::args::rate)]
    rate: f64,
    /// The arm's apparent mass with the tool (kg).
    #[arg(long, default_value_t = 2.5, value_name = "KG", value_parser = super::args::mass)]
    mass: f64,
    /// The damping a force-controlled arm keeps (N·s/m).
    #[arg(long, default_value_t = 10.0, value_name = "NS_PER_M", value_parser = super::args::damping)]
    residual_damping: f64,
    /// The arm's own Cartesian stiffness in pose mode (N/m).
    #[arg(long, default_value_t = 2000.0, value_name = "N_PER_M", value_parser = super::args::stiffness)]
    stiffness: f64,
    /// The arm's own Cartesian damping in pose mode (N·s/m).
    #[arg(long, default_value_t = 100.0, value_name = "NS_PER_M", value_parser = super::args::damping)]
    damping: f64,
    /// How far above the surface the tool starts (m).
    #[arg(long, default_value_t = 0.02, value_name = "M", value_parser = super::args::clearance)]
    clearance: f64,
    /// Sensor model preset.
    #[arg(long, value_enum, default_value_t = NoisePreset::None)]
    noise: NoisePreset,
    /// Seed of the sensor noise.
    #[arg(long, default_value_t = 0, value_parser = super::args::seed, allow_negative_numbers = true)]
    seed: u64,
    /// The wrench topic it publishes.
    #[arg(long, default_value = "/ft_sensor_wrench", value_name = "TOPIC")]
    wrench_topic: String,
    /// Also publish the sensor frame's pose as a PoseStamped on TOPIC.
    #[arg(long, value_name = "TOPIC")]
    pose_topic: Option<String>,
    /// The target wrench topic it takes.
    #[arg(long, default_value = "/target_wrench", value_name = "TOPIC")]
    target_wrench_topic: String,
    /// The target pose topic it takes in pose mode.
    #[arg(long, default_value = "/target_frame", value_name = "TOPIC")]
    target_pose_topic: String,
    /// Serve for S seconds, then stop (default: until Ctrl-C).
    #[arg(long, value_name = "S", value_parser = super::args::duration)]
    duration: Option<f64>,
    /// Say nothing.
    #[arg(long, short)]
    quiet: bool,
}

/// Runs the command.
pub fn run(a: Args) -> anyhow::Result<Status> {
    let scene = haptimap::scene3d::resolve_2d(&a.scene)?;
    let domain = domain_from_env()?;
    let bus = DdsBus::new(domain, "sim_robot")?;
    let p = ServeParams {
        rate_hz: a.rate,
        command: a.command,
        mass: a.mass,
        residual_damping: a.residual_damping,
        stiffness: a.stiffness,
        damping: a.damping,
        clearance: a.clearance,
        noise: a.noise,
        seed: a.seed,
        topics: Topics {
            wrench: a.wrench_topic.clone(),
            target_wrench: a.target_wrench_topic.clone(),
            target_pose: a.target_pose_topic.clone(),
        },
        pose_topic: a.pose_topic.clone(),
    };
    let mut robot = SimRobot::new(&scene, &Tool::default(), p, Box::new(bus))?;
    if !a.quiet {
        let takes = match a.command {
            CommandMode::Wrench => a.target_wrench_topic.clone(),
            CommandMode::Pose => format!("{} and {}", a.target_pose_topic, a.target_wrench_topic),
        };
        errln!(
            "haptimap sim-robot: `{}` on domain {domain} at {} Hz: publishing {} (frame {}), /tf ({} → {} → {} → {}){}; taking {takes}",
            scene.name,
            a.rate,
            a.wrench_topic,
            frames::SENSOR,
            frames::WORLD,
            frames::BASE,
            frames::FLANGE,
            frames::SENSOR,
            a.pose_topic.as_ref().map(|t| format!(", {t}")).unwrap_or_default()
        );
        errln!(
            "  the tool starts {:.0} mm above the table at x = {:.3} m; Ctrl-C stops",
            a.clearance * 1e3,
            scene.start_x
        );
    }
    let stop = super::stop_requested();
    let mut clock = WallClock::new();
    let period = robot.period_ns();
    let end = a.duration.map(|d| (d * 1e9) as i64);
    robot.publish_state(clock.ros_time_ns())?;
    let mut next = clock.now_ns() + period;
    while !stop.load(Ordering::Relaxed) && end.is_none_or(|e| next <= e) {
        clock.sleep_until(next)?;
        robot.step(clock.ros_time_ns())?;
        next += period;
        // A loop that fell behind by more than a period starts afresh from now.
        let now = clock.now_ns();
        if next < now {
            next = now + period;
        }
    }
    Ok(Status::Ok)
}
