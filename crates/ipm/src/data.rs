//! The problem data rearranged for the iteration: one flat vector space for `s` and `z`
//! (vector blocks in place, PSD blocks as full column-major `d × d` matrices), `A` as flat
//! entries for products, and per-block views for the Schur complement.

use crate::linalg::dot;
use crate::problem::{ConeKind, ConicProblem};

/// One nonzero of `A` in the flat layout. A PSD off-diagonal coefficient sits at two flat
/// positions (`i` and its mirror `j`); on the diagonal and in vector blocks `i == j`.
/// [`Data::dense`] is formed up to this many cells (`len · n`).
pub(crate) const DENSE_A_MAX: usize = 1 << 14;

#[derive(Clone, Copy, Debug)]
pub(crate) struct FlatEntry {
    pub i: usize,
    pub j: usize,
    pub var: usize,
    pub val: f64,
}

/// The coefficient matrix `A_{k,var}` of one variable on one PSD block (upper triangle).
#[derive(Clone, Debug)]
pub(crate) struct PsdColumn {
    pub var: usize,
    pub entries: Vec<(usize, usize, f64)>,
}

#[derive(Clone, Debug)]
pub(crate) struct BlockInfo {
    pub kind: ConeKind,
    pub dim: usize,
    /// Offset of the block in the flat `s`/`z` space.
    pub off: usize,
    /// Vector blocks: the sparse rows of `A_k`.
    pub rows: Vec<Vec<(usize, f64)>>,
    /// PSD blocks: the nonzero coefficient matrices.
    pub cols: Vec<PsdColumn>,
    /// Zero blocks: offset of the block's rows among all equality rows.
    pub eq_off: usize,
}

impl BlockInfo {
    pub fn len(&self) -> usize {
        match self.kind {
            ConeKind::Psd => self.dim * self.dim,
            _ => self.dim,
        }
    }
}

#[derive(Clone, Debug)]
pub(crate) struct Data {
    pub n: usize,
    pub q: Vec<f64>,
    pub b: Vec<f64>,
    pub blocks: Vec<BlockInfo>,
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
}

