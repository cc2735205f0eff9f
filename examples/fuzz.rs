//! A structure-aware mutation fuzzer for haptimap's parsers, on stable Rust (no nightly, no
//! coverage instrumentation): valid seeds — haptimap's own logs, the ROS 2 bags of the test
//! fixtures, their message definitions and CDR messages, scene files, map files — are mutated
//! the way damage and hostility come (records cut, duplicated, dropped; length fields and
//! numbers set to their extremes; chunks re-compressed with lies in their headers; JSON values
//! replaced by the wrong type or an absurd number; schema lines changed) and fed to the parser.
//!
//! Each input runs in-process; the fuzzer counts panics (caught), inputs that take over a
//! second, and inputs whose heap use peaks over 64 MiB (a counting allocator), and saves each
//! such input under `target/fuzz/<target>/`.
//!
//! ```text
//! cargo run --release --example fuzz -- TARGET N [SEED]
//! TARGET: mcap | ros2msg | cdr | scene | map | all
//! ```
//! Exit 0 when nothing was found, 1 otherwise.

use haptimap::ingest::{self, LogOptions};
use haptimap::log::ros2::{bag, Ros2Type};
use haptimap::map::{ContourMap, MapBuilder, MapParams, Source};
use haptimap::robot::Plane;
use rand_chacha::rand_core::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::alloc::{GlobalAlloc, Layout, System};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

/// Counts the bytes on the heap and their peak.
struct Counting;

static LIVE: AtomicUsize = AtomicUsize::new(0);
/// In replay, allocations larger than this print where they come from (0: off).
static TRACE_ABOVE: AtomicUsize = AtomicUsize::new(0);
static TRACING: AtomicBool = AtomicBool::new(false);
static PEAK: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        // SAFETY: forwarded to the system allocator with the caller's layout.
        let p = unsafe { System.alloc(l) };
        let above = TRACE_ABOVE.load(Ordering::Relaxed);
        if above > 0 && l.size() > above && !TRACING.swap(true, Ordering::Relaxed) {
            eprintln!(
                "allocation of {} MiB at\n{}",
                l.size() >> 20,
                std::backtrace::Backtrace::force_capture()
            );
            TRACING.store(false, Ordering::Relaxed);
        }
        if !p.is_null() {
            let now = LIVE.fetch_add(l.size(), Ordering::Relaxed) + l.size();
            PEAK.fetch_max(now, Ordering::Relaxed);
        }
        p
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        // SAFETY: p was allocated by `alloc` above with this layout.
        unsafe { System.dealloc(p, l) };
        LIVE.fetch_sub(l.size(), Ordering::Relaxed);
    }
    unsafe fn realloc(&self, p: *mut u8, l: Layout, new: usize) -> *mut u8 {
        // SAFETY: forwarded to the system allocator; p was allocated with layout l.
        let q = unsafe { System.realloc(p, l, new) };
        let above = TRACE_ABOVE.load(Ordering::Relaxed);
        if above > 0 && new > above && !TRACING.swap(true, Ordering::Relaxed) {
            eprintln!("reallocation to {} MiB at\n{}", new >> 20, std::backtrace::Backtrace::force_capture());
            TRACING.store(false, Ordering::Relaxed);
        }
        if !q.is_null() {
            if new > l.size() {
                let now = LIVE.fetch_add(new - l.size(), Ordering::Relaxed) + new - l.size();
                PEAK.fetch_max(now, Ordering::Relaxed);
            } else {
                LIVE.fetch_sub(l.size() - new, Ordering::Relaxed);
            }
        }
        q
    }
}

#[global_allocator]
static ALLOC: Counting = Counting;

/// Most heap an input may take \[bytes\].
const MEMORY_LIMIT: usize = 64 << 20;
/// Longest an input may take.
const TIME_LIMIT: Duration = Duration::from_secs(1);

