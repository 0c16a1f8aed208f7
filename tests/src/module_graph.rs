//! The module graph of a crate, read from its source text, and its circles (ARCHITECTURE.md,
//! "Guard rails"): the test `architecture` of the e2e binary fails when any crate of the
//! workspace has one.
//!
//! A module is a file (`a/mod.rs` and `a.rs` are module `a`; `lib.rs` or `main.rs` is the crate
//! root). Files of `#[cfg(test)]` modules, `tests.rs` files and the separate crates of `src/bin/`
//! are left out, and so is every `#[cfg(test)]` item inside a file. An edge runs from file A to
//! file B when A uses something B defines: a path of A (in a `use` or in code) that starts with
//! `crate`, `super`, `self`, a child module's name or a name A imports, resolved item by item to
//! the file that defines its last module or item. Re-exports (`pub use`) are followed to the
//! defining file, and are not edges themselves (a facade `mod.rs` that re-exports its children's
//! items does not depend on them, as `mod child;` is no edge); a `pub use` name that the file's
//! own code uses is. So a child that uses its parent's own items has an edge to the parent, and
//! a parent that calls into that child closes a circle; both using a third file is no circle.
//! What the text alone cannot show (method calls, items reached through a glob) is not an edge,
//! except that a glob import (`use super::*`) is an edge to the glob's module.

use std::collections::{BTreeMap, BTreeSet, HashMap, HashSet};
use std::path::{Path, PathBuf};

/// One source file of a crate: its module path (empty for the crate root) and its text.
#[derive(Clone, Debug)]
pub struct SourceFile {
    /// `["commands", "eval"]` for `src/commands/eval/mod.rs` or `src/commands/eval.rs`.
    pub module: Vec<String>,
    /// The file's text.
    pub text: String,
}

/// The module path of a file at `relative` (to the crate's `src/`), or `None` for what the
/// graph leaves out: `tests.rs` files, `src/bin/`, non-Rust files. `main.rs` is the root too;
/// [`crate_sources`] leaves it out when the crate has a `lib.rs`.
#[must_use]
pub fn module_path(relative: &Path) -> Option<Vec<String>> {
    if relative.extension().is_none_or(|e| e != "rs") {
        return None;
    }
    let mut parts: Vec<String> = relative
        .with_extension("")
        .components()
        .map(|c| c.as_os_str().to_string_lossy().into_owned())
        .collect();
    if parts.first().is_some_and(|p| p == "bin") || parts.last().is_some_and(|p| p == "tests") {
        return None;
    }
    if parts.last().is_some_and(|p| p == "mod") {
        parts.pop();
    }
    if parts.len() == 1 && (parts[0] == "lib" || parts[0] == "main") {
        parts.clear();
    }
    Some(parts)
}

/// Every `*.rs` file below `dir`, sorted.
///
/// # Errors
/// A folder that cannot be listed.
pub fn rust_files(dir: &Path) -> std::io::Result<Vec<PathBuf>> {
    let mut files = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(dir) = stack.pop() {
        for entry in std::fs::read_dir(&dir)? {
            let path = entry?.path();
            if path.is_dir() {
                stack.push(path);
            } else if path.extension().is_some_and(|e| e == "rs") {
                files.push(path);
            }
        }
    }
    files.sort();
    Ok(files)
}

/// The non-test source files of the crate whose sources are in `src` (see [`module_path()`]).
///
/// # Errors
/// A file or folder that cannot be read.
pub fn crate_sources(src: &Path) -> std::io::Result<Vec<SourceFile>> {
    let has_lib = src.join("lib.rs").is_file();
    let mut files = Vec::new();
    for path in rust_files(src)? {
        let relative = path.strip_prefix(src).unwrap_or(&path);
        if has_lib && relative == Path::new("main.rs") {
            continue;
        }
        if let Some(module) = module_path(relative) {
            files.push(SourceFile {
                module,
                text: std::fs::read_to_string(&path)?,
            });
        }
    }
    Ok(files)
}

