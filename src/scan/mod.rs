//! A scan (`haptimap scan`, docs/design-3d.md): a raster of touch sweeps over a 3D scene, each one a
//! 2D exploration in the vertical plane y = yₖ run in 3D physics, fused into one 3D map.
//!
//! The data flow of one scan:
//!
//! ```text
//! Scene3d ──solids()──▶ Simulator3d (one per sweep, the same world)
//!    │                      │ observe / command (the Robot interface)
//!    │ scan_plan()          ▼
//!    └──▶ sweeps yₖ ──▶ explore::run(controller in the plane y = yₖ) ──▶ SweepMapper ─┐
//!                                                                        (any order) │
//!                           transfers between sweeps (lift, move, press) ◀── ends ───┤
//!                                                                                    ▼
//!                                        map3d::fuse ──▶ Map3d ──▶ evaluate(truth) ──▶ metrics
//! ```
//!
//! Sweeps are independent explorations in one world: each starts at rest with the tool point
//! on the table at (x_start, yₖ, r), presses and explores to x_goal, with its own seed derived
//! from the scan's seed and k. So `--jobs` may run them in parallel and every output is the
//! same whatever the number of jobs. What a real arm does between sweeps — lift 0.02 m above the
//! highest point felt so far, move over the next sweep's start and come down — is simulated
//! afterwards, in order, as free motion under the same impedance law (`transfer`); its time
//! counts in the scan's total.

pub mod log;
pub mod offline;
pub mod outputs;
pub mod stream;

use crate::config::{RunSettings, TABLE_REACH};
use crate::control::{self, ControlParams, SafetyLimits};
use crate::error::{Error, Result};
use crate::explore::{self, Monitor, Outcome, Record, Sink, Task, Workspace};
use crate::map::Source;
use crate::map3d::eval::Map3dMetrics;
use crate::map3d::sweep::{SweepMapper, SweepResult};
use crate::map3d::{self, Map3d, Map3dParams};
use crate::math::{Isometry3, Point3, Vector3};
use crate::robot::{Command, Plane, Robot, Tool, ToolShape};
use crate::scene3d::{Scene3d, Solid3d};
use crate::sim::{NoisePreset, SimParams};
use crate::sim3d::Simulator3d;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

/// The lift between sweeps above the highest contact point felt so far \[m\].
pub const LIFT: f64 = 0.02;
/// Speed of the moves between sweeps \[m/s\].
pub const TRANSFER_SPEED: f64 = 0.1;

/// Everything a scan needs, validated once; written into its log for offline mapping.
#[derive(Clone, Debug)]
pub struct ScanConfig {
    /// The scene.
    pub scene: Scene3d,
    /// The tool (a ball by default).
    pub tool: Tool,
    /// Robot and sensor simulation.
    pub sim: SimParams,
    /// The controller of every sweep.
    pub control: ControlParams,
    /// Which sensor preset `sim.sensor` came from.
    pub noise: NoisePreset,
    /// Longest simulated time of one sweep \[s\].
    pub max_time: f64,
    /// The scan's seed; sweep k's is [`ScanConfig::sweep_seed`].
    pub seed: u64,
    /// Sweep spacing \[m\], when not the scene's.
    pub spacing: Option<f64>,
}

/// One sweep of the plan.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SweepPlan {
    /// Its index in scan order.
    pub index: usize,
    /// The sweep plane's y \[m\].
    pub y: f64,
    /// Where the tool point starts, along x \[m\].
    pub x_start: f64,
    /// The sweep is complete when the tool point passes this in contact \[m\].
    pub x_goal: f64,
}

