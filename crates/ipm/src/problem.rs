//! The conic problem the solver accepts, written once for LP and block-diagonal SDP.
//!
//! ```text
//!     minimise    q'x
//!     subject to  A x + s = b,   s ∈ K = K_1 × … × K_r
//! ```
//!
//! Each block `K_k` is one of
//! * [`ConeKind::Zero`]: `s_k = 0` (equality rows `A_k x = b_k`),
//! * [`ConeKind::NonNeg`]: `s_k ≥ 0` (inequality rows `A_k x ≤ b_k`),
//! * [`ConeKind::Soc`]: `s_k = (t, u)` with `‖u‖₂ ≤ t` (a second-order cone of dimension `dim`,
//!   equivalently the arrow matrix `[[t I, u], [uᵀ, t]] ⪰ 0`),
//! * [`ConeKind::Psd`]: `S_k ⪰ 0`, where the block is a symmetric matrix of order `dim`:
//!   `S_k = B_k − Σ_j x_j A_{k,j} ⪰ 0` (a linear matrix inequality).
//!
//! The dual, with the trace inner product on PSD blocks, is
//!
//! ```text
//!     maximise    −b'z
//!     subject to  A'z + q = 0,   z ∈ K* = K   (z_k free on a Zero block)
//! ```
//!
//! Both standard SDP forms map onto it: the LMI form `max b'y s.t. C − Σ y_i A_i ⪰ 0` is
//! `x = y`, `q = −b`, `B = C`; the primal form `min C·X s.t. A_i·X = b_i, X ⪰ 0` is its dual
//! (`z = X`). See `docs/ipm.md`.

/// The kind of one cone block.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ConeKind {
    /// `s = 0`: equality constraints.
    Zero,
    /// `s ≥ 0` componentwise: LP inequality rows.
    NonNeg,
    /// `(t, u)` with `‖u‖₂ ≤ t`: a second-order (Lorentz) cone; `dim = 1 + len(u)`.
    Soc,
    /// `S ⪰ 0`: a symmetric positive semidefinite matrix block.
    Psd,
}

/// One nonzero of `A` restricted to a block.
///
/// For vector blocks (`Zero`, `NonNeg`) `row` is the row inside the block and `col` is 0.
/// For `Psd` blocks `(row, col)` is a matrix position with `row <= col` (upper triangle); the
/// entry stands for both `(row, col)` and `(col, row)` of the symmetric matrix `A_{k,var}`.
/// Repeated positions are summed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Entry {
    /// Row inside the block (vector blocks) or matrix row (PSD blocks).
    pub row: usize,
    /// Matrix column (PSD blocks); 0 for vector blocks.
    pub col: usize,
    /// The variable `x_var` this coefficient multiplies.
    pub var: usize,
    /// The coefficient.
    pub val: f64,
}

/// One block of rows of `A x + s = b`.
#[derive(Clone, Debug, PartialEq)]
pub struct Block {
    /// Which cone `s` must lie in on this block.
    pub kind: ConeKind,
    /// Number of rows (vector blocks) or matrix order (PSD blocks).
    pub dim: usize,
    /// Right-hand side: `dim` values (vector blocks) or the `dim × dim` symmetric matrix
    /// `B_k` stored column-major, both triangles (PSD blocks).
    pub b: Vec<f64>,
    /// Nonzeros of `A` on this block.
    pub a: Vec<Entry>,
}

impl Block {
    /// Number of scalar entries of `s` on this block (`dim` or `dim²`).
    pub fn len(&self) -> usize {
        match self.kind {
            ConeKind::Psd => self.dim * self.dim,
            _ => self.dim,
        }
    }

    /// True when the block has no rows.
    pub fn is_empty(&self) -> bool {
        self.dim == 0
    }

    /// Degree of the cone (its contribution to the barrier parameter): `dim` for NonNeg and
    /// Psd, 1 for Soc (0 for an empty one), 0 for Zero.
    pub fn degree(&self) -> usize {
        match self.kind {
            ConeKind::Zero => 0,
            ConeKind::Soc => usize::from(self.dim > 0),
            _ => self.dim,
        }
    }
}

/// `min q'x s.t. A x + s = b, s ∈ K`; see the module documentation.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct ConicProblem {
    /// Number of variables `x`.
    pub n: usize,
    /// Objective `q` (length `n`).
    pub q: Vec<f64>,
    /// Constraint blocks, in order.
    pub blocks: Vec<Block>,
}

/// A structural defect in a [`ConicProblem`] (sizes or indices that do not fit).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ProblemError {
    /// `q` does not have `n` entries.
    #[error("objective has {got} entries, expected n = {n}")]
    ObjectiveLength {
        /// The number of variables.
        n: usize,
        /// The length of `q`.
        got: usize,
    },
    /// A block's `b` has the wrong length.
    #[error("block {block}: right-hand side has {got} entries, expected {expected}")]
    RhsLength {
        /// The block's index.
        block: usize,
        /// The length its cone needs.
        expected: usize,
        /// The length given.
        got: usize,
    },
    /// An entry points outside its block or at a variable that does not exist.
    #[error("block {block}: entry (row {row}, col {col}, var {var}) is out of range")]
    EntryOutOfRange {
        /// The block's index.
        block: usize,
        /// The entry's row in the block.
        row: usize,
        /// The entry's column in the block (PSD blocks; 0 otherwise).
        col: usize,
        /// The entry's variable.
        var: usize,
    },
    /// A PSD entry below the diagonal.
    #[error(
        "block {block}: PSD entry ({row}, {col}) is below the diagonal; give the upper triangle"
    )]
    LowerTriangle {
        /// The block's index.
        block: usize,
        /// The entry's row.
        row: usize,
        /// The entry's column.
        col: usize,
    },
    /// A PSD right-hand side that is not symmetric.
    #[error("block {block}: right-hand side matrix is not symmetric")]
    NotSymmetric {
        /// The block's index.
        block: usize,
    },
    /// A NaN or infinite number in the data.
    #[error("non-finite number in {what}")]
    NonFinite {
        /// Which part of the data.
        what: String,
    },
}

