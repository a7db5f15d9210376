//! The crate's layers, checked on its own source: each file names only
//! modules of its own layer or below it (`docs/architecture.md`).

/// Bottom to top. A module may import its own layer's modules and those
/// of the layers before it, never one after it.
const LAYERS: &[&[&str]] = &[
    &["error", "gpu", "shaders"],
    &["technique"],
    &["simulation"],
    &["renderer"],
    &["bodies"],
    &["interact"],
    &["mesh", "loaders"],
    &["water"],
    &["headless"],
];

fn rank(module: &str) -> Option<usize> {
    LAYERS.iter().position(|l| l.contains(&module))
}

/// Every `.rs` file under `dir`, with its path relative to `src/`.
fn sources(dir: &std::path::Path, src: &std::path::Path, out: &mut Vec<(String, String)>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            sources(&path, src, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            let rel = path.strip_prefix(src).unwrap().to_string_lossy().replace('\\', "/");
            out.push((rel, std::fs::read_to_string(&path).unwrap()));
        }
    }
}

/// The code of a file: comments and the test module (at its end) left out
/// (a `#[cfg(test)]` item before it, a constant, is code).
fn code(text: &str) -> String {
    let text = &text[..text.find("#[cfg(test)]\nmod ").unwrap_or(text.len())];
    text.lines()
        .map(|l| l.find("//").map_or(l, |i| &l[..i]))
        .collect::<Vec<_>>()
        .join("\n")
}

/// The modules a file's code names through `crate::`, and the root items
/// it names there (which hide the layer they come from).
fn named(code: &str) -> (Vec<String>, Vec<String>) {
    let (mut modules, mut roots) = (Vec::new(), Vec::new());
    for (i, _) in code.match_indices("crate::") {
        if code[..i].ends_with(|c: char| c.is_alphanumeric() || c == '_') {
            continue;
        }
        let rest = &code[i + 7..];
        if let Some(group) = rest.strip_prefix('{') {
            // `crate::{a::B, C}`: each element's first segment.
            let end = group.find('}').unwrap_or(group.len());
            for element in group[..end].split(',') {
                let first: String = element
                    .trim()
                    .chars()
                    .take_while(|c| c.is_alphanumeric() || *c == '_')
                    .collect();
                match first.chars().next() {
                    Some(c) if c.is_uppercase() => roots.push(first),
                    Some(_) => modules.push(first),
                    None => {}
                }
            }
            continue;
        }
        let name: String = rest.chars().take_while(|c| c.is_alphanumeric() || *c == '_').collect();
        match name.chars().next() {
            Some(c) if c.is_uppercase() => roots.push(name),
            Some(_) => modules.push(name),
            None => {}
        }
    }
    (modules, roots)
}

#[test]
fn every_import_points_down_the_layers() {
    let src = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    sources(&src, &src, &mut files);
    assert!(files.len() > 40, "found only {} source files", files.len());
    let mut wrong = Vec::new();
    for (path, text) in &files {
        let top = path.split('/').next().unwrap().trim_end_matches(".rs");
        if top == "lib" || top == "architecture" {
            continue;
        }
        let Some(here) = rank(top) else {
            wrong.push(format!(
                "{path}: module `{top}` is in no layer (add it to LAYERS and docs/architecture.md)"
            ));
            continue;
        };
        let (modules, roots) = named(&code(text));
        for m in modules {
            match rank(&m) {
                Some(r) if r > here => wrong.push(format!("{path} ({top}) reaches up to `crate::{m}`")),
                None => wrong.push(format!("{path} names `crate::{m}`, which is in no layer")),
                _ => {}
            }
        }
        for r in roots {
            wrong.push(format!(
                "{path} names `crate::{r}`: name it by its module so its layer shows"
            ));
        }
    }
    assert!(wrong.is_empty(), "imports against the layers:\n{}", wrong.join("\n"));
}

#[test]
fn the_check_sees_an_upward_import() {
    let source = "use crate::renderer::WaterRenderer;\nuse crate::{mesh::props::Props, Scene};\n\
                  fn f(_: crate::Frame) {} // crate::loaders\n#[cfg(test)]\nconst T: u8 = crate::headless::X;\n\
                  #[cfg(test)]\nmod tests { use crate::interact::Y; }\n";
    let (modules, roots) = named(&code(source));
    assert_eq!(modules, ["renderer", "mesh", "headless"]);
    assert_eq!(roots, ["Scene", "Frame"]);
    assert!(rank("renderer") > rank("technique"));
}

/// The names at the crate root: its public modules and what it re-exports
/// there (`pub use a::{B, C}` two names, `pub mod m { .. }` one).
fn root_names(lib: &str) -> Vec<String> {
    let mut names = Vec::new();
    let mut depth = 0usize;
    let mut statement = String::new();
    let mut doctest_only = false;
    // (Comments left out; lib.rs's `#[cfg(test)]` is a module, not its end.)
    for line in lib.lines().map(|l| l.find("//").map_or(l, |i| &l[..i])) {
        let top = depth == 0;
        // A `pub use` statement is read whole, its braces its own.
        if !statement.is_empty() || (top && line.starts_with("pub use ")) {
            statement.push_str(line);
            if line.trim_end().ends_with(';') {
                let list = statement.trim_start_matches("pub use ").trim_end_matches(';');
                let inner = match (list.find('{'), list.rfind('}')) {
                    (Some(a), Some(b)) => &list[a + 1..b],
                    _ => list.rsplit("::").next().unwrap(),
                };
                names.extend(
                    inner
                        .split(',')
                        .map(|n| n.trim().rsplit("::").next().unwrap().to_string())
                        .filter(|n| !n.is_empty()),
                );
                statement.clear();
            }
            continue;
        }
        if top && line.starts_with("pub mod ") {
            let name = line["pub mod ".len()..].trim_end_matches([';', ' ', '{']).to_string();
            names.push(name);
        }
        // An item defined at the root is a name there too (not one that
        // exists only for doc tests).
        if top && line.starts_with("#[cfg(doctest)]") {
            doctest_only = true;
        }
        for kind in [
            "pub fn ",
            "pub const ",
            "pub static ",
            "pub struct ",
            "pub enum ",
            "pub trait ",
            "pub type ",
        ] {
            if let Some(rest) = line.strip_prefix(kind).filter(|_| top)
                && !std::mem::take(&mut doctest_only)
            {
                names.push(rest.chars().take_while(|c| c.is_alphanumeric() || *c == '_').collect());
            }
        }
        depth += line.matches('{').count();
        depth -= line.matches('}').count();
    }
    names
}

#[test]
fn the_crate_root_has_at_most_40_names() {
    let lib = std::fs::read_to_string(std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("src/lib.rs")).unwrap();
    let names = root_names(&lib);
    println!("{} names at the root: {}", names.len(), names.join(", "));
    assert!(names.contains(&"Water".to_string()) && names.contains(&"low_level".to_string()));
    assert!(
        !names.contains(&"WaterRenderer".to_string()),
        "the technique for one level is low_level's"
    );
    assert!(
        names.len() <= 40,
        "{} names at the crate root: {}",
        names.len(),
        names.join(", ")
    );
    let counted = root_names(
        "pub use a::{B, C};\npub mod m {\n    pub use x::Y;\n    pub fn inner() {}\n}\npub use d::{\n    E,\n    F,\n};\n\
         pub fn g() {}\n#[cfg(doctest)]\npub struct Docs;\n",
    );
    assert_eq!(counted, ["B", "C", "m", "E", "F", "g"]);
}
