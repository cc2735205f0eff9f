//! The command line: clap arguments, one file per command, and the exit codes.
//!
//! Exit codes: 0 ok; 1 error; 2 usage; 3 finished but data was lost or skipped; 4 an
//! exploration ran but did not reach its goal (its outputs are still written).

mod explore;
mod export;
mod inspect;
mod map;
mod reproduce;
mod scenes;

use clap::{Parser, Subcommand};
use std::process::ExitCode;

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
    /// List the built-in scenes with their size and corners.
    Scenes(scenes::Args),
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
    let result = match cli.command {
        Command::Explore(a) => explore::run(a),
        Command::Export(a) => export::run(a),
        Command::Scenes(a) => scenes::run(a),
        Command::Map(a) => map::run(a),
        Command::Inspect(a) => inspect::run(a),
        Command::Reproduce(a) => reproduce::run(a),
    };
    match result {
        Ok(Status::Ok) => ExitCode::SUCCESS,
        Ok(Status::DataLost) => ExitCode::from(3),
        Ok(Status::NotCompleted) => ExitCode::from(4),
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::from(1)
        }
    }
}

/// Prints a map's corners and, when known, how it compares with `against` (the scene, a truth).
pub fn print_map(
    map: &haptimap::map::ContourMap,
    metrics: Option<&haptimap::eval::MapMetrics>,
    against: &str,
) {
    let corners: Vec<String> = map
        .discontinuities
        .iter()
        .map(|d| {
            format!("{} {:.1}° at ({:.4}, {:.4})", d.kind.as_str(), d.turn_deg, d.position[0], d.position[1])
        })
        .collect();
    println!(
        "  map: {} corners{}{}",
        corners.len(),
        if corners.is_empty() { "" } else { ": " },
        corners.join(", ")
    );
    if let Some(m) = metrics {
        println!(
            "  against {against}: {}/{} corners matched ({} of the right kind), Hausdorff {:.2} mm, turn error ≤ {:.2}°",
            m.corners_matched, m.corners_true, m.kind_correct, m.hausdorff_mm, m.angle_error_deg_max
        );
    }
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
