//! A minimal dense row-major matrix with an allocation-free product, for the hot loops
//! of the reference controllers (faer's owned matrices allocate per product).

use faer::Mat;

/// A dense row-major matrix.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Dense {
    rows: usize,
    cols: usize,
    data: Vec<f64>,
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

    /// `y = A x` (`overwrite`) or `y += A x`; uses the first `cols` entries of `x` and
    /// the first `rows` of `y`.
    pub fn apply(&self, x: &[f64], y: &mut [f64], overwrite: bool) {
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