#[derive(Clone, Debug, PartialEq, Eq)]
enum Token {
    Ident(String),
    PathSep,
    Punct(char),
    Literal,
}

/// The tokens of Rust source, without comments, string and character literals (as one
/// [`Token::Literal`]), lifetimes and white space.
fn lex(source: &str) -> Vec<Token> {
    let chars: Vec<char> = source.chars().collect();
    let mut tokens = Vec::new();
    let mut i = 0;
    let at = |k: usize| chars.get(k).copied().unwrap_or('\0');
    while i < chars.len() {
        let c = chars[i];
        if c.is_whitespace() {
            i += 1;
        } else if c == '/' && at(i + 1) == '/' {
            while i < chars.len() && chars[i] != '\n' {
                i += 1;
            }
        } else if c == '/' && at(i + 1) == '*' {
            let mut depth = 0;
            while i < chars.len() {
                if chars[i] == '/' && at(i + 1) == '*' {
                    depth += 1;
                    i += 2;
                } else if chars[i] == '*' && at(i + 1) == '/' {
                    depth -= 1;
                    i += 2;
                    if depth == 0 {
                        break;
                    }
                } else {
                    i += 1;
                }
            }
        } else if let Some(end) = raw_string_end(&chars, i) {
            tokens.push(Token::Literal);
            i = end;
        } else if c == '"' || ((c == 'b' || c == 'c') && at(i + 1) == '"') {
            i += if c == '"' { 1 } else { 2 };
            while i < chars.len() && chars[i] != '"' {
                i += if chars[i] == '\\' { 2 } else { 1 };
            }
            i += 1;
            tokens.push(Token::Literal);
        } else if c == '\'' || (c == 'b' && at(i + 1) == '\'') {
            let start = if c == '\'' { i + 1 } else { i + 2 };
            if at(start) == '\\' {
                i = start + 2;
                while i < chars.len() && chars[i] != '\'' {
                    i += 1;
                }
                i += 1;
                tokens.push(Token::Literal);
            } else if at(start + 1) == '\'' {
                i = start + 2;
                tokens.push(Token::Literal);
            } else {
                // A lifetime or label.
                i = start;
                while i < chars.len() && (chars[i].is_alphanumeric() || chars[i] == '_') {
                    i += 1;
                }
            }
        } else if c.is_alphabetic() || c == '_' {
            let mut start = i;
            if c == 'r' && at(i + 1) == '#' {
                start += 2;
                i += 2;
            }
            while i < chars.len() && (chars[i].is_alphanumeric() || chars[i] == '_') {
                i += 1;
            }
            tokens.push(Token::Ident(chars[start..i].iter().collect()));
        } else if c.is_ascii_digit() {
            while i < chars.len() && (chars[i].is_alphanumeric() || chars[i] == '_') {
                i += 1;
            }
            tokens.push(Token::Literal);
        } else if c == ':' && at(i + 1) == ':' {
            tokens.push(Token::PathSep);
            i += 2;
        } else {
            tokens.push(Token::Punct(c));
            i += 1;
        }
    }
    tokens
}

/// Where a raw string literal (`r"…"`, `r#"…"#`, `br#"…"#`, `cr"…"`) starting at `i` ends.
fn raw_string_end(chars: &[char], i: usize) -> Option<usize> {
    let mut k = i;
    if matches!(chars.get(k), Some('b' | 'c')) {
        k += 1;
    }
    if chars.get(k) != Some(&'r') {
        return None;
    }
    k += 1;
    let mut hashes = 0;
    while chars.get(k) == Some(&'#') {
        hashes += 1;
        k += 1;
    }
    if chars.get(k) != Some(&'"') {
        return None;
    }
    k += 1;
    while k < chars.len() {
        if chars[k] == '"' && (1..=hashes).all(|h| chars.get(k + h) == Some(&'#')) {
            return Some(k + 1 + hashes);
        }
        k += 1;
    }
    Some(chars.len())
}

