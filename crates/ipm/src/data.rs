//! The problem data rearranged for the iteration: one flat vector space for `s` and `z`
//! (vector blocks in place, PSD blocks as full column-major `d × d` matrices), `A` as flat
//! entries for products, and per-block views for the Schur complement.

use crate::linalg::dot;
use crate::problem::{ConeKind, ConicProblem};

/// One nonzero of `A` in the flat layout. A PSD off-diagonal coefficient sits at two flat
/// positions (`i` and its mirror `j`); on the diagonal and in vector blocks `i == j`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct FlatEntry {
    pub i: usize,
    pub j: usize,
    pub var: usize,
    pub val: f64,
}

/// [`Data::dense`] is formed up to this many cells (`len · n`).
pub(crate) const DENSE_A_MAX: usize = 1 << 14;

/// The coefficients of one variable on one SOC or PSD block: `(row, col, value)` of the
/// upper triangle (`col = 0` on an SOC block).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Column<'a> {
    pub var: usize,
    pub entries: &'a [(usize, usize, f64)],
}

#[derive(Clone, Debug)]
pub(crate) struct BlockInfo {
    pub kind: ConeKind,
    pub dim: usize,
    /// Offset of the block in the flat `s`/`z` space.
    pub off: usize,
    /// Zero blocks: offset of the block's rows among all equality rows.
    pub eq_off: usize,
    /// Vector blocks: the block's rows among [`Data::rows`]' rows.
    rows: std::ops::Range<usize>,
    /// SOC and PSD blocks: the block's columns among [`Data::cols`]' columns.
    cols: std::ops::Range<usize>,
}

impl BlockInfo {
    pub fn len(&self) -> usize {
        match self.kind {
            ConeKind::Psd => self.dim * self.dim,
            _ => self.dim,
        }
    }
}

/// The problem data for the iteration. Every part lives in a few flat vectors (rows and
/// columns as offsets into them), so that [`Data::fill`] refills a `Data` of the same
/// shape in place, without allocating.
#[derive(Clone, Debug, Default)]
pub(crate) struct Data {
    pub n: usize,
    pub q: Vec<f64>,
    pub b: Vec<f64>,
    pub blocks: Vec<BlockInfo>,
    /// The sparse rows of the vector blocks, block after block: row `r` is
    /// `row_nz[row_ptr[r]..row_ptr[r + 1]]`, `(var, value)`.
    row_ptr: Vec<usize>,
    row_nz: Vec<(usize, f64)>,
    /// The columns of the SOC and PSD blocks, block after block: column `c` is variable
    /// `col_var[c]` with `col_nz[col_ptr[c]..col_ptr[c + 1]]`.
    col_var: Vec<usize>,
    col_ptr: Vec<usize>,
    col_nz: Vec<(usize, usize, f64)>,
    /// `A` as a dense column-major `len × n` matrix (a PSD entry at both of its positions),
    /// when that is small and at least half full (the thesis' reduced LP: 20 × 6, full):
    /// the products are then contiguous loops the compiler vectorises.
    pub dense: Option<Vec<f64>>,
    /// Otherwise, the equality rows (Zero blocks) as a dense row-major `rows × n` matrix
    /// with their flat positions, when at least half full (the grasp matrix `W` of the
    /// full-space problems: six dense rows against a sparse cone part); their entries are then
    /// not in `single`/`entries`.
    pub eq_dense: Option<(Vec<usize>, Vec<f64>)>,
    /// The entries of `A` at one position `i = j` (vector blocks, PSD diagonals) as
    /// `(i, var, val)` in 16 bytes, when the sizes fit `u32`; `entries` holds the rest.
    pub single: Vec<(u32, u32, f64)>,
    pub entries: Vec<FlatEntry>,
    /// Total length of the flat `s`/`z` space.
    pub len: usize,
    /// Number of equality rows.
    pub m_eq: usize,
    /// Barrier degree ν: the orders of the NonNeg and PSD blocks and 1 per SOC block.
    pub degree: usize,
    /// Scratch of [`Data::fill`]: one block's entries, sorted, and a row map.
    sorted: Vec<((usize, usize, usize), f64)>,
    row_of: Vec<usize>,
}

impl Data {
    pub fn new(p: &ConicProblem) -> Data {
        let mut d = Data::default();
        d.fill(p);
        d
    }

    /// The rows of vector block `b`, each as its `(var, value)` entries.
    pub fn rows(&self, b: &BlockInfo) -> impl Iterator<Item = &[(usize, f64)]> {
        b.rows
            .clone()
            .map(|r| &self.row_nz[self.row_ptr[r]..self.row_ptr[r + 1]])
    }

