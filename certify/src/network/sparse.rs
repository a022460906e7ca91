//! Square sparse matrices (compressed rows) carrying a bound on their rounding error.
//!
//! A [`Tracked`] matrix is a computed matrix `A` together with `err ≥ ‖A − X‖_∞`, where
//! `X` is the exact result of the same operations on the (exactly represented) f64
//! inputs. Each product uses the standard bound for an inner product of length `w`
//! (Higham, *Accuracy and Stability*, §3.1): `|fl(AB) − AB| ≤ γ_w |A||B|` entrywise with
//! `γ_w = w u / (1 − w u)`, `u = 2^{-53}`, and `‖|A||B|‖_∞ ≤ ‖A‖_∞ ‖B‖_∞`. With
//! `‖A − X‖ ≤ a`, `‖B − Y‖ ≤ b`:
//!
//! ```text
//! ‖fl(AB) − XY‖_∞ ≤ γ_w ‖A‖‖B‖ + a ‖B‖ + (‖A‖ + a) b.
//! ```
//!
//! Computed norms are themselves inflated by `(1 + 2γ_{w+1})` (a sum of `w` absolute
//! values), so every figure derived from them is an upper bound.

use faer::Mat;

/// Unit round-off of f64.
pub(crate) const UNIT_ROUNDOFF: f64 = f64::EPSILON / 2.0;

/// `γ_k = k u / (1 − k u)`.
pub(crate) fn gamma(k: usize) -> f64 {
    let ku = k as f64 * UNIT_ROUNDOFF;
    ku / (1.0 - ku)
}

/// A square matrix in compressed-row form.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Csr {
    n: usize,
    ptr: Vec<usize>,
    col: Vec<usize>,
    val: Vec<f64>,
}

impl Csr {
    /// Dimension.
    pub(crate) fn dim(&self) -> usize {
        self.n
    }

    /// Multiplies every entry by `f` (exact when `f` is a power of two and nothing
    /// over- or underflows).
    pub(crate) fn scale(&mut self, f: f64) {
        self.val.iter_mut().for_each(|x| *x *= f);
    }

    fn row(&self, i: usize) -> (&[usize], &[f64]) {
        let r = self.ptr[i]..self.ptr[i + 1];
        (&self.col[r.clone()], &self.val[r])
    }

    /// The block-diagonal matrix (up to a permutation) with `blocks[b].1` on the index
    /// set `blocks[b].0`. Indices covered by no block get a zero row; indices must be
    /// distinct and `< n`, each block square of the size of its index set.
    pub(crate) fn from_blocks(n: usize, blocks: &[(Vec<usize>, Mat<f64>)]) -> Self {
        let mut owner: Vec<Option<(usize, usize)>> = vec![None; n];
        for (b, (idx, _)) in blocks.iter().enumerate() {
            for (local, &g) in idx.iter().enumerate() {
                owner[g] = Some((b, local));
            }
        }
        let mut ptr = Vec::with_capacity(n + 1);
        let mut col = Vec::new();
        let mut val = Vec::new();
        ptr.push(0);
        for o in &owner {
            if let Some((b, local)) = *o {
                let (idx, m) = &blocks[b];
                for (c, &g) in idx.iter().enumerate() {
                    col.push(g);
                    val.push(m[(local, c)]);
                }
            }
            ptr.push(val.len());
        }
        Self { n, ptr, col, val }
    }

    /// Dense copy.
    pub(crate) fn to_dense(&self) -> Mat<f64> {
        let mut m = Mat::zeros(self.n, self.n);
        for i in 0..self.n {
            let (c, v) = self.row(i);
            for (&j, &x) in c.iter().zip(v) {
                m[(i, j)] += x;
            }
        }
        m
    }

    /// Largest number of stored entries in a row.
    pub(crate) fn max_row_nonzeros(&self) -> usize {
        (0..self.n)
            .map(|i| self.ptr[i + 1] - self.ptr[i])
            .max()
            .unwrap_or(0)
    }

    /// An upper bound on `‖A‖_∞` (the computed largest absolute row sum, inflated for
    /// the rounding of the sum).
    pub(crate) fn norm_inf_upper(&self) -> f64 {
        let w = self.max_row_nonzeros();
        let raw = (0..self.n)
            .map(|i| self.row(i).1.iter().map(|x| x.abs()).sum::<f64>())
            .fold(0.0, f64::max);
        raw * (1.0 + 2.0 * gamma(w + 1))
    }