impl ConicProblem {
    /// An empty problem in `n` variables with objective `q`.
    pub fn new(q: Vec<f64>) -> Self {
        ConicProblem {
            n: q.len(),
            q,
            blocks: Vec::new(),
        }
    }

    /// Appends equality rows `A_k x = b_k` given as dense rows (`rows[i][j]` = coefficient of
    /// `x_j` in row `i`).
    pub fn push_equalities(&mut self, rows: &[Vec<f64>], b: &[f64]) {
        self.push_dense_vector_block(ConeKind::Zero, rows, b);
    }

    /// Appends inequality rows `A_k x ≤ b_k` given as dense rows.
    pub fn push_inequalities(&mut self, rows: &[Vec<f64>], b: &[f64]) {
        self.push_dense_vector_block(ConeKind::NonNeg, rows, b);
    }

    fn push_dense_vector_block(&mut self, kind: ConeKind, rows: &[Vec<f64>], b: &[f64]) {
        assert_eq!(rows.len(), b.len(), "one right-hand side per row");
        let mut a = Vec::new();
        for (i, row) in rows.iter().enumerate() {
            for (j, &v) in row.iter().enumerate() {
                if v != 0.0 {
                    a.push(Entry {
                        row: i,
                        col: 0,
                        var: j,
                        val: v,
                    });
                }
            }
        }
        self.blocks.push(Block {
            kind,
            dim: b.len(),
            b: b.to_vec(),
            a,
        });
    }

    /// Appends the second-order cone constraint `b_k − A_k x ∈ SOC` given as dense rows
    /// (the first row is the cone's `t`).
    pub fn push_soc(&mut self, rows: &[Vec<f64>], b: &[f64]) {
        self.push_dense_vector_block(ConeKind::Soc, rows, b);
    }

    /// Appends the LMI `B − Σ_j x_j A_j ⪰ 0` from dense symmetric `dim × dim` matrices
    /// (column-major, both triangles): `a_mats[j]` multiplies `x_j`. Only the upper triangles
    /// are read.
    pub fn push_lmi(&mut self, dim: usize, b: &[f64], a_mats: &[Vec<f64>]) {
        let mut a = Vec::new();
        for (j, m) in a_mats.iter().enumerate() {
            for c in 0..dim {
                for r in 0..=c {
                    let v = m[r + c * dim];
                    if v != 0.0 {
                        a.push(Entry {
                            row: r,
                            col: c,
                            var: j,
                            val: v,
                        });
                    }
                }
            }
        }
        self.blocks.push(Block {
            kind: ConeKind::Psd,
            dim,
            b: b.to_vec(),
            a,
        });
    }

    /// Checks sizes, indices, symmetry and finiteness.
    pub fn validate(&self) -> Result<(), ProblemError> {
        if self.q.len() != self.n {
            return Err(ProblemError::ObjectiveLength {
                n: self.n,
                got: self.q.len(),
            });
        }
        if self.q.iter().any(|v| !v.is_finite()) {
            return Err(ProblemError::NonFinite {
                what: "objective".into(),
            });
        }
        for (k, blk) in self.blocks.iter().enumerate() {
            if blk.b.len() != blk.len() {
                return Err(ProblemError::RhsLength {
                    block: k,
                    expected: blk.len(),
                    got: blk.b.len(),
                });
            }
            if blk.b.iter().any(|v| !v.is_finite()) {
                return Err(ProblemError::NonFinite {
                    what: format!("block {k} right-hand side"),
                });
            }
            for e in &blk.a {
                let bad_pos = match blk.kind {
                    ConeKind::Psd => e.row >= blk.dim || e.col >= blk.dim,
                    _ => e.row >= blk.dim || e.col != 0,
                };
                if bad_pos || e.var >= self.n {
                    return Err(ProblemError::EntryOutOfRange {
                        block: k,
                        row: e.row,
                        col: e.col,
                        var: e.var,
                    });
                }
                if blk.kind == ConeKind::Psd && e.row > e.col {
                    return Err(ProblemError::LowerTriangle {
                        block: k,
                        row: e.row,
                        col: e.col,
                    });
                }
                if !e.val.is_finite() {
                    return Err(ProblemError::NonFinite {
                        what: format!("block {k} coefficients"),
                    });
                }
            }
            if blk.kind == ConeKind::Psd {
                let d = blk.dim;
                for c in 0..d {
                    for r in 0..c {
                        let (u, l) = (blk.b[r + c * d], blk.b[c + r * d]);
                        if (u - l).abs() > 1e-12 * (1.0 + u.abs().max(l.abs())) {
                            return Err(ProblemError::NotSymmetric { block: k });
                        }
                    }
                }
            }
        }
        Ok(())
    }
}
