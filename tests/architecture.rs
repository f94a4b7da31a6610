//! The layering of `src/`, checked from the source text (in the spirit of
//! rust-analyzer's tidy tests).
//!
//! Every `use crate::…`, `use super::…`, `use self::…`, child-module path
//! and inline `crate::a::b` path in `src/**/*.rs` (outside `#[cfg(test)]`
//! modules, comments and strings) is resolved to the file that defines the
//! item, following `pub use` re-exports (a re-export itself is not an edge:
//! a `mod.rs` may gather its children's items into one public face). From
//! that graph the test fails on:
//!
//! 1. an import cycle between files (a strongly connected component),
//! 2. an import cycle between top-level modules,
//! 3. an import that points up or sideways in the ordered layer list of
//!    ARCHITECTURE.md (the block between the `layers:begin` and
//!    `layers:end` markers): a file may import only from its own entry or
//!    from entries on lines above its own.
//!
//! The binary crate (`src/main.rs`, `src/cli/`) is a graph of its own: it
//! reaches the library only through `texl::`, and is checked for cycles.

use std::collections::{BTreeMap, BTreeSet, HashMap};
use std::fs;
use std::path::{Path, PathBuf};

/// One module of a crate: its path from the crate root and its file.
#[derive(Debug)]
struct Module {
    path: Vec<String>,
    file: PathBuf,
    /// Source with comments, strings and `#[cfg(test)]` items blanked out
    /// (same length and line breaks, so offsets still give line numbers).
    code: String,
    children: BTreeSet<String>,
    /// `pub use` names: exported name → absolute path it stands for.
    reexports: HashMap<String, Vec<String>>,
}

/// An import edge from one file to another, with where it was written.
#[derive(Debug, Clone)]
struct Edge {
    from: usize,
    to: usize,
    line: usize,
    text: String,
}

struct Crate {
    modules: Vec<Module>,
    by_path: HashMap<Vec<String>, usize>,
}

fn src_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("src")
}

/// Replaces comments, string and char literals by spaces, keeping newlines.
fn blank_comments_and_strings(text: &str) -> String {
    let bytes = text.as_bytes();
    let mut out = bytes.to_vec();
    let mut i = 0;
    let blank = |out: &mut Vec<u8>, from: usize, to: usize| {
        for b in &mut out[from..to] {
            if *b != b'\n' {
                *b = b' ';
            }
        }
    };
    while i < bytes.len() {
        let rest = &bytes[i..];
        if rest.starts_with(b"//") {
            let end = rest
                .iter()
                .position(|&b| b == b'\n')
                .map_or(bytes.len(), |p| i + p);
            blank(&mut out, i, end);
            i = end;
        } else if rest.starts_with(b"/*") {
            let mut depth = 0;
            let mut j = i;
            while j < bytes.len() {
                if bytes[j..].starts_with(b"/*") {
                    depth += 1;
                    j += 2;
                } else if bytes[j..].starts_with(b"*/") {
                    depth -= 1;
                    j += 2;
                    if depth == 0 {
                        break;
                    }
                } else {
                    j += 1;
                }
            }
            blank(&mut out, i, j);
            i = j;
        } else if rest.starts_with(b"r#\"")
            || rest.starts_with(b"r\"")
            || rest.starts_with(b"r##\"")
        {
            let hashes = rest[1..].iter().take_while(|&&b| b == b'#').count();
            let open = 2 + hashes;
            let mut close = b"\"".to_vec();
            close.extend(std::iter::repeat_n(b'#', hashes));
            let end = bytes[i + open..]
                .windows(close.len())
                .position(|w| w == close.as_slice())
                .map_or(bytes.len(), |p| i + open + p + close.len());
            blank(&mut out, i, end);
            i = end;
        } else if rest[0] == b'"' && (i == 0 || !bytes[i - 1].is_ascii_alphanumeric()) {
            let mut j = i + 1;
            while j < bytes.len() && bytes[j] != b'"' {
                j += if bytes[j] == b'\\' { 2 } else { 1 };
            }
            blank(&mut out, i, (j + 1).min(bytes.len()));
            i = j + 1;
        } else if rest[0] == b'\'' && (rest.get(2) == Some(&b'\'') || (rest.get(1) == Some(&b'\\')))
        {
            // A char literal ('x' or '\n', '\''); lifetimes have no closing quote.
            let mut j = i + 1;
            if bytes[j] == b'\\' {
                j += 2;
            } else {
                j += 1;
            }
            while j < bytes.len() && bytes[j] != b'\'' {
                j += 1;
            }
            blank(&mut out, i, (j + 1).min(bytes.len()));
            i = j + 1;
        } else {
            i += 1;
        }
    }
    String::from_utf8(out).expect("blanking keeps UTF-8: only ASCII bytes are replaced")
}

