//! A reader of a crate's module tree good enough for import checks: files to module paths,
//! comments and literals removed, `use` trees and `crate::`/`super::`/`self::`/child-module
//! paths collected, inline modules (`mod tests { ... }`) tracked, paths resolved through
//! `pub use` re-exports to the defining file.

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

/// A module path from the crate root: `["sweep", "spec"]`.
pub type ModulePath = Vec<String>;

/// One import of a file.
#[derive(Clone, Debug)]
pub struct Edge {
    /// Module of the importing file.
    pub from: ModulePath,
    /// Module of the file that defines what is imported.
    pub to: ModulePath,
    /// The importing file, relative to the source root.
    pub file: String,
    /// The path as written (`crate::model::system::Model`).
    pub written: String,
}

/// The files of a crate and their imports.
#[derive(Debug, Default)]
pub struct Graph {
    /// Every file module (not the crate root).
    pub modules: BTreeSet<ModulePath>,
    /// Imports between different files (re-exports of a module root's own children left out).
    pub edges: Vec<Edge>,
}

impl Graph {
    /// Import cycles, each as a line naming the module, its members in the cycle and the
    /// imports that close it. An import from file `a` to file `b` joins the two children of
    /// their closest common module that hold them (`sweep::input::spec` -> `model::aircraft` joins the
    /// top-level `sweep` and `model`; `cli::commands` -> `cli::convert` joins the siblings
    /// `commands` and `convert` of `cli`), so cycles are found between top-level modules,
    /// between sub-modules of one module and between sibling files. A module's root file
    /// (`mod.rs`) and its children use each other by design (the children take the types the
    /// root declares, the root calls into the children): such parent-child imports join no
    /// siblings and are not cycles.
    pub fn cycles(&self) -> Vec<String> {
        // Per common module: the sibling graph and the imports behind each of its edges.
        let mut levels: BTreeMap<ModulePath, BTreeMap<(String, String), Vec<&Edge>>> =
            BTreeMap::new();
        for e in &self.edges {
            let common = e.from.iter().zip(&e.to).take_while(|(a, b)| a == b).count();
            if common == e.from.len() || common == e.to.len() {
                continue;
            }
            levels
                .entry(e.from[..common].to_vec())
                .or_default()
                .entry((e.from[common].clone(), e.to[common].clone()))
                .or_default()
                .push(e);
        }
        let mut out = Vec::new();
        for (module, level) in &levels {
            let names: Vec<&String> = level
                .keys()
                .flat_map(|(a, b)| [a, b])
                .collect::<BTreeSet<_>>()
                .into_iter()
                .collect();
            let index: BTreeMap<&String, usize> =
                names.iter().enumerate().map(|(i, n)| (*n, i)).collect();
            let mut next = vec![BTreeSet::new(); names.len()];
            for (a, b) in level.keys() {
                next[index[a]].insert(index[b]);
            }
            for group in strongly_connected(&next) {
                if group.len() < 2 {
                    continue;
                }
                let members: BTreeSet<&String> = group.iter().map(|&i| names[i]).collect();
                let mut why: Vec<String> = level
                    .iter()
                    .filter(|((a, b), _)| members.contains(a) && members.contains(b))
                    .flat_map(|(_, edges)| {
                        edges
                            .iter()
                            .map(|e| format!("{} uses {}", e.file, e.written))
                    })
                    .collect();
                why.sort();
                why.dedup();
                let place = if module.is_empty() {
                    "the crate".to_string()
                } else {
                    format!("module {}", module.join("::"))
                };
                let members: Vec<&str> = members.iter().map(|m| m.as_str()).collect();
                out.push(format!(
                    "in {place}: {}: {}",
                    members.join(" <-> "),
                    why.join("; ")
                ));
            }
        }
        out
    }
}

