//! `haptimap scan`: a raster of touch sweeps over a 3D scene, fused into a 3D map.

use super::Status;
use anyhow::Context;
use haptimap::config::RunSettings;
use haptimap::control::Method;
use haptimap::robot::ToolShape;
use haptimap::scan::{self, ScanConfig, ScanMonitor, SweepRun};
use haptimap::sim::NoisePreset;
use indicatif::{ProgressBar, ProgressStyle};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};

/// Arguments of `haptimap scan`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Built-in 3D scene (stool3d, triangle3d, box3d, pyramid, dome3d) or a scene3d JSON file.
    #[arg(long, default_value = "stool3d")]
    scene: String,
    /// Controller of every sweep: m1, m2 or m3 (as for explore).
    #[arg(long, value_enum, default_value_t = Method::M1)]
    method: Method,
    /// The tool: a ball (touches with any normal) or the roller (a cylinder across the sweep).
    #[arg(long, value_enum, default_value_t = ToolShape::Ball)]
    tool: ToolShape,
    /// Distance between sweeps (m, 0.001 to 0.1; default the scene's, or 0.01).
    #[arg(long, value_name = "M", allow_negative_numbers = true)]
    spacing: Option<f64>,
    /// Seed of every random stream (sweep k's is derived from it and k).
    #[arg(long, default_value_t = 0, value_parser = super::args::seed, allow_negative_numbers = true)]
    seed: u64,
    /// Speed along the surface (m/s, 0 < V ≤ 0.25).
    #[arg(long, default_value_t = 0.02, value_name = "M_PER_S", value_parser = super::args::speed, allow_negative_numbers = true)]
    speed: f64,
    /// Desired normal force (N, 0.5 to 50).
    #[arg(long, default_value_t = 10.0, value_name = "N", value_parser = super::args::force, allow_negative_numbers = true)]
    force: f64,
    /// Sensor model preset.
    #[arg(long, value_enum, default_value_t = NoisePreset::None)]
    noise: NoisePreset,
    /// Longest simulated time of one sweep (s, up to 3600).
    #[arg(long, default_value_t = 300.0, value_name = "S", value_parser = super::args::duration, allow_negative_numbers = true)]
    max_time: f64,
    /// Sweeps run in parallel (the outputs are the same whatever N).
    #[arg(long, default_value_t = 1, value_name = "N", value_parser = clap::value_parser!(u16).range(1..=256), allow_negative_numbers = true)]
    jobs: u16,
    /// Put every output in DIR (default: the log in logs/, the map in maps/).
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// Write the log to PATH (default logs/<scene>-<method>.mcap).
    #[arg(long, value_name = "PATH", conflicts_with = "no_log")]
    log: Option<PathBuf>,
    /// Write no log.
    #[arg(long)]
    no_log: bool,
    /// Write the scan's metrics as JSON to FILE.
    #[arg(long, value_name = "FILE")]
    metrics_json: Option<PathBuf>,
    /// Serve the scan live to Foxglove over its WebSocket protocol at ADDR (HOST:PORT, default
    /// 127.0.0.1:8765): each sweep as it and the ones before it end.
    #[arg(long, value_name = "ADDR", num_args = 0..=1, default_missing_value = super::view::DEFAULT_ADDR)]
    view: Option<String>,
    /// Play the view at FACTOR times real time (default 1), so that a person can watch; the
    /// outputs are written when it has been played.
    #[arg(long, value_name = "FACTOR", num_args = 0..=1, default_missing_value = "1", value_parser = super::args::realtime, requires = "view")]
    realtime: Option<f64>,
    /// No progress bar and no summary.
    #[arg(long, short)]
    quiet: bool,
}

/// The outputs of a scan in `dir` named by `stem`, in the order they are written.
pub fn output_paths(dir: &Path, stem: &str) -> Vec<PathBuf> {
    [".map3d.json", ".svg", "-contours.png", "-contours.svg", "-surface3d.png", "-surface3d.svg"]
        .iter()
        .map(|s| dir.join(format!("{stem}{s}")))
        .collect()
}

struct Bar {
    bar: Option<ProgressBar>,
    stop: &'static AtomicBool,
    stream: Option<scan::stream::Streamer>,
}

impl ScanMonitor for Bar {
    fn sweep_done(&self, k: usize, run: &SweepRun) {
        if let Some(s) = &self.stream {
            s.sweep_done(k, run);
        }
        if let Some(b) = &self.bar {
            b.inc(1);
            let how = run.outcome.stop.abort_reason().unwrap_or_else(|| "done".into());
            b.set_message(format!("sweep {k} at y = {:+.3} m: {how}", run.plan.y));
        }
    }

