//! The house has no back-arrows: read from the source's own `use` lines and paths, a module
//! imports only modules below it in the crate tour's order (`src/lib.rs`), and the rules the
//! design names hold — `map` imports nothing from `scene` or `sim`, `sim` nothing from
//! `control`, `explore` nothing from `log`. Tests inside a module (`mod tests`) and comments do
//! not count.

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

/// The modules from the bottom up; a module may import those in earlier layers only.
const LAYERS: &[&[&str]] = &[
    &["error"],
    &["math", "output", "input"],
    &["geometry"],
    &["robot"],
    &["map"],
    &["scene", "control", "map3d"],
    &["sim", "scene3d"],
    &["config", "sim3d"],
    &["explore"],
    &["eval", "plot"],
    &["export"],
    &["log", "export3d"],
    &["session", "plot3d"],
    &["reproduce", "sweep", "scan"],
];

/// The top-level module each module of `src/` imports, by name.
fn imports() -> BTreeMap<String, BTreeSet<String>> {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut out: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    let mut stack = vec![src.clone()];
    while let Some(dir) = stack.pop() {
        for e in std::fs::read_dir(&dir).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
                continue;
            }
            if p.extension().and_then(|x| x.to_str()) != Some("rs") {
                continue;
            }
            let rel = p.strip_prefix(&src).unwrap();
            let top = rel.components().next().unwrap().as_os_str().to_str().unwrap().trim_end_matches(".rs");
            if matches!(top, "lib" | "main" | "cli") {
                continue;
            }
            let text = std::fs::read_to_string(&p).unwrap();
            let code = match text.find("#[cfg(test)]\nmod tests") {
                Some(i) => &text[..i],
                None => &text[..],
            };
            let entry = out.entry(top.to_string()).or_default();
            for line in code.lines() {
                let line = match line.find("//") {
                    Some(i) => &line[..i],
                    None => line,
                };
                let mut rest = line;
                while let Some(i) = rest.find("crate::") {
                    rest = &rest[i + "crate::".len()..];
                    let name: String =
                        rest.chars().take_while(|c| c.is_ascii_alphanumeric() || *c == '_').collect();
                    // `crate::Result` and `crate::Error` are the root's re-exports of `error`.
                    let name =
                        if matches!(name.as_str(), "Result" | "Error") { "error".to_string() } else { name };
                    if name != top && !name.is_empty() {
                        entry.insert(name);
                    }
                }
            }
        }
    }
    out
}

fn layer(name: &str) -> usize {
    LAYERS.iter().position(|l| l.contains(&name)).unwrap_or_else(|| panic!("module `{name}` has no layer"))
}

#[test]
fn every_module_imports_only_the_layers_below_it() {
    let mut wrong = Vec::new();
    for (module, used) in imports() {
        for u in &used {
            if layer(u) >= layer(&module) {
                wrong.push(format!("{module} imports {u}"));
            }
        }
    }
    assert!(wrong.is_empty(), "upward or sideways imports: {wrong:?}");
}

#[test]
fn the_rules_the_design_names() {
    let g = imports();
    let uses = |a: &str, b: &str| g.get(a).is_some_and(|s| s.contains(b));
    assert!(!uses("map", "scene") && !uses("map", "sim"), "map: {:?}", g["map"]);
    assert!(!uses("sim", "control"), "sim: {:?}", g["sim"]);
    assert!(!(uses("explore", "log") && uses("log", "explore")), "explore and log import each other");
    assert!(!uses("explore", "log"), "explore: {:?}", g["explore"]);
    assert!(!uses("control", "sim") && !uses("control", "scene"), "control: {:?}", g["control"]);
    assert!(!uses("robot", "sim") && !uses("robot", "control"), "robot: {:?}", g["robot"]);
    // The scan above sees these modules at all (a reader that found nothing would pass).
    assert!(uses("explore", "robot") && uses("log", "explore") && uses("sim", "robot"), "{g:?}");
}
