//! The Newton system of the interior-point method, reduced to a small dense saddle-point
//! system (docs/ipm.md §4).
//!
//! The KKT system in `(Δx, Δz)` is
//!
//! ```text
//!     [ 0   Aᵀ ] [Δx]   [r_x]
//!     [ A  −H  ] [Δz] = [r_z]        H = WᵀW on cone blocks, H = 0 on Zero blocks.
//! ```
//!
//! Cone rows are eliminated, `Δz_K = H^{-1}(A_K Δx − r_{z,K})`, leaving
//!
//! ```text
//!     [ M      A_eqᵀ ] [Δx   ]   [ r_x + A_Kᵀ H^{-1} r_{z,K} ]
//!     [ A_eq   0     ] [Δz_eq] = [ r_{z,eq}                 ],    M = A_Kᵀ H^{-1} A_K,
//! ```
//!
//! with `M` assembled block by block: a NonNeg row `a` adds `a aᵀ / w_i²`; a PSD block adds
//! `M_ij = ⟨A_i, Q A_j Q⟩`. The saddle matrix gets a small static regularisation
//! (`+δ` on `M`, `−δ` on the equality rows), is factored by Bunch-Kaufman (`lblt`, which does not
//! fail on indefinite or singular matrices), and each solve is refined iteratively against the
//! unregularised matrix.

use crate::ConeKind;
use crate::cones::Scaling;
use crate::data::{Data, norm_inf};
use faer::Accum;
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::ldlt;
use faer::linalg::matmul::matmul;
use faer::prelude::*;

pub(crate) struct Kkt {
    n: usize,
    /// `L D Lᵀ` of the regularised matrix: unit `L` below the diagonal, `D` on it.
    factor: Mat<f64>,
    /// The equilibration `S` (the factored matrix is `S K S`).
    S: Vec<f64>,
    /// Pivots that the factorisation had to replace (dynamic regularisation).
    pub regularised_pivots: usize,
    refine_steps: usize,
}

