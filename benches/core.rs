//! Benchmarks of the core loop: one control cycle of each method, one physics control period
//! (40 physics steps with contacts), one whole exploration of the stool, the same exploration
//! mapped as `haptimap explore` maps it (without outputs, with the map's files, with the full
//! MCAP and CSV logs as well), and one PNG plot encoded.
//!
//! Run with `cargo bench --bench core`. Real-time factor of a whole run = simulated seconds /
//! the measured wall time (the stool run simulates ~33 s).

use criterion::{criterion_group, criterion_main, BatchSize, Criterion, Throughput};
use haptimap::config::RunConfig;
use haptimap::control::{self, ControlParams, Controller, Method};
use haptimap::explore::Quiet;
use haptimap::log::{csv::CsvSink, writer::McapLog};
use haptimap::math::{Isometry3, Vector3, Wrench6};
use haptimap::robot::{Command, Observation, Plane, Robot, Tool};
use haptimap::scene::builtin;
use haptimap::session::Recorder;
use haptimap::sim::{SimParams, Simulator};
use std::hint::black_box;

fn control_cycle(c: &mut Criterion) {
    let mut g = c.benchmark_group("control/cycle");
    g.throughput(Throughput::Elements(1));
    for m in Method::ALL {
        let p = ControlParams { method: m, ..Default::default() };
        let start = Isometry3::translation(0.0, 0.0, 0.12);
        let mut ctl = control::build(&p, &Tool::default(), Plane::Xz, &start).unwrap();
        let mut k = 0u64;
        g.bench_function(m.as_str(), |b| {
            b.iter(|| {
                k += 1;
                // A slowly turning wall force, so that every branch of the laws is exercised.
                let a = (k % 1000) as f64 * 1e-3;
                let obs = Observation {
                    t_ns: 2_000_000_000 + k * 4_000_000,
                    pose: Isometry3::translation(0.1, 0.0, 0.12),
                    wrench: Wrench6::new(
                        Vector3::new(-10.0 * a, 0.0, 10.0 * (1.0 - a)),
                        Vector3::new(0.0, a, 0.0),
                    ),
                    wrench_age: 0,
                };
                black_box(ctl.step(black_box(&obs)))
            })
        });
    }
    g.finish();
}

fn physics_period(c: &mut Criterion) {
    let mut g = c.benchmark_group("sim/period");
    let p = SimParams::default();
    g.throughput(Throughput::Elements((p.physics_hz / 250.0) as u64));
    let scene = builtin::stool();
    let tool = Tool::default();
    // The roller in the concave corner at the stool's foot: two contacts every step.
    let mut sim = Simulator::new(&scene, &tool, &p, 250.0, 0).unwrap();
    let mut cmd = Command::hold(Isometry3::translation(0.09, 0.0, 0.12), 2000.0, 100.0);
    cmd.wrench.force = Vector3::new(8.0, 0.0, -8.0);
    for _ in 0..2000 {
        sim.command(&cmd).unwrap();
    }
    g.bench_function("roller_in_corner", |b| b.iter(|| sim.command(black_box(&cmd)).unwrap()));
    g.finish();
}

fn whole_run(c: &mut Criterion) {
    let mut g = c.benchmark_group("explore/run");
    g.sample_size(20);
    for m in Method::ALL {
        let cfg = RunConfig::new(builtin::stool(), m);
        g.bench_function(format!("stool-{}", m.as_str()), |b| {
            b.iter_batched(
                || cfg.clone(),
                |cfg| black_box(haptimap::session::simulate(&cfg, &mut [], &mut Quiet).unwrap()),
                BatchSize::SmallInput,
            )
        });
    }
    g.finish();
}

/// The stool run of Method 1 as `haptimap explore` runs it: explored into the mapper and the
/// force trace, mapped and evaluated; `no_log` writes nothing (in-process, as a sweep runs),
/// `files_no_log` writes the map's files (`--no-log`), `files_mcap_log` writes them and the
/// MCAP and CSV logs (the default), each into a temporary directory.
fn mapped_run(c: &mut Criterion) {
    let mut g = c.benchmark_group("explore/session");
    g.sample_size(10);
    let cfg = RunConfig::new(builtin::stool(), Method::M1);
    let dir = tempfile::tempdir().unwrap();
    let stem = "stool-m1";
    g.bench_function("stool-m1/no_log", |b| {
        b.iter(|| {
            let rec = Recorder::new(&cfg, cfg.map_params(), None, None);
            black_box(rec.explore(&cfg, &mut [], &mut Quiet).unwrap().metrics)
        })
    });
    g.bench_function("stool-m1/files_no_log", |b| {
        b.iter(|| {
            let rec = Recorder::new(&cfg, cfg.map_params(), None, None);
            let run = rec.run(&cfg, dir.path(), stem, &mut [], &mut Quiet).unwrap();
            black_box(run.outputs.commit().unwrap())
        })
    });
    g.bench_function("stool-m1/files_mcap_log", |b| {
        b.iter(|| {
            let params = cfg.map_params();
            let log =
                McapLog::create(&dir.path().join(format!("{stem}.mcap")), &cfg.log_header(&params)).unwrap();
            let csv = CsvSink::create(&dir.path().join(format!("{stem}.csv"))).unwrap();
            let rec = Recorder::new(&cfg, params, Some(Box::new(log)), Some(csv));
            let run = rec.run(&cfg, dir.path(), stem, &mut [], &mut Quiet).unwrap();
            black_box(run.outputs.commit().unwrap())
        })
    });
    g.finish();
}

/// One plot of a stool run's map as PNG (rendering, palette and deflate), at the size the runs
/// write.
fn png_plot(c: &mut Criterion) {
    let cfg = RunConfig::new(builtin::stool(), Method::M1);
    let run = Recorder::new(&cfg, cfg.map_params(), None, None).explore(&cfg, &mut [], &mut Quiet).unwrap();
    let mut g = c.benchmark_group("plot/png");
    g.bench_function("surface", |b| {
        b.iter(|| {
            black_box(
                haptimap::plot::surface_png(
                    "stool, m1",
                    &run.map,
                    Some(&run.truth.points),
                    haptimap::plot::SIZE,
                )
                .unwrap(),
            )
        })
    });
    g.finish();
}

criterion_group!(benches, control_cycle, physics_period, whole_run, mapped_run, png_plot);
criterion_main!(benches);
