//! The crate's layering, checked on its sources: the top-level modules
//! `src/` uses from one another (every `crate::<module>` path and every
//! module named in a `use crate::{…}` group, outside `#[cfg(test)]` unit
//! test modules and comments) form a graph without cycles, and the rules
//! of ARCHITECTURE.md hold: `data` depends on `geom` only, `geom` and
//! `atomic` on nothing, `io` not on `discretize`, `mesh` or `decimate`.
//! The command (`src/cli/`, `src/main.rs`) is a client and not counted.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

/// The code of a file without its unit-test module and comment lines.
fn code(text: &str) -> String {
    let cut = [
        "#[cfg(test)]\nmod tests",
        "#[cfg(test)]\npub(crate) mod tests",
    ]
    .iter()
    .filter_map(|m| text.find(m))
    .min()
    .unwrap_or(text.len());
    text[..cut]
        .lines()
        .filter(|l| !l.trim_start().starts_with("//"))
        .collect::<Vec<_>>()
        .join("\n")
}

fn ident_at(s: &str) -> &str {
    let end = s
        .find(|c: char| !(c.is_ascii_lowercase() || c == '_' || c.is_ascii_digit()))
        .unwrap_or(s.len());
    &s[..end]
}

fn graph() -> BTreeMap<String, BTreeSet<String>> {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut modules: BTreeMap<String, Vec<PathBuf>> = BTreeMap::new();
    for e in std::fs::read_dir(&src).unwrap() {
        let p = e.unwrap().path();
        let name = p.file_stem().unwrap().to_string_lossy().into_owned();
        if name == "cli" || name == "main" || name == "lib" {
            continue;
        }
        let mut files = Vec::new();
        if p.is_dir() {
            rust_files(&p, &mut files);
        } else if p.extension().is_some_and(|x| x == "rs") {
            files.push(p);
        } else {
            continue;
        }
        modules.insert(name, files);
    }
    let names: BTreeSet<String> = modules.keys().cloned().collect();
    let mut edges = BTreeMap::new();
    for (m, files) in &modules {
        let mut to = BTreeSet::new();
        for f in files {
            let c = code(&std::fs::read_to_string(f).unwrap());
            for (i, _) in c.match_indices("crate::") {
                let rest = &c[i + "crate::".len()..];
                if let Some(group) = rest.strip_prefix('{') {
                    // `use crate::{a::X, b, c::{..}}`: the first segment of
                    // each top-level item of the group.
                    let (mut depth, mut start) = (0usize, true);
                    for (k, ch) in group.char_indices() {
                        match ch {
                            '{' => depth += 1,
                            '}' if depth == 0 => break,
                            '}' => depth -= 1,
                            ',' if depth == 0 => start = true,
                            c if start && (c.is_ascii_lowercase() || c == '_') => {
                                to.insert(ident_at(&group[k..]).to_string());
                                start = false;
                            }
                            c if !c.is_whitespace() => start = false,
                            _ => {}
                        }
                    }
                } else {
                    to.insert(ident_at(rest).to_string());
                }
            }
        }
        to.retain(|t| names.contains(t) && t != m);
        edges.insert(m.clone(), to);
    }
    edges
}

#[test]
fn module_graph_has_no_cycle_and_follows_the_rules() {
    let g = graph();
    // Sanity: the scan sees the known edges (it would pass vacuously if
    // it saw none).
    assert!(g["reconstruct"].contains("topology"), "{g:?}");
    assert!(g["workflow"].contains("reconstruct"), "{g:?}");
    for (module, allowed) in [
        ("geom", &[][..]),
        ("atomic", &[][..]),
        ("data", &["geom"][..]),
    ] {
        let extra: Vec<_> = g[module]
            .iter()
            .filter(|d| !allowed.contains(&d.as_str()))
            .collect();
        assert!(extra.is_empty(), "{module} depends on {extra:?}");
    }
    for banned in ["discretize", "mesh", "decimate"] {
        assert!(
            !g["io"].contains(banned),
            "io depends on {banned}: {:?}",
            g["io"]
        );
    }
    // No cycle: a depth-first search finds no back edge.
    fn visit<'a>(
        m: &'a str,
        g: &'a BTreeMap<String, BTreeSet<String>>,
        state: &mut BTreeMap<&'a str, u8>,
        path: &mut Vec<&'a str>,
    ) {
        state.insert(m, 1);
        path.push(m);
        for d in &g[m] {
            match state.get(d.as_str()) {
                Some(1) => panic!("cycle: {} -> {d}", path.join(" -> ")),
                Some(_) => {}
                None => visit(d, g, state, path),
            }
        }
        path.pop();
        state.insert(m, 2);
    }
    let mut state = BTreeMap::new();
    for m in g.keys() {
        if !state.contains_key(m.as_str()) {
            visit(m, &g, &mut state, &mut Vec::new());
        }
    }
}

/// The command's modules (`src/cli/*.rs`, linked by `super::<module>`)
/// have no cycle either, and their shared helpers live in `common` and
/// `progress`, which depend on no subcommand.
#[test]
fn the_command_modules_have_no_cycle() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("src/cli");
    let mut files = Vec::new();
    rust_files(&dir, &mut files);
    let names: BTreeSet<String> = files
        .iter()
        .map(|f| f.file_stem().unwrap().to_string_lossy().into_owned())
        .collect();
    let mut g: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for f in &files {
        let m = f.file_stem().unwrap().to_string_lossy().into_owned();
        let c = code(&std::fs::read_to_string(f).unwrap());
        let to: BTreeSet<String> = c
            .match_indices("super::")
            .map(|(i, _)| ident_at(&c[i + "super::".len()..]).to_string())
            .filter(|t| names.contains(t) && *t != m)
            .collect();
        g.insert(m, to);
    }
    assert!(g["build"].contains("common"), "{g:?}");
    for helper in ["common", "progress"] {
        let subcommands: Vec<_> = g[helper].iter().filter(|d| *d != "common").collect();
        assert!(
            subcommands.is_empty(),
            "{helper} depends on {subcommands:?}"
        );
    }
    // Kahn's algorithm: every module is removed iff there is no cycle.
    let mut indegree: BTreeMap<&str, usize> = g.keys().map(|k| (k.as_str(), 0)).collect();
    for ds in g.values() {
        for d in ds {
            *indegree.get_mut(d.as_str()).unwrap() += 1;
        }
    }
    let mut ready: Vec<&str> = indegree
        .iter()
        .filter(|(_, &n)| n == 0)
        .map(|(&k, _)| k)
        .collect();
    let mut removed = 0;
    while let Some(m) = ready.pop() {
        removed += 1;
        for d in &g[m] {
            let n = indegree.get_mut(d.as_str()).unwrap();
            *n -= 1;
            if *n == 0 {
                ready.push(d);
            }
        }
    }
    assert_eq!(
        removed,
        g.len(),
        "a cycle among the command's modules: {g:?}"
    );
}
