//! SDPA sparse format (`.dat-s`) reader, as used by SDPLIB.
//!
//! # The format
//!
//! ```text
//! "optional comment lines starting with " or *
//! m              number of constraint matrices F_1..F_m (trailing text ignored: `2 =mdim`)
//! nblocks        number of diagonal blocks (trailing text ignored)
//! s_1 … s_nb     block sizes; a negative size −k is a diagonal block of order k
//! c_1 … c_m      objective
//! mat blk i j v  one line per nonzero: F_mat (0 = F_0), block blk, position (i, j), value v
//! ```
//!
//! Punctuation `{ } ( ) ,` is treated as white space anywhere, numbers may be written
//! `+1.0`, `-.5`, `1.`, `1.0E+00` (or Fortran `1.0D+00`). Only one triangle of each
//! symmetric matrix is listed; entries with `i > j` are accepted and moved to the upper
//! triangle (`i ≤ j`), and repeated positions are summed (as in [`crate::Entry`]). On a
//! diagonal block only `i = j` is allowed. The header lines (the counts, the block sizes and
//! the objective) may carry trailing text once the expected numbers have been read.
//!
//! # Mapping onto [`ConicProblem`]
//!
//! SDPA's primal–dual pair is
//!
//! ```text
//!   (P)  min  c'x          s.t.  X = Σ_i F_i x_i − F_0 ⪰ 0
//!   (D)  max  ⟨F_0, Y⟩     s.t.  ⟨F_i, Y⟩ = c_i,  Y ⪰ 0
//! ```
//!
//! and [`SdpaProblem::to_conic`] writes (P) as our `min q'x s.t. A x + s = b, s ∈ K` with
//! `x` = SDPA's `x`, `q = c`, `s = X = Σ_i x_i F_i − F_0`, i.e. the block entries of `A` are
//! `−F_i` (for variable `i − 1`) and `b = −F_0`. Our dual (`max −b'z s.t. A'z + q = 0,
//! z ∈ K`) is then exactly SDPA's (D) with `z = Y`. Consequently
//!
//! * our primal objective `q'x` (and dual objective `−b'z`) equals the value SDPLIB
//!   publishes, with no sign change;
//! * SDPA's (P) infeasible (e.g. `infp1`) is our [`crate::Status::PrimalInfeasible`], SDPA's
//!   (D) infeasible (e.g. `infd1`) is our [`crate::Status::DualInfeasible`].
//!
//! SDPA block `k` becomes conic block `k` (same order): a block of size `k > 0` becomes a
//! [`ConeKind::Psd`] block of order `k`, a diagonal block of size `−k` becomes a
//! [`ConeKind::NonNeg`] block of `k` rows (row = the diagonal index).
use std::path::Path;

pub use super::ReadError;
use super::parse_real;
use crate::problem::{Block, ConeKind, ConicProblem, Entry};

/// Largest block order accepted (keeps `dim²` well inside `usize`).
const MAX_BLOCK_SIZE: i64 = 1 << 24;

/// Most matrix entries accepted over all blocks (`dim²` per PSD block, `dim` per diagonal
/// block): `2^26` entries are 512 MiB of `f64` for the right-hand side alone. SDPLIB's largest
/// instance (maxG60, one block of order 7000) has 4.9e7. A few header bytes must not make
/// [`SdpaProblem::to_conic`] ask for more memory than any machine has.
pub const MAX_MATRIX_ENTRIES: u64 = 1 << 26;

/// One nonzero of an SDPA matrix, 0-based and in the upper triangle (`i ≤ j`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SdpaEntry {
    /// Which matrix: 0 is `F_0`, `1..=m` are `F_1..F_m`.
    pub mat: usize,
    /// Block index, 0-based.
    pub block: usize,
    /// Row inside the block, 0-based, `i ≤ j`.
    pub i: usize,
    /// Column inside the block, 0-based.
    pub j: usize,
    /// The value.
    pub val: f64,
}

/// A problem read from an SDPA sparse file; see the module documentation.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct SdpaProblem {
    /// Number of constraint matrices `F_1..F_m` (= number of variables `x`).
    pub m: usize,
    /// Block sizes as written: a negative size `−k` is a diagonal block of order `k`.
    pub block_sizes: Vec<i64>,
    /// Objective `c` (length `m`).
    pub c: Vec<f64>,
    /// The nonzeros, in file order.
    pub entries: Vec<SdpaEntry>,
}

/// Reads an SDPA sparse file.
pub fn read_sdpa(path: &Path) -> Result<SdpaProblem, ReadError> {
    parse_sdpa(&super::read_text(path)?)
}

/// Lines split into tokens, with `{ } ( ) ,` as separators; blank lines are skipped.
struct Lines<'a> {
    inner: std::iter::Enumerate<std::str::Lines<'a>>,
    last: usize,
}

