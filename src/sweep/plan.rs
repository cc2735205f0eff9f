//! A sweep's plan: its axes — scenes × methods × speeds × seeds × noise presets, with the force
//! and the time limit shared by every run — from flags ([`Axes`]) or a plan file
//! ([`Plan::load`]), expanded into the ordered list of runs ([`PlannedRun`], each with a stable
//! id), a hash that names the plan, and its shards ([`Shard`]).
//!
//! The order is the axes' own, nested as written: scene outermost, then method, speed, seed,
//! and noise innermost. A run's id says what it is (`stool-m2-0.125-s3-realistic`), so two
//! plans that share a run give it the same id; its index is its place in this plan. The hash
//! covers the axes as recorded and the full definition of every scene (a scene file that
//! changed makes another plan), so shards run on different machines can be told apart.

use crate::config::{RunConfig, RunSettings, DURATION, FORCE, SPEED};
use crate::control::Method;
use crate::error::{Error, Result};
use crate::scene::{self, Scene};
use crate::sim::NoisePreset;
use clap::ValueEnum;
use serde::{Deserialize, Serialize};
use serde_json::Value;
use std::path::{Path, PathBuf};

/// The most runs a plan may have.
pub const MAX_RUNS: usize = 100_000;
/// The largest plan file read \[bytes\].
const MAX_PLAN_FILE: u64 = 1 << 20;
/// The fields of a plan file, in the order they are documented.
const FIELDS: [&str; 7] = ["scenes", "methods", "speeds", "seeds", "noise", "force", "max_time"];

/// The axes of a sweep: as given (flags or a plan file, scenes by name or file), and as
/// `sweep.json` records them ([`Plan::record`]: scenes by name).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Axes {
    /// Built-in scene names or scene files (default: stool, triangle, box).
    pub scenes: Vec<String>,
    /// Controllers: m1, m2 (the paper's), m3 (ours) (default: m1, m2).
    pub methods: Vec<Method>,
    /// Speeds along the surface \[m/s\], each in (0, 0.25] (default: 0.02).
    pub speeds: Vec<f64>,
    /// Seeds (default: 0).
    pub seeds: Vec<u64>,
    /// Sensor presets (default: none).
    pub noise: Vec<NoisePreset>,
    /// Desired normal force of every run \[N\], in [0.5, 50] (default 10).
    pub force: f64,
    /// Time limit of every run \[s\], in (0, 3600] (default 300).
    pub max_time: f64,
}

impl Default for Axes {
    fn default() -> Self {
        Axes {
            scenes: scene::builtin::NAMES.iter().map(|s| s.to_string()).collect(),
            methods: Method::ALL.to_vec(),
            speeds: vec![RunSettings::default().speed],
            seeds: vec![0],
            noise: vec![NoisePreset::None],
            force: RunSettings::default().force,
            max_time: RunSettings::default().max_time,
        }
    }
}

/// One run of a plan.
#[derive(Clone, Debug, PartialEq)]
pub struct PlannedRun {
    /// Its place in the plan, from 0.
    pub index: usize,
    /// `<scene>-<method>-<speed>-s<seed>-<noise>`.
    pub id: String,
    /// Index of its scene in [`Plan::scenes`].
    pub scene: usize,
    /// Its settings.
    pub settings: RunSettings,
}

/// A plan expanded: its scenes loaded, its runs in order, its hash.
#[derive(Clone, Debug)]
pub struct Plan {
    /// The axes as `sweep.json` records them: the scenes by name.
    pub record: Axes,
    /// The scenes, in the plan's order.
    pub scenes: Vec<Scene>,
    /// The scene files read (for the check that no output overwrites one).
    pub scene_files: Vec<PathBuf>,
    /// Every run, in order.
    pub runs: Vec<PlannedRun>,
    /// 16 hex digits naming the plan (FNV-1a, 64 bits, of the record and the scenes).
    pub hash: String,
}

