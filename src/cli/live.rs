//! `haptimap live`: explore a real surface with a real arm through ROS 2, and map it as it goes.

use super::Status;
use anyhow::Context;
use haptimap::control::{ControlParams, Method, MotionProfile, SafetyLimits};
use haptimap::live::bus::{Clock, WallClock};
use haptimap::live::dds::{domain_from_env, DdsBus};
use haptimap::live::{
    run as phases, CommandMode, LiveParams, LiveRobot, LiveRun, LiveTask, PoseSource, Topics,
};
use haptimap::log::writer::{McapLog, RunHeader, RunLog};
use haptimap::map::{MapParams, Mapper};
use haptimap::robot::{Plane, Tool, ToolShape};
use haptimap::session::Recorder;
use std::collections::BTreeMap;
use std::path::PathBuf;

/// Arguments of `haptimap live`.
#[derive(Debug, clap::Args)]
#[command(group = clap::ArgGroup::new("goal").args(["length", "goal_x"]).required(true))]
pub struct Args {
    /// Controller: m1 (superposition of motion and force), m2 (rotation of the control frame), or
    /// m3, ours (force-derived tangent, curvature feed-forward, speed adaptation).
    #[arg(long, value_enum, default_value_t = Method::M1)]
    method: Method,
    /// Desired normal force (N, 0.5 to 50).
    #[arg(long, default_value_t = 10.0, value_name = "N", value_parser = super::args::force, allow_negative_numbers = true)]
    force: f64,
    /// Speed along the surface (m/s, 0 < V ≤ 0.25).
    #[arg(long, default_value_t = 0.02, value_name = "M_PER_S", value_parser = super::args::speed, allow_negative_numbers = true)]
    speed: f64,
    /// The plane of motion in the fixed frame.
    #[arg(long, value_enum, default_value_t = Plane::Xz)]
    plane: Plane,
    /// The direction of motion: the plane's first axis, +x for xz and xy, +y for yz.
    #[arg(long, default_value = "+x", value_parser = direction, allow_hyphen_values = true)]
    direction: String,
    /// How far to go along the direction from where the tool touches (m, up to 10).
    #[arg(long, value_name = "M", value_parser = super::args::length)]
    length: Option<f64>,
    /// Where to stop along the direction, in the fixed frame (m).
    #[arg(long, value_name = "X", allow_negative_numbers = true, value_parser = super::args::coordinate)]
    goal_x: Option<f64>,
    /// Longest exploration (s, up to 3600).
    #[arg(long, default_value_t = 300.0, value_name = "S", value_parser = super::args::duration, allow_negative_numbers = true)]
    max_time: f64,
    /// A box the tool point must stay in, in the fixed frame (m); a target outside it is refused.
    #[arg(long, value_name = "X0,X1,Y0,Y1,Z0,Z1", value_parser = super::args::workspace, allow_hyphen_values = true)]
    workspace: Option<[f64; 6]>,
    /// The control rate (Hz, 50 to 1000).
    #[arg(long, default_value_t = 250.0, value_name = "HZ", value_parser = super::args::rate)]
    rate: f64,
    /// What the arm takes: the total wrench to apply, or a pose set-point plus a wrench.
    #[arg(long, value_enum, default_value_t = CommandMode::Wrench)]
    command: CommandMode,
    /// The arm's own Cartesian stiffness, for --command pose (N/m).
    #[arg(long, default_value_t = 2000.0, value_name = "N_PER_M", value_parser = super::args::stiffness)]
    stiffness: f64,
    /// The arm's own Cartesian damping, for --command pose (N·s/m).
    #[arg(long, default_value_t = 100.0, value_name = "NS_PER_M", value_parser = super::args::damping)]
    damping: f64,
    /// The force that aborts the run and retracts (N; default 5x --force).
    #[arg(long, value_name = "N", value_parser = super::args::abort_force)]
    abort_force: Option<f64>,
    /// The farthest the arm may be from where the commands should have taken it (m).
    #[arg(long, default_value_t = 0.02, value_name = "M", value_parser = super::args::tracking)]
    max_tracking_error: f64,
    /// The sensor's wrench topic (geometry_msgs/msg/WrenchStamped; its header's frame is the
    /// sensor frame).
    #[arg(long, default_value = "/ft_sensor_wrench", value_name = "TOPIC")]
    wrench_topic: String,
    /// The sensor frame's pose from a geometry_msgs/msg/PoseStamped topic instead of /tf.
    #[arg(long, value_name = "TOPIC", conflicts_with = "fixed_frame")]
    pose_topic: Option<String>,
    /// The fixed frame of the TF tree (default: the root of the sensor frame's tree).
    #[arg(long, value_name = "FRAME", value_parser = super::args::frame)]
    fixed_frame: Option<String>,
    /// Where the target wrench is published (geometry_msgs/msg/WrenchStamped).
    #[arg(long, default_value = "/target_wrench", value_name = "TOPIC")]
    target_wrench_topic: String,
    /// Where the target pose is published, for --command pose (geometry_msgs/msg/PoseStamped).
    #[arg(long, default_value = "/target_frame", value_name = "TOPIC")]
    target_pose_topic: String,
    /// The tool from a JSON file: {"shape": "roller"|"ball", "radius": M, "axis_offset": [X, Y, Z]}
    /// (the `tool` of a haptimap log's metadata); instead of the tool flags.
    #[arg(long, value_name = "FILE", conflicts_with_all = ["tool_shape", "roller_radius", "roller_offset"])]
    tool: Option<PathBuf>,
    /// The tool's shape.
    #[arg(long, value_enum, default_value_t = ToolShape::Roller)]
    tool_shape: ToolShape,
    /// The roller's (or ball's) radius (m).
    #[arg(long, default_value_t = 0.02, value_name = "M", value_parser = super::args::radius)]
    roller_radius: f64,
    /// The roller axis (ball centre) in the sensor frame (m).
    #[arg(long, default_value = "0,0,-0.1", value_name = "X,Y,Z", value_parser = super::args::offset, allow_hyphen_values = true)]
    roller_offset: [f64; 3],
    /// The mass below the sensor, for the mapper's inertia correction (kg).
    #[arg(long, default_value_t = 0.0, value_name = "KG", value_parser = super::args::tool_mass)]
    tool_mass: f64,
    /// How long to wait for the streams (s).
    #[arg(long, default_value_t = 5.0, value_name = "S", value_parser = super::args::duration)]
    wait: f64,
    /// Subscribe and report the streams (rates, frames, force level, pose); command nothing.
    #[arg(long)]
    dry_run: bool,
    /// Put the map, its plots, the metrics and the log in DIR (default: maps/ and logs/).
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// Write the log to PATH (default: logs/live-<method>.mcap, or in --out DIR).
    #[arg(long, value_name = "PATH", conflicts_with = "no_log")]
    log: Option<PathBuf>,
    /// Write no log.
    #[arg(long)]
    no_log: bool,
    /// Serve the run live to Foxglove over its WebSocket protocol on ADDR (default
    /// 127.0.0.1:8765): the log's channels as they are written.
    #[arg(long, value_name = "ADDR", num_args = 0..=1, default_missing_value = super::view::DEFAULT_ADDR, conflicts_with = "no_log")]
    view: Option<String>,
    /// No progress bar and no summary.
    #[arg(long, short)]
    quiet: bool,
}

