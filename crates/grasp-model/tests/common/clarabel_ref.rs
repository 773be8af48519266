//! A dev-only reference: a [`Grasp`] solved in the full space with Clarabel's LP/SOC cones,
//! written from docs/theory.md §3's table independently of `grasp_model::friction`:
//!
//! * equilibrium `W c = −f_ext`: `ZeroConeT(6)`;
//! * point-pyramid: `NonnegativeConeT(5)` per contact on `c1, μ/√2 c1 ± c2, μ/√2 c1 ± c3` (3.3);
//! * point-cone: `SecondOrderConeT(3)` on `(μ c1 − ε, c2, c3)`;
//! * soft-linear: two `SecondOrderConeT(3)` on `(μ (c1 + c4/μ_t) − ε, c2, c3)` and
//!   `(μ (c1 − c4/μ_t) − ε, c2, c3)`;
//! * soft-elliptic: `SecondOrderConeT(4)` on `(c1 − ε, c2/√μ, c3/√μ, c4/√μ_t)`;
//! * each contact under its own model (mixed hands), then the normal-force limits
//!   `c1 ≥ min_normal`, `c1 ≤ max_normal` as `NonnegativeConeT(1)` rows.
//!
//! [`max_margin`] solves a companion problem with one more variable `δ`, the largest extra
//! margin the grasp has (its sign tells feasible from infeasible away from the boundary).
//!
//! The margin is exact: an arrow matrix `[[a I, v], [vᵀ, a]] − ε I ⪰ 0` iff `‖v‖ ≤ a − ε`.
//! The SOC duals map onto LMI duals `Z` of the same pairing ([`lmi_duals`]), so Clarabel's
//! answers can be fed through `grasp_model::solve::interpret` as if `ipm` had produced them.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettings, DefaultSolver, IPSolver, SolverStatus, SupportedConeT,
    SupportedConeT::{NonnegativeConeT, SecondOrderConeT, ZeroConeT},
};
use grasp_model::matrix::grasp_matrix;
use grasp_model::{FrictionModel, Grasp};

/// What Clarabel found.
#[derive(Clone, Debug)]
pub struct RefAnswer {
    /// Clarabel's status.
    pub status: SolverStatus,
    /// `c` (or the dual-infeasibility certificate).
    pub c: Vec<f64>,
    /// All duals `z`, Clarabel's row order (6 equality rows first).
    pub z: Vec<f64>,
    /// Primal objective.
    pub objective: f64,
    /// Absolute duality gap.
    pub gap_abs: f64,
    /// How far `objective` may be from the optimum of the problem as posed: `|z'r| + gap`,
    /// with `r = b − A c − s` the residual of Clarabel's point. That point is optimal (to
    /// the gap) for the data `b − r`, and `−z` is the optimum's sensitivity to `b`: on a grasp
    /// whose `p*` moves by 10⁷ per unit of load, a residual within Clarabel's tolerance
    /// moves it by more than the corpus' objective tolerance.
    pub objective_slack: f64,
    /// Iterations.
    pub iterations: u32,
}

impl RefAnswer {
    /// Solved to full accuracy.
    pub fn solved(&self) -> bool {
        self.status == SolverStatus::Solved
    }

    /// Solved, possibly to reduced accuracy.
    pub fn almost_solved(&self) -> bool {
        matches!(
            self.status,
            SolverStatus::Solved | SolverStatus::AlmostSolved
        )
    }

    /// Primal infeasible (possibly reduced accuracy).
    pub fn infeasible(&self) -> bool {
        matches!(
            self.status,
            SolverStatus::PrimalInfeasible | SolverStatus::AlmostPrimalInfeasible
        )
    }
}

/// The cone sizes in row order after the 6 equality rows, one entry per cone.
fn cone_dims(grasp: &Grasp) -> Vec<usize> {
    (0..grasp.contacts.len())
        .flat_map(|i| {
            let per: &[usize] = match grasp.contact_model(i) {
                FrictionModel::PointPyramid => &[5],
                FrictionModel::PointCone => &[3],
                FrictionModel::SoftLinear => &[3, 3],
                FrictionModel::SoftElliptic => &[4],
            };
            per.iter().copied()
        })
        .collect()
}

/// Triplets, right-hand side and cones of `s = b − A c ∈ K`, built row by row.
#[derive(Default)]
struct Rows {
    I: Vec<usize>,
    J: Vec<usize>,
    V: Vec<f64>,
    b: Vec<f64>,
    cones: Vec<SupportedConeT<f64>>,
}

impl Rows {
    /// One row whose slack is `rhs + Σ coeff·c_j` (so `A` gets `−coeff`).
    fn push(&mut self, coeffs: &[(usize, f64)], rhs: f64) {
        let row = self.b.len();
        for &(j, v) in coeffs {
            self.I.push(row);
            self.J.push(j);
            self.V.push(-v);
        }
        self.b.push(rhs);
    }

    /// The friction cones of every contact (module documentation), margin included.
    fn friction(&mut self, grasp: &Grasp) {
        self.friction_with(grasp, None);
    }