impl Kkt {
    pub fn assemble(
        data: &Data,
        scalings: &[Scaling],
        static_reg: f64,
        refine_steps: usize,
    ) -> Kkt {
        let n = data.n;
        let dim = n + data.m_eq;
        let mut K0 = Mat::<f64>::zeros(dim, dim);
        for (blk, sc) in data.blocks.iter().zip(scalings) {
            match (blk.kind, sc) {
                (ConeKind::Zero, _) => {
                    for (i, row) in blk.rows.iter().enumerate() {
                        let r = n + blk.eq_off + i;
                        for &(var, val) in row {
                            K0[(r, var)] += val;
                            K0[(var, r)] += val;
                        }
                    }
                }
                (ConeKind::NonNeg, Scaling::NonNeg { w, .. }) => {
                    for (i, row) in blk.rows.iter().enumerate() {
                        let h = 1.0 / (w[i] * w[i]);
                        for &(p, ap) in row {
                            for &(q, aq) in row {
                                K0[(p, q)] += h * ap * aq;
                            }
                        }
                    }
                }
                (ConeKind::Psd, Scaling::Psd { d, Q, .. }) => {
                    let d = *d;
                    let mut Aj = Mat::<f64>::zeros(d, d);
                    let mut T = Mat::<f64>::zeros(d, d);
                    let mut QA = Mat::<f64>::zeros(d, d);
                    for cj in &blk.cols {
                        // T = Q A_j Q, by rank-2 updates when A_j is sparse.
                        if cj.entries.len() < d {
                            T.fill(0.0);
                            for &(k, l, v) in &cj.entries {
                                for c in 0..d {
                                    let (qlc, qkc) = (Q[(l, c)], Q[(k, c)]);
                                    for r in 0..d {
                                        T[(r, c)] += v * Q[(r, k)] * qlc;
                                        if k != l {
                                            T[(r, c)] += v * Q[(r, l)] * qkc;
                                        }
                                    }
                                }
                            }
                        } else {
                            Aj.fill(0.0);
                            for &(k, l, v) in &cj.entries {
                                Aj[(k, l)] += v;
                                if k != l {
                                    Aj[(l, k)] += v;
                                }
                            }
                            matmul(
                                QA.as_mut(),
                                Accum::Replace,
                                Q.as_ref(),
                                Aj.as_ref(),
                                1.0,
                                Par::Seq,
                            );
                            matmul(
                                T.as_mut(),
                                Accum::Replace,
                                QA.as_ref(),
                                Q.as_ref(),
                                1.0,
                                Par::Seq,
                            );
                        }
                        for ci in &blk.cols {
                            let mut m = 0.0;
                            for &(k, l, v) in &ci.entries {
                                m += if k == l {
                                    v * T[(k, l)]
                                } else {
                                    v * (T[(k, l)] + T[(l, k)])
                                };
                            }
                            K0[(ci.var, cj.var)] += m;
                        }
                    }
                }
                _ => unreachable!("scaling kind matches block kind"),
            }
        }
        // Symmetrise M (PSD contributions are symmetric only up to rounding).
        for c in 0..n {
            for r in 0..c {
                let m = 0.5 * (K0[(r, c)] + K0[(c, r)]);
                K0[(r, c)] = m;
                K0[(c, r)] = m;
            }
        }
        // Ruiz equilibration: K̃ = S K S with S diagonal, so that every row of K̃ has unit
        // max-norm. Near the end the Schur complement mixes entries of order 1/μ (blocks at
        // their apex) with entries of order 1; regularisation thresholds are only meaningful
        // on the equilibrated matrix.
        let mut S = vec![1.0f64; dim];
        let mut K = K0.clone();
        for _ in 0..8 {
            let mut done = true;
            for i in 0..dim {
                let r = (0..dim).fold(0.0f64, |m, j| m.max(K[(i, j)].abs()));
                let f = if r > 0.0 && r.is_finite() {
                    1.0 / r.sqrt()
                } else {
                    1.0
                };
                if (f - 1.0).abs() > 1e-2 {
                    done = false;
                }
                S[i] *= f;
                for j in 0..dim {
                    K[(i, j)] *= f;
                    K[(j, i)] *= f;
                }
            }
            if done {
                break;
            }
        }
        for i in 0..dim {
            K[(i, i)] += if i < n { static_reg } else { -static_reg };
        }
        // Quasi-definite LDLᵀ with the expected pivot signs (+ on M, − on equality rows); a
        // pivot that is tiny or has the wrong sign is replaced (dynamic regularisation, as
        // Clarabel does with QDLDL).
        let signs: Vec<i8> = (0..dim).map(|i| if i < n { 1 } else { -1 }).collect();
        let par = Par::Seq;
        let mut mem = MemBuffer::new(ldlt::factor::cholesky_in_place_scratch::<f64>(
            dim,
            par,
            Default::default(),
        ));
        let info = ldlt::factor::cholesky_in_place(
            K.as_mut(),
            ldlt::factor::LdltRegularization {
                dynamic_regularization_signs: Some(&signs),
                dynamic_regularization_delta: 1e-7,
                dynamic_regularization_epsilon: 1e-13,
            },
            par,
            MemStack::new(&mut mem),
            Default::default(),
        );
        let regularised_pivots = match info {
            Ok(i) => i.dynamic_regularization_count,
            Err(_) => dim,
        };
        Kkt {
            n,
            factor: K,
            S,
            regularised_pivots,
            refine_steps,
        }
    }

