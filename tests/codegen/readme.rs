//! `codegen/README.md` shows the compiled example program, verbatim.

use super::support::repo;

#[test]
fn the_readme_snippet_is_the_compiled_example() {
    let readme = std::fs::read_to_string(repo().join("codegen/README.md")).expect("README");
    let example =
        std::fs::read_to_string(repo().join("generated/paper/examples/usage.rs")).expect("example");
    // The snippet is the example without its two-line generated header.
    let body: String = example
        .lines()
        .skip_while(|l| l.starts_with("// "))
        .map(|l| format!("{l}\n"))
        .collect();
    assert!(
        readme.contains(&format!("```rust\n{body}```\n")),
        "codegen/README.md must show generated/paper/examples/usage.rs (without its header) \
         in a ```rust block; copy it from there"
    );
    assert!(readme.contains("coreg-controller-paper = { path = \"../coreg/generated/paper\" }"));
}
