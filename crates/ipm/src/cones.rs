//! Nesterov-Todd scaling of the nonnegative orthant and the PSD cone, one block at a time
//! (docs/ipm.md §3; Vandenberghe, "The CVXOPT linear and quadratic cone program solvers", §4).
//!
//! For a block with `s, z` in the interior the NT scaling `W` satisfies `W z = W^{-T} s = λ`.
//! * NonNeg: `W = diag(w)`, `w = sqrt(s ./ z)`, `λ = sqrt(s .* z)`.
//! * PSD: `s = L_s L_sᵀ`, `z = L_z L_zᵀ`, `L_zᵀ L_s = U Λ Vᵀ` (SVD); `r = L_s V Λ^{-1/2}`,
//!   `r^{-1} = Λ^{-1/2} Uᵀ L_zᵀ`; `W(u) = rᵀ u r`, `W^{-T}(u) = r^{-1} u r^{-T}`, `λ = diag(Λ)`.
//!   Then `H = WᵀW: u ↦ G u G` with `G = r rᵀ` the NT scaling point (`G z G = s`), and
//!   `H^{-1}: u ↦ Q u Q` with `Q = G^{-1} = L_z U Λ^{-1} Uᵀ L_zᵀ`.
//!
//! The Jordan product is `u ∘ v = u .* v` (orthant) and `(uv + vu)/2` (PSD); in the scaled space
//! `λ` is diagonal, so `λ \ d` is `d_ij · 2/(λ_i + λ_j)`.

use faer::linalg::matmul::matmul;
use faer::prelude::*;
use faer::{Accum, Side};

pub(crate) fn mat_ref(v: &[f64], d: usize) -> MatRef<'_, f64> {
    MatRef::from_column_major_slice(v, d, d)
}

pub(crate) fn mat_mut(v: &mut [f64], d: usize) -> MatMut<'_, f64> {
    MatMut::from_column_major_slice_mut(v, d, d)
}

/// `out = aᵀ u a` (or `a u aᵀ` when `transpose_left` is false) for square `a`.
fn congruence(a: MatRef<'_, f64>, u: MatRef<'_, f64>, out: &mut [f64], a_transposed_left: bool) {
    let d = a.nrows();
    let mut t = Mat::<f64>::zeros(d, d);
    let mut o = mat_mut(out, d);
    if a_transposed_left {
        matmul(t.as_mut(), Accum::Replace, u, a, 1.0, Par::Seq);
        matmul(
            o.rb_mut(),
            Accum::Replace,
            a.transpose(),
            t.as_ref(),
            1.0,
            Par::Seq,
        );
    } else {
        matmul(t.as_mut(), Accum::Replace, u, a.transpose(), 1.0, Par::Seq);
        matmul(o.rb_mut(), Accum::Replace, a, t.as_ref(), 1.0, Par::Seq);
    }
    symmetrise(out, d);
}

pub(crate) fn symmetrise(v: &mut [f64], d: usize) {
    for c in 0..d {
        for r in 0..c {
            let m = 0.5 * (v[r + c * d] + v[c + r * d]);
            v[r + c * d] = m;
            v[c + r * d] = m;
        }
    }
}

/// Smallest eigenvalue of a symmetric matrix (column-major).
pub(crate) fn min_eig(v: &[f64], d: usize) -> Option<f64> {
    if d == 0 {
        return Some(f64::INFINITY);
    }
    let m = mat_ref(v, d);
    m.self_adjoint_eigenvalues(Side::Lower).ok().map(|e| e[0])
}

/// The NT scaling of one block.
#[derive(Clone, Debug)]
#[allow(clippy::large_enum_variant)] // one per block, built once per iteration
pub(crate) enum Scaling {
    /// Zero cone: no scaling (`s = 0`, `z` free).
    Zero,
    NonNeg {
        w: Vec<f64>,
        lambda: Vec<f64>,
    },
    Psd {
        d: usize,
        r: Mat<f64>,
        rinv: Mat<f64>,
        /// `G = r rᵀ`.
        G: Mat<f64>,
        /// `Q = G^{-1}`.
        Q: Mat<f64>,
        lambda: Vec<f64>,
    },
}

