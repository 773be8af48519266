//! Nesterov-Todd scaling of the nonnegative orthant and the PSD cone, one block at a time
//! (docs/ipm.md §3; Vandenberghe, "The CVXOPT linear and quadratic cone program solvers", §4).
//!
//! For a block with `s, z` in the interior the NT scaling `W` satisfies `W z = W^{-T} s = λ`.
//! * NonNeg: `W = diag(w)`, `w = sqrt(s ./ z)`, `λ = sqrt(s .* z)`.
//! * SOC (`J = diag(1, −I)`, `‖u‖_J = sqrt(u₀² − ‖u₁‖²)`): `s̄ = s/‖s‖_J`, `z̄ = z/‖z‖_J`,
//!   `γ = sqrt((1 + s̄ᵀz̄)/2)`, the scaling point `w̄ = (s̄ + J z̄)/(2γ)` and `η = sqrt(‖s‖_J/‖z‖_J)`;
//!   `W = η [[w̄₀, w̄₁ᵀ], [w̄₁, I + w̄₁w̄₁ᵀ/(1 + w̄₀)]]` (symmetric, `W² = η²(2w̄w̄ᵀ − J)`),
//!   `W^{-1} = J W J / η²`, `H = W²`.
//! * PSD: `s = L_s L_sᵀ`, `z = L_z L_zᵀ`, `L_zᵀ L_s = U Λ Vᵀ` (SVD); `r = L_s V Λ^{-1/2}`,
//!   `r^{-1} = Λ^{-1/2} Uᵀ L_zᵀ`; `W(u) = rᵀ u r`, `W^{-T}(u) = r^{-1} u r^{-T}`, `λ = diag(Λ)`.
//!   Then `H = WᵀW: u ↦ G u G` with `G = r rᵀ` the NT scaling point (`G z G = s`), and
//!   `H^{-1}: u ↦ Q u Q` with `Q = G^{-1} = L_z U Λ^{-1} Uᵀ L_zᵀ`.
//!
//! The Jordan product is `u ∘ v = u .* v` (orthant), `(uᵀv, u₀v₁ + v₀u₁)` (SOC) and
//! `(uv + vu)/2` (PSD); in the scaled space `λ` is diagonal on PSD blocks, so `λ \ d` is
//! `d_ij · 2/(λ_i + λ_j)`.
//!
//! Storage is allocated once per block ([`Scaling::new`]) and updated in place every iteration.
//! Blocks up to order [`dense::SMALL`] use the hand-written kernels of `dense.rs` (one-sided
//! Jacobi SVD, Jacobi eigenvalues) and never allocate; larger blocks go through faer.

use crate::ConeKind;
use crate::dense::{self, SMALL};
use crate::lanes::Lane;
use faer::linalg::matmul::matmul;
use faer::prelude::*;
use faer::{Accum, Side};

pub(crate) fn mat_ref(v: &[f64], d: usize) -> MatRef<'_, f64> {
    MatRef::from_column_major_slice(v, d, d)
}

pub(crate) fn mat_mut(v: &mut [f64], d: usize) -> MatMut<'_, f64> {
    MatMut::from_column_major_slice_mut(v, d, d)
}

/// `c = a b` (`ta`: use `aᵀ`; `tb`: use `bᵀ`), square `d × d`.
fn mul(a: &[f64], b: &[f64], c: &mut [f64], d: usize, ta: bool, tb: bool) {
    if d <= SMALL {
        match (ta, tb) {
            (false, false) => dense::matmul(a, b, c, d),
            (true, false) => dense::matmul_tn(a, b, c, d),
            (false, true) => dense::matmul_nt(a, b, c, d),
            (true, true) => unreachable!("not needed"),
        }
    } else {
        let (a, b) = (mat_ref(a, d), mat_ref(b, d));
        let a = if ta { a.transpose() } else { a };
        let b = if tb { b.transpose() } else { b };
        matmul(mat_mut(c, d), Accum::Replace, a, b, 1.0, Par::Seq);
    }
}

/// `out = aᵀ u a` (`left_t`) or `out = a u aᵀ`, symmetrised; `tmp` has `d²` entries.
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

pub(crate) fn symmetrise(v: &mut [f64], d: usize) {
    for c in 0..d {
        for r in 0..c {
            let m = 0.5 * (v[r + c * d] + v[c + r * d]);
            v[r + c * d] = m;
            v[c + r * d] = m;
        }
    }
}

/// Smallest eigenvalue of a symmetric matrix (column-major); `scratch` has `d²` entries.
pub(crate) fn min_eig(v: &[f64], d: usize, scratch: &mut [f64]) -> Option<f64> {
    if d == 0 {
        return Some(f64::INFINITY);
    }
    if d <= SMALL {
        scratch[..d * d].copy_from_slice(&v[..d * d]);
        let e = dense::min_eig_jacobi(&mut scratch[..d * d], d);
        return e.is_finite().then_some(e);
    }
    mat_ref(v, d)
        .self_adjoint_eigenvalues(Side::Lower)
        .ok()
        .map(|e| e[0])
}

