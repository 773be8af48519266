//! The cones of `s ∈ K = K_1 × … × K_r`, one file each behind one trait (docs/ipm.md §3).
//!
//! Every cone block keeps its Nesterov-Todd scaling `W` at the current `(s, z)`,
//! `W z = W^{-T} s = λ`, and offers what the path-following loop and the Newton system need:
//! the scaled point `λ`, products with `W`, `Wᵀ`, `W^{-T}` and `H = WᵀW`, the Jordan product
//! and its inverse with `λ`, the largest step to the boundary, and its part `A_kᵀ H_k⁻¹ A_k`
//! of the Schur complement. Vectors are the block's slice of the flat `s`/`z` space: `dim`
//! entries for vector cones, the `dim × dim` column-major matrix for PSD blocks.
//!
//! * [`zero::ZeroCone`]: `s = 0` (equality rows); its dual cone is all of `ℝ^d`.
//! * [`nonneg::NonNegCone`]: the orthant, `W = diag(sqrt(s ./ z))`.
//! * [`soc::SocCone`]: the second-order cone, `H = W² = η² (2 w̄ w̄ᵀ − J)`.
//! * [`psd::PsdCone`]: symmetric positive semidefinite matrices, `W(u) = rᵀ u r`.

pub(crate) mod nonneg;
pub(crate) mod psd;
pub(crate) mod soc;
pub(crate) mod zero;

use crate::data::{BlockInfo, Column, Data};
use crate::problem::ConeKind;

/// A view of `A` restricted to one block, for [`Cone::add_schur`]: the block's sparse rows
/// and columns, and `A` as a dense column-major `len × n` matrix with the block's first flat
/// row when the problem's `A` is dense (and dense is asked for).
pub(crate) struct BlockA<'a> {
    pub data: &'a Data,
    pub info: &'a BlockInfo,
    pub dense: Option<(&'a [f64], usize)>,
    pub n: usize,
}

impl<'a> BlockA<'a> {
    /// The block's rows (vector blocks), each as `(var, value)` entries.
    pub fn rows(&self) -> impl Iterator<Item = &'a [(usize, f64)]> {
        self.data.rows(self.info)
    }
    /// The block's columns (SOC and PSD blocks).
    pub fn cols(&self) -> impl ExactSizeIterator<Item = Column<'a>> + Clone {
        self.data.cols(self.info)
    }
}

/// Where [`Cone::add_schur`] adds the entries of `M`, each pair of variables in the lower
/// triangle: the dense saddle matrix (column-major, of the order given), or the structured
/// system's group blocks (`M_vw` at `mg[at[v].0 + at[w].1]`, a group's variables in
/// increasing order). A type rather than a closure: the entries of a grasp's cones are a
/// few instructions each.
pub(crate) enum Schur<'a> {
    Dense(&'a mut [f64], usize),
    Groups(&'a mut [f64], &'a [(usize, usize)]),
}

impl Schur<'_> {
    /// `M_ij += v` (the pair's one entry: `M_ji` is the same).
    #[inline(always)]
    pub fn add(&mut self, i: usize, j: usize, v: f64) {
        let (r, c) = (i.max(j), i.min(j));
        match self {
            Schur::Dense(k, dim) => k[r + c * *dim] += v,
            Schur::Groups(mg, at) => mg[at[r].0 + at[c].1] += v,
        }
    }
}