/// One name a `use` declaration brings in: the path as written, the local name (`None` for a
/// glob), and whether it is a re-export (`pub`, `pub(crate)`, ...).
#[derive(Clone, Debug, PartialEq, Eq)]
struct UseEntry {
    path: Vec<String>,
    name: Option<String>,
    public: bool,
}

/// What one file defines, imports and names.
#[derive(Clone, Debug, Default)]
struct ModuleInfo {
    /// Functions, constants and statics (the value namespace).
    values: HashSet<String>,
    /// Types, traits, inline modules and macros.
    types: HashSet<String>,
    /// Child modules declared `#[cfg(test)]`.
    test_children: HashSet<String>,
    uses: Vec<UseEntry>,
    /// Paths of two or more segments in code (outside `use`).
    code_paths: Vec<Vec<String>>,
    /// Every identifier in code (outside `use`).
    idents: HashSet<String>,
}

fn is_ident(token: Option<&Token>, name: &str) -> bool {
    matches!(token, Some(Token::Ident(s)) if s == name)
}

/// The index after the item starting at `i`: its `;` at depth 0, or the end of its first
/// `{ … }` block at depth 0.
fn skip_item(tokens: &[Token], mut i: usize) -> usize {
    let mut depth = 0usize;
    while i < tokens.len() {
        match tokens[i] {
            Token::Punct('(' | '[') => depth += 1,
            Token::Punct(')' | ']') => depth = depth.saturating_sub(1),
            Token::Punct('{') => depth += 1,
            Token::Punct('}') => {
                depth = depth.saturating_sub(1);
                if depth == 0 {
                    return i + 1;
                }
            }
            Token::Punct(';') if depth == 0 => return i + 1,
            _ => {}
        }
        i += 1;
    }
    i
}

/// Whether the tokens at `i` are `# [ cfg ( test ) ]`; the index after it.
fn cfg_test_at(tokens: &[Token], i: usize) -> Option<usize> {
    let pattern = [
        Token::Punct('#'),
        Token::Punct('['),
        Token::Ident("cfg".into()),
        Token::Punct('('),
        Token::Ident("test".into()),
        Token::Punct(')'),
        Token::Punct(']'),
    ];
    (tokens.get(i..i + pattern.len()) == Some(&pattern[..])).then_some(i + pattern.len())
}

/// Parses the use tree at `i` (after `use`) into `out`; returns the index after its `;`.
fn parse_use(tokens: &[Token], i: usize, public: bool, out: &mut Vec<UseEntry>) -> usize {
    fn tree(
        tokens: &[Token],
        i: &mut usize,
        mut prefix: Vec<String>,
        public: bool,
        out: &mut Vec<UseEntry>,
    ) {
        if tokens.get(*i) == Some(&Token::PathSep) {
            *i += 1;
        }
        loop {
            match tokens.get(*i) {
                Some(Token::Punct('{')) => {
                    *i += 1;
                    while *i < tokens.len() && tokens[*i] != Token::Punct('}') {
                        tree(tokens, i, prefix.clone(), public, out);
                        if tokens.get(*i) == Some(&Token::Punct(',')) {
                            *i += 1;
                        }
                    }
                    *i += 1;
                    return;
                }
                Some(Token::Punct('*')) => {
                    *i += 1;
                    out.push(UseEntry {
                        path: prefix,
                        name: None,
                        public,
                    });
                    return;
                }
                Some(Token::Ident(segment)) => {
                    *i += 1;
                    if segment != "self" || prefix.is_empty() {
                        prefix.push(segment.clone());
                    }
                    if tokens.get(*i) == Some(&Token::PathSep) {
                        *i += 1;
                        continue;
                    }
                    let mut name = prefix.last().cloned();
                    if is_ident(tokens.get(*i), "as") {
                        if let Some(Token::Ident(alias)) = tokens.get(*i + 1) {
                            name = Some(alias.clone());
                        }
                        *i += 2;
                    }
                    out.push(UseEntry {
                        path: prefix,
                        name,
                        public,
                    });
                    return;
                }
                _ => return,
            }
        }
    }
    let mut k = i;
    tree(tokens, &mut k, Vec::new(), public, out);
    while k < tokens.len() && tokens[k] != Token::Punct(';') {
        k += 1;
    }
    k + 1
}

