//! Criterion benchmark of the network certificate: the paper scenario (exact dense radii,
//! continuous and discrete at h = 0.001) and the 1,000-agent ring with three alternating
//! subgraphs of disjoint pairs (sparse rigorous bound; budget ≤ 1 s and ≤ 100 MB — the
//! memory is measured with `/usr/bin/time -v target/release/examples/ring_certify`).
use coreg_certify::network::{certify_network, certify_network_with, ring_network, NetworkOptions};
use coreg_design::design::design;
use coreg_design::scenario::Scenario;
use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let paper = Scenario::from_toml_str(include_str!("../specs/paper.toml"))
        .expect("paper scenario is valid");
    let d = design(&paper).expect("paper design succeeds");
    c.bench_function("network/paper", |b| {
        b.iter(|| certify_network(black_box(&d), &paper.network).expect("certifies"))
    });
    let net = ring_network(1000, 0.1);
    let opts = NetworkOptions::at_sample_time(0.01);
    let mut slow = c.benchmark_group("network_ring");
    slow.sample_size(10);
    slow.bench_function("ring_1000", |b| {
        b.iter(|| certify_network_with(black_box(&d), &net, &opts).expect("certifies"))
    });
    slow.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