/// Tarjan's algorithm (iterative), groups in no particular order.
fn strongly_connected(next: &[BTreeSet<usize>]) -> Vec<Vec<usize>> {
    struct State {
        order: Vec<usize>,
        low: Vec<usize>,
        on_stack: Vec<bool>,
        stack: Vec<usize>,
        counter: usize,
        /// Nodes being visited, with the successors still to look at.
        work: Vec<(usize, Vec<usize>)>,
    }
    impl State {
        fn enter(&mut self, v: usize, next: &BTreeSet<usize>) {
            self.order[v] = self.counter;
            self.low[v] = self.counter;
            self.counter += 1;
            self.stack.push(v);
            self.on_stack[v] = true;
            self.work.push((v, next.iter().copied().collect()));
        }
    }
    let n = next.len();
    let mut st = State {
        order: vec![usize::MAX; n],
        low: vec![0; n],
        on_stack: vec![false; n],
        stack: Vec::new(),
        counter: 0,
        work: Vec::new(),
    };
    let mut groups = Vec::new();
    for root in 0..n {
        if st.order[root] != usize::MAX {
            continue;
        }
        st.enter(root, &next[root]);
        while let Some((v, pending)) = st.work.last_mut() {
            let v = *v;
            if let Some(w) = pending.pop() {
                if st.order[w] == usize::MAX {
                    st.enter(w, &next[w]);
                } else if st.on_stack[w] {
                    st.low[v] = st.low[v].min(st.order[w]);
                }
                continue;
            }
            st.work.pop();
            if let Some(&(parent, _)) = st.work.last() {
                st.low[parent] = st.low[parent].min(st.low[v]);
            }
            if st.low[v] == st.order[v] {
                let mut group = Vec::new();
                while let Some(w) = st.stack.pop() {
                    st.on_stack[w] = false;
                    group.push(w);
                    if w == v {
                        break;
                    }
                }
                groups.push(group);
            }
        }
    }
    groups
}

/// Reads every `.rs` file below `src` (the crate root `lib.rs`; `main.rs`, a crate of its own,
/// is left out) and resolves its imports.
pub fn analyze(src: &Path) -> Graph {
    let mut files = BTreeMap::new();
    collect_files(src, src, &mut files);
    let mut graph = Graph {
        modules: files.keys().filter(|m| !m.is_empty()).cloned().collect(),
        ..Graph::default()
    };
    let scans: BTreeMap<ModulePath, FileScan> = files
        .iter()
        .map(|(module, rel)| {
            let text = std::fs::read_to_string(src.join(rel)).unwrap();
            (module.clone(), scan_file(&strip(&text), module))
        })
        .collect();
    let resolver = Resolver {
        files: &files,
        scans: &scans,
    };
    for (module, scan) in &scans {
        for reference in &scan.references {
            if reference.facade {
                continue;
            }
            let Some(target) = resolver.resolve(&reference.absolute, 0) else {
                continue;
            };
            if &target != module {
                graph.edges.push(Edge {
                    from: module.clone(),
                    to: target,
                    file: files[module].clone(),
                    written: reference.written.clone(),
                });
            }
        }
    }
    graph
}

fn collect_files(root: &Path, dir: &Path, out: &mut BTreeMap<ModulePath, String>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            collect_files(root, &path, out);
            continue;
        }
        if path.extension().is_none_or(|x| x != "rs") {
            continue;
        }
        let rel = path.strip_prefix(root).unwrap();
        let mut module: ModulePath = rel
            .iter()
            .map(|s| s.to_string_lossy().trim_end_matches(".rs").to_string())
            .collect();
        match module.last().map(String::as_str) {
            Some("mod") => {
                module.pop();
            }
            Some("lib") if module.len() == 1 => module.clear(),
            Some("main") if module.len() == 1 => continue,
            _ => {}
        }
        out.insert(module, rel.to_string_lossy().into_owned());
    }
}