    /// The columns of SOC or PSD block `b`.
    pub fn cols(&self, b: &BlockInfo) -> impl ExactSizeIterator<Item = Column<'_>> + Clone {
        b.cols.clone().map(|c| Column {
            var: self.col_var[c],
            entries: &self.col_nz[self.col_ptr[c]..self.col_ptr[c + 1]],
        })
    }

    /// Rebuilds `self` for `p`, reusing the storage: nothing is allocated when `p` has the
    /// shape and at most the nonzeros of the problem `self` was last filled with.
    pub fn fill(&mut self, p: &ConicProblem) {
        self.n = p.n;
        self.q.clear();
        self.q.extend_from_slice(&p.q);
        self.b.clear();
        self.blocks.clear();
        self.row_ptr.clear();
        self.row_ptr.push(0);
        self.row_nz.clear();
        self.col_var.clear();
        self.col_ptr.clear();
        self.col_ptr.push(0);
        self.col_nz.clear();
        self.entries.clear();
        self.single.clear();
        let (mut off, mut m_eq, mut degree) = (0, 0, 0);
        for blk in &p.blocks {
            let d = blk.dim;
            // Sorted by (var, col, row) with repeated positions summed, so the flat entries
            // are unique (the grasp problems and `push_lmi` already come in this order).
            let sorted = &mut self.sorted;
            sorted.clear();
            sorted.extend(blk.a.iter().map(|e| ((e.var, e.col, e.row), e.val)));
            if !sorted.is_sorted_by(|a, b| a.0 < b.0) {
                sorted.sort_by_key(|e| e.0);
                sorted.dedup_by(|later, kept| {
                    let same = later.0 == kept.0;
                    if same {
                        kept.1 += later.1;
                    }
                    same
                });
            }
            let (rows0, cols0) = (self.row_ptr.len() - 1, self.col_var.len());
            // a new column of `var` unless the last one is `var`'s
            let push_col = |this: &mut Vec<usize>, ptr: &mut Vec<usize>, var: usize| {
                if this.len() == cols0 || this.last() != Some(&var) {
                    this.push(var);
                    ptr.push(*ptr.last().expect("col_ptr starts with 0"));
                }
            };
            match blk.kind {
                ConeKind::Zero | ConeKind::NonNeg | ConeKind::Soc => {
                    // Rows by counting sort: each row's count at its end pointer, the
                    // running sums, then the entries at their rows' cursors.
                    let first = self.row_ptr.len() - 1;
                    self.row_ptr.resize(first + 1 + d, 0);
                    for &((_, _, row), val) in sorted.iter() {
                        self.row_ptr[first + 1 + row] += usize::from(val != 0.0);
                    }
                    for r in first..first + d {
                        self.row_ptr[r + 1] += self.row_ptr[r];
                    }
                    self.row_nz.resize(self.row_ptr[first + d], (0, 0.0));
                    let cursor = &mut self.row_of;
                    cursor.clear();
                    cursor.extend_from_slice(&self.row_ptr[first..first + d]);
                    for &((var, _, row), val) in sorted.iter() {
                        if val != 0.0 {
                            self.row_nz[cursor[row]] = (var, val);
                            cursor[row] += 1;
                            self.entries.push(FlatEntry {
                                i: off + row,
                                j: off + row,
                                var,
                                val,
                            });
                        }
                    }
                    // SOC blocks are scaled as a whole: their columns too.
                    if blk.kind == ConeKind::Soc {
                        for &((var, _, row), val) in sorted.iter() {
                            if val != 0.0 {
                                push_col(&mut self.col_var, &mut self.col_ptr, var);
                                self.col_nz.push((row, 0, val));
                                *self.col_ptr.last_mut().expect("nonempty") += 1;
                            }
                        }
                    }
                }
                ConeKind::Psd => {
                    for &((var, c, r), val) in sorted.iter() {
                        if val == 0.0 {
                            continue;
                        }
                        push_col(&mut self.col_var, &mut self.col_ptr, var);
                        self.col_nz.push((r, c, val));
                        *self.col_ptr.last_mut().expect("nonempty") += 1;
                        self.entries.push(FlatEntry {
                            i: off + r + c * d,
                            j: off + c + r * d,
                            var,
                            val,
                        });
                    }
                }
            }
            let info = BlockInfo {
                kind: blk.kind,
                dim: d,
                off,
                eq_off: m_eq,
                rows: rows0..self.row_ptr.len() - 1,
                cols: cols0..self.col_var.len(),
            };
            self.b.extend_from_slice(&blk.b);
            if blk.kind == ConeKind::Zero {
                m_eq += d;
            }
            degree += blk.degree();
            off += info.len();
            self.blocks.push(info);
        }
        (self.len, self.m_eq, self.degree) = (off, m_eq, degree);
        let positions: usize = self
            .entries
            .iter()
            .map(|e| 1 + usize::from(e.i != e.j))
            .sum();
        let cells = off.saturating_mul(p.n);
        let mut dense = self.dense.take();
        let mut eq_dense = self.eq_dense.take();
        if cells > 0 && cells <= DENSE_A_MAX && 2 * positions >= cells {
            let a = dense.get_or_insert_with(Vec::new);
            a.clear();
            a.resize(cells, 0.0);
            for e in &self.entries {
                a[e.i + e.var * off] += e.val;
                if e.j != e.i {
                    a[e.j + e.var * off] += e.val;
                }
            }
            self.dense = dense;
        } else if m_eq > 0 {
            let row_of = &mut self.row_of;
            row_of.clear();
            row_of.resize(off, usize::MAX);
            let zero = self.blocks.iter().filter(|b| b.kind == ConeKind::Zero);
            for (r, i) in zero.flat_map(|b| b.off..b.off + b.dim).enumerate() {
                row_of[i] = r;
            }
            let nnz = self
                .entries
                .iter()
                .filter(|e| row_of[e.i] != usize::MAX)
                .count();
            if 2 * nnz >= m_eq * p.n {
                let (rows, e_mat) = eq_dense.get_or_insert_with(Default::default);
                rows.clear();
                let zero = self.blocks.iter().filter(|b| b.kind == ConeKind::Zero);
                rows.extend(zero.flat_map(|b| b.off..b.off + b.dim));
                e_mat.clear();
                e_mat.resize(m_eq * p.n, 0.0);
                self.entries.retain(|e| {
                    let r = row_of[e.i];
                    if r != usize::MAX {
                        e_mat[r * p.n + e.var] += e.val;
                    }
                    r == usize::MAX
                });
                self.eq_dense = eq_dense;
            }
        }
        let fits = off <= u32::MAX as usize && p.n <= u32::MAX as usize;
        if fits {
            let single = &mut self.single;
            self.entries.retain(|e| {
                let one = e.i == e.j;
                if one {
                    single.push((e.i as u32, e.var as u32, e.val));
                }
                !one
            });
        }
    }

    /// Whether `other` has this one's shape: the variables and blocks.
    pub fn same_shape(&self, other: &Data) -> bool {
        let kind = |b: &BlockInfo| (b.kind, b.dim);
        self.n == other.n
            && self
                .blocks
                .iter()
                .map(kind)
                .eq(other.blocks.iter().map(kind))
    }

    /// Whether `other` has this one's sparsity pattern of `A` too (and so the same
    /// Newton-system set-up).
    pub fn same_pattern(&self, other: &Data) -> bool {
        self.same_shape(other)
            && self.row_ptr == other.row_ptr
            && self
                .row_nz
                .iter()
                .map(|e| e.0)
                .eq(other.row_nz.iter().map(|e| e.0))
            && self.col_var == other.col_var
            && self.col_ptr == other.col_ptr
            && (self.col_nz.iter().map(|e| (e.0, e.1))).eq(other.col_nz.iter().map(|e| (e.0, e.1)))
            && self.dense.is_some() == other.dense.is_some()
            && self.eq_dense.as_ref().map(|e| &e.0) == other.eq_dense.as_ref().map(|e| &e.0)
    }

    /// `out = A x` (flat).
    pub fn a_mul(&self, x: &[f64], out: &mut [f64]) {
        if let Some(a) = &self.dense {
            dense_mul(a, self.len, &x[..self.n], out);
            return;
        }
        out.fill(0.0);
        if let Some((rows, e)) = &self.eq_dense {
            for (&i, row) in rows.iter().zip(e.chunks_exact(self.n)) {
                out[i] = dot(row, x);
            }
        }
        for &(i, var, val) in &self.single {
            out[i as usize] += val * x[var as usize];
        }
        for e in &self.entries {
            let v = e.val * x[e.var];
            out[e.i] += v;
            if e.j != e.i {
                out[e.j] += v;
            }
        }
    }

    /// `out = A' z` with the trace inner product on PSD blocks.
    pub fn at_mul(&self, z: &[f64], out: &mut [f64]) {
        if let Some(a) = &self.dense {
            dense_mul_t(a, self.len, z, &mut out[..self.n]);
            return;
        }
        out.fill(0.0);
        if let Some((rows, e)) = &self.eq_dense {
            let out = &mut out[..self.n];
            for (&i, row) in rows.iter().zip(e.chunks_exact(self.n)) {
                let zi = z[i];
                for (o, &v) in out.iter_mut().zip(row) {
                    *o += v * zi;
                }
            }
        }
        for &(i, var, val) in &self.single {
            out[var as usize] += val * z[i as usize];
        }
        for e in &self.entries {
            let zi = if e.j != e.i { z[e.i] + z[e.j] } else { z[e.i] };
            out[e.var] += e.val * zi;
        }
    }
}

/// `out = A x` for a dense column-major `A` with `len` rows (as many columns as `x` has
/// entries), column by column: contiguous loops the compiler vectorises.
pub(crate) fn dense_mul(a: &[f64], len: usize, x: &[f64], out: &mut [f64]) {
    let out = &mut out[..len];
    out.fill(0.0);
    for (col, &xv) in a.chunks_exact(len).zip(x) {
        for (o, &v) in out.iter_mut().zip(col) {
            *o += v * xv;
        }
    }
}

/// `out = Aᵀ z` for a dense column-major `A` with `len` rows and `out.len()` columns: one
/// [`dot`] per column.
pub(crate) fn dense_mul_t(a: &[f64], len: usize, z: &[f64], out: &mut [f64]) {
    let z = &z[..len];
    for (o, col) in out.iter_mut().zip(a.chunks_exact(len)) {
        *o = dot(col, z);
    }
}