impl<'a> Lines<'a> {
    fn new(text: &'a str) -> Self {
        Lines {
            inner: text.lines().enumerate(),
            last: 1,
        }
    }

    /// Next non-blank line: (1-based number, tokens). With `skip_comments`, comment lines
    /// (first non-blank character `"` or `*`) are skipped too.
    fn next_tokens(&mut self, skip_comments: bool) -> Option<(usize, Vec<&'a str>)> {
        for (k, line) in self.inner.by_ref() {
            self.last = k + 1;
            if skip_comments && line.trim_start().starts_with(['"', '*']) {
                continue;
            }
            let toks: Vec<&str> = line
                .split(|c: char| c.is_whitespace() || "{}(),".contains(c))
                .filter(|t| !t.is_empty())
                .collect();
            if !toks.is_empty() {
                return Some((k + 1, toks));
            }
        }
        None
    }
}

/// A header count: an integer, possibly glued to trailing text that starts with `=`
/// (`2=mdim`).
fn header_int(tok: &str) -> Option<i64> {
    if let Ok(v) = tok.parse::<i64>() {
        return Some(v);
    }
    let head = &tok[..tok.find('=')?];
    head.parse::<i64>().ok()
}

fn index(tok: &str, what: &str, line: usize) -> Result<i64, ReadError> {
    tok.parse::<i64>()
        .map_err(|_| ReadError::new(line, format!("bad {what} '{tok}': expected an integer")))
}

/// Parses SDPA sparse text; see the module documentation for what is accepted.
pub fn parse_sdpa(text: &str) -> Result<SdpaProblem, ReadError> {
    let mut lines = Lines::new(text);

    // m
    let Some((line, toks)) = lines.next_tokens(true) else {
        fail!(
            lines.last,
            "missing number of constraint matrices m (no data in file)"
        );
    };
    let m = match toks.first().and_then(|t| header_int(t)) {
        Some(v) if v >= 1 => v,
        Some(v) => fail!(
            line,
            "invalid number of constraint matrices m = {v}: must be at least 1"
        ),
        None => fail!(
            line,
            "invalid number of constraint matrices m: '{}' is not an integer",
            toks.first().copied().unwrap_or("")
        ),
    };
    let m = usize::try_from(m).map_err(|_| ReadError::new(line, "m is too large"))?;

    // nblocks
    let Some((line, toks)) = lines.next_tokens(false) else {
        fail!(
            lines.last,
            "file ends before the number of blocks (truncated header)"
        );
    };
    let nblocks = match toks.first().and_then(|t| header_int(t)) {
        Some(v) if v >= 1 => v,
        Some(v) => fail!(
            line,
            "invalid number of blocks nblocks = {v}: must be at least 1"
        ),
        None => fail!(
            line,
            "invalid number of blocks: '{}' is not an integer",
            toks.first().copied().unwrap_or("")
        ),
    };
    let nblocks =
        usize::try_from(nblocks).map_err(|_| ReadError::new(line, "nblocks is too large"))?;

    // block sizes
    let mut block_sizes: Vec<i64> = Vec::new();
    let mut entries: u64 = 0;
    while block_sizes.len() < nblocks {
        let Some((line, toks)) = lines.next_tokens(false) else {
            fail!(
                lines.last,
                "file ends in the block structure: expected {nblocks} block sizes, found {} \
                 (truncated file)",
                block_sizes.len()
            );
        };
        for tok in toks {
            if block_sizes.len() == nblocks {
                break; // trailing text
            }
            let Some(s) = header_int(tok) else {
                fail!(
                    line,
                    "invalid block size '{tok}': expected {nblocks} integer block sizes, \
                     found {}",
                    block_sizes.len()
                );
            };
            if s == 0 {
                fail!(
                    line,
                    "invalid block size 0 for block {}",
                    block_sizes.len() + 1
                );
            }
            if !(-MAX_BLOCK_SIZE..=MAX_BLOCK_SIZE).contains(&s) {
                fail!(line, "block size {s} is too large (limit {MAX_BLOCK_SIZE})");
            }
            block_sizes.push(s);
            // Checked per block, so the running total stays far from overflowing.
            entries += if s > 0 {
                s.unsigned_abs() * s.unsigned_abs()
            } else {
                s.unsigned_abs()
            };
            if entries > MAX_MATRIX_ENTRIES {
                fail!(
                    line,
                    "blocks 1..={} have {entries} matrix entries in all, more than the \
                     limit {MAX_MATRIX_ENTRIES} (2^26)",
                    block_sizes.len()
                );
            }
        }
    }

    // c
    let mut c: Vec<f64> = Vec::new();
    while c.len() < m {
        let Some((line, toks)) = lines.next_tokens(false) else {
            fail!(
                lines.last,
                "file ends in the objective vector: expected {m} numbers, found {} \
                 (truncated file)",
                c.len()
            );
        };
        for tok in toks {
            if c.len() == m {
                break; // trailing text
            }
            let v = parse_real(tok).map_err(|e| {
                ReadError::new(line, format!("objective entry c_{}: {e}", c.len() + 1))
            })?;
            c.push(v);
        }
    }

    // entries
    let mut entries = Vec::new();
    while let Some((line, toks)) = lines.next_tokens(false) {
        if toks.len() != 5 {
            let hint = if toks.len() < 5 {
                " (truncated entry)"
            } else {
                ""
            };
            fail!(
                line,
                "expected 5 fields (matrix block row column value), found {}{hint}",
                toks.len()
            );
        }
        let mat = index(toks[0], "matrix index", line)?;
        let blk = index(toks[1], "block index", line)?;
        let i = index(toks[2], "row index", line)?;
        let j = index(toks[3], "column index", line)?;
        let val = parse_real(toks[4]).map_err(|e| ReadError::new(line, format!("value: {e}")))?;
        if mat < 0 || mat as u64 > m as u64 {
            fail!(line, "matrix index {mat} out of range 0..={m}");
        }
        if blk < 1 || blk as u64 > nblocks as u64 {
            fail!(line, "block index {blk} out of range 1..={nblocks}");
        }
        let size = block_sizes[(blk - 1) as usize];
        let order = size.abs();
        for (what, v) in [("row", i), ("column", j)] {
            if v < 1 || v > order {
                fail!(
                    line,
                    "{what} index {v} out of range 1..={order} for block {blk}"
                );
            }
        }
        if size < 0 && i != j {
            fail!(
                line,
                "off-diagonal entry ({i}, {j}) in diagonal block {blk}"
            );
        }
        let (i, j) = if i <= j { (i, j) } else { (j, i) };
        entries.push(SdpaEntry {
            mat: mat as usize,
            block: (blk - 1) as usize,
            i: (i - 1) as usize,
            j: (j - 1) as usize,
            val,
        });
    }

    Ok(SdpaProblem {
        m,
        block_sizes,
        c,
        entries,
    })
}