    /// Solves the KKT system for `(Δx, Δz)` given `(r_x, r_z)` (flat `r_z`), refining the
    /// answer against the full, unregularised system: the reduced system loses accuracy when
    /// `H` is ill-conditioned (a block near its apex), the full residual says by how much.
    pub fn solve(
        &self,
        data: &Data,
        scalings: &[Scaling],
        rx: &[f64],
        rz: &[f64],
        dx: &mut [f64],
        dz: &mut [f64],
    ) {
        self.solve_reduced(data, scalings, rx, rz, dx, dz);
        let n = self.n;
        let scale = 1.0 + norm_inf(rx).max(norm_inf(rz));
        let mut ex = vec![0.0; n];
        let mut ez = vec![0.0; data.len];
        let mut cx = vec![0.0; n];
        let mut cz = vec![0.0; data.len];
        let mut hz = vec![0.0; data.len];
        let mut last = f64::INFINITY;
        for _ in 0..self.refine_steps {
            // e_x = r_x − AᵀΔz,  e_z = r_z − (AΔx − HΔz)
            data.at_mul(dz, &mut ex);
            for i in 0..n {
                ex[i] = rx[i] - ex[i];
            }
            data.a_mul(dx, &mut ez);
            for (blk, sc) in data.blocks.iter().zip(scalings) {
                let rng = blk.off..blk.off + blk.len();
                if blk.kind != ConeKind::Zero {
                    sc.h(&dz[rng.clone()], &mut hz[rng.clone()]);
                } else {
                    hz[rng].fill(0.0);
                }
            }
            for k in 0..data.len {
                ez[k] = rz[k] - (ez[k] - hz[k]);
            }
            let e = norm_inf(&ex).max(norm_inf(&ez));
            if e.is_nan() || e >= last || e <= 1e-15 * scale {
                break;
            }
            last = e;
            self.solve_reduced(data, scalings, &ex, &ez, &mut cx, &mut cz);
            for i in 0..n {
                dx[i] += cx[i];
            }
            for k in 0..data.len {
                dz[k] += cz[k];
            }
        }
    }

    fn factor_solve(&self, v: &mut Col<f64>) {
        let L = self.factor.as_ref();
        for (i, s) in self.S.iter().enumerate() {
            v[i] *= s;
        }
        ldlt::solve::solve_in_place(
            L,
            L.diagonal(),
            v.as_mat_mut(),
            Par::Seq,
            MemStack::new(&mut []),
        );
        for (i, s) in self.S.iter().enumerate() {
            v[i] *= s;
        }
    }

    /// One solve through the reduced system (no refinement).
    fn solve_reduced(
        &self,
        data: &Data,
        scalings: &[Scaling],
        rx: &[f64],
        rz: &[f64],
        dx: &mut [f64],
        dz: &mut [f64],
    ) {
        let n = self.n;
        // t = H^{-1} r_z on cone blocks, 0 on Zero blocks.
        let mut t = vec![0.0; data.len];
        for (blk, sc) in data.blocks.iter().zip(scalings) {
            if blk.kind != ConeKind::Zero {
                let rng = blk.off..blk.off + blk.len();
                sc.h_inv(&rz[rng.clone()], &mut t[rng]);
            }
        }
        let mut at = vec![0.0; n];
        data.at_mul(&t, &mut at);
        let dim = n + data.m_eq;
        let mut rhs = Col::<f64>::zeros(dim);
        for i in 0..n {
            rhs[i] = rx[i] + at[i];
        }
        for blk in data.blocks.iter().filter(|b| b.kind == ConeKind::Zero) {
            for i in 0..blk.dim {
                rhs[n + blk.eq_off + i] = rz[blk.off + i];
            }
        }
        let mut v = rhs.clone();
        self.factor_solve(&mut v);
        for i in 0..n {
            dx[i] = v[i];
        }
        let mut adx = vec![0.0; data.len];
        data.a_mul(dx, &mut adx);
        for (blk, sc) in data.blocks.iter().zip(scalings) {
            let rng = blk.off..blk.off + blk.len();
            if blk.kind == ConeKind::Zero {
                for i in 0..blk.dim {
                    dz[blk.off + i] = v[n + blk.eq_off + i];
                }
            } else {
                sc.h_inv(&adx[rng.clone()], &mut dz[rng.clone()]);
                for k in rng {
                    dz[k] -= t[k];
                }
            }
        }
    }
}
