//! Offline mapping of a large ROS 2 bag against the raw `mcap` crate iteration of the same file,
//! and the peak memory of `haptimap map` on bags of two lengths.
//!
//! Run with `cargo bench --bench log`. The bags (zstd chunks, little-endian CDR; 250 k and 1 M
//! wrench messages, as many poses) are made once into `target/bench-data/`: a simulated stool run
//! with realistic sensor noise, repeated one stool after another along x.
//!
//! Criterion reports both rates in messages per second (group `log/read/ros2_bag_1m`):
//! `raw_mcap` is `mcap::io::MessageReader` over the file, counting messages; `map` is
//! `haptimap::log::source::map_log` (reading and decoding on one thread, the mapper on another)
//! and the map built. Then the peak
//! resident memory of `haptimap map` on each bag is measured in a child process (getrusage) and
//! printed: it must not grow with the bag's length.

use criterion::{BatchSize, Criterion, Throughput};
use haptimap::config::RunConfig;
use haptimap::control::Method;
use haptimap::explore::{self, Quiet, SampleTape, Sink};
use haptimap::log::ros2::bag::BagWriter;
use haptimap::log::source::{self, LogOptions};
use haptimap::map::{MapBuilder, Mapper, Source};
use haptimap::plot::trace::ForceTracer;
use haptimap::scene::builtin;
use haptimap::sim::NoisePreset;
use std::hint::black_box;
use std::path::{Path, PathBuf};
use std::time::Duration;

/// Makes (or reuses) a bag of `n` wrench and `n` pose messages.
fn bag(n: usize) -> PathBuf {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("target/bench-data");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(format!("ros2_{n}.mcap"));
    if path.exists() {
        return path;
    }
    let cfg = RunConfig::new(builtin::stool(), Method::M1).with_noise(NoisePreset::Realistic);
    let mut tape = SampleTape::default();
    explore::simulate(&cfg, &mut [&mut tape as &mut dyn Sink], &mut Quiet).unwrap();
    let run = tape.0;
    let period = run.last().unwrap().t_ns + 4_000_000;
    let tmp = path.with_extension("tmp");
    let file = std::io::BufWriter::new(std::fs::File::create(&tmp).unwrap());
    let mut b = BagWriter::new(file, "/ft_sensor/wrench", "/tool/pose", true).unwrap();
    let t0 = 1_700_000_000_000_000_000i64;
    for k in 0..n {
        let rep = k / run.len();
        let s = &run[k % run.len()];
        let t = t0 + (rep as u64 * period + s.t_ns) as i64;
        let p = s.pose.translation;
        let x = p.x + rep as f64 * 0.6;
        b.pose(t, "world", [x, 0.0, p.z], [0.0, 0.0, 0.0, 1.0]).unwrap();
        let w = s.wrench;
        b.wrench(t, "ft_sensor", [w.force.x, 0.0, w.force.z], [0.0, w.torque.y, 0.0]).unwrap();
    }
    b.finish().unwrap();
    std::fs::rename(&tmp, &path).unwrap();
    path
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

fn map_bag(path: &Path) -> usize {
    let mapper = |info: &source::LogSummary| {
        (MapBuilder::new(&info.tool, info.plane, source::own_map_params(info)), ForceTracer::new(info.plane))
    };
    let (_, mapper) = source::map_log(path, &LogOptions::default(), mapper).unwrap();
    let (map, _trace) = mapper.unwrap().finish(Source::new("log"));
    map.discontinuities.len()
}

/// Peak resident memory [KiB] of `haptimap map` on `bag`, measured in a child process.
#[cfg(unix)]
fn peak_rss_kib(bag: &Path) -> i64 {
    let out = tempfile_dir();
    // Reaped by wait4 below, which also gives its resource usage.
    #[allow(clippy::zombie_processes)]
    let child = std::process::Command::new(env!("CARGO_BIN_EXE_haptimap"))
        .args(["map", bag.to_str().unwrap(), "--out", out.to_str().unwrap(), "-q"])
        .spawn()
        .unwrap();
    let mut status = 0;
    let mut usage: libc::rusage = unsafe { std::mem::zeroed() };
    // SAFETY: wait4 writes the status and the child's resource usage into our locals.
    let r = unsafe { libc::wait4(child.id() as libc::pid_t, &mut status, 0, &mut usage) };
    assert_eq!(r, child.id() as libc::pid_t, "wait4 failed");
    let _ = std::fs::remove_dir_all(&out);
    usage.ru_maxrss // KiB on Linux
}

fn tempfile_dir() -> PathBuf {
    let d = std::env::temp_dir().join(format!("haptimap-bench-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn main() {
    let big = bag(1_000_000);
    let small = bag(250_000);
    let (messages, bytes) = raw_count(&big);
    let mut c =
        Criterion::default().configure_from_args().sample_size(10).measurement_time(Duration::from_secs(25));
    {
        let mut g = c.benchmark_group("log/read/ros2_bag_1m");
        g.throughput(Throughput::Elements(messages));
        g.bench_function("raw_mcap", |b| b.iter(|| black_box(raw_count(&big))));
        g.bench_function("map", |b| {
            b.iter_batched(|| (), |_| black_box(map_bag(&big)), BatchSize::PerIteration)
        });
        g.finish();
    }
    c.final_summary();
    println!(
        "bag: {} ({} messages, {} payload bytes, {} bytes on disk)",
        big.display(),
        messages,
        bytes,
        std::fs::metadata(&big).unwrap().len()
    );
    #[cfg(unix)]
    {
        let a = peak_rss_kib(&small);
        let b = peak_rss_kib(&big);
        println!(
            "peak resident memory of `haptimap map`: {:.1} MiB on 250 k wrench messages, {:.1} MiB on 1 M",
            a as f64 / 1024.0,
            b as f64 / 1024.0
        );
    }
}
