//! The paper's Table I, reproduced: the three objects explored with both methods, the figure,
//! a metrics table, and the paper's claims with the numbers that support or refute them.
//!
//! [`reproduce`] runs the six explorations in parallel (each is seeded and independent, so the
//! results do not depend on the number of jobs or their order), writes each run's map, SVG, plots
//! and log, then `table1.{png,svg}`, `metrics.{md,json}` and `claims.md` — all byte-identical
//! for the same seed and noise — and `timing.{md,json}`, the one output that varies (wall time).

pub mod claims;

use crate::config::RunConfig;
use crate::control::Method;
use crate::error::Result;
use crate::eval::MapMetrics;
use crate::explore::{Monitor, Outcome};
use crate::log::writer::McapLog;
use crate::map::ContourMap;
use crate::plot::ForceTrace;
use crate::scene::builtin;
use crate::session::Recorder;
use crate::sim::NoisePreset;
use claims::{CornerForces, Probe};
use serde::{Deserialize, Serialize};
use std::path::PathBuf;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

/// What to reproduce.
#[derive(Clone, Debug, PartialEq)]
pub struct Options {
    /// Output directory (default `maps/paper`).
    pub out: PathBuf,
    /// Seed of every run (default 0).
    pub seed: u64,
    /// Sensor preset (default none).
    pub noise: NoisePreset,
    /// Runs at once (default: the number of cores).
    pub jobs: usize,
    /// Also write each run's MCAP log (default true).
    pub logs: bool,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            out: "maps/paper".into(),
            seed: 0,
            noise: NoisePreset::None,
            jobs: std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1),
            logs: true,
        }
    }
}

/// One row of the metrics table.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Row {
    /// Scene name.
    pub scene: String,
    /// `m1` or `m2`.
    pub method: String,
    /// Reached the goal.
    pub completed: bool,
    /// Why it did not, if it did not.
    pub abort_reason: Option<String>,
    /// RMS of |F| − F_des in contact \[N\].
    pub rms_force_error_n: f64,
    /// Largest |F| \[N\].
    pub max_force_n: f64,
    /// Force figures at the corners and on the faces.
    pub corners: CornerForces,
    /// Times contact was lost.
    pub contact_losses: u32,
    /// The map against the ground truth.
    pub map: MapMetrics,
    /// Simulated time \[s\].
    pub sim_time_s: f64,
}

/// The outcome of [`reproduce`].
#[derive(Clone, Debug)]
pub struct Report {
    /// The metrics rows, in the paper's order (stool, triangle, box; m1, m2).
    pub rows: Vec<Row>,
    /// Wall time of each run \[s\], same order.
    pub wall_s: Vec<f64>,
    /// Wall time of the whole reproduction \[s\].
    pub total_wall_s: f64,
    /// The runs done at once.
    pub jobs: usize,
    /// The claims and their verdicts.
    pub claims: Vec<Claim>,
    /// Every file written.
    pub written: Vec<PathBuf>,
}

/// A claim of the paper, with our verdict and the numbers behind it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Claim {
    /// Its letter: a, b, c, d.
    pub id: String,
    /// What the paper says.
    pub statement: String,
    /// `supported`, `refuted` or `partly supported`.
    pub verdict: String,
    /// The numbers, as sentences.
    pub evidence: Vec<String>,
}

/// One run's results.
struct RunResult {
    cfg: RunConfig,
    outcome: Outcome,
    map: ContourMap,
    trace: ForceTrace,
    corners: CornerForces,
    metrics: MapMetrics,
}

/// Progress of the reproduction, for a display.
pub trait Progress: Sync {
    /// Run `index` (of the six) is at `fraction` of its way to the goal.
    fn run(&self, _index: usize, _fraction: f64) {}
    /// Run `index` ended.
    fn done(&self, _index: usize, _completed: bool) {}
}

/// No progress display.
pub struct Silent;
impl Progress for Silent {}

/// The six runs of Table I, in order.
pub fn configs(seed: u64, noise: NoisePreset) -> Vec<RunConfig> {
    builtin::all()
        .into_iter()
        .flat_map(|s| {
            Method::ALL.map(|m| {
                let mut c = RunConfig::new(s.clone(), m).with_noise(noise);
                c.seed = seed;
                c
            })
        })
        .collect()
}

