//! The dense LP kernel (docs/ipm.md §4, "Kernels"): a problem whose every block is NonNeg,
//! with `A` small and at least half full — the thesis' reduced grasp LP (20 × 6, full) and
//! every vertex of an LP uncertainty sweep.
//!
//! On the orthant the NT scaling is diagonal, `W = diag(w)`, `w = sqrt(s ./ z)`,
//! `λ = sqrt(s .* z)`, and the reduced KKT system is the normal-equations matrix
//! `M = Aᵀ W^{-2} A` alone (no equality rows). Each operation is one flat loop over the rows
//! of a column-major `A` instead of a dispatch per block through `Scaling` and `Kkt`, with
//! the set-up of [`crate::data::Data`] skipped. The arithmetic is that of the general kernel
//! (`kernel.rs`, `kkt.rs` dense mode) in the same order — the same `M` block by block, Ruiz
//! passes, static and dynamic regularisation, refinement and stopping tests — so both give
//! the same iterates to the last bit (test `dense_lp_kernel_matches_the_general_one`).

mod lean;

use crate::cones::{nonneg_scaling, nonneg_step};
use crate::data::{DENSE_A_MAX, dense_mul, dense_mul_t};
use crate::dense;
use crate::kernel::{Kernel, split_into};
use crate::kkt::{AUTO_SEPARABLE, DELTA, EPS, RUIZ_PASSES, RUIZ_TOL, Reduced, Refined, Refinement};
use crate::solver::{Point, answer};
use crate::{ConeKind, ConicProblem, KktMethod, NewtonSystem, Settings, Solution};
use lean::LeanPass;

pub(crate) struct DenseLp {
    n: usize,
    len: usize,
    q: Vec<f64>,
    b: Vec<f64>,
    /// `A`, column-major `len × n`.
    a: Vec<f64>,
    /// The blocks' row ranges (`M` is accumulated block by block, as the general kernel does).
    blocks: Vec<(usize, usize)>,
    /// `w = sqrt(s/z)`, `w² = w·w`, `λ = sqrt(s z)`.
    w: Vec<f64>,
    w2: Vec<f64>,
    lambda: Vec<f64>,
    /// Factor of the equilibrated `M + δI` (`L` below the diagonal, `D` on it), its Ruiz
    /// scaling and scratch.
    K: Vec<f64>,
    S: Vec<f64>,
    ruiz: Vec<f64>,
    static_reg: f64,
    // buffers of the solves
    h: Vec<f64>,
    t: Vec<f64>,
    rhs: Vec<f64>,
    adx: Vec<f64>,
    refinement: Refinement,
    /// The lean pass of this shape (`lean.rs`), if its order has one.
    lean: Option<Box<dyn LeanPass>>,
}

impl DenseLp {
    /// Whether `problem` (validated) is a pure-inequality LP of a size for this kernel (and
    /// the settings ask for no particular KKT method); [`DenseLp::load`] checks that `A` is
    /// at least half full. Up to `AUTO_SEPARABLE` variables: where the general kernel would
    /// also factor `M` densely.
    pub fn applies(problem: &ConicProblem, st: &Settings) -> bool {
        let n = problem.n;
        let len: usize = problem.blocks.iter().map(|b| b.dim).sum();
        st.kkt == KktMethod::Auto
            && (1..=AUTO_SEPARABLE).contains(&n)
            && problem.blocks.iter().all(|b| b.kind == ConeKind::NonNeg)
            && len > 0
            && len.saturating_mul(n) <= DENSE_A_MAX
    }

    /// The kernel for `problem` if [`DenseLp::applies`] and `A` is dense enough.
    pub fn new(problem: &ConicProblem, st: &Settings) -> Option<DenseLp> {
        if !Self::applies(problem, st) {
            return None;
        }
        let n = problem.n;
        let len: usize = problem.blocks.iter().map(|b| b.dim).sum();
        let z = || vec![0.0; len];
        let mut lp = DenseLp {
            n,
            len,
            q: vec![0.0; n],
            b: z(),
            a: vec![0.0; len * n],
            blocks: Vec::with_capacity(problem.blocks.len()),
            w: vec![1.0; len],
            w2: vec![1.0; len],
            lambda: vec![1.0; len],
            K: vec![0.0; n * n],
            S: vec![1.0; n],
            ruiz: vec![0.0; n],
            static_reg: st.static_reg,
            h: z(),
            t: z(),
            rhs: vec![0.0; n],
            adx: z(),
            refinement: Refinement::new(n, len, st.refine_steps),
            lean: lean::lean_pass(n, len),
        };
        let mut off = 0;
        for blk in &problem.blocks {
            lp.blocks.push((off, off + blk.dim));
            off += blk.dim;
        }
        lp.load(problem, st).then_some(lp)
    }

