//! Sweeps: batches of simulated runs over scenes × methods × speeds × seeds × noise presets,
//! run in parallel, measured, and written as one table, a summary and the speed-limit figure.
//!
//! Start with a [`plan::Plan`] (from [`plan::Axes`] or a plan file), then [`run`] it — whole or
//! one [`plan::Shard`] of it — into a [`Sweep`], and [`Sweep::write`] that into a folder:
//! `sweep.csv` and `sweep.json` (a [`Row`] per run), `sweep.md` (completion and peak force by
//! speed, and where the aborts happened) and `sweep-speed.{png,svg}` ([`crate::plot::speed`]).
//! Each run goes through [`crate::session::Recorder::explore`]: explored, mapped and evaluated
//! against its scene, with no files of its own. [`merge`] joins the `sweep.json` of every shard
//! of a plan into the sweep the whole plan gives.
//!
//! Every run is seeded and independent, so a sweep's outputs are the same bytes whatever the
//! number of jobs, the order the runs finish in, or how the plan was sharded — all but the wall
//! times (`wall_time_s`: the last field of each row of `sweep.json` and the last column of
//! `sweep.csv`), which nothing else depends on.

pub mod plan;
pub mod table;

use crate::error::{Error, Result};
use crate::explore::{LastRecord, Quiet};
use crate::geometry::polyline::arc_param;
use crate::session::Recorder;
use crate::session::RunMetrics;
use crate::sim::PLANE;
use plan::{Axes, Plan, PlannedRun, Shard};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

/// `sweep.json`'s format name.
pub const FORMAT: &str = "haptimap.sweep";
/// `sweep.json`'s format version.
pub const VERSION: u32 = 1;
/// A run that ends with its roller axis within the roller's radius and this of a true corner
/// ended at that corner \[m\] (the corner window of `reproduce`'s claims).
pub const CORNER_WINDOW: f64 = 0.010;
/// The largest `sweep.json` [`merge`] reads \[bytes\].
const MAX_SWEEP_FILE: u64 = 256 << 20;

/// How to run a plan.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Options {
    /// Runs at once (default: the number of cores).
    pub jobs: usize,
    /// The slice of the plan to run (default: all of it).
    pub shard: Shard,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            jobs: std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1),
            shard: Shard::WHOLE,
        }
    }
}

/// Progress of a sweep, for a display, and its stop request.
pub trait Progress: Sync {
    /// A run ended (rows arrive in the order runs finish, not the plan's).
    fn done(&self, _row: &Row) {}
    /// Polled before each run starts: true starts no more runs (the ones in flight finish).
    fn should_stop(&self) -> bool {
        false
    }
}

/// No display, no stop.
pub struct Silent;
impl Progress for Silent {}

/// One run of a sweep: what it was, and what it measured if it ran.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Row {
    /// Its place in the plan, from 0.
    pub index: usize,
    /// `<scene>-<method>-<speed>-s<seed>-<noise>`.
    pub id: String,
    /// Scene name.
    pub scene: String,
    /// `m1`, `m2`.
    pub method: String,
    /// Speed along the surface \[m/s\].
    pub speed_m_s: f64,
    /// Seed.
    pub seed: u64,
    /// Sensor preset.
    pub noise: String,
    /// Whether it ran (false: the sweep was stopped before it started).
    pub ran: bool,
    /// Its figures, when it ran.
    #[serde(flatten)]
    pub result: Option<Measured>,
}