fn scan(text: &str) -> ModuleInfo {
    const VALUES: [&str; 3] = ["fn", "const", "static"];
    const TYPES: [&str; 6] = ["struct", "enum", "trait", "type", "union", "mod"];
    let tokens = lex(text);
    let mut info = ModuleInfo::default();
    let mut i = 0;
    while i < tokens.len() {
        if let Some(mut k) = cfg_test_at(&tokens, i) {
            while tokens.get(k) == Some(&Token::Punct('#')) {
                k = skip_item_attribute(&tokens, k);
            }
            if is_ident(tokens.get(k), "pub") {
                k += 1;
            }
            if is_ident(tokens.get(k), "mod")
                && let Some(Token::Ident(name)) = tokens.get(k + 1)
            {
                info.test_children.insert(name.clone());
            }
            i = skip_item(&tokens, k);
            continue;
        }
        match &tokens[i] {
            Token::Ident(word) if word == "use" => {
                let public = i > 0
                    && (is_ident(tokens.get(i - 1), "pub")
                        || tokens.get(i - 1) == Some(&Token::Punct(')')));
                i = parse_use(&tokens, i + 1, public, &mut info.uses);
                continue;
            }
            Token::Ident(word) if word == "macro_rules" => {
                if let Some(Token::Ident(name)) = tokens.get(i + 2) {
                    info.types.insert(name.clone());
                }
            }
            Token::Ident(word)
                if VALUES.contains(&word.as_str()) || TYPES.contains(&word.as_str()) =>
            {
                if let Some(Token::Ident(name)) = tokens.get(i + 1) {
                    if VALUES.contains(&word.as_str()) {
                        info.values.insert(name.clone());
                    } else {
                        info.types.insert(name.clone());
                    }
                }
            }
            Token::Ident(first) if i == 0 || tokens[i - 1] != Token::PathSep => {
                info.idents.insert(first.clone());
                let mut path = vec![first.clone()];
                let mut k = i + 1;
                while tokens.get(k) == Some(&Token::PathSep) {
                    match tokens.get(k + 1) {
                        Some(Token::Ident(segment)) => path.push(segment.clone()),
                        _ => break,
                    }
                    k += 2;
                }
                if path.len() > 1 {
                    info.code_paths.push(path);
                }
            }
            _ => {}
        }
        i += 1;
    }
    info
}

/// The index after the attribute `# [ … ]` at `i`.
fn skip_item_attribute(tokens: &[Token], i: usize) -> usize {
    let mut depth = 0usize;
    let mut k = i + 1;
    while k < tokens.len() {
        match tokens[k] {
            Token::Punct('[') => depth += 1,
            Token::Punct(']') => {
                depth -= 1;
                if depth == 0 {
                    return k + 1;
                }
            }
            _ => {}
        }
        k += 1;
    }
    k
}

/// The modules of one crate and which uses which.
#[derive(Clone, Debug)]
pub struct ModuleGraph {
    /// Module paths (empty: the crate root), sorted.
    pub modules: Vec<Vec<String>>,
    /// `edges[a]`: the modules module `a` uses.
    pub edges: Vec<BTreeSet<usize>>,
}

/// The resolver of paths over the scanned files of one crate.
struct Resolver<'a> {
    index: &'a HashMap<Vec<String>, usize>,
    modules: &'a [Vec<String>],
    infos: &'a [ModuleInfo],
}

