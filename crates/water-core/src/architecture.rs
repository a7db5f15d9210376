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

/// The code of a file: comments and the test module (at its end) left out.
fn code(text: &str) -> String {
    let text = &text[..text.find("#[cfg(test)]").unwrap_or(text.len())];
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
        let name: String = code[i + 7..]
            .chars()
            .take_while(|c| c.is_alphanumeric() || *c == '_')
            .collect();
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
    let (modules, roots) = named(&code(
        "use crate::renderer::WaterRenderer;\nfn f(_: crate::Frame) {} // crate::mesh\n",
    ));
    assert_eq!(modules, ["renderer"]);
    assert_eq!(roots, ["Frame"]);
    assert!(rank("renderer") > rank("technique"));
}
