//! A sink on a thread of its own: the run hands each cycle over and goes on.
//!
//! For a run on a real arm, whose loop must keep its period: the mapper and the log writer (whose
//! zstd chunks, compressed every couple of hundred cycles, take a millisecond) run beside the
//! loop instead of in it. The cycles reach the inner sink in order, and it sees exactly what it
//! would have seen in the loop, so its outputs are the same bytes. An error of the inner sink
//! stops the run at the next cycle handed over (a few cycles after its own), or at the run's end,
//! which waits for the sink to have taken everything.

use super::{Outcome, Record, Sink};
use crate::error::{Error, Result};
use std::sync::mpsc;
use std::sync::{Arc, Mutex};

/// What the loop hands the sink's thread.
enum Msg {
    Cycle(Box<Record>),
    /// The run's end, and where to say that the sink has taken everything.
    Finish(Box<Outcome>, mpsc::Sender<()>),
}

/// `S` on its own thread. [`Threaded::into_inner`] gives it back once the run is over.
pub struct Threaded<S: Sink + Send + 'static> {
    tx: Option<mpsc::Sender<Msg>>,
    thread: Option<std::thread::JoinHandle<(S, Result<()>)>>,
    /// The inner sink's first error, for the loop to stop on.
    failed: Arc<Mutex<Option<Error>>>,
}

impl<S: Sink + Send + 'static> Threaded<S> {
    /// `inner`, run on a thread named `name`.
    ///
    /// # Panics
    /// When the system cannot start a thread.
    pub fn new(mut inner: S, name: &str) -> Self {
        let (tx, rx) = mpsc::channel::<Msg>();
        let failed = Arc::new(Mutex::new(None));
        let seen = Arc::clone(&failed);
        let thread = std::thread::Builder::new()
            .name(name.into())
            .spawn(move || {
                let mut result = Ok(());
                while let Ok(m) = rx.recv() {
                    let (r, done) = match m {
                        Msg::Cycle(rec) => (inner.record(&rec), None),
                        Msg::Finish(outcome, done) => (inner.finish(&outcome), Some(done)),
                    };
                    if let Err(e) = r {
                        *seen.lock().unwrap_or_else(std::sync::PoisonError::into_inner) =
                            Some(Error::Live(format!("{e}")));
                        result = Err(e);
                    }
                    if let Some(done) = done {
                        let _ = done.send(());
                    }
                    if result.is_err() {
                        break;
                    }
                }
                (inner, result)
            })
            .expect("a thread starts");
        Threaded { tx: Some(tx), thread: Some(thread), failed }
    }

    fn error(&self) -> Option<Error> {
        self.failed.lock().unwrap_or_else(std::sync::PoisonError::into_inner).take()
    }

    /// Waits for the thread to take every cycle handed over, and gives the sink back with its
    /// first error, if any.
    ///
    /// # Panics
    /// When the inner sink panicked.
    pub fn into_inner(mut self) -> (S, Result<()>) {
        drop(self.tx.take());
        self.thread.take().expect("joined once").join().expect("the sink's thread does not panic")
    }
}

impl<S: Sink + Send + 'static> Sink for Threaded<S> {
    fn record(&mut self, rec: &Record) -> Result<()> {
        if let Some(e) = self.error() {
            return Err(e);
        }
        if let Some(tx) = &self.tx {
            let _ = tx.send(Msg::Cycle(Box::new(*rec)));
        }
        Ok(())
    }

    /// The run's end: waits until the sink has taken every cycle and its end (the loop is over:
    /// nothing waits on it any more), so that its error is the run's.
    fn finish(&mut self, outcome: &Outcome) -> Result<()> {
        if let Some(tx) = &self.tx {
            let (done, wait) = mpsc::channel();
            if tx.send(Msg::Finish(Box::new(outcome.clone()), done)).is_ok() {
                let _ = wait.recv();
            }
        }
        match self.error() {
            Some(e) => Err(e),
            None => Ok(()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Notes the times of the cycles it takes; fails at the `fail_at`-th.
    struct Times {
        seen: Vec<u64>,
        finished: bool,
        fail_at: usize,
    }

    impl Sink for Times {
        fn record(&mut self, rec: &Record) -> Result<()> {
            if self.seen.len() == self.fail_at {
                return Err(Error::Live("the disk is full".into()));
            }
            self.seen.push(rec.sample.t_ns);
            Ok(())
        }
        fn finish(&mut self, _outcome: &Outcome) -> Result<()> {
            self.finished = true;
            Ok(())
        }
    }

    /// A stool run's cycles, each handed to `sinks`.
    fn stool_run(sinks: &mut [&mut dyn Sink]) -> Result<Outcome> {
        let cfg = crate::config::RunConfig::new(crate::scene::builtin::stool(), crate::control::Method::M1);
        crate::session::simulate(&cfg, sinks, &mut crate::explore::Quiet)
    }

    #[test]
    fn every_cycle_reaches_the_inner_sink_in_order_and_then_its_finish() {
        let mut plain = Times { seen: vec![], finished: false, fail_at: usize::MAX };
        let mut beside = Threaded::new(Times { seen: vec![], finished: false, fail_at: usize::MAX }, "test");
        stool_run(&mut [&mut plain, &mut beside]).unwrap();
        let (inner, r) = beside.into_inner();
        assert!(r.is_ok());
        assert!(plain.seen.len() > 5000);
        assert_eq!(inner.seen, plain.seen);
        assert!(inner.finished && plain.finished);
    }

    #[test]
    fn an_error_of_the_inner_sink_stops_the_run_and_comes_back() {
        let mut beside = Threaded::new(Times { seen: vec![], finished: false, fail_at: 3 }, "test");
        let err = stool_run(&mut [&mut beside]).expect_err("the run stops");
        assert!(err.to_string().contains("the disk is full"), "{err}");
        let (inner, r) = beside.into_inner();
        assert_eq!(inner.seen.len(), 3);
        assert!(r.is_err());
    }
}
