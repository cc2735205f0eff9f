//! The house has no back-arrows. Read from the source itself (its `use` trees and paths, with
//! comments, strings and `#[cfg(test)]` modules left out):
//! - a module imports only modules below it in the crate tour's order (`src/lib.rs`);
//! - the rules the design names hold: `log` imports nothing of `explore`, `control`, `session`
//!   or `config` (a log is written and read without knowing who ran); `explore` names no
//!   simulator, scene or configuration; `map` nothing of `scene` or `sim`; `control` nothing of
//!   `sim` or `scene`; `robot` nothing of `sim` or `control`;
//! - inside a folder, the files import each other without cycles;
//! - no source file is over 800 lines, no function over 100.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// The longest source file \[lines\].
const MAX_FILE_LINES: usize = 800;
/// The longest function \[lines, from `fn` to its closing brace\].
const MAX_FN_LINES: usize = 100;

/// The modules from the bottom up; a module may import those in earlier layers only.
const LAYERS: &[&[&str]] = &[
    &["error"],
    &["math", "output", "input"],
    &["geometry"],
    &["robot"],
    &["record"],
    &["map"],
    &["scene", "control", "map3d"],
    &["sim", "scene3d"],
    &["sim3d"],
    &["log"],
    &["ingest"],
    &["explore"],
    &["config"],
    &["eval", "plot"],
    &["export"],
    &["export3d"],
    &["session", "plot3d", "view"],
    &["reproduce", "sweep", "scan", "live"],
];

/// A source file: its module path (`["log", "reader"]`) and its text with comments, string and
/// character literals blanked (newlines kept), and its test modules cut out.
struct Source {
    path: PathBuf,
    module: Vec<String>,
    /// Whether it is a folder's `mod.rs`.
    is_dir_mod: bool,
    /// The whole text, blanked (for the size checks).
    blanked: String,
    /// The text without its `#[cfg(test)]` modules (for the imports).
    code: String,
}

fn sources() -> Vec<Source> {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut out = Vec::new();
    let mut stack = vec![src.clone()];
    while let Some(dir) = stack.pop() {
        for e in std::fs::read_dir(&dir).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else if p.extension().and_then(|x| x.to_str()) == Some("rs") {
                let rel = p.strip_prefix(&src).unwrap();
                let mut module: Vec<String> = rel
                    .components()
                    .map(|c| c.as_os_str().to_str().unwrap().trim_end_matches(".rs").into())
                    .collect();
                let is_dir_mod = module.last().is_some_and(|m| m == "mod");
                if is_dir_mod || module == ["lib"] || module == ["main"] {
                    module.pop();
                }
                let text = std::fs::read_to_string(&p).unwrap();
                let blanked = blank(&text);
                let code = cut_test_modules(&blanked);
                out.push(Source { path: p, module, is_dir_mod, blanked, code });
            }
        }
    }
    out.sort_by(|a, b| a.path.cmp(&b.path));
    out
}

/// `text` with comments, strings and character literals replaced by spaces (newlines kept).
fn blank(text: &str) -> String {
    let c: Vec<char> = text.chars().collect();
    let mut out = String::with_capacity(text.len());
    let mut i = 0;
    let keep = |ch: char| if ch == '\n' { '\n' } else { ' ' };
    while i < c.len() {
        let next = c.get(i + 1).copied();
        if c[i] == '/' && next == Some('/') {
            while i < c.len() && c[i] != '\n' {
                out.push(' ');
                i += 1;
            }
        } else if c[i] == '/' && next == Some('*') {
            let mut depth = 0;
            while i < c.len() {
                if c[i] == '/' && c.get(i + 1) == Some(&'*') {
                    depth += 1;
                    out.push_str("  ");
                    i += 2;
                } else if c[i] == '*' && c.get(i + 1) == Some(&'/') {
                    depth -= 1;
                    out.push_str("  ");
                    i += 2;
                    if depth == 0 {
                        break;
                    }
                } else {
                    out.push(keep(c[i]));
                    i += 1;
                }
            }
        } else if c[i] == 'r' && (next == Some('#') || next == Some('"')) && !ident_before(&c, i) {
            // A raw string r#"…"#, with as many #s closing as opening.
            let mut j = i + 1;
            while c.get(j) == Some(&'#') {
                j += 1;
            }
            if c.get(j) != Some(&'"') {
                out.push(c[i]);
                i += 1;
                continue;
            }
            let hashes = j - i - 1;
            out.push('"');
            (i..j).skip(1).for_each(|_| out.push(' '));
            i = j + 1;
            while i < c.len() {
                if c[i] == '"' && (0..hashes).all(|k| c.get(i + 1 + k) == Some(&'#')) {
                    out.push('"');
                    (0..hashes).for_each(|_| out.push(' '));
                    i += 1 + hashes;
                    break;
                }
                out.push(keep(c[i]));
                i += 1;
            }
        } else if c[i] == '"' {
            out.push('"');
            i += 1;
            while i < c.len() && c[i] != '"' {
                if c[i] == '\\' {
                    out.push(' ');
                    i += 1;
                }
                if i < c.len() {
                    out.push(keep(c[i]));
                    i += 1;
                }
            }
            out.push('"');
            i += 1;
        } else if c[i] == '\'' && is_char_literal(&c, i) {
            out.push('\'');
            i += 1;
            while i < c.len() && c[i] != '\'' {
                if c[i] == '\\' {
                    out.push(' ');
                    i += 1;
                }
                out.push(' ');
                i += 1;
            }
            out.push('\'');
            i += 1;
        } else {
            out.push(c[i]);
            i += 1;
        }
    }
    out
}

