//! What one iteration of the path-following loop needs from the cones and the Newton system
//! (docs/ipm.md §4, "Kernels"), behind one interface so that the loop in `solver.rs` is
//! written once:
//!
//! * [`General`]: block by block over the flat layout of [`Data`], an NT [`Scaling`] per
//!   block and the reduced KKT system of [`Kkt`] (dense or separable). Every problem.
//! * [`crate::lp::DenseLp`]: small, dense, pure-inequality LPs (the thesis' reduced grasp
//!   LP, 20 × 6) with every operation a flat loop over one `A` and no per-block dispatch.
//!   Same arithmetic in the same order as [`General`], so the same iterates to the last bit.
//! * [`crate::grouped::Grouped`]: equality rows plus one orthant or SOC block per run of
//!   variables (the full-space grasp problem: one friction cone per contact), the separable
//!   system with dense per-contact blocks and flat scalings. The same system as [`General`]'s
//!   separable method, equal to rounding.

use crate::cones::{Scaling, jordan, min_eig};
use crate::data::{Data, norm_inf};
use crate::kkt::Kkt;
use crate::settings::Settings;
use crate::{ConeKind, NewtonSystem};

/// The cone- and KKT-specific operations of an iteration. Vectors in the `s`/`z` space are
/// flat (`len` entries, blocks one after another).
pub(crate) trait Kernel {
    /// Number of variables `n`.
    fn n(&self) -> usize;
    /// Length of the flat `s`/`z` space.
    fn len(&self) -> usize;
    /// Barrier degree ν.
    fn degree(&self) -> usize;
    /// Number of equality rows.
    fn m_eq(&self) -> usize;
    /// `q` and `b`.
    fn q(&self) -> &[f64];
    fn b(&self) -> &[f64];
    /// The Newton system this kernel solves (for `Info` and the verbose header).
    fn method(&self) -> NewtonSystem;
    /// `out = A x`.
    fn a_mul(&self, x: &[f64], out: &mut [f64]);
    /// `out = Aᵀ z`.
    fn at_mul(&self, z: &[f64], out: &mut [f64]);
    /// Sets the entries of equality (Zero) rows to 0.
    fn clear_eq(&self, v: &mut [f64]);
    /// Adds `t e` to every cone block of `v` (`e` = ones / identity).
    fn add_identity(&self, v: &mut [f64], t: f64);
    /// Smallest eigenvalue of `v` over the cone blocks (∞ when there are none).
    fn min_eig(&mut self, v: &[f64]) -> f64;
    /// Scalings `W = I` (the initial point's systems).
    fn set_identity(&mut self);
    /// NT scalings at `(s, z)`; false if the point is not interior.
    fn update(&mut self, s: &[f64], z: &[f64]) -> bool;
    /// Assembles and factors the reduced KKT system at the current scalings; returns the
    /// number of pivots the factorisation had to regularise.
    fn factor(&mut self) -> usize;
    /// Whether [`Kernel::solve`] refines against the full system.
    fn set_refine(&mut self, on: bool);
    /// Solves `[0 Aᵀ; A −H][Δx; Δz] = [r_x; r_z]`.
    fn solve(&mut self, rx: &[f64], rz: &[f64], dx: &mut [f64], dz: &mut [f64]);
    /// `A Δx` of the last [`Kernel::solve`].
    fn a_dx(&self) -> &[f64];
    /// `out = λ ∘ λ`.
    fn lambda_sq(&self, out: &mut [f64]);
    /// `out = Wᵀ(λ \ d_s)`.
    fn w_t_lambda_div(&mut self, ds: &[f64], out: &mut [f64]);
    /// Scaled directions `s_t = W^{-T}Δs`, `z_t = WΔz` and the largest step keeping
    /// `λ + α s_t` and `λ + α z_t` in the cone.
    fn scaled_max_step(&mut self, ds: &[f64], dz: &[f64], s_t: &mut [f64], z_t: &mut [f64]) -> f64;
    /// `acc += u ∘ v` (Jordan product per block).
    fn jordan_add(&mut self, u: &[f64], v: &[f64], acc: &mut [f64]);
    /// `v` cut into its blocks ([`split_into`]).
    fn split(&self, v: Vec<f64>) -> Vec<Vec<f64>>;