struct JobMonitor<'a> {
    index: usize,
    progress: &'a dyn Progress,
}

impl Monitor for JobMonitor<'_> {
    fn progress(&mut self, _t: f64, fraction: f64) {
        self.progress.run(self.index, fraction);
    }
}

/// A finished run, the files it wrote, and its wall time \[s\].
type Done = (RunResult, crate::output::Batch, f64);

fn run_one(cfg: &RunConfig, index: usize, opts: &Options, progress: &dyn Progress) -> Result<Done> {
    let wall = std::time::Instant::now();
    let stem = format!("{}-{}", cfg.scene.name, cfg.control.method.as_str());
    let params = cfg.map_params();
    let mcap = if opts.logs {
        Some(Box::new(McapLog::create(&opts.out.join(format!("{stem}.mcap")), &cfg.log_header(&params))?)
            as Box<dyn crate::log::writer::RunLog>)
    } else {
        None
    };
    let rec = Recorder::new(cfg, params, mcap, None);
    let mut probe = Probe::default();
    let mut monitor = JobMonitor { index, progress };
    let run = rec.run(cfg, &opts.out, &stem, &mut [&mut probe], &mut monitor)?;
    let true_corners = cfg.scene.corners();
    let moving = cfg.control.profile.settle() + 1.0;
    let corners = probe.corner_forces(&true_corners, cfg.tool.radius, cfg.control.force, moving);
    progress.done(index, run.outcome.completed);
    let result = RunResult {
        cfg: cfg.clone(),
        outcome: run.outcome,
        map: run.map,
        trace: run.trace,
        corners,
        metrics: run.metrics,
    };
    Ok((result, run.outputs, wall.elapsed().as_secs_f64()))
}

/// Reproduces Table I into `opts.out`.
///
/// # Errors
/// The first error of a run or of writing an output.
pub fn reproduce(opts: &Options, progress: &dyn Progress) -> Result<Report> {
    let wall = std::time::Instant::now();
    let cfgs = configs(opts.seed, opts.noise);
    let next = AtomicUsize::new(0);
    let results: Mutex<Vec<Option<Result<Done>>>> = Mutex::new((0..cfgs.len()).map(|_| None).collect());
    // The jobs actually used: never more than there are runs.
    let jobs = opts.jobs.clamp(1, cfgs.len());
    std::thread::scope(|s| {
        for _ in 0..jobs {
            s.spawn(|| loop {
                let i = next.fetch_add(1, Ordering::Relaxed);
                let Some(cfg) = cfgs.get(i) else { break };
                let r = run_one(cfg, i, opts, progress);
                results.lock().unwrap_or_else(|e| e.into_inner())[i] = Some(r);
            });
        }
    });
    let mut runs = Vec::new();
    // Every output of the reproduction goes into place together, once all are written.
    let mut written = crate::output::Batch::new();
    let mut wall_s = Vec::new();
    for r in results.into_inner().unwrap_or_else(|e| e.into_inner()) {
        let (run, w, t) = r.expect("every job ran")?;
        runs.push(run);
        written.append(w);
        wall_s.push(t);
    }
    let rows: Vec<Row> = runs.iter().map(row).collect();
    let claims = judge(&rows);
    crate::plot::table1::write(&mut written, &opts.out.join("table1"), &table1_panels(&runs))?;
    written.write(&opts.out.join("metrics.md"), metrics_markdown(&rows, opts).as_bytes())?;
    written.write(
        &opts.out.join("metrics.json"),
        (serde_json::to_string_pretty(&serde_json::json!({
            "seed": opts.seed,
            "noise": opts.noise.as_str(),
            "runs": rows,
            "claims": claims,
        }))
        .expect("serialises")
            + "\n")
            .as_bytes(),
    )?;
    written.write(&opts.out.join("claims.md"), claims_markdown(&claims).as_bytes())?;
    let total_wall_s = wall.elapsed().as_secs_f64();
    written
        .write(&opts.out.join("timing.md"), timing_markdown(&rows, &wall_s, total_wall_s, jobs).as_bytes())?;
    written.write(
        &opts.out.join("timing.json"),
        (serde_json::to_string_pretty(&serde_json::json!({
            "jobs": jobs,
            "total_wall_s": total_wall_s,
            "sum_sim_time_s": rows.iter().map(|r| r.sim_time_s).sum::<f64>(),
            "runs": rows.iter().zip(&wall_s).map(|(r, w)| serde_json::json!({"scene": r.scene, "method": r.method, "sim_time_s": r.sim_time_s, "wall_time_s": w})).collect::<Vec<_>>(),
        }))
        .expect("serialises")
            + "\n")
            .as_bytes(),
    )?;
    let written = written.commit()?;
    Ok(Report { rows, wall_s, total_wall_s, jobs, claims, written })
}

