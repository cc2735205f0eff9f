//! The pace of a run a person watches: `--realtime FACTOR` (1 = real time, 4 = four times
//! faster). An explore or a live-like run is paced by a [`Pace`] sink, which holds each control
//! cycle until the wall clock has caught up with it; a scan, whose sweeps run ahead in parallel,
//! is paced where it meets the view, by a [`Paced`] tap.

use crate::log::mcap_json::{Tap, LOG_EPOCH_NS};
use crate::record::{Record, Sink};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

/// Waits until `start` + `run_ns` / `factor` of wall time, in steps of at most 50 ms so that
/// `hurry` (a Ctrl-C) is heard; at once when it is set.
fn wait_until(start: Instant, run_ns: u64, factor: f64, hurry: Option<&AtomicBool>) {
    let due = Duration::from_secs_f64(run_ns as f64 * 1e-9 / factor);
    while let Some(wait) = due.checked_sub(start.elapsed()) {
        if hurry.is_some_and(|h| h.load(Ordering::Relaxed)) {
            break;
        }
        std::thread::sleep(wait.min(Duration::from_millis(50)));
    }
}

/// A sink that paces a run: each cycle waits until the wall clock has caught up with the run's
/// time divided by the factor.
pub struct Pace {
    start: Instant,
    factor: f64,
}

impl Pace {
    /// A pace of `factor` times real time, from now.
    pub fn new(factor: f64) -> Self {
        Pace { start: Instant::now(), factor }
    }
}

impl Sink for Pace {
    fn record(&mut self, rec: &Record) -> crate::Result<()> {
        wait_until(self.start, rec.sample.t_ns, self.factor, None);
        Ok(())
    }
}

/// A tap that paces the messages it passes on: each waits until the wall clock since the tap
/// was made has caught up with its log time divided by the factor.
pub struct Paced {
    inner: Box<dyn Tap>,
    start: Instant,
    factor: f64,
    hurry: &'static AtomicBool,
}

impl Paced {
    /// `inner`, paced to `factor` times real time from now; once `hurry` is set, unpaced.
    pub fn new(inner: Box<dyn Tap>, factor: f64, hurry: &'static AtomicBool) -> Self {
        Paced { inner, start: Instant::now(), factor, hurry }
    }
}

impl Tap for Paced {
    fn schema(&mut self, id: u16, name: &str, text: &str) {
        self.inner.schema(id, name, text);
    }

    fn channel(&mut self, id: u16, schema: u16, topic: &str) {
        self.inner.channel(id, schema, topic);
    }

    fn message(&mut self, channel: u16, log_time_ns: u64, json: &[u8]) {
        wait_until(self.start, log_time_ns.saturating_sub(LOG_EPOCH_NS), self.factor, Some(self.hurry));
        self.inner.message(channel, log_time_ns, json);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Default)]
    struct Times(std::sync::Arc<std::sync::Mutex<Vec<Instant>>>);
    impl Tap for Times {
        fn schema(&mut self, _: u16, _: &str, _: &str) {}
        fn channel(&mut self, _: u16, _: u16, _: &str) {}
        fn message(&mut self, _: u16, _: u64, _: &[u8]) {
            self.0.lock().unwrap().push(Instant::now());
        }
    }

    static CALM: AtomicBool = AtomicBool::new(false);
    static HURRY: AtomicBool = AtomicBool::new(true);

    #[test]
    fn a_paced_tap_passes_a_message_no_earlier_than_its_time_over_the_factor() {
        let times = Times::default();
        let seen = std::sync::Arc::clone(&times.0);
        let mut p = Paced::new(Box::new(times), 4.0, &CALM);
        let t0 = Instant::now();
        // 0.2 s of log time at 4x: 50 ms of wall time.
        p.message(0, LOG_EPOCH_NS + 200_000_000, b"{}");
        let at = seen.lock().unwrap()[0] - t0;
        assert!(at >= Duration::from_millis(49), "{at:?}");
        let mut fast = Paced::new(Box::new(Times::default()), 1.0, &HURRY);
        let t1 = Instant::now();
        fast.message(0, LOG_EPOCH_NS + 3_600_000_000_000, b"{}");
        assert!(t1.elapsed() < Duration::from_secs(1), "a hurried tap does not wait");
    }
}