/// The K-th of N deterministic slices of a plan: run `i` (from 0) belongs to shard
/// `i mod N + 1`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Shard {
    /// Which slice, from 1.
    pub k: usize,
    /// How many slices.
    pub n: usize,
}

/// The most shards a plan may be cut into.
pub const MAX_SHARDS: usize = 10_000;

impl Shard {
    /// The whole plan: shard 1 of 1.
    pub const WHOLE: Shard = Shard { k: 1, n: 1 };

    /// Parses `K/N`, 1 ≤ K ≤ N ≤ 10000.
    ///
    /// # Errors
    /// What is wrong, with the range.
    pub fn parse(s: &str) -> std::result::Result<Shard, String> {
        let (k, n) = s.split_once('/').ok_or_else(|| format!("`{s}` is not K/N (e.g. 2/8)"))?;
        let num = |x: &str| x.trim().parse::<usize>().map_err(|_| format!("`{s}` is not K/N (e.g. 2/8)"));
        let (k, n) = (num(k)?, num(n)?);
        if !(1..=MAX_SHARDS).contains(&n) || !(1..=n).contains(&k) {
            return Err(format!("{k}/{n} is out of range: 1 ≤ K ≤ N ≤ {MAX_SHARDS}"));
        }
        Ok(Shard { k, n })
    }

    /// Whether run `index` belongs to this shard.
    pub fn holds(&self, index: usize) -> bool {
        index % self.n == self.k - 1
    }
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.k, self.n)
    }
}

impl Plan {
    /// The plan of `axes`; scene files are found from the working directory.
    ///
    /// # Errors
    /// [`Error::ConfigInvalid`] naming the axis (`speeds`, `scenes`, …) for an empty axis, a
    /// value given twice, a value out of range or too many runs; a scene's own errors
    /// ([`Error::UnknownScene`], [`Error::SceneInvalid`], [`Error::Io`]).
    pub fn new(axes: &Axes) -> Result<Plan> {
        Plan::build(axes, None)
    }

    /// Loads a plan file: a JSON object with the fields of [`Axes`] (`scenes`, `methods`,
    /// `speeds`, `seeds`, `noise`, `force`, `max_time`), each optional with the same default as
    /// the flags. Scene files are found relative to the plan file's folder.
    ///
    /// # Errors
    /// [`Error::BadFile`] naming the field (`speeds[2]: 0.3 is out of range …`, `colour:
    /// unknown field`, `seeds: given twice`); a scene's own errors.
    pub fn load(path: &Path) -> Result<Plan> {
        let bad = |field: &str, reason: String| Error::BadFile {
            path: path.to_path_buf(),
            reason: format!("{field}: {reason}"),
        };
        let text = crate::input::read_text(path, MAX_PLAN_FILE)?;
        let text = crate::input::strip_bom(&text);
        crate::input::check_structure(text, 200_000, 4).map_err(|r| bad("(file)", r))?;
        let root: Value =
            serde_json::from_str(text).map_err(|e| bad("(file)", format!("not valid JSON: {e}")))?;
        if let Some((_, key)) = crate::input::duplicate_key(text) {
            return Err(bad(&key, format!("`{key}` is given twice (which one is meant?)")));
        }
        let Value::Object(fields) = root else {
            return Err(bad("(file)", "must be a JSON object with the fields of a plan".into()));
        };
        let base = path.parent().filter(|d| !d.as_os_str().is_empty());
        parse_axes(&fields).and_then(|axes| Plan::build(&axes, base)).map_err(|e| match e {
            Error::ConfigInvalid { field, reason } => bad(&field, reason),
            other => other,
        })
    }

