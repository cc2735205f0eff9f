//! `haptimap map`: offline mapping of a recorded log (haptimap's own MCAP logs, ROS 2 bags).

use super::Status;
use haptimap::eval::{self, MapMetrics, Truth};
use haptimap::ingest::{self, Given, LogOptions, LogSummary, Tare, WrenchSign};
use haptimap::log::report;
use haptimap::map::{MapBuilder, Mapper};
use haptimap::plot::trace::ForceTracer;
use haptimap::robot::Plane;
use serde::Serialize;
use std::path::PathBuf;

/// Arguments of `haptimap map`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The log: a haptimap MCAP log, a ROS 2 bag in MCAP storage, or a rosbag2 bag folder (its
    /// metadata.yaml and split files).
    #[arg(value_name = "LOG")]
    log: PathBuf,
    /// Put the map, its SVG and the plots in DIR.
    #[arg(long, value_name = "DIR", default_value = "maps")]
    out: PathBuf,
    /// Write the map's metrics against the ground truth to FILE (needs a known truth).
    #[arg(long, value_name = "FILE")]
    metrics_json: Option<PathBuf>,
    /// Ground truth: a scene file, or a truth file with traversed_profile_xz and corners
    /// (for haptimap's own logs the scene is in the log).
    #[arg(long, value_name = "FILE")]
    truth: Option<PathBuf>,
    /// Topic of the wrench (default: the channel with a wrench type).
    #[arg(long, value_name = "TOPIC")]
    wrench_topic: Option<String>,
    /// Topic of the sensor pose: a PoseStamped topic, or /tf (default: the TF tree when it holds
    /// the wrench's frame, else the PoseStamped topic).
    #[arg(long, value_name = "TOPIC")]
    pose_topic: Option<String>,
    /// The fixed frame of the TF tree (default: the root of the sensor frame's tree).
    #[arg(long, value_name = "FRAME", value_parser = super::args::frame)]
    fixed_frame: Option<String>,
    /// The sensor frame (default: the wrench messages' header.frame_id).
    #[arg(long, value_name = "FRAME", value_parser = super::args::frame)]
    sensor_frame: Option<String>,
    /// The fixed and the sensor frame at once: --fixed-frame PARENT --sensor-frame CHILD.
    #[arg(long, value_name = "PARENT:CHILD", value_parser = super::args::frames)]
    tf_frames: Option<(String, String)>,
    /// Roller radius (m, 0.001 to 0.5) (default: the log's, else 0.02).
    #[arg(long, value_name = "M", value_parser = super::args::radius, allow_negative_numbers = true)]
    roller_radius: Option<f64>,
    /// Roller axis in the sensor frame (m; each within ±2, at least 5 mm from the sensor), or
    /// auto: from the torques, τ = a × F (default: the log's, else auto). An offset the torques
    /// contradict is refused.
    #[arg(long, value_name = "X,Y,Z|auto", value_parser = super::args::offset_or_auto, allow_hyphen_values = true)]
    roller_offset: Option<Given<[f64; 3]>>,
    /// Sign convention of the logged wrench, or auto: from the first press, which pushes the tool
    /// up (default: the log's, else auto). A sign the first press contradicts is refused.
    #[arg(long, value_name = "SIGN", value_enum)]
    wrench_sign: Option<SignArg>,
    /// Map with the given --roller-offset and --wrench-sign even when the data contradict them.
    #[arg(long)]
    trust_flags: bool,
    /// The world plane of the motion.
    #[arg(long, value_enum)]
    plane: Option<Plane>,
    /// The sensor's bias: auto (the mean of the no-contact stretch before the first press), off,
    /// or the mean of the first S seconds (up to 60; shorter than the log) (default: off for
    /// haptimap's logs, else auto).
    #[arg(long, value_name = "auto|off|S", value_parser = super::args::tare, allow_negative_numbers = true)]
    tare: Option<Tare>,
    /// Mass below the sensor, whose gravity and inertia are removed before mapping (kg, 0 to
    /// 100) (default: the bag folder's custom_data, else none).
    #[arg(long, value_name = "KG", value_parser = super::args::tool_mass, allow_negative_numbers = true)]
    tool_mass: Option<f64>,
    /// Centre of mass of that mass in the sensor frame (m, each within ±2) (default: the roller
    /// axis).
    #[arg(long, value_name = "X,Y,Z", value_parser = super::args::point, allow_hyphen_values = true, requires = "tool_mass")]
    tool_com: Option<[f64; 3]>,
    /// First-order low-pass on the wrench at HZ before mapping (0.1 to 1000 Hz, below half the
    /// log's sample rate).
    #[arg(long, value_name = "HZ", value_parser = super::args::lowpass, allow_negative_numbers = true)]
    lowpass: Option<f64>,
    /// The desired force drawn in the force profile (N, 0.5 to 50) (default: the log's, else 10).
    #[arg(long, value_name = "N", value_parser = super::args::force, allow_negative_numbers = true)]
    force: Option<f64>,
    /// The largest MCAP chunk read, compressed or not (MiB, 1 to 4096; default 16): larger
    /// ones are skipped as damage, so a hostile file cannot make the reader allocate what it
    /// claims.
    #[arg(long, value_name = "MIB", value_parser = super::args::chunk_mib, allow_negative_numbers = true)]
    max_chunk_mib: Option<u64>,
    /// No summary.
    #[arg(long, short)]
    quiet: bool,
}

