//! `haptimap inspect`: what an MCAP log holds — profile, channels with their schema, encoding,
//! message count, rate and duration, the run's metadata — and whether it is damaged.

use super::Status;
use haptimap::log::reader::{self, Event};
use std::collections::BTreeMap;
use std::path::PathBuf;

/// Arguments of `haptimap inspect`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The log.
    #[arg(value_name = "LOG.mcap")]
    log: PathBuf,
}

#[derive(Default)]
struct ChannelStats {
    topic: String,
    schema: String,
    schema_encoding: String,
    encoding: String,
    count: u64,
    first: Option<u64>,
    last: Option<u64>,
}

/// Runs the command.
pub fn run(a: Args) -> anyhow::Result<Status> {
    let mut channels: BTreeMap<u16, ChannelStats> = BTreeMap::new();
    let mut metadata: Vec<(String, BTreeMap<String, String>)> = Vec::new();
    let report = reader::read(&a.log, |ev| match ev {
        Event::Channel(c) => {
            let e = channels.entry(c.id).or_default();
            e.topic = c.topic.clone();
            e.encoding = c.message_encoding.clone();
            if let Some(s) = &c.schema {
                e.schema = s.name.clone();
                e.schema_encoding = s.encoding.clone();
            }
        }
        Event::Message { channel, log_time, .. } => {
            let e = channels.entry(channel.id).or_default();
            e.count += 1;
            e.first.get_or_insert(log_time);
            e.last = Some(log_time);
        }
        Event::Metadata { name, values } => metadata.push((name.to_string(), values.clone())),
    })?;
    println!(
        "{}: {} bytes, profile `{}`, library `{}`",
        a.log.display(),
        report.file_bytes,
        report.profile,
        report.library
    );
    println!(
        "  {} messages in {} chunks{}",
        report.messages,
        report.chunks,
        match report.summary_messages {
            Some(n) => format!(" (the summary counts {n})"),
            None => " (no summary)".to_string(),
        }
    );
    println!("  channels:");
    println!(
        "    {:<22} {:<36} {:<16} {:>9} {:>9} {:>10}",
        "topic", "schema", "encoding", "messages", "rate Hz", "duration s"
    );
    for c in channels.values() {
        let dur = match (c.first, c.last) {
            (Some(f), Some(l)) => (l.saturating_sub(f)) as f64 * 1e-9,
            _ => 0.0,
        };
        let rate = if dur > 0.0 { (c.count.saturating_sub(1)) as f64 / dur } else { 0.0 };
        println!(
            "    {:<22} {:<36} {:<16} {:>9} {:>9.1} {:>10.3}",
            c.topic,
            c.schema,
            format!("{}/{}", c.encoding, c.schema_encoding),
            c.count,
            rate,
            dur
        );
    }
    for (name, values) in &metadata {
        println!("  metadata `{name}`:");
        for (k, v) in values {
            if k == "config" || v.len() > 120 {
                println!("    {k}: ({} bytes of JSON)", v.len());
            } else {
                println!("    {k}: {v}");
            }
        }
    }
    if report.is_clean() {
        println!("  no damage found");
        Ok(Status::Ok)
    } else {
        println!(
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
            println!("    {w}");
        }
        Ok(Status::DataLost)
    }
}
