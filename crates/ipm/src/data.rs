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
    /// The number of cones of order `dim` (1 except in an SOC batch of [`Data::runs`]).
    pub count: usize,
    /// The first of the problem's blocks in a [`Data::runs`] block.
    pub first: usize,
    /// The number of entries of the block's `A` in the problem.
    nnz: usize,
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
            _ => self.dim * self.count,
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
    /// The blocks the iteration works with: consecutive NonNeg blocks merged into one, as
    /// consecutive Zero blocks, and consecutive SOC blocks of one order as one batch of
    /// `count` cones (a grasp has a small cone per contact: one call per batch instead of
    /// one per cone); empty blocks left out.
    pub runs: Vec<BlockInfo>,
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
    /// the products are then contiguous loops the compiler vectorises, and `single` and
    /// `entries` are empty.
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
    /// Barrier degree ν: the orders of the NonNeg and PSD blocks and 1 per nonempty SOC block.
    pub degree: usize,
    /// Scratch of [`Data::fill`]: one block's entries, sorted, and a row map.
    sorted: Vec<((usize, usize, usize), f64, usize)>,
    row_of: Vec<usize>,
    /// For [`Data::refill`], when no block repeats a position: each problem entry's
    /// `(var, col, row)` and whether it is nonzero, and the places its value is stored, as
    /// `(entry, slot)`; during [`Data::fill`], each of `entries`' problem entry.
    keys: Vec<((usize, usize, usize), bool)>,
    slots: Vec<(usize, Slot)>,
    entry_src: Vec<usize>,
    refillable: bool,
    vals: Vec<f64>,
}

/// A place of one value of `A` in [`Data`].
#[derive(Clone, Copy, Debug)]
enum Slot {
    Row(usize),
    Col(usize),
    Single(usize),
    Entry(usize),
    /// In `dense` or `eq_dense`, summed.
    Dense(usize),
    EqDense(usize),
}

