//! A small harness: run the `haptimap` binary, read its outputs.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The binary under test.
pub fn haptimap() -> Command {
    Command::new(env!("CARGO_BIN_EXE_haptimap"))
}

/// Runs the binary with `args` in `dir` and returns its output.
pub fn run_in(dir: &Path, args: &[&str]) -> Output {
    haptimap().current_dir(dir).args(args).output().expect("the binary runs")
}

/// A fresh temporary directory.
pub fn tempdir() -> tempfile::TempDir {
    tempfile::tempdir().expect("temp dir")
}

/// A command's standard error, as text.
pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Prints what a failed command said, for the assertion message.
pub fn said(o: &Output) -> String {
    format!(
        "exit {:?}\n--- stdout\n{}\n--- stderr\n{}",
        o.status.code(),
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

/// Reads a JSON file.
pub fn read_json(p: &Path) -> serde_json::Value {
    let text = std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

/// Path of a test fixture.
#[allow(dead_code)]
pub fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures").join(name)
}

/// Validates a map against the shipped JSON Schema with the reference Python implementation
/// (`pip install jsonschema`), through one validator process shared by every test.
pub fn assert_valid_map(map: &haptimap::map::ContourMap) {
    use std::io::{BufRead, BufReader, Write};
    use std::process::{ChildStdin, ChildStdout, Stdio};
    use std::sync::{Mutex, OnceLock};
    struct Validator {
        stdin: ChildStdin,
        stdout: BufReader<ChildStdout>,
    }
    static VALIDATOR: OnceLock<Mutex<Validator>> = OnceLock::new();
    const SCRIPT: &str = r#"
import sys, json
try:
    import jsonschema
except ImportError:
    print("ERR python module jsonschema missing: pip install jsonschema", flush=True); sys.exit(1)
schema = json.load(open(sys.argv[1]))
jsonschema.Draft202012Validator.check_schema(schema)
v = jsonschema.Draft202012Validator(schema)
print("READY", flush=True)
for line in sys.stdin:
    errs = sorted(v.iter_errors(json.loads(line)), key=lambda e: list(e.absolute_path))
    if errs:
        print("ERR " + "; ".join(e.message[:200] + " at /" + "/".join(map(str, e.absolute_path)) for e in errs[:3]), flush=True)
    else:
        print("OK", flush=True)
"#;
    let v = VALIDATOR.get_or_init(|| {
        let schema = Path::new(env!("CARGO_MANIFEST_DIR")).join("src/map/map.schema.json");
        // It lives as long as the test binary: when the binary exits, its stdin closes and it ends.
        #[allow(clippy::zombie_processes)]
        let mut child = python()
            .args(["-c", SCRIPT])
            .arg(schema)
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .spawn()
            .expect("python3 runs (the schema check needs python3 with `pip install jsonschema`)");
        let mut stdout = BufReader::new(child.stdout.take().unwrap());
        let mut line = String::new();
        stdout.read_line(&mut line).unwrap();
        assert_eq!(line.trim(), "READY", "schema validator did not start: {line}");
        Mutex::new(Validator { stdin: child.stdin.take().unwrap(), stdout })
    });
    let mut v = v.lock().unwrap_or_else(|e| e.into_inner());
    let text = serde_json::to_string(map).unwrap();
    writeln!(v.stdin, "{text}").unwrap();
    v.stdin.flush().unwrap();
    let mut line = String::new();
    v.stdout.read_line(&mut line).unwrap();
    assert_eq!(line.trim(), "OK", "map does not validate against src/map/map.schema.json: {line}");
}

/// The Python packages the independent checkers need (PyPI names, module names).
const PY_PACKAGES: [(&str, &str); 8] = [
    ("jsonschema", "jsonschema"),
    ("mcap", "mcap"),
    ("mcap-ros2-support", "mcap_ros2"),
    ("rosbags", "rosbags"),
    ("ezdxf", "ezdxf"),
    ("pillow", "PIL"),
    ("cairosvg", "cairosvg"),
    ("trimesh", "trimesh"),
];

/// `python3`, with the checkers' packages importable: when one is missing it is installed once
/// with pip into the build's temporary directory, so that `cargo test` on a fresh machine needs
/// nothing but Python and pip. If that fails, every test that needs Python fails and says why.
pub fn python() -> Command {
    use std::sync::OnceLock;
    static PATH: OnceLock<Result<Option<PathBuf>, String>> = OnceLock::new();
    let path = PATH.get_or_init(|| {
        let modules: Vec<&str> = PY_PACKAGES.iter().map(|p| p.1).collect();
        let check = format!("import {}", modules.join(", "));
        let ok = |extra: Option<&Path>| {
            let mut c = Command::new("python3");
            if let Some(p) = extra {
                c.env("PYTHONPATH", p);
            }
            c.args(["-c", &check]).output().map(|o| o.status.success()).unwrap_or(false)
        };
        if ok(None) {
            return Ok(None);
        }
        let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("py-deps");
        if ok(Some(&dir)) {
            return Ok(Some(dir));
        }
        let packages: Vec<&str> = PY_PACKAGES.iter().map(|p| p.0).collect();
        let o = Command::new("python3")
            .args(["-m", "pip", "install", "--quiet", "--disable-pip-version-check", "--target"])
            .arg(&dir)
            .args(&packages)
            .output()
            .map_err(|e| format!("cannot run python3 -m pip ({e}): install Python 3 with pip"))?;
        if !o.status.success() || !ok(Some(&dir)) {
            return Err(format!(
                "the tests' independent checkers need `pip install {}`; installing them failed: {}",
                packages.join(" "),
                String::from_utf8_lossy(&o.stderr)
            ));
        }
        Ok(Some(dir))
    });
    match path {
        Ok(p) => {
            let mut c = Command::new("python3");
            if let Some(p) = p {
                c.env("PYTHONPATH", p);
            }
            c
        }
        Err(e) => panic!("{e}"),
    }
}
