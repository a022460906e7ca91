//! Criterion benchmark of the certification: the paper scenario end to end — the
//! continuous-time part (vertex spectra, α*, s*, s_H) and the deployed controller at h
//! (sampled-data loop LMI with its h_max search, necessary check at 10⁴ points, discrete
//! observer/estimator monodromies, the swarm check, the h_max scan of the whole scheme)
//! —, the continuous-time part alone, one common-Lyapunov LMI of the paper at α = 0
//! (strictly, the floor rate 1e-4), and the n = 3, m = 6 scenario end to end.
use coreg_certify::{certify, lmi, vertex, CertifyOptions};
use coreg_design::design::design;
use coreg_design::scenario::Scenario;
use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let opts = CertifyOptions::default();
    let paper = Scenario::from_toml_str(include_str!("../specs/paper.toml"))
        .expect("paper scenario is valid");
    let paper_design = design(&paper).expect("paper design succeeds");
    let mut whole = c.benchmark_group("certify_whole");
    whole.sample_size(10);
    whole.bench_function("paper_full_with_sampled_data", |b| {
        b.iter(|| certify(black_box(&paper_design), &paper.network, &opts).expect("certifies"))
    });
    whole.finish();
    let a = &paper_design.agents[0];
    let vs = vertex::vertex_closed_loops(&paper_design, a, &a.uncertainty);
    c.bench_function("certify/paper_lmi_alpha0", |b| {
        b.iter(|| lmi::common_lyapunov(black_box(&vs), opts.strictness).expect("solves"))
    });
    let n3m6 = Scenario::from_toml_str(include_str!("../specs/n3m6.toml"))
        .expect("n3m6 scenario is valid");
    let n3m6_design = design(&n3m6).expect("n3m6 design succeeds");
    let mut slow = c.benchmark_group("certify_slow");
    slow.sample_size(10);
    slow.bench_function("n3m6_full", |b| {
        b.iter(|| certify(black_box(&n3m6_design), &n3m6.network, &opts).expect("certifies"))
    });
    slow.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
