//! The command line: clap arguments, one file per command, and the exit codes.
//!
//! Exit codes: 0 ok; 1 error; 2 usage (a bad flag or value); 3 finished but data was lost or
//! skipped; 4 an exploration ran but did not reach its goal (its outputs are still written), or
//! a sweep was stopped before all its runs ran.
//! Standard output that goes away (a closed pipe: `haptimap scenes | head -1`) ends the command
//! quietly with 0, as ripgrep does; any other failure to write it is an error.

/// Writes a line to standard output; a failed write ends the command with a [`StdoutError`].
macro_rules! outln {
    ($($t:tt)*) => {
        $crate::cli::out_line(format_args!($($t)*))?
    };
}

/// Writes a line to standard error; if that fails too there is nowhere left to say so.
macro_rules! errln {
    ($($t:tt)*) => {
        $crate::cli::err_line(format_args!($($t)*))
    };
}

mod args;
mod completions;
mod explore;
mod export;
mod inspect;
mod live;
mod map;
mod reproduce;
mod scan;
mod scenes;
mod sim_robot;
mod sweep;
mod view;

use clap::{Parser, Subcommand};
use std::io::Write;
use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, Ordering};

/// Set by the first Ctrl-C or SIGTERM of a command that stops gracefully.
static STOP: AtomicBool = AtomicBool::new(false);
/// Whether the running command stops gracefully on a first signal (see [`stop_requested`]).
static GRACEFUL: AtomicBool = AtomicBool::new(false);

/// Ctrl-C and SIGTERM: a command that asked for [`stop_requested`] stops at the next control
/// cycle and closes its logs properly; a second signal, or any signal to another command, removes
/// the temporary files in flight and exits with 130. A file-size limit (SIGXFSZ) makes a write
/// fail with an error instead of killing the process, so the failed run replaces no output.
fn install_signal_handlers() {
    // If a handler cannot be set, the signals keep their default meaning.
    let _ = ctrlc::set_handler(|| {
        if GRACEFUL.load(Ordering::SeqCst) && !STOP.swap(true, Ordering::SeqCst) {
            return;
        }
        haptimap::output::remove_temporaries();
        std::process::exit(130);
    });
    #[cfg(unix)]
    // SAFETY: setting a signal's disposition to "ignore" has no preconditions.
    unsafe {
        libc::signal(libc::SIGXFSZ, libc::SIG_IGN);
    }
}

/// The flag a first Ctrl-C or SIGTERM sets; the command asking for it stops gracefully.
pub fn stop_requested() -> &'static AtomicBool {
    GRACEFUL.store(true, Ordering::SeqCst);
    &STOP
}

/// Writing to standard output failed.
#[derive(Debug)]
pub struct StdoutError(pub std::io::Error);

impl std::fmt::Display for StdoutError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "cannot write to standard output: {}", self.0)
    }
}

impl std::error::Error for StdoutError {}

/// A flag's value that cannot be used (found after parsing: outputs that collide): exit 2.
#[derive(Debug)]
pub struct UsageError(pub String);

impl std::fmt::Display for UsageError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for UsageError {}

/// A usage error with `message`.
pub fn usage(message: impl Into<String>) -> anyhow::Error {
    UsageError(message.into()).into()
}

/// One line to standard output.
pub fn out_line(args: std::fmt::Arguments<'_>) -> Result<(), StdoutError> {
    let mut o = std::io::stdout().lock();
    o.write_fmt(args).and_then(|_| o.write_all(b"\n")).map_err(StdoutError)
}

/// Flushes standard output.
pub fn out_flush() -> Result<(), StdoutError> {
    std::io::stdout().lock().flush().map_err(StdoutError)
}

/// One line to standard error (failures ignored: there is nowhere else to report them).
pub fn err_line(args: std::fmt::Arguments<'_>) {
    let mut e = std::io::stderr().lock();
    let _ = e.write_fmt(args).and_then(|_| e.write_all(b"\n"));
}