/// `--direction`: the plane's first axis, the one direction implemented.
fn direction(s: &str) -> Result<String, String> {
    match s {
        "+x" | "x" | "+y" | "y" => Ok(s.to_string()),
        _ => Err(format!(
            "`{s}`: the direction of motion is the plane's first axis (+x for xz and xy, +y for yz); turn the plane with the fixed frame to go another way"
        )),
    }
}

impl Args {
    fn live_params(&self) -> LiveParams {
        LiveParams {
            rate_hz: self.rate,
            command: self.command,
            stiffness: self.stiffness,
            damping: self.damping,
            abort_force: self.abort_force.unwrap_or(5.0 * self.force),
            max_tracking_error: self.max_tracking_error,
            topics: Topics {
                wrench: self.wrench_topic.clone(),
                target_wrench: self.target_wrench_topic.clone(),
                target_pose: self.target_pose_topic.clone(),
            },
            pose: match &self.pose_topic {
                Some(t) => PoseSource::Topic(t.clone()),
                None => PoseSource::Tf { fixed: self.fixed_frame.clone() },
            },
            ..LiveParams::default()
        }
    }

    fn tool(&self) -> anyhow::Result<Tool> {
        let Some(path) = &self.tool else {
            let [x, y, z] = self.roller_offset;
            let v = haptimap::math::Vector3::new(x, y, z);
            return Ok(Tool { shape: self.tool_shape, radius: self.roller_radius, axis_offset: v });
        };
        let text = haptimap::input::read_text(path, 1 << 20)?;
        let tool: Tool = serde_json::from_str(haptimap::input::strip_bom(&text))
            .map_err(|e| anyhow::anyhow!("{}: not a tool: {e}", path.display()))?;
        tool.validate().map_err(|e| anyhow::anyhow!("{}: {e}", path.display()))?;
        Ok(tool)
    }

