//! Hostile input and faults, class by class (issue 9): nothing panics, nothing blows up in time
//! or memory, nothing half-true is written, and every exit code is the documented one — 0 ok,
//! 1 a bad file, 2 a bad flag value, 3 finished with data lost, 4 a run short of its goal.

use crate::harness::{haptimap, run_in, said, stderr, tempdir};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

/// The environment variable that makes this test executable the measuring launcher of
/// [`run_measured`]: its value is the file the launcher writes the peak into.
#[cfg(target_os = "linux")]
const MEASURE_ENV: &str = "HAPTIMAP_TEST_MEASURE_PEAK_INTO";

/// Runs the binary with `args` in `dir`; returns its output and its peak resident memory [KiB].
///
/// The peak is measured by a small launcher, not by this test process: a child's `ru_maxrss`
/// starts from its parent's resident size when it is spawned (at `exec` Linux keeps the
/// high-water mark of the address space the child leaves, which for a forked or vforked child is
/// its parent's), and this process holds what the other tests made. The launcher is this test
/// executable itself, started afresh with [`MEASURE_ENV`] set (a few MiB, see
/// [`MEASURING_LAUNCHER`]): it spawns `haptimap`, reaps it, and writes its children's
/// `ru_maxrss` — `haptimap`'s own peak, raised at most to the launcher's few MiB.
#[cfg(target_os = "linux")]
fn run_measured(dir: &Path, args: &[&str]) -> (Output, i64) {
    let peak = dir.join(".peak");
    let o = Command::new(std::env::current_exe().unwrap())
        .current_dir(dir)
        .env(MEASURE_ENV, &peak)
        .arg(env!("CARGO_BIN_EXE_haptimap"))
        .args(args)
        .output()
        .unwrap();
    let kib = std::fs::read_to_string(&peak).unwrap().trim().parse().unwrap();
    (o, kib)
}

/// Runs before the test harness's `main`, in every start of this executable (glibc calls the
/// functions of `.init_array` with `argc`, `argv` and `envp`): when [`MEASURE_ENV`] is set, the
/// process is [`run_measured`]'s launcher and never reaches the harness.
#[cfg(target_os = "linux")]
#[used]
#[link_section = ".init_array"]
static MEASURING_LAUNCHER: extern "C" fn(
    libc::c_int,
    *const *const libc::c_char,
    *const *const libc::c_char,
) = measuring_launcher;

/// The launcher's side: runs `argv[1..]` with this process's standard streams, reaps it, writes
/// `ru_maxrss` of the children [KiB] into the file [`MEASURE_ENV`] names, and exits with the
/// command's exit code (128 + the signal if a signal ended it).
#[cfg(target_os = "linux")]
extern "C" fn measuring_launcher(
    argc: libc::c_int,
    argv: *const *const libc::c_char,
    _envp: *const *const libc::c_char,
) {
    use std::os::unix::ffi::OsStrExt;
    use std::os::unix::process::ExitStatusExt;
    let Some(peak) = std::env::var_os(MEASURE_ENV) else { return };
    let args: Vec<std::ffi::OsString> = (1..argc as usize)
        // SAFETY: glibc passes the process's `argc` and `argv`: `argc` valid C strings.
        .map(|k| {
            std::ffi::OsStr::from_bytes(unsafe { std::ffi::CStr::from_ptr(*argv.add(k)) }.to_bytes())
                .to_owned()
        })
        .collect();
    let Some((program, rest)) = args.split_first() else {
        eprintln!("measuring launcher: no command");
        std::process::exit(125);
    };
    let status = match Command::new(program).args(rest).env_remove(MEASURE_ENV).status() {
        Ok(s) => s,
        Err(e) => {
            eprintln!("measuring launcher: cannot run {}: {e}", program.to_string_lossy());
            std::process::exit(125);
        }
    };
    // SAFETY: getrusage writes the children's usage into our zeroed local.
    let mut usage: libc::rusage = unsafe { std::mem::zeroed() };
    if unsafe { libc::getrusage(libc::RUSAGE_CHILDREN, &mut usage) } != 0 {
        eprintln!("measuring launcher: getrusage: {}", std::io::Error::last_os_error());
        std::process::exit(125);
    }
    if let Err(e) = std::fs::write(&peak, usage.ru_maxrss.to_string()) {
        eprintln!("measuring launcher: cannot write {}: {e}", peak.to_string_lossy());
        std::process::exit(125);
    }
    std::process::exit(status.code().unwrap_or_else(|| 128 + status.signal().unwrap_or(0)));
}

