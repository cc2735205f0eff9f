//! What the command line says when it is handed the wrong thing: a file of another kind is named
//! for what it is, with the command that takes it; an unknown name gets the nearest known one;
//! no message blames a flag the user did not give; help and manual pages are plain and whole.

use crate::harness::{run_in, said, stderr, tempdir};
use std::path::Path;

/// Runs `args` in `dir`, which must fail with `code`; its standard error.
fn fails(dir: &Path, args: &[&str], code: i32) -> String {
    let o = run_in(dir, args);
    assert_eq!(o.status.code(), Some(code), "{args:?}: {}", said(&o));
    stderr(&o)
}

fn has_all(text: &str, want: &[&str]) {
    for w in want {
        assert!(text.contains(w), "missing `{w}` in:\n{text}");
    }
}

/// A run's map, SVG and log in `dir/run`, and a few files of other kinds beside them.
fn files(dir: &Path) {
    let o = run_in(dir, &["explore", "--scene", "triangle", "--method", "m2", "--out", "run", "-q"]);
    assert!(o.status.success(), "{}", said(&o));
    let scene3d = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/scenes3d/tent.json");
    std::fs::copy(scene3d, dir.join("tent.json")).unwrap();
    let scene2d = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/scenes/steps.json");
    std::fs::copy(scene2d, dir.join("steps.json")).unwrap();
}

#[test]
fn a_file_of_the_wrong_kind_is_named_with_the_command_that_takes_it() {
    let d = tempdir();
    let p = d.path();
    files(p);
    // (command, file, what it is, the command that takes it)
    let cases: [(&[&str], &str, &str); 9] = [
        (
            &["export", "run/triangle-m2.mcap", "--format", "svg"],
            "an MCAP log, not a map file",
            "haptimap map run/triangle-m2.mcap",
        ),
        (
            &["map", "run/triangle-m2.json"],
            "a 2D map (haptimap.map), not a log",
            "haptimap export run/triangle-m2.json",
        ),
        (&["inspect", "run/triangle-m2.json"], "a 2D map (haptimap.map), not a log", "haptimap export"),
        (&["map", "steps.json"], "a 2D scene file, not a log", "haptimap explore --scene steps.json"),
        (
            &["explore", "--scene", "tent.json", "--out", "x"],
            "a 3D scene file (haptimap.scene3d), not a 2D scene file",
            "haptimap scan --scene tent.json",
        ),
        (
            &["scan", "--scene", "steps.json", "--out", "x"],
            "a 2D scene file, not a 3D scene file",
            "haptimap explore --scene steps.json",
        ),
        (
            &["explore", "--scene", "run/triangle-m2.json", "--out", "x"],
            "a 2D map (haptimap.map), not a 2D scene file",
            "haptimap export",
        ),
        (
            &["export", "tent.json", "--format", "svg"],
            "a 3D scene file (haptimap.scene3d), not a map file",
            "haptimap scan --scene tent.json",
        ),
        (
            &["map", "run/triangle-m2.mcap", "--truth", "run/triangle-m2.svg", "--out", "x"],
            "a picture, not a truth file or a 2D scene",
            "",
        ),
    ];
    for (args, what, command) in cases {
        let e = fails(p, args, 1);
        has_all(&e, &["this is ", what, command]);
        assert!(
            !e.contains("not UTF-8") && !e.contains("overwritten") && !e.contains("not valid JSON"),
            "{e}"
        );
    }
    // A directory of separate logs is no bag folder: said, with one to map.
    for n in ["a", "b"] {
        std::fs::copy(p.join("run/triangle-m2.mcap"), p.join(format!("run/{n}.mcap"))).unwrap();
    }
    let e = fails(p, &["map", "run", "--out", "x"], 1);
    has_all(&e, &["separate logs", "not a bag folder", "haptimap map run/"]);
}

#[test]
fn unknown_names_get_the_nearest_known_one() {
    let d = tempdir();
    let p = d.path();
    has_all(
        &fails(p, &["explore", "--scene", "stoool"], 1),
        &["unknown scene `stoool`", "did you mean `stool`?"],
    );
    has_all(&fails(p, &["scan", "--scene", "pyramd"], 1), &["did you mean `pyramid`?"]);
    // A name of the other dimension's built-ins: the command that takes it.
    has_all(
        &fails(p, &["explore", "--scene", "pyramid"], 1),
        &["`pyramid` is a 3D scene", "haptimap scan --scene pyramid"],
    );
    has_all(
        &fails(p, &["scan", "--scene", "stool"], 1),
        &["`stool` is a 2D scene", "`stool3d`", "haptimap scan --scene stool3d"],
    );
    has_all(&fails(p, &["sweep", "--scenes", "triangel", "--out", "s"], 1), &["did you mean `triangle`?"]);
    // A scene file's misspelt field and material.
    std::fs::write(
        p.join("s.json"),
        r#"{"objects": [{"polygon": [[0.1,0],[0.2,0],[0.2,0.1]], "materail": "wood"}]}"#,
    )
    .unwrap();
    has_all(
        &fails(p, &["explore", "--scene", "s.json"], 1),
        &["objects[0].materail: unknown field (did you mean `material`?)"],
    );
    std::fs::write(
        p.join("s.json"),
        r#"{"objects": [{"polygon": [[0.1,0],[0.2,0],[0.2,0.1]], "material": "wod"}]}"#,
    )
    .unwrap();
    has_all(
        &fails(p, &["explore", "--scene", "s.json"], 1),
        &["unknown material `wod` (did you mean `wood`?"],
    );
}

