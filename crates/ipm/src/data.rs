//! The problem data rearranged for the iteration: one flat vector space for `s` and `z`
//! (vector blocks in place, PSD blocks as full column-major `d × d` matrices), `A` as flat
//! entries for products, and per-block views for the Schur complement.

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
    /// Barrier degree ν = Σ dims of NonNeg and PSD blocks.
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

/// `aᵀb` over the shorter of the two, in four interleaved partial sums: the compiler can then
/// vectorise the loop (one running sum is a chain it must keep in order).
#[inline]
pub(crate) fn dot(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len().min(b.len());
    let (a, b) = (&a[..n], &b[..n]);
    let mut acc = [0.0; 4];
    let (ca, cb) = (a.chunks_exact(4), b.chunks_exact(4));
    let tail: f64 = ca
        .remainder()
        .iter()
        .zip(cb.remainder())
        .map(|(x, y)| x * y)
        .sum();
    for (x, y) in ca.zip(cb) {
        for k in 0..4 {
            acc[k] += x[k] * y[k];
        }
    }
    (acc[0] + acc[2]) + (acc[1] + acc[3]) + tail
}

/// `out[i] = rowsᵢ · x` for the rows of a dense row-major `out.len() × n` matrix, each the
/// value of [`dot`] to the bit (its four partial sums, its remainder, its final sum), three
/// rows per pass over `x`: a pass loads `x` once for three rows, and three rows' partial
/// sums still fit the registers (six rows in one pass spilled them, docs/performance.md).
pub(crate) fn rows_dot(rows: &[f64], n: usize, x: &[f64], out: &mut [f64]) {
    let x = &x[..n];
    let tail_from = n - n % 4;
    let mut start = 0;
    while start < out.len() {
        let k = (out.len() - start).min(3);
        let row = |i: usize| &rows[(start + i) * n..(start + i + 1) * n];
        let r: [&[f64]; 3] = std::array::from_fn(|i| row(i.min(k - 1)));
        // named partial sums: in an array the compiler rotated them through registers
        let (mut a0, mut a1, mut a2, mut a3) = (0.0, 0.0, 0.0, 0.0);
        let (mut b0, mut b1, mut b2, mut b3) = (0.0, 0.0, 0.0, 0.0);
        let (mut c0, mut c1, mut c2, mut c3) = (0.0, 0.0, 0.0, 0.0);
        let chunks = x[..tail_from]
            .chunks_exact(4)
            .zip(r[0].chunks_exact(4))
            .zip(r[1].chunks_exact(4).zip(r[2].chunks_exact(4)));
        for ((xc, p), (q, t)) in chunks {
            a0 += p[0] * xc[0];
            a1 += p[1] * xc[1];
            a2 += p[2] * xc[2];
            a3 += p[3] * xc[3];
            b0 += q[0] * xc[0];
            b1 += q[1] * xc[1];
            b2 += q[2] * xc[2];
            b3 += q[3] * xc[3];
            c0 += t[0] * xc[0];
            c1 += t[1] * xc[1];
            c2 += t[2] * xc[2];
            c3 += t[3] * xc[3];
        }
        let acc = [[a0, a1, a2, a3], [b0, b1, b2, b3], [c0, c1, c2, c3]];
        for i in 0..k {
            let tail: f64 = r[i][tail_from..]
                .iter()
                .zip(&x[tail_from..])
                .map(|(a, b)| a * b)
                .sum();
            let a = &acc[i];
            out[start + i] = (a[0] + a[2]) + (a[1] + a[3]) + tail;
        }
        start += k;
    }
}

/// `x += rowsᵀ v` for a dense row-major `v.len() × n` matrix: `x_j ← x_j + rows_ij v_i` for
/// `i = 0, 1, …` in turn (the bits of one axpy per row, row after row), three rows per pass
/// over `x`.
pub(crate) fn add_rows_t(rows: &[f64], n: usize, v: &[f64], x: &mut [f64]) {
    let x = &mut x[..n];
    let mut start = 0;
    while start < v.len() {
        let row = |i: usize| &rows[(start + i) * n..(start + i + 1) * n];
        match v.len() - start {
            1 => {
                for (xj, r0) in x.iter_mut().zip(row(0)) {
                    *xj += r0 * v[start];
                }
            }
            2 => {
                let (v0, v1) = (v[start], v[start + 1]);
                for ((xj, r0), r1) in x.iter_mut().zip(row(0)).zip(row(1)) {
                    *xj = (*xj + r0 * v0) + r1 * v1;
                }
            }
            _ => {
                let (v0, v1, v2) = (v[start], v[start + 1], v[start + 2]);
                for (((xj, r0), r1), r2) in x.iter_mut().zip(row(0)).zip(row(1)).zip(row(2)) {
                    *xj = ((*xj + r0 * v0) + r1 * v1) + r2 * v2;
                }
            }
        }
        start += 3;
    }
}