    /// [`Rows::friction`], with the variable `delta` (when given) subtracted from every
    /// pyramid row and from the scalar part of every second-order cone: the cones with the
    /// margin `ε + δ`.
    fn friction_with(&mut self, grasp: &Grasp, delta: Option<usize>) {
        let eps = grasp.margin;
        let mut next = 0;
        let extra: &[(usize, f64)] = match &delta {
            Some(j) => &[(*j, -1.0)],
            None => &[],
        };
        // A row's coefficients followed by the `δ` term.
        let with = |coeffs: &[(usize, f64)]| [coeffs, extra].concat();
        for (i, c) in grasp.contacts.iter().enumerate() {
            // Contact i's components follow those of the contacts before it (3 for a point
            // contact, 4 for a soft finger).
            let model = grasp.contact_model(i);
            let o = next;
            next += if model.is_soft() { 4 } else { 3 };
            let mu = c.mu;
            match model {
                FrictionModel::PointPyramid => {
                    let m = mu / 2f64.sqrt();
                    self.push(&with(&[(o, 1.0)]), 0.0);
                    self.push(&with(&[(o, m), (o + 1, 1.0)]), 0.0);
                    self.push(&with(&[(o, m), (o + 1, -1.0)]), 0.0);
                    self.push(&with(&[(o, m), (o + 2, 1.0)]), 0.0);
                    self.push(&with(&[(o, m), (o + 2, -1.0)]), 0.0);
                    self.cones.push(NonnegativeConeT(5));
                }
                FrictionModel::PointCone => {
                    self.push(&with(&[(o, mu)]), -eps);
                    self.push(&[(o + 1, 1.0)], 0.0);
                    self.push(&[(o + 2, 1.0)], 0.0);
                    self.cones.push(SecondOrderConeT(3));
                }
                FrictionModel::SoftLinear => {
                    let mt = c.mu_t.unwrap();
                    for sign in [1.0, -1.0] {
                        self.push(&with(&[(o, mu), (o + 3, sign * mu / mt)]), -eps);
                        self.push(&[(o + 1, 1.0)], 0.0);
                        self.push(&[(o + 2, 1.0)], 0.0);
                        self.cones.push(SecondOrderConeT(3));
                    }
                }
                FrictionModel::SoftElliptic => {
                    let mt = c.mu_t.unwrap();
                    self.push(&with(&[(o, 1.0)]), -eps);
                    self.push(&[(o + 1, 1.0 / mu.sqrt())], 0.0);
                    self.push(&[(o + 2, 1.0 / mu.sqrt())], 0.0);
                    self.push(&[(o + 3, 1.0 / mt.sqrt())], 0.0);
                    self.cones.push(SecondOrderConeT(4));
                }
            }
        }
        // Normal-force limits, one orthant row each: c1 − lo ≥ 0, hi − c1 ≥ 0.
        let mut o = 0;
        for (i, c) in grasp.contacts.iter().enumerate() {
            if let Some(lo) = c.min_normal {
                self.push(&[(o, 1.0)], -lo);
                self.cones.push(NonnegativeConeT(1));
            }
            if let Some(hi) = c.max_normal {
                self.push(&[(o, -1.0)], hi);
                self.cones.push(NonnegativeConeT(1));
            }
            o += if grasp.contact_model(i).is_soft() {
                4
            } else {
                3
            };
        }
    }

    fn solve(self, q: &[f64], tol: f64) -> RefAnswer {
        let n = q.len();
        let (I, J, V) = (self.I.clone(), self.J.clone(), self.V.clone());
        let A = CscMatrix::new_from_triplets(self.b.len(), n, self.I, self.J, self.V);
        let P = CscMatrix::<f64>::zeros((n, n));
        let settings = DefaultSettings::<f64> {
            verbose: false,
            tol_gap_abs: tol,
            tol_gap_rel: tol,
            tol_feas: tol,
            tol_ktratio: tol.max(1e-10),
            max_iter: 400,
            ..DefaultSettings::default()
        };
        let mut solver =
            DefaultSolver::new(&P, q, &A, &self.b, &self.cones, settings).expect("clarabel setup");
        solver.solve();
        let s = &solver.solution;
        let mut r: Vec<f64> = self.b.iter().zip(&s.s).map(|(b, s)| b - s).collect();
        for ((&i, &j), &v) in I.iter().zip(&J).zip(&V) {
            r[i] -= v * s.x[j];
        }
        let zr: f64 = s.z.iter().zip(&r).map(|(z, r)| z * r).sum();
        RefAnswer {
            status: s.status,
            c: s.x.clone(),
            z: s.z.clone(),
            objective: s.obj_val,
            gap_abs: (s.obj_val - s.obj_val_dual).abs(),
            objective_slack: zr.abs() + (s.obj_val - s.obj_val_dual).abs(),
            iterations: s.iterations,
        }
    }
}

