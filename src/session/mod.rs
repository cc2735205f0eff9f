//! A session: one simulated exploration explored, mapped, logged, written and evaluated — what
//! `haptimap explore`, `haptimap reproduce` and `haptimap sweep` do with a run.
//!
//! [`simulate`] is where a configuration becomes a robot, a controller and a task: the
//! simulator of its scene, the controller of its settings, the task of [`RunConfig::task`],
//! handed to the runner ([`crate::explore::run`]), which knows none of them.
//!
//! A [`Recorder`] is the run's sinks in one: the mapper with its force trace, the MCAP log (which
//! draws the growing map from a [`Preview`](crate::map::Preview) of the mapper) and the CSV log,
//! each optional but the mapper. [`Recorder::run`] runs the exploration into them, then writes
//! the map's outputs and evaluates the map against the scene; [`Recorder::explore`] does the
//! same but writes no map outputs (a sweep keeps only the figures).

pub mod replay;

use crate::config::RunConfig;
use crate::control;
use crate::error::Result;
use crate::eval::{self, MapMetrics};
use crate::explore::ForceMetrics;
use crate::explore::{self, Monitor, Outcome, Record, Sink};
use crate::ingest::LogSummary;
use crate::log::csv::CsvSink;
use crate::log::writer::RunLog;
use crate::log::writer::RUN_METADATA;
use crate::map::{ContourMap, MapBuilder, MapParams, Mapper};
use crate::output::Batch;
use crate::plot::trace::ForceTracer;
use crate::plot::ForceTrace;
use crate::sim::{Simulator, PLANE};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Runs the simulated exploration `cfg` describes: its scene in the simulator, its controller,
/// its task.
///
/// # Errors
/// A configuration error before the start; then as [`explore::run`].
pub fn simulate(cfg: &RunConfig, sinks: &mut [&mut dyn Sink], monitor: &mut dyn Monitor) -> Result<Outcome> {
    cfg.validate()?;
    let mut sim = Simulator::new(&cfg.scene, &cfg.tool, &cfg.sim, cfg.control.rate_hz, cfg.seed)?;
    let mut ctl = control::build(&cfg.control, &cfg.tool, PLANE, &sim.pose())?;
    explore::run(&mut sim, &mut ctl, &cfg.task(), sinks, monitor)
}

/// The metrics JSON of a run (`--metrics-json`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunMetrics {
    /// Scene name.
    pub scene: String,
    /// `m1` or `m2`.
    pub method: String,
    /// Reached the goal.
    pub completed: bool,
    /// Why it stopped early, `null` when completed.
    pub abort_reason: Option<String>,
    /// Simulated time \[s\].
    pub sim_time_s: f64,
    /// Wall-clock time \[s\].
    pub wall_time_s: f64,
    /// Force figures.
    pub force: ForceMetrics,
    /// Map figures against the scene's ground truth (when a map was made).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub map: Option<crate::eval::MapMetrics>,
}

impl RunMetrics {
    /// Whether every figure is finite.
    pub fn is_finite(&self) -> bool {
        self.sim_time_s.is_finite()
            && self.wall_time_s.is_finite()
            && self.force.is_finite()
            && self.map.is_none_or(|m| m.is_finite())
    }

    /// The metrics of a run of `cfg` that ended with `outcome`.
    pub fn new(cfg: &RunConfig, outcome: &Outcome) -> Self {
        RunMetrics {
            scene: cfg.scene.name.clone(),
            method: cfg.control.method.as_str().into(),
            completed: outcome.completed,
            abort_reason: outcome.stop.abort_reason(),
            sim_time_s: outcome.sim_time,
            wall_time_s: outcome.wall_time,
            force: outcome.force,
            map: None,
        }
    }
}

/// The run configuration a haptimap log holds (its `config` metadata), read and checked as the
/// command line's would be; one that does not parse or is out of range is not used, and is
/// said in the summary (its key, value and reason), as every refused setting of a log is.
pub fn logged_config(summary: &mut LogSummary) -> Option<RunConfig> {
    let text = summary.run_config.clone()?;
    let instead = "the log's scene and settings are not used";
    summary.setting(RUN_METADATA, "config", &text, RunConfig::validate, instead)
}

/// Maps a run and writes its logs.
pub struct Recorder {
    /// The mapper.
    pub map: MapBuilder,
    /// The measured force over time.
    pub trace: ForceTracer,
    /// The run's log (MCAP for Foxglove, or a ROS 2 bag), if one is written.
    pub mcap: Option<Box<dyn RunLog>>,
    /// The CSV log, if one is written.
    pub csv: Option<CsvSink>,
    /// The logs once finished, waiting to be renamed into place.
    pub logs: Batch,
}

/// A run explored and mapped; its files are written but not yet in place.
#[derive(Debug)]
pub struct MappedRun {
    /// How the run went.
    pub outcome: Outcome,
    /// Its map.
    pub map: ContourMap,
    /// The measured force over time.
    pub trace: ForceTrace,
    /// The map against the scene's ground truth.
    pub metrics: MapMetrics,
    /// Every file written, renamed into place by [`Batch::commit`]: the map's outputs, then the
    /// logs. Dropped uncommitted, it leaves the previous files as they were.
    pub outputs: Batch,
}