    fn task(&self) -> anyhow::Result<LiveTask> {
        let control = ControlParams {
            method: self.method,
            force: self.force,
            rate_hz: self.rate,
            profile: MotionProfile::constant(self.speed),
            safety: SafetyLimits::for_force(self.force),
            ..ControlParams::default()
        };
        control.validate()?;
        let mut t = LiveTask::new(control, self.length.unwrap_or(0.0));
        t.goal_x = self.goal_x;
        t.plane = self.plane;
        t.max_time = self.max_time;
        t.workspace = self.workspace;
        t.wait_s = self.wait;
        Ok(t)
    }
}

/// What the arm's side must be set to, said before anything moves.
fn robot_side(a: &Args) -> String {
    match a.command {
        CommandMode::Wrench => format!(
            "the arm must apply the wrench on {} (force at the sensor origin, in the fixed frame's axes) as a force controller does, gravity compensated, nothing else added",
            a.target_wrench_topic
        ),
        CommandMode::Pose => format!(
            "the arm must follow {} (the sensor frame's pose in the fixed frame) with its own Cartesian stiffness {} N/m and damping {} N·s/m, adding the wrench on {}",
            a.target_pose_topic, a.stiffness, a.damping, a.target_wrench_topic
        ),
    }
}

/// The `haptimap.run` metadata of a live run: what `haptimap map` needs to map its log.
fn metadata(a: &Args, tool: &Tool, map: &MapParams) -> BTreeMap<String, String> {
    use haptimap::log::writer::{topics, LOG_FORMAT, LOG_VERSION};
    let mut m = BTreeMap::new();
    let mut put = |k: &str, v: String| m.insert(k.to_string(), v);
    put("format", LOG_FORMAT.into());
    put("format_version", LOG_VERSION.to_string());
    put("haptimap_version", env!("CARGO_PKG_VERSION").into());
    put("method", a.method.as_str().into());
    put("control_rate_hz", a.rate.to_string());
    put("tool", serde_json::to_string(tool).expect("serialises"));
    put("map_params", serde_json::to_string(map).expect("serialises"));
    put("start_time_ns", haptimap::log::mcap_json::LOG_EPOCH_NS.to_string());
    put("wrench_topic", topics::WRENCH.into());
    put("pose_topic", topics::POSE.into());
    put("wrench_convention", "env-on-tool".into());
    put("wrench_frame", "sensor frame; its orientation is the pose's".into());
    put("plane", a.plane.as_str().into());
    put("robot_wrench_topic", a.wrench_topic.clone());
    put("robot_command", a.command.as_str().into());
    m
}

