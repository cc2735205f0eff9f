//! The sinks of an `explore` run in one: the mapper (with its force trace), the MCAP log (which
//! draws the growing map from the mapper) and the CSV log, each optional but the mapper.

use super::csv::CsvSink;
use super::mapsink::MapSink;
use super::{Monitor, Outcome, Record, RunConfig, Sink};
use crate::error::Result;
use crate::eval::MapMetrics;
use crate::log::writer::McapLog;
use crate::map::ContourMap;
use crate::plot::ForceTrace;
use std::path::{Path, PathBuf};

/// Maps a run and writes its logs.
pub struct Recorder {
    /// The mapper and its force trace.
    pub map: MapSink,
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
        let outcome = super::run(cfg, &mut sinks, monitor)?;
        let trace = self.map.trace.finish();
        let map = self.map.builder.finish(cfg.map_source());
        let truth = cfg.scene.profile();
        let mut written = crate::export::write_run_outputs(
            maps_dir,
            stem,
            &map,
            Some(&truth.points),
            &trace,
            cfg.control.force,
        )?;
        written.extend(self.written);
        let metrics = crate::eval::evaluate(&map, &truth.points, &cfg.scene.corners());
        Ok(MappedRun { outcome, map, trace, metrics, written })
    }
}

impl Sink for Recorder {
    fn record(&mut self, rec: &Record) -> Result<()> {
        self.map.record(rec)?;
        if let Some(m) = &mut self.mcap {
            m.record(rec, &self.map.builder)?;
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
