//! The leader's polynomial path `r_0(t) = a_0 + a_1 t + … + a_m t^m` (docs/model.md §M2) and its
//! first two derivatives, evaluated exactly (Horner per axis) into caller buffers.

/// The path coefficients `a_0..a_m`, stored flat (`coefficients[k*n + a]`).
#[derive(Debug, Clone, PartialEq)]
pub struct Path {
    n: usize,
    coefficients: Vec<f64>,
}

impl Path {
    /// The path with coefficients `a_0, …, a_m`, each of length n (the scenario
    /// validator guarantees equal lengths; shorter rows read as zero-padded).
    pub fn new(coefficients: &[Vec<f64>]) -> Self {
        let n = coefficients.iter().map(Vec::len).max().unwrap_or(0);
        let mut flat = vec![0.0; n * coefficients.len()];
        for (k, a) in coefficients.iter().enumerate() {
            flat[k * n..k * n + a.len()].copy_from_slice(a);
        }
        Self {
            n,
            coefficients: flat,
        }
    }

    /// Dimension n.
    pub fn dimension(&self) -> usize {
        self.n
    }

    /// Order m.
    pub fn order(&self) -> usize {
        (self.coefficients.len() / self.n.max(1)).saturating_sub(1)
    }

    /// Writes the `d`-th derivative `r_0^(d)(t)` into `out` (n entries).
    pub fn derivative_into(&self, d: usize, t: f64, out: &mut [f64]) {
        let n = self.n;
        let count = self.coefficients.len() / n.max(1);
        for (a, o) in out.iter_mut().enumerate().take(n) {
            let mut acc = 0.0;
            for k in (d..count).rev() {
                // d-th derivative of a_k t^k is k!/(k-d)! a_k t^(k-d).
                let falling: f64 = ((k - d + 1)..=k).map(|j| j as f64).product();
                acc = acc * t + falling * self.coefficients[k * n + a];
            }
            *o = acc;
        }
    }

    /// Writes `r_0(t)` into `out`.
    pub fn value_into(&self, t: f64, out: &mut [f64]) {
        self.derivative_into(0, t, out);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use coreg_design::exosystem::Exosystem;

    #[test]
    fn value_and_derivatives_of_the_comparative_path() {
        let c = vec![
            vec![-10.0, 5.0, 0.0],
            vec![2.0, -4.0, 1.0],
            vec![1.0, 2.0, 0.0],
        ];
        let p = Path::new(&c);
        assert_eq!((p.dimension(), p.order()), (3, 2));
        let mut out = [0.0; 3];
        for &t in &[0.0, 1.5, 7.25] {
            p.value_into(t, &mut out);
            assert_eq!(out.to_vec(), Exosystem::path_at(&c, t));
        }
        p.derivative_into(1, 2.0, &mut out);
        assert_eq!(out, [2.0 * 2.0 + 2.0, 4.0 * 2.0 - 4.0, 1.0]);
        p.derivative_into(2, 2.0, &mut out);
        assert_eq!(out, [2.0, 4.0, 0.0]);
        p.derivative_into(3, 2.0, &mut out);
        assert_eq!(out, [0.0, 0.0, 0.0]);
    }
}
