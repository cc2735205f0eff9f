//! `haptimap explore`: one simulated exploration run, its outputs and a summary.

use super::Status;
use anyhow::Context;
use haptimap::config::{RunConfig, RunSettings};
use haptimap::control::{M1Direction, Method, ProfileKind};
use haptimap::explore::Monitor;
use haptimap::log::ros2_log::Ros2Log;
use haptimap::log::writer::RunLog;
use haptimap::log::{csv::CsvSink, writer::McapLog};
use haptimap::session::RunMetrics;

/// The format of a run's log.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum LogFormat {
    /// An MCAP log for Foxglove: JSON messages with Foxglove's schemas.
    Foxglove,
    /// A ROS 2 bag folder: metadata.yaml and an MCAP file of CDR messages.
    Ros2,
}
use haptimap::session::Recorder;
use haptimap::sim::NoisePreset;
use indicatif::{ProgressBar, ProgressStyle};
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};

/// Arguments of `haptimap explore`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Built-in scene (stool, triangle, box) or a scene JSON file.
    #[arg(long, default_value = "stool")]
    scene: String,
    /// Controller: m1 (superposition of motion and force), m2 (rotation of the control frame), or
    /// m3, ours (force-derived tangent, curvature feed-forward, speed adaptation).
    #[arg(long, value_enum, default_value_t = Method::M1)]
    method: Method,
    /// Seed of every random stream (sensor noise).
    #[arg(long, default_value_t = 0, value_parser = super::args::seed, allow_negative_numbers = true)]
    seed: u64,
    /// Speed along the surface (m/s, 0 < V ≤ 0.25, the set-point speed limit).
    #[arg(long, default_value_t = 0.02, value_name = "M_PER_S", value_parser = super::args::speed, allow_negative_numbers = true)]
    speed: f64,
    /// Desired normal force (N, 0.5 to 50).
    #[arg(long, default_value_t = 10.0, value_name = "N", value_parser = super::args::force, allow_negative_numbers = true)]
    force: f64,
    /// Sensor model preset.
    #[arg(long, value_enum, default_value_t = NoisePreset::None)]
    noise: NoisePreset,
    /// Longest simulated time (s, up to 3600).
    #[arg(long, default_value_t = 300.0, value_name = "S", value_parser = super::args::duration, allow_negative_numbers = true)]
    max_time: f64,
    /// Motion profile: constant speed with a smooth start, or the paper's eq. (2) sinusoid.
    #[arg(long, value_enum, default_value_t = ProfileKind::Constant)]
    profile: ProfileKind,
    /// The sine profile's positive half-wave, the time it moves forward (s, up to 3600).
    #[arg(long, default_value_t = 300.0, value_name = "S", value_parser = super::args::duration, allow_negative_numbers = true)]
    sine_duration: f64,
    /// Method 1's direction law: the paper's eq. (4), or ours (tangent of the force normal).
    #[arg(long, value_enum, default_value_t = M1Direction::Paper)]
    m1_direction: M1Direction,
    /// Put every output of the run in DIR (default: logs in logs/, maps in maps/).
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// Write the log to PATH (default: logs/<scene>-<method>.mcap, or the bag folder
    /// logs/<scene>-<method>/ with --log-format ros2; in --out DIR if given).
    #[arg(long, value_name = "PATH", conflicts_with = "no_log")]
    log: Option<PathBuf>,
    /// The log's format: an MCAP log for Foxglove (JSON messages, haptimap's topics), or a ROS 2
    /// bag folder (MCAP storage, CDR: WrenchStamped, TF, the map as a Path, corners as markers).
    #[arg(long, value_enum, default_value_t = LogFormat::Foxglove, conflicts_with = "no_log")]
    log_format: LogFormat,
    /// Write no logs (neither MCAP nor CSV).
    #[arg(long)]
    no_log: bool,
    /// Write the run's metrics as JSON to FILE.
    #[arg(long, value_name = "FILE")]
    metrics_json: Option<PathBuf>,
    /// Serve the run live to Foxglove over its WebSocket protocol on ADDR (default
    /// 127.0.0.1:8765): the log's channels as they are written.
    #[arg(long, value_name = "ADDR", num_args = 0..=1, default_missing_value = super::view::DEFAULT_ADDR, conflicts_with = "no_log")]
    view: Option<String>,
    /// Pace the run to FACTOR times real time (default 1) so that a person can watch it.
    #[arg(long, value_name = "FACTOR", num_args = 0..=1, default_missing_value = "1", value_parser = super::args::realtime)]
    realtime: Option<f64>,
    /// No progress bar and no summary.
    #[arg(long, short)]
    quiet: bool,
}