const TARGETS: [&str; 9] = ["mcap", "ros2msg", "cdr", "scene", "map", "scene3d", "stl", "obj", "map3d"];

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.len() == 3 && args[1] == "replay" {
        // fuzz TARGET replay FILE: run one saved input and say what it took.
        let input = std::fs::read(&args[2]).unwrap();
        TRACE_ABOVE.store(32 << 20, Ordering::Relaxed);
        let before = LIVE.load(Ordering::Relaxed);
        PEAK.store(before, Ordering::Relaxed);
        let t = Instant::now();
        let r = std::panic::catch_unwind(|| run(&args[0], &input));
        let mem = PEAK.load(Ordering::Relaxed).saturating_sub(before);
        println!(
            "{}: {:?}, {:.1} ms, {:.1} MiB",
            args[2],
            r.is_ok(),
            t.elapsed().as_secs_f64() * 1e3,
            mem as f64 / (1 << 20) as f64
        );
        return;
    }
    let (Some(target), Some(n)) = (args.first(), args.get(1).and_then(|n| n.parse::<u64>().ok())) else {
        eprintln!("usage: fuzz TARGET N [SEED]   (TARGET: {} | all)", TARGETS.join(" | "));
        std::process::exit(2);
    };
    let seed: u64 = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(0);
    let targets: Vec<&str> = if target == "all" { TARGETS.to_vec() } else { vec![target.as_str()] };
    let mut found = 0;
    for t in targets {
        found += fuzz(t, n, seed);
    }
    std::process::exit(if found == 0 { 0 } else { 1 });
}

/// Runs `n` inputs of `target`; returns how many findings.
fn fuzz(target: &str, n: u64, seed: u64) -> u64 {
    let seeds = seeds(target);
    assert!(!seeds.is_empty(), "no seeds for {target}");
    let salt = target.bytes().fold(0u64, |h, b| h.wrapping_mul(31).wrapping_add(u64::from(b)));
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ salt.wrapping_mul(0x9e37_79b9));
    let out = Path::new(env!("CARGO_MANIFEST_DIR")).join("target/fuzz").join(target);
    // A watchdog: an input running past the limit is saved and the process stops.
    let current: Arc<std::sync::Mutex<(Instant, Vec<u8>)>> =
        Arc::new(std::sync::Mutex::new((Instant::now(), Vec::new())));
    let busy = Arc::new(AtomicBool::new(false));
    {
        let (current, busy, out) = (current.clone(), busy.clone(), out.clone());
        std::thread::spawn(move || loop {
            std::thread::sleep(Duration::from_millis(100));
            if !busy.load(Ordering::Relaxed) {
                continue;
            }
            let (start, input) = current.lock().unwrap().clone();
            if start.elapsed() > TIME_LIMIT * 5 {
                save(&out, "hang", &input);
                eprintln!("hang: an input ran for {:?}; saved under {}", start.elapsed(), out.display());
                std::process::exit(1);
            }
        });
    }
    std::panic::set_hook(Box::new(|_| {}));
    let (mut panics, mut slow, mut heavy) = (0u64, 0u64, 0u64);
    let (mut max_time, mut max_mem) = (Duration::ZERO, 0usize);
    let total = AtomicU64::new(0);
    let wall = Instant::now();
    for k in 0..n {
        let base = &seeds[(rng.next_u64() % seeds.len() as u64) as usize];
        let input = mutate(target, base, &seeds, &mut rng);
        *current.lock().unwrap() = (Instant::now(), input.clone());
        busy.store(true, Ordering::Relaxed);
        let before = LIVE.load(Ordering::Relaxed);
        PEAK.store(before, Ordering::Relaxed);
        let t = Instant::now();
        let r = std::panic::catch_unwind(|| run(target, &input));
        let dt = t.elapsed();
        busy.store(false, Ordering::Relaxed);
        let mem = PEAK.load(Ordering::Relaxed).saturating_sub(before);
        max_time = max_time.max(dt);
        max_mem = max_mem.max(mem);
        total.fetch_add(1, Ordering::Relaxed);
        if r.is_err() {
            panics += 1;
            save(&out, "panic", &input);
        }
        if dt > TIME_LIMIT {
            slow += 1;
            save(&out, "slow", &input);
        }
        if mem > MEMORY_LIMIT {
            heavy += 1;
            save(&out, "memory", &input);
        }
        if (k + 1) % 100_000 == 0 {
            eprintln!("{target}: {} inputs, {panics} panics, {slow} over 1 s, {heavy} over 64 MiB", k + 1);
        }
    }
    let _ = std::panic::take_hook();
    println!(
        "{target}: {} executions in {:.1} s, {} seeds: {panics} panics, {slow} over 1 s (slowest {:.1} ms), {heavy} over 64 MiB (largest {:.1} MiB)",
        total.load(Ordering::Relaxed),
        wall.elapsed().as_secs_f64(),
        seeds.len(),
        max_time.as_secs_f64() * 1e3,
        max_mem as f64 / (1 << 20) as f64
    );
    panics + slow + heavy
}