/// `--wrench-sign`: a convention, or auto.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
enum SignArg {
    /// From the first press, which pushes the tool up.
    Auto,
    /// The wrench the environment exerts on the tool (haptimap's convention).
    EnvOnTool,
    /// The wrench the tool exerts on the environment (many sensors' convention).
    ToolOnEnv,
}

impl Args {
    fn options(&self) -> LogOptions {
        LogOptions {
            wrench_topic: self.wrench_topic.clone(),
            pose_topic: self.pose_topic.clone(),
            tf_frames: self.tf_frames.clone(),
            fixed_frame: self.fixed_frame.clone(),
            sensor_frame: self.sensor_frame.clone(),
            roller_radius: self.roller_radius,
            roller_offset: self.roller_offset,
            wrench_sign: self.wrench_sign.map(|s| match s {
                SignArg::Auto => Given::Auto,
                SignArg::EnvOnTool => Given::Value(WrenchSign::EnvOnTool),
                SignArg::ToolOnEnv => Given::Value(WrenchSign::ToolOnEnv),
            }),
            plane: self.plane,
            tare: self.tare,
            lowpass: self.lowpass,
            tool_mass: self.tool_mass,
            tool_com: self.tool_com,
            trust_flags: self.trust_flags,
            read: haptimap::log::reader::ReadOptions {
                max_chunk: self.max_chunk_mib.unwrap_or(haptimap::log::reader::DEFAULT_MAX_CHUNK),
            },
        }
    }
}

/// The metrics JSON of an offline map.
#[derive(Debug, Serialize)]
struct LogMetrics {
    log: String,
    scene: Option<String>,
    method: Option<String>,
    samples: u64,
    messages: u64,
    messages_lost: u64,
    bytes_lost: u64,
    map: MapMetrics,
}

