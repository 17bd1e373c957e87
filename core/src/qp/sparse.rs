//! A sparse matrix whose pattern is fixed at construction: an assembly function emits the same
//! (row, col) entries in the same order on every call, and only the values change. The first call
//! records the pattern and the map from emission order to CSC storage; later calls only scatter
//! values. So the hot path writes into preallocated arrays and never allocates.

use clarabel::algebra::CscMatrix;

/// Receives entries from an assembly function.
pub struct Sink<'a> {
    values: &'a mut Vec<f64>,
    positions: Option<&'a mut Vec<(usize, usize)>>,
}

impl Sink<'_> {
    /// Emit entry (row, col) with `value`. Structural zeros must be emitted too, so the
    /// pattern does not depend on the data.
    #[inline]
    pub fn push(&mut self, row: usize, col: usize, value: f64) {
        self.values.push(value);
        if let Some(p) = self.positions.as_mut() {
            p.push((row, col));
        }
    }
}

#[derive(Debug, Clone)]
pub struct SparseMatrix {
    pub csc: CscMatrix<f64>,
    /// CSC storage index of the k-th emitted entry.
    to_csc: Vec<usize>,
    emitted: Vec<f64>,
}

impl SparseMatrix {
    /// Record the pattern by running `assemble` once. Duplicate entries are summed.
    pub fn new(n_rows: usize, n_cols: usize, mut assemble: impl FnMut(&mut Sink)) -> Self {
        let mut emitted = Vec::new();
        let mut positions = Vec::new();
        assemble(&mut Sink {
            values: &mut emitted,
            positions: Some(&mut positions),
        });
        let mut order: Vec<usize> = (0..positions.len()).collect();
        order.sort_by_key(|&k| (positions[k].1, positions[k].0));
        let mut colptr = vec![0usize; n_cols + 1];
        let mut rowval = Vec::with_capacity(order.len());
        let mut to_csc = vec![0usize; positions.len()];
        let mut last: Option<(usize, usize)> = None;
        for &k in &order {
            let (r, c) = positions[k];
            assert!(
                r < n_rows && c < n_cols,
                "entry ({r}, {c}) outside a {n_rows}x{n_cols} matrix"
            );
            if last != Some((r, c)) {
                rowval.push(r);
                colptr[c + 1] += 1;
                last = Some((r, c));
            }
            to_csc[k] = rowval.len() - 1;
        }
        for c in 0..n_cols {
            colptr[c + 1] += colptr[c];
        }
        let nnz = rowval.len();
        let mut m = SparseMatrix {
            csc: CscMatrix::new(n_rows, n_cols, colptr, rowval, vec![0.0; nnz]),
            to_csc,
            emitted: Vec::with_capacity(positions.len()),
        };
        m.scatter_from_emitted(&emitted);
        m
    }

    /// Re-run `assemble` (which must emit the same entries in the same order) to update values.
    pub fn update(&mut self, mut assemble: impl FnMut(&mut Sink)) {
        let mut emitted = std::mem::take(&mut self.emitted);
        emitted.clear();
        assemble(&mut Sink {
            values: &mut emitted,
            positions: None,
        });
        assert_eq!(
            emitted.len(),
            self.to_csc.len(),
            "assembly emitted a different number of entries than its pattern"
        );
        self.scatter_from_emitted(&emitted);
        self.emitted = emitted;
    }

    fn scatter_from_emitted(&mut self, emitted: &[f64]) {
        self.csc.nzval.iter_mut().for_each(|v| *v = 0.0);
        for (k, &v) in emitted.iter().enumerate() {
            self.csc.nzval[self.to_csc[k]] += v;
        }
    }

    pub fn nnz(&self) -> usize {
        self.csc.nzval.len()
    }

    /// y = self * x (dense vectors).
    pub fn mul_vec(&self, x: &[f64], y: &mut [f64]) {
        y.iter_mut().for_each(|v| *v = 0.0);
        for c in 0..self.csc.n {
            for k in self.csc.colptr[c]..self.csc.colptr[c + 1] {
                y[self.csc.rowval[k]] += self.csc.nzval[k] * x[c];
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pattern_is_fixed_and_values_update() {
        let emit = |s: &mut Sink, a: f64| {
            s.push(1, 1, a);
            s.push(0, 0, 2.0 * a);
            s.push(0, 1, 0.0);
            s.push(1, 1, 1.0); // duplicate: summed
        };
        let mut m = SparseMatrix::new(2, 2, |s| emit(s, 1.0));
        assert_eq!(m.csc.colptr, vec![0, 1, 3]);
        assert_eq!(m.csc.rowval, vec![0, 0, 1]);
        assert_eq!(m.csc.nzval, vec![2.0, 0.0, 2.0]);
        m.update(|s| emit(s, 3.0));
        assert_eq!(m.csc.nzval, vec![6.0, 0.0, 4.0]);
        let mut y = [0.0; 2];
        m.mul_vec(&[1.0, 1.0], &mut y);
        assert_eq!(y, [6.0, 4.0]);
    }
}