fn save(dir: &Path, kind: &str, input: &[u8]) {
    let _ = std::fs::create_dir_all(dir);
    let h =
        input.iter().fold(0xcbf2_9ce4_8422_2325u64, |h, b| (h ^ u64::from(*b)).wrapping_mul(0x100_0000_01b3));
    let _ = std::fs::write(dir.join(format!("{kind}-{h:016x}")), input);
}

/// Feeds one input to the target's parser (and what a user would do next with its result).
fn run(target: &str, input: &[u8]) {
    match target {
        "mcap" => {
            let opts = LogOptions::default();
            let mut mapper: Option<MapBuilder> = None;
            let r = ingest::read_samples_bytes(input, Path::new("fuzz.mcap"), &opts, |s, info| {
                mapper
                    .get_or_insert_with(|| {
                        MapBuilder::new(&info.tool, info.plane, ingest::own_map_params(info))
                    })
                    .push(s);
            });
            if let (Ok(_), Some(m)) = (r, mapper) {
                let map = m.finish(Source::new("log"));
                assert!(map.validate().is_ok(), "the mapper made an invalid map: {:?}", map.validate());
            }
        }
        "ros2msg" => {
            let text = String::from_utf8_lossy(input);
            for name in
                ["geometry_msgs/msg/WrenchStamped", "geometry_msgs/msg/PoseStamped", "tf2_msgs/msg/TFMessage"]
            {
                let _ = Ros2Type::new(name, &text);
            }
        }
        "cdr" => {
            // The first line names the type; the message follows a NUL.
            let Some(split) = input.iter().position(|b| *b == 0) else { return };
            let (head, msg) = (&input[..split], &input[split + 1..]);
            let Some((name, text)) = std::str::from_utf8(head).ok().and_then(|h| h.split_once('\n')) else {
                return;
            };
            if let Ok(t) = Ros2Type::new(name, text) {
                let _ = t.decode_wrench(msg);
                let _ = t.decode_pose(msg);
                let _ = t.decode_tf(msg);
            }
        }
        "scene" => {
            let text = String::from_utf8_lossy(input);
            if let Ok(scene) = haptimap::scene::file::parse(&text, "fuzz.json", "fuzz") {
                let _ = scene.corners();
            }
        }
        "map" => {
            let text = String::from_utf8_lossy(input);
            if let Ok(map) = ContourMap::from_json(&text, Path::new("fuzz.json")) {
                for f in haptimap::export::Format::ALL {
                    let _ = haptimap::export::render(&map, f, None);
                }
            }
        }
        "scene3d" => {
            // Mesh paths resolve against the test scenes' folder: its STL and OBJ files load.
            let text = String::from_utf8_lossy(input);
            let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/scenes3d");
            if let Ok(scene) = haptimap::scene3d::Scene3d::from_json(&text, "fuzz.json", &dir) {
                let _ = scene.solids();
                let _ = scene.scan_plan(0.02);
            }
        }
        "stl" | "obj" => {
            let tris = if target == "stl" {
                haptimap::scene3d::mesh::parse_stl(input)
            } else {
                haptimap::scene3d::mesh::parse_obj(input)
            };
            if let Ok(t) = tris {
                if let Ok(m) = haptimap::scene3d::TriMesh3::from_soup(&t) {
                    let _ = m.validate();
                }
            }
        }
        "map3d" => {
            let text = String::from_utf8_lossy(input);
            if let Ok(map) = haptimap::map3d::Map3d::from_json(&text, Path::new("fuzz.map3d.json")) {
                for f in haptimap::export3d::Format3d::ALL {
                    let _ = haptimap::export3d::render(&map, f);
                }
            }
        }
        other => panic!("unknown target {other}"),
    }
}