impl SdpaProblem {
    /// Number of blocks.
    pub fn num_blocks(&self) -> usize {
        self.block_sizes.len()
    }

    /// SDPA's (P) as `min q'x s.t. A x + s = b, s ∈ K`: entries `−F_i` on variable `i − 1`,
    /// `b = −F_0`, diagonal blocks as NonNeg blocks; see the module documentation.
    ///
    /// Zero values are dropped; repeated positions are summed.
    pub fn to_conic(&self) -> ConicProblem {
        let mut blocks: Vec<Block> = self
            .block_sizes
            .iter()
            .map(|&s| {
                let dim = s.unsigned_abs() as usize;
                let (kind, len) = if s < 0 {
                    (ConeKind::NonNeg, dim)
                } else {
                    (ConeKind::Psd, dim * dim)
                };
                Block {
                    kind,
                    dim,
                    b: vec![0.0; len],
                    a: Vec::new(),
                }
            })
            .collect();
        for e in &self.entries {
            if e.val == 0.0 {
                continue;
            }
            let Some(blk) = blocks.get_mut(e.block) else {
                continue;
            };
            let dim = blk.dim;
            if e.i >= dim || e.j >= dim {
                continue;
            }
            match (e.mat, blk.kind) {
                (0, ConeKind::Psd) => {
                    blk.b[e.i + e.j * dim] -= e.val;
                    if e.i != e.j {
                        blk.b[e.j + e.i * dim] -= e.val;
                    }
                }
                (0, _) => blk.b[e.i] -= e.val,
                (k, kind) => blk.a.push(Entry {
                    row: e.i,
                    col: if kind == ConeKind::Psd { e.j } else { 0 },
                    var: k - 1,
                    val: -e.val,
                }),
            }
        }
        ConicProblem {
            n: self.m,
            q: self.c.clone(),
            blocks,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn small_problem_maps_signs() {
        let p = parse_sdpa("1\n2\n2 -1\n3.0\n0 1 1 2 1.0\n1 1 2 1 2.0\n1 2 1 1 4.0\n").unwrap();
        let cp = p.to_conic();
        assert_eq!(cp.n, 1);
        assert_eq!(cp.q, vec![3.0]);
        assert_eq!(cp.blocks[0].kind, ConeKind::Psd);
        assert_eq!(cp.blocks[0].b, vec![0.0, -1.0, -1.0, 0.0]);
        assert_eq!(
            cp.blocks[0].a,
            vec![Entry {
                row: 0,
                col: 1,
                var: 0,
                val: -2.0
            }]
        );
        assert_eq!(cp.blocks[1].kind, ConeKind::NonNeg);
        assert_eq!(
            cp.blocks[1].a,
            vec![Entry {
                row: 0,
                col: 0,
                var: 0,
                val: -4.0
            }]
        );
        assert!(cp.validate().is_ok());
    }
}