/// What a run measured. Force figures are the simulator's true contact force from the end of
/// the initial press (as `explore --metrics-json`), map figures against the scene's ground
/// truth over the explored span.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Measured {
    /// Reached the goal.
    pub completed: bool,
    /// Why not (`Outcome.stop.abort_reason()`), `null` when completed.
    pub abort_reason: Option<String>,
    /// When it stopped \[s\] (not completed only).
    pub abort_t_s: Option<f64>,
    /// Where the roller axis was when it stopped, x \[m\] (measured pose; not completed only).
    pub abort_x_m: Option<f64>,
    /// … and z \[m\].
    pub abort_z_m: Option<f64>,
    /// Where along the scene it stopped, by its true corners (numbered from 1 in traversal
    /// order): `corner 1 (concave)` with the roller axis within r + 10 mm of it, else on the
    /// faces `before corner 1`, `after corner 2 (convex)`; `null` when completed.
    pub abort_place: Option<String>,
    /// RMS of |F| − F_des in contact \[N\].
    pub rms_force_error_n: f64,
    /// Peak true contact force \[N\].
    pub max_force_n: f64,
    /// Fraction of cycles in contact.
    pub contact_fraction: f64,
    /// Times contact was lost.
    pub contact_losses: u32,
    /// Hausdorff distance of the map to the explored span of the scene \[mm\].
    pub hausdorff_mm: f64,
    /// True corners in the explored span.
    pub corners_true: usize,
    /// Of them, matched by a map corner.
    pub corners_matched: usize,
    /// Map corners that match no true corner.
    pub corners_false: usize,
    /// Largest turn error over the matched corners \[deg\] (0 when none matched).
    pub angle_error_deg_max: f64,
    /// Largest position error over the matched corners \[mm\] (0 when none matched).
    pub position_error_mm_max: f64,
    /// Simulated time \[s\].
    pub sim_time_s: f64,
    /// Wall time of the run, mapping and evaluation included \[s\]: the one figure that varies.
    pub wall_time_s: f64,
}

/// A sweep: the plan it ran and a row per run of it (of one shard of it), in the plan's order.
/// This is `sweep.json`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Sweep {
    /// [`FORMAT`].
    pub format: String,
    /// [`VERSION`].
    pub version: u32,
    /// The plan's axes, scenes by name.
    pub plan: Axes,
    /// The plan's hash ([`Plan::hash`]).
    pub plan_hash: String,
    /// Runs in the whole plan.
    pub runs_total: usize,
    /// The shard these rows are, when the plan was sharded.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shard: Option<Shard>,
    /// The rows, by index.
    pub rows: Vec<Row>,
}

impl Sweep {
    /// Runs that did not run (the sweep was stopped).
    pub fn not_run(&self) -> usize {
        self.rows.iter().filter(|r| !r.ran).count()
    }

    /// The outputs in `dir`, in the order [`Sweep::write`] writes them.
    pub fn output_paths(dir: &Path) -> Vec<PathBuf> {
        ["sweep.csv", "sweep.json", "sweep.md", "sweep-speed.svg", "sweep-speed.png"]
            .iter()
            .map(|n| dir.join(n))
            .collect()
    }

    /// Writes `sweep.csv`, `sweep.json`, `sweep.md` and the figure `sweep-speed.{svg,png}`
    /// into `dir`, all renamed into place together.
    ///
    /// # Errors
    /// [`Error::Io`] or [`Error::Plot`]; then nothing is replaced.
    pub fn write(&self, dir: &Path) -> Result<Vec<PathBuf>> {
        let paths = Sweep::output_paths(dir);
        let mut batch = crate::output::Batch::new();
        batch.write(&paths[0], table::csv(&self.rows).as_bytes())?;
        let json = serde_json::to_string_pretty(self).expect("a sweep serialises") + "\n";
        batch.write(&paths[1], json.as_bytes())?;
        batch.write(&paths[2], table::markdown(self).as_bytes())?;
        let abort = crate::control::SafetyLimits::for_force(self.plan.force).abort_force;
        crate::plot::speed::write(&mut batch, &dir.join("sweep-speed"), &table::speed_curves(self), abort)?;
        batch.commit()
    }

    /// Reads a `sweep.json`.
    ///
    /// # Errors
    /// [`Error::Io`]; [`Error::BadFile`] when it is not a sweep of this format and version.
    pub fn load(path: &Path) -> Result<Sweep> {
        let bad = |reason: String| Error::BadFile { path: path.to_path_buf(), reason };
        let text = crate::input::read_text(path, MAX_SWEEP_FILE)?;
        let v: serde_json::Value =
            serde_json::from_str(&text).map_err(|e| bad(format!("not valid JSON: {e}")))?;
        if v.get("format").and_then(|f| f.as_str()) != Some(FORMAT) {
            return Err(bad(format!("not a haptimap sweep (its `format` is not `{FORMAT}`)")));
        }
        if v.get("version").and_then(|f| f.as_u64()) != Some(u64::from(VERSION)) {
            return Err(bad(format!("a sweep of another version ({}; this is {VERSION})", v["version"])));
        }
        let s: Sweep = serde_json::from_value(v).map_err(|e| bad(format!("not a sweep: {e}")))?;
        for (i, r) in s.rows.iter().enumerate() {
            if r.ran != r.result.is_some() {
                return Err(bad(format!(
                    "rows[{i}] ({}): `ran` is {} but its figures are {}",
                    r.id,
                    r.ran,
                    if r.ran { "missing" } else { "there" }
                )));
            }
        }
        Ok(s)
    }
}