/// What the data said of the geometry, one line each.
fn print_calibration(s: &LogSummary) -> anyhow::Result<()> {
    let c = &s.calibration;
    let v = |a: &[f64; 3]| format!("({}) m", haptimap::ingest::calibrate::metres(&(*a).into(), ", "));
    if let Some(b) = &c.bias {
        outln!(
            "  bias removed ({}): force ({:.3}, {:.3}, {:.3}) N, torque ({:.4}, {:.4}, {:.4}) N·m{}",
            c.tare,
            b[0],
            b[1],
            b[2],
            b[3],
            b[4],
            b[5],
            c.no_contact_s.map(|t| format!(", from the {t:.2} s before the first press")).unwrap_or_default()
        );
    }
    if let Some(e) = c.sign_estimate {
        outln!(
            "  wrench sign: {} (the first press, at {:.3} s, says {e}{})",
            c.sign_used,
            c.first_press_s.unwrap_or(0.0),
            match c.sign_by {
                Some("up") => ": it pushes the tool up",
                Some("approach") => ": it pushes against the approach",
                _ => "",
            }
        );
    }
    match (&c.lever_arm, c.residual_nm) {
        (Some(a), Some(r)) => outln!(
            "  roller axis: {} in the sensor frame ({}); the torques say {} (residual {:.4} N·m over {} contact samples)",
            v(&c.offset_used),
            match c.offset_from {
                "torques" => "estimated",
                "flag" => "--roller-offset",
                _ => "the log's",
            },
            v(a),
            r,
            c.contact_samples
        ),
        _ => outln!("  roller axis: {} in the sensor frame", v(&c.offset_used)),
    }
    if let Some(p) = &c.payload {
        outln!("  payload removed: {} kg at ({:.3}, {:.3}, {:.3}) m", p.mass, p.com[0], p.com[1], p.com[2]);
    }
    for n in &c.notes {
        outln!("  note: {n}");
    }
    if s.outside_poses > 0 {
        outln!(
            "  note: {} wrench messages lie before the first pose or after the last: not mapped",
            s.outside_poses
        );
    }
    Ok(())
}

/// Refuses a file of another kind than a log (a map, a scene, a picture), named for what it is
/// with the command that takes it, before anything else is said of it.
pub fn expect_log(path: &std::path::Path) -> anyhow::Result<()> {
    use haptimap::input::kind::{expect, FileKind};
    let logs =
        [FileKind::Mcap, FileKind::BagFolder, FileKind::Directory, FileKind::Sqlite, FileKind::Ros1Bag];
    Ok(expect(path, &logs, "a log (an MCAP file, or a rosbag2 bag folder)")?)
}

/// Refuses outputs that would overwrite each other or an input (the log, the truth file), with
/// `outputs` the command's own files besides --metrics-json.
fn check_outputs(a: &Args, outputs: Vec<PathBuf>) -> anyhow::Result<()> {
    let mut outputs: Vec<(String, PathBuf)> =
        outputs.into_iter().map(|p| (format!("output {}", p.display()), p)).collect();
    if let Some(p) = &a.metrics_json {
        outputs.push(("--metrics-json".into(), p.clone()));
    }
    let named: Vec<(&str, &std::path::Path)> =
        outputs.iter().map(|(w, p)| (w.as_str(), p.as_path())).collect();
    let mut inputs: Vec<(&str, &std::path::Path)> = vec![("input log", a.log.as_path())];
    if let Some(t) = &a.truth {
        inputs.push(("--truth file", t.as_path()));
    }
    haptimap::output::check_collisions(&named, &inputs).map_err(|e| super::usage(e.to_string()))
}

/// Why nothing of the log could be mapped: the counts of what was refused, the decoders'
/// errors, the damage.
fn nothing_mapped(a: &Args, summary: &LogSummary) -> anyhow::Error {
    let mut why = vec![format!(
        "{} wrench messages did not decode, {} had non-finite values, {} had values out of range, {} went back in time or repeated a stamp, {} had no pose",
        summary.undecodable, summary.non_finite, summary.out_of_range, summary.backwards, summary.unpaired
    )];
    why.extend(summary.decode_errors_said());
    why.extend(report::damage_said(&summary.read));
    anyhow::anyhow!("{}: nothing could be mapped: {}", a.log.display(), why.join("; "))
}

