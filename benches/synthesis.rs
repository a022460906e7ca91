//! Criterion benchmark of the LMI gain synthesis on the paper case: one synthesis SDP
//! (`specs/paper-lmi.toml`'s design end to end: the largest box at decay 0.1 under
//! ‖K‖₂ ≤ 400, about 11 SDPs with their f64 checks), and the whole trade-off front of
//! 20 gain bounds (s* and α* sweeps, on two threads) — the target is ≤ 2 s.
use coreg_certify::synthesis::front::{tradeoff, TradeoffOptions};
use coreg_certify::synthesis::design;
use coreg_design::scenario::Scenario;
use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let lmi = Scenario::from_toml_str(include_str!("../specs/paper-lmi.toml"))
        .expect("paper-lmi scenario is valid");
    let paper = Scenario::from_toml_str(include_str!("../specs/paper.toml"))
        .expect("paper scenario is valid");
    let placed = coreg_design::design(&paper).expect("paper design succeeds");
    let mut group = c.benchmark_group("synthesis");
    group.sample_size(10);
    group.bench_function("paper_lmi_design", |b| {
        b.iter(|| design(black_box(&lmi)).expect("synthesizes"))
    });
    let options = TradeoffOptions::default();
    group.bench_function("paper_front_20_points", |b| {
        b.iter(|| tradeoff(black_box(&placed), &placed.agents[0], &options).expect("front"))
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
