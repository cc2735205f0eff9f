//! Benchmarks of the core loop: one control cycle of each method, one physics control period
//! (40 physics steps with contacts), and one whole exploration of the stool.
//!
//! Run with `cargo bench --bench core`. Real-time factor of a whole run = simulated seconds /
//! the measured wall time (the stool run simulates ~33 s).

use criterion::{criterion_group, criterion_main, BatchSize, Criterion, Throughput};
use haptimap::config::RunConfig;
use haptimap::control::{self, ControlParams, Controller, Method};
use haptimap::explore::{self, Quiet};
use haptimap::math::{Isometry3, Vector3, Wrench6};
use haptimap::robot::{Command, Observation, Plane, Robot, Tool};
use haptimap::scene::builtin;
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
                |cfg| black_box(explore::simulate(&cfg, &mut [], &mut Quiet).unwrap()),
                BatchSize::SmallInput,
            )
        });
    }
    g.finish();
}

criterion_group!(benches, control_cycle, physics_period, whole_run);
criterion_main!(benches);