fn row(r: &RunResult) -> Row {
    Row {
        scene: r.cfg.scene.name.clone(),
        method: r.cfg.control.method.as_str().into(),
        completed: r.outcome.completed,
        abort_reason: r.outcome.stop.abort_reason(),
        rms_force_error_n: r.outcome.force.rms_error_n,
        max_force_n: r.outcome.force.max_n,
        corners: r.corners.clone(),
        contact_losses: r.outcome.force.contact_losses,
        map: r.metrics,
        sim_time_s: r.outcome.sim_time,
    }
}

/// The panels of the figure: for each object, M1 and M2 surfaces, M1 and M2 forces.
fn table1_panels(runs: &[RunResult]) -> Vec<crate::plot::table1::Row> {
    runs.chunks(2)
        .map(|pair| {
            let scene = &pair[0].cfg.scene;
            let truth = scene.profile().points;
            // The figure draws the maps without their samples: the polylines, corners and truth
            // tell the story, and the SVG stays small.
            let side = |r: &RunResult| crate::plot::table1::Side {
                map: ContourMap { samples: None, ..r.map.clone() },
                trace: r.trace.clone(),
                desired: r.cfg.control.force,
                corner_times: crate::plot::corner_times(&r.map),
            };
            crate::plot::table1::Row {
                object: object_name(&scene.name).into(),
                truth,
                m1: side(&pair[0]),
                m2: side(&pair[1]),
            }
        })
        .collect()
}

/// The paper's name of a built-in object.
pub fn object_name(scene: &str) -> &str {
    match scene {
        "stool" => "Wooden stool",
        "triangle" => "Triangular box",
        "box" => "Rectangular box",
        other => other,
    }
}

fn f2(x: f64) -> String {
    format!("{x:.2}")
}

fn metrics_markdown(rows: &[Row], opts: &Options) -> String {
    let mut s = format!(
        "# Table I reproduced: metrics\n\nSeed {}, noise `{}`. Forces are the true contact force of the simulator, from the end of the initial press; map figures against the scene's ground truth over the explored span.\n\n",
        opts.seed,
        opts.noise.as_str()
    );
    s.push_str("| object | method | completed | RMS force error [N] | max force [N] | force at corners [N] | contact losses | Hausdorff [mm] | corners matched | max turn error [°] | simulated [s] |\n");
    s.push_str("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n");
    for r in rows {
        let peaks: Vec<String> = r.corners.peaks_n.iter().map(|p| format!("{p:.1}")).collect();
        s.push_str(&format!(
            "| {} | {} | {} | {} | {:.1} | {} | {} | {} | {}/{} | {} | {:.2} |\n",
            object_name(&r.scene),
            r.method,
            if r.completed {
                "yes".to_string()
            } else {
                format!("no ({})", r.abort_reason.clone().unwrap_or_default())
            },
            f2(r.rms_force_error_n),
            r.max_force_n,
            peaks.join(", "),
            r.contact_losses,
            f2(r.map.hausdorff_mm),
            r.map.corners_matched,
            r.map.corners_true,
            f2(r.map.angle_error_deg_max),
            r.sim_time_s
        ));
    }
    s.push_str("\nForce at corners: the peak |F| while the roller axis is within r + 10 mm of each true corner, in traversal order. Wall times are in `timing.md` (the one output that changes from run to run).\n");
    s
}