/// Runs a shell command line in `dir` (for pipes and limits), with `haptimap` on its path.
fn sh(dir: &Path, script: &str) -> Output {
    let bin = Path::new(env!("CARGO_BIN_EXE_haptimap"));
    let path = format!("{}:{}", bin.parent().unwrap().display(), std::env::var("PATH").unwrap_or_default());
    Command::new("bash").arg("-c").arg(script).current_dir(dir).env("PATH", path).output().unwrap()
}

fn no_panic(o: &Output) {
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(!e.contains("panicked") && !e.contains("RUST_BACKTRACE"), "{}", said(o));
}

/// A short haptimap log of a stool run in `dir`.
fn short_log(dir: &Path, seconds: &str) -> PathBuf {
    let o = run_in(dir, &["explore", "--scene", "stool", "--max-time", seconds, "--out", "src", "-q"]);
    assert!(o.status.code() == Some(4) || o.status.success(), "{}", said(&o));
    dir.join("src/stool-m1.mcap")
}

// --- Panics -------------------------------------------------------------------------------

#[test]
fn a_closed_pipe_ends_quietly_and_a_full_disk_is_an_error() {
    let d = tempdir();
    let log = short_log(d.path(), "3");
    for cmd in [
        "haptimap scenes | head -c 10 >/dev/null; exit ${PIPESTATUS[0]}".to_string(),
        format!("haptimap inspect {} | head -c 10 >/dev/null; exit ${{PIPESTATUS[0]}}", log.display()),
        "haptimap explore --scene triangle --max-time 2 --no-log --out o | head -c 1 >/dev/null; exit ${PIPESTATUS[0]}"
            .to_string(),
        "haptimap completions bash | head -c 1 >/dev/null; exit ${PIPESTATUS[0]}".to_string(),
    ] {
        let o = sh(d.path(), &cmd);
        no_panic(&o);
        // A broken pipe is 0; the explore run stops short of its goal: 4.
        let want = if cmd.contains("explore") { [0, 4] } else { [0, 0] };
        assert!(want.contains(&o.status.code().unwrap_or(-1)), "{cmd}: {}", said(&o));
    }
    let o = sh(d.path(), "haptimap scenes > /dev/full");
    no_panic(&o);
    assert_eq!(o.status.code(), Some(1), "{}", said(&o));
    assert!(stderr(&o).contains("cannot write to standard output"), "{}", said(&o));
}

// --- Memory and time ----------------------------------------------------------------------

#[cfg(target_os = "linux")]
#[test]
fn a_file_that_never_ends_is_read_up_to_a_limit() {
    let d = tempdir();
    let (o, kib) = run_measured(d.path(), &["explore", "--scene", "/dev/zero"]);
    assert_eq!(o.status.code(), Some(1), "{}", said(&o));
    assert!(stderr(&o).contains("16 MiB"), "{}", said(&o));
    assert!(kib < 64 * 1024, "{kib} KiB");
    let (o, _) = run_measured(d.path(), &["export", "/dev/zero", "-f", "svg", "-o", "x.svg"]);
    assert_eq!(o.status.code(), Some(1), "{}", said(&o));
}

/// A minimal MCAP file: magic and a header record, then `rest`.
fn mcap_with(rest: &[u8]) -> Vec<u8> {
    let mut b = b"\x89MCAP0\r\n".to_vec();
    let header = {
        let mut h = Vec::new();
        for s in ["", "test"] {
            h.extend_from_slice(&(s.len() as u32).to_le_bytes());
            h.extend_from_slice(s.as_bytes());
        }
        h
    };
    b.push(0x01);
    b.extend_from_slice(&(header.len() as u64).to_le_bytes());
    b.extend_from_slice(&header);
    b.extend_from_slice(rest);
    b
}