/// Blanks every item carrying `#[cfg(test)]` (a test module or a test-only
/// import): test code may reach anywhere.
fn blank_test_items(code: &str) -> String {
    let mut out = code.as_bytes().to_vec();
    let mut search = 0;
    while let Some(at) = code[search..].find("#[cfg(test)]") {
        let start = search + at;
        let bytes = code.as_bytes();
        // The item ends at its first `;` outside braces, or at the brace
        // that closes its first `{`.
        let mut depth = 0usize;
        let mut end = bytes.len();
        for (k, &b) in bytes.iter().enumerate().skip(start + "#[cfg(test)]".len()) {
            match b {
                b'{' => depth += 1,
                b'}' => {
                    depth -= 1;
                    if depth == 0 {
                        end = k + 1;
                        break;
                    }
                }
                b';' if depth == 0 => {
                    end = k + 1;
                    break;
                }
                _ => {}
            }
        }
        for b in &mut out[start..end] {
            if *b != b'\n' {
                *b = b' ';
            }
        }
        search = end;
    }
    String::from_utf8(out).expect("only ASCII bytes are replaced")
}

fn is_ident_byte(b: u8) -> bool {
    b.is_ascii_alphanumeric() || b == b'_'
}

/// `mod name;` declarations (not inline `mod name { … }` blocks).
fn child_modules(code: &str) -> BTreeSet<String> {
    let mut children = BTreeSet::new();
    for statement in code.split(';') {
        let words: Vec<&str> = statement.split_whitespace().collect();
        if let Some(k) = words.iter().rposition(|w| *w == "mod")
            && k + 2 == words.len()
            && !statement.contains('{')
        {
            children.insert(words[k + 1].to_string());
        }
    }
    children
}

/// Expands one `use` tree (`a::{b, c::{d, self}} as e`) into paths, each
/// with the name it binds.
fn expand_use_tree(tree: &str) -> Vec<(Vec<String>, String)> {
    fn split_top(s: &str) -> Vec<&str> {
        let mut parts = Vec::new();
        let mut depth = 0;
        let mut start = 0;
        for (k, c) in s.char_indices() {
            match c {
                '{' => depth += 1,
                '}' => depth -= 1,
                ',' if depth == 0 => {
                    parts.push(&s[start..k]);
                    start = k + 1;
                }
                _ => {}
            }
        }
        parts.push(&s[start..]);
        parts
    }
    fn walk(prefix: &[String], tree: &str, out: &mut Vec<(Vec<String>, String)>) {
        let tree = tree.trim();
        if tree.is_empty() {
            return;
        }
        if let Some(brace) = tree.find('{') {
            let head = tree[..brace].trim().trim_end_matches("::");
            let inner = &tree[brace + 1..tree.rfind('}').expect("balanced use tree")];
            let mut base = prefix.to_vec();
            base.extend(
                head.split("::")
                    .filter(|s| !s.is_empty())
                    .map(str::to_string),
            );
            for part in split_top(inner) {
                walk(&base, part, out);
            }
            return;
        }
        let (path, alias) = match tree.split_once(" as ") {
            Some((p, a)) => (p.trim(), Some(a.trim())),
            None => (tree, None),
        };
        let mut full = prefix.to_vec();
        for segment in path.split("::").map(str::trim) {
            if segment == "self" && !full.is_empty() {
                continue;
            }
            full.push(segment.to_string());
        }
        let name = alias.map_or_else(|| full.last().cloned().unwrap_or_default(), str::to_string);
        out.push((full, name));
    }
    let mut out = Vec::new();
    walk(&[], tree, &mut out);
    out
}

