//! Criterion benchmark of a large swarm: 1000 agents in the plane on a ring with seeded
//! random chords, 10 s at 1 kHz, a row recorded every 0.1 s, reference controllers
//! (setup of the controllers included, the design not). Agents are stepped in
//! parallel (`coreg_sim::distributed::Distributed`). Run with
//! `cargo bench --manifest-path benches/Cargo.toml --bench large_swarm`. Target: ≤ 2 s per run, ≤ 100 MB peak (measured
//! with the `large_swarm` example of `coreg-sim`).

use coreg_sim::distributed::{reference_controllers, Distributed};
use coreg_sim::engine::{no_progress, simulate};
use coreg_sim::schedule::Schedule;
use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;

#[path = "support/large_swarm.rs"]
mod workload;

fn large_swarm(c: &mut Criterion) {
    let (design, config) = workload::large_swarm(1000);
    let schedule = Schedule::new(&config.network, config.sample_time);
    let mut group = c.benchmark_group("large_swarm");
    group.sample_size(10);
    group.bench_function("ring_random_1000_agents_10s", |b| {
        b.iter(|| {
            let controllers = reference_controllers(&design, &config).expect("controllers");
            let mut law = Distributed::new(controllers, &config, &schedule).expect("law");
            black_box(simulate(&config, &mut law, &mut no_progress).expect("run"))
        })
    });
    group.finish();
}

criterion_group!(benches, large_swarm);
criterion_main!(benches);
