//! The Newton system of the interior-point method (docs/ipm.md §4).
//!
//! Each iteration solves, for several right-hand sides, the KKT system in `(Δx, Δz)`
//!
//! ```text
//!     [ 0   Aᵀ ] [Δx]   [r_x]
//!     [ A  −H  ] [Δz] = [r_z]        H = WᵀW on cone blocks, H = 0 on zero-cone blocks.
//! ```
//!
//! The cone rows are eliminated, `Δz_K = H^{-1}(A_K Δx − r_{z,K})`, leaving the saddle system
//!
//! ```text
//!     [ M      A_eqᵀ ] [Δx   ]   [ r_x + A_Kᵀ H^{-1} r_{z,K} ]
//!     [ A_eq   0     ] [Δz_eq] = [ r_{z,eq}                 ],    M = A_Kᵀ H^{-1} A_K,
//! ```
//!
//! with `M` assembled cone by cone ([`crate::cones::Cone::add_schur`]). Two implementations
//! of [`Saddle`] factor and solve it:
//!
//! * [`dense::DenseSaddle`]: the whole saddle matrix, Ruiz-equilibrated, regularised (`±δ`)
//!   and factored `LDLᵀ` with dynamic regularisation. Every problem.
//! * [`structured::StructuredSaddle`]: when the cones split the variables into groups (the
//!   full-space grasp problem: one friction cone per contact), `M` is block diagonal; each
//!   group's block is factored on its own and the equality rows are solved through the small
//!   Schur complement `A_eq M^{-1} A_eqᵀ` (6 × 6 for a grasp, whatever the number of
//!   contacts): a cost linear in the number of cones, where the dense factorisation's is cubic.
//!
//! Either way [`Newton::solve`] refines the answer against the full, unregularised KKT system
//! (iterative refinement with the regularised factor as preconditioner).

pub(crate) mod dense;
pub(crate) mod structured;

use crate::NewtonSystem;
use crate::cones::{AnyCone, Cone, blockwise};
use crate::data::Data;
use crate::linalg::norm_inf;
use crate::problem::ConeKind;

/// Which factorisation of the saddle system to use.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum KktMethod {
    /// Structured when the cones split the variables into groups and the saddle system is
    /// larger than 32 (the box grasps stay dense); dense otherwise.
    #[default]
    Auto,
    /// Always the dense saddle system.
    Dense,
    /// The block-diagonal Schur complement (dense if the structure is absent).
    Structured,
}

/// `KktMethod::Auto` uses the structured system only above this saddle order: the box
/// grasps (orders 18-22) factor as fast dense, and at their degenerate optima more
/// accurately.
pub(crate) const AUTO_STRUCTURED: usize = 32;
/// Dynamic regularisation: a pivot below `EPS` (relative to the equilibrated matrix)
/// becomes `±DELTA`.
pub(crate) const EPS: f64 = 1e-13;
pub(crate) const DELTA: f64 = 1e-7;

/// A factorisation of the saddle system at the cones' current scalings.
pub(crate) trait Saddle {
    /// Assembles `M` from the cones and factors the saddle matrix with static
    /// regularisation `static_reg`; returns the number of pivots dynamic regularisation
    /// replaced.
    fn factor(&mut self, data: &Data, cones: &mut [AnyCone], static_reg: f64) -> usize;
    /// Solves the factored saddle system in place: `v = [r1; r2]` on entry, `[Δx; Δz_eq]`
    /// on exit.
    fn solve(&mut self, v: &mut [f64]);
}

enum System {
    Dense(dense::DenseSaddle),
    Structured(structured::StructuredSaddle),
}

impl System {
    fn saddle(&mut self) -> &mut dyn Saddle {
        match self {
            System::Dense(s) => s,
            System::Structured(s) => s,
        }
    }
}

/// The Newton system: the saddle factorisation, the reduction around it and iterative
/// refinement, with every buffer allocated in [`Newton::new`].
pub(crate) struct Newton {
    system: System,
    n: usize,
    static_reg: f64,
    /// Refinement steps per solve (`Settings::refine_steps`) and whether the loop asks for
    /// them at this iteration.
    steps: usize,
    refine: bool,
    /// Pivots the last factorisation replaced.
    pub regularised_pivots: usize,
    // buffers: the reduced right-hand side, `H^{-1} r_z`, `Aᵀ(·)`, `A Δx`
    rhs: Vec<f64>,
    t: Vec<f64>,
    at: Vec<f64>,
    adx: Vec<f64>,
    // refinement: `A Δx` summed over the corrections, residuals, corrections, `H Δz`
    adx_sum: Vec<f64>,
    ex: Vec<f64>,
    ez: Vec<f64>,
    cx: Vec<f64>,
    cz: Vec<f64>,
    hz: Vec<f64>,
}

impl Newton {
    pub fn new(data: &Data, method: KktMethod, static_reg: f64, refine_steps: usize) -> Newton {
        let (n, len) = (data.n, data.len);
        let dim = n + data.m_eq;
        let structured = match method {
            KktMethod::Dense => None,
            KktMethod::Auto if dim <= AUTO_STRUCTURED => None,
            KktMethod::Auto => structured::StructuredSaddle::new(data, false),
            KktMethod::Structured => structured::StructuredSaddle::new(data, true),
        };
        let system = match structured {
            Some(s) => System::Structured(s),
            None => System::Dense(dense::DenseSaddle::new(data)),
        };
        let z = || vec![0.0; len];
        Newton {
            system,
            n,
            static_reg,
            steps: refine_steps,
            refine: true,
            regularised_pivots: 0,
            rhs: vec![0.0; dim],
            t: z(),
            at: vec![0.0; n],
            adx: z(),
            adx_sum: z(),
            ex: vec![0.0; n],
            ez: z(),
            cx: vec![0.0; n],
            cz: z(),
            hz: z(),
        }
    }

