//! `haptimap inspect`: what an MCAP log or a rosbag2 bag folder holds — profile, channels with
//! their schema, encoding, message count, rate and duration (a folder's split files counted
//! together, by topic), the run's metadata — and whether it is damaged.

use super::Status;
use std::path::PathBuf;

/// Arguments of `haptimap inspect`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The log: an MCAP file, or a rosbag2 bag folder.
    #[arg(value_name = "LOG")]
    log: PathBuf,
    /// The largest MCAP chunk read, compressed or not (MiB, 1 to 4096; default 16).
    #[arg(long, value_name = "MIB", value_parser = super::args::chunk_mib, allow_negative_numbers = true)]
    max_chunk_mib: Option<u64>,
}

/// Runs the command.
pub fn run(a: Args) -> anyhow::Result<Status> {
    super::map::expect_log(&a.log)?;
    let opts = haptimap::log::reader::ReadOptions {
        max_chunk: a.max_chunk_mib.unwrap_or(haptimap::log::reader::DEFAULT_MAX_CHUNK),
    };
    let inv = haptimap::log::inspect::inventory(&a.log, &opts)?;
    let report = &inv.report;
    let named = |s: &str| if s.is_empty() { "(none)".to_string() } else { format!("`{s}`") };
    outln!(
        "{}: {} bytes, profile {}, library {}",
        a.log.display(),
        report.file_bytes,
        named(&report.profile),
        named(&report.library)
    );
    outln!(
        "  {} messages in {} chunks{}",
        report.messages,
        report.chunks,
        match report.summary_messages {
            Some(n) => format!(" (the summary counts {n})"),
            None if report.has_summary => " (the summary has no statistics)".to_string(),
            None if report.summary_damaged => " (its summary is damaged: not used)".to_string(),
            None if report.streamed => " (read as a stream: no summary)".to_string(),
            None => " (no summary)".to_string(),
        }
    );
    if let Some(f) = &inv.folder {
        let m = f.metadata.as_ref();
        outln!(
            "  bag folder: {} file{}{}{}",
            f.files.len(),
            if f.files.len() == 1 { "" } else { "s" },
            m.and_then(|m| m.storage.as_deref()).map(|s| format!(", storage `{s}`")).unwrap_or_default(),
            m.and_then(|m| m.ros_distro.as_deref()).map(|s| format!(", ROS `{s}`")).unwrap_or_default()
        );
        for p in &f.files {
            outln!("    {}", p.display());
        }
        for p in &f.missing {
            outln!("    {} (MISSING)", p.display());
        }
        if let Some(n) = m.and_then(|m| m.message_count) {
            outln!("  metadata.yaml counts {n} messages");
        }
    }
    outln!("  channels:");
    outln!(
        "    {:<22} {:<36} {:<16} {:>9} {:>9} {:>10}",
        "topic",
        "schema",
        "encoding",
        "messages",
        "rate Hz",
        "duration s"
    );
    for c in inv.channels.values() {
        let (dur, rate) = (c.duration(), c.rate());
        outln!(
            "    {:<22} {:<36} {:<16} {:>9} {:>9.1} {:>10.3}",
            c.topic,
            c.schema,
            format!("{}/{}", c.encoding, c.schema_encoding),
            c.count,
            rate,
            dur
        );
    }
    for (name, values) in &inv.metadata {
        outln!("  metadata `{name}`:");
        for (k, v) in values {
            if k == "config" || v.len() > 120 {
                outln!("    {k}: ({} bytes of JSON)", v.len());
            } else {
                outln!("    {k}: {v}");
            }
        }
    }
    if let Some(n) = haptimap::log::report::unknown_records_said(report) {
        outln!("  {n}");
    }
    if report.is_clean() {
        outln!("  no damage found");
        Ok(Status::Ok)
    } else {
        // What was lost, then each warning once (the first is not repeated in the summary line).
        let parts = haptimap::log::report::damage_parts(report);
        outln!(
            "  DAMAGED: {}",
            if parts.is_empty() { "the log is damaged".into() } else { parts.join(", ") }
        );
        for w in &report.warnings {
            outln!("    {w}");
        }
        Ok(Status::DataLost)
    }
}
