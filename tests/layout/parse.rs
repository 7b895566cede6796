//! The layout test's reader of Rust source: a tokenizer, a crate's module tree with each
//! module's items and `use`s, and the resolution of paths through it (see `main.rs` for the rule
//! it checks).

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// A token of Rust source: an identifier or keyword, `::`, or one punctuation character
/// (literals become `"`, lifetimes `'`).
#[derive(Debug, Clone, PartialEq)]
pub enum Tok {
    Ident(String),
    Path,
    Punct(char),
}

/// The tokens of `src`, without comments, whitespace and the contents of literals.
fn tokenize(src: &str) -> Vec<Tok> {
    let c: Vec<char> = src.chars().collect();
    let (mut out, mut i) = (Vec::new(), 0);
    let ident_char = |ch: char| ch.is_alphanumeric() || ch == '_';
    while i < c.len() {
        let (ch, next) = (c[i], c.get(i + 1).copied().unwrap_or(' '));
        if ch.is_whitespace() {
            i += 1;
        } else if ch == '/' && next == '/' {
            while i < c.len() && c[i] != '\n' {
                i += 1;
            }
        } else if ch == '/' && next == '*' {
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
        } else if let Some(end) = raw_string_end(&c, i) {
            out.push(Tok::Punct('"'));
            i = end;
        } else if ch == '"' || ((ch == 'b' || ch == 'c') && next == '"') {
            i += if ch == '"' { 1 } else { 2 };
            while i < c.len() && c[i] != '"' {
                i += if c[i] == '\\' { 2 } else { 1 };
            }
            out.push(Tok::Punct('"'));
            i += 1;
        } else if ch == '\'' || (ch == 'b' && next == '\'') {
            i += if ch == '\'' { 1 } else { 2 };
            let is_char = c.get(i) == Some(&'\\') || c.get(i + 1) == Some(&'\'');
            if is_char {
                while i < c.len() && c[i] != '\'' {
                    i += if c[i] == '\\' { 2 } else { 1 };
                }
                i += 1;
                out.push(Tok::Punct('"'));
            } else {
                while i < c.len() && ident_char(c[i]) {
                    i += 1;
                }
                out.push(Tok::Punct('\''));
            }
        } else if ch.is_ascii_digit() {
            while i < c.len() && (ident_char(c[i]) || (c[i] == '.' && next_is_digit(&c, i))) {
                i += 1;
            }
            out.push(Tok::Punct('0'));
        } else if ident_char(ch) {
            if ch == 'r' && next == '#' {
                i += 2;
            }
            let start = i;
            while i < c.len() && ident_char(c[i]) {
                i += 1;
            }
            out.push(Tok::Ident(c[start..i].iter().collect()));
        } else if ch == ':' && next == ':' {
            out.push(Tok::Path);
            i += 2;
        } else {
            out.push(Tok::Punct(ch));
            i += 1;
        }
    }
    out
}

fn next_is_digit(c: &[char], i: usize) -> bool {
    c.get(i + 1).is_some_and(char::is_ascii_digit)
}

/// Where a raw string literal (`r"…"`, `r#"…"#`, `br#"…"#`) that starts at `i` ends.
fn raw_string_end(c: &[char], i: usize) -> Option<usize> {
    let mut j = i;
    if c.get(j) == Some(&'b') || c.get(j) == Some(&'c') {
        j += 1;
    }
    if c.get(j) != Some(&'r') {
        return None;
    }
    j += 1;
    let hashes = c[j..].iter().take_while(|&&h| h == '#').count();
    j += hashes;
    if c.get(j) != Some(&'"') {
        return None;
    }
    j += 1;
    while j < c.len() {
        if c[j] == '"'
            && c[j + 1..]
                .iter()
                .take(hashes)
                .filter(|&&h| h == '#')
                .count()
                == hashes
        {
            return Some(j + 1 + hashes);
        }
        j += 1;
    }
    Some(c.len())
}

/// One name a `use` brings into a module: `local` stands for `path` (`*` for a glob).
#[derive(Debug, Clone)]
struct Binding {
    local: String,
    path: Vec<String>,
    public: bool,
}

/// A module of a crate: its file, its own items (by name) and child modules, its `use`s.
#[derive(Debug, Default)]
struct Module {
    file: usize,
    parent: Option<usize>,
    /// The folder its `mod child;` files are in.
    dir: PathBuf,
    items: BTreeSet<String>,
    children: BTreeMap<String, usize>,
    uses: Vec<Binding>,
}

