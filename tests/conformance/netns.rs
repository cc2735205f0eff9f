//! A network namespace for a test's own traffic (DDS, the live view): DDS and WebSocket
//! traffic of the conformance suite never leaves it.

use std::path::Path;
use std::process::{Command, Output};

/// Runs the shell `script` in `dir`, in a network namespace of its own: loopback up, multicast
/// on it, a multicast route through it (`unshare -n` as root, `unshare -rn` otherwise).
/// `$HAPTIMAP` is the binary under test, `$PYTHON` the checkers' python3, and `env` adds more.
pub fn in_netns(dir: &Path, script: &str, env: &[(&str, &Path)]) -> Output {
    let root = unsafe { libc::geteuid() } == 0;
    let setup = "ip link set lo up && ip link set lo multicast on && ip route add 224.0.0.0/4 dev lo";
    let python = crate::checkers::python().get_program().to_owned();
    let mut c = Command::new("unshare");
    c.arg(if root { "-n" } else { "-rn" })
        .args(["bash", "-c", &format!("set -u; {setup} || exit 99; {script}")])
        .current_dir(dir)
        .env("HAPTIMAP", env!("CARGO_BIN_EXE_haptimap"))
        .env("PYTHON", python);
    for (k, v) in env {
        c.env(k, v);
    }
    c.output().expect("unshare runs")
}