// --- Seeds ----------------------------------------------------------------------------------

fn fixtures() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/ros2")
}

/// A short haptimap log, made in memory by a short exploration.
fn own_log() -> Vec<u8> {
    use haptimap::config::RunConfig;
    let dir = std::env::temp_dir().join(format!("haptimap-fuzz-{}", std::process::id()));
    let path = dir.join("seed.mcap");
    let mut cfg = RunConfig::new(haptimap::scene::builtin::triangle(), haptimap::control::Method::M2)
        .with_noise(haptimap::sim::NoisePreset::Harsh);
    cfg.max_time = 1.5;
    let mcap = haptimap::log::writer::McapLog::create(&path, &cfg.log_header(&MapParams::default())).unwrap();
    let run = haptimap::session::Recorder::new(&cfg, MapParams::default(), Some(Box::new(mcap)), None)
        .run(&cfg, &dir, "seed", &mut [], &mut haptimap::explore::Quiet)
        .unwrap();
    run.outputs.commit().unwrap();
    let bytes = std::fs::read(&path).unwrap();
    let _ = std::fs::remove_dir_all(&dir);
    bytes
}

/// The schema texts of the fixture bags, by type name.
fn fixture_schemas() -> Vec<(String, String)> {
    let mut out = vec![
        ("geometry_msgs/msg/WrenchStamped".to_string(), bag::wrench_schema()),
        ("geometry_msgs/msg/PoseStamped".to_string(), bag::pose_schema()),
    ];
    for f in ["synthetic_le.mcap", "synthetic_minimal.mcap", "synthetic_tf.mcap"] {
        let Ok(bytes) = std::fs::read(fixtures().join(f)) else { continue };
        if let Ok(Some(s)) = mcap::Summary::read(&bytes) {
            for sc in s.schemas.values() {
                out.push((sc.name.clone(), String::from_utf8_lossy(&sc.data).into_owned()));
            }
        }
    }
    out
}