/// A block whose `s` or `z` is not in the interior (Cholesky or SVD failed).
#[derive(Debug)]
pub(crate) struct NotInterior;

impl Scaling {
    /// The scaling `W = I` (used for the initial point).
    pub fn identity(kind: crate::ConeKind, d: usize) -> Scaling {
        match kind {
            crate::ConeKind::Zero => Scaling::Zero,
            crate::ConeKind::NonNeg => Scaling::NonNeg {
                w: vec![1.0; d],
                lambda: vec![1.0; d],
            },
            crate::ConeKind::Psd => Scaling::Psd {
                d,
                r: Mat::identity(d, d),
                rinv: Mat::identity(d, d),
                G: Mat::identity(d, d),
                Q: Mat::identity(d, d),
                lambda: vec![1.0; d],
            },
        }
    }

    pub fn nonneg(s: &[f64], z: &[f64]) -> Result<Scaling, NotInterior> {
        if s.iter()
            .chain(z)
            .any(|&v| v.is_nan() || v <= 0.0 || !v.is_finite())
        {
            return Err(NotInterior);
        }
        let w = s.iter().zip(z).map(|(s, z)| (s / z).sqrt()).collect();
        let lambda = s.iter().zip(z).map(|(s, z)| (s * z).sqrt()).collect();
        Ok(Scaling::NonNeg { w, lambda })
    }

    pub fn psd(s: &[f64], z: &[f64], d: usize) -> Result<Scaling, NotInterior> {
        let Ls = mat_ref(s, d).llt(Side::Lower).map_err(|_| NotInterior)?;
        let Lz = mat_ref(z, d).llt(Side::Lower).map_err(|_| NotInterior)?;
        let (Ls, Lz) = (Ls.L(), Lz.L());
        let prod = Lz.transpose() * Ls;
        let svd = prod.thin_svd().map_err(|_| NotInterior)?;
        let lambda: Vec<f64> = (0..d).map(|i| svd.S()[i]).collect();
        if lambda
            .iter()
            .any(|&l| l.is_nan() || l <= 0.0 || !l.is_finite())
        {
            return Err(NotInterior);
        }
        let isq = |i: usize| 1.0 / lambda[i].sqrt();
        // r = L_s V Λ^{-1/2}
        let mut r = Ls * svd.V();
        for j in 0..d {
            let f = isq(j);
            r.col_mut(j).iter_mut().for_each(|v| *v *= f);
        }
        // r^{-1} = Λ^{-1/2} Uᵀ L_zᵀ
        let mut rinv = svd.U().transpose() * Lz.transpose();
        for i in 0..d {
            let f = isq(i);
            rinv.row_mut(i).iter_mut().for_each(|v| *v *= f);
        }
        let G = &r * r.transpose();
        let Q = rinv.transpose() * &rinv;
        Ok(Scaling::Psd {
            d,
            r,
            rinv,
            G,
            Q,
            lambda,
        })
    }

    /// `out = W u`.
    pub fn w(&self, u: &[f64], out: &mut [f64]) {
        match self {
            Scaling::Zero => out.fill(0.0),
            Scaling::NonNeg { w, .. } => {
                for i in 0..u.len() {
                    out[i] = u[i] * w[i];
                }
            }
            Scaling::Psd { d, r, .. } => congruence(r.as_ref(), mat_ref(u, *d), out, true),
        }
    }

    /// `out = W^{-T} u`.
    pub fn w_inv_t(&self, u: &[f64], out: &mut [f64]) {
        match self {
            Scaling::Zero => out.fill(0.0),
            Scaling::NonNeg { w, .. } => {
                for i in 0..u.len() {
                    out[i] = u[i] / w[i];
                }
            }
            Scaling::Psd { d, rinv, .. } => congruence(rinv.as_ref(), mat_ref(u, *d), out, false),
        }
    }

    /// `out = Wᵀ u`.
    pub fn w_t(&self, u: &[f64], out: &mut [f64]) {
        match self {
            Scaling::Zero => out.fill(0.0),
            Scaling::NonNeg { w, .. } => {
                for i in 0..u.len() {
                    out[i] = u[i] * w[i];
                }
            }
            Scaling::Psd { d, r, .. } => congruence(r.as_ref(), mat_ref(u, *d), out, false),
        }
    }