    fn should_stop(&self) -> bool {
        self.stop.load(Ordering::Relaxed)
    }
}

/// Runs the command.
pub fn run(a: Args) -> anyhow::Result<Status> {
    let scene = haptimap::scene3d::resolve3d(&a.scene)?;
    let settings = RunSettings {
        method: a.method,
        seed: a.seed,
        speed: a.speed,
        force: a.force,
        noise: a.noise,
        max_time: a.max_time,
        ..RunSettings::default()
    };
    let cfg = ScanConfig::new(scene, &settings, a.tool, a.spacing)?;
    let (maps, logs) = match &a.out {
        Some(d) => (d.clone(), d.clone()),
        None => (PathBuf::from("maps"), PathBuf::from("logs")),
    };
    let stem = format!("{}-{}", cfg.scene.name, cfg.control.method.as_str());
    let log_path = a.log.clone().unwrap_or_else(|| logs.join(format!("{stem}.mcap")));
    let mut outputs: Vec<(String, PathBuf)> =
        output_paths(&maps, &stem).into_iter().map(|p| (format!("output {}", p.display()), p)).collect();
    if !a.no_log {
        outputs.push((if a.log.is_some() { "--log" } else { "the log" }.into(), log_path.clone()));
    }
    if let Some(p) = &a.metrics_json {
        outputs.push(("--metrics-json".into(), p.clone()));
    }
    let named: Vec<(&str, &Path)> = outputs.iter().map(|(w, p)| (w.as_str(), p.as_path())).collect();
    let scene_file = Path::new(&a.scene);
    let inputs: Vec<(&str, &Path)> =
        if scene_file.exists() { vec![("scene file", scene_file)] } else { vec![] };
    haptimap::output::check_collisions(&named, &inputs).map_err(|e| super::usage(e.to_string()))?;

    let planned = cfg.sweeps().len();
    let bar = (!a.quiet).then(|| {
        let b = ProgressBar::new(planned as u64);
        b.set_style(
            ProgressStyle::with_template("{prefix} [{bar:40}] {pos}/{len} sweeps {msg} ({elapsed})")
                .expect("valid template")
                .progress_chars("=> "),
        );
        b.set_prefix(stem.clone());
        b
    });
    let view = super::view::start(a.view.as_deref(), &stem, a.quiet)?;
    let stream = match &view {
        Some(v) => {
            let tap = match a.realtime {
                Some(f) => v.tap_paced(f, super::stop_requested()),
                None => v.tap(),
            };
            Some(scan::stream::Streamer::start(&cfg, tap)?)
        }
        None => None,
    };
    let mut monitor = Bar { bar, stop: super::stop_requested(), stream };
    let wall = std::time::Instant::now();
    let keep = !a.no_log || view.is_some();
    let run = scan::scan(&cfg, usize::from(a.jobs), keep, &monitor).context("scan failed")?;
    let wall = wall.elapsed().as_secs_f64();
    if let Some(b) = &monitor.bar {
        b.finish_and_clear();
    }
    if let Some(s) = monitor.stream.take() {
        if !a.quiet && a.realtime.is_some() {
            errln!("view: the scan is done; playing it to the end before writing the outputs");
        }
        s.end(&run).context("the live view's stream failed")?;
    }
    super::view::stop(view, a.quiet);
    let metrics = scan::evaluate(&cfg, &run.map);
    let mut files = haptimap::output::Batch::new();
    scan::outputs::stage(&mut files, &maps, &stem, &run.map)?;
    if !a.no_log {
        files.push(scan::log::write(&log_path, &cfg, &run)?);
    }
    let report = scan::Report::new(&cfg, &run, &metrics, wall);
    if let Some(p) = &a.metrics_json {
        files.write(p, report.to_json().as_bytes())?;
    }
    let replaced = if run.completed { vec![] } else { super::existing(&files) };
    let written = files.commit()?;
    if !run.completed {
        errln!(
            "haptimap: {stem} did not complete: {}/{} sweeps reached their goal (its outputs are written)",
            run.sweeps.iter().filter(|s| s.outcome.completed).count(),
            run.planned
        );
        super::say_replaced(&replaced);
    }
    if !a.quiet {
        for line in report.summary_lines() {
            outln!("{line}");
        }
        for p in written {
            outln!("  wrote {}", p.display());
        }
    }
    Ok(if run.completed { Status::Ok } else { Status::NotCompleted })
}