/// A crate's files (each path, its tokens, and the module each token is in) and modules.
#[derive(Debug, Default)]
pub struct Crate {
    /// Path, tokens, and each token's module ([`NOT_CODE`] for a token that names nothing).
    pub files: Vec<(PathBuf, Vec<Tok>, Vec<usize>)>,
    modules: Vec<Module>,
}

/// The module of a token that is not a reference: a `use` line (read on its own), a variant's
/// name.
const NOT_CODE: usize = usize::MAX;

/// What a path names: a module, or an item defined in a file.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Target {
    Module(usize),
    Item(usize),
}

const ITEM_KEYWORDS: [&str; 8] = [
    "fn", "struct", "enum", "trait", "type", "const", "static", "union",
];

impl Crate {
    /// The crate whose root file is `root` (a `lib.rs` or `main.rs`), with every file its
    /// `mod` lines reach.
    pub fn read(root: &Path) -> Crate {
        let mut krate = Crate::default();
        let dir = root.parent().unwrap().to_path_buf();
        krate.add_file(root, None, dir);
        krate
    }

    fn add_file(&mut self, path: &Path, parent: Option<usize>, dir: PathBuf) -> usize {
        let src = std::fs::read_to_string(path).unwrap();
        let toks = tokenize(&src);
        let file = self.files.len();
        self.files
            .push((path.to_path_buf(), Vec::new(), Vec::new()));
        let module = self.add_module(file, parent, dir);
        let owners = self.parse(file, module, &toks);
        self.files[file].1 = toks;
        self.files[file].2 = owners;
        module
    }

    fn add_module(&mut self, file: usize, parent: Option<usize>, dir: PathBuf) -> usize {
        self.modules.push(Module {
            file,
            parent,
            dir,
            ..Module::default()
        });
        self.modules.len() - 1
    }

    /// Reads the items, modules and `use`s of a file; returns each token's module.
    fn parse(&mut self, file: usize, module: usize, toks: &[Tok]) -> Vec<usize> {
        // (module, brace depth of its body) for the file's module and its inline modules.
        let mut stack = vec![(module, 0usize)];
        let (mut depth, mut i) = (0usize, 0);
        let mut owners = vec![module; toks.len()];
        while i < toks.len() {
            let (current, base) = *stack.last().unwrap();
            if owners[i] != NOT_CODE {
                owners[i] = current;
            }
            let at_top = depth == base;
            match (&toks[i], toks.get(i + 1), toks.get(i + 2)) {
                (Tok::Punct('{'), ..) => depth += 1,
                (Tok::Punct('}'), ..) => {
                    depth = depth.saturating_sub(1);
                    if stack.len() > 1 && depth < base {
                        stack.pop();
                    }
                }
                (Tok::Ident(kw), ..) if kw == "use" => {
                    let end = self.read_use(current, toks, i);
                    owners[i..end].fill(NOT_CODE);
                    i = end;
                    continue;
                }
                (Tok::Ident(kw), Some(Tok::Ident(name)), next) if kw == "mod" && at_top => {
                    let dir = self.modules[current].dir.join(name);
                    let child = if next == Some(&Tok::Punct('{')) {
                        stack.push((self.modules.len(), depth + 1));
                        self.add_module(file, Some(current), dir)
                    } else {
                        self.mod_file(current, name)
                    };
                    self.modules[current].children.insert(name.clone(), child);
                    i += 2;
                    continue;
                }
                (Tok::Ident(kw), ..) if kw == "enum" => {
                    for k in variant_names(toks, i) {
                        owners[k] = NOT_CODE;
                    }
                }
                _ => {}
            }
            if at_top {
                self.modules[current].items.extend(item_names(toks, i));
            }
            i += 1;
        }
        owners
    }

    /// Reads the `use` at `i` into `module`'s bindings; returns where it ends.
    fn read_use(&mut self, module: usize, toks: &[Tok], i: usize) -> usize {
        let public = is_public(toks, i);
        let end = toks[i..]
            .iter()
            .position(|t| *t == Tok::Punct(';'))
            .map_or(toks.len(), |p| i + p);
        let mut bindings = Vec::new();
        use_tree(&toks[i + 1..end], &mut Vec::new(), &mut bindings, public);
        self.modules[module].uses.extend(bindings);
        end
    }

    /// Reads the file of `mod name;` in `module`.
    fn mod_file(&mut self, module: usize, name: &str) -> usize {
        let dir = self.modules[module].dir.clone();
        let flat = dir.join(format!("{name}.rs"));
        let nested = dir.join(name).join("mod.rs");
        let path = if flat.exists() { flat } else { nested };
        assert!(
            path.exists(),
            "no file for `mod {name};` in {}",
            dir.display()
        );
        self.add_file(&path, Some(module), dir.join(name))
    }