impl Args {
    fn config(&self) -> anyhow::Result<RunConfig> {
        let scene = haptimap::scene3d::resolve_2d(&self.scene)?;
        let settings = RunSettings {
            method: self.method,
            seed: self.seed,
            speed: self.speed,
            force: self.force,
            noise: self.noise,
            max_time: self.max_time,
            profile: self.profile,
            sine_duration: self.sine_duration,
            m1_direction: self.m1_direction,
        };
        Ok(settings.config(scene)?)
    }
}

/// Where a run's outputs go.
pub struct Outputs {
    /// Directory of logs.
    pub logs: PathBuf,
    /// Directory of maps.
    pub maps: PathBuf,
}

impl Outputs {
    /// `--out DIR` or the defaults `logs/` and `maps/`.
    pub fn new(out: Option<&PathBuf>) -> Self {
        match out {
            Some(d) => Outputs { logs: d.clone(), maps: d.clone() },
            None => Outputs { logs: "logs".into(), maps: "maps".into() },
        }
    }
}

/// The progress bar of a run, and the flag Ctrl-C sets: a run's [`Monitor`].
pub(super) struct Bar {
    pub(super) bar: Option<ProgressBar>,
    pub(super) stop: &'static AtomicBool,
}

impl Monitor for Bar {
    fn progress(&mut self, t: f64, fraction: f64) {
        if let Some(b) = &self.bar {
            b.set_position((fraction * 1000.0) as u64);
            b.set_message(format!("t = {t:5.1} s"));
        }
    }

    fn should_stop(&self) -> bool {
        self.stop.load(Ordering::Relaxed)
    }
}

/// The paths of the run's log and CSV log.
fn log_paths(a: &Args, out: &Outputs, stem: &str) -> (PathBuf, PathBuf) {
    let mcap = a.log.clone().unwrap_or_else(|| match a.log_format {
        LogFormat::Foxglove => out.logs.join(format!("{stem}.mcap")),
        LogFormat::Ros2 => out.logs.join(stem),
    });
    (mcap, out.logs.join(format!("{stem}.csv")))
}

/// Refuses outputs that would overwrite each other, or the scene file, before writing any.
fn check_outputs(
    a: &Args,
    out: &Outputs,
    stem: &str,
    (mcap, csv): (&PathBuf, &PathBuf),
) -> anyhow::Result<()> {
    let mut outputs: Vec<(String, PathBuf)> = haptimap::export::run_output_paths(&out.maps, stem)
        .into_iter()
        .map(|p| (format!("output {}", p.display()), p))
        .collect();
    if !a.no_log {
        outputs.push((if a.log.is_some() { "--log" } else { "the log" }.into(), mcap.clone()));
        outputs.push(("the CSV log".into(), csv.clone()));
    }
    if let Some(p) = &a.metrics_json {
        outputs.push(("--metrics-json".into(), p.clone()));
    }
    let named: Vec<(&str, &std::path::Path)> =
        outputs.iter().map(|(w, p)| (w.as_str(), p.as_path())).collect();
    let scene_file = std::path::Path::new(&a.scene);
    let inputs: Vec<(&str, &std::path::Path)> =
        if scene_file.exists() { vec![("scene file", scene_file)] } else { vec![] };
    haptimap::output::check_collisions(&named, &inputs).map_err(|e| super::usage(e.to_string()))
}

/// The progress bar of the run `stem` (none with -q).
pub(super) fn progress(quiet: bool, stem: &str) -> Option<ProgressBar> {
    (!quiet).then(|| {
        let b = ProgressBar::new(1000);
        b.set_style(
            ProgressStyle::with_template("{prefix} [{bar:40}] {percent:>3}% {msg} ({elapsed})")
                .expect("valid template")
                .progress_chars("=> "),
        );
        b.set_prefix(stem.to_string());
        b
    })
}

