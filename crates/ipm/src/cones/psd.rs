//! The cone of symmetric positive semidefinite `d × d` matrices (Todd, Toh & Tütüncü 1998;
//! Vandenberghe's CVXOPT notes, §4; docs/ipm.md §3).
//!
//! NT scaling: `s = L_s L_sᵀ`, `z = L_z L_zᵀ`, `L_zᵀ L_s = U Λ Vᵀ` (SVD); `r = L_s V Λ^{-1/2}`,
//! `r^{-1} = Λ^{-1/2} Uᵀ L_zᵀ`; `W(u) = rᵀ u r`, `Wᵀ(u) = r u rᵀ`, `W^{-T}(u) = r^{-1} u r^{-T}`,
//! `W^{-1}(u) = r^{-T} u r^{-1}`, `λ = diag(Λ)`. Then `H = WᵀW: u ↦ G u G` with
//! `G = r rᵀ` the scaling point (`G z G = s`), and `H^{-1}: u ↦ Q u Q` with
//! `Q = G^{-1} = L_z U Λ^{-1} Uᵀ L_zᵀ`, which the Schur complement uses; the Newton system
//! applies `W^{-T}` and `W^{-1}` (docs/ipm.md §4). The Jordan product is `(uv + vu)/2`; in the scaled
//! space `λ` is diagonal, so `λ \ u` is `u_ij · 2/(λ_i + λ_j)`.
//!
//! The Schur complement's entries are `M_ij = ⟨A_i, Q A_j Q⟩`. For a sparse `A_j` (fewer than
//! `d` entries) when all of `A` has at most `d²` entries, each `M_ij` comes from the entries of
//! `Q` directly, `(Q A_j Q)_ab = Σ v (Q_ak Q_lb + Q_al Q_kb)` over `A_j`'s entries, at a cost of
//! `nnz(A_i) nnz(A_j)`; otherwise `Q A_j Q` is formed, by rank-one (diagonal) and rank-two
//! (off-diagonal) updates when `A_j` is sparse, by two dense products when not, and then
//! the inner products with the sparse `A_i`.
//!
//! Blocks up to order [`SMALL`] use the kernels of `linalg.rs` (one-sided Jacobi SVD, Jacobi
//! eigenvalues) and never allocate; larger blocks go through faer.

use super::{BlockA, Cone};
use crate::linalg::{self, SMALL, symmetrise};
use faer::linalg::matmul::matmul;
use faer::prelude::*;
use faer::{Accum, Side};

pub(crate) struct PsdCone {
    d: usize,
    lambda: Vec<f64>,
    /// `r`, `r^{-1}`, `Q = G^{-1} = r^{-T} r^{-1}`, column-major `d × d`.
    r: Vec<f64>,
    rinv: Vec<f64>,
    q: Vec<f64>,
    /// Scratch: `L_s`, `L_z`, `V`, `U` (`4 d²`), and two more `d × d`.
    work: Vec<f64>,
    t1: Vec<f64>,
    t2: Vec<f64>,
}

fn mat_ref(v: &[f64], d: usize) -> MatRef<'_, f64> {
    MatRef::from_column_major_slice(&v[..d * d], d, d)
}

fn mat_mut(v: &mut [f64], d: usize) -> MatMut<'_, f64> {
    MatMut::from_column_major_slice_mut(&mut v[..d * d], d, d)
}

/// `c = a b` (`ta`: `aᵀ`; `tb`: `bᵀ`), square `d × d`.
fn mul(a: &[f64], b: &[f64], c: &mut [f64], d: usize, ta: bool, tb: bool) {
    if d <= SMALL {
        match (ta, tb) {
            (false, false) => linalg::matmul(a, b, c, d),
            (true, false) => linalg::matmul_tn(a, b, c, d),
            (false, true) => linalg::matmul_nt(a, b, c, d),
            (true, true) => {
                linalg::matmul(b, a, c, d);
                transpose_in_place(c, d);
            }
        }
    } else {
        let (a, b) = (mat_ref(a, d), mat_ref(b, d));
        let a = if ta { a.transpose() } else { a };
        let b = if tb { b.transpose() } else { b };
        matmul(mat_mut(c, d), Accum::Replace, a, b, 1.0, Par::Seq);
    }
}

fn transpose_in_place(c: &mut [f64], d: usize) {
    for j in 0..d {
        for i in 0..j {
            c.swap(i + j * d, j + i * d);
        }
    }
}

/// `out = aᵀ u a` (`left_t`) or `out = a u aᵀ`, symmetrised.
fn congruence(a: &[f64], u: &[f64], out: &mut [f64], tmp: &mut [f64], d: usize, left_t: bool) {
    if left_t {
        mul(u, a, tmp, d, false, false);
        mul(a, tmp, out, d, true, false);
    } else {
        mul(u, a, tmp, d, false, true);
        mul(a, tmp, out, d, false, false);
    }
    symmetrise(out, d);
}

