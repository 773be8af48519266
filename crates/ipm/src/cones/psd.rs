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
//! The Schur complement's entries are `M_ij = ⟨A_i, Q A_j Q⟩`, each pair once. For sparse `A_i`
//! and `A_j` (fewer than `d` entries) when the sparse `A_k` have at most `d²` entries together,
//! `M_ij` comes from the entries of `Q`, `(Q A_j Q)_ab = Σ v (Q_ak Q_bl + Q_al Q_bk)` over `A_j`'s entries, at
//! a cost of `nnz(A_i) nnz(A_j)`; otherwise `T = Q A_j Q` is formed for the other `A_j`, by
//! rank-one and rank-two updates when `A_j` is sparse, by two dense products when not, and
//! gives `M_ij = ⟨A_i, T⟩` for the sparse `A_i` and those before it.
//!
//! Blocks up to order [`SMALL`] use the kernels of `linalg.rs` (one-sided Jacobi SVD, Jacobi
//! eigenvalues) and never allocate; larger blocks go through faer, with the SVD from an
//! eigendecomposition ([`PsdCone::update_faer`]) and the step length by [`lanczos_min`].

use super::{BlockA, Cone, Schur};
use crate::linalg::{self, SMALL, symmetrise};
use faer::linalg::matmul::triangular::{self as tri, BlockStructure as B};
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

/// `c = a b` above `SMALL`, `c`, `a`, `b` with the triangular structures `sc`, `sa`, `sb`.
fn tmul(c: MatMut<f64>, sc: B, a: MatRef<f64>, sa: B, b: MatRef<f64>, sb: B) {
    tri::matmul(c, sc, Accum::Replace, a, sa, b, sb, 1.0, Par::Seq);
}

