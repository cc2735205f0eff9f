//! `haptimap reproduce`: the paper's Table I — three objects, two methods — with the figure,
//! the metrics table and the claims checked.

use super::Status;
use haptimap::reproduce::{self, Options, Progress};
use haptimap::sim::NoisePreset;
use indicatif::{MultiProgress, ProgressBar, ProgressStyle};
use std::path::PathBuf;

/// Arguments of `haptimap reproduce`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Output directory.
    #[arg(long, value_name = "DIR", default_value = "maps/paper")]
    out: PathBuf,
    /// Seed of every run.
    #[arg(long, default_value_t = 0, value_parser = super::args::seed, allow_negative_numbers = true)]
    seed: u64,
    /// Sensor model preset.
    #[arg(long, value_enum, default_value_t = NoisePreset::None)]
    noise: NoisePreset,
    /// Runs at once (1 to 64; default: the number of cores, at most the six runs); the outputs
    /// do not depend on it.
    #[arg(long, value_name = "N", value_parser = super::args::jobs, allow_negative_numbers = true)]
    jobs: Option<usize>,
    /// Do not write the runs' MCAP logs.
    #[arg(long)]
    no_log: bool,
    /// No progress bars and no summary.
    #[arg(long, short)]
    quiet: bool,
}

struct Bars {
    bars: Vec<ProgressBar>,
}

impl Progress for Bars {
    fn run(&self, i: usize, fraction: f64) {
        if let Some(b) = self.bars.get(i) {
            b.set_position((fraction * 1000.0) as u64);
        }
    }
    fn done(&self, i: usize, completed: bool) {
        if let Some(b) = self.bars.get(i) {
            b.set_position(1000);
            b.finish_with_message(if completed { "completed" } else { "NOT completed" });
        }
    }
}

/// Runs the command.
pub fn run(a: Args) -> anyhow::Result<Status> {
    let mut opts =
        Options { out: a.out.clone(), seed: a.seed, noise: a.noise, logs: !a.no_log, ..Options::default() };
    if let Some(j) = a.jobs {
        opts.jobs = j;
    }
    let multi = MultiProgress::new();
    let style = ProgressStyle::with_template("{prefix:<12} [{bar:40}] {percent:>3}% {msg}")
        .expect("valid template")
        .progress_chars("=> ");
    let bars: Vec<ProgressBar> = if a.quiet {
        Vec::new()
    } else {
        reproduce::configs(opts.seed, opts.noise)
            .iter()
            .map(|c| {
                let b = multi.add(ProgressBar::new(1000));
                b.set_style(style.clone());
                b.set_prefix(format!("{}-{}", c.scene.name, c.control.method.as_str()));
                b
            })
            .collect()
    };
    let report = reproduce::reproduce(&opts, &Bars { bars })?;
    if !a.quiet {
        let sim: f64 = report.rows.iter().map(|r| r.sim_time_s).sum();
        outln!(
            "reproduced Table I in {}: {} runs, {:.1} s simulated in {:.2} s wall ({} jobs)",
            opts.out.display(),
            report.rows.len(),
            sim,
            report.total_wall_s,
            report.jobs
        );
        for c in &report.claims {
            outln!("  claim ({}), {}: \"{}\"", c.id, c.verdict, c.statement);
        }
        // Every file written: the figure, the tables, the claims, the timing, and each run's
        // map, plots and log.
        let summary = [
            "table1.png",
            "table1.svg",
            "metrics.md",
            "metrics.json",
            "claims.md",
            "timing.md",
            "timing.json",
        ];
        for name in summary {
            outln!("  wrote {}", opts.out.join(name).display());
        }
        let runs = report.written.iter().filter(|p| !summary.iter().any(|n| opts.out.join(n) == **p)).count();
        outln!("  wrote {runs} files of the six runs (their maps, plots and logs) in {}", opts.out.display());
    }
    let all = report.rows.iter().all(|r| r.completed);
    Ok(if all { Status::Ok } else { Status::NotCompleted })
}