/// `--dry-run`: what the streams look like, for two seconds.
fn dry_run(robot: &mut LiveRobot, task: &LiveTask) -> anyhow::Result<Status> {
    let streams = phases::wait_for_streams(robot, task)?;
    let (mut n, mut sum, mut sum2) = (0.0, 0.0, 0.0);
    let mut last = robot.wrenches.count;
    let until = robot.now_ns() + 2_000_000_000;
    while robot.now_ns() < until {
        robot.wait()?;
        robot.pump()?;
        if robot.wrenches.count > last {
            last = robot.wrenches.count;
            let f = robot.raw_wrench().map_or(0.0, |w| w.force.norm());
            n += 1.0;
            sum += f;
            sum2 += f * f;
        }
    }
    let mean = sum / f64::max(n, 1.0);
    let sd = (sum2 / f64::max(n, 1.0) - mean * mean).max(0.0).sqrt();
    outln!(
        "wrench: {} at {:.1} Hz, frame `{}`",
        robot.params().topics.wrench,
        streams.wrench_hz,
        streams.sensor_frame
    );
    outln!("pose: {} at {:.1} Hz", streams.pose_from, streams.pose_hz);
    outln!("force: |F| {mean:.2} N (σ {sd:.3} N over {n} samples, not tared)");
    if let Some(p) = robot.pose() {
        let t = p.translation.vector;
        let (r, pi, y) = p.rotation.euler_angles();
        outln!(
            "pose of the sensor: ({:.4}, {:.4}, {:.4}) m, roll {:.1}°, pitch {:.1}°, yaw {:.1}°",
            t.x,
            t.y,
            t.z,
            r.to_degrees(),
            pi.to_degrees(),
            y.to_degrees()
        );
    }
    outln!(
        "refused: {} non-finite, {} out of order; nothing was commanded",
        robot.refused.non_finite,
        robot.refused.out_of_order
    );
    Ok(Status::Ok)
}

/// Runs the command.
pub fn run(a: Args) -> anyhow::Result<Status> {
    let task = a.task()?;
    let tool = a.tool()?;
    tool.validate().map_err(|e| super::usage(format!("the tool: {e}")))?;
    let domain = domain_from_env()?;
    let bus = DdsBus::new(domain, "live")?;
    let clock: Box<dyn Clock> = Box::new(WallClock::new());
    let mut robot = LiveRobot::new(Box::new(bus), clock, a.live_params(), tool)?;
    if !a.quiet {
        let pose = a.pose_topic.clone().unwrap_or_else(|| "/tf".into());
        errln!(
            "haptimap live: domain {domain}, waiting for {} and {pose} (up to {:.0} s)",
            a.wrench_topic,
            a.wait
        );
    }
    if a.dry_run {
        return dry_run(&mut robot, &task);
    }
    let (maps, logs) = match &a.out {
        Some(d) => (d.clone(), d.clone()),
        None => (PathBuf::from("maps"), PathBuf::from("logs")),
    };
    let stem = format!("live-{}", a.method.as_str());
    let map_params = MapParams { tool_mass: a.tool_mass, ..MapParams::default() };
    let log_path = a.log.clone().unwrap_or_else(|| logs.join(format!("{stem}.mcap")));
    let view = super::view::start(a.view.as_deref(), &stem, a.quiet)?;
    let (streams, tare, contact) = phases::prepare(&mut robot, &task)?;
    if !a.quiet {
        errln!(
            "  wrench {:.0} Hz in `{}`, pose {:.0} Hz from {}; {}",
            streams.wrench_hz,
            streams.sensor_frame,
            streams.pose_hz,
            streams.pose_from,
            robot_side(&a)
        );
    }
    if !a.quiet {
        let b = tare.bias;
        errln!(
            "  tared at rest: bias ({:.2}, {:.2}, {:.2}) N, ({:.3}, {:.3}, {:.3}) N·m (moved {:.2} mm, σ {:.3} N)",
            b.force.x, b.force.y, b.force.z, b.torque.x, b.torque.y, b.torque.z, tare.moved * 1e3, tare.force_sd
        );
    }
    if !a.quiet {
        let p = contact.translation.vector;
        errln!("  touched with the sensor at ({:.4}, {:.4}, {:.4}) m; exploring", p.x, p.y, p.z);
    }
    let mcap: Option<Box<dyn RunLog>> = if a.no_log {
        None
    } else {
        let header = RunHeader {
            metadata: metadata(&a, &tool, &map_params),
            tool,
            outlines: Vec::new(),
            start: format!(
                "live {} at {} m/s, {} N, {} command",
                a.method.as_str(),
                a.speed,
                a.force,
                a.command.as_str()
            ),
        };
        Some(Box::new(McapLog::create_tapped(&log_path, &header, view.as_ref().map(|v| v.tap()))?))
    };
    let rec = Recorder::for_tool(&tool, a.plane, map_params, mcap, None);
    let mut monitor =
        super::explore::Bar { bar: super::explore::progress(a.quiet, &stem), stop: super::stop_requested() };
    // The mapper and the log beside the loop, not in it (the log's compressed chunks would
    // cost the loop a millisecond every couple of hundred cycles).
    let mut beside = haptimap::record::threaded::Threaded::new(rec, "haptimap-record");
    let run = {
        let mut sinks: [&mut dyn haptimap::record::Sink; 1] = [&mut beside];
        phases::explore(&mut robot, &task, streams, tare, contact, &mut sinks, &mut monitor)
    };
    let (rec, recorded) = beside.into_inner();
    let run = run.context("the live run failed")?;
    recorded.context("the live run's map or log failed")?;
    if let Some(b) = &monitor.bar {
        b.finish_and_clear();
    }
    let status = write_outputs(&a, rec, &run, &maps, &stem);
    super::view::stop(view, a.quiet);
    status
}