    fn build(axes: &Axes, base: Option<&Path>) -> Result<Plan> {
        let names: Vec<&str> = axes.scenes.iter().map(String::as_str).collect();
        let methods: Vec<&str> = axes.methods.iter().map(|m| m.as_str()).collect();
        let speeds: Vec<String> = axes.speeds.iter().map(|v| v.to_string()).collect();
        let seeds: Vec<String> = axes.seeds.iter().map(|v| v.to_string()).collect();
        let noise: Vec<&str> = axes.noise.iter().map(|n| n.as_str()).collect();
        distinct("scenes", &names)?;
        distinct("methods", &methods)?;
        distinct("speeds", &speeds)?;
        distinct("seeds", &seeds)?;
        distinct("noise", &noise)?;
        for v in &axes.speeds {
            SPEED.check(*v).map_err(|r| Error::config("speeds", r))?;
        }
        FORCE.check(axes.force).map_err(|r| Error::config("force", r))?;
        DURATION.check(axes.max_time).map_err(|r| Error::config("max_time", r))?;
        let total = [names.len(), methods.len(), speeds.len(), seeds.len(), noise.len()]
            .iter()
            .try_fold(1usize, |a, n| a.checked_mul(*n))
            .filter(|t| *t <= MAX_RUNS);
        let Some(total) = total else {
            return Err(Error::config("plan", format!("more than {MAX_RUNS} runs")));
        };
        let (mut scenes, mut scene_files) = (Vec::new(), Vec::new());
        for given in &axes.scenes {
            let path = match base {
                Some(b) if scene::builtin::by_name(given).is_none() && Path::new(given).is_relative() => {
                    b.join(given)
                }
                _ => PathBuf::from(given),
            };
            let s = crate::scene3d::resolve_2d(&path.to_string_lossy())?;
            if scene::builtin::by_name(given).is_none() {
                scene_files.push(path);
            }
            if let Some(i) = scenes.iter().position(|o: &Scene| o.name == s.name) {
                return Err(Error::config(
                    "scenes",
                    format!(
                        "`{}` and `{given}` are both named `{}`: their runs' ids would be the same",
                        axes.scenes[i], s.name
                    ),
                ));
            }
            scenes.push(s);
        }
        let record = Axes { scenes: scenes.iter().map(|s| s.name.clone()).collect(), ..axes.clone() };
        let mut runs = Vec::with_capacity(total);
        for (si, s) in scenes.iter().enumerate() {
            for &method in &axes.methods {
                for &speed in &axes.speeds {
                    for &seed in &axes.seeds {
                        for &noise in &axes.noise {
                            let settings = RunSettings {
                                method,
                                seed,
                                speed,
                                noise,
                                force: axes.force,
                                max_time: axes.max_time,
                                ..RunSettings::default()
                            };
                            runs.push(PlannedRun {
                                index: runs.len(),
                                id: run_id(&s.name, &settings),
                                scene: si,
                                settings,
                            });
                        }
                    }
                }
            }
        }
        let canonical = serde_json::to_string(&serde_json::json!({ "plan": record, "scenes": scenes }))
            .expect("a plan serialises");
        let hash = format!("{:016x}", fnv1a64(canonical.as_bytes()));
        Ok(Plan { record, scenes, scene_files, runs, hash })
    }

    /// The configuration of `run`.
    ///
    /// # Errors
    /// [`Error::ConfigInvalid`] when a setting is refused.
    pub fn config(&self, run: &PlannedRun) -> Result<RunConfig> {
        run.settings.config(self.scenes[run.scene].clone())
    }

    /// The runs of `shard`, in order.
    pub fn shard(&self, shard: Shard) -> impl Iterator<Item = &PlannedRun> + '_ {
        self.runs.iter().filter(move |r| shard.holds(r.index))
    }
}

/// A run's id: `<scene>-<method>-<speed>-s<seed>-<noise>`.
pub fn run_id(scene: &str, s: &RunSettings) -> String {
    format!("{scene}-{}-{}-s{}-{}", s.method.as_str(), s.speed, s.seed, s.noise.as_str())
}

/// Refuses an empty axis and a value given twice.
fn distinct(field: &str, values: &[impl AsRef<str>]) -> Result<()> {
    if values.is_empty() {
        return Err(Error::config(field, "is empty: give at least one value"));
    }
    for (i, v) in values.iter().enumerate() {
        if values[..i].iter().any(|w| w.as_ref() == v.as_ref()) {
            return Err(Error::config(field, format!("{} is given twice", v.as_ref())));
        }
    }
    Ok(())
}