/// A run explored, mapped and evaluated, with no outputs of its own ([`Recorder::explore`]).
#[derive(Debug)]
pub struct ExploredRun {
    /// How the run went.
    pub outcome: Outcome,
    /// Its map.
    pub map: ContourMap,
    /// The measured force over time.
    pub trace: ForceTrace,
    /// The map against the scene's ground truth.
    pub metrics: MapMetrics,
    /// The scene's ground truth the map was compared with.
    pub truth: eval::Truth,
    /// The recorder's logs, finished and staged (empty when it was given none).
    pub logs: Batch,
}

impl Recorder {
    /// A recorder of a run of `cfg` with the mapper's settings `params`, writing the logs it is
    /// given.
    pub fn new(
        cfg: &RunConfig,
        params: MapParams,
        mcap: Option<Box<dyn RunLog>>,
        csv: Option<CsvSink>,
    ) -> Self {
        Recorder::for_tool(&cfg.tool, PLANE, params, mcap, csv)
    }

    /// A recorder of a run of `tool` in `plane` (a live run, which has no configuration of
    /// a simulation).
    pub fn for_tool(
        tool: &crate::robot::Tool,
        plane: crate::robot::Plane,
        params: MapParams,
        mcap: Option<Box<dyn RunLog>>,
        csv: Option<CsvSink>,
    ) -> Self {
        Recorder {
            map: MapBuilder::new(tool, plane, params),
            trace: ForceTracer::new(plane),
            mcap,
            csv,
            logs: Batch::new(),
        }
    }

    /// Runs `cfg` into this recorder and `extra` sinks, maps the run and evaluates the map
    /// against the scene, writing nothing but the logs this recorder was given (staged in
    /// [`ExploredRun::logs`]): what a sweep does with each of its runs.
    ///
    /// # Errors
    /// A run's or a sink's error.
    pub fn explore(
        mut self,
        cfg: &RunConfig,
        extra: &mut [&mut dyn Sink],
        monitor: &mut dyn Monitor,
    ) -> Result<ExploredRun> {
        let mut sinks: Vec<&mut dyn Sink> = vec![&mut self];
        sinks.extend(extra.iter_mut().map(|s| &mut **s as &mut dyn Sink));
        let outcome = simulate(cfg, &mut sinks, monitor)?;
        let source = cfg.map_source();
        let trace = self.trace.finish(source.clone());
        let map = self.map.finish(source);
        let truth = eval::Truth::of_scene(&cfg.scene);
        let metrics = eval::evaluate(&map, &truth.points, &truth.corners);
        Ok(ExploredRun { outcome, map, trace, metrics, truth, logs: std::mem::take(&mut self.logs) })
    }

    /// Runs `cfg` into this recorder and `extra` sinks, then writes the map's outputs into
    /// `maps_dir` as `<stem>.*` ([`crate::export::stage_run_outputs`]) and evaluates the map
    /// against the scene. Nothing is in place until the caller commits
    /// [`MappedRun::outputs`].
    ///
    /// # Errors
    /// A run's, a sink's or an output's error.
    pub fn run(
        self,
        cfg: &RunConfig,
        maps_dir: &Path,
        stem: &str,
        extra: &mut [&mut dyn Sink],
        monitor: &mut dyn Monitor,
    ) -> Result<MappedRun> {
        let run = self.explore(cfg, extra, monitor)?;
        let mut outputs = Batch::new();
        crate::export::stage_run_outputs(
            &mut outputs,
            maps_dir,
            stem,
            &run.map,
            Some(&run.truth.points),
            &run.trace,
            cfg.control.force,
        )?;
        outputs.append(run.logs);
        Ok(MappedRun { outcome: run.outcome, map: run.map, trace: run.trace, metrics: run.metrics, outputs })
    }
}

impl Sink for Recorder {
    fn record(&mut self, rec: &Record) -> Result<()> {
        if rec.fresh {
            self.map.push(&rec.sample);
            Mapper::push(&mut self.trace, &rec.sample);
        }
        if let Some(m) = &mut self.mcap {
            m.record(rec, &self.map)?;
        }
        if let Some(c) = &mut self.csv {
            c.record(rec)?;
        }
        Ok(())
    }

    fn finish(&mut self, outcome: &Outcome) -> Result<()> {
        if let Some(m) = &mut self.mcap {
            self.logs.append(m.finish(outcome, &self.map)?);
        }
        if let Some(c) = &mut self.csv {
            self.logs.push(c.finish()?);
        }
        Ok(())
    }

    fn abort(&mut self) {
        if let Some(m) = self.mcap.as_mut() {
            m.abort();
        }
        self.csv.as_mut().map(CsvSink::abort);
        self.logs = Batch::new();
    }
}