/// A block whose `s` or `z` is not in the interior (Cholesky or SVD failed).
#[derive(Debug)]
pub(crate) struct NotInterior;

/// The NT scaling of one block, with its storage.
#[derive(Clone, Debug)]
pub(crate) struct Scaling {
    pub kind: ConeKind,
    pub d: usize,
    /// NonNeg: `w = sqrt(s/z)`; SOC: the scaling point `w̄`.
    w: Vec<f64>,
    /// SOC: `η`.
    eta: f64,
    /// `λ` (NonNeg and PSD).
    pub lambda: Vec<f64>,
    /// PSD: `r`, `r^{-1}`, `G = r rᵀ`, `Q = G^{-1}`, column-major `d × d`.
    r: Vec<f64>,
    rinv: Vec<f64>,
    G: Vec<f64>,
    pub Q: Vec<f64>,
    /// PSD scratch: `L_s`, `L_z`, `V`, `U` (`4 d²`).
    work: Vec<f64>,
}

impl Scaling {
    /// Storage for a block, initialised to `W = I` (the scaling of the initial point).
    pub fn new(kind: ConeKind, d: usize) -> Scaling {
        let (nw, nm) = match kind {
            ConeKind::Zero => (0, 0),
            ConeKind::NonNeg | ConeKind::Soc => (d, 0),
            ConeKind::Psd => (0, d * d),
        };
        let nl = if kind == ConeKind::Zero { 0 } else { d };
        let mut sc = Scaling {
            kind,
            d,
            w: vec![1.0; nw],
            eta: 1.0,
            lambda: vec![1.0; nl],
            r: vec![0.0; nm],
            rinv: vec![0.0; nm],
            G: vec![0.0; nm],
            Q: vec![0.0; nm],
            work: vec![0.0; 4 * nm],
        };
        sc.set_identity();
        sc
    }

    /// `W = I`.
    pub fn set_identity(&mut self) {
        self.w.fill(1.0);
        self.lambda.fill(1.0);
        self.eta = 1.0;
        if self.kind == ConeKind::Soc {
            // w̄ = e = (1, 0), λ = e
            self.w.fill(0.0);
            self.lambda.fill(0.0);
            if self.d > 0 {
                self.w[0] = 1.0;
                self.lambda[0] = 1.0;
            }
        }
        let d = self.d;
        for m in [&mut self.r, &mut self.rinv, &mut self.G, &mut self.Q] {
            m.fill(0.0);
            if self.kind == ConeKind::Psd {
                for i in 0..d {
                    m[i + i * d] = 1.0;
                }
            }
        }
    }

    /// NonNeg: `w[i]² = s_i/z_i`.
    pub fn w2(&self, i: usize) -> f64 {
        self.w[i] * self.w[i]
    }

    /// Recomputes the scaling at `(s, z)`.
    pub fn update(&mut self, s: &[f64], z: &[f64]) -> Result<(), NotInterior> {
        match self.kind {
            ConeKind::Zero => Ok(()),
            ConeKind::NonNeg => {
                let d = self.d;
                nonneg_scaling(&s[..d], &z[..d], &mut self.w, &mut self.lambda)
            }
            ConeKind::Soc => self.update_soc(s, z),
            ConeKind::Psd if self.d <= SMALL => self.update_psd_small(s, z),
            ConeKind::Psd => self.update_psd_faer(s, z),
        }
    }

    fn update_soc(&mut self, s: &[f64], z: &[f64]) -> Result<(), NotInterior> {
        self.eta = soc_scaling(&s[..self.d], &z[..self.d], &mut self.w, &mut self.lambda)?;
        Ok(())
    }

    fn soc_w(&self, u: &[f64], out: &mut [f64], inverse: bool) {
        soc_w(&self.w, self.eta, u, out, inverse);
    }

    fn soc_w2(&self, u: &[f64], out: &mut [f64], tmp: &mut [f64], inverse: bool) {
        soc_w2(&self.w, self.eta, u, out, tmp, inverse);
    }

    fn update_psd_small(&mut self, s: &[f64], z: &[f64]) -> Result<(), NotInterior> {
        let d = self.d;
        let n2 = d * d;
        let (Ls, rest) = self.work.split_at_mut(n2);
        let (Lz, rest) = rest.split_at_mut(n2);
        let (V, U) = rest.split_at_mut(n2);
        Ls.copy_from_slice(&s[..n2]);
        Lz.copy_from_slice(&z[..n2]);
        if !dense::cholesky(Ls, d) || !dense::cholesky(Lz, d) {
            return Err(NotInterior);
        }
        // U ← L_zᵀ L_s, then its SVD in place.
        dense::matmul_tn(Lz, Ls, U, d);
        if !dense::svd_jacobi(U, V, &mut self.lambda, d) {
            return Err(NotInterior);
        }
        self.finish_psd()
    }

