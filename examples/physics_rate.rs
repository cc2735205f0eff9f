//! How the physics rate changes a run: every built-in scene × Method 1 and 2 × no and realistic
//! noise × 0.02 and 0.125 m/s, at the default 10 kHz and at each rate given, with the figures
//! Table I reports (peak and RMS force error, Hausdorff distance, corners) and the wall time.
//!
//! `cargo run --release --example physics_rate -- 5000` (rates in Hz; default 5000). Prints a
//! Markdown table: one row per run and rate.

use haptimap::config::RunSettings;
use haptimap::control::Method;
use haptimap::explore::Quiet;
use haptimap::session::Recorder;
use haptimap::sim::NoisePreset;
use std::time::Instant;

fn main() -> haptimap::Result<()> {
    let mut rates: Vec<f64> = std::env::args().skip(1).map(|a| a.parse().expect("a rate in Hz")).collect();
    if rates.is_empty() {
        rates.push(5000.0);
    }
    rates.insert(0, 10_000.0);
    println!("| scene | method | noise | speed | physics | completed | peak force N | RMS error N | Hausdorff mm | corners matched/found/true | wall ms |");
    println!("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |");
    for scene in ["stool", "triangle", "box"] {
        for method in Method::ALL {
            for noise in [NoisePreset::None, NoisePreset::Realistic] {
                for speed in [0.02, 0.125] {
                    let settings = RunSettings { method, noise, speed, ..Default::default() };
                    for &hz in &rates {
                        let mut cfg = settings.config(haptimap::scene::resolve(scene)?)?;
                        cfg.sim.physics_hz = hz;
                        let wall = Instant::now();
                        let run = Recorder::new(&cfg, cfg.map_params(), None, None).explore(
                            &cfg,
                            &mut [],
                            &mut Quiet,
                        )?;
                        let wall = wall.elapsed().as_secs_f64() * 1e3;
                        let (f, m) = (&run.outcome.force, &run.metrics);
                        println!(
                            "| {scene} | {} | {} | {speed} | {} kHz | {} | {:.3} | {:.4} | {:.3} | {}/{}/{} | {wall:.0} |",
                            method.as_str(),
                            noise.as_str(),
                            hz / 1000.0,
                            run.outcome.completed,
                            f.max_n,
                            f.rms_error_n,
                            m.hausdorff_mm,
                            m.corners_matched,
                            m.corners_found,
                            m.corners_true
                        );
                    }
                }
            }
        }
    }
    Ok(())
}