/// The smallest eigenvalue of the symmetric `v` (`scratch` of `d²`); NaN on failure.
fn min_eig(v: &[f64], d: usize, scratch: &mut [f64]) -> f64 {
    if d == 0 {
        return f64::INFINITY;
    }
    if v[..d * d].iter().any(|x| !x.is_finite()) {
        return f64::NAN;
    }
    if d <= SMALL {
        scratch[..d * d].copy_from_slice(&v[..d * d]);
        return linalg::min_eig_jacobi(&mut scratch[..d * d], d);
    }
    mat_ref(v, d)
        .self_adjoint_eigenvalues(Side::Lower)
        .ok()
        .and_then(|e| e.first().copied())
        .unwrap_or(f64::NAN)
}

impl PsdCone {
    pub fn new(d: usize) -> Self {
        let m = || vec![0.0; d * d];
        let mut c = PsdCone {
            d,
            lambda: vec![1.0; d],
            r: m(),
            rinv: m(),
            q: m(),
            work: vec![0.0; 4 * d * d],
            t1: m(),
            t2: m(),
        };
        c.set_identity();
        c
    }

    fn update_small(&mut self, s: &[f64], z: &[f64]) -> bool {
        let (d, n2) = (self.d, self.d * self.d);
        let (ls, rest) = self.work.split_at_mut(n2);
        let (lz, rest) = rest.split_at_mut(n2);
        let (v, u) = rest.split_at_mut(n2);
        ls.copy_from_slice(&s[..n2]);
        lz.copy_from_slice(&z[..n2]);
        if !linalg::cholesky(ls, d) || !linalg::cholesky(lz, d) {
            return false;
        }
        // U ← L_zᵀ L_s, then its SVD in place.
        linalg::matmul_tn(lz, ls, u, d);
        linalg::svd_jacobi(u, v, &mut self.lambda, d)
    }

    fn update_faer(&mut self, s: &[f64], z: &[f64]) -> bool {
        let (d, n2) = (self.d, self.d * self.d);
        let (Ok(ls), Ok(lz)) = (
            mat_ref(s, d).llt(Side::Lower),
            mat_ref(z, d).llt(Side::Lower),
        ) else {
            return false;
        };
        let (ls, lz) = (ls.L(), lz.L());
        let prod = lz.transpose() * ls;
        let Ok(svd) = prod.thin_svd() else {
            return false;
        };
        for i in 0..d {
            self.lambda[i] = svd.S()[i];
        }
        let (wls, rest) = self.work.split_at_mut(n2);
        let (wlz, rest) = rest.split_at_mut(n2);
        let (wv, wu) = rest.split_at_mut(n2);
        for c in 0..d {
            for r in 0..d {
                wls[r + c * d] = ls[(r, c)];
                wlz[r + c * d] = lz[(r, c)];
                wv[r + c * d] = svd.V()[(r, c)];
                wu[r + c * d] = svd.U()[(r, c)];
            }
        }
        true
    }

    /// From `L_s, L_z, V, U, λ` in `work`: `r`, `r^{-1}`, `Q`.
    fn finish(&mut self) -> bool {
        let (d, n2) = (self.d, self.d * self.d);
        if self.lambda.iter().any(|&l| !l.is_finite() || l <= 0.0) {
            return false;
        }
        let (ls, rest) = self.work.split_at_mut(n2);
        let (lz, rest) = rest.split_at_mut(n2);
        let (v, u) = rest.split_at_mut(n2);
        // r = L_s V Λ^{-1/2}
        mul(ls, v, &mut self.r, d, false, false);
        // V ← L_z U Λ^{-1/2} (V is no longer needed); r^{-1} is its transpose.
        mul(lz, u, v, d, false, false);
        for j in 0..d {
            let f = 1.0 / self.lambda[j].sqrt();
            for i in 0..d {
                self.r[i + j * d] *= f;
                v[i + j * d] *= f;
            }
        }
        for j in 0..d {
            for i in 0..d {
                self.rinv[i + j * d] = v[j + i * d];
            }
        }
        // Q = r^{-T} r^{-1} = V Vᵀ
        mul(v, v, &mut self.q, d, false, true);
        symmetrise(&mut self.q, d);
        true
    }
}

