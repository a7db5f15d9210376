//! The root README's Bevy example is this crate's README's first example,
//! which compiles as a doc test of this crate (`#![doc = include_str!]`).

fn rust_blocks(markdown: &str, fence: &str) -> Vec<String> {
    let mut blocks = Vec::new();
    let mut rest = markdown;
    while let Some(start) = rest.find(fence) {
        let body = &rest[start + fence.len()..];
        let end = body.find("\n```").expect("a closed code block");
        blocks.push(body[..end + 1].to_string());
        rest = &body[end + 4..];
    }
    blocks
}

#[test]
fn the_root_readmes_bevy_example_is_the_compiled_one() {
    let root = include_str!("../../../README.md");
    let bevy_section = &root[root.find("## In Bevy").expect("the root README has a Bevy section")..];
    let shown = rust_blocks(bevy_section, "```rust,ignore\n");
    let compiled = rust_blocks(include_str!("../README.md"), "```rust,no_run\n");
    assert!(!shown.is_empty() && !compiled.is_empty());
    assert_eq!(
        shown[0], compiled[0],
        "README.md's Bevy example must equal crates/water-bevy/README.md's first one"
    );
}