/// A chunk record around `data`, declaring `uncompressed` bytes of `compression`.
fn chunk(data: &[u8], uncompressed: u64, compression: &str) -> Vec<u8> {
    let mut body = Vec::new();
    body.extend_from_slice(&0u64.to_le_bytes()); // start time
    body.extend_from_slice(&0u64.to_le_bytes()); // end time
    body.extend_from_slice(&uncompressed.to_le_bytes());
    body.extend_from_slice(&0u32.to_le_bytes()); // no CRC
    body.extend_from_slice(&(compression.len() as u32).to_le_bytes());
    body.extend_from_slice(compression.as_bytes());
    body.extend_from_slice(&(data.len() as u64).to_le_bytes());
    body.extend_from_slice(data);
    let mut r = vec![0x06];
    r.extend_from_slice(&(body.len() as u64).to_le_bytes());
    r.extend(body);
    r
}

#[cfg(target_os = "linux")]
#[test]
fn a_sparse_gigabyte_and_a_zstd_bomb_stay_under_64_mib() {
    let d = tempdir();
    // A chunk record declaring 1 GiB, in a sparse file of 1 GiB.
    let mut head = mcap_with(&[0x06]);
    head.extend_from_slice(&((1u64 << 30) - 64).to_le_bytes());
    let sparse = d.path().join("sparse.mcap");
    let mut f = std::fs::File::create(&sparse).unwrap();
    f.write_all(&head).unwrap();
    f.set_len(1 << 30).unwrap();
    drop(f);
    // A chunk of 1 GiB of zeros compressed to a few kB, declaring 15 MiB: a bomb.
    let bomb = d.path().join("bomb.mcap");
    let mut z = zstd::stream::write::Encoder::new(Vec::new(), 1).unwrap();
    let zeros = vec![0u8; 1 << 20];
    for _ in 0..1024 {
        z.write_all(&zeros).unwrap();
    }
    let data = z.finish().unwrap();
    std::fs::write(&bomb, mcap_with(&chunk(&data, 15 << 20, "zstd"))).unwrap();
    // A chunk that honestly decompresses to 20 MiB: above the default limit, which a flag raises.
    let big = d.path().join("big.mcap");
    let data = zstd::bulk::compress(&vec![7u8; 20 << 20], 1).unwrap();
    std::fs::write(&big, mcap_with(&chunk(&data, 20 << 20, "zstd"))).unwrap();
    for f in ["sparse.mcap", "bomb.mcap", "big.mcap"] {
        for cmd in ["map", "inspect"] {
            let (o, kib) = run_measured(
                d.path(),
                &[cmd, f, "--out", "o"].map(|s| s)[..if cmd == "map" { 4 } else { 2 }],
            );
            no_panic(&o);
            assert!(kib < 64 * 1024, "{cmd} {f}: {kib} KiB");
            assert!(matches!(o.status.code(), Some(1) | Some(3)), "{cmd} {f}: {}", said(&o));
            let all = format!("{}{}", stderr(&o), String::from_utf8_lossy(&o.stdout));
            assert!(
                all.contains("--max-chunk-mib") || all.contains("cut") || all.contains("bytes"),
                "{cmd} {f}: {all}"
            );
        }
    }
    let (o, _) = run_measured(d.path(), &["inspect", "big.mcap"]);
    assert!(String::from_utf8_lossy(&o.stdout).contains("--max-chunk-mib"), "{}", said(&o));
    let (o, _) = run_measured(d.path(), &["inspect", "big.mcap", "--max-chunk-mib", "32"]);
    assert!(!String::from_utf8_lossy(&o.stdout).contains("--max-chunk-mib"), "raised: {}", said(&o));
}

/// Copies the haptimap log `src` to `dst` with its `haptimap.run` metadata changed by `f`.
fn rewrite_metadata(src: &Path, dst: &Path, f: impl Fn(&mut std::collections::BTreeMap<String, String>)) {
    let bytes = std::fs::read(src).unwrap();
    let inv = haptimap::log::inspect::inventory(src, &Default::default()).unwrap();
    let mut out = std::io::Cursor::new(Vec::new());
    {
        let mut w = mcap::Writer::new(&mut out).unwrap();
        for (name, values) in &inv.metadata {
            let mut values = values.clone();
            if name == "haptimap.run" {
                f(&mut values);
            }
            w.write_metadata(&mcap::records::Metadata { name: name.clone(), metadata: values }).unwrap();
        }
        let mut ids = std::collections::BTreeMap::new();
        for m in mcap::MessageStream::new(&bytes).unwrap() {
            crate::logs::copy_message(&mut w, &mut ids, &m.unwrap());
        }
        w.finish().unwrap();
    }
    std::fs::write(dst, out.into_inner()).unwrap();
}

