//! Offline mapping of large ROS 2 bags against the raw `mcap` crate iteration of the same files,
//! with the sensor pose from a PoseStamped topic and from a TF tree, and the peak memory of
//! `haptimap map` on bags of two lengths.
//!
//! Run with `cargo bench --bench log`. The bags (zstd chunks, little-endian CDR) are made once
//! into `target/bench-data/`: a simulated stool run with realistic sensor noise, repeated one
//! stool after another along x, its wrench (frame `ft_sensor`, the full force and torque about
//! the sensor origin as the simulator gives them: τ = a × F with the roller axis at
//! a = (0, 0, −0.10) m, plus the roller's friction and the noise) on `/ft_sensor/wrench` and
//! - `ros2_N.mcap`: the sensor pose on `/tool/pose` (PoseStamped, frame `world`) at every wrench
//!   stamp: N wrench + N pose messages;
//! - `ros2_tf_N.mcap`: the same pose from a TF tree as an arm publishes it: `/tf_static` with
//!   `world → base_link` (a yawed mount) and `tool0 → ft_sensor` (a turned sensor mount), `/tf`
//!   with `base_link → tool0` at every wrench stamp: N wrench + N TF messages (+ 1).
//!
//! Criterion reports the rates in messages per second (group `log/read/ros2_bag_1m`, N = 1 M):
//! `raw_mcap` / `raw_mcap_tf` is `mcap::io::MessageReader` over each file, counting messages;
//! `map` / `map_tf` is what `haptimap map BAG` does with no flags — `source::map_log` with the
//! default [`LogOptions`] (the pose source chosen from the bag, self-calibration on: auto tare,
//! wrench sign, lever arm from the torques), reading and decoding on one thread, the mapper on
//! another — and the map built.
//!
//! Issue 10's targets: on the 1 M bag, `map` at least 0.6 of `raw_mcap`'s rate, `map_tf` within
//! 10% of `map`, and the whole command's peak resident memory below 30 MB. Measured on the
//! README's 2-core machine: `map` 4.21 M messages/s (0.94 of `raw_mcap`'s 4.47 M/s), `map_tf`
//! 4.49 M/s (`raw_mcap_tf` 3.69 M/s), peak 23.1 and 23.2 MiB (README, "Performance").
//!
//! Then the peak resident memory of the whole `haptimap map` command (the release binary, its
//! outputs written to a temporary folder) on each bag is measured and printed. Reading, pairing
//! and calibrating hold a bounded amount whatever the length (a chunk, the pairs held while the
//! calibration estimates, at most 4.5 MB, the batches in flight to the mapper); what grows is the
//! map, as these bags map a surface as long as they are (121 stools in a row, 485 faces and 484
//! corners, for N = 1 M), and the mapper keeps a few kilobytes per face and corner.
//!
//! How the memory is measured: on Linux the `ru_maxrss`
//! of a process starts from the memory of the one it was spawned from (at `exec` the kernel keeps
//! the high-water mark of the address space it leaves, which for a forked or vforked child is
//! its parent's), and this bench process holds a lot after criterion's runs. So the command is
//! not spawned from here: this bench re-runs its own executable as a small helper (a fresh
//! process of a few MiB, see [`MEASURE_ENV`]), which spawns `haptimap map`, reaps it with
//! `wait4` and prints that child's `ru_maxrss`: its own peak, raised at most to the helper's few
//! MiB, below what `haptimap` holds anyway.

use criterion::{BatchSize, Criterion, Throughput};
use haptimap::config::RunConfig;
use haptimap::control::Method;
use haptimap::explore::{Quiet, SampleTape, Sink};
use haptimap::ingest::{self, LogOptions, LogSummary};
use haptimap::log::ros2::bag::{encode_pose, encode_wrench, BagWriter};
use haptimap::log::ros2::{MsgKind, TransformStamped};
use haptimap::map::{MapBuilder, Mapper, Source};
use haptimap::math::{Isometry3, UnitQuaternion, Vector3};
use haptimap::plot::trace::ForceTracer;
use haptimap::robot::Sample;
use haptimap::scene::builtin;
use haptimap::sim::NoisePreset;
use std::hint::black_box;
use std::path::{Path, PathBuf};
use std::time::Duration;