/// The operations of one cone block at its current NT scaling.
pub(crate) trait Cone {
    /// `W = I`, the scaling of the initial point's systems.
    fn set_identity(&mut self);
    /// The NT scaling at `(s, z)`; false if either is not in the interior.
    fn update(&mut self, s: &[f64], z: &[f64]) -> bool;
    /// `v += t e` (`e` the cone's identity: ones, `(1, 0)`, `I`).
    fn add_e(&self, v: &mut [f64], t: f64);
    /// The smallest eigenvalue of `v` in the cone's Jordan algebra (`∞` for the zero cone;
    /// NaN when it cannot be computed).
    fn min_eig(&mut self, v: &[f64]) -> f64;
    /// `out = λ ∘ λ`.
    fn lambda_sq(&self, out: &mut [f64]);
    /// `out = λ \ u`, the inverse of the Jordan product with `λ`.
    fn lambda_div(&self, u: &[f64], out: &mut [f64]);
    /// `out = W^{-T} u`.
    fn w_inv_t(&mut self, u: &[f64], out: &mut [f64]);
    /// `out = W^{-1} u`.
    fn w_inv(&mut self, u: &[f64], out: &mut [f64]);
    /// The largest `α` with `λ + α δ` in the cone, for a scaled direction `δ` (`∞` if none
    /// binds; 0 when it cannot be computed).
    fn max_step(&mut self, delta: &[f64]) -> f64;
    /// `out = u ∘ v`, the Jordan product.
    fn jordan(&mut self, u: &[f64], v: &[f64], out: &mut [f64]);
    /// Adds the entries of `A_kᵀ H_k^{-1} A_k`, the block's part of the Schur complement
    /// `M`, to `m`: each pair of variables once (`M` is symmetric; nothing on the zero cone).
    fn add_schur(&mut self, a: &BlockA, m: &mut Schur);
}

/// Each block's range in the flat `s`/`z` space with its cone.
pub(crate) fn blockwise<'a>(
    data: &'a crate::data::Data,
    cones: &'a mut [AnyCone],
) -> impl Iterator<Item = (std::ops::Range<usize>, &'a mut AnyCone)> {
    data.runs
        .iter()
        .map(|b| b.off..b.off + b.len())
        .zip(cones.iter_mut())
}

/// One cone block of any kind: the trait's calls dispatched by a `match`.
pub(crate) enum AnyCone {
    Zero(zero::ZeroCone),
    NonNeg(nonneg::NonNegCone),
    Soc(soc::SocCone),
    Psd(psd::PsdCone),
}

impl AnyCone {
    /// The cone of block `b` (of [`Data::runs`]), scaled by `W = I`.
    pub fn new(b: &BlockInfo) -> AnyCone {
        match b.kind {
            ConeKind::Zero => AnyCone::Zero(zero::ZeroCone::new(b.dim)),
            ConeKind::NonNeg => AnyCone::NonNeg(nonneg::NonNegCone::new(b.dim)),
            ConeKind::Soc => AnyCone::Soc(soc::SocCone::new(b.dim, b.count)),
            ConeKind::Psd => AnyCone::Psd(psd::PsdCone::new(b.dim)),
        }
    }

    /// True for the zero cone (equality rows).
    pub fn is_zero(&self) -> bool {
        matches!(self, AnyCone::Zero(_))
    }
}

macro_rules! dispatch {
    ($self:ident, $c:ident => $e:expr) => {
        match $self {
            AnyCone::Zero($c) => $e,
            AnyCone::NonNeg($c) => $e,
            AnyCone::Soc($c) => $e,
            AnyCone::Psd($c) => $e,
        }
    };
}

impl Cone for AnyCone {
    fn set_identity(&mut self) {
        dispatch!(self, c => c.set_identity())
    }
    fn update(&mut self, s: &[f64], z: &[f64]) -> bool {
        dispatch!(self, c => c.update(s, z))
    }
    fn add_e(&self, v: &mut [f64], t: f64) {
        dispatch!(self, c => c.add_e(v, t))
    }
    fn min_eig(&mut self, v: &[f64]) -> f64 {
        dispatch!(self, c => c.min_eig(v))
    }
    fn lambda_sq(&self, out: &mut [f64]) {
        dispatch!(self, c => c.lambda_sq(out))
    }
    fn lambda_div(&self, u: &[f64], out: &mut [f64]) {
        dispatch!(self, c => c.lambda_div(u, out))
    }
    fn w_inv_t(&mut self, u: &[f64], out: &mut [f64]) {
        dispatch!(self, c => c.w_inv_t(u, out))
    }
    fn w_inv(&mut self, u: &[f64], out: &mut [f64]) {
        dispatch!(self, c => c.w_inv(u, out))
    }
    fn max_step(&mut self, delta: &[f64]) -> f64 {
        dispatch!(self, c => c.max_step(delta))
    }
    fn jordan(&mut self, u: &[f64], v: &[f64], out: &mut [f64]) {
        dispatch!(self, c => c.jordan(u, v, out))
    }
    fn add_schur(&mut self, a: &BlockA, m: &mut Schur) {
        dispatch!(self, c => c.add_schur(a, m))
    }
}