    /// An upper bound on `‖A − 1 vᵀ‖_∞ = max_i Σ_j |a_ij − v_j|`, evaluated without
    /// forming the dense matrix: row i contributes `‖v‖₁ + Σ_{j ∈ row i} (|a_ij − v_j| − |v_j|)`.
    pub(crate) fn deflated_norm_inf_upper(&self, v: &[f64]) -> f64 {
        let v1: f64 = v.iter().map(|x| x.abs()).sum();
        let mut worst = 0.0f64;
        for i in 0..self.n {
            let (c, x) = self.row(i);
            // Direct sum per row: ‖v‖₁ minus the |v_j| of stored columns plus |a_ij − v_j|.
            let mut s = v1;
            for (&j, &a) in c.iter().zip(x) {
                s += (a - v[j]).abs() - v[j].abs();
            }
            worst = worst.max(s);
        }
        // The rearranged sum has ≤ n + 3w + 2 rounded operations on terms whose
        // magnitudes add up to ≤ 3‖v‖₁ + ‖A‖_∞; 4(‖v‖₁ + ‖A‖_∞) covers it.
        let w = self.max_row_nonzeros();
        worst + gamma(self.n + 3 * w + 2) * (v1 + self.norm_inf_upper()) * 4.0
    }

    /// Mean of the rows, `(1/n) 1ᵀ A` (for the deflation vector).
    pub(crate) fn row_mean(&self) -> Vec<f64> {
        let mut m = vec![0.0; self.n];
        for i in 0..self.n {
            let (c, v) = self.row(i);
            for (&j, &x) in c.iter().zip(v) {
                m[j] += x;
            }
        }
        let inv = 1.0 / self.n.max(1) as f64;
        m.iter_mut().for_each(|x| *x *= inv);
        m
    }

    /// Trace and the sum of the absolute diagonal entries (for its rounding bound).
    pub(crate) fn trace(&self) -> (f64, f64) {
        let mut t = 0.0;
        let mut a = 0.0;
        for i in 0..self.n {
            let (c, v) = self.row(i);
            for (&j, &x) in c.iter().zip(v) {
                if j == i {
                    t += x;
                    a += x.abs();
                }
            }
        }
        (t, a)
    }

    /// `self · other` (Gustavson's row-by-row algorithm with a dense accumulator), or
    /// `None` as soon as the result would exceed `max_nonzeros` stored entries or the
    /// product `max_work` multiply-adds (memory and time stay bounded either way).
    pub(crate) fn mul_within(
        &self,
        other: &Csr,
        max_nonzeros: usize,
        max_work: usize,
    ) -> Option<Csr> {
        let n = self.n;
        let mut acc = vec![0.0; n];
        let mut mark = vec![usize::MAX; n];
        let mut ptr = Vec::with_capacity(n + 1);
        let mut col = Vec::new();
        let mut val = Vec::new();
        ptr.push(0);
        let mut touched: Vec<usize> = Vec::new();
        let mut work = 0usize;
        for i in 0..n {
            touched.clear();
            let (ca, va) = self.row(i);
            for (&k, &a) in ca.iter().zip(va) {
                let (cb, vb) = other.row(k);
                work += cb.len();
                for (&j, &b) in cb.iter().zip(vb) {
                    if mark[j] != i {
                        mark[j] = i;
                        acc[j] = 0.0;
                        touched.push(j);
                    }
                    acc[j] += a * b;
                }
            }
            if work > max_work || val.len() + touched.len() > max_nonzeros {
                return None;
            }
            touched.sort_unstable();
            for &j in &touched {
                col.push(j);
                val.push(acc[j]);
            }
            ptr.push(val.len());
        }
        Some(Csr { n, ptr, col, val })
    }

    /// Multiply-adds of `self · other` (computed in O(nnz), before multiplying).
    pub(crate) fn product_work(&self, other: &Csr) -> usize {
        self.col
            .iter()
            .map(|&k| other.ptr[k + 1] - other.ptr[k])
            .fold(0usize, usize::saturating_add)
    }