fn timing_markdown(rows: &[Row], wall: &[f64], total: f64, jobs: usize) -> String {
    let mut s = format!("# Table I reproduced: timing\n\n{} jobs. Wall time varies from machine to machine and run to run; everything else `reproduce` writes is byte-identical for the same seed.\n\n| object | method | simulated [s] | wall [s] | real-time factor |\n| --- | --- | --- | --- | --- |\n", jobs);
    for (r, w) in rows.iter().zip(wall) {
        s.push_str(&format!(
            "| {} | {} | {:.2} | {:.3} | {:.0} |\n",
            object_name(&r.scene),
            r.method,
            r.sim_time_s,
            w,
            r.sim_time_s / w.max(1e-9)
        ));
    }
    let sim: f64 = rows.iter().map(|r| r.sim_time_s).sum();
    s.push_str(&format!("\nTotal: {sim:.1} s simulated in {total:.2} s wall.\n"));
    s
}

fn claims_markdown(claims: &[Claim]) -> String {
    let mut s = String::from("# The paper's claims, checked\n\nDefinitions: a corner's window is the roller axis within r + 10 mm of the true corner; its peak is the largest true |F| there. Settling time: from a corner's peak until |F| stays within 5% of the desired force for 0.2 s (mean over the run's corners). Steadiness: the standard deviation of |F| on the flat faces (axis farther than r + 20 mm from every corner, in contact, at speed). Conformity: the map's Hausdorff distance to the true surface.\n");
    for c in claims {
        s.push_str(&format!("\n## ({}) {}\n\n**{}.**\n\n", c.id, c.statement, c.verdict));
        for e in &c.evidence {
            s.push_str(&format!("- {e}\n"));
        }
    }
    s
}

/// Judges the claims (a)–(d) from the rows.
pub fn judge(rows: &[Row]) -> Vec<Claim> {
    vec![claim_turns(rows), claim_materials(rows), claim_edges(rows), claim_response(rows)]
}

/// The objects of Table I, in the paper's order, and its two methods.
const OBJECTS: [&str; 3] = ["stool", "triangle", "box"];
const METHODS: [&str; 2] = ["m1", "m2"];

/// The row of `scene` explored with `method`.
fn row_of<'a>(rows: &'a [Row], scene: &str, method: &str) -> Option<&'a Row> {
    rows.iter().find(|r| r.scene == scene && r.method == method)
}

/// The verdict of a claim whose checks `all` hold (supported), some hold (partly), or none.
fn verdict(all: bool, any: bool) -> String {
    if all {
        "supported"
    } else if any {
        "partly supported"
    } else {
        "refuted"
    }
    .to_string()
}

/// (a) Both methods negotiate the 90° and 120° turns.
fn claim_turns(rows: &[Row]) -> Claim {
    let mut ev = Vec::new();
    let mut ok = 0;
    for r in rows {
        let good = r.completed
            && r.map.corners_matched == r.map.corners_true
            && r.map.kind_correct == r.map.corners_true;
        ok += usize::from(good);
        ev.push(format!(
            "{} {}: {}, {}/{} corners mapped with the right kind, turn error ≤ {:.2}°, {} contact losses",
            object_name(&r.scene),
            r.method,
            if r.completed { "completed" } else { "did not complete" },
            r.map.kind_correct,
            r.map.corners_true,
            r.map.angle_error_deg_max,
            r.contact_losses
        ));
    }
    Claim {
        id: "a".into(),
        statement: "Both methods negotiate the 90° and 120° turns.".into(),
        verdict: verdict(ok == rows.len(), ok > 0),
        evidence: ev,
    }
}

/// (b) The hard stool: the best force profile and the best conformity; the soft box the worst.
fn claim_materials(rows: &[Row]) -> Claim {
    let mut ev = Vec::new();
    let mut checks = Vec::new();
    for m in METHODS {
        let rms: Vec<(&str, f64)> =
            OBJECTS.iter().filter_map(|o| row_of(rows, o, m).map(|r| (*o, r.rms_force_error_n))).collect();
        let haus: Vec<(&str, f64)> =
            OBJECTS.iter().filter_map(|o| row_of(rows, o, m).map(|r| (*o, r.map.hausdorff_mm))).collect();
        for (what, v, unit) in [("RMS force error", &rms, "N"), ("Hausdorff distance", &haus, "mm")] {
            let best = v.iter().min_by(|a, b| a.1.total_cmp(&b.1)).map(|x| x.0);
            let worst = v.iter().max_by(|a, b| a.1.total_cmp(&b.1)).map(|x| x.0);
            let list: Vec<String> = v.iter().map(|(o, x)| format!("{o} {x:.2} {unit}")).collect();
            ev.push(format!(
                "{m} {what}: {} — best {}, worst {}",
                list.join(", "),
                best.unwrap_or("?"),
                worst.unwrap_or("?")
            ));
            checks.push(best == Some("stool"));
            checks.push(worst == Some("box"));
        }
    }
    Claim {
        id: "b".into(),
        statement:
            "The hard stool gives the best force profile and the best conformity, the soft box the worst."
                .into(),
        verdict: verdict(checks.iter().all(|c| *c), checks.iter().any(|c| *c)),
        evidence: ev,
    }
}