    fn update_psd_faer(&mut self, s: &[f64], z: &[f64]) -> Result<(), NotInterior> {
        let d = self.d;
        let n2 = d * d;
        let Ls = mat_ref(s, d).llt(Side::Lower).map_err(|_| NotInterior)?;
        let Lz = mat_ref(z, d).llt(Side::Lower).map_err(|_| NotInterior)?;
        let (Ls, Lz) = (Ls.L(), Lz.L());
        let prod = Lz.transpose() * Ls;
        let svd = prod.thin_svd().map_err(|_| NotInterior)?;
        for i in 0..d {
            self.lambda[i] = svd.S()[i];
        }
        let (wLs, rest) = self.work.split_at_mut(n2);
        let (wLz, rest) = rest.split_at_mut(n2);
        let (wV, wU) = rest.split_at_mut(n2);
        for c in 0..d {
            for r in 0..d {
                wLs[r + c * d] = Ls[(r, c)];
                wLz[r + c * d] = Lz[(r, c)];
                wV[r + c * d] = svd.V()[(r, c)];
                wU[r + c * d] = svd.U()[(r, c)];
            }
        }
        self.finish_psd()
    }

    /// From `L_s, L_z, V, U, λ` in `work`: `r`, `r^{-1}`, `G`, `Q`.
    fn finish_psd(&mut self) -> Result<(), NotInterior> {
        let d = self.d;
        let n2 = d * d;
        let (Ls, rest) = self.work.split_at_mut(n2);
        let (Lz, rest) = rest.split_at_mut(n2);
        let (V, U) = rest.split_at_mut(n2);
        if self.lambda.iter().any(|&l| !l.is_finite() || l <= 0.0) {
            return Err(NotInterior);
        }
        // r = L_s V Λ^{-1/2}
        mul(Ls, V, &mut self.r, d, false, false);
        for j in 0..d {
            let f = 1.0 / self.lambda[j].sqrt();
            for i in 0..d {
                self.r[i + j * d] *= f;
            }
        }
        // r^{-1} = Λ^{-1/2} Uᵀ L_zᵀ  (stored via its transpose L_z U Λ^{-1/2})
        mul(Lz, U, V, d, false, false); // V ← L_z U (V is no longer needed)
        for j in 0..d {
            let f = 1.0 / self.lambda[j].sqrt();
            for i in 0..d {
                V[i + j * d] *= f;
            }
        }
        for j in 0..d {
            for i in 0..d {
                self.rinv[i + j * d] = V[j + i * d];
            }
        }
        // G = r rᵀ, Q = r^{-T} r^{-1} = V Vᵀ
        mul(&self.r, &self.r, &mut self.G, d, false, true);
        mul(V, V, &mut self.Q, d, false, true);
        symmetrise(&mut self.G, d);
        symmetrise(&mut self.Q, d);
        Ok(())
    }

    /// `out = W u`.
    pub fn w(&self, u: &[f64], out: &mut [f64], tmp: &mut [f64]) {
        match self.kind {
            ConeKind::Zero => out.fill(0.0),
            ConeKind::NonNeg => {
                for i in 0..self.d {
                    out[i] = u[i] * self.w[i];
                }
            }
            ConeKind::Soc => self.soc_w(u, out, false),
            ConeKind::Psd => congruence(&self.r, u, out, tmp, self.d, true),
        }
    }

    /// `out = W^{-T} u`.
    pub fn w_inv_t(&self, u: &[f64], out: &mut [f64], tmp: &mut [f64]) {
        match self.kind {
            ConeKind::Zero => out.fill(0.0),
            ConeKind::NonNeg => {
                for i in 0..self.d {
                    out[i] = u[i] / self.w[i];
                }
            }
            ConeKind::Soc => self.soc_w(u, out, true),
            ConeKind::Psd => congruence(&self.rinv, u, out, tmp, self.d, false),
        }
    }

    /// `out = Wᵀ u` (`W` is symmetric on the orthant and the SOC; `Wᵀ(u) = r u rᵀ` on PSD).
    pub fn w_t(&self, u: &[f64], out: &mut [f64], tmp: &mut [f64]) {
        match self.kind {
            ConeKind::Psd => congruence(&self.r, u, out, tmp, self.d, false),
            _ => self.w(u, out, tmp),
        }
    }

    /// `out = H u = WᵀW u`.
    pub fn h(&self, u: &[f64], out: &mut [f64], tmp: &mut [f64]) {
        match self.kind {
            ConeKind::Zero => out.fill(0.0),
            ConeKind::NonNeg => {
                for i in 0..self.d {
                    out[i] = u[i] * self.w[i] * self.w[i];
                }
            }
            ConeKind::Soc => self.soc_w2(u, out, tmp, false),
            ConeKind::Psd => congruence(&self.G, u, out, tmp, self.d, false),
        }
    }

    /// `out = H^{-1} u`.
    pub fn h_inv(&self, u: &[f64], out: &mut [f64], tmp: &mut [f64]) {
        match self.kind {
            ConeKind::Zero => out.fill(0.0),
            ConeKind::NonNeg => {
                for i in 0..self.d {
                    out[i] = u[i] / (self.w[i] * self.w[i]);
                }
            }
            ConeKind::Soc => self.soc_w2(u, out, tmp, true),
            ConeKind::Psd => congruence(&self.Q, u, out, tmp, self.d, false),
        }
    }

