//! A session: one simulated exploration explored, mapped, logged, written and evaluated — what
//! `haptimap explore`, `haptimap reproduce` and `haptimap sweep` do with a run.
//!
//! A [`Recorder`] is the run's sinks in one: the mapper with its force trace, the MCAP log (which
//! draws the growing map from a [`Preview`](crate::map::Preview) of the mapper) and the CSV log,
//! each optional but the mapper. [`Recorder::run`] runs the exploration into them, then writes
//! the map's outputs and evaluates the map against the scene; [`Recorder::explore`] does the
//! same but writes no map outputs (a sweep keeps only the figures).

use crate::config::RunConfig;
use crate::error::Result;
use crate::eval::{self, MapMetrics};
use crate::explore::{self, Monitor, Outcome, Record, Sink};
use crate::log::csv::CsvSink;
use crate::log::writer::RunLog;
use crate::map::{ContourMap, MapBuilder, MapParams, Mapper};
use crate::output::Batch;
use crate::plot::trace::ForceTracer;
use crate::plot::ForceTrace;
use crate::sim::PLANE;
use std::path::Path;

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
        Recorder {
            map: MapBuilder::new(&cfg.tool, PLANE, params),
            trace: ForceTracer::new(PLANE),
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
        let outcome = explore::simulate(cfg, &mut sinks, monitor)?;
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