/// `v.retain` on `entries` and `src` in step, `keep` seeing each entry and its source.
fn retain_with(
    entries: &mut Vec<FlatEntry>,
    src: &mut Vec<usize>,
    mut keep: impl FnMut(&FlatEntry, usize) -> bool,
) {
    let mut w = 0;
    for r in 0..entries.len() {
        let (e, k) = (entries[r], src[r]);
        if keep(&e, k) {
            (entries[w], src[w]) = (e, k);
            w += 1;
        }
    }
    entries.truncate(w);
    src.truncate(w);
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
        self.keys.clear();
        self.slots.clear();
        self.entry_src.clear();
        self.refillable = true;
        let (mut off, mut m_eq, mut degree) = (0, 0, 0);
        for blk in &p.blocks {
            let d = blk.dim;
            let k0 = self.keys.len();
            // Sorted by (var, col, row) with repeated positions summed, so the flat entries
            // are unique (the grasp problems and `push_lmi` already come in this order),
            // each with its place in the block's entries.
            let sorted = &mut self.sorted;
            sorted.clear();
            let indexed = blk.a.iter().enumerate();
            sorted.extend(indexed.map(|(t, e)| ((e.var, e.col, e.row), e.val, t)));
            self.keys
                .extend(sorted.iter().map(|&(key, val, _)| (key, val != 0.0)));
            if !sorted.is_sorted_by(|a, b| a.0 < b.0) {
                let len = sorted.len();
                sorted.sort_by_key(|e| e.0);
                sorted.dedup_by(|later, kept| {
                    let same = later.0 == kept.0;
                    if same {
                        kept.1 += later.1;
                    }
                    same
                });
                // summed entries have no one place in the problem
                self.refillable &= sorted.len() == len;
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
                    for &((_, _, row), val, _) in sorted.iter() {
                        self.row_ptr[first + 1 + row] += usize::from(val != 0.0);
                    }
                    for r in first..first + d {
                        self.row_ptr[r + 1] += self.row_ptr[r];
                    }
                    self.row_nz.resize(self.row_ptr[first + d], (0, 0.0));
                    let cursor = &mut self.row_of;
                    cursor.clear();
                    cursor.extend_from_slice(&self.row_ptr[first..first + d]);
                    for &((var, _, row), val, t) in sorted.iter() {
                        if val != 0.0 {
                            self.row_nz[cursor[row]] = (var, val);
                            self.slots.push((k0 + t, Slot::Row(cursor[row])));
                            self.entry_src.push(k0 + t);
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
                        for &((var, _, row), val, t) in sorted.iter() {
                            if val != 0.0 {
                                self.slots.push((k0 + t, Slot::Col(self.col_nz.len())));
                                push_col(&mut self.col_var, &mut self.col_ptr, var);
                                self.col_nz.push((row, 0, val));
                                *self.col_ptr.last_mut().expect("nonempty") += 1;
                            }
                        }
                    }
                }
                ConeKind::Psd => {
                    for &((var, c, r), val, t) in sorted.iter() {
                        if val == 0.0 {
                            continue;
                        }
                        self.slots.push((k0 + t, Slot::Col(self.col_nz.len())));
                        self.entry_src.push(k0 + t);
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
                count: 1,
                first: self.blocks.len(),
                nnz: blk.a.len(),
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
        self.runs.clear();
        for b in self.blocks.iter().filter(|b| b.len() > 0) {
            if let Some(r) = self.runs.last_mut().filter(|r| r.kind == b.kind) {
                let (soc, psd) = (b.kind == ConeKind::Soc, b.kind == ConeKind::Psd);
                // an SOC batch's cones are the problem's blocks `first..first + count`
                if !psd && (!soc || (r.dim == b.dim && b.first == r.first + r.count)) {
                    if soc {
                        r.count += 1
                    } else {
                        r.dim += b.dim
                    }
                    (r.rows.end, r.cols.end, r.nnz) = (b.rows.end, b.cols.end, r.nnz + b.nnz);
                    continue;
                }
            }
            self.runs.push(b.clone());
        }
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
            for (e, &k) in self.entries.iter().zip(&self.entry_src) {
                a[e.i + e.var * off] += e.val;
                self.slots.push((k, Slot::Dense(e.i + e.var * off)));
                if e.j != e.i {
                    a[e.j + e.var * off] += e.val;
                    self.slots.push((k, Slot::Dense(e.j + e.var * off)));
                }
            }
            self.entries.clear();
            self.entry_src.clear();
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
                let slots = &mut self.slots;
                retain_with(&mut self.entries, &mut self.entry_src, |e, k| {
                    let r = row_of[e.i];
                    if r != usize::MAX {
                        e_mat[r * p.n + e.var] += e.val;
                        slots.push((k, Slot::EqDense(r * p.n + e.var)));
                    }
                    r == usize::MAX
                });
                self.eq_dense = eq_dense;
            }
        }
        let fits = off <= u32::MAX as usize && p.n <= u32::MAX as usize;
        if fits {
            let (single, slots) = (&mut self.single, &mut self.slots);
            retain_with(&mut self.entries, &mut self.entry_src, |e, k| {
                let one = e.i == e.j;
                if one {
                    slots.push((k, Slot::Single(single.len())));
                    single.push((e.i as u32, e.var as u32, e.val));
                }
                !one
            });
        }
        let rest = self.entry_src.iter().enumerate();
        self.slots.extend(rest.map(|(r, &k)| (k, Slot::Entry(r))));
    }

    /// [`Data::fill`] for a problem with the shape and sparsity pattern (the entries'
    /// positions in order, the same ones zero) of the one `self` was filled with: the values
    /// written in place, in a pass over the entries. False, and `self` unchanged, if `p`
    /// differs (or the last fill summed repeated positions).
    pub fn refill(&mut self, p: &ConicProblem) -> bool {
        let mut keys = self.keys.iter();
        let same = self.refillable
            && p.n == self.n
            && p.blocks.len() == self.blocks.len()
            && p.blocks.iter().zip(&self.blocks).all(|(blk, info)| {
                (blk.kind, blk.dim, blk.a.len()) == (info.kind, info.dim, info.nnz)
                    && (blk.a.iter())
                        .all(|e| keys.next() == Some(&((e.var, e.col, e.row), e.val != 0.0)))
            });
        if !same {
            return false;
        }
        self.q.copy_from_slice(&p.q);
        self.b.clear();
        self.vals.clear();
        for blk in &p.blocks {
            self.b.extend_from_slice(&blk.b);
            self.vals.extend(blk.a.iter().map(|e| e.val));
        }
        // dense matrices at least half full: zeroed whole, then the entries summed
        let dense = self.dense.as_deref_mut().unwrap_or_default();
        let eq = self
            .eq_dense
            .as_mut()
            .map(|e| &mut e.1[..])
            .unwrap_or_default();
        dense.fill(0.0);
        eq.fill(0.0);
        for &(k, slot) in &self.slots {
            let v = self.vals[k];
            match slot {
                Slot::Row(i) => self.row_nz[i].1 = v,
                Slot::Col(i) => self.col_nz[i].2 = v,
                Slot::Single(i) => self.single[i].2 = v,
                Slot::Entry(i) => self.entries[i].val = v,
                Slot::Dense(i) => dense[i] += v,
                Slot::EqDense(i) => eq[i] += v,
            }
        }
        true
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

#[cfg(test)]
mod tests {
    use super::*;

    /// Equality rows (dense), orthant rows with `nz` nonzeros each, an SOC block and an LMI
    /// in `n` variables; `t` changes every value, `zero` sets one coefficient to 0.
    fn problem(n: usize, nz: usize, t: f64, zero: bool) -> ConicProblem {
        let v = |i: usize, j: usize| 1.0 + ((i * 7 + j * 3) % 11) as f64 / 5.0 + t;
        let mut p = ConicProblem::new((0..n).map(|j| v(0, j)).collect());
        let eq: Vec<Vec<f64>> = (0..2).map(|i| (0..n).map(|j| v(i, j)).collect()).collect();
        p.push_equalities(&eq, &[1.0 + t, 2.0]);
        let rows: Vec<Vec<f64>> = (0..n)
            .map(|i| {
                (0..n)
                    .map(|j| if (j + n - i) % n < nz { v(i, j) } else { 0.0 })
                    .collect()
            })
            .collect();
        p.push_inequalities(&rows, &vec![1.0 + t; n]);
        let mut soc: Vec<Vec<f64>> = (0..3)
            .map(|i| (0..n).map(|j| v(i + 2, j)).collect())
            .collect();
        if zero {
            soc[1][0] = 0.0;
        }
        p.push_soc(&soc, &[3.0 + t, 0.0, 0.0]);
        let lmi: Vec<Vec<f64>> = (0..n)
            .map(|j| vec![v(j, 0), 0.3 + t, 0.3 + t, v(j, 1)])
            .collect();
        p.push_lmi(2, &[2.0, 0.0, 0.0, 2.0], &lmi);
        p
    }

    fn products(d: &Data) -> Vec<f64> {
        let x: Vec<f64> = (0..d.n).map(|j| 1.0 / (1.0 + j as f64)).collect();
        let z: Vec<f64> = (0..d.len).map(|i| (i as f64).sin()).collect();
        let (mut ax, mut az) = (vec![0.0; d.len], vec![0.0; d.n]);
        d.a_mul(&x, &mut ax);
        d.at_mul(&z, &mut az);
        let rows = d
            .blocks
            .iter()
            .flat_map(|b| d.rows(b).flatten().map(|e| e.1));
        let cols = d
            .blocks
            .iter()
            .flat_map(|b| d.cols(b).flat_map(|c| c.entries.iter().map(|e| e.2)));
        let vecs = ax
            .into_iter()
            .chain(az)
            .chain(d.q.iter().copied())
            .chain(d.b.iter().copied());
        vecs.chain(rows.collect::<Vec<_>>())
            .chain(cols.collect::<Vec<_>>())
            .collect()
    }

    /// A refilled `Data` holds what a new one for the problem holds, with `A` dense or with
    /// its equality rows dense; a changed pattern is refused.
    #[test]
    fn a_refill_matches_a_fill() {
        for (n, nz) in [(4, 2), (60, 2)] {
            let mut d = Data::new(&problem(n, nz, 0.0, false));
            assert_eq!(d.dense.is_some(), n == 4);
            let second = problem(n, nz, 0.5, false);
            assert!(d.refill(&second));
            let (got, want) = (products(&d), products(&Data::new(&second)));
            assert_eq!(got.len(), want.len());
            for (g, w) in got.iter().zip(&want) {
                assert!(
                    (g - w).abs() <= 1e-12 * (1.0 + w.abs()),
                    "n = {n}: {g} vs {w}"
                );
            }
            assert!(!d.refill(&problem(n, nz, 0.5, true)), "n = {n}: a new zero");
            assert!(
                !d.refill(&problem(n, nz + 1, 0.5, false)),
                "n = {n}: more entries"
            );
            assert!(d.same_pattern(&Data::new(&second)));
        }
    }
}