fn seeds(target: &str) -> Vec<Vec<u8>> {
    match target {
        "mcap" => {
            let mut v = vec![own_log()];
            for f in ["synthetic_le.mcap", "synthetic_be.mcap", "synthetic_minimal.mcap", "synthetic_tf.mcap"]
            {
                if let Ok(b) = std::fs::read(fixtures().join(f)) {
                    v.push(b);
                }
            }
            v
        }
        "ros2msg" => fixture_schemas().into_iter().map(|(_, t)| t.into_bytes()).collect(),
        "cdr" => {
            let w = bag::encode_wrench(
                1_700_000_000_123_456_789,
                "ft_sensor",
                [1.0, -2.0, 10.0],
                [0.1, 0.2, 0.3],
            );
            let p =
                bag::encode_pose(1_700_000_000_123_456_789, "world", [0.1, 0.0, 0.12], [0.0, 0.0, 0.0, 1.0]);
            let mut v = Vec::new();
            for (name, text) in fixture_schemas() {
                let msg = if name.contains("Wrench") { &w } else { &p };
                let mut x = format!("{name}\n{text}").into_bytes();
                x.push(0);
                x.extend_from_slice(msg);
                v.push(x);
            }
            v
        }
        "scene" => {
            let readme = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("README.md"))
                .unwrap_or_default();
            let mut v: Vec<Vec<u8>> = readme
                .split("```json")
                .skip(1)
                .filter_map(|b| b.split("```").next())
                .filter(|b| b.contains("\"objects\""))
                .map(|b| b.as_bytes().to_vec())
                .collect();
            v.push(br#"{"name": "step", "table": {"x_min": -0.3, "x_max": 0.35, "material": "wood", "cliff_depth": 0.05},
                "objects": [{"name": "step", "polygon": [[0.1, 0], [0.25, 0], [0.25, 0.04], [0.1, 0.04]], "material": "steel",
                "hand_held": {"stiffness": 2000, "damping": 40, "mass": 1.0}}], "goal_x": 0.5}"#.to_vec());
            v.push(br#"{"objects": [{"polygon": [[0.1,0],[0.2,0],[0.15,0.0866]], "material": {"stiffness": 5e4, "damping": 200, "friction": 0.015}}], "start_x": 0, "goal_x": 0.3}"#.to_vec());
            v
        }
        "map" => {
            let cfg = haptimap::config::RunConfig::new(
                haptimap::scene::builtin::triangle(),
                haptimap::control::Method::M1,
            );
            let mut sink =
                haptimap::explore::MapperSink(MapBuilder::new(&cfg.tool, Plane::Xz, MapParams::default()));
            let _ = haptimap::session::simulate(&cfg, &mut [&mut sink], &mut haptimap::explore::Quiet);
            let map = sink.0.finish(cfg.map_source());
            let mut small = map.clone();
            small.samples = None;
            vec![map.to_json().into_bytes(), small.to_json().into_bytes()]
        }
        "scene3d" => {
            let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/scenes3d");
            ["tent.json", "mesh-cube.json"].iter().filter_map(|f| std::fs::read(dir.join(f)).ok()).collect()
        }
        "stl" | "obj" => {
            let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/scenes3d");
            let names: &[&str] = if target == "stl" {
                &["cube-ascii.stl", "cube-binary.stl"]
            } else {
                &["cube.obj", "cube-flipped.obj", "two-cubes-crossing.obj"]
            };
            names.iter().filter_map(|f| std::fs::read(dir.join(f)).ok()).collect()
        }
        "map3d" => {
            let scene = haptimap::scene3d::resolve3d("pyramid").expect("a built-in");
            let settings = haptimap::config::RunSettings::default();
            let cfg = haptimap::scan::ScanConfig::new(
                scene,
                &settings,
                haptimap::robot::ToolShape::Ball,
                Some(0.04),
            )
            .expect("a valid scan");
            let run =
                haptimap::scan::scan(&cfg, 2, false, &haptimap::scan::QuietScan).expect("the scan runs");
            vec![run.map.to_json().into_bytes()]
        }
        other => panic!("unknown target {other}"),
    }
}

// --- Mutations ------------------------------------------------------------------------------

fn pick(rng: &mut ChaCha8Rng, n: usize) -> usize {
    if n == 0 {
        0
    } else {
        (rng.next_u64() % n as u64) as usize
    }
}

/// One to four mutations, of the kind the target's inputs know.
fn mutate(target: &str, base: &[u8], seeds: &[Vec<u8>], rng: &mut ChaCha8Rng) -> Vec<u8> {
    let mut x = base.to_vec();
    for _ in 0..1 + pick(rng, 4) {
        x = match (target, pick(rng, 3)) {
            ("mcap", 0 | 1) => mutate_mcap(&x, rng),
            ("scene" | "map" | "scene3d" | "map3d", 0 | 1) => mutate_json(&x, rng),
            ("obj", 0 | 1) => mutate_lines(&x, rng),
            ("ros2msg", 0 | 1) => mutate_lines(&x, rng),
            ("cdr", 0) => {
                // Mutate the message only (after the NUL), keeping the definition.
                let at = x.iter().position(|b| *b == 0).map(|k| k + 1).unwrap_or(0);
                let mut head = x[..at].to_vec();
                head.extend(mutate_bytes(&x[at..], seeds, rng));
                head
            }
            _ => mutate_bytes(&x, seeds, rng),
        };
        if x.len() > 8 << 20 {
            x.truncate(8 << 20);
        }
    }
    x
}