/// The summary of a run: how it ended, its force figures, its map, the files written.
fn print_summary(
    stem: &str,
    run: &haptimap::session::MappedRun,
    metrics: &RunMetrics,
    written: &[PathBuf],
) -> anyhow::Result<()> {
    let outcome = &run.outcome;
    let f = &outcome.force;
    let status = match &metrics.abort_reason {
        None => "completed".to_string(),
        Some(r) => format!("NOT completed: {r}"),
    };
    outln!("{stem}: {status}");
    outln!(
        "  simulated {:.2} s in {:.2} s wall ({:.0}x real time), {} cycles",
        outcome.sim_time,
        outcome.wall_time,
        outcome.sim_time / outcome.wall_time.max(1e-9),
        outcome.cycles
    );
    outln!(
        "  normal force: desired {:.1} N, RMS error {:.2} N, max {:.1} N, in contact {:.1}%, {} contact losses",
        f.desired_n,
        f.rms_error_n,
        f.max_n,
        100.0 * f.contact_fraction,
        f.contact_losses
    );
    let against =
        if outcome.completed { "the scene" } else { "the part of the scene explored before the stop" };
    super::print_map(&run.map, metrics.map.as_ref(), against)?;
    for p in written {
        outln!("  wrote {}", p.display());
    }
    Ok(())
}

/// Runs the command.
pub fn run(a: Args) -> anyhow::Result<Status> {
    let cfg = a.config()?;
    let out = Outputs::new(a.out.as_ref());
    let stem = format!("{}-{}", cfg.scene.name, cfg.control.method.as_str());
    let map_params = cfg.map_params();
    let (mcap_path, csv_path) = log_paths(&a, &out, &stem);
    check_outputs(&a, &out, &stem, (&mcap_path, &csv_path))?;
    if a.view.is_some() && a.log_format == LogFormat::Ros2 {
        return Err(super::usage(
            "--view serves the Foxglove log's channels: it needs --log-format foxglove",
        ));
    }
    let view = super::view::start(a.view.as_deref(), &stem, a.quiet)?;
    let (mcap, csv) = if a.no_log {
        (None, None)
    } else {
        let header = cfg.log_header(&map_params);
        let log: Box<dyn RunLog> = match a.log_format {
            LogFormat::Foxglove => {
                Box::new(McapLog::create_tapped(&mcap_path, &header, view.as_ref().map(|v| v.tap()))?)
            }
            LogFormat::Ros2 => Box::new(Ros2Log::create(&mcap_path, &header)?),
        };
        (Some(log), Some(CsvSink::create(&csv_path)?))
    };
    let mut monitor = Bar { bar: progress(a.quiet, &stem), stop: super::stop_requested() };
    let rec = Recorder::new(&cfg, map_params, mcap, csv);
    let mut pace = a.realtime.map(haptimap::view::pace::Pace::new);
    let mut extra: Vec<&mut dyn haptimap::record::Sink> =
        pace.iter_mut().map(|p| p as &mut dyn haptimap::record::Sink).collect();
    let mut run = rec.run(&cfg, &out.maps, &stem, &mut extra, &mut monitor).context("exploration failed")?;
    if let Some(b) = &monitor.bar {
        b.finish_and_clear();
    }
    super::view::stop(view, a.quiet);
    let mut metrics = RunMetrics::new(&cfg, &run.outcome);
    metrics.map = Some(run.metrics);
    let mut files = std::mem::take(&mut run.outputs);
    if let Some(p) = &a.metrics_json {
        if !metrics.is_finite() {
            return Err(haptimap::Error::NonFinite {
                path: p.clone(),
                what: format!("figure in {metrics:?}"),
            }
            .into());
        }
        let text = serde_json::to_string_pretty(&metrics)? + "\n";
        files.write(p, text.as_bytes())?;
    }
    // A run that did not reach its goal still writes its outputs (a partial map is a result),
    // but does not replace an earlier run's without saying so.
    let replaced = if metrics.abort_reason.is_some() { super::existing(&files) } else { vec![] };
    let written = files.commit()?;
    if !a.quiet {
        print_summary(&stem, &run, &metrics, &written)?;
    }
    if let Some(reason) = &metrics.abort_reason {
        // Said on standard error even with -q: exit 4 alone does not say why.
        errln!("haptimap: {stem} did not reach its goal: {reason} (its outputs are written)");
        super::say_replaced(&replaced);
        return Ok(Status::NotCompleted);
    }
    Ok(Status::Ok)
}