    /// Takes over the data of `problem` if it has this kernel's shape (variables, block
    /// sizes) and a dense enough `A`; false (and the kernel unusable until the next
    /// successful load) otherwise.
    pub fn load(&mut self, problem: &ConicProblem, st: &Settings) -> bool {
        let (n, len) = (self.n, self.len);
        if !Self::applies(problem, st)
            || problem.n != n
            || problem.blocks.len() != self.blocks.len()
            || problem
                .blocks
                .iter()
                .zip(&self.blocks)
                .any(|(b, &(r0, r1))| b.dim != r1 - r0)
        {
            return false;
        }
        self.a.fill(0.0);
        for (blk, &(off, _)) in problem.blocks.iter().zip(&self.blocks) {
            for e in &blk.a {
                self.a[off + e.row + e.var * len] += e.val;
            }
            self.b[off..off + blk.dim].copy_from_slice(&blk.b);
        }
        // At least half full, as `Data` requires of its dense `A`.
        if 2 * self.a.iter().filter(|v| **v != 0.0).count() < len * n {
            return false;
        }
        self.q.copy_from_slice(&problem.q);
        self.static_reg = st.static_reg;
        self.refinement.steps = st.refine_steps;
        self.refinement.on = true;
        if let Some(lean) = self.lean.as_mut() {
            lean.load(&self.a, &self.q, &self.b);
        }
        true
    }

    /// The lean pass on the loaded LP (`lean.rs`): `Some` for an optimum or a certificate,
    /// `None` when this kernel has to solve it (or its order has no lean pass).
    pub fn solve_lean(&mut self, st: &Settings, warm: Option<&Point>) -> Option<Solution> {
        let lean = self.lean.as_mut()?;
        let result = lean.run(st, warm);
        if st.verbose {
            match &result {
                Some((status, info)) => {
                    eprintln!(
                        "ipm: lean LP pass: {status} in {} iterations",
                        info.iterations
                    )
                }
                None => eprintln!("ipm: lean LP pass without an answer: the dense LP kernel"),
            }
        }
        let (status, info) = result?;
        let p = lean.point();
        Some(answer(Some(p), status, info, (&self.b, &self.q), |v| {
            self.split(v)
        }))
    }
}

impl Reduced for DenseLp {
    /// One solve through the normal equations (no refinement); `A Δx` into `self.adx`.
    fn solve_reduced(&mut self, rx: &[f64], rz: &[f64], dx: &mut [f64], dz: &mut [f64]) {
        let n = self.n;
        // t = H^{-1} r_z,  rhs = r_x + Aᵀ t,  Δx = M^{-1} rhs,  Δz = H^{-1}(A Δx) − t.
        for i in 0..self.len {
            self.t[i] = rz[i] / self.w2[i];
        }
        dense_mul_t(&self.a, self.len, &self.t, &mut self.rhs);
        for i in 0..n {
            dx[i] = (rx[i] + self.rhs[i]) * self.S[i];
        }
        dense::ldlt_solve(&self.K, n, &mut dx[..n]);
        for i in 0..n {
            dx[i] *= self.S[i];
        }
        dense_mul(&self.a, self.len, &dx[..n], &mut self.adx);
        for i in 0..self.len {
            dz[i] = self.adx[i] / self.w2[i] - self.t[i];
        }
    }
    fn adx(&self) -> &[f64] {
        &self.adx
    }
    fn at_mul(&self, z: &[f64], out: &mut [f64]) {
        Kernel::at_mul(self, z, out);
    }
    fn h(&mut self, u: &[f64], out: &mut [f64]) {
        for k in 0..self.len {
            out[k] = u[k] * self.w[k] * self.w[k];
        }
    }
}

