//! What the solver returns: a status read from the iterates, never a panic.

/// How the solve ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Status {
    /// Primal and dual feasible to `tol_feas`, gap within tolerance.
    Optimal,
    /// No `x` satisfies the constraints; [`Solution::z`] holds a certificate `z ∈ K*` with
    /// `A'z = 0` and `b'z = −1` (to `tol_infeas`).
    PrimalInfeasible,
    /// The objective is unbounded below (the dual is infeasible); [`Solution::x`] holds a
    /// certificate with `A x + s = 0`, `s ∈ K` and `q'x = −1`.
    DualInfeasible,
    /// Progress stopped (or the iteration limit was reached) at a point that meets only the
    /// reduced tolerance `Settings::tol_reduced`: usable with care, not an optimum to
    /// `tol_feas`/`tol_gap_rel` (ill-posed problems such as SDPLIB hinf1 end here).
    AlmostOptimal,
    /// No convergence and no point at the reduced tolerance, but an iterate held a primal
    /// infeasibility certificate to the reduced tolerance: `b'z < 0` with
    /// `‖A'z‖∞ ≤ tol_reduced · (−b'z)`; [`Solution::z`] holds it, scaled to `b'z = −1`. A
    /// problem infeasible by less than the rounding of `A'z` allows (a grasp 10⁻¹⁰ outside
    /// its friction cones) ends here; the caller verifies the certificate if it must.
    AlmostPrimalInfeasible,
    /// The iteration limit was reached before any of the above.
    MaxIterations,
    /// Progress stopped (step lengths collapsed) before convergence.
    Stalled,
    /// A linear system could not be solved or the iterates left the cone.
    NumericalError,
}

impl Status {
    /// Lower-case snake name used in JSON (`"optimal"`, `"primal_infeasible"`, …).
    pub fn as_str(self) -> &'static str {
        match self {
            Status::Optimal => "optimal",
            Status::PrimalInfeasible => "primal_infeasible",
            Status::DualInfeasible => "dual_infeasible",
            Status::AlmostOptimal => "almost_optimal",
            Status::AlmostPrimalInfeasible => "almost_primal_infeasible",
            Status::MaxIterations => "max_iterations",
            Status::Stalled => "stalled",
            Status::NumericalError => "numerical_error",
        }
    }
}

impl std::fmt::Display for Status {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// Summary of a solve (plain public fields, as in Clarabel's `DefaultInfo`).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Info {
    /// Iterations taken.
    pub iterations: usize,
    /// Primal objective `q'x` at the returned point.
    pub primal_objective: f64,
    /// Dual objective `−b'z` at the returned point.
    pub dual_objective: f64,
    /// `|primal − dual|`.
    pub gap_abs: f64,
    /// `|primal − dual| / max(1, min(|primal|, |dual|))`.
    pub gap_rel: f64,
    /// `‖A x + s − b‖∞ / (1 + ‖b‖∞ + ‖A x‖∞ + ‖s‖∞)` (at `τ = 1`; relative to the terms
    /// that cancel in it, docs/ipm.md §6).
    pub primal_residual: f64,
    /// `‖A'z + q‖∞ / (1 + ‖q‖∞ + ‖A'z‖∞)` (at `τ = 1`).
    pub dual_residual: f64,
    /// Final complementarity measure μ.
    pub mu: f64,
    /// Last primal and dual step lengths.
    pub step: (f64, f64),
    /// Factorisations of the answer's run that needed dynamic regularisation (a pivot
    /// replaced); the attempts before it are not counted.
    pub regularised_factorisations: usize,
    /// The Newton system of the run whose answer this is; `None` before a solve.
    pub kkt: Option<NewtonSystem>,
    /// Every run of the loop this solve made, in order: the structured Newton system's
    /// first and, without an answer, the dense one's from the same start.
    pub attempts: Vec<Attempt>,
}

/// One run of the path-following loop.
#[derive(Clone, Debug, PartialEq)]
pub struct Attempt {
    /// The Newton system it factored.
    pub newton: NewtonSystem,
    /// How it ended.
    pub status: Status,
    /// Its iterations.
    pub iterations: usize,
    /// Its returned point's relative primal residual (as in [`Info`]).
    pub primal_residual: f64,
    /// Its returned point's relative dual residual (as in [`Info`]).
    pub dual_residual: f64,
    /// Its returned point's relative gap (as in [`Info`]).
    pub gap_rel: f64,
}

/// How the saddle matrix of the Newton system was factored (docs/ipm.md §4).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum NewtonSystem {
    /// The whole saddle matrix, equilibrated and factored `LDLᵀ`.
    Dense,
    /// Per group of variables, with the equality rows' Schur complement (the full-space
    /// grasp problem).
    Structured,
}

impl NewtonSystem {
    /// `"dense"` or `"structured"`.
    pub fn as_str(self) -> &'static str {
        match self {
            NewtonSystem::Dense => "dense",
            NewtonSystem::Structured => "structured",
        }
    }
}

/// The solver's answer. For PSD blocks `s[k]` and `z[k]` are `dim × dim` column-major.
#[derive(Clone, Debug, PartialEq)]
pub struct Solution {
    /// How the solve ended.
    pub status: Status,
    /// Primal variables (or the dual-infeasibility certificate).
    pub x: Vec<f64>,
    /// Primal slacks per block.
    pub s: Vec<Vec<f64>>,
    /// Dual variables per block (or the primal-infeasibility certificate).
    pub z: Vec<Vec<f64>>,
    /// Iteration counts and residuals.
    pub info: Info,
}