/// The map's files, the metrics and the log, put in place; the summary.
fn write_outputs(
    a: &Args,
    mut rec: Recorder,
    run: &LiveRun,
    maps: &std::path::Path,
    stem: &str,
) -> anyhow::Result<Status> {
    let source = haptimap::map::Source {
        kind: "live".into(),
        scene: None,
        log: None,
        method: Some(a.method.as_str().into()),
        settings: serde_json::json!({
            "speed": a.speed, "force": a.force, "rate_hz": a.rate, "command": a.command.as_str(),
            "plane": a.plane.as_str(), "wrench_topic": a.wrench_topic,
        }),
    };
    let trace = rec.trace.finish(source.clone());
    let map = rec.map.finish(source);
    let mut files = std::mem::take(&mut rec.logs);
    haptimap::export::stage_run_outputs(&mut files, maps, stem, &map, None, &trace, a.force)?;
    let metrics = serde_json::json!({
        "format": "haptimap.live-metrics",
        "version": 1,
        "completed": run.abort_reason().is_none(),
        "abort_reason": run.abort_reason(),
        "time_s": run.outcome.sim_time,
        "cycles": run.outcome.cycles,
        "force": run.outcome.force,
        "corners": map.discontinuities.len(),
        "path_length_m": map.polyline.windows(2).map(|w| (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1])).sum::<f64>(),
        "streams": { "wrench_hz": run.streams.wrench_hz, "pose_hz": run.streams.pose_hz, "sensor_frame": run.streams.sensor_frame, "pose_from": run.streams.pose_from },
        "max_tracking_error_m": run.max_tracking_error,
    });
    files.write(
        &maps.join(format!("{stem}.metrics.json")),
        (serde_json::to_string_pretty(&metrics)? + "\n").as_bytes(),
    )?;
    let written = files.commit()?;
    if !a.quiet {
        let o = &run.outcome;
        let status = run.abort_reason().map_or("completed".to_string(), |r| format!("NOT completed: {r}"));
        outln!("{stem}: {status}");
        outln!("  explored {:.2} s, {} cycles; force: desired {:.1} N, RMS error {:.2} N, max {:.1} N; tracking error ≤ {:.1} mm",
            o.sim_time, o.cycles, o.force.desired_n, o.force.rms_error_n, o.force.max_n, run.max_tracking_error * 1e3);
        super::print_map(&map, None, "")?;
        for n in &run.notes {
            outln!("  note: {n}");
        }
        for p in &written {
            outln!("  wrote {}", p.display());
        }
    }
    if let Some(r) = run.abort_reason() {
        errln!("haptimap: {stem} did not reach its goal: {r} (its outputs are written)");
        return Ok(Status::NotCompleted);
    }
    Ok(Status::Ok)
}
