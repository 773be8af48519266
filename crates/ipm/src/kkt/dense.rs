//! The saddle system factored whole (docs/ipm.md §4): `K = [M A_eqᵀ; A_eq 0]` is
//! equilibrated (`S K S` with unit row max-norms: Ruiz' passes, or in one pass the diagonal
//! scaling when `K = M` is positive semidefinite), regularised (`+δ` on the variables, `−δ`
//! on the equality rows: quasi-definite) and factored `LDLᵀ` with dynamic regularisation,
//! as Clarabel and QDLDL do.
//!
//! Near the optimum `M` mixes entries of order `1/μ` (cones at their boundary) with entries of
//! order 1; the thresholds of the regularisation only mean something after the
//! equilibration. Orders up to [`OWN_LDLT`] go through the hand-written `LDLᵀ` of
//! `linalg.rs`, larger ones through faer's blocked factorisation with preallocated scratch.

use super::{DELTA, EPS, Saddle};
use crate::cones::{AnyCone, BlockA, Cone, Schur};
use crate::data::Data;
use crate::linalg;
use crate::problem::ConeKind;
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::ldlt;
use faer::prelude::*;

/// Saddle matrices up to this order are factored by [`linalg::ldlt`] (faer's fixed cost per
/// call exceeds the arithmetic below it).
pub(crate) const OWN_LDLT: usize = 96;
/// Ruiz equilibration: at most this many passes, stopping when every factor is within
/// `RUIZ_TOL` of 1.
const RUIZ_PASSES: usize = 3;
const RUIZ_TOL: f64 = 0.1;

pub(crate) struct DenseSaddle {
    n: usize,
    dim: usize,
    /// The factor of `S K S` (`L` below the diagonal, `D` on it), the Ruiz scaling `S`,
    /// scratch for the equilibration and faer's factorisation.
    k: Vec<f64>,
    s: Vec<f64>,
    f: Vec<f64>,
    faer_mem: Option<MemBuffer>,
    signs: Vec<i8>,
}

impl DenseSaddle {
    pub fn new(data: &Data) -> DenseSaddle {
        let (n, dim) = (data.n, data.n + data.m_eq);
        DenseSaddle {
            n,
            dim,
            k: vec![0.0; dim * dim],
            s: vec![1.0; dim],
            f: vec![0.0; dim],
            faer_mem: (dim > OWN_LDLT).then(|| {
                MemBuffer::new(ldlt::factor::cholesky_in_place_scratch::<f64>(
                    dim,
                    Par::Seq,
                    Default::default(),
                ))
            }),
            signs: (0..dim).map(|i| if i < n { 1 } else { -1 }).collect(),
        }
    }
}

impl Saddle for DenseSaddle {
    fn factor(&mut self, data: &Data, cones: &mut [AnyCone], static_reg: f64) -> usize {
        let (n, dim) = (self.n, self.dim);
        let k = &mut self.k;
        k.fill(0.0);
        for blk in data.runs.iter().filter(|b| b.kind == ConeKind::Zero) {
            for (i, row) in data.rows(blk).enumerate() {
                let r = n + blk.eq_off + i;
                for &(var, val) in row {
                    k[r + var * dim] += val;
                }
            }
        }
        let dense = data.dense.as_deref().map(|a| (a, data.len));
        for (info, c) in data.runs.iter().zip(cones.iter_mut()) {
            let a = BlockA {
                data,
                info,
                dense,
                n,
            };
            c.add_schur(&a, &mut Schur::Dense(k, dim));
        }
        linalg::symmetrise(k, dim, true);
        if n == dim && (0..dim).all(|i| k[i + i * dim] > 0.0) {
            // No equality rows and a positive diagonal: `M` is positive semidefinite, so
            // `|M_ij| ≤ sqrt(M_ii M_jj)` and the diagonal scaling `S = diag(M)^{-1/2}` gives
            // every row max-norm 1: the point Ruiz' passes converge to, in one pass.
            for (i, s) in self.s.iter_mut().enumerate() {
                *s = 1.0 / k[i + i * dim].sqrt();
            }
            for j in 0..dim {
                let sj = self.s[j];
                for (v, si) in k[j * dim..(j + 1) * dim].iter_mut().zip(&self.s) {
                    *v *= si * sj;
                }
            }
        } else {
            linalg::ruiz(k, dim, &mut self.s, &mut self.f, RUIZ_PASSES, RUIZ_TOL);
        }
        for i in 0..dim {
            k[i + i * dim] += if i < n { static_reg } else { -static_reg };
        }
        match &mut self.faer_mem {
            None => linalg::ldlt(k, dim, |i| if i < n { 1.0 } else { -1.0 }, EPS, DELTA),
            Some(mem) => {
                let info = ldlt::factor::cholesky_in_place(
                    MatMut::from_column_major_slice_mut(k, dim, dim),
                    ldlt::factor::LdltRegularization {
                        dynamic_regularization_signs: Some(&self.signs),
                        dynamic_regularization_delta: DELTA,
                        dynamic_regularization_epsilon: EPS,
                    },
                    Par::Seq,
                    MemStack::new(mem),
                    Default::default(),
                );
                info.map(|i| i.dynamic_regularization_count).unwrap_or(dim)
            }
        }
    }

    fn solve(&mut self, v: &mut [f64]) {
        let dim = self.dim;
        let v = &mut v[..dim];
        for (x, s) in v.iter_mut().zip(&self.s) {
            *x *= s;
        }
        if self.faer_mem.is_some() {
            let l = MatRef::from_column_major_slice(&self.k, dim, dim);
            ldlt::solve::solve_in_place(
                l,
                l.diagonal(),
                MatMut::from_column_major_slice_mut(v, dim, 1),
                Par::Seq,
                MemStack::new(&mut []),
            );
        } else {
            linalg::ldlt_solve(&self.k, dim, v);
        }
        for (x, s) in v.iter_mut().zip(&self.s) {
            *x *= s;
        }
    }
}