/// Solves `grasp` with Clarabel at tolerance `tol` (gap and feasibility).
pub fn solve(grasp: &Grasp, tol: f64) -> RefAnswer {
    let W = grasp_matrix(grasp);
    let mut rows = Rows::default();
    // Equilibrium W c + s = −f_ext, s = 0.
    for r in 0..6 {
        let coeffs: Vec<(usize, f64)> = (0..W.ncols())
            .filter(|&j| W[(r, j)] != 0.0)
            .map(|j| (j, -W[(r, j)]))
            .collect();
        rows.push(&coeffs, -grasp.wrench[r]);
    }
    rows.cones.push(ZeroConeT(6));
    rows.friction(grasp);
    rows.solve(&grasp.objective_vector(), tol)
}

/// An independent check of an infeasibility direction `w`: the minimum of
/// `w'(W c) + w'f_ext` over the friction cones (margin included) with `Σ_i c_i1 ≤ bound`.
/// A positive minimum means no balancing forces exist in that bounded set.
pub fn min_separation(grasp: &Grasp, w: &[f64; 6], bound: f64) -> RefAnswer {
    let W = grasp_matrix(grasp);
    let q: Vec<f64> = (0..W.ncols())
        .map(|j| (0..6).map(|r| W[(r, j)] * w[r]).sum())
        .collect();
    let mut rows = Rows::default();
    let normals: Vec<(usize, f64)> = grasp.ranges().iter().map(|r| (r.start, -1.0)).collect();
    rows.push(&normals, bound);
    rows.cones.push(NonnegativeConeT(1));
    rows.friction(grasp);
    let mut ans = rows.solve(&q, 1e-10);
    ans.objective += w.iter().zip(&grasp.wrench).map(|(a, b)| a * b).sum::<f64>();
    ans
}

/// The largest extra margin `δ ≤ cap` of the grasp: the maximum of `δ` over the forces that
/// balance the wrench (`W c = −f_ext`) inside the friction cones with the margin `ε + δ` (for
/// the pyramid: every row of (3.3) `≥ δ`). The grasp is feasible iff `δ ≥ 0`, and `δ` is
/// `cap` when no margin bounds it (an admissible internal force raises every margin). This
/// problem is strictly feasible whenever `W c = −f_ext` has a solution (any smaller `δ` will
/// do), so Clarabel solves it accurately also for a grasp on its friction or margin boundary,
/// where the grasp problem itself has no interior.
///
/// The answer's `objective` is `δ`, its `c` the balancing forces (without `δ`).
pub fn max_margin(grasp: &Grasp, cap: f64, tol: f64) -> RefAnswer {
    let W = grasp_matrix(grasp);
    let n = W.ncols();
    let mut rows = Rows::default();
    for r in 0..6 {
        let coeffs: Vec<(usize, f64)> = (0..n)
            .filter(|&j| W[(r, j)] != 0.0)
            .map(|j| (j, -W[(r, j)]))
            .collect();
        rows.push(&coeffs, -grasp.wrench[r]);
    }
    rows.cones.push(ZeroConeT(6));
    rows.friction_with(grasp, Some(n));
    rows.push(&[(n, -1.0)], cap);
    rows.cones.push(NonnegativeConeT(1));
    let mut q = vec![0.0; n + 1];
    q[n] = -1.0;
    let mut ans = rows.solve(&q, tol);
    ans.objective = -ans.objective;
    ans.c.truncate(n);
    ans
}

/// Maps Clarabel's cone duals (after the 6 equality rows) onto the duals of
/// `grasp_model`'s friction blocks: the NonNeg rows as they are (same order), each SOC dual
/// `y = (y0, ȳ)` onto the arrow-LMI dual
/// `Z = (y0/2)(ē ēᵀ + e_d e_dᵀ) + (‖ȳ‖/2)(ē e_dᵀ + e_d ēᵀ)`, `ē = [ȳ/‖ȳ‖; 0]`, which is PSD iff
/// `y0 ≥ ‖ȳ‖` and has `⟨Arrow(a, v), Z⟩ = a y0 + v·ȳ` (the same pairing).
pub fn lmi_duals(grasp: &Grasp, z: &[f64]) -> Vec<Vec<f64>> {
    assert!(
        grasp.is_uniform()
            && grasp
                .contacts
                .iter()
                .all(|c| c.min_normal.is_none() && c.max_normal.is_none()),
        "the dual mapping is for one model and no normal-force limits"
    );
    let dims = cone_dims(grasp);
    if grasp.model.is_lp() {
        return vec![z[6..].to_vec()];
    }
    let mut out = Vec::new();
    let mut at = 6;
    for d in dims {
        let y = &z[at..at + d];
        at += d;
        let rho = y[1..].iter().map(|v| v * v).sum::<f64>().sqrt();
        let mut Z = vec![0.0; d * d];
        let last = d - 1;
        Z[last + last * d] = y[0] / 2.0;
        for r in 0..last {
            let er = if rho > 0.0 {
                y[1 + r] / rho
            } else if r == 0 {
                1.0
            } else {
                0.0
            };
            for c in 0..last {
                let ec = if rho > 0.0 {
                    y[1 + c] / rho
                } else if c == 0 {
                    1.0
                } else {
                    0.0
                };
                Z[r + c * d] = y[0] / 2.0 * er * ec;
            }
            Z[r + last * d] = rho / 2.0 * er;
            Z[last + r * d] = rho / 2.0 * er;
        }
        out.push(Z);
    }
    out
}