const INTERESTING_U64: [u64; 10] = [0, 1, 7, 8, 9, 0x7f, 0xffff, 1 << 31, 1 << 40, u64::MAX];

fn mutate_bytes(x: &[u8], seeds: &[Vec<u8>], rng: &mut ChaCha8Rng) -> Vec<u8> {
    let mut x = x.to_vec();
    let n = x.len();
    match pick(rng, 8) {
        0 if n > 0 => {
            let k = pick(rng, n);
            x[k] ^= 1 << pick(rng, 8);
        }
        1 if n > 0 => {
            let k = pick(rng, n);
            x[k] = [0u8, 0xff, 0x7f, 0x80, b'0', b'-', b'9'][pick(rng, 7)];
        }
        2 => {
            let k = pick(rng, n + 1);
            let len = 1 + pick(rng, 16);
            let bytes: Vec<u8> = (0..len).map(|_| rng.next_u32() as u8).collect();
            x.splice(k..k, bytes);
        }
        3 if n > 0 => {
            let k = pick(rng, n);
            let len = (1 + pick(rng, 64)).min(n - k);
            x.drain(k..k + len);
        }
        4 if n > 0 => {
            let k = pick(rng, n);
            let len = (1 + pick(rng, 256)).min(n - k);
            let piece = x[k..k + len].to_vec();
            let at = pick(rng, n + 1);
            x.splice(at..at, piece);
        }
        5 if n > 0 => x.truncate(pick(rng, n)),
        6 if n >= 8 => {
            let k = pick(rng, n - 7);
            x[k..k + 8].copy_from_slice(&INTERESTING_U64[pick(rng, INTERESTING_U64.len())].to_le_bytes());
        }
        _ => {
            // Splice in a piece of another seed.
            let other = &seeds[pick(rng, seeds.len())];
            if !other.is_empty() && n > 0 {
                let (a, b) = (pick(rng, other.len()), pick(rng, n));
                let len = (1 + pick(rng, 512)).min(other.len() - a);
                x.splice(b..b, other[a..a + len].iter().copied());
            }
        }
    }
    x
}

/// The records of an MCAP file: (offset, opcode, body length), as far as the framing holds.
fn mcap_records(x: &[u8]) -> Vec<(usize, u8, usize)> {
    let mut out = Vec::new();
    let mut at = 8usize;
    while at + 9 <= x.len() {
        let len = u64::from_le_bytes(x[at + 1..at + 9].try_into().unwrap());
        let Some(end) = (at as u64 + 9).checked_add(len).filter(|e| *e <= x.len() as u64) else { break };
        out.push((at, x[at], len as usize));
        at = end as usize;
    }
    out
}

fn mutate_mcap(x: &[u8], rng: &mut ChaCha8Rng) -> Vec<u8> {
    let recs = mcap_records(x);
    if recs.is_empty() {
        return x.to_vec();
    }
    let (at, opcode, len) = recs[pick(rng, recs.len())];
    let end = at + 9 + len;
    let mut y = x.to_vec();
    match pick(rng, 7) {
        0 => {
            // A length field set to an extreme or off by a little.
            let v = match pick(rng, 3) {
                0 => INTERESTING_U64[pick(rng, INTERESTING_U64.len())],
                1 => len as u64 + 1 + pick(rng, 8) as u64,
                _ => (len as u64).saturating_sub(1 + pick(rng, 8) as u64),
            };
            y[at + 1..at + 9].copy_from_slice(&v.to_le_bytes());
        }
        1 => y[at] = [0x00, 0x02, 0x05, 0x06, 0x0c, 0x10, 0x80, 0xff][pick(rng, 8)],
        2 => {
            let rec = x[at..end].to_vec();
            y.splice(end..end, rec);
        }
        3 => {
            y.drain(at..end);
        }
        4 if opcode == 0x06 => return mutate_chunk(x, at, len, rng),
        5 => {
            // A u32 or u64 inside the body set to an extreme (a string length, a count, a size).
            if len >= 8 {
                let k = at + 9 + pick(rng, len - 7);
                let v = INTERESTING_U64[pick(rng, INTERESTING_U64.len())];
                if pick(rng, 2) == 0 {
                    y[k..k + 4].copy_from_slice(&(v as u32).to_le_bytes());
                } else {
                    y[k..k + 8].copy_from_slice(&v.to_le_bytes());
                }
            }
        }
        _ => y.truncate(at + 9 + pick(rng, len + 1)),
    }
    y
}