/// The environment variable that makes this executable the measuring helper: its arguments are
/// a command, which it runs and reaps, printing the child's peak resident memory \[KiB\].
const MEASURE_ENV: &str = "HAPTIMAP_BENCH_MEASURE_RSS";
/// The wrench topic of both bags.
const WRENCH_TOPIC: &str = "/ft_sensor/wrench";
/// The first stamp \[ns\].
const T0: i64 = 1_700_000_000_000_000_000;

/// Where the bags go.
fn data_dir() -> PathBuf {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("target/bench-data");
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The simulated stool run, and the time one repetition of it takes \[ns\].
fn stool_run() -> (Vec<Sample>, u64) {
    let cfg = RunConfig::new(builtin::stool(), Method::M1).with_noise(NoisePreset::Realistic);
    let mut tape = SampleTape::default();
    haptimap::session::simulate(&cfg, &mut [&mut tape as &mut dyn Sink], &mut Quiet).unwrap();
    let run = tape.0;
    let period = run.last().unwrap().t_ns + 4_000_000;
    (run, period)
}

/// The `k`-th message pair of the repeated run: its stamp, the sensor's position in the world
/// (its orientation is the world's) and the wrench, full force and torque.
fn step(run: &[Sample], period: u64, k: usize) -> (i64, [f64; 3], [f64; 3], [f64; 3]) {
    let rep = k / run.len();
    let s = &run[k % run.len()];
    let t = T0 + (rep as u64 * period + s.t_ns) as i64;
    let p = s.pose.translation;
    let position = [p.x + rep as f64 * 0.6, p.y, p.z];
    (t, position, s.wrench.force.into(), s.wrench.torque.into())
}

/// Makes (or reuses) the bag `name`, writing it with `write` into a temporary file first.
fn make(name: &str, write: impl FnOnce(&mut BagWriter<std::io::BufWriter<std::fs::File>>)) -> PathBuf {
    let path = data_dir().join(name);
    if path.exists() {
        return path;
    }
    let tmp = path.with_extension("tmp");
    let file = std::io::BufWriter::new(std::fs::File::create(&tmp).unwrap());
    let mut b = BagWriter::create(file, true).unwrap();
    write(&mut b);
    b.finish().unwrap();
    std::fs::rename(&tmp, &path).unwrap();
    path
}

/// A bag of `n` wrench and `n` PoseStamped messages.
fn pose_bag(n: usize) -> PathBuf {
    make(&format!("ros2_{n}.mcap"), |b| {
        let (run, period) = stool_run();
        let wrench = b.channel(WRENCH_TOPIC, MsgKind::Wrench).unwrap();
        let pose = b.channel("/tool/pose", MsgKind::Pose).unwrap();
        for k in 0..n {
            let (t, p, f, tq) = step(&run, period, k);
            b.write(pose, t, &encode_pose(t, "world", p, [0.0, 0.0, 0.0, 1.0])).unwrap();
            b.write(wrench, t, &encode_wrench(t, "ft_sensor", f, tq)).unwrap();
        }
    })
}

fn xyzw(q: &UnitQuaternion) -> [f64; 4] {
    let c = q.quaternion().coords;
    [c.x, c.y, c.z, c.w]
}

fn transform(t: i64, parent: &str, child: &str, iso: &Isometry3) -> TransformStamped {
    TransformStamped {
        stamp_ns: t,
        parent: parent.into(),
        child: child.into(),
        translation: iso.translation.vector.into(),
        rotation: xyzw(&iso.rotation),
    }
}

/// The same run with the pose from a TF tree: `n` wrench and `n` `/tf` messages, and the static
/// mounts on `/tf_static`. The chain `world → base_link → tool0 → ft_sensor` gives the sensor
/// the pose bag's pose.
fn tf_bag(n: usize) -> PathBuf {
    make(&format!("ros2_tf_{n}.mcap"), |b| {
        let (run, period) = stool_run();
        let wrench = b.channel(WRENCH_TOPIC, MsgKind::Wrench).unwrap();
        let tf_static = b.channel("/tf_static", MsgKind::Tf).unwrap();
        let tf = b.channel("/tf", MsgKind::Tf).unwrap();
        // The arm's base, yawed 30° and off the world's origin; the sensor on the flange, 45 mm
        // out and turned 90° about it.
        let base = Isometry3::from_parts(
            Vector3::new(0.35, -0.2, 0.05).into(),
            UnitQuaternion::from_axis_angle(&Vector3::z_axis(), 30f64.to_radians()),
        );
        let mount = Isometry3::from_parts(
            Vector3::new(0.0, 0.0, 0.045).into(),
            UnitQuaternion::from_axis_angle(&Vector3::z_axis(), 90f64.to_radians()),
        );
        let statics =
            [transform(T0, "world", "base_link", &base), transform(T0, "tool0", "ft_sensor", &mount)];
        b.tf(tf_static, T0, &statics).unwrap();
        let (base_inv, mount_inv) = (base.inverse(), mount.inverse());
        for k in 0..n {
            let (t, p, f, tq) = step(&run, period, k);
            let sensor = Isometry3::translation(p[0], p[1], p[2]);
            let flange = base_inv * sensor * mount_inv;
            b.tf(tf, t, &[transform(t, "base_link", "tool0", &flange)]).unwrap();
            b.write(wrench, t, &encode_wrench(t, "ft_sensor", f, tq)).unwrap();
        }
    })
}

fn raw_count(path: &Path) -> (u64, u64) {
    let f = std::io::BufReader::with_capacity(1 << 16, std::fs::File::open(path).unwrap());
    let (mut n, mut bytes) = (0u64, 0u64);
    for m in mcap::io::MessageReader::new(f) {
        let m = m.unwrap();
        n += 1;
        bytes += m.data.len() as u64;
    }
    (n, bytes)
}

/// `haptimap map BAG` with no flags, without writing the outputs: the summary and the map.
fn map_bag(path: &Path) -> (LogSummary, haptimap::map::ContourMap) {
    let mapper = |info: &LogSummary| {
        (MapBuilder::new(&info.tool, info.plane, ingest::own_map_params(info)), ForceTracer::new(info.plane))
    };
    let (summary, mapper) = ingest::map_log(path, &LogOptions::default(), mapper).unwrap();
    let (map, _trace) = mapper.unwrap().finish(Source::new("log"));
    (summary, map)
}

/// Maps the bag once and says how: the pose source and what the self-calibration found, which
/// must be the simulated tool's.
fn check(path: &Path, wrenches: usize, tf: bool) {
    let (s, map) = map_bag(path);
    let c = &s.calibration;
    println!(
        "{}: {} samples, pose on {}{}; sign {}, bias {:?}, roller axis used {:?} ({}; torques say {:?}, residual {:?} N·m over {} contact samples); notes {:?}; {} faces, {} corners",
        path.display(),
        s.samples,
        s.pose_topic.as_deref().unwrap_or("?"),
        s.tf_chain.as_deref().map(|c| format!(": {c}")).unwrap_or_default(),
        c.sign_used,
        c.bias,
        c.offset_used,
        c.offset_from,
        c.lever_arm,
        c.residual_nm,
        c.contact_samples,
        c.notes,
        map.faces.len(),
        map.discontinuities.len(),
    );
    assert_eq!(s.samples, wrenches as u64, "every wrench is mapped");
    assert_eq!(s.refused(), 0);
    assert_eq!(s.tf_chain.is_some(), tf);
    assert_eq!(c.sign_used, "env-on-tool");
    let a = Vector3::from(c.offset_used);
    assert!((a - Vector3::new(0.0, 0.0, -0.10)).norm() < 2e-3, "the lever arm estimate is the tool's: {a}");
}

/// The helper's side: runs `args` (a command), reaps it and prints its `ru_maxrss` and status.
#[cfg(unix)]
fn measure_helper(args: Vec<std::ffi::OsString>) -> ! {
    // Reaped by wait4 below, which also gives its resource usage.
    #[allow(clippy::zombie_processes)]
    let child =
        std::process::Command::new(&args[0]).args(&args[1..]).env_remove(MEASURE_ENV).spawn().unwrap();
    let mut status = 0;
    let mut usage: libc::rusage = unsafe { std::mem::zeroed() };
    // SAFETY: wait4 writes the status and the child's resource usage into our locals.
    let r = unsafe { libc::wait4(child.id() as libc::pid_t, &mut status, 0, &mut usage) };
    assert_eq!(r, child.id() as libc::pid_t, "wait4 failed");
    println!("{} {}", usage.ru_maxrss, status);
    std::process::exit(0)
}

/// Peak resident memory [KiB] of `haptimap map` on `bag`, measured through the helper (see the
/// module's description).
#[cfg(unix)]
fn peak_rss_kib(bag: &Path) -> i64 {
    let out = std::env::temp_dir().join(format!("haptimap-bench-{}", std::process::id()));
    std::fs::create_dir_all(&out).unwrap();
    let o = std::process::Command::new(std::env::current_exe().unwrap())
        .env(MEASURE_ENV, "1")
        .arg(env!("CARGO_BIN_EXE_haptimap"))
        .args(["map", bag.to_str().unwrap(), "--out", out.to_str().unwrap(), "-q"])
        .output()
        .unwrap();
    let _ = std::fs::remove_dir_all(&out);
    let text = String::from_utf8_lossy(&o.stdout);
    let mut it = text.split_whitespace().map(|x| x.parse::<i64>().unwrap());
    let (maxrss, status) = (it.next().unwrap(), it.next().unwrap());
    assert_eq!(status, 0, "haptimap map {} failed", bag.display());
    // KiB on Linux, bytes on macOS.
    if cfg!(target_os = "macos") {
        maxrss / 1024
    } else {
        maxrss
    }
}

fn main() {
    #[cfg(unix)]
    if std::env::var_os(MEASURE_ENV).is_some() {
        measure_helper(std::env::args_os().skip(1).collect());
    }
    let big = pose_bag(1_000_000);
    let small = pose_bag(250_000);
    let big_tf = tf_bag(1_000_000);
    let small_tf = tf_bag(250_000);
    check(&big, 1_000_000, false);
    check(&big_tf, 1_000_000, true);
    let (messages, bytes) = raw_count(&big);
    let (messages_tf, bytes_tf) = raw_count(&big_tf);
    let mut c =
        Criterion::default().configure_from_args().sample_size(10).measurement_time(Duration::from_secs(25));
    {
        let mut g = c.benchmark_group("log/read/ros2_bag_1m");
        g.throughput(Throughput::Elements(messages));
        g.bench_function("raw_mcap", |b| b.iter(|| black_box(raw_count(&big))));
        g.bench_function("map", |b| {
            b.iter_batched(
                || (),
                |_| black_box(map_bag(&big).1.discontinuities.len()),
                BatchSize::PerIteration,
            )
        });
        g.throughput(Throughput::Elements(messages_tf));
        g.bench_function("raw_mcap_tf", |b| b.iter(|| black_box(raw_count(&big_tf))));
        g.bench_function("map_tf", |b| {
            b.iter_batched(
                || (),
                |_| black_box(map_bag(&big_tf).1.discontinuities.len()),
                BatchSize::PerIteration,
            )
        });
        g.finish();
    }
    c.final_summary();
    for (path, n, b) in [(&big, messages, bytes), (&big_tf, messages_tf, bytes_tf)] {
        println!(
            "bag: {} ({} messages, {} payload bytes, {} bytes on disk)",
            path.display(),
            n,
            b,
            std::fs::metadata(path).unwrap().len()
        );
    }
    #[cfg(unix)]
    for (what, small, big) in [("PoseStamped", &small, &big), ("TF", &small_tf, &big_tf)] {
        let a = peak_rss_kib(small);
        let b = peak_rss_kib(big);
        println!(
            "peak resident memory of `haptimap map` ({what}): {:.1} MiB on 250 k wrench messages, {:.1} MiB on 1 M",
            a as f64 / 1024.0,
            b as f64 / 1024.0
        );
    }
}