/// (c) Method 2 builds its highest forces at the edges.
fn claim_edges(rows: &[Row]) -> Claim {
    let mut ev = Vec::new();
    let mut checks = Vec::new();
    for o in OBJECTS {
        let (Some(m2), Some(m1)) = (row_of(rows, o, "m2"), row_of(rows, o, "m1")) else { continue };
        let at_edge = m2.corners.peaks_n.iter().copied().fold(0.0, f64::max);
        let m1_edge = m1.corners.peaks_n.iter().copied().fold(0.0, f64::max);
        let highest_at_edge = at_edge >= m2.corners.max_off_corners_n;
        checks.push(highest_at_edge);
        ev.push(format!(
            "{}: m2's highest force at a corner {:.1} N, elsewhere at most {:.1} N ({}); m1's highest at a corner {:.1} N",
            object_name(o),
            at_edge,
            m2.corners.max_off_corners_n,
            if highest_at_edge { "the peak is at an edge" } else { "the peak is not at an edge" },
            m1_edge
        ));
    }
    Claim {
        id: "c".into(),
        statement: "Method 2 builds its highest forces at the edges.".into(),
        verdict: verdict(checks.iter().all(|c| *c), checks.iter().any(|c| *c)),
        evidence: ev,
    }
}

/// (d) Method 1 responds faster, Method 2 is steadier.
fn claim_response(rows: &[Row]) -> Claim {
    let mut ev = Vec::new();
    let (mut faster, mut steadier, mut n) = (0, 0, 0);
    let (mut settle_ties, mut std_ties) = (0, 0);
    for o in OBJECTS {
        let (Some(m1), Some(m2)) = (row_of(rows, o, "m1"), row_of(rows, o, "m2")) else { continue };
        n += 1;
        let s = |x: Option<f64>| x.map(|v| format!("{v:.3} s")).unwrap_or_else(|| "never".into());
        let settle = match (m1.corners.settle_s, m2.corners.settle_s) {
            (Some(a), Some(b)) if (a - b).abs() < 0.004 => "equal",
            (Some(a), Some(b)) if a < b => "m1 faster",
            (Some(_), None) => "m1 faster",
            (None, None) => "equal",
            _ => "m2 faster",
        };
        let (a, b) = (m1.corners.flat_std_n, m2.corners.flat_std_n);
        let steady = if (a - b).abs() <= 0.1 * a.max(b) {
            "equal"
        } else if b < a {
            "m2 steadier"
        } else {
            "m1 steadier"
        };
        faster += usize::from(settle == "m1 faster");
        settle_ties += usize::from(settle == "equal");
        steadier += usize::from(steady == "m2 steadier");
        std_ties += usize::from(steady == "equal");
        ev.push(format!(
            "{}: settling after corners m1 {} vs m2 {} ({settle}); |F| std on flat faces m1 {:.4} N vs m2 {:.4} N ({steady})",
            object_name(o),
            s(m1.corners.settle_s),
            s(m2.corners.settle_s),
            a,
            b
        ));
    }
    ev.push(format!(
        "m1 settles faster on {faster} of {n} objects (equal on {settle_ties}); m2 is steadier on {steadier} of {n} (equal on {std_ties})"
    ));
    Claim {
        id: "d".into(),
        statement: "Method 1 responds faster; Method 2 is steadier.".into(),
        verdict: verdict(faster == n && steadier == n, faster + steadier > 0),
        evidence: ev,
    }
}
