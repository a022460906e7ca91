//! Criterion benchmarks for `coreg_design::place` on the paper plant (docs/model.md §M10):
//! γ = (5, −10, 8), n = 3, m = 1, i.e. the 12-state, 3-input augmented plant, poles
//! {−5, −5.5, …, −10.5}.
use std::hint::black_box;

use coreg_design::linalg::Complex;
use coreg_design::place::{place, place_per_axis, place_single_input};
use criterion::{criterion_group, criterion_main, Criterion};
use faer::Mat;

const GAMMA: (f64, f64, f64) = (5.0, -10.0, 8.0);
const N: usize = 3;
const M: usize = 1;

/// Per-axis block `(A_axis, B_axis)` of order `m + 3`.
fn axis_plant() -> (Mat<f64>, Mat<f64>) {
    let k = M + 3;
    let mut a = Mat::<f64>::zeros(k, k);
    a[(0, 1)] = 1.0;
    a[(1, 0)] = GAMMA.0;
    a[(1, 1)] = GAMMA.1;
    a[(2 + M, 0)] = 1.0;
    for j in 0..M {
        a[(2 + j, 3 + j)] = 1.0;
    }
    let mut b = Mat::<f64>::zeros(k, 1);
    b[(1, 0)] = GAMMA.2;
    (a, b)
}

/// Full augmented plant `(Ā, B̄)`: axis blocks scattered by the axis permutation.
fn augmented_plant() -> (Mat<f64>, Mat<f64>) {
    let (aa, ba) = axis_plant();
    let k = M + 3;
    let perm = coreg_design::place::axis_permutation(N, M);
    let big = N * k;
    let mut a = Mat::<f64>::zeros(big, big);
    let mut b = Mat::<f64>::zeros(big, N);
    for ax in 0..N {
        for i in 0..k {
            for j in 0..k {
                a[(perm[ax * k + i], perm[ax * k + j])] = aa[(i, j)];
            }
            b[(perm[ax * k + i], ax)] = ba[(i, 0)];
        }
    }
    (a, b)
}

fn poles() -> Vec<Complex> {
    (0..12)
        .map(|i| Complex::new(-5.0 - 0.5 * i as f64, 0.0))
        .collect()
}

fn bench(c: &mut Criterion) {
    let (a, b) = augmented_plant();
    let (aa, ba) = axis_plant();
    let p = poles();
    let mut g = c.benchmark_group("paper_plant");
    g.bench_function("place_knv_12x3", |bch| {
        bch.iter(|| place(black_box(a.as_ref()), black_box(b.as_ref()), black_box(&p)))
    });
    g.bench_function("place_per_axis_3x4", |bch| {
        bch.iter(|| {
            place_per_axis(
                black_box(aa.as_ref()),
                black_box(ba.as_ref()),
                N,
                black_box(&p),
            )
        })
    });
    g.bench_function("place_single_input_axis_4", |bch| {
        bch.iter(|| {
            place_single_input(
                black_box(aa.as_ref()),
                black_box(ba.as_ref()),
                black_box(&p[..4]),
            )
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