impl ScanConfig {
    /// The scan of `scene` with the run settings of `explore` (method, speed, force, noise, seed,
    /// time limit per sweep) and `tool_shape`.
    ///
    /// # Errors
    /// [`Error::ConfigInvalid`] naming the setting.
    pub fn new(
        scene: Scene3d,
        settings: &RunSettings,
        tool_shape: ToolShape,
        spacing: Option<f64>,
    ) -> Result<Self> {
        let mut control = ControlParams { method: settings.method, ..Default::default() };
        control.force = settings.force;
        control.safety = SafetyLimits::for_force(settings.force);
        control.profile = control::MotionProfile::constant(settings.speed);
        let cfg = ScanConfig {
            scene,
            tool: Tool { shape: tool_shape, ..Tool::default() },
            sim: SimParams { sensor: settings.noise.params(), ..SimParams::default() },
            control,
            noise: settings.noise,
            max_time: settings.max_time,
            seed: settings.seed,
            spacing,
        };
        cfg.validate()?;
        Ok(cfg)
    }

    /// Checks every setting.
    ///
    /// # Errors
    /// [`Error::ConfigInvalid`] naming the setting.
    pub fn validate(&self) -> Result<()> {
        self.control.validate()?;
        self.sim.validate(self.control.rate_hz)?;
        self.tool.validate()?;
        self.scene.scan_plan_with_spacing(self.tool.radius, self.spacing)?;
        if !(self.max_time.is_finite() && self.max_time > 0.0 && self.max_time <= 86_400.0) {
            return Err(Error::config("max_time", format!("must be positive, got {}", self.max_time)));
        }
        Ok(())
    }

    /// The sweeps, in scan order.
    pub fn sweeps(&self) -> Vec<SweepPlan> {
        // The spacing was checked by `validate`; an unusable one plans nothing.
        let plan = self
            .scene
            .scan_plan_with_spacing(self.tool.radius, self.spacing)
            .unwrap_or(crate::scene3d::ScanPlan { x_start: 0.0, x_goal: 0.0, ys: Vec::new() });
        plan.ys
            .iter()
            .enumerate()
            .map(|(index, &y)| SweepPlan { index, y, x_start: plan.x_start, x_goal: plan.x_goal })
            .collect()
    }

    /// The spacing of the sweeps \[m\].
    pub fn spacing(&self) -> f64 {
        let sweeps = self.sweeps();
        match sweeps.as_slice() {
            [a, b, ..] => b.y - a.y,
            _ => self.spacing.unwrap_or(0.01),
        }
    }