/// One `use` item: where it starts, whether it re-exports, and its paths
/// with the names they bind.
struct UseStatement {
    offset: usize,
    is_pub: bool,
    paths: Vec<(Vec<String>, String)>,
}

fn use_statements(code: &str) -> Vec<UseStatement> {
    let bytes = code.as_bytes();
    let mut found = Vec::new();
    let mut search = 0;
    while let Some(at) = code[search..].find("use ") {
        let start = search + at;
        search = start + 4;
        if start > 0 && is_ident_byte(bytes[start - 1]) {
            continue;
        }
        let Some(len) = code[start..].find(';') else {
            break;
        };
        let body = &code[start + 4..start + len];
        // A `use` item starts a statement: only visibility may precede it.
        let before = code[..start].trim_end();
        let is_pub = before.ends_with("pub")
            || before.ends_with("pub(crate)")
            || before.ends_with("pub(super)");
        let starts_item = before.is_empty()
            || before.ends_with(';')
            || before.ends_with('{')
            || before.ends_with('}')
            || before.ends_with(']')
            || is_pub;
        if !starts_item {
            continue;
        }
        found.push(UseStatement {
            offset: start,
            is_pub,
            paths: expand_use_tree(body),
        });
        search = start + len;
    }
    found
}

fn line_of(code: &str, offset: usize) -> usize {
    code[..offset].bytes().filter(|&b| b == b'\n').count() + 1
}

impl Crate {
    fn load(root_file: &str) -> Crate {
        let mut modules = Vec::new();
        let mut by_path = HashMap::new();
        let mut pending = vec![(Vec::<String>::new(), src_dir().join(root_file))];
        while let Some((path, file)) = pending.pop() {
            let text =
                fs::read_to_string(&file).unwrap_or_else(|e| panic!("{}: {e}", file.display()));
            let code = blank_test_items(&blank_comments_and_strings(&text));
            let children = child_modules(&code);
            let dir = if path.is_empty() || file.ends_with("mod.rs") {
                file.parent().unwrap().to_path_buf()
            } else {
                file.with_extension("")
            };
            for child in &children {
                let flat = dir.join(format!("{child}.rs"));
                let nested = dir.join(child).join("mod.rs");
                let child_file = if flat.exists() { flat } else { nested };
                if child_file.exists() {
                    let mut child_path = path.clone();
                    child_path.push(child.clone());
                    pending.push((child_path, child_file));
                }
            }
            by_path.insert(path.clone(), modules.len());
            modules.push(Module {
                path,
                file,
                code,
                children,
                reexports: HashMap::new(),
            });
        }
        let mut krate = Crate { modules, by_path };
        for index in 0..krate.modules.len() {
            let mut reexports = HashMap::new();
            for statement in use_statements(&krate.modules[index].code) {
                if !statement.is_pub {
                    continue;
                }
                for (path, name) in statement.paths {
                    if let Some(absolute) = krate.absolute(index, &path) {
                        reexports.insert(name, absolute);
                    }
                }
            }
            krate.modules[index].reexports = reexports;
        }
        krate
    }

    /// A path as written in module `from`, made absolute from the crate
    /// root; `None` for paths outside the crate (std, other crates).
    fn absolute(&self, from: usize, path: &[String]) -> Option<Vec<String>> {
        let here = &self.modules[from].path;
        let first = path.first()?;
        let mut base: Vec<String> = match first.as_str() {
            "crate" => Vec::new(),
            "self" => here.clone(),
            "super" => {
                let mut up = here.clone();
                let mut rest = path;
                while rest.first().is_some_and(|s| s == "super") {
                    up.pop();
                    rest = &rest[1..];
                }
                up.extend(rest.iter().cloned());
                return Some(up);
            }
            child if self.modules[from].children.contains(child) => {
                let mut p = here.clone();
                p.push(child.to_string());
                p
            }
            _ => return None,
        };
        base.extend(path[1..].iter().cloned());
        Some(base)
    }