/// Runs the runs of `opts.shard` of `plan`, `opts.jobs` at once. A stop request
/// ([`Progress::should_stop`]) starts no more runs; the ones not started are rows with
/// `ran: false`.
///
/// # Errors
/// The first error of a run, in the plan's order (a configuration the simulator refuses).
pub fn run(plan: &Plan, opts: &Options, progress: &dyn Progress) -> Result<Sweep> {
    let runs: Vec<&PlannedRun> = plan.shard(opts.shard).collect();
    let next = AtomicUsize::new(0);
    let results: Mutex<Vec<Option<Result<Row>>>> = Mutex::new((0..runs.len()).map(|_| None).collect());
    let jobs = opts.jobs.clamp(1, runs.len().max(1));
    std::thread::scope(|s| {
        for _ in 0..jobs {
            s.spawn(|| loop {
                if progress.should_stop() {
                    break;
                }
                let i = next.fetch_add(1, Ordering::Relaxed);
                let Some(run) = runs.get(i) else { break };
                let row = measure(plan, run);
                if let Ok(r) = &row {
                    progress.done(r);
                }
                results.lock().unwrap_or_else(|e| e.into_inner())[i] = Some(row);
            });
        }
    });
    let mut rows = Vec::with_capacity(runs.len());
    for (run, r) in runs.iter().zip(results.into_inner().unwrap_or_else(|e| e.into_inner())) {
        rows.push(match r {
            Some(row) => row?,
            None => row_of(plan, run, None),
        });
    }
    Ok(Sweep {
        format: FORMAT.into(),
        version: VERSION,
        plan: plan.record.clone(),
        plan_hash: plan.hash.clone(),
        runs_total: plan.runs.len(),
        shard: (opts.shard.n > 1).then_some(opts.shard),
        rows,
    })
}

/// The row of `run` with what it measured.
fn row_of(plan: &Plan, run: &PlannedRun, result: Option<Measured>) -> Row {
    let s = &run.settings;
    Row {
        index: run.index,
        id: run.id.clone(),
        scene: plan.record.scenes[run.scene].clone(),
        method: s.method.as_str().into(),
        speed_m_s: s.speed,
        seed: s.seed,
        noise: s.noise.as_str().into(),
        ran: result.is_some(),
        result,
    }
}

/// Runs `run` through the session (explored, mapped, evaluated; no files) and measures it.
fn measure(plan: &Plan, run: &PlannedRun) -> Result<Row> {
    let wall = std::time::Instant::now();
    let cfg = plan.config(run)?;
    let mut last = LastRecord::default();
    let explored =
        Recorder::new(&cfg, cfg.map_params(), None, None).explore(&cfg, &mut [&mut last], &mut Quiet)?;
    let mut m = RunMetrics::new(&cfg, &explored.outcome);
    m.map = Some(explored.metrics);
    if !m.is_finite() {
        return Err(Error::config(run.id.clone(), format!("a figure of the run is not finite: {m:?}")));
    }
    let map = explored.metrics;
    // Where it stopped: the roller axis of the last cycle, as the runner judged it.
    let end = last.0.filter(|_| !m.completed).map(|rec| {
        let axis = PLANE.sample(&rec.sample, &cfg.tool).axis();
        let place = place(&explored.truth, &axis, cfg.tool.radius + CORNER_WINDOW);
        (crate::robot::seconds(rec.sample.t_ns), axis, place)
    });
    let measured = Measured {
        completed: m.completed,
        abort_reason: m.abort_reason,
        abort_t_s: end.as_ref().map(|e| e.0),
        abort_x_m: end.as_ref().map(|e| e.1.x),
        abort_z_m: end.as_ref().map(|e| e.1.y),
        abort_place: end.map(|e| e.2),
        rms_force_error_n: m.force.rms_error_n,
        max_force_n: m.force.max_n,
        contact_fraction: m.force.contact_fraction,
        contact_losses: m.force.contact_losses,
        hausdorff_mm: map.hausdorff_mm,
        corners_true: map.corners_true,
        corners_matched: map.corners_matched,
        corners_false: map.corners_found.saturating_sub(map.corners_matched),
        angle_error_deg_max: map.angle_error_deg_max,
        position_error_mm_max: map.position_error_mm_max,
        sim_time_s: m.sim_time_s,
        wall_time_s: wall.elapsed().as_secs_f64(),
    };
    Ok(row_of(plan, run, Some(measured)))
}

