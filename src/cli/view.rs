//! `--view` and `--realtime`: the live view's server for a command, and the pace of a run.

use haptimap::record::{Record, Sink};
use haptimap::view::View;

/// Where `--view` listens when given no address: Foxglove's default connection.
pub const DEFAULT_ADDR: &str = "127.0.0.1:8765";

/// Starts the view on `addr` if asked, and says where to connect.
///
/// # Errors
/// The address cannot be listened on (a busy port): a usage error naming it.
pub fn start(addr: Option<&str>, name: &str, quiet: bool) -> anyhow::Result<Option<View>> {
    let Some(addr) = addr else { return Ok(None) };
    let view = View::start(addr, &format!("haptimap {name}")).map_err(|e| super::usage(e.to_string()))?;
    if !quiet {
        errln!("view: ws://{} (in Foxglove: Open connection, Foxglove WebSocket, that address)", view.addr());
    }
    Ok(Some(view))
}

/// Stops the view, saying what it served.
pub fn stop(view: Option<View>, quiet: bool) {
    let Some(view) = view else { return };
    if !quiet {
        errln!("view: {} messages served to {} connected client(s)", view.sent(), view.clients());
    }
    view.stop();
}

/// A sink that paces a run: each cycle waits until the wall clock has caught up with the run's
/// time divided by the factor.
pub struct Pace {
    start: std::time::Instant,
    factor: f64,
}

impl Pace {
    /// A pace of `factor` times real time, from now.
    pub fn new(factor: f64) -> Self {
        Pace { start: std::time::Instant::now(), factor }
    }
}

impl Sink for Pace {
    fn record(&mut self, rec: &Record) -> haptimap::Result<()> {
        let due = std::time::Duration::from_secs_f64(rec.sample.t_ns as f64 * 1e-9 / self.factor);
        if let Some(wait) = due.checked_sub(self.start.elapsed()) {
            std::thread::sleep(wait);
        }
        Ok(())
    }
}