    /// `out = H u = WᵀW u`.
    pub fn h(&self, u: &[f64], out: &mut [f64]) {
        match self {
            Scaling::Zero => out.fill(0.0),
            Scaling::NonNeg { w, .. } => {
                for i in 0..u.len() {
                    out[i] = u[i] * w[i] * w[i];
                }
            }
            Scaling::Psd { d, G, .. } => congruence(G.as_ref(), mat_ref(u, *d), out, false),
        }
    }

    /// `out = H^{-1} u`.
    pub fn h_inv(&self, u: &[f64], out: &mut [f64]) {
        match self {
            Scaling::Zero => out.fill(0.0),
            Scaling::NonNeg { w, .. } => {
                for i in 0..u.len() {
                    out[i] = u[i] / (w[i] * w[i]);
                }
            }
            Scaling::Psd { d, Q, .. } => congruence(Q.as_ref(), mat_ref(u, *d), out, false),
        }
    }

    /// `out = λ \ u` (inverse Jordan product with λ).
    pub fn lambda_div(&self, u: &[f64], out: &mut [f64]) {
        match self {
            Scaling::Zero => out.fill(0.0),
            Scaling::NonNeg { lambda, .. } => {
                for i in 0..u.len() {
                    out[i] = u[i] / lambda[i];
                }
            }
            Scaling::Psd { d, lambda, .. } => {
                let d = *d;
                for c in 0..d {
                    for r in 0..d {
                        out[r + c * d] = 2.0 * u[r + c * d] / (lambda[r] + lambda[c]);
                    }
                }
            }
        }
    }

    /// `out = λ ∘ λ`.
    pub fn lambda_sq(&self, out: &mut [f64]) {
        match self {
            Scaling::Zero => out.fill(0.0),
            Scaling::NonNeg { lambda, .. } => {
                for i in 0..lambda.len() {
                    out[i] = lambda[i] * lambda[i];
                }
            }
            Scaling::Psd { d, lambda, .. } => {
                out.fill(0.0);
                for i in 0..*d {
                    out[i + i * d] = lambda[i] * lambda[i];
                }
            }
        }
    }

    /// Largest `α` with `λ + α Δ ⪰ 0` for a scaled direction `Δ` (∞ if none binds).
    pub fn max_step(&self, delta: &[f64]) -> f64 {
        match self {
            Scaling::Zero => f64::INFINITY,
            Scaling::NonNeg { lambda, .. } => {
                let mut a = f64::INFINITY;
                for i in 0..lambda.len() {
                    if delta[i] < 0.0 {
                        a = a.min(-lambda[i] / delta[i]);
                    }
                }
                a
            }
            Scaling::Psd { d, lambda, .. } => {
                let d = *d;
                let mut t = vec![0.0; d * d];
                for c in 0..d {
                    for r in 0..d {
                        t[r + c * d] = delta[r + c * d] / (lambda[r] * lambda[c]).sqrt();
                    }
                }
                symmetrise(&mut t, d);
                match min_eig(&t, d) {
                    Some(e) if e < 0.0 => -1.0 / e,
                    Some(_) => f64::INFINITY,
                    None => 0.0,
                }
            }
        }
    }
}

/// `out = u ∘ v` for one block of the given kind.
pub(crate) fn jordan(kind: crate::ConeKind, d: usize, u: &[f64], v: &[f64], out: &mut [f64]) {
    match kind {
        crate::ConeKind::Zero => out.fill(0.0),
        crate::ConeKind::NonNeg => {
            for i in 0..d {
                out[i] = u[i] * v[i];
            }
        }
        crate::ConeKind::Psd => {
            let (a, b) = (mat_ref(u, d), mat_ref(v, d));
            let mut o = mat_mut(out, d);
            matmul(o.rb_mut(), Accum::Replace, a, b, 0.5, Par::Seq);
            matmul(o.rb_mut(), Accum::Add, b, a, 0.5, Par::Seq);
        }
    }
}