    /// `out = λ \ u` (inverse Jordan product with λ).
    pub fn lambda_div(&self, u: &[f64], out: &mut [f64]) {
        let (d, lambda) = (self.d, &self.lambda);
        match self.kind {
            ConeKind::Zero => out.fill(0.0),
            ConeKind::NonNeg => {
                for i in 0..d {
                    out[i] = u[i] / lambda[i];
                }
            }
            ConeKind::Soc => soc_lambda_div(&lambda[..d], u, out),
            ConeKind::Psd => {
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
        let (d, lambda) = (self.d, &self.lambda);
        match self.kind {
            ConeKind::Zero => out.fill(0.0),
            ConeKind::NonNeg => {
                for i in 0..d {
                    out[i] = lambda[i] * lambda[i];
                }
            }
            ConeKind::Soc => soc_lambda_sq(&lambda[..d], out),
            ConeKind::Psd => {
                out.fill(0.0);
                for i in 0..d {
                    out[i + i * d] = lambda[i] * lambda[i];
                }
            }
        }
    }

    /// Largest `α` with `λ + α Δ ⪰ 0` for a scaled direction `Δ` (∞ if none binds);
    /// `tmp` has `d²` entries.
    pub fn max_step(&self, delta: &[f64], tmp: &mut [f64]) -> f64 {
        let (d, lambda) = (self.d, &self.lambda);
        match self.kind {
            ConeKind::Zero => f64::INFINITY,
            ConeKind::NonNeg => {
                let mut a = f64::INFINITY;
                for i in 0..d {
                    if delta[i] < 0.0 {
                        a = a.min(-lambda[i] / delta[i]);
                    }
                }
                a
            }
            ConeKind::Soc => soc_max_step(lambda, &delta[..d]),
            ConeKind::Psd => {
                let t = &mut tmp[..d * d];
                for c in 0..d {
                    for r in 0..d {
                        t[r + c * d] = delta[r + c * d] / (lambda[r] * lambda[c]).sqrt();
                    }
                }
                symmetrise(t, d);
                let e = if d <= SMALL {
                    let e = dense::min_eig_jacobi(t, d);
                    e.is_finite().then_some(e)
                } else {
                    mat_ref(t, d)
                        .self_adjoint_eigenvalues(Side::Lower)
                        .ok()
                        .map(|e| e[0])
                };
                match e {
                    Some(e) if e < 0.0 => -1.0 / e,
                    Some(_) => f64::INFINITY,
                    None => 0.0,
                }
            }
        }
    }
}

/// `out = u ∘ v` for one block; `tmp` has `d²` entries.
pub(crate) fn jordan(
    kind: ConeKind,
    d: usize,
    u: &[f64],
    v: &[f64],
    out: &mut [f64],
    tmp: &mut [f64],
) {
    match kind {
        ConeKind::Zero => out.fill(0.0),
        ConeKind::NonNeg => {
            for i in 0..d {
                out[i] = u[i] * v[i];
            }
        }
        ConeKind::Soc => {
            out[0] = (0..d).map(|i| u[i] * v[i]).sum();
            for i in 1..d {
                out[i] = u[0] * v[i] + v[0] * u[i];
            }
        }
        ConeKind::Psd => {
            mul(u, v, out, d, false, false);
            mul(v, u, tmp, d, false, false);
            for k in 0..d * d {
                out[k] = 0.5 * (out[k] + tmp[k]);
            }
        }
    }
}

/// The orthant's NT scaling at `(s, z)`: `w = sqrt(s ./ z)`, `λ = sqrt(s .* z)` (both
/// written for every entry of `s`); not interior unless every `s_i`, `z_i` is finite and > 0.
pub(crate) fn nonneg_scaling(
    s: &[f64],
    z: &[f64],
    w: &mut [f64],
    lambda: &mut [f64],
) -> Result<(), NotInterior> {
    // One pass without an early exit, which the compiler vectorises; on failure `w` and
    // `λ` hold whatever the pass left (the caller gives up on the point).
    let mut interior = true;
    let rows = s.iter().zip(z).zip(w.iter_mut().zip(lambda.iter_mut()));
    for ((&si, &zi), (w, l)) in rows {
        interior &= si.is_finite() & zi.is_finite() & (si > 0.0) & (zi > 0.0);
        *w = (si / zi).sqrt();
        *l = (si * zi).sqrt();
    }
    if interior { Ok(()) } else { Err(NotInterior) }
}

/// The scaled directions `W⁻ᵀΔs = Δs ./ w`, `WΔz = Δz .* w` of orthant rows (into `s_t`,
/// `z_t`) and their largest step `min(−λ_i / (·)_i)` over the negative entries (∞ if none).
#[inline]
pub(crate) fn nonneg_step(
    (w, lambda): (&[f64], &[f64]),
    (ds, dz): (&[f64], &[f64]),
    s_t: &mut [f64],
    z_t: &mut [f64],
) -> f64 {
    let mut a = f64::INFINITY;
    for i in 0..w.len() {
        s_t[i] = ds[i] / w[i];
        z_t[i] = dz[i] * w[i];
        if s_t[i] < 0.0 {
            a = a.min(-lambda[i] / s_t[i]);
        }
        if z_t[i] < 0.0 {
            a = a.min(-lambda[i] / z_t[i]);
        }
    }
    a
}

/// The NT scaling of one SOC block at `(s, z)` (CVXOPT's): the scaling point `w̄` into `w`,
/// `λ = W z` into `lambda`; returns `η`. Not interior unless both are strictly inside.
#[inline]
pub(crate) fn soc_scaling(
    s: &[f64],
    z: &[f64],
    w: &mut [f64],
    lambda: &mut [f64],
) -> Result<f64, NotInterior> {
    if let (3, Ok(s), Ok(z)) = (s.len(), s.try_into(), z.try_into()) {
        let (w, l): (&mut [f64; 3], &mut [f64; 3]) = (
            (&mut w[..3]).try_into().expect("order 3"),
            (&mut lambda[..3]).try_into().expect("order 3"),
        );
        return soc_scaling_lanes::<f64, 3>(s, z, w, l).ok_or(NotInterior);
    }
    let d = s.len();
    let (ns, nz) = (soc_jnorm(s), soc_jnorm(z));
    if !(ns > 0.0 && nz > 0.0 && s[0] > 0.0 && z[0] > 0.0) {
        return Err(NotInterior);
    }
    let dot_sz: f64 = (0..d).map(|i| s[i] * z[i]).sum::<f64>() / (ns * nz);
    let gamma = ((1.0 + dot_sz) / 2.0).sqrt();
    w[0] = (s[0] / ns + z[0] / nz) / (2.0 * gamma);
    for i in 1..d {
        w[i] = (s[i] / ns - z[i] / nz) / (2.0 * gamma);
    }
    let eta = (ns / nz).sqrt();
    if !(eta.is_finite() && w[..d].iter().all(|v| v.is_finite())) {
        return Err(NotInterior);
    }
    soc_w(&w[..d], eta, z, lambda, false);
    Ok(eta)
}

/// [`soc_scaling`] of order `D` in [`Lane`]s: the same operations per block (its
/// `soc_jnorm`s, sums and tests), `None` unless every lane is interior.
#[inline(always)]
pub(crate) fn soc_scaling_lanes<L: Lane, const D: usize>(
    s: &[L; D],
    z: &[L; D],
    w: &mut [L; D],
    lambda: &mut [L; D],
) -> Option<L> {
    let (ns, nz) = (soc_jnorm_lanes(s), soc_jnorm_lanes(z));
    if !(L::all_positive(ns)
        && L::all_positive(nz)
        && L::all_positive(s[0])
        && L::all_positive(z[0]))
    {
        return None;
    }
    let dot_sz = (1..D).fold(s[0] * z[0], |a, i| a + s[i] * z[i]) / (ns * nz);
    let gamma = L::sqrt((L::splat(1.0) + dot_sz) / L::splat(2.0));
    w[0] = (s[0] / ns + z[0] / nz) / (L::splat(2.0) * gamma);
    for i in 1..D {
        w[i] = (s[i] / ns - z[i] / nz) / (L::splat(2.0) * gamma);
    }
    let eta = L::sqrt(ns / nz);
    if !(L::all_finite(eta) && w.iter().all(|&v| L::all_finite(v))) {
        return None;
    }
    *lambda = soc_w_lanes(w, eta, z, false);
    Some(eta)
}

/// SOC: `out = W u` (`inverse`: `W^{-1} u`), with `W = η (2 w̄ w̄ᵀ − J)` written out:
/// `(W u)₀ = η (w̄₀ u₀ ± w̄₁ᵀu₁)`, `(W u)₁ = η (u₁ + (±u₀ + w̄₁ᵀu₁ / (1 + w̄₀)) w̄₁)`; the
/// order of the block is that of `w`.
#[inline]
pub(crate) fn soc_w(w: &[f64], eta: f64, u: &[f64], out: &mut [f64], inverse: bool) {
    // A grasp contact's cone has order 3 (point contact) or 4 (soft finger): fixed sizes
    // let the compiler unroll the loops and drop the bounds checks.
    match w.len() {
        3 => soc_w_fixed::<3>(w, eta, u, out, inverse),
        4 => soc_w_fixed::<4>(w, eta, u, out, inverse),
        _ => soc_w_any(w, eta, u, out, inverse),
    }
}

/// `W² u` (`inverse`: `W^{-2} u`) as two applications of the factored `W` (an explicit
/// `H` loses the small eigenvalue's direction near the boundary, docs/performance.md),
/// dispatched on the order once; `tmp` has the block's order (used above order 4).
#[inline]
pub(crate) fn soc_w2(
    w: &[f64],
    eta: f64,
    u: &[f64],
    out: &mut [f64],
    tmp: &mut [f64],
    inverse: bool,
) {
    match w.len() {
        3 => {
            let mut t = [0.0; 3];
            soc_w_fixed::<3>(w, eta, u, &mut t, inverse);
            soc_w_fixed::<3>(w, eta, &t, out, inverse);
        }
        4 => {
            let mut t = [0.0; 4];
            soc_w_fixed::<4>(w, eta, u, &mut t, inverse);
            soc_w_fixed::<4>(w, eta, &t, out, inverse);
        }
        _ => {
            soc_w_any(w, eta, u, tmp, inverse);
            soc_w_any(w, eta, tmp, out, inverse);
        }
    }
}

#[inline]
fn soc_w_fixed<const D: usize>(w: &[f64], eta: f64, u: &[f64], out: &mut [f64], inverse: bool) {
    let (w, u): ([f64; D], [f64; D]) = (Lane::load(w, 0, D), Lane::load(u, 0, D));
    Lane::store(&soc_w_lanes(&w, eta, &u, inverse), out, 0, D);
}

/// `W u` (`inverse`: `W^{-1} u`) on an SOC block of order `D` with scaling point `w̄` and
/// `η`, in [`Lane`]s: one contact or two side by side, the same bits per contact.
#[inline(always)]
pub(crate) fn soc_w_lanes<L: Lane, const D: usize>(
    w: &[L; D],
    eta: L,
    u: &[L; D],
    inverse: bool,
) -> [L; D] {
    let mut w1u1 = L::splat(0.0);
    for i in 1..D {
        w1u1 = w1u1 + w[i] * u[i];
    }
    let (sign, f) = if inverse {
        (L::splat(-1.0), L::splat(1.0) / eta)
    } else {
        (L::splat(1.0), eta)
    };
    let mut out = [L::splat(0.0); D];
    out[0] = f * (w[0] * u[0] + sign * w1u1);
    let c = sign * u[0] + w1u1 / (L::splat(1.0) + w[0]);
    for i in 1..D {
        out[i] = f * (u[i] + c * w[i]);
    }
    out
}

/// `W² u` (`inverse`: `W^{-2} u`) in [`Lane`]s, as [`soc_w2`] applies it: `W` twice.
#[inline(always)]
pub(crate) fn soc_w2_lanes<L: Lane, const D: usize>(
    w: &[L; D],
    eta: L,
    u: &[L; D],
    inverse: bool,
) -> [L; D] {
    let t = soc_w_lanes(w, eta, u, inverse);
    soc_w_lanes(w, eta, &t, inverse)
}

fn soc_w_any(w: &[f64], eta: f64, u: &[f64], out: &mut [f64], inverse: bool) {
    let d = w.len();
    let (w0, w1) = (w[0], &w[1..d]);
    let (u0, u1) = (u[0], &u[1..d]);
    let (o0, o1) = out[..d].split_at_mut(1);
    let w1u1: f64 = w1.iter().zip(u1).map(|(a, b)| a * b).sum();
    let (sign, f) = if inverse {
        (-1.0, 1.0 / eta)
    } else {
        (1.0, eta)
    };
    o0[0] = f * (w0 * u0 + sign * w1u1);
    let c = sign * u0 + w1u1 / (1.0 + w0);
    for ((o, &ui), &wi) in o1.iter_mut().zip(u1).zip(w1) {
        *o = f * (ui + c * wi);
    }
}

/// SOC: `out = λ \ u` (inverse Jordan product with `λ`, of the order of `lambda`).
#[inline]
pub(crate) fn soc_lambda_div(lambda: &[f64], u: &[f64], out: &mut [f64]) {
    let d = lambda.len();
    let l1u1: f64 = (1..d).map(|i| lambda[i] * u[i]).sum();
    let det = soc_jnorm(lambda).powi(2);
    let x0 = (lambda[0] * u[0] - l1u1) / det;
    out[0] = x0;
    for i in 1..d {
        out[i] = (u[i] - x0 * lambda[i]) / lambda[0];
    }
}

/// [`soc_jnorm`] of order `D` in [`Lane`]s (the sum from its first term: `.sum()`'s
/// `−0 + t` is `t`).
#[inline(always)]
pub(crate) fn soc_jnorm_lanes<L: Lane, const D: usize>(u: &[L; D]) -> L {
    let n1 = L::sqrt((2..D).fold(u[1] * u[1], |a, i| a + u[i] * u[i]));
    L::sqrt_positive((u[0] - n1) * (u[0] + n1))
}

/// [`soc_lambda_div`] of order `D` in [`Lane`]s.
#[inline(always)]
pub(crate) fn soc_lambda_div_lanes<L: Lane, const D: usize>(lambda: &[L; D], u: &[L; D]) -> [L; D] {
    let l1u1 = (2..D).fold(lambda[1] * u[1], |a, i| a + lambda[i] * u[i]);
    let jn = soc_jnorm_lanes(lambda);
    let x0 = (lambda[0] * u[0] - l1u1) / (jn * jn);
    let mut out = [x0; D];
    for i in 1..D {
        out[i] = (u[i] - x0 * lambda[i]) / lambda[0];
    }
    out
}

/// SOC: `out = λ ∘ λ`.
#[inline]
pub(crate) fn soc_lambda_sq(lambda: &[f64], out: &mut [f64]) {
    let d = lambda.len();
    out[0] = lambda.iter().map(|l| l * l).sum();
    for i in 1..d {
        out[i] = 2.0 * lambda[0] * lambda[i];
    }
}

/// `‖u‖_J = sqrt(u₀² − ‖u₁‖²)` (0 when `u` is outside the cone), computed as
/// `sqrt((u₀ − ‖u₁‖)(u₀ + ‖u₁‖))` for accuracy near the boundary.
#[inline]
pub(crate) fn soc_jnorm(u: &[f64]) -> f64 {
    let n1 = u[1..].iter().map(|v| v * v).sum::<f64>().sqrt();
    let p = (u[0] - n1) * (u[0] + n1);
    if p > 0.0 { p.sqrt() } else { 0.0 }
}

/// The smallest "eigenvalue" `u₀ − ‖u₁‖` of an SOC element.
pub(crate) fn soc_min(u: &[f64]) -> f64 {
    u[0] - u[1..].iter().map(|v| v * v).sum::<f64>().sqrt()
}

/// Largest `α` with `x + α y ∈ SOC` for `x` in the interior: the smallest positive root of
/// `‖x + αy‖_J² = a α² + b α + c` (`a = ‖y‖_J²`, `b = 2 xᵀJy`, `c = ‖x‖_J²`), if the first
/// component stays positive.
#[inline(always)]
pub(crate) fn soc_max_step(x: &[f64], y: &[f64]) -> f64 {
    let d = x.len();
    let a = y[0] * y[0] - (1..d).map(|i| y[i] * y[i]).sum::<f64>();
    let b = 2.0 * (x[0] * y[0] - (1..d).map(|i| x[i] * y[i]).sum::<f64>());
    let c = soc_jnorm(x).powi(2);
    // the first component: x0 + α y0 >= 0
    let lin = if y[0] < 0.0 {
        -x[0] / y[0]
    } else {
        f64::INFINITY
    };
    let disc = b * b - 4.0 * a * c;
    let quad = if c <= 0.0 {
        0.0
    } else if a.abs() <= 1e-300 {
        if b < 0.0 { -c / b } else { f64::INFINITY }
    } else if disc < 0.0 {
        f64::INFINITY
    } else {
        let t = -(b + b.signum() * disc.sqrt()) / 2.0;
        let (r1, r2) = (t / a, if t != 0.0 { c / t } else { f64::INFINITY });
        [r1, r2]
            .into_iter()
            .filter(|r| *r > 0.0)
            .fold(f64::INFINITY, f64::min)
    };
    quad.min(lin)
}

/// [`soc_max_step`] of order `D` in [`Lane`]s, without branches: every case's value is
/// computed in every lane and the case of each lane selected, in the priority of
/// `soc_max_step`'s `if` chain, so that each lane gets the scalar function's bits (compared
/// by the uniform-path unit test of `grouped.rs`).
#[inline(always)]
pub(crate) fn soc_max_step_lanes<L: Lane, const D: usize>(x: &[L; D], y: &[L; D]) -> L {
    let (zero, two, inf) = (L::splat(0.0), L::splat(2.0), L::splat(f64::INFINITY));
    // the sums from their first terms: `.sum()`'s −0 + t is t
    let a = y[0] * y[0] - (2..D).fold(y[1] * y[1], |s, i| s + y[i] * y[i]);
    let b = two * (x[0] * y[0] - (2..D).fold(x[1] * y[1], |s, i| s + x[i] * y[i]));
    let jn = soc_jnorm_lanes(x);
    let c = jn * jn;
    let lin = L::sel_lt(y[0], zero, L::neg(x[0]) / y[0], inf);
    let disc = b * b - L::splat(4.0) * a * c;
    // the last case: the positive roots of a α² + b α + c
    let t = L::neg(b + L::signum(b) * L::sqrt(disc)) / two;
    let (r1, r2) = (t / a, L::where_nonzero(t, c / t, inf));
    let roots = L::min(L::sel_gt(r1, zero, r1, inf), L::sel_gt(r2, zero, r2, inf));
    let quad = L::sel_lt(disc, zero, inf, roots);
    let flat = L::sel_lt(b, zero, L::neg(c) / b, inf);
    let quad = L::sel_le(L::abs(a), L::splat(1e-300), flat, quad);
    let quad = L::sel_le(c, zero, zero, quad);
    L::min(quad, lin)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The branch-free lanes of `soc_max_step_lanes` give `soc_max_step`'s bits in every case
    /// of its `if` chain: `x` on the boundary (`c = 0`), a direction along the boundary
    /// (`a = 0` or `0 < a ≤ 1e-300`, with `b` of either sign), no crossing (`disc < 0`), two roots of either
    /// sign, `y₀` of either sign, zeros of either sign and NaN; two cases side by side in
    /// each `F2`, every pair in both orders.
    #[test]
    fn lane_soc_step_is_the_scalar_step() {
        use crate::lanes::F2;
        let mut seed = 5u64;
        let mut r = move || crate::data::test_random(&mut seed);
        let mut cases: Vec<([f64; 3], [f64; 3])> = vec![
            ([1.0, 0.6, 0.8], [-1.0, 0.3, 0.1]),  // x on the boundary: c = 0
            ([2.0, 0.5, 0.1], [1.0, 1.0, 0.0]),   // a = 0, b > 0
            ([2.0, 0.5, 0.1], [-1.0, 1.0, 0.0]),  // a = 0, b < 0
            ([2.0, 0.5, 0.1], [0.0, 0.0, 0.0]),   // y = 0
            ([2.0, 0.5, 0.1], [-0.0, 0.0, -0.0]), // signed zeros
            ([2.0, 0.1, 0.1], [1.0, 0.1, -0.2]),  // into the cone: no positive root
            ([2.0, 0.1, 0.1], [0.1, 3.0, 0.0]),   // out through the side
            ([1.0, 0.0, 0.0], [-3.0, 0.0, 0.0]),  // through the apex
            ([2.0, 0.5, 0.1], [-1.0000001e-155, 1e-155, 0.0]), // 0 < a ≤ 1e-300, b < 0
            ([2.0, -0.5, 0.1], [1.0000001e-155, 1e-155, 0.0]), // 0 < a ≤ 1e-300, b > 0
            ([2.0, 0.5, 0.1], [f64::NAN, 1.0, 0.0]),
            ([2.0, 0.5, 0.1], [1.0, f64::NAN, 0.0]),
        ];
        for k in 0..60 {
            let x1 = [r(), r()];
            let x0 = (x1[0] * x1[0] + x1[1] * x1[1]).sqrt() + 0.01 + r().abs();
            let scale = 10f64.powi(k % 9 - 4);
            let mut y = [r() * scale, r() * scale, r() * scale];
            if k % 7 == 3 {
                y[0] = y[1].hypot(y[2]); // along the boundary's direction: a = 0
            }
            if k % 11 == 5 {
                y[0] = -y[1].hypot(y[2]);
            }
            cases.push(([x0, x1[0], x1[1]], y));
        }
        for (xa, ya) in &cases {
            for (xb, yb) in &cases {
                let x: [F2; 3] = std::array::from_fn(|i| F2::new(xa[i], xb[i]));
                let y: [F2; 3] = std::array::from_fn(|i| F2::new(ya[i], yb[i]));
                let got = soc_max_step_lanes(&x, &y).lanes();
                let want = [soc_max_step(xa, ya), soc_max_step(xb, yb)];
                assert_eq!(
                    got.map(f64::to_bits),
                    want.map(f64::to_bits),
                    "{xa:?} {ya:?} / {xb:?} {yb:?}"
                );
                let one = soc_max_step_lanes::<f64, 3>(xa, ya);
                assert_eq!(one.to_bits(), want[0].to_bits(), "{xa:?} {ya:?}");
            }
        }
    }

    #[test]
    fn soc_scaling_identities() {
        let s = [3.0, 1.0, -0.5, 0.7];
        let z = [2.0, -0.3, 0.9, 0.2];
        let mut sc = Scaling::new(ConeKind::Soc, 4);
        sc.update(&s, &z).unwrap();
        let (mut a, mut b, mut t) = ([0.0; 4], [0.0; 4], [0.0; 16]);
        sc.w(&z, &mut a, &mut t);
        sc.w_inv_t(&s, &mut b, &mut t);
        for i in 0..4 {
            assert!((a[i] - b[i]).abs() < 1e-12, "W z = W^-T s: {a:?} {b:?}");
            assert!((a[i] - sc.lambda[i]).abs() < 1e-12);
        }
        // H z = s
        sc.h(&z, &mut a, &mut t);
        for i in 0..4 {
            assert!((a[i] - s[i]).abs() < 1e-12, "H z = s: {a:?}");
        }
        // λ \ (λ ∘ u) = u
        let u = [0.3, -1.0, 2.0, 0.5];
        let mut lu = [0.0; 4];
        jordan(ConeKind::Soc, 4, &sc.lambda.clone(), &u, &mut lu, &mut t);
        sc.lambda_div(&lu, &mut a);
        for i in 0..4 {
            assert!((a[i] - u[i]).abs() < 1e-12, "{a:?}");
        }
        // max step: x + α y on the boundary
        let y = [-1.0, 0.5, 0.2, -0.1];
        let alpha = soc_max_step(&s, &y);
        let p: Vec<f64> = (0..4).map(|i| s[i] + alpha * y[i]).collect();
        assert!(soc_min(&p).abs() < 1e-12, "{alpha} {p:?}");
    }
}