    /// Sweep k's seed: the scan's, mixed with k (SplitMix64's finaliser), so that sweeps' noise
    /// streams differ and do not depend on which thread runs them.
    pub fn sweep_seed(&self, k: usize) -> u64 {
        let mut z = self.seed ^ (k as u64 + 1).wrapping_mul(0x9e37_79b9_7f4a_7c15);
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    /// The mapper's settings.
    pub fn map_params(&self) -> Map3dParams {
        let d = Map3dParams::default();
        Map3dParams {
            map: crate::map::MapParams { tool_mass: self.sim.tool_mass, ..d.map },
            spacing: self.spacing(),
            ..d
        }
    }

    /// The `source` block of a map made online from this scan.
    pub fn map_source(&self) -> Source {
        Source {
            kind: "simulation".into(),
            scene: Some(self.scene.name.clone()),
            log: None,
            method: Some(self.control.method.as_str().into()),
            settings: serde_json::json!({
                "seed": self.seed,
                "noise": self.noise.as_str(),
                "speed": self.control.profile.speed(self.control.dt()),
                "force": self.control.force,
                "max_time": self.max_time,
                "tool": self.tool.shape.as_str(),
                "spacing": self.spacing(),
            }),
        }
    }

    /// The task of sweep `s`.
    fn task(&self, s: &SweepPlan) -> Task {
        let t = &self.scene.table;
        Task {
            tool: self.tool,
            plane: Plane::Xz,
            start_x: s.x_start,
            goal_x: s.x_goal,
            workspace: Workspace { x_min: t.x_min - TABLE_REACH, x_max: t.x_max + TABLE_REACH, z_min: -0.2 },
            max_time: self.max_time,
            desired_force: self.control.force,
            contact_on: self.control.contact_on,
            contact_off: self.control.contact_off,
        }
    }

    /// Where the tool point starts sweep `s`: on the table, touching it.
    pub fn start_point(&self, s: &SweepPlan) -> Point3 {
        Point3::new(s.x_start, s.y, self.tool.radius)
    }
}

/// One sweep run.
#[derive(Clone, Debug)]
pub struct SweepRun {
    /// The sweep.
    pub plan: SweepPlan,
    /// How it went.
    pub outcome: Outcome,
    /// What its mapper made.
    pub result: SweepResult,
    /// Every control cycle, when kept for the log.
    pub records: Vec<Record>,
    /// Where the tool point was at the sweep's last cycle (kept or not) \[m\].
    pub end: Option<Point3>,
}

/// Keeps every cycle of a run.
#[derive(Default)]
struct Tape(Vec<Record>);

impl Sink for Tape {
    fn record(&mut self, rec: &Record) -> Result<()> {
        self.0.push(*rec);
        Ok(())
    }
}

/// Runs sweep `s` of `cfg` in its own simulator; keeps its records when `keep` is set.
///
/// # Errors
/// A configuration or scene error before the start; the robot's.
pub fn run_sweep(cfg: &ScanConfig, s: &SweepPlan, keep: bool, monitor: &mut dyn Monitor) -> Result<SweepRun> {
    run_sweep_among(cfg, &cfg.scene.solids(), s, keep, monitor)
}

/// [`run_sweep`] among the scene's `solids`, made once for the whole scan (a mesh's tree is
/// not rebuilt for every sweep and move).
fn run_sweep_among(
    cfg: &ScanConfig,
    solids: &[Solid3d],
    s: &SweepPlan,
    keep: bool,
    monitor: &mut dyn Monitor,
) -> Result<SweepRun> {
    let start = cfg.start_point(s);
    let mut sim = Simulator3d::new(
        solids.to_vec(),
        &cfg.tool,
        &cfg.sim,
        cfg.control.rate_hz,
        cfg.sweep_seed(s.index),
        start,
    )?;
    let pose = sim.pose();
    let mut ctl = control::build(&cfg.control, &cfg.tool, Plane::Xz, &pose)?;
    let mut mapper = explore::MapperSink(SweepMapper::new(s.y, &cfg.tool, &cfg.map_params()));
    let mut tape = Tape::default();
    let mut last = explore::LastRecord(None);
    let outcome = {
        let mut sinks: Vec<&mut dyn Sink> = vec![&mut mapper, &mut last];
        if keep {
            sinks.push(&mut tape);
        }
        explore::run(&mut sim, &mut ctl, &cfg.task(s), &mut sinks, monitor)?
    };
    let end = last.0.and_then(|r| r.truth).map(|t| t.tool_point);
    Ok(SweepRun { plan: *s, outcome, result: mapper.0.finish(sweep_source()), records: tape.0, end })
}

/// The `source` of a sweep's own 2D map (the map3d has the scan's).
pub fn sweep_source() -> Source {
    Source::new("sweep")
}

/// The highest contact point a sweep felt \[m\].
pub fn highest_contact(r: &SweepResult) -> Option<f64> {
    r.contacts.iter().map(|c| c.point.z).reduce(f64::max)
}

/// Progress of a scan, over its sweeps.
pub trait ScanMonitor: Sync {
    /// Sweep `k` ended (in any order when sweeps run in parallel).
    fn sweep_done(&self, _k: usize, _run: &SweepRun) {}
    /// Polled every control cycle; true stops every sweep (the ones done are kept).
    fn should_stop(&self) -> bool {
        false
    }
}

/// A scan monitor that does nothing.
pub struct QuietScan;
impl ScanMonitor for QuietScan {}

/// A run's [`Monitor`] that asks the scan's.
struct Stopper<'a>(&'a dyn ScanMonitor);
impl Monitor for Stopper<'_> {
    fn should_stop(&self) -> bool {
        self.0.should_stop()
    }
}

/// A whole scan: its sweeps, the moves between them, its map and its figures.
#[derive(Debug)]
pub struct ScanRun {
    /// The sweeps run (all of them, or those done before a stop), in scan order.
    pub sweeps: Vec<SweepRun>,
    /// The moves between consecutive sweeps.
    pub transfers: Vec<Transfer>,
    /// The fused map.
    pub map: Map3d,
    /// Whether every sweep of the plan ran to its goal.
    pub completed: bool,
    /// Whether the scan was stopped before its end.
    pub interrupted: bool,
    /// Sweeps the plan has.
    pub planned: usize,
}