/// The axes of a plan file's fields; errors name the field.
fn parse_axes(fields: &serde_json::Map<String, Value>) -> Result<Axes> {
    let mut axes = Axes::default();
    for (key, v) in fields {
        let field = key.as_str();
        let one = |r: std::result::Result<f64, String>| r.map_err(|reason| Error::config(field, reason));
        match field {
            "scenes" => {
                axes.scenes =
                    list(v, field, |x| x.as_str().map(str::to_string).ok_or_else(|| must("a string", x)))?
            }
            "methods" => axes.methods = list(v, field, variant)?,
            "speeds" => axes.speeds = list(v, field, |x| number(x, SPEED))?,
            "seeds" => {
                axes.seeds = list(v, field, |x| x.as_u64().ok_or_else(|| must("a whole number ≥ 0", x)))?
            }
            "noise" => axes.noise = list(v, field, variant)?,
            "force" => axes.force = one(number(v, FORCE))?,
            "max_time" => axes.max_time = one(number(v, DURATION))?,
            other => {
                return Err(Error::config(other, format!("unknown field (a plan has {})", FIELDS.join(", "))))
            }
        }
    }
    Ok(axes)
}

/// "must be WHAT, got VALUE".
fn must(what: &str, got: &Value) -> String {
    format!("must be {what}, got {got}")
}

/// A JSON list whose every element `parse` takes, or the element that it does not.
fn list<T>(
    v: &Value,
    field: &str,
    parse: impl Fn(&Value) -> std::result::Result<T, String>,
) -> Result<Vec<T>> {
    let Value::Array(items) = v else {
        return Err(Error::config(field, must("a list", v)));
    };
    items
        .iter()
        .enumerate()
        .map(|(i, x)| parse(x).map_err(|r| Error::config(format!("{field}[{i}]"), r)))
        .collect()
}

/// A JSON number in `range`.
fn number(v: &Value, range: crate::config::Range) -> std::result::Result<f64, String> {
    range.check(v.as_f64().ok_or_else(|| must("a number", v))?)
}

/// One of a clap value enum's names (aliases too), as a JSON string.
fn variant<T: ValueEnum>(v: &Value) -> std::result::Result<T, String> {
    let names: Vec<String> = T::value_variants()
        .iter()
        .filter_map(|x| x.to_possible_value())
        .map(|p| p.get_name().to_string())
        .collect();
    v.as_str()
        .and_then(|s| T::from_str(s, false).ok())
        .ok_or_else(|| must(&format!("one of {}", names.join(", ")), v))
}

