//! The sinks of an `explore` run in one: the mapper (with its force trace), the MCAP log (which
//! draws the growing map from the mapper) and the CSV log, each optional but the mapper.

use super::csv::CsvSink;
use super::mapsink::MapSink;
use super::{Outcome, Record, Sink};
use crate::error::Result;
use crate::log::writer::McapLog;
use std::path::PathBuf;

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
