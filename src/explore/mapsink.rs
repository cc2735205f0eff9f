//! The mapper as a sink of the run: it takes the samples a real robot would log (fresh sensor
//! samples only; a dropout is a sample that never arrived) and nothing of the ground truth.

use super::{Record, Sink};
use crate::error::Result;
use crate::map::MapBuilder;

/// Feeds each fresh sample of a run to a [`MapBuilder`].
pub struct MapSink {
    /// The mapper.
    pub builder: MapBuilder,
}

impl Sink for MapSink {
    fn record(&mut self, rec: &Record) -> Result<()> {
        if rec.fresh {
            self.builder.push(&rec.sample);
        }
        Ok(())
    }
}