/// The source with comments, string and character literals blanked (lifetimes kept).
pub fn strip(text: &str) -> String {
    let c: Vec<char> = text.chars().collect();
    let mut out = String::with_capacity(text.len());
    let mut i = 0;
    while i < c.len() {
        if c[i] == '/' && c.get(i + 1) == Some(&'/') {
            while i < c.len() && c[i] != '\n' {
                i += 1;
            }
        } else if c[i] == '/' && c.get(i + 1) == Some(&'*') {
            let mut depth = 0;
            while i < c.len() {
                if c[i] == '/' && c.get(i + 1) == Some(&'*') {
                    depth += 1;
                    i += 2;
                } else if c[i] == '*' && c.get(i + 1) == Some(&'/') {
                    depth -= 1;
                    i += 2;
                    if depth == 0 {
                        break;
                    }
                } else {
                    i += 1;
                }
            }
            out.push(' ');
        } else if c[i] == 'r'
            && (c.get(i + 1) == Some(&'"') || c.get(i + 1) == Some(&'#'))
            && (i == 0 || !is_ident(c[i - 1]) || c[i - 1] == 'b')
            && raw_string_end(&c, i).is_some()
        {
            i = raw_string_end(&c, i).unwrap();
            out.push_str("\"\"");
        } else if c[i] == '"' {
            i += 1;
            while i < c.len() && c[i] != '"' {
                i += if c[i] == '\\' { 2 } else { 1 };
            }
            i += 1;
            out.push_str("\"\"");
        } else if c[i] == '\'' {
            // A character literal: 'x', '\n', '\u{..}'; otherwise a lifetime or label.
            if c.get(i + 1) == Some(&'\\') {
                i += 3;
                while i < c.len() && c[i] != '\'' {
                    i += 1;
                }
                i += 1;
                out.push_str("' '");
            } else if c.get(i + 2) == Some(&'\'') {
                i += 3;
                out.push_str("' '");
            } else {
                out.push('\'');
                i += 1;
            }
        } else {
            out.push(c[i]);
            i += 1;
        }
    }
    out
}

/// Where the raw string `r#*"..."#*` starting at `i` ends (the index after it).
fn raw_string_end(c: &[char], i: usize) -> Option<usize> {
    let mut j = i + 1;
    let mut hashes = 0;
    while c.get(j) == Some(&'#') {
        hashes += 1;
        j += 1;
    }
    if c.get(j) != Some(&'"') {
        return None;
    }
    j += 1;
    while j < c.len() {
        if c[j] == '"' && (0..hashes).all(|k| c.get(j + 1 + k) == Some(&'#')) {
            return Some(j + 1 + hashes);
        }
        j += 1;
    }
    None
}

fn is_ident(ch: char) -> bool {
    ch.is_alphanumeric() || ch == '_'
}

#[derive(Clone, Debug, PartialEq)]
enum Token {
    Ident(String),
    PathSep,
    Open,
    Close,
    Semi,
    Comma,
    Star,
    Other,
}

fn tokens(code: &str) -> Vec<Token> {
    let c: Vec<char> = code.chars().collect();
    let mut out = Vec::new();
    let mut i = 0;
    while i < c.len() {
        let ch = c[i];
        if is_ident(ch) {
            let start = i;
            while i < c.len() && is_ident(c[i]) {
                i += 1;
            }
            out.push(Token::Ident(c[start..i].iter().collect()));
            continue;
        }
        i += 1;
        out.push(match ch {
            ':' if c.get(i) == Some(&':') => {
                i += 1;
                Token::PathSep
            }
            '{' => Token::Open,
            '}' => Token::Close,
            ';' => Token::Semi,
            ',' => Token::Comma,
            '*' => Token::Star,
            c if c.is_whitespace() => continue,
            _ => Token::Other,
        });
    }
    out
}

/// A path a file refers to, made absolute (from the crate root) where its start says how.
#[derive(Clone, Debug)]
struct Reference {
    absolute: Vec<String>,
    written: String,
    /// A module root's `pub use` of one of its own descendants.
    facade: bool,
}