/// Explore unknown surfaces by touch and draw contour maps of them.
#[derive(Debug, Parser)]
#[command(name = "haptimap", version, about, long_about = None, propagate_version = true)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
#[allow(clippy::large_enum_variant)] // parsed once
enum Command {
    /// Simulate an exploration run and map it: write the map, its SVG, plots, logs and metrics.
    Explore(explore::Args),
    /// Export a map file to SVG, GeoJSON, CSV, DXF (R12) or JSON.
    Export(export::Args),
    /// Map a recorded log offline: haptimap's own MCAP logs, ROS 2 bags (MCAP storage).
    Map(map::Args),
    /// Show what an MCAP log holds: channels, counts, rates, metadata, damage.
    Inspect(inspect::Args),
    /// Reproduce the paper's Table I: 3 objects x 2 methods, figure, metrics, claims.
    Reproduce(reproduce::Args),
    /// Run batches over scenes x methods x speeds x seeds x noise: table, summary, speed figure.
    Sweep(sweep::Args),
    /// Scan a 3D scene with a raster of touch sweeps: a 3D map with creases, height map, contours.
    Scan(scan::Args),
    /// Explore with a real arm through ROS 2 (a force or compliance controller), mapping as it goes.
    Live(live::Args),
    /// Serve the simulator as a ROS 2 robot (wrench and /tf out, targets in), to try `live`.
    SimRobot(sim_robot::Args),
    /// List the built-in scenes with their size and corners.
    Scenes(scenes::Args),
    /// Print a shell completion script (bash, zsh, fish, elvish, powershell).
    Completions(completions::Args),
    /// Print the manual page (roff), or write one per command into a directory.
    Man(completions::ManArgs),
}

/// What a command reports besides errors.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Status {
    /// Everything went as asked.
    Ok,
    /// Finished, but some input data was lost or skipped.
    DataLost,
    /// An exploration ended without reaching its goal.
    NotCompleted,
}

/// Parses the command line, runs the command and returns its exit code.
pub fn main() -> ExitCode {
    let cli = Cli::parse();
    install_signal_handlers();
    let result = match cli.command {
        Command::Explore(a) => explore::run(a),
        Command::Export(a) => export::run(a),
        Command::Scenes(a) => scenes::run(a),
        Command::Map(a) => map::run(a),
        Command::Inspect(a) => inspect::run(a),
        Command::Reproduce(a) => reproduce::run(a),
        Command::Sweep(a) => sweep::run(a),
        Command::Scan(a) => scan::run(a),
        Command::Live(a) => live::run(a),
        Command::SimRobot(a) => sim_robot::run(a),
        Command::Completions(a) => completions::run(a),
        Command::Man(a) => completions::man(a),
    };
    let result = result.and_then(|s| out_flush().map(|_| s).map_err(anyhow::Error::from));
    match result {
        Ok(Status::Ok) => ExitCode::SUCCESS,
        Ok(Status::DataLost) => ExitCode::from(3),
        Ok(Status::NotCompleted) => ExitCode::from(4),
        Err(e) => match e.downcast_ref::<StdoutError>() {
            Some(StdoutError(io)) if io.kind() == std::io::ErrorKind::BrokenPipe => ExitCode::SUCCESS,
            _ => {
                errln!("error: {e:#}");
                ExitCode::from(if e.downcast_ref::<UsageError>().is_some() { 2 } else { 1 })
            }
        },
    }
}

/// The clap definition, for completions and the manual.
pub fn command() -> clap::Command {
    <Cli as clap::CommandFactory>::command()
}

/// The files of `files` that are already there (to say which an unfinished run replaces).
pub fn existing(files: &haptimap::output::Batch) -> Vec<std::path::PathBuf> {
    files.paths().into_iter().filter(|p| p.exists()).collect()
}

/// Says on standard error that an unfinished run's outputs replaced `replaced` (files an earlier
/// run of the same name wrote), if any.
pub fn say_replaced(replaced: &[std::path::PathBuf]) {
    if !replaced.is_empty() {
        errln!(
            "warning: the outputs of this unfinished run replaced {} files of an earlier run of the same name: {}",
            replaced.len(),
            replaced.iter().map(|p| p.display().to_string()).collect::<Vec<_>>().join(", ")
        );
    }
}

/// Prints a map's corners and, when known, how it compares with `against` (the scene, a truth).
///
/// # Errors
/// When standard output cannot be written.
pub fn print_map(
    map: &haptimap::map::ContourMap,
    metrics: Option<&haptimap::eval::MapMetrics>,
    against: &str,
) -> Result<(), StdoutError> {
    let corners: Vec<String> = map
        .discontinuities
        .iter()
        .map(|d| {
            format!("{} {:.1}° at ({:.4}, {:.4})", d.kind.as_str(), d.turn_deg, d.position[0], d.position[1])
        })
        .collect();
    outln!(
        "  map: {} corners{}{}",
        corners.len(),
        if corners.is_empty() { "" } else { ": " },
        corners.join(", ")
    );
    if let Some(m) = metrics {
        outln!(
            "  against {against}: {}/{} corners matched ({} of the right kind), Hausdorff {:.2} mm, turn error ≤ {:.2}°",
            m.corners_matched, m.corners_true, m.kind_correct, m.hausdorff_mm, m.angle_error_deg_max
        );
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::CommandFactory;

    #[test]
    fn clap_definition_is_consistent() {
        Cli::command().debug_assert();
    }
}