    /// The factorisation in use, for `Info`.
    pub fn method(&self) -> NewtonSystem {
        match self.system {
            System::Dense(_) => NewtonSystem::Dense,
            System::Structured(_) => NewtonSystem::Structured,
        }
    }

    /// Whether the next solves refine.
    pub fn set_refine(&mut self, on: bool) {
        self.refine = on;
    }

    /// Assembles and factors the saddle system at the cones' scalings; returns the number
    /// of regularised pivots.
    pub fn factor(&mut self, data: &Data, cones: &mut [AnyCone]) -> usize {
        let reg = self.static_reg;
        self.regularised_pivots = self.system.saddle().factor(data, cones, reg);
        self.regularised_pivots
    }

    /// `A Δx` of the last [`Newton::solve`], its refinement steps included.
    pub fn a_dx(&self) -> &[f64] {
        &self.adx_sum
    }

    /// One solve through the saddle system, no refinement; `A Δx` into `self.adx`.
    #[allow(clippy::too_many_arguments)]
    fn solve_reduced(
        &mut self,
        data: &Data,
        cones: &mut [AnyCone],
        rx: &[f64],
        rz: &[f64],
        dx: &mut [f64],
        dz: &mut [f64],
    ) {
        let n = self.n;
        // t = H^{-1} r_z on cone blocks, 0 on zero-cone blocks.
        for (r, c) in blockwise(data, cones) {
            c.h_inv(&rz[r.clone()], &mut self.t[r]);
        }
        data.at_mul(&self.t, &mut self.at);
        for i in 0..n {
            self.rhs[i] = rx[i] + self.at[i];
        }
        for blk in data.blocks.iter().filter(|b| b.kind == ConeKind::Zero) {
            let (e, r) = (n + blk.eq_off, blk.off);
            self.rhs[e..e + blk.dim].copy_from_slice(&rz[r..r + blk.dim]);
        }
        self.system.saddle().solve(&mut self.rhs);
        dx.copy_from_slice(&self.rhs[..n]);
        data.a_mul(dx, &mut self.adx);
        for (blk, c) in data.blocks.iter().zip(cones.iter_mut()) {
            let r = blk.off..blk.off + blk.len();
            if blk.kind == ConeKind::Zero {
                let e = n + blk.eq_off;
                dz[r].copy_from_slice(&self.rhs[e..e + blk.dim]);
            } else {
                c.h_inv(&self.adx[r.clone()], &mut dz[r.clone()]);
                for k in r {
                    dz[k] -= self.t[k];
                }
            }
        }
    }

    /// Solves `[0 Aᵀ; A −H][Δx; Δz] = [r_x; r_z]`, refined against the full system while
    /// refinement is on: each step solves for the residual's correction, and stops at
    /// rounding level or when a step no longer halves the residual. `A Δx` is kept up to
    /// date through the corrections (`A(Δx + c) = AΔx + A c`), for [`Newton::a_dx`].
    #[allow(clippy::too_many_arguments)]
    pub fn solve(
        &mut self,
        data: &Data,
        cones: &mut [AnyCone],
        rx: &[f64],
        rz: &[f64],
        dx: &mut [f64],
        dz: &mut [f64],
    ) {
        self.solve_reduced(data, cones, rx, rz, dx, dz);
        self.adx_sum.copy_from_slice(&self.adx);
        let steps = if self.refine { self.steps } else { 0 };
        let scale = 1.0 + norm_inf(rx).max(norm_inf(rz));
        let mut last = f64::INFINITY;
        let undo = |v: &mut [f64], c: &[f64]| v.iter_mut().zip(c).for_each(|(v, c)| *v -= c);
        for _ in 0..steps {
            // e_x = r_x − AᵀΔz,  e_z = r_z − (AΔx − HΔz)
            data.at_mul(dz, &mut self.ex);
            for (e, r) in self.ex.iter_mut().zip(rx) {
                *e = r - *e;
            }
            for (r, c) in blockwise(data, cones) {
                c.h(&dz[r.clone()], &mut self.hz[r]);
            }
            let it = self.ez.iter_mut().zip(rz).zip(&self.adx_sum).zip(&self.hz);
            for (((e, r), adx), hz) in it {
                *e = r - (adx - hz);
            }
            let e = norm_inf(&self.ex).max(norm_inf(&self.ez));
            if e.is_nan() || e >= last {
                // The last correction made the residual larger (or NaN): undo it.
                if last.is_finite() {
                    undo(dx, &self.cx);
                    undo(dz, &self.cz);
                    undo(&mut self.adx_sum, &self.adx);
                }
                break;
            }
            if e >= 0.5 * last || e <= 1e-14 * scale {
                break;
            }
            last = e;
            let (ex, ez) = (std::mem::take(&mut self.ex), std::mem::take(&mut self.ez));
            let (mut cx, mut cz) = (std::mem::take(&mut self.cx), std::mem::take(&mut self.cz));
            self.solve_reduced(data, cones, &ex, &ez, &mut cx, &mut cz);
            (self.ex, self.ez) = (ex, ez);
            for (d, c) in dx.iter_mut().zip(&cx) {
                *d += c;
            }
            for (d, c) in dz.iter_mut().zip(&cz) {
                *d += c;
            }
            (self.cx, self.cz) = (cx, cz);
            for (sum, a) in self.adx_sum.iter_mut().zip(&self.adx) {
                *sum += a;
            }
        }
    }
}
