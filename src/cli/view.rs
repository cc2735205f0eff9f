//! `--view`: the live view's server for a command, and what it says it served at the end.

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
    let c = view.stop();
    if !quiet {
        let drops = if c.dropped + c.server_dropped == 0 {
            "none dropped".to_string()
        } else {
            format!(
                "{} dropped, oldest first ({} by the server falling behind the run, {} from the queues of {} slow client(s))",
                c.dropped + c.server_dropped,
                c.server_dropped,
                c.dropped,
                c.slow_clients
            )
        };
        let cut = if c.cut == 0 {
            String::new()
        } else {
            format!("; {} client(s) still not reading at the end lost what was queued for them", c.cut)
        };
        errln!("view: {} messages served to {} client(s) over the run; {drops}{cut}", c.sent, c.clients);
    }
}
