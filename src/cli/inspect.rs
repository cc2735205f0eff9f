//! `haptimap inspect`: what an MCAP log holds — profile, channels with their schema, encoding,
//! message count, rate and duration, the run's metadata — and whether it is damaged.

use super::Status;
use std::path::PathBuf;

/// Arguments of `haptimap inspect`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The log.
    #[arg(value_name = "LOG.mcap")]
    log: PathBuf,
    /// The largest MCAP chunk read, compressed or not (MiB, 1 to 4096; default 16).
    #[arg(long, value_name = "MIB", value_parser = super::args::chunk_mib)]
    max_chunk_mib: Option<u64>,
}

/// Runs the command.
pub fn run(a: Args) -> anyhow::Result<Status> {
    let opts = haptimap::log::reader::ReadOptions {
        max_chunk: a.max_chunk_mib.unwrap_or(haptimap::log::reader::DEFAULT_MAX_CHUNK),
    };
    let inv = haptimap::log::inspect::inventory(&a.log, &opts)?;
    let report = &inv.report;
    outln!(
        "{}: {} bytes, profile `{}`, library `{}`",
        a.log.display(),
        report.file_bytes,
        report.profile,
        report.library
    );
    outln!(
        "  {} messages in {} chunks{}",
        report.messages,
        report.chunks,
        match report.summary_messages {
            Some(n) => format!(" (the summary counts {n})"),
            None => " (no summary)".to_string(),
        }
    );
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
    if report.is_clean() {
        outln!("  no damage found");
        Ok(Status::Ok)
    } else {
        outln!(
            "  DAMAGED: {} chunks skipped, {} messages lost, {} bytes not readable{}{}",
            report.chunks_skipped,
            report.messages_lost,
            report.bytes_lost,
            report.truncated_at.map(|t| format!(", cut at byte {t}")).unwrap_or_default(),
            if report.unknown_channel > 0 {
                format!(", {} messages on undeclared channels", report.unknown_channel)
            } else {
                String::new()
            }
        );
        for w in &report.warnings {
            outln!("    {w}");
        }
        Ok(Status::DataLost)
    }
}