    /// The file that defines the item at `path` (absolute), following
    /// `pub use` re-exports.
    fn resolve(&self, path: &[String], depth: usize) -> Option<usize> {
        let mut module = *self.by_path.get(&Vec::new())?;
        let mut k = 0;
        while k < path.len() {
            let mut prefix = path[..=k].to_vec();
            if let Some(&m) = self.by_path.get(&prefix) {
                module = m;
                k += 1;
                continue;
            }
            // Not a module: an item of `module`, perhaps a re-export.
            if depth < 8
                && let Some(target) = self.modules[module].reexports.get(&path[k])
            {
                prefix = target.clone();
                prefix.extend(path[k + 1..].iter().cloned());
                return self.resolve(&prefix, depth + 1).or(Some(module));
            }
            return Some(module);
        }
        Some(module)
    }

    fn edges(&self) -> Vec<Edge> {
        let mut edges = Vec::new();
        for (from, module) in self.modules.iter().enumerate() {
            let code = &module.code;
            let mut push = |path: &[String], offset: usize, text: String| {
                if let Some(absolute) = self.absolute(from, path)
                    && let Some(to) = self.resolve(&absolute, 0)
                    && to != from
                {
                    edges.push(Edge {
                        from,
                        to,
                        line: line_of(code, offset),
                        text,
                    });
                }
            };
            let uses = use_statements(code);
            let mut in_use = Vec::new();
            for UseStatement {
                offset,
                is_pub,
                paths,
            } in &uses
            {
                let end = offset + code[*offset..].find(';').unwrap_or(0);
                in_use.push(*offset..end);
                if *is_pub {
                    // A re-export is a facade, not a dependency of this file's
                    // code: paths through it resolve to the defining file.
                    continue;
                }
                for (path, _) in paths {
                    push(path, *offset, path.join("::"));
                }
            }
            // Inline paths: `crate::a::b`, `super::x`, `child::item`.
            let bytes = code.as_bytes();
            let mut roots: Vec<String> = vec!["crate".into(), "super".into(), "self".into()];
            roots.extend(module.children.iter().cloned());
            for root in &roots {
                let needle = format!("{root}::");
                let mut search = 0;
                while let Some(at) = code[search..].find(&needle) {
                    let start = search + at;
                    search = start + needle.len();
                    if start > 0 && (is_ident_byte(bytes[start - 1]) || bytes[start - 1] == b':') {
                        continue;
                    }
                    if in_use.iter().any(|r| r.contains(&start)) {
                        continue;
                    }
                    let mut end = start;
                    while end < bytes.len()
                        && (is_ident_byte(bytes[end]) || code[end..].starts_with("::"))
                    {
                        end += if bytes[end] == b':' { 2 } else { 1 };
                    }
                    let text = code[start..end].trim_end_matches("::");
                    let path: Vec<String> = text.split("::").map(str::to_string).collect();
                    push(&path, start, text.to_string());
                }
            }
        }
        edges
    }

    fn name(&self, index: usize) -> String {
        let file = &self.modules[index].file;
        file.strip_prefix(src_dir().parent().unwrap())
            .unwrap_or(file)
            .display()
            .to_string()
    }
}

/// Tarjan's strongly connected components with more than one node.
fn cycles(nodes: usize, edges: &[(usize, usize)]) -> Vec<Vec<usize>> {
    let mut adjacency = vec![Vec::new(); nodes];
    for &(a, b) in edges {
        adjacency[a].push(b);
    }
    struct State {
        index: Vec<Option<usize>>,
        low: Vec<usize>,
        on_stack: Vec<bool>,
        stack: Vec<usize>,
        next: usize,
        components: Vec<Vec<usize>>,
    }
    fn visit(v: usize, adjacency: &[Vec<usize>], s: &mut State) {
        s.index[v] = Some(s.next);
        s.low[v] = s.next;
        s.next += 1;
        s.stack.push(v);
        s.on_stack[v] = true;
        for &w in &adjacency[v] {
            match s.index[w] {
                None => {
                    visit(w, adjacency, s);
                    s.low[v] = s.low[v].min(s.low[w]);
                }
                Some(iw) if s.on_stack[w] => s.low[v] = s.low[v].min(iw),
                _ => {}
            }
        }
        if Some(s.low[v]) == s.index[v] {
            let mut component = Vec::new();
            loop {
                let w = s.stack.pop().unwrap();
                s.on_stack[w] = false;
                component.push(w);
                if w == v {
                    break;
                }
            }
            if component.len() > 1 {
                component.sort();
                s.components.push(component);
            }
        }
    }
    let mut state = State {
        index: vec![None; nodes],
        low: vec![0; nodes],
        on_stack: vec![false; nodes],
        stack: Vec::new(),
        next: 0,
        components: Vec::new(),
    };
    for v in 0..nodes {
        if state.index[v].is_none() {
            visit(v, &adjacency, &mut state);
        }
    }
    state.components
}

