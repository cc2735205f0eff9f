//! The independent checkers the conformance suite calls, in Python: the reference JSON Schema
//! validator (`jsonschema`), the official MCAP reader and writer (`mcap`, with
//! `mcap-ros2-support`), `rosbags`, `ezdxf`, Pillow, CairoSVG, trimesh, and Eclipse Cyclone DDS (`cyclonedds`) as a
//! ROS 2 peer. They are `python3`'s
//! on `PATH`; this suite installs nothing: when one is missing it fails, saying which and how to
//! install them ([`availability`]).

use crate::harness::said;
use serde_json::Value;
use std::ffi::OsStr;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::OnceLock;

/// The one command that installs every checker (`.ci/run` runs it).
pub const PIP_INSTALL: &str =
    "python3 -m pip install jsonschema ezdxf mcap mcap-ros2-support rosbags pillow cairosvg trimesh cyclonedds websockets";

/// The modules the checkers import, with the pip package of each.
const MODULES: [(&str, &str); 10] = [
    ("jsonschema", "jsonschema"),
    ("ezdxf", "ezdxf"),
    ("mcap", "mcap"),
    ("mcap_ros2", "mcap-ros2-support"),
    ("rosbags", "rosbags"),
    ("PIL", "pillow"),
    ("cairosvg", "cairosvg"),
    ("trimesh", "trimesh"),
    ("cyclonedds", "cyclonedds"),
    ("websockets", "websockets"),
];

/// Imports each module named on the command line; prints those that are missing and those that
/// fail to load (CairoSVG without the cairo library), as JSON.
const IMPORT_CHECK: &str = r#"
import importlib, json, sys
missing, broken = [], []
for m in sys.argv[1:]:
    try:
        importlib.import_module(m)
    except ModuleNotFoundError as e:
        if e.name == m:
            missing.append(m)
        else:
            broken.append(f"{m} (it needs the module {e.name})")
    except Exception as e:
        broken.append(f"{m} ({type(e).__name__}: {str(e)[:200]})")
print(json.dumps({"missing": missing, "broken": broken, "python": sys.executable, "version": sys.version.split()[0]}))
"#;

/// Whether `python3` runs and imports every checker; if not, the message that says what is
/// missing and how to install it. Asked once per run of the suite.
pub fn availability() -> Result<(), &'static str> {
    static CHECKED: OnceLock<Result<(), String>> = OnceLock::new();
    CHECKED.get_or_init(check).as_ref().map(|_| ()).map_err(String::as_str)
}

fn check() -> Result<(), String> {
    let install = format!(
        "Install them with:\n\n    {PIP_INSTALL}\n\nand, for CairoSVG, the cairo library (Debian and Ubuntu: apt-get install libcairo2).\n\
         This suite installs nothing itself (tests/README.md; .ci/run installs all of it)."
    );
    let o = Command::new("python3")
        .arg("-c")
        .arg(IMPORT_CHECK)
        .args(MODULES.map(|m| m.0))
        .output()
        .map_err(|e| {
            format!("conformance suite: its independent checkers need python3, which does not run ({e}).\n{install}")
        })?;
    let found: Option<Value> = o.status.success().then(|| serde_json::from_slice(&o.stdout).ok()).flatten();
    let Some(found) = found else {
        return Err(format!(
            "conformance suite: python3 could not check its checkers: {}\n{install}",
            said(&o)
        ));
    };
    let list = |k: &str| -> Vec<String> {
        found[k].as_array().unwrap().iter().map(|m| m.as_str().unwrap().to_string()).collect()
    };
    let (missing, broken) = (list("missing"), list("broken"));
    if missing.is_empty() && broken.is_empty() {
        return Ok(());
    }
    let mut what = Vec::new();
    if !missing.is_empty() {
        let named: Vec<String> = missing
            .iter()
            .map(|m| {
                let package = MODULES.iter().find(|x| x.0 == m).unwrap().1;
                if package == m {
                    m.clone()
                } else {
                    format!("{m} (pip package {package})")
                }
            })
            .collect();
        what.push(format!("cannot import {}", named.join(", ")));
    }
    if !broken.is_empty() {
        what.push(format!("cannot load {}", broken.join(", ")));
    }
    Err(format!(
        "conformance suite: the independent checkers it calls are missing.\npython3 ({}, Python {}) {}.\n{install}",
        found["python"].as_str().unwrap_or("?"),
        found["version"].as_str().unwrap_or("?"),
        what.join("; and ")
    ))
}

/// `python3`, its checkers importable; panics with [`availability`]'s message when they are not.
pub fn python() -> Command {
    if let Err(message) = availability() {
        panic!("{message}");
    }
    Command::new("python3")
}

/// A checker script of `tests/conformance/tools`.
pub fn tool(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/conformance/tools").join(name)
}

/// Runs the Python `script` with `args`; asserts it succeeds.
pub fn run_script<S: AsRef<OsStr>>(script: &str, args: &[S]) -> Output {
    let o = python().arg("-c").arg(script).args(args).output().expect("python3 runs");
    assert!(
        o.status.success(),
        "the Python checker failed on {:?}: {}",
        args.iter().map(|a| a.as_ref()).collect::<Vec<_>>(),
        said(&o)
    );
    o
}