/// `max |a_i|` (0 for an empty slice; NaN entries ignored, as `f64::max` does). In four
/// interleaved running maxima, each a comparison: the maximum does not depend on the order,
/// so the value is that of one sequential fold, and the compiler can vectorise it.
#[inline]
pub(crate) fn norm_inf(a: &[f64]) -> f64 {
    let bigger = |m: f64, v: f64| {
        let v = v.abs();
        if v > m { v } else { m }
    };
    let chunks = a.chunks_exact(4);
    let tail = chunks.remainder().iter().fold(0.0, |m, &v| bigger(m, v));
    let mut acc = [0.0f64; 4];
    for c in chunks {
        for k in 0..4 {
            acc[k] = bigger(acc[k], c[k]);
        }
    }
    acc.iter().fold(tail, |m, &v| bigger(m, v))
}

/// The unit tests' pseudo-random numbers in [−1, 1): a 64-bit LCG stepped in `seed`.
#[cfg(test)]
pub(crate) fn test_random(seed: &mut u64) -> f64 {
    *seed = seed
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    (*seed >> 11) as f64 / (1u64 << 52) as f64 - 1.0
}

#[cfg(test)]
mod tests {
    use super::{add_rows_t, dot, norm_inf, rows_dot, test_random};

    /// The fused row loops give the bits of the loops they replaced: `rows_dot` one [`dot`]
    /// per row, `add_rows_t` one axpy per row, row after row — for every row count (full and
    /// partial passes of three) and every length (the four-wide chunks and the remainder).
    #[test]
    fn fused_row_loops_give_the_per_row_bits() {
        let mut seed = 11u64;
        let mut next = move || test_random(&mut seed);
        for rows_n in 0..8usize {
            for n in 0..23usize {
                let rows: Vec<f64> = (0..rows_n * n).map(|_| next() * 1e3).collect();
                let x: Vec<f64> = (0..n).map(|_| next()).collect();
                let v: Vec<f64> = (0..rows_n).map(|_| next() * 1e-2).collect();
                let mut out = vec![f64::NAN; rows_n];
                rows_dot(&rows, n, &x, &mut out);
                for (i, o) in out.iter().enumerate() {
                    let want = dot(&rows[i * n..(i + 1) * n], &x);
                    assert_eq!(o.to_bits(), want.to_bits(), "rows {rows_n}, n {n}, row {i}");
                }
                let mut fused = x.clone();
                add_rows_t(&rows, n, &v, &mut fused);
                let mut want = x.clone();
                for (i, vi) in v.iter().enumerate() {
                    for (w, r) in want.iter_mut().zip(&rows[i * n..(i + 1) * n]) {
                        *w += r * vi;
                    }
                }
                let bits = |a: &[f64]| a.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
                assert_eq!(bits(&fused), bits(&want), "rows {rows_n}, n {n}");
            }
        }
    }

    /// `norm_inf` is the sequential `f64::max` fold it replaced, to the bit, at every length
    /// (the four running maxima and the remainder), with NaN entries ignored as that fold
    /// ignores them, infinities kept, and signed zeros.
    #[test]
    fn norm_inf_is_the_sequential_max_fold() {
        let fold = |a: &[f64]| a.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let mut seed = 7u64;
        let mut next = move || test_random(&mut seed);
        let specials = [
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            -0.0,
            0.0,
            1e-300,
        ];
        for len in 0..40usize {
            for trial in 0..20usize {
                let scale = 10f64.powi(trial as i32 % 7 - 3);
                let mut a: Vec<f64> = (0..len).map(|_| next() * scale).collect();
                if trial % 3 == 1 && len > 0 {
                    let at = (trial * 7 + len) % len;
                    a[at] = specials[trial % specials.len()];
                }
                if trial % 5 == 4 {
                    a.iter_mut().for_each(|v| *v = f64::NAN);
                }
                assert_eq!(norm_inf(&a).to_bits(), fold(&a).to_bits(), "{a:?}");
            }
        }
    }
}
