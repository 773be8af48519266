//! The path-following loop on the homogeneous self-dual embedding (docs/ipm.md §2, §5), and
//! the reusable [`Solver`] around it.
//!
//! Embedding of `min q'x s.t. A x + s = b, s ∈ K` and its dual (Ye, Todd & Mizuno 1994, in the
//! form used by CVXOPT and Clarabel):
//!
//! ```text
//!     r_x = Aᵀz + q τ = 0,    r_z = A x + s − b τ = 0,    r_τ = q'x + b'z + κ = 0,
//!     s ∈ K,  z ∈ K*,  τ, κ ≥ 0,   centred by  s ∘ z = μ e,  τ κ = μ.
//! ```
//!
//! A solution with `τ > 0` is an optimum `(x, s, z)/τ`; one with `κ > 0` is a certificate of
//! infeasibility. Each iteration linearises around the current point with the NT scaling of
//! every cone (`cones/`), solves the Newton system (`kkt/`) for two right-hand sides and
//! recovers `Δτ` from the last two equations. Mehrotra predictor-corrector by default; the
//! thesis' basic method (fixed `σ`, Antoniou & Lu Algorithm 14.1) on request. One step length
//! `α` for all variables (the embedding couples them through `τ`), `α = min(1, f α_max)`.
//!
//! Every buffer is allocated when the [`Solver`] is set up; the iterations do not allocate
//! for problems whose PSD blocks have order ≤ `linalg::SMALL` (all grasp models).

use crate::cones::{AnyCone, Cone, blockwise};
use crate::data::Data;
use crate::kkt::{KktMethod, Newton};
use crate::linalg::{dot, norm_inf};
use crate::settings::Variant;
use crate::solution::Attempt;
use crate::{
    ConeKind, ConicProblem, Info, ProblemError, Settings, SettingsError, Solution, Status,
};

