//! The mapper as a sink of the run: it takes the samples a real robot would log (fresh sensor
//! samples only; a dropout is a sample that never arrived) and nothing of the ground truth. It
//! also keeps the measured force for the force-profile plot.

use super::{Record, Sink};
use crate::error::Result;
use crate::map::{MapBuilder, MapParams};
use crate::plot::trace::TraceBuilder;
use crate::sample::Sample;
use crate::tool::Tool;

/// Feeds each fresh sample of a run to a [`MapBuilder`] and a force trace.
pub struct MapSink {
    /// The mapper.
    pub builder: MapBuilder,
    /// The measured |F| over time, for plots.
    pub trace: TraceBuilder,
}

impl MapSink {
    /// A mapper for `tool` with the default settings and a trace of at most 4096 bins.
    pub fn new(tool: &Tool, params: MapParams) -> Self {
        MapSink { builder: MapBuilder::new(tool, params), trace: TraceBuilder::new(0.004, 4096) }
    }

    /// Takes one sample (also what an offline reader calls).
    pub fn push(&mut self, s: &Sample) {
        self.builder.push(s);
        self.trace.push(s.t(), s.wrench.force.norm());
    }
}

impl Sink for MapSink {
    fn record(&mut self, rec: &Record) -> Result<()> {
        if rec.fresh {
            self.push(&rec.sample);
        }
        Ok(())
    }
}