    /// `self · other` without limits.
    #[cfg(test)]
    pub(crate) fn mul(&self, other: &Csr) -> Csr {
        self.mul_within(other, usize::MAX, usize::MAX)
            .unwrap_or_else(|| unreachable!("no limit can be exceeded"))
    }
}

/// A computed matrix and a bound on its error (module docs).
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Tracked {
    /// The computed matrix.
    pub(crate) m: Csr,
    /// `≥ ‖computed − exact‖_∞`.
    pub(crate) err: f64,
}

impl Tracked {
    /// `self · other` with the propagated error bound.
    pub(crate) fn mul(&self, other: &Tracked) -> Tracked {
        self.mul_within(other, usize::MAX, usize::MAX)
            .unwrap_or_else(|| unreachable!("no limit can be exceeded"))
    }

    /// [`Csr::mul_within`] with the propagated error bound.
    pub(crate) fn mul_within(
        &self,
        other: &Tracked,
        max_nonzeros: usize,
        max_work: usize,
    ) -> Option<Tracked> {
        let w = self.m.max_row_nonzeros();
        let (na, nb) = (self.m.norm_inf_upper(), other.m.norm_inf_upper());
        let m = self.m.mul_within(&other.m, max_nonzeros, max_work)?;
        // Plus the absolute underflow error (≤ one subnormal unit per operation, 2w per
        // entry, n entries per row).
        let underflow = 2.0 * (w + 1) as f64 * self.m.dim() as f64 * f64::from_bits(1);
        let err = gamma(w) * na * nb + self.err * nb + (na + self.err) * other.err + underflow;
        // The bound is itself a rounded sum of four terms: inflate by γ_5.
        Some(Tracked {
            m,
            err: err * (1.0 + gamma(5)),
        })
    }
}

/// Dense `a · b` with the propagated error bound (`‖·‖_∞` errors `ea`, `eb`).
pub(crate) fn dense_mul_tracked(a: &Mat<f64>, ea: f64, b: &Mat<f64>, eb: f64) -> (Mat<f64>, f64) {
    let w = a.ncols();
    let (na, nb) = (dense_norm_inf_upper(a), dense_norm_inf_upper(b));
    let p = a * b;
    let underflow = 2.0 * (w + 1) as f64 * w as f64 * f64::from_bits(1);
    let err = gamma(w) * na * nb + ea * nb + (na + ea) * eb + underflow;
    (p, err * (1.0 + gamma(5)))
}

/// Upper bound on the ∞-norm of a dense matrix.
pub(crate) fn dense_norm_inf_upper(a: &Mat<f64>) -> f64 {
    let raw = (0..a.nrows())
        .map(|i| (0..a.ncols()).map(|j| a[(i, j)].abs()).sum::<f64>())
        .fold(0.0, f64::max);
    raw * (1.0 + 2.0 * gamma(a.ncols() + 1))
}

