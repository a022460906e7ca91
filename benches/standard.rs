//! Criterion benchmark of the `standard` experiment (paper case: 4 agents, 30 s horizon,
//! 1 kHz controller, RK4 plant, 10 ms recording) — the whole closed-loop run, setup of
//! the controllers included — with the product's controller, the generated paper crate
//! (`paper`, behind the verification tests' adapter), and with the reference
//! sampled-data controller (`reference`).
//!
//! Lives in the root package because `coreg-sim` must not depend on the generated
//! crates. Run with `cargo bench --manifest-path benches/Cargo.toml --bench standard`. Target: ≤ 20 ms per run.

use coreg_sim::distributed::{reference_controllers, Distributed};
use coreg_sim::engine::{no_progress, simulate};
use coreg_sim::schedule::Schedule;
use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;

mod support;

#[allow(dead_code)] // the bench drives only the paper adapter
#[path = "../tests/simulate/generated.rs"]
mod generated;

fn standard(c: &mut Criterion) {
    let (design, config) = support::paper_standard();
    let schedule = Schedule::new(&config.network, config.sample_time);
    let mut group = c.benchmark_group("standard");
    group.sample_size(20);
    group.bench_function("paper", |b| {
        b.iter(|| {
            let controllers = generated::Paper::for_config(&config);
            let mut law = Distributed::new(controllers, &config, &schedule).expect("law");
            black_box(simulate(&config, &mut law, &mut no_progress).expect("run"))
        })
    });
    group.bench_function("reference", |b| {
        b.iter(|| {
            let controllers = reference_controllers(&design, &config).expect("controllers");
            let mut law = Distributed::new(controllers, &config, &schedule).expect("law");
            black_box(simulate(&config, &mut law, &mut no_progress).expect("run"))
        })
    });
    group.finish();
}

criterion_group!(benches, standard);
criterion_main!(benches);