/// What was lost or skipped, one clause each (empty when nothing was).
fn lost_said(summary: &LogSummary) -> Vec<String> {
    let mut what = report::damage_parts(&summary.read);
    for (n, label) in [
        (summary.undecodable, "messages did not decode"),
        (summary.non_finite, "messages had NaN or infinite values"),
        (summary.backwards, "messages went back in time or repeated a stamp"),
        (summary.unpaired, "wrench messages had no pose"),
        (summary.other_frame, "wrench messages named another frame than the sensor's"),
        (summary.out_of_range, "messages had values out of any range"),
    ] {
        if n > 0 {
            what.push(format!("{n} {label}"));
        }
    }
    what.extend(summary.decode_errors_said());
    for s in &summary.refused_settings {
        what.push(format!("the metadata setting `{}` was refused ({})", s.key, s.instead));
    }
    what
}

/// The metrics file of `map` against the truth, staged into `files`.
fn stage_metrics(
    a: &Args,
    summary: &LogSummary,
    map: &haptimap::map::ContourMap,
    metrics: Option<MapMetrics>,
    files: &mut haptimap::output::Batch,
) -> anyhow::Result<()> {
    let Some(p) = &a.metrics_json else { return Ok(()) };
    let Some(m) = metrics else {
        anyhow::bail!(
            "--metrics-json needs a ground truth: this log names no built-in scene; give --truth FILE"
        );
    };
    let out = LogMetrics {
        log: a.log.display().to_string(),
        scene: map.source.scene.clone(),
        method: map.source.method.clone(),
        samples: summary.samples,
        messages: summary.read.messages,
        messages_lost: summary.read.messages_lost,
        bytes_lost: summary.read.bytes_lost,
        map: m,
    };
    if !m.is_finite() {
        return Err(haptimap::Error::NonFinite { path: p.clone(), what: format!("figure in {m:?}") }.into());
    }
    files.write(p, (serde_json::to_string_pretty(&out)? + "\n").as_bytes())?;
    Ok(())
}

/// The summary of a mapped log: what it is and where its streams came from, the calibration,
/// the map, the files written.
fn print_summary(
    a: &Args,
    summary: &LogSummary,
    map: &haptimap::map::ContourMap,
    metrics: Option<&MapMetrics>,
    written: &[PathBuf],
) -> anyhow::Result<()> {
    let r = &summary.read;
    outln!(
        "{}{}: {} messages, {} samples ({} on {}, pose on {}{})",
        a.log.display(),
        match r.files {
            0 => String::new(),
            1 => " (bag folder, 1 file)".into(),
            n => format!(" (bag folder, {n} files)"),
        },
        r.messages,
        summary.samples,
        if summary.own { "haptimap log" } else { "wrench" },
        summary.wrench_topic.as_deref().unwrap_or("?"),
        summary.pose_topic.as_deref().unwrap_or("?"),
        summary.tf_chain.as_deref().map(|c| format!(": {c}")).unwrap_or_default()
    );
    if let Some(n) = report::unknown_records_said(r) {
        outln!("  {n}");
    }
    print_calibration(summary)?;
    super::print_map(map, metrics, "the truth")?;
    for p in written {
        outln!("  wrote {}", p.display());
    }
    Ok(())
}

/// Runs the command.
pub fn run(a: Args) -> anyhow::Result<Status> {
    expect_log(&a.log)?;
    if a.log.is_file() && haptimap::scan::offline::is_scan_log(&a.log)? {
        return run_scan(a);
    }
    let opts = a.options();
    let stem = a.log.file_stem().and_then(|s| s.to_str()).unwrap_or("log").to_string();
    check_outputs(&a, haptimap::export::run_output_paths(&a.out, &stem))?;
    let mapper = |info: &LogSummary| {
        (MapBuilder::new(&info.tool, info.plane, ingest::own_map_params(info)), ForceTracer::new(info.plane))
    };
    let (mut summary, mapper) = ingest::map_log(&a.log, &opts, mapper)?;
    let Some(mapper) = mapper else { return Err(nothing_mapped(&a, &summary)) };
    let run = haptimap::session::logged_config(&mut summary);
    let run = run.as_ref();
    let (map, trace) = mapper.finish(summary.map_source(&a.log, &opts));
    let truth = match (&a.truth, run) {
        (Some(p), _) => Some(Truth::load(p)?),
        (None, Some(r)) => Some(Truth::of_scene(&r.scene)),
        _ => None,
    };
    let desired = a.force.or(run.map(|r| r.control.force)).unwrap_or(10.0);
    let mut files = haptimap::output::Batch::new();
    let truth_points = truth.as_ref().map(|t| t.points.as_slice());
    haptimap::export::stage_run_outputs(&mut files, &a.out, &stem, &map, truth_points, &trace, desired)?;
    let metrics = truth.as_ref().map(|t| eval::evaluate(&map, &t.points, &t.corners));
    stage_metrics(&a, &summary, &map, metrics, &mut files)?;
    let written = files.commit()?;
    if !a.quiet {
        print_summary(&a, &summary, &map, metrics.as_ref(), &written)?;
    }
    let lost = lost_said(&summary);
    if !lost.is_empty() {
        errln!("warning: data lost or skipped: {}", lost.join(", "));
        for w in &summary.read.warnings {
            errln!("warning: {w}");
        }
    }
    Ok(if lost.is_empty() { Status::Ok } else { Status::DataLost })
}

