//! The checked-in examples under `generated/` are exactly what codegen produces now.

use super::support::{assert_rustfmt_clean, files_under, repo, TempDir, EXAMPLES};
use coreg_codegen::write::write_crate;
use coreg_codegen::{generate_from_scenario, CertificationPolicy};

#[test]
fn regenerating_every_example_reproduces_generated_byte_for_byte() {
    for example in &EXAMPLES {
        let text = example.scenario_text();
        let krate = generate_from_scenario(
            &text,
            Some(example.name),
            false,
            CertificationPolicy::Record,
        )
        .unwrap_or_else(|e| panic!("{}: {e}", example.scenario));
        let tmp = TempDir::new("staleness");
        write_crate(tmp.path(), &krate).expect("writes into a fresh directory");
        let checked_in = repo().join(example.dir);
        let refresh = example.refresh_command();
        let fresh_files = files_under(tmp.path());
        let old_files = files_under(&checked_in);
        assert_eq!(
            old_files, fresh_files,
            "{} has other files than codegen produces; refresh with `{refresh}`",
            example.dir
        );
        for file in &fresh_files {
            let new = std::fs::read(tmp.path().join(file)).expect("generated file");
            let old = std::fs::read(checked_in.join(file)).expect("checked-in file");
            assert!(
                new == old,
                "{}/{file} is stale; refresh with `{refresh}`",
                example.dir
            );
        }
    }
}

#[test]
fn every_example_is_rustfmt_clean() {
    let files: Vec<_> = EXAMPLES
        .iter()
        .flat_map(|e| {
            let dir = repo().join(e.dir);
            [dir.join("src/lib.rs"), dir.join("examples/usage.rs")]
        })
        .collect();
    assert_rustfmt_clean(&files);
}

#[test]
fn every_generated_file_carries_the_header() {
    for example in &EXAMPLES {
        let dir = repo().join(example.dir);
        for file in files_under(&dir) {
            let text = std::fs::read_to_string(dir.join(&file)).expect("utf-8 file");
            let first = text.lines().next().unwrap_or_default();
            assert!(
                first.contains(coreg_codegen::GENERATED_MARKER) && text.contains("Do not edit"),
                "{}/{file} lacks the generated-by-coreg header",
                example.dir
            );
        }
    }
}