/// `c = a b` (`ta`: `aᵀ`; `tb`: `bᵀ`; not both), square `d × d`. `sym`: the product is
/// symmetric, and above `SMALL` only its lower half is formed, then mirrored.
fn mul(a: &[f64], b: &[f64], c: &mut [f64], d: usize, ta: bool, tb: bool, sym: bool) {
    if d <= SMALL {
        match (ta, tb) {
            (false, false) => linalg::matmul(a, b, c, d),
            (true, _) => linalg::matmul_tn(a, b, c, d),
            (false, true) => linalg::matmul_nt(a, b, c, d),
        }
        if sym {
            symmetrise(c, d, false);
        }
        return;
    }
    let (a, b) = (mat_ref(a, d), mat_ref(b, d));
    let a = if ta { a.transpose() } else { a };
    let b = if tb { b.transpose() } else { b };
    let sc = if sym {
        B::TriangularLower
    } else {
        B::Rectangular
    };
    tmul(mat_mut(c, d), sc, a, B::Rectangular, b, B::Rectangular);
    for j in (0..d).filter(|_| sym) {
        for i in 0..j {
            c[i + j * d] = c[j + i * d];
        }
    }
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

/// A lower bound `θ − ε` on `λ_min(t)`, `d > SMALL`: `θ ≥ λ_min` the smallest Ritz value of at
/// most 60 Lanczos steps (fully reorthogonalised, in `basis`), `ε` its residual plus
/// `10⁻⁶ max(|θ|, 1)`, confirmed by a Cholesky of `t − (θ − ε) I` (`None` if it fails).
fn lanczos_min(t: &[f64], d: usize, basis: &mut [f64]) -> Option<f64> {
    let (tm, kmax) = (mat_ref(t, d), d.min(60));
    let (mut ab, mut bound) = (Vec::with_capacity(2 * kmax), f64::NAN);
    let x0 = |i: usize| (i as f64 * 0.618034 + 0.3).fract() - 0.5;
    let n0 = (0..d).map(|i| x0(i) * x0(i)).sum::<f64>().sqrt();
    (0..d).for_each(|i| basis[i] = x0(i) / n0);
    for k in 0..kmax {
        let (done, next) = basis.split_at_mut((k + 1) * d);
        let w = &mut next[..d];
        let qk = MatRef::from_column_major_slice(&done[k * d..], d, 1);
        MatMut::from_column_major_slice_mut(w, d, 1).copy_from(tm * qk);
        let mut alpha = 0.0;
        for i in (0..=k).rev().chain((0..=k).rev()) {
            let qi = &done[i * d..(i + 1) * d];
            let h = linalg::dot(qi, w);
            w.iter_mut().zip(qi).for_each(|(w, q)| *w -= h * q);
            alpha += if i == k { h } else { 0.0 };
        }
        let (beta, e_t) = (linalg::norm2(w), 1e-12 * alpha.abs());
        w.iter_mut().for_each(|x| *x /= beta);
        ab.extend([alpha, beta]);
        if (k + 1) % 5 == 0 || k + 1 == kmax || beta <= e_t {
            let off = |i: usize, j: usize| ab[2 * i.min(j) + 1] * f64::from(i.abs_diff(j) == 1);
            let n = k + 1;
            let tk = Mat::from_fn(n, n, |i, j| if i == j { ab[2 * i] } else { off(i, j) });
            let e = tk.self_adjoint_eigen(Side::Lower).ok()?;
            let theta = e.S().column_vector()[0];
            let res = beta * e.U()[(k, 0)].abs();
            bound = theta - res - 1e-6 * theta.abs().max(1.0);
            if res <= 1e-7 * theta.abs().max(1.0) || beta <= e_t {
                break;
            }
        }
    }
    let sh = Mat::from_fn(d, d, |i, j| t[i + j * d] - f64::from(i == j) * bound);
    sh.llt(Side::Lower).ok().map(|_| bound)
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

    /// `P = L_zᵀ L_s = U Λ Vᵀ` from `PᵀP = V Λ² Vᵀ`, `U = P V Λ^{-1}` when `cond(P) ≤ 10³` (the
    /// squaring costs ≤ 6 digits of `Λ²` and of `U`'s orthogonality); else faer's thin SVD.
    fn update_faer(&mut self, s: &[f64], z: &[f64]) -> bool {
        let (d, n2) = (self.d, self.d * self.d);
        let (Ok(ls), Ok(lz)) = (
            mat_ref(s, d).llt(Side::Lower),
            mat_ref(z, d).llt(Side::Lower),
        ) else {
            return false;
        };
        let (ls, lz) = (ls.L(), lz.L());
        let (wls, rest) = self.work.split_at_mut(n2);
        let (wlz, rest) = rest.split_at_mut(n2);
        let (wv, wu) = rest.split_at_mut(n2);
        mat_mut(wls, d).copy_from(ls);
        mat_mut(wlz, d).copy_from(lz);
        let (rect, lower, upper) = (B::Rectangular, B::TriangularLower, B::TriangularUpper);
        let (mut p, mut ptp) = (Mat::<f64>::zeros(d, d), Mat::<f64>::zeros(d, d));
        tmul(p.as_mut(), rect, lz.transpose(), upper, ls, lower);
        tmul(ptp.as_mut(), lower, p.transpose(), rect, p.as_ref(), rect);
        if let Ok(e) = ptp.self_adjoint_eigen(Side::Lower) {
            let l2 = e.S().column_vector();
            if l2[0] > 0.0 && l2[d - 1] <= 1e6 * l2[0] {
                let inv = Col::<f64>::from_fn(d, |j| 1.0 / l2[j].sqrt());
                self.lambda
                    .iter_mut()
                    .zip(inv.iter())
                    .for_each(|(l, i)| *l = 1.0 / i);
                mat_mut(wv, d).copy_from(e.U());
                mat_mut(wu, d).copy_from(&p * e.U() * inv.as_diagonal());
                return true;
            }
        }
        let Ok(svd) = p.thin_svd() else {
            return false;
        };
        let sv = svd.S().column_vector();
        self.lambda
            .iter_mut()
            .zip(sv.iter())
            .for_each(|(l, s)| *l = *s);
        mat_mut(wv, d).copy_from(svd.V());
        mat_mut(wu, d).copy_from(svd.U());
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
        mul(ls, v, &mut self.r, d, false, false, false);
        // V ← L_z U Λ^{-1/2} (V is no longer needed); r^{-1} is its transpose.
        mul(lz, u, v, d, false, false, false);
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
        mul(v, v, &mut self.q, d, false, true, true);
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
        mul(u, &self.rinv, &mut self.t1, self.d, false, true, false);
        mul(&self.rinv, &self.t1, out, self.d, false, false, true);
    }
    fn w_inv(&mut self, u: &[f64], out: &mut [f64]) {
        mul(u, &self.rinv, &mut self.t1, self.d, false, false, false);
        mul(&self.rinv, &self.t1, out, self.d, true, false, true);
    }
    /// `1 / max(0, −λ_min(Λ^{-1/2} δ Λ^{-1/2}))`; above `SMALL`, `λ_min` from [`lanczos_min`]
    /// (full eigenvalues when it fails).
    fn max_step(&mut self, delta: &[f64]) -> f64 {
        let (d, l) = (self.d, &self.lambda);
        let t = &mut self.t2[..d * d];
        for c in 0..d {
            for r in 0..d {
                t[r + c * d] = delta[r + c * d] / (l[r] * l[c]).sqrt();
            }
        }
        symmetrise(t, d, false);
        let big = d > SMALL && t.iter().all(|x| x.is_finite());
        let e = big.then(|| lanczos_min(t, d, &mut self.work));
        let e = e.flatten().unwrap_or_else(|| min_eig(t, d, &mut self.t1));
        if e.is_nan() {
            0.0
        } else if e < 0.0 {
            -1.0 / e
        } else {
            f64::INFINITY
        }
    }
    /// `(uv + vu)/2 = (uv + (uv)ᵀ)/2` for the symmetric `u`, `v`.
    fn jordan(&mut self, u: &[f64], v: &[f64], out: &mut [f64]) {
        mul(u, v, out, self.d, false, false, false);
        symmetrise(out, self.d, false);
    }
    fn add_schur(&mut self, a: &BlockA, sink: &mut Schur) {
        let d = self.d;
        let q = &self.q;
        let (t, aj, qa) = (&mut self.t1, &mut self.t2, &mut self.work[..d * d]);
        let nnz: usize = a.cols().map(|c| c.entries.len()).filter(|&n| n < d).sum();
        let sparse = |n: usize| n < d && nnz <= d * d;
        // Each pair once (M is symmetric), from the side whose T = Q A_j Q is formed if any.
        for (jj, cj) in a.cols().enumerate() {
            if sparse(cj.entries.len()) {
                // Two sparse A_i, A_j: ⟨A_i, Q A_j Q⟩ from the entries of Q (SDPA's formula
                // for sparse pairs), T never formed: (Q A_j Q)_ab = Σ_kl v (Q_ak Q_bl +
                // Q_al Q_bk) over A_j's entries (k, l, v), reading columns k and l of Q.
                let qe = |r: usize, c: usize| q[r + c * d];
                for ci in a.cols().take(jj + 1).filter(|c| sparse(c.entries.len())) {
                    let mut m = 0.0;
                    for &(ia, ib, w) in ci.entries {
                        let mut t_ab = 0.0;
                        for &(k, l, v) in cj.entries {
                            t_ab += if k == l {
                                v * qe(ia, k) * qe(ib, k)
                            } else {
                                v * (qe(ia, k) * qe(ib, l) + qe(ia, l) * qe(ib, k))
                            };
                        }
                        m += if ia == ib { w * t_ab } else { 2.0 * w * t_ab };
                    }
                    sink.add(ci.var, cj.var, m);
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
                mul(q, aj, qa, d, false, false, false);
                mul(qa, q, t, d, false, false, true);
            }
            for (_, ci) in a
                .cols()
                .enumerate()
                .filter(|(i, c)| *i <= jj || sparse(c.entries.len()))
            {
                let mut m = 0.0;
                for &(k, l, v) in ci.entries {
                    m += if k == l {
                        v * t[k + l * d]
                    } else {
                        v * (t[k + l * d] + t[l + k * d])
                    };
                }
                sink.add(ci.var, cj.var, m);
            }
        }
    }
}
