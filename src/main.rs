//! The `haptimap` command line: parse, run, pick the exit code. Everything else is in `cli`.

mod cli;

fn main() -> std::process::ExitCode {
    cli::main()
}
