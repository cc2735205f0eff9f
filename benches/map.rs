//! Benchmark of the mapper: samples per second through `MapBuilder::push` and `finish`, on the
//! samples of a simulated stool run (with realistic sensor noise), recorded outside the timed
//! loop. Run with `cargo bench --bench map`.

use criterion::{criterion_group, criterion_main, BatchSize, Criterion, Throughput};
use haptimap::config::RunConfig;
use haptimap::control::Method;
use haptimap::explore::{Quiet, SampleTape, Sink};
use haptimap::map::{MapBuilder, MapParams, Source};
use haptimap::robot::Plane;
use haptimap::scene::builtin;
use haptimap::sim::NoisePreset;
use std::hint::black_box;

fn mapper(c: &mut Criterion) {
    let cfg = RunConfig::new(builtin::stool(), Method::M1).with_noise(NoisePreset::Realistic);
    let mut tape = SampleTape::default();
    haptimap::session::simulate(&cfg, &mut [&mut tape as &mut dyn Sink], &mut Quiet).unwrap();
    let samples = tape.0;
    let source = || Source::new("simulation");

    let mut g = c.benchmark_group("map/sample");
    g.throughput(Throughput::Elements(samples.len() as u64));
    g.bench_function(format!("stool_{}", samples.len()), |b| {
        b.iter_batched(
            || MapBuilder::new(&cfg.tool, Plane::Xz, MapParams::default()),
            |mut m| {
                for s in &samples {
                    m.push(s);
                }
                black_box(m.finish(source()))
            },
            BatchSize::SmallInput,
        )
    });
    g.finish();
}

criterion_group!(benches, mapper);
criterion_main!(benches);