    /// Pushes `v` into the interior of `K` the way CVXOPT does: if it is not clearly inside,
    /// add `(1 + t) e` with `t = −λ_min`.
    fn shift_into_cone(&mut self, v: &mut [f64]) {
        if let Some(t) = into_cone_shift(self.min_eig(v), norm_inf(v)) {
            self.add_identity(v, t);
        }
    }

    /// Moves a warm start's `s` or `z` into the interior: `+ ω e` with `ω` a small fraction
    /// of its size, or more if it is outside.
    fn recentre_warm(&mut self, v: &mut [f64]) {
        if let Some(t) = warm_shift(self.min_eig(v), norm_inf(v)) {
            self.add_identity(v, t);
        }
    }
}

/// The multiple of `e` that [`Kernel::shift_into_cone`] adds to a `v` with smallest
/// eigenvalue `min_eig` and `‖v‖∞ = norm`: `1 − λ_min` unless `v` is clearly inside.
pub(crate) fn into_cone_shift(min_eig: f64, norm: f64) -> Option<f64> {
    let t = -min_eig;
    (t.is_finite() && t >= -1e-8 * norm.max(1.0)).then_some(1.0 + t)
}

/// The multiple of `e` that [`Kernel::recentre_warm`] adds: `ω = 10⁻² sqrt(1 + ‖v‖∞)`, plus
/// `−λ_min` if `v` is outside.
pub(crate) fn warm_shift(min_eig: f64, norm: f64) -> Option<f64> {
    let omega = 1e-2 * (1.0 + norm).sqrt();
    let t = -min_eig;
    t.is_finite().then_some(omega + t.max(0.0))
}

/// The block-by-block kernel of every problem.
pub(crate) struct General<'a> {
    data: &'a Data,
    scal: Vec<Scaling>,
    kkt: Kkt,
    /// `d × d` scratch of the largest non-Zero block, and a second flat vector.
    blk: Vec<f64>,
    tmp: Vec<f64>,
}

impl<'a> General<'a> {
    pub fn new(data: &'a Data, st: &Settings) -> Self {
        let maxd = data
            .blocks
            .iter()
            .filter(|b| b.kind != ConeKind::Zero)
            .map(|b| b.dim)
            .max()
            .unwrap_or(0);
        General {
            data,
            scal: data
                .blocks
                .iter()
                .map(|b| Scaling::new(b.kind, b.dim))
                .collect(),
            kkt: Kkt::new(data, st.kkt, st.static_reg, st.refine_steps),
            blk: vec![0.0; maxd * maxd],
            tmp: vec![0.0; data.len],
        }
    }

    fn kinds(&self) -> impl Iterator<Item = (ConeKind, usize, std::ops::Range<usize>)> + 'a {
        self.data
            .blocks
            .iter()
            .map(|b| (b.kind, b.dim, b.off..b.off + b.len()))
    }
}

