//! Criterion benchmark of the whole design pipeline on the paper scenario:
//! validation excluded (parsed once), then exosystem, observer Riccati, internal model,
//! augmented plant and robust placement for the four agents (which share one design).
use coreg_design::design::design;
use coreg_design::scenario::Scenario;
use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let text = include_str!("../specs/paper.toml");
    let scenario = Scenario::from_toml_str(text).expect("paper scenario is valid");
    c.bench_function("design/paper", |b| {
        b.iter(|| design(black_box(&scenario)).expect("paper design succeeds"))
    });
    c.bench_function("scenario/parse_and_validate_paper", |b| {
        b.iter(|| Scenario::from_toml_str(black_box(text)).expect("valid"))
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