/// Where `axis` is along the true surface, by its corners: at one (within `window` \[m\]), or
/// on the faces before or after one.
fn place(truth: &crate::eval::Truth, axis: &crate::math::Point, window: f64) -> String {
    let name = |i: usize| format!("corner {} ({})", i + 1, truth.corners[i].kind.as_str());
    let nearest = truth
        .corners
        .iter()
        .enumerate()
        .map(|(i, c)| (i, (c.position - axis).norm()))
        .min_by(|a, b| a.1.total_cmp(&b.1));
    match nearest {
        Some((i, d)) if d <= window => name(i),
        _ => {
            let s = arc_param(&truth.points, axis);
            let passed = truth.corners.iter().filter(|c| arc_param(&truth.points, &c.position) < s).count();
            match passed {
                0 if truth.corners.is_empty() => "on the surface".into(),
                0 => "before corner 1".into(),
                k => format!("after {}", name(k - 1)),
            }
        }
    }
}

/// Joins the sweeps of the shards of one plan — `parts` are (where it was read, the sweep) —
/// into the sweep of the whole plan, the same as an unsharded run of it.
///
/// # Errors
/// [`Error::BadFile`] naming the file and what is wrong: sweeps of different plans, different
/// shard counts, a shard given twice or missing, a shard with runs not run (interrupted), rows
/// that are not the shard's.
pub fn merge(parts: &[(PathBuf, Sweep)]) -> Result<Sweep> {
    let bad = |p: &Path, reason: String| Error::BadFile { path: p.to_path_buf(), reason };
    let Some((p0, first)) = parts.first() else {
        return Err(Error::config("merge", "no sweep to merge"));
    };
    let shard_of = |s: &Sweep| s.shard.unwrap_or(Shard::WHOLE);
    let n = shard_of(first).n;
    let mut by_k: Vec<Option<&Path>> = vec![None; n];
    for (p, s) in parts {
        if s.plan_hash != first.plan_hash || s.plan != first.plan || s.runs_total != first.runs_total {
            return Err(bad(
                p,
                format!(
                    "is a sweep of another plan than {} (plan hash {} against {}): shards of different plans do not merge",
                    p0.display(),
                    s.plan_hash,
                    first.plan_hash
                ),
            ));
        }
        let sh = shard_of(s);
        if sh.n != n {
            return Err(bad(
                p,
                format!("is shard {sh} but {} is shard {} of {n}", p0.display(), shard_of(first)),
            ));
        }
        if let Some(q) = by_k[sh.k - 1] {
            return Err(bad(p, format!("is shard {sh}, which {} is too: a shard given twice", q.display())));
        }
        by_k[sh.k - 1] = Some(p);
        let want: Vec<usize> = (0..s.runs_total).filter(|i| sh.holds(*i)).collect();
        let got: Vec<usize> = s.rows.iter().map(|r| r.index).collect();
        if got != want {
            return Err(bad(p, format!("does not hold the {} runs of shard {sh} in order", want.len())));
        }
        if let Some(r) = s.rows.iter().find(|r| !r.ran) {
            return Err(bad(
                p,
                format!(
                    "shard {sh} is incomplete: {} of its runs did not run (the first: {}); run it again",
                    s.not_run(),
                    r.id
                ),
            ));
        }
    }
    let missing: Vec<String> =
        by_k.iter().enumerate().filter(|(_, p)| p.is_none()).map(|(k, _)| format!("{}/{n}", k + 1)).collect();
    if !missing.is_empty() {
        let s = if missing.len() == 1 { "" } else { "s" };
        return Err(Error::BadFile {
            path: p0.clone(),
            reason: format!(
                "the plan's shard{s} {} {} missing: give every shard's folder",
                missing.join(", "),
                if missing.len() == 1 { "is" } else { "are" }
            ),
        });
    }
    let mut rows: Vec<Row> = parts.iter().flat_map(|(_, s)| s.rows.iter().cloned()).collect();
    rows.sort_by_key(|r| r.index);
    Ok(Sweep { shard: None, rows, ..first.clone() })
}