    /// What `path` names, seen from `module` (`None`: outside the crate, or not an item).
    fn resolve(&self, module: usize, path: &[String], hops: u32) -> Option<Target> {
        let (first, rest) = path.split_first()?;
        let mut at = match first.as_str() {
            "crate" => Target::Module(0),
            "self" => Target::Module(module),
            "super" => Target::Module(self.modules[module].parent?),
            name => self.lookup(module, name, hops)?,
        };
        for segment in rest {
            let Target::Module(m) = at else { break };
            at = match segment.as_str() {
                "super" => Target::Module(self.modules[m].parent?),
                "self" => at,
                name => self.lookup(m, name, hops)?,
            };
        }
        Some(at)
    }

    /// `name` in `module`: its own item or child, or what one of its `use`s brings in.
    fn lookup(&self, module: usize, name: &str, hops: u32) -> Option<Target> {
        let m = &self.modules[module];
        if hops > 16 {
            return None;
        }
        if m.items.contains(name) {
            return Some(Target::Item(m.file));
        }
        if let Some(&child) = m.children.get(name) {
            return Some(Target::Module(child));
        }
        let named = m.uses.iter().filter(|b| b.local == name);
        let globs = m.uses.iter().filter(|b| b.local == "*");
        for b in named {
            if let Some(t) = self.resolve(module, &b.path, hops + 1) {
                return Some(t);
            }
        }
        for b in globs {
            if let Some(Target::Module(g)) = self.resolve(module, &b.path, hops + 1)
                && g != module
                && let Some(t) = self.lookup(g, name, hops + 1)
            {
                return Some(t);
            }
        }
        None
    }

    /// Every file's dependencies: (from, to) -> the names that make the edge.
    pub fn edges(&self) -> BTreeMap<(usize, usize), BTreeSet<String>> {
        let mut edges = BTreeMap::new();
        let mut add = |from: usize, target: Option<Target>, name: &str| {
            if let Some(Target::Item(to)) = target
                && to != from
            {
                edges
                    .entry((from, to))
                    .or_insert_with(BTreeSet::new)
                    .insert(name.to_string());
            }
        };
        // A `use` that is not a re-export is there to be used.
        for (id, m) in self.modules.iter().enumerate() {
            for b in m.uses.iter().filter(|b| !b.public && b.local != "*") {
                add(m.file, self.resolve(id, &b.path, 0), &b.path.join("::"));
            }
        }
        // Paths in code: `a::b::C` or a bare name a `use` brought in.
        for (file, (_, toks, owners)) in self.files.iter().enumerate() {
            let mut i = 0;
            while i < toks.len() {
                let start = i;
                let mut path = Vec::new();
                while let Some(Tok::Ident(s)) = toks.get(i) {
                    path.push(s.clone());
                    if toks.get(i + 1) != Some(&Tok::Path) {
                        break;
                    }
                    i += 2;
                }
                i += 1;
                let before = start.checked_sub(1).map(|k| &toks[k]);
                let owner = owners[start];
                let after_dot = matches!(before, Some(Tok::Path | Tok::Punct('.')));
                // `name: …` declares a field or a parameter.
                let declared = path.len() == 1 && toks.get(start + 1) == Some(&Tok::Punct(':'));
                if path.is_empty() || owner == NOT_CODE || after_dot || declared {
                    continue;
                }
                let imported = self.modules[owner].uses.iter().any(|b| b.local == path[0]);
                if path.len() > 1 || imported {
                    add(file, self.resolve(owner, &path, 0), &path.join("::"));
                }
            }
        }
        edges
    }
}

/// The names of the module-level items the token at `i` starts: `fn name`, `struct name`, …,
/// `macro_rules! name`, and the items written in the body of a macro called at module level
/// (`table! { pub struct S … }`).
fn item_names(toks: &[Tok], i: usize) -> Vec<String> {
    let ident = |k: usize| match toks.get(k) {
        Some(Tok::Ident(s)) if !ITEM_KEYWORDS.contains(&s.as_str()) => Some(s.clone()),
        _ => None,
    };
    let is_item_keyword =
        |k: usize| matches!(&toks[k], Tok::Ident(w) if ITEM_KEYWORDS.contains(&w.as_str()));
    let Some(Tok::Ident(kw)) = toks.get(i) else {
        return Vec::new();
    };
    if is_item_keyword(i) {
        return ident(i + 1).into_iter().collect();
    }
    if kw == "macro_rules" {
        return ident(i + 2).into_iter().collect();
    }
    match (toks.get(i + 1), toks.get(i + 2)) {
        (Some(Tok::Punct('!')), Some(Tok::Punct(open @ ('{' | '(')))) => {
            let close = matching(toks, i + 2, *open);
            (i + 2..close)
                .filter(|&k| is_item_keyword(k))
                .filter_map(|k| ident(k + 1))
                .collect()
        }
        _ => Vec::new(),
    }
}

