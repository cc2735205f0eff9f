//! Replays a haptimap log through the `Robot` interface: a replay robot plays the log's
//! observations back to a fresh controller of the log's own configuration, and the commands it
//! answers are compared with the ones recorded online. The worked example of a second `Robot`
//! that is not a simulator (README, "On a real robot").
//!
//! ```text
//! cargo run --release -- explore --scene stool --method m1
//! cargo run --release --example replay -- logs/stool-m1.mcap
//! ```

use std::process::ExitCode;

fn main() -> ExitCode {
    let Some(path) = std::env::args_os().nth(1) else {
        eprintln!("usage: replay LOG.mcap (a log `haptimap explore` wrote)");
        return ExitCode::from(2);
    };
    match haptimap::session::replay::compare(path.as_ref()) {
        Ok(c) => {
            println!(
                "{} cycles recorded, {} replayed ({}); largest difference: set-point {:e} m, force {:e} N",
                c.recorded,
                c.replayed,
                c.outcome.stop.abort_reason().unwrap_or_else(|| "reached the goal".into()),
                c.max_setpoint_error,
                c.max_force_error
            );
            if c.recorded == c.replayed && c.max_setpoint_error == 0.0 && c.max_force_error == 0.0 {
                println!("the replayed controller commands exactly what was recorded");
                ExitCode::SUCCESS
            } else {
                ExitCode::from(3)
            }
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(1)
        }
    }
}