/// Why a solve could not start.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SolveError {
    /// The problem data are malformed.
    #[error(transparent)]
    Problem(#[from] ProblemError),
    /// A setting is out of range.
    #[error(transparent)]
    Settings(#[from] SettingsError),
    /// A warm start whose sizes do not match the problem.
    #[error("warm start does not fit the problem: {0}")]
    WarmStart(String),
    /// An update whose sizes or sparsity pattern differ from the problem the solver was set
    /// up for.
    #[error("update does not fit the problem: {0}")]
    Update(String),
}

/// Solves `problem` and reports how the solve ended in [`Solution::status`].
///
/// ```
/// use ipm::{ConicProblem, Settings, Status};
/// // min x0 + x1  s.t.  x0 >= 1, x1 >= 2   (as  -x <= -[1, 2])
/// let mut p = ConicProblem::new(vec![1.0, 1.0]);
/// p.push_inequalities(&[vec![-1.0, 0.0], vec![0.0, -1.0]], &[-1.0, -2.0]);
/// let sol = ipm::solve(&p, &Settings::default()).unwrap();
/// assert_eq!(sol.status, Status::Optimal);
/// assert!((sol.info.primal_objective - 3.0).abs() < 1e-8);
/// ```
pub fn solve(problem: &ConicProblem, settings: &Settings) -> Result<Solution, SolveError> {
    Ok(Solver::new(problem, settings)?.solve())
}

/// Solves `problem` starting from a previous solution of a problem of the same shape (a
/// neighbouring vertex of an uncertainty sweep, the previous control cycle); see
/// [`Solver::solve_warm`].
pub fn solve_warm(
    problem: &ConicProblem,
    settings: &Settings,
    start: &Solution,
) -> Result<Solution, SolveError> {
    Solver::new(problem, settings)?.solve_warm(start)
}

/// A solver set up once for a problem and solved again after its data change: the entry
/// point of a control loop or a sweep. Setting up allocates every buffer; `update_q` and
/// `update_b` allocate nothing, `update` rebuilds the problem data (and the Newton system
/// if the sparsity pattern of `A` changed); the iterations of a solve do not allocate on
/// problems whose PSD blocks have order ≤ 12 (all grasp models), only its starting point
/// and its answer do.
///
/// ```
/// use ipm::{ConicProblem, Settings, Solver, Status};
/// let mut p = ConicProblem::new(vec![1.0, 1.0]);
/// p.push_inequalities(&[vec![-1.0, 0.0], vec![0.0, -1.0]], &[-1.0, -2.0]);
/// let mut solver = Solver::new(&p, &Settings::default()).unwrap();
/// let first = solver.solve();
/// solver.update_b(0, &[-3.0, -2.0]).unwrap(); // x0 >= 3
/// let second = solver.solve_warm(&first).unwrap();
/// assert_eq!(second.status, Status::Optimal);
/// assert!((second.info.primal_objective - 5.0).abs() < 1e-8);
/// ```
pub struct Solver {
    data: Data,
    settings: Settings,
    cones: Vec<AnyCone>,
    newton: Newton,
    /// The dense system for a second attempt after the structured one, built when needed.
    fallback: Option<Newton>,
    w: Work,
    /// The storage [`Solver::update`] fills before it takes the new data over (swapped
    /// with `data`, so that updates of one shape reuse both).
    spare: Data,
    /// `(scale, offset)` of the objectives in the verbose log ([`Solver::set_log_objective`]).
    log_objective: (f64, f64),
}

impl Solver {
    /// Validates `problem` and `settings` and sets up every buffer.
    pub fn new(problem: &ConicProblem, settings: &Settings) -> Result<Solver, SolveError> {
        problem.validate()?;
        settings.validate()?;
        let data = Data::new(problem);
        let cones = data.runs.iter().map(AnyCone::new).collect();
        let newton = Newton::new(
            &data,
            settings.kkt,
            settings.static_reg,
            settings.refine_steps,
        );
        let w = Work::new(&data);
        Ok(Solver {
            data,
            settings: settings.clone(),
            cones,
            newton,
            fallback: None,
            w,
            spare: Data::default(),
            log_objective: (1.0, 0.0),
        })
    }

    /// The settings the solver runs with.
    pub fn settings(&self) -> &Settings {
        &self.settings
    }

    /// Sets what the verbose log prints as `pcost` and `dcost`: `scale · v + offset` for the
    /// primal and dual objective `v` of each iteration. A caller whose problem is a scaled or
    /// shifted copy of its own (data divided by a factor, a constant dropped from the
    /// objective) logs the objective of its own problem this way. The default `(1, 0)` logs
    /// the objectives as they are; nothing else depends on it.
    pub fn set_log_objective(&mut self, scale: f64, offset: f64) {
        self.log_objective = (scale, offset);
    }

    /// Replaces the objective `q`.
    pub fn update_q(&mut self, q: &[f64]) -> Result<(), SolveError> {
        if q.len() != self.data.n {
            return Err(SolveError::Update(format!(
                "q has {} entries, expected {}",
                q.len(),
                self.data.n
            )));
        }
        if q.iter().any(|v| !v.is_finite()) {
            return Err(ProblemError::NonFinite {
                what: "objective".into(),
            }
            .into());
        }
        self.data.q.copy_from_slice(q);
        Ok(())
    }

    /// Replaces the right-hand side `b_k` of block `k` (`dim` values, or the `dim × dim`
    /// symmetric matrix column-major for a PSD block).
    pub fn update_b(&mut self, k: usize, b: &[f64]) -> Result<(), SolveError> {
        let Some(blk) = self.data.blocks.get(k) else {
            return Err(SolveError::Update(format!("no block {k}")));
        };
        if b.len() != blk.len() {
            return Err(SolveError::Update(format!(
                "block {k}: {} right-hand side entries, expected {}",
                b.len(),
                blk.len()
            )));
        }
        if b.iter().any(|v| !v.is_finite()) {
            return Err(ProblemError::NonFinite {
                what: format!("block {k} right-hand side"),
            }
            .into());
        }
        let off = blk.off;
        self.data.b[off..off + b.len()].copy_from_slice(b);
        Ok(())
    }

    /// Takes over all data of `problem` — `q`, `b` and `A` — which must have the variables
    /// and blocks of the problem the solver was set up for. With the same sparsity pattern
    /// of `A` nothing is allocated; with another the Newton system is set up anew.
    pub fn update(&mut self, problem: &ConicProblem) -> Result<(), SolveError> {
        problem.validate()?;
        if self.data.refill(problem) {
            return Ok(());
        }
        self.spare.fill(problem);
        if !self.spare.same_shape(&self.data) {
            return Err(SolveError::Update(
                "the number of variables or the blocks differ".into(),
            ));
        }
        let same = self.spare.same_pattern(&self.data);
        std::mem::swap(&mut self.data, &mut self.spare);
        if !same {
            let st = &self.settings;
            self.newton = Newton::new(&self.data, st.kkt, st.static_reg, st.refine_steps);
            self.fallback = None;
        }
        Ok(())
    }

    /// Solves from the default starting point.
    pub fn solve(&mut self) -> Solution {
        self.run(None)
    }

    /// Solves starting from a previous solution of a problem of this shape: `x`, `s` and
    /// `z` are taken over and pushed back into the interior of the cone, `τ = κ = 1`. A
    /// start that does not fit is an error.
    pub fn solve_warm(&mut self, start: &Solution) -> Result<Solution, SolveError> {
        let blocks = &self.data.blocks;
        if start.x.len() != self.data.n
            || start.s.len() != blocks.len()
            || start.z.len() != blocks.len()
            || blocks.iter().zip(&start.s).any(|(b, s)| s.len() != b.len())
            || blocks.iter().zip(&start.z).any(|(b, z)| z.len() != b.len())
        {
            return Err(SolveError::WarmStart("sizes differ".into()));
        }
        let flat = |v: &[Vec<f64>]| v.iter().flatten().copied().collect::<Vec<f64>>();
        let p = Point {
            x: start.x.clone(),
            s: flat(&start.s),
            z: flat(&start.z),
            tau: 1.0,
            kappa: 1.0,
        };
        if !p.x.iter().chain(&p.s).chain(&p.z).all(|v| v.is_finite()) {
            return Err(SolveError::WarmStart("non-finite values".into()));
        }
        Ok(self.run(Some(p)))
    }

    /// Runs the loop; without an answer from the structured Newton system, runs it again
    /// with the dense one from the same start (an attempt each, all listed in `Info`).
    fn run(&mut self, warm: Option<Point>) -> Solution {
        let st = &self.settings;
        let dense = self.newton.method() == crate::NewtonSystem::Dense;
        let (warm, retry) = if dense {
            (warm, None)
        } else {
            (warm.clone(), warm)
        };
        let first = {
            let mut ipm = Ipm {
                data: &self.data,
                cones: &mut self.cones,
                newton: &mut self.newton,
                st,
                w: &mut self.w,
                log_objective: self.log_objective,
            };
            ipm.run(warm)
        };
        if answered(first.status) || dense {
            return first;
        }
        let data = &self.data;
        let fallback = self.fallback.get_or_insert_with(|| {
            Newton::new(data, KktMethod::Dense, st.static_reg, st.refine_steps)
        });
        let mut second = Ipm {
            data,
            cones: &mut self.cones,
            newton: fallback,
            st,
            w: &mut self.w,
            log_objective: self.log_objective,
        }
        .run(retry);
        let mut attempts = first.info.attempts.clone();
        attempts.append(&mut second.info.attempts);
        // An almost-optimal first attempt stands against a second without an answer that is
        // not almost optimal itself (its merit may be smaller, its data-relative residuals
        // are then too large), and against one with a larger merit.
        let keep_first = first.status == Status::AlmostOptimal
            && !answered(second.status)
            && (second.status != Status::AlmostOptimal
                || merit_of(&first.info) < merit_of(&second.info));
        let mut sol = if keep_first { first } else { second };
        sol.info.attempts = attempts;
        sol
    }
}

fn answered(s: Status) -> bool {
    matches!(
        s,
        Status::Optimal | Status::PrimalInfeasible | Status::DualInfeasible
    )
}

/// The largest of the residuals and the gap (the smaller of absolute and relative).
fn merit(pres: f64, dres: f64, gap_rel: f64, gap_abs: f64) -> f64 {
    pres.max(dres).max(gap_rel.min(gap_abs))
}

fn merit_of(info: &Info) -> f64 {
    let i = info;
    merit(i.primal_residual, i.dual_residual, i.gap_rel, i.gap_abs)
}

/// The iterate of the embedding.
#[derive(Clone)]
struct Point {
    x: Vec<f64>,
    s: Vec<f64>,
    z: Vec<f64>,
    tau: f64,
    kappa: f64,
}

impl Point {
    fn zeros(n: usize, len: usize) -> Point {
        Point {
            x: vec![0.0; n],
            s: vec![0.0; len],
            z: vec![0.0; len],
            tau: 1.0,
            kappa: 1.0,
        }
    }

    /// `self += alpha · dir`.
    fn step(&mut self, dir: &Point, alpha: f64) {
        let pairs = self
            .x
            .iter_mut()
            .zip(&dir.x)
            .chain(self.s.iter_mut().zip(&dir.s));
        for (v, d) in pairs.chain(self.z.iter_mut().zip(&dir.z)) {
            *v += alpha * d;
        }
        self.tau += alpha * dir.tau;
        self.kappa += alpha * dir.kappa;
    }

    fn copy_from(&mut self, from: &Point) {
        self.x.copy_from_slice(&from.x);
        self.s.copy_from_slice(&from.s);
        self.z.copy_from_slice(&from.z);
        self.tau = from.tau;
        self.kappa = from.kappa;
    }
}

/// Iterative refinement of the Newton solves starts once the largest of the relative
/// residuals and gap, or μ relative to the first μ, is below this (or whenever a
/// factorisation needed regularisation): early on an inexact direction costs nothing (the
/// next iteration starts from the true residuals).
const REFINE_BELOW: f64 = 1e-5;

/// The largest step fraction [`step_fraction`] takes on an LP: `1 − 10⁻⁵`.
const LP_STEP_MAX: f64 = 1.0 - 1e-5;

/// The fraction of the largest feasible step an iteration takes (docs/ipm.md §5): `γ`, and
/// on an LP — every cone block an orthant, Mehrotra's method — at least `1 − σ` (at most
/// [`LP_STEP_MAX`]). Near the optimum the predictor reaches the boundary in a nearly full
/// step, `σ = (1 − α_aff)³` is tiny, and the corrector aims at `σμ`: a step to `1 − σ` of the
/// boundary leaves the blocking products near that target, where `γ = 0.99` would leave
/// them at 1 % of `μ` and cut the residuals by only 100 per iteration.
pub(crate) fn step_fraction(gamma: f64, sigma: f64, orthant: bool) -> f64 {
    if orthant {
        gamma.max((1.0 - sigma).min(LP_STEP_MAX))
    } else {
        gamma
    }
}

/// Residuals and objectives at the current point, normalised by τ.
#[derive(Default)]
struct Measures {
    rtau: f64,
    pobj: f64,
    dobj: f64,
    pres: f64,
    dres: f64,
    /// The residuals relative to the terms that cancel in them (SCS's measure):
    /// `‖r_z‖ / (τ(1 + ‖b‖) + ‖A x‖ + ‖s‖)` and `‖r_x‖ / (τ(1 + ‖q‖) + ‖A'z‖)`.
    pres_data: f64,
    dres_data: f64,
    gap_abs: f64,
    gap_rel: f64,
    mu: f64,
}

impl Measures {
    fn merit(&self) -> f64 {
        merit(self.pres, self.dres, self.gap_rel, self.gap_abs)
    }

    fn finite(&self) -> bool {
        [self.pobj, self.dobj, self.pres, self.dres, self.mu]
            .iter()
            .all(|v| v.is_finite())
    }

    /// The data-relative residuals within `tol_reduced` (needed by an optimum, and by the
    /// reduced-accuracy rule together with a merit within `tol_reduced`).
    fn data_ok(&self, st: &Settings) -> bool {
        self.pres_data.max(self.dres_data) <= st.tol_reduced.max(st.tol_feas)
    }

    /// The stopping test of an optimum.
    fn converged(&self, st: &Settings) -> bool {
        self.pres <= st.tol_feas
            && self.dres <= st.tol_feas
            && self.data_ok(st)
            && (self.gap_abs <= st.tol_gap_abs || self.gap_rel <= st.tol_gap_rel)
    }

    fn record(&self, iter: usize, info: &mut Info) {
        info.iterations = iter;
        info.primal_objective = self.pobj;
        info.dual_objective = self.dobj;
        info.gap_abs = self.gap_abs;
        info.gap_rel = self.gap_rel;
        info.primal_residual = self.pres;
        info.dual_residual = self.dres;
        info.mu = self.mu;
    }
}

/// All buffers of the loop.
struct Work {
    rx: Vec<f64>,
    rz: Vec<f64>,
    /// `Aᵀz` and `A x + s` at the current point (for the infeasibility test).
    atz: Vec<f64>,
    ax_s: Vec<f64>,
    /// The constant system's solution `(x1, z1)` and `A x1`; the second system's `(x2, z2)`;
    /// `z1`, `z2` scaled (`WΔz`) on cone blocks. `bt`: `W^{-T} b` on cone blocks, `b` on
    /// zero blocks.
    ax1: Vec<f64>,
    bt: Vec<f64>,
    x1: Vec<f64>,
    z1: Vec<f64>,
    x2: Vec<f64>,
    z2: Vec<f64>,
    mq: Vec<f64>,
    /// Right-hand sides `d_x`, `d_z`, `d_s` and scratch.
    srx: Vec<f64>,
    srz: Vec<f64>,
    ds: Vec<f64>,
    wl: Vec<f64>,
    tmp: Vec<f64>,
    /// Scaled directions `W^{-T}Δs`, `WΔz`.
    s_t: Vec<f64>,
    z_t: Vec<f64>,
    dir: Point,
    aff: Point,
    best: Point,
    cert: Point,
}

impl Work {
    fn new(data: &Data) -> Work {
        let (n, len) = (data.n, data.len);
        let z = || vec![0.0; len];
        Work {
            rx: vec![0.0; n],
            rz: z(),
            atz: vec![0.0; n],
            ax_s: z(),
            ax1: z(),
            bt: z(),
            x1: vec![0.0; n],
            z1: z(),
            x2: vec![0.0; n],
            z2: z(),
            mq: vec![0.0; n],
            srx: vec![0.0; n],
            srz: z(),
            ds: z(),
            wl: z(),
            tmp: z(),
            s_t: z(),
            z_t: z(),
            dir: Point::zeros(n, len),
            aff: Point::zeros(n, len),
            best: Point::zeros(n, len),
            cert: Point::zeros(n, len),
        }
    }
}

/// One run of the loop over borrowed parts of a [`Solver`].
struct Ipm<'a> {
    data: &'a Data,
    cones: &'a mut [AnyCone],
    newton: &'a mut Newton,
    st: &'a Settings,
    w: &'a mut Work,
    /// `(scale, offset)` of the logged objectives.
    log_objective: (f64, f64),
}

