//! Criterion benchmark of the sampled-data certification of the paper scenario: one
//! LMI solve at h = 0.05 s (α = 0), the certified-h_max search, the best rate at
//! h = 0.05 s, and the necessary check with its 10⁴ random points.
use coreg_certify::sampled::{
    certify_sample_time, largest_certified_sample_time, max_certified_decay_rate, necessary_check,
    SampledOptions,
};
use coreg_design::design::design;
use coreg_design::scenario::Scenario;
use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let opts = SampledOptions::default();
    let paper = Scenario::from_toml_str(include_str!("../specs/paper.toml"))
        .expect("paper scenario is valid");
    let d = design(&paper).expect("paper design succeeds");
    let a = &d.agents[0];
    let mut g = c.benchmark_group("sampled");
    g.sample_size(10);
    g.bench_function("paper_lmi_h0.05", |b| {
        b.iter(|| certify_sample_time(black_box(&d), a, 0.05, 0.0, &opts).expect("solves"))
    });
    g.bench_function("paper_h_max_search", |b| {
        b.iter(|| largest_certified_sample_time(black_box(&d), a, &opts).expect("searches"))
    });
    g.bench_function("paper_rate_at_h0.05", |b| {
        b.iter(|| max_certified_decay_rate(black_box(&d), a, 0.05, &opts).expect("searches"))
    });
    g.bench_function("paper_necessary_check_h0.05", |b| {
        b.iter(|| necessary_check(black_box(&d), a, 0.05, &opts).expect("checks"))
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