impl Data {
    pub fn new(p: &ConicProblem) -> Data {
        let mut blocks = Vec::with_capacity(p.blocks.len());
        let mut entries = Vec::with_capacity(p.blocks.iter().map(|b| b.a.len()).sum());
        let mut b = Vec::with_capacity(p.blocks.iter().map(|b| b.b.len()).sum());
        let (mut off, mut m_eq, mut degree) = (0, 0, 0);
        for blk in &p.blocks {
            let d = blk.dim;
            // Sort by (var, col, row) and sum repeated positions, so the flat entries are
            // unique (a sort of a short list, not a map: this runs once per solve; the grasp
            // problems and `push_lmi` already come in this order).
            let mut summed: Vec<((usize, usize, usize), f64)> = blk
                .a
                .iter()
                .map(|e| ((e.var, e.col, e.row), e.val))
                .collect();
            if !summed.is_sorted_by(|a, b| a.0 < b.0) {
                summed.sort_by_key(|e| e.0);
                summed.dedup_by(|later, kept| {
                    let same = later.0 == kept.0;
                    if same {
                        kept.1 += later.1;
                    }
                    same
                });
            }
            let mut info = BlockInfo {
                kind: blk.kind,
                dim: d,
                off,
                rows: Vec::new(),
                cols: Vec::new(),
                eq_off: m_eq,
            };
            match blk.kind {
                ConeKind::Zero | ConeKind::NonNeg | ConeKind::Soc => {
                    // Each row's entries, allocated at their final size.
                    let mut count = vec![0usize; d];
                    for &((_, _, row), _) in &summed {
                        count[row] += 1;
                    }
                    info.rows = count.into_iter().map(Vec::with_capacity).collect();
                    for &((var, _, row), val) in &summed {
                        if val != 0.0 {
                            info.rows[row].push((var, val));
                            entries.push(FlatEntry {
                                i: off + row,
                                j: off + row,
                                var,
                                val,
                            });
                            // SOC blocks are scaled as a whole: keep their columns too.
                            if blk.kind == ConeKind::Soc {
                                match info.cols.last_mut() {
                                    Some(col) if col.var == var => col.entries.push((row, 0, val)),
                                    _ => info.cols.push(PsdColumn {
                                        var,
                                        entries: vec![(row, 0, val)],
                                    }),
                                }
                            }
                        }
                    }
                }
                ConeKind::Psd => {
                    for &((var, c, r), val) in &summed {
                        if val == 0.0 {
                            continue;
                        }
                        match info.cols.last_mut() {
                            Some(col) if col.var == var => col.entries.push((r, c, val)),
                            _ => info.cols.push(PsdColumn {
                                var,
                                entries: vec![(r, c, val)],
                            }),
                        }
                        entries.push(FlatEntry {
                            i: off + r + c * d,
                            j: off + c + r * d,
                            var,
                            val,
                        });
                    }
                }
            }
            b.extend_from_slice(&blk.b);
            if blk.kind == ConeKind::Zero {
                m_eq += d;
            }
            degree += blk.degree();
            off += info.len();
            blocks.push(info);
        }
        let positions: usize = entries.iter().map(|e| 1 + usize::from(e.i != e.j)).sum();
        let cells = off.saturating_mul(p.n);
        let dense = (cells > 0 && cells <= DENSE_A_MAX && 2 * positions >= cells).then(|| {
            let mut a = vec![0.0; cells];
            for e in &entries {
                a[e.i + e.var * off] += e.val;
                if e.j != e.i {
                    a[e.j + e.var * off] += e.val;
                }
            }
            a
        });
        let eq_rows: Vec<usize> = blocks
            .iter()
            .filter(|b| b.kind == ConeKind::Zero)
            .flat_map(|b| b.off..b.off + b.dim)
            .collect();
        let mut eq_dense = None;
        if dense.is_none() && !eq_rows.is_empty() {
            let mut row_of = vec![usize::MAX; off];
            for (r, &i) in eq_rows.iter().enumerate() {
                row_of[i] = r;
            }
            let nnz = entries.iter().filter(|e| row_of[e.i] != usize::MAX).count();
            if 2 * nnz >= eq_rows.len() * p.n {
                let mut e_mat = vec![0.0; eq_rows.len() * p.n];
                entries.retain(|e| {
                    let r = row_of[e.i];
                    if r != usize::MAX {
                        e_mat[r * p.n + e.var] += e.val;
                    }
                    r == usize::MAX
                });
                eq_dense = Some((eq_rows, e_mat));
            }
        }
        let fits = off <= u32::MAX as usize && p.n <= u32::MAX as usize;
        let n_single = if fits {
            entries.iter().filter(|e| e.i == e.j).count()
        } else {
            0
        };
        let mut single = Vec::with_capacity(n_single);
        if n_single > 0 {
            entries.retain(|e| {
                let one = e.i == e.j;
                if one {
                    single.push((e.i as u32, e.var as u32, e.val));
                }
                !one
            });
        }
        Data {
            n: p.n,
            q: p.q.clone(),
            b,
            blocks,
            dense,
            eq_dense,
            single,
            entries,
            len: off,
            m_eq,
            degree,
        }
    }

    /// Takes over `p`, a problem of this one's shape (the same variables and blocks);
    /// returns whether the sparsity pattern of `A` is the same too.
    pub fn reload(&mut self, p: &ConicProblem) -> Result<bool, String> {
        let new = Data::new(p);
        let shape = |d: &Data| {
            (
                d.n,
                d.blocks.iter().map(|b| (b.kind, b.dim)).collect::<Vec<_>>(),
            )
        };
        if shape(&new) != shape(self) {
            return Err("the number of variables or the blocks differ".into());
        }
        let pattern = |d: &Data| {
            (
                d.blocks
                    .iter()
                    .map(|b| {
                        let rows: Vec<Vec<usize>> = b
                            .rows
                            .iter()
                            .map(|r| r.iter().map(|e| e.0).collect())
                            .collect();
                        let cols: Vec<(usize, Vec<(usize, usize)>)> = b
                            .cols
                            .iter()
                            .map(|c| (c.var, c.entries.iter().map(|e| (e.0, e.1)).collect()))
                            .collect();
                        (b.kind, b.dim, rows, cols)
                    })
                    .collect::<Vec<_>>(),
                d.dense.is_some(),
                d.eq_dense.as_ref().map(|e| e.0.clone()),
            )
        };
        let same = pattern(&new) == pattern(self);
        *self = new;
        Ok(same)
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
