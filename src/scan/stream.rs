//! A scan streamed to a live view as it runs: the log's channels and messages, sweep by sweep.
//!
//! A scan's log is written once its sweeps are done (its metadata, which comes first, holds
//! every sweep's span), and its sweeps run in parallel and end in any order. The stream gives a
//! view the same schemas and channels, and each sweep's messages — cycles, track, cloud, line —
//! as soon as it and every sweep before it have ended, on the log's own timeline, followed by
//! the move to the next sweep. So the view's messages are the log's, in the log's order, with
//! two additions: after each sweep the edges of the sweeps so far (fused again), and at the end
//! every sweep's track as the whole scan's fusion gives it (a sweep's track is fused with its
//! neighbours', so an early one can move by a fraction of a millimetre). The view's last cloud,
//! tracks and edges are the log's.
//!
//! The stream runs on a thread of its own, fed by the scan's monitor: the sweeps never wait for
//! it (a paced tap may make it lag behind them; [`Streamer::end`] waits for it to catch up).

use super::log::{last_line, Timeline, Writer};
use super::{transfer_after, ScanConfig, ScanRun, SweepRun};
use crate::error::{Error, Result};
use crate::log::mcap_json::Tap;
use crate::map3d::{self, Map3d};
use std::collections::BTreeMap;
use std::sync::mpsc;

/// What the scan tells the stream.
enum Msg {
    /// Sweep k ended.
    Sweep(usize, Box<SweepRun>),
    /// The scan ended: its fused map and last line.
    End(Box<Map3d>, String),
}

/// The stream's handle, for the scan's monitor and its end.
pub struct Streamer {
    tx: mpsc::Sender<Msg>,
    thread: std::thread::JoinHandle<Result<()>>,
}

impl Streamer {
    /// Starts the stream of the scan `cfg` to `tap`: the channels and the scene's objects now.
    ///
    /// # Errors
    /// The tap-only writer's (none in practice).
    pub fn start(cfg: &ScanConfig, tap: Box<dyn Tap>) -> Result<Self> {
        let mut out = Writer::tap_only(tap)?;
        out.begin(cfg)?;
        let (tx, rx) = mpsc::channel();
        let cfg = cfg.clone();
        let thread = std::thread::spawn(move || Stream::new(cfg, out).run(&rx));
        Ok(Streamer { tx, thread })
    }

    /// Sweep `k` ended (in any order): its copy goes to the stream.
    pub fn sweep_done(&self, k: usize, run: &SweepRun) {
        let _ = self.tx.send(Msg::Sweep(k, Box::new(run.clone())));
    }

    /// The scan ended with `run`: the rest of the stream, then waits for it to be sent.
    ///
    /// # Errors
    /// The stream's own error (a move between sweeps that could not be simulated).
    pub fn end(self, run: &ScanRun) -> Result<()> {
        let _ = self.tx.send(Msg::End(Box::new(run.map.clone()), last_line(run)));
        self.thread.join().unwrap_or_else(|_| Err(Error::Live("the view's scan stream panicked".into())))
    }
}

/// The stream's state on its thread.
struct Stream {
    cfg: ScanConfig,
    out: Writer,
    solids: Vec<crate::scene3d::Solid3d>,
    /// Sweeps ended but not yet streamed (a later one ended before an earlier one).
    pending: BTreeMap<usize, Box<SweepRun>>,
    /// The next sweep index to stream.
    next: usize,
    /// The last sweep streamed, with its span's end.
    prev: Option<(Box<SweepRun>, u64)>,
    /// The sweeps streamed so far, for the edges so far.
    results: Vec<crate::map3d::sweep::SweepResult>,
    felt: Vec<[f64; 6]>,
    highest: f64,
    clock: Timeline,
}

impl Stream {
    fn new(cfg: ScanConfig, out: Writer) -> Self {
        let solids = cfg.scene.solids();
        let clock = Timeline::new(&cfg);
        Stream {
            cfg,
            out,
            solids,
            pending: BTreeMap::new(),
            next: 0,
            prev: None,
            results: Vec::new(),
            felt: Vec::new(),
            highest: 0.0,
            clock,
        }
    }

    fn run(mut self, rx: &mpsc::Receiver<Msg>) -> Result<()> {
        while let Ok(m) = rx.recv() {
            match m {
                Msg::Sweep(k, s) => {
                    self.pending.insert(k, s);
                    while let Some(s) = self.pending.remove(&self.next) {
                        self.next += 1;
                        self.sweep(s)?;
                    }
                }
                Msg::End(map, line) => {
                    // Sweeps after a gap (a scan stopped early) follow in order, as in the log.
                    for (_, s) in std::mem::take(&mut self.pending) {
                        self.sweep(s)?;
                    }
                    return self.end(&map, &line);
                }
            }
        }
        Ok(())
    }

    /// Streams one sweep: the move to it from the last one, then the sweep, then the edges so
    /// far.
    fn sweep(&mut self, s: Box<SweepRun>) -> Result<()> {
        if let Some((prev, end)) = &self.prev {
            let tr = transfer_after(&self.cfg, &self.solids, prev, &s.plan, &mut self.highest)?;
            self.out.transfer(&self.cfg, *end, &tr, self.clock.dt)?;
            self.clock.transfer(&tr);
        }
        let span = self.clock.sweep(&s);
        self.results.push(s.result.clone());
        let so_far = self.fuse();
        let k = self.results.len() - 1;
        let track = nearest_track(&so_far, s.plan.y);
        self.out.sweep(k, &s, &span, track, &mut self.felt)?;
        self.out.edges(span.end_ns, &so_far)?;
        let mut kept = s;
        kept.records = Vec::new();
        self.prev = Some((kept, span.end_ns));
        Ok(())
    }

    /// The sweeps so far, fused.
    fn fuse(&self) -> Map3d {
        let samples = self.results.iter().map(|r| r.stats.samples).sum();
        map3d::fuse::fuse(
            &self.cfg.tool,
            &self.results,
            &self.cfg.map_params(),
            samples,
            self.cfg.map_source(),
        )
    }

    /// The end: every sweep's track as the whole scan's `map` has it, the edges, the last line.
    fn end(&mut self, map: &Map3d, line: &str) -> Result<()> {
        let end = self.prev.as_ref().map_or(0, |p| p.1);
        for (k, m) in map.sweeps.iter().enumerate() {
            self.out.track(end, k, &m.polyline)?;
        }
        self.out.end(map, line, end)
    }
}

/// The track of the sweep at `y` in `map`.
fn nearest_track(map: &Map3d, y: f64) -> Option<&[[f64; 3]]> {
    map.sweeps
        .iter()
        .min_by(|a, b| (a.y - y).abs().total_cmp(&(b.y - y).abs()))
        .map(|m| m.polyline.as_slice())
}