/// Decompresses a chunk, mutates its records, and writes it back — with a correct header, or
/// one that lies about its sizes or CRC.
fn mutate_chunk(x: &[u8], at: usize, len: usize, rng: &mut ChaCha8Rng) -> Vec<u8> {
    let body = &x[at + 9..at + 9 + len];
    let Ok(mcap::records::Record::Chunk { header, data }) = mcap::parse_record(0x06, body) else {
        return x.to_vec();
    };
    let plain = match header.compression.as_str() {
        "" => data.to_vec(),
        "zstd" => match zstd::bulk::decompress(&data, header.uncompressed_size.min(16 << 20) as usize) {
            Ok(p) => p,
            Err(_) => return x.to_vec(),
        },
        _ => return x.to_vec(),
    };
    let mut inner = plain.clone();
    // The inner records: mutate like a file's (they frame the same way, from offset 0).
    let mut fake = b"\x89MCAP0\r\n".to_vec();
    fake.extend_from_slice(&inner);
    let m = mutate_mcap(&fake, rng);
    inner = m[8.min(m.len())..].to_vec();
    let compressed = zstd::bulk::compress(&inner, 1).unwrap_or_default();
    let (mut size, mut crc) = (inner.len() as u64, crc32fast::hash(&inner));
    match pick(rng, 4) {
        0 => size = INTERESTING_U64[pick(rng, INTERESTING_U64.len())],
        1 => crc ^= 1,
        _ => {}
    }
    let mut nb = Vec::new();
    nb.extend_from_slice(&header.message_start_time.to_le_bytes());
    nb.extend_from_slice(&header.message_end_time.to_le_bytes());
    nb.extend_from_slice(&size.to_le_bytes());
    nb.extend_from_slice(&crc.to_le_bytes());
    nb.extend_from_slice(&4u32.to_le_bytes());
    nb.extend_from_slice(b"zstd");
    nb.extend_from_slice(&(compressed.len() as u64).to_le_bytes());
    nb.extend_from_slice(&compressed);
    let mut y = x[..at].to_vec();
    y.push(0x06);
    y.extend_from_slice(&(nb.len() as u64).to_le_bytes());
    y.extend(nb);
    y.extend_from_slice(&x[at + 9 + len..]);
    y
}