#[test]
fn no_message_names_a_flag_that_was_not_given() {
    let d = tempdir();
    let p = d.path();
    files(p);
    // The default output of a JSON export is the map itself: not "-o", which was not given.
    let e = fails(p, &["export", "run/triangle-m2.json", "--format", "json"], 2);
    assert!(!e.contains("invalid setting") && !e.starts_with("error: -o"), "{e}");
    has_all(&e, &["the default output", "is the input map itself", "give another with -o FILE"]);
    let e =
        fails(p, &["export", "run/triangle-m2.json", "--format", "json", "-o", "run/triangle-m2.json"], 2);
    has_all(&e, &["-o: ", "is the input map itself"]);
    // The default log over the scene file: "the log", not "--log".
    std::fs::create_dir_all(p.join("logs")).unwrap();
    std::fs::copy(p.join("steps.json"), p.join("logs/steps-m1.mcap")).unwrap();
    let e = fails(p, &["explore", "--scene", "logs/steps-m1.mcap"], 2);
    has_all(&e, &["the log: ", "is the scene file itself"]);
    assert!(!e.contains("--log"), "{e}");
    // A negative seed is a seed that cannot be, not an unknown flag.
    for cmd in ["explore", "scan", "reproduce"] {
        let e = fails(p, &[cmd, "--seed", "-1"], 2);
        has_all(&e, &["`-1` is not a seed"]);
        assert!(!e.contains("unexpected argument"), "{e}");
    }
}

#[test]
fn help_is_plain_text_and_the_manual_is_whole() {
    let d = tempdir();
    let p = d.path();
    let top = run_in(p, &["--help"]);
    let commands =
        ["explore", "export", "map", "inspect", "reproduce", "sweep", "scan", "scenes", "completions", "man"];
    for cmd in commands {
        for flag in ["--help", "-h"] {
            let o = run_in(p, &[cmd, flag]);
            assert!(o.status.success(), "{cmd} {flag}: {}", said(&o));
            let text = String::from_utf8_lossy(&o.stdout);
            for markup in ["[`", "`]", "](", "`"] {
                assert!(!text.contains(markup), "{cmd} {flag} shows `{markup}`:\n{text}");
            }
        }
    }
    assert!(String::from_utf8_lossy(&top.stdout).contains("explore"));
    // Every page a page names is written.
    let o = run_in(p, &["man", "--out", "man"]);
    assert!(o.status.success(), "{}", said(&o));
    let mut named = Vec::new();
    for e in std::fs::read_dir(p.join("man")).unwrap() {
        let text = std::fs::read_to_string(e.unwrap().path()).unwrap();
        let mut rest = text.as_str();
        while let Some(i) = rest.find("haptimap") {
            let name: String = rest[i..]
                .chars()
                .take_while(|c| c.is_ascii_alphanumeric() || *c == '-' || *c == '\\')
                .collect();
            let after = &rest[i + name.len()..];
            if after.starts_with("(1)") {
                named.push(name.replace('\\', ""));
            }
            rest = &rest[i + 8..];
        }
    }
    assert!(named.len() >= commands.len(), "the pages name the others: {named:?}");
    for n in named {
        assert!(
            p.join("man").join(format!("{n}.1")).is_file(),
            "the manual names {n}(1), which is not written"
        );
    }
}

#[test]
fn an_unfinished_run_says_it_replaced_an_earlier_runs_files() {
    let d = tempdir();
    let p = d.path();
    let o = run_in(p, &["explore", "--scene", "stool", "--out", "o", "-q"]);
    assert!(o.status.success(), "{}", said(&o));
    let o = run_in(p, &["explore", "--scene", "stool", "--out", "o", "--max-time", "2", "-q"]);
    assert_eq!(o.status.code(), Some(4), "{}", said(&o));
    has_all(&stderr(&o), &["did not reach its goal", "replaced", "o/stool-m1.json"]);
    // A first unfinished run replaces nothing, and says nothing of it.
    let o = run_in(p, &["explore", "--scene", "triangle", "--out", "o", "--max-time", "2", "-q"]);
    assert_eq!(o.status.code(), Some(4), "{}", said(&o));
    assert!(!stderr(&o).contains("replaced"), "{}", said(&o));
}