fn ident_before(c: &[char], i: usize) -> bool {
    i > 0 && (c[i - 1].is_alphanumeric() || c[i - 1] == '_')
}

/// Whether the `'` at `i` opens a character literal (`'a'`, `'\n'`, `'\''`), not a lifetime.
fn is_char_literal(c: &[char], i: usize) -> bool {
    matches!((c.get(i + 1), c.get(i + 2)), (Some('\\'), _) | (Some(_), Some('\'')))
}

/// The blanked text without its `#[cfg(test)]` modules (`#[cfg(test)] mod name { … }`).
fn cut_test_modules(blanked: &str) -> String {
    let mut out = blanked.to_string();
    let mut from = 0;
    while let Some(k) = out[from..].find("#[cfg(test)]") {
        let at = from + k;
        let rest = &out[at + "#[cfg(test)]".len()..];
        let trimmed = rest.trim_start();
        if !(trimmed.starts_with("mod ") || trimmed.starts_with("pub mod ")) {
            from = at + 1;
            continue;
        }
        let Some(open) = out[at..].find(['{', ';']).map(|o| at + o) else { break };
        if out.as_bytes()[open] == b';' {
            // `#[cfg(test)] mod tests;`: the file it names is a test module too (see `is_test_file`).
            from = open;
            continue;
        }
        let end = matching_brace(&out, open);
        let blank: String = out[at..=end].chars().map(|ch| if ch == '\n' { '\n' } else { ' ' }).collect();
        out.replace_range(at..=end, &blank);
        from = end;
    }
    out
}

/// The byte index of the `}` that closes the `{` at `open`.
fn matching_brace(text: &str, open: usize) -> usize {
    let mut depth = 0usize;
    for (i, b) in text.bytes().enumerate().skip(open) {
        match b {
            b'{' => depth += 1,
            b'}' => {
                depth -= 1;
                if depth == 0 {
                    return i;
                }
            }
            _ => {}
        }
    }
    text.len() - 1
}

/// The files that are test modules by declaration (`#[cfg(test)] mod tests;` in their parent).
fn test_files(all: &[Source]) -> BTreeSet<Vec<String>> {
    let mut out = BTreeSet::new();
    for s in all {
        let mut from = 0;
        while let Some(k) = s.blanked[from..].find("#[cfg(test)]") {
            let at = from + k + "#[cfg(test)]".len();
            let rest = s.blanked[at..].trim_start();
            let rest = rest.strip_prefix("pub ").unwrap_or(rest);
            if let Some(name) = rest.strip_prefix("mod ") {
                let name: String = name.chars().take_while(|c| c.is_alphanumeric() || *c == '_').collect();
                let tail = name.len();
                if rest["mod ".len() + tail..].trim_start().starts_with(';') {
                    let mut m = if s.is_dir_mod || s.module.is_empty() {
                        s.module.clone()
                    } else {
                        s.module[..s.module.len() - 1].to_vec()
                    };
                    if !s.is_dir_mod && !s.module.is_empty() {
                        m.push(s.module.last().unwrap().clone());
                    }
                    m.push(name);
                    out.insert(m);
                }
            }
            from = at;
        }
    }
    out
}

