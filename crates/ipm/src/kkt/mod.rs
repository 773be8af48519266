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
use crate::cones::{AnyCone, Cone};
use crate::data::Data;
use crate::linalg::{dot, norm2};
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
/// Restarts of the refinement's GMRES, each of at most `Settings::refine_steps` iterations.
const GMRES_CYCLES: usize = 3;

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
    // buffers: the saddle right-hand side (the answer on exit) and its copy, `W^{-1}(·)` and
    // `W^{-T}(·)` on the cone rows, `Aᵀ(·)`, `A Δx`
    rhs: Vec<f64>,
    rhs0: Vec<f64>,
    t: Vec<f64>,
    at: Vec<f64>,
    adx: Vec<f64>,
    // refinement (GMRES): the Krylov basis `V` (`steps + 1` vectors of the saddle order),
    // the preconditioned vectors `Z = P V` with their images `A Z` and `W^{-T} A Z`, the
    // Hessenberg matrix column by column, the Givens rotations, the rotated residual and
    // the previous cycle's `(x, AΔx, WΔz)`
    v: Vec<f64>,
    zv: Vec<f64>,
    av: Vec<f64>,
    uv: Vec<f64>,
    hess: Vec<f64>,
    rot: Vec<(f64, f64)>,
    g: Vec<f64>,
    back: Vec<f64>,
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
            rhs0: vec![0.0; dim],
            t: z(),
            at: vec![0.0; n],
            adx: z(),
            v: vec![0.0; (refine_steps + 1) * dim],
            zv: vec![0.0; refine_steps * dim],
            av: vec![0.0; refine_steps * len],
            uv: vec![0.0; refine_steps * len],
            hess: vec![0.0; (refine_steps + 1) * refine_steps],
            rot: vec![(1.0, 0.0); refine_steps],
            g: vec![0.0; refine_steps + 1],
            back: vec![0.0; dim + 2 * len],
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

    /// `A Δx` of the last [`Newton::solve`].
    pub fn a_dx(&self) -> &[f64] {
        &self.adx
    }

    /// `K v` for the unregularised saddle matrix `K = [M A_eqᵀ; A_eq 0]`, with
    /// `M = Aᵀ W^{-1} W^{-T} A` applied through the cones (never through the factor); `A v`
    /// into `av` and `W^{-T} A v` (cone rows) into `uv` on the way.
    #[allow(clippy::too_many_arguments)]
    fn apply_k(
        &mut self,
        data: &Data,
        cones: &mut [AnyCone],
        v: &[f64],
        out: &mut [f64],
        av: &mut [f64],
        uv: &mut [f64],
    ) {
        let n = self.n;
        data.a_mul(&v[..n], av);
        for (blk, c) in data.runs.iter().zip(cones.iter_mut()) {
            let r = blk.off..blk.off + blk.len();
            if blk.kind == ConeKind::Zero {
                let e = n + blk.eq_off;
                self.t[r.clone()].copy_from_slice(&v[e..e + blk.dim]);
                out[e..e + blk.dim].copy_from_slice(&av[r]);
            } else {
                c.w_inv_t(&av[r.clone()], &mut uv[r.clone()]);
                c.w_inv(&uv[r.clone()], &mut self.t[r]);
            }
        }
        data.at_mul(&self.t, &mut out[..n]);
    }

    /// Solves `[0 Aᵀ; A −H][Δx; Δz] = [r_x; r_z]` in the scaled variables of the cone
    /// blocks: `rz` holds `r̃_z = W^{-T} r_z` on cone blocks (and `r_z` on zero blocks), and
    /// `dz` receives `WΔz` on cone blocks (`Δz` on zero blocks). This is the system
    /// `[0 Ãᵀ; Ã −I]` with `Ã = W^{-T}A`. The caller forms `r̃_z` from the terms it has
    /// (`r̃_z = λ \ d_s − W^{-T} d_z` for a direction) and uses `WΔz` as it is (the step
    /// length, the corrector): near the end of an SDP, `W` has a condition number of 10⁸ and
    /// more, and a round trip `W(W^{-1} u)` or `W^{-T}(Wᵀ u)` loses that many digits.
    ///
    /// The cone rows are eliminated, `WΔz = W^{-T}AΔx − r̃_z`, and the saddle system
    /// `K [Δx; Δz_eq] = [r_x + Aᵀ W^{-1} r̃_z; r_eq]` is solved with the regularised factor
    /// `P ≈ K^{-1}`; while refinement is on, [`Newton::gmres`] then improves the answer
    /// against the unregularised `K`.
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
        let n = self.n;
        // rhs = [r_x + Aᵀ W^{-1} r̃_z; r_eq]
        for (blk, c) in data.runs.iter().zip(cones.iter_mut()) {
            let r = blk.off..blk.off + blk.len();
            c.w_inv(&rz[r.clone()], &mut self.t[r]);
        }
        data.at_mul(&self.t, &mut self.at);
        let mut tol = 1.0 + norm2(rx);
        for i in 0..n {
            self.rhs[i] = rx[i] + self.at[i];
        }
        for blk in data.runs.iter().filter(|b| b.kind == ConeKind::Zero) {
            let (e, r) = (n + blk.eq_off, blk.off);
            self.rhs[e..e + blk.dim].copy_from_slice(&rz[r..r + blk.dim]);
            tol += norm2(&rz[r..r + blk.dim]);
        }
        self.rhs0.copy_from_slice(&self.rhs);
        self.system.saddle().solve(&mut self.rhs);
        // A factor whose dynamic regularisation let its entries overflow (SDPLIB ss30 at a
        // relative gap of 3e-10: 73 of 132 pivots replaced, the solve NaN) is made again with
        // a static regularisation 1000 times larger, up to 1e-4; refinement then solves
        // against the unregularised system.
        let mut reg = self.static_reg;
        while !self.rhs.iter().all(|v| v.is_finite()) && reg < 1e-4 {
            reg *= 1e3;
            self.regularised_pivots = self.system.saddle().factor(data, cones, reg);
            self.rhs.copy_from_slice(&self.rhs0);
            self.system.saddle().solve(&mut self.rhs);
        }
        // A Δx, and W Δz = W^{-T} A Δx − r̃_z on the cone rows
        data.a_mul(&self.rhs[..n], &mut self.adx);
        for (blk, c) in data.runs.iter().zip(cones.iter_mut()) {
            let r = blk.off..blk.off + blk.len();
            if blk.kind != ConeKind::Zero {
                c.w_inv_t(&self.adx[r.clone()], &mut dz[r.clone()]);
                dz[r.clone()]
                    .iter_mut()
                    .zip(&rz[r])
                    .for_each(|(d, b)| *d -= b);
            }
        }
        if self.refine && self.steps > 0 {
            self.gmres(data, cones, rx, rz, dz, 1e-14 * tol);
        }
        dx.copy_from_slice(&self.rhs[..n]);
        for blk in data.runs.iter().filter(|b| b.kind == ConeKind::Zero) {
            let e = n + blk.eq_off;
            dz[blk.off..blk.off + blk.dim].copy_from_slice(&self.rhs[e..e + blk.dim]);
        }
    }

    /// The residual `[r_x − AᵀΔz; r_eq − A_eqΔx]` of `x = self.rhs` into `out`, from the
    /// `WΔz` (`dz`, cone rows) and `AΔx` (`self.adx`) that go with it; returns its 2-norm.
    fn residual(
        &mut self,
        data: &Data,
        cones: &mut [AnyCone],
        rx: &[f64],
        rz: &[f64],
        dz: &[f64],
        out: &mut [f64],
    ) -> f64 {
        let n = self.n;
        for (blk, c) in data.runs.iter().zip(cones.iter_mut()) {
            let r = blk.off..blk.off + blk.len();
            if blk.kind == ConeKind::Zero {
                let e = n + blk.eq_off;
                self.t[r.clone()].copy_from_slice(&self.rhs[e..e + blk.dim]);
                let rows = out[e..e + blk.dim].iter_mut().zip(&rz[r.clone()]);
                rows.zip(&self.adx[r]).for_each(|((o, b), a)| *o = b - a);
            } else {
                c.w_inv(&dz[r.clone()], &mut self.t[r]);
            }
        }
        data.at_mul(&self.t, &mut self.at);
        let rows = out[..n].iter_mut().zip(rx).zip(&self.at);
        rows.for_each(|((o, b), a)| *o = b - a);
        norm2(out)
    }

    /// Restarted GMRES (Saad & Schultz 1986) on `K x = rhs` from the factor's answer
    /// `x = self.rhs`, right preconditioned by the factor `P`: cycles of at most `steps`
    /// iterations (`Settings::refine_steps`), each from the true residual, stopping when the
    /// residual is at rounding level (`tol`) or when three iterations have not halved it
    /// (SDPLIB hinf3's stays level for two, then falls to `tol`; stopped after two, its run
    /// stalls at a relative gap of 2·10⁻⁶), and at most [`GMRES_CYCLES`] cycles while each
    /// reduces it (a cycle that does not is taken back). Stationary refinement (`x += P r`)
    /// needs `P K` within 1 of the identity; near the end of an SDP the factor of `M`
    /// (condition number 10¹⁶ and more) misses a few of its eigenvalues by more than that,
    /// and GMRES still converges, in about as many iterations as there are such eigenvalues
    /// (SDPT3 uses a Krylov method for the same reason; docs/ipm.md §4).
    ///
    /// `x`, `AΔx` (`self.adx`) and `WΔz` (`dz`) are updated together, each by the images of
    /// the Krylov vectors that [`Newton::apply_k`] forms: `WΔz` is not recomputed from the
    /// final `Δx` as `W^{-T}AΔx − r̃_z`, which would put the rounding of the large `AΔx`
    /// back into the dual rows that GMRES has just made exact (SDPLIB gpp250-1 then stops
    /// at a dual residual of 1.5·10⁻⁸).
    #[allow(clippy::too_many_arguments)]
    fn gmres(
        &mut self,
        data: &Data,
        cones: &mut [AnyCone],
        rx: &[f64],
        rz: &[f64],
        dz: &mut [f64],
        tol: f64,
    ) {
        let (dim, len, steps) = (self.rhs.len(), data.len, self.steps);
        let h = |i: usize, j: usize| i + j * (steps + 1);
        let mut v = std::mem::take(&mut self.v);
        let (mut zv, mut av, mut uv) = (
            std::mem::take(&mut self.zv),
            std::mem::take(&mut self.av),
            std::mem::take(&mut self.uv),
        );
        let mut last = f64::INFINITY;
        for _ in 0..GMRES_CYCLES {
            let beta = self.residual(data, cones, rx, rz, dz, &mut v[..dim]);
            if !beta.is_finite() || beta >= last {
                // the last cycle made the residual larger: take it back
                if last.is_finite() {
                    self.rhs.copy_from_slice(&self.back[..dim]);
                    self.adx.copy_from_slice(&self.back[dim..dim + len]);
                    dz.copy_from_slice(&self.back[dim + len..]);
                }
                break;
            }
            if beta <= tol {
                break;
            }
            last = beta;
            self.back[..dim].copy_from_slice(&self.rhs);
            self.back[dim..dim + len].copy_from_slice(&self.adx);
            self.back[dim + len..].copy_from_slice(dz);
            v[..dim].iter_mut().for_each(|x| *x /= beta);
            self.g.fill(0.0);
            self.g[0] = beta;
            // the residual one, two and three iterations back
            let (mut back1, mut back2, mut back3) = (beta, f64::INFINITY, f64::INFINITY);
            let mut done = 0;
            for j in 0..steps {
                // z_j = P v_j,  w = K z_j
                let (vj, rest) = v[j * dim..].split_at_mut(dim);
                let zj = &mut zv[j * dim..(j + 1) * dim];
                zj.copy_from_slice(vj);
                self.system.saddle().solve(zj);
                let (aj, uj) = (
                    &mut av[j * len..(j + 1) * len],
                    &mut uv[j * len..(j + 1) * len],
                );
                self.apply_k(data, cones, zj, &mut rest[..dim], aj, uj);
                // modified Gram-Schmidt against v_0..v_j
                let (head, tail) = v.split_at_mut((j + 1) * dim);
                let w = &mut tail[..dim];
                for i in 0..=j {
                    let vi = &head[i * dim..(i + 1) * dim];
                    let hij = dot(vi, w);
                    w.iter_mut().zip(vi).for_each(|(w, v)| *w -= hij * v);
                    self.hess[h(i, j)] = hij;
                }
                let hn = norm2(w);
                self.hess[h(j + 1, j)] = hn;
                if hn > 0.0 {
                    w.iter_mut().for_each(|x| *x /= hn);
                }
                // the previous rotations on column j, then a new one to zero h(j+1, j)
                for i in 0..j {
                    let (c, s) = self.rot[i];
                    let (a, b) = (self.hess[h(i, j)], self.hess[h(i + 1, j)]);
                    self.hess[h(i, j)] = c * a + s * b;
                    self.hess[h(i + 1, j)] = -s * a + c * b;
                }
                let (a, b) = (self.hess[h(j, j)], self.hess[h(j + 1, j)]);
                let d = a.hypot(b);
                if !(d > 0.0 && d.is_finite()) {
                    break;
                }
                let (c, s) = (a / d, b / d);
                self.rot[j] = (c, s);
                self.hess[h(j, j)] = d;
                self.hess[h(j + 1, j)] = 0.0;
                self.g[j + 1] = -s * self.g[j];
                self.g[j] *= c;
                let rho = self.g[j + 1].abs();
                done = j + 1;
                if rho <= tol || hn == 0.0 || rho > 0.5 * back3 {
                    break;
                }
                (back3, back2, back1) = (back2, back1, rho);
            }
            // y = H^{-1} g (upper triangular, in place in g); x, AΔx, WΔz += images · y
            let y = &mut self.g;
            for i in (0..done).rev() {
                let t = y[i]
                    - (i + 1..done)
                        .map(|k| self.hess[h(i, k)] * y[k])
                        .sum::<f64>();
                y[i] = t / self.hess[h(i, i)];
            }
            if done == 0 || !y[..done].iter().all(|v| v.is_finite()) {
                break;
            }
            for (k, &yk) in y[..done].iter().enumerate() {
                let zk = &zv[k * dim..(k + 1) * dim];
                self.rhs.iter_mut().zip(zk).for_each(|(x, z)| *x += yk * z);
                let ak = &av[k * len..(k + 1) * len];
                self.adx.iter_mut().zip(ak).for_each(|(x, a)| *x += yk * a);
                for blk in data.runs.iter().filter(|b| b.kind != ConeKind::Zero) {
                    let r = blk.off..blk.off + blk.len();
                    dz[r.clone()]
                        .iter_mut()
                        .zip(&uv[k * len..][r])
                        .for_each(|(x, u)| *x += yk * u);
                }
            }
        }
        self.v = v;
        (self.zv, self.av, self.uv) = (zv, av, uv);
    }
}