/// FNV-1a, 64 bits: a stable hash with no dependency (not for security: it names a plan).
fn fnv1a64(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, b| (h ^ u64::from(*b)).wrapping_mul(0x0000_0100_0000_01b3))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn axes() -> Axes {
        Axes {
            scenes: vec!["triangle".into(), "stool".into()],
            methods: vec![Method::M1, Method::M2],
            speeds: vec![0.05, 0.125],
            seeds: vec![0, 1, 2],
            noise: vec![NoisePreset::None],
            ..Axes::default()
        }
    }

    #[test]
    fn the_axes_expand_in_order_with_stable_ids() {
        let p = Plan::new(&axes()).unwrap();
        assert_eq!(p.runs.len(), 24);
        assert_eq!(p.runs[0].id, "triangle-m1-0.05-s0-none");
        assert_eq!(p.runs[1].id, "triangle-m1-0.05-s1-none");
        assert_eq!(p.runs[3].id, "triangle-m1-0.125-s0-none");
        assert_eq!(p.runs[23].id, "stool-m2-0.125-s2-none");
        assert!(p.runs.iter().enumerate().all(|(i, r)| r.index == i));
        // The same axes, the same hash; another axis, another.
        assert_eq!(p.hash, Plan::new(&axes()).unwrap().hash);
        assert_eq!(p.hash.len(), 16);
        let other = Plan::new(&Axes { seeds: vec![0, 1], ..axes() }).unwrap();
        assert_ne!(p.hash, other.hash);
        let cfg = p.config(&p.runs[23]).unwrap();
        assert_eq!((cfg.scene.name.as_str(), cfg.control.method, cfg.seed), ("stool", Method::M2, 2));
    }

    #[test]
    fn shards_are_disjoint_and_cover_the_plan() {
        let p = Plan::new(&axes()).unwrap();
        let mut seen = vec![0; p.runs.len()];
        for k in 1..=5 {
            for r in p.shard(Shard { k, n: 5 }) {
                seen[r.index] += 1;
            }
        }
        assert!(seen.iter().all(|n| *n == 1));
        assert_eq!(Shard::parse("2/8"), Ok(Shard { k: 2, n: 8 }));
        for bad in ["0/3", "4/3", "1/0", "x", "1/2/3", "-1/2"] {
            assert!(Shard::parse(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn bad_axes_name_the_axis() {
        let e = |a: Axes| Plan::new(&a).unwrap_err().to_string();
        assert!(e(Axes { speeds: vec![0.05, 0.05], ..axes() }).contains("speeds: 0.05 is given twice"));
        assert!(e(Axes { seeds: vec![], ..axes() }).contains("seeds: is empty"));
        assert!(e(Axes { speeds: vec![0.3], ..axes() }).contains("(0, 0.25] m/s"));
        assert!(e(Axes { scenes: vec!["nowhere".into()], ..axes() }).contains("unknown scene `nowhere`"));
        let many = Axes { seeds: (0..50_000).collect(), ..axes() };
        assert!(e(many).contains("more than 100000 runs"));
    }

    #[test]
    fn plan_files_are_checked_field_by_field() {
        let d = tempfile::tempdir().unwrap();
        let load = |text: &str| {
            let p = d.path().join("plan.json");
            std::fs::write(&p, text).unwrap();
            Plan::load(&p).map_err(|e| e.to_string())
        };
        let p =
            load(r#"{"scenes": ["triangle"], "methods": ["m2"], "speeds": [0.1], "seeds": [4, 5]}"#).unwrap();
        assert_eq!(p.runs.len(), 2);
        assert_eq!(p.runs[1].id, "triangle-m2-0.1-s5-none");
        for (text, want) in [
            (r#"{"speeds": [0.1, 0.3]}"#, "speeds[1]: 0.3 is out of range: (0, 0.25] m/s"),
            (r#"{"colour": 1}"#, "colour: unknown field"),
            (r#"{"seeds": [1], "seeds": [2]}"#, "seeds: `seeds` is given twice"),
            (r#"{"methods": ["m9"]}"#, "methods[0]: must be one of m1, m2, m3, got \"m9\""),
            (r#"{"seeds": [-1]}"#, "seeds[0]: must be a whole number ≥ 0, got -1"),
            (r#"{"noise": "harsh"}"#, "noise: must be a list"),
            (r#"{"force": 100}"#, "force: 100 is out of range"),
            (r#"{"speeds": [0.1, 0.1]}"#, "speeds: 0.1 is given twice"),
            (r#"[1]"#, "(file): must be a JSON object"),
            ("{", "(file): not valid JSON"),
        ] {
            let e = load(text).unwrap_err();
            assert!(e.contains("plan.json: ") && e.contains(want), "{text}: {e}");
        }
        // Scene files next to the plan.
        std::fs::write(
            d.path().join("bump.json"),
            r#"{"objects": [{"polygon": [[0.1, 0], [0.2, 0], [0.15, 0.02]]}]}"#,
        )
        .unwrap();
        let p = load(r#"{"scenes": ["bump.json", "stool"]}"#).unwrap();
        assert_eq!(p.record.scenes, ["bump", "stool"]);
        assert_eq!(p.scene_files, [d.path().join("bump.json")]);
    }
}
