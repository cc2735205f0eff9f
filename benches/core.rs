//! Benchmarks of the core loop: one control cycle of each method, one physics control period
//! (40 physics steps with contacts), and one whole exploration of the stool.
//!
//! Run with `cargo bench --bench core`. Real-time factor of a whole run = simulated seconds /
//! the measured wall time (the stool run simulates ~33 s).

use criterion::{criterion_group, criterion_main, BatchSize, Criterion, Throughput};
use haptimap::control::{self, Command, ControlParams, Controller, Method, Observation};
use haptimap::explore::{self, Quiet, RunConfig};
use haptimap::math::{pt, Wrench};
use haptimap::scene::builtin;
use haptimap::sim::{SimParams, Simulator};
use haptimap::tool::Tool;
use std::hint::black_box;

fn control_cycle(c: &mut Criterion) {
    let mut g = c.benchmark_group("control/cycle");
    g.throughput(Throughput::Elements(1));
    for m in Method::ALL {
        let p = ControlParams { method: m, ..Default::default() };
        let mut ctl = control::build(&p, &Tool::default(), pt(0.0, 0.12)).unwrap();
        let mut k = 0u64;
        g.bench_function(m.as_str(), |b| {
            b.iter(|| {
                k += 1;
                // A slowly turning wall force, so that every branch of the laws is exercised.
                let a = (k % 1000) as f64 * 1e-3;
                let obs = Observation {
                    t: 2.0 + k as f64 * 0.004,
                    position: pt(0.1, 0.12),
                    wrench: Wrench::new(-10.0 * a, 10.0 * (1.0 - a), a),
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
    let mut cmd = Command::hold(pt(0.0, 0.12), 2000.0, 100.0);
    cmd.force = haptimap::math::vec2(8.0, -8.0);
    cmd.setpoint = pt(0.09, 0.12);
    for _ in 0..2000 {
        sim.advance(&cmd);
    }
    g.bench_function("roller_in_corner", |b| b.iter(|| sim.advance(black_box(&cmd))));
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
                |cfg| black_box(explore::run(&cfg, &mut [], &mut Quiet).unwrap()),
                BatchSize::SmallInput,
            )
        });
    }
    g.finish();
}

criterion_group!(benches, control_cycle, physics_period, whole_run);
criterion_main!(benches);