/// The token positions of the variant names of the `enum` at `at`.
fn variant_names(toks: &[Tok], at: usize) -> Vec<usize> {
    let Some(open) = (at..toks.len()).find(|&k| toks[k] == Tok::Punct('{')) else {
        return Vec::new();
    };
    let close = matching(toks, open, '{');
    let (mut names, mut depth, mut expect) = (Vec::new(), 0, true);
    let mut k = open + 1;
    while k < close {
        match &toks[k] {
            Tok::Punct('#') if depth == 0 => {
                k = matching_square(toks, k + 1);
            }
            Tok::Punct('-') if toks.get(k + 1) == Some(&Tok::Punct('>')) => k += 1,
            Tok::Punct('{' | '(' | '[' | '<') => depth += 1,
            Tok::Punct('}' | ')' | ']' | '>') => depth -= 1,
            Tok::Punct(',') if depth == 0 => expect = true,
            Tok::Ident(_) if depth == 0 && expect => {
                names.push(k);
                expect = false;
            }
            _ => {}
        }
        k += 1;
    }
    names
}

/// Where the `[` at `at` closes.
fn matching_square(toks: &[Tok], at: usize) -> usize {
    let mut depth = 0;
    for (k, t) in toks.iter().enumerate().skip(at) {
        match t {
            Tok::Punct('[') => depth += 1,
            Tok::Punct(']') => {
                depth -= 1;
                if depth == 0 {
                    return k;
                }
            }
            _ => {}
        }
    }
    toks.len()
}

/// Whether the `use` at `i` is `pub` or `pub(…)`.
fn is_public(toks: &[Tok], i: usize) -> bool {
    if i == 0 {
        return false;
    }
    let pub_at = |k: usize| toks.get(k) == Some(&Tok::Ident("pub".into()));
    pub_at(i - 1) || (toks[i - 1] == Tok::Punct(')') && (1..=8).any(|k| k <= i && pub_at(i - k)))
}

/// The bindings of a use tree (`a::b::{c, d as e, f::*}`), with `prefix` before it.
fn use_tree(toks: &[Tok], prefix: &mut Vec<String>, out: &mut Vec<Binding>, public: bool) {
    let depth0 = prefix.len();
    let mut i = 0;
    while i < toks.len() {
        match &toks[i] {
            Tok::Ident(s) if s == "as" => {
                if let (Some(Tok::Ident(alias)), Some(last)) = (toks.get(i + 1), out.last_mut()) {
                    last.local = alias.clone();
                }
                i += 1;
            }
            Tok::Ident(s) => {
                prefix.push(s.clone());
                if toks.get(i + 1) != Some(&Tok::Path) {
                    let local = if s == "self" {
                        prefix[prefix.len() - 2].clone()
                    } else {
                        s.clone()
                    };
                    let mut path = prefix.clone();
                    if s == "self" {
                        path.pop();
                    }
                    out.push(Binding {
                        local,
                        path,
                        public,
                    });
                    prefix.truncate(depth0);
                }
            }
            Tok::Punct('*') => {
                out.push(Binding {
                    local: "*".into(),
                    path: prefix.clone(),
                    public,
                });
                prefix.truncate(depth0);
            }
            Tok::Punct('{') => {
                let close = matching(toks, i, '{');
                use_tree(&toks[i + 1..close], prefix, out, public);
                prefix.truncate(depth0);
                i = close;
            }
            _ => {}
        }
        i += 1;
    }
}

/// Where the bracket `open` (`{` or `(`) at `at` closes.
fn matching(toks: &[Tok], at: usize, open: char) -> usize {
    let close = if open == '{' { '}' } else { ')' };
    let mut depth = 0;
    for (k, t) in toks.iter().enumerate().skip(at) {
        match t {
            Tok::Punct(c) if *c == open => depth += 1,
            Tok::Punct(c) if *c == close => {
                depth -= 1;
                if depth == 0 {
                    return k;
                }
            }
            _ => {}
        }
    }
    toks.len()
}