impl Resolver<'_> {
    fn child(&self, module: usize, name: &str) -> Option<usize> {
        let mut path = self.modules[module].clone();
        path.push(name.to_owned());
        self.index.get(&path).copied()
    }

    /// The file that defines what `path` (as written in `from`) names, and whether that is the
    /// module itself rather than one of its items. `None`: outside the crate or unknown.
    fn resolve(&self, from: usize, path: &[String], depth: usize) -> Option<(usize, bool)> {
        if depth > 16 || path.is_empty() {
            return None;
        }
        let mut module;
        let mut rest = path;
        match path[0].as_str() {
            "crate" => {
                module = *self.index.get(&Vec::new())?;
                rest = &path[1..];
            }
            "super" | "self" => {
                let mut at = self.modules[from].clone();
                while let Some(first) = rest.first() {
                    match first.as_str() {
                        "super" => {
                            at.pop()?;
                        }
                        "self" => {}
                        _ => break,
                    }
                    rest = &rest[1..];
                }
                module = *self.index.get(&at)?;
            }
            first => {
                module = from;
                if self.child(from, first).is_none() {
                    let entry = self.infos[from]
                        .uses
                        .iter()
                        .find(|u| u.name.as_deref() == Some(first))?;
                    let mut full = entry.path.clone();
                    full.extend_from_slice(&path[1..]);
                    return self.resolve(from, &full, depth + 1);
                }
            }
        }
        for (k, segment) in rest.iter().enumerate() {
            let last = k + 1 == rest.len();
            let info = &self.infos[module];
            if last && info.values.contains(segment) {
                return Some((module, false));
            }
            if let Some(child) = self.child(module, segment) {
                module = child;
                continue;
            }
            if info.types.contains(segment) || info.values.contains(segment) {
                return Some((module, false));
            }
            if let Some(entry) = info
                .uses
                .iter()
                .find(|u| u.name.as_deref() == Some(segment.as_str()))
            {
                let mut full = entry.path.clone();
                full.extend_from_slice(&rest[k + 1..]);
                return self.resolve(module, &full, depth + 1);
            }
            return Some((module, false));
        }
        Some((module, true))
    }
}

impl ModuleGraph {
    /// The graph of the crate made of `files` (see the module documentation for the edges).
    #[must_use]
    pub fn build(files: &[SourceFile]) -> Self {
        let scanned: Vec<(Vec<String>, ModuleInfo)> = files
            .iter()
            .map(|f| (f.module.clone(), scan(&f.text)))
            .collect();
        // Files of modules declared `#[cfg(test)]`, and everything below them, are left out.
        let test_roots: Vec<Vec<String>> = scanned
            .iter()
            .flat_map(|(path, info)| {
                info.test_children.iter().map(move |child| {
                    let mut p = path.clone();
                    p.push(child.clone());
                    p
                })
            })
            .collect();
        let mut kept: BTreeMap<Vec<String>, ModuleInfo> = scanned
            .into_iter()
            .filter(|(path, _)| !test_roots.iter().any(|root| path.starts_with(root)))
            .collect();
        kept.entry(Vec::new()).or_default();
        let modules: Vec<Vec<String>> = kept.keys().cloned().collect();
        let infos: Vec<ModuleInfo> = kept.into_values().collect();
        let index: HashMap<Vec<String>, usize> = modules
            .iter()
            .enumerate()
            .map(|(i, m)| (m.clone(), i))
            .collect();
        let resolver = Resolver {
            index: &index,
            modules: &modules,
            infos: &infos,
        };
        let mut edges = vec![BTreeSet::new(); modules.len()];
        for (from, info) in infos.iter().enumerate() {
            let mut add = |target: Option<(usize, bool)>, module_counts: bool| {
                if let Some((to, is_module)) = target
                    && to != from
                    && (module_counts || !is_module)
                {
                    edges[from].insert(to);
                }
            };
            for entry in &info.uses {
                match &entry.name {
                    None if !entry.public => add(resolver.resolve(from, &entry.path, 0), true),
                    Some(name) if !entry.public || info.idents.contains(name) => {
                        add(resolver.resolve(from, &entry.path, 0), false);
                    }
                    _ => {}
                }
            }
            for path in &info.code_paths {
                add(resolver.resolve(from, path, 0), true);
            }
        }
        Self { modules, edges }
    }

