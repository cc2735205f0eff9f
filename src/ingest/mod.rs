//! A recorded log as a sample stream: what the 2D `map` command and the 3D scan's offline path
//! both read their logs with.
//!
//! The file is read by [`crate::log`] (its damage-tolerant MCAP reader, rosbag2 folders, ROS 2
//! CDR); here each channel is decoded ([`decoder`], haptimap's JSON messages in [`json`]) into
//! [`message`]s, each wrench is paired with the sensor's pose at its stamp ([`pairing`]: a pose
//! topic, or the TF tree of [`tf`]), and corrected from what the data say ([`calibrate`]: sign,
//! payload, bias, lever arm, low-pass) into the samples ([`crate::robot::Sample`]) a mapper takes
//! ([`stream`]). [`map_log`] runs it and a mapper on two threads. [`replay`] reads a haptimap
//! log's cycles (observations and commands) for a replay.
//!
//! Start with [`map_log`] (or [`stream::read_samples`]) and the [`LogOptions`] it takes; the
//! [`LogSummary`] says what was read, used and lost.

pub mod calibrate;
pub mod decoder;
pub mod json;
pub mod message;
pub mod options;
pub mod pairing;
pub mod replay;
pub mod stream;
pub mod summary;
pub mod tf;

pub use options::{Given, LogOptions, Tare, WrenchSign};
pub use stream::{read_samples, read_samples_bytes};
pub use summary::{own_map_params, LogSummary};

use crate::error::Result;
use crate::map::Mapper;
use crate::robot::Sample;
use std::path::Path;

/// Reads a log and maps it: the samples go to the mapper `make` builds (from what the log says
/// of itself by its first sample: tool, plane, the mapper's settings) on a second thread, in
/// batches, while this one reads and decodes — the two halves of the work overlap on two cores.
/// Returns what was read, and the mapper once it has seen a sample.
///
/// # Errors
/// As [`read_samples`].
pub fn map_log<M, F>(path: &Path, opts: &LogOptions, make: F) -> Result<(LogSummary, Option<M>)>
where
    M: Mapper + Send,
    F: FnOnce(&LogSummary) -> M,
{
    use std::sync::mpsc::sync_channel;
    const BATCH: usize = 4096;
    enum Msg<M> {
        Start(M),
        Batch(Vec<Sample>),
    }
    let (tx, rx) = sync_channel::<Msg<M>>(4);
    // The mapped batches come back empty to be filled again: no allocation (and no fresh pages
    // to fault in) per batch, and no more batches than are in flight at once.
    let (back_tx, back_rx) = std::sync::mpsc::channel::<Vec<Sample>>();
    std::thread::scope(|s| {
        let mapper = s.spawn(move || {
            let mut mapper: Option<M> = None;
            for m in rx {
                match m {
                    Msg::Start(m) => mapper = Some(m),
                    Msg::Batch(mut b) => {
                        if let Some(m) = mapper.as_mut() {
                            b.iter().for_each(|x| m.push(x));
                        }
                        b.clear();
                        let _ = back_tx.send(b);
                    }
                }
            }
            mapper
        });
        let mut batch = Vec::with_capacity(BATCH);
        let mut make = Some(make);
        let summary = read_samples(path, opts, |s, info| {
            if let Some(make) = make.take() {
                let _ = tx.send(Msg::Start(make(info)));
            }
            batch.push(*s);
            if batch.len() == BATCH {
                let next = back_rx.try_recv().unwrap_or_else(|_| Vec::with_capacity(BATCH));
                let _ = tx.send(Msg::Batch(std::mem::replace(&mut batch, next)));
            }
        });
        if !batch.is_empty() {
            let _ = tx.send(Msg::Batch(batch));
        }
        drop(tx);
        let mapper = mapper.join().expect("the mapping thread does not panic");
        summary.map(|sum| (sum, mapper))
    })
}