/// Every path a file names: the leaves of its `use` trees and the `crate::`/`super::`/`self::`
/// paths in its code, made absolute (`["log", "reader", "Event"]`).
fn paths(s: &Source) -> Vec<Vec<String>> {
    let tokens = tokenize(&s.code);
    let mut out = Vec::new();
    let mut i = 0;
    while i < tokens.len() {
        if tokens[i] == "use" {
            let mut j = i + 1;
            let mut leaves = Vec::new();
            use_tree(&tokens, &mut j, Vec::new(), &mut leaves);
            out.extend(leaves);
            i = j;
        } else if matches!(tokens[i].as_str(), "crate" | "super" | "self")
            && tokens.get(i + 1).is_some_and(|t| t == "::")
            && (i == 0 || tokens[i - 1] != "::")
        {
            let mut p = vec![tokens[i].clone()];
            let mut j = i + 1;
            while tokens.get(j).is_some_and(|t| t == "::") && tokens.get(j + 1).is_some_and(|t| is_ident(t)) {
                p.push(tokens[j + 1].clone());
                j += 2;
            }
            out.push(p);
            i = j;
        } else {
            i += 1;
        }
    }
    out.into_iter().filter_map(|p| absolute(s, &p)).collect()
}

fn is_ident(t: &str) -> bool {
    t.chars().next().is_some_and(|c| c.is_alphabetic() || c == '_')
}

fn tokenize(code: &str) -> Vec<String> {
    let mut out = Vec::new();
    let c: Vec<char> = code.chars().collect();
    let mut i = 0;
    while i < c.len() {
        if c[i].is_alphanumeric() || c[i] == '_' {
            let start = i;
            while i < c.len() && (c[i].is_alphanumeric() || c[i] == '_') {
                i += 1;
            }
            out.push(c[start..i].iter().collect());
        } else if c[i] == ':' && c.get(i + 1) == Some(&':') {
            out.push("::".into());
            i += 2;
        } else if c[i].is_whitespace() {
            i += 1;
        } else {
            out.push(c[i].to_string());
            i += 1;
        }
    }
    out
}

/// Reads one use tree at `tokens[*j]` (a path, `{…}` groups, `as` renames, `*`), pushing its
/// leaves (each with `prefix`); stops after the `;` or the `,`/`}` that ends it.
fn use_tree(tokens: &[String], j: &mut usize, prefix: Vec<String>, out: &mut Vec<Vec<String>>) {
    let mut path = prefix;
    while *j < tokens.len() {
        let t = tokens[*j].as_str();
        match t {
            "::" => *j += 1,
            "{" => {
                *j += 1;
                loop {
                    use_tree(tokens, j, path.clone(), out);
                    match tokens.get(*j).map(String::as_str) {
                        Some(",") => *j += 1,
                        Some("}") => {
                            *j += 1;
                            break;
                        }
                        _ => break,
                    }
                    if tokens.get(*j).is_some_and(|t| t == "}") {
                        *j += 1;
                        break;
                    }
                }
                if tokens.get(*j).is_some_and(|t| t == ";") {
                    *j += 1;
                }
                return;
            }
            ";" => {
                *j += 1;
                out.push(path);
                return;
            }
            "," | "}" => {
                out.push(path);
                return;
            }
            "as" => *j += 2,
            "*" => {
                *j += 1;
            }
            _ => {
                path.push(t.to_string());
                *j += 1;
            }
        }
    }
}

/// A path of `s` made absolute from the crate root; `None` for other crates' paths.
fn absolute(s: &Source, p: &[String]) -> Option<Vec<String>> {
    // The module `super` and `self` are relative to: a file's own module.
    let here = s.module.clone();
    match p.first().map(String::as_str) {
        Some("crate") => Some(p[1..].to_vec()),
        Some("self") => Some(here.into_iter().chain(p[1..].iter().cloned()).collect()),
        Some("super") => {
            let mut base = here;
            let mut k = 0;
            while p.get(k).is_some_and(|t| t == "super") {
                base.pop();
                k += 1;
            }
            Some(base.into_iter().chain(p[k..].iter().cloned()).collect())
        }
        _ => None,
    }
}