impl Kernel for General<'_> {
    fn n(&self) -> usize {
        self.data.n
    }
    fn len(&self) -> usize {
        self.data.len
    }
    fn degree(&self) -> usize {
        self.data.degree
    }
    fn m_eq(&self) -> usize {
        self.data.m_eq
    }
    fn q(&self) -> &[f64] {
        &self.data.q
    }
    fn b(&self) -> &[f64] {
        &self.data.b
    }
    fn method(&self) -> NewtonSystem {
        if self.kkt.is_separable() {
            NewtonSystem::Separable
        } else {
            NewtonSystem::Dense
        }
    }
    fn a_mul(&self, x: &[f64], out: &mut [f64]) {
        self.data.a_mul(x, out);
    }
    fn at_mul(&self, z: &[f64], out: &mut [f64]) {
        self.data.at_mul(z, out);
    }
    fn clear_eq(&self, v: &mut [f64]) {
        for (kind, _, rng) in self.kinds() {
            if kind == ConeKind::Zero {
                v[rng].fill(0.0);
            }
        }
    }
    fn add_identity(&self, v: &mut [f64], t: f64) {
        for (kind, d, rng) in self.kinds() {
            match kind {
                ConeKind::Zero => {}
                ConeKind::NonNeg => v[rng].iter_mut().for_each(|x| *x += t),
                ConeKind::Soc => v[rng.start] += t,
                ConeKind::Psd => {
                    for i in 0..d {
                        v[rng.start + i + i * d] += t;
                    }
                }
            }
        }
    }
    fn min_eig(&mut self, v: &[f64]) -> f64 {
        let mut m = f64::INFINITY;
        for (kind, d, rng) in self.kinds() {
            match kind {
                ConeKind::Zero => {}
                ConeKind::NonNeg => m = v[rng].iter().fold(m, |a, &x| a.min(x)),
                ConeKind::Soc => m = m.min(crate::cones::soc_min(&v[rng])),
                ConeKind::Psd => {
                    m = m.min(min_eig(&v[rng], d, &mut self.blk).unwrap_or(f64::NEG_INFINITY))
                }
            }
        }
        m
    }
    fn set_identity(&mut self) {
        for sc in &mut self.scal {
            sc.set_identity();
        }
    }
    fn update(&mut self, s: &[f64], z: &[f64]) -> bool {
        self.kinds()
            .zip(&mut self.scal)
            .all(|((_, _, rng), sc)| sc.update(&s[rng.clone()], &z[rng]).is_ok())
    }
    fn factor(&mut self) -> usize {
        self.kkt.factor(self.data, &self.scal);
        self.kkt.regularised_pivots
    }
    fn set_refine(&mut self, on: bool) {
        self.kkt.set_refine(on);
    }
    fn solve(&mut self, rx: &[f64], rz: &[f64], dx: &mut [f64], dz: &mut [f64]) {
        self.kkt.solve(self.data, &self.scal, rx, rz, dx, dz);
    }
    fn a_dx(&self) -> &[f64] {
        self.kkt.a_dx()
    }
    fn lambda_sq(&self, out: &mut [f64]) {
        for ((_, _, rng), sc) in self.kinds().zip(&self.scal) {
            sc.lambda_sq(&mut out[rng]);
        }
    }
    fn w_t_lambda_div(&mut self, ds: &[f64], out: &mut [f64]) {
        for ((_, _, rng), sc) in self.kinds().zip(&self.scal) {
            sc.lambda_div(&ds[rng.clone()], &mut self.tmp[rng.clone()]);
            sc.w_t(&self.tmp[rng.clone()], &mut out[rng], &mut self.blk);
        }
    }
    fn scaled_max_step(&mut self, ds: &[f64], dz: &[f64], s_t: &mut [f64], z_t: &mut [f64]) -> f64 {
        let mut a = f64::INFINITY;
        for ((kind, _, rng), sc) in self.kinds().zip(&self.scal) {
            if kind == ConeKind::Zero {
                continue;
            }
            sc.w_inv_t(&ds[rng.clone()], &mut s_t[rng.clone()], &mut self.blk);
            sc.w(&dz[rng.clone()], &mut z_t[rng.clone()], &mut self.blk);
            a = a
                .min(sc.max_step(&s_t[rng.clone()], &mut self.blk))
                .min(sc.max_step(&z_t[rng], &mut self.blk));
        }
        a
    }
    fn jordan_add(&mut self, u: &[f64], v: &[f64], acc: &mut [f64]) {
        for (kind, dim, rng) in self.kinds() {
            let t = &mut self.tmp[rng.clone()];
            jordan(
                kind,
                dim,
                &u[rng.clone()],
                &v[rng.clone()],
                t,
                &mut self.blk,
            );
            for (a, x) in acc[rng].iter_mut().zip(t.iter()) {
                *a += x;
            }
        }
    }
    fn split(&self, v: Vec<f64>) -> Vec<Vec<f64>> {
        split_into(v, self.kinds().map(|(_, _, r)| r))
    }
}

/// `v` cut into `ranges`: `v` itself when the one range is all of it.
pub(crate) fn split_into(
    v: Vec<f64>,
    ranges: impl Iterator<Item = std::ops::Range<usize>>,
) -> Vec<Vec<f64>> {
    let mut ranges = ranges.peekable();
    let first = ranges.next();
    match first {
        Some(r) if ranges.peek().is_none() && r == (0..v.len()) => vec![v],
        _ => first
            .into_iter()
            .chain(ranges)
            .map(|r| v[r].to_vec())
            .collect(),
    }
}