#[cfg(target_os = "linux")]
#[test]
fn settings_in_a_log_are_checked_like_flags() {
    let d = tempdir();
    let log = short_log(d.path(), "3");
    for (key, value, want) in [
        ("map_params", r#"{"smoothing_taps": 1000000000000}"#, "map.smoothing_taps"),
        ("map_params", r#"{"smoothing_taps": 100000000}"#, "map.smoothing_taps"),
        ("map_params", r#"{"contact_on": -3}"#, "map.contact_on"),
        ("start_time_ns", "soon", "start_time_ns"),
    ] {
        let bad = d.path().join("bad-meta.mcap");
        rewrite_metadata(&log, &bad, |m| {
            m.insert(key.to_string(), value.to_string());
        });
        let (o, kib) = run_measured(d.path(), &["map", "bad-meta.mcap", "--out", "o"]);
        no_panic(&o);
        assert_eq!(o.status.code(), Some(3), "{key} = {value}: {}", said(&o));
        assert!(stderr(&o).contains(want) && stderr(&o).contains("refused"), "{key}: {}", said(&o));
        assert!(kib < 64 * 1024, "{key} = {value}: {kib} KiB: {}", said(&o));
    }
    // A roller of 1e300 m in the run configuration: refused, the default tool used.
    let bad = d.path().join("bad-tool.mcap");
    rewrite_metadata(&log, &bad, |m| {
        let mut c: serde_json::Value = serde_json::from_str(&m["config"]).unwrap();
        c["tool"]["radius"] = 1e300.into();
        m.insert("config".into(), c.to_string());
    });
    let o = run_in(d.path(), &["map", "bad-tool.mcap", "--out", "o"]);
    assert_eq!(o.status.code(), Some(3), "{}", said(&o));
    assert!(stderr(&o).contains("tool.radius"), "{}", said(&o));
}

/// Values that overflow in a bag are refused at the input: the map holds numbers only.
#[test]
fn a_wrench_of_1e300_or_a_pose_of_1e303_never_reaches_the_map() {
    let d = tempdir();
    let file = std::io::BufWriter::new(std::fs::File::create(d.path().join("huge.mcap")).unwrap());
    let mut b =
        haptimap::log::ros2::bag::BagWriter::new(file, "/ft_sensor/wrench", "/tool/pose", true).unwrap();
    for k in 0..3000i64 {
        let t = 1_700_000_000_000_000_000 + k * 4_000_000;
        let x = k as f64 * 8e-5;
        let pos = if k % 300 == 7 { [1e303, 0.0, 0.12] } else { [x, 0.0, 0.12] };
        b.pose(t, "world", pos, [0.0, 0.0, 0.0, 1.0]).unwrap();
        let f = if k % 300 == 100 { [1e300, 0.0, 1e300] } else { [0.0, 0.0, 10.0] };
        b.wrench(t, "ft_sensor", f, [0.0, 0.0, 0.0]).unwrap();
    }
    b.finish().unwrap();
    let o = run_in(d.path(), &["map", "huge.mcap", "--out", "o"]);
    no_panic(&o);
    assert_eq!(o.status.code(), Some(3), "{}", said(&o));
    assert!(stderr(&o).contains("out of any range"), "{}", said(&o));
    let text = std::fs::read_to_string(d.path().join("o/huge.json")).unwrap();
    let geometry = &text[..text.find("\"source\"").unwrap()];
    assert!(!geometry.contains("null") && !geometry.contains("NaN"), "non-finite numbers in the map");
    let m = haptimap::map::ContourMap::load(&d.path().join("o/huge.json")).unwrap();
    assert!(m.polyline.len() >= 2);
    for f in ["svg", "dxf"] {
        let o = run_in(d.path(), &["export", "o/huge.json", "-f", f]);
        assert!(o.status.success(), "{}", said(&o));
    }
}

// --- Nonsense ------------------------------------------------------------------------------

#[test]
fn flags_out_of_their_range_are_usage_errors() {
    let d = tempdir();
    for args in [
        &["explore", "--speed", "1e9"][..],
        &["explore", "--speed", "-1"],
        &["explore", "--force", "1e6"],
        &["explore", "--force", "1e-300"],
        &["explore", "--max-time", "inf"],
        &["map", "x.mcap", "--force", "NaN"],
        &["map", "x.mcap", "--force", "-10"],
        &["map", "x.mcap", "--lowpass", "1e-300"],
        &["map", "x.mcap", "--roller-radius", "1e300"],
        &["map", "x.mcap", "--roller-offset", "0,0,0"],
        &["map", "x.mcap", "--tare", "1e300"],
        &["map", "x.mcap", "--max-chunk-mib", "0"],
        &["reproduce", "--jobs", "1000"],
    ] {
        let o = run_in(d.path(), args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", said(&o));
        assert!(
            stderr(&o).contains("out of range") || stderr(&o).contains("mm from the sensor"),
            "{args:?}: {}",
            said(&o)
        );
    }
    assert!(!d.path().join("logs").exists() && !d.path().join("maps").exists());
}

#[test]
fn a_tare_longer_than_the_log_is_an_error() {
    let d = tempdir();
    short_log(d.path(), "2");
    let o = run_in(d.path(), &["map", "src/stool-m1.mcap", "--tare", "30", "--out", "o"]);
    assert_eq!(o.status.code(), Some(1), "{}", said(&o));
    assert!(stderr(&o).contains("--tare 30 s") && stderr(&o).contains("shorter"), "{}", said(&o));
}

#[test]
fn hostile_scene_files_get_errors_naming_the_field() {
    let d = tempdir();
    let base = r#"{"objects": [{"polygon": [[0.1,0],[0.2,0],[0.2,0.1],[0.1,0.1]]}]"#;
    for (text, want) in [
        (format!(r#"{base}, "start_x": 0, "start_x": 0.05}}"#), "start_x: `start_x` is given twice"),
        (
            format!(r#"{base}, "goal_x": 5, "table": {{"x_min": -0.3, "x_max": 1}}}}"#),
            "beyond the end of the table",
        ),
        (r#"{"objects": [{"polygon": [[0.1,0],[1e308,0],[0.2,0.1]]}]}"#.to_string(), "farther than 100 m"),
    ] {
        std::fs::write(d.path().join("s.json"), &text).unwrap();
        let o = run_in(d.path(), &["explore", "--scene", "s.json"]);
        assert_eq!(o.status.code(), Some(1), "{text}: {}", said(&o));
        assert!(stderr(&o).contains(want), "{text}: {}", said(&o));
    }
    // A byte-order mark is not an error.
    std::fs::write(d.path().join("bom.json"), format!("\u{feff}{base}}}")).unwrap();
    let o = run_in(d.path(), &["explore", "--scene", "bom.json", "--max-time", "1", "--no-log", "-q"]);
    assert_eq!(o.status.code(), Some(4), "{}", said(&o));
}

#[test]
fn hostile_maps_are_refused_naming_the_field() {
    let d = tempdir();
    let good = haptimap::map::ContourMap::load(&{
        let o = run_in(d.path(), &["explore", "--scene", "triangle", "--no-log", "-q"]);
        assert!(o.status.success(), "{}", said(&o));
        d.path().join("maps/triangle-m1.json")
    })
    .unwrap();
    let mutate = |f: &dyn Fn(&mut serde_json::Value)| {
        let mut v = serde_json::to_value(&good).unwrap();
        f(&mut v);
        serde_json::to_string(&v).unwrap()
    };
    for (text, want) in [
        (mutate(&|v| v["discontinuities"][0]["vertex"] = 1_000_000_000.into()), "discontinuities[0].vertex"),
        (mutate(&|v| v["faces"][0]["to"] = 9999.into()), "faces[0].to"),
        (mutate(&|v| v["discontinuities"][0]["confidence"] = 7.into()), "discontinuities[0].confidence"),
        (mutate(&|v| v["tool"]["roller_radius"] = (-0.02).into()), "tool.roller_radius"),
        (mutate(&|v| v["units"] = "ft".into()), "units"),
        (mutate(&|v| v["polyline"][1][0] = 1e305.into()), "polyline[1][0]"),
        (mutate(&|v| v["polyline"][1][0] = serde_json::Value::Null), "not a valid map"),
        // Found by the fuzzer: a `source` nested 120 deep took 1.4 GB to write back indented.
        (
            mutate(&|v| {
                let mut deep = serde_json::json!(1);
                for _ in 0..120 {
                    deep = serde_json::json!([deep]);
                }
                v["source"]["extra"] = deep;
            }),
            "nested more than 16 levels deep",
        ),
    ] {
        std::fs::write(d.path().join("m.json"), &text).unwrap();
        for f in ["svg", "dxf", "geojson"] {
            let o = run_in(d.path(), &["export", "m.json", "-f", f, "-o", "out.x"]);
            assert_eq!(o.status.code(), Some(1), "{want}: {}", said(&o));
            assert!(stderr(&o).contains(want), "{want}: {}", said(&o));
            assert!(!d.path().join("out.x").exists());
        }
    }
}

// --- Outputs -------------------------------------------------------------------------------

#[test]
fn colliding_outputs_are_refused_before_anything_is_written() {
    let d = tempdir();
    for args in [
        &["explore", "--log", "maps/stool-m1.json", "-q"][..],
        &["explore", "--log", "m.json", "--metrics-json", "m.json", "-q"],
        &["explore", "--out", "o", "--log", "o/stool-m1.csv", "-q"],
    ] {
        let o = run_in(d.path(), args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", said(&o));
        assert!(std::fs::read_dir(d.path()).unwrap().next().is_none(), "{args:?} wrote files");
    }
    // map --out onto its own input: the log named like an output.
    let log = short_log(d.path(), "2");
    std::fs::copy(&log, d.path().join("src/x.json")).unwrap();
    let o = run_in(d.path(), &["map", "src/x.json", "--out", "src"]);
    assert_eq!(o.status.code(), Some(2), "{}", said(&o));
    assert_eq!(std::fs::read(d.path().join("src/x.json")).unwrap(), std::fs::read(&log).unwrap());
}

#[cfg(unix)]
#[test]
fn devices_stay_devices() {
    let d = tempdir();
    let o = run_in(
        d.path(),
        &[
            "explore",
            "--scene",
            "triangle",
            "--max-time",
            "1",
            "--no-log",
            "-q",
            "--metrics-json",
            "/dev/null",
        ],
    );
    assert_eq!(o.status.code(), Some(4), "{}", said(&o));
    use std::os::unix::fs::FileTypeExt;
    assert!(std::fs::metadata("/dev/null").unwrap().file_type().is_char_device());
    let m = d.path().join("maps/triangle-m1.json");
    let o = run_in(d.path(), &["export", m.to_str().unwrap(), "-f", "svg", "-o", "/dev/stdout"]);
    assert!(o.status.success() && o.stdout.starts_with(b"<?xml"), "{}", said(&o));
}

/// A run that fails on a full disk (a file-size limit) leaves the previous run's outputs as they
/// were, and no temporary files.
#[cfg(unix)]
#[test]
fn a_failed_run_replaces_nothing() {
    let d = tempdir();
    let o = run_in(d.path(), &["explore", "--scene", "stool", "-q"]);
    assert!(o.status.success(), "{}", said(&o));
    let snapshot = |dir: &str| -> Vec<(String, Vec<u8>)> {
        let mut v: Vec<_> = std::fs::read_dir(d.path().join(dir))
            .unwrap()
            .map(|e| {
                let e = e.unwrap();
                (e.file_name().to_string_lossy().into_owned(), std::fs::read(e.path()).unwrap())
            })
            .collect();
        v.sort();
        v
    };
    let (logs, maps) = (snapshot("logs"), snapshot("maps"));
    let o = sh(d.path(), "ulimit -f 400; haptimap explore --scene stool --noise realistic -q");
    no_panic(&o);
    assert_eq!(o.status.code(), Some(1), "{}", said(&o));
    assert!(stderr(&o).contains("File too large") || stderr(&o).contains("too large"), "{}", said(&o));
    assert_eq!(snapshot("logs"), logs, "logs replaced or temporaries left");
    assert_eq!(snapshot("maps"), maps, "maps replaced or temporaries left");
}

/// SIGTERM: the first stops the run and closes its log properly (exit 4); a second one exits
/// at once and takes the temporary files with it.
#[cfg(unix)]
#[test]
fn signals_close_the_log_or_remove_the_temporaries() {
    let d = tempdir();
    // A goal 90 m away: an hour of simulated rolling, seconds of wall time.
    std::fs::write(
        d.path().join("far.json"),
        r#"{"objects": [{"polygon": [[0.1,0],[0.2,0],[0.2,0.05],[0.1,0.05]]}], "goal_x": 90, "table": {"x_min": -0.3, "x_max": 99}}"#,
    )
    .unwrap();
    // The second SIGTERM races the end of the run: on a loaded machine the run may have closed
    // and exited (4) before it comes. Either way nothing temporary is left; the 130 path must
    // be seen within a few tries.
    let mut seen_130 = false;
    for (trial, signals) in [1, 2, 2, 2, 2, 2].into_iter().enumerate() {
        if signals == 2 && seen_130 {
            break;
        }
        let out = format!("o{trial}");
        let mut child = haptimap()
            .current_dir(d.path())
            .args(["explore", "--scene", "far.json", "--max-time", "3600", "-q", "--out", &out])
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        std::thread::sleep(std::time::Duration::from_millis(300));
        for _ in 0..signals {
            // SAFETY: kill with a valid pid and signal number.
            unsafe { libc::kill(child.id() as libc::pid_t, libc::SIGTERM) };
            std::thread::sleep(std::time::Duration::from_millis(2));
        }
        let code = child.wait().unwrap().code();
        if signals == 1 {
            assert_eq!(code, Some(4), "one SIGTERM");
        } else {
            assert!(matches!(code, Some(4) | Some(130)), "two SIGTERMs: {code:?}");
            seen_130 |= code == Some(130);
        }
        let files: Vec<String> = std::fs::read_dir(d.path().join(&out))
            .map(|r| r.map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect())
            .unwrap_or_default();
        assert!(files.iter().all(|f| !f.ends_with(".tmp")), "{signals} SIGTERM left {files:?}");
        if code == Some(4) {
            let log = d.path().join(&out).join("far-m1.mcap");
            let o = run_in(d.path(), &["inspect", log.to_str().unwrap()]);
            assert!(o.status.success(), "the interrupted run's log is whole: {}", said(&o));
        }
    }
    assert!(seen_130, "a second SIGTERM never ended a run at once (exit 130) in five tries");
}

// --- Errors that name their cause -----------------------------------------------------------

#[test]
fn cut_and_odd_logs_say_what_they_are() {
    let d = tempdir();
    let log = short_log(d.path(), "2");
    let bytes = std::fs::read(&log).unwrap();
    for (n, want) in [(5usize, "cut at byte 5"), (8, "cut at byte 8"), (30, "cut"), (200, "cut")] {
        let f = d.path().join(format!("cut{n}.mcap"));
        std::fs::write(&f, &bytes[..n]).unwrap();
        let o = run_in(d.path(), &["map", f.to_str().unwrap(), "--out", "o"]);
        no_panic(&o);
        assert_eq!(o.status.code(), Some(1), "{n}: {}", said(&o));
        assert!(stderr(&o).contains(want), "{n}: {}", said(&o));
    }
    std::fs::create_dir(d.path().join("dir.mcap")).unwrap();
    let o = run_in(d.path(), &["map", "dir.mcap"]);
    assert_eq!(o.status.code(), Some(1), "{}", said(&o));
    assert!(stderr(&o).contains("is a directory"), "{}", said(&o));
    // Through a pipe: read as a stream.
    let o = sh(d.path(), &format!("cat {} | haptimap map /dev/stdin --out piped -q", log.display()));
    assert_eq!(o.status.code(), Some(0), "{}", said(&o));
    assert!(d.path().join("piped/stdin.json").exists());
}
