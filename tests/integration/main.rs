//! Integration tests, one binary: explorations end to end, controller behaviour through the
//! public API, and the command line (exit codes, files, determinism).

mod cli;
mod control;
mod explore;
mod harness;
mod map;
