//! A small harness, shared by both test suites: run the `haptimap` binary, read its outputs.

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
pub fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures").join(name)
}

/// Explores `scene` with `method` in `dir` (`--out run`, quiet, then `extra`); returns the paths
/// of the log and the online map.
pub fn explore(dir: &Path, scene: &str, method: &str, extra: &[&str]) -> (PathBuf, PathBuf) {
    let mut args = vec!["explore", "--scene", scene, "--method", method, "-q", "--out", "run"];
    args.extend_from_slice(extra);
    let o = run_in(dir, &args);
    assert!(o.status.success(), "{}", said(&o));
    let stem = format!("{scene}-{method}");
    (dir.join("run").join(format!("{stem}.mcap")), dir.join("run").join(format!("{stem}.json")))
}

/// A map file's text up to its `source` block (what the log's path and kind do not change).
pub fn without_source(map: &Path) -> String {
    let text = std::fs::read_to_string(map).unwrap();
    let at = text.find("  \"source\": {").expect("a source block");
    text[..at].to_string()
}
