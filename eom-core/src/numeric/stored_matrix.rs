//! How [`LinearModel`](crate::numeric::LinearModel) keeps one of its six matrices: either the
//! dense matrix it was given, or the structural nonzeros a linearization produced, `a_ij` for
//! the listed `(i, j)` and zero elsewhere, made dense on first access.
//!
//! A linearized chain of 1600 masses has about 8 000 nonzeros in its six 1600 × 1600 matrices
//! (123 MB dense): validating it from its entries and materializing a matrix only when a solver
//! or the user reads it makes the linearization cost follow the nonzeros. What is read is the
//! same dense matrix either way.

use nalgebra::DMatrix;
use std::fmt;
use std::sync::OnceLock;

/// One structural entry `(row, column, value)`.
pub(crate) type Triplet = (usize, usize, f64);

/// A matrix kept dense or as its structural entries (see the module docs).
#[derive(Clone)]
pub(crate) struct StoredMatrix {
    /// Rows and columns.
    shape: (usize, usize),
    /// The structural entries in column-major order, each position once, when the matrix
    /// came as entries; `None` when it came dense.
    entries: Option<Box<[Triplet]>>,
    /// The dense matrix: given, or made from `entries` on first access.
    dense: OnceLock<DMatrix<f64>>,
}

impl StoredMatrix {
    /// A matrix given dense.
    pub(crate) fn dense(matrix: DMatrix<f64>) -> Self {
        StoredMatrix {
            shape: matrix.shape(),
            entries: None,
            dense: OnceLock::from(matrix),
        }
    }

    /// The zero matrix of this shape (nothing allocated until it is read).
    pub(crate) fn zeros(rows: usize, cols: usize) -> Self {
        Self::from_entries((rows, cols), Vec::new())
    }

    /// The matrix with these entries and zeros elsewhere. `entries` must be in column-major
    /// order with each position once (see [`column_major_unique`]) and inside the shape.
    pub(crate) fn from_entries(shape: (usize, usize), entries: Vec<Triplet>) -> Self {
        debug_assert!(
            entries
                .windows(2)
                .all(|w| (w[0].1, w[0].0) < (w[1].1, w[1].0)),
            "entries in column-major order, each position once"
        );
        debug_assert!(
            entries.iter().all(|&(i, j, _)| i < shape.0 && j < shape.1),
            "entries inside the matrix"
        );
        StoredMatrix {
            shape,
            entries: Some(entries.into_boxed_slice()),
            dense: OnceLock::new(),
        }
    }

    /// `(rows, columns)`.
    pub(crate) fn shape(&self) -> (usize, usize) {
        self.shape
    }

    /// The structural entries, when the matrix came as entries (column-major, each position
    /// once).
    pub(crate) fn entries(&self) -> Option<&[Triplet]> {
        self.entries.as_deref()
    }

    /// The dense matrix, made from the entries the first time it is asked for.
    pub(crate) fn get(&self) -> &DMatrix<f64> {
        self.dense.get_or_init(|| {
            let (rows, cols) = self.shape;
            // `vec![0.0; _]` asks the allocator for zeroed memory (no pass of its own).
            let mut dense = DMatrix::from_vec(rows, cols, vec![0.0; rows * cols]);
            for &(i, j, v) in self.entries.as_deref().unwrap_or_default() {
                dense[(i, j)] = v;
            }
            dense
        })
    }

    /// Whether every entry is zero, read from the entries when the matrix came as entries
    /// (without making it dense).
    pub(crate) fn is_zero(&self) -> bool {
        match &self.entries {
            Some(entries) => entries.iter().all(|&(_, _, v)| v == 0.0),
            None => self.get().iter().all(|&v| v == 0.0),
        }
    }
}

impl PartialEq for StoredMatrix {
    /// Equal as dense matrices.
    fn eq(&self, other: &Self) -> bool {
        self.shape == other.shape && self.get() == other.get()
    }
}

impl fmt::Debug for StoredMatrix {
    /// As the dense matrix.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        fmt::Debug::fmt(self.get(), f)
    }
}

/// Sorts `entries` into column-major order and keeps one per position, the last given (as
/// writing them into a dense matrix one after the other would).
pub(crate) fn column_major_unique(mut entries: Vec<Triplet>) -> Vec<Triplet> {
    // Stable: among equal positions the order given is kept, so the last is the last given.
    entries.sort_by_key(|&(i, j, _)| (j, i));
    entries.dedup_by(|later, earlier| {
        let same = (later.0, later.1) == (earlier.0, earlier.1);
        if same {
            earlier.2 = later.2;
        }
        same
    });
    entries
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::dmatrix;

    #[test]
    fn entries_become_the_dense_matrix_with_the_last_value_per_position() {
        let entries = column_major_unique(vec![(1, 0, 3.0), (0, 1, 2.0), (1, 0, 4.0), (0, 0, 1.0)]);
        assert_eq!(entries, [(0, 0, 1.0), (1, 0, 4.0), (0, 1, 2.0)]);
        let m = StoredMatrix::from_entries((2, 3), entries);
        assert_eq!(m.get(), &dmatrix![1.0, 2.0, 0.0; 4.0, 0.0, 0.0]);
        assert!(!m.is_zero());
        assert_eq!(
            m,
            StoredMatrix::dense(dmatrix![1.0, 2.0, 0.0; 4.0, 0.0, 0.0])
        );
    }

    #[test]
    fn zeros_are_zero_without_being_made_dense() {
        let z = StoredMatrix::zeros(3, 0);
        assert!(z.is_zero());
        assert!(z.dense.get().is_none());
        assert_eq!(z.get().shape(), (3, 0));
        let explicit_zero = StoredMatrix::from_entries((2, 2), vec![(1, 1, 0.0)]);
        assert!(explicit_zero.is_zero());
        assert_eq!(explicit_zero, StoredMatrix::dense(DMatrix::zeros(2, 2)));
    }
}