/// Replaces, deletes or retypes one value of a JSON document, or nests it deep.
fn mutate_json(x: &[u8], rng: &mut ChaCha8Rng) -> Vec<u8> {
    let Ok(mut v) = serde_json::from_slice::<serde_json::Value>(x) else { return x.to_vec() };
    let mut slots = Vec::new();
    collect(&v, String::new(), &mut slots);
    if slots.is_empty() {
        return x.to_vec();
    }
    let path = slots[pick(rng, slots.len())].clone();
    let Some(target) = v.pointer_mut(&path) else { return x.to_vec() };
    let numbers = [0.0, -1.0, 1e308, -1e308, 1e-308, 1e300, 3.5, -0.0, 1e9, 4294967296.0];
    *target = match pick(rng, 9) {
        0 => serde_json::json!(numbers[pick(rng, numbers.len())]),
        1 => serde_json::json!(i64::MAX),
        2 => serde_json::json!("x"),
        3 => serde_json::Value::Null,
        4 => serde_json::json!([]),
        5 => serde_json::json!({}),
        6 => {
            // Deep nesting.
            let mut d = serde_json::json!(1);
            for _ in 0..pick(rng, 300) {
                d = serde_json::json!([d]);
            }
            d
        }
        7 => {
            // A long array of the same thing.
            let item = target.clone();
            serde_json::Value::Array(vec![item; 1 + pick(rng, 2000)])
        }
        _ => serde_json::json!(numbers[pick(rng, numbers.len())] * (1.0 + pick(rng, 100) as f64)),
    };
    let mut text = serde_json::to_vec(&v).unwrap_or_else(|_| x.to_vec());
    if pick(rng, 5) == 0 {
        // A key given twice: repeat the first `"key": value,` of an object textually.
        if let Some(k) = text.windows(2).position(|w| w == b"{\"") {
            if let Some(c) = text[k..].iter().position(|b| *b == b',') {
                let piece = text[k + 1..k + c + 1].to_vec();
                text.splice(k + 1..k + 1, piece);
            }
        }
    }
    text
}

fn collect(v: &serde_json::Value, at: String, out: &mut Vec<String>) {
    if out.len() > 50_000 {
        return;
    }
    out.push(at.clone());
    match v {
        serde_json::Value::Object(m) => {
            for (k, x) in m {
                collect(x, format!("{at}/{}", k.replace('~', "~0").replace('/', "~1")), out);
            }
        }
        serde_json::Value::Array(a) => {
            for (i, x) in a.iter().enumerate().take(200) {
                collect(x, format!("{at}/{i}"), out);
            }
        }
        _ => {}
    }
}

/// Changes one line of a message definition: deleted, doubled, retyped, made an array, made to
/// name another type (recursion), or given odd characters.
fn mutate_lines(x: &[u8], rng: &mut ChaCha8Rng) -> Vec<u8> {
    let text = String::from_utf8_lossy(x);
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    if lines.is_empty() {
        return x.to_vec();
    }
    let k = pick(rng, lines.len());
    let types = [
        "float64",
        "float32",
        "int64",
        "uint8",
        "string",
        "wstring",
        "bool",
        "char",
        "byte",
        "time",
        "duration",
        "Header",
        "std_msgs/Header",
        "geometry_msgs/Vector3",
        "geometry_msgs/Wrench",
        "geometry_msgs/WrenchStamped",
        "builtin_interfaces/Time",
        "string<=5",
        "float64[3]",
        "float64[]",
        "float64[<=2]",
        "Nope",
    ];
    match pick(rng, 8) {
        0 => {
            lines.remove(k);
        }
        1 => {
            let l = lines[k].clone();
            lines.insert(k, l);
        }
        2 => {
            let rest = lines[k].split_once(' ').map(|(_, r)| r.to_string()).unwrap_or_default();
            lines[k] = format!("{} {rest}", types[pick(rng, types.len())]);
        }
        3 => lines[k] = format!("{}[{}]", lines[k], [0usize, 1, 3, 1 << 20, usize::MAX][pick(rng, 5)]),
        4 => {
            // A section naming itself: a recursive type.
            lines.push(
                "================================================================================".into(),
            );
            lines.push("MSG: geometry_msgs/Vector3".into());
            lines.push("geometry_msgs/Vector3 again".into());
        }
        5 => {
            let depth = pick(rng, 1200);
            for d in 0..depth {
                lines.push(
                    "================================================================================".into(),
                );
                lines.push(format!("MSG: deep/T{d}"));
                lines.push(format!("deep/T{} next", d + 1));
            }
        }
        6 => lines[k] = format!("{}\u{0}\u{feff}é", lines[k]),
        _ => lines[k] = format!("float64 x={}", ["1e999", "nan", "", "0x10", "-"][pick(rng, 5)]),
    }
    lines.join("\n").into_bytes()
}