impl ScanRun {
    /// Simulated time of the whole scan, moves included \[s\].
    pub fn sim_time(&self) -> f64 {
        self.sweeps.iter().map(|s| s.outcome.sim_time).sum::<f64>()
            + self.transfers.iter().map(|t| t.duration).sum::<f64>()
    }

    /// Wall time of the sweeps, summed over threads \[s\].
    pub fn wall_time(&self) -> f64 {
        self.sweeps.iter().map(|s| s.outcome.wall_time).sum()
    }
}

/// Runs the scan `cfg` describes on `jobs` threads; keeps every cycle for a log when `keep`.
///
/// # Errors
/// A configuration or scene error; the first sweep's error in scan order.
pub fn scan(cfg: &ScanConfig, jobs: usize, keep: bool, monitor: &dyn ScanMonitor) -> Result<ScanRun> {
    cfg.validate()?;
    let plan = cfg.sweeps();
    if plan.is_empty() {
        return Err(Error::config("scan", "the plan has no sweeps".to_string()));
    }
    let solids = cfg.scene.solids();
    let next = AtomicUsize::new(0);
    let done: Mutex<Vec<Option<Result<SweepRun>>>> = Mutex::new((0..plan.len()).map(|_| None).collect());
    std::thread::scope(|scope| {
        for _ in 0..jobs.clamp(1, plan.len()) {
            scope.spawn(|| loop {
                let k = next.fetch_add(1, Ordering::Relaxed);
                if k >= plan.len() || monitor.should_stop() {
                    break;
                }
                let run = run_sweep_among(cfg, &solids, &plan[k], keep, &mut Stopper(monitor));
                if let Ok(r) = &run {
                    monitor.sweep_done(k, r);
                }
                done.lock().expect("no sweep panics holding the lock")[k] = Some(run);
            });
        }
    });
    let mut sweeps = Vec::new();
    let mut interrupted = false;
    for r in done.into_inner().expect("the threads are done") {
        match r {
            Some(Ok(run)) => {
                interrupted |= run.outcome.stop == explore::Stop::Interrupted;
                sweeps.push(run);
            }
            Some(Err(e)) => return Err(e),
            None => interrupted = true,
        }
    }
    let transfers = transfers_among(cfg, &solids, &sweeps)?;
    let results: Vec<SweepResult> = sweeps.iter().map(|s| s.result.clone()).collect();
    let samples = results.iter().map(|r| r.stats.samples).sum();
    let map = map3d::fuse::fuse(&cfg.tool, &results, &cfg.map_params(), samples, cfg.map_source());
    let completed = !interrupted && sweeps.len() == plan.len() && sweeps.iter().all(|s| s.outcome.completed);
    Ok(ScanRun { sweeps, transfers, map, completed, interrupted, planned: plan.len() })
}

/// A move between two sweeps: lift, over, down.
#[derive(Clone, Debug, PartialEq)]
pub struct Transfer {
    /// The sweep it leads to.
    pub to_sweep: usize,
    /// The tool point where it starts \[m\].
    pub from: Point3,
    /// Where it ends: above the next sweep's start, about to press \[m\].
    pub to: Point3,
    /// The height it travels at \[m\].
    pub height: f64,
    /// Its simulated duration \[s\].
    pub duration: f64,
    /// The tool point's path, one point per control cycle \[m\].
    pub path: Vec<Point3>,
}

/// The moves between the sweeps of `runs`, in order: from where sweep k − 1 ended up to
/// `LIFT` above the highest contact point felt in sweeps 0 … k − 1, over to above sweep k's
/// start, down to 2 mm above the table — each leg a straight line at [`TRANSFER_SPEED`] for the
/// set-point, simulated with the impedance law and the contacts (a move that touched something
/// would say so in its path; the lift rule keeps it clear).
///
/// # Errors
/// The simulator's.
pub fn transfers(cfg: &ScanConfig, runs: &[SweepRun]) -> Result<Vec<Transfer>> {
    transfers_among(cfg, &cfg.scene.solids(), runs)
}

