//! `haptimap export`: a map JSON file to SVG, GeoJSON, CSV, DXF or (normalised) JSON.

use super::Status;
use anyhow::Context;
use haptimap::export::{self, Format};
use haptimap::map::ContourMap;
use haptimap::scene::builtin;
use std::io::Write;
use std::path::PathBuf;

/// Arguments of `haptimap export`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The map file (a `haptimap.map` JSON document).
    #[arg(value_name = "MAP.json")]
    map: PathBuf,
    /// Output format.
    #[arg(long, short, value_enum)]
    format: Format,
    /// Output file (default: MAP with its extension replaced by the format's).
    /// (`-` writes to standard output).
    #[arg(long, short, value_name = "FILE")]
    output: Option<PathBuf>,
    /// Do not print the written path.
    #[arg(long, short)]
    quiet: bool,
}

/// Runs the command.
pub fn run(a: Args) -> anyhow::Result<Status> {
    let format = a.format;
    let map = ContourMap::load(&a.map)?;
    let to_stdout = a.output.as_deref() == Some(std::path::Path::new("-"));
    let out = a.output.clone().unwrap_or_else(|| export::default_path(&a.map, format));
    if !to_stdout {
        haptimap::output::check_collisions(&[("-o", &out)], &[("input map", &a.map)])
            .map_err(|e| super::usage(e.to_string()))?;
    }
    // The ground truth of a built-in scene, drawn under SVG and DXF drawings.
    let truth = map
        .source
        .scene
        .as_deref()
        .filter(|_| format.draws_truth())
        .and_then(builtin::by_name)
        .map(|scene| scene.profile().points);
    if to_stdout {
        let bytes = export::render(&map, format, truth.as_deref());
        std::io::stdout().lock().write_all(&bytes).map_err(super::StdoutError)?;
        return Ok(Status::Ok);
    }
    let path = export::write(&map, format, truth.as_deref(), &out)
        .with_context(|| format!("cannot export {} to {format}", a.map.display()))?;
    if !a.quiet {
        outln!("wrote {}", path.display());
    }
    Ok(Status::Ok)
}
