//! `haptimap sweep`: batches of runs over scenes × methods × speeds × seeds × noise presets, in
//! parallel, whole or one shard of the plan; `haptimap sweep merge` joins the shards' outputs.

use super::Status;
use haptimap::control::Method;
use haptimap::sim::NoisePreset;
use haptimap::sweep::plan::{Axes, Plan, Shard};
use haptimap::sweep::{self, Options, Progress, Row, Sweep};
use indicatif::{ProgressBar, ProgressStyle};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

/// Arguments of `haptimap sweep`.
#[derive(Debug, clap::Args)]
#[command(args_conflicts_with_subcommands = true)]
pub struct Args {
    #[command(subcommand)]
    command: Option<SweepCommand>,
    /// Scenes, comma-separated: built-in names (stool, triangle, box) or scene JSON files
    /// [default: stool,triangle,box].
    #[arg(long, value_name = "NAME|FILE,…", value_delimiter = ',', conflicts_with = "plan")]
    scenes: Vec<String>,
    /// Controllers, comma-separated: m1, m2 (the paper's), m3 (ours) [default: m1,m2].
    #[arg(long, value_name = "METHOD,…", value_enum, value_delimiter = ',', conflicts_with = "plan")]
    methods: Vec<Method>,
    /// Speeds along the surface, comma-separated (m/s, each 0 < V ≤ 0.25) [default: 0.02].
    #[arg(long, value_name = "M_PER_S,…", value_delimiter = ',', value_parser = super::args::speed, allow_negative_numbers = true, conflicts_with = "plan")]
    speeds: Vec<f64>,
    /// Seeds, comma-separated (whole numbers ≥ 0) [default: 0].
    #[arg(long, value_name = "N,…", value_delimiter = ',', value_parser = super::args::seed, allow_negative_numbers = true, conflicts_with = "plan")]
    seeds: Vec<u64>,
    /// Sensor presets, comma-separated [default: none].
    #[arg(long, value_name = "PRESET,…", value_enum, value_delimiter = ',', conflicts_with = "plan")]
    noise: Vec<NoisePreset>,
    /// Desired normal force of every run (N, 0.5 to 50) [default: 10].
    #[arg(long, value_name = "N", value_parser = super::args::force, allow_negative_numbers = true, conflicts_with = "plan")]
    force: Option<f64>,
    /// Time limit of every run (simulated s, up to 3600) [default: 300].
    #[arg(long, value_name = "S", value_parser = super::args::duration, allow_negative_numbers = true, conflicts_with = "plan")]
    max_time: Option<f64>,
    /// The axes from a JSON file instead of the flags above (scene files relative to it).
    #[arg(long, value_name = "FILE")]
    plan: Option<PathBuf>,
    /// Run only the K-th of N slices of the plan (run i goes to slice i mod N + 1), 1 ≤ K ≤ N ≤ 10000.
    #[arg(long, value_name = "K/N", value_parser = Shard::parse)]
    shard: Option<Shard>,
    /// Runs at once (1 to 64; default: the number of cores); the outputs do not depend on it.
    #[arg(long, value_name = "N", value_parser = super::args::jobs, allow_negative_numbers = true)]
    jobs: Option<usize>,
    /// Output directory.
    #[arg(long, value_name = "DIR", default_value = "maps/sweep")]
    out: PathBuf,
    /// No progress bar and no summary.
    #[arg(long, short)]
    quiet: bool,
}

#[derive(Debug, clap::Subcommand)]
enum SweepCommand {
    /// Join the outputs of every shard of a plan into the outputs of the whole plan.
    Merge(MergeArgs),
}

/// Arguments of `haptimap sweep merge`.
#[derive(Debug, clap::Args)]
struct MergeArgs {
    /// The shards' output folders (or their sweep.json files), one per shard, any order.
    #[arg(required = true, value_name = "DIR")]
    dirs: Vec<PathBuf>,
    /// Output directory.
    #[arg(long, value_name = "DIR", default_value = "maps/sweep")]
    out: PathBuf,
    /// No summary.
    #[arg(long, short)]
    quiet: bool,
}

/// The progress bar and the stop request.
struct Bar {
    bar: Option<ProgressBar>,
    stop: &'static AtomicBool,
    not_completed: AtomicUsize,
}

impl Progress for Bar {
    fn done(&self, row: &Row) {
        let failed = row.result.as_ref().is_some_and(|m| !m.completed);
        let n = self.not_completed.fetch_add(usize::from(failed), Ordering::Relaxed) + usize::from(failed);
        if let Some(b) = &self.bar {
            b.inc(1);
            b.set_message(format!("{n} not completed"));
        }
    }

    fn should_stop(&self) -> bool {
        self.stop.load(Ordering::Relaxed)
    }
}

/// `given`, or `default` when the flag was not given.
fn or<T: Clone>(given: &[T], default: Vec<T>) -> Vec<T> {
    if given.is_empty() {
        default
    } else {
        given.to_vec()
    }
}

impl Args {
    /// The axes the flags give.
    fn axes(&self) -> Axes {
        let d = Axes::default();
        Axes {
            scenes: or(&self.scenes, d.scenes),
            methods: or(&self.methods, d.methods),
            speeds: or(&self.speeds, d.speeds),
            seeds: or(&self.seeds, d.seeds),
            noise: or(&self.noise, d.noise),
            force: self.force.unwrap_or(d.force),
            max_time: self.max_time.unwrap_or(d.max_time),
        }
    }
}