/// `a^s` by binary powering, with the error bound (`a` exact).
pub(crate) fn dense_power_tracked(a: &Mat<f64>, mut s: usize) -> (Mat<f64>, f64) {
    let k = a.nrows();
    let mut result: Option<(Mat<f64>, f64)> = None;
    let mut base = (a.clone(), 0.0);
    while s > 0 {
        if s & 1 == 1 {
            result = Some(match result {
                None => base.clone(),
                Some((r, er)) => dense_mul_tracked(&base.0, base.1, &r, er),
            });
        }
        s >>= 1;
        if s > 0 {
            base = dense_mul_tracked(&base.0, base.1, &base.0, base.1);
        }
    }
    result.unwrap_or_else(|| (Mat::identity(k, k), 0.0))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sparse_product_and_norms_match_dense() {
        let a = Mat::from_fn(2, 2, |i, j| [[0.5, -1.0], [2.0, 0.25]][i][j]);
        let b = Mat::from_fn(1, 1, |_, _| 3.0);
        let s = Csr::from_blocks(3, &[(vec![0, 2], a.clone()), (vec![1], b)]);
        let d = s.to_dense();
        assert_eq!(d[(0, 2)], -1.0);
        assert_eq!(d[(1, 1)], 3.0);
        let p = s.mul(&s).to_dense();
        let want = &d * &d;
        assert!((p - want).norm_max() < 1e-15);
        assert!(s.norm_inf_upper() >= 3.0);
        assert!((s.trace().0 - 3.75).abs() < 1e-15);
        let v = [0.2, 0.3, 0.5];
        let direct = (0..3)
            .map(|i| (0..3).map(|j| (d[(i, j)] - v[j]).abs()).sum::<f64>())
            .fold(0.0, f64::max);
        let got = s.deflated_norm_inf_upper(&v);
        assert!(got >= direct && got <= direct * (1.0 + 1e-12));
        let (p5, e5) = dense_power_tracked(&a, 5);
        let mut want = Mat::<f64>::identity(2, 2);
        for _ in 0..5 {
            want = &want * &a;
        }
        assert!((p5 - want).norm_max() <= e5.max(1e-15) && e5 < 1e-12);
    }

    /// Every figure below is stated by the module docs; the inputs are small integers and
    /// halves, so each sum and product the code forms is exact and the expected values
    /// are the documented formulas themselves.
    fn sample() -> Csr {
        // Rows (1, −2, 0.5 | ·), (3, 0, −0.25 | ·), (−1, 4, 2 | ·) on indices 0, 1, 3 and a
        // 1×1 block −6 on index 2: w = 3 stored entries per row at most.
        let a = Mat::from_fn(3, 3, |i, j| {
            [[1.0, -2.0, 0.5], [3.0, 0.0, -0.25], [-1.0, 4.0, 2.0]][i][j]
        });
        let b = Mat::from_fn(1, 1, |_, _| -6.0);
        Csr::from_blocks(4, &[(vec![0, 1, 3], a), (vec![2], b)])
    }

    #[test]
    fn gamma_is_the_documented_ratio() {
        let u = f64::EPSILON / 2.0;
        assert_eq!(UNIT_ROUNDOFF, u);
        assert_eq!(gamma(0), 0.0);
        for k in [1usize, 7, 1 << 20, 1 << 40] {
            let ku = k as f64 * u;
            assert_eq!(gamma(k), ku / (1.0 - ku), "k = {k}");
        }
    }

    #[test]
    fn norms_trace_and_mean_are_the_documented_figures() {
        let s = sample();
        assert_eq!(s.dim(), 4);
        assert_eq!(s.max_row_nonzeros(), 3);
        // Largest absolute row sum: the last row of the 3×3 block, 1 + 4 + 2 = 7 (the 1×1
        // block's 6 is smaller), inflated by (1 + 2γ_{w+1}).
        assert_eq!(s.norm_inf_upper(), 7.0 * (1.0 + 2.0 * gamma(4)));
        // Diagonal: a₀₀ = 1, a₁₁ = 0 (index 1 is the block's second row and column),
        // a₂₂ = −6, a₃₃ = 2 (the block's last entry): trace −3, absolute sum 9.
        assert_eq!(s.trace(), (-3.0, 9.0));
        // Column sums over 4 rows: index 0: 1 + 3 − 1 = 3, index 1: −2 + 0 + 4 = 2,
        // index 2: −6, index 3: 0.5 − 0.25 + 2 = 2.25.
        assert_eq!(s.row_mean(), vec![0.75, 0.5, -1.5, 0.5625]);
        // Deflation by v: max_i Σ_j |a_ij − v_j| plus γ_{n+3w+2}·4(‖v‖₁ + ‖A‖_∞).
        let v = [0.5, -1.0, 0.25, 2.0];
        let d = s.to_dense();
        let direct = (0..4)
            .map(|i| (0..4).map(|j| (d[(i, j)] - v[j]).abs()).sum::<f64>())
            .fold(0.0, f64::max);
        // Row 2 (0, 0, −6, 0) − v: 0.5 + 1 + 6.25 + 2.
        assert_eq!(direct, 9.75);
        let v1 = 3.75;
        assert_eq!(
            s.deflated_norm_inf_upper(&v),
            direct + gamma(4 + 9 + 2) * (v1 + s.norm_inf_upper()) * 4.0
        );
        let mut half = s.clone();
        half.scale(0.5);
        assert_eq!(half.to_dense(), Mat::from_fn(4, 4, |i, j| 0.5 * d[(i, j)]));
        assert_eq!(Csr::from_blocks(0, &[]).max_row_nonzeros(), 0);
        assert_eq!(Csr::from_blocks(0, &[]).row_mean(), Vec::<f64>::new());
    }

    #[test]
    fn a_product_is_refused_exactly_beyond_its_limits() {
        let s = sample();
        // Work: each stored a_ik costs the stored entries of row k of the right factor:
        // 9 entries of the 3×3 block × 3 + 1 × 1 = 28 multiply-adds; the product has
        // 9 + 1 = 10 stored entries.
        assert_eq!(s.product_work(&s), 28);
        let full = s.mul_within(&s, 10, 28).expect("within both limits");
        assert_eq!(full.to_dense(), &s.to_dense() * &s.to_dense());
        assert!(s.mul_within(&s, 9, 28).is_none());
        assert!(s.mul_within(&s, 10, 27).is_none());
        // Columns are stored in increasing order within each row.
        for i in 0..full.dim() {
            let (c, _) = full.row(i);
            assert!(c.windows(2).all(|p| p[0] < p[1]), "row {i}: {c:?}");
        }
    }

    #[test]
    fn product_errors_follow_the_documented_bound() {
        let s = sample();
        let (ea, eb) = (0.125, 0.0625);
        let a = Tracked {
            m: s.clone(),
            err: ea,
        };
        let b = Tracked {
            m: s.clone(),
            err: eb,
        };
        let p = a.mul(&b);
        let (na, nb) = (s.norm_inf_upper(), s.norm_inf_upper());
        let underflow = 2.0 * 4.0 * 4.0 * f64::from_bits(1);
        let want = (gamma(3) * na * nb + ea * nb + (na + ea) * eb + underflow) * (1.0 + gamma(5));
        assert_eq!(p.err, want);
        assert_eq!(p.m, s.mul(&s));
        // The dense product: inner length w = the number of columns.
        let d = s.to_dense();
        let nd = dense_norm_inf_upper(&d);
        assert_eq!(nd, 7.0 * (1.0 + 2.0 * gamma(5)));
        let (pd, ed) = dense_mul_tracked(&d, ea, &d, eb);
        assert_eq!(pd, &d * &d);
        let underflow = 2.0 * 5.0 * 4.0 * f64::from_bits(1);
        let want = (gamma(4) * nd * nd + ea * nd + (nd + ea) * eb + underflow) * (1.0 + gamma(5));
        assert_eq!(ed, want);
        // The absolute underflow allowance is invisible next to the relative terms except
        // for exact zeros: with zero factors it is the whole bound, 2(w + 1)·n subnormal
        // units (w = 3 stored entries per row, n = 4; dense: w = 4 columns).
        let zero = Csr::from_blocks(
            4,
            &[
                (vec![0, 1, 3], Mat::zeros(3, 3)),
                (vec![2], Mat::zeros(1, 1)),
            ],
        );
        let z = Tracked { m: zero, err: 0.0 };
        assert_eq!(z.mul(&z).err, 32.0 * f64::from_bits(1));
        let (_, ez) = dense_mul_tracked(&Mat::zeros(4, 4), 0.0, &Mat::zeros(4, 4), 0.0);
        assert_eq!(ez, 40.0 * f64::from_bits(1));
    }

    #[test]
    fn powers_are_exact_products_with_no_error_for_the_first() {
        let d = sample().to_dense();
        let (p0, e0) = dense_power_tracked(&d, 0);
        assert_eq!((p0, e0), (Mat::<f64>::identity(4, 4), 0.0));
        let (p1, e1) = dense_power_tracked(&d, 1);
        assert_eq!((p1, e1), (d.clone(), 0.0));
        // Small dyadic entries: every power up to 7 is computed exactly.
        let mut want = Mat::<f64>::identity(4, 4);
        for s in 1..=7 {
            want = &want * &d;
            let (p, e) = dense_power_tracked(&d, s);
            assert_eq!(p, want, "s = {s}");
            assert!(e > 0.0 || s == 1, "s = {s}");
        }
        // a² is one product of exact factors: its bound is exactly that product's.
        assert_eq!(
            dense_power_tracked(&d, 2).1,
            dense_mul_tracked(&d, 0.0, &d, 0.0).1
        );
    }
}