#[derive(Debug, Default)]
struct FileScan {
    references: Vec<Reference>,
    /// `pub use` names of the file's module (outside inline modules): name -> absolute path.
    reexports: BTreeMap<String, Vec<String>>,
    /// Inline modules (`mod tests { }`), as module paths.
    inline_modules: BTreeSet<ModulePath>,
}

/// One leaf of a use tree: its path, the name it binds (`None` for a glob).
fn use_leaves(
    t: &[Token],
    i: &mut usize,
    prefix: &[String],
    out: &mut Vec<(Vec<String>, Option<String>)>,
) {
    let mut path = prefix.to_vec();
    loop {
        match t.get(*i) {
            Some(Token::Ident(s)) if s == "as" => {
                *i += 1;
                if let Some(Token::Ident(alias)) = t.get(*i) {
                    *i += 1;
                    let name = if path.last().is_some_and(|l| l == "self") {
                        path.pop();
                        alias.clone()
                    } else {
                        alias.clone()
                    };
                    out.push((path, Some(name)));
                }
                return;
            }
            Some(Token::Ident(s)) => {
                path.push(s.clone());
                *i += 1;
                if t.get(*i) == Some(&Token::PathSep) {
                    *i += 1;
                    continue;
                }
                if t.get(*i) == Some(&Token::Ident("as".into())) {
                    continue;
                }
                if path.last().is_some_and(|l| l == "self") {
                    path.pop();
                }
                let name = path.last().cloned();
                out.push((path, name));
                return;
            }
            Some(Token::Star) => {
                *i += 1;
                out.push((path, None));
                return;
            }
            Some(Token::Open) => {
                *i += 1;
                loop {
                    match t.get(*i) {
                        Some(Token::Close) => {
                            *i += 1;
                            return;
                        }
                        Some(Token::Comma) => *i += 1,
                        None => return,
                        _ => use_leaves(t, i, &path, out),
                    }
                }
            }
            _ => return,
        }
    }
}

/// Absolute form of `path` written in module `context`, if its start says where it is
/// (`crate`, `self`, `super`, or a child module of the context): `None` for other crates and
/// local names.
fn absolute(
    path: &[String],
    context: &[String],
    is_child: &dyn Fn(&[String]) -> bool,
) -> Option<Vec<String>> {
    let first = path.first()?;
    let mut base: Vec<String> = context.to_vec();
    let rest = match first.as_str() {
        "crate" => {
            base.clear();
            &path[1..]
        }
        "self" => &path[1..],
        "super" => {
            let mut k = 0;
            while path.get(k).is_some_and(|s| s == "super") {
                base.pop()?;
                k += 1;
            }
            &path[k..]
        }
        _ => {
            let mut child = context.to_vec();
            child.push(first.clone());
            if !is_child(&child) {
                return None;
            }
            path
        }
    };
    base.extend(rest.iter().cloned());
    Some(base)
}

