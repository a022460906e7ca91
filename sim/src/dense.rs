//! A minimal dense row-major matrix with an allocation-free product, for the hot loops
//! of the reference controllers (faer's owned matrices allocate per product).
//!
//! **Summation order.** Every product entry is the left-to-right sum
//! `((−0 + a_0 x_0) + a_1 x_1) + …` — exactly what `Iterator::sum` of `f64` computes
//! (its neutral element is `−0.0`) — whatever the size, so the fixed-width fast path
//! for matrices of at most [`FIXED_MAX_COLS`] columns gives the same bits as the
//! general loop (checked by this module's tests).

use faer::Mat;

/// Matrices with at most this many columns use a fully unrolled row product.
pub(crate) const FIXED_MAX_COLS: usize = 8;

/// A dense row-major matrix.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Dense {
    rows: usize,
    cols: usize,
    data: Vec<f64>,
}

/// `Σ_j row_j x_j`, left to right from `−0.0`.
#[inline(always)]
fn dot_fixed<const C: usize>(row: &[f64; C], x: &[f64; C]) -> f64 {
    let mut acc = -0.0;
    for j in 0..C {
        acc += row[j] * x[j];
    }
    acc
}

impl Dense {
    /// Copies a faer matrix.
    pub fn from_mat(m: &Mat<f64>) -> Self {
        let (rows, cols) = (m.nrows(), m.ncols());
        let mut data = Vec::with_capacity(rows * cols);
        for i in 0..rows {
            for j in 0..cols {
                data.push(m[(i, j)]);
            }
        }
        Self { rows, cols, data }
    }

    /// Same shape and the same bits in every entry (so every product is the same).
    pub fn same_bits(&self, other: &Dense) -> bool {
        self.rows == other.rows
            && self.cols == other.cols
            && self
                .data
                .iter()
                .zip(&other.data)
                .all(|(a, b)| a.to_bits() == b.to_bits())
    }

    /// `y = A x` (`overwrite`) or `y += A x`; uses the first `cols` entries of `x` and
    /// the first `rows` of `y` (a shorter `x` or `y` truncates the product, as a zip).
    #[inline]
    pub fn apply(&self, x: &[f64], y: &mut [f64], overwrite: bool) {
        match self.cols {
            c if c > FIXED_MAX_COLS => self.apply_general(x, y, overwrite),
            1 => self.apply_fixed::<1>(x, y, overwrite),
            2 => self.apply_fixed::<2>(x, y, overwrite),
            3 => self.apply_fixed::<3>(x, y, overwrite),
            4 => self.apply_fixed::<4>(x, y, overwrite),
            5 => self.apply_fixed::<5>(x, y, overwrite),
            6 => self.apply_fixed::<6>(x, y, overwrite),
            7 => self.apply_fixed::<7>(x, y, overwrite),
            8 => self.apply_fixed::<8>(x, y, overwrite),
            _ => self.apply_general(x, y, overwrite),
        }
    }

    /// [`Dense::apply`] for `C == self.cols`, unrolled.
    #[inline]
    fn apply_fixed<const C: usize>(&self, x: &[f64], y: &mut [f64], overwrite: bool) {
        let Some(x) = x.first_chunk::<C>() else {
            return self.apply_general(x, y, overwrite);
        };
        // Every chunk has exactly C entries, so `first_chunk` never drops one.
        let rows = self
            .data
            .chunks_exact(C)
            .filter_map(|row| row.first_chunk::<C>());
        let pairs = y.iter_mut().zip(rows).take(self.rows);
        if overwrite {
            for (yi, row) in pairs {
                *yi = dot_fixed(row, x);
            }
        } else {
            for (yi, row) in pairs {
                *yi += dot_fixed(row, x);
            }
        }
    }

    /// [`Dense::apply`] for any size.
    fn apply_general(&self, x: &[f64], y: &mut [f64], overwrite: bool) {
        for (i, yi) in y.iter_mut().enumerate().take(self.rows) {
            let row = &self.data[i * self.cols..(i + 1) * self.cols];
            let acc: f64 = row.iter().zip(x).map(|(a, b)| a * b).sum();
            if overwrite {
                *yi = acc;
            } else {
                *yi += acc;
            }
        }
    }
}

impl Dense {
    /// `out[0] = (A x)_row`.
    pub fn apply_row(&self, row: usize, x: &[f64], out: &mut [f64; 1]) {
        let r = &self.data[row * self.cols..(row + 1) * self.cols];
        out[0] = r.iter().zip(x).map(|(a, b)| a * b).sum();
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::Rng;

    /// Seeded matrices of every fixed width (and beyond), with entries spanning many
    /// magnitudes and signed zeros, so that any change of summation order or of the
    /// neutral element would show in the bits.
    #[test]
    fn fixed_width_products_are_the_general_loop_to_the_bit() {
        let mut rng = Rng::stream(7, 0);
        for cols in 1..=FIXED_MAX_COLS + 2 {
            for rows in 1..=5 {
                for _ in 0..50 {
                    let entry = |rng: &mut Rng| {
                        let scale = 10f64.powi((rng.uniform(-8.0, 8.0)) as i32);
                        match (rng.uniform(0.0, 10.0)) as u32 {
                            0 => -0.0,
                            1 => 0.0,
                            _ => rng.uniform(-1.0, 1.0) * scale,
                        }
                    };
                    let m = Mat::from_fn(rows, cols, |_, _| entry(&mut rng));
                    let a = Dense::from_mat(&m);
                    let x: Vec<f64> = (0..cols).map(|_| entry(&mut rng)).collect();
                    let start: Vec<f64> = (0..rows).map(|_| entry(&mut rng)).collect();
                    for overwrite in [true, false] {
                        let (mut fast, mut slow) = (start.clone(), start.clone());
                        a.apply(&x, &mut fast, overwrite);
                        a.apply_general(&x, &mut slow, overwrite);
                        let bits = |v: &[f64]| v.iter().map(|e| e.to_bits()).collect::<Vec<_>>();
                        assert_eq!(bits(&fast), bits(&slow), "{rows}x{cols} {overwrite}");
                    }
                }
            }
        }
    }

    #[test]
    fn short_inputs_truncate_like_the_general_loop() {
        let a = Dense::from_mat(&Mat::from_fn(3, 4, |i, j| (i * 4 + j) as f64 + 0.5));
        let (mut fast, mut slow) = (vec![1.0; 2], vec![1.0; 2]);
        a.apply(&[1.0, 2.0], &mut fast, false);
        a.apply_general(&[1.0, 2.0], &mut slow, false);
        assert_eq!(fast, slow);
    }
}