/// Describes every file-level cycle, with the edges inside it.
fn file_cycle_report(krate: &Crate, edges: &[Edge]) -> Vec<String> {
    let pairs: Vec<(usize, usize)> = edges.iter().map(|e| (e.from, e.to)).collect();
    cycles(krate.modules.len(), &pairs)
        .into_iter()
        .map(|component| {
            let members: BTreeSet<usize> = component.iter().copied().collect();
            let mut text = format!("import cycle between {} files:\n", members.len());
            let mut seen = BTreeSet::new();
            for e in edges {
                if members.contains(&e.from)
                    && members.contains(&e.to)
                    && seen.insert((e.from, e.to))
                {
                    text += &format!(
                        "    {}:{} → {} ({})\n",
                        krate.name(e.from),
                        e.line,
                        krate.name(e.to),
                        e.text
                    );
                }
            }
            text
        })
        .collect()
}

/// The ordered layer list of ARCHITECTURE.md: one line per layer, each a
/// list of `module::path` entries in backticks.
fn documented_layers() -> Vec<Vec<Vec<String>>> {
    let doc = fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("ARCHITECTURE.md"))
        .expect("ARCHITECTURE.md");
    let begin = doc
        .find("<!-- layers:begin")
        .expect("ARCHITECTURE.md has a layers:begin marker");
    let end = doc
        .find("<!-- layers:end")
        .expect("ARCHITECTURE.md has a layers:end marker");
    doc[begin..end]
        .lines()
        .skip(1)
        .filter_map(|line| {
            let line = line.trim();
            let rest = line.split_once(". ")?.1;
            let entry_part = rest.split(" — ").next().unwrap_or(rest);
            let entries: Vec<Vec<String>> = entry_part
                .split('`')
                .skip(1)
                .step_by(2)
                .map(|e| e.split("::").map(str::to_string).collect())
                .collect();
            (!entries.is_empty()).then_some(entries)
        })
        .collect()
}

/// The layer and entry a module belongs to: the longest documented prefix.
fn place(layers: &[Vec<Vec<String>>], module: &[String]) -> Option<(usize, Vec<String>)> {
    let mut best: Option<(usize, Vec<String>)> = None;
    for (layer, entries) in layers.iter().enumerate() {
        for entry in entries {
            if module.starts_with(entry) && best.as_ref().is_none_or(|(_, b)| entry.len() > b.len())
            {
                best = Some((layer, entry.clone()));
            }
        }
    }
    best
}

fn layering_violations(krate: &Crate, edges: &[Edge], layers: &[Vec<Vec<String>>]) -> Vec<String> {
    let mut problems = BTreeSet::new();
    for module in &krate.modules {
        if !module.path.is_empty() && place(layers, &module.path).is_none() {
            problems.insert(format!(
                "{} (`{}`) is in no layer of ARCHITECTURE.md",
                krate.name(krate.by_path[&module.path]),
                module.path.join("::")
            ));
        }
    }
    for e in edges {
        let from = &krate.modules[e.from].path;
        let to = &krate.modules[e.to].path;
        if from.is_empty() {
            continue; // lib.rs declares and re-exports the top-level modules
        }
        let (Some((lf, ef)), Some((lt, et))) = (place(layers, from), place(layers, to)) else {
            continue;
        };
        if ef != et && lt >= lf {
            problems.insert(format!(
                "{}:{} imports `{}` ({}): layer `{}` may not import `{}` ({})",
                krate.name(e.from),
                e.line,
                e.text,
                krate.name(e.to),
                ef.join("::"),
                et.join("::"),
                if lt == lf {
                    "same layer"
                } else {
                    "a layer above it"
                }
            ));
        }
    }
    problems.into_iter().collect()
}