/// `map` on a scan's log: the same map3d as the scan made online (apart from `source`), its
/// plots, and its metrics against the scene when the scene is known (`--truth SCENE3D.json`, or
/// the built-in scene the log names).
fn run_scan(a: Args) -> anyhow::Result<Status> {
    use haptimap::scan::offline;
    let stem = a.log.file_stem().and_then(|s| s.to_str()).unwrap_or("scan").to_string();
    check_outputs(&a, super::scan::output_paths(&a.out, &stem))?;
    let wall = std::time::Instant::now();
    let run = offline::map_scan_log(&a.log)?;
    let wall = wall.elapsed().as_secs_f64();
    let scene = match &a.truth {
        Some(p) => Some(haptimap::scene3d::Scene3d::load(p)?),
        None => run.map.source.scene.as_deref().and_then(haptimap::scene3d::builtin3d::by_name),
    };
    let mut files = haptimap::output::Batch::new();
    haptimap::scan::outputs::stage(&mut files, &a.out, &stem, &run.map)?;
    let metrics = scene.as_ref().map(|s| {
        let spacing = match run.map.sweeps.as_slice() {
            [a, b, ..] => b.y - a.y,
            _ => 0.01,
        };
        haptimap::map3d::eval::evaluate(&run.map, &s.truth(), spacing, run.map.tool.radius)
    });
    if let (Some(p), Some(m)) = (&a.metrics_json, &metrics) {
        let mut text =
            serde_json::to_string_pretty(&serde_json::json!({ "map3d": m })).expect("metrics serialise");
        text.push('\n');
        files.write(p, text.as_bytes())?;
    } else if a.metrics_json.is_some() {
        anyhow::bail!("--metrics-json needs the scene: give it with --truth SCENE3D.json");
    }
    let written = files.commit()?;
    let lost = !run.report.is_clean() || run.bad_messages > 0;
    if !a.quiet {
        outln!(
            "{}: {} sweeps, {} samples mapped in {:.2} s ({:.2} M samples/s), {} edges",
            a.log.display(),
            run.map.sweeps.len(),
            run.samples,
            wall,
            run.samples as f64 / wall.max(1e-9) / 1e6,
            run.map.edges.len()
        );
        if let Some(d) = report::damage_said(&run.report) {
            outln!("  {d}");
        }
        if run.bad_messages > 0 {
            outln!("  {} messages skipped: they did not decode or held non-finite numbers", run.bad_messages);
        }
        if let Some(m) = &metrics {
            outln!(
                "  against the scene: cloud error p95 {:.3} mm, height map p95 {:.3} mm, creases {}/{} matched, {} false",
                m.cloud_error_mm.p95,
                m.heightmap_error_mm.p95,
                m.creases.matched,
                m.creases.truth,
                m.creases.false_edges
            );
        }
        for p in written {
            outln!("  wrote {}", p.display());
        }
    }
    Ok(if lost { Status::DataLost } else { Status::Ok })
}
