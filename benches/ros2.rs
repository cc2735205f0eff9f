//! Benchmark of the ROS 2 message layer: decoding one CDR message of each kind haptimap reads,
//! with the plan compiled once per channel (as a bag reader does), on the messages of the
//! synthetic little-endian bag, the big-endian one, and the TF bag. Criterion reports the time
//! per message (throughput in elements = messages). Run with `cargo bench --bench ros2`.

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use haptimap::log::ros2::Ros2Type;
use std::collections::BTreeMap;
use std::hint::black_box;

/// topic → (channel decoder, every message's data), from a fixture bag.
fn load(name: &str) -> BTreeMap<String, (Ros2Type, Vec<Vec<u8>>)> {
    let path = format!("{}/tests/fixtures/ros2/{name}", env!("CARGO_MANIFEST_DIR"));
    let bytes = std::fs::read(&path).unwrap();
    let mut out: BTreeMap<String, (Ros2Type, Vec<Vec<u8>>)> = BTreeMap::new();
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.unwrap();
        let entry = out.entry(m.channel.topic.clone()).or_insert_with(|| {
            (Ros2Type::from_schema(m.channel.schema.as_ref().unwrap()).unwrap(), Vec::new())
        });
        entry.1.push(m.data.into_owned());
    }
    out
}

fn decode(c: &mut Criterion) {
    let mut g = c.benchmark_group("ros2/decode");
    for (bag, order) in
        [("synthetic_le.mcap", "le"), ("synthetic_be.mcap", "be"), ("synthetic_tf.mcap", "le")]
    {
        for (topic, (ty, msgs)) in load(bag) {
            let label = match topic.as_str() {
                "/ft_sensor/wrench" => "WrenchStamped",
                "/tool/pose" => "PoseStamped",
                _ => "TFMessage",
            };
            if bag.contains("tf") && label == "WrenchStamped" {
                continue; // the same as in synthetic_le
            }
            g.throughput(Throughput::Elements(msgs.len() as u64));
            g.bench_function(format!("{label}_{order}"), |b| {
                b.iter(|| {
                    for m in &msgs {
                        black_box(ty.decode(black_box(m)).unwrap());
                    }
                })
            });
        }
    }
    g.finish();

    // Compiling a channel's schema (done once per channel).
    let path = format!("{}/tests/fixtures/ros2/synthetic_le.mcap", env!("CARGO_MANIFEST_DIR"));
    let bytes = std::fs::read(path).unwrap();
    let summary = mcap::Summary::read(&bytes).unwrap().unwrap();
    let schema = summary.schemas.values().find(|s| s.name.ends_with("WrenchStamped")).unwrap().clone();
    c.bench_function("ros2/compile/WrenchStamped_rosbag2_text", |b| {
        b.iter(|| black_box(Ros2Type::from_schema(black_box(&schema)).unwrap()))
    });
}

criterion_group!(benches, decode);
criterion_main!(benches);
