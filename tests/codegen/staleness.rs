//! The checked-in examples under `generated/` are exactly what codegen produces now.

use super::support::{assert_rustfmt_clean, files_under, repo, TempDir, EXAMPLES};
use coreg_certify::synthesis::design;
use coreg_codegen::write::write_crate;
use coreg_codegen::{
    certify_for_policy, render_design, CertificationPolicy, CodegenOptions, Language,
};
use coreg_design::Scenario;

#[test]
fn regenerating_every_example_reproduces_generated_byte_for_byte() {
    // Each scenario is designed and certified once, then rendered for every example made
    // from it (the paper's f64 and f32 crates share one certification).
    let mut scenarios: Vec<&str> = EXAMPLES.iter().map(|e| e.scenario).collect();
    scenarios.sort_unstable();
    scenarios.dedup();
    let mut prepared = Vec::new();
    for file in scenarios {
        let example = EXAMPLES
            .iter()
            .find(|e| e.scenario == file)
            .expect("listed");
        let text = example.scenario_text();
        let scenario = Scenario::from_toml_str(&text).unwrap_or_else(|e| panic!("{file}: {e}"));
        let result = design(&scenario).unwrap_or_else(|e| panic!("{file}: {e}"));
        let certification = certify_for_policy(&result, &scenario, CertificationPolicy::Record)
            .unwrap_or_else(|e| panic!("{file}: {e}"));
        prepared.push((file, text, scenario, result, certification));
    }
    for example in &EXAMPLES {
        let (_, text, scenario, result, certification) = prepared
            .iter()
            .find(|p| p.0 == example.scenario)
            .expect("prepared above");
        let options = CodegenOptions {
            crate_name: example.name.to_owned(),
            standalone: false,
            precision: example.precision,
            language: example.language,
        };
        let krate = render_design(result, certification.as_ref(), scenario, text, &options)
            .unwrap_or_else(|e| panic!("{}: {e}", example.dir));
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
        .filter(|e| e.language == Language::Rust)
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
