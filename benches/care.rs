//! Criterion benchmarks for `coreg_design::care`: the paper's 2×2 observer CARE and
//! seeded random stabilizable systems of order 2, 10 and 40.
use std::hint::black_box;

use coreg_design::care::{solve_care, solve_lyapunov};
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use faer::Mat;

/// SplitMix64 with Box–Muller normals (deterministic across `rand` versions).
struct SplitMix(u64);

impl SplitMix {
    fn uniform(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        (((z ^ (z >> 31)) >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    }
    fn normal(&mut self) -> f64 {
        let (u1, u2) = (self.uniform(), self.uniform());
        (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
    }
    fn matrix(&mut self, rows: usize, cols: usize) -> Mat<f64> {
        Mat::from_fn(rows, cols, |_, _| self.normal())
    }
}

/// A random CARE `(A, B, Q, R)` of order `n` with `m` inputs, stabilizable by
/// construction: `A = A₀ + B F₀` with `A₀` Hurwitz (so `K = F₀` stabilizes).
fn random_care(n: usize, m: usize, seed: u64) -> [Mat<f64>; 4] {
    let mut rng = SplitMix(seed);
    let m0 = rng.matrix(n, n) * (1.0 / (n as f64).sqrt());
    let abscissa = coreg_design::linalg::spectral_abscissa(m0.as_ref()).unwrap_or(0.0);
    let a0 = &m0 - Mat::<f64>::identity(n, n) * (abscissa + 0.2);
    let b = rng.matrix(n, m);
    let f0 = rng.matrix(m, n) * (2.0 / (n as f64).sqrt());
    let a = &a0 + &b * &f0;
    let c = rng.matrix(2.min(n), n);
    let q = c.transpose() * &c;
    let s = rng.matrix(m, m);
    let r = &s * s.transpose() + Mat::<f64>::identity(m, m) * 0.1;
    [a, b, q, r]
}

fn bench(c: &mut Criterion) {
    // The paper's observer CARE (m = 1): A = ξᵀ, B = πᵀ, Q = I₂, R = 1.
    let a = Mat::from_fn(2, 2, |i, j| if i == j + 1 { 1.0 } else { 0.0 });
    let b = Mat::from_fn(2, 1, |i, _| if i == 0 { 1.0 } else { 0.0 });
    let q = Mat::<f64>::identity(2, 2);
    let r = Mat::<f64>::identity(1, 1);
    let chi = solve_care(a.as_ref(), b.as_ref(), q.as_ref(), r.as_ref()).expect("solvable");
    assert!((chi.x[(0, 0)] - 3f64.sqrt()).abs() < 1e-12);
    c.bench_function("care/observer_2x2", |bench| {
        bench.iter(|| solve_care(black_box(a.as_ref()), b.as_ref(), q.as_ref(), r.as_ref()))
    });

    let mut group = c.benchmark_group("care/random");
    for n in [2, 10, 40] {
        let [a, b, q, r] = random_care(n, n.div_ceil(4), 0x5EED + n as u64);
        let sol = solve_care(a.as_ref(), b.as_ref(), q.as_ref(), r.as_ref()).expect("solvable");
        assert!(sol.relative_residual <= 1e-12);
        group.bench_with_input(BenchmarkId::from_parameter(n), &n, |bench, _| {
            bench.iter(|| solve_care(black_box(a.as_ref()), b.as_ref(), q.as_ref(), r.as_ref()))
        });
    }
    group.finish();

    let mut group = c.benchmark_group("lyapunov/random_stable");
    for n in [2, 10, 40] {
        let [a, _, q, _] = random_care(n, 0, 0x1A9 + n as u64);
        solve_lyapunov(a.as_ref(), q.as_ref()).expect("nonsingular");
        group.bench_with_input(BenchmarkId::from_parameter(n), &n, |bench, _| {
            bench.iter(|| solve_lyapunov(black_box(a.as_ref()), q.as_ref()))
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