/// A plan's refusal of an axis given by a flag, as a usage error naming the flag.
fn flag_error(e: haptimap::Error) -> anyhow::Error {
    match e {
        haptimap::Error::ConfigInvalid { field, reason } if field == "plan" => {
            super::usage(format!("the flags give {reason} (scenes × methods × speeds × seeds × noise)"))
        }
        haptimap::Error::ConfigInvalid { field, reason } => {
            super::usage(format!("--{}: {reason}", field.replace('_', "-")))
        }
        other => other.into(),
    }
}

/// Refuses outputs that would overwrite an input (the plan, a scene file, a shard's sweep).
fn check_outputs(out: &Path, inputs: &[(&str, &Path)]) -> anyhow::Result<()> {
    let paths = Sweep::output_paths(out);
    let named: Vec<(String, &Path)> =
        paths.iter().map(|p| (format!("output {}", p.display()), p.as_path())).collect();
    let named: Vec<(&str, &Path)> = named.iter().map(|(w, p)| (w.as_str(), *p)).collect();
    haptimap::output::check_collisions(&named, inputs).map_err(|e| super::usage(e.to_string()))
}

/// Runs the command.
pub fn run(a: Args) -> anyhow::Result<Status> {
    if let Some(SweepCommand::Merge(m)) = a.command {
        return merge(m);
    }
    let wall = std::time::Instant::now();
    let plan = match &a.plan {
        Some(p) => Plan::load(p)?,
        None => Plan::new(&a.axes()).map_err(flag_error)?,
    };
    let mut inputs: Vec<(&str, &Path)> =
        plan.scene_files.iter().map(|p| ("scene file", p.as_path())).collect();
    if let Some(p) = &a.plan {
        inputs.push(("--plan file", p));
    }
    check_outputs(&a.out, &inputs)?;
    let mut opts = Options { shard: a.shard.unwrap_or(Shard::WHOLE), ..Options::default() };
    if let Some(j) = a.jobs {
        opts.jobs = j;
    }
    let selected = plan.shard(opts.shard).count();
    let bar = (!a.quiet).then(|| {
        let b = ProgressBar::new(selected as u64);
        b.set_style(
            ProgressStyle::with_template("sweep [{bar:40}] {pos}/{len} runs, {msg} ({elapsed}, ETA {eta})")
                .expect("valid template")
                .progress_chars("=> "),
        );
        b
    });
    let progress = Bar { bar, stop: super::stop_requested(), not_completed: AtomicUsize::new(0) };
    let result = sweep::run(&plan, &opts, &progress)?;
    if let Some(b) = &progress.bar {
        b.finish_and_clear();
    }
    let written = result.write(&a.out)?;
    let not_run = result.not_run();
    if !a.quiet {
        let ran: Vec<_> = result.rows.iter().filter_map(|r| r.result.as_ref()).collect();
        let of = match result.shard {
            Some(sh) => format!("shard {sh}: {selected} of the plan's {} runs", plan.runs.len()),
            None => format!("{} runs", plan.runs.len()),
        };
        outln!(
            "sweep {} ({of}): {} ran, {} completed, {} did not; {:.1} s simulated in {:.1} s wall ({} jobs)",
            plan.hash,
            ran.len(),
            ran.iter().filter(|m| m.completed).count(),
            ran.iter().filter(|m| !m.completed).count(),
            ran.iter().map(|m| m.sim_time_s).sum::<f64>(),
            wall.elapsed().as_secs_f64(),
            opts.jobs.clamp(1, selected.max(1)),
        );
        for p in &written {
            outln!("  wrote {}", p.display());
        }
    }
    if not_run > 0 {
        // Said on standard error even with -q: exit 4 alone does not say why.
        errln!(
            "haptimap: sweep stopped: {not_run} of its {selected} runs did not run (`ran` is false in sweep.csv and sweep.json)"
        );
        return Ok(Status::NotCompleted);
    }
    Ok(Status::Ok)
}

/// `haptimap sweep merge`.
fn merge(m: MergeArgs) -> anyhow::Result<Status> {
    let files: Vec<PathBuf> =
        m.dirs.iter().map(|d| if d.is_dir() { d.join("sweep.json") } else { d.clone() }).collect();
    let inputs: Vec<(&str, &Path)> = files.iter().map(|p| ("shard sweep", p.as_path())).collect();
    check_outputs(&m.out, &inputs)?;
    let parts =
        files.iter().map(|p| Ok((p.clone(), Sweep::load(p)?))).collect::<haptimap::Result<Vec<_>>>()?;
    let merged = sweep::merge(&parts)?;
    let written = merged.write(&m.out)?;
    if !m.quiet {
        outln!(
            "merged {} shard{} of sweep {}: {} runs",
            parts.len(),
            if parts.len() == 1 { "" } else { "s" },
            merged.plan_hash,
            merged.rows.len()
        );
        for p in &written {
            outln!("  wrote {}", p.display());
        }
    }
    Ok(Status::Ok)
}