/// The top-level modules each top-level module imports (`lib`, `main` and `cli` aside: the
/// front knows every room).
fn imports() -> BTreeMap<String, BTreeSet<String>> {
    let all = sources();
    let tests = test_files(&all);
    let mut out: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for s in all.iter().filter(|s| !tests.contains(&s.module)) {
        let Some(top) = s.module.first() else { continue };
        if matches!(top.as_str(), "lib" | "main" | "cli") {
            continue;
        }
        let entry = out.entry(top.clone()).or_default();
        for p in paths(s) {
            let Some(first) = p.first() else { continue };
            // `crate::Result` and `crate::Error` are the root's re-exports of `error`.
            let name = if matches!(first.as_str(), "Result" | "Error") { "error" } else { first.as_str() };
            if name != top {
                entry.insert(name.to_string());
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
    for above in ["explore", "control", "session", "config"] {
        assert!(!uses("log", above), "log imports {above}: {:?}", g["log"]);
    }
    for named in ["sim", "sim3d", "scene", "scene3d", "config", "log", "session"] {
        assert!(!uses("explore", named), "explore names {named}: {:?}", g["explore"]);
    }
    assert!(!uses("map", "scene") && !uses("map", "sim"), "map: {:?}", g["map"]);
    assert!(!uses("sim", "control"), "sim: {:?}", g["sim"]);
    assert!(!uses("control", "sim") && !uses("control", "scene"), "control: {:?}", g["control"]);
    assert!(!uses("robot", "sim") && !uses("robot", "control"), "robot: {:?}", g["robot"]);
    // The 2D map and the 3D scan's offline path read logs through the one sample stream.
    assert!(uses("session", "ingest") || uses("cli", "ingest"));
    assert!(uses("scan", "ingest"), "the scan's offline path reads its log through ingest: {:?}", g["scan"]);
    // The scan above sees these modules at all (a reader that found nothing would pass).
    assert!(uses("explore", "robot") && uses("log", "record") && uses("sim", "robot"), "{g:?}");
}

/// Inside each folder, which of its files (child modules) import which others.
fn folder_graphs() -> BTreeMap<Vec<String>, BTreeMap<String, BTreeSet<String>>> {
    let all = sources();
    let tests = test_files(&all);
    let folders: BTreeSet<Vec<String>> =
        all.iter().filter(|s| s.is_dir_mod).map(|s| s.module.clone()).collect();
    // A folder's re-exports: the name a child's item is known by in the folder → that child.
    let mut reexports: BTreeMap<Vec<String>, BTreeMap<String, String>> = BTreeMap::new();
    for s in all.iter().filter(|s| s.is_dir_mod) {
        let children: BTreeSet<String> = all
            .iter()
            .filter(|c| c.module.len() == s.module.len() + 1 && c.module.starts_with(&s.module))
            .map(|c| c.module.last().unwrap().clone())
            .collect();
        let map = reexports.entry(s.module.clone()).or_default();
        for p in paths(s) {
            if p.len() == s.module.len() + 2
                && p.starts_with(&s.module)
                && children.contains(&p[s.module.len()])
            {
                map.insert(p[s.module.len() + 1].clone(), p[s.module.len()].clone());
            }
        }
    }
    let mut out: BTreeMap<Vec<String>, BTreeMap<String, BTreeSet<String>>> = BTreeMap::new();
    for s in all.iter().filter(|s| !tests.contains(&s.module) && !s.module.is_empty()) {
        let folder = &s.module[..s.module.len() - 1];
        if !folders.contains(folder) {
            continue;
        }
        let me = s.module.last().unwrap().clone();
        let children: BTreeSet<String> = all
            .iter()
            .filter(|c| {
                c.module.len() == folder.len() + 1
                    && c.module.starts_with(folder)
                    && !tests.contains(&c.module)
            })
            .map(|c| c.module.last().unwrap().clone())
            .collect();
        let edges = out.entry(folder.to_vec()).or_default().entry(me.clone()).or_default();
        for p in paths(s) {
            if p.len() <= folder.len() || !p.starts_with(folder) {
                continue;
            }
            let name = &p[folder.len()];
            let target = if children.contains(name) {
                Some(name.clone())
            } else {
                reexports.get(folder).and_then(|m| m.get(name)).cloned()
            };
            if let Some(t) = target.filter(|t| *t != me) {
                edges.insert(t);
            }
        }
    }
    out
}

#[test]
fn no_folder_has_a_cycle_between_its_files() {
    let mut cycles = Vec::new();
    for (folder, g) in folder_graphs() {
        // Depth-first search for a back edge.
        fn visit(
            n: &str,
            g: &BTreeMap<String, BTreeSet<String>>,
            state: &mut BTreeMap<String, u8>,
            stack: &mut Vec<String>,
            found: &mut Vec<String>,
        ) {
            state.insert(n.to_string(), 1);
            stack.push(n.to_string());
            for m in g.get(n).into_iter().flatten() {
                match state.get(m.as_str()).copied().unwrap_or(0) {
                    0 => visit(m, g, state, stack, found),
                    1 => {
                        let at = stack.iter().position(|s| s == m).unwrap();
                        found.push(format!("{} -> {m}", stack[at..].join(" -> ")));
                    }
                    _ => {}
                }
            }
            stack.pop();
            state.insert(n.to_string(), 2);
        }
        let mut state = BTreeMap::new();
        let mut found = Vec::new();
        for n in g.keys() {
            if !state.contains_key(n.as_str()) {
                visit(n, &g, &mut state, &mut Vec::new(), &mut found);
            }
        }
        cycles.extend(found.into_iter().map(|c| format!("{}: {c}", folder.join("::"))));
    }
    assert!(cycles.is_empty(), "files of a folder that import each other: {cycles:#?}");
    // The scan sees folders at all.
    assert!(folder_graphs().get(&vec!["ingest".to_string()]).is_some_and(|g| g.len() > 5));
}

/// The functions of a blanked text longer than `max` lines: (line, name, lines). A function is
/// `fn name` (not a `fn(…)` type) whose body's `{` comes before any `;`.
fn long_functions(blanked: &str, max: usize) -> Vec<(usize, String, usize)> {
    let lines: Vec<&str> = blanked.lines().collect();
    let mut out = Vec::new();
    for (ln, line) in lines.iter().enumerate() {
        let mut from = 0;
        while let Some(k) = line[from..].find("fn ") {
            let at = from + k;
            from = at + 3;
            let before = line[..at].chars().next_back();
            if before.is_some_and(|c| c.is_alphanumeric() || c == '_') {
                continue;
            }
            let name: String = line[at + 3..]
                .trim_start()
                .chars()
                .take_while(|c| c.is_alphanumeric() || *c == '_')
                .collect();
            if name.is_empty() {
                continue;
            }
            if let Some(end) = body_end(&lines, ln, at) {
                if end - ln + 1 > max {
                    out.push((ln + 1, name, end - ln + 1));
                }
            }
        }
    }
    out
}

/// The line of the `}` that closes the body of the `fn` at (`ln`, `col`); `None` when a `;`
/// comes first (a declaration without a body).
fn body_end(lines: &[&str], ln: usize, col: usize) -> Option<usize> {
    let mut depth = 0usize;
    let mut started = false;
    for (i, line) in lines.iter().enumerate().skip(ln) {
        let from = if i == ln { col } else { 0 };
        for ch in line[from..].chars() {
            match ch {
                '{' => {
                    depth += 1;
                    started = true;
                }
                '}' if started => {
                    depth -= 1;
                    if depth == 0 {
                        return Some(i);
                    }
                }
                ';' if !started => return None,
                _ => {}
            }
        }
    }
    None
}

#[test]
fn no_file_over_800_lines_and_no_function_over_100() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut files = Vec::new();
    for dir in ["src", "tests", "benches", "examples"] {
        let mut stack = vec![root.join(dir)];
        while let Some(d) = stack.pop() {
            for e in std::fs::read_dir(&d).unwrap() {
                let p = e.unwrap().path();
                if p.is_dir() {
                    stack.push(p);
                } else if p.extension().and_then(|x| x.to_str()) == Some("rs") {
                    files.push(p);
                }
            }
        }
    }
    let mut wrong = Vec::new();
    for p in &files {
        let text = std::fs::read_to_string(p).unwrap();
        let rel = p.strip_prefix(root).unwrap().display().to_string();
        let n = text.lines().count();
        if n > MAX_FILE_LINES {
            wrong.push(format!("{rel}: {n} lines"));
        }
        for (line, name, len) in long_functions(&blank(&text), MAX_FN_LINES) {
            wrong.push(format!("{rel}:{line}: fn {name} is {len} lines"));
        }
    }
    assert!(files.len() > 100, "the scan found the sources");
    assert!(wrong.is_empty(), "too long: {wrong:#?}");
}

#[test]
fn the_size_scan_measures_what_it_should() {
    // A function of 3 lines, one of 102 (a string with braces in it does not count), a trait
    // method without a body.
    let long_body: String = (0..100).map(|_| "    x += 1;\n").collect();
    let text = format!(
        "fn short() {{\n    let s = \"}}{{\";\n}}\ntrait T {{ fn decl(&self); }}\nfn long() {{\n{long_body}}}\n"
    );
    let found = long_functions(&blank(&text), 100);
    assert_eq!(found, vec![(5, "long".to_string(), 102)]);
    assert!(long_functions(&blank(&text), 102).is_empty());
    // Comments and raw strings hide their contents.
    let b = blank("let a = r#\"crate::x \"# ; // crate::y\nuse crate::z;");
    assert!(!b.contains("crate::x") && !b.contains("crate::y") && b.contains("crate::z"));
    assert!(!blank("let c = '{'; let l: &'a str;").contains('{'));
}
