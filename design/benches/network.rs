//! Criterion benchmark of the network certificate: the paper scenario (exact dense radii,
//! continuous and discrete at h = 0.001) and the 1,000-agent ring with three alternating
//! subgraphs of disjoint pairs (sparse rigorous bound; budget ≤ 1 s and ≤ 100 MB — the
//! memory is measured with `/usr/bin/time -v target/release/examples/ring_certify`).
use coreg_design::certify::network::{certify_network, certify_network_with, NetworkOptions};
use coreg_design::design::design;
use coreg_design::scenario::{Edge, Graph, Network, Scenario};
use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;

/// The ring 1 — … — N — 1, edge (i, i+1) in set (i−1) mod 3 (the closing edge in set 1),
/// leader → 1 in set 0, unit weights.
fn ring(n: usize, dwell: f64) -> Network {
    let mut sets: Vec<Graph> = (0..3)
        .map(|_| Graph {
            agents: n,
            edges: Vec::new(),
        })
        .collect();
    sets[0].edges.push(Edge {
        from: 0,
        to: 1,
        weight: 1.0,
    });
    for i in 1..=n {
        let (a, b, set) = if i < n {
            (i, i + 1, (i - 1) % 3)
        } else {
            (n, 1, 1)
        };
        for (from, to) in [(a, b), (b, a)] {
            sets[set].edges.push(Edge {
                from,
                to,
                weight: 1.0,
            });
        }
    }
    Network::Switching {
        subgraphs: sets,
        dwell,
    }
}

fn bench(c: &mut Criterion) {
    let paper = Scenario::from_toml_str(include_str!("../../specs/paper.toml"))
        .expect("paper scenario is valid");
    let d = design(&paper).expect("paper design succeeds");
    c.bench_function("network/paper", |b| {
        b.iter(|| certify_network(black_box(&d), &paper.network).expect("certifies"))
    });
    let net = ring(1000, 0.1);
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
