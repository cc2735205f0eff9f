//! Benchmark of `reproduce` as a whole: the six runs of Table I (two jobs), their maps, plots,
//! logs, the figure and the tables, written into a temporary directory.
//! Run with `cargo bench --bench reproduce`.

use criterion::{criterion_group, criterion_main, Criterion};
use haptimap::reproduce::{self, Options, Silent};
use std::hint::black_box;
use std::time::Duration;

fn whole(c: &mut Criterion) {
    let dir = std::env::temp_dir().join(format!("haptimap-bench-reproduce-{}", std::process::id()));
    let opts = Options { out: dir.clone(), jobs: 2, ..Options::default() };
    let mut g = c.benchmark_group("reproduce");
    g.sample_size(10).measurement_time(Duration::from_secs(15));
    g.bench_function("table1_jobs2", |b| {
        b.iter(|| black_box(reproduce::reproduce(&opts, &Silent).unwrap().rows.len()))
    });
    g.finish();
    let _ = std::fs::remove_dir_all(&dir);
}

criterion_group!(benches, whole);
criterion_main!(benches);
