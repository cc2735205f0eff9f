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
    /// The map file: a 2D map (haptimap.map) or a 3D map (haptimap.map3d, from scan).
    #[arg(value_name = "MAP.json")]
    map: PathBuf,
    /// Output format: svg, geojson, dxf or json for either map; csv for a 2D map; ply (the
    /// contact cloud), obj or stl (the height map's mesh) for a 3D map.
    #[arg(long, short, value_parser = ["svg", "geojson", "csv", "dxf", "json", "ply", "obj", "stl"])]
    format: String,
    /// Output file (default: MAP with its extension replaced by the format's).
    /// (- writes to standard output).
    #[arg(long, short, value_name = "FILE")]
    output: Option<PathBuf>,
    /// Do not print the written path.
    #[arg(long, short)]
    quiet: bool,
}

/// Runs the command.
pub fn run(a: Args) -> anyhow::Result<Status> {
    if is_map3d(&a.map) {
        return run_3d(a);
    }
    let format = <Format as clap::ValueEnum>::from_str(&a.format, false).map_err(|_| {
        super::usage(format!("--format {}: a 2D map exports to svg, geojson, csv, dxf or json", a.format))
    })?;
    let map = ContourMap::load(&a.map)?;
    let to_stdout = a.output.as_deref() == Some(std::path::Path::new("-"));
    let out = a.output.clone().unwrap_or_else(|| export::default_path(&a.map, format));
    if !to_stdout {
        check_output(&a, &out)?;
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

/// Refuses an output that is the input map: named by -o when given, else as the default output
/// (the map's name with the format's extension), with how to choose another.
fn check_output(a: &Args, out: &std::path::Path) -> anyhow::Result<()> {
    let what = if a.output.is_some() {
        "-o"
    } else {
        "the default output (the map's name with the format's extension)"
    };
    haptimap::output::check_collisions(&[(what, out)], &[("input map", &a.map)]).map_err(|e| {
        let hint =
            if a.output.is_none() { "; give another with -o FILE (or -o - for standard output)" } else { "" };
        super::usage(format!("{e}{hint}"))
    })
}

/// Whether the file at `path` is a 3D map: its `format` says `haptimap.map3d` (what it is
/// otherwise, the 2D loader says, with its errors).
fn is_map3d(path: &std::path::Path) -> bool {
    use std::io::Read;
    let mut head = String::new();
    let Ok(f) = std::fs::File::open(path) else { return false };
    let _ = f.take(4096).read_to_string(&mut head);
    let fmt = format!("\"format\": \"{}\"", haptimap::map3d::model::FORMAT);
    head.contains(&fmt)
}

/// `export` of a 3D map.
fn run_3d(a: Args) -> anyhow::Result<Status> {
    use haptimap::export3d::{self, Format3d};
    let format: Format3d = a.format.parse().map_err(|_| {
        super::usage(format!(
            "--format {}: a 3D map exports to ply, obj, stl, svg, geojson, dxf or json",
            a.format
        ))
    })?;
    let map = haptimap::map3d::Map3d::load(&a.map)?;
    let to_stdout = a.output.as_deref() == Some(std::path::Path::new("-"));
    if to_stdout {
        let bytes = export3d::render(&map, format)?;
        std::io::stdout().lock().write_all(&bytes).map_err(super::StdoutError)?;
        return Ok(Status::Ok);
    }
    let out = a.output.clone().unwrap_or_else(|| export3d::default_path(&a.map, format));
    check_output(&a, &out)?;
    let path = export3d::write(&map, format, &out)
        .with_context(|| format!("cannot export {} to {format}", a.map.display()))?;
    if !a.quiet {
        outln!("wrote {}", path.display());
    }
    Ok(Status::Ok)
}