impl Ipm<'_> {
    /// `(range, cone)` per block.
    fn blocks(&mut self) -> impl Iterator<Item = (std::ops::Range<usize>, &mut AnyCone)> {
        blockwise(self.data, self.cones)
    }

    /// Sets the entries of zero-cone rows to 0.
    fn clear_eq(data: &Data, v: &mut [f64]) {
        for b in data.runs.iter().filter(|b| b.kind == ConeKind::Zero) {
            v[b.off..b.off + b.dim].fill(0.0);
        }
    }

    /// The smallest eigenvalue of `v` over the cone blocks.
    fn min_eig(&mut self, v: &[f64]) -> f64 {
        self.blocks()
            .map(|(r, c)| c.min_eig(&v[r]))
            .fold(
                f64::INFINITY,
                |m, e| if e < m || e.is_nan() { e } else { m },
            )
    }

    fn add_e(&mut self, v: &mut [f64], t: f64) {
        for (r, c) in self.blocks() {
            c.add_e(&mut v[r], t);
        }
    }

    /// Pushes `v` into the interior of `K` the way CVXOPT does: if it is not clearly
    /// inside, add `(1 + t) e` with `t = −λ_min`.
    fn shift_into_cone(&mut self, v: &mut [f64]) {
        let t = -self.min_eig(v);
        if t.is_finite() && t >= -1e-8 * norm_inf(v).max(1.0) {
            self.add_e(v, 1.0 + t);
        }
    }

    /// Moves a warm start's `s` or `z` into the interior: `+ ω e` with
    /// `ω = 10⁻² sqrt(1 + ‖v‖∞)`, plus `−λ_min` if `v` is outside.
    fn recentre_warm(&mut self, v: &mut [f64]) {
        let omega = 1e-2 * (1.0 + norm_inf(v)).sqrt();
        let t = -self.min_eig(v);
        if t.is_finite() {
            self.add_e(v, omega + t.max(0.0));
        }
    }

    fn initial_point(&mut self) -> Option<Point> {
        let (n, len) = (self.data.n, self.data.len);
        for c in self.cones.iter_mut() {
            c.set_identity();
        }
        self.newton.set_refine(true);
        self.newton.factor(self.data, self.cones);
        let (mut x, mut z) = (vec![0.0; n], vec![0.0; len]);
        let w = &mut *self.w;
        // min ½‖s‖² s.t. A x + s = b:  [0 Aᵀ; A −I][x; z] = [0; b],  s = −z.
        w.srx.fill(0.0);
        self.newton
            .solve(self.data, self.cones, &w.srx, &self.data.b, &mut x, &mut z);
        let mut s: Vec<f64> = z.iter().map(|v| -v).collect();
        Self::clear_eq(self.data, &mut s);
        self.shift_into_cone(&mut s);
        // min ½‖z‖² s.t. Aᵀz + q = 0:  [0 Aᵀ; A −I][x; z] = [−q; 0].
        let w = &mut *self.w;
        w.srz.fill(0.0);
        self.newton
            .solve(self.data, self.cones, &w.mq, &w.srz, &mut w.x2, &mut z);
        self.shift_into_cone(&mut z);
        let ok = x.iter().chain(&s).chain(&z).all(|v| v.is_finite());
        ok.then_some(Point {
            x,
            s,
            z,
            tau: 1.0,
            kappa: 1.0,
        })
    }

    fn measures(&mut self, p: &Point) -> Measures {
        let (data, w) = (self.data, &mut *self.w);
        let (q, b) = (&data.q, &data.b);
        data.at_mul(&p.z, &mut w.atz);
        for ((r, a), qi) in w.rx.iter_mut().zip(&w.atz).zip(q) {
            *r = a + qi * p.tau;
        }
        data.a_mul(&p.x, &mut w.ax_s);
        let n_ax = norm_inf(&w.ax_s);
        for (((r, ax), si), bi) in w.rz.iter_mut().zip(&mut w.ax_s).zip(&p.s).zip(b) {
            *ax += si;
            *r = *ax - bi * p.tau;
        }
        let (qx, bz, sz) = (dot(q, &p.x), dot(b, &p.z), dot(&p.s, &p.z));
        // Residuals of `(x̄, s̄, z̄) = (x, s, z)/τ` relative to `max(1, ‖b‖ + ‖x̄‖ + ‖s̄‖)` and
        // `max(1, ‖q‖ + ‖x̄‖ + ‖z̄‖)` (Clarabel's measure; docs/ipm.md §6), written without
        // dividing by τ. A residual is then small next to the iterate as well as next to the
        // data: SDPLIB's LMI problems have solutions of norm 10²-10⁵, and the cancellation
        // in `Aᵀz̄ + q` leaves an error of that order times the rounding unit.
        let pobj = qx / p.tau;
        let dobj = -bz / p.tau;
        let gap_abs = (pobj - dobj).abs();
        let (n_x, n_s, n_z) = (norm_inf(&p.x), norm_inf(&p.s), norm_inf(&p.z));
        let (n_b, n_q) = (norm_inf(b), norm_inf(q));
        let pden = (p.tau * n_b + n_x + n_s).max(p.tau);
        let dden = (p.tau * n_q + n_x + n_z).max(p.tau);
        let (n_rz, n_rx) = (norm_inf(&w.rz), norm_inf(&w.rx));
        Measures {
            rtau: qx + bz + p.kappa,
            pobj,
            dobj,
            pres: n_rz / pden,
            dres: n_rx / dden,
            pres_data: n_rz / (p.tau * (1.0 + n_b) + n_ax + n_s),
            dres_data: n_rx / (p.tau * (1.0 + n_q) + norm_inf(&w.atz)),
            gap_abs,
            gap_rel: gap_abs / pobj.abs().min(dobj.abs()).max(1.0),
            mu: (sz + p.tau * p.kappa) / (data.degree as f64 + 1.0),
        }
    }

    /// Solves the linearised embedding for the right-hand sides `(d_x, d_z, d_τ, d_s, d_κ)`
    /// (`w.srx`, `w.srz`, `dtau`, `w.ds`, `dkappa`) into `w.aff` or `w.dir`:
    ///
    /// ```text
    ///   Aᵀ Δz + q Δτ = −d_x,   A Δx + Δs − b Δτ = −d_z,   q'Δx + b'Δz + Δκ = −d_τ,
    ///   λ ∘ (W Δz + W^{-T} Δs) = −d_s,   κ Δτ + τ Δκ = −d_κ.
    /// ```
    fn newton(&mut self, p: &Point, dtau: f64, dkappa: f64, affine: bool) {
        // r_x = −d_x and r_z = −d_z + Wᵀ(λ \ d_s), passed scaled (Newton::solve):
        // W^{-T} r_z = λ \ d_s − W^{-T} d_z on cone blocks, −d_z on zero blocks.
        {
            let w = &mut *self.w;
            let data = self.data;
            for (r, c) in blockwise(data, self.cones) {
                if c.is_zero() {
                    for (t, d) in w.wl[r.clone()].iter_mut().zip(&w.srz[r]) {
                        *t = -d;
                    }
                    continue;
                }
                c.lambda_div(&w.ds[r.clone()], &mut w.tmp[r.clone()]);
                c.w_inv_t(&w.srz[r.clone()], &mut w.wl[r.clone()]);
                for (l, v) in w.wl[r.clone()].iter_mut().zip(&w.tmp[r.clone()]) {
                    *l = v - *l;
                }
            }
            w.srx.iter_mut().for_each(|r| *r = -*r);
            self.newton
                .solve(data, self.cones, &w.srx, &w.wl, &mut w.x2, &mut w.z2);
            w.srx.iter_mut().for_each(|r| *r = -*r);
        }
        let w = &mut *self.w;
        let (q, b) = (&self.data.q, &self.data.b);
        // b'Δz = (W^{-T} b)'(W Δz): `w.bt` holds W^{-T} b on cone blocks, b on zero blocks.
        let num = -dtau + dkappa / p.tau - dot(q, &w.x2) - dot(&w.bt, &w.z2);
        let den = dot(q, &w.x1) + dot(&w.bt, &w.z1) - p.kappa / p.tau;
        let t = num / den;
        let out = if affine { &mut w.aff } else { &mut w.dir };
        out.tau = t;
        for ((o, x2), x1) in out.x.iter_mut().zip(&w.x2).zip(&w.x1) {
            *o = x2 + t * x1;
        }
        // W Δz into `w.z_t` on cone blocks (for the step and the corrector), Δz into `out.z`
        for ((o, z2), z1) in w.z_t.iter_mut().zip(&w.z2).zip(&w.z1) {
            *o = z2 + t * z1;
        }
        for (r, c) in blockwise(self.data, self.cones) {
            if c.is_zero() {
                out.z[r.clone()].copy_from_slice(&w.z_t[r]);
            } else {
                c.w_inv(&w.z_t[r.clone()], &mut out.z[r]);
            }
        }
        // Δs from the primal equation, Δs = −d_z − AΔx + bΔτ, rather than from the
        // complementarity row (equal in exact arithmetic): the primal residual then shrinks
        // exactly as the step says even when the Newton solve is inexact, and the error goes
        // into complementarity, which the next iteration re-centres (as SDPT3 does for its
        // dual slack). AΔx = A x2 + t A x1, both from the Newton solves.
        let ax2 = self.newton.a_dx();
        let rows = out.s.iter_mut().zip(&w.srz).zip(ax2).zip(&w.ax1).zip(b);
        for ((((o, r), a2), a1), bi) in rows {
            *o = -r - (a2 + t * a1) + bi * t;
        }
        Self::clear_eq(self.data, &mut out.s);
        out.kappa = -(dkappa + p.kappa * t) / p.tau;
    }

    /// The scaled direction `W^{-T}Δs` (into `w.s_t`; `WΔz` is in `w.z_t` from
    /// [`Ipm::newton`]) and the largest step keeping the point interior.
    fn max_step(&mut self, p: &Point, affine: bool) -> f64 {
        let w = &mut *self.w;
        let dir = if affine { &w.aff } else { &w.dir };
        let mut a = f64::INFINITY;
        for (r, c) in blockwise(self.data, self.cones) {
            if c.is_zero() {
                continue;
            }
            c.w_inv_t(&dir.s[r.clone()], &mut w.s_t[r.clone()]);
            a = a
                .min(c.max_step(&w.s_t[r.clone()]))
                .min(c.max_step(&w.z_t[r]));
        }
        if dir.tau < 0.0 {
            a = a.min(-p.tau / dir.tau);
        }
        if dir.kappa < 0.0 {
            a = a.min(-p.kappa / dir.kappa);
        }
        a
    }

    fn run(&mut self, warm: Option<Point>) -> Solution {
        let st = self.st;
        let (n, len) = (self.data.n, self.data.len);
        for (m, q) in self.w.mq.iter_mut().zip(&self.data.q) {
            *m = -q;
        }
        let mut info = Info::default();
        let start = match warm {
            Some(mut p) => {
                Self::clear_eq(self.data, &mut p.s);
                self.recentre_warm(&mut p.s);
                self.recentre_warm(&mut p.z);
                Some(p)
            }
            None => self.initial_point(),
        };
        let Some(mut p) = start else {
            return self.finish(None, Status::NumericalError, info);
        };
        if st.verbose {
            eprintln!(
                "ipm: n = {}, cone rows = {}, equality rows = {}, degree = {}, variant = {:?}, newton = {}",
                n,
                len,
                self.data.m_eq,
                self.data.degree,
                st.variant,
                self.newton.method().as_str()
            );
            eprintln!(
                "iter          pcost          dcost       gap      pres      dres       tau     kappa        mu    step   sigma"
            );
        }
        let (mut small_steps, mut backtracks) = (0, 0);
        let (mut have_best, mut best_merit) = (false, f64::INFINITY);
        let mut best_data_ok = false;
        let mut best_info = Info::default();
        // the best primal infeasibility certificate seen: ‖A'z‖∞ / (−b'z)
        let (mut best_cert, mut cert_info) = (f64::INFINITY, Info::default());
        let (mut last_step, mut last_sigma) = (f64::NAN, f64::NAN);
        let mut mu0 = f64::INFINITY;
        // an LP: the cone blocks are orthants (each of degree its dimension)
        let orthant = self.data.degree + self.data.m_eq == len;
        let mehrotra = st.variant == Variant::Mehrotra;
        let mut status = Status::MaxIterations;
        for iter in 0..=st.max_iter {
            let m = self.measures(&p);
            m.record(iter, &mut info);
            if st.verbose {
                let (scale, offset) = self.log_objective;
                eprintln!(
                    "{iter:>4} {:>14.7e} {:>14.7e} {:>9.2e} {:>9.2e} {:>9.2e} {:>9.2e} {:>9.2e} {:>9.2e} {last_step:>7.4} {last_sigma:>7.4}",
                    scale * m.pobj + offset,
                    scale * m.dobj + offset,
                    m.gap_abs,
                    m.pres,
                    m.dres,
                    p.tau,
                    p.kappa,
                    m.mu,
                );
            }
            if !m.finite() {
                status = Status::NumericalError;
                break;
            }
            // The best point: one whose data-relative residuals are within the reduced
            // tolerance before one whose are not, then the smaller merit.
            let merit = m.merit();
            let data_ok = m.data_ok(st);
            if (data_ok && !best_data_ok) || (data_ok == best_data_ok && merit < best_merit) {
                best_merit = merit;
                best_data_ok = data_ok;
                self.w.best.copy_from(&p);
                best_info = info.clone();
                have_best = true;
            }
            if m.converged(st) {
                return self.finish(Some(p), Status::Optimal, info);
            }
            let cert = self.primal_certificate(&p);
            if let Some(status) = self.infeasibility(&p, cert) {
                return self.finish(Some(p), status, info);
            }
            if cert < best_cert {
                best_cert = cert;
                self.w.cert.copy_from(&p);
                cert_info = info.clone();
            }
            if iter == st.max_iter {
                break;
            }
            if !self
                .blocks()
                .all(|(r, c)| c.update(&p.s[r.clone()], &p.z[r]))
            {
                // `s` or `z` not positive definite in rounding (a condition number near
                // 1/ε: SDPLIB hinf*, whose `x̄` grows without bound): the point half the
                // last step back, up to three times in a row.
                if backtracks < 3 && last_step.is_finite() {
                    backtracks += 1;
                    last_step *= 0.5;
                    p.step(&self.w.dir, -last_step);
                    continue;
                }
                status = Status::NumericalError;
                break;
            }
            backtracks = 0;
            let regularised = self.newton.factor(self.data, self.cones) > 0;
            if regularised {
                info.regularised_factorisations += 1;
            }
            if iter == 0 {
                mu0 = m.mu;
            }
            self.newton
                .set_refine(regularised || merit <= REFINE_BELOW || m.mu <= REFINE_BELOW * mu0);
            // Constant system K [x1; z1] = [−q; b].
            {
                let w = &mut *self.w;
                for (r, c) in blockwise(self.data, self.cones) {
                    if c.is_zero() {
                        w.bt[r.clone()].copy_from_slice(&self.data.b[r]);
                    } else {
                        c.w_inv_t(&self.data.b[r.clone()], &mut w.bt[r]);
                    }
                }
                self.newton
                    .solve(self.data, self.cones, &w.mq, &w.bt, &mut w.x1, &mut w.z1);
                w.ax1.copy_from_slice(self.newton.a_dx());
            }
            let mu = m.mu;
            // d_s = λ ∘ λ per block.
            for (b, c) in self.data.runs.iter().zip(self.cones.iter()) {
                c.lambda_sq(&mut self.w.ds[b.off..b.off + b.len()]);
            }
            let sigma = match st.variant {
                Variant::Mehrotra => {
                    self.w.srx.copy_from_slice(&self.w.rx);
                    self.w.srz.copy_from_slice(&self.w.rz);
                    self.newton(&p, m.rtau, p.tau * p.kappa, true);
                    let a_aff = self.max_step(&p, true).min(1.0);
                    let sigma = (1.0 - a_aff).powi(3);
                    // d_s = λ∘λ + (W^{-T}Δs_a) ∘ (W Δz_a) − σ μ e
                    let w = &mut *self.w;
                    for (r, c) in blockwise(self.data, self.cones) {
                        c.jordan(&w.s_t[r.clone()], &w.z_t[r.clone()], &mut w.tmp[r.clone()]);
                        for (d, t) in w.ds[r.clone()].iter_mut().zip(&w.tmp[r.clone()]) {
                            *d += t;
                        }
                        c.add_e(&mut w.ds[r], -sigma * mu);
                    }
                    let dk = p.tau * p.kappa + w.aff.tau * w.aff.kappa - sigma * mu;
                    self.combined(&p, &m, sigma, dk);
                    sigma
                }
                Variant::Basic { sigma } => {
                    let mut ds = std::mem::take(&mut self.w.ds);
                    self.add_e(&mut ds, -sigma * mu);
                    self.w.ds = ds;
                    let dk = p.tau * p.kappa - sigma * mu;
                    self.combined(&p, &m, sigma, dk);
                    sigma
                }
            };
            let a_max = self.max_step(&p, false);
            let fraction = step_fraction(st.gamma, sigma, mehrotra && orthant);
            let alpha = (fraction * a_max).min(1.0);
            let dir = &self.w.dir;
            if !alpha.is_finite() || !dir.tau.is_finite() {
                status = Status::NumericalError;
                break;
            }
            p.step(dir, alpha);
            info.step = (alpha, alpha);
            last_step = alpha;
            last_sigma = sigma;
            small_steps = if alpha < 1e-8 { small_steps + 1 } else { 0 };
            if small_steps >= 5 {
                status = Status::Stalled;
                break;
            }
        }
        // Not converged: the best point seen, `AlmostOptimal` if it meets the reduced
        // tolerance; otherwise the best certificate, `AlmostPrimalInfeasible` if it does.
        let almost = have_best && best_data_ok && best_merit <= st.tol_reduced;
        if !almost && best_cert <= st.tol_reduced {
            let mut out = cert_info;
            out.iterations = info.iterations;
            out.regularised_factorisations = info.regularised_factorisations;
            let cert = self.w.cert.clone();
            return self.finish(Some(cert), Status::AlmostPrimalInfeasible, out);
        }
        if !have_best {
            return self.finish(None, status, info);
        }
        let answer = self.w.best.clone();
        let mut out = best_info;
        out.iterations = info.iterations;
        out.regularised_factorisations = info.regularised_factorisations;
        let status = if almost {
            Status::AlmostOptimal
        } else {
            status
        };
        self.finish(Some(answer), status, out)
    }

    /// The direction towards `σμ` with residuals scaled by `1 − σ` into `w.dir`.
    fn combined(&mut self, p: &Point, m: &Measures, sigma: f64, dkappa: f64) {
        let f = 1.0 - sigma;
        let w = &mut *self.w;
        for (s, r) in w.srx.iter_mut().zip(&w.rx) {
            *s = f * r;
        }
        for (s, r) in w.srz.iter_mut().zip(&w.rz) {
            *s = f * r;
        }
        self.newton(p, f * m.rtau, dkappa, false);
    }

    /// A certificate of infeasibility at `p`: `b'z < 0` with `‖A'z‖ ≤ tol·(−b'z)` (primal
    /// infeasible), or `q'x < 0` with `‖A x + s‖ ≤ tol·(−q'x)` (dual infeasible); from the
    /// products [`Ipm::measures`] formed at this point (`primal_certificate` is
    /// [`Ipm::primal_certificate`] at `p`).
    fn infeasibility(&self, p: &Point, primal_certificate: f64) -> Option<Status> {
        let qx = dot(&self.data.q, &p.x);
        let tol = self.st.tol_infeas;
        if primal_certificate <= tol {
            return Some(Status::PrimalInfeasible);
        }
        if qx < 0.0 && norm_inf(&self.w.ax_s) <= tol * -qx {
            return Some(Status::DualInfeasible);
        }
        None
    }

    /// `‖A'z‖∞ / (−b'z)` at `p` when `b'z < 0` (a primal infeasibility certificate's
    /// quality, from the `A'z` [`Ipm::measures`] formed), `∞` otherwise.
    fn primal_certificate(&self, p: &Point) -> f64 {
        let bz = dot(&self.data.b, &p.z);
        if bz < 0.0 {
            norm_inf(&self.w.atz) / -bz
        } else {
            f64::INFINITY
        }
    }

    /// The answer at `p` for `status`: `(x, s, z)/τ`, or the normalised certificate
    /// (`z/(−b'z)`, `(x, s)/(−q'x)`) with the other part NaN; the attempt recorded in `info`.
    fn finish(&self, p: Option<Point>, status: Status, mut info: Info) -> Solution {
        let (data, n) = (self.data, self.data.n);
        info.attempts = vec![Attempt {
            newton: self.newton.method(),
            status,
            iterations: info.iterations,
            primal_residual: info.primal_residual,
            dual_residual: info.dual_residual,
            gap_rel: info.gap_rel,
        }];
        info.kkt = Some(self.newton.method());
        let Some(mut p) = p else {
            return Solution {
                status,
                x: vec![f64::NAN; n],
                s: vec![],
                z: vec![],
                info,
            };
        };
        let scale = |v: &mut Vec<f64>, f: f64| v.iter_mut().for_each(|a| *a *= f);
        match status {
            Status::PrimalInfeasible | Status::AlmostPrimalInfeasible => {
                let f = -1.0 / dot(&data.b, &p.z);
                scale(&mut p.z, f);
                p.x.fill(f64::NAN);
                p.s.fill(f64::NAN);
            }
            Status::DualInfeasible => {
                let f = -1.0 / dot(&data.q, &p.x);
                scale(&mut p.x, f);
                scale(&mut p.s, f);
                p.z.fill(f64::NAN);
            }
            _ => {
                let f = 1.0 / p.tau;
                scale(&mut p.x, f);
                scale(&mut p.s, f);
                scale(&mut p.z, f);
            }
        }
        let split = |v: Vec<f64>| -> Vec<Vec<f64>> {
            if data.blocks.len() == 1 {
                return vec![v];
            }
            data.blocks
                .iter()
                .map(|b| v[b.off..b.off + b.len()].to_vec())
                .collect()
        };
        Solution {
            status,
            x: p.x,
            s: split(p.s),
            z: split(p.z),
            info,
        }
    }
}
