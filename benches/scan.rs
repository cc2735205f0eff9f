//! Benchmarks of the 3D stage: a 17-sweep scan of `stool3d` on one thread (simulated, mapped,
//! fused), and offline mapping of its log.
//!
//! `cargo bench --bench scan`. The real-time factor is the scan's simulated time (sweeps and
//! the moves between them) over the measured time; the offline rate is samples per second.

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use haptimap::config::RunSettings;
use haptimap::robot::ToolShape;
use haptimap::scan::{self, ScanConfig};
use std::hint::black_box;

/// `stool3d` with 17 sweeps: its 13 at 0.01 m become 17 at 0.0075 m over the same width.
fn stool17() -> ScanConfig {
    let scene = haptimap::scene3d::resolve3d("stool3d").unwrap();
    let cfg = ScanConfig::new(scene, &RunSettings::default(), ToolShape::Ball, Some(0.0075)).unwrap();
    assert_eq!(cfg.sweeps().len(), 17);
    cfg
}

fn whole_scan(c: &mut Criterion) {
    let cfg = stool17();
    let run = scan::scan(&cfg, 1, false, &scan::QuietScan).unwrap();
    eprintln!("stool3d, 17 sweeps: {:.1} s simulated", run.sim_time());
    let mut g = c.benchmark_group("scan");
    g.sample_size(10);
    g.bench_function("stool3d-17-sweeps/one-thread", |b| {
        b.iter(|| black_box(scan::scan(&cfg, 1, false, &scan::QuietScan).unwrap().map.edges.len()))
    });
    g.finish();
}

fn offline(c: &mut Criterion) {
    let cfg = stool17();
    let run = scan::scan(&cfg, 2, true, &scan::QuietScan).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("stool3d.mcap");
    scan::log::write(&path, &cfg, &run).unwrap().commit().unwrap();
    let samples = scan::offline::map_scan_log(&path).unwrap().samples;
    let mut g = c.benchmark_group("scan/offline");
    g.sample_size(10);
    g.throughput(Throughput::Elements(samples));
    g.bench_function("stool3d-17-sweeps/map", |b| {
        b.iter(|| black_box(scan::offline::map_scan_log(&path).unwrap().map.edges.len()))
    });
    g.finish();
}

criterion_group!(benches, whole_scan, offline);
criterion_main!(benches);