impl Cone for PsdCone {
    fn set_identity(&mut self) {
        let d = self.d;
        self.lambda.fill(1.0);
        for m in [&mut self.r, &mut self.rinv, &mut self.q] {
            m.fill(0.0);
            for i in 0..d {
                m[i + i * d] = 1.0;
            }
        }
    }
    fn update(&mut self, s: &[f64], z: &[f64]) -> bool {
        let ok = if self.d <= SMALL {
            self.update_small(s, z)
        } else {
            self.update_faer(s, z)
        };
        ok && self.finish()
    }
    fn add_e(&self, v: &mut [f64], t: f64) {
        for i in 0..self.d {
            v[i + i * self.d] += t;
        }
    }
    fn min_eig(&mut self, v: &[f64]) -> f64 {
        min_eig(v, self.d, &mut self.t1)
    }
    fn lambda_sq(&self, out: &mut [f64]) {
        out.fill(0.0);
        for (i, l) in self.lambda.iter().enumerate() {
            out[i + i * self.d] = l * l;
        }
    }
    fn lambda_div(&self, u: &[f64], out: &mut [f64]) {
        let (d, l) = (self.d, &self.lambda);
        for c in 0..d {
            for r in 0..d {
                out[r + c * d] = 2.0 * u[r + c * d] / (l[r] + l[c]);
            }
        }
    }
    fn w_inv_t(&mut self, u: &[f64], out: &mut [f64]) {
        congruence(&self.rinv, u, out, &mut self.t1, self.d, false);
    }
    fn w_inv(&mut self, u: &[f64], out: &mut [f64]) {
        congruence(&self.rinv, u, out, &mut self.t1, self.d, true);
    }
    /// `1 / max(0, −λ_min(Λ^{-1/2} δ Λ^{-1/2}))`.
    fn max_step(&mut self, delta: &[f64]) -> f64 {
        let (d, l) = (self.d, &self.lambda);
        let t = &mut self.t2[..d * d];
        for c in 0..d {
            for r in 0..d {
                t[r + c * d] = delta[r + c * d] / (l[r] * l[c]).sqrt();
            }
        }
        symmetrise(t, d);
        let e = min_eig(t, d, &mut self.t1);
        if e.is_nan() {
            0.0
        } else if e < 0.0 {
            -1.0 / e
        } else {
            f64::INFINITY
        }
    }
    fn jordan(&mut self, u: &[f64], v: &[f64], out: &mut [f64]) {
        let d = self.d;
        mul(u, v, out, d, false, false);
        mul(v, u, &mut self.t1, d, false, false);
        for (o, t) in out[..d * d].iter_mut().zip(&self.t1) {
            *o = 0.5 * (*o + t);
        }
    }
    fn add_schur(&mut self, a: &BlockA, put: &mut dyn FnMut(usize, usize, f64)) {
        let d = self.d;
        let q = &self.q;
        let (t, aj, qa) = (&mut self.t1, &mut self.t2, &mut self.work[..d * d]);
        let nnz: usize = a.cols().map(|c| c.entries.len()).sum();
        for cj in a.cols() {
            if cj.entries.len() < d && nnz <= d * d {
                // A_j sparse and A's entries fewer than T's: each ⟨A_i, Q A_j Q⟩ from the
                // entries of Q directly (SDPA's formula for sparse pairs), T never formed:
                // (Q A_j Q)_ab = Σ_kl v (Q_ak Q_lb + Q_al Q_kb) over A_j's entries (k, l, v).
                let qe = |r: usize, c: usize| q[r + c * d];
                for ci in a.cols() {
                    let mut m = 0.0;
                    for &(ia, ib, w) in ci.entries {
                        let mut t_ab = 0.0;
                        for &(k, l, v) in cj.entries {
                            t_ab += if k == l {
                                v * qe(ia, k) * qe(k, ib)
                            } else {
                                v * (qe(ia, k) * qe(l, ib) + qe(ia, l) * qe(k, ib))
                            };
                        }
                        m += if ia == ib { w * t_ab } else { 2.0 * w * t_ab };
                    }
                    put(ci.var, cj.var, m);
                }
                continue;
            }
            // T = Q A_j Q, by rank-one and rank-two updates when A_j is sparse.
            if cj.entries.len() < d {
                t.fill(0.0);
                for &(k, l, v) in cj.entries {
                    for c in 0..d {
                        let (qlc, qkc) = (v * q[l + c * d], v * q[k + c * d]);
                        let (col, qk, ql) = (
                            &mut t[c * d..(c + 1) * d],
                            &q[k * d..(k + 1) * d],
                            &q[l * d..(l + 1) * d],
                        );
                        if k == l {
                            for (x, y) in col.iter_mut().zip(qk) {
                                *x += y * qlc;
                            }
                        } else {
                            for ((x, y), w) in col.iter_mut().zip(qk).zip(ql) {
                                *x += y * qlc + w * qkc;
                            }
                        }
                    }
                }
            } else {
                aj.fill(0.0);
                for &(k, l, v) in cj.entries {
                    aj[k + l * d] += v;
                    if k != l {
                        aj[l + k * d] += v;
                    }
                }
                mul(q, aj, qa, d, false, false);
                mul(qa, q, t, d, false, false);
            }
            for ci in a.cols() {
                let mut m = 0.0;
                for &(k, l, v) in ci.entries {
                    m += if k == l {
                        v * t[k + l * d]
                    } else {
                        v * (t[k + l * d] + t[l + k * d])
                    };
                }
                put(ci.var, cj.var, m);
            }
        }
    }
}
