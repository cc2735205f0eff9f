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
    /// Write haptimap.1 and one page per command (haptimap-explore.1, …) into DIR instead of
    /// printing haptimap.1.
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

/// The clap definition as the manual shows it: without the `help` subcommands (`--help` is
/// on every page), so that every page a page names is one that is written.
fn manual_command() -> clap::Command {
    fn no_help(c: clap::Command) -> clap::Command {
        c.disable_help_subcommand(true).mut_subcommands(no_help)
    }
    no_help(super::command())
}

/// The pages of `cmd` and of its subcommands, at every level: (page name, command).
fn pages(name: &str, cmd: &clap::Command, out: &mut Vec<(String, clap::Command)>) {
    out.push((name.to_string(), cmd.clone().name(name.to_string())));
    for sub in cmd.get_subcommands() {
        pages(&format!("{name}-{}", sub.get_name()), sub, out);
    }
}

/// Prints or writes the manual pages.
pub fn man(a: ManArgs) -> anyhow::Result<Status> {
    let cmd = manual_command();
    match a.out {
        None => {
            let mut buf = Vec::new();
            clap_mangen::Man::new(cmd).render(&mut buf)?;
            outln!("{}", String::from_utf8_lossy(&buf).trim_end());
        }
        Some(dir) => {
            let mut all = Vec::new();
            pages("haptimap", &cmd, &mut all);
            for (name, c) in all {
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
