//! `haptimap completions SHELL` and `haptimap man`: the shell completion scripts and the manual
//! pages, made from the clap definition so that they never disagree with `--help`.

use super::Status;
use anyhow::Context;
use std::path::PathBuf;

/// Arguments of `haptimap completions`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The shell.
    #[arg(value_enum)]
    shell: clap_complete::Shell,
}

/// Arguments of `haptimap man`.
#[derive(Debug, clap::Args)]
pub struct ManArgs {
    /// Write `haptimap.1` and one page per command (`haptimap-explore.1`, …) into DIR instead of
    /// printing `haptimap.1`.
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
}

/// Prints the completion script.
pub fn run(a: Args) -> anyhow::Result<Status> {
    let mut cmd = super::command();
    let mut buf = Vec::new();
    clap_complete::generate(a.shell, &mut cmd, "haptimap", &mut buf);
    outln!("{}", String::from_utf8_lossy(&buf).trim_end());
    Ok(Status::Ok)
}

/// Prints or writes the manual pages.
pub fn man(a: ManArgs) -> anyhow::Result<Status> {
    let cmd = super::command();
    match a.out {
        None => {
            let mut buf = Vec::new();
            clap_mangen::Man::new(cmd).render(&mut buf)?;
            outln!("{}", String::from_utf8_lossy(&buf).trim_end());
        }
        Some(dir) => {
            let mut pages = vec![("haptimap".to_string(), cmd.clone())];
            for sub in cmd.get_subcommands() {
                pages.push((
                    format!("haptimap-{}", sub.get_name()),
                    sub.clone().name(format!("haptimap-{}", sub.get_name())),
                ));
            }
            for (name, c) in pages {
                let mut buf = Vec::new();
                clap_mangen::Man::new(c).render(&mut buf)?;
                let path = dir.join(format!("{name}.1"));
                haptimap::output::write_atomic(&path, &buf)
                    .with_context(|| format!("writing {}", path.display()))?;
                outln!("wrote {}", path.display());
            }
        }
    }
    Ok(Status::Ok)
}