fn transfers_among(cfg: &ScanConfig, solids: &[Solid3d], runs: &[SweepRun]) -> Result<Vec<Transfer>> {
    let mut out = Vec::new();
    let mut highest = 0.0f64;
    for pair in runs.windows(2) {
        let (prev, next) = (&pair[0], &pair[1]);
        out.push(transfer_after(cfg, solids, prev, &next.plan, &mut highest)?);
    }
    Ok(out)
}

/// The move from where `prev` ended to above the start of `next`, at `LIFT` above `highest`:
/// the highest contact of every sweep before `prev`, raised here to `prev`'s own.
fn transfer_after(
    cfg: &ScanConfig,
    solids: &[Solid3d],
    prev: &SweepRun,
    next: &SweepPlan,
    highest: &mut f64,
) -> Result<Transfer> {
    *highest = highest.max(highest_contact(&prev.result).unwrap_or(0.0));
    // Whether or not its cycles were kept for a log: the same moves, the same times.
    let from = prev.end.unwrap_or_else(|| Point3::new(prev.plan.x_goal, prev.plan.y, cfg.tool.radius));
    transfer(cfg, solids, from, cfg.start_point(next), *highest, next.index)
}

/// One move from `from` to above `to`, travelling at `LIFT` above `highest`.
fn transfer(
    cfg: &ScanConfig,
    solids: &[Solid3d],
    from: Point3,
    to: Point3,
    highest: f64,
    to_sweep: usize,
) -> Result<Transfer> {
    let height = highest + LIFT + cfg.tool.radius;
    let above = Point3::new(to.x, to.y, to.z + 0.002);
    let legs =
        [Point3::new(from.x, from.y, height.max(from.z)), Point3::new(to.x, to.y, height.max(from.z)), above];
    // The sweep ended pressing the surface (dented by F/k): the move starts released, just clear.
    let from = Point3::new(from.x, from.y, from.z + 0.001);
    let mut sim = Simulator3d::new(solids.to_vec(), &cfg.tool, &cfg.sim, cfg.control.rate_hz, 0, from)?;
    let dt = cfg.control.dt();
    let offset = cfg.tool.axis_offset;
    let mut at = from;
    let mut path = vec![from];
    let mut cycles = 0usize;
    for goal in legs {
        let d = goal - at;
        let n = ((d.norm() / (TRANSFER_SPEED * dt)).ceil() as usize).max(1);
        for i in 1..=n {
            let p = at + d * (i as f64 / n as f64);
            sim.command(&hold_at(p - offset, cfg))?;
            cycles += 1;
            if let Some(t) = sim.truth() {
                path.push(t.tool_point);
            }
        }
        at = goal;
    }
    // Settle over the start.
    for _ in 0..((0.2 / dt) as usize) {
        sim.command(&hold_at(above - offset, cfg))?;
        cycles += 1;
    }
    Ok(Transfer { to_sweep, from, to: above, height, duration: cycles as f64 * dt, path })
}

/// A command that holds the sensor origin at `p` with the controller's motion stiffness.
fn hold_at(p: Point3, cfg: &ScanConfig) -> Command {
    let p: Vector3 = p.coords;
    Command::hold(Isometry3::translation(p.x, p.y, p.z), cfg.control.stiffness, cfg.control.damping)
}

/// The scan's map against the scene's ground truth.
pub fn evaluate(cfg: &ScanConfig, map: &Map3d) -> Map3dMetrics {
    map3d::eval::evaluate(map, &cfg.scene.truth(), cfg.spacing(), cfg.tool.radius)
}

