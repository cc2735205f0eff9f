//! `haptimap export`: a map JSON file to SVG, GeoJSON, CSV, DXF or (normalised) JSON.

use super::Status;
use anyhow::{bail, Context};
use haptimap::export::{self, Format};
use haptimap::map::ContourMap;
use haptimap::scene::builtin;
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
    let out = a.output.clone().unwrap_or_else(|| export::default_path(&a.map, format));
    if a.output.is_none() && out == a.map {
        bail!("{}: exporting to {format} would overwrite the map itself; give -o FILE", a.map.display());
    }
    // The ground truth of a built-in scene, drawn under SVG and DXF drawings.
    let truth = map
        .source
        .scene
        .as_deref()
        .filter(|_| format.draws_truth())
        .and_then(builtin::by_name)
        .map(|scene| scene.profile().points);
    let path = export::write(&map, format, truth.as_deref(), &out)
        .with_context(|| format!("cannot export {} to {format}", a.map.display()))?;
    if !a.quiet {
        println!("wrote {}", path.display());
    }
    Ok(Status::Ok)
}
