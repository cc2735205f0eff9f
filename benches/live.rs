//! The live loop's figures over DDS on loopback, at 250 Hz and 1 kHz: the period jitter of the
//! targets it publishes (p50, p99, max of |interval − period|), the latency from a wrench's
//! arrival (when the reader hands it over) to its target's publication, and the CPU the loop
//! uses. `haptimap sim-robot` serves the stool at the same rate in a child process; the loop
//! explores with Method 1 for 10 s (each case three times, interleaved), writing its MCAP log as `haptimap live` does (on a thread beside the loop): without a
//! view, and with a view that a stalled client (subscribed to every channel, reading nothing:
//! `common/stall.rs`) is attached to.
//!
//! `cargo bench --bench live`. The DDS traffic stays in a network namespace the benchmark makes
//! (it runs itself again under `unshare -n`, or `unshare -rn` when not root).

#[path = "common/stall.rs"]
mod stall;

use haptimap::control::{ControlParams, Method};
use haptimap::explore::Quiet;
use haptimap::live::bus::WallClock;
use haptimap::live::dds::DdsBus;
use haptimap::live::{run, LiveParams, LiveRobot, LiveTask};
use haptimap::log::writer::{McapLog, RunHeader};
use haptimap::map::MapParams;
use haptimap::robot::Plane;
use haptimap::robot::Tool;
use haptimap::session::Recorder;
use haptimap::view::View;
use std::process::Command;

const INSIDE: &str = "HAPTIMAP_BENCH_NETNS";

fn main() {
    if std::env::var_os(INSIDE).is_none() {
        let me = std::env::current_exe().expect("the benchmark's path");
        let root = unsafe { libc::geteuid() } == 0;
        let setup = "ip link set lo up && ip link set lo multicast on && ip route add 224.0.0.0/4 dev lo";
        let status = Command::new("unshare")
            .arg(if root { "-n" } else { "-rn" })
            .args(["bash", "-c", &format!("{setup} && exec \"$0\"")])
            .arg(&me)
            .env(INSIDE, "1")
            .status()
            .expect("unshare runs");
        std::process::exit(status.code().unwrap_or(1));
    }
    println!("live loop over DDS on loopback (stool, Method 1, 10 s of exploring)");
    println!("| rate | viewer | cycles | period jitter p50 / p99 / max | wrench → target p50 / p99 / max | CPU of the loop |");
    println!("| --- | --- | --- | --- | --- | --- |");
    // Each case three times, interleaved: the p99 of one 10 s run moves by tens of percent from
    // run to run, so the figure compared is the p99 of the three runs' periods pooled.
    let mut pooled = Vec::new();
    for hz in [250.0, 1000.0] {
        let (mut alone, mut watched) = (Vec::new(), Vec::new());
        for _ in 0..3 {
            alone.extend(measure(hz, false));
            watched.extend(measure(hz, true));
        }
        pooled.push((hz, quantiles(alone).1, quantiles(watched).1));
    }
    for (hz, alone, watched) in pooled {
        println!(
            "{hz:.0} Hz, three runs pooled: p99 jitter {alone:.0} µs without a view, {watched:.0} µs with a stalled viewer: {:.2}x",
            watched / alone
        );
    }
}

/// CPU time of this process so far \[s\].
fn cpu_s() -> f64 {
    let mut u: libc::rusage = unsafe { std::mem::zeroed() };
    unsafe { libc::getrusage(libc::RUSAGE_SELF, &mut u) };
    let t = |v: libc::timeval| v.tv_sec as f64 + v.tv_usec as f64 * 1e-6;
    t(u.ru_utime) + t(u.ru_stime)
}

fn quantiles(mut v: Vec<f64>) -> (f64, f64, f64) {
    v.sort_by(f64::total_cmp);
    let q = |p: f64| v[((v.len() - 1) as f64 * p).round() as usize];
    (q(0.5), q(0.99), *v.last().unwrap())
}

/// One run at `hz`, with a view and a stalled client when `viewed`; prints its row and gives
/// its periods' jitter \[µs\].
fn measure(hz: f64, viewed: bool) -> Vec<f64> {
    let mut sim = Command::new(env!("CARGO_BIN_EXE_haptimap"))
        .args(["sim-robot", "-q", "--duration", "40", "--rate", &hz.to_string()])
        .spawn()
        .expect("sim-robot starts");
    let bus = DdsBus::new(0, "bench").expect("DDS starts");
    let live = LiveParams { rate_hz: hz, ..LiveParams::default() };
    let mut robot = LiveRobot::new(Box::new(bus), Box::new(WallClock::new()), live, Tool::default()).unwrap();
    let mut task =
        LiveTask::new(ControlParams { method: Method::M1, rate_hz: hz, ..ControlParams::default() }, 1.0);
    task.max_time = 10.0;
    let (streams, tare, contact) = run::prepare(&mut robot, &task).expect("the served robot answers");
    let dir = tempfile::tempdir().unwrap();
    let view = viewed.then(|| View::start("127.0.0.1:0", "bench").expect("the view starts"));
    let header = RunHeader {
        metadata: Default::default(),
        tool: Tool::default(),
        outlines: Vec::new(),
        start: "bench".into(),
    };
    let log = McapLog::create_tapped(&dir.path().join("live.mcap"), &header, view.as_ref().map(|v| v.tap()))
        .expect("the log starts");
    let client = view.as_ref().map(|v| stall::stalled_client(v.addr()));
    let rec =
        Recorder::for_tool(&Tool::default(), Plane::Xz, MapParams::default(), Some(Box::new(log)), None);
    // As `haptimap live` runs it: the mapper and the log on a thread beside the loop.
    let mut beside = haptimap::record::threaded::Threaded::new(rec, "haptimap-record");
    robot.keep_timings();
    let (cpu0, wall0) = (cpu_s(), std::time::Instant::now());
    let done = run::explore(&mut robot, &task, streams, tare, contact, &mut [&mut beside], &mut Quiet)
        .expect("explores");
    let (_rec, recorded) = beside.into_inner();
    recorded.expect("the map and the log are made");
    let cpu = (cpu_s() - cpu0) / wall0.elapsed().as_secs_f64();
    let _ = sim.kill();
    let _ = sim.wait();
    let t = robot.timings.take().unwrap();
    let period = 1e9 / hz;
    let jitter: Vec<f64> = t.windows(2).map(|w| ((w[1].1 - w[0].1) as f64 - period).abs() * 1e-3).collect();
    let latency: Vec<f64> = t.iter().map(|(a, p)| (p - a) as f64 * 1e-3).collect();
    let (j50, j99, jmax) = quantiles(jitter.clone());
    let (l50, l99, lmax) = quantiles(latency);
    drop(client);
    if let Some(v) = view {
        let _ = v.stop();
    }
    let who = if viewed { "a view, a stalled client" } else { "no view" };
    println!(
        "| {hz:.0} Hz | {who} | {} | {j50:.0} / {j99:.0} / {jmax:.0} µs | {l50:.0} / {l99:.0} / {lmax:.0} µs | {:.1}% of a core |",
        done.outcome.cycles,
        cpu * 100.0
    );
    jitter
}