/// A scan's figures: how it ran and its map against the truth (the metrics JSON, the summary).
#[derive(Clone, Debug, serde::Serialize)]
pub struct Report {
    /// The scene.
    pub scene: String,
    /// The controller.
    pub method: String,
    /// `ball` or `roller`.
    pub tool: String,
    /// Every sweep of the plan reached its goal.
    pub completed: bool,
    /// Sweeps planned.
    pub sweeps_planned: usize,
    /// Sweeps run.
    pub sweeps_run: usize,
    /// Sweeps that reached their goal.
    pub sweeps_completed: usize,
    /// How each sweep ended.
    pub sweeps: Vec<SweepReport>,
    /// Simulated time, moves between sweeps included \[s\].
    pub sim_time_s: f64,
    /// Wall time of the command's scan \[s\] (not deterministic: left out of comparisons).
    pub wall_time_s: f64,
    /// Peak true contact force over every sweep \[N\].
    pub max_force_n: f64,
    /// The map against the scene's ground truth.
    pub map3d: Map3dMetrics,
}

/// How one sweep ended.
#[derive(Clone, Debug, serde::Serialize)]
pub struct SweepReport {
    /// Its index.
    pub index: usize,
    /// Its plane's y \[m\].
    pub y: f64,
    /// Reached its goal.
    pub completed: bool,
    /// Why it stopped, when it did not.
    pub abort_reason: Option<String>,
    /// Its simulated time \[s\].
    pub sim_time_s: f64,
    /// Its RMS error of the normal force \[N\].
    pub rms_force_error_n: f64,
    /// Its peak true contact force \[N\].
    pub max_force_n: f64,
}

impl Report {
    /// The report of `run`, evaluated as `metrics`, that took `wall` seconds.
    pub fn new(cfg: &ScanConfig, run: &ScanRun, metrics: &Map3dMetrics, wall: f64) -> Self {
        let sweeps: Vec<SweepReport> = run
            .sweeps
            .iter()
            .map(|s| SweepReport {
                index: s.plan.index,
                y: s.plan.y,
                completed: s.outcome.completed,
                abort_reason: s.outcome.stop.abort_reason(),
                sim_time_s: s.outcome.sim_time,
                rms_force_error_n: s.outcome.force.rms_error_n,
                max_force_n: s.outcome.force.max_n,
            })
            .collect();
        Report {
            scene: cfg.scene.name.clone(),
            method: cfg.control.method.as_str().into(),
            tool: cfg.tool.shape.as_str().into(),
            completed: run.completed,
            sweeps_planned: run.planned,
            sweeps_run: sweeps.len(),
            sweeps_completed: sweeps.iter().filter(|s| s.completed).count(),
            max_force_n: sweeps.iter().map(|s| s.max_force_n).fold(0.0, f64::max),
            sweeps,
            sim_time_s: run.sim_time(),
            wall_time_s: wall,
            map3d: metrics.clone(),
        }
    }

    /// As indented JSON, ending in a newline.
    pub fn to_json(&self) -> String {
        let mut s = serde_json::to_string_pretty(self).expect("a report serialises");
        s.push('\n');
        s
    }

    /// The command's summary, one line each.
    pub fn summary_lines(&self) -> Vec<String> {
        let m = &self.map3d;
        vec![
            format!(
                "{}-{}: {} ({}/{} sweeps reached their goal)",
                self.scene,
                self.method,
                if self.completed { "completed" } else { "not completed" },
                self.sweeps_completed,
                self.sweeps_planned
            ),
            format!(
                "  simulated {:.2} s in {:.2} s wall ({:.0}x real time), peak force {:.1} N",
                self.sim_time_s,
                self.wall_time_s,
                self.sim_time_s / self.wall_time_s.max(1e-9),
                self.max_force_n
            ),
            format!(
                "  cloud error mean {:.3} / p95 {:.3} / max {:.3} mm; height map p95 {:.3} mm; coverage {:.1}%",
                m.cloud_error_mm.mean,
                m.cloud_error_mm.p95,
                m.cloud_error_mm.max,
                m.heightmap_error_mm.p95,
                100.0 * m.coverage
            ),
            format!(
                "  creases: {}/{} matched, {} false{}",
                m.creases.matched,
                m.creases.truth,
                m.creases.false_edges,
                m.dihedral_err_max_deg.map(|d| format!(", dihedral error ≤ {d:.2}°")).unwrap_or_default()
            ),
        ]
    }
}
