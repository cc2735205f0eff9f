//! A session: one simulated exploration explored, mapped, logged, written and evaluated — what
//! `haptimap explore` and `haptimap reproduce` (and later batches of runs) do with a run.
//!
//! A [`Recorder`] is the run's sinks in one: the mapper with its force trace, the MCAP log (which
//! draws the growing map from a [`Preview`](crate::map::Preview) of the mapper) and the CSV log,
//! each optional but the mapper. [`Recorder::run`] runs the exploration into them, then writes
//! the map's outputs and evaluates the map against the scene.

use crate::config::RunConfig;
use crate::error::Result;
use crate::eval::{self, MapMetrics};
use crate::explore::{self, Monitor, Outcome, Record, Sink};
use crate::log::csv::CsvSink;
use crate::log::writer::McapLog;
use crate::map::{ContourMap, MapBuilder, MapParams, Mapper};
use crate::plot::trace::ForceTracer;
use crate::plot::ForceTrace;
use crate::sim::PLANE;
use std::path::{Path, PathBuf};

/// Maps a run and writes its logs.
pub struct Recorder {
    /// The mapper.
    pub map: MapBuilder,
    /// The measured force over time.
    pub trace: ForceTracer,
    /// The MCAP log, if one is written.
    pub mcap: Option<McapLog>,
    /// The CSV log, if one is written.
    pub csv: Option<CsvSink>,
    /// Paths of the logs once finished.
    pub written: Vec<PathBuf>,
}

/// A run explored and mapped.
#[derive(Clone, Debug)]
pub struct MappedRun {
    /// How the run went.
    pub outcome: Outcome,
    /// Its map.
    pub map: ContourMap,
    /// The measured force over time.
    pub trace: ForceTrace,
    /// The map against the scene's ground truth.
    pub metrics: MapMetrics,
    /// Every file written: the map's outputs, then the logs.
    pub written: Vec<PathBuf>,
}

impl Recorder {
    /// A recorder of a run of `cfg` with the mapper's settings `params`, writing the logs it is
    /// given.
    pub fn new(cfg: &RunConfig, params: MapParams, mcap: Option<McapLog>, csv: Option<CsvSink>) -> Self {
        Recorder {
            map: MapBuilder::new(&cfg.tool, PLANE, params),
            trace: ForceTracer::new(PLANE),
            mcap,
            csv,
            written: Vec::new(),
        }
    }

    /// Runs `cfg` into this recorder and `extra` sinks, then writes the map's outputs into
    /// `maps_dir` as `<stem>.*` ([`crate::export::write_run_outputs`]) and evaluates the map
    /// against the scene.
    ///
    /// # Errors
    /// A run's, a sink's or an output's error.
    pub fn run(
        mut self,
        cfg: &RunConfig,
        maps_dir: &Path,
        stem: &str,
        extra: &mut [&mut dyn Sink],
        monitor: &mut dyn Monitor,
    ) -> Result<MappedRun> {
        let mut sinks: Vec<&mut dyn Sink> = vec![&mut self];
        sinks.extend(extra.iter_mut().map(|s| &mut **s as &mut dyn Sink));
        let outcome = explore::simulate(cfg, &mut sinks, monitor)?;
        let source = cfg.map_source();
        let trace = self.trace.finish(source.clone());
        let map = self.map.finish(source);
        let truth = eval::Truth::of_scene(&cfg.scene);
        let mut written = crate::export::write_run_outputs(
            maps_dir,
            stem,
            &map,
            Some(&truth.points),
            &trace,
            cfg.control.force,
        )?;
        written.extend(self.written);
        let metrics = eval::evaluate(&map, &truth.points, &truth.corners);
        Ok(MappedRun { outcome, map, trace, metrics, written })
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
        // Finish both logs even if one fails, then report the first failure.
        let a = self.mcap.as_mut().map(|m| m.finish(outcome));
        let b = self.csv.as_mut().map(|c| c.finish(outcome).map(|_| c.path().to_path_buf()));
        for r in [a, b].into_iter().flatten() {
            self.written.push(r?);
        }
        Ok(())
    }
}