impl Refined for DenseLp {
    fn refinement(&mut self) -> &mut Refinement {
        &mut self.refinement
    }
}

impl Kernel for DenseLp {
    fn n(&self) -> usize {
        self.n
    }
    fn len(&self) -> usize {
        self.len
    }
    fn degree(&self) -> usize {
        self.len
    }
    fn m_eq(&self) -> usize {
        0
    }
    fn q(&self) -> &[f64] {
        &self.q
    }
    fn b(&self) -> &[f64] {
        &self.b
    }
    fn method(&self) -> NewtonSystem {
        NewtonSystem::DenseLp
    }
    fn a_mul(&self, x: &[f64], out: &mut [f64]) {
        dense_mul(&self.a, self.len, &x[..self.n], out);
    }
    fn at_mul(&self, z: &[f64], out: &mut [f64]) {
        dense_mul_t(&self.a, self.len, z, &mut out[..self.n]);
    }
    fn clear_eq(&self, _: &mut [f64]) {}
    fn add_identity(&self, v: &mut [f64], t: f64) {
        v.iter_mut().for_each(|x| *x += t);
    }
    fn min_eig(&mut self, v: &[f64]) -> f64 {
        v.iter().fold(f64::INFINITY, |a, &x| a.min(x))
    }
    fn set_identity(&mut self) {
        self.w.fill(1.0);
        self.w2.fill(1.0);
        self.lambda.fill(1.0);
    }
    fn update(&mut self, s: &[f64], z: &[f64]) -> bool {
        let len = self.len;
        if nonneg_scaling(&s[..len], &z[..len], &mut self.w, &mut self.lambda).is_err() {
            return false;
        }
        for (w2, w) in self.w2.iter_mut().zip(&self.w) {
            *w2 = w * w;
        }
        true
    }
    fn factor(&mut self) -> usize {
        let (n, len) = (self.n, self.len);
        let K = &mut self.K;
        K.fill(0.0);
        // M = Σ_blocks A_kᵀ W_k^{-2} A_k: per column p, t = W^{-2} a_p, M_qp = a_qᵀ t (q ≥ p).
        for &(r0, r1) in &self.blocks {
            let (h, t) = (&mut self.h[r0..r1], &mut self.t[r0..r1]);
            for (hi, w2) in h.iter_mut().zip(&self.w2[r0..r1]) {
                *hi = 1.0 / w2;
            }
            dense::add_weighted_gram(&self.a, (len, n), r0..r1, h, t, K, n);
        }
        dense::ruiz(K, n, &mut self.S, &mut self.ruiz, RUIZ_PASSES, RUIZ_TOL);
        for i in 0..n {
            K[i + i * n] += self.static_reg;
        }
        dense::ldlt(K, n, |_| 1.0, EPS, DELTA)
    }
    fn set_refine(&mut self, on: bool) {
        self.refinement.on = on;
    }
    fn solve(&mut self, rx: &[f64], rz: &[f64], dx: &mut [f64], dz: &mut [f64]) {
        self.solve_refined(rx, rz, dx, dz);
    }
    fn a_dx(&self) -> &[f64] {
        &self.refinement.adx_sum
    }
    fn lambda_sq(&self, out: &mut [f64]) {
        for (o, l) in out.iter_mut().zip(&self.lambda) {
            *o = l * l;
        }
    }
    fn w_t_lambda_div(&mut self, ds: &[f64], out: &mut [f64]) {
        for i in 0..self.len {
            out[i] = ds[i] / self.lambda[i] * self.w[i];
        }
    }
    fn scaled_max_step(&mut self, ds: &[f64], dz: &[f64], s_t: &mut [f64], z_t: &mut [f64]) -> f64 {
        let len = self.len;
        let scaling = (&self.w[..len], &self.lambda[..len]);
        nonneg_step(scaling, (&ds[..len], &dz[..len]), s_t, z_t)
    }
    fn jordan_add(&mut self, u: &[f64], v: &[f64], acc: &mut [f64]) {
        for i in 0..self.len {
            acc[i] += u[i] * v[i];
        }
    }
    fn split(&self, v: Vec<f64>) -> Vec<Vec<f64>> {
        split_into(v, self.blocks.iter().map(|&(r0, r1)| r0..r1))
    }
}