fn scan_file(code: &str, module: &ModulePath) -> FileScan {
    let t = tokens(code);
    let mut scan = FileScan::default();
    // Inline modules first (their names resolve relative paths too).
    let mut stack: Vec<(String, usize)> = Vec::new();
    let mut depth = 0;
    let mut contexts = Vec::with_capacity(t.len());
    let mut i = 0;
    while i < t.len() {
        let context: ModulePath = module
            .iter()
            .cloned()
            .chain(stack.iter().map(|(n, _)| n.clone()))
            .collect();
        if let (Token::Ident(m), Some(Token::Ident(name)), Some(Token::Open)) =
            (&t[i], t.get(i + 1), t.get(i + 2))
        {
            if m == "mod" {
                let mut inner = context.clone();
                inner.push(name.clone());
                scan.inline_modules.insert(inner);
                contexts.push(context.clone());
                contexts.push(context.clone());
                contexts.push(context);
                depth += 1;
                stack.push((name.clone(), depth));
                i += 3;
                continue;
            }
        }
        match t[i] {
            Token::Open => depth += 1,
            Token::Close => {
                if stack.last().is_some_and(|(_, d)| *d == depth) {
                    stack.pop();
                }
                depth -= 1;
            }
            _ => {}
        }
        contexts.push(context);
        i += 1;
    }
    let inline = scan.inline_modules.clone();
    let is_child = |m: &[String]| inline.contains(m);
    let mut i = 0;
    while i < t.len() {
        let context = &contexts[i];
        let at_file_level = context == module;
        if t[i] == Token::Ident("use".into()) {
            let public = i > 0
                && (t[i - 1] == Token::Ident("pub".into())
                    || (i >= 4
                        && t[i - 4] == Token::Ident("pub".into())
                        && t[i - 1] == Token::Other));
            i += 1;
            let mut leaves = Vec::new();
            use_leaves(&t, &mut i, &[], &mut leaves);
            for (path, name) in leaves {
                let written = path.join("::");
                // Relative `use` paths of child files are resolved later (the child may be a
                // file module): keep every path, marking which start is relative.
                let abs = absolute(&path, context, &|_| true);
                let Some(abs) = abs else { continue };
                let facade = public
                    && at_file_level
                    && abs.len() > module.len()
                    && abs[..module.len()] == module[..];
                if public && at_file_level {
                    if let Some(name) = name {
                        scan.reexports.insert(name, abs.clone());
                    }
                }
                scan.references.push(Reference {
                    absolute: abs,
                    written,
                    facade,
                });
            }
            continue;
        }
        // A path in code: crate::, self::, super:: or child::.
        if let Token::Ident(first) = &t[i] {
            let after_sep = i > 0 && t[i - 1] == Token::PathSep;
            if !after_sep && t.get(i + 1) == Some(&Token::PathSep) {
                let mut path = vec![first.clone()];
                let mut j = i + 1;
                while t.get(j) == Some(&Token::PathSep) {
                    if let Some(Token::Ident(s)) = t.get(j + 1) {
                        path.push(s.clone());
                        j += 2;
                    } else {
                        break;
                    }
                }
                let relative_ok = |m: &[String]| is_child(m) || m.len() == module.len() + 1;
                if let Some(abs) = absolute(&path, context, &relative_ok) {
                    scan.references.push(Reference {
                        absolute: abs,
                        written: path.join("::"),
                        facade: false,
                    });
                }
                i = j;
                continue;
            }
        }
        i += 1;
    }
    scan
}

struct Resolver<'a> {
    files: &'a BTreeMap<ModulePath, String>,
    scans: &'a BTreeMap<ModulePath, FileScan>,
}

impl Resolver<'_> {
    /// The file module that defines what `path` names, following re-exports; `None` when the
    /// path leaves the crate's modules at once (another crate, a local name).
    fn resolve(&self, path: &[String], hops: usize) -> Option<ModulePath> {
        if hops > 16 {
            return None;
        }
        let mut module: ModulePath = Vec::new();
        for (k, seg) in path.iter().enumerate() {
            let mut child = module.clone();
            child.push(seg.clone());
            if self.files.contains_key(&child) {
                module = child;
                continue;
            }
            let scan = self.scans.get(&module)?;
            if scan.inline_modules.iter().any(|m| m.starts_with(&child)) {
                // Inside an inline module of the file: the file itself.
                return Some(module);
            }
            if let Some(target) = scan.reexports.get(seg) {
                let mut target = target.clone();
                target.extend(path[k + 1..].iter().cloned());
                return self.resolve(&target, hops + 1).or(Some(module));
            }
            // An item the module defines (or a name it imported privately: the file).
            return if k == 0 { None } else { Some(module) };
        }
        (!module.is_empty() || path.is_empty()).then_some(module)
    }
}
