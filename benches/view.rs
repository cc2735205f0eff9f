//! What a viewer costs the run it watches, with the worst viewer there is: a client that
//! subscribes to every channel and then reads nothing (`common/stall.rs`).
//!
//! - **A paced explore** (stool, Method 1, `--realtime 4`, with its MCAP log): the period jitter
//!   of the cycles as the pace releases them (p50, p99, max of |interval − period|), without a
//!   view, with a view and no client, and with a view and a stalled client.
//! - **A whole scan** (stool3d, 13 sweeps, 2 threads, unpaced, its view streamed): the process's
//!   peak resident memory, without a view, and with a view and a stalled client, with the
//!   messages and bytes served and those dropped. Each scan runs in a process of its own (the
//!   peak is the process's).
//!
//! `cargo bench --bench view`. The live loop's own figures with a stalled viewer are in
//! `cargo bench --bench live`.

#[path = "common/stall.rs"]
mod stall;

use haptimap::config::RunConfig;
use haptimap::control::Method;
use haptimap::explore::Quiet;
use haptimap::log::writer::McapLog;
use haptimap::record::{Record, Sink};
use haptimap::scene::builtin;
use haptimap::session::Recorder;
use haptimap::view::pace::Pace;
use haptimap::view::View;
use std::time::Instant;

const SCAN_CHILD: &str = "HAPTIMAP_BENCH_SCAN";

fn main() {
    if let Ok(how) = std::env::var(SCAN_CHILD) {
        scan_child(&how);
        return;
    }
    let factor = 4.0;
    println!(
        "paced explore (stool, Method 1, --realtime {factor}, MCAP log): period jitter of the paced cycles"
    );
    println!("| viewer | cycles | period jitter p50 / p99 / max |");
    println!("| --- | --- | --- |");
    let mut p99 = Vec::new();
    for how in ["no view", "view, no client", "view, a stalled client"] {
        let (cycles, (j50, j99, jmax)) = paced_explore(factor, how);
        println!("| {how} | {cycles} | {j50:.0} / {j99:.0} / {jmax:.0} µs |");
        p99.push(j99);
    }
    println!("p99 with a stalled client / without a view: {:.2}x", p99[2] / p99[0]);
    println!();
    println!("scan (stool3d, 13 sweeps, --jobs 2, unpaced): peak resident memory of the process");
    println!("| viewer | peak RSS | messages served | bytes served | dropped by the server | reached the client's queue | dropped from it |");
    println!("| --- | --- | --- | --- | --- | --- | --- |");
    for how in ["none", "idle", "stalled"] {
        let me = std::env::current_exe().expect("the benchmark's path");
        let o = std::process::Command::new(me).env(SCAN_CHILD, how).output().expect("the child runs");
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        print!("{}", String::from_utf8_lossy(&o.stdout));
    }
}

/// Notes when each cycle passes it.
struct Stamps(Vec<Instant>);

impl Sink for Stamps {
    fn record(&mut self, _rec: &Record) -> haptimap::Result<()> {
        self.0.push(Instant::now());
        Ok(())
    }
}

fn quantiles(mut v: Vec<f64>) -> (f64, f64, f64) {
    v.sort_by(f64::total_cmp);
    let q = |p: f64| v[((v.len() - 1) as f64 * p).round() as usize];
    (q(0.5), q(0.99), *v.last().unwrap())
}

fn paced_explore(factor: f64, how: &str) -> (usize, (f64, f64, f64)) {
    let cfg = RunConfig::new(builtin::stool(), Method::M1);
    let params = cfg.map_params();
    let dir = tempfile::tempdir().unwrap();
    let view = (how != "no view").then(|| View::start("127.0.0.1:0", "bench").expect("the view starts"));
    let log = McapLog::create_tapped(
        &dir.path().join("run.mcap"),
        &cfg.log_header(&params),
        view.as_ref().map(|v| v.tap()),
    )
    .unwrap();
    let client =
        (how == "view, a stalled client").then(|| stall::stalled_client(view.as_ref().unwrap().addr()));
    let rec = Recorder::new(&cfg, params, Some(Box::new(log)), None);
    let mut pace = Pace::new(factor);
    let mut stamps = Stamps(Vec::with_capacity(10_000));
    let run = rec.explore(&cfg, &mut [&mut pace, &mut stamps], &mut Quiet).expect("explores");
    drop(run);
    drop(client);
    if let Some(v) = view {
        let _ = v.stop();
    }
    let period = cfg.control.dt() / factor * 1e6;
    let jitter: Vec<f64> =
        stamps.0.windows(2).map(|w| ((w[1] - w[0]).as_secs_f64() * 1e6 - period).abs()).collect();
    (stamps.0.len(), quantiles(jitter))
}

/// The peak resident memory of this process \[MiB\].
fn peak_rss_mib() -> f64 {
    let status = std::fs::read_to_string("/proc/self/status").unwrap_or_default();
    let kb: f64 = status
        .lines()
        .find_map(|l| l.strip_prefix("VmHWM:"))
        .and_then(|v| v.trim().trim_end_matches("kB").trim().parse().ok())
        .unwrap_or(f64::NAN);
    kb / 1024.0
}

/// One scan, in this (child) process, with a stalled viewer or none; prints its table row.
fn scan_child(how: &str) {
    use haptimap::scan::{self, ScanConfig, ScanMonitor, SweepRun};
    struct Feed(Option<scan::stream::Streamer>);
    impl ScanMonitor for Feed {
        fn sweep_done(&self, k: usize, run: &SweepRun) {
            if let Some(s) = &self.0 {
                s.sweep_done(k, run);
            }
        }
    }
    let scene = haptimap::scene3d::resolve3d("stool3d").unwrap();
    let settings = haptimap::config::RunSettings::default();
    let cfg = ScanConfig::new(scene, &settings, haptimap::robot::ToolShape::Ball, None).unwrap();
    let view = (how != "none").then(|| View::start("127.0.0.1:0", "bench").unwrap());
    let feed = Feed(view.as_ref().map(|v| scan::stream::Streamer::start(&cfg, v.tap()).unwrap()));
    let client = view.as_ref().filter(|_| how == "stalled").map(|v| stall::stalled_client(v.addr()));
    let mut feed = feed;
    let run = scan::scan(&cfg, 2, true, &feed).unwrap();
    if let Some(s) = feed.0.take() {
        s.end(&run).unwrap();
    }
    let counts = view.map(View::stop);
    let peak = peak_rss_mib();
    drop(client);
    let who = match how {
        "stalled" => "view, a stalled client",
        "idle" => "view, no client",
        _ => "no view",
    };
    let c = counts.unwrap_or(haptimap::view::Counts {
        sent: 0,
        sent_bytes: 0,
        clients: 0,
        received: 0,
        server_dropped: 0,
        dropped: 0,
        slow_clients: 0,
        cut: 0,
    });
    println!(
        "| {who} | {peak:.0} MiB | {} | {:.0} MiB | {} | {} | {} |",
        c.sent,
        c.sent_bytes as f64 / 1048576.0,
        c.server_dropped,
        c.received,
        c.dropped
    );
}