fn top_level_cycles(krate: &Crate, edges: &[Edge]) -> Vec<String> {
    let mut tops: BTreeMap<String, usize> = BTreeMap::new();
    for module in &krate.modules {
        if let Some(first) = module.path.first() {
            let next = tops.len();
            tops.entry(first.clone()).or_insert(next);
        }
    }
    let names: BTreeMap<usize, String> = tops.iter().map(|(n, &i)| (i, n.clone())).collect();
    let pairs: Vec<(usize, usize)> = edges
        .iter()
        .filter_map(|e| {
            let a = krate.modules[e.from].path.first()?;
            let b = krate.modules[e.to].path.first()?;
            (a != b).then(|| (tops[a], tops[b]))
        })
        .collect();
    cycles(tops.len(), &pairs)
        .into_iter()
        .map(|c| {
            let members: Vec<&str> = c.iter().map(|i| names[i].as_str()).collect();
            format!(
                "import cycle between top-level modules: {}",
                members.join(", ")
            )
        })
        .collect()
}

fn all_problems(root_file: &str, layered: bool) -> Vec<String> {
    let krate = Crate::load(root_file);
    let edges = krate.edges();
    let mut problems = file_cycle_report(&krate, &edges);
    problems.extend(top_level_cycles(&krate, &edges));
    if layered {
        problems.extend(layering_violations(&krate, &edges, &documented_layers()));
    }
    problems
}

#[test]
fn the_library_imports_only_point_down_the_documented_layers() {
    let problems = all_problems("lib.rs", true);
    assert!(
        problems.is_empty(),
        "{} problems:\n{}",
        problems.len(),
        problems.join("\n")
    );
}

#[test]
fn the_command_line_has_no_import_cycle() {
    let problems = all_problems("main.rs", false);
    assert!(
        problems.is_empty(),
        "{} problems:\n{}",
        problems.len(),
        problems.join("\n")
    );
}

#[test]
fn the_graph_is_not_vacuous() {
    // A parser that found no edges would pass every check above.
    let krate = Crate::load("lib.rs");
    let edges = krate.edges();
    assert!(
        krate.modules.len() > 50,
        "only {} modules found",
        krate.modules.len()
    );
    assert!(edges.len() > 200, "only {} import edges found", edges.len());
    let layers = documented_layers();
    assert!(layers.len() >= 5, "only {} layers documented", layers.len());
}

#[test]
fn cycles_and_upward_imports_are_detected() {
    // The detectors themselves, on a made-up graph: a → b → c → a is one
    // component; d → a is not part of it.
    let found = cycles(4, &[(0, 1), (1, 2), (2, 0), (3, 0)]);
    assert_eq!(found, vec![vec![0, 1, 2]]);
    assert!(cycles(3, &[(0, 1), (1, 2)]).is_empty());

    let layers = vec![
        vec![vec!["noise".to_string()], vec!["texture".to_string()]],
        vec![vec!["render".to_string()]],
        vec![vec!["render".to_string(), "studies".to_string()]],
    ];
    assert_eq!(
        place(&layers, &["render".into(), "film".into()]).unwrap().0,
        1
    );
    assert_eq!(
        place(&layers, &["render".into(), "studies".into(), "x".into()])
            .unwrap()
            .0,
        2
    );
    assert!(place(&layers, &["vm".into()]).is_none());
}

#[test]
fn use_trees_expand_to_every_path() {
    let paths: Vec<String> = expand_use_tree("crate::a::{b, c::{self, D as E}, f::G}")
        .into_iter()
        .map(|(p, name)| format!("{}={name}", p.join("::")))
        .collect();
    assert_eq!(
        paths,
        [
            "crate::a::b=b",
            "crate::a::c=c",
            "crate::a::c::D=E",
            "crate::a::f::G=G"
        ]
    );
    let blanked = blank_comments_and_strings("let s = \"crate::x\"; // crate::y\nuse crate::z;");
    assert!(!blanked.contains("crate::x") && !blanked.contains("crate::y"));
    assert!(blanked.contains("use crate::z;"));
}