/// Runs the Python `script` with `args` and parses what it prints as JSON.
pub fn run_python<S: AsRef<OsStr>>(script: &str, args: &[S]) -> Value {
    let o = run_script(script, args);
    serde_json::from_slice(&o.stdout).unwrap_or_else(|e| panic!("{e}: {}", said(&o)))
}

/// `tests/conformance/tools/checklog.py` (the official `mcap` reader, CRCs checked; every
/// message against its channel's schema and the official Foxglove schemas) on a haptimap log.
pub fn checklog(log: &Path) {
    let o = python().arg(tool("checklog.py")).arg(log).output().expect("python3 runs");
    assert!(o.status.success(), "the official reader refuses {}: {}", log.display(), said(&o));
}

/// `tests/conformance/tools/checkscanlog.py` on a scan log of `sweeps` sweeps.
pub fn checkscanlog(log: &Path, sweeps: usize) {
    let o = python()
        .arg(tool("checkscanlog.py"))
        .arg(log)
        .arg(sweeps.to_string())
        .output()
        .expect("python3 runs");
    assert!(o.status.success(), "checkscanlog refuses {}: {}", log.display(), said(&o));
}

/// A JSON Schema validator process (the reference implementation, Draft 2020-12) on one schema
/// file of `src/`, shared by every test: one JSON document a line in, `OK` or `ERR …` (the first
/// five errors, by path) a line out.
struct Validator {
    stdin: std::process::ChildStdin,
    stdout: std::io::BufReader<std::process::ChildStdout>,
}

const VALIDATOR: &str = r#"
import sys, json
import jsonschema
schema = json.load(open(sys.argv[1]))
jsonschema.Draft202012Validator.check_schema(schema)
v = jsonschema.Draft202012Validator(schema)
print("READY", flush=True)
for line in sys.stdin:
    errs = sorted(v.iter_errors(json.loads(line)), key=lambda e: list(e.absolute_path))
    if errs:
        print("ERR " + "; ".join(e.message[:200] + " at /" + "/".join(map(str, e.absolute_path)) for e in errs[:5]), flush=True)
    else:
        print("OK", flush=True)
"#;

impl Validator {
    fn start(schema: &str) -> std::sync::Mutex<Validator> {
        use std::io::BufRead;
        use std::process::Stdio;
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(schema);
        // It lives as long as the test binary: when the binary exits, its stdin closes and it ends.
        #[allow(clippy::zombie_processes)]
        let mut child = python()
            .args(["-c", VALIDATOR])
            .arg(path)
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .spawn()
            .expect("python3 runs");
        let mut stdout = std::io::BufReader::new(child.stdout.take().unwrap());
        let mut line = String::new();
        stdout.read_line(&mut line).unwrap();
        assert_eq!(line.trim(), "READY", "the schema validator did not start: {line}");
        std::sync::Mutex::new(Validator { stdin: child.stdin.take().unwrap(), stdout })
    }

    /// `Ok` or the validator's errors for the JSON document `text`.
    fn check(v: &std::sync::Mutex<Validator>, text: &str) -> Result<(), String> {
        use std::io::{BufRead, Write};
        let mut v = v.lock().unwrap_or_else(|e| e.into_inner());
        assert!(!text.contains('\n'), "one line of JSON");
        writeln!(v.stdin, "{text}").unwrap();
        v.stdin.flush().unwrap();
        let mut line = String::new();
        v.stdout.read_line(&mut line).unwrap();
        match line.trim() {
            "OK" => Ok(()),
            other => Err(other.to_string()),
        }
    }
}

/// Validates the JSON text of a 2D map against the shipped schema, `src/map/map.schema.json`:
/// `Ok` or the validator's errors.
pub fn validate_map(text: &str) -> Result<(), String> {
    static V: OnceLock<std::sync::Mutex<Validator>> = OnceLock::new();
    let v = V.get_or_init(|| Validator::start("src/map/map.schema.json"));
    let one_line: Value = serde_json::from_str(text).expect("JSON");
    Validator::check(v, &one_line.to_string())
}

/// Asserts a 2D map is valid against the shipped schema, `src/map/map.schema.json`.
pub fn assert_valid_map(map: &haptimap::map::ContourMap) {
    if let Err(e) = validate_map(&map.to_json()) {
        panic!("the map does not validate against src/map/map.schema.json: {e}");
    }
}

/// Validates the JSON text of a 3D map against the shipped schema, `src/map3d/map3d.schema.json`:
/// `Ok` or the validator's errors.
pub fn validate_map3d(text: &str) -> Result<(), String> {
    static V: OnceLock<std::sync::Mutex<Validator>> = OnceLock::new();
    let v = V.get_or_init(|| Validator::start("src/map3d/map3d.schema.json"));
    let one_line: Value = serde_json::from_str(text).expect("JSON");
    Validator::check(v, &one_line.to_string())
}
