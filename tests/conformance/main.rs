//! The conformance suite, one binary: haptimap's outputs read by independent tools, in Python —
//! every kind of map validated against the shipped JSON Schemas by the reference validator
//! (`schema`), haptimap's logs and bags read by the official MCAP reader, rosbags and mcap_ros2
//! (`reader`), MCAP files of other writers mapped as they meant them (`writers`), the exports
//! opened by ezdxf, trimesh, Pillow and CairoSVG (`exports`). The maps and logs are made as the
//! default suite makes them, by the helpers both share (`tests/common`).
//!
//! Run with `cargo test --release --locked --test conformance`. It needs
//! `python3` with the checkers (`checkers::PIP_INSTALL`, and the cairo library): when they are
//! missing the suite fails before any test runs, saying which and how to install them; it never
//! installs anything (`tests/README.md`).

// Shared with the default suite (what one suite does not use is not dead).
#[allow(dead_code)]
#[path = "../common/bags.rs"]
mod bags;
#[allow(dead_code)]
#[path = "../common/harness.rs"]
mod harness;
#[allow(dead_code)]
#[path = "../common/logs.rs"]
mod logs;
#[allow(dead_code)]
#[path = "../common/maps.rs"]
mod maps;
#[allow(dead_code)]
#[path = "../common/runs.rs"]
mod runs;
#[allow(dead_code)]
#[path = "../common/streams.rs"]
mod streams;

mod checkers;
mod exports;
mod live;
mod netns;
mod reader;
mod schema;
mod view;
mod writers;

/// Runs before the test harness's `main` (glibc calls the functions of `.init_array` with `argc`,
/// `argv` and `envp`): when the checkers are missing, says so once, with the command that
/// installs them, and fails the whole suite (exit 1) before any test runs. Listing the tests
/// (`--list`) needs no checkers. (Each test asks again through `checkers::python`, which panics
/// with the same message, where this does not run.)
#[cfg(target_os = "linux")]
#[used]
#[link_section = ".init_array"]
static CHECK_THE_CHECKERS: extern "C" fn(
    libc::c_int,
    *const *const libc::c_char,
    *const *const libc::c_char,
) = check_the_checkers;

#[cfg(target_os = "linux")]
extern "C" fn check_the_checkers(
    argc: libc::c_int,
    argv: *const *const libc::c_char,
    _: *const *const libc::c_char,
) {
    let listing = (1..argc as usize).any(|k| {
        // SAFETY: glibc passes the process's `argc` and `argv`: `argc` valid C strings.
        let arg = unsafe { std::ffi::CStr::from_ptr(*argv.add(k)) }.to_bytes();
        matches!(arg, b"--list" | b"--help" | b"-h")
    });
    if listing {
        return;
    }
    if let Err(message) = checkers::availability() {
        eprintln!("\n{message}\n");
        std::process::exit(1);
    }
}