    /// The name of module `index`: `a::b`, or `crate` for the root.
    #[must_use]
    pub fn name(&self, index: usize) -> String {
        if self.modules[index].is_empty() {
            "crate".to_owned()
        } else {
            self.modules[index].join("::")
        }
    }

    /// The strongly connected components of two or more modules (Tarjan), each sorted by name,
    /// in the order of their first module.
    #[must_use]
    pub fn circles(&self) -> Vec<Vec<String>> {
        struct Tarjan<'a> {
            edges: &'a [BTreeSet<usize>],
            index: Vec<Option<usize>>,
            low: Vec<usize>,
            on_stack: Vec<bool>,
            stack: Vec<usize>,
            next: usize,
            components: Vec<Vec<usize>>,
        }
        impl Tarjan<'_> {
            fn visit(&mut self, v: usize) {
                self.index[v] = Some(self.next);
                self.low[v] = self.next;
                self.next += 1;
                self.stack.push(v);
                self.on_stack[v] = true;
                for &w in &self.edges[v] {
                    match self.index[w] {
                        None => {
                            self.visit(w);
                            self.low[v] = self.low[v].min(self.low[w]);
                        }
                        Some(iw) if self.on_stack[w] => self.low[v] = self.low[v].min(iw),
                        Some(_) => {}
                    }
                }
                if Some(self.low[v]) == self.index[v] {
                    let mut component = Vec::new();
                    while let Some(w) = self.stack.pop() {
                        self.on_stack[w] = false;
                        component.push(w);
                        if w == v {
                            break;
                        }
                    }
                    self.components.push(component);
                }
            }
        }
        let n = self.modules.len();
        let mut tarjan = Tarjan {
            edges: &self.edges,
            index: vec![None; n],
            low: vec![0; n],
            on_stack: vec![false; n],
            stack: Vec::new(),
            next: 0,
            components: Vec::new(),
        };
        for v in 0..n {
            if tarjan.index[v].is_none() {
                tarjan.visit(v);
            }
        }
        let mut circles: Vec<Vec<String>> = tarjan
            .components
            .into_iter()
            .filter(|c| c.len() > 1)
            .map(|c| {
                let mut names: Vec<String> = c.into_iter().map(|m| self.name(m)).collect();
                names.sort();
                names
            })
            .collect();
        circles.sort();
        circles
    }

    /// Every edge as `from -> to`, sorted (for messages and tests).
    #[must_use]
    pub fn edge_names(&self) -> Vec<String> {
        let mut out: Vec<String> = self
            .edges
            .iter()
            .enumerate()
            .flat_map(|(from, to)| {
                to.iter()
                    .map(move |&to| format!("{} -> {}", self.name(from), self.name(to)))
            })
            .collect();
        out.sort();
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn graph(files: &[(&str, &str)]) -> ModuleGraph {
        let files: Vec<SourceFile> = files
            .iter()
            .map(|(path, text)| SourceFile {
                module: module_path(Path::new(path)).expect("a module file"),
                text: (*text).to_owned(),
            })
            .collect();
        ModuleGraph::build(&files)
    }

    #[test]
    fn module_paths_from_file_paths() {
        let path = |p: &str| module_path(Path::new(p));
        assert_eq!(path("lib.rs"), Some(vec![]));
        assert_eq!(path("a/mod.rs"), Some(vec!["a".to_owned()]));
        assert_eq!(path("a/b.rs"), Some(vec!["a".to_owned(), "b".to_owned()]));
        assert_eq!(path("a/tests.rs"), None);
        assert_eq!(path("bin/tool.rs"), None);
        assert_eq!(path("shader/x.wgsl"), None);
    }

    #[test]
    fn sibling_circle_is_found() {
        // The issue's example: panels use the app's state while the app calls the panels.
        let g = graph(&[
            ("lib.rs", "mod app; mod panels;"),
            ("app.rs", "use crate::panels::draw;\npub struct UiState;"),
            ("panels/mod.rs", "mod side;\npub use side::draw;"),
            (
                "panels/side.rs",
                "use crate::app::UiState;\npub fn draw(_: &UiState) {}",
            ),
        ]);
        assert_eq!(
            g.circles(),
            vec![vec!["app".to_owned(), "panels::side".to_owned()]]
        );
    }

    #[test]
    fn a_dag_has_no_circle_and_the_expected_edges() {
        let g = graph(&[
            (
                "lib.rs",
                "pub mod a; pub mod b; pub mod c;\npub use c::Shared;",
            ),
            (
                "a.rs",
                "use super::b;\nfn f() { b::g(); let _ = crate::Shared; }",
            ),
            ("b.rs", "pub fn g() { let _: crate::c::Shared; }"),
            (
                "c.rs",
                "pub struct Shared;\n#[cfg(test)]\nmod tests { use crate::a::*; }",
            ),
        ]);
        assert!(g.circles().is_empty(), "{:?}", g.circles());
        assert_eq!(g.edge_names(), ["a -> b", "a -> c", "b -> c"]);
    }

    #[test]
    fn parent_and_child_using_each_other_is_a_circle() {
        // synth/mod.rs calls write.rs, which used mod.rs's own error type.
        let g = graph(&[
            ("lib.rs", "pub mod synth;"),
            (
                "synth/mod.rs",
                "pub mod write;\npub enum SynthError {}\npub fn run() { write::all(); }",
            ),
            ("synth/write.rs", "use super::SynthError;\npub fn all() {}"),
        ]);
        assert_eq!(
            g.circles(),
            vec![vec!["synth".to_owned(), "synth::write".to_owned()]]
        );
    }

    #[test]
    fn facade_reexports_and_mod_declarations_are_no_edges() {
        let g = graph(&[
            ("lib.rs", "pub mod synth;"),
            (
                "synth/mod.rs",
                "pub mod scene; pub mod write;\npub use scene::SynthScene;\npub use write::all;",
            ),
            ("synth/scene.rs", "pub struct SynthScene;"),
            (
                "synth/write.rs",
                "use super::SynthScene;\npub fn all(_: &SynthScene) {}",
            ),
        ]);
        assert!(g.circles().is_empty());
        assert_eq!(g.edge_names(), ["synth::write -> synth::scene"]);
    }

    #[test]
    fn test_code_strings_and_comments_make_no_edges() {
        let g = graph(&[
            ("lib.rs", "mod a; mod b;\n#[cfg(test)]\nmod testing;"),
            (
                "a.rs",
                "// crate::b::f\nconst S: &str = \"crate::b::f\";\nconst R: &str = r#\"super::b::f\"#;\n\
                 fn g<'a>(_: &'a str) -> char { '{' }\n#[cfg(test)]\nmod tests { fn t() { crate::b::f(); } }",
            ),
            ("b.rs", "pub fn f() { crate::a::g(\"\"); }"),
            (
                "testing.rs",
                "pub fn h() { crate::b::f(); crate::a::g(\"\"); }",
            ),
        ]);
        assert_eq!(g.edge_names(), ["b -> a"]);
    }

    #[test]
    fn use_groups_aliases_and_globs_are_followed() {
        let g = graph(&[
            ("lib.rs", "mod a; mod b; mod c; mod d;"),
            (
                "a.rs",
                "use crate::{b::{self, B as Bee}, c};\nfn f() { c::h(); }",
            ),
            ("b.rs", "pub struct B;"),
            ("c.rs", "pub fn h() {}"),
            ("d.rs", "use super::a::*;"),
        ]);
        assert_eq!(g.edge_names(), ["a -> b", "a -> c", "d -> a"]);
    }

    #[test]
    fn circles_are_listed_with_all_their_modules() {
        let g = graph(&[
            ("lib.rs", "mod a; mod b; mod c;"),
            ("a.rs", "pub fn a() { crate::b::b(); }"),
            ("b.rs", "pub fn b() { crate::c::c(); }"),
            ("c.rs", "pub fn c() { crate::a::a(); }"),
        ]);
        assert_eq!(g.circles(), vec![vec!["a", "b", "c"]]);
    }
}
